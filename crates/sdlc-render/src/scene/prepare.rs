//! Scene preparation: from the IR to what the tracer reads per ray.
//!
//! - Every transform is inverted in f64 with a determinant check ([`ir::Transform::inverse`]:
//!   validation's inverse, or here for a shifted render frame); a singular one skips its
//!   object with a diagnostic (SDL4005) instead of producing NaN.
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

use crate::geometry::mesh_adapter::{self, MeshRef};
use crate::geometry::shapes::Analytic;
pub(crate) use crate::scene::bounds::Aabb64;
use crate::scene::bounds::transform_box;
#[cfg(test)]
use crate::scene::camera::NEAR_ORIGIN;
pub(crate) use crate::scene::camera::{Camera, CameraSpec, fit_camera, render_origin};
pub(crate) use crate::scene::csg::CsgPlan;
use crate::scene::csg::{MAX_PLAN_ENTRIES, csg_plan};
use glam::{DAffine3, DMat3, DVec3};
use sdlc_diag::{Diagnostic, registry};
use sdlc_ir as ir;
use sdlc_span::{FileId, Span};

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

fn node_span(scene: &ir::Scene, node: usize) -> Span {
    scene
        .origins
        .nodes
        .get(node)
        .and_then(|o| Span::checked(FileId(0), o.span[0], o.span[1]))
        .unwrap_or_default()
}

/// The affine map of an IR transform and its inverse ([`ir::Transform::inverse`]) in the
/// render frame whose origin is `origin` (world coordinates), or `None` when it is singular.
#[cfg(test)]
pub(crate) fn affine_pair(t: &ir::Transform, origin: DVec3) -> Option<(DAffine3, DAffine3)> {
    affine_pair_with(t, origin, || None)
}

/// [`affine_pair`], where `known` may give `t`'s inverse (`Some(None)` when singular), as
/// validation computed it ([`ir::Validated::inverse`]): that is the shifted transform's
/// inverse when the frame is the world's (`origin` +0.0 exactly, so that the shift changes no
/// bit), and only then is it asked for; otherwise the shifted transform is inverted.
fn affine_pair_with(
    t: &ir::Transform,
    origin: DVec3,
    known: impl FnOnce() -> Option<Option<ir::Transform>>,
) -> Option<(DAffine3, DAffine3)> {
    let mut shifted = *t;
    shifted.0[3] -= origin.x;
    shifted.0[7] -= origin.y;
    shifted.0[11] -= origin.z;
    let world = origin.to_array().map(f64::to_bits) == [0; 3];
    let i = match world.then(known).flatten() {
        Some(inverse) => inverse?,
        None => shifted.inverse()?,
    };
    let affine = |t: &ir::Transform| {
        DAffine3::from_mat3_translation(
            DMat3::from_cols(
                DVec3::new(t.at(0, 0), t.at(1, 0), t.at(2, 0)),
                DVec3::new(t.at(0, 1), t.at(1, 1), t.at(2, 1)),
                DVec3::new(t.at(0, 2), t.at(1, 2), t.at(2, 2)),
            ),
            DVec3::new(t.at(0, 3), t.at(1, 3), t.at(2, 3)),
        )
    };
    Some((affine(&shifted), affine(&i)))
}

