//! The affine maps of IR transforms in the render frame: each transform with its inverse
//! ([`ir::Transform::inverse`], in f64), and the scale factor of a similarity (for spheres
//! traced in world space).

use glam::{DAffine3, DMat3, DVec3};
use sdlc_ir as ir;

/// The affine map of an IR transform and its inverse ([`ir::Transform::inverse`]) in the
/// render frame whose origin is `origin` (world coordinates), or `None` when it is singular.
pub(crate) fn affine_pair(t: &ir::Transform, origin: DVec3) -> Option<(DAffine3, DAffine3)> {
    let mut shifted = *t;
    shifted.0[3] -= origin.x;
    shifted.0[7] -= origin.y;
    shifted.0[11] -= origin.z;
    let i = shifted.inverse()?;
    let affine = |t: &ir::Transform| {
        DAffine3::from_mat3_translation(
            DMat3::from_cols(
                DVec3::new(t.at(0, 0), t.at(1, 0), t.at(2, 0)),
                DVec3::new(t.at(0, 1), t.at(1, 1), t.at(2, 1)),
                DVec3::new(t.at(0, 2), t.at(1, 2), t.at(2, 2)),
            ),
            DVec3::new(t.at(0, 3), t.at(1, 3), t.at(2, 3)),
        )
    };
    Some((affine(&shifted), affine(&i)))
}

/// The scale factor of a similarity (orthogonal columns of equal length, to 1e-12), else
/// `None`.
pub(crate) fn similarity_scale(m: &DMat3) -> Option<f64> {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let (la, lb, lc) = (a.length_squared(), b.length_squared(), c.length_squared());
    let tol = 1e-12 * la;
    let same = (la - lb).abs() <= tol && (la - lc).abs() <= tol;
    let orthogonal = a.dot(b).abs() <= tol && a.dot(c).abs() <= tol && b.dot(c).abs() <= tol;
    (same && orthogonal && la > 0.0).then(|| la.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The inversion as the renderer did it with glam before `ir::Transform::inverse`.
    fn glam_pair(t: &ir::Transform, origin: DVec3) -> Option<(DAffine3, DAffine3)> {
        let m = DMat3::from_cols(
            DVec3::new(t.at(0, 0), t.at(1, 0), t.at(2, 0)),
            DVec3::new(t.at(0, 1), t.at(1, 1), t.at(2, 1)),
            DVec3::new(t.at(0, 2), t.at(1, 2), t.at(2, 2)),
        );
        let tr = DVec3::new(t.at(0, 3), t.at(1, 3), t.at(2, 3)) - origin;
        let big = m.abs().to_cols_array().into_iter().fold(0.0f64, f64::max);
        if !(big > 0.0) || !big.is_finite() {
            return None;
        }
        let unit = m * (1.0 / big);
        let det = unit.determinant();
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv_m = unit.inverse() * (1.0 / big);
        if !inv_m.is_finite() {
            return None;
        }
        let inv = DAffine3::from_mat3_translation(inv_m, -(inv_m * tr));
        if !inv.translation.is_finite() {
            return None;
        }
        Some((DAffine3::from_mat3_translation(m, tr), inv))
    }

    #[test]
    fn the_ir_inverse_is_glams_bit_for_bit() {
        let mut rng = crate::testkit::Rng(7);
        let mut cases: Vec<ir::Transform> = vec![
            ir::Transform::IDENTITY,
            ir::Transform([0.0; 12]),
            ir::Transform([
                1e-320, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
            ]),
            ir::Transform([
                1e-200, 0.0, 0.0, 1e300, 0.0, 1e-200, 0.0, 0.0, 0.0, 0.0, 1e-200, 0.0,
            ]),
            ir::Transform([1.0, 2.0, 3.0, 0.0, 2.0, 4.0, 6.0, 0.0, 0.0, 0.0, 1.0, 0.0]),
            ir::Transform([
                2.0, 0.0, 0.0, -0.0, 0.0, 3.0, 0.0, -0.0, 0.0, 0.0, 4.0, -0.0,
            ]),
        ];
        for _ in 0..20_000 {
            let mut t = [0.0; 12];
            for v in &mut t {
                // Log-uniform magnitudes from 1e-8 to 1e8, either sign, some exact zeros.
                *v = if rng.next_f64() < 0.1 {
                    0.0
                } else {
                    rng.log_uniform(1e-8, 1e8)
                };
                if rng.next_f64() < 0.5 {
                    *v = -*v;
                }
            }
            cases.push(ir::Transform(t));
        }
        let bits = |a: &DAffine3| a.to_cols_array().map(f64::to_bits);
        for origin in [DVec3::ZERO, DVec3::new(1e10, -3e7, 2.5)] {
            for t in &cases {
                let (ours, theirs) = (affine_pair(t, origin), glam_pair(t, origin));
                assert_eq!(ours.is_some(), theirs.is_some(), "{t:?}");
                if let (Some(a), Some(b)) = (ours, theirs) {
                    assert_eq!(bits(&a.0), bits(&b.0), "{t:?}");
                    assert_eq!(bits(&a.1), bits(&b.1), "{t:?}");
                }
            }
        }
    }
}
