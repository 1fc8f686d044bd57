//! Lowering: expanded SDL statements to the scene IR (docs/language.md §2, ARCHITECTURE.md §3).
//!
//! [`compile`] runs parse → expand → lower on one file (streaming: see [`compile_with`]). The lowering is a state machine over
//! the expanded stream ([`Lowerer`]): the current transformation (CT) stack with
//! post-multiplication, the current material copied into each object, the settings, the
//! camera, lights in world coordinates, and booleans that take the next two objects of the
//! stream. `.3vn` meshes are read (once each) relative to the base directory and inlined;
//! `makePixmap` files are checked for existence.
//!
//! Invariants:
//! - every stage returns its output and all its diagnostics; a scene is always produced;
//! - the IR holds only what objects use: materials and transforms are interned when an object
//!   is created, pixmaps only for textures some object has, and `needs` is computed from the
//!   emitted arenas;
//! - a boolean node refers only to earlier nodes (it is created when its right operand is
//!   complete), so the node graph is acyclic;
//! - no recursion on the input and no allocation beyond what the input holds: the CT stack
//!   and the pending booleans are explicit stacks, and meshes grow as their numbers are read;
//! - same input, same bytes: no hash-map order reaches the IR.

mod affine;
mod booleans;
mod empty_scene;
pub mod extrude;
mod material;
pub mod mesh3vn;
mod shapes;
mod state;

pub use affine::{Affine, sin_cos_degrees};
pub use empty_scene::empty_scene;
pub use mesh3vn::MeshLimits;
/// The SDL dialect a scene is read in (`--dialect`), part of the driver's [`Options`].
pub use sdlc_parser::Dialect;
pub use state::Lowerer;

use sdlc_diag::Diagnostic;
use sdlc_expand::{ExpandedStmt, Expander, Expansion, Frames, Limits};
use sdlc_parser::ast::StmtKind;
use sdlc_span::{FileId, SourceFile, SourceMap};
use std::path::Path;

/// Everything that bounds the front end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    pub expand: Limits,
    pub mesh: MeshLimits,
    /// Deepest nesting of booleans (pending booleans at once).
    pub max_csg_depth: usize,
    /// Deepest transform stack (`push`es open at once); real scenes use a few dozen.
    pub max_push_depth: usize,
    /// The SDL dialect of the scene (docs/language.md §6).
    pub dialect: Dialect,
    /// `--allow-missing`: a missing external file is a warning (SDL3012), not an error: its
    /// object is left out, a pixmap becomes a placeholder checker.
    pub allow_missing: bool,
    /// Record where each node, light and material came from (`Scene::origins`). No
    /// diagnostic depends on it: `sdlc check`, which emits no IR, turns it off and saves an
    /// origin (and, inside macros, a chain of `use` sites) per object.
    pub origins: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            expand: Limits::default(),
            mesh: MeshLimits::default(),
            max_csg_depth: 256,
            max_push_depth: 100_000,
            dialect: Dialect::Hill,
            allow_missing: false,
            origins: true,
        }
    }
}

/// Runs parse → expand → lower on `file` of `sources`. Mesh and pixmap paths are resolved
/// against `base_dir`. Always returns a scene (possibly partial) and every diagnostic.
pub fn compile(
    sources: &SourceMap,
    file: FileId,
    base_dir: &Path,
) -> (sdlc_ir::Scene, Vec<Diagnostic>) {
    compile_with(sources, file, base_dir, &Options::default())
}

/// [`compile`] with explicit limits.
///
/// Streaming: the statements before the first `def` or `use` need no expansion, so each is
/// lowered as soon as it is parsed and then dropped; only from the first `def` or `use` on is
/// the rest of the file kept as a tree, for the expander (whose analysis sees every
/// definition before anything is expanded). A scene without macros is never held whole.
///
/// (Parsing on a second thread, handing batches of statements to the lowering, was measured
/// and dropped: on this project's shared two-core machine it was slower, 0.60 s against
/// 0.53 s best of 7 on the 35 MB scene at a load of 5.)
pub fn compile_with(
    sources: &SourceMap,
    file: FileId,
    base_dir: &Path,
    opts: &Options,
) -> (sdlc_ir::Scene, Vec<Diagnostic>) {
    let Some(src) = sources.get(file) else {
        return (sdlc_ir::Scene::empty(), Vec::new());
    };
    let mut consumer = Consumer {
        lowerer: Lowerer::new(src, base_dir, opts),
        top: Frames::default(),
        rest: None,
    };
    let mut stmts = sdlc_parser::statements_in(file, src.bytes(), opts.dialect);
    while let Some(stmt) = stmts.next_ref() {
        // The common case first: lowered where the parser left it, never moved.
        if consumer.rest.is_none() && matches!(stmt.kind, StmtKind::Command(_)) {
            consumer.lower(stmt);
        } else {
            let stmt = stmts.take_current();
            consumer.take(stmt);
        }
    }
    let mut diags = stmts.finish();
    let rest = sdlc_parser::ast::Scene {
        stmts: consumer.rest.unwrap_or_default(),
    };
    let (scene, more) = expand_into(&rest, consumer.lowerer, opts);
    diags.extend(more);
    sdlc_diag::sort(&mut diags);
    (scene, diags)
}

