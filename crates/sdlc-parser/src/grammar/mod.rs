//! The grammar over parser tokens: a hand-written LL(1) parser (`grammar/sdl.ungram` is the
//! reference grammar; the keyword table drives the arguments of every command).
//!
//! The grammar is **total**: every token starts some statement alternative, and once an
//! alternative has matched its first token it cannot fail (everything after is optional or
//! repeated). So the parser never backtracks, it looks at most two tokens ahead (`def sphere
//! {`), and diagnostics are pushed to the parser state as statements are built.
//!
//! Recovery is the SDL rule: after an error, skip to the next keyword or brace. In grammar
//! terms, a "run" of words, numbers and bad tokens after a broken statement belongs to it;
//! the run also ends before a word that looks like a misspelt keyword or starts a line, so
//! that a typo right after an error is still reported (see `skip_run`).
//!
//! ```text
//! scene   = stmt*                              (a `}` that closes nothing is a stmt: SDL0008)
//! stmt    = command | def | use | block | stray-numbers | unknown | bad | stray-close
//! command = KEYWORD args(signature)            (driven by the keyword table: `command.rs`)
//! def     = `def` name? body?                   body = `{` stmt* `}`?
//! use     = `use` name?
//! block   = body                               (a `{` outside `def`: SDL0009)
//! stray-numbers = NUMBER+                       (SDL0007)
//! unknown = WORD run                            (SDL0004, did you mean)
//! bad     = BAD run                             (already reported)
//! run     = (WORD | NUMBER | BAD)*
//! ```
//!
//! Only a body nests, and the token pre-pass caps brace depth ([`crate::MAX_DEPTH`]), so the
//! parser's recursion (`stmt` → `body` → `stmt`) is at most that deep.
//!
//! The parser is pulled one top-level statement at a time ([`Parser::next_stmt`]), reading
//! tokens from the lexer as it goes: neither the tokens nor (for a consumer that does not keep
//! them) the statements are ever all in memory.

mod build;
mod command;
mod messages;

use crate::ast::{Arg, Stmt, StmtKind};
use crate::keywords::{Dialect, KEYWORDS, Keyword};
use crate::tokens::{Kind, Tok, Tokens};
use build::{
    build_block, build_def, build_stray_close, build_stray_numbers, build_unknown, build_use,
};
use sdlc_diag::Diagnostic;
use sdlc_diag::suggest::Candidates;
use sdlc_span::{FileId, Span};
use std::sync::OnceLock;

pub(crate) use build::report_nested_defs;

/// The largest count `parameters` accepts. Counts only bound how many numbers are read (the
/// parser never allocates by a count), but a count this large is certainly a mistake.
pub const MAX_PARAMETER_COUNT: f64 = 1_000_000.0;

/// The parser state: where diagnostics go, plus what a stray number needs to know about the
/// statement before it.
#[derive(Debug)]
pub(crate) struct State<'s> {
    pub file: FileId,
    pub src: &'s [u8],
    pub diags: Vec<Diagnostic>,
    /// The last statement, when it was a complete command: its keyword token and the number
    /// of numbers it took. Used for the help of SDL0007.
    pub(crate) last_command: Option<(Keyword, Span, usize)>,
    /// Stray `{` blocks open around the current token: only the outermost is reported.
    pub(crate) block_depth: u32,
    /// Whether some `def` body holds a `def` (so `report_nested_defs` has work to do).
    pub nested_def_seen: bool,
    /// Did-you-mean searches left for resynchronisation (see `looks_like_keyword`).
    pub(crate) suggest_budget: u32,
    /// The dialect being parsed: its keywords are the only ones suggested.
    pub dialect: Dialect,
}

impl<'s> State<'s> {
    pub fn new(file: FileId, src: &'s [u8]) -> Self {
        State {
            file,
            src,
            diags: Vec::new(),
            last_command: None,
            block_depth: 0,
            nested_def_seen: false,
            suggest_budget: SUGGEST_BUDGET,
            dialect: Dialect::Hill,
        }
    }

    pub(crate) fn span(&self, t: &Tok) -> Span {
        Span::new(self.file, t.start, t.end)
    }

    pub(crate) fn eof(&self) -> Span {
        let n = u32::try_from(self.src.len()).unwrap_or(u32::MAX);
        Span::new(self.file, n, n)
    }

