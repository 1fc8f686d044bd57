//! One pixel's refinement: the level-0 decision and POV-Ray-style recursive subdivision
//! ([`Pattern::Grid`]), or the hand-over to [`super::sobol`].

use super::sobol::refine_sobol;
use super::*;

/// Points of the finest lattice along a pixel side: `2^MAX_DEPTH + 1`.
const LATTICE: usize = (1 << MAX_DEPTH) + 1;

/// A square of the pixel awaiting a decision: top-left lattice point `(i, j)` (in units of
/// `2^-MAX_DEPTH` pixel, `j` growing downwards like image rows), side `size` lattice units,
/// subdivision `level` (1 = a quarter of the pixel), and its corner samples ordered top-left,
/// top-right, bottom-left, bottom-right.
#[derive(Clone, Copy)]
struct Square {
    i: usize,
    j: usize,
    size: usize,
    level: u32,
    corners: [[f64; 3]; 4],
}

/// Stack capacity: a depth-first walk holds at most 3 siblings per level plus the current one.
const STACK: usize = 3 * MAX_DEPTH as usize + 4;

/// A pixel's level-0 samples (its four shared corners and, with [`AdaptiveOptions::centre`],
/// its own centre) and what they decide.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level0 {
    /// The centre sample, if the options take one.
    pub centre: Option<[f64; 3]>,
    /// The pixel's colour if it is not refined: the mean of its corners, or the mean of that
    /// and the centre.
    pub flat: [f64; 3],
    /// Whether the pixel's own samples call for refinement.
    pub contrasty: bool,
}

/// The options as the sampler uses them: depth clamped to [`MAX_DEPTH`], jitter to [0, 1],
/// a NaN or negative threshold read as 0.
#[derive(Clone, Copy)]
pub(super) struct Settings {
    pub(super) max_depth: u32,
    pub(super) jitter: f64,
    pub(super) threshold: f64,
    /// [`Pattern::Sobol`]'s floor of Sobol levels every pixel takes (0 for the grid).
    pub(super) floor: u32,
}

impl Settings {
    pub(super) fn of(options: &AdaptiveOptions) -> Settings {
        let max_depth = options.max_depth.min(MAX_DEPTH);
        Settings {
            max_depth,
            jitter: if options.jitter.is_finite() {
                options.jitter.clamp(0.0, 1.0)
            } else {
                0.0
            },
            threshold: if options.threshold.is_nan() {
                0.0
            } else {
                options.threshold.max(0.0)
            },
            floor: if options.pattern == Pattern::Sobol {
                options.min_depth.min(max_depth)
            } else {
                0
            },
        }
    }
}

/// The position in pixel `(px, py)` of lattice point `(i, j)` (units of `2^-MAX_DEPTH` pixel):
/// its nominal place, jittered by up to ±jitter·h/2 where h is the spacing of the coarsest
/// level the point belongs to, seeded by the point alone (so whichever square asks first, the
/// value is the same), and kept inside the pixel.
fn lattice_point(seed: u64, px: u32, py: u32, (i, j): (usize, usize), jitter: f64) -> (f64, f64) {
    let n = LATTICE - 1;
    let tz = (i | j | (1 << MAX_DEPTH)).trailing_zeros();
    let h = f64::from(1u32 << tz) / n as f64;
    let index = (i * LATTICE + j) as u32;
    let (u, v) = hash2(seed, px, py, MAX_DEPTH - tz.min(MAX_DEPTH), index);
    let x = i as f64 / n as f64 + (u - 0.5) * jitter * h;
    let y = j as f64 / n as f64 + (v - 0.5) * jitter * h;
    let lim = 1.0 - f64::EPSILON;
    (x.clamp(0.0, lim), y.clamp(0.0, lim))
}

/// The level-0 samples of pixel `(px, py)` given its four lattice corner samples (ordered as
/// in [`sample_pixel`]): the centre (traced here) and the decision of the pixel's own samples.
pub fn level0<F>(
    options: &AdaptiveOptions,
    seed: u64,
    px: u32,
    py: u32,
    corners: [[f64; 3]; 4],
    radiance: &mut F,
) -> Level0
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let set = Settings::of(options);
    let corners = corners.map(sanitize);
    let half = (LATTICE - 1) / 2;
    let centre = options.centre.then(|| {
        let (x, y) = lattice_point(seed, px, py, (half, half), set.jitter);
        sanitize(radiance(px, py, x, y))
    });
    let [tl, tr, bl, br] = corners;
    let (flat, own) = match centre {
        Some(m) => {
            let mut color = mean4(&corners);
            for c in &mut color {
                *c *= 0.5;
            }
            add_scaled(&mut color, m, 0.5);
            (color, contrast(&[tl, tr, bl, br, m]))
        }
        None => (mean4(&corners), contrast(&corners)),
    };
    Level0 {
        centre,
        flat,
        contrasty: set.floor > 0 || (set.max_depth > 0 && own > set.threshold),
    }
}

