//! Parts of one frame: `render --tile K/N` / `--region X0,Y0,X1,Y1` and `sdlc assemble`.
//!
//! A part is a PNG of its rectangle of the whole image with tEXt chunks saying where it goes
//! and what made it:
//!
//! | keyword | text |
//! |---|---|
//! | `sdlc-part` | the format of these chunks, `1` |
//! | `sdlc-image` | the whole image's size, `W×H` as `640x480` |
//! | `sdlc-region` | the part's rectangle `x0,y0,x1,y1` (half-open, whole-image pixels) |
//! | `sdlc-tile` | `K/N` when the part came from `--tile` (for messages only) |
//! | `sdlc-digest` | SHA-256 of the scene and every option that changes a pixel ([`digest`]) |
//! | `sdlc-version` | the sdlc version that rendered it |
//!
//! `assemble` trusts nothing in a part: every chunk is parsed and checked, the PNG is decoded
//! within the pixel limit, and the parts must agree on size, digest and version and cover the
//! image exactly once before anything is written.

use sdlc_render::{Region, RenderOptions};
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::path::Path;

/// The version of the chunk layout above.
const PART_FORMAT: &str = "1";
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Text from a part or the command line as a message quotes it: control characters escaped
/// (a part's chunk must not move the terminal's cursor or colour it), at most 64 characters.
fn shown(s: &str) -> String {
    let mut out: String = s.chars().take(64).flat_map(char::escape_debug).collect();
    if s.chars().nth(64).is_some() {
        out.push('…');
    }
    out
}

/// `K/N` as given to `--tile`.
pub fn parse_tile(s: &str) -> Result<(u32, u32), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("`{}` is not K/N (tile K of N, K from 0)", shown(s)))?;
    let k: u32 = k
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a tile number", shown(k)))?;
    let n: u32 = n
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a tile count", shown(n)))?;
    if n == 0 {
        return Err("the tile count N must be at least 1".into());
    }
    if k >= n {
        return Err(format!(
            "tile {k} of {n} does not exist: tiles are numbered 0 to {}",
            n - 1
        ));
    }
    Ok((k, n))
}

/// `X0,Y0,X1,Y1` as given to `--region`.
pub fn parse_region(s: &str) -> Result<Region, String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|x| x.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            format!(
                "`{}` is not X0,Y0,X1,Y1 (four whole pixel coordinates)",
                shown(s)
            )
        })?;
    match v.as_slice() {
        &[x0, y0, x1, y1] => Ok(Region { x0, y0, x1, y1 }),
        _ => Err(format!(
            "`{}` is not X0,Y0,X1,Y1 (four whole pixel coordinates)",
            shown(s)
        )),
    }
}

/// The region a render writes: the whole image, a tile or a region, checked against the image
/// size. Errors are usage errors (exit 2), worded for the flag that caused them.
pub fn part_region(
    tile: Option<(u32, u32)>,
    region: Option<Region>,
    w: u32,
    h: u32,
) -> Result<Option<Region>, String> {
    if let Some((k, n)) = tile {
        return Region::tile(k, n, w, h).map(Some).ok_or_else(|| {
            format!("`--tile {k}/{n}`: {h} rows cannot be split into {n} bands of at least one row")
        });
    }
    let Some(r) = region else { return Ok(None) };
    let flag = format!("`--region {},{},{},{}`", r.x0, r.y0, r.x1, r.y1);
    if r.is_empty() {
        return Err(format!("{flag} is empty: it needs X0 < X1 and Y0 < Y1"));
    }
    if r.x1 > w || r.y1 > h {
        return Err(format!(
            "{flag} reaches outside the {w}x{h} image (X1 ≤ {w}, Y1 ≤ {h})"
        ));
    }
    Ok(Some(r))
}

