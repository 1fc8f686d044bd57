//! The one rule for a camera that defines no view (SDL2011), shared by the lowering (a
//! `camera` statement) and the command line (a camera changed by `--eye`, `--look`, `--up`).

use crate::Camera;

impl Camera {
    /// Why this camera defines no view, or `None`: the eye is the look-at point, or the up
    /// vector is zero or parallel to the viewing direction (up × (eye − look) = 0, exactly).
    pub fn degeneracy(&self) -> Option<&'static str> {
        let (eye, look, up) = (self.eye, self.look, self.up);
        let n = [eye[0] - look[0], eye[1] - look[1], eye[2] - look[2]];
        let cross = [
            up[1] * n[2] - up[2] * n[1],
            up[2] * n[0] - up[0] * n[2],
            up[0] * n[1] - up[1] * n[0],
        ];
        if n == [0.0; 3] {
            Some("the eye and the look-at point are the same point")
        } else if cross == [0.0; 3] {
            Some("the up vector is zero or parallel to the viewing direction")
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::Camera;

    #[test]
    fn degenerate_cameras() {
        let cam = |eye, look, up| Camera {
            eye,
            look,
            up,
            view_angle: 45.0,
        };
        assert_eq!(Camera::default().degeneracy(), None);
        assert!(
            cam([0.0; 3], [0.0; 3], [0.0, 1.0, 0.0])
                .degeneracy()
                .is_some()
        );
        assert!(cam([5.0; 3], [0.0; 3], [0.0; 3]).degeneracy().is_some());
        assert!(
            cam([0.0, 5.0, 0.0], [0.0; 3], [0.0, 1.0, 0.0])
                .degeneracy()
                .is_some()
        );
    }
}
