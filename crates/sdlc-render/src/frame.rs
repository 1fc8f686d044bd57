//! Tracing one frame: the render's worker threads, the adaptive sampler's passes (the
//! corner lattice, its odd rows on a quarter lattice, the level-0 samples the neighbour test
//! compares) and the row loop that shades every pixel of the region.

use crate::film::{self, adaptive, sampler};
use crate::integrator::trace;
use crate::{Integrator, Region, RenderOptions};

/// What one unit of work (a row of pixels, or of the adaptive lattice) gives back: its
/// colours, its ray counts and how many of its samples were not finite.
type RowOut = (Vec<f64>, trace::Counts, u64);

/// A unit of the final pass that writes its colours in place ([`Workers::map_into`]): the
/// scratch, the unit and its slot of the image in; its ray counts and non-finite samples out.
type IntoFn<'a> =
    dyn Fn(&mut trace::TraceScratch, u32, &mut [f64]) -> (trace::Counts, u64) + Sync + 'a;

/// The render's worker threads: a rayon pool of the asked size, or none when the system
/// refuses one (then the same work runs on the calling thread, and gives the same image).
pub(crate) struct Workers {
    pool: Option<rayon::ThreadPool>,
}

impl Workers {
    /// Starts `threads` workers (0: one per core) and waits until each has run once.
    pub(crate) fn start(threads: usize) -> Workers {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .ok();
        if let Some(p) = &pool {
            p.broadcast(|_| ());
        }
        Workers { pool }
    }

    /// Runs `f` on one of the workers, so that rayon's `join` in it uses them; here, on the
    /// calling thread, without workers or with only one (nothing to share, and handing the
    /// work over and back costs two wake-ups).
    pub(crate) fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(pool) if pool.current_num_threads() > 1 => pool.install(f),
            _ => f(),
        }
    }

    /// Whether there are several workers to share work between.
    fn shared(&self) -> bool {
        self.pool
            .as_ref()
            .is_some_and(|p| p.current_num_threads() > 1)
    }

    /// The bytes of linear colours `linear` in `encoding`, converted in parallel.
    pub(crate) fn bytes(&self, linear: &[f64], encoding: film::encoding::Encoding) -> Vec<u8> {
        use rayon::prelude::*;
        const CHUNK: usize = 1 << 15;
        let mut out = vec![0u8; linear.len()];
        if !self.shared() {
            encoding.write_bytes(linear, &mut out);
            return out;
        }
        self.install(|| {
            out.par_chunks_mut(CHUNK)
                .zip(linear.par_chunks(CHUNK))
                .for_each(|(o, l)| encoding.write_bytes(l, o));
        });
        out
    }

    /// Drops `value` on a worker while the caller goes on (here, without workers).
    pub(crate) fn release<T: Send + 'static>(&self, value: T) {
        match &self.pool {
            Some(pool) => pool.spawn(move || drop(value)),
            None => drop(value),
        }
    }

    /// Runs `f` on units `0..slots.len()` in parallel, each worker with its own scratch,
    /// unit `u` writing its colours into `slots[u]`; the ray counts and non-finite samples of
    /// each unit, in unit order.
    fn map_into(&self, slots: Vec<&mut [f64]>, f: &IntoFn) -> Vec<(trace::Counts, u64)> {
        use rayon::prelude::*;
        let run = |slots: Vec<&mut [f64]>| -> Vec<(trace::Counts, u64)> {
            slots
                .into_par_iter()
                .enumerate()
                .map_init(trace::TraceScratch::default, |scratch, (u, slot)| {
                    f(scratch, u as u32, slot)
                })
                .collect()
        };
        match &self.pool {
            Some(pool) => pool.install(|| run(slots)),
            None => {
                let mut scratch = trace::TraceScratch::default();
                slots
                    .into_iter()
                    .enumerate()
                    .map(|(u, slot)| f(&mut scratch, u as u32, slot))
                    .collect()
            }
        }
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
pub(crate) struct Traced {
    pub(crate) linear: Vec<f64>,
    pub(crate) counts: trace::Counts,
    pub(crate) nonfinite_samples: u64,
}

/// Traces the region of `options`: with adaptive sampling the (W+1)×(H+1) lattice of pixel
/// corners first (each shared by up to four pixels), then the rows, in a spread-out order
/// (see [`spread_order`]) so that the rows finished at any moment sample the whole image and
/// the progress estimate is the real rate, not the sky's.
pub(crate) fn trace_image(
    ctx: &trace::Ctx,
    options: &RenderOptions,
    needs: sdlc_ir::Needs,
    workers: &Workers,
    progress: &(dyn Fn(u32) + Sync),
) -> Traced {
    use std::sync::atomic::{AtomicU32, Ordering};
    let region = options.region();
    let rh = region.height();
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
    // The image, written row by row in place by the workers: no per-row buffers kept and then
    // joined (for 640×480, a second 7.4 MB of fresh pages). Its pages are zero until a row
    // writes them. Unit `u` is row `order[u]`.
    let row_len = 3 * region.width() as usize;
    let mut linear = vec![0.0; row_len * rh as usize];
    let slots: Vec<&mut [f64]> = if row_len == 0 {
        Vec::new()
    } else {
        let mut by_row: Vec<Option<&mut [f64]>> = linear.chunks_mut(row_len).map(Some).collect();
        order
            .iter()
            .filter_map(|&r| by_row.get_mut(r as usize).and_then(Option::take))
            .collect()
    };
    let row_fn = |scratch: &mut trace::TraceScratch, u: u32, slot: &mut [f64]| {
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
        let (row, c, bad) = render_row(ctx, options, needs, unit, scratch);
        let n = row.len().min(slot.len());
        slot[..n].copy_from_slice(&row[..n]);
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        progress(n);
        (c, bad)
    };
    // The sums are of integers, so the order does not change them.
    for (c, bad) in workers.map_into(slots, &row_fn) {
        counts.add(&c);
        nonfinite_samples += bad;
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
        // The debugging integrators colour the first hit: its normal, or its distance.
        Integrator::Normals | Integrator::Depth => {
            let depth = options.integrator == Integrator::Depth;
            let focus = ctx.scene.camera.focus;
            row_loop(
                ctx,
                options,
                unit,
                scratch,
                |ctx, o, d, _, scratch, _| match trace::first_hit(ctx, o, d, scratch) {
                    Some((_, t)) if depth => glam::DVec3::splat(focus / (focus + t)),
                    Some((n, _)) => (n + glam::DVec3::ONE) * 0.5,
                    None => glam::DVec3::ZERO,
                },
            )
        }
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
    let mut sample_buf = Vec::with_capacity(spp as usize);
    let inv = 1.0 / spp as f64;
    let filter = options.filter;
    // One sample a pixel is its centre, for every sampler (`sampler::pixel_samples`).
    let centre = [(0.5, 0.5)];
    for i in region.x0..region.x1 {
        let samples: &[(f64, f64)] = if spp <= 1 {
            &centre
        } else {
            sampler::pixel_samples(options.sampler, spp, options.seed, i, j, &mut sample_buf);
            &sample_buf
        };
        let (mut sum, mut weights) = (glam::DVec3::ZERO, 0.0);
        for &(sx, sy) in samples {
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
