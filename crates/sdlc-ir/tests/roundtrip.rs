//! Random valid scenes survive JSON bit for bit: to_json → from_json gives an equal scene,
//! with every f64 identical (including -0.0, subnormals and values near the extremes).

use proptest::prelude::*;
use sdlc_ir::*;
use sdlc_span::FileId;

/// A small deterministic generator driven by proptest's seed.
struct Gen(u64);

impl Gen {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
    /// Any finite f64: random bit patterns, plus the awkward ones.
    fn any_f64(&mut self) -> f64 {
        match self.below(8) {
            0 => -0.0,
            1 => f64::MIN_POSITIVE / 3.0,
            2 => f64::MAX,
            3 => (self.below(2000) as f64 - 1000.0) / 7.0,
            _ => loop {
                let v = f64::from_bits(self.next());
                if v.is_finite() {
                    break v;
                }
            },
        }
    }
    fn pos(&mut self) -> f64 {
        let v = self.any_f64().abs();
        if v > 0.0 { v } else { 1.0 }
    }
    fn v3(&mut self) -> Vec3 {
        [self.any_f64(), self.any_f64(), self.any_f64()]
    }
    fn colour(&mut self) -> Vec3 {
        [
            self.any_f64().abs(),
            self.any_f64().abs(),
            self.any_f64().abs(),
        ]
    }
}

fn scene(seed: u64) -> Scene {
    let mut g = Gen(seed | 1);
    let mut s = Scene::empty();
    s.settings.background = g.v3();
    s.settings.global_ambient = g.v3();
    s.settings.min_reflectivity = g.any_f64();
    s.settings.min_transparency = g.any_f64();
    s.settings.max_recursion_depth = g.below(u64::from(MAX_RECURSION_DEPTH) + 1) as u32;
    s.settings.camera = Camera {
        eye: g.v3(),
        look: g.v3(),
        up: g.v3(),
        view_angle: 1.0 + g.below(178) as f64 + 0.5,
    };
    for _ in 0..g.below(4) {
        s.lights.push(Light {
            position: g.v3(),
            color: g.v3(),
        });
    }
    let npix = g.below(3);
    for k in 0..npix {
        s.pixmaps.push(Pixmap {
            slot: k as u32 + 1,
            path: format!("p{k}.bmp"),
            missing: k == 1,
        });
    }
    for _ in 0..1 + g.below(4) {
        let params = (0..g.below(4)).map(|_| g.any_f64()).collect();
        s.materials.push(Material {
            ambient: g.colour(),
            diffuse: g.colour(),
            specular: g.colour(),
            emissive: g.colour(),
            specular_exponent: g.any_f64().abs(),
            specular_fraction: g.any_f64(),
            surface_roughness: g.any_f64(),
            speed_of_light: g.pos(),
            transparency: g.any_f64(),
            reflectivity: g.any_f64(),
            texture: g.below(npix + 4) as i32 - 3,
            parameters: params,
        });
    }
    for _ in 0..1 + g.below(4) {
        s.transforms
            .push(Transform(std::array::from_fn(|_| g.any_f64())));
    }
    for _ in 0..g.below(3) {
        let nv = 3 + g.below(5) as u32;
        let nn = 1 + g.below(3) as u32;
        let faces = (0..1 + g.below(3))
            .map(|_| {
                let n = 3 + g.below(3) as usize;
                Face {
                    vertices: (0..n).map(|_| g.below(u64::from(nv)) as u32).collect(),
                    normals: (0..n).map(|_| g.below(u64::from(nn)) as u32).collect(),
                }
            })
            .collect();
        s.meshes.push(Mesh {
            path: "m.3vn".into(),
            vertices: (0..nv).map(|_| g.v3()).collect(),
            normals: (0..nn).map(|_| g.v3()).collect(),
            faces,
        });
    }
    for i in 0..1 + g.below(12) as u32 {
        let node = if i >= 2 && g.below(3) == 0 {
            Node::Boolean {
                op: [BoolOp::Union, BoolOp::Intersection, BoolOp::Difference][g.below(3) as usize],
                left: Idx::new(g.below(u64::from(i)) as u32),
                right: Idx::new(g.below(u64::from(i)) as u32),
            }
        } else {
            let shape = match g.below(5) {
                0 => Shape::TaperedCylinder(g.any_f64()),
                1 if !s.meshes.is_empty() => {
                    Shape::Mesh(Idx::new(g.below(s.meshes.len() as u64) as u32))
                }
                2 => Shape::Teapot,
                3 => Shape::Cone,
                _ => Shape::Sphere,
            };
            Node::Primitive {
                shape,
                transform: Idx::new(g.below(s.transforms.len() as u64) as u32),
                material: Idx::new(g.below(s.materials.len() as u64) as u32),
            }
        };
        s.nodes.push(node);
        if g.below(2) == 0 {
            s.objects.push(Idx::new(i));
        }
    }
    s.needs = Needs {
        shadows: g.below(2) == 0,
        reflection: g.below(2) == 0,
        refraction: g.below(2) == 0,
        textures: g.below(2) == 0,
        csg: g.below(2) == 0,
        meshes: g.below(2) == 0,
    };
    if g.below(2) == 0 {
        s.origins.file = "scene.sdl".into();
        for _ in 0..s.nodes.len() {
            s.origins.nodes.push(Origin {
                span: [g.below(100) as u32, 100 + g.below(100) as u32],
                line: 1 + g.below(50) as u32,
                column: 1 + g.below(50) as u32,
                expansion: (0..g.below(3))
                    .map(|k| ExpansionSite {
                        name: format!("m{k}").into(),
                        span: [1, 2],
                        line: 1,
                        column: 2,
                    })
                    .collect(),
            });
        }
    }
    s
}

