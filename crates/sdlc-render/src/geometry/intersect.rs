//! Ray against one object: primitives through their inverse transforms, booleans by merging
//! crossing lists (docs/language.md §4.2).
//!
//! # CSG
//! Each operand yields its crossings along the ray (sorted by `t`, all past `tmin`) and whether
//! the ray starts inside it. The merge walks both lists, tracking inside-left and inside-right;
//! a crossing is kept when it changes the boolean's state (union: left or right; intersection:
//! both; difference: left and not right). A crossing taken from the right operand of a
//! difference has its normal flipped. The result is again a sorted crossing list with a start
//! state, so booleans nest; a top-level boolean is evaluated bottom-up over its [`CsgPlan`],
//! never by recursion.
//!
//! # Coincident surfaces
//! When a crossing of the left operand and one of the right operand have **exactly** the same
//! `t` (the same surface written twice, e.g. `difference A A`, or boxes sharing a face under
//! identical arithmetic), both state changes are applied together and at most one crossing is
//! kept, and only if the combined state changed: `union A A` and `intersection A A` show A once,
//! `difference A A` shows nothing, two solids touching face to face in a union show no inner
//! face, and a difference whose cutter shares a face with the solid cuts that face cleanly.
//! When both sides change the state, the left operand's crossing is the one kept. Surfaces
//! that coincide only up to rounding are ordered by their computed `t`, so they may alternate
//! from pixel to pixel, as in any ray tracer.
//!
//! The `square` (a surface without inside) contributes an entering and a leaving crossing at
//! the same `t`, so it shows inside a union, and inside an intersection where the other
//! operand holds it.

use crate::geometry::hit::SurfaceHit;
use crate::geometry::shapes::Analytic;
use crate::scene::prepare::{Aabb64, CsgPlan, PNode, PShape, Prepared, Prim};
use glam::{DVec2, DVec3};
use sdlc_ir::BoolOp;

/// A crossing of a ray with the surface of a primitive, in a form the tracer and CSG share.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hit {
    pub t: f64,
    /// Outward normal in the primitive's object space (before the CSG flip).
    pub n_obj: DVec3,
    /// Outward geometric normal in object space (differs from `n_obj` only on smooth meshes).
    pub ng_obj: DVec3,
    pub uv: DVec2,
    /// The primitive's node.
    pub prim: u32,
    pub entering: bool,
    /// Normal to be flipped (surface from the right operand of a difference).
    pub flip: bool,
    /// A surface with no inside (square): refraction does not change medium.
    pub thin: bool,
    /// `uv` was computed (meshes) rather than left for lazy evaluation (analytic shapes).
    pub has_uv: bool,
    /// `n_obj` is already a world-space direction (the world-space sphere path).
    pub world: bool,
}

/// Per-thread scratch buffers, reused across rays.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    lists: Vec<Vec<Hit>>,
    inside: Vec<bool>,
    mesh: Vec<SurfaceHit>,
    /// The boxes a ray crosses in a scene without a BVH: entry `t` and list position.
    pub(crate) candidates: Vec<(f64, u32)>,
    /// The scene BVH's traversal state (see [`TraversalSlot`]).
    pub(crate) traversal: TraversalSlot,
}

/// obvhs's traversal state, kept between queries of a thread: a fresh one zeroes its
/// 32-entry stack each time, which was 1.5 % of a render. Taken out for a query (so the
/// primitive tests can borrow the rest of the scratch) and put back after.
#[derive(Default)]
pub(crate) struct TraversalSlot(Option<Box<obvhs::cwbvh::Traversal>>);

impl TraversalSlot {
    /// The state, reinitialised for a ray along `direction`.
    #[inline]
    pub(crate) fn take(&mut self, direction: glam::Vec3A) -> Box<obvhs::cwbvh::Traversal> {
        let mut t = self.0.take().unwrap_or_default();
        t.reinit(direction);
        t
    }

    #[inline]
    pub(crate) fn put(&mut self, t: Box<obvhs::cwbvh::Traversal>) {
        self.0 = Some(t);
    }
}

impl std::fmt::Debug for TraversalSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("TraversalSlot")
    }
}

fn from_surface(h: &SurfaceHit, prim: u32) -> Hit {
    Hit {
        t: h.t,
        n_obj: h.normal,
        ng_obj: h.geometric,
        uv: h.uv,
        prim,
        entering: h.entering,
        flip: false,
        thin: false,
        has_uv: true,
        world: false,
    }
}

