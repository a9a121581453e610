//! A shape placed by an affine transform it cannot absorb (a sphere scaled unevenly becomes an
//! ellipsoid, a rotated box stays a box only in its own frame). Rays are mapped into the shape's
//! object space, intersected there and the hit mapped back; normals transform by the inverse
//! transpose. Shapes that can absorb a transform exactly (triangles, polygons, planes, quadrics,
//! and analytic shapes under rotation, translation and uniform scale) are baked by the loader
//! instead, which is faster.
//!
//! The object-space direction is renormalised, so object-space distances are t * |M^-1 v|: the
//! shapes keep their unit-direction precondition and the ray's range maps exactly.

use super::{LocalHit, Shape, Spans, Surface};
use crate::geometry::{Aabb, Ray};
use glam::{Affine3A, Mat3A, Vec3};

#[derive(Clone, Debug)]
pub struct Transformed {
    pub shape: Shape,
    pub world_from_object: Affine3A,
    pub object_from_world: Affine3A,
    /// The inverse transpose of world_from_object's linear part: maps object normals to world.
    normal_world_from_object: Mat3A,
    bounds: Aabb,
}

impl Transformed {
    /// None when the transform is singular or not finite.
    pub fn new(shape: Shape, world_from_object: Affine3A) -> Option<Self> {
        let determinant = world_from_object.matrix3.determinant();
        if !(determinant.abs() > 0.0) || !world_from_object.is_finite() {
            return None;
        }
        let object_from_world = world_from_object.inverse();
        if !object_from_world.is_finite() {
            return None;
        }
        let bounds = shape.bounds().transformed(&world_from_object);
        Some(Transformed {
            shape,
            world_from_object,
            object_from_world,
            normal_world_from_object: object_from_world.matrix3.transpose(),
            bounds,
        })
    }

    /// The ray in object space and the factor from world to object distances.
    #[inline(always)]
    fn object_ray(&self, ray: &Ray) -> (Ray, f32) {
        let direction = self.object_from_world.transform_vector3(ray.direction);
        let length = direction.length();
        let object = Ray::with_range(
            self.object_from_world.transform_point3(ray.origin),
            direction / length,
            ray.t_min * length,
            ray.t_max * length,
        );
        (object, length)
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let (object, length) = self.object_ray(ray);
        let hit = self.shape.intersect(&object)?;
        let t = hit.t / length;
        // Division can round onto the range's ends; the world range is what callers trust.
        (t > ray.t_min && t < ray.t_max).then_some(LocalHit { t, ..hit })
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        let (object, _) = self.object_ray(ray);
        self.shape.occluded(&object)
    }

    /// The inner solid's spans along the ray's line (CSG), computed in object space and scaled
    /// back to world distances; false when the inner shape is no solid.
    #[inline]
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) -> bool {
        let (object, length) = self.object_ray(ray);
        let solid = self.shape.spans(&object, leaf, out);
        out.divide_distances(length, ray);
        solid
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let (object, length) = self.object_ray(ray);
        let local = self.shape.surface(
            &object,
            &LocalHit {
                t: hit.t * length,
                ..*hit
            },
        );
        let normal = |n: Vec3| (self.normal_world_from_object * n).normalize_or(n);
        Surface {
            point: self.world_from_object.transform_point3(local.point),
            geometric_normal: normal(local.geometric_normal),
            shading_normal: normal(local.shading_normal),
            uv: local.uv,
        }
    }

    pub fn bounds(&self) -> Aabb {
        self.bounds
    }
}
