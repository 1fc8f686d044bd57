//! Output encoding: how a linear colour component becomes a byte (docs/language.md §4.1).
//!
//! `Linear` is Hill's behaviour (the value itself, as his OpenGL output); `Srgb` applies the
//! sRGB transfer function first (IEC 61966-2-1), so the bytes mean what viewers and POV-Ray's
//! PNGs mean and the dark end gets most of the 256 levels instead of a handful. The curve and
//! its exact byte table are in [`super::srgb`].

pub use super::srgb::{linear_to_srgb, srgb_to_linear};

/// The transfer function applied before quantising.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// round(255·clamp(c)): no curve (Hill's output; the default).
    #[default]
    Linear,
    /// round(255·srgb(clamp(c))), srgb the IEC 61966-2-1 curve.
    Srgb,
}

impl Encoding {
    /// The byte of linear component `c` (NaN gives 0).
    pub fn byte(self, c: f64) -> u8 {
        match self {
            Encoding::Linear => crate::to_byte(c),
            Encoding::Srgb => super::srgb::srgb_byte(c),
        }
    }
}

impl Encoding {
    /// The bytes of `linear` into `out` (the same length): [`Encoding::byte`] of each.
    pub fn write_bytes(self, linear: &[f64], out: &mut [u8]) {
        match self {
            Encoding::Linear => {
                for (o, &c) in out.iter_mut().zip(linear) {
                    *o = linear_byte(c);
                }
            }
            Encoding::Srgb => {
                for (o, &c) in out.iter_mut().zip(linear) {
                    *o = super::srgb::srgb_byte(c);
                }
            }
        }
    }
}

/// [`crate::to_byte`] without branches (so the loop over a row vectorises): `max` takes
/// NaN to 0; adding and taking away 2⁵² rounds `v` ∈ [0, 255] to the nearest whole number,
/// ties to even, and a tie that went down to even goes up instead (halves away from zero,
/// as there); `v − r` is exact (Sterbenz), and the low byte of `v + 2⁵²` is `r`.
#[inline(always)]
fn linear_byte(c: f64) -> u8 {
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    // Not `clamp`, which keeps NaN.
    #[allow(clippy::manual_clamp)]
    let v = 255.0 * c.max(0.0).min(1.0);
    let shifted = v + TWO_52;
    let r = shifted - TWO_52;
    (shifted.to_bits() as u8).wrapping_add(u8::from(v - r == 0.5))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_matches_the_standard_and_round_trips() {
        // Anchor points of IEC 61966-2-1: 0.5 linear is byte 188, 0.2158605 (the linear value
        // of byte 128) is 128, 0.0031308 (the knee) is 12.92·0.0031308·255 = 10.3 → 10.
        assert_eq!(Encoding::Srgb.byte(0.5), 188);
        assert_eq!(Encoding::Srgb.byte(0.215_860_5), 128);
        assert_eq!(Encoding::Srgb.byte(0.003_130_8), 10);
        assert_eq!(Encoding::Srgb.byte(0.0), 0);
        assert_eq!(Encoding::Srgb.byte(1.0), 255);
        assert_eq!(Encoding::Srgb.byte(7.0), 255);
        assert_eq!(Encoding::Srgb.byte(-1.0), 0);
        assert_eq!(Encoding::Srgb.byte(f64::NAN), 0);
        assert_eq!(Encoding::Srgb.byte(f64::INFINITY), 255);
        assert_eq!(Encoding::Linear.byte(0.5), 128);
        for b in 0..=255u8 {
            let v = f64::from(b) / 255.0;
            assert_eq!(Encoding::Srgb.byte(srgb_to_linear(v)), b, "byte {b}");
        }
        // The curve is continuous at its knee and monotone.
        let k = 0.003_130_8;
        assert!((12.92 * k - (1.055 * f64::powf(k, 1.0 / 2.4) - 0.055)).abs() < 1e-6);
        let mut last = -1.0;
        for i in 0..=1000 {
            let v = linear_to_srgb(f64::from(i) / 1000.0);
            assert!(v > last);
            last = v;
        }
    }

    #[test]
    fn the_fast_linear_bytes_are_to_byte() {
        let mut values = vec![
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
            1.0,
            1.0 + 1e-16,
            -1e-300,
            f64::MAX,
            f64::MIN_POSITIVE,
        ];
        // Every half-way point and 8 neighbours on each side (so the values whose product
        // with 255 is exactly a half are in), a fine sweep and random values around [0, 1].
        let mut ties = 0;
        for b in 0..=255u32 {
            let mut c = (f64::from(b) + 0.5) / 255.0;
            for _ in 0..8 {
                c = c.next_down();
            }
            for _ in 0..17 {
                ties += usize::from(255.0 * c == f64::from(b) + 0.5);
                values.push(c);
                c = c.next_up();
            }
        }
        assert!(ties > 100, "{ties} exact halves");
        values.extend((0..=100_000).map(|i| f64::from(i) / 100_000.0));
        let mut rng = crate::testkit::Rng(3);
        values.extend((0..200_000).map(|_| rng.range(-0.1, 1.1)));
        for e in [Encoding::Linear, Encoding::Srgb] {
            let mut out = vec![7u8; values.len()];
            e.write_bytes(&values, &mut out);
            for (&v, &b) in values.iter().zip(&out) {
                assert_eq!(b, e.byte(v), "{e:?} {v:e}");
            }
        }
    }

    #[test]
    fn srgb_spends_more_levels_on_dark_values() {
        // Distinct bytes among linear values below 0.05: linear output has 14, sRGB 64.
        let distinct = |e: Encoding| {
            let mut v: Vec<u8> = (0..5000).map(|i| e.byte(f64::from(i) * 1e-5)).collect();
            v.dedup();
            v.len()
        };
        assert_eq!(distinct(Encoding::Linear), 14);
        assert!(
            distinct(Encoding::Srgb) >= 60,
            "{}",
            distinct(Encoding::Srgb)
        );
    }
}
