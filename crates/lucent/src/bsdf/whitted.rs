//! The Whitted material's keys read as a BSDF, so that every classic scene renders in path mode:
//! a mix of a Lambert lobe (albedo `diffuse`), a white glossy GGX lobe (weight `glossy`,
//! roughness `glossy_alpha`, no Fresnel), a delta mirror (tint `mirror`) and smooth refraction
//! (weight `transmission`, tint `transmission_color`, relative index `eta`). With `fresnel` the
//! transmitted share splits by the exact dielectric reflectance F into a white mirror reflection
//! (F) and refraction (1 - F); without it all of it refracts, except under total internal
//! reflection, where it all reflects (as the Whitted integrator does). If the lobe weights
//! (each colour's largest channel) sum above 1 they are all scaled to sum to 1, so the surface
//! never returns more light than reaches it. Refraction carries the radiance scaling 1 / η².
//! A lobe is sampled with probability proportional to its weight.
//!
//! From the material ([`from_whitted`]): diffuse = colour · diffuse; glossy = specular, with
//! α = √(2 / (shininess + 2)) (the Blinn-Phong exponent's Beckmann-equivalent roughness, Walter
//! et al. 2007, used for GGX as well) clamped to [0.02, 1]; mirror = the reflection weight times
//! its tint; transmission = transmission, transmission_color = colour, η = ior, fresnel = any
//! Fresnel mode but none (Schlick too reads as exact here). Ambient and emission are not BSDF
//! terms. A surface that transmits is two-sided by nature (seen from inside, z flipped and η
//! inverted); one that does not reflects on its front only (the integrator turns two-sided
//! surfaces toward the viewer).

use super::fresnel::{self, reflect, reflect_z, refract};
use super::microfacet::Ggx;
use super::BsdfSample;
use crate::light::cosine_direction;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WhittedMix {
    /// Lambert albedo: colour x diffuse.
    pub diffuse: Vec3,
    /// Weight of the glossy lobe the Phong highlight becomes, and its GGX roughness.
    pub glossy: f32,
    pub glossy_alpha: f32,
    /// Mirror reflection, tinted.
    pub mirror: Vec3,
    /// Share of light refracted, tinted by `transmission_color`, with the relative index `eta`.
    pub transmission: f32,
    pub transmission_color: Vec3,
    pub eta: f32,
    /// Split the transmitted share by the exact Fresnel reflectance (the material's `fresnel`).
    pub fresnel: bool,
}

/// The Whitted material's values at a hit that [`from_whitted`] reads (`SurfaceValues` and the
/// `Material` constants, gathered by the caller so that this folder does not import the
/// material's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WhittedKeys {
    pub color: Vec3,
    pub diffuse: f32,
    pub specular: f32,
    pub shininess: f32,
    /// The reflection weight times its tint.
    pub reflection: Vec3,
    pub transmission: f32,
    pub ior: f32,
    /// The material's Fresnel mode is not `None`.
    pub fresnel: bool,
}

/// The mix a Whitted material's values at a hit read as (the mapping in the file's header).
pub fn from_whitted(keys: &WhittedKeys) -> WhittedMix {
    let shininess = keys.shininess.max(0.0);
    WhittedMix {
        diffuse: (keys.color * keys.diffuse).max(Vec3::ZERO),
        glossy: keys.specular.max(0.0),
        glossy_alpha: (2.0 / (shininess + 2.0)).sqrt().clamp(0.02, 1.0),
        mirror: keys.reflection.max(Vec3::ZERO),
        transmission: keys.transmission.max(0.0),
        transmission_color: keys.color.max(Vec3::ZERO),
        eta: if keys.ior > 0.0 { keys.ior } else { 1.0 },
        fresnel: keys.fresnel,
    }
}

/// The lobes' weights after the energy scaling, and their selection probabilities.
struct Lobes {
    diffuse: Vec3,
    glossy: f32,
    mirror: Vec3,
    transmission: f32,
    /// Probabilities of diffuse, glossy, mirror and transmission, summing to 1.
    p: [f32; 4],
}

