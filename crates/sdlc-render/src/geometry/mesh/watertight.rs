//! The watertight ray/triangle test of Woop, Benthin and Wald (JCGT 2013), in f64.
//!
//! The ray is translated to the origin and sheared so it runs along +z; each triangle vertex is
//! transformed by the same arithmetic, so a vertex shared by two triangles lands on the same 2-D
//! point in both. The three 2-D edge functions U, V, W then decide coverage. Two refinements
//! make the test watertight without the paper's "fall back to higher precision" step:
//!
//! - each edge function's sign is exact (an error-free product expansion when the plain f64
//!   value is too close to zero to trust), and the same edge seen from the two triangles that
//!   share it gives exactly opposite values;
//! - an edge function that is exactly zero (the ray passes through the edge or a vertex) takes
//!   the sign it would have for the ray origin moved by an infinitesimal (ε, ε²) in the sheared
//!   plane (symbolic perturbation). A generic point lies inside exactly one triangle of a fan,
//!   so a ray through a shared edge or vertex of a closed mesh is counted once on entry and
//!   once on exit, never zero or twice.

use glam::DVec3;

/// A ray prepared for the shear transform (computed once per ray).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RayFrame {
    o: DVec3,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f64,
    sy: f64,
    sz: f64,
}

impl RayFrame {
    /// `None` for a zero or non-finite direction.
    pub(crate) fn new(o: DVec3, d: DVec3) -> Option<RayFrame> {
        if !o.is_finite() || !d.is_finite() || d == DVec3::ZERO {
            return None;
        }
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding of the projected triangle: swap when looking down -kz.
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Some(RayFrame {
            o,
            kx,
            ky,
            kz,
            sx: d[kx] / d[kz],
            sy: d[ky] / d[kz],
            sz: 1.0 / d[kz],
        })
    }
}

/// A crossing of one triangle: the ray parameter, the barycentric weights of the three
/// vertices (they sum to 1), and whether the ray runs against the triangle's winding normal
/// (`(b - a) × (c - a)`), i.e. enters the solid if the triangle is wound counter-clockwise seen
/// from outside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TriHit {
    pub t: f64,
    pub bary: [f64; 3],
    pub entering: bool,
}

/// Intersects the ray of `frame` with triangle `(a, b, c)`, accepting `tmin < t < tmax`.
pub(crate) fn intersect(
    frame: &RayFrame,
    a: DVec3,
    b: DVec3,
    c: DVec3,
    tmin: f64,
    tmax: f64,
) -> Option<TriHit> {
    let f = frame;
    let a = a - f.o;
    let b = b - f.o;
    let c = c - f.o;
    let (ax, ay) = (a[f.kx] - f.sx * a[f.kz], a[f.ky] - f.sy * a[f.kz]);
    let (bx, by) = (b[f.kx] - f.sx * b[f.kz], b[f.ky] - f.sy * b[f.kz]);
    let (cx, cy) = (c[f.kx] - f.sx * c[f.kz], c[f.ky] - f.sy * c[f.kz]);

    let u = det2(cx, cy, bx, by);
    let v = det2(ax, ay, cx, cy);
    let w = det2(bx, by, ax, ay);
    let su = effective_sign(u, cx, cy, bx, by);
    let sv = effective_sign(v, ax, ay, cx, cy);
    let sw = effective_sign(w, bx, by, ax, ay);
    if su == 0 || su != sv || su != sw {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let (az, bz, cz) = (f.sz * a[f.kz], f.sz * b[f.kz], f.sz * c[f.kz]);
    let t = (u * az + v * bz + w * cz) / det;
    if !(t > tmin && t < tmax) {
        return None;
    }
    let inv = 1.0 / det;
    Some(TriHit {
        t,
        bary: [u * inv, v * inv, w * inv],
        // det > 0 exactly when the projected triangle is clockwise in the sheared frame,
        // i.e. the ray travels against the winding normal (checked by a unit test).
        entering: det > 0.0,
    })
}

/// The sign of edge function `fx·sy - fy·sx` (value `e`, exact in sign) after the symbolic
/// perturbation of the ray origin by (ε, ε²): when `e` is exactly zero the sign is that of its
/// gradient along the perturbation.
fn effective_sign(e: f64, fx: f64, fy: f64, sx: f64, sy: f64) -> i8 {
    if e > 0.0 {
        return 1;
    }
    if e < 0.0 {
        return -1;
    }
    // e(p) = (f - p) × (s - p); de/dpx = fy - sy, de/dpy = sx - fx. Subtraction of two
    // floats has an exact sign, so these tie-breaks are exact too.
    let gx = fy - sy;
    if gx != 0.0 {
        return if gx > 0.0 { 1 } else { -1 };
    }
    let gy = sx - fx;
    if gy > 0.0 {
        1
    } else if gy < 0.0 {
        -1
    } else {
        0
    }
}

/// `fx·sy - fy·sx` with an exact sign (the magnitude is approximate only when tiny).
/// Swapping the two points negates the result exactly.
pub(crate) fn det2(fx: f64, fy: f64, sx: f64, sy: f64) -> f64 {
    let p1 = fx * sy;
    let p2 = fy * sx;
    let d = p1 - p2;
    // |fl(p1 - p2) - exact| <= ε(|p1| + |p2|) + ε|d| with ε = 2^-53: a margin of 3ε is safe.
    let bound = 3.330_669_073_875_471_6e-16 * (p1.abs() + p2.abs());
    if d.abs() > bound || !d.is_finite() {
        return d;
    }
    exact_det2(fx, fy, sx, sy)
}

/// Shewchuk's error-free expansion of `a·b - c·d` (Two_Product, Two_Two_Diff); returns the
/// most significant non-zero component, which carries the exact sign.
fn exact_det2(fx: f64, fy: f64, sx: f64, sy: f64) -> f64 {
    let (a1, a0) = two_product(fx, sy);
    let (b1, b0) = two_product(fy, sx);
    // Two_Two_Diff(a1, a0, b1, b0) -> x3 x2 x1 x0 (increasing significance towards x3).
    let (j, z0, x0) = two_one_diff(a1, a0, b0);
    let (x3, x2, x1) = two_one_diff(j, z0, b1);
    for x in [x3, x2, x1, x0] {
        if x != 0.0 {
            return x;
        }
    }
    0.0
}

fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let x = a + b;
    let bv = x - a;
    let av = x - bv;
    (x, (a - av) + (b - bv))
}

