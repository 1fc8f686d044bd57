//! Runs the bodies of the cargo-fuzz targets (`sdlc_tests::fuzz`) over every committed input:
//! `scenes/`, `tests/corpus/`, `tests/ui/`, `tests/hostile/` and, when present,
//! `../shared/hill_sdl_corpus/`. A failure here is what the fuzzer would report as a crash.
//!
//! Each body runs under `catch_unwind` so that one run lists every failing file.

use sdlc_tests::fuzz;
use sdlc_tests::hostile::{all_files, is_cli_only, repo_root};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// Every input file of the suites named in the module docs.
fn inputs() -> Vec<PathBuf> {
    let root = repo_root();
    let mut files = Vec::new();
    for dir in ["scenes", "tests/corpus", "tests/ui", "tests/hostile"] {
        files.extend(all_files(&root.join(dir)));
    }
    files.extend(all_files(&root.join("../shared/hill_sdl_corpus")));
    // Only inputs: skip the generator, snapshots and rendered images.
    files.retain(|p| {
        !matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("py" | "snap" | "png" | "md" | "expect" | "rs")
        ) || p.starts_with(root.join("tests/hostile/pixmaps"))
    });
    // Device readers run only under the CLI test's memory limit.
    files.retain(|p| p.extension().is_none_or(|e| e != "sdl") || !is_cli_only(p));
    files
}

fn run_all(name: &str, files: &[PathBuf], body: impl Fn(&Path, &[u8])) {
    let mut failures = Vec::new();
    for path in files {
        let Ok(data) = std::fs::read(path) else {
            continue;
        };
        let t = std::time::Instant::now();
        if catch_unwind(AssertUnwindSafe(|| body(path, &data))).is_err() {
            failures.push(path.display().to_string());
        }
        // Wall-clock time is reported, not asserted: on a loaded machine a debug build takes
        // any time at all. Blow-ups are bounded by the bodies' own limits (expansion size,
        // image size), which are counts.
        let secs = t.elapsed().as_secs_f64();
        if secs > 1.0 {
            eprintln!("{name}: {} took {secs:.1} s", path.display());
        }
    }
    assert!(
        failures.is_empty(),
        "{name} failed on {} input(s):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

fn dir_of(path: &Path) -> &Path {
    path.parent().unwrap_or(Path::new("."))
}

#[test]
fn inputs_exist() {
    let files = inputs();
    assert!(
        files.len() >= 100,
        "expected the hostile corpus and the scenes, found {} files",
        files.len()
    );
}

#[test]
fn lex_parse_over_all_inputs() {
    run_all("lex_parse", &inputs(), |_, data| fuzz::lex_parse(data));
}

#[test]
fn pipeline_over_all_inputs() {
    run_all("pipeline", &inputs(), |path, data| {
        fuzz::pipeline_in(data, dir_of(path));
    });
}

/// The inputs up to `max` bytes (the big hostile files cost seconds per body in a debug
/// build and are already run by `pipeline_over_all_inputs`).
fn inputs_up_to(max: u64) -> Vec<PathBuf> {
    inputs()
        .into_iter()
        .filter(|p| std::fs::metadata(p).is_ok_and(|m| m.len() <= max))
        .collect()
}

#[test]
fn ir_roundtrip_over_all_inputs() {
    run_all("ir_roundtrip", &inputs_up_to(64 * 1024), |_, data| {
        fuzz::ir_roundtrip(data)
    });
}

#[test]
fn ir_render_over_all_inputs() {
    // Any bytes drive the structure-aware IR generator; the small files give varied scenes.
    run_all("ir_render", &inputs_up_to(16 * 1024), |_, data| {
        fuzz::ir_render(data);
    });
}

#[test]
fn ir_render_over_pseudo_random_bytes() {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut failures = 0;
    let mut rendered = 0;
    for case in 0..300 {
        let len = 16 + (case * 37) % 2048;
        let data: Vec<u8> = (0..len)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 24) as u8
            })
            .collect();
        match catch_unwind(|| fuzz::ir_render(&data)) {
            Ok(true) => rendered += 1,
            Ok(false) => {}
            Err(_) => {
                failures += 1;
                eprintln!("ir_render failed on case {case}: {:02x?}", &data);
            }
        }
    }
    assert_eq!(
        failures, 0,
        "ir_render failed on {failures} pseudo-random inputs"
    );
    // Half the inputs are repaired into valid IR: a fair share must reach the renderer.
    assert!(
        rendered >= 30,
        "only {rendered} of 300 arbitrary scenes reached the renderer"
    );
}

