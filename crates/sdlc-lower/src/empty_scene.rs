//! The lints of a whole scene that `sdlc check` adds once the scene has no errors: no objects
//! (SDL3009), and objects but no light that shows them (SDL3010; docs/language.md §2.1).

use sdlc_diag::{Diagnostic, registry};
use sdlc_ir::{Node, Scene};
use sdlc_span::{FileId, Span};

/// The brightness (of some colour channel) from which an emissive or ambient term shows.
pub const VISIBLE: f64 = 0.05;

/// SDL3009 when `scene` has no objects; SDL3010 when it has objects, no light, and no
/// object whose emissive or ambient term (`globalAmbient` ⊙ `ambient`) reaches [`VISIBLE`]
/// in some channel. Both sit at the start of `file`.
pub fn empty_scene(scene: &Scene, file: FileId) -> Vec<Diagnostic> {
    let at = Span::new(file, 0, 0);
    if scene.objects.is_empty() {
        return vec![
            Diagnostic::new(registry::NO_OBJECTS, at, "the scene has no objects")
                .with_note("the image shows only the background")
                .with_help("add an object such as `sphere`, or `use` the macro that holds them"),
        ];
    }
    if !scene.lights.is_empty() || self_lit(scene) {
        return Vec::new();
    }
    let ambient = scene.settings.global_ambient;
    vec![
        Diagnostic::new(registry::NO_LIGHTS, at, "the scene has no lights")
            .with_note(format!(
                "no object is emissive, and `globalAmbient {} {} {}` times each object's \
                 `ambient` stays below {VISIBLE}: the image will look black",
                ambient[0], ambient[1], ambient[2]
            ))
            .with_help("add a light such as `light 4 4 4 1 1 1`"),
    ]
}

/// Whether some object's material has an emissive or ambient term that shows.
fn self_lit(scene: &Scene) -> bool {
    let g = scene.settings.global_ambient;
    let shows = |c: [f64; 3]| c.iter().any(|&v| v >= VISIBLE);
    scene.nodes.iter().any(|n| match n {
        Node::Primitive { material, .. } => {
            scene.materials.get(material.index()).is_some_and(|m| {
                shows(m.emissive)
                    || shows([
                        g[0] * m.ambient[0],
                        g[1] * m.ambient[1],
                        g[2] * m.ambient[2],
                    ])
            })
        }
        _ => false,
    })
}
