//! Rows and bands: the shared corner lattice ([`lattice_row`], [`lattice_row_with`]) and the
//! pixels of a row from two lattice rows ([`render_row`], [`render_band`]).

use super::pixel::{Cache, Corners, Settings, level0_in, refine_in, sample_in};
use super::*;

/// The corners `cx ∈ x0..=x1` of lattice row `cy`: `radiance(cx, cy, 0, 0)`, what the pixels
/// `x0..x1` of a row need (so the closure must accept `px == width`, and `py == height` for the
/// bottom image edge). Each corner is a function of its global position only, so a region's
/// corners are exactly the whole image's. A renderer can compute every lattice row in parallel
/// first and then call [`render_row`] per pixel row, which evaluates every corner exactly once;
/// [`render_band`] does both for a band of rows.
pub fn lattice_row<F>(x0: u32, x1: u32, cy: u32, radiance: &mut F) -> Vec<[f64; 3]>
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    (x0..=x1)
        .map(|cx| sanitize(radiance(cx, cy, 0.0, 0.0)))
        .collect()
}

/// [`lattice_row`] for the settings `options`: with [`AdaptiveOptions::sparse`], corner `cx`
/// of an odd column is the mean of corners `cx − 1` and `cx + 1` when those differ by at most
/// the threshold, and traced otherwise (so the closure must accept `px == x1 + 1` too). Each
/// corner is still a function of its global position only.
pub fn lattice_row_with<F>(
    options: &AdaptiveOptions,
    x0: u32,
    x1: u32,
    cy: u32,
    radiance: &mut F,
) -> Vec<[f64; 3]>
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    if !options.sparse {
        return lattice_row(x0, x1, cy, radiance);
    }
    let threshold = Settings::of(options).threshold;
    // The even corners from the one at or before x0 to the one at or after x1.
    let first = x0 & !1;
    let last = x1.saturating_add(x1 & 1);
    let even: Vec<[f64; 3]> = (first..=last)
        .step_by(2)
        .map(|cx| sanitize(radiance(cx, cy, 0.0, 0.0)))
        .collect();
    let at = |cx: u32| {
        even.get(((cx - first) / 2) as usize)
            .copied()
            .unwrap_or([0.0; 3])
    };
    (x0..=x1)
        .map(|cx| {
            if cx % 2 == 0 {
                return at(cx);
            }
            between(at(cx - 1), at(cx + 1), threshold, || {
                sanitize(radiance(cx, cy, 0.0, 0.0))
            })
        })
        .collect()
}

/// A corner between two traced ones `a` and `b` (its neighbours along a row, or in the rows
/// above and below): their mean where they differ by at most `threshold`, else `trace()`.
fn between(a: [f64; 3], b: [f64; 3], threshold: f64, trace: impl FnOnce() -> [f64; 3]) -> [f64; 3] {
    if unlike(a, b, threshold) {
        return trace();
    }
    let mut m = [0.0; 3];
    add_scaled(&mut m, a, 0.5);
    add_scaled(&mut m, b, 0.5);
    m
}

/// With [`AdaptiveOptions::sparse_rows`], odd lattice row `cy` (not the image's last row)
/// from the finished even rows `above` (`cy − 1`) and `below` (`cy + 1`), each starting at
/// corner `x0`: corner `cx` is the mean of the corners above and below it when those differ
/// by at most the threshold, and traced otherwise. A function of global positions only, as
/// every corner.
pub fn lattice_row_between<F>(
    options: &AdaptiveOptions,
    x0: u32,
    cy: u32,
    (above, below): (&[[f64; 3]], &[[f64; 3]]),
    radiance: &mut F,
) -> Vec<[f64; 3]>
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let threshold = Settings::of(options).threshold;
    (x0..)
        .zip(above.iter().zip(below))
        .map(|(cx, (&a, &b))| between(a, b, threshold, || sanitize(radiance(cx, cy, 0.0, 0.0))))
        .collect()
}

