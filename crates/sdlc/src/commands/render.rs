//! `sdlc render FILE|- [-o OUT] …`: compile (or read IR JSON), ray trace, write an image in
//! the format the output's extension names.

use super::report::Reporter;
use super::{Counts, FAILED, Global, INPUT_ERRORS, summary};
use crate::args::{ImageFormatArg, IntegratorArg, RenderArgs, StatsFormat};
use crate::output::{self, Failure};
use crate::tiles;
use sdlc_render::{Integrator, RenderOptions, RenderOutput};
use sdlc_span::SourceMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Instant;

/// The most worker threads per core `--threads` gets; more only cost start-up time.
const THREADS_PER_CORE: usize = 4;

pub fn run(args: &RenderArgs, g: &Global) -> Result<u8, Failure> {
    let started = Instant::now();
    let reporter = Reporter::new(&args.diag)?;
    // Everything the flags alone decide is checked before the scene is read, and before a
    // long render whose image could not be written anyway.
    // A tile or region outside the image is a usage error, found before any work.
    let region = tiles::part_region(args.tile, args.region, args.width, args.height)
        .map_err(Failure::Message)?;
    let out_path = output_path(args)?;
    let format = image_format(&out_path, args.image_format)?;
    if region.is_some() {
        check_part_options(args, &out_path, format)?;
    }
    output::check_output_dir(&out_path)?;
    let mut options = render_options(args, g);
    options.region = region;
    if let Some(d) = options.check_limits() {
        return Err(usage_of_flags(args, &d));
    }
    options.threads = capped_threads(g, args.threads);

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
    reporter.apply(&mut diags);
    reporter.eprint(g, &diags, &sources);
    let counts = Counts::of(&diags);
    if !g.quiet
        && let Some(line) = summary(g, "render", &name, counts)
    {
        output::eprintln(&line);
    }
    if counts.errors > 0 {
        return Ok(INPUT_ERRORS);
    }
    let camera = effective_camera(args, &scene.settings.camera)?;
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

    let mut out = match result {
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
                .map(|d| super::locate_pixmap(d, &sources, file, &super::image_paths(&scene)))
                .collect();
            reporter.apply(&mut diags);
            reporter.eprint(g, &diags, &sources);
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
    if options.integrator == Integrator::Depth {
        // The renderer's grey used the camera it rendered with: the fitted one with `--fit`.
        let f = match out.fitted {
            Some(c) => focus(&sdlc_ir::Camera {
                eye: c.eye,
                look: c.look,
                ..camera
            }),
            None => focus(&camera),
        };
        normalise_depth(&mut out, f, options.encoding);
    }

    let encoded = match &part {
        Some(info) => tiles::encode_part(&out.image.rgb, info),
        None => encode(&out, format),
    };
    let bytes = match encoded {
        Ok(bytes) => bytes,
        Err(m) => {
            output::eprintln(&format!("internal error: {m}"));
            return Ok(FAILED);
        }
    };
    output::write_output(&out_path, &bytes)?;

    let total = started.elapsed().as_secs_f64();
    if args.fit && !g.quiet {
        match out.fitted {
            Some(c) if g.verbose => output::eprintln(&format!(
                "fitted the camera: --eye {} --look {}",
                vec3_arg(c.eye),
                vec3_arg(c.look)
            )),
            Some(_) => {}
            None => output::eprintln(&format!(
                "{}: `--fit`: the scene has no object with finite bounds; the camera is unchanged",
                super::level(g, sdlc_diag::Severity::Warning)
            )),
        }
    }
    if !g.quiet {
        output::eprintln(&summary_line(args, &out_path, &out, total));
    }
    match args.stats {
        Some(StatsFormat::Table) => output::eprint(&stats_table(&out, total)),
        Some(StatsFormat::Json) => {
            output::eprintln(&stats_json(&out, total, args, options.threads, region));
        }
        None => {}
    }
    Ok(0)
}

/// A part (`--tile`, `--region`) is always a PNG, which carries its place in its text chunks
/// (the metadata `assemble` reads), and cannot use an integrator that normalises over the
/// whole image.
fn check_part_options(args: &RenderArgs, path: &Path, format: ImageFormat) -> Result<(), Failure> {
    if format != ImageFormat::Png {
        return Err(Failure::Message(format!(
            "`{}`: a tile or region is written as PNG, which records where it goes\n\
             help: name it `.png`; `sdlc assemble -o` writes the whole image in any format",
            path.display()
        )));
    }
    if args.integrator == IntegratorArg::Depth {
        return Err(Failure::Message(
            "`--integrator depth` spreads its greys over the whole image's depth range, which \
             a tile or region does not see\n\
             help: render the depth image whole"
                .to_string(),
        ));
    }
    Ok(())
}

/// `X,Y,Z` as the camera flags take it, each number in its shortest exact form.
fn vec3_arg(v: [f64; 3]) -> String {
    format!("{:?},{:?},{:?}", v[0], v[1], v[2])
}

/// `--stats json`: one object on one line (the last of stderr), with the part's region when
/// there is one, so a driver of many parts can add up rays and times. `width`/`height` are the
/// whole image's.
fn stats_json(
    out: &RenderOutput,
    total: f64,
    args: &RenderArgs,
    threads: usize,
    region: Option<sdlc_render::Region>,
) -> String {
    let s = out.stats;
    let threads = match threads {
        0 => std::thread::available_parallelism().map_or(1, usize::from),
        n => n,
    };
    let mut v = serde_json::json!({
        "width": args.width,
        "height": args.height,
        "threads": threads,
        "samples": s.primary,
        "rays": {
            "primary": s.primary,
            "shadow": s.shadow,
            "reflected": s.reflected,
            "refracted": s.refracted,
        },
        "prepare_seconds": out.prepare_seconds,
        "trace_seconds": out.trace_seconds,
        "total_seconds": total,
    });
    if let Some(r) = region {
        v["region"] = serde_json::json!({ "x0": r.x0, "y0": r.y0, "x1": r.x1, "y1": r.y1 });
    }
    if let Some((k, n)) = args.tile {
        v["tile"] = serde_json::json!({ "index": k, "count": n });
    }
    v.to_string()
}

fn render_options(args: &RenderArgs, g: &Global) -> RenderOptions {
    use crate::args::{AdaptivePatternArg, EncodingArg, FilterArg, SamplerArg};
    use sdlc_render::film::adaptive::Pattern;
    use sdlc_render::film::{encoding::Encoding, filter::Filter, sampler::SamplerKind};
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
                pattern: match args.adaptive_pattern {
                    AdaptivePatternArg::Grid => Pattern::Grid,
                    AdaptivePatternArg::Sobol => Pattern::Sobol,
                },
                neighbours: args.adaptive_neighbours,
                ..Default::default()
            }),
        limits: g.limits.render_limits(),
        region: None,
        fit: args.fit,
        sampler: match args.sampler {
            SamplerArg::Stratified => SamplerKind::Stratified,
            SamplerArg::Sobol => SamplerKind::Sobol,
        },
        filter: match args.filter {
            FilterArg::Box => Filter::Box,
            FilterArg::Gaussian => Filter::Gaussian,
            FilterArg::Mitchell => Filter::Mitchell,
        },
        encoding: match args.encoding {
            EncodingArg::Linear => Encoding::Linear,
            EncodingArg::Srgb => Encoding::Srgb,
        },
    };
    match args.quality.and_then(sdlc_render::film::quality::preset) {
        Some(p) => p.apply(&options),
        None => options,
    }
}

