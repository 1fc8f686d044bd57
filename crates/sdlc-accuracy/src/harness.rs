//! The time-against-error harness: renders each scene's reference and every setting under
//! test with sdlc (and POV-Ray's twin scene when `povray` is installed), measures time and
//! error, and writes the markdown report, the figures (SVG) and the data file they are drawn
//! from (`accuracy-data.json`, redrawn by `sdlc-accuracy plot`).

use crate::metrics::{self, Encoding, Errors, Frame};
use crate::plot::{self, Figure, Front, Join, Marker, Panel, Point, Series};
use sdlc_render::{RenderOptions, RenderOutput};
use sdlc_span::SourceMap;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// What to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    pub scenes: Vec<PathBuf>,
    /// Where `accuracy.md` and the plots go.
    pub out_dir: PathBuf,
    pub width: u32,
    pub height: u32,
    /// Samples per pixel of sdlc's reference (stratified jitter, box filter, like the tests).
    pub ref_spp: u32,
    /// Uniform sample counts under test.
    pub spps: Vec<u32>,
    /// Adaptive settings under test, when the renderer supports them.
    pub adaptive: Vec<AdaptiveSetting>,
    pub threads: usize,
    /// Run POV-Ray on each scene's `.pov` twin (same path, other extension) when installed.
    pub pov: bool,
    /// POV-Ray's reference: rendered at `k×` the size without anti-aliasing, then box-filtered
    /// in linear light (`k²` samples per pixel).
    pub pov_ref_k: u32,
    /// Each time is the minimum over this many runs.
    pub runs: u32,
    pub seed: u64,
    /// The command line that regenerates the report (printed in it).
    pub command: String,
}

/// One adaptive anti-aliasing setting: POV-Ray-style threshold and depth, and whether pixel
/// centres are sampled too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveSetting {
    pub threshold: f64,
    pub depth: u32,
    pub centre: bool,
}

impl AdaptiveSetting {
    /// Short name, e.g. `A0.1 R3` or `A0.1 R3 +c` (with centre samples).
    pub fn label(&self) -> String {
        let c = if self.centre { " +c" } else { "" };
        format!("A{} R{}{c}", self.threshold, self.depth)
    }
}

/// POV-Ray's anti-aliasing settings of the issue, with a short name for tables and plots.
pub const POV_SETTINGS: [(&str, &str); 4] = [
    ("-A", "-A"),
    ("A0.3 AM1 R3", "+A0.3 +AM1 +R3"),
    ("A0.1 AM2 R3", "+A0.1 +AM2 +R3"),
    ("A0.05 AM2 R4", "+A0.05 +AM2 +R4"),
];

/// One measured point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// "sdlc" or "POV-Ray".
    pub engine: String,
    pub setting: String,
    /// Kind of setting, for the figure's series: "uniform", "adaptive" (corners only),
    /// "adaptive+c" (with centre samples) or "pov".
    pub kind: String,
    /// Tracing time reported by the renderer (sdlc: `trace_seconds`; POV-Ray: "Trace Time").
    #[serde(with = "crate::data::float")]
    pub trace_s: f64,
    /// Wall time of the whole render (sdlc: the `render()` call; POV-Ray: the process).
    #[serde(with = "crate::data::float")]
    pub wall_s: f64,
    /// CPU time (user + system) of the render, all threads.
    #[serde(with = "crate::data::float")]
    pub cpu_s: f64,
    pub primary: u64,
    pub shadow: u64,
    pub reflected: u64,
    pub refracted: u64,
    /// Camera rays per pixel.
    #[serde(with = "crate::data::float")]
    pub spp: f64,
    pub errors: Errors,
}

/// Everything measured on one scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneReport {
    pub scene: String,
    pub rows: Vec<Row>,
    /// Notes on how references were made and what was skipped.
    pub notes: Vec<String>,
    /// File name of the figure in the output directory.
    pub plot: Option<String>,
}

/// The data file of a run (`accuracy-data.json`): what `plot` redraws the figures from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Data {
    /// The command that measured it.
    pub command: String,
    pub width: u32,
    pub height: u32,
    pub threads: usize,
    pub runs: u32,
    /// The machine and its load when the run ended.
    pub machine: String,
    pub reports: Vec<SceneReport>,
}

/// Name of the data file in the output directory.
pub const DATA_FILE: &str = "accuracy-data.json";

