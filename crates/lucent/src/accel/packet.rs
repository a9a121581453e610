//! The packet walk: closest hits of N coherent rays (the eye rays of neighbouring pixels)
//! traversed together through a tree of W-wide nodes, the four-wide tree's or the eight-wide
//! one's. A node's child boxes are tested against all the lanes; each lane's box tests are the
//! single-ray slab test's arithmetic, and each lane tests a leaf's items in order, so a lane
//! finds what a single ray finds (of hits at exactly equal distances, the first tested wins in
//! both, and the order can differ). Also the traversal stack the walks of both trees share.

use super::lanes::Lanes;
use crate::geometry::Ray;
use crate::stats::RayStats;
use glam::Vec3;

/// A packet's closest hits so far, lane by lane: (slot, what the test kept).
pub type PacketHits<T, const N: usize> = [Option<(u32, T)>; N];

/// A traversal stack of S slots left uninitialised (zeroing it cost a memset per ray); only
/// slots below `top`, always written before they are read, are accessed.
pub(super) struct Stack<T: Copy, const S: usize> {
    slots: [std::mem::MaybeUninit<T>; S],
}

impl<T: Copy, const S: usize> Stack<T, S> {
    /// Nothing is written: the root is not pushed (traversal starts at it).
    #[inline(always)]
    pub(super) fn new() -> Self {
        Stack {
            slots: [std::mem::MaybeUninit::uninit(); S],
        }
    }

    #[inline(always)]
    pub(super) fn get(&self, i: usize) -> T {
        // SAFETY: callers read only slots they wrote (i < top, every push writes its slot).
        unsafe { self.slots[i].assume_init() }
    }

    #[inline(always)]
    pub(super) fn set(&mut self, i: usize, value: T) {
        self.slots[i] = std::mem::MaybeUninit::new(value);
    }
}

/// A node of W children as the packet walk reads it: bit masks of its inner and leaf
/// children, and each child's box, node index (inner) or first item and item count (leaf).
pub(super) trait PacketNode<const W: usize> {
    fn inner(&self) -> u32;
    fn leaves(&self) -> u32;
    fn child(&self, c: usize) -> u32;
    /// A leaf child's item count.
    fn count(&self, c: usize) -> u32;
    fn min(&self, axis: usize, c: usize) -> f32;
    fn max(&self, axis: usize, c: usize) -> f32;
    /// The children some lane of `bounds` may enter: a superset of those the lanes' own slab
    /// tests enter (all present children where the node has no cheaper test).
    #[inline(always)]
    fn candidates(&self, bounds: &PacketBounds) -> u32 {
        let _ = bounds;
        self.inner() | self.leaves()
    }
}

/// What bounds a packet of rays from one origin: the range of each coordinate of the lanes'
/// inverse directions and of their ranges. The slab distance (b - o) * inverse of a lane is
/// rounded monotonically in the inverse, so over the lanes it lies between the products with
/// the two ends: a box these bounds miss, every lane misses.
#[derive(Clone, Copy, Debug)]
pub(super) struct PacketBounds {
    pub origin: [f32; 3],
    pub inverse_min: [f32; 3],
    pub inverse_max: [f32; 3],
    pub t_min: f32,
    pub t_max: f32,
}

impl PacketBounds {
    /// The bounds of all N lanes (those outside the active ones only widen them), if they share
    /// their origin and none is NaN.
    #[inline(always)]
    fn of<L: Lanes<N>, const N: usize>(
        origin: &[L; 3],
        inverse: &[L; 3],
        t_min: L,
        t_max: L,
    ) -> Option<Self> {
        let all = (1u32 << N) - 1;
        // No closures here: they would not inherit the caller's AVX, and each intrinsic
        // would become a call.
        let lane0 = [origin[0].lane(0), origin[1].lane(0), origin[2].lane(0)];
        let mut usable = t_min.le_mask(t_min) & t_max.le_mask(t_max) == all;
        for axis in 0..3 {
            // Equal both ways (false for NaN): one origin. A NaN compares unequal to itself.
            let at = L::splat(lane0[axis]);
            usable &= origin[axis].le_mask(at) & at.le_mask(origin[axis]) == all;
            usable &= inverse[axis].le_mask(inverse[axis]) == all;
        }
        if !usable {
            return None;
        }
        Some(PacketBounds {
            origin: lane0,
            inverse_min: [
                inverse[0].min_lane(),
                inverse[1].min_lane(),
                inverse[2].min_lane(),
            ],
            inverse_max: [
                inverse[0].max_lane(),
                inverse[1].max_lane(),
                inverse[2].max_lane(),
            ],
            t_min: t_min.min_lane(),
            t_max: t_max.max_lane(),
        })
    }
}

