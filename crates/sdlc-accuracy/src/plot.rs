//! Log–log figures as SVG, drawn with `plotters` (its SVG backend needs no font files: text
//! stays text, set in the viewer's sans-serif).
//!
//! A [`Figure`] is a row of [`Panel`]s and one legend below them, outside the data. Each
//! [`Series`] (one method: a colour and a marker) that sweeps one knob has its points joined
//! in cost order ([`Join`]: by x, or in the order given when the knob is not on the x axis).
//! Axes are logarithmic with labelled decades (and 2 and 5 when a panel spans little), minor
//! ticks and a light grid at every other multiple. Three overlays make the comparisons
//! visible:
//! - the Pareto front of each [`Front`] group (the points no other point of the group beats
//!   in both x and y), drawn as a dashed staircase;
//! - each point of a *challenger* series (POV-Ray) always carries its label (with a leader
//!   line when it has to sit away from its marker), and the fastest point of another group
//!   that beats it (less x, y no higher) is ringed and joined to it by a dotted line; a
//!   challenger no point beats says so in its label;
//! - every other point label is placed next to its marker only where it touches no marker,
//!   line, other label or the plot's edge, and left out otherwise (the report's table gives
//!   every setting).
//!
//! Text sizes are estimated conservatively (0.64 em a character), since an SVG's glyph widths
//! are the viewer's.

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::collections::BTreeSet;

/// Marker shape of a series.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
}

/// How a series' points are joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Join {
    /// Separate modes: not joined.
    None,
    /// A sweep whose cost is the x axis: in order of x.
    ByX,
    /// A sweep of a knob that is not on the x axis (triangles, on a time axis): in the
    /// order of the points.
    AsGiven,
}

/// One measured point; `label` may be empty.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub label: String,
}

/// One method's points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text; series of the same name in several panels share one legend entry.
    pub name: String,
    pub colour: [u8; 3],
    pub marker: Marker,
    /// Whether and in which order the points are joined.
    pub line: Join,
    /// The renderer (or other group) whose Pareto front this series belongs to, if any.
    pub group: Option<String>,
    /// Labels always shown; the fastest point of another group beating each point is marked.
    pub challenger: bool,
    pub points: Vec<Point>,
}

/// One log–log chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub title: String,
    /// Axis titles, with units.
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// A Pareto front to draw: of every point whose series is in `group`.
#[derive(Clone, Debug, PartialEq)]
pub struct Front {
    pub group: String,
    /// Legend text.
    pub name: String,
    pub colour: [u8; 3],
}

/// Panels side by side and a legend under them.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub panels: Vec<Panel>,
    pub fronts: Vec<Front>,
    /// Legend text of the ring and dashed line that mark the point beating a challenger's.
    pub beats: Option<String>,
    pub panel_width: u32,
    pub panel_height: u32,
}

const FONT: &str = "sans-serif";
/// Pixel sizes of the text (plotters' SVG backend writes `size / 1.24` as the font size).
const LABEL_PX: f64 = 12.0;
const TICK_PX: f64 = 12.0;
const DESC_PX: f64 = 14.0;
const TITLE_PX: f64 = 15.0;
/// Estimated advance of a character, in em (generous for sans-serif digits and capitals).
const CHAR_EM: f64 = 0.64;
const LEGEND_ROW: i32 = 22;
/// Colour of the dotted line from a challenger to the point beating it.
const LINK: RGBColor = RGBColor(40, 40, 40);

fn text_style(px: f64, colour: RGBColor) -> TextStyle<'static> {
    (FONT, px * 1.24).into_font().color(&colour)
}

