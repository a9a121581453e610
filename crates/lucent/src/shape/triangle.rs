//! Triangle with vertices p0, p1, p2: the points p0 + u (p1 - p0) + v (p2 - p0) with u, v >= 0 and
//! u + v <= 1, where u and v are the barycentric weights of vertices 1 and 2. Optional per-vertex
//! normals (interpolated for smooth shading), texture coordinates, colours, alphas and tangents,
//! in a block of the triangle's own or, for a mesh's or a file's many smooth triangles, in a
//! table of vertices they share ([`super::vertex_table`]).
//!
//! Scene syntax: NFF `p 3` (flat) and `pp 3` (with vertex normals); the triangles of a `mesh:`
//! (see [`super::mesh`]).
//!
//! Intersection is the watertight test of Woop, Benthin and Wald ("Watertight Ray/Triangle
//! Intersection", JCGT 2(1), 2013). The vertices are moved to the ray's origin, then sheared and
//! scaled so that the ray becomes the +z axis ([`RayShear`]); the ray meets the triangle when the
//! 2-D origin lies inside the projected triangle, which the signs of three 2-D edge functions
//! decide. Each edge function depends only on its edge's two projected vertices, and a neighbour
//! sharing the edge (bitwise equal vertices) computes exactly its negation. A nonzero f32 edge
//! function has the sign of the exact one (rounding is monotonic); one that rounds to 0 is
//! recomputed in f64, where products of f32 values are exact. So every sign is exact for the
//! projected vertices, which neighbours share: of the triangles around an edge or a vertex that
//! a ray passes through, at least one accepts it, and no ray slips through a closed mesh.

use super::vertex_table::{self, Entry, Named, Reference, SharedCorners, VertexTable};
use super::{LocalHit, Surface};
use crate::geometry::{Aabb, Ray};
use glam::{Vec2, Vec3, Vec3A, Vec4, Vec4Swizzles};

/// Per-vertex tangents of a normal-mapped triangle: xyz along increasing u, w = ±1 the
/// handedness, taken against the triangle's front side (the bitangent is w · n × t with n the
/// shading normal on the geometric normal's side).
pub type VertexTangents = [Vec4; 3];

pub struct Triangle {
    /// The vertices themselves, not edge vectors: watertightness needs the bitwise-equal shared
    /// vertices of a mesh, which v0 + (v1 - v0) need not reproduce. Stored by coordinate (the
    /// three x, the three y, the three z, then a tenth float), so the test loads each
    /// coordinate of the three vertices in one four-lane load. The tests ignore that load's
    /// fourth lane, so the tenth float (0.0 without attributes) carries the low bits of the
    /// attributes' address ([`Triangle::ATTRIBUTE_LOW_BITS`]).
    pub(super) columns: [f32; 10],
    /// The high bits of the attributes' address. The attributes are on the heap, in a block of
    /// the triangle's own or a shared table (only the kept hit reads them, so they stay out of
    /// the hot data), and the address of the block or of the triangle's entry in the table is
    /// kept in two 4-byte words instead of an 8-byte pointer: the triangle is then 44 bytes
    /// with 4-byte alignment, which makes [`super::Shape`] 48 bytes instead of 56 (8 bytes less
    /// per primitive of every kind: 16 MiB of mount10's peak). For a named table the two words
    /// hold the table's number and the corners instead ([`Triangle::NAMED_EXPONENT`]).
    attributes_high: u32,
}

// The layout the packing is for: 44 bytes, 4-byte aligned (so the enum's tag fits beside it).
const _: () = assert!(std::mem::size_of::<Triangle>() == 44);
const _: () = assert!(std::mem::align_of::<Triangle>() == 4);
// The attribute block's fields are read in place as these types, from consecutive f32.
const _: () = assert!(std::mem::size_of::<[Vec3; 3]>() == 36 && std::mem::align_of::<Vec3>() == 4);
const _: () = assert!(std::mem::size_of::<[Vec2; 3]>() == 24 && std::mem::align_of::<Vec2>() == 4);
// SAFETY (for `Send` and `Sync`, which the plain-number fields give automatically): a triangle
// owns its own block exactly as a `Box<[f32]>` field would (no sharing, freed by `Drop`,
// deep-copied by `Clone`), and holds a shared table's reference as an `Arc` would (an atomic count,
// data never written after it is made: `VertexTable`); both are `Send + Sync`.
const _: fn() = || {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Box<[f32]>>();
    send_sync::<VertexTable>();
};

/// The attributes a triangle's block holds: bit flags in its first float's bits, and each
/// field's size in floats, in the block's order.
pub(super) const NORMALS: u32 = 1;
const UVS: u32 = 2;
pub(super) const COLORS: u32 = 4;
const ALPHAS: u32 = 8;
const TANGENTS: u32 = 16;
const FIELDS: [(u32, usize); 5] = [
    (NORMALS, 9),
    (UVS, 6),
    (COLORS, 9),
    (ALPHAS, 3),
    (TANGENTS, 12),
];

/// Floats in the block of a triangle with every field.
const LARGEST_BLOCK: usize = {
    let (mut len, mut i) = (1, 0);
    while i < FIELDS.len() {
        len += FIELDS[i].1;
        i += 1;
    }
    len
};

/// Floats in a block holding the fields of `present`: its flags, then those fields.
fn block_len(present: u32) -> usize {
    1 + FIELDS
        .iter()
        .filter(|(field, _)| present & field != 0)
        .map(|(_, len)| len)
        .sum::<usize>()
}

/// A triangle's attribute block: the flags, then only the fields it has (a smooth triangle's
/// normals take 40 bytes where a struct of every optional field took 136).
#[derive(Clone, Copy)]
struct Block<'a>(&'a [f32]);

/// Where a triangle's attributes are read: a block of its own, or its entry in a table shared
/// with other triangles ([`VertexTable`]), whose vertices hold each field's per-vertex part in
/// the block's order (a normal, a uv, ...).
#[derive(Clone, Copy)]
enum View<'a> {
    Own(Block<'a>),
    Shared(SharedCorners<'a>),
}

/// For each set of fields (by their flags) and each field (by its flag's bit), where the
/// field's per-vertex part starts among a vertex's floats: the fields before it that are
/// present, a third of each one's length. A block holds the field's three corners from
/// 1 + 3 x this.
const VERTEX_OFFSETS: [[u8; 5]; 32] = {
    let mut offsets = [[0u8; 5]; 32];
    let mut present = 0;
    while present < 32 {
        let (mut start, mut i) = (0, 0);
        while i < FIELDS.len() {
            offsets[present][i] = start;
            if present as u32 & FIELDS[i].0 != 0 {
                start += (FIELDS[i].1 / 3) as u8;
            }
            i += 1;
        }
        present += 1;
    }
    offsets
};

impl<'a> View<'a> {
    /// The flags of the fields present.
    #[inline(always)]
    fn present(self) -> u32 {
        match self {
            View::Own(block) => block.0.first().map_or(0, |flags| flags.to_bits()),
            View::Shared(shared) => shared.present,
        }
    }

    /// `field`'s values at the three corners, N floats each, if it is present.
    #[inline(always)]
    fn values<const N: usize>(self, field: u32) -> Option<[[f32; N]; 3]> {
        let present = self.present();
        if present & field == 0 {
            return None;
        }
        let offset =
            VERTEX_OFFSETS[(present & 31) as usize][(field.trailing_zeros() % 5) as usize] as usize;
        let read = |floats: &[f32], start: usize| -> Option<[f32; N]> {
            floats.get(start..start + N)?.try_into().ok()
        };
        match self {
            View::Own(block) => {
                let start = 1 + 3 * offset;
                let floats = block.0.get(start..start + 3 * N)?;
                Some([read(floats, 0)?, read(floats, N)?, read(floats, 2 * N)?])
            }
            View::Shared(shared) => {
                let at =
                    |corner: u32| read(shared.vertices, corner as usize * shared.stride + offset);
                let [a, b, c] = shared.corners;
                Some([at(a)?, at(b)?, at(c)?])
            }
        }
    }

    /// The vertex normals; a zero one (a table's mark for a normal that could not be
    /// normalised) is the face normal, as [`Triangle::with_attributes`] makes it.
    #[inline(always)]
    fn normals(self, triangle: &Triangle) -> Option<[Vec3; 3]> {
        let normals = self.values::<3>(NORMALS)?.map(Vec3::from_array);
        // An own block holds the face normal itself, and so may a table.
        let zeros = matches!(self, View::Shared(shared) if shared.zero_normals);
        Some(if zeros && normals.contains(&Vec3::ZERO) {
            let face = triangle.face_normal();
            normals.map(|n| if n == Vec3::ZERO { face } else { n })
        } else {
            normals
        })
    }

    /// The uvs, when all three are finite (as [`Triangle::with_attributes`] keeps them).
    #[inline(always)]
    fn uvs(self) -> Option<[Vec2; 3]> {
        let uvs = self.values::<2>(UVS)?.map(Vec2::from_array);
        // An own block holds finite ones only.
        let shared = matches!(self, View::Shared(_));
        (!shared || uvs.iter().all(|uv| uv.is_finite())).then_some(uvs)
    }

    fn colors(self) -> Option<[Vec3; 3]> {
        Some(self.values::<3>(COLORS)?.map(Vec3::from_array))
    }

    fn alphas(self) -> Option<[f32; 3]> {
        Some(self.values::<1>(ALPHAS)?.map(|[a]| a))
    }

    /// The tangents, when all three are finite (as [`Triangle::with_attributes`] keeps them).
    fn tangents(self) -> Option<[Vec4; 3]> {
        let tangents = self.values::<4>(TANGENTS)?.map(Vec4::from_array);
        tangents.iter().all(|t| t.is_finite()).then_some(tangents)
    }

    fn unpack(self, triangle: &Triangle) -> TriangleAttributes {
        TriangleAttributes {
            normals: self.normals(triangle),
            uvs: self.uvs(),
            colors: self.colors(),
            alphas: self.alphas(),
            tangents: self.tangents(),
        }
    }
}

/// The block holding `attributes`' fields; None when it has none.
fn pack(attributes: &TriangleAttributes) -> Option<Box<[f32]>> {
    let a = attributes;
    let present = [
        (a.normals.is_some(), NORMALS),
        (a.uvs.is_some(), UVS),
        (a.colors.is_some(), COLORS),
        (a.alphas.is_some(), ALPHAS),
        (a.tangents.is_some(), TANGENTS),
    ]
    .iter()
    .filter(|(has, _)| *has)
    .fold(0, |bits, (_, field)| bits | field);
    if present == 0 {
        return None;
    }
    // Laid out on the stack, then one allocation of its size.
    let mut block = [0.0f32; LARGEST_BLOCK];
    let mut len = 0;
    let mut put = |floats: &[f32]| {
        block[len..len + floats.len()].copy_from_slice(floats);
        len += floats.len();
    };
    put(&[f32::from_bits(present)]);
    if let Some(n) = &a.normals {
        put(bytemuck::cast_slice(n));
    }
    if let Some(uvs) = &a.uvs {
        put(bytemuck::cast_slice(uvs));
    }
    if let Some(c) = &a.colors {
        put(bytemuck::cast_slice(c));
    }
    if let Some(alphas) = &a.alphas {
        put(alphas);
    }
    if let Some(t) = &a.tangents {
        put(bytemuck::cast_slice(t));
    }
    debug_assert_eq!(len, block_len(present));
    Some(block[..len].into())
}

/// A mesh's per-vertex attributes, each field absent or one value per vertex, for a table its
/// triangles share ([`shared_table`]).
#[derive(Clone, Copy, Default)]
pub(super) struct VertexFields<'a> {
    pub(super) normals: Option<&'a [Vec3]>,
    pub(super) uvs: Option<&'a [Vec2]>,
    pub(super) colors: Option<&'a [Vec3]>,
    pub(super) alphas: Option<&'a [f32]>,
}

