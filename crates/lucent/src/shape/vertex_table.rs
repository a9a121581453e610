//! Per-vertex attributes shared by many triangles (a mesh's, or a file's smooth triangles): one
//! heap allocation holding a header and (boxed beside it) the vertices' floats. A table of at
//! most 65,536 entries and vertices is *named*: it takes one of [`NAMED_SLOTS`] numbers in a
//! process-wide register, and each triangle keeps that number and its three corners' vertex
//! numbers in its spare words ([`super::triangle`]), so the table holds nothing per triangle.
//! Without a free number, or for a larger table, the allocation also holds an entry per
//! triangle with its corners and its own number (from which the header is found), narrow
//! (four `u16`, 8 bytes) or wide (four `u32`, 16 bytes), and a triangle keeps its entry's
//! address. A smooth triangle then costs its share of the vertices (a vertex of a closed mesh
//! is shared by about six triangles), and an entry only without a number, instead of a 48-byte
//! heap block of its own. The table counts its references, as an `Arc` does;
//! [`SharedVertices`] gathers a reader's smooth triangles into tables.

use super::triangle::{table_normal, COLORS, NORMALS};
use super::Shape;
use crate::word_hash::WordHasher;
use glam::Vec3;
use std::alloc::{self, Layout};
use std::hash::Hasher;
use std::ptr::NonNull;
use std::sync::atomic::{self, AtomicPtr, AtomicUsize, Ordering};

/// A wide entry: a triangle's corners' vertex numbers, then the entry's own number.
type WideEntry = [u32; 4];
/// A narrow entry, the same numbers in 16 bits.
type NarrowEntry = [u16; 4];

/// The most entries, and the most vertices, of a table with narrow entries.
const NARROW_LIMIT: usize = 1 << 16;

/// A triangle's entry in a table: its address, with bit [`NARROW_BIT`] set for a narrow one.
/// Every entry is at least 8-byte aligned, so the bit is free; a triangle stores the tagged
/// address as it is, and the tag comes back with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Entry(NonNull<u8>);

const NARROW_BIT: usize = 4;
const _: () = assert!(std::mem::align_of::<NarrowEntry>() <= 8 && NARROW_BIT < 8);

impl Entry {
    /// The tagged address, for a triangle to keep.
    pub(super) fn address(self) -> *const u8 {
        self.0.as_ptr()
    }

    /// The entry whose tagged address is `address` (as [`Entry::address`] gave it), if not null.
    pub(super) fn from_address(address: *mut u8) -> Option<Entry> {
        NonNull::new(address).map(Entry)
    }

    pub(super) fn is_narrow(self) -> bool {
        self.0.as_ptr().addr() & NARROW_BIT != 0
    }

    /// The entry's own address, without the tag.
    fn untagged(self) -> NonNull<u8> {
        // Clearing bit 2 of an address at least 8-byte aligned plus 4 stays inside the entry.
        self.0
            .map_addr(|a| std::num::NonZeroUsize::new(a.get() & !NARROW_BIT).unwrap_or(a))
    }

    /// The three corners and the entry's own number.
    ///
    /// # Safety
    /// The entry is alive (its holder's reference is held).
    unsafe fn numbers(self) -> ([u32; 3], usize) {
        let at = self.untagged();
        // SAFETY: as the caller promises; the tag says which kind of entry lies there.
        unsafe {
            if self.is_narrow() {
                let e = at.cast::<NarrowEntry>().as_ref();
                ([e[0] as u32, e[1] as u32, e[2] as u32], e[3] as usize)
            } else {
                let e = at.cast::<WideEntry>().as_ref();
                ([e[0], e[1], e[2]], e[3] as usize)
            }
        }
    }

    /// The bytes of an entry of its kind.
    fn bytes(self) -> usize {
        entry_bytes(self.is_narrow())
    }
}

/// Whether a table of `entries` entries and `vertices` vertices has narrow entries.
fn is_narrow(entries: usize, vertices: usize) -> bool {
    entries <= NARROW_LIMIT && vertices <= NARROW_LIMIT
}

fn entry_bytes(narrow: bool) -> usize {
    if narrow {
        std::mem::size_of::<NarrowEntry>()
    } else {
        std::mem::size_of::<WideEntry>()
    }
}

