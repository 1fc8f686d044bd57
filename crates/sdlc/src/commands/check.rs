//! `sdlc check FILE|- …`: compile each file and print every diagnostic to stdout.

use super::report::Reporter;
use super::{Counts, FAILED, Global, INPUT_ERRORS, fix, summary};
use crate::args::CheckArgs;
use crate::output::{self, Failure};
use sdlc_diag::Severity;
use sdlc_span::SourceMap;

pub fn run(args: &CheckArgs, g: &Global) -> Result<u8, Failure> {
    let reporter = Reporter::new(&args.diag)?;

    let mut status = 0u8;
    for (i, path) in args.files.iter().enumerate() {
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
        let input = if args.fixes.fix || args.fixes.diff {
            match fixed(args, g, &reporter, path, input)? {
                Fixed::Checked(input) => input,
                Fixed::Done(s) => {
                    status = status.max(s);
                    continue;
                }
            }
        } else {
            input
        };
        // A source map per file: nothing refers across files, and memory stays bounded by
        // the largest input rather than growing with the number of files.
        let mut sources = SourceMap::new();
        let mut options = super::driver_options(g);
        // `check` emits no IR, so the scene needs no origins (no diagnostic uses them).
        options.lower.origins = false;
        let compiled = sdlc_driver::check(&mut sources, super::driver_input(input), &options);
        let mut diags = compiled.diags;
        reporter.apply(&mut diags);
        output::print(&reporter.render(g, &diags, &sources, output::stdout_is_terminal()))?;

        let counts = Counts::of(&diags);
        if counts.errors > 0 {
            status = status.max(INPUT_ERRORS);
        }
        if i + 1 == args.files.len() {
            // The last file's structures die with the process (in the binary): freeing them
            // record by record costs time and nothing else. Earlier files are freed, so
            // memory stays bounded by the largest input.
            output::leave_to_exit(compiled.scene);
            output::leave_to_exit(diags);
            output::leave_to_exit(sources);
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

/// What `--fix`/`--diff` left to do with one input.
enum Fixed {
    /// Check this (the fixed text, or the input when nothing was fixed).
    Checked(output::Input),
    /// Nothing more: `--diff` printed the diff, or the input could not be fixed; the status.
    Done(u8),
}

/// `--fix` and `--diff` on one input: check, apply the chosen fixes, check again, until no
/// fix is left (or [`fix::MAX_ROUNDS`]); then write the file (`--fix`) or print the diff
/// (`--diff`, exit status 1 when it is not empty).
fn fixed(
    args: &CheckArgs,
    g: &Global,
    reporter: &Reporter,
    path: &std::path::Path,
    input: output::Input,
) -> Result<Fixed, Failure> {
    let is_ir = input.json_name || (!input.sdl_name && super::looks_like_json(&input.bytes));
    if input.too_large || is_ir {
        return Ok(Fixed::Checked(input));
    }
    let stdin = output::is_stdout(path);
    if stdin && !args.fixes.diff {
        output::eprintln(&format!(
            "{}: `--fix` cannot rewrite standard input: use `--diff` to see the fixes",
            super::level(g, Severity::Error)
        ));
        return Ok(Fixed::Done(FAILED));
    }
    let original = input.bytes.clone();
    let mut text = input.bytes;
    let mut applied = 0usize;
    for _ in 0..fix::MAX_ROUNDS {
        let mut sources = SourceMap::new();
        let round = output::Input {
            name: input.name.clone(),
            bytes: text.clone(),
            base_dir: input.base_dir.clone(),
            json_name: input.json_name,
            sdl_name: input.sdl_name,
            too_large: false,
        };
        let mut compiled = super::compile(&mut sources, round, g);
        reporter.apply(&mut compiled.diags);
        let edits = fix::chosen(
            &compiled.diags,
            compiled.file,
            args.fixes.unsafe_fixes,
            text.len(),
        );
        if edits.is_empty() {
            break;
        }
        applied += edits.len();
        text = fix::apply(&text, &edits);
    }
    if args.fixes.diff {
        let diff = fix::unified_diff(&input.name, &original, &text);
        output::print(&diff)?;
        return Ok(Fixed::Done(if diff.is_empty() { 0 } else { INPUT_ERRORS }));
    }
    if text != original {
        output::write_output(path, &text)?;
        if !g.quiet {
            output::eprintln(&format!(
                "fixed {} in `{}`",
                super::plural(applied, "problem"),
                input.name
            ));
        }
    }
    Ok(Fixed::Checked(output::Input {
        bytes: text,
        ..input
    }))
}
