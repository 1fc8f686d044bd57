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

#[cfg(test)]
mod tests {
    use super::builtin;
    use sdlc_ir::Shape;
    use sdlc_parser::{Group, KEYWORDS};

    /// Every shape keyword of the table without arguments names an IR shape, and every
    /// named IR shape comes from one: a shape row added to the keyword table without a
    /// mapping here fails this test (the match above cannot be exhaustive over all keywords).
    #[test]
    fn every_argument_free_shape_keyword_lowers_to_a_shape() {
        let mut lowered = Vec::new();
        for row in KEYWORDS {
            let mapped = builtin(row.keyword);
            // A dialect's shapes (`pawn`, `wineglass`) are mesh files, lowered by the state
            // machine (docs/language.md §6), not named IR shapes.
            if row.group == Group::Shape && row.args.is_empty() && row.dialect.is_none() {
                assert!(mapped.is_some(), "`{}` has no IR shape", row.name);
            } else {
                assert!(mapped.is_none(), "`{}` is not a plain shape", row.name);
            }
            lowered.extend(mapped);
        }
        let named: Vec<Shape> = Shape::ALL
            .into_iter()
            .filter(|s| !matches!(s, Shape::TaperedCylinder(_) | Shape::Mesh(_)))
            .collect();
        assert_eq!(lowered, named);
    }
}
