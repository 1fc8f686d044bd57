//! Regions and tiles: every scene in `scenes/`, split into N = 1, 3, 4 and 7 bands (and a
//! grid of odd rectangles), with uniform and adaptive sampling, gives back the one-shot render
//! bit for bit — the linear colours, not only the bytes — because every sample is a function
//! of the pixel's position in the whole image and the seed only.

use sdlc_render::film::adaptive::AdaptiveOptions;
use sdlc_render::{Region, RenderOptions, RenderOutput};
use sdlc_span::SourceMap;
use std::path::{Path, PathBuf};

const W: u32 = 40;
const H: u32 = 30;

fn scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("scenes/ is readable")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "sdl"))
        .collect();
    v.sort();
    assert!(v.len() >= 5, "the committed scenes are found");
    v
}

fn compile(path: &Path) -> sdlc_ir::Scene {
    let mut sources = SourceMap::new();
    let bytes = std::fs::read(path).expect("scene is readable");
    let id = sources.add(path.display().to_string(), bytes);
    let base = path.parent().unwrap_or(Path::new("."));
    let (scene, diags) = sdlc_lower::compile(&sources, id, base);
    assert!(
        !diags.iter().any(|d| d.is_error()),
        "{} compiles",
        path.display()
    );
    scene
}

fn render(scene: &sdlc_ir::Scene, o: &RenderOptions, base: &Path) -> RenderOutput {
    sdlc_render::render(scene, o, base, &|_| {}).expect("renders")
}

/// Pastes `part` (the render of `r`) into the `W × H` buffers `rgb` / `linear`.
fn paste(rgb: &mut [u8], linear: &mut [f64], r: Region, part: &RenderOutput) {
    assert_eq!(
        (part.image.width, part.image.height),
        (r.width(), r.height())
    );
    for y in 0..r.height() {
        for x in 0..r.width() {
            let src = ((y * r.width() + x) * 3) as usize;
            let dst = (((r.y0 + y) * W + r.x0 + x) * 3) as usize;
            rgb[dst..dst + 3].copy_from_slice(&part.image.rgb[src..src + 3]);
            linear[dst..dst + 3].copy_from_slice(&part.linear[src..src + 3]);
        }
    }
}

fn check_partition(
    name: &str,
    scene: &sdlc_ir::Scene,
    o: &RenderOptions,
    base: &Path,
    parts: &[Region],
) {
    let whole = render(scene, o, base);
    let mut rgb = vec![0u8; (W * H * 3) as usize];
    let mut linear = vec![f64::NAN; (W * H * 3) as usize];
    let mut covered = 0;
    for &r in parts {
        let part = render(
            scene,
            &RenderOptions {
                region: Some(r),
                ..o.clone()
            },
            base,
        );
        covered += r.width() * r.height();
        paste(&mut rgb, &mut linear, r, &part);
    }
    assert_eq!(covered, W * H, "{name}: the parts cover the image once");
    assert!(
        rgb == whole.image.rgb,
        "{name}: assembled bytes differ from the one-shot render"
    );
    let same = linear
        .iter()
        .zip(&whole.linear)
        .all(|(a, b)| a.to_bits() == b.to_bits());
    assert!(
        same,
        "{name}: assembled linear colours differ from the one-shot render"
    );
}

