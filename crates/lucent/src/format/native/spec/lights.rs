//! The `lights` list: one entry per light, each a mapping with one kind key (`point`, `spot`,
//! `rectangle`, ...) holding the light's keys. Every light also has `color`, `intensity` and
//! `shadows`, and every light at a place `inverse_square`: those keys are declared once, by
//! `light_spec!`, and read through [`Emits`].

use super::super::animation::Animated;
use super::super::values::{Color, Direction, LightSamples, NonNegative, Positive, Vector};
use super::defaults::animated_z_axis;
use schemars::JsonSchema;
use serde::Deserialize;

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

/// The keys every light has, as written.
pub struct Emission<'a> {
    pub color: &'a Animated<Color>,
    pub intensity: &'a Animated<NonNegative>,
    pub shadows: ShadowsSpec,
}

/// A light spec's [`Emission`] keys.
pub trait Emits {
    fn emission(&self) -> Emission<'_>;
}

/// Declares a light spec: its own keys, then the keys every light has, `color`, `intensity`,
/// `inverse_square` (when named: a directional light has no distance) and `shadows`, in this
/// order (messages about unknown keys list the keys so).
macro_rules! light_spec {
    ($(#[$doc:meta])* $name:ident { $($own:tt)* } $(, $inverse_square:ident)?) => {
        $(#[$doc])*
        #[derive(Clone, Debug, Deserialize, JsonSchema)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($own)*
            /// Intensity per channel (of the whole light, for an area light). Default [1, 1, 1].
            #[serde(default = "animated_white")]
            pub color: Animated<Color>,
            /// A factor on `color`. Default 1.
            #[serde(default = "unit_intensity")]
            pub intensity: Animated<NonNegative>,
            $(
                /// Light falls off as 1 / distance^2 (for an area light, each sample's; `color`
                /// is then the intensity at distance 1). Default false: the same at any distance.
                #[serde(default)]
                pub $inverse_square: bool,
            )?
            /// filtered (default), opaque or none.
            #[serde(default)]
            pub shadows: ShadowsSpec,
        }

        impl Emits for $name {
            fn emission(&self) -> Emission<'_> {
                Emission {
                    color: &self.color,
                    intensity: &self.intensity,
                    shadows: self.shadows,
                }
            }
        }
    };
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

light_spec! {
    /// A point light.
    PointLightSpec {
        pub position: Animated<Vector>,
    }, inverse_square
}

light_spec! {
    /// Parallel light from infinitely far away.
    DirectionalLightSpec {
        /// The direction the light travels in ([0, 0, -1]: straight down, with z up).
        pub direction: Animated<Direction>,
    }
}

light_spec! {
    /// A spot light: a point light shining into a cone.
    SpotLightSpec {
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
    }, inverse_square
}

light_spec! {
    /// A rectangular area light: `corner` with `edge_u` and `edge_v` (any parallelogram), or
    /// `center` with `size` [width, height], `normal` and optionally `width_axis`.
    RectangleLightSpec {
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
    }, inverse_square
}

light_spec! {
    /// A disc-shaped area light.
    DiscLightSpec {
        pub center: Animated<Vector>,
        /// Perpendicular to the disc. Default [0, 0, 1].
        #[serde(default = "animated_z_axis")]
        pub normal: Animated<Direction>,
        pub radius: Animated<Positive>,
        /// Strata per side: samples x samples shadow rays. 1 to 64, default 4.
        #[serde(default = "default_strata")]
        pub samples: LightSamples,
    }, inverse_square
}

light_spec! {
    /// A spherical area light.
    SphereLightSpec {
        pub center: Animated<Vector>,
        pub radius: Animated<Positive>,
        /// Strata per side: samples x samples shadow rays. 1 to 64, default 4.
        #[serde(default = "default_strata")]
        pub samples: LightSamples,
    }, inverse_square
}

// Not a `light_spec!`: its keys come in their own order (`samples` and `max_distance` before
// `shadows`) and it has no `inverse_square`.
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

impl Emits for AmbientOcclusionSpec {
    fn emission(&self) -> Emission<'_> {
        Emission {
            color: &self.color,
            intensity: &self.intensity,
            shadows: self.shadows,
        }
    }
}
