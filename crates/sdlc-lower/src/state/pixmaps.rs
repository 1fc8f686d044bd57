//! `makePixmap`, and at the end the pixmaps that objects use (SDL2009, SDL2010, SDL3007).

use super::meshes::unreadable_reason;
use super::{Lowerer, PixmapDef, Site};
use crate::material::whole;
use sdlc_diag::{Diagnostic, registry};
use sdlc_expand::Frames;
use sdlc_ir::Pixmap;
use sdlc_parser::ast::Command;
use sdlc_span::Span;

impl Lowerer<'_> {
    pub(super) fn make_pixmap(&mut self, cmd: &Command, site: Site, frames: &Frames<'_>) {
        let (Some(k), Some(arg)) = (cmd.args.first().and_then(|a| a.number()), cmd.args.get(1))
        else {
            return;
        };
        let Some(word) = arg.word(self.src.bytes()) else {
            return;
        };
        let slot = whole(k);
        if slot < 1 {
            let span = cmd.args.first().map_or(cmd.keyword_span, |a| a.span);
            let d = Diagnostic::new(
                registry::INVALID_COUNT,
                span,
                format!("pixmap slot {slot} cannot be used"),
            )
            .with_primary_label("slots start at 1")
            .with_note("`texture 0` means no texture and negative textures are solid ones, so only a slot of 1 or more can be used by `texture k`; the statement is ignored");
            self.report(d, site.frame, frames);
            return;
        }
        let path = self.base_dir.join(word);
        let mut missing = false;
        match std::fs::metadata(&path) {
            Ok(m) if m.is_file() => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && self.opts.allow_missing => {
                missing = true;
                let d = self.file_diagnostic(registry::MISSING_FILE_ALLOWED, arg.span, format!(
                        "pixmap file `{word}` is missing: a magenta and black checker stands in"
                    ), "no such file")
                .with_note(
                    "`--allow-missing` makes this a warning; without it, it is an error (SDL2009)",
                );
                self.report(d, site.frame, frames);
            }
            res => {
                let why = unreadable_reason(res);
                let d = self.file_diagnostic(
                    registry::PIXMAP_FILE_UNREADABLE,
                    arg.span,
                    format!("cannot read pixmap file `{word}`: {why}"),
                    "cannot be read",
                );
                let d = if why == "no such file" {
                    d.with_help("`--allow-missing` shows a missing pixmap as a magenta and black checker, with a warning")
                } else {
                    d
                };
                self.report(d, site.frame, frames);
            }
        }
        self.pixmaps.insert(
            slot,
            PixmapDef {
                missing,
                path: word.to_string(),
                site: Site {
                    span: cmd.keyword_span,
                    ..site
                },
            },
        );
    }

    pub(super) fn finish_pixmaps(&mut self, frames: &Frames<'_>) {
        let mut used: Vec<i32> = self
            .scene
            .materials
            .iter()
            .map(|m| m.texture)
            .filter(|&t| t > 0)
            .collect();
        used.sort_unstable();
        used.dedup();
        // Every slot a `texture` statement names needs a pixmap, whether or not an object
        // ends up with that texture; only the slots objects use go into the IR.
        let mut named: Vec<i32> = used
            .iter()
            .copied()
            .chain(self.texture_sites.keys().copied())
            .collect();
        named.sort_unstable();
        named.dedup();
        for &slot in &named {
            match self.pixmaps.get(&slot) {
                Some(p) if used.binary_search(&slot).is_ok() => self.scene.pixmaps.push(Pixmap {
                    slot: slot as u32,
                    path: p.path.clone(),
                    missing: p.missing,
                }),
                Some(_) => {}
                None => {
                    let site = self.texture_sites.get(&slot).copied().unwrap_or(Site {
                        span: Span::default(),
                        frame: None,
                    });
                    let d = Diagnostic::new(
                        registry::UNDEFINED_PIXMAP,
                        site.span,
                        format!("`texture {slot}` names a pixmap slot no `makePixmap` fills"),
                    )
                    .with_primary_label("no pixmap in this slot")
                    .with_help(format!("load an image with `makePixmap {slot} FILE`"));
                    self.report(d, site.frame, frames);
                }
            }
        }
        let unused: Vec<(i32, Site)> = self
            .pixmaps
            .iter()
            .filter(|(k, _)| used.binary_search(k).is_err())
            .map(|(k, p)| (*k, p.site))
            .collect();
        for (slot, site) in unused {
            let d = Diagnostic::new(
                registry::UNUSED_PIXMAP,
                site.span,
                format!("pixmap {slot} is never used"),
            )
            .with_primary_label("no object has this texture")
            .with_note("the pixmap is left out of the IR")
            .with_help(format!(
                "remove the `makePixmap`, or give an object `texture {slot}`"
            ));
            self.report(d, site.frame, frames);
        }
    }
}
