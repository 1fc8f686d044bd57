//! World-space boxes in f64: every node's conservative bounds, and the boxes the scene
//! queries clip rays against.

use glam::{DAffine3, DVec3};

/// An axis-aligned box in world space; coordinates may be infinite (planes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Aabb64 {
    pub min: DVec3,
    pub max: DVec3,
}

impl Aabb64 {
    pub const EMPTY: Aabb64 = Aabb64 {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };
    pub const ALL: Aabb64 = Aabb64 {
        min: DVec3::splat(f64::NEG_INFINITY),
        max: DVec3::splat(f64::INFINITY),
    };

    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    pub fn union(&self, o: &Aabb64) -> Aabb64 {
        Aabb64 {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    pub fn overlap(&self, o: &Aabb64) -> Aabb64 {
        let b = Aabb64 {
            min: self.min.max(o.min),
            max: self.max.min(o.max),
        };
        if b.is_empty() { Aabb64::EMPTY } else { b }
    }

    /// Grown by a relative margin, so rounding in the shape tests and in f32 never cuts a
    /// surface off.
    pub fn widened(&self, rel: f64) -> Aabb64 {
        if self.is_empty() || !self.is_finite() {
            return *self;
        }
        let m = self.min.abs().max(self.max.abs()).max_element();
        let pad = DVec3::splat(rel * m + f64::MIN_POSITIVE);
        Aabb64 {
            min: self.min - pad,
            max: self.max + pad,
        }
    }

    /// The parameter range `[t0, t1]` of `o + t·d` inside the box, clipped to `[tmin, tmax]`.
    #[inline]
    pub fn clip(&self, o: DVec3, inv_d: DVec3, tmin: f64, tmax: f64) -> Option<(f64, f64)> {
        let mut t0 = tmin;
        let mut t1 = tmax;
        for a in 0..3 {
            let (lo, hi) = (self.min[a], self.max[a]);
            if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
                continue;
            }
            let ta = (lo - o[a]) * inv_d[a];
            let tb = (hi - o[a]) * inv_d[a];
            // NaN (0·∞ for a ray in a face plane) keeps the old bound: conservative.
            let (near, far) = if ta <= tb { (ta, tb) } else { (tb, ta) };
            if near > t0 {
                t0 = near;
            }
            if far < t1 {
                t1 = far;
            }
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }
}

/// The box around the eight corners of the object-space box `b` mapped by `fwd`.
pub(crate) fn transform_box(fwd: &DAffine3, b: [DVec3; 2]) -> Aabb64 {
    let mut out = Aabb64::EMPTY;
    for i in 0..8 {
        let p = DVec3::new(
            if i & 1 == 0 { b[0].x } else { b[1].x },
            if i & 2 == 0 { b[0].y } else { b[1].y },
            if i & 4 == 0 { b[0].z } else { b[1].z },
        );
        let q = fwd.transform_point3(p);
        out.min = out.min.min(q);
        out.max = out.max.max(q);
    }
    out
}