/// Where [`compile_with`] puts each top-level statement.
struct Consumer<'s> {
    lowerer: Lowerer<'s>,
    /// The (empty) frames of top-level statements.
    top: Frames<'static>,
    /// From the first `def` or `use` on, every statement, for the expander.
    rest: Option<Vec<sdlc_parser::ast::Stmt>>,
}

impl Consumer<'_> {
    /// Lowers a top-level command before the first `def` or `use`.
    #[inline]
    fn lower(&mut self, stmt: &sdlc_parser::ast::Stmt) {
        self.lowerer
            .stmt(ExpandedStmt { stmt, frame: None }, &self.top);
    }

    /// Keeps `stmt` for the expander (from the first `def` or `use` on), drops an error node,
    /// or lowers a command (when called before the first `def` or `use`).
    fn take(&mut self, stmt: sdlc_parser::ast::Stmt) {
        if let Some(rest) = &mut self.rest {
            rest.push(stmt);
            return;
        }
        match stmt.kind {
            StmtKind::Command(_) => self.lower(&stmt),
            // Error nodes were reported by the parser; expansion skips them too.
            StmtKind::Error => {}
            StmtKind::Def(_) | StmtKind::Use(_) => self.rest = Some(vec![stmt]),
        }
    }
}

/// Expands and lowers a parsed scene, streaming: the expanded statements are lowered as they
/// are produced and never collected.
pub fn lower_ast(
    ast: &sdlc_parser::ast::Scene,
    src: &SourceFile,
    base_dir: &Path,
    opts: &Options,
) -> (sdlc_ir::Scene, Vec<Diagnostic>) {
    expand_into(ast, Lowerer::new(src, base_dir, opts), opts)
}

/// Expands `ast` into `lowerer` (which may have lowered statements before it), then finishes
/// the scene: the expansion's diagnostics, then the lowering's.
fn expand_into(
    ast: &sdlc_parser::ast::Scene,
    mut lowerer: Lowerer<'_>,
    opts: &Options,
) -> (sdlc_ir::Scene, Vec<Diagnostic>) {
    let mut ex = Expander::new(ast, opts.expand);
    while let Some(s) = ex.next() {
        lowerer.stmt(s, ex.frames());
    }
    let (frames, mut diags) = ex.finish();
    let (scene, more) = lowerer.finish(&frames);
    diags.extend(more);
    (scene, diags)
}

