//! The native scene format's syntax as Rust types: what serde reads and what `lucent schema`
//! describes. Meaning (defaults, how values combine) is documented in docs/scene-format.md; the
//! loader (`super::load`) turns these into a [`crate::scene::Scene`].

use super::animation::{track_schema, Animated, AnimationSpec, EndTangents, Interpolation, Keys};
use super::texture_spec::{BumpSpec, ColorValue, ScalarValue};
use super::values::{
    BitDepth, Color, Depth, Direction, LightSamples, Located, NonNegative, Number, Pixels,
    Positive, Samples, Subdivisions, Vector,
};
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, value::MapAccessDeserializer, value::SeqAccessDeserializer, Deserializer};
use serde::Deserialize;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fmt;

/// A lucent scene: camera, image settings, lights, named materials, reusable definitions and the
/// objects to render.
#[derive(Clone, Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Scene files whose lights, materials, definitions and objects are added to this one; paths
    /// are relative to this file. Camera and image settings of this file take precedence.
    #[serde(default)]
    pub include: Vec<Located<String>>,
    pub camera: Option<Located<CameraSpec>>,
    /// How frame numbers map to time for keyframed values (see docs/scene-format.md,
    /// "Animation"). Like the camera, the root file's wins.
    #[serde(default)]
    pub animation: Option<Located<AnimationSpec>>,
    pub image: Option<Located<ImageSpec>>,
    #[serde(default)]
    pub lights: Vec<Located<LightSpec>>,
    /// Named materials, referred to by name from objects.
    #[serde(default)]
    pub materials: BTreeMap<Located<String>, MaterialSpec>,
    /// Named lists of objects, placed any number of times with `instance`; every instance shares
    /// the geometry.
    #[serde(default)]
    pub definitions: BTreeMap<Located<String>, Vec<Located<ObjectSpec>>>,
    #[serde(default)]
    pub objects: Vec<Located<ObjectSpec>>,
}

fn default_up() -> Direction {
    Direction([0.0, 0.0, 1.0])
}

fn animated_up() -> Animated<Direction> {
    default_up().into()
}

fn default_fov() -> Animated<Positive> {
    Positive(45.0).into()
}

/// A camera looking from `position` at `look_at`: pinhole, thin lens (depth of field),
/// orthographic or 360-degree panorama.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    pub position: Animated<Vector>,
    pub look_at: Animated<Vector>,
    /// Which way is up in the image (need not be perpendicular to the view). Default [0, 0, 1].
    #[serde(default = "animated_up")]
    pub up: Animated<Direction>,
    /// Horizontal field of view in degrees, 0 < fov < 180. Default 45.
    #[serde(default = "default_fov")]
    pub fov: Animated<Positive>,
    /// What the field of view spans: the image edges (default) or the centres of the outermost
    /// pixel columns (NFF's convention).
    #[serde(default)]
    pub fov_spans: FovSpans,
    /// perspective (default), orthographic or panorama (equirectangular 360 x 180 degrees).
    #[serde(default)]
    pub projection: ProjectionSpec,
    /// Perspective only: radius of the lens in world units; > 0 gives depth of field (a thin
    /// lens). Default 0 (a pinhole).
    pub aperture: Option<Located<Animated<NonNegative>>>,
    /// With an aperture: distance of the sharp plane along the view. Default: the distance to
    /// `look_at`.
    pub focus_distance: Option<Located<Animated<Positive>>>,
    /// Orthographic only: the horizontal extent of the view in world units. Default: the width
    /// the fov spans at the distance of `look_at`.
    pub view_width: Option<Located<Animated<Positive>>>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ProjectionSpec {
    #[default]
    Perspective,
    Orthographic,
    Panorama,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum FovSpans {
    #[default]
    Edges,
    PixelCentres,
}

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
    #[serde(default = "default_up")]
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
    #[serde(default = "default_up")]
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

fn white() -> Color {
    Color([1.0, 1.0, 1.0])
}

/// How shadow rays toward a light treat what they meet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ShadowsSpec {
    /// Transmitting surfaces tint the light by colour x transmission; opaque ones block it.
    #[default]
    Filtered,
    /// Any surface blocks the light (as NFF / SPD scenes render).
    Opaque,
    /// No shadows from this light.
    None,
}

