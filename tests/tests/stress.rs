//! Numerical stress suite, end to end (compile + render): a translation sweep of the benchmark
//! scene, scale invariance at tiny and huge scales, near-degenerate shapes and cameras, and CSG
//! with coincident faces. Each case must render (or be refused with a diagnostic) and give a
//! sane image: never a NaN pixel, and the same picture as its well-conditioned twin.
//!
//! NaN detection: the renderer counts non-finite samples (`RenderOutput::nonfinite_samples`,
//! which must be 0) and writes them as black; in addition every Whitted scene here has a
//! non-black background and a non-zero ambient term on every surface, so an all-black pixel
//! can only be a NaN or a lost ray and is counted as one.

use sdlc_render::testkit::stress;
use sdlc_render::{Image, Integrator, RenderOptions};
use sdlc_span::SourceMap;
use std::path::Path;

const W: u32 = 160;
const H: u32 = 120;

fn render_src(src: &str, integrator: Integrator) -> Result<Image, String> {
    render_with(src, integrator, &RenderOptions::default())
}

/// `src` rendered at W × H, 1 spp, with the camera overrides (`eye`, `look`, `up`, `fov`) of
/// `camera`.
fn render_with(src: &str, integrator: Integrator, camera: &RenderOptions) -> Result<Image, String> {
    let mut sources = SourceMap::new();
    let id = sources.add("stress.sdl", src.as_bytes().to_vec());
    let base = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (scene, diags) = sdlc_lower::compile(&sources, id, base);
    let errors: Vec<&str> = diags
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.message.as_str())
        .collect();
    if !errors.is_empty() {
        return Err(format!("diagnostics: {}", errors.join("; ")));
    }
    let opts = RenderOptions {
        width: W,
        height: H,
        spp: 1,
        seed: 0,
        threads: 2,
        integrator,
        eye: camera.eye,
        look: camera.look,
        up: camera.up,
        fov: camera.fov,
        ..RenderOptions::default()
    };
    let out = sdlc_render::render(&scene, &opts, base, &|_| {}).map_err(|d| {
        let m: Vec<String> = d.iter().map(|d| d.message.clone()).collect();
        format!("render refused: {}", m.join("; "))
    })?;
    assert_eq!(out.nonfinite_samples, 0, "non-finite samples");
    assert_eq!((out.image.width, out.image.height), (W, H));
    assert_eq!(out.image.rgb.len(), (W * H * 3) as usize);
    Ok(out.image)
}

fn black_pixels(img: &Image) -> usize {
    img.rgb.chunks(3).filter(|p| p == &[0, 0, 0]).count()
}

/// Fraction of pixels whose every channel is within `tol` levels of `b` (the shared helper of
/// the stress suite and the accuracy harness).
fn agreement(a: &Image, b: &Image, tol: u8) -> f64 {
    stress::agreement(a, b, tol)
}

/// Pixels that differ from the background colour `bg` by more than 2 levels in some channel.
fn covered(img: &Image, bg: [u8; 3]) -> usize {
    img.rgb
        .chunks(3)
        .filter(|p| p.iter().zip(bg).any(|(x, y)| x.abs_diff(y) > 2))
        .count()
}

fn fmt(v: f64) -> String {
    format!("{v:e}")
}

// ---------------------------------------------------------------------------------------------
// Translation sweep

/// `whitted.sdl` with camera, lights and every object moved by (d, d, d)
/// ([`stress::translated`]: camera and light coordinates shifted in the text, one
/// `translate d d d` before the object section).
fn translated_whitted(src: &str, d: f64) -> String {
    translated(src, d, d)
}

/// `src` with its lights and objects moved by (d, d, d) and its camera by (c, c, c).
fn translated(src: &str, d: f64, c: f64) -> String {
    stress::translated(src, d, c).expect("no object section found")
}

/// `../shared/bench/whitted.sdl`; `None` (the test is skipped, and says so) when it is
/// absent, except under `CI=true`, where its absence fails the test.
fn whitted_source() -> Option<String> {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/bench/whitted.sdl"
    );
    let src = std::fs::read_to_string(p).ok();
    if src.is_none() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true but {p} is missing"
        );
        eprintln!("skipped: {p} is absent");
    }
    src
}

