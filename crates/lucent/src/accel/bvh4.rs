//! Four-wide BVH and its traversals: a binned SAH tree whose nodes hold up to four children (built
//! in `build.rs`, [`Bvh4::build_with`]), whose boxes are tested against a ray at once with SSE
//! (baseline on x86_64; a scalar path elsewhere). Nodes are flat, 128 bytes (two cache lines),
//! boxes stored axis by axis. Where the CPU has AVX its eight-wide copy ([`super::bvh8`]) is
//! what rays walk; this tree's own walks serve elsewhere.

use super::packet::{lane_by_lane, PacketHits, PacketNode};
use crate::geometry::{Aabb, Ray};
use crate::stats::RayStats;
use glam::Vec3;

/// `count[i]` is 0 for an inner child (then `child[i]` is a node index), the number of items of a
/// leaf child (then `child[i]` is its first item), and `child[i] == EMPTY` for an unused slot,
/// whose box is NaN so that it is never hit. `inner` and `leaves` are the same as bit masks.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Node4 {
    pub min: [[f32; 4]; 3],
    pub max: [[f32; 4]; 3],
    pub child: [u32; 4],
    pub count: [u16; 4],
    pub inner: u32,
    pub leaves: u32,
}

pub const EMPTY: u32 = u32::MAX;

const STACK: usize = 96;

impl Node4 {
    pub(super) const BLANK: Node4 = Node4 {
        min: [[f32::NAN; 4]; 3],
        max: [[f32::NAN; 4]; 3],
        child: [EMPTY; 4],
        count: [0; 4],
        inner: 0,
        leaves: 0,
    };

    pub(super) fn set_leaf(&mut self, i: usize, first: u32, count: u32) {
        self.child[i] = first;
        // Leaves hold at most MAX_LEAF items (a lone root leaf too).
        self.count[i] = count as u16;
        self.leaves |= 1 << i;
    }

    pub(super) fn set_inner(&mut self, i: usize, node: u32) {
        self.child[i] = node;
        self.inner |= 1 << i;
    }

    /// Stores a child's box, padded by a few ulps: rays lying exactly in the plane of a face that
    /// geometry touches (an edge shared by two floor tiles, seen along the axis) are then strictly
    /// inside the box instead of on its boundary, where the slab test is ambiguous.
    pub(super) fn set_box(&mut self, i: usize, b: Aabb) {
        // By the box's largest extent on every axis: a flat box (a floor's triangles, at
        // y = 0) is then thick enough for its shapes' own tests' hits, a few ulps off the
        // slab distance.
        let pad = Vec3::splat((b.max - b.min).max_element().max(0.0)) * 1e-6
            + b.min.abs().max(b.max.abs()) * 4.0 * f32::EPSILON
            + Vec3::splat(f32::MIN_POSITIVE);
        for axis in 0..3 {
            self.min[axis][i] = b.min[axis] - pad[axis];
            self.max[axis][i] = b.max[axis] + pad[axis];
        }
    }
}

impl PacketNode<4> for Node4 {
    #[inline(always)]
    fn inner(&self) -> u32 {
        self.inner
    }
    #[inline(always)]
    fn leaves(&self) -> u32 {
        self.leaves
    }
    #[inline(always)]
    fn child(&self, c: usize) -> u32 {
        self.child[c]
    }
    #[inline(always)]
    fn count(&self, c: usize) -> u32 {
        self.count[c] as u32
    }
    #[inline(always)]
    fn min(&self, axis: usize, c: usize) -> f32 {
        self.min[axis][c]
    }
    #[inline(always)]
    fn max(&self, axis: usize, c: usize) -> f32 {
        self.max[axis][c]
    }
}

#[derive(Clone, Debug, Default)]
pub struct Bvh4 {
    pub nodes: Vec<Node4>,
    /// Item order: leaf ranges index this. [`super::Accel`] takes it (the shapes are put in this
    /// order) and leaves it empty.
    pub order: Vec<u32>,
    /// A root that is itself one leaf (few items): (first, count).
    pub(super) root_leaf: Option<(u32, u32)>,
}

/// The four-wide walks' stack: three pushes a level.
type Stack<T> = super::packet::Stack<T, STACK>;

/// Per-ray constants of the slab test, broadcast for four boxes.
struct RayBoxes {
    origin: [f32; 3],
    inverse: [f32; 3],
}

