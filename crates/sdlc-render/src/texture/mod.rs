//! Textures: the factor that multiplies an object's ambient and diffuse colours
//! (docs/language.md §4.5).
//!
//! - `texture 0` (and any code without a meaning: -4, -5, …): no texture, factor (1, 1, 1).
//! - `texture -1`, `-2`, `-3`: the solid textures [`solid::checkerboard`], [`solid::wood`],
//!   [`solid::marble`] (their doc comments list every parameter and its default), evaluated at
//!   the object-space hit point, so they move with the object.
//! - `texture k`, k > 0: the pixmap loaded by `makePixmap k`, sampled at the surface's (u, v)
//!   (see [`Pixmap::sample`]); (1, 1, 1) if slot k holds no pixmap. `parameters` are unused.
//!
//! Pixmaps are decoded with the `image` crate from their content (not their extension):
//! 24-bit BMP (Hill's format), PNG and PPM (binary P6 and ASCII P3). Byte values map linearly
//! to [0, 1] (no sRGB decoding, as in Hill's code). An image wider or taller than
//! [`PixmapLimits::max_side`] pixels or with more than [`PixmapLimits::max_pixels`] pixels
//! (by default [`MAX_SIDE`] and [`MAX_PIXELS`]; `--max-pixmap-side` and
//! `--max-pixmap-pixels` on the command line) is refused (SDL5003) from its header, before
//! anything is decoded.

pub(crate) mod adapter;
mod backdrop;
pub mod solid;
#[cfg(test)]
mod tests;

pub use backdrop::Backdrop;
use glam::{DVec2, DVec3};
use sdlc_diag::{Diagnostic, registry};
use sdlc_span::Span;
use std::path::Path;

/// The largest width or height of a pixmap, by default.
pub const MAX_SIDE: u32 = 16_384;
/// The most pixels a pixmap may have, by default (2²⁶, 192 MiB as RGB bytes).
pub const MAX_PIXELS: u64 = 1 << 26;

/// The size limits of a pixmap (SDL5003 above them), checked from the file's header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixmapLimits {
    /// The largest width or height (`--max-pixmap-side`).
    pub max_side: u32,
    /// The most pixels, width × height (`--max-pixmap-pixels`).
    pub max_pixels: u64,
}

impl Default for PixmapLimits {
    fn default() -> Self {
        PixmapLimits {
            max_side: MAX_SIDE,
            max_pixels: MAX_PIXELS,
        }
    }
}

impl PixmapLimits {
    fn admit(&self, width: u32, height: u32) -> bool {
        width <= self.max_side
            && height <= self.max_side
            && u64::from(width) * u64::from(height) <= self.max_pixels
    }
}

/// Every pixmap of a scene, by slot.
#[derive(Clone, Debug, Default)]
pub struct Textures {
    /// Sorted by slot, one entry per slot (a later `makePixmap` of a slot wins).
    pixmaps: Vec<(u32, Pixmap)>,
}

/// A decoded image: RGB bytes, row 0 at the top.
#[derive(Clone, Debug)]
pub struct Pixmap {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Textures {
    /// Loads every pixmap of `scene` (paths relative to `base_dir`) under the default
    /// [`PixmapLimits`]. All failures are reported, each naming its file: SDL2009 for a file
    /// that cannot be read, SDL5001 for one that cannot be decoded, SDL5003 for one over the
    /// size limit.
    pub fn load(scene: &sdlc_ir::Scene, base_dir: &Path) -> Result<Textures, Vec<Diagnostic>> {
        Self::load_within(scene, base_dir, &PixmapLimits::default())
    }

