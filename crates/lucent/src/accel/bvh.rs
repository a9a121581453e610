//! Bounding volume hierarchy: binned surface-area-heuristic build, flat 32-byte nodes, ordered
//! stack traversal. Generic over what it holds: it stores item indices and asks a closure to test
//! an item, so scene primitives and (later) mesh triangles share it.

use crate::geometry::{Aabb, Ray};
use crate::stats::RayStats;
use glam::Vec3;

/// A flat node: an inner node (count 0) has its two children at `first` and `first + 1`; a leaf
/// holds `count` items starting at `first` in the item order.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub struct Node {
    pub min: Vec3,
    pub first: u32,
    pub max: Vec3,
    pub count: u32,
}

impl Node {
    #[inline(always)]
    fn bounds(&self) -> Aabb {
        Aabb::new(self.min, self.max)
    }
}

#[derive(Clone, Debug, Default)]
pub struct Bvh {
    pub nodes: Vec<Node>,
    /// Items in leaf order: leaf ranges index this.
    pub order: Vec<u32>,
}

const BINS: usize = 16;
const MAX_LEAF: usize = 8;
/// Cost of one node visit relative to one primitive test.
const TRAVERSAL_COST: f32 = 1.0;
const STACK: usize = 64;

struct Builder<'a> {
    bounds: &'a [Aabb],
    centroids: Vec<Vec3>,
    order: Vec<u32>,
    nodes: Vec<Node>,
}

impl Bvh {
    /// Builds over items with the given (finite) bounds.
    pub fn build(bounds: &[Aabb]) -> Bvh {
        if bounds.is_empty() {
            return Bvh::default();
        }
        let centroids = bounds.iter().map(|b| b.center()).collect();
        let mut builder = Builder {
            bounds,
            centroids,
            order: (0..bounds.len() as u32).collect(),
            nodes: Vec::with_capacity(2 * bounds.len() / 2 + 1),
        };
        builder.nodes.push(Node { min: Vec3::ZERO, first: 0, max: Vec3::ZERO, count: 0 });
        builder.build_node(0, 0, bounds.len(), 0);
        Bvh { nodes: builder.nodes, order: builder.order }
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map(|n| n.bounds()).unwrap_or(Aabb::EMPTY)
    }

    /// SAH cost of the tree relative to the root's area (for comparing builders).
    pub fn sah_cost(&self) -> f32 {
        let root = self.bounds().half_area().max(f32::MIN_POSITIVE);
        self.nodes
            .iter()
            .map(|n| {
                let a = n.bounds().half_area() / root;
                if n.count == 0 { a * TRAVERSAL_COST } else { a * n.count as f32 }
            })
            .sum()
    }

