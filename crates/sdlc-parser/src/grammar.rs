//! The chumsky grammar over parser tokens.
//!
//! The grammar is **total**: every token starts some statement alternative, and once an
//! alternative has matched its first token it cannot fail (everything after is optional or
//! repeated). So chumsky never backtracks out of a statement, error recovery needs none of
//! chumsky's (polynomial) recovery strategies, and diagnostics can be pushed to the parser
//! state as statements are built. The state still truncates its diagnostics on a rewind, so a
//! speculative path could never leave a diagnostic behind.
//!
//! Recovery is the SDL rule: after an error, skip to the next keyword or brace. In grammar
//! terms, a "run" of words, numbers and bad tokens after a broken statement belongs to it;
//! the run also ends before a word that looks like a misspelt keyword or starts a line, so
//! that a typo right after an error is still reported (see `skip_run`).
//!
//! ```text
//! scene   = stmt*                              (a `}` that closes nothing is a stmt: SDL0008)
//! stmt    = command | def | use | block | stray-numbers | unknown | bad | stray-close
//! command = KEYWORD args(signature)            (args: a chumsky `custom` rule driven by the
//!                                               keyword table; see `command`)
//! def     = `def` name? body?                   body = `{` stmt* `}`?
//! use     = `use` name?
//! block   = body                               (a `{` outside `def`: SDL0009)
//! stray-numbers = NUMBER+                       (SDL0007)
//! unknown = WORD run                            (SDL0004, did you mean)
//! bad     = BAD run                             (already reported)
//! run     = (WORD | NUMBER | BAD)*
//! ```

use crate::ast::{Arg, ArgValue, Command, Def, Name, Stmt, StmtKind};
use crate::keywords::{ArgKind, Dialect, KEYWORDS, Keyword};
use crate::tokens::{Kind, Tok};
use chumsky::error::EmptyErr;
use chumsky::input::{Checkpoint, Cursor, InputRef};
use chumsky::inspector::Inspector;
use chumsky::prelude::*;
use sdlc_diag::{Applicability, Diagnostic, registry};
use sdlc_span::{FileId, Span};

/// The largest count `parameters` accepts. Counts only bound how many numbers are read (the
/// parser never allocates by a count), but a count this large is certainly a mistake.
pub const MAX_PARAMETER_COUNT: f64 = 1_000_000.0;