/// The digest of everything that decides a part's pixels: the scene IR (without its source
/// locations, which change no pixel), the bytes of every pixmap it names, and the options.
/// Two parts with equal digests and versions are pieces of the same image.
pub fn digest(scene: &sdlc_ir::Scene, options: &RenderOptions, base_dir: &Path) -> String {
    let mut bare = scene.clone();
    bare.origins = sdlc_ir::Origins::default();
    let mut h = Sha256::new();
    h.update(b"sdlc-part 1\0");
    h.update(sdlc_ir::to_json(&bare, false).as_bytes());
    for p in &scene.pixmaps {
        h.update(b"\0pixmap\0");
        // A pixmap that cannot be read fails the render itself; the digest only has to be
        // the same on every machine that renders.
        if let Ok(bytes) = std::fs::read(base_dir.join(&p.path)) {
            h.update(Sha256::digest(&bytes));
        }
    }
    if let Some(path) = &scene.settings.background_image
        && let Ok(bytes) = std::fs::read(base_dir.join(path))
    {
        h.update(b"\0background\0");
        h.update(Sha256::digest(&bytes));
    }
    // Everything in the options that a pixel depends on; not the region, the thread count or
    // the limits. `{:?}` of f64 is its shortest round-trip form: the same on every machine.
    let o = options;
    let opts = format!(
        "\0options\0{}x{} spp={} seed={} integrator={:?} eye={:?} look={:?} up={:?} fov={:?} fit={} adaptive={:?} encoding=png-rgb8",
        o.width,
        o.height,
        o.spp,
        o.seed,
        o.integrator,
        o.eye,
        o.look,
        o.up,
        o.fov,
        o.fit,
        o.adaptive
    );
    h.update(opts.as_bytes());
    // Sampler, filter and encoding change pixels too; written only when not the default, so
    // the digests of parts rendered before they existed stay the same.
    let mut extra = String::new();
    if o.sampler != Default::default() {
        let _ = write!(extra, " sampler={:?}", o.sampler);
    }
    if o.filter != Default::default() {
        let _ = write!(extra, " filter={:?}", o.filter);
    }
    if o.encoding != Default::default() {
        let _ = write!(extra, " transfer={:?}", o.encoding);
    }
    h.update(extra.as_bytes());
    let mut hex = String::with_capacity(64);
    for b in h.finalize() {
        let _ = write!(hex, "{b:02x}");
    }
    hex
}

/// What a part says about itself.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PartInfo {
    pub width: u32,
    pub height: u32,
    pub region: Region,
    pub tile: Option<(u32, u32)>,
    pub digest: String,
    pub version: String,
}

impl PartInfo {
    fn chunks(&self) -> Vec<(&'static str, String)> {
        let r = self.region;
        let mut v = vec![
            ("sdlc-part", PART_FORMAT.to_string()),
            ("sdlc-image", format!("{}x{}", self.width, self.height)),
            (
                "sdlc-region",
                format!("{},{},{},{}", r.x0, r.y0, r.x1, r.y1),
            ),
        ];
        if let Some((k, n)) = self.tile {
            v.push(("sdlc-tile", format!("{k}/{n}")));
        }
        v.push(("sdlc-digest", self.digest.clone()));
        v.push(("sdlc-version", self.version.clone()));
        v.push(("Software", format!("sdlc {}", self.version)));
        v
    }

    fn from_chunks(chunks: &[(String, String)]) -> Result<PartInfo, String> {
        let get = |k: &str| {
            chunks
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.as_str())
        };
        let format = get("sdlc-part")
            .ok_or("not an sdlc part: it has no `sdlc-part` text chunk (render it with `--tile` or `--region`)")?;
        if format != PART_FORMAT {
            return Err(format!(
                "part format `{}` is not supported (this sdlc reads format {PART_FORMAT})",
                shown(format)
            ));
        }
        let need = |k: &str| get(k).ok_or_else(|| format!("the `{k}` text chunk is missing"));
        let image = need("sdlc-image")?;
        let (w, h) = image
            .split_once('x')
            .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
            .ok_or_else(|| format!("`sdlc-image` is `{}`, not WIDTHxHEIGHT", shown(image)))?;
        let region =
            parse_region(need("sdlc-region")?).map_err(|e| format!("`sdlc-region`: {e}"))?;
        let tile = match get("sdlc-tile") {
            Some(t) => Some(parse_tile(t).map_err(|e| format!("`sdlc-tile`: {e}"))?),
            None => None,
        };
        let digest = need("sdlc-digest")?.to_string();
        let version = need("sdlc-version")?.to_string();
        Ok(PartInfo {
            width: w,
            height: h,
            region,
            tile,
            digest,
            version,
        })
    }
}

