//! The `camera` entry: where the camera is, where it looks and how it projects.

use super::super::animation::Animated;
use super::super::values::{Direction, Located, NonNegative, Positive, Vector};
use super::defaults::animated_z_axis;
use schemars::JsonSchema;
use serde::Deserialize;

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
    #[serde(default = "animated_z_axis")]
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