impl Bvh4 {
    /// A root that is itself one leaf: (first, count).
    pub fn root_leaf(&self) -> Option<(u32, u32)> {
        self.root_leaf
    }

    /// SAH cost relative to the root's area, one unit per node visit and per item tested (for
    /// comparing builders).
    pub fn sah_cost(&self) -> f32 {
        let area =
            |min: [f32; 3], max: [f32; 3]| Aabb::new(Vec3::from(min), Vec3::from(max)).half_area();
        let Some(root) = self.nodes.first() else {
            return 0.0;
        };
        // The root's box: the union of its children's.
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for i in 0..4 {
            if root.child[i] != EMPTY {
                for axis in 0..3 {
                    lo[axis] = lo[axis].min(root.min[axis][i]);
                    hi[axis] = hi[axis].max(root.max[axis][i]);
                }
            }
        }
        let root_area = area(lo, hi).max(f32::MIN_POSITIVE);
        let mut cost = 1.0;
        for node in &self.nodes {
            for i in 0..4 {
                if node.child[i] == EMPTY {
                    continue;
                }
                let a = area(
                    [node.min[0][i], node.min[1][i], node.min[2][i]],
                    [node.max[0][i], node.max[1][i], node.max[2][i]],
                ) / root_area;
                cost += if node.leaves & (1 << i) != 0 {
                    a * node.count[i] as f32
                } else {
                    a
                };
            }
        }
        cost
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Boxes of the four children hit within (t_min, t_max): a bit mask and the entry distances.
    #[inline(always)]
    fn hit4(node: &Node4, ray: &RayBoxes, t_min: f32, t_max: f32) -> (u32, [f32; 4]) {
        #[cfg(target_arch = "x86_64")]
        unsafe {
            // SAFETY: SSE and SSE2 are part of the x86_64 baseline; loads are from aligned arrays.
            use std::arch::x86_64::*;
            let mut near = _mm_set1_ps(t_min);
            let mut far = _mm_set1_ps(t_max);
            for axis in 0..3 {
                let o = _mm_set1_ps(ray.origin[axis]);
                let inv = _mm_set1_ps(ray.inverse[axis]);
                let t0 = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(node.min[axis].as_ptr()), o), inv);
                let t1 = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(node.max[axis].as_ptr()), o), inv);
                // The NaN of an empty slot is the second operand, so it propagates to the compare.
                near = _mm_max_ps(near, _mm_min_ps(t0, t1));
                far = _mm_min_ps(far, _mm_max_ps(t0, t1));
            }
            let mask = _mm_movemask_ps(_mm_cmple_ps(near, far)) as u32;
            let mut distances = [0.0f32; 4];
            _mm_storeu_ps(distances.as_mut_ptr(), near);
            (mask, distances)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let mut mask = 0;
            let mut distances = [0.0f32; 4];
            for i in 0..4 {
                let mut near = t_min;
                let mut far = t_max;
                for axis in 0..3 {
                    let t0 = (node.min[axis][i] - ray.origin[axis]) * ray.inverse[axis];
                    let t1 = (node.max[axis][i] - ray.origin[axis]) * ray.inverse[axis];
                    near = near.max(t0.min(t1));
                    far = far.min(t0.max(t1));
                }
                if near <= far && !node.min[0][i].is_nan() {
                    mask |= 1 << i;
                }
                distances[i] = near;
            }
            (mask, distances)
        }
    }

    /// Closest hit: `test(item, ray)` returns the item's hit distance within the ray's range and a
    /// payload; the range shrinks as hits are found. Returns the item (a position in `order`) and
    /// its payload.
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
        let boxes = RayBoxes {
            origin: ray.origin.to_array(),
            inverse: crate::geometry::safe_inverse(ray.direction).to_array(),
        };
        let mut best = None;
        let mut stack = Stack::<(u32, f32)>::new();
        let mut top = 0usize;
        let mut index = 0u32;
        // Counted in locals and added once: the calls in the leaf loop would otherwise make
        // every increment a store.
        let (mut visited, mut tests, mut hits) = (0u64, 0u64, 0u64);
        loop {
            visited += 1;
            let node = &self.nodes[index as usize];
            let (mask, distances) = Self::hit4(node, &boxes, ray.t_min, ray.t_max);
            // Leaf children first, so the closest hit so far can cull the inner ones.
            let mut leaves = mask & node.leaves;
            let mut hit_here = false;
            while leaves != 0 {
                let i = (leaves.trailing_zeros() & 3) as usize;
                leaves &= leaves - 1;
                let first = node.child[i];
                let count = node.count[i] as u32;
                tests += count as u64;
                for slot in first..first + count {
                    if let Some((t, payload)) = test(slot, ray) {
                        hits += 1;
                        ray.t_max = t;
                        best = Some((slot, payload));
                        hit_here = true;
                    }
                }
            }
            let mut inner = mask & node.inner;
            if hit_here {
                // Drop inner children that now start beyond the closest hit (the box test
                // already dropped those beyond the range this node was entered with).
                let mut keep = 0;
                for (i, &distance) in distances.iter().enumerate() {
                    keep |= ((distance <= ray.t_max) as u32) << i;
                }
                inner &= keep;
            }
            // Zero, one or several children (count_ones is a library call without POPCNT).
            match (inner != 0) as u32 + (inner & inner.wrapping_sub(1) != 0) as u32 {
                0 => {
                    // Pop, skipping nodes the shrunken range no longer reaches.
                    loop {
                        if top == 0 {
                            stats.bvh_nodes_visited += visited;
                            stats.intersection_tests += tests;
                            stats.intersection_hits += hits;
                            return best;
                        }
                        top -= 1;
                        let (candidate, entry) = stack.get(top);
                        if entry <= ray.t_max {
                            index = candidate;
                            break;
                        }
                    }
                }
                1 => index = node.child[(inner.trailing_zeros() & 3) as usize],
                _ if at_most_two_bits(inner) => {
                    // Two children (the usual case): the nearer now, the other pushed; a tie
                    // visits the later slot first, as the general case below does.
                    let a = (inner.trailing_zeros() & 3) as usize;
                    let b = ((inner & (inner - 1)).trailing_zeros() & 3) as usize;
                    let (now, later) = if distances[a] < distances[b] {
                        (a, b)
                    } else {
                        (b, a)
                    };
                    if top < STACK {
                        stack.set(top, (node.child[later], distances[later]));
                        top += 1;
                    }
                    index = node.child[now];
                }
                _ => {
                    // Visit the nearest now; push the others far to near so the nearer pop first.
                    let mut order = [0usize; 4];
                    let mut n = 0;
                    while inner != 0 {
                        let i = (inner.trailing_zeros() & 3) as usize;
                        inner &= inner - 1;
                        let mut k = n;
                        while k > 0 && distances[order[k - 1]] < distances[i] {
                            order[k] = order[k - 1];
                            k -= 1;
                        }
                        order[k] = i;
                        n += 1;
                    }
                    for &i in &order[..n - 1] {
                        if top < STACK {
                            stack.set(top, (node.child[i], distances[i]));
                            top += 1;
                        }
                    }
                    index = node.child[order[n - 1]];
                }
            }
        }
    }

    /// Closest hits of up to four rays at once (the lanes of `active`), traversed together: a
    /// node's four child boxes are tested against all the lanes, so coherent rays (the eye rays
    /// of a 2 x 2 block of pixels) share one walk through the tree. Each lane's box tests are the
    /// single-ray test's arithmetic, and each lane tests a leaf's items in order, so a lane finds
    /// what [`Bvh4::closest`] finds for its ray (of hits at exactly equal distances, the first
    /// tested wins in both, and the order can differ). `test(slot, lane, ray)` is `closest`'s
    /// `test` with the lane. Nodes visited count once for each lane that entered them.
    #[inline]
    pub fn closest4<T, F>(
        &self,
        rays: &mut [Ray; 4],
        active: u32,
        stats: &mut RayStats,
        test: F,
    ) -> [Option<(u32, T)>; 4]
    where
        T: Copy,
        F: FnMut(u32, usize, &Ray) -> Option<(f32, T)>,
    {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above).
            return unsafe { self.closest4_avx(rays, active, stats, test) };
        }
        self.closest4_in(rays, active, stats, test)
    }

    /// [`Bvh4::closest4`] compiled for AVX: the same operations (no FMA, so the same results),
    /// in three-operand form with broadcasts from memory, about half the instructions of SSE2's
    /// for the sixteen box-lane tests of a node.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn closest4_avx<T, F>(
        &self,
        rays: &mut [Ray; 4],
        active: u32,
        stats: &mut RayStats,
        test: F,
    ) -> [Option<(u32, T)>; 4]
    where
        T: Copy,
        F: FnMut(u32, usize, &Ray) -> Option<(f32, T)>,
    {
        self.closest4_in(rays, active, stats, test)
    }

    /// Closest hits of up to eight rays at once (the lanes of `active`): [`Bvh4::closest4`]
    /// with eight lanes, for the eye rays of a 4 x 2 block of pixels. With AVX the eight lanes'
    /// box tests are one register wide (the same operations as four lanes', so the same
    /// results); without it, the two halves go through `closest4`.
    #[inline]
    pub fn closest8<T, F>(
        &self,
        rays: &mut [Ray; 8],
        active: u32,
        stats: &mut RayStats,
        test: F,
    ) -> [Option<(u32, T)>; 8]
    where
        T: Copy,
        F: FnMut(u32, usize, &Ray) -> Option<(f32, T)>,
    {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above).
            return unsafe { self.closest8_avx(rays, active, stats, test) };
        }
        self.closest8_in_halves(rays, active, stats, test)
    }

    /// [`Bvh4::closest8`] without AVX: each half of the lanes through `closest4`.
    fn closest8_in_halves<T, F>(
        &self,
        rays: &mut [Ray; 8],
        active: u32,
        stats: &mut RayStats,
        mut test: F,
    ) -> [Option<(u32, T)>; 8]
    where
        T: Copy,
        F: FnMut(u32, usize, &Ray) -> Option<(f32, T)>,
    {
        let mut best = [None; 8];
        for half in 0..2 {
            let mut quad: [Ray; 4] = std::array::from_fn(|lane| rays[4 * half + lane]);
            let found = self.closest4(&mut quad, active >> (4 * half), stats, |slot, lane, ray| {
                test(slot, 4 * half + lane, ray)
            });
            for lane in 0..4 {
                rays[4 * half + lane] = quad[lane];
                best[4 * half + lane] = found[lane];
            }
        }
        best
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn closest8_avx<T, F>(
        &self,
        rays: &mut [Ray; 8],
        active: u32,
        stats: &mut RayStats,
        test: F,
    ) -> [Option<(u32, T)>; 8]
    where
        T: Copy,
        F: FnMut(u32, usize, &Ray) -> Option<(f32, T)>,
    {
        self.closest_packet::<super::lanes::Lanes8, 8, T, _>(
            rays,
            active,
            stats,
            lane_by_lane(test),
        )
    }

    #[inline(always)]
    fn closest4_in<T, F>(
        &self,
        rays: &mut [Ray; 4],
        active: u32,
        stats: &mut RayStats,
        test: F,
    ) -> [Option<(u32, T)>; 4]
    where
        T: Copy,
        F: FnMut(u32, usize, &Ray) -> Option<(f32, T)>,
    {
        self.closest_packet::<glam::Vec4, 4, T, _>(rays, active, stats, lane_by_lane(test))
    }

    /// The packet traversal of [`Bvh4::closest4`] and [`Bvh4::closest8`], over N lanes, a leaf
    /// at a time ([`super::packet::closest_packet`]).
    #[inline(always)]
    fn closest_packet<L, const N: usize, T, F>(
        &self,
        rays: &mut [Ray; N],
        active: u32,
        stats: &mut RayStats,
        leaf: F,
    ) -> [Option<(u32, T)>; N]
    where
        L: super::lanes::Lanes<N>,
        T: Copy,
        F: FnMut(u32, u32, u32, &mut [Ray; N], &mut PacketHits<T, N>, &mut u64) -> bool,
    {
        super::packet::closest_packet::<Node4, 4, L, N, STACK, T, F>(
            &self.nodes,
            rays,
            active,
            stats,
            leaf,
        )
    }

    /// Any hit (shadow rays): stops at the first item `test` accepts.
    #[inline]
    pub fn any<F>(&self, ray: &Ray, stats: &mut RayStats, test: F) -> bool
    where
        F: FnMut(u32, &Ray) -> bool,
    {
        self.first_accepted(ray, stats, test).is_some()
    }

    /// The first item (a position in `order`) that `test` accepts, in traversal order.
    #[inline]
    pub fn first_accepted<F>(&self, ray: &Ray, stats: &mut RayStats, mut test: F) -> Option<u32>
    where
        F: FnMut(u32, &Ray) -> bool,
    {
        if self.nodes.is_empty() {
            return None;
        }
        let boxes = RayBoxes {
            origin: ray.origin.to_array(),
            inverse: crate::geometry::safe_inverse(ray.direction).to_array(),
        };
        let mut stack = Stack::<u32>::new();
        let mut top = 0usize;
        let mut index = 0u32;
        // Counted in locals and added once (see `closest`).
        let (mut visited, mut tests) = (0u64, 0u64);
        loop {
            visited += 1;
            let node = &self.nodes[index as usize];
            let (mask, _) = Self::hit4(node, &boxes, ray.t_min, ray.t_max);
            let mut leaves = mask & node.leaves;
            while leaves != 0 {
                let i = (leaves.trailing_zeros() & 3) as usize;
                leaves &= leaves - 1;
                let first = node.child[i];
                let count = node.count[i] as u32;
                for slot in first..first + count {
                    if test(slot, ray) {
                        stats.bvh_nodes_visited += visited;
                        stats.intersection_tests += tests + (slot - first + 1) as u64;
                        stats.intersection_hits += 1;
                        return Some(slot);
                    }
                }
                tests += count as u64;
            }
            let mut inner = mask & node.inner;
            // Zero, one or several children (count_ones is a library call without POPCNT).
            match (inner != 0) as u32 + (inner & inner.wrapping_sub(1) != 0) as u32 {
                0 => {
                    if top == 0 {
                        stats.bvh_nodes_visited += visited;
                        stats.intersection_tests += tests;
                        return None;
                    }
                    top -= 1;
                    index = stack.get(top);
                }
                1 => index = node.child[(inner.trailing_zeros() & 3) as usize],
                _ => {
                    // Descend into the first; push the others (order does not matter much for
                    // any-hit, and sorting costs more than it saves here).
                    let first = (inner.trailing_zeros() & 3) as usize;
                    inner &= inner - 1;
                    while inner != 0 {
                        let i = (inner.trailing_zeros() & 3) as usize;
                        inner &= inner - 1;
                        if top < STACK {
                            stack.set(top, node.child[i]);
                            top += 1;
                        }
                    }
                    index = node.child[first];
                }
            }
        }
    }
}

