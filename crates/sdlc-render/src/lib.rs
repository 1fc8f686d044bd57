//! The Whitted ray tracer: renders a validated scene IR to an RGB image.
//!
//! Pipeline, one folder per stage: `scene::prepare` (invert transforms in f64, bounds, CSG
//! plans, BVH, for a scene that sdlc-ir validated) → per pixel, samples from `film::sampler`
//! (or, with [`RenderOptions::adaptive`], the [`film::adaptive`] sampler: a shared lattice of
//! pixel corners, then contrast-driven refinement) → camera rays (docs/language.md §4.1) →
//! the integrator in `integrator::trace` (scene queries in `accel::query`, per-object tests and CSG in
//! `geometry::intersect`, shapes in [`geometry::shapes`] / [`geometry::torus`] /
//! [`geometry::mesh`]) → linear f64 colours → bytes round(255·clamp(c)).
//!
//! Limits (each refused with SDL5002/SDL5003 or skipped with a warning, never a crash): by
//! default at most [`MAX_PIXELS`] pixels, [`MAX_SAMPLES`] samples and [`MAX_SPP`] per pixel
//! and pixmaps within [`texture::PixmapLimits`] (all set in [`RenderLimits`]); at most 4096
//! secondary rays per primary ray (a hall of perfect mirrors still finishes); refraction
//! tracks up to 8 nested objects; the booleans of a scene may reach 2^22 nodes in all.
//!
//! Invariants:
//! - no input IR panics the renderer: indices are checked before use, a singular transform
//!   skips its object with a diagnostic, and non-finite values never reach a pixel (a
//!   non-finite sample is counted in [`RenderOutput::nonfinite_samples`] and written as 0);
//! - the image is a function of (scene, options) only: thread count and scheduling never
//!   change a byte; ray counts are integer sums, so they do not either;
//! - no recursion grows with the input: the ray tree and CSG nesting use explicit stacks.

// `!(a > b)` is how the tracer says "not greater, or NaN": it is deliberate throughout.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub(crate) mod accel;
pub mod film;
pub mod geometry;
pub mod integrator;
pub(crate) mod scene;
/// Test scaffolding (scene builders, a seeded generator) shared with the other crates' tests
/// and the accuracy harness: public so they can use it, hidden because it is not the API.
#[doc(hidden)]
pub mod testkit;
pub mod texture;

pub use film::region::Region;
use film::{adaptive, sampler};
use integrator::trace;
use scene::prepare;
use sdlc_diag::Diagnostic;
use std::path::Path;

/// What to render and how.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel: 1 = the pixel centre; more = placed by [`RenderOptions::sampler`]
    /// (seeded per pixel) and weighted by [`RenderOptions::filter`].
    pub spp: u32,
    /// How a pixel's samples are placed when `spp > 1` (stratified jitter by default).
    pub sampler: sampler::SamplerKind,
    /// The reconstruction filter of uniform sampling (box by default; adaptive sampling is
    /// always box).
    pub filter: film::filter::Filter,
    /// How linear colours become the image's bytes (linear by default, Hill's).
    pub encoding: film::encoding::Encoding,
    /// Seed mixed into every pixel's sampler.
    pub seed: u64,
    /// Worker threads; 0 = all cores. The image never depends on it.
    pub threads: usize,
    pub integrator: Integrator,
    /// Camera overrides (replace the scene's camera fields when set).
    pub eye: Option<[f64; 3]>,
    pub look: Option<[f64; 3]>,
    pub up: Option<[f64; 3]>,
    pub fov: Option<f64>,
    /// Adaptive anti-aliasing (POV-Ray `+AM2`-like, see [`adaptive`]); replaces `spp` when set.
    pub adaptive: Option<adaptive::AdaptiveOptions>,
    /// The largest image and pixmaps rendered.
    pub limits: RenderLimits,
    /// Render only this rectangle of the `width × height` image (clipped to it); the output
    /// is the rectangle's size. Every pixel is a function of its position in the whole image,
    /// the scene, the options and the seed, so the regions of a partition put together give
    /// the whole image bit for bit.
    pub region: Option<Region>,
    /// Move the camera so that every finite object is in view: keep its view direction, up
    /// vector and angle, look at the centre of the objects' bounding sphere and back off until
    /// that sphere just fits the frame (planes, which have no bounds, are ignored).
    pub fit: bool,
}

