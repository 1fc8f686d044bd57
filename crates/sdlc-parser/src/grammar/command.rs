//! A command: a keyword other than `def`/`use` and the arguments its signature asks for.
//!
//! The shape of the rest of the statement is data (the keyword's row in the table), not
//! grammar: [`command`] reads exactly the arguments the signature names, reporting the first
//! one that is missing or of the wrong kind, and then (only after an error) skips the rest of
//! the run to resynchronise.

use super::messages::{check_whole, report_missing};
use super::{Parser, skip_run};
use crate::ast::{Arg, ArgValue, Command, Stmt, StmtKind};
use crate::keywords::{ArgKind, Keyword};
use crate::tokens::{Kind, Tok};
use sdlc_diag::{Diagnostic, registry};
use sdlc_span::Span;

/// A command being read; its arguments go to a vector it borrows.
struct Cmd<'a> {
    kw: Keyword,
    kw_span: Span,
    args: &'a mut Vec<Arg>,
    /// The end of the last token taken.
    end: u32,
    /// No error so far.
    ok: bool,
    /// Numbers taken (for the help of SDL0015 and SDL0007).
    numbers: usize,
}

/// Whether to read the next argument of the signature.
enum Flow {
    Next,
    Stop,
}

/// The command starting at the keyword token `kw_tok` (the next token, not consumed yet).
pub(crate) fn command(p: &mut Parser<'_>, kw_tok: Tok, kw: Keyword) -> Stmt {
    let mut args = p.take_args(kw.info().args.len());
    match read(p, kw_tok, kw, &mut args) {
        Ok((keyword_span, span)) => Stmt {
            kind: StmtKind::Command(Command {
                keyword: kw,
                keyword_span,
                args,
            }),
            span,
        },
        Err(end) => {
            p.give_args(args);
            Stmt {
                kind: StmtKind::Error,
                span: Span::new(p.st.file, kw_tok.start, end),
            }
        }
    }
}

/// [`command`] written over `out`, the statement handed out last: when that was a command,
/// its argument vector is refilled in place, so that nothing but the arguments is written.
#[inline]
pub(crate) fn command_into(p: &mut Parser<'_>, kw_tok: Tok, kw: Keyword, out: &mut Stmt) {
    let StmtKind::Command(cmd) = &mut out.kind else {
        *out = command(p, kw_tok, kw);
        return;
    };
    cmd.args.clear();
    match read(p, kw_tok, kw, &mut cmd.args) {
        Ok((keyword_span, span)) => {
            cmd.keyword = kw;
            cmd.keyword_span = keyword_span;
            out.span = span;
        }
        Err(end) => {
            let span = Span::new(p.st.file, kw_tok.start, end);
            if let StmtKind::Command(c) = std::mem::replace(&mut out.kind, StmtKind::Error) {
                p.give_args(c.args);
            }
            out.span = span;
        }
    }
}

/// Reads the command's arguments into `args` (empty); returns the keyword's span and the
/// statement's, or after an error (reported) where the error node ends.
#[inline]
fn read(
    p: &mut Parser<'_>,
    kw_tok: Tok,
    kw: Keyword,
    args: &mut Vec<Arg>,
) -> Result<(Span, Span), u32> {
    p.skip();
    let file = p.st.file;
    let sig = kw.info().args;
    let mut c = Cmd {
        kw,
        kw_span: Span::new(file, kw_tok.start, kw_tok.end),
        args,
        end: kw_tok.end,
        ok: true,
        numbers: 0,
    };
    for &kind in sig {
        // The common case, kept small: a number where the signature asks for an `F`.
        if kind == ArgKind::F
            && let Some(t) = p.number()
        {
            c.number(file, t);
            continue;
        }
        let next = p.peek();
        if let Flow::Stop = other_arg(p, &mut c, kind, next) {
            break;
        }
    }
    if c.ok {
        p.st.last_command = Some((kw, c.kw_span, c.numbers));
        Ok((c.kw_span, Span::new(file, kw_tok.start, c.end)))
    } else {
        p.st.last_command = None;
        Err(c.end)
    }
}

