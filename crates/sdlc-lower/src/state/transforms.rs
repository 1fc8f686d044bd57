//! The current transformation (CT) and its stack, docs/language.md §2.2: `translate`,
//! `scale`, `rotate`, `identityAffine`, `push`, `pop`, and the near-singular warning.

use super::{Lowerer, Site};
use crate::affine::Affine;
use crate::material::numbers;
use sdlc_diag::{Diagnostic, registry};
use sdlc_expand::Frames;
use sdlc_parser::Keyword;
use sdlc_parser::ast::Command;

/// Singular-value ratio below which a transform is reported as nearly singular
/// (docs/language.md §5).
const NEAR_SINGULAR: f64 = 1e-10;

/// What a `scale` multiplies a level's floor by besides its own ratio, and what a `rotate`
/// multiplies it by: room for the rounding of the product (relative 1e-16 per entry).
const ROUNDING: f64 = 0.999;

/// A floor on the singular-value ratio above which a `scale` skips the estimate: the estimate
/// (`Affine::conditioning`) is at least a third of the true ratio, so it is then above
/// 3·10⁻⁹, far from [`NEAR_SINGULAR`] (and its own rounding, relative 10⁻⁸ at such ratios,
/// cannot close the gap). The warning fires exactly as if the estimate had been computed.
const PROVEN: f64 = 1e-8;

/// One level of the CT stack.
#[derive(Clone, Copy, Debug)]
pub(super) struct Level {
    pub(super) m: Affine,
    /// The estimate said nearly singular (so the warning fires only when a statement
    /// crosses the threshold).
    pub(super) near_singular: bool,
    /// A lower bound on the ratio of the smallest to the largest singular value of `m`'s
    /// 3×3 part (0: unknown): the product of the ratios of the `scale`s since the identity
    /// (σmin(AB) ≥ σmin(A)σmin(B), σmax(AB) ≤ σmax(A)σmax(B)), so a chain of
    /// well-proportioned `scale`s needs no estimate.
    pub(super) floor: f64,
}

impl Level {
    pub(super) const IDENTITY: Level = Level {
        m: Affine::IDENTITY,
        near_singular: false,
        floor: 1.0,
    };

    /// A CT set directly, whose conditioning nobody estimated.
    pub(super) fn unknown(m: Affine) -> Level {
        Level {
            m,
            near_singular: false,
            floor: 0.0,
        }
    }
}

/// The near-singular flag and floor after `old` is scaled by the diagonal `s` into `new`.
/// The floor comes only from the product of the factors' ratios, never from an estimate:
/// the estimate is meaningless for a matrix of rank one at double precision (its cofactors
/// are rounding noise), and trusting it could skip a warning the estimate would give later.
fn after_scaling(old: &Level, s: &Affine, new: &Affine) -> (bool, f64) {
    let d = [s.0[0][0].abs(), s.0[1][1].abs(), s.0[2][2].abs()];
    let ratio =
        d.iter().fold(f64::INFINITY, |a, &v| a.min(v)) / d.iter().fold(0.0f64, |a, &v| a.max(v));
    let floor = old.floor * ratio * ROUNDING;
    // (A NaN floor compares false.)
    if floor >= PROVEN {
        return (false, floor);
    }
    (new.conditioning() < NEAR_SINGULAR, floor)
}