#[repr(C, align(16))]
struct Header {
    /// Entries held by triangles, plus one for each [`VertexTable`] handle.
    references: AtomicUsize,
    /// The fields each vertex has (the triangle's field flags).
    present: u32,
    /// Floats per vertex.
    stride: u32,
    /// The triangles the table was made for (entries after the header unless it is named).
    entries: u32,
    /// The entries are narrow ([`NarrowEntry`]), else wide.
    narrow: bool,
    /// Whether a vertex normal is zero (standing for the face normal): only then need a
    /// triangle look for one.
    zero_normals: bool,
    /// The table's number in the register, or [`NO_SLOT`]: then it has entries.
    slot: u16,
    vertices: Box<[f32]>,
}

const HEADER_BYTES: usize = std::mem::size_of::<Header>();
// The entries follow the header, each aligned as it needs and at least to 8 bytes (the tag).
const _: () = assert!(HEADER_BYTES.is_multiple_of(16));
const _: () = assert!(std::mem::size_of::<NarrowEntry>() == 8);
const _: () = assert!(std::mem::size_of::<WideEntry>() == 16);

/// The bits of a named table's number: what a triangle's spare words hold beside three 16-bit
/// corners.
pub(super) const NAMED_SLOT_BITS: u32 = 11;
/// How many tables can be named at once; one made while every number is taken has entries.
pub(super) const NAMED_SLOTS: usize = 1 << NAMED_SLOT_BITS;
/// A header's slot field when the table has no number.
const NO_SLOT: u16 = u16::MAX;
const _: () = assert!(NAMED_SLOTS <= NO_SLOT as usize);

/// A triangle's hold on a named table: the table's number and the triangle's corners' vertex
/// numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Named {
    pub(super) slot: u16,
    pub(super) corners: [u16; 3],
}

/// What a triangle holds of a table, with one of its references.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reference {
    Named(Named),
    Entry(Entry),
}

/// Stands in a taken number's place until its header is written (it holds its own number).
const PLACEHOLDER: *mut Header = NonNull::<Header>::dangling().as_ptr();

/// The named tables' headers by number; null for a free number.
struct Register {
    headers: [AtomicPtr<Header>; NAMED_SLOTS],
    /// Where the next search for a free number starts.
    next: AtomicUsize,
    /// How many numbers are taken: a full register answers at once, so that a scene of many
    /// more tables than numbers does not search it for each.
    taken: AtomicUsize,
}

static REGISTER: Register = Register::new();

impl Register {
    const fn new() -> Register {
        Register {
            headers: [const { AtomicPtr::new(std::ptr::null_mut()) }; NAMED_SLOTS],
            next: AtomicUsize::new(0),
            taken: AtomicUsize::new(0),
        }
    }

    /// A free number, held by the placeholder until [`Register::publish`]; None when every
    /// number is taken (or was a moment ago: that table keeps entries).
    fn take(&self) -> Option<u16> {
        if self.taken.load(Ordering::Relaxed) >= NAMED_SLOTS {
            return None;
        }
        let start = self.next.load(Ordering::Relaxed);
        let slot = (0..NAMED_SLOTS)
            .map(|i| (start + i) % NAMED_SLOTS)
            .find(|&slot| {
                let at = &self.headers[slot];
                // A plain load first: the atomic exchange only where the number looks free.
                at.load(Ordering::Relaxed).is_null()
                    && at
                        .compare_exchange(
                            std::ptr::null_mut(),
                            PLACEHOLDER,
                            Ordering::Relaxed,
                            Ordering::Relaxed,
                        )
                        .is_ok()
            })?;
        self.taken.fetch_add(1, Ordering::Relaxed);
        self.next.store((slot + 1) % NAMED_SLOTS, Ordering::Relaxed);
        Some(slot as u16)
    }

    /// Gives the taken number `slot` to `header`, which is fully written.
    fn publish(&self, slot: u16, header: NonNull<Header>) {
        if let Some(at) = self.headers.get(slot as usize) {
            // Release: whoever reads the number from a triangle sees the header written.
            at.store(header.as_ptr(), Ordering::Release);
        }
    }

