//! `sdlc lower FILE|- [-o FILE] [--compact] [--strip-spans]`: the scene IR as JSON.

use super::{Counts, Global, INPUT_ERRORS, eprint_diagnostics, summary};
use crate::args::LowerArgs;
use crate::output::{self, Failure};
use sdlc_span::SourceMap;

pub fn run(args: &LowerArgs, g: &Global) -> Result<u8, Failure> {
    let input = output::read_input(&args.file, g.limits.max_input_bytes())?;
    let name = input.name.clone();
    let mut sources = SourceMap::new();
    let compiled = super::compile(&mut sources, input, g);
    let (mut scene, mut diags) = (compiled.scene, compiled.diags);
    sdlc_diag::sort(&mut diags);
    eprint_diagnostics(g, &diags, &sources);

    let counts = Counts::of(&diags);
    if !g.quiet
        && let Some(line) = summary(g, "lower", &name, counts)
    {
        output::eprintln(&line);
    }
    if counts.errors > 0 {
        return Ok(INPUT_ERRORS);
    }

    if args.strip_spans {
        scene.origins = sdlc_ir::Origins::default();
    }
    let mut json = sdlc_ir::to_json(&scene, !args.compact);
    if !json.ends_with('\n') {
        json.push('\n');
    }
    match &args.output {
        Some(path) => {
            output::write_output(path, json.as_bytes())?;
            if g.verbose {
                output::eprintln(&format!("wrote `{}`", path.display()));
            }
        }
        None => output::print(&json)?,
    }
    Ok(0)
}