fn animated_white() -> Animated<Color> {
    white().into()
}

fn animated_zero() -> Animated<NonNegative> {
    NonNegative(0.0).into()
}

fn unit_intensity() -> Animated<NonNegative> {
    NonNegative(1.0).into()
}

fn default_strata() -> LightSamples {
    LightSamples(4)
}

/// A light of one kind. Every kind has `color` (default [1, 1, 1]), `intensity` (a factor on
/// the colour, default 1) and `shadows` (default filtered).
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum LightSpec {
    /// A point light; no falloff unless `inverse_square`.
    Point(PointLightSpec),
    /// Parallel light (a sun) travelling along `direction`.
    Directional(DirectionalLightSpec),
    /// A point light limited to a cone, with a soft edge.
    Spot(SpotLightSpec),
    /// An area light: a rectangle (parallelogram), soft shadows.
    Rectangle(RectangleLightSpec),
    /// An area light: a disc, soft shadows.
    Disc(DiscLightSpec),
    /// An area light: a sphere, soft shadows.
    Sphere(SphereLightSpec),
    /// Sky light with ambient occlusion: cosine-weighted samples over each surface's hemisphere.
    AmbientOcclusion(AmbientOcclusionSpec),
    /// Light reaching every surface from everywhere, without shadows: it multiplies each
    /// surface's colour and diffuse weight. Several ambient entries add up.
    Ambient { color: Animated<Color> },
}

/// A point light.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointLightSpec {
    pub position: Animated<Vector>,
    /// Intensity per channel. Default [1, 1, 1].
    #[serde(default = "animated_white")]
    pub color: Animated<Color>,
    /// A factor on `color`. Default 1.
    #[serde(default = "unit_intensity")]
    pub intensity: Animated<NonNegative>,
    /// Light falls off as 1 / distance^2 (`color` is then the intensity at distance 1). Default
    /// false: the same at any distance.
    #[serde(default)]
    pub inverse_square: bool,
    /// filtered (default), opaque or none.
    #[serde(default)]
    pub shadows: ShadowsSpec,
}

/// Parallel light from infinitely far away.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DirectionalLightSpec {
    /// The direction the light travels in ([0, 0, -1]: straight down, with z up).
    pub direction: Animated<Direction>,
    /// Intensity per channel. Default [1, 1, 1].
    #[serde(default = "animated_white")]
    pub color: Animated<Color>,
    /// A factor on `color`. Default 1.
    #[serde(default = "unit_intensity")]
    pub intensity: Animated<NonNegative>,
    /// filtered (default), opaque or none.
    #[serde(default)]
    pub shadows: ShadowsSpec,
}

/// A spot light: a point light shining into a cone.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpotLightSpec {
    pub position: Animated<Vector>,
    /// The cone's axis, away from the light. Give this or `point_at`.
    #[serde(default)]
    pub direction: Option<Animated<Direction>>,
    /// A point on the cone's axis. Give this or `direction`.
    #[serde(default)]
    pub point_at: Option<Animated<Vector>>,
    /// Half-angle of the cone in degrees (0 < angle < 180): no light beyond it.
    pub cone_angle: Animated<Positive>,
    /// Width in degrees of the soft edge inside the cone, over which the light fades smoothly
    /// to 0 (0 <= penumbra <= cone_angle). Default 0: a sharp edge.
    #[serde(default = "animated_zero")]
    pub penumbra_angle: Animated<NonNegative>,
    /// Intensity per channel. Default [1, 1, 1].
    #[serde(default = "animated_white")]
    pub color: Animated<Color>,
    /// A factor on `color`. Default 1.
    #[serde(default = "unit_intensity")]
    pub intensity: Animated<NonNegative>,
    /// Light falls off as 1 / distance^2. Default false.
    #[serde(default)]
    pub inverse_square: bool,
    /// filtered (default), opaque or none.
    #[serde(default)]
    pub shadows: ShadowsSpec,
}