    /// The header named `slot`, if any (the placeholder for a number taken but not yet
    /// published, which no triangle holds).
    #[inline]
    fn header(&self, slot: u16) -> Option<NonNull<Header>> {
        NonNull::new(self.headers.get(slot as usize)?.load(Ordering::Acquire))
    }

    /// Frees the number `slot` (nothing for a number not taken, or [`NO_SLOT`]).
    fn free(&self, slot: u16) {
        if let Some(at) = self.headers.get(slot as usize) {
            if !at.swap(std::ptr::null_mut(), Ordering::Release).is_null() {
                self.taken.fetch_sub(1, Ordering::Relaxed);
            }
        }
    }
}

/// A handle on a table: one reference, given back when dropped.
pub struct VertexTable {
    header: NonNull<Header>,
    /// A named table's corners, by triangle, for [`VertexTable::entry`] to hand out (the
    /// table keeps none); empty for a table with entries.
    corners: Box<[[u16; 3]]>,
}

// SAFETY: after `new` a table changes only its atomic count, and its vertices are a
// `Box<[f32]>`, which is `Send + Sync`: as for an `Arc<[f32]>`.
unsafe impl Send for VertexTable {}
unsafe impl Sync for VertexTable {}

impl VertexTable {
    /// A table of `vertices` (`stride` floats each, the fields of `present`) for triangles
    /// with the corners of `corners`, in order, named when it can be; None when a corner names
    /// no vertex, or the sizes do not fit.
    pub(super) fn new(
        present: u32,
        stride: usize,
        vertices: Vec<f32>,
        corners: &[[u32; 3]],
    ) -> Option<VertexTable> {
        Self::make(present, stride, vertices, corners, true)
    }

    /// [`VertexTable::new`] with entries, never named.
    #[cfg(test)]
    fn with_entries(
        present: u32,
        stride: usize,
        vertices: Vec<f32>,
        corners: &[[u32; 3]],
    ) -> Option<VertexTable> {
        Self::make(present, stride, vertices, corners, false)
    }

    fn make(
        present: u32,
        stride: usize,
        vertices: Vec<f32>,
        corners: &[[u32; 3]],
        may_name: bool,
    ) -> Option<VertexTable> {
        if stride == 0 || !vertices.len().is_multiple_of(stride) {
            return None;
        }
        let count = vertices.len() / stride;
        if corners.iter().flatten().any(|&c| c as usize >= count) {
            return None;
        }
        let entries = u32::try_from(corners.len()).ok()?;
        let narrow = is_narrow(corners.len(), count);
        let zero_normals = present & NORMALS != 0
            && vertices
                .chunks_exact(stride)
                .any(|v| v.get(..3) == Some(&[0.0; 3][..]));
        let stride = u32::try_from(stride).ok()?;
        let slot = (may_name && narrow)
            .then(|| REGISTER.take())
            .flatten()
            .unwrap_or(NO_SLOT);
        let Some(layout) = layout(corners.len(), narrow, slot) else {
            REGISTER.free(slot);
            return None;
        };
        // SAFETY: the layout's size is at least the header's, never zero.
        let base = unsafe { alloc::alloc(layout) };
        let Some(base) = NonNull::new(base) else {
            alloc::handle_alloc_error(layout)
        };
        let header = base.cast::<Header>();
        // SAFETY: the allocation holds the header and, unless named, `entries` entries after
        // it, all aligned.
        unsafe {
            header.as_ptr().write(Header {
                references: AtomicUsize::new(1),
                present,
                stride,
                entries,
                narrow,
                zero_normals,
                slot,
                vertices: vertices.into_boxed_slice(),
            });
            let first = base.as_ptr().add(HEADER_BYTES);
            // A named table's triangles keep their corners; the others' entries hold them.
            if slot == NO_SLOT && narrow {
                // Every number is below 2^16: the corners name vertices, k an entry.
                let first = first.cast::<NarrowEntry>();
                for (k, c) in corners.iter().enumerate() {
                    first
                        .add(k)
                        .write([c[0] as u16, c[1] as u16, c[2] as u16, k as u16]);
                }
            } else if slot == NO_SLOT {
                let first = first.cast::<WideEntry>();
                for (k, c) in corners.iter().enumerate() {
                    first.add(k).write([c[0], c[1], c[2], k as u32]);
                }
            }
        }
        let corners = if slot == NO_SLOT {
            Box::default()
        } else {
            REGISTER.publish(slot, header);
            // Narrow: every corner is below 2^16.
            corners.iter().map(|c| c.map(|v| v as u16)).collect()
        };
        Some(VertexTable { header, corners })
    }

