//! Hover, completion and navigation: definitions, references, renames, document symbols.

use super::*;

impl Server {
    pub(super) fn hover(&self, p: &lsp::TextDocumentPositionParams) -> Option<lsp::Hover> {
        let doc = self.doc(&p.text_document.uri)?;
        let a = &doc.analysis;
        let at = doc.text.offset(p.position);
        let (tok, span) = a.token_at(at)?;
        let text = doc.text.text.get(span.clone()).unwrap_or("");
        let value = if let Some(u) = a.uses.iter().find(|u| u.span == span) {
            macro_summary(a, &u.name)
        } else if let Some(d) = a.defs.iter().find(|d| d.name_span == span) {
            macro_summary(a, &d.name)
        } else if let Some(k) = Keyword::from_bytes_in(text.as_bytes(), a.dialect).filter(|_| {
            a.command_at(at).is_some_and(|(_, arg)| arg.is_none()) || matches!(tok, Token::Word)
        }) {
            keyword_doc(k)
        } else if let Some((c, Some(i))) = a.command_at(at) {
            let info = c.keyword.info();
            let names = signatures::arg_names(c.keyword);
            let name = match names.get(i) {
                Some(n) => n.to_string(),
                None => names.last().map_or("argument".into(), |n| n.to_string()),
            };
            format!(
                "argument {} of `{}`: **{name}**\n\n`{}`\n\n{}",
                i + 1,
                info.name,
                signatures::signature(info),
                info.doc
            )
        } else {
            return None;
        };
        Some(lsp::Hover {
            contents: lsp::HoverContents::Markup(lsp::MarkupContent {
                kind: lsp::MarkupKind::Markdown,
                value,
            }),
            range: Some(doc.text.range(span.start, span.end)),
        })
    }

    pub(super) fn completion(
        &self,
        p: &lsp::TextDocumentPositionParams,
    ) -> Option<lsp::CompletionResponse> {
        let doc = self.doc(&p.text_document.uri)?;
        let a = &doc.analysis;
        let at = doc.text.offset(p.position);
        let bytes = doc.text.text.as_bytes();
        // Inside a comment: nothing.
        let line = doc.text.line_range(doc.text.line_of(at));
        if bytes
            .get(line.start..at.min(line.end).max(line.start))
            .is_some_and(|b| b.contains(&b'!'))
        {
            return Some(lsp::CompletionResponse::Array(Vec::new()));
        }
        // The tokens before the cursor (the one being typed excluded).
        let before: Vec<&(Token, std::ops::Range<u32>)> = a
            .tokens
            .iter()
            .take_while(|(_, s)| (s.end as usize) < at)
            .collect();
        let word = |t: &(Token, std::ops::Range<u32>)| {
            bytes
                .get(t.1.start as usize..t.1.end as usize)
                .unwrap_or(&[])
        };
        if let Some(last) = before.last() {
            let w = word(last);
            if w == b"use" {
                let names: BTreeSet<&str> = a.defs.iter().map(|d| d.name.as_str()).collect();
                return Some(lsp::CompletionResponse::Array(
                    names
                        .into_iter()
                        .map(|n| lsp::CompletionItem {
                            label: n.to_string(),
                            kind: Some(lsp::CompletionItemKind::FUNCTION),
                            detail: Some(format!("macro `{n}`")),
                            ..Default::default()
                        })
                        .collect(),
                ));
            }
            if w == b"def" {
                return Some(lsp::CompletionResponse::Array(Vec::new()));
            }
        }
        // Inside a statement's arguments: nothing. Look back for the last keyword.
        for (back, t) in before.iter().rev().enumerate().take(12) {
            if let Some(k) = Keyword::from_bytes_in(word(t), a.dialect) {
                let args = k.info().args.len();
                let counted = k.info().args == [sdlc_parser::ArgKind::CountedF];
                if back < args && !counted {
                    return Some(lsp::CompletionResponse::Array(Vec::new()));
                }
                break;
            }
        }
        let items = KEYWORDS
            .iter()
            .filter(|k| k.in_dialect(a.dialect))
            .map(|k| lsp::CompletionItem {
                label: k.name.to_string(),
                kind: Some(lsp::CompletionItemKind::KEYWORD),
                detail: Some(signatures::signature(k)),
                documentation: Some(lsp::Documentation::String(k.doc.to_string())),
                insert_text: Some(signatures::snippet(k)),
                insert_text_format: Some(lsp::InsertTextFormat::SNIPPET),
                ..Default::default()
            })
            .collect();
        Some(lsp::CompletionResponse::Array(items))
    }

    pub(super) fn location(
        &self,
        uri: &Url,
        doc: &Doc,
        r: &std::ops::Range<usize>,
    ) -> lsp::Location {
        lsp::Location::new(uri.clone(), doc.text.range(r.start, r.end))
    }

    pub(super) fn definition(
        &self,
        p: &lsp::TextDocumentPositionParams,
    ) -> Option<lsp::GotoDefinitionResponse> {
        let uri = &p.text_document.uri;
        let doc = self.doc(uri)?;
        let (name, _) = doc.analysis.macro_at(doc.text.offset(p.position))?;
        let locs: Vec<_> = doc
            .analysis
            .defs
            .iter()
            .filter(|d| d.name == name)
            .map(|d| self.location(uri, doc, &d.name_span))
            .collect();
        (!locs.is_empty()).then_some(lsp::GotoDefinitionResponse::Array(locs))
    }

    pub(super) fn references(&self, p: &lsp::ReferenceParams) -> Option<Vec<lsp::Location>> {
        let uri = &p.text_document_position.text_document.uri;
        let doc = self.doc(uri)?;
        let (name, _) = doc
            .analysis
            .macro_at(doc.text.offset(p.text_document_position.position))?;
        Some(
            doc.analysis
                .occurrences(&name, p.context.include_declaration)
                .iter()
                .map(|r| self.location(uri, doc, r))
                .collect(),
        )
    }