/// The parser state: where diagnostics go, plus what a stray number needs to know about the
/// statement before it.
pub(crate) struct State<'s> {
    pub file: FileId,
    pub src: &'s [u8],
    pub diags: Vec<Diagnostic>,
    /// The last statement, when it was a complete command: its keyword token and the number
    /// of numbers it took. Used for the help of SDL0007.
    last_command: Option<(Keyword, Span, usize)>,
    /// Stray `{` blocks open around the current token: only the outermost is reported.
    block_depth: u32,
    /// Expected number of top-level statements, to size their vector once.
    pub stmt_hint: usize,
    /// Whether some `def` body holds a `def` (so `report_nested_defs` has work to do).
    pub nested_def_seen: bool,
    /// Did-you-mean searches left for resynchronisation (see `looks_like_keyword`).
    suggest_budget: u32,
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
            stmt_hint: 0,
            nested_def_seen: false,
            suggest_budget: SUGGEST_BUDGET,
            dialect: Dialect::Hill,
        }
    }

    fn span(&self, t: &Tok) -> Span {
        Span::new(self.file, t.start, t.end)
    }

    fn eof(&self) -> Span {
        let n = u32::try_from(self.src.len()).unwrap_or(u32::MAX);
        Span::new(self.file, n, n)
    }

    fn text(&self, t: &Tok) -> &'s str {
        // Word and number tokens are ASCII (the lexer makes anything else a bad token).
        let bytes = self
            .src
            .get(t.start as usize..t.end as usize)
            .unwrap_or(&[]);
        std::str::from_utf8(bytes).unwrap_or("")
    }

    /// Describes a token for "found …" messages.
    fn describe(&self, t: Option<&Tok>) -> String {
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

    /// The value of a number token. The lexer classified it as a finite number of C form,
    /// so the conversion succeeds; the fallback only keeps this total.
    fn value(&self, t: &Tok) -> f64 {
        let bytes = self
            .src
            .get(t.start as usize..t.end as usize)
            .unwrap_or(&[]);
        match sdlc_lexer::classify(bytes) {
            sdlc_lexer::Token::Number { value, .. } => value,
            _ => 0.0,
        }
    }

    fn span_or_eof(&self, t: Option<&Tok>) -> Span {
        t.map_or_else(|| self.eof(), |t| self.span(t))
    }

    /// Records a diagnostic, unless [`MAX_DIAGNOSTICS`] are recorded already (see there).
    fn push(&mut self, d: Diagnostic) {
        if !self.full() {
            self.diags.push(d);
        }
    }

    /// Builds and records a diagnostic, or does neither when [`MAX_DIAGNOSTICS`] are
    /// recorded already, so that garbage past the cap costs no formatting.
    fn report(&mut self, f: impl FnOnce(&Self) -> Diagnostic) {
        if !self.full() {
            let d = f(self);
            self.diags.push(d);
        }
    }

    fn full(&self) -> bool {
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

/// A statement list built with [`push_merged`].
#[derive(Default)]
struct Stmts(Vec<Stmt>);

impl chumsky::container::Container<Stmt> for Stmts {
    fn push(&mut self, item: Stmt) {
        push_merged(&mut self.0, item);
    }
}

/// Long words in messages are cut (the span still shows all of it).
fn clip(s: &str) -> String {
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

impl<'src, 's> Inspector<'src, &'src [Tok]> for State<'s> {
    type Checkpoint = usize;
    fn on_token(&mut self, _: &Tok) {}
    fn on_save<'parse>(&self, _: &Cursor<'src, 'parse, &'src [Tok]>) -> usize {
        self.diags.len()
    }
    fn on_rewind<'parse>(&mut self, cp: &Checkpoint<'src, 'parse, &'src [Tok], usize>) {
        self.diags.truncate(*cp.inspector());
    }
}

type Extra<'s> = extra::Full<EmptyErr, State<'s>, ()>;

