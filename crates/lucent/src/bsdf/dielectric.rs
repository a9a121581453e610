//! Glass and water: a boundary between two dielectrics, η the interior over the exterior index
//! (a direction with z < 0 is inside). Exact Fresnel chooses between reflection and refraction;
//! smooth (two delta lobes, Mitsuba 3's `dielectric`) or rough (GGX microfacets with separable
//! Smith masking, Walter et al. 2007 "Microfacet Models for Refraction through Rough Surfaces",
//! visible-normal sampling: Mitsuba 3's `roughdielectric`). Radiance transport: light refracted
//! from the side of index n_t toward the viewer's side n_v is scaled by (n_v / n_t)², so a
//! sample entering glass from outside carries 1 / η² (pbrt-v4's TransportMode::Radiance).
//!
//! Rough lobes, with h the facet normal (oriented to +z) and η' the far side's index over the
//! viewer's: reflection f |cos θi| = F D G / (4 |cos θo|), h = normalize(wo + wi); transmission
//! f |cos θi| = (1 - F) D G |wo·h| |wi·h| / (|cos θo| (wo·h + η' wi·h)²), h = normalize(wo + η' wi)
//! (the η'² of Walter's BTDF cancelled by the radiance scaling 1 / η'²).

use super::fresnel::{self, reflect, reflect_z, refract};
use super::microfacet::Ggx;
use super::BsdfSample;
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dielectric {
    /// Relative index of refraction: interior over exterior.
    pub eta: f32,
    pub alpha_u: f32,
    pub alpha_v: f32,
    /// Tints reflected light (Mitsuba's specular_reflectance), default white.
    pub reflectance: Vec3,
    /// Tints transmitted light (Mitsuba's specular_transmittance), default white.
    pub transmittance: Vec3,
}

/// What a rough boundary needs of a pair of directions: the facet normal joining them and the
/// Fresnel reflectance there; None when no facet joins them from the right sides.
struct Facet {
    m: Vec3,
    /// The far side's index over the viewer's (1 for a reflection).
    eta: f32,
    reflect: bool,
    f: f32,
}

