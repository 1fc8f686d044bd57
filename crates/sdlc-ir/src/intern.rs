//! Interning: equal materials and equal transforms are stored once.
//!
//! Equality is bit-for-bit on the `f64`s (so `0.0` and `-0.0` differ, and the IR keeps every
//! number exactly as computed); indices are handed out in first-use order, so the arenas'
//! order is deterministic even though the lookup tables are hash maps.

use crate::{Idx, Material, Transform};
use std::collections::HashMap;

/// Interns materials and transforms into a scene's arenas.
#[derive(Debug, Default)]
pub struct Interner {
    materials: HashMap<Box<[u64]>, Idx<Material>>,
    transforms: HashMap<[u64; 12], Idx<Transform>>,
    key: Vec<u64>,
}

impl Interner {
    pub fn new() -> Self {
        Self::default()
    }

    /// The index of `m` in `arena`, pushing it if it is new; the flag says whether it was.
    pub fn material(&mut self, arena: &mut Vec<Material>, m: &Material) -> (Idx<Material>, bool) {
        self.key.clear();
        material_key(m, &mut self.key);
        if let Some(&idx) = self.materials.get(self.key.as_slice()) {
            return (idx, false);
        }
        let idx = Idx::next(arena);
        arena.push(m.clone());
        self.materials.insert(self.key.as_slice().into(), idx);
        (idx, true)
    }

    /// The index of `t` in `arena`, pushing it if it is new; the flag says whether it was.
    pub fn transform(
        &mut self,
        arena: &mut Vec<Transform>,
        t: &Transform,
    ) -> (Idx<Transform>, bool) {
        let key = t.0.map(f64::to_bits);
        if let Some(&idx) = self.transforms.get(&key) {
            return (idx, false);
        }
        let idx = Idx::next(arena);
        arena.push(*t);
        self.transforms.insert(key, idx);
        (idx, true)
    }
}

fn material_key(m: &Material, out: &mut Vec<u64>) {
    for c in [m.ambient, m.diffuse, m.specular, m.emissive] {
        out.extend(c.map(f64::to_bits));
    }
    out.extend(
        [
            m.specular_exponent,
            m.specular_fraction,
            m.surface_roughness,
            m.speed_of_light,
            m.transparency,
            m.reflectivity,
        ]
        .map(f64::to_bits),
    );
    // The texture is an i32; its bits as an unsigned value keep keys distinct.
    out.push(u64::from(m.texture as u32));
    out.extend(m.parameters.iter().map(|p| p.to_bits()));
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
}
