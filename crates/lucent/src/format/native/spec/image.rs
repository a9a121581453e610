//! The `image` entry: size, sampling, the backdrop, fog, the reconstruction filter and how
//! pixels are written.

use super::super::values::{
    BitDepth, Color, Depth, Direction, Located, NonNegative, Number, Pixels, Positive,
    RouletteDepth, Samples, Subdivisions,
};
use super::defaults::z_axis;
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, value::MapAccessDeserializer, value::SeqAccessDeserializer, Deserializer};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;

fn default_size() -> Pixels {
    Pixels(512)
}

fn one() -> Samples {
    Samples(1)
}

fn default_depth() -> Depth {
    Depth(5)
}

/// Image and sampling settings (the command line can override each).
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImageSpec {
    /// Width in pixels, 1 to 65536. Default 512.
    #[serde(default = "default_size")]
    pub width: Pixels,
    /// Height in pixels, 1 to 65536. Default 512.
    #[serde(default = "default_size")]
    pub height: Pixels,
    /// Samples per pixel: 1 is the pixel centre, more are jittered. Default 1.
    #[serde(default = "one")]
    pub spp: Samples,
    /// Maximum ray tree depth, the eye ray being depth 1. Default 5.
    #[serde(default = "default_depth")]
    pub max_depth: Depth,
    /// What rays that hit nothing see: a colour, `{sky: ..}` or `{environment: ..}`. Default
    /// black.
    #[serde(default)]
    pub background: Option<Located<BackgroundSpec>>,
    /// Fog over the distance a ray travels to a hit. Default none.
    pub fog: Option<FogSpec>,
    /// Reconstruction filter for spp > 1. Default box of radius 0.5.
    pub filter: Option<FilterSpec>,
    /// Adaptive supersampling instead of stratified (spp is then unused). Default off.
    pub adaptive: Option<AdaptiveSpec>,
    /// PNG and PPM transfer curve: linear (gamma 1, default) or srgb. See also `gamma`.
    pub encoding: Option<EncodingSpec>,
    /// PNG and PPM: encode with value^(1/gamma) instead (not with `encoding`).
    pub gamma: Option<Located<Positive>>,
    /// Exposure in stops: pixels are multiplied by 2^exposure before writing. Default 0.
    pub exposure: Option<Number>,
    /// Tone mapping for PNG and PPM: clamp (default), reinhard or aces.
    pub tonemap: Option<ToneMapSpec>,
    /// Bits per channel of PNG and PPM: 8 (default) or 16.
    pub bit_depth: Option<BitDepth>,
    /// EXR sample type: float (default) or half.
    pub exr: Option<ExrSpec>,
    /// Write an alpha channel (PNG and EXR): background pixels transparent. Default false.
    #[serde(default)]
    pub alpha: bool,
    /// The light transport: whitted (default) or path (path tracing, materials' `bsdf`).
    pub integrator: Option<IntegratorSpec>,
    /// Path tracing: largest radiance a sample may carry per channel, above 0 (fireflies; biased).
    /// Default: no clamp.
    pub clamp: Option<Positive>,
    /// Path tracing: bounces before Russian roulette may end a path, from 1. Default 5.
    pub rr_depth: Option<RouletteDepth>,
    /// Path tracing: multiple importance sampling of lights and BSDFs. Default true; false is
    /// for checking the estimator.
    pub mis: Option<bool>,
}

/// How light is carried from the lights to the camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorSpec {
    /// Whitted's recursive ray tracing with the Whitted material keys.
    Whitted,
    /// Unidirectional path tracing with the materials' BSDFs.
    Path,
}

/// The backdrop: a colour `[r, g, b]`, or a mapping with `sky` or `environment`.
#[derive(Clone, Debug)]
pub enum BackgroundSpec {
    Color(Color),
    Sky(SkySpec),
    Environment(EnvironmentSpec),
}

#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
enum BackgroundMap {
    /// A vertical gradient sky.
    Sky(SkySpec),
    /// An equirectangular image (Radiance .hdr or OpenEXR), linear.
    Environment(EnvironmentSpec),
}

