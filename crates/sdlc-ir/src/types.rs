//! The IR types. Field names are the JSON names (snake_case) and are fixed for version 1:
//! fields may be added (with `#[serde(default)]`), never removed, renamed or given another
//! meaning without bumping [`crate::VERSION`].

use crate::{Expansion, Idx};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A point, vector or colour.
pub type Vec3 = [f64; 3];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Scene {
    /// Always `"sdlc-scene-ir"`.
    pub format: String,
    /// Major version; readers reject versions they do not know.
    pub version: u32,
    pub settings: Settings,
    /// Point lights in world coordinates, in source order.
    pub lights: Vec<Light>,
    /// Interned: equal materials share one entry.
    pub materials: Vec<Material>,
    /// Interned object-to-world matrices.
    pub transforms: Vec<Transform>,
    /// Primitives and booleans; a boolean refers only to earlier nodes.
    pub nodes: Vec<Node>,
    /// The top-level objects in source order (operands of booleans are nodes, not objects).
    pub objects: Vec<Idx<Node>>,
    /// Meshes read from `.3vn` files, inlined so the IR renders on its own.
    #[serde(default)]
    pub meshes: Vec<Mesh>,
    /// Pixmaps used by some object's `texture k`.
    #[serde(default)]
    pub pixmaps: Vec<Pixmap>,
    /// Which renderer features the scene uses.
    pub needs: Needs,
    /// Source locations; empty (and omitted) with `--strip-spans`.
    #[serde(default, skip_serializing_if = "Origins::is_empty")]
    pub origins: Origins,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Settings {
    pub background: Vec3,
    pub global_ambient: Vec3,
    pub min_reflectivity: f64,
    pub min_transparency: f64,
    pub max_recursion_depth: u32,
    pub camera: Camera,
    /// `backgroundImage FILE` (ECE 661 dialect): the image, relative to the scene file's
    /// directory, shown 1:1 behind every primary ray that hits nothing, its bottom-left pixel
    /// at the image's bottom-left pixel; where it does not reach, `background` shows
    /// (docs/language.md §6.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub background_image: Option<String>,
}

impl Default for Settings {
    /// The defaults of docs/language.md §2.1.
    fn default() -> Self {
        Settings {
            background: [0.0, 0.0, 0.6],
            global_ambient: [0.1, 0.1, 0.1],
            min_reflectivity: 0.5,
            min_transparency: 0.5,
            max_recursion_depth: 3,
            camera: Camera::default(),
            background_image: None,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Camera {
    pub eye: Vec3,
    pub look: Vec3,
    pub up: Vec3,
    /// Full vertical view angle in degrees.
    pub view_angle: f64,
}

impl Default for Camera {
    /// Hill's default camera: eye (5, 5, 5) looking at the origin, up +y, 45°.
    fn default() -> Self {
        Camera {
            eye: [5.0, 5.0, 5.0],
            look: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            view_angle: 45.0,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Light {
    pub position: Vec3,
    pub color: Vec3,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Material {
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub emissive: Vec3,
    pub specular_exponent: f64,
    pub specular_fraction: f64,
    pub surface_roughness: f64,
    pub speed_of_light: f64,
    pub transparency: f64,
    pub reflectivity: f64,
    /// 0 none; negative a solid texture (-1 checkerboard, -2 wood, -3 marble); k > 0 the
    /// pixmap in slot k.
    pub texture: i32,
    pub parameters: Vec<f64>,
}

/// One field of a [`Material`], as [`Material::fields`] walks them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MaterialField<'a> {
    /// A colour (`ambient`, `diffuse`, `specular`, `emissive`): three non-negative numbers.
    Colour(&'static str, &'a Vec3),
    /// A scalar (`specular_exponent` … `reflectivity`).
    Scalar(&'static str, f64),
    /// The texture number.
    Texture(i32),
    /// The texture parameters.
    Parameters(&'a [f64]),
}

/// One field of a [`Material`], mutably ([`Material::fields_mut`]).
#[derive(Debug)]
pub enum MaterialFieldMut<'a> {
    Colour(&'static str, &'a mut Vec3),
    Scalar(&'static str, &'a mut f64),
    Texture(&'a mut i32),
    Parameters(&'a mut Vec<f64>),
}

impl Material {
    /// Every field, in a fixed order: the one list that validation and the fuzz checks walk
    /// (interning names the fields itself, for speed, and its test walks this list). The
    /// destructuring names every field (no `..`), so a field added to `Material` is a
    /// compile error here until the walk includes it.
    pub fn fields(&self) -> [MaterialField<'_>; 12] {
        use MaterialField::{Colour, Parameters, Scalar, Texture};
        let Material {
            ambient,
            diffuse,
            specular,
            emissive,
            specular_exponent,
            specular_fraction,
            surface_roughness,
            speed_of_light,
            transparency,
            reflectivity,
            texture,
            parameters,
        } = self;
        [
            Colour("ambient", ambient),
            Colour("diffuse", diffuse),
            Colour("specular", specular),
            Colour("emissive", emissive),
            Scalar("specular_exponent", *specular_exponent),
            Scalar("specular_fraction", *specular_fraction),
            Scalar("surface_roughness", *surface_roughness),
            Scalar("speed_of_light", *speed_of_light),
            Scalar("transparency", *transparency),
            Scalar("reflectivity", *reflectivity),
            Texture(*texture),
            Parameters(parameters),
        ]
    }

    /// [`Material::fields`], mutably, in the same order.
    pub fn fields_mut(&mut self) -> [MaterialFieldMut<'_>; 12] {
        use MaterialFieldMut::{Colour, Parameters, Scalar, Texture};
        let Material {
            ambient,
            diffuse,
            specular,
            emissive,
            specular_exponent,
            specular_fraction,
            surface_roughness,
            speed_of_light,
            transparency,
            reflectivity,
            texture,
            parameters,
        } = self;
        [
            Colour("ambient", ambient),
            Colour("diffuse", diffuse),
            Colour("specular", specular),
            Colour("emissive", emissive),
            Scalar("specular_exponent", specular_exponent),
            Scalar("specular_fraction", specular_fraction),
            Scalar("surface_roughness", surface_roughness),
            Scalar("speed_of_light", speed_of_light),
            Scalar("transparency", transparency),
            Scalar("reflectivity", reflectivity),
            Texture(texture),
            Parameters(parameters),
        ]
    }
}

impl Default for Material {
    /// The defaults of docs/language.md §2.3.
    fn default() -> Self {
        Material {
            ambient: [0.1, 0.1, 0.1],
            diffuse: [0.8, 0.8, 0.8],
            specular: [0.0; 3],
            emissive: [0.0; 3],
            specular_exponent: 1.0,
            specular_fraction: 0.0,
            surface_roughness: 1.0,
            speed_of_light: 1.0,
            transparency: 0.0,
            reflectivity: 0.0,
            texture: 0,
            parameters: Vec::new(),
        }
    }
}

/// An object-to-world affine matrix: the top three rows of the 4×4 matrix, row by row
/// (`[m00 m01 m02 m03  m10 m11 m12 m13  m20 m21 m22 m23]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(transparent)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Transform(pub [f64; 12]);

impl Transform {
    pub const IDENTITY: Transform = Transform([
        1.0, 0.0, 0.0, 0.0, //
        0.0, 1.0, 0.0, 0.0, //
        0.0, 0.0, 1.0, 0.0,
    ]);

    /// Element (row, column) of the 3×4 matrix.
    pub fn at(&self, row: usize, col: usize) -> f64 {
        self.0[row * 4 + col]
    }

    /// The inverse map, or `None` when the transform is singular: the only definition of
    /// "singular" in sdlc (validation warns with it, the renderer inverts with it).
    ///
    /// The 3×3 part is first divided by its largest entry, so a uniformly tiny (1e-150) or
    /// huge scale neither underflows nor overflows the determinant; singular means that this
    /// determinant is 0 or not finite, or that the inverse has an entry that is not finite.
    /// The arithmetic is glam's `DMat3::inverse` and `DMat3 * DVec3`, operation for
    /// operation, so the renderer's inverse is bit for bit what it computed with glam.
    pub fn inverse(&self) -> Option<Transform> {
        type V = [f64; 3];
        // Written out element by element (no `[T; N]::map`, which the optimiser left as calls):
        // `sdlc check`'s validation and the renderer's preparation invert every transform a
        // primitive uses.
        let a = &self.0;
        let m: [V; 3] = [[a[0], a[4], a[8]], [a[1], a[5], a[9]], [a[2], a[6], a[10]]];
        let tr: V = [a[3], a[7], a[11]];
        let mut big = 0.0f64;
        for v in m.as_flattened() {
            big = big.max(v.abs());
        }
        // `f64::max` skips NaN, so `big` is a number: 0 only for a zero matrix.
        if big == 0.0 || !big.is_finite() {
            return None;
        }
        let s = 1.0 / big;
        let scaled = |c: V| -> V { [c[0] * s, c[1] * s, c[2] * s] };
        let (x, y, z) = (scaled(m[0]), scaled(m[1]), scaled(m[2]));
        let cross = |a: V, b: V| -> V {
            [
                a[1] * b[2] - b[1] * a[2],
                a[2] * b[0] - b[2] * a[0],
                a[0] * b[1] - b[0] * a[1],
            ]
        };
        let dot = |a: V, b: V| (a[0] * b[0]) + (a[1] * b[1]) + (a[2] * b[2]);
        let rows = [cross(y, z), cross(z, x), cross(x, y)];
        let det = dot(x, rows[0]);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv_det = 1.0 / det;
        // Row r of the inverse is the r-th cofactor vector over the determinant.
        let row = |r: V| -> V {
            [
                (r[0] * inv_det) * s,
                (r[1] * inv_det) * s,
                (r[2] * inv_det) * s,
            ]
        };
        let inv = [row(rows[0]), row(rows[1]), row(rows[2])];
        if !inv.as_flattened().iter().all(|v| v.is_finite()) {
            return None;
        }
        let shift = |r: V| -(((r[0] * tr[0]) + r[1] * tr[1]) + r[2] * tr[2]);
        let t = [shift(inv[0]), shift(inv[1]), shift(inv[2])];
        if !t.iter().all(|v| v.is_finite()) {
            return None;
        }
        Some(Transform([
            inv[0][0], inv[0][1], inv[0][2], t[0], //
            inv[1][0], inv[1][1], inv[1][2], t[1], //
            inv[2][0], inv[2][1], inv[2][2], t[2],
        ]))
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub enum Node {
    Primitive {
        shape: Shape,
        transform: Idx<Transform>,
        material: Idx<Material>,
    },
    Boolean {
        op: BoolOp,
        left: Idx<Node>,
        right: Idx<Node>,
    },
}

/// Shape names are the SDL keywords in snake_case.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub enum Shape {
    Sphere,
    Cube,
    Cylinder,
    /// The small radius s (radius at z = 1).
    TaperedCylinder(f64),
    Cone,
    Torus,
    Plane,
    Square,
    Tetrahedron,
    Octahedron,
    Dodecahedron,
    Icosahedron,
    Buckyball,
    Diamond,
    Teapot,
    Mesh(Idx<Mesh>),
}

impl Shape {
    /// One of each shape, in declaration order (the shapes with data carry an example: a
    /// tapered cylinder of small radius 0.5, mesh 0). Tests go through this list instead of
    /// their own copies; `ALL` is checked against an exhaustive match, so a new shape that is
    /// not added here fails the build or the test.
    pub const ALL: [Shape; 16] = [
        Shape::Sphere,
        Shape::Cube,
        Shape::Cylinder,
        Shape::TaperedCylinder(0.5),
        Shape::Cone,
        Shape::Torus,
        Shape::Plane,
        Shape::Square,
        Shape::Tetrahedron,
        Shape::Octahedron,
        Shape::Dodecahedron,
        Shape::Icosahedron,
        Shape::Buckyball,
        Shape::Diamond,
        Shape::Teapot,
        Shape::Mesh(Idx::new(0)),
    ];
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub enum BoolOp {
    Union,
    Intersection,
    /// Left with right removed.
    Difference,
}

/// A polygon mesh from a `.3vn` file. Faces are convex polygons, counter-clockwise seen from
/// outside; indices are 0-based.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Mesh {
    /// The path as written in the scene.
    pub path: String,
    pub vertices: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub faces: Vec<Face>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Face {
    pub vertices: Vec<u32>,
    /// One normal index per vertex (for a flat face they are all the same).
    pub normals: Vec<u32>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Pixmap {
    pub slot: u32,
    /// The path as written in the scene, relative to the scene file's directory.
    pub path: String,
    /// The file was missing when the scene was lowered with `--allow-missing`: a back end
    /// shows a placeholder (sdlc's renderer: a magenta and black checker) and reads nothing.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub missing: bool,
}

/// The renderer features a scene uses; a back end may skip everything marked `false`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Needs {
    /// There is at least one light (so shadow feelers are cast).
    pub shadows: bool,
    /// Some material's reflectivity can pass the reflection cut-off.
    pub reflection: bool,
    /// Some material's transparency can pass the refraction cut-off.
    pub refraction: bool,
    /// Some material has a texture.
    pub textures: bool,
    /// There is a boolean object.
    pub csg: bool,
    /// There is a mesh (from a file) among the objects.
    pub meshes: bool,
}

impl Needs {
    /// What the scene's arenas use: the one definition of `needs`. The lowering stores it in
    /// the IR; the renderer takes the union of the stored summary and this, so a hand-written
    /// IR with a wrong summary still renders correctly.
    pub fn of(s: &Scene) -> Needs {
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

    /// Every feature either summary needs.
    pub fn union(self, o: Needs) -> Needs {
        Needs {
            shadows: self.shadows || o.shadows,
            reflection: self.reflection || o.reflection,
            refraction: self.refraction || o.refraction,
            textures: self.textures || o.textures,
            csg: self.csg || o.csg,
            meshes: self.meshes || o.meshes,
        }
    }
}

/// Source locations for nodes, lights and materials (parallel to those arenas).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Origins {
    /// The scene file's name as given on the command line.
    #[serde(default)]
    pub file: String,
    #[serde(default)]
    pub nodes: Vec<Origin>,
    #[serde(default)]
    pub lights: Vec<Origin>,
    #[serde(default)]
    pub materials: Vec<Origin>,
}

impl Origins {
    pub fn is_empty(&self) -> bool {
        self.file.is_empty()
            && self.nodes.is_empty()
            && self.lights.is_empty()
            && self.materials.is_empty()
    }
}

/// Where something was written: the byte span of the statement that made it, its 1-based
/// line and column, and the chain of macro expansions that produced it (innermost first).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct Origin {
    pub span: [u32; 2],
    pub line: u32,
    pub column: u32,
    // Shared between the origins of one expansion (see `Expansion`); a doc comment here
    // would change the schema.
    #[serde(default, skip_serializing_if = "Expansion::is_empty")]
    pub expansion: Expansion,
}

/// One `use` that led to a statement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "arbitrary", derive(arbitrary::Arbitrary))]
pub struct ExpansionSite {
    /// The macro's name.
    pub name: std::sync::Arc<str>,
    /// The `use` statement's span, line and column.
    pub span: [u32; 2],
    pub line: u32,
    pub column: u32,
}

impl Scene {
    /// An empty scene with default settings.
    pub fn empty() -> Self {
        Scene {
            format: crate::FORMAT.to_string(),
            version: crate::VERSION,
            settings: Settings::default(),
            lights: Vec::new(),
            materials: Vec::new(),
            transforms: Vec::new(),
            nodes: Vec::new(),
            objects: Vec::new(),
            meshes: Vec::new(),
            pixmaps: Vec::new(),
            needs: Needs::default(),
            origins: Origins::default(),
        }
    }
}

#[cfg(test)]
mod shape_tests {
    use super::Shape;

    /// The position of `s` in declaration order: exhaustive, so a new shape is a compile error
    /// here until it is given a place (and then [`Shape::ALL`] must list it for the test).
    fn position(s: &Shape) -> usize {
        match s {
            Shape::Sphere => 0,
            Shape::Cube => 1,
            Shape::Cylinder => 2,
            Shape::TaperedCylinder(_) => 3,
            Shape::Cone => 4,
            Shape::Torus => 5,
            Shape::Plane => 6,
            Shape::Square => 7,
            Shape::Tetrahedron => 8,
            Shape::Octahedron => 9,
            Shape::Dodecahedron => 10,
            Shape::Icosahedron => 11,
            Shape::Buckyball => 12,
            Shape::Diamond => 13,
            Shape::Teapot => 14,
            Shape::Mesh(_) => 15,
        }
    }

    #[test]
    fn all_lists_every_shape_once_in_order() {
        let positions: Vec<usize> = Shape::ALL.iter().map(position).collect();
        assert_eq!(positions, (0..Shape::ALL.len()).collect::<Vec<_>>());
    }
}

#[cfg(test)]
mod needs_tests {
    use super::*;

    #[test]
    fn needs_follow_the_arenas() {
        let mut s = Scene::empty();
        assert_eq!(Needs::of(&s), Needs::default());
        s.transforms.push(Transform::IDENTITY);
        s.materials.push(Material {
            reflectivity: 0.9,
            ..Material::default()
        });
        s.nodes.push(Node::Primitive {
            shape: Shape::Mesh(Idx::new(0)),
            transform: Idx::new(0),
            material: Idx::new(0),
        });
        s.nodes.push(Node::Boolean {
            op: BoolOp::Union,
            left: Idx::new(0),
            right: Idx::new(0),
        });
        s.objects.push(Idx::new(1));
        s.settings.max_recursion_depth = 3;
        s.settings.min_reflectivity = 0.5;
        let n = Needs::of(&s);
        assert!(n.reflection && n.csg && n.meshes && !n.shadows && !n.textures);
        s.settings.max_recursion_depth = 0;
        assert!(!Needs::of(&s).reflection, "depth 0 traces no secondary ray");
        let stored = Needs {
            textures: true,
            ..Needs::default()
        };
        assert!(stored.union(Needs::of(&s)).textures);
    }
}

#[cfg(test)]
mod material_walk_tests {
    use super::{Material, MaterialField};

    /// The walk names the fields as the JSON does (validation's paths use those names), and
    /// holds every field the JSON has.
    #[test]
    fn the_field_walk_names_every_json_field() {
        let m = Material::default();
        let json = serde_json::to_value(&m).unwrap_or_default();
        let mut keys: Vec<String> = json
            .as_object()
            .map(|o| o.keys().cloned().collect())
            .unwrap_or_default();
        keys.sort();
        let mut names: Vec<String> = m
            .fields()
            .iter()
            .map(|f| match f {
                MaterialField::Colour(n, _) | MaterialField::Scalar(n, _) => n.to_string(),
                MaterialField::Texture(_) => "texture".to_string(),
                MaterialField::Parameters(_) => "parameters".to_string(),
            })
            .collect();
        names.sort();
        assert_eq!(names, keys);
        let mut owned = m.clone();
        assert_eq!(owned.fields_mut().len(), m.fields().len());
    }
}