/// A vertex normal as a table stores it: normalised as [`Triangle::with_attributes`] does, or
/// zero (standing for the face normal) where it cannot be.
pub(super) fn table_normal(n: Vec3) -> Vec3 {
    n.try_normalize().unwrap_or(Vec3::ZERO)
}

/// The heap bytes of an allocation of `bytes` (glibc's: 8 bytes of size, 16-byte steps, 32 at
/// least), to compare an own block with a share of a table.
fn heap_chunk(bytes: usize) -> usize {
    (bytes + 8).div_ceil(16).max(2) * 16
}

/// A mesh's tables: its triangles in runs (in order), run r's in `tables[r]`, each table of at
/// most 65,536 entries and vertices ([`vertex_table::for_each_run`]), so named (no entries) or,
/// without a free number, with 8-byte entries.
/// A vertex that triangles of two runs share is stored in both.
pub(super) struct SharedTables {
    /// Each run's first triangle and its table.
    tables: Vec<(usize, VertexTable)>,
}

impl SharedTables {
    /// Triangle `k`'s table and its entry there.
    pub(super) fn entry_of(&self, k: usize) -> Option<(&VertexTable, u32)> {
        let run = self
            .tables
            .partition_point(|(first, _)| *first <= k)
            .checked_sub(1)?;
        let (first, table) = self.tables.get(run)?;
        Some((table, (k - first) as u32))
    }

    /// How many tables there are.
    #[cfg(test)]
    pub(super) fn len(&self) -> usize {
        self.tables.len()
    }
}

/// The fields of `fields` that have `count` values.
fn present_fields(count: usize, fields: VertexFields) -> u32 {
    let has = |len: Option<usize>| len.is_some_and(|len| len == count);
    [
        (has(fields.normals.map(<[_]>::len)), NORMALS),
        (has(fields.uvs.map(<[_]>::len)), UVS),
        (has(fields.colors.map(<[_]>::len)), COLORS),
        (has(fields.alphas.map(<[_]>::len)), ALPHAS),
    ]
    .iter()
    .filter(|(has, _)| *has)
    .fold(0, |bits, (_, field)| bits | field)
}

/// The floats of `vertices`' fields of `present`, laid out as a table stores them (normals
/// normalised as [`Triangle::with_attributes`] would, or zero where they cannot be).
fn table_floats(
    fields: VertexFields,
    present: u32,
    vertices: impl ExactSizeIterator<Item = usize>,
) -> Option<Vec<f32>> {
    let stride = (block_len(present) - 1) / 3;
    let mut floats = Vec::with_capacity(vertices.len() * stride);
    for i in vertices {
        if let (Some(normals), true) = (fields.normals, present & NORMALS != 0) {
            floats.extend_from_slice(&table_normal(*normals.get(i)?).to_array());
        }
        if let (Some(uvs), true) = (fields.uvs, present & UVS != 0) {
            floats.extend_from_slice(&uvs.get(i)?.to_array());
        }
        if let (Some(colors), true) = (fields.colors, present & COLORS != 0) {
            floats.extend_from_slice(&colors.get(i)?.to_array());
        }
        if let (Some(alphas), true) = (fields.alphas, present & ALPHAS != 0) {
            floats.push(*alphas.get(i)?);
        }
    }
    Some(floats)
}

/// Tables of `count` vertices' `fields` for triangles of `corners` (triangle k's entry found by
/// [`SharedTables::entry_of`]), laid out as a [`View::Shared`] reads them and normalised as
/// [`Triangle::with_attributes`] would (a normal that cannot be is stored as zero: the face
/// normal). None when there is no field, a field's length is not `count`, a corner names no
/// vertex, or own blocks would take less memory (every triangle with vertices of its own).
pub(super) fn shared_tables(
    count: usize,
    fields: VertexFields,
    corners: &[[u32; 3]],
) -> Option<SharedTables> {
    let present = present_fields(count, fields);
    if present == 0 || corners.is_empty() {
        return None;
    }
    let stride = (block_len(present) - 1) / 3;
    let own = corners.len() * heap_chunk(4 * block_len(present));
    // Counted at a wide entry's 16 bytes though a named table's triangles keep no entry (and
    // another's are narrow): a table must win by more than that, since a hit reads it through
    // one more address, and it must still win when no number is free.
    let mut shared = 0;
    vertex_table::for_each_run(count, corners, |_, run, used| {
        shared += run.len() * 16 + used.len() * stride * 4;
        Some(())
    })?;
    if shared >= own {
        return None;
    }
    let mut tables = Vec::new();
    vertex_table::for_each_run(count, corners, |first, run, used| {
        let floats = table_floats(fields, present, used.iter().map(|&v| v as usize))?;
        tables.push((first, VertexTable::new(present, stride, floats, run)?));
        Some(())
    })?;
    Some(SharedTables { tables })
}

/// [`shared_tables`] for a mesh small enough for one table (the tests' grids).
#[cfg(test)]
pub(super) fn shared_table(
    count: usize,
    fields: VertexFields,
    corners: &[[u32; 3]],
) -> Option<VertexTable> {
    let mut tables = shared_tables(count, fields, corners)?.tables;
    assert_eq!(tables.len(), 1, "one run");
    tables.pop().map(|(_, table)| table)
}

/// What the tenth float and `attributes_high` hold: the address of the triangle's own block or
/// of its entry in a table, or a named table's number and the triangle's corners.
#[derive(Clone, Copy)]
enum Stored {
    /// A block of the triangle's own: its address and length in floats.
    Own(*mut f32, usize),
    /// The triangle's hold on a shared table, one of whose references it holds.
    Shared(Reference),
}

impl Triangle {
    /// Address bits that the block's alignment makes zero (not stored): 2, for f32 (a table's
    /// entries are aligned more).
    const ALIGN_BITS: u32 = std::mem::align_of::<f32>().trailing_zeros();
    /// Address bits (above [`Self::ALIGN_BITS`]) kept in the tenth float's mantissa, under the
    /// exponent of 1.0: the float is then a normal number in [1, 2) or (-2, -1], never a NaN or
    /// subnormal, so the ignored lane costs the tests nothing. The other 32 go to
    /// `attributes_high`: 2 + 23 + 32 = 57 address bits, more than any 64-bit user address
    /// space (47 to 56).
    const ATTRIBUTE_LOW_BITS: u32 = 23;
    const LOW_MASK: u32 = (1 << Self::ATTRIBUTE_LOW_BITS) - 1;
    const ONE_BITS: u32 = 0x3F80_0000;
    /// The tenth float's sign: set for an entry of a shared table, clear for an own block.
    const SHARED_BIT: u32 = 0x8000_0000;
    /// The exponent of 1.0, which marks an address.
    const ADDRESS_EXPONENT: u32 = Self::ONE_BITS >> 23;
    /// The lowest of the eight exponents below it, which mark a named table's hold: the float
    /// is then a normal number of magnitude in [2^-8, 1), and its sign, three exponent bits
    /// and mantissa hold 27 bits: the third corner and the table's number. `attributes_high`
    /// holds the first two corners.
    const NAMED_EXPONENT: u32 = Self::ADDRESS_EXPONENT - 8;

    /// Stores `pointer` in the tenth float and `attributes_high`, which must hold none yet (what
    /// they held would leak).
    fn store_address(&mut self, pointer: *const u8, shared: bool) {
        debug_assert!(self.stored().is_none());
        let address = pointer.expose_provenance() >> Self::ALIGN_BITS;
        let low = (address & Self::LOW_MASK as usize) as u32;
        let high = (address as u64) >> Self::ATTRIBUTE_LOW_BITS;
        // Not derived from input: no 64-bit platform hands out user addresses of 57 bits.
        assert!(
            high <= u32::MAX as u64,
            "an address above 2^57 cannot be stored"
        );
        let sign = if shared { Self::SHARED_BIT } else { 0 };
        self.columns[9] = f32::from_bits(sign | Self::ONE_BITS | low);
        self.attributes_high = high as u32;
    }

    /// Stores a hold on a table in the tenth float and `attributes_high`, which must hold none
    /// yet.
    fn store_reference(&mut self, reference: Reference) {
        match reference {
            Reference::Entry(entry) => self.store_address(entry.address(), true),
            Reference::Named(Named { slot, corners }) => {
                debug_assert!(self.stored().is_none());
                let [c0, c1, c2] = corners.map(u32::from);
                let payload = c2 | u32::from(slot) << 16;
                debug_assert!(payload >> 27 == 0);
                let exponent = Self::NAMED_EXPONENT + (payload >> 23 & 7);
                let sign = (payload >> 26 & 1) << 31;
                self.columns[9] = f32::from_bits(sign | exponent << 23 | payload & Self::LOW_MASK);
                self.attributes_high = c0 | c1 << 16;
            }
        }
    }

