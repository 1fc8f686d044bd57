//! Renders an IR twin of `../shared/bench/whitted.sdl` built in code (no front end needed):
//! `cargo run --release -p sdlc-render --example whitted_ir -- out.png [W H]`.

use sdlc_ir::{BoolOp, Material, Shape};
use sdlc_render::testkit::{SceneBuilder, rotate, scale, translate};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let out = args
        .get(1)
        .cloned()
        .unwrap_or_else(|| "whitted_ir.png".into());
    let w = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(640);
    let h = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(480);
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
        ..Material::default()
    };
    b.material = mat([0.06; 3], [0.48; 3]);
    b.apply(rotate(-90.0, 1.0, 0.0, 0.0))
        .shape(Shape::Plane)
        .identity();
    b.material = Material {
        specular: [0.8; 3],
        specular_exponent: 200.0,
        reflectivity: 0.8,
        ..mat([0.01; 3], [0.04; 3])
    };
    b.apply(translate(-2.0, 1.0, 0.0))
        .shape(Shape::Sphere)
        .identity();
    b.material = Material {
        specular: [0.8; 3],
        specular_exponent: 200.0,
        reflectivity: 0.1,
        transparency: 0.9,
        speed_of_light: 0.67,
        ..mat([0.0; 3], [0.1; 3])
    };
    b.apply(translate(2.0, 1.0, -1.0))
        .shape(Shape::Sphere)
        .identity();
    let phong = |a, d| Material {
        specular: [0.5; 3],
        specular_exponent: 50.0,
        ..mat(a, d)
    };
    b.material = phong([0.09, 0.02, 0.02], [0.63, 0.14, 0.14]);
    b.apply(translate(0.0, 0.5, -2.5))
        .apply(scale(0.5, 0.5, 0.5))
        .shape(Shape::Sphere)
        .identity();
    b.material = phong([0.02, 0.09, 0.02], [0.14, 0.63, 0.14]);
    b.apply(translate(-3.5, 0.6, -2.0))
        .apply(scale(0.6, 0.6, 0.6))
        .shape(Shape::Sphere)
        .identity();
    b.material = phong([0.02, 0.02, 0.09], [0.14, 0.14, 0.63]);
    b.apply(translate(3.5, 0.7, 1.5))
        .apply(scale(0.7, 0.7, 0.7))
        .shape(Shape::Sphere)
        .identity();
    b.material = phong([0.09, 0.07, 0.02], [0.63, 0.49, 0.14]);
    b.apply(translate(0.0, 0.75, 3.0))
        .apply(rotate(30.0, 0.0, 1.0, 0.0))
        .apply(scale(0.75, 0.75, 0.75))
        .shape(Shape::Cube)
        .identity();
    b.material = phong([0.08, 0.03, 0.08], [0.56, 0.21, 0.56]);
    b.apply(translate(0.0, 0.3, -5.0))
        .apply(rotate(-90.0, 1.0, 0.0, 0.0))
        .shape(Shape::Torus)
        .identity();
    b.material = phong([0.03, 0.08, 0.08], [0.21, 0.56, 0.56]);
    b.apply(translate(-4.5, 0.8, 3.0))
        .apply(rotate(-20.0, 0.0, 1.0, 0.0))
        .apply(scale(0.8, 0.8, 0.8));
    let c = b.node(Shape::Cube);
    b.apply(scale(1.3, 1.3, 1.3));
    let s = b.node(Shape::Sphere);
    let d = b.boolean(BoolOp::Difference, c, s);
    b.object(d);
    let scene = b.build();
    let threads = std::env::var("THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let opts = sdlc_render::RenderOptions {
        width: w,
        height: h,
        threads,
        ..Default::default()
    };
    let mut best = f64::INFINITY;
    for _ in 1..reps {
        if let Ok(r) = sdlc_render::render(&scene, &opts, std::path::Path::new("."), &|_| {}) {
            best = best.min(r.trace_seconds);
        }
    }
    if reps > 1 {
        println!("best of {} runs: {best:.4}s", reps - 1);
    }
    match sdlc_render::render(&scene, &opts, std::path::Path::new("."), &|_| {}) {
        Ok(r) => {
            println!(
                "trace {:.3}s prepare {:.3}s  primary {} shadow {} reflected {} refracted {}  nonfinite {}",
                r.trace_seconds,
                r.prepare_seconds,
                r.stats.primary,
                r.stats.shadow,
                r.stats.reflected,
                r.stats.refracted,
                r.nonfinite_samples
            );
            if let Err(e) =
                image::save_buffer(&out, &r.image.rgb, w, h, image::ExtendedColorType::Rgb8)
            {
                eprintln!("cannot write {out}: {e}");
            }
        }
        Err(d) => eprintln!("{d:?}"),
    }
}
