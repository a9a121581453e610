//! The loader's state while it resolves a parse into a scene: the parsed files and their text,
//! the materials and definitions registered so far, what is being built, the warnings and the
//! time keyframed values are read at. Its work is spread over the files beside this one, each an
//! `impl Loader` block of one job (includes, camera, objects, shapes, CSG, definitions,
//! materials), which all depend on this file and not it on them.

use super::animation::{Animated, AnimationError, Keyable};
use super::source::Source;
use super::spec::{ObjectSpec, SceneFile};
use super::values::Located;
use crate::format::{LoadError, Warning};
use crate::material::Material;
use crate::shape::{Group, Shape};
use glam::Affine3A;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// Where a built definition puts things: its own shapes, and the instances it contains (placed
/// at the top level, composed with the instance's transform, so instancing is two levels deep).
#[derive(Default)]
pub(super) struct Sink {
    pub(super) shapes: Vec<Shape>,
    pub(super) materials: Vec<Option<u32>>,
    pub(super) ids: Vec<u32>,
    pub(super) instances: Vec<NestedInstance>,
}

/// An instance of a definition: where it is written, its placement and its material.
#[derive(Clone)]
pub(super) struct NestedInstance {
    pub(super) name: String,
    pub(super) file: usize,
    pub(super) line: usize,
    pub(super) column: usize,
    pub(super) definition_from_instance: Affine3A,
    pub(super) material: Option<u32>,
}

/// A definition's geometry, built once and shared by its instances.
pub(super) struct BuiltDefinition {
    pub(super) group: Option<Arc<Group>>,
    pub(super) instances: Vec<NestedInstance>,
}

/// A registered definition: where it is written, its objects and, once built, its geometry.
pub(super) struct Definition {
    pub(super) file: usize,
    pub(super) line: usize,
    pub(super) column: usize,
    pub(super) objects: Vec<Located<ObjectSpec>>,
    pub(super) built: Option<Arc<BuiltDefinition>>,
}

/// Decoded texture images by canonical path and encoding.
pub(super) type TextureCache =
    HashMap<(PathBuf, crate::texture::image::Encoding), Arc<crate::texture::image::TextureImage>>;

/// The loader's state (see the module docs).
#[derive(Default)]
pub(super) struct Loader {
    /// Shared by the frames of an animation, which resolve one parse.
    pub(super) sources: Arc<Vec<Source>>,
    /// (file index, parsed file), included files before the files that include them.
    pub(super) files: Vec<(usize, SceneFile)>,
    pub(super) materials: Vec<Material>,
    pub(super) material_names: HashMap<String, (u32, usize, usize, usize)>,
    pub(super) definitions: HashMap<String, Definition>,
    /// Definitions being built, to report instancing cycles.
    pub(super) building: Vec<String>,
    /// Instances placed at the top level so far (bounded by `MAX_PLACED_INSTANCES`).
    pub(super) placed_instances: u64,
    pub(super) warnings: Vec<Warning>,
    pub(super) next_id: u32,
    /// Texture images by file and encoding, each read once, shared by the frames of an
    /// animation (which resolve one parse) so that a run reads each image once.
    pub(super) images: Arc<std::sync::Mutex<TextureCache>>,
    /// Copies of textured materials per (material, placement transform bits).
    pub(super) placed_materials: HashMap<(u32, [u32; 12]), u32>,
    /// The time (seconds) keyframed values are resolved at.
    pub(super) time: f32,
    /// Whether the object being built has a normal-mapped material: its smooth meshes then
    /// get tangents, computed from their uvs where the data has none.
    pub(super) normal_mapped: bool,
}

/// The default material (white, diffuse) is material 0.
pub(super) const DEFAULT_MATERIAL: u32 = 0;

impl Loader {
    /// An animatable value at the loader's time; an interpolated value that fails its checks
    /// is reported at its track.
    pub(super) fn at<T: Keyable>(&self, file: usize, value: &Animated<T>) -> Result<T, LoadError> {
        value
            .at(self.time)
            .map_err(|e| self.animation_error(file, e))
    }

    pub(super) fn animation_error(&self, file: usize, e: AnimationError) -> LoadError {
        self.sources[file].error(e.line, e.column, e.message)
    }

    pub(super) fn warn(&mut self, file: usize, line: usize, message: String) {
        self.warnings.push(Warning {
            path: self.sources[file].path.clone(),
            line,
            message,
        });
    }
}
