//! A small log–log scatter/line plotter drawing straight into an RGB buffer, with text from the
//! public-domain `font8x8` bitmap glyphs, so that the plot needs no system font and builds
//! offline. Only what the accuracy report needs: decade grid, tick labels, series with markers
//! and optional connecting lines, point labels and a legend.

use font8x8::legacy::BASIC_LEGACY;

/// Marker drawn at each point of a series.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    Cross,
}

/// One named series of `(x, y, label)` points, drawn in `color`.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub name: String,
    pub color: [u8; 3],
    pub marker: Marker,
    /// Join the points in the given order.
    pub line: bool,
    pub points: Vec<(f64, f64, String)>,
}

/// An RGB canvas, row 0 at the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Canvas {
    pub fn new(width: u32, height: u32) -> Canvas {
        let n = (width as usize) * (height as usize) * 3;
        Canvas {
            width,
            height,
            rgb: vec![255; n],
        }
    }

    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let i = (y as usize * self.width as usize + x as usize) * 3;
        if let Some(p) = self.rgb.get_mut(i..i + 3) {
            p.copy_from_slice(&c);
        }
    }

    fn dot(&mut self, x: i64, y: i64, r: i64, c: [u8; 3]) {
        for dy in -r..=r {
            for dx in -r..=r {
                self.put(x + dx, y + dy, c);
            }
        }
    }

    /// A line of half-width `r` (Bresenham, with square brushes).
    fn line(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), r: i64, c: [u8; 3]) {
        let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
        let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
        let (mut x, mut y, mut err) = (x0, y0, dx + dy);
        // The loop moves one pixel a step and ends at (x1, y1); the guard bounds it anyway.
        for _ in 0..=(dx - dy + 1) {
            self.dot(x, y, r, c);
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    /// Text at `(x, y)` (top-left), 8×8 glyphs scaled by `scale`; non-ASCII shows as `?`.
    pub fn text(&mut self, x: i64, y: i64, s: &str, scale: i64, c: [u8; 3]) {
        for (k, ch) in s.chars().enumerate() {
            let code = if ch.is_ascii() {
                ch as usize
            } else {
                '?' as usize
            };
            let Some(glyph) = BASIC_LEGACY.get(code) else {
                continue;
            };
            let gx = x + k as i64 * 8 * scale;
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        for sy in 0..scale {
                            for sx in 0..scale {
                                self.put(gx + col * scale + sx, y + row as i64 * scale + sy, c);
                            }
                        }
                    }
                }
            }
        }
    }

    fn marker(&mut self, x: i64, y: i64, m: Marker, c: [u8; 3]) {
        let r = 5i64;
        match m {
            Marker::Square => self.dot(x, y, r - 1, c),
            Marker::Circle => {
                for dy in -r..=r {
                    for dx in -r..=r {
                        if dx * dx + dy * dy <= r * r {
                            self.put(x + dx, y + dy, c);
                        }
                    }
                }
            }
            Marker::Triangle => {
                for dy in -r..=r {
                    let half = (dy + r) / 2;
                    for dx in -half..=half {
                        self.put(x + dx, y + dy, c);
                    }
                }
            }
            Marker::Cross => {
                self.line((x - r, y - r), (x + r, y + r), 1, c);
                self.line((x - r, y + r), (x + r, y - r), 1, c);
            }
        }
    }

    /// PNG bytes of the canvas.
    pub fn to_png(&self) -> Result<Vec<u8>, String> {
        let img = image::RgbImage::from_raw(self.width, self.height, self.rgb.clone())
            .ok_or_else(|| "canvas size does not match its buffer".to_string())?;
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, image::ImageFormat::Png)
            .map_err(|e| e.to_string())?;
        Ok(out.into_inner())
    }
}

/// `1e-3`-style label of a decade, or a plain number for 0.01 ≤ v ≤ 100.
fn decade_label(e: i32) -> String {
    match e {
        -2 => "0.01".into(),
        -1 => "0.1".into(),
        0 => "1".into(),
        1 => "10".into(),
        2 => "100".into(),
        _ => format!("1e{e}"),
    }
}

/// Decade range covering the finite positive values of `vals` (at least one decade).
fn decades(vals: impl Iterator<Item = f64>) -> (i32, i32) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1, 0);
    }
    let a = lo.log10().floor().clamp(-30.0, 30.0) as i32;
    let b = hi.log10().ceil().clamp(-30.0, 30.0) as i32;
    (a, b.max(a + 1))
}

