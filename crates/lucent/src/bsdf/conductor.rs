//! A metal: Fresnel reflectance of a complex index of refraction (or an RGB reflectance), smooth or rough (GGX, visible-normal sampling, anisotropic).
//! (Skeleton: eval, sample and pdf to be written.)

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
