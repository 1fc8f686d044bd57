//! `sdlc-accuracy tessellation`: analytic shapes against tessellated ones (issue 5, item 3).
//!
//! For the sphere, the torus and the teapot, renders the shape analytically (sphere, torus)
//! or at its finest affordable tessellation (teapot: it has no analytic intersector, the
//! built-in one is itself a tessellation) and as meshes of about 10², 10³, …, 10⁶ triangles,
//! all with the same camera rays (same spp, same seed), and measures for each mesh its
//! geometric error, the image error against the reference render, the trace time and the
//! bytes of the renderer's mesh and BVH. Writes `docs/tessellation.md` (the full table),
//! `docs/tessellation.png` (the log–log plot) and a short delimited section of
//! `docs/accuracy.md` ([`BEGIN`]…[`END`]), which `time-vs-error` keeps when it rewrites that
//! file.
//!
//! The mesh generators are UV grids with every vertex on the true surface and the exact
//! surface normal at each vertex. Their geometric error is the largest distance from a point
//! of the mesh to the true surface, measured on one column of the grid: a rotation by one
//! column about z maps both the mesh and the surface onto themselves, so every column has the
//! same error. For the sphere it is exact (every triangle is inside the ball, so a point `x`
//! of it is `1 - |x|` from the sphere, largest at the point of the triangle closest to the
//! centre); for the torus it is the maximum over a dense barycentric grid of each triangle,
//! refined by a pattern search to about 1e-12 of the tube radius.

use crate::harness::{frame_of, timed_render};
use crate::metrics::{self, Errors, Frame};
use crate::plot::{self, LegendAt, Marker, Series};
use sdlc_ir as ir;
use sdlc_render::RenderOptions;
use sdlc_render::geometry::{TriMesh, teapot};
use sdlc_render::shapes::TORUS_TUBE;
use sdlc_render::testkit::SceneBuilder;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Ring radius of the renderer's generic torus (about the z axis, tube [`TORUS_TUBE`]).
pub const TORUS_RING: f64 = 1.0;

/// The first line of the section this command owns in `accuracy.md`.
pub const BEGIN: &str = "<!-- BEGIN tessellation: written by `sdlc-accuracy tessellation`, \
kept as is by `time-vs-error` -->";
/// The last line of that section.
pub const END: &str = "<!-- END tessellation -->";

/// What to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Where `tessellation.md`, `tessellation.png` and `accuracy.md` are.
    pub out_dir: PathBuf,
    pub width: u32,
    pub height: u32,
    /// Samples per pixel of every render (stratified jitter, the same seed for all).
    pub spp: u32,
    /// Each time is the minimum over this many runs.
    pub runs: u32,
    pub threads: usize,
    pub seed: u64,
    /// Latitude bands of the UV spheres (each has twice as many longitude segments).
    pub sphere_bands: Vec<usize>,
    /// Tube segments of the UV tori (each has five times as many around the ring).
    pub torus_tube_segments: Vec<usize>,
    /// Error bounds of the teapots, relative to the teapot's size ([`teapot::tolerance`] is
    /// 1e-3 of it).
    pub teapot_relative_bounds: Vec<f64>,
    /// The command line that regenerates the report.
    pub command: String,
    /// Where to write every render as a PNG (for looking at them), if anywhere.
    pub images: Option<PathBuf>,
}

impl Config {
    /// The defaults: about 100, 1k, 10k, 100k and 1M triangles a shape.
    pub fn new(out_dir: PathBuf) -> Config {
        Config {
            out_dir,
            width: 320,
            height: 240,
            spp: 4,
            runs: 3,
            threads: 2,
            seed: 1,
            sphere_bands: vec![5, 16, 50, 158, 500],
            torus_tube_segments: vec![3, 10, 32, 100, 316],
            teapot_relative_bounds: vec![1e-1, 1e-2, 1e-3, 1e-4, 2e-5],
            command: "cargo run --release -p sdlc-accuracy -- tessellation".into(),
            images: None,
        }
    }
}

// ---------------------------------------------------------------------------------------
// Small vector helpers (the crate does not depend on glam).

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn mul(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn length(a: V) -> f64 {
    dot(a, a).sqrt()
}
fn normalize(a: V) -> V {
    let l = length(a);
    if l > 0.0 { mul(a, 1.0 / l) } else { a }
}

// ---------------------------------------------------------------------------------------
// Mesh generators.

/// A true surface the generators sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    /// The unit sphere (the renderer's generic sphere).
    Sphere,
    /// The renderer's generic torus: ring [`TORUS_RING`] about z, tube [`TORUS_TUBE`].
    Torus,
}

impl Surface {
    /// Distance from `p` to the surface.
    pub fn distance(self, p: V) -> f64 {
        match self {
            Surface::Sphere => (length(p) - 1.0).abs(),
            Surface::Torus => {
                let rho = p[0].hypot(p[1]);
                ((rho - TORUS_RING).hypot(p[2]) - TORUS_TUBE).abs()
            }
        }
    }

    /// Largest extent of the bounding box (what relative errors are relative to).
    pub fn size(self) -> f64 {
        match self {
            Surface::Sphere => 2.0,
            Surface::Torus => 2.0 * (TORUS_RING + TORUS_TUBE),
        }
    }
}

/// A UV-grid mesh and what its error measurement needs.
#[derive(Clone, Debug, PartialEq)]
pub struct UvMesh {
    pub surface: Surface,
    pub mesh: ir::Mesh,
    /// The first `column_faces` faces are one column of the grid; rotating it about z by
    /// 2πk/segments gives the others, exactly as it maps the surface onto itself.
    pub column_faces: usize,
}

/// A UV sphere: `bands` latitude bands between the poles on ±z (`bands ≥ 2`), `segments`
/// longitude segments (`≥ 3`); every vertex on the unit sphere with its exact normal, a fan of
/// triangles at each pole and two triangles per other cell, counter-clockwise seen from
/// outside, `2·segments·(bands - 1)` triangles, closed (no seam: the last column reuses the
/// first one's vertices). Faces are in column order.
pub fn uv_sphere(bands: usize, segments: usize) -> Option<UvMesh> {
    if bands < 2 || segments < 3 {
        return None;
    }
    let mut vertices = vec![[0.0, 0.0, 1.0]];
    for j in 1..bands {
        let theta = std::f64::consts::PI * j as f64 / bands as f64;
        let (st, ct) = theta.sin_cos();
        for i in 0..segments {
            let phi = std::f64::consts::TAU * i as f64 / segments as f64;
            let (sp, cp) = phi.sin_cos();
            vertices.push([st * cp, st * sp, ct]);
        }
    }
    vertices.push([0.0, 0.0, -1.0]);
    let south = u32::try_from(vertices.len() - 1).ok()?;
    let ring = |j: usize, i: usize| -> u32 { (1 + (j - 1) * segments + i % segments) as u32 };
    let mut faces = Vec::with_capacity(2 * segments * (bands - 1));
    let mut tri = |v: [u32; 3]| {
        faces.push(ir::Face {
            vertices: v.to_vec(),
            normals: v.to_vec(),
        });
    };
    for i in 0..segments {
        for j in 0..bands {
            // Cell between latitudes j and j + 1 (j = 0 at the north pole): a, d on the
            // upper ring, b, c on the lower, columns i and i + 1.
            if j == 0 {
                tri([0, ring(1, i), ring(1, i + 1)]);
            } else if j == bands - 1 {
                tri([ring(j, i), south, ring(j, i + 1)]);
            } else {
                let (a, b, c, d) = (
                    ring(j, i),
                    ring(j + 1, i),
                    ring(j + 1, i + 1),
                    ring(j, i + 1),
                );
                tri([a, b, c]);
                tri([a, c, d]);
            }
        }
    }
    Some(UvMesh {
        surface: Surface::Sphere,
        mesh: ir::Mesh {
            path: format!("uv sphere {segments}x{bands}"),
            normals: vertices.clone(),
            vertices,
            faces,
        },
        column_faces: 2 * (bands - 1),
    })
}

