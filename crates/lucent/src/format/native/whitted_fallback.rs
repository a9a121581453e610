//! The Whitted look of a BSDF: the Whitted material keys that make a material written only with
//! `bsdf:` render sensibly with `integrator: whitted` (the table is in docs/scene-format.md,
//! "BSDFs (path tracing)"). Keys written beside `bsdf` win over these, key by key.
//!
//! Whitted shading has a scalar highlight of white light and a mirror ray; a BSDF's colours become
//! the diffuse colour, the mirror's tint or the shadow filter, its GGX roughness a Blinn highlight
//! of exponent n = 2/α² − 2 (the Beckmann / Blinn-Phong correspondence, Walter et al. 2007),
//! clamped to [1, 10000]. Textured numbers stand in by the middle of their range.

use crate::bsdf::model::{ConductorModel, Roughness};
use crate::bsdf::BsdfModel;
use crate::material::{Fresnel, Highlight};
use crate::texture::{ColorSource, ScalarSource};
use glam::Vec3;

/// The Whitted keys a BSDF implies (each as the material's key of the same name; ambient follows
/// diffuse as when it is not written).
#[derive(Clone, Debug, PartialEq)]
pub struct WhittedLook {
    pub color: ColorSource,
    pub diffuse: f32,
    pub specular: f32,
    pub shininess: f32,
    pub highlight: Highlight,
    pub reflection: f32,
    pub reflection_color: ColorSource,
    pub transmission: f32,
    pub ior: f32,
    pub fresnel: Fresnel,
}

impl Default for WhittedLook {
    /// The material keys' own defaults: white, diffuse 1, nothing else.
    fn default() -> Self {
        WhittedLook {
            color: ColorSource::Constant(Vec3::ONE),
            diffuse: 1.0,
            specular: 0.0,
            shininess: 20.0,
            highlight: Highlight::Phong,
            reflection: 0.0,
            reflection_color: ColorSource::Constant(Vec3::ONE),
            transmission: 0.0,
            ior: 1.0,
            fresnel: Fresnel::None,
        }
    }
}

/// A textured number's stand-in: the middle of its range.
fn typical(value: &ScalarSource) -> f32 {
    match value {
        ScalarSource::Constant(v) => *v,
        ScalarSource::Texture(t) => 0.5 * (t.low + t.high),
    }
}

/// The typical α of a rough lobe (the mean of its two directions); None when smooth.
fn typical_alpha(roughness: &Option<Roughness>) -> Option<f32> {
    roughness
        .as_ref()
        .map(|r| 0.5 * (typical(&r.alpha_u) + typical(&r.alpha_v)))
}

/// The Blinn exponent of GGX roughness α: 2/α² − 2, clamped to [1, 10000].
pub fn shininess_of_alpha(alpha: f32) -> f32 {
    if !(alpha > 0.0) {
        return 10000.0;
    }
    (2.0 / (alpha * alpha) - 2.0).clamp(1.0, 10000.0)
}

/// Reflectance at normal incidence of a conductor of complex index eta + i k:
/// ((η − 1)² + k²) / ((η + 1)² + k²) per channel.
pub fn conductor_reflectance(eta: Vec3, k: Vec3) -> Vec3 {
    let k2 = k * k;
    ((eta - Vec3::ONE) * (eta - Vec3::ONE) + k2) / ((eta + Vec3::ONE) * (eta + Vec3::ONE) + k2)
}

/// Reflectance at normal incidence of a dielectric boundary of relative index `eta`.
pub fn dielectric_reflectance(eta: f32) -> f32 {
    ((eta - 1.0) / (eta + 1.0)).powi(2)
}

/// The product of two colours as a tint and a weight: constants multiply; a texture keeps its
/// colours and a constant beside it becomes the weight (its mean), two textures keep the first.
fn tint(a: ColorSource, b: ColorSource) -> (ColorSource, f32) {
    match (a, b) {
        (ColorSource::Constant(x), ColorSource::Constant(y)) => (ColorSource::Constant(x * y), 1.0),
        (ColorSource::Constant(c), texture) | (texture, ColorSource::Constant(c)) => {
            (texture, c.element_sum() / 3.0)
        }
        (texture, _) => (texture, 1.0),
    }
}

/// A glossy highlight for a rough lobe: weight 1 − α/2 (sharper lobes peak higher), Blinn.
fn rough_highlight(look: &mut WhittedLook, alpha: Option<f32>) {
    if let Some(alpha) = alpha {
        look.specular = 1.0 - 0.5 * alpha.clamp(0.0, 1.0);
        look.shininess = shininess_of_alpha(alpha);
        look.highlight = Highlight::Blinn;
    }
}

