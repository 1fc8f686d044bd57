//! The bodies of the cargo-fuzz targets in `fuzz/`.
//!
//! Each function takes the fuzzer's bytes, runs one slice of the pipeline and **panics when an
//! invariant breaks**: a panic here is a bug somewhere in sdlc (or in these checks). The same
//! functions run under `cargo test` over every scene, corpus, ui and hostile file
//! (`tests/tests/fuzz_bodies.rs`), so the targets cannot rot.
//!
//! Invariants checked:
//! - tokens: in source order, non-empty, non-overlapping, inside the input;
//! - AST: every span inside the input, statements in source order, a command's keyword span
//!   spells its keyword and its arguments lie inside the statement and spell their values;
//! - diagnostics: every label, fix and expansion span inside a known file, exactly one
//!   primary label, one-line messages; rendering in every format (with and without colour)
//!   never panics, and `json` gives one JSON object per line;
//! - a compile without errors gives a structurally valid IR (indices in range, booleans point
//!   backwards, numbers finite), which survives JSON and back unchanged, and compiling the
//!   same input twice gives the same bytes;
//! - an arbitrary IR either fails validation or renders a 4×4 image of the right size.
//!
//! The walks here are iterative (no recursion on input depth), like the code they check.

use sdlc_diag::Diagnostic;
use sdlc_diag::render::{Config, Format, render as render_diags};
use sdlc_ir::{MaterialField, MaterialFieldMut};
use sdlc_parser::ast;
use sdlc_span::{FileId, SourceMap, Span};
use std::path::Path;

/// The name the fuzzed file gets in diagnostics.
const FILE_NAME: &str = "fuzz.sdl";

/// Where `mesh` and `makePixmap` paths of fuzzed input resolve. It does not exist, so a
/// relative path (even one with `..`) names no file and the missing-file paths are exercised
/// deterministically; absolute paths (`/dev/zero`) still reach the file system, on purpose.
pub const FUZZ_BASE_DIR: &str = "/nonexistent/sdlc-fuzz-base";

/// The front end's limits for fuzzing: the defaults scaled down (10^5 statements instead of
/// 10^7), so that the fuzzer reaches the limit paths in milliseconds instead of spending a
/// second per input expanding a legitimate ten-million-statement scene. The defaults
/// themselves are exercised by the hostile corpus.
pub fn fuzz_options() -> sdlc_lower::Options {
    let mut opts = sdlc_lower::Options::default();
    opts.expand.max_statements = 100_000;
    opts
}

/// bytes → tokens → AST, then every diagnostic rendered in every format.
pub fn lex_parse(data: &[u8]) {
    check_tokens(data);
    let mut sources = SourceMap::new();
    let file = sources.add(FILE_NAME, data.to_vec());
    let (scene, diags) = sdlc_parser::parse(file, data);
    check_ast(&scene, file, data);
    check_diagnostics(&diags, &sources);
}

/// bytes → parse → expand → lower (mesh and pixmap paths under [`FUZZ_BASE_DIR`]).
pub fn pipeline(data: &[u8]) {
    pipeline_in(data, Path::new(FUZZ_BASE_DIR));
}

/// [`pipeline`] with mesh and pixmap paths resolved against `base_dir` (the hostile corpus
/// runs it with its own directory, where the broken `.3vn` files are).
pub fn pipeline_in(data: &[u8], base_dir: &Path) {
    let mut sources = SourceMap::new();
    let file = sources.add(FILE_NAME, data.to_vec());
    let (scene, diags) = sdlc_lower::compile_with(&sources, file, base_dir, &fuzz_options());
    check_diagnostics(&diags, &sources);
    if !diags.iter().any(Diagnostic::is_error) {
        check_ir(&scene, data.len());
        // Warnings are allowed: a scale too small to invert (`scale 1e-320 1 1`, which the
        // front end warns about as SDL3003) is a singular transform to the IR.
        let problems: Vec<_> = sdlc_ir::validate(&scene)
            .into_iter()
            .filter(Diagnostic::is_error)
            .collect();
        assert!(
            problems.is_empty(),
            "an error-free compile gave IR that fails validation: {:?}",
            problems.iter().map(|d| &d.message).collect::<Vec<_>>()
        );
    }
}

/// bytes → compile → JSON → read back: equal, byte-stable and deterministic.
pub fn ir_roundtrip(data: &[u8]) {
    let mut sources = SourceMap::new();
    let file = sources.add(FILE_NAME, data.to_vec());
    let base = Path::new(FUZZ_BASE_DIR);
    let opts = fuzz_options();
    let (scene, diags) = sdlc_lower::compile_with(&sources, file, base, &opts);
    if diags.iter().any(Diagnostic::is_error) {
        return;
    }
    check_ir(&scene, data.len());
    let json = to_json(&scene);
    let back = from_json(&json);
    let pretty = sdlc_ir::to_json(&scene, true);
    assert!(
        from_json(&pretty) == back,
        "pretty and compact IR JSON read back differently"
    );
    // With no origin at all the `origins` record is left out, its file name with it.
    let mut scene = scene;
    if scene.origins.is_empty() {
        scene.origins.file.clear();
    }
    assert_same_ir(&back, &scene, "IR changed through JSON");
    assert_eq!(to_json(&back), json, "IR JSON is not byte-stable");
    let (again, _) = sdlc_lower::compile_with(&sources, file, base, &opts);
    assert_eq!(to_json(&again), json, "compiling twice gave different IR");
}

/// Arbitrary IR (from the bytes, structure-aware) → validate → render 4×4. Returns whether
/// the scene got as far as the renderer.
pub fn ir_render(data: &[u8]) -> bool {
    let mut u = arbitrary::Unstructured::new(data);
    let Ok(mut scene) = <sdlc_ir::Scene as arbitrary::Arbitrary>::arbitrary(&mut u) else {
        return false;
    };
    // Random strings would fail the format check every time; the interesting part is after it.
    scene.format = sdlc_ir::FORMAT.to_string();
    scene.version = sdlc_ir::VERSION;
    // Keep pixmap reads inside the missing base directory (no absolute paths).
    for (i, p) in scene.pixmaps.iter_mut().enumerate() {
        p.path = format!("missing-{i}.png");
    }
    // Half the inputs (by the first byte) are repaired into valid IR, so that the renderer
    // sees them; the other half test validation as generated.
    if data.first().is_some_and(|b| b & 1 == 0) {
        repair(&mut scene);
    }
    let problems = sdlc_ir::validate(&scene);
    for d in &problems {
        check_one_diagnostic_shape(d);
    }
    if problems.iter().any(Diagnostic::is_error) {
        return false;
    }
    // Valid IR survives JSON exactly (but for the file name of an empty `origins`, which is
    // left out with it, as in `ir_roundtrip`).
    if scene.origins.is_empty() {
        scene.origins.file.clear();
    }
    let json = to_json(&scene);
    assert_same_ir(&from_json(&json), &scene, "valid IR changed through JSON");
    render_small(&scene);
    true
}

/// Panics with the first field that differs (a whole-scene `Debug` dump is unreadable).
fn assert_same_ir(a: &sdlc_ir::Scene, b: &sdlc_ir::Scene, what: &str) {
    if a == b {
        return;
    }
    macro_rules! field {
        ($($f:ident),*) => {$(
            if a.$f != b.$f {
                panic!("{what}: `{}` differs:\n{:?}\n{:?}", stringify!($f), a.$f, b.$f);
            }
        )*};
    }
    field!(
        format, version, settings, lights, materials, transforms, nodes, objects, meshes
    );
    field!(pixmaps, needs, origins);
    panic!("{what}");
}

