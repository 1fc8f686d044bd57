//! UI tests: every `tests/ui/**/*.sdl` declares the diagnostics the whole pipeline
//! (`sdlc_lower::compile`: parse, expand, lower) must emit for it, in comments of exactly this
//! form, anywhere in the file (on their own line or after code):
//!
//! ```text
//! !@ SDL0005 3:15-3:18
//! ```
//!
//! meaning: a diagnostic with code SDL0005 whose primary span runs from line 3 column 15 to
//! line 3 column 18 (1-based, end column exclusive, columns as `SourceFile::line_col` counts
//! them). The multiset of (code, span) emitted must equal the annotated one exactly; on a
//! mismatch the test prints both lists and what differs. Mesh and pixmap paths resolve
//! against the file's directory.

use sdlc_span::{SourceFile, SourceMap};
use std::path::{Path, PathBuf};

fn ui_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("ui")
}

/// All `.sdl` files under `dir`, sorted (an explicit stack: no recursion on directory depth).
fn sdl_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "sdl") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// One expectation: `SDLnnnn L1:C1-L2:C2`, kept in that text form for readable diffs.
type Expect = String;

/// Parses the `!@` annotations of a file; a malformed one is an error (so a typo cannot
/// silently drop an expectation).
fn annotations(bytes: &[u8]) -> Result<Vec<Expect>, String> {
    let text = String::from_utf8_lossy(bytes);
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut rest = line;
        while let Some(i) = rest.find("!@") {
            rest = &rest[i + 2..];
            let mut words = rest.split_whitespace();
            let (Some(code), Some(span)) = (words.next(), words.next()) else {
                return Err(format!("line {}: `!@` needs a code and a span", n + 1));
            };
            let code_ok = code.len() == 7
                && code.starts_with("SDL")
                && code[3..].bytes().all(|b| b.is_ascii_digit());
            let span_ok = span
                .split_once('-')
                .map(|(a, b)| [a, b])
                .is_some_and(|ends| {
                    ends.iter().all(|e| {
                        e.split_once(':').is_some_and(|(l, c)| {
                            l.parse::<u32>().is_ok_and(|l| l > 0)
                                && c.parse::<u32>().is_ok_and(|c| c > 0)
                        })
                    })
                });
            if !code_ok || !span_ok {
                return Err(format!(
                    "line {}: malformed annotation `!@ {code} {span}` (want `!@ SDLnnnn L1:C1-L2:C2`)",
                    n + 1
                ));
            }
            out.push(format!("{code} {span}"));
        }
    }
    Ok(out)
}

fn emitted(path: &Path, bytes: Vec<u8>) -> Vec<Expect> {
    let mut sources = SourceMap::new();
    let id = sources.add(path.display().to_string(), bytes.clone());
    let base = path.parent().unwrap_or(Path::new("."));
    let (_, diags) = sdlc_lower::compile(&sources, id, base);
    let file = SourceFile::new("", bytes);
    diags
        .iter()
        .map(|d| {
            let s = d.primary_span();
            if s.file != id {
                return format!("{} <in another file: {}>", d.code, d.message);
            }
            let (a, b) = (file.line_col(s.start), file.line_col(s.end));
            format!("{} {}:{}-{}:{}", d.code, a.line, a.column, b.line, b.column)
        })
        .collect()
}

/// Multiset difference `a - b`.
fn minus(a: &[Expect], b: &[Expect]) -> Vec<Expect> {
    let mut left: Vec<&Expect> = b.iter().collect();
    let mut out = Vec::new();
    for x in a {
        match left.iter().position(|y| *y == x) {
            Some(i) => {
                left.swap_remove(i);
            }
            None => out.push(x.clone()),
        }
    }
    out
}

#[test]
fn ui_annotations_match_emitted_diagnostics() {
    let files = sdl_files(&ui_dir());
    assert!(
        !files.is_empty(),
        "no ui files under {}",
        ui_dir().display()
    );
    let mut failures = Vec::new();
    for path in &files {
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut want = match annotations(&bytes) {
            Ok(w) => w,
            Err(e) => {
                failures.push(format!("{}: {e}", path.display()));
                continue;
            }
        };
        let mut got = emitted(path, bytes);
        want.sort();
        got.sort();
        if want != got {
            failures.push(format!(
                "{}\n  annotated: {want:?}\n  emitted:   {got:?}\n  missing:   {:?}\n  unexpected: {:?}",
                path.display(),
                minus(&want, &got),
                minus(&got, &want),
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} ui files do not match:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn annotation_syntax() {
    assert_eq!(
        annotations(b"cube !@ SDL0007 1:6-1:7\n!@ SDL0004 2:1-2:9 !@ SDL3001 3:1-3:2"),
        Ok(vec![
            "SDL0007 1:6-1:7".to_string(),
            "SDL0004 2:1-2:9".to_string(),
            "SDL3001 3:1-3:2".to_string()
        ])
    );
    assert!(annotations(b"!@ SDL05 1:1-1:2").is_err());
    assert!(annotations(b"!@ SDL0005 1:1").is_err());
    assert!(annotations(b"!@ SDL0005 0:1-1:2").is_err());
    assert!(annotations(b"!@").is_err());
    assert_eq!(
        minus(&["a".into(), "a".into()], &["a".into()]),
        vec!["a".to_string()]
    );
}

/// Every code the parser can emit (its registry stage is `Parse`) is exercised by at least one
/// file in `tests/ui/syntax/`.
#[test]
fn every_parser_code_has_a_syntax_ui_file() {
    let mut seen = std::collections::BTreeSet::new();
    for path in sdl_files(&ui_dir().join("syntax")) {
        let bytes = std::fs::read(&path).unwrap_or_default();
        for a in annotations(&bytes).unwrap_or_default() {
            seen.insert(a.split(' ').next().unwrap_or("").to_string());
        }
    }
    let missing: Vec<_> = sdlc_diag::registry::all()
        .filter(|c| c.info().stage == sdlc_diag::registry::Stage::Parse)
        .map(|c| c.as_str())
        .filter(|c| !seen.contains(*c))
        .collect();
    assert!(missing.is_empty(), "no syntax ui file for {missing:?}");
}
