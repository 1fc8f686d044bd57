//! The adaptive sampler's tests: analytic images (a disc, a receding checkerboard, noise)
//! against supersampled references, counts, determinism and hostile samples.

use super::*;
use std::cell::Cell;

/// A white disc of radius 0.37·W on black, centred off the pixel grid.
fn disc(w: f64) -> impl Fn(u32, u32, f64, f64) -> [f64; 3] {
    move |px, py, sx, sy| {
        let x = f64::from(px) + sx - 0.513 * w;
        let y = f64::from(py) + sy - 0.487 * w;
        if x * x + y * y < (0.37 * w) * (0.37 * w) {
            [1.0, 1.0, 1.0]
        } else {
            [0.0; 3]
        }
    }
}

/// Exact-ish pixel coverage of the disc by 64×64 supersampling.
fn disc_reference(w: u32) -> Vec<f64> {
    supersampled(w, disc(f64::from(w)))
}

/// The first channel of `f` averaged over 64×64 points of each pixel of a `w`×`w` image.
fn supersampled(w: u32, f: impl Fn(u32, u32, f64, f64) -> [f64; 3]) -> Vec<f64> {
    let n = 64;
    let mut out = Vec::new();
    for py in 0..w {
        for px in 0..w {
            let mut s = 0.0;
            for j in 0..n {
                for i in 0..n {
                    let sx = (f64::from(i) + 0.5) / f64::from(n);
                    let sy = (f64::from(j) + 0.5) / f64::from(n);
                    s += f(px, py, sx, sy)[0];
                }
            }
            out.push(s / f64::from(n * n));
        }
    }
    out
}

fn rmse(a: &[f64], b: &[f64]) -> f64 {
    let s: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    (s / a.len() as f64).sqrt()
}

#[test]
fn flat_image_costs_corners_plus_centre_or_corners_alone() {
    for centre in [true, false] {
        let calls = Cell::new(0u64);
        let mut f = |_: u32, _: u32, _: f64, _: f64| {
            calls.set(calls.get() + 1);
            [0.25, 0.5, 0.75]
        };
        let opts = AdaptiveOptions {
            centre,
            ..AdaptiveOptions::default()
        };
        let band = render_band(&opts, 7, (10, 4), 0, 4, &mut f);
        let own = u32::from(centre);
        assert_eq!(band.pixels.len(), 40);
        assert_eq!(band.corner_samples, 11 * 5);
        assert_eq!(band.total_samples(), 11 * 5 + 40 * u64::from(own));
        assert_eq!(calls.get(), band.total_samples());
        for p in &band.pixels {
            assert_eq!(p.samples, own);
            for (c, want) in p.color.iter().zip([0.25, 0.5, 0.75]) {
                assert!((c - want).abs() < 1e-15);
            }
        }
    }
}

#[test]
fn refines_edges_and_beats_uniform_sampling_at_equal_cost() {
    let w = 24u32;
    let f = disc(f64::from(w));
    let reference = disc_reference(w);
    for centre in [true, false] {
        let opts = AdaptiveOptions {
            threshold: 0.1,
            max_depth: 3,
            jitter: 0.5,
            centre,
            pattern: Pattern::Grid,
            min_depth: 0,
            sparse: false,
            sparse_rows: false,
            neighbours: false,
        };
        let band = render_band(&opts, 1, (w, w), 0, w, &mut &f);
        let adaptive: Vec<f64> = band.pixels.iter().map(|p| p.color[0]).collect();
        let spp = band.total_samples() as f64 / f64::from(w * w);
        // Flat pixels take only their centre (or nothing beyond the corners); edge pixels
        // are refined.
        let max_samples = band.pixels.iter().map(|p| p.samples).max().unwrap_or(0);
        assert!(max_samples > 20, "edge pixels refined: max {max_samples}");
        let flat = band
            .pixels
            .iter()
            .filter(|p| p.samples == u32::from(centre))
            .count();
        assert!(flat > (w * w / 2) as usize, "{flat} flat pixels");
        // Uniform stratified sampling with at least as many samples per pixel.
        let n = (spp.sqrt().ceil() as u32).max(1);
        let mut uniform = Vec::new();
        for py in 0..w {
            for px in 0..w {
                let mut s = 0.0;
                for j in 0..n {
                    for i in 0..n {
                        let (u, v) = hash2(3, px, py, j, i);
                        let sx = (f64::from(i) + u) / f64::from(n);
                        let sy = (f64::from(j) + v) / f64::from(n);
                        s += f(px, py, sx, sy)[0];
                    }
                }
                uniform.push(s / f64::from(n * n));
            }
        }
        let e_adaptive = rmse(&adaptive, &reference);
        let e_uniform = rmse(&uniform, &reference);
        assert!(
            e_adaptive < e_uniform,
            "centre {centre}: adaptive {e_adaptive} ({spp:.2} spp) vs uniform {e_uniform} ({} spp)",
            n * n
        );
    }
}

