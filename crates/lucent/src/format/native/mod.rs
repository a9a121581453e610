//! lucent's native scene format: YAML (or JSON, which is YAML too) read through serde into the
//! types of [`spec`], then resolved into a [`Scene`]: includes, named materials, definitions and
//! their instances, transforms and clipping. The complete reference is docs/scene-format.md;
//! `lucent schema` prints the JSON Schema derived from the same types.
//!
//! Every error names file:line:column and shows the offending line: syntax, wrong types, unknown
//! keys (with a "did you mean"), values out of range (checked as they are read, see [`values`]),
//! unknown material or definition names, missing files and include or instancing cycles.

pub mod animation;
mod lights;
mod materials;
pub mod spec;
pub mod texture_spec;
pub mod values;
mod write;

pub use write::nff_to_native;

use super::{LoadError, Loaded, Location, Warning};
use crate::background::{Backdrop, EnvironmentError, EnvironmentMap, Fog, Sky};
use crate::camera::{Camera, Projection};
use crate::expr::Expression;
use crate::image::{Encoding, ExrPrecision, ToneMap};
use crate::material::Material;
use crate::sampling::{Adaptive, Filter, FilterKind};
use crate::scene::Scene;
use crate::shape::{
    polygon_shapes, ClipRegion, Clipped, Cone, Container, Csg, CsgError, CsgNode, CsgOperation,
    Cuboid, Disc, Group, HeightField, InfiniteCone, InfiniteCylinder, Isosurface, Plane, Quadric,
    Shape, Sphere, Torus, Transformed, TriangleMesh,
};
use animation::{Animated, AnimationError, Keyable};
use glam::{Affine3A, Mat3, Mat4, Quat, Vec2, Vec3, Vec4};
use spec::{
    BackgroundSpec, ClipSpec, EncodingSpec, ExrSpec, FilterKindSpec, FovSpans, MaterialRef,
    ObjectSpec, ProjectionSpec, Rotation, SceneFile, ShapeSpec, ToneMapSpec, TransformStep,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use values::{Located, Vector};

/// An error at `key` when it is given but not `allowed`.
fn forbid<T>(
    source: &Source,
    key: &Option<Located<T>>,
    allowed: bool,
    message: &str,
) -> Result<(), LoadError> {
    match key {
        Some(key) if !allowed => Err(source.error_at(key, message.to_string())),
        _ => Ok(()),
    }
}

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

/// As [`load_text`], also giving the index in [`Scene::materials`] of each named material (the
/// Python module adds objects by material name after loading).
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

/// A parsed native scene (all its files), resolved into a [`Scene`] per time: an animation
/// parses once and builds each frame's scene (and BVH) from the same parse, so frame n of a run
/// is the scene `load_text_at` gives for frame n's time.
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

    /// As [`Parsed::frame`], also giving the index in [`Scene::materials`] of each named
    /// material (as [`load_text_with_material_names`]).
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

/// " (did you mean `x`?)" for the candidate nearest to `word`, when one is near enough.
pub fn did_you_mean(word: &str, candidates: &[&str]) -> String {
    let best = candidates
        .iter()
        .map(|c| (edit_distance(word, c), *c))
        .min_by_key(|(d, _)| *d);
    match best {
        Some((d, c)) if d > 0 && d <= (word.chars().count().max(2) / 3 + 1) => {
            format!(" (did you mean `{c}`?)")
        }
        _ => String::new(),
    }
}

/// Levenshtein distance over characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1)
                .min(row[j] + 1)
                .min(diagonal + (ca != *cb) as usize);
            diagonal = above;
        }
    }
    row[b.len()]
}

fn read_text(path: &Path, from: Option<(&Source, usize, usize)>) -> Result<String, LoadError> {
    let message = match std::fs::read(path) {
        Ok(bytes) => match String::from_utf8(bytes) {
            Ok(text) => return Ok(text),
            Err(_) => "is not UTF-8 text, expected a YAML or JSON scene".to_string(),
        },
        Err(e) => crate::io::io_message(&e),
    };
    Err(match from {
        Some((source, line, column)) => source.error(
            line,
            column,
            format!("cannot read included file {}: {message}", path.display()),
        ),
        None => LoadError::File {
            path: path.to_path_buf(),
            message,
        },
    })
}

/// A parsed file's text, kept to quote lines in messages.
#[derive(Clone)]
struct Source {
    path: PathBuf,
    text: String,
}

impl Source {
    fn error(&self, line: usize, column: usize, message: String) -> LoadError {
        LoadError::At {
            location: Location {
                path: self.path.clone(),
                line,
                column,
                text: self
                    .text
                    .lines()
                    .nth(line.saturating_sub(1))
                    .unwrap_or("")
                    .to_string(),
            },
            message,
        }
    }

    fn error_at<T>(&self, at: &Located<T>, message: String) -> LoadError {
        self.error(at.line, at.column, message)
    }

    fn directory(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }
}

/// serde-saphyr's message without its location suffix, with a "did you mean" for unknown names.
fn yaml_message(error: &serde_saphyr::Error) -> String {
    let mut message = error.without_snippet().to_string();
    if let Some(at) = message.rfind(" at line ") {
        message.truncate(at);
    }
    if let Some(rest) = message.strip_prefix("error: ") {
        message = rest.to_string();
    }
    if let Some(end) = message.find(": ").filter(|_| message.starts_with("line ")) {
        message = message[end + 2..].to_string();
    }
    if message.contains("recursion limit exceeded") || message.contains("budget breached: Depth") {
        message = format!(
            "the file nests deeper than MAX_YAML_DEPTH = {} levels (lists, maps, groups and CSG trees nest)",
            crate::limits::MAX_YAML_DEPTH
        );
    }
    // "unknown field `radus`, expected `center` or `radius`": suggest the nearest.
    for kind in ["unknown field `", "unknown variant `"] {
        if let Some(start) = message.find(kind) {
            let word_start = start + kind.len();
            if let Some(len) = message[word_start..].find('`') {
                let word = message[word_start..word_start + len].to_string();
                let expected: Vec<&str> = message[word_start + len + 1..]
                    .split('`')
                    .skip(1)
                    .step_by(2)
                    .collect();
                let hint = did_you_mean(&word, &expected);
                if !hint.is_empty() {
                    let cut = message[word_start + len + 1..]
                        .find(", expected")
                        .map_or(message.len(), |i| i + word_start + len + 1);
                    message.insert_str(cut, &hint);
                }
            }
        }
    }
    if let Some(key) = message
        .strip_prefix("duplicate mapping key: ")
        .and_then(|k| k.split(',').next())
    {
        message = format!("duplicate key `{key}`");
    }
    message
}

/// Where a built definition puts things: its own shapes, and the instances it contains (placed
/// at the top level, composed with the instance's transform, so instancing is two levels deep).
#[derive(Default)]
struct Sink {
    shapes: Vec<Shape>,
    materials: Vec<Option<u32>>,
    ids: Vec<u32>,
    instances: Vec<NestedInstance>,
}