    pub(crate) fn text(&self, t: &Tok) -> &'s str {
        // Word and number tokens are ASCII (the lexer makes anything else a bad token).
        let bytes = self
            .src
            .get(t.start as usize..t.end as usize)
            .unwrap_or(&[]);
        std::str::from_utf8(bytes).unwrap_or("")
    }

    /// Describes a token for "found …" messages.
    pub(crate) fn describe(&self, t: Option<&Tok>) -> String {
        let Some(t) = t else {
            return "end of file".into();
        };
        match t.kind {
            Kind::Kw(_) => format!("keyword `{}`", self.text(t)),
            Kind::Word => format!("word `{}`", clip(self.text(t))),
            Kind::Num => format!("number `{}`", clip(self.text(t))),
            Kind::LBrace => "`{`".into(),
            Kind::RBrace | Kind::StrayRBrace => "`}`".into(),
            Kind::Bad => "an invalid token".into(),
        }
    }

    pub(crate) fn span_or_eof(&self, t: Option<&Tok>) -> Span {
        t.map_or_else(|| self.eof(), |t| self.span(t))
    }

    /// Records a diagnostic, unless [`MAX_DIAGNOSTICS`] are recorded already (see there).
    pub(crate) fn push(&mut self, d: Diagnostic) {
        if !self.full() {
            self.diags.push(d);
        }
    }

    /// Builds and records a diagnostic, or does neither when [`MAX_DIAGNOSTICS`] are
    /// recorded already, so that garbage past the cap costs no formatting.
    pub(crate) fn report(&mut self, f: impl FnOnce(&Self) -> Diagnostic) {
        if !self.full() {
            let d = f(self);
            self.diags.push(d);
        }
    }

    pub(crate) fn full(&self) -> bool {
        self.diags.len() >= MAX_DIAGNOSTICS
    }
}

/// Most diagnostics one file reports. Memory must stay proportional to the input with a
/// small factor: a 64 MiB file of `}` would otherwise make tens of millions of diagnostics
/// (gigabytes). `parse` notes on the last one kept that the rest were not reported.
pub const MAX_DIAGNOSTICS: usize = 10_000;

/// Appends `s`, merging it into the previous statement when both are error nodes: runs of
/// errors (`} } } }`) then cost one node, so the tree stays proportional to the valid
/// statements, not to the garbage.
pub(crate) fn push_merged(v: &mut Vec<Stmt>, s: Stmt) {
    if matches!(s.kind, StmtKind::Error)
        && let Some(last) = v.last_mut()
        && matches!(last.kind, StmtKind::Error)
    {
        last.span = last.span.to(s.span);
        return;
    }
    v.push(s);
}

/// Long words in messages are cut (the span still shows all of it).
pub(crate) fn clip(s: &str) -> String {
    if s.len() <= 40 {
        s.to_string()
    } else {
        let mut end = 37;
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        format!("{}...", &s[..end])
    }
}

pub(crate) fn error_stmt(file: FileId, start: u32, end: u32) -> Stmt {
    Stmt {
        kind: StmtKind::Error,
        span: Span::new(file, start, end.max(start)),
    }
}

/// The parser: its state and a cursor over the tokens with two tokens of lookahead.
#[derive(Debug)]
pub(crate) struct Parser<'s> {
    pub st: State<'s>,
    toks: Tokens<'s>,
    /// The next tokens, read from `toks` but not consumed yet (`n` of them).
    ahead: [Tok; 2],
    n: usize,
    /// An empty argument vector to build the next command in (see [`Parser::give_args`]).
    spare_args: Vec<Arg>,
}

impl<'s> Parser<'s> {
    pub fn new(file: FileId, src: &'s [u8], dialect: Dialect) -> Self {
        let mut st = State::new(file, src);
        st.dialect = dialect;
        let none = Tok {
            kind: Kind::Bad,
            start: 0,
            end: 0,
            value: 0.0,
        };
        Parser {
            st,
            toks: Tokens::new(file, src, dialect),
            ahead: [none; 2],
            n: 0,
            spare_args: Vec::new(),
        }
    }

    /// An empty vector for the arguments of a command with `n` of them: the spare one when
    /// there is one.
    pub(crate) fn take_args(&mut self, n: usize) -> Vec<Arg> {
        let mut args = std::mem::take(&mut self.spare_args);
        args.reserve(n);
        args
    }

    /// Keeps `args` (emptied) for the next command, so that a consumer that hands each
    /// statement back (`Statements::recycle`) costs no allocation per command.
    pub(crate) fn give_args(&mut self, mut args: Vec<Arg>) {
        args.clear();
        if args.capacity() > self.spare_args.capacity() {
            self.spare_args = args;
        }
    }

    /// The next token, not consumed.
    #[inline]
    pub(crate) fn peek(&mut self) -> Option<Tok> {
        if self.n == 0 {
            self.ahead[0] = self.toks.next()?;
            self.n = 1;
        }
        Some(self.ahead[0])
    }

