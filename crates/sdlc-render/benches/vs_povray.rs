//! sdlc against POV-Ray 3.7 on the same workload (`../shared/bench/`): renders `whitted.sdl`
//! and `many_32.sdl` at 640×480, one sample per pixel, 2 threads, and, when `povray` is on the
//! PATH, their `.pov` twins with `-A +WT2`, then prints trace times, their ratio and both
//! sides' ray counts. Each side runs `BENCH_RUNS` times (default 3) interleaved, and the best
//! trace time counts, since the machine is shared. Mean CPU seconds per run (this process's,
//! including scene preparation; POV-Ray's own report for its trace) are printed too: they
//! are less sensitive to other load than wall time.
//!
//! `cargo bench -p sdlc-render --bench vs_povray`

use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Debug, Default, Clone, Copy)]
struct PovStats {
    trace: f64,
    /// CPU seconds of the trace (POV-Ray's "using 2 thread(s) with … CPU-seconds total").
    cpu: f64,
    rays: u64,
    shadow: u64,
    reflected: u64,
    refracted: u64,
}

/// The first number after `key` on the line that contains it.
fn number_after(text: &str, key: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.contains(key))?;
    let rest = &line[line.find(key)? + key.len()..];
    rest.split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .find(|s| !s.is_empty())
        .and_then(|s| s.parse().ok())
}

fn run_povray(pov: &Path) -> Option<PovStats> {
    let out = Command::new("povray")
        .arg("-D")
        .arg(format!("+I{}", pov.display()))
        .arg("+O/tmp/sdlc-bench-pov.png")
        .args(["+W640", "+H480", "-A", "+WT2"])
        .output()
        .ok()?;
    let err = String::from_utf8_lossy(&out.stderr);
    // "Trace Time:       0 hours  0 minutes  0 seconds (0.338 seconds)"
    let line = err.lines().find(|l| l.contains("Trace Time:"))?;
    let trace = line
        .rsplit('(')
        .next()
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())?;
    let cpu = err
        .lines()
        .skip_while(|l| !l.contains("Trace Time:"))
        .nth(1)
        .and_then(|l| number_after(l, "with"))
        .unwrap_or(f64::NAN);
    Some(PovStats {
        trace,
        cpu,
        rays: number_after(&err, "Rays:")? as u64,
        shadow: number_after(&err, "Shadow Ray Tests:")? as u64,
        reflected: number_after(&err, "Reflected Rays:").unwrap_or(0.0) as u64,
        refracted: number_after(&err, "Refracted Rays:").unwrap_or(0.0) as u64,
    })
}

/// CPU seconds (user + system) of this process so far, from `/proc/self/stat` (10 ms ticks).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| {
        f.get(i)
            .and_then(|s| s.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (ticks(11) + ticks(12)) / 100.0
}

fn compile(path: &Path) -> Option<sdlc_ir::Scene> {
    let bytes = std::fs::read(path).ok()?;
    let mut map = sdlc_span::SourceMap::new();
    let id = map.add(path.display().to_string(), bytes);
    let (scene, diags) = sdlc_lower::compile(&map, id, path.parent().unwrap_or(Path::new(".")));
    if diags.iter().any(|d| d.is_error()) {
        eprintln!(
            "{}: {} errors",
            path.display(),
            diags.iter().filter(|d| d.is_error()).count()
        );
        return None;
    }
    Some(scene)
}

fn main() {
    let bench = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/bench"
    ));
    if !bench.is_dir() {
        println!(
            "{} not found: skipping the POV-Ray comparison",
            bench.display()
        );
        return;
    }
    let runs: usize = std::env::var("BENCH_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let have_pov = Command::new("povray").arg("--version").output().is_ok();
    if !have_pov {
        println!("povray not on PATH: timing sdlc only");
    }
    let opts = sdlc_render::RenderOptions {
        width: 640,
        height: 480,
        spp: 1,
        threads: 2,
        ..Default::default()
    };
    println!(
        "{:<9} {:>7} {:>7} {:>6} {:>8} {:>8} {:>6}   {:>26}   {:>26}",
        "scene",
        "sdlc s",
        "pov s",
        "ratio",
        "sdlc cpu",
        "pov cpu",
        "ratio",
        "sdlc prim/shadow/refl/refr",
        "pov rays/shadow/refl/refr"
    );
    for name in ["whitted", "many_32"] {
        let Some(scene) = compile(&bench.join(format!("{name}.sdl"))) else {
            println!("{name}: cannot compile, skipped");
            continue;
        };
        let mut best = f64::INFINITY;
        // CPU seconds are summed over the runs and averaged: /proc counts in 10 ms ticks.
        let (mut cpu_sum, mut cpu_n) = (0.0, 0u32);
        let (mut pov_cpu_sum, mut pov_cpu_n) = (0.0, 0u32);
        let mut best_pov: Option<PovStats> = None;
        let mut stats = sdlc_render::Stats::default();
        for _ in 0..runs.max(1) {
            let cpu0 = cpu_seconds();
            let result = sdlc_render::render(&scene, &opts, &bench, &|_| {});
            let cpu = cpu_seconds() - cpu0;
            match result {
                Ok(r) => {
                    best = best.min(r.trace_seconds);
                    cpu_sum += cpu;
                    cpu_n += 1;
                    stats = r.stats;
                    if name == "whitted" {
                        let _ = image::save_buffer(
                            "/tmp/sdlc-bench-whitted.png",
                            &r.image.rgb,
                            640,
                            480,
                            image::ExtendedColorType::Rgb8,
                        );
                    }
                }
                Err(d) => {
                    println!("{name}: render failed: {d:?}");
                    break;
                }
            }
            if have_pov && let Some(p) = run_povray(&bench.join(format!("{name}.pov"))) {
                if p.cpu.is_finite() {
                    pov_cpu_sum += p.cpu;
                    pov_cpu_n += 1;
                }
                best_pov = Some(match best_pov {
                    // The best of each measure, independently.
                    Some(b) => PovStats {
                        trace: b.trace.min(p.trace),
                        cpu: b.cpu.min(p.cpu),
                        ..p
                    },
                    None => p,
                });
            }
        }
        let best_cpu = cpu_sum / f64::from(cpu_n.max(1));
        let pov_mean_cpu = pov_cpu_sum / f64::from(pov_cpu_n.max(1));
        let (pov_t, ratio, pov_cpu, cpu_ratio, pov_rays) = match best_pov {
            Some(p) => (
                format!("{:.3}", p.trace),
                format!("{:.2}", best / p.trace),
                format!("{pov_mean_cpu:.3}"),
                format!("{:.2}", best_cpu / pov_mean_cpu),
                format!("{}/{}/{}/{}", p.rays, p.shadow, p.reflected, p.refracted),
            ),
            None => ("-".into(), "-".into(), "-".into(), "-".into(), "-".into()),
        };
        println!(
            "{:<9} {:>7.3} {:>7} {:>6} {:>8.3} {:>8} {:>6}   {:>26}   {:>26}",
            name,
            best,
            pov_t,
            ratio,
            best_cpu,
            pov_cpu,
            cpu_ratio,
            format!(
                "{}/{}/{}/{}",
                stats.primary, stats.shadow, stats.reflected, stats.refracted
            ),
            pov_rays
        );
    }
}
