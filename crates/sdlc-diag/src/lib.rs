//! Diagnostics: one data model for every stage, the registry of stable codes, and renderers.
//!
//! Every stage of sdlc keeps its own error enum and converts it to a [`Diagnostic`] at its
//! edge. A diagnostic has a stable [`Code`] (`SDL` + four digits, with a kebab-case name, one
//! row in [`registry::CODES`] and one page in `codes/SDLnnnn.md`), a severity, a message in
//! rustc's style (lowercase, no full stop, identifiers in backticks), labelled spans (exactly
//! one primary), notes, help and optional machine-applicable fixes, plus the macro expansion
//! chain that produced the statement it is about.
//!
//! Invariants:
//! - a code is never reused once retired; [`registry::lookup`] is total over the table;
//! - rendering never panics, whatever the spans (out-of-range spans are clamped).

mod model;
pub mod registry;
pub mod render;
pub mod suggest;

pub use model::*;
pub use registry::{Code, CodeInfo};
