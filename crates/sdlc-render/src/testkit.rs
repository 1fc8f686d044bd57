//! A small builder of scene IR for tests, examples and benches (not part of the rendering
//! contract): scenes written directly as IR values, without the front end.

pub mod stress;

use glam::DVec3;
use sdlc_ir as ir;
use sdlc_ir::Idx;

/// SplitMix64: a tiny deterministic generator, so tests and measurements see the same
/// numbers on every run without a `rand` dependency.
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// The sampler's generator ([`crate::film::sampler`]), stepped from this state.
    pub fn next_u64(&mut self) -> u64 {
        let mut s = crate::film::sampler::SplitMix64(self.0);
        let v = s.next_u64();
        self.0 = s.0;
        v
    }

    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        let mut s = crate::film::sampler::SplitMix64(self.0);
        let v = s.next_f64();
        self.0 = s.0;
        v
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// 10^u with u uniform in [lo, hi).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.range(lo, hi))
    }

    /// A uniformly distributed unit vector (from z and an angle).
    pub fn direction(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    }

    /// A unit vector in the hemisphere around `n`.
    pub fn hemisphere(&mut self, n: DVec3) -> DVec3 {
        let d = self.direction();
        if d.dot(n) < 0.0 { -d } else { d }
    }

    /// A uniformly distributed unit vector by rejection: a point of the cube [-1, 1)³ with
    /// length in (`min_len`, 1], normalised.
    pub fn direction_in_ball(&mut self, min_len: f64) -> DVec3 {
        loop {
            let v = DVec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l = v.length();
            if l > min_len && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// Builds an [`ir::Scene`] statement by statement, like an SDL file with a current
/// transformation and a current material.
#[derive(Debug)]
pub struct SceneBuilder {
    pub scene: ir::Scene,
    /// The current material (copied into each object).
    pub material: ir::Material,
    /// The current transformation, as the IR stores it.
    pub transform: ir::Transform,
}

impl Default for SceneBuilder {
    fn default() -> Self {
        Self::new()
    }
}

/// Row-major 3×4 product `a · b` of two affine matrices.
pub fn mul(a: &ir::Transform, b: &ir::Transform) -> ir::Transform {
    let mut out = [0.0; 12];
    for r in 0..3 {
        for c in 0..4 {
            let mut v = if c == 3 { a.at(r, 3) } else { 0.0 };
            for k in 0..3 {
                v += a.at(r, k) * b.at(k, c);
            }
            out[r * 4 + c] = v;
        }
    }
    ir::Transform(out)
}

pub fn translate(x: f64, y: f64, z: f64) -> ir::Transform {
    ir::Transform([1.0, 0.0, 0.0, x, 0.0, 1.0, 0.0, y, 0.0, 0.0, 1.0, z])
}

pub fn scale(x: f64, y: f64, z: f64) -> ir::Transform {
    ir::Transform([x, 0.0, 0.0, 0.0, 0.0, y, 0.0, 0.0, 0.0, 0.0, z, 0.0])
}

/// Right-handed rotation by `deg` degrees about the axis (x, y, z) (SDL's `rotate`).
pub fn rotate(deg: f64, x: f64, y: f64, z: f64) -> ir::Transform {
    let l = (x * x + y * y + z * z).sqrt();
    let (x, y, z) = (x / l, y / l, z / l);
    let (s, c) = deg.to_radians().sin_cos();
    let t = 1.0 - c;
    ir::Transform([
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        0.0,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        0.0,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
        0.0,
    ])
}

impl SceneBuilder {
    pub fn new() -> Self {
        SceneBuilder {
            scene: ir::Scene::empty(),
            material: ir::Material::default(),
            transform: ir::Transform::IDENTITY,
        }
    }

    pub fn camera(&mut self, eye: [f64; 3], look: [f64; 3], up: [f64; 3], angle: f64) -> &mut Self {
        self.scene.settings.camera = ir::Camera {
            eye,
            look,
            up,
            view_angle: angle,
        };
        self
    }

    pub fn light(&mut self, position: [f64; 3], color: [f64; 3]) -> &mut Self {
        self.scene.lights.push(ir::Light { position, color });
        self.scene.needs.shadows = true;
        self
    }

    /// CT ← CT · m.
    pub fn apply(&mut self, m: ir::Transform) -> &mut Self {
        self.transform = mul(&self.transform, &m);
        self
    }

    pub fn identity(&mut self) -> &mut Self {
        self.transform = ir::Transform::IDENTITY;
        self
    }

    /// A primitive node with the current transform and material (not yet an object).
    pub fn node(&mut self, shape: ir::Shape) -> Idx<ir::Node> {
        let t = Idx::next(&self.scene.transforms);
        self.scene.transforms.push(self.transform);
        let m = Idx::next(&self.scene.materials);
        self.scene.materials.push(self.material.clone());
        let n = Idx::next(&self.scene.nodes);
        self.scene.nodes.push(ir::Node::Primitive {
            shape,
            transform: t,
            material: m,
        });
        n
    }

    pub fn boolean(
        &mut self,
        op: ir::BoolOp,
        left: Idx<ir::Node>,
        right: Idx<ir::Node>,
    ) -> Idx<ir::Node> {
        let n = Idx::next(&self.scene.nodes);
        self.scene.nodes.push(ir::Node::Boolean { op, left, right });
        self.scene.needs.csg = true;
        n
    }

    /// Puts a node on the object list.
    pub fn object(&mut self, node: Idx<ir::Node>) -> &mut Self {
        self.scene.objects.push(node);
        self
    }

    /// A primitive object with the current transform and material.
    pub fn shape(&mut self, shape: ir::Shape) -> &mut Self {
        let n = self.node(shape);
        self.object(n)
    }

    pub fn build(&self) -> ir::Scene {
        let mut s = self.scene.clone();
        let set = &s.settings;
        s.needs.reflection |= s
            .materials
            .iter()
            .any(|m| m.reflectivity > set.min_reflectivity);
        s.needs.refraction |= s
            .materials
            .iter()
            .any(|m| m.transparency > set.min_transparency);
        s.needs.textures |= s.materials.iter().any(|m| m.texture != 0);
        s
    }
}
