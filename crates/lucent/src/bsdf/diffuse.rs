//! Lambert's diffuse reflector: f = reflectance / π on the front side, sampled by the cosine.

use super::BsdfSample;
use crate::light::cosine_direction;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diffuse {
    /// Albedo per channel, in [0, 1].
    pub reflectance: Vec3,
}

impl Diffuse {
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Vec3::ZERO;
        }
        self.reflectance * (FRAC_1_PI * wi.z)
    }

    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        FRAC_1_PI * wi.z
    }

    #[inline]
    pub fn sample(&self, wo: Vec3, _u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = cosine_direction(Vec3::Z, u.x, u.y);
        if wi.z <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: self.reflectance,
            pdf: FRAC_1_PI * wi.z,
            delta: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{albedo, check_reciprocity, check_weights, sphere_dir};
    use super::super::{chi_square, Bsdf};
    use super::*;

    #[test]
    fn white_lambert_keeps_all_light_and_is_reciprocal() {
        let b = Bsdf::Diffuse(Diffuse {
            reflectance: Vec3::ONE,
        });
        for theta in [0.0f32, 0.7, 1.5] {
            let a = albedo(&b, sphere_dir(theta, 0.0), 1000, 1);
            assert!((a - Vec3::ONE).abs().max_element() < 1e-5, "{a}");
            check_weights(&b, sphere_dir(theta, 0.0));
        }
        check_reciprocity(&b);
    }

    #[test]
    fn sampling_fits_the_pdf() {
        let b = Bsdf::Diffuse(Diffuse {
            reflectance: Vec3::splat(0.5),
        });
        chi_square::check(&b, sphere_dir(0.6, 0.0), 200_000, 1, "diffuse");
    }
}
