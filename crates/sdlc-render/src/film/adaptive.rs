//! Adaptive anti-aliasing in the style of POV-Ray's `+AM2` (recursive subdivision on a
//! contrast threshold), written against a per-sample radiance closure: the render loop either
//! calls [`render_band`] per band of rows, or computes every [`lattice_row`] first and then
//! [`render_row`] per row (each corner evaluated once). The closure may be `FnMut`, so it can
//! carry the tracer's scratch space and ray counters.
//!
//! # Sampling pattern
//! * Level 0: every pixel corner on the `(W+1)×(H+1)` lattice is sampled once and shared by the
//!   up to four pixels touching it ([`render_band`] keeps two lattice rows, so a band of `n` rows
//!   costs `(n+1)(W+1)` corner samples), plus, with [`AdaptiveOptions::centre`], one sample at
//!   each pixel's (jittered) centre, which catches features smaller than a pixel that fall
//!   between its corners (without it a flat pixel costs one sample, as in POV-Ray).
//! * If these samples differ by more than `threshold` in some channel (after clamping to
//!   [0, 1], since differences above white cannot be seen), the pixel is cut into four squares;
//!   each square whose four corners still differ by more than `threshold` is cut again, down to
//!   `max_depth` levels (finest spacing `2^-max_depth` pixel, at most `(2^d+1)²` samples).
//!   Points shared by neighbouring squares are evaluated once.
//! * A square that is not cut contributes its area times the mean of its corners; a pixel that
//!   is not cut at all is the mean of its corners, or `(mean of corners + centre) / 2`.
//!
//! # Invariants
//! * Deterministic: every sample position is a pure function of `(seed, px, py, level, index)`
//!   (corner samples of `(cx, cy)` of the lattice, so all pixels sharing a corner see one
//!   value); nothing depends on thread count or evaluation order.
//! * Bounded: the subdivision uses an explicit stack of at most `3·MAX_DEPTH + 1` squares;
//!   `max_depth` is clamped to [`MAX_DEPTH`]; a pixel takes at most `(2^d+1)²` samples.
//! * Non-finite samples are replaced by black before they are used, so one NaN ray cannot
//!   poison a pixel or force endless subdivision.

/// Largest accepted subdivision depth (finest spacing 1/16 pixel, ≤ 289 samples a pixel).
pub const MAX_DEPTH: u32 = 4;

/// Settings of the adaptive sampler, named after POV-Ray's `+A` (threshold) and `+R` (depth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveOptions {
    /// Largest per-channel difference (colours clamped to [0, 1]) that is left unrefined.
    pub threshold: f64,
    /// Subdivision levels below the pixel (clamped to [`MAX_DEPTH`]); 0 = corners + centre only.
    pub max_depth: u32,
    /// Jitter of the refinement samples, as a fraction of their spacing (0 = regular grid, the
    /// default, like POV-Ray's: measured on `whitted.sdl`, jitter 0.5 trades the grid's aliasing
    /// for noise that raises mean FLIP at high sample counts). Corner samples of the pixel
    /// lattice are never jittered so that they can be shared.
    pub jitter: f64,
    /// Sample every pixel's centre too before deciding whether to refine it.
    pub centre: bool,
    /// How a pixel found contrasty is refined.
    pub pattern: Pattern,
    /// With [`Pattern::Sobol`]: every pixel, flat or not, takes at least `4^min_depth` Sobol
    /// samples (0: none, the default), and is their mean; the corners and centre then only
    /// decide how far to refine. A floor under the error where the corners agree by chance
    /// (fine texture) at the price of `4^min_depth` rays a pixel.
    pub min_depth: u32,
    /// Trace only the even columns of the corner lattice, and an odd corner only where its two
    /// even neighbours differ by more than the threshold (else it is their mean): about half
    /// the corner rays in flat regions. Used by [`lattice_row_with`].
    pub sparse: bool,
}

/// How [`sample_pixel`] refines a contrasty pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Pattern {
    /// POV-Ray's `+AM2`: cut into four squares, recursively, each square refined while its
    /// own corners differ by more than the threshold (the default).
    #[default]
    Grid,
    /// Whole-pixel refinement by an Owen-scrambled Sobol sequence (stratified at every power
    /// of two): 4 samples, then 16, …, up to `4^max_depth`, while the samples still differ by
    /// more than the threshold and the standard error of their mean (largest channel) is above
    /// a quarter of it. The pixel is then the plain mean of its own Sobol samples (a box
    /// filter), so textures finer than the refinement grid average out as noise, not as the
    /// grid's aliasing.
    Sobol,
}

