//! Re-intersection (after pbrt-v4's test): every shape under random transforms whose scales and
//! translations are drawn log-uniformly from 1e-8 to 1e8; from each hit the tracer's own
//! spawned rays (reflection and shadow directions from the front origin, refraction
//! directions from the back origin) must never hit the surface they left again. A hit on the
//! same object counts as a re-hit when it lies within 1e-6 of the object's size of the
//! origin: a genuine second crossing of a closed shape (or of the non-convex torus and teapot)
//! is a sizeable fraction of the object away.

use sdlc_ir::Shape;
use sdlc_render::integrator::probe::Probe;
use sdlc_render::testkit::{Rng, SceneBuilder, rotate, scale, translate};

/// Every shape but `mesh` (whose data the scene would have to carry). Directions are drawn
/// about the geometric normal (as pbrt's test does): on a smooth-shaded mesh (the teapot) a
/// direction above the interpolated normal but below the triangle's own plane really does
/// enter the surface.
fn shapes() -> Vec<Shape> {
    Shape::ALL
        .into_iter()
        .filter(|s| !matches!(s, Shape::Mesh(_)))
        .collect()
}

#[test]
fn spawned_rays_never_re_hit_the_surface_they_left() {
    // 15 shapes × 200 transforms × 132 primary rays × 3 spawned rays: about a million.
    const TRANSFORMS: usize = 200;
    const RAYS: usize = 132;
    let mut rng = Rng(0x5d1c_0000_0000_0001);
    let (mut spawned, mut hits) = (0u64, 0u64);
    let mut failures = Vec::new();
    let shapes = shapes();
    for shape in shapes.iter().copied() {
        for _ in 0..TRANSFORMS {
            // The object's size and place, each log-uniform over 16 decades; a random turn
            // and a mild anisotropy.
            let size = rng.log_uniform(-8.0, 8.0);
            let centre = rng.direction() * rng.log_uniform(-8.0, 8.0);
            let axis = rng.direction();
            let angle = rng.range(0.0, 360.0);
            let stretch = [0, 1, 2].map(|_| size * rng.range(0.5, 2.0));
            let mut b = SceneBuilder::new();
            b.apply(translate(centre.x, centre.y, centre.z))
                .apply(rotate(angle, axis.x, axis.y, axis.z))
                .apply(scale(stretch[0], stretch[1], stretch[2]))
                .shape(shape);
            let probe = Probe::new(&b.build()).expect("a valid scene");
            for _ in 0..RAYS {
                // From a few sizes away, at a point inside the object's bounding box.
                let target = centre + rng.direction() * (size * rng.range(0.0, 0.8));
                let o = target + rng.direction() * (size * rng.range(3.0, 10.0));
                let Some(h) = probe.hit(o, (target - o).normalize(), 0.0) else {
                    continue;
                };
                hits += 1;
                let dn = (h.point - o).normalize();
                let g = h.geometric;
                let reflected = dn - g * (2.0 * dn.dot(g));
                let rays = [
                    ("reflection", h.front, reflected),
                    ("shadow", h.front, rng.hemisphere(g)),
                    ("refraction", h.back, rng.hemisphere(-g)),
                ];
                for (kind, origin, d) in rays {
                    spawned += 1;
                    if let Some(again) = probe.spawned(origin, d)
                        && again.object == h.object
                        && (again.point - origin).length() < 1e-6 * size
                        && failures.len() < 20
                    {
                        failures.push(format!(
                            "{shape:?} size {size:.1e} at {centre:?}: {kind} ray from \
                             {origin:?} re-hit at distance {:.2e}",
                            (again.point - origin).length()
                        ));
                    }
                }
            }
        }
    }
    // Most primary rays must hit, or the test would prove nothing.
    assert!(
        hits * 2 > (shapes.len() * TRANSFORMS * RAYS) as u64,
        "{hits} hits"
    );
    eprintln!("{spawned} spawned rays from {hits} hits");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