/// Parses the whole token slice. Never fails (see the module docs).
pub(crate) fn scene<'t, 's: 't>() -> impl Parser<'t, &'t [Tok], Vec<Stmt>, Extra<'s>> {
    let stmt = recursive(|stmt| {
        let stmt = stmt.boxed();
        let body = select! { t @ Tok { kind: Kind::LBrace, .. } => t }
            .then(stmt.clone().repeated().collect::<Stmts>().map(|s| s.0))
            .then(select! { t @ Tok { kind: Kind::RBrace, .. } => t }.or_not())
            .boxed();
        let peek = any().rewind().or_not();
        let name_word = select! {
            t @ Tok { kind: Kind::Word | Kind::Num | Kind::Bad, .. } => t,
        };
        // A keyword counts as the (invalid) name only when a `{` follows: `def sphere {`.
        let name_kw = select! { t @ Tok { kind: Kind::Kw(k), .. } if k != Keyword::Def => t }
            .then_ignore(select! { Tok { kind: Kind::LBrace, .. } => () }.rewind());
        let def = select! { t @ Tok { kind: Kind::Kw(Keyword::Def), .. } => t }
            .then(name_word.or(name_kw).or_not())
            .then(peek)
            .then(body.clone().or_not())
            .map_with(|(((def, name), next), body), e| build_def(e.state(), def, name, next, body));
        let use_ = select! { t @ Tok { kind: Kind::Kw(Keyword::Use), .. } => t }
            .then(name_word.or_not())
            .then(peek)
            .map_with(|((kw, name), next), e| build_use(e.state(), kw, name, next));
        // The `{` of a stray block counts itself in as soon as it is matched (its map runs
        // before the body is parsed), so blocks nested inside know they are nested.
        let block = select! { t @ Tok { kind: Kind::LBrace, .. } => t }
            .map_with(|t, e| {
                let st: &mut State = e.state();
                st.block_depth += 1;
                t
            })
            .then(stmt.clone().repeated().collect::<Stmts>().map(|s| s.0))
            .then(select! { t @ Tok { kind: Kind::RBrace, .. } => t }.or_not())
            .map_with(|((open, body), close), e| build_block(e.state(), open, body, close));
        let run = custom(|inp: &mut InputRef<'t, '_, &'t [Tok], Extra<'s>>| Ok(skip_run(inp)));
        let stray_numbers = select! { t @ Tok { kind: Kind::Num, .. } => t }
            .then(
                select! { t @ Tok { kind: Kind::Num, .. } => t }
                    .repeated()
                    .collect::<LastOf<Tok>>(),
            )
            .map_with(|(first, more), e| {
                build_stray_numbers(e.state(), first, more.count + 1, more.last.unwrap_or(first))
            });
        let unknown = select! { t @ Tok { kind: Kind::Word, .. } => t }
            .then(run)
            .map_with(|(word, end), e| build_unknown(e.state(), word, end));
        let bad = select! { t @ Tok { kind: Kind::Bad, .. } => t }
            .then(run)
            .map_with(|(t, end), e| {
                let st: &mut State = e.state();
                st.last_command = None;
                error_stmt(st.file, t.start, end.unwrap_or(t.end))
            });
        let stray_close = select! { t @ Tok { kind: Kind::StrayRBrace, .. } => t }
            .map_with(|t, e| build_stray_close(e.state(), t));
        choice((
            command(),
            def,
            use_,
            block,
            stray_numbers,
            unknown,
            bad,
            stray_close,
        ))
    });
    // Inside a body a matched `}` ends the body. At top level every `}` the pre-pass called
    // matched has been eaten by its `{`; should one ever remain, it is reported as stray
    // rather than ending the parse early.
    let top_close = select! { t @ Tok { kind: Kind::RBrace, .. } => t }
        .map_with(|t, e| build_stray_close(e.state(), t));
    // The top-level list is the one big allocation of the tree: reserve it once from the
    // token count (a statement is at least one token, typically two to five; capacity that
    // is never written costs no memory, only address space) instead of
    // growing it by doubling through the whole file.
    empty()
        .map_with(|_, e| {
            let st: &mut State = e.state();
            Vec::with_capacity(st.stmt_hint)
        })
        // Commands are nearly every statement: trying them first, outside the recursive and
        // boxed `stmt`, saves an indirection per statement.
        .foldl(command().or(stmt).or(top_close).repeated(), |mut v, s| {
            push_merged(&mut v, s);
            v
        })
}

/// A container that keeps only the count and the last item of a repetition, so that skipping
/// a long run allocates nothing.
struct LastOf<T> {
    count: usize,
    last: Option<T>,
}

impl<T> Default for LastOf<T> {
    fn default() -> Self {
        LastOf {
            count: 0,
            last: None,
        }
    }
}

impl<T> chumsky::container::Container<T> for LastOf<T> {
    fn push(&mut self, item: T) {
        self.count += 1;
        self.last = Some(item);
    }
}

fn error_stmt(file: FileId, start: u32, end: u32) -> Stmt {
    Stmt {
        kind: StmtKind::Error,
        span: Span::new(file, start, end.max(start)),
    }
}