/// A UV torus (the renderer's generic one: ring [`TORUS_RING`] about z, tube
/// [`TORUS_TUBE`]): `segments` around the ring and `tube` around the tube (each `≥ 3`), every
/// vertex on the torus with its exact normal, two triangles per cell, counter-clockwise seen
/// from outside, `2·segments·tube` triangles, closed. Faces are in column order.
pub fn uv_torus(segments: usize, tube: usize) -> Option<UvMesh> {
    if segments < 3 || tube < 3 {
        return None;
    }
    let mut vertices = Vec::with_capacity(segments * tube);
    let mut normals = Vec::with_capacity(segments * tube);
    for i in 0..segments {
        let phi = std::f64::consts::TAU * i as f64 / segments as f64;
        let (sp, cp) = phi.sin_cos();
        for j in 0..tube {
            let theta = std::f64::consts::TAU * j as f64 / tube as f64;
            let (st, ct) = theta.sin_cos();
            let rho = TORUS_RING + TORUS_TUBE * ct;
            vertices.push([rho * cp, rho * sp, TORUS_TUBE * st]);
            normals.push([ct * cp, ct * sp, st]);
        }
    }
    let at = |i: usize, j: usize| -> u32 { ((i % segments) * tube + j % tube) as u32 };
    let mut faces = Vec::with_capacity(2 * segments * tube);
    for i in 0..segments {
        for j in 0..tube {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            for v in [[a, b, c], [a, c, d]] {
                faces.push(ir::Face {
                    vertices: v.to_vec(),
                    normals: v.to_vec(),
                });
            }
        }
    }
    Some(UvMesh {
        surface: Surface::Torus,
        mesh: ir::Mesh {
            path: format!("uv torus {segments}x{tube}"),
            vertices,
            normals,
            faces,
        },
        column_faces: 2 * tube,
    })
}