/// `-o`, or without it `STEM.png` in the current directory (as POV-Ray does), and for a part
/// `STEM.tile-K-of-N.png` or `STEM.region-X0-Y0-X1-Y1.png`, never the whole image's name; a
/// scene read from standard input has no name to take, so it needs `-o`.
fn output_path(args: &RenderArgs) -> Result<PathBuf, Failure> {
    if let Some(p) = &args.output {
        return Ok(p.clone());
    }
    match args.file.file_stem() {
        Some(stem) if args.file.as_os_str() != "-" => {
            let mut name = stem.to_os_string();
            if let Some((k, n)) = args.tile {
                name.push(format!(".tile-{k}-of-{n}"));
            } else if let Some(r) = args.region {
                name.push(format!(".region-{}-{}-{}-{}", r.x0, r.y0, r.x1, r.y1));
            }
            name.push(".png");
            Ok(PathBuf::from(name))
        }
        _ => Err(Failure::Message(
            "`-o` is needed when the scene comes from standard input\n\
             help: name the image, `-o out.png`, or write it to standard output, `-o -`"
                .to_string(),
        )),
    }
}

/// The image formats sdlc writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    Png,
    /// Binary PPM (P6).
    Ppm,
    Bmp,
    /// Portable float map: the linear colours as 32-bit floats, unclamped.
    Pfm,
}

