//! The Whitted integrator (docs/language.md §4.3–§4.4) and the debugging integrators.
//!
//! The ray tree is walked with an explicit stack, not recursion: every ray's colour enters the
//! pixel linearly, multiplied by its weight (the product of the `reflectivity` and
//! `transparency` factors along its path), so the pixel is Σ weight · local shading. The
//! cut-offs compare that same weight with `minReflectivity` / `minTransparency`.
//!
//! What a scene does not use is compiled out: [`radiance`] is generic over
//! `REFLECT`, `REFRACT`, `SHADOWS` and `TEXTURES`, chosen once per render from `scene.needs`.
//!
//! Self-intersection: a spawned ray starts at the hit point pushed off the surface along the
//! normal by a number of ulps of the point's own coordinates (Wächter & Binder, "A Fast and
//! Robust Method for Avoiding Self-Intersection", Ray Tracing Gems ch. 6, here with f64 bit
//! offsets), plus a term proportional to the magnitude of the arithmetic that produced the
//! point (the parent ray's origin and length); nothing is a fixed world-space epsilon, so
//! scenes behave the same at any scale.

use crate::accel::query::{closest, transmission_to_light};
use crate::geometry::intersect::{Hit, Scratch};
use crate::geometry::shapes::Analytic;
use crate::scene::prepare::{Material, PNode, PShape, Prepared, Prim};
use crate::texture::adapter::Tex;
use glam::DVec3;
use sdlc_ir as ir;

/// At most this many secondary rays per primary ray, so a scene of perfect mirrors with a
/// huge `maxRecursionDepth` still finishes.
pub(crate) const MAX_SECONDARY_RAYS: usize = 4096;
/// Nesting of refractive objects tracked along a ray.
const MEDIA: usize = 8;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Counts {
    pub primary: u64,
    pub shadow: u64,
    pub reflected: u64,
    pub refracted: u64,
}

impl Counts {
    pub fn add(&mut self, o: &Counts) {
        self.primary += o.primary;
        self.shadow += o.shadow;
        self.reflected += o.reflected;
        self.refracted += o.refracted;
    }
}

/// The objects a ray is inside and their speeds of light, innermost last.
#[derive(Clone, Copy, Debug)]
struct Media {
    len: usize,
    obj: [u32; MEDIA],
    speed: [f64; MEDIA],
}

impl Media {
    const AIR: Media = Media {
        len: 0,
        obj: [0; MEDIA],
        speed: [1.0; MEDIA],
    };

    fn current(&self) -> f64 {
        if self.len == 0 {
            1.0
        } else {
            self.speed[self.len - 1]
        }
    }

    fn enter(&mut self, obj: u32, speed: f64) {
        if self.len < MEDIA {
            self.obj[self.len] = obj;
            self.speed[self.len] = speed;
            self.len += 1;
        }
    }

    /// Leaves `obj`; returns the speed of light on the other side.
    fn leave(&mut self, obj: u32) -> f64 {
        if let Some(k) = self.obj[..self.len].iter().rposition(|&o| o == obj) {
            self.obj.copy_within(k + 1..self.len, k);
            self.speed.copy_within(k + 1..self.len, k);
            self.len -= 1;
        }
        self.current()
    }
}

/// A ray of the tree still to trace. Its media are an index into the ray tree's list of
/// [`Media`] (`TraceScratch::media`): most rays keep their parent's, so a job is a third of
/// the size it would be with its own copy, and the stack moves that much less.
#[derive(Clone, Copy, Debug)]
struct Job {
    o: DVec3,
    d: DVec3,
    tmin: f64,
    weight: f64,
    depth: u32,
    media: u32,
}

/// Per-thread buffers.
#[derive(Debug, Default)]
pub(crate) struct TraceScratch {
    pub hits: Scratch,
    jobs: Vec<Job>,
    /// The media states of the current ray tree (0: air), indexed by [`Job::media`].
    media: Vec<Media>,
    /// Last opaque blocker per light (`u32::MAX`: none).
    shadow_cache: Vec<u32>,
}

/// What the tracer reads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ctx<'a> {
    pub scene: &'a Prepared,
    pub ir: &'a ir::Scene,
    pub tex: Option<&'a Tex>,
    /// What primary rays that hit nothing show.
    pub backdrop: &'a crate::texture::Backdrop,
}