/// The closest point of triangle `abc` to `p` (Ericson, *Real-Time Collision Detection*
/// §5.1.5).
pub fn closest_on_triangle(p: V, a: V, b: V, c: V) -> V {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return add(a, mul(ab, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return add(a, mul(ac, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return add(b, mul(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = 1.0 / (va + vb + vc);
    add(a, add(mul(ab, vb * denom), mul(ac, vc * denom)))
}

/// The largest `f` over triangle `abc`: the maximum of a barycentric grid of `k` steps a side,
/// refined from the best grid point by a pattern search down to steps of 1e-12.
pub fn max_over_triangle(f: impl Fn(V) -> f64, a: V, b: V, c: V, k: usize) -> f64 {
    let k = k.max(1);
    let (ab, ac) = (sub(b, a), sub(c, a));
    let at = |u: f64, v: f64| add(a, add(mul(ab, u), mul(ac, v)));
    let (mut best, mut bu, mut bv) = (f64::NEG_INFINITY, 0.0, 0.0);
    for i in 0..=k {
        for j in 0..=k - i {
            let (u, v) = (i as f64 / k as f64, j as f64 / k as f64);
            let val = f(at(u, v));
            if val > best {
                (best, bu, bv) = (val, u, v);
            }
        }
    }
    let mut step = 1.0 / k as f64;
    let dirs = [
        (1.0, 0.0),
        (-1.0, 0.0),
        (0.0, 1.0),
        (0.0, -1.0),
        (1.0, -1.0),
        (-1.0, 1.0),
        (1.0, 1.0),
        (-1.0, -1.0),
    ];
    for _ in 0..400 {
        if step < 1e-12 {
            break;
        }
        let mut moved = false;
        for (du, dv) in dirs {
            let (u, v) = (bu + du * step, bv + dv * step);
            if u < 0.0 || v < 0.0 || u + v > 1.0 {
                continue;
            }
            let val = f(at(u, v));
            if val > best {
                (best, bu, bv, moved) = (val, u, v, true);
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    best
}

fn corners(mesh: &ir::Mesh, face: &ir::Face) -> Option<[V; 3]> {
    let v = |k: usize| {
        face.vertices
            .get(k)
            .and_then(|&i| mesh.vertices.get(i as usize))
            .copied()
    };
    Some([v(0)?, v(1)?, v(2)?])
}

/// The largest distance from a point of the mesh to its true surface (see the module docs):
/// exact for the sphere, dense sampling with refinement for the torus.
pub fn geometric_error(m: &UvMesh) -> f64 {
    let mut worst: f64 = 0.0;
    for face in m.mesh.faces.iter().take(m.column_faces) {
        let Some([a, b, c]) = corners(&m.mesh, face) else {
            continue;
        };
        let e = match m.surface {
            Surface::Sphere => 1.0 - length(closest_on_triangle([0.0; 3], a, b, c)),
            Surface::Torus => max_over_triangle(|p| Surface::Torus.distance(p), a, b, c, 24),
        };
        worst = worst.max(e);
    }
    worst
}

pub use sdlc_render::testkit::Rng;

/// The largest sampled distance |S(u, v) - L(u, v)| between the teapot's exact patches and
/// their linear interpolation on the tessellation grid of bound `tol` (what the bound bounds;
/// it is at least the distance from S(u, v) to the mesh): `samples` random (u, v) a patch.
/// `None` when `tol` is out of range.
pub fn teapot_sampled_deviation(tol: f64, samples: usize, rng: &mut Rng) -> Option<f64> {
    let res = teapot::resolutions_for(tol)?;
    let mut worst: f64 = 0.0;
    for (p, &(nu, nv)) in res.iter().enumerate() {
        let at = |u: f64, v: f64| teapot::surface_point(p, u.min(1.0), v.min(1.0));
        for _ in 0..samples {
            let (u, v) = (rng.next_f64(), rng.next_f64());
            let (fu, fv) = (u * nu as f64, v * nv as f64);
            let (i, j) = ((fu as usize).min(nu - 1), (fv as usize).min(nv - 1));
            let (s, t) = (fu - i as f64, fv - j as f64);
            let g =
                |di: usize, dj: usize| at((i + di) as f64 / nu as f64, (j + dj) as f64 / nv as f64);
            let (Some(p00), Some(p10), Some(p11), Some(p01), Some(x)) =
                (g(0, 0), g(1, 0), g(1, 1), g(0, 1), at(u, v))
            else {
                continue;
            };
            // Cell (i, j) is split along its (0,0)-(1,1) diagonal: (p00, p10, p11) where s ≥ t,
            // (p00, p11, p01) where t > s.
            let l = if s >= t {
                add(p00, add(mul(sub(p10, p00), s), mul(sub(p11, p10), t)))
            } else {
                add(p00, add(mul(sub(p01, p00), t), mul(sub(p11, p01), s)))
            };
            worst = worst.max(length(sub(x, l)));
        }
    }
    Some(worst)
}

/// The teapot's size: the bounds are relative to it ([`teapot::tolerance`] is 1e-3 of it).
pub fn teapot_size() -> f64 {
    teapot::tolerance() / 1e-3
}

// ---------------------------------------------------------------------------------------
// Scenes.

/// Camera and lights for one shape.
#[derive(Clone, Debug, PartialEq)]
struct View {
    eye: V,
    look: V,
    up: V,
    angle: f64,
}

/// A view of a bounding sphere (`centre`, `radius`) from direction `from` (towards the eye),
/// filling about 80 % of the image height.
fn view(centre: V, radius: f64, from: V, up: V) -> View {
    let angle: f64 = 36.0;
    let dist = 1.2 * radius / (angle.to_radians() / 2.0).sin();
    View {
        eye: add(centre, mul(normalize(from), dist)),
        look: centre,
        up,
        angle,
    }
}

fn material() -> ir::Material {
    ir::Material {
        ambient: [0.15, 0.08, 0.05],
        diffuse: [0.75, 0.38, 0.2],
        specular: [0.6, 0.6, 0.6],
        specular_exponent: 40.0,
        ..ir::Material::default()
    }
}

/// The object of a scene: a shape word or a mesh.
#[derive(Clone, Debug)]
enum Object {
    Shape(ir::Shape),
    Mesh(ir::Mesh),
}

/// The scene: one object, a key and a fill light placed relative to the camera.
fn scene(view: &View, object: Object) -> ir::Scene {
    let mut b = SceneBuilder::new();
    b.camera(view.eye, view.look, view.up, view.angle);
    let fwd = normalize(sub(view.look, view.eye));
    let right = normalize(cross(fwd, view.up));
    let upv = cross(right, fwd);
    let dist = length(sub(view.look, view.eye));
    let key = add(view.eye, mul(sub(mul(upv, 0.9), mul(right, 0.7)), dist));
    let fill = add(view.eye, mul(sub(mul(right, 1.0), mul(upv, 0.2)), dist));
    b.light(key, [0.85; 3]);
    b.light(fill, [0.3; 3]);
    b.material = material();
    let shape = match object {
        Object::Mesh(m) => {
            let idx = ir::Idx::next(&b.scene.meshes);
            b.scene.meshes.push(m);
            b.scene.needs.meshes = true;
            ir::Shape::Mesh(idx)
        }
        Object::Shape(s) => s,
    };
    b.shape(shape);
    b.build()
}

// ---------------------------------------------------------------------------------------
// Measurement.

/// What a row is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowKind {
    /// The analytic intersector (the reference image).
    Analytic,
    /// The finest mesh, the reference image of a shape without an analytic intersector.
    Reference,
    Mesh,
}

/// One measured setting.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub setting: String,
    pub kind: RowKind,
    /// Triangles the renderer keeps (degenerate ones dropped); 0 for an analytic shape.
    pub triangles: usize,
    /// Largest distance from the mesh to the true surface (object units; teapot: the sampled
    /// parametric deviation); 0 for an analytic shape.
    pub geometric: f64,
    /// The stated bound (teapot only).
    pub bound: Option<f64>,
    pub trace_s: f64,
    /// Time to prepare the scene, mostly the BVH build.
    pub prepare_s: f64,
    /// Bytes of the renderer's mesh and its BVH (0 for an analytic shape).
    pub memory: usize,
    /// Against the reference render (`None` for the reference itself).
    pub errors: Option<Errors>,
    /// On the Pareto front of (trace time, mean FLIP) among the shape's rows.
    pub pareto: bool,
}

/// Everything measured on one shape.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeReport {
    pub shape: &'static str,
    /// Largest extent of the shape's bounding box (teapot: of its control net).
    pub size: f64,
    /// The reference render against itself with another seed: the sampling noise at this
    /// spp, the scale below which tessellation error is hidden in anti-aliasing noise.
    pub noise: Option<Errors>,
    pub rows: Vec<Row>,
    pub notes: Vec<String>,
}

fn options(cfg: &Config, seed: u64) -> RenderOptions {
    RenderOptions {
        width: cfg.width,
        height: cfg.height,
        spp: cfg.spp,
        seed,
        threads: cfg.threads,
        ..RenderOptions::default()
    }
}

struct Rendered {
    frame: Frame,
    trace_s: f64,
    prepare_s: f64,
    rgb: Vec<u8>,
}

fn render(
    cfg: &Config,
    name: &str,
    scene: &ir::Scene,
    seed: u64,
    runs: u32,
) -> Result<Rendered, String> {
    let t = timed_render(scene, &options(cfg, seed), Path::new("."), runs)?;
    if let Some(dir) = &cfg.images {
        let file: String = name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        let img = &t.out.image;
        let path = dir.join(format!("{file}.png"));
        image::RgbImage::from_raw(img.width, img.height, img.rgb.clone())
            .ok_or("image buffer does not match its size")?
            .save(&path)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(Rendered {
        frame: frame_of(&t.out)?,
        trace_s: t.out.trace_seconds,
        prepare_s: t.out.prepare_seconds,
        rgb: t.out.image.rgb,
    })
}

/// Triangle count as a short label: `80`, `9.8k`, `998k`, `2.1M`.
pub fn short_count(n: usize) -> String {
    let x = n as f64;
    if n < 1000 {
        format!("{n}")
    } else if n < 10_000 {
        format!("{:.1}k", x / 1e3)
    } else if n < 1_000_000 {
        format!("{:.0}k", x / 1e3)
    } else {
        format!("{:.1}M", x / 1e6)
    }
}

/// A mesh to measure: its IR, renderer-side size and geometric error.
struct MeshCase {
    setting: String,
    mesh: ir::Mesh,
    geometric: f64,
    bound: Option<f64>,
}

fn measure_mesh(
    cfg: &Config,
    shape: &str,
    view: &View,
    case: MeshCase,
    kind: RowKind,
    reference: Option<&Frame>,
    runs: u32,
) -> Result<(Row, Rendered), String> {
    let tm = TriMesh::from_ir(&case.mesh);
    let (triangles, memory) = (tm.triangle_count(), tm.memory_bytes());
    drop(tm);
    eprintln!("  {} ({} triangles)", case.setting, triangles);
    let s = scene(view, Object::Mesh(case.mesh));
    let r = render(
        cfg,
        &format!("{shape} {}", case.setting),
        &s,
        cfg.seed,
        runs,
    )?;
    let errors = match reference {
        Some(f) => Some(metrics::compare(f, &r.frame).ok_or("image sizes differ")?),
        None => None,
    };
    Ok((
        Row {
            setting: case.setting,
            kind,
            triangles,
            geometric: case.geometric,
            bound: case.bound,
            trace_s: r.trace_s,
            prepare_s: r.prepare_s,
            memory,
            errors,
            pareto: false,
        },
        r,
    ))
}

/// The noise floor: the reference scene rendered with another seed, against the reference.
fn noise(
    cfg: &Config,
    shape: &str,
    scene: &ir::Scene,
    reference: &Frame,
) -> Result<Errors, String> {
    let r = render(
        cfg,
        &format!("{shape} reference other seed"),
        scene,
        cfg.seed ^ 0x5EED_F2EF,
        1,
    )?;
    metrics::compare(reference, &r.frame).ok_or_else(|| "image sizes differ".to_string())
}

fn analytic_shape(
    cfg: &Config,
    name: &'static str,
    surface: Surface,
    view: &View,
) -> Result<ShapeReport, String> {
    let shape = match surface {
        Surface::Sphere => ir::Shape::Sphere,
        Surface::Torus => ir::Shape::Torus,
    };
    let mut report = ShapeReport {
        shape: name,
        size: surface.size(),
        noise: None,
        rows: Vec::new(),
        notes: Vec::new(),
    };
    eprintln!("{name}: analytic");
    let s = scene(view, Object::Shape(shape));
    let reference = render(cfg, &format!("{name} analytic"), &s, cfg.seed, cfg.runs)?;
    report.noise = Some(noise(cfg, name, &s, &reference.frame)?);
    report.rows.push(Row {
        setting: "analytic".into(),
        kind: RowKind::Analytic,
        triangles: 0,
        geometric: 0.0,
        bound: None,
        trace_s: reference.trace_s,
        prepare_s: reference.prepare_s,
        memory: 0,
        errors: None,
        pareto: false,
    });
    let grids: Vec<(usize, usize)> = match surface {
        Surface::Sphere => cfg.sphere_bands.iter().map(|&b| (2 * b, b)).collect(),
        Surface::Torus => cfg
            .torus_tube_segments
            .iter()
            .map(|&t| (5 * t, t))
            .collect(),
    };
    for (seg, other) in grids {
        let uv = match surface {
            Surface::Sphere => uv_sphere(other, seg),
            Surface::Torus => uv_torus(seg, other),
        };
        let Some(uv) = uv else {
            report
                .notes
                .push(format!("grid {seg}×{other}: skipped, too coarse"));
            continue;
        };
        let geometric = geometric_error(&uv);
        let case = MeshCase {
            setting: format!("UV {seg}×{other}"),
            mesh: uv.mesh,
            geometric,
            bound: None,
        };
        let (row, _) = measure_mesh(
            cfg,
            name,
            view,
            case,
            RowKind::Mesh,
            Some(&reference.frame),
            cfg.runs,
        )?;
        report.rows.push(row);
    }
    Ok(report)
}

fn teapot_report(cfg: &Config) -> Result<ShapeReport, String> {
    let size = teapot_size();
    let mut report = ShapeReport {
        shape: "teapot",
        size,
        noise: None,
        rows: Vec::new(),
        notes: Vec::new(),
    };
    let mut rng = Rng(0x7EA_9075);
    let case = |rel: f64, rng: &mut Rng| -> Result<MeshCase, String> {
        // The built-in bound and the smallest one exactly, not up to rounding.
        let builtin = (rel * size - teapot::tolerance()).abs() <= 1e-12 * size;
        let tol = if builtin {
            teapot::tolerance()
        } else {
            (rel * size).max(teapot::MIN_TOLERANCE)
        };
        let mesh = teapot::ir_mesh(tol).ok_or_else(|| format!("bound {tol:e} out of range"))?;
        let geometric = teapot_sampled_deviation(tol, 2000, rng).unwrap_or(f64::NAN);
        Ok(MeshCase {
            setting: format!(
                "bound {:.0e}·size{}",
                tol / size,
                if builtin { " = built-in" } else { "" }
            ),
            mesh,
            geometric,
            bound: Some(tol),
        })
    };
    eprintln!("teapot: reference");
    let finest = case(teapot::MIN_TOLERANCE / size, &mut rng)?;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in &finest.mesh.vertices {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    let centre = mul(add(lo, hi), 0.5);
    let radius = 0.5 * length(sub(hi, lo));
    let v = view(centre, 0.7 * radius, [0.55, 0.45, 1.0], [0.0, 1.0, 0.0]);
    let ref_scene_mesh = finest.mesh.clone();
    let (row, reference) = measure_mesh(
        cfg,
        "teapot",
        &v,
        finest,
        RowKind::Reference,
        None,
        cfg.runs,
    )?;
    report.rows.push(row);
    report.noise = Some(noise(
        cfg,
        "teapot",
        &scene(&v, Object::Mesh(ref_scene_mesh)),
        &reference.frame,
    )?);
    report.notes.push(format!(
        "The teapot has no analytic intersector (the built-in `teapot` is itself the \
         tessellation to 1e-3 of its size), so its reference is its finest tessellation the \
         renderer accepts, to {:.3e} (1e-5 of its size, `teapot::MIN_TOLERANCE`).",
        teapot::MIN_TOLERANCE
    ));
    for &rel in &cfg.teapot_relative_bounds {
        let c = case(rel, &mut rng)?;
        let is_builtin = c.setting.ends_with("= built-in");
        let (row, r) = measure_mesh(
            cfg,
            "teapot",
            &v,
            c,
            RowKind::Mesh,
            Some(&reference.frame),
            cfg.runs,
        )?;
        report.rows.push(row);
        if is_builtin {
            // The built-in shape is the same tessellation (plus texture coordinates): same
            // image.
            let b = render(
                cfg,
                "teapot built-in",
                &scene(&v, Object::Shape(ir::Shape::Teapot)),
                cfg.seed,
                1,
            )?;
            let same = b.rgb == r.rgb;
            report.notes.push(if same {
                "The built-in `teapot` shape renders byte-identical to `ir_mesh(tolerance())` \
                 (the row marked \"= built-in\")."
                    .to_string()
            } else {
                let diff = b.rgb.iter().zip(&r.rgb).filter(|(x, y)| x != y).count();
                format!(
                    "The built-in `teapot` shape differs from `ir_mesh(tolerance())` in {diff} \
                     bytes of the image (expected none)."
                )
            });
        }
    }
    Ok(report)
}

/// Marks the rows on the Pareto front of (trace time, mean FLIP); the reference counts as
/// FLIP 0.
pub fn mark_pareto(rows: &mut [Row]) {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.trace_s, r.errors.map_or(0.0, |e| e.flip)))
        .collect();
    for (i, r) in rows.iter_mut().enumerate() {
        let (t, e) = pts[i];
        r.pareto = !pts
            .iter()
            .enumerate()
            .any(|(j, &(t2, e2))| j != i && t2 <= t && e2 <= e && (t2 < t || e2 < e));
    }
}

/// Runs every shape. A failure becomes a note, never a panic.
pub fn run(cfg: &Config) -> Vec<ShapeReport> {
    let mut out = Vec::new();
    let sphere_view = view([0.0; 3], 1.0, [0.9, -1.0, 0.55], [0.0, 0.0, 1.0]);
    // The torus seen from 45° above its plane fills the frame at about its ring radius.
    let torus_view = view([0.0; 3], TORUS_RING, [0.3, -1.0, 1.0], [0.0, 0.0, 1.0]);
    let jobs: [(&'static str, Option<(Surface, &View)>); 3] = [
        ("sphere", Some((Surface::Sphere, &sphere_view))),
        ("torus", Some((Surface::Torus, &torus_view))),
        ("teapot", None),
    ];
    for (name, job) in jobs {
        let r = match job {
            Some((surface, v)) => analytic_shape(cfg, name, surface, v),
            None => teapot_report(cfg),
        };
        match r {
            Ok(mut rep) => {
                mark_pareto(&mut rep.rows);
                out.push(rep);
            }
            Err(e) => {
                eprintln!("  {name}: {e}");
                out.push(ShapeReport {
                    shape: name,
                    size: f64::NAN,
                    noise: None,
                    rows: Vec::new(),
                    notes: vec![format!("failed: {e}")],
                });
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------------------
// The f32 audit.

/// Files of `src` (recursively) with `f32` in a line that is not a comment, with the count of
/// such lines, sorted by path relative to `src`.
pub fn f32_uses(src: &Path) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&p).unwrap_or_default();
                let n = text
                    .lines()
                    .map(str::trim_start)
                    .filter(|l| !l.starts_with("//"))
                    .filter(|l| {
                        l.split("//")
                            .next()
                            .is_some_and(|code| code.contains("f32"))
                    })
                    .count();
                if n > 0 {
                    let rel = p.strip_prefix(src).unwrap_or(&p).display().to_string();
                    out.push((rel, n));
                }
            }
        }
    }
    out.sort();
    out
}

/// Where f32 is expected: the two BVH seams (scene BVH, mesh BVH), the BVH builder (which
/// only chooses splits from the f32 boxes) and the mesh tests.
const F32_EXPECTED: [&str; 4] = [
    "accel.rs",
    "bvh_build.rs",
    "geometry/mod.rs",
    "geometry/tests.rs",
];

fn f32_section(render_src: &Path) -> String {
    let uses = f32_uses(render_src);
    let list = uses
        .iter()
        .map(|(f, n)| format!("`{f}` ({n} lines)"))
        .collect::<Vec<_>>()
        .join(", ");
    let unexpected: Vec<&str> = uses
        .iter()
        .map(|(f, _)| f.as_str())
        .filter(|f| !F32_EXPECTED.contains(f))
        .collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "**f32 against f64.** There is no f32 fast path in sdlc, so there is nothing f32 to put \
         on the Pareto front: every primitive test (sphere, cube, cylinders, torus quartic, the \
         watertight triangle test, CSG spans) and all shading is f64. The only f32 is obvhs's \
         BVH traversal, which obvhs 0.4 does only in f32 and which only ever over-approximates: \
         the scene BVH (`accel.rs`) rounds every box outwards to the next f32 (`down`/`up`) and \
         pads the far distance it hands the traversal; the mesh BVH (`geometry/mod.rs`) builds \
         its boxes in a frame normalised to the mesh box, grown by 1e-5 and rounded outwards, \
         and reports each hit's distance to the traversal rounded up, so a node is never culled \
         that could hold a closer hit; the BVH builder (`bvh_build.rs`) reads the f32 boxes \
         only to choose splits, and each node's box is the union of its children's; the f64 \
         test decides every hit. Non-comment lines \
         mentioning `f32` in `crates/sdlc-render/src`, found by this command when it ran: {}.",
        if list.is_empty() { "none".into() } else { list }
    );
    if !unexpected.is_empty() {
        let _ = writeln!(
            s,
            "\n**Warning:** f32 now also appears in {}: the statement above must be rechecked.",
            unexpected.join(", ")
        );
    }
    s
}

// ---------------------------------------------------------------------------------------
// Report.

fn fmt_e(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.is_finite() {
        format!("{v:.2e}")
    } else {
        "–".into()
    }
}

fn mib(bytes: usize) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

/// Whether `v` never rises along the rows (allowing `slack` relative).
fn falls(v: &[f64], slack: f64) -> bool {
    v.windows(2).all(|w| w[1] <= w[0] * (1.0 + slack))
}

fn rises(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] >= w[0])
}

/// Mesh rows in order of triangle count.
fn meshes(rep: &ShapeReport) -> Vec<&Row> {
    let mut m: Vec<&Row> = rep
        .rows
        .iter()
        .filter(|r| r.kind == RowKind::Mesh)
        .collect();
    m.sort_by_key(|r| r.triangles);
    m
}

/// One line per shape on what the numbers show.
fn verdicts(reports: &[ShapeReport], spp: u32) -> Vec<String> {
    let mut out = Vec::new();
    for rep in reports {
        let m = meshes(rep);
        if m.is_empty() {
            continue;
        }
        let geo: Vec<f64> = m.iter().map(|r| r.geometric).collect();
        let flip: Vec<f64> = m.iter().map(|r| r.errors.map_or(0.0, |e| e.flip)).collect();
        let mem: Vec<f64> = m.iter().map(|r| r.memory as f64).collect();
        let time: Vec<f64> = m.iter().map(|r| r.trace_s).collect();
        let reference = rep.rows.iter().find(|r| r.kind != RowKind::Mesh);
        let front: Vec<String> = m
            .iter()
            .filter(|r| r.pareto)
            .map(|r| {
                format!(
                    "{} (FLIP {:.5})",
                    short_count(r.triangles),
                    r.errors.map_or(0.0, |e| e.flip)
                )
            })
            .collect();
        let noise = rep.noise.map_or(f64::NAN, |e| e.flip);
        let hidden: Vec<String> = m
            .iter()
            .filter(|r| r.errors.is_some_and(|e| e.flip < noise))
            .map(|r| short_count(r.triangles))
            .collect();
        let refname = match reference.map(|r| r.kind) {
            Some(RowKind::Analytic) => "the analytic shape",
            _ => "the reference mesh",
        };
        let yes = |b: bool| if b { "yes" } else { "**no**" };
        out.push(format!(
            "**{}**: geometric error falls with the triangle count: {}; mean FLIP falls: {}; \
             memory grows: {}; trace time grows: {} ({:.3} s to {:.3} s from the coarsest to \
             the finest mesh). On the Pareto front of trace time and FLIP beside {refname} \
             ({} s): {}. Below the {}-spp sampling noise (FLIP {:.5}): {}.",
            rep.shape,
            yes(falls(&geo, 0.0)),
            yes(falls(&flip, 0.05)),
            yes(rises(&mem)),
            yes(rises(&time)),
            time.first().copied().unwrap_or(f64::NAN),
            time.last().copied().unwrap_or(f64::NAN),
            reference.map_or("–".into(), |r| format!("{:.3}", r.trace_s)),
            if front.is_empty() {
                "no mesh".into()
            } else {
                format!("meshes of {} triangles", front.join(", "))
            },
            spp,
            noise,
            if hidden.is_empty() {
                "no mesh".into()
            } else {
                format!("meshes of {} triangles", hidden.join(", "))
            },
        ));
    }
    out
}

fn table(md: &mut String, reports: &[ShapeReport]) {
    let _ = writeln!(
        md,
        "| shape | setting | triangles | geometric error | ÷ size | bound | trace s | prepare s | \
         memory MiB | RMSE | PSNR dB | mean FLIP | Pareto |"
    );
    let _ = writeln!(md, "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|:-:|");
    for rep in reports {
        for r in &rep.rows {
            let (rmse, psnr, flip) = match r.errors {
                Some(e) => (
                    format!("{:.5}", e.rmse),
                    if e.psnr.is_finite() {
                        format!("{:.2}", e.psnr)
                    } else {
                        "∞".into()
                    },
                    format!("{:.5}", e.flip),
                ),
                None => ("ref".into(), "ref".into(), "ref".into()),
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.2} | {rmse} | {psnr} | {flip} | {} |",
                rep.shape,
                r.setting,
                r.triangles,
                fmt_e(r.geometric),
                fmt_e(r.geometric / rep.size),
                r.bound.map_or("–".into(), fmt_e),
                r.trace_s,
                r.prepare_s,
                mib(r.memory),
                if r.pareto { "✓" } else { "" }
            );
        }
    }
}

/// The full report (`tessellation.md`).
pub fn markdown(cfg: &Config, reports: &[ShapeReport], machine: &str, render_src: &Path) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Analytic against tessellated shapes\n");
    let _ = writeln!(
        md,
        "Generated by `{}` (do not edit by hand; rerun it). {}×{} pixels, {} spp (stratified \
         jitter, the same seed, so the same camera rays, for every render of a shape), {} \
         thread(s), each time the minimum over {} run(s). {machine}\n",
        cfg.command,
        cfg.width,
        cfg.height,
        cfg.spp,
        cfg.threads,
        cfg.runs.max(1)
    );
    let _ = writeln!(
        md,
        "Each shape is one object (a diffuse and Phong-specular material, a key and a fill \
         light with shadows, no floor) rendered with its analytic intersector, and as meshes \
         with per-vertex exact normals (smooth shading). Image errors are against the analytic \
         render with the same camera rays, so they measure the tessellation only (sampling \
         noise cancels); the teapot, which has no analytic intersector, is measured against \
         its finest tessellation. *Geometric error* is the largest distance from the mesh to \
         the true surface in object units (sphere radius 1; torus ring 1, tube {TORUS_TUBE}; \
         teapot as GLUT's `glutSolidTeapot(1.0)`): exact for the UV sphere; for the UV torus \
         the maximum over one grid column (every column is a rotation of it) of a dense \
         barycentric grid of each triangle refined by a pattern search; for the teapot the \
         largest of 2000 random samples a patch of the distance between the exact Bézier patch \
         and its linear interpolation on the grid (what the *bound* guarantees). *÷ size* is \
         relative to the largest bounding-box extent (teapot: of its control net, as its \
         bound is). *Memory* is `TriMesh::memory_bytes()`: the renderer's vertices, triangles \
         (with their three vertex normals) and BVH, by capacity; the IR copy of the mesh and \
         per-render scratch are not counted, and an analytic shape takes none. *Prepare* is \
         the render's preparation, mostly the BVH build. *Pareto* marks the rows no other row \
         of the same shape beats in both trace time and mean FLIP (the reference counting as \
         FLIP 0). The UV sphere has twice as many longitude segments as latitude bands, the UV \
         torus five times as many segments around the ring as around the tube.\n"
    );
    table(&mut md, reports);
    let _ = writeln!(md);
    for rep in reports {
        if let Some(n) = rep.noise {
            let _ = writeln!(
                md,
                "- {}: sampling noise at {} spp (the reference rendered with another seed, \
                 against itself): RMSE {:.5}, PSNR {:.2} dB, mean FLIP {:.5}.",
                rep.shape, cfg.spp, n.rmse, n.psnr, n.flip
            );
        }
        for n in &rep.notes {
            let _ = writeln!(md, "- {}: {n}", rep.shape);
        }
    }
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "![tessellation: image error against trace time and memory, geometric error against \
         triangles, log–log](tessellation.png)\n"
    );
    let _ = writeln!(
        md,
        "Panels: mean FLIP against trace time (circles joined: meshes, labelled with their \
         triangle count; squares: the analytic shape, or the teapot's reference mesh, drawn at \
         the height of its own {}-spp sampling noise since its error against itself is 0); mean \
         FLIP against the mesh's memory; geometric error relative to the size against the \
         triangle count (teapot: crosses = its stated bound). Red sphere, green torus, blue \
         teapot; all axes logarithmic.\n",
        cfg.spp
    );
    for v in verdicts(reports, cfg.spp) {
        let _ = writeln!(md, "- {v}");
    }
    let _ = writeln!(md);
    md.push_str(&f32_section(render_src));
    md
}

