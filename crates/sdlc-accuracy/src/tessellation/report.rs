//! The f32 audit, the markdown report, the delimited `accuracy.md` section, the figure and
//! the data file it is drawn from.

use super::*;
use crate::plot::{Figure, Join, Marker, Panel, Point, Series};
use serde::{Deserialize, Serialize};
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
pub(super) const F32_EXPECTED: [&str; 4] = [
    "accel/bvh_build.rs",
    "accel/query.rs",
    "geometry/mesh/mod.rs",
    "geometry/mesh/tests.rs",
];

pub(super) fn f32_section(render_src: &Path) -> String {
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
         the scene BVH (`accel/query.rs`) rounds every box outwards to the next f32 (`down`/`up`) and \
         pads the far distance it hands the traversal; the mesh BVH (`geometry/mesh/mod.rs`) builds \
         its boxes in a frame normalised to the mesh box, grown by 1e-5 and rounded outwards, \
         and reports each hit's distance to the traversal rounded up, so a node is never culled \
         that could hold a closer hit; the BVH builder (`accel/bvh_build.rs`) reads the f32 boxes \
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

pub(super) fn fmt_e(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.is_finite() {
        format!("{v:.2e}")
    } else {
        "–".into()
    }
}

pub(super) fn mib(bytes: usize) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

/// Whether `v` never rises along the rows (allowing `slack` relative).
pub(super) fn falls(v: &[f64], slack: f64) -> bool {
    v.windows(2).all(|w| w[1] <= w[0] * (1.0 + slack))
}

pub(super) fn rises(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] >= w[0])
}

/// Mesh rows in order of triangle count.
pub(super) fn meshes(rep: &ShapeReport) -> Vec<&Row> {
    let mut m: Vec<&Row> = rep
        .rows
        .iter()
        .filter(|r| r.kind == RowKind::Mesh)
        .collect();
    m.sort_by_key(|r| r.triangles);
    m
}

