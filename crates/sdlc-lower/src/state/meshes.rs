//! `mesh FILE`: each `.3vn` file read once (regular files only, capped at the size limit),
//! parsed, and inlined; an unreadable or malformed file leaves an empty mesh. A missing file
//! of one of Hill's polyhedra is the built-in shape (SDL3011); any other missing file, under
//! `--allow-missing`, leaves its objects out (SDL3012).

use super::Lowerer;
use crate::mesh3vn::{self, MeshError};
use sdlc_diag::{Diagnostic, registry};
use sdlc_expand::{FrameId, Frames};
use sdlc_ir::{Idx, Mesh, Shape};
use sdlc_parser::Keyword;
use sdlc_span::Span;
use std::path::Path;

/// What a mesh file gives the objects that name it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum MeshUse {
    /// The mesh (empty when the file was unreadable: that was an error).
    Mesh(Idx<Mesh>),
    /// The file is missing and is one of Hill's polyhedra: the built-in shape.
    Builtin(Shape),
    /// The file is missing and `--allow-missing` was given: the objects are left out.
    Missing,
}

impl Lowerer<'_> {
    pub(super) fn mesh(
        &mut self,
        word: &str,
        kw_span: Span,
        arg_span: Span,
        frame: Option<FrameId>,
        frames: &Frames<'_>,
    ) -> MeshUse {
        let path = self.base_dir.join(word);
        if let Some(&used) = self.meshes.get(&path) {
            return used;
        }
        let meta = std::fs::metadata(&path);
        if matches!(&meta, Err(e) if e.kind() == std::io::ErrorKind::NotFound) {
            let builtin = builtin_for_file(word)
                .and_then(Keyword::from_name)
                .and_then(crate::shapes::builtin);
            let used = if let (Some(shape), Some(kw)) = (builtin, builtin_for_file(word)) {
                let d = self
                    .file_diagnostic(
                        registry::BUILTIN_FOR_MISSING_MESH,
                        arg_span,
                        format!("mesh file `{word}` is missing: the built-in `{kw}` is used"),
                        "no such file",
                    )
                    .with_help(format!("write `{kw}` to say so"))
                    .with_fix(
                        format!("use the built-in `{kw}`"),
                        kw_span.to(arg_span),
                        kw,
                        sdlc_diag::Applicability::MachineApplicable,
                    );
                self.report(d, frame, frames);
                Some(MeshUse::Builtin(shape))
            } else if self.opts.allow_missing {
                let d = self.file_diagnostic(registry::MISSING_FILE_ALLOWED, arg_span, format!("mesh file `{word}` is missing: its objects are left out"), "no such file")
                .with_note(
                    "as the operand of a boolean the object stays, as an empty mesh, so the \
                     boolean keeps its operands",
                )
                .with_note(
                    "`--allow-missing` makes this a warning; without it, it is an error (SDL2007)",
                );
                self.report(d, frame, frames);
                Some(MeshUse::Missing)
            } else {
                None
            };
            if let Some(used) = used {
                self.meshes.insert(path, used);
                return used;
            }
        }
        let idx = Idx::next(&self.scene.meshes);
        let empty = Mesh {
            path: word.to_string(),
            vertices: Vec::new(),
            normals: Vec::new(),
            faces: Vec::new(),
        };
        let limits = self.opts.mesh;
        let bytes = match meta {
            Ok(m) if m.is_dir() => Err("it is a directory".to_string()),
            // Devices and pipes can be endless or block: only regular files are read.
            Ok(m) if !m.is_file() => Err("it is not a regular file".to_string()),
            Ok(m) if m.len() > limits.max_bytes => {
                let d = Diagnostic::new(
                    registry::MESH_TOO_LARGE,
                    arg_span,
                    format!(
                        "mesh file `{word}` is too large: {} bytes, the limit is {}",
                        m.len(),
                        limits.max_bytes
                    ),
                )
                .with_primary_label("not read");
                self.report(d, frame, frames);
                self.scene.meshes.push(empty);
                self.meshes.insert(path, MeshUse::Mesh(idx));
                return MeshUse::Mesh(idx);
            }
            Ok(_) => read_capped(&path, limits.max_bytes),
            Err(e) => Err(io_reason(&e)),
        };
        let mesh = match bytes {
            Err(why) => {
                let d = self
                    .file_diagnostic(
                        registry::MESH_FILE_UNREADABLE,
                        kw_span,
                        format!("cannot read mesh file `{word}`: {why}"),
                        "this object has no geometry",
                    )
                    .with_label(arg_span, "this file");
                let d = match builtin_for_file(word) {
                    Some(kw) => d
                        .with_help(format!(
                            "`{word}` is one of Hill's polyhedron files; sdlc builds that shape \
                             in: write `{kw}` instead of `mesh {word}`"
                        ))
                        .with_fix(
                            format!("use the built-in `{kw}`"),
                            kw_span.to(arg_span),
                            kw,
                            sdlc_diag::Applicability::MaybeIncorrect,
                        ),
                    None => d,
                };
                let d = if matches!(why.as_str(), "no such file") {
                    d.with_help(
                        "`--allow-missing` leaves objects with missing files out, with a warning",
                    )
                } else {
                    d
                };
                self.report(d, frame, frames);
                empty
            }
            Ok(bytes) => match mesh3vn::parse(word, &bytes, &limits) {
                Ok(parsed) => {
                    if let Some(&first) = parsed.degenerate.first() {
                        let mut d = Diagnostic::new(
                            registry::DEGENERATE_FACE,
                            arg_span,
                            format!("face {first} of mesh `{word}` has no area"),
                        )
                        .with_primary_label("in this mesh")
                        .with_note("faces with no area are invisible and have no normal");
                        let more = parsed.degenerate.len() - 1;
                        if more > 0 {
                            d = d.with_note(format!("{more} more faces of this mesh have no area"));
                        }
                        self.report(d, frame, frames);
                    }
                    parsed.mesh
                }
                Err(MeshError::Format { message, face }) => {
                    let mut d = Diagnostic::new(
                        registry::MESH_FORMAT,
                        arg_span,
                        format!("malformed mesh file `{word}`: {message}"),
                    )
                    .with_primary_label("in this file")
                    .with_note("a .3vn file holds `numVerts numNorms numFaces`, the vertices, the normals, then per face `n`, n vertex indices and n normal indices (0-based)");
                    if let Some(f) = face {
                        d = d.with_note(format!("the problem is in face {f} (0-based)"));
                    }
                    self.report(d, frame, frames);
                    empty
                }
                Err(MeshError::TooLarge { message }) => {
                    let d = Diagnostic::new(
                        registry::MESH_TOO_LARGE,
                        arg_span,
                        format!("mesh file `{word}` is too large: {message}"),
                    )
                    .with_primary_label("not read");
                    self.report(d, frame, frames);
                    empty
                }
            },
        };
        self.scene.meshes.push(mesh);
        self.meshes.insert(path, MeshUse::Mesh(idx));
        MeshUse::Mesh(idx)
    }
}

