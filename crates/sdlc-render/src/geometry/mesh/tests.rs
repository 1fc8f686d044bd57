//! Mesh tests: closed built-in solids, watertight intersection, BVH against brute force,
//! `.3vn` conversion, and the teapot's error bound and placement.

use super::*;
use crate::testkit::Rng;
use sdlc_ir::Shape;
use std::collections::BTreeMap;

/// The polyhedra: the built-in meshes other than the teapot (which is not closed).
fn solids() -> Vec<Shape> {
    Shape::ALL
        .into_iter()
        .filter(|s| *s != Shape::Teapot && builtin(s).is_some())
        .collect()
}

#[test]
fn six_polyhedra_are_built_in() {
    assert_eq!(solids().len(), 6);
}

fn solid(s: &Shape) -> Arc<TriMesh> {
    builtin(s).unwrap_or_else(|| panic!("{s:?} is built in"))
}

/// Every directed edge once, and its reverse once: closed, consistently oriented.
fn assert_closed(m: &TriMesh, what: &str) {
    let mut edges: BTreeMap<(u32, u32), usize> = BTreeMap::new();
    for t in &m.tris {
        for k in 0..3 {
            *edges.entry((t.v[k], t.v[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &edges {
        assert_eq!(n, 1, "{what}: edge {a}->{b} used {n} times");
        assert_eq!(
            edges.get(&(b, a)),
            Some(&1),
            "{what}: edge {a}->{b} has no twin"
        );
    }
}

fn signed_volume(m: &TriMesh) -> f64 {
    m.tris
        .iter()
        .map(|t| {
            let [a, b, c] = m.corners(t);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

#[test]
fn polyhedra_are_closed_outward_and_fill_the_box() {
    for s in &solids() {
        let m = solid(s);
        let what = format!("{s:?}");
        assert_closed(&m, &what);
        assert!(signed_volume(&m) > 0.0, "{what}: inward winding");
        let [lo, hi] = m.bounds();
        assert!(
            (lo + DVec3::ONE).abs().max_element() <= 1e-12,
            "{what}: {lo}"
        );
        assert!(
            (hi - DVec3::ONE).abs().max_element() <= 1e-12,
            "{what}: {hi}"
        );
        for t in &m.tris {
            // Convex and centred: every face faces away from the origin.
            assert!(
                t.geo.dot(m.corners(t)[0]) > 0.0,
                "{what}: a face looks inwards"
            );
            assert!(t.normals.is_none());
        }
        // Cached: the same Arc every time.
        assert!(Arc::ptr_eq(&m, &solid(s)));
    }
    assert!(builtin(&Shape::Sphere).is_none());
    assert!(builtin(&Shape::Mesh(sdlc_ir::Idx::new(0))).is_none());
}

#[test]
fn random_rays_cross_closed_solids_an_even_number_of_times() {
    let mut rng = Rng(7);
    let mut all = Vec::new();
    for s in &solids() {
        let m = solid(s);
        let mut hits = 0;
        // 100k rays for Hill's dodecahedron and the buckyball (the most edges), 25k for the
        // rest, to keep the debug-build test time reasonable.
        let rays = match s {
            Shape::Dodecahedron | Shape::Buckyball => 100_000,
            _ => 25_000,
        };
        for _ in 0..rays {
            let o = rng.direction_in_ball(1e-3) * 3.0;
            let target = DVec3::new(rng.range(-1., 1.), rng.range(-1., 1.), rng.range(-1., 1.));
            let d = (target - o) * rng.range(0.1, 10.0);
            all.clear();
            m.intersect_all(o, d, 0.0, f64::INFINITY, &mut all);
            assert!(
                all.is_empty() || all.len() == 2,
                "{s:?}: {} crossings",
                all.len()
            );
            let first = m.intersect(o, d, 0.0, f64::INFINITY);
            match all.as_slice() {
                [a, b] => {
                    hits += 1;
                    assert!(a.entering && !b.entering && a.t <= b.t, "{s:?}");
                    assert_eq!(
                        first,
                        Some(*a),
                        "{s:?}: intersect is not the first crossing"
                    );
                }
                _ => assert_eq!(first, None, "{s:?}"),
            }
        }
        assert!(hits > rays / 10, "{s:?}: only {hits} hits");
    }
}

#[test]
fn rays_through_vertices_and_edges_do_not_slip_through() {
    let mut rng = Rng(11);
    let mut all = Vec::new();
    for s in &solids() {
        let m = solid(s);
        let planes: Vec<(DVec3, f64)> = m
            .tris
            .iter()
            .map(|t| (t.geo, t.geo.dot(m.corners(t)[0])))
            .collect();
        let inside = |p: DVec3| {
            planes
                .iter()
                .map(|(n, o)| n.dot(p) - o)
                .fold(f64::MIN, f64::max)
        };
        let mut targets: Vec<DVec3> = m.positions.clone();
        for t in &m.tris {
            let [a, b, c] = m.corners(t);
            targets.extend([(a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5]);
        }
        let mut checked = 0;
        for &target in &targets {
            for _ in 0..40 {
                // Some rays along the axes and diagonals (exactly through the points).
                let o = match rng.next_f64() {
                    x if x < 0.2 => target + DVec3::X * 4.0,
                    x if x < 0.3 => target + DVec3::ONE * 2.0,
                    _ => rng.direction_in_ball(1e-3) * 3.0,
                };
                let d = target - o;
                let step = d.normalize() * 1e-7;
                // Strictly inside just before or just after the target: the ray passes
                // through the solid there (it enters or leaves at the target).
                let (before, after) = (inside(target - step), inside(target + step));
                all.clear();
                m.intersect_all(o, d, 0.0, f64::INFINITY, &mut all);
                // A ray lying in a face plane crosses the flat slivers the face projects to, in
                // entering/leaving pairs; crossings always balance.
                let ins = all.iter().filter(|h| h.entering).count();
                assert_eq!(
                    2 * ins,
                    all.len(),
                    "{s:?}: unbalanced crossings o={o} d={d} {:?}",
                    all.iter()
                        .map(|h| (h.t, h.entering, h.normal))
                        .collect::<Vec<_>>()
                );
                if before < -1e-12 || after < -1e-12 {
                    assert_eq!(
                        all.len(),
                        2,
                        "{s:?}: a ray through {target} slipped through"
                    );
                    checked += 1;
                } else if before > 1e-12 && after > 1e-12 {
                    // Grazing at the target: no crossing strictly inside the solid.
                    for h in &all {
                        assert!(inside(o + d * h.t) > -1e-9, "{s:?}: o={o} d={d}");
                    }
                }
            }
        }
        assert!(checked > 100, "{s:?}: only {checked} entering rays");
    }
}

/// The closest hit by testing every triangle (the reference for the BVH).
fn brute(m: &TriMesh, o: DVec3, d: DVec3) -> Option<f64> {
    let f = RayFrame::new(o, d)?;
    m.tris
        .iter()
        .filter_map(|t| {
            let [a, b, c] = m.corners(t);
            watertight::intersect(&f, a, b, c, 1e-9, f64::INFINITY).map(|h| h.t)
        })
        .min_by(f64::total_cmp)
}

fn brute_from(m: &TriMesh, o: DVec3, d: DVec3, tmin: f64) -> Option<f64> {
    let f = RayFrame::new(o, d)?;
    m.tris
        .iter()
        .filter_map(|t| {
            let [a, b, c] = m.corners(t);
            watertight::intersect(&f, a, b, c, tmin, f64::INFINITY).map(|h| h.t)
        })
        .min_by(f64::total_cmp)
}

#[test]
fn bvh_works_at_any_scale() {
    // The buckyball scaled to 1e-6 and to 1e6 and moved off the origin: the BVH frame is
    // normalised, so hits match brute force exactly.
    let b = solid(&Shape::Buckyball);
    let mut rng = Rng(17);
    for (scale, shift) in [(1e-6, 1e-5), (1e6, 3e6)] {
        let faces = b
            .tris
            .iter()
            .map(|t| (t.v.to_vec(), vec![0, 0, 0]))
            .collect();
        let verts = b
            .positions
            .iter()
            .map(|p| (*p * scale + DVec3::splat(shift)).to_array())
            .collect();
        let m = TriMesh::from_ir(&ir_mesh(verts, vec![[0.0, 0.0, 1.0]], faces));
        assert!(m.accel.is_some());
        let c = DVec3::splat(shift);
        let mut hits = 0;
        for i in 0..2000 {
            let o = c + rng.direction_in_ball(1e-3) * 3.0 * scale;
            let d = (c + rng.direction_in_ball(1e-3) * 0.5 * scale) - o;
            let want = brute_from(&m, o, d, 0.0);
            assert_eq!(
                m.intersect(o, d, 0.0, f64::INFINITY).map(|h| h.t),
                want,
                "{scale}: ray {i}"
            );
            hits += usize::from(want.is_some());
        }
        assert!(hits > 1000, "{scale}: {hits} hits");
    }
}

#[test]
fn bvh_agrees_with_brute_force() {
    let mut rng = Rng(3);
    for s in [Shape::Buckyball, Shape::Teapot] {
        let m = solid(&s);
        assert!(m.accel.is_some());
        let [lo, hi] = m.bounds();
        let c = (lo + hi) * 0.5;
        let r = (hi - lo).length();
        let mut all = Vec::new();
        // Brute force over the teapot's 23k triangles is slow in a debug build.
        let rays = if s == Shape::Teapot { 400 } else { 3000 };
        for i in 0..rays {
            // Far origins too, where f32 would lose the mesh's precision without re-basing.
            let far = if i % 3 == 0 { 1000.0 } else { 1.5 };
            let o = c + rng.direction_in_ball(1e-3) * r * far;
            let d = (c + (rng.direction_in_ball(1e-3) * 0.5 * r) - o) * rng.range(0.01, 100.0);
            let want = brute(&m, o, d);
            let got = m.intersect(o, d, 1e-9, f64::INFINITY).map(|h| h.t);
            assert_eq!(got, want, "{s:?}: ray {i}");
            all.clear();
            m.intersect_all(o, d, 1e-9, f64::INFINITY, &mut all);
            assert_eq!(all.first().map(|h| h.t), want, "{s:?}: ray {i}");
            assert!(all.windows(2).all(|w| w[0].t <= w[1].t));
            // A tmax before the first hit hides it.
            if let Some(t) = want {
                assert!(m.intersect(o, d, 1e-9, t * (1.0 - 1e-9)).is_none());
                // Secondary rays from the hit point itself (tiny tmin): obvhs culls nodes the
                // ray leaves before t = 1e-4, which the BVH frame's back-off must undo.
                let p = o + d * t;
                let d2 = rng.direction_in_ball(1e-3) * rng.range(1e-3, 10.0);
                assert_eq!(
                    m.intersect(p, d2, 1e-12, f64::INFINITY).map(|h| h.t),
                    brute_from(&m, p, d2, 1e-12),
                    "{s:?}: secondary ray {i}"
                );
            }
        }
    }
}

fn ir_mesh(
    vertices: Vec<[f64; 3]>,
    normals: Vec<[f64; 3]>,
    faces: Vec<(Vec<u32>, Vec<u32>)>,
) -> sdlc_ir::Mesh {
    sdlc_ir::Mesh {
        path: "test.3vn".to_string(),
        vertices,
        normals,
        faces: faces
            .into_iter()
            .map(|(vertices, normals)| sdlc_ir::Face { vertices, normals })
            .collect(),
    }
}

#[test]
fn from_ir_fans_faces_and_skips_bad_ones() {
    let v = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [2.0, 0.0, 0.0],
    ];
    let n = vec![[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 0.0, 0.0]];
    let m = TriMesh::from_ir(&ir_mesh(
        v,
        n,
        vec![
            (vec![0, 1, 2, 3], vec![0, 0, 0, 0]), // flat quad: 2 triangles
            (vec![0, 1, 4], vec![0, 1, 0]),       // collinear: dropped
            (vec![0, 1], vec![0, 0]),             // too short: skipped
            (vec![0, 1, 9], vec![0, 0, 0]),       // bad vertex index: skipped
            (vec![1, 2, 3], vec![0, 1, 7]),       // bad normal index: flat
            (vec![0, 1, 2], vec![0, 1, 2]),       // smooth
        ],
    ));
    assert_eq!(m.triangle_count(), 4);
    assert_eq!(m.tris.iter().filter(|t| t.normals.is_some()).count(), 1);
    assert_eq!(m.bounds(), [DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0)]);
    // Down through the flat quad: the geometric normal, entering from above.
    let h = m.intersect(DVec3::new(0.25, 0.75, 1.0), -DVec3::Z, 0.0, 10.0);
    let h = h.unwrap_or_else(|| panic!("quad missed"));
    assert_eq!((h.t, h.normal, h.entering), (1.0, DVec3::Z, true));
    assert!(h.uv.x >= 0.0 && h.uv.x <= 1.0 && h.uv.y >= 0.0 && h.uv.y <= 1.0);
    // From below: leaving.
    let h = m.intersect(DVec3::new(0.25, 0.75, -1.0), DVec3::Z, 0.0, 10.0);
    assert_eq!(h.map(|h| h.entering), Some(false));
    // The smooth triangle: normal interpolated (vertex 2's zero normal adds nothing), unit.
    let mut all = Vec::new();
    m.intersect_all(DVec3::new(0.8, 0.1, 1.0), -DVec3::Z, 0.0, 10.0, &mut all);
    assert_eq!(all.len(), 2); // the flat quad and the smooth triangle over it
    assert!(
        all.iter()
            .any(|h| h.normal.x > 0.1 && (h.normal.length() - 1.0).abs() < 1e-12)
    );
    // Empty and nonsense meshes never panic.
    let e = TriMesh::from_ir(&ir_mesh(vec![], vec![], vec![(vec![0, 1, 2], vec![])]));
    assert_eq!(e.triangle_count(), 0);
    assert!(e.intersect(DVec3::ZERO, DVec3::X, 0.0, 1.0).is_none());
    assert!(m.intersect(DVec3::ZERO, DVec3::ZERO, 0.0, 1.0).is_none());
    assert!(m.intersect(DVec3::NAN, DVec3::X, 0.0, 1.0).is_none());
}

/// Hill's `.3vn` text: counts, vertices, normals, then n, n vertex and n normal indices.
fn parse_3vn(text: &str) -> Option<sdlc_ir::Mesh> {
    let mut it = text.split_whitespace();
    let mut num = || it.next()?.parse::<f64>().ok();
    let (nv, nn, nf) = (num()? as usize, num()? as usize, num()? as usize);
    let triple = |num: &mut dyn FnMut() -> Option<f64>| Some([num()?, num()?, num()?]);
    let vertices = (0..nv)
        .map(|_| triple(&mut num))
        .collect::<Option<Vec<_>>>()?;
    let normals = (0..nn)
        .map(|_| triple(&mut num))
        .collect::<Option<Vec<_>>>()?;
    let mut faces = Vec::new();
    for _ in 0..nf {
        let k = num()? as usize;
        let vs = (0..k)
            .map(|_| num().map(|x| x as u32))
            .collect::<Option<Vec<_>>>()?;
        let ns = (0..k)
            .map(|_| num().map(|x| x as u32))
            .collect::<Option<Vec<_>>>()?;
        faces.push((vs, ns));
    }
    Some(ir_mesh(vertices, normals, faces))
}

#[test]
fn hills_dodeca_3vn_matches_the_builtin_dodecahedron() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/hill_sdl_corpus/yuzhidi__ComputerGraphicsUsingOpenGL3rdEdition/Dodeca.3vn"
    );
    let Ok(text) = std::fs::read_to_string(path) else {
        // The corpus is not part of the repository; CI has it beside the clone.
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true but {path} is missing"
        );
        return;
    };
    let mesh = parse_3vn(&text).unwrap_or_else(|| panic!("Dodeca.3vn did not parse"));
    let m = TriMesh::from_ir(&mesh);
    assert_eq!(m.triangle_count(), 36);
    assert_closed(&m, "Dodeca.3vn");
    assert!(
        signed_volume(&m) > 0.0,
        "Dodeca.3vn is counter-clockwise seen from outside"
    );
    let [lo, hi] = m.bounds();
    assert!(
        (lo + DVec3::ONE).abs().max_element() < 1e-5
            && (hi - DVec3::ONE).abs().max_element() < 1e-5
    );
    let b = solid(&Shape::Dodecahedron);
    for p in &m.positions {
        assert!(
            b.positions.iter().any(|q| (*p - *q).length() < 1e-5),
            "vertex {p} not built in"
        );
    }
    // The same solid: rays agree to the file's 6 digits.
    let mut rng = Rng(5);
    for _ in 0..2000 {
        let o = rng.direction_in_ball(1e-3) * 3.0;
        let d = rng.direction_in_ball(1e-3) * 0.3 - o;
        let a = m.intersect(o, d, 0.0, f64::INFINITY).map(|h| h.t);
        let c = b.intersect(o, d, 0.0, f64::INFINITY).map(|h| h.t);
        if let (Some(a), Some(c)) = (a, c) {
            assert!((a - c).abs() < 1e-4);
        }
    }
}

/// Distance from `p` to triangle `(a, b, c)` (Ericson, Real-Time Collision Detection 5.1.5).
fn point_triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (p - (a + ab * (d1 / (d1 - d3)))).length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (p - (a + ac * (d2 / (d2 - d6)))).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).length();
    }
    let denom = 1.0 / (va + vb + vc);
    (p - (a + ab * (vb * denom) + ac * (vc * denom))).length()
}

#[test]
fn teapot_is_within_its_stated_error_bound() {
    let tol = teapot::tolerance();
    assert!((tol - 3.2625e-3).abs() < 1e-12, "{tol}");
    let (points, tris, ranges) = teapot::tessellate();
    let res = teapot::resolutions();
    let mut rng = Rng(13);
    let mut worst: f64 = 0.0;
    for (p, range) in ranges.iter().enumerate() {
        let net = teapot::net(p);
        let (nu, nv) = res[p];
        assert_eq!(range.len(), 2 * nu * nv);
        for _ in 0..2000 {
            let (u, v) = (rng.next_f64(), rng.next_f64());
            let (s, _, _) = teapot::eval(&net, u, v);
            // The two triangles of the grid cell holding (u, v): an upper bound on the
            // distance to the whole mesh.
            let (i, j) = (
                ((u * nu as f64) as usize).min(nu - 1),
                ((v * nv as f64) as usize).min(nv - 1),
            );
            let first = range.start + 2 * (i * nv + j);
            let d = tris[first..first + 2]
                .iter()
                .map(|t| {
                    let [a, b, c] = t.v.map(|k| points[k as usize]);
                    point_triangle_distance(s, a, b, c)
                })
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
    }
    println!(
        "teapot: {} triangles, worst sampled error {worst:.3e}, bound {tol:.3e}",
        tris.len()
    );
    assert!(worst <= tol, "sampled error {worst} above the bound {tol}");
    assert!(
        worst > tol / 100.0,
        "the bound is not what the tessellation is sized by"
    );
}

#[test]
fn teapot_sits_where_glut_puts_it() {
    let m = solid(&Shape::Teapot);
    let [lo, hi] = m.bounds();
    // Bottom (Newell z = 0) and knob top (z = 3.15) are patch corners: exact.
    assert!(
        (lo.y + 0.75).abs() < 1e-12 && (hi.y - 0.825).abs() < 1e-12,
        "{lo} {hi}"
    );
    // Body radius 2 at z = 0.9 (a patch corner): |z| reaches exactly 1 (Newell -y → +z).
    assert!(
        (lo.z + 1.0).abs() < 1e-12 && (hi.z - 1.0).abs() < 1e-12,
        "{lo} {hi}"
    );
    // Handle towards -x, spout tip towards +x (1.65 .. 1.7625, its control points' reach).
    // (-3, 0, 1.8) is a handle patch corner: exactly -1.5.
    assert!((lo.x + 1.5).abs() < 1e-12, "{lo}");
    assert!(hi.x >= 1.65 && hi.x < 1.7625, "{hi}");
    // Newell's spout lip point (3.3, 0, 2.4) lands at (1.65, 0.45, 0).
    let spout = DVec3::new(1.65, 0.45, 0.0);
    assert!(m.positions.iter().any(|p| (*p - spout).length() < 1e-12));
}

#[test]
fn patch_normals_point_outwards() {
    let m = solid(&Shape::Teapot);
    // From a point a little outside each patch (along its normal), a ray onwards along the
    // normal crosses the teapot an even number of times (the point is outside), and a ray
    // back first crosses the patch entering, against its normal. The lid knob (20-23) folds
    // over itself, so its test point is taken near its rim instead of its middle.
    let mut all = Vec::new();
    for p in 0..32 {
        let net = teapot::net(p);
        let (u, v) = if (20..24).contains(&p) {
            (0.9, 0.5)
        } else {
            (0.5, 0.5)
        };
        let (s, _, _) = teapot::eval(&net, u, v);
        let n = teapot::normal(&net, p, u, v);
        let start = s + n * 0.01; // beyond the chord error
        all.clear();
        m.intersect_all(start, n, 0.0, f64::INFINITY, &mut all);
        let onwards = all.len();
        all.clear();
        m.intersect_all(start, -n, 0.0, f64::INFINITY, &mut all);
        let back = all.first().map(|h| (h.t, h.entering, h.normal.dot(n)));
        assert!(onwards % 2 == 0, "patch {p}: {onwards} crossings onwards");
        assert!(
            back.is_some_and(|(t, e, c)| t < 0.011 && e && c > 0.9),
            "patch {p}: {back:?}"
        );
    }
}

#[test]
fn axis_aligned_rays_with_negative_zero_components_find_the_mesh() {
    // Down the z axis through the teapot's handle, with every combination of ±0.0 in the
    // other components (obvhs' CWBVH mishandles -0.0 unless it is canonicalised).
    let m = solid(&Shape::Teapot);
    let mut all = Vec::new();
    for (sx, sy) in [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)] {
        for dz in [1.0, -1.0] {
            let d = DVec3::new(sx, sy, dz);
            let o = DVec3::new(-1.259375, 0.2976, -3.0 * dz);
            all.clear();
            m.intersect_all(o, d, 0.0, f64::INFINITY, &mut all);
            assert_eq!(all.len(), 2, "d = {d:?}");
            assert!(m.intersect(o, d, 0.0, f64::INFINITY).is_some(), "d = {d:?}");
        }
    }
}

/// Worst sampled |S(u, v) - L(u, v)| over every patch, L the linear interpolant on the
/// triangle of the (nu, nv) grid cell holding (u, v), built from `teapot::surface_point` only
/// (what a caller outside the renderer sees).
fn teapot_parametric_deviation(res: &[(usize, usize)], samples: usize, rng: &mut Rng) -> f64 {
    let at = |p: usize, u: f64, v: f64| {
        DVec3::from_array(teapot::surface_point(p, u, v).unwrap_or([f64::NAN; 3]))
    };
    let mut worst: f64 = 0.0;
    for (p, &(nu, nv)) in res.iter().enumerate() {
        for _ in 0..samples {
            let (u, v) = (rng.next_f64(), rng.next_f64());
            let (fu, fv) = (u * nu as f64, v * nv as f64);
            let (i, j) = ((fu as usize).min(nu - 1), (fv as usize).min(nv - 1));
            let (s, t) = (fu - i as f64, fv - j as f64);
            let g = |di: usize, dj: usize| {
                at(p, (i + di) as f64 / nu as f64, (j + dj) as f64 / nv as f64)
            };
            // Cell (i, j) is split along its (0,0)-(1,1) diagonal: triangle (a, b, c) where
            // s ≥ t, (a, c, d) where t > s.
            let l = if s >= t {
                g(0, 0) + (g(1, 0) - g(0, 0)) * s + (g(1, 1) - g(1, 0)) * t
            } else {
                g(0, 0) + (g(0, 1) - g(0, 0)) * t + (g(1, 1) - g(0, 1)) * s
            };
            worst = worst.max((at(p, u, v) - l).length());
        }
    }
    worst
}

#[test]
fn teapot_ir_mesh_at_the_default_bound_is_the_builtin_teapot() {
    let builtin = solid(&Shape::Teapot);
    let Some(ir) = teapot::ir_mesh(teapot::tolerance()) else {
        panic!("the default bound is in range");
    };
    assert_eq!(ir.faces.len(), teapot::tessellate().1.len());
    let m = TriMesh::from_ir(&ir);
    assert_eq!(m.triangle_count(), builtin.triangle_count());
    assert_eq!(m.bounds(), builtin.bounds());
    let mut rng = Rng(5);
    let mut hits = 0;
    for _ in 0..300 {
        let o = rng.direction_in_ball(1e-3) * 4.0;
        let target = DVec3::new(
            rng.range(-1.2, 1.4),
            rng.range(-0.7, 0.8),
            rng.range(-0.9, 0.9),
        );
        let d = target - o;
        let (a, b) = (
            m.intersect(o, d, 0.0, f64::INFINITY),
            builtin.intersect(o, d, 0.0, f64::INFINITY),
        );
        assert_eq!(a.is_some(), b.is_some(), "ray {o} {d}");
        if let (Some(a), Some(b)) = (a, b) {
            hits += 1;
            assert_eq!(a.t, b.t);
            assert!(
                a.normal.dot(b.normal) > 1.0 - 1e-9,
                "{} {}",
                a.normal,
                b.normal
            );
        }
    }
    assert!(hits > 100, "{hits} hits");
}

#[test]
fn teapot_error_falls_with_the_bound_and_stays_under_it() {
    assert!(teapot::resolutions_for(f64::NAN).is_none());
    assert!(teapot::resolutions_for(teapot::MIN_TOLERANCE * 0.99).is_none());
    assert!(teapot::ir_mesh(-1.0).is_none());
    assert!(teapot::surface_point(teapot::PATCH_COUNT, 0.5, 0.5).is_none());
    assert!(teapot::surface_point(0, 1.5, 0.5).is_none());
    let mut rng = Rng(21);
    let mut last: Option<(f64, usize, usize)> = None;
    for tol in [0.2, 0.05, 0.0125] {
        let Some(res) = teapot::resolutions_for(tol) else {
            panic!("{tol} is in range");
        };
        let tris: usize = res.iter().map(|&(nu, nv)| 2 * nu * nv).sum();
        let Some(ir) = teapot::ir_mesh(tol) else {
            panic!("{tol} is in range");
        };
        assert_eq!(ir.faces.len(), tris);
        let mesh = TriMesh::from_ir(&ir);
        // Degenerate triangles at collapsed corners are dropped, nothing else.
        assert!(mesh.triangle_count() <= tris && mesh.triangle_count() * 10 > tris * 9);
        let bytes = mesh.memory_bytes();
        assert!(bytes >= mesh.triangle_count() * size_of::<Tri>());
        let worst = teapot_parametric_deviation(&res, 300, &mut rng);
        assert!(worst <= tol, "bound {tol}: sampled {worst}");
        if let Some((prev, prev_tris, prev_bytes)) = last {
            // A quarter of the bound: about four times the triangles (the grids are rounded
            // up, so a little less), and a smaller error.
            assert!(worst < prev, "bound {tol}: {worst} not below {prev}");
            let ratio = tris as f64 / prev_tris as f64;
            assert!((2.0..=4.5).contains(&ratio), "triangle ratio {ratio}");
            let mem_ratio = bytes as f64 / prev_bytes as f64;
            assert!((1.5..=5.0).contains(&mem_ratio), "memory ratio {mem_ratio}");
        }
        last = Some((worst, tris, bytes));
    }
}