/// Resource limits of a render; each exceeded is a diagnostic before any work is done.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderLimits {
    /// Most pixels, width × height (SDL5002; `--max-pixels`). At most [`MAX_PIXELS`] by
    /// default.
    pub max_pixels: u64,
    /// Most camera samples in all, width × height × samples per pixel, counting adaptive
    /// sampling's worst case (SDL5002; `--max-samples`).
    pub max_samples: u64,
    /// Most samples per pixel (SDL5002).
    pub max_spp: u32,
    /// Size limits of every pixmap (SDL5003).
    pub pixmap: texture::PixmapLimits,
}

impl Default for RenderLimits {
    fn default() -> Self {
        RenderLimits {
            max_pixels: MAX_PIXELS,
            max_samples: MAX_SAMPLES,
            max_spp: MAX_SPP,
            pixmap: texture::PixmapLimits::default(),
        }
    }
}

impl RenderLimits {
    /// SDL5002 when an image of `w × h` pixels with `per_pixel` samples each (at most; `spp`
    /// asked) is over a limit, naming the limit and the flag that raises it.
    fn check_image(&self, w: u32, h: u32, spp: u32, per_pixel: u64) -> Option<Diagnostic> {
        let pixels = u64::from(w) * u64::from(h);
        let samples = pixels.saturating_mul(per_pixel);
        let (message, help) = if pixels > self.max_pixels {
            (
                format!(
                    "an image of {w}×{h} = {pixels} pixels is above the limit of {} pixels",
                    self.max_pixels
                ),
                "lower `--width` or `--height`, or raise `--max-pixels`",
            )
        } else if spp > self.max_spp {
            (
                format!(
                    "{spp} samples per pixel is above the limit of {}",
                    self.max_spp
                ),
                "lower `--spp`",
            )
        } else if samples > self.max_samples {
            (
                format!(
                    "an image of {w}×{h} pixels with up to {per_pixel} samples each \
                     ({samples} in all) is above the limit of {} samples",
                    self.max_samples
                ),
                "lower `--width`, `--height`, `--spp` or `--adaptive-depth`, or raise \
                 `--max-samples`",
            )
        } else {
            return None;
        };
        Some(
            Diagnostic::new(
                sdlc_diag::registry::IMAGE_TOO_LARGE,
                sdlc_span::Span::default(),
                message,
            )
            .with_help(help),
        )
    }
}

impl RenderOptions {
    /// The scene's camera with this render's overrides applied.
    fn camera(&self, scene: &sdlc_ir::Scene) -> prepare::CameraSpec {
        let c = prepare::CameraSpec::of(scene);
        let v = |o: Option<[f64; 3]>, d: glam::DVec3| o.map_or(d, glam::DVec3::from_array);
        prepare::CameraSpec {
            eye: v(self.eye, c.eye),
            look: v(self.look, c.look),
            up: v(self.up, c.up),
            view_angle: self.fov.unwrap_or(c.view_angle),
        }
    }

    /// The pixels this render computes: [`RenderOptions::region`] clipped to the image, or the
    /// whole image.
    pub fn region(&self) -> Region {
        let (w, h) = (self.width, self.height);
        self.region.unwrap_or(Region::full(w, h)).clip(w, h)
    }

    /// SDL5002 when the image these options ask for is over [`RenderOptions::limits`]
    /// ([`render`] checks this first; the command line checks it before reading the scene,
    /// since only its flags can cause it).
    pub fn check_limits(&self) -> Option<Diagnostic> {
        let spp = self.spp.max(1);
        // Adaptive sampling takes at most (2^d + 1)² samples a pixel; bound the image by that.
        let per_pixel = match self.adaptive {
            Some(a) => {
                let side = (1u64 << a.max_depth.min(adaptive::MAX_DEPTH)) + 1;
                side * side
            }
            None => spp as u64,
        };
        // The limits bound the work and memory of this render: the region's pixels.
        let r = self.region();
        self.limits
            .check_image(r.width(), r.height(), spp, per_pixel)
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 640,
            height: 480,
            spp: 1,
            sampler: sampler::SamplerKind::Stratified,
            filter: film::filter::Filter::Box,
            encoding: film::encoding::Encoding::Linear,
            seed: 0,
            threads: 0,
            integrator: Integrator::Whitted,
            eye: None,
            look: None,
            up: None,
            fov: None,
            adaptive: None,
            limits: RenderLimits::default(),
            region: None,
            fit: false,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    Whitted,
    /// World-space normal of the first hit, mapped to colour.
    Normals,
    /// Distance to the first hit, as grey.
    Depth,
}

/// Ray counts by kind, like POV-Ray's statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub primary: u64,
    pub shadow: u64,
    pub reflected: u64,
    pub refracted: u64,
}