/// Estimated width and height of `text` at `px` pixels.
fn text_size(text: &str, px: f64) -> (f64, f64) {
    (text.chars().count() as f64 * CHAR_EM * px, px)
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// An axis-aligned box in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    fn around(x: f64, y: f64, r: f64) -> Rect {
        Rect {
            x0: x - r,
            y0: y - r,
            x1: x + r,
            y1: y + r,
        }
    }
    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    fn inside(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.x1 <= o.x1 && self.y0 >= o.y0 && self.y1 <= o.y1
    }
    /// Whether the segment `a`–`b` passes through the box (Liang–Barsky).
    fn cut_by(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for (p, q) in [
            (-dx, a.0 - self.x0),
            (dx, self.x1 - a.0),
            (-dy, a.1 - self.y0),
            (dy, self.y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }
}

/// Tick values of a log axis over `[lo, hi]` (log10): the labelled ones and the minor ones.
/// Labels go on decades, or on 1, 2 and 5 (or every multiple) when that gives too few,
/// never closer than `min_gap` of the axis (a fraction of its length).
fn ticks(lo: f64, hi: f64, min_gap: f64) -> (Vec<f64>, Vec<f64>) {
    let span = (hi - lo).max(1e-9);
    let multiples = |set: &[u32]| -> Vec<f64> {
        let mut v = Vec::new();
        let (a, b) = (lo.floor() as i32, hi.ceil() as i32);
        for e in a..=b {
            for &m in set {
                let x = f64::from(m) * 10f64.powi(e);
                let l = x.log10();
                if l >= lo - 1e-12 && l <= hi + 1e-12 {
                    v.push(x);
                }
            }
        }
        v
    };
    let fits = |v: &[f64]| {
        v.windows(2)
            .all(|w| (w[1].log10() - w[0].log10()) / span >= min_gap)
    };
    let sets: [&[u32]; 4] = [
        &[1],
        &[1, 2, 5],
        &[1, 2, 3, 5],
        &[1, 2, 3, 4, 5, 6, 7, 8, 9],
    ];
    let mut bold = multiples(&[1]);
    for set in sets {
        let v = multiples(set);
        if fits(&v) {
            bold = v;
            if bold.len() >= 3 {
                break;
            }
        } else {
            break;
        }
    }
    let minor = multiples(&[1, 2, 3, 4, 5, 6, 7, 8, 9])
        .into_iter()
        .filter(|x| !bold.iter().any(|b| (b / x - 1.0).abs() < 1e-9))
        .collect();
    (bold, minor)
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// A tick label: `0.002`, `50`, `10⁻⁵`, `2×10⁶`.
pub fn tick_label(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let e = v.log10().floor() as i32;
    let m = (v / 10f64.powi(e)).round();
    let (m, e) = if m >= 10.0 { (1.0, e + 1) } else { (m, e) };
    if (-3..=3).contains(&e) {
        let decimals = usize::try_from(-e).unwrap_or(0);
        format!("{:.*}", decimals, m * 10f64.powi(e))
    } else if m == 1.0 {
        format!("10{}", superscript(e))
    } else {
        format!("{m}×10{}", superscript(e))
    }
}

/// The log10 range of `values`, padded a little on each side; `(-1, 1)` when there are none.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        lo = lo.min(v.log10());
        hi = hi.max(v.log10());
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let mid = 0.5 * (lo + hi);
    let half = (0.5 * (hi - lo)).max(0.15);
    let pad = 0.07 * 2.0 * half + 0.03;
    (mid - half - pad, mid + half + pad)
}

fn valid(p: &Point) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.x > 0.0 && p.y > 0.0
}

/// Indices of the points no other point beats in both coordinates (ties kept once).
pub fn pareto(points: &[(f64, f64)]) -> Vec<usize> {
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| {
            let (x, y) = points[i];
            !points
                .iter()
                .enumerate()
                .any(|(j, &(x2, y2))| j != i && x2 <= x && y2 <= y && (x2 < x || y2 < y || j < i))
        })
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

/// The fastest point (least x) of `candidates` with x below and y no higher than `p`'s.
pub fn fastest_beating(p: (f64, f64), candidates: &[(f64, f64)]) -> Option<usize> {
    candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.0 < p.0 && c.1 <= p.1)
        .min_by(|a, b| a.1.0.total_cmp(&b.1.0))
        .map(|(i, _)| i)
}

type Px = (f64, f64);

/// Everything a label must not cover.
#[derive(Default)]
struct Obstacles {
    rects: Vec<Rect>,
    segments: Vec<(Px, Px)>,
}