#[inline]
pub(crate) fn max_abs(v: DVec3) -> f64 {
    v.abs().max_element()
}

/// Pushes `p` off the surface along the unit normal `n` (see the module docs); `err` is the
/// magnitude of the arithmetic that produced `p`.
#[inline]
pub(crate) fn offset_origin(p: DVec3, n: DVec3, err: f64) -> DVec3 {
    // Wächter & Binder's integer offset, scaled for f64: 2^16 ulps of each coordinate.
    // Their absolute fallback near the origin is replaced by the `err` term, which scales
    // with the scene (an absolute 1e-12 would be a leap in a scene of size 1e-150).
    const INT_SCALE: f64 = (1u64 << 16) as f64;
    const ERR_SCALE: f64 = 1.0 / (1u64 << 44) as f64;
    let mut out = p;
    for k in 0..3 {
        let pk = p[k];
        let of = (INT_SCALE * n[k]) as i64;
        if pk == 0.0 || of == 0 {
            continue;
        }
        let bits = pk.to_bits() as i64;
        let moved = f64::from_bits(bits.wrapping_add(if pk < 0.0 { -of } else { of }) as u64);
        // Never across zero or into infinity: the err term below moves such points.
        if moved.is_finite() && (moved < 0.0) == (pk < 0.0) {
            out[k] = moved;
        }
    }
    out + n * (err * ERR_SCALE)
}

/// A relative lower bound for `t` on a ray spawned at `o` with direction `d`.
#[inline]
pub(crate) fn spawn_tmin(o: DVec3, d: DVec3) -> f64 {
    1e-13 * max_abs(o) / d.length().max(f64::MIN_POSITIVE)
}

/// The shading data of a hit.
pub(crate) struct Surface<'a> {
    prim: &'a Prim,
    mat: &'a Material,
    /// World hit point.
    pub(crate) p: DVec3,
    /// Outward unit world normal (after the CSG flip).
    pub(crate) n: DVec3,
    /// Outward unit world geometric normal (the face's own on smooth meshes, else `n`):
    /// spawned rays are offset along it, so they leave from the right side of the actual
    /// surface even where an interpolated normal leans away from it.
    pub(crate) ng: DVec3,
}

#[inline(always)]
pub(crate) fn surface<'a>(
    scene: &'a Prepared,
    hit: &Hit,
    o: DVec3,
    d: DVec3,
) -> Option<Surface<'a>> {
    let PNode::Prim(prim) = scene.nodes.get(hit.prim as usize)? else {
        return None;
    };
    let mat = scene.materials.get(prim.material as usize)?;
    let p = o + d * hit.t;
    let mut n = if hit.world {
        hit.n_obj.normalize_or_zero()
    } else {
        (prim.nmat * hit.n_obj).normalize_or_zero()
    };
    if hit.flip {
        n = -n;
    }
    if n == DVec3::ZERO || !n.is_finite() {
        n = -d.normalize_or_zero();
    }
    let ng = if hit.ng_obj == hit.n_obj {
        n
    } else {
        let g = if hit.world {
            hit.ng_obj
        } else {
            prim.nmat * hit.ng_obj
        }
        .normalize_or_zero();
        let g = if hit.flip { -g } else { g };
        if g == DVec3::ZERO || !g.is_finite() {
            n
        } else {
            g
        }
    };
    Some(Surface {
        prim: prim.as_ref(),
        mat,
        p,
        n,
        ng,
    })
}

/// The first hit's outward world normal and distance, for the debugging integrators.
pub(crate) fn first_hit(
    ctx: &Ctx,
    o: DVec3,
    d: DVec3,
    scratch: &mut TraceScratch,
) -> Option<(DVec3, f64)> {
    let (hit, _) = closest(ctx.scene, o, d, 0.0, f64::INFINITY, &mut scratch.hits)?;
    let s = surface(ctx.scene, &hit, o, d)?;
    Some((s.n, hit.t * d.length()))
}

/// The Fresnel index of a Cook–Torrance material whose `speedOfLight` is left at 1.
const DEFAULT_FRESNEL_INDEX: f64 = 1.5;

