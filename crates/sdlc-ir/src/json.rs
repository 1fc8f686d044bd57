//! Reading and writing the IR as JSON.
//!
//! Writing is deterministic (struct fields in declaration order, arenas in index order) and
//! exact: serde_json's `float_roundtrip` feature makes every finite `f64` read back bit for
//! bit. Reading checks, in order: that the bytes are JSON (SDL4001, with the position), that
//! `format` and `version` name a format and major version this crate reads (SDL4002, before
//! the shape, so a version 2 file is refused as such rather than as a shape error), that the
//! JSON has the IR's shape (SDL4001), and finally [`crate::validate`].

use crate::{FORMAT, Scene, VERSION, validate};
use sdlc_diag::{Diagnostic, registry};
use sdlc_span::{FileId, Span};

/// The scene as JSON; `pretty` indents objects with two spaces, keeps arrays of numbers and
/// strings on one line (`[1.0, 0.0, 0.0, 2.0]`), and ends with a newline.
pub fn to_json(scene: &Scene, pretty: bool) -> String {
    let mut buf = Vec::new();
    // Writing into memory cannot fail.
    let _ = write_json(scene, pretty, &mut buf);
    String::from_utf8(buf).unwrap_or_default()
}

/// Writes the bytes of [`to_json`] to `w` as they are made, in chunks of about 64 KiB
/// (`sdlc lower -o` streams them to a file instead of building the text first). The writer
/// is hand-written (`writer.rs`) and makes exactly the bytes of [`write_json_serde`].
pub fn write_json(scene: &Scene, pretty: bool, w: &mut impl std::io::Write) -> std::io::Result<()> {
    crate::writer::write(scene, pretty, w)?;
    if pretty {
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// The reference for [`write_json`]: the same bytes, made by serde_json from the types'
/// `Serialize` (the layout of `pretty` is a serde_json formatter). Tests compare the two.
pub fn write_json_serde(
    scene: &Scene,
    pretty: bool,
    w: &mut impl std::io::Write,
) -> std::io::Result<()> {
    use serde::Serialize;
    if pretty {
        let mut ser = serde_json::Serializer::with_formatter(&mut *w, Pretty::default());
        scene.serialize(&mut ser).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    } else {
        serde_json::to_writer(&mut *w, scene).map_err(std::io::Error::other)
    }
}

/// [`to_json`] made by [`write_json_serde`].
pub fn to_json_serde(scene: &Scene, pretty: bool) -> String {
    let mut buf = Vec::new();
    // Serialising these plain structs into memory cannot fail (no maps with non-string keys).
    let _ = write_json_serde(scene, pretty, &mut buf);
    String::from_utf8(buf).unwrap_or_default()
}

/// serde_json's pretty layout, except that an array holding only scalars stays on one line.
/// A value's separator is written when the value starts, once it is known whether it is a
/// scalar or a container.
#[derive(Debug, Default)]
struct Pretty {
    levels: Vec<Level>,
    /// Set between `begin_array_value` and the start of the value: `Some(first)`.
    pending: Option<bool>,
}

#[derive(Debug)]
enum Level {
    Array { multiline: bool },
    Object { entries: bool },
}

impl Pretty {
    /// A line break and two spaces per level, in one write for the usual depths (the IR
    /// nests a few levels; a write per level was a call per two bytes).
    fn indent<W: ?Sized + std::io::Write>(&self, w: &mut W) -> std::io::Result<()> {
        const LINE: &[u8; 33] = b"\n                                ";
        let n = 1 + 2 * self.levels.len();
        if let Some(line) = LINE.get(..n) {
            return w.write_all(line);
        }
        w.write_all(b"\n")?;
        for _ in 0..self.levels.len() {
            w.write_all(b"  ")?;
        }
        Ok(())
    }

    fn start<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        container: bool,
    ) -> std::io::Result<()> {
        let Some(first) = self.pending.take() else {
            return Ok(());
        };
        if container {
            if let Some(Level::Array { multiline }) = self.levels.last_mut() {
                *multiline = true;
            }
            self.indent(w)
        } else if first {
            Ok(())
        } else {
            w.write_all(b" ")
        }
    }
}

macro_rules! scalar {
    ($($name:ident($t:ty)),*) => {$(
        fn $name<W: ?Sized + std::io::Write>(&mut self, w: &mut W, v: $t) -> std::io::Result<()> {
            self.start(w, false)?;
            serde_json::ser::CompactFormatter.$name(w, v)
        }
    )*};
}

impl serde_json::ser::Formatter for Pretty {
    scalar!(
        write_bool(bool),
        write_i8(i8),
        write_i16(i16),
        write_i32(i32),
        write_i64(i64),
        write_u8(u8),
        write_u16(u16),
        write_u32(u32),
        write_u64(u64),
        write_f32(f32),
        write_f64(f64)
    );

    fn write_null<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.start(w, false)?;
        w.write_all(b"null")
    }

    fn begin_string<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.start(w, false)?;
        w.write_all(b"\"")
    }

    fn begin_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.start(w, true)?;
        self.levels.push(Level::Array { multiline: false });
        w.write_all(b"[")
    }

    fn end_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        if let Some(Level::Array { multiline: true }) = self.levels.pop() {
            self.indent(w)?;
        }
        w.write_all(b"]")
    }

    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        if !first {
            w.write_all(b",")?;
        }
        self.pending = Some(first);
        Ok(())
    }

    fn end_array_value<W: ?Sized + std::io::Write>(&mut self, _w: &mut W) -> std::io::Result<()> {
        Ok(())
    }

    fn begin_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.start(w, true)?;
        self.levels.push(Level::Object { entries: false });
        w.write_all(b"{")
    }

    fn end_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        if let Some(Level::Object { entries: true }) = self.levels.pop() {
            self.indent(w)?;
        }
        w.write_all(b"}")
    }

    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        if !first {
            w.write_all(b",")?;
        }
        if let Some(Level::Object { entries }) = self.levels.last_mut() {
            *entries = true;
        }
        self.indent(w)
    }

    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }
}

