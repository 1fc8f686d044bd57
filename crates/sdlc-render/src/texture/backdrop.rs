//! What a primary ray that hits nothing shows: the background colour, or the pixel of a
//! `backgroundImage` (ECE 661 dialect, docs/language.md §6.2) behind the image point it went
//! through.
//!
//! The student program showed the image 1:1 in screen pixels, its bottom-left pixel at the
//! screen's bottom-left pixel, and the background colour where the image does not reach; it
//! was not scaled to the frame. The same holds here, for every sample of a pixel, so an image
//! with a pixel per screen pixel comes out exactly; and since the lookup uses whole-image
//! pixel coordinates, tiles and regions show the same backdrop as the whole frame.

use super::{Pixmap, PixmapLimits};
use glam::DVec3;
use sdlc_diag::Diagnostic;
use std::path::Path;

/// The background colour and the background image, if the scene has one.
#[derive(Clone, Debug)]
pub struct Backdrop {
    colour: DVec3,
    image: Option<Pixmap>,
    /// The frame's width and height in pixels: image rows count from its bottom.
    frame: (u32, u32),
}

impl Backdrop {
    /// The plain background colour.
    pub fn colour(colour: DVec3) -> Backdrop {
        Backdrop {
            colour,
            image: None,
            frame: (0, 0),
        }
    }

    /// The scene's backdrop for a frame of `frame` = (width, height) pixels: its background
    /// image (a path relative to `base_dir`) read within `limits`, or just the colour.
    pub fn load(
        scene: &sdlc_ir::Scene,
        base_dir: &Path,
        limits: &PixmapLimits,
        frame: (u32, u32),
    ) -> Result<Backdrop, Box<Diagnostic>> {
        let colour = DVec3::from_array(scene.settings.background);
        let image = match &scene.settings.background_image {
            Some(path) => Some(Pixmap::load(&base_dir.join(path), path, limits)?),
            None => None,
        };
        Ok(Backdrop {
            colour,
            image,
            frame,
        })
    }

    /// Builds a backdrop from a decoded image (tests and library users).
    pub fn with_image(colour: DVec3, image: Pixmap, frame: (u32, u32)) -> Backdrop {
        Backdrop {
            colour,
            image: Some(image),
            frame,
        }
    }

    /// Whether there is an image (otherwise every miss shows [`Backdrop::at`]'s colour).
    pub fn has_image(&self) -> bool {
        self.image.is_some()
    }

    /// What a primary ray through image-plane point (x, y) shows, in pixels of the whole
    /// frame with y down from the top: the image's pixel under the screen pixel holding the
    /// point, or the background colour outside the image.
    #[inline]
    pub fn at(&self, x: f64, y: f64) -> DVec3 {
        let Some(img) = &self.image else {
            return self.colour;
        };
        // Pixel corners on the frame's right and bottom edges belong to the last pixel.
        let (w, h) = (f64::from(self.frame.0), f64::from(self.frame.1));
        if !(x >= 0.0 && x <= w && y >= 0.0 && y <= h) {
            return self.colour;
        }
        let col = x.floor().min(w - 1.0).max(0.0);
        let from_bottom = (h - y).floor().min(h - 1.0).max(0.0);
        if col >= f64::from(img.width()) || from_bottom >= f64::from(img.height()) {
            return self.colour;
        }
        let row = img.height() - 1 - from_bottom as u32;
        img.texel(col as u32, row)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 × 2 image: top row red, green, blue; bottom row black, white, grey.
    fn image() -> Pixmap {
        let rgb = vec![
            255, 0, 0, 0, 255, 0, 0, 0, 255, //
            0, 0, 0, 255, 255, 255, 51, 51, 51,
        ];
        Pixmap::from_rgb(3, 2, rgb).expect("a valid 3 × 2 image")
    }

    #[test]
    fn the_image_sits_at_the_bottom_left_pixel_for_pixel() {
        let bg = DVec3::new(0.0, 0.0, 0.6);
        // A 4 × 4 frame: the image covers columns 0..3 of the two bottom rows (2 and 3).
        let b = Backdrop::with_image(bg, image(), (4, 4));
        assert_eq!(b.at(0.5, 3.5), DVec3::ZERO, "bottom-left pixel: black");
        assert_eq!(b.at(1.5, 3.5), DVec3::ONE, "white");
        assert_eq!(b.at(2.5, 2.5), DVec3::Z, "top row, third pixel: blue");
        assert_eq!(b.at(0.25, 2.75), DVec3::X, "any sample of the pixel: red");
        assert_eq!(b.at(3.5, 3.5), bg, "right of the image");
        assert_eq!(b.at(0.5, 1.5), bg, "above the image");
        assert_eq!(
            b.at(0.5, 4.0),
            DVec3::ZERO,
            "the frame's bottom edge is the last row"
        );
        let b = Backdrop::with_image(bg, image(), (3, 2));
        assert_eq!(
            b.at(3.0, 0.0),
            DVec3::Z,
            "the frame's top-right corner is its last pixel"
        );
    }

    #[test]
    fn points_outside_the_frame_and_nan_show_the_colour() {
        let bg = DVec3::new(0.1, 0.2, 0.3);
        let b = Backdrop::with_image(bg, image(), (3, 2));
        for (x, y) in [
            (-0.5, 1.5),
            (0.5, -0.1),
            (0.5, 2.5),
            (3.5, 1.0),
            (f64::NAN, 1.0),
            (1.0, f64::NAN),
        ] {
            assert_eq!(b.at(x, y), bg, "({x}, {y})");
        }
        assert_eq!(Backdrop::colour(bg).at(0.5, 0.5), bg);
        assert!(!Backdrop::colour(bg).has_image());
    }
}