    /// [`Textures::load`] under `limits`.
    pub fn load_within(
        scene: &sdlc_ir::Scene,
        base_dir: &Path,
        limits: &PixmapLimits,
    ) -> Result<Textures, Vec<Diagnostic>> {
        let mut pixmaps: Vec<(u32, Pixmap)> = Vec::new();
        let mut errors = Vec::new();
        for pm in &scene.pixmaps {
            let loaded = if pm.missing {
                Ok(Pixmap::placeholder())
            } else {
                Pixmap::load(&base_dir.join(&pm.path), &pm.path, limits)
            };
            match loaded {
                Ok(img) => {
                    pixmaps.retain(|(slot, _)| *slot != pm.slot);
                    pixmaps.push((pm.slot, img));
                }
                Err(d) => errors.push(*d),
            }
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        pixmaps.sort_by_key(|(slot, _)| *slot);
        Ok(Textures { pixmaps })
    }

    /// The pixmap in `slot`, if one was loaded.
    pub fn pixmap(&self, slot: u32) -> Option<&Pixmap> {
        let i = self.pixmaps.binary_search_by_key(&slot, |(s, _)| *s).ok()?;
        self.pixmaps.get(i).map(|(_, p)| p)
    }

    /// The factor multiplying `material`'s ambient and diffuse colours at the object-space
    /// point `p_obj` with surface coordinates `uv`.
    pub fn eval(&self, material: &sdlc_ir::Material, p_obj: DVec3, uv: DVec2) -> DVec3 {
        let params = &material.parameters;
        match material.texture {
            -1 => DVec3::splat(solid::checkerboard(p_obj, params)),
            -2 => DVec3::splat(solid::wood(p_obj, params)),
            -3 => DVec3::splat(solid::marble(p_obj, params)),
            k if k > 0 => self.pixmap(k as u32).map_or(DVec3::ONE, |pm| pm.sample(uv)),
            _ => DVec3::ONE,
        }
    }
}

impl Pixmap {
    /// The stand-in for a pixmap file that was missing under `--allow-missing`: a checker of
    /// 8 by 8 magenta and black squares (Blender's convention), conspicuous on purpose.
    pub fn placeholder() -> Pixmap {
        const SIDE: u32 = 64;
        let mut rgb = Vec::with_capacity((SIDE * SIDE * 3) as usize);
        for y in 0..SIDE {
            for x in 0..SIDE {
                let on = ((x / 8) + (y / 8)) % 2 == 0;
                rgb.extend_from_slice(if on { &[255, 0, 255] } else { &[0, 0, 0] });
            }
        }
        Pixmap {
            width: SIDE,
            height: SIDE,
            rgb,
        }
    }

    /// Builds a pixmap from RGB bytes (row 0 at the top); `None` unless the sizes agree and
    /// are within the default limits.
    pub fn from_rgb(width: u32, height: u32, rgb: Vec<u8>) -> Option<Pixmap> {
        Self::from_rgb_within(width, height, rgb, &PixmapLimits::default())
    }