/// Any other argument: an `N`, a `W`, the count of `parameters`, or whatever does not fit
/// the signature (reported). Out of line, so that the loop over a command's numbers stays
/// small.
#[inline(never)]
fn other_arg(p: &mut Parser<'_>, c: &mut Cmd, kind: ArgKind, next: Option<Tok>) -> Flow {
    let file = p.st.file;
    let kw = c.kw;
    match (kind, next) {
        (ArgKind::F | ArgKind::N, Some(t)) if t.kind == Kind::Num => {
            p.skip();
            if kind == ArgKind::N {
                c.ok &= check_whole(&mut p.st, kw, c.kw_span, &t, t.value, false);
            }
            c.number(file, t);
            Flow::Next
        }
        (ArgKind::W, Some(t)) if matches!(t.kind, Kind::Word | Kind::Num) => {
            p.skip();
            c.args.push(Arg {
                value: ArgValue::Word,
                span: p.st.span(&t),
            });
            c.end = t.end;
            Flow::Next
        }
        (ArgKind::CountedF, Some(t)) if t.kind == Kind::Num => {
            p.skip();
            counted(p, c, t)
        }
        (_, Some(t)) if t.kind == Kind::Bad => {
            // Reported already; the statement is unusable, and the rest of its run is
            // skipped like after any other error.
            c.ok = false;
            c.end = skip_run(p).unwrap_or(c.end);
            Flow::Stop
        }
        (_, found) => {
            c.ok = false;
            report_missing(&mut p.st, kw, c.kw_span, kind, found.as_ref(), c.numbers);
            if found.is_some_and(|t| matches!(t.kind, Kind::Word | Kind::Num)) {
                c.end = skip_run(p).unwrap_or(c.end);
            }
            Flow::Stop
        }
    }
}

impl Cmd<'_> {
    /// Takes the number token `t` as the next argument.
    #[inline]
    fn number(&mut self, file: sdlc_span::FileId, t: Tok) {
        self.args.push(Arg {
            value: ArgValue::Number(t.value),
            span: Span::new(file, t.start, t.end),
        });
        self.end = t.end;
        self.numbers += 1;
    }
}

/// `parameters`: the count token `t` (consumed), then that many numbers.
fn counted(p: &mut Parser<'_>, c: &mut Cmd, t: Tok) -> Flow {
    let file = p.st.file;
    let v = t.value;
    let count_span = p.st.span(&t);
    c.args.push(Arg {
        value: ArgValue::Number(v),
        span: count_span,
    });
    c.end = t.end;
    if !check_whole(&mut p.st, c.kw, c.kw_span, &t, v, true) {
        // The numbers after an unusable count are its list: skip them rather than calling
        // each one stray.
        c.ok = false;
        while let Some(n) = p.peek().filter(|n| matches!(n.kind, Kind::Num | Kind::Bad)) {
            p.skip();
            c.end = n.end;
        }
        return Flow::Stop;
    }
    // The count bounds the loop, never an allocation: numbers are pushed as they are found,
    // so memory follows the input, not the count.
    let want = v.trunc() as usize;
    let mut got = 0usize;
    let mut first_num: Option<Tok> = None;
    while got < want {
        match p.peek() {
            Some(n) if n.kind == Kind::Num => {
                p.skip();
                c.args.push(Arg {
                    value: ArgValue::Number(n.value),
                    span: Span::new(file, n.start, n.end),
                });
                first_num.get_or_insert(n);
                c.end = n.end;
                got += 1;
            }
            Some(n) if n.kind == Kind::Bad => {
                p.skip();
                first_num.get_or_insert(n);
                c.end = n.end;
                got += 1;
                c.ok = false;
            }
            _ => break,
        }
    }
    c.numbers = got;
    if got < want {
        c.ok = false;
        let found = p.peek();
        let st = &mut p.st;
        if !st.full() {
            let kw = c.kw;
            let mut d = Diagnostic::new(
                registry::PARAMETER_COUNT,
                count_span,
                format!(
                    "`{}` announces {want} number{}, but {got} follow{}",
                    kw.name(),
                    if want == 1 { "" } else { "s" },
                    if got == 1 { "s" } else { "" },
                ),
            )
            .with_primary_label(format!("{want} announced here"));
            if let Some(first) = first_num {
                d = d.with_label(
                    Span::new(file, first.start, c.end),
                    format!("{got} number{} here", if got == 1 { "" } else { "s" }),
                );
            }
            d = d
                .with_label(
                    st.span_or_eof(found.as_ref()),
                    format!("{} ends the list", st.describe(found.as_ref())),
                )
                .with_help(format!(
                    "change the count to {got}, or add the missing numbers"
                ));
            st.push(d);
        }
        if found.is_some_and(|t| t.kind == Kind::Word) {
            c.end = skip_run(p).unwrap_or(c.end);
        }
    }
    Flow::Next
}
