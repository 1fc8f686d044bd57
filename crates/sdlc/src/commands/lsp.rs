//! `sdlc lsp [--dialect D] [--allow-missing] [limits]`: the language server (`sdlc_lsp`) on
//! stdin and stdout, checking documents as `sdlc check` would with the same flags (the
//! client's `initializationOptions` `dialect` and `allowMissing` override them).

use super::Global;
use crate::output::Failure;

pub fn run(g: &Global) -> Result<u8, Failure> {
    let config = sdlc_lsp::Config {
        options: super::driver_options(g),
    };
    let code = sdlc_lsp::run_stdio(config);
    Ok(u8::try_from(code).unwrap_or(1))
}
