//! Interning: equal materials and equal transforms are stored once.
//!
//! Equality is bit-for-bit on the `f64`s (so `0.0` and `-0.0` differ, and the IR keeps every
//! number exactly as computed); indices are handed out in first-use order, so the arenas'
//! order is deterministic even though the lookup tables are hash maps.
//!
//! The tables hold only hash bits and an index per entry; values are compared against the
//! arena itself. Materials (few distinct ones, looked up before every object) use a hash map
//! with chains of equal hashes; transforms (often one distinct per object) an open-addressing
//! table of 8-byte slots at most half full, so interning a scene of a million distinct
//! transforms costs 8 to 16 bytes per transform on top of the arena.

use crate::{Idx, Material, Transform};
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

/// The hash of every field of a material, by its bits. The fields are named one by one (no
/// `..`, so a new field is a compile error here) rather than walked through
/// [`Material::fields`]: the walk's array of twelve named fields was built on every intern,
/// a material statement before every object of a large scene.
fn hash_material(m: &Material) -> u64 {
    let Material {
        ambient,
        diffuse,
        specular,
        emissive,
        specular_exponent,
        specular_fraction,
        surface_roughness,
        speed_of_light,
        transparency,
        reflectivity,
        texture,
        parameters,
    } = m;
    WordHash(0)
        .add_f64s(ambient)
        .add_f64s(diffuse)
        .add_f64s(specular)
        .add_f64s(emissive)
        .add_f64s(&[
            *specular_exponent,
            *specular_fraction,
            *surface_roughness,
            *speed_of_light,
            *transparency,
            *reflectivity,
        ])
        .add(u64::from(*texture as u32))
        .add(parameters.len() as u64)
        .add_f64s(parameters)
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

/// An open-addressing table of arena indices, for the transforms: a scene of a million
/// objects has a million distinct transforms, so nearly every intern is an insert into a
/// table far larger than the caches. One 8-byte slot per entry (31 bits of the hash and the
/// index), at most half full, linear probing: an insert touches one cache line, where
/// [`Chained`] touches the table's control bytes, its bucket and the chain links, with twice
/// the bytes per entry. Growing needs only the slots (the position comes from the hash bits
/// kept), never the arena.
#[derive(Debug, Default)]
struct Slots {
    /// Empty (0) or `digest << 33 | (index + 1)`; the length is a power of two (or 0).
    slots: Vec<u64>,
    len: usize,
}

impl Slots {
    /// As [`Chained::find_or_insert`].
    #[inline]
    fn find_or_insert(
        &mut self,
        h: u64,
        new: u32,
        mut eq: impl FnMut(usize) -> bool,
    ) -> Option<u32> {
        if (self.len + 1) * 2 > self.slots.len() {
            self.grow();
        }
        let digest = h >> 33;
        let mask = self.slots.len() - 1;
        let mut at = digest as usize & mask;
        loop {
            let s = self.slots[at];
            if s == 0 {
                self.slots[at] = (digest << 33) | (u64::from(new) + 1);
                self.len += 1;
                return None;
            }
            if s >> 33 == digest {
                let i = ((s & ((1 << 33) - 1)) - 1) as u32;
                if eq(i as usize) {
                    return Some(i);
                }
            }
            at = (at + 1) & mask;
        }
    }

    /// Doubles the table (at least 64 slots), moving each entry by its kept hash bits.
    #[inline(never)]
    fn grow(&mut self) {
        let cap = (self.slots.len() * 2).max(64);
        let old = std::mem::replace(&mut self.slots, vec![0; cap]);
        let mask = cap - 1;
        for s in old.into_iter().filter(|&s| s != 0) {
            let mut at = (s >> 33) as usize & mask;
            while self.slots[at] != 0 {
                at = (at + 1) & mask;
            }
            self.slots[at] = s;
        }
    }
}

/// Interns materials and transforms into a scene's arenas. Use one interner per pair of
/// arenas, and push to those arenas only through it.
#[derive(Debug, Default)]
pub struct Interner {
    materials: Chained,
    transforms: Slots,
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

/// Equal bits in every field (so `-0.0` is not `0.0`, and a NaN, which validation refuses
/// anyway, equals itself); both materials are destructured without `..`, as in
/// [`hash_material`].
fn same_material(a: &Material, b: &Material) -> bool {
    fn same(p: &[f64], q: &[f64]) -> bool {
        p.len() == q.len() && p.iter().zip(q).all(|(x, y)| x.to_bits() == y.to_bits())
    }
    let Material {
        ambient,
        diffuse,
        specular,
        emissive,
        specular_exponent,
        specular_fraction,
        surface_roughness,
        speed_of_light,
        transparency,
        reflectivity,
        texture,
        parameters,
    } = a;
    let Material {
        ambient: ambient_b,
        diffuse: diffuse_b,
        specular: specular_b,
        emissive: emissive_b,
        specular_exponent: specular_exponent_b,
        specular_fraction: specular_fraction_b,
        surface_roughness: surface_roughness_b,
        speed_of_light: speed_of_light_b,
        transparency: transparency_b,
        reflectivity: reflectivity_b,
        texture: texture_b,
        parameters: parameters_b,
    } = b;
    texture == texture_b
        && same(ambient, ambient_b)
        && same(diffuse, diffuse_b)
        && same(specular, specular_b)
        && same(emissive, emissive_b)
        && same(
            &[
                *specular_exponent,
                *specular_fraction,
                *surface_roughness,
                *speed_of_light,
                *transparency,
                *reflectivity,
            ],
            &[
                *specular_exponent_b,
                *specular_fraction_b,
                *surface_roughness_b,
                *speed_of_light_b,
                *transparency_b,
                *reflectivity_b,
            ],
        )
        && same(parameters, parameters_b)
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

    /// A material that differs from another in any one field (walked by
    /// `Material::fields_mut`, the one list of fields), by as little as the sign of a zero,
    /// is a new entry; the same material again is not.
    #[test]
    fn every_field_takes_part_in_interning() {
        use crate::MaterialFieldMut;
        let base = Material {
            parameters: vec![0.0, 2.0],
            ..Material::default()
        };
        let n = base.clone().fields_mut().len();
        let mut i = Interner::new();
        let mut mats = Vec::new();
        assert_eq!(i.material(&mut mats, &base), (Idx::new(0), true));
        for (k, tweak) in (0..n).flat_map(|k| [(k, 0), (k, 1)]) {
            let mut m = base.clone();
            if let Some(field) = m.fields_mut().into_iter().nth(k) {
                match field {
                    MaterialFieldMut::Colour(_, c) => c[tweak + 1] = -c[tweak + 1],
                    MaterialFieldMut::Scalar(_, x) if tweak == 0 => *x = -*x,
                    MaterialFieldMut::Scalar(_, x) => *x = f64::from_bits(x.to_bits() + 1),
                    MaterialFieldMut::Texture(t) => *t = [-1, 3][tweak],
                    MaterialFieldMut::Parameters(p) if tweak == 0 => p[0] = -0.0,
                    MaterialFieldMut::Parameters(p) => p.push(0.0),
                }
            }
            // Equality alone decides between materials of equal hash.
            assert!(!same_material(&base, &m), "field {k}, tweak {tweak}");
            assert!(same_material(&m, &m.clone()), "field {k}, tweak {tweak}");
            let (idx, new) = i.material(&mut mats, &m);
            assert!(
                new,
                "field {k}, tweak {tweak}: {m:?} was taken for an earlier one"
            );
            assert_eq!(i.material(&mut mats, &m), (idx, false));
        }
        assert_eq!(i.material(&mut mats, &base.clone()), (Idx::new(0), false));
    }

    /// Transforms across many growths of the table: every distinct one gets the next index
    /// in first-use order, and each (including the last index of a full table) is found
    /// again; values that collide on the kept hash bits, or on the whole hash, are told
    /// apart by comparing them.
    #[test]
    fn transform_table_grows_and_finds_every_entry() {
        let mut i = Interner::new();
        let mut ts = Vec::new();
        let nth = |k: u32| {
            let mut t = Transform::IDENTITY;
            t.0[3] = f64::from(k);
            t.0[7] = -f64::from(k % 7);
            t
        };
        for k in 0..5000 {
            assert_eq!(i.transform(&mut ts, &nth(k)), (Idx::new(k), true), "{k}");
        }
        for k in (0..5000).rev() {
            assert_eq!(i.transform(&mut ts, &nth(k)), (Idx::new(k), false), "{k}");
        }
        assert_eq!(ts.len(), 5000);
        // One hash for every value: equality decides, and probing goes past the others.
        let mut s = Slots::default();
        let vals: Vec<u32> = (0..100).map(|v| v * 3).collect();
        for (k, _) in vals.iter().enumerate() {
            assert_eq!(s.find_or_insert(42 << 40, k as u32, |_| false), None);
        }
        for (k, v) in vals.iter().enumerate() {
            let found = s.find_or_insert(42 << 40, 999, |j| vals.get(j) == Some(v));
            assert_eq!(found, Some(k as u32));
        }
        // The largest index is kept intact.
        let mut s = Slots::default();
        assert_eq!(s.find_or_insert(u64::MAX, u32::MAX, |_| false), None);
        assert_eq!(
            s.find_or_insert(u64::MAX, 0, |j| j == u32::MAX as usize),
            Some(u32::MAX)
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
