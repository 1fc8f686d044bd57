//! Positions: byte offsets (sdlc's spans) to and from LSP positions (0-based lines, UTF-16
//! columns), with the LSP's line endings (`\n`, `\r\n` and a lone `\r`).
//!
//! Every conversion is total: an offset past the end or inside a UTF-8 sequence, a line past
//! the last one and a column past the end of its line or inside a surrogate pair are all
//! clamped, never a panic.

use lsp_types::{Position, Range};

/// A document's text with its line index.
#[derive(Debug, Clone)]
pub struct Text {
    pub text: String,
    /// Byte offset of the start of each line (the first is 0).
    line_starts: Vec<usize>,
    /// Whether each line is ASCII: then a column is a byte count, found in O(1), so that
    /// converting every token of a 100 KB one-line scene stays linear.
    ascii: Vec<bool>,
}

impl Text {
    pub fn new(text: String) -> Self {
        let bytes = text.as_bytes();
        let mut line_starts = vec![0];
        let mut i = 0;
        while i < bytes.len() {
            match bytes[i] {
                b'\n' => line_starts.push(i + 1),
                b'\r' if bytes.get(i + 1) != Some(&b'\n') => line_starts.push(i + 1),
                _ => {}
            }
            i += 1;
        }
        let ascii = (0..line_starts.len())
            .map(|i| {
                let start = line_starts[i];
                let end = line_starts.get(i + 1).copied().unwrap_or(bytes.len());
                bytes.get(start..end).is_some_and(<[u8]>::is_ascii)
            })
            .collect();
        Text {
            text,
            line_starts,
            ascii,
        }
    }

    pub fn len(&self) -> usize {
        self.text.len()
    }

    pub fn is_empty(&self) -> bool {
        self.text.is_empty()
    }

    pub fn line_count(&self) -> usize {
        self.line_starts.len()
    }

    /// The line holding byte `offset` (clamped to the text).
    pub fn line_of(&self, offset: usize) -> usize {
        let offset = offset.min(self.text.len());
        self.line_starts
            .partition_point(|&s| s <= offset)
            .saturating_sub(1)
    }

    /// The byte range of line `line` without its line ending (empty past the last line).
    pub fn line_range(&self, line: usize) -> std::ops::Range<usize> {
        let Some(&start) = self.line_starts.get(line) else {
            return self.text.len()..self.text.len();
        };
        let mut end = self
            .line_starts
            .get(line + 1)
            .copied()
            .unwrap_or(self.text.len());
        let bytes = self.text.as_bytes();
        if end > start && bytes.get(end - 1) == Some(&b'\n') {
            end -= 1;
        }
        if end > start && bytes.get(end - 1) == Some(&b'\r') {
            end -= 1;
        }
        start..end
    }

    /// The LSP position of byte `offset`.
    pub fn position(&self, offset: usize) -> Position {
        let offset = floor_char_boundary(&self.text, offset.min(self.text.len()));
        let line = self.line_of(offset);
        let start = self.line_starts.get(line).copied().unwrap_or(0).min(offset);
        if self.ascii.get(line).copied().unwrap_or(false) {
            return Position::new(to_u32(line), to_u32(offset - start));
        }
        let col: usize = self
            .text
            .get(start..offset)
            .unwrap_or("")
            .chars()
            .map(char::len_utf16)
            .sum();
        Position::new(to_u32(line), to_u32(col))
    }

    /// [`Text::position`] of `offset`, continuing from `cursor` (an earlier offset and its
    /// position) when `offset` is on the same line after it: converting sorted offsets one
    /// after the other is then linear even on one long non-ASCII line. Updates `cursor`.
    pub fn position_from(&self, cursor: &mut (usize, Position), offset: usize) -> Position {
        let offset = floor_char_boundary(&self.text, offset.min(self.text.len()));
        let (at, pos) = *cursor;
        let line = self.line_of(offset);
        let p = if offset >= at
            && line == pos.line as usize
            && !self.ascii.get(line).copied().unwrap_or(true)
        {
            let more: usize = self
                .text
                .get(at..offset)
                .unwrap_or("")
                .chars()
                .map(char::len_utf16)
                .sum();
            Position::new(pos.line, pos.character.saturating_add(to_u32(more)))
        } else {
            self.position(offset)
        };
        *cursor = (offset, p);
        p
    }

    pub fn range(&self, start: usize, end: usize) -> Range {
        Range::new(self.position(start), self.position(end.max(start)))
    }

    /// The byte offset of an LSP position (clamped to its line and the text).
    pub fn offset(&self, p: Position) -> usize {
        let line = p.line as usize;
        if line >= self.line_starts.len() {
            return self.text.len();
        }
        let r = self.line_range(line);
        let want = p.character as usize;
        if self.ascii.get(line).copied().unwrap_or(false) {
            return (r.start + want).min(r.end);
        }
        let mut units = 0usize;
        for (i, c) in self.text.get(r.clone()).unwrap_or("").char_indices() {
            if units >= want {
                return r.start + i;
            }
            units += c.len_utf16();
            if units > want {
                // Inside a surrogate pair: the character's start.
                return r.start + i;
            }
        }
        r.end
    }
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// The largest char boundary at or below `i`.
pub fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_columns_and_line_endings() {
        // "é" is 2 bytes, 1 unit; "𝄞" is 4 bytes, 2 units.
        let t = Text::new("a\u{e9}b\r\n\u{1d11e}x\ry\n".to_string());
        assert_eq!(t.line_count(), 4);
        assert_eq!(t.position(3), Position::new(0, 2));
        assert_eq!(t.position(2), Position::new(0, 1)); // inside "é": its start
        assert_eq!(t.position(10), Position::new(1, 2));
        assert_eq!(t.position(12), Position::new(2, 0));
        assert_eq!(t.offset(Position::new(1, 2)), 10);
        assert_eq!(t.offset(Position::new(1, 1)), 6); // inside the pair: its start
        assert_eq!(t.offset(Position::new(0, 99)), 4);
        assert_eq!(t.offset(Position::new(99, 0)), t.len());
        assert_eq!(t.position(999), Position::new(3, 0));
    }
}