/// The pixels `x0..` of row `py` from its two lattice rows `upper` (row `py`) and `lower` (row
/// `py + 1`), each starting at corner `x0` ([`lattice_row`]): one pixel per pair of adjacent
/// corners (fewer only if a lattice row is short), the same bit for bit as in the whole row.
pub fn render_row<F>(
    options: &AdaptiveOptions,
    seed: u64,
    x0: u32,
    py: u32,
    upper: &[[f64; 3]],
    lower: &[[f64; 3]],
    radiance: &mut F,
) -> Vec<PixelResult>
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let set = Settings::of(options);
    let mut cache = Cache::new(&set);
    let n = upper.len().min(lower.len()).saturating_sub(1);
    let (Some(upper), Some(lower)) = (upper.get(..=n), lower.get(..=n)) else {
        return Vec::new();
    };
    let mut out = Vec::with_capacity(n);
    for (k, px) in (0..n).zip(x0..) {
        let corners = [&upper[k], &upper[k + 1], &lower[k], &lower[k + 1]];
        out.push(sample_in(
            &set,
            seed,
            (px, py),
            corners,
            &mut cache,
            radiance,
        ));
    }
    out
}

/// The level-0 samples ([`level0`]) of the pixels `x0..` of row `py`, from its two lattice rows
/// as in [`render_row`]: what [`render_row_neighbours`] compares between neighbours.
pub fn level0_row<F>(
    options: &AdaptiveOptions,
    seed: u64,
    x0: u32,
    py: u32,
    upper: &[[f64; 3]],
    lower: &[[f64; 3]],
    radiance: &mut F,
) -> Vec<Level0>
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let set = Settings::of(options);
    pixel_corners(x0, upper, lower)
        .map(|(px, corners)| level0_in(&set, seed, (px, py), corners, radiance))
        .collect()
}

/// The level-0 rows around a pixel row, for [`render_row_neighbours`]: each slice holds the
/// pixels `x0..` of its row ([`level0_row`]); `above` and `below` are `None` at the image's
/// top and bottom edges.
#[derive(Clone, Copy, Debug)]
pub struct Around<'a> {
    /// The pixel column of each slice's first element.
    pub x0: u32,
    /// Row `py − 1`.
    pub above: Option<&'a [Level0]>,
    /// Row `py` itself.
    pub row: &'a [Level0],
    /// Row `py + 1`.
    pub below: Option<&'a [Level0]>,
}

impl<'a> Around<'a> {
    /// Row `k` of `rows` (consecutive level-0 rows, each starting at pixel `x0`) and the rows
    /// around it; `None` when there is no row `k`.
    pub fn of(rows: &'a [Vec<Level0>], k: usize, x0: u32) -> Option<Around<'a>> {
        Some(Around {
            x0,
            above: k
                .checked_sub(1)
                .and_then(|k| rows.get(k))
                .map(Vec::as_slice),
            row: rows.get(k)?,
            below: rows.get(k + 1).map(Vec::as_slice),
        })
    }
}

/// [`render_row`] for [`AdaptiveOptions::neighbours`]: a pixel is refined when its own level-0
/// samples are contrasty, or when its level-0 colour differs by more than the threshold (in
/// some channel, clamped to [0, 1], as every contrast here) from that of one of its four
/// neighbours in `around` (POV-Ray's `+AM1` test, on top of the corners). The neighbours
/// catch texture whose few level-0 samples agree by chance: in a field of fine detail a
/// pixel whose five samples happen to be alike sits next to pixels whose samples are not.
pub fn render_row_neighbours<F>(
    options: &AdaptiveOptions,
    seed: u64,
    x0: u32,
    py: u32,
    (upper, lower): (&[[f64; 3]], &[[f64; 3]]),
    around: Around<'_>,
    radiance: &mut F,
) -> Vec<PixelResult>
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let set = Settings::of(options);
    let mut cache = Cache::new(&set);
    let at = |row: Option<&[Level0]>, px: Option<u32>| -> Option<Level0> {
        let i = px?.checked_sub(around.x0)?;
        row?.get(i as usize).copied()
    };
    pixel_corners(x0, upper, lower)
        .map(|(px, corners)| {
            let Some(me) = at(Some(around.row), Some(px)) else {
                return sample_in(&set, seed, (px, py), corners, &mut cache, radiance);
            };
            let differs =
                |n: Option<Level0>| n.is_some_and(|n| unlike(me.flat, n.flat, set.threshold));
            let busy = me.contrasty
                || set.max_depth > 0
                    && (differs(at(Some(around.row), px.checked_sub(1)))
                        || differs(at(Some(around.row), px.checked_add(1)))
                        || differs(at(around.above, Some(px)))
                        || differs(at(around.below, Some(px))));
            if busy {
                refine_in(&set, seed, (px, py), corners, me, &mut cache, radiance)
            } else {
                PixelResult {
                    color: me.flat,
                    samples: u32::from(me.centre.is_some()),
                }
            }
        })
        .collect()
}

