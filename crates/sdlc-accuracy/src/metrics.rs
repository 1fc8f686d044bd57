//! Image error metrics against a reference: RMSE on linear colours, PSNR on the 8-bit
//! displayed values and mean FLIP (NVIDIA's perceptual metric, via the `nv-flip` crate, LDR
//! mode, 67 pixels per degree).
//!
//! Two renderers that write their files differently (sdlc writes linear values as bytes, as
//! Hill's OpenGL output did; POV-Ray writes sRGB-encoded bytes) are compared like for like:
//! `display` is always the sRGB encoding of the linear colours, and FLIP/PSNR use it; the bytes
//! as written are kept in `written` for a second FLIP figure.

/// An image in the two forms the metrics need.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// Linear colours in [0, 1], `width·height·3` values, row 0 at the top.
    pub linear: Vec<f64>,
    /// The linear colours sRGB-encoded to 8 bits: what a colour-managed display shows.
    pub display: Vec<u8>,
    /// The 8-bit values as the renderer wrote them.
    pub written: Vec<u8>,
}

/// How a renderer's 8-bit output relates to linear light: the renderer's own `--encoding`
/// (`Linear`: the byte is round(255·c), sdlc's default as Hill's OpenGL output; `Srgb`: the
/// sRGB-encoded byte, POV-Ray's PNG output), whose curve and bytes the metrics share so that
/// a frame encoded here has exactly the bytes sdlc writes.
pub use sdlc_render::film::encoding::Encoding;
use sdlc_render::film::srgb::srgb_to_linear;

impl Frame {
    /// A frame from 8-bit output bytes (`None` when the length does not match the size).
    pub fn from_bytes(width: u32, height: u32, bytes: &[u8], encoding: Encoding) -> Option<Frame> {
        let linear = bytes
            .iter()
            .map(|&b| {
                let v = f64::from(b) / 255.0;
                match encoding {
                    Encoding::Linear => v,
                    Encoding::Srgb => srgb_to_linear(v),
                }
            })
            .collect();
        Frame::with_written(width, height, linear, bytes.to_vec())
    }

    /// A frame from linear colours, written with `encoding`.
    pub fn from_linear(
        width: u32,
        height: u32,
        linear: Vec<f64>,
        encoding: Encoding,
    ) -> Option<Frame> {
        let written = linear.iter().map(|&c| encoding.byte(c)).collect();
        Frame::with_written(width, height, linear, written)
    }

    /// A frame from linear colours (clamped to [0, 1]; NaN as 0) and the bytes as written.
    pub fn with_written(
        width: u32,
        height: u32,
        linear: Vec<f64>,
        written: Vec<u8>,
    ) -> Option<Frame> {
        let n = (width as usize)
            .checked_mul(height as usize)?
            .checked_mul(3)?;
        if linear.len() != n || written.len() != n {
            return None;
        }
        let linear: Vec<f64> = linear
            .into_iter()
            .map(|c| if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) })
            .collect();
        let display = linear.iter().map(|&c| Encoding::Srgb.byte(c)).collect();
        Some(Frame {
            width,
            height,
            linear,
            display,
            written,
        })
    }

    /// Box-filters a `k`-times larger frame down (averaging in linear light): `k×k` samples of
    /// a big image become one pixel. `None` unless the size is an exact multiple.
    pub fn downsample(big: &Frame, k: u32, encoding: Encoding) -> Option<Frame> {
        if k == 0 || !big.width.is_multiple_of(k) || !big.height.is_multiple_of(k) {
            return None;
        }
        let (w, h) = (big.width / k, big.height / k);
        let (bw, kk) = (big.width as usize, k as usize);
        let mut out = vec![0.0; (w as usize) * (h as usize) * 3];
        for (i, v) in big.linear.iter().enumerate() {
            let px = i / 3;
            let (x, y, ch) = (px % bw / kk, px / bw / kk, i % 3);
            if let Some(o) = out.get_mut((y * w as usize + x) * 3 + ch) {
                *o += v;
            }
        }
        let norm = 1.0 / (f64::from(k) * f64::from(k));
        out.iter_mut().for_each(|v| *v *= norm);
        Frame::from_linear(w, h, out, encoding)
    }
}

/// Errors of one frame against a reference.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Errors {
    /// Root-mean-square difference of linear colours in [0, 1].
    #[serde(with = "crate::data::float")]
    pub rmse: f64,
    /// Peak signal-to-noise ratio of the displayed 8-bit values, in dB (infinite when equal).
    #[serde(with = "crate::data::float")]
    pub psnr: f64,
    /// Mean FLIP error (0 = identical, 1 = maximal) of the sRGB-encoded images.
    #[serde(with = "crate::data::float")]
    pub flip: f64,
    /// Mean FLIP of the images as the renderers wrote them.
    #[serde(with = "crate::data::float")]
    pub flip_written: f64,
}

