//! The command line, as clap derive types. Parsing only: no I/O happens here.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  sdlc check scene.sdl                    report every problem in a scene
  sdlc check --format short a.sdl b.sdl   one line per diagnostic
  sdlc check -D warnings -A unused-def -  read stdin; warnings fail, unused macros are fine
  sdlc lower scene.sdl -o scene.json      the scene IR as JSON
  sdlc check scene.json                   validate IR (references, numbers, ranges)
  sdlc render scene.sdl -o out.png --width 320 --height 240 --spp 4
  sdlc render scene.sdl                   write scene.png in the current directory
  sdlc render scene.sdl -o out.pfm        linear floating-point colours (also .ppm, .bmp)
  sdlc render scene.json -o out.png       render IR written by `sdlc lower`
  sdlc explain SDL0004                    what a diagnostic code means (or: explain unknown-keyword)
  sdlc explain                            list every diagnostic code

Exit status: 0 no errors (warnings allowed unless -D warnings), 1 the input has errors,
2 sdlc itself failed (unreadable file, bad arguments, internal error).";

#[derive(Parser, Debug)]
#[command(
    name = "sdlc",
    version,
    about = "Compiler toolchain and Whitted ray tracer for Hill's Scene Description Language",
    after_long_help = EXAMPLES,
    propagate_version = true
)]
pub struct Cli {
    /// When to use colour: `auto` = when the output is a terminal and NO_COLOR is not set.
    #[arg(long, value_enum, default_value_t = ColorChoice::Auto, global = true)]
    pub color: ColorChoice,
    /// Print less: no summary lines and no progress bar.
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// Print more: a summary even when there is nothing to report.
    #[arg(short, long, global = true)]
    pub verbose: bool,
    #[command(subcommand)]
    pub command: Command,
}

/// The front end's resource limits (every subcommand that reads a scene). The defaults are
/// far above any real scene; raise one when a generated scene needs it. Each limit exceeded is
/// a diagnostic, never a crash or a hang.
#[derive(Debug, Clone, Copy, clap::Args)]
#[command(next_help_heading = "Limits")]
pub struct FrontLimits {
    /// Largest input file, in MiB (SDL0013).
    #[arg(long, value_name = "MIB", default_value_t = 64)]
    pub max_input_mib: u64,
    /// Most statements macro expansion may produce (SDL1010).
    #[arg(long, value_name = "N", default_value_t = 10_000_000)]
    pub max_expansion: u64,
    /// Deepest nesting of macro uses (SDL1009).
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub max_macro_depth: u32,
    /// Deepest nesting of booleans (SDL2013).
    #[arg(long, value_name = "N", default_value_t = 256)]
    pub max_csg_depth: usize,
    /// Most `push`es open at once (SDL2015).
    #[arg(long, value_name = "N", default_value_t = 100_000)]
    pub max_push_depth: usize,
    /// Most vertices, normals or faces of one mesh (SDL2012).
    #[arg(long, value_name = "N", default_value_t = 4_000_000)]
    pub max_mesh_size: u64,
}

impl Default for FrontLimits {
    fn default() -> Self {
        FrontLimits {
            max_input_mib: 64,
            max_expansion: 10_000_000,
            max_macro_depth: 64,
            max_csg_depth: 256,
            max_push_depth: 100_000,
            max_mesh_size: 4_000_000,
        }
    }
}

/// The limits of pixmaps (`check` and `render` decode them).
#[derive(Debug, Clone, Copy, clap::Args)]
#[command(next_help_heading = "Limits")]
pub struct PixmapLimits {
    /// Largest width or height of a pixmap, in pixels (SDL5003).
    #[arg(long, value_name = "N", default_value_t = sdlc_render::texture::MAX_SIDE)]
    pub max_pixmap_side: u32,
    /// Most pixels of a pixmap (SDL5003).
    #[arg(long, value_name = "N", default_value_t = sdlc_render::texture::MAX_PIXELS)]
    pub max_pixmap_pixels: u64,
}

impl Default for PixmapLimits {
    fn default() -> Self {
        PixmapLimits {
            max_pixmap_side: sdlc_render::texture::MAX_SIDE,
            max_pixmap_pixels: sdlc_render::texture::MAX_PIXELS,
        }
    }
}

