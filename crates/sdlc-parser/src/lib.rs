//! The SDL parser: tokens to a spanned AST, with every syntax error reported.
//!
//! Pipeline: [`sdlc_lexer`] splits the bytes; `tokens` classifies words (keyword lookup is a
//! compile-time hash table, [`Keyword::from_bytes`]), turns lexer problems into diagnostics,
//! marks each `}` matched or stray and caps brace depth, one token at a time; `grammar` (a
//! hand-written LL(1) parser) builds the statements, checking each command's arguments
//! against its row in the keyword table.
//!
//! Invariants:
//! - parsing never fails: [`parse`] returns a (possibly partial) AST and all diagnostics;
//! - after an error the parser resynchronises at the next keyword or brace, leaving an
//!   [`ast::StmtKind::Error`] node; a lexer error is reported once, never again by the grammar;
//! - brace depth is bounded by a pre-pass over the tokens ([`MAX_DEPTH`]), so neither parsing
//!   nor any later recursive walk over the tree (including `Drop`) can overflow the stack;
//!   a flat list of statements is parsed by iteration, whatever its length;
//! - memory is linear in the input with a small factor: no count read from the input sizes
//!   an allocation, adjacent error nodes are merged into one, and at most
//!   [`MAX_DIAGNOSTICS`] diagnostics are reported per file;
//! - diagnostics are sorted by position (stable for ties), so the output is deterministic.

pub mod ast;
pub mod dump;
mod grammar;
pub mod keywords;
mod tokens;

pub use grammar::{MAX_DIAGNOSTICS, MAX_PARAMETER_COUNT};
pub use keywords::{ArgKind, Dialect, Group, KEYWORDS, Keyword, KeywordInfo};
pub use sdlc_lexer::lex_for_display;
pub use tokens::MAX_DEPTH;

use sdlc_diag::Diagnostic;
use sdlc_span::FileId;

/// Lexes and parses one file in Hill's dialect.
pub fn parse(file: FileId, src: &[u8]) -> (ast::Scene, Vec<Diagnostic>) {
    parse_in(file, src, Dialect::Hill)
}

/// Lexes and parses one file written in `dialect` (docs/language.md §6): only that dialect's
/// keywords are keywords.
pub fn parse_in(file: FileId, src: &[u8], dialect: Dialect) -> (ast::Scene, Vec<Diagnostic>) {
    let mut it = statements_in(file, src, dialect);
    // About one statement per 12 bytes is typical; the cap keeps a pathological input from
    // reserving gigabytes up front (capacity never written costs address space only).
    let mut stmts = Vec::with_capacity((src.len() / 12 + 1).min(1 << 22));
    for s in &mut it {
        grammar::push_merged(&mut stmts, s);
    }
    (ast::Scene { stmts }, it.finish())
}

/// The top-level statements of one file written in `dialect`, parsed one at a time as they
/// are asked for: [`parse_in`] collects them, and a consumer that does not keep them (the
/// front-end driver lowers each as it comes) never holds the whole tree. Error nodes come
/// as found: [`parse_in`] merges adjacent ones.
pub fn statements_in(file: FileId, src: &[u8], dialect: Dialect) -> Statements<'_> {
    Statements {
        file,
        parser: grammar::Parser::new(file, src, dialect),
        nested: Vec::new(),
        current: grammar::error_stmt(file, 0, 0),
    }
}

/// The iterator of [`statements_in`]; [`Statements::finish`] gives the diagnostics.
#[derive(Debug)]
pub struct Statements<'s> {
    file: FileId,
    parser: grammar::Parser<'s>,
    /// SDL1004, found as each top-level `def` is completed.
    nested: Vec<Diagnostic>,
    /// The statement [`Statements::next_ref`] handed out last (an error node before the
    /// first and after [`Statements::take_current`]).
    current: ast::Stmt,
}

impl Iterator for Statements<'_> {
    type Item = ast::Stmt;

    #[inline]
    fn next(&mut self) -> Option<ast::Stmt> {
        // Checked in place: the statement is not moved out of the `Option` and back.
        let mut next = self.parser.next_stmt();
        if let Some(s) = &mut next
            && matches!(s.kind, ast::StmtKind::Def(_))
        {
            grammar::report_nested_defs(self.file, std::slice::from_mut(s), &mut self.nested);
        }
        next
    }
}

impl Statements<'_> {
    /// The next statement, lent: the same as [`Iterator::next`], but parsed over the storage
    /// of the one before, so that a consumer that only reads each statement (the front-end
    /// driver lowers them by reference) moves no statement and allocates nothing per
    /// command. [`Statements::take_current`] keeps one instead.
    #[inline]
    pub fn next_ref(&mut self) -> Option<&ast::Stmt> {
        if !self.parser.next_stmt_into(&mut self.current) {
            return None;
        }
        if matches!(self.current.kind, ast::StmtKind::Def(_)) {
            grammar::report_nested_defs(
                self.file,
                std::slice::from_mut(&mut self.current),
                &mut self.nested,
            );
        }
        Some(&self.current)
    }

    /// Moves out the statement [`Statements::next_ref`] handed out last.
    pub fn take_current(&mut self) -> ast::Stmt {
        std::mem::replace(&mut self.current, grammar::error_stmt(self.file, 0, 0))
    }

    /// Hands back a statement this iterator gave and the caller is done with: its storage
    /// is reused for the next statements (the front-end driver lowers each statement and
    /// recycles it, so a scene without macros costs no allocation per statement).
    #[inline]
    pub fn recycle(&mut self, stmt: ast::Stmt) {
        if let ast::StmtKind::Command(c) = stmt.kind {
            self.parser.give_args(c.args);
        }
    }

    /// Parses whatever is left (dropping it), then returns every diagnostic, sorted by
    /// position, at most [`MAX_DIAGNOSTICS`] of them.
    pub fn finish(mut self) -> Vec<Diagnostic> {
        for _ in self.by_ref() {}
        let (mut diags, mut grammar) = self.parser.finish();
        diags.append(&mut grammar);
        diags.append(&mut self.nested);
        sdlc_diag::sort(&mut diags);
        if diags.len() >= MAX_DIAGNOSTICS {
            // Each stage above stopped recording at the cap; keep the first ones by position.
            diags.truncate(MAX_DIAGNOSTICS);
            if let Some(last) = diags.last_mut() {
                last.notes.push(format!(
                    "sdlc reports at most {MAX_DIAGNOSTICS} syntax diagnostics per file; \
                     the rest of the file was checked but not reported"
                ));
            }
        }
        diags
    }
}
