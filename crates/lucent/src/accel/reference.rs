//! Test support: the binary SAH tree, built by the same planner as the four-wide tree, and its
//! collapse to four-wide nodes ([`Bvh4::from_binary`]). The direct four-wide build
//! ([`Bvh4::build_with`]) is tested against it node for node; no render uses it.

use super::build::{plan, references, survey, Extent, PARALLEL_ITEMS, STACK, TRAVERSAL_COST};
use super::bvh4::{Bvh4, Node4};
use super::items::{Reference, Weights};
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

const BLANK: Node = Node {
    min: Vec3::ZERO,
    first: 0,
    max: Vec3::ZERO,
    count: 0,
};

impl Bvh {
    /// Builds over items with the given (finite) bounds.
    pub fn build(bounds: &[Aabb]) -> Bvh {
        Bvh::build_with(bounds.len(), |i| bounds[i])
    }

    /// Builds over `count` items whose bounds `bounds_of(i)` gives, without a bounds array.
    pub fn build_with(count: usize, bounds_of: impl Fn(usize) -> Aabb + Sync) -> Bvh {
        if count == 0 {
            return Bvh::default();
        }
        let (nodes, order) = build_references(count, |i| (bounds_of(i), 1.0), true);
        Bvh { nodes, order }
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn bounds(&self) -> Aabb {
        self.nodes
            .first()
            .map(|n| n.bounds())
            .unwrap_or(Aabb::EMPTY)
    }

    /// SAH cost of the tree relative to the root's area (for comparing builders).
    pub fn sah_cost(&self) -> f32 {
        let root = self.bounds().half_area().max(f32::MIN_POSITIVE);
        self.nodes
            .iter()
            .map(|n| {
                let a = n.bounds().half_area() / root;
                if n.count == 0 {
                    a * TRAVERSAL_COST
                } else {
                    a * n.count as f32
                }
            })
            .sum()
    }

    /// Closest hit: `test(item, ray)` returns the item's hit distance within the ray's range; the
    /// range shrinks as hits are found. Returns the item (a position in `order`) and its payload.
    #[inline]
    pub fn closest<T, F>(
        &self,
        ray: &mut Ray,
        stats: &mut RayStats,
        mut test: F,
    ) -> Option<(u32, T)>
    where
        F: FnMut(u32, &Ray) -> Option<(f32, T)>,
    {
        if self.nodes.is_empty() {
            return None;
        }
        let inverse = crate::geometry::safe_inverse(ray.direction);
        let mut best = None;
        let mut stack = [0u32; STACK];
        let mut top = 0usize;
        let mut index = 0u32;
        if self.nodes[0]
            .bounds()
            .hit(ray.origin, inverse, ray.t_min, ray.t_max)
            .is_none()
        {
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
                let hit_a = self.nodes[a as usize]
                    .bounds()
                    .hit(ray.origin, inverse, ray.t_min, ray.t_max);
                let hit_b = self.nodes[b as usize]
                    .bounds()
                    .hit(ray.origin, inverse, ray.t_min, ray.t_max);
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
                if self.nodes[candidate as usize]
                    .bounds()
                    .hit(ray.origin, inverse, ray.t_min, ray.t_max)
                    .is_some()
                {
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
        let inverse = crate::geometry::safe_inverse(ray.direction);
        let mut stack = [0u32; STACK];
        let mut top = 1usize;
        stack[0] = 0;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            stats.bvh_nodes_visited += 1;
            if node
                .bounds()
                .hit(ray.origin, inverse, ray.t_min, ray.t_max)
                .is_none()
            {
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

/// Builds the subtree over `refs` (whose first item sits at `offset` in the final order) with its
/// root in `slot`. Its descendants go to `region`, which starts at node index `start` and has room
/// for the most a subtree of n items can need below its root, 2n - 2 nodes: the two children of
/// the root first, then the left child's descendants (2 n_left - 2), then the right child's. The
/// two halves' regions are disjoint, so large halves are built in parallel into the one final
/// array, with no copying (slots a subtree does not need stay unused).
#[allow(clippy::too_many_arguments)]
fn fill(
    refs: &mut [Reference],
    extent: Extent,
    offset: usize,
    slot: &mut Node,
    region: &mut [Node],
    start: usize,
    depth: usize,
    weights: Weights<'_>,
    may_fork: bool,
) {
    let bounds = extent.bounds.aabb();
    slot.min = bounds.min;
    slot.max = bounds.max;
    let Some((mid, left_extent, right_extent)) = plan(refs, extent, depth, weights) else {
        slot.first = offset as u32;
        slot.count = refs.len() as u32;
        return;
    };
    slot.first = start as u32;
    slot.count = 0;
    let (pair, rest) = region.split_at_mut(2);
    let (left_slot, right_slot) = pair.split_at_mut(1);
    let left_room = 2 * mid - 2;
    let (left_region, right_region) = rest.split_at_mut(left_room);
    let parallel =
        may_fork && refs.len() >= PARALLEL_ITEMS && mid.min(refs.len() - mid) >= PARALLEL_ITEMS / 8;
    let (left, right) = refs.split_at_mut(mid);
    let (left_start, right_start) = (start + 2, start + 2 + left_room);
    let mut build_left = move || {
        fill(
            left,
            left_extent,
            offset,
            &mut left_slot[0],
            left_region,
            left_start,
            depth + 1,
            weights,
            may_fork,
        )
    };
    let mut build_right = move || {
        fill(
            right,
            right_extent,
            offset + mid,
            &mut right_slot[0],
            right_region,
            right_start,
            depth + 1,
            weights,
            may_fork,
        )
    };
    if parallel {
        rayon::join(build_left, build_right);
    } else {
        build_left();
        build_right();
    }
}

/// The tree's nodes and item order over `count` items with bounds and test cost `item_of(i)`.
fn build_references(
    count: usize,
    item_of: impl Fn(usize) -> (Aabb, f32) + Sync,
    parallel: bool,
) -> (Vec<Node>, Vec<u32>) {
    let (mut refs, costs) = references(count, item_of);
    let (extent, weights) = survey(&refs, &costs);
    let nodes = build_tree(&mut refs, extent, weights, parallel);
    (nodes, refs.iter().map(|r| weights.item(r)).collect())
}

/// Builds the whole tree into one array of 2n - 1 nodes, root at 0; `parallel` allows forking.
fn build_tree(
    refs: &mut [Reference],
    extent: Extent,
    weights: Weights<'_>,
    parallel: bool,
) -> Vec<Node> {
    let mut nodes = vec![BLANK; 2 * refs.len() - 1];
    let (root, region) = nodes.split_at_mut(1);
    fill(
        refs,
        extent,
        0,
        &mut root[0],
        region,
        1,
        0,
        weights,
        parallel,
    );
    nodes
}

impl Bvh4 {
    /// The binary tree collapsed four-wide: each node gathers up to four binary nodes, opening
    /// the inner one of largest area first.
    pub fn from_binary(mut binary: Bvh) -> Bvh4 {
        let order = std::mem::take(&mut binary.order);
        let binary = &binary;
        let mut out = Bvh4 {
            nodes: Vec::with_capacity(binary.nodes.len() / 2 + 1),
            order,
            root_leaf: None,
        };
        if binary.nodes.is_empty() {
            return out;
        }
        let root = &binary.nodes[0];
        if root.count > 0 {
            // Wrap a lone leaf in one node so traversal has a single shape.
            let mut node = Node4::BLANK;
            node.set_box(0, Aabb::new(root.min, root.max));
            node.set_leaf(0, root.first, root.count);
            out.nodes.push(node);
            out.root_leaf = Some((root.first, root.count));
            return out;
        }
        out.nodes.push(Node4::BLANK);
        collapse(binary, 0, 0, &mut out.nodes);
        out
    }
}

/// Fills `nodes[at]` from binary inner node `binary_index`, gathering up to four children by
/// repeatedly opening the inner child of largest surface area.
fn collapse(binary: &Bvh, binary_index: u32, at: usize, nodes: &mut Vec<Node4>) {
    let b = &binary.nodes[binary_index as usize];
    let mut children: Vec<u32> = vec![b.first, b.first + 1];
    while children.len() < 4 {
        let candidate = children
            .iter()
            .enumerate()
            .filter(|(_, &c)| binary.nodes[c as usize].count == 0)
            .max_by(|(_, &x), (_, &y)| {
                let area = |c: u32| {
                    Aabb::new(binary.nodes[c as usize].min, binary.nodes[c as usize].max)
                        .half_area()
                };
                area(x).total_cmp(&area(y))
            })
            .map(|(k, _)| k);
        let Some(k) = candidate else { break };
        let c = children.swap_remove(k);
        let n = &binary.nodes[c as usize];
        children.push(n.first);
        children.push(n.first + 1);
    }
    let mut node = Node4::BLANK;
    let mut inner = Vec::new();
    for (i, &c) in children.iter().enumerate() {
        let n = &binary.nodes[c as usize];
        node.set_box(i, Aabb::new(n.min, n.max));
        if n.count > 0 {
            node.set_leaf(i, n.first, n.count);
        } else {
            let index = nodes.len();
            nodes.push(Node4::BLANK);
            node.set_inner(i, index as u32);
            inner.push((c, index));
        }
    }
    nodes[at] = node;
    for (c, index) in inner {
        collapse(binary, c, index, nodes);
    }
}

/// Node for node, bit for bit.
pub(super) fn assert_same_tree(a: &Bvh4, b: &Bvh4) {
    assert_eq!(a.order, b.order);
    assert_eq!(a.root_leaf, b.root_leaf);
    assert_eq!(a.nodes.len(), b.nodes.len());
    let bits = |n: &Node4| {
        let boxes: Vec<u32> = n
            .min
            .iter()
            .chain(&n.max)
            .flatten()
            .map(|x| x.to_bits())
            .collect();
        (boxes, n.child, n.count, n.inner, n.leaves)
    };
    for (k, (x, y)) in a.nodes.iter().zip(&b.nodes).enumerate() {
        assert_eq!(bits(x), bits(y), "node {k}");
    }
}

#[cfg(test)]
mod tests {
    use super::super::build::MAX_LEAF;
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
        check_tree(&Bvh::build(&bounds), &bounds);
    }

    fn check_tree(bvh: &Bvh, bounds: &[Aabb]) {
        // Walk from the root: every node is reached at most once, every item is in exactly one
        // leaf, and every box contains what is below it. (Slots no subtree needed stay blank.)
        let mut seen = vec![0; bounds.len()];
        let mut reached = vec![0; bvh.nodes.len()];
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            reached[i] += 1;
            let node = &bvh.nodes[i];
            if node.count > 0 {
                assert!(node.count as usize <= MAX_LEAF);
                for slot in node.first..node.first + node.count {
                    let item = bvh.order[slot as usize] as usize;
                    seen[item] += 1;
                    assert!(node.bounds().union(bounds[item]) == node.bounds());
                }
            } else {
                for child in [node.first as usize, node.first as usize + 1] {
                    assert!(child > i, "children come after their parent");
                    let c = bvh.nodes[child].bounds();
                    assert!(node.bounds().union(c) == node.bounds());
                    stack.push(child);
                }
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
        assert!(reached.iter().all(|&n| n <= 1));
        assert!(bvh.nodes.len() < 2 * bounds.len());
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
                    if brute.is_none_or(|(_, t)| h.t < t) {
                        brute = Some((i, h.t));
                    }
                }
            }
            let mut r = ray;
            let fast = bvh.closest(&mut r, &mut stats, |slot, ray| {
                shapes[bvh.order[slot as usize] as usize]
                    .intersect(ray)
                    .map(|h| (h.t, ()))
            });
            let fast = fast.map(|(slot, _)| (bvh.order[slot as usize] as usize, r.t_max));
            assert_eq!(fast.map(|f| f.0), brute.map(|b| b.0));
            if let (Some(f), Some(b)) = (fast, brute) {
                assert_eq!(f.1, b.1);
                hits += 1;
                let any = bvh.any(&ray, &mut stats, |slot, ray| {
                    shapes[bvh.order[slot as usize] as usize].occluded(ray)
                });
                assert!(any);
            }
        }
        assert!(hits > 100);
        assert!(stats.intersection_tests < 2000 * 2000 / 10, "the BVH culls");
    }

    #[test]
    fn parallel_build_equals_sequential_build() {
        let spheres = random_spheres(3 * PARALLEL_ITEMS, 4);
        let bounds: Vec<_> = spheres.iter().map(|s| s.bounds()).collect();
        let parallel = Bvh::build(&bounds);
        let (nodes, order) = build_references(bounds.len(), |i| (bounds[i], 1.0), false);
        check_tree(&parallel, &bounds);
        assert_eq!(parallel.order, order);
        assert_eq!(parallel.nodes.len(), nodes.len());
        assert!((parallel.sah_cost() - Bvh { nodes, order }.sah_cost()).abs() < 1e-3);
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
