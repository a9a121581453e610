//! Constructive solid geometry: union, intersection and difference of closed solids, nested to any
//! depth. Scene syntax (objects as anywhere else, each with its own transform and material):
//! `union: [objects]`, `intersection: [objects]`, `difference: [objects]` (the first object minus
//! all the others).
//!
//! Method (Roth 1982): every leaf solid gives the intervals of the ray's line inside it
//! ([`Shape::spans`]); the tree combines them with the set operations on span lists
//! ([`Spans::union`], ...), and the hit is the first boundary of the result inside the ray's range.
//! Leaves are sphere, box, capped cone and cylinder, torus, quadric (F < 0, possibly unbounded),
//! plane (the half-space n . q < d), infinite cylinder, closed triangle meshes (a [`super::Group`]
//! of triangles), clipped solids (closed by their clip regions), transformed solids and CSG
//! nodes themselves. The tree is flattened: all leaves in one array (in the depth-first order in
//! which they appear in the input, which is also their `part` number and material slot), the
//! operations in another, n-ary (a union of five objects is one node).
//!
//! Normals: the leaf's own surface, oriented out of the result solid: against the ray at an entry
//! of the result, along it at an exit. This is the leaf's outward normal flipped for the leaves
//! that are subtracted an odd number of times ([`CsgLeaf::flip`]; in A − (B − C) B flips and C
//! does not), but decided by the role of the boundary in the evaluated spans rather than by the
//! leaf's normal convention: it works for meshes wound either way, and a ray the CSG sees
//! entering is always told it enters (refraction stays consistent at grazing hits).
//!
//! [`Csg::surface`] finds the boundary again by evaluating the spans once more (the kept hit
//! only): the same ray gives the same distances, so the boundary at the hit's t (within a
//! relative 1e-5, for a t that went through a transform and back) is the one. That recovers what
//! a [`LocalHit`] cannot carry: the boundary's role, the triangle of a mesh, the region of a
//! clip, the leaf of a nested CSG. The hit's `part` is the leaf index.
//!
//! Culling: a node whose bounds the ray misses within its range contributes no spans (a slab
//! test), so an intersection or difference stops early and a union skips the children the ray
//! misses. Leaves as cheap as their bounding box (sphere, box, cone, plane, quadric, infinite
//! cylinder) and the root (whose bounds the caller tested) are not culled. Bounds: union of the
//! children's for a union, their intersection for an intersection, the first child's for a
//! difference.
//!
//! Non-solid objects (triangles, polygons, discs, open cones, infinite cones, groups that are not
//! meshes) may appear only directly in a top-level union: they are then plain surfaces, the
//! nearest of their hits and the solid part's is kept (a triangle inside a sphere stays visible).
//! Anywhere else they are an error ([`CsgError::NotClosed`]).

use super::{Boundary, LocalHit, Shape, Spans, Surface};
use crate::geometry::{safe_inverse, Aabb, Ray};
use glam::Vec3;

/// How many operations may be nested (each level holds two span lists on the stack).
pub const MAX_DEPTH: usize = 32;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsgOperation {
    Union,
    Intersection,
    /// The first child minus all the others.
    Difference,
}

/// The input tree of [`Csg::new`].
#[derive(Clone, Debug)]
pub enum CsgNode {
    Leaf {
        shape: Shape,
        /// None takes the CSG object's material.
        material: Option<u32>,
    },
    Operation {
        operation: CsgOperation,
        children: Vec<CsgNode>,
    },
}

impl CsgNode {
    pub fn leaf(shape: Shape, material: Option<u32>) -> Self {
        CsgNode::Leaf { shape, material }
    }

    pub fn operation(operation: CsgOperation, children: Vec<CsgNode>) -> Self {
        CsgNode::Operation {
            operation,
            children,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CsgError {
    /// `leaf` counts the objects in depth-first order from 0.
    #[error(
        "object {leaf} of the CSG is not a closed solid (only a top-level union may hold \
         triangles, polygons, discs, open cones or infinite cones)"
    )]
    NotClosed { leaf: usize },
    #[error("a CSG operation needs at least one object")]
    Empty,
    #[error("CSG operations are nested more than {limit} deep")]
    TooDeep { limit: usize },
}

/// A leaf of the flattened tree.
#[derive(Clone, Debug)]
pub struct CsgLeaf {
    pub shape: Shape,
    pub material: Option<u32>,
    /// Subtracted an odd number of times: its outward normals point into the result.
    pub flip: bool,
    /// A closed solid; false only for the plain surfaces of a top-level union.
    pub solid: bool,
}

#[derive(Clone, Copy, Debug)]
enum NodeKind {
    Leaf(u32),
    /// Children are `Csg::children[first..first + count]`, node indices.
    Operation {
        operation: CsgOperation,
        first: u32,
        count: u32,
    },
}

#[derive(Clone, Copy, Debug)]
struct Node {
    kind: NodeKind,
    bounds: Aabb,
    /// Worth a slab test against `bounds` before evaluating: operations and leaves that cost more
    /// than the test (a sphere or a box is as cheap as its bounding box).
    cull: bool,
}

#[derive(Clone, Debug)]
pub struct Csg {
    leaves: Vec<CsgLeaf>,
    nodes: Vec<Node>,
    children: Vec<u32>,
    /// The node of the solid part; None when the top-level union holds only plain surfaces.
    root: Option<u32>,
    /// Leaves that are plain surfaces of the top-level union.
    surfaces: Vec<u32>,
    bounds: Aabb,
    /// Some node below the root is culled, so evaluation needs the ray's inverse direction.
    culls: bool,
}

/// Builds the flattened tree.
#[derive(Default)]
struct Builder {
    leaves: Vec<CsgLeaf>,
    nodes: Vec<Node>,
    children: Vec<u32>,
    surfaces: Vec<u32>,
    probe: Spans,
}

impl Builder {
    /// The node for `node`, None for a plain surface (allowed when `top_union`).
    fn build(
        &mut self,
        node: CsgNode,
        depth: usize,
        flip: bool,
        top_union: bool,
    ) -> Result<Option<u32>, CsgError> {
        match node {
            CsgNode::Leaf { shape, material } => {
                let leaf = self.leaves.len();
                // Whether a shape is a solid does not depend on the ray, so any ray tells.
                let solid = shape.spans(&Ray::new(Vec3::ZERO, Vec3::Z), 0, &mut self.probe);
                if !solid && !top_union {
                    return Err(CsgError::NotClosed { leaf });
                }
                let bounds = shape.bounds();
                self.leaves.push(CsgLeaf {
                    shape,
                    material,
                    flip,
                    solid,
                });
                if !solid {
                    self.surfaces.push(leaf as u32);
                    return Ok(None);
                }
                let cheap = matches!(
                    self.leaves[leaf].shape,
                    Shape::Sphere(_)
                        | Shape::Cuboid(_)
                        | Shape::Plane(_)
                        | Shape::Quadric(_)
                        | Shape::InfiniteCylinder(_)
                        | Shape::Cone(_)
                );
                self.nodes.push(Node {
                    kind: NodeKind::Leaf(leaf as u32),
                    bounds,
                    cull: !cheap,
                });
                Ok(Some(self.nodes.len() as u32 - 1))
            }
            CsgNode::Operation {
                operation,
                children,
            } => {
                if children.is_empty() {
                    return Err(CsgError::Empty);
                }
                if depth >= MAX_DEPTH {
                    return Err(CsgError::TooDeep { limit: MAX_DEPTH });
                }
                let top_union = depth == 0 && operation == CsgOperation::Union;
                let mut indices = Vec::with_capacity(children.len());
                for (k, child) in children.into_iter().enumerate() {
                    let subtracted = operation == CsgOperation::Difference && k > 0;
                    if let Some(index) =
                        self.build(child, depth + 1, flip ^ subtracted, top_union)?
                    {
                        indices.push(index);
                    }
                }
                if indices.is_empty() {
                    return Ok(None); // a top-level union of plain surfaces only
                }
                let child_bounds = indices.iter().map(|&i| self.nodes[i as usize].bounds);
                let bounds = match operation {
                    CsgOperation::Union => child_bounds.fold(Aabb::EMPTY, Aabb::union),
                    CsgOperation::Intersection => child_bounds
                        .reduce(Aabb::intersection)
                        .unwrap_or(Aabb::EMPTY),
                    CsgOperation::Difference => self.nodes[indices[0] as usize].bounds,
                };
                let first = self.children.len() as u32;
                self.children.extend_from_slice(&indices);
                self.nodes.push(Node {
                    kind: NodeKind::Operation {
                        operation,
                        first,
                        count: indices.len() as u32,
                    },
                    bounds,
                    cull: true,
                });
                Ok(Some(self.nodes.len() as u32 - 1))
            }
        }
    }
}

impl Csg {
    /// Flattens the tree. A leaf at the top is a union of one.
    pub fn new(tree: CsgNode) -> Result<Csg, CsgError> {
        let tree = match tree {
            leaf @ CsgNode::Leaf { .. } => CsgNode::operation(CsgOperation::Union, vec![leaf]),
            operation => operation,
        };
        let mut builder = Builder::default();
        let root = builder.build(tree, 0, false, false)?;
        let solid_bounds = root.map_or(Aabb::EMPTY, |r| builder.nodes[r as usize].bounds);
        // Nothing is left of an intersection of disjoint solids: no spans to evaluate.
        let root = root.filter(|_| !solid_bounds.is_empty());
        let culls = root.is_some_and(|r| {
            builder
                .nodes
                .iter()
                .enumerate()
                .any(|(k, n)| k != r as usize && n.cull)
        });
        let bounds = builder.surfaces.iter().fold(solid_bounds, |b, &leaf| {
            b.union(builder.leaves[leaf as usize].shape.bounds())
        });
        Ok(Csg {
            leaves: builder.leaves,
            nodes: builder.nodes,
            children: builder.children,
            root,
            surfaces: builder.surfaces,
            bounds,
            culls,
        })
    }

