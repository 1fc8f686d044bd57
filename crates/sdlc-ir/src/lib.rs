//! The scene IR: the contract between the front end and every back end.
//!
//! A scene is a set of arenas (`Vec<T>`) with typed indices ([`Idx<T>`], a `u32`), so the JSON
//! form is arrays of records and integers. See `ARCHITECTURE.md` §3 for the fixed shape of
//! version 1.
//!
//! Invariants (checked by [`validate`], after which back ends may index without checks):
//! - every index is in range, and a boolean node refers only to nodes before it, so the node
//!   graph is acyclic;
//! - every number is finite;
//! - equal materials and equal transforms are stored once (interning is the lowering's job;
//!   validation does not require it);
//! - serialisation is deterministic: the same scene gives the same bytes.

mod idx;
mod intern;
mod types;

pub use idx::Idx;
pub use intern::Interner;
pub use types::*;

/// The value of the `format` field.
pub const FORMAT: &str = "sdlc-scene-ir";
/// The major version this crate writes and reads.
pub const VERSION: u32 = 1;
/// The largest `max_recursion_depth` the IR accepts (each level can double the rays).
pub const MAX_RECURSION_DEPTH: u32 = 64;