/// Bends an arbitrary scene into the ranges validation accepts: finite numbers, colours
/// not negative, indices in range and booleans pointing backwards, faces of at least three
/// vertices with one normal each. Degenerate values (zero scales, coincident points) stay:
/// the renderer must cope with those.
fn repair(scene: &mut sdlc_ir::Scene) {
    fn fin(x: &mut f64) {
        if !x.is_finite() {
            *x = 0.0;
        }
    }
    fn col(c: &mut [f64; 3]) {
        for x in c {
            fin(x);
            *x = x.abs().min(1e6);
        }
    }
    fn wrap(i: u32, len: usize) -> u32 {
        if len == 0 { 0 } else { i % len as u32 }
    }
    let st = &mut scene.settings;
    col(&mut st.background);
    col(&mut st.global_ambient);
    fin(&mut st.min_reflectivity);
    fin(&mut st.min_transparency);
    st.min_reflectivity = st.min_reflectivity.abs();
    st.min_transparency = st.min_transparency.abs();
    st.max_recursion_depth %= sdlc_ir::MAX_RECURSION_DEPTH + 1;
    let c = &mut st.camera;
    for x in c.eye.iter_mut().chain(&mut c.look).chain(&mut c.up) {
        fin(x);
    }
    fin(&mut c.view_angle);
    c.view_angle = 1.0 + c.view_angle.abs() % 178.0;
    for l in &mut scene.lights {
        for x in &mut l.position {
            fin(x);
        }
        col(&mut l.color);
    }
    let slots: Vec<u32> = scene.pixmaps.iter().map(|p| p.slot).collect();
    for m in &mut scene.materials {
        for field in m.fields_mut() {
            match field {
                MaterialFieldMut::Colour(_, c) => col(c),
                MaterialFieldMut::Scalar(_, x) => {
                    fin(x);
                    *x = x.abs();
                }
                MaterialFieldMut::Texture(t) => {
                    *t = (*t).clamp(-3, 3);
                    if *t > 0 && !slots.contains(&(*t as u32)) {
                        *t = 0;
                    }
                }
                MaterialFieldMut::Parameters(p) => p.iter_mut().for_each(fin),
            }
        }
        m.speed_of_light = m.speed_of_light.max(0.01);
        m.specular_fraction = m.specular_fraction.min(1.0);
    }
    for t in &mut scene.transforms {
        t.0.iter_mut().for_each(fin);
    }
    if scene.transforms.is_empty() {
        scene.transforms.push(sdlc_ir::Transform::IDENTITY);
    }
    if scene.materials.is_empty() {
        scene.materials.push(sdlc_ir::Material::default());
    }
    for mesh in &mut scene.meshes {
        for v in mesh.vertices.iter_mut().chain(&mut mesh.normals) {
            v.iter_mut().for_each(fin);
        }
        if mesh.normals.is_empty() {
            mesh.normals.push([0.0, 0.0, 1.0]);
        }
        let (nv, nn) = (mesh.vertices.len(), mesh.normals.len());
        mesh.faces.retain(|f| f.vertices.len() >= 3 && nv > 0);
        for f in &mut mesh.faces {
            f.normals.resize(f.vertices.len(), 0);
            f.vertices.iter_mut().for_each(|i| *i = wrap(*i, nv));
            f.normals.iter_mut().for_each(|i| *i = wrap(*i, nn));
        }
    }
    let (nt, nm, nmesh) = (
        scene.transforms.len(),
        scene.materials.len(),
        scene.meshes.len(),
    );
    for (i, node) in scene.nodes.iter_mut().enumerate() {
        match node {
            sdlc_ir::Node::Primitive {
                shape,
                transform,
                material,
            } => {
                *transform = sdlc_ir::Idx::new(wrap(transform.raw(), nt));
                *material = sdlc_ir::Idx::new(wrap(material.raw(), nm));
                match shape {
                    sdlc_ir::Shape::Mesh(_) if nmesh == 0 => *shape = sdlc_ir::Shape::Cube,
                    sdlc_ir::Shape::Mesh(m) => *m = sdlc_ir::Idx::new(wrap(m.raw(), nmesh)),
                    sdlc_ir::Shape::TaperedCylinder(s) => fin(s),
                    _ => {}
                }
            }
            sdlc_ir::Node::Boolean { left, right, .. } => {
                if i == 0 {
                    *node = sdlc_ir::Node::Primitive {
                        shape: sdlc_ir::Shape::Sphere,
                        transform: sdlc_ir::Idx::new(0),
                        material: sdlc_ir::Idx::new(0),
                    };
                } else {
                    *left = sdlc_ir::Idx::new(wrap(left.raw(), i));
                    *right = sdlc_ir::Idx::new(wrap(right.raw(), i));
                }
            }
        }
    }
    let nn = scene.nodes.len();
    scene.objects.retain(|_| nn > 0);
    for o in &mut scene.objects {
        *o = sdlc_ir::Idx::new(wrap(o.raw(), nn));
    }
    scene.origins = sdlc_ir::Origins::default();
}

/// The bytes as IR JSON → read and validate (errors point into the bytes) → if valid,
/// write, read back equal, and render 4×4.
pub fn ir_json(data: &[u8]) {
    let mut sources = SourceMap::new();
    let file = sources.add("fuzz.json", data.to_vec());
    let scene = match sdlc_ir::from_json(file, data) {
        Ok(scene) => scene,
        Err(diags) => {
            assert!(!diags.is_empty(), "IR refused without a diagnostic");
            check_diagnostics(&diags, &sources);
            return;
        }
    };
    assert!(
        !has_non_finite(&scene),
        "from_json accepted a non-finite number"
    );
    let json = to_json(&scene);
    assert_same_ir(&from_json(&json), &scene, "IR changed through JSON");
    render_small(&scene);
}

// ---------------------------------------------------------------------------------------------
// assemble: tile parts (`sdlc render --tile`, `sdlc assemble`)

/// The pixel limit of the `assemble` body, for parts and for the whole image (the CLI's
/// `--max-pixels` defaults to `sdlc_render::MAX_PIXELS`, 2^25): a decompression bomb must be
/// refused within it, and an assembled image never holds more.
pub const ASSEMBLE_MAX_PIXELS: u64 = 1 << 16;

/// The most parts one `assemble` input makes.
const MAX_PARTS: usize = 8;

/// The most pixels the `assemble` generator encodes in one part.
const GENERATED_PIXELS: usize = 4096;

/// Separates the parts in the raw mode of the `assemble` body.
pub const PART_SEPARATOR: &[u8] = b"\xffSDLC-PART\xff";