/// A rectangular area light: `corner` with `edge_u` and `edge_v` (any parallelogram), or
/// `center` with `size` [width, height], `normal` and optionally `width_axis`.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RectangleLightSpec {
    /// One corner (with `edge_u` and `edge_v`).
    #[serde(default)]
    pub corner: Option<Animated<Vector>>,
    /// The edge from `corner` to the next corner.
    #[serde(default)]
    pub edge_u: Option<Animated<Vector>>,
    /// The other edge from `corner`.
    #[serde(default)]
    pub edge_v: Option<Animated<Vector>>,
    /// The centre (with `size`).
    #[serde(default)]
    pub center: Option<Animated<Vector>>,
    /// [width, height], both > 0.
    #[serde(default)]
    pub size: Option<[Positive; 2]>,
    /// Perpendicular to the rectangle (with `center`). Default [0, 0, 1].
    #[serde(default)]
    pub normal: Option<Animated<Direction>>,
    /// Which way the width runs (with `center`; projected onto the rectangle's plane). Default:
    /// x, or y when the normal is along x.
    #[serde(default)]
    pub width_axis: Option<Direction>,
    /// Strata per side: samples x samples shadow rays. 1 to 64, default 4.
    #[serde(default = "default_strata")]
    pub samples: LightSamples,
    /// Intensity per channel (of the whole light). Default [1, 1, 1].
    #[serde(default = "animated_white")]
    pub color: Animated<Color>,
    /// A factor on `color`. Default 1.
    #[serde(default = "unit_intensity")]
    pub intensity: Animated<NonNegative>,
    /// Each sample's light falls off as 1 / distance^2. Default false.
    #[serde(default)]
    pub inverse_square: bool,
    /// filtered (default), opaque or none.
    #[serde(default)]
    pub shadows: ShadowsSpec,
}

/// A disc-shaped area light.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DiscLightSpec {
    pub center: Animated<Vector>,
    /// Perpendicular to the disc. Default [0, 0, 1].
    #[serde(default = "animated_up")]
    pub normal: Animated<Direction>,
    pub radius: Animated<Positive>,
    /// Strata per side: samples x samples shadow rays. 1 to 64, default 4.
    #[serde(default = "default_strata")]
    pub samples: LightSamples,
    /// Intensity per channel (of the whole light). Default [1, 1, 1].
    #[serde(default = "animated_white")]
    pub color: Animated<Color>,
    /// A factor on `color`. Default 1.
    #[serde(default = "unit_intensity")]
    pub intensity: Animated<NonNegative>,
    /// Each sample's light falls off as 1 / distance^2. Default false.
    #[serde(default)]
    pub inverse_square: bool,
    /// filtered (default), opaque or none.
    #[serde(default)]
    pub shadows: ShadowsSpec,
}

/// A spherical area light.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SphereLightSpec {
    pub center: Animated<Vector>,
    pub radius: Animated<Positive>,
    /// Strata per side: samples x samples shadow rays. 1 to 64, default 4.
    #[serde(default = "default_strata")]
    pub samples: LightSamples,
    /// Intensity per channel (of the whole light). Default [1, 1, 1].
    #[serde(default = "animated_white")]
    pub color: Animated<Color>,
    /// A factor on `color`. Default 1.
    #[serde(default = "unit_intensity")]
    pub intensity: Animated<NonNegative>,
    /// Each sample's light falls off as 1 / distance^2. Default false.
    #[serde(default)]
    pub inverse_square: bool,
    /// filtered (default), opaque or none.
    #[serde(default)]
    pub shadows: ShadowsSpec,
}

/// Sky light with ambient occlusion.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AmbientOcclusionSpec {
    /// The sky's colour: what an unoccluded surface receives (times its diffuse colour).
    /// Default [1, 1, 1].
    #[serde(default = "animated_white")]
    pub color: Animated<Color>,
    /// A factor on `color`. Default 1.
    #[serde(default = "unit_intensity")]
    pub intensity: Animated<NonNegative>,
    /// Strata per side: samples x samples rays per shaded point. 1 to 64, default 4.
    #[serde(default = "default_strata")]
    pub samples: LightSamples,
    /// Occluders farther than this do not count. Default: unlimited.
    #[serde(default)]
    pub max_distance: Option<Positive>,
    /// filtered (default), opaque or none.
    #[serde(default)]
    pub shadows: ShadowsSpec,
}

fn unit_ior() -> Positive {
    Positive(1.0)
}

fn one_weight() -> NonNegative {
    NonNegative(1.0)
}

