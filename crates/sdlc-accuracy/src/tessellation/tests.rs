//! Tests of the tessellation study: mesh generators, errors, the report.

use super::*;

/// Every directed edge appears once and its reverse once: closed and consistently wound.
fn assert_closed(mesh: &ir::Mesh) {
    let mut edges = std::collections::BTreeMap::new();
    for f in &mesh.faces {
        for k in 0..3 {
            let (a, b) = (f.vertices[k], f.vertices[(k + 1) % 3]);
            *edges.entry((a, b)).or_insert(0) += 1;
        }
    }
    for (&(a, b), &n) in &edges {
        assert_eq!(n, 1, "edge {a}-{b} used {n} times");
        assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
    }
}

fn check(m: &UvMesh, triangles: usize) {
    let mesh = &m.mesh;
    assert_eq!(mesh.faces.len(), triangles);
    assert_closed(mesh);
    for (v, n) in mesh.vertices.iter().zip(&mesh.normals) {
        assert!(
            m.surface.distance(*v) < 1e-14,
            "vertex {v:?} off the surface"
        );
        assert!((length(*n) - 1.0).abs() < 1e-14, "normal {n:?} not unit");
    }
    assert_eq!(mesh.vertices.len(), mesh.normals.len());
    let err = geometric_error(m);
    assert!(err > 0.0 && err < m.surface.size());
    // Random points of every triangle: within the stated error, which is nearly reached.
    // Each winding normal points outwards, like the vertex normals.
    let mut rng = Rng(3);
    let mut worst: f64 = 0.0;
    for f in &mesh.faces {
        let Some([a, b, c]) = corners(mesh, f) else {
            panic!("face out of range");
        };
        let g = cross(sub(b, a), sub(c, a));
        let centroid = mul(add(a, add(b, c)), 1.0 / 3.0);
        let nsum = f
            .normals
            .iter()
            .fold([0.0; 3], |s, &i| add(s, mesh.normals[i as usize]));
        assert!(dot(g, nsum) > 0.0, "face {f:?} wound inwards");
        if m.surface == Surface::Sphere {
            assert!(dot(g, centroid) > 0.0, "face {f:?} faces inwards");
        }
        for _ in 0..40 {
            let (mut u, mut v) = (rng.next_f64(), rng.next_f64());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let p = add(a, add(mul(sub(b, a), u), mul(sub(c, a), v)));
            worst = worst.max(m.surface.distance(p));
        }
    }
    assert!(
        worst <= err * (1.0 + 1e-9),
        "sampled {worst} above stated {err}"
    );
    assert!(worst >= 0.8 * err, "sampled {worst} far below stated {err}");
}

#[test]
fn uv_sphere_is_closed_on_the_sphere_and_within_its_error() {
    assert!(uv_sphere(1, 8).is_none() && uv_sphere(4, 2).is_none());
    for (bands, seg) in [(2, 3), (5, 10), (16, 32)] {
        let Some(m) = uv_sphere(bands, seg) else {
            panic!("valid grid");
        };
        check(&m, 2 * seg * (bands - 1));
    }
    // The exact error agrees with the dense measurement used for the torus.
    let Some(m) = uv_sphere(16, 32) else {
        panic!("valid grid");
    };
    let dense = m
        .mesh
        .faces
        .iter()
        .take(m.column_faces)
        .filter_map(|f| corners(&m.mesh, f))
        .map(|[a, b, c]| max_over_triangle(|p| Surface::Sphere.distance(p), a, b, c, 24))
        .fold(0.0, f64::max);
    let exact = geometric_error(&m);
    assert!((dense - exact).abs() <= 1e-10 * exact, "{dense} vs {exact}");
    // Finer grids are closer, about quadratically.
    let e = |b: usize| uv_sphere(b, 2 * b).map_or(f64::NAN, |m| geometric_error(&m));
    let r = e(10) / e(20);
    assert!((3.5..4.5).contains(&r), "ratio {r}");
}

