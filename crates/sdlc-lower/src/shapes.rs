//! Built-in shape keywords to IR shapes (named, not expanded: geometry is the back end's job).

use sdlc_ir::Shape;
use sdlc_parser::Keyword;

/// The IR shape of a shape keyword without arguments.
pub fn builtin(kw: Keyword) -> Option<Shape> {
    Some(match kw {
        Keyword::Sphere => Shape::Sphere,
        Keyword::Cube => Shape::Cube,
        Keyword::Cylinder => Shape::Cylinder,
        Keyword::Cone => Shape::Cone,
        Keyword::Torus => Shape::Torus,
        Keyword::Plane => Shape::Plane,
        Keyword::Square => Shape::Square,
        Keyword::Tetrahedron => Shape::Tetrahedron,
        Keyword::Octahedron => Shape::Octahedron,
        Keyword::Dodecahedron => Shape::Dodecahedron,
        Keyword::Icosahedron => Shape::Icosahedron,
        Keyword::Buckyball => Shape::Buckyball,
        Keyword::Diamond => Shape::Diamond,
        Keyword::Teapot => Shape::Teapot,
        _ => return None,
    })
}
