//! In-process tests of the server over `lsp_server::Connection::memory()` (as ruff's server
//! tests run): a client thread sends messages and the answers are snapshots.

use lsp_server::{Connection, Message, Notification, Request, RequestId};
use serde_json::{Value, json};

struct Client {
    conn: Connection,
    server: std::thread::JoinHandle<i32>,
    next: i32,
}

impl Client {
    fn start(config: sdlc_lsp::Config) -> Client {
        let (server, client) = Connection::memory();
        let server = std::thread::spawn(move || sdlc_lsp::run_connection(config, server));
        let mut c = Client {
            conn: client,
            server,
            next: 0,
        };
        c.request("initialize", json!({"capabilities": {}}));
        c.notify("initialized", json!({}));
        c
    }

    fn notify(&self, method: &str, params: Value) {
        let n = Notification {
            method: method.into(),
            params,
        };
        self.conn
            .sender
            .send(Message::Notification(n))
            .expect("send");
    }

    /// Sends a request and returns its result (or error), skipping notifications.
    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next += 1;
        let id = RequestId::from(self.next);
        let r = Request {
            id: id.clone(),
            method: method.into(),
            params,
        };
        self.conn.sender.send(Message::Request(r)).expect("send");
        loop {
            match self.conn.receiver.recv().expect("answer") {
                Message::Response(resp) if resp.id == id => {
                    return match resp.error {
                        Some(e) => json!({"error": e.message, "code": e.code}),
                        None => resp.result.unwrap_or(Value::Null),
                    };
                }
                _ => {}
            }
        }
    }

    /// The next `publishDiagnostics`.
    fn diagnostics(&self) -> Value {
        loop {
            if let Message::Notification(n) = self.conn.receiver.recv().expect("diagnostics")
                && n.method == "textDocument/publishDiagnostics"
            {
                return n.params;
            }
        }
    }

    fn stop(mut self) -> i32 {
        self.request("shutdown", Value::Null);
        self.notify("exit", Value::Null);
        self.server.join().expect("server thread")
    }
}

const URI: &str = "file:///nonexistent/dir/scene.sdl";

fn open(c: &Client, text: &str) {
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": URI, "languageId": "sdl", "version": 1, "text": text}}),
    );
}

fn at(line: u32, character: u32) -> Value {
    json!({"textDocument": {"uri": URI}, "position": {"line": line, "character": character}})
}

#[test]
fn utf16_ranges_for_non_ascii_text() {
    let c = Client::start(sdlc_lsp::Config::default());
    // "𝄞" is two UTF-16 units; "é" one; both 2+ bytes.
    open(&c, "! 𝄞 é\nsphere ! 𝄞\ncube 𝄞x\n");
    let d = c.diagnostics();
    insta::assert_json_snapshot!(d);
    assert_eq!(c.stop(), 0);
}

#[test]
fn the_dialect_comes_from_the_config_or_the_initialization_options() {
    let mut config = sdlc_lsp::Config::default();
    config.options.lower.dialect = sdlc_parser::Dialect::Ece661;
    let mut c = Client::start(config);
    open(&c, "taperedTube 0.5 0.1\nlight 1 1 1 1 1 1\n");
    let d = c.diagnostics();
    assert_eq!(d["diagnostics"], json!([]), "{d}");
    let hover = c.request("textDocument/hover", at(0, 3));
    insta::assert_json_snapshot!(hover);
    assert_eq!(c.stop(), 0);

    // Without the dialect the keyword is an error whose help names it.
    let c = Client::start(sdlc_lsp::Config::default());
    open(&c, "taperedTube 0.5 0.1\n");
    let d = c.diagnostics();
    assert_eq!(d["diagnostics"][0]["code"], "SDL0004", "{d}");
    c.stop();
}

#[test]
fn a_burst_of_changes_is_checked_once_at_its_end() {
    let c = Client::start(sdlc_lsp::Config::default());
    open(&c, "sphere\n");
    let first = c.diagnostics();
    assert_eq!(first["version"], 1);
    // Queue many changes before the server can answer; the last one must be what is reported.
    for v in 2..50 {
        c.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": URI, "version": v}, "contentChanges": [{"text": format!("spher{v}\n")}]}),
        );
    }
    let mut last = c.diagnostics();
    while last["version"] != 49 {
        last = c.diagnostics();
    }
    assert_eq!(
        last["diagnostics"][0]["message"], "unknown keyword `spher49`",
        "{last}"
    );
    c.stop();
}

#[test]
fn exit_without_shutdown_is_status_1() {
    let c = Client::start(sdlc_lsp::Config::default());
    c.notify("exit", Value::Null);
    assert_eq!(c.server.join().expect("server"), 1);
}

#[test]
fn completion_offers_snippets_at_a_statement_start_only() {
    let mut c = Client::start(sdlc_lsp::Config::default());
    open(&c, "rotate 45 \nsph\n! a comment \n");
    let inside_args = c.request("textDocument/completion", at(0, 10));
    assert_eq!(inside_args, json!([]));
    let start = c.request("textDocument/completion", at(1, 3));
    let rotate = start
        .as_array()
        .and_then(|items| items.iter().find(|i| i["label"] == "rotate"))
        .cloned()
        .unwrap_or_default();
    insta::assert_json_snapshot!(rotate);
    let comment = c.request("textDocument/completion", at(2, 5));
    assert_eq!(comment, json!([]));
    c.stop();
}
