//! Scene queries: closest hit and shadow feelers, over a BVH (obvhs CWBVH) of the finite
//! top-level objects plus the unbounded ones (planes) tested one by one.
//!
//! Small scenes (under 16 finite objects) get no BVH: their boxes are tested four at a time
//! ([`crate::accel::flat`]). Every object is read through its [`HotPrim`] record. Shadow
//! feelers try the last opaque blocker of their light first (a per-thread cache, as POV-Ray
//! does) and stop at the first opaque blocker.
//!
//! obvhs works in f32. To keep it conservative and working at any scale:
//! - the BVH lives in coordinates normalised to the scene box (centre 0, half-size 1), since
//!   obvhs's f32 surface areas overflow (and its builder panics) for boxes of ~1e19;
//! - each object's box is widened there by 1e-5 before it is rounded outwards to f32;
//! - the ray handed to obvhs starts where the f64 ray enters the scene box, so its f32 origin
//!   is never far from the boxes it is tested against (a camera 1e5 away would otherwise lose
//!   ~1e-2 in the rounding of the origin);
//! - the `t` returned to obvhs (only used to cull nodes) is rounded up.
//!
//! Every primitive test is f64 on the original ray; obvhs's callback index goes through
//! `primitive_indices`, and `tmin` is checked here, not by obvhs.

use crate::accel::hot::HotPrim;
use crate::geometry::intersect::{Hit, Scratch};
use crate::scene::prepare::{Aabb64, Prepared};
// `UVec2` is named by obvhs's `traverse!` macro.
use glam::UVec2;
use glam::{DVec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::Ray;

/// Below this many finite objects, brute force beats the BVH.
const MIN_BVH_OBJECTS: usize = 16;

#[derive(Debug)]
pub(crate) struct Accel {
    bvh: CwBvh,
    /// Per BVH slot (an index into `primitive_indices`, what the traversal callback gets):
    /// the object and, for a world-space sphere, its data inline, so a leaf test reads one
    /// contiguous record instead of chasing object → node → primitive → material.
    hot: Vec<HotPrim>,
    /// The union of the objects' boxes, f64.
    root: Aabb64,
    /// The BVH's coordinates are (world − centre) · inv_scale.
    centre: DVec3,
    inv_scale: f64,
    /// How far (world units, for a unit direction) the f32 ray starts behind the real
    /// origin: 1e-3 of the box's half-size (see [`Accel::ray32`]).
    back: f64,
}

fn down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x { f.next_down() } else { f }
}

fn up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x { f.next_up() } else { f }
}

impl Accel {
    pub(crate) fn build(scene: &Prepared) -> Option<Accel> {
        if scene.finite.len() < MIN_BVH_OBJECTS {
            return None;
        }
        let mut root = Aabb64::EMPTY;
        for &o in &scene.finite {
            root = root.union(&scene.objects[o as usize].bounds);
        }
        // The BVH is built in coordinates normalised to the scene box (centre 0, half-size
        // 1): obvhs computes surface areas in f32, which overflow for boxes of 1e19 and
        // underflow for tiny ones, and its builder then fails. Normalised, any scene whose
        // f64 box is finite works.
        let centre = (root.min + root.max) * 0.5;
        let half = ((root.max - root.min) * 0.5).max_element();
        if !root.is_finite() || !centre.is_finite() || !half.is_finite() {
            return None;
        }
        let inv_scale = if half > 0.0 { 1.0 / half } else { 1.0 };
        if !inv_scale.is_finite() {
            return None;
        }
        // Rounding of f32 origin, direction and slab arithmetic over a ray crossing the
        // normalised box is a few ulps of 1; pad well beyond that.
        let pad = 1e-5;
        let boxes: Vec<Aabb> = scene
            .finite
            .iter()
            .map(|&o| {
                let b = scene.objects[o as usize].bounds;
                let lo = (b.min - centre) * inv_scale - pad;
                let hi = (b.max - centre) * inv_scale + pad;
                Aabb::new(
                    Vec3A::new(down(lo.x), down(lo.y), down(lo.z)),
                    Vec3A::new(up(hi.x), up(hi.y), up(hi.z)),
                )
            })
            .collect();
        // A safety net: should obvhs's builder still fail on some input, the scene is traced
        // without a BVH rather than not at all.
        let bvh = std::panic::catch_unwind(|| crate::accel::bvh_build::build_cwbvh(&boxes)).ok()?;
        let hot = bvh
            .primitive_indices
            .iter()
            .map(|&p| {
                let obj = scene.finite.get(p as usize).copied().unwrap_or(u32::MAX);
                HotPrim::of(scene, obj)
            })
            .collect();
        let world_pad = DVec3::splat(2.0 * pad * half);
        Some(Accel {
            bvh,
            hot,
            root: Aabb64 {
                min: root.min - world_pad,
                max: root.max + world_pad,
            },
            centre,
            inv_scale,
            back: 1e-3 / inv_scale,
        })
    }

