//! Film and sampling: the per-pixel sampler and the adaptive anti-aliasing sampler.

pub mod adaptive;
pub(crate) mod sampler;
