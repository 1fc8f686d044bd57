//! Shadow feelers towards a light in a scene without a BVH: each object's cone as that light
//! sees it, eight objects at a time in f32, so that a feeler finds the objects it may meet in
//! a few products ([`crate::accel::flat::Flat::transmission_to_light`]). Built once per light
//! and render; only culls: every candidate still gets its own f64 test.

use crate::accel::flat::{down32, halves};
use crate::accel::hot::{HotKind, HotPrim};
use crate::scene::prepare::Aabb64;
use glam::DVec3;
use wide::{CmpGe, f32x4};

/// Eight objects' bounding spheres as one light sees them, for shadow feelers towards that
/// light (see [`crate::accel::flat::Flat::transmission_to_light`]): in the list's normalised coordinates, the unit axis from
/// the light to each sphere's centre, the cosine of the (padded) half-angle the sphere
/// subtends, and the distance from the light below which a segment ending at the light cannot
/// reach it. A segment from the light to `o` can only meet the object if its direction is
/// within the cone and it is at least that long. Lanes past the end of the list are masked
/// off; a light inside a (padded) sphere gets a cosine of −2 and a distance of 0, which every
/// segment passes.
///
/// Conservative: the sphere's radius is padded by 1e-4 of itself and 1e-4 of the list's
/// half-size, the cosine lowered by 1e-4 and the distance by 1e-4 of itself, while the f32
/// arithmetic of the test errs by under 1e-6 of the segment's length (the segment is in
/// normalised units, below 1e18 in every component).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cone8 {
    axis: [[f32x4; 2]; 3],
    cos: [f32x4; 2],
    near: [f32x4; 2],
    lanes: i32,
}

/// The widening (relative and in half-sizes of the list's box) of the bounding spheres, and
/// the margin taken off the cosines and distances, of [`Cone8`].
const CONE_PAD: f64 = 1e-4;

impl Cone8 {
    /// The segment `l` (from the light, normalised units) in f32 for [`Cone8::test`], and its
    /// length; `None` when it is too long (or not finite) for the test's error bound.
    #[inline(always)]
    pub(crate) fn segment(l: DVec3) -> Option<([f32x4; 3], f32x4)> {
        let l32 = [l.x as f32, l.y as f32, l.z as f32];
        let len = (l32[0] * l32[0] + l32[1] * l32[1] + l32[2] * l32[2]).sqrt();
        (len < 1e18 && l.abs().max_element() < 1e18)
            .then(|| (l32.map(f32x4::splat), f32x4::splat(len)))
    }

    /// The lanes whose cone holds the segment `l` (from the light to the feeler's origin, in
    /// normalised units) of length `len`.
    #[inline(always)]
    pub(crate) fn test(&self, l: &[f32x4; 3], len: f32x4) -> i32 {
        let mut mask = 0;
        for h in 0..2 {
            let dot = l[0] * self.axis[0][h] + l[1] * self.axis[1][h] + l[2] * self.axis[2][h];
            let inside = dot.cmp_ge(self.cos[h] * len) & len.cmp_ge(self.near[h]);
            mask |= inside.move_mask() << (4 * h);
        }
        mask & self.lanes
    }

    /// The cones of the objects with boxes `boxes` and records `hot` seen from the light at
    /// `light`, in groups of eight: of a world-space sphere itself, else of its box's bounding
    /// sphere; in the list's coordinates `(world − centre) · inv_scale`.
    pub(crate) fn build(
        boxes: &[Aabb64],
        hot: &[HotPrim],
        (f_centre, inv_scale): (DVec3, f64),
        light: DVec3,
    ) -> Vec<Cone8> {
        let l = (light - f_centre) * inv_scale;
        boxes
            .chunks(8)
            .zip(hot.chunks(8).map(Some).chain(std::iter::repeat(None)))
            .map(|(c, h)| {
                let mut axis = [[0.0f32; 8]; 3];
                // Lanes left empty pass nothing: their mask bit is off.
                let mut cos = [2.0f32; 8];
                let mut near = [0.0f32; 8];
                let mut lanes = 0;
                for (k, bx) in c.iter().enumerate() {
                    if bx.is_empty() || !bx.is_finite() {
                        continue;
                    }
                    let lo = (bx.min - f_centre) * inv_scale;
                    let hi = (bx.max - f_centre) * inv_scale;
                    let (centre, r) = match h.and_then(|h| h.get(k)).map(|h| h.kind) {
                        Some(HotKind::Sphere { centre, k }) if k > 0.0 => {
                            ((centre - f_centre) * inv_scale, inv_scale / k)
                        }
                        _ => ((lo + hi) * 0.5, (hi - lo).length() * 0.5),
                    };
                    let r = r * (1.0 + CONE_PAD) + CONE_PAD;
                    let w = centre - l;
                    let dist = w.length();
                    lanes |= 1 << k;
                    if !(dist > r && dist.is_finite() && r.is_finite()) {
                        // The light is inside (or the numbers are not to be trusted): every
                        // feeler is a candidate.
                        cos[k] = -2.0;
                        continue;
                    }
                    let u = w / dist;
                    for a in 0..3 {
                        axis[a][k] = u[a] as f32;
                    }
                    let c = (1.0 - (r / dist) * (r / dist)).max(0.0).sqrt() - CONE_PAD;
                    cos[k] = down32(c);
                    near[k] = down32((dist - r) * (1.0 - CONE_PAD));
                }
                Cone8 {
                    axis: axis.map(halves),
                    cos: halves(cos),
                    near: halves(near),
                    lanes,
                }
            })
            .collect()
    }
}