    fn store_block(&mut self, block: Box<[f32]>) {
        self.store_address(Box::into_raw(block) as *const u8, false);
    }

    /// What the triangle's attributes are stored in, if anything.
    #[inline(always)]
    fn stored(&self) -> Option<Stored> {
        let bits = self.columns[9].to_bits();
        let exponent = bits >> 23 & 0xFF;
        if (Self::NAMED_EXPONENT..Self::ADDRESS_EXPONENT).contains(&exponent) {
            let payload = (bits >> 31) << 26
                | (exponent - Self::NAMED_EXPONENT) << 23
                | bits & Self::LOW_MASK;
            let high = self.attributes_high;
            return Some(Stored::Shared(Reference::Named(Named {
                slot: (payload >> 16) as u16,
                corners: [high as u16, (high >> 16) as u16, payload as u16],
            })));
        }
        if exponent != Self::ADDRESS_EXPONENT {
            // Zero: no attributes.
            return None;
        }
        let low = (bits & Self::LOW_MASK) as usize;
        let address = (((self.attributes_high as usize) << Self::ATTRIBUTE_LOW_BITS) | low)
            << Self::ALIGN_BITS;
        if bits & Self::SHARED_BIT != 0 {
            return Entry::from_address(std::ptr::with_exposed_provenance_mut(address))
                .map(|entry| Stored::Shared(Reference::Entry(entry)));
        }
        let pointer: *mut f32 = std::ptr::with_exposed_provenance_mut(address);
        // SAFETY: an own block's address (`store_block`), whose first float holds its fields'
        // flags.
        let present = unsafe { *pointer }.to_bits();
        Some(Stored::Own(pointer, block_len(present)))
    }

    /// Where the attributes are read, if any.
    #[inline(always)]
    fn view(&self) -> Option<View<'_>> {
        Some(match self.stored()? {
            // SAFETY: the block this triangle owns (`store_block`) is alive until `Drop`, its
            // length is its flags' (`block_len`), and `&self` keeps it from being freed.
            Stored::Own(pointer, len) => {
                View::Own(Block(unsafe { std::slice::from_raw_parts(pointer, len) }))
            }
            // SAFETY: the entry's reference is this triangle's until `Drop`, which `&self`
            // keeps from happening while the view is borrowed.
            Stored::Shared(reference) => View::Shared(unsafe { vertex_table::corners(reference)? }),
        })
    }

    /// Frees the own block or gives back the table's reference; the triangle keeps none.
    fn clear(&mut self) {
        let stored = self.stored();
        self.columns[9] = 0.0;
        self.attributes_high = 0;
        match stored {
            // SAFETY: the pointer and length are those of the `Box<[f32]>` given to
            // `store_block`, no longer stored, so the box has one owner again.
            Some(Stored::Own(pointer, len)) => {
                drop(unsafe { Box::from_raw(std::ptr::slice_from_raw_parts_mut(pointer, len)) })
            }
            // SAFETY: the reference this triangle held, no longer stored.
            Some(Stored::Shared(reference)) => unsafe { vertex_table::release(reference) },
            None => {}
        }
    }

    /// The per-vertex attributes, if any (a copy; the accessors read them in place). None
    /// also where a shared table's fields read as none (non-finite uvs).
    pub fn attributes(&self) -> Option<TriangleAttributes> {
        let attributes = self.view()?.unpack(self);
        (attributes != TriangleAttributes::default()).then_some(attributes)
    }

    /// Replaces the attributes with `attributes` (none when it has no field).
    fn set_attributes(&mut self, attributes: &TriangleAttributes) {
        self.clear();
        if let Some(block) = pack(attributes) {
            self.store_block(block);
        }
    }

    /// Entry `k` of `table` as this triangle's attributes, in place of any it had (none when
    /// the table has no such entry).
    pub(super) fn share(&mut self, table: &VertexTable, k: u32) {
        self.clear();
        if let Some(reference) = table.entry(k) {
            self.store_reference(reference);
        }
    }

    /// [`Self::share`], by value.
    pub(super) fn with_shared(mut self, table: &VertexTable, k: u32) -> Self {
        self.share(table, k);
        self
    }

    /// The heap bytes of the attributes: an own block's, or a shared entry and its share of
    /// the table.
    pub fn attribute_bytes(&self) -> usize {
        match self.stored() {
            // SAFETY: the entry's reference is this triangle's, held while `&self` is.
            Some(Stored::Shared(reference)) => unsafe { vertex_table::share_bytes(reference) },
            Some(Stored::Own(_, len)) => len * std::mem::size_of::<f32>(),
            None => 0,
        }
    }
}

impl Drop for Triangle {
    fn drop(&mut self) {
        self.clear();
    }
}

impl Clone for Triangle {
    fn clone(&self) -> Self {
        let mut copy = Triangle {
            columns: self.columns,
            attributes_high: 0,
        };
        copy.columns[9] = 0.0;
        if let Some(Stored::Shared(reference)) = self.stored() {
            // SAFETY: this triangle holds the table's reference; the copy holds one more.
            unsafe { vertex_table::retain(reference) };
            copy.columns[9] = self.columns[9];
            copy.attributes_high = self.attributes_high;
        } else if let Some(View::Own(block)) = self.view() {
            copy.store_block(block.0.into());
        }
        copy
    }
}

impl std::fmt::Debug for Triangle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Triangle")
            .field("vertices", &self.vertices())
            .field("attributes", &self.attributes())
            .finish()
    }
}

/// Optional per-vertex data of a [`Triangle`], in vertex order. A triangle keeps only the
/// fields it has, packed in one block.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleAttributes {
    /// Unit vertex normals for smooth shading.
    pub normals: Option<[Vec3; 3]>,
    /// Texture coordinates.
    pub uvs: Option<[Vec2; 3]>,
    /// Linear RGB colours (PLY, Tachyon's VCSTRI, glTF's COLOR_0), read by a vertex-colour
    /// texture.
    pub colors: Option<[Vec3; 3]>,
    /// Coverage (alpha) per vertex: glTF's COLOR_0 alpha, read by an alpha-coverage pattern.
    pub alphas: Option<[f32; 3]>,
    /// Tangents for normal maps (glTF's TANGENT, or computed from the uvs).
    pub tangents: Option<VertexTangents>,
}

/// The per-ray part of the watertight test, the same for every triangle: the axis permutation
/// that makes the direction's largest component z (x and y swapped when that component is
/// negative, so that the winding is kept) and the shear that maps the direction to +z.
/// [`Triangle::intersect`] builds it for each test; a caller testing many triangles against one ray
/// can build it once and call [`Triangle::intersect_sheared`].
#[derive(Clone, Copy, Debug)]
pub struct RayShear {
    pub(crate) kx: usize,
    pub(crate) ky: usize,
    pub(crate) kz: usize,
    /// d[kx] / d[kz], d[ky] / d[kz] and 1 / d[kz].
    pub(crate) shear_x: f32,
    pub(crate) shear_y: f32,
    pub(crate) scale_z: f32,
}

impl RayShear {
    /// The shear of a ray along +z; stands in where no triangle will read it.
    pub const IDENTITY: RayShear = RayShear {
        kx: 0,
        ky: 1,
        kz: 2,
        shear_x: 0.0,
        shear_y: 0.0,
        scale_z: 1.0,
    };

    #[inline(always)]
    pub fn new(direction: Vec3) -> Self {
        let a = direction.abs();
        let x_largest = a.x >= a.y && a.x >= a.z;
        let kz = if x_largest {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let kx = if kz == 2 { 0 } else { kz + 1 };
        let ky = if kx == 2 { 0 } else { kx + 1 };
        let d = direction.to_array();
        let (kx, ky) = if d[kz] < 0.0 { (ky, kx) } else { (kx, ky) };
        let scale_z = 1.0 / d[kz];
        RayShear {
            kx,
            ky,
            kz,
            shear_x: d[kx] * scale_z,
            shear_y: d[ky] * scale_z,
            scale_z,
        }
    }
}

impl Triangle {
    /// None when the triangle has no area or a vertex is not finite.
    pub fn new(v0: Vec3, v1: Vec3, v2: Vec3) -> Option<Self> {
        let n = (v1 - v0).cross(v2 - v0);
        if !(n.length_squared() > 0.0) || !n.is_finite() {
            return None;
        }
        Some(Triangle {
            columns: [v0.x, v1.x, v2.x, v0.y, v1.y, v2.y, v0.z, v1.z, v2.z, 0.0],
            attributes_high: 0,
        })
    }

    /// Adds the fields `attributes` has (replacing those the triangle has), in one block:
    /// vertex normals for smooth shading (a zero or non-finite one falls back to the face
    /// normal), texture coordinates and tangents (each ignored when one is not finite), colours
    /// and alphas. Giving every field at once packs the block once (a mesh's triangles).
    pub fn with_attributes(mut self, attributes: TriangleAttributes) -> Self {
        if attributes == TriangleAttributes::default() {
            return self;
        }
        // The face normal only where a vertex normal cannot be normalised (rarely).
        let face = || self.face_normal();
        let added = TriangleAttributes {
            normals: attributes
                .normals
                .map(|normals| normals.map(|n| n.try_normalize().unwrap_or_else(face))),
            uvs: attributes
                .uvs
                .filter(|uvs| uvs.iter().all(|uv| uv.is_finite())),
            tangents: attributes
                .tangents
                .filter(|tangents| tangents.iter().all(|t| t.is_finite())),
            ..attributes
        };
        let merged = match self.attributes() {
            // A new triangle (every mesh's): nothing to merge.
            None => added,
            Some(old) => TriangleAttributes {
                normals: added.normals.or(old.normals),
                uvs: added.uvs.or(old.uvs),
                colors: added.colors.or(old.colors),
                alphas: added.alphas.or(old.alphas),
                tangents: added.tangents.or(old.tangents),
            },
        };
        self.set_attributes(&merged);
        self
    }

