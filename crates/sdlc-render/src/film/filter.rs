//! Reconstruction filters: how a pixel's samples are placed around it and weighted.
//!
//! The box filter (Hill's, the default) averages samples spread over the pixel's own square.
//! The others are separable, wider than a pixel, and applied by *filter importance sampling*
//! (as pbrt-v4 does): each unit-square sample from the sampler is warped through the inverse
//! cumulative distribution of |f| along x and along y, so samples fall densely where the
//! filter is large, and each carries the sign of f(x)·f(y) as its weight; the pixel is the
//! weighted sum over the sum of the weights. Every pixel still takes only its own samples, so
//! the image stays independent of threads and tiles. One sample is always the pixel centre.

use std::sync::OnceLock;

/// The reconstruction filter of uniform sampling.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Filter {
    /// The pixel's square, every sample weighted 1 (Hill's; the default).
    #[default]
    Box,
    /// exp(−x²/2σ²) − exp(−r²/2σ²) with σ = 0.5 pixel, radius r = 1.5 pixels (pbrt's defaults).
    Gaussian,
    /// Mitchell–Netravali with B = C = 1/3, radius 2 pixels (negative lobes sharpen).
    Mitchell,
}

/// Points of each filter's tabulated inverse CDF.
const TABLE: usize = 1024;

struct Table {
    /// Cumulative distribution of |f| on `TABLE` equal steps of [−r, r], from 0 to 1.
    cdf: Vec<f64>,
}

impl Filter {
    /// Half-width of the filter's support in pixels.
    pub fn radius(self) -> f64 {
        match self {
            Filter::Box => 0.5,
            Filter::Gaussian => 1.5,
            Filter::Mitchell => 2.0,
        }
    }

    /// The 1-D filter at offset `x` (pixels) from the pixel centre.
    pub fn eval(self, x: f64) -> f64 {
        let x = x.abs();
        if !(x < self.radius()) {
            return 0.0;
        }
        match self {
            Filter::Box => 1.0,
            Filter::Gaussian => {
                let g = |v: f64| (-v * v / (2.0 * 0.25)).exp();
                g(x) - g(1.5)
            }
            Filter::Mitchell => {
                // Mitchell & Netravali 1988 on [−2, 2], B = C = 1/3.
                let (b, c) = (1.0 / 3.0, 1.0 / 3.0);
                if x < 1.0 {
                    ((12.0 - 9.0 * b - 6.0 * c) * x * x * x
                        + (-18.0 + 12.0 * b + 6.0 * c) * x * x
                        + (6.0 - 2.0 * b))
                        / 6.0
                } else {
                    ((-b - 6.0 * c) * x * x * x
                        + (6.0 * b + 30.0 * c) * x * x
                        + (-12.0 * b - 48.0 * c) * x
                        + (8.0 * b + 24.0 * c))
                        / 6.0
                }
            }
        }
    }

