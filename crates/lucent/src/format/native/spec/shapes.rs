//! The parameters of each primitive shape, the value of its key in an object (`sphere:
//! {center, radius}`, `mesh: {file}`, ...). Which keys exist is the shape registry's business
//! ([`super::objects`]).

use super::super::values::{
    Color, Direction, Located, NonNegative, Number, Pixels, Positive, Vector,
};
use super::defaults::{yes, z_axis};
use schemars::JsonSchema;
use serde::Deserialize;
use std::collections::BTreeMap;

fn origin() -> Vector {
    Vector([0.0; 3])
}

fn zero_weight() -> NonNegative {
    NonNegative(0.0)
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
    /// A Wavefront OBJ or PLY file (relative to the scene file; a PLY file's vertex colours are
    /// read too). Either `file` or `vertices` and `triangles`.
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
    /// One linear [r, g, b] per vertex, shown by a material colour `{vertex_colors: {}}`.
    #[serde(default)]
    pub colors: Option<Vec<Color>>,
    /// One tangent [x, y, z, w] per vertex for a normal map (glTF's TANGENT: xyz along
    /// increasing u, w = 1 or -1 the side of the bitangent w n x t).
    #[serde(default)]
    pub tangents: Option<Vec<[Number; 4]>>,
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
