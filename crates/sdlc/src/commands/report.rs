//! How every subcommand prints diagnostics: `--format`, `-D` and `-A` (the same options on
//! `check`, `lower` and `render`).

use super::Global;
use crate::args::{DiagArgs, FormatArg};
use crate::output::{self, Failure};
use sdlc_diag::render::{Config, Format};
use sdlc_diag::{Code, Diagnostic, Severity, registry};
use sdlc_span::SourceMap;

/// The diagnostics options of one run.
#[derive(Debug)]
pub struct Reporter {
    format: Format,
    policy: Policy,
}

impl Reporter {
    /// Checks `-D` and `-A` (an unknown lint is a usage error).
    pub fn new(args: &DiagArgs) -> Result<Self, Failure> {
        let format = match args.format {
            FormatArg::Human => Format::Human,
            FormatArg::Short => Format::Short,
            FormatArg::Json => Format::Json,
        };
        Ok(Reporter {
            format,
            policy: Policy::new(&args.deny, &args.allow)?,
        })
    }

    /// Applies `-A` and `-D` to `diags` and sorts them.
    pub fn apply(&self, diags: &mut Vec<Diagnostic>) {
        self.policy.apply(diags);
        sdlc_diag::sort(diags);
    }

    /// `diags` in the chosen format, coloured (human format only) as `--color` says for a
    /// stream that is or is not a terminal.
    pub fn render(
        &self,
        g: &Global,
        diags: &[Diagnostic],
        sources: &SourceMap,
        terminal: bool,
    ) -> String {
        let config = Config {
            format: self.format,
            color: self.format == Format::Human && output::use_color(g.color, terminal),
        };
        sdlc_diag::render::render(diags, sources, &config)
    }

    /// Prints `diags` to stderr (for `lower` and `render`, whose stdout or output file is
    /// the product).
    pub fn eprint(&self, g: &Global, diags: &[Diagnostic], sources: &SourceMap) {
        if !diags.is_empty() {
            output::eprint(&self.render(g, diags, sources, output::stderr_is_terminal()));
        }
    }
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

/// Finds a code by `SDLnnnn` (any case), its number (`4`, `0004`) or kebab-case name.
pub fn lookup_code(key: &str) -> Option<Code> {
    let key = key.trim();
    registry::lookup(key).or_else(|| {
        (!key.is_empty() && key.len() <= 4 && key.bytes().all(|b| b.is_ascii_digit()))
            .then(|| registry::lookup(&format!("SDL{key:0>4}")))
            .flatten()
    })
}

/// The closest code or name to a misspelt one.
pub fn suggest_code(key: &str) -> Option<&'static str> {
    let candidates = registry::CODES.iter().flat_map(|c| [c.code, c.name]);
    sdlc_diag::suggest::suggest(key, candidates)
}

#[cfg(test)]
mod tests {
    use super::lookup_code;

    #[test]
    fn codes_by_number() {
        for key in ["4", "04", "0004", "SDL0004", "sdl0004", "unknown-keyword"] {
            assert_eq!(
                lookup_code(key).map(|c| c.as_str()),
                Some("SDL0004"),
                "{key}"
            );
        }
        for key in ["", "00004", "4a", "-4"] {
            assert_eq!(lookup_code(key), None, "{key}");
        }
    }
}
