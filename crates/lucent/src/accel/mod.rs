//! Acceleration: the scene's primitives reordered for a BVH over the bounded ones, with unbounded
//! primitives (infinite planes) tested separately so they cannot ruin the hierarchy.

mod build;
pub mod bvh4;
pub mod bvh8;
mod items;
mod lanes;
mod leaves;
mod packet;

pub use bvh4::Bvh4;

use crate::geometry::Ray;
use crate::shape::{LocalHit, RayShear, Shape, TriangleRows};
use crate::stats::RayStats;

/// The closest hit: a small `Copy` record (distance, primitive, local coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    /// The slot in [`Accel::shapes`].
    pub primitive: u32,
    /// The part of a compound primitive (the shape inside an instance); 0 otherwise.
    pub part: u32,
    pub u: f32,
    pub v: f32,
}

impl Hit {
    /// The hit `local` on the primitive in slot `primitive`.
    #[inline(always)]
    pub fn on(primitive: u32, local: LocalHit) -> Hit {
        Hit {
            t: local.t,
            primitive,
            part: local.part,
            u: local.u,
            v: local.v,
        }
    }

    pub fn local(&self) -> LocalHit {
        LocalHit {
            t: self.t,
            u: self.u,
            v: self.v,
            part: self.part,
        }
    }
}

/// The shears of a packet's rays, each made when a triangle test of its lane first needs it:
/// most packets of a sparse scene miss every leaf (tetra's eye rays miss four times in five),
/// and eight shears are a division and a permutation each.
struct LaneShears<const N: usize> {
    shears: [Option<RayShear>; N],
    has_triangles: bool,
}

impl<const N: usize> LaneShears<N> {
    /// Lane `lane`'s shear (its ray `ray`: the direction is the lane's, only the range shrinks).
    #[inline(always)]
    fn of(&mut self, lane: usize, ray: &Ray) -> &RayShear {
        let has_triangles = self.has_triangles;
        self.shears[lane].get_or_insert_with(|| {
            if has_triangles {
                RayShear::new(ray.direction)
            } else {
                RayShear::IDENTITY
            }
        })
    }
}

#[derive(Debug)]
pub struct Accel {
    /// Bounded shapes in BVH leaf order, then unbounded ones: one slot per reference, so a
    /// cone the tree bounds by several boxes ([`Shape::bvh_pieces`]) has a copy in each.
    shapes: Vec<Shape>,
    /// For each entry of `shapes`, its index in the scene (file order). Empty when the caller's
    /// per-shape arrays were put in slot order with the shapes
    /// ([`Accel::from_shapes_in_slot_order`]): slot k is then the scene's shape k.
    scene_index: Vec<u32>,
    /// The tree as built; its nodes are dropped once the eight-wide copy exists.
    bvh: Bvh4,
    /// The same leaves eight-wide, for every walk where the CPU has AVX (single rays and
    /// packets); None without AVX and FMA and for a tree that is one leaf.
    bvh8: Option<bvh8::Bvh8>,
    /// Nodes of the four-wide tree as built (the render statistics report it).
    node_count: usize,
    bounded: usize,
    /// The scene's shapes, each counted once.
    primitives: usize,
    /// Some shape is a triangle, so rays need their shear.
    has_triangles: bool,
    /// Some leaf of the eight-wide tree holds four or more triangles only, which shadow rays
    /// test four at a time; without one their walk has no test of the leaf's kind.
    triangle_blocks: bool,
    /// A small tree's leaves of triangles ([`leaves::TRIANGLE_ROWS`]) by blocks of four, their
    /// vertices by coordinate, as the four-at-a-time tests take them: 144 bytes a block saves
    /// each test the gather from four shapes. Large trees keep none (their memory counts).
    triangle_rows: Vec<TriangleRows>,
    /// For each slot that starts such a block, its index in `triangle_rows` (else unused).
    row_blocks: Vec<u32>,
}

/// What tagging the eight-wide tree's leaves gives ([`Accel::tag_leaf_kinds`]).
struct LeafTags {
    triangle_blocks: bool,
    triangle_rows: Vec<TriangleRows>,
    row_blocks: Vec<u32>,
}

impl LeafTags {
    const NONE: LeafTags = LeafTags {
        triangle_blocks: false,
        triangle_rows: Vec::new(),
        row_blocks: Vec::new(),
    };

    /// The rows of the leaf of triangles `first..first + count` by blocks of four from its
    /// first slot, a last short block's last triangle repeated as the tests' lanes are.
    fn keep_rows(&mut self, shapes: &[Shape], first: u32, count: u32) {
        if self.row_blocks.is_empty() {
            self.row_blocks = vec![u32::MAX; shapes.len()];
        }
        let triangle = |slot: u32| match shapes.get(slot as usize) {
            Some(Shape::Triangle(t)) => Some(t),
            _ => None,
        };
        let end = first + count;
        for start in (first..end).step_by(4) {
            let last = (start + 3).min(end - 1);
            let lane = |k: u32| triangle((start + k).min(last));
            let (Some(a), Some(b), Some(c), Some(d)) = (lane(0), lane(1), lane(2), lane(3)) else {
                continue;
            };
            if let Some(entry) = self.row_blocks.get_mut(start as usize) {
                *entry = self.triangle_rows.len() as u32;
                self.triangle_rows.push(TriangleRows::of([a, b, c, d]));
            }
        }
    }
}