/// A rendered image: `width * height` RGB triples, row 0 at the top.
#[derive(Clone, Debug)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub image: Image,
    pub stats: Stats,
    /// Time to prepare the scene (inverses, BVH, textures) and to trace, in seconds.
    pub prepare_seconds: f64,
    pub trace_seconds: f64,
    /// Warnings found while preparing (e.g. an object skipped for a singular transform).
    pub diagnostics: Vec<Diagnostic>,
    /// Samples whose colour came out non-finite (written as black); 0 unless there is a bug.
    pub nonfinite_samples: u64,
    /// The pixel colours before clamping and quantisation: `width * height` RGB triples,
    /// row 0 at the top (the average of the pixel's samples).
    pub linear: Vec<f64>,
    /// With [`RenderOptions::fit`]: the camera the image was rendered with; `None` when fitting
    /// was not asked for or the scene has no finite object to fit.
    pub fitted: Option<FittedCamera>,
}

/// The eye and look-at point `--fit` chose, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FittedCamera {
    pub eye: [f64; 3],
    pub look: [f64; 3],
}

/// The largest `width × height × spp` rendered by default (SDL5002 above).
pub const MAX_SAMPLES: u64 = 1 << 32;
/// The largest number of samples per pixel by default.
pub const MAX_SPP: u32 = 1 << 16;
/// The largest number of pixels by default (8192 × 4096): the linear output holds 24 bytes per pixel.
pub const MAX_PIXELS: u64 = 1 << 25;

/// Renders `scene`. Relative pixmap paths are resolved against `base_dir`. `progress` is
/// called with the number of rows finished (from any thread). Errors (an invalid IR, an
/// unreadable pixmap, an image over the size limit) come back as diagnostics and no image.
pub fn render(
    scene: &sdlc_ir::Scene,
    options: &RenderOptions,
    base_dir: &Path,
    progress: &(dyn Fn(u32) + Sync),
) -> Result<RenderOutput, Vec<Diagnostic>> {
    if let Some(d) = options.check_limits() {
        return Err(vec![d]);
    }
    let start = std::time::Instant::now();
    let (prepared, fitted, diagnostics) = prepare_scene(scene, options)?;
    let needs = effective_needs(scene);
    let tex = if needs.textures {
        Some(texture::adapter::Tex::load(
            scene,
            base_dir,
            &options.limits.pixmap,
        )?)
    } else {
        None
    };
    // The background image is read only when the scene has one.
    let backdrop = texture::Backdrop::load(
        scene,
        base_dir,
        &options.limits.pixmap,
        (options.width, options.height),
    )
    .map_err(|d| vec![*d])?;
    let ctx = trace::Ctx {
        scene: &prepared,
        ir: scene,
        tex: tex.as_ref(),
        backdrop: &backdrop,
    };
    // The worker threads are started (and warmed up) before the trace clock starts.
    let workers = Workers::start(options.threads);
    let prepare_seconds = start.elapsed().as_secs_f64();

    let start = std::time::Instant::now();
    let traced = trace_image(&ctx, options, needs, &workers, progress);
    let trace_seconds = start.elapsed().as_secs_f64();

    let region = options.region();
    let rgb = traced
        .linear
        .iter()
        .map(|&c| options.encoding.byte(c))
        .collect();
    let counts = traced.counts;
    Ok(RenderOutput {
        image: Image {
            width: region.width(),
            height: region.height(),
            rgb,
        },
        stats: Stats {
            primary: counts.primary,
            shadow: counts.shadow,
            reflected: counts.reflected,
            refracted: counts.refracted,
        },
        prepare_seconds,
        trace_seconds,
        diagnostics,
        nonfinite_samples: traced.nonfinite_samples,
        linear: traced.linear,
        fitted,
    })
}

