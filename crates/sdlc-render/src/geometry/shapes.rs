//! The analytic generic shapes of docs/language.md §2.4, intersected in object space in f64.
//!
//! Every solid shape reports the parameter intervals along the line `o + t·d` where the line is
//! inside the solid ([`Spans`]); the closest hit and the crossing list for CSG are both read from
//! those intervals, so entering and leaving always pair up, whatever the rounding. A tangent
//! (double root, an interval of length zero) is a miss. Rays parallel to a cylinder wall, through
//! a cone apex or along a face are handled explicitly, not by dividing by zero.
//!
//! The `square` has no inside: it reports a zero-length interval `[t, t]`, flagged `thin`.

use glam::{DVec2, DVec3};

/// One end of an interval: the parameter and the outward object-space normal there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    pub t: f64,
    pub normal: DVec3,
}

impl Bound {
    const NEG_INF: Bound = Bound {
        t: f64::NEG_INFINITY,
        normal: DVec3::Z,
    };
    const POS_INF: Bound = Bound {
        t: f64::INFINITY,
        normal: DVec3::Z,
    };
}

/// A parameter interval `[lo.t, hi.t]` inside the solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: Bound,
    pub hi: Bound,
}

/// Up to two disjoint intervals, sorted by `t` (the torus and the hourglass cone need two).
#[derive(Clone, Copy, Debug)]
pub struct Spans {
    pub len: usize,
    pub iv: [Interval; 2],
    /// A surface without inside (the square): each interval is one crossing.
    pub thin: bool,
}

const EMPTY_IV: Interval = Interval {
    lo: Bound::NEG_INF,
    hi: Bound::POS_INF,
};

impl Spans {
    pub const EMPTY: Spans = Spans {
        len: 0,
        iv: [EMPTY_IV; 2],
        thin: false,
    };

    fn push(&mut self, iv: Interval) {
        if self.len < 2 {
            self.iv[self.len] = iv;
            self.len += 1;
        }
    }

    pub fn as_slice(&self) -> &[Interval] {
        &self.iv[..self.len.min(2)]
    }
}

/// The analytic shapes (meshes live in `geometry`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Analytic {
    Sphere,
    Cube,
    /// `taperedCylinder s` (cylinder: s = 1, cone: s = 0).
    Tapered(f64),
    Torus,
    Plane,
    Square,
}

impl Analytic {
    /// Object-space bounds; `None` for the infinite plane.
    pub fn bounds(self) -> Option<[DVec3; 2]> {
        match self {
            Analytic::Sphere | Analytic::Cube => Some([DVec3::splat(-1.0), DVec3::splat(1.0)]),
            Analytic::Tapered(s) => {
                let r = 1.0f64.max(s.abs());
                Some([DVec3::new(-r, -r, 0.0), DVec3::new(r, r, 1.0)])
            }
            Analytic::Torus => Some([
                DVec3::new(-1.0 - TORUS_TUBE, -1.0 - TORUS_TUBE, -TORUS_TUBE),
                DVec3::new(1.0 + TORUS_TUBE, 1.0 + TORUS_TUBE, TORUS_TUBE),
            ]),
            Analytic::Plane => None,
            Analytic::Square => Some([DVec3::new(-1.0, -1.0, 0.0), DVec3::new(1.0, 1.0, 0.0)]),
        }
    }

    /// The intervals of the whole line `o + t·d` (any `t`) inside the shape.
    pub fn spans(self, o: DVec3, d: DVec3) -> Spans {
        match self {
            Analytic::Sphere => sphere(o, d),
            Analytic::Cube => cube(o, d),
            Analytic::Tapered(s) => tapered(o, d, s),
            Analytic::Torus => crate::geometry::torus::torus(o, d),
            Analytic::Plane => plane(o, d),
            Analytic::Square => square(o, d),
        }
    }

