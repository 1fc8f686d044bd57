//! Numerical stress figures for the report, measured live (the pass/fail bounds are asserted
//! by `tests/tests/stress.rs`; this module reports the numbers behind them): the renderer's
//! torus against 50-digit reference roots, and the benchmark scene translated far from the
//! origin.

use sdlc_render::{Integrator, RenderOptions};
use sdlc_span::SourceMap;
use std::fmt::Write as _;
use std::path::Path;

/// Error figures of one torus ray set.
#[derive(Clone, Debug, PartialEq)]
pub struct TorusRow {
    pub set: String,
    pub rays: usize,
    pub hits: usize,
    pub missed: usize,
    pub false_hits: usize,
    pub dt_median: f64,
    pub dt_p99: f64,
    pub dt_max: f64,
}

use sdlc_render::testkit::stress::{self as kit, TorusRay};

/// Parses a `tests/stress/torus/*.csv` file (see its `generate.py`).
pub fn parse_torus_csv(text: &str) -> Result<Vec<TorusRay>, String> {
    kit::parse_torus_csv(text)
}

/// First crossing with t > 0 of the renderer's generic torus (tube 0.2) along `o + t·d`.
pub fn torus_first_hit(o: [f64; 3], d: [f64; 3]) -> Option<f64> {
    kit::torus_first_hit(o, d, 0.2)
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() as f64 * q).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted.get(k).copied().unwrap_or(f64::NAN)
}

