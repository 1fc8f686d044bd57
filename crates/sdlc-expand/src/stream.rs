//! The expander proper: an iterator over the expanded statements.

use crate::Limits;
use crate::analysis::{Analysis, Item, analyse, is_tracked, undefined};
use crate::frames::{Frame, FrameId, Frames};
use sdlc_diag::{Diagnostic, registry};
use sdlc_parser::ast::{Command, Name, Scene, Stmt, StmtKind};
use sdlc_span::Span;
use std::collections::HashSet;

/// One statement of the expanded stream: a command of the AST (borrowed, never copied) and
/// the innermost expansion that produced it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExpandedStmt<'a> {
    pub stmt: &'a Stmt,
    /// `None` for a statement written at top level.
    pub frame: Option<FrameId>,
}

impl<'a> ExpandedStmt<'a> {
    /// The command (every expanded statement is one; `def`, `use` and error nodes are gone).
    pub fn command(&self) -> Option<&'a Command> {
        match &self.stmt.kind {
            StmtKind::Command(c) => Some(c),
            _ => None,
        }
    }
}

/// One active expansion on the explicit stack: which body, where in it, under which frame.
#[derive(Clone, Copy, Debug)]
struct Level {
    def: u32,
    next: usize,
    frame: FrameId,
}

/// Why a `use` was refused.
enum Exceeded {
    Depth,
    Size,
}

/// Expands a scene lazily: iterate it for the statements, then call [`Expander::finish`] for
/// the frames and every diagnostic. Memory is the frames (one per expansion) plus a stack as
/// deep as the deepest nesting, so a consumer that does not keep the statements can lower a
/// huge expansion without holding it.
#[derive(Debug)]
pub struct Expander<'a> {
    stmts: &'a [Stmt],
    pos: usize,
    an: Analysis<'a>,
    stack: Vec<Level>,
    /// The top-level position of the `use` being expanded: definitions at or after it are
    /// not visible to the bodies it expands (late binding).
    top_pos: usize,
    frames: Frames<'a>,
    used: Vec<bool>,
    diags: Vec<Diagnostic>,
    late_reported: HashSet<Span>,
    spent: u64,
    stopped: bool,
    limit_hit: bool,
    limits: Limits,
}

impl<'a> Expander<'a> {
    pub fn new(scene: &'a Scene, limits: Limits) -> Self {
        let mut diags = Vec::new();
        let an = analyse(scene, &mut diags);
        let used = vec![false; an.defs.len()];
        Expander {
            stmts: &scene.stmts,
            pos: 0,
            an,
            stack: Vec::new(),
            top_pos: 0,
            frames: Frames::default(),
            used,
            diags,
            late_reported: HashSet::new(),
            spent: 0,
            stopped: false,
            limit_hit: false,
            limits,
        }
    }