/// Cook–Torrance specular factor (Cook & Torrance 1982): F·D·G / (π (m·v)), with the
/// Beckmann distribution of slope `rough`, Torrance–Sparrow masking and the unpolarised
/// Fresnel term for relative index `eta` (= 1 / speedOfLight).
fn cook_torrance(m: DVec3, s: DVec3, v: DVec3, h: DVec3, rough: f64, eta: f64) -> f64 {
    let mh = m.dot(h);
    let mv = m.dot(v);
    let ms = m.dot(s);
    let vh = v.dot(h);
    if mh <= 0.0 || mv <= 1e-12 || vh <= 1e-12 {
        return 0.0;
    }
    let rough = rough.abs().max(1e-3);
    let cos2 = mh * mh;
    let tan2 = (1.0 - cos2) / cos2;
    let d = (-tan2 / (rough * rough)).exp() / (rough * rough * cos2 * cos2);
    let g = 1.0f64.min(2.0 * mh * mv / vh).min(2.0 * mh * ms / vh);
    let g2 = eta * eta + vh * vh - 1.0;
    let f = if g2 <= 0.0 {
        1.0
    } else {
        let g = g2.sqrt();
        let a = (g - vh) / (g + vh);
        let b = (vh * (g + vh) - 1.0) / (vh * (g - vh) + 1.0);
        0.5 * a * a * (1.0 + b * b)
    };
    let out = f * d * g / (std::f64::consts::PI * mv);
    if out.is_finite() { out.max(0.0) } else { 0.0 }
}

/// Local shading at a hit (docs/language.md §4.3): emissive + ambient + Σ unshadowed lights.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn local<const SHADOWS: bool, const TEXTURES: bool>(
    ctx: &Ctx,
    s: &Surface,
    hit: &Hit,
    m: DVec3,
    v: DVec3,
    origin: DVec3,
    (hits, shadow_cache): (&mut Scratch, &mut Vec<u32>),
    counts: &mut Counts,
) -> DVec3 {
    let scene = ctx.scene;
    let mat = s.mat;
    let (mut ambient, mut diffuse) = (mat.ambient, mat.diffuse);
    if TEXTURES
        && mat.texture != 0
        && let (Some(tex), Some(irm)) = (ctx.tex, ctx.ir.materials.get(mat.ir as usize))
    {
        {
            let mut p_obj = s.prim.inv.transform_point3(s.p);
            // The hit is on the surface by definition: put it there exactly, so a solid
            // texture whose cell boundary is the surface itself (a checkerboard on the plane
            // z = 0 or a cube face) does not flip from pixel to pixel with the rounding.
            if let PShape::Analytic(a) = &s.prim.shape {
                match a {
                    Analytic::Plane | Analytic::Square => p_obj.z = 0.0,
                    Analytic::Cube if !hit.world => {
                        for k in 0..3 {
                            if hit.n_obj[k] != 0.0 {
                                p_obj[k] = hit.n_obj[k].signum();
                            }
                        }
                    }
                    _ => {}
                }
            }
            let uv = if hit.has_uv {
                hit.uv
            } else {
                match &s.prim.shape {
                    // (The world-space sphere path leaves a world normal; a sphere's (u, v)
                    // needs only the point.)
                    PShape::Analytic(a) => a.uv(p_obj, if hit.world { p_obj } else { hit.n_obj }),
                    PShape::Mesh(_) => hit.uv,
                }
            };
            let t = tex.eval(irm, p_obj, uv);
            if t.is_finite() {
                ambient *= t;
                diffuse *= t;
            }
        }
    }
    let mut c = mat.emissive + scene.global_ambient * ambient;
    if scene.lights.is_empty() {
        return c;
    }
    if SHADOWS && shadow_cache.len() != scene.lights.len() {
        *shadow_cache = vec![u32::MAX; scene.lights.len()];
    }
    for (li, light) in scene.lights.iter().enumerate() {
        let to_light = light.position - s.p;
        let dist = to_light.length();
        if !(dist > 0.0) {
            continue;
        }
        let sdir = to_light * (1.0 / dist);
        let ms = m.dot(sdir);
        if ms <= 0.0 {
            continue;
        }
        let mut pass = 1.0;
        if SHADOWS {
            counts.shadow += 1;
            let d = light.position - origin;
            let mut cache = shadow_cache.get(li).copied().unwrap_or(u32::MAX);
            pass = transmission_to_light(
                scene,
                (origin, d),
                // `spawn_tmin` with |d| ≈ dist (the origin moved by a few ulps only).
                1e-13 * max_abs(origin) / dist,
                li,
                hits,
                &mut cache,
            );
            if let Some(c) = shadow_cache.get_mut(li) {
                *c = cache;
            }
            if pass <= 0.0 {
                continue;
            }
        }
        let term = if mat.fraction > 0.0 {
            let h = (sdir + v).normalize_or_zero();
            // The Fresnel index is 1 / speedOfLight. A material left at the default speed of
            // 1 has no index of its own, and an index of 1 would give F = 0: no highlight at
            // all. Such materials take the index of ordinary glass, 1.5 (docs/language.md).
            let eta = if mat.speed > 0.0 && mat.speed != 1.0 {
                1.0 / mat.speed
            } else {
                DEFAULT_FRESNEL_INDEX
            };
            let ct = cook_torrance(m, sdir, v, h, mat.roughness, eta);
            diffuse * ((1.0 - mat.fraction) * ms) + mat.specular * (mat.fraction * ct)
        } else {
            let spec = if mat.specular == DVec3::ZERO {
                0.0
            } else {
                let mh = m.dot((sdir + v).normalize_or_zero()).max(0.0);
                if mat.exponent_int {
                    powi(mh, mat.exponent as i32)
                } else {
                    mh.powf(mat.exponent)
                }
            };
            diffuse * ms + mat.specular * spec
        };
        c += light.color * term * pass;
    }
    c
}

