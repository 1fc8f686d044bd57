//! `sdlc explain CODE`: print a diagnostic code's page.

use super::{FAILED, Global};
use crate::commands::report::{lookup_code, suggest_code};
use crate::output::{self, Failure};

pub fn run(args: &crate::args::ExplainArgs, g: &Global) -> Result<u8, Failure> {
    let Some(key) = &args.code else {
        output::print(&list())?;
        return Ok(0);
    };
    let Some(code) = lookup_code(key) else {
        let mut message = format!(
            "{}: no diagnostic code `{}`",
            super::level(g, sdlc_diag::Severity::Error),
            key
        );
        if let Some(s) = suggest_code(key) {
            let shown = match lookup_code(s) {
                Some(c) if c.as_str() != s => format!("`{s}` ({c})"),
                Some(c) => format!("`{s}` ({})", c.name()),
                None => format!("`{s}`"),
            };
            message.push_str(&format!("\nhelp: did you mean {shown}?"));
        }
        message.push_str("\nnote: codes look like `SDL0004`; names like `unknown-keyword`");
        output::eprintln(&message);
        return Ok(FAILED);
    };
    let page = code.info().explanation;
    if page.ends_with('\n') {
        output::print(page)?;
    } else {
        output::print(&format!("{page}\n"))?;
    }
    Ok(0)
}

/// Every code, one line each: code, default level, name and summary.
fn list() -> String {
    let width = sdlc_diag::registry::CODES
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(0);
    let mut out = String::new();
    for c in sdlc_diag::registry::CODES {
        out.push_str(&format!(
            "{}  {:<7}  {:<width$}  {}\n",
            c.code,
            c.severity.as_str(),
            c.name,
            c.summary
        ));
    }
    out
}
