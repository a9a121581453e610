//! An eight-wide copy of a [`Bvh4`], the tree every walk takes where the CPU has AVX and FMA
//! (the four-wide tree's nodes are then dropped): each node holds up to eight children, gathered
//! by opening the four-wide nodes' inner children (largest box first). A single ray (shadow
//! rays' any hit, reflected and refracted rays' closest hit) tests a node's eight boxes in one
//! AVX register, a fused multiply-subtract a plane; a packet of eye rays ([`super::packet`]) tests them at once against the packet's
//! bounds, then each box that survives against its lanes. The leaves, and so the item order,
//! are the four-wide tree's. A ray then visits about half as many nodes, at about the same
//! cost per node.
//!
//! Built only where the CPU has AVX and FMA ([`Bvh8::from_bvh4`] gives None elsewhere, and for
//! a tree that is one leaf), so its traversal never runs without them. The walks hand each leaf the ray
//! meets to a leaf test of the caller's, with the kind the caller tagged it with
//! ([`Bvh8::tag_leaves`]; the accel tests leaves of triangles or spheres four at a time).

use super::bvh4::{Bvh4, EMPTY};
use super::packet::{lane_by_lane, PacketBounds, PacketHits, PacketNode};
use crate::geometry::Ray;
use crate::stats::RayStats;

/// Up to eight children: boxes by axis and child (NaN for an unused slot, never hit), and as in
/// [`super::bvh4::Node4`] a node index (`count` 0) or a leaf's first item and item count, the
/// count's top two bits holding the leaf's kind ([`Bvh8::tag_leaves`]).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Node8 {
    pub min: [[f32; 8]; 3],
    pub max: [[f32; 8]; 3],
    pub child: [u32; 8],
    pub count: [u16; 8],
    pub inner: u32,
    pub leaves: u32,
}

impl Node8 {
    const BLANK: Node8 = Node8 {
        min: [[f32::NAN; 8]; 3],
        max: [[f32::NAN; 8]; 3],
        child: [EMPTY; 8],
        count: [0; 8],
        inner: 0,
        leaves: 0,
    };
}

impl PacketNode<8> for Node8 {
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
        count_and_tag(self.count[c]).0
    }
    #[inline(always)]
    fn min(&self, axis: usize, c: usize) -> f32 {
        self.min[axis][c]
    }
    #[inline(always)]
    fn max(&self, axis: usize, c: usize) -> f32 {
        self.max[axis][c]
    }
    /// The eight boxes against the packet's bounds at once, as a single ray's ([`hit8`]):
    /// each slab distance is taken at the end of the lanes' inverses that makes it smallest
    /// (entering) or largest (leaving).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn candidates(&self, bounds: &PacketBounds) -> u32 {
        use std::arch::x86_64::*;
        // SAFETY: the packet walks of a Bvh8 run only inside functions compiled for AVX,
        // called where the CPU has it (a Bvh8 exists only there).
        unsafe {
            let zero = _mm256_setzero_ps();
            let mut lo = _mm256_set1_ps(bounds.t_min);
            let mut hi = _mm256_set1_ps(bounds.t_max);
            for axis in 0..3 {
                let origin = _mm256_set1_ps(bounds.origin[axis]);
                let low = _mm256_set1_ps(bounds.inverse_min[axis]);
                let high = _mm256_set1_ps(bounds.inverse_max[axis]);
                // No closure: it would not inherit the caller's AVX.
                let d0 = _mm256_sub_ps(_mm256_loadu_ps(self.min[axis].as_ptr()), origin);
                let d1 = _mm256_sub_ps(_mm256_loadu_ps(self.max[axis].as_ptr()), origin);
                let negative0 = _mm256_cmp_ps::<_CMP_LT_OQ>(d0, zero);
                let negative1 = _mm256_cmp_ps::<_CMP_LT_OQ>(d1, zero);
                let small0 = _mm256_mul_ps(d0, _mm256_blendv_ps(low, high, negative0));
                let large0 = _mm256_mul_ps(d0, _mm256_blendv_ps(high, low, negative0));
                let small1 = _mm256_mul_ps(d1, _mm256_blendv_ps(low, high, negative1));
                let large1 = _mm256_mul_ps(d1, _mm256_blendv_ps(high, low, negative1));
                lo = _mm256_max_ps(lo, _mm256_min_ps(small0, small1));
                hi = _mm256_min_ps(hi, _mm256_max_ps(large0, large1));
            }
            let met = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(lo, hi)) as u32;
            met & (self.inner | self.leaves)
        }
    }
}

/// The top two bits of a leaf's `count` hold the kind [`Bvh8::tag_leaves`] gives it (a leaf
/// holds at most 16 items).
const KIND_SHIFT: u16 = 14;

/// A leaf's item count and its kind (0 when untagged).
#[inline(always)]
fn count_and_tag(count: u16) -> (u32, u32) {
    (
        (count & ((1 << KIND_SHIFT) - 1)) as u32,
        (count >> KIND_SHIFT) as u32,
    )
}

/// Deep enough for any tree: at most seven pushes a level, and a four-wide tree's depth.
const STACK: usize = 512;