/// A checkerboard floor seen in perspective, its horizon at the top of a 16-pixel-high
/// image: cells several pixels wide at the bottom, many to a pixel near the top.
fn fine_checker(px: u32, py: u32, sx: f64, sy: f64) -> [f64; 3] {
    let (x, y) = (f64::from(px) + sx, f64::from(py) + sy);
    let depth = 24.0 / (y + 0.3);
    let (u, v) = ((x - 8.0) * depth / 12.0, depth);
    let odd = (u.floor() + v.floor()).rem_euclid(2.0) == 1.0;
    if odd { [0.9; 3] } else { [0.1; 3] }
}

#[test]
fn sobol_refinement_averages_texture_the_grid_aliases() {
    let w = 16u32;
    let reference = supersampled(w, fine_checker);
    let run = |pattern| {
        let opts = AdaptiveOptions {
            threshold: 0.05,
            max_depth: 2,
            pattern,
            ..AdaptiveOptions::default()
        };
        let band = render_band(&opts, 3, (w, w), 0, w, &mut fine_checker);
        let img: Vec<f64> = band.pixels.iter().map(|p| p.color[0]).collect();
        let spp = band.total_samples() as f64 / f64::from(w * w);
        (rmse(&img, &reference), spp, band)
    };
    let (grid, grid_spp, _) = run(Pattern::Grid);
    let (sobol, sobol_spp, band) = run(Pattern::Sobol);
    // Every pixel holds texture: both refine all of them, to about the same cost.
    assert!(sobol_spp <= grid_spp * 1.5, "{sobol_spp} vs {grid_spp}");
    assert!(
        sobol < 0.9 * grid,
        "sobol {sobol} ({sobol_spp}) vs grid {grid} ({grid_spp})"
    );
    // At most 4^depth Sobol samples besides the centre.
    assert!(band.pixels.iter().all(|p| p.samples <= 1 + 16));
    // Deterministic, and a function of the seed.
    let again = render_band(
        &AdaptiveOptions {
            threshold: 0.05,
            max_depth: 2,
            pattern: Pattern::Sobol,
            ..AdaptiveOptions::default()
        },
        3,
        (w, w),
        0,
        w,
        &mut fine_checker,
    );
    assert_eq!(again, band);
}

