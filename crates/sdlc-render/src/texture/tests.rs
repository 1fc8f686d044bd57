use super::*;
use std::path::PathBuf;

fn material(texture: i32, parameters: &[f64]) -> sdlc_ir::Material {
    sdlc_ir::Material {
        texture,
        parameters: parameters.to_vec(),
        ..Default::default()
    }
}

fn eval(t: &Textures, texture: i32, params: &[f64], p: DVec3) -> DVec3 {
    t.eval(&material(texture, params), p, DVec2::new(0.5, 0.5))
}

#[test]
fn checkerboard_follows_the_jump_function() {
    let t = Textures::default();
    let grey = |x: f64, y: f64, z: f64, params: &[f64]| eval(&t, -1, params, DVec3::new(x, y, z)).x;
    // Defaults: cell 0.5, even cells 1, odd cells 0.2; the cell [0, s)³ is even.
    assert_eq!(grey(0.1, 0.1, 0.1, &[]), 1.0);
    assert_eq!(grey(0.6, 0.1, 0.1, &[]), 0.2);
    assert_eq!(grey(0.6, 0.6, 0.1, &[]), 1.0);
    assert_eq!(grey(0.6, 0.6, 0.6, &[]), 0.2);
    // Floor, not truncation: just below zero is the next cell (Hill's offset A).
    assert_eq!(grey(-0.1, 0.1, 0.1, &[]), 0.2);
    assert_eq!(grey(-0.1, -0.1, 0.1, &[]), 1.0);
    assert_eq!(grey(0.0, 0.0, 0.0, &[]), 1.0);
    assert_eq!(grey(0.5, 0.0, 0.0, &[]), 0.2);
    // Parameters: cell size 2, factors 0.9 and 0.1.
    assert_eq!(grey(1.9, 0.0, 0.0, &[2.0, 0.9, 0.1]), 0.9);
    assert_eq!(grey(2.1, 0.0, 0.0, &[2.0, 0.9, 0.1]), 0.1);
    // A bad cell size falls back to the default; huge coordinates do not overflow.
    assert_eq!(grey(0.6, 0.1, 0.1, &[-1.0]), 0.2);
    assert_eq!(grey(0.6, 0.1, 0.1, &[f64::NAN]), 0.2);
    assert!([1.0, 0.2].contains(&grey(1e300, -1e300, 3e20, &[])));
    assert!([1.0, 0.2].contains(&grey(f64::INFINITY, f64::NAN, 0.0, &[])));
    // All three channels are the same grey.
    let c = eval(&t, -1, &[], DVec3::new(0.6, 0.1, 0.1));
    assert_eq!(c, DVec3::splat(0.2));
}

#[test]
fn no_texture_and_unknown_codes_are_white() {
    let t = Textures::default();
    for code in [0, -4, -100, 1, 7, i32::MAX, i32::MIN] {
        assert_eq!(
            eval(&t, code, &[1.0, 2.0], DVec3::new(0.3, 0.7, 0.1)),
            DVec3::ONE,
            "{code}"
        );
    }
}

#[test]
fn wood_and_marble_are_deterministic_bounded_and_vary() {
    let t = Textures::default();
    for (code, lo, hi) in [(-2, 0.5, 1.0), (-3, 0.3, 1.0)] {
        let mut seen_lo = f64::INFINITY;
        let mut seen_hi = f64::NEG_INFINITY;
        for i in 0..2000 {
            let p = DVec3::new(
                (i as f64 * 0.618).sin() * 3.0,
                (i as f64 * 0.377).cos() * 3.0,
                (i as f64 * 0.111).sin() * 2.0,
            );
            let c = eval(&t, code, &[], p);
            assert_eq!(c, eval(&t, code, &[], p), "{code}: not deterministic");
            assert!(c.x == c.y && c.y == c.z);
            assert!(
                c.x >= lo - 1e-12 && c.x <= hi + 1e-12,
                "{code}: {c} out of [{lo}, {hi}]"
            );
            seen_lo = seen_lo.min(c.x);
            seen_hi = seen_hi.max(c.x);
        }
        assert!(
            seen_hi - seen_lo > 0.5 * (hi - lo),
            "{code}: hardly varies ({seen_lo}..{seen_hi})"
        );
        // Never NaN, whatever the input.
        for p in [DVec3::splat(f64::NAN), DVec3::splat(1e300), DVec3::ZERO] {
            assert!(
                eval(&t, code, &[0.0, f64::INFINITY, -1.0, 99.0], p).is_finite(),
                "{code}: {p}"
            );
        }
    }
    // Wood rings: light at whole multiples of the spacing when the wobble is off.
    let ring = |r: f64| eval(&t, -2, &[0.1, 0.0], DVec3::new(r, 0.0, 0.0)).x;
    assert!((ring(0.3) - 1.0).abs() < 1e-9);
    assert!((ring(0.35) - 0.5).abs() < 1e-9);
}