/// At most two bits set (count_ones is a library call without POPCNT).
#[inline(always)]
fn at_most_two_bits(mask: u32) -> bool {
    let rest = mask & mask.wrapping_sub(1);
    rest & rest.wrapping_sub(1) == 0
}

#[cfg(test)]
mod tests {
    use super::super::reference::assert_same_tree;
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::random_unit;
    use crate::shape::Shape;
    use glam::Vec3;

    fn shapes(n: usize, seed: u64) -> Vec<Shape> {
        crate::shape::testing::spheres_and_flat_triangles(n, seed)
    }

    /// The tree's closest hit distance and any-hit answer for `ray` are brute force's.
    fn assert_agrees_with_brute_force(
        tree: &Bvh4,
        shapes: &[Shape],
        ray: &Ray,
        stats: &mut RayStats,
        label: impl std::fmt::Debug,
    ) {
        let brute = shapes
            .iter()
            .filter_map(|s| s.intersect(ray).map(|h| h.t))
            .min_by(f32::total_cmp);
        let mut r = *ray;
        let got = tree
            .closest(&mut r, stats, |slot, ray| {
                shapes[tree.order[slot as usize] as usize]
                    .intersect(ray)
                    .map(|h| (h.t, ()))
            })
            .map(|_| r.t_max);
        assert_eq!(got, brute, "{label:?}");
        let any = tree.any(ray, stats, |slot, ray| {
            shapes[tree.order[slot as usize] as usize].occluded(ray)
        });
        assert_eq!(any, brute.is_some(), "{label:?}");
    }