#[test]
fn deterministic_and_independent_of_banding() {
    let w = 16u32;
    let f = disc(f64::from(w));
    let opts = AdaptiveOptions {
        jitter: 0.5,
        ..AdaptiveOptions::default()
    };
    let whole = render_band(&opts, 42, (w, w), 0, w, &mut &f);
    let mut banded = Vec::new();
    for y in (0..w).step_by(3) {
        banded.extend(render_band(&opts, 42, (w, w), y, (y + 3).min(w), &mut &f).pixels);
    }
    assert_eq!(whole.pixels, banded);
    // A precomputed lattice, row by row, gives the same pixels too.
    let lattice: Vec<Vec<[f64; 3]>> = (0..=w).map(|cy| lattice_row(0, w, cy, &mut &f)).collect();
    let by_rows: Vec<PixelResult> = lattice
        .windows(2)
        .zip(0u32..)
        .flat_map(|(pair, py)| match pair {
            [up, low] => render_row(&opts, 42, 0, py, up, low, &mut &f),
            _ => Vec::new(),
        })
        .collect();
    assert_eq!(whole.pixels, by_rows);
    let other_seed = render_band(&opts, 43, (w, w), 0, w, &mut &f);
    assert_ne!(whole.pixels, other_seed.pixels, "seed reaches the jitter");
}

#[test]
fn sample_count_is_bounded_and_positions_stay_in_the_pixel() {
    // Noise everywhere forces refinement to the maximum depth.
    let f = |px: u32, py: u32, sx: f64, sy: f64| {
        assert!((0.0..1.0).contains(&sx) && (0.0..1.0).contains(&sy) || (sx == 0.0 && sy == 0.0));
        let (u, _) = hash2(9, px, py, (sx * 1e6) as u32, (sy * 1e6) as u32);
        [u, 1.0 - u, u]
    };
    for depth in 0..=MAX_DEPTH + 2 {
        for centre in [true, false] {
            let opts = AdaptiveOptions {
                threshold: 0.0,
                max_depth: depth,
                jitter: 1.0,
                centre,
                pattern: Pattern::Grid,
                min_depth: 0,
                sparse: false,
                sparse_rows: false,
                neighbours: false,
            };
            let band = render_band(&opts, 5, (3, 2), 0, 2, &mut &f);
            let d = depth.min(MAX_DEPTH);
            let side = (1u32 << d) + 1;
            for p in &band.pixels {
                // All lattice points of the finest grid except the 4 shared corners (at depth
                // 0 just the optional centre).
                let bound = if d == 0 {
                    u32::from(centre)
                } else {
                    side * side - 4
                };
                assert!(p.samples <= bound, "depth {depth}: {}", p.samples);
                // Noise with threshold 0 refines everything: the bound is reached.
                assert_eq!(p.samples, bound, "depth {depth}");
                assert!(p.color.iter().all(|c| c.is_finite()));
            }
        }
    }
}

#[test]
fn nan_samples_do_not_poison_pixels() {
    let f = |px: u32, _: u32, sx: f64, _: f64| {
        if px == 1 && sx > 0.3 {
            [f64::NAN, f64::INFINITY, -f64::INFINITY]
        } else {
            [0.5; 3]
        }
    };
    let opts = AdaptiveOptions {
        threshold: 0.05,
        max_depth: 3,
        jitter: 0.0,
        centre: false,
        pattern: Pattern::Grid,
        min_depth: 0,
        sparse: false,
        sparse_rows: false,
        neighbours: false,
    };
    let band = render_band(&opts, 0, (3, 1), 0, 1, &mut &f);
    for p in &band.pixels {
        assert!(p.color.iter().all(|c| c.is_finite()), "{p:?}");
    }
    let odd = AdaptiveOptions {
        threshold: f64::NAN,
        max_depth: u32::MAX,
        jitter: f64::NAN,
        centre: true,
        pattern: Pattern::Grid,
        min_depth: 0,
        sparse: false,
        sparse_rows: false,
        neighbours: false,
    };
    let band = render_band(&odd, 0, (3, 1), 0, 1, &mut &f);
    assert!(
        band.pixels
            .iter()
            .all(|p| p.color.iter().all(|c| c.is_finite()))
    );
}