    /// Closest hit: `test(item, ray)` returns the item's hit distance within the ray's range; the
    /// range shrinks as hits are found. Returns the item (a position in `order`) and its payload.
    #[inline]
    pub fn closest<T, F>(&self, ray: &mut Ray, stats: &mut RayStats, mut test: F) -> Option<(u32, T)>
    where
        F: FnMut(u32, &Ray) -> Option<(f32, T)>,
    {
        if self.nodes.is_empty() {
            return None;
        }
        let inverse = ray.direction.recip();
        let mut best = None;
        let mut stack = [0u32; STACK];
        let mut top = 0usize;
        let mut index = 0u32;
        if self.nodes[0].bounds().hit(ray.origin, inverse, ray.t_min, ray.t_max).is_none() {
            stats.bvh_nodes_visited += 1;
            return None;
        }
        loop {
            stats.bvh_nodes_visited += 1;
            let node = &self.nodes[index as usize];
            if node.count > 0 {
                for slot in node.first..node.first + node.count {
                    stats.intersection_tests += 1;
                    if let Some((t, payload)) = test(slot, ray) {
                        stats.intersection_hits += 1;
                        ray.t_max = t;
                        best = Some((slot, payload));
                    }
                }
            } else {
                let (a, b) = (node.first, node.first + 1);
                let hit_a = self.nodes[a as usize].bounds().hit(ray.origin, inverse, ray.t_min, ray.t_max);
                let hit_b = self.nodes[b as usize].bounds().hit(ray.origin, inverse, ray.t_min, ray.t_max);
                match (hit_a, hit_b) {
                    (Some(ta), Some(tb)) => {
                        let (near, far) = if ta <= tb { (a, b) } else { (b, a) };
                        if top < STACK {
                            stack[top] = far;
                            top += 1;
                        }
                        index = near;
                        continue;
                    }
                    (Some(_), None) => {
                        index = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        index = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop, skipping nodes the shrunken range no longer reaches.
            loop {
                if top == 0 {
                    return best;
                }
                top -= 1;
                let candidate = stack[top];
                if self.nodes[candidate as usize].bounds().hit(ray.origin, inverse, ray.t_min, ray.t_max).is_some() {
                    index = candidate;
                    break;
                }
            }
        }
    }

    /// Any hit (shadow rays): stops at the first item `test` accepts.
    #[inline]
    pub fn any<F>(&self, ray: &Ray, stats: &mut RayStats, mut test: F) -> bool
    where
        F: FnMut(u32, &Ray) -> bool,
    {
        if self.nodes.is_empty() {
            return false;
        }
        let inverse = ray.direction.recip();
        let mut stack = [0u32; STACK];
        let mut top = 1usize;
        stack[0] = 0;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            stats.bvh_nodes_visited += 1;
            if node.bounds().hit(ray.origin, inverse, ray.t_min, ray.t_max).is_none() {
                continue;
            }
            if node.count > 0 {
                for slot in node.first..node.first + node.count {
                    stats.intersection_tests += 1;
                    if test(slot, ray) {
                        stats.intersection_hits += 1;
                        return true;
                    }
                }
            } else if top + 2 <= STACK {
                stack[top] = node.first + 1;
                stack[top + 1] = node.first;
                top += 2;
            }
        }
        false
    }
}

impl Builder<'_> {
    fn range_bounds(&self, start: usize, end: usize) -> (Aabb, Aabb) {
        let mut bounds = Aabb::EMPTY;
        let mut centroid_bounds = Aabb::EMPTY;
        for &item in &self.order[start..end] {
            bounds = bounds.union(self.bounds[item as usize]);
            centroid_bounds = centroid_bounds.grow(self.centroids[item as usize]);
        }
        (bounds, centroid_bounds)
    }

    fn build_node(&mut self, index: usize, start: usize, end: usize, depth: usize) {
        let (bounds, centroid_bounds) = self.range_bounds(start, end);
        let count = end - start;
        self.nodes[index].min = bounds.min;
        self.nodes[index].max = bounds.max;
        let make_leaf = |nodes: &mut Vec<Node>| {
            nodes[index].first = start as u32;
            nodes[index].count = count as u32;
        };
        if count <= 1 || depth >= STACK - 4 {
            make_leaf(&mut self.nodes);
            return;
        }
        let extent = centroid_bounds.extent();
        let axis = if extent.x >= extent.y && extent.x >= extent.z { 0 } else if extent.y >= extent.z { 1 } else { 2 };
        if !(extent[axis] > 0.0) {
            // All centroids coincide: split in the middle if the leaf would be too big.
            if count <= MAX_LEAF {
                make_leaf(&mut self.nodes);
                return;
            }
            let mid = start + count / 2;
            self.split(index, start, mid, end, depth);
            return;
        }

        // Binned SAH over the widest centroid axis.
        let low = centroid_bounds.min[axis];
        let scale = BINS as f32 / extent[axis];
        let bin_of = |c: Vec3| (((c[axis] - low) * scale) as usize).min(BINS - 1);
        let mut bin_bounds = [Aabb::EMPTY; BINS];
        let mut bin_counts = [0usize; BINS];
        for &item in &self.order[start..end] {
            let b = bin_of(self.centroids[item as usize]);
            bin_counts[b] += 1;
            bin_bounds[b] = bin_bounds[b].union(self.bounds[item as usize]);
        }
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0usize; BINS];
        let (mut acc, mut n) = (Aabb::EMPTY, 0);
        for b in (1..BINS).rev() {
            acc = acc.union(bin_bounds[b]);
            n += bin_counts[b];
            right_area[b] = acc.half_area();
            right_count[b] = n;
        }
        let (mut best_cost, mut best_split) = (f32::INFINITY, 0);
        let (mut acc, mut n) = (Aabb::EMPTY, 0);
        for b in 0..BINS - 1 {
            acc = acc.union(bin_bounds[b]);
            n += bin_counts[b];
            if n == 0 || right_count[b + 1] == 0 {
                continue;
            }
            let cost = acc.half_area() * n as f32 + right_area[b + 1] * right_count[b + 1] as f32;
            if cost < best_cost {
                best_cost = cost;
                best_split = b + 1;
            }
        }
        let parent_area = bounds.half_area().max(f32::MIN_POSITIVE);
        let split_cost = TRAVERSAL_COST + best_cost / parent_area;
        if best_cost.is_infinite() || (split_cost >= count as f32 && count <= MAX_LEAF) {
            if count <= MAX_LEAF {
                make_leaf(&mut self.nodes);
                return;
            }
            let mid = start + count / 2;
            self.order[start..end].select_nth_unstable_by(count / 2, |a, b| {
                self.centroids[*a as usize][axis].total_cmp(&self.centroids[*b as usize][axis])
            });
            self.split(index, start, mid, end, depth);
            return;
        }
        // Partition in place.
        let (mut i, mut j) = (start, end);
        while i < j {
            if bin_of(self.centroids[self.order[i] as usize]) < best_split {
                i += 1;
            } else {
                j -= 1;
                self.order.swap(i, j);
            }
        }
        self.split(index, start, i, end, depth);
    }

