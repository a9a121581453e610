//! A metal: Fresnel reflectance of a complex index of refraction η + iκ per channel (or an RGB
//! reflectance with Schlick's curve), times a tint; smooth (a delta mirror) or rough (GGX with
//! separable Smith masking, visible-normal sampling, anisotropic), as Mitsuba 3's `conductor`
//! and `roughconductor`. One-sided: nothing is reflected below the surface.
//!
//! f(wo, wi) |cos θi| = tint F(wo·h) D(h) G(wo, wi) / (4 cos θo); a sample's weight is
//! tint F G1(wi) (the visible-normal density cancels D and G1(wo)).

use super::fresnel::{self, reflect, reflect_z};
use super::microfacet::Ggx;
use super::BsdfSample;
use glam::{Vec2, Vec3};

/// How the conductor's Fresnel reflectance is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConductorFresnel {
    /// Complex index of refraction eta + i k per channel (relative to the outside medium).
    Complex { eta: Vec3, k: Vec3 },
    /// Reflectance at normal incidence per channel, Schlick's curve toward white at grazing.
    Reflectance(Vec3),
}

impl ConductorFresnel {
    /// The reflectance at cos θ = `cos_i` (>= 0) per channel.
    #[inline]
    pub fn at(&self, cos_i: f32) -> Vec3 {
        match *self {
            ConductorFresnel::Complex { eta, k } => fresnel::conductor(cos_i, eta, k),
            ConductorFresnel::Reflectance(r0) => fresnel::schlick(cos_i, r0),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    pub fresnel: ConductorFresnel,
    /// Multiplies the Fresnel reflectance (Mitsuba's specular_reflectance), default white.
    pub tint: Vec3,
    /// GGX roughness along the frame's x and y; both 0 is a smooth mirror.
    pub alpha_u: f32,
    pub alpha_v: f32,
}

impl Conductor {
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if self.is_smooth() || wo.z <= 0.0 || wi.z <= 0.0 {
            return Vec3::ZERO;
        }
        let ggx = self.ggx();
        let h = (wo + wi).normalize();
        let d = ggx.d(h);
        let g = ggx.g(wo, wi, h);
        if d == 0.0 || g == 0.0 {
            return Vec3::ZERO;
        }
        self.tint * self.fresnel.at(wo.dot(h)) * (d * g / (4.0 * wo.z))
    }

    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_smooth() || wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let ggx = self.ggx();
        let h = (wo + wi).normalize();
        // The visible-normal density times the reflection Jacobian 1 / (4 wo·h).
        ggx.d(h) * ggx.g1(wo, h) / (4.0 * wo.z)
    }