    /// The first crossing with `tmin < t < tmax` and whether it enters the solid (for the
    /// square: whether the ray runs against its normal). The same answer as the first bound
    /// of [`Analytic::spans`] in range, with less work for the common shapes.
    #[inline(always)]
    pub fn closest(self, o: DVec3, d: DVec3, tmin: f64, tmax: f64) -> Option<(Bound, bool)> {
        match self {
            Analytic::Sphere => sphere_closest(o, d, tmin, tmax),
            Analytic::Torus => crate::geometry::torus::torus_first(o, d, tmin, tmax),
            Analytic::Plane | Analytic::Square => {
                if d.z == 0.0 || !d.z.is_finite() {
                    return None;
                }
                // Moving away (or starting on it): t ≤ 0, refused without the division.
                if tmin >= 0.0 && (o.z >= 0.0) == (d.z > 0.0) {
                    return None;
                }
                let t = -o.z / d.z;
                if !(t > tmin && t < tmax) {
                    return None;
                }
                if self == Analytic::Square {
                    let p = o + d * t;
                    if !(p.x.abs() <= 1.0 && p.y.abs() <= 1.0) {
                        return None;
                    }
                }
                Some((
                    Bound {
                        t,
                        normal: DVec3::Z,
                    },
                    d.z < 0.0,
                ))
            }
            _ => {
                let spans = self.spans(o, d);
                for iv in spans.as_slice() {
                    if iv.lo.t > tmin && iv.lo.t < tmax {
                        return Some((iv.lo, true));
                    }
                    if iv.hi.t > tmin && iv.hi.t < tmax {
                        return Some((iv.hi, false));
                    }
                }
                None
            }
        }
    }

    /// Texture coordinates of an object-space surface point, each in [0, 1].
    pub fn uv(self, p: DVec3, n: DVec3) -> DVec2 {
        let angle = |y: f64, x: f64| (y.atan2(x) / std::f64::consts::TAU + 0.5).clamp(0.0, 1.0);
        let uv = match self {
            Analytic::Sphere => DVec2::new(
                angle(p.y, p.x),
                (0.5 + p.z.clamp(-1.0, 1.0).asin() / std::f64::consts::PI).clamp(0.0, 1.0),
            ),
            Analytic::Cube => {
                // The face's two other coordinates, mapped from [-1, 1] to [0, 1].
                let a = n.abs();
                let (x, y) = if a.x >= a.y && a.x >= a.z {
                    (p.y, p.z)
                } else if a.y >= a.z {
                    (p.x, p.z)
                } else {
                    (p.x, p.y)
                };
                DVec2::new(0.5 * (x + 1.0), 0.5 * (y + 1.0))
            }
            Analytic::Tapered(_) => {
                if n.x == 0.0 && n.y == 0.0 {
                    DVec2::new(0.5 * (p.x + 1.0), 0.5 * (p.y + 1.0))
                } else {
                    DVec2::new(angle(p.y, p.x), p.z)
                }
            }
            Analytic::Torus => {
                let rho = (p.x * p.x + p.y * p.y).sqrt();
                DVec2::new(angle(p.y, p.x), angle(p.z, rho - 1.0))
            }
            Analytic::Plane => DVec2::new(p.x.rem_euclid(1.0), p.y.rem_euclid(1.0)),
            Analytic::Square => DVec2::new(0.5 * (p.x + 1.0), 0.5 * (p.y + 1.0)),
        };
        if uv.is_finite() {
            uv.clamp(DVec2::ZERO, DVec2::ONE)
        } else {
            DVec2::ZERO
        }
    }
}

/// Tube radius of the generic torus (ring radius 1).
pub const TORUS_TUBE: f64 = 0.2;

/// The two roots of `a t² + 2 b t + c = 0` given its quarter-discriminant `disc = b² − a c > 0`,
/// computed without cancellation (Numerical Recipes §5.6): returns them sorted; one may be
/// infinite when `a` is zero.
fn stable_roots(a: f64, b: f64, c: f64, disc: f64) -> (f64, f64) {
    let q = -(b + disc.sqrt().copysign(b));
    let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q / a) };
    if r0 <= r1 { (r0, r1) } else { (r1, r0) }
}

fn sphere(o: DVec3, d: DVec3) -> Spans {
    let a = d.length_squared();
    if a == 0.0 || !a.is_finite() {
        return Spans::EMPTY;
    }
    let b = o.dot(d);
    // Ray Tracing Gems ch. 7: b² − ac = a (r² − |o − (b/a) d|²), free of the cancellation of
    // the textbook form when the sphere is small and far away.
    let f = o - d * (b / a);
    let disc = a * (1.0 - f.length_squared());
    if disc <= 0.0 || !disc.is_finite() {
        return Spans::EMPTY;
    }
    let c = o.length_squared() - 1.0;
    let (t0, t1) = stable_roots(a, b, c, disc);
    if t0 >= t1 {
        return Spans::EMPTY;
    }
    let mut s = Spans::EMPTY;
    s.push(Interval {
        lo: Bound {
            t: t0,
            normal: o + d * t0,
        },
        hi: Bound {
            t: t1,
            normal: o + d * t1,
        },
    });
    s
}