/// The closest crossing in `(tmin, tmax)` of the world-space sphere of centre `c` and
/// reciprocal radius `k` (node `id`), with the same parameter `t` as the ray: the ray is
/// scaled about the centre, not renormalised.
#[inline(always)]
pub(crate) fn world_sphere_hit(
    c: DVec3,
    k: f64,
    id: u32,
    o_w: DVec3,
    d_w: DVec3,
    tmin: f64,
    tmax: f64,
) -> Option<Hit> {
    let (o, d) = ((o_w - c) * k, d_w * k);
    Analytic::Sphere
        .closest(o, d, tmin, tmax)
        .map(|(b, entering)| Hit {
            t: b.t,
            n_obj: b.normal,
            ng_obj: b.normal,
            uv: DVec2::ZERO,
            prim: id,
            entering,
            flip: false,
            thin: false,
            has_uv: false,
            world: true,
        })
}

/// The crossing in `(tmin, tmax)` of the world-space plane `n·x = c` (node `id`; its solid
/// side is `n·x < c`). `z_obj(t) = n·o + t n·d − c`, so `t` is the object-space test's to
/// rounding, and the object-space normal is +z as ever.
#[inline(always)]
pub(crate) fn world_plane_hit(
    n: DVec3,
    c: f64,
    id: u32,
    o_w: DVec3,
    d_w: DVec3,
    tmin: f64,
    tmax: f64,
) -> Option<Hit> {
    let dz = n.dot(d_w);
    if dz == 0.0 || !dz.is_finite() {
        return None;
    }
    let z = n.dot(o_w) - c;
    // Moving away from the plane (or starting on it): t = −z/dz ≤ 0, refused by any
    // `tmin ≥ 0` without the division (a third of a plane test's time).
    if tmin >= 0.0 && (z >= 0.0) == (dz > 0.0) {
        return None;
    }
    let t = -z / dz;
    if !(t > tmin && t < tmax) {
        return None;
    }
    Some(Hit {
        t,
        n_obj: DVec3::Z,
        ng_obj: DVec3::Z,
        uv: DVec2::ZERO,
        prim: id,
        entering: dz < 0.0,
        flip: false,
        thin: false,
        has_uv: false,
        world: false,
    })
}

/// The closest crossing of a primitive in `(tmin, tmax)`.
#[inline]
pub(crate) fn prim_closest(
    prim: &Prim,
    id: u32,
    o_w: DVec3,
    d_w: DVec3,
    tmin: f64,
    tmax: f64,
) -> Option<Hit> {
    if let Some((c, k)) = prim.world_sphere {
        return world_sphere_hit(c, k, id, o_w, d_w, tmin, tmax);
    }
    if let Some((n, c)) = prim.world_plane {
        return world_plane_hit(n, c, id, o_w, d_w, tmin, tmax);
    }
    let o = prim.inv.transform_point3(o_w);
    let d = prim.inv.transform_vector3(d_w);
    match &prim.shape {
        PShape::Analytic(a) => a.closest(o, d, tmin, tmax).map(|(b, entering)| Hit {
            t: b.t,
            n_obj: b.normal,
            ng_obj: b.normal,
            uv: DVec2::ZERO,
            prim: id,
            entering,
            flip: false,
            thin: *a == Analytic::Square,
            has_uv: false,
            world: false,
        }),
        PShape::Mesh(m) => m.intersect(o, d, tmin, tmax).map(|h| from_surface(&h, id)),
    }
}

/// Every crossing of a primitive past `tmin`, sorted, appended to `out`; returns whether the
/// ray starts (at `tmin`) inside.
fn prim_crossings(
    prim: &Prim,
    id: u32,
    o_w: DVec3,
    d_w: DVec3,
    tmin: f64,
    out: &mut Vec<Hit>,
    mesh_buf: &mut Vec<SurfaceHit>,
) -> bool {
    let o = prim.inv.transform_point3(o_w);
    let d = prim.inv.transform_vector3(d_w);
    match &prim.shape {
        PShape::Analytic(a) => {
            let spans = a.spans(o, d);
            let mut inside = false;
            for iv in spans.as_slice() {
                let mk = |t: f64, n: DVec3, entering: bool| Hit {
                    t,
                    n_obj: n,
                    ng_obj: n,
                    uv: DVec2::ZERO,
                    prim: id,
                    entering,
                    flip: false,
                    thin: spans.thin,
                    has_uv: false,
                    world: false,
                };
                if spans.thin {
                    if iv.lo.t > tmin {
                        out.push(mk(iv.lo.t, iv.lo.normal, true));
                        out.push(mk(iv.lo.t, iv.lo.normal, false));
                    }
                    continue;
                }
                if iv.lo.t <= tmin && tmin < iv.hi.t {
                    inside = true;
                }
                if iv.lo.t > tmin && iv.lo.t.is_finite() {
                    out.push(mk(iv.lo.t, iv.lo.normal, true));
                }
                if iv.hi.t > tmin && iv.hi.t.is_finite() {
                    out.push(mk(iv.hi.t, iv.hi.normal, false));
                }
            }
            inside
        }
        PShape::Mesh(m) => {
            mesh_buf.clear();
            m.intersect_all(o, d, tmin, f64::INFINITY, mesh_buf);
            let inside = mesh_buf.first().is_some_and(|h| !h.entering);
            out.extend(mesh_buf.iter().map(|h| from_surface(h, id)));
            inside
        }
    }
}

