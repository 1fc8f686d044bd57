//! Per-pixel sample positions: the centre for one sample; for more, stratified jitter (the
//! default) or an Owen-scrambled Sobol sequence ([`SamplerKind`]).
//!
//! Every pixel seeds its own generator from (seed, i, j), so the image is the same for any
//! thread count and any tile order.

/// How the samples of a pixel are placed when there are more than one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SamplerKind {
    /// A jittered √n × √n grid when n is a square, n-rooks otherwise (the default).
    #[default]
    Stratified,
    /// The first n points of the 2-D Sobol sequence, Owen-scrambled (Burley 2020, the
    /// `sobol_burley` crate) with a scramble seed hashed from (seed, i, j): stratified at every
    /// power of two, not only at squares, and independent between pixels.
    Sobol,
}

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast, and good enough to jitter samples.
#[derive(Clone, Debug)]
pub(crate) struct SplitMix64(pub(crate) u64);

impl SplitMix64 {
    pub fn for_pixel(seed: u64, i: u32, j: u32) -> Self {
        let mut s = SplitMix64(seed ^ 0x9E37_79B9_7F4A_7C15);
        let a = s.next_u64();
        let mut s = SplitMix64(a ^ ((i as u64) << 32 | j as u64));
        s.next_u64();
        s
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The first two dimensions of one pixel's Owen-scrambled Sobol sequence: point `n` is
/// `(sobol_burley::sample(n, 0, seed), sobol_burley::sample(n, 1, seed))` bit for bit, composed
/// from the crate's parts as `sample` composes them (tested against it), with what depends on
/// the seed alone hashed once a pixel, the index shuffle shared by the two dimensions, and
/// their Sobol integers computed in closed form: about a third of the instructions of two
/// `sample` calls.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SobolPixel {
    /// The index shuffle's scramble.
    index: u32,
    /// Each dimension's Owen scramble.
    dims: [u32; 2],
}

impl SobolPixel {
    pub(crate) fn new(seed: u32) -> SobolPixel {
        use sobol_burley::parts::hash;
        // `sample`'s constants: the index shuffle's, and those of dimensions 0 and 1 of
        // dimension set 0.
        let s = seed.wrapping_mul(0x9c8f_2d3b);
        SobolPixel {
            index: hash(seed ^ 0x79c6_8e4a),
            dims: [hash(s ^ 0x912f_69ba), hash(s ^ 0x174f_18ab)],
        }
    }