impl Data {
    pub fn new(cfg: &Config, reports: &[SceneReport], machine: &str) -> Data {
        Data {
            command: cfg.command.clone(),
            width: cfg.width,
            height: cfg.height,
            threads: cfg.threads,
            runs: cfg.runs,
            machine: machine.to_string(),
            reports: reports.to_vec(),
        }
    }
}

/// CPU time of this process (all threads, user + system) from `/proc/self/stat`, in seconds,
/// assuming the kernel's usual 100 ticks a second; `None` where /proc is missing.
pub fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name, which is in parentheses and may contain spaces.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

fn base_options(cfg: &Config) -> RenderOptions {
    RenderOptions {
        width: cfg.width,
        height: cfg.height,
        seed: cfg.seed,
        threads: cfg.threads,
        ..RenderOptions::default()
    }
}

pub(crate) struct Timed {
    pub(crate) out: RenderOutput,
    pub(crate) wall: f64,
    pub(crate) cpu: f64,
}

pub(crate) fn timed_render(
    scene: &sdlc_ir::Scene,
    opts: &RenderOptions,
    base: &Path,
    runs: u32,
) -> Result<Timed, String> {
    // Each time is the minimum over the runs (separately for trace, wall and CPU time): other
    // load on the machine only ever adds time.
    let mut best: Option<Timed> = None;
    let (mut min_wall, mut min_cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..runs.max(1) {
        let cpu0 = process_cpu_seconds().unwrap_or(f64::NAN);
        let t0 = Instant::now();
        let out = sdlc_render::render(scene, opts, base, &|_| {}).map_err(|d| {
            let msgs: Vec<String> = d.iter().map(|d| d.message.clone()).collect();
            format!(
                "render failed: {}",
                if msgs.is_empty() {
                    "no diagnostics".into()
                } else {
                    msgs.join("; ")
                }
            )
        })?;
        let wall = t0.elapsed().as_secs_f64();
        let cpu = process_cpu_seconds().unwrap_or(f64::NAN) - cpu0;
        min_wall = min_wall.min(wall);
        min_cpu = min_cpu.min(cpu);
        let t = Timed { out, wall, cpu };
        if best
            .as_ref()
            .is_none_or(|b| t.out.trace_seconds < b.out.trace_seconds)
        {
            best = Some(t);
        }
    }
    best.map(|b| Timed {
        wall: min_wall,
        cpu: min_cpu,
        ..b
    })
    .ok_or_else(|| "no run".to_string())
}

/// sdlc's frame: linear colours from the renderer's unquantised output (clamped to [0, 1] as
/// the image is), displayed bytes from its image.
pub(crate) fn frame_of(out: &RenderOutput) -> Result<Frame, String> {
    let img = &out.image;
    let linear = if out.linear.len() == img.rgb.len() {
        out.linear.clone()
    } else {
        img.rgb.iter().map(|&b| f64::from(b) / 255.0).collect()
    };
    Frame::with_written(img.width, img.height, linear, img.rgb.clone())
        .ok_or_else(|| format!("image buffer does not match {}x{}", img.width, img.height))
}

/// Compiles an SDL file; errors come back as one line of text.
pub fn compile_file(path: &Path) -> Result<(sdlc_ir::Scene, PathBuf), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut sources = SourceMap::new();
    let id = sources.add(path.display().to_string(), bytes);
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let (scene, diags) = sdlc_lower::compile(&sources, id, &base);
    let errors: Vec<String> = diags
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.message.clone())
        .collect();
    if !errors.is_empty() {
        return Err(format!(
            "{} does not compile: {}",
            path.display(),
            errors.join("; ")
        ));
    }
    Ok((scene, base))
}

