//! The statements other than commands, built from their tokens once parsed, with their
//! diagnostics.

use super::messages::{check_name, signature_text};
use super::{State, clip, error_stmt, keyword_names};
use crate::ast::{Def, Stmt, StmtKind};
use crate::keywords::Keyword;
use crate::tokens::{Kind, Tok};
use sdlc_diag::{Applicability, Diagnostic, registry};
use sdlc_span::{FileId, Span};

pub(crate) type Body = ((Tok, Vec<Stmt>), Option<Tok>);

pub(crate) fn build_def(
    st: &mut State,
    def: Tok,
    name: Option<Tok>,
    next: Option<Tok>,
    body: Option<Body>,
) -> Stmt {
    st.last_command = None;
    let def_span = st.span(&def);
    let checked = match &name {
        Some(n) => check_name(st, n, "a `def`"),
        None => {
            // `def {`: report at the `{`; plain `def` followed by something else: at that.
            let found = next.as_ref();
            st.report(|st| {
                Diagnostic::new(
                    registry::EXPECTED_WORD,
                    st.span_or_eof(found),
                    format!("expected a macro name, found {}", st.describe(found)),
                )
                .with_primary_label("expected a macro name")
                .with_label(def_span, "`def` takes a name, then a body in braces")
            });
            None
        }
    };
    let Some(((open, stmts), close)) = body else {
        let end = name.map_or(def.end, |n| n.end);
        // A bad token where the `{` should be was reported already (a lexer error, or a
        // region cut by the depth cap).
        let next_is_bad = matches!(next.map(|t| t.kind), Some(Kind::Bad));
        if name.is_some() && !next_is_bad {
            let found = next.as_ref();
            if !st.full() {
                let mut d = Diagnostic::new(
                    registry::EXPECTED_OPEN_BRACE,
                    st.span_or_eof(found),
                    format!(
                        "expected `{{` after `def NAME`, found {}",
                        st.describe(found)
                    ),
                )
                .with_primary_label("expected `{`")
                .with_label(def_span, "this `def` needs a body in braces");
                if let Some(n) = checked.as_ref() {
                    d = d.with_help(format!("write the body as `def {} {{ ... }}`", n.text));
                }
                st.push(d);
            }
        }
        return error_stmt(st.file, def.start, end);
    };
    let name_span = checked.as_ref().map_or(def_span, |n| n.span);
    // A `def` in this body is reported by `report_nested_defs` once the whole tree is
    // built, so that only the outermost misplaced `def` of a nest is reported.
    if stmts.iter().any(|s| matches!(s.kind, StmtKind::Def(_))) {
        st.nested_def_seen = true;
    }
    let open_span = st.span(&open);
    if close.is_none() {
        st.report(|_| {
            Diagnostic::new(
                registry::UNTERMINATED_DEF,
                open_span,
                "unterminated macro body",
            )
            .with_primary_label("this `{` is never closed")
            .with_label(name_span, "the macro defined here")
            .with_help("add `}` where the body ends")
        });
    }
    let end = close
        .map(|c| c.end)
        .or(stmts.last().map(|s| s.span.end))
        .unwrap_or(open.end)
        .max(open.end);
    let span = Span::new(st.file, def.start, end);
    match checked {
        Some(name) => Stmt {
            kind: StmtKind::Def(Box::new(Def {
                def_span,
                name,
                open: open_span,
                body: stmts,
                close: close.map(|c| st.span(&c)),
            })),
            span,
        },
        None => Stmt {
            kind: StmtKind::Error,
            span,
        },
    }
}

/// Reports every `def` directly inside the body of a top-level `def` (SDL1004) and replaces
/// it by an error node; anything nested deeper inside it goes with it, unreported (it is
/// inside a statement that is already an error). Bodies are only one level deep after this.
pub(crate) fn report_nested_defs(file: FileId, stmts: &mut [Stmt], diags: &mut Vec<Diagnostic>) {
    for s in stmts {
        let StmtKind::Def(outer) = &mut s.kind else {
            continue;
        };
        for b in &mut outer.body {
            if let StmtKind::Def(inner) = &b.kind {
                diags.push(
                    Diagnostic::new(
                        registry::NESTED_DEF,
                        inner.def_span,
                        "`def` inside a macro body",
                    )
                    .with_primary_label("macros cannot be defined inside macros")
                    .with_label(
                        outer.name.span,
                        format!("inside the body of `{}`", outer.name.text),
                    )
                    .with_help("move this `def` out of the body, before its first use"),
                );
                *b = error_stmt(file, b.span.start, b.span.end);
            }
        }
    }
}

