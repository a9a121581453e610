//! How the four-wide BVH is built: binned surface-area heuristic (SAH) over the items' boxes and
//! test costs, planned as a binary tree whose nodes are gathered four at a time (the inner child
//! of largest area opened first) and written straight into [`Bvh4`] nodes, large subtrees in
//! parallel. No binary tree is kept; the test support's binary `Bvh`, collapsed, is the
//! reference this build matches node for node.

use super::bvh4::{Bvh4, Node4};
use super::items::{self, Costs, Held, Reference, Sums, Weights};
use crate::geometry::Aabb;
use glam::{Vec3, Vec3A};
use std::mem::MaybeUninit;

const BINS: usize = 16;
pub(super) const MAX_LEAF: usize = 16;
/// Ranges this small always become leaves.
const MIN_LEAF: usize = 1;
/// Cost of one node visit relative to one primitive test.
pub(super) const TRAVERSAL_COST: f32 = 1.0;
/// Trees of at most this many items (every SPD scene) are built for speed alone: their items'
/// test costs count [`SMALL_TREE_COST_SCALE`] times over, which is the SAH of a node visit
/// costing a quarter of a triangle test, about what a wide node's share per binary level is.
/// Leaves get smaller and the tree three to four times larger, for fewer instructions on every
/// SPD scene (docs/performance.md). Larger trees keep the plain SAH: at that scale the nodes'
/// memory counts too (balls6 would hold four and a half times the nodes).
pub(super) const SMALL_TREE_ITEMS: usize = 16 * 1024;
/// A power of two, so sums of triangles' costs stay exact.
const SMALL_TREE_COST_SCALE: f32 = 4.0;
/// The binary tree's depth bound: the planner makes a leaf 4 levels short of it (a binary
/// traversal stack of this size always has room).
pub(super) const STACK: usize = 64;

/// Subtrees with more items than this are built in parallel (rayon::join). At 16 Ki the SPD's
/// builds (4,096 to 9,264 shapes) ran on one thread; from 4 Ki their two halves go side by side
/// (rings 8.8 -> 7.3 ms, teapot 4.6 -> 3.3 ms; the same trees, see docs/performance.md).
pub(super) const PARALLEL_ITEMS: usize = 4 * 1024;
/// Scenes with fewer shapes than this have a small build ([`super::Accel::is_small_build`]).
pub(super) const SMALL_BUILD_ITEMS: usize = 16 * 1024;

/// Bytes of one build reference (bounds, item index and cost class), for the memory estimate.
pub(super) const BUILD_REFERENCE_BYTES: usize = std::mem::size_of::<Reference>();

/// A box in SIMD registers, for the binning loops.
#[derive(Clone, Copy)]
pub(super) struct BoxA {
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

    pub(super) fn aabb(self) -> Aabb {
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
pub(super) struct Extent {
    pub(super) bounds: BoxA,
    centroids: BoxA,
}

impl Extent {
    const EMPTY: Extent = Extent {
        bounds: BoxA::EMPTY,
        centroids: BoxA::EMPTY,
    };

    #[inline(always)]
    fn union(self, o: Extent) -> Extent {
        Extent {
            bounds: self.bounds.union(o.bounds),
            centroids: self.centroids.union(o.centroids),
        }
    }

    pub(super) fn of(refs: &[Reference]) -> Extent {
        let mut e = Extent::EMPTY;
        for r in refs {
            let (min, max) = r.simd();
            e.bounds = e.bounds.union(BoxA { min, max });
            e.centroids = e.centroids.grow((min + max) * 0.5);
        }
        e
    }
}

/// The extent of all `refs` (in item order, before any partition) and the weights of their
/// `costs`: how they may be summed, in parallel chunks.
pub(super) fn survey<'a>(refs: &[Reference], costs: &'a Costs) -> (Extent, Weights<'a>) {
    use rayon::prelude::*;
    let mut weights = costs.weights(Sums::InOrder);
    let (extent, integral, total) = refs
        .par_chunks(64 * 1024)
        .map(|chunk| {
            let integral = chunk.iter().all(|r| {
                let cost = weights.of(r);
                cost.fract() == 0.0 && cost >= 0.0
            });
            let total: f64 = chunk.iter().map(|r| weights.of(r) as f64).sum();
            (Extent::of(chunk), integral, total)
        })
        .reduce(
            || (Extent::EMPTY, true, 0.0),
            |a, b| (a.0.union(b.0), a.1 && b.1, a.2 + b.2),
        );
    let exact = integral && total <= (1u32 << f32::MANTISSA_DIGITS) as f64;
    weights.sums = if exact { Sums::AnyOrder } else { Sums::InOrder };
    (extent, weights)
}

/// One build reference per item, in item order, and the items' costs (counted
/// [`SMALL_TREE_COST_SCALE`] times over in small trees).
pub(super) fn references(
    count: usize,
    item_of: impl Fn(usize) -> (Aabb, f32) + Sync,
) -> (Vec<Reference>, Costs) {
    let scale = if count <= SMALL_TREE_ITEMS {
        SMALL_TREE_COST_SCALE
    } else {
        1.0
    };
    items::references(count, item_of, scale)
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
        weights: Weights<'_>,
        may_fork: bool,
    ) -> (Part, Part) {
        let (mid, left_extent, right_extent) = split;
        let (left, right) = refs[start..start + len].split_at_mut(mid);
        let half = |refs: &mut [Reference], start: usize, extent: Extent| Part {
            start,
            len: refs.len(),
            extent,
            depth: depth + 1,
            split: plan(refs, extent, depth + 1, weights),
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
    weights: Weights<'_>,
    may_fork: bool,
) -> ([Part; 4], usize) {
    let count = refs.len();
    let (first, second) = Part::halves(refs, 0, count, split, depth, weights, may_fork);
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
            weights,
            may_fork,
        );
        n += 1;
    }
    (parts, n)
}

