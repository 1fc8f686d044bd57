//! The front end's output, fingerprinted: for every scene of `scenes/`, every file of the test
//! corpora (`tests/corpus`, `tests/ui`, `tests/hostile`), the real-world corpus
//! (`../shared/hill_sdl_corpus`, every file) and the benchmark scenes of `../shared/bench`, a
//! hash of the parser's tree and diagnostics, of every diagnostic of `compile` (code,
//! severity, message, every label and span, notes, help, fixes, expansion chain, in order) and
//! of the IR's JSON bytes. On every one of these files the IR's hand-written JSON writer is
//! also compared with serde_json's (`sdlc_ir::json::to_json_serde`), pretty and compact,
//! with and without origins: the same bytes, or the test fails naming the file; and
//! compiling without origins (`Options::origins`, as `sdlc check` does) must give the same
//! diagnostics and the same scene but for its origins.
//!
//! The snapshot was taken before the front end was rewritten for speed (issue 12): a change
//! to any of these outputs, however small, changes a line. Under `CI=true` a missing
//! `../shared` fails the test instead of leaving its files out.

use sdlc_lower::{Dialect, Options};
use sdlc_span::{FileId, SourceMap};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// FNV-1a, 64 bits: a stable hash with no dependency.
fn fnv(bytes: &[u8]) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    h.add(bytes);
    h.0
}

struct Fnv(u64);

impl Fnv {
    fn add(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

impl Write for Fnv {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.add(s.as_bytes());
        Ok(())
    }
}

/// The hash of `v`'s `Debug` text, without building the text.
fn debug_hash(v: &impl std::fmt::Debug) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let _ = write!(h, "{v:?}");
    h.0
}

/// The hash of the AST's `Debug` as it read when a word argument held its own text
/// (`value: Word("a.3vn")`): the text is now the source at the argument's span, and putting
/// it back keeps the hashes of the snapshot, which so still prove the tree unchanged.
fn ast_hash(ast: &sdlc_parser::ast::Scene, src: &[u8]) -> u64 {
    const WORD: &str = "value: Word, span: Span { file: FileId(";
    let debug = format!("{ast:?}");
    let mut out = String::with_capacity(debug.len());
    let mut rest = debug.as_str();
    while let Some(at) = rest.find(WORD) {
        out.push_str(&rest[..at]);
        let after = &rest[at + WORD.len()..];
        let close = after.find('}').expect("a span ends");
        // `0), start: 5, end: 9 `
        let fields: Vec<u32> = after[..close]
            .split(|c: char| !c.is_ascii_digit())
            .filter(|n| !n.is_empty())
            .map(|n| n.parse().expect("a number"))
            .collect();
        let [file, start, end] = fields[..] else {
            panic!("span fields: {}", &after[..close]);
        };
        let text = std::str::from_utf8(&src[start as usize..end as usize]).expect("ASCII word");
        let _ = write!(
            out,
            "value: Word({text:?}), span: Span {{ file: FileId({file}), start: {start}, end: {end} }}"
        );
        rest = &after[close + 1..];
    }
    out.push_str(rest);
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let _ = h.write_str(&out);
    h.0
}

/// The repository root, relative to the test's working directory (cargo runs it in the
/// package's directory): messages that name a scene's directory then read the same in every
/// checkout, so the hashes do not depend on where the repository is.
fn repo() -> PathBuf {
    PathBuf::from("../..")
}

/// Every file under `dir`, sorted, as paths relative to `root`.
fn files(root: &Path, dir: &str, ext: Option<&str>) -> Vec<String> {
    let mut out = Vec::new();
    let mut todo = vec![root.join(dir)];
    while let Some(d) = todo.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else if ext.is_none_or(|x| p.extension().is_some_and(|e| e == x))
                && let Ok(rel) = p.strip_prefix(root)
            {
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    out.sort();
    out
}

fn shared() -> Option<PathBuf> {
    let dir = repo().join("../shared");
    if dir.join("hill_sdl_corpus").is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "CI=true but {} is missing",
        dir.display()
    );
    None
}

