//! `sdlc render FILE|- -o OUT.png …`: compile (or read IR JSON), ray trace, write a PNG.

use super::{Counts, FAILED, Global, INPUT_ERRORS, eprint_diagnostics, summary};
use crate::args::{IntegratorArg, RenderArgs, StatsFormat};
use crate::output::{self, Failure};
use crate::tiles;
use sdlc_render::{Integrator, RenderOptions, RenderOutput};
use sdlc_span::SourceMap;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Instant;

pub fn run(args: &RenderArgs, g: &Global) -> Result<u8, Failure> {
    let started = Instant::now();
    // A tile or region outside the image is a usage error, found before any work.
    let region = tiles::part_region(args.tile, args.region, args.width, args.height)
        .map_err(Failure::Message)?;
    if region.is_some() && !output::is_stdout(&args.output) && !is_png_name(&args.output) {
        return Err(Failure::Message(format!(
            "`{}`: a tile or region is written as PNG, which carries where it goes: name it `.png`",
            args.output.display()
        )));
    }
    // Fail before a long render, not after it, when the image could not be written anyway.
    output::check_output_dir(&args.output)?;
    let input = output::read_input(&args.file, g.limits.max_input_bytes())?;
    let name = input.name.clone();
    let base_dir = input.base_dir.clone();
    let mut sources = SourceMap::new();
    let compiled = super::compile(&mut sources, input, g);
    let (file, scene, mut diags, is_ir) = (
        compiled.file,
        compiled.scene,
        compiled.diags,
        compiled.is_ir,
    );
    sdlc_diag::sort(&mut diags);
    eprint_diagnostics(g, &diags, &sources);
    let counts = Counts::of(&diags);
    if !g.quiet
        && let Some(line) = summary(g, "render", &name, counts)
    {
        output::eprintln(&line);
    }
    if counts.errors > 0 {
        return Ok(INPUT_ERRORS);
    }

    let options = RenderOptions {
        width: args.width,
        height: args.height,
        spp: args.spp,
        seed: args.seed,
        threads: args.threads,
        integrator: match args.integrator {
            IntegratorArg::Whitted => Integrator::Whitted,
            IntegratorArg::Normals => Integrator::Normals,
            IntegratorArg::Depth => Integrator::Depth,
        },
        eye: args.eye,
        look: args.look,
        up: args.up,
        fov: args.fov,
        adaptive: args
            .adaptive
            .map(|threshold| sdlc_render::film::adaptive::AdaptiveOptions {
                threshold,
                max_depth: args.adaptive_depth,
                ..Default::default()
            }),
        limits: g.limits.render_limits(),
        region,
        fit: args.fit,
    };
    let part = region.map(|region| tiles::PartInfo {
        width: args.width,
        height: args.height,
        region,
        tile: args.tile,
        digest: tiles::digest(&scene, &options, &base_dir),
        version: tiles::VERSION.to_string(),
    });

    let rows = region.map_or(args.height, |r| r.height());
    let bar = (!g.quiet && output::stderr_is_terminal()).then(|| progress_bar(rows));
    // Rows may be reported out of order by worker threads; the bar only moves forward.
    let done = AtomicU32::new(0);
    let progress = |rows: u32| {
        let before = done.fetch_max(rows, Ordering::Relaxed);
        if let Some(bar) = &bar
            && rows > before
        {
            bar.set_position(u64::from(rows));
        }
    };
    let result = sdlc_render::render(&scene, &options, &base_dir, &progress);
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }

    let out = match result {
        Ok(out) => out,
        Err(diags) if diags.is_empty() => {
            output::eprintln("internal error: renderer returned no image");
            return Ok(FAILED);
        }
        Err(diags) => {
            // Render-time spans point into the SDL source: for IR input, the file it was
            // lowered from (file 0 of `origin_sources`), not the JSON.
            let (sources, file) = if is_ir {
                (origin_sources(&scene, &base_dir), sdlc_span::FileId(0))
            } else {
                (sources, file)
            };
            let mut diags: Vec<_> = diags
                .into_iter()
                .map(|d| super::locate_pixmap(d, &sources, file, &scene.pixmaps))
                .collect();
            sdlc_diag::sort(&mut diags);
            eprint_diagnostics(g, &diags, &sources);
            let counts = Counts::of(&diags);
            if counts.errors == 0 {
                output::eprintln("internal error: renderer returned only warnings and no image");
                return Ok(FAILED);
            }
            if !g.quiet
                && let Some(line) = summary(g, "render", &name, counts)
            {
                output::eprintln(&line);
            }
            return Ok(INPUT_ERRORS);
        }
    };

    let encoded = match &part {
        Some(info) => tiles::encode_part(&out.image.rgb, info),
        None => encode_png(&out),
    };
    let png = match encoded {
        Ok(png) => png,
        Err(m) => {
            output::eprintln(&format!("internal error: {m}"));
            return Ok(FAILED);
        }
    };
    output::write_output(&args.output, &png)?;

    let total = started.elapsed().as_secs_f64();
    if args.fit && !g.quiet {
        match out.fitted {
            Some(c) if g.verbose => output::eprintln(&format!(
                "fitted the camera: --eye {} --look {}",
                vec3_arg(c.eye),
                vec3_arg(c.look)
            )),
            Some(_) => {}
            None => output::eprintln(
                "warning: --fit: the scene has no object with finite bounds; the camera is unchanged",
            ),
        }
    }
    if !g.quiet {
        output::eprintln(&summary_line(args, &out, total));
    }
    match args.stats {
        Some(StatsFormat::Table) => output::eprint(&stats_table(&out, total)),
        Some(StatsFormat::Json) => output::eprintln(&stats_json(&out, total, args, region)),
        None => {}
    }
    Ok(0)
}

