//! Plastic: a diffuse base under a dielectric coat, smooth or rough.
//! (Skeleton: eval, sample and pdf to be written.)

use super::BsdfSample;
use glam::{Vec2, Vec3};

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
}