/// Pixel `px` from `x0` on and its four corners (top-left, top-right, bottom-left,
/// bottom-right) from two lattice rows starting at corner `x0`. The rows are lattice rows
/// ([`lattice_row`] and its kin), whose samples are finite already.
fn pixel_corners<'a>(
    x0: u32,
    upper: &'a [[f64; 3]],
    lower: &'a [[f64; 3]],
) -> impl Iterator<Item = (u32, Corners<'a>)> + 'a {
    let pairs = |row: &'a [[f64; 3]]| row.iter().zip(row.get(1..).unwrap_or(&[]));
    (x0..)
        .zip(pairs(upper).zip(pairs(lower)))
        .map(|(px, ((tl, tr), (bl, br)))| (px, [tl, tr, bl, br]))
}

/// Renders rows `y0..y1` of a `width × height` image adaptively (`y1` is clamped to
/// `height`), evaluating the band's lattice rows (see [`lattice_row`]) as it goes: two at a
/// time, or, with [`AdaptiveOptions::neighbours`], all of them plus the level-0 samples of
/// the rows just above and below the band. Splitting an image into bands changes only how
/// many samples are evaluated twice, never a pixel's value.
pub fn render_band<F>(
    options: &AdaptiveOptions,
    seed: u64,
    (width, height): (u32, u32),
    y0: u32,
    y1: u32,
    radiance: &mut F,
) -> BandResult
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let y1 = y1.min(height);
    let rows = y1.saturating_sub(y0);
    let mut pixels = Vec::with_capacity((width as usize).saturating_mul(rows as usize));
    let mut corner_samples = 0u64;
    let mut margin_samples = 0u64;
    if width == 0 || rows == 0 {
        return BandResult {
            pixels,
            corner_samples,
            margin_samples,
        };
    }
    if options.neighbours {
        let (ya, yb) = (y0.saturating_sub(1), y1.saturating_add(1).min(height));
        let lattice: Vec<Vec<[f64; 3]>> = (ya..=yb)
            .map(|cy| lattice_row(0, width, cy, radiance))
            .collect();
        corner_samples += (u64::from(width) + 1) * lattice.len() as u64;
        let level0: Vec<Vec<Level0>> = lattice
            .windows(2)
            .zip(ya..)
            .map(|(pair, py)| match pair {
                [up, low] => level0_row(options, seed, 0, py, up, low, radiance),
                _ => Vec::new(),
            })
            .collect();
        let centres = |row: &[Level0]| row.iter().filter(|l| l.centre.is_some()).count() as u64;
        for py in y0..y1 {
            let k = (py - ya) as usize;
            let (Some(up), Some(low), Some(around)) = (
                lattice.get(k),
                lattice.get(k + 1),
                Around::of(&level0, k, 0),
            ) else {
                continue;
            };
            pixels.extend(render_row_neighbours(
                options,
                seed,
                0,
                py,
                (up, low),
                around,
                radiance,
            ));
        }
        margin_samples += level0
            .iter()
            .zip(ya..)
            .filter(|(_, py)| !(y0..y1).contains(py))
            .map(|(row, _)| centres(row))
            .sum::<u64>();
        return BandResult {
            pixels,
            corner_samples,
            margin_samples,
        };
    }
    let mut upper = lattice_row(0, width, y0, radiance);
    corner_samples += u64::from(width) + 1;
    for py in y0..y1 {
        let lower = lattice_row(0, width, py + 1, radiance);
        corner_samples += u64::from(width) + 1;
        pixels.extend(render_row(options, seed, 0, py, &upper, &lower, radiance));
        upper = lower;
    }
    BandResult {
        pixels,
        corner_samples,
        margin_samples,
    }
}