/// Reorders `items` so that `items[k]` becomes the old `items[source[k]]`, in place (no second
/// copy of the items). Following the permutation's cycles directly chases random indices
/// through arrays far larger than the cache: 0.26 s for mount10's 2.1 million shapes, one
/// cache miss after another. Instead each item carries its destination and they are sorted by
/// it, radix fashion: one in-place pass deals the items into at most 256 buckets of
/// consecutive destinations (few, sequentially filled places to write, so the caches hold
/// them), then each bucket, small enough for the cache, is put in order on its own, the
/// buckets in parallel.
///
/// # Panics
/// If `source` is not a permutation of `0..items.len()`.
pub fn permute_in_place<T: Send>(items: &mut [T], source: &[u32]) {
    use rayon::prelude::*;
    let n = items.len();
    assert_eq!(source.len(), n, "the permutation's length");
    let mut destination = vec![u32::MAX; n];
    for (k, &from) in source.iter().enumerate() {
        let slot = destination.get_mut(from as usize);
        assert!(
            slot.as_ref().is_some_and(|d| **d == u32::MAX),
            "source is not a permutation"
        );
        if let Some(slot) = slot {
            *slot = k as u32;
        }
    }
    // Destinations are exactly 0..n, so bucket b is the range b << shift .. (b + 1) << shift.
    let bits = usize::BITS - n.saturating_sub(1).leading_zeros();
    let shift = bits.saturating_sub(8);
    let bucket_len = 1usize << shift;
    let buckets = n.div_ceil(bucket_len);
    // American flag pass: each swap puts one item into its bucket for good.
    let mut next: Vec<usize> = (0..buckets).map(|b| b * bucket_len).collect();
    for b in 0..buckets {
        let end = ((b + 1) * bucket_len).min(n);
        while next[b] < end {
            let i = next[b];
            let c = (destination[i] >> shift) as usize;
            if c == b {
                next[b] += 1;
            } else {
                let j = next[c];
                items.swap(i, j);
                destination.swap(i, j);
                next[c] += 1;
            }
        }
    }
    // Within a bucket: swap each item straight to its place.
    items
        .par_chunks_mut(bucket_len)
        .zip(destination.par_chunks_mut(bucket_len))
        .enumerate()
        .for_each(|(b, (items, destination))| {
            let first = b * bucket_len;
            for i in 0..items.len() {
                loop {
                    let d = destination[i] as usize - first;
                    if d == i {
                        break;
                    }
                    items.swap(i, d);
                    destination.swap(i, d);
                }
            }
        });
}

/// Peak bytes the BVH build needs per bounded primitive beyond the shapes themselves: the build
/// references, the 4-wide tree (about one node per two items, plus touched pages of the rooms its
/// parallel parts are built in), the leaf orders and the partition of bounded and unbounded shapes.
pub const BUILD_BYTES_PER_PRIMITIVE: usize = build::BUILD_REFERENCE_BYTES
    + std::mem::size_of::<bvh4::Node4>() * 3 / 4
    + 6 * std::mem::size_of::<u32>();

/// The weight of a triangle's test, relative to a node visit, in the SAH of a tree whose single
/// rays test leaves of triangles four at a time (`leaves.rs`): larger leaves, fewer nodes. A
/// small tree's costs count four times over as well ([`build::SMALL_TREE_ITEMS`]), and its
/// triangles weigh [`SMALL_TREE_BLOCK_SCALE`] of this, so there a triangle weighs half a
/// visit (docs/performance.md).
pub const TRIANGLE_BLOCK_COST: f32 = 0.25;

/// In a small tree, whose leaves of triangles keep their rows ([`leaves::TRIANGLE_ROWS`]), a
/// block's test costs less again: its triangles weigh half of [`TRIANGLE_BLOCK_COST`] (a
/// quarter cost teapot 5% more instructions; docs/performance.md).
const SMALL_TREE_BLOCK_SCALE: f32 = 0.5;

/// The least share of the items' total box area (half) that splitting cones must save
/// ([`Accel::from_shapes`]); less is not worth the build time of the extra references.
const SPLIT_SAVING: f64 = 0.1;

impl Accel {
    /// Builds over a copy of the scene's shapes.
    pub fn build(scene_shapes: &[Shape]) -> Accel {
        Accel::from_shapes(scene_shapes.to_vec())
    }

    /// Whether the tree of `shapes` shapes is small to build: its memory is small beside the
    /// film's, and its build takes a few milliseconds, forking only its top levels.
    pub fn is_small_build(shapes: usize) -> bool {
        shapes < build::SMALL_BUILD_ITEMS
    }

