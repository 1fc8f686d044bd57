//! POV-Ray's side of the harness: its reference (a large render without anti-aliasing, box
//! filtered down) and its four usual anti-aliasing settings, timed from its own statistics.

use super::{Config, Row, SceneReport};
use crate::metrics::{self, Encoding, Frame};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// POV-Ray's anti-aliasing settings of the issue, with a short name for tables and plots.
pub const POV_SETTINGS: [(&str, &str); 4] = [
    ("-A", "-A"),
    ("A0.3 AM1 R3", "+A0.3 +AM1 +R3"),
    ("A0.1 AM2 R3", "+A0.1 +AM2 +R3"),
    ("A0.05 AM2 R4", "+A0.05 +AM2 +R4"),
];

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

pub(super) fn available() -> bool {
    Command::new("povray").arg("--version").output().is_ok()
}

pub(super) fn rows(cfg: &Config, pov: &Path, report: &mut SceneReport) -> Result<(), String> {
    let dir = std::env::temp_dir().join(format!("sdlc-accuracy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let result = reference(cfg, pov, &dir, report).and_then(|reference| {
        POV_SETTINGS.iter().try_for_each(|&(name, opts)| {
            let row = setting(cfg, pov, &dir, &reference, (name, opts))?;
            report.rows.push(row);
            Ok(())
        })
    });
    let _ = std::fs::remove_dir_all(&dir);
    result
}

/// POV-Ray's reference: `k×` the size without anti-aliasing, box-filtered down in linear light.
fn reference(
    cfg: &Config,
    pov: &Path,
    dir: &Path,
    report: &mut SceneReport,
) -> Result<Frame, String> {
    let k = cfg.pov_ref_k.max(1);
    let big = dir.join("ref_big.png");
    let (w, h) = (cfg.width * k, cfg.height * k);
    eprintln!("  POV-Ray reference, {w}x{h} -A");
    let r = pov_render(pov, &big, w, h, "-A", cfg.threads)?;
    let reference =
        Frame::downsample(&load_png(&big)?, k, Encoding::Srgb).ok_or("cannot downsample")?;
    let _ = std::fs::remove_file(&big);
    report.notes.push(format!(
        "POV-Ray reference: {w}x{h} without AA, box-filtered in linear light to {}x{} ({} samples a \
         pixel), {:.2} s trace time; POV-Ray's PNG is sRGB-encoded, so RMSE uses linearised values",
        cfg.width,
        cfg.height,
        k * k,
        r.trace
    ));
    Ok(reference)
}

/// One of POV-Ray's settings, `(name, flags)`, run `cfg.runs` times: the fastest run's
/// statistics with the least wall and CPU time of all runs, and its error.
fn setting(
    cfg: &Config,
    pov: &Path,
    dir: &Path,
    reference: &Frame,
    (name, opts): (&str, &str),
) -> Result<Row, String> {
    eprintln!("  POV-Ray {opts}");
    let png = dir.join("test.png");
    let mut best: Option<PovRun> = None;
    let (mut min_wall, mut min_cpu, mut max_trace) = (f64::INFINITY, f64::INFINITY, 0.0f64);
    for _ in 0..cfg.runs.max(1) {
        let run = pov_render(pov, &png, cfg.width, cfg.height, opts, cfg.threads)?;
        min_wall = min_wall.min(run.wall);
        min_cpu = min_cpu.min(run.cpu);
        max_trace = max_trace.max(run.trace);
        if best.as_ref().is_none_or(|b| run.trace < b.trace) {
            best = Some(run);
        }
    }
    let best = PovRun {
        wall: min_wall,
        cpu: min_cpu,
        ..best.ok_or("no run")?
    };
    let errors =
        metrics::compare(reference, &load_png(&png)?).ok_or("POV-Ray image size differs")?;
    // POV-Ray's "Rays" counts every ray but shadow tests; its camera rays are the rest.
    let secondary = best.reflected + best.refracted;
    let camera = best.rays.saturating_sub(secondary);
    Ok(Row {
        engine: "POV-Ray".into(),
        setting: name.to_string(),
        kind: "pov".into(),
        trace_s: best.trace,
        wall_s: best.wall,
        cpu_s: best.cpu,
        trace_spread: if best.trace > 0.0 {
            max_trace / best.trace - 1.0
        } else {
            0.0
        },
        primary: camera,
        shadow: best.shadow,
        reflected: best.reflected,
        refracted: best.refracted,
        // Camera rays per pixel, counted like sdlc's (POV-Ray's own "Smpls/Pxl" counts only the
        // extra anti-aliasing samples).
        spp: camera as f64 / (f64::from(cfg.width) * f64::from(cfg.height)),
        errors,
    })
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
}