fn zero_weight() -> NonNegative {
    NonNegative(0.0)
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

/// One step of a transform; a transform is a list of steps applied in the order written.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum TransformStep {
    /// Move by [x, y, z].
    Translate(Animated<Vector>),
    /// Rotate about the x, then y, then z axis by [x, y, z] degrees, or `{axis, angle}`.
    Rotate(Rotation),
    /// Scale uniformly by a number, or per axis by [x, y, z]; factors must not be zero.
    Scale(Animated<ScaleFactors>),
    /// A raw affine matrix: 3 or 4 rows of 4 numbers (row-major, acting on column vectors; a
    /// fourth row must be [0, 0, 0, 1]). It must be invertible.
    Matrix(Vec<[Number; 4]>),
}

#[derive(Clone, Debug)]
pub enum Rotation {
    Euler(Animated<Vector>),
    AxisAngle {
        axis: Animated<Direction>,
        angle: Animated<Number>,
    },
}

/// A rotation written as a mapping: `{axis, angle}` or keyframed Euler angles.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RotationMap {
    axis: Option<Animated<Direction>>,
    angle: Option<Animated<Number>>,
    keyframes: Option<Keys<Vector>>,
    interpolation: Option<Interpolation>,
    end_tangents: Option<EndTangents>,
}

/// A rotation as written, before its place is known.
enum RotationWritten {
    Euler([f32; 3]),
    Map(Box<RotationMap>),
}

impl<'de> Deserialize<'de> for RotationWritten {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = RotationWritten;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("[x, y, z] angles in degrees, {axis: [x, y, z], angle: degrees}, or {keyframes: [[time, [x, y, z]], ...]}")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                let [x, y, z] = <[Number; 3]>::deserialize(SeqAccessDeserializer::new(seq))?;
                Ok(RotationWritten::Euler([x.0, y.0, z.0]))
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                RotationMap::deserialize(MapAccessDeserializer::new(map))
                    .map(|m| RotationWritten::Map(Box::new(m)))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl<'de> Deserialize<'de> for Rotation {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let written = serde_saphyr::Spanned::<RotationWritten>::deserialize(deserializer)?;
        let (line, column) = (
            written.referenced.line() as usize,
            written.referenced.column() as usize,
        );
        match written.value {
            RotationWritten::Map(map) => rotation_from_map(*map, line, column),
            RotationWritten::Euler(angles) => Ok(Rotation::Euler(Vector(angles).into())),
        }
    }
}

/// The rotation a mapping gives: `{axis, angle}`, or keyframed Euler angles written at
/// `line`:`column`.
fn rotation_from_map<E: de::Error>(
    map: RotationMap,
    line: usize,
    column: usize,
) -> Result<Rotation, E> {
    match map {
        RotationMap {
            axis: Some(axis),
            angle: Some(angle),
            keyframes: None,
            interpolation: None,
            end_tangents: None,
        } => Ok(Rotation::AxisAngle { axis, angle }),
        RotationMap {
            axis: None,
            angle: None,
            keyframes: Some(keys),
            interpolation,
            end_tangents,
        } => Ok(Rotation::Euler(Animated::keyed(
            keys,
            interpolation.unwrap_or_default(),
            end_tangents.unwrap_or_default(),
            line,
            column,
        ))),
        _ => Err(E::custom(
            "a rotation mapping is either {axis, angle} (each may be keyframed) or {keyframes: [[time, [x, y, z]], ...]} of Euler angles",
        )),
    }
}

impl JsonSchema for Rotation {
    fn schema_name() -> Cow<'static, str> {
        "Rotation".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let vector = generator.subschema_for::<Vector>();
        let direction = generator.subschema_for::<Animated<Direction>>();
        let angle = generator.subschema_for::<Animated<Number>>();
        let keyed = track_schema(generator, vector.clone());
        json_schema!({
            "oneOf": [
                vector,
                {"type": "object", "additionalProperties": false, "required": ["axis", "angle"],
                 "properties": {"axis": direction, "angle": angle}},
                keyed
            ]
        })
    }
}

#[derive(Clone, Debug)]
pub struct ScaleFactors(pub [f32; 3]);

