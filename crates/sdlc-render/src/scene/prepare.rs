//! Scene preparation: from the IR to what the tracer reads per ray.
//!
//! - Every transform is inverted here, in f64, with a determinant check; a singular one skips
//!   its object with a diagnostic (SDL4005) instead of producing NaN.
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
use glam::{DAffine3, DMat3, DVec3};
use sdlc_diag::{Diagnostic, registry};
use sdlc_ir as ir;
use sdlc_span::{FileId, Span};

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

/// Bottom-up evaluation order of one top-level boolean.
#[derive(Clone, Debug)]
pub(crate) struct CsgPlan {
    /// Node indices (into [`Prepared::nodes`]), ascending; the object's own node last.
    pub order: Vec<u32>,
    /// Per entry of `order`: for a boolean, the positions of its operands in `order`.
    pub operands: Vec<(u32, u32)>,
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

/// Hill's camera (docs/language.md §4.1).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Camera {
    pub eye: DVec3,
    pub u: DVec3,
    pub v: DVec3,
    pub n: DVec3,
    pub tan_half: f64,
    /// Distance from the eye to the look-at point (scales the depth integrator).
    pub focus: f64,
}

impl Camera {
    pub fn new(eye: DVec3, look: DVec3, up: DVec3, view_angle_deg: f64) -> Camera {
        let fin = |v: DVec3, d: DVec3| if v.is_finite() { v } else { d };
        let eye = fin(eye, DVec3::splat(5.0));
        let look = fin(look, DVec3::ZERO);
        let up = fin(up, DVec3::Y);
        let mut n = (eye - look).normalize_or_zero();
        if n == DVec3::ZERO {
            n = DVec3::Z;
        }
        let mut u = up.cross(n).normalize_or_zero();
        if u == DVec3::ZERO {
            // `up` parallel to the view direction: any perpendicular will do.
            u = n.any_orthonormal_vector();
        }
        let v = n.cross(u);
        let angle = if view_angle_deg.is_finite() {
            view_angle_deg.clamp(1e-6, 179.999)
        } else {
            45.0
        };
        Camera {
            eye,
            u,
            v,
            n,
            tan_half: (angle.to_radians() * 0.5).tan(),
            focus: (eye - look).length().max(1e-300),
        }
    }