impl Default for AdaptiveOptions {
    /// POV-Ray's `+A0.1 +AM2 +R3`-like setting.
    fn default() -> Self {
        AdaptiveOptions {
            threshold: 0.1,
            max_depth: 3,
            jitter: 0.0,
            centre: true,
            pattern: Pattern::Grid,
            min_depth: 0,
            sparse: false,
        }
    }
}

/// One finished pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelResult {
    /// The pixel's colour (unclamped, linear), the area-weighted mean of its samples.
    pub color: [f64; 3],
    /// Radiance evaluations made for this pixel alone (centre and refinement samples; the
    /// shared corner samples are counted by [`BandResult::corner_samples`]).
    pub samples: u32,
}

/// A band of finished rows from [`render_band`].
#[derive(Clone, Debug, PartialEq)]
pub struct BandResult {
    /// `width × (y1 − y0)` pixels, row-major, row `y0` first.
    pub pixels: Vec<PixelResult>,
    /// Lattice corner samples evaluated for the band: `(W+1)·(rows+1)`.
    pub corner_samples: u64,
}

impl BandResult {
    /// All radiance evaluations of the band.
    pub fn total_samples(&self) -> u64 {
        self.corner_samples
            + self
                .pixels
                .iter()
                .map(|p| u64::from(p.samples))
                .sum::<u64>()
    }
}

