//! `sdlc check --fix [--unsafe-fixes] [--diff]`: applies the diagnostics' suggested edits
//! (`sdlc_diag::Fix`), as `ruff check --fix` does.
//!
//! A fix is applied when it is `MachineApplicable` (or, with `--unsafe-fixes`, also
//! `MaybeIncorrect`), lies in the checked file and does not overlap a fix already chosen;
//! then the file is checked again, since one fix can make another possible, for at most
//! [`MAX_ROUNDS`] rounds. The same edit reported twice (a fix inside a macro body used twice)
//! is applied once.

use sdlc_diag::{Applicability, Diagnostic};
use sdlc_span::FileId;

/// Check-and-fix rounds before giving up on reaching a fixed point.
pub const MAX_ROUNDS: usize = 10;

/// The edits of `diags` that `--fix` applies to `file`, sorted and without overlaps.
pub fn chosen(diags: &[Diagnostic], file: FileId, unsafe_fixes: bool, len: usize) -> Vec<Edit> {
    let mut edits: Vec<Edit> = diags
        .iter()
        .flat_map(|d| &d.fixes)
        .filter(|f| {
            f.applicability == Applicability::MachineApplicable
                || (unsafe_fixes && f.applicability == Applicability::MaybeIncorrect)
        })
        .filter(|f| f.span.file == file && f.span.start <= f.span.end && f.span.end as usize <= len)
        .map(|f| Edit {
            start: f.span.start as usize,
            end: f.span.end as usize,
            replacement: f.replacement.clone(),
        })
        .collect();
    edits.sort_by(|a, b| (a.start, a.end, &a.replacement).cmp(&(b.start, b.end, &b.replacement)));
    edits.dedup();
    let mut out: Vec<Edit> = Vec::with_capacity(edits.len());
    for e in edits {
        // Two edits overlap when one starts before the other ends; two insertions at the same
        // place also conflict (their order would be a guess).
        let clash = out
            .last()
            .is_some_and(|last| e.start < last.end || e.start == last.start);
        if !clash {
            out.push(e);
        }
    }
    out
}

/// One replacement of the byte range `start..end`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Edit {
    pub start: usize,
    pub end: usize,
    pub replacement: String,
}

/// `src` with `edits` (sorted, non-overlapping, inside `src`) applied.
pub fn apply(src: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut out = Vec::with_capacity(src.len());
    let mut at = 0;
    for e in edits {
        out.extend_from_slice(src.get(at..e.start).unwrap_or(&[]));
        out.extend_from_slice(e.replacement.as_bytes());
        at = e.end;
    }
    out.extend_from_slice(src.get(at..).unwrap_or(&[]));
    out
}

/// A unified diff of `before` and `after` of the file `name` (empty when equal), as
/// `ruff --diff` and `git diff` print it.
pub fn unified_diff(name: &str, before: &[u8], after: &[u8]) -> String {
    if before == after {
        return String::new();
    }
    let before = String::from_utf8_lossy(before);
    let after = String::from_utf8_lossy(after);
    let diff = similar::TextDiff::from_lines(before.as_ref(), after.as_ref());
    let mut out = diff
        .unified_diff()
        .context_radius(3)
        .header(&format!("a/{name}"), &format!("b/{name}"))
        .to_string();
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edit(start: usize, end: usize, r: &str) -> Edit {
        Edit {
            start,
            end,
            replacement: r.to_string(),
        }
    }

    #[test]
    fn edits_apply_in_order() {
        let src = b"spher 1 \xe2\x80\x932";
        let out = apply(src, &[edit(0, 5, "sphere"), edit(8, 11, "-")]);
        assert_eq!(out, b"sphere 1 -2");
        assert_eq!(apply(b"abc", &[]), b"abc");
    }
}
