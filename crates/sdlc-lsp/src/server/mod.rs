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

mod diagnostics;
mod edits;
mod navigate;
mod tokens;

pub use diagnostics::{code_page, diagnostics};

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
}
