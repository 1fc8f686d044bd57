//! The `needs` summary, computed from what was emitted (so it is exact): the renderer may
//! skip every feature marked `false`.

use sdlc_ir::{Needs, Node, Scene, Shape};

/// What the scene's emitted arenas use.
pub fn needs(s: &Scene) -> Needs {
    // With depth 0 no secondary ray is ever traced (docs/language.md §5).
    let depth = s.settings.max_recursion_depth > 0;
    Needs {
        shadows: !s.lights.is_empty() && !s.objects.is_empty(),
        reflection: depth
            && s.materials
                .iter()
                .any(|m| m.reflectivity > s.settings.min_reflectivity),
        refraction: depth
            && s.materials
                .iter()
                .any(|m| m.transparency > s.settings.min_transparency),
        textures: s.materials.iter().any(|m| m.texture != 0),
        csg: s.nodes.iter().any(|n| matches!(n, Node::Boolean { .. })),
        meshes: s.nodes.iter().any(|n| {
            matches!(
                n,
                Node::Primitive {
                    shape: Shape::Mesh(_),
                    ..
                }
            )
        }),
    }
}