/// Level-0 colours of every pixel of a `w × h` image, as the neighbour test sees them.
fn level0_image(
    opts: &AdaptiveOptions,
    seed: u64,
    (w, h): (u32, u32),
    f: impl Fn(u32, u32, f64, f64) -> [f64; 3],
) -> Vec<Vec<Level0>> {
    let mut f = f;
    let lattice: Vec<Vec<[f64; 3]>> = (0..=h).map(|cy| lattice_row(0, w, cy, &mut f)).collect();
    lattice
        .windows(2)
        .zip(0u32..)
        .map(|(pair, py)| match pair {
            [up, low] => level0_row(opts, seed, 0, py, up, low, &mut f),
            _ => Vec::new(),
        })
        .collect()
}

#[test]
fn unlike_is_the_contrast_of_two_colours() {
    let vals = [-1.0, 0.0, 0.2, 0.5, 0.50000001, 0.9, 1.0, 3.0];
    for &x in &vals {
        for &y in &vals {
            for t in [0.0, 0.1, 0.3, 0.5] {
                let (a, b) = ([x, 0.5, y], [y, 0.5, x * 0.5]);
                assert_eq!(unlike(a, b, t), contrast(&[a, b]) > t, "{a:?} {b:?} {t}");
            }
        }
    }
}

#[test]
fn neighbour_test_refines_pixels_unlike_a_neighbour_and_only_those() {
    let w = 16u32;
    let opts = AdaptiveOptions {
        threshold: 0.05,
        max_depth: 2,
        neighbours: true,
        ..AdaptiveOptions::default()
    };
    let band = render_band(&opts, 3, (w, w), 0, w, &mut fine_checker);
    let l0 = level0_image(&opts, 3, (w, w), fine_checker);
    let mut forced = 0;
    for py in 0..w {
        for px in 0..w {
            let me = l0[py as usize][px as usize];
            let near = [
                px.checked_sub(1).map(|x| (x, py)),
                (px + 1 < w).then_some((px + 1, py)),
                py.checked_sub(1).map(|y| (px, y)),
                (py + 1 < w).then_some((px, py + 1)),
            ];
            let unlike = near.iter().flatten().any(|&(x, y)| {
                contrast(&[me.flat, l0[y as usize][x as usize].flat]) > opts.threshold
            });
            let p = band.pixels[(py * w + px) as usize];
            let refined = p.samples > 1;
            assert_eq!(refined, me.contrasty || unlike, "pixel ({px}, {py})");
            if unlike && !me.contrasty {
                forced += 1;
            } else if !refined {
                assert_eq!(p.color, me.flat);
            }
        }
    }
    // The receding checkerboard has pixels whose own five samples agree by chance.
    assert!(forced > 0, "no pixel refined by its neighbours alone");
}

#[test]
fn neighbour_test_lowers_the_error_on_fine_texture() {
    let w = 16u32;
    let reference = supersampled(w, fine_checker);
    let run = |neighbours| {
        let opts = AdaptiveOptions {
            threshold: 0.1,
            max_depth: 2,
            pattern: Pattern::Sobol,
            neighbours,
            ..AdaptiveOptions::default()
        };
        let band = render_band(&opts, 11, (w, w), 0, w, &mut fine_checker);
        let img: Vec<f64> = band.pixels.iter().map(|p| p.color[0]).collect();
        (rmse(&img, &reference), band.total_samples())
    };
    let (plain, plain_n) = run(false);
    let (with, with_n) = run(true);
    assert!(
        with_n > plain_n,
        "the neighbour test refines more: {with_n} vs {plain_n}"
    );
    assert!(
        with < plain,
        "neighbours {with} ({with_n}) vs corners alone {plain} ({plain_n})"
    );
}