/// The Whitted keys that render `model` sensibly (see the module docs and the scene format's
/// table).
pub fn whitted_fallback(model: &BsdfModel) -> WhittedLook {
    let mut look = WhittedLook::default();
    match model {
        BsdfModel::Diffuse { reflectance } => look.color = reflectance.clone(),
        BsdfModel::Conductor {
            fresnel,
            tint: conductor_tint,
            roughness,
        } => {
            let normal = match fresnel {
                ConductorModel::Complex {
                    eta: ColorSource::Constant(eta),
                    k: ColorSource::Constant(k),
                } => ColorSource::Constant(conductor_reflectance(*eta, *k)),
                // A textured index: a bright grey mirror.
                ConductorModel::Complex { .. } => ColorSource::Constant(Vec3::splat(0.9)),
                ConductorModel::Reflectance(r) => r.clone(),
            };
            let (color, weight) = tint(normal, conductor_tint.clone());
            look.color = ColorSource::Constant(Vec3::ZERO);
            look.diffuse = 0.0;
            look.reflection = weight;
            look.reflection_color = color;
            rough_highlight(&mut look, typical_alpha(roughness));
        }
        BsdfModel::Dielectric {
            ior,
            roughness,
            reflectance,
            transmittance,
        } => {
            look.color = transmittance.clone();
            look.diffuse = 0.0;
            look.transmission = 1.0;
            look.ior = typical(ior);
            look.fresnel = Fresnel::Exact;
            look.reflection_color = reflectance.clone();
            rough_highlight(&mut look, typical_alpha(roughness));
        }
        BsdfModel::ThinDielectric {
            ior,
            reflectance,
            transmittance,
        } => {
            // A sheet does not bend rays: straight through (ior 1), reflecting what its two faces
            // reflect together at normal incidence, 2R / (1 + R) (interreflections summed).
            let r = dielectric_reflectance(typical(ior));
            let sheet = 2.0 * r / (1.0 + r);
            look.color = transmittance.clone();
            look.diffuse = 0.0;
            look.reflection = sheet;
            look.reflection_color = reflectance.clone();
            look.transmission = 1.0 - sheet;
        }
        BsdfModel::Plastic {
            diffuse,
            specular,
            ior,
            roughness,
            ..
        } => {
            look.color = diffuse.clone();
            match roughness {
                Some(alpha) => {
                    look.specular = 1.0;
                    look.shininess = shininess_of_alpha(typical(alpha));
                    look.highlight = Highlight::Blinn;
                }
                None => {
                    // The smooth coat's mirror: its normal-incidence reflectance (about 0.04).
                    look.reflection = dielectric_reflectance(typical(ior));
                    look.reflection_color = specular.clone();
                }
            }
        }
        BsdfModel::MetallicRoughness {
            base_color,
            metallic,
            alpha,
            transmission,
            ior,
            opacity,
        } => {
            // glTF's material: the base colour diffuse where dielectric, a mirror tinted by it
            // where metallic (fading as it roughens), a Blinn highlight of the GGX α weighted
            // from the dielectric's F0 up to 1 for a metal, thin transmission straight through.
            let metallic = typical(metallic).clamp(0.0, 1.0);
            let alpha = typical(alpha).clamp(0.0, 1.0);
            let transmitted = typical(transmission).clamp(0.0, 1.0) * (1.0 - metallic);
            let coverage = opacity.as_ref().map_or(1.0, |o| typical(o).clamp(0.0, 1.0));
            look.color = base_color.clone();
            look.diffuse = coverage * (1.0 - metallic) * (1.0 - transmitted);
            look.reflection = coverage * metallic * (1.0 - alpha.sqrt());
            look.reflection_color = base_color.clone();
            look.transmission = coverage * transmitted + (1.0 - coverage);
            look.ior = 1.0;
            rough_highlight(&mut look, Some(alpha.max(1e-3)));
            let f0 = dielectric_reflectance(*ior);
            look.specular *= coverage * (f0 + (1.0 - f0) * metallic).max(0.25);
        }
    }
    look
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shininess_follows_the_beckmann_correspondence() {
        // α = 0.5: 2/0.25 − 2 = 6; α = 0.1: 198; α = 1: 0, clamped to 1; smooth: the cap.
        assert!((shininess_of_alpha(0.5) - 6.0).abs() < 1e-5);
        assert!((shininess_of_alpha(0.1) - 198.0).abs() < 1e-2);
        assert_eq!(shininess_of_alpha(1.0), 1.0);
        assert_eq!(shininess_of_alpha(0.001), 10000.0);
        assert_eq!(shininess_of_alpha(0.0), 10000.0);
    }

    #[test]
    fn normal_incidence_reflectances_match_closed_forms() {
        // Glass 1.5: (0.5 / 2.5)² = 0.04. A conductor with k = 0 is a dielectric.
        assert!((dielectric_reflectance(1.5) - 0.04).abs() < 1e-6);
        let r = conductor_reflectance(Vec3::splat(1.5), Vec3::ZERO);
        assert!((r - Vec3::splat(0.04)).abs().max_element() < 1e-6);
        // eta = 1, k = 2: 4 / (4 + 4) = 0.5.
        let r = conductor_reflectance(Vec3::ONE, Vec3::splat(2.0));
        assert!((r - Vec3::splat(0.5)).abs().max_element() < 1e-6);
    }

    #[test]
    fn constant_tints_multiply() {
        let (c, w) = tint(
            ColorSource::Constant(Vec3::new(0.5, 1.0, 1.0)),
            ColorSource::Constant(Vec3::new(1.0, 0.5, 1.0)),
        );
        assert_eq!(
            (c, w),
            (ColorSource::Constant(Vec3::new(0.5, 0.5, 1.0)), 1.0)
        );
    }
}
