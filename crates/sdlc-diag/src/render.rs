//! Renderers: `human` (ariadne, byte offsets), `short` (one line each) and `json` (JSON Lines
//! in the shape of rustc's JSON diagnostics).
//!
//! All three never panic, whatever the spans: a span that runs past its file, starts inside a
//! UTF-8 sequence or names a file the [`SourceMap`] does not hold is clamped (or, for an
//! unknown file, shown without a snippet). Output is deterministic; with colour off the
//! drawing glyphs are ASCII (stable snapshots). What reaches a terminal (`human`, `short`) has
//! control characters and bidirectional overrides neutralised, in quoted source and messages
//! alike, so a scene file cannot drive the terminal.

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

/// One diagnostic as `file:line:col: error[SDL0003]: message` (no trailing newline), followed
/// by the secondary labels that say something, as ` (line:col: label; …)`, so the line keeps
/// the context a snippet would show (the statement left incomplete, the first definition).
pub fn short(d: &Diagnostic, sources: &SourceMap) -> String {
    let primary = d.primary_span();
    let span = clamp(sources, primary);
    let (name, lc) = locate(sources, span.file, span.start);
    let name = printable(name);
    let mut line = format!(
        "{name}:{}:{}: {}[{}]: {}",
        lc.line,
        lc.column,
        d.severity.as_str(),
        d.code.as_str(),
        printable(&d.message)
    );
    let context: Vec<String> = d
        .labels
        .iter()
        .filter(|l| !l.primary && !l.message.is_empty())
        .map(|l| {
            let at = describe_location(sources, clamp(sources, l.span), span);
            format!("{at}: {}", printable(&l.message))
        })
        .collect();
    if !context.is_empty() {
        line.push_str(&format!(" ({})", context.join("; ")));
    }
    line
}

/// The file name and 1-based line and column of byte `offset` (clamped to the file); an
/// unknown file gives `<unknown>` at 1:1.
pub fn locate(sources: &SourceMap, file: sdlc_span::FileId, offset: u32) -> (&str, LineCol) {
    match sources.get(file) {
        Some(f) => (f.name(), f.line_col(offset)),
        None => ("<unknown>", LineCol { line: 1, column: 1 }),
    }
}

/// `span` limited to its file and widened to character boundaries (a start inside a UTF-8
/// sequence moves back to its first byte, an end inside one moves past its last byte). Spans
/// in files the map does not hold are returned unchanged (apart from `end >= start`).
pub fn clamp(sources: &SourceMap, span: Span) -> Span {
    let Some(file) = sources.get(span.file) else {
        return Span {
            end: span.end.max(span.start),
            ..span
        };
    };
    let bytes = file.bytes();
    let len = bytes.len();
    let start = char_floor(bytes, (span.start as usize).min(len));
    let mut end = (span.end as usize).clamp(start, len);
    let floor = char_floor(bytes, end);
    if floor != end {
        end = floor + utf8_width(bytes.get(floor).copied().unwrap_or(0));
    }
    Span::from_range(span.file, start..end.min(len))
}

/// Width of the UTF-8 sequence a lead byte announces (1 for anything else).
fn utf8_width(lead: u8) -> usize {
    match lead {
        0xC2..=0xDF => 2,
        0xE0..=0xEF => 3,
        0xF0..=0xF4 => 4,
        _ => 1,
    }
}

/// The start of the valid UTF-8 sequence holding byte `p`, or `p` if it starts one (or is
/// part of no valid sequence: invalid bytes count as characters of their own).
fn char_floor(bytes: &[u8], p: usize) -> usize {
    if !bytes.get(p).is_some_and(|b| (0x80..=0xBF).contains(b)) {
        return p;
    }
    for back in 1..=3 {
        let Some(lead) = p.checked_sub(back) else {
            break;
        };
        let Some(&b) = bytes.get(lead) else {
            break;
        };
        let width = utf8_width(b);
        if width > back {
            let valid = bytes
                .get(lead..lead + width)
                .is_some_and(|seq| std::str::from_utf8(seq).is_ok());
            return if valid { lead } else { p };
        }
        if !(0x80..=0xBF).contains(&b) {
            break;
        }
    }
    p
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

/// Text for a terminal (`human`, `short`): one line (line breaks become spaces), with control
/// characters and bidirectional overrides written as `\u{1b}`, so a message quoting the
/// source cannot move the cursor, recolour the terminal or reorder the text around it.
pub(crate) fn printable(s: &str) -> std::borrow::Cow<'_, str> {
    if !s.chars().any(|c| c.is_control() || is_bidi_control(c)) {
        return std::borrow::Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' | '\r' => out.push(' '),
            '\t' => out.push('\t'),
            c if c.is_control() || is_bidi_control(c) => {
                out.push_str(&format!("\\u{{{:x}}}", c as u32));
            }
            c => out.push(c),
        }
    }
    std::borrow::Cow::Owned(out)
}

/// The explicit bidirectional formatting characters ("trojan source").
pub(crate) fn is_bidi_control(c: char) -> bool {
    matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{200E}' | '\u{200F}' | '\u{061C}')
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
    // A replacement is shown on one line, with line breaks and tabs escaped.
    let escaped = fix
        .replacement
        .replace('\\', "\\\\")
        .replace('\n', "\\n")
        .replace('\r', "\\r")
        .replace('\t', "\\t");
    let shown = format!("`{escaped}`");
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
