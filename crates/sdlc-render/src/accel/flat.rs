//! Small scenes: no BVH, every finite object's box is tested against the ray eight at a time,
//! and only the objects whose boxes the ray crosses get their own test, nearest box first,
//! stopping once a box starts beyond the closest hit so far.
//!
//! The usual box test is f32, eight lanes (two `wide::f32x4` halves, one SSE2 operation each
//! on the baseline target), in coordinates normalised to the list's box (centre 0, half-size 1) with
//! every box widened by [`PAD32`] before it is rounded outwards. It only culls: an object
//! whose box it passes still gets its own f64 test, which alone decides every hit. It is
//! conservative (never refuses a ray the exact slab test accepts) for the rays it takes: origin
//! within [`REACH32`] half-sizes of the centre, every reciprocal direction component (times
//! the half-size) within 1e-30..1e30 in magnitude. Then each computed slab distance is
//! `(x′)(1 ± 3u)·s` with `x′` the padded box side minus the rounded origin, `u = 2⁻²⁴` and
//! `|x′| ≤ REACH32 + 2`: the pad (2⁻¹³) exceeds the origin's rounding (`REACH32 · u = 2⁻¹⁹`)
//! plus `3u·|x′|` (below 2⁻¹⁶) many times over, so every near distance comes out below the
//! exact one of the unwidened box and every far distance above it; `tmin` is rounded down and
//! `tmax` up. The boxes are stored once per octant of directions, each axis's faces in the
//! order a ray of that octant meets them (entry face, exit face), so a ray picks its copy from
//! the signs of its direction once and a lane does two subtractions, two products, a max and
//! a min per axis, with no per-axis selection.
//!
//! Shadow feelers towards a light take neither: each object's cone as that light sees it
//! ([`crate::accel::cones`], built once per render) picks the candidates with a few f32 products per eight
//! objects ([`Flat::transmission_to_light`]).
//!
//! Other rays take the f64 test, four boxes at a time (`wide::f64x4`): the scalar
//! [`Aabb64::clip`]'s arithmetic lane by lane (the same f64 operations in the same order, so
//! the same verdicts), for rays whose reciprocal direction is finite in every component, where
//! no lane can meet `0·∞`; the rest (a direction component of exactly zero, or below
//! ~1e-308) take the scalar clip.

use crate::accel::cones::Cone8;
use crate::accel::hot::HotPrim;
use crate::geometry::intersect::{Hit, Scratch};
use crate::scene::prepare::{Aabb64, Prepared};
use glam::DVec3;
use wide::{CmpLe, f32x4, f64x4};

/// How far (in half-sizes of the list's box) from its centre a ray may start and still take
/// the f32 box test.
const REACH32: f64 = 32.0;
/// The widening of every box for the f32 test, in half-sizes of the list's box (2⁻¹³).
const PAD32: f64 = 1.0 / 8192.0;
/// Lists of up to this many groups of eight (every list below the BVH's threshold) sort the
/// boxes a ray crosses on the stack.
const SMALL8: usize = 2;

/// Eight boxes in f32, normalised and widened, for the rays of one octant: per axis the face
/// such a ray enters by (`near`) and the one it leaves by (`far`), in two halves of four lanes
/// (the ray's own values are the same in both, so they take four-lane registers); lanes past
/// the end of the list are masked off.
#[derive(Clone, Copy, Debug)]
struct Group8 {
    near: [[f32x4; 2]; 3],
    far: [[f32x4; 2]; 3],
    /// Bit `k` set when lane `k` holds an object.
    lanes: i32,
}

/// The normalisation of the f32 boxes: normalised = (world − centre) · inv_scale.
#[derive(Clone, Copy, Debug)]
struct Frame32 {
    centre: DVec3,
    inv_scale: f64,
    scale: f64,
}

/// A ray for the f32 test: normalised origin, reciprocal direction in world `t` per
/// normalised unit, and its octant (bit `a` set when it runs towards −axis `a`).
struct NarrowRay {
    o: [f32x4; 3],
    inv: [f32x4; 3],
    octant: usize,
}

