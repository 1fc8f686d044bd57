//! The hostile-input corpus (`tests/hostile/`): finding its files and reading their expected
//! diagnostic codes.
//!
//! Every `*.sdl` file directly in `tests/hostile/` is an input that must give errors (exit
//! status 1 from `sdlc check`, never 2, never a crash). Its expectations are comment lines at
//! the top of the file, or in a sidecar `NAME.sdl.expect` (for files whose first bytes are the
//! point, such as a byte-order mark):
//!
//! ```text
//! ! expect: SDL0010 SDL0009|SDL0008
//! ! allow: SDL1004 SDL1006
//! ! expect-lower: none
//! ! cli-only
//! ```
//!
//! - `expect:` every item must appear; an item `A|B` is satisfied by either code;
//! - `allow:` codes that may appear as well (recovery may or may not report them);
//! - no **error** code outside `expect` and `allow` may appear (warnings may);
//! - `expect-lower:` replaces `expect` for `sdlc_lower::compile` alone, for checks that only
//!   the CLI's `check` performs (decoding a pixmap needs the renderer's image code); `none`
//!   means compile reports no error for it.
//! - `cli-only`: a bug would exhaust the memory of the whole test process (the file makes
//!   sdlc read a device such as `/dev/zero`, or is a memory bomb), so only the CLI test runs
//!   it, in a child process with a memory and time limit, and fails when the run mentions
//!   running out of memory.
//!
//! `tests/hostile/robust/*.sdl` hold inputs without fixed codes: they must merely survive
//! (no panic, exit 0 or 1, a valid IR when there is no error).

use std::path::{Path, PathBuf};

/// The expectations of one hostile file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Expectation {
    /// Each entry is a set of alternatives; one of them must appear.
    pub expect: Vec<Vec<String>>,
    pub allow: Vec<String>,
    /// `Some` when `compile` alone reports something else than the CLI.
    pub expect_lower: Option<Vec<Vec<String>>>,
    /// Run only through the CLI, under resource limits.
    pub cli_only: bool,
}

impl Expectation {
    /// Reads the expectations of `path` (from the sidecar when there is one).
    pub fn of(path: &Path) -> Result<Expectation, String> {
        let sidecar = PathBuf::from(format!("{}.expect", path.display()));
        let bytes = match std::fs::read(&sidecar) {
            Ok(b) => b,
            Err(_) => std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?,
        };
        let mut exp = Expectation::default();
        let mut seen_expect = false;
        // Only the first few lines: the rest of a hostile file is arbitrary bytes.
        for line in bytes.split(|&b| b == b'\n').take(8) {
            let Ok(line) = std::str::from_utf8(line) else {
                continue;
            };
            let line = line.trim();
            let Some(rest) = line.strip_prefix('!') else {
                continue;
            };
            let rest = rest.trim_start();
            if let Some(codes) = rest.strip_prefix("expect:") {
                seen_expect = true;
                exp.expect.extend(alternatives(codes));
            } else if let Some(codes) = rest.strip_prefix("allow:") {
                exp.allow
                    .extend(codes.split_whitespace().map(str::to_string));
            } else if rest.starts_with("cli-only") {
                exp.cli_only = true;
            } else if let Some(codes) = rest.strip_prefix("expect-lower:") {
                let codes = codes.trim();
                exp.expect_lower = Some(if codes == "none" {
                    Vec::new()
                } else {
                    alternatives(codes)
                });
            }
        }
        if !seen_expect || exp.expect.is_empty() {
            return Err(format!("{}: no `! expect:` line", path.display()));
        }
        for code in exp.expect.iter().flatten().chain(&exp.allow) {
            if sdlc_diag::registry::lookup(code).is_none() {
                return Err(format!("{}: unknown code {code}", path.display()));
            }
        }
        Ok(exp)
    }

    /// Checks the codes of the diagnostics of one run against `expect` (or `expect-lower`
    /// when `lower` is set). `found` holds `(code, is_error)` pairs.
    pub fn check(&self, found: &[(String, bool)], lower: bool) -> Result<(), String> {
        let expect = match (&self.expect_lower, lower) {
            (Some(e), true) => e,
            _ => &self.expect,
        };
        let mut problems = Vec::new();
        for alts in expect {
            if !found.iter().any(|(c, _)| alts.contains(c)) {
                problems.push(format!("missing {}", alts.join("|")));
            }
        }
        let mut extra: Vec<&str> = found
            .iter()
            .filter(|(c, is_error)| {
                *is_error && !self.allow.contains(c) && !expect.iter().flatten().any(|e| e == c)
            })
            .map(|(c, _)| c.as_str())
            .collect();
        extra.sort_unstable();
        extra.dedup();
        if !extra.is_empty() {
            problems.push(format!("unexpected errors {}", extra.join(" ")));
        }
        if problems.is_empty() {
            Ok(())
        } else {
            let mut all: Vec<&str> = found.iter().map(|(c, _)| c.as_str()).collect();
            all.sort_unstable();
            all.dedup();
            Err(format!(
                "{} (found: {})",
                problems.join("; "),
                all.join(" ")
            ))
        }
    }
}

fn alternatives(codes: &str) -> Vec<Vec<String>> {
    codes
        .split_whitespace()
        .map(|item| item.split('|').map(str::to_string).collect())
        .collect()
}

/// Whether `path` is a hostile file marked `cli-only` (see the module docs).
pub fn is_cli_only(path: &Path) -> bool {
    Expectation::of(path).is_ok_and(|e| e.cli_only)
}

/// The repository root: the nearest ancestor of the including crate that holds
/// `tests/hostile` (this file is also compiled into `crates/sdlc/tests/hostile.rs`).
pub fn repo_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.ancestors()
        .find(|d| d.join("tests").join("hostile").is_dir() && d.join("crates").is_dir())
        .map(Path::to_path_buf)
        .unwrap_or_else(|| here.join(".."))
}

/// `tests/hostile`.
pub fn hostile_dir() -> PathBuf {
    repo_root().join("tests").join("hostile")
}

/// The `*.sdl` files directly in `dir`, sorted.
pub fn sdl_files(dir: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "sdl"))
        .collect();
    out.sort();
    out
}

/// Every regular file under `dir` (recursively, iteratively), sorted; empty when `dir` does
/// not exist.
pub fn all_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut work = vec![dir.to_path_buf()];
    while let Some(d) = work.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = entry.path();
            let Ok(ft) = entry.file_type() else { continue };
            if ft.is_dir() {
                work.push(p);
            } else if ft.is_file() {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}
