//! One module per subcommand; each `run` returns the exit status (0 or 1, or 2 for a
//! failure it reported itself) or a [`crate::output::Failure`].

pub mod assemble;
pub mod check;
pub mod completions;
pub mod explain;
pub mod fix;
pub mod fmt;
pub mod lower;
pub mod render;
pub mod report;

use crate::args::ColorChoice;
use crate::output;
use sdlc_diag::{Diagnostic, Severity, registry};
use sdlc_span::{FileId, SourceMap, Span};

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

/// The front end's result for one input.
#[derive(Debug)]
pub struct Compiled {
    /// The input's file in the source map.
    pub file: FileId,
    /// Where the scene's relative mesh and pixmap paths are resolved.
    pub base_dir: std::path::PathBuf,
    /// The scene (empty when the input had errors that left none).
    pub scene: sdlc_ir::Scene,
    pub diags: Vec<Diagnostic>,
    /// The input was IR JSON rather than SDL.
    pub is_ir: bool,
}

/// Loads `input` into `sources` and runs the front end on it: `sdlc_lower::compile` for
/// SDL, `sdlc_ir::from_json` (syntax, version, shape, validation) for IR JSON, and for an
/// input over the size limit the one diagnostic saying so. Every command accepts both kinds
/// of input, so `check` validates an IR file and `lower` rewrites one.
pub fn compile(sources: &mut SourceMap, input: output::Input, global: &Global) -> Compiled {
    let is_ir = input.json_name || looks_like_json(&input.bytes);
    let base_dir = input.base_dir;
    let too_large = input.too_large;
    let file = sources.add(input.name, input.bytes);
    if too_large {
        return Compiled {
            file,
            base_dir,
            scene: sdlc_ir::Scene::empty(),
            diags: vec![self::too_large(file, global.limits.max_input_mib())],
            is_ir,
        };
    }
    if is_ir {
        let bytes = sources.get(file).map_or(&[][..], |f| f.bytes());
        let (scene, diags) = match sdlc_ir::json::read(file, bytes) {
            Ok(read) => read,
            Err(mut diags) => {
                if !diags.iter().any(Diagnostic::is_error) {
                    // The reader promises errors with its `Err`; never render a non-scene.
                    diags.push(Diagnostic::new(
                        registry::IR_SYNTAX,
                        Span::new(file, 0, 0),
                        "the input is not a valid scene IR",
                    ));
                }
                (sdlc_ir::Scene::empty(), diags)
            }
        };
        let mut diags = diags;
        // Spans past the end of the SDL file the IR names (when that file can be read).
        if let Some((_, source)) = origin_file(&scene, &base_dir) {
            let text = sources.get(file).map_or(&[][..], |f| f.bytes());
            let len = u32::try_from(source.len()).unwrap_or(u32::MAX);
            diags.extend(sdlc_ir::validate_origins_within(&scene, file, text, len));
        }
        return Compiled {
            file,
            base_dir,
            scene,
            diags,
            is_ir,
        };
    }
    let mut options = global.limits.lower_options();
    options.dialect = global.scene.dialect.into();
    options.allow_missing = global.scene.allow_missing;
    let (scene, diags) = sdlc_lower::compile_with(sources, file, &base_dir, &options);
    Compiled {
        file,
        base_dir,
        scene,
        diags,
        is_ir,
    }
}

/// The SDL file an IR scene was lowered from (`origins.file`), with its bytes, when it can be
/// read. The name is as given to `sdlc lower`: relative to where it ran, which is usually the
/// current directory or the IR file's (`base_dir`).
pub fn origin_file(
    scene: &sdlc_ir::Scene,
    base_dir: &std::path::Path,
) -> Option<(String, Vec<u8>)> {
    let name = &scene.origins.file;
    if name.is_empty() || name == "<stdin>" {
        return None;
    }
    let bytes = std::fs::read(name)
        .or_else(|_| std::fs::read(base_dir.join(name)))
        .ok()?;
    Some((name.clone(), bytes))
}