/// Where a panel's legend goes (inside the axes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegendAt {
    BottomLeft,
    TopRight,
    /// The corner where the legend covers the fewest drawn pixels of the series.
    Auto,
}

/// Draws a log–log panel of `series` into a new canvas, legend bottom left (error falls with
/// time, so that corner stays free).
pub fn loglog(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    w: u32,
    h: u32,
) -> Canvas {
    loglog_at(title, x_label, y_label, series, w, h, LegendAt::BottomLeft)
}

/// [`loglog`] with the legend at `legend`.
pub fn loglog_at(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    w: u32,
    h: u32,
    legend: LegendAt,
) -> Canvas {
    let mut cv = Canvas::new(w, h);
    let black = [0, 0, 0];
    let grey = [215, 215, 215];
    let (left, right, top, bottom) = (78i64, i64::from(w) - 16, 40i64, i64::from(h) - 56);
    let all = || series.iter().flat_map(|s| s.points.iter());
    let (xa, xb) = decades(all().map(|p| p.0));
    let (ya, yb) = decades(all().map(|p| p.1));
    let map = |v: f64, a: i32, b: i32, p0: i64, p1: i64| -> i64 {
        let t = (v.log10() - f64::from(a)) / f64::from(b - a);
        p0 + ((p1 - p0) as f64 * t).round() as i64
    };
    let mx = |x: f64| map(x, xa, xb, left, right);
    let my = |y: f64| map(y, ya, yb, bottom, top);
    // Grid: decades dark, 2..9 light.
    for e in xa..=xb {
        for k in 1..=9 {
            let v = f64::from(k) * 10f64.powi(e);
            if e == xb && k > 1 {
                break;
            }
            let x = mx(v);
            cv.line(
                (x, top),
                (x, bottom),
                0,
                if k == 1 { [170, 170, 170] } else { grey },
            );
        }
        let x = mx(10f64.powi(e));
        let lab = decade_label(e);
        cv.text(x - 4 * lab.len() as i64, bottom + 8, &lab, 1, black);
    }
    for e in ya..=yb {
        for k in 1..=9 {
            if e == yb && k > 1 {
                break;
            }
            let y = my(f64::from(k) * 10f64.powi(e));
            cv.line(
                (left, y),
                (right, y),
                0,
                if k == 1 { [170, 170, 170] } else { grey },
            );
        }
        let y = my(10f64.powi(e));
        let lab = decade_label(e);
        cv.text(left - 6 - 8 * lab.len() as i64, y - 4, &lab, 1, black);
    }
    cv.line((left, top), (left, bottom), 0, black);
    cv.line((left, bottom), (right, bottom), 0, black);
    cv.line((right, top), (right, bottom), 0, black);
    cv.line((left, top), (right, top), 0, black);
    cv.text(left, 4, title, 2, black);
    cv.text(
        (left + right) / 2 - 4 * x_label.len() as i64,
        bottom + 28,
        x_label,
        1,
        black,
    );
    cv.text(6, top - 12, y_label, 1, black);

    for s in series {
        let pts: Vec<(i64, i64, &str)> = s
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.0 > 0.0 && p.1.is_finite() && p.1 > 0.0)
            .map(|p| (mx(p.0), my(p.1), p.2.as_str()))
            .collect();
        if s.line {
            for pair in pts.windows(2) {
                if let [a, b] = pair {
                    cv.line((a.0, a.1), (b.0, b.1), 1, s.color);
                }
            }
        }
        for &(x, y, label) in &pts {
            cv.marker(x, y, s.marker, s.color);
            cv.text(x + 8, y - 12, label, 1, s.color);
        }
    }
    // Legend, inside the axes.
    let lh = 14i64;
    let widest = series
        .iter()
        .map(|s| s.name.chars().count() as i64)
        .max()
        .unwrap_or(0);
    let (lw, lhh) = (34 + 8 * widest, 8 + lh * series.len() as i64);
    let bottom_left = (left, bottom - lhh);
    let top_right = (right - lw, top + 8);
    let (lx0, ly0) = match legend {
        LegendAt::BottomLeft => bottom_left,
        LegendAt::TopRight => top_right,
        LegendAt::Auto => {
            let grid = [[255, 255, 255], grey, [170, 170, 170], black];
            let covered = |(x0, y0): (i64, i64)| {
                let mut n = 0usize;
                for y in y0.max(0)..(y0 + lhh).min(i64::from(cv.height)) {
                    for x in x0.max(0)..(x0 + lw).min(i64::from(cv.width)) {
                        let i = (y as usize * cv.width as usize + x as usize) * 3;
                        if let Some(p) = cv.rgb.get(i..i + 3)
                            && !grid.iter().any(|g| g == p)
                        {
                            n += 1;
                        }
                    }
                }
                n
            };
            [
                bottom_left,
                top_right,
                (left, top + 8),
                (right - lw, bottom - lhh),
            ]
            .into_iter()
            .min_by_key(|&c| covered(c))
            .unwrap_or(bottom_left)
        }
    };
    for (i, s) in series.iter().enumerate() {
        let y = ly0 + lh * i as i64;
        cv.marker(lx0 + 14, y + 4, s.marker, s.color);
        cv.text(lx0 + 26, y, &s.name, 1, black);
    }
    cv
}

