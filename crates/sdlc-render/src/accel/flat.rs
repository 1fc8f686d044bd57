//! Small scenes: no BVH, every finite object's box is tested against the ray four at a time
//! (`wide::f64x4`, two SSE2 operations each on the baseline target), and only the objects
//! whose boxes the ray crosses get their own test, nearest box first, stopping once a box
//! starts beyond the closest hit so far.
//!
//! The box test is the scalar [`Aabb64::clip`]'s arithmetic lane by lane (the same f64
//! operations in the same order, so the same verdicts); it runs only for rays whose
//! reciprocal direction is finite in every component, where no lane can meet `0·∞`. Other
//! rays (a direction component of exactly zero, or below ~1e-308) take the scalar clip.

use crate::accel::hot::HotPrim;
use crate::geometry::intersect::{Hit, Scratch};
use crate::scene::prepare::{Aabb64, Prepared};
use glam::DVec3;
use wide::{CmpLe, f64x4};

/// Four boxes, by axis and lane; lanes past the end of the list are masked off.
#[derive(Clone, Copy, Debug)]
struct Group {
    lo: [f64x4; 3],
    hi: [f64x4; 3],
    /// Bit `k` set when lane `k` holds an object.
    lanes: i32,
}

/// The finite objects of a scene without a BVH (parallel to [`Prepared::finite`]).
#[derive(Debug, Default)]
pub(crate) struct Flat {
    groups: Vec<Group>,
    hot: Vec<HotPrim>,
    boxes: Vec<Aabb64>,
}

/// A ray broadcast to the four lanes; `None` when some component of its reciprocal
/// direction or its origin is not finite (those rays take the scalar clip).
struct WideRay {
    o: [f64x4; 3],
    inv: [f64x4; 3],
}

impl WideRay {
    #[inline(always)]
    fn new(o: DVec3, inv_d: DVec3) -> Option<WideRay> {
        if !(o.is_finite() && inv_d.is_finite()) {
            return None;
        }
        Some(WideRay {
            o: [f64x4::splat(o.x), f64x4::splat(o.y), f64x4::splat(o.z)],
            inv: [
                f64x4::splat(inv_d.x),
                f64x4::splat(inv_d.y),
                f64x4::splat(inv_d.z),
            ],
        })
    }
}

impl Group {
    /// The lanes whose box the ray crosses within `[tmin, tmax]`, and each box's entry `t`.
    #[inline(always)]
    fn test(&self, r: &WideRay, tmin: f64, tmax: f64) -> (i32, [f64; 4]) {
        let mut t0 = f64x4::splat(tmin);
        let mut t1 = f64x4::splat(tmax);
        for a in 0..3 {
            let ta = (self.lo[a] - r.o[a]) * r.inv[a];
            let tb = (self.hi[a] - r.o[a]) * r.inv[a];
            // No lane is NaN (finite boxes, finite non-zero reciprocals), so the fast min and
            // max are exact: near = min(ta, tb), far = max(ta, tb).
            t0 = t0.fast_max(ta.fast_min(tb));
            t1 = t1.fast_min(ta.fast_max(tb));
        }
        (t0.cmp_le(t1).move_mask() & self.lanes, t0.to_array())
    }
}

impl Flat {
    pub(crate) fn build(scene: &Prepared) -> Flat {
        let hot: Vec<HotPrim> = scene
            .finite
            .iter()
            .map(|&o| HotPrim::of(scene, o))
            .collect();
        let boxes: Vec<Aabb64> = scene
            .finite
            .iter()
            .map(|&o| {
                scene
                    .objects
                    .get(o as usize)
                    .map_or(Aabb64::EMPTY, |ob| ob.bounds)
            })
            .collect();
        let groups = boxes
            .chunks(4)
            .map(|c| {
                let mut lo = [[0.0; 4]; 3];
                let mut hi = [[0.0; 4]; 3];
                let mut lanes = 0;
                for (k, b) in c.iter().enumerate() {
                    // Only finite boxes reach the finite list; an empty one would be refused
                    // by the scalar clip too, so it gets no lane.
                    if b.is_empty() || !b.is_finite() {
                        continue;
                    }
                    lanes |= 1 << k;
                    for a in 0..3 {
                        lo[a][k] = b.min[a];
                        hi[a][k] = b.max[a];
                    }
                }
                Group {
                    lo: lo.map(f64x4::from),
                    hi: hi.map(f64x4::from),
                    lanes,
                }
            })
            .collect();
        Flat { groups, hot, boxes }
    }

