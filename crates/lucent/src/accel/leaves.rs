//! The leaf tests of single rays and of packets of eight eye rays on the eight-wide tree. For
//! a single ray's closest hit a leaf of triangles only is tested four triangles at a time
//! ([`Triangle::intersect4`], a triangle per SIMD lane), a leaf of spheres only four spheres at
//! a time ([`Sphere::intersect4`]), any other leaf shape by shape; an any-hit (shadow) ray tests
//! a leaf of four or more triangles four at a time ([`Triangle::occluded4`]) and any other leaf
//! shape by shape. A small tree keeps its leaves of triangles by coordinate
//! ([`TRIANGLE_ROWS`]), so their blocks are not gathered from the shapes for each test. A
//! packet's lanes test each triangle together ([`Triangle::intersect_rays8`], a ray per lane).
//! Each gives what testing the leaf's slots one by one in order gives, ray by ray: the same
//! nearest hit (of equal distances the first slot), the same first occluder, the same counts.

use super::{Accel, LaneShears};
use crate::geometry::Ray;
use crate::shape::{LocalHit, RayShear, Shape, ShearedRays8, Sphere, Triangle, TriangleRows};

/// Leaf kinds in the eight-wide tree (`Bvh8::tag_leaves`).
pub(super) const MIXED: u16 = 0;
pub(super) const TRIANGLES: u16 = 1;
pub(super) const SPHERES: u16 = 2;
/// A leaf of triangles only whose blocks of four are kept by coordinate
/// ([`Accel::triangle_rows`]): a small tree's.
pub(super) const TRIANGLE_ROWS: u16 = 3;

/// The fewest triangles of a leaf of [`TRIANGLES`] that a shadow ray tests four at a time
/// ([`Accel::occluder_in_leaf`]; fewer cost more than each alone).
pub(super) const SHADOW_BLOCK: u32 = 4;

/// Four lanes' answers: each lane's hit distance (and barycentrics) where `hits` has its bit,
/// and the lanes whose answer is the shape's own single test's.
struct Block {
    t: [f32; 4],
    u: [f32; 4],
    v: [f32; 4],
    hits: u32,
    undecided: u32,
}

impl Accel {
    /// The kind of the leaf of slots `first..first + count`: [`TRIANGLES`] or [`SPHERES`] when
    /// it has two or more items, all of that shape, else [`MIXED`].
    pub(super) fn leaf_kind(shapes: &[Shape], first: u32, count: u32) -> u16 {
        let Some(leaf) = shapes.get(first as usize..(first + count) as usize) else {
            return MIXED;
        };
        if count < 2 {
            MIXED
        } else if leaf.iter().all(|s| matches!(s, Shape::Triangle(_))) {
            TRIANGLES
        } else if leaf.iter().all(|s| matches!(s, Shape::Sphere(_))) {
            SPHERES
        } else {
            MIXED
        }
    }

    /// Slots `slot..slot + n` (n from 1 to 4) tested at once, the last repeated to fill four
    /// lanes, when they are all of the leaf's `kind`; None otherwise.
    #[inline(always)]
    fn block(&self, kind: u32, slot: u32, n: u32, ray: &Ray, shear: &RayShear) -> Option<Block> {
        if kind != SPHERES as u32 {
            let b = match self.rows_at(kind, slot) {
                Some(rows) => Triangle::intersect4_rows(rows, ray, shear),
                None => Triangle::intersect4(self.four_triangles(slot, n)?, ray, shear),
            };
            Some(Block {
                t: b.t,
                u: b.u,
                v: b.v,
                hits: b.hits,
                undecided: b.undecided,
            })
        } else {
            let lanes = self.four_lanes(slot, n)?;
            let sphere = |k: usize| match lanes[k] {
                Shape::Sphere(s) => Some(s),
                _ => None,
            };
            let four = [sphere(0)?, sphere(1)?, sphere(2)?, sphere(3)?];
            let b = Sphere::intersect4(four, ray);
            Some(Block {
                t: b.t,
                u: [0.0; 4],
                v: [0.0; 4],
                hits: b.hits,
                undecided: b.undecided,
            })
        }
    }

