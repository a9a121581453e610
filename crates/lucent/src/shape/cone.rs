//! Truncated cone (a cylinder when both radii are equal) between two points, open: no end caps.
//! NFF: `c` then `bx by bz br` and `ax ay az ar`; both radii negative makes only the inside visible.
//!
//! In the cone's frame (axis w from the base, height h) a point q at height z = (q - b) . w is on the
//! surface when its distance from the axis equals r(z) = r_base + k z, with k = (r_apex - r_base) / h.

use super::{solve_quadratic, LocalHit, Surface};
use crate::geometry::{orthonormal_basis, Aabb, Ray};
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

#[derive(Clone, Debug)]
pub struct Cone {
    pub base: Vec3,
    pub axis: Vec3,
    pub height: f32,
    pub base_radius: f32,
    pub apex_radius: f32,
    slope: f32,
    pub inside_only: bool,
}

impl Cone {
    /// None for a zero-length axis or two zero radii. Radii are used by magnitude; `inside_only`
    /// comes from the NFF sign convention (both negative).
    pub fn new(base: Vec3, base_radius: f32, apex: Vec3, apex_radius: f32) -> Option<Self> {
        let axis = apex - base;
        let height = axis.length();
        if !(height > 0.0) || !height.is_finite() {
            return None;
        }
        let (rb, ra) = (base_radius.abs(), apex_radius.abs());
        if !(rb > 0.0 || ra > 0.0) {
            return None;
        }
        Some(Cone {
            base,
            axis: axis / height,
            height,
            base_radius: rb,
            apex_radius: ra,
            slope: (ra - rb) / height,
            inside_only: base_radius < 0.0 && apex_radius < 0.0,
        })
    }