/// Eight f32 lanes as two halves of four.
#[inline]
pub(super) fn halves(v: [f32; 8]) -> [f32x4; 2] {
    [
        f32x4::from([v[0], v[1], v[2], v[3]]),
        f32x4::from([v[4], v[5], v[6], v[7]]),
    ]
}

/// The largest f32 not above `x` (NaN stays NaN).
#[inline(always)]
pub(super) fn down32(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x { f.next_down() } else { f }
}

/// The smallest f32 not below `x` (NaN stays NaN).
#[inline(always)]
fn up32(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x { f.next_up() } else { f }
}

impl Group8 {
    /// The lanes whose widened box the ray crosses within `[tmin, tmax]`, and each box's entry
    /// `t` (never above the exact entry of the object's own box).
    #[inline(always)]
    fn test(&self, r: &NarrowRay, tmin: f32, tmax: f32) -> (i32, [f32; 8]) {
        let mut t0 = [f32x4::splat(tmin); 2];
        let mut t1 = [f32x4::splat(tmax); 2];
        for a in 0..3 {
            for h in 0..2 {
                let near = (self.near[a][h] - r.o[a]) * r.inv[a];
                let far = (self.far[a][h] - r.o[a]) * r.inv[a];
                // No lane is NaN (finite boxes, origin and reciprocals), so the fast forms
                // are exact.
                t0[h] = t0[h].fast_max(near);
                t1[h] = t1[h].fast_min(far);
            }
        }
        let mask = t0[0].cmp_le(t1[0]).move_mask() | (t0[1].cmp_le(t1[1]).move_mask() << 4);
        let (lo, hi) = (t0[0].to_array(), t0[1].to_array());
        (
            mask & self.lanes,
            [lo[0], lo[1], lo[2], lo[3], hi[0], hi[1], hi[2], hi[3]],
        )
    }
}