#[inline]
fn combine(op: BoolOp, l: bool, r: bool) -> bool {
    match op {
        BoolOp::Union => l || r,
        BoolOp::Intersection => l && r,
        BoolOp::Difference => l && !r,
    }
}

/// Merges two crossing lists under `op` (see the module docs); returns the start state.
pub(crate) fn merge(
    op: BoolOp,
    (mut in_l, left): (bool, &[Hit]),
    (mut in_r, right): (bool, &[Hit]),
    out: &mut Vec<Hit>,
) -> bool {
    let start = combine(op, in_l, in_r);
    let mut state = start;
    let (mut i, mut j) = (0, 0);
    let flip_right = op == BoolOp::Difference;
    let emit = |h: &Hit, from_right: bool, now: bool, out: &mut Vec<Hit>| {
        let mut h = *h;
        if from_right && flip_right {
            h.flip = !h.flip;
        }
        h.entering = now;
        out.push(h);
    };
    while i < left.len() || j < right.len() {
        let take_left = j >= right.len() || (i < left.len() && left[i].t < right[j].t);
        let take_right = i >= left.len() || (j < right.len() && right[j].t < left[i].t);
        if take_left {
            in_l = left[i].entering;
            let now = combine(op, in_l, in_r);
            if now != state {
                emit(&left[i], false, now, out);
                state = now;
            }
            i += 1;
        } else if take_right {
            in_r = right[j].entering;
            let now = combine(op, in_l, in_r);
            if now != state {
                emit(&right[j], true, now, out);
                state = now;
            }
            j += 1;
        } else {
            // Exactly coincident: apply both, keep at most one.
            let new_l = left[i].entering;
            let new_r = right[j].entering;
            let now = combine(op, new_l, new_r);
            if now != state {
                if combine(op, new_l, in_r) != state {
                    emit(&left[i], false, now, out);
                } else {
                    emit(&right[j], true, now, out);
                }
                state = now;
            }
            in_l = new_l;
            in_r = new_r;
            i += 1;
            j += 1;
        }
    }
    start
}

/// Evaluates a top-level boolean's crossing list bottom-up; the result is left in
/// `scratch.lists[plan.order.len() - 1]`. Returns the start state.
fn eval_csg(
    scene: &Prepared,
    plan: &CsgPlan,
    o: DVec3,
    d: DVec3,
    inv_d: DVec3,
    tmin: f64,
    scratch: &mut Scratch,
) -> bool {
    let n = plan.order.len();
    if scratch.lists.len() < n {
        scratch.lists.resize_with(n, Vec::new);
        scratch.inside.resize(n, false);
    }
    for k in 0..n {
        let node = plan.order[k] as usize;
        let mut list = std::mem::take(&mut scratch.lists[k]);
        list.clear();
        let bounds = scene
            .node_bounds
            .get(node)
            .copied()
            .unwrap_or(Aabb64::EMPTY);
        let inside = if bounds.is_empty() || bounds.clip(o, inv_d, tmin, f64::INFINITY).is_none() {
            false
        } else {
            match scene.nodes.get(node) {
                Some(PNode::Prim(p)) => {
                    prim_crossings(p, node as u32, o, d, tmin, &mut list, &mut scratch.mesh)
                }
                Some(PNode::Bool { op, .. }) => {
                    let (l, r) = plan.operands.get(k).copied().unwrap_or((0, 0));
                    let (l, r) = (l as usize, r as usize);
                    if l < k && r < k {
                        let inl = scratch.inside[l];
                        let inr = scratch.inside[r];
                        merge(
                            *op,
                            (inl, &scratch.lists[l]),
                            (inr, &scratch.lists[r]),
                            &mut list,
                        )
                    } else {
                        false
                    }
                }
                _ => false,
            }
        };
        scratch.lists[k] = list;
        scratch.inside[k] = inside;
    }
    n > 0 && scratch.inside[n - 1]
}

