//! The image formats `render` and `assemble` write, chosen by the output's extension, and
//! their encoders (PNG, binary PPM, BMP, PFM).

use crate::args::ImageFormatArg;
use crate::output::{self, Failure};
use sdlc_render::RenderOutput;
use std::path::Path;

/// The image formats sdlc writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    Png,
    /// Binary PPM (P6).
    Ppm,
    Bmp,
    /// Portable float map: the linear colours as 32-bit floats, unclamped.
    Pfm,
}

const EXTENSIONS: &str = "`.png`, `.ppm` or `.pnm` (P6), `.bmp`, or `.pfm` (linear floats)";

/// The format of `path`: from its extension. Standard output, and an existing file that is
/// not a regular one (a device, a FIFO: names that seldom have an extension), take
/// `--image-format`, PNG by default, unless their name has a known extension. An unknown
/// extension on a file is a usage error.
pub fn image_format(path: &Path, flag: Option<ImageFormatArg>) -> Result<ImageFormat, Failure> {
    // The first thing wrong with a directory is that it is one, whatever its name.
    if !output::is_stdout(path) && path.is_dir() {
        return Err(output::cannot_write(path, "it is a directory"));
    }
    let stream = output::is_stdout(path)
        || std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir());
    let ext = path
        .extension()
        .filter(|_| !output::is_stdout(path))
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let by_ext = match ext.as_deref() {
        Some("png") => Some(ImageFormat::Png),
        Some("ppm" | "pnm") => Some(ImageFormat::Ppm),
        Some("bmp") => Some(ImageFormat::Bmp),
        Some("pfm") => Some(ImageFormat::Pfm),
        _ => None,
    };
    let by_flag = flag.map(|f| match f {
        ImageFormatArg::Png => ImageFormat::Png,
        ImageFormatArg::Ppm => ImageFormat::Ppm,
        ImageFormatArg::Bmp => ImageFormat::Bmp,
    });
    match (by_ext, by_flag) {
        (Some(e), Some(f)) if e != f => Err(Failure::Message(format!(
            "`--image-format` disagrees with the extension of `{}`\nhelp: leave out \
             `--image-format`: a file's format comes from its extension",
            path.display()
        ))),
        (Some(e), _) => Ok(e),
        (None, f) if stream => Ok(f.unwrap_or(ImageFormat::Png)),
        (None, _) => {
            let what = match &ext {
                Some(e) => format!("unknown image format `.{e}`"),
                None => "no extension to tell the image format".to_string(),
            };
            Err(Failure::Message(format!(
                "cannot write `{}`: {what}\nhelp: name the file with {EXTENSIONS}",
                path.display()
            )))
        }
    }
}

pub(super) fn encode(out: &RenderOutput, format: ImageFormat) -> Result<Vec<u8>, String> {
    let img = &out.image;
    let pixels = u64::from(img.width) * u64::from(img.height);
    if out.linear.len() as u64 != pixels * 3 {
        return Err(format!(
            "renderer returned {} colours for a {}x{} image",
            out.linear.len(),
            img.width,
            img.height
        ));
    }
    encode_rgb(&img.rgb, img.width, img.height, Some(&out.linear), format)
}

/// RGB8 pixels (row 0 at the top) in `format`; PFM takes the linear colours, which only a
/// render has (`None` from `assemble`).
pub(crate) fn encode_rgb(
    rgb: &[u8],
    w: u32,
    h: u32,
    linear: Option<&[f64]>,
    format: ImageFormat,
) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    if rgb.len() as u64 != u64::from(w) * u64::from(h) * 3 {
        return Err(format!("{} bytes for a {w}x{h} image", rgb.len()));
    }
    let mut bytes = Vec::new();
    let colour = image::ExtendedColorType::Rgb8;
    let result = match format {
        ImageFormat::Png => {
            // Speed over size: fdeflate's fastest mode on the Sub filter alone took 4.9 M
            // instructions for a 640×480 render against 10.6 M with the adaptive filter
            // (which tries all five on every row), for a file 10 % larger (88 kB, 80 kB).
            use image::codecs::png::{CompressionType, FilterType, PngEncoder};
            PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Sub)
                .write_image(rgb, w, h, colour)
        }
        ImageFormat::Ppm => image::codecs::pnm::PnmEncoder::new(&mut bytes)
            .with_subtype(image::codecs::pnm::PnmSubtype::Pixmap(
                image::codecs::pnm::SampleEncoding::Binary,
            ))
            .write_image(rgb, w, h, colour),
        ImageFormat::Bmp => {
            image::codecs::bmp::BmpEncoder::new(&mut bytes).write_image(rgb, w, h, colour)
        }
        ImageFormat::Pfm => {
            let linear = linear.ok_or("a PFM needs the linear colours of a render")?;
            write_pfm(&mut bytes, w, h, linear);
            Ok(())
        }
    };
    result.map_err(|e| format!("cannot encode the image: {e}"))?;
    Ok(bytes)
}

/// A colour portable float map: `PF`, the size, `-1` (little-endian), then the rows bottom
/// to top, three 32-bit floats a pixel.
fn write_pfm(out: &mut Vec<u8>, w: u32, h: u32, linear: &[f64]) {
    out.extend_from_slice(format!("PF\n{w} {h}\n-1.0\n").as_bytes());
    let row = w as usize * 3;
    for r in linear.chunks_exact(row.max(1)).rev() {
        for &c in r {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pfm_is_bottom_row_first() {
        let mut out = Vec::new();
        write_pfm(&mut out, 1, 2, &[1.0, 1.0, 1.0, 0.5, 0.25, 2.0]);
        let header = b"PF\n1 2\n-1.0\n";
        assert_eq!(&out[..header.len()], header);
        let floats: Vec<f32> = out[header.len()..]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        assert_eq!(floats, [0.5, 0.25, 2.0, 1.0, 1.0, 1.0]);
    }
}
