//! `sdlc render --quality N`: sampling settings picked from the measured time-against-error
//! curve (docs/accuracy.md). Preset N aims at the mean FLIP POV-Ray reaches with the N-th of
//! its usual anti-aliasing settings (1: `-A`, 2: `+A0.3 +AM1 +R3`, 3: `+A0.1 +AM2 +R3`,
//! 4: `+A0.05 +AM2 +R4`) in as little time as the measurements found; docs/accuracy.md gives
//! the FLIP each reaches on the benchmark scenes.

use super::adaptive::{AdaptiveOptions, Pattern};
use super::sampler::SamplerKind;
use crate::RenderOptions;

/// The highest preset.
pub const MAX: u32 = 4;

/// What a preset sets: adaptive sampling, or uniform sampling with `spp` samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    pub adaptive: Option<AdaptiveOptions>,
    pub spp: u32,
    pub sampler: SamplerKind,
}

impl Preset {
    /// `base` with this preset's sampling.
    pub fn apply(&self, base: &RenderOptions) -> RenderOptions {
        RenderOptions {
            adaptive: self.adaptive,
            spp: self.spp,
            sampler: self.sampler,
            ..base.clone()
        }
    }
}

/// Preset `n` (1 to [`MAX`]); `None` outside.
pub fn preset(n: u32) -> Option<Preset> {
    // Sobol refinement in every preset; what varies is the threshold, the depth, whether
    // pixel centres are sampled, how much of the corner lattice is traced, and the neighbour
    // test.
    let sobol = |threshold, max_depth| AdaptiveOptions {
        threshold,
        max_depth,
        centre: true,
        pattern: Pattern::Sobol,
        min_depth: 0,
        ..AdaptiveOptions::default()
    };
    let adaptive = |a| Preset {
        adaptive: Some(a),
        spp: 1,
        sampler: SamplerKind::Stratified,
    };
    // Each the cheapest measured setting whose mean FLIP was at most POV-Ray's N-th on every
    // benchmark scene (docs/accuracy.md, "Quality presets").
    match n {
        // A quarter of the corner lattice, no centres: 0.49-1.2 camera rays a pixel where half
        // the lattice at 0.2 took 0.66-1.41 for the same bar.
        1 => Some(adaptive(AdaptiveOptions {
            centre: false,
            sparse: true,
            sparse_rows: true,
            ..sobol(0.15, 1)
        })),
        2 => Some(adaptive(sobol(0.25, 2))),
        3 => Some(adaptive(sobol(0.1, 2))),
        // Without the neighbour test 0.05 was beaten by uniform Sobol sampling at equal time on
        // the textured scenes (pixels of fine texture whose five first samples agree by
        // chance); with it, 0.05 reaches a lower FLIP than 0.03 without, in fewer rays.
        4 => Some(adaptive(AdaptiveOptions {
            neighbours: true,
            ..sobol(0.05, 3)
        })),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_exist_from_one_to_max_and_grow_in_cost() {
        assert!(preset(0).is_none());
        assert!(preset(MAX + 1).is_none());
        // The worst-case samples a pixel never falls from one preset to the next.
        let worst = |p: Preset| match p.adaptive {
            Some(a) => (1u64 << (2 * a.max_depth)) + u64::from(a.centre),
            None => u64::from(p.spp),
        };
        let mut last = 0;
        for n in 1..=MAX {
            let p = preset(n).map(worst).unwrap_or(0);
            assert!(p >= last, "preset {n}");
            last = p;
        }
    }
}
