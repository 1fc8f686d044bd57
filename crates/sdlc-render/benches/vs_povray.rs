//! sdlc against POV-Ray 3.7 on the same workload (`../shared/bench/`), and issue 10's goals
//! as ratios measured side by side in one run.
//!
//! Renders `whitted.sdl`, `many_32.sdl` and `many_128.sdl` (generated into a temporary
//! directory by `gen_many.py 128 16`) at 640×480, one sample per pixel, with 1 and with 2
//! threads, and, when `povray` is on the PATH, the `.pov` twins with `-A +WT1` / `+WT2`.
//! Each configuration runs `BENCH_RUNS` times (default 5), sdlc and POV-Ray interleaved, so
//! both sides see the same load; the best time counts and the spread (best–worst) is printed.
//!
//! Times: sdlc's *trace* is [`sdlc_render::RenderOutput::trace_seconds`]; its *whole* time is
//! what `sdlc render` does in one process, measured in this one: read and compile the SDL,
//! prepare, trace, and encode the PNG (as the CLI encodes it), all but the process start
//! (about a millisecond). POV-Ray's trace is its own "Trace Time" report; its start-up
//! (~0.7 s of idling) is not compared.
//!
//! `cargo bench -p sdlc-render --bench vs_povray`

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

#[derive(Debug, Default, Clone, Copy)]
struct PovStats {
    trace: f64,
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

fn run_povray(pov: &Path, threads: usize) -> Option<PovStats> {
    let out = Command::new("povray")
        .arg("-D")
        .arg(format!("+I{}", pov.display()))
        .arg("+O/tmp/sdlc-bench-pov.png")
        .args(["+W640", "+H480", "-A"])
        .arg(format!("+WT{threads}"))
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
    Some(PovStats {
        trace,
        rays: number_after(&err, "Rays:")? as u64,
        shadow: number_after(&err, "Shadow Ray Tests:")? as u64,
        reflected: number_after(&err, "Reflected Rays:").unwrap_or(0.0) as u64,
        refracted: number_after(&err, "Refracted Rays:").unwrap_or(0.0) as u64,
    })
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

/// The PNG bytes of an image, encoded as `sdlc render` encodes them.
fn png(img: &sdlc_render::Image) -> usize {
    use image::ImageEncoder;
    let mut bytes = Vec::new();
    let _ = image::codecs::png::PngEncoder::new_with_quality(
        &mut bytes,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    )
    .write_image(
        &img.rgb,
        img.width,
        img.height,
        image::ExtendedColorType::Rgb8,
    );
    bytes.len()
}

/// One `sdlc render` in this process: (trace seconds, whole seconds, ray queries, stats).
fn sdlc_once(path: &Path, threads: usize) -> Option<(f64, f64, sdlc_render::Stats)> {
    let start = Instant::now();
    let scene = compile(path)?;
    let opts = sdlc_render::RenderOptions {
        width: 640,
        height: 480,
        spp: 1,
        threads,
        ..Default::default()
    };
    let base = path.parent().unwrap_or(Path::new("."));
    let r = match sdlc_render::render(&scene, &opts, base, &|_| {}) {
        Ok(r) => r,
        Err(d) => {
            eprintln!("{}: render failed: {d:?}", path.display());
            return None;
        }
    };
    let _ = std::hint::black_box(png(&r.image));
    Some((r.trace_seconds, start.elapsed().as_secs_f64(), r.stats))
}

/// Best and worst of some times.
#[derive(Clone, Copy, Debug)]
struct Spread {
    best: f64,
    worst: f64,
}

impl Spread {
    fn of(v: &[f64]) -> Option<Spread> {
        let best = v.iter().copied().fold(f64::INFINITY, f64::min);
        let worst = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (best.is_finite() && worst.is_finite()).then_some(Spread { best, worst })
    }
}

impl std::fmt::Display for Spread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.3} ({:.3}–{:.3})", self.best, self.best, self.worst)
    }
}

/// Everything measured for one scene at one thread count.
#[derive(Debug)]
struct Measured {
    trace: Spread,
    whole: Spread,
    pov: Option<Spread>,
    stats: sdlc_render::Stats,
    pov_stats: Option<PovStats>,
}

fn measure(
    sdl: &Path,
    pov: &Path,
    threads: usize,
    runs: usize,
    have_pov: bool,
) -> Option<Measured> {
    let (mut trace, mut whole, mut pov_t) = (Vec::new(), Vec::new(), Vec::new());
    let mut stats = sdlc_render::Stats::default();
    let mut pov_stats = None;
    for _ in 0..runs {
        let (t, w, s) = sdlc_once(sdl, threads)?;
        trace.push(t);
        whole.push(w);
        stats = s;
        if have_pov && let Some(p) = run_povray(pov, threads) {
            pov_t.push(p.trace);
            pov_stats = Some(p);
        }
    }
    Some(Measured {
        trace: Spread::of(&trace)?,
        whole: Spread::of(&whole)?,
        pov: Spread::of(&pov_t),
        stats,
        pov_stats,
    })
}