/// IR JSON, as opposed to SDL: the first non-blank byte (after a UTF-8 BOM) is `{`. SDL
/// has no braces outside a `def` body, and a `def` starts with a word.
pub fn looks_like_json(bytes: &[u8]) -> bool {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    bytes.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{')
}

/// `SDL0013` for an input over `max_mib` MiB (reported at its start; the input itself was
/// not read).
pub fn too_large(file: FileId, max_mib: u64) -> Diagnostic {
    Diagnostic::new(
        registry::INPUT_TOO_LARGE,
        Span::new(file, 0, 0),
        format!("the input is larger than {max_mib} MiB"),
    )
    .with_note("sdlc reads scene files and IR of at most this size")
    .with_help("raise the limit with `--max-input-mib` if the file is meant to be this large")
}

/// Decodes every pixmap the scene uses, as `render` will, so that `check` reports an image
/// that is garbage or too large (SDL5001, SDL5003) and not only one that is missing (SDL2009,
/// reported by the lowering; such paths are not tried again).
pub fn check_pixmaps(
    c: &mut Compiled,
    sources: &SourceMap,
    limits: &sdlc_render::texture::PixmapLimits,
) {
    // The paths SDL2009 already names (its message quotes the path first), sorted, so the
    // check below stays O(n log n) even for a scene with thousands of missing pixmaps.
    let mut reported: Vec<&str> = c
        .diags
        .iter()
        .filter(|d| d.code == registry::PIXMAP_FILE_UNREADABLE)
        .filter_map(|d| d.message.split('`').nth(1))
        .collect();
    reported.sort_unstable();
    let unreported = |path: &str| reported.binary_search(&path).is_err();
    // One image at a time, each path once: memory stays that of the largest image, however
    // many `makePixmap` statements name it.
    let mut paths: Vec<&sdlc_ir::Pixmap> = c
        .scene
        .pixmaps
        .iter()
        .filter(|p| unreported(&p.path))
        .collect();
    paths.sort_by(|a, b| a.path.cmp(&b.path));
    paths.dedup_by(|a, b| a.path == b.path);
    let mut found = Vec::new();
    for pixmap in paths {
        let mut one = sdlc_ir::Scene::empty();
        one.pixmaps = vec![pixmap.clone()];
        if let Err(diags) = sdlc_render::texture::Textures::load_within(&one, &c.base_dir, limits) {
            found.extend(
                diags
                    .into_iter()
                    .map(|d| locate_pixmap(d, sources, c.file, &one.pixmaps)),
            );
        }
    }
    c.diags.extend(found);
}

/// The pixmap loader knows paths, not source positions (the IR keeps none for pixmaps), so
/// its diagnostics sit at the start of file 0. This moves such a diagnostic into `file`, onto
/// the first place the path it names is written there (as a whole word, or a JSON string), or
/// leaves it at the start of `file`.
pub fn locate_pixmap(
    mut d: Diagnostic,
    sources: &SourceMap,
    file: FileId,
    pixmaps: &[sdlc_ir::Pixmap],
) -> Diagnostic {
    let unplaced = d.primary_span() == Span::default();
    if !unplaced {
        return d;
    }
    let text = sources.get(file).map_or(&[][..], |f| f.bytes());
    let span = pixmaps
        .iter()
        .filter(|p| !p.path.is_empty() && d.message.contains(&format!("`{}`", p.path)))
        .find_map(|p| {
            let start = find_word(text, p.path.as_bytes())?;
            Some(Span::from_range(file, start..start + p.path.len()))
        })
        .unwrap_or(Span::new(file, 0, 0));
    for l in &mut d.labels {
        if l.primary {
            l.span = span;
            if l.message.is_empty() {
                l.message = "this file".to_string();
            }
        }
    }
    d
}

/// The first occurrence of `word` in `text` with a delimiter (start or end, whitespace or a
/// double quote) on both sides.
fn find_word(text: &[u8], word: &[u8]) -> Option<usize> {
    if word.is_empty() || word.len() > text.len() {
        return None;
    }
    let delimiter = |b: Option<&u8>| b.is_none_or(|&b| b.is_ascii_whitespace() || b == b'"');
    (0..=text.len() - word.len()).find(|&i| {
        text.get(i..i + word.len()) == Some(word)
            && delimiter(i.checked_sub(1).and_then(|j| text.get(j)))
            && delimiter(text.get(i + word.len()))
    })
}

#[cfg(test)]
mod tests {
    use super::find_word;

    #[test]
    fn words_need_delimiters() {
        assert_eq!(find_word(b"makePixmap 1 a.bmp", b"a.bmp"), Some(13));
        assert_eq!(find_word(b"xa.bmp a.bmp", b"a.bmp"), Some(7));
        assert_eq!(find_word(b"{\"path\": \"a.bmp\"}", b"a.bmp"), Some(10));
        assert_eq!(find_word(b"a.bmpx", b"a.bmp"), None);
        assert_eq!(find_word(b"", b"a.bmp"), None);
        assert_eq!(find_word(b"a", b""), None);
    }
}