/// A stack entry's lanes take its low bits; a leaf's item count (0 for an inner node) the
/// others.
const LANE_BITS: u32 = 8;

const LANE_COUNT: [u8; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];

/// Set bits of an eight-lane mask, by table (count_ones is a library call without POPCNT).
#[inline(always)]
fn lane_count(mask: u32) -> u32 {
    (LANE_COUNT[(mask & 15) as usize] + LANE_COUNT[(mask >> 4 & 15) as usize]) as u32
}

/// The packet walk's leaf test from a test of one item for one lane, `test(slot, lane, ray)`:
/// lane by lane, each lane's items in order.
#[inline(always)]
pub(super) fn lane_by_lane<const N: usize, T, F>(
    mut test: F,
) -> impl FnMut(u32, u32, u32, &mut [Ray; N], &mut PacketHits<T, N>, &mut u64) -> bool
where
    F: FnMut(u32, usize, &Ray) -> Option<(f32, T)>,
{
    #[inline(always)]
    move |first, count, mut lanes, rays, best, hits| {
        let mut hit = false;
        while lanes != 0 {
            let lane = (lanes.trailing_zeros() as usize) & (N - 1);
            lanes &= lanes - 1;
            for slot in first..first + count {
                if let Some((t, payload)) = test(slot, lane, &rays[lane]) {
                    *hits += 1;
                    rays[lane].t_max = t;
                    best[lane] = Some((slot, payload));
                    hit = true;
                }
            }
        }
        hit
    }
}

