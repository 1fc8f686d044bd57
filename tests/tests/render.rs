//! End-to-end tests of the ray tracer: analytic pixels, every shape from outside and inside,
//! CSG, hostile inputs, determinism, the torus against an independent reference, and small
//! golden images (`tests/golden/*.png`; `UPDATE_GOLDEN=1` rewrites them, a failing comparison
//! writes the actual image and a diff to `target/render-failures/`).

// Tables of test cases are tuples; naming each type would not make them clearer.
#![allow(clippy::type_complexity)]

use sdlc_ir::{BoolOp, Material, Scene, Shape};
use sdlc_render::testkit::{SceneBuilder, rotate, scale, translate};
use sdlc_render::{Integrator, RenderOptions, RenderOutput};
use std::path::{Path, PathBuf};

fn opts(w: u32, h: u32) -> RenderOptions {
    RenderOptions {
        width: w,
        height: h,
        threads: 1,
        ..RenderOptions::default()
    }
}

fn run(scene: &Scene, o: &RenderOptions) -> RenderOutput {
    let out = sdlc_render::render(scene, o, Path::new("."), &|_| {}).expect("renders");
    assert_eq!(out.nonfinite_samples, 0, "no sample may be NaN or infinite");
    assert!(out.linear.iter().all(|c| c.is_finite()));
    assert_eq!(out.image.rgb.len(), (o.width * o.height * 3) as usize);
    out
}

