//! Piecewise-constant distributions for importance sampling: a 1-D one over [0, 1) (choosing a
//! light by power, a row of an image) and a 2-D one over the unit square (an environment
//! image's texels by brightness), each with the density of what it samples.

use glam::Vec2;

/// A piecewise-constant density over [0, 1) in `n` equal cells proportional to the weights.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution1D {
    /// Weights as given (non-negative).
    weights: Vec<f32>,
    /// cdf[i] = sum of weights[..i] / total; cdf[n] = 1.
    cdf: Vec<f32>,
    total: f32,
}

impl Distribution1D {
    /// None for no weights; all-zero (or invalid) weights sample uniformly.
    pub fn new(weights: &[f32]) -> Option<Distribution1D> {
        if weights.is_empty() {
            return None;
        }
        let clean: Vec<f32> = weights
            .iter()
            .map(|&w| if w.is_finite() && w > 0.0 { w } else { 0.0 })
            .collect();
        let sum: f64 = clean.iter().map(|&w| w as f64).sum();
        let weights = if sum > 0.0 {
            clean
        } else {
            vec![1.0; weights.len()]
        };
        let total: f64 = weights.iter().map(|&w| w as f64).sum();
        let mut cdf = Vec::with_capacity(weights.len() + 1);
        let mut running = 0.0f64;
        cdf.push(0.0);
        for &w in &weights {
            running += w as f64;
            cdf.push((running / total) as f32);
        }
        let last = cdf.len() - 1;
        cdf[last] = 1.0;
        Some(Distribution1D {
            weights,
            cdf,
            total: total as f32,
        })
    }

    pub fn len(&self) -> usize {
        self.weights.len()
    }

    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// The probability of cell `index`.
    #[inline]
    pub fn probability(&self, index: usize) -> f32 {
        self.weights.get(index).map_or(0.0, |&w| w / self.total)
    }

    /// The sum of the weights.
    pub fn total(&self) -> f32 {
        self.total
    }

    /// A cell chosen with its probability, and `u` remapped to [0, 1) within it.
    #[inline]
    pub fn sample_discrete(&self, u: f32) -> (usize, f32) {
        // The last cell whose cdf start is <= u (partition_point: first with cdf > u).
        let index = self.cdf[1..]
            .partition_point(|&c| c <= u)
            .min(self.weights.len() - 1);
        let (low, high) = (self.cdf[index], self.cdf[index + 1]);
        let remapped = if high > low {
            ((u - low) / (high - low)).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
        } else {
            0.5
        };
        (index, remapped)
    }

    /// A point of [0, 1) with the piecewise-constant density, and that density.
    #[inline]
    pub fn sample_continuous(&self, u: f32) -> (f32, f32, usize) {
        let (index, within) = self.sample_discrete(u);
        let n = self.weights.len() as f32;
        let x = ((index as f32 + within) / n).min(1.0 - f32::EPSILON / 2.0);
        (x, self.density(index), index)
    }

    /// The density of cell `index` over [0, 1).
    #[inline]
    pub fn density(&self, index: usize) -> f32 {
        self.probability(index) * self.weights.len() as f32
    }
}

/// A piecewise-constant density over the unit square on a `width x height` grid (row 0 at
/// v = 0): a row by its total, then a column within it.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution2D {
    rows: Vec<Distribution1D>,
    marginal: Distribution1D,
}

impl Distribution2D {
    /// `weights` row by row, `width` per row; None when empty or not a whole number of rows.
    pub fn new(weights: &[f32], width: usize) -> Option<Distribution2D> {
        if width == 0 || weights.is_empty() || !weights.len().is_multiple_of(width) {
            return None;
        }
        let rows: Vec<Distribution1D> = weights
            .chunks(width)
            .map(Distribution1D::new)
            .collect::<Option<_>>()?;
        let totals: Vec<f32> = weights
            .chunks(width)
            .map(|row| {
                row.iter()
                    .map(|&w| if w > 0.0 && w.is_finite() { w } else { 0.0 })
                    .sum()
            })
            .collect();
        let marginal = Distribution1D::new(&totals)?;
        Some(Distribution2D { rows, marginal })
    }

    /// A point of the unit square and its density.
    #[inline]
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (v, density_v, row) = self.marginal.sample_continuous(u.y);
        let (x, density_u, _) = self.rows[row].sample_continuous(u.x);
        (Vec2::new(x, v), density_u * density_v)
    }

    /// The density at a point of the unit square.
    #[inline]
    pub fn density(&self, p: Vec2) -> f32 {
        let height = self.rows.len();
        let width = self.rows[0].len();
        let row = ((p.y * height as f32) as usize).min(height - 1);
        let column = ((p.x * width as f32) as usize).min(width - 1);
        self.marginal.density(row) * self.rows[row].density(column)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn one_dimension_probabilities_and_inverse() {
        let d = Distribution1D::new(&[1.0, 0.0, 3.0]).unwrap();
        assert_eq!(d.probability(0), 0.25);
        assert_eq!(d.probability(1), 0.0);
        assert_eq!(d.probability(2), 0.75);
        assert_eq!(d.sample_discrete(0.1), (0, 0.4));
        assert_eq!(
            d.sample_discrete(0.25).0,
            2,
            "an empty cell is never chosen"
        );
        let (index, within) = d.sample_discrete(0.625);
        assert_eq!(index, 2);
        assert!((within - 0.5).abs() < 1e-6);
        // Density integrates to 1: 0.25 * 3 / 3 ... per cell (1/3 wide) density = p * 3.
        assert!((d.density(2) - 2.25).abs() < 1e-6);
        // All zero: uniform.
        let u = Distribution1D::new(&[0.0, 0.0]).unwrap();
        assert_eq!(u.probability(1), 0.5);
        assert!(Distribution1D::new(&[]).is_none());
    }

    /// Sampled cells follow the weights (a chi-square over 6 cells, 5 degrees of freedom, below
    /// its 0.001 critical value 20.5), and the returned density is the density at the point.
    #[test]
    fn two_dimensions_sample_their_density() {
        let weights = [1.0, 2.0, 0.0, 4.0, 1.0, 8.0];
        let d = Distribution2D::new(&weights, 3).unwrap();
        let total: f32 = weights.iter().sum();
        let mut rng = Rng::new(1, 2);
        let n = 60_000;
        let mut counts = [0u32; 6];
        for _ in 0..n {
            let (p, density) = d.sample(Vec2::new(rng.next_f32(), rng.next_f32()));
            let cell = (p.y * 2.0) as usize * 3 + (p.x * 3.0) as usize;
            counts[cell] += 1;
            assert!((density - d.density(p)).abs() < 1e-4 * density);
            // Density = weight / total * cells (each cell has area 1/6).
            assert!((density - weights[cell] / total * 6.0).abs() < 1e-4);
        }
        assert_eq!(counts[2], 0);
        let chi2: f64 = counts
            .iter()
            .zip(&weights)
            .filter(|(_, &w)| w > 0.0)
            .map(|(&c, &w)| {
                let expected = n as f64 * w as f64 / total as f64;
                (c as f64 - expected).powi(2) / expected
            })
            .sum();
        assert!(chi2 < 20.5, "chi-square {chi2}");
    }
}
