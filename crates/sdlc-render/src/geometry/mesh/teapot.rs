//! The Newell teapot, tessellated from its 32 Bézier patches.
//!
//! Placement: exactly GLUT's `glutSolidTeapot(1.0)`, which draws Newell's data under
//! `glRotate(270°, x) · glScale(0.5) · glTranslate(0, 0, -1.5)`: a Newell point (x, y, z)
//! becomes (x/2, (z - 1.5)/2, -y/2), so the teapot stands along +y with its spout towards +x.
//!
//! Error bound: every patch is sampled on a uniform (nu + 1) × (nv + 1) grid in (u, v) and
//! each grid cell is split into two triangles. For linear interpolation on a triangle,
//! |S(x) - L(x)| ≤ ½ Σ λᵢ |Rᵢ| with the Taylor remainders |Rᵢ| ≤ ½ Q(xᵢ - x), where
//! Q(w) = Muu·w₁² + 2·Muv·|w₁w₂| + Mvv·w₂² ≤ A·w₁² + B·w₂² (A = Muu + Muv, B = Mvv + Muv) and
//! Muu, Muv, Mvv bound |S_uu|, |S_uv|, |S_vv| (6·, 9·, 6· the largest control-net second
//! differences, by the convex-hull property). With Σ λᵢ |xᵢ - x|² ≤ R² (circumradius of the
//! scaled right triangle) this gives |S - L| ≤ (A/nu² + B/nv²)/8. `nu` and `nv` are chosen so
//! that this is at most [`tolerance`] = 1e-3 of the teapot's size (the largest extent of its
//! control-net box, 3.2625 → 0.0033), then raised so patches sharing a boundary curve sample it
//! identically; coincident samples are welded, so the surface has no cracks between patches
//! (the teapot itself is open: the lid does not touch the rim, and the spout is hollow).
//!
//! Normals are the exact patch normals ±(S_u × S_v) at the samples (oriented outwards per
//! patch, see [`FLIP`]); at a collapsed patch corner (lid knob, bottom centre) the normal is
//! taken a hair inside the patch.
//!
//! Public for measurement (the tessellation study of `sdlc-accuracy`): [`ir_mesh`] builds the
//! same tessellation to any bound in [`MIN_TOLERANCE`]`..` as an IR mesh (per-vertex normals,
//! no texture coordinates), [`resolutions_for`] gives its per-patch grids and
//! [`surface_point`] evaluates the exact patches. The built-in `teapot` is
//! `ir_mesh(tolerance())` plus per-patch (u, v).

use super::teapot_data::{PATCHES, VERTICES};
use super::{RawTri, TriMesh};
use glam::{DVec2, DVec3};
use std::collections::BTreeMap;

/// Whether S_u × S_v points into the teapot for each patch (then normals and windings are
/// reversed). Checked by the test `patch_normals_point_outwards`.
const FLIP: [bool; 32] = [true; 32];

/// The control net of patch `p`, placed as GLUT places it: `net[i][j]`, i along u (rows).
pub(crate) fn net(p: usize) -> [[DVec3; 4]; 4] {
    let mut out = [[DVec3::ZERO; 4]; 4];
    if let Some(idx) = PATCHES.get(p) {
        for (k, &vi) in idx.iter().enumerate() {
            let [x, y, z] = VERTICES.get(vi as usize).copied().unwrap_or_default();
            out[k / 4][k % 4] = DVec3::new(0.5 * x, 0.5 * (z - 1.5), -0.5 * y);
        }
    }
    out
}

fn bernstein(t: f64) -> ([f64; 4], [f64; 4]) {
    let s = 1.0 - t;
    (
        [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t],
        [
            -3.0 * s * s,
            3.0 * s * s - 6.0 * t * s,
            6.0 * t * s - 3.0 * t * t,
            3.0 * t * t,
        ],
    )
}

/// The point S(u, v) and the partial derivatives S_u, S_v of a patch.
pub(crate) fn eval(net: &[[DVec3; 4]; 4], u: f64, v: f64) -> (DVec3, DVec3, DVec3) {
    let (bu, du) = bernstein(u);
    let (bv, dv) = bernstein(v);
    let (mut p, mut su, mut sv) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    for i in 0..4 {
        let mut row = DVec3::ZERO;
        let mut row_d = DVec3::ZERO;
        for j in 0..4 {
            row += net[i][j] * bv[j];
            row_d += net[i][j] * dv[j];
        }
        p += row * bu[i];
        su += row * du[i];
        sv += row_d * bu[i];
    }
    (p, su, sv)
}

/// The unit outward normal of patch `p` at (u, v).
pub(crate) fn normal(net: &[[DVec3; 4]; 4], p: usize, u: f64, v: f64) -> DVec3 {
    let flip = FLIP.get(p).copied().unwrap_or(false);
    let mut n = DVec3::ZERO;
    // At a collapsed edge S_u × S_v vanishes; step towards the patch centre until it does not.
    for step in [0.0, 1e-6, 1e-4, 1e-2] {
        let (_, su, sv) = eval(net, u + (0.5 - u) * step, v + (0.5 - v) * step);
        n = su.cross(sv);
        if n.length() > 1e-12 {
            break;
        }
    }
    let n = n.normalize_or_zero();
    if flip { -n } else { n }
}

