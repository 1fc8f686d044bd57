//! `sdlc-accuracy time-vs-error [options]`: measures run time against error and writes
//! `docs/accuracy.md` with its figures (keeping the section `tessellation` wrote there) and
//! the measurements, `docs/accuracy-data.json`.
//! `sdlc-accuracy tessellation [options]`: analytic shapes against tessellated ones, written
//! to `docs/tessellation.md`, `docs/tessellation.svg`, `docs/tessellation-data.json` and a
//! section of `docs/accuracy.md`.
//! `sdlc-accuracy plot [--dir DIR]`: redraws the figures from the data files in `DIR`
//! (default `docs/`) without measuring.
//! `sdlc-accuracy report [--dir DIR]`: rewrites `accuracy.md` from `DIR`'s
//! `accuracy-data.json` without measuring (the stress section is measured again).
//! Run from anywhere; default paths are relative to the repository this binary was built
//! from.

use sdlc_accuracy::harness::{self, AdaptiveSetting, Config};
use sdlc_accuracy::tessellation;
use sdlc_render::film::filter::Filter;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const USAGE: &str = "usage: sdlc-accuracy time-vs-error [--scenes A.sdl,B.sdl] [--out DIR] \
[--size WxH] [--ref-spp N] [--spp 1,2,3,4,16,64] [--sobol 4,16,64] [--filters gaussian:16,...] \
[--quality 1,2,3,4] [--adaptive A:R[:c][:n][:s[:mN]][:h|:q],...] [--threads N] [--runs N] \
[--pov-ref-k K] [--no-pov]
       sdlc-accuracy tessellation [--out DIR] [--size WxH] [--spp N] [--runs N] [--threads N] \
[--images DIR]
       sdlc-accuracy plot [--dir DIR]
       sdlc-accuracy report [--dir DIR]";

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The default scenes: the shared benchmark (if `../shared` exists), the textured showcase
/// and the checkerboard horizon (both with POV-Ray twins in `scenes/`).
fn default_scenes(root: &Path) -> Vec<PathBuf> {
    let mut v = vec![root.join("../shared/bench/whitted.sdl")];
    v.extend(
        ["scenes/whitted-showcase.sdl", "scenes/horizon.sdl"]
            .iter()
            .map(|p| root.join(p)),
    );
    v
}

fn parse_list<T: std::str::FromStr>(s: &str) -> Result<Vec<T>, String> {
    s.split(',')
        .filter(|x| !x.is_empty())
        .map(|x| x.trim().parse().map_err(|_| format!("bad value `{x}`")))
        .collect()
}

/// `0.1:3,0.05:4:c` → settings (`:c` = with centre samples).
fn parse_adaptive(s: &str) -> Result<Vec<AdaptiveSetting>, String> {
    s.split(',')
        .filter(|x| !x.is_empty())
        .map(|x| {
            let mut parts = x.split(':');
            let bad = || {
                format!("--adaptive wants THRESHOLD:DEPTH[:c][:n][:s[:mN]][:h|:q],..., not `{x}`")
            };
            let threshold = parts.next().and_then(|v| v.parse().ok()).ok_or_else(bad)?;
            let depth = parts.next().and_then(|v| v.parse().ok()).ok_or_else(bad)?;
            let (mut centre, mut sobol, mut min_depth, mut sparse) = (false, false, 0, false);
            let (mut neighbours, mut sparse_rows) = (false, false);
            for flag in parts {
                match flag {
                    "c" if !centre => centre = true,
                    "s" if !sobol => sobol = true,
                    "h" if !sparse => sparse = true,
                    "q" if !sparse => (sparse, sparse_rows) = (true, true),
                    "n" if !neighbours => neighbours = true,
                    m if m.starts_with('m') && sobol && min_depth == 0 => {
                        min_depth = m
                            .strip_prefix('m')
                            .and_then(|d| d.parse().ok())
                            .filter(|&d| d > 0)
                            .ok_or_else(bad)?;
                    }
                    _ => return Err(bad()),
                }
            }
            Ok(AdaptiveSetting {
                threshold,
                depth,
                centre,
                sobol,
                min_depth,
                sparse,
                sparse_rows,
                neighbours,
            })
        })
        .collect()
}