/// The prepared scene for `options` (validated by sdlc-ir first: preparation takes only a
/// validated scene), with `--fit`'s camera when it was asked for and found, and the warnings
/// of the preparation that was kept; the validation's errors when the IR is invalid.
#[allow(clippy::type_complexity)]
fn prepare_scene(
    scene: &sdlc_ir::Scene,
    options: &RenderOptions,
) -> Result<(prepare::Prepared, Option<FittedCamera>, Vec<Diagnostic>), Vec<Diagnostic>> {
    let (validated, diagnostics) = sdlc_ir::validated(scene, sdlc_span::FileId::default());
    let Some(validated) = validated else {
        return Err(diagnostics.into_iter().filter(|d| d.is_error()).collect());
    };
    let mut diagnostics = Vec::new();
    let camera = options.camera(scene);
    let mut prepared = prepare::prepare(validated, &camera, &mut diagnostics);
    let aspect = f64::from(options.width) / f64::from(options.height);
    let fit = if options.fit {
        prepare::fit_camera(&prepared, &camera, aspect)
    } else {
        None
    };
    let Some(fit) = fit else {
        return Ok((prepared, None, diagnostics));
    };
    // The render frame follows the eye: prepare again only when the fitted eye moves it.
    if prepare::render_origin(fit.eye) == prepared.origin {
        prepared.set_camera(&fit);
    } else {
        diagnostics.clear();
        prepared = prepare::prepare(validated, &fit, &mut diagnostics);
    }
    let fitted = FittedCamera {
        eye: fit.eye.to_array(),
        look: fit.look.to_array(),
    };
    Ok((prepared, Some(fitted), diagnostics))
}

/// What one unit of work (a row of pixels, or of the adaptive lattice) gives back: its
/// colours, its ray counts and how many of its samples were not finite.
type RowOut = (Vec<f64>, trace::Counts, u64);

/// The render's worker threads: a rayon pool of the asked size, or none when the system
/// refuses one (then the same work runs on the calling thread, and gives the same image).
struct Workers {
    pool: Option<rayon::ThreadPool>,
}

impl Workers {
    /// Starts `threads` workers (0: one per core) and waits until each has run once.
    fn start(threads: usize) -> Workers {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .ok();
        if let Some(p) = &pool {
            p.broadcast(|_| ());
        }
        Workers { pool }
    }

    /// Runs `f` on units `0..n` in parallel, each worker with its own scratch; the results
    /// in unit order.
    fn map(
        &self,
        n: u32,
        f: &(dyn Fn(&mut trace::TraceScratch, u32) -> RowOut + Sync),
    ) -> Vec<RowOut> {
        use rayon::prelude::*;
        let run = || -> Vec<RowOut> {
            (0..n)
                .into_par_iter()
                .map_init(trace::TraceScratch::default, f)
                .collect()
        };
        match &self.pool {
            Some(pool) => pool.install(run),
            None => {
                let mut scratch = trace::TraceScratch::default();
                (0..n).map(|u| f(&mut scratch, u)).collect()
            }
        }
    }
}

/// The traced region: linear colours row by row from the top, the ray counts and the number
/// of non-finite samples.
struct Traced {
    linear: Vec<f64>,
    counts: trace::Counts,
    nonfinite_samples: u64,
}

