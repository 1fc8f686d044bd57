//! The keyword table: the one place an SDL keyword is defined.
//!
//! Each row gives the keyword's enum variant, its spelling, its argument signature, its group
//! and a one-line description. The parser checks arguments against the signature, the
//! did-you-mean suggestions search the spellings, and `grammar/sdl.ungram` and the language
//! reference are tested against this table. Adding a keyword is one row here plus its
//! meaning in lowering (the lowering's `match` on [`Keyword`] is exhaustive, so the compiler
//! points at the place).

/// One argument in a signature.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArgKind {
    /// `F`: a number.
    F,
    /// `N`: a number used as a whole number (truncated toward zero; warned when not integral).
    N,
    /// `W`: any word (a file or macro name).
    W,
    /// `N` then that many `F` (only `parameters`).
    CountedF,
}

/// What a keyword does, for documentation and for grouping in the grammar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    Setting,
    Transform,
    Material,
    Shape,
    Boolean,
    Macro,
}

/// The SDL a scene is written in: Hill's own, or one of his students' extensions
/// (docs/language.md §6). A dialect adds keywords; it never changes Hill's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Dialect {
    /// Hill's SDL with sdlc's own additions (`camera`, `textureType`): the default.
    #[default]
    Hill,
    /// The ECE 660 student parser (`SDL_arch.cpp`): `extrude`, `texturedCube`, `pawn`.
    Ece660,
    /// The ECE 661 student ray tracer (`SDL.cpp` of `docahedron 3vn`): `taperedTube`,
    /// `wineglass`, `backgroundImage`.
    Ece661,
}

impl Dialect {
    pub const ALL: [Dialect; 3] = [Dialect::Hill, Dialect::Ece660, Dialect::Ece661];

    /// The value of `--dialect`.
    pub fn flag(self) -> &'static str {
        match self {
            Dialect::Hill => "hill",
            Dialect::Ece660 => "ece660",
            Dialect::Ece661 => "ece661",
        }
    }

    /// The name people use for it.
    pub fn title(self) -> &'static str {
        match self {
            Dialect::Hill => "Hill",
            Dialect::Ece660 => "ECE 660",
            Dialect::Ece661 => "ECE 661",
        }
    }
}

/// A row of the table.
#[derive(Debug)]
pub struct KeywordInfo {
    pub keyword: Keyword,
    pub name: &'static str,
    pub args: &'static [ArgKind],
    pub group: Group,
    /// `Some` for a student extension: the keyword exists only under that dialect.
    pub dialect: Option<Dialect>,
    pub doc: &'static str,
}

impl KeywordInfo {
    /// Whether the keyword exists in `dialect`.
    pub fn in_dialect(&self, dialect: Dialect) -> bool {
        self.dialect.is_none_or(|d| d == dialect)
    }
}

macro_rules! keywords {
    (@dialect) => { None };
    (@dialect $d:ident) => { Some(Dialect::$d) };
    ($( $variant:ident $name:literal [$($arg:ident),*] $group:ident $(in $dialect:ident)? $doc:literal; )*) => {
        /// Every SDL keyword. The discriminant is the row in [`KEYWORDS`].
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Keyword { $( $variant, )* }

        /// The table, in the order of docs/language.md §2.
        pub static KEYWORDS: &[KeywordInfo] = &[
            $( KeywordInfo {
                keyword: Keyword::$variant,
                name: $name,
                args: &[$(ArgKind::$arg),*],
                group: Group::$group,
                dialect: keywords!(@dialect $($dialect)?),
                doc: $doc,
            }, )*
        ];

        /// The spellings, in table order (a `const`, so the lookup table below can be built
        /// at compile time).
        const NAMES: &[&str] = &[$($name),*];
    };
}

