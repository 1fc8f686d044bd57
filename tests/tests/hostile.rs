//! The hostile-input corpus against `sdlc_lower::compile`: every file in `tests/hostile/`
//! gives exactly the error codes its first lines announce (see `sdlc_tests::hostile`), fast,
//! and never panics. `tests/hostile/generate.py` writes the corpus; the CLI side (exit status
//! 1, never 2) is `crates/sdlc/tests/hostile.rs`.

use sdlc_tests::fuzz;
use sdlc_tests::hostile::{Expectation, hostile_dir, sdl_files};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

/// The scenes whose file name starts with one of `prefixes`.
fn group(prefixes: &[&str]) -> Vec<std::path::PathBuf> {
    sdl_files(&hostile_dir())
        .into_iter()
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            prefixes.iter().any(|pre| name.starts_with(pre))
        })
        .collect()
}

fn check_group(prefixes: &[&str]) {
    let files = group(prefixes);
    assert!(!files.is_empty(), "no hostile files for {prefixes:?}");
    let base = hostile_dir();
    let mut failures = Vec::new();
    for path in &files {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("?");
        let exp = match Expectation::of(path) {
            Ok(e) if e.cli_only => continue,
            Ok(e) => e,
            Err(e) => {
                failures.push(e);
                continue;
            }
        };
        let Ok(data) = std::fs::read(path) else {
            failures.push(format!("{name}: unreadable"));
            continue;
        };
        let run = catch_unwind(AssertUnwindSafe(|| {
            let mut sources = sdlc_span::SourceMap::new();
            let file = sources.add(name, data.clone());
            let (_, diags) = sdlc_lower::compile(&sources, file, &base);
            fuzz::check_diagnostics(&diags, &sources);
            diags
                .iter()
                .map(|d| (d.code.as_str().to_string(), d.is_error()))
                .collect::<Vec<_>>()
        }));
        match run {
            Err(_) => failures.push(format!("{name}: panicked")),
            Ok(found) => {
                if let Err(e) = exp.check(&found, true) {
                    failures.push(format!("{name}: {e}"));
                }
            }
        }
        // No time bound (it would depend on the machine's load): bombs, hangs and
        // blow-ups are caught by crates/sdlc/tests/hostile.rs, which runs every file here
        // through the CLI under a memory limit and a deadline.
    }
    assert!(
        failures.is_empty(),
        "{} of {} hostile files failed:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn corpus_is_large_and_every_file_states_an_error() {
    let files = sdl_files(&hostile_dir());
    assert!(files.len() >= 100, "only {} hostile scenes", files.len());
    for path in &files {
        let exp = Expectation::of(path).unwrap_or_else(|e| panic!("{e}"));
        let has_error = exp.expect.iter().any(|alts| {
            alts.iter().all(|c| {
                sdlc_diag::registry::lookup(c)
                    .is_some_and(|code| code.info().severity == sdlc_diag::Severity::Error)
            })
        });
        assert!(has_error, "{}: expects no error code", path.display());
    }
}

#[test]
fn expectation_semantics() {
    let exp = Expectation {
        expect: vec![
            vec!["SDL0001".into()],
            vec!["SDL0009".into(), "SDL0010".into()],
        ],
        allow: vec!["SDL0005".into()],
        expect_lower: Some(Vec::new()),
        cli_only: false,
    };
    let e = |c: &str| (c.to_string(), true);
    let w = |c: &str| (c.to_string(), false);
    assert!(exp.check(&[e("SDL0001"), e("SDL0010")], false).is_ok());
    assert!(
        exp.check(
            &[e("SDL0001"), e("SDL0009"), e("SDL0005"), w("SDL3001")],
            false
        )
        .is_ok()
    );
    assert!(
        exp.check(&[e("SDL0001")], false).is_err(),
        "an item is missing"
    );
    assert!(
        exp.check(&[e("SDL0001"), e("SDL0009"), e("SDL2001")], false)
            .is_err(),
        "an error nobody listed"
    );
    // `expect-lower: none`: compile alone may report nothing but allowed codes.
    assert!(exp.check(&[], true).is_ok());
    assert!(exp.check(&[e("SDL0005")], true).is_ok());
    assert!(exp.check(&[e("SDL0001")], true).is_err());
}

#[test]
fn bad_bytes() {
    check_group(&["bytes-"]);
}

#[test]
fn truncated() {
    check_group(&["trunc-"]);
}

#[test]
fn numbers_and_counts() {
    check_group(&["num-", "count-"]);
}

#[test]
fn deep_and_long() {
    check_group(&["deep-", "long-"]);
}

#[test]
fn macro_bombs() {
    check_group(&["bomb-"]);
}

#[test]
fn semantics_and_syntax() {
    check_group(&["pop-", "push-", "sem-", "syn-"]);
}

#[test]
fn meshes() {
    check_group(&["mesh-"]);
}

#[test]
fn pixmaps() {
    check_group(&["pixmap-"]);
}

#[test]
fn every_hostile_file_is_in_a_group() {
    let all = sdl_files(&hostile_dir());
    let known = [
        "bytes-", "trunc-", "num-", "count-", "deep-", "long-", "bomb-", "pop-", "push-", "sem-",
        "syn-", "mesh-", "pixmap-",
    ];
    for p in all {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        assert!(
            known.iter().any(|k| name.starts_with(k)),
            "{name} belongs to no test group"
        );
    }
}

#[test]
fn robust_inputs_survive() {
    let dir = hostile_dir().join("robust");
    let files = sdl_files(&dir);
    assert!(files.len() >= 10);
    let mut failures = Vec::new();
    for path in &files {
        let Ok(data) = std::fs::read(path) else {
            continue;
        };
        // No time bound here (it would depend on the machine's load): the CLI's hostile
        // test runs the same files under a memory limit and a hang deadline.
        if catch_unwind(|| fuzz::pipeline_in(&data, Path::new(&dir))).is_err() {
            failures.push(format!("{}: failed", path.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