    /// Builds over `scene_shapes`, reordering them in place (no copy of the geometry).
    pub fn from_shapes(scene_shapes: Vec<Shape>) -> Accel {
        Accel::from_shapes_weighing(scene_shapes, TRIANGLE_BLOCK_COST, true, |_| false)
    }

    /// [`Accel::from_shapes`] for a caller that owns every per-shape array of its scene (the
    /// one-shot render). When each shape has one slot, `follow(source)` is called with the
    /// shapes' new order (slot k holds the shape that was at `source[k]`) to put those arrays
    /// in the same order ([`permute_in_place`] does it); if it says it did, no scene index is
    /// kept: slot k is then shape k of the scene as reordered ([`Accel::scene_index`] is the
    /// identity), which saves the index's 4 bytes per primitive through the render. Otherwise
    /// (a shape split into several slots, or `follow` false) the index is kept, as
    /// [`Accel::from_shapes`] keeps it; [`Accel::scene_index`] answers either way.
    pub fn from_shapes_in_slot_order(
        scene_shapes: Vec<Shape>,
        follow: impl FnOnce(&[u32]) -> bool,
    ) -> Accel {
        Accel::from_shapes_weighing(scene_shapes, TRIANGLE_BLOCK_COST, true, follow)
    }

    /// [`Accel::from_shapes`], the triangles weighed at `block_cost` of a test
    /// where their leaves will be tested four at a time, with an eight-wide copy of the tree
    /// where the CPU has AVX unless `eight_wide` is false (benchmarks); `follow` as in
    /// [`Accel::from_shapes_in_slot_order`].
    fn from_shapes_weighing(
        scene_shapes: Vec<Shape>,
        block_cost: f32,
        eight_wide: bool,
        follow: impl FnOnce(&[u32]) -> bool,
    ) -> Accel {
        let in_tree = |s: &Shape| s.is_bounded() && s.bounds().is_finite();
        // Usually every shape is bounded: the tree's items are then the shapes themselves, and
        // no index of the bounded ones is built (2.4 MB held through balls6's build).
        // In parallel: each test computes the shape's bounds, a pass over every shape.
        let all_bounded = {
            use rayon::prelude::*;
            scene_shapes.par_iter().with_min_len(4096).all(in_tree)
        };
        let (bounded, unbounded): (Vec<u32>, Vec<u32>) = if all_bounded {
            (Vec::new(), Vec::new())
        } else {
            (0..scene_shapes.len() as u32).partition(|&i| in_tree(&scene_shapes[i as usize]))
        };
        let item = |k: usize| if all_bounded { k } else { bounded[k] as usize };
        let in_bvh = if all_bounded {
            scene_shapes.len()
        } else {
            bounded.len()
        };
        let pieces = Self::pieces(&scene_shapes, in_bvh, item);
        // Where single rays test a leaf's triangles four at a time (an eight-wide tree, built
        // with AVX), a triangle costs less than a test.
        let triangle_cost = if !bvh8::has_avx_fma() {
            1.0
        } else if Self::is_small_tree(in_bvh) {
            block_cost * SMALL_TREE_BLOCK_SCALE
        } else {
            block_cost
        };
        let test_cost = |shape: &Shape| match shape {
            Shape::Triangle(_) => shape.test_cost() * triangle_cost,
            _ => shape.test_cost(),
        };
        let (bvh, scene_index, shapes) = if pieces.is_empty() {
            let mut bvh = Bvh4::build_with_costs(in_bvh, |k| {
                let shape = &scene_shapes[item(k)];
                (shape.bounds(), test_cost(shape))
            });
            // The leaf order is needed only here, where the shapes are put in it; kept, it would
            // repeat `scene_index` through the render.
            let order = std::mem::take(&mut bvh.order);
            let mut scene_index: Vec<u32> = if all_bounded {
                order
            } else {
                order.iter().map(|&k| bounded[k as usize]).collect()
            };
            scene_index.extend_from_slice(&unbounded);
            let mut shapes = scene_shapes;
            permute_in_place(&mut shapes, &scene_index);
            // Here, before the eight-wide copy exists, a permutation's 4-byte scratch adds
            // nothing to the peak.
            if follow(&scene_index) {
                scene_index = Vec::new();
            }
            (bvh, scene_index, shapes)
        } else {
            // One reference (item, piece, of pieces) per box the tree holds.
            let references: Vec<(u32, u8, u8)> = pieces
                .iter()
                .enumerate()
                .flat_map(|(k, &count)| (0..count).map(move |piece| (k as u32, piece, count)))
                .collect();
            let mut bvh = Bvh4::build_with_costs(references.len(), |r| {
                let (k, piece, count) = references[r];
                let shape = &scene_shapes[item(k as usize)];
                (
                    shape.piece_bounds(count as usize, piece as usize),
                    test_cost(shape),
                )
            });
            let order = std::mem::take(&mut bvh.order);
            let mut scene_index: Vec<u32> = order
                .iter()
                .map(|&r| item(references[r as usize].0 as usize) as u32)
                .collect();
            scene_index.extend_from_slice(&unbounded);
            // A slot per reference: cones (no heap) are copied for each of their pieces, the
            // other shapes moved to their one slot.
            let mut source: Vec<Option<Shape>> = scene_shapes.into_iter().map(Some).collect();
            let shapes = scene_index
                .iter()
                .map(|&i| {
                    let shape = &mut source[i as usize];
                    let placed = if let Some(Shape::Cone(cone)) = shape {
                        Some(Shape::Cone(cone.clone()))
                    } else {
                        shape.take()
                    };
                    placed.expect("a shape that is not split has one slot")
                })
                .collect();
            (bvh, scene_index, shapes)
        };
        let has_triangles = shapes.iter().any(|s| matches!(s, Shape::Triangle(_)));
        let mut bvh = bvh;
        let mut bvh8 = if eight_wide {
            bvh8::Bvh8::from_bvh4(&bvh)
        } else {
            None
        };
        let node_count = bvh.nodes.len();
        let mut tags = LeafTags::NONE;
        if let Some(eight) = &mut bvh8 {
            tags = Self::tag_leaf_kinds(eight, &shapes, (true, Self::is_small_tree(in_bvh)));
            // Every walk takes the eight-wide tree where there is one, so the four-wide tree's
            // nodes go (about 12 bytes a primitive).
            bvh.nodes = Vec::new();
        }
        Accel {
            bounded: shapes.len() - unbounded.len(),
            primitives: in_bvh + unbounded.len(),
            shapes,
            scene_index,
            bvh,
            bvh8,
            node_count,
            has_triangles,
            triangle_blocks: tags.triangle_blocks,
            triangle_rows: tags.triangle_rows,
            row_blocks: tags.row_blocks,
        }
    }