#[test]
fn translation_sweep_keeps_the_image() {
    let Some(src) = whitted_source() else { return };
    let base = render_src(&src, Integrator::Whitted).unwrap_or_else(|e| panic!("D = 0: {e}"));
    assert_eq!(black_pixels(&base), 0);
    assert!(
        covered(&base, [26, 26, 77]) > (W * H / 2) as usize,
        "the scene fills the view"
    );
    for d in [1e3, 1e5, 1e7, 1e8, 1e9, 1e10, 1e12] {
        let moved = translated_whitted(&src, d);
        let img =
            render_src(&moved, Integrator::Whitted).unwrap_or_else(|e| panic!("D = {d:e}: {e}"));
        assert_moved_keeps_the_picture("translation", &base, &img, d);
    }
}

/// The bound of the translation sweep: at least 99.9 % of the pixels within 2/255 of D = 0
/// (99 % beyond 1e10, where the input's own rounding reaches 1e-4), and no NaN pixel.
fn assert_moved_keeps_the_picture(what: &str, base: &Image, img: &Image, d: f64) {
    let agree = agreement(base, img, 2);
    eprintln!(
        "{what} D = {d:e}: {:.3} % of pixels within 2/255 of D = 0",
        agree * 100.0
    );
    assert!(
        agree >= if d > 1e10 { 0.99 } else { 0.999 },
        "{what} D = {d:e}: only {:.3} % of pixels within 2/255 of D = 0",
        agree * 100.0
    );
    assert_eq!(black_pixels(img), 0, "{what} D = {d:e}: NaN (black) pixels");
}

/// The eye and look-at point of `src`'s camera statement.
fn camera_of(src: &str) -> Option<([f64; 3], [f64; 3])> {
    let line = src
        .lines()
        .find(|l| l.trim_start().starts_with("camera "))?;
    let n: Vec<f64> = line
        .split_whitespace()
        .skip(1)
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    Some(([*n.first()?, n[1], n[2]], [*n.get(3)?, n[4], *n.get(5)?]))
}

/// The render frame follows the *effective* camera: the scene's own camera stays where it was
/// (far from the objects, which are moved by D) and `--eye`/`--look` put it back with them.
/// Tracing in the file camera's frame would be tracing in the world frame here.
#[test]
fn camera_overrides_far_from_the_origin_keep_the_image() {
    let Some(src) = whitted_source() else { return };
    let base = render_src(&src, Integrator::Whitted).unwrap_or_else(|e| panic!("D = 0: {e}"));
    let Some((eye, look)) = camera_of(&src) else {
        panic!("whitted.sdl has no camera statement")
    };
    for d in [1e8, 1e10, 1e12] {
        let moved = translated(&src, d, 0.0);
        let at = |p: [f64; 3]| Some(p.map(|x| x + d));
        let camera = RenderOptions {
            eye: at(eye),
            look: at(look),
            ..RenderOptions::default()
        };
        let img = render_with(&moved, Integrator::Whitted, &camera)
            .unwrap_or_else(|e| panic!("D = {d:e}: {e}"));
        assert_moved_keeps_the_picture("overrides", &base, &img, d);
    }
}

/// The normals and depth integrators read the hit point and the camera: the render frame must
/// not move them either.
#[test]
fn debug_integrators_far_from_the_origin_keep_the_image() {
    let Some(src) = whitted_source() else { return };
    for integrator in [Integrator::Normals, Integrator::Depth] {
        let base = render_src(&src, integrator).unwrap_or_else(|e| panic!("D = 0: {e}"));
        let img = render_src(&translated_whitted(&src, 1e10), integrator)
            .unwrap_or_else(|e| panic!("D = 1e10: {e}"));
        let agree = agreement(&base, &img, 2);
        assert!(
            agree >= 0.999,
            "{integrator:?} at D = 1e10: only {:.3} % of pixels within 2/255 of D = 0",
            agree * 100.0
        );
    }
}

#[test]
fn translated_source_moves_camera_lights_and_objects() {
    let src = "camera 0 3 -10  0 1 0  0 1 0  38.5\nlight 10 15 -10  0.8 0.8 0.8\n\
               defaultMaterials\npush translate -2 1 0 sphere pop\n";
    let t = translated_whitted(src, 1e3);
    assert_eq!(
        t,
        "camera 1e3 1.003e3 9.9e2 1e3 1.001e3 1e3 0e0 1e0 0e0 3.85e1\nlight 1.01e3 1.015e3 9.9e2 8e-1 8e-1 8e-1\n\
         translate 1e3 1e3 1e3\ndefaultMaterials\npush translate -2 1 0 sphere pop\n"
    );
}