    #[test]
    fn sah_cost_of_one_leaf_and_of_two_leaves() {
        // Analytic: a root leaf of 3 items costs 1 (the root) + 3 (its tests, same area).
        let unit = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let one = Bvh4::build_with(3, |_| unit);
        assert!((one.sah_cost() - 4.0).abs() < 1e-6, "{}", one.sah_cost());
        // Two far apart unit cubes, one item each: 1 + 2 * (area 3 / root area).
        let far = |i: usize| {
            let o = Vec3::new(i as f32 * 9.0, 0.0, 0.0);
            Aabb::new(o, o + Vec3::ONE)
        };
        let two = Bvh4::build_with(2, far);
        let root = 10.0 * 1.0 + 1.0 * 1.0 + 1.0 * 10.0;
        let expected = 1.0 + 2.0 * 3.0 / root;
        assert!(
            (two.sah_cost() - expected).abs() < 1e-5,
            "{}",
            two.sah_cost()
        );
    }

    #[test]
    fn four_wide_matches_binary_and_brute_force() {
        for n in [1usize, 3, 8, 9, 300, 3000] {
            let shapes = shapes(n, n as u64);
            let bounds: Vec<_> = shapes.iter().map(|s| s.bounds()).collect();
            let binary = super::super::reference::Bvh::build(&bounds);
            let collapsed = Bvh4::from_binary(binary);
            let wide = Bvh4::build_with(bounds.len(), |i| bounds[i]);
            assert_same_tree(&wide, &collapsed);
            let mut rng = Rng::new(99, n as u64);
            let mut stats = RayStats::default();
            for k in 0..2000 {
                let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 30.0 - 15.0;
                let mut d = random_unit(&mut rng);
                if k % 7 == 0 {
                    d = Vec3::new(d.x, d.y, 0.0).normalize(); // parallel to the flat boxes
                }
                let ray = Ray::new(o, d);
                assert_agrees_with_brute_force(&wide, &shapes, &ray, &mut stats, (n, k));
            }
        }
    }

