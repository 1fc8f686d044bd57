//! Runs the fuzz body `cli_args` (`sdlc_tests::fuzz::cli_args`) over its seeds and findings.
//!
//! A test binary of its own with a single test: the body changes the process's current
//! directory to its temporary work directory, which would disturb tests running alongside.

use sdlc_tests::fuzz;
use sdlc_tests::hostile::{all_files, repo_root};

#[test]
fn cli_args_over_its_seeds_and_findings() {
    let root = repo_root();
    let seeds = all_files(&root.join("fuzz/seeds/cli_args"));
    assert!(seeds.len() >= 30, "fuzz/seeds/cli_args is missing");
    let findings = all_files(&root.join("tests/hostile/fuzz/cli_args"));
    let mut statuses = [0usize; 3];
    let mut failures = Vec::new();
    for path in seeds.iter().chain(&findings) {
        let data = std::fs::read(path).unwrap_or_default();
        match std::panic::catch_unwind(|| fuzz::cli_args(&data)) {
            Ok(Some(status)) => statuses[usize::from(status.min(2))] += 1,
            Ok(None) => {}
            Err(_) => failures.push(path.display().to_string()),
        }
    }
    fuzz::cli_args_cleanup();
    assert!(
        failures.is_empty(),
        "cli_args failed on:\n{}",
        failures.join("\n")
    );
    // The seeds cover success, input errors and usage errors.
    assert!(
        statuses.iter().all(|&n| n >= 3),
        "exit statuses 0/1/2 over the seeds: {statuses:?}"
    );
}

#[test]
fn cli_args_skips_paths_that_leave_the_work_directory() {
    for argv in [
        &b"check\0/etc/passwd"[..],
        b"render\0s.sdl\0-o\0../x.png",
        b"lower\0s.sdl\0--output=sub/x.json",
        b"check\0-",
        b"check\0a\\b",
    ] {
        assert_eq!(
            fuzz::cli_argv(argv),
            None,
            "{}",
            String::from_utf8_lossy(argv)
        );
    }
    assert_eq!(
        fuzz::cli_argv(b"check\0s.sdl").map(|a| a.len()),
        Some(3),
        "sdlc check s.sdl"
    );
}
