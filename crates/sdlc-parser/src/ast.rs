//! The spanned syntax tree.
//!
//! A scene is a flat list of statements. `push`/`pop` are ordinary statements (the stack is the
//! lowering's business) and booleans are statements without operands: their operands are the
//! next two objects of the *expanded* statement stream, resolved by lowering. The only nesting
//! is a `def` body, whose depth is bounded by the parser's brace-depth pre-pass, so every
//! recursive walk over the tree is bounded.

use crate::keywords::Keyword;
use sdlc_span::Span;

/// A parsed scene file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    pub stmts: Vec<Stmt>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    /// From the first token of the statement to the end of its last argument.
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    /// Any keyword of the table other than `def` and `use`, with its arguments checked
    /// against the keyword's signature (numbers are numbers, words are words).
    Command(Command),
    /// `def NAME { body }`.
    /// Boxed: a `def` is rare, and keeping it inline would double every statement's size.
    Def(Box<Def>),
    /// `use NAME`.
    Use(Name),
    /// What error recovery skipped; a diagnostic was reported for it.
    Error,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    pub keyword: Keyword,
    pub keyword_span: Span,
    /// Exactly the arguments of the keyword's signature, in order, with the kinds it names
    /// (the parser turns any mismatch into an error node instead). For `parameters`
    /// (`CountedF`) this is the count followed by exactly that many numbers.
    pub args: Vec<Arg>,
}

/// An argument: `Copy`, owning nothing, so that a command's argument vector is emptied
/// (and handed back to the parser, `Statements::recycle`) without a walk over it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arg {
    pub value: ArgValue,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArgValue {
    /// `F` and `N` arguments (an `N` is kept as written; lowering truncates toward zero).
    Number(f64),
    /// `W` arguments: file and macro names, as written: the source bytes at the argument's
    /// span (ASCII, checked by the lexer), which [`Arg::word`] gives.
    Word,
}

impl Arg {
    pub fn number(&self) -> Option<f64> {
        match self.value {
            ArgValue::Number(n) => Some(n),
            ArgValue::Word => None,
        }
    }

    /// The text of a `W` argument; `src` is the source the statement was parsed from.
    /// `None` for a number, or (never for the parser's statements) a span outside `src` or
    /// bytes that are not UTF-8.
    pub fn word<'s>(&self, src: &'s [u8]) -> Option<&'s str> {
        match self.value {
            ArgValue::Word => src
                .get(self.span.range())
                .and_then(|b| std::str::from_utf8(b).ok()),
            ArgValue::Number(_) => None,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Name {
    pub text: Box<str>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Def {
    pub def_span: Span,
    pub name: Name,
    /// The `{`.
    pub open: Span,
    pub body: Vec<Stmt>,
    /// The `}`; `None` when the body is unterminated (an error was reported).
    pub close: Option<Span>,
}

#[cfg(test)]
mod tests {
    /// The AST dominates the front end's memory (about one statement per 30 source bytes), so
    /// its size is part of the design: keep rare variants boxed.
    #[test]
    fn statements_stay_small() {
        assert!(
            size_of::<super::Stmt>() <= 56,
            "{}",
            size_of::<super::Stmt>()
        );
    }
}