/// Bytes → tile parts → `sdlc::tiles::decode_part` each and `sdlc::tiles::assemble`: every
/// part is refused with a message or decoded within [`ASSEMBLE_MAX_PIXELS`], and the parts
/// are refused with messages naming them or assembled into an image that each part's pixels
/// cover exactly once. The first byte picks the mode: even, the rest is raw PNG files
/// separated by [`PART_SEPARATOR`] (mutated real parts and bombs); odd, the rest drives a
/// generator of well-formed PNGs whose `sdlc-*` text chunks and pixels are mostly right and
/// sometimes wrong (the fuzzer cannot fix a PNG checksum by mutation).
pub fn assemble(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let files = if mode & 1 == 0 {
        split_parts(rest)
    } else {
        generated_parts(rest)
    };
    let mut parts = Vec::new();
    for bytes in &files {
        match sdlc::tiles::decode_part(bytes, ASSEMBLE_MAX_PIXELS) {
            Ok(p) => {
                let r = p.info.region;
                let pixels = u64::from(r.width()) * u64::from(r.height());
                assert!(
                    pixels <= ASSEMBLE_MAX_PIXELS,
                    "a part of {pixels} pixels decoded"
                );
                assert_eq!(
                    p.rgb.len() as u64,
                    pixels * 3,
                    "part pixels and region differ"
                );
                parts.push(p);
            }
            Err(m) => check_message(&m),
        }
    }
    let names: Vec<String> = (0..parts.len()).map(|i| format!("part-{i}.png")).collect();
    match sdlc::tiles::assemble(&parts, &names, ASSEMBLE_MAX_PIXELS) {
        Ok((w, h, rgb)) => check_assembled(&parts, w, h, &rgb),
        Err(problems) => {
            assert!(!problems.is_empty(), "parts refused without a reason");
            for (i, m) in &problems {
                assert!(
                    i.is_none_or(|i| i < parts.len()),
                    "problem names part {i:?}"
                );
                check_message(m);
            }
        }
    }
}

fn check_message(m: &str) {
    assert!(!m.is_empty(), "an empty message");
    assert!(
        !m.contains(char::is_control),
        "a message with a control character (from a part's text?): {m:?}"
    );
}

/// An assembled image: within the limit, every part's pixels at its region, and the regions
/// covering the image exactly once.
fn check_assembled(parts: &[sdlc::tiles::Part], w: u32, h: u32, rgb: &[u8]) {
    let pixels = u64::from(w) * u64::from(h);
    assert!(pixels <= ASSEMBLE_MAX_PIXELS, "a {w}x{h} image assembled");
    assert_eq!(rgb.len() as u64, pixels * 3);
    let mut covered = 0u64;
    for p in parts {
        assert_eq!(
            (p.info.width, p.info.height),
            (w, h),
            "parts of other images"
        );
        let r = p.info.region;
        assert!(
            r.x1 <= w && r.y1 <= h && !r.is_empty(),
            "region outside the image"
        );
        covered += u64::from(r.width()) * u64::from(r.height());
        for y in r.y0..r.y1 {
            for x in r.x0..r.x1 {
                let out = (y as usize * w as usize + x as usize) * 3;
                let src = ((y - r.y0) as usize * r.width() as usize + (x - r.x0) as usize) * 3;
                assert_eq!(
                    rgb[out..out + 3],
                    p.rgb[src..src + 3],
                    "pixel {x},{y} is not its part's"
                );
            }
        }
    }
    assert_eq!(
        covered, pixels,
        "the parts do not cover the image exactly once"
    );
}

fn split_parts(mut rest: &[u8]) -> Vec<Vec<u8>> {
    let mut files = Vec::new();
    while files.len() < MAX_PARTS {
        match rest
            .windows(PART_SEPARATOR.len())
            .position(|w| w == PART_SEPARATOR)
        {
            Some(i) => {
                files.push(rest[..i].to_vec());
                rest = &rest[i + PART_SEPARATOR.len()..];
            }
            None => {
                files.push(rest.to_vec());
                break;
            }
        }
    }
    files
}

/// Parts from the generator: one image size, digest and version for all (mostly), each part
/// a tile or an arbitrary rectangle, its chunks mostly right, its pixels mostly 8-bit RGB of
/// its region's size.
fn generated_parts(data: &[u8]) -> Vec<Vec<u8>> {
    let mut u = arbitrary::Unstructured::new(data);
    generated_parts_from(&mut u).unwrap_or_default()
}

fn generated_parts_from(u: &mut arbitrary::Unstructured<'_>) -> arbitrary::Result<Vec<Vec<u8>>> {
    let n = u.int_in_range(1..=MAX_PARTS as u32)?;
    let side = |u: &mut arbitrary::Unstructured<'_>| -> arbitrary::Result<u32> {
        Ok(if u.ratio(1, 16)? {
            u.arbitrary()?
        } else {
            u.int_in_range(1..=24)?
        })
    };
    let (w, h) = (side(u)?, side(u)?);
    let digest = "d".repeat(64);
    let version = sdlc::tiles::VERSION.to_string();
    let tiles = u.int_in_range(1..=n)?;
    let mut files = Vec::new();
    for i in 0..n {
        let tile = if u.ratio(3, 4)? {
            Some((i % tiles, tiles))
        } else {
            None
        };
        let region = match tile.and_then(|(k, n)| sdlc_render::Region::tile(k, n, w, h)) {
            Some(r) if !u.ratio(1, 8)? => r,
            _ => sdlc_render::Region {
                x0: u.int_in_range(0..=w.saturating_add(1))?,
                y0: u.int_in_range(0..=h.saturating_add(1))?,
                x1: u.int_in_range(0..=w.saturating_add(2))?,
                y1: u.int_in_range(0..=h.saturating_add(2))?,
            },
        };
        let r = region;
        let mut chunks: Vec<(String, String)> = vec![
            ("sdlc-part".into(), "1".into()),
            ("sdlc-image".into(), format!("{w}x{h}")),
            (
                "sdlc-region".into(),
                format!("{},{},{},{}", r.x0, r.y0, r.x1, r.y1),
            ),
            ("sdlc-digest".into(), digest.clone()),
            ("sdlc-version".into(), version.clone()),
        ];
        if let Some((k, n)) = tile {
            chunks.push(("sdlc-tile".into(), format!("{k}/{n}")));
        }
        // Now and then a chunk is dropped, replaced by arbitrary text or doubled.
        for c in &mut chunks {
            if u.ratio(1, 24)? {
                c.1 = u.arbitrary()?;
            }
            if u.ratio(1, 48)? {
                c.0 = u.arbitrary()?;
            }
        }
        if u.ratio(1, 24)? {
            let k = u.choose_index(chunks.len())?;
            chunks.remove(k);
        }
        if u.ratio(1, 24)? {
            let k = u.choose_index(chunks.len())?;
            let c = chunks[k].clone();
            chunks.insert(0, (c.0, u.arbitrary()?));
        }
        let (pw, ph) = if u.ratio(1, 16)? {
            (u.int_in_range(0..=32)?, u.int_in_range(0..=32)?)
        } else {
            (r.width(), r.height())
        };
        let (color, depth, channels) = match u.int_in_range(0..=15u8)? {
            0 => (png::ColorType::Rgba, png::BitDepth::Eight, 4),
            1 => (png::ColorType::Grayscale, png::BitDepth::Eight, 1),
            2 => (png::ColorType::Rgb, png::BitDepth::Sixteen, 6),
            _ => (png::ColorType::Rgb, png::BitDepth::Eight, 3),
        };
        let fill: u8 = u.arbitrary()?;
        let len = (pw as usize)
            .saturating_mul(ph as usize)
            .saturating_mul(channels);
        // Pixels for at most GENERATED_PIXELS: a bigger part is a 1×1 PNG whose header says
        // its size, which is all the size checks read (encoding and decoding megabytes per
        // input made the fuzzer favour them, at a tenth of the speed).
        if len > GENERATED_PIXELS * channels {
            // (png's encoder itself overflows on a header of 2^32 × 2^32 pixels.)
            let one = encode_png(1, 1, color, depth, &chunks, &vec![fill; channels]);
            files.push(with_ihdr_size(one, pw, ph));
            continue;
        }
        let pixels: Vec<u8> = (0..len).map(|k| fill.wrapping_add(k as u8)).collect();
        files.push(encode_png(pw, ph, color, depth, &chunks, &pixels));
    }
    Ok(files)
}