/// Measures every set in `dir` made for the renderer's tube radius 0.2.
pub fn torus_rows(dir: &Path) -> Result<Vec<TorusRow>, String> {
    let mut rows = Vec::new();
    for set in ["near_r0.2", "far1e3_r0.2", "far1e5_r0.2", "grazing_r0.2"] {
        let path = dir.join(format!("{set}.csv"));
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let rays = parse_torus_csv(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let (mut missed, mut false_hits) = (0, 0);
        let mut dt = Vec::new();
        for r in &rays {
            match (r.t, torus_first_hit(r.o, r.d)) {
                (Some(_), None) => missed += 1,
                (None, Some(_)) => false_hits += 1,
                (Some(a), Some(b)) => dt.push((a - b).abs()),
                (None, None) => {}
            }
        }
        dt.sort_by(f64::total_cmp);
        rows.push(TorusRow {
            set: set.to_string(),
            rays: rays.len(),
            hits: dt.len() + missed,
            missed,
            false_hits,
            dt_median: quantile(&dt, 0.5),
            dt_p99: quantile(&dt, 0.99),
            dt_max: dt.last().copied().unwrap_or(f64::NAN),
        });
    }
    Ok(rows)
}

/// `whitted.sdl` with camera, lights and objects moved by (d, d, d) (the stress suite's
/// construction, [`kit::translated`]).
pub fn translated_whitted(src: &str, d: f64) -> Option<String> {
    kit::translated(src, d, d)
}

fn render_text(src: &str, w: u32, h: u32) -> Result<sdlc_render::RenderOutput, String> {
    let mut sources = SourceMap::new();
    let id = sources.add("translated.sdl", src.as_bytes().to_vec());
    let base = Path::new(".");
    let (scene, diags) = sdlc_lower::compile(&sources, id, base);
    if diags.iter().any(|d| d.is_error()) {
        return Err("does not compile".into());
    }
    let opts = RenderOptions {
        width: w,
        height: h,
        spp: 1,
        threads: 2,
        integrator: Integrator::Whitted,
        ..RenderOptions::default()
    };
    sdlc_render::render(&scene, &opts, base, &|_| {}).map_err(|_| "render refused".to_string())
}

/// Per translation `d`: the share of pixels within 2/255 (every channel) of `d = 0`, and the
/// non-finite sample count.
pub fn translation_rows(whitted: &Path, w: u32, h: u32) -> Result<Vec<(f64, f64, u64)>, String> {
    let src =
        std::fs::read_to_string(whitted).map_err(|e| format!("{}: {e}", whitted.display()))?;
    let base = render_text(&src, w, h)?;
    let mut rows = Vec::new();
    for d in [1e3, 1e5, 1e7, 1e8, 1e9, 1e10, 1e12] {
        let moved = translated_whitted(&src, d).ok_or("no object section in whitted.sdl")?;
        let img = render_text(&moved, w, h)?;
        rows.push((
            d,
            kit::agreement(&base.image, &img.image, 2),
            img.nonfinite_samples,
        ));
    }
    Ok(rows)
}

/// The markdown section.
pub fn markdown(torus_dir: &Path, whitted: Option<&Path>) -> String {
    let mut md = String::from("## Numerical stress (measured by the same command)\n\n");
    md.push_str(
        "`cargo test -p sdlc-tests --test stress` asserts the bounds; these are the numbers.\n\n",
    );
    md.push_str(
        "**Torus** (`tests/stress/torus/`, rays and 50-digit mpmath roots from `generate.py`; the \
         renderer's generic torus, ring 1 and tube 0.2; |Δt| in units of the ring radius; bound \
         0 missed, 0 false, p99 ≤ 1e-9):\n\n",
    );
    match torus_rows(torus_dir) {
        Ok(rows) => {
            md.push_str("| set | rays | hits | missed | false hits | median abs dt | p99 abs dt | max abs dt |\n");
            md.push_str("|---|--:|--:|--:|--:|--:|--:|--:|\n");
            for r in rows {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | {:.2e} | {:.2e} | {:.2e} |",
                    r.set, r.rays, r.hits, r.missed, r.false_hits, r.dt_median, r.dt_p99, r.dt_max
                );
            }
            md.push_str(
                "\nThe `*_r0.3` and `thin_r1e-3` sets (tube 0.3 and 1e-3, as in \
                 `../shared/bench/torus_quartic_error.py`) are stored too but not measured: the \
                 renderer exposes only its fixed-tube torus.\n\n",
            );
        }
        Err(e) => {
            let _ = writeln!(md, "not measured: {e}\n");
        }
    }
    md.push_str(
        "**Translation sweep** (`whitted.sdl` at 160×120, 1 spp, camera, lights and objects moved by \
         (D, D, D); bound ≥ 99.9 % of pixels within 2/255 of D = 0, ≥ 99 % at 1e12; sdlc traces in \
         a frame centred on the eye once the eye is 2^20 from the origin; POV-Ray changes 2.4 % of \
         its pixels at 1e7 and 24.6 % at 1e8):\n\n",
    );
    match whitted.map(|p| translation_rows(p, 160, 120)) {
        Some(Ok(rows)) => {
            md.push_str("| D | pixels within 2/255 | non-finite samples |\n|--:|--:|--:|\n");
            for (d, share, bad) in rows {
                let _ = writeln!(md, "| {d:e} | {:.3} % | {bad} |", share * 100.0);
            }
            md.push_str(
                "\nThe stress suite also moves only the lights and objects and gives the camera \
                 by `--eye`/`--look` (the frame follows the effective camera), and renders the \
                 normals and depth integrators at 1e10, with the same bounds.\n",
            );
            md.push('\n');
        }
        Some(Err(e)) => {
            let _ = writeln!(md, "not measured: {e}\n");
        }
        None => md.push_str("not measured: `../shared/bench/whitted.sdl` is absent\n\n"),
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torus_hit_along_the_axis_and_through_the_tube() {
        // Down the z axis through the hole: no hit. Along x through both sides of the tube.
        assert_eq!(torus_first_hit([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]), None);
        let t = torus_first_hit([-5.0, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap_or(f64::NAN);
        assert!((t - 3.8).abs() < 1e-12, "{t}");
    }

    #[test]
    fn translation_moves_camera_lights_and_objects_only() {
        let src = "camera 0 3 -10  0 1 0  0 1 0  38.5\nlight 10 15 -10  0.8 0.8 0.8\ndefaultMaterials\nsphere\n";
        let t = translated_whitted(src, 1e3).unwrap_or_default();
        assert!(
            t.starts_with("camera 1e3 1.003e3 9.9e2 1e3 1.001e3 1e3 0e0 1e0 0e0 3.85e1\n"),
            "{t}"
        );
        assert!(t.contains("light 1.01e3 1.015e3 9.9e2 8e-1 8e-1 8e-1\ntranslate 1e3 1e3 1e3\ndefaultMaterials\nsphere"));
        assert_eq!(translated_whitted("sphere\n", 1.0), None);
    }
}
