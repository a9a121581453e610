//! What a scene says about a surface's scattering: a BSDF kind with each parameter a constant or
//! a texture ([`ColorSource`], [`ScalarSource`]). [`BsdfModel::at`] reads the textures at a hit
//! and gives the [`Bsdf`] to sample there. Scene syntax: a material's `bsdf:` key
//! (docs/scene-format.md, "BSDFs"); Mitsuba 3's `<bsdf>` elements map one to one.

use super::conductor::ConductorFresnel;
use super::{Bsdf, Conductor, Dielectric, Diffuse, MetallicRoughness, Plastic, ThinDielectric};
use crate::texture::{ColorSource, ScalarSource, TexturePoint};
use glam::Vec3;

/// GGX roughness α along the surface's two tangent directions (equal: isotropic). α is
/// Mitsuba's `alpha` (about roughness²  in Disney's terms); 0 is smooth.
#[derive(Clone, Debug, PartialEq)]
pub struct Roughness {
    pub alpha_u: ScalarSource,
    pub alpha_v: ScalarSource,
}

impl Roughness {
    pub fn isotropic(alpha: ScalarSource) -> Roughness {
        Roughness {
            alpha_u: alpha.clone(),
            alpha_v: alpha,
        }
    }

    #[inline]
    fn at(roughness: &Option<Roughness>, at: &TexturePoint) -> (f32, f32) {
        match roughness {
            None => (0.0, 0.0),
            Some(r) => (clamp_alpha(r.alpha_u.at(at)), clamp_alpha(r.alpha_v.at(at))),
        }
    }
}

/// Rough lobes below this α are numerically a mirror; textures may dip there.
const MIN_ALPHA: f32 = 1e-4;

#[inline]
fn clamp_alpha(alpha: f32) -> f32 {
    if alpha > MIN_ALPHA {
        alpha.min(1.0)
    } else {
        MIN_ALPHA
    }
}

/// A conductor's Fresnel term as written: a complex index per channel, or a reflectance.
#[derive(Clone, Debug, PartialEq)]
pub enum ConductorModel {
    Complex { eta: ColorSource, k: ColorSource },
    Reflectance(ColorSource),
}

#[derive(Clone, Debug, PartialEq)]
pub enum BsdfModel {
    Diffuse {
        reflectance: ColorSource,
    },
    Conductor {
        fresnel: ConductorModel,
        tint: ColorSource,
        /// None: a smooth mirror.
        roughness: Option<Roughness>,
    },
    Dielectric {
        /// Interior over exterior index.
        ior: ScalarSource,
        roughness: Option<Roughness>,
        reflectance: ColorSource,
        transmittance: ColorSource,
    },
    ThinDielectric {
        ior: ScalarSource,
        reflectance: ColorSource,
        transmittance: ColorSource,
    },
    Plastic {
        diffuse: ColorSource,
        specular: ColorSource,
        ior: ScalarSource,
        /// None: a smooth coat (isotropic only, as in Mitsuba).
        roughness: Option<ScalarSource>,
        nonlinear: bool,
    },
    /// glTF 2.0's metallic-roughness material ([`MetallicRoughness`]).
    MetallicRoughness {
        base_color: ColorSource,
        metallic: ScalarSource,
        /// GGX α (glTF's roughness squared).
        alpha: ScalarSource,
        transmission: ScalarSource,
        /// The dielectric index of refraction (KHR_materials_ior; 1.5 by default).
        ior: f32,
        /// Alpha coverage; None is opaque.
        opacity: Option<ScalarSource>,
    },
}