keywords! {
    // 2.1 settings
    Background        "background"        [F, F, F]   Setting   "colour of rays that hit nothing (default 0 0 0.6)";
    GlobalAmbient     "globalAmbient"     [F, F, F]   Setting   "the scene's ambient light (default 0.1 0.1 0.1)";
    MinReflectivity   "minReflectivity"   [F]         Setting   "reflection cut-off: reflect while weight x reflectivity exceeds it (default 0.5)";
    MinTransparency   "minTransparency"   [F]         Setting   "refraction cut-off: refract while weight x transparency exceeds it (default 0.5)";
    MaxRecursionDepth "maxRecursionDepth" [N]         Setting   "deepest secondary ray (default 3)";
    Light             "light"             [F, F, F, F, F, F] Setting "point light at (x y z) with colour (r g b), in world coordinates";
    Camera            "camera"            [F, F, F, F, F, F, F, F, F, F] Setting "sdlc extension: eye, look-at point, up vector, vertical view angle in degrees";
    // 2.2 transformations
    Translate         "translate"         [F, F, F]   Transform "CT <- CT . T(x, y, z)";
    Scale             "scale"             [F, F, F]   Transform "CT <- CT . S(x, y, z)";
    Rotate            "rotate"            [F, F, F, F] Transform "CT <- CT . R(angle in degrees, axis x y z)";
    IdentityAffine    "identityAffine"    []          Transform "CT <- I (stack depth unchanged)";
    Push              "push"              []          Transform "duplicate the top of the transform stack";
    Pop               "pop"               []          Transform "drop the top of the transform stack";
    // 2.3 materials
    Ambient           "ambient"           [F, F, F]   Material  "ambient reflection colour (default 0.1 0.1 0.1)";
    Diffuse           "diffuse"           [F, F, F]   Material  "diffuse reflection colour (default 0.8 0.8 0.8)";
    Specular          "specular"          [F, F, F]   Material  "specular reflection colour (default 0 0 0)";
    Emissive          "emissive"          [F, F, F]   Material  "emitted colour: the object glows but lights nothing (default 0 0 0)";
    SpecularExponent  "specularExponent"  [F]         Material  "Phong exponent of the specular highlight (default 1)";
    SpecularFraction  "specularFraction"  [F]         Material  "weight of the Cook-Torrance specular term (default 0: plain Blinn-Phong)";
    SurfaceRoughness  "surfaceRoughness"  [F]         Material  "Beckmann slope of the Cook-Torrance term (default 1)";
    SpeedOfLight      "speedOfLight"      [F]         Material  "speed of light in the material relative to air, for refraction (default 1)";
    Transparency      "transparency"      [F]         Material  "fraction of light refracted through the surface (default 0)";
    Reflectivity      "reflectivity"      [F]         Material  "fraction of light mirrored by the surface (default 0)";
    Texture           "texture"           [N]         Material  "0 none; -1 checkerboard, -2 wood, -3 marble; k > 0 the pixmap in slot k";
    TextureType       "textureType"       [N]         Material  "the appendix's spelling of `texture`";
    Parameters        "parameters"        [CountedF]  Material  "a count n, then n numbers that tune the texture";
    DefaultMaterials  "defaultMaterials"  []          Material  "reset the current material to the defaults";
    MakePixmap        "makePixmap"        [N, W]      Material  "load the image file W (BMP, PNG, PPM) into pixmap slot N";
    // 2.4 shapes
    Sphere            "sphere"            []          Shape     "radius 1 at the origin";
    Cube              "cube"              []          Shape     "the box [-1, 1]^3";
    Cylinder          "cylinder"          []          Shape     "radius 1 about the z axis, z in [0, 1], capped";
    TaperedCylinder   "taperedCylinder"   [F]         Shape     "radius 1 at z = 0, radius s at z = 1, capped";
    Cone              "cone"              []          Shape     "base radius 1 at z = 0, apex (0 0 1)";
    Torus             "torus"             []          Shape     "ring radius 1 in the xy plane, tube radius 0.2";
    Plane             "plane"             []          Shape     "the plane z = 0 with normal +z; as a solid, the half-space z <= 0";
    Square            "square"            []          Shape     "z = 0, |x| <= 1, |y| <= 1, normal +z";
    Tetrahedron       "tetrahedron"       []          Shape     "built-in regular tetrahedron, bounding box [-1, 1]^3";
    Octahedron        "octahedron"        []          Shape     "built-in regular octahedron, bounding box [-1, 1]^3";
    Dodecahedron      "dodecahedron"      []          Shape     "built-in regular dodecahedron, bounding box [-1, 1]^3";
    Icosahedron       "icosahedron"       []          Shape     "built-in regular icosahedron, bounding box [-1, 1]^3";
    Buckyball         "buckyball"         []          Shape     "built-in truncated icosahedron, bounding box [-1, 1]^3";
    Diamond           "diamond"           []          Shape     "built-in faceted gem (crown and pavilion), bounding box [-1, 1]^3";
    Teapot            "teapot"            []          Shape     "the Newell teapot, placed and sized as glutSolidTeapot(1.0)";
    Mesh              "mesh"              [W]         Shape     "a polygon mesh read from a .3vn file, relative to the scene file";
    // 9 student dialects (only under `--dialect`)
    Extrude           "extrude"           [W]         Shape in Ece660 "a prism: the profile file W (a count, then x y pairs, taken two by two) swept 3 along +z";
    TexturedCube      "texturedCube"      [N, N, N, N, N, N] Shape in Ece660 "the cube [-1, 1]^3; the six OpenGL texture names of its faces are read and ignored";
    Pawn              "pawn"              []          Shape in Ece660 "the mesh file pawn.3vn";
    TaperedTube       "taperedTube"       [F, F]      Shape in Ece661 "a hollow taperedCylinder s: the wall (radius 1 to s) t thick, open at both ends";
    Wineglass         "wineglass"         []          Shape in Ece661 "the mesh file wineglass.3vn";
    BackgroundImage   "backgroundImage"   [W]         Setting in Ece661 "the image file W behind the scene, pixel for pixel from the bottom-left corner";
    // 2.5 booleans
    Union             "union"             []          Boolean   "the next two objects, joined";
    Intersection      "intersection"      []          Boolean   "what the next two objects have in common";
    Difference        "difference"        []          Boolean   "the next object with the one after it removed";
    // 2.6 macros (parsed specially; listed for did-you-mean, the grammar and the docs)
    Def               "def"               [W]         Macro     "def NAME { statements }: store a macro body";
    Use               "use"               [W]         Macro     "insert the body of macro NAME here";
}