    /// The nearest hit among slots `first..first + count` within the ray's range, as the
    /// single-ray walk's leaf test (`Bvh8::closest_in_leaves`): the ray's `t_max` shrinks to
    /// each nearer hit found in slot order, and each such hit counts in `hits`.
    #[inline(always)]
    pub(super) fn closest_in_leaf(
        &self,
        first: u32,
        count: u32,
        kind: u32,
        ray: &mut Ray,
        shear: &RayShear,
        hits: &mut u64,
    ) -> Option<(u32, LocalHit)> {
        let mut best = None;
        let end = first + count;
        let mut slot = first;
        if kind != MIXED as u32 {
            while slot < end {
                let n = (end - slot).min(4);
                let Some(block) = self.block(kind, slot, n, ray, shear) else {
                    break;
                };
                // Lanes in slot order against the shrinking range: a decided lane's distance
                // does not depend on it (a sphere's near crossing beyond it has its far one
                // beyond it too), so this is the one-by-one test's sequence.
                let mut lanes = (block.hits | block.undecided) & ((1 << n) - 1);
                while lanes != 0 {
                    let k = lanes.trailing_zeros() & 3;
                    lanes &= lanes - 1;
                    let i = k as usize;
                    let hit = if block.undecided & (1 << k) != 0 {
                        self.shapes[(slot + k) as usize].intersect_sheared(ray, shear)
                    } else {
                        let t = block.t[i];
                        (t < ray.t_max).then(|| LocalHit::new(t, block.u[i], block.v[i]))
                    };
                    if let Some(h) = hit {
                        *hits += 1;
                        ray.t_max = h.t;
                        best = Some((slot + k, h));
                    }
                }
                slot += n;
            }
        }
        for slot in slot..end {
            if let Some(h) = self.shapes[slot as usize].intersect_sheared(ray, shear) {
                *hits += 1;
                ray.t_max = h.t;
                best = Some((slot, h));
            }
        }
        best
    }

    /// The packet walk's leaf test for eight rays (`Bvh8::closest8_in_leaves`): the lanes of
    /// `lanes` whose shear has the permutation of the lowest lane of `active` (`wide`, made
    /// when first needed) test each triangle of the leaf together, lane for lane the single
    /// test's operations; the other lanes, and every other shape, as a single ray does.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline]
    pub(super) unsafe fn closest_in_packet_leaf(
        &self,
        (first, count, lanes, active): (u32, u32, u32, u32),
        rays: &mut [Ray; 8],
        best: &mut [Option<(u32, LocalHit)>; 8],
        hits: &mut u64,
        shears: &mut LaneShears<8>,
        wide: &mut Option<(ShearedRays8, u32)>,
    ) -> bool {
        let mut hit = false;
        let mut update = |lane: usize, slot: u32, h: LocalHit, rays: &mut [Ray; 8]| {
            *hits += 1;
            rays[lane].t_max = h.t;
            best[lane] = Some((slot, h));
            hit = true;
        };
        // One lane alone is cheaper tested on its own.
        let mut together = 0;
        if self.has_triangles && lanes & (lanes - 1) != 0 {
            let (rays8, shared) = wide.get_or_insert_with(|| {
                let all = std::array::from_fn(|lane| *shears.of(lane, &rays[lane]));
                ShearedRays8::new(rays, &all, active)
            });
            together = lanes & *shared;
            if together & (together - 1) == 0 {
                together = 0;
            }
            if together != 0 {
                let mut t_max: [f32; 8] = std::array::from_fn(|lane| rays[lane].t_max);
                for slot in first..first + count {
                    let shape = &self.shapes[slot as usize];
                    let Shape::Triangle(triangle) = shape else {
                        let mut each = together;
                        while each != 0 {
                            let lane = (each.trailing_zeros() & 7) as usize;
                            each &= each - 1;
                            let ray = &rays[lane];
                            if let Some(h) = shape.intersect_sheared(ray, shears.of(lane, ray)) {
                                update(lane, slot, h, rays);
                                t_max[lane] = h.t;
                            }
                        }
                        continue;
                    };
                    // SAFETY: the caller's CPU has AVX.
                    let found = unsafe { triangle.intersect_rays8(rays8, &t_max) };
                    let mut decide = (found.hits | found.undecided) & together;
                    while decide != 0 {
                        let lane = (decide.trailing_zeros() & 7) as usize;
                        decide &= decide - 1;
                        let h = if found.undecided & (1 << lane) != 0 {
                            let ray = &rays[lane];
                            triangle.intersect_sheared(ray, shears.of(lane, ray))
                        } else {
                            Some(LocalHit::new(found.t[lane], found.u[lane], found.v[lane]))
                        };
                        if let Some(h) = h {
                            update(lane, slot, h, rays);
                            t_max[lane] = h.t;
                        }
                    }
                }
            }
        }
        let mut alone = lanes & !together;
        while alone != 0 {
            let lane = (alone.trailing_zeros() & 7) as usize;
            alone &= alone - 1;
            for slot in first..first + count {
                let ray = &rays[lane];
                let shape = &self.shapes[slot as usize];
                if let Some(h) = shape.intersect_sheared(ray, shears.of(lane, ray)) {
                    update(lane, slot, h, rays);
                }
            }
        }
        hit
    }