    /// How many boxes the tree bounds each of its `in_bvh` items by ([`Shape::bvh_pieces`]),
    /// or nothing when every item is one box (the usual case, which builds as before). Split
    /// only when the pieces cut the items' total box area by [`SPLIT_SAVING`] at least: the
    /// area a random ray line meets is what its tests cost, and each extra reference costs
    /// build time. The extra references come to at most one per item.
    fn pieces(scene_shapes: &[Shape], in_bvh: usize, item: impl Fn(usize) -> usize) -> Vec<u8> {
        use rayon::prelude::*;
        let has_cones = scene_shapes
            .par_iter()
            .with_min_len(4096)
            .any(|s| matches!(s, Shape::Cone(_)));
        if !has_cones {
            return Vec::new();
        }
        let mut extra = 0usize;
        let (mut total, mut saved) = (0.0f64, 0.0f64);
        let pieces: Vec<u8> = (0..in_bvh)
            .map(|k| {
                let shape = &scene_shapes[item(k)];
                total += shape.bounds().half_area() as f64;
                let (wanted, saves) = shape.bvh_pieces();
                let count = wanted
                    .clamp(1, u8::MAX as usize)
                    .min(1 + in_bvh.saturating_sub(extra));
                if count > 1 {
                    saved += saves as f64;
                }
                extra += count - 1;
                count as u8
            })
            .collect();
        if extra == 0 || !(saved >= SPLIT_SAVING * total) {
            return Vec::new();
        }
        pieces
    }

    /// For benchmarks (`lucent-rays --variants`): [`Accel::from_shapes`] with single rays on
    /// the four-wide tree (`eight_wide` false: no eight-wide copy), or on the eight-wide one
    /// with every leaf tested shape by shape (`four_at_a_time` false), and a large tree's
    /// triangles weighed at `triangle_cost` of a test in the build ([`TRIANGLE_BLOCK_COST`] by
    /// default). The hits are the same, up to the choice between hits at equal distances.
    #[doc(hidden)]
    pub fn for_benchmark(
        scene_shapes: Vec<Shape>,
        eight_wide: bool,
        four_at_a_time: bool,
        triangle_cost: f32,
    ) -> Accel {
        let mut accel =
            Accel::from_shapes_weighing(scene_shapes, triangle_cost, eight_wide, |_| false);
        if let Some(eight) = &mut accel.bvh8 {
            let small =
                Self::is_small_tree(accel.primitives - (accel.shapes.len() - accel.bounded));
            let tags = Self::tag_leaf_kinds(eight, &accel.shapes, (four_at_a_time, small));
            accel.triangle_blocks = tags.triangle_blocks;
            accel.triangle_rows = tags.triangle_rows;
            accel.row_blocks = tags.row_blocks;
        }
        accel
    }

    /// A tree of `items` bounded items is small: its triangles weigh less in the build
    /// ([`SMALL_TREE_BLOCK_SCALE`]) and its leaves of triangles keep their rows.
    fn is_small_tree(items: usize) -> bool {
        items <= build::SMALL_TREE_ITEMS
    }