/// A part as a PNG: RGB8 pixels of `info.region`'s size and the text chunks.
pub fn encode_part(rgb: &[u8], info: &PartInfo) -> Result<Vec<u8>, String> {
    let (w, h) = (info.region.width(), info.region.height());
    if rgb.len() as u64 != u64::from(w) * u64::from(h) * 3 {
        return Err(format!("{} bytes for a {w}x{h} part", rgb.len()));
    }
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    // The settings of a whole image's PNG (`render::encode_rgb`): speed over size.
    enc.set_compression(png::Compression::Fast);
    enc.set_filter(png::Filter::Sub);
    for (k, v) in info.chunks() {
        enc.add_text_chunk(k.to_string(), v)
            .map_err(|e| format!("cannot add the `{k}` chunk: {e}"))?;
    }
    let mut writer = enc
        .write_header()
        .map_err(|e| format!("cannot encode the PNG: {e}"))?;
    writer
        .write_image_data(rgb)
        .map_err(|e| format!("cannot encode the PNG: {e}"))?;
    writer
        .finish()
        .map_err(|e| format!("cannot encode the PNG: {e}"))?;
    Ok(out)
}

/// A decoded part: what it says and its RGB8 pixels.
#[derive(Debug)]
pub struct Part {
    pub info: PartInfo,
    pub rgb: Vec<u8>,
}

/// Decodes a part, allocating at most `max_pixels` × 3 bytes for its pixels (plus the PNG
/// decoder's own bounded buffers). Every failure is a sentence about the part.
pub fn decode_part(bytes: &[u8], max_pixels: u64) -> Result<Part, String> {
    let limits = png::Limits {
        bytes: usize::try_from(max_pixels.saturating_mul(4)).unwrap_or(usize::MAX),
    };
    let decoder = png::Decoder::new_with_limits(std::io::Cursor::new(bytes), limits);
    let mut reader = decoder
        .read_info()
        .map_err(|e| format!("not a readable PNG: {e}"))?;
    let chunks: Vec<(String, String)> = reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .map(|c| (c.keyword.clone(), c.text.clone()))
        .collect();
    let info = PartInfo::from_chunks(&chunks)?;
    let png_info = reader.info();
    let (pw, ph) = (png_info.width, png_info.height);
    if (pw, ph) != (info.region.width(), info.region.height()) {
        return Err(format!(
            "its pixels are {pw}x{ph} but its region {},{},{},{} is {}x{}",
            info.region.x0,
            info.region.y0,
            info.region.x1,
            info.region.y1,
            info.region.width(),
            info.region.height()
        ));
    }
    if (png_info.color_type, png_info.bit_depth) != (png::ColorType::Rgb, png::BitDepth::Eight) {
        return Err("its pixels are not 8-bit RGB, as sdlc writes them".into());
    }
    if u64::from(pw) * u64::from(ph) > max_pixels {
        return Err(format!(
            "its {pw}x{ph} pixels are above the limit of {max_pixels} pixels (`--max-pixels`)"
        ));
    }
    let size = reader
        .output_buffer_size()
        .ok_or("its pixels do not fit in memory")?;
    let mut rgb = vec![0; size];
    let frame = reader
        .next_frame(&mut rgb)
        .map_err(|e| format!("its pixels cannot be decoded: {e}"))?;
    rgb.truncate(frame.buffer_size());
    Ok(Part { info, rgb })
}

/// A problem with the parts: the index of the part it is about (none for the set as a whole)
/// and what is wrong.
pub type Problem = (Option<usize>, String);