/// PNG's CRC-32 (ISO 3309), for patching a chunk.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// `png` with the width and height in its IHDR chunk replaced (and the chunk's CRC fixed).
pub fn with_ihdr_size(mut png: Vec<u8>, w: u32, h: u32) -> Vec<u8> {
    // 8-byte signature, 4-byte length, "IHDR", then width and height; the CRC follows the
    // 13 data bytes and covers the type and the data.
    if png.len() >= 33 {
        png[16..20].copy_from_slice(&w.to_be_bytes());
        png[20..24].copy_from_slice(&h.to_be_bytes());
        let crc = crc32(&png[12..29]);
        png[29..33].copy_from_slice(&crc.to_be_bytes());
    }
    png
}

/// A PNG with these text chunks (one that png cannot write is left out) and pixels; the
/// bytes written so far when the encoder refuses the image.
fn encode_png(
    w: u32,
    h: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    chunks: &[(String, String)],
    pixels: &[u8],
) -> Vec<u8> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(color);
    enc.set_depth(depth);
    for (k, v) in chunks {
        let _ = enc.add_text_chunk(k.clone(), v.clone());
    }
    if let Ok(mut writer) = enc.write_header() {
        let _ = writer.write_image_data(pixels);
        let _ = writer.finish();
    }
    out
}

// ---------------------------------------------------------------------------------------------
// cli_args: the command line, in-process in a temporary directory

/// The fixtures `cli_args` runs on, in its temporary directory: a tiny scene, one with
/// errors and warnings, the tiny scene's IR, and the two tile parts of a 4×4 render of it.
pub const CLI_SCENE: &str = "camera 0 0 5 0 0 0 0 1 0 40\nlight 1 2 3 1 1 1\nsphere\n";
const CLI_BAD_SCENE: &str = "def m { sphere }\nfrobnicate 1 2\ntranslate 1 – 2 3 pop\ncube\n";

/// The fuzz options of `cli_args`, applied to the parsed command line before it runs
/// (documented in fuzz/README.md): images of at most 16×16 pixels and 4 samples per pixel on
/// one thread, parts and assembled images of at most 2^16 pixels, the front end's limits of
/// [`fuzz_options`] and inputs of at most 1 MiB. Returns `false` for a command the body does
/// not run (a new subcommand, which may read stdin, until it is added here).
fn cli_bound(cli: &mut sdlc::args::Cli) -> bool {
    use sdlc::args::{Command, FrontLimits, PixmapLimits};
    fn front(f: &mut FrontLimits) {
        f.max_input_mib = f.max_input_mib.min(1);
        f.max_expansion = f.max_expansion.min(fuzz_options().expand.max_statements);
        f.max_mesh_size = f.max_mesh_size.min(100_000);
    }
    fn pixmap(p: &mut PixmapLimits) {
        p.max_pixmap_side = p.max_pixmap_side.min(256);
        p.max_pixmap_pixels = p.max_pixmap_pixels.min(1 << 16);
    }
    match &mut cli.command {
        Command::Check(a) => {
            front(&mut a.front);
            pixmap(&mut a.pixmap);
        }
        Command::Lower(a) => front(&mut a.front),
        Command::Render(a) => {
            front(&mut a.front);
            pixmap(&mut a.pixmap);
            a.width = a.width.min(16);
            a.height = a.height.min(16);
            a.spp = a.spp.min(4);
            a.threads = 1;
            a.image.max_pixels = a.image.max_pixels.min(16 * 16);
            a.image.max_samples = a.image.max_samples.min(16 * 16 * 4 * 64);
        }
        Command::Assemble(a) => a.image.max_pixels = a.image.max_pixels.min(ASSEMBLE_MAX_PIXELS),
        Command::Explain(_) => {}
        #[allow(unreachable_patterns)]
        _ => return false,
    }
    true
}

/// The temporary directory of `cli_args`: `root` holds only `work`, where the commands run.
#[derive(Debug)]
struct CliDir {
    root: std::path::PathBuf,
    work: std::path::PathBuf,
    fixtures: Vec<(&'static str, Vec<u8>)>,
}

fn cli_dir() -> &'static CliDir {
    static DIR: std::sync::OnceLock<CliDir> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let root = std::env::temp_dir().join(format!("sdlc-fuzz-cli-{}", std::process::id()));
        let work = root.join("work");
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&work).unwrap_or_else(|e| panic!("{}: {e}", work.display()));
        let mut sources = SourceMap::new();
        let file = sources.add("s.sdl", CLI_SCENE.as_bytes().to_vec());
        let (scene, _) = sdlc_lower::compile(&sources, file, &work);
        let mut dir = CliDir {
            root,
            work,
            fixtures: vec![
                ("s.sdl", CLI_SCENE.as_bytes().to_vec()),
                ("e.sdl", CLI_BAD_SCENE.as_bytes().to_vec()),
                ("s.json", sdlc_ir::to_json(&scene, true).into_bytes()),
            ],
        };
        reset_cli_dir(&dir);
        std::env::set_current_dir(&dir.work)
            .unwrap_or_else(|e| panic!("cd {}: {e}", dir.work.display()));
        for (k, name) in [(0, "t0.png"), (1, "t1.png")] {
            let argv = format!("sdlc -q render s.sdl --width 4 --height 4 --tile {k}/2 -o {name}");
            let argv = argv.split(' ').map(std::ffi::OsString::from).collect();
            let (status, out) = sdlc::output::capture(|| sdlc::main_with(argv));
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(status, 0, "rendering the fixture {name}: {err}");
            let bytes = std::fs::read(dir.work.join(name)).unwrap_or_default();
            dir.fixtures.push((name, bytes));
        }
        dir
    })
}

/// Removes `cli_args`'s temporary directory (the test calls it when done; a fuzzer process
/// leaves its one directory, `sdlc-fuzz-cli-PID` in the temporary directory, behind).
pub fn cli_args_cleanup() {
    let root = std::env::temp_dir().join(format!("sdlc-fuzz-cli-{}", std::process::id()));
    let _ = std::env::set_current_dir(std::env::temp_dir());
    let _ = std::fs::remove_dir_all(root);
}

