//! glTF 2.0's metallic-roughness material (the glTF specification's Appendix B, as its
//! reference renderers implement it): a Lambertian base under a GGX specular layer, blended
//! between a dielectric and a metal by `metallic`. With F(c) = F0 + (1 - F0)(1 - c)^5 (Schlick),
//! F0 = mix(f0, base colour, metallic), h = normalize(wo + wi) and c_diff = base colour
//! (1 - metallic), in f |cos θi| form:
//!
//!   specular      F(wo·h) D(h) G(wo, wi) / (4 cos θo)
//!   diffuse       (1 - F(wo·h)) c_diff (1 - transmission) cos θi / π
//!   transmission  (1 - F(wo·h')) c_diff transmission D(h') G(wo, wi') / (4 cos θo)
//!
//! where α = roughness² (glTF's convention) and f0 = ((ior - 1) / (ior + 1))², 0.04 at glTF's
//! default ior 1.5 (KHR_materials_ior). The transmission lobe is KHR_materials_transmission's
//! thin-walled BTDF (without KHR_materials_volume the surface has no thickness and bends no
//! ray): the specular lobe mirrored through the surface, wi' = wi with z negated. Alpha coverage
//! (glTF's MASK and BLEND modes) is `opacity`: light passes straight through with probability
//! 1 - opacity (a delta lobe) and every other lobe is scaled by opacity.
//!
//! A surface that transmits (transmission or opacity below 1) is the same seen from either
//! side, so a direction pair below the surface is mirrored above it; an opaque one is black
//! from below (the integrator turns double-sided surfaces toward the viewer).

use super::fresnel::reflect;
use super::microfacet::Ggx;
use super::BsdfSample;
use crate::light::cosine_direction;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetallicRoughness {
    /// Linear base colour (glTF baseColorFactor times the texture).
    pub base_color: Vec3,
    /// 0 a dielectric, 1 a metal; in between a blend.
    pub metallic: f32,
    /// GGX α, glTF's roughness squared; above 0.
    pub alpha: f32,
    /// KHR_materials_transmission's factor: the dielectric share that passes through.
    pub transmission: f32,
    /// The dielectric's reflectance at normal incidence, ((ior - 1) / (ior + 1))².
    pub f0: f32,
    /// Alpha coverage in [0, 1]: 1 opaque, 0 invisible.
    pub opacity: f32,
}

/// Rec. 709 luminance, for choosing lobes.
#[inline]
fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// A lobe never gets less than this probability where it may be non-zero, so sampling
/// covers it (Fresnel weights vanish at normal incidence for F0 = 0).
const MIN_SPECULAR_PROBABILITY: f32 = 0.05;

impl MetallicRoughness {
    /// The reflectance of the specular layer at normal incidence, per channel.
    #[inline]
    fn f0_color(&self) -> Vec3 {
        Vec3::splat(self.f0).lerp(self.base_color, self.metallic)
    }

    #[inline]
    fn fresnel(&self, cos: f32) -> Vec3 {
        let f0 = self.f0_color();
        let m = (1.0 - cos.clamp(0.0, 1.0)).powi(5);
        f0 + (Vec3::ONE - f0) * m
    }

    #[inline]
    fn c_diff(&self) -> Vec3 {
        self.base_color * (1.0 - self.metallic)
    }

    /// Light passes through somewhere: the surface is the same from both sides.
    #[inline]
    pub fn transmits(&self) -> bool {
        self.transmission > 0.0 || self.opacity < 1.0
    }

    /// Fully transparent: only the pass-through delta lobe is left.
    #[inline]
    pub fn is_delta(&self) -> bool {
        !(self.opacity > 0.0)
    }

    /// The pair mirrored above the surface where the surface is symmetric; None where it is
    /// black (an opaque surface seen from below).
    #[inline]
    fn upper(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, Vec3)> {
        if wo.z > 0.0 {
            Some((wo, wi))
        } else if wo.z < 0.0 && self.transmits() {
            Some((-wo, -wi))
        } else {
            None
        }
    }

    /// Probabilities of the specular, diffuse and transmission lobes (summing to 1) for `wo`
    /// above the surface.
    #[inline]
    fn lobe_probabilities(&self, wo: Vec3) -> (f32, f32, f32) {
        let fresnel = luminance(self.fresnel(wo.z));
        let base = luminance(self.c_diff()) * (1.0 - fresnel);
        let specular = fresnel.max(MIN_SPECULAR_PROBABILITY);
        let diffuse = base * (1.0 - self.transmission);
        let transmission = base * self.transmission;
        let total = specular + diffuse + transmission;
        (specular / total, diffuse / total, transmission / total)
    }

    #[inline]
    fn ggx(&self) -> Ggx {
        Ggx::new(self.alpha, self.alpha)
    }

