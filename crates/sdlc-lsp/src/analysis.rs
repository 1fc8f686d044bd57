//! What the server knows about one document's syntax: its tokens, its AST, its macros and
//! their uses, and what is at a given offset. Built from the parser on each change (it is the
//! fuzzed front end, so any text is fine).

use sdlc_lexer::Token;
use sdlc_parser::ast::{Scene, Stmt, StmtKind};
use sdlc_parser::{Dialect, Keyword};
use sdlc_span::FileId;
use std::ops::Range;

/// A `def`.
#[derive(Debug, Clone)]
pub struct MacroDef {
    pub name: String,
    /// The name in `def NAME`.
    pub name_span: Range<usize>,
    /// The whole `def` statement.
    pub span: Range<usize>,
    /// The keywords of the body's statements, in order.
    pub body: Vec<Keyword>,
    /// The body's `use`s.
    pub body_uses: Vec<String>,
}

/// A `use NAME`.
#[derive(Debug, Clone)]
pub struct MacroUse {
    pub name: String,
    pub span: Range<usize>,
}

/// A command, for hover on its arguments and for document symbols.
#[derive(Debug, Clone)]
pub struct CommandAt {
    pub keyword: Keyword,
    pub keyword_span: Range<usize>,
    pub args: Vec<Range<usize>>,
    pub span: Range<usize>,
}

#[derive(Debug)]
pub struct Analysis {
    pub tokens: Vec<(Token, Range<u32>)>,
    pub scene: Scene,
    pub defs: Vec<MacroDef>,
    pub uses: Vec<MacroUse>,
    pub commands: Vec<CommandAt>,
    pub dialect: Dialect,
}

fn r(s: sdlc_span::Span) -> Range<usize> {
    s.start as usize..s.end as usize
}

impl Analysis {
    pub fn new(text: &[u8], dialect: Dialect) -> Self {
        let tokens = sdlc_lexer::lex(text);
        let (scene, _) = sdlc_parser::parse_in(FileId(0), text, dialect);
        let mut a = Analysis {
            tokens,
            scene: Scene::default(),
            defs: Vec::new(),
            uses: Vec::new(),
            commands: Vec::new(),
            dialect,
        };
        // Iterative: the parser bounds brace depth, and nested defs are errors anyway.
        let mut stack: Vec<&[Stmt]> = vec![&scene.stmts];
        while let Some(list) = stack.pop() {
            for s in list {
                match &s.kind {
                    StmtKind::Command(c) => a.commands.push(CommandAt {
                        keyword: c.keyword,
                        keyword_span: r(c.keyword_span),
                        args: c.args.iter().map(|x| r(x.span)).collect(),
                        span: r(s.span),
                    }),
                    StmtKind::Use(n) => a.uses.push(MacroUse {
                        name: n.text.to_string(),
                        span: r(n.span),
                    }),
                    StmtKind::Def(d) => {
                        let mut body = Vec::new();
                        let mut body_uses = Vec::new();
                        for b in &d.body {
                            match &b.kind {
                                StmtKind::Command(c) => body.push(c.keyword),
                                StmtKind::Use(n) => {
                                    body.push(Keyword::Use);
                                    body_uses.push(n.text.to_string());
                                }
                                StmtKind::Def(_) => body.push(Keyword::Def),
                                StmtKind::Error => {}
                            }
                        }
                        a.defs.push(MacroDef {
                            name: d.name.text.to_string(),
                            name_span: r(d.name.span),
                            span: r(s.span),
                            body,
                            body_uses,
                        });
                        stack.push(&d.body);
                    }
                    StmtKind::Error => {}
                }
            }
        }
        a.defs.sort_by_key(|d| d.span.start);
        a.uses.sort_by_key(|u| u.span.start);
        a.commands.sort_by_key(|c| c.span.start);
        a.scene = scene;
        a
    }

    /// The top-level `def` whose statement holds `offset` (defs do not nest, and are sorted).
    pub fn def_around(&self, offset: usize) -> Option<usize> {
        let i = self
            .defs
            .partition_point(|d| d.span.start < offset)
            .checked_sub(1)?;
        let d = self.defs.get(i)?;
        (offset < d.span.end).then_some(i)
    }

    /// The token whose bytes hold `offset` (or end at it), if any.
    pub fn token_at(&self, offset: usize) -> Option<(Token, Range<usize>)> {
        let i = self
            .tokens
            .partition_point(|(_, s)| (s.end as usize) < offset);
        let (t, s) = self.tokens.get(i)?;
        let s = s.start as usize..s.end as usize;
        (s.start <= offset && offset <= s.end).then_some((*t, s))
    }

    /// The macro name (of a `def` or a `use`) at `offset`, with its span.
    pub fn macro_at(&self, offset: usize) -> Option<(String, Range<usize>)> {
        let inside = |s: &Range<usize>| s.start <= offset && offset <= s.end;
        self.defs
            .iter()
            .find(|d| inside(&d.name_span))
            .map(|d| (d.name.clone(), d.name_span.clone()))
            .or_else(|| {
                self.uses
                    .iter()
                    .find(|u| inside(&u.span))
                    .map(|u| (u.name.clone(), u.span.clone()))
            })
    }

    /// Every span naming macro `name`: its `def`s and its `use`s, in source order.
    pub fn occurrences(&self, name: &str, include_defs: bool) -> Vec<Range<usize>> {
        let mut out: Vec<Range<usize>> = self
            .uses
            .iter()
            .filter(|u| u.name == name)
            .map(|u| u.span.clone())
            .collect();
        if include_defs {
            out.extend(
                self.defs
                    .iter()
                    .filter(|d| d.name == name)
                    .map(|d| d.name_span.clone()),
            );
        }
        out.sort_by_key(|s| s.start);
        out
    }

    /// The command whose keyword or arguments hold `offset`, and which argument (if any).
    pub fn command_at(&self, offset: usize) -> Option<(&CommandAt, Option<usize>)> {
        let i = self
            .commands
            .partition_point(|c| c.span.start <= offset)
            .checked_sub(1)?;
        // Commands inside a def body are sorted too; the innermost is the latest start.
        let c = self.commands.get(i)?;
        if offset > c.span.end {
            return None;
        }
        if c.keyword_span.start <= offset && offset <= c.keyword_span.end {
            return Some((c, None));
        }
        let arg = c
            .args
            .iter()
            .position(|a| a.start <= offset && offset <= a.end)?;
        Some((c, Some(arg)))
    }
}