    /// Tags the eight-wide tree's leaves with their kinds ([`Accel::leaf_kind`]; all mixed
    /// unless `four_at_a_time`), says whether a leaf is one that shadow rays test in blocks of
    /// four triangles, and where `keep_rows` (a small tree) keeps its leaves of triangles by
    /// coordinate ([`leaves::TRIANGLE_ROWS`]).
    fn tag_leaf_kinds(
        eight: &mut bvh8::Bvh8,
        shapes: &[Shape],
        (four_at_a_time, keep_rows): (bool, bool),
    ) -> LeafTags {
        let mut tags = LeafTags::NONE;
        eight.tag_leaves(|first, count| {
            let mut kind = if four_at_a_time {
                Self::leaf_kind(shapes, first, count)
            } else {
                leaves::MIXED
            };
            tags.triangle_blocks |= kind == leaves::TRIANGLES && count >= leaves::SHADOW_BLOCK;
            if kind == leaves::TRIANGLES && keep_rows {
                kind = leaves::TRIANGLE_ROWS;
                tags.keep_rows(shapes, first, count);
            }
            kind
        });
        tags
    }

    /// The scene's shapes back in scene order, each once (a split shape has several slots).
    pub fn into_scene_shapes(self) -> Vec<Shape> {
        if self.scene_index.is_empty() {
            // Slot order is the scene's ([`Accel::from_shapes_in_slot_order`]).
            return self.shapes;
        }
        let mut indexed: Vec<(u32, Shape)> =
            self.scene_index.into_iter().zip(self.shapes).collect();
        indexed.sort_by_key(|(index, _)| *index);
        indexed.dedup_by_key(|(index, _)| *index);
        indexed.into_iter().map(|(_, shape)| shape).collect()
    }

    /// Bytes held by the structure and its shapes (theirs included), for the memory estimate.
    pub(crate) fn heap_bytes(&self, seen: &mut crate::shape::SeenGroups) -> usize {
        use std::mem::size_of_val;
        size_of_val(self.shapes.as_slice())
            + size_of_val(self.scene_index.as_slice())
            + size_of_val(self.bvh.nodes.as_slice())
            + self
                .bvh8
                .as_ref()
                .map_or(0, |b| size_of_val(b.nodes.as_slice()))
            + size_of_val(self.triangle_rows.as_slice())
            + size_of_val(self.row_blocks.as_slice())
            + self
                .shapes
                .iter()
                .map(|s| s.heap_bytes(seen))
                .sum::<usize>()
    }

    pub fn len(&self) -> usize {
        self.primitives
    }

    /// Frees the trees and the array of shapes but not what each shape holds on the heap (a
    /// smooth triangle's attribute block, a transform's box), for a process about to exit,
    /// which returns those at once: freeing teapot40's 103,680 attribute blocks one by one
    /// took 20 million instructions after its render.
    pub(crate) fn free_leaving_shape_heaps(self) {
        let Accel { shapes, .. } = self;
        shapes.into_iter().for_each(std::mem::forget);
    }

    /// The shapes by slot (a [`Hit`]'s `primitive`): bounded ones in BVH leaf order, then the
    /// unbounded; a shape split into several boxes has a slot for each.
    #[inline(always)]
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// For each slot of [`Accel::shapes`], its shape's index in the scene (file order); empty
    /// when built by [`Accel::from_shapes_in_slot_order`] with the scene's columns reordered
    /// (read [`Accel::scene_index`], which answers for both).
    #[inline(always)]
    pub fn scene_indices(&self) -> &[u32] {
        &self.scene_index
    }

    /// The scene index of the shape in `slot`: an index into the scene's per-shape arrays.
    #[inline(always)]
    pub fn scene_index(&self, slot: usize) -> usize {
        if self.scene_index.is_empty() {
            slot
        } else {
            self.scene_index[slot] as usize
        }
    }

    /// Nodes of the four-wide tree (the size the render statistics report).
    pub fn node_count(&self) -> usize {
        self.node_count
    }

    /// Calls `visit(slot, shape)` for every bounded shape in a leaf whose box the ray's range
    /// meets, in traversal order: for callers that want every crossing, not the closest (a
    /// mesh's spans for CSG). Unbounded shapes are not visited.
    #[inline]
    pub fn visit_candidates(&self, ray: &Ray, mut visit: impl FnMut(u32, &Shape)) {
        let mut each = |slot: u32, _: &Ray| {
            visit(slot, &self.shapes[slot as usize]);
            false
        };
        let stats = &mut RayStats::default();
        match &self.bvh8 {
            Some(eight) => eight.first_accepted(ray, stats, each),
            None => self.bvh.first_accepted(ray, stats, &mut each),
        };
    }

    pub fn is_empty(&self) -> bool {
        self.primitives == 0
    }

    #[inline(always)]
    fn shear(&self, ray: &Ray) -> RayShear {
        if self.has_triangles {
            RayShear::new(ray.direction)
        } else {
            RayShear::IDENTITY
        }
    }

