//! The student dialects' statements (docs/language.md §6), lowered to today's IR shapes and
//! meshes: the renderer knows no dialects.

use super::meshes::{io_reason, read_capped, unreadable_reason};
use super::{Lowerer, Site};
use crate::affine::Affine;
use crate::extrude::{self, ProfileError};
use crate::material::numbers;
use sdlc_diag::{Diagnostic, registry};
use sdlc_expand::Frames;
use sdlc_ir::{BoolOp, Idx, Shape};
use sdlc_parser::ast::Command;

impl Lowerer<'_> {
    /// `extrude FILE` (ECE 660): the profile's prism as a mesh, one per file.
    pub(super) fn extrude(&mut self, cmd: &Command, site: Site, frames: &Frames<'_>) {
        let Some(arg) = cmd.args.first() else {
            return;
        };
        let Some(word) = arg.word(self.src.bytes()) else {
            return;
        };
        let path = self.base_dir.join(word);
        let key = path.with_extension(format!(
            "{}#extrude",
            path.extension().and_then(|e| e.to_str()).unwrap_or("")
        ));
        if let Some(&used) = self.meshes.get(&key) {
            if let super::meshes::MeshUse::Mesh(i) = used {
                self.primitive(Shape::Mesh(i), site, frames);
            } else {
                self.missing_object(word, site, frames);
            }
            return;
        }
        let limits = self.opts.mesh;
        let bytes = match std::fs::metadata(&path) {
            Ok(m) if m.is_dir() => Err("it is a directory".to_string()),
            Ok(m) if !m.is_file() => Err("it is not a regular file".to_string()),
            Ok(_) => read_capped(&path, limits.max_bytes),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && self.opts.allow_missing => {
                let d = self.file_diagnostic(registry::MISSING_FILE_ALLOWED, arg.span, format!("extrude profile `{word}` is missing: its objects are left out"), "no such file")
                .with_note(
                    "as the operand of a boolean the object stays, as an empty mesh, so the \
                     boolean keeps its operands",
                )
                .with_note(
                    "`--allow-missing` makes this a warning; without it, it is an error (SDL2016)",
                );
                self.report(d, site.frame, frames);
                self.meshes.insert(key, super::meshes::MeshUse::Missing);
                self.missing_object(word, site, frames);
                return;
            }
            Err(e) => Err(io_reason(&e)),
        };
        let built = bytes.map_err(|why| {
            let help = (why == "no such file").then_some(
                "`--allow-missing` leaves objects with missing files out, with a warning",
            );
            (format!("cannot read extrude profile `{word}`: {why}"), help)
        });
        let built = built.and_then(|b| {
            extrude::mesh(word, &b, limits.max_vertices).map_err(|e| match e {
                ProfileError::Format(m) => {
                    (format!("malformed extrude profile `{word}`: {m}"), None)
                }
                ProfileError::TooLarge(m) => {
                    (format!("extrude profile `{word}` is too large: {m}"), None)
                }
            })
        });
        match built {
            Ok(mesh) => {
                let idx = Idx::next(&self.scene.meshes);
                self.scene.meshes.push(mesh);
                self.meshes.insert(key, super::meshes::MeshUse::Mesh(idx));
                self.primitive(Shape::Mesh(idx), site, frames);
            }
            Err((message, help)) => {
                let mut d = Diagnostic::new(registry::EXTRUDE_PROFILE, arg.span, message)
                    .with_primary_label("no prism is made from this file")
                    .with_note("a profile holds a whole-number count n, then n points `x y`; points 2k and 2k+1 are swept along z by 3 into one cross-section")
                    .with_note(format!(
                        "paths are relative to the scene file's directory, here `{}`",
                        self.base_dir.display()
                    ));
                if let Some(h) = help {
                    d = d.with_help(h);
                }
                self.report(d, site.frame, frames);
            }
        }
    }

    /// `taperedTube s t` (ECE 661): the tapered cylinder `s` minus a bore `t` narrower all
    /// along, open at both ends: `difference` of two tapered cylinders.
    pub(super) fn tapered_tube(&mut self, cmd: &Command, site: Site, frames: &Frames<'_>) {
        let Some([s, t]) = numbers::<2>(cmd) else {
            return;
        };
        let valid = s >= 0.0 && t > 0.0 && t < 1.0 && t < s;
        if !valid {
            let span = match (cmd.args.first(), cmd.args.get(1)) {
                (Some(a), Some(b)) => a.span.to(b.span),
                _ => cmd.keyword_span,
            };
            let d = Diagnostic::new(
                registry::INVALID_SHAPE_ARGUMENT,
                span,
                format!("`taperedTube {s} {t}` describes no tube"),
            )
            .with_primary_label("the wall thickness must be above 0 and below both radii (1 and s)")
            .with_note("the statement makes no object")
            .with_help("for a solid tapered cylinder, write `taperedCylinder s`");
            self.report(d, site.frame, frames);
            return;
        }
        if self.booleans.depth() >= self.opts.max_csg_depth {
            // Too deep for one more boolean (reported at the booleans themselves): the outer
            // wall alone.
            self.primitive(Shape::TaperedCylinder(s), site, frames);
            return;
        }
        // The bore's wall runs parallel to the outer one, `t` inside it: radius 1 - t at z = 0
        // to s - t at z = 1, extended a little past both ends so that no surface of the
        // difference coincides with the outer caps.
        let slope = s - 1.0;
        let delta = 0.01 * (1.0f64).min(s - t).min(1.0 - t) / slope.abs().max(1.0);
        let r0 = (1.0 - t) - slope * delta;
        let r1 = (s - t) + slope * delta;
        let bore =
            Affine::translation(0.0, 0.0, -delta).then(&Affine::scaling(r0, r0, 1.0 + 2.0 * delta));
        self.booleans
            .open(BoolOp::Difference, cmd.keyword_span, site.frame);
        self.primitive(Shape::TaperedCylinder(s), site, frames);
        let (saved, saved_idx) = (self.stack.last().copied(), self.ct_idx);
        let inner = self.ct().then(&bore);
        self.set_ct(super::transforms::Level::unknown(inner));
        self.primitive(Shape::TaperedCylinder(r1 / r0), site, frames);
        if let (Some(top), Some(level)) = (saved, self.stack.last_mut()) {
            *level = top;
        }
        self.ct_idx = saved_idx;
    }

    /// `texturedCube a b c d e f` (ECE 660): the cube, with the current material; the six
    /// OpenGL texture names mean nothing outside the student program (SDL3013).
    pub(super) fn textured_cube(&mut self, cmd: &Command, site: Site, frames: &Frames<'_>) {
        let d = Diagnostic::new(
            registry::EXTENSION_PARTLY_SUPPORTED,
            cmd.keyword_span,
            "`texturedCube` is drawn as a plain `cube`",
        )
        .with_primary_label("its six texture names are ignored")
        .with_note("they are OpenGL texture names bound by the student program; the cube takes the current material, texture included");
        self.report(d, site.frame, frames);
        self.primitive(Shape::Cube, site, frames);
    }

    /// `backgroundImage FILE` (ECE 661): the file must exist; the renderer draws it behind the
    /// primary rays that hit nothing (docs/language.md §6.2).
    pub(super) fn background_image(&mut self, cmd: &Command, site: Site, frames: &Frames<'_>) {
        let Some(arg) = cmd.args.first() else {
            return;
        };
        let Some(word) = arg.word(self.src.bytes()) else {
            return;
        };
        let path = self.base_dir.join(word);
        match std::fs::metadata(&path) {
            Ok(m) if m.is_file() => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && self.opts.allow_missing => {
                let d = Diagnostic::new(
                    registry::MISSING_FILE_ALLOWED,
                    arg.span,
                    format!("background image `{word}` is missing: it is ignored"),
                )
                .with_primary_label("no such file")
                .with_note(
                    "`--allow-missing` makes this a warning; without it, it is an error (SDL2009)",
                );
                self.report(d, site.frame, frames);
                return;
            }
            res => {
                let why = unreadable_reason(res);
                let d = self.file_diagnostic(
                    registry::PIXMAP_FILE_UNREADABLE,
                    arg.span,
                    format!("cannot read background image `{word}`: {why}"),
                    "cannot be read",
                );
                self.report(d, site.frame, frames);
                return;
            }
        }
        // A later `backgroundImage` replaces an earlier one, as in the student program.
        self.scene.settings.background_image = Some(word.to_string());
    }
}

