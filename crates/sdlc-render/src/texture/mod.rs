//! Textures: the factor that multiplies an object's ambient and diffuse colours (SDL.md §5.5).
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
//! [`MAX_SIDE`] pixels or with more than [`MAX_PIXELS`] pixels is refused (SDL5003) from its
//! header, before anything is decoded.

pub mod solid;
#[cfg(test)]
mod tests;

use glam::{DVec2, DVec3};
use sdlc_diag::{Diagnostic, registry};
use sdlc_span::Span;
use std::path::Path;

/// The largest width or height of a pixmap.
pub const MAX_SIDE: u32 = 16_384;
/// The most pixels a pixmap may have (2²⁶, 192 MiB as RGB bytes).
pub const MAX_PIXELS: u64 = 1 << 26;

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
    /// Loads every pixmap of `scene` (paths relative to `base_dir`). All failures are
    /// reported, each naming its file: SDL5001 for a file that cannot be read or decoded,
    /// SDL5003 for one over the size limit.
    pub fn load(scene: &sdlc_ir::Scene, base_dir: &Path) -> Result<Textures, Vec<Diagnostic>> {
        let mut pixmaps: Vec<(u32, Pixmap)> = Vec::new();
        let mut errors = Vec::new();
        for pm in &scene.pixmaps {
            match Pixmap::load(&base_dir.join(&pm.path), &pm.path) {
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
    /// Builds a pixmap from RGB bytes (row 0 at the top); `None` unless the sizes agree and
    /// are within the limits.
    pub fn from_rgb(width: u32, height: u32, rgb: Vec<u8>) -> Option<Pixmap> {
        let pixels = u64::from(width) * u64::from(height);
        let ok = width > 0
            && height > 0
            && width <= MAX_SIDE
            && height <= MAX_SIDE
            && pixels <= MAX_PIXELS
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
    fn load(path: &Path, shown: &str) -> Result<Pixmap, Box<Diagnostic>> {
        let decode_error = |why: String| {
            Box::new(
                Diagnostic::new(
                    registry::PIXMAP_DECODE,
                    Span::default(),
                    format!("cannot decode pixmap `{shown}`: {why}"),
                )
                .with_note(format!("the file is `{}`", path.display()))
                .with_help("`makePixmap` reads 24-bit BMP, PNG and PPM (P3 or P6) images"),
            )
        };
        let open = || {
            image::ImageReader::open(path)
                .and_then(|r| r.with_guessed_format())
                .map_err(|e| decode_error(e.to_string()))
        };
        // The header first: refuse a huge image before allocating for it.
        let (w, h) = open()?
            .into_dimensions()
            .map_err(|e| decode_error(e.to_string()))?;
        let pixels = u64::from(w) * u64::from(h);
        if w > MAX_SIDE || h > MAX_SIDE || pixels > MAX_PIXELS {
            return Err(Box::new(
                Diagnostic::new(
                    registry::PIXMAP_TOO_LARGE,
                    Span::default(),
                    format!(
                        "pixmap `{shown}` is {w}×{h} pixels, above the limit of \
                         {MAX_SIDE} pixels a side and {MAX_PIXELS} pixels in all"
                    ),
                )
                .with_note(format!("the file is `{}`", path.display()))
                .with_help("scale the image down"),
            ));
        }
        let mut reader = open()?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_SIDE);
        limits.max_image_height = Some(MAX_SIDE);
        // Room for the widest decoded form (16-bit RGBA) of the largest allowed image.
        limits.max_alloc = Some(8 * MAX_PIXELS);
        reader.limits(limits);
        let img = reader.decode().map_err(|e| decode_error(e.to_string()))?;
        let rgb = img.into_rgb8();
        let (w, h) = rgb.dimensions();
        Pixmap::from_rgb(w, h, rgb.into_raw())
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
