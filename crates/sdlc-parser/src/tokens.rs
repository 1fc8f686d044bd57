//! From lexer tokens to parser tokens, one at a time as the parser asks: keywords are classified, lexer problems
//! become diagnostics (once: the token itself becomes [`Kind::Bad`], which the grammar skips
//! silently), `}` is marked matched or stray, and brace depth is capped.
//!
//! The depth cap exists because nesting is the only thing that makes the parser (and every
//! later walk over the tree, including `Drop`) recurse: a `{` deeper than [`MAX_DEPTH`] is
//! reported and everything up to its matching `}` (or the end of the file) becomes one
//! [`Kind::Bad`] token, so no input can nest deeper than the cap.

use crate::grammar::MAX_DIAGNOSTICS;
use crate::keywords::{Dialect, Keyword};
use sdlc_diag::{Applicability, Diagnostic, registry};
use sdlc_lexer::{LexError, Piece, Token};
use sdlc_span::{FileId, Span};

/// The deepest `{` nesting the parser accepts. Real scenes nest 1 deep (a `def` body); the
/// cap only has to stop pathological inputs, and it keeps recursion shallow.
pub const MAX_DEPTH: u32 = 64;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Kw(Keyword),
    /// A word that is not a keyword and not a number.
    Word,
    /// A number; its value is in [`Tok::value`].
    Num,
    LBrace,
    /// A `}` that closes an earlier `{`.
    RBrace,
    /// A `}` with no `{` open: reported by the grammar as SDL0008.
    StrayRBrace,
    /// Already reported (a lexer error, or a region cut by the depth cap): skipped silently.
    Bad,
}

/// A parser token with its byte span (carried in the token so that peeking gives the span)
/// and, for a number, its value as the lexer read it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tok {
    pub kind: Kind,
    pub start: u32,
    pub end: u32,
    /// The value of a [`Kind::Num`] token (0 for every other kind).
    pub value: f64,
}

impl Tok {
    fn new(kind: Kind, start: u32, end: u32) -> Self {
        Tok {
            kind,
            start,
            end,
            value: 0.0,
        }
    }
}

/// The parser's tokens, made from the lexer's one at a time (so no token vector is built):
/// only the keywords of `dialect` are keywords, other words are [`Kind::Word`]; lexer
/// problems become diagnostics in [`Tokens::diags`].
#[derive(Debug)]
pub(crate) struct Tokens<'s> {
    file: FileId,
    src: &'s [u8],
    dialect: Dialect,
    lexer: sdlc_lexer::Lexer<'s>,
    depth: u32,
    /// The end of the last token the lexer gave.
    last_end: u32,
    /// The diagnostics of the lexer's problems and of the depth cap, in source order.
    pub diags: Vec<Diagnostic>,
}

impl<'s> Tokens<'s> {
    pub fn new(file: FileId, src: &'s [u8], dialect: Dialect) -> Self {
        Tokens {
            file,
            src,
            dialect,
            lexer: sdlc_lexer::Lexer::new(src),
            depth: 0,
            last_end: 0,
            diags: Vec::new(),
        }
    }

    /// Skips the region of a `{` past the depth cap, which starts at `cut_start`: everything
    /// up to its matching `}` (or the end of the file) becomes one [`Kind::Bad`] token.
    fn cut(&mut self, cut_start: u32) -> Tok {
        let mut inner = 1u32;
        for (tok, range) in self.lexer.by_ref() {
            self.last_end = range.end;
            match tok {
                Token::LBrace => inner += 1,
                Token::RBrace => {
                    inner -= 1;
                    if inner == 0 {
                        return Tok::new(Kind::Bad, cut_start, range.end);
                    }
                }
                _ => {}
            }
        }
        Tok::new(Kind::Bad, cut_start, self.last_end)
    }

    // The rare cases, out of line so that `next` stays small.

    /// A number written with a typographic minus of `dash` bytes at `start`.
    #[cold]
    #[inline(never)]
    fn dash(&mut self, start: u32, dash: u8) {
        if self.diags.len() < MAX_DIAGNOSTICS {
            self.diags
                .push(typographic_minus(self.file, self.src, start, dash));
        }
    }

    /// A `{` past the depth cap: reported, and its whole region cut.
    #[cold]
    #[inline(never)]
    fn too_deep(&mut self, start: u32, end: u32) -> Tok {
        let span = Span::new(self.file, start, end);
        self.diags.push(
            Diagnostic::new(
                registry::NESTING_TOO_DEEP,
                span,
                format!("braces nested more than {MAX_DEPTH} deep"),
            )
            .with_primary_label("this `{` is too deep")
            .with_note(
                "everything up to the matching `}` is skipped; \
                 a `def` body cannot contain braces anyway",
            ),
        );
        self.cut(start)
    }