#[cfg(test)]
mod tests {
    use crate::{Options, compile_with};
    use sdlc_ir::{BoolOp, Node, Shape};
    use sdlc_parser::Dialect;
    use sdlc_span::SourceMap;
    use std::path::Path;

    fn lower(src: &str, dialect: Dialect) -> (sdlc_ir::Scene, Vec<sdlc_diag::Diagnostic>) {
        let mut sources = SourceMap::new();
        let file = sources.add("t.sdl", src.as_bytes().to_vec());
        let opts = Options {
            dialect,
            ..Options::default()
        };
        compile_with(&sources, file, Path::new("/nonexistent"), &opts)
    }

    #[test]
    fn a_tapered_tube_is_a_difference_of_two_tapered_cylinders() {
        let (s, d) = lower("taperedTube 0.5 0.1", Dialect::Ece661);
        assert!(d.is_empty(), "{d:?}");
        assert_eq!(s.objects.len(), 1);
        let Node::Boolean { op, left, right } = &s.nodes[s.objects[0].index()] else {
            panic!("{:?}", s.nodes)
        };
        assert_eq!(*op, BoolOp::Difference);
        let cyl = |i: usize| match &s.nodes[i] {
            Node::Primitive {
                shape: Shape::TaperedCylinder(r),
                transform,
                ..
            } => (*r, s.transforms[transform.index()].0),
            n => panic!("{n:?}"),
        };
        let (outer, t_outer) = cyl(left.index());
        let (inner, t_inner) = cyl(right.index());
        assert_eq!(outer, 0.5);
        assert_eq!(t_outer, sdlc_ir::Transform::IDENTITY.0);
        // The bore: radius 1 - t at z = 0 and s - t at z = 1, on a line through both.
        let (r0, zs, z0) = (t_inner[0], t_inner[10], t_inner[11]);
        let radius_at = |z: f64| r0 * (1.0 + (inner - 1.0) * (z - z0) / zs);
        assert!((radius_at(0.0) - 0.9).abs() < 1e-12, "{}", radius_at(0.0));
        assert!((radius_at(1.0) - 0.4).abs() < 1e-12, "{}", radius_at(1.0));
        assert!(z0 < 0.0 && z0 + zs > 1.0, "the bore reaches past both ends");
    }

    #[test]
    fn a_tube_thicker_than_its_radius_is_an_error_and_no_object() {
        for src in [
            "taperedTube 0.5 0.6",
            "taperedTube 1 0",
            "taperedTube -1 0.1",
        ] {
            let (s, d) = lower(src, Dialect::Ece661);
            assert_eq!(s.objects.len(), 0, "{src}");
            assert_eq!(d.len(), 1, "{src}: {d:?}");
            assert_eq!(d[0].code, sdlc_diag::registry::INVALID_SHAPE_ARGUMENT);
        }
    }
}