impl Frame32 {
    /// The f32 form of a ray, or `None` when it is outside what the f32 test covers.
    #[inline(always)]
    fn ray(&self, o: DVec3, inv_d: DVec3) -> Option<NarrowRay> {
        let on = (o - self.centre) * self.inv_scale;
        if !(on.abs().max_element() <= REACH32) {
            return None;
        }
        let inv = inv_d * self.scale;
        let a = inv.abs();
        if !(a.max_element() <= 1e30 && a.min_element() >= 1e-30) {
            return None;
        }
        let s = |v: f64| f32x4::splat(v as f32);
        Some(NarrowRay {
            o: [s(on.x), s(on.y), s(on.z)],
            inv: [s(inv.x), s(inv.y), s(inv.z)],
            octant: (inv.x < 0.0) as usize
                | ((inv.y < 0.0) as usize) << 1
                | ((inv.z < 0.0) as usize) << 2,
        })
    }
}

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
    /// The f32 groups, octant by octant (`groups8[octant * n8 + g]`, see [`Group8`]), and
    /// their frame (`None` when the list's box is not finite).
    groups8: Vec<Group8>,
    n8: usize,
    frame: Option<Frame32>,
    /// Per light, its groups of cones (`cones[light * n8 + g]`, see [`Cone8`]); empty without
    /// a frame.
    cones: Vec<Cone8>,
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
        let (frame, groups8) = match Self::frame(&boxes) {
            Some(f) => (Some(f), Self::groups8(&boxes, &f)),
            None => (None, Vec::new()),
        };
        let cones = match &frame {
            Some(f) => scene
                .lights
                .iter()
                .flat_map(|l| Cone8::build(&boxes, &hot, (f.centre, f.inv_scale), l.position))
                .collect(),
            None => Vec::new(),
        };
        Flat {
            groups8,
            n8: boxes.len().div_ceil(8),
            frame,
            cones,
            groups,
            hot,
            boxes,
        }
    }

    /// The normalisation of the f32 test: the list's box to centre 0, half-size 1.
    fn frame(boxes: &[Aabb64]) -> Option<Frame32> {
        let mut root = Aabb64::EMPTY;
        for b in boxes.iter().filter(|b| !b.is_empty()) {
            root = root.union(b);
        }
        if root.is_empty() || !root.is_finite() {
            return None;
        }
        let centre = (root.min + root.max) * 0.5;
        let half = ((root.max - root.min) * 0.5).max_element();
        let scale = if half > 0.0 { half } else { 1.0 };
        let inv_scale = 1.0 / scale;
        (centre.is_finite() && scale.is_finite() && inv_scale.is_finite() && inv_scale > 0.0)
            .then_some(Frame32 {
                centre,
                inv_scale,
                scale,
            })
    }

    /// The groups of eight boxes for each octant in turn (`boxes.len().div_ceil(8)` per
    /// octant).
    fn groups8(boxes: &[Aabb64], f: &Frame32) -> Vec<Group8> {
        // By corner (0: low, 1: high), axis and lane.
        let corners: Vec<([[[f32; 8]; 3]; 2], i32)> = boxes
            .chunks(8)
            .map(|c| {
                let mut b = [[[0.0f32; 8]; 3]; 2];
                let mut lanes = 0;
                for (k, bx) in c.iter().enumerate() {
                    if bx.is_empty() || !bx.is_finite() {
                        continue;
                    }
                    let lo = (bx.min - f.centre) * f.inv_scale - PAD32;
                    let hi = (bx.max - f.centre) * f.inv_scale + PAD32;
                    lanes |= 1 << k;
                    for a in 0..3 {
                        b[0][a][k] = down32(lo[a]);
                        b[1][a][k] = up32(hi[a]);
                    }
                }
                (b, lanes)
            })
            .collect();
        (0..8usize)
            .flat_map(|octant| {
                corners.iter().map(move |&(b, lanes)| {
                    // A ray running towards −axis enters by the high face.
                    let side = |a: usize| (octant >> a) & 1;
                    Group8 {
                        near: [0, 1, 2].map(|a| halves(b[side(a)][a])),
                        far: [0, 1, 2].map(|a| halves(b[side(a) ^ 1][a])),
                        lanes,
                    }
                })
            })
            .collect()
    }

    /// The f32 groups a ray of `octant` is tested against.
    #[inline(always)]
    fn octant(&self, octant: usize) -> &[Group8] {
        let start = (octant & 7) * self.n8;
        self.groups8.get(start..start + self.n8).unwrap_or(&[])
    }

    /// The closest hit in `(tmin, tbest)` among the finite objects, updating `tbest` and
    /// `best`. On equal `t` the object earlier in the list wins, as if they were tested in
    /// list order (unbounded objects, tested before, win every tie).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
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
        let narrow = self.frame.and_then(|f| f.ray(o, inv_d));
        if let Some(r) = &narrow
            && self.n8 <= SMALL8
        {
            // The usual case (a list of at most 16): the crossed boxes sorted on the stack,
            // by insertion, as they come (in list order, so a later box goes after an equal
            // one).
            let (lo, hi) = (down32(tmin), up32(*tbest));
            let mut buf = [(0.0f32, 0u32); 8 * SMALL8];
            let mut n = 0;
            for (g, group) in self.octant(r.octant).iter().enumerate() {
                let (mut mask, t0) = group.test(r, lo, hi);
                while mask != 0 {
                    let lane = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let item = (t0[lane], (8 * g + lane) as u32);
                    let mut j = n;
                    while j > 0 && buf[j - 1].0.total_cmp(&item.0).is_gt() {
                        buf[j] = buf[j - 1];
                        j -= 1;
                    }
                    if let Some(slot) = buf.get_mut(j) {
                        *slot = item;
                    }
                    n += 1;
                }
            }
            let cand = buf[..n.min(buf.len())]
                .iter()
                .map(|&(t, k)| (f64::from(t), k));
            return self.visit(cand, scene, o, d, inv_d, tmin, tbest, best, scratch);
        }
        let mut cand = std::mem::take(&mut scratch.candidates);
        cand.clear();
        if let Some(r) = &narrow {
            let (lo, hi) = (down32(tmin), up32(*tbest));
            for (g, group) in self.octant(r.octant).iter().enumerate() {
                let (mut mask, t0) = group.test(r, lo, hi);
                while mask != 0 {
                    let lane = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    cand.push((f64::from(t0[lane]), (8 * g + lane) as u32));
                }
            }
        } else if let Some(r) = WideRay::new(o, inv_d) {
            for (g, group) in self.groups.iter().enumerate() {
                let (mut mask, t0) = group.test(&r, tmin, *tbest);
                while mask != 0 {
                    let lane = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    cand.push((t0[lane], (4 * g + lane) as u32));
                }
            }
        } else {
            scratch.candidates = cand;
            return self.closest_scalar(scene, o, d, inv_d, tmin, tbest, best, scratch);
        }
        // Nearest box first (ties in list order): most rays meet one or two boxes.
        if cand.len() > 1 {
            cand.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        }
        self.visit(
            cand.iter().copied(),
            scene,
            o,
            d,
            inv_d,
            tmin,
            tbest,
            best,
            scratch,
        );
        scratch.candidates = cand;
    }

    /// The objects of the crossed boxes `cand` (entry `t`, list position), nearest first: the
    /// closest hit among them updates `tbest` and `best` (see [`Flat::closest`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn visit(
        &self,
        cand: impl Iterator<Item = (f64, u32)>,
        scene: &Prepared,
        o: DVec3,
        d: DVec3,
        inv_d: DVec3,
        tmin: f64,
        tbest: &mut f64,
        best: &mut Option<(Hit, u32)>,
        scratch: &mut Scratch,
    ) {
        // The list position of the best hit among the finite objects (u32::MAX: none yet).
        let mut best_k = u32::MAX;
        for (t0, k) in cand {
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

    /// [`Flat::transmission`] for a feeler from `o` to the light `li` at `o + d` (`t` in
    /// `(tmin, 1)`), the objects picked by their cones from that light ([`Cone8`]) instead of
    /// their boxes: `None` when the cones do not take it (no frame, a segment too long for
    /// f32), else the first opaque blocker, if any. Only objects the feeler misses are left
    /// out either way, and a miss multiplies `light` by exactly 1, so the result is the same
    /// as [`Flat::transmission`]'s.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn transmission_to_light(
        &self,
        scene: &Prepared,
        (o, d, inv_d): (DVec3, DVec3, DVec3),
        tmin: f64,
        li: usize,
        light: &mut f64,
        scratch: &mut Scratch,
    ) -> Option<Option<u32>> {
        let f = self.frame?;
        let cones = self.cones.get(li * self.n8..(li + 1) * self.n8)?;
        // From the light to the origin, in the list's normalised units.
        let (l4, len4) = Cone8::segment(-d * f.inv_scale)?;
        for (g, cone) in cones.iter().enumerate() {
            let lanes = (8 * g, cone.test(&l4, len4));
            if let Some(b) =
                self.pass_lanes(lanes, scene, (o, d, inv_d), (tmin, 1.0), light, scratch)
            {
                return Some(Some(b));
            }
        }
        Some(None)
    }

    /// The feeler through the objects `first + k` for each bit `k` of `mask`, in order:
    /// multiplies `light` by each one's transparency; the first opaque blocker's object, if
    /// any.
    #[inline(always)]
    fn pass_lanes(
        &self,
        (first, mut mask): (usize, i32),
        scene: &Prepared,
        (o, d, inv_d): (DVec3, DVec3, DVec3),
        (tmin, tmax): (f64, f64),
        light: &mut f64,
        scratch: &mut Scratch,
    ) -> Option<u32> {
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let Some(hp) = self.hot.get(first + lane) else {
                continue;
            };
            *light *= hp.pass(scene, o, d, inv_d, tmin, tmax, scratch);
            if !(*light > 0.0) {
                return Some(hp.obj);
            }
        }
        None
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
        if let Some(r) = self.frame.and_then(|f| f.ray(o, inv_d)) {
            let (lo, hi) = (down32(tmin), up32(tmax));
            for (g, group) in self.octant(r.octant).iter().enumerate() {
                let lanes = (8 * g, group.test(&r, lo, hi).0);
                let feeler = (o, d, inv_d);
                if let Some(b) = self.pass_lanes(lanes, scene, feeler, (tmin, tmax), light, scratch)
                {
                    return Some(b);
                }
            }
            return None;
        }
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
            let lanes = (4 * g, group.test(&r, tmin, tmax).0);
            let feeler = (o, d, inv_d);
            if let Some(b) = self.pass_lanes(lanes, scene, feeler, (tmin, tmax), light, scratch) {
                return Some(b);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::hot::HotKind;
    use crate::testkit::Rng;

    /// The (size, offset) pairs the randomized tests place their boxes at: tiny, huge, far
    /// from the origin.
    const SCALES: &[(f64, f64)] = &[
        (1.0, 0.0),
        (1e-150, 0.0),
        (1e-3, 1e8),
        (1.0, 1e8),
        (1e40, -3e41),
        (0.37, -12345.678),
    ];

    /// A random point of the box's surface, often on an edge or at a corner (the grazing
    /// cases), sometimes a little outside it.
    fn surface_point(rng: &mut Rng, b: &Aabb64) -> DVec3 {
        let mut p = DVec3::ZERO;
        for a in 0..3 {
            p[a] = match rng.next_u64() % 4 {
                0 => b.min[a],
                1 => b.max[a],
                _ => b.min[a] + (b.max[a] - b.min[a]) * rng.next_f64(),
            };
        }
        let a = (rng.next_u64() % 3) as usize;
        p[a] = if rng.next_u64().is_multiple_of(2) {
            b.min[a]
        } else {
            b.max[a]
        };
        if rng.next_u64().is_multiple_of(8) {
            let size = (b.max - b.min).max_element();
            p[a] += size * 1e-9 * (rng.next_f64() - 0.5);
        }
        p
    }

    /// Every ray the exact f64 clip lets through a box, the f32 test lets through too, with an
    /// entry `t` no later than the f64 one: at scales from 1e-150 to 1e40, 1e8 from the
    /// origin, for rays aimed at faces, edges and corners (grazing) from near and far.
    #[test]
    fn the_f32_box_test_passes_every_ray_the_f64_clip_passes() {
        let mut rng = Rng(20261218);
        let (mut taken, mut passed, mut total) = (0usize, 0usize, 0usize);
        for &(scale, shift) in SCALES {
            let centre = DVec3::new(shift, -0.5 * shift, 0.25 * shift);
            let boxes: Vec<Aabb64> = (0..13)
                .map(|_| {
                    let c = centre
                        + DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 8.0 * scale;
                    let h = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64())
                        * scale
                        * if rng.next_u64().is_multiple_of(4) {
                            1e-6
                        } else {
                            1.0
                        };
                    Aabb64 {
                        min: c - h,
                        max: c + h,
                    }
                })
                .collect();
            let frame = Flat::frame(&boxes).expect("finite boxes");
            let groups = Flat::groups8(&boxes, &frame);
            let n8 = boxes.len().div_ceil(8);
            assert_eq!(groups.len(), 8 * n8);
            for _ in 0..20_000 {
                let k = (rng.next_u64() % boxes.len() as u64) as usize;
                let target = surface_point(&mut rng, &boxes[k]);
                let reach = (REACH32 * 0.95) * frame.scale;
                let o = match rng.next_u64() % 3 {
                    // From a point of another box's surface (a secondary ray or a feeler).
                    0 => surface_point(&mut rng, &boxes[(k + 1) % boxes.len()]),
                    // From anywhere the f32 test covers.
                    _ => {
                        frame.centre
                            + DVec3::new(
                                rng.next_f64() - 0.5,
                                rng.next_f64() - 0.5,
                                rng.next_f64() - 0.5,
                            ) * (2.0 * reach)
                    }
                };
                let d = target - o;
                if d == DVec3::ZERO {
                    continue;
                }
                let inv_d = d.recip();
                let (tmin, tmax) = match rng.next_u64() % 3 {
                    0 => (0.0, f64::INFINITY),
                    // Up to the target exactly: the far end of a feeler.
                    1 => (0.0, 1.0),
                    _ => (1e-13, 1.0 + 1e-12),
                };
                total += 1;
                let Some(r) = frame.ray(o, inv_d) else {
                    continue;
                };
                taken += 1;
                for (i, b) in boxes.iter().enumerate() {
                    let Some((t0, _)) = b.clip(o, inv_d, tmin, tmax) else {
                        continue;
                    };
                    passed += 1;
                    let group = &groups[r.octant * n8 + i / 8];
                    let (mask, t32) = group.test(&r, down32(tmin), up32(tmax));
                    assert!(
                        mask & (1 << (i % 8)) != 0,
                        "box {i} {b:?} refused: o {o}, d {d}, t in ({tmin}, {tmax})"
                    );
                    assert!(
                        f64::from(t32[i % 8]) <= t0,
                        "box {i}: f32 entry {} after the f64 one {t0}",
                        t32[i % 8]
                    );
                }
            }
        }
        // The test means something only if most rays took the f32 path and met boxes.
        assert!(
            taken * 10 > total * 9,
            "{taken} of {total} rays took the f32 test"
        );
        assert!(
            passed > total / 2,
            "only {passed} box crossings in {total} rays"
        );
    }

    /// Every shadow feeler (from `o` to a light) that meets an object's box, or a sphere
    /// itself, is a candidate of that object's cone from the light: at scales from 1e-150 to
    /// 1e40, 1e8 from the origin, with lights near, far, and inside the objects, and feelers
    /// from the objects' surfaces (grazing) or anywhere.
    #[test]
    fn the_cones_pass_every_feeler_that_meets_the_object() {
        let mut rng = Rng(20261219);
        let (mut taken, mut met, mut total) = (0usize, 0usize, 0usize);
        for &(scale, shift) in SCALES {
            let centre = DVec3::new(shift, -0.5 * shift, 0.25 * shift);
            let at = |rng: &mut Rng, spread: f64| {
                centre
                    + DVec3::new(
                        rng.next_f64() - 0.5,
                        rng.next_f64() - 0.5,
                        rng.next_f64() - 0.5,
                    ) * (spread * scale)
            };
            // Even objects are spheres (their cone is the sphere's own), odd ones boxes.
            let mut boxes = Vec::new();
            let mut hot = Vec::new();
            for i in 0..13 {
                let c = at(&mut rng, 8.0);
                let h = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * scale;
                let kind = if i % 2 == 0 {
                    let r = h.x + 1e-3 * scale;
                    boxes.push(Aabb64 {
                        min: c - DVec3::splat(r),
                        max: c + DVec3::splat(r),
                    });
                    HotKind::Sphere {
                        centre: c,
                        k: 1.0 / r,
                    }
                } else {
                    boxes.push(Aabb64 {
                        min: c - h,
                        max: c + h,
                    });
                    HotKind::General
                };
                hot.push(HotPrim {
                    obj: i,
                    node: i,
                    kind,
                    transparency: 0.0,
                });
            }
            let frame = Flat::frame(&boxes).expect("finite boxes");
            let n8 = boxes.len().div_ceil(8);
            for _ in 0..300 {
                let light = match rng.next_u64() % 4 {
                    // Inside an object, near the objects, far away.
                    0 => {
                        let b = &boxes[(rng.next_u64() % boxes.len() as u64) as usize];
                        (b.min + b.max) * 0.5
                    }
                    1 => at(&mut rng, 12.0),
                    2 => at(&mut rng, 1e3),
                    _ => at(&mut rng, 40.0),
                };
                let cones = Cone8::build(&boxes, &hot, (frame.centre, frame.inv_scale), light);
                assert_eq!(cones.len(), n8);
                for _ in 0..60 {
                    let k = (rng.next_u64() % boxes.len() as u64) as usize;
                    let o = match rng.next_u64() % 3 {
                        0 => surface_point(&mut rng, &boxes[k]),
                        1 => surface_point(&mut rng, &boxes[(k + 1) % boxes.len()]),
                        _ => at(&mut rng, 20.0),
                    };
                    let d = light - o;
                    if d == DVec3::ZERO {
                        continue;
                    }
                    total += 1;
                    let Some((l4, len)) = Cone8::segment(-d * frame.inv_scale) else {
                        continue;
                    };
                    taken += 1;
                    for (i, (b, hp)) in boxes.iter().zip(&hot).enumerate() {
                        let meets = match hp.kind {
                            // The segment's closest point to the centre, exactly enough.
                            HotKind::Sphere { centre, k } => {
                                let t = ((centre - o).dot(d) / d.length_squared()).clamp(0.0, 1.0);
                                (o + d * t - centre).length() <= 1.0 / k
                            }
                            _ => b.clip(o, d.recip(), 0.0, 1.0).is_some(),
                        };
                        if !meets {
                            continue;
                        }
                        met += 1;
                        let mask = cones[i / 8].test(&l4, len);
                        assert!(
                            mask & (1 << (i % 8)) != 0,
                            "object {i} {b:?} left out: o {o}, light {light}"
                        );
                    }
                }
            }
        }
        assert!(
            taken * 10 > total * 9,
            "{taken} of {total} feelers took the cones"
        );
        assert!(met > total / 4, "only {met} objects met in {total} feelers");
    }

    /// The cones leave out the objects well away from a feeler: they cull.
    #[test]
    fn the_cones_leave_out_what_is_far_from_the_feeler() {
        let boxes: Vec<Aabb64> = [-10.0, 0.0, 10.0]
            .map(|x| Aabb64 {
                min: DVec3::new(x - 1.0, -1.0, -1.0),
                max: DVec3::new(x + 1.0, 1.0, 1.0),
            })
            .to_vec();
        let frame = Flat::frame(&boxes).expect("finite boxes");
        let light = DVec3::new(0.0, 20.0, 0.0);
        let cones = Cone8::build(&boxes, &[], (frame.centre, frame.inv_scale), light);
        let candidates = |o: DVec3| {
            let (l, len) = Cone8::segment((o - light) * frame.inv_scale).expect("a short one");
            cones[0].test(&l, len)
        };
        // From below the middle box, straight up: only the middle one.
        assert_eq!(candidates(DVec3::new(0.0, -5.0, 0.0)), 0b010);
        // From just below the light: nothing (the boxes are beyond the segment's end).
        assert_eq!(candidates(DVec3::new(0.0, 15.0, 0.0)), 0);
    }

    /// Rays the f32 test does not cover are refused by it (and take the f64 test).
    #[test]
    fn the_f32_test_refuses_far_origins_and_extreme_directions() {
        let boxes = [Aabb64 {
            min: DVec3::splat(-1.0),
            max: DVec3::splat(1.0),
        }];
        let f = Flat::frame(&boxes).expect("a finite box");
        let ok = |o: DVec3, d: DVec3| f.ray(o, d.recip()).is_some();
        assert!(ok(DVec3::new(0.0, 0.0, -10.0), DVec3::new(0.1, 0.2, 1.0)));
        assert!(!ok(DVec3::new(0.0, 0.0, -40.0), DVec3::new(0.1, 0.2, 1.0)));
        assert!(!ok(DVec3::new(0.0, 0.0, f64::NAN), DVec3::ONE));
        assert!(!ok(DVec3::ZERO, DVec3::new(0.0, 0.2, 1.0)));
        assert!(!ok(DVec3::ZERO, DVec3::new(1e-31, 0.2, 1.0)));
        assert!(!ok(DVec3::ZERO, DVec3::new(1e31, 0.2, 1.0)));
        assert!(Flat::frame(&[Aabb64::EMPTY]).is_none());
    }
}