    /// Closest hit within the ray's range.
    #[inline]
    pub fn intersect(&self, ray: &Ray, stats: &mut RayStats) -> Option<Hit> {
        let mut r = *ray;
        // The shear is per ray, not per triangle: computed once here.
        let shear = self.shear(ray);
        // Inlined by force in each walk: one closure shared by both became a call per test.
        let found = match &self.bvh8 {
            Some(eight) => eight.closest_in_leaves(
                &mut r,
                stats,
                #[inline(always)]
                |first, count, kind, ray, hits| {
                    self.closest_in_leaf(first, count, kind, ray, &shear, hits)
                },
            ),
            None => self.bvh.closest(
                &mut r,
                stats,
                #[inline(always)]
                |slot, ray| self.hit_sheared(slot, ray, &shear),
            ),
        };
        let mut best = found.map(|(slot, h)| Hit::on(slot, h));
        self.closest_unbounded(&mut r, &mut best, stats);
        best
    }

    /// The unbounded shapes (outside the BVH) after the traversal: a nearer hit replaces `best`
    /// and shortens the ray.
    #[inline(always)]
    fn closest_unbounded(&self, ray: &mut Ray, best: &mut Option<Hit>, stats: &mut RayStats) {
        for slot in self.bounded..self.shapes.len() {
            stats.intersection_tests += 1;
            if let Some(h) = self.shapes[slot].intersect(ray) {
                stats.intersection_hits += 1;
                ray.t_max = h.t;
                *best = Some(Hit::on(slot as u32, h));
            }
        }
    }

    /// Closest hits of up to four rays (the lanes of `active`; the others are None), traversed
    /// together: for coherent rays, the eye rays of neighbouring pixels. Each lane's hit is
    /// [`Accel::intersect`]'s for its ray, up to the choice between hits at exactly equal
    /// distances.
    pub fn intersect4(
        &self,
        rays: &[Ray; 4],
        active: u32,
        stats: &mut RayStats,
    ) -> [Option<Hit>; 4] {
        self.intersect_packet(rays, active, stats, |r, stats, shears| match &self.bvh8 {
            Some(eight) => eight.closest4(
                r,
                active,
                stats,
                #[inline(always)]
                |slot, lane, ray| self.hit_sheared(slot, ray, shears.of(lane, ray)),
            ),
            None => self.bvh.closest4(
                r,
                active,
                stats,
                #[inline(always)]
                |slot, lane, ray| self.hit_sheared(slot, ray, shears.of(lane, ray)),
            ),
        })
    }

    /// [`Accel::intersect4`] for eight rays (the eye rays of a 4 x 2 block of pixels).
    pub fn intersect8(
        &self,
        rays: &[Ray; 8],
        active: u32,
        stats: &mut RayStats,
    ) -> [Option<Hit>; 8] {
        // Where there is an eight-wide tree, it is the only one (the CPU has AVX).
        #[cfg(target_arch = "x86_64")]
        if let Some(eight) = &self.bvh8 {
            return self.intersect_packet(rays, active, stats, |r, stats, shears| {
                let mut wide = None;
                // SAFETY (both): a Bvh8 exists only where the CPU has AVX.
                unsafe {
                    eight.closest8_in_leaves(
                        r,
                        active,
                        stats,
                        #[inline(always)]
                        |first, count, lanes, rays, best, hits| {
                            let leaf = (first, count, lanes, active);
                            self.closest_in_packet_leaf(leaf, rays, best, hits, shears, &mut wide)
                        },
                    )
                }
            });
        }
        self.intersect_packet(rays, active, stats, |r, stats, shears| {
            self.bvh.closest8(
                r,
                active,
                stats,
                #[inline(always)]
                |slot, lane, ray| self.hit_sheared(slot, ray, shears.of(lane, ray)),
            )
        })
    }

    /// The test of one BVH slot in packet traversal. Inlined by force: two traversal bodies call
    /// it, and as a call it costs every test.
    #[inline(always)]
    fn hit_sheared(&self, slot: u32, ray: &Ray, shear: &RayShear) -> Option<(f32, LocalHit)> {
        self.shapes[slot as usize]
            .intersect_sheared(ray, shear)
            .map(|h| (h.t, h))
    }

    /// A packet's closest hits: `walk` traverses the BVH with the lanes' shears, then each hit
    /// is tried against the unbounded shapes.
    #[inline(always)]
    fn intersect_packet<const N: usize>(
        &self,
        rays: &[Ray; N],
        active: u32,
        stats: &mut RayStats,
        walk: impl FnOnce(
            &mut [Ray; N],
            &mut RayStats,
            &mut LaneShears<N>,
        ) -> [Option<(u32, LocalHit)>; N],
    ) -> [Option<Hit>; N] {
        let mut r = *rays;
        let mut shears = LaneShears {
            shears: [None; N],
            has_triangles: self.has_triangles,
        };
        let found = walk(&mut r, stats, &mut shears);
        let mut best = found.map(|f| f.map(|(slot, h)| Hit::on(slot, h)));
        for (lane, ray) in r.iter_mut().enumerate() {
            if active & (1 << lane) != 0 {
                self.closest_unbounded(ray, &mut best[lane], stats);
            }
        }
        best
    }

    /// Is anything hit within the ray's range?
    #[inline]
    pub fn occluded(&self, ray: &Ray, stats: &mut RayStats) -> bool {
        self.occluder(ray, stats).is_some()
    }