/// One line: the file (and its variant), then the hashes of its outputs.
fn fingerprint(root: &Path, rel: &str, variant: &str, opts: &Options) -> String {
    let path = root.join(rel);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let (ast, parse_diags) = sdlc_parser::parse_in(FileId(0), &bytes, opts.dialect);
    let ast_hash = ast_hash(&ast, &bytes);
    let parse_hash = debug_hash(&parse_diags);
    let mut sources = SourceMap::new();
    let file = sources.add(rel, bytes);
    let base = path.parent().unwrap_or(Path::new("."));
    let (scene, diags) = sdlc_lower::compile_with(&sources, file, base, opts);
    let diag_hash = debug_hash(&diags);
    let json = sdlc_ir::to_json(&scene, true);
    same_as_serde(&format!("{rel}{variant}"), &json, &scene);
    // Without origins (as `sdlc check` compiles): the same diagnostics, the same scene
    // but for its origins.
    let bare_opts = Options {
        origins: false,
        ..*opts
    };
    let (bare, bare_diags) = sdlc_lower::compile_with(&sources, file, base, &bare_opts);
    assert!(
        bare_diags == diags,
        "{rel}{variant}: diagnostics change without origins"
    );
    assert!(
        bare.origins.is_empty(),
        "{rel}{variant}: origins were recorded"
    );
    let mut stripped = scene.clone();
    stripped.origins = sdlc_ir::Origins::default();
    assert!(
        bare == stripped,
        "{rel}{variant}: the scene changes without origins"
    );
    format!(
        "{rel}{variant}: ast {ast_hash:016x}, parse {} {parse_hash:016x}, diags {} {diag_hash:016x}, ir {} {:016x}\n",
        parse_diags.len(),
        diags.len(),
        json.len(),
        fnv(json.as_bytes())
    )
}

/// The hand-written writer's bytes (`pretty`, already made) against serde_json's, and the
/// compact form and the form without origins (`--strip-spans`) of both.
fn same_as_serde(name: &str, pretty: &str, scene: &sdlc_ir::Scene) {
    use sdlc_ir::json::to_json_serde;
    let first_difference = |a: &str, b: &str| {
        let at = a.bytes().zip(b.bytes()).take_while(|(x, y)| x == y).count();
        let from = at.saturating_sub(80);
        format!(
            "{name}: the hand-written IR writer differs from serde_json at byte {at}:\n{:?}\n{:?}",
            a.get(from..(at + 80).min(a.len())),
            b.get(from..(at + 80).min(b.len()))
        )
    };
    let reference = to_json_serde(scene, true);
    assert!(
        pretty == reference,
        "{}",
        first_difference(pretty, &reference)
    );
    let (hand, reference) = (sdlc_ir::to_json(scene, false), to_json_serde(scene, false));
    assert!(hand == reference, "{}", first_difference(&hand, &reference));
    if !scene.origins.is_empty() {
        let mut bare = scene.clone();
        bare.origins = sdlc_ir::Origins::default();
        for p in [true, false] {
            let (hand, reference) = (sdlc_ir::to_json(&bare, p), to_json_serde(&bare, p));
            assert!(hand == reference, "{}", first_difference(&hand, &reference));
        }
    }
}

fn variants() -> Vec<(String, Options)> {
    let mut out = Vec::new();
    for dialect in Dialect::ALL {
        for allow_missing in [false, true] {
            let name = format!(
                " [{}{}]",
                dialect.flag(),
                if allow_missing { ", allow-missing" } else { "" }
            );
            let opts = Options {
                dialect,
                allow_missing,
                ..Options::default()
            };
            out.push((name, opts));
        }
    }
    out
}

#[test]
fn front_end_outputs_are_unchanged() {
    let root = repo();
    let mut out = String::new();
    // Scenes and the snapshot corpus under every dialect and flag; the ui and hostile files
    // (hundreds, some expanding to millions of statements) in Hill's dialect.
    let all = variants();
    for rel in files(&root, "scenes", Some("sdl")).into_iter().chain(files(
        &root,
        "tests/corpus",
        Some("sdl"),
    )) {
        for (name, opts) in &all {
            out.push_str(&fingerprint(&root, &rel, name, opts));
        }
    }
    for rel in files(&root, "tests/ui", Some("sdl"))
        .into_iter()
        .chain(files(&root, "tests/hostile", Some("sdl")))
    {
        out.push_str(&fingerprint(&root, &rel, "", &Options::default()));
    }
    // The fuzzer's slow inputs expand to about a million objects: under the fuzz bodies'
    // limit of 10^5 statements, as `sdlc_tests::fuzz` runs them.
    let mut fuzz = Options::default();
    fuzz.expand.max_statements = 100_000;
    for rel in files(&root, "tests/hostile/fuzz/pipeline", None) {
        out.push_str(&fingerprint(&root, &rel, " [limit 1e5]", &fuzz));
    }
    insta::assert_snapshot!("repository", out);

    let Some(shared) = shared() else {
        return;
    };
    let mut out = String::new();
    let mut corpus = files(&shared, "hill_sdl_corpus", None);
    corpus.extend(
        files(&shared, "bench", Some("sdl"))
            .into_iter()
            .filter(|f| {
                // Scenes generated into the folder by `gen_many.py` are not part of it.
                !f.contains("many_") || f.ends_with("many_32.sdl")
            }),
    );
    assert!(corpus.len() >= 12, "only {} corpus files", corpus.len());
    for rel in corpus {
        for (name, opts) in &all {
            let _ = write!(out, "{}", fingerprint(&shared, &rel, name, opts));
        }
    }
    insta::assert_snapshot!("shared", out);
}
