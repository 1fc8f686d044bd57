//! The record of a ray crossing a surface, shared by every shape.

use glam::{DVec2, DVec3};

/// A ray's crossing of a surface, in the shape's object (generic) coordinates: the ray was
/// `o + t·d` with the object-space `o` and (not renormalised) `d`, so `t` compares across
/// objects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceHit {
    pub t: f64,
    /// Outward shading normal in object space (not necessarily unit length). For meshes with
    /// per-vertex normals this is the interpolated normal.
    pub normal: DVec3,
    /// Outward geometric normal in object space: the face's own for meshes (where `normal`
    /// may be interpolated), the same as `normal` otherwise. Spawned rays are offset along it.
    pub geometric: DVec3,
    /// Whether the ray enters the solid here (the geometric normal faces against `d`).
    pub entering: bool,
    /// Surface parameters for image textures, each in [0, 1].
    pub uv: DVec2,
}
