//! The SDL formatter behind `sdlc fmt` and the language server's formatting requests.
//!
//! The style is written down in docs/formatting.md. In short: the formatter only ever changes
//! whitespace. Every token is copied byte for byte (so numbers stay exactly as written), every
//! comment stays on its line, and the user's line breaks between statements are kept; what
//! changes is the indentation (two spaces per open `def` body and per open `push`), the
//! spacing inside a line (one space between tokens and before a trailing comment), trailing
//! whitespace, runs of blank lines (at most one; none at the start or end) and the final
//! newline.
//!
//! Invariants:
//! - a file with syntax errors (lexer or parser errors, in the given dialect) is not
//!   formatted: [`format`] returns the errors and the caller leaves the file as it is;
//! - the token sequence of the output equals that of the input (same bytes, same kinds), so
//!   the lowered IR (without origins) is unchanged;
//! - formatting is idempotent: `format(format(x)) == format(x)`;
//! - the work and the output are linear in the input: indentation is capped at
//!   [`MAX_INDENT`] levels, so no input can make a line grow without bound.

use sdlc_diag::Diagnostic;
use sdlc_lexer::Token;
use sdlc_parser::ast::{Stmt, StmtKind};
use sdlc_parser::{Dialect, Keyword};
use sdlc_span::FileId;

/// Spaces per indentation level.
pub const INDENT: usize = 2;
/// Deepest indentation, in levels: deeper nesting is indented as this deep.
pub const MAX_INDENT: usize = 32;

/// The formatted text of a file, line by line, so that a range of lines can be formatted on
/// its own (the language server's range formatting).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lines {
    /// One entry per line of the input (the text after the last `\n` counts as a line when it
    /// is not empty): the line's formatted text without its line ending, or `None` when the
    /// line is dropped (a blank line at the start or the end, or the second of two blank
    /// lines).
    pub lines: Vec<Option<Vec<u8>>>,
    /// The line ending of the output: `\r\n` when the input's first line ends so, else `\n`.
    pub newline: &'static [u8],
}

impl Lines {
    /// The whole formatted file: every kept line followed by the line ending (an empty file
    /// when no line is kept).
    pub fn text(&self) -> Vec<u8> {
        self.text_of(0..self.lines.len())
    }

    /// The formatted text of input lines `range` (each kept line with its line ending).
    pub fn text_of(&self, range: std::ops::Range<usize>) -> Vec<u8> {
        let mut out = Vec::new();
        for line in self.lines.get(range).unwrap_or(&[]).iter().flatten() {
            out.extend_from_slice(line);
            out.extend_from_slice(self.newline);
        }
        out
    }
}

/// Formats `src` written in `dialect`. `Err` holds the syntax errors (and only errors) when
/// there are any; the file is then left alone.
pub fn format(src: &[u8], dialect: Dialect) -> Result<Vec<u8>, Vec<Diagnostic>> {
    format_lines(src, dialect).map(|l| l.text())
}

/// [`format`], line by line.
pub fn format_lines(src: &[u8], dialect: Dialect) -> Result<Lines, Vec<Diagnostic>> {
    let (ast, diags) = sdlc_parser::parse_in(FileId::default(), src, dialect);
    let errors: Vec<Diagnostic> = diags.into_iter().filter(Diagnostic::is_error).collect();
    if !errors.is_empty() {
        return Err(errors);
    }
    let mut roles = Vec::new();
    collect_roles(&ast.stmts, &mut roles);
    roles.sort_unstable_by_key(|&(at, _)| at);
    Ok(layout(src, &roles))
}

/// What a token starting a statement does to the indentation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// The first token of any other statement.
    Start,
    /// The `push` keyword of a statement.
    Push,
    /// The `pop` keyword of a statement.
    Pop,
}

/// The byte offset of the first token of every statement, `def` bodies included. The AST of
/// an error-free file is at most two levels deep (nested `def`s are errors), and the parser
/// bounds brace depth anyway; the walk uses an explicit stack all the same.
fn collect_roles(stmts: &[Stmt], out: &mut Vec<(u32, Role)>) {
    let mut stack: Vec<&[Stmt]> = vec![stmts];
    while let Some(list) = stack.pop() {
        for s in list {
            let role = match &s.kind {
                StmtKind::Command(c) if c.keyword == Keyword::Push => Role::Push,
                StmtKind::Command(c) if c.keyword == Keyword::Pop => Role::Pop,
                _ => Role::Start,
            };
            out.push((s.span.start, role));
            if let StmtKind::Def(d) = &s.kind {
                stack.push(&d.body);
            }
        }
    }
}

/// One open `def` body.
#[derive(Clone, Copy, Debug)]
struct Frame {
    /// Indentation of the statements in the body (before `push`es).
    base: usize,
    /// Open `push`es in this body.
    pushes: usize,
    /// Indentation of the line that closes the body with `}`.
    close: usize,
}

impl Frame {
    fn depth(&self) -> usize {
        self.base + self.pushes
    }
}

