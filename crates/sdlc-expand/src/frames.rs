//! Provenance: the arena of expansion frames.
//!
//! Each `use` that is expanded gets one [`Frame`]; every expanded statement names the frame of
//! the innermost `use` that produced it (or none, at top level). A frame names its parent, so
//! a statement's whole chain of expansions costs one `u32` per statement plus one frame per
//! expansion, however deep the nesting.

use sdlc_diag::ExpansionStep;
use sdlc_span::Span;

/// An index into [`Frames`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(u32);

impl FrameId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One expansion: the body of `name` (defined at `def_span`, the name in its `def`) inserted
/// at `use_span` (the name in the `use`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frame<'a> {
    pub name: &'a str,
    pub use_span: Span,
    pub def_span: Span,
    /// The expansion this `use` was itself found in; `None` for a top-level `use`.
    pub parent: Option<FrameId>,
}

/// The arena. Invariant: a frame's parent has a smaller index, so following parents ends.
#[derive(Clone, Debug, Default)]
pub struct Frames<'a> {
    frames: Vec<Frame<'a>>,
}

impl<'a> Frames<'a> {
    pub(crate) fn push(&mut self, frame: Frame<'a>) -> FrameId {
        // Impossible by construction, whatever the input: the expander only names as parent a
        // `FrameId` this arena returned earlier, so its index is below the length.
        debug_assert!(frame.parent.is_none_or(|p| p.index() < self.frames.len()));
        let id = FrameId(u32::try_from(self.frames.len()).unwrap_or(u32::MAX));
        self.frames.push(frame);
        id
    }

    pub fn get(&self, id: FrameId) -> Option<&Frame<'a>> {
        self.frames.get(id.index())
    }

    pub fn len(&self) -> usize {
        self.frames.len()
    }

    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The frames from `id` outwards (innermost first).
    pub fn chain(&self, id: Option<FrameId>) -> impl Iterator<Item = &Frame<'a>> + '_ {
        let mut next = id;
        std::iter::from_fn(move || {
            let frame = self.get(next?)?;
            // Parents point strictly backwards (see the invariant), so this ends.
            next = frame.parent.filter(|p| Some(*p) < next);
            Some(frame)
        })
    }

    /// The chain as diagnostics want it (innermost first).
    pub fn steps(&self, id: Option<FrameId>) -> Vec<ExpansionStep> {
        self.chain(id)
            .map(|f| ExpansionStep {
                name: f.name.to_string(),
                use_span: f.use_span,
                def_span: f.def_span,
            })
            .collect()
    }

    /// The top-level `use` a frame descends from.
    pub fn outermost(&self, id: Option<FrameId>) -> Option<&Frame<'a>> {
        self.chain(id).last()
    }
}
