//! One module per subcommand; each `run` returns the exit status (0 or 1, or 2 for a
//! failure it reported itself) or a [`crate::output::Failure`].

pub mod assemble;
pub mod check;
pub mod completions;
pub mod explain;
pub mod fix;
pub mod fmt;
pub mod lower;
pub mod lsp;
pub mod render;
pub mod report;

use crate::args::ColorChoice;
use crate::output;
use sdlc_diag::{Diagnostic, Severity};
use sdlc_span::SourceMap;

/// The global options.
#[derive(Debug)]
pub struct Global {
    pub color: ColorChoice,
    pub quiet: bool,
    pub verbose: bool,
    pub limits: crate::args::Limits,
    pub scene: crate::args::SceneOptions,
}

/// Runs one of the editor tools.
pub fn editor(command: &crate::args::EditorCommand, g: &Global) -> Result<u8, output::Failure> {
    use crate::args::EditorCommand;
    match command {
        EditorCommand::Fmt(a) => fmt::run(a, g),
        EditorCommand::Lsp(_) => lsp::run(g),
        EditorCommand::Completions(a) => completions::completions(a),
        EditorCommand::Man(_) => completions::man(),
    }
}

/// Exit status: the input has errors.
pub const INPUT_ERRORS: u8 = 1;
/// Exit status: sdlc itself failed.
pub const FAILED: u8 = 2;

/// Error and warning counts.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counts {
    pub errors: usize,
    pub warnings: usize,
}

impl Counts {
    pub fn of(diags: &[Diagnostic]) -> Self {
        let errors = diags
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count();
        Counts {
            errors,
            warnings: diags.len() - errors,
        }
    }
}

pub fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("{n} {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// `error` / `warning` for a stderr line, coloured like rustc when stderr gets colour.
pub fn level(g: &Global, severity: Severity) -> String {
    if output::use_color(g.color, output::stderr_is_terminal()) {
        let c = match severity {
            Severity::Error => "\x1b[1;31m",
            Severity::Warning => "\x1b[1;33m",
        };
        format!("{c}{}\x1b[0m", severity.as_str())
    } else {
        severity.as_str().to_string()
    }
}

/// The rustc-style summary after diagnostics, e.g.
/// ``error: could not lower `x.sdl` due to 2 previous errors; 1 warning emitted``; `None` when
/// there is nothing to say.
pub fn summary(g: &Global, verb: &str, name: &str, counts: Counts) -> Option<String> {
    if counts.errors > 0 {
        let mut s = format!(
            "{}: could not {verb} `{name}` due to {}",
            level(g, Severity::Error),
            plural(counts.errors, "previous error")
        );
        if counts.warnings > 0 {
            s.push_str(&format!("; {} emitted", plural(counts.warnings, "warning")));
        }
        Some(s)
    } else if counts.warnings > 0 {
        Some(format!(
            "{}: `{name}` generated {}",
            level(g, Severity::Warning),
            plural(counts.warnings, "warning")
        ))
    } else {
        None
    }
}

pub use sdlc_driver::{Compiled, image_paths, locate_pixmap, looks_like_json, origin_file};

/// The driver's options for this run (limits, dialect, `--allow-missing`).
pub fn driver_options(global: &Global) -> sdlc_driver::Options {
    let mut lower = global.limits.lower_options();
    lower.dialect = global.scene.dialect.into();
    lower.allow_missing = global.scene.allow_missing;
    sdlc_driver::Options {
        lower,
        pixmap: global.limits.render_limits().pixmap,
        max_input_mib: global.limits.max_input_mib(),
    }
}

/// An input read by the CLI, as the driver takes it.
pub fn driver_input(input: output::Input) -> sdlc_driver::Input {
    sdlc_driver::Input {
        name: input.name,
        bytes: input.bytes,
        base_dir: input.base_dir,
        json_name: input.json_name,
        sdl_name: input.sdl_name,
        too_large: input.too_large,
    }
}

/// Loads `input` into `sources` and runs the front end on it (`sdlc_driver::compile`).
pub fn compile(sources: &mut SourceMap, input: output::Input, global: &Global) -> Compiled {
    sdlc_driver::compile(sources, driver_input(input), &driver_options(global))
}