    /// Triangle `k`'s hold on the table, with one reference more, for the triangle to give
    /// back with [`release`]; None past the last triangle.
    pub(super) fn entry(&self, k: u32) -> Option<Reference> {
        // SAFETY: the handle holds a reference, so the header is alive.
        let header = unsafe { self.header.as_ref() };
        if k >= header.entries {
            return None;
        }
        if header.slot != NO_SLOT {
            let corners = *self.corners.get(k as usize)?;
            retain_header(header);
            return Some(Reference::Named(Named {
                slot: header.slot,
                corners,
            }));
        }
        retain_header(header);
        let offset = HEADER_BYTES + k as usize * entry_bytes(header.narrow);
        // SAFETY: entry k lies inside the allocation (k < entries); the tag is bit 2 of an
        // address that is a multiple of 8, so the tagged address is inside the entry too.
        let at = unsafe { self.header.cast::<u8>().add(offset) };
        Some(Reference::Entry(Entry(if header.narrow {
            at.map_addr(|a| a | NARROW_BIT)
        } else {
            at
        })))
    }

    /// Whether the table is named (its triangles keep no entry).
    #[cfg(test)]
    pub(super) fn is_named(&self) -> bool {
        // SAFETY: the handle holds a reference.
        unsafe { self.header.as_ref() }.slot != NO_SLOT
    }
}

impl Drop for VertexTable {
    fn drop(&mut self) {
        // SAFETY: the handle's own reference, given back once.
        unsafe { release_header(self.header) }
    }
}

/// The allocation of a table of `entries` triangles, narrow or wide, named `slot` (then
/// without entries) or not.
fn layout(entries: usize, narrow: bool, slot: u16) -> Option<Layout> {
    let held = if slot == NO_SLOT { entries } else { 0 };
    let bytes = held
        .checked_mul(entry_bytes(narrow))?
        .checked_add(HEADER_BYTES)?;
    Layout::from_size_align(bytes, std::mem::align_of::<Header>()).ok()
}

fn retain_header(header: &Header) {
    // As `Arc::clone`: a new reference is made from a held one, so no ordering is needed; a
    // count that would wrap aborts.
    if header.references.fetch_add(1, Ordering::Relaxed) > isize::MAX as usize {
        std::process::abort();
    }
}

/// Gives back one reference to the table at `header`, freeing it (and its number) with the
/// last.
///
/// # Safety
/// The caller holds that reference and does not use it again.
unsafe fn release_header(header: NonNull<Header>) {
    // SAFETY: the reference held keeps the header alive until here.
    let (entries, narrow, slot) = {
        let h = unsafe { header.as_ref() };
        // As `Arc`'s drop: Release here and Acquire before freeing order every use before.
        if h.references.fetch_sub(1, Ordering::Release) != 1 {
            return;
        }
        atomic::fence(Ordering::Acquire);
        (h.entries as usize, h.narrow, h.slot)
    };
    // No triangle names the table any more; the number goes before the memory.
    REGISTER.free(slot);
    // SAFETY: the last reference: nothing else reads the table; it was allocated with this
    // layout by `make`, whose `layout` call succeeded for the same count.
    unsafe {
        std::ptr::drop_in_place(header.as_ptr());
        if let Some(layout) = layout(entries, narrow, slot) {
            alloc::dealloc(header.as_ptr().cast(), layout);
        }
    }
}

/// The header of the table that `reference` holds.
///
/// # Safety
/// `reference` came from [`VertexTable::entry`] and is still held.
unsafe fn header_of(reference: Reference) -> Option<NonNull<Header>> {
    match reference {
        Reference::Named(named) => REGISTER.header(named.slot),
        // SAFETY: as the caller promises.
        Reference::Entry(entry) => Some(unsafe { header_at(entry, entry.numbers().1) }),
    }
}