    /// Adds vertex normals for smooth shading (see [`Triangle::with_attributes`]).
    pub fn with_normals(self, normals: [Vec3; 3]) -> Self {
        self.with_attributes(TriangleAttributes {
            normals: Some(normals),
            ..TriangleAttributes::default()
        })
    }

    /// Adds per-vertex texture coordinates; ignored (the triangle keeps its barycentric uv) when
    /// one is not finite.
    pub fn with_uvs(self, uvs: [Vec2; 3]) -> Self {
        self.with_attributes(TriangleAttributes {
            uvs: Some(uvs),
            ..TriangleAttributes::default()
        })
    }

    /// This triangle with per-vertex colours.
    pub fn with_colors(self, colors: [Vec3; 3]) -> Self {
        self.with_attributes(TriangleAttributes {
            colors: Some(colors),
            ..TriangleAttributes::default()
        })
    }

    /// This triangle with per-vertex alphas.
    pub fn with_alphas(self, alphas: [f32; 3]) -> Self {
        self.with_attributes(TriangleAttributes {
            alphas: Some(alphas),
            ..TriangleAttributes::default()
        })
    }

    /// The alpha interpolated at barycentrics (u, v); None without alphas.
    #[inline]
    pub fn alpha_at(&self, u: f32, v: f32) -> Option<f32> {
        let a = self.view()?.alphas()?;
        Some(a[0] * (1.0 - u - v) + a[1] * u + a[2] * v)
    }

    /// This triangle with per-vertex tangents (see [`VertexTangents`]); ignored when one is not
    /// finite.
    pub fn with_tangents(self, tangents: [Vec4; 3]) -> Self {
        self.with_attributes(TriangleAttributes {
            tangents: Some(tangents),
            ..TriangleAttributes::default()
        })
    }

    /// The tangent interpolated at barycentrics (u, v) (not normalised) and its handedness
    /// (±1, the sign of the interpolated w); None without tangents.
    #[inline]
    pub fn tangent_at(&self, u: f32, v: f32) -> Option<Vec4> {
        let t = self.view()?.tangents()?;
        let mixed = t[0] * (1.0 - u - v) + t[1] * u + t[2] * v;
        Some(
            mixed
                .truncate()
                .extend(if mixed.w < 0.0 { -1.0 } else { 1.0 }),
        )
    }

    pub fn colors(&self) -> Option<[Vec3; 3]> {
        self.view()?.colors()
    }

    /// The colour interpolated at barycentrics (u, v) of vertices 1 and 2; None without colours.
    #[inline]
    pub fn color_at(&self, u: f32, v: f32) -> Option<Vec3> {
        let c = self.colors()?;
        Some(c[0] * (1.0 - u - v) + c[1] * u + c[2] * v)
    }

    pub fn normals(&self) -> Option<[Vec3; 3]> {
        self.view()?.normals(self)
    }

    pub fn uvs(&self) -> Option<[Vec2; 3]> {
        self.view()?.uvs()
    }

    pub fn vertices(&self) -> [Vec3; 3] {
        [self.v0(), self.v1(), self.v2()]
    }

    /// Vertex `i` (0, 1 or 2).
    #[inline(always)]
    pub(super) fn vertex(&self, i: usize) -> Vec3 {
        let c = &self.columns;
        Vec3::new(c[i], c[3 + i], c[6 + i])
    }

    #[inline(always)]
    pub fn v0(&self) -> Vec3 {
        self.vertex(0)
    }

    #[inline(always)]
    pub fn v1(&self) -> Vec3 {
        self.vertex(1)
    }

    #[inline(always)]
    pub fn v2(&self) -> Vec3 {
        self.vertex(2)
    }

    /// Coordinate `axis` of the three vertices in lanes 0 to 2 (lane 3 is not theirs).
    #[inline(always)]
    pub(super) fn column(&self, axis: usize) -> Vec4 {
        // At most 3 * 2 + 4 = 10: one unaligned load, and no bounds check (axis is below 3).
        let start = 3 * axis.min(2);
        Vec4::from_slice(&self.columns[start..start + 4])
    }

    /// Unit normal, (p1 - p0) x (p2 - p0) normalised: counter-clockwise vertices face the viewer.
    pub fn face_normal(&self) -> Vec3 {
        (self.v1() - self.v0())
            .cross(self.v2() - self.v0())
            .normalize()
    }

    /// The nearest hit in the ray's range, from either side; u, v are the barycentric weights of
    /// vertices 1 and 2.
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        self.intersect_sheared(ray, &RayShear::new(ray.direction))
    }

    /// [`Self::intersect`] with the ray's shear computed once by the caller, as
    /// `RayShear::new(ray.direction)`.
    #[inline(always)]
    pub fn intersect_sheared(&self, ray: &Ray, shear: &RayShear) -> Option<LocalHit> {
        // One SIMD lane per vertex (lane 3 is ignored): each coordinate relative to the origin,
        // taken in the ray's axis order, sheared so the ray is the z axis.
        let o = ray.origin.to_array();
        let along = |axis: usize| self.column(axis) - Vec4::splat(o[axis.min(2)]);
        let z = along(shear.kz);
        let x = along(shear.kx) - shear.shear_x * z;
        let y = along(shear.ky) - shear.shear_y * z;
        // Edge functions, lane i opposite vertex i (its barycentric weight, scaled):
        // (cx by - cy bx, ax cy - ay cx, bx ay - by ax) for vertices a, b, c.
        let edges4 = x.zxyw() * y.yzxw() - y.zxyw() * x.yzxw();
        let mut edges = Vec3A::from(edges4.truncate());
        // Two-sided: inside when no two edge functions have opposite signs. A nonzero f32 edge
        // function has the exact sign, so mixed signs are a sure miss before any fallback.
        let negative = edges4.cmplt(Vec4::ZERO).bitmask() & 0b111;
        let positive = edges4.cmpgt(Vec4::ZERO).bitmask() & 0b111;
        if negative != 0 && positive != 0 {
            return None;
        }
        if negative | positive != 0b111 {
            // Some edge function rounded to 0 (or is NaN): decide with its exact sign.
            edges = edge_functions_f64([x.x, y.x, x.y, y.y, x.z, y.z]);
            if edges.cmplt(Vec3A::ZERO).any() && edges.cmpgt(Vec3A::ZERO).any() {
                return None;
            }
        }
        let determinant = edges.x + edges.y + edges.z;
        if determinant == 0.0 {
            // The ray lies in the triangle's plane.
            return None;
        }
        let inverse = 1.0 / determinant;
        let depths = edges * Vec3A::from(z.truncate());
        let t = shear.scale_z * (depths.x + depths.y + depths.z) * inverse;
        (t > ray.t_min && t < ray.t_max)
            .then(|| LocalHit::new(t, edges.y * inverse, edges.z * inverse))
    }

    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    pub fn surface(&self, _ray: &Ray, hit: &LocalHit) -> Surface {
        // In SIMD lanes, each with the scalar operations in their order (the cross product's
        // products and differences, a normal times the reciprocal of its length): the values of
        // `Vec3` arithmetic in fewer instructions.
        let [v0, v1, v2] = self.vertices().map(Vec3A::from);
        let (edge1, edge2) = (v1 - v0, v2 - v0);
        // Interpolating the vertices keeps the point's error relative to the triangle.
        let point = v0 + edge1 * hit.u + edge2 * hit.v;
        let cross = edge1.cross(edge2);
        let geometric_normal = cross * cross.length_recip();
        let w = 1.0 - hit.u - hit.v;
        // The attributes' address is decoded once for both.
        let view = self.view();
        let shading_normal = match view.and_then(|v| v.normals(self)) {
            Some(n) => {
                let [n0, n1, n2] = n.map(Vec3A::from);
                let interpolated =
                    (n0 * w + n1 * hit.u + n2 * hit.v).normalize_or(geometric_normal);
                // Keep the shading normal on the geometric side so shading and offsets agree.
                if interpolated.dot(geometric_normal) < 0.0 {
                    -interpolated
                } else {
                    interpolated
                }
            }
            None => geometric_normal,
        };
        let (point, geometric_normal, shading_normal) =
            (point.into(), geometric_normal.into(), shading_normal.into());
        let uv = match view.and_then(View::uvs) {
            Some(uv) => uv[0] * w + uv[1] * hit.u + uv[2] * hit.v,
            None => Vec2::new(hit.u, hit.v),
        };
        Surface {
            point,
            geometric_normal,
            shading_normal,
            uv,
        }
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.vertices())
    }
}

