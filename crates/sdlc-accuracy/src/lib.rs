//! Accuracy tooling for sdlc: image error metrics, log–log SVG figures (`plotters`), the
//! time-against-error harness behind the `sdlc-accuracy` binary (which writes
//! `docs/accuracy.md`), live numerical-stress figures, and the tessellation study (analytic
//! shapes against meshes: `docs/tessellation.md` and a section of `docs/accuracy.md`). The
//! measurements are saved as JSON data files beside the reports, from which the figures can be
//! redrawn without measuring ([`data`], `sdlc-accuracy plot`). The
//! adaptive anti-aliasing sampler was written here against a radiance closure and now lives in
//! the renderer (`sdlc_render::film::adaptive`, re-exported as [`adaptive`]).
//!
//! Invariants: every measurement is reproducible from the command line that the report
//! prints; nothing here panics on bad input (missing scenes, missing `povray`, failed renders
//! are reported as skipped rows); output order is the order of the settings list.

pub use sdlc_render::film::adaptive;
pub mod data;
pub mod harness;
pub mod metrics;
pub mod plot;
pub mod stress;
pub mod tessellation;

/// `base` switched to the adaptive sampling setting `a` (regular refinement grid, the
/// sampler's default jitter).
pub fn adaptive_options(
    base: &sdlc_render::RenderOptions,
    a: &harness::AdaptiveSetting,
) -> Option<sdlc_render::RenderOptions> {
    let mut o = base.clone();
    o.adaptive = Some(adaptive::AdaptiveOptions {
        threshold: a.threshold,
        max_depth: a.depth,
        centre: a.centre,
        pattern: if a.sobol {
            adaptive::Pattern::Sobol
        } else {
            adaptive::Pattern::Grid
        },
        min_depth: a.min_depth,
        sparse: a.sparse,
        sparse_rows: a.sparse_rows,
        neighbours: a.neighbours,
        ..adaptive::AdaptiveOptions::default()
    });
    Some(o)
}
