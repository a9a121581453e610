//! Materials: the `materials` entry (named) and an object's `material` (a name or written in
//! place). Colours and weights may be textures ([`super::textures`]); `bsdf` is the path
//! tracer's description ([`super::bsdf`]).

use super::super::values::{Color, Located, Positive};
use super::bsdf::BsdfSpec;
use super::defaults::yes;
use super::textures::{BumpSpec, ColorValue, NormalMapSpec, ScalarValue};
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, value::MapAccessDeserializer, Deserializer};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;

fn black_value() -> Located<ColorValue> {
    Located {
        value: ColorValue::Constant(Color([0.0; 3])),
        line: 0,
        column: 0,
    }
}

/// The shape of highlights.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum HighlightSpec {
    /// (R . V)^shininess, R the light's mirror direction.
    #[default]
    Phong,
    /// (N . H)^shininess, H the half vector of light and view.
    Blinn,
}

/// How the transmitted share splits between reflection and refraction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum FresnelSpec {
    /// Fixed weights as written.
    #[default]
    None,
    /// The exact dielectric equations.
    Exact,
    /// Schlick's approximation.
    Schlick,
}

/// The Whitted material: ambient and Lambert diffuse from `color`, Phong or Blinn highlights,
/// mirror reflection, refraction (optionally with Fresnel weights and absorption inside),
/// emission. Colours and numbers may be textures. `bsdf` describes the surface for the path
/// tracer; the Whitted keys not written then follow from it.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Surface colour. Default [1, 1, 1] (with `bsdf`: the BSDF's Whitted look).
    pub color: Option<Located<ColorValue>>,
    /// Weight of ambient light. Default: the diffuse weight.
    #[serde(default)]
    pub ambient: Option<Located<ScalarValue>>,
    /// Weight of diffuse light. Default 1.
    pub diffuse: Option<Located<ScalarValue>>,
    /// Weight of the highlight of each light. Default 0.
    pub specular: Option<Located<ScalarValue>>,
    /// Exponent of the highlight, above 0. Default 20.
    pub shininess: Option<Located<ScalarValue>>,
    /// phong (default) or blinn.
    pub highlight: Option<HighlightSpec>,
    /// Weight of mirror reflection. Default 0.
    pub reflection: Option<Located<ScalarValue>>,
    /// Tint of the mirror reflection. Default [1, 1, 1].
    pub reflection_color: Option<Located<ColorValue>>,
    /// Weight of refracted light. Default 0. When reflection + transmission > 1 both are scaled
    /// to sum to 1.
    pub transmission: Option<Located<ScalarValue>>,
    /// Index of refraction of the inside. Default 1.
    pub ior: Option<Positive>,
    /// none (default), exact or schlick: split the transmitted share into reflected and
    /// refracted light by the dielectric's reflectance.
    pub fresnel: Option<FresnelSpec>,
    /// Light absorbed per unit distance inside, per channel (Beer-Lambert). Default [0, 0, 0].
    #[serde(default)]
    pub absorption: Option<Color>,
    /// Light the surface gives off by itself. Default [0, 0, 0].
    #[serde(default = "black_value")]
    pub emission: Located<ColorValue>,
    /// Path tracing: emit only on the front side (as Mitsuba's area emitters do). Default
    /// false: both sides, as Whitted renders show emission.
    #[serde(default)]
    pub one_sided_emission: bool,
    /// Lit on both sides (default true); false: lit only on the front.
    #[serde(default = "yes")]
    pub two_sided: bool,
    /// Perturbs the shading normal.
    #[serde(default)]
    pub bump: Option<Located<BumpSpec>>,
    /// A tangent-space normal map (applied after a bump map): glTF's normalTexture.
    #[serde(default)]
    pub normal_map: Option<Located<NormalMapSpec>>,
    /// The path tracer's BSDF (docs/scene-format.md, "BSDFs (path tracing)"). Whitted renders
    /// read its Whitted look for the Whitted keys not written beside it.
    #[serde(default)]
    pub bsdf: Option<Located<BsdfSpec>>,
}

/// A material by name (from `materials`) or written in place.
#[derive(Clone, Debug)]
pub enum MaterialRef {
    Name(String),
    Inline(Box<MaterialSpec>),
}

impl<'de> Deserialize<'de> for MaterialRef {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = MaterialRef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a material name or a material (a mapping of its properties)")
            }
            fn visit_str<E: de::Error>(self, name: &str) -> Result<MaterialRef, E> {
                Ok(MaterialRef::Name(name.to_string()))
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<MaterialRef, A::Error> {
                MaterialSpec::deserialize(MapAccessDeserializer::new(map))
                    .map(|m| MaterialRef::Inline(Box::new(m)))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl JsonSchema for MaterialRef {
    fn schema_name() -> Cow<'static, str> {
        "MaterialRef".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let inline = generator.subschema_for::<MaterialSpec>();
        json_schema!({
            "description": "A material name (a key of `materials`) or a material written in place.",
            "oneOf": [{"type": "string"}, inline]
        })
    }
}
