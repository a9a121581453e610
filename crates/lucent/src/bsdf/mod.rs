//! BSDFs: how a surface scatters light, for the path tracer. A [`Bsdf`] is one surface's
//! scattering at one hit, its parameters already read from the material's textures
//! ([`model::BsdfModel::at`]); a closed enum dispatched with `match`, one file per kind.
//!
//! Conventions (as in pbrt-v4 and Mitsuba 3): directions are unit vectors in the local shading
//! frame, z along the shading normal on the surface's front (outer) side; `wo` points toward
//! the viewer (where the path came from), `wi` toward the light (where it goes next).
//! [`Bsdf::eval`] returns f(wo, wi) |cos θi| (the cosine included), [`Bsdf::pdf`] the solid-
//! angle density [`Bsdf::sample`] draws `wi` with, and a sample's `weight` is
//! f |cos θi| / pdf. Transmission into a denser medium scales radiance by 1 / η² (radiance
//! transport, camera paths). Delta lobes (smooth mirrors and glass) are only reached by
//! sampling: `eval` and `pdf` are 0 for them.
//!
//! Whether a surface is lit from behind is the material's `two_sided` flag: the integrator turns
//! the frame of a two-sided opaque surface toward the viewer; a transmitting BSDF sees both sides.

pub mod conductor;
pub mod dielectric;
pub mod diffuse;
pub mod fresnel;
pub mod metallic_roughness;
pub mod microfacet;
pub mod model;
pub mod plastic;
pub mod thin_dielectric;
pub mod whitted;

pub use conductor::Conductor;
pub use dielectric::Dielectric;
pub use diffuse::Diffuse;
pub use metallic_roughness::MetallicRoughness;
pub use model::BsdfModel;
pub use plastic::Plastic;
pub use thin_dielectric::ThinDielectric;
pub use whitted::WhittedMix;

use glam::{Vec2, Vec3};

/// One sampled direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// Toward the light, local frame.
    pub wi: Vec3,
    /// f(wo, wi) |cos θi| / pdf.
    pub weight: Vec3,
    /// Solid-angle density of `wi` (for delta lobes, the discrete probability of the lobe).
    pub pdf: f32,
    /// Drawn from a delta lobe: no light sampling can reach it, MIS does not apply.
    pub delta: bool,
}

/// One surface's scattering at one hit, parameters evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bsdf {
    Diffuse(Diffuse),
    Conductor(Conductor),
    Dielectric(Dielectric),
    ThinDielectric(ThinDielectric),
    Plastic(Plastic),
    /// glTF 2.0's metallic-roughness material.
    MetallicRoughness(MetallicRoughness),
    /// The Whitted material's keys as a plausible BSDF (every classic scene renders in path mode).
    Whitted(WhittedMix),
}

impl Bsdf {
    /// f(wo, wi) |cos θi|; 0 for delta lobes.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self {
            Bsdf::Diffuse(b) => b.eval(wo, wi),
            Bsdf::Conductor(b) => b.eval(wo, wi),
            Bsdf::Dielectric(b) => b.eval(wo, wi),
            Bsdf::ThinDielectric(b) => b.eval(wo, wi),
            Bsdf::Plastic(b) => b.eval(wo, wi),
            Bsdf::MetallicRoughness(b) => b.eval(wo, wi),
            Bsdf::Whitted(b) => b.eval(wo, wi),
        }
    }

    /// The density `sample` gives `wi` (solid angle); 0 for delta lobes.
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            Bsdf::Diffuse(b) => b.pdf(wo, wi),
            Bsdf::Conductor(b) => b.pdf(wo, wi),
            Bsdf::Dielectric(b) => b.pdf(wo, wi),
            Bsdf::ThinDielectric(b) => b.pdf(wo, wi),
            Bsdf::Plastic(b) => b.pdf(wo, wi),
            Bsdf::MetallicRoughness(b) => b.pdf(wo, wi),
            Bsdf::Whitted(b) => b.pdf(wo, wi),
        }
    }

    /// A direction from `u_lobe` (choosing among lobes) and `u` (within the lobe), all in [0, 1).
    #[inline]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        match self {
            Bsdf::Diffuse(b) => b.sample(wo, u_lobe, u),
            Bsdf::Conductor(b) => b.sample(wo, u_lobe, u),
            Bsdf::Dielectric(b) => b.sample(wo, u_lobe, u),
            Bsdf::ThinDielectric(b) => b.sample(wo, u_lobe, u),
            Bsdf::Plastic(b) => b.sample(wo, u_lobe, u),
            Bsdf::MetallicRoughness(b) => b.sample(wo, u_lobe, u),
            Bsdf::Whitted(b) => b.sample(wo, u_lobe, u),
        }
    }

    /// Every lobe is a delta (smooth mirror or glass): light sampling is useless here.
    #[inline]
    pub fn is_delta(&self) -> bool {
        match self {
            Bsdf::Diffuse(_) => false,
            Bsdf::Conductor(b) => b.is_smooth(),
            Bsdf::Dielectric(b) => b.is_smooth(),
            Bsdf::ThinDielectric(_) => true,
            Bsdf::Plastic(_) => false,
            Bsdf::MetallicRoughness(b) => b.is_delta(),
            Bsdf::Whitted(b) => b.is_delta(),
        }
    }

    /// Rough with different α along the frame's two tangents: the orientation of the frame's x
    /// axis matters (the integrator then builds it from the surface's dP/du).
    #[inline]
    pub fn is_anisotropic(&self) -> bool {
        match self {
            Bsdf::Conductor(b) => b.alpha_u != b.alpha_v,
            Bsdf::Dielectric(b) => b.alpha_u != b.alpha_v,
            _ => false,
        }
    }

    /// What a refraction from `wo` multiplies radiance by, (η_i / η_t)² (camera paths carry
    /// radiance: [`Dielectric`] and the Whitted mix's refraction scale by it); 1 for a BSDF that
    /// does not. The path tracer divides its Russian roulette's throughput by it, as Mitsuba 3
    /// and pbrt-v4 do, so a path inside glass is not killed for the scaling alone.
    #[inline]
    pub fn refraction_scale(&self, wo: Vec3) -> f32 {
        let eta = match self {
            Bsdf::Dielectric(b) => b.eta,
            Bsdf::Whitted(b) => b.eta,
            _ => return 1.0,
        };
        let eta_ti = if wo.z >= 0.0 { 1.0 / eta } else { eta };
        eta_ti * eta_ti
    }

    /// Light passes through (both sides of the surface matter; never turned to the viewer).
    #[inline]
    pub fn transmits(&self) -> bool {
        match self {
            Bsdf::Dielectric(_) | Bsdf::ThinDielectric(_) => true,
            Bsdf::Whitted(b) => b.transmits(),
            Bsdf::MetallicRoughness(b) => b.transmits(),
            _ => false,
        }
    }
}

/// cos θ of a local direction.
#[inline]
pub fn cos_theta(w: Vec3) -> f32 {
    w.z
}

/// Both directions on the same side of the surface (a reflection).
#[inline]
pub fn same_hemisphere(a: Vec3, b: Vec3) -> bool {
    a.z * b.z > 0.0
}

#[cfg(test)]
mod chi_square;
#[cfg(test)]
mod test_support;
