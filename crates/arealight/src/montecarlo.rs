//! Monte Carlo direct lighting: the sampling baseline.
//!
//! D and S are estimated from N directions per shading point, sampled
//! uniformly in solid angle over the light (Arvo 1995, "Stratified
//! sampling of spherical triangles"):
//!
//! ```text
//! D ≈ (1/N) Σ_k f_D(u_k) / p(u_k),   S ≈ (1/N) Σ_k f_S(u_k) / p(u_k)
//! ```
//!
//! with the integrands of [`Integrand`] (the paper's model, zero below the
//! horizon) and p the density per steradian.
//!
//! # The sampling map
//!
//! The light is triangulated and its triangles projected from P. The unit
//! square is laid out along `u₀` as one interval per triangle, of length
//! `p_t = Ω_t / Ω` (its share of the solid angle); within it `u₀` is
//! rescaled to [0, 1) and, with `u₁`, fed to Arvo's map of that triangle.
//! The whole map sends equal areas of the square to equal solid angles of
//! the light, so samples go to triangles in proportion to solid angle and
//! stratifying the square stratifies the light: the N samples are jittered
//! in a grid of ⌊√N⌋ rows (along `u₀`) of ⌊N/r⌋ or ⌈N/r⌉ cells, rows
//! sized so that every cell has area 1/N. Every sample then has density
//! `1/Ω` and the estimator is unbiased for any N ≥ 1.
//!
//! Triangles below [`MIN_SPHERICAL_SAMPLING_SOLID_ANGLE`] are sampled by
//! area instead (their density `p_t p_A r² / cos ψ`, still exact).
//!
//! # Determinism
//!
//! The random numbers of a shading point come from a PCG generator
//! (`rand_pcg::Pcg64Mcg`, reproducible across platforms) seeded by a hash
//! of the method's seed and the bits of P's coordinates
//! ([`point_seed`]): results do not depend on the order or the thread in
//! which points are shaded.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use smallvec::SmallVec;

use crate::frame::ShadingPoint;
use crate::geometry::spherical_triangle_solid_angle;
use crate::integrand::Integrand;
use crate::region::Region;
use crate::sampling::{
    sample_spherical_triangle, sample_triangle_area, solid_angle_pdf_from_area, SphericalTriangle,
    MIN_SPHERICAL_SAMPLING_SOLID_ANGLE,
};
use crate::shading::Shading;
use crate::triangulate::{Triangle, INLINE_TRIANGLES};

/// How one triangle of the light is sampled.
#[derive(Debug, Clone, Copy)]
enum Sampler {
    /// Uniformly in solid angle (Arvo 1995).
    SolidAngle(SphericalTriangle),
    /// Uniformly in area, for triangles too small for Arvo's map.
    Area(Triangle),
}

/// One triangle of the light as seen from P.
#[derive(Debug, Clone, Copy)]
struct Part {
    sampler: Sampler,
    /// Its solid angle Ω_t.
    solid_angle: f64,
    /// Upper end of its interval of `u₀`: `Σ_{t' ≤ t} Ω_t' / Ω`.
    end: f64,
}

/// The light seen from P, ready to be sampled.
#[derive(Debug, Clone)]
struct LightSampler {
    parts: SmallVec<[Part; INLINE_TRIANGLES]>,
    /// The light's front normal, for the area-to-solid-angle conversion.
    normal: DVec3,
    origin: DVec3,
}

/// A sampled direction with its density per steradian.
#[derive(Debug, Clone, Copy)]
struct Sample {
    direction: DVec3,
    pdf: f64,
}

impl LightSampler {
    /// The light's triangles seen from `origin` (in front of the light).
    fn new(light: &Region, origin: DVec3) -> Self {
        let mut parts: SmallVec<[Part; INLINE_TRIANGLES]> = SmallVec::new();
        let mut total = 0.0;
        for &t in light.triangles() {
            let Some(part) = Part::new(&t, origin) else {
                continue;
            };
            total += part.solid_angle;
            parts.push(Part { end: total, ..part });
        }
        for part in &mut parts {
            part.end /= total;
        }
        if let Some(last) = parts.last_mut() {
            last.end = 1.0;
        }
        Self {
            parts,
            normal: light.normal(),
            origin,
        }
    }