/// The header of the table holding `entry`, whose own number is `k`.
///
/// # Safety
/// As [`header_of`], and `k` is the entry's fourth number.
unsafe fn header_at(entry: Entry, k: usize) -> NonNull<Header> {
    // SAFETY: entry k lies that far after its table's header.
    unsafe {
        entry
            .untagged()
            .sub(HEADER_BYTES + k * entry.bytes())
            .cast()
    }
}

/// Cuts `corners` (each naming one of `count` vertices) into runs of consecutive triangles of at
/// most [`NARROW_LIMIT`] triangles and vertices, and hands each run to `each`: its
/// first triangle, its corners numbered among its own vertices, and those vertices (their
/// numbers among all). None when a corner names no vertex, or `each` says None.
pub(super) fn for_each_run(
    count: usize,
    corners: &[[u32; 3]],
    mut each: impl FnMut(usize, &[[u32; 3]], &[u32]) -> Option<()>,
) -> Option<()> {
    // The run's number of each vertex it has, u32::MAX for the others.
    let mut local = vec![u32::MAX; count];
    let (mut used, mut run) = (Vec::new(), Vec::new());
    let mut first = 0;
    for (k, c) in corners.iter().enumerate() {
        let fresh = |v: u32| local.get(v as usize).map(|&l| l == u32::MAX);
        let new = [c[0], c[1], c[2]]
            .iter()
            .enumerate()
            .map(|(i, &v)| Some((fresh(v)? && !c[..i].contains(&v)) as usize))
            .sum::<Option<usize>>()?;
        if run.len() == NARROW_LIMIT || used.len() + new > NARROW_LIMIT {
            each(first, &run, &used)?;
            used.drain(..)
                .for_each(|v: u32| local[v as usize] = u32::MAX);
            run.clear();
            first = k;
        }
        run.push(c.map(|v| {
            let l = &mut local[v as usize];
            if *l == u32::MAX {
                *l = used.len() as u32;
                used.push(v);
            }
            *l
        }));
    }
    if !run.is_empty() {
        each(first, &run, &used)?;
    }
    Some(())
}

/// One reference more for a copy of `reference`'s holder.
///
/// # Safety
/// As [`header_of`].
pub(super) unsafe fn retain(reference: Reference) {
    // SAFETY: as the caller promises.
    if let Some(header) = unsafe { header_of(reference) } {
        // SAFETY: the reference held keeps the header alive.
        retain_header(unsafe { header.as_ref() });
    }
}

/// Gives back the reference that `reference`'s holder held.
///
/// # Safety
/// As [`header_of`]; the holder does not use `reference` again.
pub(super) unsafe fn release(reference: Reference) {
    // SAFETY: as the caller promises.
    if let Some(header) = unsafe { header_of(reference) } {
        // SAFETY: the holder's reference, given back once.
        unsafe { release_header(header) }
    }
}

/// What a triangle reads through its hold on a table: the fields its vertices have, the
/// vertices (`stride` floats each), its corners' vertex numbers, and whether any vertex normal
/// is zero.
#[derive(Clone, Copy)]
pub(super) struct SharedCorners<'a> {
    pub(super) present: u32,
    pub(super) stride: usize,
    pub(super) vertices: &'a [f32],
    pub(super) corners: [u32; 3],
    pub(super) zero_normals: bool,
}

/// `reference`'s corners (None only for a number that names no table, which a held reference
/// never is).
///
/// # Safety
/// As [`header_of`], and the result does not outlive the reference (its holder's borrow).
#[inline]
pub(super) unsafe fn corners<'a>(reference: Reference) -> Option<SharedCorners<'a>> {
    // SAFETY: as the caller promises; the header and entries are not written after `new`.
    let (corners, header) = unsafe {
        match reference {
            Reference::Named(named) => (
                named.corners.map(u32::from),
                REGISTER.header(named.slot)?.as_ref(),
            ),
            Reference::Entry(entry) => {
                let (corners, k) = entry.numbers();
                (corners, header_at(entry, k).as_ref())
            }
        }
    };
    Some(SharedCorners {
        present: header.present,
        stride: header.stride as usize,
        vertices: &header.vertices,
        corners,
        zero_normals: header.zero_normals,
    })
}

