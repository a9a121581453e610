//! A material's `bsdf` key: the path tracer's description of a surface, a mapping with one kind
//! key (`diffuse`, `conductor`, `dielectric`, `thin_dielectric`, `plastic`) whose value holds the
//! kind's parameters, each colour or number a constant or a texture. Ranges are checked while
//! reading (roughness α in [0, 1], indices of refraction above 0), so a bad value is reported at
//! its own line and column. Meaning: docs/scene-format.md, "BSDFs (path tracing)".

use super::super::values::{Color, Located, Positive};
use super::textures::{ColorValue, ScalarValue, TextureSpec};
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, value::MapAccessDeserializer, value::SeqAccessDeserializer, Deserializer};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;

fn constant_color(value: f32) -> Located<ColorValue> {
    Located {
        value: ColorValue::Constant(Color([value; 3])),
        line: 0,
        column: 0,
    }
}

fn white() -> Located<ColorValue> {
    constant_color(1.0)
}

fn grey() -> Located<ColorValue> {
    constant_color(0.5)
}

fn unit_ior() -> Positive {
    Positive(1.0)
}

fn constant_ior(value: f32) -> Located<IorValue> {
    Located {
        value: IorValue(ScalarValue::Constant(value)),
        line: 0,
        column: 0,
    }
}

fn glass_ior() -> Located<IorValue> {
    constant_ior(1.5)
}

fn plastic_ior() -> Located<IorValue> {
    constant_ior(1.49)
}

/// A number passing `valid` (described as `what`) or a texture.
struct BoundedScalar {
    what: &'static str,
    valid: fn(f32) -> bool,
}

impl<'de> de::Visitor<'de> for BoundedScalar {
    type Value = ScalarValue;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "{} or a texture (a mapping with a pattern key)",
            self.what
        )
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScalarValue, E> {
        let v = v as f32;
        if v.is_finite() && (self.valid)(v) {
            Ok(ScalarValue::Constant(v))
        } else {
            Err(E::custom(format!("expected {}, found {v}", self.what)))
        }
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScalarValue, E> {
        self.visit_f64(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<ScalarValue, E> {
        self.visit_f64(v as f64)
    }
    fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<ScalarValue, A::Error> {
        TextureSpec::deserialize(MapAccessDeserializer::new(map))
            .map(|t| ScalarValue::Texture(Box::new(t)))
    }
}

/// GGX roughness α: a number from 0 (smooth) to 1, or a texture (its `range` within [0, 1]).
#[derive(Clone, Debug)]
pub struct AlphaValue(pub ScalarValue);

impl<'de> Deserialize<'de> for AlphaValue {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer
            .deserialize_any(BoundedScalar {
                what: "a roughness alpha from 0 to 1",
                valid: |v| (0.0..=1.0).contains(&v),
            })
            .map(AlphaValue)
    }
}

impl JsonSchema for AlphaValue {
    fn schema_name() -> Cow<'static, str> {
        "AlphaValue".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let texture = generator.subschema_for::<TextureSpec>();
        json_schema!({
            "description": "GGX roughness alpha from 0 (smooth) to 1, or a texture.",
            "oneOf": [{"type": "number", "minimum": 0, "maximum": 1}, texture]
        })
    }
}

/// A fraction from 0 to 1 (metallic, transmission, opacity), or a texture (its `range` within
/// [0, 1]).
#[derive(Clone, Debug)]
pub struct UnitValue(pub ScalarValue);

impl<'de> Deserialize<'de> for UnitValue {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer
            .deserialize_any(BoundedScalar {
                what: "a number from 0 to 1",
                valid: |v| (0.0..=1.0).contains(&v),
            })
            .map(UnitValue)
    }
}

impl JsonSchema for UnitValue {
    fn schema_name() -> Cow<'static, str> {
        "UnitValue".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let texture = generator.subschema_for::<TextureSpec>();
        json_schema!({
            "description": "A number from 0 to 1, or a texture.",
            "oneOf": [{"type": "number", "minimum": 0, "maximum": 1}, texture]
        })
    }
}

