//! The native format's texture syntax: a material colour or number written as a texture, and
//! bump maps. A texture is a mapping with exactly one pattern key (`checker`, `marble`, `image`,
//! ...) and optional `color_map`, `colors`, `range`, `opacity` and `transform`; a bump map has
//! one bump key (`bumps`, `waves`, ...), `amount` and `transform`. Both are read by
//! [`super::one_kind`] from their tables, [`pattern_kinds`] and [`bump_kinds`]. Meaning:
//! docs/scene-format.md, "Textures".

use super::super::values::{Color, Direction, Located, NonNegative, Number, Positive};
use super::one_kind::{self, schema_of, Kind, MapKind, Mapping, NoMap};
use super::transform::TransformStep;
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

/// How an image repeats outside [0, 1]: one mode for both axes, or `[u's, v's]` (glTF's wrapS
/// and wrapT).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WrapSpec {
    pub u: AxisWrapSpec,
    pub v: AxisWrapSpec,
}

/// One axis's wrap: repeat, clamp to the edge, or mirror every other repetition.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum AxisWrapSpec {
    #[default]
    Repeat,
    Clamp,
    Mirror,
}

impl<'de> Deserialize<'de> for WrapSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = WrapSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("repeat, clamp or mirror, or [u's, v's] of them")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<WrapSpec, E> {
                let mode = AxisWrapSpec::deserialize(de::value::StrDeserializer::<E>::new(v))?;
                Ok(WrapSpec { u: mode, v: mode })
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<WrapSpec, A::Error> {
                let [u, v] = <[AxisWrapSpec; 2]>::deserialize(SeqAccessDeserializer::new(seq))?;
                Ok(WrapSpec { u, v })
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl JsonSchema for WrapSpec {
    fn schema_name() -> Cow<'static, str> {
        "WrapSpec".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let mode = generator.subschema_for::<AxisWrapSpec>();
        json_schema!({"description": "One wrap mode for both axes, or [u's, v's].",
            "oneOf": [mode, {"type": "array", "items": mode, "minItems": 2, "maxItems": 2}]})
    }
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
    /// Outside [0, 1]: repeat (default), clamp to the edge or mirror; or `[u's, v's]`.
    #[serde(default)]
    pub wrap: WrapSpec,
    /// PNG and JPEG values: srgb (default, decoded to linear) or linear. EXR is always linear.
    #[serde(default)]
    pub encoding: EncodingSpec,
}

/// glTF's alpha coverage (`lucent convert` writes it for MASK and BLEND): an image's luminance
/// at the surface uv (1 without one) times `factor` times the surface's vertex alpha (a PLY
/// mesh's `alpha`, 1 without one), compared with `cutoff` where given (1 at or above it, else 0).
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CoverageSpec {
    /// The alpha image, read at the surface's uv (its `projection` must be uv).
    #[serde(default)]
    pub image: Option<ImageSpec>,
    /// Multiplies the alpha. Default 1.
    #[serde(default = "one")]
    pub factor: NonNegative,
    /// glTF's alphaCutoff (MASK): the coverage is 1 where the alpha reaches it, else 0.
    /// Without it the coverage is the alpha (BLEND).
    #[serde(default)]
    pub cutoff: Option<NonNegative>,
}

fn one_number() -> Number {
    Number(1.0)
}

/// A tangent-space normal map (glTF's `normalTexture`): each texel's linear RGB in [0, 1] is a
/// unit vector 2 rgb - 1 in the frame (tangent along u, bitangent along v, normal).
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NormalMapSpec {
    /// The normal image, read at the surface's uv (its `projection` must be uv; write
    /// `encoding: linear` for a PNG or JPEG: the texels are data).
    pub image: Located<ImageSpec>,
    /// Multiplies the map's x and y (glTF's `normalTexture.scale`). Default 1.
    #[serde(default = "one_number")]
    pub scale: Number,
    /// Places the image in (u, v) as a texture's `transform` does.
    #[serde(default)]
    pub transform: Vec<TransformStep>,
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
    VertexColors,
    Coverage(CoverageSpec),
    Product(Vec<Located<ColorValue>>),
}

/// Reads a pattern's parameters: `{..}`, or nothing for the defaults.
fn parameters<'de, T: Deserialize<'de> + Default, A: de::MapAccess<'de>>(
    map: &mut A,
) -> Result<T, A::Error> {
    Ok(map.next_value::<Option<T>>()?.unwrap_or_default())
}

