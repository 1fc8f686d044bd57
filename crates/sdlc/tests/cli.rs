//! End-to-end tests of the `sdlc` binary: each runs the built executable on a file from
//! `tests/cli/` (the working directory, so names in the output are short and stable) with
//! colour off, and snapshots the exit status, stdout and stderr together.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn cli_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cli")
}

/// A fresh, empty scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdlc-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

struct Run {
    status: i32,
    stdout: String,
    stderr: String,
}

impl Run {
    /// The text snapshotted: status, then both streams.
    fn transcript(&self) -> String {
        format!(
            "status: {}\n--- stdout\n{}--- stderr\n{}",
            self.status, self.stdout, self.stderr
        )
    }
}

fn sdlc(args: &[&str], stdin: Option<&[u8]>) -> Run {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sdlc"));
    cmd.args(args)
        .current_dir(cli_dir())
        .env("NO_COLOR", "1")
        .env_remove("CLICOLOR_FORCE")
        .env_remove("CLICOLOR")
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("spawn sdlc");
    if let Some(bytes) = stdin {
        let mut pipe = child.stdin.take().expect("stdin pipe");
        pipe.write_all(bytes).expect("write stdin");
    }
    let out = child.wait_with_output().expect("wait for sdlc");
    Run {
        status: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// `sdlc --color never ARGS…` in `tests/cli/`.
fn run(args: &[&str]) -> Run {
    let mut all = vec!["--color", "never"];
    all.extend_from_slice(args);
    sdlc(&all, None)
}

macro_rules! snap {
    ($name:ident, [$($arg:expr),* $(,)?]) => {
        #[test]
        fn $name() {
            insta::assert_snapshot!(run(&[$($arg),*]).transcript());
        }
    };
}

// check: the three formats, lints, policies
snap!(check_clean, ["check", "clean.sdl"]);
snap!(check_clean_verbose, ["check", "-v", "clean.sdl"]);
snap!(check_unknown_keyword, ["check", "unknown-keyword.sdl"]);
snap!(
    check_unknown_keyword_short,
    ["check", "--format", "short", "unknown-keyword.sdl"]
);
snap!(check_typographic_minus, ["check", "typographic-minus.sdl"]);
snap!(check_mixed, ["check", "mixed.sdl"]);
snap!(
    check_mixed_short,
    ["check", "--format", "short", "mixed.sdl"]
);
snap!(
    check_mixed_quiet,
    ["check", "-q", "--format", "short", "mixed.sdl"]
);
snap!(
    check_deny_warnings,
    ["check", "-D", "warnings", "typographic-minus.sdl"]
);
snap!(
    check_deny_one_lint,
    ["check", "-D", "typographic-minus", "typographic-minus.sdl"]
);
snap!(
    check_allow_by_code,
    ["check", "-A", "SDL0002", "typographic-minus.sdl"]
);
snap!(
    check_allow_by_name,
    [
        "check",
        "-A",
        "typographic-minus",
        "-D",
        "warnings",
        "typographic-minus.sdl"
    ]
);
snap!(
    check_allow_unused_def,
    ["check", "-A", "unused-def", "unused-def.sdl"]
);
snap!(check_unused_def, ["check", "unused-def.sdl"]);
snap!(check_macro_expansion, ["check", "expansion.sdl"]);
snap!(check_bad_pixmap, ["check", "bad-pixmap.sdl"]);
snap!(
    check_allow_error_is_refused,
    ["check", "-A", "SDL0004", "unknown-keyword.sdl"]
);
snap!(
    check_unknown_lint,
    ["check", "-A", "unused-defs", "clean.sdl"]
);
snap!(
    check_several_files,
    [
        "check",
        "--format",
        "short",
        "clean.sdl",
        "missing.sdl",
        "unknown-keyword.sdl"
    ]
);
snap!(check_missing_file, ["check", "missing.sdl"]);

// Limits: the defaults accept real scenes; each flag lowers or raises one limit.
snap!(
    check_limits_default,
    ["check", "--format", "short", "nested-booleans.sdl"]
);
snap!(
    check_limit_csg_depth,
    [
        "check",
        "--format",
        "short",
        "--max-csg-depth",
        "2",
        "nested-booleans.sdl"
    ]
);
snap!(
    check_limit_input_size,
    [
        "check",
        "--format",
        "short",
        "--max-input-mib",
        "0",
        "clean.sdl"
    ]
);
snap!(check_no_files_is_a_usage_error, ["check"]);

// IR JSON input: `check` validates it, `lower` rewrites it.
snap!(
    check_bad_ir,
    ["check", "--format", "short", "bad-reference.json"]
);
// An IR transform of twelve zeros: a warning that points at the transform (SDL4005).
snap!(
    check_singular_ir_transform,
    ["check", "singular-transform.json"]
);
// Compact IR: the diagnostic points at the offending value, not at `{`.
snap!(
    check_compact_ir_points_at_the_value,
    ["check", "--format", "short", "compact-bad-reference.json"]
);
// An origin span that starts after it ends (issue 20's fuzz finding).
snap!(
    check_inverted_origin_span,
    [
        "check",
        "--format",
        "short",
        "../../../../tests/hostile/fuzz/ir_json/inverted-origin-span.json"
    ]
);

/// `render` agrees with `check` on a singular transform: the same warning, and the image
/// without the object (the floor alone), exit 0.
#[test]
fn render_leaves_out_an_object_with_a_singular_transform() {
    let dir = scratch("render-singular");
    let out = dir.join("out.png");
    let out = out.to_str().unwrap_or("out.png");
    let r = run(&[
        "render",
        "singular-transform.json",
        "-o",
        out,
        "--width",
        "8",
        "--height",
        "6",
    ]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("warning[SDL4005]: `transforms[0]` is singular"),
        "{}",
        r.stderr
    );
    assert!(dir.join("out.png").is_file());
}

#[test]
fn check_and_lower_accept_ir_json() {
    let dir = scratch("ir-input");
    let ir = dir.join("scene.json");
    let ir_s = ir.to_str().expect("utf-8");
    assert_eq!(run(&["lower", "clean.sdl", "-o", ir_s]).status, 0);
    let checked = run(&["check", ir_s]);
    assert_eq!(
        (checked.status, checked.stdout.as_str()),
        (0, ""),
        "{}",
        checked.stderr
    );
    // Lowering IR gives the same IR back, byte for byte.
    let relowered = run(&["lower", ir_s]);
    assert_eq!(relowered.status, 0, "{}", relowered.stderr);
    assert_eq!(
        relowered.stdout,
        std::fs::read_to_string(&ir).expect("read IR")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_stdin() {
    let src = std::fs::read(cli_dir().join("unknown-keyword.sdl")).expect("read input");
    let r = sdlc(
        &["--color", "never", "check", "--format", "short", "-"],
        Some(&src),
    );
    insta::assert_snapshot!(r.transcript());
}

/// The JSON format, one object per line; the code page and the human rendering are checked
/// for presence and then shortened, so editing a page does not churn this snapshot.
#[test]
fn check_json() {
    let r = run(&["check", "--format", "json", "mixed.sdl"]);
    let mut shown = String::new();
    for line in r.stdout.lines() {
        let mut v: serde_json::Value = serde_json::from_str(line).expect("each line is JSON");
        let code = v["code"]["code"].as_str().expect("a code").to_string();
        let page = v["code"]["explanation"].as_str().expect("an explanation");
        assert!(
            page.starts_with(&format!("# {code}")),
            "page of {code}: {page}"
        );
        assert!(v["rendered"].as_str().is_some_and(|s| s.contains(&code)));
        v["code"]["explanation"] = "<code page>".into();
        v["rendered"] = "<human rendering>".into();
        shown.push_str(&serde_json::to_string(&v).expect("serialise"));
        shown.push('\n');
    }
    let r = Run { stdout: shown, ..r };
    insta::assert_snapshot!(r.transcript());
}

// explain, version, help
snap!(explain_code, ["explain", "SDL0002"]);

#[test]
fn explain_accepts_every_spelling() {
    let page = run(&["explain", "SDL0002"]);
    assert_eq!(page.status, 0);
    for key in ["typographic-minus", "sdl0002", "0002", "2"] {
        let r = run(&["explain", key]);
        assert_eq!((r.status, &r.stdout), (0, &page.stdout), "explain {key}");
    }
}
snap!(explain_unknown, ["explain", "SDL0044"]);
snap!(explain_lists_every_code, ["explain"]);
snap!(version, ["--version"]);

#[test]
fn long_help_has_examples() {
    let r = run(&["--help"]);
    assert_eq!(r.status, 0);
    assert!(r.stdout.contains("Examples:"), "{}", r.stdout);
    assert!(r.stdout.contains("sdlc explain SDL0004"));
}

// lower
snap!(lower_errors, ["lower", "unknown-keyword.sdl"]);
snap!(
    lower_compact_strip_spans,
    ["lower", "--compact", "--strip-spans", "clean.sdl"]
);
snap!(
    lower_warnings_still_write,
    [
        "lower",
        "--compact",
        "--strip-spans",
        "typographic-minus.sdl"
    ]
);

#[test]
fn lower_to_stdout_is_the_scene_ir() {
    let r = run(&["lower", "clean.sdl"]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).expect("the output is JSON");
    assert_eq!(v["format"], "sdlc-scene-ir");
    assert_eq!(v["version"], 1);
    insta::assert_snapshot!(r.transcript());
}

#[test]
fn lower_to_file_matches_stdout() {
    let dir = scratch("lower-to-file");
    let out = dir.join("scene.json");
    let out_s = out.to_str().expect("utf-8 temp path");
    let to_file = run(&["lower", "clean.sdl", "-o", out_s]);
    assert_eq!(
        (to_file.status, to_file.stdout.as_str()),
        (0, ""),
        "{}",
        to_file.stderr
    );
    let written = std::fs::read_to_string(&out).expect("the IR file exists");
    let to_stdout = run(&["lower", "clean.sdl"]);
    assert_eq!(written, to_stdout.stdout);
    // With errors nothing is written (and an existing file is left alone).
    let bad = run(&["lower", "unknown-keyword.sdl", "-o", out_s]);
    if bad.status == 1 {
        assert_eq!(std::fs::read_to_string(&out).expect("still there"), written);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn broken_stdout_pipe_is_success() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sdlc"))
        .args(["--color", "never", "lower", "clean.sdl"])
        .current_dir(cli_dir())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    // Close the reading end at once: the writes fail with EPIPE (or fit in the pipe buffer
    // first); either way sdlc must exit 0 without a panic message.
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("internal error"));
}

// render

/// Replaces the timings in the render summary (`0.31 s`) by `<t> s`, and the ray rate
/// (`1084744 rays/s`) by `<n> rays/s`.
fn without_times(s: &str) -> String {
    let mut out = String::new();
    let words: Vec<&str> = s.split_inclusive(' ').collect();
    for (i, word) in words.iter().enumerate() {
        let w = word.trim_end();
        let number = !w.is_empty() && w.chars().all(|c| c.is_ascii_digit() || c == '.');
        let rate = words
            .get(i + 1)
            .is_some_and(|next| next.starts_with("rays/s"));
        out.push_str(match (number, w.contains('.'), rate) {
            (true, true, _) => "<t> ",
            (true, false, true) => "<n> ",
            _ => word,
        });
    }
    out
}

fn render_to(test: &str, input: &str, extra: &[&str]) -> (Run, PathBuf, PathBuf) {
    let dir = scratch(test);
    let png = dir.join("out.png");
    let png_s = png.to_str().expect("utf-8 temp path").to_string();
    let mut args = vec![
        "render", input, "-o", &png_s, "--width", "32", "--height", "24",
    ];
    args.extend_from_slice(extra);
    let mut r = run(&args);
    r.stderr = without_times(&r.stderr.replace(&png_s, "OUT.png"));
    (r, png, dir)
}

/// A rendered image exists, decodes as a PNG of the requested size, and no temporary file
/// is left beside it; a failed render leaves no image at all.
fn check_png(r: &Run, png: &Path, dir: &Path) {
    if r.status == 0 {
        let img = image::open(png).expect("the PNG decodes");
        assert_eq!((img.width(), img.height()), (32, 24));
    } else {
        assert!(!png.exists(), "no image after a failed render");
    }
    let names: Vec<_> = std::fs::read_dir(dir)
        .expect("list")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != "out.png" && n != "scene.json")
        .collect();
    assert!(names.is_empty(), "temporary files left behind: {names:?}");
}

// The render summary's times and ray rate vary from run to run and are masked; the ray
// counts are deterministic (same scene, size and seed) and stay in the snapshot.
#[test]
fn render_sdl() {
    let (r, png, dir) = render_to("render-sdl", "clean.sdl", &["--seed", "1"]);
    check_png(&r, &png, &dir);
    insta::assert_snapshot!(r.transcript());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_adaptive() {
    let (r, png, dir) = render_to(
        "render-adaptive",
        "clean.sdl",
        &["--adaptive", "0.1", "--adaptive-depth", "2"],
    );
    check_png(&r, &png, &dir);
    insta::assert_snapshot!(r.transcript());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The bytes of a 32×24 render of clean.sdl with `extra` flags.
fn render_bytes(test: &str, extra: &[&str]) -> Vec<u8> {
    let (r, png, dir) = render_to(test, "clean.sdl", extra);
    assert_eq!(r.status, 0, "{extra:?}: {}", r.stderr);
    check_png(&r, &png, &dir);
    let img = image::open(&png)
        .expect("the PNG decodes")
        .to_rgb8()
        .into_raw();
    let _ = std::fs::remove_dir_all(&dir);
    img
}

#[test]
fn render_sampling_and_encoding_options() {
    let plain = render_bytes("opts-plain", &[]);
    // One sample is the pixel centre whatever the sampler and filter.
    let centre = render_bytes(
        "opts-centre",
        &["--spp", "1", "--sampler", "sobol", "--filter", "mitchell"],
    );
    assert_eq!(plain, centre);
    // sRGB bytes are never darker than linear ones, and brighten the dark ones.
    let srgb = render_bytes("opts-srgb", &["--encoding", "srgb"]);
    assert!(plain.iter().zip(&srgb).all(|(l, s)| s >= l));
    assert!(
        plain
            .iter()
            .zip(&srgb)
            .any(|(l, s)| *l > 0 && *l < 64 && s > l)
    );
    // The sampler, the filter and a preset each change the picture, deterministically.
    let strat = render_bytes("opts-strat", &["--spp", "4"]);
    let sobol = render_bytes("opts-sobol", &["--spp", "4", "--sampler", "sobol"]);
    let gauss = render_bytes(
        "opts-gauss",
        &["--spp", "4", "--sampler", "sobol", "--filter", "gaussian"],
    );
    let quality = render_bytes("opts-quality", &["--quality", "2"]);
    let grid = render_bytes("opts-grid", &["--adaptive", "0.05"]);
    let rounds = ["--adaptive", "0.05", "--adaptive-pattern", "sobol"];
    let sobol_rounds = render_bytes("opts-sobol-rounds", &rounds);
    assert_ne!(grid, sobol_rounds);
    assert_eq!(
        sobol_rounds,
        render_bytes(
            "opts-sobol-rounds-1",
            &[&rounds[..], &["--threads", "1"]].concat()
        )
    );
    // The neighbour test refines more pixels (next to every edge), the same on any thread count.
    let near = [&rounds[..], &["--adaptive-neighbours"]].concat();
    let neighbours = render_bytes("opts-neighbours", &near);
    assert_ne!(neighbours, sobol_rounds);
    assert_eq!(
        neighbours,
        render_bytes(
            "opts-neighbours-1",
            &[&near[..], &["--threads", "1"]].concat()
        )
    );
    assert_ne!(strat, sobol);
    assert_ne!(sobol, gauss);
    assert_ne!(quality, plain);
    assert_eq!(
        quality,
        render_bytes("opts-quality-again", &["--quality", "2", "--threads", "1"])
    );
}

snap!(
    render_quality_replaces_spp,
    [
        "render",
        "clean.sdl",
        "-o",
        "never.png",
        "--quality",
        "2",
        "--spp",
        "4"
    ]
);
snap!(
    render_quality_out_of_range,
    ["render", "clean.sdl", "-o", "never.png", "--quality", "5"]
);

snap!(
    render_adaptive_pattern_needs_adaptive,
    [
        "render",
        "clean.sdl",
        "-o",
        "never.png",
        "--adaptive-pattern",
        "sobol"
    ]
);

snap!(
    render_adaptive_neighbours_needs_adaptive,
    [
        "render",
        "clean.sdl",
        "-o",
        "never.png",
        "--adaptive-neighbours"
    ]
);

snap!(
    render_adaptive_threshold_out_of_range,
    ["render", "clean.sdl", "-o", "never.png", "--adaptive", "2"]
);

#[test]
fn render_with_stats_and_camera() {
    let (r, png, dir) = render_to(
        "render-stats",
        "clean.sdl",
        &[
            "--stats",
            "-q",
            "--eye",
            "0,3,-6",
            "--fov",
            "60",
            "--integrator",
            "normals",
        ],
    );
    check_png(&r, &png, &dir);
    insta::assert_snapshot!(r.transcript());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_ir_json() {
    let dir = scratch("render-ir");
    let ir = dir.join("scene.json");
    let lowered = run(&["lower", "clean.sdl", "-o", ir.to_str().expect("utf-8")]);
    assert_eq!(lowered.status, 0, "{}", lowered.stderr);
    let png = dir.join("out.png");
    let r = run(&[
        "render",
        ir.to_str().expect("utf-8"),
        "-o",
        png.to_str().expect("utf-8"),
        "--width",
        "32",
        "--height",
        "24",
    ]);
    let from_sdl = render_to("render-ir-sdl", "clean.sdl", &[]);
    assert_eq!(r.status, from_sdl.0.status, "{}", r.stderr);
    check_png(&r, &png, &dir);
    if r.status == 0 {
        // The same scene through the IR gives the same pixels.
        let a = image::open(&png).expect("decode").to_rgb8();
        let b = image::open(&from_sdl.1).expect("decode").to_rgb8();
        assert!(a.as_raw() == b.as_raw(), "IR and SDL renders differ");
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&from_sdl.2);
}

#[test]
fn render_errors_write_no_image() {
    let (r, png, dir) = render_to("render-errors", "unknown-keyword.sdl", &[]);
    check_png(&r, &png, &dir);
    insta::assert_snapshot!(r.transcript());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_bad_ir_json() {
    let r = sdlc(
        &["--color", "never", "render", "-", "-o", "unused.png"],
        Some(b"{\"format\": \"sdlc-scene-ir\",\n \"version\": 1,\n \"lights\": [}\n"),
    );
    assert!(!cli_dir().join("unused.png").exists());
    insta::assert_snapshot!(r.transcript());
}

#[test]
fn render_future_ir_version() {
    let r = sdlc(
        &["--color", "never", "render", "-", "-o", "unused.png"],
        Some(b"{\"format\": \"sdlc-scene-ir\", \"version\": 99}\n"),
    );
    assert!(!cli_dir().join("unused.png").exists());
    insta::assert_snapshot!(r.transcript());
}

snap!(
    render_bad_vector,
    ["render", "clean.sdl", "-o", "x.png", "--eye", "1,2"]
);

#[test]
fn render_to_missing_directory_fails_cleanly() {
    let dir = scratch("render-missing-dir");
    let png = dir.join("no/such/dir/out.png");
    let mut r = run(&[
        "render",
        "clean.sdl",
        "-o",
        png.to_str().expect("utf-8"),
        "--width",
        "8",
        "--height",
        "6",
    ]);
    r.stderr = r.stderr.replace(dir.to_str().expect("utf-8"), "DIR");
    insta::assert_snapshot!(r.transcript());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn input_over_the_size_limit_is_not_read() {
    let dir = scratch("too-large");
    let big = dir.join("big.sdl");
    // Sparse: 64 MiB + 1 byte of zeros without writing them.
    let f = std::fs::File::create(&big).expect("create");
    f.set_len((64 << 20) + 1).expect("set_len");
    drop(f);
    let mut r = run(&["check", "--format", "short", big.to_str().expect("utf-8")]);
    r.stdout = r.stdout.replace(dir.to_str().expect("utf-8"), "DIR");
    r.stderr = r.stderr.replace(dir.to_str().expect("utf-8"), "DIR");
    insta::assert_snapshot!(r.transcript());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn colour_always_and_never() {
    let always = run(&["check", "--color", "always", "unknown-keyword.sdl"]);
    assert!(always.stdout.contains("\x1b["), "{}", always.stdout);
    let never = run(&["check", "unknown-keyword.sdl"]);
    assert!(!never.stdout.contains('\x1b') && !never.stderr.contains('\x1b'));
    // `auto` with stdout a pipe: no colour.
    let auto = sdlc(&["check", "unknown-keyword.sdl"], None);
    assert!(!auto.stdout.contains('\x1b'));
    assert_eq!(auto.stdout, never.stdout);
}

/// A render-time error of an IR scene (a pixmap that does not decode) is shown in the SDL file
/// the IR was lowered from, found through the IR's `origins`.
#[test]
fn render_time_error_of_ir_points_into_the_sdl() {
    let dir = scratch("render-ir-pixmap");
    for f in ["bad-pixmap.sdl", "garbage.bmp"] {
        std::fs::copy(cli_dir().join(f), dir.join(f)).expect("copy input");
    }
    let in_dir = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_sdlc"))
            .args(["--color", "never"])
            .args(args)
            .current_dir(&dir)
            .env("NO_COLOR", "1")
            .stdin(Stdio::null())
            .output()
            .expect("run sdlc");
        Run {
            status: out.status.code().unwrap_or(-1),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        }
    };
    // `lower` does not decode pixmaps, so the IR is written...
    let lowered = in_dir(&["lower", "bad-pixmap.sdl", "-o", "scene.json"]);
    assert_eq!(lowered.status, 0, "{}", lowered.stderr);
    // ...and rendering it fails on the pixmap, pointing at the `makePixmap` line.
    let r = in_dir(&[
        "render",
        "scene.json",
        "-o",
        "out.png",
        "--width",
        "8",
        "--height",
        "6",
    ]);
    assert!(!dir.join("out.png").exists());
    insta::assert_snapshot!(r.transcript());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_png_to_stdout() {
    let out = Command::new(env!("CARGO_BIN_EXE_sdlc"))
        .args([
            "--color",
            "never",
            "render",
            "clean.sdl",
            "-o",
            "-",
            "--width",
            "32",
            "--height",
            "24",
        ])
        .current_dir(cli_dir())
        .stdin(Stdio::null())
        .output()
        .expect("run sdlc");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::load_from_memory(&out.stdout).expect("stdout is a PNG");
    assert_eq!((img.width(), img.height()), (32, 24));
    assert!(!cli_dir().join("-").exists());
}

// Issue 16: command-line robustness.

/// `sdlc --color never ARGS…` run in `dir`.
fn run_in(dir: &Path, args: &[&str], stdin: Option<&[u8]>) -> Run {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sdlc"));
    cmd.args(["--color", "never"])
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("spawn sdlc");
    if let Some(bytes) = stdin {
        let mut pipe = child.stdin.take().expect("stdin pipe");
        // sdlc may refuse its arguments and exit before reading: a closed pipe is fine.
        match pipe.write_all(bytes) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => panic!("write stdin: {e}"),
            _ => {}
        }
    }
    let out = child.wait_with_output().expect("wait for sdlc");
    Run {
        status: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs a system tool (`mknod`, `mkfifo`) that the output tests need.
fn tool(name: &str, args: &[&str]) {
    let status = Command::new(name)
        .args(args)
        .status()
        .unwrap_or_else(|e| panic!("run {name}: {e}"));
    assert!(status.success(), "{name} {args:?} failed");
}

fn file_type(path: &Path) -> std::fs::FileType {
    std::fs::symlink_metadata(path)
        .expect("the path still exists")
        .file_type()
}

/// `-o` onto a private character device (a copy of /dev/null made with `mknod` in a temporary
/// directory, never the machine's own): written through, and still a device afterwards.
/// A copy of /dev/full reports the write error, with exit status 2.
#[cfg(unix)]
#[test]
fn output_to_a_device_writes_through() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("out-device");
    let null = dir.join("null");
    let full = dir.join("full");
    tool("mknod", &[null.to_str().expect("utf-8"), "c", "1", "3"]);
    tool("mknod", &[full.to_str().expect("utf-8"), "c", "1", "7"]);
    for args in [
        &[
            "render",
            "clean.sdl",
            "-o",
            "DEV",
            "--width",
            "8",
            "--height",
            "6",
        ][..],
        &["lower", "clean.sdl", "-o", "DEV"][..],
    ] {
        let with = |dev: &Path| -> Vec<String> {
            args.iter()
                .map(|a| {
                    if *a == "DEV" {
                        dev.display().to_string()
                    } else {
                        a.to_string()
                    }
                })
                .collect()
        };
        let a = with(&null);
        let r = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(r.status, 0, "{}", r.stderr);
        assert!(
            file_type(&null).is_char_device(),
            "{args:?} replaced the device"
        );
        let a = with(&full);
        let mut r = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(file_type(&full).is_char_device());
        r.stderr = r.stderr.replace(dir.to_str().expect("utf-8"), "DIR");
        assert_eq!(
            (r.status, r.stderr.lines().last()),
            (
                2,
                Some("error: cannot write `DIR/full`: no space left on device")
            ),
            "{}",
            r.stderr
        );
    }
    let names: Vec<_> = std::fs::read_dir(&dir)
        .expect("list")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .collect();
    assert_eq!(names.len(), 2, "temporary files left: {names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `-o` onto a FIFO: the reader gets the bytes, and the FIFO stays a FIFO.
#[cfg(target_os = "linux")]
#[test]
fn output_to_a_fifo_writes_through() {
    use std::io::Read;
    use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
    const O_NONBLOCK: i32 = 0o4000;
    let dir = scratch("out-fifo");
    let fifo = dir.join("pipe.json");
    tool("mkfifo", &[fifo.to_str().expect("utf-8")]);
    // Opened for reading without blocking, so sdlc's open for writing finds a reader; the IR
    // of `clean.sdl` fits in the pipe's buffer, so sdlc never waits for this test to read.
    let mut reader = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(O_NONBLOCK)
        .open(&fifo)
        .expect("open the FIFO");
    let r = run(&["lower", "clean.sdl", "-o", fifo.to_str().expect("utf-8")]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let mut got = String::new();
    reader.read_to_string(&mut got).expect("read the FIFO");
    assert_eq!(got, run(&["lower", "clean.sdl"]).stdout);
    assert!(file_type(&fifo).is_fifo());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `-o` onto a symbolic link: the link stays, its target gets the image (replaced whole).
#[cfg(unix)]
#[test]
fn output_through_a_symlink_replaces_its_target() {
    let dir = scratch("out-symlink");
    std::fs::create_dir(dir.join("real")).expect("mkdir");
    let target = dir.join("real/image.png");
    std::fs::write(&target, b"old").expect("write");
    let link = dir.join("link.png");
    std::os::unix::fs::symlink("real/image.png", &link).expect("symlink");
    // And a dangling link: its target is created.
    let dangling = dir.join("dangling.png");
    std::os::unix::fs::symlink("real/new.png", &dangling).expect("symlink");
    for l in [&link, &dangling] {
        let r = run(&[
            "render",
            "clean.sdl",
            "-o",
            l.to_str().expect("utf-8"),
            "--width",
            "8",
            "--height",
            "6",
        ]);
        assert_eq!(r.status, 0, "{}", r.stderr);
        assert!(file_type(l).is_symlink(), "the link was replaced");
    }
    for t in [&target, &dir.join("real/new.png")] {
        let img = image::open(t).expect("the target is a PNG");
        assert_eq!((img.width(), img.height()), (8, 6));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

snap!(
    render_degenerate_camera_from_flags,
    [
        "render",
        "clean.sdl",
        "-o",
        "never.png",
        "--eye",
        "0,0,0",
        "--look",
        "0,0,0"
    ]
);
snap!(
    render_zero_up_from_flags,
    ["render", "clean.sdl", "-o", "never.png", "--up", "0,0,0"]
);
// `clean.sdl` looks at the origin: an eye straight above it makes up (0, 1, 0) parallel.
snap!(
    render_up_along_the_view_from_flags,
    ["render", "clean.sdl", "-o", "never.png", "--eye", "0,5,0"]
);

#[test]
fn camera_flags_that_fix_the_view_are_fine() {
    let (r, png, dir) = render_to(
        "camera-ok",
        "clean.sdl",
        &["--eye", "0,5,0", "--up", "0,0,-1"],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    check_png(&r, &png, &dir);
    assert!(!cli_dir().join("never.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The image format follows the extension; each file decodes as that format.
#[test]
fn image_formats_by_extension() {
    let dir = scratch("formats");
    for (name, format) in [
        ("a.png", Some(image::ImageFormat::Png)),
        ("a.ppm", Some(image::ImageFormat::Pnm)),
        ("a.PNM", Some(image::ImageFormat::Pnm)),
        ("a.bmp", Some(image::ImageFormat::Bmp)),
        ("a.pfm", None),
    ] {
        let path = dir.join(name);
        let r = run(&[
            "render",
            "clean.sdl",
            "-o",
            path.to_str().expect("utf-8"),
            "--width",
            "8",
            "--height",
            "6",
        ]);
        assert_eq!(r.status, 0, "{name}: {}", r.stderr);
        let bytes = std::fs::read(&path).expect("written");
        match format {
            Some(f) => {
                assert_eq!(image::guess_format(&bytes).ok(), Some(f), "{name}");
                let img = image::load_from_memory_with_format(&bytes, f).expect("decodes");
                assert_eq!((img.width(), img.height()), (8, 6));
            }
            None => {
                let header = b"PF\n8 6\n-1.0\n";
                assert_eq!(&bytes[..header.len()], header);
                assert_eq!(bytes.len(), header.len() + 8 * 6 * 3 * 4);
            }
        }
    }
    // The PPM holds the same pixels as the PNG.
    let png = image::open(dir.join("a.png")).expect("png").to_rgb8();
    let ppm = image::open(dir.join("a.ppm")).expect("ppm").to_rgb8();
    assert!(png.as_raw() == ppm.as_raw());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_image_extension_writes_nothing() {
    let dir = scratch("format-unknown");
    for name in ["out.jpg", "out"] {
        let path = dir.join(name);
        let mut r = run(&["render", "clean.sdl", "-o", path.to_str().expect("utf-8")]);
        r.stderr = r.stderr.replace(dir.to_str().expect("utf-8"), "DIR");
        assert_eq!(r.status, 2);
        insta::assert_snapshot!(
            format!("image_format_{}", name.replace('.', "_")),
            r.transcript()
        );
    }
    assert_eq!(std::fs::read_dir(&dir).expect("list").count(), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

snap!(
    image_format_flag_disagrees_with_the_extension,
    [
        "render",
        "clean.sdl",
        "-o",
        "never.png",
        "--image-format",
        "bmp"
    ]
);

#[test]
fn image_format_on_stdout() {
    for (flag, magic) in [
        (None, &b"\x89PNG"[..]),
        (Some("ppm"), b"P6\n"),
        (Some("bmp"), b"BM"),
    ] {
        let mut args = vec![
            "--color",
            "never",
            "render",
            "clean.sdl",
            "-o",
            "-",
            "--width",
            "4",
            "--height",
            "3",
        ];
        if let Some(f) = flag {
            args.extend(["--image-format", f]);
        }
        let out = Command::new(env!("CARGO_BIN_EXE_sdlc"))
            .args(&args)
            .current_dir(cli_dir())
            .stdin(Stdio::null())
            .output()
            .expect("run sdlc");
        assert_eq!(out.status.code(), Some(0));
        assert!(out.stdout.starts_with(magic), "{flag:?}");
        let img = image::load_from_memory(&out.stdout).expect("decodes");
        assert_eq!((img.width(), img.height()), (4, 3));
    }
}

/// An IR file with a pixmap renders from any directory: `lower -o` writes the pixmap's path
/// relative to the IR file, `lower` to stdout writes it absolute. A missing pixmap at render
/// time is SDL2009 ("cannot read"), not SDL5001 ("cannot decode").
#[test]
fn ir_with_pixmaps_renders_from_anywhere() {
    let dir = scratch("ir-pixmap");
    let scene = dir.join("scene");
    std::fs::create_dir_all(scene.join("tex")).expect("mkdir");
    std::fs::create_dir_all(dir.join("elsewhere")).expect("mkdir");
    image::save_buffer(
        scene.join("tex/red.png"),
        &[255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255],
        2,
        2,
        image::ExtendedColorType::Rgb8,
    )
    .expect("write the pixmap");
    std::fs::write(
        scene.join("good.sdl"),
        "light 4 4 4 1 1 1\nmakePixmap 1 tex/red.png\ntexture 1\nsphere\n",
    )
    .expect("write the scene");
    let lowered = run_in(
        &dir,
        &["lower", "scene/good.sdl", "-o", "scene/sub/good.json"],
        None,
    );
    assert_eq!(lowered.status, 2, "the directory does not exist yet");
    std::fs::create_dir(scene.join("sub")).expect("mkdir");
    let lowered = run_in(
        &dir,
        &["lower", "scene/good.sdl", "-o", "scene/sub/good.json"],
        None,
    );
    assert_eq!(lowered.status, 0, "{}", lowered.stderr);
    let ir: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(scene.join("sub/good.json")).expect("read IR"),
    )
    .expect("JSON");
    assert_eq!(ir["pixmaps"][0]["path"], "../tex/red.png");
    let stdout = run_in(&dir, &["lower", "scene/good.sdl"], None);
    let abs: serde_json::Value = serde_json::from_str(&stdout.stdout).expect("JSON");
    let abs_path = abs["pixmaps"][0]["path"].as_str().expect("a path");
    assert!(Path::new(abs_path).is_absolute(), "{abs_path}");
    std::fs::write(dir.join("abs.json"), &stdout.stdout).expect("write");
    // Rendered from another directory, both give the SDL render's pixels.
    let render = |cwd: &Path, input: &Path, out: &str| {
        let r = run_in(
            cwd,
            &[
                "render",
                input.to_str().expect("utf-8"),
                "-o",
                out,
                "--width",
                "8",
                "--height",
                "6",
            ],
            None,
        );
        assert_eq!(r.status, 0, "{}", r.stderr);
        image::open(cwd.join(out)).expect("decodes").to_rgb8()
    };
    let elsewhere = dir.join("elsewhere");
    let from_sdl = render(&elsewhere, &scene.join("good.sdl"), "sdl.png");
    let from_ir = render(&elsewhere, &scene.join("sub/good.json"), "ir.png");
    let from_abs = render(&elsewhere, &dir.join("abs.json"), "abs.png");
    assert!(from_sdl.as_raw() == from_ir.as_raw());
    assert!(from_sdl.as_raw() == from_abs.as_raw());
    // The pixmap gone: "cannot read", not "cannot decode".
    std::fs::remove_file(scene.join("tex/red.png")).expect("remove");
    let r = run_in(
        &elsewhere,
        &[
            "render",
            "../scene/sub/good.json",
            "-o",
            "x.png",
            "--width",
            "8",
            "--height",
            "6",
        ],
        None,
    );
    assert_eq!(r.status, 1);
    assert!(
        r.stderr.contains(
            "error[SDL2009]: cannot read pixmap file `../tex/red.png`: no such file or directory"
        ),
        "{}",
        r.stderr
    );
    assert!(!elsewhere.join("x.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

snap!(
    render_samples_over_the_limit_is_a_usage_error,
    ["render", "clean.sdl", "-o", "never.png", "--spp", "100000"]
);
snap!(
    render_pixels_over_the_limit_is_a_usage_error,
    [
        "render",
        "clean.sdl",
        "-o",
        "never.png",
        "--width",
        "100000",
        "--height",
        "100000"
    ]
);
snap!(check_missing_mesh, ["check", "missing-mesh.sdl"]);
// docs/language.md §6: student keywords exist only under their dialect, and
// `--allow-missing` turns missing files into warnings.
snap!(check_student_keywords_in_hill, ["check", "dialects.sdl"]);
snap!(
    check_student_keywords_in_ece660,
    [
        "check",
        "--format",
        "short",
        "--dialect",
        "ece660",
        "dialects.sdl"
    ]
);
snap!(
    check_student_keywords_in_ece661_allow_missing,
    [
        "check",
        "--format",
        "short",
        "--dialect",
        "ece661",
        "--allow-missing",
        "dialects.sdl"
    ]
);
snap!(
    check_missing_files,
    ["check", "--format", "short", "missing-files.sdl"]
);
snap!(
    check_missing_files_allowed,
    [
        "check",
        "--format",
        "short",
        "--allow-missing",
        "missing-files.sdl"
    ]
);
snap!(
    check_short_names_the_incomplete_statement,
    ["check", "--format", "short", "incomplete-statement.sdl"]
);

/// `backgroundImage` (ECE 661) shows its 16 × 8 image pixel for pixel at the frame's bottom
/// left, behind the rays that hit nothing, and the background colour elsewhere; a tile of
/// the bottom rows shows the same pixels.
#[test]
fn background_image_shows_at_the_bottom_left() {
    let (r, png, dir) = render_to("backdrop", "backdrop.sdl", &["--dialect", "ece661"]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let img = image::open(&png).expect("decodes").to_rgb8();
    let px = |x, y| img.get_pixel(x, y).0;
    assert_eq!(
        px(0, 16),
        [255, 255, 255],
        "the image's top row sits on frame row 16"
    );
    assert_eq!(px(7, 23), [255, 0, 0], "bottom left: red");
    assert_eq!(px(15, 23), [0, 255, 0], "bottom, column 15: green");
    assert_eq!(
        px(16, 23),
        [0, 0, 255],
        "right of the image: the background colour"
    );
    assert_eq!(
        px(0, 15),
        [0, 0, 255],
        "above the image: the background colour"
    );
    let centre = px(16, 12);
    assert_ne!(centre, [0, 0, 255], "the sphere covers the centre");
    let tile = dir.join("tile.png");
    let t = run(&[
        "render",
        "backdrop.sdl",
        "--dialect",
        "ece661",
        "--width",
        "32",
        "--height",
        "24",
        "--tile",
        "1/2",
        "-o",
        tile.to_str().expect("utf-8 temp path"),
    ]);
    assert_eq!(t.status, 0, "{}", t.stderr);
    let part = image::open(&tile).expect("decodes").to_rgb8();
    for y in 0..12 {
        for x in 0..32 {
            assert_eq!(
                part.get_pixel(x, y).0,
                px(x, y + 12),
                "({x}, {y}) of the lower band"
            );
        }
    }
    // The IR names the image, with a path that still finds it (absolute on stdout).
    let l = run(&["lower", "backdrop.sdl", "--dialect", "ece661"]);
    assert_eq!(l.status, 0, "{}", l.stderr);
    let ir: serde_json::Value = serde_json::from_str(&l.stdout).expect("IR JSON");
    let path = ir["settings"]["background_image"].as_str().expect("a path");
    assert!(
        Path::new(path).is_absolute() && path.ends_with("sky.ppm"),
        "{path}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--integrator depth` spans the visible depth range: the nearest hit is white, the
/// farthest 0.2 grey (51), the background black.
#[test]
fn depth_uses_the_visible_range() {
    let (r, png, dir) = render_to("depth", "clean.sdl", &["--integrator", "depth"]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let img = image::open(&png).expect("decodes").to_rgb8();
    let greys: Vec<u8> = img.pixels().map(|p| p[0]).collect();
    let hits: Vec<u8> = greys.iter().copied().filter(|&g| g > 0).collect();
    assert_eq!(hits.iter().max(), Some(&255));
    assert_eq!(hits.iter().min(), Some(&51));
    assert!(greys.contains(&0), "the background stays black");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn docs_state_the_flag_defaults() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let language = std::fs::read_to_string(root.join("docs/language.md")).expect("language.md");
    let help = run(&["check", "--help"]).stdout;
    assert!(help.contains("--max-mesh-size <N>"), "{help}");
    assert!(help.contains("[default: 4000000]"), "{help}");
    assert!(language.contains("at most 4 million vertices"));
    assert!(!language.contains("10 million vertices"));
    assert!(
        language.contains("`maxRecursionDepth`\n  outside 0 to 64")
            || language.contains("outside 0 to 64")
    );
    for page in ["SDL0001", "SDL0004", "SDL2014"] {
        let text = run(&["explain", page]).stdout;
        assert!(!text.is_empty());
    }
}

/// Each subcommand's `--help` lists only its own options.
#[test]
fn help_shows_each_subcommand_its_own_options() {
    let help = |sub: &str| run(&[sub, "--help"]).stdout;
    let explain = help("explain");
    assert!(!explain.contains("--max-"), "{explain}");
    assert!(!explain.contains("--format"), "{explain}");
    let lower = help("lower");
    for flag in [
        "--max-input-mib",
        "--max-mesh-size",
        "--format",
        "--deny",
        "--allow",
    ] {
        assert!(lower.contains(flag), "lower: {flag}");
    }
    for flag in [
        "--max-pixels",
        "--max-samples",
        "--max-pixmap-side",
        "--width",
    ] {
        assert!(!lower.contains(flag), "lower: {flag}");
    }
    let check = help("check");
    assert!(check.contains("--max-pixmap-side") && !check.contains("--max-pixels"));
    let render = help("render");
    for flag in [
        "--max-pixels",
        "--max-pixmap-side",
        "--max-mesh-size",
        "--format",
        "--deny",
    ] {
        assert!(render.contains(flag), "render: {flag}");
    }
}

snap!(
    lower_format_short,
    [
        "lower",
        "--format",
        "short",
        "--compact",
        "--strip-spans",
        "typographic-minus.sdl"
    ]
);
snap!(
    lower_allow_a_lint,
    [
        "lower",
        "-A",
        "typographic-minus",
        "--compact",
        "--strip-spans",
        "typographic-minus.sdl"
    ]
);

#[test]
fn render_denies_warnings_and_prints_json() {
    let (r, png, dir) = render_to("render-deny", "typographic-minus.sdl", &["-D", "warnings"]);
    assert_eq!(r.status, 1, "{}", r.stderr);
    check_png(&r, &png, &dir);
    insta::assert_snapshot!(r.transcript());
    let (r, png, dir2) = render_to(
        "render-json",
        "typographic-minus.sdl",
        &["--format", "json", "-q"],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    check_png(&r, &png, &dir2);
    let v: serde_json::Value = serde_json::from_str(r.stderr.trim()).expect("one JSON line");
    assert_eq!(v["code"]["code"], "SDL0002");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

#[test]
fn too_many_threads_are_capped_with_a_warning() {
    let (r, png, dir) = render_to("threads", "clean.sdl", &["--threads", "1000"]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    check_png(&r, &png, &dir);
    let first = r.stderr.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("warning: `--threads 1000` is more than 4 per core on ")
            && first.contains(": using "),
        "{}",
        r.stderr
    );
    let _ = std::fs::remove_dir_all(&dir);
}

snap!(check_empty_file, ["check", "empty.sdl"]);
snap!(check_no_lights, ["check", "no-lights.sdl"]);
snap!(
    check_emissive_only_is_lit,
    ["check", "-v", "emissive-only.sdl"]
);
snap!(
    check_allow_no_lights,
    ["check", "-v", "-A", "no-lights", "no-lights.sdl"]
);

/// `render` and `lower` word a missing output directory the same way.
#[test]
fn write_errors_have_one_wording() {
    let dir = scratch("write-errors");
    let missing = dir.join("no/such");
    let lower = run(&[
        "lower",
        "clean.sdl",
        "-o",
        missing.join("a.json").to_str().expect("utf-8"),
    ]);
    let render = run(&[
        "render",
        "clean.sdl",
        "-o",
        missing.join("a.png").to_str().expect("utf-8"),
    ]);
    let d = dir.to_str().expect("utf-8");
    assert_eq!(
        (lower.status, lower.stderr.replace(d, "DIR")),
        (
            2,
            "error: cannot write `DIR/no/such/a.json`: no such directory `DIR/no/such`\n"
                .to_string()
        )
    );
    assert_eq!(
        (render.status, render.stderr.replace(d, "DIR")),
        (
            2,
            "error: cannot write `DIR/no/such/a.png`: no such directory `DIR/no/such`\n"
                .to_string()
        )
    );
    // A directory given as the output, with or without an image extension.
    for sub in ["lower", "render"] {
        let r = run(&[sub, "clean.sdl", "-o", d]);
        assert_eq!(
            r.stderr.replace(d, "DIR"),
            "error: cannot write `DIR`: it is a directory\n",
            "{sub}"
        );
    }
    let png_dir = dir.join("d.png");
    std::fs::create_dir(&png_dir).expect("mkdir");
    let r = run(&[
        "render",
        "clean.sdl",
        "-o",
        png_dir.to_str().expect("utf-8"),
    ]);
    assert_eq!(
        r.stderr.replace(d, "DIR"),
        "error: cannot write `DIR/d.png`: it is a directory\n"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Without `-o`, `render` writes `STEM.png` in the current directory and names it; from
/// standard input it needs `-o`.
#[test]
fn render_without_output_writes_stem_png_here() {
    let dir = scratch("no-output");
    std::fs::create_dir(dir.join("here")).expect("mkdir");
    std::fs::copy(cli_dir().join("clean.sdl"), dir.join("clean.sdl")).expect("copy");
    let r = run_in(
        &dir.join("here"),
        &["render", "../clean.sdl", "--width", "8", "--height", "6"],
        None,
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr.starts_with("rendered clean.png 8x6"),
        "{}",
        r.stderr
    );
    let img = image::open(dir.join("here/clean.png")).expect("written here");
    assert_eq!((img.width(), img.height()), (8, 6));
    assert!(!dir.join("clean.png").exists());
    let src = std::fs::read(dir.join("clean.sdl")).expect("read");
    let r = run_in(&dir, &["render", "-"], Some(&src));
    insta::assert_snapshot!(r.transcript());
    assert_eq!(std::fs::read_dir(&dir).expect("list").count(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

/// An IR whose origin spans reach past the end of the SDL file it names (the file was edited
/// after `lower`) is refused with SDL4005 at the value; the file as lowered is fine, and an IR
/// whose file cannot be found is not judged by it.
#[test]
fn ir_origin_spans_past_the_end_of_their_file_are_errors() {
    let dir = scratch("ir-origin-past-end");
    std::fs::write(
        dir.join("s.sdl"),
        "light 4 4 4 1 1 1\npush translate 1 2 3 sphere pop\ncube\n",
    )
    .expect("write the scene");
    let lowered = run_in(&dir, &["lower", "s.sdl", "-o", "s.json"], None);
    assert_eq!(lowered.status, 0, "{}", lowered.stderr);
    let ok = run_in(&dir, &["check", "s.json"], None);
    assert_eq!(ok.status, 0, "{}{}", ok.stdout, ok.stderr);
    std::fs::write(dir.join("s.sdl"), "cube\n").expect("shorten the scene");
    let stale = run_in(&dir, &["check", "--format", "short", "s.json"], None);
    assert_eq!(stale.status, 1, "{}{}", stale.stdout, stale.stderr);
    assert!(stale.stdout.contains("SDL4005"), "{}", stale.stdout);
    assert!(
        stale.stdout.contains("past the end of `s.sdl`"),
        "{}",
        stale.stdout
    );
    let render = run_in(&dir, &["render", "s.json", "-o", "s.png"], None);
    assert_eq!(render.status, 1, "{}", render.stderr);
    assert!(!dir.join("s.png").exists());
    std::fs::remove_file(dir.join("s.sdl")).expect("remove the scene");
    let unknown = run_in(&dir, &["check", "s.json"], None);
    assert_eq!(unknown.status, 0, "{}{}", unknown.stdout, unknown.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}