    /// The next token, consumed, when it is a number; otherwise `None`, and the token (if
    /// any) stays next. The loop over a command's numbers, without a round trip through the
    /// lookahead for every one.
    #[inline]
    pub(crate) fn number(&mut self) -> Option<Tok> {
        if self.n == 0 {
            let t = self.toks.next()?;
            if t.kind == Kind::Num {
                return Some(t);
            }
            self.ahead[0] = t;
            self.n = 1;
            None
        } else if self.ahead[0].kind == Kind::Num {
            let t = self.ahead[0];
            self.skip();
            Some(t)
        } else {
            None
        }
    }

    /// The token after the next one, not consumed.
    fn peek2(&mut self) -> Option<Tok> {
        self.peek()?;
        if self.n == 1 {
            self.ahead[1] = self.toks.next()?;
            self.n = 2;
        }
        Some(self.ahead[1])
    }

    /// Consumes the next token (which a `peek` returned).
    #[inline]
    pub(crate) fn skip(&mut self) {
        match self.n {
            2 => {
                self.ahead[0] = self.ahead[1];
                self.n = 1;
            }
            1 => self.n = 0,
            _ => {
                let _ = self.toks.next();
            }
        }
    }

    /// The next top-level statement; `None` at the end of the file. A `}` that closes
    /// nothing is a statement (SDL0008); the token pre-pass marks every `}` closing a body
    /// as matched, and a body eats its own, so a matched one never reaches this level
    /// (should one, it is reported as stray rather than ending the parse early).
    #[inline]
    pub fn next_stmt(&mut self) -> Option<Stmt> {
        let t = self.peek()?;
        if t.kind == Kind::RBrace {
            self.skip();
            return Some(build_stray_close(&mut self.st, t));
        }
        stmt_at(self, t)
    }

    /// [`Parser::next_stmt`] written over `out` (the statement handed out last, which the
    /// caller is done with); `false` at the end of the file, leaving `out` as it was. A
    /// command over a command refills the argument vector in place.
    #[inline]
    pub fn next_stmt_into(&mut self, out: &mut Stmt) -> bool {
        let Some(t) = self.peek() else {
            return false;
        };
        match t.kind {
            Kind::Kw(kw) if kw != Keyword::Def && kw != Keyword::Use => {
                command::command_into(self, t, kw, out);
            }
            Kind::RBrace => {
                self.skip();
                *out = build_stray_close(&mut self.st, t);
            }
            _ => match other_stmt(self, t) {
                Some(s) => *out = s,
                None => return false,
            },
        }
        true
    }

    /// The diagnostics of the lexer and the token pre-pass, then the grammar's, each in the
    /// order found.
    pub fn finish(self) -> (Vec<Diagnostic>, Vec<Diagnostic>) {
        (self.toks.diags, self.st.diags)
    }
}

/// One statement, or `None` at the end of the input and before the `}` ending a body.
#[inline]
fn stmt(p: &mut Parser<'_>) -> Option<Stmt> {
    let t = p.peek()?;
    stmt_at(p, t)
}

/// [`stmt`] when its first token `t` (not consumed) was peeked already.
#[inline]
fn stmt_at(p: &mut Parser<'_>, t: Tok) -> Option<Stmt> {
    match t.kind {
        Kind::Kw(kw) if kw != Keyword::Def && kw != Keyword::Use => {
            Some(command::command(p, t, kw))
        }
        _ => other_stmt(p, t),
    }
}

/// [`stmt`] for everything but a command (out of line: most statements are commands).
#[inline(never)]
fn other_stmt(p: &mut Parser<'_>, t: Tok) -> Option<Stmt> {
    Some(match t.kind {
        Kind::Kw(Keyword::Def) => {
            p.skip();
            def(p, t)
        }
        Kind::Kw(Keyword::Use) => {
            p.skip();
            use_(p, t)
        }
        Kind::Kw(kw) => command::command(p, t, kw),
        Kind::LBrace => {
            p.skip();
            block(p, t)
        }
        Kind::Num => {
            p.skip();
            stray_numbers(p, t)
        }
        Kind::Word => {
            p.skip();
            let end = skip_run(p);
            build_unknown(&mut p.st, t, end)
        }
        Kind::Bad => {
            p.skip();
            let end = skip_run(p);
            p.st.last_command = None;
            error_stmt(p.st.file, t.start, end.unwrap_or(t.end))
        }
        Kind::StrayRBrace => {
            p.skip();
            build_stray_close(&mut p.st, t)
        }
        Kind::RBrace => return None,
    })
}

/// The statements of a body after its `{`, and its `}` if there is one.
fn body(p: &mut Parser<'_>) -> (Vec<Stmt>, Option<Tok>) {
    let mut stmts = Vec::new();
    while let Some(s) = stmt(p) {
        push_merged(&mut stmts, s);
    }
    let close = p.peek().filter(|t| t.kind == Kind::RBrace);
    if close.is_some() {
        p.skip();
    }
    (stmts, close)
}

