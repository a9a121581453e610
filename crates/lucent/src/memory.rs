//! The process's memory policy: large blocks in their own mappings aligned to 2 MiB, so the
//! buffers that are written whole (the film) can ask for 2 MiB pages, and the page advice for
//! blocks written sparsely or left with spare pages. The allocator is a process-wide choice, so
//! the binary makes it (the command line installs [`LargePages`] as its global allocator); the
//! library only offers it, and its advice is harmless under any other allocator.
//!
//! Why: on the benchmark VM a fresh 4 KiB page costs about 2.5 us to fault in, and a 512 x 512
//! render's film is 4 MiB, a thousand faults (a tenth of a small render) taken while tiles are
//! copied in; 4 MiB in 2 MiB pages fault in 0.4 ms. Huge pages are not the default for every
//! large block: a block with spare capacity (a growing vector, a read buffer) would hold up to
//! 2 MiB more resident each, 3 MiB on balls5's peak of 17 MiB.

use std::alloc::{GlobalAlloc, Layout, System};
use std::mem::MaybeUninit;

/// The size of a transparent huge page on x86-64 and of the blocks that get them.
pub const LARGE_PAGE: usize = 2 << 20;

/// A global allocator: blocks of at least [`LARGE_PAGE`] bytes get their own mapping starting
/// on a 2 MiB boundary (so [`prefer_large_pages`] finds whole huge pages in them), returned to
/// the system when freed; everything smaller goes to the system allocator. Mappings are not
/// rounded up to 2 MiB. Elsewhere than Linux it is the system allocator.
pub struct LargePages;

#[cfg(target_os = "linux")]
mod large {
    use super::LARGE_PAGE;

    const SMALL_PAGE: usize = 4096;

    fn mapping_length(size: usize) -> usize {
        size.div_ceil(SMALL_PAGE) * SMALL_PAGE
    }

    /// A fresh zeroed mapping of `size` bytes starting on a 2 MiB boundary, or null.
    pub fn map(size: usize) -> *mut u8 {
        let length = mapping_length(size);
        let Some(reserved) = length.checked_add(LARGE_PAGE) else {
            return std::ptr::null_mut();
        };
        // SAFETY: an anonymous private mapping at an address of the kernel's choosing touches
        // no existing memory; the result is checked before use.
        let start = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                reserved,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            )
        };
        if start == libc::MAP_FAILED {
            return std::ptr::null_mut();
        }
        let start = start as usize;
        let aligned = start.div_ceil(LARGE_PAGE) * LARGE_PAGE;
        // SAFETY: both ranges lie inside the mapping just made and are not handed out.
        unsafe {
            if aligned > start {
                libc::munmap(start as *mut libc::c_void, aligned - start);
            }
            let tail = start + reserved - (aligned + length);
            if tail > 0 {
                libc::munmap((aligned + length) as *mut libc::c_void, tail);
            }
        }
        aligned as *mut u8
    }

    /// Returns a block from [`map`] of `size` bytes to the system.
    ///
    /// # Safety
    /// `pointer` came from [`map`] (or [`remap`]) with this `size` and is not used again.
    pub unsafe fn unmap(pointer: *mut u8, size: usize) {
        // SAFETY: the caller's contract: exactly this block's own mapping.
        unsafe {
            libc::munmap(pointer as *mut libc::c_void, mapping_length(size));
        }
    }

    /// Grows or shrinks a block from [`map`], moving its pages (not copying them) if need be.
    ///
    /// # Safety
    /// As [`unmap`]; on success the old pointer is no longer valid.
    pub unsafe fn remap(pointer: *mut u8, size: usize, new_size: usize) -> *mut u8 {
        // SAFETY: the caller's contract: the block's own mapping; the new mapping keeps its
        // huge-page advice (a property of the mapping, not of the address).
        let moved = unsafe {
            libc::mremap(
                pointer as *mut libc::c_void,
                mapping_length(size),
                mapping_length(new_size),
                libc::MREMAP_MAYMOVE,
            )
        };
        if moved == libc::MAP_FAILED {
            std::ptr::null_mut()
        } else {
            moved as *mut u8
        }
    }
}

impl LargePages {
    /// Blocks of this layout get their own mapping (larger alignments than a page, which
    /// nothing here asks for, stay with the system allocator).
    #[inline]
    fn is_large(size: usize, align: usize) -> bool {
        cfg!(target_os = "linux") && size >= LARGE_PAGE && align <= 4096
    }
}

