//! The SDL parser: tokens to a spanned AST, with every syntax error reported.
//!
//! Pipeline: [`sdlc_lexer`] splits the bytes; `tokens` classifies words (keyword lookup is a
//! compile-time hash table, [`Keyword::from_bytes`]), turns lexer problems into diagnostics,
//! marks each `}` matched or stray and caps brace depth; `grammar` (chumsky) builds the
//! statements, checking each command's arguments against its row in the keyword table.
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

use chumsky::Parser;
use sdlc_diag::Diagnostic;
use sdlc_span::FileId;

/// Lexes and parses one file in Hill's dialect.
pub fn parse(file: FileId, src: &[u8]) -> (ast::Scene, Vec<Diagnostic>) {
    parse_in(file, src, Dialect::Hill)
}

/// Lexes and parses one file written in `dialect` (docs/language.md §6): only that dialect's
/// keywords are keywords.
pub fn parse_in(file: FileId, src: &[u8], dialect: Dialect) -> (ast::Scene, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let toks = tokens::tokens(file, src, dialect, &mut diags);
    let mut state = grammar::State::new(file, src);
    state.dialect = dialect;
    // At most one statement per two tokens is typical; the cap keeps a pathological input
    // (millions of one-byte tokens) from reserving gigabytes up front.
    state.stmt_hint = (toks.len() / 2 + 1).min(1 << 22);
    let result = grammar::scene().parse_with_state(toks.as_slice(), &mut state);
    // The grammar is total (every token starts a statement that cannot fail after its first
    // token), so there is always an output; `unwrap_or_default` only keeps this panic-free.
    let mut stmts = result.into_output().unwrap_or_default();
    diags.append(&mut state.diags);
    if state.nested_def_seen {
        grammar::report_nested_defs(file, &mut stmts, &mut diags);
    }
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
    (ast::Scene { stmts }, diags)
}