impl<'de> Deserialize<'de> for BackgroundSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = BackgroundSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a colour [r, g, b], {sky: {..}} or {environment: {..}}")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<BackgroundSpec, A::Error> {
                Color::deserialize(SeqAccessDeserializer::new(seq)).map(BackgroundSpec::Color)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<BackgroundSpec, A::Error> {
                Ok(
                    match BackgroundMap::deserialize(MapAccessDeserializer::new(map))? {
                        BackgroundMap::Sky(sky) => BackgroundSpec::Sky(sky),
                        BackgroundMap::Environment(e) => BackgroundSpec::Environment(e),
                    },
                )
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl JsonSchema for BackgroundSpec {
    fn schema_name() -> Cow<'static, str> {
        "BackgroundSpec".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let color = generator.subschema_for::<Color>();
        let map = generator.subschema_for::<BackgroundMap>();
        json_schema!({
            "description": "A colour [r, g, b], {sky: {..}} or {environment: {..}}.",
            "oneOf": [color, map]
        })
    }
}

fn default_zenith() -> Color {
    Color([0.2, 0.4, 0.9])
}

fn default_horizon() -> Color {
    Color([0.8, 0.9, 1.0])
}

/// A vertical gradient: horizon to zenith above, horizon to nadir below, linear in the sine of
/// the elevation.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SkySpec {
    /// Colour straight up. Default [0.2, 0.4, 0.9].
    #[serde(default = "default_zenith")]
    pub zenith: Color,
    /// Colour at the horizon. Default [0.8, 0.9, 1].
    #[serde(default = "default_horizon")]
    pub horizon: Color,
    /// Colour straight down. Default: the horizon colour.
    pub nadir: Option<Color>,
    /// Towards the zenith. Default [0, 0, 1].
    #[serde(default = "z_axis")]
    pub up: Direction,
}

fn default_front() -> Direction {
    Direction([0.0, 1.0, 0.0])
}

/// An equirectangular environment image.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// The image (.hdr or .exr), relative to this scene file.
    pub file: Located<String>,
    /// The direction the image's top row looks. Default [0, 0, 1].
    #[serde(default = "z_axis")]
    pub up: Direction,
    /// The direction the image's centre looks (made perpendicular to `up`). Default [0, 1, 0].
    #[serde(default = "default_front")]
    pub front: Direction,
    /// Multiplies the image. Default 1.
    #[serde(default = "one_weight")]
    pub intensity: NonNegative,
}

/// Fog: the radiance of a hit at distance t is blended towards `color`.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum FogSpec {
    /// Keeps exp(-t / distance) of the radiance (POV-Ray's fog).
    Exponential { color: Color, distance: Positive },
    /// VMD's linear depth cueing: full radiance up to `start`, only fog from `end` on.
    Linear {
        color: Color,
        start: NonNegative,
        end: Located<Positive>,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum FilterKindSpec {
    Box,
    Tent,
    Gaussian,
    Mitchell,
}

/// A reconstruction filter.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FilterSpec {
    /// box, tent, gaussian (sigma = radius / 3) or mitchell (B = C = 1/3).
    pub kind: FilterKindSpec,
    /// Support half-width in pixels, >= 0.5. Default 0.5 (box), 1 (tent), 1.5 (gaussian), 2
    /// (mitchell).
    pub radius: Option<Located<Positive>>,
}

fn default_threshold() -> NonNegative {
    NonNegative(0.1)
}

fn default_subdivisions() -> Subdivisions {
    Subdivisions(3)
}

/// POV-Ray's adaptive supersampling (method 1).
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveSpec {
    /// Subdivide where corner colours differ by more than this (sum over channels). Default 0.1.
    #[serde(default = "default_threshold")]
    pub threshold: NonNegative,
    /// Subdivision levels, 0 to 6. Default 3.
    #[serde(default = "default_subdivisions")]
    pub depth: Subdivisions,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EncodingSpec {
    Linear,
    Srgb,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ToneMapSpec {
    Clamp,
    Reinhard,
    Aces,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ExrSpec {
    Half,
    Float,
}

fn one_weight() -> NonNegative {
    NonNegative(1.0)
}
