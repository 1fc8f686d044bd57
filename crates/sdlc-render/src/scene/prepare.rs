//! Scene preparation: from the IR to what the tracer reads per ray. This module holds the
//! prepared scene's records and puts them together; its parts are
//! [`nodes`](crate::scene::nodes) (primitives and booleans, with their bounds),
//! [`transform`](crate::scene::transform) (transforms and their inverses in the render
//! frame), [`objects`](crate::scene::objects) (the top-level objects and their CSG plans),
//! [`camera`](crate::scene::camera) and [`csg`](crate::scene::csg).
//!
//! - Every transform is inverted here, in f64, with a determinant check
//!   ([`ir::Transform::inverse`]); a singular one skips its object with a diagnostic (SDL4005)
//!   instead of producing NaN. (The renderer's validation, [`ir::Validated::new`], leaves
//!   singular transforms to this check.)
//! - Every node gets conservative world bounds (booleans from their operands: union the hull,
//!   intersection the overlap, difference the left operand's).
//! - Each top-level boolean gets a [`CsgPlan`]: the nodes it reaches in ascending order, so it
//!   is evaluated bottom-up with no recursion (the IR's booleans point backwards).
//! - It takes only an [`ir::Validated`] scene (sdlc-ir's validation, the one check of the
//!   IR); lookups stay checked (`get`), so even so no IR can make this module panic.
//! - Everything is placed in the *render frame*: world coordinates minus [`render_origin`] of
//!   the effective eye, subtracted once here in f64 (translations, lights, the camera), so a
//!   scene far from the world origin is traced with rays that start near zero. Only the
//!   translation moves: directions, normals, object space and textures are unchanged.

use crate::geometry::mesh_adapter::MeshRef;
use crate::geometry::shapes::Analytic;
pub(crate) use crate::scene::bounds::Aabb64;
#[cfg(test)]
use crate::scene::camera::NEAR_ORIGIN;
pub(crate) use crate::scene::camera::{Camera, CameraSpec, fit_camera, render_origin};
pub(crate) use crate::scene::csg::CsgPlan;
use crate::scene::nodes::{PARALLEL_NODES, prepare_nodes};
use crate::scene::objects::top_level_objects;
use glam::{DAffine3, DMat3, DVec3};
use sdlc_diag::Diagnostic;
use sdlc_ir as ir;

#[derive(Clone, Debug)]
pub(crate) enum PShape {
    Analytic(Analytic),
    Mesh(MeshRef),
}

#[derive(Clone, Debug)]
pub(crate) struct Prim {
    pub shape: PShape,
    /// World to object.
    pub inv: DAffine3,
    /// Object-space normals to world space: the inverse transpose of `fwd`'s 3×3 part.
    pub nmat: DMat3,
    pub material: u32,
    /// For a sphere under a similarity (rotation, uniform scale, translation): its world
    /// centre and the reciprocal of its radius, so the hot path skips the inverse transform.
    pub world_sphere: Option<(DVec3, f64)>,
    /// For a plane: its world normal `n` (not unit) and offset `c`, the plane being
    /// n·x = c with n·x < c the solid side; the hot path skips the inverse transform.
    pub world_plane: Option<(DVec3, f64)>,
}

#[derive(Clone, Debug)]
pub(crate) enum PNode {
    Prim(Box<Prim>),
    /// A boolean; its operands are found through the owning object's [`CsgPlan`].
    Bool {
        op: ir::BoolOp,
    },
    /// Skipped (singular transform, missing mesh): an empty solid.
    Empty,
}

#[derive(Clone, Debug)]
pub(crate) struct Object {
    pub node: u32,
    pub bounds: Aabb64,
    pub plan: Option<CsgPlan>,
}