impl BsdfModel {
    /// The BSDF at a hit, its textures read at `at`.
    pub fn at(&self, at: &TexturePoint) -> Bsdf {
        match self {
            BsdfModel::Diffuse { reflectance } => Bsdf::Diffuse(Diffuse {
                reflectance: reflectance.at(at).clamp(Vec3::ZERO, Vec3::ONE),
            }),
            BsdfModel::Conductor {
                fresnel,
                tint,
                roughness,
            } => {
                let (alpha_u, alpha_v) = Roughness::at(roughness, at);
                let fresnel = match fresnel {
                    ConductorModel::Complex { eta, k } => ConductorFresnel::Complex {
                        eta: eta.at(at),
                        k: k.at(at),
                    },
                    ConductorModel::Reflectance(r) => {
                        ConductorFresnel::Reflectance(r.at(at).clamp(Vec3::ZERO, Vec3::ONE))
                    }
                };
                Bsdf::Conductor(Conductor {
                    fresnel,
                    tint: tint.at(at),
                    alpha_u,
                    alpha_v,
                })
            }
            BsdfModel::Dielectric {
                ior,
                roughness,
                reflectance,
                transmittance,
            } => {
                let (alpha_u, alpha_v) = Roughness::at(roughness, at);
                Bsdf::Dielectric(Dielectric {
                    eta: positive_ior(ior.at(at)),
                    alpha_u,
                    alpha_v,
                    reflectance: reflectance.at(at),
                    transmittance: transmittance.at(at),
                })
            }
            BsdfModel::ThinDielectric {
                ior,
                reflectance,
                transmittance,
            } => Bsdf::ThinDielectric(ThinDielectric {
                eta: positive_ior(ior.at(at)),
                reflectance: reflectance.at(at),
                transmittance: transmittance.at(at),
            }),
            BsdfModel::Plastic {
                diffuse,
                specular,
                ior,
                roughness,
                nonlinear,
            } => Bsdf::Plastic(Plastic {
                diffuse: diffuse.at(at).clamp(Vec3::ZERO, Vec3::ONE),
                specular: specular.at(at),
                eta: positive_ior(ior.at(at)),
                alpha: roughness.as_ref().map_or(0.0, |r| clamp_alpha(r.at(at))),
                nonlinear: *nonlinear,
            }),
            BsdfModel::MetallicRoughness {
                base_color,
                metallic,
                alpha,
                transmission,
                ior,
                opacity,
            } => {
                let ior = positive_ior(*ior);
                Bsdf::MetallicRoughness(MetallicRoughness {
                    base_color: base_color.at(at).clamp(Vec3::ZERO, Vec3::ONE),
                    metallic: metallic.at(at).clamp(0.0, 1.0),
                    alpha: clamp_alpha(alpha.at(at)),
                    transmission: transmission.at(at).clamp(0.0, 1.0),
                    f0: ((ior - 1.0) / (ior + 1.0)).powi(2),
                    opacity: opacity.as_ref().map_or(1.0, |o| o.at(at).clamp(0.0, 1.0)),
                })
            }
        }
    }

    /// No parameter is a texture: the BSDF is the same at every point, and [`BsdfModel::at`]
    /// reads nothing of the point it is given (the path tracer then skips working one out).
    pub fn is_constant(&self) -> bool {
        let c = |c: &ColorSource| matches!(c, ColorSource::Constant(_));
        let s = |s: &ScalarSource| matches!(s, ScalarSource::Constant(_));
        let r = |r: &Option<Roughness>| r.as_ref().is_none_or(|r| s(&r.alpha_u) && s(&r.alpha_v));
        match self {
            BsdfModel::Diffuse { reflectance } => c(reflectance),
            BsdfModel::Conductor {
                fresnel,
                tint,
                roughness,
            } => {
                c(tint)
                    && r(roughness)
                    && match fresnel {
                        ConductorModel::Complex { eta, k } => c(eta) && c(k),
                        ConductorModel::Reflectance(reflectance) => c(reflectance),
                    }
            }
            BsdfModel::Dielectric {
                ior,
                roughness,
                reflectance,
                transmittance,
            } => s(ior) && r(roughness) && c(reflectance) && c(transmittance),
            BsdfModel::ThinDielectric {
                ior,
                reflectance,
                transmittance,
            } => s(ior) && c(reflectance) && c(transmittance),
            BsdfModel::Plastic {
                diffuse,
                specular,
                ior,
                roughness,
                ..
            } => c(diffuse) && c(specular) && s(ior) && roughness.as_ref().is_none_or(s),
            BsdfModel::MetallicRoughness {
                base_color,
                metallic,
                alpha,
                transmission,
                opacity,
                ..
            } => {
                c(base_color)
                    && s(metallic)
                    && s(alpha)
                    && s(transmission)
                    && opacity.as_ref().is_none_or(s)
            }
        }
    }

    /// The alpha coverage (glTF's MASK and BLEND: the metallic-roughness opacity), where the
    /// surface has one: where it is 0 the surface is not there for any ray of the path tracer.
    pub fn coverage(&self) -> Option<&ScalarSource> {
        match self {
            BsdfModel::MetallicRoughness { opacity, .. } => opacity.as_ref(),
            _ => None,
        }
    }

    /// Light passes through this surface (dielectrics): the path tracer never turns its frame.
    pub fn transmits(&self) -> bool {
        match self {
            BsdfModel::Dielectric { .. } | BsdfModel::ThinDielectric { .. } => true,
            BsdfModel::MetallicRoughness {
                transmission,
                opacity,
                ..
            } => opacity.is_some() || *transmission != ScalarSource::Constant(0.0),
            _ => false,
        }
    }
}

/// An index of 1 is no boundary; a texture may give nonsense below it only by mistake.
#[inline]
fn positive_ior(ior: f32) -> f32 {
    if ior > 0.0 {
        ior
    } else {
        1.0
    }
}
