//! The loader's BSDF part: a material's `bsdf` key ([`BsdfSpec`]) into the [`BsdfModel`] the path
//! tracer samples. Checks what serde cannot: which of a conductor's preset, index and reflectance
//! is given, preset names, and the `range` of textured roughness and indices. Indices become the
//! ratio interior / exterior the BSDFs take.

use super::loader::Loader;
use super::spec::{AlphaSpec, AlphaValue, BsdfSpec, ConductorSpec, IorValue, UnitValue};
use super::values::Located;
use crate::bsdf::model::{ConductorModel, Roughness};
use crate::bsdf::BsdfModel;
use crate::format::LoadError;
use crate::suggest::did_you_mean;
use crate::texture::{ColorSource, ScalarSource};
use glam::Vec3;

/// A named metal's (eta, k): Mitsuba 3's values for its presets ([`crate::bsdf::conductor`]).
fn preset(name: &str) -> Option<(Vec3, Vec3)> {
    crate::bsdf::conductor::preset(name)
}

fn preset_names() -> Vec<&'static str> {
    crate::bsdf::conductor::PRESET_NAMES.to_vec()
}

impl Loader {
    /// The BSDF model a `bsdf` key describes.
    pub(super) fn bsdf_model(
        &mut self,
        spec: &Located<BsdfSpec>,
        file: usize,
    ) -> Result<BsdfModel, LoadError> {
        Ok(match &spec.value {
            BsdfSpec::Diffuse(d) => BsdfModel::Diffuse {
                reflectance: self.color_source(&d.reflectance, file, false)?,
            },
            BsdfSpec::Conductor(c) => BsdfModel::Conductor {
                fresnel: self.conductor_fresnel(c, file)?,
                tint: self.color_source(&c.tint, file, false)?,
                roughness: self.roughness(&c.alpha, file)?,
            },
            BsdfSpec::Dielectric(d) => BsdfModel::Dielectric {
                ior: self.ior_ratio(&d.ior, d.exterior_ior.0, file)?,
                roughness: self.roughness(&d.alpha, file)?,
                reflectance: self.color_source(&d.reflectance, file, false)?,
                transmittance: self.color_source(&d.transmittance, file, false)?,
            },
            BsdfSpec::ThinDielectric(d) => BsdfModel::ThinDielectric {
                ior: self.ior_ratio(&d.ior, d.exterior_ior.0, file)?,
                reflectance: self.color_source(&d.reflectance, file, false)?,
                transmittance: self.color_source(&d.transmittance, file, false)?,
            },
            BsdfSpec::Plastic(p) => BsdfModel::Plastic {
                diffuse: self.color_source(&p.diffuse, file, false)?,
                specular: self.color_source(&p.specular, file, false)?,
                ior: self.ior_ratio(&p.ior, p.exterior_ior.0, file)?,
                roughness: match &p.alpha {
                    Some(alpha) => Some(self.alpha(alpha, &alpha.value, file)?),
                    None => None,
                },
                nonlinear: p.nonlinear,
            },
            BsdfSpec::MetallicRoughness(m) => BsdfModel::MetallicRoughness {
                base_color: self.color_source(&m.base_color, file, false)?,
                metallic: self.unit(&m.metallic, file)?,
                alpha: self.alpha(&m.alpha, &m.alpha.value, file)?,
                transmission: self.unit(&m.transmission, file)?,
                ior: m.ior.0,
                opacity: match &m.opacity {
                    Some(o) => Some(self.unit(o, file)?),
                    None => None,
                },
            },
        })
    }

    /// A fraction; a texture's `range` must lie in [0, 1].
    fn unit(&mut self, at: &Located<UnitValue>, file: usize) -> Result<ScalarSource, LoadError> {
        let value = Located {
            value: at.value.0.clone(),
            line: at.line,
            column: at.column,
        };
        let source = self.scalar_source(&value, file)?;
        if let ScalarSource::Texture(t) = &source {
            if ![t.low, t.high].iter().all(|v| (0.0..=1.0).contains(v)) {
                return Err(self.sources[file].error_at(
                    at,
                    format!(
                        "this texture's range must lie in [0, 1], it is [{}, {}]",
                        t.low, t.high
                    ),
                ));
            }
        }
        Ok(source)
    }