    /// The first of slots `first..first + count` (in slot order) that the ray hits within its
    /// range, as the single-ray any-hit walk's leaf test: a leaf of four or more triangles four
    /// at a time ([`Accel::occluder_in_triangles`]), any other leaf shape by shape.
    #[inline(always)]
    pub(super) fn occluder_in_leaf(
        &self,
        first: u32,
        count: u32,
        kind: u32,
        ray: &Ray,
        shear: &RayShear,
    ) -> Option<u32> {
        if (kind == TRIANGLES as u32 || kind == TRIANGLE_ROWS as u32) && count >= SHADOW_BLOCK {
            return self.occluder_in_triangles((first, count, kind), ray, shear);
        }
        self.occluder_one_by_one(first, count, ray, shear)
    }

    /// [`Accel::occluder_in_leaf`] shape by shape: the walk of a tree without a leaf of four
    /// triangles, which then tests no leaf's kind.
    #[inline(always)]
    pub(super) fn occluder_one_by_one(
        &self,
        first: u32,
        count: u32,
        ray: &Ray,
        shear: &RayShear,
    ) -> Option<u32> {
        // A loop, not `find`: two walks instantiate this, and `find`'s fold then stayed out of line.
        #[allow(clippy::manual_find)]
        for slot in first..first + count {
            if self.shapes[slot as usize].occluded_sheared(ray, shear) {
                return Some(slot);
            }
        }
        None
    }

    /// [`Accel::occluder_in_leaf`] for a leaf of four or more triangles: whole blocks of four
    /// at once ([`Triangle::occluded4`], which leaves out the division where no lane is
    /// inside), the rest one by one (a miss leaves the single test before its division).
    #[inline(always)]
    fn occluder_in_triangles(
        &self,
        (first, count, kind): (u32, u32, u32),
        ray: &Ray,
        shear: &RayShear,
    ) -> Option<u32> {
        let end = first + count;
        let mut slot = first;
        while end - slot >= SHADOW_BLOCK {
            let (hits, undecided) = match self.rows_at(kind, slot) {
                Some(rows) => Triangle::occluded4_rows(rows, ray, shear),
                None => {
                    let Some(four) = self.four_triangles(slot, 4) else {
                        break;
                    };
                    Triangle::occluded4(four, ray, shear)
                }
            };
            // The first lane in slot order that the single test accepts: a decided hit, or an
            // undecided lane its own test accepts.
            let mut lanes = hits | undecided;
            while lanes != 0 {
                let k = lanes.trailing_zeros() & 3;
                lanes &= lanes - 1;
                if hits & (1 << k) != 0
                    || self.shapes[(slot + k) as usize].occluded_sheared(ray, shear)
                {
                    return Some(slot + k);
                }
            }
            slot += 4;
        }
        self.occluder_one_by_one(slot, end - slot, ray, shear)
    }

