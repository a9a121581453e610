//! Mitsuba `<bsdf>` plugins as lucent [`BsdfModel`]s: diffuse, conductor / roughconductor,
//! dielectric / roughdielectric, thindielectric, plastic / roughplastic, and twosided around one
//! of them. A bare BSDF is one-sided (Mitsuba's surfaces are black from behind). Rough BSDFs must
//! say `distribution="ggx"`: Mitsuba's default is Beckmann and lucent has GGX only.

use super::params::Plugin;
use super::textures::color;
use super::xml::Element;
use crate::bsdf::model::{ConductorModel, Roughness};
use crate::bsdf::BsdfModel;
use crate::format::LoadError;
use crate::texture::{ColorSource, ScalarSource};
use glam::Vec3;

/// One BSDF as read, with what the native writer needs besides the model.
#[derive(Clone, Debug, PartialEq)]
pub struct BsdfSpec {
    pub model: BsdfModel,
    pub two_sided: bool,
    /// Interior and exterior indices as written (the model holds their ratio).
    pub int_ior: f32,
    pub ext_ior: f32,
    /// `id`, for material names.
    pub id: Option<String>,
}

/// Mitsuba's default BSDF for a shape without one: diffuse, reflectance 0.5.
pub fn default_bsdf() -> BsdfSpec {
    BsdfSpec {
        model: BsdfModel::Diffuse {
            reflectance: ColorSource::Constant(Vec3::splat(0.5)),
        },
        two_sided: false,
        int_ior: 1.0,
        ext_ior: 1.0,
        id: None,
    }
}

/// Reads a `<bsdf>` element (a `<ref>` already followed).
pub fn read(element: &Element, parent: &Plugin) -> Result<BsdfSpec, LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    let id = element.attribute("id").map(str::to_string);
    if element.kind() == "twosided" {
        let inner = plugin.children("bsdf");
        let [inner] = inner.as_slice() else {
            return Err(plugin.error("<bsdf type=\"twosided\"> wraps exactly one <bsdf> (two different sides are not supported)"));
        };
        if inner.element.kind() == "twosided" {
            return Err(plugin
                .context
                .error(inner.written, "twosided inside twosided"));
        }
        let mut spec = read(inner.element, &plugin)?;
        plugin.finish()?;
        spec.two_sided = true;
        spec.id = id.or(spec.id);
        return Ok(spec);
    }
    let (model, int_ior, ext_ior) = model(&plugin)?;
    plugin.finish()?;
    Ok(BsdfSpec {
        model,
        two_sided: false,
        int_ior,
        ext_ior,
        id,
    })
}

fn model(plugin: &Plugin) -> Result<(BsdfModel, f32, f32), LoadError> {
    let kind = plugin.element.kind();
    let rough = kind.starts_with("rough");
    Ok(match kind {
        "diffuse" => (
            BsdfModel::Diffuse {
                reflectance: color(plugin, "reflectance", Vec3::splat(0.5))?,
            },
            1.0,
            1.0,
        ),
        "conductor" | "roughconductor" => {
            let fresnel = conductor_fresnel(plugin)?;
            let roughness = if rough {
                Some(roughness(plugin, true)?)
            } else {
                None
            };
            (
                BsdfModel::Conductor {
                    fresnel,
                    tint: color(plugin, "specular_reflectance", Vec3::ONE)?,
                    roughness,
                },
                1.0,
                1.0,
            )
        }
        "dielectric" | "roughdielectric" | "thindielectric" => {
            let int_ior = ior(plugin, "int_ior", "bk7")?;
            let ext_ior = ior(plugin, "ext_ior", "air")?;
            let reflectance = color(plugin, "specular_reflectance", Vec3::ONE)?;
            let transmittance = color(plugin, "specular_transmittance", Vec3::ONE)?;
            let ratio = ScalarSource::Constant(int_ior / ext_ior);
            let model = if kind == "thindielectric" {
                BsdfModel::ThinDielectric {
                    ior: ratio,
                    reflectance,
                    transmittance,
                }
            } else {
                BsdfModel::Dielectric {
                    ior: ratio,
                    roughness: if rough {
                        Some(roughness(plugin, true)?)
                    } else {
                        None
                    },
                    reflectance,
                    transmittance,
                }
            };
            (model, int_ior, ext_ior)
        }
        "plastic" | "roughplastic" => {
            let int_ior = ior(plugin, "int_ior", "polypropylene")?;
            let ext_ior = ior(plugin, "ext_ior", "air")?;
            let roughness = if rough {
                Some(roughness(plugin, false)?.alpha_u)
            } else {
                None
            };
            (
                BsdfModel::Plastic {
                    diffuse: color(plugin, "diffuse_reflectance", Vec3::splat(0.5))?,
                    specular: color(plugin, "specular_reflectance", Vec3::ONE)?,
                    ior: ScalarSource::Constant(int_ior / ext_ior),
                    roughness,
                    nonlinear: plugin.boolean("nonlinear", false)?,
                },
                int_ior,
                ext_ior,
            )
        }
        other => {
            return Err(plugin.error(format!(
                "unknown bsdf type '{other}': expected diffuse, conductor, roughconductor, dielectric, roughdielectric, thindielectric, plastic, roughplastic or twosided"
            )))
        }
    })
}

