//! UV-grid meshes of the sphere and the torus, and the geometric error of meshes.

use super::*;
// Small vector helpers (the crate does not depend on glam).

pub(super) type V = [f64; 3];

pub(super) fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(super) fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub(super) fn mul(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub(super) fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(super) fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub(super) fn length(a: V) -> f64 {
    dot(a, a).sqrt()
}
pub(super) fn normalize(a: V) -> V {
    let l = length(a);
    if l > 0.0 { mul(a, 1.0 / l) } else { a }
}

// ---------------------------------------------------------------------------------------
// Mesh generators.

/// A true surface the generators sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    /// The unit sphere (the renderer's generic sphere).
    Sphere,
    /// The renderer's generic torus: ring [`TORUS_RING`] about z, tube [`TORUS_TUBE`].
    Torus,
}

impl Surface {
    /// Distance from `p` to the surface.
    pub fn distance(self, p: V) -> f64 {
        match self {
            Surface::Sphere => (length(p) - 1.0).abs(),
            Surface::Torus => {
                let rho = p[0].hypot(p[1]);
                ((rho - TORUS_RING).hypot(p[2]) - TORUS_TUBE).abs()
            }
        }
    }

    /// Largest extent of the bounding box (what relative errors are relative to).
    pub fn size(self) -> f64 {
        match self {
            Surface::Sphere => 2.0,
            Surface::Torus => 2.0 * (TORUS_RING + TORUS_TUBE),
        }
    }
}

/// A UV-grid mesh and what its error measurement needs.
#[derive(Clone, Debug, PartialEq)]
pub struct UvMesh {
    pub surface: Surface,
    pub mesh: ir::Mesh,
    /// The first `column_faces` faces are one column of the grid; rotating it about z by
    /// 2πk/segments gives the others, exactly as it maps the surface onto itself.
    pub column_faces: usize,
}

/// A UV sphere: `bands` latitude bands between the poles on ±z (`bands ≥ 2`), `segments`
/// longitude segments (`≥ 3`); every vertex on the unit sphere with its exact normal, a fan of
/// triangles at each pole and two triangles per other cell, counter-clockwise seen from
/// outside, `2·segments·(bands - 1)` triangles, closed (no seam: the last column reuses the
/// first one's vertices). Faces are in column order.
pub fn uv_sphere(bands: usize, segments: usize) -> Option<UvMesh> {
    if bands < 2 || segments < 3 {
        return None;
    }
    let mut vertices = vec![[0.0, 0.0, 1.0]];
    for j in 1..bands {
        let theta = std::f64::consts::PI * j as f64 / bands as f64;
        let (st, ct) = theta.sin_cos();
        for i in 0..segments {
            let phi = std::f64::consts::TAU * i as f64 / segments as f64;
            let (sp, cp) = phi.sin_cos();
            vertices.push([st * cp, st * sp, ct]);
        }
    }
    vertices.push([0.0, 0.0, -1.0]);
    let south = u32::try_from(vertices.len() - 1).ok()?;
    let ring = |j: usize, i: usize| -> u32 { (1 + (j - 1) * segments + i % segments) as u32 };
    let mut faces = Vec::with_capacity(2 * segments * (bands - 1));
    let mut tri = |v: [u32; 3]| {
        faces.push(ir::Face {
            vertices: v.to_vec(),
            normals: v.to_vec(),
        });
    };
    for i in 0..segments {
        for j in 0..bands {
            // Cell between latitudes j and j + 1 (j = 0 at the north pole): a, d on the
            // upper ring, b, c on the lower, columns i and i + 1.
            if j == 0 {
                tri([0, ring(1, i), ring(1, i + 1)]);
            } else if j == bands - 1 {
                tri([ring(j, i), south, ring(j, i + 1)]);
            } else {
                let (a, b, c, d) = (
                    ring(j, i),
                    ring(j + 1, i),
                    ring(j + 1, i + 1),
                    ring(j, i + 1),
                );
                tri([a, b, c]);
                tri([a, c, d]);
            }
        }
    }
    Some(UvMesh {
        surface: Surface::Sphere,
        mesh: ir::Mesh {
            path: format!("uv sphere {segments}x{bands}"),
            normals: vertices.clone(),
            vertices,
            faces,
        },
        column_faces: 2 * (bands - 1),
    })
}

/// A UV torus (the renderer's generic one: ring [`TORUS_RING`] about z, tube
/// [`TORUS_TUBE`]): `segments` around the ring and `tube` around the tube (each `≥ 3`), every
/// vertex on the torus with its exact normal, two triangles per cell, counter-clockwise seen
/// from outside, `2·segments·tube` triangles, closed. Faces are in column order.
pub fn uv_torus(segments: usize, tube: usize) -> Option<UvMesh> {
    if segments < 3 || tube < 3 {
        return None;
    }
    let mut vertices = Vec::with_capacity(segments * tube);
    let mut normals = Vec::with_capacity(segments * tube);
    for i in 0..segments {
        let phi = std::f64::consts::TAU * i as f64 / segments as f64;
        let (sp, cp) = phi.sin_cos();
        for j in 0..tube {
            let theta = std::f64::consts::TAU * j as f64 / tube as f64;
            let (st, ct) = theta.sin_cos();
            let rho = TORUS_RING + TORUS_TUBE * ct;
            vertices.push([rho * cp, rho * sp, TORUS_TUBE * st]);
            normals.push([ct * cp, ct * sp, st]);
        }
    }
    let at = |i: usize, j: usize| -> u32 { ((i % segments) * tube + j % tube) as u32 };
    let mut faces = Vec::with_capacity(2 * segments * tube);
    for i in 0..segments {
        for j in 0..tube {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            for v in [[a, b, c], [a, c, d]] {
                faces.push(ir::Face {
                    vertices: v.to_vec(),
                    normals: v.to_vec(),
                });
            }
        }
    }
    Some(UvMesh {
        surface: Surface::Torus,
        mesh: ir::Mesh {
            path: format!("uv torus {segments}x{tube}"),
            vertices,
            normals,
            faces,
        },
        column_faces: 2 * tube,
    })
}

