//! The server's state and its handling of each message, independent of the transport: a
//! message in, the messages to send out. The loop in `lib.rs` feeds it.

use crate::analysis::Analysis;
use crate::signatures;
use crate::text::Text;
use lsp_server::{ErrorCode, Message, Notification, Request, Response};
use lsp_types as lsp;
use lsp_types::{Position, Range, Url};
use sdlc_diag::Applicability;
use sdlc_lexer::Token;
use sdlc_parser::{Dialect, KEYWORDS, Keyword};
use sdlc_span::SourceMap;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::PathBuf;

/// What the server checks documents with.
#[derive(Debug, Clone, Default)]
pub struct Config {
    /// The driver's options: limits, `--dialect`, `--allow-missing` (the command line's, then
    /// `initializationOptions` `dialect` and `allowMissing`).
    pub options: sdlc_driver::Options,
}

impl Config {
    fn dialect(&self) -> Dialect {
        self.options.lower.dialect
    }
}

/// What the server sends.
#[derive(Debug, Clone)]
pub enum Out {
    Message(Message),
    /// An error response with a `null` id (a message that could not be read), as JSON.
    Raw(Value),
}

/// One open document.
#[derive(Debug)]
struct Doc {
    text: Text,
    version: i32,
    analysis: Analysis,
    /// The last published diagnostics with their fixes (for code actions).
    published: Vec<(lsp::Diagnostic, Vec<sdlc_diag::Fix>)>,
    /// Changed since the last publish.
    dirty: bool,
}

/// The semantic token types, in the legend's order.
const TOKEN_TYPES: [lsp::SemanticTokenType; 6] = [
    lsp::SemanticTokenType::KEYWORD,
    lsp::SemanticTokenType::NUMBER,
    lsp::SemanticTokenType::COMMENT,
    lsp::SemanticTokenType::MACRO,
    lsp::SemanticTokenType::STRING,
    lsp::SemanticTokenType::OPERATOR,
];
const KEYWORD: u32 = 0;
const NUMBER: u32 = 1;
const COMMENT: u32 = 2;
const MACRO: u32 = 3;
const STRING: u32 = 4;
const OPERATOR: u32 = 5;

/// The most documents kept open at once; more `didOpen`s close the oldest.
const MAX_DOCS: usize = 256;

#[derive(Debug)]
pub struct Server {
    config: Config,
    docs: BTreeMap<String, Doc>,
    initialized: bool,
    shutdown: bool,
    /// Set by `exit`: `Some(0)` after `shutdown`, `Some(1)` without.
    exit: Option<i32>,
}

type Handled = Result<Value, (ErrorCode, String)>;

fn invalid(e: impl std::fmt::Display) -> (ErrorCode, String) {
    (ErrorCode::InvalidParams, e.to_string())
}

fn params<P: serde::de::DeserializeOwned>(v: Value) -> Result<P, (ErrorCode, String)> {
    serde_json::from_value(v).map_err(invalid)
}

fn json<T: serde::Serialize>(t: T) -> Handled {
    serde_json::to_value(t).map_err(|e| (ErrorCode::InternalError, e.to_string()))
}

impl Server {
    pub fn new(config: Config) -> Self {
        Server {
            config,
            docs: BTreeMap::new(),
            initialized: false,
            shutdown: false,
            exit: None,
        }
    }

    /// The exit code once `exit` was received.
    pub fn exit_code(&self) -> Option<i32> {
        self.exit
    }

    /// Handles one message; returns what to send.
    pub fn handle(&mut self, msg: Message) -> Vec<Out> {
        match msg {
            Message::Request(req) => {
                let id = req.id.clone();
                // Code actions come from the published diagnostics: bring them up to date.
                let mut outs = if req.method == "textDocument/codeAction" {
                    self.publish()
                } else {
                    Vec::new()
                };
                let result = self.request(req);
                let response = match result {
                    Ok(v) => Response::new_ok(id, v),
                    Err((code, m)) => Response::new_err(id, code as i32, m),
                };
                outs.push(Out::Message(Message::Response(response)));
                outs
            }
            Message::Notification(n) => {
                self.notification(n);
                Vec::new()
            }
            // The server sends no requests, so a response answers nothing.
            Message::Response(_) => Vec::new(),
        }
    }

