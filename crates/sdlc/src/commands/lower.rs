//! `sdlc lower FILE|- [-o FILE] [--compact] [--strip-spans]`: the scene IR as JSON.

use super::report::Reporter;
use super::{Counts, Global, INPUT_ERRORS, summary};
use crate::args::LowerArgs;
use crate::output::{self, Failure};
use sdlc_span::SourceMap;
use std::path::{Component, Path, PathBuf};

pub fn run(args: &LowerArgs, g: &Global) -> Result<u8, Failure> {
    let reporter = Reporter::new(&args.diag)?;
    let output_path = args.output.as_deref().filter(|p| !output::is_stdout(p));
    if let Some(path) = output_path {
        // Fail before the work, not after it, when the IR could not be written anyway.
        output::check_output_dir(path)?;
    }
    let input = output::read_input(&args.file, g.limits.max_input_bytes())?;
    let name = input.name.clone();
    let mut sources = SourceMap::new();
    let compiled = super::compile(&mut sources, input, g);
    let (mut scene, mut diags) = (compiled.scene, compiled.diags);
    reporter.apply(&mut diags);
    reporter.eprint(g, &diags, &sources);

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
    relocate_images(&mut scene, &compiled.base_dir, output_path);
    // Streamed: the JSON (twice the source's size, or more) is never held whole. The pretty
    // form ends with a newline, the compact form gets one.
    let pretty = !args.compact;
    // The IR's writer gathers its bytes in a buffer of its own and hands them on in chunks
    // of 64 KiB (output's buffer passes chunks that large straight through).
    let mut body = |mut w: &mut dyn std::io::Write| {
        sdlc_ir::write_json(&scene, pretty, &mut w)?;
        if !pretty {
            w.write_all(b"\n")?;
        }
        Ok(())
    };
    match &args.output {
        Some(path) => {
            // A product `lower` makes again: replaced atomically, not flushed to disk
            // (`output::Durability`).
            output::write_output_with(path, output::Durability::Regenerable, &mut body)?;
            if g.verbose {
                output::eprintln(&format!("wrote `{}`", path.display()));
            }
        }
        None => output::print_with(&mut body)?,
    }
    // The scene and its sources die with the process (in the binary): freeing a quarter of
    // a million records one by one costs time and nothing else.
    output::leave_to_exit(scene);
    output::leave_to_exit(sources);
    Ok(0)
}

/// Makes the IR's image paths (pixmaps and the background image) self-locating (docs/language.md §2.3, ARCHITECTURE.md "The
/// scene IR"): relative to the directory of the IR file written (`-o FILE`), or absolute
/// when the IR goes to standard output, whose reader's location is unknown. The paths of
/// the input are relative to `base_dir` (the scene file's directory, or an IR input's).
/// A path that cannot be resolved (not UTF-8) is left as it was.
fn relocate_images(scene: &mut sdlc_ir::Scene, base_dir: &Path, out: Option<&Path>) {
    let out_dir = out.and_then(|p| {
        let parent = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        std::fs::canonicalize(parent).ok()
    });
    let settings = &mut scene.settings;
    let paths = scene.pixmaps.iter_mut().map(|p| &mut p.path);
    for path in paths.chain(settings.background_image.as_mut()) {
        let joined = base_dir.join(&*path);
        let Ok(file) = std::fs::canonicalize(&joined).or_else(|_| std::path::absolute(&joined))
        else {
            continue;
        };
        let located = match &out_dir {
            Some(dir) => relative_to(&file, dir),
            None => file,
        };
        if let Some(s) = located.to_str() {
            *path = s.to_string();
        }
    }
}

/// `file` relative to `dir` (both absolute): `..` for each component of `dir` past the
/// common prefix, then the rest of `file`.
fn relative_to(file: &Path, dir: &Path) -> PathBuf {
    let f: Vec<Component> = file.components().collect();
    let d: Vec<Component> = dir.components().collect();
    let common = f.iter().zip(&d).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..d.len() {
        out.push("..");
    }
    for c in &f[common..] {
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::relative_to;
    use std::path::Path;

    #[test]
    fn relative_paths() {
        let r = |f: &str, d: &str| relative_to(Path::new(f), Path::new(d));
        assert_eq!(r("/a/b/t.bmp", "/a/b"), Path::new("t.bmp"));
        assert_eq!(r("/a/b/t.bmp", "/a/b/sub"), Path::new("../t.bmp"));
        assert_eq!(r("/a/t.bmp", "/x/y"), Path::new("../../a/t.bmp"));
        assert_eq!(r("/a/b/c/t.bmp", "/a"), Path::new("b/c/t.bmp"));
    }
}
