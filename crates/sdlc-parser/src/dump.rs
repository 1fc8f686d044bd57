//! A compact, readable text form of the AST, one statement per line, for snapshots and for
//! debugging (`Debug` of the tree is far too verbose to review).
//!
//! ```text
//! 0..15 translate 1.0 2.0 3.0
//! 16..40 def jack {
//!   27..31 push
//!   32..38 mesh "a.3vn"
//! }
//! 41..49 use jack
//! 50..57 error
//! ```
//!
//! and for a body with no `}`:
//!
//! ```text
//! 0..12 def x {
//!   8..12 cube
//! <unterminated>
//! ```
//!
//! Words print as written, numbers with Rust's shortest round-trip form (`{:?}`), spans as
//! byte ranges. Nesting is bounded by the parser's depth cap, so the recursion is bounded.

use crate::ast::{ArgValue, Scene, Stmt, StmtKind};
use std::fmt::Write;

/// Dumps a scene parsed from `src` (words are read from it).
pub fn dump(scene: &Scene, src: &[u8]) -> String {
    let mut out = String::new();
    for s in &scene.stmts {
        stmt(&mut out, src, s, 0);
    }
    out
}

fn stmt(out: &mut String, src: &[u8], s: &Stmt, indent: usize) {
    let pad = "  ".repeat(indent);
    let _ = write!(out, "{pad}{} ", s.span);
    match &s.kind {
        StmtKind::Command(c) => {
            out.push_str(c.keyword.name());
            for a in &c.args {
                match &a.value {
                    ArgValue::Number(n) => {
                        let _ = write!(out, " {n:?}");
                    }
                    ArgValue::Word => {
                        let _ = write!(out, " {:?}", a.word(src).unwrap_or(""));
                    }
                }
            }
            out.push('\n');
        }
        StmtKind::Use(n) => {
            let _ = writeln!(out, "use {}", n.text);
        }
        StmtKind::Def(d) => {
            let _ = writeln!(out, "def {} {{", d.name.text);
            for b in &d.body {
                stmt(out, src, b, indent + 1);
            }
            match d.close {
                Some(_) => {
                    let _ = writeln!(out, "{pad}}}");
                }
                None => {
                    let _ = writeln!(out, "{pad}<unterminated>");
                }
            }
        }
        StmtKind::Error => out.push_str("error\n"),
    }
}
