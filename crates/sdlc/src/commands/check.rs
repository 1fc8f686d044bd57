//! `sdlc check FILE|- …`: compile each file and print every diagnostic to stdout.

use super::{Counts, FAILED, Global, INPUT_ERRORS, summary};
use crate::args::{CheckArgs, FormatArg};
use crate::output::{self, Failure};
use sdlc_diag::render::{Config, Format};
use sdlc_diag::{Code, Diagnostic, Severity, registry};
use sdlc_span::SourceMap;

pub fn run(args: &CheckArgs, g: &Global) -> Result<u8, Failure> {
    let policy = Policy::new(&args.deny, &args.allow)?;
    let format = match args.format {
        FormatArg::Human => Format::Human,
        FormatArg::Short => Format::Short,
        FormatArg::Json => Format::Json,
    };
    let config = Config {
        format,
        color: format == Format::Human && output::use_color(g.color, output::stdout_is_terminal()),
    };

    let mut status = 0u8;
    for path in &args.files {
        let input = match output::read_input(path, g.limits.max_input_bytes()) {
            Ok(input) => input,
            Err(Failure::Message(m)) => {
                // Keep checking the other files; the run still fails with status 2.
                output::eprintln(&format!("{}: {m}", super::level(g, Severity::Error)));
                status = FAILED;
                continue;
            }
            Err(e) => return Err(e),
        };
        let name = input.name.clone();
        // A source map per file: nothing refers across files, and memory stays bounded by
        // the largest input rather than growing with the number of files.
        let mut sources = SourceMap::new();
        let mut compiled = super::compile(&mut sources, input, g);
        super::check_pixmaps(&mut compiled, &sources, &g.limits.render_limits().pixmap);
        let mut diags = compiled.diags;
        policy.apply(&mut diags);
        sdlc_diag::sort(&mut diags);
        output::print(&sdlc_diag::render::render(&diags, &sources, &config))?;

        let counts = Counts::of(&diags);
        if counts.errors > 0 {
            status = status.max(INPUT_ERRORS);
        }
        if !g.quiet {
            match summary(g, "check", &name, counts) {
                Some(line) => output::eprintln(&line),
                None if g.verbose => output::eprintln(&format!("checked `{name}`: no problems")),
                None => {}
            }
        }
    }
    Ok(status)
}

/// The `-D` and `-A` options.
#[derive(Debug, Default)]
struct Policy {
    deny_warnings: bool,
    deny: Vec<Code>,
    allow: Vec<Code>,
}

impl Policy {
    fn new(deny: &[String], allow: &[String]) -> Result<Self, Failure> {
        let mut p = Policy::default();
        for d in deny {
            if d == "warnings" {
                p.deny_warnings = true;
            } else {
                p.deny.push(lint(d, "-D")?);
            }
        }
        for a in allow {
            if a == "warnings" {
                return Err(Failure::Message(
                    "`-A warnings` is not supported: allow lints one by one (`-A SDL3006`)".into(),
                ));
            }
            let code = lint(a, "-A")?;
            if code.info().severity == Severity::Error {
                return Err(Failure::Message(format!(
                    "cannot allow `{code}` ({}): it is an error, not a lint",
                    code.name()
                )));
            }
            p.allow.push(code);
        }
        Ok(p)
    }

    /// Drops allowed diagnostics and turns denied warnings into errors (with a note saying
    /// why, as rustc does).
    fn apply(&self, diags: &mut Vec<Diagnostic>) {
        diags.retain(|d| !self.allow.contains(&d.code));
        for d in diags.iter_mut() {
            if d.severity != Severity::Warning {
                continue;
            }
            let by = if self.deny.contains(&d.code) {
                format!("`-D {}`", d.code.name())
            } else if self.deny_warnings {
                "`-D warnings`".to_string()
            } else {
                continue;
            };
            d.severity = Severity::Error;
            d.notes
                .push(format!("{by} turned this warning into an error"));
        }
    }
}

/// A code given to `-D`/`-A`: `SDL3006`, `sdl3006`, `3006` or `unused-def`.
fn lint(key: &str, option: &str) -> Result<Code, Failure> {
    if let Some(code) = lookup_code(key) {
        return Ok(code);
    }
    let mut message = format!("unknown lint `{key}` given to `{option}`");
    if let Some(s) = suggest_code(key) {
        message.push_str(&format!("\nhelp: did you mean `{s}`?"));
    }
    Err(Failure::Message(message))
}

/// Finds a code by `SDLnnnn` (any case), bare digits or kebab-case name.
pub fn lookup_code(key: &str) -> Option<Code> {
    let key = key.trim();
    registry::lookup(key).or_else(|| {
        (key.len() == 4 && key.bytes().all(|b| b.is_ascii_digit()))
            .then(|| registry::lookup(&format!("SDL{key}")))
            .flatten()
    })
}

/// The closest code or name to a misspelt one.
pub fn suggest_code(key: &str) -> Option<&'static str> {
    let candidates = registry::CODES.iter().flat_map(|c| [c.code, c.name]);
    sdlc_diag::suggest::suggest(key, candidates)
}
