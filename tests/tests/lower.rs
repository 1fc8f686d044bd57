//! Lowering end to end (`sdlc_lower::compile`): IR snapshots of every scene in `scenes/`,
//! exact expectations computed by hand for the seed examples and the Hill corpus, a property
//! test of the CT arithmetic against independently multiplied 4×4 matrices, the IR round
//! trip, and size/time bounds on huge and hostile inputs.

use proptest::prelude::*;
use sdlc_diag::Diagnostic;
use sdlc_ir::{Node, Scene};
use sdlc_span::{FileId, SourceMap};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn compile_bytes(name: &str, bytes: Vec<u8>, base: &Path) -> (Scene, Vec<Diagnostic>, SourceMap) {
    let mut sources = SourceMap::new();
    let file = sources.add(name, bytes);
    let (scene, diags) = sdlc_lower::compile(&sources, file, base);
    (scene, diags, sources)
}

fn compile_path(path: &Path) -> (Scene, Vec<Diagnostic>, SourceMap) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    compile_bytes(&name, bytes, path.parent().unwrap_or(Path::new(".")))
}

fn compile_str(src: &str) -> (Scene, Vec<Diagnostic>) {
    let (s, d, _) = compile_bytes("test.sdl", src.as_bytes().to_vec(), Path::new("."));
    (s, d)
}

fn codes(diags: &[Diagnostic]) -> Vec<&'static str> {
    diags.iter().map(|d| d.code.as_str()).collect()
}

fn errors(diags: &[Diagnostic]) -> Vec<&Diagnostic> {
    diags.iter().filter(|d| d.is_error()).collect()
}

fn matrix(scene: &Scene, node: usize) -> [f64; 12] {
    match &scene.nodes[node] {
        Node::Primitive { transform, .. } => scene.transforms[transform.index()].0,
        Node::Boolean { .. } => panic!("node {node} is a boolean"),
    }
}

fn shape(scene: &Scene, node: usize) -> String {
    match &scene.nodes[node] {
        Node::Primitive { shape, .. } => format!("{shape:?}"),
        Node::Boolean { op, left, right } => format!("{op:?}({}, {})", left.index(), right.index()),
    }
}

#[test]
fn every_scene_snapshots_its_ir() {
    let dir = repo().join("scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("scenes/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "sdl"))
        .collect();
    files.sort();
    assert!(files.len() >= 3);
    for path in files {
        let (scene, diags, sources) = compile_path(&path);
        let src = sources.get(FileId(0)).expect("file");
        let mut text = String::new();
        for d in &diags {
            let lc = src.line_col(d.primary_span().start);
            text.push_str(&format!(
                "{} {} {}:{} {}\n",
                d.code,
                d.severity.as_str(),
                lc.line,
                lc.column,
                d.message
            ));
        }
        text.push_str(&sdlc_ir::to_json(&scene, true));
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        insta::with_settings!({snapshot_path => "snapshots/lower", prepend_module_to_snapshot => false}, {
            insta::assert_snapshot!(name, text);
        });
        // Round trip: the IR reads back equal (bit-exact) unless the scene has errors.
        if errors(&diags).is_empty() {
            let json = sdlc_ir::to_json(&scene, false);
            let back = sdlc_ir::from_json(FileId(1), json.as_bytes());
            assert_eq!(back.as_ref(), Ok(&scene), "{}", path.display());
            assert_eq!(
                sdlc_ir::to_json(&scene, true),
                sdlc_ir::to_json(&back.expect("ok"), true)
            );
        }
        // Deterministic: a second compile gives the same bytes.
        let (again, _, _) = compile_path(&path);
        assert_eq!(
            sdlc_ir::to_json(&again, true),
            sdlc_ir::to_json(&scene, true)
        );
    }
}