    /// Some primitive hit within the ray's range (not necessarily the closest).
    #[inline]
    pub fn occluder(&self, ray: &Ray, stats: &mut RayStats) -> Option<u32> {
        for slot in self.bounded..self.shapes.len() {
            stats.intersection_tests += 1;
            if self.shapes[slot].occluded(ray) {
                stats.intersection_hits += 1;
                return Some(slot as u32);
            }
        }
        let shapes = &self.shapes;
        let shear = self.shear(ray);
        // Inlined by force in each walk, as in `intersect`.
        match &self.bvh8 {
            Some(eight) if self.triangle_blocks => eight.first_accepted_in_leaves(
                ray,
                stats,
                #[inline(always)]
                |first, count, kind, ray| self.occluder_in_leaf(first, count, kind, ray, &shear),
            ),
            Some(eight) => eight.first_accepted_in_leaves(
                ray,
                stats,
                #[inline(always)]
                |first, count, _, ray| self.occluder_one_by_one(first, count, ray, &shear),
            ),
            None => self.bvh.first_accepted(
                ray,
                stats,
                #[inline(always)]
                |slot, ray| shapes[slot as usize].occluded_sheared(ray, &shear),
            ),
        }
    }

    /// The reference: test every primitive and keep the nearest hit. Used by tests as the oracle.
    pub fn intersect_brute_force(&self, ray: &Ray) -> Option<Hit> {
        let mut r = *ray;
        let mut best = None;
        for (slot, shape) in self.shapes.iter().enumerate() {
            if let Some(h) = shape.intersect(&r) {
                r.t_max = h.t;
                best = Some(Hit {
                    t: h.t,
                    primitive: slot as u32,
                    part: h.part,
                    u: h.u,
                    v: h.v,
                });
            }
        }
        best
    }
}

