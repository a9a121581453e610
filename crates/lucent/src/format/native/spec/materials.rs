//! Materials: the `materials` entry (named) and an object's `material` (a name or written in
//! place). Colours and weights may be textures ([`super::textures`]).

use super::super::values::{Color, Located, Positive};
use super::defaults::yes;
use super::textures::{BumpSpec, ColorValue, ScalarValue};
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, value::MapAccessDeserializer, Deserializer};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;

fn unit_ior() -> Positive {
    Positive(1.0)
}

fn located<T>(value: T) -> Located<T> {
    Located {
        value,
        line: 0,
        column: 0,
    }
}

fn white_value() -> Located<ColorValue> {
    located(ColorValue::Constant(Color([1.0; 3])))
}

fn black_value() -> Located<ColorValue> {
    located(ColorValue::Constant(Color([0.0; 3])))
}

fn one_value() -> Located<ScalarValue> {
    located(ScalarValue::Constant(1.0))
}

fn zero_value() -> Located<ScalarValue> {
    located(ScalarValue::Constant(0.0))
}

fn default_shininess() -> Located<ScalarValue> {
    located(ScalarValue::Constant(20.0))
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
/// emission. Colours and numbers may be textures.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Surface colour. Default [1, 1, 1].
    #[serde(default = "white_value")]
    pub color: Located<ColorValue>,
    /// Weight of ambient light. Default: the diffuse weight.
    #[serde(default)]
    pub ambient: Option<Located<ScalarValue>>,
    /// Weight of diffuse light. Default 1.
    #[serde(default = "one_value")]
    pub diffuse: Located<ScalarValue>,
    /// Weight of the highlight of each light. Default 0.
    #[serde(default = "zero_value")]
    pub specular: Located<ScalarValue>,
    /// Exponent of the highlight, above 0. Default 20.
    #[serde(default = "default_shininess")]
    pub shininess: Located<ScalarValue>,
    /// phong (default) or blinn.
    #[serde(default)]
    pub highlight: HighlightSpec,
    /// Weight of mirror reflection. Default 0.
    #[serde(default = "zero_value")]
    pub reflection: Located<ScalarValue>,
    /// Tint of the mirror reflection. Default [1, 1, 1].
    #[serde(default = "white_value")]
    pub reflection_color: Located<ColorValue>,
    /// Weight of refracted light. Default 0. When reflection + transmission > 1 both are scaled
    /// to sum to 1.
    #[serde(default = "zero_value")]
    pub transmission: Located<ScalarValue>,
    /// Index of refraction of the inside. Default 1.
    #[serde(default = "unit_ior")]
    pub ior: Positive,
    /// none (default), exact or schlick: split the transmitted share into reflected and
    /// refracted light by the dielectric's reflectance.
    #[serde(default)]
    pub fresnel: FresnelSpec,
    /// Light absorbed per unit distance inside, per channel (Beer-Lambert). Default [0, 0, 0].
    #[serde(default)]
    pub absorption: Option<Color>,
    /// Light the surface gives off by itself. Default [0, 0, 0].
    #[serde(default = "black_value")]
    pub emission: Located<ColorValue>,
    /// Lit on both sides (default true); false: lit only on the front.
    #[serde(default = "yes")]
    pub two_sided: bool,
    /// Perturbs the shading normal.
    #[serde(default)]
    pub bump: Option<Located<BumpSpec>>,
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
