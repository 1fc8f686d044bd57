//! The seam between the tracer and [`crate::texture`] (solid and image textures).

use crate::texture::{PixmapLimits, Textures};
use glam::{DVec2, DVec3};
use sdlc_diag::Diagnostic;
use sdlc_ir as ir;
use std::path::Path;

#[derive(Debug)]
pub(crate) struct Tex(Textures);

impl Tex {
    /// Loads every pixmap the scene names, each within `limits`; all failures come back as
    /// diagnostics.
    pub(crate) fn load(
        scene: &ir::Scene,
        base_dir: &Path,
        limits: &PixmapLimits,
    ) -> Result<Tex, Vec<Diagnostic>> {
        Textures::load_within(scene, base_dir, limits).map(Tex)
    }

    /// The factor multiplying ambient and diffuse at object-space point `p` with surface
    /// coordinates `uv`.
    #[inline]
    pub(crate) fn eval(&self, material: &ir::Material, p: DVec3, uv: DVec2) -> DVec3 {
        self.0.eval(material, p, uv)
    }
}
