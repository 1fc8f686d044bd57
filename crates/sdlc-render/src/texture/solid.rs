//! The solid textures: functions of the object-space (generic-coordinate) hit point, so they
//! move, turn and scale with their object. Each returns a grey factor; a parameter that is
//! missing, not finite or out of its range takes its default.

use glam::DVec3;
use std::f64::consts::TAU;

/// Parameter `i` of `params`, or `default` when missing, not finite or rejected by `ok`.
fn param(params: &[f64], i: usize, default: f64, ok: fn(f64) -> bool) -> f64 {
    match params.get(i) {
        Some(&x) if x.is_finite() && ok(x) => x,
        _ => default,
    }
}

fn positive(x: f64) -> bool {
    x > 0.0
}

fn any(_: f64) -> bool {
    true
}

/// `texture -1`, the 3-D checkerboard: Hill's jump function
/// jump(x, y, z) = (⌊x/s⌋ + ⌊y/s⌋ + ⌊z/s⌋) mod 2 (Hill writes ⌊A + x/s⌋ with a large offset A
/// because C's `int()` truncates towards zero; with a true floor the offset changes nothing).
/// Cells are cubes of side s aligned with the object's axes; the cell [0, s)³ is even.
///
/// `parameters`:
/// 1. s, the cell size (default 0.5; must be > 0);
/// 2. a, the factor on even cells (default 1);
/// 3. b, the factor on odd cells (default 0.2).
pub fn checkerboard(p: DVec3, params: &[f64]) -> f64 {
    let s = param(params, 0, 0.5, positive);
    let a = param(params, 1, 1.0, any);
    let b = param(params, 2, 0.2, any);
    // rem_euclid on the float floor is exact and never overflows (unlike a cast to int).
    let parity = (p / s)
        .floor()
        .to_array()
        .iter()
        .map(|c| c.rem_euclid(2.0))
        .sum::<f64>();
    if parity.rem_euclid(2.0) == 1.0 { b } else { a }
}

/// `texture -2`, wood: concentric rings about the object's z axis (the axis of the generic
/// cylinder and cone), wobbling with the angle and twisting along z:
/// q = r/M + K·sin(N·θ + B·z) with r = √(x² + y²), θ = atan2(y, x); the factor blends
/// smoothly from a (at whole q) to b (half-way between rings): a + (b - a)·(1 - cos 2πq)/2.
/// Give the material the wood's colour; the texture only shades it.
///
/// `parameters`:
/// 1. M, the ring spacing (default 0.1; must be > 0);
/// 2. K, the wobble amplitude in rings (default 0.3);
/// 3. N, wobbles per turn (default 4; rounded to a whole number so rings close up);
/// 4. B, twist of the wobble along z in radians per unit (default 3);
/// 5. a, the factor on the light wood (default 1);
/// 6. b, the factor in the dark rings (default 0.5).
pub fn wood(p: DVec3, params: &[f64]) -> f64 {
    let m = param(params, 0, 0.1, positive);
    let k = param(params, 1, 0.3, any);
    let n = param(params, 2, 4.0, |x| x.abs() < 1e6).round();
    let twist = param(params, 3, 3.0, any);
    let a = param(params, 4, 1.0, any);
    let b = param(params, 5, 0.5, any);
    let r = (p.x * p.x + p.y * p.y).sqrt();
    let theta = p.y.atan2(p.x);
    let q = r / m + k * (n * theta + twist * p.z).sin();
    let band = 0.5 - 0.5 * (TAU * q).cos();
    finite_or(a + (b - a) * band, a)
}

