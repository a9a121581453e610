//! Geometric primitives.
//!
//! Every primitive follows one recipe: put the ray q = p + v t into the shape's implicit equation
//! F(q) = 0, solve for t and keep the smallest t inside the ray's range. [`Shape::intersect`] is the
//! cheap part (t and local coordinates only); [`Shape::surface`] computes normals and uv for the one
//! hit that is kept. Shapes form a closed enum dispatched with `match`, stored contiguously.

mod clipped;
mod cone;
mod csg;
mod cuboid;
mod disc;
mod group;
mod height_field;
mod infinite;
mod isosurface;
mod mesh;
mod plane;
mod polygon;
mod polynomial;
mod quadric;
mod spans;
mod sphere;
mod torus;
mod transformed;
mod triangle;
mod triangle_block;
mod triangle_rays;
mod vertex_table;

pub use clipped::{ClipRegion, Clipped};
pub use cone::{Cone, MAX_PIECES as MAX_CONE_PIECES};
pub use csg::{Csg, CsgError, CsgLeaf, CsgNode, CsgOperation};
pub use cuboid::Cuboid;
pub use disc::Disc;
pub use group::Group;
pub use height_field::{HeightField, HeightFieldError};
pub use infinite::{InfiniteCone, InfiniteCylinder};
pub use isosurface::{Container, Isosurface};
pub use mesh::{MeshError, TriangleMesh};
pub use plane::Plane;
pub use polygon::{polygon_parts_into, polygon_shapes, polygon_shapes_into, Polygon};
pub use quadric::Quadric;
pub use spans::{Boundary, Span, Spans, MAX_SPANS};
pub use sphere::{Sphere, SphereHits4};
pub use torus::Torus;
pub use transformed::Transformed;
pub use triangle::{RayShear, Triangle, TriangleAttributes, VertexTangents};
pub use triangle_block::{Hits4, TriangleHits, TriangleRows};
pub use triangle_rays::{Hits8, ShearedRays8};
pub use vertex_table::SharedVertices;

use crate::geometry::{Aabb, Ray};
use glam::{Vec2, Vec3, Vec4};
use std::sync::Arc;

/// The cheap result of an intersection: distance and the shape's local coordinates (barycentrics
/// for triangles), enough to compute the surface later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalHit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
    /// Which part of a compound shape was hit (the primitive inside an instance); 0 otherwise.
    pub part: u32,
}

impl LocalHit {
    #[inline(always)]
    pub fn at(t: f32) -> Self {
        LocalHit {
            t,
            u: 0.0,
            v: 0.0,
            part: 0,
        }
    }

    #[inline(always)]
    pub fn new(t: f32, u: f32, v: f32) -> Self {
        LocalHit { t, u, v, part: 0 }
    }
}

/// Surface details at the kept hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    pub point: Vec3,
    /// Unit normal of the true surface, on the shape's front side (outward for solids).
    pub geometric_normal: Vec3,
    /// Unit normal used for shading (interpolated for smooth triangles), on the same side as
    /// `geometric_normal`.
    pub shading_normal: Vec3,
    pub uv: Vec2,
}

#[derive(Clone, Debug)]
pub enum Shape {
    Sphere(Sphere),
    Plane(Plane),
    Triangle(Triangle),
    Polygon(Box<Polygon>),
    Cone(Cone),
    Cuboid(Cuboid),
    Disc(Disc),
    Torus(Box<Torus>),
    Quadric(Box<Quadric>),
    InfiniteCylinder(InfiniteCylinder),
    InfiniteCone(InfiniteCone),
    HeightField(Box<HeightField>),
    Isosurface(Box<Isosurface>),
    Transformed(Box<Transformed>),
    Clipped(Box<Clipped>),
    /// A definition's shapes with their own BVH, shared by all its instances.
    Group(Arc<Group>),
    /// Union, intersection or difference of solids.
    Csg(Box<Csg>),
}