#[inline(always)]
fn sphere_closest(o: DVec3, d: DVec3, tmin: f64, tmax: f64) -> Option<(Bound, bool)> {
    let a = d.length_squared();
    let b = o.dot(d);
    let c = o.length_squared() - 1.0;
    // Outside and moving away: no crossing ahead (tmin ≥ 0 for every ray the tracer casts).
    if c > 0.0 && b > 0.0 && tmin >= 0.0 {
        return None;
    }
    // A clear miss from well outside, decided without the robust form's division: the
    // textbook quarter-discriminant b² − ac is off by a few ulps of b² + ac, so below
    // −1e-10 (b² + ac) the exact one is negative by far more than the robust form's own
    // error (a few ulps of a·|o|², which for |o|² > 1.1 is below 1e-15 (b² + ac)): both
    // forms say "miss", and every ray that is not refused here gets the robust test.
    if c > 0.1 {
        let (bb, ac) = (b * b, a * c);
        if ac > 1e-200 && bb - ac < -1e-10 * (bb + ac) {
            return None;
        }
    }
    let f = o - d * (b / a);
    let disc = a * (1.0 - f.length_squared());
    if !(disc > 0.0) || !disc.is_finite() {
        return None;
    }
    let (t0, t1) = stable_roots(a, b, c, disc);
    if !(t0 < t1) {
        return None;
    }
    if t0 > tmin && t0 < tmax {
        Some((
            Bound {
                t: t0,
                normal: o + d * t0,
            },
            true,
        ))
    } else if t1 > tmin && t1 < tmax {
        Some((
            Bound {
                t: t1,
                normal: o + d * t1,
            },
            false,
        ))
    } else {
        None
    }
}

fn cube(o: DVec3, d: DVec3) -> Spans {
    let mut lo = Bound::NEG_INF;
    let mut hi = Bound::POS_INF;
    for axis in 0..3 {
        let (oi, di) = (o[axis], d[axis]);
        if di == 0.0 {
            // Parallel to this pair of faces: inside the slab or not at all (on a face plane
            // exactly is a graze, a miss).
            if oi.abs() >= 1.0 || oi.is_nan() {
                return Spans::EMPTY;
            }
            continue;
        }
        let inv = 1.0 / di;
        let mut ta = (-1.0 - oi) * inv;
        let mut tb = (1.0 - oi) * inv;
        let mut na = DVec3::ZERO;
        na[axis] = -1.0;
        let mut nb = DVec3::ZERO;
        nb[axis] = 1.0;
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
            std::mem::swap(&mut na, &mut nb);
        }
        if ta > lo.t {
            lo = Bound { t: ta, normal: na };
        }
        if tb < hi.t {
            hi = Bound { t: tb, normal: nb };
        }
    }
    // An edge or corner touched exactly (lo == hi) is a graze.
    if lo.t < hi.t && lo.t.is_finite() && hi.t.is_finite() {
        let mut s = Spans::EMPTY;
        s.push(Interval { lo, hi });
        s
    } else {
        Spans::EMPTY
    }
}

fn plane(o: DVec3, d: DVec3) -> Spans {
    // The solid is the half-space z ≤ 0.
    let mut s = Spans::EMPTY;
    if d.z == 0.0 || !d.z.is_finite() {
        if o.z < 0.0 {
            s.push(EMPTY_IV);
        }
        return s;
    }
    let t = -o.z / d.z;
    if !t.is_finite() {
        return s;
    }
    let b = Bound {
        t,
        normal: DVec3::Z,
    };
    if d.z < 0.0 {
        s.push(Interval {
            lo: b,
            hi: Bound::POS_INF,
        });
    } else {
        s.push(Interval {
            lo: Bound::NEG_INF,
            hi: b,
        });
    }
    s
}

fn square(o: DVec3, d: DVec3) -> Spans {
    let mut s = Spans::EMPTY;
    s.thin = true;
    if d.z == 0.0 || !d.z.is_finite() {
        return s;
    }
    let t = -o.z / d.z;
    let p = o + d * t;
    if t.is_finite() && p.x.abs() <= 1.0 && p.y.abs() <= 1.0 {
        let b = Bound {
            t,
            normal: DVec3::Z,
        };
        s.push(Interval { lo: b, hi: b });
    }
    s
}