    /// The direction for `u` in the unit square, with its density.
    fn sample(&self, u: [f64; 2]) -> Sample {
        // The triangle whose interval of u₀ holds u[0], and u₀ rescaled.
        let index = self
            .parts
            .iter()
            .position(|p| u[0] < p.end)
            .unwrap_or(self.parts.len() - 1);
        let part = &self.parts[index];
        let start = if index == 0 {
            0.0
        } else {
            self.parts[index - 1].end
        };
        let share = part.end - start;
        let local = [((u[0] - start) / share).clamp(0.0, 1.0), u[1]];
        match part.sampler {
            Sampler::SolidAngle(tri) => Sample {
                direction: sample_spherical_triangle(&tri, local).direction,
                // p_t / Ω_t, with p_t the length of the triangle's
                // interval of u₀ (= Ω_t / Ω up to rounding).
                pdf: share / part.solid_angle,
            },
            Sampler::Area(tri) => {
                let s = sample_triangle_area(&tri, local);
                let d = s.point - self.origin;
                Sample {
                    direction: d.normalize(),
                    pdf: share
                        * solid_angle_pdf_from_area(s.pdf, self.origin, s.point, self.normal),
                }
            }
        }
    }
}

impl Part {
    /// The triangle seen from `origin`, or `None` when it subtends nothing.
    fn new(t: &Triangle, origin: DVec3) -> Option<Self> {
        let unit = |v: DVec3| (v - origin).try_normalize();
        let (a, b, c) = (unit(t.a)?, unit(t.b)?, unit(t.c)?);
        let solid_angle = spherical_triangle_solid_angle(a, b, c).abs();
        if solid_angle.is_nan() || solid_angle <= 0.0 {
            return None;
        }
        let sampler = if solid_angle < MIN_SPHERICAL_SAMPLING_SOLID_ANGLE {
            Sampler::Area(*t)
        } else {
            Sampler::SolidAngle(SphericalTriangle::new(a, b, c)?)
        };
        Some(Self {
            sampler,
            solid_angle,
            end: 0.0,
        })
    }
}

/// The generator's seed for a shading point: a hash of the method's
/// `seed` and the bits of the coordinates of `position` (−0 counted as +0),
/// by the SplitMix64 finaliser (Steele, Lea & Flood 2014), a bijection of
/// 64-bit words, applied after mixing in each word.
pub fn point_seed(seed: u64, position: DVec3) -> u64 {
    let mut h = splitmix64(seed);
    for c in position.to_array() {
        h = splitmix64(h ^ (c + 0.0).to_bits());
    }
    h
}

/// SplitMix64's increment and finaliser (Steele, Lea & Flood 2014): a
/// bijection of u64 that spreads every input bit over the output.
pub(crate) fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// D and S at `point` from `samples` stratified directions toward `light`
/// (Arvo 1995), seeded by `seed` and P. Zero when P is not in front.
pub fn shade(
    light: &Region,
    point: &ShadingPoint,
    exponent: f64,
    samples: u32,
    seed: u64,
) -> Shading {
    shade_with_visibility(light, point, exponent, samples, seed, |_| true).unshadowed
}

/// The two estimates of [`shade_with_visibility`], from the same samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SampledShading {
    /// `(1/N) Σ f(u_k) / p(u_k)`: D and S as if nothing occluded.
    pub unshadowed: Shading,
    /// `(1/N) Σ f(u_k) V(u_k) / p(u_k)`: D and S with the visibility V.
    pub shadowed: Shading,
}

impl SampledShading {
    /// The ratio estimator (Heitz, Hill & McGuire 2018): `exact`, the
    /// analytic unshadowed D and S, times the sampled fraction of each that
    /// the shadow rays see (`shadowed / unshadowed`, 0 where nothing was
    /// sampled).
    pub fn ratio_estimate(&self, exact: Shading) -> Shading {
        let ratio = |shadowed: f64, all: f64| if all > 0.0 { shadowed / all } else { 0.0 };
        Shading {
            diffuse: exact.diffuse * ratio(self.shadowed.diffuse, self.unshadowed.diffuse),
            specular: exact.specular * ratio(self.shadowed.specular, self.unshadowed.specular),
        }
    }
}