impl Obstacles {
    /// Whether `r`, with a margin of 2 pixels, touches nothing.
    fn free(&self, r: &Rect) -> bool {
        let r = Rect {
            x0: r.x0 - 2.0,
            y0: r.y0 - 2.0,
            x1: r.x1 + 2.0,
            y1: r.y1 + 2.0,
        };
        !self.rects.iter().any(|o| o.overlaps(&r))
            && !self.segments.iter().any(|s| r.cut_by(s.0, s.1))
    }
    /// Whether the leader `a`–`b` from the marker at `p` crosses a label, another marker or
    /// (unless `cross_lines`) a line that does not pass through that marker.
    fn blocks_leader(&self, p: Px, a: Px, b: Px, cross_lines: bool) -> bool {
        let own = Rect::around(p.0, p.1, 7.0);
        if self.rects.iter().any(|o| *o != own && o.cut_by(a, b)) {
            return true;
        }
        !cross_lines
            && self
                .segments
                .iter()
                .any(|s| !own.cut_by(s.0, s.1) && segments_cross(*s, (a, b)))
    }
    fn add_path(&mut self, path: &[Px]) {
        self.segments.extend(path.windows(2).map(|w| (w[0], w[1])));
    }
}

/// Whether two segments cross (touching counts).
fn segments_cross(s: (Px, Px), t: (Px, Px)) -> bool {
    let orient = |a: Px, b: Px, c: Px| (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
    let (d1, d2) = (orient(t.0, t.1, s.0), orient(t.0, t.1, s.1));
    let (d3, d4) = (orient(s.0, s.1, t.0), orient(s.0, s.1, t.1));
    let opposite = |x: f64, y: f64| (x <= 0.0 && y >= 0.0) || (x >= 0.0 && y <= 0.0);
    // Collinear segments (all four zero) are not treated as crossing.
    opposite(d1, d2) && opposite(d3, d4) && !(d1 == 0.0 && d2 == 0.0)
}

/// Where to put a label of size `(w, h)` for a marker at `p`: the first free box among the
/// eight around it at distance `d`, right first.
fn candidates(p: Px, w: f64, h: f64, d: f64) -> Vec<Rect> {
    let (x, y) = p;
    let at = |x0: f64, y0: f64| Rect {
        x0,
        y0,
        x1: x0 + w,
        y1: y0 + h,
    };
    let diag = 0.75 * d;
    vec![
        at(x + d, y - h / 2.0),
        at(x - d - w, y - h / 2.0),
        at(x - w / 2.0, y - d - h),
        at(x - w / 2.0, y + d),
        at(x + diag, y - diag - h),
        at(x + diag, y + diag),
        at(x - diag - w, y - diag - h),
        at(x - diag - w, y + diag),
    ]
}

struct Placed {
    text: String,
    rect: Rect,
    /// A leader line from the marker, when the label sits away from it.
    leader: Option<(Px, Px)>,
    colour: RGBColor,
}

/// Places a label; `far` allows positions away from the marker, joined by a leader line.
fn place(
    text: &str,
    p: Px,
    area: &Rect,
    obstacles: &mut Obstacles,
    far: bool,
    colour: RGBColor,
) -> Option<Placed> {
    let (w, h) = text_size(text, LABEL_PX);
    let (w, h) = (w + 2.0, h + 2.0);
    let rings: &[f64] = if far {
        &[9.0, 20.0, 32.0, 46.0, 62.0, 80.0, 100.0, 125.0]
    } else {
        &[9.0, 18.0]
    };
    // First with leaders that cross no line; a challenger's label, which must show, then
    // also with leaders that do.
    let passes: &[bool] = if far { &[false, true] } else { &[false] };
    for &cross_lines in passes {
        for (k, &d) in rings.iter().enumerate() {
            for r in candidates(p, w, h, d) {
                if !r.inside(area) || !obstacles.free(&r) {
                    continue;
                }
                let leader = (k > 0).then(|| {
                    // From the marker's edge to the nearest point of the label's box.
                    let q = (p.0.clamp(r.x0, r.x1), p.1.clamp(r.y0, r.y1));
                    let len = ((q.0 - p.0).powi(2) + (q.1 - p.1).powi(2)).sqrt().max(1e-9);
                    let s = (p.0 + (q.0 - p.0) * 7.0 / len, p.1 + (q.1 - p.1) * 7.0 / len);
                    (s, q)
                });
                if let Some((a, b)) = leader {
                    if obstacles.blocks_leader(p, a, b, cross_lines) {
                        continue;
                    }
                    obstacles.segments.push((a, b));
                }
                obstacles.rects.push(r);
                return Some(Placed {
                    text: text.to_string(),
                    rect: r,
                    leader,
                    colour,
                });
            }
        }
    }
    None
}

type Root<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn err<E: std::fmt::Display>(e: E) -> String {
    format!("cannot draw the figure: {e}")
}

fn draw_marker(root: &Root, m: Marker, p: (i32, i32), c: RGBColor) -> Result<(), String> {
    let (x, y) = p;
    let filled = c.filled();
    match m {
        Marker::Circle => root.draw(&Circle::new(p, 4, filled)),
        Marker::Square => root.draw(&Rectangle::new([(x - 4, y - 4), (x + 4, y + 4)], filled)),
        Marker::Triangle => root.draw(&Polygon::new(
            vec![(x, y - 6), (x - 5, y + 4), (x + 5, y + 4)],
            filled,
        )),
        Marker::Diamond => root.draw(&Polygon::new(
            vec![(x, y - 6), (x + 5, y), (x, y + 6), (x - 5, y)],
            filled,
        )),
        Marker::Cross => {
            let s = c.stroke_width(2);
            root.draw(&PathElement::new(vec![(x - 4, y - 4), (x + 4, y + 4)], s))
                .map_err(err)?;
            root.draw(&PathElement::new(vec![(x - 4, y + 4), (x + 4, y - 4)], s))
        }
    }
    .map_err(err)
}

fn ipx(p: Px) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

/// The staircase of a front (sorted by x): across at each point's y to the next point's x,
/// then down.
fn staircase(front: &[Px]) -> Vec<Px> {
    let mut path = Vec::new();
    for (i, &p) in front.iter().enumerate() {
        if i > 0 {
            path.push((p.0, front[i - 1].1));
        }
        path.push(p);
    }
    path
}

/// Pixel positions of a panel's valid points, per series (sorted by x where the series is
/// joined).
type SeriesPx<'a> = Vec<Vec<(Px, &'a Point)>>;

