//! Triangle meshes: `.3vn` meshes, the built-in polyhedra and the Newell teapot.
//!
//! Invariants of a [`TriMesh`]:
//! - every triangle has non-zero area and finite vertices, and indexes `positions` in range;
//! - triangles keep the winding of their source polygon (counter-clockwise seen from outside),
//!   so [`SurfaceHit::entering`] is "the ray runs against the winding normal";
//! - the ray/triangle test is watertight ([`watertight`]): a ray through a shared edge or
//!   vertex of a closed mesh crosses it exactly once per passage, so CSG parity never breaks;
//! - meshes above [`BVH_THRESHOLD`] triangles are searched through an obvhs CWBVH over
//!   triangle boxes padded for its f32 arithmetic; the triangle test itself is f64. The BVH
//!   lives in a normalised frame (mesh centred, largest extent 1), so f32 keeps the mesh's
//!   relative precision at any object-space scale, and every BVH ray starts [`BACK_OFF`]
//!   before the mesh box: obvhs 0.4's CWBVH ignores `ray.tmin` and culls every node the ray
//!   leaves before t = 1e-4 (an absolute constant), which would drop hits next to the origin.
//!
//! (u, v) for image textures: the teapot carries per-patch Bézier parameters (each of its 32
//! patches maps the whole image, as GLUT's texture-coordinate evaluator does: u along a
//! patch's control-net rows, v down its columns); every other mesh
//! uses a spherical projection of the hit point about the centre of its bounding box, with z
//! as the polar axis: u = atan2(y, x)/2π wrapped to [0, 1), v = 0.5 + asin(z/r)/π (v = 0 at the
//! bottom, v = 1 at the top).

mod polyhedra;
pub mod teapot;
mod teapot_data;
#[cfg(test)]
mod tests;
mod watertight;