impl<'de> Deserialize<'de> for ScaleFactors {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        fn check<E: de::Error>(factors: [f32; 3]) -> Result<ScaleFactors, E> {
            if factors.iter().all(|f| *f != 0.0 && f.is_finite()) {
                Ok(ScaleFactors(factors))
            } else {
                Err(E::custom(
                    "a scale factor is zero: the transform would flatten the object (degenerate)",
                ))
            }
        }
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = ScaleFactors;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a scale factor or [x, y, z] factors")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScaleFactors, E> {
                check([v as f32; 3])
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScaleFactors, E> {
                check([v as f32; 3])
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ScaleFactors, E> {
                check([v as f32; 3])
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<ScaleFactors, A::Error> {
                let [x, y, z] = <[Number; 3]>::deserialize(SeqAccessDeserializer::new(seq))?;
                check([x.0, y.0, z.0])
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl JsonSchema for ScaleFactors {
    fn schema_name() -> Cow<'static, str> {
        "ScaleFactors".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let vector = generator.subschema_for::<Vector>();
        json_schema!({"oneOf": [{"type": "number"}, vector]})
    }
}

/// A region of space that clips an object (see docs/scene-format.md, "Clipping").
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum ClipSpec {
    Box {
        min: Vector,
        max: Vector,
    },
    Sphere {
        #[serde(default)]
        center: Option<Vector>,
        radius: Positive,
    },
    /// Keeps the side of the plane n . q = distance that the normal points away from.
    Plane {
        normal: Direction,
        #[serde(default)]
        distance: Option<Number>,
    },
}

/// One clip region or a list of them.
#[derive(Clone, Debug, Default)]
pub struct ClipList(pub Vec<ClipSpec>);

impl<'de> Deserialize<'de> for ClipList {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = ClipList;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a clip region (box, sphere or plane) or a list of them")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<ClipList, A::Error> {
                Vec::<ClipSpec>::deserialize(SeqAccessDeserializer::new(seq)).map(ClipList)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<ClipList, A::Error> {
                ClipSpec::deserialize(MapAccessDeserializer::new(map)).map(|c| ClipList(vec![c]))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl JsonSchema for ClipList {
    fn schema_name() -> Cow<'static, str> {
        "ClipList".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let one = generator.subschema_for::<ClipSpec>();
        json_schema!({"oneOf": [one, {"type": "array", "items": one}]})
    }
}

fn origin() -> Vector {
    Vector([0.0; 3])
}

fn z_axis() -> Direction {
    Direction([0.0, 0.0, 1.0])
}

fn yes() -> bool {
    true
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    #[serde(default = "origin")]
    pub center: Vector,
    pub radius: Positive,
    /// Only the inside is visible (NFF's negative radius). Default false.
    #[serde(default)]
    pub inside_only: bool,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub min: Vector,
    pub max: Vector,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CylinderSpec {
    pub base: Vector,
    pub top: Vector,
    pub radius: Positive,
    /// No end caps (NFF's cylinders are open). Default false.
    #[serde(default)]
    pub open: bool,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConeSpec {
    pub base: Vector,
    pub base_radius: NonNegative,
    pub apex: Vector,
    #[serde(default = "zero_weight")]
    pub apex_radius: NonNegative,
    /// No end caps (NFF's cones are open). Default false.
    #[serde(default)]
    pub open: bool,
    /// Only the inside is visible (NFF's negative radii); only for open cones. Default false.
    #[serde(default)]
    pub inside_only: bool,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DiscSpec {
    #[serde(default = "origin")]
    pub center: Vector,
    #[serde(default = "z_axis")]
    pub normal: Direction,
    pub radius: Positive,
    /// A hole of this radius in the middle makes a ring. Default 0.
    #[serde(default = "zero_weight")]
    pub inner_radius: NonNegative,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlaneSpec {
    pub normal: Direction,
    /// The plane is n . q = distance with n normalised. Default 0.
    #[serde(default)]
    pub distance: Option<Number>,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PolygonSpec {
    /// Three or more vertices in order around a planar polygon (convex or not).
    pub vertices: Vec<Vector>,
    /// Optional vertex normals for smooth shading (NFF `pp`).
    #[serde(default)]
    pub normals: Option<Vec<Direction>>,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// A Wavefront OBJ file (relative to the scene file). Either `file` or `vertices` and
    /// `triangles`.
    #[serde(default)]
    pub file: Option<Located<String>>,
    #[serde(default)]
    pub vertices: Option<Vec<Vector>>,
    /// Vertex indices (from 0), three per triangle.
    #[serde(default)]
    pub triangles: Option<Vec<[u32; 3]>>,
    /// One normal per vertex.
    #[serde(default)]
    pub normals: Option<Vec<Direction>>,
    /// One [u, v] per vertex.
    #[serde(default)]
    pub uvs: Option<Vec<[Number; 2]>>,
    /// Interpolate vertex normals (computed from the faces when the mesh has none). Default true.
    #[serde(default = "yes")]
    pub smooth: bool,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TorusSpec {
    #[serde(default = "origin")]
    pub center: Vector,
    /// The axis through the hole. Default [0, 0, 1].
    #[serde(default = "z_axis")]
    pub axis: Direction,
    /// Distance from the centre to the middle of the tube.
    pub major_radius: Positive,
    /// Radius of the tube.
    pub minor_radius: Positive,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct QuadricSpec {
    /// [A, B, C, D, E, F, G, H, I, J] of A x^2 + B y^2 + C z^2 + D xy + E xz + F yz + G x + H y
    /// + I z + J = 0; inside is where the sum is negative.
    pub coefficients: [Number; 10],
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InfiniteCylinderSpec {
    #[serde(default = "origin")]
    pub point: Vector,
    #[serde(default = "z_axis")]
    pub axis: Direction,
    pub radius: Positive,
}

#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InfiniteConeSpec {
    #[serde(default = "origin")]
    pub apex: Vector,
    /// The cone opens from the apex along this axis (one nappe). Default [0, 0, 1].
    #[serde(default = "z_axis")]
    pub axis: Direction,
    /// Angle between the axis and the surface in degrees, 0 < angle < 90.
    pub half_angle: Positive,
}

fn default_resolution() -> [Pixels; 2] {
    [Pixels(256), Pixels(256)]
}

/// A height field over the unit square x, y in [0, 1] (z up), from a grayscale image or a
/// function of x and y.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HeightFieldSpec {
    /// A PNG (8 or 16 bit) or TGA image (relative to the scene file), its top row at y = 1;
    /// heights in [0, 1]: gray value / maximum, 16-bit colour luminance, 8-bit colour
    /// (256 red + green) / 65535 (POV-Ray's encoding).
    #[serde(default)]
    pub image: Option<Located<String>>,
    /// A function of x and y (see `isosurface` for the syntax) giving the height.
    #[serde(default)]
    pub function: Option<Located<String>>,
    /// Samples [columns, rows] of the function over the unit square. Default [256, 256].
    #[serde(default = "default_resolution")]
    pub resolution: [Pixels; 2],
    /// Named numbers the function may use.
    #[serde(default)]
    pub parameters: BTreeMap<String, Number>,
    /// Interpolate normals across cells. Default false.
    #[serde(default)]
    pub smooth: bool,
    /// The surface below this height is removed. Default: none.
    #[serde(default)]
    pub water_level: Option<Number>,
}

/// Where an isosurface is looked for.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum ContainerSpec {
    Box {
        min: Vector,
        max: Vector,
    },
    Sphere {
        #[serde(default)]
        center: Option<Vector>,
        radius: Positive,
    },
}

/// The surface f(x, y, z) = threshold of a function written in the scene, inside a container.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct IsosurfaceSpec {
    /// The function of x, y and z: numbers, + - * / ^, parentheses, sin cos tan asin acos atan
    /// atan2 sqrt abs min max pow exp log floor ceil mod noise3d, and the parameters.
    pub function: Located<String>,
    /// Default 0. Inside is where the function is below it.
    #[serde(default)]
    pub threshold: Option<Number>,
    pub container: ContainerSpec,
    /// Named numbers the function may use.
    #[serde(default)]
    pub parameters: BTreeMap<String, Number>,
}

#[derive(Clone, Debug)]
pub enum ShapeSpec {
    Sphere(SphereSpec),
    Box(BoxSpec),
    Cylinder(CylinderSpec),
    Cone(ConeSpec),
    Disc(DiscSpec),
    Plane(PlaneSpec),
    Polygon(PolygonSpec),
    Triangle(PolygonSpec),
    Mesh(Box<MeshSpec>),
    Torus(TorusSpec),
    Quadric(QuadricSpec),
    InfiniteCylinder(InfiniteCylinderSpec),
    InfiniteCone(InfiniteConeSpec),
    Group(Vec<Located<ObjectSpec>>),
    Instance(Located<String>),
    HeightField(Box<HeightFieldSpec>),
    Isosurface(Box<IsosurfaceSpec>),
    Union(Vec<Located<ObjectSpec>>),
    Intersection(Vec<Located<ObjectSpec>>),
    Difference(Vec<Located<ObjectSpec>>),
}

/// The object keys, each with its schema; a closure per key so the list is written once.
type SchemaOf = fn(&mut SchemaGenerator) -> Schema;

pub const SHAPE_KEYS: &[(&str, SchemaOf, &str)] = &[
    ("sphere", |g| g.subschema_for::<SphereSpec>(), "A sphere."),
    (
        "box",
        |g| g.subschema_for::<BoxSpec>(),
        "An axis-aligned box (rotate it with a transform).",
    ),
    (
        "cylinder",
        |g| g.subschema_for::<CylinderSpec>(),
        "A finite cylinder, capped unless open.",
    ),
    (
        "cone",
        |g| g.subschema_for::<ConeSpec>(),
        "A finite (truncated) cone, capped unless open.",
    ),
    (
        "disc",
        |g| g.subschema_for::<DiscSpec>(),
        "A disc, or a ring with an inner radius.",
    ),
    (
        "plane",
        |g| g.subschema_for::<PlaneSpec>(),
        "An infinite plane.",
    ),
    (
        "polygon",
        |g| g.subschema_for::<PolygonSpec>(),
        "A planar polygon.",
    ),
    (
        "triangle",
        |g| g.subschema_for::<PolygonSpec>(),
        "A triangle (three vertices).",
    ),
    (
        "mesh",
        |g| g.subschema_for::<MeshSpec>(),
        "A triangle mesh, inline or from an OBJ file.",
    ),
    ("torus", |g| g.subschema_for::<TorusSpec>(), "A torus."),
    (
        "quadric",
        |g| g.subschema_for::<QuadricSpec>(),
        "A general quadric surface (infinite).",
    ),
    (
        "infinite_cylinder",
        |g| g.subschema_for::<InfiniteCylinderSpec>(),
        "An infinite cylinder.",
    ),
    (
        "infinite_cone",
        |g| g.subschema_for::<InfiniteConeSpec>(),
        "An infinite cone (one nappe).",
    ),
    (
        "group",
        |g| g.subschema_for::<Vec<ObjectSpec>>(),
        "Objects sharing a transform and a default material.",
    ),
    (
        "instance",
        |_| json_schema!({"type": "string"}),
        "A placement of a definition, by name.",
    ),
    (
        "height_field",
        |g| g.subschema_for::<HeightFieldSpec>(),
        "A height field from an image or a function over the unit square.",
    ),
    (
        "isosurface",
        |g| g.subschema_for::<IsosurfaceSpec>(),
        "The surface where a function written in the scene equals a threshold.",
    ),
    (
        "union",
        |g| g.subschema_for::<Vec<ObjectSpec>>(),
        "CSG: everything inside any of the objects.",
    ),
    (
        "intersection",
        |g| g.subschema_for::<Vec<ObjectSpec>>(),
        "CSG: what is inside all of the objects.",
    ),
    (
        "difference",
        |g| g.subschema_for::<Vec<ObjectSpec>>(),
        "CSG: the first object minus all the others.",
    ),
];

/// Keys every object may carry besides its shape.
pub const COMMON_KEYS: &[&str] = &["material", "transform", "clip"];

/// An object: one shape key, plus optional `material`, `transform` and `clip`.
#[derive(Clone, Debug)]
pub struct ObjectSpec {
    pub shape: ShapeSpec,
    pub material: Option<Located<MaterialRef>>,
    pub transform: Vec<TransformStep>,
    pub clip: Vec<ClipSpec>,
}

impl<'de> Deserialize<'de> for ObjectSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = ObjectSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object: a mapping with one shape key (sphere, box, mesh, ...)")
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<ObjectSpec, A::Error> {
                let mut shape = None;
                let mut material = None;
                let mut transform = None;
                let mut clip = None;
                while let Some(key) = map.next_key::<String>()? {
                    let kind = key.as_str();
                    match kind {
                        "material" if material.is_none() => material = Some(map.next_value()?),
                        "transform" if transform.is_none() => transform = Some(map.next_value()?),
                        "clip" if clip.is_none() => clip = Some(map.next_value::<ClipList>()?.0),
                        "material" | "transform" | "clip" => {
                            return Err(de::Error::custom(format!("duplicate key `{kind}`")))
                        }
                        _ if SHAPE_KEYS.iter().any(|(k, _, _)| *k == kind) => {
                            if let Some((first, _)) = &shape {
                                return Err(de::Error::custom(format!(
                                    "an object has one shape, this one has `{first}` and `{kind}` (use a group for several)"
                                )));
                            }
                            let spec = match kind {
                                "sphere" => ShapeSpec::Sphere(map.next_value()?),
                                "box" => ShapeSpec::Box(map.next_value()?),
                                "cylinder" => ShapeSpec::Cylinder(map.next_value()?),
                                "cone" => ShapeSpec::Cone(map.next_value()?),
                                "disc" => ShapeSpec::Disc(map.next_value()?),
                                "plane" => ShapeSpec::Plane(map.next_value()?),
                                "polygon" => ShapeSpec::Polygon(map.next_value()?),
                                "triangle" => ShapeSpec::Triangle(map.next_value()?),
                                "mesh" => ShapeSpec::Mesh(map.next_value()?),
                                "torus" => ShapeSpec::Torus(map.next_value()?),
                                "quadric" => ShapeSpec::Quadric(map.next_value()?),
                                "infinite_cylinder" => {
                                    ShapeSpec::InfiniteCylinder(map.next_value()?)
                                }
                                "infinite_cone" => ShapeSpec::InfiniteCone(map.next_value()?),
                                "group" => ShapeSpec::Group(map.next_value()?),
                                "height_field" => ShapeSpec::HeightField(map.next_value()?),
                                "isosurface" => ShapeSpec::Isosurface(map.next_value()?),
                                "union" => ShapeSpec::Union(map.next_value()?),
                                "intersection" => ShapeSpec::Intersection(map.next_value()?),
                                "difference" => ShapeSpec::Difference(map.next_value()?),
                                _ => ShapeSpec::Instance(map.next_value()?),
                            };
                            shape = Some((key, spec));
                        }
                        _ => {
                            let known: Vec<&str> = SHAPE_KEYS
                                .iter()
                                .map(|(k, _, _)| *k)
                                .chain(COMMON_KEYS.iter().copied())
                                .collect();
                            return Err(de::Error::custom(format!(
                                "unknown object key `{kind}`{}; an object has one shape ({}) and may have {}",
                                super::did_you_mean(kind, &known),
                                SHAPE_KEYS.iter().map(|(k, _, _)| *k).collect::<Vec<_>>().join(", "),
                                COMMON_KEYS.join(", ")
                            )));
                        }
                    }
                }
                let Some((_, shape)) = shape else {
                    return Err(de::Error::custom(
                        "an object needs a shape key (sphere, box, cylinder, cone, disc, plane, polygon, triangle, mesh, torus, quadric, infinite_cylinder, infinite_cone, height_field, isosurface, union, intersection, difference, group or instance)",
                    ));
                };
                Ok(ObjectSpec {
                    shape,
                    material,
                    transform: transform.unwrap_or_default(),
                    clip: clip.unwrap_or_default(),
                })
            }
        }
        deserializer.deserialize_map(Visitor)
    }
}

impl JsonSchema for ObjectSpec {
    fn schema_name() -> Cow<'static, str> {
        "Object".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let material = generator.subschema_for::<MaterialRef>();
        let transform = generator.subschema_for::<Vec<TransformStep>>();
        let clip = generator.subschema_for::<ClipList>();
        let variants: Vec<Schema> = SHAPE_KEYS
            .iter()
            .map(|(key, schema_of, description)| {
                let shape = schema_of(generator);
                json_schema!({
                    "type": "object",
                    "description": description,
                    "required": [key],
                    "additionalProperties": false,
                    "properties": {
                        (*key): shape,
                        "material": material,
                        "transform": transform,
                        "clip": clip
                    }
                })
            })
            .collect();
        json_schema!({
            "description": "An object: one shape key, plus optional material, transform and clip.",
            "oneOf": variants
        })
    }
}