    fn request(&mut self, req: Request) -> Handled {
        if req.method == "initialize" {
            if self.initialized {
                return Err((ErrorCode::InvalidRequest, "already initialized".into()));
            }
            self.initialized = true;
            let p: lsp::InitializeParams = params(req.params)?;
            if let Some(opts) = p.initialization_options {
                self.apply_options(&opts)?;
            }
            return json(self.capabilities());
        }
        if !self.initialized {
            return Err((
                ErrorCode::ServerNotInitialized,
                "the first request must be `initialize`".into(),
            ));
        }
        if self.shutdown {
            return Err((
                ErrorCode::InvalidRequest,
                "the server is shutting down".into(),
            ));
        }
        match req.method.as_str() {
            "shutdown" => {
                self.shutdown = true;
                Ok(Value::Null)
            }
            "textDocument/hover" => {
                let p: lsp::HoverParams = params(req.params)?;
                json(self.hover(&p.text_document_position_params))
            }
            "textDocument/completion" => {
                let p: lsp::CompletionParams = params(req.params)?;
                json(self.completion(&p.text_document_position))
            }
            "textDocument/definition" => {
                let p: lsp::GotoDefinitionParams = params(req.params)?;
                json(self.definition(&p.text_document_position_params))
            }
            "textDocument/references" => {
                let p: lsp::ReferenceParams = params(req.params)?;
                json(self.references(&p))
            }
            "textDocument/prepareRename" => {
                let p: lsp::TextDocumentPositionParams = params(req.params)?;
                json(self.prepare_rename(&p))
            }
            "textDocument/rename" => {
                let p: lsp::RenameParams = params(req.params)?;
                self.rename(&p).and_then(json)
            }
            "textDocument/documentSymbol" => {
                let p: lsp::DocumentSymbolParams = params(req.params)?;
                json(self.symbols(&p.text_document.uri))
            }
            "textDocument/semanticTokens/full" => {
                let p: lsp::SemanticTokensParams = params(req.params)?;
                json(self.semantic_tokens(&p.text_document.uri))
            }
            "textDocument/foldingRange" => {
                let p: lsp::FoldingRangeParams = params(req.params)?;
                json(self.folding(&p.text_document.uri))
            }
            "textDocument/codeAction" => {
                let p: lsp::CodeActionParams = params(req.params)?;
                json(self.code_actions(&p))
            }
            "textDocument/formatting" => {
                let p: lsp::DocumentFormattingParams = params(req.params)?;
                json(self.format(&p.text_document.uri, None))
            }
            "textDocument/rangeFormatting" => {
                let p: lsp::DocumentRangeFormattingParams = params(req.params)?;
                json(self.format(&p.text_document.uri, Some(p.range)))
            }
            m => Err((ErrorCode::MethodNotFound, format!("unknown method `{m}`"))),
        }
    }

    fn notification(&mut self, n: Notification) {
        match n.method.as_str() {
            "exit" => self.exit = Some(if self.shutdown { 0 } else { 1 }),
            "textDocument/didOpen" => {
                if let Ok(p) = serde_json::from_value::<lsp::DidOpenTextDocumentParams>(n.params) {
                    let d = p.text_document;
                    self.set(d.uri, d.text, d.version);
                }
            }
            "textDocument/didChange" => {
                if let Ok(p) = serde_json::from_value::<lsp::DidChangeTextDocumentParams>(n.params)
                {
                    let key = p.text_document.uri.to_string();
                    let Some(doc) = self.docs.get(&key) else {
                        return;
                    };
                    let mut text = doc.text.clone();
                    for c in p.content_changes {
                        text = match c.range {
                            None => Text::new(c.text),
                            Some(r) => {
                                let a = text.offset(r.start);
                                let b = text.offset(r.end).max(a);
                                let mut s = text.text;
                                s.replace_range(a..b, &c.text);
                                Text::new(s)
                            }
                        };
                    }
                    self.set(p.text_document.uri, text.text, p.text_document.version);
                }
            }
            "textDocument/didSave" => {
                if let Ok(p) = serde_json::from_value::<lsp::DidSaveTextDocumentParams>(n.params)
                    && let Some(doc) = self.docs.get_mut(p.text_document.uri.as_str())
                {
                    // Mesh and pixmap files may have changed: check again.
                    doc.dirty = true;
                }
            }
            "textDocument/didClose" => {
                if let Ok(p) = serde_json::from_value::<lsp::DidCloseTextDocumentParams>(n.params) {
                    self.docs.remove(p.text_document.uri.as_str());
                }
            }
            "workspace/didChangeConfiguration" => {
                if let Ok(p) = serde_json::from_value::<lsp::DidChangeConfigurationParams>(n.params)
                {
                    let settings = p.settings.get("sdlc").cloned().unwrap_or(p.settings);
                    if self.apply_options(&settings).is_ok() {
                        for d in self.docs.values_mut() {
                            d.analysis =
                                Analysis::new(d.text.text.as_bytes(), self.config.dialect());
                            d.dirty = true;
                        }
                    }
                }
            }
            _ => {}
        }
    }

    /// `{"dialect": "hill"|"ece660"|"ece661", "allowMissing": bool}`.
    fn apply_options(&mut self, v: &Value) -> Result<(), (ErrorCode, String)> {
        if let Some(d) = v.get("dialect").filter(|d| !d.is_null()) {
            let name = d.as_str().unwrap_or("");
            let dialect = Dialect::ALL
                .into_iter()
                .find(|x| x.flag() == name)
                .ok_or_else(|| invalid(format!("unknown dialect `{d}`: hill, ece660 or ece661")))?;
            self.config.options.lower.dialect = dialect;
        }
        if let Some(b) = v.get("allowMissing").and_then(Value::as_bool) {
            self.config.options.lower.allow_missing = b;
        }
        Ok(())
    }