/// The limits of a rendered image (`render` only).
#[derive(Debug, Clone, Copy, clap::Args)]
#[command(next_help_heading = "Limits")]
pub struct ImageLimits {
    /// Most pixels of a rendered image, width × height (SDL5002).
    #[arg(long, value_name = "N", default_value_t = sdlc_render::MAX_PIXELS)]
    pub max_pixels: u64,
    /// Most camera samples of a render, width × height × samples per pixel (SDL5002).
    #[arg(long, value_name = "N", default_value_t = sdlc_render::MAX_SAMPLES)]
    pub max_samples: u64,
}

impl Default for ImageLimits {
    fn default() -> Self {
        ImageLimits {
            max_pixels: sdlc_render::MAX_PIXELS,
            max_samples: sdlc_render::MAX_SAMPLES,
        }
    }
}

/// Every limit a command runs under: the ones its subcommand takes as flags, the defaults
/// for the rest.
#[derive(Debug, Clone, Copy, Default)]
pub struct Limits {
    pub front: FrontLimits,
    pub pixmap: PixmapLimits,
    pub image: ImageLimits,
}

/// How SDL input is read (docs/language.md §6): by `check`, `lower` and `render`.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
#[command(next_help_heading = "Scene input")]
pub struct SceneOptions {
    /// The SDL dialect: Hill's, or a student extension that adds keywords.
    #[arg(long, value_enum, default_value_t = DialectArg::Hill)]
    pub dialect: DialectArg,
    /// A missing mesh, `extrude` profile or background image leaves its object out, and a
    /// missing pixmap shows a magenta and black checker: each a warning, not an error.
    #[arg(long)]
    pub allow_missing: bool,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum DialectArg {
    /// Hill's SDL (with sdlc's `camera` and `textureType`).
    #[default]
    Hill,
    /// ECE 660 student extensions: `extrude`, `texturedCube`, `pawn`.
    #[value(name = "ece660")]
    Ece660,
    /// ECE 661 student extensions: `taperedTube`, `wineglass`, `backgroundImage`.
    #[value(name = "ece661")]
    Ece661,
}

impl From<DialectArg> for sdlc_lower::Dialect {
    fn from(d: DialectArg) -> Self {
        match d {
            DialectArg::Hill => sdlc_lower::Dialect::Hill,
            DialectArg::Ece660 => sdlc_lower::Dialect::Ece660,
            DialectArg::Ece661 => sdlc_lower::Dialect::Ece661,
        }
    }
}

impl Limits {
    pub fn max_input_bytes(&self) -> u64 {
        self.front.max_input_mib.saturating_mul(1 << 20)
    }

    pub fn max_input_mib(&self) -> u64 {
        self.front.max_input_mib
    }

    /// The lowering's options with these limits.
    pub fn lower_options(&self) -> sdlc_lower::Options {
        let f = &self.front;
        let mut o = sdlc_lower::Options::default();
        o.expand.max_statements = f.max_expansion;
        o.expand.max_depth = f.max_macro_depth;
        o.max_csg_depth = f.max_csg_depth;
        o.max_push_depth = f.max_push_depth;
        o.mesh.max_vertices = f.max_mesh_size;
        o.mesh.max_normals = f.max_mesh_size;
        o.mesh.max_faces = f.max_mesh_size;
        // A mesh file may be as large as a scene file.
        o.mesh.max_bytes = self.max_input_bytes().max(o.mesh.max_bytes);
        o
    }

