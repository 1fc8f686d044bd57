//! sdlc's side of the harness: the settings under test, each rendered and timed, and its
//! error against sdlc's own reference.

use super::{Config, Row, SceneReport};
use crate::metrics::{self, Frame};
use sdlc_render::film::filter::Filter;
use sdlc_render::film::sampler::SamplerKind;
use sdlc_render::{RenderOptions, RenderOutput};
use sdlc_span::SourceMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Every sdlc render of the harness writes sRGB bytes (`--encoding srgb`), as POV-Ray does,
/// so the bytes compared are the bytes each renderer wrote.
fn base_options(cfg: &Config) -> RenderOptions {
    RenderOptions {
        width: cfg.width,
        height: cfg.height,
        seed: cfg.seed,
        threads: cfg.threads,
        encoding: sdlc_render::film::encoding::Encoding::Srgb,
        ..RenderOptions::default()
    }
}

pub(crate) struct Timed {
    pub(crate) out: RenderOutput,
    pub(crate) wall: f64,
    pub(crate) cpu: f64,
    /// The slowest run's trace time over the fastest's, less 1 (0 for one run).
    pub(crate) spread: f64,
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
    let mut max_trace = 0.0f64;
    for _ in 0..runs.max(1) {
        let cpu0 = super::process_cpu_seconds();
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
        let cpu = super::process_cpu_seconds() - cpu0;
        min_wall = min_wall.min(wall);
        min_cpu = min_cpu.min(cpu);
        max_trace = max_trace.max(out.trace_seconds);
        let t = Timed {
            out,
            wall,
            cpu,
            spread: 0.0,
        };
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
        spread: if b.out.trace_seconds > 0.0 {
            max_trace / b.out.trace_seconds - 1.0
        } else {
            0.0
        },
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

/// The settings under test, in report order: (name, kind of row, options).
fn settings(cfg: &Config) -> Vec<(String, &'static str, RenderOptions)> {
    let base = base_options(cfg);
    let mut settings: Vec<(String, &'static str, RenderOptions)> = Vec::new();
    for &spp in &cfg.spps {
        let o = RenderOptions {
            spp,
            ..base.clone()
        };
        settings.push((format!("{spp} spp"), "uniform", o));
    }
    for &spp in &cfg.sobol_spps {
        let o = RenderOptions {
            spp,
            sampler: SamplerKind::Sobol,
            ..base.clone()
        };
        settings.push((format!("{spp} spp sobol"), "uniform sobol", o));
    }
    for &(filter, spp) in &cfg.filters {
        let o = RenderOptions {
            spp,
            sampler: SamplerKind::Sobol,
            filter,
            ..base.clone()
        };
        let f = format!("{filter:?}").to_lowercase();
        settings.push((format!("{spp} spp {f}"), filter_kind(filter), o));
    }
    for a in &cfg.adaptive {
        if let Some(o) = crate::adaptive_options(&base, a) {
            settings.push((format!("adaptive {}", a.label()), a.kind(), o));
        }
    }
    settings
}

/// sdlc's reference and every setting of `cfg` on the scene at `path`, into `report`.
pub(super) fn rows(cfg: &Config, path: &Path, report: &mut SceneReport) -> Result<(), String> {
    let (scene, base) = compile_file(path)?;
    let opts = RenderOptions {
        spp: cfg.ref_spp,
        // Its own seed, so that no setting under test shares sample positions with it.
        seed: cfg.seed ^ 0x5EED_F2EF,
        ..base_options(cfg)
    };
    eprintln!("  sdlc reference, {} spp", cfg.ref_spp);
    let reference = timed_render(&scene, &opts, &base, 1)?;
    let ref_frame = frame_of(&reference.out)?;
    report.notes.push(format!(
        "sdlc reference: sdlc itself at {} spp (stratified jitter over the pixel square, the same box \
         filter as every sdlc setting), {:.2} s trace time",
        cfg.ref_spp, reference.out.trace_seconds
    ));
    for (name, kind, o) in settings(cfg) {
        eprintln!("  sdlc {name}");
        let t = timed_render(&scene, &o, &base, cfg.runs)?;
        let errors = metrics::compare(&ref_frame, &frame_of(&t.out)?)
            .ok_or("reference and test sizes differ")?;
        report.rows.push(row(cfg, name, kind, &t, errors));
    }
    Ok(())
}

/// The measured point of one timed setting.
fn row(cfg: &Config, setting: String, kind: &str, t: &Timed, errors: metrics::Errors) -> Row {
    let s = t.out.stats;
    let pixels = f64::from(cfg.width) * f64::from(cfg.height);
    Row {
        engine: "sdlc".into(),
        setting,
        kind: kind.into(),
        trace_s: t.out.trace_seconds,
        wall_s: t.wall,
        cpu_s: t.cpu,
        trace_spread: t.spread,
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
    }
}

/// The series of uniform sampling with `filter`.
fn filter_kind(filter: Filter) -> &'static str {
    match filter {
        Filter::Box => "uniform sobol",
        Filter::Gaussian => "gaussian",
        Filter::Mitchell => "mitchell",
    }
}
