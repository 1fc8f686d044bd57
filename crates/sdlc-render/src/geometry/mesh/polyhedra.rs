//! The built-in convex polyhedra, each given by its vertex set; the faces come from a small
//! exact-enough convex hull, so no face list is typed in by hand.
//!
//! Every solid is centred and scaled so its bounding box is [-1, 1]³ (docs/language.md §2.4):
//! - tetrahedron: alternate corners of the cube, (1,1,1), (1,-1,-1), (-1,1,-1), (-1,-1,1);
//! - octahedron: (±1,0,0), (0,±1,0), (0,0,±1);
//! - dodecahedron: Hill's `Dodeca.3vn` orientation: (±1/φ, ±1/φ, ±1/φ), (±1, 0, ±1/φ²),
//!   (0, ±1/φ², ±1), (±1/φ², ±1, 0);
//! - icosahedron: (0, ±1/φ, ±1), (±1/φ, ±1, 0), (±1, 0, ±1/φ);
//! - buckyball (truncated icosahedron): the cyclic permutations of (0, ±1, ±3φ),
//!   (±1, ±(2+φ), ±2φ), (±φ, ±2, ±φ³), divided by 3φ;
//! - diamond: a simplified round brilliant about the z axis: an octagonal table, a 16-point
//!   girdle and a pointed culet (crown angle 34.5°, pavilion angle 40.75°, table 55 % of the
//!   girdle), stretched along z to fill the box: table at z = 1, culet at z = -1.

use glam::DVec3;

/// The golden ratio.
const PHI: f64 = 1.618_033_988_749_895;

/// The vertex set of a built-in polyhedron, already normalised to the box [-1, 1]³.
pub(crate) fn vertices(kind: Kind) -> Vec<DVec3> {
    let raw = match kind {
        Kind::Tetrahedron => vec![
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(1.0, -1.0, -1.0),
            DVec3::new(-1.0, 1.0, -1.0),
            DVec3::new(-1.0, -1.0, 1.0),
        ],
        Kind::Octahedron => {
            let mut v = Vec::new();
            for s in [1.0, -1.0] {
                v.push(DVec3::new(s, 0.0, 0.0));
                v.push(DVec3::new(0.0, s, 0.0));
                v.push(DVec3::new(0.0, 0.0, s));
            }
            v
        }
        Kind::Dodecahedron => {
            let (a, b) = (PHI - 1.0, 2.0 - PHI); // 1/φ and 1/φ²
            let mut v = Vec::new();
            for sx in [1.0, -1.0] {
                for sy in [1.0, -1.0] {
                    for sz in [1.0, -1.0] {
                        v.push(DVec3::new(sx * a, sy * a, sz * a));
                    }
                }
            }
            for s in [1.0, -1.0] {
                for t in [1.0, -1.0] {
                    v.push(DVec3::new(s, 0.0, t * b));
                    v.push(DVec3::new(0.0, s * b, t));
                    v.push(DVec3::new(s * b, t, 0.0));
                }
            }
            v
        }
        Kind::Icosahedron => cyclic(&[[0.0, PHI - 1.0, 1.0]]),
        Kind::Buckyball => cyclic(&[
            [0.0, 1.0, 3.0 * PHI],
            [1.0, 2.0 + PHI, 2.0 * PHI],
            [PHI, 2.0, 2.0 * PHI + 1.0],
        ]),
        Kind::Diamond => diamond(),
    };
    normalise_box(raw)
}

/// Which built-in polyhedron.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Tetrahedron,
    Octahedron,
    Dodecahedron,
    Icosahedron,
    Buckyball,
    Diamond,
}

/// All sign combinations of each seed, in the three cyclic permutations of its coordinates
/// (duplicates from zero coordinates removed).
fn cyclic(seeds: &[[f64; 3]]) -> Vec<DVec3> {
    let mut out: Vec<DVec3> = Vec::new();
    for s in seeds {
        for sx in [1.0, -1.0] {
            for sy in [1.0, -1.0] {
                for sz in [1.0, -1.0] {
                    let p = [sx * s[0], sy * s[1], sz * s[2]];
                    for r in 0..3 {
                        let q = DVec3::new(p[r % 3], p[(r + 1) % 3], p[(r + 2) % 3]);
                        // Exact comparison: duplicates come only from ±0.
                        if !out.contains(&q) {
                            out.push(q);
                        }
                    }
                }
            }
        }
    }
    out
}

fn diamond() -> Vec<DVec3> {
    use std::f64::consts::PI;
    let table = 0.55;
    let crown = (1.0 - table) * (34.5f64).to_radians().tan();
    let pavilion = (40.75f64).to_radians().tan();
    let mut v = Vec::new();
    for k in 0..8 {
        let a = k as f64 * PI / 4.0;
        v.push(DVec3::new(table * a.cos(), table * a.sin(), crown));
    }
    for k in 0..16 {
        // Exact ±1 at the quarter turns so the box is exact after normalisation.
        let (c, s) = match k {
            0 => (1.0, 0.0),
            4 => (0.0, 1.0),
            8 => (-1.0, 0.0),
            12 => (0.0, -1.0),
            _ => {
                let a = k as f64 * PI / 8.0;
                (a.cos(), a.sin())
            }
        };
        v.push(DVec3::new(c, s, 0.0));
    }
    v.push(DVec3::new(0.0, 0.0, -pavilion));
    v
}