/// The size the error bound is relative to: the largest extent of the control-net box.
fn size() -> f64 {
    let mut lo = DVec3::INFINITY;
    let mut hi = DVec3::NEG_INFINITY;
    for p in 0..PATCHES.len() {
        for row in net(p) {
            for q in row {
                lo = lo.min(q);
                hi = hi.max(q);
            }
        }
    }
    (hi - lo).max_element()
}

/// The stated bound on the distance from any surface point to the tessellation.
pub fn tolerance() -> f64 {
    1e-3 * size()
}

/// The smallest bound [`ir_mesh`] and [`resolutions_for`] accept: 1e-5 of the teapot's size
/// (about 2 million triangles; the triangle count grows like 1/bound).
pub const MIN_TOLERANCE: f64 = 3.2625e-5;

/// The number of Bézier patches (Newell's 32).
pub const PATCH_COUNT: usize = 32;

/// The point S(u, v) of patch `patch` (placed as GLUT places it), for (u, v) in [0, 1]²;
/// `None` for a patch index out of range or (u, v) outside the unit square or not finite.
pub fn surface_point(patch: usize, u: f64, v: f64) -> Option<[f64; 3]> {
    if patch >= PATCHES.len() || !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v) {
        return None;
    }
    Some(eval(&net(patch), u, v).0.to_array())
}

/// The (nu, nv) of every patch: the bound of the module docs, unified across shared curves.
pub(crate) fn resolutions() -> Vec<(usize, usize)> {
    resolutions_for(tolerance()).unwrap_or_default()
}

/// The (nu, nv) grid of every patch for the error bound `tol` (object units): patch `p`
/// is sampled at u = i/nu, v = j/nv and each cell (i, j) split into the triangles
/// (i,j)(i+1,j)(i+1,j+1) and (i,j)(i+1,j+1)(i,j+1). `None` unless `tol` is finite and at
/// least [`MIN_TOLERANCE`].
pub fn resolutions_for(tol: f64) -> Option<Vec<(usize, usize)>> {
    if !(tol >= MIN_TOLERANCE) || !tol.is_finite() {
        return None;
    }
    let nets: Vec<_> = (0..PATCHES.len()).map(net).collect();
    // Variable 2p is patch p's nu (resolution of its v = 0 and v = 1 columns, which run along
    // u); 2p + 1 its nv (its u = 0 and u = 1 rows, along v).
    let mut need = Vec::with_capacity(2 * nets.len());
    for n in &nets {
        let (a, b) = second_bounds(n);
        need.push(((a / (4.0 * tol)).sqrt().ceil() as usize).max(1));
        need.push(((b / (4.0 * tol)).sqrt().ceil() as usize).max(1));
    }
    let mut parent: Vec<usize> = (0..need.len()).collect();
    let mut curves: Vec<([DVec3; 4], usize)> = Vec::new();
    for (p, n) in nets.iter().enumerate() {
        let rows = [n[0], n[3]];
        let cols = [0, 3].map(|j| [n[0][j], n[1][j], n[2][j], n[3][j]]);
        for (c, var) in rows
            .into_iter()
            .map(|r| (r, 2 * p + 1))
            .chain(cols.into_iter().map(|c| (c, 2 * p)))
        {
            if c.iter().all(|q| *q == c[0]) {
                continue; // a collapsed edge constrains nothing
            }
            for (other, ov) in &curves {
                let same = (0..4).all(|k| (c[k] - other[k]).length() < 1e-12);
                let rev = (0..4).all(|k| (c[k] - other[3 - k]).length() < 1e-12);
                if same || rev {
                    let (ra, rb) = (find(&mut parent, var), find(&mut parent, *ov));
                    parent[ra] = rb;
                }
            }
            curves.push((c, var));
        }
    }
    let mut best = vec![1usize; need.len()];
    for (v, &n) in need.iter().enumerate() {
        let r = find(&mut parent, v);
        best[r] = best[r].max(n);
    }
    Some(
        (0..nets.len())
            .map(|p| {
                let nu = best[find(&mut parent, 2 * p)];
                let nv = best[find(&mut parent, 2 * p + 1)];
                (nu, nv)
            })
            .collect(),
    )
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// (A, B) of the module docs for one control net.
pub(crate) fn second_bounds(n: &[[DVec3; 4]; 4]) -> (f64, f64) {
    let mut duu: f64 = 0.0;
    let mut dvv: f64 = 0.0;
    let mut duv: f64 = 0.0;
    for i in 0..4 {
        for j in 0..4 {
            if i < 2 {
                duu = duu.max((n[i + 2][j] - 2.0 * n[i + 1][j] + n[i][j]).length());
            }
            if j < 2 {
                dvv = dvv.max((n[i][j + 2] - 2.0 * n[i][j + 1] + n[i][j]).length());
            }
            if i < 3 && j < 3 {
                duv = duv.max((n[i + 1][j + 1] - n[i + 1][j] - n[i][j + 1] + n[i][j]).length());
            }
        }
    }
    let (muu, mvv, muv) = (6.0 * duu, 6.0 * dvv, 9.0 * duv);
    (muu + muv, mvv + muv)
}

/// Welds points closer than 1e-9 into one index.
struct Welder {
    map: BTreeMap<[i64; 3], u32>,
    points: Vec<DVec3>,
}

impl Welder {
    const CELL: f64 = 1e-9;

    fn index(&mut self, p: DVec3) -> u32 {
        let key = (p / Self::CELL).round().as_i64vec3().to_array();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let k = [key[0] + dx, key[1] + dy, key[2] + dz];
                    if let Some(&i) = self.map.get(&k)
                        && (self.points[i as usize] - p).length() <= Self::CELL
                    {
                        return i;
                    }
                }
            }
        }
        let i = self.points.len() as u32;
        self.points.push(p);
        self.map.insert(key, i);
        i
    }
}