/// The pattern keys, each with its description, schema and reader.
pub fn pattern_kinds<'de, A: de::MapAccess<'de>>() -> [MapKind<'de, PatternSpec, A>; 19] {
    [
        Kind::new(
            "checker",
            "0 and 1 in alternate unit cubes.",
            schema_of::<Option<NoParameters>>,
            |m| parameters::<NoParameters, _>(m).map(|_| PatternSpec::Checker),
        ),
        Kind::new(
            "uv_checker",
            "0 and 1 in alternate unit squares of (u, v).",
            schema_of::<Option<UvCheckerSpec>>,
            |m| Ok(PatternSpec::UvChecker(parameters(m)?)),
        ),
        Kind::new(
            "stripes",
            "0 and 1 in alternate unit slabs along x.",
            schema_of::<Option<NoParameters>>,
            |m| parameters::<NoParameters, _>(m).map(|_| PatternSpec::Stripes),
        ),
        Kind::new(
            "rings",
            "0 and 1 in alternate unit rings around z.",
            schema_of::<Option<NoParameters>>,
            |m| parameters::<NoParameters, _>(m).map(|_| PatternSpec::Rings),
        ),
        Kind::new(
            "gradient",
            "A ramp from 0 to 1 along a direction.",
            schema_of::<Option<GradientSpec>>,
            |m| Ok(PatternSpec::Gradient(parameters(m)?)),
        ),
        Kind::new(
            "noise",
            "Perlin's improved noise in [0, 1].",
            schema_of::<Option<SeedSpec>>,
            |m| Ok(PatternSpec::Noise(parameters(m)?)),
        ),
        Kind::new(
            "spotted",
            "The same as noise (POV-Ray's name).",
            schema_of::<Option<SeedSpec>>,
            |m| Ok(PatternSpec::Noise(parameters(m)?)),
        ),
        Kind::new(
            "bozo",
            "The same as noise (POV-Ray's name).",
            schema_of::<Option<SeedSpec>>,
            |m| Ok(PatternSpec::Noise(parameters(m)?)),
        ),
        Kind::new(
            "fbm",
            "Fractal Brownian motion: octaves of noise.",
            schema_of::<Option<FractalSpec>>,
            |m| Ok(PatternSpec::Fbm(parameters(m)?)),
        ),
        Kind::new(
            "turbulence",
            "Perlin's turbulence: octaves of |noise|.",
            schema_of::<Option<FractalSpec>>,
            |m| Ok(PatternSpec::Turbulence(parameters(m)?)),
        ),
        Kind::new(
            "marble",
            "Veins along x bent by turbulence.",
            schema_of::<Option<MarbleSpec>>,
            |m| Ok(PatternSpec::Marble(parameters(m)?)),
        ),
        Kind::new(
            "wood",
            "Rings around z bent by noise.",
            schema_of::<Option<WoodSpec>>,
            |m| Ok(PatternSpec::Wood(parameters(m)?)),
        ),
        Kind::new(
            "granite",
            "Fine-grained turbulence.",
            schema_of::<Option<SeedSpec>>,
            |m| Ok(PatternSpec::Granite(parameters(m)?)),
        ),
        Kind::new(
            "cells",
            "Worley cells: distance to the nearest feature point.",
            schema_of::<Option<SeedSpec>>,
            |m| Ok(PatternSpec::Cells(parameters(m)?)),
        ),
        Kind::new(
            "image",
            "An image file's colours (or luminance).",
            schema_of::<ImageSpec>,
            |m| Ok(PatternSpec::Image(m.next_value()?)),
        ),
        Kind::new(
            "layers",
            "Colour textures painted over each other by their opacity.",
            schema_of::<Vec<ColorValue>>,
            |m| Ok(PatternSpec::Layers(m.next_value()?)),
        ),
        Kind::new(
            "vertex_colors",
            "A mesh's per-vertex colours (white on surfaces without them).",
            schema_of::<Option<NoParameters>>,
            |m| parameters::<NoParameters, _>(m).map(|_| PatternSpec::VertexColors),
        ),
        Kind::new(
            "coverage",
            "glTF's alpha coverage: an image's alpha times a factor times the vertex alpha, against a cutoff.",
            schema_of::<CoverageSpec>,
            |m| Ok(PatternSpec::Coverage(m.next_value()?)),
        ),
        Kind::new(
            "product",
            "Two colours or colour textures multiplied channel by channel (glTF's COLOR_0 times its base colour).",
            schema_of::<[ColorValue; 2]>,
            |m| Ok(PatternSpec::Product(m.next_value()?)),
        ),
    ]
}

