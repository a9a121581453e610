//! lucent's native scene format: YAML (or JSON, which is YAML too) read through serde into the
//! types of [`spec`], then resolved into a [`Scene`](crate::scene::Scene): includes, named
//! materials, definitions and their instances, transforms and clipping. The complete reference
//! is docs/scene-format.md; `lucent schema` prints the JSON Schema derived from the same types.
//!
//! Every error names file:line:column and shows the offending line: syntax, wrong types, unknown
//! keys (with a "did you mean"), values out of range (checked as they are read, see [`values`]),
//! unknown material or definition names, missing files and include or instancing cycles.
//!
//! The reader in layers, each file using only files before it in this list:
//! - syntax: [`values`] (checked numbers and vectors), [`animation`] (keyframed values),
//!   [`spec`] (the scene file's types, the shape registry and the schema);
//! - reading: `source` (a file's text, errors pointing into it), `includes` (a file and the
//!   files it includes), `transforms`, `lights` (a light entry into a light);
//! - resolving, each an `impl Loader` over the state in `loader`: `camera` (camera and image
//!   settings), `bsdf` (a material's path-tracing BSDF), `materials` (with `whitted_fallback`,
//!   a BSDF's Whitted look), `meshes` (meshes and height fields), `shapes` (the other
//!   primitives), `objects` (placing objects), `csg`, `definitions` (and instances) and
//!   `resolve`, which runs them in order. Objects, CSG trees and definitions contain one
//!   another, so those three files call one another's methods (they import nothing from one
//!   another).
//!
//! This file holds the entry points: load, parse once and resolve per frame ([`Parsed`]), and
//! the schema.

pub mod animation;
mod bsdf;
mod camera;
mod csg;
mod definitions;
mod includes;
mod lights;
mod loader;
mod materials;
mod meshes;
mod objects;
mod resolve;
mod shapes;
mod source;
pub mod spec;
mod transforms;
pub mod values;
pub mod whitted_fallback;
pub(crate) mod write;

pub use crate::suggest::did_you_mean;
// The texture syntax's path before it moved into `spec`.
pub use spec::textures as texture_spec;
pub use write::nff_to_native;

use crate::format::{LoadError, Loaded};
use loader::{Loader, TextureCache};
use source::{read_text, Source};
use spec::SceneFile;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// Loads a native scene file (.yaml, .yml or .json) and everything it includes.
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    let text = read_text(path, None)?;
    load_text(&text, path)
}

/// Loads a native scene from text; `path` names it in messages and anchors relative paths.
pub fn load_text(text: &str, path: &Path) -> Result<Loaded, LoadError> {
    let mut loader = Loader::default();
    let root = loader.parse(text.to_string(), path.to_path_buf(), &mut Vec::new())?;
    loader.resolve(root)
}

/// As [`load_text`], also giving the index in
/// [`Scene::materials`](crate::scene::Scene::materials) of each named material (the Python
/// module adds objects by material name after loading).
pub fn load_text_with_material_names(
    text: &str,
    path: &Path,
) -> Result<(Loaded, HashMap<String, u32>), LoadError> {
    let mut loader = Loader::default();
    let root = loader.parse(text.to_string(), path.to_path_buf(), &mut Vec::new())?;
    loader.resolve_named(root)
}

/// Loads a native scene from text with its keyframed values at `time` (seconds).
pub fn load_text_at(text: &str, path: &Path, time: f32) -> Result<Loaded, LoadError> {
    parse_text(text, path)?.at_time(time)
}

/// Parses a native scene file and its includes once, to resolve at any time or frame.
pub fn parse(path: &Path) -> Result<Parsed, LoadError> {
    let text = read_text(path, None)?;
    parse_text(&text, path)
}

/// Parses a native scene from text once; `path` names it in messages and anchors relative paths.
pub fn parse_text(text: &str, path: &Path) -> Result<Parsed, LoadError> {
    let mut loader = Loader::default();
    let root = loader.parse(text.to_string(), path.to_path_buf(), &mut Vec::new())?;
    Ok(Parsed {
        sources: loader.sources,
        files: loader.files,
        root,
        images: loader.images,
    })
}

/// A parsed native scene (all its files), resolved into a [`Scene`](crate::scene::Scene) per
/// time: an animation parses once and builds each frame's scene (and BVH) from the same parse,
/// so frame n of a run is the scene `load_text_at` gives for frame n's time.
pub struct Parsed {
    sources: Arc<Vec<Source>>,
    files: Vec<(usize, SceneFile)>,
    root: usize,
    images: Arc<std::sync::Mutex<TextureCache>>,
}

impl Parsed {
    /// Frames per second of `animation` (the root file's, else the first included file's that
    /// has one; default 24).
    pub fn fps(&self) -> f32 {
        self.files
            .iter()
            .rev()
            .find_map(|(_, f)| f.animation.as_ref().map(|a| a.value.fps.0))
            .unwrap_or(24.0)
    }

    /// The time (seconds) of frame `frame`: frame / fps.
    pub fn time_of_frame(&self, frame: u64) -> f32 {
        animation::time_of_frame(frame, self.fps())
    }

    /// The scene at `time` seconds.
    pub fn at_time(&self, time: f32) -> Result<Loaded, LoadError> {
        let loader = Loader {
            sources: self.sources.clone(),
            files: self.files.clone(),
            images: self.images.clone(),
            time,
            ..Loader::default()
        };
        loader.resolve(self.root)
    }

    /// The scene of frame `frame`.
    pub fn frame(&self, frame: u64) -> Result<Loaded, LoadError> {
        self.at_time(self.time_of_frame(frame))
    }

    /// As [`Parsed::frame`], also giving the index in
    /// [`Scene::materials`](crate::scene::Scene::materials) of each named material (as
    /// [`load_text_with_material_names`]).
    pub fn frame_with_material_names(
        &self,
        frame: u64,
    ) -> Result<(Loaded, HashMap<String, u32>), LoadError> {
        let loader = Loader {
            sources: self.sources.clone(),
            files: self.files.clone(),
            images: self.images.clone(),
            time: self.time_of_frame(frame),
            ..Loader::default()
        };
        loader.resolve_named(self.root)
    }
}

/// The JSON Schema of the format, for editors.
pub fn schema() -> String {
    let schema = schemars::generate::SchemaSettings::draft2020_12()
        .into_generator()
        .into_root_schema_for::<SceneFile>();
    serde_json::to_string_pretty(&schema).unwrap_or_default()
}