    /// [`Pixmap::from_rgb`] under `limits`.
    pub fn from_rgb_within(
        width: u32,
        height: u32,
        rgb: Vec<u8>,
        limits: &PixmapLimits,
    ) -> Option<Pixmap> {
        let pixels = u64::from(width) * u64::from(height);
        let ok = width > 0
            && height > 0
            && limits.admit(width, height)
            && rgb.len() as u64 == 3 * pixels;
        ok.then_some(Pixmap { width, height, rgb })
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Reads `path` (`shown` is the name used in messages).
    fn load(path: &Path, shown: &str, limits: &PixmapLimits) -> Result<Pixmap, Box<Diagnostic>> {
        // A message stays on one line whatever the IR's path holds.
        let escaped;
        let shown = if shown.contains(char::is_control) {
            escaped = shown.escape_debug().to_string();
            escaped.as_str()
        } else {
            shown
        };
        let decode_error = |why: String| {
            Box::new(
                Diagnostic::new(
                    registry::PIXMAP_DECODE,
                    Span::default(),
                    format!("cannot decode pixmap `{shown}`: {}", diagnostic_style(&why)),
                )
                .with_note(format!("the file is `{}`", path.display()))
                .with_help("`makePixmap` reads 24-bit BMP, PNG and PPM (P3 or P6) images"),
            )
        };
        let open = || {
            image::ImageReader::open(path)
                .and_then(|r| r.with_guessed_format())
                .map_err(|e| unreadable(path, shown, &e))
        };
        // The header first: refuse a huge image before allocating for it.
        let (w, h) = open()?
            .into_dimensions()
            .map_err(|e| decode_error(e.to_string()))?;
        if !limits.admit(w, h) {
            let pixels = u64::from(w) * u64::from(h);
            let (message, flag) = if w > limits.max_side || h > limits.max_side {
                (
                    format!(
                        "pixmap `{shown}` is {w}×{h} pixels, above the `--max-pixmap-side` \
                         limit of {} pixels a side",
                        limits.max_side
                    ),
                    "--max-pixmap-side",
                )
            } else {
                (
                    format!(
                        "pixmap `{shown}` is {w}×{h} = {pixels} pixels, above the \
                         `--max-pixmap-pixels` limit of {} pixels",
                        limits.max_pixels
                    ),
                    "--max-pixmap-pixels",
                )
            };
            return Err(Box::new(
                Diagnostic::new(registry::PIXMAP_TOO_LARGE, Span::default(), message)
                    .with_note(format!("the file is `{}`", path.display()))
                    .with_help(format!(
                        "scale the image down, or raise the limit with `{flag}` if it is \
                         meant to be this large"
                    )),
            ));
        }
        let mut reader = open()?;
        let mut decode_limits = image::Limits::default();
        decode_limits.max_image_width = Some(limits.max_side);
        decode_limits.max_image_height = Some(limits.max_side);
        // Room for the widest decoded form (16-bit RGBA) of the largest allowed image.
        decode_limits.max_alloc = Some(limits.max_pixels.saturating_mul(8));
        reader.limits(decode_limits);
        let img = reader.decode().map_err(|e| decode_error(e.to_string()))?;
        let rgb = img.into_rgb8();
        let (w, h) = rgb.dimensions();
        Pixmap::from_rgb_within(w, h, rgb.into_raw(), limits)
            .ok_or_else(|| decode_error("the decoded size disagrees with the header".into()))
    }

    /// Bilinear sample at (u, v): texel centres at ((i + ½)/w, (j + ½)/h), v = 0 at the
    /// bottom row and v = 1 at the top. u wraps around (it is the angle of the round shapes'
    /// mappings); v is clamped to the first and last rows. A non-finite coordinate reads 0.
    pub fn sample(&self, uv: DVec2) -> DVec3 {
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let u = if uv.x.is_finite() { uv.x } else { 0.0 };
        let v = if uv.y.is_finite() { uv.y } else { 0.0 };
        let x = u.rem_euclid(1.0) * w - 0.5;
        let y = ((1.0 - v) * h - 0.5).clamp(0.0, h - 1.0);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let wrap = |i: f64| i.rem_euclid(w) as u32;
        let (xa, xb) = (wrap(x0), wrap(x0 + 1.0));
        let ya = y0 as u32;
        let yb = (ya + 1).min(self.height - 1);
        let top = self.texel(xa, ya).lerp(self.texel(xb, ya), fx);
        let bottom = self.texel(xa, yb).lerp(self.texel(xb, yb), fx);
        top.lerp(bottom, fy)
    }

    /// The colour of pixel (x, y), row 0 at the top, in [0, 1].
    pub fn texel(&self, x: u32, y: u32) -> DVec3 {
        let i = 3 * (y as usize * self.width as usize + x as usize);
        match self.rgb.get(i..i + 3) {
            Some(&[r, g, b]) => DVec3::new(f64::from(r), f64::from(g), f64::from(b)) / 255.0,
            _ => DVec3::ZERO,
        }
    }
}

/// SDL2009 for a pixmap file that cannot be opened or read (missing, a directory, no
/// permission): the same code as the lowering's, not SDL5001's "cannot decode".
fn unreadable(path: &Path, shown: &str, e: &std::io::Error) -> Box<Diagnostic> {
    let why = match e.kind() {
        std::io::ErrorKind::NotFound => "no such file or directory".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => diagnostic_style(&e.to_string()),
    };
    Box::new(
        Diagnostic::new(
            registry::PIXMAP_FILE_UNREADABLE,
            Span::default(),
            format!("cannot read pixmap file `{shown}`: {why}"),
        )
        .with_note(format!("the file is `{}`", path.display())),
    )
}

/// A decoder's or the OS's message in the diagnostic style: lowercase first letter, no
/// `(os error N)`, no full stop.
fn diagnostic_style(why: &str) -> String {
    let why = why.find(" (os error").map_or(why, |i| &why[..i]).trim();
    let why = why.strip_suffix('.').unwrap_or(why);
    let mut chars = why.chars();
    match chars.next() {
        // Keep an acronym (`BMP`, `PNG`) as it is.
        Some(c) if !chars.clone().next().is_some_and(char::is_uppercase) => {
            c.to_lowercase().chain(chars).collect()
        }
        _ => why.to_string(),
    }
}