    /// The leaves in depth-first input order; a hit's `part` indexes them.
    pub fn leaves(&self) -> &[CsgLeaf] {
        &self.leaves
    }

    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The material of leaf `part`, if it has its own.
    pub fn part_material(&self, part: u32) -> Option<u32> {
        self.leaves
            .get(part as usize)
            .and_then(|leaf| leaf.material)
    }

    /// Is the whole CSG a solid (it holds no plain surfaces), usable as a leaf of another?
    pub fn is_solid(&self) -> bool {
        self.surfaces.is_empty()
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let mut spans = Spans::new();
        self.solid_spans(ray, &mut spans);
        let mut best = spans
            .first_boundary(ray.t_min, ray.t_max)
            .map(|(b, _)| LocalHit {
                t: b.t,
                u: b.u,
                v: b.v,
                part: b.leaf,
            });
        for &leaf in &self.surfaces {
            let mut range = *ray;
            if let Some(hit) = &best {
                range.t_max = hit.t;
            }
            if let Some(hit) = self.leaves[leaf as usize].shape.intersect(&range) {
                best = Some(LocalHit { part: leaf, ..hit });
            }
        }
        best
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        if self
            .surfaces
            .iter()
            .any(|&leaf| self.leaves[leaf as usize].shape.occluded(ray))
        {
            return true;
        }
        let mut spans = Spans::new();
        self.solid_spans(ray, &mut spans);
        spans.first_boundary(ray.t_min, ray.t_max).is_some()
    }

    /// The surface of the leaf `hit.part` at `hit.t`, normals out of the result solid.
    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let leaf_index = (hit.part as usize).min(self.leaves.len().saturating_sub(1));
        let Some(leaf) = self.leaves.get(leaf_index) else {
            // No leaves: Csg::new never builds that; any surface will do.
            return Surface {
                point: ray.at(hit.t),
                geometric_normal: -ray.direction,
                shading_normal: -ray.direction,
                uv: glam::Vec2::ZERO,
            };
        };
        if !leaf.solid {
            // A plain surface: its own hit data (a group's part) comes from intersecting it again
            // in a tight window around t.
            let window = 1e-5 * hit.t.abs();
            let again = Ray::with_range(ray.origin, ray.direction, hit.t - window, hit.t + window);
            let local = leaf
                .shape
                .intersect(&again)
                .unwrap_or(LocalHit { part: 0, ..*hit });
            return leaf.shape.surface(ray, &local);
        }
        let (boundary, exit) = match self.find_boundary(ray, hit) {
            Some(found) => found,
            // Not found again (a hand-made hit): the leaf's own normal, flipped if subtracted.
            None => {
                let mut surface = leaf.shape.surface(ray, &LocalHit { part: 0, ..*hit });
                if leaf.flip {
                    surface.geometric_normal = -surface.geometric_normal;
                    surface.shading_normal = -surface.shading_normal;
                }
                return surface;
            }
        };
        let leaf = &self.leaves[boundary.leaf as usize];
        let mut surface = leaf.shape.surface(ray, &boundary.local_hit());
        let along = surface.geometric_normal.dot(ray.direction);
        if (exit && along < 0.0) || (!exit && along > 0.0) {
            surface.geometric_normal = -surface.geometric_normal;
            surface.shading_normal = -surface.shading_normal;
        }
        surface
    }

    /// The CSG as a solid leaf of another (false when it holds plain surfaces): its spans, each
    /// boundary labelled `leaf` with this CSG's own leaf in `part`, for [`Csg::surface`].
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) -> bool {
        if !self.is_solid() {
            out.begin(ray);
            return false;
        }
        self.solid_spans(ray, out);
        out.relabel(leaf);
        true
    }

    /// The boundary of the evaluated spans at `hit.t` and whether it is an exit of the result.
    /// The same ray gives the same distances bit for bit, but a wrapper may hand back a t that
    /// went through a division and a multiplication (a transform's object space), so the nearest
    /// boundary within a relative 1e-5 is taken, one of leaf `hit.part` first (a group around
    /// the CSG passes part 0). The range is opened to +inf: evaluation with a larger range keeps
    /// every span that overlaps the smaller one, with the same distances.
    fn find_boundary(&self, ray: &Ray, hit: &LocalHit) -> Option<(Boundary, bool)> {
        let wide = Ray::with_range(ray.origin, ray.direction, ray.t_min, f32::INFINITY);
        let mut spans = Spans::new();
        self.solid_spans(&wide, &mut spans);
        let tolerance = 1e-5 * hit.t.abs();
        let mut best: Option<((bool, f32), (Boundary, bool))> = None;
        for span in spans.as_slice() {
            for (boundary, exit) in [(span.enter, false), (span.exit, true)] {
                let distance = (boundary.t - hit.t).abs();
                if !(distance <= tolerance) {
                    continue;
                }
                let key = (boundary.leaf != hit.part, distance);
                if best.is_none_or(|(best_key, _)| key < best_key) {
                    best = Some((key, (boundary, exit)));
                }
            }
        }
        best.map(|(_, found)| found)
    }

    /// The spans of the solid part along the ray's line. The root is not culled: whoever called
    /// tested the CSG's bounds already (the BVH, or the node of an outer CSG).
    #[inline]
    fn solid_spans(&self, ray: &Ray, out: &mut Spans) {
        match self.root {
            Some(root) => {
                // Three divisions saved for trees of cheap leaves, which are never culled.
                let inverse = if self.culls {
                    safe_inverse(ray.direction)
                } else {
                    Vec3::ZERO
                };
                self.evaluate(root, ray, inverse, out)
            }
            None => out.begin(ray),
        }
    }

    /// Spans of node `index` into `out`, depth first; children are culled by their bounds.
    fn evaluate(&self, index: u32, ray: &Ray, inverse: Vec3, out: &mut Spans) {
        let node = &self.nodes[index as usize];
        let (operation, first, count) = match node.kind {
            NodeKind::Leaf(leaf) => {
                self.leaves[leaf as usize].shape.spans(ray, leaf, out);
                return;
            }
            NodeKind::Operation {
                operation,
                first,
                count,
            } => (operation, first as usize, count as usize),
        };
        let children = &self.children[first..first + count];
        self.evaluate_culled(children[0], ray, inverse, out);
        if children.len() == 1 {
            return;
        }
        let mut child = Spans::new();
        let mut combined = Spans::new();
        for &next in &children[1..] {
            let exact = out.horizon() == f32::INFINITY;
            if operation != CsgOperation::Union && out.is_empty() && exact {
                return; // nothing left to intersect or subtract from
            }
            self.evaluate_culled(next, ray, inverse, &mut child);
            if child.is_empty() && child.horizon() == f32::INFINITY {
                match operation {
                    CsgOperation::Intersection => {
                        let horizon = out.horizon();
                        out.clear();
                        out.limit_horizon(horizon);
                        return;
                    }
                    CsgOperation::Union | CsgOperation::Difference => continue,
                }
            }
            match operation {
                CsgOperation::Union if out.is_empty() && exact => {
                    out.copy_from(&child);
                    continue;
                }
                CsgOperation::Union => Spans::union(out, &child, &mut combined),
                CsgOperation::Intersection => Spans::intersection(out, &child, &mut combined),
                CsgOperation::Difference => Spans::difference(out, &child, &mut combined),
            }
            out.copy_from(&combined);
        }
    }

    /// [`Csg::evaluate`] unless the ray misses the node's bounds within its range (a node whose
    /// bounds are empty, such as an intersection of disjoint solids, is never reached).
    #[inline]
    fn evaluate_culled(&self, index: u32, ray: &Ray, inverse: Vec3, out: &mut Spans) {
        let node = &self.nodes[index as usize];
        let missed = node.cull
            && (node.bounds.is_empty()
                || node
                    .bounds
                    .hit(ray.origin, inverse, ray.t_min, ray.t_max)
                    .is_none());
        if missed {
            out.begin(ray);
            return;
        }
        self.evaluate(index, ray, inverse, out);
    }
}

