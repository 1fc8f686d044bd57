//! `extrude FILE` (ECE 660 dialect, docs/language.md §6): a profile file to a mesh.
//!
//! The profile is a whole-number count `n`, then `n` points `x y` in the xy-plane, read two
//! by two: points 2s and 2s+1 are the two ends of *waist* s. Each waist is swept along
//! `w = (0, 0, 3)` into a quadrilateral (p, q, q + w, p + w); consecutive waists are joined by
//! four quadrilaterals, and the first and last waists close the ends. A segment between two
//! waists is convex whenever its four profile points are, so every face is oriented outward
//! from the centre of its segment, whatever order the profile was written in. An odd last
//! point has no partner and is not used, as in the student code.

use sdlc_ir::{Face, Mesh, Vec3};

/// The sweep of every waist.
pub const SWEEP: Vec3 = [0.0, 0.0, 3.0];

/// Why a profile makes no mesh.
#[derive(Debug, PartialEq)]
pub enum ProfileError {
    /// Not a profile: the message says where.
    Format(String),
    /// More points than the mesh limit allows.
    TooLarge(String),
}

/// Reads a profile and builds its prism; `max_vertices` bounds the mesh (4 per waist).
pub fn mesh(path: &str, bytes: &[u8], max_vertices: u64) -> Result<Mesh, ProfileError> {
    let text = String::from_utf8_lossy(bytes);
    let mut words = text.split_ascii_whitespace();
    let count = words
        .next()
        .ok_or_else(|| ProfileError::Format("the file is empty".into()))?;
    let n: u64 = count.parse().map_err(|_| {
        ProfileError::Format(format!(
            "the first word, `{}`, is not a whole-number count of points",
            clip(count)
        ))
    })?;
    if n < 4 {
        return Err(ProfileError::Format(format!(
            "{n} points make no prism: at least 4 are needed (two waists of two points)"
        )));
    }
    let waists = n / 2;
    if waists.saturating_mul(4) > max_vertices {
        return Err(ProfileError::TooLarge(format!(
            "{n} points make {} vertices, the limit is {max_vertices}",
            waists.saturating_mul(4)
        )));
    }
    // Bounded by the count check above and by the file's own words.
    let mut points: Vec<[f64; 2]> = Vec::new();
    for i in 0..n {
        let mut coord = || -> Result<f64, ProfileError> {
            let w = words.next().ok_or_else(|| {
                ProfileError::Format(format!("the file announces {n} points but ends after {i}"))
            })?;
            match w.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(ProfileError::Format(format!(
                    "point {i} has `{}` where a finite number belongs",
                    clip(w)
                ))),
            }
        };
        let x = coord()?;
        let y = coord()?;
        points.push([x, y]);
    }
    Ok(build(path, &points))
}

/// The prism of `points` (at least four; an odd last point is unused).
fn build(path: &str, points: &[[f64; 2]]) -> Mesh {
    let waists = points.len() / 2;
    let mut vertices = Vec::with_capacity(waists * 4);
    for w in points.chunks_exact(2) {
        let (p, q) = (w[0], w[1]);
        vertices.push([p[0], p[1], 0.0]);
        vertices.push([q[0], q[1], 0.0]);
        vertices.push([q[0] + SWEEP[0], q[1] + SWEEP[1], SWEEP[2]]);
        vertices.push([p[0] + SWEEP[0], p[1] + SWEEP[1], SWEEP[2]]);
    }
    let mut mesh = Mesh {
        path: path.to_string(),
        vertices,
        normals: Vec::new(),
        faces: Vec::new(),
    };
    let centre = |seg: usize, v: &[Vec3]| -> Vec3 {
        let mut c = [0.0; 3];
        for p in &v[seg * 4..seg * 4 + 8] {
            for k in 0..3 {
                c[k] += p[k] / 8.0;
            }
        }
        c
    };
    for seg in 0..waists - 1 {
        let c = centre(seg, &mesh.vertices);
        for j in 0..4 {
            let a = 4 * seg + j;
            let b = 4 * seg + (j + 3) % 4;
            add_face(&mut mesh, [a, a + 4, b + 4, b], c);
        }
    }
    let first = centre(0, &mesh.vertices);
    add_face(&mut mesh, [0, 1, 2, 3], first);
    let last = 4 * (waists - 1);
    let before = centre(waists - 2, &mesh.vertices);
    add_face(&mut mesh, [last, last + 1, last + 2, last + 3], before);
    mesh
}

/// Adds the quadrilateral `q` facing away from `inside`, with its Newell normal; a face
/// with no area (two equal profile points) is left out.
fn add_face(mesh: &mut Mesh, mut q: [usize; 4], inside: Vec3) {
    let v = |i: usize| mesh.vertices[i];
    let mut n = [0.0f64; 3];
    for k in 0..4 {
        let (a, b) = (v(q[k]), v(q[(k + 1) % 4]));
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if !len.is_finite() || len <= 1e-12 {
        return;
    }
    let p = v(q[0]);
    let out = (p[0] - inside[0]) * n[0] + (p[1] - inside[1]) * n[1] + (p[2] - inside[2]) * n[2];
    if out < 0.0 {
        q.reverse();
        n = [-n[0], -n[1], -n[2]];
    }
    let ni = mesh.normals.len() as u32;
    mesh.normals.push([n[0] / len, n[1] / len, n[2] / len]);
    mesh.faces.push(Face {
        vertices: q.iter().map(|&i| i as u32).collect(),
        normals: vec![ni; 4],
    });
}

fn clip(w: &str) -> String {
    w.chars().take(24).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_profile_makes_a_closed_box_facing_out() {
        // Two waists: the square [0, 1]^2 swept 3 along z is a box with six faces.
        let m = mesh("p.dat", b"4\n0 0\n1 0\n0 1\n1 1\n", 100).expect("a profile");
        assert_eq!(m.vertices.len(), 8);
        assert_eq!(m.faces.len(), 6);
        let centre = [0.5, 0.5, 1.5];
        for f in &m.faces {
            let n = m.normals[f.normals[0] as usize];
            let p = m.vertices[f.vertices[0] as usize];
            let d: f64 = (0..3).map(|k| (p[k] - centre[k]) * n[k]).sum();
            assert!(d > 0.0, "{f:?} faces inward");
        }
    }

    #[test]
    fn bad_profiles_are_errors_not_panics() {
        for (bytes, what) in [
            (&b""[..], "empty"),
            (b"3\n0 0\n1 0\n0 1\n", "at least 4"),
            (b"x 0 0", "count"),
            (b"6\n0 0\n1 0\n0 1\n", "ends after 3"),
            (b"4\n0 0\n1 0\n0 nan\n1 1\n", "finite"),
            (b"18446744073709551615 0 0", "limit"),
        ] {
            let e = mesh("p", bytes, 1000).expect_err(what);
            let msg = match e {
                ProfileError::Format(m) | ProfileError::TooLarge(m) => m,
            };
            assert!(msg.contains(what), "{msg}");
        }
    }
}