    /// The renderer's limits.
    pub fn render_limits(&self) -> sdlc_render::RenderLimits {
        sdlc_render::RenderLimits {
            max_pixels: self.image.max_pixels,
            max_samples: self.image.max_samples,
            pixmap: sdlc_render::texture::PixmapLimits {
                max_side: self.pixmap.max_pixmap_side,
                max_pixels: self.pixmap.max_pixmap_pixels,
            },
            ..Default::default()
        }
    }
}

/// How diagnostics are printed and which count: every subcommand that prints them.
#[derive(Args, Debug, Clone)]
#[command(next_help_heading = "Diagnostics")]
pub struct DiagArgs {
    /// Output format of the diagnostics.
    #[arg(long, value_enum, default_value_t = FormatArg::Human)]
    pub format: FormatArg,
    /// Deny: `warnings` makes every warning an error; a lint's code or name makes that one an
    /// error.
    #[arg(short = 'D', long = "deny", value_name = "LINT")]
    pub deny: Vec<String>,
    /// Allow: drop the diagnostics of this lint (`SDL3006` or `unused-def`).
    #[arg(short = 'A', long = "allow", value_name = "LINT")]
    pub allow: Vec<String>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check scenes and print every diagnostic (to stdout).
    Check(CheckArgs),
    /// Compile a scene to the scene IR (JSON).
    Lower(LowerArgs),
    /// Render a scene (SDL or IR JSON) to an image (PNG, PPM, BMP or PFM).
    // Boxed: the render flags are many times the size of any other command's.
    Render(Box<RenderArgs>),
    /// Explain a diagnostic code (`SDL0004` or its name, `unknown-keyword`), or list them all.
    Explain(ExplainArgs),
    /// Put the parts of one frame (`render --tile`/`--region`) together into the whole image.
    Assemble(AssembleArgs),
    #[command(flatten)]
    Editor(EditorCommand),
}

/// The editor tools (docs/editors.md, docs/formatting.md).
#[derive(Subcommand, Debug)]
pub enum EditorCommand {
    /// Format scenes in place (only whitespace changes; see docs/formatting.md).
    Fmt(FmtArgs),
    /// Run the language server on standard input and output (see docs/editors.md).
    Lsp(LspArgs),
    /// Print a shell completion script (bash, zsh or fish) to standard output.
    Completions(CompletionsArgs),
    /// Print the man page (roff) of sdlc to standard output.
    Man(ManArgs),
}

#[derive(Args, Debug)]
pub struct FmtArgs {
    /// Scene files to format in place (each written whole or not at all); `-` reads standard
    /// input and writes the formatted scene to standard output.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Write nothing: name each file that would change and exit with 1 if any would.
    #[arg(long)]
    pub check: bool,
    /// The SDL dialect (its keywords are checked for syntax errors).
    #[arg(long, value_enum, default_value_t = DialectArg::Hill)]
    pub dialect: DialectArg,
}

#[derive(Args, Debug)]
pub struct LspArgs {
    /// Accepted for editors that pass it (VS Code's client does); the server always speaks
    /// over standard input and output.
    #[arg(long, hide = true)]
    pub stdio: bool,
    #[command(flatten)]
    pub scene: SceneOptions,
    #[command(flatten)]
    pub front: FrontLimits,
    #[command(flatten)]
    pub pixmap: PixmapLimits,
}

#[derive(Args, Debug)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: ShellArg,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShellArg {
    Bash,
    Zsh,
    Fish,
}

#[derive(Args, Debug)]
pub struct ManArgs {}

