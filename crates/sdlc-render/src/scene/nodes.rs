//! The IR's nodes prepared, in the render frame: each primitive with its inverse transform,
//! normal matrix and world bounds (and, for spheres and planes, the world-space shape the hot
//! path tests), each boolean with bounds from its operands' (union the hull, intersection
//! the overlap, difference the left operand's); a node that cannot be rendered (singular
//! transform, missing mesh) is empty, with its warning (SDL4005).

use crate::geometry::mesh_adapter;
use crate::geometry::shapes::Analytic;
use crate::scene::bounds::{Aabb64, transform_box};
use crate::scene::prepare::{PNode, PShape, Prim};
use crate::scene::transform::{affine_pair, similarity_scale};
use glam::DVec3;
use sdlc_diag::{Diagnostic, registry};
use sdlc_ir as ir;
use sdlc_span::{FileId, Span};

/// Where node `node` is in the SDL source (the IR's origins), or an empty span.
pub(crate) fn node_span(scene: &ir::Scene, node: usize) -> Span {
    scene
        .origins
        .nodes
        .get(node)
        .and_then(|o| Span::checked(FileId(0), o.span[0], o.span[1]))
        .unwrap_or_default()
}

/// Scenes with at least this many nodes prepare their analytic primitives in parallel (on
/// the workers of a rayon pool, when preparation runs on one); with as many objects, their
/// records are made while the BVH is built.
pub(crate) const PARALLEL_NODES: usize = 1024;

/// Every node of the IR prepared in the frame of `origin`, and its world bounds (both
/// parallel to the IR's nodes). A node that cannot be rendered is [`PNode::Empty`] with
/// empty bounds.
///
/// The analytic primitives (most of a big scene) need nothing but their own transform, so a
/// big scene prepares them in parallel first, straight into the two lists (every other node
/// empty for now); then, in the IR's order, meshes (through the mesh cache) and booleans
/// (from earlier nodes' bounds) are prepared, and so again is an analytic primitive that came
/// out empty, for its warning: the result and the diagnostics' order are the same either way.
pub(crate) fn prepare_nodes(
    scene: &ir::Scene,
    origin: DVec3,
    diags: &mut Vec<Diagnostic>,
) -> (Vec<PNode>, Vec<Aabb64>) {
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
            Some(t) => prepare_primitive(scene, i, || Some(pshape), t, material.raw(), origin),
            None => Prepped::Skip(None),
        })
    };
    let parallel = rayon::current_thread_index().is_some() && scene.nodes.len() >= PARALLEL_NODES;
    let mut nodes: Vec<PNode> = Vec::with_capacity(scene.nodes.len());
    let mut node_bounds: Vec<Aabb64> = Vec::with_capacity(scene.nodes.len());
    if parallel {
        use rayon::prelude::*;
        scene
            .nodes
            .par_iter()
            .enumerate()
            .with_min_len(256)
            .map(|n| match analytic(n) {
                Some(Prepped::Node(node, bounds)) => (node, bounds),
                _ => (PNode::Empty, Aabb64::EMPTY),
            })
            .unzip_into_vecs(&mut nodes, &mut node_bounds);
    }
    let mut meshes = mesh_adapter::MeshCache::new(scene);
    for (i, node) in scene.nodes.iter().enumerate() {
        if parallel && !matches!(nodes.get(i), Some(PNode::Empty)) {
            continue;
        }
        let prepped = match (analytic((i, node)), node) {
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
                    scene,
                    i,
                    || meshes.get(shape).map(PShape::Mesh),
                    t,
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
        match (nodes.get_mut(i), node_bounds.get_mut(i)) {
            (Some(n), Some(b)) => (*n, *b) = (node, bounds),
            _ => {
                nodes.push(node);
                node_bounds.push(bounds);
            }
        }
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

/// Primitive node `i` of the shape `pshape` gives and its world bounds; not rendered for a
/// singular transform (with a warning, and then `pshape` is not called) or a shape that is
/// not there (a missing mesh).
fn prepare_primitive(
    scene: &ir::Scene,
    i: usize,
    pshape: impl FnOnce() -> Option<PShape>,
    t: &ir::Transform,
    material: u32,
    origin: DVec3,
) -> Prepped {
    let Some((fwd, inv)) = affine_pair(t, origin) else {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::prepare::{CameraSpec, prepare};
    use crate::testkit::{SceneBuilder, translate};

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
}
