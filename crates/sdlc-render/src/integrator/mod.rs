//! The integrator: Whitted radiance (shading, reflection, refraction, shadows), the normal
//! and depth views, and the hit-and-spawn probe used by the re-intersection test.

/// The tracer's hit-and-spawn code for the re-intersection test: not the API.
#[doc(hidden)]
pub mod probe;
pub(crate) mod trace;