impl WhittedMix {
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let Some((wo, wi, _)) = self.oriented(wo, wi) else {
            return Vec3::ZERO;
        };
        let Some(lobes) = self.lobes() else {
            return Vec3::ZERO;
        };
        if wi.z <= 0.0 {
            return Vec3::ZERO;
        }
        let mut value = lobes.diffuse * (FRAC_1_PI * wi.z);
        if lobes.glossy > 0.0 {
            let ggx = self.ggx();
            let h = (wo + wi).normalize();
            value += Vec3::splat(lobes.glossy * ggx.d(h) * ggx.g(wo, wi, h) / (4.0 * wo.z));
        }
        value
    }

    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let Some((wo, wi, _)) = self.oriented(wo, wi) else {
            return 0.0;
        };
        let Some(lobes) = self.lobes() else {
            return 0.0;
        };
        if wi.z <= 0.0 {
            return 0.0;
        }
        let mut pdf = lobes.p[0] * FRAC_1_PI * wi.z;
        if lobes.p[1] > 0.0 {
            let ggx = self.ggx();
            let h = (wo + wi).normalize();
            pdf += lobes.p[1] * ggx.d(h) * ggx.g1(wo, h) / (4.0 * wo.z);
        }
        pdf
    }

    #[inline]
    pub fn sample(&self, wo_world: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        let (wo, _, eta) = self.oriented(wo_world, Vec3::Z)?;
        let flip = if wo_world.z < 0.0 { -1.0 } else { 1.0 };
        let unflip = |w: Vec3| Vec3::new(w.x, w.y, w.z * flip);
        let lobes = self.lobes()?;
        let [pd, pg, pm, pt] = lobes.p;
        let delta = |wi: Vec3, weight: Vec3, pdf: f32| {
            Some(BsdfSample {
                wi: unflip(wi),
                weight,
                pdf,
                delta: true,
            })
        };
        if pm + pt > 0.0 && u_lobe >= pd + pg {
            if pt <= 0.0 || (pm > 0.0 && u_lobe < pd + pg + pm) {
                return delta(reflect_z(wo), lobes.mirror / pm, pm);
            }
            // Reuse what is left of u_lobe for the Fresnel split.
            let u_split = ((u_lobe - (pd + pg + pm)) / pt).clamp(0.0, 1.0);
            let fr = fresnel::dielectric(wo.z, eta);
            let tir = fr.r >= 1.0;
            let f = if self.fresnel || tir { fr.r } else { 0.0 };
            if u_split < f {
                return delta(reflect_z(wo), Vec3::splat(lobes.transmission / pt), pt * f);
            }
            let wi = refract(wo, Vec3::Z, fr.cos_t, fr.eta_ti);
            let weight =
                self.transmission_color * (lobes.transmission * fr.eta_ti * fr.eta_ti / pt);
            return delta(wi, weight, pt * (1.0 - f));
        }
        let wi = if u_lobe < pd || pg <= 0.0 {
            cosine_direction(Vec3::Z, u.x, u.y)
        } else {
            reflect(wo, self.ggx().sample_visible(wo, u))
        };
        if wi.z <= 0.0 {
            return None;
        }
        let wi = unflip(wi);
        let pdf = self.pdf(wo_world, wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: self.eval(wo_world, wi) / pdf,
            pdf,
            delta: false,
        })
    }

    pub fn is_delta(&self) -> bool {
        self.diffuse == Vec3::ZERO && self.glossy == 0.0
    }

    pub fn transmits(&self) -> bool {
        self.transmission > 0.0
    }

    #[inline]
    fn ggx(&self) -> Ggx {
        Ggx::new(self.glossy_alpha, self.glossy_alpha)
    }

    /// The directions in the frame whose z faces the viewer, and the index across the surface
    /// seen from there; None for a surface seen from behind that does not transmit.
    #[inline]
    fn oriented(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, Vec3, f32)> {
        if wo.z > 0.0 {
            Some((wo, wi, self.eta))
        } else if wo.z < 0.0 && self.transmits() {
            let flip = Vec3::new(1.0, 1.0, -1.0);
            Some((wo * flip, wi * flip, 1.0 / self.eta))
        } else {
            None
        }
    }

    #[inline]
    fn lobes(&self) -> Option<Lobes> {
        let weights = [
            self.diffuse.max_element(),
            self.glossy,
            self.mirror.max_element(),
            self.transmission,
        ];
        let total: f32 = weights.iter().sum();
        if total <= 0.0 {
            return None;
        }
        let scale = if total > 1.0 { 1.0 / total } else { 1.0 };
        Some(Lobes {
            diffuse: self.diffuse * scale,
            glossy: self.glossy * scale,
            mirror: self.mirror * scale,
            transmission: self.transmission * scale,
            p: weights.map(|w| w / total),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{albedo, check_reciprocity, check_weights, sphere_dir};
    use super::super::{chi_square, Bsdf};
    use super::*;

    fn mix(diffuse: f32, glossy: f32, mirror: f32, transmission: f32, fresnel: bool) -> WhittedMix {
        WhittedMix {
            diffuse: Vec3::splat(diffuse),
            glossy,
            glossy_alpha: 0.3,
            mirror: Vec3::splat(mirror),
            transmission,
            transmission_color: Vec3::ONE,
            eta: 1.5,
            fresnel,
        }
    }

    #[test]
    fn from_whitted_maps_the_keys() {
        let keys = WhittedKeys {
            color: Vec3::new(1.0, 0.5, 0.25),
            diffuse: 0.8,
            specular: 0.3,
            shininess: 98.0,
            reflection: Vec3::new(0.2, 0.1, 0.0),
            transmission: 0.4,
            ior: 1.33,
            fresnel: true,
        };
        let m = from_whitted(&keys);
        assert_eq!(m.diffuse, Vec3::new(0.8, 0.4, 0.2));
        assert_eq!(
            (m.glossy, m.transmission, m.eta, m.fresnel),
            (0.3, 0.4, 1.33, true)
        );
        // √(2 / 100)
        assert!((m.glossy_alpha - 0.141421).abs() < 1e-5);
        assert_eq!(m.mirror, keys.reflection);
        assert_eq!(m.transmission_color, keys.color);
        // Very sharp or very dull highlights stay in range.
        let sharp = from_whitted(&WhittedKeys {
            shininess: 1e6,
            ..keys
        });
        let dull = from_whitted(&WhittedKeys {
            shininess: 0.0,
            ..keys
        });
        assert_eq!((sharp.glossy_alpha, dull.glossy_alpha), (0.02, 1.0));
    }

    #[test]
    fn diffuse_and_glossy_are_reciprocal_and_weights_are_eval_over_pdf() {
        let b = Bsdf::Whitted(mix(0.5, 0.3, 0.1, 0.1, true));
        check_reciprocity(&b);
        for theta in [0.0f32, 0.8, 1.4] {
            check_weights(&b, sphere_dir(theta, 0.5));
            check_weights(&b, -sphere_dir(theta, 0.5));
        }
    }

    #[test]
    fn energy_never_exceeds_one_and_a_white_lambert_keeps_it_all() {
        for (d, g, m, t) in [
            (1.0f32, 0.0f32, 0.0f32, 0.0f32),
            (0.9, 0.6, 0.6, 0.0),
            (0.5, 0.5, 0.0, 0.0),
            (0.2, 0.0, 0.4, 0.8),
        ] {
            for fresnel in [false, true] {
                let b = Bsdf::Whitted(mix(d, g, m, t, fresnel));
                for theta in [0.1f32, 0.7, 1.3] {
                    let wo = sphere_dir(theta, 1.0);
                    let mut a = albedo(&b, wo, 40_000, 8).x;
                    if t > 0.0 {
                        // Undo the radiance scaling of refraction into glass (η = 1.5).
                        let total = d + g + m + t;
                        let t_share = t / total.max(1.0);
                        a += t_share
                            * (1.0 - fresnel::dielectric(wo.z, 1.5).r * fresnel as u32 as f32)
                            * (1.0 - 1.0 / 2.25);
                    }
                    assert!(a <= 1.0 + 0.01, "{d} {g} {m} {t} {theta}: {a}");
                    if g == 0.0 && d + m + t >= 1.0 {
                        assert!((a - 1.0).abs() < 0.01, "{d} {m} {t} {theta}: {a}");
                    }
                }
            }
        }
    }

    #[test]
    fn fresnel_splits_the_transmitted_share() {
        let b = mix(0.0, 0.0, 0.0, 1.0, true);
        assert!(b.is_delta() && b.transmits());
        // 4% at normal incidence reflects, white; the rest refracts, scaled by 1 / η².
        let r = b.sample(Vec3::Z, 0.02, Vec2::ZERO).expect("reflection");
        assert!(
            r.wi == Vec3::Z
                && (r.pdf - 0.04).abs() < 1e-6
                && (r.weight - Vec3::ONE).abs().max_element() < 1e-5
        );
        let t = b.sample(Vec3::Z, 0.5, Vec2::ZERO).expect("refraction");
        assert!(
            (t.wi + Vec3::Z).length() < 1e-6
                && (t.weight - Vec3::splat(1.0 / 2.25)).abs().max_element() < 1e-5
        );
        // Without Fresnel all of it refracts.
        let plain = mix(0.0, 0.0, 0.0, 1.0, false);
        assert!(
            plain
                .sample(Vec3::Z, 0.01, Vec2::ZERO)
                .expect("refraction")
                .wi
                .z
                < 0.0
        );
        // Inside beyond the critical angle all of it reflects either way.
        let wo = -sphere_dir(0.9, 0.0);
        let s = plain.sample(wo, 0.5, Vec2::ZERO).expect("TIR");
        assert!(s.wi.z < 0.0 && (s.wi - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-6);
        // An opaque mix is black from behind.
        let opaque = mix(0.5, 0.5, 0.0, 0.0, false);
        assert!(opaque.sample(-Vec3::Z, 0.5, Vec2::splat(0.5)).is_none());
        assert_eq!(opaque.eval(-Vec3::Z, -Vec3::Z), Vec3::ZERO);
    }

    #[test]
    fn glossy_and_diffuse_sampling_fits_the_pdf() {
        for (n, (theta, alpha)) in [(0.3f32, 0.3f32), (1.2, 0.1), (0.8, 0.7)]
            .into_iter()
            .enumerate()
        {
            let mut m = mix(0.4, 0.4, 0.2, 0.0, false);
            m.glossy_alpha = alpha;
            let wo = sphere_dir(theta, 4.0);
            chi_square::check(
                &Bsdf::Whitted(m),
                wo,
                200_000,
                300 + n as u64,
                "whitted mix",
            );
        }
    }
}
