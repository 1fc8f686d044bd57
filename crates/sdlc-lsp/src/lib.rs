//! `sdlc lsp`: the SDL language server (docs/editors.md).
//!
//! Built as rust-analyzer's and ruff's servers are: `lsp-server` messages and `lsp-types`
//! types, one synchronous loop handling messages in arrival order, no async runtime. The
//! state and every request's handling are in [`server::Server`], independent of the transport;
//! [`run_stdio`] reads framed messages from stdin on a thread of its own and writes answers to
//! stdout; [`run_connection`] serves an `lsp_server::Connection` (the tests use
//! `Connection::memory()`).
//!
//! Invariants:
//! - every request gets exactly one response; a malformed message (bad framing, bad JSON, not
//!   a JSON-RPC message) gets a JSON-RPC error response (`id` null when it has none), an
//!   unknown method `MethodNotFound`, bad parameters `InvalidParams`: never a crash;
//! - diagnostics are `sdlc check`'s (`sdlc_driver::check`, sorted as the command sorts them),
//!   with the same codes, severities, messages and primary spans, the spans converted to
//!   0-based lines and UTF-16 columns;
//! - diagnostics are published when no message is waiting, so a change that arrives while a
//!   burst is being handled supersedes the older text before it is checked;
//! - `shutdown` then `exit` ends the loop with status 0; `exit` alone with status 1.

pub mod analysis;
pub mod server;
pub mod signatures;
pub mod text;

pub use server::{Config, Out, Server};

use crossbeam_channel::{Receiver, Sender};
use lsp_server::{Connection, ErrorCode, Message};
use serde_json::{Value, json};
use std::io::{BufRead, Read, Write};

/// Largest message body accepted (a 64 MiB scene, JSON-escaped, and then some).
pub const MAX_BODY: usize = 256 << 20;
/// Longest header line accepted.
const MAX_HEADER: usize = 4096;

/// What the reader hands the loop.
#[derive(Debug)]
pub enum Incoming {
    Message(Message),
    /// A message that could not be read: the error response to send (as JSON).
    Malformed(Value),
}

/// The error response to a message that could not be read.
fn error_response(id: Value, code: ErrorCode, message: &str) -> Value {
    json!({"jsonrpc": "2.0", "id": id, "error": {"code": code as i32, "message": message}})
}

/// Parses one message body: a message, or the error to answer it with.
pub fn parse_body(body: &[u8]) -> Incoming {
    let value: Value = match serde_json::from_slice(body) {
        Ok(v) => v,
        Err(e) => {
            return Incoming::Malformed(error_response(
                Value::Null,
                ErrorCode::ParseError,
                &format!("invalid JSON: {e}"),
            ));
        }
    };
    let id = match value.get("id") {
        Some(id @ (Value::Number(_) | Value::String(_))) => id.clone(),
        _ => Value::Null,
    };
    // lsp-server's `Message` is untagged: `{"id": 1, "method": 42}` would read as an empty
    // response. A request or notification has a string method; a response has an id and a
    // result or an error.
    let shape_ok = match value.get("method") {
        Some(m) => m.is_string(),
        None => {
            value.get("id").is_some()
                && (value.get("result").is_some() || value.get("error").is_some())
        }
    };
    if !value.is_object() || !shape_ok {
        return Incoming::Malformed(error_response(
            id,
            ErrorCode::InvalidRequest,
            "not a JSON-RPC request, notification or response",
        ));
    }
    match serde_json::from_value::<Message>(value) {
        Ok(m) => Incoming::Message(m),
        Err(e) => Incoming::Malformed(error_response(
            id,
            ErrorCode::InvalidRequest,
            &format!("not a JSON-RPC message: {e}"),
        )),
    }
}