fn queries(s: &sdlc_render::Stats) -> u64 {
    s.primary + s.shadow + s.reflected + s.refracted
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// A goal line: the measured value against its bound.
fn goal(name: &str, value: Option<f64>, bound: f64, at_most: bool, unit: &str) {
    match value {
        Some(v) => {
            let met = if at_most { v <= bound } else { v >= bound };
            println!(
                "  {:<58} {:>8.3}{unit}  goal {} {bound}{unit}  {}",
                name,
                v,
                if at_most { "≤" } else { "≥" },
                if met { "met" } else { "MISSED" }
            );
        }
        None => println!("  {name:<58} (not measured: POV-Ray missing)"),
    }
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
        .unwrap_or(5)
        .max(1);
    let have_pov = Command::new("povray").arg("--version").output().is_ok();
    if !have_pov {
        println!("povray not on PATH: timing sdlc only");
    }
    // many_128 is generated (2 MB of SDL is not committed next to the others).
    let gen_dir = std::env::temp_dir().join(format!("sdlc-bench-{}", std::process::id()));
    let many_128 = std::fs::create_dir_all(&gen_dir).ok().and_then(|_| {
        let ok = Command::new("python3")
            .arg(bench.join("gen_many.py"))
            .args(["128", "16"])
            .arg(&gen_dir)
            .output()
            .is_ok_and(|o| o.status.success());
        ok.then(|| gen_dir.join("many_128"))
    });
    println!(
        "640×480, 1 spp, {runs} interleaved runs per configuration; load average before: {}",
        loadavg()
    );
    println!(
        "{:<9} {:>2}  {:>22}  {:>22}  {:>22}  {:>6}  {:>9}   {:>27}   {:>27}",
        "scene",
        "th",
        "sdlc trace s (spread)",
        "sdlc whole s (spread)",
        "POV trace s (spread)",
        "ratio",
        "Mq/s/core",
        "sdlc prim/shadow/refl/refr",
        "POV rays/shadow/refl/refr"
    );
    let mut results = std::collections::BTreeMap::new();
    let scenes: Vec<(&str, PathBuf)> = [
        ("whitted", Some(bench.join("whitted"))),
        ("many_32", Some(bench.join("many_32"))),
        ("many_128", many_128),
    ]
    .into_iter()
    .filter_map(|(n, p)| p.map(|p| (n, p)))
    .collect();
    for (name, stem) in &scenes {
        for threads in [1usize, 2] {
            let sdl = stem.with_extension("sdl");
            let pov = stem.with_extension("pov");
            let Some(m) = measure(&sdl, &pov, threads, runs, have_pov) else {
                println!("{name}: cannot render, skipped");
                continue;
            };
            let q = queries(&m.stats);
            let per_core = q as f64 / m.trace.best / threads as f64 / 1e6;
            println!(
                "{:<9} {:>2}  {:>22}  {:>22}  {:>22}  {:>6}  {:>9.2}   {:>27}   {:>27}",
                name,
                threads,
                m.trace.to_string(),
                m.whole.to_string(),
                m.pov.map_or("-".into(), |p| p.to_string()),
                m.pov
                    .map_or("-".into(), |p| format!("{:.2}", m.trace.best / p.best)),
                per_core,
                format!(
                    "{}/{}/{}/{}",
                    m.stats.primary, m.stats.shadow, m.stats.reflected, m.stats.refracted
                ),
                m.pov_stats.map_or("-".into(), |p| format!(
                    "{}/{}/{}/{}",
                    p.rays, p.shadow, p.reflected, p.refracted
                )),
            );
            results.insert((*name, threads), m);
        }
    }
    let _ = std::fs::remove_dir_all(&gen_dir);
    println!("load average after: {}", loadavg());

    let get = |n: &'static str, t: usize| results.get(&(n, t));
    let ratio =
        |n: &'static str, t: usize| get(n, t).and_then(|m| Some(m.trace.best / m.pov?.best));
    let per_core =
        |n: &'static str| get(n, 1).map(|m| queries(&m.stats) as f64 / m.trace.best / 1e6);
    println!("issue 10's goals (best times of this run):");
    goal(
        "whitted: trace / POV-Ray trace, 1 thread",
        ratio("whitted", 1),
        0.2,
        true,
        "×",
    );
    goal(
        "whitted: trace / POV-Ray trace, 2 threads",
        ratio("whitted", 2),
        0.2,
        true,
        "×",
    );
    goal(
        "many_32: trace / POV-Ray trace, 1 thread",
        ratio("many_32", 1),
        0.2,
        true,
        "×",
    );
    goal(
        "many_32: trace / POV-Ray trace, 2 threads",
        ratio("many_32", 2),
        0.2,
        true,
        "×",
    );
    goal(
        "whitted: M ray queries / s / core, 1 thread",
        per_core("whitted"),
        15.0,
        false,
        "",
    );
    goal(
        "many_32: M ray queries / s / core, 1 thread",
        per_core("many_32"),
        10.0,
        false,
        "",
    );
    goal(
        "whitted: whole sdlc (2 threads) / POV-Ray trace (2 threads)",
        get("whitted", 2).and_then(|m| Some(m.whole.best / m.pov?.best)),
        0.25,
        true,
        "×",
    );
    goal(
        "whitted: whole sdlc (1 thread) / POV-Ray trace (1 thread)",
        get("whitted", 1).and_then(|m| Some(m.whole.best / m.pov?.best)),
        0.25,
        true,
        "×",
    );
    goal(
        "many_128 / many_32: whole sdlc time, 2 threads",
        get("many_128", 2)
            .zip(get("many_32", 2))
            .map(|(a, b)| a.whole.best / b.whole.best),
        1.5,
        true,
        "×",
    );
    goal(
        "many_32: 2-thread speed-up of the trace",
        get("many_32", 1)
            .zip(get("many_32", 2))
            .map(|(a, b)| a.trace.best / b.trace.best),
        1.85,
        false,
        "×",
    );
}
