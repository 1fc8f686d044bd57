//! Data-driven front-end corpus: every `tests/corpus/ok/*.sdl` parses without errors (warnings
//! are allowed), every `tests/corpus/err/*.sdl` reports at least one error, and each file's
//! tokens, AST dump and diagnostics are an insta snapshot in `tests/corpus/snapshots/`.
//!
//! Diagnostics are formatted here in a plain, stable text form (not by the renderers, which
//! are tested on their own): `code severity line:col-line:col message`, then one line per
//! label, note, help and fix.

use sdlc_diag::Diagnostic;
use sdlc_span::{FileId, SourceFile};
use std::path::{Path, PathBuf};

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus")
}

fn sdl_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "sdl"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .sdl files in {}", dir.display());
    files
}

/// `line:col` of a byte offset, as `SourceFile::line_col` computes it.
fn pos(file: &SourceFile, offset: u32) -> String {
    let lc = file.line_col(offset);
    format!("{}:{}", lc.line, lc.column)
}

fn render_diag(file: &SourceFile, d: &Diagnostic) -> String {
    let p = d.primary_span();
    let mut out = format!(
        "{} {} {}-{} {}\n",
        d.code,
        d.severity.as_str(),
        pos(file, p.start),
        pos(file, p.end),
        d.message
    );
    for l in &d.labels {
        out.push_str(&format!(
            "  {} {}-{}: {}\n",
            if l.primary { "primary" } else { "label" },
            pos(file, l.span.start),
            pos(file, l.span.end),
            l.message
        ));
    }
    for n in &d.notes {
        out.push_str(&format!("  note: {n}\n"));
    }
    for h in &d.help {
        out.push_str(&format!("  help: {h}\n"));
    }
    for f in &d.fixes {
        out.push_str(&format!(
            "  fix ({:?}) {}-{}: {} -> {:?}\n",
            f.applicability,
            pos(file, f.span.start),
            pos(file, f.span.end),
            f.message,
            f.replacement
        ));
    }
    out
}

/// Parses one file and returns (snapshot text, number of errors).
fn run(path: &Path) -> (String, usize) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (scene, diags) = sdlc_parser::parse(FileId(0), &bytes);
    let file = SourceFile::new(path.display().to_string(), bytes.clone());
    let mut out = String::from("--- tokens\n");
    out.push_str(&sdlc_parser::lex_for_display(&bytes));
    out.push_str("--- ast\n");
    out.push_str(&sdlc_parser::dump::dump(&scene, &bytes));
    out.push_str("--- diagnostics\n");
    for d in &diags {
        let s = d.primary_span();
        assert!(
            s.start <= s.end && s.end as usize <= bytes.len(),
            "{}: span {s} outside the file",
            path.display()
        );
        out.push_str(&render_diag(&file, d));
    }
    (out, diags.iter().filter(|d| d.is_error()).count())
}

fn check(kind: &str, want_errors: bool) {
    let dir = corpus_dir().join(kind);
    for path in sdl_files(&dir) {
        let (text, errors) = run(&path);
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("file");
        if want_errors {
            assert!(
                errors > 0,
                "{}: expected at least one error",
                path.display()
            );
        } else {
            assert_eq!(
                errors,
                0,
                "{}: expected no errors, got\n{text}",
                path.display()
            );
        }
        insta::with_settings!({
            snapshot_path => corpus_dir().join("snapshots"),
            prepend_module_to_snapshot => false,
            omit_expression => true,
            description => format!("{kind}/{stem}.sdl"),
        }, {
            insta::assert_snapshot!(format!("{kind}__{stem}"), text);
        });
    }
}

#[test]
fn ok_corpus_parses_without_errors() {
    check("ok", false);
}

#[test]
fn err_corpus_reports_errors() {
    check("err", true);
}
