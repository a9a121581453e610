//! The film: linear RGB pixels, their coverage (alpha) and the optional AOV buffers (what the
//! pixel-centre ray saw first).

use glam::Vec3;

/// What the pixel-centre eye ray saw first (for the AOVs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstHit {
    pub depth: f32,
    pub normal: Vec3,
    pub albedo: Vec3,
    pub id: f32,
}

impl FirstHit {
    pub const BACKGROUND: FirstHit = FirstHit {
        depth: f32::INFINITY,
        normal: Vec3::ZERO,
        albedo: Vec3::ZERO,
        id: -1.0,
    };
}

/// Which arbitrary output variables to record.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AovSet {
    pub depth: bool,
    pub normal: bool,
    pub albedo: bool,
    pub id: bool,
    /// The variance of each pixel's estimate (of its luminance), from its samples' spread.
    pub variance: bool,
}

impl AovSet {
    pub fn any(&self) -> bool {
        self.first_hit() || self.variance
    }

    /// Any AOV read from the eye ray's first hit (depth, normal, albedo, id).
    pub fn first_hit(&self) -> bool {
        self.depth || self.normal || self.albedo || self.id
    }

    /// Parses a comma-separated list such as `depth,normal,albedo,id`.
    pub fn parse(list: &str) -> Result<AovSet, String> {
        let mut set = AovSet::default();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "depth" => set.depth = true,
                "normal" => set.normal = true,
                "albedo" => set.albedo = true,
                "id" => set.id = true,
                "variance" => set.variance = true,
                other => {
                    return Err(format!(
                        "unknown AOV '{other}': expected depth, normal, albedo, id or variance"
                    ))
                }
            }
        }
        Ok(set)
    }
}

impl std::str::FromStr for AovSet {
    type Err = String;

    fn from_str(list: &str) -> Result<AovSet, String> {
        AovSet::parse(list)
    }
}

#[derive(Clone, Debug)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Vec3>,
    /// Filtered fraction of eye samples that hit something, per pixel. When the output has an
    /// alpha channel, `pixels` are premultiplied by it (eye rays that miss add nothing). Empty
    /// in a film made [`Film::without_coverage`].
    pub alpha: Vec<f32>,
    pub aovs: AovSet,
    pub depth: Vec<f32>,
    pub normal: Vec<Vec3>,
    pub albedo: Vec<Vec3>,
    pub id: Vec<f32>,
    /// Variance of each pixel's luminance estimate: its samples' variance over their count (0
    /// with fewer than two samples).
    pub variance: Vec<f32>,
}

/// `n` zero vectors in zeroed memory from the allocator, in 2 MiB pages where it can (a film
/// is written whole, so huge pages cost it no memory). `vec![Vec3::ZERO; n]` would fill them on
/// this thread; [`Film::fault_in`] touches them on the render's threads instead. A small page's
/// fault costs about 2.5 us on the benchmark VM: a 512 x 512 film's colour is 768 of them, or
/// one 2 MiB page and 256.
fn zero_vectors(n: usize) -> Vec<Vec3> {
    let mut vectors = bytemuck::zeroed_vec(n);
    crate::memory::prefer_large_pages(&mut vectors);
    vectors
}

impl Film {
    /// Writes the zeros of a new film's colour and coverage again, in parallel chunks on the
    /// calling thread pool: their fresh pages are then faulted in side by side before the
    /// render, not one tile at a time while the film's lock is held (a fault costs about 2.5 us
    /// on the benchmark VM, and a 512 x 512 film is 512 of them beside its huge page).
    pub fn fault_in(&mut self) {
        use rayon::prelude::*;
        const CHUNK: usize = 1 << 14;
        rayon::join(
            || {
                self.pixels
                    .par_chunks_mut(CHUNK)
                    .for_each(|c| c.fill(Vec3::ZERO))
            },
            || self.alpha.par_chunks_mut(CHUNK).for_each(|c| c.fill(0.0)),
        );
    }

    pub fn new(width: u32, height: u32, aovs: AovSet) -> Film {
        let mut film = Film::without_coverage(width, height, aovs);
        film.alpha = vec![0.0; film.pixels.len()];
        film
    }

    /// A film that keeps no coverage (`alpha` empty), for an image written without an alpha
    /// channel: a float per pixel less, 1 MiB of fresh pages at 512 x 512 (256 page faults).
    pub fn without_coverage(width: u32, height: u32, aovs: AovSet) -> Film {
        let n = width as usize * height as usize;
        let sized = |on: bool| if on { n } else { 0 };
        Film {
            width,
            height,
            pixels: zero_vectors(n),
            alpha: Vec::new(),
            aovs,
            depth: vec![f32::INFINITY; sized(aovs.depth)],
            normal: zero_vectors(sized(aovs.normal)),
            albedo: zero_vectors(sized(aovs.albedo)),
            id: vec![-1.0; sized(aovs.id)],
            variance: vec![0.0; sized(aovs.variance)],
        }
    }

