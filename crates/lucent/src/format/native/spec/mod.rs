//! The native scene format's syntax as Rust types: what serde reads and what `lucent schema`
//! describes. Meaning (defaults, how values combine) is documented in docs/scene-format.md; the
//! loader (`super::load`) turns these into a [`crate::scene::Scene`].
//!
//! One file per part of a scene file: [`camera`], [`image`] settings, [`lights`], [`materials`]
//! with their [`textures`] and path-tracing [`bsdf`], [`objects`] (the shape registry, clipping) with their [`shapes`]'
//! parameters and [`transform`]s. [`one_kind`] reads the mappings that have exactly one kind key
//! (objects, textures, bump maps). Imports point one way, from later to earlier in: defaults,
//! one_kind, transform, textures, bsdf, materials, shapes, objects (camera, image and lights use only
//! defaults); all of them use `values` and `animation` beside this folder, which use none of it.

pub mod bsdf;
pub mod camera;
mod defaults;
pub mod image;
pub mod lights;
pub mod materials;
pub mod objects;
pub mod one_kind;
pub mod shapes;
pub mod textures;
pub mod transform;

pub use super::values::ScaleFactors;
pub use bsdf::{
    AlphaSpec, AlphaValue, BsdfSpec, ConductorSpec, DielectricSpec, DiffuseSpec, IorValue,
    MetallicRoughnessSpec, PlasticSpec, ThinDielectricSpec, UnitValue,
};
pub use camera::{CameraSpec, FovSpans, ProjectionSpec};
pub use image::{
    AdaptiveSpec, BackgroundSpec, EncodingSpec, EnvironmentSpec, ExrSpec, FilterKindSpec,
    FilterSpec, FogSpec, ImageSpec, IntegratorSpec, SkySpec, ToneMapSpec,
};
pub use lights::{
    AmbientOcclusionSpec, DirectionalLightSpec, DiscLightSpec, LightSpec, PointLightSpec,
    RectangleLightSpec, ShadowsSpec, SphereLightSpec, SpotLightSpec,
};
pub use materials::{FresnelSpec, HighlightSpec, MaterialRef, MaterialSpec};
pub use objects::{ClipList, ClipSpec, ObjectSpec, ShapeSpec, COMMON_KEYS};
pub use shapes::{
    BoxSpec, ConeSpec, ContainerSpec, CylinderSpec, DiscSpec, HeightFieldSpec, InfiniteConeSpec,
    InfiniteCylinderSpec, IsosurfaceSpec, MeshSpec, PlaneSpec, PolygonSpec, QuadricSpec,
    SphereSpec, TorusSpec,
};
pub use transform::{Rotation, TransformStep};

use super::animation::AnimationSpec;
use super::values::Located;
use schemars::JsonSchema;
use serde::Deserialize;
use std::collections::BTreeMap;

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