/// The heap bytes that are `reference`'s share: its entry, if it has one, and its part of the
/// header and vertices.
///
/// # Safety
/// As [`header_of`].
pub(super) unsafe fn share_bytes(reference: Reference) -> usize {
    // SAFETY: as the caller promises.
    let Some(header) = (unsafe { header_of(reference) }) else {
        return 0;
    };
    // SAFETY: the reference held keeps the header alive.
    let header = unsafe { header.as_ref() };
    let table = HEADER_BYTES + std::mem::size_of_val(&*header.vertices);
    let entry = match reference {
        Reference::Named(_) => 0,
        Reference::Entry(entry) => entry.bytes(),
    };
    entry + table / (header.entries as usize).max(1)
}

/// Smooth triangles' vertex normals (and colours), gathered as a reader makes the triangles
/// (flat), equal vertices stored once, and given to the triangles in shared [`VertexTable`]s by
/// [`SharedVertices::share`] (a file's `pp` triangles: teapot40's 102,080 have 53,005 distinct
/// vertex normals). Triangles with colours and those without go to two tables.
#[derive(Default)]
pub struct SharedVertices {
    normals: Gathered<3>,
    coloured: Gathered<6>,
}

impl SharedVertices {
    /// Notes that the triangle at `slot` of the shapes later given to [`Self::share`] has the
    /// vertex normals `normals`, which are normalised here as [`super::Triangle::with_normals`]
    /// does; one that cannot be is stored as zero, which stands for the face normal.
    pub fn add(&mut self, slot: usize, normals: [Vec3; 3]) {
        self.normals
            .add(slot, normals.map(|n| table_normal(n).to_array()));
    }

    /// [`Self::add`] for a triangle with vertex colours too.
    pub fn add_coloured(&mut self, slot: usize, normals: [Vec3; 3], colors: [Vec3; 3]) {
        let vertex = |k: usize| {
            let (n, c) = (table_normal(normals[k]), colors[k]);
            [n.x, n.y, n.z, c.x, c.y, c.z]
        };
        self.coloured.add(slot, [vertex(0), vertex(1), vertex(2)]);
    }

    /// The distinct vertices noted since the last [`Self::share`].
    pub fn distinct(&self) -> usize {
        self.normals.distinct() + self.coloured.distinct()
    }

    /// Gives the triangles noted since the last call their attributes, and starts over.
    /// `shapes` holds the slots noted; one that is not a triangle is left alone.
    pub fn share(&mut self, shapes: &mut [Shape]) {
        self.normals.share(NORMALS, shapes);
        self.coloured.share(NORMALS | COLORS, shapes);
    }
}

/// Slots of [`Gathered::recent`]: 2^12.
const RECENT_BITS: u32 = 12;

/// Vertices of W floats (the fields of one set, in a table's order), repeats stored once, and
/// the triangles waiting for them.
struct Gathered<const W: usize> {
    floats: Vec<f32>,
    /// The vertices seen lately, by a hash of their bits, with their numbers (u32::MAX: none),
    /// a newer one replacing an older one in its slot. A file's repeats of a vertex come close
    /// together (the triangles around it), and a repeat missed is only stored twice.
    recent: Vec<([u32; W], u32)>,
    /// The triangles waiting: their places among the reader's shapes, and their corners.
    slots: Vec<usize>,
    corners: Vec<[u32; 3]>,
}

impl<const W: usize> Default for Gathered<W> {
    fn default() -> Self {
        Gathered {
            floats: Vec::new(),
            recent: Vec::new(),
            slots: Vec::new(),
            corners: Vec::new(),
        }
    }
}

impl<const W: usize> Gathered<W> {
    fn add(&mut self, slot: usize, vertices: [[f32; W]; 3]) {
        if self.recent.is_empty() {
            self.recent = vec![([0; W], u32::MAX); 1 << RECENT_BITS];
        }
        let corners = vertices.map(|v| {
            let key = v.map(f32::to_bits);
            let mut hasher = WordHasher::default();
            key.iter().for_each(|&word| hasher.write_u32(word));
            let at = (hasher.finish() >> (64 - RECENT_BITS)) as usize;
            match self.recent.get_mut(at) {
                Some((seen, number)) if *seen == key && *number != u32::MAX => *number,
                entry => {
                    let number = (self.floats.len() / W) as u32;
                    self.floats.extend_from_slice(&v);
                    if let Some(entry) = entry {
                        *entry = (key, number);
                    }
                    number
                }
            }
        });
        self.slots.push(slot);
        self.corners.push(corners);
    }