/// Reads one framed message (`Content-Length: N\r\n…\r\n\r\n` then N bytes). `None` at the end
/// of the input; a frame that cannot be read is `Malformed`.
pub fn read_frame(input: &mut impl BufRead) -> Option<Incoming> {
    let mut length: Option<usize> = None;
    let mut bad_header = None;
    let mut any = false;
    loop {
        let mut line = Vec::new();
        let n = input
            .by_ref()
            .take(MAX_HEADER as u64)
            .read_until(b'\n', &mut line)
            .ok()?;
        if n == 0 {
            return any.then(|| {
                Incoming::Malformed(error_response(
                    Value::Null,
                    ErrorCode::ParseError,
                    "the input ended inside a message header",
                ))
            });
        }
        any = true;
        if !line.ends_with(b"\n") {
            bad_header = Some("a header line is too long");
            continue;
        }
        let line = line.trim_ascii();
        if line.is_empty() {
            break;
        }
        let text = String::from_utf8_lossy(line);
        if let Some((name, value)) = text.split_once(':') {
            if name.trim().eq_ignore_ascii_case("content-length") {
                match value.trim().parse::<usize>() {
                    Ok(n) if n <= MAX_BODY => length = Some(n),
                    _ => bad_header = Some("a bad or too large Content-Length"),
                }
            }
        } else {
            bad_header = Some("a header line without `:`");
        }
    }
    let malformed =
        |m: &str| Incoming::Malformed(error_response(Value::Null, ErrorCode::ParseError, m));
    if let Some(m) = bad_header {
        return Some(malformed(m));
    }
    let Some(length) = length else {
        return Some(malformed("a message without Content-Length"));
    };
    let mut body = Vec::new();
    let read = input.take(length as u64).read_to_end(&mut body).ok()?;
    if read < length {
        return Some(malformed("the input ended inside a message body"));
    }
    Some(parse_body(&body))
}

/// Writes one framed message.
fn write_frame(out: &mut impl Write, value: &Value) -> std::io::Result<()> {
    let body = serde_json::to_string(value).unwrap_or_default();
    write!(out, "Content-Length: {}\r\n\r\n{body}", body.len())?;
    out.flush()
}

fn to_value(out: &Out) -> Value {
    match out {
        Out::Message(m) => serde_json::to_value(m).unwrap_or(Value::Null),
        Out::Raw(v) => v.clone(),
    }
}

/// The loop over a channel of incoming messages; `send` writes each outgoing one. Returns
/// the exit code.
fn serve(config: Config, incoming: &Receiver<Incoming>, mut send: impl FnMut(&Out) -> bool) -> i32 {
    let mut server = Server::new(config);
    while let Ok(msg) = incoming.recv() {
        let outs = match msg {
            Incoming::Message(m) => server.handle(m),
            Incoming::Malformed(v) => vec![Out::Raw(v)],
        };
        for o in &outs {
            if !send(o) {
                return 1;
            }
        }
        if let Some(code) = server.exit_code() {
            return code;
        }
        if incoming.is_empty() {
            for o in server.publish() {
                if !send(&o) {
                    return 1;
                }
            }
        }
    }
    // The client went away without `exit`.
    1
}

/// Serves stdin/stdout until `exit` or the end of the input; returns the exit code.
pub fn run_stdio(config: Config) -> i32 {
    let (tx, rx): (Sender<Incoming>, Receiver<Incoming>) = crossbeam_channel::unbounded();
    std::thread::spawn(move || {
        let stdin = std::io::stdin();
        let mut input = stdin.lock();
        while let Some(m) = read_frame(&mut input) {
            if tx.send(m).is_err() {
                break;
            }
        }
    });
    let stdout = std::io::stdout();
    serve(config, &rx, |o| {
        let mut out = stdout.lock();
        write_frame(&mut out, &to_value(o)).is_ok()
    })
}

/// Serves an `lsp_server` connection (in-process tests); returns the exit code.
pub fn run_connection(config: Config, connection: Connection) -> i32 {
    let (tx, rx) = crossbeam_channel::unbounded();
    let receiver = connection.receiver.clone();
    // Detached: it ends when the client drops its side.
    std::thread::spawn(move || {
        for m in receiver {
            if tx.send(Incoming::Message(m)).is_err() {
                break;
            }
        }
    });
    serve(config, &rx, |o| match o {
        Out::Message(m) => connection.sender.send(m.clone()).is_ok(),
        Out::Raw(_) => true,
    })
}

/// The server over a script of messages, for the fuzzer and the tests: each input message is
/// handled in order (diagnostics published after each), and every output is returned as JSON.
pub fn run_script(config: Config, messages: impl IntoIterator<Item = Incoming>) -> Vec<Value> {
    let mut server = Server::new(config);
    let mut out = Vec::new();
    for msg in messages {
        let outs = match msg {
            Incoming::Message(m) => server.handle(m),
            Incoming::Malformed(v) => vec![Out::Raw(v)],
        };
        out.extend(outs.iter().map(to_value));
        if server.exit_code().is_some() {
            break;
        }
        out.extend(server.publish().iter().map(to_value));
    }
    out
}
