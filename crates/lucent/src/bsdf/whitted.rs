//! The Whitted material's keys read as a BSDF: a weighted mix of Lambert diffuse, a glossy highlight, a mirror and smooth refraction.
//! (Skeleton: eval, sample and pdf to be written.)

use super::BsdfSample;
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WhittedMix {
    /// Lambert albedo: colour x diffuse.
    pub diffuse: Vec3,
    /// Weight of the glossy lobe the Phong highlight becomes, and its GGX roughness.
    pub glossy: f32,
    pub glossy_alpha: f32,
    /// Mirror reflection, tinted.
    pub mirror: Vec3,
    /// Share of light refracted, tinted by `transmission_color`, with the relative index `eta`.
    pub transmission: f32,
    pub transmission_color: Vec3,
    pub eta: f32,
    /// Split the transmitted share by the exact Fresnel reflectance (the material's `fresnel`).
    pub fresnel: bool,
}

impl WhittedMix {
    /// TEMPORARY until the bsdf branch lands: the mapping is its.
    pub fn from_whitted(
        values: &crate::material::SurfaceValues,
        material: &crate::material::Material,
    ) -> WhittedMix {
        WhittedMix {
            diffuse: values.color * values.diffuse,
            glossy: values.specular,
            glossy_alpha: (2.0 / (values.shininess + 2.0)).sqrt().clamp(0.02, 1.0),
            mirror: values.reflection,
            transmission: values.transmission,
            transmission_color: values.color,
            eta: material.ior,
            fresnel: material.fresnel != crate::material::Fresnel::None,
        }
    }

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

    pub fn is_delta(&self) -> bool {
        self.diffuse == Vec3::ZERO && self.glossy == 0.0
    }

    pub fn transmits(&self) -> bool {
        self.transmission > 0.0
    }
}
