//! Film and sampling: the per-pixel sampler, the adaptive anti-aliasing sampler, and the
//! region of the image a render computes.

pub mod adaptive;
pub mod region;
pub(crate) mod sampler;
