//! The fuzzers' committed inputs: `fuzz/sdl.dict` and the seed corpora `fuzz/seeds/<target>/`.
//!
//! `SDLC_WRITE_SEEDS=1 cargo test -p sdlc-tests --test fuzz_seeds` rewrites both from the
//! keyword table, `scenes/`, `tests/corpus/`, `tests/ui/` and `tests/hostile/`; without the
//! variable the tests check that the dictionary matches the keyword table and that every seed
//! corpus is there and usable. (The Hill corpus is never copied into the repository, so it is
//! not a seed; `cargo test` runs the bodies over it instead.)

use sdlc_tests::hostile::{all_files, is_cli_only, repo_root};
use std::path::{Path, PathBuf};

/// libFuzzer's `-max_len` in the documented commands.
const MAX_LEN: usize = 8192;

const TARGETS: [&str; 5] = [
    "lex_parse",
    "pipeline",
    "ir_roundtrip",
    "ir_render",
    "ir_json",
];

fn writing() -> bool {
    std::env::var_os("SDLC_WRITE_SEEDS").is_some_and(|v| v == "1")
}

fn fuzz_dir() -> PathBuf {
    repo_root().join("fuzz")
}

/// `"..."` with libFuzzer's dictionary escapes (`\\`, `\"`, `\xNN`).
fn quoted(bytes: &[u8]) -> String {
    let mut s = String::from("\"");
    for &b in bytes {
        match b {
            b'\\' => s.push_str("\\\\"),
            b'"' => s.push_str("\\\""),
            0x20..=0x7e => s.push(b as char),
            _ => s.push_str(&format!("\\x{b:02x}")),
        }
    }
    s.push('"');
    s
}

fn dictionary() -> String {
    let mut out = String::from(
        "# libFuzzer dictionary for SDL: every keyword of crates/sdlc-parser/src/keywords.rs,\n\
         # the punctuation, the typographic minus signs and some edge-case numbers.\n\
         # Written by `SDLC_WRITE_SEEDS=1 cargo test -p sdlc-tests --test fuzz_seeds`.\n",
    );
    for k in sdlc_parser::KEYWORDS {
        out.push_str(&format!("kw_{}={}\n", k.name, quoted(k.name.as_bytes())));
    }
    let extra: &[(&str, &[u8])] = &[
        ("open", b"{"),
        ("close", b"}"),
        ("comment", b"!"),
        ("newline", b"\n"),
        ("crlf", b"\r\n"),
        ("en_dash", "\u{2013}".as_bytes()),
        ("minus_sign", "\u{2212}".as_bytes()),
        ("cp1252_dash", b"\x96"),
        ("em_dash", "\u{2014}".as_bytes()),
        ("bom", b"\xef\xbb\xbf"),
        ("nul", b"\x00"),
        ("num_huge", b"1e309"),
        ("num_max", b"1e308"),
        ("num_tiny", b"1e-400"),
        ("num_neg_zero", b"-0"),
        ("num_half", b".5"),
        ("num_exp", b"-4.75071e-009"),
        ("num_big_int", b"4294967296"),
        ("num_count", b"1e12"),
        ("mesh_file", b"a.3vn"),
        ("image_file", b"a.bmp"),
    ];
    for (name, bytes) in extra {
        out.push_str(&format!("{name}={}\n", quoted(bytes)));
    }
    out
}

/// Seed name and bytes for the byte-level targets: every small input file of the suites.
fn byte_seeds() -> Vec<(String, Vec<u8>)> {
    let root = repo_root();
    let mut out = Vec::new();
    for dir in ["scenes", "tests/corpus", "tests/ui", "tests/hostile"] {
        for path in all_files(&root.join(dir)) {
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            if !matches!(ext, "sdl" | "3vn" | "dat") {
                continue;
            }
            // Device readers are kept for the CLI test with its memory limit (a seed that
            // crashes stops the fuzzer before it starts).
            if ext == "sdl" && is_cli_only(&path) {
                continue;
            }
            let Ok(data) = std::fs::read(&path) else {
                continue;
            };
            if data.len() > MAX_LEN {
                continue;
            }
            out.push((seed_name(&root, &path), data));
        }
    }
    out
}