    #[inline]
    pub fn sample(&self, wo: Vec3, _u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        if self.is_smooth() {
            return Some(BsdfSample {
                wi: reflect_z(wo),
                weight: self.tint * self.fresnel.at(wo.z),
                pdf: 1.0,
                delta: true,
            });
        }
        let ggx = self.ggx();
        let m = ggx.sample_visible(wo, u);
        let wi = reflect(wo, m);
        if wi.z <= 0.0 {
            return None;
        }
        let pdf = self.pdf(wo, wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: self.tint * self.fresnel.at(wo.dot(m)) * ggx.g1(wi, m),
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
}

/// The names [`preset`] knows (chemical symbols and English names, matched case-insensitively).
pub const PRESET_NAMES: &[&str] = &[
    "Au",
    "gold",
    "Ag",
    "silver",
    "Cu",
    "copper",
    "Al",
    "aluminium",
    "aluminum",
    "Cr",
    "chromium",
];

/// The complex index (η, κ) per RGB channel of a named metal in air.
///
/// Values: Mitsuba 3.9.1's `scalar_rgb` variant, read with
/// `mi.traverse(mi.load_dict({'type': 'conductor', 'material': 'Au'}))` (`eta.value`,
/// `k.value`): its measured spectral data (from PBRT v3's data files) reduced to sRGB, so an RGB
/// render here matches Mitsuba's RGB render of `material="Au"`.
pub fn preset(name: &str) -> Option<(Vec3, Vec3)> {
    let key = name.to_ascii_lowercase();
    let (eta, k) = match key.as_str() {
        "au" | "gold" => ([0.143036, 0.375307, 1.44205], [3.983, 2.38556, 1.60336]),
        "ag" | "silver" => ([0.155276, 0.116728, 0.138388], [4.82835, 3.12222, 2.1469]),
        "cu" | "copper" => ([0.201005, 0.92375, 1.10222], [3.91326, 2.45305, 2.14209]),
        "al" | "aluminium" | "aluminum" => ([1.6575, 0.880405, 0.521244], [9.22381, 6.2695, 4.837]),
        "cr" | "chromium" => ([4.36967, 2.91651, 1.6549], [5.20655, 4.23131, 3.7547]),
        _ => return None,
    };
    Some((Vec3::from_array(eta), Vec3::from_array(k)))
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{albedo, check_reciprocity, check_weights, sphere_dir};
    use super::super::{chi_square, Bsdf};
    use super::*;

    fn rough(au: f32, av: f32, fresnel: ConductorFresnel) -> Bsdf {
        Bsdf::Conductor(Conductor {
            fresnel,
            tint: Vec3::ONE,
            alpha_u: au,
            alpha_v: av,
        })
    }

    const WHITE: ConductorFresnel = ConductorFresnel::Reflectance(Vec3::ONE);

    #[test]
    fn smooth_at_normal_incidence_is_the_closed_form() {
        for name in ["Au", "Ag", "Cu", "Al", "Cr"] {
            let (eta, k) = preset(name).expect("a preset");
            let b = rough(0.0, 0.0, ConductorFresnel::Complex { eta, k });
            let s = b
                .sample(Vec3::Z, 0.5, Vec2::splat(0.5))
                .expect("a mirror sample");
            assert!(s.delta && s.wi == Vec3::Z && b.is_delta());
            let expected = ((eta - 1.0).powf(2.0) + k * k) / ((eta + 1.0).powf(2.0) + k * k);
            assert!((s.weight - expected).abs().max_element() < 1e-5, "{name}");
            assert_eq!(b.eval(Vec3::Z, Vec3::Z), Vec3::ZERO);
            assert_eq!(b.pdf(Vec3::Z, Vec3::Z), 0.0);
        }
        // Gold and copper reflect red more than blue; silver and aluminium nearly white.
        let gold = rough(0.0, 0.0, {
            let (eta, k) = preset("gold").expect("gold");
            ConductorFresnel::Complex { eta, k }
        });
        let s = gold.sample(Vec3::Z, 0.5, Vec2::ZERO).expect("a sample");
        assert!(s.weight.x > 0.9 && s.weight.z < 0.5, "{}", s.weight);
        // Off normal: the mirror direction, below the surface nothing.
        let wo = sphere_dir(0.8, 0.3);
        let s = gold.sample(wo, 0.5, Vec2::ZERO).expect("a sample");
        assert!((s.wi - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-6);
        assert!(gold.sample(-wo, 0.5, Vec2::ZERO).is_none());
    }

    #[test]
    fn presets_accept_symbols_and_names() {
        for name in PRESET_NAMES {
            assert!(preset(name).is_some(), "{name}");
        }
        assert_eq!(preset("Au"), preset("GOLD"));
        assert_eq!(preset("aluminium"), preset("aluminum"));
        assert_eq!(preset("Cr"), preset("chromium"));
        assert_eq!(preset("unobtainium"), None);
    }

    #[test]
    fn rough_is_reciprocal_and_weights_are_eval_over_pdf() {
        let (eta, k) = preset("Cu").expect("copper");
        for (au, av) in [(0.05f32, 0.05f32), (0.3, 0.3), (0.1, 0.6), (1.0, 1.0)] {
            let b = rough(au, av, ConductorFresnel::Complex { eta, k });
            check_reciprocity(&b);
            for theta in [0.0f32, 0.7, 1.4] {
                check_weights(&b, sphere_dir(theta, 2.0));
            }
        }
    }

    #[test]
    fn white_rough_albedo_is_at_most_one() {
        for (au, av) in [(0.05f32, 0.05f32), (0.3, 0.3), (0.1, 0.6), (1.0, 1.0)] {
            let b = rough(au, av, WHITE);
            for theta in [0.0f32, 0.5, 1.0, 1.3, 1.5] {
                let wo = sphere_dir(theta, 0.7);
                let a = albedo(&b, wo, 20_000, 3);
                assert!(a.max_element() <= 1.01, "{au} {av} {theta}: {a}");
                // Single scattering loses little at low roughness away from grazing.
                if au < 0.1 && theta < 1.1 {
                    assert!(a.min_element() > 0.97, "{au} {theta}: {a}");
                }
            }
        }
    }

    #[test]
    fn rough_sampling_fits_the_pdf() {
        let (eta, k) = preset("Au").expect("gold");
        let cases = [
            (0.1f32, 0.1f32, 0.3f32),
            (0.5, 0.5, 1.2),
            (0.2, 0.7, 0.8),
            (0.9, 0.3, 1.45),
        ];
        for (n, (au, av, theta)) in cases.into_iter().enumerate() {
            let b = rough(au, av, ConductorFresnel::Complex { eta, k });
            let wo = sphere_dir(theta, 0.9);
            chi_square::check(&b, wo, 200_000, n as u64, &format!("conductor {au} {av}"));
        }
    }

    /// Mitsuba 3.9.1 (scalar_rgb) `roughconductor`, material "Au", alpha_u 0.2, alpha_v 0.5,
    /// distribution "ggx": eval and pdf at wo = (θo, φo), wi = (θi, φi).
    #[test]
    fn matches_mitsuba() {
        let (eta, k) = preset("Au").expect("gold");
        let b = rough(0.2, 0.5, ConductorFresnel::Complex { eta, k });
        let cases = [
            (
                0.3f32,
                0.0f32,
                0.9f32,
                2.0f32,
                [0.3245873f32, 0.2692404, 0.1095604],
                0.362277f32,
            ),
            (
                1.2,
                0.5,
                0.4,
                3.5,
                [0.1383271, 0.1147802, 0.04827367],
                0.1437351,
            ),
            (
                0.8,
                1.0,
                1.3,
                4.0,
                [0.1269152, 0.1060874, 0.04892005],
                0.1816804,
            ),
            (
                0.0,
                0.0,
                0.6,
                1.0,
                [0.2330734, 0.1933644, 0.07820073],
                0.2463252,
            ),
        ];
        for (to, po, ti, pi, value, pdf) in cases {
            let (wo, wi) = (sphere_dir(to, po), sphere_dir(ti, pi));
            let want = Vec3::from_array(value);
            let got = b.eval(wo, wi);
            assert!(
                (got - want).abs().max_element() <= 1e-3 * want.max_element(),
                "{to} {ti}: {got} vs {want}"
            );
            assert!(
                (b.pdf(wo, wi) - pdf).abs() <= 1e-3 * pdf,
                "{to} {ti}: pdf {}",
                b.pdf(wo, wi)
            );
        }
    }
}
