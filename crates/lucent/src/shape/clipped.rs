//! A shape clipped by regions of space: only the parts of its surface inside every region are
//! kept ("a finite primitive is often an infinite one intersected with a region of space"). An
//! infinite cylinder clipped by a box is a finite tube; a quadric clipped by a sphere is a finite
//! piece of it. Scene syntax, on any object:
//! `clip: { box: { min: [..], max: [..] } }`, `clip: { sphere: { center: [..], radius: r } }`,
//! `clip: { plane: { normal: [..], distance: d } }` (keeps n . q <= d, the side the normal points
//! away from), or a list of these (all must hold). The regions live in the object's own space and
//! move with its transform.
//!
//! The shape's hits are visited in order along the ray and the first one inside the regions is
//! kept, so a clipped surface shows its far side through the cut.

use super::{LocalHit, Shape, Surface};
use crate::geometry::{Aabb, Ray};
use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub enum ClipRegion {
    Box(Aabb),
    Sphere {
        center: Vec3,
        radius: f32,
    },
    /// Keeps n . q <= distance (n unit length).
    HalfSpace {
        normal: Vec3,
        distance: f32,
    },
}

impl ClipRegion {
    #[inline]
    pub fn contains(&self, point: Vec3) -> bool {
        match self {
            ClipRegion::Box(b) => b.contains(point),
            ClipRegion::Sphere { center, radius } => {
                (point - *center).length_squared() <= radius * radius
            }
            ClipRegion::HalfSpace { normal, distance } => normal.dot(point) <= *distance,
        }
    }

    pub fn bounds(&self) -> Aabb {
        match self {
            ClipRegion::Box(b) => *b,
            ClipRegion::Sphere { center, radius } => Aabb::new(
                *center - Vec3::splat(*radius),
                *center + Vec3::splat(*radius),
            ),
            ClipRegion::HalfSpace { .. } => {
                Aabb::new(Vec3::splat(f32::NEG_INFINITY), Vec3::splat(f32::INFINITY))
            }
        }
    }
}

/// At most this many surface crossings are examined per ray (a torus has 4, a quadric 2).
const MAX_CROSSINGS: usize = 64;

#[derive(Clone, Debug)]
pub struct Clipped {
    pub shape: Shape,
    pub regions: Vec<ClipRegion>,
    bounds: Aabb,
}

impl Clipped {
    pub fn new(shape: Shape, regions: Vec<ClipRegion>) -> Self {
        let bounds = regions
            .iter()
            .fold(shape.bounds(), |b, r| b.intersection(r.bounds()));
        Clipped {
            shape,
            regions,
            bounds,
        }
    }

    #[inline]
    fn keeps(&self, point: Vec3) -> bool {
        self.regions.iter().all(|r| r.contains(point))
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let mut rest = *ray;
        for _ in 0..MAX_CROSSINGS {
            let hit = self.shape.intersect(&rest)?;
            if self.keeps(ray.at(hit.t)) {
                return Some(hit);
            }
            // The range is open at t_min, so the same crossing is not found again.
            rest.t_min = hit.t;
        }
        None
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        self.shape.surface(ray, hit)
    }

    /// Empty when the regions do not overlap the shape; infinite when nothing bounds it.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }
}
