//! 3×4 affine matrices in `f64`: the current transformation and its building blocks.
//!
//! Kept here rather than taken from a math crate because the IR stores exactly these twelve
//! numbers and the lowering needs only products, the three SDL transforms and a conditioning
//! estimate.

use sdlc_ir::Transform;

/// The top three rows of a 4×4 affine matrix (the fourth row is `0 0 0 1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine(pub [[f64; 4]; 3]);

impl Affine {
    pub const IDENTITY: Affine = Affine([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ]);

    pub fn translation(x: f64, y: f64, z: f64) -> Affine {
        Affine([[1.0, 0.0, 0.0, x], [0.0, 1.0, 0.0, y], [0.0, 0.0, 1.0, z]])
    }

    pub fn scaling(x: f64, y: f64, z: f64) -> Affine {
        Affine([[x, 0.0, 0.0, 0.0], [0.0, y, 0.0, 0.0], [0.0, 0.0, z, 0.0]])
    }

    /// Right-handed rotation by `degrees` about `axis` (normalised here; must not be zero):
    /// Rodrigues' formula R = cI + s[u]× + (1 − c)uuᵀ.
    pub fn rotation(degrees: f64, axis: [f64; 3]) -> Option<Affine> {
        let big = axis.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        if big == 0.0 || !big.is_finite() {
            return None;
        }
        let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let mut a = axis;
        let mut len = norm(a);
        if !len.is_normal() {
            // Huge or tiny axes overflow or underflow when squared: divide by the largest
            // component first (only then, since it costs a rounding).
            a = axis.map(|v| v / big);
            len = norm(a);
        }
        let [x, y, z] = a.map(|v| v / len);
        let (s, c) = sin_cos_degrees(degrees);
        let t = 1.0 - c;
        Some(Affine([
            [c + t * x * x, t * x * y - s * z, t * x * z + s * y, 0.0],
            [t * x * y + s * z, c + t * y * y, t * y * z - s * x, 0.0],
            [t * x * z - s * y, t * y * z + s * x, c + t * z * z, 0.0],
        ]))
    }

    /// `self · m` (so `m` acts first).
    pub fn then(&self, m: &Affine) -> Affine {
        let a = &self.0;
        let b = &m.0;
        let mut r = [[0.0; 4]; 3];
        for i in 0..3 {
            for j in 0..4 {
                let mut v = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
                if j == 3 {
                    v += a[i][3];
                }
                r[i][j] = v;
            }
        }
        Affine(r)
    }

    pub fn is_identity(&self) -> bool {
        *self == Affine::IDENTITY
    }

    pub fn is_finite(&self) -> bool {
        self.0.iter().flatten().all(|v| v.is_finite())
    }

    pub fn to_transform(&self) -> Transform {
        let m = &self.0;
        Transform([
            m[0][0], m[0][1], m[0][2], m[0][3], //
            m[1][0], m[1][1], m[1][2], m[1][3], //
            m[2][0], m[2][1], m[2][2], m[2][3],
        ])
    }

    /// A cheap estimate of the ratio of the smallest to the largest singular value of the
    /// 3×3 part: |det A| / (‖A‖_F · ‖adj A‖_F).
    ///
    /// The exact ratio is |det A| / (σ_max(A) · σ_max(adj A)), since adj A = det A · A⁻¹ and
    /// σ_max(A⁻¹) = 1/σ_min(A). A Frobenius norm lies between the spectral norm and √3 times
    /// it, so the estimate lies between a third of the true ratio and the true ratio. Cofactors
    /// are 2×2 products, so the estimate stays accurate where σ_min² would underflow the
    /// precision of AᵀA. Returns 0 for a singular (or non-finite) matrix.
    pub fn conditioning(&self) -> f64 {
        // The ratio does not change when the matrix is scaled, so scale the largest entry to
        // 1 first: the determinant of a large, well-conditioned matrix must not overflow.
        let big = self
            .0
            .iter()
            .flat_map(|r| &r[..3])
            .fold(0.0f64, |a, v| a.max(v.abs()));
        if big == 0.0 || !big.is_finite() {
            return 0.0;
        }
        let m = self.0.map(|r| [r[0] / big, r[1] / big, r[2] / big]);
        let m = &m;
        let cof = |r0: usize, r1: usize, c0: usize, c1: usize| {
            m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
        };
        // Cofactor matrix C (C[i][j] of element (i, j)); adj A = Cᵀ has the same norm.
        let c = [
            [cof(1, 2, 1, 2), -cof(1, 2, 0, 2), cof(1, 2, 0, 1)],
            [-cof(0, 2, 1, 2), cof(0, 2, 0, 2), -cof(0, 2, 0, 1)],
            [cof(0, 1, 1, 2), -cof(0, 1, 0, 2), cof(0, 1, 0, 1)],
        ];
        let det = m[0][0] * c[0][0] + m[0][1] * c[0][1] + m[0][2] * c[0][2];
        let fa = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| m[i][j] * m[i][j])
            .sum::<f64>()
            .sqrt();
        let fc = c.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
        let r = det.abs() / (fa * fc);
        if r.is_finite() { r } else { 0.0 }
    }
}

