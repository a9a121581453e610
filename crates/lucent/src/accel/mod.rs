//! Acceleration: the scene's primitives reordered for a BVH over the bounded ones, with unbounded
//! primitives (infinite planes) tested separately so they cannot ruin the hierarchy.

pub mod bvh;

pub use bvh::Bvh;

use crate::geometry::Ray;
use crate::shape::{LocalHit, Shape};
use crate::stats::RayStats;

/// The closest hit: a small `Copy` record (distance, primitive, local coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    /// Position in [`Accel::shapes`].
    pub primitive: u32,
    pub u: f32,
    pub v: f32,
}

impl Hit {
    pub fn local(&self) -> LocalHit {
        LocalHit { t: self.t, u: self.u, v: self.v }
    }
}

pub struct Accel {
    /// Bounded shapes in BVH leaf order, then unbounded ones.
    pub shapes: Vec<Shape>,
    /// For each entry of `shapes`, its index in the scene (file order).
    pub scene_index: Vec<u32>,
    pub bvh: Bvh,
    bounded: usize,
}

impl Accel {
    pub fn build(scene_shapes: &[Shape]) -> Accel {
        let (bounded, unbounded): (Vec<u32>, Vec<u32>) =
            (0..scene_shapes.len() as u32).partition(|&i| {
                let s = &scene_shapes[i as usize];
                s.is_bounded() && s.bounds().is_finite()
            });
        let bounds: Vec<_> = bounded.iter().map(|&i| scene_shapes[i as usize].bounds()).collect();
        let bvh = Bvh::build(&bounds);
        let mut scene_index: Vec<u32> = bvh.order.iter().map(|&k| bounded[k as usize]).collect();
        scene_index.extend_from_slice(&unbounded);
        let shapes = scene_index.iter().map(|&i| scene_shapes[i as usize].clone()).collect();
        Accel { shapes, scene_index, bvh, bounded: bounded.len() }
    }

    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Closest hit within the ray's range.
    #[inline]
    pub fn intersect(&self, ray: &Ray, stats: &mut RayStats) -> Option<Hit> {
        let mut r = *ray;
        let shapes = &self.shapes;
        let mut best = self
            .bvh
            .closest(&mut r, stats, |slot, ray| shapes[slot as usize].intersect(ray).map(|h| (h.t, h)))
            .map(|(slot, h)| Hit { t: h.t, primitive: slot, u: h.u, v: h.v });
        for slot in self.bounded..self.shapes.len() {
            stats.intersection_tests += 1;
            if let Some(h) = self.shapes[slot].intersect(&r) {
                stats.intersection_hits += 1;
                r.t_max = h.t;
                best = Some(Hit { t: h.t, primitive: slot as u32, u: h.u, v: h.v });
            }
        }
        best
    }

    /// Is anything hit within the ray's range?
    #[inline]
    pub fn occluded(&self, ray: &Ray, stats: &mut RayStats) -> bool {
        for slot in self.bounded..self.shapes.len() {
            stats.intersection_tests += 1;
            if self.shapes[slot].occluded(ray) {
                stats.intersection_hits += 1;
                return true;
            }
        }
        let shapes = &self.shapes;
        self.bvh.any(ray, stats, |slot, ray| shapes[slot as usize].occluded(ray))
    }

    /// The reference: test every primitive and keep the nearest hit. Used by tests as the oracle.
    pub fn intersect_brute_force(&self, ray: &Ray) -> Option<Hit> {
        let mut r = *ray;
        let mut best = None;
        for (slot, shape) in self.shapes.iter().enumerate() {
            if let Some(h) = shape.intersect(&r) {
                r.t_max = h.t;
                best = Some(Hit { t: h.t, primitive: slot as u32, u: h.u, v: h.v });
            }
        }
        best
    }
}