    /// The rows of the block of four triangles that starts at `slot` in a leaf of `kind`
    /// [`TRIANGLE_ROWS`] (None for any other kind).
    #[inline(always)]
    fn rows_at(&self, kind: u32, slot: u32) -> Option<&TriangleRows> {
        if kind != TRIANGLE_ROWS as u32 {
            return None;
        }
        let index = *self.row_blocks.get(slot as usize)?;
        self.triangle_rows.get(index as usize)
    }

    /// Slots `slot..slot + n` (n from 1 to 4), the last repeated to fill four lanes.
    #[inline(always)]
    fn four_lanes(&self, slot: u32, n: u32) -> Option<[&Shape; 4]> {
        // By the block's length: one bounds check and one branch on the length, no index
        // arithmetic per lane.
        Some(match self.shapes.get(slot as usize..(slot + n) as usize)? {
            [a, b, c, d] => [a, b, c, d],
            [a, b, c] => [a, b, c, c],
            [a, b] => [a, b, b, b],
            [a] => [a, a, a, a],
            _ => return None,
        })
    }

    /// [`Accel::four_lanes`] when they are all triangles.
    #[inline(always)]
    fn four_triangles(&self, slot: u32, n: u32) -> Option<[&Triangle; 4]> {
        let lanes = self.four_lanes(slot, n)?;
        let triangle = |k: usize| match lanes[k] {
            Shape::Triangle(t) => Some(t),
            _ => None,
        };
        Some([triangle(0)?, triangle(1)?, triangle(2)?, triangle(3)?])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Hit;
    use crate::rng::Rng;
    use crate::shape::Sphere;
    use crate::stats::RayStats;
    use glam::Vec3;

    /// A bumpy grid mesh (shared vertices) with spheres over part of it, so some leaves are all
    /// triangles and some are mixed.
    fn mesh_and_spheres(side: usize, seed: u64) -> Vec<Shape> {
        let mut rng = Rng::new(seed, 3);
        let heights: Vec<f32> = (0..(side + 1) * (side + 1))
            .map(|_| rng.next_f32() * 0.3)
            .collect();
        let p = |i: usize, j: usize| {
            Vec3::new(i as f32 * 0.1, j as f32 * 0.1, heights[i * (side + 1) + j])
        };
        let mut shapes = Vec::new();
        for i in 0..side {
            for j in 0..side {
                shapes.extend(
                    Triangle::new(p(i, j), p(i + 1, j), p(i + 1, j + 1)).map(Shape::Triangle),
                );
                shapes.extend(
                    Triangle::new(p(i, j), p(i + 1, j + 1), p(i, j + 1)).map(Shape::Triangle),
                );
            }
        }
        for _ in 0..side * 2 {
            let c = rng.in_box(
                Vec3::ZERO,
                Vec3::new(side as f32 * 0.05, side as f32 * 0.1, 0.5),
            );
            shapes.push(Shape::Sphere(Sphere::new(c, 0.04)));
        }
        shapes
    }

    /// Random spheres, a few of them inside-only and a few huge (the f64 path).
    fn spheres(n: usize, seed: u64) -> Vec<Shape> {
        let mut rng = Rng::new(seed, 4);
        (0..n)
            .map(|i| {
                let c = rng.in_box(Vec3::ZERO, Vec3::splat(6.0));
                let radius = match i % 97 {
                    0 => -0.3,
                    1 => 2e4,
                    _ => 0.02 + 0.2 * rng.next_f32(),
                };
                let c = if i % 97 == 1 {
                    c - Vec3::Z * 2.001e4
                } else {
                    c
                };
                Shape::Sphere(Sphere::new(c, radius))
            })
            .collect()
    }

    /// Leaves tagged `kind` in the accel's eight-wide tree.
    fn leaves_of_kind(accel: &Accel, kind: u16) -> usize {
        accel.bvh8.as_ref().map_or(0, |eight| {
            eight
                .nodes
                .iter()
                .flat_map(|n| {
                    (0..8)
                        .filter(move |&i| n.leaves & (1 << i) != 0)
                        .map(move |i| n.count[i])
                })
                .filter(|&c| c >> 14 == kind)
                .count()
        })
    }

    /// The leaf tests (four at a time where a leaf is all triangles or all spheres) against the
    /// walk that tests slot by slot: the same hit (slot and bits), the same occluder, the same
    /// statistics, and brute force's distance. `aim` picks each ray's (origin, target).
    fn agree_with_the_slot_by_slot_walk(
        accel: &Accel,
        mut aim: impl FnMut(usize) -> (Vec3, Vec3),
    ) -> (usize, usize) {
        let Some(eight) = &accel.bvh8 else {
            return (0, 0);
        };
        let (mut hits, mut blocked) = (0, 0);
        for k in 0..6000 {
            let (origin, target) = aim(k);
            let Some(direction) = (target - origin).try_normalize() else {
                continue;
            };
            let range = if k % 2 == 0 {
                f32::INFINITY
            } else {
                (target - origin).length()
            };
            let ray = Ray::with_range(origin, direction, 0.0, range);
            let shear = accel.shear(&ray);
            let (mut a, mut b) = (RayStats::default(), RayStats::default());
            let found = accel.intersect(&ray, &mut a);
            let mut r = ray;
            let reference = eight
                .closest(&mut r, &mut b, |slot, ray| {
                    accel.hit_sheared(slot, ray, &shear)
                })
                .map(|(slot, h)| Hit::on(slot, h));
            let bits = |h: Option<Hit>| {
                h.map(|h| (h.primitive, h.t.to_bits(), h.u.to_bits(), h.v.to_bits()))
            };
            assert_eq!(bits(found), bits(reference), "ray {k}");
            // Brute force's distance, to the ulp or two by which the triangles that meet at a
            // vertex the ray passes through differ (the walk's box culling is the same either
            // way: the slot-by-slot walk above finds these bits too).
            let brute = accel.intersect_brute_force(&ray).map(|h| h.t);
            assert_eq!(found.is_some(), brute.is_some(), "ray {k}");
            if let (Some(h), Some(t)) = (found, brute) {
                assert!((h.t - t).abs() <= 1e-6 * t.abs(), "ray {k}: {} {t}", h.t);
            }
            let occluder = accel.occluder(&ray, &mut a);
            let slot_by_slot = eight.first_accepted(&ray, &mut b, |slot, ray| {
                accel.shapes[slot as usize].occluded_sheared(ray, &shear)
            });
            assert_eq!(occluder, slot_by_slot, "ray {k}");
            assert_eq!(a, b, "ray {k}: the statistics");
            hits += found.is_some() as usize;
            blocked += occluder.is_some() as usize;
        }
        (hits, blocked)
    }

    /// A small tree keeps its leaves of triangles by coordinate ([`TRIANGLE_ROWS`]); its walks
    /// test them from the kept rows.
    #[test]
    fn triangle_leaves_four_at_a_time_are_the_slot_by_slot_walk() {
        let accel = Accel::from_shapes(mesh_and_spheres(60, 5));
        if accel.bvh8.is_none() {
            eprintln!("no AVX: no eight-wide tree, no leaf tests four at a time");
            return;
        }
        assert!(accel.shapes.len() <= crate::accel::build::SMALL_TREE_ITEMS);
        let tagged = leaves_of_kind(&accel, TRIANGLE_ROWS);
        assert!(tagged > 100, "{tagged} leaves of triangles kept by rows");
        assert_eq!(leaves_of_kind(&accel, TRIANGLES), 0);
        // A block for every four slots of each such leaf, each slot's block its own.
        assert!(
            accel.triangle_rows.len() >= tagged,
            "{}",
            accel.triangle_rows.len()
        );
        let starts = accel.row_blocks.iter().filter(|&&b| b != u32::MAX).count();
        assert_eq!(starts, accel.triangle_rows.len());
        let vertices: Vec<Vec3> = accel
            .shapes
            .iter()
            .filter_map(|s| match s {
                Shape::Triangle(t) => Some(t.vertices()[0]),
                _ => None,
            })
            .collect();
        let mut rng = Rng::new(11, 2);
        // Rays through vertices, edges (the exact fallback) and random points of the mesh.
        let (hits, blocked) = agree_with_the_slot_by_slot_walk(&accel, |k| {
            let v = vertices[rng.next_u32() as usize % vertices.len()];
            let target = match k % 3 {
                0 => v,
                1 => v + Vec3::new(0.05, 0.0, 0.0),
                _ => rng.in_box(Vec3::ZERO, Vec3::new(6.0, 6.0, 0.3)),
            };
            let origin = if k % 4 == 0 {
                target + Vec3::Z * 2.0
            } else {
                rng.in_box(Vec3::new(-2.0, -2.0, -1.0), Vec3::new(8.0, 8.0, 3.0))
            };
            (origin, target)
        });
        assert!(hits > 2000 && blocked > 2000, "{hits} {blocked}");
    }

    #[test]
    fn shadow_rays_test_leaves_of_four_triangles_as_slot_by_slot() {
        // A tree over SMALL_TREE_ITEMS weighs a triangle at a quarter of a test (a smaller
        // one at a whole test): leaves of four and more, which shadow rays test four at a time.
        let shapes = mesh_and_spheres(92, 8);
        assert!(shapes.len() > crate::accel::build::SMALL_TREE_ITEMS);
        let accel = Accel::from_shapes(shapes);
        if accel.bvh8.is_none() {
            eprintln!("no AVX: no eight-wide tree, no leaf tests four at a time");
            return;
        }
        assert!(accel.triangle_blocks, "leaves of four triangles");
        // A large tree's leaves are gathered from the shapes: no rows kept.
        assert!(leaves_of_kind(&accel, TRIANGLES) > 100);
        assert!(accel.triangle_rows.is_empty() && accel.row_blocks.is_empty());
        let mut rng = Rng::new(12, 4);
        // Shadow rays from above and from the side, toward the mesh and past it.
        let (hits, blocked) = agree_with_the_slot_by_slot_walk(&accel, |k| {
            let target = rng.in_box(Vec3::new(-0.5, -0.5, 0.0), Vec3::new(9.7, 9.7, 0.3));
            let origin = if k % 3 == 0 {
                target + Vec3::new(0.3, -0.2, 2.0)
            } else {
                rng.in_box(Vec3::new(-2.0, -2.0, -1.0), Vec3::new(11.0, 11.0, 3.0))
            };
            (origin, target)
        });
        assert!(hits > 2000 && blocked > 2000, "{hits} {blocked}");
    }

    #[test]
    fn packets_test_triangles_eight_rays_at_once_as_lane_by_lane() {
        let accel = Accel::from_shapes(mesh_and_spheres(60, 7));
        let mut rng = Rng::new(13, 2);
        let (mut hits, mut packets) = (0, 0);
        for k in 0..3000u32 {
            // Blocks of eye rays from one point (as a camera's, the last of them sometimes
            // through a vertex), rays from eight points, and a few spread over every axis
            // permutation; every subset of lanes.
            let eye = rng.in_box(Vec3::new(-2.0, -2.0, 1.0), Vec3::new(8.0, 8.0, 4.0));
            let aim = rng.in_box(Vec3::ZERO, Vec3::new(6.0, 6.0, 0.3));
            let spread = [0.01, 0.3, 3.0][k as usize % 3];
            let rays: [Ray; 8] = std::array::from_fn(|lane| {
                let origin = if k % 4 == 3 {
                    eye + rng.unit_vector() * 0.2
                } else {
                    eye
                };
                let target = aim + rng.in_box(Vec3::splat(-spread), Vec3::splat(spread));
                let target = match &accel.shapes[rng.next_u32() as usize % 100] {
                    Shape::Triangle(t) if lane == 7 && k % 5 == 0 => t.vertices()[1],
                    _ => target,
                };
                let range = if lane % 3 == 1 && k % 2 == 0 {
                    4.0
                } else {
                    f32::INFINITY
                };
                let direction = (target - origin).normalize_or(Vec3::Z);
                Ray::with_range(origin, direction, 0.0, range)
            });
            let active = (k * 37 % 255 + 1) & 0xff;
            let (mut a, mut b) = (RayStats::default(), RayStats::default());
            let got = accel.intersect8(&rays, active, &mut a);
            // The lane-by-lane packet walk, each lane's shapes one at a time.
            let want = accel.intersect_packet(&rays, active, &mut b, |r, stats, shears| {
                let each =
                    |slot, lane, ray: &Ray| accel.hit_sheared(slot, ray, shears.of(lane, ray));
                match &accel.bvh8 {
                    // SAFETY: a Bvh8 exists only where the CPU has AVX and FMA.
                    Some(eight) => unsafe {
                        let each = super::super::packet::lane_by_lane(each);
                        eight.closest8_in_leaves(r, active, stats, each)
                    },
                    None => accel.bvh.closest8(r, active, stats, each),
                }
            });
            let bits = |h: Option<Hit>| {
                h.map(|h| (h.primitive, h.t.to_bits(), h.u.to_bits(), h.v.to_bits()))
            };
            for lane in 0..8 {
                assert_eq!(bits(got[lane]), bits(want[lane]), "block {k}, lane {lane}");
                if active & (1 << lane) != 0 {
                    // And the single ray's own closest hit.
                    let alone = accel.intersect(&rays[lane], &mut RayStats::default());
                    assert_eq!(got[lane].map(|h| h.t), alone.map(|h| h.t), "block {k}");
                    hits += got[lane].is_some() as usize;
                }
            }
            assert_eq!(a, b, "block {k}: the statistics");
            packets += 1;
        }
        assert!(hits > 5000 && packets == 3000, "{hits} hits");
    }

    #[test]
    fn sphere_leaves_four_at_a_time_are_the_slot_by_slot_walk() {
        let accel = Accel::from_shapes(spheres(20_000, 6));
        if accel.bvh8.is_none() {
            eprintln!("no AVX: no eight-wide tree, no leaf tests four at a time");
            return;
        }
        let tagged = leaves_of_kind(&accel, SPHERES);
        assert!(tagged > 100, "{tagged} leaves of spheres");
        let mut rng = Rng::new(12, 2);
        // Rays from outside and from inside the cloud, some grazing a sphere.
        let centres: Vec<(Vec3, f32)> = accel
            .shapes
            .iter()
            .filter_map(|s| match s {
                Shape::Sphere(s) => Some((s.center, s.radius)),
                _ => None,
            })
            .collect();
        let (hits, blocked) = agree_with_the_slot_by_slot_walk(&accel, |k| {
            let origin = rng.in_box(Vec3::splat(-3.0), Vec3::splat(9.0));
            let (c, r) = centres[rng.next_u32() as usize % centres.len()];
            let target = match k % 3 {
                0 => c,
                1 if r < 1.0 => c + rng.unit_vector() * r,
                _ => rng.in_box(Vec3::ZERO, Vec3::splat(6.0)),
            };
            (origin, target)
        });
        assert!(hits > 2000 && blocked > 2000, "{hits} {blocked}");
    }
}
