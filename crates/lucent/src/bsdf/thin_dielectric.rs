//! A thin pane of glass (a window), Mitsuba 3's `thindielectric`: the two faces' reflections
//! summed over the bounces inside the pane, R' = R + T² R / (1 - R²) with T = 1 - R (R the exact
//! dielectric Fresnel reflectance at the incidence angle), and the rest passing straight through
//! (wi = -wo, no bending, no radiance scaling: the light leaves into the medium it came from).
//! Both lobes are deltas; either side of the pane behaves the same.

use super::fresnel::{self, reflect_z};
use super::BsdfSample;
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinDielectric {
    /// Relative index of refraction of the pane.
    pub eta: f32,
    pub reflectance: Vec3,
    pub transmittance: Vec3,
}

impl ThinDielectric {
    #[inline]
    pub fn eval(&self, _wo: Vec3, _wi: Vec3) -> Vec3 {
        Vec3::ZERO
    }

    #[inline]
    pub fn pdf(&self, _wo: Vec3, _wi: Vec3) -> f32 {
        0.0
    }

    #[inline]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, _u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let r = self.reflectance_at(wo.z.abs());
        Some(if u_lobe < r {
            BsdfSample {
                wi: reflect_z(wo),
                weight: self.reflectance,
                pdf: r,
                delta: true,
            }
        } else {
            BsdfSample {
                wi: -wo,
                weight: self.transmittance,
                pdf: 1.0 - r,
                delta: true,
            }
        })
    }

    /// R' of the pane at cos θ: the first reflection plus the light that bounces inside and
    /// leaves back toward the viewer.
    #[inline]
    pub fn reflectance_at(&self, cos: f32) -> f32 {
        let r = fresnel::dielectric(cos, self.eta).r;
        if r >= 1.0 {
            return 1.0;
        }
        let t = 1.0 - r;
        r + t * t * r / (1.0 - r * r)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{albedo, sphere_dir};
    use super::super::Bsdf;
    use super::*;

    #[test]
    fn normal_incidence_sums_the_internal_bounces() {
        let pane = ThinDielectric {
            eta: 1.5,
            reflectance: Vec3::ONE,
            transmittance: Vec3::ONE,
        };
        // R = 0.04: R' = 0.04 + 0.96² 0.04 / (1 - 0.04²) = 2R / (1 + R).
        let expected = 2.0 * 0.04 / 1.04;
        assert!((pane.reflectance_at(1.0) - expected).abs() < 1e-6);
        let b = Bsdf::ThinDielectric(pane);
        assert!(b.is_delta() && b.transmits());
        let wo = sphere_dir(0.7, 1.0);
        let t = b.sample(wo, 0.99, Vec2::ZERO).expect("transmission");
        assert!(t.delta && t.wi == -wo && t.weight == Vec3::ONE);
        let r = b
            .sample(-wo, 0.0, Vec2::ZERO)
            .expect("reflection from behind");
        assert!((r.wi - Vec3::new(wo.x, wo.y, -wo.z)).length() < 1e-6);
        // Lossless: every sample carries weight 1.
        assert!((albedo(&b, wo, 1000, 2) - Vec3::ONE).abs().max_element() < 1e-6);
        assert_eq!(b.eval(wo, -wo), Vec3::ZERO);
    }

    #[test]
    fn the_reflected_share_follows_the_probability() {
        let pane = ThinDielectric {
            eta: 1.5,
            reflectance: Vec3::ONE,
            transmittance: Vec3::ONE,
        };
        let wo = sphere_dir(1.2, 0.0);
        let n = 100_000;
        let reflected = (0..n)
            .filter(|i| {
                let u = (*i as f32 + 0.5) / n as f32;
                pane.sample(wo, u, Vec2::ZERO).is_some_and(|s| s.wi.z > 0.0)
            })
            .count() as f32
            / n as f32;
        let r = pane.reflectance_at(wo.z);
        assert!((reflected - r).abs() < 1e-3, "{reflected} {r}");
        // A single face reflects less than the pane.
        assert!(r > fresnel::dielectric(wo.z, 1.5).r);
    }
}