    pub fn set_first_hit(&mut self, index: usize, first: &FirstHit) {
        if self.aovs.depth {
            self.depth[index] = first.depth;
        }
        if self.aovs.normal {
            self.normal[index] = first.normal;
        }
        if self.aovs.albedo {
            self.albedo[index] = first.albedo;
        }
        if self.aovs.id {
            self.id[index] = first.id;
        }
    }
}

/// Fractional bits of the fixed-point sums: terms down to 2^-64 are kept, sums up to 2^63.
const FRACTION_BITS: i32 = 64;
/// Terms of magnitude 2^60 or more do not fit the sums' headroom and count as non-finite.
const MAX_SHIFT: i32 = 60 + FRACTION_BITS - 24;

/// The exact value of a finite f32 in 64.64 fixed point (truncated below 2^-64), and whether
/// it does not fit (not finite, or 2^60 and more). Branch-light: it runs per sample index.
#[inline(always)]
fn to_fixed(value: f32) -> (i128, bool) {
    let bits = value.to_bits();
    let biased = ((bits >> 23) & 0xff) as i32;
    let hidden = if biased == 0 { 0 } else { 0x80_0000 };
    let mantissa = ((bits & 0x7f_ffff) | hidden) as u64;
    // value = mantissa * 2^(max(biased, 1) - 150), so value * 2^64 = mantissa * 2^shift.
    let shift = biased.max(1) - 150 + FRACTION_BITS;
    let magnitude = if shift >= 0 {
        (mantissa as i128) << shift.min(MAX_SHIFT)
    } else {
        (mantissa >> (-shift).min(63)) as i128
    };
    let signed = if bits >> 31 == 0 {
        magnitude
    } else {
        -magnitude
    };
    (signed, shift > MAX_SHIFT)
}

/// The un-normalised filter sums of one pixel over some of its samples: weighted radiance,
/// weighted coverage and the weights, each term an f32 product added exactly in fixed point.
/// Integer addition is associative, so the sums over sample ranges 0..a and a..b add up to
/// exactly the sums over 0..b: rendering sample ranges apart and merging them gives the bits of
/// a render that took all samples at once.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PixelSums {
    pub color: [i128; 3],
    pub coverage: i128,
    pub weight: i128,
    /// A sample had a non-finite (or beyond 2^60) radiance: the pixel is written black.
    pub nonfinite: bool,
}

impl PixelSums {
    /// Adds one sample index's terms: `color` and `coverage` already multiplied by `weight`.
    #[inline]
    pub fn add(&mut self, color: Vec3, coverage: f32, weight: f32) {
        let (r, r_bad) = to_fixed(color.x);
        let (g, g_bad) = to_fixed(color.y);
        let (b, b_bad) = to_fixed(color.z);
        let (c, c_bad) = to_fixed(coverage);
        let (w, w_bad) = to_fixed(weight);
        if r_bad | g_bad | b_bad | c_bad | w_bad {
            self.nonfinite = true;
            return;
        }
        // Wrapping: the total is order-independent even if a partial sum overflows.
        self.color[0] = self.color[0].wrapping_add(r);
        self.color[1] = self.color[1].wrapping_add(g);
        self.color[2] = self.color[2].wrapping_add(b);
        self.coverage = self.coverage.wrapping_add(c);
        self.weight = self.weight.wrapping_add(w);
    }

    /// The sums of both sample sets.
    pub fn merge(&mut self, other: &PixelSums) {
        for (a, b) in self.color.iter_mut().zip(other.color) {
            *a = a.wrapping_add(b);
        }
        self.coverage = self.coverage.wrapping_add(other.coverage);
        self.weight = self.weight.wrapping_add(other.weight);
        self.nonfinite |= other.nonfinite;
    }

    /// The filtered pixel (colour, coverage), or `None` when a sample was not finite. A pixel
    /// whose weights cancel (negative filter lobes) is black.
    pub fn resolve(&self) -> Option<(Vec3, f32)> {
        if self.nonfinite {
            return None;
        }
        // The 2^64 scale cancels in the quotients.
        let total = self.weight as f64;
        if !(total.abs() * (-FRACTION_BITS as f64).exp2() > 1e-12) {
            return Some((Vec3::ZERO, 0.0));
        }
        let [r, g, b] = self.color.map(|c| (c as f64 / total) as f32);
        Some((Vec3::new(r, g, b), (self.coverage as f64 / total) as f32))
    }
}

/// The exact value of a finite f64 in 64.64 fixed point (truncated below 2^-64), or None when it
/// does not fit (not finite, or 2^60 and more).
#[inline]
fn to_fixed_f64(value: f64) -> Option<i128> {
    if !(value.abs() < (1u64 << 60) as f64) {
        return None;
    }
    let bits = value.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let hidden = if biased == 0 { 0 } else { 1u64 << 52 };
    let mantissa = (bits & ((1u64 << 52) - 1)) | hidden;
    // value = mantissa * 2^(max(biased, 1) - 1075), so value * 2^64 = mantissa * 2^shift.
    let shift = biased.max(1) - 1075 + FRACTION_BITS;
    let magnitude = if shift >= 0 {
        (mantissa as i128) << shift
    } else {
        (mantissa >> (-shift).min(63)) as i128
    };
    Some(if bits >> 63 == 0 {
        magnitude
    } else {
        -magnitude
    })
}