// 48 bytes: the largest kinds held inline (a triangle, 44 bytes with its attributes' address
// in two words; a cone, 44) beside a 4-byte tag. Every primitive pays this, so it is kept here
// (docs/performance.md, issue 27's memory target).
#[cfg(target_pointer_width = "64")]
const _: () = assert!(std::mem::size_of::<Shape>() == 48);

impl Shape {
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        self.intersect_with(ray, || RayShear::new(ray.direction))
    }

    /// [`Self::intersect`] with the ray's triangle shear computed once by the caller (a BVH
    /// traversal tests many shapes against one ray).
    #[inline(always)]
    pub fn intersect_sheared(&self, ray: &Ray, shear: &RayShear) -> Option<LocalHit> {
        self.intersect_with(ray, || *shear)
    }

    /// One dispatch for both: `shear` is called only for a triangle.
    #[inline(always)]
    fn intersect_with(&self, ray: &Ray, shear: impl FnOnce() -> RayShear) -> Option<LocalHit> {
        match self {
            Shape::Sphere(s) => s.intersect(ray),
            Shape::Plane(s) => s.intersect(ray),
            Shape::Triangle(s) => s.intersect_sheared(ray, &shear()),
            Shape::Polygon(s) => s.intersect(ray),
            Shape::Cone(s) => s.intersect(ray),
            Shape::Cuboid(s) => s.intersect(ray),
            Shape::Disc(s) => s.intersect(ray),
            Shape::Torus(s) => s.intersect(ray),
            Shape::Quadric(s) => s.intersect(ray),
            Shape::InfiniteCylinder(s) => s.intersect(ray),
            Shape::InfiniteCone(s) => s.intersect(ray),
            Shape::HeightField(s) => s.intersect(ray),
            Shape::Isosurface(s) => s.intersect(ray),
            Shape::Transformed(s) => s.intersect(ray),
            Shape::Clipped(s) => s.intersect(ray),
            Shape::Group(s) => s.intersect(ray),
            Shape::Csg(s) => s.intersect(ray),
        }
    }

    /// Is there any hit inside the ray's range? (Shadow rays.)
    #[inline(always)]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.occluded_with(ray, || RayShear::new(ray.direction))
    }

    /// [`Self::occluded`] with the ray's triangle shear computed once by the caller.
    #[inline(always)]
    pub fn occluded_sheared(&self, ray: &Ray, shear: &RayShear) -> bool {
        self.occluded_with(ray, || *shear)
    }

    #[inline(always)]
    fn occluded_with(&self, ray: &Ray, shear: impl FnOnce() -> RayShear) -> bool {
        // The SPD's shapes inline, the rest in a call of its own: inlined, their bodies made
        // every shadow test's frame large (hundreds of bytes and six saved registers).
        match self {
            Shape::Sphere(s) => s.occluded(ray),
            Shape::Cone(s) => s.occluded(ray),
            Shape::Triangle(s) => s.intersect_sheared(ray, &shear()).is_some(),
            Shape::Polygon(s) => s.intersect(ray).is_some(),
            _ => self.occluded_elsewhere(ray),
        }
    }

    /// [`Self::occluded`] for the shapes `occluded_with` does not inline.
    #[inline(never)]
    fn occluded_elsewhere(&self, ray: &Ray) -> bool {
        match self {
            Shape::Sphere(s) => s.occluded(ray),
            Shape::Cone(s) => s.occluded(ray),
            Shape::Cuboid(s) => s.occluded(ray),
            Shape::Disc(s) => s.occluded(ray),
            Shape::Torus(s) => s.occluded(ray),
            Shape::Quadric(s) => s.occluded(ray),
            Shape::InfiniteCylinder(s) => s.occluded(ray),
            Shape::InfiniteCone(s) => s.occluded(ray),
            Shape::HeightField(s) => s.occluded(ray),
            Shape::Isosurface(s) => s.occluded(ray),
            Shape::Transformed(s) => s.occluded(ray),
            Shape::Group(s) => s.occluded(ray),
            Shape::Csg(s) => s.occluded(ray),
            Shape::Triangle(s) => s.intersect(ray).is_some(),
            Shape::Plane(s) => s.intersect(ray).is_some(),
            Shape::Polygon(s) => s.intersect(ray).is_some(),
            Shape::Clipped(s) => s.intersect(ray).is_some(),
        }
    }

    /// The intervals of the ray's whole line inside the shape as a closed solid (for CSG), into
    /// `out`: every span that overlaps the ray's range, complete (see [`Spans`]), with boundaries
    /// labelled `leaf` and carrying what [`Shape::surface`] needs. False when the shape is not a
    /// closed solid (a triangle, polygon, disc, open cone, infinite cone, a group that is not a
    /// triangle mesh), which depends only on the shape, never on the ray; `out` is then empty.
    #[inline]
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) -> bool {
        match self {
            Shape::Sphere(s) => s.spans(ray, leaf, out),
            Shape::Plane(s) => s.spans(ray, leaf, out),
            Shape::Cuboid(s) => s.spans(ray, leaf, out),
            Shape::Torus(s) => s.spans(ray, leaf, out),
            Shape::Quadric(s) => s.spans(ray, leaf, out),
            Shape::InfiniteCylinder(s) => spans::infinite_cylinder_spans(s, ray, leaf, out),
            Shape::Cone(s) => return s.spans(ray, leaf, out),
            Shape::Transformed(s) => return s.spans(ray, leaf, out),
            Shape::Clipped(s) => return s.spans(ray, leaf, out),
            Shape::Group(s) => return s.spans(ray, leaf, out),
            Shape::Csg(s) => return s.spans(ray, leaf, out),
            Shape::Isosurface(s) => return s.spans(ray, leaf, out),
            Shape::Triangle(_)
            | Shape::Polygon(_)
            | Shape::Disc(_)
            | Shape::InfiniteCone(_)
            | Shape::HeightField(_) => {
                out.begin(ray);
                return false;
            }
        }
        true
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        match self {
            Shape::Sphere(s) => s.surface(ray, hit),
            Shape::Plane(s) => s.surface(ray, hit),
            Shape::Triangle(s) => s.surface(ray, hit),
            Shape::Polygon(s) => s.surface(ray, hit),
            Shape::Cone(s) => s.surface(ray, hit),
            Shape::Cuboid(s) => s.surface(ray, hit),
            Shape::Disc(s) => s.surface(ray, hit),
            Shape::Torus(s) => s.surface(ray, hit),
            Shape::Quadric(s) => s.surface(ray, hit),
            Shape::InfiniteCylinder(s) => s.surface(ray, hit),
            Shape::InfiniteCone(s) => s.surface(ray, hit),
            Shape::HeightField(s) => s.surface(ray, hit),
            Shape::Isosurface(s) => s.surface(ray, hit),
            Shape::Transformed(s) => s.surface(ray, hit),
            Shape::Clipped(s) => s.surface(ray, hit),
            Shape::Group(s) => s.surface(ray, hit),
            Shape::Csg(s) => s.surface(ray, hit),
        }
    }

    /// [`Self::surface`] for shading: `uv` says whether anything will read the uv (a texture);
    /// without it spheres and cones skip their trigonometry and leave uv zero.
    #[inline(always)]
    pub fn surface_for_shading(&self, ray: &Ray, hit: &LocalHit, uv: bool) -> Surface {
        match self {
            Shape::Sphere(s) => s.surface_with(ray, hit, uv),
            Shape::Cone(s) => s.surface_with(ray, hit, uv),
            _ => self.surface(ray, hit),
        }
    }

    /// Bounds; not finite for unbounded shapes (kept out of the BVH).
    pub fn bounds(&self) -> Aabb {
        match self {
            Shape::Sphere(s) => s.bounds(),
            Shape::Plane(_) => {
                Aabb::new(Vec3::splat(f32::NEG_INFINITY), Vec3::splat(f32::INFINITY))
            }
            Shape::Triangle(s) => s.bounds(),
            Shape::Polygon(s) => s.bounds(),
            Shape::Cone(s) => s.bounds(),
            Shape::Cuboid(s) => s.bounds(),
            Shape::Disc(s) => s.bounds(),
            Shape::Torus(s) => s.bounds(),
            Shape::Quadric(s) => s.bounds(),
            Shape::InfiniteCylinder(s) => s.bounds(),
            Shape::InfiniteCone(s) => s.bounds(),
            Shape::HeightField(s) => s.bounds(),
            Shape::Isosurface(s) => s.bounds(),
            Shape::Transformed(s) => s.bounds(),
            Shape::Clipped(s) => s.bounds(),
            Shape::Group(s) => s.bounds(),
            Shape::Csg(s) => s.bounds(),
        }
    }

    /// Cost of one ray test against the shape relative to a triangle's, for the BVH build's
    /// surface area heuristic (a traversal step costs 1 too). Spheres and polygons were tuned on
    /// the SPD (docs/performance.md): spheres at 1/3 share leaves, polygons at 2 split further;
    /// cones did not matter. The rest are estimates from the work of one test (a root solve, a
    /// nested tree); higher costs keep leaves small, the builder's behaviour at cost 1.
    pub fn test_cost(&self) -> f32 {
        match self {
            Shape::Sphere(_) => 1.0 / 3.0,
            Shape::Triangle(_) | Shape::Plane(_) | Shape::Disc(_) | Shape::Cuboid(_) => 1.0,
            Shape::Polygon(_) | Shape::Cone(_) => 2.0,
            Shape::InfiniteCylinder(_) | Shape::InfiniteCone(_) | Shape::Quadric(_) => 2.0,
            Shape::Csg(_) | Shape::Group(_) => 4.0,
            Shape::Transformed(t) => 1.0 + t.shape.test_cost(),
            Shape::Clipped(c) => 1.0 + c.shape.test_cost(),
            Shape::Torus(_) | Shape::HeightField(_) => 8.0,
            Shape::Isosurface(_) => 16.0,
        }
    }

    /// How many boxes a BVH could bound the shape by, each a reference to the same shape, and
    /// the box area (half) that saves: more than one only for a cone that fills little of its
    /// one box ([`Cone::bvh_pieces`]).
    pub fn bvh_pieces(&self) -> (usize, f32) {
        match self {
            Shape::Cone(cone) => cone.bvh_pieces(),
            _ => (1, 0.0),
        }
    }

    /// The box of piece `piece` of `pieces` (from [`Shape::bvh_pieces`]); the shape's bounds
    /// when it is one piece.
    pub fn piece_bounds(&self, pieces: usize, piece: usize) -> Aabb {
        match self {
            Shape::Cone(cone) if pieces > 1 => cone.piece_bounds(pieces, piece),
            _ => self.bounds(),
        }
    }

    /// Finite bounds: the shape can go into a BVH.
    pub fn is_bounded(&self) -> bool {
        match self {
            Shape::Plane(_) => false,
            Shape::Sphere(_)
            | Shape::Triangle(_)
            | Shape::Polygon(_)
            | Shape::Cone(_)
            | Shape::Cuboid(_)
            | Shape::Disc(_)
            | Shape::Torus(_) => true,
            Shape::Quadric(_) | Shape::InfiniteCylinder(_) | Shape::InfiniteCone(_) => false,
            _ => self.bounds().is_finite(),
        }
    }

    /// The material of part `part` of a compound shape (a shape inside an instance), if the part
    /// has its own; None takes the material of the shape itself.
    ///
    /// Inlined for the shapes that have no parts (every shaded hit asks); a compound shape's
    /// answer is a call.
    #[inline(always)]
    pub fn part_material(&self, part: u32) -> Option<u32> {
        match self {
            Shape::Group(_) | Shape::Transformed(_) | Shape::Clipped(_) | Shape::Csg(_) => {
                self.compound_part_material(part)
            }
            _ => None,
        }
    }

    #[inline(never)]
    fn compound_part_material(&self, part: u32) -> Option<u32> {
        match self {
            Shape::Group(g) => g.materials.get(part as usize).copied().flatten(),
            Shape::Transformed(t) => t.shape.part_material(part),
            Shape::Clipped(c) => c.shape.part_material(part),
            Shape::Csg(c) => c.part_material(part),
            _ => None,
        }
    }

    /// The vertex colour at a hit (barycentrics `u`, `v` of part `part`) on a triangle that
    /// carries colours, directly or inside an instance; None elsewhere.
    pub fn vertex_color(&self, part: u32, u: f32, v: f32) -> Option<Vec3> {
        match self {
            Shape::Triangle(triangle) => triangle.color_at(u, v),
            Shape::Group(g) => match g.accel.shapes().get(part as usize)? {
                Shape::Triangle(triangle) => triangle.color_at(u, v),
                _ => None,
            },
            Shape::Transformed(t) => t.shape.vertex_color(part, u, v),
            _ => None,
        }
    }

    /// The interpolated vertex alpha at a hit on a triangle that carries alphas, directly or
    /// inside an instance; None elsewhere.
    pub fn vertex_alpha(&self, part: u32, u: f32, v: f32) -> Option<f32> {
        match self {
            Shape::Triangle(triangle) => triangle.alpha_at(u, v),
            Shape::Group(g) => match g.accel.shapes().get(part as usize)? {
                Shape::Triangle(triangle) => triangle.alpha_at(u, v),
                _ => None,
            },
            Shape::Transformed(t) => t.shape.vertex_alpha(part, u, v),
            _ => None,
        }
    }

    /// The normal-map tangent at a hit (xyz in world space, not normalised; w = ±1 the
    /// handedness against the front side, see [`VertexTangents`]) on a triangle that
    /// carries tangents, directly or inside an instance; None elsewhere.
    pub fn vertex_tangent(&self, part: u32, u: f32, v: f32) -> Option<Vec4> {
        match self {
            Shape::Triangle(triangle) => triangle.tangent_at(u, v),
            Shape::Group(g) => match g.accel.shapes().get(part as usize)? {
                Shape::Triangle(triangle) => triangle.tangent_at(u, v),
                _ => None,
            },
            Shape::Transformed(t) => {
                let inner = t.shape.vertex_tangent(part, u, v)?;
                // A surface vector maps by the matrix; a mirror flips the handedness (the front
                // normal maps by the inverse transpose and keeps its side).
                let mirrored = t.world_from_object.matrix3.determinant() < 0.0;
                let sign = if mirrored { -1.0 } else { 1.0 };
                let tangent = t.world_from_object.transform_vector3(inner.truncate());
                Some(tangent.extend(inner.w * sign))
            }
            _ => None,
        }
    }

    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Sphere(_) => "sphere",
            Shape::Plane(_) => "plane",
            Shape::Triangle(_) => "triangle",
            Shape::Polygon(_) => "polygon",
            Shape::Cone(_) => "cone",
            Shape::Cuboid(_) => "box",
            Shape::Disc(_) => "disc",
            Shape::Torus(_) => "torus",
            Shape::Quadric(_) => "quadric",
            Shape::InfiniteCylinder(_) => "infinite cylinder",
            Shape::InfiniteCone(_) => "infinite cone",
            Shape::HeightField(_) => "height field",
            Shape::Isosurface(_) => "isosurface",
            Shape::Transformed(s) => s.shape.kind(),
            Shape::Clipped(s) => s.shape.kind(),
            Shape::Group(_) => "instance",
            Shape::Csg(_) => "csg",
        }
    }
}