/// Lowers an already collected expansion.
pub fn lower(
    expansion: &Expansion<'_>,
    src: &SourceFile,
    base_dir: &Path,
    opts: &Options,
) -> (sdlc_ir::Scene, Vec<Diagnostic>) {
    let mut lowerer = Lowerer::new(src, base_dir, opts);
    for s in &expansion.stmts {
        lowerer.stmt(*s, &expansion.frames);
    }
    lowerer.finish(&expansion.frames)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sdlc_ir::Node;

    fn run(src: &str) -> (sdlc_ir::Scene, Vec<(String, String)>) {
        let (ast, parse_diags) = sdlc_parser::parse(FileId(0), src.as_bytes());
        // The scenes here parse without errors (a typographic minus is a warning).
        assert!(
            !parse_diags.iter().any(Diagnostic::is_error),
            "{src}: {parse_diags:?}"
        );
        let file = SourceFile::new("t.sdl", src.as_bytes().to_vec());
        let (scene, diags) = lower_ast(&ast, &file, Path::new("/nonexistent"), &Options::default());
        let diags = diags
            .iter()
            .map(|d| {
                (
                    d.code.as_str().to_string(),
                    src.get(d.primary_span().range()).unwrap_or("").to_string(),
                )
            })
            .collect();
        (scene, diags)
    }

    fn transform_of(scene: &sdlc_ir::Scene, node: usize) -> [f64; 12] {
        match &scene.nodes[node] {
            Node::Primitive { transform, .. } => scene.transforms[transform.index()].0,
            Node::Boolean { .. } => panic!("boolean"),
        }
    }

    #[test]
    fn glowing_scene() {
        let src = include_str!("../../../scenes/seed-glowing.sdl");
        let (s, d) = run(src);
        assert!(d.is_empty(), "{d:?}");
        assert_eq!(s.objects.len(), 3);
        assert_eq!(s.lights.len(), 1);
        assert_eq!(s.settings.background, [0.0, 0.0, 0.5]);
        assert_eq!(transform_of(&s, 0), sdlc_ir::Transform::IDENTITY.0);
        let (sn, cs) = sin_cos_degrees(45.0);
        assert_eq!(
            transform_of(&s, 1),
            [
                cs * 0.5,
                -sn * 0.5,
                0.0,
                2.0, //
                sn * 0.5,
                cs * 0.5,
                0.0,
                0.0, //
                0.0,
                0.0,
                2.0,
                0.0
            ]
        );
        assert_eq!(
            transform_of(&s, 2),
            [1.0, 0.0, 0.0, -2.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        );
        // Two materials: red glow and green glow (the cone shares the sphere's).
        assert_eq!(s.materials.len(), 2);
        assert_eq!(s.materials[0].emissive, [0.8, 0.0, 0.0]);
        assert_eq!(s.materials[1].emissive, [0.0, 1.0, 0.0]);
        assert_eq!(s.transforms.len(), 3, "the last push/pop makes no object");
        assert!(s.needs.shadows && !s.needs.csg && !s.needs.reflection);
        assert_eq!(s.origins.nodes.len(), 3);
        assert_eq!(s.origins.nodes[0].line, 9);
    }

    #[test]
    fn boolean_tree() {
        let src = include_str!("../../../scenes/seed-boolean.sdl");
        let (s, d) = run(src);
        assert!(d.is_empty(), "{d:?}");
        assert_eq!(s.objects, [sdlc_ir::Idx::new(4), sdlc_ir::Idx::new(11)]);
        let shape = |i: usize| match &s.nodes[i] {
            Node::Primitive { shape, .. } => format!("{shape:?}"),
            Node::Boolean { op, left, right } => {
                format!("{op:?}({},{})", left.index(), right.index())
            }
        };
        let all: Vec<String> = (0..s.nodes.len()).map(shape).collect();
        // intersection(cube, union(tetrahedron, buckyball)), then
        // difference(tetrahedron, intersection(plane, union(torus, dodecahedron))).
        assert_eq!(
            all,
            [
                "Cube",
                "Tetrahedron",
                "Buckyball",
                "Union(1,2)",
                "Intersection(0,3)",
                "Tetrahedron",
                "Plane",
                "Torus",
                "Dodecahedron",
                "Union(7,8)",
                "Intersection(6,9)",
                "Difference(5,10)"
            ]
        );
        assert!(s.needs.csg);
    }

    #[test]
    fn lstack_has_twelve_cubes() {
        let src = include_str!("../../../scenes/lstack.sdl");
        let (s, d) = run(src);
        assert!(d.iter().all(|(c, _)| c == "SDL0002"), "{d:?}");
        assert_eq!(s.objects.len(), 12);
        let t: Vec<[f64; 3]> = (0..12)
            .map(|i| {
                let m = transform_of(&s, i);
                [m[3], m[7], m[11]]
            })
            .collect();
        assert_eq!(
            t[0..4],
            [
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [0.0, 2.0, 0.0],
                [0.0, 4.0, 0.0]
            ]
        );
        assert_eq!(
            t[4..8],
            [
                [3.0, 2.0, 4.0],
                [4.0, 2.0, 4.0],
                [3.0, 3.0, 4.0],
                [3.0, 4.0, 4.0]
            ]
        );
        assert_eq!(
            t[8..12],
            [
                [-3.0, -2.0, -4.0],
                [-2.0, -2.0, -4.0],
                [-3.0, -1.0, -4.0],
                [-3.0, 0.0, -4.0]
            ]
        );
        assert_eq!(s.materials.len(), 1);
        assert_eq!(s.materials[0].diffuse, [0.9, 0.1, 0.1]);
    }

    #[test]
    fn diagnostics_of_the_state_machine() {
        let (s, d) = run(
            "pop scale 1 0 1 rotate 5 0 0 0 push translate 1 0 0 light 0 0 0 1 1 1 \
             diffuse -1 0 0 transparency 2 union sphere camera 1 1 1 0 0 0 0 1 0 40 \
             camera 1 1 1 1 1 1 0 1 0 40",
        );
        let codes: Vec<&str> = d.iter().map(|(c, _)| c.as_str()).collect();
        assert_eq!(
            codes,
            [
                "SDL2001", "SDL2002", "SDL2003", "SDL3004", "SDL2006", "SDL3005", "SDL2004",
                "SDL2005", "SDL3002"
            ]
        );
        assert_eq!(d[1].1, "0");
        assert_eq!(d[2].1, "0 0 0");
        assert_eq!(s.objects.len(), 1, "the lone left operand is kept");
        assert_eq!(s.materials[0].diffuse, [0.8, 0.8, 0.8]);
        assert_eq!(s.materials[0].transparency, 2.0);
    }

    #[test]
    fn pixmaps_and_textures() {
        let (s, d) = run("makePixmap 1 a.bmp makePixmap 2 b.bmp texture 1 sphere texture 3 cube");
        let codes: Vec<&str> = d.iter().map(|(c, _)| c.as_str()).collect();
        assert_eq!(codes, ["SDL2009", "SDL2009", "SDL2010", "SDL3007"]);
        assert_eq!(s.pixmaps.len(), 1);
        assert_eq!(s.pixmaps[0].path, "a.bmp");
        assert!(s.needs.textures);
        assert_eq!(d[2].1, "3");
    }

    #[test]
    fn near_singular_is_warned_once() {
        let (_, d) = run("scale 1e-6 1e-6 1 scale 1e-6 1 1 sphere scale 1 1 0.5 cube");
        assert_eq!(d, [("SDL3003".to_string(), "scale 1e-6 1 1".to_string())]);
    }

    #[test]
    fn missing_mesh_still_makes_an_object_and_is_read_once() {
        let (s, d) = run("mesh pawn.3vn mesh pawn.3vn");
        assert_eq!(s.objects.len(), 2);
        assert_eq!(s.meshes.len(), 1);
        assert_eq!(d, [("SDL2007".to_string(), "mesh".to_string())]);
        assert!(s.needs.meshes);
    }

    /// A FIFO with no writer (which would block any reader forever) and a directory, made in
    /// a private temporary directory: only regular files are read, everything else is refused
    /// from its metadata. (The machine's own devices are never touched.)
    #[test]
    fn files_that_are_not_regular_are_not_read() {
        let dir = std::env::temp_dir().join(format!("sdlc-lower-fifo-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("folder.3vn")).expect("scratch directory");
        let made = std::process::Command::new("mkfifo")
            .arg(dir.join("endless.3vn"))
            .arg(dir.join("endless.bmp"))
            .status()
            .expect("mkfifo runs");
        assert!(made.success(), "mkfifo failed");
        let mut sources = SourceMap::new();
        let src = "mesh endless.3vn mesh folder.3vn makePixmap 1 endless.bmp texture 1 sphere";
        let file = sources.add("t.sdl", src.as_bytes().to_vec());
        let (s, d) = compile(&sources, file, &dir);
        let _ = std::fs::remove_dir_all(&dir);
        let codes: Vec<&str> = d.iter().map(|d| d.code.as_str()).collect();
        assert_eq!(codes, ["SDL2007", "SDL2007", "SDL2009"]);
        assert_eq!(s.objects.len(), 3);
    }

    #[test]
    fn repeated_problems_inside_expansions_are_reported_once() {
        let (s, d) = run("def p { pop sphere } def q { use p use p use p } use q use q pop");
        assert_eq!(
            d,
            [
                ("SDL2001".to_string(), "pop".to_string()),
                ("SDL2001".to_string(), "pop".to_string())
            ]
        );
        assert_eq!(s.objects.len(), 6);
        let (ast, _) = sdlc_parser::parse(
            FileId(0),
            b"def p { pop } def q { use p use p use p } use q use q",
        );
        let file = SourceFile::new("t.sdl", Vec::new());
        let (_, diags) = lower_ast(&ast, &file, Path::new("."), &Options::default());
        assert_eq!(diags.len(), 1);
        assert!(
            diags[0].notes.iter().any(|n| n.contains("5 more times")),
            "{:?}",
            diags[0].notes
        );
    }
}