use crate::geometry::hit::SurfaceHit;
use glam::{DVec2, DVec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use std::sync::{Arc, OnceLock};
use watertight::RayFrame;

/// Meshes with more triangles than this get a BVH; smaller ones are tested one by one.
pub const BVH_THRESHOLD: usize = 16;

/// How far before the (padded) mesh box a BVH ray starts, in the normalised frame.
const BACK_OFF: f64 = 0.01;

/// Growth of every triangle box in the normalised frame: f32 keeps about 7 digits, so this
/// covers the rounding of the boxes, of the ray origin and of the slab tests with a margin.
const PAD: f64 = 1e-5;

/// A triangle mesh in object space.
#[derive(Clone, Debug)]
pub struct TriMesh {
    positions: Vec<DVec3>,
    tris: Vec<Tri>,
    bounds: [DVec3; 2],
    accel: Option<Accel>,
}

#[derive(Clone, Debug)]
struct Tri {
    v: [u32; 3],
    /// Unit winding normal `(b - a) × (c - a)`.
    geo: DVec3,
    /// Per-vertex shading normals (smooth faces only).
    normals: Option<[DVec3; 3]>,
    /// Per-vertex (u, v), when the mesh has its own parametrisation (the teapot).
    uvs: Option<[DVec2; 3]>,
}

#[derive(Clone, Debug)]
struct Accel {
    bvh: CwBvh,
    /// The normalised frame: q = (p - centre) · scale.
    centre: DVec3,
    scale: f64,
}

/// A triangle as the builders hand it over: vertex indices and optional vertex normals.
pub(crate) struct RawTri {
    pub v: [u32; 3],
    pub normals: Option<[DVec3; 3]>,
    pub uvs: Option<[DVec2; 3]>,
}

impl TriMesh {
    /// Converts a `.3vn` mesh from the IR. Faces are convex polygons (counter-clockwise seen
    /// from outside) split into a fan from their first vertex. A face whose normal indices
    /// are not all equal is smooth (normals interpolated barycentrically); otherwise it is
    /// flat and uses its geometric normal. Zero-area triangles are dropped; a face with fewer
    /// than three vertices or an index out of range is skipped (the IR validator reports
    /// those; this never panics). A zero or non-finite interpolated normal falls back to the
    /// geometric one.
    pub fn from_ir(mesh: &sdlc_ir::Mesh) -> TriMesh {
        let positions: Vec<DVec3> = mesh
            .vertices
            .iter()
            .map(|v| DVec3::from_array(*v))
            .collect();
        let normals: Vec<DVec3> = mesh.normals.iter().map(|n| DVec3::from_array(*n)).collect();
        let mut tris = Vec::new();
        for face in &mesh.faces {
            let vs = &face.vertices;
            if vs.len() < 3 || vs.iter().any(|&i| i as usize >= positions.len()) {
                continue;
            }
            let smooth = face.normals.len() == vs.len()
                && face.normals.iter().all(|&i| (i as usize) < normals.len())
                && face
                    .normals
                    .iter()
                    .any(|&i| Some(&i) != face.normals.first());
            let normal_at = |k: usize| {
                face.normals
                    .get(k)
                    .and_then(|&i| normals.get(i as usize))
                    .copied()
                    .unwrap_or(DVec3::ZERO)
            };
            for k in 1..vs.len() - 1 {
                tris.push(RawTri {
                    v: [vs[0], vs[k], vs[k + 1]],
                    normals: smooth.then(|| [normal_at(0), normal_at(k), normal_at(k + 1)]),
                    uvs: None,
                });
            }
        }
        TriMesh::build(positions, tris)
    }

    /// Assembles a mesh: drops degenerate triangles, computes bounds, builds the BVH.
    pub(crate) fn build(positions: Vec<DVec3>, raw: Vec<RawTri>) -> TriMesh {
        let mut tris = Vec::with_capacity(raw.len());
        for t in raw {
            let Some([a, b, c]) = fetch(&positions, t.v) else {
                continue;
            };
            let cr = (b - a).cross(c - a);
            let len = cr.length();
            if !(len > 0.0 && len.is_finite() && a.is_finite() && b.is_finite() && c.is_finite()) {
                continue;
            }
            tris.push(Tri {
                v: t.v,
                geo: cr / len,
                normals: t.normals,
                uvs: t.uvs,
            });
        }
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        for t in &tris {
            for &i in &t.v {
                let p = positions[i as usize];
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        if tris.is_empty() {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        let mut mesh = TriMesh {
            positions,
            tris,
            bounds: [lo, hi],
            accel: None,
        };
        if mesh.tris.len() > BVH_THRESHOLD {
            mesh.accel = Some(mesh.build_accel());
        }
        mesh
    }

    fn build_accel(&self) -> Accel {
        let [lo, hi] = self.bounds;
        let centre = (lo + hi) * 0.5;
        // Non-degenerate triangles exist, so the extent is positive.
        let scale = 1.0 / (hi - lo).max_element();
        let boxes: Vec<Aabb> = self
            .tris
            .iter()
            .map(|t| {
                let [a, b, c] = self.corners(t).map(|p| (p - centre) * scale);
                let tlo = a.min(b).min(c) - DVec3::splat(PAD);
                let thi = a.max(b).max(c) + DVec3::splat(PAD);
                Aabb::new(down(tlo), up(thi))
            })
            .collect();
        let bvh = crate::accel::bvh_build::build_cwbvh(&boxes);
        Accel { bvh, centre, scale }
    }

    /// The object-space bounding box `[min, max]` (all zero for an empty mesh).
    pub fn bounds(&self) -> [DVec3; 2] {
        self.bounds
    }

    /// The number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// Bytes the mesh occupies: the struct, its vertex and triangle arrays and its BVH (nodes
    /// and index arrays), each by capacity. For measurement (the tessellation study).
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let accel = self.accel.as_ref().map_or(0, |a| {
            a.bvh.nodes.capacity() * size_of::<obvhs::cwbvh::node::CwBvhNode>()
                + a.bvh.primitive_indices.capacity() * size_of::<u32>()
                + a.bvh
                    .exact_node_aabbs
                    .as_ref()
                    .map_or(0, |v| v.capacity() * size_of::<Aabb>())
        });
        size_of::<TriMesh>()
            + self.positions.capacity() * size_of::<DVec3>()
            + self.tris.capacity() * size_of::<Tri>()
            + accel
    }

    /// The closest crossing with `tmin < t < tmax` of the ray `o + t·d` (`d` need not be unit).
    pub fn intersect(&self, o: DVec3, d: DVec3, tmin: f64, tmax: f64) -> Option<SurfaceHit> {
        let frame = RayFrame::new(o, d)?;
        let (t0, t1) = self.clip(o, d, tmin, tmax)?;
        let mut best: Option<(usize, watertight::TriHit)> = None;
        let mut limit = tmax;
        match &self.accel {
            None => {
                for (i, t) in self.tris.iter().enumerate() {
                    let [a, b, c] = self.corners(t);
                    if let Some(h) = watertight::intersect(&frame, a, b, c, tmin, limit) {
                        limit = h.t;
                        best = Some((i, h));
                    }
                }
            }
            Some(acc) => {
                let (ray, tb) = acc.ray(o, d, t0, t1)?;
                let mut hit = RayHit::none();
                acc.bvh.ray_traverse(ray, &mut hit, |_, slot| {
                    let Some(&i) = acc.bvh.primitive_indices.get(slot) else {
                        return f32::INFINITY;
                    };
                    let Some(t) = self.tris.get(i as usize) else {
                        return f32::INFINITY;
                    };
                    let [a, b, c] = self.corners(t);
                    match watertight::intersect(&frame, a, b, c, tmin, limit) {
                        Some(h) => {
                            limit = h.t;
                            best = Some((i as usize, h));
                            // Report a slightly larger distance so the traversal never culls
                            // a node that may hold a closer hit; the f64 `limit` decides.
                            up1((tb(h.t) + PAD) as f32)
                        }
                        None => f32::INFINITY,
                    }
                });
            }
        }
        best.map(|(i, h)| self.surface_hit(i, o, d, h))
    }

    /// Every crossing with `tmin < t < tmax`, appended to `out` sorted by `t`.
    pub fn intersect_all(
        &self,
        o: DVec3,
        d: DVec3,
        tmin: f64,
        tmax: f64,
        out: &mut Vec<SurfaceHit>,
    ) {
        let Some(frame) = RayFrame::new(o, d) else {
            return;
        };
        let Some((t0, t1)) = self.clip(o, d, tmin, tmax) else {
            return;
        };
        let start = out.len();
        match &self.accel {
            None => {
                for (i, t) in self.tris.iter().enumerate() {
                    let [a, b, c] = self.corners(t);
                    if let Some(h) = watertight::intersect(&frame, a, b, c, tmin, tmax) {
                        out.push(self.surface_hit(i, o, d, h));
                    }
                }
            }
            Some(acc) => {
                let Some((ray, _)) = acc.ray(o, d, t0, t1) else {
                    return;
                };
                acc.bvh.ray_traverse_anyhit(ray, |_, slot| {
                    let Some(&i) = acc.bvh.primitive_indices.get(slot) else {
                        return;
                    };
                    let Some(t) = self.tris.get(i as usize) else {
                        return;
                    };
                    let [a, b, c] = self.corners(t);
                    if let Some(h) = watertight::intersect(&frame, a, b, c, tmin, tmax) {
                        out.push(self.surface_hit(i as usize, o, d, h));
                    }
                });
            }
        }
        if let Some(tail) = out.get_mut(start..) {
            tail.sort_by(|a, b| a.t.total_cmp(&b.t));
        }
    }

    /// The part `(t0, t1)` of `[tmin, tmax]` inside the (padded) bounding box, if any.
    fn clip(&self, o: DVec3, d: DVec3, tmin: f64, tmax: f64) -> Option<(f64, f64)> {
        if self.tris.is_empty() {
            return None;
        }
        let [lo, hi] = self.bounds;
        let pad = self.accel.as_ref().map_or(0.0, |a| PAD / a.scale);
        let slack = 1e-9 * (hi - lo).max_element() + pad;
        let lo = lo - DVec3::splat(slack);
        let hi = hi + DVec3::splat(slack);
        let inv = d.recip();
        let a = (lo - o) * inv;
        let b = (hi - o) * inv;
        // f64::min/max ignore a NaN (0·∞ when the origin lies on a slab plane of a parallel
        // ray), which then leaves the interval unchanged.
        let mut t0 = tmin;
        let mut t1 = tmax;
        for k in 0..3 {
            t0 = t0.max(a[k].min(b[k]));
            t1 = t1.min(a[k].max(b[k]));
        }
        (t0 <= t1).then_some((t0, t1))
    }

    fn corners(&self, t: &Tri) -> [DVec3; 3] {
        // Indices are checked in `build`.
        t.v.map(|i| self.positions.get(i as usize).copied().unwrap_or_default())
    }

    fn surface_hit(&self, i: usize, o: DVec3, d: DVec3, h: watertight::TriHit) -> SurfaceHit {
        let Some(t) = self.tris.get(i) else {
            return SurfaceHit {
                t: h.t,
                normal: DVec3::Z,
                geometric: DVec3::Z,
                entering: h.entering,
                uv: DVec2::ZERO,
            };
        };
        let [w0, w1, w2] = h.bary;
        let normal = match t.normals {
            Some([n0, n1, n2]) => {
                let n = n0 * w0 + n1 * w1 + n2 * w2;
                let len = n.length();
                if len > 0.0 && len.is_finite() {
                    n / len
                } else {
                    t.geo
                }
            }
            None => t.geo,
        };
        let uv = match t.uvs {
            Some([a, b, c]) => (a * w0 + b * w1 + c * w2).clamp(DVec2::ZERO, DVec2::ONE),
            None => {
                let [lo, hi] = self.bounds;
                spherical_uv(o + d * h.t - (lo + hi) * 0.5)
            }
        };
        SurfaceHit {
            t: h.t,
            normal,
            geometric: t.geo,
            entering: h.entering,
            uv,
        }
    }
}

/// (u, v) of direction `r` seen from the centre, z the polar axis; both in [0, 1].
pub fn spherical_uv(r: DVec3) -> DVec2 {
    let len = r.length();
    if !(len > 0.0) || !len.is_finite() {
        return DVec2::new(0.0, 0.5);
    }
    let mut u = r.y.atan2(r.x) / std::f64::consts::TAU;
    if u < 0.0 {
        u += 1.0;
    }
    let v = 0.5 + (r.z / len).clamp(-1.0, 1.0).asin() / std::f64::consts::PI;
    DVec2::new(u.clamp(0.0, 1.0), v)
}

fn fetch(positions: &[DVec3], v: [u32; 3]) -> Option<[DVec3; 3]> {
    Some([
        *positions.get(v[0] as usize)?,
        *positions.get(v[1] as usize)?,
        *positions.get(v[2] as usize)?,
    ])
}

impl Accel {
    /// The f32 BVH ray for the part `[t0, t1]` of `o + t·d`, in the normalised frame with a
    /// unit direction, starting [`BACK_OFF`] early; and the map from object-space `t` to the
    /// BVH ray's parameter.
    fn ray(&self, o: DVec3, d: DVec3, t0: f64, t1: f64) -> Option<(Ray, impl Fn(f64) -> f64)> {
        let len = d.length() * self.scale;
        if !(len > 0.0) || !len.is_finite() {
            return None;
        }
        let dir = d * self.scale / len;
        let origin = (o + d * t0 - self.centre) * self.scale - dir * BACK_OFF;
        let far = up1(((t1 - t0) * len + BACK_OFF + PAD) as f32);
        // Finite in f32 too: an origin beyond f32's range (from a part of the ray far outside
        // the mesh box) would become infinite, which obvhs asserts against (found by the
        // `ir_render` fuzzer).
        let origin32 = origin.as_vec3a();
        if !origin32.is_finite() || !dir.is_finite() || far.is_nan() {
            return None;
        }
        // `+ 0.0` turns -0.0 into +0.0: obvhs 0.4's CWBVH takes the ray octant from `x < 0.0`
        // (false for -0.0) but the inverse direction from the sign bit (-∞), and the mismatch
        // makes it skip the children the ray goes through.
        let ray = Ray::new(
            origin32,
            dir.as_vec3a() + Vec3A::ZERO,
            0.0,
            if far.is_finite() { far } else { f32::MAX },
        );
        Some((ray, move |t: f64| (t - t0) * len + BACK_OFF))
    }
}

/// `x` grown by a few f32 ulps (conservative rounding for ray bounds).
fn up1(x: f32) -> f32 {
    x + x.abs() * 4.0 * f32::EPSILON
}

fn down(v: DVec3) -> Vec3A {
    let f = v.as_vec3a();
    f - f.abs() * (2.0 * f32::EPSILON)
}

fn up(v: DVec3) -> Vec3A {
    let f = v.as_vec3a();
    f + f.abs() * (2.0 * f32::EPSILON)
}

/// The built-in mesh of a shape word: the polyhedra and the teapot (built once, shared).
/// `None` for the shapes that are not meshes (and for `mesh`, whose data is in the IR).
pub fn builtin(shape: &sdlc_ir::Shape) -> Option<Arc<TriMesh>> {
    use polyhedra::Kind;
    use sdlc_ir::Shape as S;
    type Cell = OnceLock<Arc<TriMesh>>;
    // Each arm owns its cache cell: a new shape is a compile error here, not a missed slot.
    let (cell, build): (&'static Cell, fn() -> TriMesh) = match shape {
        S::Tetrahedron => {
            static C: Cell = OnceLock::new();
            (&C, || polyhedron(Kind::Tetrahedron))
        }
        S::Octahedron => {
            static C: Cell = OnceLock::new();
            (&C, || polyhedron(Kind::Octahedron))
        }
        S::Dodecahedron => {
            static C: Cell = OnceLock::new();
            (&C, || polyhedron(Kind::Dodecahedron))
        }
        S::Icosahedron => {
            static C: Cell = OnceLock::new();
            (&C, || polyhedron(Kind::Icosahedron))
        }
        S::Buckyball => {
            static C: Cell = OnceLock::new();
            (&C, || polyhedron(Kind::Buckyball))
        }
        S::Diamond => {
            static C: Cell = OnceLock::new();
            (&C, || polyhedron(Kind::Diamond))
        }
        S::Teapot => {
            static C: Cell = OnceLock::new();
            (&C, teapot::mesh)
        }
        S::Sphere
        | S::Cube
        | S::Cylinder
        | S::TaperedCylinder(_)
        | S::Cone
        | S::Torus
        | S::Plane
        | S::Square
        | S::Mesh(_) => return None,
    };
    Some(Arc::clone(cell.get_or_init(|| Arc::new(build()))))
}

/// A flat-shaded convex polyhedron from its vertex set.
fn polyhedron(kind: polyhedra::Kind) -> TriMesh {
    let points = polyhedra::vertices(kind);
    let faces = polyhedra::hull(&points);
    let mut tris = Vec::new();
    for f in &faces {
        for k in 1..f.len().saturating_sub(1) {
            tris.push(RawTri {
                v: [f[0], f[k], f[k + 1]],
                normals: None,
                uvs: None,
            });
        }
    }
    TriMesh::build(points, tris)
}
