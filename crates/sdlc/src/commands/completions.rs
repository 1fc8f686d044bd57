//! `sdlc completions bash|zsh|fish` (clap_complete) and `sdlc man` (clap_mangen): both are
//! generated from the one clap definition in `args.rs`, so they never go stale.

use crate::args::{Cli, CompletionsArgs, ShellArg};
use crate::output::{self, Failure};
use clap::CommandFactory;

pub fn completions(args: &CompletionsArgs) -> Result<u8, Failure> {
    let shell = match args.shell {
        ShellArg::Bash => clap_complete::Shell::Bash,
        ShellArg::Zsh => clap_complete::Shell::Zsh,
        ShellArg::Fish => clap_complete::Shell::Fish,
    };
    let mut out = Vec::new();
    clap_complete::generate(shell, &mut Cli::command(), "sdlc", &mut out);
    output::print_bytes(&out)?;
    Ok(0)
}

pub fn man() -> Result<u8, Failure> {
    let mut out = Vec::new();
    clap_mangen::Man::new(Cli::command())
        .render(&mut out)
        .map_err(|e| Failure::Message(format!("cannot render the man page: {e}")))?;
    output::print_bytes(&out)?;
    Ok(0)
}