/// The Monte Carlo estimator of `mc:N` (stratified solid-angle samples,
/// Arvo 1995) with a visibility test per sample: `visible`
/// gets each sampled unit direction from P toward the light and says
/// whether a shadow ray reaches the light. It is called only where the
/// integrand is non-zero. The shadowed estimate is the usual shadow-ray
/// baseline; the ratio `shadowed / unshadowed` of each factor is the
/// shadow term of the ratio estimator (Heitz, Hill & McGuire 2018).
pub fn shade_with_visibility(
    light: &Region,
    point: &ShadingPoint,
    exponent: f64,
    samples: u32,
    seed: u64,
    mut visible: impl FnMut(DVec3) -> bool,
) -> SampledShading {
    let p = point.position();
    if samples == 0 || light.signed_distance(p) <= 0.0 {
        return SampledShading::default();
    }
    let sampler = LightSampler::new(light, p);
    if sampler.parts.is_empty() {
        return SampledShading::default();
    }
    let integrand = Integrand::new(point, exponent);
    let mut rng = Pcg64Mcg::seed_from_u64(point_seed(seed, p));
    let mut sum = SampledShading::default();
    let n = samples as usize;
    let rows = ((n as f64).sqrt().floor() as usize).max(1);
    for row in 0..rows {
        // Row `row` spans u₀ ∈ [first, first + cells)/N with `cells` cells.
        let first = (row * n + rows / 2) / rows;
        let cells = ((row + 1) * n + rows / 2) / rows - first;
        for cell in 0..cells {
            let u0 = (first as f64 + cells as f64 * rng.gen::<f64>()) / n as f64;
            let u1 = (cell as f64 + rng.gen::<f64>()) / cells as f64;
            let s = sampler.sample([u0, u1]);
            let f = integrand.at(s.direction);
            if f.diffuse == 0.0 && f.specular == 0.0 {
                continue;
            }
            let (d, sp) = (f.diffuse / s.pdf, f.specular / s.pdf);
            sum.unshadowed.diffuse += d;
            sum.unshadowed.specular += sp;
            if visible(s.direction) {
                sum.shadowed.diffuse += d;
                sum.shadowed.specular += sp;
            }
        }
    }
    let k = 1.0 / n as f64;
    let scale = |s: Shading| Shading {
        diffuse: s.diffuse * k,
        specular: s.specular * k,
    };
    SampledShading {
        unshadowed: scale(sum.unshadowed),
        shadowed: scale(sum.shadowed),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_partition_the_samples() {
        // The integer cumulative rounding above covers 0..N exactly.
        for n in [1usize, 2, 3, 5, 10, 17, 64, 100, 1000] {
            let rows = ((n as f64).sqrt().floor() as usize).max(1);
            let mut next = 0;
            for row in 0..rows {
                let first = (row * n + rows / 2) / rows;
                let cells = ((row + 1) * n + rows / 2) / rows - first;
                assert_eq!(first, next);
                assert!(cells >= 1);
                next += cells;
            }
            assert_eq!(next, n);
        }
    }

    #[test]
    fn point_seed_depends_on_every_coordinate_and_the_seed() {
        let p = DVec3::new(0.25, -1.0, 3.0);
        let base = point_seed(7, p);
        assert_ne!(base, point_seed(8, p));
        // One ulp in any coordinate changes the seed.
        let bump = |x: f64| f64::from_bits(x.to_bits() + 1);
        for axis in 0..3 {
            let mut q = p.to_array();
            q[axis] = bump(q[axis]);
            assert_ne!(base, point_seed(7, DVec3::from_array(q)));
        }
        assert_eq!(
            point_seed(7, DVec3::new(0.0, 1.0, 2.0)),
            point_seed(7, DVec3::new(-0.0, 1.0, 2.0))
        );
    }
}
