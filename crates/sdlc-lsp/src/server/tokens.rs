//! Semantic tokens and folding ranges.

use super::*;

impl Server {
    pub(super) fn semantic_tokens(&self, uri: &Url) -> Option<lsp::SemanticTokensResult> {
        let doc = self.doc(uri)?;
        let a = &doc.analysis;
        let bytes = doc.text.text.as_bytes();
        let mut spans: Vec<(usize, usize, u32)> = Vec::new();
        let macro_names: BTreeSet<usize> = a
            .defs
            .iter()
            .map(|d| d.name_span.start)
            .chain(a.uses.iter().map(|u| u.span.start))
            .collect();
        let word_args: BTreeSet<usize> = a
            .commands
            .iter()
            .flat_map(|c| {
                c.keyword
                    .info()
                    .args
                    .iter()
                    .zip(&c.args)
                    .filter(|(k, _)| **k == sdlc_parser::ArgKind::W)
                    .map(|(_, r)| r.start)
                    .collect::<Vec<_>>()
            })
            .collect();
        for (t, s) in &a.tokens {
            let (start, end) = (s.start as usize, s.end as usize);
            let ty = match t {
                Token::Number { .. } => NUMBER,
                Token::LBrace | Token::RBrace => OPERATOR,
                Token::Error(_) => continue,
                Token::Word if macro_names.contains(&start) => MACRO,
                Token::Word if word_args.contains(&start) => STRING,
                Token::Word => {
                    match Keyword::from_bytes_in(bytes.get(start..end).unwrap_or(&[]), a.dialect) {
                        Some(_) => KEYWORD,
                        None => continue,
                    }
                }
            };
            spans.push((start, end, ty));
        }
        // Comments: from the first `!` of a line outside a token to the line's end.
        for line in 0..doc.text.line_count() {
            let r = doc.text.line_range(line);
            if let Some(i) = bytes
                .get(r.clone())
                .and_then(|l| l.iter().position(|&b| b == b'!'))
            {
                spans.push((r.start + i, r.end, COMMENT));
            }
        }
        spans.sort_unstable();
        let mut data = Vec::with_capacity(spans.len());
        let (mut last_line, mut last_col) = (0u32, 0u32);
        let mut cursor = (0usize, Position::new(0, 0));
        for (start, end, ty) in spans {
            let p = doc.text.position_from(&mut cursor, start);
            let e = doc.text.position_from(&mut cursor, end);
            if e.line != p.line || e.character <= p.character {
                continue;
            }
            let delta_line = p.line - last_line;
            let delta_start = if delta_line == 0 {
                p.character - last_col
            } else {
                p.character
            };
            data.push(lsp::SemanticToken {
                delta_line,
                delta_start,
                length: e.character - p.character,
                token_type: ty,
                token_modifiers_bitset: 0,
            });
            last_line = p.line;
            last_col = p.character;
        }
        Some(lsp::SemanticTokensResult::Tokens(lsp::SemanticTokens {
            result_id: None,
            data,
        }))
    }

    pub(super) fn folding(&self, uri: &Url) -> Option<Vec<lsp::FoldingRange>> {
        let doc = self.doc(uri)?;
        let a = &doc.analysis;
        let mut out = Vec::new();
        let mut fold = |start: usize, end: usize| {
            let (s, e) = (doc.text.line_of(start), doc.text.line_of(end));
            if e > s {
                out.push(lsp::FoldingRange {
                    start_line: s as u32,
                    start_character: None,
                    end_line: e as u32,
                    end_character: None,
                    kind: Some(lsp::FoldingRangeKind::Region),
                    collapsed_text: None,
                });
            }
        };
        for d in &a.defs {
            fold(d.span.start, d.span.end.saturating_sub(1));
        }
        // push…pop, matched within each def body and at top level.
        let mut open: Vec<(usize, usize)> = Vec::new(); // (push start, def index or MAX)
        for c in &a.commands {
            let def = a.def_around(c.span.start).unwrap_or(usize::MAX);
            match c.keyword {
                Keyword::Push => open.push((c.span.start, def)),
                Keyword::Pop => {
                    if let Some(i) = open.iter().rposition(|&(_, d)| d == def) {
                        let (start, _) = open.remove(i);
                        fold(start, c.span.start);
                    }
                }
                _ => {}
            }
        }
        out.sort_by_key(|f| (f.start_line, f.end_line));
        Some(out)
    }
}