/// `check --fix`: apply the diagnostics' suggested edits (docs/editors.md).
#[derive(Args, Debug, Clone, Copy, Default)]
#[command(next_help_heading = "Fixes")]
pub struct FixArgs {
    /// Apply every machine-applicable fix in place (atomically), then report what remains.
    #[arg(long)]
    pub fix: bool,
    /// With `--fix` or `--diff`: also apply the fixes that may be incorrect (did-you-mean).
    #[arg(long)]
    pub unsafe_fixes: bool,
    /// Print the fixes as a unified diff instead of writing them (implies `--fix`'s choice of
    /// fixes; nothing is written).
    #[arg(long)]
    pub diff: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ColorChoice {
    Auto,
    Always,
    Never,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// Source snippets with labels, notes and help.
    Human,
    /// `file:line:col: error[SDLnnnn]: message`, one line each.
    Short,
    /// JSON Lines in the shape of rustc's JSON diagnostics.
    Json,
}

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Scene files: SDL, or IR JSON (a `.json` name, or content starting with `{` under a
    /// name other than `.sdl`/`.dat`), which is validated; `-` reads standard input.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    #[command(flatten)]
    pub diag: DiagArgs,
    #[command(flatten)]
    pub scene: SceneOptions,
    #[command(flatten)]
    pub front: FrontLimits,
    #[command(flatten)]
    pub pixmap: PixmapLimits,
    #[command(flatten)]
    pub fixes: FixArgs,
}

#[derive(Args, Debug)]
pub struct LowerArgs {
    /// Scene file (SDL, or IR JSON, which is validated and written back); `-` reads standard
    /// input.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Write the IR to this file (whole or not at all) instead of standard output (`-`).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// One line of JSON instead of indented JSON.
    #[arg(long)]
    pub compact: bool,
    /// Leave out the source locations (`origins`).
    #[arg(long)]
    pub strip_spans: bool,
    #[command(flatten)]
    pub diag: DiagArgs,
    #[command(flatten)]
    pub scene: SceneOptions,
    #[command(flatten)]
    pub front: FrontLimits,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum IntegratorArg {
    /// Shadows, reflection and refraction.
    Whitted,
    /// The surface normal of the first hit as a colour.
    Normals,
    /// The distance to the first hit as grey: white at the nearest visible point, dark grey
    /// at the farthest, black where nothing is hit.
    Depth,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AdaptivePatternArg {
    /// Corners of four squares, recursively (POV-Ray's `+AM2`).
    Grid,
    /// Whole-pixel Owen-scrambled Sobol rounds of 4, 16, … samples.
    Sobol,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SamplerArg {
    /// Jittered √n × √n grid (n-rooks when n is not a square).
    Stratified,
    /// Owen-scrambled Sobol sequence, seeded per pixel.
    Sobol,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FilterArg {
    /// The pixel's square (Hill's).
    Box,
    /// Gaussian, σ = 0.5 pixel, radius 1.5.
    Gaussian,
    /// Mitchell–Netravali, B = C = 1/3, radius 2.
    Mitchell,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EncodingArg {
    /// round(255·c): no transfer curve (Hill's).
    Linear,
    /// The sRGB transfer curve, then round(255·c).
    Srgb,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene: SDL, or IR JSON (a `.json` name, or content starting with `{` under a name
    /// other than `.sdl`/`.dat`); `-` reads standard input.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// The image to write (whole or not at all), in the format its extension names: `.png`,
    /// `.ppm`/`.pnm` (binary P6), `.bmp`, or `.pfm` (linear floating point, unclamped); `-`
    /// writes to standard output. Without it: `STEM.png` in the current directory, STEM
    /// being the scene file's name without its extension.
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// The image format on standard output (`-o -`) or a device or FIFO without an image
    /// extension (PNG by default); a file's format is its extension's.
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub image_format: Option<ImageFormatArg>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640, value_parser = clap::value_parser!(u32).range(1..))]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 480, value_parser = clap::value_parser!(u32).range(1..))]
    pub height: u32,
    /// Samples per pixel (1 = the pixel centre).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub spp: u32,
    /// Adaptive anti-aliasing (POV-Ray `+A`-like, replaces --spp): refine a pixel while its
    /// samples differ by more than THRESHOLD in some channel (0.1 is POV-Ray's `+A0.1`).
    #[arg(long, value_name = "THRESHOLD", value_parser = parse_threshold)]
    pub adaptive: Option<f64>,
    /// Subdivision levels of adaptive anti-aliasing below the pixel (POV-Ray's `+R`).
    #[arg(long, value_name = "N", default_value_t = 3, requires = "adaptive",
          value_parser = clap::value_parser!(u32).range(0..=4))]
    pub adaptive_depth: u32,
    /// How adaptive anti-aliasing refines a pixel: `grid` (POV-Ray's `+AM2`, corners of
    /// ever smaller squares) or `sobol` (whole-pixel rounds of 4, 16, … Owen-scrambled
    /// samples, which average texture finer than a pixel instead of aliasing it).
    #[arg(long, value_enum, value_name = "PATTERN", default_value_t = AdaptivePatternArg::Grid,
          requires = "adaptive")]
    pub adaptive_pattern: AdaptivePatternArg,
    /// Refine a pixel also when its first samples differ by more than THRESHOLD from one of
    /// its four neighbours' (POV-Ray's `+AM1` test, on top of the corners): catches fine
    /// texture whose few first samples agree by chance, at the price of more rays next to
    /// every edge.
    #[arg(long, requires = "adaptive")]
    pub adaptive_neighbours: bool,
    /// Sampling picked from the measured time-against-error curve (docs/accuracy.md): preset
    /// N, 1 to 4, reaches the mean FLIP of POV-Ray's N-th usual setting (`-A`,
    /// `+A0.3 +AM1 +R3`, `+A0.1 +AM2 +R3`, `+A0.05 +AM2 +R4`) in a fraction of its time.
    /// Replaces --spp and --adaptive.
    #[arg(long, value_name = "N", conflicts_with_all = ["spp", "adaptive"],
          value_parser = clap::value_parser!(u32).range(1..=4))]
    pub quality: Option<u32>,
    /// How a pixel's samples are placed when --spp is above 1.
    #[arg(long, value_enum, default_value_t = SamplerArg::Stratified)]
    pub sampler: SamplerArg,
    /// Reconstruction filter of uniform sampling (adaptive sampling is always box).
    #[arg(long, value_enum, default_value_t = FilterArg::Box)]
    pub filter: FilterArg,
    /// How linear colours become bytes: `linear` (Hill's, round(255·c)) or `srgb` (the sRGB
    /// curve first, as POV-Ray and image viewers expect). `.pfm` output is linear either way.
    #[arg(long, value_enum, default_value_t = EncodingArg::Linear)]
    pub encoding: EncodingArg,
    /// Seed of the per-pixel samplers (the image does not depend on --threads).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (0 = all cores; at most 4 per core, more is capped with a warning).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Camera position, overriding the scene's.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<[f64; 3]>,
    /// Point the camera looks at.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub look: Option<[f64; 3]>,
    /// Camera up vector.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Option<[f64; 3]>,
    /// Full vertical view angle in degrees.
    #[arg(long, value_name = "DEG", value_parser = parse_fov)]
    pub fov: Option<f64>,
    /// Move the camera so that every finite object is in view: keep the view direction (the
    /// scene's camera, Hill's default or --eye/--look), look at the objects' bounding sphere
    /// and back off until it fills the frame; planes are ignored. `-v` prints the camera.
    #[arg(long)]
    pub fit: bool,
    /// What to compute per pixel.
    #[arg(long, value_enum, default_value_t = IntegratorArg::Whitted)]
    pub integrator: IntegratorArg,
    /// Print ray counts and times: a table, or (`--stats json`) one JSON object as the last
    /// line of stderr, also with `-q`, with the part's region for tile and region renders.
    #[arg(long, value_enum, value_name = "FORMAT", num_args = 0..=1,
          default_missing_value = "table", require_equals = false)]
    pub stats: Option<StatsFormat>,
    /// Render tile K (from 0) of N: the image split into N bands of whole rows, band K
    /// holding rows ⌊K·H/N⌋ to ⌊(K+1)·H/N⌋. Written as a PNG part for `sdlc assemble`.
    #[arg(long, value_name = "K/N", value_parser = crate::tiles::parse_tile,
          conflicts_with = "region")]
    pub tile: Option<(u32, u32)>,
    /// Render only the half-open pixel rectangle X0..X1 × Y0..Y1 of the image (row 0 at the
    /// top). Written as a PNG part for `sdlc assemble`.
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = crate::tiles::parse_region)]
    pub region: Option<sdlc_render::Region>,
    #[command(flatten)]
    pub diag: DiagArgs,
    #[command(flatten)]
    pub scene: SceneOptions,
    #[command(flatten)]
    pub front: FrontLimits,
    #[command(flatten)]
    pub pixmap: PixmapLimits,
    #[command(flatten)]
    pub image: ImageLimits,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StatsFormat {
    Table,
    Json,
}

