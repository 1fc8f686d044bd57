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
//! * Non-finite samples are replaced by black where they are produced (lattice rows, centre
//!   and refinement samples; [`sample_pixel`], [`level0`] and [`refine`] also clean the
//!   corners they are handed), so one NaN ray cannot poison a pixel or force endless
//!   subdivision, and the row functions, which take lattice rows, work on finite colours
//!   without checking them again.
//! * Per-pixel bookkeeping is straight-line and allocation-free: the settings are worked out
//!   once a row, a pixel's corners are read where the lattice rows hold them, the contrast of
//!   its samples is `spread` (min/max of the raw values, clamped once), and the grid's
//!   refinement cache is kept by the row.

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
    /// With `sparse`, trace only the even rows of the corner lattice too: a corner of an odd
    /// row (but the image's last) is the mean of the corners above and below it where those
    /// differ by at most the threshold ([`lattice_row_between`]), so flat regions cost about a
    /// quarter of the corner rays. Ignored without `sparse`.
    pub sparse_rows: bool,
    /// Refine a pixel also when its level-0 colour differs by more than the threshold from a
    /// neighbour's (see [`render_row_neighbours`]): catches fine texture whose level-0
    /// samples agree by chance, at the price of refining the pixels next to every edge.
    pub neighbours: bool,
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
            sparse_rows: false,
            neighbours: false,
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
    /// Lattice corner samples evaluated for the band: `(W+1)·(rows+1)`, or with
    /// [`AdaptiveOptions::neighbours`] those of the rows just above and below too.
    pub corner_samples: u64,
    /// With [`AdaptiveOptions::neighbours`], the centre samples of the rows just above and
    /// below the band (0 otherwise).
    pub margin_samples: u64,
}

impl BandResult {
    /// All radiance evaluations of the band.
    pub fn total_samples(&self) -> u64 {
        self.corner_samples
            + self.margin_samples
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

/// `c` with every non-finite channel replaced by black: applied once, where a sample is
/// produced (the lattice rows, the centre and refinement samples), so that everything after
/// it works on finite colours.
fn sanitize(c: [f64; 3]) -> [f64; 3] {
    c.map(|v| if v.is_finite() { v } else { 0.0 })
}

/// The larger of `a` and `b`, for non-NaN values: one `maxsd`, where `f64::max` adds the
/// instructions of its NaN rule.
#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// The smaller of `a` and `b`, for non-NaN values (see [`max`]).
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// `v` clamped to [0, 1] for a non-NaN `v`, in two instructions (`f64::max`/`min` would add
/// their NaN rules).
#[inline(always)]
fn clamp(v: f64) -> f64 {
    min(max(v, 0.0), 1.0)
}

/// Largest per-channel spread (max − min) of `samples`, on colours clamped to [0, 1]: the
/// definition, which [`spread`] computes in a straight line.
#[cfg(test)]
fn contrast(samples: &[[f64; 3]]) -> f64 {
    let mut worst = 0.0f64;
    for k in 0..3 {
        let (lo, hi) = samples
            .iter()
            .map(|s| s[k].clamp(0.0, 1.0))
            .fold((1.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
        worst = worst.max(hi - lo);
    }
    worst
}

/// [`contrast`] of `N` finite samples, unrolled: clamping is monotone, so the clamped spread
/// of a channel is `clamp(max) − clamp(min)` of the raw values, two clamps a channel instead
/// of one a sample. Only ever compared with a threshold ≥ 0, so the sign of a zero spread
/// does not matter.
#[inline(always)]
fn spread<const N: usize>(samples: [&[f64; 3]; N]) -> f64 {
    let Some((first, rest)) = samples.split_first() else {
        return 0.0;
    };
    let channel = |k: usize| {
        let (mut lo, mut hi) = (first[k], first[k]);
        for s in rest {
            lo = min(lo, s[k]);
            hi = max(hi, s[k]);
        }
        clamp(hi) - clamp(lo)
    };
    max(max(channel(0), channel(1)), channel(2))
}

/// `contrast(&[a, b]) > threshold` for finite colours, without branches (the sparse lattice
/// and the neighbour test ask it for every corner or pixel): the largest per-channel
/// difference of the clamped colours.
#[inline]
fn unlike(a: [f64; 3], b: [f64; 3], threshold: f64) -> bool {
    let d = |k: usize| (clamp(a[k]) - clamp(b[k])).abs();
    max(max(d(0), d(1)), d(2)) > threshold
}

fn add_scaled(acc: &mut [f64; 3], c: [f64; 3], w: f64) {
    for (a, v) in acc.iter_mut().zip(c) {
        *a += v * w;
    }
}

fn mean4(c: [&[f64; 3]; 4]) -> [f64; 3] {
    let mut m = [0.0; 3];
    for v in c {
        add_scaled(&mut m, *v, 0.25);
    }
    m
}

mod pixel;
mod rows;
mod sobol;
#[cfg(test)]
mod tests;

pub use pixel::{Level0, level0, refine, sample_pixel};
pub use rows::{
    Around, lattice_row, lattice_row_between, lattice_row_with, level0_row, render_band,
    render_row, render_row_neighbours,
};