    #[test]
    fn cheap_items_share_leaves_and_rays_still_find_their_hits() {
        // The shapes' own test costs (spheres 1/3, triangles 1), against every item at 1 and at
        // 4: cheaper items make fewer nodes, dearer ones no fewer; every tree
        // finds the brute-force closest hit and the same any-hit answer.
        let shapes = shapes(3000, 21);
        let unit = Bvh4::build_with(shapes.len(), |i| shapes[i].bounds());
        let own = Bvh4::build_with_costs(shapes.len(), |i| {
            (shapes[i].bounds(), shapes[i].test_cost())
        });
        let dear = Bvh4::build_with_costs(shapes.len(), |i| (shapes[i].bounds(), 4.0));
        assert!(
            own.nodes.len() < unit.nodes.len(),
            "{} nodes against {}",
            own.nodes.len(),
            unit.nodes.len()
        );
        assert!(dear.nodes.len() >= unit.nodes.len());
        let leaf_items = |tree: &Bvh4| {
            let mut seen = vec![0u32; shapes.len()];
            for node in &tree.nodes {
                let mut leaves = node.leaves;
                while leaves != 0 {
                    let c = leaves.trailing_zeros() as usize;
                    leaves &= leaves - 1;
                    for slot in node.child[c]..node.child[c] + node.count[c] as u32 {
                        seen[tree.order[slot as usize] as usize] += 1;
                    }
                }
            }
            seen
        };
        for tree in [&unit, &own, &dear] {
            assert!(
                leaf_items(tree).iter().all(|&n| n == 1),
                "each item in one leaf"
            );
            let mut rng = Rng::new(8, 21);
            let mut stats = RayStats::default();
            for k in 0..2000 {
                let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 30.0 - 15.0;
                let ray = Ray::new(o, random_unit(&mut rng));
                assert_agrees_with_brute_force(tree, &shapes, &ray, &mut stats, k);
            }
        }
    }