fn sdlc_rows(cfg: &Config, path: &Path, report: &mut SceneReport) -> Result<(), String> {
    let (scene, base) = compile_file(path)?;
    let mut opts = base_options(cfg);
    opts.spp = cfg.ref_spp;
    // Its own seed, so that no setting under test shares sample positions with it.
    opts.seed = cfg.seed ^ 0x5EED_F2EF;
    eprintln!("  sdlc reference, {} spp", cfg.ref_spp);
    let reference = timed_render(&scene, &opts, &base, 1)?;
    let ref_frame = frame_of(&reference.out)?;
    report.notes.push(format!(
        "sdlc reference: sdlc itself at {} spp (stratified jitter over the pixel square, the same box \
         filter as every sdlc setting), {:.2} s trace time",
        cfg.ref_spp, reference.out.trace_seconds
    ));
    let mut settings: Vec<(String, &'static str, RenderOptions)> = Vec::new();
    for &spp in &cfg.spps {
        let mut o = base_options(cfg);
        o.spp = spp;
        settings.push((format!("{spp} spp"), "uniform", o));
    }
    for a in &cfg.adaptive {
        let kind = if a.centre { "adaptive+c" } else { "adaptive" };
        if let Some(o) = crate::adaptive_options(&base_options(cfg), a) {
            settings.push((format!("adaptive {}", a.label()), kind, o));
        } else {
            report.notes.push(format!(
                "adaptive {}: skipped, the renderer has no adaptive mode in this build",
                a.label()
            ));
        }
    }
    for (name, kind, o) in settings {
        eprintln!("  sdlc {name}");
        let t = timed_render(&scene, &o, &base, cfg.runs)?;
        let frame = frame_of(&t.out)?;
        let errors =
            metrics::compare(&ref_frame, &frame).ok_or("reference and test sizes differ")?;
        let s = t.out.stats;
        let pixels = f64::from(cfg.width) * f64::from(cfg.height);
        report.rows.push(Row {
            engine: "sdlc".into(),
            setting: name,
            kind: kind.into(),
            trace_s: t.out.trace_seconds,
            wall_s: t.wall,
            cpu_s: t.cpu,
            primary: s.primary,
            shadow: s.shadow,
            reflected: s.reflected,
            refracted: s.refracted,
            spp: if pixels > 0.0 {
                s.primary as f64 / pixels
            } else {
                0.0
            },
            errors,
        });
    }
    Ok(())
}

/// POV-Ray's log numbers for one run.
#[derive(Clone, Debug, Default, PartialEq)]
struct PovRun {
    trace: f64,
    cpu: f64,
    wall: f64,
    rays: u64,
    shadow: u64,
    reflected: u64,
    refracted: u64,
    samples_per_pixel: f64,
}

/// The number after `key` in POV-Ray's log (first occurrence).
fn after(log: &str, key: &str) -> Option<f64> {
    let i = log.find(key)? + key.len();
    let rest = log.get(i..)?.trim_start();
    let num: String = rest
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    num.parse().ok()
}

fn parse_pov_log(log: &str) -> PovRun {
    // "Trace Time:       0 hours  0 minutes  0 seconds (0.105 seconds)"
    let trace = log
        .find("Trace Time:")
        .and_then(|i| log.get(i..))
        .and_then(|s| after(s, "("))
        .unwrap_or(f64::NAN);
    let cpu = log
        .find("Trace Time:")
        .and_then(|i| log.get(i..))
        .and_then(|s| s.find("with ").and_then(|j| after(s.get(j..)?, "with ")))
        .unwrap_or(f64::NAN);
    let n = |k: &str| after(log, k).map_or(0, |v| v as u64);
    PovRun {
        trace,
        cpu,
        wall: f64::NAN,
        rays: n("Rays:"),
        shadow: n("Shadow Ray Tests:"),
        reflected: n("Reflected Rays:"),
        refracted: n("Refracted Rays:"),
        samples_per_pixel: after(log, "Smpls/Pxl:").unwrap_or(0.0),
    }
}

fn pov_render(
    pov: &Path,
    out: &Path,
    w: u32,
    h: u32,
    opts: &str,
    threads: usize,
) -> Result<PovRun, String> {
    let mut cmd = Command::new("povray");
    cmd.arg("-D")
        .arg(format!("+I{}", pov.display()))
        .arg(format!("+O{}", out.display()))
        .arg(format!("+W{w}"))
        .arg(format!("+H{h}"))
        .args(opts.split_whitespace())
        .arg(format!("+WT{}", if threads == 0 { 2 } else { threads }));
    let t0 = Instant::now();
    let o = cmd
        .output()
        .map_err(|e| format!("cannot run povray: {e}"))?;
    let wall = t0.elapsed().as_secs_f64();
    if !o.status.success() {
        return Err(format!("povray failed ({})", o.status));
    }
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
    .replace('\r', "\n");
    let mut run = parse_pov_log(&log);
    run.wall = wall;
    Ok(run)
}

fn load_png(path: &Path) -> Result<Frame, String> {
    let img = image::open(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        .to_rgb8();
    let (w, h) = img.dimensions();
    Frame::from_bytes(w, h, img.as_raw(), Encoding::Srgb).ok_or_else(|| "bad PNG size".to_string())
}

fn pov_available() -> bool {
    Command::new("povray").arg("--version").output().is_ok()
}

fn pov_rows(cfg: &Config, pov: &Path, report: &mut SceneReport) -> Result<(), String> {
    let dir = std::env::temp_dir().join(format!("sdlc-accuracy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let k = cfg.pov_ref_k.max(1);
    let big = dir.join("ref_big.png");
    eprintln!(
        "  POV-Ray reference, {}x{} -A",
        cfg.width * k,
        cfg.height * k
    );
    let r = pov_render(pov, &big, cfg.width * k, cfg.height * k, "-A", cfg.threads)?;
    let reference =
        Frame::downsample(&load_png(&big)?, k, Encoding::Srgb).ok_or("cannot downsample")?;
    let _ = std::fs::remove_file(&big);
    report.notes.push(format!(
        "POV-Ray reference: {}x{} without AA, box-filtered in linear light to {}x{} ({} samples a \
         pixel), {:.2} s trace time; POV-Ray's PNG is sRGB-encoded, so RMSE uses linearised values",
        cfg.width * k,
        cfg.height * k,
        cfg.width,
        cfg.height,
        k * k,
        r.trace
    ));
    for (name, opts) in POV_SETTINGS {
        eprintln!("  POV-Ray {opts}");
        let png = dir.join("test.png");
        let mut best: Option<PovRun> = None;
        let (mut min_wall, mut min_cpu) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..cfg.runs.max(1) {
            let run = pov_render(pov, &png, cfg.width, cfg.height, opts, cfg.threads)?;
            min_wall = min_wall.min(run.wall);
            min_cpu = min_cpu.min(run.cpu);
            if best.as_ref().is_none_or(|b| run.trace < b.trace) {
                best = Some(run);
            }
        }
        let best = PovRun {
            wall: min_wall,
            cpu: min_cpu,
            ..best.ok_or("no run")?
        };
        let frame = load_png(&png)?;
        let errors = metrics::compare(&reference, &frame).ok_or("POV-Ray image size differs")?;
        // POV-Ray's "Rays" counts every ray but shadow tests; its camera rays are the rest.
        let secondary = best.reflected + best.refracted;
        report.rows.push(Row {
            engine: "POV-Ray".into(),
            setting: name.to_string(),
            kind: "pov".into(),
            trace_s: best.trace,
            wall_s: best.wall,
            cpu_s: best.cpu,
            primary: best.rays.saturating_sub(secondary),
            shadow: best.shadow,
            reflected: best.reflected,
            refracted: best.refracted,
            // Camera rays per pixel, counted like sdlc's (POV-Ray's own "Smpls/Pxl" counts only
            // the extra anti-aliasing samples).
            spp: best.rays.saturating_sub(secondary) as f64
                / (f64::from(cfg.width) * f64::from(cfg.height)),
            errors,
        });
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// What a panel puts on an axis.
type Axis = fn(&Row) -> f64;

/// The series of the figures: kind of row, legend text, colour, marker (Okabe–Ito colours,
/// which stay apart for colour-blind readers).
const LOOKS: [(&str, &str, [u8; 3], Marker); 4] = [
    (
        "uniform",
        "sdlc uniform (label: spp)",
        [213, 94, 0],
        Marker::Circle,
    ),
    (
        "adaptive",
        "sdlc adaptive, corners (label: threshold, depth)",
        [230, 159, 0],
        Marker::Square,
    ),
    (
        "adaptive+c",
        "sdlc adaptive + pixel centres",
        [0, 158, 115],
        Marker::Diamond,
    ),
    (
        "pov",
        "POV-Ray (label: its AA flags)",
        [0, 114, 178],
        Marker::Triangle,
    ),
];

/// A point's label: the spp of a uniform setting, threshold and depth of an adaptive one,
/// POV-Ray's flags.
fn point_label(r: &Row) -> String {
    if r.kind == "pov" {
        return POV_SETTINGS
            .iter()
            .find(|(name, _)| *name == r.setting)
            .map_or(r.setting.clone(), |(_, flags)| flags.to_string());
    }
    r.setting
        .trim_end_matches(" spp")
        .trim_start_matches("adaptive ")
        .trim_end_matches(" +c")
        .to_string()
}

/// The figure of one scene: mean FLIP against trace time and against CPU time, RMSE against
/// trace time.
pub fn figure(stem: &str, report: &SceneReport) -> Figure {
    // The known kinds first, then any other (a new sampler or filter) in a colour and marker
    // of its own, so that no measured row is left out.
    let mut looks: Vec<(String, String, [u8; 3], Marker)> = LOOKS
        .iter()
        .map(|&(k, n, c, m)| (k.to_string(), n.to_string(), c, m))
        .collect();
    let extra: [([u8; 3], Marker); 4] = [
        ([204, 121, 167], Marker::Cross),
        ([86, 180, 233], Marker::Circle),
        ([0, 0, 0], Marker::Square),
        ([140, 100, 40], Marker::Diamond),
    ];
    for r in &report.rows {
        if !looks.iter().any(|l| l.0 == r.kind) {
            let (c, m) = extra[(looks.len() - LOOKS.len()) % extra.len()];
            looks.push((r.kind.clone(), format!("{} {}", r.engine, r.kind), c, m));
        }
    }
    let panel = |title: &str, x_label: &str, y_label: &str, x: Axis, y: Axis| Panel {
        title: format!("{stem}: {title}"),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series: looks
            .iter()
            .map(|(kind, name, colour, marker)| {
                let rows: Vec<&Row> = report.rows.iter().filter(|r| r.kind == *kind).collect();
                let pov = kind == "pov";
                Series {
                    name: name.clone(),
                    colour: *colour,
                    marker: *marker,
                    // sdlc's series are sweeps of one knob, so joined; POV-Ray's are four modes.
                    line: if pov { Join::None } else { Join::ByX },
                    group: rows.first().map(|r| r.engine.clone()),
                    challenger: pov,
                    points: rows
                        .iter()
                        .map(|r| Point {
                            x: x(r),
                            y: y(r),
                            label: point_label(r),
                        })
                        .collect(),
                }
            })
            .filter(|s| !s.points.is_empty())
            .collect(),
    };
    Figure {
        panels: vec![
            panel(
                "mean FLIP against trace time",
                "trace time (s)",
                "mean FLIP (0 = identical)",
                |r| r.trace_s,
                |r| r.errors.flip,
            ),
            panel(
                "mean FLIP against CPU time",
                "CPU time, all threads (s)",
                "mean FLIP (0 = identical)",
                |r| r.cpu_s,
                |r| r.errors.flip,
            ),
            panel(
                "RMSE against trace time",
                "trace time (s)",
                "RMSE of linear colour (0–1)",
                |r| r.trace_s,
                |r| r.errors.rmse,
            ),
        ],
        fronts: vec![
            Front {
                group: "sdlc".into(),
                name: "Pareto front of sdlc".into(),
                colour: [60, 60, 60],
            },
            Front {
                group: "POV-Ray".into(),
                name: "Pareto front of POV-Ray".into(),
                colour: [0, 114, 178],
            },
        ],
        beats: Some(
            "ringed, dotted to it: the fastest sdlc point beating a POV-Ray point (less time, error no higher)"
                .into(),
        ),
        panel_width: 520,
        panel_height: 440,
    }
}

/// The file stem of a report's scene (`whitted` for `../shared/bench/whitted.sdl`).
pub fn stem(report: &SceneReport) -> String {
    Path::new(&report.scene)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Draws the figure of `report` into `out_dir`; returns its file name.
pub fn write_figure(out_dir: &Path, report: &SceneReport) -> Result<String, String> {
    let stem = stem(report);
    let name = format!("accuracy-{stem}.svg");
    let svg = plot::svg(&figure(&stem, report))?;
    let path = out_dir.join(&name);
    std::fs::write(&path, svg).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(name)
}

/// Redraws every figure of a data file into `out_dir`; returns the files written.
pub fn redraw(data: &Data, out_dir: &Path) -> Result<Vec<String>, String> {
    data.reports
        .iter()
        .filter(|r| !r.rows.is_empty())
        .map(|r| write_figure(out_dir, r))
        .collect()
}

/// `path` relative to the repository root when it is inside the repository's parent (so the
/// report shows `../shared/bench/whitted.sdl` or `scenes/x.sdl`, not an absolute path).
fn display_path(path: &Path) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let (Ok(p), Ok(r)) = (std::fs::canonicalize(path), std::fs::canonicalize(&root)) else {
        return path.display().to_string();
    };
    if let Ok(rel) = p.strip_prefix(&r) {
        return rel.display().to_string();
    }
    match (r.parent(), p.strip_prefix(r.parent().unwrap_or(&r))) {
        (Some(_), Ok(rel)) => format!("../{}", rel.display()),
        _ => p.display().to_string(),
    }
}

/// Runs every scene of `cfg`. Problems become notes, never a panic.
pub fn run(cfg: &Config) -> Vec<SceneReport> {
    let mut reports = Vec::new();
    let have_pov = cfg.pov && pov_available();
    for path in &cfg.scenes {
        let mut report = SceneReport {
            scene: display_path(path),
            rows: Vec::new(),
            notes: Vec::new(),
            plot: None,
        };
        if !path.exists() {
            eprintln!("skipping {}: not found", path.display());
            report
                .notes
                .push("skipped: the file does not exist here".into());
            reports.push(report);
            continue;
        }
        eprintln!("{}", path.display());
        if let Err(e) = sdlc_rows(cfg, path, &mut report) {
            eprintln!("  {e}");
            report.notes.push(format!("sdlc: {e}"));
        }
        let pov = path.with_extension("pov");
        if !cfg.pov {
            report.notes.push("POV-Ray: not run (--no-pov)".into());
        } else if !pov.exists() {
            report
                .notes
                .push("POV-Ray: no `.pov` twin next to the scene".into());
        } else if !have_pov {
            report
                .notes
                .push("POV-Ray: `povray` is not installed".into());
        } else if let Err(e) = pov_rows(cfg, &pov, &mut report) {
            report.notes.push(format!("POV-Ray: {e}"));
        }
        if !report.rows.is_empty() {
            match write_figure(&cfg.out_dir, &report) {
                Ok(name) => report.plot = Some(name),
                Err(e) => report.notes.push(e),
            }
        }
        reports.push(report);
    }
    reports
}

/// Whether an sdlc row beats a POV-Ray row by the bar: mean FLIP no higher, in at most
/// half the time (trace time, or CPU time when `by_cpu`).
pub fn dominates(sdlc: &Row, pov: &Row, by_cpu: bool) -> bool {
    let (a, b) = if by_cpu {
        (sdlc.cpu_s, pov.cpu_s)
    } else {
        (sdlc.trace_s, pov.trace_s)
    };
    sdlc.errors.flip <= pov.errors.flip && a <= 0.5 * b
}

fn fmt_s(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "–".into()
    }
}

/// The report in markdown.
pub fn markdown(cfg: &Config, reports: &[SceneReport], machine: &str) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Accuracy: run time against error\n");
    let _ = writeln!(
        md,
        "Generated by `{}` (do not edit by hand; rerun it). {}×{} pixels for every point and \
         reference, {} thread(s), each time the minimum over {} run(s). {}\n",
        cfg.command,
        cfg.width,
        cfg.height,
        if cfg.threads == 0 {
            "all".to_string()
        } else {
            cfg.threads.to_string()
        },
        cfg.runs.max(1),
        machine
    );
    let _ = writeln!(
        md,
        "Errors are against each renderer's own high-sample reference (sdlc against sdlc, POV-Ray \
         against POV-Ray: the two images differ by design, POV-Ray being left-handed). RMSE is on \
         linear colours in [0, 1]. Mean FLIP is NVIDIA's FLIP (LDR, 67 pixels per degree) from the \
         `nv-flip` crate. sdlc writes linear values as bytes (no gamma, like Hill's OpenGL \
         output) while POV-Ray writes sRGB-encoded bytes, so for a like-for-like comparison PSNR \
         and *FLIP* use the sRGB encoding of each renderer's linear colours (for POV-Ray exactly \
         the bytes it wrote); *FLIP as written* is FLIP on sdlc's bytes as it wrote them (the \
         darker, unencoded image a viewer shows). Times: \
         *trace* is the renderer's own tracing time (sdlc `trace_seconds`, POV-Ray \"Trace Time\"), \
         *wall* the whole render (sdlc: `render()` including preparation; POV-Ray: the process, \
         including its start-up), *CPU* user + system time of all threads (sdlc: this process's \
         /proc/self/stat around `render()`; POV-Ray: its own \"CPU-seconds\"). Ray counts: sdlc's \
         `Stats`; POV-Ray's camera rays are its \"Rays\" less reflected and refracted ones.\n"
    );
    for r in reports {
        let _ = writeln!(md, "## `{}`\n", r.scene);
        for n in &r.notes {
            let _ = writeln!(md, "- {n}");
        }
        if !r.notes.is_empty() {
            let _ = writeln!(md);
        }
        if r.rows.is_empty() {
            continue;
        }
        let _ = writeln!(
            md,
            "| renderer | setting | trace s | wall s | CPU s | camera rays/px | primary | shadow | reflected | refracted | RMSE | PSNR dB | FLIP | FLIP as written |"
        );
        let _ = writeln!(
            md,
            "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|"
        );
        for row in &r.rows {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {:.5} | {:.2} | {:.5} | {:.5} |",
                row.engine,
                row.setting,
                fmt_s(row.trace_s),
                fmt_s(row.wall_s),
                fmt_s(row.cpu_s),
                row.spp,
                row.primary,
                row.shadow,
                row.reflected,
                row.refracted,
                row.errors.rmse,
                row.errors.psnr,
                row.errors.flip,
                row.errors.flip_written
            );
        }
        if let Some(p) = &r.plot {
            let _ = writeln!(
                md,
                "\n![mean FLIP against trace and CPU time, RMSE against trace time, log–log]({p})\n"
            );
            let _ = writeln!(
                md,
                "Panels: mean FLIP against trace time, mean FLIP against CPU time, RMSE against \
                 trace time; all axes logarithmic, the legend under the panels. Each method's \
                 points are joined in order of cost; point labels are drawn only where they \
                 collide with nothing (the table above gives every setting). Dashed staircases: \
                 each renderer's Pareto front. Each POV-Ray point is joined by a dotted line to \
                 the fastest sdlc point with no higher error in less time, which is ringed (a \
                 weaker bar than the half-time one of the dominance list below); a POV-Ray point \
                 no sdlc point beats says so. Redraw with `cargo run --release -p sdlc-accuracy \
                 -- plot` from [{}]({}).\n",
                DATA_FILE, DATA_FILE
            );
        }
        // Where adaptive sampling does not pay: a uniform setting with lower FLIP in no more
        // trace time.
        let beaten: Vec<String> = r
            .rows
            .iter()
            .filter(|a| a.kind.starts_with("adaptive"))
            .filter_map(|a| {
                r.rows
                    .iter()
                    .filter(|u| u.kind == "uniform")
                    .find(|u| u.errors.flip < a.errors.flip && u.trace_s <= a.trace_s)
                    .map(|u| format!("{} (by {})", a.setting, u.setting))
            })
            .collect();
        if beaten.is_empty() {
            let _ = writeln!(
                md,
                "No adaptive setting is beaten by a uniform one (lower FLIP in no more trace time).\n"
            );
        } else {
            let _ = writeln!(
                md,
                "Adaptive settings beaten by uniform sampling (lower FLIP in no more trace time): {}.\n",
                beaten.join(", ")
            );
        }
        let povs: Vec<&Row> = r.rows.iter().filter(|x| x.kind == "pov").collect();
        if !povs.is_empty() {
            let _ = writeln!(
                md,
                "Dominance (the issue's bar: mean FLIP ≤ POV-Ray's in ≤ half its time; judged on \
                 trace time, and separately on CPU time, which is less disturbed by other load on \
                 the machine):\n"
            );
            for p in povs {
                let verdict = |by_cpu: bool| {
                    let winners = |kind: &str| -> Vec<&str> {
                        r.rows
                            .iter()
                            .filter(|s| s.engine == "sdlc" && s.kind.starts_with(kind))
                            .filter(|s| dominates(s, p, by_cpu))
                            .map(|s| s.setting.as_str())
                            .collect()
                    };
                    let (adaptive, any) = (winners("adaptive"), winners(""));
                    if !adaptive.is_empty() {
                        format!("beaten by sdlc {}", adaptive.join(", "))
                    } else if !any.is_empty() {
                        format!(
                            "beaten, though not by an adaptive setting: sdlc {}",
                            any.join(", ")
                        )
                    } else {
                        "**not beaten**".to_string()
                    }
                };
                let _ = writeln!(
                    md,
                    "- POV-Ray `{}` (FLIP {:.5}, trace {:.3} s, CPU {:.3} s): trace time: {}; CPU time: {}",
                    p.setting,
                    p.errors.flip,
                    p.trace_s,
                    p.cpu_s,
                    verdict(false),
                    verdict(true)
                );
            }
            let _ = writeln!(md);
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_povray_statistics() {
        let log = "Pixels:            19200   Samples:           27000   Smpls/Pxl: 1.41\n\
                   Rays:              29304   Saved:              1143   Max Level: 5/5\n\
                   Shadow Ray Tests:             43458   Succeeded:                  8136\n\
                   Reflected Rays:                5532\nRefracted Rays:                4572\n\
                   Render Time:\n  Trace Time:       0 hours  0 minutes  0 seconds (0.105 seconds)\n\
                   \x20             using 1 thread(s) with 0.102 CPU-seconds total\n";
        let r = parse_pov_log(log);
        assert_eq!(
            (r.rays, r.shadow, r.reflected, r.refracted),
            (29304, 43458, 5532, 4572)
        );
        assert!((r.trace - 0.105).abs() < 1e-12);
        assert!((r.cpu - 0.102).abs() < 1e-12);
        assert!((r.samples_per_pixel - 1.41).abs() < 1e-12);
        assert!(parse_pov_log("garbage").trace.is_nan());
    }

    #[test]
    fn cpu_time_is_readable_and_grows() {
        let a = process_cpu_seconds();
        let mut x = 0u64;
        for i in 0..30_000_000u64 {
            x = x.wrapping_mul(31).wrapping_add(i);
        }
        std::hint::black_box(x);
        let b = process_cpu_seconds();
        if let (Some(a), Some(b)) = (a, b) {
            assert!(b >= a);
        }
    }

    fn row(kind: &'static str, trace: f64, flip: f64) -> Row {
        Row {
            engine: if kind == "pov" { "POV-Ray" } else { "sdlc" }.into(),
            setting: "s".into(),
            kind: kind.into(),
            trace_s: trace,
            wall_s: trace,
            cpu_s: trace,
            primary: 0,
            shadow: 0,
            reflected: 0,
            refracted: 0,
            spp: 1.0,
            errors: Errors {
                rmse: flip,
                psnr: 30.0,
                flip,
                flip_written: flip,
            },
        }
    }

    #[test]
    fn every_kind_of_row_gets_a_series() {
        let rep = SceneReport {
            scene: "scenes/a.sdl".into(),
            rows: vec![
                row("uniform", 0.2, 0.003),
                row("pov", 1.0, 0.004),
                row("mitchell", 0.3, 0.002),
            ],
            notes: vec![],
            plot: None,
        };
        assert_eq!(stem(&rep), "a");
        let fig = figure("a", &rep);
        let names: Vec<&str> = fig.panels[0]
            .series
            .iter()
            .map(|s| s.name.as_str())
            .collect();
        assert_eq!(
            names,
            [
                "sdlc uniform (label: spp)",
                "POV-Ray (label: its AA flags)",
                "sdlc mitchell"
            ]
        );
        let groups: Vec<Option<&str>> = fig.panels[0]
            .series
            .iter()
            .map(|s| s.group.as_deref())
            .collect();
        assert_eq!(groups, [Some("sdlc"), Some("POV-Ray"), Some("sdlc")]);
    }

    #[test]
    fn dominance_needs_both_error_and_half_time() {
        let pov = row("pov", 1.0, 0.004);
        assert!(dominates(&row("adaptive", 0.5, 0.004), &pov, false));
        assert!(dominates(&row("adaptive", 0.5, 0.004), &pov, true));
        assert!(!dominates(&row("adaptive", 0.51, 0.001), &pov, false));
        assert!(!dominates(&row("adaptive", 0.1, 0.0041), &pov, false));
        let cfg = Config {
            scenes: vec![],
            out_dir: PathBuf::new(),
            width: 8,
            height: 6,
            ref_spp: 256,
            spps: vec![1],
            adaptive: vec![],
            threads: 1,
            pov: true,
            pov_ref_k: 16,
            runs: 1,
            seed: 0,
            command: "x".into(),
        };
        let rep = SceneReport {
            scene: "a.sdl".into(),
            rows: vec![row("uniform", 0.2, 0.003), pov],
            notes: vec![],
            plot: None,
        };
        let md = markdown(&cfg, &[rep], "");
        assert!(
            md.contains("beaten, though not by an adaptive setting: sdlc s"),
            "{md}"
        );
    }
}