/// The tessellated teapot, and for each patch the range of its triangles in the output
/// order of `TriMesh::build` input (used by the error-bound test).
pub(crate) fn tessellate() -> (Vec<DVec3>, Vec<RawTri>, Vec<std::ops::Range<usize>>) {
    tessellate_grids(&resolutions())
}

/// [`tessellate`] on the given per-patch grids.
fn tessellate_grids(
    res: &[(usize, usize)],
) -> (Vec<DVec3>, Vec<RawTri>, Vec<std::ops::Range<usize>>) {
    let mut weld = Welder {
        map: BTreeMap::new(),
        points: Vec::new(),
    };
    let mut tris = Vec::new();
    let mut ranges = Vec::new();
    for (p, &(nu, nv)) in res.iter().enumerate() {
        let n = net(p);
        let start = tris.len();
        let flip = FLIP.get(p).copied().unwrap_or(false);
        // Grid samples: index, normal, (u, v).
        let mut grid = Vec::with_capacity((nu + 1) * (nv + 1));
        for i in 0..=nu {
            for j in 0..=nv {
                let (u, v) = (i as f64 / nu as f64, j as f64 / nv as f64);
                let (pt, _, _) = eval(&n, u, v);
                // Texture (s, t) = (column, row) parameter, as GLUT's evaluator maps them.
                grid.push((weld.index(pt), normal(&n, p, u, v), DVec2::new(v, u)));
            }
        }
        let at = |i: usize, j: usize| grid[i * (nv + 1) + j];
        for i in 0..nu {
            for j in 0..nv {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                let quads = if flip {
                    [[a, c, b], [a, d, c]]
                } else {
                    [[a, b, c], [a, c, d]]
                };
                for [x, y, z] in quads {
                    tris.push(RawTri {
                        v: [x.0, y.0, z.0],
                        normals: Some([x.1, y.1, z.1]),
                        uvs: Some([x.2, y.2, z.2]),
                    });
                }
            }
        }
        ranges.push(start..tris.len());
    }
    (weld.points, tris, ranges)
}

/// The teapot mesh.
pub(crate) fn mesh() -> TriMesh {
    let (points, tris, _) = tessellate();
    TriMesh::build(points, tris)
}

/// The teapot tessellated to the error bound `tol` (see [`resolutions_for`]) as an IR mesh,
/// as a `.3vn` file with per-vertex normals would give it: welded vertices, one exact patch
/// normal per triangle corner (a seam between patches keeps each patch's own normal, as the
/// built-in mesh does), triangles counter-clockwise seen from outside, in patch order.
/// Degenerate triangles at collapsed patch corners are left in (the renderer drops them).
/// `None` when `tol` is out of range.
pub fn ir_mesh(tol: f64) -> Option<sdlc_ir::Mesh> {
    let (points, tris, _) = tessellate_grids(&resolutions_for(tol)?);
    // Normals are shared where they are bit-identical (within a patch, every sample's normal
    // is used by up to six triangles).
    let mut normals: Vec<[f64; 3]> = Vec::new();
    let mut index: BTreeMap<[u64; 3], u32> = BTreeMap::new();
    let mut faces = Vec::with_capacity(tris.len());
    for t in &tris {
        let mut ns = Vec::with_capacity(3);
        for n in t.normals.unwrap_or_default() {
            let n = n.to_array();
            let next = u32::try_from(normals.len()).ok()?;
            let i = *index.entry(n.map(f64::to_bits)).or_insert(next);
            if i == next {
                normals.push(n);
            }
            ns.push(i);
        }
        faces.push(sdlc_ir::Face {
            vertices: t.v.to_vec(),
            normals: ns,
        });
    }
    Some(sdlc_ir::Mesh {
        path: format!("teapot (bound {tol:e})"),
        vertices: points.iter().map(|p| p.to_array()).collect(),
        normals,
        faces,
    })
}
