//! Every code page's example (`crates/sdlc-diag/codes/SDLnnnn.md`, printed by `sdlc explain`)
//! really gives its code when run as the page says: the pages are documentation a user
//! copies, so each one is a test.
//!
//! How an example runs: its ```` ```sdl ```` block (```` ```json ```` for the IR's codes) is
//! written to a scratch directory together with the files in `tests/code-pages/SDLnnnn/`, if
//! any (a malformed mesh, an image that is not one). A first line `! $ sdlc ARGS…` is the
//! command; without it the command is `sdlc check scene.sdl` (`scene.json` for JSON), and the
//! example is saved under the file name the command gives. `--format json` is added, and the
//! code must be among the diagnostics printed; a usage error (exit status 2, printed before
//! any diagnostic) must point at the code with `sdlc explain CODE`.

use sdlc_diag::registry;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The page's example and its language (`sdl` or `json`).
fn example(page: &str) -> Option<(&str, &str)> {
    for lang in ["sdl", "json"] {
        let fence = format!("```{lang}\n");
        if let Some(at) = page.find(&fence) {
            let start = at + fence.len();
            let len = page[start..].find("```")?;
            return Some((lang, &page[start..start + len]));
        }
    }
    None
}

/// The command line of an example: its `! $ sdlc …` line, or the default for its language.
fn command(lang: &str, text: &str) -> Vec<String> {
    match text
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("! $ sdlc "))
    {
        Some(args) => args.split_whitespace().map(str::to_string).collect(),
        None => {
            let file = if lang == "json" {
                "scene.json"
            } else {
                "scene.sdl"
            };
            vec!["check".into(), file.into()]
        }
    }
}

/// The scene file of a command line: its first argument that names an `.sdl` or `.json` file.
fn scene_file(args: &[String]) -> Option<&str> {
    args.iter()
        .map(String::as_str)
        .find(|a| a.ends_with(".sdl") || a.ends_with(".json"))
}

fn fixtures(code: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/code-pages")
        .join(code)
}

/// Runs one page's example; `Err` says what went wrong.
fn run_example(code: &str, page: &str) -> Result<(), String> {
    let (lang, text) = example(page).ok_or("no ```sdl or ```json example")?;
    let args = command(lang, text);
    let file = scene_file(&args).ok_or(format!("no scene file in `sdlc {}`", args.join(" ")))?;
    let dir = std::env::temp_dir().join(format!("sdlc-code-page-{}-{code}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    std::fs::write(dir.join(file), text).map_err(|e| e.to_string())?;
    if let Ok(entries) = std::fs::read_dir(fixtures(code)) {
        for e in entries.flatten() {
            std::fs::copy(e.path(), dir.join(e.file_name())).map_err(|e| e.to_string())?;
        }
    }
    let out = Command::new(env!("CARGO_BIN_EXE_sdlc"))
        .args(&args)
        .args(["--format", "json"])
        .current_dir(&dir)
        .output()
        .map_err(|e| e.to_string())?;
    let _ = std::fs::remove_dir_all(&dir);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Each diagnostic is a JSON object whose `code` field is the quoted code.
    let printed = format!("{stdout}\n{stderr}");
    let usage = out.status.code() == Some(2) && stderr.contains(&format!("`sdlc explain {code}`"));
    if usage
        || printed.contains(&format!("\"code\":\"{code}\""))
        || printed.contains(&format!("\"code\": \"{code}\""))
    {
        Ok(())
    } else {
        Err(format!(
            "`sdlc {} --format json` (exit {:?}) printed no {code}:\n{stdout}\n{stderr}",
            args.join(" "),
            out.status.code()
        ))
    }
}

#[test]
fn every_code_page_example_gives_its_code() {
    let mut failures = Vec::new();
    let mut ran = 0;
    for code in registry::all() {
        let info = code.info();
        ran += 1;
        if let Err(why) = run_example(info.code, info.explanation) {
            failures.push(format!("{}: {why}", info.code));
        }
    }
    assert!(ran > 50, "only {ran} codes in the registry");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The fixtures directory holds only codes that exist, each used by its page's example.
#[test]
fn fixtures_belong_to_pages() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/code-pages");
    for e in std::fs::read_dir(&dir)
        .expect("tests/code-pages exists")
        .flatten()
    {
        let name = e.file_name().to_string_lossy().into_owned();
        let code = registry::lookup(&name).unwrap_or_else(|| panic!("{name}: no such code"));
        let (_, text) = example(code.info().explanation).expect("an example");
        for f in std::fs::read_dir(e.path()).expect("a directory").flatten() {
            let f = f.file_name().to_string_lossy().into_owned();
            assert!(text.contains(&f), "{name}: its example never names {f}");
        }
    }
}
