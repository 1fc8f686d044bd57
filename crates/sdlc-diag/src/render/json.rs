//! The `json` format: one object per line in the shape of rustc's JSON diagnostics
//! (`--error-format=json`), so existing tooling can read it.
//!
//! Differences from rustc, by design: a fix is an extra (non-primary) span of the diagnostic
//! itself carrying `suggested_replacement`, rather than a span of a `help` child; spans carry
//! no `text` array; the expansion chain is attached to the primary span only.

use super::{fix_help, one_line};
use crate::model::{Applicability, Diagnostic, ExpansionStep};
use sdlc_span::{SourceMap, Span};
use serde_json::{Value, json};

/// Expansion chains are bounded by the expander's depth limit; this cap keeps the nesting of
/// the JSON (and serde_json's recursion while writing it) bounded even if one is not.
const MAX_EXPANSION_DEPTH: usize = 64;

/// One diagnostic as a single line of JSON (no trailing newline).
pub(crate) fn line(d: &Diagnostic, sources: &SourceMap, rendered: &str) -> String {
    let mut spans = Vec::new();
    // Primary first, then the secondary labels in their order.
    for l in d.labels.iter().filter(|l| l.primary) {
        let exp = expansion(sources, &d.expansion);
        spans.push(span(sources, l.span, true, Some(&l.message), None, exp));
    }
    for l in d.labels.iter().filter(|l| !l.primary) {
        spans.push(span(
            sources,
            l.span,
            false,
            Some(&l.message),
            None,
            Value::Null,
        ));
    }
    for f in &d.fixes {
        let label = fix_help(f);
        spans.push(span(
            sources,
            f.span,
            false,
            Some(&label),
            Some((&f.replacement, f.applicability)),
            Value::Null,
        ));
    }

    let mut children = Vec::new();
    for n in &d.notes {
        children.push(child("note", n));
    }
    for h in &d.help {
        children.push(child("help", h));
    }

    let value = json!({
        "$message_type": "diagnostic",
        "message": one_line(&d.message),
        "code": {
            "code": d.code.as_str(),
            "explanation": d.code.info().explanation,
        },
        "level": d.severity.as_str(),
        "spans": spans,
        "children": children,
        "rendered": rendered,
    });
    value.to_string()
}

fn child(level: &str, message: &str) -> Value {
    json!({
        "message": message,
        "code": null,
        "level": level,
        "spans": [],
        "children": [],
        "rendered": null,
    })
}

/// rustc's span object. Offsets are clamped to the file; lines and columns are 1-based and
/// `column_end` is exclusive, as in rustc.
fn span(
    sources: &SourceMap,
    s: Span,
    is_primary: bool,
    label: Option<&str>,
    suggestion: Option<(&str, Applicability)>,
    expansion: Value,
) -> Value {
    let (name, start, end, lc_start, lc_end) = match sources.get(s.file) {
        Some(f) => {
            let len = u32::try_from(f.len()).unwrap_or(u32::MAX);
            let start = s.start.min(len);
            let end = s.end.clamp(start, len);
            (f.name(), start, end, f.line_col(start), f.line_col(end))
        }
        None => {
            let one = sdlc_span::LineCol { line: 1, column: 1 };
            ("<unknown>", s.start, s.end.max(s.start), one, one)
        }
    };
    let label = label
        .filter(|l| !l.is_empty())
        .map(|l| one_line(l).into_owned());
    json!({
        "file_name": name,
        "byte_start": start,
        "byte_end": end,
        "line_start": lc_start.line,
        "line_end": lc_end.line,
        "column_start": lc_start.column,
        "column_end": lc_end.column,
        "is_primary": is_primary,
        "label": label,
        "suggested_replacement": suggestion.map(|(r, _)| r),
        "suggestion_applicability": suggestion.map(|(_, a)| match a {
            Applicability::MachineApplicable => "MachineApplicable",
            Applicability::MaybeIncorrect => "MaybeIncorrect",
        }),
        "expansion": expansion,
    })
}

/// rustc's nested `expansion` object for a chain given innermost first: the innermost step
/// is the outer object, and the span of each `use` carries the next step out.
fn expansion(sources: &SourceMap, chain: &[ExpansionStep]) -> Value {
    let kept = chain.get(..MAX_EXPANSION_DEPTH).unwrap_or(chain);
    let mut acc = Value::Null;
    // Built from the outermost step inwards, so no recursion is needed.
    for step in kept.iter().rev() {
        acc = json!({
            "span": span(sources, step.use_span, false, None, None, acc),
            "macro_decl_name": step.name,
            "def_site_span": span(sources, step.def_span, false, None, None, Value::Null),
        });
    }
    acc
}