/// `x.powi(n)` computed as compiler-rt's `__powidf2` computes it (the same products in the
/// same order, so the same bits), but inline: the library call was 0.8 % of a render.
#[inline]
fn powi(mut x: f64, n: i32) -> f64 {
    let mut b = n.unsigned_abs();
    let mut r = 1.0;
    loop {
        if b & 1 != 0 {
            r *= x;
        }
        b /= 2;
        if b == 0 {
            break;
        }
        x *= x;
    }
    if n < 0 { 1.0 / r } else { r }
}

/// The colour seen along the primary ray `o + t·d` (Whitted); `backdrop` is what it shows if
/// it hits nothing (secondary rays that hit nothing show the background colour).
#[inline(always)]
pub(crate) fn radiance<
    const REFLECT: bool,
    const REFRACT: bool,
    const SHADOWS: bool,
    const TEXTURES: bool,
>(
    ctx: &Ctx,
    o: DVec3,
    d: DVec3,
    backdrop: DVec3,
    scratch: &mut TraceScratch,
    counts: &mut Counts,
) -> DVec3 {
    let scene = ctx.scene;
    let mut color = DVec3::ZERO;
    // The scratch space by field, so the job stack is borrowed, not moved out and back.
    let TraceScratch {
        hits,
        jobs,
        media: media_list,
        shadow_cache,
    } = scratch;
    jobs.clear();
    if REFRACT {
        // Air stays at 0 from one primary ray to the next.
        media_list.truncate(1);
        if media_list.is_empty() {
            media_list.push(Media::AIR);
        }
    }
    jobs.push(Job {
        o,
        d,
        tmin: 0.0,
        weight: 1.0,
        depth: 0,
        media: 0,
    });
    let mut spawned = 0usize;
    while let Some(job) = jobs.pop() {
        let Some((hit, obj)) = closest(scene, job.o, job.d, job.tmin, f64::INFINITY, hits) else {
            let seen = if job.depth == 0 {
                backdrop
            } else {
                scene.background
            };
            color += seen * job.weight;
            continue;
        };
        let Some(s) = surface(scene, &hit, job.o, job.d) else {
            continue;
        };
        // Every ray direction is unit length: primary rays are normalised, and reflection and
        // Snell's construction keep the length.
        let dn = job.d;
        // m faces the incoming ray: surfaces are two-sided.
        let m = if s.n.dot(dn) > 0.0 { -s.n } else { s.n };
        let v = -dn;
        let err = max_abs(job.o) + hit.t * max_abs(job.d);
        // The origin of the feelers and of the reflected ray, on the side the ray came from
        // (of the geometric surface: see `Surface::ng`).
        let mg = if s.ng.dot(dn) > 0.0 { -s.ng } else { s.ng };
        let front = offset_origin(s.p, mg, err);
        color +=
            local::<SHADOWS, TEXTURES>(ctx, &s, &hit, m, v, front, (hits, shadow_cache), counts)
                * job.weight;

        if !(REFLECT || REFRACT) || job.depth >= scene.max_depth {
            continue;
        }
        let mat = s.mat;
        let cos1 = -dn.dot(m);
        if REFLECT {
            let w = job.weight * mat.reflectivity;
            if w > scene.min_reflectivity && spawned < MAX_SECONDARY_RAYS {
                let r = dn + m * (2.0 * cos1);
                let ro = front;
                spawned += 1;
                counts.reflected += 1;
                jobs.push(Job {
                    o: ro,
                    d: r,
                    tmin: spawn_tmin(ro, r),
                    weight: w,
                    depth: job.depth + 1,
                    media: job.media,
                });
            }
        }
        if REFRACT {
            let w = job.weight * mat.transparency;
            if w > scene.min_transparency && spawned < MAX_SECONDARY_RAYS {
                let mut media = media_list
                    .get(job.media as usize)
                    .copied()
                    .unwrap_or(Media::AIR);
                let (c1, c2) = if hit.thin {
                    (media.current(), media.current())
                } else if hit.entering {
                    (media.current(), mat.speed)
                } else {
                    (mat.speed, {
                        let mut after = media;
                        after.leave(obj)
                    })
                };
                let ratio = if c1 > 0.0 && c2 > 0.0 { c2 / c1 } else { 1.0 };
                let cos2sq = 1.0 - ratio * ratio * (1.0 - cos1 * cos1);
                spawned += 1;
                if cos2sq < 0.0 {
                    // Total internal reflection: the light stays on this side.
                    let r = dn + m * (2.0 * cos1);
                    let ro = front;
                    counts.reflected += 1;
                    jobs.push(Job {
                        o: ro,
                        d: r,
                        tmin: spawn_tmin(ro, r),
                        weight: w,
                        depth: job.depth + 1,
                        media: job.media,
                    });
                } else {
                    let t = dn * ratio + m * (ratio * cos1 - cos2sq.sqrt());
                    let ro = offset_origin(s.p, -mg, err);
                    let mut index = job.media;
                    if !hit.thin {
                        if hit.entering {
                            media.enter(obj, mat.speed);
                        } else {
                            media.leave(obj);
                        }
                        // At most one per spawned ray, so bounded by MAX_SECONDARY_RAYS.
                        index = media_list.len() as u32;
                        media_list.push(media);
                    }
                    counts.refracted += 1;
                    jobs.push(Job {
                        o: ro,
                        d: t,
                        tmin: spawn_tmin(ro, t),
                        weight: w,
                        depth: job.depth + 1,
                        media: index,
                    });
                }
            }
        }
    }
    color
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powi_has_the_bits_of_the_library_powi() {
        let mut rng = crate::testkit::Rng(11);
        for n in (-40..=40).chain([100, 127, 128, 1000, 4096, -4096]) {
            for _ in 0..200 {
                let x = rng.range(0.0, 1.0);
                assert_eq!(powi(x, n).to_bits(), x.powi(n).to_bits(), "{x}^{n}");
            }
            for x in [0.0, 1.0, f64::MIN_POSITIVE, 1.0 - f64::EPSILON] {
                assert_eq!(powi(x, n).to_bits(), x.powi(n).to_bits(), "{x}^{n}");
            }
        }
    }

    #[test]
    fn bytes_round_halves_up_like_f64_round() {
        let mut rng = crate::testkit::Rng(12);
        let exact = |c: f64| (255.0 * c.clamp(0.0, 1.0)).round() as u8;
        let halves = (0..=255).flat_map(|k| {
            let v = (k as f64 + 0.5) / 255.0;
            [v, v.next_up(), v.next_down()]
        });
        let edges = [
            -1.0,
            0.0,
            1.0,
            2.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-300,
        ];
        for c in (0..10_000)
            .map(|_| rng.range(-0.1, 1.1))
            .chain(halves)
            .chain(edges)
        {
            assert_eq!(crate::to_byte(c), exact(c), "{c}");
        }
        assert_eq!(crate::to_byte(f64::NAN), 0);
    }
}
