//! Booleans take the next two objects of the expanded stream (docs/language.md §2.5).
//!
//! A boolean word opens a pending entry; each finished object fills the innermost pending
//! entry's left operand, or its right one, which finishes that boolean, which is itself an
//! object for the entry below. An explicit stack, so any nesting costs no recursion; the
//! boolean node is created when its right operand is complete, so it always refers to
//! earlier nodes.

use sdlc_expand::FrameId;
use sdlc_ir::{BoolOp, Idx, Node};
use sdlc_span::Span;

/// A boolean waiting for operands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pending {
    pub op: BoolOp,
    /// The boolean word.
    pub span: Span,
    pub frame: Option<FrameId>,
    pub left: Option<Idx<Node>>,
}

/// What a finished object does to the pending stack.
#[derive(Debug, PartialEq)]
pub enum Completion {
    /// It is a top-level object.
    Object(Idx<Node>),
    /// It became the left operand of the innermost pending boolean.
    Left,
    /// It finished the innermost boolean: create `Boolean { op, left, right }`, then
    /// complete the new node in turn.
    Finish(Pending, Idx<Node>),
}

#[derive(Debug, Default)]
pub struct Booleans {
    pub pending: Vec<Pending>,
}

impl Booleans {
    pub fn open(&mut self, op: BoolOp, span: Span, frame: Option<FrameId>) {
        self.pending.push(Pending {
            op,
            span,
            frame,
            left: None,
        });
    }

    pub fn depth(&self) -> usize {
        self.pending.len()
    }

    /// Feeds a finished object; the caller loops on [`Completion::Finish`].
    pub fn complete(&mut self, node: Idx<Node>) -> Completion {
        match self.pending.last_mut() {
            None => Completion::Object(node),
            Some(p) if p.left.is_none() => {
                p.left = Some(node);
                Completion::Left
            }
            Some(_) => match self.pending.pop() {
                Some(p) => Completion::Finish(p, node),
                None => Completion::Object(node),
            },
        }
    }
}

pub fn op_of(kw: sdlc_parser::Keyword) -> Option<BoolOp> {
    use sdlc_parser::Keyword as K;
    match kw {
        K::Union => Some(BoolOp::Union),
        K::Intersection => Some(BoolOp::Intersection),
        K::Difference => Some(BoolOp::Difference),
        _ => None,
    }
}