/// Reads a scene from JSON bytes and validates it. Diagnostics point into `file`; validation
/// warnings are dropped (see [`read`]).
pub fn from_json(file: FileId, bytes: &[u8]) -> Result<Scene, Vec<Diagnostic>> {
    read(file, bytes).map(|(scene, _)| scene)
}

/// Reads a scene from JSON bytes and validates it: the scene with the validation warnings
/// (a singular transform), or the errors. Diagnostics point at the offending value in `file`.
pub fn read(file: FileId, bytes: &[u8]) -> Result<(Scene, Vec<Diagnostic>), Vec<Diagnostic>> {
    // A first pass reads only `format` and `version` (serde skips every other field without
    // building it), so a large IR is not held twice.
    let header: Header = match serde_json::from_slice(bytes) {
        Ok(h) => h,
        Err(e) => return Err(vec![syntax(file, bytes, &e, "the input is not valid JSON")]),
    };
    let start = Span::new(file, 0, 0);
    let format = header.format.as_ref().and_then(|f| f.as_str());
    if format != Some(FORMAT) {
        let found = match &header.format {
            Some(f) => format!("`format` is {f}"),
            None => "there is no `format` field".to_string(),
        };
        return Err(vec![
            Diagnostic::new(
                registry::IR_VERSION,
                start,
                format!("not an sdlc scene IR file: {found}"),
            )
            .with_note(format!("an IR file has `\"format\": \"{FORMAT}\"`")),
        ]);
    }
    match header.version.as_ref().and_then(|v| v.as_u64()) {
        Some(v) if v == u64::from(VERSION) => {}
        other => {
            let found = match other {
                Some(v) => format!("version {v}"),
                None => "a missing or malformed `version`".to_string(),
            };
            return Err(vec![
                Diagnostic::new(
                    registry::IR_VERSION,
                    start,
                    format!("unsupported IR {found}"),
                )
                .with_note(format!("this sdlc reads IR version {VERSION}"))
                .with_help("regenerate the IR with this version of `sdlc lower`"),
            ]);
        }
    }
    // The real read, with positions for shape errors.
    let scene: Scene = match serde_json::from_slice(bytes) {
        Ok(s) => s,
        Err(e) => {
            return Err(vec![syntax(
                file,
                bytes,
                &e,
                "the JSON does not have the shape of the scene IR",
            )]);
        }
    };
    let diags = validate::validate_text(&scene, file, bytes);
    if diags.iter().any(|d| d.is_error()) {
        return Err(diags);
    }
    Ok((scene, diags))
}

/// The fields checked before the shape; anything else in the object is skipped.
#[derive(serde::Deserialize)]
struct Header {
    #[serde(default)]
    format: Option<serde_json::Value>,
    #[serde(default)]
    version: Option<serde_json::Value>,
}