/// The scale factor of a similarity (orthogonal columns of equal length, to 1e-12), else
/// `None`.
fn similarity_scale(m: &DMat3) -> Option<f64> {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let (la, lb, lc) = (a.length_squared(), b.length_squared(), c.length_squared());
    let tol = 1e-12 * la;
    let same = (la - lb).abs() <= tol && (la - lc).abs() <= tol;
    let orthogonal = a.dot(b).abs() <= tol && a.dot(c).abs() <= tol && b.dot(c).abs() <= tol;
    (same && orthogonal && la > 0.0).then(|| la.sqrt())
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
    let (nodes, node_bounds) = prepare_nodes(valid, origin, diags);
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

/// Scenes with at least this many nodes prepare their analytic primitives in parallel (on
/// the workers of a rayon pool, when preparation runs on one).
const PARALLEL_NODES: usize = 1024;

/// Every node of the IR prepared in the frame of `origin`, and its world bounds (both
/// parallel to the IR's nodes). A node that cannot be rendered is [`PNode::Empty`] with
/// empty bounds.
///
/// The analytic primitives (most of a big scene) need nothing but their own transform, so a
/// big scene prepares them in parallel first; then, in the IR's order, meshes (through the
/// mesh cache) and booleans (from earlier nodes' bounds) are prepared and every node's
/// diagnostic is reported, so the result and the diagnostics' order are the same either way.
fn prepare_nodes(
    valid: &ir::Validated<'_>,
    origin: DVec3,
    diags: &mut Vec<Diagnostic>,
) -> (Vec<PNode>, Vec<Aabb64>) {
    let scene = valid.scene();
    // The node's preparation when it is an analytic primitive, else `None`.
    let analytic = |(i, node): (usize, &ir::Node)| -> Option<Prepped> {
        let ir::Node::Primitive {
            shape,
            transform,
            material,
        } = node
        else {
            return None;
        };
        let pshape = analytic_shape(shape)?;
        Some(match scene.transforms.get(transform.index()) {
            Some(t) => prepare_primitive(
                valid,
                i,
                || Some(pshape),
                (t, *transform),
                material.raw(),
                origin,
            ),
            None => Prepped::Skip(None),
        })
    };
    let parallel = rayon::current_thread_index().is_some() && scene.nodes.len() >= PARALLEL_NODES;
    let mut early: Vec<Option<Prepped>> = if parallel {
        use rayon::prelude::*;
        scene
            .nodes
            .par_iter()
            .enumerate()
            .with_min_len(256)
            .map(analytic)
            .collect()
    } else {
        Vec::new()
    };
    let mut nodes = Vec::with_capacity(scene.nodes.len());
    let mut node_bounds: Vec<Aabb64> = Vec::with_capacity(scene.nodes.len());
    let mut meshes = mesh_adapter::MeshCache::new(scene);
    for (i, node) in scene.nodes.iter().enumerate() {
        let done = if parallel {
            early.get_mut(i).and_then(Option::take)
        } else {
            analytic((i, node))
        };
        let prepped = match (done, node) {
            (Some(p), _) => p,
            (
                None,
                ir::Node::Primitive {
                    shape,
                    transform,
                    material,
                },
            ) => match scene.transforms.get(transform.index()) {
                Some(t) => prepare_primitive(
                    valid,
                    i,
                    || meshes.get(shape).map(PShape::Mesh),
                    (t, *transform),
                    material.raw(),
                    origin,
                ),
                None => Prepped::Skip(None),
            },
            (None, ir::Node::Boolean { op, left, right }) => {
                let bounds_of = |n: usize| node_bounds.get(n).copied().unwrap_or(Aabb64::EMPTY);
                Prepped::Node(
                    PNode::Bool { op: *op },
                    boolean_bounds(*op, bounds_of(left.index()), bounds_of(right.index())),
                )
            }
        };
        let (node, bounds) = match prepped {
            Prepped::Node(node, bounds) => (node, bounds),
            Prepped::Skip(d) => {
                if let Some(d) = d {
                    diags.push(*d);
                }
                (PNode::Empty, Aabb64::EMPTY)
            }
        };
        nodes.push(node);
        node_bounds.push(bounds);
    }
    (nodes, node_bounds)
}

/// A prepared node and its world bounds, or a node that is not rendered, with the warning
/// that says why (if any).
enum Prepped {
    Node(PNode, Aabb64),
    Skip(Option<Box<Diagnostic>>),
}

/// The analytic shape of `shape`, `None` for the meshes.
fn analytic_shape(shape: &ir::Shape) -> Option<PShape> {
    let a = match *shape {
        ir::Shape::Sphere => Analytic::Sphere,
        ir::Shape::Cube => Analytic::Cube,
        ir::Shape::Cylinder => Analytic::Tapered(1.0),
        ir::Shape::TaperedCylinder(s) => Analytic::Tapered(s),
        ir::Shape::Cone => Analytic::Tapered(0.0),
        ir::Shape::Torus => Analytic::Torus,
        ir::Shape::Plane => Analytic::Plane,
        ir::Shape::Square => Analytic::Square,
        ir::Shape::Tetrahedron
        | ir::Shape::Octahedron
        | ir::Shape::Dodecahedron
        | ir::Shape::Icosahedron
        | ir::Shape::Buckyball
        | ir::Shape::Diamond
        | ir::Shape::Teapot
        | ir::Shape::Mesh(_) => return None,
    };
    Some(PShape::Analytic(a))
}

/// Primitive node `i` of the shape `pshape` gives, under transform `t` (and its index), and
/// its world bounds; not rendered for a singular transform (with a warning, and then `pshape`
/// is not called) or a shape that is not there (a missing mesh).
fn prepare_primitive(
    valid: &ir::Validated<'_>,
    i: usize,
    pshape: impl FnOnce() -> Option<PShape>,
    (t, index): (&ir::Transform, ir::Idx<ir::Transform>),
    material: u32,
    origin: DVec3,
) -> Prepped {
    let scene = valid.scene();
    let Some((fwd, inv)) = affine_pair_with(t, origin, || Some(valid.inverse(index))) else {
        return Prepped::Skip(Some(Box::new(
            Diagnostic::new(
                registry::IR_INVALID_VALUE,
                node_span(scene, i),
                "this object's transformation is singular",
            )
            .with_severity(sdlc_diag::Severity::Warning)
            .with_note("the object is not rendered"),
        )));
    };
    let Some(pshape) = pshape() else {
        return Prepped::Skip(None);
    };
    let bounds = match &pshape {
        PShape::Analytic(a) => match a.bounds() {
            Some(b) => transform_box(&fwd, b),
            None => Aabb64::ALL,
        },
        PShape::Mesh(m) => match m.bounds() {
            Some(b) => transform_box(&fwd, b),
            None => Aabb64::EMPTY,
        },
    };
    let nmat = inv.matrix3.transpose();
    let world_sphere = match pshape {
        PShape::Analytic(Analytic::Sphere) => similarity_scale(&fwd.matrix3)
            .map(|r| (fwd.translation, 1.0 / r))
            .filter(|(c, k)| c.is_finite() && k.is_finite() && *k > 0.0),
        _ => None,
    };
    // The object-space plane z = 0 is (inv x).z = 0, i.e. r·x + inv.t.z = 0 with r the third
    // row of inv's 3×3 part: the same equation the object-space test solves, so t agrees to
    // rounding.
    let world_plane = match pshape {
        PShape::Analytic(Analytic::Plane) => {
            let r = inv.matrix3.row(2);
            Some((r, -inv.translation.z)).filter(|(n, c)| n.is_finite() && c.is_finite())
        }
        _ => None,
    };
    let prim = Prim {
        shape: pshape,
        inv,
        nmat,
        material,
        world_sphere,
        world_plane,
    };
    Prepped::Node(PNode::Prim(Box::new(prim)), bounds.widened(1e-9))
}

/// A boolean's bounds from its operands': the hull of a union (of the non-empty ones), the
/// overlap of an intersection, the left operand's for a difference.
fn boolean_bounds(op: ir::BoolOp, left: Aabb64, right: Aabb64) -> Aabb64 {
    match op {
        ir::BoolOp::Union => {
            if left.is_empty() {
                right
            } else if right.is_empty() {
                left
            } else {
                left.union(&right)
            }
        }
        ir::BoolOp::Intersection => left.overlap(&right),
        ir::BoolOp::Difference => left,
    }
}

/// The scene's top-level objects that can show, split into those with finite bounds and the
/// unbounded ones (indices into `objects`).
struct TopLevel {
    objects: Vec<Object>,
    finite: Vec<u32>,
    unbounded: Vec<u32>,
}

/// The top-level objects in the IR's order, each boolean with its [`CsgPlan`]; objects with
/// empty bounds or no renderable node are left out, and so (with a warning) is a boolean
/// past the scene's budget of plan entries.
fn top_level_objects(
    scene: &ir::Scene,
    nodes: &[PNode],
    node_bounds: &[Aabb64],
    diags: &mut Vec<Diagnostic>,
) -> TopLevel {
    let mut top = TopLevel {
        objects: Vec::new(),
        finite: Vec::new(),
        unbounded: Vec::new(),
    };
    let mut seen = vec![false; nodes.len()];
    // Booleans sharing operands could make the plans quadratic in the IR's size: bound them.
    let mut plan_budget = MAX_PLAN_ENTRIES;
    for o in &scene.objects {
        let n = o.index();
        let Some(bounds) = node_bounds.get(n).copied() else {
            continue;
        };
        if bounds.is_empty() || matches!(nodes.get(n), Some(PNode::Empty) | None) {
            continue;
        }
        let plan = if matches!(nodes[n], PNode::Bool { .. }) {
            let plan = csg_plan(scene, n, &mut seen, plan_budget);
            if plan.order.len() > plan_budget {
                diags.push(
                    Diagnostic::new(
                        registry::IR_INVALID_VALUE,
                        node_span(scene, n),
                        "this boolean object has too many operands to render",
                    )
                    .with_severity(sdlc_diag::Severity::Warning)
                    .with_note(format!(
                        "the booleans of a scene may reach {MAX_PLAN_ENTRIES} nodes in all; the object is not rendered"
                    )),
                );
                continue;
            }
            plan_budget -= plan.order.len();
            Some(plan)
        } else {
            None
        };
        let id = top.objects.len() as u32;
        if bounds.is_finite() {
            top.finite.push(id);
        } else {
            top.unbounded.push(id);
        }
        top.objects.push(Object {
            node: n as u32,
            bounds,
            plan,
        });
    }
    top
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
    /// per object, the BVH, or for a small scene (or a failed build) the flat box list.
    fn build_queries(&mut self) {
        self.hot = (0..self.objects.len() as u32)
            .map(|o| crate::accel::hot::HotPrim::of(self, o))
            .collect();
        self.unbounded_hot = self
            .unbounded
            .iter()
            .map(|&o| crate::accel::hot::HotPrim::of(self, o))
            .collect();
        self.accel = crate::accel::query::Accel::build(self);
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

    /// The inversion as the renderer did it with glam before `ir::Transform::inverse`.
    fn glam_pair(t: &ir::Transform, origin: DVec3) -> Option<(DAffine3, DAffine3)> {
        let m = DMat3::from_cols(
            DVec3::new(t.at(0, 0), t.at(1, 0), t.at(2, 0)),
            DVec3::new(t.at(0, 1), t.at(1, 1), t.at(2, 1)),
            DVec3::new(t.at(0, 2), t.at(1, 2), t.at(2, 2)),
        );
        let tr = DVec3::new(t.at(0, 3), t.at(1, 3), t.at(2, 3)) - origin;
        let big = m.abs().to_cols_array().into_iter().fold(0.0f64, f64::max);
        if !(big > 0.0) || !big.is_finite() {
            return None;
        }
        let unit = m * (1.0 / big);
        let det = unit.determinant();
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv_m = unit.inverse() * (1.0 / big);
        if !inv_m.is_finite() {
            return None;
        }
        let inv = DAffine3::from_mat3_translation(inv_m, -(inv_m * tr));
        if !inv.translation.is_finite() {
            return None;
        }
        Some((DAffine3::from_mat3_translation(m, tr), inv))
    }

    #[test]
    fn the_ir_inverse_is_glams_bit_for_bit() {
        let mut rng = crate::testkit::Rng(7);
        let mut cases: Vec<ir::Transform> = vec![
            ir::Transform::IDENTITY,
            ir::Transform([0.0; 12]),
            ir::Transform([
                1e-320, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
            ]),
            ir::Transform([
                1e-200, 0.0, 0.0, 1e300, 0.0, 1e-200, 0.0, 0.0, 0.0, 0.0, 1e-200, 0.0,
            ]),
            ir::Transform([1.0, 2.0, 3.0, 0.0, 2.0, 4.0, 6.0, 0.0, 0.0, 0.0, 1.0, 0.0]),
            ir::Transform([
                2.0, 0.0, 0.0, -0.0, 0.0, 3.0, 0.0, -0.0, 0.0, 0.0, 4.0, -0.0,
            ]),
        ];
        for _ in 0..20_000 {
            let mut t = [0.0; 12];
            for v in &mut t {
                // Log-uniform magnitudes from 1e-8 to 1e8, either sign, some exact zeros.
                *v = if rng.next_f64() < 0.1 {
                    0.0
                } else {
                    rng.log_uniform(1e-8, 1e8)
                };
                if rng.next_f64() < 0.5 {
                    *v = -*v;
                }
            }
            cases.push(ir::Transform(t));
        }
        let bits = |a: &DAffine3| a.to_cols_array().map(f64::to_bits);
        for origin in [DVec3::ZERO, DVec3::new(1e10, -3e7, 2.5)] {
            for t in &cases {
                let (ours, theirs) = (affine_pair(t, origin), glam_pair(t, origin));
                assert_eq!(ours.is_some(), theirs.is_some(), "{t:?}");
                if let (Some(a), Some(b)) = (ours, theirs) {
                    assert_eq!(bits(&a.0), bits(&b.0), "{t:?}");
                    assert_eq!(bits(&a.1), bits(&b.1), "{t:?}");
                }
                // Validation's inverse (of the unshifted transform), where it is used.
                let known = affine_pair_with(t, origin, || Some(t.inverse()));
                assert_eq!(known.is_some(), ours.is_some(), "{t:?}");
                if let (Some(a), Some(b)) = (known, ours) {
                    assert_eq!(bits(&a.0), bits(&b.0), "{t:?}");
                    assert_eq!(bits(&a.1), bits(&b.1), "{t:?}");
                }
            }
        }
    }

    fn prepared(b: &SceneBuilder) -> Prepared {
        let scene = b.build();
        let valid = ir::Validated::new(&scene).expect("a valid scene");
        prepare(&valid, &CameraSpec::of(&scene), &mut Vec::new())
    }

    #[test]
    fn a_big_scene_is_prepared_the_same_on_any_number_of_threads() {
        use crate::testkit::scale;
        let mut b = SceneBuilder::new();
        b.light([0.0, 10.0, 0.0], [1.0, 1.0, 1.0]);
        for i in 0..3000 {
            b.identity().apply(translate(f64::from(i), 0.0, 0.0));
            if i % 500 == 7 {
                // Singular: a warning, in the IR's order.
                b.apply(scale(0.0, 1.0, 1.0));
            }
            let shape = match i % 5 {
                0 => ir::Shape::Cube,
                1 => ir::Shape::Tetrahedron,
                2 => ir::Shape::Torus,
                3 => ir::Shape::Plane,
                _ => ir::Shape::Sphere,
            };
            if i % 97 == 3 {
                let l = b.node(ir::Shape::Sphere);
                let r = b.node(shape);
                let d = b.boolean(ir::BoolOp::Difference, l, r);
                b.object(d);
            } else {
                b.shape(shape);
            }
        }
        let scene = b.build();
        let valid = ir::Validated::new(&scene).expect("a valid scene");
        let key = |n: &PNode| match n {
            PNode::Prim(p) => format!(
                "{} {:?} {:?} {} {:?} {:?}",
                match &p.shape {
                    PShape::Analytic(a) => format!("{a:?}"),
                    PShape::Mesh(m) => format!("mesh {:?}", m.bounds()),
                },
                p.inv,
                p.nmat,
                p.material,
                p.world_sphere,
                p.world_plane
            ),
            other => format!("{other:?}"),
        };
        let run = || {
            let mut diags = Vec::new();
            let p = prepare(&valid, &CameraSpec::of(&scene), &mut diags);
            (
                p.nodes.iter().map(key).collect::<Vec<_>>(),
                format!("{:?} {:?}", p.node_bounds, p.objects),
                format!("{diags:?}"),
            )
        };
        let here = run();
        assert_eq!(here.2.matches("singular").count(), 6, "{}", here.2);
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a pool");
            assert!(pool.install(run) == here, "{threads} threads");
        }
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
