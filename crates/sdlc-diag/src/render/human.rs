//! The `human` format: a rustc-like header and an ariadne snippet.
//!
//! ariadne draws the snippet; sdlc writes the header (`error[SDL0004]: message`, which
//! ariadne cannot spell) and the `note:` / `help:` lines itself. ariadne's pitfalls handled
//! here: it counts characters unless told to index bytes (our spans are bytes, so byte
//! indexing is mandatory), colour is decided by the caller, ASCII glyphs are used without
//! colour so snapshots are stable, trailing spaces are trimmed, and each file's `Source` is
//! built once (building one is linear in the file).

use super::{describe_location, fix_help, is_bidi_control, printable};
use crate::model::{Diagnostic, Severity};
use ariadne::{CharSet, Color, Config, IndexType, Label, Report, ReportKind, Source};
use sdlc_span::{FileId, SourceMap, Span};
use std::fmt;
use std::ops::Range;

/// Lines longer than this (in bytes) are not quoted: a scene squeezed onto one line with many
/// errors would otherwise print the whole line once per diagnostic.
const MAX_SNIPPET_LINE: usize = 1000;

const RESET: &str = "\x1b[0m";
const BOLD: &str = "\x1b[1m";

/// Renders diagnostics one by one, keeping the ariadne sources between them.
pub(crate) struct Human<'a> {
    sources: &'a SourceMap,
    color: bool,
    cache: SourceCache<'a>,
}

impl<'a> Human<'a> {
    pub(crate) fn new(sources: &'a SourceMap, color: bool) -> Self {
        Human {
            sources,
            color,
            cache: SourceCache {
                sources,
                built: Vec::new(),
            },
        }
    }

    /// One diagnostic, every line ending in `\n`, no trailing whitespace on any line.
    pub(crate) fn render(&mut self, d: &Diagnostic) -> String {
        let mut out = self.header(d);
        out.push('\n');

        let mut extra: Vec<(&str, String)> = Vec::new();
        for n in &d.notes {
            extra.push(("note", n.clone()));
        }
        let primary = d.primary_span();
        for step in &d.expansion {
            extra.push((
                "note",
                format!(
                    "in this expansion of `{}` (used at {})",
                    step.name,
                    describe_location(self.sources, step.use_span, primary)
                ),
            ));
        }
        for h in &d.help {
            extra.push(("help", h.clone()));
        }
        for f in &d.fixes {
            // A fix whose replacement a help line already quotes (`did you mean `cube`?`)
            // would only repeat it.
            let quoted = format!("`{}`", f.replacement);
            if !f.replacement.is_empty() && d.help.iter().any(|h| h.contains(&quoted)) {
                continue;
            }
            extra.push(("help", fix_help(f)));
        }

        match self.snippet(d) {
            Some(body) => {
                // ariadne ends the snippet with a closing line (`---'`); the notes go inside
                // the box, just above it, indented like ariadne's own notes.
                let mut lines: Vec<&str> = body.lines().collect();
                let closing = lines.pop().unwrap_or("");
                let hbar = if self.color { '─' } else { '-' };
                let width = closing.chars().filter(|&c| c == hbar).count();
                for l in &lines {
                    out.push_str(l.trim_end());
                    out.push('\n');
                }
                if !extra.is_empty() {
                    let margin = self.paint_margin(if self.color { "│" } else { "|" });
                    let pad = " ".repeat(width);
                    out.push_str(&format!("{pad}{margin}\n"));
                    for (kind, text) in &extra {
                        let mut text_lines = text.lines().map(printable);
                        let first = text_lines.next().unwrap_or_default();
                        let line = format!("{pad}{margin} {}: {first}", self.paint_kind(kind));
                        out.push_str(line.trim_end());
                        out.push('\n');
                        for cont in text_lines {
                            let line = format!("{pad}{margin} {:w$}{cont}", "", w = kind.len() + 2);
                            out.push_str(line.trim_end());
                            out.push('\n');
                        }
                    }
                }
                out.push_str(closing.trim_end());
                out.push('\n');
            }
            None => {
                // No snippet (the file is not in the source map, or the line is too long to
                // show): the location as rustc's `-->` line, then its `= note:` form.
                let primary = d.primary_span();
                if let Some(file) = self.sources.get(primary.file) {
                    let span = super::clamp(self.sources, primary);
                    let lc = file.line_col(span.start);
                    out.push_str(&format!(
                        "  {} {}:{}:{}\n",
                        self.paint_margin("-->"),
                        printable(file.name()),
                        lc.line,
                        lc.column
                    ));
                    let line = file.line_range(file.line_index(span.start));
                    if line.len() > MAX_SNIPPET_LINE {
                        extra.insert(
                            0,
                            (
                                "note",
                                format!(
                                    "line {} is not shown: it is {} bytes long",
                                    lc.line,
                                    line.len()
                                ),
                            ),
                        );
                    }
                }
                for (kind, text) in &extra {
                    let line = format!("  = {}: {}", self.paint_kind(kind), printable(text));
                    out.push_str(line.trim_end());
                    out.push('\n');
                }
            }
        }
        out
    }

