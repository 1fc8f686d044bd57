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

/// Reads one framed message from the server.
fn read_message(out: &mut impl std::io::BufRead) -> Option<serde_json::Value> {
    let mut length = None;
    loop {
        let mut line = String::new();
        if out.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim();
        if line.is_empty() {
            break;
        }
        if let Some(v) = line.strip_prefix("Content-Length:") {
            length = v.trim().parse::<usize>().ok();
        }
    }
    let mut body = vec![0; length?];
    out.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

/// Runs the JSON-RPC script `tests/editor/lsp/NAME.jsonl` against `sdlc lsp ARGS…`: each line
/// is a message (`$URI` is `broken.sdl` in a scratch directory, `$TEXT` its text as a JSON
/// string) or `RAW body` sent as it is. After a request (or a raw body) the runner waits for
/// its response, after `didOpen`/`didChange` for the diagnostics, so the transcript is
/// deterministic. Returns the transcript: each message received, one per line, with the
/// scratch directory written `$DIR`, then the exit status.
fn lsp_script(name: &str, args: &[&str]) -> String {
    use std::io::BufRead;
    let dir = scratch(&format!("lsp-{name}"), &["broken.sdl"]);
    let dir = dir.canonicalize().expect("canonical scratch dir");
    let uri = format!("file://{}/broken.sdl", dir.display());
    let text = serde_json::to_string(&read(&dir, "broken.sdl")).expect("json");
    let script =
        std::fs::read_to_string(editor_dir().join(format!("lsp/{name}.jsonl"))).expect("script");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sdlc"))
        .arg("lsp")
        .args(args)
        .current_dir(&dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn sdlc lsp");
    let mut stdin = child.stdin.take().expect("stdin");
    let mut stdout = std::io::BufReader::new(child.stdout.take().expect("stdout"));
    let mut transcript = String::new();
    let record = |v: &serde_json::Value, t: &mut String| {
        let s = v.to_string().replace(&dir.display().to_string(), "$DIR");
        t.push_str(&format!("<- {s}\n"));
    };
    for line in script
        .lines()
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
    {
        let (body, wait_any_response) = match line.strip_prefix("RAW ") {
            Some(raw) => (raw.to_string(), true),
            None => (line.replace("$URI", &uri).replace("$TEXT", &text), false),
        };
        let sent: serde_json::Value = serde_json::from_str(&body).unwrap_or_default();
        transcript.push_str(&format!(
            "-> {}\n",
            line.chars().take(120).collect::<String>()
        ));
        write!(stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).expect("write");
        stdin.flush().expect("flush");
        let method = sent.get("method").and_then(|m| m.as_str()).unwrap_or("");
        let id = sent.get("id").filter(|_| !method.is_empty()).cloned();
        let wants_diagnostics = matches!(method, "textDocument/didOpen" | "textDocument/didChange");
        if !(wait_any_response || id.is_some() || wants_diagnostics) {
            continue;
        }
        loop {
            let Some(m) = read_message(&mut stdout) else {
                transcript.push_str("(the server closed its output)\n");
                break;
            };
            record(&m, &mut transcript);
            let is_response = m.get("method").is_none();
            let done = if wait_any_response {
                is_response
            } else if let Some(id) = &id {
                is_response && m.get("id") == Some(id)
            } else {
                m.get("method").and_then(|x| x.as_str()) == Some("textDocument/publishDiagnostics")
            };
            if done {
                break;
            }
        }
    }
    drop(stdin);
    while let Some(m) = read_message(&mut stdout) {
        record(&m, &mut transcript);
    }
    let mut rest = String::new();
    let _ = stdout.read_line(&mut rest);
    let status = child.wait().expect("wait");
    transcript.push_str(&format!("exit status: {:?}\n", status.code()));
    transcript
}

#[test]
fn lsp_session_script() {
    insta::assert_snapshot!(lsp_script("session", &[]));
}

#[test]
fn lsp_malformed_script() {
    // The dialect comes from the initialization options (ece661: `taperedTube` is a keyword).
    insta::assert_snapshot!(lsp_script("malformed", &[]));
}

/// The diagnostics the server publishes for a file are `sdlc check --format json`'s: the
/// same codes, severities, messages and primary positions (1-based character columns there,
/// 0-based UTF-16 columns here; the file is such that both agree).
#[test]
fn lsp_diagnostics_equal_check_json() {
    let t = lsp_script("session", &[]);
    let published: serde_json::Value = t
        .lines()
        .find(|l| l.contains("publishDiagnostics"))
        .and_then(|l| serde_json::from_str(l.trim_start_matches("<- ")).ok())
        .expect("diagnostics published");
    let lsp: Vec<(String, String, String, u64, u64)> = published["params"]["diagnostics"]
        .as_array()
        .expect("array")
        .iter()
        .map(|d| {
            let sev = if d["severity"] == 1 {
                "error"
            } else {
                "warning"
            };
            (
                d["code"].as_str().unwrap_or("").to_string(),
                sev.to_string(),
                d["message"].as_str().unwrap_or("").to_string(),
                d["range"]["start"]["line"].as_u64().unwrap_or(0) + 1,
                d["range"]["start"]["character"].as_u64().unwrap_or(0) + 1,
            )
        })
        .collect();
    let dir = scratch("lsp-vs-check", &["broken.sdl"]);
    let run = sdlc_in(&dir, &["check", "--format", "json", "broken.sdl"], b"");
    let check: Vec<(String, String, String, u64, u64)> = run
        .stdout
        .lines()
        .map(|l| {
            let d: serde_json::Value = serde_json::from_str(l).expect("json line");
            let span = d["spans"]
                .as_array()
                .and_then(|s| s.iter().find(|s| s["is_primary"] == true))
                .cloned()
                .unwrap_or_default();
            (
                d["code"]["code"].as_str().unwrap_or("").to_string(),
                d["level"].as_str().unwrap_or("").to_string(),
                d["message"].as_str().unwrap_or("").to_string(),
                span["line_start"].as_u64().unwrap_or(0),
                span["column_start"].as_u64().unwrap_or(0),
            )
        })
        .collect();
    assert!(check.len() >= 5, "{}", run.stdout);
    assert_eq!(lsp, check);
}