    /// Point `n` (below 2^16) in [0, 1)².
    #[inline]
    pub(crate) fn point(&self, n: u32) -> (f32, f32) {
        use sobol_burley::parts::{owen_scramble_rev, u32_to_f32_norm};
        let shuffled = owen_scramble_rev(n.reverse_bits(), self.index);
        // The Sobol integers of dimensions 0 and 1 (bit-reversed, as the crate keeps them) of
        // the shuffled index's top 16 bits, without the crate's loop over the direction
        // vectors: vector p (for index bit p from the top) of dimension 0 is bit p alone, so
        // that dimension is the bits reversed; vector p of dimension 1 is row p of Pascal's
        // triangle mod 2 (bit k set where k's bits are a subset of p's), so its bit k is the
        // parity of the index bits p ⊇ k: a superset sum over the 4-bit positions, one
        // shift-and-xor per position bit.
        let x = (shuffled & 0xffff_0000).reverse_bits();
        let mut y = x;
        for (shift, positions_without) in [(1, 0x5555), (2, 0x3333), (4, 0x0f0f), (8, 0x00ff)] {
            y ^= (y >> shift) & positions_without;
        }
        // Both scrambled integers reversed back by one 64-bit reversal.
        let x = u64::from(owen_scramble_rev(x, self.dims[0]));
        let y = u64::from(owen_scramble_rev(y, self.dims[1]));
        let both = (x | y << 32).reverse_bits();
        (
            u32_to_f32_norm((both >> 32) as u32),
            u32_to_f32_norm(both as u32),
        )
    }
}

/// Fills `out` with `spp` sample offsets inside the unit pixel square: the centre for one
/// sample; a jittered √spp × √spp grid when spp is a square; otherwise n-rooks (one sample in
/// each row and each column of an spp × spp grid, columns shuffled).
pub(crate) fn pixel_samples(
    kind: SamplerKind,
    spp: u32,
    seed: u64,
    i: u32,
    j: u32,
    out: &mut Vec<(f64, f64)>,
) {
    out.clear();
    if spp <= 1 {
        out.push((0.5, 0.5));
        return;
    }
    let mut rng = SplitMix64::for_pixel(seed, i, j);
    if kind == SamplerKind::Sobol {
        let points = SobolPixel::new((rng.next_u64() >> 32) as u32);
        // sobol_burley indexes at most 2^16 samples (MAX_SPP); beyond, the sequence would
        // repeat, so the count is capped there.
        for k in 0..spp.min(1 << 16) {
            let (x, y) = points.point(k);
            out.push((f64::from(x), f64::from(y)));
        }
        return;
    }
    let root = (spp as f64).sqrt().round() as u32;
    if root * root == spp {
        let inv = 1.0 / root as f64;
        for y in 0..root {
            for x in 0..root {
                let jx = rng.next_f64();
                let jy = rng.next_f64();
                out.push(((x as f64 + jx) * inv, (y as f64 + jy) * inv));
            }
        }
        return;
    }
    let n = spp as usize;
    let inv = 1.0 / n as f64;
    let mut cols: Vec<u32> = (0..spp).collect();
    for k in (1..n).rev() {
        let r = (rng.next_u64() % (k as u64 + 1)) as usize;
        cols.swap(k, r);
    }
    for (k, &c) in cols.iter().enumerate() {
        let jx = rng.next_f64();
        let jy = rng.next_f64();
        out.push(((c as f64 + jx) * inv, (k as f64 + jy) * inv));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_stay_in_the_pixel_and_are_stratified() {
        let mut v = Vec::new();
        let st = SamplerKind::Stratified;
        pixel_samples(st, 1, 7, 3, 4, &mut v);
        assert_eq!(v, [(0.5, 0.5)]);
        pixel_samples(st, 4, 7, 3, 4, &mut v);
        assert_eq!(v.len(), 4);
        for (k, &(x, y)) in v.iter().enumerate() {
            let (cx, cy) = ((k % 2) as f64 * 0.5, (k / 2) as f64 * 0.5);
            assert!(x >= cx && x < cx + 0.5 && y >= cy && y < cy + 0.5);
        }
        pixel_samples(st, 5, 7, 3, 4, &mut v);
        let mut rows: Vec<usize> = v.iter().map(|&(_, y)| (y * 5.0) as usize).collect();
        let mut cols: Vec<usize> = v.iter().map(|&(x, _)| (x * 5.0) as usize).collect();
        rows.sort();
        cols.sort();
        assert_eq!(rows, [0, 1, 2, 3, 4]);
        assert_eq!(cols, [0, 1, 2, 3, 4]);
        let mut w = Vec::new();
        pixel_samples(st, 5, 7, 3, 4, &mut w);
        assert_eq!(v, w, "the same pixel gets the same samples");
    }

    #[test]
    fn sobol_points_are_the_crates_samples() {
        let mut seeds = SplitMix64(9);
        let check = |seed: u32, n: u32| {
            let p = SobolPixel::new(seed).point(n);
            let want = (
                sobol_burley::sample(n, 0, seed),
                sobol_burley::sample(n, 1, seed),
            );
            assert_eq!(
                (p.0.to_bits(), p.1.to_bits()),
                (want.0.to_bits(), want.1.to_bits()),
                "seed {seed} n {n}"
            );
        };
        for seed in [0, 1, 2, u32::MAX, 0x79c6_8e4a] {
            for n in 0..1 << 16 {
                check(seed, n);
            }
        }
        for _ in 0..2000 {
            let seed = (seeds.next_u64() >> 32) as u32;
            for n in 0..300 {
                check(seed, n);
            }
        }
    }

    #[test]
    fn sobol_samples_are_stratified_at_powers_of_two_and_differ_between_pixels() {
        let mut v = Vec::new();
        pixel_samples(SamplerKind::Sobol, 1, 7, 3, 4, &mut v);
        assert_eq!(
            v,
            [(0.5, 0.5)],
            "one sample is the pixel centre, whatever the sampler"
        );
        for n in [4u32, 16, 64] {
            pixel_samples(SamplerKind::Sobol, n, 7, 3, 4, &mut v);
            assert_eq!(v.len(), n as usize);
            assert!(
                v.iter()
                    .all(|&(x, y)| (0.0..1.0).contains(&x) && (0.0..1.0).contains(&y))
            );
            // (0,2)-sequence: every elementary interval of area 1/n holds exactly one point,
            // e.g. the n columns, the n rows and (for n = 4^k) the √n × √n cells.
            let mut cols: Vec<u32> = v.iter().map(|&(x, _)| (x * f64::from(n)) as u32).collect();
            let mut rows: Vec<u32> = v.iter().map(|&(_, y)| (y * f64::from(n)) as u32).collect();
            cols.sort_unstable();
            rows.sort_unstable();
            assert_eq!(cols, (0..n).collect::<Vec<_>>(), "n = {n}");
            assert_eq!(rows, (0..n).collect::<Vec<_>>(), "n = {n}");
            let r = f64::from(n).sqrt() as u32;
            let mut cells: Vec<u32> = v
                .iter()
                .map(|&(x, y)| (y * f64::from(r)) as u32 * r + (x * f64::from(r)) as u32)
                .collect();
            cells.sort_unstable();
            assert_eq!(cells, (0..n).collect::<Vec<_>>(), "n = {n}");
        }
        let mut a = Vec::new();
        let mut b = Vec::new();
        pixel_samples(SamplerKind::Sobol, 16, 7, 3, 4, &mut a);
        pixel_samples(SamplerKind::Sobol, 16, 7, 3, 4, &mut b);
        assert_eq!(a, b, "deterministic");
        pixel_samples(SamplerKind::Sobol, 16, 7, 4, 4, &mut b);
        assert_ne!(a, b, "the neighbouring pixel is scrambled differently");
        pixel_samples(SamplerKind::Sobol, 16, 8, 3, 4, &mut b);
        assert_ne!(a, b, "the seed reaches the scramble");
    }
}
