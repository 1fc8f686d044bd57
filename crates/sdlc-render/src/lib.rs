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
mod frame;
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
    // The worker threads are started (and warmed up) before the trace clock starts; the
    // preparation runs on them (the BVH builds its big subtrees in parallel).
    let workers = frame::Workers::start(options.threads);
    let (prepared, fitted, diagnostics) = workers.install(|| prepare_scene(scene, options))?;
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
    let prepare_seconds = start.elapsed().as_secs_f64();

    let start = std::time::Instant::now();
    // On a worker, so that the passes of the frame (the adaptive sampler's lattice rows, the
    // pixel rows) are handed to the pool once, not each pass from the calling thread and
    // back: at 320×240 a pass takes a few milliseconds.
    let traced = workers.install(|| frame::trace_image(&ctx, options, needs, &workers, progress));
    let trace_seconds = start.elapsed().as_secs_f64();

    let region = options.region();
    let rgb = workers.bytes(&traced.linear, options.encoding);
    // Freeing a big scene's records takes a while (16,401 objects: 3.8 M instructions); a
    // worker does it while the caller encodes the image.
    workers.release(prepared);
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
    // The validation's errors; it leaves singular transforms to the preparation, which
    // inverts every transform and warns about those (at the object).
    let validated = sdlc_ir::Validated::new(scene)?;
    let mut diagnostics = Vec::new();
    let camera = options.camera(scene);
    let mut prepared = prepare::prepare(&validated, &camera, &mut diagnostics);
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
        prepared = prepare::prepare(&validated, &fit, &mut diagnostics);
    }
    let fitted = FittedCamera {
        eye: fit.eye.to_array(),
        look: fit.look.to_array(),
    };
    Ok((prepared, Some(fitted), diagnostics))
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
fn effective_needs(scene: &sdlc_ir::Scene) -> sdlc_ir::Needs {
    let mut n = scene.needs.union(sdlc_ir::Needs::of(scene));
    let secondary = scene.settings.max_recursion_depth > 0;
    n.reflection &= secondary;
    n.refraction &= secondary;
    n
}
