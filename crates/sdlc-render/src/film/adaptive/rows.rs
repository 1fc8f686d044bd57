//! Rows and bands: the shared corner lattice ([`lattice_row`], [`lattice_row_with`]) and the
//! pixels of a row from two lattice rows ([`render_row`], [`render_band`]).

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
    let threshold = if options.threshold.is_nan() {
        0.0
    } else {
        options.threshold.max(0.0)
    };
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
            let (a, b) = (at(cx - 1), at(cx + 1));
            if contrast(&[a, b]) <= threshold {
                let mut m = [0.0; 3];
                add_scaled(&mut m, a, 0.5);
                add_scaled(&mut m, b, 0.5);
                m
            } else {
                sanitize(radiance(cx, cy, 0.0, 0.0))
            }
        })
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
    let mut pixels = Vec::with_capacity(upper.len().saturating_sub(1));
    for (px, (top, bottom)) in (x0..).zip(upper.windows(2).zip(lower.windows(2))) {
        let (Some(&tl), Some(&tr), Some(&bl), Some(&br)) =
            (top.first(), top.get(1), bottom.first(), bottom.get(1))
        else {
            continue;
        };
        let corners = [tl, tr, bl, br].map(sanitize);
        pixels.push(sample_pixel(options, seed, px, py, corners, radiance));
    }
    pixels
}

/// Renders rows `y0..y1` of a `width`-pixel-wide image adaptively, evaluating the band's
/// `rows + 1` lattice rows (see [`lattice_row`]) as it goes. Memory is two lattice rows plus
/// the output. Splitting an image into bands changes only how many corner samples are
/// evaluated twice, never a pixel's value.
pub fn render_band<F>(
    options: &AdaptiveOptions,
    seed: u64,
    width: u32,
    y0: u32,
    y1: u32,
    radiance: &mut F,
) -> BandResult
where
    F: FnMut(u32, u32, f64, f64) -> [f64; 3] + ?Sized,
{
    let rows = y1.saturating_sub(y0);
    let mut pixels = Vec::with_capacity((width as usize).saturating_mul(rows as usize));
    let mut corner_samples = 0u64;
    if width == 0 || rows == 0 {
        return BandResult {
            pixels,
            corner_samples,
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
    }
}
