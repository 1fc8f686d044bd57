//! End-to-end tests of the editor tools of the `sdlc` binary: `fmt`, `check --fix`, `lsp`
//! (JSON-RPC scripts in `tests/editor/lsp/`), `completions` and `man`. Inputs are in
//! `tests/editor/`; files a command rewrites are copied into a scratch directory first.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn editor_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/editor")
}

/// A fresh scratch directory holding copies of `files` from `tests/editor/`.
fn scratch(test: &str, files: &[&str]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdlc-editor-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    for f in files {
        std::fs::copy(editor_dir().join(f), dir.join(f)).expect("copy input");
    }
    dir
}

struct Run {
    status: i32,
    stdout: String,
    stderr: String,
}

impl Run {
    fn transcript(&self) -> String {
        format!(
            "status: {}\n--- stdout\n{}--- stderr\n{}",
            self.status, self.stdout, self.stderr
        )
    }
}

/// `sdlc --color never ARGS…` in `dir`, with `stdin`.
fn sdlc_in(dir: &Path, args: &[&str], stdin: &[u8]) -> Run {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sdlc"))
        .args(["--color", "never"])
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn sdlc");
    let mut pipe = child.stdin.take().expect("stdin pipe");
    pipe.write_all(stdin).expect("write stdin");
    drop(pipe);
    let out = child.wait_with_output().expect("wait for sdlc");
    Run {
        status: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).expect("readable")
}

#[test]
fn fmt_check_names_the_file_and_writes_nothing() {
    let dir = scratch("fmt-check", &["unformatted.sdl"]);
    let before = read(&dir, "unformatted.sdl");
    let run = sdlc_in(&dir, &["fmt", "--check", "unformatted.sdl"], b"");
    insta::assert_snapshot!(run.transcript());
    assert_eq!(read(&dir, "unformatted.sdl"), before);
}

#[test]
fn fmt_rewrites_in_place_and_then_checks_clean() {
    let dir = scratch("fmt-write", &["unformatted.sdl"]);
    let run = sdlc_in(&dir, &["fmt", "unformatted.sdl"], b"");
    assert_eq!(run.status, 0, "{}", run.transcript());
    insta::assert_snapshot!(read(&dir, "unformatted.sdl"));
    let again = sdlc_in(&dir, &["fmt", "--check", "unformatted.sdl"], b"");
    assert_eq!(again.status, 0, "{}", again.transcript());
    assert_eq!(again.stdout, "");
}

#[test]
fn fmt_stdin_to_stdout() {
    let src = std::fs::read(editor_dir().join("unformatted.sdl")).expect("readable");
    let run = sdlc_in(&editor_dir(), &["fmt", "-"], &src);
    assert_eq!(run.status, 0, "{}", run.transcript());
    let dir = scratch("fmt-stdin", &["unformatted.sdl"]);
    sdlc_in(&dir, &["fmt", "unformatted.sdl"], b"");
    assert_eq!(run.stdout, read(&dir, "unformatted.sdl"));
}

#[test]
fn fmt_leaves_a_file_with_syntax_errors_alone() {
    let dir = scratch("fmt-errors", &["syntax_error.sdl", "unformatted.sdl"]);
    let before = read(&dir, "syntax_error.sdl");
    let run = sdlc_in(
        &dir,
        &["fmt", "syntax_error.sdl", "unformatted.sdl", "missing.sdl"],
        b"",
    );
    insta::assert_snapshot!(run.transcript());
    assert_eq!(read(&dir, "syntax_error.sdl"), before);
    // The good file in the same run is formatted.
    assert!(read(&dir, "unformatted.sdl").contains("def leg { push"));
}

#[test]
fn completions_and_man_page_name_every_subcommand() {
    for shell in ["bash", "zsh", "fish"] {
        let run = sdlc_in(&editor_dir(), &["completions", shell], b"");
        assert_eq!(run.status, 0, "{}", run.transcript());
        for sub in ["check", "lower", "render", "fmt", "completions"] {
            assert!(run.stdout.contains(sub), "{shell} completion lacks {sub}");
        }
    }
    let man = sdlc_in(&editor_dir(), &["man"], b"");
    assert_eq!(man.status, 0);
    assert!(man.stdout.starts_with(".ie"), "{}", man.stdout);
    assert!(man.stdout.contains(".TH sdlc 1"));
    assert!(man.stdout.contains("fmt"));
}

#[test]
fn check_diff_prints_the_safe_fixes_and_writes_nothing() {
    let dir = scratch("fix-diff", &["fixable.sdl"]);
    let before = read(&dir, "fixable.sdl");
    let run = sdlc_in(&dir, &["check", "--diff", "fixable.sdl"], b"");
    insta::assert_snapshot!(run.transcript());
    assert_eq!(read(&dir, "fixable.sdl"), before);
    let unsafe_run = sdlc_in(
        &dir,
        &["check", "--diff", "--unsafe-fixes", "-"],
        before.as_bytes(),
    );
    insta::assert_snapshot!(unsafe_run.transcript());
}

#[test]
fn check_fix_rewrites_and_reports_what_remains() {
    let dir = scratch("fix-write", &["fixable.sdl"]);
    let run = sdlc_in(
        &dir,
        &["check", "--fix", "--format", "short", "fixable.sdl"],
        b"",
    );
    insta::assert_snapshot!(format!(
        "{}--- file\n{}",
        run.transcript(),
        read(&dir, "fixable.sdl")
    ));
    // Nothing safe is left to fix; the unsafe fix then leaves a clean scene.
    let again = sdlc_in(&dir, &["check", "--diff", "fixable.sdl"], b"");
    assert_eq!((again.status, again.stdout.as_str()), (0, ""));
    let run = sdlc_in(
        &dir,
        &["check", "--fix", "--unsafe-fixes", "fixable.sdl"],
        b"",
    );
    assert_eq!(run.status, 0, "{}", run.transcript());
    assert!(read(&dir, "fixable.sdl").starts_with("! fixable problems\nsphere\n"));
}

#[test]
fn check_fix_refuses_standard_input() {
    let run = sdlc_in(&editor_dir(), &["check", "--fix", "-"], b"spher\n");
    assert_eq!(run.status, 2, "{}", run.transcript());
    assert!(run.stderr.contains("use `--diff`"), "{}", run.stderr);
}