#[derive(Clone, Debug)]
pub(crate) struct Material {
    pub ambient: DVec3,
    pub diffuse: DVec3,
    pub specular: DVec3,
    pub emissive: DVec3,
    pub exponent: f64,
    /// `exponent` is a small whole number: `powi` is exact enough and much faster.
    pub exponent_int: bool,
    pub fraction: f64,
    pub roughness: f64,
    pub speed: f64,
    pub transparency: f64,
    pub reflectivity: f64,
    pub texture: i32,
    /// Index into the IR's materials (for the texture evaluator).
    pub ir: u32,
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Light {
    pub position: DVec3,
    pub color: DVec3,
}

#[derive(Debug)]
pub(crate) struct Prepared {
    pub nodes: Vec<PNode>,
    pub node_bounds: Vec<Aabb64>,
    pub objects: Vec<Object>,
    /// Objects with finite bounds (in the BVH, or tested one by one in small scenes).
    pub finite: Vec<u32>,
    /// Objects with infinite bounds (planes and booleans that keep one), always tested.
    pub unbounded: Vec<u32>,
    pub accel: Option<crate::accel::query::Accel>,
    /// The finite objects' boxes, four to a group, when there is no BVH (else empty).
    pub flat: crate::accel::flat::Flat,
    /// Per object (parallel to `objects`): the record the queries read.
    pub hot: Vec<crate::accel::hot::HotPrim>,
    /// The records of the `unbounded` objects, in that order.
    pub unbounded_hot: Vec<crate::accel::hot::HotPrim>,
    pub materials: Vec<Material>,
    pub lights: Vec<Light>,
    pub background: DVec3,
    pub global_ambient: DVec3,
    pub min_reflectivity: f64,
    pub min_transparency: f64,
    pub max_depth: u32,
    /// The camera, in the render frame.
    pub camera: Camera,
    /// The render frame's origin in world coordinates (see [`render_origin`]): every position
    /// above is world minus this.
    pub origin: DVec3,
}

pub(crate) fn v3(a: ir::Vec3) -> DVec3 {
    DVec3::from_array(a)
}

/// Builds the prepared scene as seen by `camera`, in the render frame of its eye
/// ([`render_origin`]), from a validated scene (so indices are in range and numbers finite).
/// Diagnostics for skipped objects go to `diags` (as warnings: the rest of the scene still
/// renders).
pub(crate) fn prepare(
    valid: &ir::Validated<'_>,
    camera: &CameraSpec,
    diags: &mut Vec<Diagnostic>,
) -> Prepared {
    let scene = valid.scene();
    let origin = frame_origin(scene, camera);
    let (nodes, node_bounds) = prepare_nodes(scene, origin, diags);
    let top = top_level_objects(scene, &nodes, &node_bounds, diags);
    let s = &scene.settings;
    let mut prepared = Prepared {
        nodes,
        node_bounds,
        objects: top.objects,
        finite: top.finite,
        unbounded: top.unbounded,
        accel: None,
        flat: Default::default(),
        hot: Vec::new(),
        unbounded_hot: Vec::new(),
        materials: scene
            .materials
            .iter()
            .enumerate()
            .map(|(i, m)| prepare_material(i as u32, m))
            .collect(),
        lights: scene
            .lights
            .iter()
            .map(|l| Light {
                position: v3(l.position) - origin,
                color: v3(l.color),
            })
            .collect(),
        background: v3(s.background),
        global_ambient: v3(s.global_ambient),
        min_reflectivity: s.min_reflectivity,
        min_transparency: s.min_transparency,
        max_depth: s.max_recursion_depth,
        camera: Camera::new(
            camera.eye - origin,
            camera.look - origin,
            camera.up,
            camera.view_angle,
        ),
        origin,
    };
    prepared.build_queries();
    prepared
}

/// The render frame's origin for `camera` ([`render_origin`] of its eye), or the world's
/// when shifting by it would overflow some position (an eye near -f64::MAX and a light near
/// +f64::MAX would turn that light infinite).
fn frame_origin(scene: &ir::Scene, camera: &CameraSpec) -> DVec3 {
    let origin = render_origin(camera.eye);
    let fits = |p: DVec3| (p - origin).is_finite();
    if fits(camera.look)
        && scene.lights.iter().all(|l| fits(v3(l.position)))
        && scene
            .transforms
            .iter()
            .all(|t| fits(DVec3::new(t.at(0, 3), t.at(1, 3), t.at(2, 3))))
    {
        origin
    } else {
        DVec3::ZERO
    }
}

/// The tracer's material `i` (the IR's `m`).
fn prepare_material(i: u32, m: &ir::Material) -> Material {
    // Every field named (no `..`): a new IR material field is a compile error here until the
    // renderer decides what it means.
    let ir::Material {
        ambient,
        diffuse,
        specular,
        emissive,
        specular_exponent,
        specular_fraction,
        surface_roughness,
        speed_of_light,
        transparency,
        reflectivity,
        texture,
        // Read by the texture evaluator, through `ir`.
        parameters: _,
    } = m;
    Material {
        ambient: v3(*ambient),
        diffuse: v3(*diffuse),
        specular: v3(*specular),
        emissive: v3(*emissive),
        exponent: *specular_exponent,
        exponent_int: specular_exponent.fract() == 0.0 && specular_exponent.abs() <= 4096.0,
        fraction: specular_fraction.clamp(0.0, 1.0),
        roughness: *surface_roughness,
        speed: *speed_of_light,
        transparency: *transparency,
        reflectivity: *reflectivity,
        texture: *texture,
        ir: i,
    }
}

impl Prepared {
    /// The records and structures the scene queries read: a [`crate::accel::hot::HotPrim`]
    /// per object, the BVH, or for a small scene (or a failed build) the flat box list. In a
    /// big scene on a worker of a rayon pool, the records are made while the BVH is built.
    fn build_queries(&mut self) {
        use crate::accel::hot::HotPrim;
        let this = &*self;
        let records = || -> (Vec<HotPrim>, Vec<HotPrim>) {
            let hot = (0..this.objects.len() as u32)
                .map(|o| HotPrim::of(this, o))
                .collect();
            let unbounded = this
                .unbounded
                .iter()
                .map(|&o| HotPrim::of(this, o))
                .collect();
            (hot, unbounded)
        };
        let bvh = || crate::accel::query::Accel::build(this);
        let parallel =
            rayon::current_thread_index().is_some() && this.objects.len() >= PARALLEL_NODES;
        let ((hot, unbounded_hot), accel) = if parallel {
            rayon::join(records, bvh)
        } else {
            (records(), bvh())
        };
        (self.hot, self.unbounded_hot, self.accel) = (hot, unbounded_hot, accel);
        if self.accel.is_none() {
            self.flat = crate::accel::flat::Flat::build(self);
        }
    }

