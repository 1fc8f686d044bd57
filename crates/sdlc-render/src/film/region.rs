//! The pixels a render computes: a rectangle of the whole image, and the band split behind
//! `--tile K/N`. Every sample is a function of its pixel's whole-image position and the seed,
//! so the regions of a partition put together give the whole image bit for bit.

/// A half-open rectangle of pixels, `x0..x1` × `y0..y1`, in whole-image coordinates (row 0 at
/// the top).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Region {
    /// The whole `w × h` image.
    pub fn full(w: u32, h: u32) -> Region {
        Region {
            x0: 0,
            y0: 0,
            x1: w,
            y1: h,
        }
    }

    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// Tile `k` (0-based) of `n` of a `w × h` image: `n` horizontal bands of whole rows, band
    /// `k` holding rows `⌊k·h/n⌋..⌊(k+1)·h/n⌋`, so the bands partition the image and differ in
    /// height by at most one row. `None` when `k ≥ n`, when `n > h` (some band would be empty)
    /// or when the image has no columns.
    /// Bands, not a grid: each band is one contiguous run of the image's rows, which keeps a
    /// part's bytes contiguous in the assembled file and balances well because neighbouring
    /// rows cost about the same.
    pub fn tile(k: u32, n: u32, w: u32, h: u32) -> Option<Region> {
        // More bands than rows is refused as a whole, whichever band is asked for, so that a
        // split either works for every `k` or for none.
        if k >= n || n > h || w == 0 {
            return None;
        }
        let row = |i: u32| (u64::from(i) * u64::from(h) / u64::from(n)) as u32;
        let r = Region {
            x0: 0,
            y0: row(k),
            x1: w,
            y1: row(k + 1),
        };
        (!r.is_empty()).then_some(r)
    }

    /// True when the rectangle holds no pixel.
    pub fn is_empty(&self) -> bool {
        self.width() == 0 || self.height() == 0
    }

    /// This rectangle grown by `by` pixels on every side, clipped to the `w × h` image.
    pub fn grown(&self, by: u32, w: u32, h: u32) -> Region {
        Region {
            x0: self.x0.saturating_sub(by),
            y0: self.y0.saturating_sub(by),
            x1: self.x1.saturating_add(by),
            y1: self.y1.saturating_add(by),
        }
        .clip(w, h)
    }

    /// This rectangle clipped to the `w × h` image (empty, at the image's corner, when they do
    /// not meet).
    pub fn clip(&self, w: u32, h: u32) -> Region {
        let x1 = self.x1.min(w);
        let y1 = self.y1.min(h);
        Region {
            x0: self.x0.min(x1),
            y0: self.y0.min(y1),
            x1,
            y1,
        }
    }
}
