//! `sdlc lower FILE|- [-o FILE] [--compact] [--strip-spans]`: the scene IR as JSON.

use super::{Counts, Global, INPUT_ERRORS, eprint_diagnostics, summary};
use crate::args::LowerArgs;
use crate::output::{self, Failure};
use sdlc_span::SourceMap;

pub fn run(args: &LowerArgs, g: &Global) -> Result<u8, Failure> {
    let input = output::read_input(&args.file)?;
    let name = input.name.clone();
    let mut sources = SourceMap::new();
    let (_file, mut scene, mut diags) = super::compile(&mut sources, input);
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
    let mut json = ir_json(&scene, !args.compact)?;
    json.push('\n');
    match &args.output {
        Some(path) => {
            output::write_atomic(path, json.as_bytes())?;
            if g.verbose {
                output::eprintln(&format!("wrote `{}`", path.display()));
            }
        }
        None => output::print(&json)?,
    }
    Ok(0)
}

/// The IR as JSON text (without a final newline).
fn ir_json(scene: &sdlc_ir::Scene, pretty: bool) -> Result<String, Failure> {
    let text = if pretty {
        serde_json::to_string_pretty(scene)
    } else {
        serde_json::to_string(scene)
    };
    text.map_err(|e| Failure::Message(format!("cannot write the IR as JSON: {e}")))
}
