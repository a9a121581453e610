//! The GGX (Trowbridge-Reitz) microfacet distribution, anisotropic (α along the frame's x and y):
//! the density D of facet normals, Smith's masking G1 and visible-normal sampling (Heitz 2018,
//! "Sampling the GGX Distribution of Visible Normals", JCGT 7(4)). Shadowing-masking is the
//! separable Smith form G = G1(wo) G1(wi), as in Mitsuba 3 (not the height-correlated one).

use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ggx {
    pub alpha_u: f32,
    pub alpha_v: f32,
}

impl Ggx {
    /// Below α = 1e-4 the lobe is numerically a mirror; Mitsuba clamps there too.
    #[inline]
    pub fn new(alpha_u: f32, alpha_v: f32) -> Ggx {
        Ggx {
            alpha_u: alpha_u.max(1e-4),
            alpha_v: alpha_v.max(1e-4),
        }
    }

    /// D(m): facet normals' density per unit projected area and solid angle (∫ D cos = 1).
    #[inline]
    pub fn d(&self, m: Vec3) -> f32 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let (x, y) = (m.x / self.alpha_u, m.y / self.alpha_v);
        let t = x * x + y * y + m.z * m.z;
        let result = 1.0 / (PI * self.alpha_u * self.alpha_v * t * t);
        // Far tails underflow into noise; Mitsuba cuts them at the same place.
        if result * m.z > 1e-20 {
            result
        } else {
            0.0
        }
    }

    /// Smith's G1(v, m): the fraction of facets of normal m that v sees, 0 for a facet seen
    /// from its back.
    #[inline]
    pub fn g1(&self, v: Vec3, m: Vec3) -> f32 {
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let xy = (self.alpha_u * v.x).powi(2) + (self.alpha_v * v.y).powi(2);
        if xy == 0.0 {
            return 1.0;
        }
        let tan2 = xy / (v.z * v.z);
        2.0 / (1.0 + (1.0 + tan2).sqrt())
    }

    /// Separable shadowing-masking G1(wo) G1(wi).
    #[inline]
    pub fn g(&self, wo: Vec3, wi: Vec3, m: Vec3) -> f32 {
        self.g1(wo, m) * self.g1(wi, m)
    }

    /// A facet normal drawn from the normals `wo` sees (wo.z > 0), density [`Ggx::pdf_visible`].
    #[inline]
    pub fn sample_visible(&self, wo: Vec3, u: Vec2) -> Vec3 {
        // Stretch to the α = 1 configuration, where visible normals are a hemisphere's projection.
        let vh = Vec3::new(self.alpha_u * wo.x, self.alpha_v * wo.y, wo.z).normalize();
        let len2 = vh.x * vh.x + vh.y * vh.y;
        let t1 = if len2 > 0.0 {
            Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
        } else {
            Vec3::X
        };
        let t2 = vh.cross(t1);
        let r = u.x.sqrt();
        let phi = TAU * u.y;
        let p1 = r * phi.cos();
        let s = 0.5 * (1.0 + vh.z);
        let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * phi.sin();
        let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
        Vec3::new(self.alpha_u * nh.x, self.alpha_v * nh.y, nh.z.max(1e-6)).normalize()
    }

    /// D_wo(m) = G1(wo, m) max(0, wo·m) D(m) / cos θo, the density of [`Ggx::sample_visible`].
    #[inline]
    pub fn pdf_visible(&self, wo: Vec3, m: Vec3) -> f32 {
        if wo.z <= 0.0 {
            return 0.0;
        }
        self.g1(wo, m) * wo.dot(m).max(0.0) * self.d(m) / wo.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn sphere_dir(theta: f32, phi: f32) -> Vec3 {
        Vec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        )
    }

    /// ∫ D(m) cos θm dm = 1 and ∫ D(m) (wo·m)+ dm = cos θo / G1-style projected area
    /// (the visible normal density integrates to 1), by midpoint quadrature.
    #[test]
    fn d_is_normalised_and_the_visible_pdf_integrates_to_one() {
        for (au, av) in [(0.1f32, 0.1f32), (0.5, 0.5), (0.2, 0.7), (1.0, 1.0)] {
            let ggx = Ggx::new(au, av);
            let wo = sphere_dir(1.0, 0.4);
            let (nt, np) = (800, 400);
            let (mut proj, mut vis) = (0.0f64, 0.0f64);
            for i in 0..nt {
                // θ = (π/2) t² crowds the samples near the pole, where D peaks for small α.
                let t = (i as f32 + 0.5) / nt as f32;
                let theta = 0.5 * PI * t * t;
                let dtheta = PI * t / nt as f32;
                for j in 0..np {
                    let phi = TAU * (j as f32 + 0.5) / np as f32;
                    let m = sphere_dir(theta, phi);
                    let dw = theta.sin() * dtheta * TAU / np as f32;
                    proj += (ggx.d(m) * m.z * dw) as f64;
                    vis += (ggx.pdf_visible(wo, m) * dw) as f64;
                }
            }
            assert!((proj - 1.0).abs() < 5e-3, "{au} {av}: {proj}");
            assert!((vis - 1.0).abs() < 5e-3, "{au} {av}: {vis}");
        }
    }

    #[test]
    fn sampled_normals_face_the_viewer() {
        let ggx = Ggx::new(0.3, 0.8);
        let mut rng = Rng::new(7, 1);
        for _ in 0..10_000 {
            let wo = sphere_dir(1.5 * rng.next_f32(), TAU * rng.next_f32());
            let m = ggx.sample_visible(wo, Vec2::new(rng.next_f32(), rng.next_f32()));
            assert!((m.length() - 1.0).abs() < 1e-4 && m.z > 0.0);
            assert!(wo.dot(m) >= -1e-4, "{wo} {m}");
        }
    }

    #[test]
    fn g1_is_one_at_normal_incidence_and_falls_at_grazing() {
        let ggx = Ggx::new(0.5, 0.5);
        assert_eq!(ggx.g1(Vec3::Z, Vec3::Z), 1.0);
        let grazing = sphere_dir(1.5, 0.0);
        assert!(ggx.g1(grazing, Vec3::Z) < 0.7);
        // Closed form at α = 1, θ = 60°: 2 / (1 + sqrt(1 + tan²θ)) = 2 / 3.
        let ggx1 = Ggx::new(1.0, 1.0);
        let v = sphere_dir(PI / 3.0, 0.3);
        assert!((ggx1.g1(v, Vec3::Z) - 2.0 / 3.0).abs() < 1e-5);
    }
}