#[derive(Clone)]
struct NestedInstance {
    name: String,
    file: usize,
    line: usize,
    column: usize,
    definition_from_instance: Affine3A,
    material: Option<u32>,
}

struct BuiltDefinition {
    group: Option<Arc<Group>>,
    instances: Vec<NestedInstance>,
}

struct Definition {
    file: usize,
    line: usize,
    column: usize,
    objects: Vec<Located<ObjectSpec>>,
    built: Option<Arc<BuiltDefinition>>,
}

/// Decoded texture images by canonical path and encoding.
type TextureCache =
    HashMap<(PathBuf, crate::texture::image::Encoding), Arc<crate::texture::image::TextureImage>>;

#[derive(Default)]
struct Loader {
    /// Shared by the frames of an animation, which resolve one parse.
    sources: Arc<Vec<Source>>,
    /// (file index, parsed file), included files before the files that include them.
    files: Vec<(usize, SceneFile)>,
    materials: Vec<Material>,
    material_names: HashMap<String, (u32, usize, usize, usize)>,
    definitions: HashMap<String, Definition>,
    /// Definitions being built, to report instancing cycles.
    building: Vec<String>,
    /// Instances placed at the top level so far (bounded by `MAX_PLACED_INSTANCES`).
    placed_instances: u64,
    warnings: Vec<Warning>,
    next_id: u32,
    /// Texture images by file and encoding, each read once, shared by the frames of an
    /// animation (which resolve one parse) so that a run reads each image once.
    images: Arc<std::sync::Mutex<TextureCache>>,
    /// Copies of textured materials per (material, placement transform bits).
    placed_materials: HashMap<(u32, [u32; 12]), u32>,
    /// The time (seconds) keyframed values are resolved at.
    time: f32,
}

/// The default material (white, diffuse) is material 0.
const DEFAULT_MATERIAL: u32 = 0;

impl Loader {
    /// Parses a file and, depth first, the files it includes. Returns its source index.
    fn parse(
        &mut self,
        text: String,
        path: PathBuf,
        stack: &mut Vec<PathBuf>,
    ) -> Result<usize, LoadError> {
        let index = self.sources.len();
        Arc::make_mut(&mut self.sources).push(Source { path, text });
        let source = &self.sources[index];
        // Scenes are data, not configuration: converted SPD scenes hold millions of nodes. The
        // file is already in memory, so only nesting (which recursion follows) stays limited.
        let options = serde_saphyr::options! {
            budget: serde_saphyr::budget! {
                max_depth: crate::limits::MAX_YAML_DEPTH,
                max_events: usize::MAX,
                max_nodes: usize::MAX,
                max_total_scalar_bytes: usize::MAX,
            },
        };
        let file: SceneFile = if source.text.trim().is_empty() {
            return Err(LoadError::File {
                path: source.path.clone(),
                message: "empty file: expected a scene (camera, lights and objects)".into(),
            });
        } else {
            serde_saphyr::from_str_with_options(&source.text, options).map_err(|e| {
                let (line, column) = e
                    .location()
                    .map_or((1, 1), |l| (l.line() as usize, l.column() as usize));
                source.error(line.max(1), column.max(1), yaml_message(&e))
            })?
        };
        let canonical = source
            .path
            .canonicalize()
            .unwrap_or_else(|_| source.path.clone());
        stack.push(canonical);
        for include in &file.include {
            let source = &self.sources[index];
            let path = source.directory().join(&include.value);
            let canonical = path.canonicalize().unwrap_or_else(|_| path.clone());
            if stack.contains(&canonical) {
                return Err(source.error_at(
                    include,
                    format!(
                        "include cycle: {} includes itself (through {})",
                        path.display(),
                        stack
                            .iter()
                            .map(|p| p.display().to_string())
                            .collect::<Vec<_>>()
                            .join(" -> ")
                    ),
                ));
            }
            if stack.len() >= crate::limits::MAX_INCLUDE_DEPTH {
                return Err(source.error_at(
                    include,
                    format!(
                        "includes nest too deeply: more than MAX_INCLUDE_DEPTH = {} files include one another",
                        crate::limits::MAX_INCLUDE_DEPTH
                    ),
                ));
            }
            let text = read_text(&path, Some((source, include.line, include.column)))?;
            self.parse(text, path, stack)?;
        }
        stack.pop();
        self.files.push((index, file));
        Ok(index)
    }

    fn resolve(self, root: usize) -> Result<Loaded, LoadError> {
        self.resolve_named(root).map(|(loaded, _)| loaded)
    }

