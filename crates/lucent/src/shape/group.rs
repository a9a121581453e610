//! A group of shapes with its own BVH: the geometry of a definition, shared by every instance of
//! it (each instance is the group under a transform). 1,000 instances of a 100,000-triangle mesh
//! hold one copy of the triangles and one BVH; the top-level BVH holds the 1,000 instances.
//! The hit's `part` names the shape inside the group, so its surface and material can be found.

use super::{LocalHit, Shape, Surface};
use crate::accel::Accel;
use crate::geometry::{Aabb, Ray};
use crate::stats::RayStats;

#[derive(Debug)]
pub struct Group {
    pub accel: Accel,
    /// Material of each accel slot; None takes the instance's material.
    pub materials: Vec<Option<u32>>,
    bounds: Aabb,
}

impl Group {
    /// `materials[i]` belongs to `shapes[i]`.
    pub fn new(shapes: Vec<Shape>, materials: Vec<Option<u32>>) -> Group {
        let bounds = shapes.iter().fold(Aabb::EMPTY, |b, s| b.union(s.bounds()));
        let accel = Accel::from_shapes(shapes);
        let materials = accel
            .scene_index
            .iter()
            .map(|&i| materials.get(i as usize).copied().flatten())
            .collect();
        Group {
            accel,
            materials,
            bounds,
        }
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        // Instance-internal tests are not counted: the statistics count top-level work.
        let hit = self.accel.intersect(ray, &mut RayStats::default())?;
        Some(LocalHit {
            t: hit.t,
            u: hit.u,
            v: hit.v,
            part: hit.primitive,
        })
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.accel.occluded(ray, &mut RayStats::default())
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let shape = &self.accel.shapes[hit.part as usize];
        shape.surface(ray, &LocalHit { part: 0, ..*hit })
    }

    pub fn bounds(&self) -> Aabb {
        self.bounds
    }
}
