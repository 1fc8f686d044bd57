//! `render --tile/--region` and `sdlc assemble` through the real binary: every scene in
//! `scenes/` rendered as N = 1, 3, 4 and 7 tiles assembles to the one-shot render's bytes;
//! bad flags are usage errors (exit 2, no file); missing, overlapping and foreign parts are
//! input errors (exit 1) naming the part, with nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

struct Run {
    status: i32,
    stderr: String,
}

fn sdlc(dir: &Path, args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_sdlc"))
        .args(["--color", "never", "-q"])
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("run sdlc");
    Run {
        status: out.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdlc-tiles-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("scenes/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "sdl"))
        .collect();
    v.sort();
    assert!(v.len() >= 5);
    v
}

fn pixels(png: &Path) -> (u32, u32, Vec<u8>) {
    let img = image::open(png)
        .unwrap_or_else(|e| panic!("{}: {e}", png.display()))
        .to_rgb8();
    (img.width(), img.height(), img.into_raw())
}

const SIZE: [&str; 4] = ["--width", "36", "--height", "27"];

#[test]
fn tiles_of_every_scene_assemble_to_the_one_shot_render() {
    let dir = scratch("every-scene");
    for scene in scenes() {
        let s = scene.to_str().expect("utf-8 path");
        let modes: &[&[&str]] = &[&["--spp", "2", "--seed", "5"], &["--adaptive", "0.05"]];
        for (m, mode) in modes.iter().enumerate() {
            let whole = dir.join("whole.png");
            let w = whole.to_str().expect("utf-8 path");
            let r = sdlc(&dir, &[&["render", s, "-o", w], &SIZE[..], mode].concat());
            assert_eq!(r.status, 0, "{s}: {}", r.stderr);
            // Adaptive sampling's partition is tested for every N in-process (tests/tiles.rs);
            // here one split exercises the flags.
            let ns: &[u32] = if m == 0 { &[1, 3, 4, 7] } else { &[3] };
            for &n in ns {
                let mut parts = Vec::new();
                for k in (0..n).rev() {
                    let part = dir.join(format!("part-{k}-of-{n}.png"));
                    let tile = format!("{k}/{n}");
                    let p = part.to_str().expect("utf-8 path");
                    let r = sdlc(
                        &dir,
                        &[&["render", s, "-o", p, "--tile", &tile], &SIZE[..], mode].concat(),
                    );
                    assert_eq!(r.status, 0, "{s} tile {tile}: {}", r.stderr);
                    parts.push(p.to_string());
                }
                let out = dir.join("assembled.png");
                let mut args = vec!["assemble", "-o", out.to_str().expect("utf-8 path")];
                args.extend(parts.iter().map(String::as_str));
                let r = sdlc(&dir, &args);
                assert_eq!(r.status, 0, "{s} N = {n}: {}", r.stderr);
                assert!(
                    pixels(&out) == pixels(&whole),
                    "{s} {mode:?} N = {n}: the assembled image differs from the one-shot render"
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn regions_of_a_grid_assemble_too() {
    let dir = scratch("grid");
    let scene = scenes().remove(0);
    let s = scene.to_str().expect("utf-8 path");
    let r = sdlc(
        &dir,
        &[&["render", s, "-o", "whole.png"], &SIZE[..]].concat(),
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    let mut args = vec!["assemble".to_string(), "-o".into(), "grid.png".into()];
    for (i, region) in ["0,0,20,13", "20,0,36,13", "0,13,36,27"].iter().enumerate() {
        let name = format!("r{i}.png");
        let r = sdlc(
            &dir,
            &[&["render", s, "-o", &name, "--region", region], &SIZE[..]].concat(),
        );
        assert_eq!(r.status, 0, "{region}: {}", r.stderr);
        args.push(name);
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let r = sdlc(&dir, &args);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(pixels(&dir.join("grid.png")) == pixels(&dir.join("whole.png")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_tiles_and_regions_are_usage_errors_and_write_nothing() {
    let dir = scratch("bad-flags");
    let scene = scenes().remove(0);
    let s = scene.to_str().expect("utf-8 path");
    for flags in [
        &["--tile", "4/4"][..],
        &["--tile", "0/0"],
        &["--tile", "1/x"],
        &["--tile", "0/28"],
        &["--region", "0,0,37,10"],
        &["--region", "5,5,5,10"],
        &["--region", "1,2,3"],
        &["--tile", "0/2", "--region", "0,0,1,1"],
    ] {
        let r = sdlc(
            &dir,
            &[&["render", s, "-o", "out.png"], &SIZE[..], flags].concat(),
        );
        assert_eq!(r.status, 2, "{flags:?}: {}", r.stderr);
        assert!(!dir.join("out.png").exists(), "{flags:?} wrote a file");
    }
    let r = sdlc(
        &dir,
        &[&["render", s, "-o", "out.bmp", "--tile", "0/2"], &SIZE[..]].concat(),
    );
    assert_eq!(r.status, 2, "{}", r.stderr);
    assert!(r.stderr.contains("PNG"), "{}", r.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_overlapping_and_foreign_parts_are_named_and_nothing_is_written() {
    let dir = scratch("bad-parts");
    let scene = scenes().remove(0);
    let s = scene.to_str().expect("utf-8 path");
    for k in 0..3 {
        let (name, tile) = (format!("t{k}.png"), format!("{k}/3"));
        let r = sdlc(
            &dir,
            &[&["render", s, "-o", &name, "--tile", &tile], &SIZE[..]].concat(),
        );
        assert_eq!(r.status, 0, "{}", r.stderr);
    }
    let r = sdlc(
        &dir,
        &[
            &[
                "render",
                s,
                "-o",
                "other.png",
                "--tile",
                "1/3",
                "--seed",
                "9",
            ],
            &SIZE[..],
        ]
        .concat(),
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    let r = sdlc(
        &dir,
        &[
            "render",
            s,
            "-o",
            "plain.png",
            "--width",
            "36",
            "--height",
            "27",
        ],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);

    let cases: [(&[&str], &str); 4] = [
        (&["t0.png", "t2.png"], "tile 1/3 is missing"),
        (
            &["t0.png", "t1.png", "t1.png", "t2.png"],
            "part `t1.png`: it overlaps `t1.png`",
        ),
        (
            &["t0.png", "other.png", "t2.png"],
            "part `other.png`: it comes from another scene",
        ),
        (
            &["t0.png", "plain.png", "t2.png"],
            "part `plain.png`: not an sdlc part",
        ),
    ];
    for (parts, expected) in cases {
        let r = sdlc(&dir, &[&["assemble", "-o", "out.png"], parts].concat());
        assert_eq!(r.status, 1, "{parts:?}: {}", r.stderr);
        assert!(r.stderr.contains(expected), "{parts:?}: {}", r.stderr);
        assert!(!dir.join("out.png").exists(), "{parts:?} wrote a file");
    }
    let r = sdlc(&dir, &["assemble", "-o", "out.png", "no-such-part.png"]);
    assert_eq!(r.status, 1, "{}", r.stderr);
    assert!(r.stderr.contains("no-such-part.png"), "{}", r.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn stats_json_of_a_part_has_its_region() {
    let dir = scratch("stats");
    let scene = scenes().remove(0);
    let s = scene.to_str().expect("utf-8 path");
    let r = sdlc(
        &dir,
        &[
            &[
                "render", s, "-o", "t.png", "--tile", "1/3", "--stats", "json",
            ],
            &SIZE[..],
        ]
        .concat(),
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    // The scene's warnings come first; the statistics are the last line.
    let last = r.stderr.lines().last().unwrap_or_default();
    let v: serde_json::Value = serde_json::from_str(last).expect("one JSON object");
    assert_eq!(
        v["region"],
        serde_json::json!({"x0": 0, "y0": 9, "x1": 36, "y1": 18})
    );
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(36), Some(27))
    );
    for key in ["prepare_seconds", "trace_seconds", "total_seconds"] {
        assert!(v[key].as_f64().is_some_and(f64::is_finite), "{key}");
    }
    assert_eq!(v["samples"], 36 * 9);
    let rays = v["rays"].as_object().expect("rays");
    let keys: Vec<&str> = rays.keys().map(String::as_str).collect();
    assert_eq!(keys, ["primary", "reflected", "refracted", "shadow"]);
    assert_eq!(v["rays"]["primary"], 36 * 9);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `contrib/parallel/render.sh` with two local GNU parallel jobs gives the one-shot image.
/// `.ci/run` installs GNU parallel; elsewhere the test says it is skipped, but under CI=true a
/// missing `parallel` fails it.
#[test]
fn gnu_parallel_script_renders_the_one_shot_image() {
    let have = Command::new("parallel")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !have {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "GNU parallel is missing (.ci/run installs it)"
        );
        eprintln!("skipped: GNU parallel is not installed");
        return;
    }
    let dir = scratch("parallel");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scene = root.join("scenes/whitted-showcase.sdl");
    let s = scene.to_str().expect("utf-8 path");
    let r = sdlc(
        &dir,
        &[&["render", s, "-o", "whole.png"], &SIZE[..]].concat(),
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    let out = Command::new("bash")
        .arg(root.join("contrib/parallel/render.sh"))
        .args([s, "tiled.png", "4"])
        .args(SIZE)
        .env("SDLC", env!("CARGO_BIN_EXE_sdlc"))
        .env("PARALLEL_OPTS", "-j 2")
        .env("TMPDIR", &dir)
        .current_dir(&dir)
        .stdin(Stdio::null())
        .output()
        .expect("run render.sh");
    assert!(
        out.status.success(),
        "render.sh failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(pixels(&dir.join("tiled.png")) == pixels(&dir.join("whole.png")));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Without `-o` a part is named after the scene and its place, never the whole image's name;
/// `assemble` writes the format its output's extension names.
#[test]
fn parts_default_names_and_assembled_formats() {
    let dir = scratch("names");
    let scene = scenes().remove(0);
    std::fs::copy(&scene, dir.join("s.sdl")).expect("copy the scene");
    for tile in ["0/2", "1/2"] {
        let r = sdlc(
            &dir,
            &[&["render", "s.sdl", "--tile", tile], &SIZE[..]].concat(),
        );
        assert_eq!(r.status, 0, "{}", r.stderr);
    }
    let r = sdlc(
        &dir,
        &[&["render", "s.sdl", "--region", "0,0,3,4"], &SIZE[..]].concat(),
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    for name in [
        "s.tile-0-of-2.png",
        "s.tile-1-of-2.png",
        "s.region-0-0-3-4.png",
    ] {
        assert!(dir.join(name).exists(), "{name} was not written");
    }
    assert!(!dir.join("s.png").exists());
    let r = sdlc(
        &dir,
        &[
            "assemble",
            "-o",
            "s.ppm",
            "s.tile-0-of-2.png",
            "s.tile-1-of-2.png",
        ],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    let ppm = std::fs::read(dir.join("s.ppm")).expect("s.ppm");
    assert!(ppm.starts_with(b"P6"), "a binary PPM");
    let r = sdlc(
        &dir,
        &[&["render", "s.sdl", "-o", "s.png"], &SIZE[..]].concat(),
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(pixels(&dir.join("s.ppm")) == pixels(&dir.join("s.png")));
    let r = sdlc(
        &dir,
        &[
            "assemble",
            "-o",
            "s.pfm",
            "s.tile-0-of-2.png",
            "s.tile-1-of-2.png",
        ],
    );
    assert_eq!(r.status, 2, "{}", r.stderr);
    assert_two_lines_error_and_help(&r.stderr);
    let r = sdlc(
        &dir,
        &[
            &["render", "s.sdl", "--tile", "0/2", "--integrator", "depth"],
            &SIZE[..],
        ]
        .concat(),
    );
    assert_eq!(r.status, 2, "{}", r.stderr);
    assert!(r.stderr.contains("depth"), "{}", r.stderr);
    assert_two_lines_error_and_help(&r.stderr);
    let r = sdlc(
        &dir,
        &[
            &["render", "s.sdl", "--tile", "0/2", "-o", "t.bmp"],
            &SIZE[..],
        ]
        .concat(),
    );
    assert_eq!(r.status, 2, "{}", r.stderr);
    assert_two_lines_error_and_help(&r.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A usage error as the CLI words them: `error: …` on one line, `help: …` on the next, with
/// no stray indentation from a string literal's continuation lines.
fn assert_two_lines_error_and_help(stderr: &str) {
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{stderr}");
    assert!(
        lines[0].starts_with("error: ") && !lines[0].contains("  "),
        "{stderr}"
    );
    assert!(lines[1].starts_with("help: "), "{stderr}");
}
