//! `sdlc check FILE|- …`: compile each file and print every diagnostic to stdout.

use super::report::Reporter;
use super::{Counts, FAILED, Global, INPUT_ERRORS, summary};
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
        // A source map per file: nothing refers across files, and memory stays bounded by
        // the largest input rather than growing with the number of files.
        let mut sources = SourceMap::new();
        let mut compiled = super::compile(&mut sources, input, g);
        super::check_pixmaps(&mut compiled, &sources, &g.limits.render_limits().pixmap);
        diags_of_empty_scene(&mut compiled);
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

/// The whole-scene lints (SDL3009, SDL3010; docs/language.md §2.1), only for a scene without
/// errors: a scene that lost objects to an error is not empty on purpose.
fn diags_of_empty_scene(c: &mut super::Compiled) {
    if !c.diags.iter().any(sdlc_diag::Diagnostic::is_error) {
        let found = sdlc_lower::empty_scene(&c.scene, c.file);
        c.diags.extend(found);
    }
}