/// A challenger's label text, where its point is, and its colour.
type Label = (String, Px, RGBColor);

/// Pixel centres of the points to ring.
type Rings = BTreeSet<(i64, i64)>;

/// Draws one panel: the axes into `area`, everything else on `root` in absolute pixels, in
/// layers (fronts, sweep lines, challenger links, markers and rings, labels), each layer an
/// obstacle for the labels placed after it.
fn draw_panel(root: &Root, area: &Root, panel: &Panel, fig: &Figure) -> Result<(), String> {
    let (plot_box, series_px) = draw_axes(root, area, panel)?;
    let mut obstacles = Obstacles::default();
    draw_fronts(root, panel, fig, &series_px, &mut obstacles)?;
    draw_lines(root, panel, &series_px, &mut obstacles)?;
    let (rings, challenger_labels) =
        draw_challengers(root, panel, fig, &series_px, &mut obstacles)?;
    draw_markers(root, panel, &series_px, &rings, &mut obstacles)?;
    draw_labels(
        root,
        panel,
        &series_px,
        &challenger_labels,
        &plot_box,
        &mut obstacles,
    )
}

/// The chart's axes, grid and ticks in `area`; the plot's box and every point's pixel position.
fn draw_axes<'a>(
    root: &Root,
    area: &Root,
    panel: &'a Panel,
) -> Result<(Rect, SeriesPx<'a>), String> {
    let pts = |f: fn(&Point) -> f64| {
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| valid(p)).map(f))
            .collect::<Vec<_>>()
    };
    let (xlo, xhi) = range(pts(|p| p.x).into_iter());
    let (ylo, yhi) = range(pts(|p| p.y).into_iter());
    let (w, h) = area.dim_in_pixel();
    // The axes' lengths, roughly (the chart's margins and label areas below).
    let (ax, ay) = (f64::from(w) - 100.0, f64::from(h) - 110.0);
    let (xb, xm) = ticks(xlo, xhi, 62.0 / ax.max(1.0));
    let (yb, ym) = ticks(ylo, yhi, 22.0 / ay.max(1.0));
    let grey = RGBColor(90, 90, 90);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, text_style(TITLE_PX, BLACK))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(
            (10f64.powf(xlo)..10f64.powf(xhi))
                .log_scale()
                .with_key_points(xb.clone())
                .with_light_points(xm.clone()),
            (10f64.powf(ylo)..10f64.powf(yhi))
                .log_scale()
                .with_key_points(yb.clone())
                .with_light_points(ym.clone()),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .bold_line_style(RGBColor(205, 205, 205))
        .light_line_style(RGBColor(238, 238, 238))
        .max_light_lines(100)
        .label_style(text_style(TICK_PX, grey))
        .axis_desc_style(text_style(DESC_PX, BLACK))
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .set_all_tick_mark_size(6)
        .draw()
        .map_err(err)?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let plot_box = Rect {
        x0: f64::from(xr.start),
        y0: f64::from(yr.start),
        x1: f64::from(xr.end),
        y1: f64::from(yr.end),
    };
    // Minor ticks, outside the plot like the labelled ones.
    for &x in &xm {
        let (px, _) = chart.backend_coord(&(x, 10f64.powf(ylo)));
        root.draw(&PathElement::new(
            vec![(px, yr.end), (px, yr.end + 3)],
            grey.stroke_width(1),
        ))
        .map_err(err)?;
    }
    for &y in &ym {
        let (_, py) = chart.backend_coord(&(10f64.powf(xlo), y));
        root.draw(&PathElement::new(
            vec![(xr.start - 3, py), (xr.start, py)],
            grey.stroke_width(1),
        ))
        .map_err(err)?;
    }
    let to_px = |p: &Point| -> Px {
        let (x, y) = chart.backend_coord(&(p.x, p.y));
        (f64::from(x), f64::from(y))
    };
    // Pixel positions of every valid point, per series.
    let series_px: Vec<Vec<(Px, &Point)>> = panel
        .series
        .iter()
        .map(|s| {
            let mut v: Vec<(Px, &Point)> = s
                .points
                .iter()
                .filter(|p| valid(p))
                .map(|p| (to_px(p), p))
                .collect();
            if s.line == Join::ByX {
                v.sort_by(|a, b| a.1.x.total_cmp(&b.1.x));
            }
            v
        })
        .collect();
    Ok((plot_box, series_px))
}