/// The short section of `accuracy.md` (with its [`BEGIN`]/[`END`] markers).
pub fn accuracy_section(cfg: &Config, reports: &[ShapeReport], render_src: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{BEGIN}");
    let _ = writeln!(s, "## Analytic against tessellated shapes\n");
    let _ = writeln!(
        s,
        "Measured by `{}` (this section is rewritten by that command and kept as is by \
         `time-vs-error`); the full table, with geometric error, image error, trace time and \
         memory of every mesh, and the method are in [tessellation.md](tessellation.md). \
         {}×{} pixels, {} spp, the same camera rays for the analytic and the tessellated \
         renders.\n",
        cfg.command, cfg.width, cfg.height, cfg.spp
    );
    let _ = writeln!(s, "![tessellation trade-offs, log–log](tessellation.png)\n");
    for v in verdicts(reports, cfg.spp) {
        let _ = writeln!(s, "- {v}");
    }
    let _ = writeln!(s);
    s.push_str(&f32_section(render_src));
    let _ = writeln!(s, "{END}");
    s
}

/// The section between [`BEGIN`] and [`END`] (markers included), if `md` has one.
pub fn extract_section(md: &str) -> Option<&str> {
    let a = md.find(BEGIN)?;
    let b = md.get(a..)?.find(END)? + a + END.len();
    md.get(a..b)
}