fn seed_name(root: &Path, path: &Path) -> String {
    path.strip_prefix(root)
        .unwrap_or(path)
        .to_string_lossy()
        .replace(['/', '\\'], "-")
}

/// IR JSON of every seed scene that compiles without errors.
fn json_seeds(bytes: &[(String, Vec<u8>)]) -> Vec<(String, Vec<u8>)> {
    let root = repo_root();
    let mut out = Vec::new();
    for (name, data) in bytes {
        if !name.ends_with(".sdl") {
            continue;
        }
        let mut sources = sdlc_span::SourceMap::new();
        let file = sources.add(name.clone(), data.clone());
        let (scene, diags) = sdlc_lower::compile(&sources, file, &root.join("scenes"));
        if diags.iter().any(sdlc_diag::Diagnostic::is_error) {
            continue;
        }
        let json = sdlc_ir::to_json(&scene, true);
        if json.len() <= MAX_LEN {
            out.push((format!("{name}.json"), json.into_bytes()));
        }
    }
    // The fuzzer's own IR findings, which the reader must refuse.
    for path in all_files(&root.join(FINDINGS)) {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let data = std::fs::read(&path).unwrap_or_default();
        out.push((format!("{FINDING_PREFIX}{name}"), data));
    }
    out
}

/// IR inputs the fuzzer found (`tests/hostile/fuzz/ir_json`), copied into the seeds under
/// this prefix: the only seeds that are not readable IR.
const FINDINGS: &str = "tests/hostile/fuzz/ir_json";
const FINDING_PREFIX: &str = "finding-";

fn write_dir(dir: &Path, seeds: &[(String, Vec<u8>)]) {
    if dir.exists() {
        for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
    std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for (name, data) in seeds {
        std::fs::write(dir.join(name), data).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn dictionary_lists_every_keyword() {
    let path = fuzz_dir().join("sdl.dict");
    let want = dictionary();
    if writing() {
        std::fs::write(&path, &want).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert_eq!(
        have, want,
        "fuzz/sdl.dict is stale: run SDLC_WRITE_SEEDS=1 cargo test -p sdlc-tests --test fuzz_seeds"
    );
}

#[test]
fn seed_corpora_exist_and_are_usable() {
    let seeds = fuzz_dir().join("seeds");
    if writing() {
        let bytes = byte_seeds();
        let json = json_seeds(&bytes);
        for target in ["lex_parse", "pipeline", "ir_roundtrip"] {
            write_dir(&seeds.join(target), &bytes);
        }
        // Any bytes drive the arbitrary-IR generator; the small ones give varied scenes.
        let small: Vec<_> = bytes
            .iter()
            .filter(|(_, d)| d.len() <= 1024)
            .cloned()
            .collect();
        write_dir(&seeds.join("ir_render"), &small);
        write_dir(&seeds.join("ir_json"), &json);
    }
    for target in TARGETS {
        let files = all_files(&seeds.join(target));
        assert!(
            files.len() >= 3,
            "fuzz/seeds/{target} has {} files: run SDLC_WRITE_SEEDS=1 cargo test -p sdlc-tests --test fuzz_seeds",
            files.len()
        );
        for f in &files {
            let len = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0) as usize;
            assert!(len <= MAX_LEN, "{} is longer than -max_len", f.display());
        }
    }
    // The IR seeds are IR this version reads, except the findings, which it refuses.
    for f in all_files(&seeds.join("ir_json")) {
        let data = std::fs::read(&f).unwrap_or_default();
        let finding = f
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with(FINDING_PREFIX));
        assert_eq!(
            sdlc_ir::from_json(sdlc_span::FileId(0), &data).is_ok(),
            !finding,
            "{}: readable IR is a seed, refused IR a finding",
            f.display()
        );
    }
    let findings = all_files(&repo_root().join(FINDINGS)).len();
    let copied = all_files(&seeds.join("ir_json"))
        .iter()
        .filter(|f| {
            f.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(FINDING_PREFIX))
        })
        .count();
    assert_eq!(
        copied, findings,
        "run SDLC_WRITE_SEEDS=1 to copy the findings into the seeds"
    );
}