/// Groups (definitions shared by instances) already counted by [`Shape::heap_bytes`], by address.
pub(crate) type SeenGroups = std::collections::HashSet<*const Group>;

impl Shape {
    /// Bytes the shape holds on the heap beyond its slot in a shape array (boxed variants, mesh
    /// attributes, height-field grids, CSG trees, the shapes and BVH of a group), for the memory
    /// memory estimate (`limits::estimate_memory`). A group shared by several instances is counted once.
    pub(crate) fn heap_bytes(&self, seen: &mut SeenGroups) -> usize {
        use std::mem::size_of_val;
        match self {
            Shape::Sphere(_)
            | Shape::Plane(_)
            | Shape::Cone(_)
            | Shape::Cuboid(_)
            | Shape::Disc(_)
            | Shape::InfiniteCylinder(_)
            | Shape::InfiniteCone(_) => 0,
            Shape::Triangle(t) => t.attribute_bytes(),
            Shape::Polygon(p) => p.heap_bytes(),
            Shape::Torus(t) => size_of_val(&**t),
            Shape::Quadric(q) => size_of_val(&**q),
            Shape::HeightField(h) => h.heap_bytes(),
            // The compiled program: a few words per instruction.
            Shape::Isosurface(i) => size_of_val(&**i) + 16 * i.expression().instruction_count(),
            Shape::Transformed(t) => size_of_val(&**t) + t.shape.heap_bytes(seen),
            Shape::Clipped(c) => c.heap_bytes(seen),
            Shape::Group(g) => {
                if seen.insert(Arc::as_ptr(g)) {
                    g.heap_bytes(seen)
                } else {
                    0
                }
            }
            Shape::Csg(c) => c.heap_bytes(seen),
        }
    }
}