    /// The closest hit in `(tmin, tbest)` among the finite objects, updating `tbest` and
    /// `best`. On equal `t` the object earlier in the list wins, as if they were tested in
    /// list order (unbounded objects, tested before, win every tie).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(crate) fn closest(
        &self,
        scene: &Prepared,
        o: DVec3,
        d: DVec3,
        inv_d: DVec3,
        tmin: f64,
        tbest: &mut f64,
        best: &mut Option<(Hit, u32)>,
        scratch: &mut Scratch,
    ) {
        let Some(r) = WideRay::new(o, inv_d) else {
            return self.closest_scalar(scene, o, d, inv_d, tmin, tbest, best, scratch);
        };
        let mut cand = std::mem::take(&mut scratch.candidates);
        cand.clear();
        for (g, group) in self.groups.iter().enumerate() {
            let (mut mask, t0) = group.test(&r, tmin, *tbest);
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                cand.push((t0[lane], (4 * g + lane) as u32));
            }
        }
        // Nearest box first (ties in list order): most rays meet one or two boxes.
        if cand.len() > 1 {
            cand.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        }
        // The list position of the best hit among the finite objects (u32::MAX: none yet).
        let mut best_k = u32::MAX;
        for &(t0, k) in &cand {
            if t0 > *tbest {
                break;
            }
            let Some(hp) = self.hot.get(k as usize) else {
                continue;
            };
            // Up to and including `tbest`, so that a tie can go to the earlier object.
            let reach = if best_k == u32::MAX && best.is_some() {
                *tbest
            } else {
                tbest.next_up()
            };
            if let Some(h) = hp.closest(scene, o, d, inv_d, tmin, reach, scratch)
                && (h.t < *tbest || (h.t == *tbest && k < best_k))
            {
                *tbest = h.t;
                *best = Some((h, hp.obj));
                best_k = k;
            }
        }
        scratch.candidates = cand;
    }

    /// [`Flat::closest`] for rays the wide test does not take: every box clipped in list
    /// order.
    #[allow(clippy::too_many_arguments)]
    #[cold]
    fn closest_scalar(
        &self,
        scene: &Prepared,
        o: DVec3,
        d: DVec3,
        inv_d: DVec3,
        tmin: f64,
        tbest: &mut f64,
        best: &mut Option<(Hit, u32)>,
        scratch: &mut Scratch,
    ) {
        for (hp, b) in self.hot.iter().zip(&self.boxes) {
            if b.clip(o, inv_d, tmin, *tbest).is_none() {
                continue;
            }
            if let Some(h) = hp.closest(scene, o, d, inv_d, tmin, *tbest, scratch) {
                *tbest = h.t;
                *best = Some((h, hp.obj));
            }
        }
    }

    /// A shadow feeler through the finite objects in list order: multiplies `light` by each
    /// crossed object's transparency; returns the first opaque blocker's object, if any.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(crate) fn transmission(
        &self,
        scene: &Prepared,
        o: DVec3,
        d: DVec3,
        inv_d: DVec3,
        tmin: f64,
        tmax: f64,
        light: &mut f64,
        scratch: &mut Scratch,
    ) -> Option<u32> {
        let Some(r) = WideRay::new(o, inv_d) else {
            for (hp, b) in self.hot.iter().zip(&self.boxes) {
                if b.clip(o, inv_d, tmin, tmax).is_none() {
                    continue;
                }
                *light *= hp.pass(scene, o, d, inv_d, tmin, tmax, scratch);
                if !(*light > 0.0) {
                    return Some(hp.obj);
                }
            }
            return None;
        };
        for (g, group) in self.groups.iter().enumerate() {
            let (mut mask, _) = group.test(&r, tmin, tmax);
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let Some(hp) = self.hot.get(4 * g + lane) else {
                    continue;
                };
                *light *= hp.pass(scene, o, d, inv_d, tmin, tmax, scratch);
                if !(*light > 0.0) {
                    return Some(hp.obj);
                }
            }
        }
        None
    }
}
