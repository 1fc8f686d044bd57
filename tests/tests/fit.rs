//! `--fit` (`RenderOptions::fit`): the camera keeps its view direction and angle, looks at the
//! bounding sphere of every finite object and backs off until that sphere fits the frame;
//! planes are ignored; a scene with nothing finite keeps its camera. The real-world corpus's
//! camera-less `myScene.dat` goes from a speck to a picture.

use sdlc_ir::{Scene, Shape};
use sdlc_render::testkit::{SceneBuilder, rotate, scale, translate};
use sdlc_render::{Integrator, RenderOptions, RenderOutput};
use sdlc_span::SourceMap;
use std::path::Path;

const W: u32 = 64;
const H: u32 = 48;

fn render(scene: &Scene, fit: bool) -> RenderOutput {
    let o = RenderOptions {
        width: W,
        height: H,
        threads: 1,
        integrator: Integrator::Normals,
        fit,
        ..RenderOptions::default()
    };
    sdlc_render::render(scene, &o, Path::new("."), &|_| {}).expect("renders")
}

/// Pixels the normals integrator paints (it leaves misses black).
fn hits(out: &RenderOutput) -> Vec<(u32, u32)> {
    let mut v = Vec::new();
    for (k, p) in out.image.rgb.chunks(3).enumerate() {
        if p != [0, 0, 0] {
            v.push((k as u32 % W, k as u32 / W));
        }
    }
    v
}

/// A small sphere far to the side of a camera that looks elsewhere.
fn stray_sphere(extra_plane: bool) -> Scene {
    let mut b = SceneBuilder::new();
    b.camera([0.0, 0.0, 10.0], [0.0; 3], [0.0, 1.0, 0.0], 40.0);
    b.apply(translate(30.0, -4.0, 2.0))
        .apply(scale(0.3, 0.3, 0.3))
        .shape(Shape::Sphere);
    if extra_plane {
        // Hill's plane is z = 0 in object space: turned to face up, at y = -50.
        b.identity()
            .apply(translate(0.0, -50.0, 0.0))
            .apply(rotate(-90.0, 1.0, 0.0, 0.0))
            .shape(Shape::Plane);
    }
    b.build()
}

#[test]
fn fit_frames_a_stray_object_and_keeps_the_view_direction() {
    for plane in [false, true] {
        let scene = stray_sphere(plane);
        let before = render(&scene, false);
        let after = render(&scene, true);
        let sphere = |out: &RenderOutput| {
            // With the plane, count only the sphere: its normals are not the plane's (0, 1, 0).
            hits(out)
                .into_iter()
                .filter(|&(x, y)| {
                    let k = ((y * W + x) * 3) as usize;
                    out.image.rgb[k..k + 3] != [128, 255, 128]
                })
                .count()
        };
        assert_eq!(
            sphere(&before),
            0,
            "plane {plane}: the sphere starts out of view"
        );
        let fitted = after.fitted.expect("a finite object to fit");
        // The view direction is kept: eye − look is parallel to the scene's (0, 0, 10).
        let d: Vec<f64> = (0..3).map(|i| fitted.eye[i] - fitted.look[i]).collect();
        assert!(
            d[0].abs() < 1e-9 && d[1].abs() < 1e-9 && d[2] > 0.0,
            "{d:?}"
        );
        // Looking at the sphere's centre, which fills a good part of the frame.
        assert!((fitted.look[0] - 30.0).abs() < 1e-9 && (fitted.look[1] + 4.0).abs() < 1e-9);
        let n = sphere(&after);
        assert!(
            n as f64 > 0.15 * f64::from(W * H),
            "plane {plane}: the sphere covers only {n} pixels"
        );
        // …and nowhere touches the edge of the frame.
        let edge = hits(&after).into_iter().any(|(x, y)| {
            let k = ((y * W + x) * 3) as usize;
            after.image.rgb[k..k + 3] != [128, 255, 128]
                && (x == 0 || y == 0 || x == W - 1 || y == H - 1)
        });
        assert!(!edge, "plane {plane}: the fitted sphere touches the frame");
    }
}

#[test]
fn nothing_finite_keeps_the_camera() {
    let mut b = SceneBuilder::new();
    b.camera([0.0, 5.0, 10.0], [0.0; 3], [0.0, 1.0, 0.0], 40.0);
    b.shape(Shape::Plane);
    let scene = b.build();
    let before = render(&scene, false);
    let after = render(&scene, true);
    assert_eq!(after.fitted, None);
    assert_eq!(before.image.rgb, after.image.rgb);
}

#[test]
fn a_camera_less_corpus_scene_fills_the_frame_with_fit() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/hill_sdl_corpus/jared11asden__computer_graphics/myScene.dat");
    let Ok(bytes) = std::fs::read(&path) else {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{} is missing",
            path.display()
        );
        eprintln!("skipped: {} is absent", path.display());
        return;
    };
    let mut sources = SourceMap::new();
    let id = sources.add("myScene.dat", bytes);
    let base = path.parent().unwrap_or(Path::new("."));
    let (scene, diags) = sdlc_lower::compile(&sources, id, base);
    assert!(!diags.iter().any(|d| d.is_error()), "myScene.dat compiles");
    let share = |out: &RenderOutput| hits(out).len() as f64 / f64::from(W * H);
    let before = share(&render(&scene, false));
    let after = share(&render(&scene, true));
    assert!(
        before < 0.02,
        "without --fit the scene is a speck ({before})"
    );
    assert!(after > 0.1, "with --fit it fills {after} of the frame");
}