/// The closest hits of the lanes of `active` among `nodes` (root first, not empty), a leaf
/// at a time: `leaf(first, count, lanes, rays, best, hits)` tests the leaf's items in order
/// for each lane of `lanes` (as a single ray tests them), shrinking a lane's `t_max` to each
/// nearer hit, which it puts in `best` and counts in `hits`; it says whether any lane hit.
/// Leaf children are tested before inner ones, and inner ones are visited nearest first by
/// their first lane's entry. Nodes visited count once for each lane that entered them. S is
/// the stack's depth: W - 1 pushes a level.
#[inline(always)]
pub(super) fn closest_packet<Node, const W: usize, L, const N: usize, const S: usize, T, F>(
    nodes: &[Node],
    rays: &mut [Ray; N],
    active: u32,
    stats: &mut RayStats,
    mut leaf: F,
) -> [Option<(u32, T)>; N]
where
    Node: PacketNode<W>,
    L: Lanes<N>,
    T: Copy,
    F: FnMut(u32, u32, u32, &mut [Ray; N], &mut PacketHits<T, N>, &mut u64) -> bool,
{
    let mut best: [Option<(u32, T)>; N] = [None; N];
    let active = active & ((1u32 << N) - 1);
    if nodes.is_empty() || active == 0 {
        return best;
    }
    let inverses: [Vec3; N] =
        std::array::from_fn(|i| crate::geometry::safe_inverse(rays[i].direction));
    let origin = [
        L::from_fn(|i| rays[i].origin.x),
        L::from_fn(|i| rays[i].origin.y),
        L::from_fn(|i| rays[i].origin.z),
    ];
    let inverse = [
        L::from_fn(|i| inverses[i].x),
        L::from_fn(|i| inverses[i].y),
        L::from_fn(|i| inverses[i].z),
    ];
    let t_min = L::from_fn(|i| rays[i].t_min);
    let mut t_max = L::from_fn(|i| rays[i].t_max);
    let bounds = PacketBounds::of(&origin, &inverse, t_min, t_max);
    let first_lane = |mask: u32| (mask.trailing_zeros() as usize) & (N - 1);
    // (child, lanes entering it with a leaf's item count above them, their entry distances)
    let mut stack = Stack::<(u32, u32, L), S>::new();
    let mut top = 0usize;
    // What the walk takes next: a node (`count` 0) or a leaf's items, and the lanes taking it.
    let (mut index, mut mask, mut count) = (0u32, active, 0u32);
    let (mut visited, mut tests, mut hits) = (0u64, 0u64, 0u64);
    loop {
        if count != 0 {
            // A leaf: each lane's items in order (as a single ray tests them). The one call
            // of `leaf`, so that it is inlined.
            tests += (count * lane_count(mask)) as u64;
            if leaf(index, count, mask, rays, &mut best, &mut hits) {
                t_max = L::from_fn(|i| rays[i].t_max);
            }
        } else {
            visited += lane_count(mask) as u64;
            let node = &nodes[index as usize];
            let present = match &bounds {
                Some(bounds) => node.candidates(bounds),
                None => node.inner() | node.leaves(),
            };
            let mut entered = [0u32; W];
            // Written for each candidate child, read only where `entered` is not 0.
            let mut near = [std::mem::MaybeUninit::<L>::uninit(); W];
            let mut candidates = present;
            while candidates != 0 {
                let c = (candidates.trailing_zeros() as usize) & (W - 1);
                candidates &= candidates - 1;
                let mut lo = t_min;
                let mut hi = t_max;
                for axis in 0..3 {
                    let t0 = L::splat(node.min(axis, c))
                        .sub(origin[axis])
                        .mul(inverse[axis]);
                    let t1 = L::splat(node.max(axis, c))
                        .sub(origin[axis])
                        .mul(inverse[axis]);
                    lo = lo.max(t0.min(t1));
                    hi = hi.min(t0.max(t1));
                }
                entered[c] = lo.le_mask(hi) & mask;
                near[c] = std::mem::MaybeUninit::new(lo);
            }
            // SAFETY (each read): `near[c]` was written where `entered[c]` is not 0, the only
            // reads. No closure: it would not inherit the caller's AVX.
            // The children some lane enters, nearest first by the first lane's entry, leaves
            // and inner nodes alike (a wide node's leaves can be a four-wide node's
            // grandchildren, beyond a nearer inner child): the nearest is taken next, the
            // others pushed far to near, a leaf with its item count.
            let mut order = [0usize; W];
            let mut keys = [0.0f32; W];
            let mut n = 0;
            let mut children = present;
            while children != 0 {
                let c = (children.trailing_zeros() as usize) & (W - 1);
                children &= children - 1;
                if entered[c] == 0 {
                    continue;
                }
                let key = unsafe { near[c].assume_init() }.lane(first_lane(entered[c]));
                let mut k = n;
                while k > 0 && keys[k - 1] > key {
                    order[k] = order[k - 1];
                    keys[k] = keys[k - 1];
                    k -= 1;
                }
                order[k] = c;
                keys[k] = key;
                n += 1;
            }
            let count_of = |c: usize| {
                if node.leaves() & (1 << c) != 0 {
                    node.count(c)
                } else {
                    0
                }
            };
            if n > 0 {
                for &c in order[1..n].iter().rev() {
                    if top < S {
                        let lanes = entered[c] | count_of(c) << LANE_BITS;
                        stack.set(
                            top,
                            (node.child(c), lanes, unsafe { near[c].assume_init() }),
                        );
                        top += 1;
                    }
                }
                let c = order[0];
                (index, mask, count) = (node.child(c), entered[c], count_of(c));
                continue;
            }
        }
        // Pop, dropping lanes whose closest hit is now nearer than the child's box.
        loop {
            if top == 0 {
                stats.bvh_nodes_visited += visited;
                stats.intersection_tests += tests;
                stats.intersection_hits += hits;
                return best;
            }
            top -= 1;
            let (candidate, packed, entry) = stack.get(top);
            let still = packed & ((1 << LANE_BITS) - 1) & entry.le_mask(t_max);
            if still != 0 {
                (index, mask, count) = (candidate, still, packed >> LANE_BITS);
                break;
            }
        }
    }
}
