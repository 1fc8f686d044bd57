//! The hostile-input corpus (`tests/hostile/`) through the built CLI: `sdlc check` on every
//! file exits with status 1 (never 2, never a signal, never a hang) and prints the codes the
//! file's expectation lines announce; the inputs of `tests/hostile/robust/` exit 0 or 1. Every
//! run is a child process under a memory limit (`ulimit -v`) and a wall-clock deadline, so a
//! reader of an endless stream fails this test instead of exhausting the machine. Devices and
//! FIFOs are made in private temporary directories; the machine's own are never touched.
//!
//! The expectation format is documented (and its parser kept) in `sdlc_tests::hostile`.

use sdlc_tests::hostile::{Expectation, hostile_dir, sdl_files};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SDLC: &str = env!("CARGO_BIN_EXE_sdlc");
/// Address-space limit of each run, in KiB (1 GiB: far above any hostile file's need).
const MEMORY_KIB: u64 = 1 << 20;
/// A guard against hangs, not a speed test: a debug build prints 100,000 diagnostics in a few
/// seconds on an idle machine, but a loaded one (four test suites on two cores) has taken
/// 40 s for `bomb-pop-5-million.sdl`; a hang takes forever.
const DEADLINE: Duration = Duration::from_secs(300);

struct Run {
    status: Option<i32>,
    stdout: String,
    stderr: String,
    secs: f64,
}

/// `sdlc check --format short FILE` under the limits. `status` is `None` when the process was
/// killed (by a signal, the memory limit or the deadline).
fn check(file: &Path) -> Run {
    run(&[
        "--color".as_ref(),
        "never".as_ref(),
        "check".as_ref(),
        "--format".as_ref(),
        "short".as_ref(),
        file.as_os_str(),
    ])
}

/// `sdlc ARGS…` in a child process under the memory limit and the deadline.
fn run(args: &[&std::ffi::OsStr]) -> Run {
    run_within(args, MEMORY_KIB, Stdio::null())
}

/// `sdlc ARGS…` with `stdin`, under a memory limit of `memory_kib` and the deadline;
/// `Stdio::piped()` feeds it an endless stream of zeros.
fn run_within(args: &[&std::ffi::OsStr], memory_kib: u64, stdin: Stdio) -> Run {
    let start = Instant::now();
    let script = format!("ulimit -v {memory_kib}; exec \"$0\" \"$@\"");
    let child = Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(SDLC)
        .args(args)
        .stdin(stdin)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => panic!("cannot run {SDLC}: {e}"),
    };
    // A piped stdin is an endless stream of zeros, written until the child stops reading.
    if let Some(mut pipe) = child.stdin.take() {
        std::thread::spawn(move || {
            let zeros = vec![0u8; 1 << 16];
            while std::io::Write::write_all(&mut pipe, &zeros).is_ok() {}
        });
    }
    // Read the pipes on threads so a chatty child never blocks on a full pipe.
    let mut out_pipe = child.stdout.take();
    let mut err_pipe = child.stderr.take();
    let out_reader = std::thread::spawn(move || {
        let mut s = String::new();
        if let Some(p) = out_pipe.as_mut() {
            let _ = std::io::Read::read_to_string(p, &mut s);
        }
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        if let Some(p) = err_pipe.as_mut() {
            let _ = std::io::Read::read_to_string(p, &mut s);
        }
        s
    });
    let status = loop {
        match child.try_wait() {
            Ok(Some(st)) => break st.code(),
            Ok(None) if start.elapsed() > DEADLINE => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(_) => break None,
        }
    };
    Run {
        status,
        stdout: out_reader.join().unwrap_or_default(),
        stderr: err_reader.join().unwrap_or_default(),
        secs: start.elapsed().as_secs_f64(),
    }
}

/// `(code, is_error)` for every `error[SDLnnnn]` / `warning[SDLnnnn]` of short output.
fn codes(stdout: &str) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    for line in stdout.lines() {
        for (tag, is_error) in [("error[", true), ("warning[", false)] {
            if let Some(at) = line.find(tag) {
                let rest = &line[at + tag.len()..];
                if let Some(end) = rest.find(']') {
                    out.push((rest[..end].to_string(), is_error));
                }
                break;
            }
        }
    }
    out
}

