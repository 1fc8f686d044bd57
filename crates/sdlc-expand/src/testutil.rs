//! A throwaway whitespace parser for unit tests (the real parser lives in `sdlc-parser`):
//! words and braces, keyword arities from the keyword table, `def NAME { … }` and `use NAME`.
//! Spans are exact byte ranges, so tests can assert on them.

use sdlc_parser::ast::{Arg, ArgValue, Command, Def, Name, Scene, Stmt, StmtKind};
use sdlc_parser::{ArgKind, Keyword};
use sdlc_span::{FileId, Span};

fn tokens(src: &str) -> Vec<(&str, Span)> {
    let mut out = Vec::new();
    let b = src.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'!' {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i].is_ascii_whitespace() {
            i += 1;
        } else if b[i] == b'{' || b[i] == b'}' {
            out.push((&src[i..i + 1], Span::new(FileId(0), i as u32, i as u32 + 1)));
            i += 1;
        } else {
            let s = i;
            while i < b.len() && !b[i].is_ascii_whitespace() && !b"{}!".contains(&b[i]) {
                i += 1;
            }
            out.push((&src[s..i], Span::new(FileId(0), s as u32, i as u32)));
        }
    }
    out
}

pub fn parse(src: &str) -> Scene {
    let toks = tokens(src);
    let mut i = 0;
    let mut top = Vec::new();
    let mut body: Option<(Vec<Stmt>, Span, Name, Span)> = None;
    while i < toks.len() {
        let (w, sp) = toks[i];
        i += 1;
        if w == "}" {
            if let Some((b, def_span, name, open)) = body.take() {
                let span = def_span.to(sp);
                top.push(Stmt {
                    kind: StmtKind::Def(Box::new(Def {
                        def_span,
                        name,
                        open,
                        body: b,
                        close: Some(sp),
                    })),
                    span,
                });
            }
            continue;
        }
        let stmt = if w == "def" {
            let (n, nsp) = toks[i];
            let (_, open) = toks[i + 1];
            i += 2;
            body = Some((
                Vec::new(),
                sp,
                Name {
                    text: n.into(),
                    span: nsp,
                },
                open,
            ));
            continue;
        } else if w == "use" {
            let (n, nsp) = toks[i];
            i += 1;
            Stmt {
                kind: StmtKind::Use(Name {
                    text: n.into(),
                    span: nsp,
                }),
                span: sp.to(nsp),
            }
        } else {
            let kw = Keyword::from_name(w).unwrap_or_else(|| panic!("not a keyword: {w}"));
            let mut args = Vec::new();
            let mut end = sp;
            for kind in kw.info().args {
                let count = match kind {
                    ArgKind::CountedF => {
                        let n: f64 = toks[i].0.parse().unwrap_or(0.0);
                        n as usize + 1
                    }
                    _ => 1,
                };
                for _ in 0..count {
                    let (a, asp) = toks[i];
                    i += 1;
                    end = asp;
                    let value = match kind {
                        ArgKind::W => ArgValue::Word,
                        _ => ArgValue::Number(
                            a.replace('–', "-")
                                .parse()
                                .unwrap_or_else(|_| panic!("bad number {a}")),
                        ),
                    };
                    args.push(Arg { value, span: asp });
                }
            }
            Stmt {
                kind: StmtKind::Command(Command {
                    keyword: kw,
                    keyword_span: sp,
                    args,
                }),
                span: sp.to(end),
            }
        };
        match &mut body {
            Some((b, ..)) => b.push(stmt),
            None => top.push(stmt),
        }
    }
    Scene { stmts: top }
}