// ---------------------------------------------------------------------------------------------
// Scale invariance: the same scene built at scale s (camera, lights and objects) must render
// the same picture, since lights have no fall-off. The objects are disjoint and share no face
// (coincident faces would make the picture depend on rounding, scale or not).

fn scaled_scene(s: f64) -> String {
    let v = |x: f64| fmt(x * s);
    format!(
        "camera {} {} {}  0 {} 0  0 1 0  40\n\
         background 0.2 0.3 0.5\nglobalAmbient 1 1 1\nmaxRecursionDepth 3\n\
         minReflectivity 0.01\nminTransparency 0.01\n\
         light {} {} {}  0.8 0.8 0.8\nlight {} {} {}  0.4 0.4 0.4\n\
         scale {} {} {}\n\
         ambient 0.1 0.1 0.1 diffuse 0.6 0.6 0.6\n\
         push rotate -90 1 0 0 scale 4 4 1 square pop\n\
         ambient 0.1 0.05 0.05 diffuse 0.7 0.2 0.2 specular 0.5 0.5 0.5 specularExponent 40\n\
         push translate -1.5 1 0 sphere pop\n\
         ambient 0.05 0.1 0.05 diffuse 0.2 0.7 0.2 reflectivity 0.3\n\
         push translate 1.5 0 0 rotate -90 1 0 0 cylinder pop\n\
         ambient 0.05 0.05 0.1 diffuse 0.2 0.2 0.7 reflectivity 0 transparency 0.5 speedOfLight 0.8\n\
         push translate 0 0 -1.5 rotate -90 1 0 0 cone pop\n\
         ambient 0.1 0.1 0.05 diffuse 0.6 0.6 0.2 transparency 0 speedOfLight 1\n\
         push translate 0 0.3 2 rotate -90 1 0 0 torus pop\n\
         translate 0 0.6 -4 scale 0.6 0.6 0.6\n\
         difference cube push scale 1.2 0.5 0.5 sphere pop\n",
        v(0.0),
        v(4.0),
        v(-8.0),
        v(0.5),
        v(6.0),
        v(10.0),
        v(-6.0),
        v(-8.0),
        v(6.0),
        v(-2.0),
        fmt(s),
        fmt(s),
        fmt(s),
    )
}

