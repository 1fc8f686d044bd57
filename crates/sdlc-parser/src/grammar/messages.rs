//! The wording shared by the grammar's diagnostics, and the checks of whole numbers and macro
//! names.

use super::{MAX_PARAMETER_COUNT, State, clip};
use crate::ast::Name;
use crate::keywords::{ArgKind, Keyword};
use crate::tokens::{Kind, Tok};
use sdlc_diag::{Diagnostic, registry};
use sdlc_span::Span;

/// What a signature asks for, in words: "`translate` takes 3 numbers".
pub(crate) fn signature_text(kw: Keyword) -> String {
    let info = kw.info();
    let name = info.name;
    let args = info.args;
    if args.iter().all(|a| matches!(a, ArgKind::F)) {
        return match args.len() {
            0 => format!("`{name}` takes no arguments"),
            1 => format!("`{name}` takes 1 number"),
            n => format!("`{name}` takes {n} numbers"),
        };
    }
    let parts: Vec<&str> = args
        .iter()
        .map(|a| match a {
            ArgKind::F => "a number",
            ArgKind::N => "a whole number",
            ArgKind::W if matches!(kw, Keyword::Def | Keyword::Use) => "a macro name",
            ArgKind::W => "a file name",
            ArgKind::CountedF => "a count, then that many numbers",
        })
        .collect();
    format!("`{name}` takes {}", parts.join(" and "))
}

fn expected_text(kind: ArgKind, kw: Keyword) -> &'static str {
    match kind {
        ArgKind::F | ArgKind::CountedF => "a number",
        ArgKind::N => "a whole number",
        ArgKind::W if matches!(kw, Keyword::Def | Keyword::Use) => "a macro name",
        ArgKind::W => "a file name",
    }
}

/// Checks an `N` argument (or the count of `parameters`, when `count`): warns when it is not
/// integral, and rejects values that are negative (counts only) or too large. Returns
/// whether the value is usable.
pub(crate) fn check_whole(
    st: &mut State,
    kw: Keyword,
    kw_span: Span,
    t: &Tok,
    v: f64,
    count: bool,
) -> bool {
    let span = st.span(t);
    let limit = if count {
        MAX_PARAMETER_COUNT
    } else {
        f64::from(i32::MAX)
    };
    if count && v.trunc() < 0.0 {
        st.report(|_| {
            Diagnostic::new(
                registry::INVALID_COUNT,
                span,
                format!("the count of `{}` cannot be negative", kw.name()),
            )
            .with_primary_label("a count of numbers")
            .with_label(kw_span, signature_text(kw))
        });
        return false;
    }
    if v.trunc().abs() > limit {
        st.report(|st| {
            Diagnostic::new(
                registry::INVALID_COUNT,
                span,
                format!("`{}` is too large for `{}`", clip(st.text(t)), kw.name()),
            )
            .with_primary_label(format!("the limit is {limit}"))
            .with_label(kw_span, signature_text(kw))
        });
        return false;
    }
    if v.fract() != 0.0 {
        let whole = v.trunc();
        st.report(|_| {
            Diagnostic::new(
                registry::NON_INTEGRAL,
                span,
                format!("`{}` takes a whole number here", kw.name()),
            )
            .with_primary_label(format!("this is read as `{whole}`"))
            .with_help(format!("write `{whole}` to say so"))
        });
    }
    true
}

pub(crate) fn report_missing(
    st: &mut State,
    kw: Keyword,
    kw_span: Span,
    kind: ArgKind,
    found: Option<&Tok>,
    numbers: usize,
) {
    if st.full() {
        return;
    }
    let expected = expected_text(kind, kw);
    let at = st.span_or_eof(found);
    let what = st.describe(found);
    let code = match (kind, found.map(|t| t.kind)) {
        (_, Some(Kind::RBrace)) => registry::INCOMPLETE_BODY,
        (ArgKind::W, _) => registry::EXPECTED_WORD,
        _ => registry::EXPECTED_NUMBER,
    };
    let mut d = Diagnostic::new(code, at, format!("expected {expected}, found {what}"))
        .with_primary_label(format!("expected {expected}"))
        .with_label(kw_span, signature_text(kw));
    if code == registry::INCOMPLETE_BODY {
        d = d
            .with_note("a macro body must hold whole statements; its `}` ends this one early")
            .with_help(format!(
                "complete the statement inside the body ({numbers} of its numbers are there)"
            ));
    } else if matches!(found.map(|t| t.kind), Some(Kind::Word)) && kind != ArgKind::W {
        d = d.with_note("a number is written like `1`, `-2.5`, `.5` or `1e-3`");
    }
    st.push(d);
}

fn is_valid_name(s: &str) -> bool {
    let mut bytes = s.bytes();
    bytes.next().is_some_and(|b| b.is_ascii_alphabetic())
        && bytes.all(|b| b.is_ascii_alphanumeric() || b == b'.' || b == b'_')
}

/// Checks a macro name; reports SDL1007 (or nothing for a bad token) and returns it if valid.
pub(crate) fn check_name(st: &mut State, name: &Tok, what: &str) -> Option<Name> {
    let span = st.span(name);
    match name.kind {
        Kind::Bad => None,
        Kind::Kw(_) => {
            st.report(|st| {
                Diagnostic::new(
                    registry::INVALID_MACRO_NAME,
                    span,
                    format!("`{}` is a keyword and cannot name a macro", st.text(name)),
                )
                .with_primary_label(format!("{what} needs a name that is not a keyword"))
                .with_help("choose another name, for example with a capital letter or a suffix")
            });
            None
        }
        _ => {
            let text = st.text(name);
            if is_valid_name(text) {
                Some(Name {
                    text: text.into(),
                    span,
                })
            } else {
                st.report(|_| {
                    Diagnostic::new(
                        registry::INVALID_MACRO_NAME,
                        span,
                        format!("`{}` is not a valid macro name", clip(text)),
                    )
                    .with_primary_label("invalid name")
                    .with_help("a macro name is a letter followed by letters, digits, `.` or `_`")
                });
                None
            }
        }
    }
}
