//! What the BVH build partitions: a reference per item (its box, its index and the class of
//! its test cost, 28 bytes) and the table of the build's distinct test costs. The references
//! and the shapes are resident together at the build's peak, so every byte of a reference is a
//! byte per primitive there.

use crate::geometry::Aabb;
use glam::{Vec3, Vec3A};

/// Bits of a reference's word that hold its item index; the bits above hold its cost class
/// (an entry of [`Weights`]' table), for builds of at most 2^27 items with at most
/// [`CLASSES`] distinct costs. Other builds keep the index alone and a cost per item.
const ITEM_BITS: u32 = 27;
const ITEM_MASK: u32 = (1 << ITEM_BITS) - 1;
/// Distinct test costs a reference's word can name: shapes have a few (one per kind).
pub(super) const CLASSES: usize = 1 << (32 - ITEM_BITS);

/// An item during the build: its bounds, its index and the class of its test cost, 28 bytes,
/// partitioned in place so the binning passes read memory in order. The cost itself (4 bytes
/// more per item, 8 MiB of mount10's peak, where the references and the shapes are resident
/// together) is in a table of the build's few distinct costs.
#[derive(Clone, Copy)]
#[repr(C)]
pub(super) struct Reference {
    pub(super) min: Vec3,
    pub(super) max: Vec3,
    pub(super) word: u32,
}

// The layout the two SIMD loads of `Reference::simd` read.
const _: () = assert!(std::mem::size_of::<Reference>() == 28);

impl Reference {
    #[inline(always)]
    pub(super) fn centroid(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    #[inline(always)]
    pub(super) fn simd(&self) -> (Vec3A, Vec3A) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            // Floats 0..4 and 3..7: min, and max after its first float.
            let (low, high) = Held::load(self).halves;
            // x y z, and z again in the fourth lane (not max.x or the word's bits).
            // SAFETY: SSE is part of the x86_64 baseline.
            let (min, max) = unsafe {
                (
                    _mm_shuffle_ps::<0b10_10_01_00>(low, low),
                    _mm_shuffle_ps::<0b10_10_01_00>(high, high),
                )
            };
            (Vec3A::from(min), Vec3A::from(max))
        }
        #[cfg(not(target_arch = "x86_64"))]
        (Vec3A::from(self.min), Vec3A::from(self.max))
    }
}

/// How the planner may add up test costs. Binning sums each bin's costs; in item order that sum
/// depends on how the items are split between threads or interleaved bin sets, unless every
/// partial sum is exact: integer costs (every shape but a sphere) whose total is at most 2^24.
/// Then any order gives the same bits, so the bins are filled four sets at a time and large
/// ranges in parallel; otherwise (spheres) the costs are added one item after another as they
/// always were. Either way the tree is the one the sequential build makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Sums {
    AnyOrder,
    InOrder,
}

/// The items' test costs as [`references`] finds them: by class (the table, the classes in
/// the references' words) or, for builds the words cannot hold, one per item by index.
pub(super) struct Costs {
    table: [f32; CLASSES],
    pub(super) per_item: Option<Vec<f32>>,
}

impl Costs {
    /// These costs, to be summed as `sums` says.
    pub(super) fn weights(&self, sums: Sums) -> Weights<'_> {
        Weights {
            sums,
            table: self.table,
            per_item: self.per_item.as_deref(),
        }
    }
}

/// How the planner reads the items' test costs and may add them up.
#[derive(Clone, Copy)]
pub(super) struct Weights<'a> {
    pub(super) sums: Sums,
    table: [f32; CLASSES],
    per_item: Option<&'a [f32]>,
}

impl Weights<'_> {
    /// The index of the item `r` refers to.
    #[inline(always)]
    pub(super) fn item(&self, r: &Reference) -> u32 {
        match self.per_item {
            None => r.word & ITEM_MASK,
            Some(_) => r.word,
        }
    }

    /// The test cost of the item `r` refers to.
    #[inline(always)]
    pub(super) fn of(&self, r: &Reference) -> f32 {
        match self.per_item {
            None => self.table[(r.word >> ITEM_BITS) as usize % CLASSES],
            Some(costs) => costs[r.word as usize],
        }
    }
}

/// A reference held in two SIMD registers while the partition moves it: floats 0..4 and 3..7
/// (the halves overlap by one float). Copied as a plain 28-byte value, it went through the
/// stack as two overlapping 16-byte stores whose bytes a 16-byte load then read back across
/// both, which the store buffer cannot forward: a stall per item, a third of mount10's build.
#[derive(Clone, Copy)]
pub(super) struct Held {
    #[cfg(target_arch = "x86_64")]
    halves: (std::arch::x86_64::__m128, std::arch::x86_64::__m128),
    #[cfg(not(target_arch = "x86_64"))]
    reference: Reference,
}