    /// The f32 ray for obvhs in the BVH's normalised coordinates, starting where the f64
    /// ray enters the scene box, with a unit direction; and `(shift, λ)` such that the f64
    /// ray's `t` is `shift + t32 / λ`. `None` when the ray misses the scene box in range.
    #[inline(always)]
    fn ray32(
        &self,
        o: DVec3,
        d: DVec3,
        inv_d: DVec3,
        tmin: f64,
        tmax: f64,
    ) -> Option<(Ray, f64, f64)> {
        // From inside the scene box (every secondary ray, usually) the origin needs no shift.
        let inside = (o.cmpge(self.root.min) & o.cmple(self.root.max)).all();
        let (t0, t1) = if inside {
            (0.0, tmax)
        } else {
            // The slab test without `Aabb64::clip`'s per-axis branches (the root box is
            // finite). A ray lying exactly in a face plane gives 0·∞ = NaN on that axis,
            // which `f64::min`/`max` drop, so the ray is refused: right, because the root box
            // is padded beyond every object's own conservative box.
            let a = (self.root.min - o) * inv_d;
            let b = (self.root.max - o) * inv_d;
            let t0 = a.min(b).max_element().max(tmin);
            let t1 = a.max(b).min_element().min(tmax);
            if !(t0 <= t1) {
                return None;
            }
            (t0, t1)
        };
        let len = d.length();
        let inv_len = 1.0 / len;
        let lambda = len * self.inv_scale;
        if !(lambda > 0.0 && lambda < f64::INFINITY) {
            return None;
        }
        // obvhs 0.4's CWBVH culls every node the ray leaves before t = 1e-4 (an absolute
        // epsilon, here in units of the scene box) and ignores `ray.tmin`, so a hit just past
        // the origin could vanish: start the f32 ray a little behind the real origin (1e-3 in
        // box units). The f64 tests in the callbacks still reject everything at or below `tmin`.
        let shift = t0.max(0.0) - self.back * inv_len;
        let os = (o + d * shift - self.centre) * self.inv_scale;
        // `+ 0.0` turns -0.0 into +0.0: obvhs takes the ray octant from `d < 0` but the inverse
        // direction's sign from the sign bit, and on a -0.0 the two disagree and it skips
        // children the ray passes through.
        let (o32, d32) = (os.as_vec3a(), (d * inv_len).as_vec3a() + Vec3A::ZERO);
        // The origin lies in (or on) the normalised box and the direction is unit, so every
        // component is small and the sum is finite exactly when all six are: one test for
        // NaN from a degenerate input.
        let sum = o32 + d32;
        if !(sum.x + sum.y + sum.z).is_finite() {
            return None;
        }
        Some((ray_f32(o32, d32, far32(t1 - shift, lambda)), shift, lambda))
    }
}

/// The f32 `tmax` for obvhs of an f64 distance `t` along the ray (scaled by `lambda` into
/// box units), never below it: the relative pad of 1e-6 is far above f32's rounding
/// (6e-8), so the plain conversion is already conservative. NaN counts as unbounded.
#[inline(always)]
fn far32(t: f64, lambda: f64) -> f32 {
    let far = t * lambda;
    if far < f64::INFINITY {
        (far * (1.0 + 1e-6) + 1e-6) as f32
    } else {
        f32::INFINITY
    }
}

/// `obvhs::ray::Ray::new(o, d, 0, far)` in one SIMD division instead of three scalar ones
/// with branches: the same `safe_inverse` (components within `f32::EPSILON` of zero get
/// `signum / EPSILON`, and `signum(+0.0)` is 1).
#[inline(always)]
fn ray_f32(origin: Vec3A, direction: Vec3A, far: f32) -> Ray {
    let tiny = direction.abs().cmple(Vec3A::splat(f32::EPSILON));
    let inv_direction = Vec3A::select(
        tiny,
        direction.signum() * (1.0 / f32::EPSILON),
        Vec3A::ONE / direction,
    );
    Ray {
        origin,
        direction,
        inv_direction,
        tmin: 0.0,
        tmax: far,
    }
}

