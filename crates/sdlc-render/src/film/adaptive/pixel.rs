//! One pixel's refinement: the level-0 decision and POV-Ray-style recursive subdivision
//! ([`Pattern::Grid`]), or the hand-over to [`super::sobol`].

use super::sobol::refine_sobol;
use super::*;

/// Points of the finest lattice along a pixel side: `2^MAX_DEPTH + 1`.
const LATTICE: usize = (1 << MAX_DEPTH) + 1;

/// A square of the pixel awaiting a decision: top-left lattice point `(i, j)` (in units of
/// `2^-MAX_DEPTH` pixel, `j` growing downwards like image rows), side `size` lattice units,
/// subdivision `level` (1 = a quarter of the pixel). Its corner samples are in the pixel's
/// [`Cache`] (every square's corners are evaluated before the square is made), so a square is
/// four bytes and the stack of them costs nothing to set up.
#[derive(Clone, Copy, Default)]
struct Square {
    i: u8,
    j: u8,
    size: u8,
    level: u8,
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

/// The options as the sampler uses them, worked out once a row rather than once a pixel:
/// depth clamped to [`MAX_DEPTH`], jitter to [0, 1], a NaN or negative threshold read as 0.
#[derive(Clone, Copy)]
pub(super) struct Settings {
    pub(super) max_depth: u32,
    pub(super) jitter: f64,
    pub(super) threshold: f64,
    /// [`Pattern::Sobol`]'s floor of Sobol levels every pixel takes (0 for the grid).
    pub(super) floor: u32,
    /// [`AdaptiveOptions::centre`].
    pub(super) centre: bool,
    /// Whether the pattern is [`Pattern::Sobol`].
    pub(super) sobol: bool,
}

impl Settings {
    pub(super) fn of(options: &AdaptiveOptions) -> Settings {
        let max_depth = options.max_depth.min(MAX_DEPTH);
        let sobol = options.pattern == Pattern::Sobol;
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
            floor: if sobol {
                options.min_depth.min(max_depth)
            } else {
                0
            },
            centre: options.centre,
            sobol,
        }
    }
}

/// A pixel's four lattice corner samples, ordered top-left, top-right, bottom-left,
/// bottom-right, where they are (in the lattice rows: copying them costs more than the
/// pixel's own arithmetic); finite (the lattice rows are [`sanitize`]d when traced).
pub(super) type Corners<'a> = [&'a [f64; 3]; 4];

/// The position in pixel `(px, py)` of lattice point `(i, j)` (units of `2^-MAX_DEPTH` pixel):
/// its nominal place, jittered by up to ±jitter·h/2 where h is the spacing of the coarsest
/// level the point belongs to, seeded by the point alone (so whichever square asks first, the
/// value is the same), and kept inside the pixel.
fn lattice_point(seed: u64, px: u32, py: u32, (i, j): (usize, usize), jitter: f64) -> (f64, f64) {
    let n = LATTICE - 1;
    let lim = 1.0 - f64::EPSILON;
    let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
    // Without jitter the offset below is a zero, which leaves the nominal place as it is:
    // the hash would be wasted.
    if jitter == 0.0 {
        return (x.clamp(0.0, lim), y.clamp(0.0, lim));
    }
    let tz = (i | j | (1 << MAX_DEPTH)).trailing_zeros();
    let h = f64::from(1u32 << tz) / n as f64;
    let index = (i * LATTICE + j) as u32;
    let (u, v) = hash2(seed, px, py, MAX_DEPTH - tz.min(MAX_DEPTH), index);
    let x = x + (u - 0.5) * jitter * h;
    let y = y + (v - 0.5) * jitter * h;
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
    let (set, _, corners) = prepared(options, corners);
    level0_in(&set, seed, (px, py), corners.each_ref(), radiance)
}

/// [`level0`] for settings worked out already and finite corners.
#[inline]
pub(super) fn level0_in<F>(
    set: &Settings,
    seed: u64,
    (px, py): (u32, u32),
    corners: Corners<'_>,
    radiance: &mut F,
) -> Level0
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let half = (LATTICE - 1) / 2;
    let centre = set.centre.then(|| {
        let (x, y) = lattice_point(seed, px, py, (half, half), set.jitter);
        sanitize(radiance(px, py, x, y))
    });
    let refinable = set.max_depth > 0;
    let (flat, contrasty) = match centre {
        Some(m) => {
            let mut color = mean4(corners);
            for c in &mut color {
                *c *= 0.5;
            }
            add_scaled(&mut color, m, 0.5);
            let [tl, tr, bl, br] = corners;
            let own = || spread([tl, tr, bl, br, &m]) > set.threshold;
            (color, refinable && own())
        }
        None => (mean4(corners), refinable && spread(corners) > set.threshold),
    };
    Level0 {
        centre,
        flat,
        contrasty: set.floor > 0 || contrasty,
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
    let (set, mut cache, corners) = prepared(options, corners);
    let corners = corners.each_ref();
    sample_in(&set, seed, (px, py), corners, &mut cache, radiance)
}

