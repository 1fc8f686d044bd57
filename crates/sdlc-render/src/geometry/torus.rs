//! The generic torus (ring radius 1 about the z axis, tube radius 0.2) and a robust real-root
//! finder for its quartic.
//!
//! Why not Ferrari's closed form: `../shared/bench/torus_quartic_error.py` measured that the
//! closed form fails in f32 at distance 1e3 and in f64 at 1e5, because the quartic's
//! coefficients grow like |o|⁴ and cancel. So:
//! 1. the line is clipped to the torus's bounding sphere (radius 1.2) with the stable sphere
//!    test and to the slab |z| ≤ 0.2, and the origin is moved to the start of that range, so
//!    every coefficient is O(1) (both ends of the range are outside the tube);
//! 2. the direction is normalised, so the parameter range is at most the sphere's diameter;
//! 3. the real roots in that range are isolated by splitting it at the roots of the derivative
//!    (which are in turn isolated by the roots of the second derivative, a quadratic), so each
//!    piece is monotone and holds at most one root, found by a bracketed Newton iteration that
//!    falls back to bisection (it can neither miss a sign change nor jump to another root).
//!
//! A tangent (the polynomial touches zero without changing sign) is a miss.

use crate::geometry::shapes::{Bound, Interval, Spans, TORUS_TUBE};
use glam::DVec3;

const RING: f64 = 1.0;
/// Root pairs closer than this (object units) are a tangent; see [`torus`].
const TANGENT_WIDTH: f64 = 1e-7;

/// The line clipped to the bounding sphere and the slab, with the origin moved to the start.
struct Setup {
    /// Shifted origin (on the sphere or the slab) and unit direction.
    os: DVec3,
    dn: DVec3,
    /// |d| of the caller's direction, and the shift along `dn`.
    len: f64,
    s0: f64,
    /// Length of the range along `dn`.
    span: f64,
    coeffs: [f64; 5],
}

#[inline]
fn setup(o: DVec3, d: DVec3, tube: f64) -> Option<Setup> {
    let len = d.length();
    if len == 0.0 || !len.is_finite() || !o.is_finite() {
        return None;
    }
    let dn = d / len;
    // Only the slab |z| ≤ tube can hold the tube: clip to it first (cheap, and it shortens
    // the range the root finder searches, most of all for grazing and shadow rays).
    let (mut s0, mut s1) = if dn.z != 0.0 {
        let z0 = (-tube - o.z) / dn.z;
        let z1 = (tube - o.z) / dn.z;
        if z0 < z1 { (z0, z1) } else { (z1, z0) }
    } else if o.z.abs() < tube {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        return None;
    };
    // Bounding sphere, robust form (Ray Tracing Gems ch. 7) with a unit direction.
    let rb = RING + tube;
    let b = o.dot(dn);
    let f = o - dn * b;
    let disc = rb * rb - f.length_squared();
    if !(disc > 0.0) {
        return None;
    }
    let c = o.length_squared() - rb * rb;
    let q = -(b + disc.sqrt().copysign(b));
    let (mut b0, mut b1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q) };
    if b0 > b1 {
        std::mem::swap(&mut b0, &mut b1);
    }
    s0 = s0.max(b0);
    s1 = s1.min(b1);
    let span = s1 - s0;
    if !(span > 0.0) {
        return None;
    }
    let os = o + dn * s0;
    // Through the hole: ρ² is convex along the ray, so on the clipped segment it is largest
    // at an end; with both ends well inside the hole the segment cannot reach the tube
    // (whose nearest points to the axis are at ρ = RING − tube). Shadow and primary rays
    // through the ring skip the quartic.
    let hole = (RING - tube) * (RING - tube) * (1.0 - 1e-6);
    let oe = os + dn * span;
    if tube < RING && os.x * os.x + os.y * os.y < hole && oe.x * oe.x + oe.y * oe.y < hole {
        return None;
    }
    Some(Setup {
        os,
        dn,
        len,
        s0,
        span,
        coeffs: quartic_coeffs_with_tube(os, dn, tube),
    })
}

