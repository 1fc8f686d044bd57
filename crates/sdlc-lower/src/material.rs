//! The current material: the material statements of docs/language.md §2.3 and their value checks
//! (§6: a negative colour component, `specularExponent` < 0 or `speedOfLight` <= 0 is an
//! error and the statement is ignored; `transparency` or `reflectivity` outside [0, 1] is a
//! warning and the value is kept).

use sdlc_diag::{Diagnostic, registry};
use sdlc_ir::Material;
use sdlc_parser::Keyword;
use sdlc_parser::ast::Command;

/// A whole number argument, truncated toward zero (as Hill's parser did) and clamped to i32.
pub fn whole(v: f64) -> i32 {
    v.trunc().clamp(i32::MIN as f64, i32::MAX as f64) as i32
}

/// The first `N` numeric arguments (the parser checked the signature; a command without its
/// numbers is an error node it already reported, so `None` just skips it).
pub fn numbers<const N: usize>(cmd: &Command) -> Option<[f64; N]> {
    let mut out = [0.0; N];
    for (i, o) in out.iter_mut().enumerate() {
        *o = cmd.args.get(i)?.number()?;
    }
    Some(out)
}

/// Applies a material statement to `cm`. Returns `false` if `cmd` is not one.
pub fn apply(cm: &mut Material, cmd: &Command, diags: &mut Vec<Diagnostic>) -> bool {
    let colour = |diags: &mut Vec<Diagnostic>| -> Option<[f64; 3]> {
        let c = numbers::<3>(cmd)?;
        let mut ok = true;
        for (i, v) in c.iter().enumerate() {
            if *v < 0.0 {
                ok = false;
                let span = cmd.args.get(i).map_or(cmd.keyword_span, |a| a.span);
                diags.push(
                    Diagnostic::new(
                        registry::INVALID_MATERIAL_VALUE,
                        span,
                        format!("negative colour component in `{}`", cmd.keyword.name()),
                    )
                    .with_primary_label("must be 0 or more")
                    .with_note("the statement is ignored")
                    .with_help("colour components are intensities from 0 up"),
                );
            }
        }
        ok.then_some(c)
    };
    let one = || numbers::<1>(cmd).map(|[v]| v);
    let arg_span = || cmd.args.first().map_or(cmd.keyword_span, |a| a.span);
    match cmd.keyword {
        Keyword::Ambient => {
            if let Some(c) = colour(diags) {
                cm.ambient = c;
            }
        }
        Keyword::Diffuse => {
            if let Some(c) = colour(diags) {
                cm.diffuse = c;
            }
        }
        Keyword::Specular => {
            if let Some(c) = colour(diags) {
                cm.specular = c;
            }
        }
        Keyword::Emissive => {
            if let Some(c) = colour(diags) {
                cm.emissive = c;
            }
        }
        Keyword::SpecularExponent => {
            if let Some(v) = one() {
                if v < 0.0 {
                    diags.push(
                        Diagnostic::new(
                            registry::INVALID_MATERIAL_VALUE,
                            arg_span(),
                            "negative `specularExponent`",
                        )
                        .with_primary_label("must be 0 or more")
                        .with_note("the statement is ignored"),
                    );
                } else {
                    cm.specular_exponent = v;
                }
            }
        }
        Keyword::SpecularFraction => {
            if let Some(v) = one() {
                cm.specular_fraction = v;
            }
        }
        Keyword::SurfaceRoughness => {
            if let Some(v) = one() {
                cm.surface_roughness = v;
            }
        }
        Keyword::SpeedOfLight => {
            if let Some(v) = one() {
                if v <= 0.0 {
                    diags.push(
                        Diagnostic::new(
                            registry::INVALID_MATERIAL_VALUE,
                            arg_span(),
                            "`speedOfLight` must be positive",
                        )
                        .with_primary_label("must be more than 0")
                        .with_note("the statement is ignored")
                        .with_help("the speed of light relative to air: glass is about 0.67"),
                    );
                } else {
                    cm.speed_of_light = v;
                }
            }
        }
        Keyword::Transparency | Keyword::Reflectivity => {
            if let Some(v) = one() {
                if !(0.0..=1.0).contains(&v) {
                    diags.push(
                        Diagnostic::new(
                            registry::MATERIAL_OUT_OF_RANGE,
                            arg_span(),
                            format!("`{}` {v} is outside [0, 1]", cmd.keyword.name()),
                        )
                        .with_primary_label("expected a fraction from 0 to 1")
                        .with_note(
                            "the value is used as written; the surface will gain or lose energy",
                        ),
                    );
                }
                if cmd.keyword == Keyword::Transparency {
                    cm.transparency = v;
                } else {
                    cm.reflectivity = v;
                }
            }
        }
        Keyword::Texture | Keyword::TextureType => {
            if let Some(v) = one() {
                cm.texture = whole(v);
            }
        }
        Keyword::Parameters => {
            // args[0] is the count (checked against the numbers by the parser).
            cm.parameters = cmd.args.iter().skip(1).filter_map(|a| a.number()).collect();
        }
        Keyword::DefaultMaterials => *cm = Material::default(),
        _ => return false,
    }
    true
}