/// Sine and cosine of an angle in degrees, exact at multiples of 90° (so `rotate 90 0 0 1`
/// gives exact zeros and ones instead of 6e-17).
pub fn sin_cos_degrees(degrees: f64) -> (f64, f64) {
    let r = degrees % 360.0;
    if r == 0.0 {
        return (0.0, 1.0);
    }
    let quarter = r / 90.0;
    if quarter.fract() == 0.0 {
        return match quarter as i64 {
            1 | -3 => (1.0, 0.0),
            2 | -2 => (0.0, -1.0),
            3 | -1 => (-1.0, 0.0),
            _ => (0.0, 1.0),
        };
    }
    r.to_radians().sin_cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(m: &Affine, p: [f64; 3]) -> [f64; 3] {
        let r = &m.0;
        [0, 1, 2].map(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + r[i][3])
    }

    #[test]
    fn rotation_is_right_handed() {
        let r = Affine::rotation(90.0, [0.0, 0.0, 2.0]).expect("axis");
        assert_eq!(apply(&r, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        let r = Affine::rotation(90.0, [1.0, 0.0, 0.0]).expect("axis");
        assert_eq!(apply(&r, [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        let r = Affine::rotation(-270.0, [0.0, 1.0, 0.0]).expect("axis");
        assert_eq!(apply(&r, [0.0, 0.0, 1.0]), [1.0, 0.0, 0.0]);
        assert!(Affine::rotation(10.0, [0.0; 3]).is_none());
        let huge = Affine::rotation(90.0, [0.0, 0.0, 1e300]).expect("axis");
        assert_eq!(apply(&huge, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        let tiny = Affine::rotation(90.0, [0.0, 0.0, 1e-300]).expect("axis");
        assert_eq!(apply(&tiny, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        let r = Affine::rotation(30.0, [1.0, 1.0, 0.0]).expect("axis");
        let p = apply(&r, [1.0, 1.0, 0.0]);
        assert!((p[0] - 1.0).abs() < 1e-15 && (p[1] - 1.0).abs() < 1e-15 && p[2].abs() < 1e-15);
    }

    #[test]
    fn post_multiplication_applies_the_last_transform_first() {
        let ct = Affine::translation(2.0, 0.0, 0.0).then(&Affine::scaling(0.5, 0.5, 2.0));
        assert_eq!(apply(&ct, [1.0, 1.0, 1.0]), [2.5, 0.5, 2.0]);
    }

    #[test]
    fn conditioning_brackets_the_singular_value_ratio() {
        assert!((Affine::IDENTITY.conditioning() - 1.0 / 3.0).abs() < 1e-15);
        let r = Affine::scaling(1.0, 1e-6, 1e-6).conditioning();
        assert!((1e-6 / 3.0..=1e-6).contains(&r), "{r}");
        let r = Affine::scaling(1.0, 1.0, 1e-12).conditioning();
        assert!((1e-12 / 3.0..=1e-12).contains(&r), "{r}");
        assert_eq!(Affine::scaling(1.0, 0.0, 1.0).conditioning(), 0.0);
        let big = Affine::scaling(1e200, 1e200, 1e200).conditioning();
        assert!((big - 1.0 / 3.0).abs() < 1e-15, "{big}");
        let tiny = Affine::scaling(1e-200, 1e-200, 1e-200).conditioning();
        assert!((tiny - 1.0 / 3.0).abs() < 1e-15, "{tiny}");
        let rot = Affine::rotation(33.0, [1.0, 2.0, 3.0]).expect("axis");
        let r = rot.then(&Affine::scaling(1e-11, 1.0, 1.0)).conditioning();
        assert!((1e-11 / 3.0..=1e-11 * 1.0000001).contains(&r), "{r}");
    }
}