/// `distribution` (must be ggx), `alpha` or (anisotropic) `alpha_u`, `alpha_v`; Mitsuba's
/// default alpha is 0.1.
fn roughness(plugin: &Plugin, anisotropic: bool) -> Result<Roughness, LoadError> {
    match plugin.string_opt("distribution")?.map(|s| s.0).as_deref() {
        Some("ggx") => {}
        Some("beckmann") | None => {
            return Err(plugin.error(format!(
                "{}: lucent has the GGX distribution only, and Mitsuba's default is beckmann: write <string name=\"distribution\" value=\"ggx\"/>",
                plugin.describe()
            )))
        }
        Some(other) => return Err(plugin.error(format!("unknown distribution '{other}': expected ggx"))),
    }
    let alpha = plugin.float_opt("alpha")?;
    let (alpha_u, alpha_v) = if anisotropic {
        (plugin.float_opt("alpha_u")?, plugin.float_opt("alpha_v")?)
    } else {
        (None, None)
    };
    let (u, v) = match (alpha, alpha_u, alpha_v) {
        (Some(a), None, None) => (a, a),
        (None, Some(u), Some(v)) => (u, v),
        (None, None, None) => (0.1, 0.1),
        _ => return Err(plugin.error("give either alpha or both alpha_u and alpha_v")),
    };
    if !(u >= 0.0 && v >= 0.0) {
        return Err(plugin.error("alpha must be >= 0"));
    }
    Ok(Roughness {
        alpha_u: ScalarSource::Constant(u),
        alpha_v: ScalarSource::Constant(v),
    })
}

/// `material` (a preset name; "none" is a perfect mirror, Mitsuba's default) or `eta` and `k`.
fn conductor_fresnel(plugin: &Plugin) -> Result<ConductorModel, LoadError> {
    let material = plugin.string_opt("material")?;
    let eta = plugin.get("eta").is_some();
    let k = plugin.get("k").is_some();
    match (material, eta || k) {
        (Some(_), true) => Err(plugin.error("give either material or eta and k, not both")),
        (None, true) => Ok(ConductorModel::Complex {
            eta: color(plugin, "eta", Vec3::ZERO)?,
            k: color(plugin, "k", Vec3::ONE)?,
        }),
        (None, false) => Ok(ConductorModel::Reflectance(ColorSource::Constant(
            Vec3::ONE,
        ))),
        (Some((name, element)), false) => {
            if name == "none" {
                return Ok(ConductorModel::Reflectance(ColorSource::Constant(
                    Vec3::ONE,
                )));
            }
            let Some((eta, k)) = conductor_preset(&name) else {
                return Err(plugin.context.error(element, format!("conductor material '{name}' is not in lucent's table: expected none, Au, Ag, Cu or Al, or give eta and k")));
            };
            Ok(ConductorModel::Complex {
                eta: ColorSource::Constant(eta),
                k: ColorSource::Constant(k),
            })
        }
    }
}

/// RGB complex indices (eta, k) of Mitsuba's named metals: the values its scalar_rgb variant
/// uses ([`crate::bsdf::conductor::preset`]).
fn conductor_preset(name: &str) -> Option<(Vec3, Vec3)> {
    crate::bsdf::conductor::preset(name)
}

/// An index of refraction: a `<float>` or one of Mitsuba's named media (its table).
fn ior(plugin: &Plugin, name: &str, default: &str) -> Result<f32, LoadError> {
    if let Some((super::params::Value::String(text), element)) = plugin.get(name) {
        return named_ior(text).ok_or_else(|| {
            plugin.context.error(element, format!("unknown index of refraction '{text}': expected a number or one of Mitsuba's names (vacuum, air, water, bk7, acrylic glass, polypropylene, diamond, ...)"))
        });
    }
    match plugin.float_opt(name)? {
        Some(v) if v > 0.0 => Ok(v),
        Some(v) => Err(plugin.error(format!("{name} must be > 0, got {v}"))),
        None => Ok(named_ior(default).unwrap_or(1.0)),
    }
}

/// Mitsuba's table of named indices of refraction.
pub fn named_ior(name: &str) -> Option<f32> {
    Some(match name {
        "vacuum" => 1.0,
        "helium" => 1.000036,
        "hydrogen" => 1.000132,
        "air" => 1.000277,
        "carbon dioxide" => 1.00045,
        "water" => 1.3330,
        "acetone" => 1.36,
        "ethanol" => 1.361,
        "carbon tetrachloride" => 1.461,
        "glycerol" => 1.4729,
        "benzene" => 1.501,
        "silicone oil" => 1.52045,
        "bromine" => 1.661,
        "water ice" => 1.31,
        "fused quartz" => 1.458,
        "pyrex" => 1.470,
        "acrylic glass" | "acrylic" => 1.49,
        "polypropylene" => 1.49,
        "bk7" => 1.5046,
        "sodium chloride" => 1.544,
        "amber" => 1.55,
        "pet" => 1.5750,
        "diamond" => 2.419,
        _ => return None,
    })
}