/// Maps the bounding box of `points` onto [-1, 1]³, axis by axis.
fn normalise_box(points: Vec<DVec3>) -> Vec<DVec3> {
    let lo = points.iter().fold(DVec3::INFINITY, |a, p| a.min(*p));
    let hi = points.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(*p));
    let size = hi - lo;
    let mid = lo + hi;
    points.into_iter().map(|p| (2.0 * p - mid) / size).collect()
}

/// The faces of the convex hull of `points` (a few dozen points in general position up to
/// exactly coplanar face sets): each face lists its vertex indices counter-clockwise seen from
/// outside. O(n⁴), fine for the built-in solids (built once).
pub(crate) fn hull(points: &[DVec3]) -> Vec<Vec<u32>> {
    const EPS: f64 = 1e-9;
    let n = points.len();
    let mut faces: Vec<Vec<u32>> = Vec::new();
    let mut planes: Vec<(DVec3, f64)> = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let (pi, pj, pk) = (points[i], points[j], points[k]);
                let cr = (pj - pi).cross(pk - pi);
                let len = cr.length();
                if len < EPS {
                    continue;
                }
                let mut nrm = cr / len;
                let mut off = nrm.dot(pi);
                let (mut above, mut below) = (false, false);
                for p in points {
                    let s = nrm.dot(*p) - off;
                    above |= s > EPS;
                    below |= s < -EPS;
                }
                if above && below {
                    continue;
                }
                if above {
                    nrm = -nrm;
                    off = -off;
                }
                if planes
                    .iter()
                    .any(|(m, o)| (*m - nrm).length() < 1e-7 && (o - off).abs() < 1e-7)
                {
                    continue;
                }
                let members: Vec<u32> = (0..n)
                    .filter(|&m| (nrm.dot(points[m]) - off).abs() <= EPS)
                    .map(|m| m as u32)
                    .collect();
                faces.push(order_ccw(points, members, nrm));
                planes.push((nrm, off));
            }
        }
    }
    faces
}

/// Sorts the coplanar `members` counter-clockwise about `normal` (seen from its tip).
fn order_ccw(points: &[DVec3], mut members: Vec<u32>, normal: DVec3) -> Vec<u32> {
    let at = |m: u32| points[m as usize];
    let centre = members.iter().map(|&m| at(m)).sum::<DVec3>() / members.len() as f64;
    let u = (at(members[0]) - centre).normalize();
    let w = normal.cross(u);
    let angle = |m: u32| {
        let r = at(m) - centre;
        r.dot(w).atan2(r.dot(u))
    };
    members.sort_by(|&a, &b| angle(a).total_cmp(&angle(b)));
    members
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [Kind; 6] = [
        Kind::Tetrahedron,
        Kind::Octahedron,
        Kind::Dodecahedron,
        Kind::Icosahedron,
        Kind::Buckyball,
        Kind::Diamond,
    ];

    #[test]
    fn face_structure_matches_the_solids() {
        // (vertices, faces, [(face size, how many)]) per solid.
        type Expect = (usize, usize, &'static [(usize, usize)]);
        let expect: [Expect; 6] = [
            (4, 4, &[(3, 4)]),
            (6, 8, &[(3, 8)]),
            (20, 12, &[(5, 12)]),
            (12, 20, &[(3, 20)]),
            (60, 32, &[(5, 12), (6, 20)]),
            // table + 8 star + 16 upper girdle facets + 16 pavilion facets
            (25, 41, &[(3, 40), (8, 1)]),
        ];
        for (kind, (nv, nf, sizes)) in ALL.iter().zip(expect) {
            let v = vertices(*kind);
            let f = hull(&v);
            assert_eq!(v.len(), nv, "{kind:?}");
            assert_eq!(f.len(), nf, "{kind:?}");
            for &(size, count) in sizes {
                let c = f.iter().filter(|face| face.len() == size).count();
                assert_eq!(c, count, "{kind:?}: faces with {size} vertices");
            }
            // Euler: V - E + F = 2.
            let e: usize = f.iter().map(Vec::len).sum::<usize>() / 2;
            assert_eq!(nv + nf, e + 2, "{kind:?}");
        }
    }

    #[test]
    fn dodecahedron_has_hills_vertices() {
        // Hill's Dodeca.3vn (6 digits).
        let v = vertices(Kind::Dodecahedron);
        for p in [
            [0.618034, 0.618034, 0.618034],
            [1.0, 0.0, 0.381966],
            [0.0, -0.381966, 1.0],
            [-0.381966, -1.0, 0.0],
        ] {
            let p = DVec3::from_array(p);
            assert!(v.iter().any(|q| (*q - p).length() < 1e-6), "{p}");
        }
    }
}