/// `md` with its section replaced by `section` (or `section` appended when it has none).
pub fn splice_section(md: &str, section: &str) -> String {
    let section = section.trim_end();
    match extract_section(md) {
        Some(old) => md.replacen(old, section, 1),
        None => {
            let mut out = md.trim_end().to_string();
            if !out.is_empty() {
                out.push_str("\n\n");
            }
            out.push_str(section);
            out.push('\n');
            out
        }
    }
}

/// The plot: FLIP against trace time, FLIP against memory, geometric error against triangles.
pub fn plot(reports: &[ShapeReport]) -> plot::Canvas {
    let colours: [(&str, [u8; 3]); 3] = [
        ("sphere", [200, 30, 30]),
        ("torus", [0, 140, 60]),
        ("teapot", [30, 60, 200]),
    ];
    let colour = |shape: &str| {
        colours
            .iter()
            .find(|c| c.0 == shape)
            .map_or([0, 0, 0], |c| c.1)
    };
    let mut time_series = Vec::new();
    let mut mem_series = Vec::new();
    let mut geo_series = Vec::new();
    for rep in reports {
        let c = colour(rep.shape);
        let m = meshes(rep);
        let label = |r: &Row| short_count(r.triangles);
        time_series.push(Series {
            name: format!("{} meshes", rep.shape),
            color: c,
            marker: Marker::Circle,
            line: true,
            points: m
                .iter()
                .map(|r| (r.trace_s, r.errors.map_or(0.0, |e| e.flip), label(r)))
                .collect(),
        });
        if let (Some(r), Some(n)) = (rep.rows.iter().find(|r| r.kind != RowKind::Mesh), rep.noise) {
            let (name, lab) = match r.kind {
                RowKind::Analytic => (format!("{} analytic (at noise)", rep.shape), String::new()),
                _ => (
                    format!("{} reference (at noise)", rep.shape),
                    short_count(r.triangles),
                ),
            };
            time_series.push(Series {
                name,
                color: c,
                marker: Marker::Square,
                line: false,
                points: vec![(r.trace_s, n.flip, lab)],
            });
        }
        mem_series.push(Series {
            name: format!("{} meshes", rep.shape),
            color: c,
            marker: Marker::Circle,
            line: true,
            points: m
                .iter()
                .map(|r| (mib(r.memory), r.errors.map_or(0.0, |e| e.flip), label(r)))
                .collect(),
        });
        geo_series.push(Series {
            name: format!(
                "{} {}",
                rep.shape,
                if rep.shape == "teapot" {
                    "sampled"
                } else {
                    "max distance"
                }
            ),
            color: c,
            marker: Marker::Circle,
            line: true,
            points: m
                .iter()
                .map(|r| (r.triangles as f64, r.geometric / rep.size, String::new()))
                .collect(),
        });
        if m.iter().any(|r| r.bound.is_some()) {
            geo_series.push(Series {
                name: format!("{} bound", rep.shape),
                color: c,
                marker: Marker::Cross,
                line: false,
                points: m
                    .iter()
                    .filter_map(|r| {
                        r.bound
                            .map(|b| (r.triangles as f64, b / rep.size, String::new()))
                    })
                    .collect(),
            });
        }
    }
    let keep = |v: Vec<Series>| -> Vec<Series> {
        v.into_iter().filter(|s| !s.points.is_empty()).collect()
    };
    plot::side_by_side(&[
        plot::loglog_at(
            "FLIP / trace time",
            "trace time (s)",
            "mean FLIP",
            &keep(time_series),
            560,
            420,
            LegendAt::Auto,
        ),
        plot::loglog_at(
            "FLIP / memory",
            "mesh + BVH (MiB)",
            "mean FLIP",
            &keep(mem_series),
            560,
            420,
            LegendAt::Auto,
        ),
        plot::loglog_at(
            "geometric error",
            "triangles",
            "error / size",
            &keep(geo_series),
            560,
            420,
            LegendAt::Auto,
        ),
    ])
}