/// The closest hit of top-level object `obj` in `(tmin, tmax)`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn object_closest(
    scene: &Prepared,
    obj: u32,
    o: DVec3,
    d: DVec3,
    inv_d: DVec3,
    tmin: f64,
    tmax: f64,
    scratch: &mut Scratch,
) -> Option<Hit> {
    let object = scene.objects.get(obj as usize)?;
    match (&object.plan, scene.nodes.get(object.node as usize)?) {
        (None, PNode::Prim(p)) => prim_closest(p, object.node, o, d, tmin, tmax),
        (Some(plan), _) => {
            eval_csg(scene, plan, o, d, inv_d, tmin, scratch);
            let last = plan.order.len().checked_sub(1)?;
            let h = scratch.lists.get(last)?.first()?;
            (h.t < tmax).then_some(*h)
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(t: f64, entering: bool) -> Hit {
        Hit {
            t,
            n_obj: DVec3::Z,
            ng_obj: DVec3::Z,
            uv: DVec2::ZERO,
            prim: 0,
            entering,
            flip: false,
            thin: false,
            has_uv: false,
            world: false,
        }
    }

    fn ts(out: &[Hit]) -> Vec<(f64, bool, bool)> {
        out.iter().map(|h| (h.t, h.entering, h.flip)).collect()
    }

    #[test]
    fn merge_ops() {
        let a = [h(1.0, true), h(3.0, false)];
        let b = [h(2.0, true), h(4.0, false)];
        let mut out = Vec::new();
        merge(BoolOp::Union, (false, &a), (false, &b), &mut out);
        assert_eq!(ts(&out), [(1.0, true, false), (4.0, false, false)]);
        out.clear();
        merge(BoolOp::Intersection, (false, &a), (false, &b), &mut out);
        assert_eq!(ts(&out), [(2.0, true, false), (3.0, false, false)]);
        out.clear();
        merge(BoolOp::Difference, (false, &a), (false, &b), &mut out);
        assert_eq!(ts(&out), [(1.0, true, false), (2.0, false, true)]);
        out.clear();
        // B inside A: difference is a shell with B's surfaces flipped.
        let b = [h(1.5, true), h(2.5, false)];
        merge(BoolOp::Difference, (false, &a), (false, &b), &mut out);
        assert_eq!(
            ts(&out),
            [
                (1.0, true, false),
                (1.5, false, true),
                (2.5, true, true),
                (3.0, false, false)
            ]
        );
    }

    #[test]
    fn merge_coincident_surfaces() {
        let a = [h(1.0, true), h(3.0, false)];
        let mut out = Vec::new();
        merge(BoolOp::Difference, (false, &a), (false, &a), &mut out);
        assert!(out.is_empty(), "A − A is empty");
        merge(BoolOp::Union, (false, &a), (false, &a), &mut out);
        assert_eq!(ts(&out), [(1.0, true, false), (3.0, false, false)]);
        out.clear();
        merge(BoolOp::Intersection, (false, &a), (false, &a), &mut out);
        assert_eq!(ts(&out), [(1.0, true, false), (3.0, false, false)]);
        out.clear();
        // Touching face to face: no inner face in the union.
        let b = [h(3.0, true), h(5.0, false)];
        merge(BoolOp::Union, (false, &a), (false, &b), &mut out);
        assert_eq!(ts(&out), [(1.0, true, false), (5.0, false, false)]);
        out.clear();
        // A cutter sharing the front face removes it cleanly.
        let c = [h(1.0, true), h(2.0, false)];
        merge(BoolOp::Difference, (false, &a), (false, &c), &mut out);
        assert_eq!(ts(&out), [(2.0, true, true), (3.0, false, false)]);
    }

    #[test]
    fn merge_start_inside() {
        // Ray starts inside A (only its exit is ahead) and outside B.
        let a = [h(3.0, false)];
        let b = [h(1.0, true), h(2.0, false)];
        let mut out = Vec::new();
        let start = merge(BoolOp::Difference, (true, &a), (false, &b), &mut out);
        assert!(start);
        assert_eq!(
            ts(&out),
            [(1.0, false, true), (2.0, true, true), (3.0, false, false)]
        );
    }
}