/// Radius 1 at z = 0, radius `s` at z = 1: the solid x² + y² ≤ (1 + (s − 1) z)², 0 ≤ z ≤ 1.
///
/// The quadric solid along the line is one interval, two half-lines or everything; each piece
/// is clipped to the slab 0 ≤ z ≤ 1. For s ≥ 0 at most one piece survives (the other nappe lies
/// beyond the apex, outside the slab); a negative s gives an hourglass with two.
fn tapered(o: DVec3, d: DVec3, s: f64) -> Spans {
    let k = s - 1.0;
    // The slab 0 ≤ z ≤ 1 and its cap normals.
    let (slab_lo, slab_hi) = if d.z == 0.0 {
        if o.z <= 0.0 || o.z >= 1.0 || o.z.is_nan() {
            return Spans::EMPTY;
        }
        (Bound::NEG_INF, Bound::POS_INF)
    } else {
        let t0 = -o.z / d.z;
        let t1 = (1.0 - o.z) / d.z;
        let b0 = Bound {
            t: t0,
            normal: -DVec3::Z,
        };
        let b1 = Bound {
            t: t1,
            normal: DVec3::Z,
        };
        if t0 < t1 { (b0, b1) } else { (b1, b0) }
    };

    let r0 = 1.0 + k * o.z;
    let a = d.x * d.x + d.y * d.y - k * k * d.z * d.z;
    let b = o.x * d.x + o.y * d.y - k * r0 * d.z;
    let wall = |t: f64| {
        let p = o + d * t;
        let n = DVec3::new(p.x, p.y, -k * (1.0 + k * p.z));
        Bound {
            t,
            normal: if n == DVec3::ZERO { DVec3::Z } else { n },
        }
    };
    // The pieces of the line where the quadric is ≤ 0.
    let mut pieces = [EMPTY_IV; 2];
    let mut n = 0;
    if k == 0.0 {
        // Straight cylinder: the robust 2-D form of the sphere test, and the parallel case.
        if a == 0.0 {
            if o.x * o.x + o.y * o.y < 1.0 {
                pieces[0] = EMPTY_IV;
                n = 1;
            }
        } else {
            let (fx, fy) = (o.x - d.x * (b / a), o.y - d.y * (b / a));
            let disc = a * (1.0 - (fx * fx + fy * fy));
            if disc > 0.0 {
                let c = o.x * o.x + o.y * o.y - 1.0;
                let (t0, t1) = stable_roots(a, b, c, disc);
                if t0 < t1 {
                    pieces[0] = Interval {
                        lo: wall(t0),
                        hi: wall(t1),
                    };
                    n = 1;
                }
            }
        }
    } else {
        let c = o.x * o.x + o.y * o.y - r0 * r0;
        let disc = b * b - a * c;
        if a == 0.0 {
            // Parallel to a generator line of the cone: the quadric is linear in t.
            if b == 0.0 {
                if c < 0.0 {
                    pieces[0] = EMPTY_IV;
                    n = 1;
                }
            } else {
                let t = -c / (2.0 * b);
                pieces[0] = if b > 0.0 {
                    Interval {
                        lo: Bound::NEG_INF,
                        hi: wall(t),
                    }
                } else {
                    Interval {
                        lo: wall(t),
                        hi: Bound::POS_INF,
                    }
                };
                n = 1;
            }
        } else if disc > 0.0 {
            let (t0, t1) = stable_roots(a, b, c, disc);
            if a > 0.0 {
                if t0 < t1 {
                    pieces[0] = Interval {
                        lo: wall(t0),
                        hi: wall(t1),
                    };
                    n = 1;
                }
            } else {
                pieces[0] = Interval {
                    lo: Bound::NEG_INF,
                    hi: wall(t0),
                };
                pieces[1] = Interval {
                    lo: wall(t1),
                    hi: Bound::POS_INF,
                };
                n = 2;
            }
        } else if a < 0.0 && disc == 0.0 {
            // Through the apex along a steep line: inside on both sides of the apex point.
            pieces[0] = EMPTY_IV;
            n = 1;
        }
    }
    let mut out = Spans::EMPTY;
    for p in &pieces[..n] {
        let lo = if p.lo.t >= slab_lo.t { p.lo } else { slab_lo };
        let hi = if p.hi.t <= slab_hi.t { p.hi } else { slab_hi };
        if lo.t < hi.t && lo.t.is_finite() && hi.t.is_finite() {
            out.push(Interval { lo, hi });
        }
    }
    if out.len == 2 && out.iv[1].lo.t < out.iv[0].lo.t {
        out.iv.swap(0, 1);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first(s: Spans) -> Option<(f64, f64)> {
        s.as_slice().first().map(|i| (i.lo.t, i.hi.t))
    }

    #[test]
    fn sphere_hits_and_tangent_misses() {
        let s = sphere(DVec3::new(0.0, 0.0, -5.0), DVec3::Z);
        assert_eq!(first(s), Some((4.0, 6.0)));
        // Exactly tangent: a double root is a miss.
        assert!(sphere(DVec3::new(1.0, 0.0, -5.0), DVec3::Z).len == 0);
        // Small sphere far away, the case where the textbook discriminant cancels.
        let (o, d) = (DVec3::new(0.0, 0.0, -1e7), DVec3::Z);
        let s = sphere(o, d);
        let (t0, t1) = first(s).expect("hit");
        assert!((t0 - (1e7 - 1.0)).abs() < 1e-8 && (t1 - (1e7 + 1.0)).abs() < 1e-8);
    }

    #[test]
    fn cube_slabs_parallel_and_edges() {
        let s = cube(DVec3::new(0.0, 0.0, -5.0), DVec3::Z);
        let iv = s.as_slice()[0];
        assert_eq!((iv.lo.t, iv.hi.t), (4.0, 6.0));
        assert_eq!(iv.lo.normal, -DVec3::Z);
        // Along a face plane: graze, miss.
        assert_eq!(cube(DVec3::new(1.0, 0.0, -5.0), DVec3::Z).len, 0);
        // From inside.
        let iv = cube(DVec3::ZERO, DVec3::X).as_slice()[0];
        assert_eq!((iv.lo.t, iv.hi.t), (-1.0, 1.0));
    }

    #[test]
    fn cylinder_parallel_to_axis_and_caps() {
        let s = tapered(DVec3::new(0.5, 0.0, -1.0), DVec3::Z, 1.0);
        let iv = s.as_slice()[0];
        assert_eq!((iv.lo.t, iv.hi.t), (1.0, 2.0));
        assert_eq!(iv.lo.normal, -DVec3::Z);
        assert_eq!(tapered(DVec3::new(1.5, 0.0, -1.0), DVec3::Z, 1.0).len, 0);
        // Side hit.
        let iv = tapered(DVec3::new(-5.0, 0.0, 0.5), DVec3::X, 1.0).as_slice()[0];
        assert_eq!((iv.lo.t, iv.hi.t), (4.0, 6.0));
    }

    #[test]
    fn cone_apex_and_generator_parallel() {
        // Straight down the axis through the apex.
        let iv = tapered(DVec3::new(0.0, 0.0, 3.0), -DVec3::Z, 0.0).as_slice()[0];
        assert!((iv.lo.t - 2.0).abs() < 1e-12 && (iv.hi.t - 3.0).abs() < 1e-12);
        // Parallel to a generator line (slope 1): a = 0. Inside the cone, this line enters
        // through the base at z = 0 and leaves through the far wall at z = 0.625.
        let d = DVec3::new(-1.0, 0.0, 1.0);
        let s = tapered(DVec3::new(0.5, 0.0, -0.25), d, 0.0);
        assert_eq!(s.len, 1);
        let iv = s.as_slice()[0];
        assert!(
            (iv.lo.t - 0.25).abs() < 1e-12 && (iv.hi.t - 0.875).abs() < 1e-12,
            "{iv:?}"
        );
        // The same slope outside the cone by 0.25 meets only the other nappe: a miss.
        assert_eq!(tapered(DVec3::new(1.5, 0.0, -0.25), d, 0.0).len, 0);
        // Horizontal ray at z = 0.5: radius 0.5.
        let iv = tapered(DVec3::new(-5.0, 0.0, 0.5), DVec3::X, 0.0).as_slice()[0];
        assert!((iv.lo.t - 4.5).abs() < 1e-12 && (iv.hi.t - 5.5).abs() < 1e-12);
    }

    #[test]
    fn plane_is_a_half_space() {
        let s = plane(DVec3::new(0.0, 0.0, 1.0), -DVec3::Z);
        assert_eq!(s.as_slice()[0].lo.t, 1.0);
        assert!(s.as_slice()[0].hi.t.is_infinite());
        let s = plane(DVec3::new(0.0, 0.0, -1.0), DVec3::X);
        assert_eq!(s.len, 1);
        assert_eq!(plane(DVec3::new(0.0, 0.0, 1.0), DVec3::X).len, 0);
    }
}
