//! `sdlc assemble -o OUT PART…`: the parts of one frame put together (see `tiles.rs`).
//!
//! Every part is read and checked before anything is written: a part that is not an sdlc
//! part, comes from another scene or options (digest), another image size or sdlc version,
//! overlaps another, or leaves a pixel uncovered is an error naming it, exit 1, no file.

use super::render::ImageFormat;
use super::{FAILED, Global, INPUT_ERRORS};
use crate::args::AssembleArgs;
use crate::output::{self, Failure};
use crate::tiles;

pub fn run(args: &AssembleArgs, g: &Global) -> Result<u8, Failure> {
    let format = super::render::image_format(&args.output, None)?;
    if format == ImageFormat::Pfm {
        return Err(Failure::Message(format!(
            "`{}`: a PFM holds linear colours, and parts carry 8-bit pixels\n\
             help: assemble into `.png`, `.ppm` or `.bmp`",
            args.output.display()
        )));
    }
    output::check_output_dir(&args.output)?;
    let max_pixels = g.limits.image.max_pixels;
    // Parts are PNGs of at most max-pixels pixels: refuse a huge file before reading it.
    let max_bytes = max_pixels.saturating_mul(4).saturating_add(1 << 20);
    let mut parts = Vec::with_capacity(args.parts.len());
    let mut errors = 0usize;
    for path in &args.parts {
        let name = path.display();
        let bytes = match output::read_input(path, max_bytes) {
            Ok(input) => input.bytes,
            Err(Failure::Message(m)) => {
                output::eprintln(&format!("error: {m}"));
                errors += 1;
                continue;
            }
            Err(f) => return Err(f),
        };
        match tiles::decode_part(&bytes, max_pixels) {
            Ok(p) => parts.push((path, p)),
            Err(m) => {
                output::eprintln(&format!("error: part `{name}`: {m}"));
                errors += 1;
            }
        }
    }
    if errors > 0 {
        output::eprintln(&format!(
            "error: nothing written: {errors} part{} could not be read",
            if errors == 1 { "" } else { "s" }
        ));
        return Ok(INPUT_ERRORS);
    }
    let (paths, parts): (Vec<_>, Vec<_>) = parts.into_iter().unzip();
    let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    let (w, h, rgb) = match tiles::assemble(&parts, &names, max_pixels) {
        Ok(image) => image,
        Err(problems) => {
            for (part, m) in &problems {
                match part.and_then(|i| paths.get(i)) {
                    Some(p) => output::eprintln(&format!("error: part `{}`: {m}", p.display())),
                    None => output::eprintln(&format!("error: {m}")),
                }
            }
            output::eprintln("error: nothing written");
            return Ok(INPUT_ERRORS);
        }
    };
    let bytes = match super::render::encode_rgb(&rgb, w, h, None, format) {
        Ok(bytes) => bytes,
        Err(m) => {
            output::eprintln(&format!("internal error: {m}"));
            return Ok(FAILED);
        }
    };
    // Made again from its parts: replaced atomically, not flushed (`output::Durability`).
    output::write_output_with(&args.output, output::Durability::Regenerable, &mut |w| {
        w.write_all(&bytes)
    })?;
    if !g.quiet {
        output::eprintln(&format!(
            "assembled {} {w}x{h} from {} part{}",
            if output::is_stdout(&args.output) {
                "<stdout>".to_string()
            } else {
                args.output.display().to_string()
            },
            parts.len(),
            if parts.len() == 1 { "" } else { "s" }
        ));
    }
    Ok(0)
}