impl Csg {
    /// Bytes this CSG tree holds on the heap, leaves' own heap included; shared groups are counted
    /// once through `seen`.
    pub(crate) fn heap_bytes(&self, seen: &mut super::SeenGroups) -> usize {
        use std::mem::size_of_val;
        size_of_val(self)
            + size_of_val(self.leaves.as_slice())
            + size_of_val(self.nodes.as_slice())
            + size_of_val(self.children.as_slice())
            + size_of_val(self.surfaces.as_slice())
            + self
                .leaves
                .iter()
                .map(|leaf| leaf.shape.heap_bytes(seen))
                .sum::<usize>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::{
        ClipRegion, Clipped, Cone, Cuboid, Disc, Group, InfiniteCylinder, Plane, Quadric, Sphere,
        Torus, Transformed, Triangle,
    };
    use glam::{Affine3A, Quat};
    use std::sync::Arc;
    use CsgOperation::{Difference, Intersection, Union};

    fn sphere(center: Vec3, radius: f32) -> CsgNode {
        CsgNode::leaf(Shape::Sphere(Sphere::new(center, radius)), None)
    }

    fn cuboid(min: Vec3, max: Vec3) -> CsgNode {
        CsgNode::leaf(Shape::Cuboid(Cuboid::new(min, max).unwrap()), None)
    }

    fn op(operation: CsgOperation, children: Vec<CsgNode>) -> CsgNode {
        CsgNode::operation(operation, children)
    }

    fn transformed(node: CsgNode, m: Affine3A) -> CsgNode {
        match node {
            CsgNode::Leaf { shape, material } => CsgNode::leaf(
                Shape::Transformed(Box::new(Transformed::new(shape, m).unwrap())),
                material,
            ),
            other => other,
        }
    }

    /// Strictly inside a leaf shape: each primitive's own `contains`, independent of spans.
    fn inside_shape(shape: &Shape, p: Vec3) -> bool {
        match shape {
            Shape::Sphere(s) => s.contains(p),
            Shape::Cuboid(s) => s.contains(p),
            Shape::Cone(s) => s.contains(p),
            Shape::Torus(s) => s.contains(p),
            Shape::Quadric(s) => s.contains(p),
            Shape::Plane(s) => s.contains(p),
            Shape::InfiniteCylinder(s) => s.contains(p),
            Shape::Transformed(s) => {
                inside_shape(&s.shape, s.object_from_world.transform_point3(p))
            }
            Shape::Clipped(c) => {
                inside_shape(&c.shape, p) && c.regions.iter().all(|r| r.contains(p))
            }
            Shape::Group(g) => {
                // Parity of the crossings of a ray in a direction no edge of the tests lies along.
                let direction = Vec3::new(0.5377, 0.6011, 0.5911).normalize();
                let ray = Ray::new(p, direction);
                let crossings = g
                    .accel
                    .shapes()
                    .iter()
                    .filter(|s| s.intersect(&ray).is_some())
                    .count();
                crossings % 2 == 1
            }
            Shape::Csg(c) => c.contains_for_tests(p),
            _ => false,
        }
    }

    /// The boolean formula of the input tree.
    fn inside_tree(node: &CsgNode, p: Vec3) -> bool {
        match node {
            CsgNode::Leaf { shape, .. } => inside_shape(shape, p),
            CsgNode::Operation {
                operation,
                children,
            } => match operation {
                Union => children.iter().any(|c| inside_tree(c, p)),
                Intersection => children.iter().all(|c| inside_tree(c, p)),
                Difference => {
                    inside_tree(&children[0], p) && !children[1..].iter().any(|c| inside_tree(c, p))
                }
            },
        }
    }

    impl Csg {
        /// The formula over the flattened tree (for a CSG used as a leaf of another).
        fn contains_for_tests(&self, p: Vec3) -> bool {
            fn node_contains(csg: &Csg, index: u32, p: Vec3) -> bool {
                match csg.nodes[index as usize].kind {
                    NodeKind::Leaf(leaf) => inside_shape(&csg.leaves[leaf as usize].shape, p),
                    NodeKind::Operation {
                        operation,
                        first,
                        count,
                    } => {
                        let children = &csg.children[first as usize..(first + count) as usize];
                        let mut inside = children.iter().map(|&c| node_contains(csg, c, p));
                        match operation {
                            Union => inside.any(|x| x),
                            Intersection => inside.all(|x| x),
                            Difference => inside.next().unwrap_or(false) && !inside.any(|x| x),
                        }
                    }
                }
            }
            self.root.is_some_and(|root| node_contains(self, root, p))
        }
    }

    fn build(tree: &CsgNode) -> Csg {
        Csg::new(tree.clone()).unwrap()
    }

    fn hit_t(csg: &Csg, origin: Vec3, direction: Vec3) -> Option<f32> {
        csg.intersect(&Ray::new(origin, direction)).map(|h| h.t)
    }

    /// The surface at the first hit, checked to be unit and out of the result at that point.
    fn surface_at(csg: &Csg, ray: &Ray) -> (LocalHit, Surface) {
        let hit = csg.intersect(ray).expect("a hit");
        let surface = csg.surface(ray, &hit);
        assert!((surface.geometric_normal.length() - 1.0).abs() < 1e-4);
        (hit, surface)
    }

    fn assert_near(actual: f32, expected: f32, tolerance: f32) {
        assert!(
            (actual - expected).abs() <= tolerance,
            "{actual} vs {expected}"
        );
    }

    fn assert_vec_near(actual: Vec3, expected: Vec3, tolerance: f32) {
        assert!(
            (actual - expected).length() <= tolerance,
            "{actual} vs {expected}"
        );
    }

    /// A lens: the points within 1 of both (0, 0, -0.5) and (0, 0, 0.5).
    fn lens() -> CsgNode {
        op(
            Intersection,
            vec![
                sphere(Vec3::new(0.0, 0.0, -0.5), 1.0),
                sphere(Vec3::new(0.0, 0.0, 0.5), 1.0),
            ],
        )
    }

    #[test]
    fn lens_faces_and_normals() {
        let csg = build(&lens());
        // Along the axis from z = -5: the lower sphere spans z in [-1.5, 0.5], the upper one
        // [-0.5, 1.5]; the lens is [-0.5, 0.5], entered through the upper sphere's near side.
        let ray = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        let (hit, s) = surface_at(&csg, &ray);
        assert_near(hit.t, 4.5, 1e-5);
        assert_eq!(hit.part, 1, "the upper sphere's surface");
        assert_vec_near(s.geometric_normal, -Vec3::Z, 1e-5);
        let beyond = Ray::with_range(ray.origin, ray.direction, 4.6, f32::INFINITY);
        let (hit, s) = surface_at(&csg, &beyond);
        assert_near(hit.t, 5.5, 1e-5);
        assert_eq!(hit.part, 0);
        assert_vec_near(s.geometric_normal, Vec3::Z, 1e-5);
        // Off axis at x = 0.5: each sphere spans z = -+0.5 +- sqrt(0.75); the lens |z| < 0.134.
        let half = 0.75f32.sqrt() - 0.5;
        let ray = Ray::new(Vec3::new(0.5, 0.0, -5.0), Vec3::Z);
        let (hit, s) = surface_at(&csg, &ray);
        assert_near(hit.t, 5.0 - half, 1e-5);
        // Normal from the upper sphere's centre: (0.5, 0, -half - 0.5) = (0.5, 0, -sqrt(0.75)).
        assert_vec_near(
            s.geometric_normal,
            Vec3::new(0.5, 0.0, -(0.75f32.sqrt())),
            1e-5,
        );
        // From inside the lens the first hit is its far face, normal along the ray (leaving).
        let (hit, s) = surface_at(&csg, &Ray::new(Vec3::ZERO, Vec3::Z));
        assert_near(hit.t, 0.5, 1e-5);
        assert!(s.geometric_normal.dot(Vec3::Z) > 0.99);
        // At x = 0.9 both spheres are hit (z = -+0.5 +- 0.436) but their chords do not overlap.
        assert_eq!(hit_t(&csg, Vec3::new(0.9, 0.0, -5.0), Vec3::Z), None);
        assert!(!csg.occluded(&Ray::new(Vec3::new(0.9, 0.0, -5.0), Vec3::Z)));
        assert!(csg.occluded(&Ray::new(Vec3::new(0.5, 0.0, -5.0), Vec3::Z)));
        // A range that ends before the lens.
        assert!(!csg.occluded(&Ray::with_range(
            Vec3::new(0.0, 0.0, -5.0),
            Vec3::Z,
            0.0,
            4.4
        )));
    }

    #[test]
    fn hollow_sphere_cut_by_a_box_shows_its_inner_wall() {
        // A shell 1 < r < 2 with the half x > 0 cut away.
        let tree = op(
            Difference,
            vec![
                op(
                    Difference,
                    vec![sphere(Vec3::ZERO, 2.0), sphere(Vec3::ZERO, 1.0)],
                ),
                cuboid(Vec3::new(0.0, -3.0, -3.0), Vec3::splat(3.0)),
            ],
        );
        let csg = build(&tree);
        assert!(!csg.leaves()[0].flip && csg.leaves()[1].flip && csg.leaves()[2].flip);
        // Along -x at y = z = 0: x > 0 is cut away, so the first wall is the inner sphere at
        // x = -1 (t = 6), seen from the cavity: its normal points toward the centre, +x.
        let ray = Ray::new(Vec3::new(5.0, 0.0, 0.0), -Vec3::X);
        let (hit, s) = surface_at(&csg, &ray);
        assert_near(hit.t, 6.0, 1e-5);
        assert_eq!(hit.part, 1);
        assert_vec_near(s.geometric_normal, Vec3::X, 1e-5);
        assert_vec_near(s.point, Vec3::new(-1.0, 0.0, 0.0), 1e-5);
        // At z = 1.5 the ray misses the cavity: the cut face x = 0 of the shell, normal +x.
        let ray = Ray::new(Vec3::new(5.0, 0.0, 1.5), -Vec3::X);
        let (hit, s) = surface_at(&csg, &ray);
        assert_near(hit.t, 5.0, 1e-5);
        assert_eq!(hit.part, 2, "the box's face");
        assert_vec_near(s.geometric_normal, Vec3::X, 1e-5);
        // Then the outer sphere at x = -sqrt(4 - 2.25), leaving: normal along -x mostly.
        let beyond = Ray::with_range(ray.origin, ray.direction, 5.1, f32::INFINITY);
        let (hit, s) = surface_at(&csg, &beyond);
        assert_near(hit.t, 5.0 + 1.75f32.sqrt(), 1e-5);
        assert!(s.geometric_normal.dot(-Vec3::X) > 0.0);
        assert_vec_near(
            s.geometric_normal,
            Vec3::new(-(1.75f32.sqrt()), 0.0, 1.5) / 2.0,
            1e-5,
        );
    }

    #[test]
    fn box_minus_sphere() {
        let tree = op(
            Difference,
            vec![
                cuboid(Vec3::splat(-1.0), Vec3::splat(1.0)),
                sphere(Vec3::ZERO, 1.2),
            ],
        );
        let csg = build(&tree);
        // Through the middle: the sphere removes all of the box there.
        assert_eq!(hit_t(&csg, Vec3::new(0.0, 0.0, -5.0), Vec3::Z), None);
        // Near a corner the sphere (1.44 < 0.81 + 0.81) is missed: the box face at t = 4.
        assert_eq!(hit_t(&csg, Vec3::new(0.9, 0.9, -5.0), Vec3::Z), Some(4.0));
        // At x = 0.8: box [-1, -0.894] and [0.894, 1] in z (sqrt(1.44 - 0.64) = 0.894).
        let cut = 0.8f32.sqrt();
        let origin = Vec3::new(0.8, 0.0, 0.0);
        let (hit, s) = surface_at(&csg, &Ray::new(origin, Vec3::Z));
        assert_near(hit.t, cut, 1e-5);
        assert_eq!(hit.part, 1);
        // Entering the result through the sphere: the sphere's normal reversed, toward the centre.
        let outward = Vec3::new(0.8, 0.0, cut) / 1.2;
        assert_vec_near(s.geometric_normal, -outward, 1e-5);
        let (hit, s) = surface_at(&csg, &Ray::with_range(origin, Vec3::Z, cut + 0.01, 9.0));
        assert_near(hit.t, 1.0, 1e-6);
        assert_eq!(s.geometric_normal, Vec3::Z);
    }

    #[test]
    fn union_of_overlapping_spheres_has_no_internal_surfaces() {
        let csg = build(&op(
            Union,
            vec![
                sphere(Vec3::new(-0.5, 0.0, 0.0), 1.0),
                sphere(Vec3::new(0.5, 0.0, 0.0), 1.0),
            ],
        ));
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X);
        assert_eq!(csg.intersect(&ray).map(|h| h.t), Some(3.5));
        // The walls at x = -0.5 +- 1 and 0.5 +- 1 inside the other sphere are not hits.
        let after = Ray::with_range(ray.origin, ray.direction, 3.6, f32::INFINITY);
        let hit = csg.intersect(&after).unwrap();
        assert_eq!((hit.t, hit.part), (6.5, 1));
        assert_eq!(
            csg.intersect(&Ray::with_range(
                ray.origin,
                ray.direction,
                6.6,
                f32::INFINITY
            )),
            None
        );
    }

