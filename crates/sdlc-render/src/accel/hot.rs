//! The per-object record the scene queries read in their inner loops: the object, its node
//! and, for a world-space sphere or plane that is not part of a boolean, its data inline, so a
//! test reads one contiguous record instead of chasing object → node → primitive → material.

use crate::geometry::intersect::{Hit, Scratch, object_closest, world_plane_hit, world_sphere_hit};
use crate::scene::prepare::{PNode, Prepared};
use glam::DVec3;

#[derive(Clone, Copy, Debug)]
pub(crate) enum HotKind {
    /// A world-space sphere: centre and reciprocal radius.
    Sphere { centre: DVec3, k: f64 },
    /// A world-space plane `n·x = c`.
    Plane { n: DVec3, c: f64 },
    /// Anything else: tested through [`object_closest`].
    General,
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct HotPrim {
    pub obj: u32,
    pub node: u32,
    pub kind: HotKind,
    /// For a sphere or plane, its material's transparency (for shadow feelers), clamped to
    /// [0, 1]; unused for the others, whose hits say which primitive (and material) they met.
    pub transparency: f64,
}

impl HotPrim {
    /// The record of top-level object `obj` (an index into [`Prepared::objects`]); a
    /// [`HotKind::General`] one pointing nowhere (`u32::MAX`) for an index out of range.
    pub(crate) fn of(scene: &Prepared, obj: u32) -> HotPrim {
        let object = scene.objects.get(obj as usize);
        let node = object.map_or(u32::MAX, |o| o.node);
        let prim = match (object, scene.nodes.get(node as usize)) {
            (Some(o), Some(PNode::Prim(p))) if o.plan.is_none() => Some(p),
            _ => None,
        };
        let kind = match prim {
            Some(p) => match (p.world_sphere, p.world_plane) {
                (Some((centre, k)), _) => HotKind::Sphere { centre, k },
                (None, Some((n, c))) => HotKind::Plane { n, c },
                (None, None) => HotKind::General,
            },
            None => HotKind::General,
        };
        let transparency = prim
            .and_then(|p| scene.materials.get(p.material as usize))
            .map_or(0.0, |m| m.transparency.clamp(0.0, 1.0));
        HotPrim {
            obj: if object.is_some() { obj } else { u32::MAX },
            node,
            kind,
            transparency,
        }
    }

    /// The object's closest hit in `(tmin, tmax)`: what [`object_closest`] returns, with the
    /// common shapes inline.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn closest(
        &self,
        scene: &Prepared,
        o: DVec3,
        d: DVec3,
        inv_d: DVec3,
        tmin: f64,
        tmax: f64,
        scratch: &mut Scratch,
    ) -> Option<Hit> {
        match self.kind {
            HotKind::Sphere { centre, k } => {
                world_sphere_hit(centre, k, self.node, o, d, tmin, tmax)
            }
            HotKind::Plane { n, c } => world_plane_hit(n, c, self.node, o, d, tmin, tmax),
            HotKind::General => object_closest(scene, self.obj, o, d, inv_d, tmin, tmax, scratch),
        }
    }

    /// The factor a shadow feeler along `(tmin, tmax)` keeps after this object: 1 when it
    /// misses, else the transparency of the first surface it meets (0 when opaque).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn pass(
        &self,
        scene: &Prepared,
        o: DVec3,
        d: DVec3,
        inv_d: DVec3,
        tmin: f64,
        tmax: f64,
        scratch: &mut Scratch,
    ) -> f64 {
        match self.kind {
            HotKind::Sphere { centre, k } => {
                match world_sphere_hit(centre, k, self.node, o, d, tmin, tmax) {
                    Some(_) => self.transparency,
                    None => 1.0,
                }
            }
            HotKind::Plane { n, c } => match world_plane_hit(n, c, self.node, o, d, tmin, tmax) {
                Some(_) => self.transparency,
                None => 1.0,
            },
            HotKind::General => {
                match object_closest(scene, self.obj, o, d, inv_d, tmin, tmax, scratch) {
                    Some(h) => transparency_of(scene, &h),
                    None => 1.0,
                }
            }
        }
    }
}

/// The `transparency` a shadow feeler passes at a hit, clamped to [0, 1].
pub(crate) fn transparency_of(scene: &Prepared, h: &Hit) -> f64 {
    scene
        .nodes
        .get(h.prim as usize)
        .and_then(|n| match n {
            PNode::Prim(p) => scene.materials.get(p.material as usize),
            _ => None,
        })
        .map_or(0.0, |m| m.transparency.clamp(0.0, 1.0))
}