/// Keys a texture may have besides its pattern.
pub const TEXTURE_KEYS: &[&str] = &["color_map", "colors", "range", "opacity", "transform"];

/// How messages speak of textures.
const TEXTURE: Mapping = Mapping {
    what: "a texture",
    noun: "texture",
    kind: "pattern",
    common: TEXTURE_KEYS,
    several: " (use `colors` or `layers` to combine textures)",
    listed_as_one_of: false,
};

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

impl<'de> Deserialize<'de> for TextureSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = TextureSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a texture: a mapping with one pattern key (checker, marble, ...)")
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<TextureSpec, A::Error> {
                let (mut color_map, mut colors, mut range) = (None, None, None);
                let (mut opacity, mut transform) = (None, Vec::new());
                let (_, pattern) =
                    one_kind::read(&mut map, &pattern_kinds::<A>(), &TEXTURE, |key, map| {
                        match key {
                            "color_map" => color_map = Some(map.next_value()?),
                            "colors" => colors = Some(map.next_value()?),
                            "range" => range = Some(map.next_value()?),
                            "opacity" => opacity = Some(map.next_value()?),
                            _ => transform = map.next_value()?,
                        }
                        Ok(())
                    })?;
                Ok(TextureSpec {
                    pattern,
                    color_map,
                    colors,
                    range,
                    opacity,
                    transform,
                })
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
        let common = [
            (
                "color_map",
                json_schema!({"type": "array", "items": {"type": "array",
                    "prefixItems": [{"type": "number"}, color], "minItems": 2, "maxItems": 2}}),
            ),
            (
                "colors",
                json_schema!({"type": "array", "items": color_value, "minItems": 2, "maxItems": 2}),
            ),
            (
                "range",
                json_schema!({"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}),
            ),
            ("opacity", scalar),
            ("transform", transform),
        ];
        one_kind::schema(
            generator,
            &pattern_kinds::<NoMap>(),
            &common,
            "A texture: one pattern key, plus optional color_map, colors, range, opacity and transform.",
        )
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

/// The bump keys, each with its description, schema and reader.
pub fn bump_kinds<'de, A: de::MapAccess<'de>>() -> [MapKind<'de, BumpPatternSpec, A>; 6] {
    [
        Kind::new(
            "bumps",
            "Lumps from Perlin noise.",
            schema_of::<Option<SeedSpec>>,
            |m| Ok(BumpPatternSpec::Bumps(parameters(m)?)),
        ),
        Kind::new(
            "dents",
            "Sharp pits and bumps (noise cubed).",
            schema_of::<Option<SeedSpec>>,
            |m| Ok(BumpPatternSpec::Dents(parameters(m)?)),
        ),
        Kind::new(
            "wrinkles",
            "Creases from turbulence.",
            schema_of::<Option<SeedSpec>>,
            |m| Ok(BumpPatternSpec::Wrinkles(parameters(m)?)),
        ),
        Kind::new(
            "waves",
            "Concentric waves about the origin.",
            schema_of::<Option<NoParameters>>,
            |m| parameters::<NoParameters, _>(m).map(|_| BumpPatternSpec::Waves),
        ),
        Kind::new(
            "ripples",
            "Ripples from ten scattered sources.",
            schema_of::<Option<SeedSpec>>,
            |m| Ok(BumpPatternSpec::Ripples(parameters(m)?)),
        ),
        Kind::new(
            "image",
            "A height map: an image's luminance.",
            schema_of::<ImageSpec>,
            |m| Ok(BumpPatternSpec::Image(m.next_value()?)),
        ),
    ]
}

/// How messages speak of bump maps.
const BUMP: Mapping = Mapping {
    what: "a bump map",
    noun: "bump",
    kind: "pattern",
    common: &["amount", "transform"],
    several: "",
    listed_as_one_of: true,
};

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
                let (mut amount, mut transform) = (1.0, Vec::new());
                let (_, pattern) =
                    one_kind::read(&mut map, &bump_kinds::<A>(), &BUMP, |key, map| {
                        match key {
                            "amount" => amount = map.next_value::<Number>()?.0,
                            _ => transform = map.next_value()?,
                        }
                        Ok(())
                    })?;
                Ok(BumpSpec {
                    pattern,
                    amount,
                    transform,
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
        let common = [
            ("amount", json_schema!({"type": "number"})),
            ("transform", transform),
        ];
        one_kind::schema(
            generator,
            &bump_kinds::<NoMap>(),
            &common,
            "A bump map: one bump key, plus optional amount and transform.",
        )
    }
}
