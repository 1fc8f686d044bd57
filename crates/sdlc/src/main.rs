//! `sdlc`: the command line of the SDL toolchain.
//!
//! The commands live in the library (`lib.rs`, which the fuzz targets call in-process); this
//! file only installs the panic hook and maps the exit status.

use std::process::ExitCode;

fn main() -> ExitCode {
    install_panic_hook();
    sdlc::output::set_exits_after_run();
    ExitCode::from(sdlc::main_with(std::env::args_os().collect()))
}

/// A panic anywhere (any thread) prints one `internal error` line and exits with status 2,
/// instead of Rust's default message and status 101.
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "panic".to_string());
        let location = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        sdlc::output::eprint(&format!(
            "internal error: {message}{location}\nnote: this is a bug in sdlc, please report it\n"
        ));
        std::process::exit(2);
    }));
}