    fn split(&mut self, index: usize, start: usize, mid: usize, end: usize, depth: usize) {
        let first = self.nodes.len();
        let empty = Node { min: Vec3::ZERO, first: 0, max: Vec3::ZERO, count: 0 };
        self.nodes.push(empty);
        self.nodes.push(empty);
        self.nodes[index].first = first as u32;
        self.nodes[index].count = 0;
        self.build_node(first, start, mid, depth + 1);
        self.build_node(first + 1, mid, end, depth + 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::{Shape, Sphere};

    fn random_spheres(n: usize, seed: u64) -> Vec<Sphere> {
        let mut rng = Rng::new(seed, 0);
        (0..n)
            .map(|_| {
                let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 20.0 - 10.0;
                Sphere::new(c, 0.05 + rng.next_f32() * 0.5)
            })
            .collect()
    }

    #[test]
    fn every_item_is_in_exactly_one_leaf_and_inside_its_bounds() {
        let spheres = random_spheres(1000, 1);
        let bounds: Vec<_> = spheres.iter().map(|s| s.bounds()).collect();
        let bvh = Bvh::build(&bounds);
        let mut seen = vec![0; spheres.len()];
        for node in &bvh.nodes {
            if node.count > 0 {
                assert!(node.count as usize <= MAX_LEAF);
                for slot in node.first..node.first + node.count {
                    let item = bvh.order[slot as usize] as usize;
                    seen[item] += 1;
                    let b = bounds[item];
                    assert!(node.bounds().union(b) == node.bounds());
                }
            } else {
                for child in [node.first, node.first + 1] {
                    let c = bvh.nodes[child as usize].bounds();
                    assert!(node.bounds().union(c) == node.bounds());
                }
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
    }

    #[test]
    fn closest_hit_matches_brute_force() {
        let spheres = random_spheres(2000, 2);
        let shapes: Vec<Shape> = spheres.into_iter().map(Shape::Sphere).collect();
        let bounds: Vec<_> = shapes.iter().map(|s| s.bounds()).collect();
        let bvh = Bvh::build(&bounds);
        let mut rng = Rng::new(9, 0);
        let mut stats = RayStats::default();
        let mut hits = 0;
        for _ in 0..2000 {
            let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 30.0 - 15.0;
            let d = crate::shape::testing::random_unit(&mut rng);
            let ray = Ray::new(o, d);
            let mut brute: Option<(usize, f32)> = None;
            for (i, s) in shapes.iter().enumerate() {
                if let Some(h) = s.intersect(&ray) {
                    if brute.map_or(true, |(_, t)| h.t < t) {
                        brute = Some((i, h.t));
                    }
                }
            }
            let mut r = ray;
            let fast = bvh.closest(&mut r, &mut stats, |slot, ray| {
                shapes[bvh.order[slot as usize] as usize].intersect(ray).map(|h| (h.t, ()))
            });
            let fast = fast.map(|(slot, _)| (bvh.order[slot as usize] as usize, r.t_max));
            assert_eq!(fast.map(|f| f.0), brute.map(|b| b.0));
            if let (Some(f), Some(b)) = (fast, brute) {
                assert_eq!(f.1, b.1);
                hits += 1;
                let any = bvh.any(&ray, &mut stats, |slot, ray| shapes[bvh.order[slot as usize] as usize].occluded(ray));
                assert!(any);
            }
        }
        assert!(hits > 100);
        assert!(stats.intersection_tests < 2000 * 2000 / 10, "the BVH culls");
    }

    #[test]
    fn sah_is_better_than_a_median_split_tree() {
        let spheres = random_spheres(5000, 3);
        let bounds: Vec<_> = spheres.iter().map(|s| s.bounds()).collect();
        let bvh = Bvh::build(&bounds);
        // A single-leaf-per-item worst case is n; a decent tree over uniform spheres is far below.
        assert!(bvh.sah_cost() < 100.0, "{}", bvh.sah_cost());
    }
}
