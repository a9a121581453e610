//! Plastic: a diffuse base under a dielectric coat of relative index η, Mitsuba 3's `plastic`
//! (smooth coat) and `roughplastic` (GGX coat, isotropic). One-sided.
//!
//! Smooth: the coat reflects F(cos θo) as a delta mirror (tinted `specular`); the base's light
//! f |cos θi| = ρ / (1 - F_dr,int) · cos θi / π · (1 - F(cos θi)) (1 - F(cos θo)) / η², where
//! F_dr,int is the coat's diffuse internal reflectance (Mitsuba's `fresnel_diffuse_reflectance(1/η)`
//! fit) and ρ / (1 - ρ F_dr,int) replaces ρ / (1 - F_dr,int) with `nonlinear` (the colour shift
//! of light bouncing between base and coat).
//!
//! Rough: the coat is a GGX reflection F D G / (4 cos θo) (tinted `specular`) and the base's term
//! uses the rough coat's transmittances T(cos θ) and internal reflectance in place of 1 - F and
//! F_dr,int. Mitsuba computes those per material at load (Gauss-Legendre quadrature of the
//! visible-normal integral, 64 cosines); here they are computed once per process on a grid of
//! α (12 values, uniform in √α over [0.01, 1]), η (11 values over [1, 2.5]) and 32 cosines, by
//! the same integral (midpoint rule), and interpolated linearly; η outside [1, 2.5] uses the
//! nearest row. The tests compare with Mitsuba 3.9.1's `roughplastic` with distribution "ggx"
//! (its default is Beckmann, which this file does not model): within a few percent.
//!
//! Lobe choice as Mitsuba's: the coat with probability ∝ w (1 - T(cos θo)) [smooth: w F], the
//! base ∝ (1 - w) T(cos θo) [(1 - w)(1 - F)], w = mean(specular) / (mean(diffuse) +
//! mean(specular)) (Mitsuba takes the textures' means; here the hit's values).

use super::fresnel::{self, reflect, reflect_z};
use super::microfacet::Ggx;
use super::BsdfSample;
use crate::light::cosine_direction;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;
use std::sync::OnceLock;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plastic {
    /// The base's albedo.
    pub diffuse: Vec3,
    /// Tints the coat's reflection, default white.
    pub specular: Vec3,
    /// Relative index of refraction of the coat.
    pub eta: f32,
    /// GGX roughness of the coat; 0 is smooth.
    pub alpha: f32,
    /// Mitsuba's `nonlinear`: account for the colour shift of light bouncing inside the coat.
    pub nonlinear: bool,
}

impl Plastic {
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Vec3::ZERO;
        }
        if self.is_smooth() {
            let t_o = 1.0 - fresnel::dielectric(wo.z, self.eta).r;
            let t_i = 1.0 - fresnel::dielectric(wi.z, self.eta).r;
            let fdr = fresnel::diffuse_reflectance(1.0 / self.eta);
            return self.base(fdr) * (FRAC_1_PI * wi.z * t_o * t_i / (self.eta * self.eta));
        }
        let coat = CoatTables::at(self.alpha, self.eta);
        let ggx = Ggx::new(self.alpha, self.alpha);
        let h = (wo + wi).normalize();
        let f = fresnel::dielectric(wo.dot(h), self.eta).r;
        let specular = self.specular * (f * ggx.d(h) * ggx.g(wo, wi, h) / (4.0 * wo.z));
        let t = coat.transmittance(wo.z) * coat.transmittance(wi.z);
        specular + self.base(coat.internal) * (FRAC_1_PI * wi.z * t / (self.eta * self.eta))
    }

    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let diffuse_pdf = FRAC_1_PI * wi.z;
        if self.is_smooth() {
            let f = fresnel::dielectric(wo.z, self.eta).r;
            return (1.0 - self.specular_probability(f)) * diffuse_pdf;
        }
        let coat = CoatTables::at(self.alpha, self.eta);
        let p_spec = self.specular_probability(1.0 - coat.transmittance(wo.z));
        let ggx = Ggx::new(self.alpha, self.alpha);
        let h = (wo + wi).normalize();
        let spec_pdf = ggx.d(h) * ggx.g1(wo, h) / (4.0 * wo.z);
        p_spec * spec_pdf + (1.0 - p_spec) * diffuse_pdf
    }

    #[inline]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        if self.is_smooth() {
            let f = fresnel::dielectric(wo.z, self.eta).r;
            let p_spec = self.specular_probability(f);
            if u_lobe < p_spec {
                return Some(BsdfSample {
                    wi: reflect_z(wo),
                    weight: self.specular * (f / p_spec),
                    pdf: p_spec,
                    delta: true,
                });
            }
        }
        let p_spec = if self.is_smooth() {
            0.0
        } else {
            self.specular_probability(
                1.0 - CoatTables::at(self.alpha, self.eta).transmittance(wo.z),
            )
        };
        let wi = if u_lobe < p_spec {
            let m = Ggx::new(self.alpha, self.alpha).sample_visible(wo, u);
            reflect(wo, m)
        } else {
            cosine_direction(Vec3::Z, u.x, u.y)
        };
        if wi.z <= 0.0 {
            return None;
        }
        let pdf = self.pdf(wo, wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: self.eval(wo, wi) / pdf,
            pdf,
            delta: false,
        })
    }

    pub fn is_smooth(&self) -> bool {
        self.alpha == 0.0
    }

    /// The base's albedo seen through the coat, its inter-reflections summed.
    #[inline]
    fn base(&self, internal: f32) -> Vec3 {
        let denominator = if self.nonlinear {
            Vec3::ONE - self.diffuse * internal
        } else {
            Vec3::splat(1.0 - internal)
        };
        self.diffuse / denominator
    }

    /// The chance to sample the coat, given the share `coat` of light it reflects at wo.
    #[inline]
    fn specular_probability(&self, coat: f32) -> f32 {
        let s_mean = self.specular.element_sum() / 3.0;
        let d_mean = self.diffuse.element_sum() / 3.0;
        let total = s_mean + d_mean;
        let weight = if total > 0.0 { s_mean / total } else { 0.5 };
        let spec = coat * weight;
        let diff = (1.0 - coat) * (1.0 - weight);
        if spec + diff > 0.0 {
            spec / (spec + diff)
        } else {
            0.0
        }
    }
}

