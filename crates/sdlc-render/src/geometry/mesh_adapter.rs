//! The seam between the tracer and [`crate::geometry::mesh`] (triangle meshes): each mesh is
//! built once per render however many objects use it, and shared through an `Arc`.

use crate::geometry::hit::SurfaceHit;
use crate::geometry::mesh::{self as geometry, TriMesh};
use glam::DVec3;
use sdlc_ir as ir;
use std::sync::Arc;

/// A shared triangle mesh.
#[derive(Clone, Debug)]
pub(crate) struct MeshRef(Arc<TriMesh>);

impl MeshRef {
    /// Object-space bounds; `None` for a mesh without triangles.
    pub(crate) fn bounds(&self) -> Option<[DVec3; 2]> {
        (self.0.triangle_count() > 0).then(|| self.0.bounds())
    }

    #[inline]
    pub(crate) fn intersect(&self, o: DVec3, d: DVec3, tmin: f64, tmax: f64) -> Option<SurfaceHit> {
        self.0.intersect(o, d, tmin, tmax)
    }

    #[inline]
    pub(crate) fn intersect_all(
        &self,
        o: DVec3,
        d: DVec3,
        tmin: f64,
        tmax: f64,
        out: &mut Vec<SurfaceHit>,
    ) {
        self.0.intersect_all(o, d, tmin, tmax, out)
    }
}

/// Builds each `.3vn` mesh once, however many objects use it.
pub(crate) struct MeshCache<'a> {
    scene: &'a ir::Scene,
    built: Vec<Option<MeshRef>>,
}

impl<'a> MeshCache<'a> {
    pub(crate) fn new(scene: &'a ir::Scene) -> Self {
        MeshCache {
            scene,
            built: vec![None; scene.meshes.len()],
        }
    }

    /// The mesh of a mesh-like shape (polyhedra, teapot, `mesh`); `None` otherwise.
    pub(crate) fn get(&mut self, shape: &ir::Shape) -> Option<MeshRef> {
        if let ir::Shape::Mesh(idx) = shape {
            let slot = self.built.get_mut(idx.index())?;
            if slot.is_none() {
                let m = self.scene.meshes.get(idx.index())?;
                *slot = Some(MeshRef(Arc::new(TriMesh::from_ir(m))));
            }
            return slot.clone();
        }
        geometry::builtin(shape).map(MeshRef)
    }
}
