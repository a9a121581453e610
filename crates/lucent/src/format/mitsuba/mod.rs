//! Mitsuba 3 XML scenes (`.xml`): a documented subset (docs/mitsuba.md) read into a
//! [`Description`] (the sensor, integrator settings, BSDFs, shapes and emitters as written), then
//! built into a lucent [`Scene`] rendered by the path tracer, or written as native YAML by
//! `lucent convert` ([`to_native`]). Anything outside the subset is an error naming the element,
//! its type and its line:column, never a silent approximation.

pub mod bsdfs;
pub mod emitters;
pub mod params;
pub mod sensor;
pub mod shapes;
pub mod textures;
pub mod transform;
pub mod write;
pub mod xml;

use self::bsdfs::BsdfSpec;
use self::emitters::{Emitter, Environment};
use self::params::{Context, Plugin};
use self::sensor::SensorSpec;
use self::shapes::ShapeSpec;
use self::xml::{Element, Source};
use crate::background::{Backdrop, EnvironmentMap};
use crate::format::{LoadError, Loaded, Warning};
use crate::light::Light;
use crate::material::Material;
use crate::scene::Scene;
use crate::texture::ColorSource;
use crate::transport::IntegratorKind;
use glam::Vec3;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// Mitsuba's max_depth −1 (unlimited) becomes this many bounces: Russian roulette ends paths
/// long before.
pub const UNLIMITED_DEPTH: u32 = 1024;

/// A Mitsuba scene as read.
#[derive(Clone, Debug)]
pub struct Description<'a> {
    pub sensor: SensorSpec,
    pub max_depth: u32,
    pub rr_depth: u32,
    /// Distinct BSDFs; index `bsdfs.len()` is never used (shapes without one take
    /// [`bsdfs::default_bsdf`], stored as the last entry when any shape needs it).
    pub bsdfs: Vec<BsdfSpec>,
    pub shapes: Vec<ShapeSpec<'a>>,
    /// Index into `bsdfs` of each shape.
    pub shape_bsdf: Vec<usize>,
    pub lights: Vec<Light>,
    pub environment: Option<Environment>,
}

/// Reads and builds a Mitsuba scene.
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    load_with(path, &[])
}

/// [`load`] with `<default>` parameters overridden (Mitsuba's `-D name=value`).
pub fn load_with(path: &Path, overrides: &[(String, String)]) -> Result<Loaded, LoadError> {
    let text = read_text(path)?;
    let source = Source::new(path, &text);
    let root = xml::parse(&text, &source, overrides)?;
    let context = Context::new(&source, &root)?;
    let description = describe(&root, &context)?;
    let scene = build(&description, &source)?;
    Ok(Loaded {
        scene,
        warnings: Vec::<Warning>::new(),
    })
}

/// The native YAML text of a Mitsuba scene (`lucent convert scene.xml`).
pub fn to_native(path: &Path) -> Result<(String, Vec<Warning>), LoadError> {
    let text = read_text(path)?;
    let source = Source::new(path, &text);
    let root = xml::parse(&text, &source, &[])?;
    let context = Context::new(&source, &root)?;
    let description = describe(&root, &context)?;
    let yaml = write::native(&description, &context.bitmaps.borrow(), path).map_err(|message| {
        LoadError::File {
            path: path.to_path_buf(),
            message,
        }
    })?;
    Ok((yaml, Vec::new()))
}

fn read_text(path: &Path) -> Result<String, LoadError> {
    crate::dependencies::note(path);
    let bytes = crate::format::read_file(path)?;
    String::from_utf8(bytes).map_err(|_| LoadError::File {
        path: path.to_path_buf(),
        message: "not UTF-8 text".into(),
    })
}

/// Reads the `<scene>` element's children.
pub fn describe<'a>(
    root: &'a Element,
    context: &Context<'a>,
) -> Result<Description<'a>, LoadError> {
    if root.tag != "scene" {
        return Err(context.error(
            root,
            format!("expected <scene> at the top, found <{}>", root.tag),
        ));
    }
    params::check_attributes(root, &["version"], context)?;
    let scene_plugin = Plugin::empty(root, context);
    let mut sensor = None;
    let (mut max_depth, mut rr_depth) = (UNLIMITED_DEPTH, 5);
    let mut bsdfs: Vec<BsdfSpec> = Vec::new();
    let mut bsdf_index: HashMap<*const Element, usize> = HashMap::new();
    let mut shapes = Vec::new();
    let mut lights = Vec::new();
    let mut environment = None;
    let mut integrator_seen = false;
    for child in &root.children {
        match child.tag.as_str() {
            "default" => {}
            "integrator" => {
                if integrator_seen {
                    return Err(context.error(child, "a second <integrator>"));
                }
                integrator_seen = true;
                (max_depth, rr_depth) = integrator(child, &scene_plugin)?;
            }
            "sensor" => {
                if sensor.is_some() {
                    return Err(context.error(child, "a second <sensor>: lucent renders one view"));
                }
                sensor = Some(sensor::read(child, &scene_plugin)?);
            }
            "bsdf" => {
                let spec = bsdfs::read(child, &scene_plugin)?;
                bsdf_index.insert(child as *const Element, bsdfs.len());
                bsdfs.push(spec);
            }
            // Read where a BSDF uses it (textures have no meaning on their own).
            "texture" if child.attribute("id").is_some() => {}
            "shape" => shapes.push(shapes::read(child, &scene_plugin)?),
            "emitter" => match emitters::read(child, &scene_plugin)? {
                Emitter::Light(light) => lights.push(light),
                Emitter::Environment(e) => {
                    if environment.is_some() {
                        return Err(context
                            .error(child, "a second environment emitter (constant or envmap)"));
                    }
                    environment = Some(e);
                }
            },
            other => {
                return Err(context.error(
                    child,
                    format!(
                        "{} is not supported here (see docs/mitsuba.md)",
                        if other.is_empty() {
                            "this".into()
                        } else {
                            params::describe(child)
                        }
                    ),
                ))
            }
        }
    }
    let Some(sensor) = sensor else {
        return Err(context.error(root, "the scene has no <sensor>"));
    };
    let mut shape_bsdf = Vec::with_capacity(shapes.len());
    let mut default_index = None;
    for shape in &shapes {
        let index = match shape.bsdf {
            None => *default_index.get_or_insert_with(|| {
                bsdfs.push(bsdfs::default_bsdf());
                bsdfs.len() - 1
            }),
            Some(element) => match bsdf_index.get(&(element as *const Element)) {
                Some(&i) => i,
                None => {
                    let spec = bsdfs::read(element, &scene_plugin)?;
                    bsdf_index.insert(element as *const Element, bsdfs.len());
                    bsdfs.push(spec);
                    bsdfs.len() - 1
                }
            },
        };
        shape_bsdf.push(index);
    }
    Ok(Description {
        sensor,
        max_depth,
        rr_depth,
        bsdfs,
        shapes,
        shape_bsdf,
        lights,
        environment,
    })
}

