//! A window on the tracer's geometry for tests outside the crate: the first hit of a ray and
//! the rays the Whitted loop spawns from it, computed by exactly the code `render` runs (the
//! same intersection, surface normal, origin offset and `tmin`), so a test of self-intersection
//! tests the real thing.

use crate::accel::query::closest;
use crate::geometry::intersect::Scratch;
use crate::integrator::trace::{max_abs, offset_origin, spawn_tmin, surface};
use crate::scene::prepare::{CameraSpec, Prepared, prepare};
use glam::DVec3;
use sdlc_diag::Diagnostic;

/// A validated, prepared scene to shoot rays at.
#[derive(Debug)]
pub struct Probe {
    scene: Prepared,
}

/// Where a ray hit, and the origins the tracer would spawn secondary rays from.
#[derive(Clone, Copy, Debug)]
pub struct ProbeHit {
    /// Index of the top-level object hit.
    pub object: u32,
    pub t: f64,
    pub point: DVec3,
    /// Unit shading normal turned to face the incoming ray.
    pub normal: DVec3,
    /// Unit geometric normal turned to face the incoming ray (differs from `normal` only on
    /// smooth-shaded meshes); the offsets below follow it.
    pub geometric: DVec3,
    /// Origin of shadow feelers and reflected rays (the side the ray came from).
    pub front: DVec3,
    /// Origin of refracted rays (the other side).
    pub back: DVec3,
}

impl Probe {
    /// Validates and prepares `scene` as `render` does.
    pub fn new(scene: &sdlc_ir::Scene) -> Result<Probe, Vec<Diagnostic>> {
        let validated = sdlc_ir::Validated::new(scene)?;
        let mut diags = Vec::new();
        Ok(Probe {
            scene: prepare(&validated, &CameraSpec::of(scene), &mut diags),
        })
    }

    /// The closest hit of `o + t·d` with `t > tmin`, as the tracer finds it. Positions in and
    /// out are world coordinates; the tracer's own are in its render frame (the same for every
    /// scene whose camera is near the world origin, as the re-intersection test's are).
    pub fn hit(&self, o: DVec3, d: DVec3, tmin: f64) -> Option<ProbeHit> {
        let origin = self.scene.origin;
        let world = |p: DVec3| p + origin;
        let o = o - origin;
        let mut scratch = Scratch::default();
        let (hit, object) = closest(&self.scene, o, d, tmin, f64::INFINITY, &mut scratch)?;
        let s = surface(&self.scene, &hit, o, d)?;
        let m = if s.n.dot(d) > 0.0 { -s.n } else { s.n };
        let mg = if s.ng.dot(d) > 0.0 { -s.ng } else { s.ng };
        let err = max_abs(o) + hit.t * max_abs(d);
        Some(ProbeHit {
            object,
            t: hit.t,
            point: world(s.p),
            normal: m,
            geometric: mg,
            front: world(offset_origin(s.p, mg, err)),
            back: world(offset_origin(s.p, -mg, err)),
        })
    }

    /// The closest hit of a ray spawned at `origin` in direction `d`, with the `tmin` the
    /// tracer gives spawned rays.
    pub fn spawned(&self, origin: DVec3, d: DVec3) -> Option<ProbeHit> {
        self.hit(origin, d, spawn_tmin(origin, d))
    }
}
