//! Origins: where each node, light and material came from (its span, line and column) and
//! the shared chain of `use` sites that led to it, built once per expansion frame.

use super::{Lowerer, Site};
use sdlc_expand::{FrameId, Frames};
use sdlc_ir::{Expansion, ExpansionSite, Origin};
use sdlc_span::Span;
use std::collections::HashMap;

/// The names of the macros expanded so far, by the span of the name in the `def`, and the
/// last one looked up.
#[derive(Debug, Default)]
pub(super) struct MacroNames {
    last: Option<(Span, std::sync::Arc<str>)>,
    all: HashMap<Span, std::sync::Arc<str>>,
}

/// The last line a lookup found (see `Lowerer::line_col_cached`).
#[derive(Clone, Copy, Debug)]
pub(super) struct LineCache {
    start: u32,
    end: u32,
    /// 1-based; 0 before the first lookup.
    line: u32,
    /// The whole line is ASCII.
    ascii: bool,
}

impl LineCache {
    /// Holds no offset (`start > end`).
    pub(super) const EMPTY: LineCache = LineCache {
        start: 1,
        end: 0,
        line: 0,
        ascii: false,
    };
}

impl Lowerer<'_> {
    /// 1-based line and column of a byte offset, as `SourceFile::line_col` computes them,
    /// with a fast path for ASCII lines and a one-line cache.
    pub(super) fn line_col(&self, offset: u32) -> (u32, u32) {
        self.line_col_cached(&self.line_cache, offset)
    }

    /// [`Lowerer::line_col`] with the one-line cache `cache`: the line's start, end and
    /// 1-based number, and whether it is all ASCII (so a column is an offset, without
    /// scanning the line again for every lookup: `use`s of a body sit on one long line).
    pub(super) fn line_col_cached(
        &self,
        cache: &std::cell::Cell<LineCache>,
        offset: u32,
    ) -> (u32, u32) {
        let c = cache.get();
        let c = if c.start <= offset && offset <= c.end {
            c
        } else {
            // Usually one of the next few lines (objects come in order); otherwise a binary
            // search.
            let ahead =
                (c.line as usize..(c.line as usize + 4).min(self.src.line_count())).find(|&i| {
                    let r = self.src.line_range(i);
                    offset > c.end && r.start as u32 <= offset && offset <= r.end as u32
                });
            let i = ahead.unwrap_or_else(|| self.src.line_index(offset));
            let r = self.src.line_range(i);
            let ascii = self
                .src
                .bytes()
                .get(r.clone())
                .is_some_and(<[u8]>::is_ascii);
            let c = LineCache {
                start: r.start as u32,
                end: r.end as u32,
                line: u32::try_from(i + 1).unwrap_or(u32::MAX),
                ascii,
            };
            cache.set(c);
            c
        };
        // (An offset between lines, in a CRLF, is not in the line found: the general case.)
        if c.ascii && c.start <= offset && offset <= c.end {
            return (c.line, offset - c.start + 1);
        }
        match self.src.bytes().get(c.start as usize..offset as usize) {
            Some(p) if p.is_ascii() => (c.line, offset - c.start + 1),
            _ => {
                let lc = self.src.line_col(offset);
                (lc.line, lc.column)
            }
        }
    }

    pub(super) fn origin(&self, site: Site, frames: &Frames<'_>) -> Origin {
        let (line, column) = self.line_col(site.span.start);
        Origin {
            span: [site.span.start, site.span.end],
            line,
            column,
            expansion: site
                .frame
                .map_or_else(Expansion::new, |id| self.chain(id, frames)),
        }
    }

    /// The chain of `use` sites of frame `id` (`Frames::chain`, innermost first), built once
    /// per frame and shared by every origin in it: a macro body's objects share their
    /// frames, so no origin copies a site, and the line and column of each `use` (which sits
    /// on another line than the body, defeating `line_col`'s one-line cache) are looked up
    /// once.
    pub(super) fn chain(&self, id: FrameId, frames: &Frames<'_>) -> Expansion {
        let mut cache = self.frame_chains.borrow_mut();
        if let Some(Some(chain)) = cache.get(id.index()) {
            return chain.clone();
        }
        // The frames from `id` outwards up to the first one built already (parents point
        // strictly backwards, `Frames`' invariant, so this ends), then built outside in.
        let mut todo = std::mem::take(&mut *self.chain_scratch.borrow_mut());
        todo.clear();
        let mut next = Some(id);
        let mut outer = Expansion::new();
        while let Some(at) = next {
            if let Some(Some(chain)) = cache.get(at.index()) {
                outer = chain.clone();
                break;
            }
            let Some(f) = frames.get(at) else {
                break;
            };
            todo.push(at);
            next = f.parent.filter(|p| *p < at);
        }
        if cache.len() <= id.index() {
            cache.resize(id.index() + 1, None);
        }
        for &at in todo.iter().rev() {
            let Some(f) = frames.get(at) else {
                continue;
            };
            let (line, column) = self.line_col_cached(&self.use_line_cache, f.use_span.start);
            outer = Expansion::within(
                ExpansionSite {
                    name: self.macro_name(f),
                    span: [f.use_span.start, f.use_span.end],
                    line,
                    column,
                },
                &outer,
            );
            if let Some(slot) = cache.get_mut(at.index()) {
                *slot = Some(outer.clone());
            }
        }
        *self.chain_scratch.borrow_mut() = todo;
        outer
    }

    /// The name of the macro a frame expands, shared by every site of that macro (one
    /// string per `def`, not one per expansion).
    pub(super) fn macro_name(&self, f: &sdlc_expand::Frame<'_>) -> std::sync::Arc<str> {
        let mut names = self.macro_names.borrow_mut();
        // Most new frames expand the macro the previous one did: check it before hashing.
        if let Some((span, name)) = &names.last
            && *span == f.def_span
        {
            return name.clone();
        }
        let name = names
            .all
            .entry(f.def_span)
            .or_insert_with(|| f.name.into())
            .clone();
        names.last = Some((f.def_span, name.clone()));
        name
    }
}

#[cfg(test)]
mod tests {
    use super::super::Lowerer;
    use crate::Options;
    use sdlc_span::SourceFile;
    use std::path::Path;

    #[test]
    fn cached_line_col_agrees_with_the_source_file() {
        for text in [
            b"ab\r\ncube \xe2\x80\x93x\n\nsphere \x96 y\nlast".to_vec(),
            b"a\n".to_vec(),
            b"\n\n\nx\n".to_vec(),
        ] {
            check_line_col(text);
        }
    }

    fn check_line_col(text: Vec<u8>) {
        let src = SourceFile::new("t", text.clone());
        let l = Lowerer::new(&src, Path::new("."), &Options::default());
        // In order, backwards, and jumping about: the cache must never change the answer.
        let offsets: Vec<u32> = (0..=text.len() as u32)
            .chain((0..=text.len() as u32).rev())
            .chain([3, 20, 0, 9, 9, 27, 4])
            .collect();
        for o in offsets {
            let lc = src.line_col(o);
            assert_eq!(l.line_col(o), (lc.line, lc.column), "offset {o}");
        }
    }
}