/// `<integrator type="path">`: (max_depth, rr_depth).
fn integrator(element: &Element, parent: &Plugin) -> Result<(u32, u32), LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    if element.kind() != "path" {
        return Err(plugin.error(format!(
            "unknown integrator type '{}': lucent's Mitsuba reader supports path",
            element.kind()
        )));
    }
    let max_depth = match plugin.integer("max_depth", -1)? {
        -1 => UNLIMITED_DEPTH,
        d if (1..=UNLIMITED_DEPTH as i64).contains(&d) => d as u32,
        d => {
            return Err(plugin.error(format!(
                "max_depth must be -1 or 1 to {UNLIMITED_DEPTH}, got {d}"
            )))
        }
    };
    let rr_depth = plugin.integer("rr_depth", 5)?;
    if !(1..=i64::from(UNLIMITED_DEPTH)).contains(&rr_depth) {
        return Err(plugin.error(format!(
            "rr_depth must be 1 to {UNLIMITED_DEPTH}, got {rr_depth}"
        )));
    }
    if plugin.boolean("hide_emitters", false)? {
        return Err(plugin.error("hide_emitters is not supported"));
    }
    plugin.finish()?;
    Ok((max_depth, rr_depth as u32))
}

/// The lucent scene: one material per distinct (BSDF, emitted radiance) pair.
pub fn build(description: &Description, source: &Source) -> Result<Scene, LoadError> {
    let sensor = &description.sensor;
    let mut scene = Scene::new(sensor.camera.clone(), sensor.width, sensor.height);
    scene.samples_per_pixel = sensor.samples_per_pixel;
    scene.sampling.filter = sensor.filter;
    scene.integrator = IntegratorKind::Path;
    // Mitsuba writes PNGs in sRGB: so does lucent for its scenes (EXR stays linear).
    scene.output.encoding = crate::image::Encoding::Srgb;
    scene.max_depth = description.max_depth;
    scene.path.rr_depth = description.rr_depth;
    scene.lights = description.lights.clone();
    let mut materials: HashMap<(usize, [u32; 3]), u32> = HashMap::new();
    for (index, (shape, &bsdf)) in description
        .shapes
        .iter()
        .zip(&description.shape_bsdf)
        .enumerate()
    {
        let key = (bsdf, shape.emission.to_array().map(f32::to_bits));
        let material = match materials.get(&key) {
            Some(&m) => m,
            None => {
                let m = scene.add_material(material(&description.bsdfs[bsdf], shape.emission));
                materials.insert(key, m);
                m
            }
        };
        let built = shapes::build(shape).map_err(|message| LoadError::File {
            path: source.path.clone(),
            message: format!("shape {}: {message}", index + 1),
        })?;
        for part in built {
            scene.add_shape(part, material, index as u32);
        }
    }
    match &description.environment {
        None => {}
        Some(Environment::Constant(radiance)) => {
            scene.background = *radiance;
            scene.backdrop = Backdrop::Uniform;
        }
        Some(Environment::Map {
            path,
            up,
            front,
            scale,
            ..
        }) => {
            let map =
                EnvironmentMap::read(path, *up, *front, *scale).map_err(|e| LoadError::File {
                    path: source.path.clone(),
                    message: format!("envmap: {e}"),
                })?;
            scene.backdrop = Backdrop::Environment(Arc::new(map));
        }
    }
    Ok(scene)
}

/// The lucent material of a BSDF with an emitted radiance; the Whitted keys get the diffuse
/// colour where there is one, so a Whitted render of the scene is recognisable.
fn material(bsdf: &BsdfSpec, emission: Vec3) -> Material {
    let color = match &bsdf.model {
        crate::bsdf::BsdfModel::Diffuse {
            reflectance: ColorSource::Constant(c),
        } => *c,
        _ => Vec3::splat(0.5),
    };
    Material {
        color,
        emission,
        // Mitsuba's area emitters light only their front side.
        one_sided_emission: true,
        two_sided: bsdf.two_sided,
        bsdf: Some(Arc::new(bsdf.model.clone())),
        ..Material::default()
    }
}