    #[test]
    fn quadric_and_planes_bound_a_solid_with_unbounded_spans() {
        // x^2 + y^2 - z^2 < 0 is the double cone around z; the planes keep |z| < 1.
        let cone = Quadric::new([1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
        let top = Plane::new(Vec3::Z, Vec3::Z).unwrap(); // z < 1
        let bottom = Plane::new(-Vec3::Z, -Vec3::Z).unwrap(); // -z < 1
        let tree = op(
            Intersection,
            vec![
                CsgNode::leaf(Shape::Quadric(Box::new(cone)), None),
                CsgNode::leaf(Shape::Plane(top), None),
                CsgNode::leaf(Shape::Plane(bottom), None),
            ],
        );
        let csg = build(&tree);
        assert!(
            !csg.bounds().is_finite(),
            "planes and quadrics are unbounded"
        );
        // At x = 0.1 along z the cone's spans are the half-lines |z| > 0.1: the solid is
        // z in [-1, -0.1] and [0.1, 1], so four hits from z = -5: t = 4, 4.9, 5.1, 6.
        let origin = Vec3::new(0.1, 0.0, -5.0);
        let mut t_min = 0.0;
        let mut found = vec![];
        while let Some(hit) = csg.intersect(&Ray::with_range(origin, Vec3::Z, t_min, 100.0)) {
            let s = csg.surface(&Ray::with_range(origin, Vec3::Z, t_min, 100.0), &hit);
            found.push((hit.t, s.geometric_normal.z));
            t_min = hit.t + 1e-3;
        }
        let expected = [(4.0, -1.0), (4.9, 1.0), (5.1, -1.0), (6.0, 1.0)];
        assert_eq!(found.len(), 4, "{found:?}");
        for ((t, nz), (et, enz)) in found.iter().zip(expected) {
            assert_near(*t, et, 1e-5);
            // The cone's normals point out of the nappes: their z sign is what matters here.
            assert_eq!(nz.signum(), enz, "{found:?}");
        }
        // Parallel to the planes at z = 0.5: the cone |x| < 0.5 intersected with everything.
        assert_near(
            hit_t(&csg, Vec3::new(-5.0, 0.0, 0.5), Vec3::X).unwrap(),
            4.5,
            1e-5,
        );
        // Parallel to the planes but outside the slab: miss.
        assert_eq!(hit_t(&csg, Vec3::new(-5.0, 0.0, 1.5), Vec3::X), None);
    }

    /// The cube [-1, 1]^3 as 12 triangles, wound outward (or inward).
    fn cube_mesh(outward: bool) -> Shape {
        let mut triangles = vec![];
        for axis in 0..3 {
            for side in [-1.0f32, 1.0] {
                let corner = |s: f32, t: f32| {
                    let mut p = Vec3::ZERO;
                    p[axis] = side;
                    p[(axis + 1) % 3] = s;
                    p[(axis + 2) % 3] = t;
                    p
                };
                // e_(axis+1) x e_(axis+2) = e_axis: counter-clockwise faces +axis.
                let mut quad = [
                    corner(-1.0, -1.0),
                    corner(1.0, -1.0),
                    corner(1.0, 1.0),
                    corner(-1.0, 1.0),
                ];
                if (side > 0.0) != outward {
                    quad.reverse();
                }
                for [a, b, c] in [[0, 1, 2], [0, 2, 3]] {
                    let t = Triangle::new(quad[a], quad[b], quad[c]).unwrap();
                    triangles.push(Shape::Triangle(t));
                }
            }
        }
        let count = triangles.len();
        Shape::Group(Arc::new(Group::new(triangles, vec![None; count])))
    }

    /// All hits along a ray, walking t_min past each one.
    fn all_hits(csg: &Csg, origin: Vec3, direction: Vec3) -> Vec<(f32, Vec3)> {
        let mut t_min = 0.0;
        let mut hits = vec![];
        while let Some(hit) = csg.intersect(&Ray::with_range(origin, direction, t_min, 100.0)) {
            let ray = Ray::with_range(origin, direction, t_min, 100.0);
            hits.push((hit.t, csg.surface(&ray, &hit).geometric_normal));
            t_min = hit.t + 1e-3;
            assert!(hits.len() < 20);
        }
        hits
    }

    #[test]
    fn closed_mesh_minus_sphere_matches_the_box() {
        let hole = || sphere(Vec3::ZERO, 1.2);
        let reference = build(&op(
            Difference,
            vec![cuboid(Vec3::splat(-1.0), Vec3::splat(1.0)), hole()],
        ));
        let mut rng = Rng::new(11, 2);
        for outward in [true, false] {
            let mesh = build(&op(
                Difference,
                vec![CsgNode::leaf(cube_mesh(outward), None), hole()],
            ));
            // Through the diagonal edge x = y of the face z = -1, shared by two triangles, and
            // along a face's edge line: the duplicate crossing must count once.
            let mut origins = vec![Vec3::new(0.5, 0.5, -5.0), Vec3::new(-0.3, 0.3, -5.0)];
            for _ in 0..300 {
                origins.push(rng.in_box(Vec3::new(-1.2, -1.2, -5.0), Vec3::new(1.2, 1.2, -5.0)));
            }
            for origin in origins {
                let direction =
                    (Vec3::new(origin.x * 0.9, origin.y * 0.9, 0.0) - origin).normalize();
                let expected = all_hits(&reference, origin, direction);
                let actual = all_hits(&mesh, origin, direction);
                assert_eq!(
                    expected.len(),
                    actual.len(),
                    "{origin}: {expected:?} {actual:?}"
                );
                for ((te, ne), (ta, na)) in expected.iter().zip(&actual) {
                    assert_near(*ta, *te, 1e-4);
                    assert_vec_near(*na, *ne, 1e-4);
                }
            }
            let straight = all_hits(&mesh, Vec3::new(0.5, 0.5, -5.0), Vec3::Z);
            let cut = (1.44f32 - 0.5).sqrt();
            let expected = [4.0, 5.0 - cut, 5.0 + cut, 6.0];
            assert_eq!(straight.len(), 4, "{straight:?}");
            for ((t, _), e) in straight.iter().zip(expected) {
                assert_near(*t, e, 1e-5);
            }
        }
    }

    #[test]
    fn a_group_that_is_not_all_triangles_is_no_solid() {
        let group = Group::new(
            vec![Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0))],
            vec![None],
        );
        let tree = op(
            Difference,
            vec![
                cuboid(Vec3::splat(-1.0), Vec3::splat(1.0)),
                CsgNode::leaf(Shape::Group(Arc::new(group)), None),
            ],
        );
        assert_eq!(Csg::new(tree).unwrap_err(), CsgError::NotClosed { leaf: 1 });
    }