#[test]
fn uv_torus_is_closed_on_the_torus_and_within_its_error() {
    assert!(uv_torus(2, 8).is_none() && uv_torus(8, 2).is_none());
    for (seg, tube) in [(3, 3), (15, 3), (50, 10)] {
        let Some(m) = uv_torus(seg, tube) else {
            panic!("valid grid");
        };
        check(&m, 2 * seg * tube);
        // At least the distance of the midpoint of an outer-equator edge (a mesh point,
        // in closed form); for fine grids that is the sagitta (R + r)(1 - cos(π/n)).
        let err = geometric_error(&m);
        let rho = (TORUS_RING + TORUS_TUBE) * (std::f64::consts::PI / seg as f64).cos();
        let mid = Surface::Torus.distance([rho, 0.0, 0.0]);
        assert!(
            err >= mid * (1.0 - 1e-12),
            "{err} below the edge midpoint's {mid}"
        );
        if rho > TORUS_RING {
            let sagitta = (TORUS_RING + TORUS_TUBE) - rho;
            assert!((mid - sagitta).abs() < 1e-12, "{mid} vs {sagitta}");
        }
    }
}

#[test]
fn teapot_deviation_stays_under_its_bound() {
    let mut rng = Rng(9);
    let size = teapot_size();
    let Some(coarse) = teapot_sampled_deviation(0.05 * size, 200, &mut rng) else {
        panic!("in range");
    };
    let Some(fine) = teapot_sampled_deviation(0.005 * size, 200, &mut rng) else {
        panic!("in range");
    };
    assert!(coarse <= 0.05 * size && fine <= 0.005 * size && fine < coarse);
    assert!(teapot_sampled_deviation(f64::NAN, 10, &mut rng).is_none());
}

#[test]
fn closest_point_on_a_triangle() {
    let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    let near = |p: V, q: V| length(sub(p, q)) < 1e-15;
    assert!(near(
        closest_on_triangle([0.2, 0.2, 5.0], a, b, c),
        [0.2, 0.2, 0.0]
    ));
    assert!(near(closest_on_triangle([-1.0, -1.0, 0.0], a, b, c), a));
    assert!(near(closest_on_triangle([2.0, -0.5, 1.0], a, b, c), b));
    assert!(near(
        closest_on_triangle([-0.5, 0.3, 1.0], a, b, c),
        [0.0, 0.3, 0.0]
    ));
    let p = closest_on_triangle([1.0, 1.0, 0.0], a, b, c);
    assert!(length(sub(p, [0.5, 0.5, 0.0])) < 1e-15);
}

#[test]
fn section_is_spliced_and_kept() {
    let section = format!("{BEGIN}\n## Analytic against tessellated shapes\nnew\n{END}\n");
    let fresh = splice_section("# Accuracy\n\ntext\n", &section);
    assert!(fresh.starts_with("# Accuracy\n\ntext\n\n<!-- BEGIN"));
    assert_eq!(extract_section(&fresh), Some(section.trim_end()));
    let old = format!("# A\n\n{BEGIN}\nold\n{END}\n\n## later\n");
    let re = splice_section(&old, &section);
    assert_eq!(re, format!("# A\n\n{}\n\n## later\n", section.trim_end()));
    assert_eq!(extract_section("no markers"), None);
    assert_eq!(extract_section(&format!("{BEGIN} but no end")), None);
}

#[test]
fn pareto_front() {
    let row = |t: f64, flip: Option<f64>| Row {
        setting: String::new(),
        kind: if flip.is_none() {
            RowKind::Analytic
        } else {
            RowKind::Mesh
        },
        triangles: 0,
        geometric: 0.0,
        bound: None,
        trace_s: t,
        prepare_s: 0.0,
        memory: 0,
        errors: flip.map(|f| Errors {
            rmse: f,
            psnr: 1.0,
            flip: f,
            flip_written: f,
        }),
        pareto: false,
    };
    let mut rows = vec![
        row(1.0, None),
        row(0.5, Some(0.1)),
        row(0.8, Some(0.2)),
        row(2.0, Some(0.01)),
    ];
    mark_pareto(&mut rows);
    let front: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
    assert_eq!(front, vec![true, true, false, false]);
}

#[test]
fn f32_audit_finds_code_not_comments() {
    let dir = std::env::temp_dir().join(format!("sdlc-f32-audit-{}", std::process::id()));
    let sub_dir = dir.join("geometry");
    assert!(std::fs::create_dir_all(&sub_dir).is_ok());
    let _ = std::fs::write(dir.join("a.rs"), "// f32 in a comment\nlet x = 1.0f64;\n");
    let _ = std::fs::write(sub_dir.join("b.rs"), "let y: f32 = 0.0; // f32\n/// f32\n");
    let uses = f32_uses(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(uses, vec![("geometry/b.rs".to_string(), 1)]);
}