/// `gaussian:16,mitchell:16` → (filter, spp) settings.
fn parse_filters(s: &str) -> Result<Vec<(Filter, u32)>, String> {
    s.split(',')
        .filter(|x| !x.is_empty())
        .map(|x| {
            let bad = || format!("--filters wants FILTER:SPP,..., not `{x}`");
            let (f, n) = x.split_once(':').ok_or_else(bad)?;
            let f = match f {
                "box" => Filter::Box,
                "gaussian" => Filter::Gaussian,
                "mitchell" => Filter::Mitchell,
                _ => return Err(bad()),
            };
            Ok((f, n.parse().map_err(|_| bad())?))
        })
        .collect()
}

fn parse_size(v: &str) -> Result<(u32, u32), String> {
    let (w, h) = v.split_once('x').ok_or("--size wants WxH")?;
    let w: u32 = w.parse().map_err(|_| "bad width")?;
    let h: u32 = h.parse().map_err(|_| "bad height")?;
    if w == 0 || h == 0 || w > 4096 || h > 4096 {
        return Err("--size must be between 1x1 and 4096x4096".into());
    }
    Ok((w, h))
}

fn parse_tessellation(args: &[String]) -> Result<tessellation::Config, String> {
    let mut cfg = tessellation::Config::new(repo_root().join("docs"));
    let mut it = args.iter().skip(1);
    while let Some(a) = it.next() {
        let mut val = || {
            it.next()
                .cloned()
                .ok_or_else(|| format!("`{a}` needs a value\n{USAGE}"))
        };
        match a.as_str() {
            "--out" => cfg.out_dir = PathBuf::from(val()?),
            "--size" => (cfg.width, cfg.height) = parse_size(&val()?)?,
            "--spp" => cfg.spp = val()?.parse().map_err(|_| "bad --spp")?,
            "--runs" => cfg.runs = val()?.parse().map_err(|_| "bad --runs")?,
            "--threads" => cfg.threads = val()?.parse().map_err(|_| "bad --threads")?,
            "--images" => cfg.images = Some(PathBuf::from(val()?)),
            "--help" | "-h" => return Err(USAGE.into()),
            other => return Err(format!("unknown option `{other}`\n{USAGE}")),
        }
    }
    if cfg.spp == 0 {
        return Err("--spp must be at least 1".into());
    }
    cfg.command = std::iter::once(cfg.command.clone())
        .chain(args.iter().skip(1).cloned())
        .collect::<Vec<_>>()
        .join(" ");
    Ok(cfg)
}