/// The packet walk's stack: seven pushes a level of at most the four-wide tree's 32 levels
/// (its own packet stack holds three a level), each push 40 to 64 bytes.
const PACKET_STACK: usize = 7 * 32;

#[derive(Clone, Debug, Default)]
pub struct Bvh8 {
    pub nodes: Vec<Node8>,
}

/// A child of a four-wide node while an eight-wide one is gathered: its box (padded, as
/// stored) and what it is.
#[derive(Clone, Copy)]
struct Entry {
    min: [f32; 3],
    max: [f32; 3],
    child: u32,
    count: u16,
}

impl Entry {
    fn is_inner(&self) -> bool {
        self.count == 0
    }

    fn half_area(&self) -> f32 {
        let d = [0, 1, 2].map(|axis| self.max[axis] - self.min[axis]);
        d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
    }
}

/// The used children of four-wide node `index`.
fn entries_of(bvh4: &Bvh4, index: u32) -> impl Iterator<Item = Entry> + '_ {
    let node = &bvh4.nodes[index as usize];
    (0..4)
        .filter(|&i| node.child[i] != EMPTY)
        .map(move |i| Entry {
            min: [0, 1, 2].map(|axis| node.min[axis][i]),
            max: [0, 1, 2].map(|axis| node.max[axis][i]),
            child: node.child[i],
            count: node.count[i],
        })
}

impl Bvh8 {
    /// The eight-wide tree over `bvh4`'s leaves; None without AVX and FMA, for an empty tree and one
    /// that is a single leaf. It takes about as much memory as the four-wide tree (for large
    /// trees of triangles, smaller since their leaves are weighed for tests four at a time:
    /// docs/performance.md).
    pub fn from_bvh4(bvh4: &Bvh4) -> Option<Bvh8> {
        if !has_avx_fma() || bvh4.nodes.is_empty() || bvh4.root_leaf().is_some() {
            return None;
        }
        // About one eight-wide node per two four-wide ones.
        let mut nodes = Vec::with_capacity(bvh4.nodes.len() / 2 + 1);
        nodes.push(Node8::BLANK);
        let used = |index: u32| {
            let node = &bvh4.nodes[index as usize];
            (node.inner | node.leaves).count_ones() as usize
        };
        // (four-wide node, the eight-wide node gathered from it)
        let mut pending = vec![(0u32, 0usize)];
        let mut entries: Vec<Entry> = Vec::with_capacity(8);
        while let Some((from, at)) = pending.pop() {
            entries.clear();
            entries.extend(entries_of(bvh4, from));
            // Open the inner child of largest area whose children still fit, until none does.
            loop {
                let mut open: Option<(usize, f32)> = None;
                for (k, e) in entries.iter().enumerate() {
                    if e.is_inner() && entries.len() - 1 + used(e.child) <= 8 {
                        let area = e.half_area();
                        if open.is_none_or(|(_, best)| area > best) {
                            open = Some((k, area));
                        }
                    }
                }
                let Some((k, _)) = open else { break };
                let opened = entries.swap_remove(k);
                entries.extend(entries_of(bvh4, opened.child));
            }
            let mut node = Node8::BLANK;
            for (i, e) in entries.iter().enumerate() {
                for axis in 0..3 {
                    node.min[axis][i] = e.min[axis];
                    node.max[axis][i] = e.max[axis];
                }
                if e.is_inner() {
                    node.child[i] = nodes.len() as u32;
                    node.inner |= 1 << i;
                    pending.push((e.child, nodes.len()));
                    nodes.push(Node8::BLANK);
                } else {
                    node.child[i] = e.child;
                    node.count[i] = e.count;
                    node.leaves |= 1 << i;
                }
            }
            nodes[at] = node;
        }
        Some(Bvh8 { nodes })
    }