/// The Pareto fronts of `fig`'s groups, dashed staircases under everything else.
fn draw_fronts(
    root: &Root,
    panel: &Panel,
    fig: &Figure,
    series_px: &SeriesPx<'_>,
    obstacles: &mut Obstacles,
) -> Result<(), String> {
    for f in &fig.fronts {
        let mut members: Vec<(f64, f64, Px)> = Vec::new();
        for (s, px) in panel.series.iter().zip(series_px) {
            if s.group.as_deref() == Some(f.group.as_str()) {
                members.extend(px.iter().map(|(q, p)| (p.x, p.y, *q)));
            }
        }
        let xy: Vec<(f64, f64)> = members.iter().map(|m| (m.0, m.1)).collect();
        let front: Vec<Px> = pareto(&xy).into_iter().map(|i| members[i].2).collect();
        if front.len() < 2 {
            continue;
        }
        let path = staircase(&front);
        root.draw(&DashedPathElement::new(
            path.iter().map(|&p| ipx(p)).collect::<Vec<_>>(),
            6,
            4,
            rgb(f.colour).stroke_width(1),
        ))
        .map_err(err)?;
        obstacles.add_path(&path);
    }
    Ok(())
}

/// The lines joining each sweep's points.
fn draw_lines(
    root: &Root,
    panel: &Panel,
    series_px: &SeriesPx<'_>,
    obstacles: &mut Obstacles,
) -> Result<(), String> {
    for (s, px) in panel.series.iter().zip(series_px) {
        if s.line != Join::None && px.len() > 1 {
            let path: Vec<Px> = px.iter().map(|(q, _)| *q).collect();
            root.draw(&PathElement::new(
                path.iter().map(|&p| ipx(p)).collect::<Vec<_>>(),
                rgb(s.colour).stroke_width(2),
            ))
            .map_err(err)?;
            obstacles.add_path(&path);
        }
    }
    Ok(())
}