    /// A word the lexer refused.
    #[cold]
    #[inline(never)]
    fn bad(&mut self, start: u32, end: u32, e: LexError) {
        if self.diags.len() < MAX_DIAGNOSTICS {
            self.diags
                .push(lex_error(self.file, self.src, start, end, e));
        }
    }
}

impl Iterator for Tokens<'_> {
    type Item = Tok;

    #[inline]
    fn next(&mut self) -> Option<Tok> {
        let (piece, range) = self.lexer.next_piece()?;
        let (start, end) = (range.start, range.end);
        self.last_end = end;
        let tok = match piece {
            Piece::Word(word) => {
                // A keyword is ASCII letters (a test holds the table to it): it is looked up
                // before `classify` scans the word, which then cannot be a number, an error
                // or anything but a plain word. Words of number form skip the lookup.
                if !matches!(word.first(), Some(b'0'..=b'9' | b'+' | b'-' | b'.'))
                    && let Some(kw) = Keyword::from_bytes_in(word, self.dialect)
                {
                    return Some(Tok::new(Kind::Kw(kw), start, end));
                }
                sdlc_lexer::classify(word)
            }
            Piece::LBrace => Token::LBrace,
            Piece::RBrace => Token::RBrace,
        };
        let mut value = 0.0;
        let kind = match tok {
            Token::Word => Kind::Word,
            Token::Number { value: v, dash } => {
                if dash > 0 {
                    self.dash(start, dash);
                }
                value = v;
                Kind::Num
            }
            Token::LBrace => {
                if self.depth >= MAX_DEPTH {
                    return Some(self.too_deep(start, end));
                }
                self.depth += 1;
                Kind::LBrace
            }
            Token::RBrace => {
                if self.depth > 0 {
                    self.depth -= 1;
                    Kind::RBrace
                } else {
                    Kind::StrayRBrace
                }
            }
            Token::Error(e) => {
                self.bad(start, end, e);
                Kind::Bad
            }
        };
        Some(Tok {
            kind,
            start,
            end,
            value,
        })
    }
}

fn typographic_minus(file: FileId, src: &[u8], start: u32, dash: u8) -> Diagnostic {
    let span = Span::new(file, start, start + u32::from(dash));
    let which = match src.get(span.range()) {
        Some(b"\xe2\x80\x93") => "U+2013 EN DASH",
        Some(b"\xe2\x88\x92") => "U+2212 MINUS SIGN",
        _ => "the Windows-1252 en dash byte 0x96",
    };
    Diagnostic::new(
        registry::TYPOGRAPHIC_MINUS,
        span,
        "typographic dash used as a minus sign",
    )
    .with_primary_label(format!("this is {which}, read as `-`"))
    .with_help("write an ASCII `-`")
    .with_fix(
        "replace the dash with `-`",
        span,
        "-",
        Applicability::MachineApplicable,
    )
}

fn lex_error(file: FileId, src: &[u8], start: u32, end: u32, e: LexError) -> Diagnostic {
    match e {
        LexError::NonAscii { offset, len } => {
            let at = start.saturating_add(offset).min(end);
            let span = Span::new(file, at, at.saturating_add(u32::from(len)).min(end));
            let bytes = src.get(span.range()).unwrap_or(&[]);
            let what = match std::str::from_utf8(bytes)
                .ok()
                .and_then(|s| s.chars().next())
            {
                Some(c) => format!("non-ASCII character `{c}` (U+{:04X})", c as u32),
                None => format!("byte 0x{:02X}", bytes.first().copied().unwrap_or(0)),
            };
            let mut d = Diagnostic::new(
                registry::INVALID_CHARACTER,
                span,
                format!("invalid {what} outside a comment"),
            )
            .with_primary_label("SDL is ASCII outside comments");
            if matches!(
                bytes,
                b"\xe2\x80\x93" | b"\xe2\x88\x92" | b"\x96" | b"\xe2\x80\x94"
            ) {
                d = d.with_help(
                    "a typographic dash is read as a minus only directly before an unsigned number",
                );
            }
            d
        }
        LexError::NotFinite => Diagnostic::new(
            registry::NUMBER_NOT_FINITE,
            Span::new(file, start, end),
            "number too large to represent",
        )
        .with_primary_label("this overflows a 64-bit float")
        .with_help("the largest finite number is about 1.8e308"),
    }
}