    fn header(&self, d: &Diagnostic) -> String {
        let kind = format!("{}[{}]", d.severity.as_str(), d.code.as_str());
        let message = printable(&d.message);
        if self.color {
            let c = match d.severity {
                Severity::Error => "\x1b[1;31m",
                Severity::Warning => "\x1b[1;33m",
            };
            format!("{c}{kind}{RESET}{BOLD}: {message}{RESET}")
        } else {
            format!("{kind}: {message}").trim_end().to_string()
        }
    }

    fn paint_kind(&self, kind: &str) -> String {
        if self.color {
            format!("{BOLD}{kind}{RESET}")
        } else {
            kind.to_string()
        }
    }

    fn paint_margin(&self, s: &str) -> String {
        if self.color {
            format!("\x1b[38;5;246m{s}{RESET}")
        } else {
            s.to_string()
        }
    }

    /// The ariadne snippet without its header line, or `None` when no label can be shown.
    fn snippet(&mut self, d: &Diagnostic) -> Option<String> {
        // ariadne starts a new box whenever a label ends on an earlier line than the one
        // before it, so labels go in order of their ends, the primary label's file first.
        let primary_file = d.primary_span().file;
        let mut ordered: Vec<&crate::model::Label> = d.labels.iter().collect();
        ordered.sort_by_key(|l| {
            (
                l.span.file != primary_file,
                l.span.file,
                l.span.end,
                l.span.start,
            )
        });

        let mut labels = Vec::new();
        let mut anchor = None;
        let mut first = None;
        for l in ordered {
            let Some(range) = self.cache.clamp(l.span) else {
                continue;
            };
            if l.primary {
                anchor = Some((l.span.file, range.clone()));
            }
            first.get_or_insert((l.span.file, range.clone()));
            // ariadne draws neither underline nor arrow for a label without a message, so an
            // empty one is given an empty message (the arrow's trailing spaces are trimmed).
            let mut label = Label::new((l.span.file, range)).with_message(printable(&l.message));
            if self.color {
                label = label.with_color(match (l.primary, d.severity) {
                    (false, _) => Color::Blue,
                    (true, Severity::Error) => Color::Red,
                    (true, Severity::Warning) => Color::Yellow,
                });
            }
            labels.push(label);
        }
        // A snippet without its primary label would point at the wrong place: without it
        // (too long a line, unknown file), the caller shows the location line instead.
        if anchor.is_none() && d.labels.iter().any(|l| l.primary) {
            return None;
        }
        let anchor = anchor.or(first)?;

        let kind = match d.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
        };
        let config = Config::default()
            .with_index_type(IndexType::Byte)
            .with_color(self.color)
            .with_char_set(if self.color {
                CharSet::Unicode
            } else {
                CharSet::Ascii
            });
        let report = Report::build(kind, anchor)
            .with_config(config)
            .with_labels(labels)
            .finish();
        let mut buf = Vec::new();
        report.write(&mut self.cache, &mut buf).ok()?;
        let text = String::from_utf8_lossy(&buf);
        // Drop ariadne's own header line (`Error:`); ours replaces it.
        let body = text.split_once('\n').map(|(_, rest)| rest)?;
        if body.trim().is_empty() {
            return None;
        }
        Some(body.to_string())
    }
}

/// ariadne's view of the files: each [`Source`] is built on first use and kept.
struct SourceCache<'a> {
    sources: &'a SourceMap,
    built: Vec<Option<Source<String>>>,
}

impl SourceCache<'_> {
    fn source(&mut self, id: FileId) -> Option<&Source<String>> {
        let file = self.sources.get(id)?;
        let i = id.0 as usize;
        if self.built.len() <= i {
            self.built.resize_with(i + 1, || None);
        }
        let slot = self.built.get_mut(i)?;
        if slot.is_none() {
            *slot = Some(Source::from(ariadne_text(&file.display_text())));
        }
        slot.as_ref()
    }

    /// `span` as a byte range that ariadne can slice: inside the file and on character
    /// boundaries ([`super::clamp`]). `None` for an unknown file.
    fn clamp(&mut self, span: Span) -> Option<Range<usize>> {
        let span = super::clamp(self.sources, span);
        let file = self.sources.get(span.file)?;
        let line_len = |offset: u32| file.line_range(file.line_index(offset)).len();
        if line_len(span.start) > MAX_SNIPPET_LINE
            || line_len(span.end.saturating_sub(1).max(span.start)) > MAX_SNIPPET_LINE
        {
            return None;
        }
        let text = self.source(span.file)?.text();
        let mut range = span.range();
        // ariadne mislays a zero-width span that ends a group of labels (it draws it on the
        // previous line), so it is widened to the character after it, which always exists
        // because of the space `ariadne_text` appends.
        if range.is_empty() {
            let width = text
                .get(range.start..)
                .and_then(|t| t.chars().next())
                .map_or(0, char::len_utf8);
            range.end += width;
        }
        // `clamp` already guarantees this (the display text keeps the file's character
        // boundaries); checked again because a wrong slice inside ariadne would panic.
        (text.is_char_boundary(range.start) && text.is_char_boundary(range.end)).then_some(range)
    }
}