/// Runs everything and writes `tessellation.md`, `tessellation.png` and the section of
/// `accuracy.md` into `cfg.out_dir`.
pub fn write(cfg: &Config, machine: &str, render_src: &Path) -> Result<Vec<ShapeReport>, String> {
    let reports = run(cfg);
    let dir = &cfg.out_dir;
    let w = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        eprintln!("wrote {}", p.display());
        Ok::<(), String>(())
    };
    w("tessellation.png", &plot(&reports).to_png()?)?;
    w(
        "tessellation.md",
        markdown(cfg, &reports, machine, render_src).as_bytes(),
    )?;
    let acc = dir.join("accuracy.md");
    let old = std::fs::read_to_string(&acc).unwrap_or_default();
    w(
        "accuracy.md",
        splice_section(&old, &accuracy_section(cfg, &reports, render_src)).as_bytes(),
    )?;
    Ok(reports)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every directed edge appears once and its reverse once: closed and consistently wound.
    fn assert_closed(mesh: &ir::Mesh) {
        let mut edges = std::collections::BTreeMap::new();
        for f in &mesh.faces {
            for k in 0..3 {
                let (a, b) = (f.vertices[k], f.vertices[(k + 1) % 3]);
                *edges.entry((a, b)).or_insert(0) += 1;
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1, "edge {a}-{b} used {n} times");
            assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
        }
    }

    fn check(m: &UvMesh, triangles: usize) {
        let mesh = &m.mesh;
        assert_eq!(mesh.faces.len(), triangles);
        assert_closed(mesh);
        for (v, n) in mesh.vertices.iter().zip(&mesh.normals) {
            assert!(
                m.surface.distance(*v) < 1e-14,
                "vertex {v:?} off the surface"
            );
            assert!((length(*n) - 1.0).abs() < 1e-14, "normal {n:?} not unit");
        }
        assert_eq!(mesh.vertices.len(), mesh.normals.len());
        let err = geometric_error(m);
        assert!(err > 0.0 && err < m.surface.size());
        // Random points of every triangle: within the stated error, which is nearly reached.
        // Each winding normal points outwards, like the vertex normals.
        let mut rng = Rng(3);
        let mut worst: f64 = 0.0;
        for f in &mesh.faces {
            let Some([a, b, c]) = corners(mesh, f) else {
                panic!("face out of range");
            };
            let g = cross(sub(b, a), sub(c, a));
            let centroid = mul(add(a, add(b, c)), 1.0 / 3.0);
            let nsum = f
                .normals
                .iter()
                .fold([0.0; 3], |s, &i| add(s, mesh.normals[i as usize]));
            assert!(dot(g, nsum) > 0.0, "face {f:?} wound inwards");
            if m.surface == Surface::Sphere {
                assert!(dot(g, centroid) > 0.0, "face {f:?} faces inwards");
            }
            for _ in 0..40 {
                let (mut u, mut v) = (rng.next_f64(), rng.next_f64());
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                let p = add(a, add(mul(sub(b, a), u), mul(sub(c, a), v)));
                worst = worst.max(m.surface.distance(p));
            }
        }
        assert!(
            worst <= err * (1.0 + 1e-9),
            "sampled {worst} above stated {err}"
        );
        assert!(worst >= 0.8 * err, "sampled {worst} far below stated {err}");
    }

    #[test]
    fn uv_sphere_is_closed_on_the_sphere_and_within_its_error() {
        assert!(uv_sphere(1, 8).is_none() && uv_sphere(4, 2).is_none());
        for (bands, seg) in [(2, 3), (5, 10), (16, 32)] {
            let Some(m) = uv_sphere(bands, seg) else {
                panic!("valid grid");
            };
            check(&m, 2 * seg * (bands - 1));
        }
        // The exact error agrees with the dense measurement used for the torus.
        let Some(m) = uv_sphere(16, 32) else {
            panic!("valid grid");
        };
        let dense = m
            .mesh
            .faces
            .iter()
            .take(m.column_faces)
            .filter_map(|f| corners(&m.mesh, f))
            .map(|[a, b, c]| max_over_triangle(|p| Surface::Sphere.distance(p), a, b, c, 24))
            .fold(0.0, f64::max);
        let exact = geometric_error(&m);
        assert!((dense - exact).abs() <= 1e-10 * exact, "{dense} vs {exact}");
        // Finer grids are closer, about quadratically.
        let e = |b: usize| uv_sphere(b, 2 * b).map_or(f64::NAN, |m| geometric_error(&m));
        let r = e(10) / e(20);
        assert!((3.5..4.5).contains(&r), "ratio {r}");
    }

    #[test]
    fn uv_torus_is_closed_on_the_torus_and_within_its_error() {
        assert!(uv_torus(2, 8).is_none() && uv_torus(8, 2).is_none());
        for (seg, tube) in [(3, 3), (15, 3), (50, 10)] {
            let Some(m) = uv_torus(seg, tube) else {
                panic!("valid grid");
            };
            check(&m, 2 * seg * tube);
            // At least the distance of the midpoint of an outer-equator edge (a mesh point,
            // in closed form); for fine grids that is the sagitta (R + r)(1 - cos(π/n)).
            let err = geometric_error(&m);
            let rho = (TORUS_RING + TORUS_TUBE) * (std::f64::consts::PI / seg as f64).cos();
            let mid = Surface::Torus.distance([rho, 0.0, 0.0]);
            assert!(
                err >= mid * (1.0 - 1e-12),
                "{err} below the edge midpoint's {mid}"
            );
            if rho > TORUS_RING {
                let sagitta = (TORUS_RING + TORUS_TUBE) - rho;
                assert!((mid - sagitta).abs() < 1e-12, "{mid} vs {sagitta}");
            }
        }
    }

    #[test]
    fn teapot_deviation_stays_under_its_bound() {
        let mut rng = Rng(9);
        let size = teapot_size();
        let Some(coarse) = teapot_sampled_deviation(0.05 * size, 200, &mut rng) else {
            panic!("in range");
        };
        let Some(fine) = teapot_sampled_deviation(0.005 * size, 200, &mut rng) else {
            panic!("in range");
        };
        assert!(coarse <= 0.05 * size && fine <= 0.005 * size && fine < coarse);
        assert!(teapot_sampled_deviation(f64::NAN, 10, &mut rng).is_none());
    }

    #[test]
    fn closest_point_on_a_triangle() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let near = |p: V, q: V| length(sub(p, q)) < 1e-15;
        assert!(near(
            closest_on_triangle([0.2, 0.2, 5.0], a, b, c),
            [0.2, 0.2, 0.0]
        ));
        assert!(near(closest_on_triangle([-1.0, -1.0, 0.0], a, b, c), a));
        assert!(near(closest_on_triangle([2.0, -0.5, 1.0], a, b, c), b));
        assert!(near(
            closest_on_triangle([-0.5, 0.3, 1.0], a, b, c),
            [0.0, 0.3, 0.0]
        ));
        let p = closest_on_triangle([1.0, 1.0, 0.0], a, b, c);
        assert!(length(sub(p, [0.5, 0.5, 0.0])) < 1e-15);
    }

    #[test]
    fn section_is_spliced_and_kept() {
        let section = format!("{BEGIN}\n## Analytic against tessellated shapes\nnew\n{END}\n");
        let fresh = splice_section("# Accuracy\n\ntext\n", &section);
        assert!(fresh.starts_with("# Accuracy\n\ntext\n\n<!-- BEGIN"));
        assert_eq!(extract_section(&fresh), Some(section.trim_end()));
        let old = format!("# A\n\n{BEGIN}\nold\n{END}\n\n## later\n");
        let re = splice_section(&old, &section);
        assert_eq!(re, format!("# A\n\n{}\n\n## later\n", section.trim_end()));
        assert_eq!(extract_section("no markers"), None);
        assert_eq!(extract_section(&format!("{BEGIN} but no end")), None);
    }

    #[test]
    fn pareto_front() {
        let row = |t: f64, flip: Option<f64>| Row {
            setting: String::new(),
            kind: if flip.is_none() {
                RowKind::Analytic
            } else {
                RowKind::Mesh
            },
            triangles: 0,
            geometric: 0.0,
            bound: None,
            trace_s: t,
            prepare_s: 0.0,
            memory: 0,
            errors: flip.map(|f| Errors {
                rmse: f,
                psnr: 1.0,
                flip: f,
                flip_written: f,
            }),
            pareto: false,
        };
        let mut rows = vec![
            row(1.0, None),
            row(0.5, Some(0.1)),
            row(0.8, Some(0.2)),
            row(2.0, Some(0.01)),
        ];
        mark_pareto(&mut rows);
        let front: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
        assert_eq!(front, vec![true, true, false, false]);
    }

    #[test]
    fn f32_audit_finds_code_not_comments() {
        let dir = std::env::temp_dir().join(format!("sdlc-f32-audit-{}", std::process::id()));
        let sub_dir = dir.join("geometry");
        assert!(std::fs::create_dir_all(&sub_dir).is_ok());
        let _ = std::fs::write(dir.join("a.rs"), "// f32 in a comment\nlet x = 1.0f64;\n");
        let _ = std::fs::write(sub_dir.join("b.rs"), "let y: f32 = 0.0; // f32\n/// f32\n");
        let uses = f32_uses(&dir);
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(uses, vec![("geometry/b.rs".to_string(), 1)]);
    }
}
