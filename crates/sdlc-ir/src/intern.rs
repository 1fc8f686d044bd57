//! Interning: equal materials and equal transforms are stored once.
//!
//! Equality is bit-for-bit on the `f64`s (so `0.0` and `-0.0` differ, and the IR keeps every
//! number exactly as computed); indices are handed out in first-use order, so the arenas'
//! order is deterministic even though the lookup tables are hash maps.
//!
//! The tables hold only a 64-bit hash and an index per entry (plus a chain link for equal
//! hashes); values are compared against the arena itself, so interning a scene of a million
//! distinct transforms costs about 20 bytes per transform on top of the arena.

use crate::{Idx, Material, MaterialField, Transform};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Passes a precomputed 64-bit hash through.
#[derive(Debug, Default)]
struct PassThrough(u64);

impl Hasher for PassThrough {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 << 8) | u64::from(b);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = v;
    }
}

type Table = HashMap<u64, u32, BuildHasherDefault<PassThrough>>;

/// A fast multiplicative hash over 64-bit words (FxHash's mix), finished with a fold so the
/// high bits hash tables look at are well mixed.
#[derive(Clone, Copy)]
struct WordHash(u64);

impl WordHash {
    fn add(self, w: u64) -> Self {
        WordHash((self.0.rotate_left(5) ^ w).wrapping_mul(0x517c_c1b7_2722_0a95))
    }
    fn add_f64s(self, v: &[f64]) -> Self {
        v.iter().fold(self, |h, x| h.add(x.to_bits()))
    }
    fn finish(self) -> u64 {
        self.0 ^ (self.0 >> 29)
    }
}

/// The hash of every field of [`Material::fields`], by its bits.
fn hash_material(m: &Material) -> u64 {
    m.fields()
        .iter()
        .fold(WordHash(0), |h, f| match f {
            MaterialField::Colour(_, c) => h.add_f64s(&c[..]),
            MaterialField::Scalar(_, x) => h.add(x.to_bits()),
            MaterialField::Texture(t) => h.add(u64::from(*t as u32)),
            MaterialField::Parameters(p) => h.add(p.len() as u64).add_f64s(p),
        })
        .finish()
}

const END: u32 = u32::MAX;

/// One hash table with chains of equal hashes, over an arena owned by the caller.
#[derive(Debug, Default)]
struct Chained {
    heads: Table,
    /// For each arena index, the next index with the same hash.
    next: Vec<u32>,
}

impl Chained {
    #[cfg(test)]
    fn find(&self, h: u64, mut eq: impl FnMut(usize) -> bool) -> Option<u32> {
        let mut at = *self.heads.get(&h)?;
        while at != END {
            if eq(at as usize) {
                return Some(at);
            }
            at = self.next.get(at as usize).copied().unwrap_or(END);
        }
        None
    }

    #[cfg(test)]
    fn insert(&mut self, h: u64, idx: u32) {
        let prev = self.heads.insert(h, idx).unwrap_or(END);
        self.link(idx, prev);
    }

    /// The entry equal to the new value (`eq` of an index), or else `new`, the index the new
    /// value gets, recorded: one probe of the table either way (a scene of a million distinct
    /// transforms misses every time, and each probe is a cache miss).
    fn find_or_insert(
        &mut self,
        h: u64,
        new: u32,
        mut eq: impl FnMut(usize) -> bool,
    ) -> Option<u32> {
        use std::collections::hash_map::Entry;
        let prev = match self.heads.entry(h) {
            Entry::Occupied(mut e) => {
                let mut at = *e.get();
                while at != END {
                    if eq(at as usize) {
                        return Some(at);
                    }
                    at = self.next.get(at as usize).copied().unwrap_or(END);
                }
                std::mem::replace(e.get_mut(), new)
            }
            Entry::Vacant(e) => {
                e.insert(new);
                END
            }
        };
        self.link(new, prev);
        None
    }

    fn link(&mut self, idx: u32, prev: u32) {
        if self.next.len() <= idx as usize {
            self.next.resize(idx as usize + 1, END);
        }
        self.next[idx as usize] = prev;
    }
}

/// Interns materials and transforms into a scene's arenas. Use one interner per pair of
/// arenas, and push to those arenas only through it.
#[derive(Debug, Default)]
pub struct Interner {
    materials: Chained,
    transforms: Chained,
}