fn unit(value: f32) -> Located<UnitValue> {
    Located {
        value: UnitValue(ScalarValue::Constant(value)),
        line: 0,
        column: 0,
    }
}

fn unit_one() -> Located<UnitValue> {
    unit(1.0)
}

fn unit_zero() -> Located<UnitValue> {
    unit(0.0)
}

fn alpha_one() -> Located<AlphaValue> {
    Located {
        value: AlphaValue(ScalarValue::Constant(1.0)),
        line: 0,
        column: 0,
    }
}

fn gltf_ior() -> Positive {
    Positive(1.5)
}

/// An index of refraction: a number above 0 or a texture (its `range` above 0).
#[derive(Clone, Debug)]
pub struct IorValue(pub ScalarValue);

impl<'de> Deserialize<'de> for IorValue {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer
            .deserialize_any(BoundedScalar {
                what: "an index of refraction above 0",
                valid: |v| v > 0.0,
            })
            .map(IorValue)
    }
}

impl JsonSchema for IorValue {
    fn schema_name() -> Cow<'static, str> {
        "IorValue".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let texture = generator.subschema_for::<TextureSpec>();
        json_schema!({
            "description": "An index of refraction above 0, or a texture.",
            "oneOf": [{"type": "number", "exclusiveMinimum": 0}, texture]
        })
    }
}

/// Roughness along the surface's two tangent directions: one α (isotropic) or `[u, v]`.
#[derive(Clone, Debug)]
pub enum AlphaSpec {
    Isotropic(AlphaValue),
    Anisotropic([AlphaValue; 2]),
}