/// `X,Y,Z` as the camera flags take it, each number in its shortest exact form.
fn vec3_arg(v: [f64; 3]) -> String {
    format!("{:?},{:?},{:?}", v[0], v[1], v[2])
}

fn is_png_name(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// `--stats json`: one object on one line, with the part's region when there is one, so a
/// driver of many parts can add up rays and times.
fn stats_json(
    out: &RenderOutput,
    total: f64,
    args: &RenderArgs,
    region: Option<sdlc_render::Region>,
) -> String {
    let s = out.stats;
    let mut v = serde_json::json!({
        "image": { "width": args.width, "height": args.height },
        "rays": {
            "primary": s.primary,
            "shadow": s.shadow,
            "reflected": s.reflected,
            "refracted": s.refracted,
        },
        "time": {
            "prepare": out.prepare_seconds,
            "trace": out.trace_seconds,
            "total": total,
        },
    });
    if let Some(r) = region {
        v["region"] = serde_json::json!({ "x0": r.x0, "y0": r.y0, "x1": r.x1, "y1": r.y1 });
    }
    if let Some((k, n)) = args.tile {
        v["tile"] = serde_json::json!({ "index": k, "count": n });
    }
    v.to_string()
}

/// The files render-time diagnostics of an IR scene point into. Their spans come from the
/// IR's `origins`, which are offsets into the SDL file it was lowered from, not into the JSON:
/// that file is loaded (as file 0) when it can be found, otherwise the diagnostics are shown
/// without a snippet rather than with a wrong one.
fn origin_sources(scene: &sdlc_ir::Scene, base_dir: &std::path::Path) -> SourceMap {
    let mut sources = SourceMap::new();
    let name = &scene.origins.file;
    if !name.is_empty()
        && name != "<stdin>"
        // The name is as given to `sdlc lower`: relative to where it ran, which is usually
        // here or the IR file's directory.
        && let Ok(bytes) = std::fs::read(name).or_else(|_| std::fs::read(base_dir.join(name)))
    {
        sources.add(name.clone(), bytes);
    }
    sources
}

fn progress_bar(height: u32) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(u64::from(height));
    let style = indicatif::ProgressStyle::with_template(
        // `wide_bar` takes the width left over, so the line never wraps on a narrow terminal.
        "rendering [{wide_bar}] {pos}/{len} rows, {eta} left",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar
}

fn encode_png(out: &RenderOutput) -> Result<Vec<u8>, String> {
    let img = &out.image;
    encode_rgb_png(&img.rgb, img.width, img.height)
}

/// RGB8 pixels, row 0 at the top, as a PNG.
pub(crate) fn encode_rgb_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    let expected = u64::from(width) * u64::from(height) * 3;
    if rgb.len() as u64 != expected {
        return Err(format!(
            "renderer returned {} bytes for a {width}x{height} image",
            rgb.len(),
        ));
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgb, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|e| format!("cannot encode the PNG: {e}"))?;
    Ok(png)
}

fn summary_line(args: &RenderArgs, out: &RenderOutput, total: f64) -> String {
    let s = out.stats;
    format!(
        "rendered {} {}x{} {} in {total:.2} s (prepare {:.2} s, trace {:.2} s): {} primary, {} shadow, {} reflected, {} refracted rays",
        if output::is_stdout(&args.output) {
            "<stdout>".to_string()
        } else {
            args.output.display().to_string()
        },
        out.image.width,
        out.image.height,
        match args.adaptive {
            // Primary rays per pixel, averaged: what the adaptive sampler ended up spending.
            Some(t) => format!(
                "adaptive {t} ({:.1} spp)",
                s.primary as f64 / (f64::from(out.image.width) * f64::from(out.image.height))
            ),
            None => format!("{} spp", args.spp),
        },
        out.prepare_seconds,
        out.trace_seconds,
        s.primary,
        s.shadow,
        s.reflected,
        s.refracted,
    )
}

fn stats_table(out: &RenderOutput, total: f64) -> String {
    let s = out.stats;
    let pixels = (u64::from(out.image.width) * u64::from(out.image.height)).max(1) as f64;
    let all = s.primary + s.shadow + s.reflected + s.refracted;
    let mut t = format!("{:<10} {:>14} {:>10}\n", "rays", "count", "per pixel");
    for (name, n) in [
        ("primary", s.primary),
        ("shadow", s.shadow),
        ("reflected", s.reflected),
        ("refracted", s.refracted),
        ("total", all),
    ] {
        t.push_str(&format!("{name:<10} {n:>14} {:>10.2}\n", n as f64 / pixels));
    }
    let rate = if out.trace_seconds > 0.0 {
        format!(", {:.0} rays/s", all as f64 / out.trace_seconds)
    } else {
        String::new()
    };
    t.push_str(&format!(
        "time: prepare {:.2} s, trace {:.2} s, total {total:.2} s{rate}\n",
        out.prepare_seconds, out.trace_seconds
    ));
    t
}
