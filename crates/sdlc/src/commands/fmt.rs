//! `sdlc fmt FILE…|-` and `sdlc fmt --check FILE…`: the formatter (`sdlc_fmt`,
//! docs/formatting.md) on files.
//!
//! A file is rewritten (atomically) only when its formatted text differs; a file with syntax
//! errors is left as it is and its errors are printed to stderr. Exit status: 0 when every
//! file is formatted (or, with `--check`, already was), 1 when a file has syntax errors or
//! `--check` found one to change, 2 when a file cannot be read or written.

use super::{FAILED, Global, INPUT_ERRORS};
use crate::args::FmtArgs;
use crate::output::{self, Failure};
use sdlc_diag::Severity;
use sdlc_diag::render::{Config, Format};
use sdlc_span::SourceMap;

pub fn run(args: &FmtArgs, g: &Global) -> Result<u8, Failure> {
    let dialect = sdlc_lower::Dialect::from(args.dialect);
    let mut status = 0u8;
    for path in &args.files {
        let input = match output::read_input(path, g.limits.max_input_bytes()) {
            Ok(input) if input.too_large => {
                output::eprintln(&format!(
                    "{}: cannot format `{}`: it is larger than {} MiB",
                    super::level(g, Severity::Error),
                    input.name,
                    g.limits.max_input_mib()
                ));
                status = FAILED;
                continue;
            }
            Ok(input) => input,
            Err(Failure::Message(m)) => {
                output::eprintln(&format!("{}: {m}", super::level(g, Severity::Error)));
                status = FAILED;
                continue;
            }
            Err(e) => return Err(e),
        };
        let stdin = output::is_stdout(path);
        match sdlc_fmt::format(&input.bytes, dialect) {
            Ok(formatted) => {
                let changed = formatted != input.bytes;
                if args.check {
                    if changed {
                        output::print(&format!("would reformat `{}`\n", input.name))?;
                        status = status.max(INPUT_ERRORS);
                    }
                } else if stdin {
                    output::print_bytes(&formatted)?;
                } else if changed {
                    if let Err(Failure::Message(m)) = output::write_output(path, &formatted) {
                        output::eprintln(&format!("{}: {m}", super::level(g, Severity::Error)));
                        status = FAILED;
                        continue;
                    }
                    if g.verbose {
                        output::eprintln(&format!("formatted `{}`", input.name));
                    }
                }
            }
            Err(mut errors) => {
                let mut sources = SourceMap::new();
                let file = sources.add(input.name.clone(), input.bytes.clone());
                for d in &mut errors {
                    for l in &mut d.labels {
                        l.span.file = file;
                    }
                    for f in &mut d.fixes {
                        f.span.file = file;
                    }
                }
                let config = Config {
                    format: Format::Human,
                    color: output::use_color(g.color, output::stderr_is_terminal()),
                };
                output::eprint(&sdlc_diag::render::render(&errors, &sources, &config));
                output::eprintln(&format!(
                    "{}: `{}` was not formatted: it has {}",
                    super::level(g, Severity::Error),
                    input.name,
                    super::plural(errors.len(), "syntax error")
                ));
                if stdin && !args.check {
                    // The pipe still gets the scene, unchanged.
                    output::print_bytes(&input.bytes)?;
                }
                status = status.max(INPUT_ERRORS);
            }
        }
    }
    Ok(status)
}