/// SplitMix64 finaliser: a good 64-bit mix used to derive every jitter value.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Two uniform numbers in [0, 1) that depend only on their arguments.
fn hash2(seed: u64, px: u32, py: u32, level: u32, index: u32) -> (f64, f64) {
    let a = mix(seed ^ mix((u64::from(px) << 32) | u64::from(py)));
    let b = mix(a ^ ((u64::from(level) << 32) | u64::from(index)));
    let c = mix(b);
    // 53 high bits → [0, 1).
    let to_unit = |v: u64| (v >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    (to_unit(b), to_unit(c))
}

fn sanitize(c: [f64; 3]) -> [f64; 3] {
    c.map(|v| if v.is_finite() { v } else { 0.0 })
}

fn clamp01(c: [f64; 3]) -> [f64; 3] {
    c.map(|v| v.clamp(0.0, 1.0))
}

/// Largest per-channel spread (max − min) of `samples`, on colours clamped to [0, 1].
fn contrast(samples: &[[f64; 3]]) -> f64 {
    let mut worst = 0.0f64;
    for ch in 0..3 {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in samples {
            let v = clamp01(*s)[ch];
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if hi >= lo {
            worst = worst.max(hi - lo);
        }
    }
    worst
}

fn add_scaled(acc: &mut [f64; 3], c: [f64; 3], w: f64) {
    for (a, v) in acc.iter_mut().zip(c) {
        *a += v * w;
    }
}

fn mean4(c: &[[f64; 3]; 4]) -> [f64; 3] {
    let mut m = [0.0; 3];
    for v in c {
        add_scaled(&mut m, *v, 0.25);
    }
    m
}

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

/// Samples pixel `(px, py)` given its four lattice corner samples, ordered top-left `(px, py)`,
/// top-right `(px+1, py)`, bottom-left `(px, py+1)`, bottom-right `(px+1, py+1)` (image rows grow
/// downwards, as the closure's `py`).
///
/// `radiance(px, py, sx, sy)` returns the colour of the camera ray through image-plane point
/// `(px + sx, py + sy)` in pixel units (pixel `(px, py)` covers `[px, px+1) × [py, py+1)`);
/// here `sx, sy ∈ [0, 1)`. Refinement points shared by neighbouring squares of the pixel are
/// evaluated once (a per-pixel cache on the finest lattice).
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
    let max_depth = options.max_depth.min(MAX_DEPTH);
    let jitter = if options.jitter.is_finite() {
        options.jitter.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let threshold = if options.threshold.is_nan() {
        0.0
    } else {
        options.threshold.max(0.0)
    };
    let corners = corners.map(sanitize);
    let n = LATTICE - 1;
    let mut samples = 0u32;
    // The sample at lattice point (i, j): its nominal position, jittered by up to
    // ±jitter·h/2 where h is the spacing of the coarsest level the point belongs to, seeded by
    // the point alone (so whichever square asks first, the value is the same), and kept inside
    // the pixel.
    let mut shoot = |i: usize, j: usize| -> [f64; 3] {
        let tz = (i | j | (1 << MAX_DEPTH)).trailing_zeros();
        let h = f64::from(1u32 << tz) / n as f64;
        let index = (i * LATTICE + j) as u32;
        let (u, v) = hash2(seed, px, py, MAX_DEPTH - tz.min(MAX_DEPTH), index);
        let x = i as f64 / n as f64 + (u - 0.5) * jitter * h;
        let y = j as f64 / n as f64 + (v - 0.5) * jitter * h;
        samples += 1;
        let lim = 1.0 - f64::EPSILON;
        sanitize(radiance(px, py, x.clamp(0.0, lim), y.clamp(0.0, lim)))
    };

    let half = n / 2;
    let [tl, tr, bl, br] = corners;
    let centre = options.centre.then(|| shoot(half, half));
    let floor = if options.pattern == Pattern::Sobol {
        options.min_depth.min(max_depth)
    } else {
        0
    };
    match centre {
        _ if floor > 0 => {}
        Some(m) if max_depth == 0 || contrast(&[tl, tr, bl, br, m]) <= threshold => {
            let mut color = mean4(&corners);
            for c in &mut color {
                *c *= 0.5;
            }
            add_scaled(&mut color, m, 0.5);
            return PixelResult { color, samples };
        }
        None if max_depth == 0 || contrast(&corners) <= threshold => {
            return PixelResult {
                color: mean4(&corners),
                samples,
            };
        }
        // Contrasty: refine.
        _ => {}
    }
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

/// The running per-channel range (colours clamped to [0, 1]) and moments of a pixel's
/// samples.
#[derive(Clone, Copy, Debug)]
struct Spread {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Default for Spread {
    fn default() -> Self {
        Spread {
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
        }
    }
}

impl Spread {
    fn add(&mut self, c: [f64; 3]) {
        for (k, v) in clamp01(c).into_iter().enumerate() {
            if let (Some(lo), Some(hi)) = (self.lo.get_mut(k), self.hi.get_mut(k)) {
                *lo = lo.min(v);
                *hi = hi.max(v);
            }
        }
    }

    fn contrast(&self) -> f64 {
        self.lo
            .iter()
            .zip(&self.hi)
            .map(|(lo, hi)| if hi >= lo { hi - lo } else { 0.0 })
            .fold(0.0, f64::max)
    }
}

/// [`Pattern::Sobol`]'s refinement of a contrasty pixel: Sobol samples `shoot(x, y)` in rounds
/// of 4, 16, … (at most `4^max_depth`); after each round the pixel stops when the range of
/// everything seen (the `level0` samples and the Sobol ones) is within `threshold` or the
/// standard error of its mean is within `threshold / 4` in every channel. The result is the
/// mean of the Sobol samples.
fn refine_sobol(
    seed: u64,
    (px, py): (u32, u32),
    (min_depth, max_depth): (u32, u32),
    threshold: f64,
    level0: &[[f64; 3]],
    shoot: &mut dyn FnMut(f64, f64) -> [f64; 3],
) -> [f64; 3] {
    let mut seen = Spread::default();
    let scramble =
        (mix(seed ^ mix((u64::from(px) << 32) | u64::from(py)) ^ 0x50B0_1AA5) >> 32) as u32;
    let (mut total, mut sum, mut sq) = ([0.0f64; 3], [0.0f64; 3], [0.0f64; 3]);
    // The level-0 samples count in the spread and its moments (not in the colour): four
    // Sobol samples that happen to agree must not hide the contrast the corners saw.
    let moments = |c: [f64; 3], sum: &mut [f64; 3], sq: &mut [f64; 3]| {
        for (k, v) in clamp01(c).into_iter().enumerate() {
            if let (Some(s), Some(q)) = (sum.get_mut(k), sq.get_mut(k)) {
                *s += v;
                *q += v * v;
            }
        }
    };
    for c in level0 {
        seen.add(*c);
        moments(*c, &mut sum, &mut sq);
    }
    let extra = level0.len() as f64;
    let mut n = 0u32;
    let last = 1u32 << (2 * max_depth.clamp(1, MAX_DEPTH));
    let mut target = 1u32 << (2 * min_depth.clamp(1, MAX_DEPTH));
    loop {
        while n < target {
            let x = f64::from(sobol_burley::sample(n, 0, scramble));
            let y = f64::from(sobol_burley::sample(n, 1, scramble));
            let c = shoot(x, y);
            seen.add(c);
            add_scaled(&mut total, c, 1.0);
            moments(c, &mut sum, &mut sq);
            n += 1;
        }
        let nf = f64::from(n) + extra;
        // Largest channel's standard error of the mean (clamped colours, as the contrast).
        let stderr = sum
            .iter()
            .zip(&sq)
            .map(|(s, q)| {
                let m = s / nf;
                ((q / nf - m * m).max(0.0) / (nf - 1.0).max(1.0)).sqrt()
            })
            .fold(0.0, f64::max);
        if target >= last || seen.contrast() <= threshold || stderr <= threshold / 4.0 {
            break;
        }
        target = target.saturating_mul(4);
    }
    // The stopping rule looks at clamped values (what the image can show); the colour is the
    // mean of the samples as traced, like every other pixel's.
    total.map(|s| s / f64::from(n.max(1)))
}

/// The corners `cx ∈ x0..=x1` of lattice row `cy`: `radiance(cx, cy, 0, 0)`, what the pixels
/// `x0..x1` of a row need (so the closure must accept `px == width`, and `py == height` for the
/// bottom image edge). Each corner is a function of its global position only, so a region's
/// corners are exactly the whole image's. A renderer can compute every lattice row in parallel
/// first and then call [`render_row`] per pixel row, which evaluates every corner exactly once;
/// [`render_band`] does both for a band of rows.
pub fn lattice_row<F>(x0: u32, x1: u32, cy: u32, radiance: &mut F) -> Vec<[f64; 3]>
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    (x0..=x1)
        .map(|cx| sanitize(radiance(cx, cy, 0.0, 0.0)))
        .collect()
}

/// [`lattice_row`] for the settings `options`: with [`AdaptiveOptions::sparse`], corner `cx`
/// of an odd column is the mean of corners `cx − 1` and `cx + 1` when those differ by at most
/// the threshold, and traced otherwise (so the closure must accept `px == x1 + 1` too). Each
/// corner is still a function of its global position only.
pub fn lattice_row_with<F>(
    options: &AdaptiveOptions,
    x0: u32,
    x1: u32,
    cy: u32,
    radiance: &mut F,
) -> Vec<[f64; 3]>
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    if !options.sparse {
        return lattice_row(x0, x1, cy, radiance);
    }
    let threshold = if options.threshold.is_nan() {
        0.0
    } else {
        options.threshold.max(0.0)
    };
    // The even corners from the one at or before x0 to the one at or after x1.
    let first = x0 & !1;
    let last = x1.saturating_add(x1 & 1);
    let even: Vec<[f64; 3]> = (first..=last)
        .step_by(2)
        .map(|cx| sanitize(radiance(cx, cy, 0.0, 0.0)))
        .collect();
    let at = |cx: u32| {
        even.get(((cx - first) / 2) as usize)
            .copied()
            .unwrap_or([0.0; 3])
    };
    (x0..=x1)
        .map(|cx| {
            if cx % 2 == 0 {
                return at(cx);
            }
            let (a, b) = (at(cx - 1), at(cx + 1));
            if contrast(&[a, b]) <= threshold {
                let mut m = [0.0; 3];
                add_scaled(&mut m, a, 0.5);
                add_scaled(&mut m, b, 0.5);
                m
            } else {
                sanitize(radiance(cx, cy, 0.0, 0.0))
            }
        })
        .collect()
}

/// The pixels `x0..` of row `py` from its two lattice rows `upper` (row `py`) and `lower` (row
/// `py + 1`), each starting at corner `x0` ([`lattice_row`]): one pixel per pair of adjacent
/// corners (fewer only if a lattice row is short), the same bit for bit as in the whole row.
pub fn render_row<F>(
    options: &AdaptiveOptions,
    seed: u64,
    x0: u32,
    py: u32,
    upper: &[[f64; 3]],
    lower: &[[f64; 3]],
    radiance: &mut F,
) -> Vec<PixelResult>
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let mut pixels = Vec::with_capacity(upper.len().saturating_sub(1));
    for (px, (top, bottom)) in (x0..).zip(upper.windows(2).zip(lower.windows(2))) {
        let (Some(&tl), Some(&tr), Some(&bl), Some(&br)) =
            (top.first(), top.get(1), bottom.first(), bottom.get(1))
        else {
            continue;
        };
        let corners = [tl, tr, bl, br].map(sanitize);
        pixels.push(sample_pixel(options, seed, px, py, corners, radiance));
    }
    pixels
}

/// Renders rows `y0..y1` of a `width`-pixel-wide image adaptively, evaluating the band's
/// `rows + 1` lattice rows (see [`lattice_row`]) as it goes. Memory is two lattice rows plus
/// the output. Splitting an image into bands changes only how many corner samples are
/// evaluated twice, never a pixel's value.
pub fn render_band<F>(
    options: &AdaptiveOptions,
    seed: u64,
    width: u32,
    y0: u32,
    y1: u32,
    radiance: &mut F,
) -> BandResult
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let rows = y1.saturating_sub(y0);
    let mut pixels = Vec::with_capacity((width as usize).saturating_mul(rows as usize));
    let mut corner_samples = 0u64;
    if width == 0 || rows == 0 {
        return BandResult {
            pixels,
            corner_samples,
        };
    }
    let mut upper = lattice_row(0, width, y0, radiance);
    corner_samples += u64::from(width) + 1;
    for py in y0..y1 {
        let lower = lattice_row(0, width, py + 1, radiance);
        corner_samples += u64::from(width) + 1;
        pixels.extend(render_row(options, seed, 0, py, &upper, &lower, radiance));
        upper = lower;
    }
    BandResult {
        pixels,
        corner_samples,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// A white disc of radius 0.37·W on black, centred off the pixel grid.
    fn disc(w: f64) -> impl Fn(u32, u32, f64, f64) -> [f64; 3] {
        move |px, py, sx, sy| {
            let x = f64::from(px) + sx - 0.513 * w;
            let y = f64::from(py) + sy - 0.487 * w;
            if x * x + y * y < (0.37 * w) * (0.37 * w) {
                [1.0, 1.0, 1.0]
            } else {
                [0.0; 3]
            }
        }
    }

    /// Exact-ish pixel coverage of the disc by 64×64 supersampling.
    fn disc_reference(w: u32) -> Vec<f64> {
        supersampled(w, disc(f64::from(w)))
    }

    /// The first channel of `f` averaged over 64×64 points of each pixel of a `w`×`w` image.
    fn supersampled(w: u32, f: impl Fn(u32, u32, f64, f64) -> [f64; 3]) -> Vec<f64> {
        let n = 64;
        let mut out = Vec::new();
        for py in 0..w {
            for px in 0..w {
                let mut s = 0.0;
                for j in 0..n {
                    for i in 0..n {
                        let sx = (f64::from(i) + 0.5) / f64::from(n);
                        let sy = (f64::from(j) + 0.5) / f64::from(n);
                        s += f(px, py, sx, sy)[0];
                    }
                }
                out.push(s / f64::from(n * n));
            }
        }
        out
    }

    fn rmse(a: &[f64], b: &[f64]) -> f64 {
        let s: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
        (s / a.len() as f64).sqrt()
    }

    #[test]
    fn flat_image_costs_corners_plus_centre_or_corners_alone() {
        for centre in [true, false] {
            let calls = Cell::new(0u64);
            let mut f = |_: u32, _: u32, _: f64, _: f64| {
                calls.set(calls.get() + 1);
                [0.25, 0.5, 0.75]
            };
            let opts = AdaptiveOptions {
                centre,
                ..AdaptiveOptions::default()
            };
            let band = render_band(&opts, 7, 10, 0, 4, &mut f);
            let own = u32::from(centre);
            assert_eq!(band.pixels.len(), 40);
            assert_eq!(band.corner_samples, 11 * 5);
            assert_eq!(band.total_samples(), 11 * 5 + 40 * u64::from(own));
            assert_eq!(calls.get(), band.total_samples());
            for p in &band.pixels {
                assert_eq!(p.samples, own);
                for (c, want) in p.color.iter().zip([0.25, 0.5, 0.75]) {
                    assert!((c - want).abs() < 1e-15);
                }
            }
        }
    }

    #[test]
    fn refines_edges_and_beats_uniform_sampling_at_equal_cost() {
        let w = 24u32;
        let f = disc(f64::from(w));
        let reference = disc_reference(w);
        for centre in [true, false] {
            let opts = AdaptiveOptions {
                threshold: 0.1,
                max_depth: 3,
                jitter: 0.5,
                centre,
                pattern: Pattern::Grid,
                min_depth: 0,
                sparse: false,
            };
            let band = render_band(&opts, 1, w, 0, w, &mut &f);
            let adaptive: Vec<f64> = band.pixels.iter().map(|p| p.color[0]).collect();
            let spp = band.total_samples() as f64 / f64::from(w * w);
            // Flat pixels take only their centre (or nothing beyond the corners); edge pixels
            // are refined.
            let max_samples = band.pixels.iter().map(|p| p.samples).max().unwrap_or(0);
            assert!(max_samples > 20, "edge pixels refined: max {max_samples}");
            let flat = band
                .pixels
                .iter()
                .filter(|p| p.samples == u32::from(centre))
                .count();
            assert!(flat > (w * w / 2) as usize, "{flat} flat pixels");
            // Uniform stratified sampling with at least as many samples per pixel.
            let n = (spp.sqrt().ceil() as u32).max(1);
            let mut uniform = Vec::new();
            for py in 0..w {
                for px in 0..w {
                    let mut s = 0.0;
                    for j in 0..n {
                        for i in 0..n {
                            let (u, v) = hash2(3, px, py, j, i);
                            let sx = (f64::from(i) + u) / f64::from(n);
                            let sy = (f64::from(j) + v) / f64::from(n);
                            s += f(px, py, sx, sy)[0];
                        }
                    }
                    uniform.push(s / f64::from(n * n));
                }
            }
            let e_adaptive = rmse(&adaptive, &reference);
            let e_uniform = rmse(&uniform, &reference);
            assert!(
                e_adaptive < e_uniform,
                "centre {centre}: adaptive {e_adaptive} ({spp:.2} spp) vs uniform {e_uniform} ({} spp)",
                n * n
            );
        }
    }

    /// A checkerboard floor seen in perspective, its horizon at the top of a 16-pixel-high
    /// image: cells several pixels wide at the bottom, many to a pixel near the top.
    fn fine_checker(px: u32, py: u32, sx: f64, sy: f64) -> [f64; 3] {
        let (x, y) = (f64::from(px) + sx, f64::from(py) + sy);
        let depth = 24.0 / (y + 0.3);
        let (u, v) = ((x - 8.0) * depth / 12.0, depth);
        let odd = (u.floor() + v.floor()).rem_euclid(2.0) == 1.0;
        if odd { [0.9; 3] } else { [0.1; 3] }
    }

    #[test]
    fn sobol_refinement_averages_texture_the_grid_aliases() {
        let w = 16u32;
        let reference = supersampled(w, fine_checker);
        let run = |pattern| {
            let opts = AdaptiveOptions {
                threshold: 0.05,
                max_depth: 2,
                pattern,
                ..AdaptiveOptions::default()
            };
            let band = render_band(&opts, 3, w, 0, w, &mut fine_checker);
            let img: Vec<f64> = band.pixels.iter().map(|p| p.color[0]).collect();
            let spp = band.total_samples() as f64 / f64::from(w * w);
            (rmse(&img, &reference), spp, band)
        };
        let (grid, grid_spp, _) = run(Pattern::Grid);
        let (sobol, sobol_spp, band) = run(Pattern::Sobol);
        // Every pixel holds texture: both refine all of them, to about the same cost.
        assert!(sobol_spp <= grid_spp * 1.5, "{sobol_spp} vs {grid_spp}");
        assert!(
            sobol < 0.9 * grid,
            "sobol {sobol} ({sobol_spp}) vs grid {grid} ({grid_spp})"
        );
        // At most 4^depth Sobol samples besides the centre.
        assert!(band.pixels.iter().all(|p| p.samples <= 1 + 16));
        // Deterministic, and a function of the seed.
        let again = render_band(
            &AdaptiveOptions {
                threshold: 0.05,
                max_depth: 2,
                pattern: Pattern::Sobol,
                ..AdaptiveOptions::default()
            },
            3,
            w,
            0,
            w,
            &mut fine_checker,
        );
        assert_eq!(again, band);
    }

    #[test]
    fn deterministic_and_independent_of_banding() {
        let w = 16u32;
        let f = disc(f64::from(w));
        let opts = AdaptiveOptions {
            jitter: 0.5,
            ..AdaptiveOptions::default()
        };
        let whole = render_band(&opts, 42, w, 0, w, &mut &f);
        let mut banded = Vec::new();
        for y in (0..w).step_by(3) {
            banded.extend(render_band(&opts, 42, w, y, (y + 3).min(w), &mut &f).pixels);
        }
        assert_eq!(whole.pixels, banded);
        // A precomputed lattice, row by row, gives the same pixels too.
        let lattice: Vec<Vec<[f64; 3]>> =
            (0..=w).map(|cy| lattice_row(0, w, cy, &mut &f)).collect();
        let by_rows: Vec<PixelResult> = lattice
            .windows(2)
            .zip(0u32..)
            .flat_map(|(pair, py)| match pair {
                [up, low] => render_row(&opts, 42, 0, py, up, low, &mut &f),
                _ => Vec::new(),
            })
            .collect();
        assert_eq!(whole.pixels, by_rows);
        let other_seed = render_band(&opts, 43, w, 0, w, &mut &f);
        assert_ne!(whole.pixels, other_seed.pixels, "seed reaches the jitter");
    }

    #[test]
    fn sample_count_is_bounded_and_positions_stay_in_the_pixel() {
        // Noise everywhere forces refinement to the maximum depth.
        let f = |px: u32, py: u32, sx: f64, sy: f64| {
            assert!(
                (0.0..1.0).contains(&sx) && (0.0..1.0).contains(&sy) || (sx == 0.0 && sy == 0.0)
            );
            let (u, _) = hash2(9, px, py, (sx * 1e6) as u32, (sy * 1e6) as u32);
            [u, 1.0 - u, u]
        };
        for depth in 0..=MAX_DEPTH + 2 {
            for centre in [true, false] {
                let opts = AdaptiveOptions {
                    threshold: 0.0,
                    max_depth: depth,
                    jitter: 1.0,
                    centre,
                    pattern: Pattern::Grid,
                    min_depth: 0,
                    sparse: false,
                };
                let band = render_band(&opts, 5, 3, 0, 2, &mut &f);
                let d = depth.min(MAX_DEPTH);
                let side = (1u32 << d) + 1;
                for p in &band.pixels {
                    // All lattice points of the finest grid except the 4 shared corners (at depth
                    // 0 just the optional centre).
                    let bound = if d == 0 {
                        u32::from(centre)
                    } else {
                        side * side - 4
                    };
                    assert!(p.samples <= bound, "depth {depth}: {}", p.samples);
                    // Noise with threshold 0 refines everything: the bound is reached.
                    assert_eq!(p.samples, bound, "depth {depth}");
                    assert!(p.color.iter().all(|c| c.is_finite()));
                }
            }
        }
    }

    #[test]
    fn nan_samples_do_not_poison_pixels() {
        let f = |px: u32, _: u32, sx: f64, _: f64| {
            if px == 1 && sx > 0.3 {
                [f64::NAN, f64::INFINITY, -f64::INFINITY]
            } else {
                [0.5; 3]
            }
        };
        let opts = AdaptiveOptions {
            threshold: 0.05,
            max_depth: 3,
            jitter: 0.0,
            centre: false,
            pattern: Pattern::Grid,
            min_depth: 0,
            sparse: false,
        };
        let band = render_band(&opts, 0, 3, 0, 1, &mut &f);
        for p in &band.pixels {
            assert!(p.color.iter().all(|c| c.is_finite()), "{p:?}");
        }
        let odd = AdaptiveOptions {
            threshold: f64::NAN,
            max_depth: u32::MAX,
            jitter: f64::NAN,
            centre: true,
            pattern: Pattern::Grid,
            min_depth: 0,
            sparse: false,
        };
        let band = render_band(&odd, 0, 3, 0, 1, &mut &f);
        assert!(
            band.pixels
                .iter()
                .all(|p| p.color.iter().all(|c| c.is_finite()))
        );
    }
}
