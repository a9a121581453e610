//! Acceleration: the scene's primitives reordered for a BVH over the bounded ones, with unbounded
//! primitives (infinite planes) tested separately so they cannot ruin the hierarchy.

pub mod bvh;
pub mod bvh4;
pub mod bvh8;
mod lanes;

pub use bvh::Bvh;
pub use bvh4::Bvh4;

use crate::geometry::Ray;
use crate::shape::{LocalHit, RayShear, Shape};
use crate::stats::RayStats;

/// The closest hit: a small `Copy` record (distance, primitive, local coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    /// Position in [`Accel::shapes`].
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
    /// Bounded shapes in BVH leaf order, then unbounded ones.
    pub shapes: Vec<Shape>,
    /// For each entry of `shapes`, its index in the scene (file order).
    pub scene_index: Vec<u32>,
    pub bvh: Bvh4,
    /// The same leaves eight-wide, for single rays: shadow rays and closest hits (where the
    /// CPU has AVX); packets of eye rays walk the four-wide tree.
    pub bvh8: Option<bvh8::Bvh8>,
    bounded: usize,
    /// Some shape is a triangle, so rays need their shear.
    has_triangles: bool,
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
fn permute_in_place<T: Send>(items: &mut [T], source: &[u32]) {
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
pub const BUILD_BYTES_PER_PRIMITIVE: usize = bvh::BUILD_REFERENCE_BYTES
    + std::mem::size_of::<bvh4::Node4>() * 3 / 4
    + 6 * std::mem::size_of::<u32>();

impl Accel {
    /// Builds over a copy of the scene's shapes.
    pub fn build(scene_shapes: &[Shape]) -> Accel {
        Accel::from_shapes(scene_shapes.to_vec())
    }

    /// Whether [`Accel::from_shapes`] builds the tree of `shapes` shapes on one thread (smaller
    /// subtrees are not worth a fork).
    pub fn builds_on_one_thread(shapes: usize) -> bool {
        shapes < bvh::PARALLEL_ITEMS
    }

    /// Builds over `scene_shapes`, reordering them in place (no copy of the geometry).
    pub fn from_shapes(scene_shapes: Vec<Shape>) -> Accel {
        let in_tree = |s: &Shape| s.is_bounded() && s.bounds().is_finite();
        // Usually every shape is bounded: the tree's items are then the shapes themselves, and
        // no index of the bounded ones is built (2.4 MB held through balls6's build).
        // In parallel: each test computes the shape's bounds (a serial pass over a million
        // shapes was 2% of their build).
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
        let mut bvh = Bvh4::build_with_costs(in_bvh, |k| {
            let shape = &scene_shapes[item(k)];
            (shape.bounds(), shape.test_cost())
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
        let has_triangles = shapes.iter().any(|s| matches!(s, Shape::Triangle(_)));
        let bvh8 = bvh8::Bvh8::from_bvh4(&bvh);
        Accel {
            shapes,
            scene_index,
            bvh,
            bvh8,
            bounded: in_bvh,
            has_triangles,
        }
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
            + self
                .shapes
                .iter()
                .map(|s| s.heap_bytes(seen))
                .sum::<usize>()
    }

    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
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
        // Inlined by force in each walk: one closure shared by both became a call per test
        // (shells' reflected rays, 95 tests each: 6% more instructions).
        let found = match &self.bvh8 {
            Some(eight) => eight.closest(
                &mut r,
                stats,
                #[inline(always)]
                |slot, ray| self.hit_sheared(slot, ray, &shear),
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
        self.intersect_packet(rays, active, stats, |r, stats, shears| {
            self.bvh.closest4(
                r,
                active,
                stats,
                #[inline(always)]
                |slot, lane, ray| self.hit_sheared(slot, ray, shears.of(lane, ray)),
            )
        })
    }

    /// [`Accel::intersect4`] for eight rays (the eye rays of a 4 x 2 block of pixels).
    pub fn intersect8(
        &self,
        rays: &[Ray; 8],
        active: u32,
        stats: &mut RayStats,
    ) -> [Option<Hit>; 8] {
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
    /// it, and as a call it costs every test (shells, 95 tests a ray, ran 16% slower).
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
            Some(eight) => eight.first_accepted(
                ray,
                stats,
                #[inline(always)]
                |slot, ray| shapes[slot as usize].occluded_sheared(ray, &shear),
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
}