    /// The unit direction through film point (x, y) of a `w × h` image, where pixel (i, j)'s
    /// square is [i, i + 1] × [j, j + 1] and row 0 is at the top.
    #[inline]
    pub fn direction(&self, x: f64, y: f64, w: f64, h: f64) -> DVec3 {
        let aspect = w / h;
        let sx = (2.0 * x / w - 1.0) * aspect * self.tan_half;
        let sy = (1.0 - 2.0 * y / h) * self.tan_half;
        (-self.n + self.u * sx + self.v * sy).normalize()
    }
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

fn v3(a: ir::Vec3) -> DVec3 {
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

/// Where the render frame's origin lies in world coordinates, for an effective eye `eye`.
///
/// A camera within [`NEAR_ORIGIN`] of the world origin keeps the world frame: subtracting
/// zero changes no bit, so such scenes (all of the committed ones) render exactly as they did
/// before the frame existed. Farther out the frame is centred on the eye itself: the
/// subtraction `x - eye` is exact for every coordinate within a factor of two of the eye's
/// (Sterbenz), primary rays start at exactly zero, and what is left of a coordinate's size is
/// its distance from the camera, the only size that matters for what a pixel shows.
pub(crate) fn render_origin(eye: DVec3) -> DVec3 {
    if eye.is_finite() && eye.abs().max_element() >= NEAR_ORIGIN {
        eye
    } else {
        DVec3::ZERO
    }
}

/// Below this distance from the world origin (in every coordinate) the eye keeps the world
/// frame: 2^20, where the translation sweep still keeps 100 % of whitted.sdl's pixels.
pub(crate) const NEAR_ORIGIN: f64 = 1_048_576.0;

/// The camera a render uses: the scene's, with any command-line overrides applied, in world
/// coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CameraSpec {
    pub eye: DVec3,
    pub look: DVec3,
    pub up: DVec3,
    pub view_angle: f64,
}

impl CameraSpec {
    /// The scene's own camera.
    pub(crate) fn of(scene: &ir::Scene) -> CameraSpec {
        let c = &scene.settings.camera;
        CameraSpec {
            eye: v3(c.eye),
            look: v3(c.look),
            up: v3(c.up),
            view_angle: c.view_angle,
        }
    }
}

/// The affine map of an IR transform and its inverse ([`ir::Transform::inverse`]) in the
/// render frame whose origin is `origin` (world coordinates), or `None` when it is singular.
pub(crate) fn affine_pair(t: &ir::Transform, origin: DVec3) -> Option<(DAffine3, DAffine3)> {
    let mut shifted = *t;
    shifted.0[3] -= origin.x;
    shifted.0[7] -= origin.y;
    shifted.0[11] -= origin.z;
    let i = shifted.inverse()?;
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

fn transform_box(fwd: &DAffine3, b: [DVec3; 2]) -> Aabb64 {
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

/// Builds the prepared scene as seen by `camera`, in the render frame of its eye
/// ([`render_origin`]), from a validated scene (so indices are in range and numbers finite).
/// Diagnostics for skipped objects go to `diags` (as warnings: the rest of the scene still
/// renders).
pub(crate) fn prepare(
    scene: ir::Validated<'_>,
    camera: &CameraSpec,
    diags: &mut Vec<Diagnostic>,
) -> Prepared {
    let scene = scene.scene();
    let origin = render_origin(camera.eye);
    // A frame whose shift overflows some position (an eye near -f64::MAX and a light near
    // +f64::MAX) would turn it infinite: keep the world frame for such a scene.
    let fits = |p: DVec3| (p - origin).is_finite();
    let origin = if fits(camera.look)
        && scene.lights.iter().all(|l| fits(v3(l.position)))
        && scene
            .transforms
            .iter()
            .all(|t| fits(DVec3::new(t.at(0, 3), t.at(1, 3), t.at(2, 3))))
    {
        origin
    } else {
        DVec3::ZERO
    };
    let mut nodes = Vec::with_capacity(scene.nodes.len());
    let mut node_bounds = Vec::with_capacity(scene.nodes.len());
    let mut meshes = mesh_adapter::MeshCache::new(scene);
    for (i, node) in scene.nodes.iter().enumerate() {
        match node {
            ir::Node::Primitive {
                shape,
                transform,
                material,
            } => {
                let Some(t) = scene.transforms.get(transform.index()) else {
                    nodes.push(PNode::Empty);
                    node_bounds.push(Aabb64::EMPTY);
                    continue;
                };
                let Some((fwd, inv)) = affine_pair(t, origin) else {
                    diags.push(
                        Diagnostic::new(
                            registry::IR_INVALID_VALUE,
                            node_span(scene, i),
                            "this object's transformation is singular",
                        )
                        .with_severity(sdlc_diag::Severity::Warning)
                        .with_note("the object is not rendered"),
                    );
                    nodes.push(PNode::Empty);
                    node_bounds.push(Aabb64::EMPTY);
                    continue;
                };
                let pshape = match *shape {
                    ir::Shape::Sphere => PShape::Analytic(Analytic::Sphere),
                    ir::Shape::Cube => PShape::Analytic(Analytic::Cube),
                    ir::Shape::Cylinder => PShape::Analytic(Analytic::Tapered(1.0)),
                    ir::Shape::TaperedCylinder(s) => PShape::Analytic(Analytic::Tapered(s)),
                    ir::Shape::Cone => PShape::Analytic(Analytic::Tapered(0.0)),
                    ir::Shape::Torus => PShape::Analytic(Analytic::Torus),
                    ir::Shape::Plane => PShape::Analytic(Analytic::Plane),
                    ir::Shape::Square => PShape::Analytic(Analytic::Square),
                    ir::Shape::Tetrahedron
                    | ir::Shape::Octahedron
                    | ir::Shape::Dodecahedron
                    | ir::Shape::Icosahedron
                    | ir::Shape::Buckyball
                    | ir::Shape::Diamond
                    | ir::Shape::Teapot
                    | ir::Shape::Mesh(_) => match meshes.get(shape) {
                        Some(m) => PShape::Mesh(m),
                        None => {
                            nodes.push(PNode::Empty);
                            node_bounds.push(Aabb64::EMPTY);
                            continue;
                        }
                    },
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
                // The object-space plane z = 0 is (inv x).z = 0, i.e. r·x + inv.t.z = 0 with r
                // the third row of inv's 3×3 part: the same equation the object-space test
                // solves, so t agrees to rounding.
                let world_plane = match pshape {
                    PShape::Analytic(Analytic::Plane) => {
                        let r = inv.matrix3.row(2);
                        Some((r, -inv.translation.z))
                            .filter(|(n, c)| n.is_finite() && c.is_finite())
                    }
                    _ => None,
                };
                nodes.push(PNode::Prim(Box::new(Prim {
                    shape: pshape,
                    inv,
                    nmat,
                    material: material.raw(),
                    world_sphere,
                    world_plane,
                })));
                node_bounds.push(bounds.widened(1e-9));
            }
            ir::Node::Boolean { op, left, right } => {
                let lb = node_bounds
                    .get(left.index())
                    .copied()
                    .unwrap_or(Aabb64::EMPTY);
                let rb = node_bounds
                    .get(right.index())
                    .copied()
                    .unwrap_or(Aabb64::EMPTY);
                let b = match op {
                    ir::BoolOp::Union => {
                        if lb.is_empty() {
                            rb
                        } else if rb.is_empty() {
                            lb
                        } else {
                            lb.union(&rb)
                        }
                    }
                    ir::BoolOp::Intersection => lb.overlap(&rb),
                    ir::BoolOp::Difference => lb,
                };
                nodes.push(PNode::Bool { op: *op });
                node_bounds.push(b);
            }
        }
    }

    let mut objects = Vec::new();
    let mut finite = Vec::new();
    let mut unbounded = Vec::new();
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
        let id = objects.len() as u32;
        if bounds.is_finite() {
            finite.push(id);
        } else {
            unbounded.push(id);
        }
        objects.push(Object {
            node: n as u32,
            bounds,
            plan,
        });
    }

    let materials = scene
        .materials
        .iter()
        .enumerate()
        .map(|(i, m)| {
            // Every field named (no `..`): a new IR material field is a compile error here
            // until the renderer decides what it means.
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
                ir: i as u32,
            }
        })
        .collect();
    let lights = scene
        .lights
        .iter()
        .map(|l| Light {
            position: v3(l.position) - origin,
            color: v3(l.color),
        })
        .collect();
    let s = &scene.settings;
    let mut prepared = Prepared {
        nodes,
        node_bounds,
        objects,
        finite,
        unbounded,
        accel: None,
        flat: Default::default(),
        hot: Vec::new(),
        unbounded_hot: Vec::new(),
        materials,
        lights,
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
    prepared.hot = (0..prepared.objects.len() as u32)
        .map(|o| crate::accel::hot::HotPrim::of(&prepared, o))
        .collect();
    prepared.unbounded_hot = prepared
        .unbounded
        .iter()
        .map(|&o| crate::accel::hot::HotPrim::of(&prepared, o))
        .collect();
    prepared.accel = crate::accel::query::Accel::build(&prepared);
    if prepared.accel.is_none() {
        prepared.flat = crate::accel::flat::Flat::build(&prepared);
    }
    prepared
}

/// The camera `--fit` makes of `camera` for an image of aspect `aspect` (width / height): the
/// same view direction, up vector and angle, looking at the centre of the bounding sphere of
/// every finite object (the sphere around their bounding box) from the distance at which that
/// sphere touches the nearer pair of frame edges, plus 5 %. `None` when there is no finite
/// object or the result would not be finite.
pub(crate) fn fit_camera(p: &Prepared, camera: &CameraSpec, aspect: f64) -> Option<CameraSpec> {
    let mut bounds = Aabb64::EMPTY;
    for o in &p.objects {
        if o.bounds.is_finite() && !o.bounds.is_empty() {
            bounds = bounds.union(&o.bounds);
        }
    }
    if bounds.is_empty() || !bounds.is_finite() {
        return None;
    }
    // In the render frame, then back to world coordinates.
    let centre = (bounds.min + bounds.max) * 0.5;
    let radius = ((bounds.max - bounds.min) * 0.5)
        .length()
        .max(f64::MIN_POSITIVE);
    // The same view direction and angle rules as `Camera::new`.
    let mut n = (camera.eye - camera.look).normalize_or_zero();
    if n == DVec3::ZERO {
        n = DVec3::Z;
    }
    let angle = if camera.view_angle.is_finite() {
        camera.view_angle.clamp(1e-6, 179.999)
    } else {
        45.0
    };
    let tan_v = (angle.to_radians() * 0.5).tan();
    let half = tan_v.atan().min((tan_v * aspect).atan());
    let distance = 1.05 * radius / half.sin();
    let look = centre + p.origin;
    let eye = look + n * distance;
    (eye.is_finite() && look.is_finite() && eye != look).then_some(CameraSpec {
        eye,
        look,
        ..*camera
    })
}

impl Prepared {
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

/// The most CSG plan entries (nodes reached by top-level booleans, counted per boolean).
const MAX_PLAN_ENTRIES: usize = 1 << 22;

/// The nodes a boolean reaches, ascending, with operand positions. Iterative (an explicit
/// stack), so a deep chain of booleans cannot overflow the call stack; `seen` is scratch of
/// the nodes' length, left all `false` on return. Stops once more than `budget` nodes are
/// reached.
fn csg_plan(scene: &ir::Scene, root: usize, seen: &mut [bool], budget: usize) -> CsgPlan {
    let mut stack = vec![root];
    let mut reached = Vec::new();
    while let Some(n) = stack.pop() {
        // Over budget: stop early (the caller drops the plan), so the work stays bounded.
        if reached.len() > budget {
            break;
        }
        if n >= seen.len() || seen[n] {
            continue;
        }
        seen[n] = true;
        reached.push(n as u32);
        if let Some(ir::Node::Boolean { left, right, .. }) = scene.nodes.get(n) {
            stack.push(left.index());
            stack.push(right.index());
        }
    }
    reached.sort_unstable();
    for &n in &reached {
        seen[n as usize] = false;
    }
    let pos = |n: usize| reached.binary_search(&(n as u32)).unwrap_or(0) as u32;
    let operands = reached
        .iter()
        .map(|&n| match scene.nodes.get(n as usize) {
            Some(ir::Node::Boolean { left, right, .. }) => (pos(left.index()), pos(right.index())),
            _ => (0, 0),
        })
        .collect();
    CsgPlan {
        order: reached,
        operands,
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
            }
        }
    }

    fn prepared(b: &SceneBuilder) -> Prepared {
        let scene = b.build();
        let valid = ir::Validated::new(&scene).expect("a valid scene");
        prepare(valid, &CameraSpec::of(&scene), &mut Vec::new())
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