/// Reads a file, refusing to hold more than `max` bytes (a file may grow after its size was
/// checked); a file that is too large reads as an error.
pub(super) fn read_capped(path: &Path, max: u64) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| io_reason(&e))?;
    let mut bytes = Vec::new();
    file.take(max.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| io_reason(&e))?;
    if bytes.len() as u64 > max {
        return Err(format!(
            "it grew past the limit of {max} bytes while being read"
        ));
    }
    Ok(bytes)
}

impl Lowerer<'_> {
    /// A diagnostic about the file named at `span`, with the note every such diagnostic
    /// carries: where relative paths are resolved.
    pub(super) fn file_diagnostic(
        &self,
        code: sdlc_diag::Code,
        span: Span,
        message: String,
        label: &str,
    ) -> Diagnostic {
        Diagnostic::new(code, span, message)
            .with_primary_label(label)
            .with_note(format!(
                "paths are relative to the scene file's directory, here `{}`",
                self.base_dir.display()
            ))
    }
}

/// Why a path that `metadata` found (or failed on) is no file to read: a directory, something
/// that is not a regular file, or the I/O error's reason.
pub(super) fn unreadable_reason(res: std::io::Result<std::fs::Metadata>) -> String {
    match res {
        Ok(m) if m.is_dir() => "it is a directory".to_string(),
        Ok(_) => "it is not a regular file".to_string(),
        Err(e) => io_reason(&e),
    }
}

pub(super) fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => e.to_string(),
    }
}

/// The built-in shape whose `.3vn` file Hill's code read (`bucky.3vn` for `buckyball`), if
/// `word` names one of those files (any directory, any case).
fn builtin_for_file(word: &str) -> Option<&'static str> {
    let name = word
        .rsplit(['/', '\\'])
        .next()
        .unwrap_or(word)
        .to_ascii_lowercase();
    let stem = name.strip_suffix(".3vn")?;
    Some(match stem {
        "tetra" | "tetrahedron" => "tetrahedron",
        "octa" | "octahedron" => "octahedron",
        "dodeca" | "dodecahedron" => "dodecahedron",
        "icosa" | "icosahedron" => "icosahedron",
        "bucky" | "buckyball" => "buckyball",
        "diamond" => "diamond",
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn hills_polyhedron_files_map_to_builtins() {
        assert_eq!(super::builtin_for_file("bucky.3vn"), Some("buckyball"));
        assert_eq!(
            super::builtin_for_file("meshes/Dodeca.3vn"),
            Some("dodecahedron")
        );
        assert_eq!(super::builtin_for_file("pawn.3vn"), None);
        assert_eq!(super::builtin_for_file("icosa"), None);
    }
}
