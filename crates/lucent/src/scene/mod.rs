//! The scene model: camera, image settings, lights, materials and primitives, independent of the
//! file format they were read from.

use crate::background::{Backdrop, Fog};
use crate::camera::Camera;
use crate::image::Output;
use crate::light::Light;
use crate::material::Material;
use crate::sampling::Sampling;
use crate::shape::Shape;
use crate::transport::{IntegratorKind, PathOptions};
use glam::Vec3;

#[derive(Clone, Debug)]
pub struct Scene {
    pub camera: Camera,
    pub width: u32,
    pub height: u32,
    /// Colour of rays that hit nothing, when `backdrop` is `Uniform`.
    pub background: Vec3,
    /// What rays that hit nothing see: the uniform `background`, a sky gradient or an image.
    pub backdrop: Backdrop,
    pub fog: Fog,
    /// Stratified or adaptive sampling and the reconstruction filter.
    pub sampling: Sampling,
    /// How the film is written (encoding, exposure, tone map, bit depth, alpha).
    pub output: Output,
    /// Ambient light intensity, multiplied by each surface's colour and diffuse weight.
    pub ambient: Vec3,
    pub lights: Vec<Light>,
    pub materials: Vec<Material>,
    pub shapes: Vec<Shape>,
    /// Material index of each shape.
    pub shape_material: Vec<u32>,
    /// The primitive number in the scene file (from 0) each shape came from; the id AOV shows it.
    pub shape_id: Vec<u32>,
    /// Maximum ray tree depth, the eye ray being depth 1.
    pub max_depth: u32,
    /// Samples per pixel the scene asks for (the command line may override it).
    pub samples_per_pixel: u32,
    /// Whitted (the default) or path tracing.
    pub integrator: IntegratorKind,
    pub path: PathOptions,
}

impl Scene {
    pub fn new(camera: Camera, width: u32, height: u32) -> Scene {
        Scene {
            camera,
            width,
            height,
            background: Vec3::ZERO,
            backdrop: Backdrop::Uniform,
            fog: Fog::None,
            sampling: Sampling::default(),
            output: Output::default(),
            ambient: Vec3::ZERO,
            lights: Vec::new(),
            materials: vec![Material::default()],
            shapes: Vec::new(),
            shape_material: Vec::new(),
            shape_id: Vec::new(),
            max_depth: 5,
            samples_per_pixel: 1,
            integrator: IntegratorKind::Whitted,
            path: PathOptions::default(),
        }
    }

    /// Radiance of a ray leaving the scene in unit `direction`.
    #[inline]
    pub fn background_in(&self, direction: Vec3) -> Vec3 {
        match &self.backdrop {
            Backdrop::Uniform => self.background,
            Backdrop::Sky(sky) => sky.radiance(direction),
            Backdrop::Environment(map) => map.radiance(direction),
        }
    }

    /// Adds a material and returns its index.
    pub fn add_material(&mut self, material: Material) -> u32 {
        self.materials.push(material);
        (self.materials.len() - 1) as u32
    }

    pub fn add_shape(&mut self, shape: Shape, material: u32, id: u32) {
        self.shapes.push(shape);
        self.shape_material.push(material);
        self.shape_id.push(id);
    }
}