/// Runs `f` over `files` on two threads (the machine has two cores) and gathers failures.
fn in_parallel(files: Vec<PathBuf>, f: impl Fn(&Path) -> Option<String> + Sync) -> Vec<String> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(path) = files.get(i) else { break };
                    if let Some(msg) = f(path)
                        && let Ok(mut v) = failures.lock()
                    {
                        v.push(msg);
                    }
                }
            });
        }
    });
    let mut v = failures.into_inner().unwrap_or_default();
    v.sort();
    v
}

fn name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn tail(s: &str) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(3)..].join(" | ")
}

#[test]
fn every_hostile_file_exits_1_with_its_codes() {
    let files = sdl_files(&hostile_dir());
    assert!(files.len() >= 100, "only {} hostile files", files.len());
    let failures = in_parallel(files, |path| {
        let exp = match Expectation::of(path) {
            Ok(e) => e,
            Err(e) => return Some(e),
        };
        let run = check(path);
        let n = name(path);
        match run.status {
            Some(1) => {}
            Some(code) => {
                return Some(format!(
                    "{n}: exit status {code} (want 1): {}",
                    tail(&run.stderr)
                ));
            }
            None => {
                return Some(format!(
                    "{n}: killed after {:.1} s (signal, memory limit or deadline): {}",
                    run.secs,
                    tail(&run.stderr)
                ));
            }
        }
        // An allocation that failed under the limit surfaces as an I/O error "out of
        // memory": the input was read (or expanded) without a bound.
        if exp.cli_only && run.stdout.to_ascii_lowercase().contains("out of memory") {
            return Some(format!("{n}: ran out of memory: {}", tail(&run.stdout)));
        }
        exp.check(&codes(&run.stdout), false)
            .err()
            .map(|e| format!("{n}: {e}"))
    });
    assert!(
        failures.is_empty(),
        "{} hostile file(s) failed through the CLI:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn robust_inputs_exit_0_or_1() {
    let files = sdl_files(&hostile_dir().join("robust"));
    assert!(files.len() >= 10);
    let failures = in_parallel(files, |path| {
        let run = check(path);
        match run.status {
            Some(0 | 1) => None,
            other => Some(format!(
                "{}: status {other:?} after {:.1} s: {}",
                name(path),
                run.secs,
                tail(&run.stderr)
            )),
        }
    });
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `sdlc render FILE -o OUT --width 8 --height 8` under the same limits.
fn render(file: &Path, out: &Path) -> Run {
    run(&[
        "--color".as_ref(),
        "never".as_ref(),
        "render".as_ref(),
        file.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--width".as_ref(),
        "8".as_ref(),
        "--height".as_ref(),
        "8".as_ref(),
    ])
}

#[test]
fn robust_inputs_render_or_refuse() {
    // The back end gets the same abuse: degenerate and enormous transforms, coincident
    // objects, boxes the BVH builder chokes on. Rendering may refuse (1), never crash (2).
    let dir = std::env::temp_dir().join(format!("sdlc-hostile-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let files = sdl_files(&hostile_dir().join("robust"));
    let failures = in_parallel(files, |path| {
        let out = dir.join(format!("{}.png", name(path)));
        let run = render(path, &out);
        match run.status {
            Some(0 | 1) => None,
            other => Some(format!(
                "{}: status {other:?} after {:.1} s: {}",
                name(path),
                run.secs,
                tail(&run.stderr)
            )),
        }
    });
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn expansion_bombs_are_refused_before_expanding() {
    // Refused from the macro table's sizes, before anything is expanded: the check runs in
    // the address space of a refused input, where even a millionth of any of these bombs,
    // expanded, would not fit (a work bound, where a time bound would depend on the load).
    for bomb in [
        "bomb-double-40.sdl",
        "bomb-double-40-empty.sdl",
        "bomb-double-63-push-pop.sdl",
        "bomb-double-1000.sdl",
        "bomb-wide-10-pow-12.sdl",
        "bomb-provenance-chains.sdl",
    ] {
        let path = hostile_dir().join(bomb);
        let args: Vec<&std::ffi::OsStr> = ["--color", "never", "check", "--format", "short"]
            .iter()
            .map(std::ffi::OsStr::new)
            .chain([path.as_os_str()])
            .collect();
        let run = run_within(&args, REFUSAL_KIB, Stdio::null());
        assert_eq!(run.status, Some(1), "{bomb}: {}", tail(&run.stderr));
        assert!(
            run.stdout.contains("error[SDL1010]") || run.stdout.contains("error[SDL1009]"),
            "{bomb}: {}",
            tail(&run.stdout)
        );
    }
}

/// Address space for refusing a huge input, in KiB: the binary and its libraries fit, a
/// buffer of the 64 MiB the limit allows does not. A refusal under it shows the input was
/// judged by its size, not read.
const REFUSAL_KIB: u64 = 48 << 10;

#[test]
fn a_1_gib_input_is_refused_quickly() {
    let dir = std::env::temp_dir().join(format!("sdlc-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let path = dir.join("huge.sdl");
    // Sparse: a 1 GiB file of zeros that takes no disk space.
    let file = std::fs::File::create(&path).unwrap_or_else(|e| panic!("{e}"));
    file.set_len(1 << 30).unwrap_or_else(|e| panic!("{e}"));
    drop(file);
    let check_args = |file: &Path| -> Vec<std::ffi::OsString> {
        ["--color", "never", "check", "--format", "short"]
            .iter()
            .map(|s| s.into())
            .chain([file.as_os_str().to_owned()])
            .collect()
    };
    let named = check_args(&path);
    let named: Vec<&std::ffi::OsStr> = named.iter().map(|s| s.as_os_str()).collect();
    let stdin_args = check_args(Path::new("-"));
    let stdin_args: Vec<&std::ffi::OsStr> = stdin_args.iter().map(|s| s.as_os_str()).collect();
    let runs = [
        ("named", run_within(&named, REFUSAL_KIB, Stdio::null())),
        (
            "stdin",
            run_within(
                &stdin_args,
                REFUSAL_KIB,
                std::fs::File::open(&path)
                    .unwrap_or_else(|e| panic!("{e}"))
                    .into(),
            ),
        ),
    ];
    let _ = std::fs::remove_dir_all(&dir);
    for (how, run) in runs {
        assert_eq!(run.status, Some(1), "{how}: stderr: {}", run.stderr);
        assert!(
            run.stdout.contains("error[SDL0013]"),
            "{how}: stdout: {}",
            run.stdout
        );
        // Refused within REFUSAL_KIB of address space: judged by its size (or, from stdin,
        // by the first bytes past the limit), never held whole.
    }
}

/// Meshes and pixmaps that are FIFOs (with no writer: a reader would block forever) or
/// private copies of the endless `/dev/zero` (made with `mknod` where that is allowed) are
/// refused from their metadata, never read: SDL2007 and SDL2009, within the refusal memory.
#[test]
fn devices_and_fifos_are_not_read() {
    let dir = std::env::temp_dir().join(format!("sdlc-hostile-fifo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let made = Command::new("mkfifo")
        .arg(dir.join("fifo.3vn"))
        .arg(dir.join("fifo.bmp"))
        .status()
        .unwrap_or_else(|e| panic!("mkfifo: {e}"));
    assert!(made.success(), "mkfifo failed");
    let mut scene = String::from("mesh fifo.3vn\nmakePixmap 1 fifo.bmp\ntexture 1\nsphere\n");
    let mut want = (1, 1);
    // A character device like /dev/zero (1, 5), if this user may make one (root).
    let zero = Command::new("mknod")
        .arg(dir.join("zero.3vn"))
        .args(["c", "1", "5"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if zero {
        scene.push_str("mesh zero.3vn\n");
        want.0 += 1;
    }
    let path = dir.join("scene.sdl");
    std::fs::write(&path, scene).unwrap_or_else(|e| panic!("{e}"));
    let args: Vec<&std::ffi::OsStr> = ["--color", "never", "check", "--format", "short"]
        .iter()
        .map(std::ffi::OsStr::new)
        .chain([path.as_os_str()])
        .collect();
    let run = run_within(&args, REFUSAL_KIB, Stdio::null());
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(run.status, Some(1), "stderr: {}", run.stderr);
    let count = |code: &str| run.stdout.matches(&format!("error[{code}]")).count();
    // fifo.3vn (and zero.3vn) are SDL2007, fifo.bmp SDL2009; the sphere keeps the scene valid.
    assert_eq!((count("SDL2007"), count("SDL2009")), want, "{}", run.stdout);
}

#[test]
fn an_endless_stdin_stops_at_the_limit() {
    // A device has no size: it is read up to the limit plus one byte, then refused, and the
    // buffer never grows past that byte count. With a 32 MiB limit the run needs about
    // 32 MiB + the binary's ~16 MiB and fits in 64 MiB; a buffer that doubled to 64 MiB
    // (as `read_to_end` does) would not.
    let args: Vec<&std::ffi::OsStr> = [
        "--color",
        "never",
        "check",
        "--max-input-mib",
        "32",
        "--format",
        "short",
        "-",
    ]
    .iter()
    .map(std::ffi::OsStr::new)
    .collect();
    let run = run_within(&args, 64 << 10, Stdio::piped());
    assert_eq!(run.status, Some(1), "stderr: {}", run.stderr);
    assert!(
        run.stdout.contains("error[SDL0013]"),
        "stdout: {}",
        run.stdout
    );
}

/// `sdlc ARGS…` with `--color never` first, under the usual limits.
fn sdlc(args: &[&str]) -> Run {
    let args: Vec<&std::ffi::OsStr> = ["--color", "never"]
        .iter()
        .chain(args)
        .map(std::ffi::OsStr::new)
        .collect();
    run(&args)
}

#[test]
fn render_limits_are_flags_with_codes() {
    let dir = std::env::temp_dir().join(format!("sdlc-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let out = dir.join("out.png");
    let out = out
        .to_str()
        .unwrap_or_else(|| panic!("temp path is not UTF-8"));
    let sphere = dir.join("sphere.sdl");
    std::fs::write(&sphere, "light 3 3 3 1 1 1\nsphere\n").unwrap_or_else(|e| panic!("{e}"));
    let sphere = sphere
        .to_str()
        .unwrap_or_else(|| panic!("temp path is not UTF-8"));
    // `ok.ppm` is 2×2 pixels.
    let ppm = hostile_dir().join("pixmaps").join("ok.ppm");
    let pixmap = dir.join("pixmap.sdl");
    let scene = format!("makePixmap 1 {}\ntexture 1\nsphere\n", ppm.display());
    std::fs::write(&pixmap, scene).unwrap_or_else(|e| panic!("{e}"));
    let pixmap = pixmap
        .to_str()
        .unwrap_or_else(|| panic!("temp path is not UTF-8"));
    let size = ["--width", "10", "--height", "10"];
    // The limits of the image come from flags only, so overrunning one is a usage error
    // (status 2, naming the flags, no scene snippet: `USAGE`); a pixmap over its limit is the
    // scene's problem (status 1 and its code).
    const USAGE: &str = "usage";
    let cases: [(Vec<&str>, Option<&str>); 8] = [
        // Within every limit, including ones lowered to the image's exact size.
        (
            vec!["render", "--max-pixels", "100", sphere, "-o", out],
            None,
        ),
        (
            vec!["render", "--max-pixels", "99", sphere, "-o", out],
            Some(USAGE),
        ),
        (
            vec![
                "render",
                "--max-samples",
                "399",
                sphere,
                "-o",
                out,
                "--spp",
                "4",
            ],
            Some(USAGE),
        ),
        (
            vec![
                "render",
                "--max-samples",
                "400",
                sphere,
                "-o",
                out,
                "--spp",
                "4",
            ],
            None,
        ),
        // Adaptive sampling counts its worst case: (2² + 1)² = 25 samples a pixel.
        (
            vec![
                "render",
                "--max-samples",
                "2499",
                sphere,
                "-o",
                out,
                "--adaptive",
                "0.1",
                "--adaptive-depth",
                "2",
            ],
            Some(USAGE),
        ),
        (
            vec!["render", "--max-pixmap-side", "1", pixmap, "-o", out],
            Some("SDL5003"),
        ),
        (
            vec!["check", "--max-pixmap-pixels", "3", pixmap],
            Some("SDL5003"),
        ),
        (vec!["check", "--max-pixmap-pixels", "4", pixmap], None),
    ];
    let mut failures = Vec::new();
    for (mut args, code) in cases {
        if args.contains(&"render") {
            args.extend(size);
        }
        let _ = std::fs::remove_file(out);
        let run = sdlc(&args);
        let text = format!("{}{}", run.stdout, run.stderr);
        let ok = match code {
            None => run.status == Some(0),
            Some(USAGE) => {
                run.status == Some(2)
                    && text.contains("is above the limit")
                    && text.contains("`--width 10 --height 10")
                    && !text.contains(",-[")
                    && !Path::new(out).exists()
            }
            Some(code) => {
                run.status == Some(1)
                    && text.contains(&format!("error[{code}]"))
                    && !Path::new(out).exists()
            }
        };
        if !ok {
            failures.push(format!(
                "{args:?}: status {:?}: {}",
                run.status,
                tail(&text)
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