const EXTENSIONS: &str = "`.png`, `.ppm` or `.pnm` (P6), `.bmp`, or `.pfm` (linear floats)";

/// The format of `path`: from its extension. Standard output, and an existing file that is
/// not a regular one (a device, a FIFO: names that seldom have an extension), take
/// `--image-format`, PNG by default, unless their name has a known extension. An unknown
/// extension on a file is a usage error.
pub fn image_format(path: &Path, flag: Option<ImageFormatArg>) -> Result<ImageFormat, Failure> {
    // The first thing wrong with a directory is that it is one, whatever its name.
    if !output::is_stdout(path) && path.is_dir() {
        return Err(output::cannot_write(path, "it is a directory"));
    }
    let stream = output::is_stdout(path)
        || std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir());
    let ext = path
        .extension()
        .filter(|_| !output::is_stdout(path))
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let by_ext = match ext.as_deref() {
        Some("png") => Some(ImageFormat::Png),
        Some("ppm" | "pnm") => Some(ImageFormat::Ppm),
        Some("bmp") => Some(ImageFormat::Bmp),
        Some("pfm") => Some(ImageFormat::Pfm),
        _ => None,
    };
    let by_flag = flag.map(|f| match f {
        ImageFormatArg::Png => ImageFormat::Png,
        ImageFormatArg::Ppm => ImageFormat::Ppm,
        ImageFormatArg::Bmp => ImageFormat::Bmp,
    });
    match (by_ext, by_flag) {
        (Some(e), Some(f)) if e != f => Err(Failure::Message(format!(
            "`--image-format` disagrees with the extension of `{}`\nhelp: leave out \
             `--image-format`: a file's format comes from its extension",
            path.display()
        ))),
        (Some(e), _) => Ok(e),
        (None, f) if stream => Ok(f.unwrap_or(ImageFormat::Png)),
        (None, _) => {
            let what = match &ext {
                Some(e) => format!("unknown image format `.{e}`"),
                None => "no extension to tell the image format".to_string(),
            };
            Err(Failure::Message(format!(
                "cannot write `{}`: {what}\nhelp: name the file with {EXTENSIONS}",
                path.display()
            )))
        }
    }
}

/// `err` (an SDL5002 caused by the image flags) as a usage error naming the flags.
fn usage_of_flags(args: &RenderArgs, d: &sdlc_diag::Diagnostic) -> Failure {
    let mut flags = format!("--width {} --height {}", args.width, args.height);
    match (args.quality, args.adaptive) {
        (Some(q), _) => flags.push_str(&format!(" --quality {q}")),
        (None, Some(t)) => flags.push_str(&format!(
            " --adaptive {t} --adaptive-depth {}{}",
            args.adaptive_depth,
            match args.adaptive_pattern {
                crate::args::AdaptivePatternArg::Grid => "",
                crate::args::AdaptivePatternArg::Sobol => " --adaptive-pattern sobol",
            }
        )),
        (None, None) => flags.push_str(&format!(" --spp {}", args.spp)),
    }
    let mut m = format!("`{flags}`: {}", d.message);
    for help in &d.help {
        m.push_str(&format!("\nhelp: {help}"));
    }
    m.push_str(&format!("\nhelp: for more, run `sdlc explain {}`", d.code));
    Failure::Message(m)
}

/// `--threads`, capped at [`THREADS_PER_CORE`] per core with a warning (0 stays "all cores").
fn capped_threads(g: &Global, asked: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cap = cores.saturating_mul(THREADS_PER_CORE);
    if asked <= cap {
        return asked;
    }
    if !g.quiet {
        output::eprintln(&format!(
            "{}: `--threads {asked}` is more than {THREADS_PER_CORE} per core on {}: using {cap}",
            super::level(g, sdlc_diag::Severity::Warning),
            super::plural(cores, "core")
        ));
    }
    cap
}

