//! A thin pane of glass (a window): reflection and straight-through transmission summed over the internal bounces, no bending.
//! (Skeleton: eval, sample and pdf to be written.)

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
    pub fn sample(&self, _wo: Vec3, _u_lobe: f32, _u: Vec2) -> Option<BsdfSample> {
        None
    }
}