    #[test]
    fn not_closed_empty_and_too_deep() {
        let triangle = || {
            CsgNode::leaf(
                Shape::Triangle(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap()),
                None,
            )
        };
        let disc = CsgNode::leaf(
            Shape::Disc(Disc::new(Vec3::ZERO, Vec3::Z, 1.0, 0.0).unwrap()),
            None,
        );
        let open_cone = CsgNode::leaf(
            Shape::Cone(Cone::new(Vec3::ZERO, 1.0, Vec3::Z, 0.5).unwrap()),
            None,
        );
        let unit = || sphere(Vec3::ZERO, 1.0);
        assert_eq!(
            Csg::new(op(Difference, vec![unit(), triangle()])).unwrap_err(),
            CsgError::NotClosed { leaf: 1 }
        );
        assert_eq!(
            Csg::new(op(Intersection, vec![disc, unit()])).unwrap_err(),
            CsgError::NotClosed { leaf: 0 }
        );
        // Leaves count depth first across the whole tree.
        assert_eq!(
            Csg::new(op(
                Union,
                vec![unit(), op(Difference, vec![unit(), unit(), open_cone])]
            ))
            .unwrap_err(),
            CsgError::NotClosed { leaf: 3 }
        );
        assert_eq!(
            Csg::new(op(Union, vec![unit(), op(Intersection, vec![])])).unwrap_err(),
            CsgError::Empty
        );
        let mut deep = unit();
        for _ in 0..MAX_DEPTH + 1 {
            deep = op(Union, vec![deep]);
        }
        assert_eq!(
            Csg::new(deep).unwrap_err(),
            CsgError::TooDeep { limit: MAX_DEPTH }
        );
        let mut fits = unit();
        for _ in 0..MAX_DEPTH {
            fits = op(Intersection, vec![fits, unit()]);
        }
        let csg = Csg::new(fits).unwrap();
        assert_eq!(hit_t(&csg, Vec3::new(0.0, 0.0, -5.0), Vec3::Z), Some(4.0));
    }