/// Places panels side by side on one canvas.
pub fn side_by_side(panels: &[Canvas]) -> Canvas {
    let w = panels.iter().map(|p| p.width).sum::<u32>();
    let h = panels.iter().map(|p| p.height).max().unwrap_or(0);
    let mut out = Canvas::new(w, h);
    let mut x0 = 0usize;
    for p in panels {
        for y in 0..p.height as usize {
            let src = y * p.width as usize * 3;
            let dst = (y * w as usize + x0) * 3;
            if let (Some(s), Some(d)) = (
                p.rgb.get(src..src + p.width as usize * 3),
                out.rgb.get_mut(dst..dst + p.width as usize * 3),
            ) {
                d.copy_from_slice(s);
            }
        }
        x0 += p.width as usize;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_points_lines_and_text_in_the_series_colour() {
        let s = Series {
            name: "sdlc".into(),
            color: [200, 0, 0],
            marker: Marker::Circle,
            line: true,
            points: vec![
                (0.1, 0.01, "1".into()),
                (1.0, 0.001, "16".into()),
                (f64::NAN, -1.0, "bad".into()),
            ],
        };
        let cv = loglog("t", "time s", "FLIP", &[s], 320, 240);
        let red = cv.rgb.chunks(3).filter(|p| p == &[200, 0, 0]).count();
        assert!(red > 100, "{red} red pixels");
        let black = cv.rgb.chunks(3).filter(|p| p == &[0, 0, 0]).count();
        assert!(black > 500, "axes and text: {black}");
        let png = cv.to_png().unwrap_or_default();
        assert_eq!(png.get(1..4), Some(&b"PNG"[..]));
        let both = side_by_side(&[cv.clone(), cv]);
        assert_eq!((both.width, both.height), (640, 240));
    }

    #[test]
    fn auto_legend_avoids_the_data() {
        // Data crowded into the top right corner (and one point bottom left to span the
        // axes): a top-right legend covers some of it, the automatic one none.
        let mut points: Vec<(f64, f64, String)> = (0..40)
            .map(|k| {
                (
                    9.0 - 0.1 * f64::from(k),
                    9.0 - 0.1 * f64::from(k),
                    String::new(),
                )
            })
            .collect();
        points.push((1.0, 1.0, String::new()));
        let s = Series {
            name: "a long legend entry".into(),
            color: [200, 0, 0],
            marker: Marker::Square,
            line: true,
            points,
        };
        let red = |at: LegendAt| {
            let cv = loglog_at("t", "x", "y", std::slice::from_ref(&s), 320, 240, at);
            cv.rgb.chunks(3).filter(|p| p == &[200, 0, 0]).count()
        };
        assert!(red(LegendAt::Auto) > red(LegendAt::TopRight));
        assert!(red(LegendAt::Auto) >= red(LegendAt::BottomLeft));
    }

    #[test]
    fn decade_range_ignores_bad_values() {
        assert_eq!(
            decades([0.003, 0.2, f64::NAN, 0.0, -4.0].into_iter()),
            (-3, 0)
        );
        assert_eq!(decades([f64::INFINITY].into_iter()), (-1, 0));
        assert_eq!(decades([1.0].into_iter()), (0, 1));
    }
}