/// What a signature asks for, in words: "`translate` takes 3 numbers".
fn signature_text(kw: Keyword) -> String {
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

/// A command: a keyword other than `def`/`use` and the arguments its signature asks for.
///
/// A chumsky `custom` rule, because the shape of the rest of the statement is data (the
/// keyword's row in the table), not grammar: it reads exactly the arguments the signature
/// names, reporting the first one that is missing or of the wrong kind, and then (only after
/// an error) skips the rest of the run to resynchronise.
fn command<'t, 's: 't>() -> impl Parser<'t, &'t [Tok], Stmt, Extra<'s>> + Clone {
    custom(|inp: &mut InputRef<'t, '_, &'t [Tok], Extra<'s>>| {
        let kw_tok = match inp.peek() {
            Some(
                t @ Tok {
                    kind: Kind::Kw(k), ..
                },
            ) if !matches!(k, Keyword::Def | Keyword::Use) => t,
            _ => return Err(EmptyErr::default()),
        };
        inp.skip();
        let Kind::Kw(kw) = kw_tok.kind else {
            return Err(EmptyErr::default());
        };
        let sig = kw.info().args;
        let mut args: Vec<Arg> = Vec::with_capacity(sig.len());
        let mut end = kw_tok.end;
        let mut ok = true;
        let mut numbers = 0usize;
        let st_file = inp.state().file;
        let kw_span = Span::new(st_file, kw_tok.start, kw_tok.end);
        for &kind in sig {
            let next = inp.peek();
            match (kind, next.map(|t| t.kind)) {
                (ArgKind::F, Some(Kind::Num)) => {
                    let v = next.map_or(0.0, |t| inp.state().value(&t));
                    inp.skip();
                    let t = next.unwrap_or(kw_tok);
                    args.push(Arg {
                        value: ArgValue::Number(v),
                        span: Span::new(st_file, t.start, t.end),
                    });
                    end = t.end;
                    numbers += 1;
                }
                (ArgKind::N, Some(Kind::Num)) => {
                    let v = next.map_or(0.0, |t| inp.state().value(&t));
                    inp.skip();
                    let t = next.unwrap_or(kw_tok);
                    let span = Span::new(st_file, t.start, t.end);
                    ok &= check_whole(inp.state(), kw, kw_span, &t, v, false);
                    args.push(Arg {
                        value: ArgValue::Number(v),
                        span,
                    });
                    end = t.end;
                    numbers += 1;
                }
                (ArgKind::W, Some(Kind::Word | Kind::Num)) => {
                    inp.skip();
                    let t = next.unwrap_or(kw_tok);
                    let st = inp.state();
                    args.push(Arg {
                        value: ArgValue::Word(st.text(&t).into()),
                        span: st.span(&t),
                    });
                    end = t.end;
                }
                (ArgKind::CountedF, Some(Kind::Num)) => {
                    let v = next.map_or(0.0, |t| inp.state().value(&t));
                    inp.skip();
                    let t = next.unwrap_or(kw_tok);
                    let st = inp.state();
                    let count_span = st.span(&t);
                    args.push(Arg {
                        value: ArgValue::Number(v),
                        span: count_span,
                    });
                    end = t.end;
                    if !check_whole(st, kw, kw_span, &t, v, true) {
                        // The numbers after an unusable count are its list: skip them
                        // rather than calling each one stray.
                        ok = false;
                        while let Some(
                            n @ Tok {
                                kind: Kind::Num | Kind::Bad,
                                ..
                            },
                        ) = inp.peek()
                        {
                            inp.skip();
                            end = n.end;
                        }
                        break;
                    }
                    // The count bounds the loop, never an allocation: numbers are pushed as
                    // they are found, so memory follows the input, not the count.
                    let want = v.trunc() as usize;
                    let mut got = 0usize;
                    let mut first_num: Option<Tok> = None;
                    while got < want {
                        match inp.peek() {
                            Some(
                                n @ Tok {
                                    kind: Kind::Num, ..
                                },
                            ) => {
                                inp.skip();
                                let x = inp.state().value(&n);
                                args.push(Arg {
                                    value: ArgValue::Number(x),
                                    span: Span::new(st_file, n.start, n.end),
                                });
                                first_num.get_or_insert(n);
                                end = n.end;
                                got += 1;
                            }
                            Some(
                                n @ Tok {
                                    kind: Kind::Bad, ..
                                },
                            ) => {
                                inp.skip();
                                first_num.get_or_insert(n);
                                end = n.end;
                                got += 1;
                                ok = false;
                            }
                            _ => break,
                        }
                    }
                    numbers = got;
                    if got < want {
                        ok = false;
                        let found = inp.peek();
                        let st = inp.state();
                        if !st.full() {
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
                                    Span::new(st_file, first.start, end),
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
                        if matches!(found.map(|t| t.kind), Some(Kind::Word)) {
                            end = skip_run(inp).unwrap_or(end);
                        }
                    }
                }
                (_, Some(Kind::Bad)) => {
                    // Reported already; the statement is unusable, and the rest of its run
                    // is skipped like after any other error.
                    ok = false;
                    end = skip_run(inp).unwrap_or(end);
                    break;
                }
                (_, found_kind) => {
                    ok = false;
                    report_missing(inp.state(), kw, kw_span, kind, next.as_ref(), numbers);
                    if matches!(found_kind, Some(Kind::Word | Kind::Num)) {
                        end = skip_run(inp).unwrap_or(end);
                    }
                    break;
                }
            }
        }
        let st = inp.state();
        let span = Span::new(st_file, kw_tok.start, end);
        if ok {
            st.last_command = Some((kw, kw_span, numbers));
            Ok(Stmt {
                kind: StmtKind::Command(Command {
                    keyword: kw,
                    keyword_span: kw_span,
                    args,
                }),
                span,
            })
        } else {
            st.last_command = None;
            Ok(Stmt {
                kind: StmtKind::Error,
                span,
            })
        }
    })
}

/// Skips a run of words, numbers and bad tokens (resynchronising after an error); returns
/// the end of the last one skipped.
///
/// The run also stops at a word that starts a line (statements usually do, arguments
/// rarely) and at a word close enough to a keyword to get a "did you mean" (`Sphere`,
/// `translat`): either most likely starts the next statement, and reporting it beats
/// swallowing it. File names and other arguments of an unknown keyword (`extrude
/// hlArch.dat 3`) are still skipped.
fn skip_run<'t, 's: 't>(inp: &mut InputRef<'t, '_, &'t [Tok], Extra<'s>>) -> Option<u32> {
    let mut end = None;
    while let Some(t) = inp.peek() {
        match t.kind {
            Kind::Num | Kind::Bad => {}
            Kind::Word if !starts_line(inp.state(), &t) && !looks_like_keyword(inp.state(), &t) => {
            }
            _ => break,
        }
        inp.skip();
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
    sdlc_diag::suggest::suggest(st.text(t), keyword_names(st.dialect)).is_some()
}

/// The spellings of the keywords of `dialect`, for did-you-mean.
fn keyword_names(dialect: Dialect) -> impl Iterator<Item = &'static str> + Clone {
    KEYWORDS
        .iter()
        .filter(move |k| k.in_dialect(dialect))
        .map(|k| k.name)
}

/// How many did-you-mean searches resynchronisation may make in one file.
const SUGGEST_BUDGET: u32 = 100_000;

/// Checks an `N` argument (or the count of `parameters`, when `count`): warns when it is not
/// integral, and rejects values that are negative (counts only) or too large. Returns
/// whether the value is usable.
fn check_whole(st: &mut State, kw: Keyword, kw_span: Span, t: &Tok, v: f64, count: bool) -> bool {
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

fn report_missing(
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
fn check_name(st: &mut State, name: &Tok, what: &str) -> Option<Name> {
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

type Body = ((Tok, Vec<Stmt>), Option<Tok>);

fn build_def(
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

fn build_use(st: &mut State, kw: Tok, name: Option<Tok>, next: Option<Tok>) -> Stmt {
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

fn build_block(st: &mut State, open: Tok, body: Vec<Stmt>, close: Option<Tok>) -> Stmt {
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

fn build_stray_numbers(st: &mut State, first: Tok, count: usize, last: Tok) -> Stmt {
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

fn build_unknown(st: &mut State, word: Tok, end: Option<u32>) -> Stmt {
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
    } else if let Some(best) = sdlc_diag::suggest::suggest(text, keyword_names(st.dialect)) {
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

fn build_stray_close(st: &mut State, t: Tok) -> Stmt {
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
