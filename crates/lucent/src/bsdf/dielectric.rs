//! Glass and water: exact dielectric Fresnel, refraction with radiance scaled by 1 / eta^2, smooth or rough (GGX, Walter et al.).
//! (Skeleton: eval, sample and pdf to be written.)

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

impl Dielectric {
    #[inline]
    pub fn eval(&self, _wo: Vec3, _wi: Vec3) -> Vec3 {
        Vec3::ZERO
    }

    #[inline]
    pub fn pdf(&self, _wo: Vec3, _wi: Vec3) -> f32 {
        0.0
    }

    #[inline]
    pub fn sample(&self, _wo: Vec3, _u_lobe: f32, _u: Vec2) -> Option<BsdfSample> {
        None
    }

    pub fn is_smooth(&self) -> bool {
        self.alpha_u == 0.0 && self.alpha_v == 0.0
    }
}
