//! `--integrator depth`'s image: the renderer's greys spread over the depth range the image
//! shows.

use sdlc_render::RenderOutput;

/// The distance from the eye to the look-at point, the `f` of the depth integrator's grey
/// f / (f + t).
pub(super) fn focus(c: &sdlc_ir::Camera) -> f64 {
    (0..3)
        .map(|k| (c.eye[k] - c.look[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The darkest grey of the depth image, at the farthest visible point (black is a miss).
const FAR_GREY: f64 = 0.2;

/// Spreads the depth integrator's grey over the depth range the image shows: white at the
/// nearest hit, [`FAR_GREY`] at the farthest, linear in distance; misses stay black. The
/// renderer's grey f / (f + t) gives t back exactly for one sample a pixel (and the mean of
/// its samples' greys for more).
pub(super) fn normalise_depth(
    out: &mut RenderOutput,
    f: f64,
    encoding: sdlc_render::film::encoding::Encoding,
) {
    let t_of = |v: f64| (v > 0.0 && f > 0.0).then(|| f * (1.0 / v - 1.0));
    let (near, far) = out
        .linear
        .chunks_exact(3)
        .filter_map(|c| t_of(c[0]))
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        });
    let range = far - near;
    for c in out.linear.chunks_exact_mut(3) {
        let grey = match t_of(c[0]) {
            Some(t) if range > 0.0 => 1.0 - (1.0 - FAR_GREY) * (t - near) / range,
            Some(_) => 1.0,
            None => 0.0,
        };
        c.fill(grey);
    }
    out.image.rgb = out.linear.iter().map(|&c| encoding.byte(c)).collect();
}