impl<'de> Deserialize<'de> for AlphaSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = AlphaSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a roughness alpha from 0 to 1, a texture, or [alpha_u, alpha_v] (anisotropic)",
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<AlphaSpec, E> {
                let value = AlphaValue::deserialize(de::value::F64Deserializer::<E>::new(v))?;
                Ok(AlphaSpec::Isotropic(value))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<AlphaSpec, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<AlphaSpec, E> {
                self.visit_f64(v as f64)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<AlphaSpec, A::Error> {
                AlphaValue::deserialize(MapAccessDeserializer::new(map)).map(AlphaSpec::Isotropic)
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<AlphaSpec, A::Error> {
                <[AlphaValue; 2]>::deserialize(SeqAccessDeserializer::new(seq))
                    .map(AlphaSpec::Anisotropic)
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl JsonSchema for AlphaSpec {
    fn schema_name() -> Cow<'static, str> {
        "AlphaSpec".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let alpha = generator.subschema_for::<AlphaValue>();
        json_schema!({
            "description": "GGX roughness alpha in [0, 1] (isotropic) or [alpha_u, alpha_v] (anisotropic).",
            "oneOf": [alpha, {"type": "array", "items": alpha, "minItems": 2, "maxItems": 2}]
        })
    }
}

/// The path tracer's BSDF of a material: one kind key.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum BsdfSpec {
    /// Lambert diffuse reflection.
    Diffuse(DiffuseSpec),
    /// A metal: smooth mirror or rough (GGX) reflection with a conductor's Fresnel term.
    Conductor(ConductorSpec),
    /// A boundary into a transparent solid (glass, water): reflection and refraction.
    Dielectric(DielectricSpec),
    /// A thin transparent sheet (a window pane): reflection and straight-through transmission.
    ThinDielectric(ThinDielectricSpec),
    /// A diffuse base under a dielectric coat (plastic, paint).
    Plastic(PlasticSpec),
    /// glTF 2.0's metallic-roughness material: a diffuse base under a GGX coat, blended with
    /// a metal of the base colour.
    MetallicRoughness(MetallicRoughnessSpec),
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DiffuseSpec {
    /// Albedo, a colour or texture in [0, 1]. Default [0.5, 0.5, 0.5].
    #[serde(default = "grey")]
    pub reflectance: Located<ColorValue>,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConductorSpec {
    /// A named metal's complex index: gold, silver, copper, aluminium (or Au, Ag, Cu, Al).
    pub preset: Option<Located<String>>,
    /// Real part of the complex index of refraction per channel (with `k`).
    pub eta: Option<Located<ColorValue>>,
    /// Imaginary part (extinction coefficient) per channel (with `eta`).
    pub k: Option<Located<ColorValue>>,
    /// Reflectance at normal incidence instead of an index. Default [1, 1, 1] (a perfect mirror).
    pub reflectance: Option<Located<ColorValue>>,
    /// Multiplies the Fresnel reflectance. Default [1, 1, 1].
    #[serde(default = "white")]
    pub tint: Located<ColorValue>,
    /// GGX roughness; absent: a smooth mirror.
    pub alpha: Option<Located<AlphaSpec>>,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DielectricSpec {
    /// Index of refraction of the inside. Default 1.5.
    #[serde(default = "glass_ior")]
    pub ior: Located<IorValue>,
    /// Index of refraction of the outside. Default 1.
    #[serde(default = "unit_ior")]
    pub exterior_ior: Positive,
    /// GGX roughness; absent: smooth.
    pub alpha: Option<Located<AlphaSpec>>,
    /// Multiplies reflected light. Default [1, 1, 1].
    #[serde(default = "white")]
    pub reflectance: Located<ColorValue>,
    /// Multiplies refracted light. Default [1, 1, 1].
    #[serde(default = "white")]
    pub transmittance: Located<ColorValue>,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ThinDielectricSpec {
    /// Index of refraction of the sheet. Default 1.5.
    #[serde(default = "glass_ior")]
    pub ior: Located<IorValue>,
    /// Index of refraction around it. Default 1.
    #[serde(default = "unit_ior")]
    pub exterior_ior: Positive,
    /// Multiplies reflected light. Default [1, 1, 1].
    #[serde(default = "white")]
    pub reflectance: Located<ColorValue>,
    /// Multiplies transmitted light. Default [1, 1, 1].
    #[serde(default = "white")]
    pub transmittance: Located<ColorValue>,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlasticSpec {
    /// Albedo of the diffuse base, in [0, 1]. Default [0.5, 0.5, 0.5].
    #[serde(default = "grey")]
    pub diffuse: Located<ColorValue>,
    /// Multiplies the coat's reflection. Default [1, 1, 1].
    #[serde(default = "white")]
    pub specular: Located<ColorValue>,
    /// Index of refraction of the coat. Default 1.49 (polypropylene).
    #[serde(default = "plastic_ior")]
    pub ior: Located<IorValue>,
    /// Index of refraction of the outside. Default 1.
    #[serde(default = "unit_ior")]
    pub exterior_ior: Positive,
    /// GGX roughness of the coat (one number: isotropic); absent: smooth.
    pub alpha: Option<Located<AlphaValue>>,
    /// Mitsuba's nonlinear: account for the colour shift of light bouncing inside the coat.
    /// Default false.
    #[serde(default)]
    pub nonlinear: bool,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MetallicRoughnessSpec {
    /// Base colour (linear), in [0, 1]. Default [1, 1, 1].
    #[serde(default = "white")]
    pub base_color: Located<ColorValue>,
    /// 0 a dielectric, 1 a metal of the base colour. Default 1 (glTF's).
    #[serde(default = "unit_one")]
    pub metallic: Located<UnitValue>,
    /// GGX roughness α (glTF's roughness squared). Default 1.
    #[serde(default = "alpha_one")]
    pub alpha: Located<AlphaValue>,
    /// Thin-walled transmission of the dielectric part (KHR_materials_transmission). Default 0.
    #[serde(default = "unit_zero")]
    pub transmission: Located<UnitValue>,
    /// Index of refraction of the dielectric part, setting its reflectance. Default 1.5.
    #[serde(default = "gltf_ior")]
    pub ior: Positive,
    /// Alpha coverage: light passes straight through where below 1. Default: opaque.
    pub opacity: Option<Located<UnitValue>>,
}