/// The scene's camera with the flags applied; a camera the flags make degenerate (the rule of
/// SDL2011) is a usage error naming them.
fn effective_camera(
    args: &RenderArgs,
    scene: &sdlc_ir::Camera,
) -> Result<sdlc_ir::Camera, Failure> {
    let camera = sdlc_ir::Camera {
        eye: args.eye.unwrap_or(scene.eye),
        look: args.look.unwrap_or(scene.look),
        up: args.up.unwrap_or(scene.up),
        view_angle: args.fov.unwrap_or(scene.view_angle),
    };
    let given: Vec<String> = [
        ("--eye", args.eye),
        ("--look", args.look),
        ("--up", args.up),
    ]
    .into_iter()
    .filter_map(|(flag, v)| v.map(|[x, y, z]| format!("{flag} {x},{y},{z}")))
    .collect();
    match camera.degeneracy() {
        Some(why) if !given.is_empty() => Err(Failure::Message(format!(
            "`{}` makes the camera degenerate: {why}\nnote: the same camera in a scene file \
             is SDL2011 (`sdlc explain SDL2011`)",
            given.join(" ")
        ))),
        _ => Ok(camera),
    }
}

/// The distance from the eye to the look-at point, the `f` of the depth integrator's grey
/// f / (f + t).
fn focus(c: &sdlc_ir::Camera) -> f64 {
    (0..3)
        .map(|k| (c.eye[k] - c.look[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The darkest grey of the depth image, at the farthest visible point (black is a miss).
const FAR_GREY: f64 = 0.2;

/// Spreads the depth integrator's grey over the depth range the image shows: white at the
/// nearest hit, [`FAR_GREY`] at the farthest, linear in distance; misses stay black. The
/// renderer's grey f / (f + t) gives t back exactly for one sample a pixel (and the mean of
/// its samples' greys for more).
fn normalise_depth(
    out: &mut RenderOutput,
    f: f64,
    encoding: sdlc_render::film::encoding::Encoding,
) {
    let t_of = |v: f64| (v > 0.0 && f > 0.0).then(|| f * (1.0 / v - 1.0));
    let (near, far) = out
        .linear
        .chunks_exact(3)
        .filter_map(|c| t_of(c[0]))
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        });
    let range = far - near;
    for c in out.linear.chunks_exact_mut(3) {
        let grey = match t_of(c[0]) {
            Some(t) if range > 0.0 => 1.0 - (1.0 - FAR_GREY) * (t - near) / range,
            Some(_) => 1.0,
            None => 0.0,
        };
        c.fill(grey);
    }
    out.image.rgb = out.linear.iter().map(|&c| encoding.byte(c)).collect();
}

/// The files render-time diagnostics of an IR scene point into. Their spans come from the
/// IR's `origins`, which are offsets into the SDL file it was lowered from, not into the JSON:
/// that file is loaded (as file 0) when it can be found, otherwise the diagnostics are shown
/// without a snippet rather than with a wrong one.
fn origin_sources(scene: &sdlc_ir::Scene, base_dir: &Path) -> SourceMap {
    let mut sources = SourceMap::new();
    if let Some((name, bytes)) = super::origin_file(scene, base_dir) {
        sources.add(name, bytes);
    }
    sources
}

fn progress_bar(height: u32) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(u64::from(height));
    let style = indicatif::ProgressStyle::with_template(
        // `wide_bar` takes the width left over, so the line never wraps on a narrow terminal.
        "rendering [{wide_bar}] {pos}/{len} rows, {left} left",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .with_key(
        "left",
        |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
            let left = eta_seconds(
                state.elapsed().as_secs_f64(),
                state.pos(),
                state.len().unwrap_or(0),
            );
            let _ = w.write_str(&match left {
                Some(s) => format_seconds(s),
                None => "?".to_string(),
            });
        },
    )
    .progress_chars("=> ");
    bar.set_style(style);
    bar
}

/// The time left after `done` of `total` rows took `elapsed` seconds: the rows still to do at
/// the average cost of the rows done so far (the whole run's rate, not the last few rows',
/// which on a scene with an empty sky are far cheaper than the rest); `None` before the first.
fn eta_seconds(elapsed: f64, done: u64, total: u64) -> Option<f64> {
    (done > 0).then(|| elapsed * total.saturating_sub(done) as f64 / done as f64)
}

/// `42s`, `3m 05s`, `2h 01m`.
fn format_seconds(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m {:02}s", s / 60, s % 60),
        _ => format!("{}h {:02}m", s / 3600, s / 60 % 60),
    }
}

fn encode(out: &RenderOutput, format: ImageFormat) -> Result<Vec<u8>, String> {
    let img = &out.image;
    let pixels = u64::from(img.width) * u64::from(img.height);
    if out.linear.len() as u64 != pixels * 3 {
        return Err(format!(
            "renderer returned {} colours for a {}x{} image",
            out.linear.len(),
            img.width,
            img.height
        ));
    }
    encode_rgb(&img.rgb, img.width, img.height, Some(&out.linear), format)
}

