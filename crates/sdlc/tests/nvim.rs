//! Neovim (Debian's `neovim`, 0.7+) as the real client of `sdlc lsp`: headless, it opens a
//! broken scene, starts the server with `vim.lsp.start_client`, attaches it with
//! `vim.lsp.buf_attach_client`, and the diagnostics it shows must be `sdlc check`'s. Skipped
//! only when `nvim` is missing and `CI` is not set (`.ci/run` installs it).

use std::path::Path;
use std::process::Command;

#[test]
fn neovim_shows_the_diagnostics_of_sdlc_check() {
    let have_nvim = Command::new("nvim")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !have_nvim {
        assert!(
            std::env::var("CI").is_err(),
            "CI is set but `nvim` is not installed (.ci/run installs Debian's neovim)"
        );
        eprintln!("skipped: nvim is not installed");
        return;
    }
    let editor = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/editor");
    let dir = std::env::temp_dir().join(format!("sdlc-nvim-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    std::fs::copy(editor.join("broken.sdl"), dir.join("broken.sdl")).expect("copy scene");
    let out = dir.join("diagnostics.txt");
    let mut cmd = Command::new("nvim");
    cmd.args(["--headless", "--clean", "-i", "NONE", "-n", "-c"])
        .arg(format!(
            "luafile {}",
            editor.join("nvim_diagnostics.lua").display()
        ))
        .current_dir(&dir)
        .env("SDLC", env!("CARGO_BIN_EXE_sdlc"))
        .env("SCENE", dir.join("broken.sdl"))
        .env("OUT", &out);
    // Everything Neovim writes (logs, state) stays in the scratch directory.
    for var in [
        "HOME",
        "XDG_CONFIG_HOME",
        "XDG_DATA_HOME",
        "XDG_STATE_HOME",
        "XDG_CACHE_HOME",
    ] {
        cmd.env(var, dir.join("home"));
    }
    let status = cmd.output().expect("run nvim");
    assert!(status.status.success(), "nvim failed: {status:?}");
    let shown = std::fs::read_to_string(&out).expect("nvim wrote the diagnostics");
    let mut shown: Vec<(String, u64, u64, u64, String)> = shown
        .lines()
        .map(|l| {
            let mut p = l.splitn(5, '|');
            let mut next = || p.next().unwrap_or("").to_string();
            let (code, sev, line, col, msg) = (next(), next(), next(), next(), next());
            (
                code,
                sev.parse().unwrap_or(0),
                line.parse().unwrap_or(0),
                col.parse().unwrap_or(0),
                msg,
            )
        })
        .collect();
    shown.sort();

    let check = Command::new(env!("CARGO_BIN_EXE_sdlc"))
        .args(["check", "--format", "json", "broken.sdl"])
        .current_dir(&dir)
        .output()
        .expect("run sdlc check");
    let mut expected: Vec<(String, u64, u64, u64, String)> = String::from_utf8_lossy(&check.stdout)
        .lines()
        .map(|l| {
            let d: serde_json::Value = serde_json::from_str(l).expect("json");
            let span = d["spans"]
                .as_array()
                .and_then(|s| s.iter().find(|s| s["is_primary"] == true))
                .cloned()
                .unwrap_or_default();
            let sev = if d["level"] == "error" { 1 } else { 2 };
            (
                d["code"]["code"].as_str().unwrap_or("").to_string(),
                sev,
                span["line_start"].as_u64().unwrap_or(1) - 1,
                // broken.sdl is ASCII before every diagnostic on its line: bytes = characters.
                span["column_start"].as_u64().unwrap_or(1) - 1,
                d["message"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect();
    expected.sort();
    assert!(expected.len() >= 5, "{expected:?}");
    assert_eq!(shown, expected);
    let _ = std::fs::remove_dir_all(&dir);
}
