//! What `render`'s flags decide before the scene is read: the renderer's options, the
//! output's name, the thread count, a part's constraints and the effective camera, each a
//! usage error when the flags contradict themselves.

use super::image::ImageFormat;
use crate::args::{IntegratorArg, RenderArgs};
use crate::commands::Global;
use crate::output::{self, Failure};
use sdlc_render::{Integrator, RenderOptions};
use std::path::{Path, PathBuf};

/// The most worker threads per core `--threads` gets; more only cost start-up time.
const THREADS_PER_CORE: usize = 4;

/// A part (`--tile`, `--region`) is always a PNG, which carries its place in its text chunks
/// (the metadata `assemble` reads), and cannot use an integrator that normalises over the
/// whole image.
pub(super) fn check_part_options(
    args: &RenderArgs,
    path: &Path,
    format: ImageFormat,
) -> Result<(), Failure> {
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

pub(super) fn render_options(args: &RenderArgs, g: &Global) -> RenderOptions {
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
pub(super) fn output_path(args: &RenderArgs) -> Result<PathBuf, Failure> {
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

/// `err` (an SDL5002 caused by the image flags) as a usage error naming the flags.
pub(super) fn usage_of_flags(args: &RenderArgs, d: &sdlc_diag::Diagnostic) -> Failure {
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
pub(super) fn capped_threads(g: &Global, asked: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cap = cores.saturating_mul(THREADS_PER_CORE);
    if asked <= cap {
        return asked;
    }
    if !g.quiet {
        output::eprintln(&format!(
            "{}: `--threads {asked}` is more than {THREADS_PER_CORE} per core on {}: using {cap}",
            crate::commands::level(g, sdlc_diag::Severity::Warning),
            crate::commands::plural(cores, "core")
        ));
    }
    cap
}

/// The scene's camera with the flags applied; a camera the flags make degenerate (the rule of
/// SDL2011) is a usage error naming them.
pub(super) fn effective_camera(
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