fn bits(s: &Scene) -> String {
    // Debug of f64 is not bit-exact for -0.0 vs 0.0 equality checks, so compare bit patterns.
    let mut out = String::new();
    for t in &s.transforms {
        for v in t.0 {
            out.push_str(&format!("{:x} ", v.to_bits()));
        }
    }
    for m in &s.materials {
        for v in m.ambient.iter().chain(&m.parameters) {
            out.push_str(&format!("{:x} ", v.to_bits()));
        }
    }
    for m in &s.meshes {
        for v in m.vertices.iter().flatten() {
            out.push_str(&format!("{:x} ", v.to_bits()));
        }
    }
    out
}

proptest! {
    #[test]
    fn json_round_trip_is_exact(seed in any::<u64>(), pretty in any::<bool>()) {
        let s = scene(seed);
        // Random transforms may be singular: a warning, never an error.
        prop_assert!(!validate(&s).iter().any(|d| d.is_error()), "{:?}", validate(&s));
        let json = to_json(&s, pretty);
        let back = from_json(FileId(0), json.as_bytes());
        prop_assert!(back.is_ok(), "{:?}", back.err());
        let back = back.unwrap_or_else(|_| Scene::empty());
        prop_assert_eq!(&back, &s);
        prop_assert_eq!(bits(&back), bits(&s));
        // Deterministic: writing again gives the same bytes.
        prop_assert_eq!(to_json(&back, pretty), json);
    }
}

/// A string of random characters, with the ones JSON escapes (every control character, `"`,
/// `\`) and some beyond ASCII (DEL, `é`, a character outside the BMP) likely.
fn nasty_string(g: &mut Gen) -> String {
    (0..g.below(12))
        .map(|_| match g.below(4) {
            0 => char::from(g.below(0x20) as u8),
            1 => ['"', '\\', '/', '\u{7f}', 'é', '\u{1F600}'][g.below(6) as usize],
            _ => char::from(b' ' + g.below(95) as u8),
        })
        .collect()
}

/// `s` with nasty strings everywhere, some numbers not finite (serde_json writes `null`)
/// and integers at their extremes: not a valid scene, only something to write.
fn nasty(s: &mut Scene, g: &mut Gen) {
    let weird = |g: &mut Gen, v: &mut f64| match g.below(6) {
        0 => *v = f64::NAN,
        1 => *v = f64::INFINITY,
        2 => *v = f64::NEG_INFINITY,
        _ => {}
    };
    for t in &mut s.transforms {
        for v in &mut t.0 {
            weird(g, v);
        }
    }
    for v in &mut s.settings.background {
        weird(g, v);
    }
    for m in &mut s.materials {
        weird(g, &mut m.reflectivity);
        for v in &mut m.parameters {
            weird(g, v);
        }
        m.texture = [i32::MIN, i32::MAX, m.texture][g.below(3) as usize];
    }
    s.settings.max_recursion_depth =
        [u32::MAX, 0, s.settings.max_recursion_depth][g.below(3) as usize];
    s.format = nasty_string(g);
    if g.below(2) == 0 {
        s.settings.background_image = Some(nasty_string(g));
    }
    for p in &mut s.pixmaps {
        p.path = nasty_string(g);
    }
    for m in &mut s.meshes {
        m.path = nasty_string(g);
    }
    for n in &mut s.nodes {
        if let Node::Primitive { shape, .. } = n {
            *shape = Shape::ALL[g.below(Shape::ALL.len() as u64) as usize];
        }
    }
    if g.below(3) == 0 {
        s.origins.file = nasty_string(g);
    }
    for o in &mut s.origins.nodes {
        o.line = [u32::MAX, o.line][g.below(2) as usize];
        o.expansion = (0..g.below(4))
            .map(|_| ExpansionSite {
                name: nasty_string(g).into(),
                span: [g.below(9) as u32, u32::MAX],
                line: 1,
                column: 2,
            })
            .collect();
    }
    // Origins with only lights, or only materials, or none at all.
    for _ in 0..g.below(3) {
        s.origins.lights.push(Origin {
            span: [0, 1],
            line: 1,
            column: 1,
            expansion: Expansion::new(),
        });
    }
    if g.below(4) == 0 {
        s.origins = Origins::default();
    }
}

proptest! {
    /// The hand-written writer makes serde_json's bytes, pretty and compact, whatever the
    /// strings and numbers hold.
    #[test]
    fn the_hand_writer_makes_serde_jsons_bytes(seed in any::<u64>()) {
        let mut s = scene(seed);
        for pretty in [true, false] {
            prop_assert_eq!(to_json(&s, pretty), json::to_json_serde(&s, pretty));
        }
        let mut g = Gen(seed.rotate_left(17) | 1);
        nasty(&mut s, &mut g);
        for pretty in [true, false] {
            prop_assert_eq!(to_json(&s, pretty), json::to_json_serde(&s, pretty));
        }
    }
}

#[test]
fn the_hand_writer_makes_serde_jsons_bytes_for_the_empty_scene() {
    let s = Scene::empty();
    for pretty in [true, false] {
        assert_eq!(to_json(&s, pretty), json::to_json_serde(&s, pretty));
    }
}
