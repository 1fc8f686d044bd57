//! `sdlc-accuracy tessellation`: analytic shapes against tessellated ones (issue 5, item 3).
//!
//! For the sphere, the torus and the teapot, renders the shape analytically (sphere, torus)
//! or at its finest affordable tessellation (teapot: it has no analytic intersector, the
//! built-in one is itself a tessellation) and as meshes of about 10², 10³, …, 10⁶ triangles,
//! all with the same camera rays (same spp, same seed), and measures for each mesh its
//! geometric error, the image error against the reference render, the trace time and the
//! bytes of the renderer's mesh and BVH. Writes `docs/tessellation.md` (the full table),
//! `docs/tessellation.svg` (the log–log figure), `docs/tessellation-data.json` (the
//! measurements, from which `sdlc-accuracy plot` redraws the figure) and a short delimited section of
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
//!
//! Here: the configuration, the scenes and the measurement; `meshes` holds the generators
//! and the geometric errors, `report` the f32 audit, the markdown, the `accuracy.md` section,
//! the figure and the data file.

use crate::harness::{frame_of, timed_render};
use crate::metrics::{self, Errors, Frame};
use sdlc_ir as ir;
use sdlc_render::RenderOptions;
use sdlc_render::geometry::mesh::{TriMesh, teapot};
use sdlc_render::geometry::shapes::TORUS_TUBE;
use sdlc_render::testkit::SceneBuilder;
use serde::{Deserialize, Serialize};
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
    /// Where `tessellation.md`, `tessellation.svg`, the data file and `accuracy.md` are.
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

mod meshes;
mod report;
#[cfg(test)]
mod tests;

pub use meshes::*;
pub use report::*;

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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RowKind {
    /// The analytic intersector (the reference image).
    Analytic,
    /// The finest mesh, the reference image of a shape without an analytic intersector.
    Reference,
    Mesh,
}

/// One measured setting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub setting: String,
    pub kind: RowKind,
    /// Triangles the renderer keeps (degenerate ones dropped); 0 for an analytic shape.
    pub triangles: usize,
    /// Largest distance from the mesh to the true surface (object units; teapot: the sampled
    /// parametric deviation); 0 for an analytic shape.
    #[serde(with = "crate::data::float")]
    pub geometric: f64,
    /// The stated bound (teapot only).
    pub bound: Option<f64>,
    #[serde(with = "crate::data::float")]
    pub trace_s: f64,
    /// Time to prepare the scene, mostly the BVH build.
    #[serde(with = "crate::data::float")]
    pub prepare_s: f64,
    /// Bytes of the renderer's mesh and its BVH (0 for an analytic shape).
    pub memory: usize,
    /// Against the reference render (`None` for the reference itself).
    pub errors: Option<Errors>,
    /// On the Pareto front of (trace time, mean FLIP) among the shape's rows.
    pub pareto: bool,
}

/// Everything measured on one shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeReport {
    pub shape: String,
    /// Largest extent of the shape's bounding box (teapot: of its control net).
    #[serde(with = "crate::data::float")]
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
        shape: name.into(),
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
        shape: "teapot".into(),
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
                    shape: name.into(),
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