    #[test]
    fn a_top_level_union_may_hold_plain_surfaces() {
        // A triangle inside a sphere stays visible: it is a surface, not a solid.
        let triangle = Triangle::new(
            Vec3::new(-0.5, -0.5, 0.0),
            Vec3::new(0.5, -0.5, 0.0),
            Vec3::new(0.0, 0.5, 0.0),
        )
        .unwrap();
        let csg = Csg::new(op(
            Union,
            vec![
                sphere(Vec3::ZERO, 1.0),
                CsgNode::leaf(Shape::Triangle(triangle), Some(7)),
            ],
        ))
        .unwrap();
        assert!(!csg.is_solid());
        let ray = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        assert_eq!(csg.intersect(&ray).map(|h| (h.t, h.part)), Some((4.0, 0)));
        let inside = Ray::with_range(ray.origin, ray.direction, 4.5, f32::INFINITY);
        let hit = csg.intersect(&inside).unwrap();
        assert_eq!((hit.t, hit.part), (5.0, 1));
        assert_eq!(csg.part_material(hit.part), Some(7));
        assert_eq!(csg.part_material(0), None);
        let s = csg.surface(&inside, &hit);
        assert_eq!(s.geometric_normal.abs(), Vec3::Z);
        assert!(csg.occluded(&Ray::with_range(ray.origin, ray.direction, 4.5, 5.5)));
        // Only a union of surfaces: fine too, and not a solid leaf for another CSG.
        let only = Csg::new(op(
            Union,
            vec![CsgNode::leaf(
                Shape::Triangle(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap()),
                None,
            )],
        ))
        .unwrap();
        assert_eq!(
            Csg::new(op(
                Difference,
                vec![
                    sphere(Vec3::ZERO, 1.0),
                    CsgNode::leaf(Shape::Csg(Box::new(only)), None)
                ]
            ))
            .unwrap_err(),
            CsgError::NotClosed { leaf: 1 }
        );
    }

    #[test]
    fn bounds_follow_the_operations() {
        let a = || sphere(Vec3::ZERO, 1.0);
        let b = || sphere(Vec3::new(1.5, 0.0, 0.0), 1.0);
        let intersection = build(&op(Intersection, vec![a(), b()]));
        assert_eq!(
            intersection.bounds(),
            Aabb::new(Vec3::new(0.5, -1.0, -1.0), Vec3::new(1.0, 1.0, 1.0))
        );
        let union = build(&op(Union, vec![a(), b()]));
        assert_eq!(
            union.bounds(),
            Aabb::new(Vec3::splat(-1.0), Vec3::new(2.5, 1.0, 1.0))
        );
        let difference = build(&op(Difference, vec![a(), b()]));
        assert_eq!(difference.bounds(), Aabb::new(Vec3::splat(-1.0), Vec3::ONE));
        // Disjoint children: an empty intersection, hit by nothing.
        let far = sphere(Vec3::new(5.0, 0.0, 0.0), 1.0);
        let empty = build(&op(Intersection, vec![a(), far]));
        assert!(empty.bounds().is_empty());
        assert_eq!(hit_t(&empty, Vec3::new(-5.0, 0.0, 0.0), Vec3::X), None);
    }