/// `texture -3`, marble: veins along z disturbed by turbulence (Hill, after Perlin):
/// v = ½ + ½·sin(2π·f·z + A·turb(g·p)), factor = b + (a - b)·v, where turb is the
/// normalised sum Σₖ noise(2ᵏ·x)/2ᵏ⁺¹ over the octaves, and noise is value noise on the
/// integer lattice (a fixed 256-entry permutation and value table, smoothstep-blended
/// trilinear interpolation), in [0, 1]. Deterministic: no run-time randomness.
///
/// `parameters`:
/// 1. f, veins per unit along z (default 1);
/// 2. A, the turbulence strength (default 6, Hill's);
/// 3. g, the noise frequency: lattice cells per unit (default 4; must be > 0);
/// 4. the number of octaves (default 5; 1 to 8);
/// 5. a, the factor on the stone (default 1);
/// 6. b, the factor in the veins (default 0.3).
pub fn marble(p: DVec3, params: &[f64]) -> f64 {
    let f = param(params, 0, 1.0, any);
    let strength = param(params, 1, 6.0, any);
    let g = param(params, 2, 4.0, positive);
    let octaves = param(params, 3, 5.0, |x| (1.0..=8.0).contains(&x)) as u32;
    let a = param(params, 4, 1.0, any);
    let b = param(params, 5, 0.3, any);
    let v = 0.5 + 0.5 * (TAU * f * p.z + strength * turbulence(p * g, octaves)).sin();
    finite_or(b + (a - b) * v, a)
}

fn finite_or(x: f64, fallback: f64) -> f64 {
    if x.is_finite() { x } else { fallback }
}

/// Σₖ noise(2ᵏ·p)/2ᵏ⁺¹ for k < octaves, divided by Σ 1/2ᵏ⁺¹ so it stays in [0, 1].
pub fn turbulence(p: DVec3, octaves: u32) -> f64 {
    let (mut sum, mut norm, mut scale) = (0.0, 0.0, 1.0);
    for _ in 0..octaves.clamp(1, 8) {
        sum += noise(p * scale) / (2.0 * scale);
        norm += 1.0 / (2.0 * scale);
        scale *= 2.0;
    }
    sum / norm
}

/// Value noise in [0, 1]: the lattice values at the 8 corners of p's unit cell, blended by
/// smoothstep weights. Continuous everywhere; equal to the lattice value at lattice points.
pub fn noise(p: DVec3) -> f64 {
    if !p.is_finite() {
        return 0.5;
    }
    let cell = p.floor();
    let t = p - cell;
    let w = t * t * (DVec3::splat(3.0) - 2.0 * t);
    // Lattice coordinates modulo 256 (exact on floats, so no overflow for huge p).
    let ix = cell.x.rem_euclid(256.0) as usize;
    let iy = cell.y.rem_euclid(256.0) as usize;
    let iz = cell.z.rem_euclid(256.0) as usize;
    let at = |dx: usize, dy: usize, dz: usize| lattice(ix + dx, iy + dy, iz + dz);
    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let x00 = lerp(at(0, 0, 0), at(1, 0, 0), w.x);
    let x10 = lerp(at(0, 1, 0), at(1, 1, 0), w.x);
    let x01 = lerp(at(0, 0, 1), at(1, 0, 1), w.x);
    let x11 = lerp(at(0, 1, 1), at(1, 1, 1), w.x);
    lerp(lerp(x00, x10, w.y), lerp(x01, x11, w.y), w.z)
}

/// The value at lattice point (i, j, k), each taken modulo 256.
pub(crate) fn lattice(i: usize, j: usize, k: usize) -> f64 {
    let h = PERM[(PERM[(PERM[i & 255] as usize + j) & 255] as usize + k) & 255];
    f64::from(h) / 255.0
}

/// A fixed permutation of 0..=255: a Fisher–Yates shuffle driven by a 64-bit LCG with a
/// fixed seed, computed at compile time.
pub(crate) const PERM: [u8; 256] = permutation(0x5D1C_2026);

const fn permutation(seed: u64) -> [u8; 256] {
    let mut p = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        p[i] = i as u8;
        i += 1;
    }
    let mut state = seed;
    let mut n = 255;
    while n > 0 {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let j = ((state >> 33) % (n as u64 + 1)) as usize;
        let tmp = p[n];
        p[n] = p[j];
        p[j] = tmp;
        n -= 1;
    }
    p
}