/// Lays `src` out line by line. `roles` are sorted by offset.
fn layout(src: &[u8], roles: &[(u32, Role)]) -> Lines {
    let tokens = sdlc_lexer::lex(src);
    let newline: &'static [u8] = match src.iter().position(|&b| b == b'\n') {
        Some(i) if i > 0 && src.get(i - 1) == Some(&b'\r') => b"\r\n",
        _ => b"\n",
    };
    let role_at = |at: u32| {
        roles
            .binary_search_by_key(&at, |&(a, _)| a)
            .ok()
            .and_then(|i| roles.get(i))
            .map(|&(_, r)| r)
    };

    let mut frames = vec![Frame {
        base: 0,
        pushes: 0,
        close: 0,
    }];
    // Indentation of the line where the statement being laid out started.
    let mut stmt_indent = 0usize;
    let mut next_token = 0usize;
    let mut lines: Vec<Option<Vec<u8>>> = Vec::new();
    let mut start = 0usize;
    while start < src.len() {
        let end = src[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(src.len(), |i| start + i);
        let line = &src[start..end];
        // Tokens never contain `!`, so the first one on the line starts its comment.
        let comment_at = line.iter().position(|&b| b == b'!').map(|i| start + i);
        let limit = comment_at.unwrap_or(end);
        let first = next_token;
        while tokens
            .get(next_token)
            .is_some_and(|(_, s)| (s.start as usize) < limit)
        {
            next_token += 1;
        }
        let line_tokens = tokens.get(first..next_token).unwrap_or(&[]);

        let top = frames.last().copied().unwrap_or(Frame {
            base: 0,
            pushes: 0,
            close: 0,
        });
        let indent = match line_tokens.first() {
            None => top.depth(),
            Some((Token::RBrace, _)) => top.close,
            Some((Token::LBrace, _)) => top.depth(),
            Some((_, s)) => match role_at(s.start) {
                Some(Role::Pop) => top.depth().saturating_sub(usize::from(top.pushes > 0)),
                Some(_) => top.depth(),
                None => stmt_indent + 1,
            },
        };

        let mut out = Vec::new();
        if !line_tokens.is_empty() || comment_at.is_some() {
            out.resize(indent.min(MAX_INDENT) * INDENT, b' ');
        }
        for (i, (tok, span)) in line_tokens.iter().enumerate() {
            if i > 0 {
                out.push(b' ');
            }
            out.extend_from_slice(
                src.get(span.start as usize..span.end as usize)
                    .unwrap_or(&[]),
            );
            match tok {
                Token::LBrace => {
                    let close = stmt_indent;
                    frames.push(Frame {
                        base: close + 1,
                        pushes: 0,
                        close,
                    });
                }
                Token::RBrace => {
                    if frames.len() > 1 {
                        frames.pop();
                    }
                    stmt_indent = frames.last().map_or(0, |f| f.close);
                }
                _ => {
                    let role = role_at(span.start);
                    if let Some(f) = frames.last_mut() {
                        match role {
                            Some(Role::Start) => stmt_indent = f.depth(),
                            Some(Role::Push) => {
                                stmt_indent = f.depth();
                                f.pushes += 1;
                            }
                            Some(Role::Pop) => {
                                f.pushes = f.pushes.saturating_sub(1);
                                stmt_indent = f.depth();
                            }
                            None => {}
                        }
                    }
                }
            }
        }
        if let Some(c) = comment_at {
            if !line_tokens.is_empty() {
                out.push(b' ');
            }
            let text = &src[c..end];
            let kept = text
                .iter()
                .rposition(|b| !matches!(b, b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c'))
                .map_or(0, |i| i + 1);
            out.extend_from_slice(&text[..kept]);
        }
        lines.push(Some(out));
        start = end + 1;
    }

    // Blank lines: none at the start or the end, at most one in a row.
    let mut previous_blank = true;
    for line in &mut lines {
        let blank = line.as_ref().is_some_and(Vec::is_empty);
        if blank && previous_blank {
            *line = None;
        }
        if line.is_some() {
            previous_blank = blank;
        }
    }
    for line in lines.iter_mut().rev() {
        match line {
            Some(l) if l.is_empty() => *line = None,
            Some(_) => break,
            None => {}
        }
    }
    Lines { lines, newline }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(src: &str) -> String {
        let out = format(src.as_bytes(), Dialect::Hill).expect("no syntax errors");
        String::from_utf8(out).expect("utf-8")
    }

    #[test]
    fn indents_def_bodies_and_push_blocks() {
        insta::assert_snapshot!(fmt("def L{pop}def jack{ push use L\ntranslate 1 0 0 cube!note\n}push use jack\n\n\n\nsphere   ! x  \r\npop\n\n"), @r"
        def L { pop } def jack { push use L
            translate 1 0 0 cube !note
        } push use jack

          sphere ! x
        pop
        ");
    }

    #[test]
    fn continuation_lines_are_indented_once() {
        insta::assert_snapshot!(fmt("light 1 2 3\n1 1 1\npush\ncamera 1 2 3\n4 5 6\n7 8 9 40\npop\n"), @r"
        light 1 2 3
          1 1 1
        push
          camera 1 2 3
            4 5 6
            7 8 9 40
        pop
        ");
    }

    #[test]
    fn syntax_errors_leave_the_file_alone() {
        assert!(format(b"sphere 1 2 3 }", Dialect::Hill).is_err());
        assert!(format(b"extrude a.dat", Dialect::Hill).is_err());
        assert!(format(b"extrude a.dat", Dialect::Ece660).is_ok());
    }

    #[test]
    fn crlf_stays_crlf_and_empty_stays_empty() {
        assert_eq!(fmt("sphere\r\n  cube\r\n"), "sphere\r\ncube\r\n");
        assert_eq!(fmt(""), "");
        assert_eq!(fmt("\n\n  \n"), "");
        assert_eq!(fmt("! only"), "! only\n");
    }

    #[test]
    fn an_unbalanced_def_body_does_not_leak_its_pushes() {
        assert_eq!(
            fmt("def a {\npush\nsphere\n}\ncube\n"),
            "def a {\n  push\n    sphere\n}\ncube\n"
        );
    }

    #[test]
    fn deep_nesting_is_capped() {
        let src = "push\n".repeat(100) + "sphere\n";
        let out = fmt(&src);
        let last = out.lines().last().unwrap_or_default();
        assert_eq!(last.len(), MAX_INDENT * INDENT + "sphere".len());
    }
}
