//! Test support: Pearson's chi-square goodness-of-fit test of a BSDF's `sample` against its
//! `pdf` over the whole sphere of directions (the pbrt-v4 / Mitsuba 3 style): a θ × φ grid,
//! expected counts from integrating the pdf numerically over each cell, cells expecting fewer
//! than 5 pooled, plus one cell for samples that are delta or fail. The p-value uses the
//! Wilson–Hilferty cube-root normal approximation of the chi-square distribution (accurate to
//! about 1e-3 in p for the hundreds of degrees of freedom here) and the complementary error
//! function of Abramowitz and Stegun 7.1.26 (absolute error below 1.5e-7).

use super::Bsdf;
use crate::rng::Rng;
use glam::{Vec2, Vec3};
use std::f64::consts::PI;

const THETA_BINS: usize = 24;
const PHI_BINS: usize = 48;
/// Sub-cells per grid cell side for the numerical integral of the pdf.
const SUB: usize = 16;
/// An upper bound on the number of chi-square runs in the whole suite, for Šidák's correction.
pub const RUNS: i32 = 60;
/// Overall significance level.
pub const ALPHA: f64 = 0.01;

/// The p-value of `sample` drawing from `pdf` for the given `wo`, with `n` samples.
pub fn p_value(bsdf: &Bsdf, wo: Vec3, n: usize, seed: u64) -> f64 {
    let cells = THETA_BINS * PHI_BINS;
    let mut observed = vec![0.0f64; cells + 1];
    let mut rng = Rng::new(seed, 11);
    for _ in 0..n {
        let u_lobe = rng.next_f32();
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        match bsdf.sample(wo, u_lobe, u) {
            Some(s) if !s.delta => observed[cell_of(s.wi)] += 1.0,
            // Delta lobes and failures: the rest of the probability.
            _ => observed[cells] += 1.0,
        }
    }
    let mut expected = vec![0.0f64; cells + 1];
    let (dt, dp) = (PI / THETA_BINS as f64, 2.0 * PI / PHI_BINS as f64);
    let mut total = 0.0;
    for i in 0..THETA_BINS {
        for j in 0..PHI_BINS {
            let mut sum = 0.0;
            for a in 0..SUB {
                let theta = dt * (i as f64 + (a as f64 + 0.5) / SUB as f64);
                for b in 0..SUB {
                    let phi = dp * (j as f64 + (b as f64 + 0.5) / SUB as f64);
                    let w = Vec3::new(
                        (theta.sin() * phi.cos()) as f32,
                        (theta.sin() * phi.sin()) as f32,
                        theta.cos() as f32,
                    );
                    sum += bsdf.pdf(wo, w) as f64 * theta.sin();
                }
            }
            let p = sum * dt * dp / (SUB * SUB) as f64;
            expected[i * PHI_BINS + j] = p * n as f64;
            total += p;
        }
    }
    expected[cells] = (1.0 - total).max(0.0) * n as f64;
    chi_square_p(&observed, &expected)
}

/// Asserts the fit at the suite's significance level (Šidák-corrected over [`RUNS`]).
pub fn check(bsdf: &Bsdf, wo: Vec3, n: usize, seed: u64, what: &str) {
    let p = p_value(bsdf, wo, n, seed);
    let threshold = 1.0 - (1.0 - ALPHA).powf(1.0 / RUNS as f64);
    assert!(
        p > threshold,
        "{what}: chi-square p = {p:.3e} (threshold {threshold:.2e}), wo {wo}"
    );
}

fn cell_of(w: Vec3) -> usize {
    let theta = (w.z as f64).clamp(-1.0, 1.0).acos();
    let mut phi = (w.y as f64).atan2(w.x as f64);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let i = ((theta / PI * THETA_BINS as f64) as usize).min(THETA_BINS - 1);
    let j = ((phi / (2.0 * PI) * PHI_BINS as f64) as usize).min(PHI_BINS - 1);
    i * PHI_BINS + j
}

/// Pearson's statistic with cells expecting fewer than 5 pooled, and its p-value.
fn chi_square_p(observed: &[f64], expected: &[f64]) -> f64 {
    let (mut chi2, mut dof) = (0.0, 0i64);
    let (mut pool_o, mut pool_e) = (0.0, 0.0);
    for (&o, &e) in observed.iter().zip(expected) {
        if e < 5.0 {
            pool_o += o;
            pool_e += e;
        } else {
            chi2 += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pool_e > 0.0 {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        dof += 1;
    } else if pool_o > 0.0 {
        // Samples where the pdf says none can be.
        return 0.0;
    }
    survival(chi2, (dof - 1).max(1) as f64)
}

/// P(X > x) for X chi-square with k degrees of freedom (Wilson–Hilferty).
pub fn survival(x: f64, k: f64) -> f64 {
    let s = 2.0 / (9.0 * k);
    let z = ((x / k).cbrt() - (1.0 - s)) / s.sqrt();
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// Abramowitz and Stegun 7.1.26, extended to negative arguments by erfc(-x) = 2 - erfc(x).
fn erfc(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.3275911 * x.abs());
    let poly = t
        * (0.254829592
            + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    let e = poly * (-x * x).exp();
    if x >= 0.0 {
        e
    } else {
        2.0 - e
    }
}

#[test]
fn survival_matches_tabulated_quantiles() {
    // Chi-square tables: the 0.05 and 0.01 upper quantiles for 10 and 100 degrees of freedom.
    for (x, k, p) in [
        (18.307, 10.0, 0.05),
        (23.209, 10.0, 0.01),
        (124.342, 100.0, 0.05),
        (135.807, 100.0, 0.01),
    ] {
        let got = survival(x, k);
        assert!((got - p).abs() < 0.1 * p, "{x} {k}: {got} vs {p}");
    }
}
