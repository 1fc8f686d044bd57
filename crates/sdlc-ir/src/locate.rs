//! From a JSON path such as `nodes[3].primitive.transform` to the byte range of that value in
//! the IR's text, so that IR diagnostics point at the offending value.
//!
//! The scan is iterative and linear in the text: values are skipped by counting brackets
//! outside strings, never by recursion, so no input depth can overflow the stack.

use std::ops::Range;

enum Seg<'a> {
    Key(&'a str),
    Index(usize),
}

/// `a.b[3][4].c` as segments; `None` for a malformed path.
fn segments(path: &str) -> Option<Vec<Seg<'_>>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if !key.is_empty() {
            out.push(Seg::Key(key));
        }
        let mut rest = rest;
        while let Some(r) = rest.strip_prefix('[') {
            let close = r.find(']')?;
            out.push(Seg::Index(r[..close].parse().ok()?));
            rest = &r[close + 1..];
        }
        if !rest.is_empty() {
            return None;
        }
    }
    Some(out)
}

fn ws(t: &[u8], mut i: usize) -> usize {
    while t.get(i).is_some_and(|b| b.is_ascii_whitespace()) {
        i += 1;
    }
    i
}

/// The end of the string starting at `i` (just past its closing quote).
fn string_end(t: &[u8], mut i: usize) -> Option<usize> {
    i += 1;
    loop {
        match t.get(i)? {
            b'"' => return Some(i + 1),
            b'\\' => i += 2,
            _ => i += 1,
        }
    }
}

/// The end of the value starting at `i`.
fn value_end(t: &[u8], i: usize) -> Option<usize> {
    match t.get(i)? {
        b'"' => string_end(t, i),
        b'{' | b'[' => {
            let mut depth = 0usize;
            let mut j = i;
            loop {
                match t.get(j)? {
                    b'"' => {
                        j = string_end(t, j)?;
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return Some(j + 1);
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
        }
        _ => {
            let mut j = i;
            while t
                .get(j)
                .is_some_and(|b| !b.is_ascii_whitespace() && !b",]}".contains(b))
            {
                j += 1;
            }
            Some(j)
        }
    }
}

/// The start of the member `key` of the object at `i`, or of element `index` of the array.
fn child(t: &[u8], i: usize, seg: &Seg<'_>) -> Option<usize> {
    let (open, close) = match seg {
        Seg::Key(_) => (b'{', b'}'),
        Seg::Index(_) => (b'[', b']'),
    };
    if *t.get(i)? != open {
        return None;
    }
    let mut j = ws(t, i + 1);
    let mut n = 0;
    while *t.get(j)? != close {
        let here = if let Seg::Key(key) = seg {
            let end = string_end(t, j)?;
            let name = t.get(j + 1..end - 1)?;
            j = ws(t, end);
            if *t.get(j)? != b':' {
                return None;
            }
            j = ws(t, j + 1);
            name == key.as_bytes()
        } else {
            matches!(seg, Seg::Index(k) if *k == n)
        };
        if here {
            return Some(j);
        }
        j = ws(t, value_end(t, j)?);
        match t.get(j)? {
            b',' => j = ws(t, j + 1),
            b if *b == close => {}
            _ => return None,
        }
        n += 1;
    }
    None
}

/// The byte range of the value at `path` in the JSON `text`, or of its innermost ancestor
/// that the text has; `None` when the text is not a JSON value at all.
pub(crate) fn locate(text: &[u8], path: &str) -> Option<Range<usize>> {
    let mut at = ws(text, 0);
    let mut best = at..value_end(text, at)?;
    for seg in segments(path)? {
        let Some(start) = child(text, at, &seg) else {
            break;
        };
        let Some(end) = value_end(text, start) else {
            break;
        };
        at = start;
        best = start..end;
    }
    Some(best)
}

#[cfg(test)]
mod tests {
    use super::locate;

    #[test]
    fn finds_values_by_path() {
        let t = br#"{"a": [1, {"b": "x]", "c": [[5, 6], 7]}], "d": {"e" : null}}"#;
        let at = |p: &str| locate(t, p).map(|r| std::str::from_utf8(&t[r]).unwrap_or(""));
        assert_eq!(at("a[1].c[0][1]"), Some("6"));
        assert_eq!(at("a[1].c[1]"), Some("7"));
        assert_eq!(at("a[1].b"), Some("\"x]\""));
        assert_eq!(at("d.e"), Some("null"));
        // A missing member or element: its innermost ancestor.
        assert_eq!(at("d.f"), Some("{\"e\" : null}"));
        assert_eq!(at("a[7]"), Some(r#"[1, {"b": "x]", "c": [[5, 6], 7]}]"#));
        assert_eq!(at(""), Some(std::str::from_utf8(t).unwrap_or("")));
        assert_eq!(locate(b"", "a"), None);
        assert_eq!(locate(b"{\"a\": [1, 2", "a[1]"), None, "truncated text");
    }
}