/// Test support: the binary reference tree the four-wide build is checked against.
#[cfg(test)]
mod reference;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutation_in_place_matches_gather() {
        let mut rng = crate::rng::Rng::new(4, 0);
        // One bucket, several, and a last bucket shorter than the others.
        for n in [0usize, 1, 2, 7, 100, 256, 257, 1000, 70_001] {
            let mut source: Vec<u32> = (0..n as u32).collect();
            for i in (1..n).rev() {
                source.swap(i, rng.next_u32() as usize % (i + 1));
            }
            let original: Vec<u32> = (0..n as u32).map(|i| i * 10).collect();
            let expected: Vec<u32> = source.iter().map(|&s| original[s as usize]).collect();
            let mut items = original.clone();
            permute_in_place(&mut items, &source);
            assert_eq!(items, expected);
        }
    }

    #[test]
    #[should_panic(expected = "not a permutation")]
    fn permutation_with_a_repeated_index_is_refused() {
        permute_in_place(&mut [1, 2, 3], &[0, 2, 2]);
    }

    #[test]
    #[should_panic(expected = "not a permutation")]
    fn permutation_with_an_index_out_of_range_is_refused() {
        permute_in_place(&mut [1, 2, 3], &[0, 1, 3]);
    }

    /// Spheres and triangles in a box, and a plane outside the tree.
    fn spheres_triangles_and_a_plane(n: usize, seed: u64) -> Vec<Shape> {
        use crate::shape::{Plane, Sphere, Triangle};
        let mut rng = crate::rng::Rng::new(seed, 0);
        let mut shapes: Vec<Shape> = (0..n)
            .map(|i| {
                let at = rng.in_box(glam::Vec3::splat(-10.0), glam::Vec3::splat(10.0));
                if i % 2 == 0 {
                    Shape::Sphere(Sphere::new(at, 0.3))
                } else {
                    let (a, b) = (rng.unit_vector(), rng.unit_vector());
                    Shape::Triangle(Triangle::new(at, at + a, at + b).unwrap())
                }
            })
            .collect();
        shapes.insert(
            n / 3,
            Shape::Plane(Plane::new(glam::Vec3::new(0.0, -11.0, 0.0), glam::Vec3::Y).unwrap()),
        );
        shapes
    }

    #[test]
    fn a_column_that_follows_the_shapes_into_slot_order_replaces_the_scene_index() {
        let scene = spheres_triangles_and_a_plane(5000, 3);
        let reference = Accel::build(&scene);
        // A per-shape column with a value of its own for each shape.
        let tags: Vec<u32> = (0..scene.len() as u32).map(|i| i * 7 + 1).collect();
        let mut followed = tags.clone();
        let accel = Accel::from_shapes_in_slot_order(scene.clone(), |source| {
            permute_in_place(&mut followed, source);
            true
        });
        assert!(accel.scene_indices().is_empty());
        assert_eq!(accel.shapes().len(), scene.len());
        for (slot, &tag) in followed.iter().enumerate() {
            assert_eq!(accel.scene_index(slot), slot);
            // The same order as the build that keeps its index, each tag beside its shape.
            let original = reference.scene_index(slot);
            assert_eq!(tag, tags[original], "slot {slot}");
            assert_eq!(accel.shapes()[slot].bounds(), scene[original].bounds());
        }
        // The same hits as the build that keeps its index (and as testing every shape).
        let mut rng = crate::rng::Rng::new(5, 0);
        let mut stats = RayStats::default();
        for k in 0..2000 {
            let origin = rng.in_box(glam::Vec3::splat(-12.0), glam::Vec3::splat(12.0));
            let ray = Ray::new(origin, rng.unit_vector());
            let found = accel.intersect(&ray, &mut stats);
            assert_eq!(found, reference.intersect(&ray, &mut stats), "ray {k}");
            assert_eq!(found, accel.intersect_brute_force(&ray), "ray {k}");
        }
        // Its shapes back are in slot order: the order the columns now have.
        let back = accel.into_scene_shapes();
        assert!(back
            .iter()
            .enumerate()
            .all(|(slot, s)| s.bounds() == scene[reference.scene_index(slot)].bounds()));
    }

    #[test]
    fn the_scene_index_is_kept_when_the_columns_do_not_follow() {
        let scene = spheres_triangles_and_a_plane(1000, 4);
        let reference = Accel::build(&scene);
        let refused = Accel::from_shapes_in_slot_order(scene.clone(), |_| false);
        assert_eq!(refused.scene_indices(), reference.scene_indices());
        assert!((0..scene.len()).any(|slot| refused.scene_index(slot) != slot));
        // Split cones have several slots each: no order for the columns to follow.
        let mut asked = false;
        let split = Accel::from_shapes_in_slot_order(bars_and_spheres(3000, 8), |_| {
            asked = true;
            true
        });
        assert!(!asked);
        assert!(split.shapes().len() > 3000);
        assert_eq!(split.scene_indices().len(), split.shapes().len());
    }

    /// Thin bars across the axes (split into pieces) among spheres and upright bars (not split).
    fn bars_and_spheres(n: usize, seed: u64) -> Vec<Shape> {
        use crate::shape::{Cone, Sphere};
        let mut rng = crate::rng::Rng::new(seed, 0);
        (0..n)
            .map(|i| {
                let at = rng.in_box(glam::Vec3::splat(-10.0), glam::Vec3::splat(10.0));
                match i % 3 {
                    0 => Shape::Sphere(Sphere::new(at, 0.2)),
                    1 => {
                        let along = rng.unit_vector() * 3.0;
                        Shape::Cone(Cone::new(at, 0.08, at + along, 0.05).unwrap())
                    }
                    _ => Shape::Cone(Cone::new(at, 0.1, at + glam::Vec3::Y * 2.0, 0.1).unwrap()),
                }
            })
            .collect()
    }

    #[test]
    fn split_cones_have_a_slot_per_piece_and_the_hits_of_testing_every_shape() {
        let scene = bars_and_spheres(3000, 8);
        let accel = Accel::build(&scene);
        assert_eq!(accel.len(), scene.len(), "each scene shape counts once");
        assert!(
            accel.shapes.len() > scene.len() * 5 / 4,
            "{}",
            accel.shapes.len()
        );
        assert!(accel.shapes.len() <= 2 * scene.len());
        // Every slot holds its scene shape; a shape has as many slots as pieces.
        let mut slots = vec![0usize; scene.len()];
        for (slot, &index) in accel.scene_index.iter().enumerate() {
            let index = index as usize;
            slots[index] += 1;
            assert_eq!(accel.shapes[slot].bounds(), scene[index].bounds());
        }
        for (index, shape) in scene.iter().enumerate() {
            assert_eq!(slots[index], shape.bvh_pieces().0, "shape {index}");
        }
        // Hits: the distance and shape that testing every scene shape finds.
        let mut rng = crate::rng::Rng::new(9, 0);
        let mut stats = RayStats::default();
        let mut hits = 0;
        for k in 0..4000 {
            let origin = rng.in_box(glam::Vec3::splat(-12.0), glam::Vec3::splat(12.0));
            let range = if k % 2 == 0 { f32::INFINITY } else { 6.0 };
            let ray = Ray::with_range(origin, rng.unit_vector(), 0.0, range);
            let brute = scene
                .iter()
                .enumerate()
                .filter_map(|(i, s)| s.intersect(&ray).map(|h| (h.t, i)))
                .reduce(|a, b| if b.0 < a.0 { b } else { a });
            let found = accel.intersect(&ray, &mut stats);
            assert_eq!(found.map(|h| h.t), brute.map(|b| b.0), "ray {k}");
            if let (Some(h), Some((_, i))) = (found, brute) {
                hits += 1;
                assert_eq!(
                    accel.scene_index[h.primitive as usize] as usize, i,
                    "ray {k}"
                );
            }
            assert_eq!(accel.occluded(&ray, &mut stats), brute.is_some(), "ray {k}");
        }
        assert!(hits > 400, "{hits}");
        // Back to scene order, each shape once.
        let back = accel.into_scene_shapes();
        assert_eq!(back.len(), scene.len());
        assert!(back
            .iter()
            .zip(&scene)
            .all(|(a, b)| a.bounds() == b.bounds()));
    }
}
