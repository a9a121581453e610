//! glTF 2.0 scenes (`.gltf` JSON with data-URI or external buffers, `.glb` binary): the
//! default scene's node tree, its triangle meshes (a mesh placed by several nodes is one shared
//! group of triangles, instanced), metallic-roughness materials, cameras and
//! KHR_lights_punctual lights, read into a lucent [`Scene`] rendered by the path tracer. The
//! `gltf` crate parses and validates the container; the mapping is lucent's (docs/formats.md,
//! "glTF 2.0"). A file without a camera gets one framing its bounds, one without lights a
//! headlight ([`crate::format::framing`]).

pub mod accessors;
pub mod cameras;
pub mod convert;
pub mod document;
pub mod lights;
pub mod materials;
pub mod meshes;
pub mod nodes;

use crate::format::{framing, LoadError, LoadOptions, Loaded, Warning};
use crate::geometry::Aabb;
use crate::image::Encoding;
use crate::scene::Scene;
use crate::shape::{Group, Shape, Transformed};
use crate::transport::IntegratorKind;
use document::Document;
use glam::{Affine3A, Vec3};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// Samples per pixel a glTF scene asks for (the command line may change it).
pub const SAMPLES_PER_PIXEL: u32 = 16;
/// Path depth a glTF scene asks for.
pub const MAX_DEPTH: u32 = 8;

/// Loads a glTF or GLB file with the first camera.
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    load_with(path, &LoadOptions::default())
}

/// Loads a glTF or GLB file; `options.camera` picks `cameras[N]`.
pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Loaded, LoadError> {
    let document = document::read(path)?;
    build(&document, options)
}

/// `lucent convert model.gltf -o -`: a converted glTF scene is a YAML file and a folder of
/// meshes and images beside it ([`convert::convert`]), so it cannot go to standard output. The
/// file is read and checked first, so its errors are reported as `lucent render` reports them.
pub fn to_native(path: &Path) -> Result<(String, Vec<Warning>), LoadError> {
    let document = document::read(path)?;
    build(&document, &LoadOptions::default())?;
    Err(LoadError::File {
        path: path.to_path_buf(),
        message: "a converted glTF scene writes its meshes and images beside the YAML file: give an output file (lucent convert model.gltf -o scene.yaml)".into(),
    })
}

/// What the scene builder placed, for the converter: each mesh's parts with their lucent
/// materials, each placement (instanced or baked), and the glTF material of each lucent one.
#[derive(Default)]
pub struct Plan {
    pub parts: HashMap<usize, Arc<Vec<(meshes::Part, u32)>>>,
    /// A placement and whether it is an instance of its mesh's shared group.
    pub placements: Vec<(nodes::Placed, bool)>,
    /// Lucent material index to glTF material (None: the default material).
    pub material_source: HashMap<u32, Option<usize>>,
}

/// The lucent scene of a parsed document.
pub fn build(document: &Document, options: &LoadOptions) -> Result<Loaded, LoadError> {
    build_planned(document, options, &mut Plan::default())
}