    /// The frames created so far (a statement's frame exists once it has been yielded).
    pub fn frames(&self) -> &Frames<'a> {
        &self.frames
    }

    /// Expands whatever is left (dropping it), then returns the frames and every diagnostic,
    /// with the unused-`def` warnings last.
    pub fn finish(mut self) -> (Frames<'a>, Vec<Diagnostic>) {
        while self.next().is_some() {}
        // After a limit error many bodies were not expanded, so "unused" would be noise.
        if !self.limit_hit {
            for (d, def) in self.an.defs.iter().enumerate() {
                if !self.used[d] && !self.an.poisoned[d] {
                    self.diags.push(
                        Diagnostic::new(
                            registry::UNUSED_DEF,
                            def.name_span,
                            format!("macro `{}` is never used", def.name),
                        )
                        .with_primary_label("defined here")
                        .with_help("remove the `def`, or insert it somewhere with `use`"),
                    );
                }
            }
        }
        (self.frames, self.diags)
    }

    fn enter_top(&mut self, pos: usize, name: &'a Name) {
        let Some(d) = self.an.lookup(&name.text) else {
            self.diags
                .push(undefined(name, self.an.defs.iter().map(|d| d.name)));
            return;
        };
        let du = d as usize;
        self.used[du] = true;
        let def = &self.an.defs[du];
        if def.pos > pos {
            self.diags.push(
                Diagnostic::new(
                    registry::UNDEFINED_MACRO,
                    name.span,
                    format!("cannot find macro `{}`", name.text),
                )
                .with_primary_label("used before its definition")
                .with_label(def.name_span, format!("`{}` is defined here", def.name))
                .with_note("a `use` must come after the `def` of the macro it inserts")
                .with_help(format!("move this `use` below the `def` of `{}`", def.name)),
            );
            return;
        }
        if self.an.poisoned[du] || self.stopped {
            return;
        }
        let remaining = self.limits.max_statements.saturating_sub(self.spent);
        let cost = self.an.size[du].saturating_add(1);
        let depth = self.an.depth[du];
        let verdict = if cost <= remaining && depth <= self.limits.max_depth {
            Ok(cost)
        } else if self.an.maxreach[du] < pos {
            // Every definition the body can reach is visible: the static numbers are exact.
            Err(if depth > self.limits.max_depth {
                Exceeded::Depth
            } else {
                Exceeded::Size
            })
        } else {
            self.count_exact(d, pos, remaining)
        };
        match verdict {
            Ok(cost) => {
                self.spent = self.spent.saturating_add(cost);
                self.top_pos = pos;
                self.push_level(d, name.span, None);
            }
            Err(Exceeded::Depth) => {
                self.limit_hit = true;
                let shown = if depth > self.limits.max_depth {
                    format!("{depth} levels")
                } else {
                    format!("more than {} levels", self.limits.max_depth)
                };
                self.diags.push(
                    Diagnostic::new(
                        registry::EXPANSION_TOO_DEEP,
                        name.span,
                        format!(
                            "macro expansion too deep: `{}` nests {shown}, the limit is {}",
                            name.text, self.limits.max_depth
                        ),
                    )
                    .with_primary_label("not expanded")
                    .with_help("flatten the chain of macros that use each other"),
                );
            }
            Err(Exceeded::Size) => {
                self.limit_hit = true;
                self.stopped = true;
                let max = self.limits.max_statements;
                let msg = if cost > max {
                    let n = if cost == u64::MAX {
                        "more than 2^64".to_string()
                    } else {
                        cost.to_string()
                    };
                    format!(
                        "macro expansion too large: `{}` has an expanded size of {n}, the limit is {max}",
                        name.text
                    )
                } else {
                    format!(
                        "macro expansion too large: with `{}` the scene's expanded size passes the limit of {max}",
                        name.text
                    )
                };
                self.diags.push(
                    Diagnostic::new(registry::EXPANSION_TOO_LARGE, name.span, msg)
                        .with_primary_label("not expanded")
                        .with_note("the size counts each expanded statement and `use`, and each object or light once more per macro it is expanded from (its provenance goes into the IR)")
                        .with_note("no `use` from here on is expanded")
                        .with_help(
                            "macros that use another macro twice double in size at each level",
                        ),
                );
            }
        }
    }

    /// The exact cost of expanding `d` at top-level position `pos`, walking the bodies without
    /// producing anything, and giving up as soon as a limit is passed (so at most `remaining`
    /// steps). Only needed when a body names a definition not yet visible at `pos`.
    fn count_exact(&self, d: u32, pos: usize, remaining: u64) -> Result<u64, Exceeded> {
        if self.limits.max_depth == 0 {
            return Err(Exceeded::Depth);
        }
        let mut cost = 1u64;
        if cost > remaining {
            return Err(Exceeded::Size);
        }
        let mut stack: Vec<(u32, usize)> = vec![(d, 0)];
        while let Some(top) = stack.last_mut() {
            let (v, i) = *top;
            let Some(item) = self.an.defs.get(v as usize).and_then(|m| m.items.get(i)) else {
                stack.pop();
                continue;
            };
            top.1 += 1;
            cost += 1;
            if let Item::Stmt(stmt) = *item
                && is_tracked(stmt)
            {
                // One provenance link per enclosing expansion (see `Analysis::size`).
                cost = cost.saturating_add(stack.len() as u64);
            }
            if cost > remaining {
                return Err(Exceeded::Size);
            }
            if let Item::Use {
                target: Some(w), ..
            } = *item
            {
                let wu = w as usize;
                if !self.an.poisoned[wu] && self.an.defs[wu].pos < pos {
                    if stack.len() >= self.limits.max_depth as usize {
                        return Err(Exceeded::Depth);
                    }
                    stack.push((w, 0));
                }
            }
        }
        Ok(cost)
    }

    fn enter_nested(&mut self, name: &'a Name, target: Option<u32>, parent: FrameId) {
        // An undefined name in a body was reported once, when the body was analysed.
        let Some(w) = target else {
            return;
        };
        let wu = w as usize;
        self.used[wu] = true;
        let def = &self.an.defs[wu];
        if def.pos > self.top_pos {
            if self.late_reported.insert(name.span) {
                let outer = self.frames.outermost(Some(parent)).copied();
                let mut diag = Diagnostic::new(
                    registry::UNDEFINED_MACRO,
                    name.span,
                    format!("cannot find macro `{}`", name.text),
                )
                .with_primary_label("not defined yet when this body is expanded")
                .with_label(
                    def.name_span,
                    format!("`{}` is defined here, after the expansion", def.name),
                );
                if let Some(outer) = outer {
                    diag = diag
                        .with_label(outer.use_span, format!("`{}` is expanded here", outer.name));
                }
                self.diags.push(
                    diag.with_note(
                        "a `use` inside a body is resolved when the body is expanded, so the macro it names must be defined before that point",
                    )
                    .with_help(format!("move the `def` of `{}` up", def.name))
                    .with_expansion(self.frames.steps(Some(parent))),
                );
            }
            return;
        }
        if self.an.poisoned[wu] {
            return;
        }
        self.push_level(w, name.span, Some(parent));
    }

    fn push_level(&mut self, d: u32, use_span: Span, parent: Option<FrameId>) {
        let def = &self.an.defs[d as usize];
        let frame = self.frames.push(Frame {
            name: def.name,
            use_span,
            def_span: def.name_span,
            parent,
        });
        self.stack.push(Level {
            def: d,
            next: 0,
            frame,
        });
    }
}

impl<'a> Iterator for Expander<'a> {
    type Item = ExpandedStmt<'a>;

    fn next(&mut self) -> Option<ExpandedStmt<'a>> {
        loop {
            if let Some(level) = self.stack.last_mut() {
                let item = self
                    .an
                    .defs
                    .get(level.def as usize)
                    .and_then(|d| d.items.get(level.next))
                    .copied();
                let Some(item) = item else {
                    self.stack.pop();
                    continue;
                };
                level.next += 1;
                let frame = level.frame;
                match item {
                    Item::Stmt(stmt) => {
                        return Some(ExpandedStmt {
                            stmt,
                            frame: Some(frame),
                        });
                    }
                    Item::Use { name, target } => self.enter_nested(name, target, frame),
                }
                continue;
            }
            let stmt = self.stmts.get(self.pos)?;
            let pos = self.pos;
            self.pos += 1;
            match &stmt.kind {
                StmtKind::Command(_) => return Some(ExpandedStmt { stmt, frame: None }),
                StmtKind::Use(name) => self.enter_top(pos, name),
                StmtKind::Def(_) | StmtKind::Error => {}
            }
        }
    }
}