    fn table(self) -> &'static Table {
        static GAUSSIAN: OnceLock<Table> = OnceLock::new();
        static MITCHELL: OnceLock<Table> = OnceLock::new();
        let cell = match self {
            Filter::Gaussian => &GAUSSIAN,
            Filter::Box | Filter::Mitchell => &MITCHELL,
        };
        cell.get_or_init(|| {
            let r = self.radius();
            let step = 2.0 * r / TABLE as f64;
            let mut cdf = Vec::with_capacity(TABLE + 1);
            let mut acc = 0.0;
            cdf.push(0.0);
            for k in 0..TABLE {
                // Midpoint rule on each step.
                let x = -r + (k as f64 + 0.5) * step;
                acc += self.eval(x).abs() * step;
                cdf.push(acc);
            }
            if acc > 0.0 {
                for v in &mut cdf {
                    *v /= acc;
                }
            }
            Table { cdf }
        })
    }

    /// `u ∈ [0, 1)` warped to an offset from the centre distributed as |f|, and the sign of f
    /// there.
    fn warp_1d(self, u: f64) -> (f64, f64) {
        let r = self.radius();
        let t = self.table();
        // The step holding u: the last k with cdf[k] ≤ u.
        let k = t
            .cdf
            .partition_point(|&c| c <= u)
            .saturating_sub(1)
            .min(TABLE - 1);
        let (lo, hi) = match (t.cdf.get(k), t.cdf.get(k + 1)) {
            (Some(&lo), Some(&hi)) => (lo, hi),
            _ => (0.0, 1.0),
        };
        let frac = if hi > lo { (u - lo) / (hi - lo) } else { 0.5 };
        let x = -r + (k as f64 + frac.clamp(0.0, 1.0)) * (2.0 * r / TABLE as f64);
        let sign = if self.eval(x) < 0.0 { -1.0 } else { 1.0 };
        (x, sign)
    }

    /// Where the sample the sampler put at `(sx, sy)` of the unit pixel square goes, in pixel
    /// units from the pixel's top-left corner, and its weight. The box filter leaves it where
    /// it is with weight 1 (bit for bit: the default image does not change); the centre
    /// `(0.5, 0.5)` stays the centre for every filter.
    pub fn place(self, sx: f64, sy: f64) -> (f64, f64, f64) {
        if self == Filter::Box || (sx == 0.5 && sy == 0.5) {
            return (sx, sy, 1.0);
        }
        let (dx, wx) = self.warp_1d(sx);
        let (dy, wy) = self.warp_1d(sy);
        (0.5 + dx, 0.5 + dy, wx * wy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_have_their_published_shape() {
        // Mitchell B = C = 1/3: f(0) = 8/9, f(1) = 1/18, f(2) = 0, negative lobe near 1.5.
        let m = Filter::Mitchell;
        assert!((m.eval(0.0) - 8.0 / 9.0).abs() < 1e-12);
        assert!((m.eval(1.0) - 1.0 / 18.0).abs() < 1e-12);
        assert!(
            (m.eval(0.999_999_999) - 1.0 / 18.0).abs() < 1e-8,
            "continuous at 1"
        );
        assert!(m.eval(1.5) < 0.0);
        assert_eq!(m.eval(2.0), 0.0);
        // ∫ f = 1 for Mitchell–Netravali.
        let n = 100_000;
        let integral: f64 = (0..n)
            .map(|k| m.eval(-2.0 + (f64::from(k) + 0.5) * 4.0 / f64::from(n)) * 4.0 / f64::from(n))
            .sum();
        assert!((integral - 1.0).abs() < 1e-6, "{integral}");
        let g = Filter::Gaussian;
        assert!(g.eval(0.0) > g.eval(0.5) && g.eval(0.5) > g.eval(1.0) && g.eval(1.0) > 0.0);
        assert_eq!(g.eval(1.5), 0.0);
        assert_eq!(Filter::Box.eval(0.49), 1.0);
        assert_eq!(Filter::Box.eval(0.5), 0.0);
        assert_eq!(m.eval(f64::NAN), 0.0);
    }

    #[test]
    fn box_and_the_centre_are_untouched() {
        for (sx, sy) in [(0.0, 0.0), (0.25, 0.75), (0.999, 0.001)] {
            assert_eq!(Filter::Box.place(sx, sy), (sx, sy, 1.0));
        }
        for f in [Filter::Box, Filter::Gaussian, Filter::Mitchell] {
            assert_eq!(f.place(0.5, 0.5), (0.5, 0.5, 1.0));
        }
    }

    #[test]
    fn warped_samples_follow_the_filter() {
        // A histogram of warped stratified u over 16 bins of [−r, r] matches |f| (normalised),
        // and the weight is the sign of f where the sample lands.
        for f in [Filter::Gaussian, Filter::Mitchell] {
            let r = f.radius();
            let n = 64_000;
            let bins = 16;
            let mut hist = vec![0.0; bins];
            for k in 0..n {
                let u = (f64::from(k) + 0.5) / f64::from(n);
                let (x, s) = f.warp_1d(u);
                assert!(x >= -r && x <= r, "{f:?} {x}");
                assert_eq!(s, if f.eval(x) < 0.0 { -1.0 } else { 1.0 });
                let b = (((x + r) / (2.0 * r)) * bins as f64) as usize;
                hist[b.min(bins - 1)] += 1.0 / f64::from(n);
            }
            let total: f64 = (0..bins * 100)
                .map(|k| {
                    f.eval(-r + (k as f64 + 0.5) * 2.0 * r / (bins * 100) as f64)
                        .abs()
                })
                .sum();
            for (b, h) in hist.iter().enumerate() {
                let want: f64 = (0..100)
                    .map(|k| {
                        let x = -r + ((b * 100 + k) as f64 + 0.5) * 2.0 * r / (bins * 100) as f64;
                        f.eval(x).abs()
                    })
                    .sum::<f64>()
                    / total;
                assert!((h - want).abs() < 2e-3, "{f:?} bin {b}: {h} vs {want}");
            }
            // Symmetric: u and 1 − u land on opposite sides.
            let (a, _) = f.warp_1d(0.2);
            let (b, _) = f.warp_1d(0.8);
            assert!((a + b).abs() < 1e-3, "{f:?}: {a} {b}");
        }
    }
}