/// Traces the region of `options`: with adaptive sampling the (W+1)×(H+1) lattice of pixel
/// corners first (each shared by up to four pixels), then the rows, in a spread-out order
/// (see [`spread_order`]) so that the rows finished at any moment sample the whole image and
/// the progress estimate is the real rate, not the sky's.
fn trace_image(
    ctx: &trace::Ctx,
    options: &RenderOptions,
    needs: sdlc_ir::Needs,
    workers: &Workers,
    progress: &(dyn Fn(u32) + Sync),
) -> Traced {
    use std::sync::atomic::{AtomicU32, Ordering};
    let region = options.region();
    let (rw, rh) = (region.width(), region.height());
    let spp = options.spp.max(1);
    let mut counts = trace::Counts::default();
    let mut nonfinite_samples = 0;
    let adaptive = options.adaptive.filter(|_| !region.is_empty());
    // With the neighbour test the lattice and the level-0 samples also cover a one-pixel
    // margin around the region (inside the image), so that a tile's border pixels compare
    // themselves with the same neighbours as in the whole image.
    let outer = match adaptive {
        Some(a) if a.neighbours => region.grown(1, options.width, options.height),
        _ => region,
    };
    let mut gather = |out: Vec<RowOut>| -> Vec<Vec<f64>> {
        out.into_iter()
            .map(|(row, c, bad)| {
                counts.add(&c);
                nonfinite_samples += bad;
                row
            })
            .collect()
    };
    let lattice: Vec<Vec<[f64; 3]>> = match adaptive {
        Some(a) => lattice_rows(ctx, options, needs, workers, &a, outer, &mut gather),
        None => Vec::new(),
    };
    let level0: Vec<Vec<adaptive::Level0>> = match adaptive {
        Some(a) if a.neighbours => gather(workers.map(outer.height(), &|scratch, r| match (
            lattice.get(r as usize),
            lattice.get(r as usize + 1),
        ) {
            (Some(upper), Some(lower)) => {
                let unit = Unit::Level0(a, outer, outer.y0 + r, upper, lower);
                render_row(ctx, options, needs, unit, scratch)
            }
            _ => (Vec::new(), trace::Counts::default(), 0),
        }))
        .into_iter()
        .map(|row| {
            row.chunks_exact(LEVEL0_WORDS)
                .map(|v| unpack_level0(&a, v))
                .collect()
        })
        .collect(),
        _ => Vec::new(),
    };
    // The lattice rows of the region's pixels start at corner `region.x0`, `dx` into the
    // (possibly wider) rows computed.
    let (dx, dy) = ((region.x0 - outer.x0) as usize, region.y0 - outer.y0);
    let order = spread_order(rh);
    let done = AtomicU32::new(0);
    let row_fn = |scratch: &mut trace::TraceScratch, u: u32| -> RowOut {
        let r = order.get(u as usize).copied().unwrap_or(u);
        let j = region.y0 + r;
        let k = (r + dy) as usize;
        let unit = match (adaptive, lattice.get(k), lattice.get(k + 1)) {
            (Some(a), Some(upper), Some(lower)) => {
                let around = adaptive::Around::of(&level0, k, outer.x0);
                let span = dx..=dx + region.width() as usize;
                let (upper, lower) = (
                    upper.get(span.clone()).unwrap_or(&[]),
                    lower.get(span).unwrap_or(&[]),
                );
                Unit::Adaptive(a, region, j, (upper, lower), around)
            }
            _ => Unit::Row(spp, region, j),
        };
        let r = render_row(ctx, options, needs, unit, scratch);
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        progress(n);
        r
    };
    let rows = if region.is_empty() {
        Vec::new()
    } else {
        workers.map(rh, &row_fn)
    };
    // Back into image order; the sums are of integers, so the order does not change them.
    let mut by_row: Vec<Option<Vec<f64>>> = vec![None; rows.len()];
    for (u, (row, c, bad)) in rows.into_iter().enumerate() {
        counts.add(&c);
        nonfinite_samples += bad;
        if let Some(slot) = order.get(u).and_then(|&r| by_row.get_mut(r as usize)) {
            *slot = Some(row);
        }
    }
    let mut linear = Vec::with_capacity(rw as usize * rh as usize * 3);
    for row in by_row.into_iter().flatten() {
        linear.extend_from_slice(&row);
    }
    Traced {
        linear,
        counts,
        nonfinite_samples,
    }
}

/// The rows `0..n` in the order of the bit-reversed counter (0, n/2, n/4, 3n/4, …): every
/// prefix of it is spread evenly over the image, so the average cost of the rows finished so
/// far estimates the whole image's. A permutation of `0..n`.
fn spread_order(n: u32) -> Vec<u32> {
    let bits = u32::BITS - n.saturating_sub(1).leading_zeros();
    (0..1u64 << bits)
        .map(|i| {
            if bits == 0 {
                0
            } else {
                (i as u32).reverse_bits() >> (32 - bits)
            }
        })
        .filter(|&r| r < n)
        .collect()
}