    /// The scene, and the material index of each material name.
    fn resolve_named(mut self, root: usize) -> Result<(Loaded, HashMap<String, u32>), LoadError> {
        let files = std::mem::take(&mut self.files);
        self.materials.push(Material::default());
        for (file, scene_file) in &files {
            for (name, spec) in &scene_file.materials {
                if let Some((_, first, line, column)) = self.material_names.get(&name.value) {
                    let first = &self.sources[*first];
                    return Err(self.sources[*file].error_at(
                        name,
                        format!(
                            "material `{}` is defined twice (first at {}:{line}:{column})",
                            name.value,
                            first.path.display()
                        ),
                    ));
                }
                let index = self.materials.len() as u32;
                let material = self.material_from(spec, *file)?;
                self.materials.push(material);
                self.material_names
                    .insert(name.value.clone(), (index, *file, name.line, name.column));
            }
        }
        for (file, scene_file) in &files {
            for (name, objects) in &scene_file.definitions {
                if let Some(first) = self.definitions.get(&name.value) {
                    let first_path = self.sources[first.file].path.display().to_string();
                    return Err(self.sources[*file].error_at(
                        name,
                        format!(
                            "definition `{}` is defined twice (first at {first_path}:{}:{})",
                            name.value, first.line, first.column
                        ),
                    ));
                }
                self.definitions.insert(
                    name.value.clone(),
                    Definition {
                        file: *file,
                        line: name.line,
                        column: name.column,
                        objects: objects.clone(),
                        built: None,
                    },
                );
            }
        }

        // The root file's camera and image win; otherwise the first included file's.
        let with_camera = files
            .iter()
            .rev()
            .find(|(_, f)| f.camera.is_some())
            .map(|(i, f)| (*i, f));
        let Some((camera_file, camera_spec)) =
            with_camera.and_then(|(i, f)| f.camera.as_ref().map(|c| (i, c)))
        else {
            return Err(LoadError::File {
                path: self.sources[root].path.clone(),
                message: "no camera: a scene needs `camera: { position: [..], look_at: [..] }`"
                    .into(),
            });
        };
        let c = &camera_spec.value;
        let at = |value: &Animated<Vector>| self.at(camera_file, value).map(|v| v.vec3());
        let (position, look_at) = (at(&c.position)?, at(&c.look_at)?);
        let up = self.at(camera_file, &c.up)?.vec3();
        let fov = self.at(camera_file, &c.fov)?.0;
        let camera = match c.fov_spans {
            FovSpans::Edges => Camera::look_at(position, look_at, up, fov),
            FovSpans::PixelCentres => Camera::look_at_nff(position, look_at, up, fov),
        }
        .map_err(|e| {
            self.sources[camera_file].error_at(camera_spec, format!("invalid camera: {e}"))
        })?;
        let camera = self.projection(camera, c, (position, look_at), camera_file, camera_spec)?;
        let image_at = files
            .iter()
            .rev()
            .find_map(|(i, f)| f.image.clone().map(|image| (*i, image)));
        if let Some((file, image)) = &image_at {
            let pixels = image.value.width.0 as u64 * image.value.height.0 as u64;
            if pixels > crate::limits::MAX_PIXELS {
                return Err(self.sources[*file].error_at(
                    image,
                    format!(
                        "{} x {} is too many pixels (at most {})",
                        image.value.width.0,
                        image.value.height.0,
                        crate::limits::MAX_PIXELS
                    ),
                ));
            }
        }
        let (width, height) = image_at
            .as_ref()
            .map_or((512, 512), |(_, i)| (i.value.width.0, i.value.height.0));
        let mut scene = Scene::new(camera, width, height);
        if let Some((file, image)) = &image_at {
            self.image_settings(&mut scene, &image.value, *file)?;
        }
        for (file, scene_file) in &files {
            for entry in &scene_file.lights {
                match lights::lighting(entry, self.time) {
                    Ok(lights::Lighting::Light(light)) => scene.lights.push(light),
                    Ok(lights::Lighting::Ambient(color)) => scene.ambient += color,
                    Err(lights::LightError::At(message)) => {
                        return Err(self.sources[*file].error_at(entry, message))
                    }
                    Err(lights::LightError::Animation(e)) => {
                        return Err(self.animation_error(*file, e))
                    }
                }
            }
        }

        let mut top = Sink::default();
        for (file, scene_file) in &files {
            for object in &scene_file.objects {
                self.place(
                    object,
                    *file,
                    Affine3A::IDENTITY,
                    Some(DEFAULT_MATERIAL),
                    &mut top,
                    true,
                )?;
            }
        }
        scene.materials = std::mem::take(&mut self.materials);
        for ((shape, material), id) in top.shapes.into_iter().zip(top.materials).zip(top.ids) {
            scene.add_shape(shape, material.unwrap_or(DEFAULT_MATERIAL), id);
        }
        let names = self
            .material_names
            .iter()
            .map(|(name, (index, ..))| (name.clone(), *index))
            .collect();
        let loaded = Loaded {
            scene,
            warnings: self.warnings,
        };
        Ok((loaded, names))
    }

    /// An animatable value at the loader's time; an interpolated value that fails its checks
    /// is reported at its track.
    fn at<T: Keyable>(&self, file: usize, value: &Animated<T>) -> Result<T, LoadError> {
        value
            .at(self.time)
            .map_err(|e| self.animation_error(file, e))
    }

    fn animation_error(&self, file: usize, e: AnimationError) -> LoadError {
        self.sources[file].error(e.line, e.column, e.message)
    }

    fn warn(&mut self, file: usize, line: usize, message: String) {
        self.warnings.push(Warning {
            path: self.sources[file].path.clone(),
            line,
            message,
        });
    }

    fn material(
        &mut self,
        reference: &Located<MaterialRef>,
        file: usize,
    ) -> Result<u32, LoadError> {
        match &reference.value {
            MaterialRef::Inline(spec) => {
                let material = self.material_from(spec, file)?;
                self.materials.push(material);
                Ok(self.materials.len() as u32 - 1)
            }
            MaterialRef::Name(name) => match self.material_names.get(name) {
                Some((index, ..)) => Ok(*index),
                None => {
                    let names: Vec<&str> = self.material_names.keys().map(|s| s.as_str()).collect();
                    Err(self.sources[file].error_at(
                        reference,
                        format!(
                            "unknown material `{name}`{}",
                            if names.is_empty() {
                                " (the scene defines no materials)".to_string()
                            } else {
                                did_you_mean(name, &names)
                            }
                        ),
                    ))
                }
            },
        }
    }

    /// Places one object (and, for groups, its children) into `sink` under `world_from_object`.
    /// `top` is false inside definitions, where instances are recorded rather than expanded.
    fn place(
        &mut self,
        object: &Located<ObjectSpec>,
        file: usize,
        parent_from_object: Affine3A,
        inherited_material: Option<u32>,
        sink: &mut Sink,
        top: bool,
    ) -> Result<(), LoadError> {
        let spec = &object.value;
        let local =
            compose(&spec.transform, self.time).map_err(|e| self.animation_error(file, e))?;
        let world_from_object = parent_from_object * local;
        if world_from_object.matrix3.determinant().abs() < 1e-30 || !world_from_object.is_finite() {
            return Err(self.sources[file].error_at(
                object,
                "the transform is degenerate (it flattens the object or is not finite)".into(),
            ));
        }
        let material = match &spec.material {
            Some(reference) => Some(self.material(reference, file)?),
            None => inherited_material,
        };
        let id = self.next_id;
        match &spec.shape {
            ShapeSpec::Group(children) => {
                if !spec.clip.is_empty() {
                    return Err(self.sources[file]
                        .error_at(object, "a group cannot be clipped; clip its objects".into()));
                }
                for child in children {
                    self.place(child, file, world_from_object, material, sink, top)?;
                }
                return Ok(());
            }
            ShapeSpec::Instance(name) => {
                if !spec.clip.is_empty() {
                    return Err(self.sources[file].error_at(
                        object,
                        "an instance cannot be clipped; clip the objects of its definition".into(),
                    ));
                }
                let nested = NestedInstance {
                    name: name.value.clone(),
                    file,
                    line: name.line,
                    column: name.column,
                    definition_from_instance: world_from_object,
                    material,
                };
                // Build it now even inside a definition: unknown names and cycles show early.
                self.definition(&nested)?;
                if top {
                    self.place_instance(&nested, sink)?;
                } else {
                    sink.instances.push(nested);
                }
                return Ok(());
            }
            _ => {}
        }
        self.next_id += 1;
        // Solid textures follow the object: its material copy knows where it is.
        let material = material.map(|m| self.placed_material(m, world_from_object));
        let shapes = match &spec.shape {
            ShapeSpec::Union(_) | ShapeSpec::Intersection(_) | ShapeSpec::Difference(_) => {
                // The tree composes the object's own transform into its leaves.
                vec![self.csg(object, file, parent_from_object)?]
            }
            _ => self.object_shapes(object, file, world_from_object)?,
        };
        for shape in shapes {
            sink.shapes.push(shape);
            sink.materials.push(material);
            sink.ids.push(id);
        }
        Ok(())
    }

