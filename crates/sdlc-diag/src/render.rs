//! Renderers: `human` (ariadne, byte offsets), `short` (one line each) and `json` (JSON Lines
//! in the shape of rustc's JSON diagnostics).
//!
//! All three never panic, whatever the spans: a span that runs past its file, starts inside a
//! UTF-8 sequence or names a file the [`SourceMap`] does not hold is clamped (or, for an
//! unknown file, shown without a snippet). Output is deterministic and, with colour off, pure
//! ASCII apart from the quoted source text.

mod human;
mod json;

use crate::model::Diagnostic;
use sdlc_span::{LineCol, SourceMap, Span};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Human,
    Short,
    Json,
}

#[derive(Clone, Copy, Debug)]
pub struct Config {
    pub format: Format,
    pub color: bool,
}

/// Renders `diags` (in the order given) to text. Never panics, whatever the spans.
///
/// `human` separates diagnostics by a blank line; `short` and `json` give one line each. The
/// result ends with a newline unless `diags` is empty.
pub fn render(diags: &[Diagnostic], sources: &SourceMap, config: &Config) -> String {
    let mut out = String::new();
    match config.format {
        Format::Human => {
            let mut human = human::Human::new(sources, config.color);
            for d in diags {
                out.push_str(&human.render(d));
                out.push('\n');
            }
        }
        Format::Short => {
            for d in diags {
                out.push_str(&short(d, sources));
                out.push('\n');
            }
        }
        Format::Json => {
            // `rendered` is the colourless human rendering, as rustc's is with colour off.
            let mut human = human::Human::new(sources, false);
            for d in diags {
                let rendered = human.render(d);
                out.push_str(&json::line(d, sources, &rendered));
                out.push('\n');
            }
        }
    }
    out
}

/// One diagnostic as `file:line:col: error[SDL0003]: message` (no trailing newline).
pub fn short(d: &Diagnostic, sources: &SourceMap) -> String {
    let span = d.primary_span();
    let (name, lc) = locate(sources, span.file, span.start);
    format!(
        "{name}:{}:{}: {}[{}]: {}",
        lc.line,
        lc.column,
        d.severity.as_str(),
        d.code.as_str(),
        one_line(&d.message)
    )
}

/// The file name and 1-based line and column of byte `offset` (clamped to the file); an
/// unknown file gives `<unknown>` at 1:1.
pub fn locate(sources: &SourceMap, file: sdlc_span::FileId, offset: u32) -> (&str, LineCol) {
    match sources.get(file) {
        Some(f) => (f.name(), f.line_col(offset)),
        None => ("<unknown>", LineCol { line: 1, column: 1 }),
    }
}

/// `line:col` of a span's start, prefixed by the file name when it is not `home`'s file.
pub(crate) fn describe_location(sources: &SourceMap, span: Span, home: Span) -> String {
    let (name, lc) = locate(sources, span.file, span.start);
    if span.file == home.file {
        format!("{}:{}", lc.line, lc.column)
    } else {
        format!("{name}:{}:{}", lc.line, lc.column)
    }
}

/// Messages are one line by contract; a stray newline would break `short` and the header.
pub(crate) fn one_line(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains(['\n', '\r']) {
        std::borrow::Cow::Owned(s.replace("\r\n", " ").replace(['\n', '\r'], " "))
    } else {
        std::borrow::Cow::Borrowed(s)
    }
}

/// The text shown as `help:` for a fix.
pub(crate) fn fix_help(fix: &crate::model::Fix) -> String {
    let shown = format!("`{}`", fix.replacement);
    if fix.message.is_empty() {
        if fix.replacement.is_empty() {
            "remove this".to_string()
        } else {
            format!("replace with {shown}")
        }
    } else if fix.replacement.is_empty() || fix.message.contains(&shown) {
        fix.message.clone()
    } else {
        format!("{}: {shown}", fix.message)
    }
}

#[cfg(test)]
mod tests;