/// A linear colour component to a byte: round(255·c) after clamping to [0, 1], halves away
/// from zero (docs/language.md §5); NaN gives 0.
pub fn to_byte(c: f64) -> u8 {
    if c.is_nan() {
        return 0;
    }
    // `f64::round` without SSE4.1 (the baseline target) is a libm call; this is the same
    // rounding for v in [0, 255]: `v - trunc(v)` is exact there.
    let v = 255.0 * c.clamp(0.0, 1.0);
    let whole = v as u8;
    if v - f64::from(whole) >= 0.5 {
        whole + 1
    } else {
        whole
    }
}

/// The features the render loop must handle: the IR's stored `needs` widened by
/// [`sdlc_ir::Needs::of`] the scene, so a hand-written IR with a wrong summary still renders
/// correctly; with depth 0 no secondary ray is traced, whatever the summary says.
/// The adaptive sampler's corner lattice rows `outer.y0..=outer.y1`, each over the corners
/// `outer.x0..=outer.x1`, traced in parallel. With [`adaptive::AdaptiveOptions::sparse_rows`]
/// the even rows (and the image's last) come first, from one row further up or down where
/// `outer` starts or ends on an odd row, and then the odd rows between them.
fn lattice_rows(
    ctx: &trace::Ctx,
    options: &RenderOptions,
    needs: sdlc_ir::Needs,
    workers: &Workers,
    a: &adaptive::AdaptiveOptions,
    outer: Region,
    gather: &mut dyn FnMut(Vec<RowOut>) -> Vec<Vec<f64>>,
) -> Vec<Vec<[f64; 3]>> {
    let colours = |row: Vec<f64>| -> Vec<[f64; 3]> {
        row.chunks_exact(3).map(|v| [v[0], v[1], v[2]]).collect()
    };
    let quarter = a.sparse && a.sparse_rows;
    let (y0, y1) = if quarter {
        (
            outer.y0 & !1,
            (outer.y1 + (outer.y1 & 1)).min(options.height),
        )
    } else {
        (outer.y0, outer.y1)
    };
    let direct = |cy: u32| !quarter || cy.is_multiple_of(2) || cy == options.height;
    let mut rows: Vec<Vec<[f64; 3]>> = gather(workers.map(y1 - y0 + 1, &|scratch, k| {
        let cy = y0 + k;
        if direct(cy) {
            render_row(ctx, options, needs, Unit::Lattice(outer, cy), scratch)
        } else {
            (Vec::new(), trace::Counts::default(), 0)
        }
    }))
    .into_iter()
    .map(colours)
    .collect();
    if quarter {
        let odd: Vec<u32> = (y0..=y1).filter(|&cy| !direct(cy)).collect();
        let between = gather(workers.map(odd.len() as u32, &|scratch, i| {
            let cy = odd.get(i as usize).copied().unwrap_or(y0);
            let k = (cy - y0) as usize;
            match (k.checked_sub(1).and_then(|k| rows.get(k)), rows.get(k + 1)) {
                (Some(above), Some(below)) => {
                    let unit = Unit::LatticeBetween(*a, outer, cy, (above, below));
                    render_row(ctx, options, needs, unit, scratch)
                }
                _ => (Vec::new(), trace::Counts::default(), 0),
            }
        }));
        for (cy, row) in odd.into_iter().zip(between) {
            if let Some(slot) = rows.get_mut((cy - y0) as usize) {
                *slot = colours(row);
            }
        }
    }
    rows.drain(..(outer.y0 - y0) as usize);
    rows.truncate(outer.height() as usize + 1);
    rows
}

fn effective_needs(scene: &sdlc_ir::Scene) -> sdlc_ir::Needs {
    let mut n = scene.needs.union(sdlc_ir::Needs::of(scene));
    let secondary = scene.settings.max_recursion_depth > 0;
    n.reflection &= secondary;
    n.refraction &= secondary;
    n
}