const ALPHAS: usize = 12;
const ETAS: usize = 11;
const COSINES: usize = 32;
/// Cosines for the internal reflectance's integral.
const INTERNAL_COSINES: usize = 64;
const SQRT_ALPHA_MIN: f32 = 0.01;
const ETA_MIN: f32 = 1.0;
const ETA_MAX: f32 = 2.5;

/// The rough coat's transmittance per cosine and internal diffuse reflectance at one (α, η)
/// of the grid.
struct CoatRow {
    transmittance: [f32; COSINES],
    internal: f32,
}

/// One (α, η)'s interpolated values: the internal reflectance, and the four grid rows around
/// it with their bilinear weights, of which a transmittance reads only the two cosines it
/// needs (each interpolated exactly as a whole interpolated row's entry would be).
struct Coat {
    corners: [(&'static CoatRow, f32); 4],
    internal: f32,
}

impl Coat {
    /// Entry `i` of the interpolated row: Σ over the corners, in order, of weight × entry.
    #[inline]
    fn entry(&self, i: usize) -> f32 {
        let mut value = 0.0;
        for (row, w) in self.corners {
            value += w * row.transmittance[i];
        }
        value
    }

    #[inline]
    fn transmittance(&self, cos: f32) -> f32 {
        let x = cos.clamp(0.0, 1.0) * (COSINES - 1) as f32;
        let i = (x as usize).min(COSINES - 2);
        let t = x - i as f32;
        self.entry(i) * (1.0 - t) + self.entry(i + 1) * t
    }
}

/// The grid's rows, each computed on first use: a scene's plastics read a few of the 132 (the
/// whole grid costs 0.2 s of one thread; a row is a pure function of its (α, η)).
fn row(a: usize, e: usize) -> &'static CoatRow {
    static ROWS: [OnceLock<CoatRow>; ALPHAS * ETAS] = [const { OnceLock::new() }; ALPHAS * ETAS];
    ROWS[a * ETAS + e].get_or_init(|| CoatTables::compute_row(a, e))
}

/// Position of `x` on a uniform grid of `n` points over [lo, hi]: (index, fraction).
#[inline]
fn grid(x: f32, lo: f32, hi: f32, n: usize) -> (usize, f32) {
    let p = ((x - lo) / (hi - lo)).clamp(0.0, 1.0) * (n - 1) as f32;
    let i = (p as usize).min(n - 2);
    (i, p - i as f32)
}

/// The (α, η) grid of the rough coat's tables.
struct CoatTables;

impl CoatTables {
    fn alpha(i: usize) -> f32 {
        let s = SQRT_ALPHA_MIN + (1.0 - SQRT_ALPHA_MIN) * i as f32 / (ALPHAS - 1) as f32;
        s * s
    }

