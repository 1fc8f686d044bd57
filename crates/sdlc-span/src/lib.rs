//! Source files, byte spans and line/column lookup.
//!
//! Every stage of sdlc points back into the source through a [`Span`]: a file and a half-open
//! byte range. Spans are 12 bytes, `Copy`, and independent of any parser library, so they can
//! travel through the IR unchanged.
//!
//! Invariants:
//! - offsets are **byte** offsets into the file's original bytes (never characters);
//! - `start <= end <= len` for every span produced by sdlc's stages;
//! - line and column numbers are 1-based; a column counts characters (a valid UTF-8 sequence
//!   is one character, every byte of an invalid sequence is one character), as rustc does.
//!
//! This crate has no dependencies.

use std::fmt;

/// Identifies a file in a [`SourceMap`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct FileId(pub u32);

/// A half-open byte range `[start, end)` in one file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    /// A span from offsets the caller computed itself, with `start <= end` by construction
    /// (token boundaries, a statement's first and last token). Numbers read from input (the
    /// IR's `origins`) go through [`Span::checked`] instead, so this assertion cannot be
    /// reached from any input.
    pub fn new(file: FileId, start: u32, end: u32) -> Self {
        debug_assert!(start <= end);
        Span { file, start, end }
    }

    /// A span from offsets that come from input: `None` when `start > end`.
    pub fn checked(file: FileId, start: u32, end: u32) -> Option<Self> {
        (start <= end).then_some(Span { file, start, end })
    }

    /// Builds a span from a `usize` range, saturating offsets that do not fit in `u32`
    /// (inputs that large are refused by the size limit long before this matters).
    pub fn from_range(file: FileId, range: std::ops::Range<usize>) -> Self {
        let start = u32::try_from(range.start).unwrap_or(u32::MAX);
        let end = u32::try_from(range.end).unwrap_or(u32::MAX).max(start);
        Span { file, start, end }
    }

    /// The smallest span covering both (they must be in the same file; `self`'s file wins).
    pub fn to(self, other: Span) -> Span {
        Span {
            file: self.file,
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    /// The length in bytes; 0 for a span built inverted through the public fields.
    pub fn len(self) -> u32 {
        self.end.saturating_sub(self.start)
    }

    pub fn is_empty(self) -> bool {
        self.start == self.end
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

impl fmt::Display for Span {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}..{}", self.start, self.end)
    }
}

/// A value with the span it came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Spanned<T> {
    pub node: T,
    pub span: Span,
}

impl<T> Spanned<T> {
    pub fn new(node: T, span: Span) -> Self {
        Spanned { node, span }
    }
}

/// A 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct LineCol {
    pub line: u32,
    pub column: u32,
}

/// One source file: its name, its bytes and a line index.
#[derive(Clone, Debug)]
pub struct SourceFile {
    name: String,
    bytes: Vec<u8>,
    /// Byte offset of the start of every line; `line_starts[0] == 0`. Built on the first
    /// line lookup: a file without diagnostics (and compiled without origins, as `sdlc
    /// check` does) never needs it.
    line_starts: std::sync::OnceLock<Vec<u32>>,
}

impl SourceFile {
    pub fn new(name: impl Into<String>, bytes: Vec<u8>) -> Self {
        SourceFile {
            name: name.into(),
            bytes,
            line_starts: std::sync::OnceLock::new(),
        }
    }

    /// The line index, built on first use.
    fn line_starts(&self) -> &[u32] {
        self.line_starts.get_or_init(|| line_starts(&self.bytes))
    }