/// What one call of the render loop covers.
#[derive(Clone, Copy)]
enum Unit<'a> {
    /// The region's pixels of row `j` with `spp` samples a pixel.
    Row(u32, Region, u32),
    /// Row `cy` of the adaptive sampler's pixel-corner lattice: the region's corners
    /// (`width + 1` colours).
    Lattice(Region, u32),
    /// Odd row `cy` of the lattice, from the even rows above and below it
    /// ([`adaptive::lattice_row_between`]).
    LatticeBetween(
        adaptive::AdaptiveOptions,
        Region,
        u32,
        (&'a [[f64; 3]], &'a [[f64; 3]]),
    ),
    /// The level-0 samples of the region's pixels of row `j` from its upper and lower lattice
    /// rows, packed by [`pack_level0`].
    Level0(
        adaptive::AdaptiveOptions,
        Region,
        u32,
        &'a [[f64; 3]],
        &'a [[f64; 3]],
    ),
    /// The region's pixels of row `j`, adaptively sampled from its upper and lower lattice rows
    /// (each starting at the region's first corner) and, with the neighbour test, the level-0
    /// rows around it.
    Adaptive(
        adaptive::AdaptiveOptions,
        Region,
        u32,
        (&'a [[f64; 3]], &'a [[f64; 3]]),
        Option<adaptive::Around<'a>>,
    ),
}

/// Words of one packed [`adaptive::Level0`]: flat colour, centre (zero when there is none),
/// and 1 or 0 for contrasty. The render loop returns rows of `f64`s, so the level-0 pass
/// packs its results into them.
const LEVEL0_WORDS: usize = 7;

fn pack_level0(l: &adaptive::Level0, out: &mut Vec<f64>) {
    out.extend_from_slice(&l.flat);
    out.extend_from_slice(&l.centre.unwrap_or([0.0; 3]));
    out.push(if l.contrasty { 1.0 } else { 0.0 });
}

fn unpack_level0(a: &adaptive::AdaptiveOptions, v: &[f64]) -> adaptive::Level0 {
    let at = |i: usize| v.get(i).copied().unwrap_or(0.0);
    adaptive::Level0 {
        flat: [at(0), at(1), at(2)],
        centre: a.centre.then(|| [at(3), at(4), at(5)]),
        contrasty: at(6) != 0.0,
    }
}

fn render_row(
    ctx: &trace::Ctx,
    options: &RenderOptions,
    needs: sdlc_ir::Needs,
    unit: Unit<'_>,
    scratch: &mut trace::TraceScratch,
) -> (Vec<f64>, trace::Counts, u64) {
    macro_rules! whitted {
        ($($r:literal $t:literal $s:literal $x:literal),*) => {
            match (needs.reflection, needs.refraction, needs.shadows, needs.textures) {
                $(($r, $t, $s, $x) => row_loop(ctx, options, unit, scratch, |ctx, o, d, bg, scratch, counts| {
                    trace::radiance::<$r, $t, $s, $x>(ctx, o, d, bg, scratch, counts)
                }),)*
            }
        };
    }
    match options.integrator {
        Integrator::Whitted => whitted!(
            false false false false, false false false true, false false true false, false false true true,
            false true false false, false true false true, false true true false, false true true true,
            true false false false, true false false true, true false true false, true false true true,
            true true false false, true true false true, true true true false, true true true true
        ),
        Integrator::Normals => row_loop(
            ctx,
            options,
            unit,
            scratch,
            |ctx, o, d, _, scratch, counts| {
                let _ = counts;
                match trace::first_hit(ctx, o, d, scratch) {
                    Some((n, _)) => (n + glam::DVec3::ONE) * 0.5,
                    None => glam::DVec3::ZERO,
                }
            },
        ),
        Integrator::Depth => row_loop(
            ctx,
            options,
            unit,
            scratch,
            |ctx, o, d, _, scratch, counts| {
                let _ = counts;
                match trace::first_hit(ctx, o, d, scratch) {
                    Some((_, t)) => {
                        let f = ctx.scene.camera.focus;
                        glam::DVec3::splat(f / (f + t))
                    }
                    None => glam::DVec3::ZERO,
                }
            },
        ),
    }
}

