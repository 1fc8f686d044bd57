//! Lowering of expanded SDL statements to the scene IR (being written by the lowering work;
//! this file fixes the entry point the CLI codes against).

use sdlc_diag::Diagnostic;
use sdlc_span::{FileId, SourceMap};
use std::path::Path;

/// Runs parse → expand → lower on `file` of `sources`. Mesh and pixmap paths are resolved
/// against `base_dir`. Always returns a scene (possibly partial) and every diagnostic.
pub fn compile(
    sources: &SourceMap,
    file: FileId,
    base_dir: &Path,
) -> (sdlc_ir::Scene, Vec<Diagnostic>) {
    let _ = base_dir;
    let Some(src) = sources.get(file) else {
        return (sdlc_ir::Scene::empty(), Vec::new());
    };
    // Until expansion and lowering land, only the parser's diagnostics are reported.
    let (_ast, diags) = sdlc_parser::parse(file, src.bytes());
    (sdlc_ir::Scene::empty(), diags)
}
