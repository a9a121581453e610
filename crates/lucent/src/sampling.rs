//! Where a pixel's samples go and how they become the pixel's value.
//!
//! - Stratified jittered sampling (the default for spp > 1): the pixel is cut into a grid of
//!   `columns x rows = spp` cells, as square as spp allows (16 gives 4 x 4, 8 gives 2 x 4), and
//!   sample `s` lies at a random point of cell `s`. A thin lens draws its lens point from a second
//!   grid of the same shape, cell `permute(s)`, so lens and image positions are both stratified but
//!   not correlated. All randomness comes from `Rng::for_sample(pixel, s, seed)`.
//! - Reconstruction filters (`image: { filter: { kind: mitchell, radius: 2 } }`): a pixel is the
//!   weighted mean of every sample within `radius` pixels of its centre, weight
//!   `f(dx) * f(dy)`. Samples of neighbouring pixels are recomputed from their seeds, so a pixel
//!   never depends on which thread rendered its neighbours.
//! - Adaptive supersampling (`image: { adaptive: { threshold: 0.1, depth: 3 } }`), POV-Ray's
//!   method: rays through the four pixel corners; where any two differ by more than `threshold`
//!   (sum of the absolute channel differences), the square is cut into four and the five new
//!   points traced, recursively down to `depth` levels. The pixel is the area-weighted mean of its
//!   squares' corner means (a box filter).
//!
//! spp 1 without adaptive sampling is one ray through the pixel centre, whatever the filter.

use glam::Vec2;

/// A separable reconstruction filter of a given radius in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    pub kind: FilterKind,
    /// Support half-width in pixels, at least 0.5.
    pub radius: f32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterKind {
    Box,
    Tent,
    /// A Gaussian of standard deviation radius / 3, shifted down to reach 0 at the radius.
    Gaussian,
    /// Mitchell and Netravali's cubic with B = C = 1/3, stretched from [-2, 2] to the radius.
    Mitchell,
}

impl std::str::FromStr for FilterKind {
    type Err = String;

    /// `box`, `tent`, `gaussian` or `mitchell`.
    fn from_str(text: &str) -> Result<FilterKind, String> {
        match text {
            "box" => Ok(FilterKind::Box),
            "tent" => Ok(FilterKind::Tent),
            "gaussian" => Ok(FilterKind::Gaussian),
            "mitchell" => Ok(FilterKind::Mitchell),
            _ => Err(format!(
                "unknown filter '{text}': expected box, tent, gaussian or mitchell"
            )),
        }
    }
}

impl FilterKind {
    /// The radius a filter gets when the scene names none.
    pub fn default_radius(self) -> f32 {
        match self {
            FilterKind::Box => 0.5,
            FilterKind::Tent => 1.0,
            FilterKind::Gaussian => 1.5,
            FilterKind::Mitchell => 2.0,
        }
    }
}

impl Default for Filter {
    fn default() -> Self {
        Filter {
            kind: FilterKind::Box,
            radius: 0.5,
        }
    }
}

impl Filter {
    /// How many pixels beyond its own a pixel's filter reaches in each direction.
    pub fn margin(&self) -> u32 {
        (self.radius - 0.5).max(0.0).ceil() as u32
    }

    /// The one-dimensional weight at offset `x` pixels from the centre; 0 outside the radius. The
    /// scale is irrelevant to rendering (pixels divide by the sum of their weights); box, tent and
    /// Mitchell integrate to 1.
    #[inline]
    pub fn weight(&self, x: f32) -> f32 {
        let r = self.radius;
        let a = x.abs();
        if a > r {
            return 0.0;
        }
        match self.kind {
            FilterKind::Box => 0.5 / r,
            FilterKind::Tent => (1.0 - a / r) / r,
            FilterKind::Gaussian => {
                let sigma = r / 3.0;
                let g = |v: f32| (-v * v / (2.0 * sigma * sigma)).exp();
                g(a) - g(r)
            }
            FilterKind::Mitchell => {
                // The cubic lives on [-2, 2]; stretching it by r / 2 scales the weight by 2 / r.
                let t = 2.0 * a / r;
                let (b, c) = (1.0 / 3.0, 1.0 / 3.0);
                let value = if t < 1.0 {
                    (12.0 - 9.0 * b - 6.0 * c) * t * t * t
                        + (-18.0 + 12.0 * b + 6.0 * c) * t * t
                        + (6.0 - 2.0 * b)
                } else {
                    (-b - 6.0 * c) * t * t * t
                        + (6.0 * b + 30.0 * c) * t * t
                        + (-12.0 * b - 48.0 * c) * t
                        + (8.0 * b + 24.0 * c)
                };
                value / 6.0 * 2.0 / r
            }
        }
    }
}

