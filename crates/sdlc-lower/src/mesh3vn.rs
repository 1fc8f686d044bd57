//! The `.3vn` mesh format of docs/language.md §3: whitespace-separated ASCII numbers, no comments.
//!
//! `numVerts numNorms numFaces`, the vertices, the normals, then per face `n`, `n` vertex
//! indices and `n` normal indices (0-based). Nothing is allocated from the header's counts
//! before the numbers are there: the arenas grow as numbers are read, so a lying header
//! cannot make the reader allocate more than the file holds.

use sdlc_ir::{Face, Mesh, Vec3};

/// Bounds on one mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshLimits {
    pub max_bytes: u64,
    pub max_vertices: u64,
    pub max_normals: u64,
    pub max_faces: u64,
}

impl Default for MeshLimits {
    fn default() -> Self {
        MeshLimits {
            // As large as the largest scene file sdlc reads (64 MiB): about two million
            // vertices written out, and a few hundred MiB once triangulated and indexed.
            max_bytes: 64 << 20,
            max_vertices: 4_000_000,
            max_normals: 4_000_000,
            max_faces: 4_000_000,
        }
    }
}

/// Why a file is not a valid `.3vn` mesh.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// Malformed content; `face` names the 0-based face when the problem is in one.
    Format {
        message: String,
        face: Option<usize>,
    },
    /// More vertices, normals or faces than the limits allow.
    TooLarge { message: String },
}

/// A parsed mesh and the faces with no area (0-based), for a warning.
#[derive(Clone, Debug, PartialEq)]
pub struct Parsed {
    pub mesh: Mesh,
    pub degenerate: Vec<usize>,
}

struct Reader<'b> {
    bytes: &'b [u8],
    pos: usize,
}

impl<'b> Reader<'b> {
    fn new(bytes: &'b [u8]) -> Self {
        Reader { bytes, pos: 0 }
    }

    /// The next whitespace-separated word.
    fn word(&mut self) -> Option<&'b [u8]> {
        let rest = self.bytes.get(self.pos..)?;
        let start = rest
            .iter()
            .position(|b| !b.is_ascii_whitespace() && *b != 0x0b)?;
        let rest = &rest[start..];
        let len = rest
            .iter()
            .position(|b| b.is_ascii_whitespace() || *b == 0x0b)
            .unwrap_or(rest.len());
        self.pos += start + len;
        Some(&rest[..len])
    }

    fn number(&mut self, what: &dyn Fn() -> String, face: Option<usize>) -> Result<f64, MeshError> {
        let Some(w) = self.word() else {
            return Err(MeshError::Format {
                message: format!("the file ends before {}", what()),
                face,
            });
        };
        let text = std::str::from_utf8(w).unwrap_or("");
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(MeshError::Format {
                message: format!(
                    "expected a number for {}, found `{}`",
                    what(),
                    String::from_utf8_lossy(w)
                ),
                face,
            }),
        }
    }

    fn count(&mut self, what: &dyn Fn() -> String, face: Option<usize>) -> Result<u64, MeshError> {
        let v = self.number(what, face)?;
        if v < 0.0 || v.fract() != 0.0 || v > u32::MAX as f64 {
            return Err(MeshError::Format {
                message: format!("{} must be a whole number, found {v}", what()),
                face,
            });
        }
        Ok(v as u64)
    }

    fn vec3(&mut self, what: &dyn Fn() -> String) -> Result<Vec3, MeshError> {
        Ok([
            self.number(what, None)?,
            self.number(what, None)?,
            self.number(what, None)?,
        ])
    }
}

/// Parses a `.3vn` file. `path` is stored in the mesh as written in the scene.
pub fn parse(path: &str, bytes: &[u8], limits: &MeshLimits) -> Result<Parsed, MeshError> {
    let mut r = Reader::new(bytes);
    let nv = r.count(&|| "the vertex count".into(), None)?;
    let nn = r.count(&|| "the normal count".into(), None)?;
    let nf = r.count(&|| "the face count".into(), None)?;
    for (n, max, what) in [
        (nv, limits.max_vertices, "vertices"),
        (nn, limits.max_normals, "normals"),
        (nf, limits.max_faces, "faces"),
    ] {
        if n > max {
            return Err(MeshError::TooLarge {
                message: format!("{n} {what}, the limit is {max}"),
            });
        }
    }
    let mut vertices = Vec::new();
    for i in 0..nv {
        vertices.push(r.vec3(&|| format!("vertex {i}"))?);
    }
    let mut normals = Vec::new();
    for i in 0..nn {
        normals.push(r.vec3(&|| format!("normal {i}"))?);
    }
    let mut faces = Vec::new();
    let mut degenerate = Vec::new();
    for f in 0..nf as usize {
        let n = r.count(&|| format!("the vertex count of face {f}"), Some(f))?;
        if n < 3 {
            return Err(MeshError::Format {
                message: format!("face {f} has {n} vertices, a face needs at least 3"),
                face: Some(f),
            });
        }
        // `fv` grows as indices are read, so a huge `n` costs no more than the file holds.
        let mut fv = Vec::new();
        for k in 0..n {
            let i = r.count(&|| format!("vertex index {k} of face {f}"), Some(f))?;
            if i >= nv {
                return Err(MeshError::Format {
                    message: format!(
                        "face {f} uses vertex {i}, but the file has {nv} vertices (indices are 0-based)"
                    ),
                    face: Some(f),
                });
            }
            fv.push(i as u32);
        }
        let mut fnorm = Vec::new();
        for k in 0..n {
            let i = r.count(&|| format!("normal index {k} of face {f}"), Some(f))?;
            if i >= nn {
                return Err(MeshError::Format {
                    message: format!(
                        "face {f} uses normal {i}, but the file has {nn} normals (indices are 0-based)"
                    ),
                    face: Some(f),
                });
            }
            fnorm.push(i as u32);
        }
        if has_no_area(&vertices, &fv) {
            degenerate.push(f);
        }
        faces.push(Face {
            vertices: fv,
            normals: fnorm,
        });
    }
    Ok(Parsed {
        mesh: Mesh {
            path: path.to_string(),
            vertices,
            normals,
            faces,
        },
        degenerate,
    })
}

