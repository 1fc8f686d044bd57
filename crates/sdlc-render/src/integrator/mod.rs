//! The integrator: Whitted radiance (shading, reflection, refraction, shadows), the normal
//! and depth views, and the hit-and-spawn probe used by the re-intersection test.

pub mod probe;
pub(crate) mod trace;