#[test]
fn glowing_scene_by_hand() {
    let (s, d, _) = compile_path(&repo().join("scenes/seed-glowing.sdl"));
    // Only the typographic minus warning.
    assert_eq!(codes(&d), ["SDL0002"]);
    assert_eq!(s.objects.len(), 3);
    assert_eq!(s.lights.len(), 1);
    assert_eq!(s.lights[0].position, [0.0, 10.0, 0.0]);
    assert_eq!(s.lights[0].color, [1.0, 1.0, 1.0]);
    assert_eq!(s.settings.background, [0.0, 0.0, 0.5]);
    assert_eq!(shape(&s, 0), "Cube");
    assert_eq!(shape(&s, 1), "Sphere");
    assert_eq!(shape(&s, 2), "Cone");
    assert_eq!(matrix(&s, 0), sdlc_ir::Transform::IDENTITY.0);
    // translate(2,0,0) · rotZ(45°) · scale(.5,.5,2)
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let m = matrix(&s, 1);
    let want = [
        0.5 * c,
        -0.5 * c,
        0.0,
        2.0, //
        0.5 * c,
        0.5 * c,
        0.0,
        0.0, //
        0.0,
        0.0,
        2.0,
        0.0,
    ];
    for (a, b) in m.iter().zip(want) {
        assert!((a - b).abs() < 1e-15, "{m:?}");
    }
    assert_eq!(
        matrix(&s, 2),
        [1.0, 0.0, 0.0, -2.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    );
    let mat = |n: usize| match &s.nodes[n] {
        Node::Primitive { material, .. } => s.materials[material.index()].clone(),
        Node::Boolean { .. } => unreachable!(),
    };
    assert_eq!(mat(0).emissive, [0.8, 0.0, 0.0]);
    assert_eq!(mat(0).ambient, [0.2, 0.2, 0.2]);
    assert_eq!(mat(0).diffuse, [0.8, 0.7, 0.6]);
    assert_eq!(mat(1).emissive, [0.0, 1.0, 0.0]);
    assert_eq!(mat(2), mat(1));
    assert_eq!(s.materials.len(), 2, "equal materials are interned");
    assert_eq!(
        s.transforms.len(),
        3,
        "the object-less push/pop adds no transform"
    );
    assert!(s.needs.shadows);
    assert!(!s.needs.reflection && !s.needs.refraction && !s.needs.csg && !s.needs.meshes);
}

#[test]
fn boolean_example_tree() {
    let (s, d, _) = compile_path(&repo().join("scenes/seed-boolean.sdl"));
    assert!(errors(&d).is_empty(), "{d:?}");
    let all: Vec<String> = (0..s.nodes.len()).map(|i| shape(&s, i)).collect();
    assert_eq!(
        all,
        [
            "Cube",
            "Tetrahedron",
            "Buckyball",
            "Union(1, 2)",
            "Intersection(0, 3)",
            "Tetrahedron",
            "Plane",
            "Torus",
            "Dodecahedron",
            "Union(7, 8)",
            "Intersection(6, 9)",
            "Difference(5, 10)",
        ]
    );
    let objects: Vec<usize> = s.objects.iter().map(|o| o.index()).collect();
    assert_eq!(objects, [4, 11]);
    assert!(s.needs.csg);
    // The buckyball is rotated 180° about (3 4 5): R = 2uuᵀ − I with u = (3,4,5)/√50.
    let m = matrix(&s, 2);
    let u = [3.0, 4.0, 5.0].map(|v: f64| v / 50f64.sqrt());
    for i in 0..3 {
        for j in 0..3 {
            let want = 2.0 * u[i] * u[j] - f64::from(u8::from(i == j));
            assert!((m[i * 4 + j] - want).abs() < 1e-15);
        }
    }
}

#[test]
fn lstack_macro_gives_twelve_cubes() {
    let (s, d, _) = compile_path(&repo().join("scenes/lstack.sdl"));
    assert!(errors(&d).is_empty(), "{d:?}");
    assert_eq!(s.objects.len(), 12);
    let at = |i: usize| {
        let m = matrix(&s, i);
        ([m[3], m[7], m[11]], m[0])
    };
    let want = [
        ([0.0, 0.0, 0.0], 1.0),
        ([2.0, 0.0, 0.0], 1.0),
        ([0.0, 2.0, 0.0], 1.0),
        ([0.0, 4.0, 0.0], 1.0),
        ([3.0, 2.0, 4.0], 0.5),
        ([4.0, 2.0, 4.0], 0.5),
        ([3.0, 3.0, 4.0], 0.5),
        ([3.0, 4.0, 4.0], 0.5),
        ([-3.0, -2.0, -4.0], 0.5),
        ([-2.0, -2.0, -4.0], 0.5),
        ([-3.0, -1.0, -4.0], 0.5),
        ([-3.0, 0.0, -4.0], 0.5),
    ];
    for (i, w) in want.iter().enumerate() {
        assert_eq!(at(i), *w, "cube {i}");
        assert_eq!(shape(&s, i), "Cube");
    }
    // Every cube came from `use Lstack`, with the chain in its origin.
    assert!(s.origins.nodes.iter().all(
        |o| o.expansion.len() == 1 && o.expansion.first().is_some_and(|s| &*s.name == "Lstack")
    ));
    assert_eq!(s.materials.len(), 1);
    assert_eq!(s.lights.len(), 2);
    assert_eq!(s.settings.camera.eye, [12.0, 10.0, 16.0]);
    assert_eq!(s.settings.camera.view_angle, 40.0);
}

/// A file of the real-world corpus, read in place; `None` (the test is skipped) when the
/// corpus is absent, except under `CI=true`, where its absence fails the test.
fn hill(rel: &str) -> Option<PathBuf> {
    let p = repo().join("../shared/hill_sdl_corpus").join(rel);
    assert!(
        p.exists() || std::env::var("CI").as_deref() != Ok("true"),
        "CI=true but {} is missing",
        p.display()
    );
    p.exists().then_some(p)
}

#[test]
fn hill_corpus_my_scene() {
    let Some(path) = hill("jared11asden__computer_graphics/myScene.dat") else {
        return;
    };
    let (s, d, _) = compile_path(&path);
    assert!(errors(&d).is_empty(), "{d:?}");
    assert_eq!(s.objects.len(), 7);
    assert!((0..7).all(|i| shape(&s, i) == "Cube"));
    assert_eq!(s.lights.len(), 1);
    // `push translate 0 .575 0 use cube1 …`: cube1 pops that push; the chair's third push is
    // never popped (the file's last `pop` closes the one before it).
    assert!(codes(&d).contains(&"SDL3002"), "{d:?}");
}

#[test]
fn hill_corpus_hlscene1() {
    let Some(path) = hill("yuzhidi__ComputerGraphicsUsingOpenGL3rdEdition/HLSCENE1.DAT") else {
        return;
    };
    let (s, d, _) = compile_path(&path);
    assert_eq!(s.objects.len(), 25);
    // Hill's polyhedron files are missing: the built-in shapes stand in, each a warning
    // (docs/language.md §2.4); the other two meshes are empty, each an error.
    let meshes = (0..s.nodes.len())
        .filter(|&i| shape(&s, i).starts_with("Mesh"))
        .count();
    assert_eq!(meshes, 2);
    for builtin in ["Buckyball", "Diamond", "Icosahedron"] {
        assert!(
            (0..s.nodes.len()).any(|i| shape(&s, i) == builtin),
            "{builtin}"
        );
    }
    let spheres = (0..s.nodes.len())
        .filter(|&i| shape(&s, i) == "Sphere")
        .count();
    assert_eq!(spheres, 18);
    let named = |code| {
        let mut v: Vec<&str> = d
            .iter()
            .filter(|e| e.code == code)
            .filter_map(|e| e.message.split('`').nth(1))
            .collect();
        v.sort_unstable();
        v
    };
    assert_eq!(errors(&d).len(), 2, "{d:?}");
    assert_eq!(
        named(sdlc_diag::registry::MESH_FILE_UNREADABLE),
        ["barnsimp.3vn", "pawn.3vn"]
    );
    assert_eq!(
        named(sdlc_diag::registry::BUILTIN_FOR_MISSING_MESH),
        ["bucky.3vn", "diamond.3vn", "icosa.3vn"]
    );
    assert_eq!(s.settings.max_recursion_depth, 6);
    assert_eq!(s.lights.len(), 1);
}

/// The CT by plain 4×4 multiplication, written independently of the lowering's code.
fn mul4(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut r = [[0.0; 4]; 4];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

#[derive(Clone, Debug)]
enum Op {
    Translate(f64, f64, f64),
    Scale(f64, f64, f64),
    Rotate(f64, f64, f64, f64),
    Push,
    Pop,
    Object,
}

fn op() -> impl Strategy<Value = Op> {
    let c = || -10.0..10.0f64;
    let f = || prop_oneof![0.2..3.0f64, -3.0..-0.2f64];
    prop_oneof![
        (c(), c(), c()).prop_map(|(x, y, z)| Op::Translate(x, y, z)),
        (f(), f(), f()).prop_map(|(x, y, z)| Op::Scale(x, y, z)),
        (-720.0..720.0f64, c(), c(), c())
            .prop_filter("axis", |(_, x, y, z)| x * x + y * y + z * z > 0.01)
            .prop_map(|(a, x, y, z)| Op::Rotate(a, x, y, z)),
        (0..90i32).prop_map(|k| Op::Rotate(f64::from(k * 90), 0.0, 0.0, 1.0)),
        Just(Op::Push),
        Just(Op::Pop),
        Just(Op::Object),
        Just(Op::Object),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn ct_matches_multiplied_matrices(ops in prop::collection::vec(op(), 1..40)) {
        let id = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
        let mut stack = vec![id];
        let mut src = String::new();
        let mut want = Vec::new();
        let mut underflows = 0;
        for op in &ops {
            let top = *stack.last().expect("never empty");
            match *op {
                Op::Translate(x, y, z) => {
                    src.push_str(&format!("translate {x} {y} {z}\n"));
                    let m = [[1.0, 0.0, 0.0, x], [0.0, 1.0, 0.0, y], [0.0, 0.0, 1.0, z], [0.0, 0.0, 0.0, 1.0]];
                    *stack.last_mut().expect("top") = mul4(&top, &m);
                }
                Op::Scale(x, y, z) => {
                    src.push_str(&format!("scale {x} {y} {z}\n"));
                    let m = [[x, 0.0, 0.0, 0.0], [0.0, y, 0.0, 0.0], [0.0, 0.0, z, 0.0], [0.0, 0.0, 0.0, 1.0]];
                    *stack.last_mut().expect("top") = mul4(&top, &m);
                }
                Op::Rotate(a, x, y, z) => {
                    src.push_str(&format!("rotate {a} {x} {y} {z}\n"));
                    let l = (x * x + y * y + z * z).sqrt();
                    let (ux, uy, uz) = (x / l, y / l, z / l);
                    let (s, c) = a.to_radians().sin_cos();
                    let t = 1.0 - c;
                    // Rodrigues' formula, row by row.
                    let m = [
                        [t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy, 0.0],
                        [t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux, 0.0],
                        [t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c, 0.0],
                        [0.0, 0.0, 0.0, 1.0],
                    ];
                    *stack.last_mut().expect("top") = mul4(&top, &m);
                }
                Op::Push => {
                    src.push_str("push\n");
                    stack.push(top);
                }
                Op::Pop => {
                    src.push_str("pop\n");
                    if stack.len() > 1 { stack.pop(); } else { underflows += 1; }
                }
                Op::Object => {
                    src.push_str("sphere\n");
                    want.push(top);
                }
            }
        }
        let (scene, diags) = compile_str(&src);
        let n_underflow = diags.iter().filter(|d| d.code == sdlc_diag::registry::POP_UNDERFLOW).count();
        prop_assert_eq!(n_underflow, underflows);
        prop_assert_eq!(scene.objects.len(), want.len());
        for (i, w) in want.iter().enumerate() {
            let got = matrix(&scene, scene.objects[i].index());
            for r in 0..3 {
                for c in 0..4 {
                    let (g, e) = (got[r * 4 + c], w[r][c]);
                    let tol = 1e-9 * (1.0 + e.abs().max(w[r].iter().map(|v| v.abs()).fold(0.0, f64::max)));
                    prop_assert!((g - e).abs() <= tol, "object {} m[{}][{}]: {} vs {}\n{}", i, r, c, g, e, src);
                }
            }
        }
    }
}

#[test]
fn macro_bomb_is_rejected_without_expanding() {
    let mut src = String::from("def a0 {sphere}\n");
    for i in 1..=40 {
        src.push_str(&format!("def a{i} {{use a{} use a{}}}\n", i - 1, i - 1));
    }
    src.push_str("use a40\n");
    // 2^40 spheres: refused from the sizes computed before expanding (nothing expanded, no
    // object made); speed is the benchmarks' business, not a timed test's.
    let (scene, diags) = compile_str(&src);
    assert_eq!(codes(&diags), ["SDL1010"]);
    assert!(scene.objects.is_empty());
}

#[test]
fn many_statements_scale() {
    // 50 000 objects in 250 000 statements (debug-build friendly; the bench runs 1M).
    let mut src = String::new();
    for i in 0..50_000 {
        src.push_str(&format!(
            "push translate {} 0 {} scale .5 .5 .5 sphere pop\n",
            i % 100,
            i / 100
        ));
    }
    let (scene, diags) = compile_str(&src);
    assert!(diags.is_empty());
    assert_eq!(scene.objects.len(), 50_000);
    assert_eq!(scene.transforms.len(), 50_000);
    assert_eq!(scene.materials.len(), 1);
    // A macro-heavy variant: 2^16 objects from 17 nested macros.
    let mut src = String::from("def m0 {push translate 1 0 0 sphere pop}\n");
    for i in 1..=16 {
        src.push_str(&format!(
            "def m{i} {{push scale 1 1 1.0001 use m{} pop translate 0 1 0 use m{}}}\n",
            i - 1,
            i - 1
        ));
    }
    src.push_str("use m16\n");
    let (scene, diags) = compile_str(&src);
    assert!(diags.is_empty(), "{diags:?}");
    assert_eq!(scene.objects.len(), 1 << 16);
    assert_eq!(scene.origins.nodes[0].expansion.len(), 17);
}

#[test]
fn macro_bodies_may_pop_and_leave_operands_outside() {
    // `half` pops the caller's push and opens a boolean whose right operand follows the `use`.
    let src =
        "def half { sphere pop union cube } push translate 1 0 0 use half translate 0 5 0 cone";
    let (s, d) = compile_str(src);
    assert!(d.is_empty(), "{d:?}");
    let all: Vec<String> = (0..s.nodes.len()).map(|i| shape(&s, i)).collect();
    assert_eq!(all, ["Sphere", "Cube", "Cone", "Union(1, 2)"]);
    assert_eq!(matrix(&s, 0)[3], 1.0, "the sphere is under the push");
    assert_eq!(matrix(&s, 1)[3], 0.0, "the cube is after the body's pop");
    assert_eq!(matrix(&s, 2)[7], 5.0);
    let objects: Vec<usize> = s.objects.iter().map(|o| o.index()).collect();
    assert_eq!(objects, [0, 3]);
    // The boolean's origin is the `union` inside the body, with its expansion.
    assert_eq!(
        s.origins.nodes[3].expansion.first().map(|e| &*e.name),
        Some("half")
    );
    assert_eq!(s.origins.nodes[2].expansion.len(), 0);
}
