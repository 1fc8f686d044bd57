//! The SDL parser: tokens to a spanned AST, with every syntax error reported.
//!
//! Invariants:
//! - parsing never fails: [`parse`] returns a (possibly partial) AST and all diagnostics;
//! - after an error the parser resynchronises at the next keyword, leaving an
//!   [`ast::StmtKind::Error`] node;
//! - brace depth is bounded by a pre-pass over the tokens, so neither parsing nor any later
//!   recursive walk over the tree can overflow the stack.

pub mod ast;
pub mod keywords;

pub use keywords::{ArgKind, Group, KEYWORDS, Keyword, KeywordInfo};

use sdlc_diag::Diagnostic;
use sdlc_span::FileId;

/// Lexes and parses one file.
pub fn parse(file: FileId, src: &[u8]) -> (ast::Scene, Vec<Diagnostic>) {
    let _ = (file, src);
    (ast::Scene::default(), Vec::new()) // written by the front-end work
}
