//! The front-end driver shared by `sdlc check` (and `lower`, `render`) and the language
//! server: one input (SDL or IR JSON) to its scene and every diagnostic `sdlc check` reports,
//! so that the server's diagnostics are exactly the command's.
//!
//! [`check`] is what `sdlc check` runs on one input before `-D`/`-A` and sorting:
//! [`compile`] (lex → parse → expand → lower, or IR JSON validation), then the pixmaps
//! decoded as `render` will decode them ([`check_pixmaps`]), then the whole-scene lints of an
//! error-free scene ([`empty_scene_lints`]).

use sdlc_diag::{Diagnostic, registry};
use sdlc_span::{FileId, SourceMap, Span};
use std::path::PathBuf;

/// One input, read whole.
#[derive(Debug, Clone)]
pub struct Input {
    /// The name diagnostics show: the path as given, or `<stdin>`.
    pub name: String,
    pub bytes: Vec<u8>,
    /// Where relative mesh and pixmap paths are resolved.
    pub base_dir: PathBuf,
    /// Whether the name ends in `.json` (the input is then IR JSON).
    pub json_name: bool,
    /// Whether the name ends in `.sdl` or `.dat`: SDL whatever its first byte (a stray `{`
    /// is an SDL error, not JSON).
    pub sdl_name: bool,
    /// The input is larger than the limit; `bytes` is then empty.
    pub too_large: bool,
}

/// How inputs are compiled and checked.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The lowering's options (limits, dialect, `--allow-missing`).
    pub lower: sdlc_lower::Options,
    /// The limits of decoded pixmaps.
    pub pixmap: sdlc_render::texture::PixmapLimits,
    /// `--max-input-mib`, for the message of SDL0013.
    pub max_input_mib: u64,
}

/// Everything `sdlc check` reports about `input` (unsorted, before `-D`/`-A`).
pub fn check(sources: &mut SourceMap, input: Input, options: &Options) -> Compiled {
    let mut compiled = compile(sources, input, options);
    check_pixmaps(&mut compiled, sources, &options.pixmap);
    empty_scene_lints(&mut compiled);
    compiled
}

/// The whole-scene lints (SDL3009, SDL3010; docs/language.md §2.1), only for a scene without
/// errors: a scene that lost objects to an error is not empty on purpose.
pub fn empty_scene_lints(c: &mut Compiled) {
    if !c.diags.iter().any(Diagnostic::is_error) {
        let found = sdlc_lower::empty_scene(&c.scene, c.file);
        c.diags.extend(found);
    }
}

/// The front end's result for one input.
#[derive(Debug)]
pub struct Compiled {
    /// The input's file in the source map.
    pub file: FileId,
    /// Where the scene's relative mesh and pixmap paths are resolved.
    pub base_dir: PathBuf,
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
pub fn compile(sources: &mut SourceMap, input: Input, options: &Options) -> Compiled {
    let is_ir = input.json_name || (!input.sdl_name && looks_like_json(&input.bytes));
    let base_dir = input.base_dir;
    let too_large = input.too_large;
    let file = sources.add(input.name, input.bytes);
    if too_large {
        return Compiled {
            file,
            base_dir,
            scene: sdlc_ir::Scene::empty(),
            diags: vec![self::too_large(file, options.max_input_mib)],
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
    let (scene, diags) = sdlc_lower::compile_with(sources, file, &base_dir, &options.lower);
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

/// IR JSON, as opposed to SDL: the first non-blank byte (after a UTF-8 BOM) is `{`. Asked
/// only of inputs whose name says neither (`.json` is IR; `.sdl` and `.dat` are SDL, where a
/// leading `{` is an error to report, SDL0009) and of standard input; valid SDL has no
/// braces outside a `def` body, and a `def` starts with a word.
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
                    .map(|d| locate_pixmap(d, sources, c.file, &image_paths(&one))),
            );
        }
    }
    if let Some(path) = &c.scene.settings.background_image
        && unreported(path)
        && let Err(d) = sdlc_render::texture::Backdrop::load(&c.scene, &c.base_dir, limits, (1, 1))
    {
        found.push(locate_pixmap(*d, sources, c.file, &[path.as_str()]));
    }
    c.diags.extend(found);
}

/// The image files a scene names: its pixmaps, then its background image.
pub fn image_paths(scene: &sdlc_ir::Scene) -> Vec<&str> {
    let pixmaps = scene.pixmaps.iter().map(|p| p.path.as_str());
    pixmaps
        .chain(scene.settings.background_image.as_deref())
        .collect()
}

/// The pixmap loader knows paths, not source positions (the IR keeps none for pixmaps), so
/// its diagnostics sit at the start of file 0. This moves such a diagnostic into `file`, onto
/// the first place the path among `paths` it names is written there (as a whole word, or a
/// JSON string), or leaves it at the start of `file`.
pub fn locate_pixmap(
    mut d: Diagnostic,
    sources: &SourceMap,
    file: FileId,
    paths: &[&str],
) -> Diagnostic {
    let unplaced = d.primary_span() == Span::default();
    if !unplaced {
        return d;
    }
    let text = sources.get(file).map_or(&[][..], |f| f.bytes());
    let span = paths
        .iter()
        .filter(|p| !p.is_empty() && d.message.contains(&format!("`{p}`")))
        .find_map(|p| {
            let start = find_word(text, p.as_bytes())?;
            Some(Span::from_range(file, start..start + p.len()))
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