/// A pixel's per-sample-index estimates x (its luminance, filtered) summed for the variance AOV:
/// their count, Σx and Σx², each term exact in fixed point, so (as for [`PixelSums`]) the sums
/// over sample ranges, or over the passes of a time-limited render, add up to the bits of one
/// render that took all the samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VarianceSums {
    pub count: u64,
    pub sum: i128,
    pub squares: i128,
    /// An estimate or its square did not fit (2^60 and more, or not finite).
    pub nonfinite: bool,
}

impl VarianceSums {
    /// Adds one estimate.
    #[inline]
    pub fn add(&mut self, x: f64) {
        match (to_fixed_f64(x), to_fixed_f64(x * x)) {
            (Some(value), Some(square)) => {
                self.count += 1;
                self.sum = self.sum.wrapping_add(value);
                self.squares = self.squares.wrapping_add(square);
            }
            _ => self.nonfinite = true,
        }
    }

    /// The sums of both sample sets.
    pub fn merge(&mut self, other: &VarianceSums) {
        self.count += other.count;
        self.sum = self.sum.wrapping_add(other.sum);
        self.squares = self.squares.wrapping_add(other.squares);
        self.nonfinite |= other.nonfinite;
    }

    /// The variance of the mean of the estimates: their sample variance over their count; 0
    /// with fewer than two, infinite when one did not fit.
    pub fn variance(&self) -> f32 {
        if self.nonfinite {
            return f32::INFINITY;
        }
        if self.count < 2 {
            return 0.0;
        }
        let scale = (-FRACTION_BITS as f64).exp2();
        let n = self.count as f64;
        let (sum, squares) = (self.sum as f64 * scale, self.squares as f64 * scale);
        let m2 = (squares - sum * sum / n).max(0.0);
        (m2 / (n - 1.0) / n) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_point_is_exact_for_representable_values() {
        // 1.5 * 2^64, -2^-10 * 2^64, the largest f32 below 2^60, a subnormal truncates to 0.
        let fits = |v: f32| match to_fixed(v) {
            (f, false) => Some(f),
            (_, true) => None,
        };
        assert_eq!(fits(1.5), Some(3i128 << 63));
        assert_eq!(fits(-0.0009765625), Some(-(1i128 << 54)));
        assert_eq!(fits(0.0), Some(0));
        assert_eq!(fits(-0.0), Some(0));
        assert_eq!(fits(f32::from_bits(1)), Some(0));
        let below = f32::from_bits((2f32.powi(60)).to_bits() - 1);
        assert_eq!(fits(below), Some(((1i128 << 24) - 1) << (60 - 24 + 64)));
        assert_eq!(fits(2f32.powi(60)), None);
        assert_eq!(fits(-2f32.powi(61)), None);
        assert_eq!(fits(f32::INFINITY), None);
        assert_eq!(fits(f32::NAN), None);
        // Every f32 between 2^-40 and 2^59 converts exactly: back through f64 gives it again.
        let mut x = 2f32.powi(-40);
        while x < 2f32.powi(59) {
            for v in [x, -x * 1.337] {
                let f = fits(v).unwrap();
                assert_eq!((f as f64 * 2f64.powi(-64)) as f32, v);
            }
            x *= 1.61;
        }
    }

    #[test]
    fn sums_split_anywhere_merge_to_the_same_bits() {
        // Terms of very different magnitudes, where f32 or f64 addition depends on the order.
        let terms: Vec<(Vec3, f32, f32)> = (0..200)
            .map(|i| {
                let t = i as f32;
                let w = ((t * 0.37).sin() + 0.2) * 1.7;
                (Vec3::new(1e6 * t.cos(), 1e-5 * t, 3.3) * w, w * 0.5, w)
            })
            .collect();
        let mut all = PixelSums::default();
        for &(c, a, w) in &terms {
            all.add(c, a, w);
        }
        for split in [0, 1, 77, 199, 200] {
            let (mut head, mut tail) = (PixelSums::default(), PixelSums::default());
            for &(c, a, w) in &terms[..split] {
                head.add(c, a, w);
            }
            for &(c, a, w) in terms[split..].iter().rev() {
                tail.add(c, a, w);
            }
            tail.merge(&head);
            assert_eq!(tail, all, "split at {split}");
        }
        let mut bad = PixelSums::default();
        bad.add(Vec3::new(f32::NAN, 0.0, 0.0), 1.0, 1.0);
        assert_eq!(bad.resolve(), None);
        // Mean of 2 and 4 weighted 1 and 3: 3.5.
        let mut mean = PixelSums::default();
        mean.add(Vec3::splat(2.0), 1.0, 1.0);
        mean.add(Vec3::splat(12.0), 0.0, 3.0);
        assert_eq!(mean.resolve(), Some((Vec3::splat(3.5), 0.25)));
    }
}
