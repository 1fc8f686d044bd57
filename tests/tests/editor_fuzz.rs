//! The editor fuzz targets' bodies (`sdlc_tests::fuzz::lsp`; `fmt` runs in `fmt.rs`) over
//! committed inputs: the seed sessions in `fuzz/seeds/lsp/`, and a whole session
//! (`lsp_session`) over every scene, corpus, ui and hostile file and, when present, the Hill
//! corpus, so that every text the front end is tested on also goes through the server.

use sdlc_tests::fuzz;
use sdlc_tests::hostile::{all_files, is_cli_only, repo_root};
use std::panic::{AssertUnwindSafe, catch_unwind};

#[test]
fn lsp_seed_sessions() {
    let seeds = all_files(&repo_root().join("fuzz/seeds/lsp"));
    assert!(seeds.len() >= 3, "fuzz/seeds/lsp has {} files", seeds.len());
    for path in seeds {
        let data = std::fs::read(&path).expect("readable");
        fuzz::lsp(&data);
    }
}

#[test]
fn lsp_session_over_every_input() {
    let root = repo_root();
    let mut files = Vec::new();
    for dir in ["scenes", "tests/corpus", "tests/ui", "tests/hostile"] {
        files.extend(all_files(&root.join(dir)));
    }
    files.extend(all_files(&root.join("../shared/hill_sdl_corpus")));
    files.retain(|p| {
        matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("sdl" | "dat" | "DAT")
        ) && !is_cli_only(p)
            // The macro bombs take seconds each to check in a debug build; the `pipeline`
            // body already runs them through the same check.
            && !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("bomb-"))
    });
    assert!(files.len() > 100, "only {} files", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let data = std::fs::read(path).expect("readable");
        // The hostile corpus's giant inputs check in seconds each in a debug build, and a
        // session checks twice: their first 16 KiB say as much to the server.
        let data = &data[..data.len().min(16 << 10)];
        let session = fuzz::lsp_session(data);
        let t = std::time::Instant::now();
        if catch_unwind(AssertUnwindSafe(|| fuzz::lsp(&session))).is_err() {
            failures.push(path.display().to_string());
        }
        // Reported, never asserted.
        if t.elapsed().as_secs_f64() > 1.0 {
            eprintln!("{}: {:.1} s", path.display(), t.elapsed().as_secs_f64());
        }
    }
    assert!(
        failures.is_empty(),
        "lsp failed on:\n{}",
        failures.join("\n")
    );
}