#[test]
fn neighbour_test_costs_nothing_on_a_flat_image_and_ignores_banding() {
    let opts = AdaptiveOptions {
        neighbours: true,
        jitter: 0.5,
        ..AdaptiveOptions::default()
    };
    let calls = Cell::new(0u64);
    let mut flat = |_: u32, _: u32, _: f64, _: f64| {
        calls.set(calls.get() + 1);
        [0.25, 0.5, 0.75]
    };
    let band = render_band(&opts, 7, (10, 4), 0, 4, &mut flat);
    assert_eq!(band.total_samples(), 11 * 5 + 40);
    assert_eq!(calls.get(), band.total_samples());
    // Bands of any height give the whole image's pixels; the rows around each band are
    // sampled once more, and counted.
    let w = 16u32;
    let f = disc(f64::from(w));
    let whole = render_band(&opts, 42, (w, w), 0, w, &mut &f);
    for step in [1, 3, 5] {
        let mut banded = Vec::new();
        for y in (0..w).step_by(step) {
            let calls = Cell::new(0u64);
            let mut counted = |px: u32, py: u32, sx: f64, sy: f64| {
                calls.set(calls.get() + 1);
                f(px, py, sx, sy)
            };
            let part = render_band(&opts, 42, (w, w), y, y + step as u32, &mut counted);
            assert_eq!(calls.get(), part.total_samples());
            banded.extend(part.pixels);
        }
        assert_eq!(whole.pixels, banded, "bands of {step}");
    }
    assert_ne!(
        whole,
        render_band(
            &AdaptiveOptions {
                neighbours: false,
                ..opts
            },
            42,
            (w, w),
            0,
            w,
            &mut &f
        ),
        "the neighbour test refines the pixels next to the disc's edge"
    );
}

#[test]
fn odd_lattice_rows_interpolate_where_the_rows_around_agree_and_trace_elsewhere() {
    let opts = AdaptiveOptions {
        threshold: 0.1,
        sparse: true,
        sparse_rows: true,
        ..AdaptiveOptions::default()
    };
    let above = [[0.2; 3], [0.2; 3], [0.9; 3], [0.5; 3]];
    let below = [[0.4; 3], [0.25; 3], [0.1; 3], [0.55; 3]];
    let traced = Cell::new(Vec::new());
    let mut f = |px: u32, py: u32, sx: f64, sy: f64| {
        assert_eq!((py, sx, sy), (7, 0.0, 0.0));
        let mut v = traced.take();
        v.push(px);
        traced.set(v);
        [0.7; 3]
    };
    let row = lattice_row_between(&opts, 10, 7, (&above, &below), &mut f);
    // Corners 10 and 12 differ by more than the threshold: traced. 11 and 13: the mean.
    assert_eq!(traced.take(), vec![10, 12]);
    assert_eq!(row[0], [0.7; 3]);
    assert_eq!(row[2], [0.7; 3]);
    for (k, (a, b)) in [(1usize, (0.2, 0.25)), (3, (0.5, 0.55))] {
        for c in row[k] {
            assert!((c - (0.5 * a + 0.5 * b)).abs() < 1e-15, "{k}: {c}");
        }
    }
}

#[test]
fn spread_is_the_contrast_of_its_samples() {
    // Values inside and outside [0, 1], exact ends and signed zeros: the straight-line spread
    // of 4 or 5 samples is the contrast's value (up to the sign of a zero), so every
    // comparison with a threshold agrees.
    let mut rng = crate::testkit::Rng(17);
    let special = [0.0, -0.0, 1.0, -1.0, 2.0, 0.5, 1e-300, 1.0 - 1e-16];
    let mut value = |i: usize| {
        if i.is_multiple_of(3) {
            special[i / 3 % special.len()]
        } else {
            rng.range(-0.5, 1.5)
        }
    };
    for trial in 0..20_000 {
        let mut s = [[0.0; 3]; 5];
        for (k, c) in s.iter_mut().flatten().enumerate() {
            *c = value(trial * 15 + k);
        }
        let [a, b, c, d, e] = &s;
        let four = spread([a, b, c, d]);
        let five = spread([a, b, c, d, e]);
        assert_eq!(four, contrast(&s[..4]), "{s:?}");
        assert_eq!(five, contrast(&s), "{s:?}");
        for t in [0.0, 0.05, 0.1, 0.5, 1.0] {
            assert_eq!(five > t, contrast(&s) > t);
        }
    }
}
