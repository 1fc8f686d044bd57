//! [`Pattern::Sobol`]'s refinement: rounds of Owen-scrambled Sobol samples over the whole
//! pixel until the range or the standard error of their mean is within the threshold.

use super::*;
use crate::film::sampler::SobolPixel;

/// The running per-channel range of a pixel's (finite) samples.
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
    /// Takes in finite sample `c`.
    fn add(&mut self, c: [f64; 3]) {
        for ((lo, hi), v) in self.lo.iter_mut().zip(&mut self.hi).zip(c) {
            *lo = min(*lo, v);
            *hi = max(*hi, v);
        }
    }

    /// The largest channel's range of the samples clamped to [0, 1] (clamping is monotone, so
    /// that of the raw range), 0 before any sample.
    fn contrast(&self) -> f64 {
        let mut worst = 0.0;
        for k in 0..3 {
            worst = max(worst, clamp(self.hi[k]) - clamp(self.lo[k]));
        }
        worst
    }
}

/// [`Pattern::Sobol`]'s refinement of a contrasty pixel: Sobol samples `shoot(x, y)` in rounds
/// of 4, 16, … (at most `4^max_depth`); after each round the pixel stops when the range of
/// everything seen (the `level0` samples and the Sobol ones) is within `threshold` or the
/// standard error of its mean is within `threshold / 4` in every channel. The result is the
/// mean of the Sobol samples.
pub(super) fn refine_sobol(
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
    let points = SobolPixel::new(scramble);
    let (mut total, mut sum, mut sq) = ([0.0f64; 3], [0.0f64; 3], [0.0f64; 3]);
    // The level-0 samples count in the spread and its moments (not in the colour): four
    // Sobol samples that happen to agree must not hide the contrast the corners saw.
    let moments = |c: [f64; 3], sum: &mut [f64; 3], sq: &mut [f64; 3]| {
        for ((s, q), v) in sum.iter_mut().zip(sq.iter_mut()).zip(c) {
            let v = clamp(v);
            *s += v;
            *q += v * v;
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
            let (x, y) = points.point(n);
            let c = shoot(f64::from(x), f64::from(y));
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