fn px(out: &RenderOutput, i: u32, j: u32) -> [f64; 3] {
    let k = ((j * out.image.width + i) * 3) as usize;
    [out.linear[k], out.linear[k + 1], out.linear[k + 2]]
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

/// A 9×9 camera on +z at distance 5 looking at the origin: the centre pixel's ray is exactly
/// (0, 0, −1).
fn axis_camera(b: &mut SceneBuilder) {
    b.camera([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0], 30.0);
}

/// Distance along the centre ray to the first hit, through the depth integrator
/// (grey = f / (f + t), f = |eye − look|); `None` for a miss.
fn centre_depth(scene: &Scene) -> Option<f64> {
    let mut o = opts(9, 9);
    o.integrator = Integrator::Depth;
    let out = run(scene, &o);
    let g = px(&out, 4, 4)[0];
    let c = &scene.settings.camera;
    let f = (0..3)
        .map(|k| (c.eye[k] - c.look[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    (g > 0.0).then(|| f * (1.0 / g - 1.0))
}

fn one_shape(
    shape: Shape,
    eye: [f64; 3],
    look: [f64; 3],
    up: [f64; 3],
    t: &[sdlc_ir::Transform],
) -> Scene {
    let mut b = SceneBuilder::new();
    b.camera(eye, look, up, 30.0);
    for m in t {
        b.apply(*m);
    }
    b.shape(shape);
    b.build()
}

#[test]
fn diffuse_sphere_centre_pixel_is_the_shading_formula() {
    let mut b = SceneBuilder::new();
    axis_camera(&mut b);
    b.light([3.0, 0.0, 5.0], [0.9, 0.8, 0.7]);
    b.material = Material {
        ambient: [0.2, 0.1, 0.05],
        diffuse: [0.6, 0.5, 0.4],
        specular: [0.3, 0.3, 0.3],
        specular_exponent: 10.0,
        emissive: [0.01, 0.02, 0.03],
        ..Material::default()
    };
    b.shape(Shape::Sphere);
    let out = run(&b.build(), &opts(9, 9));
    // Hit (0, 0, 1), m = (0, 0, 1), s = (3, 0, 4)/5, v = (0, 0, 1), h = normalize(s + v).
    let ms = 0.8;
    let h: [f64; 3] = [0.6, 0.0, 1.8];
    let mh = 1.8 / (h[0] * h[0] + h[2] * h[2]).sqrt();
    let m = &b.material;
    let mut want = [0.0; 3];
    for k in 0..3 {
        want[k] = m.emissive[k]
            + 0.1 * m.ambient[k]
            + [0.9, 0.8, 0.7][k] * (m.diffuse[k] * ms + m.specular[k] * mh.powf(10.0));
    }
    let got = px(&out, 4, 4);
    assert!(close(got, want, 1e-12), "{got:?} vs {want:?}");
    // Bytes are round(255·c).
    let k = ((4 * 9 + 4) * 3) as usize;
    for (c, w) in want.iter().enumerate() {
        assert_eq!(out.image.rgb[k + c], (255.0 * w).round() as u8);
    }
}

/// A plane at z = 0 seen from above, a light at (10, 0, 10) and a unit sphere at (5, 0, 5)
/// right on the segment from the origin to the light.
fn shadow_scene(blocker_transparency: f64) -> (Scene, Material) {
    let mut b = SceneBuilder::new();
    b.camera([0.0, 0.0, 10.0], [0.0; 3], [0.0, 1.0, 0.0], 20.0);
    b.light([10.0, 0.0, 10.0], [1.0, 0.9, 0.8]);
    let floor = Material {
        ambient: [0.3, 0.2, 0.1],
        diffuse: [0.5, 0.6, 0.7],
        emissive: [0.05, 0.0, 0.0],
        ..Material::default()
    };
    b.material = floor.clone();
    b.shape(Shape::Plane);
    b.material = Material {
        transparency: blocker_transparency,
        ..Material::default()
    };
    b.apply(translate(5.0, 0.0, 5.0)).shape(Shape::Sphere);
    (b.build(), floor)
}

#[test]
fn a_point_in_shadow_is_exactly_ambient_plus_emissive() {
    let (scene, m) = shadow_scene(0.0);
    let out = run(&scene, &opts(9, 9));
    let want = [0.0, 1.0, 2.0].map(|k: f64| {
        let k = k as usize;
        m.emissive[k] + 0.1 * m.ambient[k]
    });
    assert_eq!(px(&out, 4, 4), want);
    assert!(out.stats.shadow > 0);
}

#[test]
fn a_transparent_blocker_passes_its_transparency_once() {
    let (scene, m) = shadow_scene(0.25);
    let out = run(&scene, &opts(9, 9));
    let ms = std::f64::consts::FRAC_1_SQRT_2;
    let lc = [1.0, 0.9, 0.8];
    let want =
        [0, 1, 2].map(|k| m.emissive[k] + 0.1 * m.ambient[k] + 0.25 * lc[k] * m.diffuse[k] * ms);
    assert!(
        close(px(&out, 4, 4), want, 1e-12),
        "{:?} vs {want:?}",
        px(&out, 4, 4)
    );
}

#[test]
fn every_shape_from_outside() {
    let z5 = ([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0]);
    let side = ([5.0, 0.0, 0.5], [0.0, 0.0, 0.5], [0.0, 0.0, 1.0]);
    let cases: Vec<(&str, Shape, ([f64; 3], [f64; 3], [f64; 3]), f64)> = vec![
        ("sphere", Shape::Sphere, z5, 4.0),
        ("cube", Shape::Cube, z5, 4.0),
        ("cylinder cap", Shape::Cylinder, z5, 4.0),
        ("cylinder wall", Shape::Cylinder, side, 4.0),
        ("cone wall", Shape::Cone, side, 4.5),
        ("tapered wall", Shape::TaperedCylinder(0.5), side, 4.25),
        ("square", Shape::Square, z5, 5.0),
        ("plane", Shape::Plane, z5, 5.0),
        (
            "torus top",
            Shape::Torus,
            ([1.0, 0.0, 5.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            4.8,
        ),
    ];
    for (name, shape, (eye, look, up), want) in cases {
        let t = centre_depth(&one_shape(shape, eye, look, up, &[]));
        assert!(
            t.is_some_and(|t| (t - want).abs() < 1e-9),
            "{name}: {t:?}, want {want}"
        );
    }
    // Two-sided surfaces seen from below.
    let below = ([0.0, 0.0, -5.0], [0.0; 3], [0.0, 1.0, 0.0]);
    for shape in [Shape::Square, Shape::Plane] {
        let t = centre_depth(&one_shape(shape, below.0, below.1, below.2, &[]));
        assert!(
            t.is_some_and(|t| (t - 5.0).abs() < 1e-9),
            "{shape:?} from below: {t:?}"
        );
    }
    // The torus's hole and a transformed sphere.
    assert_eq!(
        centre_depth(&one_shape(Shape::Torus, z5.0, z5.1, z5.2, &[])),
        None
    );
    let t = centre_depth(&one_shape(
        Shape::Sphere,
        z5.0,
        z5.1,
        z5.2,
        &[translate(0.0, 0.0, 1.0), scale(0.5, 0.5, 2.0)],
    ));
    assert!(t.is_some_and(|t| (t - 2.0).abs() < 1e-9), "{t:?}");
    // The octahedron's face x + y + z = 1 seen along the diagonal.
    let e = 5.0 / 3f64.sqrt();
    let t = centre_depth(&one_shape(
        Shape::Octahedron,
        [e, e, e],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        &[],
    ));
    let want = 5.0 - 1.0 / 3f64.sqrt();
    assert!(
        t.is_some_and(|t| (t - want).abs() < 1e-9),
        "octahedron: {t:?}, want {want}"
    );
    // The other built-in meshes are hit inside their bounding box [-1, 1]³.
    for shape in [
        Shape::Tetrahedron,
        Shape::Dodecahedron,
        Shape::Icosahedron,
        Shape::Buckyball,
        Shape::Diamond,
    ] {
        let t = centre_depth(&one_shape(
            shape,
            [0.1, 0.2, 5.0],
            [0.1, 0.2, 0.0],
            [0.0, 1.0, 0.0],
            &[],
        ));
        assert!(
            t.is_some_and(|t| (4.0 - 1e-9..=6.0).contains(&t)),
            "{shape:?}: {t:?}"
        );
    }
    let t = centre_depth(&one_shape(
        Shape::Teapot,
        [0.0, 0.5, 5.0],
        [0.0, 0.5, 0.0],
        [0.0, 1.0, 0.0],
        &[],
    ));
    assert!(t.is_some_and(|t| (3.0..5.0).contains(&t)), "teapot: {t:?}");
}

#[test]
fn every_solid_from_inside() {
    let s2 = [scale(2.0, 2.0, 2.0)];
    let cases: Vec<(
        &str,
        Shape,
        [f64; 3],
        [f64; 3],
        [f64; 3],
        &[sdlc_ir::Transform],
        f64,
    )> = vec![
        (
            "sphere",
            Shape::Sphere,
            [0.0; 3],
            [0.0, 0.0, -1.0],
            [0.0, 1.0, 0.0],
            &s2,
            2.0,
        ),
        (
            "cube",
            Shape::Cube,
            [0.0; 3],
            [0.0, 0.0, -1.0],
            [0.0, 1.0, 0.0],
            &s2,
            2.0,
        ),
        (
            "cylinder",
            Shape::Cylinder,
            [0.0, 0.0, 0.5],
            [1.0, 0.0, 0.5],
            [0.0, 0.0, 1.0],
            &[],
            1.0,
        ),
        (
            "cylinder cap",
            Shape::Cylinder,
            [0.0, 0.0, 0.5],
            [0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0],
            &[],
            0.5,
        ),
        (
            "cone",
            Shape::Cone,
            [0.0, 0.0, 0.25],
            [1.0, 0.0, 0.25],
            [0.0, 0.0, 1.0],
            &[],
            0.75,
        ),
        (
            "torus",
            Shape::Torus,
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            [0.0, 1.0, 0.0],
            &[],
            0.2,
        ),
        (
            "plane",
            Shape::Plane,
            [0.0, 0.0, -3.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            &[],
            3.0,
        ),
    ];
    for (name, shape, eye, look, up, t, want) in cases {
        let got = centre_depth(&one_shape(shape, eye, look, up, t));
        assert!(
            got.is_some_and(|g| (g - want).abs() < 1e-9),
            "{name}: {got:?}, want {want}"
        );
    }
    // Inside a closed mesh too.
    let got = centre_depth(&one_shape(
        Shape::Octahedron,
        [0.0; 3],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 0.0],
        &[],
    ));
    let want = 1.0 / 3f64.sqrt();
    assert!(
        got.is_some_and(|g| (g - want).abs() < 1e-9),
        "octahedron inside: {got:?}"
    );
}

fn csg(
    op: BoolOp,
    a: (Shape, &[sdlc_ir::Transform]),
    b: (Shape, &[sdlc_ir::Transform]),
    eye: [f64; 3],
    look: [f64; 3],
) -> Scene {
    let mut sb = SceneBuilder::new();
    sb.camera(eye, look, [0.0, 1.0, 0.0], 30.0);
    for m in a.1 {
        sb.apply(*m);
    }
    let l = sb.node(a.0);
    sb.identity();
    for m in b.1 {
        sb.apply(*m);
    }
    let r = sb.node(b.0);
    let n = sb.boolean(op, l, r);
    sb.object(n);
    sb.build()
}

#[test]
fn csg_union_intersection_difference() {
    let z5 = [0.0, 0.0, 5.0];
    let o = [0.0; 3];
    let left = [translate(-0.5, 0.0, 0.0)];
    let right = [translate(0.5, 0.0, 0.0)];
    // A lens: both spheres cover x = 0 up to z = √0.75.
    let t = centre_depth(&csg(
        BoolOp::Intersection,
        (Shape::Sphere, &left),
        (Shape::Sphere, &right),
        z5,
        o,
    ));
    assert!(
        t.is_some_and(|t| (t - (5.0 - 0.75f64.sqrt())).abs() < 1e-9),
        "{t:?}"
    );
    let t = centre_depth(&csg(
        BoolOp::Union,
        (Shape::Sphere, &left),
        (Shape::Sphere, &right),
        z5,
        o,
    ));
    assert!(
        t.is_some_and(|t| (t - (5.0 - 0.75f64.sqrt())).abs() < 1e-9),
        "{t:?}"
    );
    // Cube minus a sphere of radius 1.3: the centre is hollowed through, the corners stay.
    let big = [scale(1.3, 1.3, 1.3)];
    assert_eq!(
        centre_depth(&csg(
            BoolOp::Difference,
            (Shape::Cube, &[]),
            (Shape::Sphere, &big),
            z5,
            o
        )),
        None
    );
    let t = centre_depth(&csg(
        BoolOp::Difference,
        (Shape::Cube, &[]),
        (Shape::Sphere, &big),
        [0.95, 0.95, 5.0],
        [0.95, 0.95, 0.0],
    ));
    assert!(t.is_some_and(|t| (t - 4.0).abs() < 1e-9), "{t:?}");
    // Intersection of non-overlapping solids is empty.
    let far = [translate(5.0, 0.0, 0.0)];
    assert_eq!(
        centre_depth(&csg(
            BoolOp::Intersection,
            (Shape::Sphere, &[]),
            (Shape::Sphere, &far),
            z5,
            o
        )),
        None
    );
}

#[test]
fn csg_difference_flips_the_cutters_normal() {
    // Cube minus a sphere of radius 0.5 at (0, 0, 1): the centre ray meets the cutter's inner
    // surface at z = 0.5, whose outward normal (of the result) is +z.
    let cutter = [translate(0.0, 0.0, 1.0), scale(0.5, 0.5, 0.5)];
    let scene = csg(
        BoolOp::Difference,
        (Shape::Cube, &[]),
        (Shape::Sphere, &cutter),
        [0.0, 0.0, 5.0],
        [0.0; 3],
    );
    let t = centre_depth(&scene);
    assert!(t.is_some_and(|t| (t - 4.5).abs() < 1e-9), "{t:?}");
    let mut o = opts(9, 9);
    o.integrator = Integrator::Normals;
    let out = run(&scene, &o);
    assert!(
        close(px(&out, 4, 4), [0.5, 0.5, 1.0], 1e-12),
        "{:?}",
        px(&out, 4, 4)
    );
}

#[test]
fn csg_coincident_surfaces() {
    let (z5, o) = ([0.0, 0.0, 5.0], [0.0; 3]);
    assert_eq!(
        centre_depth(&csg(
            BoolOp::Difference,
            (Shape::Cube, &[]),
            (Shape::Cube, &[]),
            z5,
            o
        )),
        None,
        "A − A is empty"
    );
    for op in [BoolOp::Union, BoolOp::Intersection] {
        let t = centre_depth(&csg(op, (Shape::Sphere, &[]), (Shape::Sphere, &[]), z5, o));
        assert!(
            t.is_some_and(|t| (t - 4.0).abs() < 1e-12),
            "{op:?} A A: {t:?}"
        );
    }
}

#[test]
fn deeply_nested_booleans_need_no_deep_stack() {
    // A chain of 20 000 unions: evaluated bottom-up, not by recursion.
    let mut b = SceneBuilder::new();
    axis_camera(&mut b);
    b.apply(scale(0.01, 0.01, 0.01));
    let mut acc = b.node(Shape::Sphere);
    for k in 0..20_000 {
        b.identity();
        b.apply(translate((k % 100) as f64 * 1e-3, 0.0, 0.0))
            .apply(scale(0.01, 0.01, 0.01));
        let s = b.node(Shape::Sphere);
        acc = b.boolean(BoolOp::Union, acc, s);
    }
    b.object(acc);
    let scene = b.build();
    let out = run(&scene, &opts(3, 3));
    assert_ne!(
        px(&out, 1, 1),
        [0.0, 0.0, 0.6],
        "the centre sees the spheres"
    );
}

fn showcase_ir() -> Scene {
    let mut b = SceneBuilder::new();
    b.camera([0.0, 3.0, -10.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0], 38.5);
    let s = &mut b.scene.settings;
    s.background = [0.1, 0.1, 0.3];
    s.global_ambient = [1.0; 3];
    s.max_recursion_depth = 5;
    s.min_reflectivity = 0.0039;
    s.min_transparency = 0.0039;
    b.light([10.0, 15.0, -10.0], [0.8; 3])
        .light([-10.0, 10.0, -5.0], [0.5; 3]);
    let mat = |a: [f64; 3], d: [f64; 3]| Material {
        ambient: a,
        diffuse: d,
        specular: [0.5; 3],
        specular_exponent: 50.0,
        ..Material::default()
    };
    b.material = mat([0.06; 3], [0.48; 3]);
    b.apply(rotate(-90.0, 1.0, 0.0, 0.0))
        .shape(Shape::Plane)
        .identity();
    b.material = Material {
        reflectivity: 0.8,
        ..mat([0.01; 3], [0.04; 3])
    };
    b.apply(translate(-2.0, 1.0, 0.0))
        .shape(Shape::Sphere)
        .identity();
    b.material = Material {
        reflectivity: 0.1,
        transparency: 0.9,
        speed_of_light: 0.67,
        ..mat([0.0; 3], [0.1; 3])
    };
    b.apply(translate(2.0, 1.0, -1.0))
        .shape(Shape::Sphere)
        .identity();
    b.material = mat([0.09, 0.02, 0.02], [0.63, 0.14, 0.14]);
    b.apply(translate(0.0, 0.5, -2.5))
        .apply(scale(0.5, 0.5, 0.5))
        .shape(Shape::Cone)
        .identity();
    b.material = mat([0.09, 0.07, 0.02], [0.63, 0.49, 0.14]);
    b.apply(translate(0.0, 0.75, 3.0))
        .apply(rotate(30.0, 0.0, 1.0, 0.0))
        .apply(scale(0.75, 0.75, 0.75))
        .shape(Shape::Cube)
        .identity();
    b.material = mat([0.08, 0.03, 0.08], [0.56, 0.21, 0.56]);
    b.apply(translate(0.0, 0.3, -5.0))
        .apply(rotate(-90.0, 1.0, 0.0, 0.0))
        .shape(Shape::Torus)
        .identity();
    b.material = Material {
        specular_fraction: 0.5,
        surface_roughness: 0.3,
        speed_of_light: 0.5,
        ..mat([0.02, 0.09, 0.02], [0.14, 0.63, 0.14])
    };
    b.apply(translate(-3.5, 0.6, -2.0))
        .apply(scale(0.6, 0.6, 0.6))
        .shape(Shape::Icosahedron)
        .identity();
    b.material = mat([0.03, 0.08, 0.08], [0.21, 0.56, 0.56]);
    b.apply(translate(-4.5, 0.8, 3.0))
        .apply(rotate(-20.0, 0.0, 1.0, 0.0))
        .apply(scale(0.8, 0.8, 0.8));
    let c = b.node(Shape::Cube);
    b.apply(scale(1.3, 1.3, 1.3));
    let s = b.node(Shape::Sphere);
    let d = b.boolean(BoolOp::Difference, c, s);
    b.object(d);
    b.build()
}

#[test]
fn deterministic_for_any_thread_count() {
    let scene = showcase_ir();
    let mut o = opts(32, 24);
    o.spp = 3;
    o.seed = 42;
    let first = run(&scene, &o);
    for threads in [2, 4] {
        o.threads = threads;
        let again = run(&scene, &o);
        assert_eq!(first.image.rgb, again.image.rgb, "{threads} threads");
        assert_eq!(first.stats, again.stats);
        assert_eq!(first.linear, again.linear);
    }
    assert_eq!(first.stats.primary, 32 * 24 * 3);
    assert!(first.stats.reflected > 0 && first.stats.refracted > 0 && first.stats.shadow > 0);
}

#[test]
fn hostile_inputs_give_finite_pixels_and_no_panic() {
    // Huge, tiny and far-away versions of the same scene: the picture must not change much.
    let base = {
        let mut o = opts(16, 12);
        o.integrator = Integrator::Whitted;
        run(&shadow_scene(0.0).0, &o)
    };
    for (k, s) in [(1e-150, 0.0), (1e150, 0.0), (1.0, 1e9)] {
        let (mut scene, _) = shadow_scene(0.0);
        // Scale and shift the whole world: transforms, lights and camera.
        let m = sdlc_render::testkit::mul(&translate(s, s, s), &scale(k, k, k));
        for t in &mut scene.transforms {
            *t = sdlc_render::testkit::mul(&m, t);
        }
        for l in &mut scene.lights {
            l.position = l.position.map(|x| x * k + s);
        }
        let c = &mut scene.settings.camera;
        c.eye = c.eye.map(|x| x * k + s);
        c.look = c.look.map(|x| x * k + s);
        let out = run(&scene, &opts(16, 12));
        let differ = out
            .image
            .rgb
            .iter()
            .zip(&base.image.rgb)
            .filter(|(a, b)| a.abs_diff(**b) > 2)
            .count();
        assert!(differ <= 3, "scale {k}, shift {s}: {differ} bytes differ");
        // The same through the BVH (the crowd is far off to the side at any scale).
        let mut crowd = with_crowd(shadow_scene(0.0).0);
        for t in &mut crowd.transforms {
            *t = sdlc_render::testkit::mul(&m, t);
        }
        crowd.lights = scene.lights.clone();
        crowd.settings.camera = scene.settings.camera.clone();
        let out = run(&crowd, &opts(16, 12));
        let differ = out
            .image
            .rgb
            .iter()
            .zip(&base.image.rgb)
            .filter(|(a, b)| a.abs_diff(**b) > 2)
            .count();
        assert!(
            differ <= 3,
            "BVH, scale {k}, shift {s}: {differ} bytes differ"
        );
    }
    // A camera exactly in the plane of a plane and a square: grazing rays.
    let mut b = SceneBuilder::new();
    b.camera([0.0, -5.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 60.0);
    b.light([0.0, 0.0, 3.0], [1.0; 3]);
    b.shape(Shape::Plane)
        .shape(Shape::Square)
        .shape(Shape::Torus)
        .shape(Shape::Cone);
    run(&b.build(), &opts(16, 12));
    // Degenerate camera (eye = look, up parallel to the view) and a nearly singular object.
    let mut b = SceneBuilder::new();
    b.camera([1.0; 3], [1.0; 3], [0.0; 3], 1e-3);
    b.apply(scale(1e-300, 1.0, 1.0)).shape(Shape::Sphere);
    run(&b.build(), &opts(8, 6));
    // A singular transform skips its object with a diagnostic.
    let mut b = SceneBuilder::new();
    axis_camera(&mut b);
    b.apply(scale(0.0, 1.0, 1.0)).shape(Shape::Sphere);
    let out = run(&b.build(), &opts(9, 9));
    assert_eq!(out.diagnostics.len(), 1);
    assert_eq!(out.diagnostics[0].code.as_str(), "SDL4005");
    assert_eq!(
        px(&out, 4, 4),
        [0.0, 0.0, 0.6],
        "background where the skipped sphere was"
    );
}

#[test]
fn invalid_ir_is_an_error_not_a_panic() {
    let mut b = SceneBuilder::new();
    b.shape(Shape::Sphere);
    let good = b.build();
    let mut bad = good.clone();
    bad.objects.push(sdlc_ir::Idx::new(99));
    let mut fwd = good.clone();
    fwd.nodes.push(sdlc_ir::Node::Boolean {
        op: BoolOp::Union,
        left: sdlc_ir::Idx::new(1),
        right: sdlc_ir::Idx::new(0),
    });
    let mut nan = good.clone();
    nan.materials[0].diffuse[1] = f64::NAN;
    let mut mat = good.clone();
    if let sdlc_ir::Node::Primitive { material, .. } = &mut mat.nodes[0] {
        *material = sdlc_ir::Idx::new(7);
    }
    let mut angle = good.clone();
    angle.settings.camera.view_angle = 0.0;
    for s in [bad, fwd, nan, mat, angle] {
        let r = sdlc_render::render(&s, &opts(4, 3), Path::new("."), &|_| {});
        assert!(r.is_err_and(|d| !d.is_empty()));
    }
    let mut o = opts(1 << 16, 1 << 16);
    o.spp = 2;
    let r = sdlc_render::render(&good, &o, Path::new("."), &|_| {});
    assert!(r.is_err_and(|d| d[0].code.as_str() == "SDL5002"));
    // Too many pixels even at one sample: refused before anything is allocated.
    let o = opts(1 << 14, 1 << 14);
    let r = sdlc_render::render(&good, &o, Path::new("."), &|_| {});
    assert!(r.is_err_and(|d| d[0].code.as_str() == "SDL5002"));
}

/// Independent torus reference on the exact signed distance to the tube,
/// sqrt((ρ − 1)² + z²) − 0.2 (1-Lipschitz, so a step of the distance cannot jump over the
/// surface): sphere tracing with steps of at least 1e-7, then bisection on the sign once a
/// sample is inside. Returns `Ok(Some(t))` for a hit, `Ok(None)` for a clear miss and
/// `Err(())` when the ray comes within 1e-10 of the surface without a sample inside (a graze
/// too shallow to call in f64).
fn torus_reference(o: [f64; 3], d: [f64; 3]) -> Result<Option<f64>, ()> {
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let d = [d[0] / len, d[1] / len, d[2] / len];
    let sdf = |t: f64| {
        let p = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
        ((p[0] * p[0] + p[1] * p[1]).sqrt() - 1.0).hypot(p[2]) - 0.2
    };
    let dist = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt();
    let tmax = dist + 2.0;
    let (mut t, mut prev) = (0.0, 0.0);
    let mut min = f64::INFINITY;
    while t < tmax {
        let s = sdf(t);
        if s < 0.0 {
            let (mut lo, mut hi) = (prev, t);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if sdf(mid) >= 0.0 { lo = mid } else { hi = mid }
            }
            return Ok(Some(0.5 * (lo + hi) / len));
        }
        min = min.min(s);
        prev = t;
        t += s.max(1e-7);
    }
    if min < 1e-10 { Err(()) } else { Ok(None) }
}

#[test]
fn torus_matches_an_independent_reference_near_far_and_grazing() {
    use glam::DVec3;
    use sdlc_render::geometry::shapes::Analytic;
    use sdlc_render::testkit::Rng;
    let mut rng = Rng(0x1234_5678_9abc_def0);
    let mut rays = Vec::new();
    for dist in [5.0, 1e3, 1e5] {
        for _ in 0..300 {
            let o = rng.direction_in_ball(1e-3f64.sqrt()) * dist;
            let target = rng.direction_in_ball(1e-3f64.sqrt()) * DVec3::new(1.2, 1.2, 0.2);
            rays.push(("far", o, (target - o).normalize()));
        }
    }
    // Grazing: tangent to the tube within 1e-3 rad.
    for _ in 0..300 {
        let th = rng.next_f64() * std::f64::consts::TAU;
        let ph = rng.next_f64() * std::f64::consts::TAU;
        let c = DVec3::new(th.cos(), th.sin(), 0.0);
        let n = DVec3::new(th.cos() * ph.cos(), th.sin() * ph.cos(), ph.sin());
        let p = c + n * 0.2;
        let tan = n.cross(rng.direction_in_ball(1e-3f64.sqrt())).normalize();
        let ang = (2.0 * rng.next_f64() - 1.0) * 1e-3;
        let d = tan * ang.cos() - n * ang.sin();
        rays.push(("grazing", p - d * 5.0, d));
    }
    let (mut hits, mut misses, mut skipped) = (0, 0, 0);
    for (kind, o, d) in rays {
        let spans = Analytic::Torus.spans(o, d);
        let got = spans
            .as_slice()
            .iter()
            .flat_map(|i| [i.lo.t, i.hi.t])
            .find(|&t| t > 0.0);
        // The closest-hit fast path agrees with the full crossing list.
        let first = Analytic::Torus
            .closest(o, d, 0.0, f64::INFINITY)
            .map(|(b, _)| b.t);
        assert_eq!(first, got, "{kind}: closest vs spans, o {o:?} d {d:?}");
        match torus_reference(o.to_array(), d.to_array()) {
            Err(()) => skipped += 1,
            Ok(None) => {
                misses += 1;
                assert_eq!(got, None, "{kind}: false hit, o {o:?} d {d:?}");
            }
            Ok(Some(want)) => {
                hits += 1;
                let got =
                    got.unwrap_or_else(|| panic!("{kind}: missed hit at {want}, o {o:?} d {d:?}"));
                let tol = 1e-9 * (1.0 + o.length());
                assert!(
                    (got - want).abs() < tol,
                    "{kind}: t {got} vs {want}, o {o:?} d {d:?}"
                );
            }
        }
    }
    assert!(hits > 300 && misses > 100, "hits {hits} misses {misses}");
    assert!(skipped < 30, "{skipped} rays too close to call");
}

// ---- golden images ----

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn compile_file(path: &Path) -> Scene {
    let bytes = std::fs::read(path).expect("scene file");
    let mut map = sdlc_span::SourceMap::new();
    let id = map.add(path.display().to_string(), bytes);
    let (scene, diags) = sdlc_lower::compile(&map, id, path.parent().unwrap_or(Path::new(".")));
    assert!(
        diags.iter().all(|d| !d.is_error()),
        "{}: {diags:?}",
        path.display()
    );
    scene
}

/// Compares with `tests/golden/<name>.png` per channel within `tol`; `UPDATE_GOLDEN=1`
/// writes the golden instead.
fn golden(name: &str, out: &RenderOutput, tol: u8) {
    let (w, h) = (out.image.width, out.image.height);
    let path = repo().join("tests/golden").join(format!("{name}.png"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap_or(Path::new("."))).expect("dir");
        image::save_buffer(&path, &out.image.rgb, w, h, image::ExtendedColorType::Rgb8)
            .expect("write golden");
        return;
    }
    let want = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (UPDATE_GOLDEN=1 writes it)", path.display()))
        .to_rgb8();
    assert_eq!((want.width(), want.height()), (w, h), "{name}: size");
    let diff: Vec<u8> = want
        .as_raw()
        .iter()
        .zip(&out.image.rgb)
        .map(|(a, b)| a.abs_diff(*b))
        .collect();
    let bad = diff.iter().filter(|&&d| d > tol).count();
    if bad > 0 {
        let dir = repo().join("target/render-failures");
        let _ = std::fs::create_dir_all(&dir);
        let _ = image::save_buffer(
            dir.join(format!("{name}.actual.png")),
            &out.image.rgb,
            w,
            h,
            image::ExtendedColorType::Rgb8,
        );
        let amp: Vec<u8> = diff.iter().map(|d| d.saturating_mul(8)).collect();
        let _ = image::save_buffer(
            dir.join(format!("{name}.diff.png")),
            &amp,
            w,
            h,
            image::ExtendedColorType::Rgb8,
        );
        panic!(
            "{name}: {bad} channel values differ by more than {tol}; see {}",
            dir.display()
        );
    }
}

#[test]
fn golden_showcase_ir() {
    golden("showcase-ir-64x48", &run(&showcase_ir(), &opts(64, 48)), 2);
}

#[test]
fn golden_scene_files() {
    for name in [
        "seed-glowing",
        "seed-boolean",
        "lstack",
        "whitted-showcase",
        "table-teapot",
    ] {
        let path = repo().join("scenes").join(format!("{name}.sdl"));
        let scene = compile_file(&path);
        golden(&format!("{name}-64x48"), &run(&scene, &opts(64, 48)), 2);
    }
}

/// A black sphere (no ambient, diffuse or emissive) on the axis, with the given reflection
/// and refraction settings, and no lights.
fn black_sphere(reflectivity: f64, transparency: f64, speed: f64, depth: u32) -> Scene {
    let mut b = SceneBuilder::new();
    axis_camera(&mut b);
    b.scene.settings.max_recursion_depth = depth;
    b.material = Material {
        ambient: [0.0; 3],
        diffuse: [0.0; 3],
        reflectivity,
        transparency,
        speed_of_light: speed,
        ..Material::default()
    };
    b.shape(Shape::Sphere);
    b.build()
}

#[test]
fn refraction_and_reflection_weights_and_cut_offs() {
    let bg = [0.0, 0.0, 0.6];
    // Fully transparent, same speed of light: the centre ray goes straight through both
    // surfaces and sees the background, weighted by transparency 1.
    let out = run(&black_sphere(0.0, 1.0, 1.0, 3), &opts(9, 9));
    assert!(close(px(&out, 4, 4), bg, 1e-12), "{:?}", px(&out, 4, 4));
    // Glass at normal incidence does not bend the centre ray either.
    let out = run(&black_sphere(0.0, 0.8, 0.5, 3), &opts(9, 9));
    assert!(
        close(px(&out, 4, 4), [0.0, 0.0, 0.6 * 0.8 * 0.8], 1e-12),
        "{:?}",
        px(&out, 4, 4)
    );
    // maxRecursionDepth 0: no secondary rays, the sphere looks black and opaque.
    let out = run(&black_sphere(0.9, 0.9, 1.0, 0), &opts(9, 9));
    assert_eq!(px(&out, 4, 4), [0.0; 3]);
    assert_eq!((out.stats.reflected, out.stats.refracted), (0, 0));
    // A transparency that does not pass minTransparency (0.5, strictly) is opaque.
    let out = run(&black_sphere(0.0, 0.5, 1.0, 3), &opts(9, 9));
    assert_eq!(px(&out, 4, 4), [0.0; 3]);
    // A mirror reflects the centre ray straight back: the background, times reflectivity.
    let out = run(&black_sphere(0.75, 0.0, 1.0, 3), &opts(9, 9));
    assert!(
        close(px(&out, 4, 4), [0.0, 0.0, 0.6 * 0.75], 1e-12),
        "{:?}",
        px(&out, 4, 4)
    );
}

#[test]
fn camera_overrides_and_progress() {
    let scene = one_shape(
        Shape::Sphere,
        [0.0, 0.0, 5.0],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        &[],
    );
    let mut o = opts(9, 9);
    o.integrator = Integrator::Depth;
    o.eye = Some([0.0, 10.0, 0.0]);
    o.look = Some([0.0, 0.0, 0.0]);
    o.up = Some([0.0, 0.0, 1.0]);
    o.fov = Some(10.0);
    let rows = std::sync::atomic::AtomicU32::new(0);
    let out = sdlc_render::render(&scene, &o, Path::new("."), &|n| {
        rows.fetch_max(n, std::sync::atomic::Ordering::Relaxed);
    })
    .expect("renders");
    assert_eq!(rows.into_inner(), 9, "progress reaches the last row");
    // From (0, 10, 0) the unit sphere is 9 away; f = 10.
    let g = px(&out, 4, 4)[0];
    assert!((10.0 * (1.0 / g - 1.0) - 9.0).abs() < 1e-9, "{g}");
}

/// `scene` plus 24 small spheres far off to the side: enough finite objects that the
/// renderer uses its BVH instead of testing objects one by one, without changing what the
/// tested pixels see.
fn with_crowd(mut scene: Scene) -> Scene {
    let m = sdlc_ir::Idx::next(&scene.materials);
    scene.materials.push(Material::default());
    for k in 0..24 {
        let t = sdlc_ir::Idx::next(&scene.transforms);
        let x = 200.0 + 3.0 * f64::from(k);
        scene.transforms.push(sdlc_render::testkit::mul(
            &translate(x, 300.0, -200.0),
            &scale(0.5, 0.5, 0.5),
        ));
        let n = sdlc_ir::Idx::next(&scene.nodes);
        scene.nodes.push(sdlc_ir::Node::Primitive {
            shape: Shape::Sphere,
            transform: t,
            material: m,
        });
        scene.objects.push(n);
    }
    scene
}

#[test]
fn the_bvh_path_gives_the_same_answers() {
    // Shadows: opaque and transparent blockers, through the BVH's any-hit traversal.
    for (tr, want_light) in [(0.0, 0.0), (0.25, 0.25)] {
        let (scene, m) = shadow_scene(tr);
        let out = run(&with_crowd(scene), &opts(9, 9));
        let lc = [1.0, 0.9, 0.8];
        let ms = std::f64::consts::FRAC_1_SQRT_2;
        let want = [0, 1, 2]
            .map(|k| m.emissive[k] + 0.1 * m.ambient[k] + want_light * lc[k] * m.diffuse[k] * ms);
        assert!(
            close(px(&out, 4, 4), want, 1e-12),
            "transparency {tr}: {:?} vs {want:?}",
            px(&out, 4, 4)
        );
    }
    // Closest hits of every kind of object, through the BVH's closest-hit traversal.
    let z5 = ([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0]);
    let cases = [
        (one_shape(Shape::Sphere, z5.0, z5.1, z5.2, &[]), 4.0),
        (
            one_shape(
                Shape::Sphere,
                z5.0,
                z5.1,
                z5.2,
                &[translate(0.0, 0.0, 1.0), scale(0.5, 0.5, 2.0)],
            ),
            2.0,
        ),
        (one_shape(Shape::Cube, z5.0, z5.1, z5.2, &[]), 4.0),
        (
            one_shape(
                Shape::Torus,
                [1.0, 0.0, 5.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                &[],
            ),
            4.8,
        ),
        (
            csg(
                BoolOp::Intersection,
                (Shape::Sphere, &[translate(-0.5, 0.0, 0.0)]),
                (Shape::Sphere, &[translate(0.5, 0.0, 0.0)]),
                z5.0,
                z5.1,
            ),
            5.0 - 0.75f64.sqrt(),
        ),
    ];
    for (scene, want) in cases {
        let t = centre_depth(&with_crowd(scene));
        assert!(
            t.is_some_and(|t| (t - want).abs() < 1e-9),
            "{t:?}, want {want}"
        );
    }
    // And the whole showcase, crowd and all, still matches its golden image.
    golden(
        "showcase-ir-64x48",
        &run(&with_crowd(showcase_ir()), &opts(64, 48)),
        2,
    );
}

#[test]
fn total_internal_reflection_inside_a_dense_sphere() {
    // The camera inside a unit sphere at x = 0.9 looking along +z: the ray meets the surface
    // with sin θ1 = 0.9. Leaving glass of speed 0.5 for air, sin θ2 = 1.8: total internal
    // reflection, so the light stays inside (a reflected ray, which sees only the black
    // inside at depth 1). With speed 1 the ray leaves and sees the background.
    for (speed, want, reflected, refracted) in [(1.0, [0.0, 0.0, 0.6], 0, 1), (0.5, [0.0; 3], 1, 0)]
    {
        let mut b = SceneBuilder::new();
        b.camera([0.9, 0.0, 0.0], [0.9, 0.0, 1.0], [0.0, 1.0, 0.0], 30.0);
        b.scene.settings.max_recursion_depth = 1;
        b.material = Material {
            ambient: [0.0; 3],
            diffuse: [0.0; 3],
            transparency: 1.0,
            speed_of_light: speed,
            ..Material::default()
        };
        b.shape(Shape::Sphere);
        let out = run(&b.build(), &opts(1, 1));
        assert!(
            close(px(&out, 0, 0), want, 1e-12),
            "speed {speed}: {:?}",
            px(&out, 0, 0)
        );
        assert_eq!(
            (out.stats.reflected, out.stats.refracted),
            (reflected, refracted),
            "speed {speed}"
        );
    }
}

/// Fresnel reflectance of unpolarised light entering a dielectric of relative index `eta` at
/// incidence cos θᵢ, from Snell's law and the Fresnel equations for the s and p
/// polarisations (Hecht, *Optics*, §4.6): an evaluation independent of the Cook–Torrance
/// "g" form the renderer uses.
fn fresnel_unpolarised(cos_i: f64, eta: f64) -> f64 {
    let sin_t = (1.0 - cos_i * cos_i).sqrt() / eta;
    let cos_t = (1.0 - sin_t * sin_t).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (cos_t - eta * cos_i) / (cos_t + eta * cos_i);
    0.5 * (rs * rs + rp * rp)
}

#[test]
fn fresnel_reference_has_the_published_values() {
    // Glass (n = 1.5): 4 % at normal incidence, 5.0 % at 45°, total at grazing.
    assert!((fresnel_unpolarised(1.0, 1.5) - 0.04).abs() < 1e-15);
    assert!((fresnel_unpolarised(45f64.to_radians().cos(), 1.5) - 0.0503).abs() < 1e-4);
    assert!((fresnel_unpolarised(1e-9, 1.5) - 1.0).abs() < 1e-6);
}

#[test]
fn cook_torrance_centre_pixel() {
    // Speed of light 0.5: Fresnel index 2.
    cook_torrance_case([3.0, 0.0, 5.0], 0.5, 2.0);
    // The default speed of light 1 gives no index of its own: glass's 1.5 is used, so the
    // highlight does not vanish (an index of 1 would make the Fresnel term 0).
    cook_torrance_case([3.0, 0.0, 5.0], 1.0, 1.5);
    // The light at the eye: normal incidence, where every factor has a closed form:
    // D = 1/m², G = 1 and F = ((η − 1)/(η + 1))² (4 % for glass).
    cook_torrance_case([0.0, 0.0, 5.0], 1.0, 1.5);
}

/// The geometry of `diffuse_sphere_centre_pixel_is_the_shading_formula`, lit from `light`,
/// with specularFraction 0.4, roughness 0.3 and the given speed of light and Fresnel index.
/// The expected colour is built from the angles with trigonometry and the Fresnel equations
/// ([`fresnel_unpolarised`]), not from the renderer's algebraic form of the BRDF.
fn cook_torrance_case(light: [f64; 3], speed: f64, eta: f64) {
    let mut b = SceneBuilder::new();
    axis_camera(&mut b);
    b.light(light, [0.9, 0.8, 0.7]);
    b.material = Material {
        ambient: [0.2, 0.1, 0.05],
        diffuse: [0.6, 0.5, 0.4],
        specular: [0.7, 0.7, 0.7],
        specular_fraction: 0.4,
        surface_roughness: 0.3,
        speed_of_light: speed,
        ..Material::default()
    };
    b.shape(Shape::Sphere);
    let out = run(&b.build(), &opts(9, 9));
    // The centre ray hits (0, 0, 1): normal m and view v both +z. The light direction s is
    // at angle θ from m; the half vector h halves it.
    let p = [0.0, 0.0, 1.0];
    let to_light = [light[0] - p[0], light[1] - p[1], light[2] - p[2]];
    let theta = to_light[0].atan2(to_light[2]);
    let (ms, mv) = (theta.cos(), 1.0f64);
    let alpha = theta / 2.0; // between m and h
    let (mh, vh) = (alpha.cos(), alpha.cos());
    let rough = 0.3f64;
    // Beckmann's distribution in its angle form, m = roughness.
    let d = (-(alpha.tan() / rough).powi(2)).exp() / (rough * rough * alpha.cos().powi(4));
    // Torrance–Sparrow masking and shadowing.
    let g = 1.0f64.min(2.0 * mh * mv / vh).min(2.0 * mh * ms / vh);
    let f = fresnel_unpolarised(vh, eta);
    if theta == 0.0 {
        let f0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
        assert!((f - f0).abs() < 1e-15 && (d - 1.0 / (rough * rough)).abs() < 1e-12);
    }
    let ct = f * d * g / (std::f64::consts::PI * mv);
    let m = &b.material;
    let want = [0, 1, 2].map(|k| {
        0.1 * m.ambient[k]
            + [0.9, 0.8, 0.7][k] * (m.diffuse[k] * 0.6 * ms + m.specular[k] * 0.4 * ct)
    });
    assert!(
        close(px(&out, 4, 4), want, 1e-12),
        "light {light:?}, eta {eta}: {:?} vs {want:?}",
        px(&out, 4, 4)
    );
    assert!(ct > 0.01, "a visible highlight: {ct}");
}