/// The parts put together: the whole image's RGB8 pixels, or every problem, each with the
/// index in `parts` of the part it is about; `names` (one per part) name the others.
pub fn assemble(
    parts: &[Part],
    names: &[String],
    max_pixels: u64,
) -> Result<(u32, u32, Vec<u8>), Vec<Problem>> {
    let name = |i: usize| {
        names
            .get(i)
            .map_or_else(|| format!("#{}", i + 1), |n| format!("`{n}`"))
    };
    let mut errors = Vec::new();
    let Some(first) = parts.first() else {
        return Err(vec![(None, "no parts given".into())]);
    };
    let (w, h) = (first.info.width, first.info.height);
    for (i, p) in parts.iter().enumerate().skip(1) {
        let (a, b) = (&first.info, &p.info);
        if (b.width, b.height) != (w, h) {
            errors.push((
                Some(i),
                format!(
                    "it is a part of a {}x{} image, {} of a {w}x{h} one",
                    b.width,
                    b.height,
                    name(0)
                ),
            ));
        } else if b.version != a.version {
            errors.push((
                Some(i),
                format!(
                    "it was rendered by sdlc {}, {} by sdlc {}",
                    shown(&b.version),
                    name(0),
                    shown(&a.version)
                ),
            ));
        } else if b.digest != a.digest {
            errors.push((
                Some(i),
                format!(
                    "it comes from another scene or other options than {} (their digests differ)",
                    name(0)
                ),
            ));
        }
    }
    if u64::from(w) * u64::from(h) > max_pixels {
        errors.push((
            None,
            format!("a {w}x{h} image is above the limit of {max_pixels} pixels (`--max-pixels`)"),
        ));
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    // Which part owns each pixel: overlaps and holes come from the same map.
    let mut owner = vec![u32::MAX; w as usize * h as usize];
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    for (i, p) in parts.iter().enumerate() {
        let r = p.info.region;
        if r.x1 > w || r.y1 > h || r.is_empty() {
            errors.push((
                Some(i),
                format!(
                    "its region {},{},{},{} is not inside the {w}x{h} image",
                    r.x0, r.y0, r.x1, r.y1
                ),
            ));
            continue;
        }
        let mut clash = None;
        for y in r.y0..r.y1 {
            for x in r.x0..r.x1 {
                let k = y as usize * w as usize + x as usize;
                if owner[k] != u32::MAX {
                    clash.get_or_insert((owner[k], x, y));
                    continue;
                }
                owner[k] = i as u32;
                let src = ((y - r.y0) as usize * r.width() as usize + (x - r.x0) as usize) * 3;
                rgb[k * 3..k * 3 + 3].copy_from_slice(&p.rgb[src..src + 3]);
            }
        }
        if let Some((other, x, y)) = clash {
            errors.push((
                Some(i),
                format!(
                    "it overlaps {} (pixel {x},{y} is in both)",
                    name(other as usize)
                ),
            ));
        }
    }
    if let Some(k) = owner.iter().position(|&o| o == u32::MAX) {
        let (x, y) = (k % w as usize, k / w as usize);
        let missing = missing_tiles(parts, h);
        let what = if missing.is_empty() {
            format!("pixel {x},{y} is in no part")
        } else {
            let (s, are) = if missing.len() > 1 {
                ("s", "are")
            } else {
                ("", "is")
            };
            format!(
                "pixel {x},{y} is in no part: tile{s} {} {are} missing",
                missing.join(", ")
            )
        };
        errors.push((None, what));
    }
    if errors.is_empty() {
        Ok((w, h, rgb))
    } else {
        Err(errors)
    }
}

/// When every part is a tile of the same `N`: the `K/N` of the tiles not given.
fn missing_tiles(parts: &[Part], h: u32) -> Vec<String> {
    let Some(Some((_, n))) = parts.first().map(|p| p.info.tile) else {
        return Vec::new();
    };
    if parts
        .iter()
        .any(|p| p.info.tile.is_none_or(|(_, m)| m != n))
        || n > h
    {
        return Vec::new();
    }
    (0..n)
        .filter(|k| !parts.iter().any(|p| p.info.tile == Some((*k, n))))
        .map(|k| format!("{k}/{n}"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(region: Region, tile: Option<(u32, u32)>) -> PartInfo {
        PartInfo {
            width: 4,
            height: 3,
            region,
            tile,
            digest: "d".repeat(64),
            version: VERSION.into(),
        }
    }

    fn part(region: Region, tile: Option<(u32, u32)>, fill: u8) -> Part {
        let n = (region.width() * region.height() * 3) as usize;
        let png = encode_part(&vec![fill; n], &info(region, tile)).unwrap_or_default();
        decode_part(&png, 1 << 20).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn parts_round_trip_through_png_text_chunks() {
        let r = Region {
            x0: 1,
            y0: 0,
            x1: 3,
            y1: 2,
        };
        let p = part(r, Some((0, 2)), 9);
        assert_eq!(p.info, info(r, Some((0, 2))));
        assert_eq!(p.rgb, vec![9; 12]);
    }

    #[test]
    fn flags_are_checked() {
        assert_eq!(parse_tile("2/4"), Ok((2, 4)));
        assert!(parse_tile("4/4").is_err());
        assert!(parse_tile("0/0").is_err());
        assert!(parse_tile("1").is_err());
        assert!(parse_tile("-1/3").is_err());
        assert_eq!(
            parse_region("0, 1,2,3"),
            Ok(Region {
                x0: 0,
                y0: 1,
                x1: 2,
                y1: 3
            })
        );
        assert!(parse_region("0,1,2").is_err());
        assert!(
            part_region(
                None,
                Some(Region {
                    x0: 2,
                    y0: 0,
                    x1: 2,
                    y1: 3
                }),
                4,
                3
            )
            .is_err()
        );
        assert!(
            part_region(
                None,
                Some(Region {
                    x0: 0,
                    y0: 0,
                    x1: 5,
                    y1: 3
                }),
                4,
                3
            )
            .is_err()
        );
        assert!(
            part_region(Some((0, 4)), None, 4, 3).is_err(),
            "4 bands of 3 rows"
        );
        assert_eq!(
            part_region(Some((1, 3)), None, 4, 3),
            Ok(Some(Region {
                x0: 0,
                y0: 1,
                x1: 4,
                y1: 2
            }))
        );
    }

    #[test]
    fn tiles_assemble_and_holes_overlaps_and_strangers_are_named() {
        let t = |k| Region::tile(k, 3, 4, 3).unwrap_or(Region::full(0, 0));
        let parts = [
            part(t(0), Some((0, 3)), 1),
            part(t(1), Some((1, 3)), 2),
            part(t(2), Some((2, 3)), 3),
        ];
        let (w, h, rgb) = assemble(&parts, &[], 1 << 20).unwrap_or_default();
        assert_eq!((w, h), (4, 3));
        assert_eq!(rgb, [vec![1; 12], vec![2; 12], vec![3; 12]].concat());

        let errors = assemble(&parts[..2], &[], 1 << 20)
            .err()
            .unwrap_or_default();
        assert_eq!(
            errors,
            vec![(
                None,
                "pixel 0,2 is in no part: tile 2/3 is missing".to_string()
            )]
        );

        let twice = [
            part(t(0), Some((0, 3)), 1),
            part(t(0), Some((0, 3)), 1),
            part(t(1), Some((1, 3)), 2),
            part(t(2), Some((2, 3)), 3),
        ];
        let errors = assemble(&twice, &["a".into(), "b".into()], 1 << 20)
            .err()
            .unwrap_or_default();
        assert_eq!(errors.len(), 1);
        assert_eq!(errors[0].0, Some(1));
        assert!(errors[0].1.contains("overlaps `a`"), "{errors:?}");

        let mut stranger = part(t(2), Some((2, 3)), 3);
        stranger.info.digest = "e".repeat(64);
        let errors = assemble(
            &[
                part(t(0), Some((0, 3)), 1),
                part(t(1), Some((1, 3)), 2),
                stranger,
            ],
            &[],
            1 << 20,
        )
        .err()
        .unwrap_or_default();
        assert_eq!(errors.len(), 1);
        assert_eq!(errors[0].0, Some(2));
        assert!(errors[0].1.contains("digest"), "{errors:?}");
    }

    #[test]
    fn text_in_messages_is_escaped_and_shortened() {
        let e = parse_tile("\u{1b}[2J/3").err().unwrap_or_default();
        assert!(!e.contains(char::is_control), "{e:?}");
        assert!(e.contains("\\u{1b}[2J"), "{e}");
        let e = parse_region(&"9".repeat(100)).err().unwrap_or_default();
        assert!(e.contains(&format!("{}…`", "9".repeat(64))), "{e}");
    }

    #[test]
    fn a_plain_png_is_not_a_part() {
        let mut png = Vec::new();
        let mut enc = png::Encoder::new(&mut png, 1, 1);
        enc.set_color(png::ColorType::Rgb);
        if let Ok(mut w) = enc.write_header() {
            let _ = w.write_image_data(&[0, 0, 0]);
        }
        let e = decode_part(&png, 16).err().unwrap_or_default();
        assert!(e.contains("not an sdlc part"), "{e}");
        assert!(decode_part(b"not a png", 16).is_err());
    }
}
