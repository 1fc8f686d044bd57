//! The seam between the tracer and `texture` (written alongside): until `texture::Textures`
//! exists, every texture evaluates to white (no change to the material's colours).

use glam::{DVec2, DVec3};
use sdlc_diag::Diagnostic;
use sdlc_ir as ir;
use std::path::Path;

#[derive(Debug)]
pub(crate) struct Tex {
    _private: (),
}

impl Tex {
    pub(crate) fn load(_scene: &ir::Scene, _base_dir: &Path) -> Result<Tex, Vec<Diagnostic>> {
        Ok(Tex { _private: () })
    }

    /// The factor multiplying ambient and diffuse at object-space point `p` with surface
    /// coordinates `uv`.
    pub(crate) fn eval(&self, _material: &ir::Material, _p: DVec3, _uv: DVec2) -> DVec3 {
        DVec3::ONE
    }
}
