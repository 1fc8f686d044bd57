//! The camera: Hill's camera in the render frame (docs/language.md §4.1), the camera a
//! render asks for (the scene's with the command line's overrides), the render frame's origin
//! and `--fit`'s choice of eye.

use crate::scene::bounds::Aabb64;
use crate::scene::prepare::{Prepared, v3};
use glam::DVec3;
use sdlc_ir as ir;

/// Hill's camera (docs/language.md §4.1).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Camera {
    pub eye: DVec3,
    pub u: DVec3,
    pub v: DVec3,
    pub n: DVec3,
    pub tan_half: f64,
    /// Distance from the eye to the look-at point (scales the depth integrator).
    pub focus: f64,
}

impl Camera {
    pub fn new(eye: DVec3, look: DVec3, up: DVec3, view_angle_deg: f64) -> Camera {
        let fin = |v: DVec3, d: DVec3| if v.is_finite() { v } else { d };
        let eye = fin(eye, DVec3::splat(5.0));
        let look = fin(look, DVec3::ZERO);
        let up = fin(up, DVec3::Y);
        let mut n = (eye - look).normalize_or_zero();
        if n == DVec3::ZERO {
            n = DVec3::Z;
        }
        let mut u = up.cross(n).normalize_or_zero();
        if u == DVec3::ZERO {
            // `up` parallel to the view direction: any perpendicular will do.
            u = n.any_orthonormal_vector();
        }
        let v = n.cross(u);
        let angle = if view_angle_deg.is_finite() {
            view_angle_deg.clamp(1e-6, 179.999)
        } else {
            45.0
        };
        Camera {
            eye,
            u,
            v,
            n,
            tan_half: (angle.to_radians() * 0.5).tan(),
            focus: (eye - look).length().max(1e-300),
        }
    }

    /// The unit direction through film point (x, y) of a `w × h` image, where pixel (i, j)'s
    /// square is [i, i + 1] × [j, j + 1] and row 0 is at the top.
    #[inline]
    pub fn direction(&self, x: f64, y: f64, w: f64, h: f64) -> DVec3 {
        let aspect = w / h;
        let sx = (2.0 * x / w - 1.0) * aspect * self.tan_half;
        let sy = (1.0 - 2.0 * y / h) * self.tan_half;
        (-self.n + self.u * sx + self.v * sy).normalize()
    }
}

/// Where the render frame's origin lies in world coordinates, for an effective eye `eye`.
///
/// A camera within [`NEAR_ORIGIN`] of the world origin keeps the world frame: subtracting
/// zero changes no bit, so such scenes (all of the committed ones) render exactly as they did
/// before the frame existed. Farther out the frame is centred on the eye itself: the
/// subtraction `x - eye` is exact for every coordinate within a factor of two of the eye's
/// (Sterbenz), primary rays start at exactly zero, and what is left of a coordinate's size is
/// its distance from the camera, the only size that matters for what a pixel shows.
pub(crate) fn render_origin(eye: DVec3) -> DVec3 {
    if eye.is_finite() && eye.abs().max_element() >= NEAR_ORIGIN {
        eye
    } else {
        DVec3::ZERO
    }
}

/// Below this distance from the world origin (in every coordinate) the eye keeps the world
/// frame: 2^20, where the translation sweep still keeps 100 % of whitted.sdl's pixels.
pub(crate) const NEAR_ORIGIN: f64 = 1_048_576.0;

/// The camera a render uses: the scene's, with any command-line overrides applied, in world
/// coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CameraSpec {
    pub eye: DVec3,
    pub look: DVec3,
    pub up: DVec3,
    pub view_angle: f64,
}

impl CameraSpec {
    /// The scene's own camera.
    pub(crate) fn of(scene: &ir::Scene) -> CameraSpec {
        let c = &scene.settings.camera;
        CameraSpec {
            eye: v3(c.eye),
            look: v3(c.look),
            up: v3(c.up),
            view_angle: c.view_angle,
        }
    }
}

/// The camera `--fit` makes of `camera` for an image of aspect `aspect` (width / height): the
/// same view direction, up vector and angle, looking at the centre of the bounding sphere of
/// every finite object (the sphere around their bounding box) from the distance at which that
/// sphere touches the nearer pair of frame edges, plus 5 %. `None` when there is no finite
/// object or the result would not be finite.
pub(crate) fn fit_camera(p: &Prepared, camera: &CameraSpec, aspect: f64) -> Option<CameraSpec> {
    let mut bounds = Aabb64::EMPTY;
    for o in &p.objects {
        if o.bounds.is_finite() && !o.bounds.is_empty() {
            bounds = bounds.union(&o.bounds);
        }
    }
    if bounds.is_empty() || !bounds.is_finite() {
        return None;
    }
    // In the render frame, then back to world coordinates.
    let centre = (bounds.min + bounds.max) * 0.5;
    let radius = ((bounds.max - bounds.min) * 0.5)
        .length()
        .max(f64::MIN_POSITIVE);
    // The same view direction and angle rules as `Camera::new`.
    let mut n = (camera.eye - camera.look).normalize_or_zero();
    if n == DVec3::ZERO {
        n = DVec3::Z;
    }
    let angle = if camera.view_angle.is_finite() {
        camera.view_angle.clamp(1e-6, 179.999)
    } else {
        45.0
    };
    let tan_v = (angle.to_radians() * 0.5).tan();
    let half = tan_v.atan().min((tan_v * aspect).atan());
    let distance = 1.05 * radius / half.sin();
    let look = centre + p.origin;
    let eye = look + n * distance;
    (eye.is_finite() && look.is_finite() && eye != look).then_some(CameraSpec {
        eye,
        look,
        ..*camera
    })
}