#[test]
fn bands_and_rectangles_reassemble_every_scene_bit_for_bit() {
    for path in scenes() {
        let scene = compile(&path);
        let base = path.parent().unwrap_or(Path::new("."));
        let uniform = RenderOptions {
            width: W,
            height: H,
            spp: 3,
            seed: 7,
            threads: 2,
            ..RenderOptions::default()
        };
        let adaptive = RenderOptions {
            adaptive: Some(AdaptiveOptions {
                threshold: 0.05,
                max_depth: 2,
                ..AdaptiveOptions::default()
            }),
            ..uniform.clone()
        };
        // The neighbour test needs a one-pixel margin of samples around every part.
        let neighbours = RenderOptions {
            adaptive: Some(AdaptiveOptions {
                threshold: 0.05,
                max_depth: 2,
                neighbours: true,
                ..AdaptiveOptions::default()
            }),
            ..uniform.clone()
        };
        // The Sobol sampler through a wide filter written as sRGB, and the `--quality`
        // presets (Sobol refinement; preset 1 on half the corner lattice).
        let filtered = RenderOptions {
            spp: 4,
            sampler: sdlc_render::film::sampler::SamplerKind::Sobol,
            filter: sdlc_render::film::filter::Filter::Mitchell,
            encoding: sdlc_render::film::encoding::Encoding::Srgb,
            ..uniform.clone()
        };
        let preset = |n| {
            sdlc_render::film::quality::preset(n)
                .expect("a preset")
                .apply(&uniform)
        };
        let (coarse, fine) = (preset(1), preset(4));
        for o in [&filtered, &coarse, &fine, &neighbours] {
            let one = RenderOptions {
                threads: 1,
                ..o.clone()
            };
            assert!(
                render(&scene, o, base).image.rgb == render(&scene, &one, base).image.rgb,
                "{}: 1 and 2 threads differ",
                path.display()
            );
        }
        for (mode, o) in [
            ("uniform", &uniform),
            ("adaptive", &adaptive),
            ("adaptive neighbours", &neighbours),
            ("sobol mitchell srgb", &filtered),
            ("quality 1", &coarse),
            ("quality 4", &fine),
        ] {
            for n in [1, 3, 4, 7] {
                let bands: Vec<Region> = (0..n)
                    .map(|k| Region::tile(k, n, W, H).expect("a band"))
                    .collect();
                let name = format!("{} {mode} N = {n}", path.display());
                check_partition(&name, &scene, o, base, &bands);
            }
            // Rectangles that cut rows and columns at odd places.
            let xs = [0, 7, 23, W];
            let ys = [0, 11, 12, H];
            let mut grid = Vec::new();
            for y in ys.windows(2) {
                for x in xs.windows(2) {
                    grid.push(Region {
                        x0: x[0],
                        y0: y[0],
                        x1: x[1],
                        y1: y[1],
                    });
                }
            }
            let name = format!("{} {mode} grid", path.display());
            check_partition(&name, &scene, o, base, &grid);
        }
    }
}

#[test]
fn tiles_partition_any_image_into_bands() {
    for (w, h) in [(1, 1), (5, 3), (640, 480), (7, 1000)] {
        for n in 1..=h.min(12) {
            let mut next = 0;
            for k in 0..n {
                let t = Region::tile(k, n, w, h).expect("k < n <= h gives a band");
                assert_eq!((t.x0, t.x1, t.y0), (0, w, next));
                assert!(t.height() == h / n || t.height() == h / n + 1);
                next = t.y1;
            }
            assert_eq!(next, h);
        }
    }
    assert_eq!(Region::tile(4, 4, 10, 10), None);
    assert_eq!(Region::tile(0, 0, 10, 10), None);
    assert_eq!(Region::tile(3, 11, 10, 10), None, "more bands than rows");
    assert_eq!(Region::tile(0, 1, 0, 10), None);
}

#[test]
fn a_region_outside_the_image_renders_nothing() {
    let path = scenes().remove(0);
    let scene = compile(&path);
    let o = RenderOptions {
        width: W,
        height: H,
        region: Some(Region {
            x0: W + 5,
            y0: 0,
            x1: W + 9,
            y1: H,
        }),
        ..RenderOptions::default()
    };
    let out = render(&scene, &o, path.parent().unwrap_or(Path::new(".")));
    assert_eq!((out.image.width, out.image.height), (0, H));
    assert!(out.image.rgb.is_empty());
    assert_eq!(out.stats.primary, 0);
}
