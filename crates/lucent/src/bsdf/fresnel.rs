//! Fresnel reflectance: the fraction of light a smooth boundary reflects, for a dielectric (exact,
//! unpolarised), a conductor (complex index η + iκ per channel, exact) and Schlick's curve (an
//! RGB reflectance at normal incidence). Also the mirror and refraction directions in the local
//! frame, which every specular lobe shares.

use glam::Vec3;

/// A dielectric boundary met at `cos_i` (the side given by its sign: > 0 outside), with `eta` the
/// interior over the exterior index. The same semantics as `material::fresnel_exact` (the mean of
/// the s and p reflectances, 1 under total internal reflection), plus what refraction needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DielectricFresnel {
    /// Reflectance in [0, 1].
    pub r: f32,
    /// cos θ of the refracted direction, on the far side (sign opposite to cos_i); 0 under TIR.
    pub cos_t: f32,
    /// Index of the far side over the near side (η as the radiance scaling uses it).
    pub eta_it: f32,
    /// Its inverse.
    pub eta_ti: f32,
}

/// The exact unpolarised dielectric reflectance (Mitsuba 3's `fresnel`, pbrt-v4's FrDielectric).
#[inline]
pub fn dielectric(cos_i: f32, eta: f32) -> DielectricFresnel {
    let outside = cos_i >= 0.0;
    let (eta_it, eta_ti) = if outside {
        (eta, 1.0 / eta)
    } else {
        (1.0 / eta, eta)
    };
    let cos_i_abs = cos_i.abs().min(1.0);
    let cos_t_sqr = 1.0 - (1.0 - cos_i_abs * cos_i_abs) * eta_ti * eta_ti;
    let cos_t_abs = cos_t_sqr.max(0.0).sqrt();
    let r = if eta == 1.0 {
        0.0
    } else if cos_i_abs == 0.0 || cos_t_sqr <= 0.0 {
        1.0
    } else {
        let a_s = (cos_i_abs - eta_it * cos_t_abs) / (cos_i_abs + eta_it * cos_t_abs);
        let a_p = (cos_t_abs - eta_it * cos_i_abs) / (cos_t_abs + eta_it * cos_i_abs);
        (0.5 * (a_s * a_s + a_p * a_p)).clamp(0.0, 1.0)
    };
    DielectricFresnel {
        r,
        cos_t: if outside { -cos_t_abs } else { cos_t_abs },
        eta_it,
        eta_ti,
    }
}

/// Unpolarised reflectance of a conductor with complex relative index η + iκ at cos_i ∈ [0, 1]
/// (pbrt-v4's FrComplex: the s and p amplitudes with a complex cos θt, averaged in power).
#[inline]
pub fn conductor_channel(cos_i: f32, eta: f32, k: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_i = 1.0 - cos_i * cos_i;
    let n = Complex::new(eta, k);
    // sin²θt = sin²θi / n², cos θt = sqrt(1 - sin²θt), both complex.
    let sin2_t = Complex::new(sin2_i, 0.0).div(n.mul(n));
    let cos_t = Complex::new(1.0 - sin2_t.re, -sin2_t.im).sqrt();
    let ci = Complex::new(cos_i, 0.0);
    let r_parl = n.mul(ci).sub(cos_t).div(n.mul(ci).add(cos_t));
    let r_perp = ci.sub(n.mul(cos_t)).div(ci.add(n.mul(cos_t)));
    (0.5 * (r_parl.norm2() + r_perp.norm2())).clamp(0.0, 1.0)
}

/// [`conductor_channel`] per colour channel.
#[inline]
pub fn conductor(cos_i: f32, eta: Vec3, k: Vec3) -> Vec3 {
    Vec3::new(
        conductor_channel(cos_i, eta.x, k.x),
        conductor_channel(cos_i, eta.y, k.y),
        conductor_channel(cos_i, eta.z, k.z),
    )
}

/// Schlick's approximation R0 + (1 - R0)(1 - cos)^5 per channel (the RGB-reflectance conductor).
#[inline]
pub fn schlick(cos_i: f32, r0: Vec3) -> Vec3 {
    let m = (1.0 - cos_i.clamp(0.0, 1.0)).powi(5);
    r0 + (Vec3::ONE - r0) * m
}

/// Hemispherical average of the Fresnel reflectance weighted by cos (the fraction of diffuse
/// light a boundary of relative index `eta` reflects back), Mitsuba 3's
/// `fresnel_diffuse_reflectance`: Egan and Hilgeman's (1973) fit for eta < 1, d'Eon and Irving's
/// (2011) otherwise (0.1% relative error for eta in [1, 2]).
pub fn diffuse_reflectance(eta: f32) -> f32 {
    let inv = 1.0 / eta;
    if eta < 1.0 {
        0.0636 * inv + eta * (eta * -1.4399 + 0.7099) + 0.6681
    } else {
        let c = [0.919317, -3.4793, 6.75335, -7.80989, 4.98554, -1.36881];
        c.iter().rev().fold(0.0, |acc, &ci| acc * inv + ci)
    }
}

/// The mirror direction of `w` about the normal z.
#[inline]
pub fn reflect_z(w: Vec3) -> Vec3 {
    Vec3::new(-w.x, -w.y, w.z)
}

/// The mirror direction of `w` about the microfacet normal `m`.
#[inline]
pub fn reflect(w: Vec3, m: Vec3) -> Vec3 {
    2.0 * w.dot(m) * m - w
}

/// The direction `w` refracts to through a facet `m`, with `cos_t` and `eta_ti` from
/// [`dielectric`] at w·m.
#[inline]
pub fn refract(w: Vec3, m: Vec3, cos_t: f32, eta_ti: f32) -> Vec3 {
    m * (w.dot(m) * eta_ti + cos_t) - w * eta_ti
}