    pub(super) fn prepare_rename(
        &self,
        p: &lsp::TextDocumentPositionParams,
    ) -> Option<lsp::PrepareRenameResponse> {
        let doc = self.doc(&p.text_document.uri)?;
        let (_, span) = doc.analysis.macro_at(doc.text.offset(p.position))?;
        Some(lsp::PrepareRenameResponse::Range(
            doc.text.range(span.start, span.end),
        ))
    }

    pub(super) fn rename(
        &self,
        p: &lsp::RenameParams,
    ) -> Result<Option<lsp::WorkspaceEdit>, (ErrorCode, String)> {
        let uri = &p.text_document_position.text_document.uri;
        let Some(doc) = self.doc(uri) else {
            return Ok(None);
        };
        let a = &doc.analysis;
        let Some((name, _)) = a.macro_at(doc.text.offset(p.text_document_position.position)) else {
            return Ok(None);
        };
        let new = p.new_name.as_str();
        let refuse = |m: String| Err((ErrorCode::InvalidParams, m));
        if new.is_empty()
            || !new.is_ascii()
            || new
                .bytes()
                .any(|b| b.is_ascii_whitespace() || b"{}!".contains(&b) || b.is_ascii_control())
        {
            return refuse(format!(
                "`{new}` is not a macro name: one word of ASCII, without braces or `!`"
            ));
        }
        if Keyword::from_bytes_in(new.as_bytes(), a.dialect).is_some() {
            return refuse(format!("`{new}` is a keyword"));
        }
        if sdlc_lexer::number(new.as_bytes()).is_some() {
            return refuse(format!("`{new}` is a number"));
        }
        if new != name && a.defs.iter().any(|d| d.name == new) {
            return refuse(format!("a macro `{new}` already exists"));
        }
        let edits: Vec<lsp::TextEdit> = a
            .occurrences(&name, true)
            .iter()
            .map(|r| lsp::TextEdit::new(doc.text.range(r.start, r.end), new.to_string()))
            .collect();
        let mut changes = HashMap::new();
        changes.insert(uri.clone(), edits);
        Ok(Some(lsp::WorkspaceEdit {
            changes: Some(changes),
            ..Default::default()
        }))
    }

    #[allow(deprecated)] // DocumentSymbol::deprecated must be written out
    pub(super) fn symbols(&self, uri: &Url) -> Option<lsp::DocumentSymbolResponse> {
        let doc = self.doc(uri)?;
        let a = &doc.analysis;
        let mut out = Vec::new();
        let in_def = |at: usize| a.def_around(at).is_some();
        for d in &a.defs {
            out.push((
                d.span.start,
                lsp::DocumentSymbol {
                    name: d.name.clone(),
                    detail: Some("macro".into()),
                    kind: lsp::SymbolKind::FUNCTION,
                    tags: None,
                    deprecated: None,
                    range: doc.text.range(d.span.start, d.span.end),
                    selection_range: doc.text.range(d.name_span.start, d.name_span.end),
                    children: None,
                },
            ));
        }
        for c in a.commands.iter().filter(|c| !in_def(c.span.start)) {
            let kind = if c.keyword == Keyword::Light {
                lsp::SymbolKind::CONSTANT
            } else if c.keyword.is_object() {
                lsp::SymbolKind::OBJECT
            } else {
                continue;
            };
            let line = doc.text.line_of(c.span.start) + 1;
            out.push((
                c.span.start,
                lsp::DocumentSymbol {
                    name: format!("{} (line {line})", c.keyword.name()),
                    detail: None,
                    kind,
                    tags: None,
                    deprecated: None,
                    range: doc.text.range(c.span.start, c.span.end),
                    selection_range: doc.text.range(c.keyword_span.start, c.keyword_span.end),
                    children: None,
                },
            ));
        }
        out.sort_by_key(|(at, _)| *at);
        Some(lsp::DocumentSymbolResponse::Nested(
            out.into_iter().map(|(_, s)| s).collect(),
        ))
    }
}

/// The hover text of a keyword: its signature, its arguments and its docs.
fn keyword_doc(k: Keyword) -> String {
    let info = k.info();
    let mut s = format!(
        "```sdl\n{}\n```\n\n{}",
        signatures::signature(info),
        info.doc
    );
    let names = signatures::arg_names(k);
    if !info.args.is_empty() {
        s.push_str("\n\n");
        for (i, kind) in info.args.iter().enumerate() {
            let n = names.get(i).copied().unwrap_or("arg");
            s.push_str(&format!("- `{n}`: {}\n", signatures::kind_word(*kind)));
        }
    }
    if let Some(d) = info.dialect {
        s.push_str(&format!(
            "\n\n{} extension: only under `--dialect {}`",
            d.title(),
            d.flag()
        ));
    }
    s
}

/// The hover text of a macro: where it is defined and what its body holds.
fn macro_summary(a: &Analysis, name: &str) -> String {
    let Some(d) = a.defs.iter().rev().find(|d| d.name == name) else {
        return format!("macro `{name}`: not defined in this file");
    };
    let mut words: Vec<&str> = d.body.iter().take(12).map(|k| k.name()).collect();
    if d.body.len() > 12 {
        words.push("…");
    }
    let objects = d.body.iter().filter(|k| k.is_object()).count();
    let mut s = format!(
        "macro `{name}`: {} statements, {} objects\n\n```sdl\n{}\n```",
        d.body.len(),
        objects,
        words.join(" ")
    );
    if !d.body_uses.is_empty() {
        s.push_str(&format!("\n\nuses: {}", d.body_uses.join(", ")));
    }
    s
}