impl ariadne::Cache<FileId> for SourceCache<'_> {
    type Storage = String;

    fn fetch(&mut self, id: &FileId) -> Result<&Source<String>, impl fmt::Debug> {
        self.source(*id).ok_or("file not in the source map")
    }

    fn display<'b>(&self, id: &'b FileId) -> Option<impl fmt::Display + 'b> {
        Some(
            self.sources
                .get(*id)
                .map_or("<unknown>".into(), |f| printable(f.name()))
                .into_owned(),
        )
    }
}

/// The display text with the characters ariadne treats as line breaks but SDL does not
/// (vertical tab, form feed, a lone CR, NEL, U+2028, U+2029) replaced by characters of the
/// same UTF-8 length, so ariadne's line numbers and byte offsets agree with [`sdlc_span`]'s.
/// Other control characters (an ESC could recolour or clear the terminal) become `?`, C1
/// controls `·`, and bidirectional overrides and a BOM U+FFFD or a space, again keeping every
/// character's byte length and position.
///
/// A space is appended: after a final line break ariadne has no line, while the end of such a
/// file is line `n + 1`, column 1, for sdlc (and a zero-width span there is common: "the file
/// ends here"); it also gives a zero-width span at the end a character to point at. Output
/// lines are trimmed, so the space never shows.
fn ariadne_text(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 1);
    let mut rest = text;
    // Printable ASCII, tabs and line feeds (nearly every byte of a scene) are copied in runs.
    let plain = |b: &u8| matches!(b, b' '..=b'~' | b'\t' | b'\n');
    while let Some(i) = rest.bytes().position(|b| !plain(&b)) {
        out.push_str(&rest[..i]);
        rest = &rest[i..];
        let mut chars = rest.chars();
        let Some(c) = chars.next() else { break };
        rest = chars.as_str();
        match c {
            '\r' if rest.starts_with('\n') => out.push(c),
            '\x0B' | '\x0C' | '\r' => out.push(' '),
            c if c.is_ascii_control() => out.push('?'),
            '\u{80}'..='\u{9F}' => out.push('\u{B7}'), // 2 bytes -> `·`, 2 bytes
            '\u{FEFF}' => out.push('\u{2007}'),        // 3 bytes -> figure space, 3 bytes
            '\u{2028}' | '\u{2029}' => out.push('\u{FFFD}'), // 3 bytes each
            c if is_bidi_control(c) && c.len_utf8() == 3 => out.push('\u{FFFD}'),
            c if is_bidi_control(c) => out.push('\u{B7}'), // U+061C: 2 bytes
            c => out.push(c),
        }
    }
    out.push_str(rest);
    out.push(' ');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`ariadne_text`] one character at a time, without the fast path for plain runs.
    fn reference(text: &str) -> String {
        let mut out = String::new();
        let mut chars = text.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '\t' | '\n' => out.push(c),
                '\r' if chars.peek() == Some(&'\n') => out.push(c),
                '\x0B' | '\x0C' | '\r' => out.push(' '),
                c if c.is_ascii_control() => out.push('?'),
                '\u{80}'..='\u{9F}' => out.push('\u{B7}'),
                '\u{FEFF}' => out.push('\u{2007}'),
                '\u{2028}' | '\u{2029}' => out.push('\u{FFFD}'),
                c if is_bidi_control(c) && c.len_utf8() == 3 => out.push('\u{FFFD}'),
                c if is_bidi_control(c) => out.push('\u{B7}'),
                c => out.push(c),
            }
        }
        out.push(' ');
        out
    }

    #[test]
    fn ariadne_text_keeps_lengths_and_matches_the_slow_path() {
        let alphabet: Vec<char> =
            "a \t\n\r\x0B\x0C\x1B\x7F\u{85}\u{FEFF}\u{2028}\u{202E}\u{061C}é–\u{1F600}"
                .chars()
                .collect();
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..5_000 {
            let mut text = String::new();
            for _ in 0..(state % 12) {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                text.push(alphabet[(state % alphabet.len() as u64) as usize]);
            }
            state = state.wrapping_add(1);
            let out = ariadne_text(&text);
            assert_eq!(out, reference(&text), "{text:?}");
            assert_eq!(out.len(), text.len() + 1, "{text:?}");
        }
    }
}
