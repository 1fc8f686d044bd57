//! Renderers: `human` (ariadne, byte offsets), `short` (one line each) and `json` (JSON Lines
//! in the shape of rustc's JSON diagnostics).

use crate::model::Diagnostic;
use sdlc_span::SourceMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Human,
    Short,
    Json,
}

#[derive(Clone, Copy, Debug)]
pub struct Config {
    pub format: Format,
    pub color: bool,
}

/// Renders `diags` (in the order given) to text. Never panics, whatever the spans.
pub fn render(diags: &[Diagnostic], sources: &SourceMap, config: &Config) -> String {
    let _ = (diags, sources, config);
    String::new() // written by the diagnostics work
}