// SAFETY: every block is either the system allocator's (small sizes, passed through unchanged)
// or its own mapping (large sizes); which one is decided by the layout's size and alignment
// alone, which the caller passes back unchanged to `dealloc` and `realloc`, so a block always
// returns to the allocator that made it. Mappings are page-aligned, so any alignment up to a
// page holds.
unsafe impl GlobalAlloc for LargePages {
    #[inline]
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        #[cfg(target_os = "linux")]
        if Self::is_large(layout.size(), layout.align()) {
            return large::map(layout.size());
        }
        // SAFETY: forwarded with the caller's guarantees (a layout of non-zero size).
        unsafe { System.alloc(layout) }
    }

    #[inline]
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // Fresh anonymous mappings are zeroed by the kernel.
        #[cfg(target_os = "linux")]
        if Self::is_large(layout.size(), layout.align()) {
            return large::map(layout.size());
        }
        // SAFETY: as in `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    #[inline]
    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        #[cfg(target_os = "linux")]
        if Self::is_large(layout.size(), layout.align()) {
            // SAFETY: a large layout's block came from `large::map` or `large::remap`.
            unsafe { large::unmap(pointer, layout.size()) };
            return;
        }
        // SAFETY: a small layout's block came from the system allocator.
        unsafe { System.dealloc(pointer, layout) }
    }

    #[inline]
    unsafe fn realloc(&self, pointer: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let was_large = Self::is_large(layout.size(), layout.align());
        let will_be_large = Self::is_large(new_size, layout.align());
        #[cfg(target_os = "linux")]
        if was_large && will_be_large {
            // SAFETY: a large block from `large::map`/`remap`, of the layout's size.
            return unsafe { large::remap(pointer, layout.size(), new_size) };
        }
        if !was_large && !will_be_large {
            // SAFETY: a small block of the system allocator's, forwarded as such.
            return unsafe { System.realloc(pointer, layout, new_size) };
        }
        // Crossing the threshold: a new block of the other kind, the contents copied.
        // SAFETY: the new layout is valid (the caller guarantees new_size does not overflow
        // when rounded to the alignment); the copy covers the smaller of the two blocks, both
        // live; the old block is freed by the allocator that made it.
        unsafe {
            let new_layout = Layout::from_size_align_unchecked(new_size, layout.align());
            let moved = self.alloc(new_layout);
            if !moved.is_null() {
                std::ptr::copy_nonoverlapping(pointer, moved, layout.size().min(new_size));
                self.dealloc(pointer, layout);
            }
            moved
        }
    }
}

/// The whole small pages inside `items`: (first, end) addresses, or None when there is none.
#[cfg(target_os = "linux")]
fn whole_pages<T>(items: &[T]) -> Option<(usize, usize)> {
    // SAFETY: sysconf has no preconditions.
    let page = usize::try_from(unsafe { libc::sysconf(libc::_SC_PAGESIZE) }).ok()?;
    whole_pages_of(items, page)
}

/// The whole pages of `page` bytes inside `items`: (first, end) addresses, or None.
#[cfg(target_os = "linux")]
fn whole_pages_of<T>(items: &[T], page: usize) -> Option<(usize, usize)> {
    if page == 0 {
        return None;
    }
    let start = items.as_ptr() as usize;
    let first = start.next_multiple_of(page);
    let end = (start + std::mem::size_of_val(items)) / page * page;
    (end > first).then_some((first, end))
}

