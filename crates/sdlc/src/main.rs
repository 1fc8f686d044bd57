//! `sdlc`: the command line of the SDL toolchain.
//!
//! This file only parses the arguments, installs the panic hook and maps each command's
//! result to an exit status; the commands live in `commands/`, I/O helpers in `output.rs`.
//!
//! Invariants:
//! - exit status 0: no errors (warnings allowed unless `-D warnings`); 1: the input has
//!   errors; 2: sdlc itself failed (I/O, bad arguments, internal error). A panic is a bug: it
//!   prints `internal error: …` and exits with 2;
//! - stdout carries the product (diagnostics for `check`, IR for `lower`), stderr carries
//!   logs and progress; a closed stdout pipe ends the command successfully;
//! - output files are written whole or not at all.

mod args;
mod commands;
mod output;
mod tiles;

use clap::{CommandFactory, FromArgMatches};
use output::Failure;
use std::process::ExitCode;

fn main() -> ExitCode {
    install_panic_hook();
    let cli = parse_args();
    let limits = match &cli.command {
        args::Command::Check(a) => args::Limits {
            front: a.front,
            pixmap: a.pixmap,
            ..Default::default()
        },
        args::Command::Lower(a) => args::Limits {
            front: a.front,
            ..Default::default()
        },
        args::Command::Render(a) => args::Limits {
            front: a.front,
            pixmap: a.pixmap,
            image: a.image,
        },
        args::Command::Explain(_) => args::Limits::default(),
        args::Command::Editor(args::EditorCommand::Lsp(a)) => args::Limits {
            front: a.front,
            pixmap: a.pixmap,
            ..Default::default()
        },
        args::Command::Editor(_) => args::Limits::default(),
        args::Command::Assemble(a) => args::Limits {
            image: a.image,
            ..Default::default()
        },
    };
    let scene = match &cli.command {
        args::Command::Check(a) => a.scene,
        args::Command::Lower(a) => a.scene,
        args::Command::Render(a) => a.scene,
        args::Command::Editor(args::EditorCommand::Lsp(a)) => a.scene,
        args::Command::Explain(_) | args::Command::Assemble(_) | args::Command::Editor(_) => {
            Default::default()
        }
    };
    let global = commands::Global {
        color: cli.color,
        quiet: cli.quiet,
        verbose: cli.verbose,
        limits,
        scene,
    };
    let result = match &cli.command {
        args::Command::Check(a) => commands::check::run(a, &global),
        args::Command::Lower(a) => commands::lower::run(a, &global),
        args::Command::Render(a) => commands::render::run(a, &global),
        args::Command::Explain(a) => commands::explain::run(a, &global),
        args::Command::Assemble(a) => commands::assemble::run(a, &global),
        args::Command::Editor(e) => commands::editor(e, &global),
    };
    match result {
        Ok(status) => ExitCode::from(status),
        Err(Failure::BrokenPipe) => ExitCode::SUCCESS,
        Err(Failure::Message(m)) => {
            let error = commands::level(&global, sdlc_diag::Severity::Error);
            output::eprintln(&format!("{error}: {m}"));
            ExitCode::from(2)
        }
    }
}

/// Parses the command line. clap exits by itself: 0 for `--help` and `--version`, 2 for a
/// usage error, coloured as `--color` says (looked up before parsing, since the error may
/// come first).
fn parse_args() -> args::Cli {
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let mut choice = clap::ColorChoice::Auto;
    for (i, a) in argv.iter().enumerate() {
        let value = match a.to_str() {
            Some("--color") => argv.get(i + 1).and_then(|v| v.to_str()),
            Some(s) => s.strip_prefix("--color="),
            None => None,
        };
        match value {
            Some("always") => choice = clap::ColorChoice::Always,
            Some("never") => choice = clap::ColorChoice::Never,
            _ => {}
        }
    }
    let matches = args::Cli::command().color(choice).get_matches_from(argv);
    match args::Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    }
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
        output::eprint(&format!(
            "internal error: {message}{location}\nnote: this is a bug in sdlc, please report it\n"
        ));
        std::process::exit(2);
    }));
}