/// The three edge functions recomputed in f64 from the projected (x, y) of the three vertices:
/// products of f32 values are exact there, so the signs are exact (a value too small for f32
/// becomes 0, which accepts: never a hole). Only reached when an f32 edge function rounds to
/// exactly 0 (a ray through an edge or a vertex, or grazing one).
#[cold]
#[inline(never)]
fn edge_functions_f64(projected: [f32; 6]) -> Vec3A {
    let [ax, ay, bx, by, cx, cy] = projected.map(f64::from);
    Vec3A::new(
        (cx * by - cy * bx) as f32,
        (ax * cy - ay * cx) as f32,
        (bx * ay - by * ax) as f32,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;
    use glam::DVec3;
    use std::collections::HashMap;

    fn tri() -> Triangle {
        Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap()
    }

    /// A triangle with every attribute, values from `k`.
    fn attributed(k: f32) -> Triangle {
        Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y)
            .unwrap()
            .with_normals([Vec3::Z, Vec3::new(0.0, 0.6, 0.8), Vec3::new(0.6, 0.0, 0.8)])
            .with_uvs([Vec2::splat(k), Vec2::new(k, 1.0), Vec2::new(1.0, k)])
            .with_colors([Vec3::splat(k), Vec3::X, Vec3::Y])
            .with_alphas([k, 0.5, 1.0])
            .with_tangents([Vec4::new(1.0, 0.0, 0.0, -1.0); 3])
    }

    /// The surface in SIMD lanes gives the values of the same arithmetic in `Vec3`, bit for bit
    /// (the images depend on it), for flat and smooth triangles.
    #[test]
    fn surface_in_lanes_is_the_scalar_arithmetic_bit_for_bit() {
        let mut rng = Rng::new(61, 0);
        let bits = |v: Vec3| v.to_array().map(f32::to_bits);
        for i in 0..4000 {
            let mut corner = || random_in_box(&mut rng, Vec3::splat(-30.0), Vec3::splat(30.0));
            let [v0, v1, v2] = [corner(), corner(), corner()];
            let Some(flat) = Triangle::new(v0, v1, v2) else {
                continue;
            };
            let normals = [
                random_unit(&mut rng),
                random_unit(&mut rng),
                random_unit(&mut rng),
            ];
            let smooth = flat.clone().with_normals(normals);
            let (u, v) = (rng.next_f32() * 0.5, rng.next_f32() * 0.5);
            let hit = LocalHit::new(1.0, u, v);
            let ray = Ray::new(Vec3::ZERO, Vec3::Z);
            let [v0, v1, v2] = flat.vertices();
            let (edge1, edge2) = (v1 - v0, v2 - v0);
            let point = v0 + edge1 * u + edge2 * v;
            let geometric = edge1.cross(edge2).normalize();
            let w = 1.0 - u - v;
            let n = smooth.normals().unwrap();
            let interpolated = (n[0] * w + n[1] * u + n[2] * v).normalize_or(geometric);
            let shading = if interpolated.dot(geometric) < 0.0 {
                -interpolated
            } else {
                interpolated
            };
            for (triangle, expected) in [(&flat, geometric), (&smooth, shading)] {
                let s = triangle.surface(&ray, &hit);
                assert_eq!(bits(s.point), bits(point), "{i}");
                assert_eq!(bits(s.geometric_normal), bits(geometric), "{i}");
                assert_eq!(bits(s.shading_normal), bits(expected), "{i}");
            }
        }
    }

    #[test]
    fn attributes_live_in_the_spare_float_and_a_word_beside_it() {
        // The layout the packing exists for.
        assert_eq!(std::mem::size_of::<Triangle>(), 44);
        assert_eq!(std::mem::size_of::<crate::shape::Shape>(), 48);
        let plain = tri();
        assert_eq!(
            plain.columns[9].to_bits(),
            0,
            "no attributes: the zero of before"
        );
        assert!(plain.attributes().is_none() && plain.normals().is_none());
        // Thousands of boxes at addresses of every kind: each triangle reads back its own.
        let many: Vec<Triangle> = (0..5000).map(|k| attributed(k as f32)).collect();
        for (k, t) in many.iter().enumerate() {
            let k = k as f32;
            // The spare float stays a normal number in [1, 2): harmless in the ignored lane.
            let spare = t.columns[9];
            assert!(spare.is_normal() && (1.0..2.0).contains(&spare), "{spare}");
            assert_eq!(
                t.uvs(),
                Some([Vec2::splat(k), Vec2::new(k, 1.0), Vec2::new(1.0, k)])
            );
            assert_eq!(t.colors(), Some([Vec3::splat(k), Vec3::X, Vec3::Y]));
            assert_eq!(t.alpha_at(0.0, 0.0), Some(k));
            assert_eq!(t.normals().map(|n| n[0]), Some(Vec3::Z));
            assert_eq!(
                t.tangent_at(0.25, 0.25),
                Some(Vec4::new(1.0, 0.0, 0.0, -1.0))
            );
        }
        // A clone owns a copy: the original's drop leaves it whole.
        let original = attributed(3.0);
        let copy = original.clone();
        let address = |t: &Triangle| match t.stored() {
            Some(Stored::Own(pointer, _)) => Some(pointer),
            _ => None,
        };
        assert_ne!(address(&original), address(&copy));
        assert_eq!(original.attributes(), copy.attributes());
        drop(original);
        assert_eq!(copy.alpha_at(0.0, 0.0), Some(3.0));
        assert!(format!("{copy:?}").contains("alphas"));
        drop(many);
    }

    /// A grid of `n` x `n` vertices in z = 0 (heights from `rng`), two triangles a cell.
    fn grid(n: u32, rng: &mut Rng) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let positions = (0..n * n)
            .map(|k| Vec3::new((k % n) as f32, (k / n) as f32, rng.next_f32() * 0.5))
            .collect();
        let mut corners = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let k = j * n + i;
                corners.push([k, k + 1, k + n + 1]);
                corners.push([k, k + n + 1, k + n]);
            }
        }
        (positions, corners)
    }

    #[test]
    fn a_shared_table_reads_as_blocks_of_their_own() {
        // Every set of the shareable fields, with values a table must keep as the blocks do: a
        // zero normal (the face normal instead), a long one (normalised), a non-finite uv (no
        // uvs for the triangles using it), negative zeros.
        let mut rng = Rng::new(27, 3);
        let (positions, corners) = grid(9, &mut rng);
        let count = positions.len();
        let mut normals: Vec<Vec3> = (0..count)
            .map(|_| rng.in_box(Vec3::splat(-1.0), Vec3::splat(1.0)) * 3.0)
            .collect();
        normals[4] = Vec3::ZERO;
        normals[5] = Vec3::new(-0.0, 0.0, 2.0);
        let mut uvs: Vec<Vec2> = (0..count)
            .map(|_| Vec2::new(rng.next_f32(), rng.next_f32()))
            .collect();
        uvs[10] = Vec2::new(f32::INFINITY, 0.0);
        let colors: Vec<Vec3> = (0..count)
            .map(|_| rng.in_box(Vec3::ZERO, Vec3::ONE))
            .collect();
        let alphas: Vec<f32> = (0..count).map(|_| rng.next_f32()).collect();
        for present in 1u32..16 {
            let fields = VertexFields {
                normals: (present & NORMALS != 0).then_some(&normals[..]),
                uvs: (present & UVS != 0).then_some(&uvs[..]),
                colors: (present & COLORS != 0).then_some(&colors[..]),
                alphas: (present & ALPHAS != 0).then_some(&alphas[..]),
            };
            let table = shared_table(count, fields, &corners).expect("an indexed grid shares");
            let mut shared = Vec::new();
            for (k, c) in corners.iter().enumerate() {
                let at = |data: &[Vec3]| c.map(|i| data[i as usize]);
                let own = Triangle::new(
                    positions[c[0] as usize],
                    positions[c[1] as usize],
                    positions[c[2] as usize],
                )
                .unwrap();
                let from_table = own.clone().with_shared(&table, k as u32);
                let own = own.with_attributes(TriangleAttributes {
                    normals: fields.normals.map(at),
                    uvs: fields.uvs.map(|uvs| c.map(|i| uvs[i as usize])),
                    colors: fields.colors.map(at),
                    alphas: fields.alphas.map(|a| c.map(|i| a[i as usize])),
                    tangents: None,
                });
                assert_eq!(
                    from_table.attributes(),
                    own.attributes(),
                    "fields {present:04b}, triangle {k}"
                );
                assert_eq!(from_table.normals(), own.normals());
                assert_eq!(from_table.uvs(), own.uvs());
                assert_eq!(from_table.colors(), own.colors());
                assert!(reads_a_named_table(&from_table), "triangle {k}");
                let spare = from_table.columns[9];
                assert!(
                    spare.is_normal() && (2f32.powi(-8)..1.0).contains(&spare.abs()),
                    "{spare}"
                );
                for _ in 0..4 {
                    let (u, v) = (rng.next_f32() * 0.5, rng.next_f32() * 0.5);
                    let hit = LocalHit::new(1.0, u, v);
                    let ray = Ray::new(Vec3::Z, -Vec3::Z);
                    assert_eq!(from_table.surface(&ray, &hit), own.surface(&ray, &hit));
                    assert_eq!(from_table.color_at(u, v), own.color_at(u, v));
                    assert_eq!(from_table.alpha_at(u, v), own.alpha_at(u, v));
                }
                // A share of the table: less than the block's heap chunk.
                assert!(from_table.attribute_bytes() < heap_chunk(own.attribute_bytes()));
                shared.push(from_table);
            }
            // The table outlives its handle while triangles hold entries; clones hold their own.
            drop(table);
            let clones: Vec<Triangle> = shared.iter().step_by(3).cloned().collect();
            let expected: Vec<_> = clones.iter().map(Triangle::attributes).collect();
            drop(shared);
            assert_eq!(
                clones.iter().map(Triangle::attributes).collect::<Vec<_>>(),
                expected
            );
            // Replacing the attributes gives the entry back and packs a block of its own.
            let mut replaced = clones[0]
                .clone()
                .with_tangents([Vec4::new(1.0, 0.0, 0.0, 1.0); 3]);
            assert!(matches!(replaced.stored(), Some(Stored::Own(..))));
            assert_eq!(replaced.normals(), clones[0].normals());
            replaced.clear();
            assert!(replaced.attributes().is_none());
        }
        // Nothing to share, or nothing gained: no table.
        let no_fields = VertexFields::default();
        assert!(shared_table(count, no_fields, &corners).is_none());
        let soup: Vec<[u32; 3]> = (0..count as u32 / 3)
            .map(|k| [3 * k, 3 * k + 1, 3 * k + 2])
            .collect();
        let only_normals = VertexFields {
            normals: Some(&normals[..]),
            ..VertexFields::default()
        };
        assert!(
            shared_table(count, only_normals, &soup).is_none(),
            "a soup's own blocks are smaller"
        );
        assert!(shared_table(count, only_normals, &[[0, 1, count as u32]]).is_none());
    }

    #[test]
    fn a_large_mesh_shares_narrow_tables_in_runs() {
        // 300 x 300 vertices, 178,802 triangles: more of both than one narrow table holds.
        let mut rng = Rng::new(27, 5);
        let (positions, mut corners) = grid(300, &mut rng);
        // The last rows in a scattered order, so runs also meet vertices far apart.
        let tail = corners.len() - 5_000;
        rng_shuffle(&mut corners[tail..], &mut rng);
        let count = positions.len();
        let normals: Vec<Vec3> = (0..count)
            .map(|_| rng.in_box(Vec3::splat(-1.0), Vec3::splat(1.0)))
            .collect();
        let uvs: Vec<Vec2> = (0..count)
            .map(|_| Vec2::new(rng.next_f32(), rng.next_f32()))
            .collect();
        let fields = VertexFields {
            normals: Some(&normals),
            uvs: Some(&uvs),
            ..VertexFields::default()
        };
        let tables = shared_tables(count, fields, &corners).expect("a grid shares");
        assert!(tables.len() >= 3, "{} runs", tables.len());
        let mut runs_seen = std::collections::BTreeSet::new();
        for (k, c) in corners.iter().enumerate() {
            let (table, entry) = tables.entry_of(k).expect("every triangle has an entry");
            runs_seen.insert(table as *const VertexTable);
            // Every triangle near a run's start or end, and a sample of the others.
            let near_edge = entry < 2
                || !tables
                    .entry_of(k + 2)
                    .is_some_and(|(t, _)| std::ptr::eq(t, table));
            if !(near_edge || k % 97 == 0) {
                continue;
            }
            let own = Triangle::new(
                positions[c[0] as usize],
                positions[c[1] as usize],
                positions[c[2] as usize],
            )
            .unwrap();
            let from_table = own.clone().with_shared(table, entry);
            assert!(reads_a_named_table(&from_table), "triangle {k}");
            let own = own.with_attributes(TriangleAttributes {
                normals: Some(c.map(|i| normals[i as usize])),
                uvs: Some(c.map(|i| uvs[i as usize])),
                ..TriangleAttributes::default()
            });
            assert_eq!(from_table.attributes(), own.attributes(), "triangle {k}");
            let hit = LocalHit::new(1.0, 0.3, 0.2);
            let ray = Ray::new(Vec3::Z, -Vec3::Z);
            assert_eq!(from_table.surface(&ray, &hit), own.surface(&ray, &hit));
        }
        assert_eq!(runs_seen.len(), tables.len());
        // A corner past the vertices: no tables at all.
        let mut bad = corners.clone();
        bad[100_000][1] = count as u32;
        assert!(shared_tables(count, fields, &bad).is_none());
    }

    /// The triangle reads its attributes from a named table (it keeps no entry).
    fn reads_a_named_table(t: &Triangle) -> bool {
        matches!(t.stored(), Some(Stored::Shared(Reference::Named(_))))
    }

    #[test]
    fn a_named_tables_number_and_corners_fit_the_spare_words() {
        let mut rng = Rng::new(8, 41);
        let slots = [0, 1, 255, 1023, 1024, 2047];
        let ends = [0, 1, 0x7FFF, 0x8000, 0xFFFF];
        for k in 0..400 {
            let slot = slots[k % slots.len()];
            let mut corner = |i: usize| match (k / slots.len() + i) % 3 {
                0 => ends[(k + i) % ends.len()],
                _ => (rng.next_u32() >> 16) as u16,
            };
            let named = Named {
                slot,
                corners: [corner(0), corner(1), corner(2)],
            };
            let mut t = tri();
            t.store_reference(Reference::Named(named));
            let read = t.stored();
            let spare = t.columns[9];
            // Not dropped with a number that may be another test's table.
            t.columns[9] = 0.0;
            assert!(
                matches!(read, Some(Stored::Shared(Reference::Named(n))) if n == named),
                "{named:?}"
            );
            // A normal number, never NaN or subnormal, in the ignored lane.
            assert!(
                spare.is_normal() && (2f32.powi(-8)..1.0).contains(&spare.abs()),
                "{spare}"
            );
        }
        assert_eq!(
            1 << (16 + vertex_table::NAMED_SLOT_BITS),
            1 << 27,
            "27 bits"
        );
    }

    /// Fisher-Yates with the test's generator.
    fn rng_shuffle<T>(items: &mut [T], rng: &mut Rng) {
        for i in (1..items.len()).rev() {
            let j = ((rng.next_f32() * (i + 1) as f32) as usize).min(i);
            items.swap(i, j);
        }
    }

    #[test]
    fn shared_normals_are_stored_once_and_read_as_with_normals() {
        gathered_triangles_read_as_their_own(500);
    }

    #[test]
    fn more_gathered_triangles_than_a_narrow_table_holds_share_narrow_runs() {
        // About 93,000 with normals only and 47,000 coloured, whose 140,000 corners are distinct
        // vertices: more triangles than a narrow table holds, and more vertices.
        gathered_triangles_read_as_their_own(140_000);
    }

    /// A file's smooth triangles, each given its normals on its own: the gathered tables keep
    /// each distinct normal once, and every triangle reads what `with_normals` gives, through a
    /// narrow entry.
    fn gathered_triangles_read_as_their_own(triangles: usize) {
        let mut rng = Rng::new(5, 9);
        let palette: Vec<Vec3> = (0..40)
            .map(|_| rng.in_box(Vec3::splat(-1.0), Vec3::splat(1.0)))
            .chain([Vec3::ZERO])
            .collect();
        use crate::shape::{Shape, SharedVertices, Sphere};
        let mut shapes = Vec::new();
        let mut sharing = SharedVertices::default();
        // Each slot's triangle as `with_normals` makes it, or None for another shape.
        let mut expected: Vec<Option<Triangle>> = Vec::new();
        let mut coloured_corners = 0;
        for k in 0..triangles {
            if k % 7 == 0 {
                // Another shape between them keeps its place.
                shapes.push(Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0)));
                expected.push(None);
            }
            let v = [0, 1, 2].map(|_| rng.in_box(Vec3::splat(-1.0), Vec3::splat(1.0)));
            let Some(t) = Triangle::new(v[0], v[1], v[2]) else {
                continue;
            };
            let mut pick = || palette[(rng.next_u32() % palette.len() as u32) as usize];
            let n = [pick(), pick(), pick()];
            if k % 3 == 0 {
                // Coloured ones (Tachyon's VCSTRI) go to a table of their own.
                let c = [pick(), pick(), pick()].map(Vec3::abs);
                expected.push(Some(t.clone().with_attributes(TriangleAttributes {
                    normals: Some(n),
                    colors: Some(c),
                    ..TriangleAttributes::default()
                })));
                sharing.add_coloured(shapes.len(), n, c);
                coloured_corners += 3;
            } else {
                expected.push(Some(t.clone().with_normals(n)));
                sharing.add(shapes.len(), n);
            }
            shapes.push(Shape::Triangle(t));
        }
        // Each palette normal once at most, and a coloured vertex per corner at most.
        let distinct = sharing.distinct();
        assert!(
            distinct <= palette.len() + coloured_corners,
            "{distinct} distinct"
        );
        sharing.share(&mut shapes);
        assert_eq!(sharing.distinct(), 0, "started over");
        let ray = Ray::new(Vec3::Z, -Vec3::Z);
        for (shape, want) in shapes.iter().zip(&expected) {
            match (shape, want) {
                (Shape::Triangle(t), Some(want)) => {
                    assert!(reads_a_named_table(t));
                    assert_eq!(t.attributes(), want.attributes());
                    assert_eq!(t.color_at(0.25, 0.5), want.color_at(0.25, 0.5));
                    let hit = LocalHit::new(1.0, 0.25, 0.5);
                    assert_eq!(t.surface(&ray, &hit), want.surface(&ray, &hit));
                }
                (Shape::Sphere(_), None) => {}
                _ => panic!("a shape moved"),
            }
        }
    }

    #[test]
    fn each_set_of_attributes_is_packed_alone_and_read_back() {
        let n = [Vec3::Z, Vec3::Y, Vec3::X];
        let uvs = [Vec2::ZERO, Vec2::new(0.5, 1.0), Vec2::new(-1.0, 2.0)];
        let colors = [Vec3::splat(0.25), Vec3::Y, Vec3::new(1.0, 2.0, 3.0)];
        let alphas = [0.5, 0.25, 1.0];
        let tangents = [
            Vec4::new(1.0, 0.0, 0.0, -1.0),
            Vec4::X,
            Vec4::new(0.0, 1.0, 0.0, 1.0),
        ];
        for present in 0u32..32 {
            let mut t = tri();
            // Added in an order other than the block's, so each addition repacks.
            if present & TANGENTS != 0 {
                t = t.with_tangents(tangents);
            }
            if present & ALPHAS != 0 {
                t = t.with_alphas(alphas);
            }
            if present & COLORS != 0 {
                t = t.with_colors(colors);
            }
            if present & UVS != 0 {
                t = t.with_uvs(uvs);
            }
            if present & NORMALS != 0 {
                t = t.with_normals(n);
            }
            let want = TriangleAttributes {
                normals: (present & NORMALS != 0).then_some(n),
                uvs: (present & UVS != 0).then_some(uvs),
                colors: (present & COLORS != 0).then_some(colors),
                alphas: (present & ALPHAS != 0).then_some(alphas),
                tangents: (present & TANGENTS != 0).then_some(tangents),
            };
            let t = t.clone();
            // All at once (as a mesh's triangles are made): the same block.
            let at_once = tri().with_attributes(want.clone());
            assert_eq!(at_once.attributes(), t.attributes(), "fields {present:05b}");
            assert_eq!(
                t.attributes().unwrap_or_default(),
                want,
                "fields {present:05b}"
            );
            assert_eq!(t.normals(), want.normals);
            assert_eq!(t.uvs(), want.uvs);
            assert_eq!(t.colors(), want.colors);
            assert_eq!(t.alpha_at(0.0, 0.0), want.alphas.map(|a| a[0]));
            assert_eq!(t.tangent_at(0.0, 0.0), want.tangents.map(|t| t[0]));
            // The flags word and the fields present, nothing else.
            let floats = [
                (NORMALS, 9),
                (UVS, 6),
                (COLORS, 9),
                (ALPHAS, 3),
                (TANGENTS, 12),
            ]
            .iter()
            .filter(|(f, _)| present & f != 0)
            .map(|(_, len)| len)
            .sum::<usize>();
            let bytes = if present == 0 { 0 } else { 4 * (1 + floats) };
            assert_eq!(t.attribute_bytes(), bytes, "fields {present:05b}");
        }
        // A smooth triangle's normals: 40 bytes.
        assert_eq!(tri().with_normals(n).attribute_bytes(), 40);
    }

    #[test]
    fn attributes_do_not_change_a_hit() {
        // The spare float is the fourth lane of the z column's load, which the tests ignore:
        // with or without attributes every hit is the same, bit for bit.
        let mut rng = Rng::new(12, 0);
        for _ in 0..2000 {
            let v = [0, 1, 2].map(|_| rng.in_box(Vec3::splat(-1.0), Vec3::splat(1.0)));
            let Some(plain) = Triangle::new(v[0], v[1], v[2]) else {
                continue;
            };
            let rich = plain.clone().with_uvs([Vec2::X, Vec2::Y, Vec2::ONE]);
            assert_ne!(rich.columns[9].to_bits(), 0);
            let origin = rng.in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
            let target = rng.in_box(Vec3::splat(-0.5), Vec3::splat(0.5));
            let ray = Ray::new(origin, (target - origin).normalize());
            let bits = |h: Option<LocalHit>| h.map(|h| [h.t, h.u, h.v].map(f32::to_bits));
            assert_eq!(bits(plain.intersect(&ray)), bits(rich.intersect(&ray)));
            let shear = RayShear::new(ray.direction);
            let four = |t: &Triangle| {
                let h = Triangle::intersect4([t, t, &plain, t], &ray, &shear);
                (
                    h.hits,
                    h.undecided,
                    h.t.map(f32::to_bits),
                    h.u.map(f32::to_bits),
                )
            };
            assert_eq!(four(&plain), four(&rich));
        }
    }

    #[test]
    fn hit_miss_parallel_behind_edge() {
        let t = tri();
        // Straight down onto (0.25, 0.25, 0) from height 1: t = 1; the weights of v1 and v2 are
        // the point's x and y.
        let hit = t
            .intersect(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z))
            .unwrap();
        assert!((hit.t - 1.0).abs() < 1e-6);
        assert!((hit.u - 0.25).abs() < 1e-6 && (hit.v - 0.25).abs() < 1e-6);
        assert!(t
            .intersect(&Ray::new(Vec3::new(0.75, 0.75, 1.0), -Vec3::Z))
            .is_none());
        assert!(
            t.intersect(&Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::X))
                .is_none(),
            "parallel"
        );
        assert!(
            t.intersect(&Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::Z))
                .is_none(),
            "behind"
        );
        // From the back side: two-sided.
        assert!(t
            .intersect(&Ray::new(Vec3::new(0.2, 0.2, -1.0), Vec3::Z))
            .is_some());
        assert!(
            Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0).is_none(),
            "degenerate"
        );
        assert!(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 1.0, 0.0)).is_none());
    }

    #[test]
    fn barycentrics_follow_the_vertex_order() {
        // The hit point (0.1, 0.2, 0.7) of the plane x + y + z = 1 is 0.1 v0 + 0.2 v1 + 0.7 v2 for
        // the unit vertices v0 = X, v1 = Y, v2 = Z: u = 0.2, v = 0.7, seen from either side.
        let t = Triangle::new(Vec3::X, Vec3::Y, Vec3::Z).unwrap();
        let target = Vec3::new(0.1, 0.2, 0.7);
        for origin in [Vec3::ZERO, Vec3::splat(2.0), Vec3::new(-3.0, 1.0, 0.5)] {
            let ray = Ray::new(origin, (target - origin).normalize());
            let hit = t.intersect(&ray).unwrap();
            assert!(
                (hit.u - 0.2).abs() < 1e-5 && (hit.v - 0.7).abs() < 1e-5,
                "{hit:?}"
            );
            assert!((hit.t - (target - origin).length()).abs() < 1e-5);
            let s = t.surface(&ray, &hit);
            assert!((s.point - target).length() < 1e-5);
            assert!((s.geometric_normal - Vec3::ONE.normalize()).length() < 1e-5);
            assert_eq!(s.uv, Vec2::new(hit.u, hit.v));
        }
    }

    #[test]
    fn t_range_is_open_at_both_ends() {
        // The plane z = 0 is at distance exactly 1 from the origin (0.2, 0.2, 1) going down.
        let t = tri();
        let down = |t_min, t_max| Ray::with_range(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, t_min, t_max);
        assert!(t.intersect(&down(0.0, 1.0)).is_none());
        assert!(t.intersect(&down(1.0, 2.0)).is_none());
        assert!(t.intersect(&down(0.999, 1.001)).is_some());
        assert!(t.occluded(&down(0.5, 1.5)));
        assert!(!t.occluded(&down(0.5, 0.9)));
        // A ray starting on the triangle (t = 0) does not hit it again, in either direction.
        for d in [Vec3::Z, -Vec3::Z, Vec3::new(0.3, -0.4, 0.866).normalize()] {
            assert!(t
                .intersect(&Ray::new(Vec3::new(0.2, 0.3, 0.0), d))
                .is_none());
        }
    }

    #[test]
    fn edge_functions_that_round_to_zero_get_their_exact_sign() {
        // Looking down -z from (0, 0, 1), the 2-D coordinates of a vertex (x, y, 0) are (y, x).
        // With h = 2^-23, b = (1 + h, 1) and c = (-(1 + 2h), -(1 + h)) the edge function of the
        // edge bc is c.y b.x - c.x b.y = -(1 + h)^2 + (1 + 2h) = -h^2: its f32 products round to
        // the same value, so f32 says 0 (on the edge) although the ray passes 2^-46 off the line
        // bc, on the side of d = (-1, 1, 0) and not of a = (1, -1, 0). Only the triangle cbd may
        // report the hit.
        let h = f32::EPSILON;
        let (b, c) = (
            Vec3::new(1.0 + h, 1.0, 0.0),
            Vec3::new(-(1.0 + 2.0 * h), -(1.0 + h), 0.0),
        );
        let (a, d) = (Vec3::new(1.0, -1.0, 0.0), Vec3::new(-1.0, 1.0, 0.0));
        let ray = Ray::new(Vec3::Z, -Vec3::Z);
        let abc = Triangle::new(a, b, c).unwrap();
        let cbd = Triangle::new(c, b, d).unwrap();
        assert!(abc.intersect(&ray).is_none(), "{:?}", abc.intersect(&ray));
        let hit = cbd.intersect(&ray).unwrap();
        assert!((hit.t - 1.0).abs() < 1e-6);
    }

    #[test]
    fn rays_parallel_to_the_plane_miss() {
        // Triangles in the planes x, y or z = 0.5 and rays whose direction has no component along
        // that axis: the ray never meets the plane, or lies in it (no single hit point).
        let mut rng = Rng::new(5, 0);
        for axis in 0..3 {
            // The point with in-plane coordinates (a, b) on the plane where `axis` is 0.5.
            let place = |a: f32, b: f32| {
                let mut full = [0.5f32; 3];
                full[(axis + 1) % 3] = a;
                full[(axis + 2) % 3] = b;
                Vec3::from_array(full)
            };
            let t = Triangle::new(place(-1.0, -1.0), place(1.5, -0.5), place(0.0, 1.2)).unwrap();
            for _ in 0..500 {
                let mut d = rng.unit_vector().to_array();
                d[axis] = 0.0;
                let Some(direction) = Vec3::from_array(d).try_normalize() else {
                    continue;
                };
                let mut o = random_in_box(&mut rng, Vec3::splat(-2.0), Vec3::splat(2.0)).to_array();
                if rng.next_f32() < 0.5 {
                    // In the plane itself, often through the triangle.
                    o[axis] = 0.5;
                }
                let ray = Ray::new(Vec3::from_array(o), direction);
                assert!(t.intersect(&ray).is_none(), "{ray:?}");
            }
        }
    }

    #[test]
    fn smooth_normal_is_interpolated_and_on_the_geometric_side() {
        let t = tri().with_normals([Vec3::Z, Vec3::new(1.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 1.0)]);
        let ray = Ray::new(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z);
        let hit = t.intersect(&ray).unwrap();
        let s = t.surface(&ray, &hit);
        assert!((s.shading_normal - Vec3::Z).length() < 1e-5);
        let ray = Ray::new(Vec3::new(1.0 / 3.0, 1.0 / 3.0, 1.0), -Vec3::Z);
        let s = t.surface(&ray, &t.intersect(&ray).unwrap());
        assert!(s.shading_normal.x > 0.1 && s.shading_normal.y > 0.1);
        assert!((s.shading_normal.length() - 1.0).abs() < 1e-5);
        // Normals pointing to the back are flipped to the geometric side.
        let t = tri().with_normals([-Vec3::Z; 3]);
        let s = t.surface(&ray, &t.intersect(&ray).unwrap());
        assert!((s.shading_normal - Vec3::Z).length() < 1e-5);
        // A zero normal falls back to the face normal.
        let t = tri().with_normals([Vec3::ZERO; 3]);
        assert_eq!(t.normals(), Some([Vec3::Z; 3]));
    }

    #[test]
    fn uvs_are_interpolated_when_present() {
        let uvs = [
            Vec2::new(0.5, 0.5),
            Vec2::new(1.0, 0.5),
            Vec2::new(0.5, 2.0),
        ];
        let t = tri().with_uvs(uvs).with_normals([Vec3::Z; 3]);
        assert_eq!(t.uvs(), Some(uvs));
        assert!(t.normals().is_some(), "with_normals keeps the uvs");
        // At (0.25, 0.5) the weights are 0.25, 0.25 (v1), 0.5 (v2): uv = 0.25 (0.5, 0.5)
        // + 0.25 (1, 0.5) + 0.5 (0.5, 2) = (0.625, 1.25).
        let ray = Ray::new(Vec3::new(0.25, 0.5, 1.0), -Vec3::Z);
        let s = t.surface(&ray, &t.intersect(&ray).unwrap());
        assert!((s.uv - Vec2::new(0.625, 1.25)).length() < 1e-5, "{}", s.uv);
        // Non-finite uvs are ignored: the barycentric uv stays.
        let t = tri().with_uvs([Vec2::NAN, Vec2::ZERO, Vec2::ONE]);
        assert!(t.uvs().is_none() && t.attributes().is_none());
        let s = t.surface(&ray, &t.intersect(&ray).unwrap());
        assert!((s.uv - Vec2::new(0.25, 0.5)).length() < 1e-6);
    }

    #[test]
    fn random_hits_lie_on_the_triangle() {
        let mut rng = Rng::new(11, 0);
        let t = Triangle::new(
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 1.0),
            Vec3::new(-1.0, -1.0, 3.0),
        )
        .unwrap();
        let n = t.face_normal();
        let mut hits = 0;
        for _ in 0..2000 {
            let origin = random_in_box(&mut rng, Vec3::splat(-5.0), Vec3::splat(5.0));
            let target = random_in_box(
                &mut rng,
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(1.0, 2.0, 3.0),
            );
            let ray = Ray::new(origin, (target - origin).normalize());
            if let Some(hit) = t.intersect(&ray) {
                hits += 1;
                let s = t.surface(&ray, &hit);
                assert!((s.point - ray.at(hit.t)).length() < 1e-4);
                assert!((s.point - t.v0()).dot(n).abs() < 1e-4);
                assert!(hit.u >= 0.0 && hit.v >= 0.0 && hit.u + hit.v <= 1.0 + 1e-6);
            }
        }
        assert!(hits > 200, "{hits}");
    }

    /// Möller-Trumbore in f64: the reference (t, u, v) of the line through the ray, or None when
    /// parallel.
    fn reference(t: &Triangle, ray: &Ray) -> Option<(f64, f64, f64)> {
        let [v0, v1, v2] = t.vertices().map(|v| v.as_dvec3());
        let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
        let (e1, e2) = (v1 - v0, v2 - v0);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            return None;
        }
        let s = o - v0;
        let q = s.cross(e1);
        Some((e2.dot(q) / det, s.dot(p) / det, d.dot(q) / det))
    }

    #[test]
    fn random_rays_agree_with_an_f64_reference() {
        // Away from the edges (margin in barycentric weight) and the range ends, the watertight
        // test must give the same answer as exact-enough f64 arithmetic, with the same t, u, v.
        let mut rng = Rng::new(12, 3);
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..4000 {
            let [a, b, c] =
                [0; 3].map(|_| random_in_box(&mut rng, Vec3::splat(-3.0), Vec3::splat(3.0)));
            let Some(t) = Triangle::new(a, b, c) else {
                continue;
            };
            let origin = random_in_box(&mut rng, Vec3::splat(-6.0), Vec3::splat(6.0));
            let (s, r) = (1.3 * rng.next_f32() - 0.3, 1.3 * rng.next_f32() - 0.3);
            let target = a + (b - a) * s + (c - a) * r;
            let Some(direction) = (target - origin).try_normalize() else {
                continue;
            };
            let ray = Ray::with_range(origin, direction, 0.0, 2.0 + 20.0 * rng.next_f32());
            let Some((rt, ru, rv)) = reference(&t, &ray) else {
                continue;
            };
            let margin = ru.min(rv).min(1.0 - ru - rv);
            let range = (rt - ray.t_min as f64).min(ray.t_max as f64 - rt);
            let found = t.intersect(&ray);
            if margin > 1e-3 && range > 1e-3 {
                let hit = found.unwrap_or_else(|| panic!("missed {ray:?} {t:?}"));
                hits += 1;
                let scale = 1.0 + rt.abs();
                assert!((hit.t as f64 - rt).abs() < 1e-4 * scale, "{} {rt}", hit.t);
                assert!((hit.u as f64 - ru).abs() < 1e-4 && (hit.v as f64 - rv).abs() < 1e-4);
            } else if margin < -1e-3 || range < -1e-3 {
                assert!(found.is_none(), "false hit {found:?} for {ray:?} {t:?}");
                misses += 1;
            }
        }
        assert!(hits > 600 && misses > 600, "{hits} {misses}");
    }

    /// A closed sphere-like mesh with shared vertices: the icosahedron subdivided `levels` times,
    /// moved by `transform` (each vertex once, so shared vertices stay bitwise equal).
    fn geodesic_sphere(
        levels: u32,
        transform: impl Fn(DVec3) -> Vec3,
    ) -> (Vec<Vec3>, Vec<[usize; 3]>) {
        let phi = (1.0 + 5f64.sqrt()) / 2.0;
        let mut vertices: Vec<DVec3> = [
            (-1.0, phi, 0.0),
            (1.0, phi, 0.0),
            (-1.0, -phi, 0.0),
            (1.0, -phi, 0.0),
            (0.0, -1.0, phi),
            (0.0, 1.0, phi),
            (0.0, -1.0, -phi),
            (0.0, 1.0, -phi),
            (phi, 0.0, -1.0),
            (phi, 0.0, 1.0),
            (-phi, 0.0, -1.0),
            (-phi, 0.0, 1.0),
        ]
        .map(|(x, y, z)| DVec3::new(x, y, z).normalize())
        .to_vec();
        let mut faces = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..levels {
            let mut midpoints = HashMap::new();
            let mut midpoint = |a: usize, b: usize, vertices: &mut Vec<DVec3>| {
                *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    vertices.push(((vertices[a] + vertices[b]) * 0.5).normalize());
                    vertices.len() - 1
                })
            };
            faces = faces
                .iter()
                .flat_map(|&[a, b, c]| {
                    let ab = midpoint(a, b, &mut vertices);
                    let bc = midpoint(b, c, &mut vertices);
                    let ca = midpoint(c, a, &mut vertices);
                    [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
                })
                .collect();
        }
        (vertices.into_iter().map(transform).collect(), faces)
    }

    #[test]
    fn geodesic_sphere_fixture_is_closed_and_outward() {
        // Guards the watertightness test below: every edge is used exactly once in each direction.
        let (vertices, faces) = geodesic_sphere(1, |p| p.as_vec3());
        assert_eq!((vertices.len(), faces.len()), (42, 80));
        let mut edges = HashMap::new();
        for &[a, b, c] in &faces {
            for edge in [(a, b), (b, c), (c, a)] {
                *edges.entry(edge).or_insert(0) += 1;
            }
            let n = (vertices[b] - vertices[a]).cross(vertices[c] - vertices[a]);
            assert!(
                n.dot(vertices[a] + vertices[b] + vertices[c]) > 0.0,
                "inward face"
            );
        }
        assert_eq!(edges.len(), 240);
        assert!(edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1)));
    }

    /// The original f32 Möller-Trumbore with precomputed edges: leaks through shared edges.
    fn moller_trumbore_hits(t: &Triangle, ray: &Ray) -> bool {
        let (edge1, edge2) = (t.v1() - t.v0(), t.v2() - t.v0());
        let p = ray.direction.cross(edge2);
        let determinant = edge1.dot(p);
        if determinant == 0.0 {
            return false;
        }
        let inverse = 1.0 / determinant;
        let s = ray.origin - t.v0();
        let u = s.dot(p) * inverse;
        let q = s.cross(edge1);
        let v = ray.direction.dot(q) * inverse;
        let d = edge2.dot(q) * inverse;
        (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && d > ray.t_min && d < ray.t_max
    }

    #[test]
    fn no_ray_slips_through_a_closed_mesh() {
        // From points inside a closed mesh every ray leaves through the surface. The rays aim at
        // the vertices and at points on the edges (rounding puts them a hair to either side) and
        // in random directions; at least one triangle must report the hit, at the right place.
        let mut rng = Rng::new(2024, 1);
        let mut rays = 0;
        let mut moller_trumbore_leaks = 0;
        for round in 0..4 {
            // Off-centre, rotated, scaled: vertex coordinates with full mantissas.
            let (axis, angle) = (rng.unit_vector().as_dvec3(), 6.0 * rng.next_f32() as f64);
            let rotation = glam::DQuat::from_axis_angle(axis, angle);
            let scale = [1.0, 1e-3, 250.0][round % 3];
            let centre =
                (rng.in_box(Vec3::splat(-10.0), Vec3::splat(10.0)) * scale as f32).as_dvec3();
            let (vertices, faces) = geodesic_sphere(1 + round as u32 / 3, |p| {
                (rotation * p * scale + centre).as_vec3()
            });
            let triangles: Vec<Triangle> = faces
                .iter()
                .map(|&[a, b, c]| Triangle::new(vertices[a], vertices[b], vertices[c]).unwrap())
                .collect();
            let mut targets: Vec<Vec3> = vertices.clone();
            for &[a, b, c] in &faces {
                for (p, q) in [(a, b), (b, c), (c, a)] {
                    let s = rng.next_f32();
                    targets.push(vertices[p] + (vertices[q] - vertices[p]) * s);
                    targets.push(vertices[p].lerp(vertices[q], 0.5));
                }
            }
            for _ in 0..[12, 12, 12, 3][round] {
                // Anywhere from the centre to near the surface (the inscribed radius is > 0.79).
                let origin = centre.as_vec3()
                    + rng.unit_vector() * (0.78 * rng.next_f32().sqrt()) * scale as f32;
                let random = (0..100).map(|_| origin + rng.unit_vector());
                for target in targets.iter().copied().chain(random) {
                    let ray = Ray::new(origin, (target - origin).normalize());
                    rays += 1;
                    let hits: Vec<(usize, LocalHit)> = triangles
                        .iter()
                        .enumerate()
                        .filter_map(|(i, t)| Some((i, t.intersect(&ray)?)))
                        .collect();
                    assert!(!hits.is_empty(), "ray {ray:?} slipped through");
                    if !triangles.iter().any(|t| moller_trumbore_hits(t, &ray)) {
                        moller_trumbore_leaks += 1;
                    }
                    for (i, hit) in hits {
                        // The mesh is convex: every hit is the one exit point, on the triangle.
                        let s = triangles[i].surface(&ray, &hit);
                        let radius = scale as f32;
                        assert!((s.point - ray.at(hit.t)).length() < 1e-5 * radius);
                        assert!(hit.u >= -1e-6 && hit.v >= -1e-6 && hit.u + hit.v <= 1.0 + 1e-6);
                        let distance = (s.point - origin).dot(s.geometric_normal);
                        let plane = (triangles[i].v0() - origin).dot(s.geometric_normal);
                        assert!(
                            (distance - plane).abs() < 1e-5 * radius,
                            "{distance} {plane}"
                        );
                    }
                }
            }
        }
        // The rays do probe the edges: the non-watertight test lets some through.
        assert!(
            rays > 20_000 && moller_trumbore_leaks > 0,
            "{rays} {moller_trumbore_leaks}"
        );
        eprintln!("{rays} rays, {moller_trumbore_leaks} slip through with f32 Moller-Trumbore");
    }
}