    pub fn apex(&self) -> Vec3 {
        self.base + self.axis * self.height
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let w = self.axis;
        // Solve from the point of the ray nearest the cone's middle, not from the ray's origin:
        // for a thin cone seen from afar the quadratic's terms would otherwise cancel in f32.
        let middle = self.base + w * (0.5 * self.height);
        let shift = (middle - ray.origin).dot(ray.direction);
        let oc = ray.origin + ray.direction * shift - self.base;
        let oz = oc.dot(w);
        let dz = ray.direction.dot(w);
        let ox = oc - w * oz;
        let dx = ray.direction - w * dz;
        let r0 = self.base_radius + self.slope * oz;
        let r1 = self.slope * dz;
        let a = dx.dot(dx) - r1 * r1;
        let b = 2.0 * (ox.dot(dx) - r0 * r1);
        let c = ox.dot(ox) - r0 * r0;
        let (t0, t1) = solve_quadratic(a, b, c)?;
        for local in [t0, t1] {
            let t = local + shift;
            if !(t > ray.t_min && t < ray.t_max) {
                continue;
            }
            let z = oz + local * dz;
            let radius = r0 + r1 * local;
            if !(0.0..=self.height).contains(&z) || radius < 0.0 {
                continue;
            }
            if self.inside_only {
                // Seen from inside when the direction leaves along the outward normal.
                let radial = ox + dx * local;
                if ray.direction.dot(radial) - self.slope * dz * radius <= 0.0 {
                    continue;
                }
            }
            return Some(LocalHit {
                t,
                u: 0.0,
                v: z / self.height,
            });
        }
        None
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let point = ray.at(hit.t);
        let local = point - self.base;
        let z = local.dot(self.axis);
        let radial = local - self.axis * z;
        let (a, b) = orthonormal_basis(self.axis);
        let e = radial.try_normalize().unwrap_or(a);
        let mut normal = (e - self.axis * self.slope).normalize();
        if self.inside_only {
            normal = -normal;
        }
        let angle = radial.dot(b).atan2(radial.dot(a));
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv: Vec2::new(0.5 + angle / (2.0 * PI), hit.v),
        }
    }

    pub fn bounds(&self) -> Aabb {
        // Each end is a disc; its extent along axis i is r * sqrt(1 - w_i^2).
        let w = self.axis;
        let spread = (Vec3::ONE - w * w).max(Vec3::ZERO);
        let spread = Vec3::new(spread.x.sqrt(), spread.y.sqrt(), spread.z.sqrt());
        let apex = self.apex();
        let base = Aabb::new(
            self.base - spread * self.base_radius,
            self.base + spread * self.base_radius,
        );
        base.union(Aabb::new(
            apex - spread * self.apex_radius,
            apex + spread * self.apex_radius,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;

    #[test]
    fn cylinder_hit_miss_open_ends_inside() {
        let c = Cone::new(Vec3::ZERO, 1.0, Vec3::new(0.0, 0.0, 2.0), 1.0).unwrap();
        let hit = c
            .intersect(&Ray::new(Vec3::new(-5.0, 0.0, 1.0), Vec3::X))
            .unwrap();
        assert!((hit.t - 4.0).abs() < 1e-5);
        assert!(
            c.intersect(&Ray::new(Vec3::new(-5.0, 0.0, 3.0), Vec3::X))
                .is_none(),
            "above"
        );
        // Down the axis through the open ends: no caps, no hit.
        assert!(c
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z))
            .is_none());
        // Starting inside: hits the wall at distance 1.
        let inside = c
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::Y))
            .unwrap();
        assert!((inside.t - 1.0).abs() < 1e-5);
        // Behind.
        assert!(c
            .intersect(&Ray::new(Vec3::new(5.0, 0.0, 1.0), Vec3::X))
            .is_none());
        // Tangent to the wall.
        let tangent = c
            .intersect(&Ray::new(Vec3::new(-5.0, 1.0, 1.0), Vec3::X))
            .unwrap();
        assert!((tangent.t - 5.0).abs() < 1e-3);
        // Parallel to the axis, outside.
        assert!(c
            .intersect(&Ray::new(Vec3::new(2.0, 0.0, -1.0), Vec3::Z))
            .is_none());
    }

    #[test]
    fn cone_radius_varies_along_axis_and_normal_tilts() {
        // Radius 1 at z=0 down to 0 at z=1: at z = 0.5 the wall is at distance 0.5.
        let c = Cone::new(Vec3::ZERO, 1.0, Vec3::Z, 0.0).unwrap();
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 0.5), Vec3::X);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 4.5).abs() < 1e-5, "{}", hit.t);
        let s = c.surface(&ray, &hit);
        let expected = Vec3::new(-1.0, 0.0, 1.0).normalize();
        assert!(
            (s.geometric_normal - expected).length() < 1e-5,
            "{}",
            s.geometric_normal
        );
        // The other nappe of the double cone (z > 1) is not part of it.
        assert!(c
            .intersect(&Ray::new(Vec3::new(-5.0, 0.0, 1.5), Vec3::X))
            .is_none());
    }

    #[test]
    fn inside_only_cylinder_shows_only_its_far_wall() {
        let c = Cone::new(Vec3::ZERO, -1.0, Vec3::new(0.0, 0.0, 2.0), -1.0).unwrap();
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 1.0), Vec3::X);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 6.0).abs() < 1e-5);
        assert!(c.surface(&ray, &hit).geometric_normal.dot(ray.direction) < 0.0);
    }

    #[test]
    fn thin_cone_far_away_is_hit_on_its_surface() {
        // A twig of radius 5e-3, seen from 5 units away: hits must lie on the surface.
        let c = Cone::new(
            Vec3::new(0.0, 0.0, 1.0),
            0.005,
            Vec3::new(0.0, 0.05, 1.05),
            0.004,
        )
        .unwrap();
        let eye = Vec3::new(4.5, 0.4, 2.0);
        let mut rng = Rng::new(21, 0);
        let mut hits = 0;
        for _ in 0..2000 {
            let target = c.base
                + (c.apex() - c.base) * rng.next_f32()
                + Vec3::new(
                    rng.next_f32() - 0.5,
                    rng.next_f32() - 0.5,
                    rng.next_f32() - 0.5,
                ) * 0.008;
            let ray = Ray::new(eye, (target - eye).normalize());
            if let Some(hit) = c.intersect(&ray) {
                hits += 1;
                let p = ray.at(hit.t);
                let z = (p - c.base).dot(c.axis);
                let radial = (p - c.base - c.axis * z).length();
                let expected = c.base_radius + (c.apex_radius - c.base_radius) * z / c.height;
                assert!(
                    (radial - expected).abs() < 0.02 * c.base_radius,
                    "{radial} vs {expected}"
                );
            }
        }
        assert!(hits > 500, "{hits}");
        // Straight through the axis: always a hit.
        for i in 0..100 {
            let target = c.base + (c.apex() - c.base) * (0.05 + 0.9 * i as f32 / 100.0);
            assert!(
                c.intersect(&Ray::new(eye, (target - eye).normalize()))
                    .is_some(),
                "{i}"
            );
        }
    }

    #[test]
    fn random_rays_hit_on_surface_within_bounds() {
        let mut rng = Rng::new(5, 0);
        let c = Cone::new(
            Vec3::new(0.5, -1.0, 0.0),
            1.2,
            Vec3::new(-0.5, 1.0, 2.0),
            0.4,
        )
        .unwrap();
        let bounds = c.bounds();
        let mut hits = 0;
        for _ in 0..3000 {
            let origin = random_in_box(&mut rng, Vec3::splat(-6.0), Vec3::splat(6.0));
            let target = random_in_box(&mut rng, bounds.min, bounds.max);
            let ray = Ray::new(origin, (target - origin).normalize());
            if let Some(hit) = c.intersect(&ray) {
                hits += 1;
                let s = c.surface(&ray, &hit);
                let p = ray.at(hit.t);
                let z = (p - c.base).dot(c.axis);
                let radial = (p - c.base - c.axis * z).length();
                let expected = c.base_radius + (c.apex_radius - c.base_radius) * z / c.height;
                assert!((radial - expected).abs() < 1e-3, "{radial} vs {expected}");
                assert!(z >= -1e-4 && z <= c.height + 1e-4);
                assert!((s.geometric_normal.length() - 1.0).abs() < 1e-5);
                assert!(
                    bounds.grow(p) == bounds
                        || (bounds.grow(p).extent() - bounds.extent()).length() < 1e-4
                );
                // The normal points away from the axis.
                assert!(s.geometric_normal.dot(p - c.base - c.axis * z) > 0.0);
            }
        }
        assert!(hits > 500, "{hits}");
    }
}