/// What the public per-pixel functions work out from their arguments (a row's functions do it
/// once a row): the settings, a refinement cache, and the corners cleaned of non-finite
/// values.
fn prepared(options: &AdaptiveOptions, corners: [[f64; 3]; 4]) -> (Settings, Cache, [[f64; 3]; 4]) {
    let set = Settings::of(options);
    (set, Cache::new(&set), corners.map(sanitize))
}

/// [`sample_pixel`] for settings worked out already, finite corners and a row's [`Cache`].
#[inline]
pub(super) fn sample_in<F>(
    set: &Settings,
    seed: u64,
    at: (u32, u32),
    corners: Corners<'_>,
    cache: &mut Cache,
    radiance: &mut F,
) -> PixelResult
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let first = level0_in(set, seed, at, corners, radiance);
    if first.contrasty {
        refine_in(set, seed, at, corners, first, cache, radiance)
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
    let (set, mut cache, corners) = prepared(options, corners);
    let corners = corners.each_ref();
    refine_in(&set, seed, (px, py), corners, *first, &mut cache, radiance)
}

/// [`refine`] for settings worked out already, finite corners and a row's [`Cache`]; `first`
/// by value, so that a row's pixels that need no refinement keep theirs in registers.
pub(super) fn refine_in<F>(
    set: &Settings,
    seed: u64,
    (px, py): (u32, u32),
    corners: Corners<'_>,
    first: Level0,
    cache: &mut Cache,
    radiance: &mut F,
) -> PixelResult
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let centre = first.centre;
    let mut samples = u32::from(centre.is_some());
    if set.max_depth == 0 {
        return PixelResult {
            color: first.flat,
            samples,
        };
    }
    if set.sobol {
        // The level-0 samples, on the stack.
        let mut level0 = [[0.0; 3]; 5];
        for (slot, c) in level0.iter_mut().zip(corners) {
            *slot = *c;
        }
        let fifth = level0.get_mut(4..).unwrap_or(&mut []);
        let seen = match (centre, fifth.first_mut()) {
            (Some(m), Some(slot)) => {
                *slot = m;
                5
            }
            _ => 4,
        };
        let color = refine_sobol(
            seed,
            (px, py),
            (set.floor, set.max_depth),
            set.threshold,
            level0.get(..seen).unwrap_or(&[]),
            &mut |x, y| {
                samples += 1;
                let lim = 1.0 - f64::EPSILON;
                sanitize(radiance(px, py, x.clamp(0.0, lim), y.clamp(0.0, lim)))
            },
        );
        return PixelResult { color, samples };
    }
    let mut shoot = |i: usize, j: usize| -> [f64; 3] {
        let (x, y) = lattice_point(seed, px, py, (i, j), set.jitter);
        samples += 1;
        sanitize(radiance(px, py, x, y))
    };
    let color = refine_grid(set, corners, centre, cache, &mut shoot);
    PixelResult { color, samples }
}

/// The samples of one pixel's refinement lattice at the settings' depth (`2^max_depth + 1`
/// points a side), indexed by the finest lattice's coordinates. Kept by a row and cleared
/// for each pixel it refines, so a pixel pays for clearing only the points its depth has.
#[derive(Clone, Debug)]
pub(super) struct Cache {
    /// Lattice units (of `2^-MAX_DEPTH` pixel) per point at this depth, as a shift.
    shift: u32,
    /// Points a side.
    side: usize,
    points: Vec<Option<[f64; 3]>>,
}

impl Cache {
    pub(super) fn new(set: &Settings) -> Cache {
        let side = (1usize << set.max_depth) + 1;
        Cache {
            shift: MAX_DEPTH - set.max_depth,
            side,
            points: Vec::new(),
        }
    }

    fn clear(&mut self) {
        self.points.clear();
        self.points.resize(self.side * self.side, None);
    }