/// Empties the work directory and writes the fixtures again.
fn reset_cli_dir(dir: &CliDir) {
    for entry in std::fs::read_dir(&dir.work).into_iter().flatten().flatten() {
        let path = entry.path();
        if entry.file_type().is_ok_and(|t| t.is_dir()) {
            let _ = std::fs::remove_dir_all(&path);
        } else {
            let _ = std::fs::remove_file(&path);
        }
    }
    for (name, bytes) in &dir.fixtures {
        std::fs::write(dir.work.join(name), bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// The argument vector of a `cli_args` input: NUL-separated arguments after `sdlc`. `None`
/// (the input is skipped) for more than 32 arguments, one over 256 bytes, or any argument
/// that could name a file outside the work directory or read stdin: one holding `/`, `\` or
/// `..`, or `-` itself. So every path is a bare name in the work directory.
pub fn cli_argv(data: &[u8]) -> Option<Vec<std::ffi::OsString>> {
    use std::os::unix::ffi::OsStrExt;
    let args: Vec<&[u8]> = if data.is_empty() {
        Vec::new()
    } else {
        data.split(|&b| b == 0).collect()
    };
    if args.len() > 32 {
        return None;
    }
    let mut argv = vec![std::ffi::OsString::from("sdlc")];
    for a in args {
        let unsafe_path = a.contains(&b'/')
            || a.contains(&b'\\')
            || a.windows(2).any(|w| w == b"..")
            || a == b"-";
        if a.len() > 256 || unsafe_path {
            return None;
        }
        argv.push(std::ffi::OsStr::from_bytes(a).to_os_string());
    }
    Some(argv)
}

/// Arbitrary arguments → the CLI's clap definition → (with [`cli_bound`]'s fuzz options)
/// the command, in-process, in a temporary work directory holding a tiny scene and its
/// parts: exit status 0, 1 or 2, never a panic; nothing written beside the work directory and
/// no temporary file left in it; a failure says something; `check --format json` prints one
/// JSON object per line. Returns the exit status (`None` for a skipped input).
pub fn cli_args(data: &[u8]) -> Option<u8> {
    let argv = cli_argv(data)?;
    let dir = cli_dir();
    reset_cli_dir(dir);
    std::env::set_current_dir(&dir.work)
        .unwrap_or_else(|e| panic!("cd {}: {e}", dir.work.display()));
    // (exit status, whether stdout is `check --format json`, clap's message)
    let ((status, json, usage), out) = sdlc::output::capture(|| match sdlc::parse(argv) {
        Ok(mut cli) => {
            if !cli_bound(&mut cli) {
                return (None, false, String::new());
            }
            let json = matches!(&cli.command, sdlc::args::Command::Check(a)
                if a.diag.format == sdlc::args::FormatArg::Json);
            (Some(sdlc::run(&cli)), json, String::new())
        }
        Err(e) => {
            let status = e.exit_code();
            assert!(status == 0 || status == 2, "clap exit status {status}");
            (Some(status as u8), false, e.render().to_string())
        }
    });
    let status = status?;
    assert!(status <= 2, "exit status {status}");
    if status != 0 {
        assert!(
            !(out.stderr.is_empty() && out.stdout.is_empty() && usage.is_empty()),
            "exit status {status} without a word"
        );
    }
    if json {
        for line in String::from_utf8_lossy(&out.stdout).lines() {
            if let Err(e) = serde_json::from_str::<serde_json::Value>(line) {
                panic!("check --format json printed a line that is not JSON ({e}): {line}");
            }
        }
    }
    let beside: Vec<_> = std::fs::read_dir(&dir.root)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.file_name())
        .filter(|n| n != "work")
        .collect();
    assert!(
        beside.is_empty(),
        "written beside the work directory: {beside:?}"
    );
    for entry in std::fs::read_dir(&dir.work).into_iter().flatten().flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        assert!(
            !(name.starts_with('.') && name.ends_with(".tmp")),
            "temporary file {name} left behind"
        );
    }
    Some(status)
}

/// Renders `scene` at 4×4, one sample, one thread: an error list or an image of the right
/// size, never a panic.
/// Recursion depth the fuzzers render with at most. A scene may legitimately ask for 4096
/// secondary rays a camera ray (the tracer's cap) through dozens of coincident CSG teapots:
/// two seconds for 4×4 pixels, which libFuzzer reports as a timeout and which then fills the
/// corpus with slow inputs. Depth 5 keeps every shading path at most 63 rays a pixel.
const FUZZ_MAX_DEPTH: u32 = 5;

pub fn render_small(scene: &sdlc_ir::Scene) {
    let capped;
    let scene = if scene.settings.max_recursion_depth > FUZZ_MAX_DEPTH {
        let mut s = scene.clone();
        s.settings.max_recursion_depth = FUZZ_MAX_DEPTH;
        capped = s;
        &capped
    } else {
        scene
    };
    let options = sdlc_render::RenderOptions {
        width: 4,
        height: 4,
        spp: 1,
        seed: 1,
        threads: 1,
        ..sdlc_render::RenderOptions::default()
    };
    let rows = std::sync::atomic::AtomicU32::new(0);
    let progress = |_: u32| {
        rows.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    match sdlc_render::render(scene, &options, Path::new(FUZZ_BASE_DIR), &progress) {
        Ok(out) => {
            assert_eq!((out.image.width, out.image.height), (4, 4));
            assert_eq!(out.image.rgb.len(), 4 * 4 * 3);
            assert!(out.prepare_seconds.is_finite() && out.trace_seconds.is_finite());
            assert!(
                out.stats.primary >= 16,
                "fewer primary rays than pixels: {:?}",
                out.stats
            );
        }
        Err(diags) => {
            let sources = SourceMap::new();
            for d in &diags {
                check_one_diagnostic_shape(d);
            }
            for config in all_configs() {
                let _ = render_diags(&diags, &sources, &config);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// tokens and AST

fn check_tokens(data: &[u8]) {
    let mut last = 0u32;
    for (tok, span) in sdlc_lexer::lex(data) {
        assert!(
            span.start >= last && span.start < span.end && span.end as usize <= data.len(),
            "token span {span:?} out of order or range (previous end {last}, len {})",
            data.len()
        );
        let bytes = &data[span.start as usize..span.end as usize];
        match tok {
            sdlc_lexer::Token::LBrace => assert_eq!(bytes, b"{"),
            sdlc_lexer::Token::RBrace => assert_eq!(bytes, b"}"),
            sdlc_lexer::Token::Number { value, .. } => assert!(value.is_finite()),
            _ => assert!(
                !bytes.iter().any(|b| b" \t\r\n\x0b\x0c{}!".contains(b)),
                "word token {span:?} holds a separator"
            ),
        }
        last = span.end;
    }
}

fn check_span(span: Span, file: FileId, len: usize, what: &str) {
    assert_eq!(span.file, file, "{what} span in the wrong file");
    assert!(
        span.start <= span.end && span.end as usize <= len,
        "{what} span {span} outside the input (len {len})"
    );
}

fn check_ast(scene: &ast::Scene, file: FileId, data: &[u8]) {
    // (statements, the end of the previous sibling) pairs; iterative, like the compiler.
    let mut work: Vec<&[ast::Stmt]> = vec![&scene.stmts];
    while let Some(stmts) = work.pop() {
        let mut prev_end = 0u32;
        for stmt in stmts {
            check_span(stmt.span, file, data.len(), "statement");
            assert!(
                stmt.span.start >= prev_end,
                "statement {} starts before the previous one ends ({prev_end})",
                stmt.span
            );
            prev_end = stmt.span.end;
            match &stmt.kind {
                ast::StmtKind::Command(cmd) => {
                    check_span(cmd.keyword_span, file, data.len(), "keyword");
                    assert_eq!(
                        slice(data, cmd.keyword_span),
                        cmd.keyword.name().as_bytes(),
                        "keyword span does not spell `{}`",
                        cmd.keyword.name()
                    );
                    assert!(within(cmd.keyword_span, stmt.span));
                    for arg in &cmd.args {
                        check_span(arg.span, file, data.len(), "argument");
                        assert!(
                            within(arg.span, stmt.span),
                            "argument outside its statement"
                        );
                        let text = slice(data, arg.span);
                        match &arg.value {
                            ast::ArgValue::Word => assert_eq!(
                                arg.word(data).map(str::as_bytes),
                                Some(text),
                                "a word argument is not ASCII text"
                            ),
                            ast::ArgValue::Number(n) => {
                                assert!(n.is_finite(), "non-finite number argument");
                                let lexed = sdlc_lexer::classify(text);
                                assert!(
                                    matches!(lexed, sdlc_lexer::Token::Number { value, .. } if value.to_bits() == n.to_bits()),
                                    "number argument {n} is not what its span spells"
                                );
                            }
                        }
                    }
                }
                ast::StmtKind::Def(def) => {
                    check_span(def.def_span, file, data.len(), "def");
                    check_span(def.name.span, file, data.len(), "def name");
                    check_span(def.open, file, data.len(), "def `{`");
                    assert_eq!(slice(data, def.name.span), def.name.text.as_bytes());
                    assert_eq!(slice(data, def.open), b"{");
                    if let Some(close) = def.close {
                        check_span(close, file, data.len(), "def `}`");
                        assert_eq!(slice(data, close), b"}");
                        assert!(close.start >= def.open.end);
                    }
                    for s in &def.body {
                        assert!(
                            s.span.start >= def.open.end,
                            "body statement before the `{{`"
                        );
                    }
                    work.push(&def.body);
                }
                ast::StmtKind::Use(name) => {
                    check_span(name.span, file, data.len(), "use name");
                    assert_eq!(slice(data, name.span), name.text.as_bytes());
                    assert!(within(name.span, stmt.span));
                }
                ast::StmtKind::Error => {}
            }
        }
    }
}

fn slice(data: &[u8], span: Span) -> &[u8] {
    data.get(span.range()).unwrap_or(&[])
}

fn within(inner: Span, outer: Span) -> bool {
    inner.start >= outer.start && inner.end <= outer.end
}

// ---------------------------------------------------------------------------------------------
// diagnostics

/// The formats [`check_diagnostics`] renders: `json` carries the colourless `human`
/// rendering in its `rendered` field (the same code path as `--format human` without colour),
/// so `human` is rendered again only with colour.
fn checked_configs() -> [Config; 3] {
    [
        Config {
            format: Format::Human,
            color: true,
        },
        Config {
            format: Format::Short,
            color: false,
        },
        Config {
            format: Format::Json,
            color: false,
        },
    ]
}

/// Every format, for the renderer's errors (rare and short).
fn all_configs() -> [Config; 4] {
    [
        Config {
            format: Format::Human,
            color: false,
        },
        Config {
            format: Format::Human,
            color: true,
        },
        Config {
            format: Format::Short,
            color: false,
        },
        Config {
            format: Format::Json,
            color: false,
        },
    ]
}

fn check_one_diagnostic_shape(d: &Diagnostic) {
    assert!(!d.message.is_empty(), "{:?} with an empty message", d.code);
    assert!(
        !d.message.contains(['\n', '\r']),
        "{:?} message spans lines: {:?}",
        d.code,
        d.message
    );
    assert_eq!(
        d.labels.iter().filter(|l| l.primary).count(),
        1,
        "{:?} `{}` must have exactly one primary label",
        d.code,
        d.message
    );
}

/// How many diagnostics of one input [`check_diagnostics`] renders in the `short` format
/// (one line each, cheap).
pub const MAX_RENDERED: usize = 200;

/// How many it renders with source snippets: the first [`FIRST_RENDERED`] of every input in
/// `json` (whose `rendered` field is the colourless `human` rendering), and on one input in
/// [`SNIPPET_SAMPLE`] (by a hash of the source text) also the first of each further
/// diagnostic code, up to this many, in `json` and in `human` with colour. The snippet renderer costs tens of microseconds per
/// diagnostic (most of the fuzz bodies' time before) and renders one diagnostic at a time
/// (the renderers share only a source cache), so a diagnostic of a code already rendered
/// adds time, not paths; the sample keeps every code's rendering in reach.
pub const MAX_RENDERED_SNIPPETS: usize = 12;
/// See [`MAX_RENDERED_SNIPPETS`].
pub const FIRST_RENDERED: usize = 2;
/// See [`MAX_RENDERED_SNIPPETS`].
pub const SNIPPET_SAMPLE: u64 = 4;

/// FNV-1a of the sources' text: which inputs render more snippets, the same every run.
fn sampled(sources: &SourceMap) -> bool {
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    for id in 0..u32::MAX {
        let Some(file) = sources.get(FileId(id)) else {
            break;
        };
        for &b in file.bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h.is_multiple_of(SNIPPET_SAMPLE)
}

/// Checks the shape of every diagnostic against `sources`, renders the first
/// [`MAX_RENDERED`] in the `short` format and a selection with snippets
/// ([`MAX_RENDERED_SNIPPETS`]) in `json` and, on sampled inputs, `human` with colour.
pub fn check_diagnostics(diags: &[Diagnostic], sources: &SourceMap) {
    for d in diags {
        check_one_diagnostic_shape(d);
        let spans = d
            .labels
            .iter()
            .map(|l| l.span)
            .chain(d.fixes.iter().map(|f| f.span))
            .chain(d.expansion.iter().flat_map(|e| [e.use_span, e.def_span]));
        for span in spans {
            let file = sources
                .get(span.file)
                .unwrap_or_else(|| panic!("{:?} points into unknown file {:?}", d.code, span.file));
            assert!(
                span.start <= span.end && span.end as usize <= file.len(),
                "{:?} `{}`: span {span} outside `{}` (len {})",
                d.code,
                d.message,
                file.name(),
                file.len()
            );
        }
    }
    let short = &diags[..diags.len().min(MAX_RENDERED)];
    let more = !diags.is_empty() && sampled(sources);
    let mut codes = Vec::new();
    let mut snippets = Vec::new();
    for (i, d) in diags.iter().enumerate() {
        if snippets.len() == MAX_RENDERED_SNIPPETS || (i >= FIRST_RENDERED && !more) {
            break;
        }
        if i < FIRST_RENDERED || !codes.contains(&d.code) {
            codes.push(d.code);
            snippets.push(d.clone());
        }
    }
    for config in checked_configs() {
        let diags = match config.format {
            Format::Short => short,
            // `human` with colour is `json`'s `rendered` plus escape codes: sampled inputs only.
            Format::Human if !more => &[],
            _ => &snippets[..],
        };
        let out = render_diags(diags, sources, &config);
        if diags.is_empty() {
            assert!(out.is_empty());
            continue;
        }
        if config.format == Format::Json {
            let lines: Vec<&str> = out.lines().collect();
            assert_eq!(lines.len(), diags.len(), "json: one line per diagnostic");
            for line in lines {
                if let Err(e) = serde_json::from_str::<serde_json::Value>(line) {
                    panic!("json diagnostic is not JSON ({e}): {line}");
                }
            }
        } else if config.format == Format::Short {
            assert_eq!(out.lines().count(), diags.len(), "short: one line each");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// IR

fn to_json(scene: &sdlc_ir::Scene) -> String {
    let json = sdlc_ir::to_json(scene, false);
    assert!(!json.is_empty(), "IR does not serialise");
    json
}

fn from_json(json: &str) -> sdlc_ir::Scene {
    match sdlc_ir::from_json(FileId(0), json.as_bytes()) {
        Ok(s) => s,
        Err(diags) => panic!(
            "IR JSON written by sdlc does not read back: {:?}",
            diags.iter().map(|d| &d.message).collect::<Vec<_>>()
        ),
    }
}

fn has_non_finite(scene: &sdlc_ir::Scene) -> bool {
    let mut bad = false;
    numbers(scene, |_, x| bad |= !x.is_finite());
    bad
}

/// Calls `f(what, x)` for every `f64` of the scene.
fn numbers(scene: &sdlc_ir::Scene, mut f: impl FnMut(&str, f64)) {
    let s = &scene.settings;
    for x in s.background.iter().chain(&s.global_ambient) {
        f("settings", *x);
    }
    f("settings", s.min_reflectivity);
    f("settings", s.min_transparency);
    let c = &s.camera;
    for x in c.eye.iter().chain(&c.look).chain(&c.up) {
        f("camera", *x);
    }
    f("camera", c.view_angle);
    for l in &scene.lights {
        for x in l.position.iter().chain(&l.color) {
            f("light", *x);
        }
    }
    for m in &scene.materials {
        for field in m.fields() {
            match field {
                MaterialField::Colour(_, c) => c.iter().for_each(|x| f("material", *x)),
                MaterialField::Scalar(_, x) => f("material", x),
                MaterialField::Texture(_) => {}
                MaterialField::Parameters(p) => p.iter().for_each(|x| f("material parameter", *x)),
            }
        }
    }
    for t in &scene.transforms {
        for x in &t.0 {
            f("transform", *x);
        }
    }
    for n in &scene.nodes {
        if let sdlc_ir::Node::Primitive {
            shape: sdlc_ir::Shape::TaperedCylinder(s),
            ..
        } = n
        {
            f("tapered cylinder", *s);
        }
    }
    for m in &scene.meshes {
        for v in m.vertices.iter().chain(&m.normals) {
            for x in v {
                f("mesh", *x);
            }
        }
    }
}

/// The IR invariants of `sdlc_ir`'s crate docs, checked independently of `sdlc_ir::validate`.
pub fn check_ir(scene: &sdlc_ir::Scene, source_len: usize) {
    assert_eq!(scene.format, sdlc_ir::FORMAT);
    assert_eq!(scene.version, sdlc_ir::VERSION);
    numbers(scene, |what, x| {
        assert!(x.is_finite(), "non-finite {what} number {x} in the IR")
    });
    let (nt, nm, nmesh) = (
        scene.transforms.len(),
        scene.materials.len(),
        scene.meshes.len(),
    );
    for (i, node) in scene.nodes.iter().enumerate() {
        match node {
            sdlc_ir::Node::Primitive {
                shape,
                transform,
                material,
            } => {
                assert!(transform.index() < nt, "node {i}: transform out of range");
                assert!(material.index() < nm, "node {i}: material out of range");
                if let sdlc_ir::Shape::Mesh(m) = shape {
                    assert!(m.index() < nmesh, "node {i}: mesh out of range");
                }
            }
            sdlc_ir::Node::Boolean { left, right, .. } => {
                assert!(
                    left.index() < i && right.index() < i,
                    "node {i}: boolean operand does not point backwards"
                );
            }
        }
    }
    for o in &scene.objects {
        assert!(o.index() < scene.nodes.len(), "object out of range");
    }
    for (mi, mesh) in scene.meshes.iter().enumerate() {
        for (fi, face) in mesh.faces.iter().enumerate() {
            assert!(
                face.vertices.len() >= 3,
                "mesh {mi} face {fi}: < 3 vertices"
            );
            assert_eq!(face.vertices.len(), face.normals.len());
            for &v in &face.vertices {
                assert!((v as usize) < mesh.vertices.len(), "mesh {mi} face {fi}");
            }
            for &n in &face.normals {
                assert!((n as usize) < mesh.normals.len(), "mesh {mi} face {fi}");
            }
        }
    }
    let o = &scene.origins;
    if !o.is_empty() {
        // Each table is parallel to its arena when it is there at all.
        for (what, have, want) in [
            ("nodes", o.nodes.len(), scene.nodes.len()),
            ("lights", o.lights.len(), scene.lights.len()),
            ("materials", o.materials.len(), scene.materials.len()),
        ] {
            assert!(
                have == 0 || have == want,
                "origins.{what} has {have} entries for {want}"
            );
        }
        for origin in o.nodes.iter().chain(&o.lights).chain(&o.materials) {
            let [start, end] = origin.span;
            assert!(
                start <= end && end as usize <= source_len,
                "origin span out of range"
            );
            assert!(origin.line >= 1 && origin.column >= 1);
            for site in &origin.expansion {
                let [s, e] = site.span;
                assert!(
                    s <= e && e as usize <= source_len,
                    "expansion span out of range"
                );
            }
        }
    }
}

/// Fuzz target `fmt`: on any input without syntax errors (in Hill's dialect) the formatter
/// ([`fmt_in`]) is idempotent, keeps every token and comment and keeps the IR.
pub fn fmt(data: &[u8]) {
    fmt_in(data, sdlc_parser::Dialect::Hill, Path::new(FUZZ_BASE_DIR));
}

/// The formatter's properties on `data` in `dialect`, with mesh and pixmap paths resolved
/// against `base_dir`; panics when one breaks. Returns whether the input was formatted (it
/// had no syntax errors).
///
/// - `format` refuses exactly the inputs whose parse has an error;
/// - the output has the same tokens (kinds and bytes) as the input, and the same comments
///   (trailing whitespace aside), in order;
/// - formatting the output changes nothing;
/// - the IR without origins, and the diagnostics' codes, severities and messages, are equal.
pub fn fmt_in(data: &[u8], dialect: sdlc_parser::Dialect, base_dir: &Path) -> bool {
    let has_errors = sdlc_parser::parse_in(FileId(0), data, dialect)
        .1
        .iter()
        .any(Diagnostic::is_error);
    let formatted = match sdlc_fmt::format(data, dialect) {
        Ok(f) => f,
        Err(errors) => {
            assert!(has_errors && !errors.is_empty(), "refused without errors");
            return false;
        }
    };
    assert!(!has_errors, "formatted an input with syntax errors");
    assert_eq!(
        token_texts(data),
        token_texts(&formatted),
        "the formatter changed the tokens"
    );
    assert_eq!(
        comments(data),
        comments(&formatted),
        "the formatter changed the comments"
    );
    let again = sdlc_fmt::format(&formatted, dialect).expect("formatted output parses");
    assert!(again == formatted, "the formatter is not idempotent");
    let mut opts = fuzz_options();
    opts.dialect = dialect;
    let compiled = |bytes: &[u8]| {
        let mut sources = SourceMap::new();
        let file = sources.add(FILE_NAME, bytes.to_vec());
        let (mut scene, diags) = sdlc_lower::compile_with(&sources, file, base_dir, &opts);
        scene.origins = sdlc_ir::Origins::default();
        let diags: Vec<_> = diags
            .iter()
            .map(|d| (d.code, d.severity, d.message.clone()))
            .collect();
        (sdlc_ir::to_json(&scene, false), diags)
    };
    let (ir, diags) = compiled(data);
    let (ir2, diags2) = compiled(&formatted);
    assert!(ir == ir2, "the formatter changed the IR");
    assert_eq!(diags, diags2, "the formatter changed the diagnostics");
    true
}

/// Every token's kind and bytes, in order.
fn token_texts(data: &[u8]) -> Vec<(String, &[u8])> {
    sdlc_lexer::lex(data)
        .into_iter()
        .map(|(t, s)| {
            (
                format!("{t:?}"),
                data.get(s.start as usize..s.end as usize).unwrap_or(&[]),
            )
        })
        .collect()
}

/// Every comment's text without trailing whitespace, in order. A comment starts at the first
/// `!` of a line (no token contains one) and runs to the end of the line.
fn comments(data: &[u8]) -> Vec<&[u8]> {
    data.split(|&b| b == b'\n')
        .filter_map(|line| {
            let at = line.iter().position(|&b| b == b'!')?;
            let text = &line[at..];
            let end = text
                .iter()
                .rposition(|b| !matches!(b, b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c'))
                .map_or(0, |i| i + 1);
            Some(&text[..end])
        })
        .collect()
}

/// Fuzz target `lsp`: the bytes are a session, one JSON-RPC message body per line (as
/// [`lsp_session`] writes them, or anything else), fed in order to the language server with
/// its check options for fuzzing. The server never panics; every request before `exit`
/// gets exactly one response with its id, and every line that is not a message an error.
pub fn lsp(data: &[u8]) {
    let incoming: Vec<sdlc_lsp::Incoming> = data
        .split(|&b| b == b'\n')
        .filter(|l| !l.is_empty())
        .map(sdlc_lsp::parse_body)
        .collect();
    // What must be answered: requests (by id) and malformed lines, up to `exit`.
    let mut expected_ids = Vec::new();
    let mut malformed = 0usize;
    for m in &incoming {
        match m {
            sdlc_lsp::Incoming::Message(lsp_server::Message::Request(r)) => {
                expected_ids.push(serde_json::to_value(&r.id).unwrap_or_default());
            }
            sdlc_lsp::Incoming::Message(lsp_server::Message::Notification(n))
                if n.method == "exit" =>
            {
                break;
            }
            sdlc_lsp::Incoming::Malformed(_) => malformed += 1,
            sdlc_lsp::Incoming::Message(_) => {}
        }
    }
    let mut options = sdlc_driver::Options {
        lower: fuzz_options(),
        ..Default::default()
    };
    options.max_input_mib = 64;
    let out = sdlc_lsp::run_script(sdlc_lsp::Config { options }, incoming);
    let responses: Vec<&serde_json::Value> =
        out.iter().filter(|m| m.get("method").is_none()).collect();
    let null_errors = responses
        .iter()
        .filter(|r| r.get("id") == Some(&serde_json::Value::Null))
        .count();
    let answered: Vec<serde_json::Value> = responses
        .iter()
        .filter_map(|r| r.get("id").cloned())
        .filter(|id| !id.is_null())
        .collect();
    assert!(
        responses.len() == expected_ids.len() + malformed,
        "{} responses to {} requests and {malformed} malformed messages",
        responses.len(),
        expected_ids.len()
    );
    for id in &expected_ids {
        assert!(answered.contains(id), "request {id} was not answered");
    }
    assert!(
        null_errors <= malformed,
        "an id-less response to a well-formed message"
    );
    for m in &out {
        assert!(m.get("jsonrpc").is_some() || m.get("id").is_some() || m.get("method").is_some());
    }
}

/// A session over the document `text` (lossily decoded), in the format [`lsp`] reads:
/// initialize, open, then hover, completion, definition, references, rename, formatting,
/// range formatting, symbols, tokens, folding and code actions at positions spread over the
/// text and past its end (including inside multi-byte characters), a change, shutdown, exit.
pub fn lsp_session(text: &[u8]) -> Vec<u8> {
    use serde_json::json;
    let text = String::from_utf8_lossy(text).into_owned();
    let uri = format!("file://{FUZZ_BASE_DIR}/scene.sdl");
    let doc = json!({"uri": uri});
    let lines = text.split('\n').count() as u32;
    let mut msgs = vec![
        json!({"jsonrpc": "2.0", "id": 0, "method": "initialize", "params": {"capabilities": {}}}),
        json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}),
        json!({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {"textDocument": {"uri": uri, "languageId": "sdl", "version": 1, "text": text}}}),
    ];
    let mut id = 1;
    let mut req = |method: &str, params: serde_json::Value, msgs: &mut Vec<serde_json::Value>| {
        msgs.push(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        id += 1;
    };
    for (line, character) in [
        (0, 0),
        (0, 3),
        (lines / 2, 1),
        (lines.saturating_sub(1), 2),
        (lines + 5, 0),
        (1, 999),
    ] {
        let pos = json!({"textDocument": doc, "position": {"line": line, "character": character}});
        req("textDocument/hover", pos.clone(), &mut msgs);
        req("textDocument/completion", pos.clone(), &mut msgs);
        req("textDocument/definition", pos.clone(), &mut msgs);
        let mut refs = pos.clone();
        refs["context"] = json!({"includeDeclaration": true});
        req("textDocument/references", refs, &mut msgs);
        req("textDocument/prepareRename", pos.clone(), &mut msgs);
        let mut rename = pos.clone();
        rename["newName"] = json!("renamed");
        req("textDocument/rename", rename, &mut msgs);
    }
    let range = json!({"start": {"line": 0, "character": 0}, "end": {"line": lines / 2 + 1, "character": 0}});
    let opts = json!({"tabSize": 2, "insertSpaces": true});
    req(
        "textDocument/formatting",
        json!({"textDocument": doc, "options": opts}),
        &mut msgs,
    );
    req(
        "textDocument/rangeFormatting",
        json!({"textDocument": doc, "range": range, "options": opts}),
        &mut msgs,
    );
    req(
        "textDocument/documentSymbol",
        json!({"textDocument": doc}),
        &mut msgs,
    );
    req(
        "textDocument/semanticTokens/full",
        json!({"textDocument": doc}),
        &mut msgs,
    );
    req(
        "textDocument/foldingRange",
        json!({"textDocument": doc}),
        &mut msgs,
    );
    req(
        "textDocument/codeAction",
        json!({"textDocument": doc, "range": range, "context": {"diagnostics": []}}),
        &mut msgs,
    );
    msgs.push(json!({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {"textDocument": {"uri": uri, "version": 2}, "contentChanges": [{"range": range, "text": "sphere\n"}]}}));
    req(
        "textDocument/semanticTokens/full",
        json!({"textDocument": doc}),
        &mut msgs,
    );
    req("shutdown", serde_json::Value::Null, &mut msgs);
    msgs.push(json!({"jsonrpc": "2.0", "method": "exit"}));
    let mut out = Vec::new();
    for m in msgs {
        out.extend_from_slice(m.to_string().as_bytes());
        out.push(b'\n');
    }
    out
}