    /// The number of lines (at least 1: an empty file has one empty line; a final `\n`
    /// starts one more).
    pub fn line_count(&self) -> usize {
        self.line_starts().len()
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    pub fn len(&self) -> usize {
        self.bytes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// The file as text with every byte of an invalid UTF-8 sequence replaced by `?`, so that
    /// byte offsets into the text equal byte offsets into the original file. Renderers that need
    /// `&str` (ariadne) use this.
    pub fn display_text(&self) -> String {
        let mut out = String::with_capacity(self.bytes.len());
        for chunk in self.bytes.utf8_chunks() {
            out.push_str(chunk.valid());
            for _ in chunk.invalid() {
                out.push('?');
            }
        }
        out
    }

    /// The 0-based line index holding byte `offset` (offsets past the end map to the last line).
    pub fn line_index(&self, offset: u32) -> usize {
        match self.line_starts().binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i.saturating_sub(1),
        }
    }

    /// Byte range of 0-based line `index`, without its line terminator.
    pub fn line_range(&self, index: usize) -> std::ops::Range<usize> {
        let starts = self.line_starts();
        let start = starts.get(index).copied().unwrap_or(0) as usize;
        let mut end = starts
            .get(index + 1)
            .map(|&s| s as usize)
            .unwrap_or(self.bytes.len());
        let bytes = &self.bytes[start.min(self.bytes.len())..end.min(self.bytes.len())];
        if bytes.ends_with(b"\n") {
            end -= 1;
            if bytes.ends_with(b"\r\n") {
                end -= 1;
            }
        }
        start..end.max(start)
    }

    /// 1-based line and column of byte `offset` (clamped to the file).
    pub fn line_col(&self, offset: u32) -> LineCol {
        let offset = offset.min(u32::try_from(self.bytes.len()).unwrap_or(u32::MAX));
        let line = self.line_index(offset);
        let start = self.line_starts().get(line).copied().unwrap_or(0) as usize;
        let prefix = &self.bytes[start..offset as usize];
        let mut column = 1u32;
        for chunk in prefix.utf8_chunks() {
            column += chunk.valid().chars().count() as u32 + chunk.invalid().len() as u32;
        }
        LineCol {
            line: line as u32 + 1,
            column,
        }
    }

    /// The source bytes of `span` (empty if the span does not fit this file).
    pub fn slice(&self, span: Span) -> &[u8] {
        self.bytes.get(span.range()).unwrap_or(&[])
    }
}

/// The offset of the start of every line: 0, then one past each `\n`.
///
/// Eight bytes at a time: a word without a `\n` (most of them; lines are tens of bytes) is
/// passed over with one test (the classic "has a zero byte" bit trick on the word XOR
/// `\n\n\n\n\n\n\n\n`, which is exact: it flags a byte only when some byte is `\n`).
fn line_starts(bytes: &[u8]) -> Vec<u32> {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGHS: u64 = 0x8080_8080_8080_8080;
    const NEWLINES: u64 = ONES * b'\n' as u64;
    let mut out = Vec::with_capacity(bytes.len() / 32 + 1);
    out.push(0u32);
    let offset = |i: usize| u32::try_from(i + 1).unwrap_or(u32::MAX);
    let mut chunks = bytes.chunks_exact(8);
    let mut base = 0usize;
    for chunk in &mut chunks {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let x = u64::from_le_bytes(word) ^ NEWLINES;
        if x.wrapping_sub(ONES) & !x & HIGHS != 0 {
            for (i, &b) in chunk.iter().enumerate() {
                if b == b'\n' {
                    out.push(offset(base + i));
                }
            }
        }
        base += 8;
    }
    for (i, &b) in chunks.remainder().iter().enumerate() {
        if b == b'\n' {
            out.push(offset(base + i));
        }
    }
    out
}

/// All files of one compilation, indexed by [`FileId`].
#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl SourceMap {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn add(&mut self, name: impl Into<String>, bytes: Vec<u8>) -> FileId {
        let id = FileId(self.files.len() as u32);
        self.files.push(SourceFile::new(name, bytes));
        id
    }

    pub fn get(&self, id: FileId) -> Option<&SourceFile> {
        self.files.get(id.0 as usize)
    }

    pub fn files(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files
            .iter()
            .enumerate()
            .map(|(i, f)| (FileId(i as u32), f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_characters_and_invalid_bytes() {
        let f = SourceFile::new("t", b"ab\r\n\xe2\x80\x93x \x96y\nz".to_vec());
        assert_eq!(f.line_col(0), LineCol { line: 1, column: 1 });
        assert_eq!(f.line_col(4), LineCol { line: 2, column: 1 });
        // after the 3-byte en dash: column 2
        assert_eq!(f.line_col(7), LineCol { line: 2, column: 2 });
        // after "x " and the invalid byte 0x96: column 5
        assert_eq!(f.line_col(10), LineCol { line: 2, column: 5 });
        assert_eq!(f.line_col(12), LineCol { line: 3, column: 1 });
        assert_eq!(f.line_range(0), 0..2);
        assert_eq!(f.line_range(1), 4..11);
        assert_eq!(f.line_count(), 3);
        assert_eq!(f.display_text().len(), f.len());
    }

    #[test]
    fn line_starts_agree_with_a_byte_by_byte_scan() {
        // Newlines at every position of an 8-byte word, runs of them, none at all, and
        // bytes with the high bit set (which the bit trick must not mistake for `\n`).
        let mut inputs: Vec<Vec<u8>> = vec![Vec::new(), b"\n".to_vec(), b"no newline".to_vec()];
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for len in 0..200 {
            let mut v = Vec::with_capacity(len);
            for _ in 0..len {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                v.push(match x % 7 {
                    0 => b'\n',
                    1 => 0x8a,
                    2 => 0x0b,
                    3 => 0x09,
                    _ => (x >> 8) as u8,
                });
            }
            inputs.push(v);
        }
        for bytes in inputs {
            let mut want = vec![0u32];
            want.extend(
                bytes
                    .iter()
                    .enumerate()
                    .filter(|(_, b)| **b == b'\n')
                    .map(|(i, _)| i as u32 + 1),
            );
            assert_eq!(line_starts(&bytes), want, "{bytes:?}");
        }
    }

    #[test]
    fn the_line_index_is_built_on_the_first_lookup() {
        let f = SourceFile::new("t", b"a\nbb\n".to_vec());
        assert!(f.line_starts.get().is_none(), "built before any lookup");
        assert_eq!(f.slice(Span::new(FileId(0), 2, 4)), b"bb");
        assert!(f.line_starts.get().is_none(), "built by a slice");
        assert_eq!(f.line_col(3), LineCol { line: 2, column: 2 });
        assert_eq!(f.line_starts.get().map(Vec::as_slice), Some(&[0, 2, 5][..]));
        let copy = f.clone();
        assert_eq!(copy.line_count(), 3);
    }

    #[test]
    fn offsets_past_the_end_are_clamped() {
        let f = SourceFile::new("t", b"a\nb".to_vec());
        assert_eq!(f.line_col(99), LineCol { line: 2, column: 2 });
        let empty = SourceFile::new("e", Vec::new());
        assert_eq!(empty.line_col(0), LineCol { line: 1, column: 1 });
    }
}
