//! The diagnostics of a document as LSP diagnostics, and the code pages they link to.

use super::*;

/// The document's diagnostics as `sdlc check` reports them (same codes, severities, messages
/// and primary spans, in the same order), converted to LSP diagnostics, with their fixes.
pub fn diagnostics(
    uri: &Url,
    text: &Text,
    config: &Config,
) -> Vec<(lsp::Diagnostic, Vec<sdlc_diag::Fix>)> {
    let path = uri.to_file_path().ok();
    let name = path
        .as_ref()
        .map_or_else(|| uri.to_string(), |p| p.display().to_string());
    let base_dir = path
        .as_ref()
        .and_then(|p| p.parent())
        .map_or_else(|| PathBuf::from("."), PathBuf::from);
    let ext = |x: &str| {
        path.as_ref()
            .and_then(|p| p.extension())
            .is_some_and(|e| e.eq_ignore_ascii_case(x))
    };
    let json_name = ext("json");
    let sdl_name = ext("sdl") || ext("dat");
    let bytes = text.text.as_bytes().to_vec();
    let max = config.options.max_input_mib.saturating_mul(1 << 20);
    let too_large = max > 0 && bytes.len() as u64 > max;
    let input = sdlc_driver::Input {
        name,
        bytes: if too_large { Vec::new() } else { bytes },
        base_dir,
        json_name,
        sdl_name,
        too_large,
    };
    let mut sources = SourceMap::new();
    let compiled = sdlc_driver::check(&mut sources, input, &config.options);
    let file = compiled.file;
    let mut diags = compiled.diags;
    sdlc_diag::sort(&mut diags);
    let range = |s: sdlc_span::Span| text.range(s.start as usize, s.end as usize);
    diags
        .into_iter()
        .map(|d| {
            let primary = d.primary_span();
            let mut related = Vec::new();
            for l in d
                .labels
                .iter()
                .filter(|l| !l.primary && l.span.file == file)
            {
                related.push(lsp::DiagnosticRelatedInformation {
                    location: lsp::Location::new(uri.clone(), range(l.span)),
                    message: if l.message.is_empty() {
                        "here".into()
                    } else {
                        l.message.clone()
                    },
                });
            }
            for step in &d.expansion {
                if step.use_span.file == file {
                    related.push(lsp::DiagnosticRelatedInformation {
                        location: lsp::Location::new(uri.clone(), range(step.use_span)),
                        message: format!("in this expansion of macro `{}`", step.name),
                    });
                }
            }
            // The message is exactly `sdlc check`'s; notes and help are in `sdlc explain`.
            let message = d.message.clone();
            let lsp_diag = lsp::Diagnostic {
                range: if primary.file == file {
                    range(primary)
                } else {
                    Range::new(Position::new(0, 0), Position::new(0, 0))
                },
                severity: Some(match d.severity {
                    sdlc_diag::Severity::Error => lsp::DiagnosticSeverity::ERROR,
                    sdlc_diag::Severity::Warning => lsp::DiagnosticSeverity::WARNING,
                }),
                code: Some(lsp::NumberOrString::String(d.code.as_str().to_string())),
                code_description: Url::parse(&code_page(d.code.as_str()))
                    .ok()
                    .map(|href| lsp::CodeDescription { href }),
                source: Some("sdlc".into()),
                message,
                related_information: (!related.is_empty()).then_some(related),
                tags: None,
                data: None,
            };
            let fixes = d
                .fixes
                .into_iter()
                .filter(|f| f.span.file == file)
                .collect();
            (lsp_diag, fixes)
        })
        .collect()
}

/// The page of a diagnostic code (`sdlc explain CODE` prints the same text).
pub fn code_page(code: &str) -> String {
    format!("https://example.invalid/sdlc/blob/main/crates/sdlc-diag/codes/{code}.md")
}