    fn slot(&mut self, (i, j): (usize, usize)) -> Option<&mut Option<[f64; 3]>> {
        let (i, j) = (i >> self.shift, j >> self.shift);
        self.points.get_mut(i * self.side + j)
    }

    /// The sample at lattice point `(i, j)`, evaluated by `shoot` the first time.
    fn get(
        &mut self,
        at: (usize, usize),
        shoot: &mut impl FnMut(usize, usize) -> [f64; 3],
    ) -> [f64; 3] {
        match self.slot(at) {
            Some(Some(c)) => *c,
            Some(slot) => {
                let c = shoot(at.0, at.1);
                *slot = Some(c);
                c
            }
            // Outside the lattice (cannot happen: every point is on it): traced, not kept.
            None => shoot(at.0, at.1),
        }
    }

    /// The colours of lattice points `at`, which are known.
    fn known<const N: usize>(&mut self, at: [(usize, usize); N]) -> [[f64; 3]; N] {
        at.map(|p| self.slot(p).and_then(|c| *c).unwrap_or([0.0; 3]))
    }
}

/// [`Pattern::Grid`]'s refinement of a pixel whose level-0 samples are `corners` and
/// `centre`: the pixel is cut into four squares, and each square whose corners differ by
/// more than the threshold is cut again, down to the settings' depth. The area-weighted mean
/// of the squares' corner means.
fn refine_grid(
    set: &Settings,
    corners: Corners<'_>,
    centre: Option<[f64; 3]>,
    cache: &mut Cache,
    shoot: &mut impl FnMut(usize, usize) -> [f64; 3],
) -> [f64; 3] {
    let n = LATTICE - 1;
    let half = n / 2;
    cache.clear();
    for (at, c) in [(0, 0), (n, 0), (0, n), (n, n)].into_iter().zip(corners) {
        if let Some(slot) = cache.slot(at) {
            *slot = Some(*c);
        }
    }
    if let (Some(m), Some(slot)) = (centre, cache.slot((half, half))) {
        *slot = Some(m);
    }
    let mut stack = [Square::default(); STACK];
    stack[0] = Square {
        i: 0,
        j: 0,
        size: n as u8,
        level: 0,
    };
    let mut len = 1usize;
    let mut color = [0.0; 3];
    let pixel_area = (n * n) as f64;
    while len > 0 {
        len -= 1;
        let Some(sq) = stack.get(len).copied() else {
            break;
        };
        let (i0, j0, size) = (usize::from(sq.i), usize::from(sq.j), usize::from(sq.size));
        let area = (size * size) as f64 / pixel_area;
        let corners = cache.known([
            (i0, j0),
            (i0 + size, j0),
            (i0, j0 + size),
            (i0 + size, j0 + size),
        ]);
        // The pixel itself (level 0) was found contrasty above; deeper squares test their own
        // corners.
        let level = u32::from(sq.level);
        let refine =
            level == 0 || (level < set.max_depth && spread(corners.each_ref()) > set.threshold);
        if !refine || size < 2 {
            add_scaled(&mut color, mean4(corners.each_ref()), area);
            continue;
        }
        let h = size / 2;
        // Evaluated in this order, the order of the samples' counts and of the closure's
        // calls.
        for at in [
            (i0 + h, j0 + h),
            (i0 + h, j0),
            (i0, j0 + h),
            (i0 + size, j0 + h),
            (i0 + h, j0 + size),
        ] {
            cache.get(at, shoot);
        }
        let (hh, lvl) = (h as u8, sq.level + 1);
        let child = |i: usize, j: usize| Square {
            i: i as u8,
            j: j as u8,
            size: hh,
            level: lvl,
        };
        for ch in [
            child(i0, j0),
            child(i0 + h, j0),
            child(i0, j0 + h),
            child(i0 + h, j0 + h),
        ] {
            match stack.get_mut(len) {
                Some(slot) => {
                    *slot = ch;
                    len += 1;
                }
                // Cannot happen with STACK = 3·MAX_DEPTH + 4; if it did, the square is kept
                // unrefined rather than lost.
                None => {
                    let (i, j) = (usize::from(ch.i), usize::from(ch.j));
                    let c = cache.known([(i, j), (i + h, j), (i, j + h), (i + h, j + h)]);
                    add_scaled(&mut color, mean4(c.each_ref()), (h * h) as f64 / pixel_area);
                }
            }
        }
    }
    color
}