#[test]
fn tiny_and_huge_scales_render_like_unit_scale() {
    let unit = render_src(&scaled_scene(1.0), Integrator::Whitted)
        .unwrap_or_else(|e| panic!("s = 1: {e}"));
    assert_eq!(black_pixels(&unit), 0);
    assert!(
        covered(&unit, [51, 77, 128]) > (W * H / 4) as usize,
        "the objects fill the view"
    );
    for s in [1e-6, 1e6] {
        let img = render_src(&scaled_scene(s), Integrator::Whitted)
            .unwrap_or_else(|e| panic!("s = {s:e}: {e}"));
        assert_eq!(black_pixels(&img), 0, "s = {s:e}: NaN (black) pixels");
        let agree = agreement(&unit, &img, 2);
        eprintln!(
            "scale s = {s:e}: {:.3} % of pixels within 2/255 of s = 1",
            agree * 100.0
        );
        assert!(
            agree >= 0.999,
            "s = {s:e}: only {:.3} % of pixels within 2/255 of s = 1",
            agree * 100.0
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Near-degenerate shapes and cameras. "Sane" = no NaN and stable: moving the camera by a
// hair (1e-7 of the scene size) changes at most 1 % of the pixels, and the shape is visible.

fn degenerate_scene(eye: [f64; 3], look: [f64; 3], up: [f64; 3], objects: &str) -> String {
    format!(
        "camera {} {} {}  {} {} {}  {} {} {}  40\nbackground 0.2 0.3 0.5\nglobalAmbient 1 1 1\n\
         light 5 8 6  0.8 0.8 0.8\nambient 0.15 0.15 0.15 diffuse 0.6 0.5 0.4 specular 0.3 0.3 0.3 \
         specularExponent 20\n{objects}\n",
        eye[0], eye[1], eye[2], look[0], look[1], look[2], up[0], up[1], up[2]
    )
}

fn check_stable(name: &str, eye: [f64; 3], look: [f64; 3], objects: &str) -> Image {
    check_stable_up(name, eye, look, [0.0, 1.0, 0.0], objects)
}

fn check_stable_up(
    name: &str,
    eye: [f64; 3],
    look: [f64; 3],
    up: [f64; 3],
    objects: &str,
) -> Image {
    let nudged = [eye[0] + 1e-7, eye[1] - 1e-7, eye[2] + 1e-7];
    let mut first = None;
    for integrator in [Integrator::Whitted, Integrator::Normals] {
        let a = render_src(&degenerate_scene(eye, look, up, objects), integrator)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let b = render_src(&degenerate_scene(nudged, look, up, objects), integrator)
            .unwrap_or_else(|e| panic!("{name} (nudged): {e}"));
        if integrator == Integrator::Whitted {
            assert_eq!(black_pixels(&a), 0, "{name}: NaN (black) pixels");
            assert_eq!(black_pixels(&b), 0, "{name} (nudged): NaN (black) pixels");
        }
        let agree = agreement(&a, &b, 2);
        assert!(
            agree >= 0.99,
            "{name} ({integrator:?}): a 1e-7 camera nudge changed {:.2} % of pixels",
            (1.0 - agree) * 100.0
        );
        if first.is_none() {
            first = Some(a);
        }
    }
    let img = first.unwrap_or_else(|| unreachable!());
    assert!(
        covered(&img, [51, 77, 128]) > 50,
        "{name}: the shape is visible"
    );
    img
}

#[test]
fn thin_tapered_cylinder_looks_like_a_cone() {
    // Seen from the side: radius 1 at z = 0 tapering to 1e-9 (or 0) at z = 1.
    let eye = [0.3, 4.0, 0.5];
    let look = [0.0, 0.0, 0.5];
    let thin = check_stable("taperedCylinder 1e-9", eye, look, "taperedCylinder 1e-9");
    let cone = check_stable("cone", eye, look, "cone");
    let agree = agreement(&thin, &cone, 2);
    assert!(
        agree >= 0.999,
        "taperedCylinder 1e-9 differs from cone on {:.2} % of pixels",
        (1.0 - agree) * 100.0
    );
}

#[test]
fn camera_along_a_cylinder_wall() {
    // The central ray runs exactly along the wall line x = 1, y = 0 of the generic cylinder.
    check_stable(
        "along the wall",
        [1.0, 0.0, -5.0],
        [1.0, 0.0, 0.5],
        "cylinder",
    );
    // And exactly along the rim of a cap, grazing both the cap plane and the wall.
    check_stable_up(
        "along the rim",
        [1.0, -5.0, 1.0],
        [1.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
        "cylinder",
    );
}

#[test]
fn rays_through_a_cone_apex() {
    // The central ray passes exactly through the apex (0 0 1), along the axis and obliquely.
    check_stable(
        "apex along the axis",
        [0.0, 0.0, 6.0],
        [0.0, 0.0, 1.0],
        "cone",
    );
    check_stable("apex obliquely", [3.0, 2.0, 4.0], [0.0, 0.0, 1.0], "cone");
    check_stable(
        "thin apex",
        [3.0, 2.0, 4.0],
        [0.0, 0.0, 1.0],
        "taperedCylinder 1e-9",
    );
}

#[test]
fn csg_with_coincident_faces() {
    let eye = [3.0, 2.5, 4.0];
    let look = [0.0, 0.0, 0.0];
    let plain = check_stable("cube", eye, look, "cube");
    // The union and intersection of a solid with itself are that solid.
    for op in ["union cube cube", "intersection cube cube"] {
        let img = check_stable(op, eye, look, op);
        let agree = agreement(&plain, &img, 2);
        assert!(
            agree >= 0.999,
            "`{op}` differs from `cube` on {:.2} % of pixels",
            (1.0 - agree) * 100.0
        );
    }
    // Two cubes sharing the face x = 1 (a union of touching boxes, and a difference whose cut
    // is flush with a face): rendered without NaN and stable.
    for op in [
        "union cube push translate 2 0 0 cube pop",
        "difference cube push translate 1 0 0 scale 1 0.5 0.5 cube pop",
    ] {
        let _ = check_stable(op, eye, look, op);
    }
    // A solid minus itself is empty: nothing but background.
    let empty = render_src(
        &degenerate_scene(eye, look, [0.0, 1.0, 0.0], "difference cube cube"),
        Integrator::Whitted,
    )
    .unwrap_or_else(|e| panic!("difference cube cube: {e}"));
    assert_eq!(
        covered(&empty, [51, 77, 128]),
        0,
        "`difference cube cube` is not empty"
    );
    // Faces that coincide over an area: removing the upper half z in [0, 2] of a box whose
    // side faces it shares leaves the lower half (the coincident side faces must go), and
    // adding a box that shares those faces gives the union's plain box.
    let pairs = [
        (
            "difference cube push translate 0 0 1 cube pop",
            "push translate 0 0 -0.5 scale 1 1 0.5 cube pop",
        ),
        (
            "union cube push translate 0 0 1 cube pop",
            "push translate 0 0 0.5 scale 1 1 1.5 cube pop",
        ),
        (
            "intersection cube push translate 0 0 1 cube pop",
            "push translate 0 0 0.5 scale 1 1 0.5 cube pop",
        ),
    ];
    for (op, twin) in pairs {
        let a = check_stable(op, eye, look, op);
        let b = check_stable(twin, eye, look, twin);
        let agree = agreement(&a, &b, 2);
        eprintln!("`{op}` vs `{twin}`: {:.3} % agree", agree * 100.0);
        assert!(
            agree >= 0.999,
            "`{op}` differs from `{twin}` on {:.2} % of pixels",
            (1.0 - agree) * 100.0
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Torus: ray sets with 50-digit reference roots (tests/stress/torus/generate.py): near, far 1e3,
// far 1e5 and grazing rays for tubes 0.2 (SDL's torus) and 0.3, and a thin torus (r/R = 1e-3),
// all through the renderer's solver (`sdlc_render::geometry::torus::torus_with_tube`).

fn torus_set(stem: &str) -> Vec<stress::TorusRay> {
    let path = format!("{}/stress/torus/{stem}.csv", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    stress::parse_torus_csv(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn torus_roots_match_the_50_digit_reference() {
    let mut report = Vec::new();
    let mut failed = false;
    for (stem, tube) in [
        ("near_r0.2", 0.2),
        ("far1e3_r0.2", 0.2),
        ("far1e5_r0.2", 0.2),
        ("grazing_r0.2", 0.2),
        ("near_r0.3", 0.3),
        ("far1e3_r0.3", 0.3),
        ("far1e5_r0.3", 0.3),
        ("grazing_r0.3", 0.3),
        ("thin_r1e-3", 1e-3),
    ] {
        let rays = torus_set(stem);
        assert!(rays.len() >= 200, "{stem}: {} rays", rays.len());
        let (mut missed, mut false_hits) = (0, 0);
        let mut dt = Vec::new();
        for r in &rays {
            match (r.t, stress::torus_first_hit(r.o, r.d, tube)) {
                (Some(_), None) => missed += 1,
                (None, Some(_)) => false_hits += 1,
                (Some(a), Some(b)) => dt.push((a - b).abs()),
                (None, None) => {}
            }
        }
        dt.sort_by(f64::total_cmp);
        let p99 = dt
            .get((dt.len() * 99).div_ceil(100).saturating_sub(1))
            .copied()
            .unwrap_or(0.0);
        let max = dt.last().copied().unwrap_or(0.0);
        // Ring radius 1, so |Δt| is already in units of it.
        failed |= missed > 0 || false_hits > 0 || p99 > 1e-9;
        report.push(format!(
            "{stem}: {} rays, {} hits, missed {missed}, false {false_hits}, |dt| p99 {p99:.2e} max {max:.2e}",
            rays.len(),
            dt.len()
        ));
    }
    eprintln!("{}", report.join("\n"));
    assert!(!failed, "{}", report.join("\n"));
}

// ---------------------------------------------------------------------------------------------
// Degenerate mesh faces (tests/stress/mesh/): a closed pyramid; the same plus a zero-area
// (collinear) triangle and a face with a repeated vertex, both with a zero-length normal, which
// must change nothing; and the pyramid with one real face's normal of zero length, which must
// render without NaN or be refused with a diagnostic.

#[test]
fn degenerate_mesh_faces() {
    let eye = [2.5, 2.0, -3.5];
    let look = [0.0, 0.5, 0.0];
    let clean = check_stable("pyramid", eye, look, "mesh stress/mesh/pyramid.3vn");
    let degenerate = check_stable(
        "pyramid with degenerate faces",
        eye,
        look,
        "mesh stress/mesh/pyramid-degenerate.3vn",
    );
    let agree = agreement(&clean, &degenerate, 2);
    assert!(
        agree >= 0.999,
        "degenerate faces changed {:.2} % of pixels",
        (1.0 - agree) * 100.0
    );
    let src = degenerate_scene(
        eye,
        look,
        [0.0, 1.0, 0.0],
        "mesh stress/mesh/pyramid-zero-normal.3vn",
    );
    match render_src(&src, Integrator::Whitted) {
        Ok(img) => {
            eprintln!(
                "zero-length normal: rendered, {} pixels covered",
                covered(&img, [51, 77, 128])
            );
            assert_eq!(
                black_pixels(&img),
                0,
                "zero-length normal: NaN (black) pixels"
            );
        }
        Err(e) => {
            eprintln!("zero-length normal: {e}");
            assert!(
                e.starts_with("diagnostics") || e.starts_with("render refused"),
                "{e}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Adaptive anti-aliasing end to end: deterministic for any thread count, and closer to a
// high-sample reference than one sample per pixel at a fraction of the uniform cost.

fn render_whitted(src: &str, w: u32, h: u32, opts: RenderOptions) -> sdlc_render::RenderOutput {
    let mut sources = SourceMap::new();
    let id = sources.add("whitted.sdl", src.as_bytes().to_vec());
    let base = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (scene, diags) = sdlc_lower::compile(&sources, id, base);
    assert!(!diags.iter().any(|d| d.is_error()), "whitted.sdl compiles");
    let opts = RenderOptions {
        width: w,
        height: h,
        ..opts
    };
    let out =
        sdlc_render::render(&scene, &opts, base, &|_| {}).unwrap_or_else(|_| panic!("renders"));
    assert_eq!(out.nonfinite_samples, 0);
    out
}

fn rmse(a: &[f64], b: &[f64]) -> f64 {
    let s: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x.clamp(0.0, 1.0) - y.clamp(0.0, 1.0)).powi(2))
        .sum();
    (s / a.len() as f64).sqrt()
}

#[test]
fn adaptive_sampling_is_deterministic_and_converges() {
    let Some(src) = whitted_source() else { return };
    let (w, h) = (80, 60);
    let base = RenderOptions {
        threads: 1,
        seed: 3,
        ..RenderOptions::default()
    };
    let reference = render_whitted(
        &src,
        w,
        h,
        RenderOptions {
            spp: 16,
            seed: 99,
            ..base.clone()
        },
    );
    let one = render_whitted(
        &src,
        w,
        h,
        RenderOptions {
            spp: 1,
            ..base.clone()
        },
    );
    let adaptive = Some(sdlc_render::film::adaptive::AdaptiveOptions::default());
    let a1 = render_whitted(
        &src,
        w,
        h,
        RenderOptions {
            adaptive,
            ..base.clone()
        },
    );
    let a2 = render_whitted(
        &src,
        w,
        h,
        RenderOptions {
            adaptive,
            threads: 2,
            ..base.clone()
        },
    );
    assert_eq!(
        a1.image.rgb, a2.image.rgb,
        "thread count changed the adaptive image"
    );
    assert_eq!(a1.stats, a2.stats);
    let e_one = rmse(&one.linear, &reference.linear);
    let e_adaptive = rmse(&a1.linear, &reference.linear);
    let rays_per_pixel = a1.stats.primary as f64 / f64::from(w * h);
    eprintln!(
        "adaptive: RMSE {e_adaptive:.5} with {rays_per_pixel:.2} camera rays a pixel; 1 spp {e_one:.5}"
    );
    assert!(
        e_adaptive < 0.5 * e_one,
        "adaptive RMSE {e_adaptive} vs 1 spp {e_one}"
    );
    assert!(
        rays_per_pixel < 16.0,
        "adaptive used {rays_per_pixel} camera rays a pixel"
    );
}