fn two_diff(a: f64, b: f64) -> (f64, f64) {
    let x = a - b;
    let bv = a - x;
    let av = x + bv;
    (x, (a - av) + (bv - b))
}

/// (a1 + a0) - b as a three-component expansion (x2 most significant).
fn two_one_diff(a1: f64, a0: f64, b: f64) -> (f64, f64, f64) {
    let (i, x0) = two_diff(a0, b);
    let (x2, x1) = two_sum(a1, i);
    (x2, x1, x0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hit(o: DVec3, d: DVec3, a: DVec3, b: DVec3, c: DVec3) -> Option<TriHit> {
        intersect(&RayFrame::new(o, d)?, a, b, c, 0.0, f64::INFINITY)
    }

    #[test]
    fn entering_matches_the_winding_normal() {
        let (a, b, c) = (
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        );
        let n = (b - a).cross(c - a);
        // Many directions, including each dominant axis and both signs.
        for (i, d) in [
            DVec3::new(0.1, 0.2, -1.0),
            DVec3::new(0.1, 0.2, 1.0),
            DVec3::new(3.0, 0.2, -1.0),
            DVec3::new(-3.0, 0.2, 1.0),
            DVec3::new(0.3, 4.0, -1.0),
            DVec3::new(0.3, -4.0, 1.0),
        ]
        .into_iter()
        .enumerate()
        {
            let o = DVec3::new(0.0, 0.0, 0.0) - d * 2.0;
            let h = hit(o, d, a, b, c).unwrap_or_else(|| panic!("ray {i} missed"));
            assert_eq!(h.entering, n.dot(d) < 0.0, "ray {i}");
            assert!((h.t - 2.0).abs() < 1e-12, "ray {i}: t = {}", h.t);
            let p = a * h.bary[0] + b * h.bary[1] + c * h.bary[2];
            assert!((p - (o + d * h.t)).length() < 1e-12, "ray {i}");
        }
    }

    #[test]
    fn respects_the_open_t_interval() {
        let (a, b, c) = (DVec3::X, DVec3::Y, DVec3::ZERO);
        let frame = RayFrame::new(DVec3::new(0.2, 0.2, 1.0), -DVec3::Z).unwrap();
        assert!(intersect(&frame, a, b, c, 0.0, 2.0).is_some());
        assert!(intersect(&frame, a, b, c, 1.0, 2.0).is_none());
        assert!(intersect(&frame, a, b, c, 0.0, 1.0).is_none());
        assert!(RayFrame::new(DVec3::ZERO, DVec3::ZERO).is_none());
    }

    #[test]
    fn a_ray_through_a_shared_edge_hits_exactly_one_triangle() {
        // Square split along its diagonal; rays exactly through the diagonal and through the
        // shared corners.
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let tris = [[0, 1, 2], [0, 2, 3]];
        for k in 0..=16 {
            let s = k as f64 / 16.0;
            for d in [DVec3::new(0.0, 0.0, -1.0), DVec3::new(0.3, -0.2, -1.0)] {
                let target = DVec3::new(s, s, 0.0);
                let o = target - d * 3.0;
                let n = tris
                    .iter()
                    .filter(|t| hit(o, d, p[t[0]], p[t[1]], p[t[2]]).is_some())
                    .count();
                let inside = s > 0.0 && s < 1.0;
                if inside {
                    assert_eq!(n, 1, "s = {s}, d = {d}");
                } else {
                    assert!(n <= 1, "s = {s}, d = {d}");
                }
            }
        }
    }

    #[test]
    fn det2_sign_is_exact_and_antisymmetric() {
        // 1e8+1 squared is not representable: the naive product difference rounds to 0.
        let a = 1e8 + 1.0;
        let (fx, fy, sx, sy) = (a, a - 1.0, a + 1.0, a);
        // fx·sy - fy·sx = a² - (a² - 1) = 1.
        assert!(det2(fx, fy, sx, sy) > 0.0);
        assert!(det2(sx, sy, fx, fy) < 0.0);
        assert_eq!(det2(1.0, 2.0, 2.0, 4.0), 0.0);
        assert_eq!(det2(3.0, 1.0, 1.0, 5.0), 14.0);
    }
}
