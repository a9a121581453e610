//! Bounding volume hierarchy: binned surface-area-heuristic build, flat 32-byte nodes, ordered
//! stack traversal. Generic over what it holds: it stores item indices and asks a closure to test
//! an item, so scene primitives and (later) mesh triangles share it. The same planner also builds
//! the four-wide tree directly ([`build_four_wide`], what scenes use); the binary tree stays as
//! the reference that build is tested against.

use super::bvh4::Node4;
use crate::geometry::{Aabb, Ray};
use crate::stats::RayStats;
use glam::{Vec3, Vec3A};
use std::mem::MaybeUninit;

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
const MAX_LEAF: usize = 16;
/// Ranges this small always become leaves.
const MIN_LEAF: usize = 1;
/// Cost of one node visit relative to one primitive test.
const TRAVERSAL_COST: f32 = 1.0;
/// Trees of at most this many items (every SPD scene) are built for speed alone: their items'
/// test costs count [`SMALL_TREE_COST_SCALE`] times over, which is the SAH of a node visit
/// costing a quarter of a triangle test, about what a wide node's share per binary level is.
/// Leaves get smaller and the tree three to four times larger (balls: 750 nodes to 3,467, 16%
/// fewer instructions; rings 7%, mount 11%). Larger trees keep the plain SAH: at that scale the
/// nodes' memory counts too (balls6 would hold 280k nodes instead of 62k, 27 MiB more).
pub(super) const SMALL_TREE_ITEMS: usize = 16 * 1024;
/// A power of two, so sums of triangles' costs stay exact.
const SMALL_TREE_COST_SCALE: f32 = 4.0;
const STACK: usize = 64;

/// Subtrees with more items than this are built in parallel (rayon::join).
pub(super) const PARALLEL_ITEMS: usize = 16 * 1024;

/// Bytes of one build reference (bounds and item index), for the memory estimate.
pub const BUILD_REFERENCE_BYTES: usize = std::mem::size_of::<Reference>();

/// An item during the build: its bounds, the cost of testing it and its index, 32 bytes (each
/// half one aligned SIMD load), partitioned in place so the binning passes read memory in order.
#[derive(Clone, Copy)]
#[repr(C, align(16))]
struct Reference {
    min: Vec3,
    cost: f32,
    max: Vec3,
    index: u32,
}

impl Reference {
    #[inline(always)]
    fn centroid(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    #[inline(always)]
    fn simd(&self) -> (Vec3A, Vec3A) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            let p = self as *const Reference as *const f32;
            // SAFETY: `repr(C, align(16))` puts min and the cost at bytes 0..16 and max and the
            // index at 16..32 of a 16-byte aligned item, so both aligned loads are inside it; SSE
            // is part of the x86_64 baseline.
            unsafe {
                let low = _mm_load_ps(p);
                let high = _mm_load_ps(p.add(4));
                // x y z, and z again in the fourth lane (not the cost or the index's bits).
                let min = _mm_shuffle_ps::<0b10_10_01_00>(low, low);
                let max = _mm_shuffle_ps::<0b10_10_01_00>(high, high);
                (Vec3A::from(min), Vec3A::from(max))
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        (Vec3A::from(self.min), Vec3A::from(self.max))
    }
}

/// A box in SIMD registers, for the binning loops.
#[derive(Clone, Copy)]
struct BoxA {
    min: Vec3A,
    max: Vec3A,
}

impl BoxA {
    const EMPTY: BoxA = BoxA {
        min: Vec3A::INFINITY,
        max: Vec3A::NEG_INFINITY,
    };