/// Each challenger's link to the fastest point of another group beating it; the beating
/// points to ring and the challengers' labels.
fn draw_challengers(
    root: &Root,
    panel: &Panel,
    fig: &Figure,
    series_px: &SeriesPx<'_>,
    obstacles: &mut Obstacles,
) -> Result<(Rings, Vec<Label>), String> {
    let mut rings = Rings::new();
    let mut challenger_labels: Vec<Label> = Vec::new();
    for (s, px) in panel.series.iter().zip(series_px) {
        if !s.challenger {
            continue;
        }
        let others: Vec<(f64, f64, Px)> = panel
            .series
            .iter()
            .zip(series_px)
            .filter(|(o, _)| o.group.is_some() && o.group != s.group)
            .flat_map(|(_, v)| v.iter().map(|(q, p)| (p.x, p.y, *q)))
            .collect();
        let xy: Vec<(f64, f64)> = others.iter().map(|o| (o.0, o.1)).collect();
        for (q, p) in px {
            let text = match fastest_beating((p.x, p.y), &xy) {
                Some(i) => {
                    let b = others[i].2;
                    root.draw(&DashedPathElement::new(
                        vec![ipx(*q), ipx(b)],
                        2,
                        3,
                        LINK.stroke_width(1),
                    ))
                    .map_err(err)?;
                    obstacles.segments.push((*q, b));
                    rings.insert((b.0.round() as i64, b.1.round() as i64));
                    p.label.clone()
                }
                None if fig.beats.is_some() => format!("{}: not beaten", p.label),
                None => p.label.clone(),
            };
            challenger_labels.push((text, *q, rgb(s.colour)));
        }
    }
    Ok((rings, challenger_labels))
}

/// Every point's marker, on top of the lines, and the rings of the beating points.
fn draw_markers(
    root: &Root,
    panel: &Panel,
    series_px: &SeriesPx<'_>,
    rings: &Rings,
    obstacles: &mut Obstacles,
) -> Result<(), String> {
    for (s, px) in panel.series.iter().zip(series_px) {
        for (q, _) in px {
            draw_marker(root, s.marker, ipx(*q), rgb(s.colour))?;
            obstacles.rects.push(Rect::around(q.0, q.1, 7.0));
        }
    }
    for &(x, y) in rings {
        let c = (x as i32, y as i32);
        root.draw(&Circle::new(c, 10, BLACK.stroke_width(2)))
            .map_err(err)?;
        obstacles.rects.push(Rect::around(x as f64, y as f64, 11.0));
    }
    Ok(())
}

