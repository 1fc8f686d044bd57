//! Film and sampling: the per-pixel sampler, the adaptive anti-aliasing sampler,
//! reconstruction filters, the output encoding (with the sRGB curve's exact byte table), and
//! the region of the image a render computes.

pub mod adaptive;
pub mod encoding;
pub mod filter;
pub mod quality;
pub mod region;
pub mod sampler;
pub mod srgb;