impl Dielectric {
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let Some(facet) = self.facet(wo, wi) else {
            return Vec3::ZERO;
        };
        let ggx = self.ggx();
        let (m, eta) = (facet.m, facet.eta);
        let dg = ggx.d(m) * ggx.g(wo, wi, m);
        if facet.reflect {
            self.reflectance * (facet.f * dg / (4.0 * wo.z.abs()))
        } else {
            let (dot_o, dot_i) = (wo.dot(m), wi.dot(m));
            let denom = dot_o + eta * dot_i;
            let value = (1.0 - facet.f) * dg * (dot_o * dot_i).abs() / (wo.z.abs() * denom * denom);
            self.transmittance * value
        }
    }

    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let Some(facet) = self.facet(wo, wi) else {
            return 0.0;
        };
        let ggx = self.ggx();
        let m = facet.m;
        let side = wo.z.signum();
        let pdf_m = ggx.pdf_visible(wo * side, m);
        if facet.reflect {
            pdf_m * facet.f / (4.0 * wo.dot(m).abs())
        } else {
            let (dot_o, dot_i) = (wo.dot(m), wi.dot(m));
            let denom = dot_o + facet.eta * dot_i;
            pdf_m * (1.0 - facet.f) * facet.eta * facet.eta * dot_i.abs() / (denom * denom)
        }
    }

    #[inline]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        if self.is_smooth() {
            let fr = fresnel::dielectric(wo.z, self.eta);
            return Some(if u_lobe < fr.r {
                BsdfSample {
                    wi: reflect_z(wo),
                    weight: self.reflectance,
                    pdf: fr.r,
                    delta: true,
                }
            } else {
                BsdfSample {
                    wi: refract(wo, Vec3::Z, fr.cos_t, fr.eta_ti),
                    weight: self.transmittance * (fr.eta_ti * fr.eta_ti),
                    pdf: 1.0 - fr.r,
                    delta: true,
                }
            });
        }
        let ggx = self.ggx();
        let side = wo.z.signum();
        let m = ggx.sample_visible(wo * side, u);
        let fr = fresnel::dielectric(wo.dot(m), self.eta);
        let (wi, weight) = if u_lobe < fr.r {
            let wi = reflect(wo, m);
            if wi.z * wo.z <= 0.0 {
                return None;
            }
            (wi, self.reflectance * ggx.g1(wi, m))
        } else {
            let wi = refract(wo, m, fr.cos_t, fr.eta_ti);
            if wi.z * wo.z >= 0.0 {
                return None;
            }
            let scale = fr.eta_ti * fr.eta_ti;
            (wi, self.transmittance * (ggx.g1(wi, m) * scale))
        };
        let pdf = self.pdf(wo, wi);
        if pdf <= 0.0 || !weight.is_finite() {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight,
            pdf,
            delta: false,
        })
    }

    pub fn is_smooth(&self) -> bool {
        self.alpha_u == 0.0 && self.alpha_v == 0.0
    }

    #[inline]
    fn ggx(&self) -> Ggx {
        Ggx::new(self.alpha_u, self.alpha_v)
    }

    /// The generalised half vector of (wo, wi) and the Fresnel reflectance on it.
    #[inline]
    fn facet(&self, wo: Vec3, wi: Vec3) -> Option<Facet> {
        if self.is_smooth() || wo.z == 0.0 || wi.z == 0.0 {
            return None;
        }
        let reflect = wo.z * wi.z > 0.0;
        let eta = match (reflect, wo.z > 0.0) {
            (true, _) => 1.0,
            (false, true) => self.eta,
            (false, false) => 1.0 / self.eta,
        };
        let h = wo + wi * eta;
        let len2 = h.length_squared();
        if len2 == 0.0 {
            return None;
        }
        let mut m = h / len2.sqrt();
        if m.z < 0.0 {
            m = -m;
        }
        // A facet is seen from the side each direction lies on.
        if wo.dot(m) * wo.z <= 0.0 || wi.dot(m) * wi.z <= 0.0 {
            return None;
        }
        let f = fresnel::dielectric(wo.dot(m), self.eta).r;
        Some(Facet { m, eta, reflect, f })
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{albedo, check_reciprocity, check_weights, sphere_dir};
    use super::super::{chi_square, Bsdf};
    use super::*;

    fn glass(eta: f32, alpha_u: f32, alpha_v: f32) -> Bsdf {
        Bsdf::Dielectric(Dielectric {
            eta,
            alpha_u,
            alpha_v,
            reflectance: Vec3::ONE,
            transmittance: Vec3::ONE,
        })
    }

    /// Albedo with the radiance scaling undone: a refracted sample carries 1 / η'² of the
    /// energy it moves.
    fn energy(b: &Bsdf, eta: f32, wo: Vec3, n: usize) -> f32 {
        let mut rng = crate::rng::Rng::new(17, 3);
        let mut sum = 0.0;
        for _ in 0..n {
            let (ul, u) = (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()));
            if let Some(s) = b.sample(wo, ul, u) {
                let eta_t = if wo.z > 0.0 { eta } else { 1.0 / eta };
                let undo = if s.wi.z * wo.z < 0.0 {
                    eta_t * eta_t
                } else {
                    1.0
                };
                sum += s.weight.x * undo;
            }
        }
        sum / n as f32
    }

    #[test]
    fn smooth_reflects_four_percent_at_normal_incidence_and_refracts_the_rest() {
        let b = glass(1.5, 0.0, 0.0);
        assert!(b.is_delta() && b.transmits());
        let r = b.sample(Vec3::Z, 0.01, Vec2::ZERO).expect("reflection");
        assert!(r.delta && r.wi == Vec3::Z && (r.pdf - 0.04).abs() < 1e-6);
        assert_eq!(r.weight, Vec3::ONE);
        let t = b.sample(Vec3::Z, 0.5, Vec2::ZERO).expect("refraction");
        assert!((t.wi - -Vec3::Z).length() < 1e-6 && (t.pdf - 0.96).abs() < 1e-6);
        // Entering glass: radiance divided by η².
        assert!((t.weight - Vec3::splat(1.0 / 2.25)).abs().max_element() < 1e-6);
        // Leaving it: multiplied.
        let t = b.sample(-Vec3::Z, 0.5, Vec2::ZERO).expect("refraction out");
        assert!((t.wi - Vec3::Z).length() < 1e-6);
        assert!((t.weight - Vec3::splat(2.25)).abs().max_element() < 1e-5);
        // Beyond the critical angle inside, everything reflects.
        let wo = sphere_dir(std::f32::consts::PI - 0.9, 0.2);
        let s = b.sample(wo, 0.999, Vec2::ZERO).expect("TIR");
        assert!(s.wi.z < 0.0 && s.pdf == 1.0);
        assert_eq!(b.eval(Vec3::Z, -Vec3::Z), Vec3::ZERO);
    }

    #[test]
    fn smooth_and_rough_conserve_energy() {
        for eta in [1.5f32, 1.33] {
            for (a, tol) in [(0.0f32, 2e-3f32), (0.1, 0.02), (0.4, 0.05)] {
                let b = glass(eta, a, a);
                for theta in [0.0f32, 0.6, 1.2] {
                    for side in [1.0f32, -1.0] {
                        let wo = sphere_dir(theta, 0.4) * Vec3::new(1.0, 1.0, side);
                        let e = energy(&b, eta, wo, 40_000);
                        // Single scattering loses the light masked on the way out, never more.
                        assert!(e <= 1.0 + 0.01, "{eta} {a} {theta} {side}: {e}");
                        // From inside, facets past the critical angle send light back across the
                        // surface, where single scattering drops it: only outside is near 1.
                        if side > 0.0 || a == 0.0 {
                            let slack = if theta > 1.0 { 3.0 * tol } else { tol };
                            assert!(e >= 1.0 - slack, "{eta} {a} {theta} {side}: {e}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn rough_weights_are_eval_over_pdf_and_reflection_is_reciprocal() {
        for (au, av) in [(0.1f32, 0.1f32), (0.4, 0.4), (0.15, 0.6)] {
            let b = glass(1.5, au, av);
            check_reciprocity(&b);
            for theta in [0.2f32, 0.9, 1.4] {
                check_weights(&b, sphere_dir(theta, 1.1));
                check_weights(&b, -sphere_dir(theta, 1.1));
            }
        }
    }

    /// Transmission is symmetric up to the radiance scaling: with η' the far side's index over
    /// the viewer's, f(wo, wi) / |cos θi| η'² = f(wi, wo) / |cos θo| (the facet, D, G and the
    /// Fresnel term are the same both ways; Walter's Jacobian differs by η'²).
    #[test]
    fn rough_transmission_follows_the_generalised_reciprocity() {
        let eta = 1.5;
        let b = glass(eta, 0.3, 0.3);
        let mut rng = crate::rng::Rng::new(9, 9);
        let mut seen = 0;
        for _ in 0..500 {
            let wo = sphere_dir(1.4 * rng.next_f32(), std::f32::consts::TAU * rng.next_f32());
            let wi = -sphere_dir(1.4 * rng.next_f32(), std::f32::consts::TAU * rng.next_f32());
            let a = b.eval(wo, wi).x / wi.z.abs();
            let c = b.eval(wi, wo).x / wo.z.abs();
            assert!(
                (a * eta * eta - c).abs() <= 2e-3 * c.max(1e-3),
                "{wo} {wi}: {a} {c}"
            );
            seen += (a > 0.0) as u32;
        }
        assert!(seen > 100);
    }

    #[test]
    fn rough_sampling_fits_the_pdf() {
        let cases = [
            (1.5f32, 0.2f32, 0.2f32, 0.5f32, 1.0f32),
            (1.5, 0.5, 0.5, 1.2, 1.0),
            (1.5, 0.1, 0.4, 0.3, -1.0),
            (1.33, 0.3, 0.3, 1.0, -1.0),
            (1.5, 0.6, 0.6, 0.0, -1.0),
        ];
        for (n, (eta, au, av, theta, side)) in cases.into_iter().enumerate() {
            let b = glass(eta, au, av);
            let wo = sphere_dir(theta, 2.3) * Vec3::new(1.0, 1.0, side);
            chi_square::check(
                &b,
                wo,
                300_000,
                100 + n as u64,
                &format!("dielectric {eta} {au} {av} {side}"),
            );
        }
    }

    #[test]
    fn tints_scale_their_lobes() {
        let b = Bsdf::Dielectric(Dielectric {
            eta: 1.5,
            alpha_u: 0.0,
            alpha_v: 0.0,
            reflectance: Vec3::new(1.0, 0.0, 0.0),
            transmittance: Vec3::new(0.0, 1.0, 0.0),
        });
        let r = b.sample(Vec3::Z, 0.0, Vec2::ZERO).expect("reflection");
        let t = b.sample(Vec3::Z, 0.9, Vec2::ZERO).expect("refraction");
        assert_eq!(r.weight, Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(t.weight.x, 0.0);
        assert!(t.weight.y > 0.0);
        let _ = albedo(&b, Vec3::Z, 10, 1);
    }

    /// Mitsuba 3.9.1 (scalar_rgb) `roughdielectric`, int_ior 1.5, alpha 0.3, distribution
    /// "ggx": transmission from wo = (θo, φo) outside to wi = (θi, φi) mirrored below.
    #[test]
    fn matches_mitsuba() {
        let b = glass(1.5, 0.3, 0.3);
        let cases = [
            (
                1.2f32,
                0.5f32,
                0.4f32,
                3.5f32,
                0.008277947f32,
                0.01869999f32,
            ),
            (0.0, 0.0, 0.6, 1.0, 0.006637058, 0.01508902),
            (0.3, 0.0, 0.9, 2.0, 0.0, 0.0),
        ];
        for (to, po, ti, pi, value, pdf) in cases {
            let wo = sphere_dir(to, po);
            let wi = sphere_dir(ti, pi) * Vec3::new(1.0, 1.0, -1.0);
            let got = b.eval(wo, wi).x;
            assert!(
                (got - value).abs() <= 1e-3 * value + 1e-9,
                "{to} {ti}: {got} vs {value}"
            );
            assert!(
                (b.pdf(wo, wi) - pdf).abs() <= 1e-3 * pdf + 1e-9,
                "{to} {ti}: pdf {}",
                b.pdf(wo, wi)
            );
        }
    }
}