    #[inline(always)]
    fn union(self, o: BoxA) -> BoxA {
        BoxA {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    #[inline(always)]
    fn grow(self, p: Vec3A) -> BoxA {
        BoxA {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    fn aabb(self) -> Aabb {
        Aabb::new(self.min.into(), self.max.into())
    }

    #[inline(always)]
    fn half_area(self) -> f32 {
        let e = (self.max - self.min).max(Vec3A::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

/// The bounds of a range of references and of their centroids.
#[derive(Clone, Copy)]
struct Extent {
    bounds: BoxA,
    centroids: BoxA,
}

impl Extent {
    const EMPTY: Extent = Extent {
        bounds: BoxA::EMPTY,
        centroids: BoxA::EMPTY,
    };

    /// [`Extent::of`] over chunks in parallel, then their union: the same boxes (the union of
    /// boxes is exact in any order).
    fn of_parallel(refs: &[Reference]) -> Extent {
        use rayon::prelude::*;
        refs.par_chunks(64 * 1024)
            .map(Extent::of)
            .reduce(|| Extent::EMPTY, Extent::union)
    }

    #[inline(always)]
    fn union(self, o: Extent) -> Extent {
        Extent {
            bounds: self.bounds.union(o.bounds),
            centroids: self.centroids.union(o.centroids),
        }
    }

    fn of(refs: &[Reference]) -> Extent {
        let mut e = Extent::EMPTY;
        for r in refs {
            let (min, max) = r.simd();
            e.bounds = e.bounds.union(BoxA { min, max });
            e.centroids = e.centroids.grow((min + max) * 0.5);
        }
        e
    }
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
    may_fork: bool,
) {
    let bounds = extent.bounds.aabb();
    slot.min = bounds.min;
    slot.max = bounds.max;
    let Some((mid, left_extent, right_extent)) = plan(refs, extent, depth) else {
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
    let mut refs = references(count, item_of);
    let extent = Extent::of(&refs);
    let nodes = build_tree(&mut refs, extent, parallel);
    (nodes, refs.iter().map(|r| r.index).collect())
}

/// One build reference per item.
fn references(count: usize, item_of: impl Fn(usize) -> (Aabb, f32) + Sync) -> Vec<Reference> {
    use rayon::prelude::*;
    let scale = if count <= SMALL_TREE_ITEMS {
        SMALL_TREE_COST_SCALE
    } else {
        1.0
    };
    // In parallel: a million shapes' bounds are tens of milliseconds of serial work otherwise.
    (0..count)
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| {
            let (b, cost) = item_of(i);
            Reference {
                min: b.min,
                cost: cost * scale,
                max: b.max,
                index: i as u32,
            }
        })
        .collect()
}

/// Builds the whole tree into one array of 2n - 1 nodes, root at 0; `parallel` allows forking.
fn build_tree(refs: &mut [Reference], extent: Extent, parallel: bool) -> Vec<Node> {
    let mut nodes = vec![BLANK; 2 * refs.len() - 1];
    let (root, region) = nodes.split_at_mut(1);
    fill(refs, extent, 0, &mut root[0], region, 1, 0, parallel);
    nodes
}

/// A split from [`plan`]: the left half's length and the two halves' extents.
type Split = (usize, Extent, Extent);

/// A binary node while a four-wide node is gathered: its items (a range of the four-wide node's
/// references), extent, depth in the binary tree and split (None: a leaf).
#[derive(Clone, Copy)]
struct Part {
    start: usize,
    len: usize,
    extent: Extent,
    depth: usize,
    split: Option<Split>,
}

impl Part {
    /// Plans the two halves that `split` makes of the binary node over `refs[start..start + len]`
    /// at depth `depth` (partitioning them), in parallel when they are large.
    fn halves(
        refs: &mut [Reference],
        start: usize,
        len: usize,
        split: Split,
        depth: usize,
        may_fork: bool,
    ) -> (Part, Part) {
        let (mid, left_extent, right_extent) = split;
        let (left, right) = refs[start..start + len].split_at_mut(mid);
        let half = |refs: &mut [Reference], start: usize, extent: Extent| Part {
            start,
            len: refs.len(),
            extent,
            depth: depth + 1,
            split: plan(refs, extent, depth + 1),
        };
        if may_fork && len >= PARALLEL_ITEMS && mid.min(len - mid) >= PARALLEL_ITEMS / 8 {
            rayon::join(
                || half(left, start, left_extent),
                || half(right, start + mid, right_extent),
            )
        } else {
            (
                half(left, start, left_extent),
                half(right, start + mid, right_extent),
            )
        }
    }
}

/// The up to four binary nodes that the four-wide node over `refs` (split by `split` at binary
/// depth `depth`) gathers, exactly as `Bvh4::from_binary` collapses them: starting from the two
/// halves, repeatedly open the inner one of largest area (the last of equals, as `max_by` picks),
/// its place taken by the last one (as `swap_remove` does) and its halves appended.
fn gather(
    refs: &mut [Reference],
    split: Split,
    depth: usize,
    may_fork: bool,
) -> ([Part; 4], usize) {
    let count = refs.len();
    let (first, second) = Part::halves(refs, 0, count, split, depth, may_fork);
    let mut parts = [first, second, first, first];
    let mut n = 2;
    while n < 4 {
        let mut widest: Option<(usize, Split, f32)> = None;
        for (k, part) in parts[..n].iter().enumerate() {
            if let Some(split) = part.split {
                let area = part.extent.bounds.aabb().half_area();
                if widest.is_none_or(|(_, _, a)| area.total_cmp(&a).is_ge()) {
                    widest = Some((k, split, area));
                }
            }
        }
        let Some((k, split, _)) = widest else {
            break;
        };
        let opened = parts[k];
        parts[k] = parts[n - 1];
        (parts[n - 1], parts[n]) = Part::halves(
            refs,
            opened.start,
            opened.len,
            split,
            opened.depth,
            may_fork,
        );
        n += 1;
    }
    (parts, n)
}

/// Disjoint mutable slices of `refs` for the given parts, in the parts' order.
fn part_slices<'a>(mut refs: &'a mut [Reference], parts: &[Part]) -> Vec<&'a mut [Reference]> {
    let mut by_start: Vec<usize> = (0..parts.len()).collect();
    by_start.sort_by_key(|&k| parts[k].start);
    let mut slices: Vec<Option<&'a mut [Reference]>> = parts.iter().map(|_| None).collect();
    let mut consumed = 0;
    for k in by_start {
        let rest = std::mem::take(&mut refs);
        let (_, rest) = rest.split_at_mut(parts[k].start - consumed);
        let (mine, rest) = rest.split_at_mut(parts[k].len);
        slices[k] = Some(mine);
        refs = rest;
        consumed = parts[k].start + parts[k].len;
    }
    slices.into_iter().flatten().collect()
}

/// Room for the descendants of a four-wide node over `n` items (n >= 2). A node with an inner
/// child has four children, so with M nodes at least (M - 1) / 4 of them have four, the leaves
/// hold at least 3 a + b + 1 >= 1.5 M + 0.5 items (a nodes of four children, b of fewer), and
/// M <= (2n - 1) / 3: at most (2n - 4) / 3 below the root. The children's rooms and the root's
/// children fit in the parent's (m inner and l leaf children, m + l = 4 when m > 0).
fn room(n: usize) -> usize {
    (2 * n).saturating_sub(4) / 3
}

/// The node array being written: one slot per node, each written once.
type Slots = [MaybeUninit<Node4>];

/// Gathers the four-wide node over `refs` and writes it to `slot`, its inner children numbered
/// from `first_child`. Returns the parts and which of them are inner (`inner[..m]`).
fn write_node(
    refs: &mut [Reference],
    offset: usize,
    split: Split,
    depth: usize,
    slot: &mut MaybeUninit<Node4>,
    first_child: usize,
    may_fork: bool,
) -> ([Part; 4], [usize; 4], usize) {
    let (parts, n) = gather(refs, split, depth, may_fork);
    let mut node = Node4::BLANK;
    let mut inner = [0; 4];
    let mut m = 0;
    for (i, part) in parts[..n].iter().enumerate() {
        node.set_box(i, part.extent.bounds.aabb());
        match part.split {
            None => node.set_leaf(i, (offset + part.start) as u32, part.len as u32),
            Some(_) => {
                node.set_inner(i, (first_child + m) as u32);
                inner[m] = i;
                m += 1;
            }
        }
    }
    slot.write(node);
    (parts, inner, m)
}

/// Writes the four-wide node over `refs` (first item at `offset` in the final order, split by
/// `split` at binary depth `depth`) to `slot`, and its descendants to `region` (whose first slot
/// is node `start`) depth first: its inner children together, then each child's descendants in
/// turn, the layout `Bvh4::from_binary` makes. Returns how many slots of `region` it used.
#[allow(clippy::too_many_arguments)]
fn emit_sequential(
    refs: &mut [Reference],
    offset: usize,
    split: Split,
    depth: usize,
    slot: &mut MaybeUninit<Node4>,
    region: &mut Slots,
    start: usize,
) -> usize {
    let (parts, inner, m) = write_node(refs, offset, split, depth, slot, start, false);
    let (children, rest) = region.split_at_mut(m);
    let mut used = 0;
    for (child_slot, &i) in children.iter_mut().zip(&inner[..m]) {
        let part = parts[i];
        if let Some(split) = part.split {
            used += emit_sequential(
                &mut refs[part.start..part.start + part.len],
                offset + part.start,
                split,
                part.depth,
                child_slot,
                &mut rest[used..],
                start + m + used,
            );
        }
    }
    m + used
}

/// As [`emit_sequential`], building large children in parallel: each inner child's descendants
/// get a room of their own in `region` (see [`room`]), so the nodes land with gaps between the
/// rooms. Returns the used ranges of the node array (first node, count), in order.
#[allow(clippy::too_many_arguments)]
fn emit_parallel(
    refs: &mut [Reference],
    offset: usize,
    split: Split,
    depth: usize,
    slot: &mut MaybeUninit<Node4>,
    region: &mut Slots,
    start: usize,
) -> Vec<(usize, usize)> {
    if refs.len() < PARALLEL_ITEMS {
        let used = emit_sequential(refs, offset, split, depth, slot, region, start);
        return vec![(start, used)];
    }
    let (parts, inner, m) = write_node(refs, offset, split, depth, slot, start, true);
    let inner_parts: Vec<Part> = inner[..m].iter().map(|&i| parts[i]).collect();
    let (children, mut rest) = region.split_at_mut(m);
    let mut room_start = start + m;
    let mut tasks = Vec::with_capacity(m);
    for ((refs, part), child_slot) in part_slices(refs, &inner_parts)
        .into_iter()
        .zip(&inner_parts)
        .zip(children.iter_mut())
    {
        let (mine, others) = std::mem::take(&mut rest).split_at_mut(room(part.len));
        rest = others;
        tasks.push((refs, *part, child_slot, mine, room_start));
        room_start += room(part.len);
    }
    use rayon::prelude::*;
    let below: Vec<Vec<(usize, usize)>> = tasks
        .into_par_iter()
        .map(|(refs, part, child_slot, region, start)| match part.split {
            Some(split) => emit_parallel(
                refs,
                offset + part.start,
                split,
                part.depth,
                child_slot,
                region,
                start,
            ),
            None => Vec::new(),
        })
        .collect();
    std::iter::once((start, m))
        .chain(below.into_iter().flatten())
        .collect()
}

/// The four-wide tree's nodes, item order and (when the root is one leaf) that leaf, over `count`
/// items with bounds and test cost `item_of(i)`; `parallel` allows forking.
pub(super) fn build_four_wide(
    count: usize,
    item_of: impl Fn(usize) -> (Aabb, f32) + Sync,
    parallel: bool,
) -> (Vec<Node4>, Vec<u32>, Option<(u32, u32)>) {
    if count == 0 {
        return (Vec::new(), Vec::new(), None);
    }
    let mut refs = references(count, item_of);
    let extent = Extent::of_parallel(&refs);
    let Some(split) = plan(&mut refs, extent, 0) else {
        // A lone leaf, wrapped in one node so traversal has a single shape.
        let mut root = Node4::BLANK;
        root.set_box(0, extent.bounds.aabb());
        root.set_leaf(0, 0, count as u32);
        return (
            vec![root],
            refs.iter().map(|r| r.index).collect(),
            Some((0, count as u32)),
        );
    };
    // Written in place into the spare capacity (untouched pages of the gaps between the rooms of
    // parallel parts cost no memory), then moved together: no second copy of the tree.
    let capacity = 1 + room(count);
    let mut nodes: Vec<Node4> = Vec::with_capacity(capacity);
    let slots = &mut nodes.spare_capacity_mut()[..capacity];
    // Only small pages, so the gaps stay untouched: a huge page would make them resident.
    crate::memory::keep_small_pages(slots);
    let (root, region) = slots.split_at_mut(1);
    let ranges = if parallel {
        emit_parallel(&mut refs, 0, split, 0, &mut root[0], region, 1)
    } else {
        let used = emit_sequential(&mut refs, 0, split, 0, &mut root[0], region, 1);
        vec![(1, used)]
    };
    let order = refs.iter().map(|r| r.index).collect();
    drop(refs);
    // Close the gaps: (old first node, new first node) of each range.
    let mut moves = Vec::with_capacity(ranges.len() + 1);
    moves.push((0, 0));
    let mut end = 1;
    for (first, len) in ranges {
        slots.copy_within(first..first + len, end);
        moves.push((first, end));
        end += len;
    }
    // SAFETY: every range held nodes written by `write_node`, and the moves tiled [0, end) with
    // them, so the first `end` slots are initialised.
    unsafe { nodes.set_len(end) };
    for node in &mut nodes {
        let mut mask = node.inner;
        while mask != 0 {
            let i = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let old = node.child[i] as usize;
            let (first, new_first) = moves[moves.partition_point(|m| m.0 <= old) - 1];
            node.child[i] = (old - first + new_first) as u32;
        }
    }
    // No shrink_to_fit: for 64-byte-aligned nodes the allocator cannot shrink in place, so it
    // would copy the whole tree (a transient 35 MiB on balls6). The pages above the tree that
    // the parallel parts wrote before they moved down are handed back instead.
    crate::memory::release_spare_pages(&mut nodes);
    (nodes, order, None)
}

/// The bin of a centroid coordinate: `((position - low) * scale) as usize`, at most the last
/// bin (negative and NaN to 0). Through i32, which converts in one instruction where usize
/// takes several; the same bin for every value.
#[inline(always)]
fn bin_index(position: f32, low: f32, scale: f32) -> usize {
    (((position - low) * scale) as i32).clamp(0, BINS as i32 - 1) as usize
}

/// Where to split `refs` (partitioned in place) and the two halves' extents, or None for a leaf:
/// binned SAH over the widest centroid axis, a leaf where splitting does not pay and the items
/// fit, a median split where they do not.
fn plan(refs: &mut [Reference], extent: Extent, depth: usize) -> Option<(usize, Extent, Extent)> {
    let count = refs.len();
    if count <= MIN_LEAF || depth >= STACK - 4 {
        return None;
    }
    let bounds = extent.bounds;
    let size = Vec3::from((extent.centroids.max - extent.centroids.min).max(Vec3A::ZERO));
    let axis = if size.x >= size.y && size.x >= size.z {
        0
    } else if size.y >= size.z {
        1
    } else {
        2
    };
    let median = |refs: &mut [Reference]| {
        refs.select_nth_unstable_by(count / 2, |a, b| {
            a.centroid()[axis].total_cmp(&b.centroid()[axis])
        });
        let (left, right) = refs.split_at(count / 2);
        Some((count / 2, Extent::of(left), Extent::of(right)))
    };
    if !(size[axis] > 0.0) {
        // All centroids coincide: split in the middle if the leaf would be too big.
        return if count > MAX_LEAF { median(refs) } else { None };
    }

    let low = extent.centroids.min[axis];
    let scale = BINS as f32 / size[axis];
    let bin = |position: f32| bin_index(position, low, scale);
    let mut bins = [Extent::EMPTY; BINS];
    let mut bin_counts = [0usize; BINS];
    let mut bin_costs = [0.0f32; BINS];
    // Each item's bin, by its position before the partition (which reads them instead of
    // binning every item again).
    let mut few = [0u8; 256];
    let mut many = Vec::new();
    let item_bins: &mut [u8] = if count <= few.len() {
        &mut few[..count]
    } else {
        many.resize(count, 0u8);
        &mut many
    };
    for (r, item_bin) in refs.iter().zip(item_bins.iter_mut()) {
        let (min, max) = r.simd();
        let centroid = (min + max) * 0.5;
        let b = bin(centroid[axis]);
        *item_bin = b as u8;
        bin_counts[b] += 1;
        bin_costs[b] += r.cost;
        bins[b].bounds = bins[b].bounds.union(BoxA { min, max });
        bins[b].centroids = bins[b].centroids.grow(centroid);
    }
    // Each side's cost is its area times the summed test costs of its items (their count when
    // every item costs 1, as triangles do: sums of ones are exact). Only the occupied bins are
    // swept: a split between two of them is first evaluated just after the lower one, as the
    // sweep over all bins would, with the same sums (an empty bin adds exact zeros and an empty
    // box), so the same split wins. Most nodes are small, and two sweeps over all 16 bins were
    // a fixed cost of every node.
    let mut occupied = [0usize; BINS];
    let mut k = 0;
    for (b, &n) in bin_counts.iter().enumerate() {
        occupied[k] = b;
        k += (n != 0) as usize;
    }
    let occupied = &occupied[..k];
    let mut right_area = [0.0f32; BINS];
    let mut right_cost = [0.0f32; BINS];
    let (mut acc, mut tests) = (BoxA::EMPTY, 0.0f32);
    for (i, &b) in occupied.iter().enumerate().skip(1).rev() {
        acc = acc.union(bins[b].bounds);
        tests += bin_costs[b];
        right_area[i] = acc.half_area();
        right_cost[i] = tests;
    }
    let (mut best_cost, mut best_split) = (f32::INFINITY, 0);
    let (mut acc, mut tests) = (BoxA::EMPTY, 0.0f32);
    for (i, &b) in occupied.iter().enumerate() {
        acc = acc.union(bins[b].bounds);
        tests += bin_costs[b];
        if i + 1 == occupied.len() {
            break;
        }
        let cost = acc.half_area() * tests + right_area[i + 1] * right_cost[i + 1];
        if cost < best_cost {
            best_cost = cost;
            best_split = b + 1;
        }
    }
    let leaf_cost = tests;
    let parent_area = bounds.half_area().max(f32::MIN_POSITIVE);
    let split_cost = TRAVERSAL_COST + best_cost / parent_area;
    if best_cost.is_infinite() || (split_cost >= leaf_cost && count <= MAX_LEAF) {
        return if count <= MAX_LEAF {
            None
        } else {
            median(refs)
        };
    }
    // Partition in place; the halves' extents come from the bins. The item at i is held in
    // `current` (read from `position`, not yet overwritten) and swapped with the right end from
    // there: the arrangement of `refs.swap(i, j)` on each item bound right. Without a branch on
    // the side, which is a coin toss for most items: both cases store `current` at `target` and
    // take the next item from `next` (the old `refs[j - 1]` when it goes right).
    let split = best_split as u8;
    let (mut i, mut j) = (0, count);
    let mut current = refs[0];
    let mut position = 0;
    while i < j {
        let left = item_bins[position] < split;
        let target = if left { i } else { j - 1 };
        i += left as usize;
        j -= !left as usize;
        // After the last item this may be one past the end: any item does, it is not used.
        let next = if left { i } else { j }.min(count - 1);
        let item = refs[next];
        refs[target] = current;
        current = item;
        position = next;
    }
    // The halves' extents from the occupied bins (an empty bin's union is the identity).
    let merge = |side: &[usize]| side.iter().fold(Extent::EMPTY, |a, &b| a.union(bins[b]));
    let left_bins = occupied.partition_point(|&b| b < best_split);
    let (left, right) = occupied.split_at(left_bins);
    Some((i, merge(left), merge(right)))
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

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 4096,
            rng_seed: proptest::test_runner::RngSeed::Fixed(6),
            ..proptest::test_runner::Config::default()
        })]

        #[test]
        fn bins_are_those_of_the_usize_conversion(
            position in proptest::num::f32::ANY,
            low in -1e3f32..1e3,
            scale in proptest::num::f32::POSITIVE,
        ) {
            let expected = (((position - low) * scale) as usize).min(BINS - 1);
            proptest::prop_assert_eq!(bin_index(position, low, scale), expected);
        }

        #[test]
        fn simd_reference_is_its_bounds(
            min in proptest::array::uniform3(proptest::num::f32::ANY),
            max in proptest::array::uniform3(proptest::num::f32::ANY),
            cost in proptest::num::f32::ANY,
            index: u32,
        ) {
            let r = Reference { min: Vec3::from(min), cost, max: Vec3::from(max), index };
            let (a, b) = r.simd();
            let bits = |v: Vec3| v.to_array().map(f32::to_bits);
            proptest::prop_assert_eq!(bits(Vec3::from(a)), bits(r.min));
            proptest::prop_assert_eq!(bits(Vec3::from(b)), bits(r.max));
        }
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