/// Whether a polygon's area (Newell's method) is negligible against its longest edge.
fn has_no_area(vertices: &[Vec3], face: &[u32]) -> bool {
    let p = |i: usize| -> Vec3 {
        face.get(i)
            .and_then(|&v| vertices.get(v as usize))
            .copied()
            .unwrap_or([0.0; 3])
    };
    let n = face.len();
    let mut normal = [0.0f64; 3];
    let mut longest = 0.0f64;
    let o = p(0);
    for i in 0..n {
        let a = p(i);
        let b = p((i + 1) % n);
        let (ax, ay, az) = (a[0] - o[0], a[1] - o[1], a[2] - o[2]);
        let (bx, by, bz) = (b[0] - o[0], b[1] - o[1], b[2] - o[2]);
        normal[0] += ay * bz - az * by;
        normal[1] += az * bx - ax * bz;
        normal[2] += ax * by - ay * bx;
        let e = (b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2);
        longest = longest.max(e);
    }
    let area2 = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
    area2 <= 1e-12 * longest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_square_and_a_triangle() {
        let src = b"4 1 2\r\n0 0 0  1 0 0  1 1 0  0 1 0\n0 0 1\n4 0 1 2 3 0 0 0 0\n3 0 1 2 0 0 0\n";
        let p = parse("sq.3vn", src, &MeshLimits::default()).expect("valid");
        assert_eq!(p.mesh.vertices.len(), 4);
        assert_eq!(p.mesh.faces[0].vertices, [0, 1, 2, 3]);
        assert_eq!(p.mesh.faces[1].normals, [0, 0, 0]);
        assert!(p.degenerate.is_empty());
    }

    #[test]
    fn errors_name_the_face() {
        let lim = MeshLimits::default();
        let e = parse("x", b"3 1 1 0 0 0 1 0 0 0 1 0 0 0 1 3 0 1 5 0 0 0", &lim).unwrap_err();
        assert!(
            matches!(&e, MeshError::Format { face: Some(0), message } if message.contains("vertex 5")),
            "{e:?}"
        );
        let e = parse("x", b"3 1 1 0 0 0 1 0 0 0 1 0 0 0 1 2 0 1 0 0", &lim).unwrap_err();
        assert!(matches!(e, MeshError::Format { face: Some(0), .. }));
        let e = parse("x", b"3 1 1 0 0 0 1 0 0", &lim).unwrap_err();
        assert!(matches!(e, MeshError::Format { face: None, .. }));
        let e = parse("x", b"3 1 nan", &lim).unwrap_err();
        assert!(matches!(e, MeshError::Format { .. }));
        let e = parse("x", b"99999999999 1 1", &lim).unwrap_err();
        assert!(matches!(
            e,
            MeshError::Format { .. } | MeshError::TooLarge { .. }
        ));
        let e = parse("x", b"20000000 1 1", &lim).unwrap_err();
        assert!(matches!(e, MeshError::TooLarge { .. }));
    }

    #[test]
    fn degenerate_faces_are_found() {
        let src = b"3 1 1 0 0 0 1 0 0 2 0 0 0 0 1 3 0 1 2 0 0 0";
        let p = parse("x", src, &MeshLimits::default()).expect("valid");
        assert_eq!(p.degenerate, [0]);
    }

    #[test]
    fn hill_corpus_meshes_parse() {
        let dir = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/hill_sdl_corpus/yuzhidi__ComputerGraphicsUsingOpenGL3rdEdition"
        );
        let Ok(entries) = std::fs::read_dir(dir) else {
            // The corpus is not part of the repository; CI has it beside the clone.
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI=true but {dir} is missing"
            );
            return;
        };
        let mut n = 0;
        for e in entries.flatten() {
            let path = e.path();
            if path.extension().is_some_and(|x| x == "3vn") {
                let bytes = std::fs::read(&path).expect("readable");
                let p = parse("m", &bytes, &MeshLimits::default());
                assert!(p.is_ok(), "{}: {p:?}", path.display());
                n += 1;
            }
        }
        assert!(n >= 8);
    }
}