fn parse(args: &[String]) -> Result<Config, String> {
    let root = repo_root();
    let mut cfg = Config {
        scenes: default_scenes(&root),
        out_dir: root.join("docs"),
        width: 320,
        height: 240,
        ref_spp: 256,
        // 2 and 3 between 1 and 4: on the horizon 3 samples a pixel already reach the mean
        // FLIP of POV-Ray's `+A0.1 +AM2 +R3` (0.0188 against its 0.0206), at 3/4 the rays.
        spps: vec![1, 2, 3, 4, 16, 64],
        sobol_spps: vec![4, 16, 64],
        filters: vec![(Filter::Gaussian, 16), (Filter::Mitchell, 16)],
        quality: vec![1, 2, 3, 4],
        // POV-Ray's square subdivision (corners only, then with centre samples), from coarse to
        // fine; then the Sobol refinement (`:s`), at the coarse end with half the corner
        // lattice traced (`:h`) or a quarter (`:q`), at the fine end with a floor of 4 samples a pixel (`:m1`),
        // and with the neighbour test (`:n`) where it pays, at depth 2 and 3 (and with half the
        // lattice at depth 2 and 3, which reach the fine settings' FLIP in fewer rays). Measured on
        // whitted, the showcase and the horizon: these span each front from 1 to ~30 camera
        // rays a pixel. The `--quality` presets are added to them.
        adaptive: parse_adaptive(
            "0.3:1,0.15:2,0.1:2,0.05:2:c,0.05:3:c,0.02:3:c,\
             0.5:1:s:q,0.3:1:s:q,0.5:1:s:h,0.3:1:s:h,0.2:1:s:h,0.3:1:s,0.1:2:s:h,0.1:2:n:s:h,\
             0.15:2:s:h,0.2:2:s,0.05:2:s,0.3:2:c:s,0.25:2:c:s,0.15:2:c:s,0.1:2:c:s,\
             0.1:2:c:n:s,0.05:2:c:s,0.05:3:c:s:h,0.05:3:c:s,0.03:3:c:s,0.03:3:c:n:s,0.02:3:c:s:m1",
        )?,
        threads: 2,
        pov: true,
        pov_ref_k: 16,
        runs: 3,
        seed: 1,
        command: String::new(),
    };
    let mut it = args.iter();
    match it.next().map(String::as_str) {
        Some("time-vs-error") => {}
        _ => return Err(USAGE.into()),
    }
    while let Some(a) = it.next() {
        let mut val = || {
            it.next()
                .cloned()
                .ok_or_else(|| format!("`{a}` needs a value\n{USAGE}"))
        };
        match a.as_str() {
            "--scenes" => cfg.scenes = val()?.split(',').map(PathBuf::from).collect(),
            "--out" => cfg.out_dir = PathBuf::from(val()?),
            "--size" => (cfg.width, cfg.height) = parse_size(&val()?)?,
            "--ref-spp" => cfg.ref_spp = val()?.parse().map_err(|_| "bad --ref-spp")?,
            "--spp" => cfg.spps = parse_list(&val()?)?,
            "--sobol" => cfg.sobol_spps = parse_list(&val()?)?,
            "--filters" => cfg.filters = parse_filters(&val()?)?,
            "--quality" => cfg.quality = parse_list(&val()?)?,
            "--adaptive" => cfg.adaptive = parse_adaptive(&val()?)?,
            "--threads" => cfg.threads = val()?.parse().map_err(|_| "bad --threads")?,
            "--runs" => cfg.runs = val()?.parse().map_err(|_| "bad --runs")?,
            "--pov-ref-k" => cfg.pov_ref_k = val()?.parse().map_err(|_| "bad --pov-ref-k")?,
            "--no-pov" => cfg.pov = false,
            "--help" | "-h" => return Err(USAGE.into()),
            other => return Err(format!("unknown option `{other}`\n{USAGE}")),
        }
    }
    // The command as given (values included) is what the report tells readers to rerun.
    cfg.command =
        std::iter::once("cargo run --release -p sdlc-accuracy -- time-vs-error".to_string())
            .chain(args.iter().skip(1).cloned())
            .collect::<Vec<_>>()
            .join(" ");
    // Every preset is measured: its setting joins the adaptive ones (once).
    for &n in &cfg.quality {
        match harness::preset_setting(n) {
            Some(a) if !cfg.adaptive.contains(&a) => cfg.adaptive.push(a),
            Some(_) => {}
            None => return Err(format!("--quality {n}: there is no such adaptive preset")),
        }
    }
    if cfg.pov_ref_k == 0 || cfg.pov_ref_k > 32 {
        return Err("--pov-ref-k must be 1..=32".into());
    }
    Ok(cfg)
}

fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let load = load
        .split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ");
    format!("Machine: {cores} cores, load average {load} when the run ended.")
}

/// A bad command line: the message, exit status 2.
fn usage_error(message: &str) -> ExitCode {
    eprintln!("{message}");
    ExitCode::from(2)
}

/// Creates `dir` (and its parents), or says why not (exit status 1).
fn create_dir(dir: &Path) -> Result<(), ExitCode> {
    std::fs::create_dir_all(dir).map_err(|e| {
        eprintln!("cannot create {}: {e}", dir.display());
        ExitCode::FAILURE
    })
}