/// A filter with its weight's constants worked out once (the Gaussian's 2σ² and its value at
/// the radius, two `expf` of each call to [`Filter::weight`] otherwise): the same bits as
/// [`Filter::weight`], which the pixel samplers call for every sample and neighbour.
#[derive(Clone, Copy, Debug)]
pub struct PreparedFilter {
    filter: Filter,
    /// 2σ², evaluated as `Filter::weight` does: (2 σ) σ.
    denominator: f32,
    /// The Gaussian at the radius, which the weight subtracts.
    tail: f32,
}

impl PreparedFilter {
    pub fn new(filter: Filter) -> PreparedFilter {
        let sigma = filter.radius / 3.0;
        let denominator = 2.0 * sigma * sigma;
        let r = filter.radius;
        PreparedFilter {
            filter,
            denominator,
            tail: (-r * r / denominator).exp(),
        }
    }

    /// [`Filter::weight`].
    #[inline]
    pub fn weight(&self, x: f32) -> f32 {
        match self.filter.kind {
            FilterKind::Gaussian => {
                let a = x.abs();
                if a > self.filter.radius {
                    return 0.0;
                }
                (-a * a / self.denominator).exp() - self.tail
            }
            _ => self.filter.weight(x),
        }
    }
}

/// POV-Ray style adaptive supersampling settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// Colour difference (sum over channels) above which a square is subdivided.
    pub threshold: f32,
    /// Subdivision levels: a pixel gets at most (2^depth + 1)^2 points.
    pub depth: u32,
}

/// How pixels are sampled; lives in the scene (the command line may override it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sampling {
    pub filter: Filter,
    /// When set, replaces stratified sampling (spp is then unused).
    pub adaptive: Option<Adaptive>,
}

/// The stratification grid for `spp` samples: (columns, rows), as square as possible, with
/// columns <= rows.
pub fn strata(spp: u32) -> (u32, u32) {
    let mut columns = (spp as f64).sqrt() as u32;
    while columns > 1 && !spp.is_multiple_of(columns) {
        columns -= 1;
    }
    let columns = columns.max(1);
    (columns, spp / columns)
}

/// The position in the unit square of sample `index` of a `columns x rows` grid, with `jitter`
/// (uniform in the unit square) placing it inside its cell.
#[inline]
pub fn stratified(index: u32, (columns, rows): (u32, u32), jitter: Vec2) -> Vec2 {
    Vec2::new(
        ((index % columns) as f32 + jitter.x) / columns as f32,
        ((index / columns) as f32 + jitter.y) / rows as f32,
    )
}