/// The labels: the challengers' first (they must show), then the others where they fit.
fn draw_labels(
    root: &Root,
    panel: &Panel,
    series_px: &SeriesPx<'_>,
    challenger_labels: &[Label],
    plot_box: &Rect,
    obstacles: &mut Obstacles,
) -> Result<(), String> {
    let mut placed = Vec::new();
    for (text, q, colour) in challenger_labels {
        if text.is_empty() {
            continue;
        }
        if let Some(p) = place(text, *q, plot_box, obstacles, true, *colour) {
            placed.push(p);
        }
    }
    for (s, px) in panel.series.iter().zip(series_px) {
        if s.challenger {
            continue;
        }
        for (q, p) in px {
            if p.label.is_empty() {
                continue;
            }
            // A darker shade of the series' colour reads better as text.
            let c = RGBColor(
                (f64::from(s.colour[0]) * 0.75) as u8,
                (f64::from(s.colour[1]) * 0.75) as u8,
                (f64::from(s.colour[2]) * 0.75) as u8,
            );
            if let Some(p) = place(&p.label, *q, plot_box, obstacles, false, c) {
                placed.push(p);
            }
        }
    }
    for p in &placed {
        if let Some((a, b)) = p.leader {
            root.draw(&PathElement::new(
                vec![ipx(a), ipx(b)],
                p.colour.stroke_width(1),
            ))
            .map_err(err)?;
        }
        let style = text_style(LABEL_PX, p.colour).pos(Pos::new(HPos::Left, VPos::Top));
        root.draw(&Text::new(
            p.text.clone(),
            ipx((p.rect.x0 + 1.0, p.rect.y0 + 1.0)),
            style,
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// One legend entry: a sample (line, marker, ring) and its text.
#[derive(Clone, Debug)]
struct Entry {
    text: String,
    colour: RGBColor,
    marker: Option<Marker>,
    line: bool,
    dashed: bool,
    ring: bool,
}

fn legend_entries(fig: &Figure) -> Vec<Entry> {
    let mut out: Vec<Entry> = Vec::new();
    for s in fig.panels.iter().flat_map(|p| &p.series) {
        // A series with nothing to draw (all its points off the log axes) has no entry.
        if out.iter().any(|e| e.text == s.name) || !s.points.iter().any(valid) {
            continue;
        }
        out.push(Entry {
            text: s.name.clone(),
            colour: rgb(s.colour),
            marker: Some(s.marker),
            line: s.line != Join::None,
            dashed: false,
            ring: false,
        });
    }
    let series = || fig.panels.iter().flat_map(|p| &p.series);
    // Only the overlays a panel draws: a front of two points or more, a challenger's link.
    let drawn = |f: &Front| {
        fig.panels.iter().any(|p| {
            p.series
                .iter()
                .filter(|s| s.group.as_deref() == Some(f.group.as_str()))
                .flat_map(|s| s.points.iter().filter(|q| valid(q)))
                .count()
                >= 2
        })
    };
    for f in fig.fronts.iter().filter(|f| drawn(f)) {
        out.push(Entry {
            text: f.name.clone(),
            colour: rgb(f.colour),
            marker: None,
            line: true,
            dashed: true,
            ring: false,
        });
    }
    let challenged = series().any(|s| s.challenger && s.points.iter().any(valid));
    if let Some(b) = fig.beats.as_ref().filter(|_| challenged) {
        out.push(Entry {
            text: b.clone(),
            colour: LINK,
            marker: None,
            line: true,
            dashed: true,
            ring: true,
        });
    }
    out
}

const SAMPLE_W: i32 = 34;

/// Entries laid out in rows across `width`: (entry, x, row).
fn legend_layout(entries: &[Entry], width: i32) -> Vec<(usize, i32, i32)> {
    let mut out = Vec::new();
    let (mut x, mut row) = (16, 0);
    for (i, e) in entries.iter().enumerate() {
        let w = SAMPLE_W + 8 + text_size(&e.text, LABEL_PX).0.ceil() as i32 + 24;
        if x > 16 && x + w > width - 8 {
            x = 16;
            row += 1;
        }
        out.push((i, x, row));
        x += w;
    }
    out
}

/// The figure as an SVG document.
pub fn svg(fig: &Figure) -> Result<String, String> {
    let n = u32::try_from(fig.panels.len().max(1)).map_err(err)?;
    let width = fig.panel_width.saturating_mul(n);
    let entries = legend_entries(fig);
    let layout = legend_layout(&entries, i32::try_from(width).map_err(err)?);
    let rows = layout.iter().map(|l| l.2 + 1).max().unwrap_or(0);
    let legend_h = u32::try_from(rows * LEGEND_ROW + 14).map_err(err)?;
    let height = fig.panel_height + legend_h;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (top, _) = root.split_vertically(fig.panel_height);
        let areas = top.split_evenly((1, n as usize));
        for (panel, area) in fig.panels.iter().zip(&areas) {
            draw_panel(&root, area, panel, fig)?;
        }
        let y0 = i32::try_from(fig.panel_height).map_err(err)? + 4;
        // A rule between the panels and the legend.
        root.draw(&PathElement::new(
            vec![(12, y0), (i32::try_from(width).map_err(err)? - 12, y0)],
            RGBColor(205, 205, 205).stroke_width(1),
        ))
        .map_err(err)?;
        for (i, x, row) in layout {
            let e = &entries[i];
            let yc = y0 + 6 + row * LEGEND_ROW + LEGEND_ROW / 2;
            let (a, b) = ((x, yc), (x + SAMPLE_W, yc));
            if e.line {
                if e.dashed {
                    let (dash, gap) = if e.ring { (2, 3) } else { (6, 4) };
                    root.draw(&DashedPathElement::new(
                        vec![a, b],
                        dash,
                        gap,
                        e.colour.stroke_width(1),
                    ))
                } else {
                    root.draw(&PathElement::new(vec![a, b], e.colour.stroke_width(2)))
                }
                .map_err(err)?;
            }
            if let Some(m) = e.marker {
                draw_marker(&root, m, (x + SAMPLE_W / 2, yc), e.colour)?;
            }
            if e.ring {
                root.draw(&Circle::new((x + SAMPLE_W, yc), 7, BLACK.stroke_width(2)))
                    .map_err(err)?;
            }
            let style = text_style(LABEL_PX, BLACK).pos(Pos::new(HPos::Left, VPos::Center));
            root.draw(&Text::new(e.text.clone(), (x + SAMPLE_W + 12, yc), style))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_read_as_numbers() {
        assert_eq!(tick_label(0.002), "0.002");
        assert_eq!(tick_label(50.0), "50");
        assert_eq!(tick_label(1e4), "10⁴");
        assert_eq!(tick_label(1e-5), "10⁻⁵");
        assert_eq!(tick_label(2e6), "2×10⁶");
        assert_eq!(tick_label(1.0), "1");
        assert_eq!(tick_label(0.0), "");
    }

    #[test]
    fn ticks_label_decades_and_fill_short_axes() {
        let (bold, minor) = ticks(-3.2, 0.1, 0.05);
        assert_eq!(bold, vec![1e-3, 1e-2, 1e-1, 1.0]);
        assert!(minor.len() > 20 && minor.contains(&0.002));
        // Less than a decade: 1, 2, 5 (or more) labelled.
        let (bold, _) = ticks(-0.1, 0.9, 0.05);
        assert!(bold.len() >= 3, "{bold:?}");
    }

    #[test]
    fn fronts_and_beaters() {
        let pts = [(1.0, 5.0), (2.0, 2.0), (3.0, 3.0), (4.0, 1.0), (2.0, 2.0)];
        assert_eq!(pareto(&pts), vec![0, 1, 3]);
        assert_eq!(fastest_beating((3.0, 3.0), &pts), Some(1));
        assert_eq!(fastest_beating((1.0, 5.0), &pts), None);
    }

    #[test]
    fn segments_cut_boxes() {
        let r = Rect {
            x0: 0.0,
            y0: 0.0,
            x1: 10.0,
            y1: 10.0,
        };
        assert!(r.cut_by((-5.0, 5.0), (15.0, 5.0)));
        assert!(r.cut_by((2.0, 2.0), (3.0, 3.0)));
        assert!(!r.cut_by((-5.0, -5.0), (-1.0, 20.0)));
        assert!(!r.cut_by((11.0, 0.0), (20.0, 10.0)));
        assert!(segments_cross(
            ((0.0, 0.0), (2.0, 2.0)),
            ((0.0, 2.0), (2.0, 0.0))
        ));
        assert!(!segments_cross(
            ((0.0, 0.0), (1.0, 0.0)),
            ((0.0, 1.0), (1.0, 1.0))
        ));
    }
}
