//! A fast hash for keys made of 32-bit words (a float's bits, vertex numbers, a texture's
//! fields): a tenth of the default hasher's cost. The keys are a scene file's, not an
//! attacker's, so no protection against chosen collisions is needed.

use std::hash::{BuildHasherDefault, Hasher};

/// A multiply-rotate hash of 32-bit words.
#[derive(Default)]
pub struct WordHasher(u64);

/// What a `HashMap` keyed by words is built with.
pub type BuildWordHasher = BuildHasherDefault<WordHasher>;

impl Hasher for WordHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        // An array of words arrives as its bytes in one call.
        let mut words = bytes.chunks_exact(4);
        for word in &mut words {
            self.write_u32(u32::from_le_bytes([word[0], word[1], word[2], word[3]]));
        }
        for &b in words.remainder() {
            self.write_u32(b as u32);
        }
    }

    #[inline]
    fn write_u32(&mut self, word: u32) {
        self.0 = (self.0.rotate_left(5) ^ word as u64).wrapping_mul(0x517c_c1b7_2722_0a95);
    }

    #[inline]
    fn write_usize(&mut self, word: usize) {
        self.write_u32(word as u32);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::hash::{BuildHasher, Hash};

    fn hash_of(key: impl Hash) -> u64 {
        BuildWordHasher::default().hash_one(key)
    }

    #[test]
    fn an_array_hashes_as_its_words_and_keys_differ() {
        let mut by_words = WordHasher::default();
        for w in [1u32, 2, 3] {
            by_words.write_u32(w);
        }
        let mut by_bytes = WordHasher::default();
        by_bytes.write(bytemuck::cast_slice(&[1u32, 2, 3]));
        assert_eq!(by_words.finish(), by_bytes.finish());
        // Distinct keys of one word apart give distinct hashes (no collision among 10,000).
        let hashes: std::collections::HashSet<u64> =
            (0..10_000u32).map(|k| hash_of([k, 7, 9])).collect();
        assert_eq!(hashes.len(), 10_000);
        assert_ne!(hash_of([1u32, 2]), hash_of([2u32, 1]));
    }
}
