//! The time-against-error harness: renders each scene's reference and every setting under
//! test with sdlc (and POV-Ray's twin scene when `povray` is installed), measures time and
//! error, and writes the markdown report, the figures (SVG) and the data file they are drawn
//! from (`accuracy-data.json`, redrawn by `sdlc-accuracy plot`).
//!
//! Laid out by stage: `sdlc` renders and times sdlc's settings, `pov` runs POV-Ray on the
//! scene's twin, `figure` draws the figures, `report` writes the markdown; this module
//! holds the configuration and the data they share, and [`run`] drives them.

mod figure;
mod pov;
mod report;
mod sdlc;

pub use figure::{figure, redraw, stem, write_figure};
pub use pov::POV_SETTINGS;
pub use report::{BAR, BAR_AT_LEAST, Verdict, dominates, markdown, verdict};
pub use sdlc::compile_file;
pub(crate) use sdlc::{frame_of, timed_render};

use sdlc_render::film::filter::Filter;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub use crate::metrics::Errors;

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
    /// Uniform sample counts under test (stratified jitter, box filter).
    pub spps: Vec<u32>,
    /// Uniform sample counts under test with the Owen-scrambled Sobol sampler (box filter).
    pub sobol_spps: Vec<u32>,
    /// Uniform settings with another reconstruction filter: (filter, spp), Sobol samples.
    pub filters: Vec<(Filter, u32)>,
    /// The `sdlc render --quality N` presets under test.
    pub quality: Vec<u32>,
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
    /// Refinement by the Sobol sequence instead of POV-Ray's square subdivision.
    pub sobol: bool,
    /// With `sobol`: Sobol samples every pixel takes, `4^min_depth` (0: none).
    pub min_depth: u32,
    /// Half the corner lattice traced, odd corners interpolated where flat.
    pub sparse: bool,
    /// With `sparse`, a quarter: odd lattice rows interpolated where flat too.
    pub sparse_rows: bool,
    /// A pixel unlike a neighbour at level 0 is refined too.
    pub neighbours: bool,
}

impl AdaptiveSetting {
    /// Short name, e.g. `A0.1 R3`, `A0.1 R3 +c` (with centre samples), `A0.1 R3 +c sobol`.
    pub fn label(&self) -> String {
        let c = if self.centre { " +c" } else { "" };
        let s = match (self.sobol, self.min_depth) {
            (false, _) => String::new(),
            (true, 0) => " sobol".to_string(),
            (true, m) => format!(" sobol m{m}"),
        };
        let h = match (self.sparse, self.sparse_rows) {
            (true, true) => " quarter",
            (true, false) => " half",
            _ => "",
        };
        let n = if self.neighbours { " +n" } else { "" };
        format!("A{} R{}{c}{n}{s}{h}", self.threshold, self.depth)
    }

    /// The kind of row (the figure's series).
    pub fn kind(&self) -> &'static str {
        match (self.sobol, self.centre) {
            (true, _) if self.neighbours => "adaptive sobol +n",
            (true, _) => "adaptive sobol",
            (false, true) => "adaptive+c",
            (false, false) => "adaptive",
        }
    }
}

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
    /// Spread of the trace time over the runs: slowest over fastest, less 1 (0 for one run;
    /// absent in older data files).
    #[serde(default, with = "crate::data::float")]
    pub trace_spread: f64,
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

/// CPU time of this process (all threads, live and exited, user + system) in seconds, from
/// the kernel's per-process CPU clock (`CLOCK_PROCESS_CPUTIME_ID`, nanosecond resolution: the
/// tick counts of `/proc/self/stat` are 10 ms, as coarse as a small render's whole time).
pub fn process_cpu_seconds() -> f64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ProcessCPUTime);
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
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

/// The adaptive setting of `sdlc render --quality n` (`None` when there is no such preset or it
/// is not adaptive).
pub fn preset_setting(n: u32) -> Option<AdaptiveSetting> {
    let a = sdlc_render::film::quality::preset(n)?.adaptive?;
    Some(AdaptiveSetting {
        threshold: a.threshold,
        depth: a.max_depth,
        centre: a.centre,
        sobol: a.pattern == sdlc_render::film::adaptive::Pattern::Sobol,
        min_depth: a.min_depth,
        sparse: a.sparse,
        sparse_rows: a.sparse_rows,
        neighbours: a.neighbours,
    })
}

/// Runs every scene of `cfg`. Problems become notes, never a panic.
pub fn run(cfg: &Config) -> Vec<SceneReport> {
    let mut reports = Vec::new();
    let have_pov = cfg.pov && pov::available();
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
        if let Err(e) = sdlc::rows(cfg, path, &mut report) {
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
        } else if let Err(e) = pov::rows(cfg, &pov, &mut report) {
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

#[cfg(test)]
pub(crate) mod testing {
    use super::*;

    pub(crate) fn row(kind: &'static str, trace: f64, flip: f64) -> Row {
        Row {
            engine: if kind == "pov" { "POV-Ray" } else { "sdlc" }.into(),
            setting: "s".into(),
            kind: kind.into(),
            trace_s: trace,
            wall_s: trace,
            cpu_s: trace,
            trace_spread: 0.0,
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_time_resolves_far_below_a_tick() {
        // A few hundred microseconds of work: a 10 ms tick clock would mostly read no change.
        let a = process_cpu_seconds();
        let mut x = 0u64;
        for i in 0..200_000u64 {
            x = std::hint::black_box(x.wrapping_mul(31).wrapping_add(i));
        }
        let b = process_cpu_seconds();
        assert!(b > a, "CPU clock did not advance: {a} -> {b}");
        assert!(b - a < 1.0, "implausible CPU time for the loop: {}", b - a);
    }
}