impl Keyword {
    pub fn info(self) -> &'static KeywordInfo {
        &KEYWORDS[self as usize]
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// Finds a keyword by its exact (case-sensitive) spelling.
    pub fn from_name(name: &str) -> Option<Keyword> {
        Self::from_bytes(name.as_bytes())
    }

    /// Finds a keyword of `dialect` by its exact spelling: a student keyword is an ordinary
    /// word in every other dialect.
    #[inline]
    pub fn from_bytes_in(word: &[u8], dialect: Dialect) -> Option<Keyword> {
        Self::from_bytes(word).filter(|k| k.info().in_dialect(dialect))
    }

    /// Finds a keyword by its exact spelling, given as bytes (the lexer's words are bytes),
    /// whatever its dialect.
    ///
    /// Every word of a scene goes through this, so it is a hash lookup: a perfect-enough
    /// hash of (length, first byte, last byte) into a 256-slot open-addressing table built
    /// at compile time, then one byte comparison.
    #[inline]
    pub fn from_bytes(word: &[u8]) -> Option<Keyword> {
        let mut slot = hash(word)?;
        loop {
            let row = LOOKUP[slot];
            let name = NAMES.get(row as usize)?; // EMPTY is past the table: not a keyword
            if same_bytes(name.as_bytes(), word) {
                return KEYWORDS.get(row as usize).map(|k| k.keyword);
            }
            slot = (slot + 1) % LOOKUP.len();
        }
    }

    /// A shape word or a boolean: creates an object.
    pub fn is_object(self) -> bool {
        matches!(self.info().group, Group::Shape | Group::Boolean)
    }
}

const EMPTY: u8 = u8::MAX;

/// `a == b` for short slices, inline and without a branch per byte (a keyword is at most 17
/// bytes; the library comparison is a call, which showed in profiles of large scenes).
#[inline]
fn same_bytes(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |diff, (x, y)| diff | (x ^ y)) == 0
}

/// Hash of a word for [`LOOKUP`]; `None` for the empty word (never a keyword).
const fn hash(word: &[u8]) -> Option<usize> {
    let len = word.len();
    if len == 0 {
        return None;
    }
    let h = len.wrapping_mul(31) ^ (word[0] as usize).wrapping_mul(7) ^ (word[len - 1] as usize);
    Some(h.wrapping_mul(0x9E37) >> 3 & 0xFF)
}

/// Open-addressing table from [`hash`] to a row of [`KEYWORDS`] ([`EMPTY`] for no row).
static LOOKUP: [u8; 256] = build_lookup();

const fn build_lookup() -> [u8; 256] {
    assert!(
        NAMES.len() < 128,
        "the lookup table must stay at most half full"
    );
    let mut table = [EMPTY; 256];
    let mut row = 0;
    while row < NAMES.len() {
        let Some(mut slot) = hash(NAMES[row].as_bytes()) else {
            panic!("empty keyword");
        };
        while table[slot] != EMPTY {
            slot = (slot + 1) % 256;
        }
        table[slot] = row as u8;
        row += 1;
    }
    table
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_rows_match_discriminants_and_names_are_unique() {
        for (i, row) in KEYWORDS.iter().enumerate() {
            assert_eq!(row.keyword as usize, i, "row {} out of order", row.name);
            assert_eq!(Keyword::from_name(row.name), Some(row.keyword));
        }
        let mut names: Vec<_> = KEYWORDS.iter().map(|k| k.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), KEYWORDS.len());
    }

    /// The token stream looks keywords up before classifying a word, and only for words that
    /// cannot be numbers: that is right only while every keyword is ASCII letters.
    #[test]
    fn keywords_are_ascii_letters() {
        for row in KEYWORDS {
            assert!(
                !row.name.is_empty() && row.name.bytes().all(|b| b.is_ascii_alphabetic()),
                "{}",
                row.name
            );
        }
    }

    #[test]
    fn lookup_rejects_near_misses() {
        for w in [
            "", "Sphere", "spher", "spheres", "pop}", "exponent", "d", "\u{e9}", "def ",
        ] {
            assert_eq!(Keyword::from_name(w), None, "{w}");
        }
        assert_eq!(
            Keyword::from_bytes(b"textureType"),
            Some(Keyword::TextureType)
        );
        assert_eq!(Keyword::from_bytes(b"\xff\x96"), None);
    }
}
