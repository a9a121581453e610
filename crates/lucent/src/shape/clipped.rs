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
//! kept, so a clipped surface shows its far side through the cut. As a solid in CSG
//! ([`Clipped::spans`]) a clipped solid is instead closed by the regions' faces: the shape's
//! solid intersected with the regions.

use super::{Boundary, Cuboid, LocalHit, Plane, Shape, Spans, Sphere, Surface};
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

/// Marks a [`LocalHit::part`] (from a CSG boundary) as a clip region's face: the low bits are the
/// region's index.
pub(crate) const REGION_PART: u32 = 1 << 31;

/// The span of a clip region along the ray's line, with the face data of the matching primitive.
#[inline]
fn region_span(region: &ClipRegion, ray: &Ray, leaf: u32) -> Option<(Boundary, Boundary)> {
    match *region {
        ClipRegion::Box(b) => Cuboid {
            min: b.min,
            max: b.max,
        }
        .span(ray, leaf),
        ClipRegion::Sphere { center, radius } => Sphere::new(center, radius).span(ray, leaf),
        ClipRegion::HalfSpace { normal, distance } => Plane { normal, distance }.span(ray, leaf),
    }
}

/// The region's own surface, outward (out of the region, hence out of the clipped solid).
fn region_surface(region: &ClipRegion, ray: &Ray, hit: &LocalHit) -> Surface {
    let hit = LocalHit { part: 0, ..*hit };
    match *region {
        ClipRegion::Box(b) => Cuboid {
            min: b.min,
            max: b.max,
        }
        .surface(ray, &hit),
        ClipRegion::Sphere { center, radius } => Sphere::new(center, radius).surface(ray, &hit),
        ClipRegion::HalfSpace { normal, distance } => Plane { normal, distance }.surface(ray, &hit),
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

    /// The shape's surface, or a clip region's where a CSG boundary says so (see [`Clipped::spans`]).
    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        if hit.part & REGION_PART == 0 {
            return self.shape.surface(ray, hit);
        }
        let index = (hit.part & !REGION_PART) as usize;
        match self.regions.get(index) {
            Some(region) => region_surface(region, ray, hit),
            // A region of a clipped shape inside this one: renumbered as in `spans`.
            None => {
                let inner = (index - self.regions.len()) as u32;
                self.shape.surface(
                    ray,
                    &LocalHit {
                        part: REGION_PART | inner,
                        ..*hit
                    },
                )
            }
        }
    }

    /// The clipped solid along the ray's line (CSG): the shape's spans intersected with each
    /// region's single span, so the cuts are closed by the regions' faces (unlike the clipped
    /// surface of [`Clipped::intersect`], which is open there). A boundary on region k has
    /// `part` = [`REGION_PART`] | k and the region's face data in u; regions of a clipped shape
    /// nested inside (through a transform) are renumbered after this one's. False when the shape
    /// is no solid.
    #[inline]
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) -> bool {
        if !self.shape.spans(ray, leaf, out) {
            return false;
        }
        let own = self.regions.len() as u32;
        out.renumber_parts(|part| {
            if part & REGION_PART != 0 {
                part + own
            } else {
                part
            }
        });
        for (k, region) in self.regions.iter().enumerate() {
            if out.is_empty() {
                break;
            }
            let tag = |b: Boundary| b.with_part(REGION_PART | k as u32);
            match region_span(region, ray, leaf) {
                Some((enter, exit)) => out.clip_to(tag(enter), tag(exit)),
                None => out.clear(),
            }
        }
        true
    }

    /// Empty when the regions do not overlap the shape; infinite when nothing bounds it.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }
}

impl Clipped {
    /// Bytes this clipped shape holds on the heap, the clipped shape's own included.
    pub(crate) fn heap_bytes(&self, seen: &mut super::SeenGroups) -> usize {
        std::mem::size_of_val(self)
            + std::mem::size_of_val(self.regions.as_slice())
            + self.shape.heap_bytes(seen)
    }
}