    /// Exactly one of `preset`, `eta` with `k`, or `reflectance` (default: a perfect mirror).
    fn conductor_fresnel(
        &mut self,
        spec: &ConductorSpec,
        file: usize,
    ) -> Result<ConductorModel, LoadError> {
        let source = &self.sources[file];
        let both = |second: &str, first: &str| {
            format!("a conductor takes one of `preset`, `eta` and `k`, or `reflectance`; this one has `{first}` and `{second}`")
        };
        match (&spec.preset, &spec.eta, &spec.k, &spec.reflectance) {
            (Some(_), Some(key), _, _) | (Some(_), None, Some(key), _) => {
                let second = if spec.eta.is_some() { "eta" } else { "k" };
                Err(source.error_at(key, both(second, "preset")))
            }
            (Some(_), None, None, Some(key)) => {
                Err(source.error_at(key, both("reflectance", "preset")))
            }
            (None, Some(_), _, Some(key)) | (None, None, Some(_), Some(key)) => {
                let first = if spec.eta.is_some() { "eta" } else { "k" };
                Err(source.error_at(key, both("reflectance", first)))
            }
            (None, Some(key), None, None) => Err(source.error_at(
                key,
                "a conductor's `eta` needs its `k` (the complex index eta + i k)".into(),
            )),
            (None, None, Some(key), None) => Err(source.error_at(
                key,
                "a conductor's `k` needs its `eta` (the complex index eta + i k)".into(),
            )),
            (Some(name), None, None, None) => match preset(&name.value) {
                Some((eta, k)) => Ok(ConductorModel::Complex {
                    eta: ColorSource::Constant(eta),
                    k: ColorSource::Constant(k),
                }),
                None => {
                    let names = preset_names();
                    Err(source.error_at(
                        name,
                        format!(
                            "unknown conductor preset `{}`{}; presets: {}",
                            name.value,
                            did_you_mean(&name.value, &names),
                            names.join(", ")
                        ),
                    ))
                }
            },
            (None, Some(eta), Some(k), None) => Ok(ConductorModel::Complex {
                eta: self.color_source(eta, file, false)?,
                k: self.color_source(k, file, false)?,
            }),
            (None, None, None, Some(reflectance)) => Ok(ConductorModel::Reflectance(
                self.color_source(reflectance, file, false)?,
            )),
            (None, None, None, None) => Ok(ConductorModel::Reflectance(ColorSource::Constant(
                Vec3::ONE,
            ))),
        }
    }

    fn roughness(
        &mut self,
        alpha: &Option<Located<AlphaSpec>>,
        file: usize,
    ) -> Result<Option<Roughness>, LoadError> {
        let Some(alpha) = alpha else {
            return Ok(None);
        };
        Ok(Some(match &alpha.value {
            AlphaSpec::Isotropic(a) => Roughness::isotropic(self.alpha(alpha, a, file)?),
            AlphaSpec::Anisotropic([u, v]) => Roughness {
                alpha_u: self.alpha(alpha, u, file)?,
                alpha_v: self.alpha(alpha, v, file)?,
            },
        }))
    }

    /// One roughness value; a texture's `range` must lie in [0, 1] (reported at `at`).
    fn alpha<T>(
        &mut self,
        at: &Located<T>,
        alpha: &AlphaValue,
        file: usize,
    ) -> Result<ScalarSource, LoadError> {
        let value = Located {
            value: alpha.0.clone(),
            line: at.line,
            column: at.column,
        };
        let source = self.scalar_source(&value, file)?;
        if let ScalarSource::Texture(t) = &source {
            if ![t.low, t.high].iter().all(|v| (0.0..=1.0).contains(v)) {
                return Err(self.sources[file].error_at(
                    at,
                    format!(
                        "a roughness texture's range must lie in [0, 1], this one is [{}, {}]",
                        t.low, t.high
                    ),
                ));
            }
        }
        Ok(source)
    }

    /// interior / exterior; a texture's `range` must be above 0 and is divided through.
    fn ior_ratio(
        &mut self,
        ior: &Located<IorValue>,
        exterior: f32,
        file: usize,
    ) -> Result<ScalarSource, LoadError> {
        let value = Located {
            value: ior.value.0.clone(),
            line: ior.line,
            column: ior.column,
        };
        Ok(match self.scalar_source(&value, file)? {
            ScalarSource::Constant(v) => ScalarSource::Constant(v / exterior),
            ScalarSource::Texture(mut t) => {
                if !(t.low > 0.0 && t.high > 0.0) {
                    return Err(self.sources[file].error_at(
                        ior,
                        format!(
                            "an index-of-refraction texture needs a range above 0 (`range: [1.3, 1.6]`), this one is [{}, {}]",
                            t.low, t.high
                        ),
                    ));
                }
                t.low /= exterior;
                t.high /= exterior;
                ScalarSource::Texture(t)
            }
        })
    }
}