/// Both roots of a t^2 + b t + c = 0 in ascending order, computed without cancellation; None when
/// there are no real roots. Falls back to the linear case when a vanishes.
#[inline]
pub(crate) fn solve_quadratic(a: f32, b: f32, c: f32) -> Option<(f32, f32)> {
    if a.abs() < 1e-12 * (b.abs() + c.abs()).max(f32::MIN_POSITIVE) || a == 0.0 {
        if b == 0.0 {
            return None;
        }
        let t = -c / b;
        return Some((t, t));
    }
    let discriminant = b * b - 4.0 * a * c;
    if discriminant < 0.0 {
        return None;
    }
    let root = discriminant.sqrt();
    let q = -0.5 * (b + root.copysign(b));
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

#[cfg(test)]
pub(crate) mod testing {
    //! Helpers shared by the shape tests: seeded random rays aimed at a shape, and a
    //! marching-plus-bisection oracle.
    use crate::geometry::Ray;
    use crate::rng::Rng;
    use glam::Vec3;

    pub fn random_unit(rng: &mut Rng) -> Vec3 {
        rng.unit_vector()
    }

    /// `n` seeded shapes in a 20-unit cube for the trees' tests: spheres of radius 0.3 and flat,
    /// axis-aligned triangles (their boxes have zero thickness), alternately.
    pub fn spheres_and_flat_triangles(n: usize, seed: u64) -> Vec<super::Shape> {
        use super::{Shape, Sphere, Triangle};
        let mut rng = Rng::new(seed, 0);
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 20.0 - 10.0;
        (0..n)
            .filter_map(|i| {
                let c = v();
                if i % 2 == 0 {
                    Some(Shape::Sphere(Sphere::new(c, 0.3)))
                } else {
                    let d = v() * 0.05;
                    Triangle::new(
                        c,
                        c + Vec3::new(d.x, 0.0, 0.0),
                        c + Vec3::new(0.0, d.y.abs() + 0.1, 0.0),
                    )
                    .map(Shape::Triangle)
                }
            })
            .collect()
    }

    pub fn random_in_box(rng: &mut Rng, min: Vec3, max: Vec3) -> Vec3 {
        rng.in_box(min, max)
    }

    /// First change of inside/outside along the ray after t_min, by marching and bisection.
    pub fn first_crossing(
        inside: impl Fn(Vec3) -> bool,
        ray: &Ray,
        t_end: f32,
        step: f32,
    ) -> Option<f32> {
        let start = inside(ray.at(ray.t_min));
        let mut previous = ray.t_min;
        let mut t = ray.t_min + step;
        while t < t_end {
            if inside(ray.at(t)) != start {
                let (mut lo, mut hi) = (previous, t);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if inside(ray.at(mid)) == start {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
            previous = t;
            t += step;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_roots_are_ordered_and_accurate() {
        let (t0, t1) = solve_quadratic(1.0, -3.0, 2.0).unwrap();
        assert_eq!((t0, t1), (1.0, 2.0));
        // Catastrophic cancellation case for the textbook formula.
        let (t0, t1) = solve_quadratic(1.0, -1e4, 1.0).unwrap();
        assert!((t0 - 1e-4).abs() < 1e-9, "{t0}");
        assert!((t1 - 1e4).abs() < 1e-1, "{t1}");
        assert!(solve_quadratic(1.0, 0.0, 1.0).is_none());
        // Linear fallback.
        assert_eq!(solve_quadratic(0.0, 2.0, -4.0), Some((2.0, 2.0)));
        assert!(solve_quadratic(0.0, 0.0, 1.0).is_none());
    }

    #[test]
    fn shading_surface_without_uv_is_the_surface_less_its_uv() {
        use crate::rng::Rng;
        use glam::Vec3;
        let shapes = [
            Shape::Sphere(Sphere::new(Vec3::new(0.2, -0.1, 0.3), 0.9)),
            Shape::Cone(
                Cone::capped(
                    Vec3::new(0.0, -0.5, 0.1),
                    0.6,
                    Vec3::new(0.3, 0.7, -0.2),
                    0.25,
                )
                .unwrap(),
            ),
            Shape::Cone(Cone::new(Vec3::ZERO, 0.4, Vec3::new(0.0, 0.0, 1.0), 0.4).unwrap()),
        ];
        let mut rng = Rng::new(17, 0);
        // Hits on the sphere, the capped cone's side, its caps, the open cone.
        let mut hits = [0; 4];
        for _ in 0..3000 {
            let origin = rng.unit_vector() * 3.0;
            let target = rng.in_box(Vec3::splat(-0.6), Vec3::splat(0.6));
            let ray = Ray::new(origin, (target - origin).normalize());
            for (k, shape) in shapes.iter().enumerate() {
                let Some(hit) = shape.intersect(&ray) else {
                    continue;
                };
                let cap = k == 1 && hit.u > 0.5;
                hits[if k == 2 { 3 } else { k + cap as usize }] += 1;
                let full = shape.surface(&ray, &hit);
                assert_eq!(shape.surface_for_shading(&ray, &hit, true), full);
                let bare = shape.surface_for_shading(&ray, &hit, false);
                assert_eq!(bare.uv, glam::Vec2::ZERO);
                assert_eq!(
                    Surface {
                        uv: full.uv,
                        ..bare
                    },
                    full
                );
            }
        }
        assert!(hits.iter().all(|&n| n > 100), "{hits:?}");
    }
}

#[cfg(test)]
mod size_tests {
    #[test]
    fn shape_stays_small() {
        // Large variants are boxed so the enum stays compact in the contiguous array.
        assert!(
            std::mem::size_of::<super::Shape>() <= 56,
            "{}",
            std::mem::size_of::<super::Shape>()
        );
        assert_eq!(std::mem::size_of::<crate::accel::Hit>(), 20);
    }
}
