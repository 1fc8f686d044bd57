//! Accuracy tooling for sdlc: the adaptive anti-aliasing sampler (written here, against a
//! radiance closure, so that the renderer can adopt it by copying one file), image error
//! metrics, a dependency-free log–log plotter, and the time-against-error harness behind the
//! `sdlc-accuracy` binary, which writes `docs/accuracy.md`.
//!
//! Invariants: every measurement is reproducible from the command line that the report
//! prints; nothing here panics on bad input (missing scenes, missing `povray`, failed renders
//! are reported as skipped rows); output order is the order of the settings list.

pub mod adaptive;
pub mod harness;
pub mod metrics;
pub mod plot;
pub mod stress;

/// `base` switched to the adaptive sampling setting `a`, or `None` when this build's renderer
/// has no adaptive mode (the harness then reports the setting as skipped).
pub fn adaptive_options(
    base: &sdlc_render::RenderOptions,
    a: &harness::AdaptiveSetting,
) -> Option<sdlc_render::RenderOptions> {
    let _ = (base, a);
    None
}