impl Lowerer<'_> {
    pub(super) fn ct(&self) -> Affine {
        self.stack.last().map_or(Affine::IDENTITY, |l| l.m)
    }

    pub(super) fn set_ct(&mut self, level: Level) {
        if let Some(top) = self.stack.last_mut() {
            *top = level;
        }
        self.ct_idx = None;
    }

    /// The transformations and the CT stack of docs/language.md §2.2.
    pub(super) fn transform_stmt(
        &mut self,
        kw: Keyword,
        cmd: &Command,
        site: Site,
        frames: &Frames<'_>,
    ) {
        match kw {
            Keyword::Translate => {
                if let Some([x, y, z]) = numbers::<3>(cmd) {
                    self.transform(Affine::translation(x, y, z), cmd, site, frames);
                }
            }
            Keyword::Scale => {
                let Some([x, y, z]) = numbers::<3>(cmd) else {
                    return;
                };
                if let Some(i) = [x, y, z].iter().position(|v| *v == 0.0) {
                    let span = cmd.args.get(i).map_or(cmd.keyword_span, |a| a.span);
                    let d =
                        Diagnostic::new(registry::SINGULAR_TRANSFORM, span, "scale factor of zero")
                            .with_primary_label("this flattens every object to nothing")
                            .with_note("the statement is ignored")
                            .with_help("to make something thin, use a small factor such as 0.01");
                    self.report(d, site.frame, frames);
                    return;
                }
                self.transform(Affine::scaling(x, y, z), cmd, site, frames);
            }
            Keyword::Rotate => {
                let Some([a, x, y, z]) = numbers::<4>(cmd) else {
                    return;
                };
                match Affine::rotation(a, [x, y, z]) {
                    Some(m) => self.transform(m, cmd, site, frames),
                    None => {
                        let span = match (cmd.args.get(1), cmd.args.get(3)) {
                            (Some(b), Some(e)) => b.span.to(e.span),
                            _ => cmd.keyword_span,
                        };
                        let d = Diagnostic::new(
                            registry::ZERO_ROTATION_AXIS,
                            span,
                            "rotation about the zero vector",
                        )
                        .with_primary_label("this axis has no direction")
                        .with_note("the statement is ignored")
                        .with_help("give the axis as a non-zero vector, such as `0 0 1` for z");
                        self.report(d, site.frame, frames);
                    }
                }
            }
            Keyword::IdentityAffine => self.set_ct(Level::IDENTITY),
            Keyword::Push if self.stack.len() > self.opts.max_push_depth => {
                if self.overflow_pushes == 0 {
                    let d = Diagnostic::new(
                        registry::TRANSFORM_STACK_TOO_DEEP,
                        site.span,
                        format!(
                            "`push` nests deeper than {} levels",
                            self.opts.max_push_depth
                        ),
                    )
                    .with_primary_label("the transform stack is full here")
                    .with_help("every `push` needs a matching `pop`; look for a macro that pushes without popping");
                    self.report(d, site.frame, frames);
                }
                self.overflow_pushes += 1;
            }
            Keyword::Pop if self.overflow_pushes > 0 => self.overflow_pushes -= 1,
            Keyword::Push => {
                let top = self.stack.last().copied().unwrap_or(Level::IDENTITY);
                self.stack.push(top);
                self.pushes.push(site);
            }
            Keyword::Pop => {
                if self.stack.len() <= 1 {
                    let d = Diagnostic::new(
                        registry::POP_UNDERFLOW,
                        site.span,
                        "`pop` without a matching `push`",
                    )
                    .with_primary_label("nothing to pop")
                    .with_note("the statement is ignored");
                    self.report(d, site.frame, frames);
                } else {
                    self.stack.pop();
                    self.pushes.pop();
                    self.ct_idx = None;
                }
            }
            _ => {}
        }
    }

    fn transform(&mut self, m: Affine, cmd: &Command, site: Site, frames: &Frames<'_>) {
        let old = self.stack.last().copied().unwrap_or(Level::IDENTITY);
        let was_bad = old.near_singular;
        let new = old.m.then(&m);
        if !new.is_finite() {
            let d = Diagnostic::new(
                registry::SINGULAR_TRANSFORM,
                site.span,
                "this transform makes the current transformation overflow",
            )
            .with_primary_label("the matrix would hold infinite numbers")
            .with_note("the statement is ignored");
            self.report(d, site.frame, frames);
            return;
        }
        // Translations leave the 3x3 part alone and rotations are orthogonal, so only a
        // `scale` changes the singular values.
        let (bad, floor) = match cmd.keyword {
            Keyword::Scale => after_scaling(&old, &m, &new),
            Keyword::Rotate => (was_bad, old.floor * ROUNDING),
            _ => (was_bad, old.floor),
        };
        if bad && !was_bad {
            let d = Diagnostic::new(
                registry::NEAR_SINGULAR_TRANSFORM,
                site.span,
                "the current transformation is nearly singular",
            )
            .with_primary_label(format!(
                "after this `{}` the transformation squashes space by a factor of more than 10^10",
                cmd.keyword.name()
            ))
            .with_note("objects under a nearly singular transform render badly")
            .with_help("use scale factors of similar size, or undo the squashing with `pop`");
            self.report(d, site.frame, frames);
        }
        self.set_ct(Level {
            m: new,
            near_singular: bad,
            floor,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Along random chains of scalings and rotations (some squashing space past 10^10, some
    /// undoing it), the flag is at every step what it was when every `scale` computed the
    /// estimate (a rotation keeps the flag), and a floor that skips the estimate is below
    /// the true ratio (which is at most three times the estimate).
    #[test]
    fn the_floor_never_changes_the_warning() {
        let mut x = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut skipped = 0;
        for _ in 0..2_000 {
            let mut level = Level::IDENTITY;
            let mut estimated = false;
            for _ in 0..40 {
                let r = next();
                let m = if r % 3 == 0 {
                    let axis = [(r >> 8) % 7, (r >> 16) % 5, 1 + (r >> 24) % 3].map(|v| v as f64);
                    Affine::rotation(((r >> 32) % 360) as f64, axis).unwrap_or(Affine::IDENTITY)
                } else {
                    // Factors from 10^-7 to 10^7, often equal (a uniform scale).
                    let f = |k: u64| 10f64.powf(((r >> k) % 1401) as f64 / 100.0 - 7.0);
                    if r % 5 == 0 {
                        Affine::scaling(f(8), f(8), f(8))
                    } else {
                        Affine::scaling(f(8), f(20), f(32))
                    }
                };
                let new = level.m.then(&m);
                if !new.is_finite() {
                    break;
                }
                let (bad, floor) = if r % 3 == 0 {
                    (level.near_singular, level.floor * ROUNDING)
                } else {
                    after_scaling(&level, &m, &new)
                };
                let estimate = new.conditioning();
                if r % 3 != 0 {
                    estimated = estimate < NEAR_SINGULAR;
                }
                assert_eq!(bad, estimated, "{new:?}");
                if floor >= PROVEN {
                    // The estimate was skipped: the floor must be a true bound here.
                    assert!(floor <= estimate * 3.0, "{floor} {estimate}");
                    skipped += 1;
                }
                level = Level {
                    m: new,
                    near_singular: bad,
                    floor,
                };
            }
        }
        assert!(skipped > 1_000, "the shortcut was taken {skipped} times");
    }
}
