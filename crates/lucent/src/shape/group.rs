//! A group of shapes with its own BVH: the geometry of a definition, shared by every instance of
//! it (each instance is the group under a transform). 1,000 instances of a 100,000-triangle mesh
//! hold one copy of the triangles and one BVH; the top-level BVH holds the 1,000 instances.
//! The hit's `part` names the shape inside the group, so its surface and material can be found.
//! A group of triangles only is a closed mesh to CSG, a solid ([`Group::spans`]).

use super::{Boundary, LocalHit, RayShear, Shape, Spans, Surface};
use crate::accel::Accel;
use crate::geometry::{max_abs, Aabb, Ray};
use crate::stats::RayStats;

#[derive(Debug)]
pub struct Group {
    pub accel: Accel,
    /// Material of each accel slot; None takes the instance's material.
    pub materials: Vec<Option<u32>>,
    bounds: Aabb,
    /// Every shape is a triangle: the group can be a closed mesh, a solid for CSG.
    triangles_only: bool,
}

impl Group {
    /// `materials[i]` belongs to `shapes[i]`.
    pub fn new(shapes: Vec<Shape>, materials: Vec<Option<u32>>) -> Group {
        let bounds = shapes.iter().fold(Aabb::EMPTY, |b, s| b.union(s.bounds()));
        let triangles_only =
            !shapes.is_empty() && shapes.iter().all(|s| matches!(s, Shape::Triangle(_)));
        let accel = Accel::from_shapes(shapes);
        let materials = accel
            .scene_indices()
            .iter()
            .map(|&i| materials.get(i as usize).copied().flatten())
            .collect();
        Group {
            accel,
            materials,
            bounds,
            triangles_only,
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
        let shape = &self.accel.shapes()[hit.part as usize];
        shape.surface(ray, &LocalHit { part: 0, ..*hit })
    }

    /// The solid inside a closed triangle mesh, along the ray's line (CSG): all crossings of the
    /// line before t_max are sorted, and the line is inside where their winding number (+1 for
    /// each crossing against a triangle's normal, -1 along it) is not zero, so meshes wound either
    /// way work. A ray through a shared edge or vertex may be reported by several triangles (the
    /// watertight test guarantees at least one); such duplicates cross in the same direction at
    /// the same distance up to rounding, so neighbouring crossings of one direction closer than a
    /// tolerance (a millionth of the ray's scale) count once. A boundary's `part` is the
    /// triangle's slot, as [`Group::surface`] needs. At most [`MAX_CROSSINGS`] crossings are
    /// kept (the nearest); past the last kept one the spans are cut off by the horizon. False for
    /// a group that is not all triangles. A mesh that is not closed gives spans that may end at
    /// +inf.
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) -> bool {
        out.begin(ray);
        if !self.triangles_only {
            return false;
        }
        let line = Ray::with_range(ray.origin, ray.direction, f32::NEG_INFINITY, ray.t_max);
        let shear = RayShear::new(ray.direction);
        let mut crossings = Crossings::default();
        self.accel.visit_candidates(&line, |slot, shape| {
            if let Shape::Triangle(triangle) = shape {
                if let Some(hit) = triangle.intersect_sheared(&line, &shear) {
                    let facing = (triangle.v1() - triangle.v0())
                        .cross(triangle.v2() - triangle.v0())
                        .dot(ray.direction);
                    let winding = if facing < 0.0 { 1 } else { -1 };
                    crossings.insert(Crossing {
                        t: hit.t,
                        u: hit.u,
                        v: hit.v,
                        slot,
                        winding,
                    });
                }
            }
        });
        let crossings = crossings.as_slice();
        let tolerance = 1e-6
            * (max_abs(ray.origin)
                + self.bounds.extent().max_element()
                + max_abs(self.bounds.center()));
        let boundary = |c: &Crossing| Boundary::new(c.t, leaf, c.u, c.v).with_part(c.slot);
        let mut winding = 0i32;
        let mut enter = Boundary::at(f32::NEG_INFINITY, leaf);
        for (k, crossing) in crossings.iter().enumerate() {
            let duplicate = k > 0 && {
                let previous = &crossings[k - 1];
                previous.winding == crossing.winding && crossing.t - previous.t <= tolerance
            };
            if duplicate {
                continue;
            }
            let before = winding;
            winding += crossing.winding as i32;
            if before == 0 && winding != 0 {
                enter = boundary(crossing);
            } else if before != 0 && winding == 0 {
                out.push(enter, boundary(crossing));
            }
        }
        if winding != 0 {
            // Still inside at t_max (or an open mesh): the exit lies beyond the range.
            out.push(enter, Boundary::at(f32::INFINITY, leaf));
        }
        if crossings.len() == MAX_CROSSINGS {
            out.limit_horizon(crossings[MAX_CROSSINGS - 1].t);
        }
        true
    }

    pub fn bounds(&self) -> Aabb {
        self.bounds
    }
}

/// How many crossings of a mesh along one ray [`Group::spans`] keeps.
pub const MAX_CROSSINGS: usize = 64;

/// A triangle crossed by the ray's line.
#[derive(Clone, Copy, Debug, Default)]
struct Crossing {
    t: f32,
    u: f32,
    v: f32,
    slot: u32,
    /// +1 entering (against the triangle's normal), -1 leaving.
    winding: i8,
}

/// The nearest crossings, sorted by distance, without allocation.
struct Crossings {
    len: usize,
    items: [Crossing; MAX_CROSSINGS],
}

impl Default for Crossings {
    fn default() -> Self {
        Crossings {
            len: 0,
            items: [Crossing::default(); MAX_CROSSINGS],
        }
    }
}

impl Crossings {
    /// Inserts in order; when full, the farthest crossing is dropped.
    fn insert(&mut self, crossing: Crossing) {
        let mut k = self.len;
        if k == MAX_CROSSINGS {
            if !(crossing.t < self.items[k - 1].t) {
                return;
            }
            k -= 1;
        } else {
            self.len += 1;
        }
        while k > 0 && self.items[k - 1].t > crossing.t {
            self.items[k] = self.items[k - 1];
            k -= 1;
        }
        self.items[k] = crossing;
    }

    fn as_slice(&self) -> &[Crossing] {
        &self.items[..self.len]
    }
}

impl Group {
    /// Bytes this group holds: its shapes (and theirs), BVH and part materials.
    pub(crate) fn heap_bytes(&self, seen: &mut super::SeenGroups) -> usize {
        std::mem::size_of_val(self)
            + std::mem::size_of_val(self.materials.as_slice())
            + self.accel.heap_bytes(seen)
    }
}
