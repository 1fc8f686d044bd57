//! The Whitted ray tracer: renders a validated scene IR to an RGB image.
//!
//! (Being written by the renderer work: this file fixes the public API the CLI codes against.)

pub mod geometry;
pub mod hit;
pub mod texture;

use sdlc_diag::Diagnostic;
use std::path::Path;

/// What to render and how.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel: 1 = the pixel centre; more = stratified jitter seeded per pixel.
    pub spp: u32,
    /// Seed mixed into every pixel's sampler.
    pub seed: u64,
    /// Worker threads; 0 = all cores. The image never depends on it.
    pub threads: usize,
    pub integrator: Integrator,
    /// Camera overrides (replace the scene's camera fields when set).
    pub eye: Option<[f64; 3]>,
    pub look: Option<[f64; 3]>,
    pub up: Option<[f64; 3]>,
    pub fov: Option<f64>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 640,
            height: 480,
            spp: 1,
            seed: 0,
            threads: 0,
            integrator: Integrator::Whitted,
            eye: None,
            look: None,
            up: None,
            fov: None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    Whitted,
    /// World-space normal of the first hit, mapped to colour.
    Normals,
    /// Distance to the first hit, as grey.
    Depth,
}

/// Ray counts by kind, like POV-Ray's statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub primary: u64,
    pub shadow: u64,
    pub reflected: u64,
    pub refracted: u64,
}

/// A rendered image: `width * height` RGB triples, row 0 at the top.
#[derive(Clone, Debug)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub image: Image,
    pub stats: Stats,
    /// Time to prepare the scene (inverses, BVH, textures) and to trace, in seconds.
    pub prepare_seconds: f64,
    pub trace_seconds: f64,
}

/// Renders `scene`. Relative pixmap paths are resolved against `base_dir`. `progress` is
/// called with the number of rows finished (from any thread). Errors (an invalid IR, an
/// unreadable pixmap, an image over the size limit) come back as diagnostics and no image.
pub fn render(
    scene: &sdlc_ir::Scene,
    options: &RenderOptions,
    base_dir: &Path,
    progress: &(dyn Fn(u32) + Sync),
) -> Result<RenderOutput, Vec<Diagnostic>> {
    let _ = (scene, options, base_dir, progress);
    Err(Vec::new())
}
