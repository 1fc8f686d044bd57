//! Shared helpers for the end-to-end tests.
//!
//! - [`fuzz`]: the bodies of the cargo-fuzz targets (`fuzz/`), public so that `cargo test`
//!   runs them over every committed input and the targets cannot rot;
//! - [`hostile`]: the hostile-input corpus (`tests/hostile/`) and its expectation lines.
//!
//! Invariant: a panic inside a fuzz body is a bug in sdlc (or in the check), never expected
//! behaviour; none of these helpers recurses on input depth.

pub mod fuzz;
pub mod hostile;