    #[test]
    fn four_rays_together_find_what_each_finds_alone() {
        // Coherent quads (a shared origin, nearby directions, as eye rays) and incoherent ones,
        // every subset of active lanes; each lane must find its own ray's closest hit (distance
        // and primitive; random scenes have no exact ties) and leave inactive lanes alone.
        for n in [1usize, 9, 300, 3000] {
            let shapes = shapes(n, 7 + n as u64);
            let bounds: Vec<_> = shapes.iter().map(|s| s.bounds()).collect();
            let wide = Bvh4::build_with(bounds.len(), |i| bounds[i]);
            let mut rng = Rng::new(5, n as u64);
            let mut stats = RayStats::default();
            for k in 0..1500 {
                let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 30.0 - 15.0;
                let d = random_unit(&mut rng);
                let spread = if k % 2 == 0 { 0.01 } else { 2.0 };
                let mut rays = [Ray::new(o, d); 4];
                for ray in rays.iter_mut() {
                    let jitter = random_unit(&mut rng) * spread;
                    *ray = Ray::new(o, (d + jitter).normalize());
                }
                if k % 5 == 0 {
                    rays[3].t_max = 4.0;
                }
                let active = (k % 15 + 1) as u32;
                let test = |slot: u32, ray: &Ray| {
                    shapes[wide.order[slot as usize] as usize]
                        .intersect(ray)
                        .map(|h| (h.t, ()))
                };
                let mut together = rays;
                let got = wide.closest4(&mut together, active, &mut stats, |slot, _, ray| {
                    test(slot, ray)
                });
                // The portable body (what closest4 runs without AVX) agrees bit for bit.
                let mut portable = rays;
                let plain = wide.closest4_in(&mut portable, active, &mut stats, |slot, _, ray| {
                    test(slot, ray)
                });
                assert_eq!(plain.map(|p| p.map(|p| p.0)), got.map(|g| g.map(|g| g.0)));
                for lane in 0..4 {
                    assert_eq!(
                        portable[lane].t_max.to_bits(),
                        together[lane].t_max.to_bits()
                    );
                    if active & (1 << lane) == 0 {
                        assert!(got[lane].is_none(), "n {n} quad {k}: inactive lane {lane}");
                        assert_eq!(together[lane].t_max, rays[lane].t_max);
                        continue;
                    }
                    let mut alone = rays[lane];
                    let expected = wide.closest(&mut alone, &mut stats, test);
                    assert_eq!(
                        got[lane].map(|g| g.0),
                        expected.map(|e| e.0),
                        "n {n} quad {k} lane {lane}"
                    );
                    assert_eq!(together[lane].t_max.to_bits(), alone.t_max.to_bits());
                }
            }
        }
    }

