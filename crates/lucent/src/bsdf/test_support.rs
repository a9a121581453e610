//! Test support shared by the BSDFs' tests: directions, Monte Carlo albedo, reciprocity and the
//! check that a sample's weight is eval / pdf.

use super::Bsdf;
use crate::rng::Rng;
use glam::{Vec2, Vec3};

pub fn sphere_dir(theta: f32, phi: f32) -> Vec3 {
    Vec3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

/// E[weight] over `n` samples: the directional albedo ∫ f |cos θi| dwi.
pub fn albedo(bsdf: &Bsdf, wo: Vec3, n: usize, seed: u64) -> Vec3 {
    let mut rng = Rng::new(seed, 5);
    let mut sum = Vec3::ZERO;
    for _ in 0..n {
        let u_lobe = rng.next_f32();
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        if let Some(s) = bsdf.sample(wo, u_lobe, u) {
            sum += s.weight;
        }
    }
    sum / n as f32
}

/// f(wo, wi) / |cos θi| == f(wi, wo) / |cos θo| over random pairs of the upper hemisphere.
pub fn check_reciprocity(bsdf: &Bsdf) {
    let mut rng = Rng::new(3, 9);
    for _ in 0..2000 {
        let wo = sphere_dir(1.5 * rng.next_f32(), std::f32::consts::TAU * rng.next_f32());
        let wi = sphere_dir(1.5 * rng.next_f32(), std::f32::consts::TAU * rng.next_f32());
        let a = bsdf.eval(wo, wi) / wi.z;
        let b = bsdf.eval(wi, wo) / wo.z;
        let scale = a.max(b).max_element().max(1e-3);
        assert!(
            (a - b).abs().max_element() <= 2e-3 * scale,
            "{bsdf:?}: f({wo}, {wi}) = {a} but f({wi}, {wo}) = {b}"
        );
    }
}

/// For non-delta samples: the sample's pdf is `pdf(wo, wi)` and its weight `eval / pdf`.
pub fn check_weights(bsdf: &Bsdf, wo: Vec3) {
    let mut rng = Rng::new(4, 2);
    let mut seen = 0;
    for _ in 0..2000 {
        let u_lobe = rng.next_f32();
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let Some(s) = bsdf.sample(wo, u_lobe, u) else {
            continue;
        };
        assert!(
            s.weight.is_finite() && s.weight.min_element() >= 0.0,
            "{s:?}"
        );
        if s.delta {
            continue;
        }
        let pdf = bsdf.pdf(wo, s.wi);
        assert!(
            (pdf - s.pdf).abs() <= 2e-3 * pdf.max(s.pdf),
            "{bsdf:?} wo {wo}: sample pdf {} but pdf() {pdf}",
            s.pdf
        );
        let expected = bsdf.eval(wo, s.wi) / pdf;
        let scale = expected.max_element().max(1e-2);
        assert!(
            (expected - s.weight).abs().max_element() <= 2e-3 * scale,
            "{bsdf:?} wo {wo} wi {}: weight {} but eval / pdf {expected}",
            s.wi,
            s.weight
        );
        seen += 1;
    }
    assert!(seen > 0, "no non-delta sample from {bsdf:?}");
}