    /// f |cos θi| with wo above the surface.
    #[inline]
    fn eval_upper(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let ggx = self.ggx();
        if wi.z > 0.0 {
            let h = (wo + wi).normalize();
            let f = self.fresnel(wo.dot(h));
            let specular = f * (ggx.d(h) * ggx.g(wo, wi, h) / (4.0 * wo.z));
            let diffuse =
                (Vec3::ONE - f) * self.c_diff() * ((1.0 - self.transmission) * wi.z * FRAC_1_PI);
            specular + diffuse
        } else if wi.z < 0.0 && self.transmission > 0.0 {
            let mirrored = Vec3::new(wi.x, wi.y, -wi.z);
            let h = (wo + mirrored).normalize();
            let f = self.fresnel(wo.dot(h));
            let lobe = ggx.d(h) * ggx.g(wo, mirrored, h) / (4.0 * wo.z);
            (Vec3::ONE - f) * self.c_diff() * (self.transmission * lobe)
        } else {
            Vec3::ZERO
        }
    }

    /// The sampling density with wo above the surface, before the opacity.
    #[inline]
    fn pdf_upper(&self, wo: Vec3, wi: Vec3) -> f32 {
        let (specular, diffuse, transmission) = self.lobe_probabilities(wo);
        let ggx = self.ggx();
        if wi.z > 0.0 {
            let h = (wo + wi).normalize();
            let reflected = ggx.d(h) * ggx.g1(wo, h) / (4.0 * wo.z);
            specular * reflected + diffuse * wi.z * FRAC_1_PI
        } else if wi.z < 0.0 && transmission > 0.0 {
            let mirrored = Vec3::new(wi.x, wi.y, -wi.z);
            let h = (wo + mirrored).normalize();
            transmission * ggx.d(h) * ggx.g1(wo, h) / (4.0 * wo.z)
        } else {
            0.0
        }
    }

    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self.upper(wo, wi) {
            Some((wo, wi)) if self.opacity > 0.0 => self.eval_upper(wo, wi) * self.opacity,
            _ => Vec3::ZERO,
        }
    }

    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self.upper(wo, wi) {
            Some((wo, wi)) if self.opacity > 0.0 => self.pdf_upper(wo, wi) * self.opacity,
            _ => 0.0,
        }
    }

    #[inline]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        let side = if wo.z > 0.0 {
            1.0
        } else if wo.z < 0.0 && self.transmits() {
            -1.0
        } else {
            return None;
        };
        let pass = 1.0 - self.opacity.clamp(0.0, 1.0);
        if u_lobe < pass {
            return Some(BsdfSample {
                wi: -wo,
                weight: Vec3::ONE,
                pdf: pass,
                delta: true,
            });
        }
        // The rest of u_lobe, stretched back to [0, 1), picks among the other lobes.
        let u_lobe = ((u_lobe - pass) / (1.0 - pass)).min(1.0 - f32::EPSILON);
        let wo_upper = wo * side;
        let (specular, diffuse, _) = self.lobe_probabilities(wo_upper);
        let wi_upper = if u_lobe < specular {
            let r = reflect(wo_upper, self.ggx().sample_visible(wo_upper, u));
            // A reflection below the surface is lost (the other side is the transmission's).
            if !(r.z > 0.0) {
                return None;
            }
            r
        } else if u_lobe < specular + diffuse {
            cosine_direction(Vec3::Z, u.x, u.y)
        } else {
            let r = reflect(wo_upper, self.ggx().sample_visible(wo_upper, u));
            if !(r.z > 0.0) {
                return None;
            }
            Vec3::new(r.x, r.y, -r.z)
        };
        let wi = wi_upper * side;
        let pdf = self.pdf(wo, wi);
        if !(pdf > 0.0) {
            return None;
        }
        let weight = self.eval(wo, wi) / pdf;
        weight.is_finite().then_some(BsdfSample {
            wi,
            weight,
            pdf,
            delta: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::chi_square;
    use super::super::test_support::{albedo, check_reciprocity, check_weights, sphere_dir};
    use super::super::{Bsdf, Conductor};
    use super::*;
    use crate::bsdf::conductor::ConductorFresnel;

    fn material(base: Vec3, metallic: f32, roughness: f32, transmission: f32) -> Bsdf {
        Bsdf::MetallicRoughness(MetallicRoughness {
            base_color: base,
            metallic,
            alpha: roughness * roughness,
            transmission,
            f0: 0.04,
            opacity: 1.0,
        })
    }

    /// A white furnace: a white dielectric base keeps about all the light (single-scattering
    /// GGX loses under 10% at these roughnesses, and the diffuse base takes what the coat does
    /// not reflect). Appendix B weights the diffuse by 1 - F(wo·h) per direction, not by the
    /// coat's hemispherical reflectance, so at grazing angles it returns up to about 10% more
    /// (F(wo·h) is small for most diffuse directions while the coat reflects F(cos θo)); near
    /// normal incidence it conserves energy.
    #[test]
    fn white_furnace_keeps_at_most_all_light_and_loses_little() {
        for roughness in [0.2, 0.5, 0.9] {
            for transmission in [0.0, 0.5, 1.0] {
                let b = material(Vec3::ONE, 0.0, roughness, transmission);
                for theta in [0.1f32, 0.7, 1.2] {
                    let wo = sphere_dir(theta, 0.4);
                    let a = albedo(&b, wo, 200_000, 7).x;
                    // The model's own gain at grazing angles (above), bounded; none near normal.
                    let most = if theta < 1.0 { 1.01 } else { 1.12 };
                    assert!(
                        a <= most,
                        "roughness {roughness} t {transmission} θ {theta}: {a}"
                    );
                    // Single-scattering GGX loses energy as it roughens (Kulla and Conty 2017:
                    // about half at α near 1), and the transmission is all GGX: the lower bound
                    // only catches a lost lobe; a_full_metal_matches.. checks the GGX part.
                    let least = if transmission > 0.0 && roughness > 0.6 {
                        0.35
                    } else {
                        0.8
                    };
                    assert!(
                        a >= least,
                        "roughness {roughness} t {transmission} θ {theta}: {a}"
                    );
                }
            }
        }
    }

    /// metallic = 1 is a Schlick conductor of reflectance base colour: the same albedo as
    /// lucent's rough conductor (a second implementation, sampled differently).
    #[test]
    fn a_full_metal_matches_the_rough_conductor() {
        let base = Vec3::new(0.9, 0.6, 0.2);
        for roughness in [0.3f32, 0.7] {
            let alpha = roughness * roughness;
            let mr = material(base, 1.0, roughness, 0.0);
            let conductor = Bsdf::Conductor(Conductor {
                fresnel: ConductorFresnel::Reflectance(base),
                tint: Vec3::ONE,
                alpha_u: alpha,
                alpha_v: alpha,
            });
            for theta in [0.2f32, 1.0] {
                let wo = sphere_dir(theta, 1.1);
                for k in 0..50 {
                    let wi = sphere_dir(1.4 * k as f32 / 50.0, 0.3 * k as f32);
                    let (a, b) = (mr.eval(wo, wi), conductor.eval(wo, wi));
                    assert!((a - b).abs().max_element() <= 1e-4 * b.max_element().max(1.0));
                }
                let (a, b) = (
                    albedo(&mr, wo, 100_000, 3),
                    albedo(&conductor, wo, 100_000, 4),
                );
                assert!((a - b).abs().max_element() < 0.01, "{a} vs {b}");
            }
        }
    }

    #[test]
    fn reciprocal_and_weights_are_eval_over_pdf() {
        for (metallic, roughness, transmission) in
            [(0.0, 0.5, 0.0), (0.4, 0.3, 0.6), (1.0, 0.8, 0.0)]
        {
            let b = material(Vec3::new(0.8, 0.5, 0.3), metallic, roughness, transmission);
            check_reciprocity(&b);
            for theta in [0.3f32, 1.2] {
                check_weights(&b, sphere_dir(theta, 0.2));
                if transmission > 0.0 {
                    check_weights(&b, -sphere_dir(theta, 0.2));
                }
            }
        }
    }

    #[test]
    fn sampling_fits_the_pdf() {
        let cases = [
            (Vec3::new(0.8, 0.5, 0.3), 0.0, 0.5, 0.0, 1.0),
            (Vec3::new(0.8, 0.5, 0.3), 0.5, 0.3, 0.7, 1.0),
            (Vec3::ONE, 0.0, 0.6, 0.3, 0.6),
        ];
        for (i, &(base, metallic, roughness, transmission, opacity)) in cases.iter().enumerate() {
            let b = Bsdf::MetallicRoughness(MetallicRoughness {
                base_color: base,
                metallic,
                alpha: roughness * roughness,
                transmission,
                f0: 0.04,
                opacity,
            });
            let wo = sphere_dir(0.8, 0.5);
            chi_square::check(&b, wo, 200_000, 40 + i as u64, "metallic-roughness");
        }
    }

    /// Alpha coverage: light passes straight through with the probability 1 - opacity, and
    /// everything else is the opaque material scaled by the opacity.
    #[test]
    fn opacity_passes_the_rest_straight_through() {
        let opaque = material(Vec3::splat(0.7), 0.0, 0.5, 0.0);
        let half = Bsdf::MetallicRoughness(MetallicRoughness {
            base_color: Vec3::splat(0.7),
            metallic: 0.0,
            alpha: 0.25,
            transmission: 0.0,
            f0: 0.04,
            opacity: 0.5,
        });
        let (wo, wi) = (sphere_dir(0.4, 0.0), sphere_dir(0.9, 2.0));
        assert!(
            (half.eval(wo, wi) - 0.5 * opaque.eval(wo, wi))
                .abs()
                .max_element()
                < 1e-6
        );
        let sample = half.sample(wo, 0.25, Vec2::new(0.3, 0.3)).unwrap();
        assert!(sample.delta && sample.wi == -wo && sample.weight == Vec3::ONE);
        assert_eq!(sample.pdf, 0.5);
        // Seen from below, a transmitting surface is the same as from above.
        assert_eq!(half.eval(-wo, -wi), half.eval(wo, wi));
        // An opaque one is black from below.
        assert_eq!(opaque.eval(-wo, -wi), Vec3::ZERO);
    }
}