/// Samples pixel `(px, py)` given its four lattice corner samples, ordered top-left `(px, py)`,
/// top-right `(px+1, py)`, bottom-left `(px, py+1)`, bottom-right `(px+1, py+1)` (image rows grow
/// downwards, as the closure's `py`): [`level0`], then [`refine`] if the pixel is contrasty.
///
/// `radiance(px, py, sx, sy)` returns the colour of the camera ray through image-plane point
/// `(px + sx, py + sy)` in pixel units (pixel `(px, py)` covers `[px, px+1) × [py, py+1)`);
/// here `sx, sy ∈ [0, 1)`.
pub fn sample_pixel<F>(
    options: &AdaptiveOptions,
    seed: u64,
    px: u32,
    py: u32,
    corners: [[f64; 3]; 4],
    radiance: &mut F,
) -> PixelResult
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let first = level0(options, seed, px, py, corners, radiance);
    if first.contrasty {
        refine(options, seed, px, py, corners, &first, radiance)
    } else {
        PixelResult {
            color: first.flat,
            samples: u32::from(first.centre.is_some()),
        }
    }
}

/// Refines pixel `(px, py)` whatever its level-0 samples `first` say (at depth 0, or with
/// nothing to refine, it is `first.flat`): by [`Pattern::Grid`]'s square subdivision or
/// [`Pattern::Sobol`]'s rounds. Refinement points shared by neighbouring squares of the pixel
/// are evaluated once (a per-pixel cache on the finest lattice). The result's sample count
/// includes the centre.
pub fn refine<F>(
    options: &AdaptiveOptions,
    seed: u64,
    px: u32,
    py: u32,
    corners: [[f64; 3]; 4],
    first: &Level0,
    radiance: &mut F,
) -> PixelResult
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let Settings {
        max_depth,
        jitter,
        threshold,
        floor,
    } = Settings::of(options);
    let corners = corners.map(sanitize);
    let centre = first.centre;
    let mut samples = u32::from(centre.is_some());
    if max_depth == 0 {
        return PixelResult {
            color: first.flat,
            samples,
        };
    }
    let n = LATTICE - 1;
    let half = n / 2;
    let [tl, tr, bl, br] = corners;
    let mut shoot = |i: usize, j: usize| -> [f64; 3] {
        let (x, y) = lattice_point(seed, px, py, (i, j), jitter);
        samples += 1;
        sanitize(radiance(px, py, x, y))
    };
    if options.pattern == Pattern::Sobol {
        let level0: Vec<[f64; 3]> = corners.iter().chain(&centre).copied().collect();
        let color = refine_sobol(
            seed,
            (px, py),
            (floor, max_depth),
            threshold,
            &level0,
            &mut |x, y| {
                samples += 1;
                let lim = 1.0 - f64::EPSILON;
                sanitize(radiance(px, py, x.clamp(0.0, lim), y.clamp(0.0, lim)))
            },
        );
        return PixelResult { color, samples };
    }

    let mut cache = [[None::<[f64; 3]>; LATTICE]; LATTICE];
    let mut put = |i: usize, j: usize, c: [f64; 3]| {
        if let Some(slot) = cache.get_mut(i).and_then(|col| col.get_mut(j)) {
            *slot = Some(c);
        }
    };
    put(0, 0, tl);
    put(n, 0, tr);
    put(0, n, bl);
    put(n, n, br);
    if let Some(m) = centre {
        put(half, half, m);
    }
    let mut get = |i: usize, j: usize| -> [f64; 3] {
        match cache.get(i).and_then(|col| col.get(j)).copied().flatten() {
            Some(c) => c,
            None => {
                let c = shoot(i, j);
                if let Some(slot) = cache.get_mut(i).and_then(|col| col.get_mut(j)) {
                    *slot = Some(c);
                }
                c
            }
        }
    };

    let mut stack = [Square {
        i: 0,
        j: 0,
        size: 0,
        level: 0,
        corners: [[0.0; 3]; 4],
    }; STACK];
    stack[0] = Square {
        i: 0,
        j: 0,
        size: n,
        level: 0,
        corners,
    };
    let mut len = 1usize;
    let mut color = [0.0; 3];
    let pixel_area = (n * n) as f64;
    while len > 0 {
        len -= 1;
        let Some(sq) = stack.get(len).copied() else {
            break;
        };
        let area = (sq.size * sq.size) as f64 / pixel_area;
        // The pixel itself (level 0) was found contrasty above; deeper squares test their own
        // corners.
        let refine = sq.level == 0 || (sq.level < max_depth && contrast(&sq.corners) > threshold);
        if !refine || sq.size < 2 {
            add_scaled(&mut color, mean4(&sq.corners), area);
            continue;
        }
        let h = sq.size / 2;
        let (i0, j0) = (sq.i, sq.j);
        let [a, b, c, d] = sq.corners;
        let m = get(i0 + h, j0 + h);
        let t = get(i0 + h, j0);
        let l = get(i0, j0 + h);
        let r = get(i0 + sq.size, j0 + h);
        let bo = get(i0 + h, j0 + sq.size);
        let lvl = sq.level + 1;
        let child = |i, j, corners| Square {
            i,
            j,
            size: h,
            level: lvl,
            corners,
        };
        for ch in [
            child(i0, j0, [a, t, l, m]),
            child(i0 + h, j0, [t, b, m, r]),
            child(i0, j0 + h, [l, m, c, bo]),
            child(i0 + h, j0 + h, [m, r, bo, d]),
        ] {
            match stack.get_mut(len) {
                Some(slot) => {
                    *slot = ch;
                    len += 1;
                }
                // Cannot happen with STACK = 3·MAX_DEPTH + 4; if it did, the square is kept
                // unrefined rather than lost.
                None => add_scaled(&mut color, mean4(&ch.corners), (h * h) as f64 / pixel_area),
            }
        }
    }
    PixelResult { color, samples }
}