/// [`build`], recording what it placed in `plan`.
pub fn build_planned(
    document: &Document,
    options: &LoadOptions,
    plan: &mut Plan,
) -> Result<Loaded, LoadError> {
    let placements = nodes::walk(document)?;
    let mut notes: Vec<String> = Vec::new();

    let chosen = match options.camera {
        None => placements.cameras.first(),
        Some(n) => {
            let count = document.gltf.cameras().len();
            if n >= count {
                return Err(document.error(
                    "cameras",
                    format!("camera {n} asked for, the file has {count} (numbered from 0)"),
                ));
            }
            Some(
                placements
                    .cameras
                    .iter()
                    .find(|p| p.index == n)
                    .ok_or_else(|| {
                        document.error(
                            &format!("cameras[{n}]"),
                            "asked for, but no node of the scene places it",
                        )
                    })?,
            )
        }
    };
    let camera = chosen.map(|p| cameras::read(document, p)).transpose()?;
    let (width, height) = camera.as_ref().map_or(
        (
            cameras::IMAGE_WIDTH,
            cameras::height_for(cameras::DEFAULT_ASPECT),
        ),
        |c| (c.1, c.2),
    );
    let mut scene = Scene::new(
        camera.as_ref().map_or_else(
            || framing::framing_camera(Aabb::EMPTY, width, height),
            |c| c.0.clone(),
        ),
        width,
        height,
    );
    scene.integrator = IntegratorKind::Path;
    scene.samples_per_pixel = SAMPLES_PER_PIXEL;
    scene.max_depth = MAX_DEPTH;
    scene.output.encoding = Encoding::Srgb;

    // Materials on first use; the default material (None) too.
    let mut images = materials::Images::default();
    // Keyed by the material and whether the primitive has vertex colours (its base colour
    // then multiplies them) and vertex alphas (its coverage then multiplies them).
    let mut material_of: HashMap<(Option<usize>, materials::VertexData), u32> = HashMap::new();
    let mut material_index = |scene: &mut Scene,
                              index: Option<usize>,
                              vertex: materials::VertexData,
                              notes: &mut Vec<String>|
     -> Result<u32, LoadError> {
        if let Some(&m) = material_of.get(&(index, vertex)) {
            return Ok(m);
        }
        let gltf_material = index.and_then(|i| document.gltf.materials().nth(i));
        let material = materials::read(document, gltf_material, vertex, &mut images, notes)?;
        let m = scene.add_material(material);
        material_of.insert((index, vertex), m);
        Ok(m)
    };
    let uv_use = |index: Option<usize>| {
        materials::uv_use(
            index
                .and_then(|i| document.gltf.materials().nth(i))
                .as_ref(),
        )
    };

    let mut uses: HashMap<usize, usize> = HashMap::new();
    for placed in &placements.meshes {
        *uses.entry(placed.index).or_default() += 1;
    }
    let mut read_meshes: HashMap<usize, Arc<Vec<(meshes::Part, u32)>>> = HashMap::new();
    let mut groups: HashMap<usize, Option<Arc<Group>>> = HashMap::new();
    for placed in &placements.meshes {
        let parts = match read_meshes.get(&placed.index) {
            Some(parts) => parts.clone(),
            None => {
                let Some(mesh) = document.gltf.meshes().nth(placed.index) else {
                    return Err(
                        document.error(&format!("nodes[{}].mesh", placed.node), "no such mesh")
                    );
                };
                let read = meshes::read(document, &mesh, uv_use)?;
                notes.extend(read.warnings);
                let mut parts = Vec::new();
                for part in read.parts {
                    let vertex = materials::VertexData {
                        colors: !part.mesh.colors.is_empty(),
                        alphas: !part.mesh.alphas.is_empty(),
                    };
                    let material = material_index(&mut scene, part.material, vertex, &mut notes)?;
                    parts.push((part, material));
                }
                let parts = Arc::new(parts);
                read_meshes.insert(placed.index, parts.clone());
                parts
            }
        };
        let id = placed.node as u32;
        // Light sampling finds emissive triangles only at the top level (emitters.rs): a glowing
        // mesh is copied into each placement rather than instanced.
        let glows = parts.iter().any(|(_, m)| is_light_sampled(&scene, *m));
        let baked = uses[&placed.index] == 1 || glows;
        plan.placements.push((*placed, !baked));
        if baked {
            // Placed once: the triangles go to the top level in world space (no instance
            // transform to undo per ray).
            for (part, material) in parts.iter() {
                let (triangles, _) = part.mesh.triangles_with_tangents(
                    &placed.world_from_local,
                    part.smooth,
                    &part.tangents,
                );
                for triangle in triangles {
                    scene.add_shape(Shape::Triangle(triangle), *material, id);
                }
            }
            continue;
        }
        let group = groups
            .entry(placed.index)
            .or_insert_with(|| {
                let mut shapes = Vec::new();
                let mut shape_materials = Vec::new();
                for (part, material) in parts.iter() {
                    let (triangles, _) = part.mesh.triangles_with_tangents(
                        &Affine3A::IDENTITY,
                        part.smooth,
                        &part.tangents,
                    );
                    for triangle in triangles {
                        shapes.push(Shape::Triangle(triangle));
                        shape_materials.push(Some(*material));
                    }
                }
                (!shapes.is_empty()).then(|| Arc::new(Group::new(shapes, shape_materials)))
            })
            .clone();
        let Some(group) = group else {
            continue;
        };
        let Some(instance) = Transformed::new(Shape::Group(group), placed.world_from_local) else {
            notes.push(format!(
                "nodes[{}]: skipped, its transform is singular",
                placed.node
            ));
            continue;
        };
        scene.add_shape(Shape::Transformed(Box::new(instance)), 0, id);
    }

    plan.parts = read_meshes;
    plan.material_source = material_of.iter().map(|(&(i, _), &m)| (m, i)).collect();
    if camera.is_none() {
        let bounds = scene
            .shapes
            .iter()
            .fold(Aabb::EMPTY, |b, s| b.union(s.bounds()));
        scene.camera = framing::framing_camera(bounds, width, height);
    }
    for placed in &placements.lights {
        let (light, warning) = lights::read(document, placed)?;
        scene.lights.push(light);
        notes.extend(warning);
    }
    if scene.lights.is_empty() && !has_emission(&scene) {
        scene.lights.push(framing::headlight(&scene.camera));
        scene.ambient = Vec3::splat(0.1);
    }
    let warnings = notes
        .into_iter()
        .map(|message| Warning {
            path: document.path.clone(),
            line: 0,
            message,
        })
        .collect();
    Ok(Loaded { scene, warnings })
}

/// Material `m` glows (a constant or textured emission), which the path tracer samples as a
/// light on top-level triangles.
fn is_light_sampled(scene: &Scene, m: u32) -> bool {
    // The emissive factor, textured or not (a texture comes with a non-zero factor only).
    scene
        .materials
        .get(m as usize)
        .is_some_and(|m| m.emission.max_element() > 0.0)
}

/// Some material of the scene glows: the scene is lit even without lights.
fn has_emission(scene: &Scene) -> bool {
    scene.materials.iter().skip(1).any(|m| {
        m.emission != Vec3::ZERO || m.textures.as_ref().is_some_and(|t| t.emission.is_some())
    })
}