    /// Points the camera elsewhere, keeping the render frame: `camera` is in world
    /// coordinates.
    pub(crate) fn set_camera(&mut self, camera: &CameraSpec) {
        self.camera = Camera::new(
            camera.eye - self.origin,
            camera.look - self.origin,
            camera.up,
            camera.view_angle,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::{SceneBuilder, translate};

    fn prepared(b: &SceneBuilder) -> Prepared {
        let scene = b.build();
        let valid = ir::Validated::new(&scene).expect("a valid scene");
        prepare(&valid, &CameraSpec::of(&scene), &mut Vec::new())
    }

    #[test]
    fn the_frame_is_the_world_near_the_origin_and_the_eye_far_from_it() {
        assert_eq!(render_origin(DVec3::new(0.0, 3.0, -10.0)), DVec3::ZERO);
        assert_eq!(render_origin(DVec3::splat(NEAR_ORIGIN * 0.99)), DVec3::ZERO);
        let far = DVec3::new(1e10, 3.0, -10.0);
        assert_eq!(render_origin(far), far);
        assert_eq!(render_origin(DVec3::splat(f64::NAN)), DVec3::ZERO);
    }

    #[test]
    fn a_far_scene_is_shifted_by_the_eye_exactly() {
        let d = 1e10;
        let mut b = SceneBuilder::new();
        b.camera(
            [d, d + 3.0, d - 10.0],
            [d, d + 1.0, d],
            [0.0, 1.0, 0.0],
            40.0,
        )
        .light([d + 10.0, d + 15.0, d - 10.0], [1.0, 1.0, 1.0])
        .apply(translate(d - 2.0, d + 1.0, d))
        .shape(ir::Shape::Sphere);
        let p = prepared(&b);
        assert_eq!(p.origin, DVec3::new(d, d + 3.0, d - 10.0));
        assert_eq!(p.camera.eye, DVec3::ZERO);
        assert_eq!(p.lights[0].position, DVec3::new(10.0, 12.0, 0.0));
        let Some(PNode::Prim(prim)) = p.nodes.first() else {
            panic!("the sphere is prepared")
        };
        assert_eq!(
            prim.world_sphere.map(|s| s.0),
            Some(DVec3::new(-2.0, -2.0, 10.0))
        );
    }

    #[test]
    fn a_shift_that_would_overflow_keeps_the_world_frame() {
        let big = f64::MAX / 1.5;
        let mut b = SceneBuilder::new();
        b.camera([-big, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 40.0)
            .light([big, 0.0, 0.0], [1.0, 1.0, 1.0])
            .shape(ir::Shape::Sphere);
        let p = prepared(&b);
        assert_eq!(p.origin, DVec3::ZERO);
        assert!(p.lights[0].position.is_finite());
    }
}