/// The closest point of triangle `abc` to `p` (Ericson, *Real-Time Collision Detection*
/// §5.1.5).
pub fn closest_on_triangle(p: V, a: V, b: V, c: V) -> V {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return add(a, mul(ab, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return add(a, mul(ac, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return add(b, mul(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = 1.0 / (va + vb + vc);
    add(a, add(mul(ab, vb * denom), mul(ac, vc * denom)))
}

/// The largest `f` over triangle `abc`: the maximum of a barycentric grid of `k` steps a side,
/// refined from the best grid point by a pattern search down to steps of 1e-12.
pub fn max_over_triangle(f: impl Fn(V) -> f64, a: V, b: V, c: V, k: usize) -> f64 {
    let k = k.max(1);
    let (ab, ac) = (sub(b, a), sub(c, a));
    let at = |u: f64, v: f64| add(a, add(mul(ab, u), mul(ac, v)));
    let (mut best, mut bu, mut bv) = (f64::NEG_INFINITY, 0.0, 0.0);
    for i in 0..=k {
        for j in 0..=k - i {
            let (u, v) = (i as f64 / k as f64, j as f64 / k as f64);
            let val = f(at(u, v));
            if val > best {
                (best, bu, bv) = (val, u, v);
            }
        }
    }
    let mut step = 1.0 / k as f64;
    let dirs = [
        (1.0, 0.0),
        (-1.0, 0.0),
        (0.0, 1.0),
        (0.0, -1.0),
        (1.0, -1.0),
        (-1.0, 1.0),
        (1.0, 1.0),
        (-1.0, -1.0),
    ];
    for _ in 0..400 {
        if step < 1e-12 {
            break;
        }
        let mut moved = false;
        for (du, dv) in dirs {
            let (u, v) = (bu + du * step, bv + dv * step);
            if u < 0.0 || v < 0.0 || u + v > 1.0 {
                continue;
            }
            let val = f(at(u, v));
            if val > best {
                (best, bu, bv, moved) = (val, u, v, true);
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    best
}

pub(super) fn corners(mesh: &ir::Mesh, face: &ir::Face) -> Option<[V; 3]> {
    let v = |k: usize| {
        face.vertices
            .get(k)
            .and_then(|&i| mesh.vertices.get(i as usize))
            .copied()
    };
    Some([v(0)?, v(1)?, v(2)?])
}

/// The largest distance from a point of the mesh to its true surface (see the module docs):
/// exact for the sphere, dense sampling with refinement for the torus.
pub fn geometric_error(m: &UvMesh) -> f64 {
    let mut worst: f64 = 0.0;
    for face in m.mesh.faces.iter().take(m.column_faces) {
        let Some([a, b, c]) = corners(&m.mesh, face) else {
            continue;
        };
        let e = match m.surface {
            Surface::Sphere => 1.0 - length(closest_on_triangle([0.0; 3], a, b, c)),
            Surface::Torus => max_over_triangle(|p| Surface::Torus.distance(p), a, b, c, 24),
        };
        worst = worst.max(e);
    }
    worst
}

pub use sdlc_render::testkit::Rng;

/// The largest sampled distance |S(u, v) - L(u, v)| between the teapot's exact patches and
/// their linear interpolation on the tessellation grid of bound `tol` (what the bound bounds;
/// it is at least the distance from S(u, v) to the mesh): `samples` random (u, v) a patch.
/// `None` when `tol` is out of range.
pub fn teapot_sampled_deviation(tol: f64, samples: usize, rng: &mut Rng) -> Option<f64> {
    let res = teapot::resolutions_for(tol)?;
    let mut worst: f64 = 0.0;
    for (p, &(nu, nv)) in res.iter().enumerate() {
        let at = |u: f64, v: f64| teapot::surface_point(p, u.min(1.0), v.min(1.0));
        for _ in 0..samples {
            let (u, v) = (rng.next_f64(), rng.next_f64());
            let (fu, fv) = (u * nu as f64, v * nv as f64);
            let (i, j) = ((fu as usize).min(nu - 1), (fv as usize).min(nv - 1));
            let (s, t) = (fu - i as f64, fv - j as f64);
            let g =
                |di: usize, dj: usize| at((i + di) as f64 / nu as f64, (j + dj) as f64 / nv as f64);
            let (Some(p00), Some(p10), Some(p11), Some(p01), Some(x)) =
                (g(0, 0), g(1, 0), g(1, 1), g(0, 1), at(u, v))
            else {
                continue;
            };
            // Cell (i, j) is split along its (0,0)-(1,1) diagonal: (p00, p10, p11) where s ≥ t,
            // (p00, p11, p01) where t > s.
            let l = if s >= t {
                add(p00, add(mul(sub(p10, p00), s), mul(sub(p11, p10), t)))
            } else {
                add(p00, add(mul(sub(p01, p00), t), mul(sub(p11, p01), s)))
            };
            worst = worst.max(length(sub(x, l)));
        }
    }
    Some(worst)
}

/// The teapot's size: the bounds are relative to it ([`teapot::tolerance`] is 1e-3 of it).
pub fn teapot_size() -> f64 {
    teapot::tolerance() / 1e-3
}