/// Compares `test` with `reference`; `None` if the sizes differ or an image is empty.
pub fn compare(reference: &Frame, test: &Frame) -> Option<Errors> {
    if reference.width != test.width
        || reference.height != test.height
        || reference.linear.is_empty()
        || reference.linear.len() != test.linear.len()
        || reference.display.len() != test.display.len()
        || reference.written.len() != test.written.len()
    {
        return None;
    }
    let n = reference.linear.len() as f64;
    let se: f64 = reference
        .linear
        .iter()
        .zip(&test.linear)
        .map(|(a, b)| (a - b) * (a - b))
        .sum();
    let rmse = (se / n).sqrt();
    let se8: f64 = reference
        .display
        .iter()
        .zip(&test.display)
        .map(|(&a, &b)| {
            let d = (f64::from(a) - f64::from(b)) / 255.0;
            d * d
        })
        .sum();
    let mse8 = se8 / n;
    let psnr = if mse8 > 0.0 {
        10.0 * (1.0 / mse8).log10()
    } else {
        f64::INFINITY
    };
    let flip = mean_flip(
        reference.width,
        reference.height,
        &reference.display,
        &test.display,
    );
    let flip_written = if reference.written == reference.display && test.written == test.display {
        flip
    } else {
        mean_flip(
            reference.width,
            reference.height,
            &reference.written,
            &test.written,
        )
    };
    Some(Errors {
        rmse,
        psnr,
        flip,
        flip_written,
    })
}

/// Mean FLIP of the 8-bit RGB image `test` against `reference`, both `w × h` (the caller has
/// checked the lengths).
fn mean_flip(w: u32, h: u32, reference: &[u8], test: &[u8]) -> f64 {
    let r = nv_flip::FlipImageRgb8::with_data(w, h, reference);
    let t = nv_flip::FlipImageRgb8::with_data(w, h, test);
    let err = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    f64::from(nv_flip::FlipPool::from_image(&err).mean())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient(w: u32, h: u32, noise: u8) -> Vec<u8> {
        (0..w * h * 3)
            .map(|i| {
                let base = ((i / 3) % w * 190 / w.max(1)) as u8;
                base.saturating_add(if i % 7 == 0 { noise } else { 0 })
            })
            .collect()
    }

    #[test]
    fn identical_images_have_zero_error() {
        let a = Frame::from_bytes(32, 16, &gradient(32, 16, 0), Encoding::Linear)
            .unwrap_or_else(|| unreachable!());
        let e = compare(&a, &a).unwrap_or_else(|| unreachable!());
        assert_eq!(e.rmse, 0.0);
        assert!(e.psnr.is_infinite());
        assert_eq!(e.flip, 0.0);
    }

    #[test]
    fn more_noise_is_more_error() {
        let a = Frame::from_bytes(32, 16, &gradient(32, 16, 0), Encoding::Linear)
            .unwrap_or_else(|| unreachable!());
        let b = Frame::from_bytes(32, 16, &gradient(32, 16, 10), Encoding::Linear)
            .unwrap_or_else(|| unreachable!());
        let c = Frame::from_bytes(32, 16, &gradient(32, 16, 60), Encoding::Linear)
            .unwrap_or_else(|| unreachable!());
        let eb = compare(&a, &b).unwrap_or_else(|| unreachable!());
        let ec = compare(&a, &c).unwrap_or_else(|| unreachable!());
        assert!(eb.rmse > 0.0 && eb.rmse < ec.rmse);
        assert!(eb.psnr > ec.psnr);
        assert!(eb.flip > 0.0 && eb.flip < ec.flip);
        // One byte in 7 off by 10/255: MSE = (10/255)^2 · (fraction of changed values).
        let changed = (0..32 * 16 * 3).filter(|i| i % 7 == 0).count() as f64 / (32.0 * 16.0 * 3.0);
        let want = (10.0f64 / 255.0) * changed.sqrt();
        assert!((eb.rmse - want).abs() < 1e-12, "{} vs {want}", eb.rmse);
    }

    #[test]
    fn downsample_averages_in_linear_light() {
        // 2×2 block of sRGB black and white averages to linear 0.5.
        let big = Frame::from_bytes(
            2,
            2,
            &[0, 0, 0, 255, 255, 255, 255, 255, 255, 0, 0, 0],
            Encoding::Srgb,
        )
        .unwrap_or_else(|| unreachable!());
        let small = Frame::downsample(&big, 2, Encoding::Srgb).unwrap_or_else(|| unreachable!());
        assert_eq!((small.width, small.height), (1, 1));
        assert!(small.linear.iter().all(|&v| (v - 0.5).abs() < 1e-12));
        assert_eq!(small.display, vec![188, 188, 188]);
        assert_eq!(small.written, vec![188, 188, 188]);
        // A linear-encoded frame writes 0.5 as 128 but displays it as sRGB 188.
        let lin = Frame::from_linear(1, 1, vec![0.5; 3], Encoding::Linear)
            .unwrap_or_else(|| unreachable!());
        assert_eq!(
            (lin.written.clone(), lin.display.clone()),
            (vec![128; 3], vec![188; 3])
        );
        assert!(Frame::downsample(&big, 3, Encoding::Srgb).is_none());
        assert!(compare(&big, &small).is_none());
    }
}
