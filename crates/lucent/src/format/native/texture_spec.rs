//! The native format's texture syntax: a material colour or number written as a texture, and
//! bump maps. A texture is a mapping with exactly one pattern key (`checker`, `marble`, `image`,
//! ...) and optional `color_map`, `colors`, `range`, `opacity` and `transform`; a bump map has
//! one bump key (`bumps`, `waves`, ...), `amount` and `transform`. Meaning: docs/scene-format.md,
//! "Textures".

use super::spec::TransformStep;
use super::values::{Color, Direction, Located, NonNegative, Number, Positive};
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, value::MapAccessDeserializer, value::SeqAccessDeserializer, Deserializer};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;

/// A colour: `[r, g, b]` or a texture.
#[derive(Clone, Debug)]
pub enum ColorValue {
    Constant(Color),
    Texture(Box<TextureSpec>),
}

/// A number: a constant or a texture (whose pattern is mapped to its `range`).
#[derive(Clone, Debug)]
pub enum ScalarValue {
    Constant(f32),
    Texture(Box<TextureSpec>),
}

impl<'de> Deserialize<'de> for ColorValue {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = ColorValue;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a colour [r, g, b] or a texture (a mapping with a pattern key)")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<ColorValue, A::Error> {
                Color::deserialize(SeqAccessDeserializer::new(seq)).map(ColorValue::Constant)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<ColorValue, A::Error> {
                TextureSpec::deserialize(MapAccessDeserializer::new(map))
                    .map(|t| ColorValue::Texture(Box::new(t)))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl<'de> Deserialize<'de> for ScalarValue {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        fn number<E: de::Error>(v: f64) -> Result<ScalarValue, E> {
            let v = v as f32;
            if v.is_finite() && v >= 0.0 {
                Ok(ScalarValue::Constant(v))
            } else {
                Err(E::custom(format!("expected a number >= 0, found {v}")))
            }
        }
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = ScalarValue;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a texture (a mapping with a pattern key)")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScalarValue, E> {
                number(v)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScalarValue, E> {
                number(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ScalarValue, E> {
                number(v as f64)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<ScalarValue, A::Error> {
                TextureSpec::deserialize(MapAccessDeserializer::new(map))
                    .map(|t| ScalarValue::Texture(Box::new(t)))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl JsonSchema for ColorValue {
    fn schema_name() -> Cow<'static, str> {
        "ColorValue".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let color = generator.subschema_for::<Color>();
        let texture = generator.subschema_for::<TextureSpec>();
        json_schema!({"description": "A colour [r, g, b] or a texture.", "oneOf": [color, texture]})
    }
}

impl JsonSchema for ScalarValue {
    fn schema_name() -> Cow<'static, str> {
        "ScalarValue".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let texture = generator.subschema_for::<TextureSpec>();
        json_schema!({"description": "A number >= 0 or a texture.",
            "oneOf": [{"type": "number", "minimum": 0}, texture]})
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ProjectionSpec {
    #[default]
    Uv,
    Planar,
    Spherical,
    Cylindrical,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum WrapSpec {
    #[default]
    Repeat,
    Clamp,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EncodingSpec {
    #[default]
    Srgb,
    Linear,
}

fn default_octaves() -> Octaves {
    Octaves(6)
}
fn default_lacunarity() -> Positive {
    Positive(2.0)
}
fn default_gain() -> NonNegative {
    NonNegative(0.5)
}
fn one() -> NonNegative {
    NonNegative(1.0)
}
fn wood_turbulence() -> NonNegative {
    NonNegative(0.2)
}
fn z_axis() -> Direction {
    Direction([0.0, 0.0, 1.0])
}

/// Octaves of a fractal sum, 1 to 24.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Octaves(pub u32);

impl<'de> Deserialize<'de> for Octaves {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let v = u64::deserialize(deserializer)?;
        if (1..=24).contains(&v) {
            Ok(Octaves(v as u32))
        } else {
            Err(de::Error::custom(format!(
                "expected 1 to 24 octaves, found {v}"
            )))
        }
    }
}

impl JsonSchema for Octaves {
    fn schema_name() -> Cow<'static, str> {
        "Octaves".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({"type": "integer", "minimum": 1, "maximum": 24})
    }
    fn inline_schema() -> bool {
        true
    }
}

/// Parameters of patterns that take none.
#[derive(Clone, Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoParameters {}

#[derive(Clone, Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UvCheckerSpec {
    /// Where (u, v) comes from. Default uv (the surface's).
    #[serde(default)]
    pub projection: ProjectionSpec,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GradientSpec {
    /// The ramp runs from 0 at the origin to 1 one unit along this direction. Default [0, 0, 1].
    #[serde(default = "z_axis")]
    pub direction: Direction,
}

impl Default for GradientSpec {
    fn default() -> Self {
        GradientSpec {
            direction: z_axis(),
        }
    }
}

#[derive(Clone, Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SeedSpec {
    /// Picks one of many different noise fields. Default 0 (Perlin's reference noise).
    #[serde(default)]
    pub seed: u32,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FractalSpec {
    #[serde(default)]
    pub seed: u32,
    /// Noise octaves summed, 1 to 24. Default 6.
    #[serde(default = "default_octaves")]
    pub octaves: Octaves,
    /// Frequency factor from one octave to the next. Default 2.
    #[serde(default = "default_lacunarity")]
    pub lacunarity: Positive,
    /// Amplitude factor from one octave to the next. Default 0.5.
    #[serde(default = "default_gain")]
    pub gain: NonNegative,
}

impl Default for FractalSpec {
    fn default() -> Self {
        FractalSpec {
            seed: 0,
            octaves: default_octaves(),
            lacunarity: default_lacunarity(),
            gain: default_gain(),
        }
    }
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MarbleSpec {
    #[serde(default)]
    pub seed: u32,
    /// How far turbulence bends the veins. Default 1.
    #[serde(default = "one")]
    pub turbulence: NonNegative,
    #[serde(default = "default_octaves")]
    pub octaves: Octaves,
    #[serde(default = "default_lacunarity")]
    pub lacunarity: Positive,
    #[serde(default = "default_gain")]
    pub gain: NonNegative,
}

impl Default for MarbleSpec {
    fn default() -> Self {
        MarbleSpec {
            seed: 0,
            turbulence: one(),
            octaves: default_octaves(),
            lacunarity: default_lacunarity(),
            gain: default_gain(),
        }
    }
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WoodSpec {
    #[serde(default)]
    pub seed: u32,
    /// How far noise bends the rings. Default 0.2.
    #[serde(default = "wood_turbulence")]
    pub turbulence: NonNegative,
}

impl Default for WoodSpec {
    fn default() -> Self {
        WoodSpec {
            seed: 0,
            turbulence: wood_turbulence(),
        }
    }
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImageSpec {
    /// A PNG, JPEG or OpenEXR file, relative to the scene file.
    pub file: Located<String>,
    /// Where (u, v) comes from. Default uv (the surface's).
    #[serde(default)]
    pub projection: ProjectionSpec,
    /// Outside [0, 1]: repeat (default) or clamp to the edge.
    #[serde(default)]
    pub wrap: WrapSpec,
    /// PNG and JPEG values: srgb (default, decoded to linear) or linear. EXR is always linear.
    #[serde(default)]
    pub encoding: EncodingSpec,
}

/// A pattern and its parameters.
#[derive(Clone, Debug)]
pub enum PatternSpec {
    Checker,
    UvChecker(UvCheckerSpec),
    Stripes,
    Rings,
    Gradient(GradientSpec),
    Noise(SeedSpec),
    Fbm(FractalSpec),
    Turbulence(FractalSpec),
    Marble(MarbleSpec),
    Wood(WoodSpec),
    Granite(SeedSpec),
    Cells(SeedSpec),
    Image(ImageSpec),
    Layers(Vec<Located<ColorValue>>),
}

/// The pattern keys, each with its schema and description.
type SchemaOf = fn(&mut SchemaGenerator) -> Schema;

pub const PATTERN_KEYS: &[(&str, SchemaOf, &str)] = &[
    (
        "checker",
        |g| g.subschema_for::<Option<NoParameters>>(),
        "0 and 1 in alternate unit cubes.",
    ),
    (
        "uv_checker",
        |g| g.subschema_for::<Option<UvCheckerSpec>>(),
        "0 and 1 in alternate unit squares of (u, v).",
    ),
    (
        "stripes",
        |g| g.subschema_for::<Option<NoParameters>>(),
        "0 and 1 in alternate unit slabs along x.",
    ),
    (
        "rings",
        |g| g.subschema_for::<Option<NoParameters>>(),
        "0 and 1 in alternate unit rings around z.",
    ),
    (
        "gradient",
        |g| g.subschema_for::<Option<GradientSpec>>(),
        "A ramp from 0 to 1 along a direction.",
    ),
    (
        "noise",
        |g| g.subschema_for::<Option<SeedSpec>>(),
        "Perlin's improved noise in [0, 1].",
    ),
    (
        "spotted",
        |g| g.subschema_for::<Option<SeedSpec>>(),
        "The same as noise (POV-Ray's name).",
    ),
    (
        "bozo",
        |g| g.subschema_for::<Option<SeedSpec>>(),
        "The same as noise (POV-Ray's name).",
    ),
    (
        "fbm",
        |g| g.subschema_for::<Option<FractalSpec>>(),
        "Fractal Brownian motion: octaves of noise.",
    ),
    (
        "turbulence",
        |g| g.subschema_for::<Option<FractalSpec>>(),
        "Perlin's turbulence: octaves of |noise|.",
    ),
    (
        "marble",
        |g| g.subschema_for::<Option<MarbleSpec>>(),
        "Veins along x bent by turbulence.",
    ),
    (
        "wood",
        |g| g.subschema_for::<Option<WoodSpec>>(),
        "Rings around z bent by noise.",
    ),
    (
        "granite",
        |g| g.subschema_for::<Option<SeedSpec>>(),
        "Fine-grained turbulence.",
    ),
    (
        "cells",
        |g| g.subschema_for::<Option<SeedSpec>>(),
        "Worley cells: distance to the nearest feature point.",
    ),
    (
        "image",
        |g| g.subschema_for::<ImageSpec>(),
        "An image file's colours (or luminance).",
    ),
    (
        "layers",
        |g| g.subschema_for::<Vec<ColorValue>>(),
        "Colour textures painted over each other by their opacity.",
    ),
];

pub const TEXTURE_KEYS: &[&str] = &["color_map", "colors", "range", "opacity", "transform"];

/// A texture: one pattern and how its value becomes a colour or number.
#[derive(Clone, Debug)]
pub struct TextureSpec {
    pub pattern: PatternSpec,
    /// [[position, [r, g, b]], ...] stops, sorted by the loader.
    pub color_map: Option<Vec<(Number, Color)>>,
    /// Two colours or textures the pattern blends between (0 gives the first, 1 the second).
    pub colors: Option<Vec<Located<ColorValue>>>,
    /// [low, high]: a number texture maps the pattern's [0, 1] to it. Default [0, 1].
    pub range: Option<[Number; 2]>,
    /// Inside `layers`: how much this layer covers what is below. Default 1.
    pub opacity: Option<Located<ScalarValue>>,
    pub transform: Vec<TransformStep>,
}

fn parameters<'de, T: Deserialize<'de> + Default, A: de::MapAccess<'de>>(
    map: &mut A,
) -> Result<T, A::Error> {
    Ok(map.next_value::<Option<T>>()?.unwrap_or_default())
}

impl<'de> Deserialize<'de> for TextureSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = TextureSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a texture: a mapping with one pattern key (checker, marble, ...)")
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<TextureSpec, A::Error> {
                let mut pattern: Option<(String, PatternSpec)> = None;
                let mut texture = TextureSpec {
                    pattern: PatternSpec::Checker,
                    color_map: None,
                    colors: None,
                    range: None,
                    opacity: None,
                    transform: Vec::new(),
                };
                let mut seen: Vec<String> = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    if seen.contains(&key) {
                        return Err(de::Error::custom(format!("duplicate key `{key}`")));
                    }
                    seen.push(key.clone());
                    let kind = key.as_str();
                    match kind {
                        "color_map" => texture.color_map = Some(map.next_value()?),
                        "colors" => texture.colors = Some(map.next_value()?),
                        "range" => texture.range = Some(map.next_value()?),
                        "opacity" => texture.opacity = Some(map.next_value()?),
                        "transform" => texture.transform = map.next_value()?,
                        _ if PATTERN_KEYS.iter().any(|(k, _, _)| *k == kind) => {
                            if let Some((first, _)) = &pattern {
                                return Err(de::Error::custom(format!(
                                    "a texture has one pattern, this one has `{first}` and `{kind}` (use `colors` or `layers` to combine textures)"
                                )));
                            }
                            let spec = match kind {
                                "checker" => {
                                    parameters::<NoParameters, _>(&mut map)?;
                                    PatternSpec::Checker
                                }
                                "uv_checker" => PatternSpec::UvChecker(parameters(&mut map)?),
                                "stripes" => {
                                    parameters::<NoParameters, _>(&mut map)?;
                                    PatternSpec::Stripes
                                }
                                "rings" => {
                                    parameters::<NoParameters, _>(&mut map)?;
                                    PatternSpec::Rings
                                }
                                "gradient" => PatternSpec::Gradient(parameters(&mut map)?),
                                "noise" | "spotted" | "bozo" => {
                                    PatternSpec::Noise(parameters(&mut map)?)
                                }
                                "fbm" => PatternSpec::Fbm(parameters(&mut map)?),
                                "turbulence" => PatternSpec::Turbulence(parameters(&mut map)?),
                                "marble" => PatternSpec::Marble(parameters(&mut map)?),
                                "wood" => PatternSpec::Wood(parameters(&mut map)?),
                                "granite" => PatternSpec::Granite(parameters(&mut map)?),
                                "cells" => PatternSpec::Cells(parameters(&mut map)?),
                                "image" => PatternSpec::Image(map.next_value()?),
                                _ => PatternSpec::Layers(map.next_value()?),
                            };
                            pattern = Some((key, spec));
                        }
                        _ => {
                            let known: Vec<&str> = PATTERN_KEYS
                                .iter()
                                .map(|(k, _, _)| *k)
                                .chain(TEXTURE_KEYS.iter().copied())
                                .collect();
                            return Err(de::Error::custom(format!(
                                "unknown texture key `{kind}`{}; a texture has one pattern ({}) and may have {}",
                                super::did_you_mean(kind, &known),
                                PATTERN_KEYS.iter().map(|(k, _, _)| *k).collect::<Vec<_>>().join(", "),
                                TEXTURE_KEYS.join(", ")
                            )));
                        }
                    }
                }
                let Some((_, spec)) = pattern else {
                    return Err(de::Error::custom(
                        "a texture needs a pattern key (checker, uv_checker, stripes, rings, gradient, noise, fbm, turbulence, marble, wood, granite, spotted, bozo, cells, image or layers)",
                    ));
                };
                texture.pattern = spec;
                Ok(texture)
            }
        }
        deserializer.deserialize_map(Visitor)
    }
}

impl JsonSchema for TextureSpec {
    fn schema_name() -> Cow<'static, str> {
        "Texture".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let color = generator.subschema_for::<Color>();
        let color_value = generator.subschema_for::<ColorValue>();
        let scalar = generator.subschema_for::<ScalarValue>();
        let transform = generator.subschema_for::<Vec<TransformStep>>();
        let variants: Vec<Schema> = PATTERN_KEYS
            .iter()
            .map(|(key, schema_of, description)| {
                let pattern = schema_of(generator);
                json_schema!({
                    "type": "object",
                    "description": description,
                    "required": [key],
                    "additionalProperties": false,
                    "properties": {
                        (*key): pattern,
                        "color_map": {"type": "array", "items": {"type": "array",
                            "prefixItems": [{"type": "number"}, color], "minItems": 2, "maxItems": 2}},
                        "colors": {"type": "array", "items": color_value, "minItems": 2, "maxItems": 2},
                        "range": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
                        "opacity": scalar,
                        "transform": transform
                    }
                })
            })
            .collect();
        json_schema!({
            "description": "A texture: one pattern key, plus optional color_map, colors, range, opacity and transform.",
            "oneOf": variants
        })
    }
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WavesSpec {}

/// What makes the bumps.
#[derive(Clone, Debug)]
pub enum BumpPatternSpec {
    Bumps(SeedSpec),
    Dents(SeedSpec),
    Wrinkles(SeedSpec),
    Waves,
    Ripples(SeedSpec),
    Image(ImageSpec),
}

pub const BUMP_KEYS: &[(&str, SchemaOf, &str)] = &[
    (
        "bumps",
        |g| g.subschema_for::<Option<SeedSpec>>(),
        "Lumps from Perlin noise.",
    ),
    (
        "dents",
        |g| g.subschema_for::<Option<SeedSpec>>(),
        "Sharp pits and bumps (noise cubed).",
    ),
    (
        "wrinkles",
        |g| g.subschema_for::<Option<SeedSpec>>(),
        "Creases from turbulence.",
    ),
    (
        "waves",
        |g| g.subschema_for::<Option<NoParameters>>(),
        "Concentric waves about the origin.",
    ),
    (
        "ripples",
        |g| g.subschema_for::<Option<SeedSpec>>(),
        "Ripples from ten scattered sources.",
    ),
    (
        "image",
        |g| g.subschema_for::<ImageSpec>(),
        "A height map: an image's luminance.",
    ),
];

/// A bump map: one bump key, `amount` and `transform`.
#[derive(Clone, Debug)]
pub struct BumpSpec {
    pub pattern: BumpPatternSpec,
    /// How strongly the normal tilts. Default 1.
    pub amount: f32,
    pub transform: Vec<TransformStep>,
}

impl<'de> Deserialize<'de> for BumpSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = BumpSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a bump map: a mapping with one of bumps, dents, wrinkles, waves, ripples or image")
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<BumpSpec, A::Error> {
                let mut pattern: Option<(String, BumpPatternSpec)> = None;
                let mut amount = None;
                let mut transform = None;
                while let Some(key) = map.next_key::<String>()? {
                    let kind = key.as_str();
                    match kind {
                        "amount" if amount.is_none() => {
                            amount = Some(map.next_value::<Number>()?.0)
                        }
                        "transform" if transform.is_none() => transform = Some(map.next_value()?),
                        "amount" | "transform" => {
                            return Err(de::Error::custom(format!("duplicate key `{kind}`")))
                        }
                        _ if BUMP_KEYS.iter().any(|(k, _, _)| *k == kind) => {
                            if let Some((first, _)) = &pattern {
                                return Err(de::Error::custom(format!(
                                    "a bump map has one pattern, this one has `{first}` and `{kind}`"
                                )));
                            }
                            let spec = match kind {
                                "bumps" => BumpPatternSpec::Bumps(parameters(&mut map)?),
                                "dents" => BumpPatternSpec::Dents(parameters(&mut map)?),
                                "wrinkles" => BumpPatternSpec::Wrinkles(parameters(&mut map)?),
                                "waves" => {
                                    parameters::<NoParameters, _>(&mut map)?;
                                    BumpPatternSpec::Waves
                                }
                                "ripples" => BumpPatternSpec::Ripples(parameters(&mut map)?),
                                _ => BumpPatternSpec::Image(map.next_value()?),
                            };
                            pattern = Some((key, spec));
                        }
                        _ => {
                            let known: Vec<&str> = BUMP_KEYS
                                .iter()
                                .map(|(k, _, _)| *k)
                                .chain(["amount", "transform"])
                                .collect();
                            return Err(de::Error::custom(format!(
                                "unknown bump key `{kind}`{}; a bump map has one of {} and may have amount, transform",
                                super::did_you_mean(kind, &known),
                                BUMP_KEYS.iter().map(|(k, _, _)| *k).collect::<Vec<_>>().join(", ")
                            )));
                        }
                    }
                }
                let Some((_, pattern)) = pattern else {
                    return Err(de::Error::custom(
                        "a bump map needs one of bumps, dents, wrinkles, waves, ripples or image",
                    ));
                };
                Ok(BumpSpec {
                    pattern,
                    amount: amount.unwrap_or(1.0),
                    transform: transform.unwrap_or_default(),
                })
            }
        }
        deserializer.deserialize_map(Visitor)
    }
}

impl JsonSchema for BumpSpec {
    fn schema_name() -> Cow<'static, str> {
        "Bump".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let transform = generator.subschema_for::<Vec<TransformStep>>();
        let variants: Vec<Schema> = BUMP_KEYS
            .iter()
            .map(|(key, schema_of, description)| {
                let pattern = schema_of(generator);
                json_schema!({
                    "type": "object",
                    "description": description,
                    "required": [key],
                    "additionalProperties": false,
                    "properties": {
                        (*key): pattern,
                        "amount": {"type": "number"},
                        "transform": transform
                    }
                })
            })
            .collect();
        json_schema!({"description": "A bump map: one bump key, plus optional amount and transform.", "oneOf": variants})
    }
}