/// A pseudo-random permutation of 0..n chosen by `key`, evaluated at `index` without tables: an
/// invertible hash on the smallest power-of-two range holding n, walked until it lands below n.
#[inline]
pub fn permute(index: u32, n: u32, key: u32) -> u32 {
    if n <= 1 {
        return 0;
    }
    let mask = u32::MAX >> (n - 1).leading_zeros();
    let mut i = index;
    loop {
        // Each step is a bijection on [0, mask]: xor, odd multiply mod 2^k, xorshift.
        i ^= key & mask;
        i = i.wrapping_mul(0x2C1B_3C6D | 1) & mask;
        i ^= (i & mask) >> 3;
        i = i.wrapping_mul(0x297A_2D39 | 1) & mask;
        i ^= (key >> 16) & mask;
        i ^= (i & mask) >> 5;
        if i < n {
            return i;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prepared_filter_gives_the_weights_bits() {
        for kind in [
            FilterKind::Box,
            FilterKind::Tent,
            FilterKind::Gaussian,
            FilterKind::Mitchell,
        ] {
            for radius in [0.5f32, 1.0, 1.5, 2.0, 2.7] {
                let filter = Filter { kind, radius };
                let prepared = PreparedFilter::new(filter);
                for i in -700..=700 {
                    let x = i as f32 * 0.00437;
                    assert_eq!(
                        prepared.weight(x).to_bits(),
                        filter.weight(x).to_bits(),
                        "{kind:?} radius {radius} at {x}"
                    );
                }
            }
        }
    }

    /// Simpson's rule over [-r, r].
    fn integral(filter: &Filter) -> f64 {
        let n = 2000;
        let r = filter.radius as f64;
        let h = 2.0 * r / n as f64;
        let f = |i: usize| filter.weight((-r + i as f64 * h) as f32) as f64;
        let mut sum = f(0) + f(n);
        for i in 1..n {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i);
        }
        sum * h / 3.0
    }

    #[test]
    fn box_tent_and_mitchell_integrate_to_one_at_any_radius() {
        for kind in [FilterKind::Box, FilterKind::Tent, FilterKind::Mitchell] {
            for radius in [0.5, 1.0, 1.7, 2.0, 3.0] {
                let filter = Filter { kind, radius };
                let total = integral(&filter);
                // The box's jump at the edge costs Simpson a little accuracy.
                assert!((total - 1.0).abs() < 2e-3, "{kind:?} r {radius}: {total}");
            }
        }
    }

    #[test]
    fn filter_weights_at_known_offsets() {
        let tent = Filter {
            kind: FilterKind::Tent,
            radius: 2.0,
        };
        assert!((tent.weight(1.0) - 0.25).abs() < 1e-7 && tent.weight(2.5) == 0.0);
        // Mitchell-Netravali (1/3, 1/3): 16/18 at 0, 1/18 at 1, 0 at 2 (in its own units).
        let mitchell = Filter {
            kind: FilterKind::Mitchell,
            radius: 2.0,
        };
        assert!((mitchell.weight(0.0) - 16.0 / 18.0).abs() < 1e-6);
        assert!((mitchell.weight(1.0) - 1.0 / 18.0).abs() < 1e-6);
        assert!(mitchell.weight(2.0).abs() < 1e-6);
        // Its negative lobe: at 1.5, (-7/3 * 3.375 + 12 * 2.25 - 20 * 1.5 + 32/3) / 6 < 0.
        let expected = (-7.0 / 3.0 * 3.375 + 12.0 * 2.25 - 20.0 * 1.5 + 32.0 / 3.0) / 6.0;
        assert!((mitchell.weight(1.5) - expected).abs() < 1e-6 && expected < 0.0);
        // Gaussian with sigma = r / 3, minus its value at r.
        let gaussian = Filter {
            kind: FilterKind::Gaussian,
            radius: 1.5,
        };
        let expected = (-0.5f32 * 2.0f32.powi(2)).exp() - (-4.5f32).exp();
        assert!((gaussian.weight(1.0) - expected).abs() < 1e-6);
        assert!(gaussian.weight(1.5).abs() < 1e-7);
        assert_eq!(Filter::default().weight(0.49), 1.0);
    }

    #[test]
    fn margins_cover_the_radius() {
        let margin = |radius| {
            Filter {
                kind: FilterKind::Box,
                radius,
            }
            .margin()
        };
        assert_eq!(margin(0.5), 0);
        assert_eq!(margin(0.6), 1);
        assert_eq!(margin(1.5), 1);
        assert_eq!(margin(2.0), 2);
    }

    #[test]
    fn strata_multiply_to_spp_and_each_holds_one_sample() {
        assert_eq!(strata(1), (1, 1));
        assert_eq!(strata(16), (4, 4));
        assert_eq!(strata(8), (2, 4));
        assert_eq!(strata(7), (1, 7));
        for spp in [1, 2, 4, 6, 9, 12, 16, 25, 31] {
            let grid = strata(spp);
            assert_eq!(grid.0 * grid.1, spp);
            let mut seen = vec![0; spp as usize];
            let mut rng = crate::rng::Rng::for_sample(3, 0, 0);
            for s in 0..spp {
                let p = stratified(s, grid, Vec2::new(rng.next_f32(), rng.next_f32()));
                let cell = (p.x * grid.0 as f32) as u32 + grid.0 * (p.y * grid.1 as f32) as u32;
                seen[cell as usize] += 1;
            }
            assert!(seen.iter().all(|&c| c == 1), "spp {spp}: {seen:?}");
        }
    }

    #[test]
    fn permutations_are_bijections() {
        for n in [1, 2, 3, 7, 16, 17, 100, 256] {
            for key in [0, 1, 0xDEAD_BEEF, 12345] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let p = permute(i, n, key);
                    assert!(!seen[p as usize], "n {n} key {key}: {p} twice");
                    seen[p as usize] = true;
                }
            }
        }
        // Different keys give different orders.
        let a: Vec<u32> = (0..16).map(|i| permute(i, 16, 1)).collect();
        let b: Vec<u32> = (0..16).map(|i| permute(i, 16, 2)).collect();
        assert_ne!(a, b);
    }
}