/// Just enough complex arithmetic for the conductor's Fresnel equations.
#[derive(Clone, Copy, Debug)]
struct Complex {
    re: f32,
    im: f32,
}

impl Complex {
    fn new(re: f32, im: f32) -> Complex {
        Complex { re, im }
    }
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Complex) -> Complex {
        Complex::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn div(self, o: Complex) -> Complex {
        let d = o.norm2();
        if d == 0.0 {
            return Complex::new(0.0, 0.0);
        }
        Complex::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    fn norm2(self) -> f32 {
        self.re * self.re + self.im * self.im
    }
    /// The principal square root (non-negative real part).
    fn sqrt(self) -> Complex {
        let n = self.norm2().sqrt();
        if n == 0.0 {
            return Complex::new(0.0, 0.0);
        }
        let t1 = (0.5 * (n + self.re.abs())).sqrt();
        let t2 = 0.5 * self.im / t1;
        if self.re >= 0.0 {
            Complex::new(t1, t2)
        } else {
            Complex::new(t2.abs(), t1.copysign(self.im))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::fresnel_exact;

    #[test]
    fn dielectric_matches_the_material_fresnel_both_ways() {
        for eta in [1.1f32, 1.33, 1.5, 2.4] {
            for i in 0..=20 {
                let c = i as f32 / 20.0;
                assert!((dielectric(c, eta).r - fresnel_exact(c, 1.0, eta)).abs() < 1e-5);
                assert!((dielectric(-c, eta).r - fresnel_exact(c, eta, 1.0)).abs() < 1e-5);
            }
        }
        // 4% at normal incidence for glass (((n - 1) / (n + 1))^2).
        assert!((dielectric(1.0, 1.5).r - 0.04).abs() < 1e-6);
        assert!((dielectric(-1.0, 1.5).r - 0.04).abs() < 1e-6);
    }

    #[test]
    fn refraction_obeys_snell() {
        let eta = 1.5f32;
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let f = dielectric(wo.z, eta);
        let wt = refract(wo, Vec3::Z, f.cos_t, f.eta_ti);
        assert!((wt.length() - 1.0).abs() < 1e-5);
        assert!(wt.z < 0.0);
        // sin θi = η sin θt, the tangent component reversed.
        assert!((0.6 + eta * wt.x).abs() < 1e-5);
    }

    #[test]
    fn conductor_at_normal_incidence_is_the_closed_form() {
        for (eta, k) in [(0.2f32, 3.9f32), (1.66, 9.2), (1.5, 0.0), (4.4, 5.2)] {
            let expected = ((eta - 1.0).powi(2) + k * k) / ((eta + 1.0).powi(2) + k * k);
            assert!((conductor_channel(1.0, eta, k) - expected).abs() < 1e-5);
        }
        // k = 0 is a dielectric; grazing incidence reflects everything.
        for i in 0..=10 {
            let c = i as f32 / 10.0;
            assert!((conductor_channel(c, 1.5, 0.0) - fresnel_exact(c, 1.0, 1.5)).abs() < 1e-5);
        }
        assert!((conductor_channel(0.0, 0.2, 3.9) - 1.0).abs() < 1e-5);
    }

    /// Mitsuba 3's own formula (Moeller's "Optics", as written in its fresnel.h), a second method.
    #[test]
    fn conductor_matches_the_real_arithmetic_form() {
        let moeller = |c: f32, eta_r: f32, eta_i: f32| {
            let c2 = c * c;
            let s2 = 1.0 - c2;
            let s4 = s2 * s2;
            let t1 = eta_r * eta_r - eta_i * eta_i - s2;
            let a2pb2 = (t1 * t1 + 4.0 * eta_i * eta_i * eta_r * eta_r)
                .max(0.0)
                .sqrt();
            let a = (0.5 * (a2pb2 + t1)).max(0.0).sqrt();
            let term1 = a2pb2 + c2;
            let term2 = 2.0 * c * a;
            let rs = (term1 - term2) / (term1 + term2);
            let term3 = a2pb2 * c2 + s4;
            let term4 = term2 * s2;
            let rp = rs * (term3 - term4) / (term3 + term4);
            0.5 * (rs + rp)
        };
        for (eta, k) in [(0.143f32, 3.98f32), (1.6575, 9.2238), (4.37, 5.2)] {
            for i in 1..=20 {
                let c = i as f32 / 20.0;
                let diff = (conductor_channel(c, eta, k) - moeller(c, eta, k)).abs();
                assert!(diff < 1e-4, "eta {eta} k {k} cos {c}: {diff}");
            }
        }
    }

    #[test]
    fn diffuse_reflectance_matches_numerical_integration() {
        for eta in [1.0f32 / 1.5, 1.0 / 1.33, 1.33, 1.5, 1.9] {
            let n = 4000;
            let mut sum = 0.0f64;
            for i in 0..n {
                let mu = (i as f32 + 0.5) / n as f32;
                sum += (2.0 * mu * dielectric(mu, eta).r) as f64 / n as f64;
            }
            let fit = diffuse_reflectance(eta);
            assert!(
                (fit - sum as f32).abs() < 0.01 * sum as f32 + 1e-3,
                "{eta}: {fit} {sum}"
            );
        }
    }

    #[test]
    fn schlick_endpoints() {
        let r0 = Vec3::new(0.9, 0.5, 0.1);
        assert!((schlick(1.0, r0) - r0).abs().max_element() < 1e-6);
        assert!((schlick(0.0, r0) - Vec3::ONE).abs().max_element() < 1e-6);
    }
}