fn tessellation_main(args: &[String]) -> ExitCode {
    let cfg = match parse_tessellation(args) {
        Ok(c) => c,
        Err(e) => return usage_error(&e),
    };
    for dir in std::iter::once(&cfg.out_dir).chain(&cfg.images) {
        if let Err(code) = create_dir(dir) {
            return code;
        }
    }
    let src = repo_root().join("crates/sdlc-render/src");
    match tessellation::write(&cfg, &machine(), &src) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

/// `plot [--dir DIR]`: redraws every figure whose data file is in `DIR`.
fn plot_main(args: &[String]) -> ExitCode {
    let mut dir = repo_root().join("docs");
    let mut it = args.iter().skip(1);
    while let Some(a) = it.next() {
        match (a.as_str(), it.next()) {
            ("--dir", Some(d)) => dir = PathBuf::from(d),
            ("--dir", None) => return usage_error(&format!("`--dir` needs a value\n{USAGE}")),
            ("--help" | "-h", _) => return usage_error(USAGE),
            (other, _) => return usage_error(&format!("unknown option `{other}`\n{USAGE}")),
        }
    }
    let accuracy = dir.join(harness::DATA_FILE);
    let tess = dir.join(tessellation::DATA_FILE);
    if !accuracy.exists() && !tess.exists() {
        eprintln!(
            "no data file in {} (neither {} nor {}): run `time-vs-error` or `tessellation` first",
            dir.display(),
            harness::DATA_FILE,
            tessellation::DATA_FILE
        );
        return ExitCode::FAILURE;
    }
    let mut written = Vec::new();
    let result = (|| -> Result<(), String> {
        if accuracy.exists() {
            let data: harness::Data = sdlc_accuracy::data::load(&accuracy)?;
            written.extend(harness::redraw(&data, &dir)?);
        }
        if tess.exists() {
            let data: tessellation::Data = sdlc_accuracy::data::load(&tess)?;
            tessellation::redraw(&data, &dir)?;
            written.push(tessellation::FIGURE_FILE.to_string());
        }
        Ok(())
    })();
    for name in &written {
        eprintln!("wrote {}", dir.join(name).display());
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

/// Writes `accuracy.md` in `cfg.out_dir` from measured `reports`: the harness's report, the
/// live stress section, and the tessellation section kept as it was.
fn write_report(cfg: &Config, reports: &[harness::SceneReport], machine: &str) -> ExitCode {
    let mut md = harness::markdown(cfg, reports, machine);
    let root = repo_root();
    let whitted = root.join("../shared/bench/whitted.sdl");
    md.push_str(&sdlc_accuracy::stress::markdown(
        &root.join("tests/stress/torus"),
        whitted.exists().then_some(whitted.as_path()),
    ));
    let path = cfg.out_dir.join("accuracy.md");
    // The tessellation section belongs to `sdlc-accuracy tessellation`: keep it as it is.
    let old = std::fs::read_to_string(&path).unwrap_or_default();
    if let Some(section) = tessellation::extract_section(&old) {
        md = tessellation::splice_section(&md, section);
    }
    if let Err(e) = std::fs::write(&path, md) {
        eprintln!("cannot write {}: {e}", path.display());
        return ExitCode::FAILURE;
    }
    eprintln!("wrote {}", path.display());
    ExitCode::SUCCESS
}

/// `report [--dir DIR]`: rewrites `accuracy.md` from the data file in `DIR` without measuring
/// (after the `--quality` presets changed, say), with the command, size and machine the data
/// records.
fn report_main(args: &[String]) -> ExitCode {
    let dir = match args.get(1..) {
        Some([flag, d]) if flag == "--dir" => PathBuf::from(d),
        Some([]) | None => repo_root().join("docs"),
        _ => return usage_error(USAGE),
    };
    let data: harness::Data = match sdlc_accuracy::data::load(&dir.join(harness::DATA_FILE)) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let mut cfg = match parse(&["time-vs-error".to_string()]) {
        Ok(c) => c,
        Err(e) => return usage_error(&e),
    };
    cfg.out_dir = dir;
    cfg.command = data.command.clone();
    (cfg.width, cfg.height, cfg.threads, cfg.runs) =
        (data.width, data.height, data.threads, data.runs);
    write_report(&cfg, &data.reports, &data.machine)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("tessellation") => return tessellation_main(&args),
        Some("plot") => return plot_main(&args),
        Some("report") => return report_main(&args),
        _ => {}
    }
    let cfg = match parse(&args) {
        Ok(c) => c,
        Err(e) => return usage_error(&e),
    };
    if let Err(code) = create_dir(&cfg.out_dir) {
        return code;
    }
    let reports = harness::run(&cfg);
    let machine = machine();
    let data_path = cfg.out_dir.join(harness::DATA_FILE);
    if let Err(e) =
        sdlc_accuracy::data::save(&data_path, &harness::Data::new(&cfg, &reports, &machine))
    {
        eprintln!("{e}");
        return ExitCode::FAILURE;
    }
    eprintln!("wrote {}", data_path.display());
    write_report(&cfg, &reports, &machine)
}