/// SDL4001 at serde_json's line and column (1-based; the column counts bytes), or SDL4004
/// for a number too large for an f64 (`1e999`) or a `null` where a number belongs: JSON has
/// no infinity or NaN, so those are how a non-finite number reaches the IR's text.
fn syntax(file: FileId, bytes: &[u8], e: &serde_json::Error, what: &str) -> Diagnostic {
    let offset = offset_of(bytes, e.line(), e.column());
    let end = (offset + 1).min(bytes.len());
    let span = Span::from_range(file, offset.min(end)..end);
    let e = escape_controls(&e.to_string());
    let message = &e;
    let non_finite = if message.starts_with("number out of range") {
        Some("a number in the IR is too large for a 64-bit float")
    } else if message.starts_with("invalid type: null, expected f64") {
        // serde_json writes an infinity or a NaN as `null`.
        Some("a number in the IR is `null`, as serde_json writes an infinity or NaN")
    } else {
        None
    };
    if let Some(what) = non_finite {
        return Diagnostic::new(registry::IR_NON_FINITE, span, format!("{what}: {e}")).with_help(
            "every number in the IR must be finite: regenerate the file with `sdlc lower`",
        );
    }
    Diagnostic::new(registry::IR_SYNTAX, span, format!("{what}: {e}"))
}

/// serde_json quotes the document's strings in its messages (`unknown variant `sph\re``), and
/// a string's escapes are undone by then: control characters are escaped again, so the
/// message stays one line and cannot drive a terminal.
fn escape_controls(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out
}

fn offset_of(bytes: &[u8], line: usize, column: usize) -> usize {
    let mut start = 0;
    if line > 1 {
        let mut seen = 1;
        for (i, b) in bytes.iter().enumerate() {
            if *b == b'\n' {
                seen += 1;
                if seen == line {
                    start = i + 1;
                    break;
                }
            }
        }
    }
    // serde_json reports the column of the last byte it read (1-based), 0 at a line start.
    (start + column.saturating_sub(1)).min(bytes.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_scene_round_trips() {
        let s = Scene::empty();
        let j = to_json(&s, true);
        assert!(j.starts_with("{\n  \"format\": \"sdlc-scene-ir\",\n  \"version\": 1,"));
        assert!(j.contains("\"background\": [0.0, 0.0, 0.6],"), "{j}");
        assert!(j.contains("\"lights\": [],"), "{j}");
        assert_eq!(from_json(FileId(0), j.as_bytes()), Ok(s.clone()));
        assert_eq!(from_json(FileId(0), to_json(&s, false).as_bytes()), Ok(s));
    }

    #[test]
    fn errors_have_codes_and_positions() {
        let e = from_json(FileId(3), b"{\n  \"format\": [1,\n").unwrap_err();
        assert_eq!(e[0].code, registry::IR_SYNTAX);
        assert_eq!(e[0].primary_span().file, FileId(3));
        let v2 = to_json(&Scene::empty(), true).replace("\"version\": 1", "\"version\": 2");
        let e = from_json(FileId(0), v2.as_bytes()).unwrap_err();
        assert_eq!(e[0].code, registry::IR_VERSION);
        assert!(e[0].message.contains("version 2"));
        let e = from_json(FileId(0), br#"{"format": "x", "version": 1}"#).unwrap_err();
        assert_eq!(e[0].code, registry::IR_VERSION);
        let e = from_json(
            FileId(0),
            br#"{"version": 1, "nodes": [{"x": [1, {"y": null}]}]}"#,
        )
        .unwrap_err();
        assert_eq!(e[0].code, registry::IR_VERSION);
        assert!(e[0].message.contains("no `format`"), "{}", e[0].message);
        let e = from_json(FileId(0), b"[1, 2]").unwrap_err();
        assert_eq!(e[0].code, registry::IR_VERSION, "not an IR file");
        let e = from_json(FileId(0), b"{\"format\": ").unwrap_err();
        assert_eq!(e[0].code, registry::IR_SYNTAX);
        let e =
            from_json(FileId(0), br#"{"format": "sdlc-scene-ir", "version": "1"}"#).unwrap_err();
        assert_eq!(e[0].code, registry::IR_VERSION);
        let shape = to_json(&Scene::empty(), true).replace("\"lights\": []", "\"lights\": 7");
        let e = from_json(FileId(0), shape.as_bytes()).unwrap_err();
        assert_eq!(e[0].code, registry::IR_SYNTAX);
        let line = shape
            .lines()
            .position(|l| l.contains("\"lights\""))
            .unwrap_or(0);
        let off = e[0].primary_span().start as usize;
        assert_eq!(shape[..off].matches('\n').count(), line, "{}", e[0].message);
    }
}