/// Asks for 2 MiB pages under the whole 2 MiB ranges of `items`, a block not yet written that
/// will be written whole (a film's pixels): one fault per 2 MiB instead of 512. Advice only
/// (the kernel follows it when transparent huge pages are `madvise` or `always`); it finds such
/// ranges in blocks from [`LargePages`], which start on a 2 MiB boundary.
pub fn prefer_large_pages<T>(items: &mut [T]) {
    #[cfg(target_os = "linux")]
    if let Some((first, end)) = whole_pages_of(items, LARGE_PAGE) {
        // SAFETY: whole 2 MiB ranges inside the caller's block, which is at least 2 MiB, so
        // its own anonymous mapping (under either allocator); the advice changes how the
        // pages are backed, not their contents.
        unsafe {
            libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = items;
}

/// Asks that the whole pages of `slots` (not yet written) stay small pages: for a block that
/// is written sparsely, whose untouched pages should cost no memory (a huge page makes a whole
/// 2 MiB resident at its first write). Advice only; blocks under [`LARGE_PAGE`] are left alone.
pub fn keep_small_pages<T>(slots: &mut [MaybeUninit<T>]) {
    #[cfg(target_os = "linux")]
    if std::mem::size_of_val(slots) >= LARGE_PAGE {
        if let Some((first, end)) = whole_pages(slots) {
            // SAFETY: whole pages inside the block, which is its own anonymous mapping (a
            // large block); the advice changes how they are backed, not their contents.
            unsafe {
                libc::madvise(
                    first as *mut libc::c_void,
                    end - first,
                    libc::MADV_NOHUGEPAGE,
                );
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = slots;
}

/// Hands the whole pages of `items`' spare capacity back to the system: pages written before
/// the values moved down (the BVH builder's parallel parts), which would otherwise stay
/// resident as long as the vector lives.
pub fn release_spare_pages<T>(items: &mut Vec<T>) {
    #[cfg(target_os = "linux")]
    if let Some((first, end)) = whole_pages(items.spare_capacity_mut()) {
        // SAFETY: whole pages inside the vector's own allocation, in its spare capacity, which
        // holds no values. The allocator's memory is private and anonymous, so MADV_DONTNEED
        // only drops these pages; a later write (a push) faults in zeroed ones.
        unsafe {
            libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_DONTNEED);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = items;
}

/// Hands the whole pages inside `items` back to the system while the block stays allocated:
/// for a large array whose parts are done with one after another (the BVH builder's references,
/// dropped as the tree's nodes grow), so the two are never resident whole at once. The values
/// in those pages read as zero bytes afterwards. Linux only; elsewhere nothing is released.
///
/// # Safety
/// All-zero bytes must be a valid `T` (plain numbers), since the items may be read (or
/// dropped) again.
pub unsafe fn discard_pages<T>(items: &mut [T]) {
    #[cfg(target_os = "linux")]
    if let Some((first, end)) = whole_pages(items) {
        // SAFETY: whole pages inside the caller's exclusively borrowed items, so no other value
        // lies in them; the memory is private and anonymous (a mapping of its own or the heap),
        // so MADV_DONTNEED only drops these pages and they read as zeros afterwards, which the
        // caller guarantees is a valid `T`.
        unsafe {
            libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_DONTNEED);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = items;
}

/// Hands the memory that reading and building freed back to the system before the render. The
/// allocator keeps freed heap pages resident (the file's chunks, the build references): 2 to 3
/// MiB of balls5's peak of 18 MiB, held through the whole render.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn return_freed_memory() {
    // SAFETY: malloc_trim only releases free memory of glibc's allocator (which serves every
    // block, or the small ones under [`LargePages`]); it has no preconditions.
    unsafe {
        libc::malloc_trim(0);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn return_freed_memory() {}

/// For a process that renders once (the command line): allocations of 128 KiB and more get
/// their own pages, returned to the system when freed. glibc otherwise raises that threshold
/// after the first large free (a chunk of the scene file), and later large blocks (the build's
/// references) stay resident once freed: 3 MiB of balls5's peak. A process-wide setting, so the
/// binary decides it; the library never calls it.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn release_large_allocations_promptly() {
    // SAFETY: mallopt only changes glibc's allocator policy; M_MMAP_THRESHOLD takes a size.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 * 1024);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn release_large_allocations_promptly() {}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(target_os = "linux")]
    #[test]
    fn discarded_pages_read_as_zeros_and_their_neighbours_keep_their_values() {
        let mut items: Vec<u64> = (1..=4 * 4096).collect();
        let (from, to) = (100, 3 * 1024 + 7);
        // SAFETY: zero is a valid u64.
        unsafe { discard_pages(&mut items[from..to]) };
        let (first, end) = whole_pages(&items[from..to]).unwrap();
        let base = items.as_ptr() as usize;
        let (first, end) = ((first - base) / 8, (end - base) / 8);
        // At least one whole page of the range went; nothing outside its whole pages did.
        assert!(first >= from && end <= to && end - first >= 512);
        for (k, &v) in items.iter().enumerate() {
            let expected = if (first..end).contains(&k) {
                0
            } else {
                k as u64 + 1
            };
            assert_eq!(v, expected, "item {k}");
        }
    }

    #[test]
    fn large_blocks_are_aligned_zeroed_and_keep_their_contents_when_resized() {
        let allocator = LargePages;
        let size = LARGE_PAGE + 12345;
        let layout = Layout::from_size_align(size, 16).unwrap();
        // SAFETY: the layout is non-zero; every access stays within the block's current size.
        unsafe {
            let block = allocator.alloc_zeroed(layout);
            assert!(!block.is_null());
            if cfg!(target_os = "linux") {
                assert_eq!(block as usize % LARGE_PAGE, 0);
            }
            let bytes = std::slice::from_raw_parts_mut(block, size);
            assert!(bytes.iter().all(|&b| b == 0));
            for (i, b) in bytes.iter_mut().enumerate() {
                *b = (i % 251) as u8;
            }
            // Grow (large to large), then shrink below the threshold (large to small), then
            // grow back (small to large): the common prefix survives each move.
            let grown = allocator.realloc(block, layout, 3 * LARGE_PAGE);
            assert!(!grown.is_null());
            let grown_layout = Layout::from_size_align(3 * LARGE_PAGE, 16).unwrap();
            let bytes = std::slice::from_raw_parts(grown, size);
            assert!(bytes.iter().enumerate().all(|(i, &b)| b == (i % 251) as u8));
            let small = allocator.realloc(grown, grown_layout, 1000);
            assert!(!small.is_null());
            let small_layout = Layout::from_size_align(1000, 16).unwrap();
            let bytes = std::slice::from_raw_parts(small, 1000);
            assert!(bytes.iter().enumerate().all(|(i, &b)| b == (i % 251) as u8));
            let again = allocator.realloc(small, small_layout, size);
            assert!(!again.is_null());
            let bytes = std::slice::from_raw_parts(again, 1000);
            assert!(bytes.iter().enumerate().all(|(i, &b)| b == (i % 251) as u8));
            allocator.dealloc(again, layout);
        }
    }

    #[test]
    fn small_blocks_go_to_the_system_allocator_unchanged() {
        let allocator = LargePages;
        let layout = Layout::from_size_align(64, 64).unwrap();
        // SAFETY: a non-zero layout, written within its size, freed with the same layout.
        unsafe {
            let block = allocator.alloc(layout);
            assert!(!block.is_null());
            assert_eq!(block as usize % 64, 0);
            block.write_bytes(7, 64);
            allocator.dealloc(block, layout);
        }
    }

    #[test]
    fn released_spare_pages_take_new_items() {
        // Capacity spanning many pages, length ending mid-page: the items kept are untouched
        // and the spare capacity can be filled again after its pages are handed back.
        let mut items: Vec<u64> = Vec::with_capacity(100_000);
        items.extend(0..1_000u64);
        for k in 0..50_000u64 {
            items.push(k * 3);
        }
        items.truncate(1_000);
        let capacity = items.capacity();
        release_spare_pages(&mut items);
        assert_eq!(items.capacity(), capacity);
        assert!(items.iter().enumerate().all(|(i, &v)| v == i as u64));
        items.extend(1_000..capacity as u64);
        assert!(items.iter().enumerate().all(|(i, &v)| v == i as u64));
    }

    #[test]
    fn page_advice_keeps_what_is_written() {
        // Advice changes how pages are backed, never what they hold: a block advised for huge
        // pages and one kept to small pages both read back every value written.
        let n = 3 * LARGE_PAGE / 8;
        let mut large: Vec<u64> = bytemuck::zeroed_vec(n);
        prefer_large_pages(&mut large);
        assert!(large.iter().all(|&v| v == 0));
        for (i, v) in large.iter_mut().enumerate() {
            *v = i as u64 * 7;
        }
        assert!(large.iter().enumerate().all(|(i, &v)| v == i as u64 * 7));
        let mut sparse: Vec<u64> = Vec::with_capacity(n);
        keep_small_pages(sparse.spare_capacity_mut());
        sparse.extend((0..n as u64).step_by(3));
        assert!(sparse.iter().enumerate().all(|(i, &v)| v == i as u64 * 3));
    }
}