    fn eta(i: usize) -> f32 {
        ETA_MIN + (ETA_MAX - ETA_MIN) * i as f32 / (ETAS - 1) as f32
    }

    fn cosine(i: usize) -> f32 {
        (i as f32 / (COSINES - 1) as f32).max(1e-6)
    }

    fn compute_row(a: usize, e: usize) -> CoatRow {
        let ggx = Ggx::new(Self::alpha(a), Self::alpha(a));
        let eta = Self::eta(e);
        let mut transmittance = [0.0; COSINES];
        for (c, t) in transmittance.iter_mut().enumerate() {
            *t = coat_transmittance(&ggx, Self::cosine(c), eta);
        }
        // 2 ∫ R(μ) μ dμ, midpoint rule: total internal reflection makes R(μ) kink.
        let sum: f32 = (0..INTERNAL_COSINES)
            .map(|c| {
                let mu = (c as f32 + 0.5) / INTERNAL_COSINES as f32;
                mu * coat_reflectance(&ggx, mu, 1.0 / eta)
            })
            .sum();
        CoatRow {
            transmittance,
            internal: 2.0 * sum / INTERNAL_COSINES as f32,
        }
    }

    /// Bilinear in (√α, η), then per cosine.
    fn at(alpha: f32, eta: f32) -> Coat {
        let (a, ta) = grid(alpha.max(0.0).sqrt(), SQRT_ALPHA_MIN, 1.0, ALPHAS);
        let (e, te) = grid(eta, ETA_MIN, ETA_MAX, ETAS);
        let corners = [
            (a, e, (1.0 - ta) * (1.0 - te)),
            (a + 1, e, ta * (1.0 - te)),
            (a, e + 1, (1.0 - ta) * te),
            (a + 1, e + 1, ta * te),
        ];
        let corners = corners.map(|(ai, ei, w)| (row(ai, ei), w));
        let mut internal = 0.0;
        for (row, w) in corners {
            internal += w * row.internal;
        }
        Coat { corners, internal }
    }
}

/// Quadrature points per side of the unit square of visible-normal samples.
const QUADRATURE: usize = 16;

/// The share of light arriving at cos θ = `mu` that crosses a rough boundary of index `eta`
/// and is not masked on the far side: ∫ G1(wt) (1 - F) over the visible normals.
fn coat_transmittance(ggx: &Ggx, mu: f32, eta: f32) -> f32 {
    let w = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    quadrature(|u| {
        let m = ggx.sample_visible(w, u);
        let fr = fresnel::dielectric(w.dot(m), eta);
        let wt = fresnel::refract(w, m, fr.cos_t, fr.eta_ti);
        if wt.z * w.z >= 0.0 {
            return 0.0;
        }
        ggx.g1(wt, m) * (1.0 - fr.r)
    })
}

/// The share reflected (and not masked) by a rough boundary of index `eta` for light at `mu`.
fn coat_reflectance(ggx: &Ggx, mu: f32, eta: f32) -> f32 {
    let w = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    quadrature(|u| {
        let m = ggx.sample_visible(w, u);
        let wr = reflect(w, m);
        if wr.z <= 0.0 {
            return 0.0;
        }
        ggx.g1(wr, m) * fresnel::dielectric(w.dot(m), eta).r
    })
}

fn quadrature(f: impl Fn(Vec2) -> f32) -> f32 {
    let mut sum = 0.0;
    for i in 0..QUADRATURE {
        for j in 0..QUADRATURE {
            let u = Vec2::new(
                (i as f32 + 0.5) / QUADRATURE as f32,
                (j as f32 + 0.5) / QUADRATURE as f32,
            );
            sum += f(u);
        }
    }
    sum / (QUADRATURE * QUADRATURE) as f32
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{albedo, check_reciprocity, check_weights, sphere_dir};
    use super::super::{chi_square, Bsdf};
    use super::*;

    fn plastic(diffuse: Vec3, alpha: f32, nonlinear: bool) -> Plastic {
        Plastic {
            diffuse,
            specular: Vec3::ONE,
            eta: 1.5,
            alpha,
            nonlinear,
        }
    }

    /// Mitsuba 3.9.1 (scalar_rgb), `plastic` / `roughplastic` with diffuse_reflectance
    /// (0.5, 0.3, 0.1), int_ior 1.5, ext_ior 1, distribution "ggx" (Mitsuba's default is
    /// Beckmann): eval and pdf for wo = (θo, φo), wi = (θi, φi).
    /// Name, alpha (0 smooth), nonlinear, θo, φo, θi, φi, eval, pdf.
    #[allow(clippy::type_complexity)]
    const MITSUBA: &[(f32, bool, f32, f32, f32, f32, [f32; 3], f32)] = &[
        (
            0.0,
            false,
            0.3,
            0.0,
            0.9,
            2.0,
            [0.09830932, 0.05898559, 0.01966186],
            0.1736566,
        ),
        (
            0.0,
            false,
            1.2,
            0.5,
            0.4,
            3.5,
            [0.1308466, 0.07850795, 0.02616932],
            0.1813566,
        ),
        (
            0.0,
            false,
            0.8,
            1.0,
            1.3,
            4.0,
            [0.03372212, 0.02023327, 0.006744424],
            0.07215705,
        ),
        (
            0.0,
            false,
            0.0,
            0.0,
            0.6,
            1.0,
            [0.1330535, 0.07983212, 0.02661071],
            0.2306744,
        ),
        (
            0.0,
            true,
            0.3,
            0.0,
            0.9,
            2.0,
            [0.05649593, 0.02896905, 0.008430594],
            0.1736566,
        ),
        (
            0.0,
            true,
            1.2,
            0.5,
            0.4,
            3.5,
            [0.07519428, 0.03855689, 0.01122085],
            0.1813566,
        ),
        (
            0.1,
            false,
            0.3,
            0.0,
            0.9,
            2.0,
            [0.08905834, 0.05387, 0.01868166],
            0.1764848,
        ),
        (
            0.1,
            false,
            1.2,
            0.5,
            0.4,
            3.5,
            [0.1221205, 0.07492913, 0.02773771],
            0.2133349,
        ),
        (
            0.1,
            false,
            0.8,
            1.0,
            1.3,
            4.0,
            [0.04520353, 0.03276537, 0.0203272],
            0.09789063,
        ),
        (
            0.1,
            false,
            0.0,
            0.0,
            0.6,
            1.0,
            [0.1228274, 0.07506812, 0.02730884],
            0.240887,
        ),
        (
            0.3,
            false,
            0.3,
            0.0,
            0.9,
            2.0,
            [0.07034927, 0.04422064, 0.018092],
            0.1872564,
        ),
        (
            0.3,
            false,
            1.2,
            0.5,
            0.4,
            3.5,
            [0.1057351, 0.07011393, 0.03449275],
            0.3064259,
        ),
        (
            0.3,
            false,
            0.8,
            1.0,
            1.3,
            4.0,
            [0.05318929, 0.0435611, 0.03393291],
            0.1521467,
        ),
        (
            0.3,
            false,
            0.0,
            0.0,
            0.6,
            1.0,
            [0.09946589, 0.0636422, 0.02781851],
            0.2608338,
        ),
        (
            0.6,
            true,
            0.3,
            0.0,
            0.9,
            2.0,
            [0.04432284, 0.02736511, 0.01208134],
            0.1847394,
        ),
        (
            0.6,
            true,
            1.2,
            0.5,
            0.4,
            3.5,
            [0.06404942, 0.04216746, 0.02244557],
            0.2777448,
        ),
        (
            0.6,
            true,
            0.8,
            1.0,
            1.3,
            4.0,
            [0.02489475, 0.01932086, 0.01429718],
            0.1321107,
        ),
        (
            0.6,
            true,
            0.0,
            0.0,
            0.6,
            1.0,
            [0.06218173, 0.03812695, 0.01644672],
            0.2435517,
        ),
    ];

    #[test]
    fn matches_mitsuba() {
        for &(alpha, nonlinear, to, po, ti, pi, value, pdf) in MITSUBA {
            let b = plastic(Vec3::new(0.5, 0.3, 0.1), alpha, nonlinear);
            let (wo, wi) = (sphere_dir(to, po), sphere_dir(ti, pi));
            let (got, got_pdf) = (b.eval(wo, wi), b.pdf(wo, wi));
            // Smooth: closed forms as Mitsuba's; rough: tables on a grid (header), 4%.
            let tol = if alpha == 0.0 { 2e-4 } else { 4e-2 };
            let want = Vec3::from_array(value);
            assert!(
                (got - want).abs().max_element() <= tol * want.max_element(),
                "{alpha} {nonlinear} {to} {ti}: {got} vs {want}"
            );
            assert!(
                (got_pdf - pdf).abs() <= tol * pdf,
                "{alpha} {to} {ti}: pdf {got_pdf} vs {pdf}"
            );
        }
    }

    #[test]
    fn without_a_base_only_the_coat_reflects() {
        let b = plastic(Vec3::ZERO, 0.0, false);
        let (wo, wi) = (sphere_dir(0.5, 0.0), sphere_dir(0.7, 2.5));
        assert_eq!(b.eval(wo, wi), Vec3::ZERO);
        assert!(plastic(Vec3::splat(0.5), 0.0, false).eval(wo, wi).x > 0.0);
        // Rough: what is left is the coat's GGX reflection, sampled every time.
        let rough = plastic(Vec3::ZERO, 0.2, false);
        let h = (wo + wi).normalize();
        let ggx = Ggx::new(0.2, 0.2);
        let coat =
            fresnel::dielectric(wo.dot(h), 1.5).r * ggx.d(h) * ggx.g(wo, wi, h) / (4.0 * wo.z);
        assert!((rough.eval(wo, wi).x - coat).abs() <= 1e-6 * coat.max(1.0));
        assert!((rough.pdf(wo, wi) - ggx.pdf_visible(wo, h) / (4.0 * wo.dot(h))).abs() < 1e-4);
        // Smooth: every sample is the coat's mirror, F at normal incidence 4%.
        let b = Bsdf::Plastic(plastic(Vec3::ZERO, 0.0, false));
        let s = b.sample(Vec3::Z, 0.7, Vec2::splat(0.3)).expect("the coat");
        assert!(s.delta && (s.weight - Vec3::splat(0.04)).abs().max_element() < 1e-6);
    }

    #[test]
    fn white_albedo_is_at_most_one() {
        for alpha in [0.0f32, 0.05, 0.3, 0.8] {
            for nonlinear in [false, true] {
                let b = Bsdf::Plastic(plastic(Vec3::ONE, alpha, nonlinear));
                for theta in [0.0f32, 0.6, 1.2, 1.5] {
                    let a = albedo(&b, sphere_dir(theta, 0.2), 40_000, 6);
                    assert!(a.max_element() <= 1.01, "{alpha} {nonlinear} {theta}: {a}");
                    // A smooth coat over a white base returns nearly all light near the normal.
                    if alpha == 0.0 && theta < 1.0 {
                        assert!(a.min_element() > 0.95, "{alpha} {theta}: {a}");
                    }
                }
            }
        }
    }

    #[test]
    fn weights_are_eval_over_pdf_and_reflection_is_reciprocal() {
        for alpha in [0.0f32, 0.1, 0.5] {
            let b = Bsdf::Plastic(plastic(Vec3::new(0.6, 0.4, 0.2), alpha, true));
            check_reciprocity(&b);
            for theta in [0.0f32, 0.7, 1.4] {
                check_weights(&b, sphere_dir(theta, 0.3));
            }
        }
    }

    #[test]
    fn sampling_fits_the_pdf() {
        let cases = [(0.0f32, 0.5f32), (0.1, 0.3), (0.4, 1.1), (0.8, 1.4)];
        for (n, (alpha, theta)) in cases.into_iter().enumerate() {
            let b = Bsdf::Plastic(plastic(Vec3::new(0.5, 0.3, 0.1), alpha, false));
            chi_square::check(
                &b,
                sphere_dir(theta, 1.7),
                200_000,
                200 + n as u64,
                &format!("plastic {alpha}"),
            );
        }
    }

    #[test]
    fn the_rough_coat_tables_are_sane() {
        // A nearly smooth coat transmits 1 - F; internal reflectance near the smooth fit.
        let coat = CoatTables::at(1e-4, 1.5);
        let rougher = CoatTables::at(0.3, 1.5);
        assert!(rougher.internal < coat.internal);
        for mu in [0.2f32, 0.5, 1.0] {
            let t = coat.transmittance(mu);
            let smooth = 1.0 - fresnel::dielectric(mu, 1.5).r;
            assert!((t - smooth).abs() < 0.02, "{mu}: {t} vs {smooth}");
        }
        let fit = fresnel::diffuse_reflectance(1.0 / 1.5);
        assert!(
            (coat.internal - fit).abs() < 0.03,
            "{} vs {fit}",
            coat.internal
        );
        // No boundary: no reflection, and all light passes but for the far side's masking.
        let none = CoatTables::at(0.3, 1.0);
        assert!(none.transmittance(0.5) > 0.9 && none.internal < 0.02);
    }
}