/// RGB8 pixels (row 0 at the top) in `format`; PFM takes the linear colours, which only a
/// render has (`None` from `assemble`).
pub(crate) fn encode_rgb(
    rgb: &[u8],
    w: u32,
    h: u32,
    linear: Option<&[f64]>,
    format: ImageFormat,
) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    if rgb.len() as u64 != u64::from(w) * u64::from(h) * 3 {
        return Err(format!("{} bytes for a {w}x{h} image", rgb.len()));
    }
    let mut bytes = Vec::new();
    let colour = image::ExtendedColorType::Rgb8;
    let result = match format {
        ImageFormat::Png => {
            // Speed over size: fdeflate's fastest mode on the Sub filter alone took 4.9 M
            // instructions for a 640×480 render against 10.6 M with the adaptive filter
            // (which tries all five on every row), for a file 10 % larger (88 kB, 80 kB).
            use image::codecs::png::{CompressionType, FilterType, PngEncoder};
            PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Sub)
                .write_image(rgb, w, h, colour)
        }
        ImageFormat::Ppm => image::codecs::pnm::PnmEncoder::new(&mut bytes)
            .with_subtype(image::codecs::pnm::PnmSubtype::Pixmap(
                image::codecs::pnm::SampleEncoding::Binary,
            ))
            .write_image(rgb, w, h, colour),
        ImageFormat::Bmp => {
            image::codecs::bmp::BmpEncoder::new(&mut bytes).write_image(rgb, w, h, colour)
        }
        ImageFormat::Pfm => {
            let linear = linear.ok_or("a PFM needs the linear colours of a render")?;
            write_pfm(&mut bytes, w, h, linear);
            Ok(())
        }
    };
    result.map_err(|e| format!("cannot encode the image: {e}"))?;
    Ok(bytes)
}

/// A colour portable float map: `PF`, the size, `-1` (little-endian), then the rows bottom
/// to top, three 32-bit floats a pixel.
fn write_pfm(out: &mut Vec<u8>, w: u32, h: u32, linear: &[f64]) {
    out.extend_from_slice(format!("PF\n{w} {h}\n-1.0\n").as_bytes());
    let row = w as usize * 3;
    for r in linear.chunks_exact(row.max(1)).rev() {
        for &c in r {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
}

fn summary_line(args: &RenderArgs, path: &Path, out: &RenderOutput, total: f64) -> String {
    let s = out.stats;
    format!(
        "rendered {} {}x{} {} in {total:.2} s (prepare {:.2} s, trace {:.2} s): {} primary, {} shadow, {} reflected, {} refracted rays",
        if output::is_stdout(path) {
            "<stdout>".to_string()
        } else {
            path.display().to_string()
        },
        out.image.width,
        out.image.height,
        match (args.quality, args.adaptive) {
            // Primary rays per pixel, averaged: what the adaptive sampler ended up spending.
            (Some(q), _) => format!(
                "quality {q} ({:.1} spp)",
                s.primary as f64 / (f64::from(out.image.width) * f64::from(out.image.height))
            ),
            (None, Some(t)) => format!(
                "adaptive {t} ({:.1} spp)",
                s.primary as f64 / (f64::from(out.image.width) * f64::from(out.image.height))
            ),
            (None, None) => format!("{} spp", args.spp),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_uses_the_average_of_the_work_done() {
        assert_eq!(eta_seconds(1.0, 0, 480), None);
        // 120 of 480 rows in 1 s: 360 rows left at 120 rows a second.
        assert_eq!(eta_seconds(1.0, 120, 480), Some(3.0));
        assert_eq!(eta_seconds(3.0, 480, 480), Some(0.0));
        assert_eq!(format_seconds(2.6), "3s");
        assert_eq!(format_seconds(185.0), "3m 05s");
        assert_eq!(format_seconds(7260.0), "2h 01m");
    }

    #[test]
    fn pfm_is_bottom_row_first() {
        let mut out = Vec::new();
        write_pfm(&mut out, 1, 2, &[1.0, 1.0, 1.0, 0.5, 0.25, 2.0]);
        let header = b"PF\n1 2\n-1.0\n";
        assert_eq!(&out[..header.len()], header);
        let floats: Vec<f32> = out[header.len()..]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        assert_eq!(floats, [0.5, 0.25, 2.0, 1.0, 1.0, 1.0]);
    }
}