    fn distinct(&self) -> usize {
        self.floats.len() / W
    }

    fn share(&mut self, present: u32, shapes: &mut [Shape]) {
        if self.slots.is_empty() {
            return;
        }
        let floats = std::mem::take(&mut self.floats);
        self.recent.fill(([0; W], u32::MAX));
        // The triangles at `slots` get the table's entries in order.
        let give = |slots: &[usize], table: Option<VertexTable>, shapes: &mut [Shape]| {
            let Some(table) = table else { return };
            for (k, &slot) in slots.iter().enumerate() {
                if let Some(Shape::Triangle(t)) = shapes.get_mut(slot) {
                    t.share(&table, k as u32);
                }
            }
        };
        let count = floats.len() / W;
        if is_narrow(self.corners.len(), count) {
            let table = VertexTable::new(present, W, floats, &self.corners);
            give(&self.slots, table, shapes);
        } else {
            // Runs of narrow tables: more triangles or vertices than one holds.
            let _ = for_each_run(count, &self.corners, |first, run, used| {
                let mut own = Vec::with_capacity(used.len() * W);
                for &v in used {
                    own.extend_from_slice(floats.get(v as usize * W..(v as usize + 1) * W)?);
                }
                let table = VertexTable::new(present, W, own, run);
                give(self.slots.get(first..first + run.len())?, table, shapes);
                Some(())
            });
        }
        self.corners.clear();
        self.slots.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The references held on `table`: its count.
    fn references(table: &VertexTable) -> usize {
        unsafe { table.header.as_ref() }
            .references
            .load(Ordering::Relaxed)
    }

    #[test]
    fn a_table_is_freed_with_its_last_reference() {
        let floats = || vec![0.0, 0.0, 1.0, 0.0, 1.0, 0.0];
        for named in [true, false] {
            let table = if named {
                VertexTable::new(NORMALS, 3, floats(), &[[0, 1, 1]])
            } else {
                VertexTable::with_entries(NORMALS, 3, floats(), &[[0, 1, 1]])
            }
            .expect("a valid table");
            assert_eq!(table.is_named(), named);
            let header = table.header;
            let count = || {
                unsafe { header.as_ref() }
                    .references
                    .load(Ordering::Relaxed)
            };
            let reference = table.entry(0).expect("entry 0");
            assert_eq!(matches!(reference, Reference::Named(_)), named);
            assert_eq!(count(), 2);
            unsafe { retain(reference) };
            assert_eq!(count(), 3);
            let shared = unsafe { corners(reference) }.expect("a held table");
            assert_eq!((shared.corners, shared.stride), ([0, 1, 1], 3));
            assert_eq!(shared.vertices, &floats()[..]);
            assert!(!shared.zero_normals);
            // A named table's triangles keep no entry of 8 bytes.
            let entry = if named { 0 } else { 8 };
            assert_eq!(unsafe { share_bytes(reference) }, entry + HEADER_BYTES + 24);
            assert!(table.entry(1).is_none(), "one entry only");
            unsafe { release(reference) };
            drop(table);
            assert_eq!(count(), 1, "the entry's last holder keeps it");
            if let Reference::Named(n) = reference {
                assert_eq!(REGISTER.header(n.slot), Some(header), "still named");
            }
            unsafe { release(reference) };
            if let Reference::Named(n) = reference {
                // The number is free again (unless another test took it since).
                assert_ne!(REGISTER.header(n.slot), Some(header), "number freed");
            }
        }
    }

    #[test]
    fn a_register_hands_out_each_number_once_and_takes_back_freed_ones() {
        let register = Register::new();
        let mut taken: Vec<u16> = (0..NAMED_SLOTS)
            .map(|_| register.take().expect("a free number"))
            .collect();
        assert_eq!(register.take(), None, "every number taken");
        taken.sort_unstable();
        assert!(taken.iter().enumerate().all(|(k, &s)| s as usize == k));
        // A taken number names the placeholder until published, then its header.
        let header = NonNull::<Header>::dangling().map_addr(|a| a.saturating_add(16));
        assert_eq!(register.header(700), NonNull::new(PLACEHOLDER));
        register.publish(700, header);
        assert_eq!(register.header(700), Some(header));
        register.free(700);
        register.free(9);
        // A number freed twice, or one past the register, is freed once: two free, not three.
        register.free(9);
        register.free(NO_SLOT);
        assert_eq!(register.taken.load(Ordering::Relaxed), NAMED_SLOTS - 2);
        assert_eq!(register.header(700), None);
        let again = [register.take(), register.take()];
        assert!(again == [Some(700), Some(9)] || again == [Some(9), Some(700)]);
        assert_eq!(register.take(), None);
        assert_eq!(register.taken.load(Ordering::Relaxed), NAMED_SLOTS);
    }

    /// Every triangle of a table of `vertices` vertices (one float each: the vertex's number)
    /// and `entries` triangles (triangle k's corners: k, k + 1 and the last vertex, wrapped),
    /// named or with entries, reads back its corners and finds its table's vertices; gives
    /// whether the entries are narrow (a named table's are).
    fn entries_read_back(vertices: usize, entries: usize, named: bool) -> bool {
        let floats: Vec<f32> = (0..vertices).map(|v| v as f32).collect();
        let last = vertices as u32 - 1;
        let corner = |k: usize| [(k % vertices) as u32, ((k + 1) % vertices) as u32, last];
        let all: Vec<[u32; 3]> = (0..entries).map(corner).collect();
        let table = if named {
            VertexTable::new(COLORS, 1, floats, &all)
        } else {
            VertexTable::with_entries(COLORS, 1, floats, &all)
        }
        .expect("a valid table");
        let narrow = unsafe { table.header.as_ref() }.narrow;
        assert_eq!(
            table.is_named(),
            named && narrow,
            "only a narrow table is named"
        );
        for k in (0..entries).step_by(entries / 61 + 1).chain([entries - 1]) {
            let reference = table.entry(k as u32).expect("an entry");
            let shared = unsafe { corners(reference) }.expect("a held table");
            assert_eq!(shared.corners, corner(k), "entry {k} of {entries}");
            assert_eq!(shared.vertices.len(), vertices);
            assert_eq!(shared.vertices[last as usize], last as f32);
            assert_eq!(unsafe { header_of(reference) }, Some(table.header));
            match reference {
                Reference::Entry(entry) => assert_eq!(entry.is_narrow(), narrow),
                Reference::Named(n) => assert_eq!(n.slot, unsafe { table.header.as_ref() }.slot),
            }
            unsafe { release(reference) };
        }
        assert_eq!(references(&table), 1, "every entry's reference given back");
        narrow
    }

    #[test]
    fn entries_are_narrow_up_to_65536_entries_and_vertices() {
        for named in [false, true] {
            assert!(entries_read_back(3, 5, named));
            // At the limits: corner 65,535 and entry 65,535 still fit in 16 bits.
            assert!(entries_read_back(1 << 16, 1 << 16, named));
            // One vertex or one entry more: wide, and the numbers above 2^16 read back.
            assert!(!entries_read_back((1 << 16) + 1, 100, named));
            assert!(!entries_read_back(7, (1 << 16) + 1, named));
            assert!(!entries_read_back(200_000, 200_000, named));
        }
    }

    #[test]
    fn a_corner_past_the_vertices_is_refused() {
        assert!(VertexTable::new(NORMALS, 3, vec![0.0; 6], &[[0, 1, 2]]).is_none());
        assert!(VertexTable::new(NORMALS, 3, vec![0.0; 7], &[[0, 1, 1]]).is_none());
        assert!(VertexTable::new(NORMALS, 0, vec![], &[]).is_none());
        // No entries at all is a valid (if useless) table.
        assert!(VertexTable::new(NORMALS, 3, vec![0.0; 3], &[]).is_some());
    }
}
