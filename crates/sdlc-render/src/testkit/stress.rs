//! The numerical stress helpers, in one place for the stress suite (`tests/tests/stress.rs`,
//! which asserts the bounds) and the accuracy harness (`sdlc-accuracy`, which reports the
//! numbers): the torus ray sets with 50-digit reference roots, the renderer's torus along a
//! ray, the benchmark scene moved far from the origin, and image agreement.

use crate::Image;

/// One ray of a torus set (`tests/stress/torus/*.csv`, from its `generate.py`): origin, unit
/// direction, and the reference first positive root (`None`: the ray misses).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorusRay {
    pub o: [f64; 3],
    pub d: [f64; 3],
    pub t: Option<f64>,
}

/// Parses a torus set: `ox,oy,oz,dx,dy,dz,t` a line (`t` may be `miss`); `#` lines and blank
/// lines are skipped. An error names the line.
pub fn parse_torus_csv(text: &str) -> Result<Vec<TorusRay>, String> {
    let mut rays = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != 7 {
            return Err(format!("line {}: {} fields, want 7", n + 1, f.len()));
        }
        let num = |k: usize| -> Result<f64, String> {
            f.get(k)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| format!("line {}: bad field {k}", n + 1))
        };
        let t = if f.get(6) == Some(&"miss") {
            None
        } else {
            Some(num(6)?)
        };
        rays.push(TorusRay {
            o: [num(0)?, num(1)?, num(2)?],
            d: [num(3)?, num(4)?, num(5)?],
            t,
        });
    }
    Ok(rays)
}

/// First crossing with t > 0 along `o + t·d` of the renderer's torus solver with ring 1 and
/// tube radius `tube` (0.2 is SDL's torus, the one `shapes::Analytic::Torus` renders).
pub fn torus_first_hit(o: [f64; 3], d: [f64; 3], tube: f64) -> Option<f64> {
    let spans = crate::geometry::torus::torus_with_tube(o.into(), d.into(), tube);
    spans
        .as_slice()
        .iter()
        .flat_map(|iv| [iv.lo.t, iv.hi.t])
        .filter(|&t| t > 0.0 && t.is_finite())
        .reduce(f64::min)
}

/// `src` (an SDL scene laid out like `whitted.sdl`: settings and lights, then objects from
/// the first `defaultMaterials` on) with its lights and objects moved by (d, d, d) and its
/// camera by (c, c, c): camera and light coordinates are shifted in the text, and one
/// `translate d d d` before the object section moves every object (lights are in world
/// coordinates and `push`/`pop` only save the CT). `None` when there is no object section.
pub fn translated(src: &str, d: f64, c: f64) -> Option<String> {
    let fmt = |v: f64| format!("{v:e}");
    let shift = |nums: &[f64], n: usize, by: f64| -> String {
        nums.iter()
            .enumerate()
            .map(|(i, &x)| if i < n { fmt(x + by) } else { fmt(x) })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut out = String::new();
    let mut moved = false;
    for line in src.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        let nums: Vec<f64> = words
            .iter()
            .skip(1)
            .filter_map(|w| w.parse().ok())
            .collect();
        match words.first().copied() {
            Some("camera") if nums.len() == 10 => {
                out.push_str(&format!("camera {}\n", shift(&nums, 6, c)));
            }
            Some("light") if nums.len() == 6 => {
                out.push_str(&format!("light {}\n", shift(&nums, 3, d)));
            }
            Some("defaultMaterials") if !moved => {
                out.push_str(&format!(
                    "translate {} {} {}\n{line}\n",
                    fmt(d),
                    fmt(d),
                    fmt(d)
                ));
                moved = true;
            }
            _ => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    moved.then_some(out)
}

/// The share of pixels whose every channel is within `tol` levels in `a` and `b` (0 when
/// their sizes differ).
pub fn agreement(a: &Image, b: &Image, tol: u8) -> f64 {
    if (a.width, a.height, a.rgb.len()) != (b.width, b.height, b.rgb.len()) || a.rgb.is_empty() {
        return 0.0;
    }
    let same = a
        .rgb
        .chunks(3)
        .zip(b.rgb.chunks(3))
        .filter(|(p, q)| p.iter().zip(q.iter()).all(|(x, y)| x.abs_diff(*y) <= tol))
        .count();
    same as f64 / (a.rgb.len() / 3) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torus_csv_parses_and_names_bad_lines() {
        let rays = parse_torus_csv("# header\n\n0,0,5, 0,0,-1, 4.8\n3,0,0,0,1,0,miss\n");
        assert_eq!(
            rays,
            Ok(vec![
                TorusRay {
                    o: [0.0, 0.0, 5.0],
                    d: [0.0, 0.0, -1.0],
                    t: Some(4.8)
                },
                TorusRay {
                    o: [3.0, 0.0, 0.0],
                    d: [0.0, 1.0, 0.0],
                    t: None
                },
            ])
        );
        assert_eq!(
            parse_torus_csv("1,2,3\n"),
            Err("line 1: 3 fields, want 7".into())
        );
        assert_eq!(
            parse_torus_csv("#\n1,2,3,4,5,6,x\n"),
            Err("line 2: bad field 6".into())
        );
    }

    #[test]
    fn translated_moves_camera_lights_and_objects_only() {
        let src = "camera 0 3 -10  0 1 0  0 1 0  38.5\nlight 1 2 3 0.5 0.5 0.5\n\
                   background 0 0 1\ndefaultMaterials\nsphere\n";
        let t = translated(src, 1e3, 10.0).unwrap_or_default();
        assert_eq!(
            t,
            "camera 1e1 1.3e1 0e0 1e1 1.1e1 1e1 0e0 1e0 0e0 3.85e1\n\
             light 1.001e3 1.002e3 1.003e3 5e-1 5e-1 5e-1\nbackground 0 0 1\n\
             translate 1e3 1e3 1e3\ndefaultMaterials\nsphere\n"
        );
        assert_eq!(
            translated("camera 0 0 1 0 0 0 0 1 0 45\nsphere\n", 1.0, 1.0),
            None
        );
    }
}