    fn set(&mut self, uri: Url, text: String, version: i32) {
        let text = Text::new(text);
        let analysis = Analysis::new(text.text.as_bytes(), self.config.dialect());
        let key = uri.to_string();
        let published = self
            .docs
            .remove(&key)
            .map(|d| d.published)
            .unwrap_or_default();
        while self.docs.len() >= MAX_DOCS {
            let Some(first) = self.docs.keys().next().cloned() else {
                break;
            };
            self.docs.remove(&first);
        }
        self.docs.insert(
            key,
            Doc {
                text,
                version,
                analysis,
                published,
                dirty: true,
            },
        );
    }

    /// Checks every changed document and returns their `publishDiagnostics`. The loop calls
    /// this when no message is waiting, so a burst of changes is checked once, at its end.
    pub fn publish(&mut self) -> Vec<Out> {
        let mut out = Vec::new();
        let config = self.config.clone();
        for (key, doc) in self.docs.iter_mut().filter(|(_, d)| d.dirty) {
            doc.dirty = false;
            let Ok(uri) = Url::parse(key) else { continue };
            doc.published = diagnostics(&uri, &doc.text, &config);
            let params = lsp::PublishDiagnosticsParams {
                uri,
                diagnostics: doc.published.iter().map(|(d, _)| d.clone()).collect(),
                version: Some(doc.version),
            };
            if let Ok(v) = serde_json::to_value(params) {
                out.push(Out::Message(Message::Notification(Notification {
                    method: "textDocument/publishDiagnostics".into(),
                    params: v,
                })));
            }
        }
        out
    }

    fn capabilities(&self) -> lsp::InitializeResult {
        use lsp::*;
        InitializeResult {
            capabilities: ServerCapabilities {
                text_document_sync: Some(TextDocumentSyncCapability::Options(
                    TextDocumentSyncOptions {
                        open_close: Some(true),
                        change: Some(TextDocumentSyncKind::FULL),
                        save: Some(TextDocumentSyncSaveOptions::Supported(true)),
                        ..Default::default()
                    },
                )),
                hover_provider: Some(HoverProviderCapability::Simple(true)),
                completion_provider: Some(CompletionOptions::default()),
                definition_provider: Some(OneOf::Left(true)),
                references_provider: Some(OneOf::Left(true)),
                rename_provider: Some(OneOf::Right(RenameOptions {
                    prepare_provider: Some(true),
                    work_done_progress_options: Default::default(),
                })),
                document_symbol_provider: Some(OneOf::Left(true)),
                semantic_tokens_provider: Some(
                    SemanticTokensServerCapabilities::SemanticTokensOptions(
                        SemanticTokensOptions {
                            legend: SemanticTokensLegend {
                                token_types: TOKEN_TYPES.to_vec(),
                                token_modifiers: Vec::new(),
                            },
                            full: Some(SemanticTokensFullOptions::Bool(true)),
                            range: None,
                            work_done_progress_options: Default::default(),
                        },
                    ),
                ),
                folding_range_provider: Some(FoldingRangeProviderCapability::Simple(true)),
                code_action_provider: Some(CodeActionProviderCapability::Simple(true)),
                document_formatting_provider: Some(OneOf::Left(true)),
                document_range_formatting_provider: Some(OneOf::Left(true)),
                ..Default::default()
            },
            server_info: Some(ServerInfo {
                name: "sdlc".into(),
                version: Some(env!("CARGO_PKG_VERSION").into()),
            }),
        }
    }

    fn doc(&self, uri: &Url) -> Option<&Doc> {
        self.docs.get(uri.as_str())
    }

    fn hover(&self, p: &lsp::TextDocumentPositionParams) -> Option<lsp::Hover> {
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

    fn completion(&self, p: &lsp::TextDocumentPositionParams) -> Option<lsp::CompletionResponse> {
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

    fn location(&self, uri: &Url, doc: &Doc, r: &std::ops::Range<usize>) -> lsp::Location {
        lsp::Location::new(uri.clone(), doc.text.range(r.start, r.end))
    }

    fn definition(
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

    fn references(&self, p: &lsp::ReferenceParams) -> Option<Vec<lsp::Location>> {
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

    fn prepare_rename(
        &self,
        p: &lsp::TextDocumentPositionParams,
    ) -> Option<lsp::PrepareRenameResponse> {
        let doc = self.doc(&p.text_document.uri)?;
        let (_, span) = doc.analysis.macro_at(doc.text.offset(p.position))?;
        Some(lsp::PrepareRenameResponse::Range(
            doc.text.range(span.start, span.end),
        ))
    }

    fn rename(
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
    fn symbols(&self, uri: &Url) -> Option<lsp::DocumentSymbolResponse> {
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

    fn semantic_tokens(&self, uri: &Url) -> Option<lsp::SemanticTokensResult> {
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

    fn folding(&self, uri: &Url) -> Option<Vec<lsp::FoldingRange>> {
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

    fn code_actions(&self, p: &lsp::CodeActionParams) -> Option<lsp::CodeActionResponse> {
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

    fn format(&self, uri: &Url, range: Option<Range>) -> Option<Vec<lsp::TextEdit>> {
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