    #[test]
    fn clipped_solids_are_closed_by_their_regions() {
        // A unit sphere clipped to z <= 0: a hemisphere with a flat face at z = 0.
        let hemisphere = Clipped::new(
            Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0)),
            vec![ClipRegion::HalfSpace {
                normal: Vec3::Z,
                distance: 0.0,
            }],
        );
        let csg = build(&op(
            Union,
            vec![CsgNode::leaf(
                Shape::Clipped(Box::new(hemisphere.clone())),
                None,
            )],
        ));
        let ray = Ray::new(Vec3::new(0.2, 0.1, 5.0), -Vec3::Z);
        let (hit, s) = surface_at(&csg, &ray);
        assert_near(hit.t, 5.0, 1e-6);
        assert_eq!(s.geometric_normal, Vec3::Z, "the cut face's own normal");
        // The same solid moved by a transform, then clipped again by a box: both cut faces.
        let moved = Transformed::new(
            Shape::Clipped(Box::new(hemisphere)),
            Affine3A::from_translation(Vec3::new(0.0, 0.0, 1.0)),
        )
        .unwrap();
        let twice = Clipped::new(
            Shape::Transformed(Box::new(moved)),
            vec![ClipRegion::Box(Aabb::new(
                Vec3::splat(-0.5),
                Vec3::splat(2.0),
            ))],
        );
        let csg = build(&op(
            Union,
            vec![CsgNode::leaf(Shape::Clipped(Box::new(twice)), None)],
        ));
        // From above: the flat face of the hemisphere, now at z = 1.
        let (hit, s) = surface_at(&csg, &Ray::new(Vec3::new(0.2, 0.1, 5.0), -Vec3::Z));
        assert_near(hit.t, 4.0, 1e-6);
        assert_vec_near(s.geometric_normal, Vec3::Z, 1e-6);
        // From -x: the box's face x = -0.5.
        let (hit, s) = surface_at(&csg, &Ray::new(Vec3::new(-5.0, 0.0, 0.7), Vec3::X));
        assert_near(hit.t, 4.5, 1e-6);
        assert_eq!(s.geometric_normal, -Vec3::X);
        // From below: the box's face z = -0.5 cuts nothing (the hemisphere starts at z = 0).
        let (hit, s) = surface_at(&csg, &Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z));
        assert_near(hit.t, 5.0, 1e-5);
        assert_vec_near(s.geometric_normal, -Vec3::Z, 1e-5);
    }

    #[test]
    fn a_csg_leaf_behaves_like_its_flattened_tree() {
        let block = || cuboid(Vec3::splat(-1.0), Vec3::splat(1.0));
        let nested = build(&op(
            Difference,
            vec![
                block(),
                CsgNode::leaf(Shape::Csg(Box::new(build(&lens()))), Some(3)),
            ],
        ));
        let flat = build(&op(Difference, vec![block(), lens()]));
        let mut rng = Rng::new(3, 3);
        let mut hits = 0;
        for _ in 0..500 {
            let origin = rng.in_box(Vec3::splat(-4.0), Vec3::splat(4.0));
            let target = rng.in_box(Vec3::splat(-1.0), Vec3::splat(1.0));
            let ray = Ray::new(origin, (target - origin).normalize());
            let (a, b) = (nested.intersect(&ray), flat.intersect(&ray));
            assert_eq!(a.map(|h| h.t), b.map(|h| h.t));
            if let (Some(a), Some(b)) = (a, b) {
                hits += 1;
                let (sa, sb) = (nested.surface(&ray, &a), flat.surface(&ray, &b));
                assert_vec_near(sa.geometric_normal, sb.geometric_normal, 1e-6);
                if b.part > 0 {
                    assert_eq!(nested.part_material(a.part), Some(3));
                }
            }
        }
        assert!(hits > 200, "{hits}");
    }

    /// The first change of the inside function after t_min, by marching and bisection.
    fn oracle(inside: &dyn Fn(f32) -> bool, t_min: f32, t_max: f32, step: f32) -> Option<f32> {
        let start = inside(t_min + 1e-6);
        let mut previous = t_min;
        let mut t = t_min + step;
        while previous < t_max {
            let t_here = t.min(t_max);
            if inside(t_here) != start {
                let (mut lo, mut hi) = (previous, t_here);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if inside(mid) == start {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
            previous = t_here;
            t += step;
        }
        None
    }

    /// Random rays at the tree: the CSG's first hit against the oracle's first crossing of the
    /// tree's boolean formula, and the normal out of the result there.
    fn agrees_with_oracle(tree: &CsgNode, seed: u64, rays: usize, minimum_hits: usize) {
        let csg = build(tree);
        let mut rng = Rng::new(seed, 1);
        let (mut hits, mut refined) = (0, 0);
        let step = 4e-3;
        let tolerance = 2e-3;
        for _ in 0..rays {
            let origin = rng.in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
            let target = rng.in_box(Vec3::splat(-1.5), Vec3::splat(1.5));
            let ray = Ray::with_range(origin, (target - origin).normalize(), 0.0, 12.0);
            let inside = |t: f32| inside_tree(tree, ray.at(t));
            let hit = csg.intersect(&ray).map(|h| h.t);
            assert_eq!(hit.is_some(), csg.occluded(&ray));
            let mut expected = oracle(&inside, ray.t_min, ray.t_max, step);
            let matches = |e: Option<f32>| match (hit, e) {
                (Some(a), Some(b)) => (a - b).abs() < tolerance,
                (None, None) => true,
                _ => false,
            };
            if !matches(expected) {
                // A sliver thinner than the step: look again, finer.
                refined += 1;
                expected = oracle(&inside, ray.t_min, ray.t_max, step / 64.0);
            }
            assert!(
                matches(expected),
                "ray {ray:?}: csg {hit:?}, oracle {expected:?}"
            );
            if let Some(t) = hit {
                hits += 1;
                let local = csg.intersect(&ray).unwrap();
                let s = csg.surface(&ray, &local);
                assert!((s.geometric_normal.length() - 1.0).abs() < 1e-4);
                assert!(s.point.distance(ray.at(t)) < 1e-3);
                // Entering the result exactly when the normal faces the ray.
                let entering = s.geometric_normal.dot(ray.direction) < 0.0;
                let grazing = s.geometric_normal.dot(ray.direction).abs() < 1e-2;
                if !grazing {
                    let after = inside(t + 1e-4);
                    let before = inside(t - 1e-4);
                    if after != before {
                        assert_eq!(entering, after, "ray {ray:?} at {t}");
                    }
                }
            }
        }
        assert!(hits >= minimum_hits, "{hits} hits");
        assert!(
            refined * 50 <= rays,
            "{refined} rays needed the fine oracle"
        );
    }

    #[test]
    fn random_rays_lens_torus_and_box() {
        let torus = Torus::new(Vec3::ZERO, Vec3::new(0.0, 1.0, 1.0), 1.0, 0.3).unwrap();
        let tree = op(
            Difference,
            vec![
                op(
                    Union,
                    vec![lens(), CsgNode::leaf(Shape::Torus(Box::new(torus)), None)],
                ),
                cuboid(Vec3::new(0.2, -2.0, -2.0), Vec3::splat(2.0)),
            ],
        );
        agrees_with_oracle(&tree, 1, 1500, 300);
    }

    #[test]
    fn random_rays_nested_three_deep_with_transforms() {
        let stretch = Affine3A::from_scale_rotation_translation(
            Vec3::new(1.4, 0.8, 1.0),
            Quat::from_rotation_z(0.4),
            Vec3::new(0.1, 0.0, 0.0),
        );
        let ellipsoid = transformed(sphere(Vec3::ZERO, 1.0), stretch);
        let tilted = Affine3A::from_rotation_translation(
            Quat::from_rotation_x(0.7) * Quat::from_rotation_y(0.3),
            Vec3::new(0.0, 0.2, 0.0),
        );
        let cylinder = CsgNode::leaf(
            Shape::Cone(
                Cone::capped(
                    Vec3::new(0.0, 0.0, -2.0),
                    0.4,
                    Vec3::new(0.0, 0.0, 2.0),
                    0.4,
                )
                .unwrap(),
            ),
            None,
        );
        let frustum = CsgNode::leaf(
            Shape::Cone(
                Cone::capped(
                    Vec3::new(0.0, -1.5, 0.0),
                    0.6,
                    Vec3::new(0.0, -0.5, 0.0),
                    0.0,
                )
                .unwrap(),
            ),
            None,
        );
        let ring = Torus::new(Vec3::ZERO, Vec3::Z, 0.9, 0.25).unwrap();
        let ring = transformed(
            CsgNode::leaf(Shape::Torus(Box::new(ring)), None),
            Affine3A::from_scale_rotation_translation(
                Vec3::new(1.0, 1.0, 2.0),
                Quat::from_rotation_y(1.1),
                Vec3::new(0.0, 0.8, 0.0),
            ),
        );
        let tree = op(
            Union,
            vec![
                op(
                    Difference,
                    vec![
                        op(
                            Intersection,
                            vec![
                                ellipsoid,
                                cuboid(Vec3::new(-2.0, -0.7, -0.6), Vec3::splat(2.0)),
                            ],
                        ),
                        transformed(cylinder, tilted),
                        frustum,
                    ],
                ),
                ring,
            ],
        );
        let csg = build(&tree);
        // Flips: the cylinder and the frustum are subtracted once.
        let flips: Vec<bool> = csg.leaves().iter().map(|l| l.flip).collect();
        assert_eq!(flips, vec![false, false, true, true, false]);
        agrees_with_oracle(&tree, 2, 1500, 300);
    }

    #[test]
    fn random_rays_quadric_planes_and_infinite_cylinder() {
        // Hyperboloid of one sheet x^2 + y^2 - z^2 < 0.36 (unbounded in z), cut to |z| < 1.2 by
        // two half-spaces, minus a ball and an infinite cylinder along x.
        let hyperboloid =
            Quadric::new([1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.36]).unwrap();
        let tree = op(
            Difference,
            vec![
                op(
                    Intersection,
                    vec![
                        CsgNode::leaf(Shape::Quadric(Box::new(hyperboloid)), None),
                        CsgNode::leaf(
                            Shape::Plane(Plane::new(Vec3::new(0.0, 0.0, 1.2), Vec3::Z).unwrap()),
                            None,
                        ),
                        CsgNode::leaf(
                            Shape::Plane(Plane::new(Vec3::new(0.0, 0.0, -1.2), -Vec3::Z).unwrap()),
                            None,
                        ),
                    ],
                ),
                sphere(Vec3::new(0.0, 0.0, 0.9), 0.5),
                CsgNode::leaf(
                    Shape::InfiniteCylinder(
                        InfiniteCylinder::new(Vec3::ZERO, Vec3::X, 0.25).unwrap(),
                    ),
                    None,
                ),
            ],
        );
        agrees_with_oracle(&tree, 3, 1500, 300);
    }

    #[test]
    fn random_rays_mesh_and_clipped_solids() {
        let rounded_cube = Clipped::new(
            Shape::Sphere(Sphere::new(Vec3::ZERO, 1.35)),
            vec![ClipRegion::Box(Aabb::new(
                Vec3::splat(-1.0),
                Vec3::splat(1.0),
            ))],
        );
        let tree = op(
            Union,
            vec![
                op(
                    Difference,
                    vec![
                        CsgNode::leaf(cube_mesh(true), None),
                        sphere(Vec3::new(0.6, 0.6, 0.6), 0.8),
                    ],
                ),
                op(
                    Intersection,
                    vec![
                        transformed(
                            CsgNode::leaf(Shape::Clipped(Box::new(rounded_cube)), None),
                            Affine3A::from_scale_rotation_translation(
                                Vec3::splat(0.6),
                                Quat::from_rotation_z(0.5),
                                Vec3::new(-0.9, -0.9, 0.0),
                            ),
                        ),
                        CsgNode::leaf(
                            Shape::Plane(Plane::new(Vec3::ZERO, Vec3::new(0.3, 0.2, 1.0)).unwrap()),
                            None,
                        ),
                    ],
                ),
            ],
        );
        agrees_with_oracle(&tree, 4, 1500, 300);
    }

    /// Every solid leaf's full span list against its `contains` at points along random lines
    /// (not only the first hit): points farther than a hair from every boundary must be inside
    /// exactly when they are in a span.
    #[test]
    fn leaf_spans_agree_with_contains() {
        let quadric = |k: [f32; 10]| Shape::Quadric(Box::new(Quadric::new(k).unwrap()));
        let clipped = |shape: Shape, region: ClipRegion| {
            Shape::Clipped(Box::new(Clipped::new(shape, vec![region])))
        };
        let unit = || Shape::Sphere(Sphere::new(Vec3::new(0.1, -0.2, 0.3), 1.1));
        let shapes = vec![
            unit(),
            Shape::Sphere(Sphere::new(Vec3::ZERO, -0.9)),
            Shape::Cuboid(
                Cuboid::new(Vec3::new(-1.0, -0.5, -1.5), Vec3::new(1.0, 0.7, 0.2)).unwrap(),
            ),
            Shape::Cone(
                Cone::capped(
                    Vec3::new(0.0, 0.0, -1.0),
                    1.0,
                    Vec3::new(0.3, 0.2, 1.0),
                    0.3,
                )
                .unwrap(),
            ),
            Shape::Cone(
                Cone::capped(
                    Vec3::new(0.0, 0.0, -1.0),
                    0.0,
                    Vec3::new(0.0, 0.0, 1.0),
                    1.2,
                )
                .unwrap(),
            ),
            Shape::Torus(Box::new(
                Torus::new(Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0), 1.2, 0.4).unwrap(),
            )),
            Shape::Torus(Box::new(Torus::new(Vec3::ZERO, Vec3::Y, 0.5, 0.9).unwrap())),
            // Ellipsoid, hyperboloids of one and two sheets, double cone, paraboloid, slab-free
            // plane x + y < 0.3.
            quadric([1.0, 2.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]),
            quadric([1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.3]),
            quadric([-1.0, -1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.3]),
            quadric([1.0, 1.0, -1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            quadric([1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0]),
            quadric([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, -0.3]),
            Shape::Plane(Plane::new(Vec3::new(0.0, 0.0, 0.5), Vec3::new(0.2, -0.3, 1.0)).unwrap()),
            Shape::InfiniteCylinder(
                InfiniteCylinder::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), 0.7).unwrap(),
            ),
            cube_mesh(true),
            cube_mesh(false),
            clipped(
                unit(),
                ClipRegion::Box(Aabb::new(Vec3::splat(-0.5), Vec3::splat(2.0))),
            ),
            clipped(
                unit(),
                ClipRegion::Sphere {
                    center: Vec3::X,
                    radius: 0.8,
                },
            ),
            clipped(
                Shape::Torus(Box::new(Torus::new(Vec3::ZERO, Vec3::Z, 1.0, 0.5).unwrap())),
                ClipRegion::HalfSpace {
                    normal: Vec3::new(0.0, 0.6, 0.8),
                    distance: 0.1,
                },
            ),
            Shape::Transformed(Box::new(
                Transformed::new(
                    cube_mesh(true),
                    Affine3A::from_scale_rotation_translation(
                        Vec3::new(0.5, 1.0, 1.5),
                        Quat::from_rotation_x(0.8),
                        Vec3::new(0.2, 0.0, 0.0),
                    ),
                )
                .unwrap(),
            )),
        ];
        let mut rng = Rng::new(8, 8);
        let mut spans = Spans::new();
        for (index, shape) in shapes.iter().enumerate() {
            let mut inside_samples = 0;
            for _ in 0..400 {
                let origin = rng.in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
                let target = rng.in_box(Vec3::splat(-1.0), Vec3::splat(1.0));
                let ray = Ray::with_range(origin, (target - origin).normalize(), -20.0, 20.0);
                assert!(shape.spans(&ray, 9, &mut spans), "shape {index}");
                assert_eq!(spans.horizon(), f32::INFINITY);
                let list = spans.as_slice();
                for pair in list.windows(2) {
                    assert!(pair[0].exit.t < pair[1].enter.t, "shape {index}: {list:?}");
                }
                for k in 0..200 {
                    let t = -20.0 + 40.0 * (k as f32 + rng.next_f32()) / 200.0;
                    let near_boundary = list
                        .iter()
                        .any(|s| (s.enter.t - t).abs() < 1e-3 || (s.exit.t - t).abs() < 1e-3);
                    if near_boundary {
                        continue;
                    }
                    let expected = inside_shape(shape, ray.at(t));
                    inside_samples += expected as usize;
                    assert_eq!(
                        spans.contains(t),
                        expected,
                        "shape {index} at t = {t}: {list:?}"
                    );
                }
                for span in list {
                    assert_eq!((span.enter.leaf, span.exit.leaf), (9, 9));
                }
            }
            assert!(inside_samples > 200, "shape {index}: {inside_samples}");
        }
    }

    #[test]
    fn a_transformed_csg_finds_its_boundaries_again() {
        // An inward-wound mesh cube minus a ball, scaled by 1.7 and moved: the hit's t comes back
        // to the CSG multiplied by the object-space factor, not bit-identical.
        let csg = build(&op(
            Difference,
            vec![
                CsgNode::leaf(cube_mesh(false), None),
                sphere(Vec3::ZERO, 1.2),
            ],
        ));
        let shape = Shape::Transformed(Box::new(
            Transformed::new(
                Shape::Csg(Box::new(csg)),
                Affine3A::from_scale_rotation_translation(
                    Vec3::splat(1.7),
                    Quat::from_rotation_z(0.3),
                    Vec3::new(0.3, -0.1, 0.2),
                ),
            )
            .unwrap(),
        ));
        let mut rng = Rng::new(21, 0);
        let mut hits = 0;
        for _ in 0..500 {
            // From outside the bounds (half-size 1.7 sqrt(2) about the centre at most).
            let origin = rng.unit_vector() * 6.0;
            let target = rng.in_box(Vec3::splat(-1.5), Vec3::splat(1.5));
            let ray = Ray::new(origin, (target - origin).normalize());
            let Some(hit) = shape.intersect(&ray) else {
                continue;
            };
            hits += 1;
            let s = shape.surface(&ray, &hit);
            // From outside, the first hit enters the solid: the normal faces the ray (the inward
            // winding of the triangles would say otherwise).
            assert!(s.geometric_normal.dot(ray.direction) < 0.0, "{ray:?}");
            assert!(s.point.distance(ray.at(hit.t)) < 1e-4);
        }
        assert!(hits > 100, "{hits}");
    }

    #[test]
    fn long_rows_are_limited_only_inside_the_range() {
        // 20 unioned balls in a row along x, seen end-on: more spans than a list holds, but only
        // those overlapping the range are kept, so walking along the row finds every wall.
        let row: Vec<CsgNode> = (0..20)
            .map(|k| sphere(Vec3::new(3.0 * k as f32, 0.0, 0.0), 1.0))
            .collect();
        let csg = build(&op(Union, row.clone()));
        let origin = Vec3::new(-5.0, 0.0, 0.0);
        let mut t_min = 0.0;
        let mut count = 0;
        while let Some(hit) = csg.intersect(&Ray::with_range(origin, Vec3::X, t_min, 1e3)) {
            // Ball k spans x in [3k - 1, 3k + 1], t = x + 5.
            let k = count / 2;
            let expected = 3.0 * k as f32 + if count % 2 == 0 { 4.0 } else { 6.0 };
            assert_near(hit.t, expected, 1e-4);
            count += 1;
            t_min = hit.t + 1e-3;
        }
        assert_eq!(count, 40);
        // Where the first 17 balls are cut away the answer lies past the 16th span of the row:
        // the list cannot tell, and reports no hit rather than a wrong one.
        let cut = build(&op(
            Difference,
            vec![
                op(Union, row),
                cuboid(Vec3::new(-2.0, -2.0, -2.0), Vec3::new(49.5, 2.0, 2.0)),
            ],
        ));
        let hit = cut.intersect(&Ray::new(origin, Vec3::X));
        assert!(
            hit.is_none_or(|h| (h.t - (3.0 * 17.0 + 4.0)).abs() < 1e-4),
            "{hit:?}"
        );
    }

    #[test]
    fn shape_enum_dispatches_to_the_csg() {
        let shape = Shape::Csg(Box::new(build(&op(
            Union,
            vec![
                sphere(Vec3::ZERO, 1.0),
                CsgNode::leaf(Shape::Sphere(Sphere::new(Vec3::X, 1.0)), Some(5)),
            ],
        ))));
        assert_eq!(shape.kind(), "csg");
        assert!(shape.is_bounded());
        let ray = Ray::new(Vec3::new(5.0, 0.0, 0.0), -Vec3::X);
        let hit = shape.intersect(&ray).unwrap();
        assert_eq!((hit.t, hit.part), (3.0, 1));
        assert_eq!(shape.part_material(hit.part), Some(5));
        assert!(shape.occluded(&ray));
        assert_vec_near(shape.surface(&ray, &hit).geometric_normal, Vec3::X, 1e-6);
        // Under a transform the part still names the leaf.
        let moved = Shape::Transformed(Box::new(
            Transformed::new(shape, Affine3A::from_translation(Vec3::Y * 0.5)).unwrap(),
        ));
        let hit = moved.intersect(&ray).unwrap();
        assert_eq!(moved.part_material(hit.part), Some(5));
    }
}
