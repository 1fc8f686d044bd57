//! Scene settings statements that need checks: `light` and `camera`.

use super::{Lowerer, Site};
use crate::material::{numbers, whole};
use sdlc_diag::{Diagnostic, registry};
use sdlc_expand::Frames;
use sdlc_ir::{Camera, Light};
use sdlc_parser::Keyword;
use sdlc_parser::ast::Command;

impl Lowerer<'_> {
    pub(super) fn light(&mut self, cmd: &Command, site: Site, frames: &Frames<'_>) {
        let Some([x, y, z, r, g, b]) = numbers::<6>(cmd) else {
            return;
        };
        if !self.ct().is_identity() {
            let d = Diagnostic::new(
                registry::LIGHT_UNDER_TRANSFORM,
                cmd.keyword_span,
                "`light` under a transformation",
            )
            .with_primary_label("this light stays at the position written")
            .with_note(
                "lights are in world coordinates: the current transformation does not move them",
            )
            .with_help(
                "write the light's world position, or move the `light` before the transforms",
            );
            self.report(d, site.frame, frames);
        }
        self.scene.lights.push(Light {
            position: [x, y, z],
            color: [r, g, b],
        });
        if self.opts.origins {
            let o = self.origin(site, frames);
            self.scene.origins.lights.push(o);
        }
    }

    pub(super) fn camera(&mut self, cmd: &Command, site: Site, frames: &Frames<'_>) {
        let Some(v) = numbers::<10>(cmd) else {
            return;
        };
        if let Some(first) = self.camera {
            let d = Diagnostic::new(
                registry::DUPLICATE_CAMERA,
                cmd.keyword_span,
                "a second `camera`",
            )
            .with_primary_label("this camera is ignored")
            .with_label(first, "the first `camera` is here")
            .with_help("remove one of the two `camera` statements");
            self.report(d, site.frame, frames);
            return;
        }
        self.camera = Some(cmd.keyword_span);
        let eye = [v[0], v[1], v[2]];
        let look = [v[3], v[4], v[5]];
        let up = [v[6], v[7], v[8]];
        let angle = v[9];
        let camera = Camera {
            eye,
            look,
            up,
            view_angle: angle,
        };
        let mut ok = true;
        if !(angle > 0.0 && angle < 180.0) {
            ok = false;
            let d = invalid_setting(
                cmd,
                9,
                format!("camera view angle {angle} is outside (0, 180)"),
            )
            .with_primary_label("expected an angle in degrees between 0 and 180");
            self.report(d, site.frame, frames);
        }
        if let Some(p) = camera.degeneracy() {
            ok = false;
            let d = Diagnostic::new(registry::DEGENERATE_CAMERA, site.span, "degenerate camera")
                .with_primary_label(p)
                .with_note("the default camera is used")
                .with_help("the camera needs an eye, a different look-at point and an up vector that is not along the line between them");
            self.report(d, site.frame, frames);
        }
        if ok {
            self.scene.settings.camera = camera;
        }
    }
}

/// SDL2014 at argument `arg` (or the keyword); the statement is ignored.
pub(super) fn invalid_setting(cmd: &Command, arg: usize, msg: String) -> Diagnostic {
    let span = cmd.args.get(arg).map_or(cmd.keyword_span, |a| a.span);
    Diagnostic::new(registry::INVALID_SETTING, span, msg).with_note("the statement is ignored")
}

impl Lowerer<'_> {
    /// The scene settings of docs/language.md §2.1 (other than lights and the camera).
    pub(super) fn setting(&mut self, kw: Keyword, cmd: &Command, site: Site, frames: &Frames<'_>) {
        match kw {
            Keyword::Background => {
                if let Some(c) = numbers::<3>(cmd) {
                    self.scene.settings.background = c;
                }
            }
            Keyword::GlobalAmbient => {
                if let Some(c) = numbers::<3>(cmd) {
                    self.scene.settings.global_ambient = c;
                }
            }
            Keyword::MinReflectivity | Keyword::MinTransparency => {
                let Some([v]) = numbers::<1>(cmd) else {
                    return;
                };
                if v < 0.0 {
                    let d = invalid_setting(cmd, 0, format!("negative `{}`", kw.name()))
                        .with_primary_label("must be 0 or more");
                    self.report(d, site.frame, frames);
                } else if kw == Keyword::MinReflectivity {
                    self.scene.settings.min_reflectivity = v;
                } else {
                    self.scene.settings.min_transparency = v;
                }
            }
            Keyword::MaxRecursionDepth => {
                let Some([v]) = numbers::<1>(cmd) else {
                    return;
                };
                let n = whole(v);
                let max = sdlc_ir::MAX_RECURSION_DEPTH;
                if n < 0 || n as u32 > max {
                    let d = invalid_setting(
                        cmd,
                        0,
                        format!("`maxRecursionDepth` {n} is outside 0 to {max}"),
                    )
                    .with_primary_label(format!("expected 0 to {max}"));
                    self.report(d, site.frame, frames);
                } else {
                    self.scene.settings.max_recursion_depth = n as u32;
                }
            }
            _ => {}
        }
    }
}
