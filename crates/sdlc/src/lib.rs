//! The command line of the SDL toolchain as a library: the `sdlc` binary (`main.rs`) is
//! [`main_with`] plus a panic hook, and the fuzz targets `cli_args` and `assemble`
//! (`sdlc_tests::fuzz`) call [`parse`], [`run`] and [`tiles`] in-process.
//!
//! Invariants:
//! - exit status 0: no errors (warnings allowed unless `-D warnings`); 1: the input has
//!   errors; 2: sdlc itself failed (I/O, bad arguments, internal error). A panic is a bug: the
//!   binary prints `internal error: …` and exits with 2;
//! - stdout carries the product (diagnostics for `check`, IR for `lower`), stderr carries
//!   logs and progress; a closed stdout pipe ends the command successfully;
//! - output files are written whole or not at all.

pub mod args;
pub mod commands;
pub mod output;
pub mod tiles;

use clap::{CommandFactory, FromArgMatches};
use output::Failure;
use std::ffi::OsString;

/// Parses the command line and runs it: the exit status, after clap has printed help,
/// the version or a usage error (0 for `--help` and `--version`, 2 for a usage error).
pub fn main_with(argv: Vec<OsString>) -> u8 {
    match parse(argv) {
        Ok(cli) => run(&cli),
        Err(e) => {
            let _ = e.print();
            u8::try_from(e.exit_code()).unwrap_or(commands::FAILED)
        }
    }
}

/// Parses the command line, coloured as `--color` says (looked up before parsing, since the
/// error may come first). `Err` is clap's help, version or usage error, not yet printed.
pub fn parse(argv: Vec<OsString>) -> Result<args::Cli, clap::Error> {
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
    let matches = args::Cli::command()
        .color(choice)
        .try_get_matches_from(argv)?;
    args::Cli::from_arg_matches(&matches)
}

/// Runs a parsed command line: its exit status.
pub fn run(cli: &args::Cli) -> u8 {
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
        Ok(status) => status,
        Err(Failure::BrokenPipe) => 0,
        Err(Failure::Message(m)) => {
            let error = commands::level(&global, sdlc_diag::Severity::Error);
            output::eprintln(&format!("{error}: {m}"));
            commands::FAILED
        }
    }
}