#[derive(Args, Debug)]
pub struct AssembleArgs {
    /// The whole image to write, in the format its extension names (`.png`, `.ppm`/`.pnm` or
    /// `.bmp`: parts carry 8-bit pixels, so not `.pfm`; `-` is PNG on standard output);
    /// nothing is written unless every part fits.
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// The parts written by `sdlc render --tile` or `--region`, in any order.
    #[arg(value_name = "PART", required = true)]
    pub parts: Vec<PathBuf>,
    #[command(flatten)]
    pub image: ImageLimits,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ImageFormatArg {
    Png,
    /// Binary PPM (P6).
    Ppm,
    Bmp,
}

#[derive(Args, Debug)]
pub struct ExplainArgs {
    /// `SDLnnnn` (any case, or just the number: `4` is `SDL0004`) or the code's kebab-case name; without it,
    /// the list of every code.
    #[arg(value_name = "CODE")]
    pub code: Option<String>,
}

fn parse_number(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a number", s.trim()))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{}` is not a finite number", s.trim()))
    }
}

/// `X,Y,Z`: three finite numbers separated by commas.
fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [x, y, z] = parts.as_slice() else {
        return Err(format!("expected three numbers `X,Y,Z`, found `{s}`"));
    };
    Ok([parse_number(x)?, parse_number(y)?, parse_number(z)?])
}

fn parse_fov(s: &str) -> Result<f64, String> {
    let v = parse_number(s)?;
    if v > 0.0 && v < 180.0 {
        Ok(v)
    } else {
        Err(format!(
            "the view angle must be between 0 and 180 degrees, found `{s}`"
        ))
    }
}

/// A contrast threshold: a finite number in [0, 1].
fn parse_threshold(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if (0.0..=1.0).contains(&t) => Ok(t),
        _ => Err(format!("`{s}` is not a number between 0 and 1")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn vectors() {
        assert_eq!(parse_vec3("1,-2.5, 3"), Ok([1.0, -2.5, 3.0]));
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,x").is_err());
        assert!(parse_vec3("1,2,inf").is_err());
        assert!(parse_fov("0").is_err());
        assert_eq!(parse_fov("45"), Ok(45.0));
    }
}