    /// Closest hits of up to eight rays at once (the lanes of `active`), a leaf at a time
    /// ([`super::packet::closest_packet`]: `leaf(first, count, lanes, rays, best, hits)` tests
    /// the leaf's items for the lanes of `lanes`): each node's eight child boxes are tested
    /// against the packet's bounds, then against the eight lanes, so a packet visits about
    /// half as many nodes as on [`Bvh4::closest8`]'s tree.
    ///
    /// # Safety
    /// The CPU must have AVX (it has, where a Bvh8 exists).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    pub unsafe fn closest8_in_leaves<T, F>(
        &self,
        rays: &mut [Ray; 8],
        active: u32,
        stats: &mut RayStats,
        leaf: F,
    ) -> [Option<(u32, T)>; 8]
    where
        T: Copy,
        F: FnMut(u32, u32, u32, &mut [Ray; 8], &mut PacketHits<T, 8>, &mut u64) -> bool,
    {
        super::packet::closest_packet::<Node8, 8, super::lanes::Lanes8, 8, PACKET_STACK, T, F>(
            &self.nodes,
            rays,
            active,
            stats,
            leaf,
        )
    }

    /// Closest hits of up to four rays at once, as [`Bvh4::closest4`] on the four-wide tree:
    /// `test(slot, lane, ray)` is the test of one item for one lane.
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
        {
            // SAFETY: a Bvh8 exists only where the CPU has AVX and FMA (from_bvh4).
            unsafe { self.closest4_avx(rays, active, stats, test) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = (rays, active, stats, test);
            unreachable!("a Bvh8 is built only with AVX and FMA")
        }
    }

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
        super::packet::closest_packet::<Node8, 8, glam::Vec4, 4, PACKET_STACK, T, _>(
            &self.nodes,
            rays,
            active,
            stats,
            lane_by_lane(test),
        )
    }

    /// Gives each leaf (first item, count) the kind `kind` returns (0 to 3; 0 is none), which
    /// the leaf tests of [`Bvh8::closest_in_leaves`] and [`Bvh8::first_accepted_in_leaves`]
    /// receive (the accel marks the leaves of triangles only and of spheres only).
    pub fn tag_leaves(&mut self, mut kind: impl FnMut(u32, u32) -> u16) {
        for node in &mut self.nodes {
            let mut leaves = node.leaves;
            while leaves != 0 {
                let i = (leaves.trailing_zeros() & 7) as usize;
                leaves &= leaves - 1;
                let (count, _) = count_and_tag(node.count[i]);
                node.count[i] = count as u16 | (kind(node.child[i], count).min(3) << KIND_SHIFT);
            }
        }
    }

    /// Some item `test` accepts among those whose leaves the ray reaches (any hit, for
    /// shadow rays), as [`Bvh4::first_accepted`].
    #[inline]
    pub fn first_accepted<F>(&self, ray: &Ray, stats: &mut RayStats, mut test: F) -> Option<u32>
    where
        F: FnMut(u32, &Ray) -> bool,
    {
        self.first_accepted_in_leaves(
            ray,
            stats,
            #[inline(always)]
            |first, count, _, ray| (first..first + count).find(|&slot| test(slot, ray)),
        )
    }

    /// [`Bvh8::first_accepted`] a leaf at a time: `leaf(first, count, kind, ray)` gives the
    /// first item of the leaf's range (in slot order) that it accepts, `kind` being the one
    /// [`Bvh8::tag_leaves`] gave the leaf. The tests counted are those up to the one accepted.
    #[inline]
    pub fn first_accepted_in_leaves<F>(
        &self,
        ray: &Ray,
        stats: &mut RayStats,
        leaf: F,
    ) -> Option<u32>
    where
        F: FnMut(u32, u32, u32, &Ray) -> Option<u32>,
    {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: a Bvh8 exists only where the CPU has AVX and FMA (from_bvh4).
            unsafe { self.first_accepted_avx(ray, stats, leaf) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = (ray, stats, leaf);
            unreachable!("a Bvh8 is built only with AVX and FMA")
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx,fma")]
    unsafe fn first_accepted_avx<F>(
        &self,
        ray: &Ray,
        stats: &mut RayStats,
        mut leaf: F,
    ) -> Option<u32>
    where
        F: FnMut(u32, u32, u32, &Ray) -> Option<u32>,
    {
        use std::arch::x86_64::*;
        let boxes = RayBoxes8::new(ray);
        let (t_min, t_max) = (_mm256_set1_ps(ray.t_min), _mm256_set1_ps(ray.t_max));
        // Uninitialised (zeroing 2 KiB per ray costs): only slots below `top` are read.
        let mut stack = [std::mem::MaybeUninit::<u32>::uninit(); STACK];
        let mut top = 0usize;
        let mut index = 0u32;
        let (mut visited, mut tests) = (0u64, 0u64);
        loop {
            visited += 1;
            let node = &self.nodes[index as usize];
            let (mask, _) = hit8(node, &boxes, t_min, t_max);
            let mut leaves = mask & node.leaves;
            while leaves != 0 {
                let i = (leaves.trailing_zeros() & 7) as usize;
                leaves &= leaves - 1;
                let first = node.child[i];
                let (count, kind) = count_and_tag(node.count[i]);
                if let Some(slot) = leaf(first, count, kind, ray) {
                    stats.bvh_nodes_visited += visited;
                    stats.intersection_tests += tests + (slot - first + 1) as u64;
                    stats.intersection_hits += 1;
                    return Some(slot);
                }
                tests += count as u64;
            }
            let mut inner = mask & node.inner;
            if inner == 0 {
                if top == 0 {
                    stats.bvh_nodes_visited += visited;
                    stats.intersection_tests += tests;
                    return None;
                }
                top -= 1;
                // SAFETY: slot `top` was written by the push that raised `top` above it.
                index = unsafe { stack[top].assume_init() };
                continue;
            }
            // Descend into the first; push the others (any hit: the order matters little).
            index = node.child[(inner.trailing_zeros() & 7) as usize];
            inner &= inner - 1;
            while inner != 0 {
                let i = (inner.trailing_zeros() & 7) as usize;
                inner &= inner - 1;
                // Never full: a level pushes at most seven, and the tree is far shallower.
                if top < STACK {
                    stack[top] = std::mem::MaybeUninit::new(node.child[i]);
                    top += 1;
                }
            }
        }
    }
    /// The closest hit among the items whose leaves the ray reaches, as [`Bvh4::closest`]:
    /// `test` gives an item's hit distance (and what to keep of it), and the ray's `t_max`
    /// shrinks to each closer hit. Children are visited nearest first, leaves before inner
    /// nodes; the same hit as the four-wide tree's (the items are tested in another order, so
    /// of two hits at exactly the same distance it may keep the other).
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
        self.closest_in_leaves(
            ray,
            stats,
            #[inline(always)]
            |first, count, _, ray, hits| {
                let mut best = None;
                for slot in first..first + count {
                    if let Some((t, payload)) = test(slot, ray) {
                        *hits += 1;
                        ray.t_max = t;
                        best = Some((slot, payload));
                    }
                }
                best
            },
        )
    }

    /// [`Bvh8::closest`] a leaf at a time: `leaf(first, count, kind, ray, hits)` gives the
    /// nearest hit of the leaf's items within the ray's range (of equal distances the first in
    /// slot order), shrinks the ray's `t_max` to it and adds to `hits` each hit that was the
    /// nearest so far when found in slot order; `kind` is the leaf's ([`Bvh8::tag_leaves`]).
    #[inline]
    pub fn closest_in_leaves<T, F>(
        &self,
        ray: &mut Ray,
        stats: &mut RayStats,
        leaf: F,
    ) -> Option<(u32, T)>
    where
        F: FnMut(u32, u32, u32, &mut Ray, &mut u64) -> Option<(u32, T)>,
    {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: a Bvh8 exists only where the CPU has AVX and FMA (from_bvh4).
            unsafe { self.closest_avx(ray, stats, leaf) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = (ray, stats, leaf);
            unreachable!("a Bvh8 is built only with AVX and FMA")
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx,fma")]
    unsafe fn closest_avx<T, F>(
        &self,
        ray: &mut Ray,
        stats: &mut RayStats,
        mut leaf: F,
    ) -> Option<(u32, T)>
    where
        F: FnMut(u32, u32, u32, &mut Ray, &mut u64) -> Option<(u32, T)>,
    {
        use std::arch::x86_64::*;
        let boxes = RayBoxes8::new(ray);
        let t_min = _mm256_set1_ps(ray.t_min);
        let mut best = None;
        // (node, entry distance); uninitialised as in `first_accepted_avx`.
        let mut stack = [std::mem::MaybeUninit::<(u32, f32)>::uninit(); STACK];
        let mut top = 0usize;
        let mut index = 0u32;
        let (mut visited, mut tests, mut hits) = (0u64, 0u64, 0u64);
        loop {
            visited += 1;
            let node = &self.nodes[index as usize];
            let (mask, near) = hit8(node, &boxes, t_min, _mm256_set1_ps(ray.t_max));
            // Leaf children first, so the closest hit so far can cull the inner ones.
            let mut leaves = mask & node.leaves;
            let tested_leaves = leaves != 0;
            while leaves != 0 {
                let i = (leaves.trailing_zeros() & 7) as usize;
                leaves &= leaves - 1;
                let first = node.child[i];
                let (count, kind) = count_and_tag(node.count[i]);
                tests += count as u64;
                if let Some(found) = leaf(first, count, kind, ray, &mut hits) {
                    best = Some(found);
                }
            }
            // Inner children entered before the closest hit so far (the box test used the
            // range this node was entered with), nearest first. Without a leaf tested here the
            // range is the box test's, whose mask has near <= far <= t_max already.
            let mut inner = mask & node.inner;
            if tested_leaves {
                let reached = _mm256_cmp_ps::<_CMP_LE_OQ>(near, _mm256_set1_ps(ray.t_max));
                inner &= _mm256_movemask_ps(reached) as u32;
            }
            if inner == 0 {
                // Pop, skipping nodes the shrunken range no longer reaches.
                loop {
                    if top == 0 {
                        stats.bvh_nodes_visited += visited;
                        stats.intersection_tests += tests;
                        stats.intersection_hits += hits;
                        return best;
                    }
                    top -= 1;
                    // SAFETY: slot `top` was written by the push that raised `top` above it.
                    let (candidate, entry) = unsafe { stack[top].assume_init() };
                    if entry <= ray.t_max {
                        index = candidate;
                        break;
                    }
                }
                continue;
            }
            if inner & (inner - 1) == 0 {
                index = node.child[(inner.trailing_zeros() & 7) as usize];
                continue;
            }
            let mut distances = [0.0f32; 8];
            // SAFETY: eight f32 into an array of eight.
            unsafe { _mm256_storeu_ps(distances.as_mut_ptr(), near) };
            let first = (inner.trailing_zeros() & 7) as usize;
            let rest = inner & (inner - 1);
            if rest & (rest - 1) == 0 {
                // Two children: the nearer now, the other pushed, without the sort; of equal
                // distances the later slot first, as the sort below orders them.
                let second = (rest.trailing_zeros() & 7) as usize;
                let (now, later) = if distances[second] <= distances[first] {
                    (second, first)
                } else {
                    (first, second)
                };
                // Never full: a level pushes at most seven, and the tree is far shallower.
                if top < STACK {
                    stack[top] = std::mem::MaybeUninit::new((node.child[later], distances[later]));
                    top += 1;
                }
                index = node.child[now];
                continue;
            }
            // Sorted far to near (insertion: at most eight); the nearest is visited now and
            // the others pushed so that the nearer pop first.
            let mut order = [0usize; 8];
            let mut n = 0;
            while inner != 0 {
                let i = (inner.trailing_zeros() & 7) as usize;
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
                // Never full: a level pushes at most seven, and the tree is far shallower.
                if top < STACK {
                    stack[top] = std::mem::MaybeUninit::new((node.child[i], distances[i]));
                    top += 1;
                }
            }
            index = node.child[order[n - 1]];
        }
    }
}

/// Largest inverse direction coordinate the single-ray box test uses: `origin * inverse` then
/// stays finite for coordinates below 3e18, and a slab an axis-parallel ray cannot leave still
/// lies 1e20 times its distance from the origin away (beyond any scene's reach in f32).
const MAX_INVERSE: f32 = 1e20;

/// A ray's inverse direction and its origin times that, each coordinate in all eight lanes: a
/// box plane's slab distance is then one fused multiply-subtract, `plane * inverse - scaled`.
#[cfg(target_arch = "x86_64")]
struct RayBoxes8 {
    scaled_origin: [std::arch::x86_64::__m256; 3],
    inverse: [std::arch::x86_64::__m256; 3],
}

#[cfg(target_arch = "x86_64")]
impl RayBoxes8 {
    #[inline]
    #[target_feature(enable = "avx")]
    fn new(ray: &Ray) -> RayBoxes8 {
        use glam::Vec3A;
        use std::arch::x86_64::_mm256_set1_ps;
        // A zero coordinate's infinite inverse clamps to the signed MAX_INVERSE.
        let inverse = (Vec3A::ONE / Vec3A::from(ray.direction))
            .clamp(Vec3A::splat(-MAX_INVERSE), Vec3A::splat(MAX_INVERSE));
        let scaled = Vec3A::from(ray.origin) * inverse;
        RayBoxes8 {
            scaled_origin: [scaled.x, scaled.y, scaled.z].map(|v| _mm256_set1_ps(v)),
            inverse: [inverse.x, inverse.y, inverse.z].map(|v| _mm256_set1_ps(v)),
        }
    }
}

/// The slab test of eight boxes at a time: the mask of children whose box meets the range
/// [t_min, t_max], and the distances at which it enters them.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx,fma")]
fn hit8(
    node: &Node8,
    ray: &RayBoxes8,
    t_min: std::arch::x86_64::__m256,
    t_max: std::arch::x86_64::__m256,
) -> (u32, std::arch::x86_64::__m256) {
    use std::arch::x86_64::*;
    let mut near = t_min;
    let mut far = t_max;
    for axis in 0..3 {
        // SAFETY: each row is eight f32, 32-byte aligned in a 64-byte-aligned node.
        let (low, high) = unsafe {
            (
                _mm256_load_ps(node.min[axis].as_ptr()),
                _mm256_load_ps(node.max[axis].as_ptr()),
            )
        };
        // One rounding of origin * inverse more than (plane - origin) * inverse has: at most
        // half an ulp of the origin's coordinate along the axis, which the padding of a box
        // (four ulps of its own coordinates: Node4::set_box) covers near the box, and which is
        // the subtraction's own error far from it.
        let t0 = _mm256_fmsub_ps(low, ray.inverse[axis], ray.scaled_origin[axis]);
        let t1 = _mm256_fmsub_ps(high, ray.inverse[axis], ray.scaled_origin[axis]);
        // The NaN of an empty slot is the second operand, so it reaches the compare.
        near = _mm256_max_ps(near, _mm256_min_ps(t0, t1));
        far = _mm256_min_ps(far, _mm256_max_ps(t0, t1));
    }
    let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32;
    (mask, near)
}

/// Whether the CPU has what the eight-wide tree's walks are compiled for: AVX, and FMA for the
/// single rays' box test ([`hit8`]).
pub(super) fn has_avx_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::Shape;
    use glam::Vec3;

    use crate::shape::testing::spheres_and_flat_triangles as shapes;

    /// Each leaf range of the four-wide tree, as (first, count), sorted.
    fn leaf_ranges4(tree: &Bvh4) -> Vec<(u32, u16)> {
        let mut ranges = Vec::new();
        for node in &tree.nodes {
            for i in 0..4 {
                if node.leaves & (1 << i) != 0 {
                    ranges.push((node.child[i], node.count[i]));
                }
            }
        }
        ranges.sort();
        ranges
    }

    /// The closest-hit test of slot `slot` of `four`'s order among `shapes`: (distance, distance).
    fn distance_in<'a>(
        shapes: &'a [Shape],
        four: &'a Bvh4,
    ) -> impl Fn(u32, &Ray) -> Option<(f32, f32)> + 'a {
        move |slot, ray| {
            shapes[four.order[slot as usize] as usize]
                .intersect(ray)
                .map(|h| (h.t, h.t))
        }
    }

    /// The nearest distance `distance` gives over all `count` slots: brute force.
    fn brute_closest(
        distance: &impl Fn(u32, &Ray) -> Option<(f32, f32)>,
        count: usize,
        ray: &Ray,
    ) -> Option<f32> {
        (0..count as u32)
            .filter_map(|slot| distance(slot, ray))
            .map(|(t, _)| t)
            .reduce(f32::min)
    }

    /// Rays along an axis (two direction coordinates exactly zero) from ten million units out:
    /// the box test's origin times inverse would overflow f32 there with an unclamped inverse
    /// (1e32 for a zero coordinate), and every box would be missed.
    #[test]
    fn axis_parallel_rays_far_from_the_origin_find_what_brute_force_finds() {
        if !has_avx_fma() {
            return;
        }
        let offset = Vec3::new(1.0e7, -3.0e7, 2.0e7);
        let mut rng = Rng::new(91, 0);
        let mut point =
            || offset + Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 1.0e5 - 5.0e4;
        let shapes: Vec<Shape> = (0..2000)
            .map(|_| Shape::Sphere(crate::shape::Sphere::new(point(), 300.0)))
            .collect();
        let four = Bvh4::build_with(shapes.len(), |i| shapes[i].bounds());
        let eight = Bvh8::from_bvh4(&four).expect("a tree of many leaves");
        let mut stats = RayStats::default();
        let (mut hits, mut rays) = (0, 0);
        for (k, shape) in shapes.iter().enumerate().step_by(7) {
            let Shape::Sphere(sphere) = shape else {
                unreachable!()
            };
            let axis = k % 3;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let d = Vec3::AXES[axis] * sign;
            // Through the sphere's centre or beside it, from beyond the cloud.
            let beside = Vec3::AXES[(axis + 1) % 3] * (if k % 4 == 0 { 500.0 } else { 100.0 });
            let o = sphere.center + beside - d * 2.0e5;
            let ray = Ray::with_range(o, d, 0.0, f32::INFINITY);
            let distance = distance_in(&shapes, &four);
            let brute = brute_closest(&distance, shapes.len(), &ray);
            let mut shrinking = ray;
            let found = eight.closest(&mut shrinking, &mut stats, &distance);
            assert_eq!(found.map(|(_, t)| t), brute, "ray {k}: closest");
            let occludes =
                |slot: u32, ray: &Ray| shapes[four.order[slot as usize] as usize].occluded(ray);
            let any = eight.first_accepted(&ray, &mut stats, occludes);
            assert_eq!(any.is_some(), brute.is_some(), "ray {k}: any hit");
            rays += 1;
            hits += brute.is_some() as u32;
        }
        assert!(hits * 2 > rays, "{hits} of {rays} rays hit");
    }

    #[test]
    fn eight_wide_rays_agree_with_brute_force_and_keep_every_leaf() {
        if !has_avx_fma() {
            let shapes = shapes(3000, 1);
            let four = Bvh4::build_with(shapes.len(), |i| shapes[i].bounds());
            assert!(Bvh8::from_bvh4(&four).is_none());
            eprintln!("no AVX: the eight-wide tree is never built");
            return;
        }
        for (n, seed) in [
            (2usize, 1u64),
            (9, 2),
            (40, 3),
            (300, 4),
            (3000, 5),
            (20_000, 6),
        ] {
            let shapes = shapes(n, seed);
            let four = Bvh4::build_with_costs(shapes.len(), |i| {
                (shapes[i].bounds(), shapes[i].test_cost())
            });
            let Some(eight) = Bvh8::from_bvh4(&four) else {
                // Only a tree that is one leaf has no eight-wide copy.
                assert!(four.root_leaf().is_some(), "{n} items");
                continue;
            };
            // The same leaves, each once, and every node reached once from the root.
            let mut ranges = Vec::new();
            let mut reached = vec![0u32; eight.nodes.len()];
            reached[0] = 1;
            for node in &eight.nodes {
                assert_eq!(node.inner & node.leaves, 0);
                for i in 0..8 {
                    let used = node.child[i] != EMPTY;
                    assert_eq!(used, (node.inner | node.leaves) & (1 << i) != 0, "slot {i}");
                    if node.leaves & (1 << i) != 0 {
                        ranges.push((node.child[i], node.count[i]));
                    } else if node.inner & (1 << i) != 0 {
                        reached[node.child[i] as usize] += 1;
                    } else {
                        assert!(node.min[0][i].is_nan(), "an unused slot is never hit");
                    }
                }
            }
            ranges.sort();
            assert_eq!(ranges, leaf_ranges4(&four), "{n} items");
            assert!(reached.iter().all(|&k| k == 1), "{n} items");
            if n >= 3000 {
                // Wider nodes: about half as many (each gathers up to eight children).
                assert!(eight.nodes.len() * 3 < four.nodes.len() * 2, "{n} items");
            }
            // Any hit, with every item and with only some accepted, rays of full and short
            // range, some parallel to the flat boxes: an answer exactly when brute force has one.
            let mut rng = Rng::new(77, seed);
            let mut stats = RayStats::default();
            for k in 0..3000 {
                let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 30.0 - 15.0;
                let mut d =
                    Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
                if k % 5 == 0 {
                    d.z = 0.0;
                }
                let Some(d) = d.try_normalize() else { continue };
                let range = if k % 2 == 0 { f32::INFINITY } else { 8.0 };
                let ray = Ray::with_range(o, d, 0.0, range);
                for every in [1u32, 3] {
                    let accepted = |slot: u32| four.order[slot as usize].is_multiple_of(every);
                    let hits = |slot: u32, ray: &Ray| {
                        accepted(slot) && shapes[four.order[slot as usize] as usize].occluded(ray)
                    };
                    let brute = (0..shapes.len() as u32).any(|slot| hits(slot, &ray));
                    let found = eight.first_accepted(&ray, &mut stats, hits);
                    assert_eq!(found.is_some(), brute, "{n} items, ray {k}, every {every}");
                    if let Some(slot) = found {
                        assert!(hits(slot, &ray), "the slot returned is one accepted");
                    }
                    let four_found = four.first_accepted(&ray, &mut stats, hits);
                    assert_eq!(four_found.is_some(), brute, "{n} items, ray {k}");
                }
                // Closest hit: the distance brute force finds, on an item hit there.
                let distance = distance_in(&shapes, &four);
                let brute = brute_closest(&distance, shapes.len(), &ray);
                let mut shrinking = ray;
                let found = eight.closest(&mut shrinking, &mut stats, &distance);
                assert_eq!(found.map(|(_, t)| t), brute, "{n} items, ray {k}: closest");
                if let Some((slot, t)) = found {
                    assert_eq!(distance(slot, &ray).map(|(t, _)| t), Some(t));
                    assert_eq!(shrinking.t_max, t, "the range ends at the hit");
                }
                let mut shrinking = ray;
                let four_found = four.closest(&mut shrinking, &mut stats, distance);
                assert_eq!(four_found.map(|(_, t)| t), brute, "{n} items, ray {k}");
            }
            assert!(
                stats.bvh_nodes_visited >= 3000,
                "{n} items: every ray visits the root"
            );
        }
    }
    /// Each lane's own slab test of child `c`, as the packet walk computes it.
    fn lane_enters(node: &Node8, c: usize, ray: &Ray) -> bool {
        let inverse = crate::geometry::safe_inverse(ray.direction).to_array();
        let origin = ray.origin.to_array();
        let (mut lo, mut hi) = (ray.t_min, ray.t_max);
        for axis in 0..3 {
            let t0 = (node.min[axis][c] - origin[axis]) * inverse[axis];
            let t1 = (node.max[axis][c] - origin[axis]) * inverse[axis];
            lo = lo.max(t0.min(t1));
            hi = hi.min(t0.max(t1));
        }
        lo <= hi
    }

    #[test]
    fn packet_bounds_keep_every_child_a_lane_enters_and_cull_most_others() {
        if !has_avx_fma() {
            eprintln!("no AVX: no eight-wide tree, no packet bounds");
            return;
        }
        let mut rng = Rng::new(31, 4);
        // Boxes no lane enters, and how many of them were culled: all blocks, narrow ones.
        let (mut missed, mut culled) = ([0usize; 2], [0usize; 2]);
        for k in 0..20_000u32 {
            // Boxes of every size near the packet, some flat, some slots unused.
            let mut node = Node8::BLANK;
            for c in 0..8 {
                if k % 7 == 0 && c % 3 == 2 {
                    continue;
                }
                let centre = rng.in_box(Vec3::splat(-6.0), Vec3::splat(6.0));
                let mut half = rng.in_box(Vec3::ZERO, Vec3::splat([0.05, 1.0, 4.0][c % 3]));
                if c == 5 {
                    half.y = 0.0;
                }
                for axis in 0..3 {
                    node.min[axis][c] = centre[axis] - half[axis];
                    node.max[axis][c] = centre[axis] + half[axis];
                }
                node.child[c] = c as u32;
                node.count[c] = 1;
                node.leaves |= 1 << c;
            }
            // Eight rays from one origin: narrow and wide cones, some with a zero coordinate
            // (a huge inverse of either sign), some lanes with a shorter range.
            let origin = rng.in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
            let axis = rng.unit_vector();
            let spread = [0.002, 0.05, 0.5, 2.0][k as usize % 4];
            let rays: [Ray; 8] = std::array::from_fn(|lane| {
                let mut d = axis + rng.unit_vector() * spread;
                if k % 5 == 0 {
                    d.x = if lane % 2 == 0 { 0.0 } else { -0.0 };
                }
                let d = d.try_normalize().unwrap_or(Vec3::Z);
                let t_max = if lane % 3 == 0 { 3.0 } else { f32::INFINITY };
                Ray::with_range(origin, d, 1e-3, t_max)
            });
            let inverse: [Vec3; 8] =
                std::array::from_fn(|i| crate::geometry::safe_inverse(rays[i].direction));
            let each = |f: &dyn Fn(usize) -> f32| -> [f32; 8] { std::array::from_fn(f) };
            let lo_hi = |v: [f32; 8]| {
                v.iter()
                    .fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)))
            };
            let inverse_range = [0, 1, 2].map(|a| lo_hi(each(&|i| inverse[i][a])));
            let bounds = PacketBounds {
                origin: origin.to_array(),
                inverse_min: inverse_range.map(|r| r.0),
                inverse_max: inverse_range.map(|r| r.1),
                t_min: lo_hi(each(&|i| rays[i].t_min)).0,
                t_max: lo_hi(each(&|i| rays[i].t_max)).1,
            };
            let candidates = node.candidates(&bounds);
            assert_eq!(candidates & !node.leaves, 0, "only used slots");
            for c in 0..8 {
                if node.leaves & (1 << c) == 0 {
                    continue;
                }
                let entered = rays.iter().any(|ray| lane_enters(&node, c, ray));
                if entered {
                    assert!(candidates & (1 << c) != 0, "block {k}: child {c} culled");
                } else {
                    let narrow = k % 4 == 0;
                    for (i, counted) in [true, narrow].into_iter().enumerate() {
                        missed[i] += counted as usize;
                        culled[i] += (counted && candidates & (1 << c) == 0) as usize;
                    }
                }
            }
        }
        // The bounds are worth their cost: most boxes no lane enters are culled, and nearly
        // all where the lanes are as close as a block of eye rays.
        assert!(culled[0] * 2 > missed[0], "{culled:?} of {missed:?} culled");
        assert!(
            culled[1] * 10 > missed[1] * 9,
            "{culled:?} of {missed:?} culled"
        );
    }

    #[test]
    fn packets_on_the_eight_wide_tree_find_what_each_ray_finds_alone() {
        if !has_avx_fma() {
            eprintln!("no AVX: no eight-wide tree");
            return;
        }
        for (n, seed) in [(40usize, 3u64), (3000, 5), (20_000, 6)] {
            let shapes = shapes(n, seed);
            let four = Bvh4::build_with(shapes.len(), |i| shapes[i].bounds());
            let eight = Bvh8::from_bvh4(&four).expect("a tree of several leaves");
            let test = |slot: u32, ray: &Ray| {
                shapes[four.order[slot as usize] as usize]
                    .intersect(ray)
                    .map(|h| (h.t, ()))
            };
            let mut rng = Rng::new(9, seed);
            let mut stats = RayStats::default();
            let mut hits = 0;
            for k in 0..1500u32 {
                // One origin (the bounds cull), or eight (they do not); narrow and wide
                // blocks; some with a zero coordinate; every subset of lanes.
                let o = rng.in_box(Vec3::splat(-15.0), Vec3::splat(15.0));
                let d = rng.unit_vector();
                let spread = [0.005, 0.1, 2.0][k as usize % 3];
                let rays: [Ray; 8] = std::array::from_fn(|lane| {
                    let origin = if k % 4 == 3 { o + rng.unit_vector() } else { o };
                    let mut direction = d + rng.unit_vector() * spread;
                    if k % 7 == 0 {
                        direction.y = 0.0;
                    }
                    let direction = direction.try_normalize().unwrap_or(Vec3::X);
                    let range = if k % 5 == 0 && lane % 3 == 1 {
                        4.0
                    } else {
                        f32::INFINITY
                    };
                    Ray::with_range(origin, direction, 0.0, range)
                });
                let active = (k * 37 % 255 + 1) & 0xff;
                let mut together = rays;
                // SAFETY: the CPU has AVX (checked above).
                let got = unsafe {
                    eight.closest8_in_leaves(
                        &mut together,
                        active,
                        &mut stats,
                        super::super::packet::lane_by_lane(|slot, _, ray: &Ray| test(slot, ray)),
                    )
                };
                let mut quad: [Ray; 4] = std::array::from_fn(|lane| rays[lane]);
                let four_lanes =
                    eight.closest4(&mut quad, active & 15, &mut stats, |slot, _, ray| {
                        test(slot, ray)
                    });
                for lane in 0..8 {
                    if active & (1 << lane) == 0 {
                        assert!(got[lane].is_none(), "block {k}: inactive lane {lane}");
                        assert_eq!(together[lane].t_max, rays[lane].t_max);
                        continue;
                    }
                    let mut alone = rays[lane];
                    let expected = eight.closest(&mut alone, &mut stats, test);
                    assert_eq!(got[lane].is_some(), expected.is_some(), "n {n} block {k}");
                    assert_eq!(
                        together[lane].t_max.to_bits(),
                        alone.t_max.to_bits(),
                        "n {n} block {k} lane {lane}"
                    );
                    if lane < 4 {
                        assert_eq!(quad[lane].t_max.to_bits(), alone.t_max.to_bits());
                        assert_eq!(four_lanes[lane].is_some(), expected.is_some());
                    }
                    hits += expected.is_some() as usize;
                }
            }
            assert!(hits > n.min(1000), "{n} items: {hits} hits");
        }
    }
}