    /// The shapes of a primitive object (not a group, instance or CSG) under
    /// `world_from_object`, clipped when it says so.
    fn object_shapes(
        &mut self,
        object: &Located<ObjectSpec>,
        file: usize,
        world_from_object: Affine3A,
    ) -> Result<Vec<Shape>, LoadError> {
        let spec = &object.value;
        let clipped = !spec.clip.is_empty();
        let build_from = if clipped {
            Affine3A::IDENTITY
        } else {
            world_from_object
        };
        let mut shapes = self.shapes(&spec.shape, build_from, file, object)?;
        if clipped {
            let regions: Vec<ClipRegion> = spec.clip.iter().map(clip_region).collect();
            let before = shapes.len();
            shapes = shapes
                .into_iter()
                .map(|s| Clipped::new(s, regions.clone()))
                .filter(|c| !c.bounds().is_empty())
                .map(|c| wrap(Shape::Clipped(Box::new(c)), world_from_object))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| {
                    self.sources[file].error_at(object, "the transform is degenerate".into())
                })?;
            if shapes.is_empty() && before > 0 {
                self.warn(
                    file,
                    object.line,
                    "the clip region does not overlap the object: nothing is left".into(),
                );
            }
        }
        Ok(shapes)
    }

    /// A CSG object: its tree with every leaf placed in world space.
    fn csg(
        &mut self,
        object: &Located<ObjectSpec>,
        file: usize,
        world_from_parent: Affine3A,
    ) -> Result<Shape, LoadError> {
        let mut leaves = Vec::new();
        let tree = self.csg_node(object, file, world_from_parent, None, &mut leaves)?;
        let csg = Csg::new(tree).map_err(|e| match e {
            CsgError::NotClosed { leaf } => {
                let (kind, line, column) = leaves.get(leaf).cloned().unwrap_or_default();
                self.sources[file].error(
                    line,
                    column,
                    format!(
                        "this {kind} is not a closed solid, so it cannot be part of an intersection, a difference or a union nested in another CSG object (only a top-level union may hold surfaces such as polygons, triangles, discs, open cones, infinite cones, height fields and open meshes directly)"
                    ),
                )
            }
            other => self.sources[file].error_at(object, format!("invalid CSG: {other}")),
        })?;
        Ok(Shape::Csg(Box::new(csg)))
    }

    /// One node of a CSG tree. `leaves` records, depth first, each leaf's kind and place, to
    /// name it in errors.
    fn csg_node(
        &mut self,
        object: &Located<ObjectSpec>,
        file: usize,
        parent_from_object: Affine3A,
        inherited_material: Option<u32>,
        leaves: &mut Vec<(&'static str, usize, usize)>,
    ) -> Result<CsgNode, LoadError> {
        let spec = &object.value;
        let world_from_object = parent_from_object
            * compose(&spec.transform, self.time).map_err(|e| self.animation_error(file, e))?;
        let material = match &spec.material {
            Some(reference) => Some(self.material(reference, file)?),
            None => inherited_material,
        };
        let (operation, children) =
            match &spec.shape {
                ShapeSpec::Union(c) | ShapeSpec::Group(c) => (CsgOperation::Union, c),
                ShapeSpec::Intersection(c) => (CsgOperation::Intersection, c),
                ShapeSpec::Difference(c) => (CsgOperation::Difference, c),
                ShapeSpec::Instance(_) => return Err(self.sources[file].error_at(
                    object,
                    "an instance cannot be part of a CSG operation; use the definition's objects"
                        .into(),
                )),
                _ => {
                    let mut shapes = self.object_shapes(object, file, world_from_object)?;
                    leaves.push((shape_key(&spec.shape), object.line, object.column));
                    // A mesh is one solid: its triangles become one leaf with its own BVH.
                    let shape = if shapes.len() == 1 {
                        shapes.remove(0)
                    } else {
                        let count = shapes.len();
                        Shape::Group(Arc::new(Group::new(shapes, vec![None; count])))
                    };
                    let material = material.map(|m| self.placed_material(m, world_from_object));
                    return Ok(CsgNode::leaf(shape, material));
                }
            };
        if (operation != CsgOperation::Union || matches!(spec.shape, ShapeSpec::Union(_)))
            && children.is_empty()
        {
            return Err(self.sources[file]
                .error_at(object, "a CSG operation needs at least one object".into()));
        }
        if !spec.clip.is_empty() {
            return Err(self.sources[file].error_at(
                object,
                "a CSG operation cannot be clipped; intersect it with the region instead".into(),
            ));
        }
        let mut nodes = Vec::with_capacity(children.len());
        for child in children {
            nodes.push(self.csg_node(child, file, world_from_object, material, leaves)?);
        }
        Ok(CsgNode::operation(operation, nodes))
    }

    /// The built geometry of a definition (built once, shared by every instance).
    fn definition(&mut self, at: &NestedInstance) -> Result<Arc<BuiltDefinition>, LoadError> {
        let name = &at.name;
        let Some(definition) = self.definitions.get(name) else {
            let names: Vec<&str> = self.definitions.keys().map(|s| s.as_str()).collect();
            let hint = if names.is_empty() {
                " (the scene has no definitions)".to_string()
            } else {
                did_you_mean(name, &names)
            };
            return Err(self.sources[at.file].error(
                at.line,
                at.column,
                format!("unknown definition `{name}`{hint}"),
            ));
        };
        if let Some(built) = &definition.built {
            return Ok(built.clone());
        }
        if self.building.contains(name) {
            return Err(self.sources[at.file].error(
                at.line,
                at.column,
                format!(
                    "instancing cycle: `{name}` contains itself (through {} -> {name})",
                    self.building.join(" -> ")
                ),
            ));
        }
        if self.building.len() >= crate::limits::MAX_DEFINITION_DEPTH {
            return Err(self.sources[at.file].error(
                at.line,
                at.column,
                format!(
                    "definitions nest too deeply: more than MAX_DEFINITION_DEPTH = {} definitions place one another (through {} -> {name})",
                    crate::limits::MAX_DEFINITION_DEPTH,
                    self.building.join(" -> ")
                ),
            ));
        }
        let (file, objects) = (definition.file, definition.objects.clone());
        self.building.push(name.clone());
        let mut sink = Sink::default();
        let ids = self.next_id;
        for object in &objects {
            self.place(object, file, Affine3A::IDENTITY, None, &mut sink, false)?;
        }
        // Ids count placements at the top level, not the objects inside definitions.
        self.next_id = ids;
        self.building.pop();
        let group =
            (!sink.shapes.is_empty()).then(|| Arc::new(Group::new(sink.shapes, sink.materials)));
        let built = Arc::new(BuiltDefinition {
            group,
            instances: sink.instances,
        });
        if let Some(definition) = self.definitions.get_mut(name) {
            definition.built = Some(built.clone());
        }
        Ok(built)
    }

    /// Places an instance at the top level: its group under the instance's transform, and the
    /// instances inside its definition with the composed transforms.
    fn place_instance(&mut self, at: &NestedInstance, sink: &mut Sink) -> Result<(), LoadError> {
        let built = self.definition(at)?;
        // Definitions placing several copies of one another multiply: 2 copies over 40 levels
        // would be a trillion instances.
        self.placed_instances += 1;
        if self.placed_instances > crate::limits::MAX_PLACED_INSTANCES {
            return Err(self.sources[at.file].error(
                at.line,
                at.column,
                format!(
                    "too many instances: nested definitions place more than MAX_PLACED_INSTANCES = {}",
                    crate::limits::MAX_PLACED_INSTANCES
                ),
            ));
        }
        let id = self.next_id;
        self.next_id += 1;
        if let Some(group) = &built.group {
            let shape = wrap(Shape::Group(group.clone()), at.definition_from_instance).ok_or_else(
                || {
                    self.sources[at.file].error(
                        at.line,
                        at.column,
                        "the instance's transform is degenerate".into(),
                    )
                },
            )?;
            let material = at
                .material
                .map(|m| self.placed_material(m, at.definition_from_instance));
            sink.shapes.push(shape);
            sink.materials.push(material);
            sink.ids.push(id);
        }
        for nested in &built.instances {
            let composed = NestedInstance {
                definition_from_instance: at.definition_from_instance
                    * nested.definition_from_instance,
                material: nested.material.or(at.material),
                ..nested.clone()
            };
            self.place_instance(&composed, sink)?;
        }
        Ok(())
    }

    /// The shapes of one primitive under `world_from_object`: baked into world space where the
    /// shape can absorb the transform exactly, otherwise wrapped.
    fn shapes(
        &mut self,
        spec: &ShapeSpec,
        m: Affine3A,
        file: usize,
        object: &Located<ObjectSpec>,
    ) -> Result<Vec<Shape>, LoadError> {
        let source = &self.sources[file];
        let invalid = |message: String| source.error_at(object, message);
        let degenerate = || invalid("the transform is degenerate".into());
        let similarity = similarity_scale(&m);
        let point = |p: Vec3| m.transform_point3(p);
        let direction = |d: Vec3| m.transform_vector3(d);
        let one = |shape: Shape| Ok(vec![shape]);
        match spec {
            ShapeSpec::Sphere(s) => {
                let radius = if s.inside_only {
                    -s.radius.0
                } else {
                    s.radius.0
                };
                match similarity {
                    Some(scale) => one(Shape::Sphere(Sphere::new(
                        point(s.center.vec3()),
                        radius * scale,
                    ))),
                    None => wrap(Shape::Sphere(Sphere::new(s.center.vec3(), radius)), m)
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::Box(b) => {
                let (min, max) = (b.min.vec3(), b.max.vec3());
                if !(min.cmplt(max).all()) {
                    return Err(invalid(format!(
                        "a box needs min < max on every axis, got min {min} and max {max}"
                    )));
                }
                if is_axis_aligned(&m) {
                    let (a, b) = (point(min), point(max));
                    if let Some(cuboid) = Cuboid::new(a.min(b), a.max(b)) {
                        return one(Shape::Cuboid(cuboid));
                    }
                }
                let cuboid =
                    Cuboid::new(min, max).ok_or_else(|| invalid("degenerate box".into()))?;
                wrap(Shape::Cuboid(cuboid), m).map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::Cylinder(c) => self.cone(
                c.base.vec3(),
                c.radius.0,
                c.top.vec3(),
                c.radius.0,
                !c.open,
                false,
                m,
                file,
                object,
            ),
            ShapeSpec::Cone(c) => {
                if c.inside_only && !c.open {
                    return Err(invalid(
                        "`inside_only` needs an open cone (`open: true`)".into(),
                    ));
                }
                self.cone(
                    c.base.vec3(),
                    c.base_radius.0,
                    c.apex.vec3(),
                    c.apex_radius.0,
                    !c.open,
                    c.inside_only,
                    m,
                    file,
                    object,
                )
            }
            ShapeSpec::Disc(d) => {
                if d.inner_radius.0 >= d.radius.0 {
                    return Err(invalid(format!(
                        "a disc's inner_radius ({}) must be smaller than its radius ({})",
                        d.inner_radius.0, d.radius.0
                    )));
                }
                let make = |center, normal, scale: f32| {
                    Disc::new(center, normal, d.radius.0 * scale, d.inner_radius.0 * scale)
                };
                match similarity {
                    Some(scale) => make(point(d.center.vec3()), direction(d.normal.vec3()), scale)
                        .map(Shape::Disc)
                        .map_or_else(|| Err(invalid("degenerate disc".into())), one),
                    None => make(d.center.vec3(), d.normal.vec3(), 1.0)
                        .and_then(|disc| wrap(Shape::Disc(disc), m))
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::Plane(p) => {
                let normal = p.normal.vec3().normalize();
                let on_plane = normal * p.distance.map_or(0.0, |d| d.0);
                let world_normal = m.matrix3.inverse().transpose() * normal;
                Plane::new(point(on_plane), world_normal)
                    .map(Shape::Plane)
                    .map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::Polygon(p) | ShapeSpec::Triangle(p) => {
                if matches!(spec, ShapeSpec::Triangle(_)) && p.vertices.len() != 3 {
                    return Err(invalid(format!(
                        "a triangle has 3 vertices, this one has {}",
                        p.vertices.len()
                    )));
                }
                if p.vertices.len() < 3 {
                    return Err(invalid(format!(
                        "a polygon needs at least 3 vertices, this one has {}",
                        p.vertices.len()
                    )));
                }
                let normals = p.normals.as_deref().unwrap_or(&[]);
                if !normals.is_empty() && normals.len() != p.vertices.len() {
                    return Err(invalid(format!(
                        "{} normals for {} vertices: give one normal per vertex",
                        normals.len(),
                        p.vertices.len()
                    )));
                }
                let normal_matrix = m.matrix3.inverse().transpose();
                let shapes = polygon_shapes(
                    p.vertices.iter().map(|v| point(v.vec3())).collect(),
                    normals.iter().map(|n| normal_matrix * n.vec3()).collect(),
                );
                if shapes.is_empty() {
                    self.warn(
                        file,
                        object.line,
                        "degenerate polygon (no area) skipped".into(),
                    );
                }
                Ok(shapes)
            }
            ShapeSpec::Mesh(mesh) => self.mesh(mesh, m, file, object),
            ShapeSpec::Torus(t) => {
                let make = |center, axis, scale: f32| {
                    Torus::new(
                        center,
                        axis,
                        t.major_radius.0 * scale,
                        t.minor_radius.0 * scale,
                    )
                };
                match similarity {
                    Some(scale) => make(point(t.center.vec3()), direction(t.axis.vec3()), scale)
                        .map(|t| Shape::Torus(Box::new(t)))
                        .map_or_else(|| Err(invalid("degenerate torus".into())), one),
                    None => make(t.center.vec3(), t.axis.vec3(), 1.0)
                        .and_then(|torus| wrap(Shape::Torus(Box::new(torus)), m))
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::Quadric(q) => {
                let coefficients = q.coefficients.map(|c| c.0);
                let quadric = Quadric::new(coefficients).ok_or_else(|| {
                    invalid("a quadric needs a non-zero coefficient of x, y or z".into())
                })?;
                quadric
                    .transformed(&m)
                    .map(|q| Shape::Quadric(Box::new(q)))
                    .map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::InfiniteCylinder(c) => {
                let make = |p, axis, scale: f32| InfiniteCylinder::new(p, axis, c.radius.0 * scale);
                match similarity {
                    Some(scale) => make(point(c.point.vec3()), direction(c.axis.vec3()), scale)
                        .map(Shape::InfiniteCylinder)
                        .map_or_else(|| Err(invalid("degenerate cylinder".into())), one),
                    None => make(c.point.vec3(), c.axis.vec3(), 1.0)
                        .and_then(|s| wrap(Shape::InfiniteCylinder(s), m))
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::InfiniteCone(c) => {
                if c.half_angle.0 >= 90.0 {
                    return Err(invalid(format!(
                        "an infinite cone's half_angle must be below 90 degrees, got {}",
                        c.half_angle.0
                    )));
                }
                let make = |apex, axis| InfiniteCone::new(apex, axis, c.half_angle.0);
                match similarity {
                    Some(_) => make(point(c.apex.vec3()), direction(c.axis.vec3()))
                        .map(Shape::InfiniteCone)
                        .map_or_else(|| Err(invalid("degenerate cone".into())), one),
                    None => make(c.apex.vec3(), c.axis.vec3())
                        .and_then(|s| wrap(Shape::InfiniteCone(s), m))
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::HeightField(h) => {
                let field = self.height_field(h, file)?;
                wrap(Shape::HeightField(Box::new(field)), m).map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::Isosurface(i) => {
                let source = &self.sources[file];
                let expression = parse_expression(source, &i.function, &i.parameters)?;
                let container = match &i.container {
                    spec::ContainerSpec::Box { min, max } => {
                        let (a, b) = (min.vec3(), max.vec3());
                        if !a.cmplt(b).all() {
                            return Err(invalid(
                                "an isosurface's container box needs min < max on every axis"
                                    .into(),
                            ));
                        }
                        Container::Box(crate::geometry::Aabb::new(a, b))
                    }
                    spec::ContainerSpec::Sphere { center, radius } => Container::Sphere {
                        center: center.map_or(Vec3::ZERO, |c| c.vec3()),
                        radius: radius.0,
                    },
                };
                let threshold = i.threshold.map_or(0.0, |t| t.0);
                let surface = Isosurface::new(Arc::new(expression), threshold, container)
                    .ok_or_else(|| invalid("invalid isosurface".into()))?;
                wrap(Shape::Isosurface(Box::new(surface)), m).map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::Group(_)
            | ShapeSpec::Instance(_)
            | ShapeSpec::Union(_)
            | ShapeSpec::Intersection(_)
            | ShapeSpec::Difference(_) => Ok(Vec::new()),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn cone(
        &mut self,
        base: Vec3,
        base_radius: f32,
        apex: Vec3,
        apex_radius: f32,
        capped: bool,
        inside_only: bool,
        m: Affine3A,
        file: usize,
        object: &Located<ObjectSpec>,
    ) -> Result<Vec<Shape>, LoadError> {
        let source = &self.sources[file];
        let sign = if inside_only { -1.0 } else { 1.0 };
        let make = |base, base_radius: f32, apex, apex_radius: f32| {
            if capped {
                Cone::capped(base, base_radius, apex, apex_radius)
            } else {
                Cone::new(base, sign * base_radius, apex, sign * apex_radius)
            }
        };
        let shape = match similarity_scale(&m) {
            Some(scale) => make(
                m.transform_point3(base),
                base_radius * scale,
                m.transform_point3(apex),
                apex_radius * scale,
            )
            .map(Shape::Cone),
            None => {
                make(base, base_radius, apex, apex_radius).and_then(|c| wrap(Shape::Cone(c), m))
            }
        };
        shape.map(|s| vec![s]).ok_or_else(|| {
            source.error_at(
                object,
                "degenerate cone or cylinder: base and apex coincide, or both radii are 0".into(),
            )
        })
    }

    /// Applies the camera's projection keys (aperture, view width, panorama) to the pinhole.
    fn projection(
        &self,
        camera: Camera,
        c: &spec::CameraSpec,
        (position, look_at): (Vec3, Vec3),
        file: usize,
        at: &Located<spec::CameraSpec>,
    ) -> Result<Camera, LoadError> {
        let source = &self.sources[file];
        let distance = (look_at - position).length();
        let perspective = c.projection == ProjectionSpec::Perspective;
        let value =
            |v: &Option<Located<Animated<values::Positive>>>| -> Result<Option<f32>, LoadError> {
                v.as_ref()
                    .map(|v| self.at(file, &v.value).map(|x| x.0))
                    .transpose()
            };
        let aperture = match &c.aperture {
            Some(a) => self.at(file, &a.value)?.0,
            None => 0.0,
        };
        let focus_distance = value(&c.focus_distance)?;
        let view_width = value(&c.view_width)?;
        forbid(
            source,
            &c.aperture,
            perspective,
            "`aperture` needs the perspective projection",
        )?;
        forbid(
            source,
            &c.focus_distance,
            aperture > 0.0,
            "`focus_distance` needs an `aperture` > 0",
        )?;
        forbid(
            source,
            &c.view_width,
            c.projection == ProjectionSpec::Orthographic,
            "`view_width` needs `projection: orthographic`",
        )?;
        let projection = match c.projection {
            ProjectionSpec::Perspective if aperture > 0.0 => Projection::ThinLens {
                aperture_radius: aperture,
                focus_distance: focus_distance.unwrap_or(distance),
            },
            ProjectionSpec::Perspective => return Ok(camera),
            ProjectionSpec::Orthographic => Projection::Orthographic {
                half_width: view_width.map_or(camera.half_width * distance, |w| w * 0.5),
            },
            ProjectionSpec::Panorama => Projection::Panorama,
        };
        camera
            .with_projection(projection)
            .map_err(|e| source.error_at(at, format!("invalid camera: {e}")))
    }

    /// Background, fog, sampling and output settings of the `image` entry.
    fn image_settings(
        &self,
        scene: &mut Scene,
        image: &spec::ImageSpec,
        file: usize,
    ) -> Result<(), LoadError> {
        let source = &self.sources[file];
        scene.samples_per_pixel = image.spp.0;
        scene.max_depth = image.max_depth.0;
        match image.background.as_ref().map(|b| (&b.value, b)) {
            None => {}
            Some((BackgroundSpec::Color(c), _)) => scene.background = c.vec3(),
            Some((BackgroundSpec::Sky(sky), _)) => {
                scene.backdrop = Backdrop::Sky(Sky {
                    zenith: sky.zenith.vec3(),
                    horizon: sky.horizon.vec3(),
                    nadir: sky.nadir.unwrap_or(sky.horizon).vec3(),
                    up: sky.up.vec3().normalize(),
                })
            }
            Some((BackgroundSpec::Environment(e), at)) => {
                let path = source.directory().join(&e.file.value);
                let map = EnvironmentMap::read(&path, e.up.vec3(), e.front.vec3(), e.intensity.0)
                    .map_err(|error| match error {
                    EnvironmentError::Parallel => source.error_at(at, error.to_string()),
                    _ => source.error_at(
                        &e.file,
                        format!("cannot load the environment image: {error}"),
                    ),
                })?;
                scene.backdrop = Backdrop::Environment(Arc::new(map));
            }
        }
        scene.fog = match &image.fog {
            None => Fog::None,
            Some(spec::FogSpec::Exponential { color, distance }) => Fog::Exponential {
                color: color.vec3(),
                distance: distance.0,
            },
            Some(spec::FogSpec::Linear { color, start, end }) => {
                if !(end.value.0 > start.0) {
                    return Err(
                        source.error_at(end, "the fog's `end` must exceed its `start`".into())
                    );
                }
                Fog::Linear {
                    color: color.vec3(),
                    start: start.0,
                    end: end.value.0,
                }
            }
        };
        if let Some(filter) = &image.filter {
            let kind = match filter.kind {
                FilterKindSpec::Box => FilterKind::Box,
                FilterKindSpec::Tent => FilterKind::Tent,
                FilterKindSpec::Gaussian => FilterKind::Gaussian,
                FilterKindSpec::Mitchell => FilterKind::Mitchell,
            };
            let radius = match &filter.radius {
                Some(r) if r.value.0 < 0.5 || r.value.0 > 16.0 => {
                    return Err(source.error_at(
                        r,
                        format!(
                            "the filter radius must be from 0.5 to 16 pixels, found {}",
                            r.value.0
                        ),
                    ))
                }
                Some(r) => r.value.0,
                None => kind.default_radius(),
            };
            scene.sampling.filter = Filter { kind, radius };
        }
        scene.sampling.adaptive = image.adaptive.as_ref().map(|a| Adaptive {
            threshold: a.threshold.0,
            depth: a.depth.0,
        });
        let output = &mut scene.output;
        output.encoding = match (image.encoding, &image.gamma) {
            (Some(_), Some(gamma)) => {
                return Err(
                    source.error_at(gamma, "give either `encoding` or `gamma`, not both".into())
                )
            }
            (_, Some(gamma)) => Encoding::Gamma(gamma.value.0),
            (Some(EncodingSpec::Srgb), None) => Encoding::Srgb,
            (Some(EncodingSpec::Linear) | None, None) => Encoding::Linear,
        };
        output.exposure = image.exposure.map_or(0.0, |e| e.0);
        output.tone_map = match image.tonemap {
            None | Some(ToneMapSpec::Clamp) => ToneMap::Clamp,
            Some(ToneMapSpec::Reinhard) => ToneMap::Reinhard,
            Some(ToneMapSpec::Aces) => ToneMap::Aces,
        };
        output.bit_depth = image.bit_depth.map_or(8, |b| b.0);
        output.exr = match image.exr {
            None | Some(ExrSpec::Float) => ExrPrecision::Float,
            Some(ExrSpec::Half) => ExrPrecision::Half,
        };
        output.alpha = image.alpha;
        Ok(())
    }

    fn height_field(
        &self,
        spec: &spec::HeightFieldSpec,
        file: usize,
    ) -> Result<HeightField, LoadError> {
        let source = &self.sources[file];
        let field = match (&spec.image, &spec.function) {
            (Some(path), None) => {
                let full = source.directory().join(&path.value);
                HeightField::from_image(&full).map_err(|e| {
                    source.error_at(path, format!("cannot load the height field: {e}"))
                })?
            }
            (None, Some(function)) => {
                let expression = parse_expression(source, function, &spec.parameters)?;
                let [columns, rows] =
                    [spec.resolution[0].0 as usize, spec.resolution[1].0 as usize];
                if columns < 2 || rows < 2 || columns * rows > 1 << 26 {
                    return Err(source.error_at(
                        function,
                        format!(
                            "a height field needs 2 to 8192 samples a side, got {columns} x {rows}"
                        ),
                    ));
                }
                let mut heights = Vec::with_capacity(columns * rows);
                for j in 0..rows {
                    for i in 0..columns {
                        let x = i as f64 / (columns - 1) as f64;
                        let y = j as f64 / (rows - 1) as f64;
                        heights.push(expression.eval([x, y, 0.0]) as f32);
                    }
                }
                if let Some(bad) = heights.iter().position(|h| !h.is_finite()) {
                    return Err(source.error_at(
                        function,
                        format!(
                            "the function is not finite at x = {}, y = {}",
                            (bad % columns) as f64 / (columns - 1) as f64,
                            (bad / columns) as f64 / (rows - 1) as f64
                        ),
                    ));
                }
                HeightField::from_samples(columns, rows, heights).ok_or_else(|| {
                    source.error_at(function, "invalid height field samples".into())
                })?
            }
            _ => {
                return Err(LoadError::File {
                    path: source.path.clone(),
                    message: "a height field needs either `image` or `function`".into(),
                })
            }
        };
        let field = field.with_smooth(spec.smooth);
        Ok(match spec.water_level {
            Some(level) => field.with_water_level(level.0),
            None => field,
        })
    }

    fn mesh(
        &mut self,
        spec: &spec::MeshSpec,
        m: Affine3A,
        file: usize,
        object: &Located<ObjectSpec>,
    ) -> Result<Vec<Shape>, LoadError> {
        let source = &self.sources[file];
        let mesh = match (&spec.file, &spec.vertices, &spec.triangles) {
            (Some(path), None, None) => {
                if spec.normals.is_some() || spec.uvs.is_some() {
                    return Err(source.error_at(
                        object,
                        "a mesh read from a file takes its normals and uvs from the file".into(),
                    ));
                }
                let full = source.directory().join(&path.value);
                super::obj::load_obj(&full)
                    .map_err(|e| source.error_at(path, format!("cannot load the mesh: {e}")))?
            }
            (None, Some(vertices), Some(triangles)) => TriangleMesh::new(
                vertices.iter().map(|v| v.vec3()).collect(),
                spec.normals
                    .as_deref()
                    .unwrap_or(&[])
                    .iter()
                    .map(|n| n.vec3())
                    .collect(),
                spec.uvs
                    .as_deref()
                    .unwrap_or(&[])
                    .iter()
                    .map(|[u, v]| Vec2::new(u.0, v.0))
                    .collect(),
                triangles.clone(),
            )
            .map_err(|e| source.error_at(object, format!("invalid mesh: {e}")))?,
            _ => {
                return Err(source.error_at(
                    object,
                    "a mesh needs either `file` or both `vertices` and `triangles`".into(),
                ))
            }
        };
        let (triangles, skipped) = mesh.triangles(&m, spec.smooth);
        if skipped > 0 {
            self.warn(
                file,
                object.line,
                format!("{skipped} degenerate mesh triangles (no area) skipped"),
            );
        }
        Ok(triangles.into_iter().map(Shape::Triangle).collect())
    }
}

/// Parses an expression written in a scene, reporting errors at their column in the file.
fn parse_expression(
    source: &Source,
    text: &Located<String>,
    parameters: &std::collections::BTreeMap<String, values::Number>,
) -> Result<Expression, LoadError> {
    let parameters: Vec<(String, f64)> = parameters
        .iter()
        .map(|(name, value)| (name.clone(), value.0 as f64))
        .collect();
    Expression::parse(&text.value, &parameters).map_err(|e| {
        // The scalar starts at text.column; a quote before the expression shifts it by one.
        let line = source
            .text
            .lines()
            .nth(text.line.saturating_sub(1))
            .unwrap_or("");
        let quoted = line
            .chars()
            .nth(text.column.saturating_sub(1))
            .is_some_and(|c| c == '"' || c == '\'');
        let column = if e.column == 0 {
            text.column
        } else {
            text.column + quoted as usize + e.column - 1
        };
        source.error(text.line, column, format!("in the function: {}", e.message))
    })
}

/// The scene key of a shape, to name it in messages.
fn shape_key(spec: &ShapeSpec) -> &'static str {
    match spec {
        ShapeSpec::Sphere(_) => "sphere",
        ShapeSpec::Box(_) => "box",
        ShapeSpec::Cylinder(c) if c.open => "open cylinder",
        ShapeSpec::Cylinder(_) => "cylinder",
        ShapeSpec::Cone(c) if c.open => "open cone",
        ShapeSpec::Cone(_) => "cone",
        ShapeSpec::Disc(_) => "disc",
        ShapeSpec::Plane(_) => "plane",
        ShapeSpec::Polygon(_) => "polygon",
        ShapeSpec::Triangle(_) => "triangle",
        ShapeSpec::Mesh(_) => "mesh",
        ShapeSpec::Torus(_) => "torus",
        ShapeSpec::Quadric(_) => "quadric",
        ShapeSpec::InfiniteCylinder(_) => "infinite cylinder",
        ShapeSpec::InfiniteCone(_) => "infinite cone",
        ShapeSpec::HeightField(_) => "height field",
        ShapeSpec::Isosurface(_) => "isosurface",
        ShapeSpec::Group(_) => "group",
        ShapeSpec::Instance(_) => "instance",
        ShapeSpec::Union(_) => "union",
        ShapeSpec::Intersection(_) => "intersection",
        ShapeSpec::Difference(_) => "difference",
    }
}

/// The transform of a list of steps at `time`, the first applied first.
fn compose(steps: &[TransformStep], time: f32) -> Result<Affine3A, AnimationError> {
    let mut m = Affine3A::IDENTITY;
    for step in steps {
        let next = match step {
            TransformStep::Translate(v) => Affine3A::from_translation(v.at(time)?.vec3()),
            TransformStep::Rotate(Rotation::Euler(angles)) => {
                let [x, y, z] = angles.at(time)?.0;
                Affine3A::from_quat(
                    Quat::from_rotation_z(z.to_radians())
                        * Quat::from_rotation_y(y.to_radians())
                        * Quat::from_rotation_x(x.to_radians()),
                )
            }
            TransformStep::Rotate(Rotation::AxisAngle { axis, angle }) => {
                Affine3A::from_axis_angle(
                    axis.at(time)?.vec3().normalize(),
                    angle.at(time)?.0.to_radians(),
                )
            }
            TransformStep::Scale(s) => Affine3A::from_scale(Vec3::from_array(s.at(time)?.0)),
            TransformStep::Matrix(rows) => {
                let row = |i: usize| {
                    rows.get(i).map_or(Vec4::new(0.0, 0.0, 0.0, 1.0), |r| {
                        Vec4::new(r[0].0, r[1].0, r[2].0, r[3].0)
                    })
                };
                let matrix = Mat4::from_cols(row(0), row(1), row(2), row(3)).transpose();
                Affine3A::from_mat4(matrix)
            }
        };
        m = next * m;
    }
    Ok(m)
}

/// The uniform scale of a transform made of rotations, mirrors, uniform scales and
/// translations; None when it distorts shapes (non-uniform scale or shear).
fn similarity_scale(m: &Affine3A) -> Option<f32> {
    let l = Mat3::from(m.matrix3);
    let (x, y, z) = (l.x_axis, l.y_axis, l.z_axis);
    let (lx, ly, lz) = (x.length(), y.length(), z.length());
    let scale = (lx + ly + lz) / 3.0;
    let tolerance = 1e-5 * scale;
    let equal = (lx - scale).abs() <= tolerance
        && (ly - scale).abs() <= tolerance
        && (lz - scale).abs() <= tolerance;
    let orthogonal = x.dot(y).abs() <= tolerance * scale
        && y.dot(z).abs() <= tolerance * scale
        && z.dot(x).abs() <= tolerance * scale;
    (equal && orthogonal && scale > 0.0).then_some(scale)
}

/// No rotation: the linear part is diagonal, so an axis-aligned box stays axis-aligned.
fn is_axis_aligned(m: &Affine3A) -> bool {
    let l = Mat3::from(m.matrix3);
    l.x_axis.y == 0.0
        && l.x_axis.z == 0.0
        && l.y_axis.x == 0.0
        && l.y_axis.z == 0.0
        && l.z_axis.x == 0.0
        && l.z_axis.y == 0.0
}

/// `shape` placed by `m`; the identity needs no wrapper.
fn wrap(shape: Shape, m: Affine3A) -> Option<Shape> {
    if m == Affine3A::IDENTITY {
        return Some(shape);
    }
    Transformed::new(shape, m).map(|t| Shape::Transformed(Box::new(t)))
}

fn clip_region(spec: &ClipSpec) -> ClipRegion {
    match spec {
        ClipSpec::Box { min, max } => {
            let (a, b) = (min.vec3(), max.vec3());
            ClipRegion::Box(crate::geometry::Aabb::new(a.min(b), a.max(b)))
        }
        ClipSpec::Sphere { center, radius } => ClipRegion::Sphere {
            center: center.map_or(Vec3::ZERO, |c| c.vec3()),
            radius: radius.0,
        },
        ClipSpec::Plane { normal, distance } => ClipRegion::HalfSpace {
            normal: normal.vec3().normalize(),
            distance: distance.map_or(0.0, |d| d.0),
        },
    }
}
