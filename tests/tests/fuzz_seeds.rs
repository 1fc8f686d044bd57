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

const TARGETS: [&str; 7] = [
    "lex_parse",
    "pipeline",
    "ir_roundtrip",
    "ir_render",
    "ir_json",
    "assemble",
    "cli_args",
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

/// Command lines for `cli_args` (NUL-separated arguments after `sdlc`), on the fixtures of
/// its work directory (`sdlc_tests::fuzz::CLI_SCENE`: `s.sdl`, `e.sdl`, `s.json`, `t0.png`,
/// `t1.png`): every subcommand and most flags, right and wrong.
const CLI_SEEDS: &[&str] = &[
    "check s.sdl",
    "check e.sdl --format json",
    "check --format short -D warnings -A unused-def e.sdl s.sdl",
    "check s.json",
    "check missing.sdl",
    "check --max-input-mib 0 s.sdl",
    "--color always check e.sdl",
    "check --dialect ece660 --allow-missing s.sdl",
    "-q check --max-expansion 3 --max-macro-depth 1 e.sdl",
    "lower s.sdl -o out.json",
    "lower s.sdl --compact --strip-spans",
    "lower e.sdl -o e.json --format short",
    "lower s.json -o s.json",
    "render s.sdl -o o.png --width 8 --height 8 --spp 2",
    "render s.sdl --tile 1/3 -o p.png --width 6 --height 6",
    "render s.sdl --region 0,0,2,2 -o r.png --stats json --width 4 --height 4",
    "render s.json -o o.ppm --width 3 --height 2",
    "render s.sdl -o o.bmp --width 3 --height 2 --seed 7",
    "render s.sdl -o o.pfm --width 3 --height 2 --stats",
    "render s.sdl -o o --image-format ppm --width 2 --height 2",
    "render s.sdl -o o.png --adaptive 0.1 --adaptive-depth 2 --integrator normals --width 4 --height 4",
    "render s.sdl -o o.png --eye 1,2,3 --look 0,0,0 --up 0,1,0 --fov 30 --fit --width 4 --height 4",
    "render s.sdl --integrator depth --width 2 --height 2 --max-pixels 3",
    "-v render e.sdl",
    "render s.sdl -o s.sdl --width 2 --height 2",
    "assemble -o a.png t0.png t1.png",
    "assemble -o a.ppm t0.png",
    "assemble -o a.png t0.png t0.png t1.png",
    "assemble -o a.pfm t0.png t1.png",
    "assemble -o a.png s.sdl t1.png --max-pixels 4",
    "explain SDL0004",
    "explain",
    "explain unknown-keyword",
    "--help",
    "--version",
    "render --help",
    "frobnicate",
    "",
];

fn cli_args_seeds() -> Vec<(String, Vec<u8>)> {
    CLI_SEEDS
        .iter()
        .enumerate()
        .map(|(i, line)| {
            let argv: Vec<&str> = line.split(' ').filter(|a| !a.is_empty()).collect();
            (format!("cli-{i:02}"), argv.join("\0").into_bytes())
        })
        .collect()
}

fn part_png(
    w: u32,
    h: u32,
    region: sdlc_render::Region,
    tile: Option<(u32, u32)>,
    fill: u8,
) -> Vec<u8> {
    let info = sdlc::tiles::PartInfo {
        width: w,
        height: h,
        region,
        tile,
        digest: "d".repeat(64),
        version: sdlc::tiles::VERSION.to_string(),
    };
    let n = (region.width() * region.height() * 3) as usize;
    let rgb: Vec<u8> = (0..n).map(|i| fill.wrapping_add(i as u8)).collect();
    sdlc::tiles::encode_part(&rgb, &info).unwrap_or_else(|e| panic!("{e}"))
}

/// `assemble` seeds: the raw mode (first byte 0) with the tiles of small images, a region,
/// a plain PNG and two decompression bombs (a 900×900 part, and the same pixels behind an
/// IHDR that says 1×1); the generator mode (first byte 1) with pseudo-random bytes.
fn assemble_seeds() -> Vec<(String, Vec<u8>)> {
    use sdlc_render::Region;
    let sep = sdlc_tests::fuzz::PART_SEPARATOR;
    let raw = |parts: &[Vec<u8>]| {
        let mut out = vec![0u8];
        out.extend(parts.join(sep));
        out
    };
    let tiles = |n: u32, w: u32, h: u32| -> Vec<Vec<u8>> {
        (0..n)
            .map(|k| {
                let r = Region::tile(k, n, w, h).unwrap_or(Region::full(w, h));
                part_png(w, h, r, Some((k, n)), k as u8 * 40)
            })
            .collect()
    };
    let mut plain = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut plain, 2, 2);
        enc.set_color(png::ColorType::Rgb);
        if let Ok(mut w) = enc.write_header() {
            let _ = w.write_image_data(&[7; 12]);
        }
    }
    let big = Region::full(900, 900);
    let bomb = part_png(900, 900, big, None, 0);
    let small = Region::full(1, 1);
    let hidden = sdlc_tests::fuzz::with_ihdr_size(part_png(900, 900, big, None, 0), 1, 1);
    let hidden = {
        // The same zero pixels, but the chunks say 1×1 as well: only the IDAT is a bomb.
        let good = part_png(1, 1, small, None, 0);
        let idat = |p: &[u8]| p.windows(4).position(|w| w == b"IDAT").unwrap_or(0) - 4;
        let mut out = good[..idat(&good)].to_vec();
        out.extend_from_slice(&hidden[idat(&hidden)..]);
        out
    };
    let mut seeds = vec![
        ("raw-tiles-2-of-4x4".to_string(), raw(&tiles(2, 4, 4))),
        ("raw-tiles-3-of-5x3".to_string(), raw(&tiles(3, 5, 3))),
        ("raw-tiles-missing".to_string(), raw(&tiles(3, 5, 3)[..2])),
        (
            "raw-region-and-plain".to_string(),
            raw(&[
                part_png(
                    3,
                    2,
                    Region {
                        x0: 0,
                        y0: 0,
                        x1: 3,
                        y1: 2,
                    },
                    None,
                    9,
                ),
                plain.clone(),
            ]),
        ),
        ("raw-plain".to_string(), raw(&[plain])),
        ("raw-bomb-900x900".to_string(), raw(&[bomb])),
        ("raw-bomb-idat-behind-1x1".to_string(), raw(&[hidden])),
        (
            "raw-huge-ihdr".to_string(),
            raw(&[sdlc_tests::fuzz::with_ihdr_size(
                part_png(1, 1, small, None, 0),
                65535,
                65535,
            )]),
        ),
    ];
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    for (i, len) in [16usize, 64, 256, 1024].into_iter().enumerate() {
        let mut data = vec![1u8];
        data.extend((0..len).map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 24) as u8
        }));
        seeds.push((format!("generated-{i}"), data));
    }
    seeds
}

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
        write_dir(&seeds.join("assemble"), &assemble_seeds());
        write_dir(&seeds.join("cli_args"), &cli_args_seeds());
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