impl Setup {
    fn bound(&self, u: f64) -> Bound {
        Bound {
            t: (self.s0 + u) / self.len,
            normal: torus_normal(self.os + self.dn * u),
        }
    }

    /// A little past both ends, so a root right at the sphere (the outer equator) is kept.
    fn slack(&self) -> f64 {
        1e-9 * (1.0 + self.span)
    }
}

pub(crate) fn torus(o: DVec3, d: DVec3) -> Spans {
    torus_with_tube(o, d, TORUS_TUBE)
}

/// The spans of a torus of ring radius 1 and any tube radius `tube` in (0, 1) along
/// `o + t·d`. SDL's torus is `tube` = 0.2; the general form lets the stress suite check the
/// solver on thin and fat tubes too.
pub fn torus_with_tube(o: DVec3, d: DVec3, tube: f64) -> Spans {
    let Some(su) = setup(o, d, tube) else {
        return Spans::EMPTY;
    };
    let slack = su.slack();
    let mut roots = [0.0f64; 4];
    let n = real_roots_quartic(&su.coeffs, -slack, su.span + slack, &mut roots);
    // The line starts and ends outside the torus, so crossings pair up; an odd count can
    // only come from a root at an end of the range that rounding split: drop the last.
    let n = n - n % 2;
    let mut out = Spans::EMPTY;
    for pair in roots[..n].chunks_exact(2) {
        let (u0, u1) = (pair[0], pair[1]);
        // Two roots closer than f64 can resolve come from a tangent whose minimum rounded
        // below zero (a penetration depth under ~1e-15): a graze, so a miss.
        if !(u1 - u0 > TANGENT_WIDTH) {
            continue;
        }
        let iv = Interval {
            lo: su.bound(u0),
            hi: su.bound(u1),
        };
        if out.len < 2 {
            out.iv[out.len] = iv;
            out.len += 1;
        }
    }
    out
}

/// The first crossing with `tmin < t < tmax` (t in units of `d`), whether it enters the tube,
/// without finding the roots beyond it. Agrees with [`torus`] (the same tangent rule).
pub(crate) fn torus_first(o: DVec3, d: DVec3, tmin: f64, tmax: f64) -> Option<(Bound, bool)> {
    let su = setup(o, d, TORUS_TUBE)?;
    let slack = su.slack();
    let mut lo = (tmin * su.len - su.s0).max(-slack);
    let hi = (tmax * su.len - su.s0).min(su.span + slack);
    let c = &su.coeffs;
    while lo < hi {
        let mut r = [0.0f64; 1];
        if real_roots_quartic(c, lo, hi, &mut r) == 0 {
            return None;
        }
        let u = r[0];
        let entering = horner(c, u - TANGENT_WIDTH * 0.5) > 0.0;
        // A pair of roots within the tangent width is a graze: look beyond it.
        if entering && horner(c, u + TANGENT_WIDTH) > 0.0 {
            lo = u + TANGENT_WIDTH;
            continue;
        }
        let b = su.bound(u);
        return (b.t > tmin && b.t < tmax).then_some((b, entering));
    }
    None
}

/// Outward normal: from the nearest point of the ring circle to `p`.
fn torus_normal(p: DVec3) -> DVec3 {
    let rho = (p.x * p.x + p.y * p.y).sqrt();
    if rho == 0.0 {
        return DVec3::Z;
    }
    let n = DVec3::new(p.x - RING * p.x / rho, p.y - RING * p.y / rho, p.z);
    if n == DVec3::ZERO { DVec3::Z } else { n }
}