#[test]
fn noise_is_continuous_and_interpolates_the_lattice() {
    let mut prev = solid::noise(DVec3::new(0.0, 0.3, 0.7));
    for i in 1..=4000 {
        let p = DVec3::new(i as f64 * 1e-3, 0.3, 0.7);
        let n = solid::noise(p);
        assert!((0.0..=1.0).contains(&n));
        // Smoothstep weights have slope ≤ 1.5 per unit per lattice step.
        assert!((n - prev).abs() <= 1.5e-3 + 1e-12, "jump at {p}");
        prev = n;
    }
    // At lattice points the noise is the lattice value; the table is a permutation.
    for (i, j, k) in [(0, 0, 0), (3, 5, 7), (255, 1, 128)] {
        let p = DVec3::new(i as f64, j as f64, k as f64);
        assert_eq!(solid::noise(p), solid::lattice(i, j, k));
    }
    let mut perm = solid::PERM.to_vec();
    perm.sort_unstable();
    assert!(perm.iter().enumerate().all(|(i, &v)| v as usize == i));
    assert_ne!(solid::PERM[..8], [0, 1, 2, 3, 4, 5, 6, 7]);
    // Periodic with period 256 on the lattice.
    let p = DVec3::new(3.0, 5.0, 7.0);
    assert_eq!(
        solid::noise(p),
        solid::noise(p + DVec3::new(256.0, -512.0, 256.0))
    );
    for o in [1, 2, 5, 8] {
        let v = solid::turbulence(DVec3::new(1.3, -2.7, 0.4), o);
        assert!((0.0..=1.0).contains(&v));
    }
}

/// A fresh directory under the system temp dir for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sdlc-texture-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}

fn scene_with(pixmaps: &[(u32, &str)]) -> sdlc_ir::Scene {
    let mut s = sdlc_ir::Scene::empty();
    s.pixmaps = pixmaps
        .iter()
        .map(|&(slot, path)| sdlc_ir::Pixmap {
            slot,
            path: path.to_string(),
        })
        .collect();
    s
}

/// 2×2: top row red, green; bottom row blue, white.
const PIXELS: [u8; 12] = [255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255];

