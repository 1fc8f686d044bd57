//! Code actions (the published diagnostics' fixes) and formatting.

use super::*;

impl Server {
    pub(super) fn code_actions(
        &self,
        p: &lsp::CodeActionParams,
    ) -> Option<lsp::CodeActionResponse> {
        let uri = &p.text_document.uri;
        let doc = self.doc(uri)?;
        let overlaps = |r: &Range| !(r.end < p.range.start || p.range.end < r.start);
        let mut out = Vec::new();
        let mut seen = BTreeSet::new();
        for (d, fixes) in &doc.published {
            if !overlaps(&d.range) {
                continue;
            }
            for f in fixes {
                let key = (f.span.start, f.span.end, f.replacement.clone());
                if !seen.insert(key) {
                    continue;
                }
                let (a, b) = (f.span.start as usize, f.span.end as usize);
                if b > doc.text.len() || a > b {
                    continue;
                }
                let edit = lsp::TextEdit::new(doc.text.range(a, b), f.replacement.clone());
                let mut changes = HashMap::new();
                changes.insert(uri.clone(), vec![edit]);
                let title = if f.message.is_empty() {
                    format!("replace with `{}`", f.replacement.trim())
                } else {
                    f.message.clone()
                };
                out.push(lsp::CodeActionOrCommand::CodeAction(lsp::CodeAction {
                    title,
                    kind: Some(lsp::CodeActionKind::QUICKFIX),
                    diagnostics: Some(vec![d.clone()]),
                    edit: Some(lsp::WorkspaceEdit {
                        changes: Some(changes),
                        ..Default::default()
                    }),
                    is_preferred: Some(f.applicability == Applicability::MachineApplicable),
                    ..Default::default()
                }));
            }
        }
        Some(out)
    }

    pub(super) fn format(&self, uri: &Url, range: Option<Range>) -> Option<Vec<lsp::TextEdit>> {
        let doc = self.doc(uri)?;
        let lines = sdlc_fmt::format_lines(doc.text.text.as_bytes(), self.config.dialect()).ok()?;
        // The formatter's lines are `\n`-separated; the LSP's may also end in a lone `\r`,
        // which the formatter keeps inside a line: fall back to the whole document then.
        let nl_lines = doc.text.text.split('\n').count();
        let whole = || {
            let new = String::from_utf8(lines.text()).ok()?;
            (new != doc.text.text)
                .then(|| vec![lsp::TextEdit::new(doc.text.range(0, doc.text.len()), new)])
        };
        let Some(r) = range else {
            return Some(whole().unwrap_or_default());
        };
        if nl_lines != doc.text.line_count() {
            return Some(whole().unwrap_or_default());
        }
        let first = (r.start.line as usize).min(lines.lines.len());
        let mut last = (r.end.line as usize + 1).min(lines.lines.len());
        if r.end.character == 0 && r.end.line > r.start.line {
            last = last.saturating_sub(1).max(first);
        }
        let new = String::from_utf8(lines.text_of(first..last)).ok()?;
        let start = doc.text.line_range(first).start;
        let end = if last < doc.text.line_count() {
            doc.text.line_range(last).start
        } else {
            doc.text.len()
        };
        let old = doc.text.text.get(start..end).unwrap_or("");
        // The last line of the file may lack its line ending; keep it that way.
        let new = if end == doc.text.len()
            && !old.ends_with('\n')
            && new.ends_with('\n')
            && last == lines.lines.len()
            && !doc.text.text.ends_with('\n')
        {
            new.trim_end_matches(['\r', '\n']).to_string()
        } else {
            new
        };
        if new == old {
            return Some(Vec::new());
        }
        Some(vec![lsp::TextEdit::new(doc.text.range(start, end), new)])
    }
}