impl Held {
    #[inline(always)]
    pub(super) fn load(r: &Reference) -> Held {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            let p = r as *const Reference as *const f32;
            // SAFETY: floats 0..4 and 3..7 of a 28-byte `repr(C)` reference, inside it; SSE
            // is part of the x86_64 baseline.
            unsafe {
                Held {
                    halves: (_mm_loadu_ps(p), _mm_loadu_ps(p.add(3))),
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        Held { reference: *r }
    }

    #[inline(always)]
    pub(super) fn store(self, r: &mut Reference) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            let p = r as *mut Reference as *mut f32;
            // SAFETY: as in `load`; the halves came from one reference, so together they
            // write all of it, the shared float with the same bits twice (any float bits and
            // any word are a valid reference).
            unsafe {
                _mm_storeu_ps(p, self.halves.0);
                _mm_storeu_ps(p.add(3), self.halves.1);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            *r = self.reference;
        }
    }
}

/// One build reference per item, in item order, and the items' costs, each `scale` times the
/// cost `item_of` gives.
pub(super) fn references(
    count: usize,
    item_of: impl Fn(usize) -> (Aabb, f32) + Sync,
    scale: f32,
) -> (Vec<Reference>, Costs) {
    use rayon::prelude::*;
    use std::sync::Mutex;
    const CHUNK: usize = 4096;
    let packed = count <= ITEM_MASK as usize + 1;
    // The distinct costs' bits, in the order the threads meet them (any order gives every item
    // its own cost).
    let table: Mutex<Vec<u32>> = Mutex::new(Vec::with_capacity(CLASSES));
    let mut refs: Vec<Reference> = Vec::with_capacity(count);
    // In parallel: a million shapes' bounds are tens of milliseconds of serial work otherwise.
    let overflow = refs.spare_capacity_mut()[..count]
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(k, slots)| {
            // The classes this chunk has met (cost bits, class), so that items alternating
            // between kinds do not take the lock each.
            let mut known = [(0u32, 0usize); 8];
            let mut known_len = 0;
            let mut overflow = false;
            for (j, slot) in slots.iter_mut().enumerate() {
                let i = k * CHUNK + j;
                let (b, cost) = item_of(i);
                let bits = (cost * scale).to_bits();
                let class = match known[..known_len].iter().find(|e| e.0 == bits) {
                    Some(&(_, class)) => class,
                    None => {
                        let mut table = table.lock().unwrap_or_else(|e| e.into_inner());
                        // Past `CLASSES` the table only says that it overflowed (a cost per item
                        // follows), so a caller's million distinct costs are not searched.
                        let class = if table.len() > CLASSES {
                            CLASSES
                        } else {
                            table.iter().position(|&t| t == bits).unwrap_or_else(|| {
                                table.push(bits);
                                table.len() - 1
                            })
                        };
                        known[known_len.min(known.len() - 1)] = (bits, class);
                        known_len = (known_len + 1).min(known.len());
                        class
                    }
                };
                overflow |= class >= CLASSES;
                let word = if packed && class < CLASSES {
                    i as u32 | (class as u32) << ITEM_BITS
                } else {
                    i as u32
                };
                slot.write(Reference {
                    min: b.min,
                    max: b.max,
                    word,
                });
            }
            overflow
        })
        .reduce(|| false, |a, b| a || b);
    // SAFETY: the chunks above wrote every one of the first `count` slots.
    unsafe { refs.set_len(count) };
    let found = table.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut table = [0.0f32; CLASSES];
    for (entry, &bits) in table.iter_mut().zip(&found) {
        *entry = f32::from_bits(bits);
    }
    if packed && !overflow {
        return (
            refs,
            Costs {
                table,
                per_item: None,
            },
        );
    }
    // More distinct costs than a word can name (a caller's weights; no shape set has them), or
    // more items than its index bits: the plain index and a cost per item.
    refs.par_iter_mut()
        .with_min_len(CHUNK)
        .enumerate()
        .for_each(|(i, r)| r.word = i as u32);
    let per_item = (0..count)
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|i| item_of(i).1 * scale)
        .collect();
    (
        refs,
        Costs {
            table,
            per_item: Some(per_item),
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_reference_names_its_item_and_cost() {
        // Up to `CLASSES` distinct costs by class in the word, more by item.
        let n = 20_000;
        for distinct in [1usize, 5, CLASSES, CLASSES + 1, 300, n] {
            let cost = |i: usize| 0.25 * ((i * 7919) % distinct) as f32 + 1.0 / 3.0;
            let (refs, costs) = references(
                n,
                |i| {
                    let p = Vec3::splat(i as f32);
                    (Aabb::new(p, p + Vec3::ONE), cost(i))
                },
                1.0,
            );
            assert_eq!(
                costs.per_item.is_some(),
                distinct > CLASSES,
                "{distinct} costs"
            );
            let weights = costs.weights(Sums::InOrder);
            for (i, r) in refs.iter().enumerate() {
                assert_eq!(weights.item(r) as usize, i, "{distinct} costs");
                assert_eq!(
                    weights.of(r).to_bits(),
                    cost(i).to_bits(),
                    "{distinct} costs, item {i}"
                );
                assert_eq!(r.min.x, i as f32);
            }
        }
    }

    #[test]
    fn a_held_reference_is_stored_whole() {
        let r = Reference {
            min: Vec3::new(1.0, -2.0, 3.5),
            max: Vec3::new(f32::MAX, 0.0, -0.0),
            word: 0xdead_beef,
        };
        let mut out = Reference {
            min: Vec3::ZERO,
            max: Vec3::ZERO,
            word: 0,
        };
        Held::load(&r).store(&mut out);
        let bits = |r: &Reference| {
            (
                r.min.to_array().map(f32::to_bits),
                r.max.to_array().map(f32::to_bits),
                r.word,
            )
        };
        assert_eq!(bits(&out), bits(&r));
    }
}