#[test]
fn compiled_scenes_render_small_and_read_back_as_json() {
    // Every input that compiles without errors: its IR as JSON through the `ir_json` body
    // (read, re-serialise, render 4×4).
    run_all("ir_json", &inputs_up_to(64 * 1024), |path, data| {
        let mut sources = sdlc_span::SourceMap::new();
        let file = sources.add(path.display().to_string(), data.to_vec());
        let (scene, diags) = sdlc_lower::compile(&sources, file, dir_of(path));
        // Ten thousand objects through JSON twice and a render take seconds in debug.
        if diags.iter().any(sdlc_diag::Diagnostic::is_error) || scene.nodes.len() > 2000 {
            return;
        }
        fuzz::ir_json(sdlc_ir::to_json(&scene, true).as_bytes());
    });
}

#[test]
fn ir_json_over_its_findings_and_seeds() {
    // The IR text as found (`ir_json` reads it as given; the test above only feeds it IR that
    // sdlc wrote): an inverted origin span once panicked `Span::new` in the renderer.
    let root = repo_root();
    let mut files = all_files(&root.join("tests/hostile/fuzz/ir_json"));
    assert!(!files.is_empty(), "tests/hostile/fuzz/ir_json is missing");
    files.extend(all_files(&root.join("fuzz/seeds/ir_json")));
    run_all("ir_json", &files, |_, data| fuzz::ir_json(data));
}

#[test]
fn every_prefix_of_the_scenes_survives() {
    // "Truncated everywhere": every byte prefix through lex and parse, every seventh through
    // the whole pipeline.
    let root = repo_root();
    let mut files = all_files(&root.join("scenes"));
    files.retain(|p| p.extension().is_some_and(|e| e == "sdl"));
    let mut failures = Vec::new();
    for path in &files {
        let Ok(data) = std::fs::read(path) else {
            continue;
        };
        let data = &data[..data.len().min(4096)];
        for cut in 0..=data.len() {
            let prefix = &data[..cut];
            let ok = catch_unwind(|| {
                fuzz::lex_parse(prefix);
                if cut % 7 == 0 || cut == data.len() {
                    fuzz::pipeline_in(prefix, dir_of(path));
                }
            })
            .is_ok();
            if !ok {
                failures.push(format!("{} cut at {cut}", path.display()));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "prefixes failed:\n{}",
        failures.join("\n")
    );
}

#[test]
fn assemble_over_its_seeds_and_findings() {
    let root = repo_root();
    let mut files = all_files(&root.join("fuzz/seeds/assemble"));
    assert!(files.len() >= 8, "fuzz/seeds/assemble is missing");
    files.extend(all_files(&root.join("tests/hostile/fuzz/assemble")));
    run_all("assemble", &files, |_, data| fuzz::assemble(data));
}

#[test]
fn assemble_over_pseudo_random_bytes_and_the_other_inputs() {
    // Both modes: the generator (odd first byte) makes PNGs whatever the bytes; the raw mode
    // gets the other suites' files as "PNGs".
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    for case in 0..300 {
        let len = 1 + (case * 37) % 1024;
        let data: Vec<u8> = (0..len)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 24) as u8
            })
            .collect();
        if catch_unwind(|| fuzz::assemble(&data)).is_err() {
            panic!("assemble failed on case {case}: {data:02x?}");
        }
    }
    run_all("assemble", &inputs_up_to(16 * 1024), |_, data| {
        fuzz::assemble(data)
    });
}
