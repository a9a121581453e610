//! Lanes of a ray packet: one f32 per ray, for the slab tests of packet traversal
//! ([`super::packet`]). Four lanes are glam's `Vec4` (SSE);
//! eight are an AVX register, used only inside functions compiled for AVX. Both have the
//! operations of the single-ray slab test with its operand order (`min` and `max` return their
//! second operand when either is NaN), so each lane computes exactly what the single ray does.

use glam::Vec4;

pub(super) trait Lanes<const N: usize>: Copy {
    fn splat(value: f32) -> Self;
    fn from_fn(f: impl Fn(usize) -> f32) -> Self;
    fn sub(self, other: Self) -> Self;
    fn mul(self, other: Self) -> Self;
    fn min(self, other: Self) -> Self;
    fn max(self, other: Self) -> Self;
    /// Bit i set where lane i of self <= lane i of other (false for NaN).
    fn le_mask(self, other: Self) -> u32;
    fn lane(self, i: usize) -> f32;
    /// The least and the greatest lane (for lanes without NaN).
    fn min_lane(self) -> f32;
    fn max_lane(self) -> f32;
}

impl Lanes<4> for Vec4 {
    #[inline(always)]
    fn splat(value: f32) -> Self {
        Vec4::splat(value)
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f32) -> Self {
        Vec4::new(f(0), f(1), f(2), f(3))
    }
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        self - other
    }
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        self * other
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        Vec4::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        Vec4::max(self, other)
    }
    #[inline(always)]
    fn le_mask(self, other: Self) -> u32 {
        self.cmple(other).bitmask()
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f32 {
        self.to_array()[i & 3]
    }
    #[inline(always)]
    fn min_lane(self) -> f32 {
        self.min_element()
    }
    #[inline(always)]
    fn max_lane(self) -> f32 {
        self.max_element()
    }
}

/// Eight lanes in an AVX register. Only functions compiled with AVX enabled may use it: its
/// methods are inlined into them, intrinsics and all.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(super) struct Lanes8(std::arch::x86_64::__m256);

#[cfg(target_arch = "x86_64")]
impl Lanes<8> for Lanes8 {
    // SAFETY (every method): the AVX intrinsics run only inside `#[target_feature(enable =
    // "avx")]` functions, which are called only after AVX was detected.
    #[inline(always)]
    fn splat(value: f32) -> Self {
        unsafe { Lanes8(std::arch::x86_64::_mm256_set1_ps(value)) }
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f32) -> Self {
        unsafe {
            Lanes8(std::arch::x86_64::_mm256_setr_ps(
                f(0),
                f(1),
                f(2),
                f(3),
                f(4),
                f(5),
                f(6),
                f(7),
            ))
        }
    }
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        unsafe { Lanes8(std::arch::x86_64::_mm256_sub_ps(self.0, other.0)) }
    }
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        unsafe { Lanes8(std::arch::x86_64::_mm256_mul_ps(self.0, other.0)) }
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        unsafe { Lanes8(std::arch::x86_64::_mm256_min_ps(self.0, other.0)) }
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        unsafe { Lanes8(std::arch::x86_64::_mm256_max_ps(self.0, other.0)) }
    }
    #[inline(always)]
    fn le_mask(self, other: Self) -> u32 {
        use std::arch::x86_64::*;
        unsafe { _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, other.0)) as u32 }
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f32 {
        let mut values = [0.0f32; 8];
        unsafe { std::arch::x86_64::_mm256_storeu_ps(values.as_mut_ptr(), self.0) };
        values[i & 7]
    }
    #[inline(always)]
    fn min_lane(self) -> f32 {
        use std::arch::x86_64::*;
        unsafe {
            let m = _mm_min_ps(
                _mm256_castps256_ps128(self.0),
                _mm256_extractf128_ps::<1>(self.0),
            );
            let m = _mm_min_ps(m, _mm_movehl_ps(m, m));
            _mm_cvtss_f32(_mm_min_ss(m, _mm_shuffle_ps::<0b01>(m, m)))
        }
    }
    #[inline(always)]
    fn max_lane(self) -> f32 {
        use std::arch::x86_64::*;
        unsafe {
            let m = _mm_max_ps(
                _mm256_castps256_ps128(self.0),
                _mm256_extractf128_ps::<1>(self.0),
            );
            let m = _mm_max_ps(m, _mm_movehl_ps(m, m));
            _mm_cvtss_f32(_mm_max_ss(m, _mm_shuffle_ps::<0b01>(m, m)))
        }
    }
}
