//! `sdlc render FILE|- [-o OUT] …`: compile (or read IR JSON), ray trace, write an image in
//! the format the output's extension names.

mod depth;
mod image;
mod options;
mod progress;
mod stats;

pub(crate) use image::encode_rgb;
pub use image::{ImageFormat, image_format};

use super::report::Reporter;
use super::{Counts, FAILED, Global, INPUT_ERRORS, summary};
use crate::args::{RenderArgs, StatsFormat};
use crate::output::{self, Failure};
use crate::tiles;
use depth::{focus, normalise_depth};
use image::encode;
use options::{
    capped_threads, check_part_options, effective_camera, output_path, render_options,
    usage_of_flags,
};
use progress::progress_bar;
use sdlc_render::Integrator;
use sdlc_span::SourceMap;
use stats::{stats_json, stats_table, summary_line};
use std::path::Path;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Instant;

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
    // A product the same command makes again: replaced atomically, not flushed to disk
    // (`output::Durability`; the flush was 2–4 ms of every render).
    output::write_output_with(&out_path, output::Durability::Regenerable, &mut |w| {
        w.write_all(&bytes)
    })?;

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
    // The scene, its source and the image are the biggest structures of the process, which
    // ends with the command: they are left to the exit (`many_128`: 16,401 nodes and their
    // origins, 2 MB of SDL, 7 MB of linear colours).
    output::leave_to_exit((scene, sources, out, bytes));
    Ok(0)
}

/// `X,Y,Z` as the camera flags take it, each number in its shortest exact form.
fn vec3_arg(v: [f64; 3]) -> String {
    format!("{:?},{:?},{:?}", v[0], v[1], v[2])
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