/// The closest hit in `(tmin, tmax)` and the object it belongs to.
#[inline(always)]
pub(crate) fn closest(
    scene: &Prepared,
    o: DVec3,
    d: DVec3,
    tmin: f64,
    tmax: f64,
    scratch: &mut Scratch,
) -> Option<(Hit, u32)> {
    let inv_d = d.recip();
    let mut best: Option<(Hit, u32)> = None;
    let mut tbest = tmax;
    for hp in &scene.unbounded_hot {
        if let Some(h) = hp.closest(scene, o, d, inv_d, tmin, tbest, scratch) {
            tbest = h.t;
            best = Some((h, hp.obj));
        }
    }
    match &scene.accel {
        Some(acc) => {
            if let Some((ray, shift, lambda)) = acc.ray32(o, d, inv_d, tmin, tbest) {
                // obvhs's `ray_traverse` with a reused state (see `TraversalSlot`).
                let mut state = scratch.traversal.take(ray.direction);
                let mut ray = ray;
                let mut node;
                obvhs::traverse!(
                    acc.bvh,
                    node,
                    *state,
                    node.intersect_ray(&ray, state.oct_inv4),
                    {
                        if let Some(hp) = acc.hot.get(state.primitive_id as usize)
                            && let Some(h) = hp.closest(scene, o, d, inv_d, tmin, tbest, scratch)
                        {
                            tbest = h.t;
                            best = Some((h, hp.obj));
                            ray.tmax = ray.tmax.min(far32(h.t - shift, lambda));
                        }
                    }
                );
                scratch.traversal.put(state);
            }
        }
        None => scene
            .flat
            .closest(scene, o, d, inv_d, tmin, &mut tbest, &mut best, scratch),
    }
    best
}

/// What every feeler (`t` in `(tmin, 1)`) does first: the object its light's cache names
/// (`None` when that one still blocks it), then the unbounded objects in order: the light
/// left after them and the first opaque one among them, if any.
#[inline(always)]
fn feeler_start(
    scene: &Prepared,
    (o, d, inv_d): (DVec3, DVec3, DVec3),
    tmin: f64,
    scratch: &mut Scratch,
    cache: u32,
) -> Option<(f64, Option<u32>)> {
    if let Some(hp) = scene.hot.get(cache as usize)
        && hp.pass(scene, o, d, inv_d, tmin, 1.0, scratch) <= 0.0
    {
        return None;
    }
    let mut light = 1.0f64;
    for hp in &scene.unbounded_hot {
        light *= hp.pass(scene, o, d, inv_d, tmin, 1.0, scratch);
        if !(light > 0.0) {
            return Some((light, Some(hp.obj)));
        }
    }
    Some((light, None))
}

/// [`transmission`] for a feeler from `o` to light `li` of [`Prepared::lights`], at `o + d`:
/// in a scene without a BVH, the finite objects it may meet are picked by their cones from
/// that light ([`crate::accel::flat::Flat::transmission_to_light`]); the same result.
pub(crate) fn transmission_to_light(
    scene: &Prepared,
    (o, d): (DVec3, DVec3),
    tmin: f64,
    li: usize,
    scratch: &mut Scratch,
    cache: &mut u32,
) -> f64 {
    if scene.accel.is_some() {
        return transmission(scene, o, d, tmin, scratch, cache);
    }
    let inv_d = d.recip();
    let tmax = 1.0;
    let Some((mut light, mut blocker)) = feeler_start(scene, (o, d, inv_d), tmin, scratch, *cache)
    else {
        return 0.0;
    };
    if blocker.is_none() {
        let flat = &scene.flat;
        blocker =
            match flat.transmission_to_light(scene, (o, d, inv_d), tmin, li, &mut light, scratch) {
                Some(b) => b,
                None => flat.transmission(scene, o, d, inv_d, tmin, tmax, &mut light, scratch),
            };
    }
    if let Some(b) = blocker {
        *cache = b;
        return 0.0;
    }
    *cache = u32::MAX;
    light
}