pub(crate) fn build_use(st: &mut State, kw: Tok, name: Option<Tok>, next: Option<Tok>) -> Stmt {
    st.last_command = None;
    let kw_span = st.span(&kw);
    match name {
        None => {
            let found = next.as_ref();
            st.report(|st| {
                Diagnostic::new(
                    registry::EXPECTED_WORD,
                    st.span_or_eof(found),
                    format!("expected a macro name, found {}", st.describe(found)),
                )
                .with_primary_label("expected a macro name")
                .with_label(kw_span, signature_text(Keyword::Use))
            });
            error_stmt(st.file, kw.start, kw.end)
        }
        Some(n) => {
            let span = Span::new(st.file, kw.start, n.end);
            match check_name(st, &n, "`use`") {
                Some(name) => Stmt {
                    kind: StmtKind::Use(name),
                    span,
                },
                None => Stmt {
                    kind: StmtKind::Error,
                    span,
                },
            }
        }
    }
}

pub(crate) fn build_block(st: &mut State, open: Tok, body: Vec<Stmt>, close: Option<Tok>) -> Stmt {
    st.last_command = None;
    st.block_depth = st.block_depth.saturating_sub(1);
    if st.block_depth == 0 {
        st.report(|st| {
            Diagnostic::new(
                registry::UNEXPECTED_OPEN_BRACE,
                st.span(&open),
                "unexpected `{`",
            )
            .with_primary_label("braces only enclose the body of a `def`")
            .with_help("to store statements as a macro, write `def NAME {` here")
        });
    }
    let end = close
        .map(|c| c.end)
        .or(body.last().map(|s| s.span.end))
        .unwrap_or(open.end)
        .max(open.end);
    // The statements inside were parsed (their own errors are reported) but are dropped:
    // without a `def` it is unknown what the braces were meant to do.
    drop(body);
    error_stmt(st.file, open.start, end)
}

pub(crate) fn build_stray_numbers(st: &mut State, first: Tok, count: usize, last: Tok) -> Stmt {
    let span = Span::new(st.file, first.start, last.end);
    if st.full() {
        st.last_command = None;
        return error_stmt(st.file, first.start, last.end);
    }
    let what = if count == 1 {
        format!("number `{}`", clip(st.text(&first)))
    } else {
        format!("{count} numbers")
    };
    let mut d = Diagnostic::new(
        registry::UNEXPECTED_NUMBER,
        span,
        format!("expected a keyword, found {what}"),
    )
    .with_primary_label(if count == 1 {
        "this number belongs to no statement"
    } else {
        "these numbers belong to no statement"
    });
    match st.last_command.take() {
        Some((Keyword::Parameters, kw_span, n)) => {
            d = d
                .with_label(
                    kw_span,
                    format!(
                        "`parameters` announced {n} number{}",
                        if n == 1 { "" } else { "s" }
                    ),
                )
                .with_help(format!(
                    "if they belong to `parameters`, change its count to {}",
                    n + count
                ));
        }
        Some((kw, kw_span, _)) => {
            d = d
                .with_label(kw_span, signature_text(kw))
                .with_help("remove the extra numbers, or start a statement with a keyword");
        }
        None => d = d.with_help("a statement starts with a keyword"),
    }
    st.push(d);
    Stmt {
        kind: StmtKind::Error,
        span,
    }
}

pub(crate) fn build_unknown(st: &mut State, word: Tok, end: Option<u32>) -> Stmt {
    st.last_command = None;
    if st.full() {
        // Not reported anyway: skip the did-you-mean search.
        return error_stmt(st.file, word.start, end.unwrap_or(word.end));
    }
    let span = st.span(&word);
    let text = st.text(&word);
    let mut d = Diagnostic::new(
        registry::UNKNOWN_KEYWORD,
        span,
        format!("unknown keyword `{}`", clip(text)),
    )
    .with_primary_label("not an SDL keyword");
    let other_dialect =
        Keyword::from_bytes(text.as_bytes()).and_then(|k| k.info().dialect.map(|dl| (k, dl)));
    if let Some((k, dl)) = other_dialect {
        // docs/language.md §6: a student keyword outside its dialect.
        d = d
            .with_primary_label(format!(
                "not a keyword of the {} dialect",
                st.dialect.title()
            ))
            .with_help(format!(
                "`{}` is an {} extension: use `--dialect {}`",
                k.name(),
                dl.title(),
                dl.flag()
            ));
    } else if let Some(best) = keyword_names(st.dialect).suggest(text) {
        d = d.with_help(format!("did you mean `{best}`?")).with_fix(
            format!("replace with `{best}`"),
            span,
            best,
            Applicability::MaybeIncorrect,
        );
    }
    if end.is_some() {
        d = d.with_note("the words and numbers after it, up to the next keyword, are skipped");
    }
    st.push(d);
    error_stmt(st.file, word.start, end.unwrap_or(word.end))
}

pub(crate) fn build_stray_close(st: &mut State, t: Tok) -> Stmt {
    st.last_command = None;
    st.report(|st| {
        Diagnostic::new(
            registry::UNMATCHED_CLOSE_BRACE,
            st.span(&t),
            "unmatched `}`",
        )
        .with_primary_label("this closes nothing")
        .with_help("remove it, or check the `{` of the `def` before it")
    });
    error_stmt(st.file, t.start, t.end)
}