/// One line per shape on what the numbers show.
pub(super) fn verdicts(reports: &[ShapeReport], spp: u32) -> Vec<String> {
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

pub(super) fn table(md: &mut String, reports: &[ShapeReport]) {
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
         triangles, log–log]({FIGURE_FILE})\n"
    );
    let _ = writeln!(
        md,
        "Panels: mean FLIP against trace time (circles joined in order of triangle count: \
         meshes, labelled with their triangle count where the label fits; diamonds: the analytic shape, or the teapot's \
         reference mesh, drawn at the height of its own {}-spp sampling noise since its error \
         against itself is 0); mean FLIP against the mesh's memory; geometric error relative \
         to the size against the triangle count (teapot: crosses = its stated bound). One \
         colour a shape, the legend under the panels; all axes logarithmic. Redraw with \
         `cargo run --release -p sdlc-accuracy -- plot` from [{DATA_FILE}]({DATA_FILE}).\n",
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
    let _ = writeln!(s, "![tessellation trade-offs, log–log]({FIGURE_FILE})\n");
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

/// Colour of each shape in the figure.
const COLOURS: [(&str, [u8; 3]); 3] = [
    ("sphere", [213, 94, 0]),
    ("torus", [0, 158, 115]),
    ("teapot", [0, 114, 178]),
];

/// The figure: mean FLIP against trace time, mean FLIP against memory, geometric error
/// against triangles. A colour a shape; circles joined are its meshes, a diamond its
/// analytic render (or the teapot's reference mesh) drawn at the height of its own sampling
/// noise (its error against itself being 0), crosses the teapot's stated bounds.
pub fn figure(reports: &[ShapeReport], spp: u32) -> Figure {
    let colour = |shape: &str| {
        COLOURS
            .iter()
            .find(|c| c.0 == shape)
            .map_or([0, 0, 0], |c| c.1)
    };
    let series = |name: String, colour, marker, line, points: Vec<Point>| Series {
        name,
        colour,
        marker,
        line,
        group: None,
        challenger: false,
        points,
    };
    let flip = |r: &Row| r.errors.map_or(0.0, |e| e.flip);
    let label = |r: &Row| short_count(r.triangles);
    let mut time = Vec::new();
    let mut mem = Vec::new();
    let mut geo = Vec::new();
    for rep in reports {
        let c = colour(&rep.shape);
        let m = meshes(rep);
        let name = format!("{} meshes (label: triangles)", rep.shape);
        let pts = |x: &dyn Fn(&Row) -> f64| -> Vec<Point> {
            m.iter()
                .map(|r| Point {
                    x: x(r),
                    y: flip(r),
                    label: label(r),
                })
                .collect()
        };
        time.push(series(
            name.clone(),
            c,
            Marker::Circle,
            Join::AsGiven,
            pts(&|r| r.trace_s),
        ));
        mem.push(series(
            name,
            c,
            Marker::Circle,
            Join::AsGiven,
            pts(&|r| mib(r.memory)),
        ));
        if let (Some(r), Some(n)) = (rep.rows.iter().find(|r| r.kind != RowKind::Mesh), rep.noise) {
            let (name, lab) = match r.kind {
                RowKind::Analytic => (
                    format!("{} analytic, at its {spp}-spp noise", rep.shape),
                    String::new(),
                ),
                _ => (
                    format!("{} reference mesh, at its {spp}-spp noise", rep.shape),
                    short_count(r.triangles),
                ),
            };
            time.push(series(
                name,
                c,
                Marker::Diamond,
                Join::None,
                vec![Point {
                    x: r.trace_s,
                    y: n.flip,
                    label: lab,
                }],
            ));
        }
        geo.push(series(
            format!("{} meshes (label: triangles)", rep.shape),
            c,
            Marker::Circle,
            Join::AsGiven,
            m.iter()
                .map(|r| Point {
                    x: r.triangles as f64,
                    y: r.geometric / rep.size,
                    label: String::new(),
                })
                .collect(),
        ));
        let bounds: Vec<Point> = m
            .iter()
            .filter_map(|r| {
                r.bound.map(|b| Point {
                    x: r.triangles as f64,
                    y: b / rep.size,
                    label: String::new(),
                })
            })
            .collect();
        if !bounds.is_empty() {
            geo.push(series(
                format!("{} stated bound", rep.shape),
                c,
                Marker::Cross,
                Join::None,
                bounds,
            ));
        }
    }
    let keep = |v: Vec<Series>| -> Vec<Series> {
        v.into_iter().filter(|s| !s.points.is_empty()).collect()
    };
    let panel = |title: &str, x_label: &str, y_label: &str, series| Panel {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series: keep(series),
    };
    Figure {
        panels: vec![
            panel(
                "mean FLIP against trace time",
                "trace time (s)",
                "mean FLIP against the reference",
                time,
            ),
            panel(
                "mean FLIP against memory",
                "mesh + BVH memory (MiB)",
                "mean FLIP against the reference",
                mem,
            ),
            panel(
                "geometric error against triangles",
                "triangles",
                "geometric error ÷ shape size",
                geo,
            ),
        ],
        fronts: Vec::new(),
        beats: None,
        panel_width: 520,
        panel_height: 440,
    }
}

/// The data file of a run (`tessellation-data.json`): what `plot` redraws the figure from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Data {
    /// The command that measured it.
    pub command: String,
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub runs: u32,
    pub threads: usize,
    /// The machine and its load when the run ended.
    pub machine: String,
    pub reports: Vec<ShapeReport>,
}

/// Name of the data file in the output directory.
pub const DATA_FILE: &str = "tessellation-data.json";
/// Name of the figure in the output directory.
pub const FIGURE_FILE: &str = "tessellation.svg";

/// Redraws the figure of a data file into `dir`.
pub fn redraw(data: &Data, dir: &Path) -> Result<(), String> {
    let p = dir.join(FIGURE_FILE);
    std::fs::write(&p, crate::plot::svg(&figure(&data.reports, data.spp))?)
        .map_err(|e| format!("cannot write {}: {e}", p.display()))
}

/// Runs everything and writes `tessellation.md`, `tessellation.svg`, the data file and the
/// section of `accuracy.md` into `cfg.out_dir`.
pub fn write(cfg: &Config, machine: &str, render_src: &Path) -> Result<Vec<ShapeReport>, String> {
    let reports = run(cfg);
    let dir = &cfg.out_dir;
    let w = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        eprintln!("wrote {}", p.display());
        Ok::<(), String>(())
    };
    let data = Data {
        command: cfg.command.clone(),
        width: cfg.width,
        height: cfg.height,
        spp: cfg.spp,
        runs: cfg.runs,
        threads: cfg.threads,
        machine: machine.to_string(),
        reports: reports.clone(),
    };
    crate::data::save(&dir.join(DATA_FILE), &data)?;
    eprintln!("wrote {}", dir.join(DATA_FILE).display());
    redraw(&data, dir)?;
    eprintln!("wrote {}", dir.join(FIGURE_FILE).display());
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
