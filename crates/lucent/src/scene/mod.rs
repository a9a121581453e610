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
    /// Material index of each shape (read it with [`Scene::material_of_shape`]: after
    /// [`Scene::compact_shape_materials`] it is empty and a narrower copy holds the indices).
    pub shape_material: Vec<u32>,
    /// `shape_material` in 1 or 2 bytes an index, or nothing.
    compact_shape_material: CompactIndices,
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
            compact_shape_material: CompactIndices::None,
            shape_id: Vec::new(),
            max_depth: 5,
            samples_per_pixel: 1,
            integrator: IntegratorKind::Whitted,
            path: PathOptions::default(),
        }
    }

    /// Radiance of a ray leaving the scene in unit `direction`. The uniform colour is inlined
    /// at every miss; a sky's or a map's lookup is a call.
    #[inline(always)]
    pub fn background_in(&self, direction: Vec3) -> Vec3 {
        match &self.backdrop {
            Backdrop::Uniform => self.background,
            _ => self.backdrop_radiance(direction),
        }
    }

    /// [`Self::background_in`] of a sky or an environment map, out of line.
    #[inline(never)]
    fn backdrop_radiance(&self, direction: Vec3) -> Vec3 {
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

    /// The material index of shape `shape` (an index into `materials`), or None past the end.
    #[inline(always)]
    pub fn material_of_shape(&self, shape: usize) -> Option<u32> {
        match &self.compact_shape_material {
            CompactIndices::None => self.shape_material.get(shape).copied(),
            CompactIndices::U8(m) => m.get(shape).map(|&i| i as u32),
            CompactIndices::U16(m) => m.get(shape).map(|&i| i as u32),
        }
    }

    /// Keeps the shapes' material indices in the fewest bytes the largest needs (1 byte up to
    /// 256 materials, 2 up to 65,536), for a scene that is only rendered from now on:
    /// `shape_material` is left empty. 3 or 2 bytes less per primitive through the render
    /// (1.7 MiB of balls6's). Undone by [`Scene::widen_shape_materials`].
    pub fn compact_shape_materials(&mut self) {
        let largest = self.shape_material.iter().copied().max().unwrap_or(0);
        self.compact_shape_material = if largest <= u8::MAX as u32 {
            CompactIndices::U8(self.shape_material.iter().map(|&i| i as u8).collect())
        } else if largest <= u16::MAX as u32 {
            CompactIndices::U16(self.shape_material.iter().map(|&i| i as u16).collect())
        } else {
            return;
        };
        self.shape_material = Vec::new();
    }

    /// The per-shape arrays (materials, in whichever width they are held, and ids), for a
    /// caller that reorders the shapes and must reorder them alike; empty ones are theirs too.
    pub fn shape_columns_mut(&mut self) -> [ShapeColumn<'_>; 2] {
        let materials = match &mut self.compact_shape_material {
            CompactIndices::None => ShapeColumn::U32(&mut self.shape_material),
            CompactIndices::U8(m) => ShapeColumn::U8(m),
            CompactIndices::U16(m) => ShapeColumn::U16(m),
        };
        [materials, ShapeColumn::U32(&mut self.shape_id)]
    }

    /// `shape_material` back in 4 bytes an index after [`Scene::compact_shape_materials`].
    pub fn widen_shape_materials(&mut self) {
        let widened = match std::mem::take(&mut self.compact_shape_material) {
            CompactIndices::None => return,
            CompactIndices::U8(m) => m.into_iter().map(u32::from).collect(),
            CompactIndices::U16(m) => m.into_iter().map(u32::from).collect(),
        };
        self.shape_material = widened;
    }

    pub fn add_shape(&mut self, shape: Shape, material: u32, id: u32) {
        self.widen_shape_materials();
        self.shapes.push(shape);
        self.shape_material.push(material);
        self.shape_id.push(id);
    }
}

/// One of a scene's per-shape arrays ([`Scene::shape_columns_mut`]).
pub enum ShapeColumn<'a> {
    U8(&'a mut [u8]),
    U16(&'a mut [u16]),
    U32(&'a mut [u32]),
}

impl ShapeColumn<'_> {
    pub fn len(&self) -> usize {
        match self {
            ShapeColumn::U8(c) => c.len(),
            ShapeColumn::U16(c) => c.len(),
            ShapeColumn::U32(c) => c.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A column of indices in 1 or 2 bytes each ([`Scene::compact_shape_materials`]).
#[derive(Clone, Debug, Default)]
enum CompactIndices {
    /// Not compacted: the 4-byte column is the one.
    #[default]
    None,
    U8(Vec<u8>),
    U16(Vec<u16>),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;

    fn scene_with_materials(materials: &[u32]) -> Scene {
        let camera = Camera::look_at(Vec3::Z * 5.0, Vec3::ZERO, Vec3::Y, 40.0).unwrap();
        let mut scene = Scene::new(camera, 4, 4);
        for (id, &m) in materials.iter().enumerate() {
            let sphere = crate::shape::Sphere::new(Vec3::ZERO, 1.0);
            scene.add_shape(Shape::Sphere(sphere), m, id as u32);
        }
        scene
    }

    #[test]
    fn material_indices_read_the_same_in_every_width() {
        for (largest, compact) in [(255u32, true), (256, true), (65_535, true), (65_536, false)] {
            let materials: Vec<u32> = (0..1000u32).map(|i| (i * 37) % (largest + 1)).collect();
            let mut materials = materials;
            materials[500] = largest;
            let mut scene = scene_with_materials(&materials);
            scene.compact_shape_materials();
            assert_eq!(scene.shape_material.is_empty(), compact, "{largest}");
            let width = match scene.shape_columns_mut()[0] {
                ShapeColumn::U8(_) => 1,
                ShapeColumn::U16(_) => 2,
                ShapeColumn::U32(_) => 4,
            };
            assert_eq!(
                width,
                if largest < 256 {
                    1
                } else if largest < 65_536 {
                    2
                } else {
                    4
                }
            );
            for (i, &m) in materials.iter().enumerate() {
                assert_eq!(scene.material_of_shape(i), Some(m));
            }
            assert_eq!(scene.material_of_shape(materials.len()), None);
            // A shape added later widens them back.
            scene.add_shape(
                Shape::Sphere(crate::shape::Sphere::new(Vec3::X, 1.0)),
                7,
                1000,
            );
            assert_eq!(scene.shape_material.len(), 1001);
            assert_eq!(scene.shape_material[..1000], materials[..]);
            assert_eq!(scene.material_of_shape(1000), Some(7));
        }
    }
}
