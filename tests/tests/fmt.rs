//! The formatter (`sdlc_fmt`, docs/formatting.md) on every committed scene and on the real
//! corpus in `../shared/hill_sdl_corpus` (required under `CI=true`): idempotent, every token
//! and comment kept, the IR unchanged (the fuzz body `fmt_in` checks all of it), in every
//! dialect; and the formatted text of each committed scene is a snapshot.

use sdlc_parser::Dialect;
use sdlc_tests::fuzz::fmt_in;
use sdlc_tests::hostile::{all_files, is_cli_only, repo_root};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

fn scene_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = all_files(dir);
    files.retain(|p| {
        !matches!(
            p.extension().and_then(|e| e.to_str()),
            Some(
                "py" | "snap"
                    | "png"
                    | "md"
                    | "expect"
                    | "rs"
                    | "json"
                    | "3vn"
                    | "bmp"
                    | "ppm"
                    | "pov"
            )
        )
    });
    files.retain(|p| p.extension().is_none_or(|e| e != "sdl") || !is_cli_only(p));
    files
}

/// Runs the properties over `files` in each of `dialects`; returns how many were formatted.
fn check_all(files: &[PathBuf], dialects: &[Dialect]) -> usize {
    let mut failures = Vec::new();
    let mut formatted = 0;
    for path in files {
        let Ok(data) = std::fs::read(path) else {
            continue;
        };
        let dir = path.parent().unwrap_or(Path::new("."));
        for &dialect in dialects {
            match catch_unwind(AssertUnwindSafe(|| fmt_in(&data, dialect, dir))) {
                Ok(true) => formatted += 1,
                Ok(false) => {}
                Err(_) => failures.push(format!("{} ({})", path.display(), dialect.flag())),
            }
        }
    }
    assert!(
        failures.is_empty(),
        "the formatter broke a property on:\n{}",
        failures.join("\n")
    );
    formatted
}

#[test]
fn committed_scenes_keep_tokens_comments_and_ir_and_format_idempotently() {
    let root = repo_root();
    let mut files = Vec::new();
    for dir in ["scenes", "tests/corpus", "tests/ui"] {
        files.extend(scene_files(&root.join(dir)));
    }
    assert!(files.len() > 50, "only {} files", files.len());
    let formatted = check_all(&files, &Dialect::ALL);
    assert!(formatted > 50, "only {formatted} formatted");
    // The hostile inputs (macro bombs, huge files) in Hill's dialect only: they compile slowly
    // and use no dialect keyword.
    let hostile = scene_files(&root.join("tests/hostile"));
    assert!(hostile.len() > 50, "only {} files", hostile.len());
    check_all(&hostile, &[Dialect::Hill]);
}

#[test]
fn the_hill_corpus_keeps_tokens_comments_and_ir() {
    let dir = repo_root().join("../shared/hill_sdl_corpus");
    if !dir.is_dir() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true but the real-world corpus {} is missing",
            dir.display()
        );
        return;
    }
    let files = scene_files(&dir);
    assert!(files.len() >= 8, "only {} files", files.len());
    let formatted = check_all(&files, &Dialect::ALL);
    assert!(formatted >= 5, "only {formatted} formatted");
}

#[test]
fn formatted_committed_scenes() {
    let root = repo_root();
    let mut files = scene_files(&root.join("scenes"));
    files.extend(scene_files(&root.join("tests/corpus/ok")));
    for path in files {
        let data = std::fs::read(&path).expect("readable");
        let name = path
            .strip_prefix(&root)
            .unwrap_or(&path)
            .to_string_lossy()
            .replace(['/', '\\'], "__");
        let text = match sdlc_fmt::format(&data, Dialect::Hill) {
            Ok(out) => String::from_utf8_lossy(&out).into_owned(),
            Err(errors) => format!("not formatted: {} syntax errors", errors.len()),
        };
        insta::assert_snapshot!(format!("fmt__{name}"), text);
    }
}