/// The torus's implicit function `(|p|² + R² − r²)² − 4R²(x² + y²)` along `o + u·d` with a
/// unit `d`, as ascending coefficients `c0..c4` (`c4` = 1).
fn quartic_coeffs_with_tube(o: DVec3, d: DVec3, tube: f64) -> [f64; 5] {
    let r2 = RING * RING;
    let g = d.length_squared();
    let h = 2.0 * o.dot(d);
    let k = o.length_squared() + r2 - tube * tube;
    let r4 = 4.0 * r2;
    [
        k * k - r4 * (o.x * o.x + o.y * o.y),
        2.0 * h * k - 2.0 * r4 * (o.x * d.x + o.y * d.y),
        h * h + 2.0 * g * k - r4 * (d.x * d.x + d.y * d.y),
        2.0 * g * h,
        g * g,
    ]
}

/// The torus's implicit function at `p` (negative inside the tube).
pub fn torus_implicit(p: DVec3) -> f64 {
    let k = p.length_squared() + RING * RING - TORUS_TUBE * TORUS_TUBE;
    k * k - 4.0 * RING * RING * (p.x * p.x + p.y * p.y)
}

#[inline(always)]
fn horner<const N: usize>(c: &[f64; N], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

fn derivative<const N: usize, const M: usize>(c: &[f64; N]) -> [f64; M] {
    let mut out = [0.0; M];
    for (i, o) in out.iter_mut().enumerate() {
        *o = c[i + 1] * (i + 1) as f64;
    }
    out
}

/// The root of `c` in `[a, b]` where it changes sign: Newton steps kept inside the shrinking
/// bracket, bisection when a step leaves it.
fn bracketed_root<const N: usize>(c: &[f64; N], mut a: f64, mut b: f64, fa: f64, tol: f64) -> f64 {
    let rising = fa < 0.0;
    let mut x = 0.5 * (a + b);
    for _ in 0..100 {
        let fx = horner(c, x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == rising {
            a = x;
        } else {
            b = x;
        }
        let mut dfx = 0.0;
        for (i, &ci) in c.iter().enumerate().skip(1).rev() {
            dfx = dfx * x + ci * i as f64;
        }
        let newton = x - fx / dfx;
        let next = if newton > a && newton < b && newton.is_finite() {
            newton
        } else {
            0.5 * (a + b)
        };
        if (next - x).abs() <= tol * (1.0 + x.abs()) || b - a <= tol * (1.0 + x.abs()) {
            return next;
        }
        x = next;
    }
    x
}

/// The real roots of a quartic (ascending coefficients) in `[lo, hi]`, sorted, into `out`:
/// the first `out.len()` of them. The turning points that split the range into monotone
/// pieces are found left to right, as the pieces are needed, so a caller that asks for one
/// root does not pay for the turning points beyond it.
pub(crate) fn real_roots_quartic(c: &[f64; 5], lo: f64, hi: f64, out: &mut [f64]) -> usize {
    let d1: [f64; 4] = derivative(c);
    let d2: [f64; 3] = derivative(&d1);
    // Roots of the quadratic second derivative, stable form.
    let mut s2 = [0.0f64; 2];
    let mut n2 = 0;
    let (qa, qb, qc) = (d2[2], 0.5 * d2[1], d2[0]);
    if qa != 0.0 {
        let disc = qb * qb - qa * qc;
        if disc > 0.0 {
            let q = -(qb + disc.sqrt().copysign(qb));
            let (mut r0, mut r1) = if q == 0.0 {
                (0.0, 0.0)
            } else {
                (qc / q, q / qa)
            };
            if r0 > r1 {
                std::mem::swap(&mut r0, &mut r1);
            }
            for r in [r0, r1] {
                if r > lo && r < hi {
                    s2[n2] = r;
                    n2 += 1;
                }
            }
        }
    }
    // The quartic's pieces end at the roots of the cubic first derivative (its turning
    // points), each found in a monotone piece of the cubic (between roots of the quadratic).
    // The turning points only split the range into monotone pieces: 1e-10 is plenty (a piece
    // that is not quite monotone near its end could only hide a pair of roots closer than
    // the tangent width). The roots themselves are polished to full precision.
    let mut quartic = Pieces::new(c, lo);
    let mut cubic = Pieces::new(&d1, lo);
    for &b in s2[..n2].iter().chain(std::iter::once(&hi)) {
        if let Some(turn) = cubic.root_up_to(b, 1e-10)
            && quartic
                .root_up_to(turn, 1e-16)
                .is_some_and(|r| quartic.push(r, out))
        {
            return quartic.found;
        }
    }
    if let Some(r) = quartic.root_up_to(hi, 1e-16) {
        quartic.push(r, out);
    }
    quartic.found
}

/// A left-to-right walk over the monotone pieces of the polynomial `c`: the start of the
/// current piece and the polynomial's value there.
struct Pieces<'a, const N: usize> {
    c: &'a [f64; N],
    a: f64,
    fa: f64,
    /// Roots pushed so far.
    found: usize,
}

impl<'a, const N: usize> Pieces<'a, N> {
    fn new(c: &'a [f64; N], lo: f64) -> Self {
        Pieces {
            c,
            a: lo,
            fa: horner(c, lo),
            found: 0,
        }
    }

    /// Ends the current piece at `b` (where `c` is monotone from the piece's start): its root,
    /// if `c` changes sign there. Only a sign change is a root: a value of exactly zero at a
    /// split point is a tangent (splits are turning points), and at the start of the range it
    /// is `tmin`. A `b` not beyond the start is skipped.
    fn root_up_to(&mut self, b: f64, tol: f64) -> Option<f64> {
        if !(b > self.a) {
            return None;
        }
        let fb = horner(self.c, b);
        let (a, fa) = (self.a, self.fa);
        self.a = b;
        self.fa = fb;
        ((fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0))
            .then(|| bracketed_root(self.c, a, b, fa, tol))
    }

    /// Stores root `r` in `out`; whether `out` is now full.
    fn push(&mut self, r: f64, out: &mut [f64]) -> bool {
        if let Some(slot) = out.get_mut(self.found) {
            *slot = r;
            self.found += 1;
        }
        self.found >= out.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_through_the_ring() {
        // Along the x axis in the ring's plane: crossings at ±0.8 and ±1.2.
        let s = torus(DVec3::new(-5.0, 0.0, 0.0), DVec3::X);
        assert_eq!(s.len, 2);
        let ts: Vec<f64> = s.as_slice().iter().flat_map(|i| [i.lo.t, i.hi.t]).collect();
        let want = [3.8, 4.2, 5.8, 6.2];
        for (t, w) in ts.iter().zip(want) {
            assert!((t - w).abs() < 1e-12, "{ts:?}");
        }
        // Down the axis: through the hole.
        assert_eq!(torus(DVec3::new(0.0, 0.0, 5.0), -DVec3::Z).len, 0);
        // Tangent to the top of the tube: a graze.
        assert_eq!(torus(DVec3::new(-5.0, 0.0, 0.2), DVec3::X).len, 0);
    }

    #[test]
    fn quartic_roots_of_known_polynomial() {
        // (x-1)(x-2)(x-3)(x-4) = x^4 -10x^3 +35x^2 -50x +24
        let mut out = [0.0; 4];
        let n = real_roots_quartic(&[24.0, -50.0, 35.0, -10.0, 1.0], 0.0, 10.0, &mut out);
        assert_eq!(n, 4);
        for (r, w) in out.iter().zip([1.0, 2.0, 3.0, 4.0]) {
            assert!((r - w).abs() < 1e-13);
        }
        // (x^2+1)^2: no real roots.
        assert_eq!(
            real_roots_quartic(&[1.0, 0.0, 2.0, 0.0, 1.0], -10.0, 10.0, &mut out),
            0
        );
    }
}