/// A word, number or bad token that can stand where a macro name is expected.
fn name_like(t: Option<Tok>) -> Option<Tok> {
    t.filter(|t| matches!(t.kind, Kind::Word | Kind::Num | Kind::Bad))
}

/// `def name? body?` after the `def`. A keyword counts as the (invalid) name only when a `{`
/// follows: `def sphere {`.
fn def(p: &mut Parser<'_>, def: Tok) -> Stmt {
    let name = match p.peek() {
        t @ Some(_) if name_like(t).is_some() => t,
        Some(
            t @ Tok {
                kind: Kind::Kw(k), ..
            },
        ) if k != Keyword::Def && p.peek2().is_some_and(|n| n.kind == Kind::LBrace) => Some(t),
        _ => None,
    };
    if name.is_some() {
        p.skip();
    }
    let next = p.peek();
    let body = match next {
        Some(open) if open.kind == Kind::LBrace => {
            p.skip();
            let (stmts, close) = body(p);
            Some(((open, stmts), close))
        }
        _ => None,
    };
    build_def(&mut p.st, def, name, next, body)
}

/// `use name?` after the `use`.
fn use_(p: &mut Parser<'_>, kw: Tok) -> Stmt {
    let name = name_like(p.peek());
    if name.is_some() {
        p.skip();
    }
    let next = p.peek();
    build_use(&mut p.st, kw, name, next)
}

/// A stray `{ … }` after its `{`. The block counts itself in before its body is parsed, so
/// blocks nested inside know they are nested (only the outermost is reported).
fn block(p: &mut Parser<'_>, open: Tok) -> Stmt {
    p.st.block_depth += 1;
    let (stmts, close) = body(p);
    build_block(&mut p.st, open, stmts, close)
}

/// Numbers that belong to no statement, after the first.
fn stray_numbers(p: &mut Parser<'_>, first: Tok) -> Stmt {
    let mut count = 1;
    let mut last = first;
    while let Some(t) = p.peek().filter(|t| t.kind == Kind::Num) {
        p.skip();
        count += 1;
        last = t;
    }
    build_stray_numbers(&mut p.st, first, count, last)
}

/// Skips a run of words, numbers and bad tokens (resynchronising after an error); returns
/// the end of the last one skipped.
///
/// The run also stops at a word that starts a line (statements usually do, arguments
/// rarely) and at a word close enough to a keyword to get a "did you mean" (`Sphere`,
/// `translat`): either most likely starts the next statement, and reporting it beats
/// swallowing it. File names and other arguments of an unknown keyword (`extrude
/// hlArch.dat 3`) are still skipped.
pub(crate) fn skip_run(p: &mut Parser<'_>) -> Option<u32> {
    let mut end = None;
    while let Some(t) = p.peek() {
        match t.kind {
            Kind::Num | Kind::Bad => {}
            Kind::Word if !starts_line(&p.st, &t) && !looks_like_keyword(&mut p.st, &t) => {}
            _ => break,
        }
        p.skip();
        end = Some(t.end);
    }
    end
}

/// Whether a line break separates `t` from the token before it. Only the whitespace right
/// before `t` is scanned (a comment before it ends in a line break), so the cost over a whole
/// file stays linear.
fn starts_line(st: &State, t: &Tok) -> bool {
    let before = st.src.get(..t.start as usize).unwrap_or(&[]);
    for &b in before.iter().rev() {
        match b {
            b'\n' => return true,
            b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c' => {}
            _ => return false,
        }
    }
    true
}

/// Whether `t` is close enough to a keyword for a did-you-mean. The search costs a few
/// microseconds, so a file gets [`SUGGEST_BUDGET`] of them for resynchronisation; past that
/// (only garbage gets there) runs end at line starts only, and time stays linear.
fn looks_like_keyword(st: &mut State, t: &Tok) -> bool {
    if st.suggest_budget == 0 {
        return false;
    }
    st.suggest_budget -= 1;
    keyword_names(st.dialect).suggest(st.text(t)).is_some()
}

/// The keywords of `dialect`, prepared once per process for did-you-mean searches.
pub(crate) fn keyword_names(dialect: Dialect) -> &'static Candidates<'static> {
    static SETS: [OnceLock<Candidates<'static>>; Dialect::ALL.len()] =
        [const { OnceLock::new() }; Dialect::ALL.len()];
    SETS[dialect as usize].get_or_init(|| {
        Candidates::new(
            KEYWORDS
                .iter()
                .filter(move |k| k.in_dialect(dialect))
                .map(|k| k.name),
        )
    })
}

/// How many did-you-mean searches resynchronisation may make in one file.
const SUGGEST_BUDGET: u32 = 100_000;