impl Interner {
    pub fn new() -> Self {
        Self::default()
    }

    /// The index of `m` in `arena`, pushing it if it is new; the flag says whether it was.
    pub fn material(&mut self, arena: &mut Vec<Material>, m: &Material) -> (Idx<Material>, bool) {
        let h = hash_material(m);
        let idx = Idx::next(arena);
        if let Some(i) = self.materials.find_or_insert(h, idx.raw(), |i| {
            arena.get(i).is_some_and(|a| same_material(a, m))
        }) {
            return (Idx::new(i), false);
        }
        arena.push(m.clone());
        (idx, true)
    }

    /// The index of `t` in `arena`, pushing it if it is new; the flag says whether it was.
    pub fn transform(
        &mut self,
        arena: &mut Vec<Transform>,
        t: &Transform,
    ) -> (Idx<Transform>, bool) {
        let h = WordHash(0).add_f64s(&t.0).finish();
        let same = |a: &Transform| {
            a.0.iter()
                .zip(&t.0)
                .all(|(x, y)| x.to_bits() == y.to_bits())
        };
        let idx = Idx::next(arena);
        if let Some(i) = self
            .transforms
            .find_or_insert(h, idx.raw(), |i| arena.get(i).is_some_and(same))
        {
            return (Idx::new(i), false);
        }
        arena.push(*t);
        (idx, true)
    }
}

/// Equal bits in every field of [`Material::fields`] (so `-0.0` is not `0.0`, and a NaN, which
/// validation refuses anyway, equals itself).
fn same_material(a: &Material, b: &Material) -> bool {
    a.fields()
        .iter()
        .zip(b.fields().iter())
        .all(|(x, y)| match (x, y) {
            (MaterialField::Colour(_, p), MaterialField::Colour(_, q)) => {
                p.map(f64::to_bits) == q.map(f64::to_bits)
            }
            (MaterialField::Scalar(_, p), MaterialField::Scalar(_, q)) => {
                p.to_bits() == q.to_bits()
            }
            (MaterialField::Texture(p), MaterialField::Texture(q)) => p == q,
            (MaterialField::Parameters(p), MaterialField::Parameters(q)) => {
                p.len() == q.len()
                    && p.iter()
                        .zip(q.iter())
                        .all(|(a, b)| a.to_bits() == b.to_bits())
            }
            _ => false,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_values_share_an_index() {
        let mut i = Interner::new();
        let mut mats = Vec::new();
        let a = Material::default();
        let b = Material {
            parameters: vec![1.0],
            ..Material::default()
        };
        assert_eq!(i.material(&mut mats, &a), (Idx::new(0), true));
        assert_eq!(i.material(&mut mats, &b), (Idx::new(1), true));
        assert_eq!(i.material(&mut mats, &a.clone()), (Idx::new(0), false));
        assert_eq!(mats.len(), 2);
        let mut ts = Vec::new();
        let mut neg = Transform::IDENTITY;
        neg.0[1] = -0.0;
        assert_eq!(i.transform(&mut ts, &Transform::IDENTITY).0, Idx::new(0));
        assert_eq!(i.transform(&mut ts, &neg).0, Idx::new(1));
        assert_eq!(
            i.transform(&mut ts, &Transform::IDENTITY),
            (Idx::new(0), false)
        );
    }

    #[test]
    fn hash_collisions_are_resolved_by_comparing_values() {
        // Force every entry into one chain.
        let mut c = Chained::default();
        let vals = [10u32, 20, 30];
        for (i, _) in vals.iter().enumerate() {
            c.insert(7, i as u32);
        }
        for (i, v) in vals.iter().enumerate() {
            assert_eq!(c.find(7, |k| vals[k] == *v), Some(i as u32));
        }
        assert_eq!(c.find(7, |_| false), None);
        assert_eq!(c.find(8, |_| true), None);
        // One probe: a match in the chain, or the new index linked in front of it.
        assert_eq!(
            c.find_or_insert(7, 3, |k| vals.get(k) == Some(&20)),
            Some(1)
        );
        assert_eq!(c.find_or_insert(7, 3, |_| false), None);
        assert_eq!(c.find(7, |k| k == 3), Some(3));
        assert_eq!(c.find(7, |k| k == 0), Some(0));
        assert_eq!(c.find_or_insert(9, 4, |_| true), None);
        assert_eq!(c.find(9, |_| true), Some(4));
    }
}