    #[test]
    fn eight_rays_together_find_what_each_finds_alone() {
        // As for four rays: coherent and incoherent blocks, many subsets of active lanes, with
        // AVX (when the CPU has it) and through the two halves; each lane finds its own ray's
        // closest hit and leaves inactive lanes alone.
        for n in [1usize, 9, 300, 3000] {
            let shapes = shapes(n, 17 + n as u64);
            let bounds: Vec<_> = shapes.iter().map(|s| s.bounds()).collect();
            let wide = Bvh4::build_with(bounds.len(), |i| bounds[i]);
            let mut rng = Rng::new(6, n as u64);
            let mut stats = RayStats::default();
            for k in 0..1000u32 {
                let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 30.0 - 15.0;
                let d = random_unit(&mut rng);
                let spread = if k % 2 == 0 { 0.01 } else { 2.0 };
                let rays: [Ray; 8] = std::array::from_fn(|lane| {
                    let jitter = random_unit(&mut rng) * spread;
                    let mut ray = Ray::new(o, (d + jitter).normalize());
                    if k % 5 == 0 && lane % 3 == 1 {
                        ray.t_max = 4.0;
                    }
                    ray
                });
                let active = (k * 37 % 255 + 1) & 0xff;
                let test = |slot: u32, ray: &Ray| {
                    shapes[wide.order[slot as usize] as usize]
                        .intersect(ray)
                        .map(|h| (h.t, ()))
                };
                let mut together = rays;
                let got = wide.closest8(&mut together, active, &mut stats, |slot, _, ray| {
                    test(slot, ray)
                });
                let mut halves = rays;
                let split =
                    wide.closest8_in_halves(&mut halves, active, &mut stats, |slot, _, ray| {
                        test(slot, ray)
                    });
                assert_eq!(split.map(|p| p.map(|p| p.0)), got.map(|g| g.map(|g| g.0)));
                for lane in 0..8 {
                    assert_eq!(halves[lane].t_max.to_bits(), together[lane].t_max.to_bits());
                    if active & (1 << lane) == 0 {
                        assert!(got[lane].is_none(), "n {n} block {k}: inactive lane {lane}");
                        assert_eq!(together[lane].t_max, rays[lane].t_max);
                        continue;
                    }
                    let mut alone = rays[lane];
                    let expected = wide.closest(&mut alone, &mut stats, test);
                    assert_eq!(
                        got[lane].map(|g| g.0),
                        expected.map(|e| e.0),
                        "n {n} block {k} lane {lane}"
                    );
                    assert_eq!(together[lane].t_max.to_bits(), alone.t_max.to_bits());
                }
            }
        }
    }
}