fn write(dir: &Path, name: &str, bytes: &[u8]) {
    std::fs::write(dir.join(name), bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
}

#[test]
fn pixmaps_load_from_bmp_png_and_ppm() {
    let dir = temp_dir("formats");
    for name in ["a.bmp", "a.png", "a.ppm"] {
        image::save_buffer(
            dir.join(name),
            &PIXELS,
            2,
            2,
            image::ExtendedColorType::Rgb8,
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    write(
        &dir,
        "ascii.ppm",
        b"P3\n# a comment\n2 2\n255\n255 0 0  0 255 0\n0 0 255  255 255 255\n",
    );
    // The content decides the format, not the name: a PNG called .bmp.
    let png = std::fs::read(dir.join("a.png")).unwrap_or_default();
    write(&dir, "lying.bmp", &png);
    let names = ["a.bmp", "a.png", "a.ppm", "ascii.ppm", "lying.bmp"];
    let slots: Vec<(u32, &str)> = names
        .iter()
        .enumerate()
        .map(|(i, n)| (i as u32 + 1, *n))
        .collect();
    let t = Textures::load(&scene_with(&slots), &dir).unwrap_or_else(|d| panic!("{d:?}"));
    let (red, green, blue) = (DVec3::X, DVec3::Y, DVec3::Z);
    for (slot, name) in &slots {
        let pm = t
            .pixmap(*slot)
            .unwrap_or_else(|| panic!("{name} not loaded"));
        assert_eq!((pm.width(), pm.height()), (2, 2), "{name}");
        assert_eq!(
            [
                pm.texel(0, 0),
                pm.texel(1, 0),
                pm.texel(0, 1),
                pm.texel(1, 1)
            ],
            [red, green, blue, DVec3::ONE],
            "{name}"
        );
        // Texel centres; v = 0 is the bottom row.
        let m = material(*slot as i32, &[]);
        let at = |u: f64, v: f64| t.eval(&m, DVec3::ZERO, DVec2::new(u, v));
        assert_eq!(at(0.25, 0.75), red, "{name}");
        assert_eq!(at(0.75, 0.75), green, "{name}");
        assert_eq!(at(0.25, 0.25), blue, "{name}");
        assert_eq!(at(0.75, 0.25), DVec3::ONE, "{name}");
        // Bilinear between centres; u wraps (u = 0 blends the first and last columns), v clamps.
        assert_eq!(at(0.5, 0.75), (red + green) / 2.0, "{name}");
        assert_eq!(at(0.0, 0.75), (red + green) / 2.0, "{name}");
        assert_eq!(at(0.25, 1.0), red, "{name}");
        assert_eq!(at(0.25, 0.0), blue, "{name}");
        assert_eq!(
            at(0.5, 0.5),
            (red + green + blue + DVec3::ONE) / 4.0,
            "{name}"
        );
        assert!(at(f64::NAN, f64::INFINITY).is_finite());
    }
    // An unloaded slot is white.
    assert_eq!(
        t.eval(&material(9, &[]), DVec3::ZERO, DVec2::ZERO),
        DVec3::ONE
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_later_pixmap_in_the_same_slot_wins() {
    let dir = temp_dir("slots");
    write(&dir, "black.ppm", b"P3 1 1 255 0 0 0");
    write(&dir, "white.ppm", b"P3 1 1 255 255 255 255");
    let t = Textures::load(&scene_with(&[(2, "black.ppm"), (2, "white.ppm")]), &dir);
    let t = t.unwrap_or_else(|d| panic!("{d:?}"));
    assert_eq!(t.pixmap(2).map(|p| p.texel(0, 0)), Some(DVec3::ONE));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unreadable_and_oversized_pixmaps_are_diagnosed() {
    let dir = temp_dir("errors");
    write(&dir, "garbage.bmp", b"this is not an image at all");
    let png = {
        let p = dir.join("good.png");
        image::save_buffer(&p, &PIXELS, 2, 2, image::ExtendedColorType::Rgb8)
            .unwrap_or_else(|e| panic!("{e}"));
        std::fs::read(&p).unwrap_or_default()
    };
    write(
        &dir,
        "truncated.png",
        png.get(..png.len() / 2).unwrap_or_default(),
    );
    // A header claiming 100000 × 100000 pixels (30 GB) with no data after it.
    write(&dir, "huge.ppm", b"P6\n100000 100000\n255\n");
    // Within each side's limit but too many pixels in all.
    write(&dir, "wide.ppm", b"P6\n16384 16384\n255\n");
    let scene = scene_with(&[
        (1, "garbage.bmp"),
        (2, "truncated.png"),
        (3, "missing.png"),
        (4, "huge.ppm"),
        (5, "wide.ppm"),
        (6, "good.png"),
    ]);
    let start = std::time::Instant::now();
    let diags = Textures::load(&scene, &dir).err().unwrap_or_default();
    // Refused from the header: no 30 GB allocation, no time spent decoding.
    assert!(start.elapsed().as_secs() < 5);
    let got: Vec<(&str, bool)> = diags
        .iter()
        .map(|d| {
            (
                d.code.as_str(),
                d.message.contains('`') && d.primary_span() == Span::default(),
            )
        })
        .collect();
    assert_eq!(
        got,
        [
            ("SDL5001", true),
            ("SDL5001", true),
            ("SDL2009", true),
            ("SDL5003", true),
            ("SDL5003", true)
        ]
    );
    for (d, name) in diags.iter().zip([
        "garbage.bmp",
        "truncated.png",
        "missing.png",
        "huge.ppm",
        "wide.ppm",
    ]) {
        assert!(d.message.contains(&format!("`{name}`")), "{}", d.message);
        assert!(d.is_error());
    }
    assert!(
        diags[2].message.ends_with("no such file or directory"),
        "{}",
        diags[2].message
    );
    // Decoder messages in the diagnostic style: lowercase, no full stop.
    for d in &diags[..2] {
        let why = d.message.split("`: ").nth(1).unwrap_or_default();
        let mut chars = why.chars();
        let capitalised = chars.next().is_some_and(char::is_uppercase)
            && chars.next().is_some_and(char::is_lowercase);
        assert!(!capitalised, "{}", d.message);
        assert!(!why.ends_with('.'), "{}", d.message);
    }
    assert!(
        diags[3].message.contains("100000×100000"),
        "{}",
        diags[3].message
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn from_rgb_checks_sizes() {
    assert!(Pixmap::from_rgb(2, 2, PIXELS.to_vec()).is_some());
    assert!(Pixmap::from_rgb(2, 2, vec![0; 11]).is_none());
    assert!(Pixmap::from_rgb(0, 0, vec![]).is_none());
    assert!(Pixmap::from_rgb(MAX_SIDE + 1, 1, vec![0; 3 * (MAX_SIDE as usize + 1)]).is_none());
}