/// How much light gets through from `o` to `o + d` (`t` in `(tmin, 1)`): 0 at the first
/// opaque blocker; each transparent object multiplies by its `transparency`, once per object,
/// with the material of its first surface along the feeler (docs/language.md §5).
///
/// `cache` remembers the last opaque blocker of this light on this thread (POV-Ray's shadow
/// cache): neighbouring feelers are usually blocked by the same object, so it is tried first.
pub(crate) fn transmission(
    scene: &Prepared,
    o: DVec3,
    d: DVec3,
    tmin: f64,
    scratch: &mut Scratch,
    cache: &mut u32,
) -> f64 {
    let inv_d = d.recip();
    let tmax = 1.0;
    let Some((mut light, mut blocker)) = feeler_start(scene, (o, d, inv_d), tmin, scratch, *cache)
    else {
        return 0.0;
    };
    match &scene.accel {
        _ if blocker.is_some() => {}
        Some(acc) => {
            if let Some((ray, _, _)) = acc.ray32(o, d, inv_d, tmin, tmax) {
                // obvhs's `ray_traverse_miss` with a reused state (see `TraversalSlot`),
                // stopping at the first opaque blocker.
                let mut state = scratch.traversal.take(ray.direction);
                let mut node;
                'feeler: {
                    obvhs::traverse!(
                        acc.bvh,
                        node,
                        *state,
                        node.intersect_ray(&ray, state.oct_inv4),
                        {
                            if let Some(hp) = acc.hot.get(state.primitive_id as usize) {
                                light *= hp.pass(scene, o, d, inv_d, tmin, tmax, scratch);
                                if !(light > 0.0) {
                                    blocker = Some(hp.obj);
                                    break 'feeler;
                                }
                            }
                        }
                    );
                }
                scratch.traversal.put(state);
            }
        }
        None => {
            blocker = scene
                .flat
                .transmission(scene, o, d, inv_d, tmin, tmax, &mut light, scratch);
        }
    }
    if let Some(b) = blocker {
        *cache = b;
        return 0.0;
    }
    *cache = u32::MAX;
    light
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::{SceneBuilder, translate};

    /// A row of spheres along x, enough of them for the BVH path.
    fn row() -> Prepared {
        let mut b = SceneBuilder::new();
        for i in 0..24 {
            b.identity().apply(translate(3.0 * i as f64, 0.0, 0.0));
            b.shape(sdlc_ir::Shape::Sphere);
        }
        let mut diags = Vec::new();
        let scene = b.build();
        let camera = crate::scene::prepare::CameraSpec::of(&scene);
        let scene = sdlc_ir::Validated::new(&scene).expect("a valid scene");
        let p = crate::scene::prepare::prepare(&scene, &camera, &mut diags);
        assert!(p.accel.is_some(), "the test needs the BVH path");
        p
    }

    #[test]
    fn ray_f32_matches_obvhs_ray_new() {
        let e = f32::EPSILON;
        for d in [
            Vec3A::new(1.0, 0.0, 0.0),
            Vec3A::new(-0.3, e, -e),
            Vec3A::new(e * 1.5, -e * 1.5, 0.5),
            Vec3A::new(1e-30, -1e-30, 2.0),
            Vec3A::new(-1.0, -2.0, 3.0),
        ] {
            let a = ray_f32(Vec3A::ONE, d, 7.0);
            let b = Ray::new(Vec3A::ONE, d, 0.0, 7.0);
            assert_eq!(
                a.inv_direction.to_array(),
                b.inv_direction.to_array(),
                "{d}"
            );
            assert_eq!((a.tmin, a.tmax), (b.tmin, b.tmax));
        }
    }

    #[test]
    fn negative_zero_direction_components_still_hit() {
        let p = row();
        let mut scratch = Scratch::default();
        for d in [
            DVec3::new(1.0, -0.0, -0.0),
            DVec3::new(1.0, 0.0, -0.0),
            DVec3::new(1.0, -0.0, 0.0),
        ] {
            let hit = closest(
                &p,
                DVec3::new(-5.0, 0.0, 0.0),
                d,
                0.0,
                f64::INFINITY,
                &mut scratch,
            );
            let (h, obj) = hit.expect("the ray runs along the row of spheres");
            assert_eq!(obj, 0);
            assert!((h.t - 4.0).abs() < 1e-12, "t = {}", h.t);
        }
    }

    #[test]
    fn hits_just_past_the_origin_are_not_culled() {
        let p = row();
        let mut scratch = Scratch::default();
        // From inside sphere 0, 1e-6 before its far side at x = 1: the ray leaves that
        // sphere's BVH node almost at once, which obvhs would cull.
        let o = DVec3::new(1.0 - 1e-6, 0.0, 0.0);
        let hit = closest(&p, o, DVec3::X, 0.0, f64::INFINITY, &mut scratch);
        let (h, obj) = hit.expect("the far side of sphere 0 is right ahead");
        assert_eq!(obj, 0);
        assert!((h.t - 1e-6).abs() < 1e-12, "t = {}", h.t);
    }
}