#[inline]
fn row_loop<F>(
    ctx: &trace::Ctx,
    options: &RenderOptions,
    unit: Unit<'_>,
    scratch: &mut trace::TraceScratch,
    mut shade: F,
) -> (Vec<f64>, trace::Counts, u64)
where
    F: FnMut(
        &trace::Ctx,
        glam::DVec3,
        glam::DVec3,
        glam::DVec3,
        &mut trace::TraceScratch,
        &mut trace::Counts,
    ) -> glam::DVec3,
{
    let (w, h) = (options.width, options.height);
    let cam = ctx.scene.camera;
    let mut counts = trace::Counts::default();
    let mut bad = 0u64;
    // The adaptive sampler's per-sample closure: a camera ray through image point (px+sx, py+sy).
    macro_rules! radiance {
        () => {
            |px: u32, py: u32, sx: f64, sy: f64| -> [f64; 3] {
                let (x, y) = (px as f64 + sx, py as f64 + sy);
                let d = cam.direction(x, y, w as f64, h as f64);
                counts.primary += 1;
                let c = shade(ctx, cam.eye, d, ctx.backdrop.at(x, y), scratch, &mut counts);
                if c.is_finite() {
                    [c.x, c.y, c.z]
                } else {
                    bad += 1;
                    [0.0; 3]
                }
            }
        };
    }
    let (spp, region, j) = match unit {
        Unit::Row(spp, region, j) => (spp, region, j),
        Unit::Lattice(region, cy) => {
            let a = options.adaptive.unwrap_or_default();
            let row = adaptive::lattice_row_with(&a, region.x0, region.x1, cy, &mut radiance!());
            return (row.into_iter().flatten().collect(), counts, bad);
        }
        Unit::LatticeBetween(a, region, cy, rows) => {
            let row = adaptive::lattice_row_between(&a, region.x0, cy, rows, &mut radiance!());
            return (row.into_iter().flatten().collect(), counts, bad);
        }
        Unit::Level0(a, region, j, upper, lower) => {
            let row = adaptive::level0_row(
                &a,
                options.seed,
                region.x0,
                j,
                upper,
                lower,
                &mut radiance!(),
            );
            let mut out = Vec::with_capacity(row.len() * LEVEL0_WORDS);
            for l in &row {
                pack_level0(l, &mut out);
            }
            return (out, counts, bad);
        }
        Unit::Adaptive(a, region, j, (upper, lower), around) => {
            let seed = options.seed;
            let px = match around {
                Some(around) => adaptive::render_row_neighbours(
                    &a,
                    seed,
                    region.x0,
                    j,
                    (upper, lower),
                    around,
                    &mut radiance!(),
                ),
                None => {
                    adaptive::render_row(&a, seed, region.x0, j, upper, lower, &mut radiance!())
                }
            };
            return (px.iter().flat_map(|p| p.color).collect(), counts, bad);
        }
    };
    let mut row = Vec::with_capacity(region.width() as usize * 3);
    let mut samples = Vec::with_capacity(spp as usize);
    let inv = 1.0 / spp as f64;
    let filter = options.filter;
    for i in region.x0..region.x1 {
        sampler::pixel_samples(options.sampler, spp, options.seed, i, j, &mut samples);
        let (mut sum, mut weights) = (glam::DVec3::ZERO, 0.0);
        for &(sx, sy) in &samples {
            let (sx, sy, wt) = filter.place(sx, sy);
            let (x, y) = (i as f64 + sx, j as f64 + sy);
            let d = cam.direction(x, y, w as f64, h as f64);
            counts.primary += 1;
            let c = shade(ctx, cam.eye, d, ctx.backdrop.at(x, y), scratch, &mut counts);
            if c.is_finite() {
                // The box filter's weights are all 1: its sum is the plain sum, bit for bit.
                sum += c * wt;
                weights += wt;
            } else {
                bad += 1;
            }
        }
        let c = match filter {
            film::filter::Filter::Box => sum * inv,
            _ if weights > 0.0 => sum / weights,
            _ => glam::DVec3::ZERO,
        };
        row.extend_from_slice(&[c.x, c.y, c.z]);
    }
    (row, counts, bad)
}

#[cfg(test)]
mod tests {
    use super::spread_order;

    #[test]
    fn spread_order_is_a_permutation_whose_prefixes_spread_out() {
        for n in [0u32, 1, 2, 3, 7, 120, 480, 1000] {
            let order = spread_order(n);
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..n).collect::<Vec<_>>(), "n = {n}");
        }
        assert_eq!(spread_order(8), [0, 4, 2, 6, 1, 5, 3, 7]);
        // The first eighth of 480 rows reaches every eighth of the image.
        let first: Vec<u32> = spread_order(480).into_iter().take(60).collect();
        for band in 0..8 {
            assert!(first.iter().any(|&r| r / 60 == band), "band {band}");
        }
    }
}
