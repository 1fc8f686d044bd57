//! The scene IR: the contract between the front end and every back end.
//!
//! A scene is a set of arenas (`Vec<T>`) with typed indices ([`Idx<T>`], a `u32`), so the JSON
//! form is arrays of records and integers. See `ARCHITECTURE.md` §3 for the fixed shape of
//! version 1.
//!
//! Modules: [`json`] (deterministic, exact writing; reading with version check and
//! validation), [`validate`], [`schema`] (the committed JSON schema) and [`Interner`].
//!
//! Invariants (checked by [`validate()`], after which back ends may index without checks):
//! - every index is in range, and a boolean node refers only to nodes before it, so the node
//!   graph is acyclic;
//! - every number is finite;
//! - equal materials and equal transforms are stored once (interning is the lowering's job;
//!   validation does not require it);
//! - serialisation is deterministic: the same scene gives the same bytes.

mod camera;
mod expansion;
mod idx;
mod intern;
pub mod json;
mod locate;
pub mod schema;
mod types;
pub mod validate;
mod writer;

pub use expansion::Expansion;
pub use idx::Idx;
pub use intern::Interner;
pub use json::{from_json, to_json, write_json};
pub use schema::schema_json;
pub use types::*;
pub use validate::{Validated, validate, validate_origins_within, validated};

/// The value of the `format` field.
pub const FORMAT: &str = "sdlc-scene-ir";
/// The major version this crate writes and reads.
pub const VERSION: u32 = 1;
/// The largest `max_recursion_depth` the IR accepts (each level can double the rays).
pub const MAX_RECURSION_DEPTH: u32 = 64;