/// Disjoint mutable slices of `items` for the given parts, in the parts' order.
fn part_slices<'a, T>(mut items: &'a mut [T], parts: &[Part]) -> Vec<&'a mut [T]> {
    let mut by_start: Vec<usize> = (0..parts.len()).collect();
    by_start.sort_by_key(|&k| parts[k].start);
    let mut slices: Vec<Option<&'a mut [T]>> = parts.iter().map(|_| None).collect();
    let mut consumed = 0;
    for k in by_start {
        let rest = std::mem::take(&mut items);
        let (_, rest) = rest.split_at_mut(parts[k].start - consumed);
        let (mine, rest) = rest.split_at_mut(parts[k].len);
        slices[k] = Some(mine);
        items = rest;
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

/// What every node of one build shares: its items' costs and whether it may fork.
#[derive(Clone, Copy)]
struct Build<'a> {
    weights: Weights<'a>,
    may_fork: bool,
}

/// Gathers the four-wide node over `refs` and writes it to `slot`, its inner children numbered
/// from `first_child`, and its leaves' items to `order` (the final item order, `refs`' range of
/// it). Returns the parts and which of them are inner (`inner[..m]`).
#[allow(clippy::too_many_arguments)]
fn write_node(
    refs: &mut [Reference],
    order: &mut [u32],
    offset: usize,
    split: Split,
    depth: usize,
    slot: &mut MaybeUninit<Node4>,
    first_child: usize,
    build: Build<'_>,
) -> ([Part; 4], [usize; 4], usize) {
    let (parts, n) = gather(refs, split, depth, build.weights, build.may_fork);
    let mut node = Node4::BLANK;
    let mut inner = [0; 4];
    let mut m = 0;
    for (i, part) in parts[..n].iter().enumerate() {
        node.set_box(i, part.extent.bounds.aabb());
        match part.split {
            None => {
                node.set_leaf(i, (offset + part.start) as u32, part.len as u32);
                let range = part.start..part.start + part.len;
                for (o, r) in order[range.clone()].iter_mut().zip(&refs[range]) {
                    *o = build.weights.item(r);
                }
            }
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
/// `split` at binary depth `depth`) to `slot`, its descendants to `region` (whose first slot
/// is node `start`) depth first: its inner children together, then each child's descendants in
/// turn, the layout `Bvh4::from_binary` makes; and its items' final order to `order`. Returns
/// how many slots of `region` it used.
#[allow(clippy::too_many_arguments)]
fn emit_sequential(
    refs: &mut [Reference],
    order: &mut [u32],
    offset: usize,
    split: Split,
    depth: usize,
    slot: &mut MaybeUninit<Node4>,
    region: &mut Slots,
    start: usize,
    weights: Weights<'_>,
) -> usize {
    let build = Build {
        weights,
        may_fork: false,
    };
    let (parts, inner, m) = write_node(refs, order, offset, split, depth, slot, start, build);
    let (children, rest) = region.split_at_mut(m);
    let mut used = 0;
    for (child_slot, &i) in children.iter_mut().zip(&inner[..m]) {
        let part = parts[i];
        if let Some(split) = part.split {
            let range = part.start..part.start + part.len;
            used += emit_sequential(
                &mut refs[range.clone()],
                &mut order[range],
                offset + part.start,
                split,
                part.depth,
                child_slot,
                &mut rest[used..],
                start + m + used,
                weights,
            );
        }
    }
    m + used
}

/// As [`emit_sequential`], building large children in parallel: each inner child's descendants
/// get a room of their own in `region` (see [`room`]), so the nodes land with gaps between the
/// rooms. Returns the used ranges of the node array (first node, count), in order. The pages of
/// `refs` are handed back as each large subtree is done: the nodes grow while the references
/// shrink, so the two are not held whole at once.
#[allow(clippy::too_many_arguments)]
fn emit_parallel(
    refs: &mut [Reference],
    order: &mut [u32],
    offset: usize,
    split: Split,
    depth: usize,
    slot: &mut MaybeUninit<Node4>,
    region: &mut Slots,
    start: usize,
    weights: Weights<'_>,
) -> Vec<(usize, usize)> {
    if refs.len() < PARALLEL_ITEMS {
        let used = emit_sequential(
            refs, order, offset, split, depth, slot, region, start, weights,
        );
        discard_references(refs);
        return vec![(start, used)];
    }
    let build = Build {
        weights,
        may_fork: true,
    };
    let (parts, inner, m) = write_node(refs, order, offset, split, depth, slot, start, build);
    let inner_parts: Vec<Part> = inner[..m].iter().map(|&i| parts[i]).collect();
    let (children, mut rest) = region.split_at_mut(m);
    let mut room_start = start + m;
    let mut tasks = Vec::with_capacity(m);
    for (((refs, order), part), child_slot) in part_slices(&mut *refs, &inner_parts)
        .into_iter()
        .zip(part_slices(order, &inner_parts))
        .zip(&inner_parts)
        .zip(children.iter_mut())
    {
        let (mine, others) = std::mem::take(&mut rest).split_at_mut(room(part.len));
        rest = others;
        tasks.push((refs, order, *part, child_slot, mine, room_start));
        room_start += room(part.len);
    }
    use rayon::prelude::*;
    let below: Vec<Vec<(usize, usize)>> = tasks
        .into_par_iter()
        .map(
            |(refs, order, part, child_slot, region, start)| match part.split {
                Some(split) => emit_parallel(
                    refs,
                    order,
                    offset + part.start,
                    split,
                    part.depth,
                    child_slot,
                    region,
                    start,
                    weights,
                ),
                None => Vec::new(),
            },
        )
        .collect();
    discard_references(refs);
    std::iter::once((start, m))
        .chain(below.into_iter().flatten())
        .collect()
}

/// Hands back the whole pages of references no longer read (their items' order is written).
fn discard_references(refs: &mut [Reference]) {
    // SAFETY: a reference is floats and an integer, for which all-zero bytes are a value; the
    // build reads no reference of a finished subtree again.
    unsafe { crate::memory::discard_pages(refs) }
}

/// The four-wide tree's nodes, item order and (when the root is one leaf) that leaf, over `count`
/// items with bounds and test cost `item_of(i)`; `parallel` allows forking.
fn build_four_wide(
    count: usize,
    item_of: impl Fn(usize) -> (Aabb, f32) + Sync,
    parallel: bool,
) -> (Vec<Node4>, Vec<u32>, Option<(u32, u32)>) {
    if count == 0 {
        return (Vec::new(), Vec::new(), None);
    }
    let (mut refs, costs) = references(count, item_of);
    let (extent, weights) = survey(&refs, &costs);
    let Some(split) = plan(&mut refs, extent, 0, weights) else {
        // A lone leaf, wrapped in one node so traversal has a single shape.
        let mut root = Node4::BLANK;
        root.set_box(0, extent.bounds.aabb());
        root.set_leaf(0, 0, count as u32);
        return (
            vec![root],
            refs.iter().map(|r| weights.item(r)).collect(),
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
    // Filled leaf by leaf (zeroed pages, faulted in as they are written).
    let mut order = vec![0u32; count];
    let ranges = if parallel {
        emit_parallel(
            &mut refs,
            &mut order,
            0,
            split,
            0,
            &mut root[0],
            region,
            1,
            weights,
        )
    } else {
        let used = emit_sequential(
            &mut refs,
            &mut order,
            0,
            split,
            0,
            &mut root[0],
            region,
            1,
            weights,
        );
        vec![(1, used)]
    };
    drop(refs);
    // Close the gaps: (old first node, new first node) of each range.
    let mut moves = Vec::with_capacity(ranges.len() + 1);
    moves.push((0, 0));
    let mut end = 1;
    for (first, len) in ranges {
        slots.copy_within(first..first + len, end);
        moves.push((first, end));
        end += len;
        // The moved nodes land on pages of the gaps, untouched so far: hand back the pages of
        // their old place above the compacted tree at once, not after the last move, or the
        // two copies are resident together (38 MiB more at mount10's peak).
        if first + len > end {
            // SAFETY: slots hold `MaybeUninit` nodes, for which zero bytes are a value; the
            // nodes there were just copied down and nothing reads these slots again.
            unsafe { crate::memory::discard_pages(&mut slots[first.max(end)..first + len]) };
        }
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

/// The bins of one binning pass: each bin's extent, item count and summed test cost.
#[derive(Clone, Copy)]
struct Bins {
    extents: [Extent; BINS],
    counts: [u32; BINS],
    costs: [f32; BINS],
}

impl Bins {
    const EMPTY: Bins = Bins {
        extents: [Extent::EMPTY; BINS],
        counts: [0; BINS],
        costs: [0.0; BINS],
    };

    /// Adds the other set's items (exact for boxes and counts; the costs only under
    /// [`Sums::AnyOrder`], or when the other set's are all zero).
    fn absorb(&mut self, other: &Bins) {
        for b in 0..BINS {
            self.extents[b] = self.extents[b].union(other.extents[b]);
            self.counts[b] += other.counts[b];
            self.costs[b] += other.costs[b];
        }
    }
}

/// Ranges from this many items are binned two bin sets at a time.
const INTERLEAVED_ITEMS: usize = 128;
/// Ranges from this many items are binned in parallel chunks of [`BIN_CHUNK`] (costs summed in
/// any order only).
const PARALLEL_BIN_ITEMS: usize = 128 * 1024;
const BIN_CHUNK: usize = 32 * 1024;

/// One item into its bin (`bin` of its centroid's coordinate `axis`), which is written to
/// `item_bin`; its cost into `costs`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn bin_item(
    extents: &mut [Extent; BINS],
    counts: &mut [u32; BINS],
    costs: &mut [f32; BINS],
    r: &Reference,
    weights: Weights<'_>,
    item_bin: &mut u8,
    axis: usize,
    bin: &impl Fn(f32) -> usize,
) {
    let (min, max) = r.simd();
    let centroid = (min + max) * 0.5;
    let b = bin(centroid[axis]);
    *item_bin = b as u8;
    counts[b] += 1;
    costs[b] += weights.of(r);
    let e = &mut extents[b];
    e.bounds = e.bounds.union(BoxA { min, max });
    e.centroids = e.centroids.grow(centroid);
}

/// Bins `refs` into `out` (empty) by their centroids' coordinate `axis` (`bin` of it), writing
/// each item's bin to `item_bins`. With `pairs`, odd items go to a second bin set, merged at
/// the end, so a run of items in one bin (terrain rows, a mesh in file order) does not wait on
/// its own stores item after item. Their costs go to the second set too under
/// [`Sums::AnyOrder`]; otherwise every cost is added to `out` in item order, so the weights are the
/// bits one sequential pass makes.
#[inline(always)]
fn bin_items(
    refs: &[Reference],
    item_bins: &mut [u8],
    axis: usize,
    bin: impl Fn(f32) -> usize,
    weights: Weights<'_>,
    pairs: bool,
    out: &mut Bins,
) {
    let Bins {
        extents,
        counts,
        costs,
    } = out;
    if !pairs {
        for (r, b) in refs.iter().zip(item_bins.iter_mut()) {
            bin_item(extents, counts, costs, r, weights, b, axis, &bin);
        }
        return;
    }
    let mut other = Bins::EMPTY;
    let any_order = weights.sums == Sums::AnyOrder;
    {
        let Bins {
            extents: other_extents,
            counts: other_counts,
            costs: other_costs,
        } = &mut other;
        let mut pair_refs = refs.chunks_exact(2);
        let mut pair_bins = item_bins.chunks_exact_mut(2);
        for (rs, bs) in (&mut pair_refs).zip(&mut pair_bins) {
            let (b0, b1) = bs.split_at_mut(1);
            bin_item(
                extents, counts, costs, &rs[0], weights, &mut b0[0], axis, &bin,
            );
            let second_costs = if any_order {
                &mut *other_costs
            } else {
                &mut *costs
            };
            bin_item(
                other_extents,
                other_counts,
                second_costs,
                &rs[1],
                weights,
                &mut b1[0],
                axis,
                &bin,
            );
        }
        for (r, b) in pair_refs.remainder().iter().zip(pair_bins.into_remainder()) {
            bin_item(extents, counts, costs, r, weights, b, axis, &bin);
        }
    }
    out.absorb(&other);
}

/// Where to split `refs` (partitioned in place) and the two halves' extents, or None for a leaf:
/// binned SAH over the widest centroid axis, a leaf where splitting does not pay and the items
/// fit, a median split where they do not. `weights` says how the costs may be added up.
pub(super) fn plan(
    refs: &mut [Reference],
    extent: Extent,
    depth: usize,
    weights: Weights<'_>,
) -> Option<(usize, Extent, Extent)> {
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
    let mut binned = Bins::EMPTY;
    if count < PARALLEL_BIN_ITEMS || weights.sums == Sums::InOrder {
        let pairs = count >= INTERLEAVED_ITEMS;
        bin_items(refs, item_bins, axis, bin, weights, pairs, &mut binned);
    } else {
        use rayon::prelude::*;
        binned = refs
            .par_chunks(BIN_CHUNK)
            .zip(item_bins.par_chunks_mut(BIN_CHUNK))
            .map(|(refs, item_bins)| {
                let mut chunk = Bins::EMPTY;
                bin_items(refs, item_bins, axis, bin, weights, true, &mut chunk);
                chunk
            })
            .reduce(
                || Bins::EMPTY,
                |mut a, b| {
                    a.absorb(&b);
                    a
                },
            );
    }
    let bins = &binned.extents;
    let bin_counts = &binned.counts;
    let bin_costs = &binned.costs;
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
    let mut current = Held::load(&refs[0]);
    let mut position = 0;
    while i < j {
        let left = item_bins[position] < split;
        let target = if left { i } else { j - 1 };
        i += left as usize;
        j -= !left as usize;
        // After the last item this may be one past the end: any item does, it is not used.
        let next = if left { i } else { j }.min(count - 1);
        let item = Held::load(&refs[next]);
        current.store(&mut refs[target]);
        current = item;
        position = next;
    }
    // The halves' extents from the occupied bins (an empty bin's union is the identity).
    let merge = |side: &[usize]| side.iter().fold(Extent::EMPTY, |a, &b| a.union(bins[b]));
    let left_bins = occupied.partition_point(|&b| b < best_split);
    let (left, right) = occupied.split_at(left_bins);
    Some((i, merge(left), merge(right)))
}

impl Bvh4 {
    /// Builds over `count` items whose bounds `bounds_of(i)` gives: the binned SAH tree, built
    /// four-wide directly (no binary tree is kept), node for node the tree the binary reference
    /// build collapses to.
    pub fn build_with(count: usize, bounds_of: impl Fn(usize) -> Aabb + Sync) -> Bvh4 {
        Bvh4::build_with_costs(count, |i| (bounds_of(i), 1.0))
    }

    /// As [`Bvh4::build_with`] for items whose tests cost differently: `item_of(i)` gives the
    /// bounds and the cost of one ray test, relative to a triangle's (and to one traversal
    /// step). Cheap items share leaves where a node per item would cost more than it saves.
    pub fn build_with_costs(count: usize, item_of: impl Fn(usize) -> (Aabb, f32) + Sync) -> Bvh4 {
        let (nodes, order, root_leaf) = build_four_wide(count, item_of, true);
        Bvh4 {
            nodes,
            order,
            root_leaf,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::reference::{assert_same_tree, Bvh};
    use super::*;
    use crate::rng::Rng;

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
            word: u32,
        ) {
            let r = Reference { min: Vec3::from(min), max: Vec3::from(max), word };
            let (a, b) = r.simd();
            let bits = |v: Vec3| v.to_array().map(f32::to_bits);
            proptest::prop_assert_eq!(bits(Vec3::from(a)), bits(r.min));
            proptest::prop_assert_eq!(bits(Vec3::from(b)), bits(r.max));
        }
    }

    /// Triangles of three meshes: a UV sphere, a wavy grid (terrain-like, many thin boxes) and a
    /// soup of random small triangles.
    fn meshes() -> Vec<Vec<Aabb>> {
        let tri_bounds = |a: Vec3, b: Vec3, c: Vec3| Aabb::new(a.min(b).min(c), a.max(b).max(c));
        let mut sphere = Vec::new();
        let (rings, segments) = (120, 240);
        let point = |i: usize, j: usize| {
            let theta = std::f32::consts::PI * i as f32 / rings as f32;
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ) * 5.0
        };
        for i in 0..rings {
            for j in 0..segments {
                sphere.push(tri_bounds(
                    point(i, j),
                    point(i + 1, j),
                    point(i + 1, j + 1),
                ));
                sphere.push(tri_bounds(
                    point(i, j),
                    point(i + 1, j + 1),
                    point(i, j + 1),
                ));
            }
        }
        let mut grid = Vec::new();
        let height = |x: usize, z: usize| {
            let (x, z) = (x as f32 * 0.1, z as f32 * 0.1);
            Vec3::new(x, (x * 1.3).sin() * (z * 0.7).cos() * 2.0, z)
        };
        for x in 0..150 {
            for z in 0..150 {
                grid.push(tri_bounds(height(x, z), height(x + 1, z), height(x, z + 1)));
                grid.push(tri_bounds(
                    height(x + 1, z),
                    height(x + 1, z + 1),
                    height(x, z + 1),
                ));
            }
        }
        let mut rng = Rng::new(5, 5);
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        let soup = (0..40_000)
            .map(|_| {
                let a = v() * 100.0;
                tri_bounds(a, a + v(), a + v())
            })
            .collect();
        vec![sphere, grid, soup]
    }

    /// Bins the plain way, one item after another into one set: the sums the planner must
    /// reproduce bit for bit however it splits the pass.
    fn bins_one_by_one(
        refs: &[Reference],
        weights: Weights<'_>,
        axis: usize,
        bin: impl Fn(f32) -> usize,
    ) -> Bins {
        let mut bins = Bins::EMPTY;
        for r in refs {
            let c = r.centroid();
            let b = bin(c[axis]);
            bins.counts[b] += 1;
            bins.costs[b] += weights.of(r);
            let e = &mut bins.extents[b];
            e.bounds = e.bounds.union(BoxA {
                min: r.min.into(),
                max: r.max.into(),
            });
            e.centroids = e.centroids.grow(c.into());
        }
        bins
    }

    fn same_bins(a: &Bins, b: &Bins) -> bool {
        let bits = |x: &Bins| {
            let mut v: Vec<u32> = Vec::new();
            for e in &x.extents {
                for p in [e.bounds.min, e.bounds.max, e.centroids.min, e.centroids.max] {
                    v.extend(p.to_array().map(f32::to_bits));
                }
            }
            v.extend(x.costs.map(f32::to_bits));
            v.extend(x.counts);
            v
        };
        bits(a) == bits(b)
    }

    /// Random small boxes in a unit cube, each with a cost from `costs`.
    fn random_items(n: usize, costs: &[f32], seed: u64) -> Vec<(Aabb, f32)> {
        let mut rng = Rng::new(seed, 3);
        (0..n)
            .map(|i| {
                let p = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
                let e = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 0.01;
                (Aabb::new(p, p + e), costs[i % costs.len()])
            })
            .collect()
    }

    #[test]
    fn binning_in_sets_and_chunks_sums_as_one_pass_does() {
        // Integer costs: any order (four sets, parallel chunks); a third: in item order.
        for (costs, sums) in [
            (&[1.0f32, 2.0, 8.0][..], Sums::AnyOrder),
            (&[1.0 / 3.0, 1.0, 2.0][..], Sums::InOrder),
        ] {
            let items = random_items(3 * PARALLEL_BIN_ITEMS, costs, 9);
            let (refs, costs) = references(items.len(), |i| items[i]);
            let (extent, weights) = survey(&refs, &costs);
            assert_eq!(weights.sums, sums);
            let (low, size) = (extent.centroids.min.x, extent.centroids.max.x);
            let scale = BINS as f32 / (size - low);
            let bin = |p: f32| bin_index(p, low, scale);
            for len in [1, 3, 63, 64, 67, 1000, refs.len()] {
                let refs = &refs[..len];
                let expected = bins_one_by_one(refs, weights, 0, bin);
                let expected_bins: Vec<u8> =
                    refs.iter().map(|r| bin(r.centroid().x) as u8).collect();
                for pairs in [false, true] {
                    let mut item_bins = vec![0u8; len];
                    let mut binned = Bins::EMPTY;
                    bin_items(refs, &mut item_bins, 0, bin, weights, pairs, &mut binned);
                    assert_eq!(item_bins, expected_bins, "{len}");
                    assert!(same_bins(&binned, &expected), "{len} items, pairs {pairs}");
                }
                if sums == Sums::AnyOrder {
                    // In chunks, as the planner bins large ranges in parallel.
                    let mut item_bins = vec![0u8; len];
                    let mut all = Bins::EMPTY;
                    for (refs, item_bins) in refs.chunks(1000).zip(item_bins.chunks_mut(1000)) {
                        let mut chunk = Bins::EMPTY;
                        bin_items(refs, item_bins, 0, bin, weights, true, &mut chunk);
                        all.absorb(&chunk);
                    }
                    assert!(same_bins(&all, &expected), "{len} items in chunks");
                }
            }
        }
        // A fractional total beyond 2^24 is summed in order too.
        let (refs, costs) = references(4, |_| (Aabb::new(Vec3::ZERO, Vec3::ONE), 1.0e7));
        assert_eq!(survey(&refs, &costs).1.sums, Sums::InOrder);
    }

    #[test]
    fn tree_is_the_same_on_any_number_of_threads() {
        // Above the size whose root is binned in parallel chunks, integer and fractional
        // costs: the tree must not depend on the pool the build runs on.
        // And more distinct costs than a reference's class bits name (a cost per item).
        let many: Vec<f32> = (1..=items::CLASSES + 8).map(|k| k as f32 * 0.5).collect();
        for costs in [&[1.0f32][..], &[1.0, 2.0], &[1.0 / 3.0], &many] {
            let items = random_items(2 * PARALLEL_BIN_ITEMS + 1234, costs, 4);
            let on = |threads: usize| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| Bvh4::build_with_costs(items.len(), |i| items[i]))
            };
            let one = on(1);
            for threads in [2, 3] {
                assert_same_tree(&on(threads), &one);
            }
            let (nodes, order, root_leaf) = build_four_wide(items.len(), |i| items[i], false);
            let sequential = Bvh4 {
                nodes,
                order,
                root_leaf,
            };
            assert_same_tree(&sequential, &one);
            // Every item once in the leaf order.
            let mut seen = one.order.clone();
            seen.sort_unstable();
            assert!(seen.iter().enumerate().all(|(k, &i)| i as usize == k));
        }
    }

    #[test]
    fn direct_build_is_the_collapsed_full_binned_build() {
        // Above the size where the build forks, sequential and parallel; the pieces built in
        // parallel must land exactly where the depth-first layout puts them.
        for (k, bounds) in meshes().iter().enumerate() {
            assert!(bounds.len() > 2 * PARALLEL_ITEMS, "mesh {k}");
            let collapsed = Bvh4::from_binary(Bvh::build(bounds));
            let wide = Bvh4::build_with(bounds.len(), |i| bounds[i]);
            assert_same_tree(&wide, &collapsed);
            let (nodes, order, root_leaf) =
                build_four_wide(bounds.len(), |i| (bounds[i], 1.0), false);
            let sequential = Bvh4 {
                nodes,
                order,
                root_leaf,
            };
            assert_same_tree(&sequential, &collapsed);
            // Tree quality: the SAH cost of the new tree against the full binned build's (the
            // same tree, so equal up to rounding in the sum; 1e-5 relative stated).
            let (new, full) = (wide.sah_cost(), collapsed.sah_cost());
            assert!(
                (new - full).abs() <= 1e-5 * full,
                "mesh {k}: {new} vs {full}"
            );
            // And the cost counts what it should: more than one root visit plus one test.
            assert!(new > 2.0, "mesh {k}: {new}");
        }
    }
}
