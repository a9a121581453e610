//! Sphere: |q - c|^2 = r^2. NFF: `s x y z r`; a negative radius makes only the inside visible.
//! As a CSG solid it is the ball |q - c| < r (inside-only or not).

use super::{Boundary, LocalHit, Spans, Surface};
use crate::geometry::{Aabb, Ray};
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

#[derive(Clone, Debug)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f32,
    /// Only the inside is visible (NFF negative radius): hits from outside pass through.
    pub inside_only: bool,
}

impl Sphere {
    pub fn new(center: Vec3, radius: f32) -> Self {
        Sphere {
            center,
            radius: radius.abs(),
            inside_only: radius < 0.0,
        }
    }

    /// Half-chord length squared along the ray, or None when the ray's line misses. The distance
    /// from the centre to the line is computed directly (not as b^2 - c), which keeps precision for
    /// small spheres far away.
    #[inline(always)]
    fn chord(&self, ray: &Ray) -> Option<(f32, f32)> {
        let to_center = self.center - ray.origin;
        let along = to_center.dot(ray.direction);
        let perpendicular = to_center - ray.direction * along;
        let r2 = self.radius * self.radius;
        let h2 = r2 - perpendicular.length_squared();
        if h2 < 0.0 {
            return None;
        }
        Some((along, h2.sqrt()))
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let (along, half) = self.chord(ray)?;
        let near = along - half;
        let far = along + half;
        if !self.inside_only && near > ray.t_min && near < ray.t_max {
            return Some(LocalHit::at(near));
        }
        if far > ray.t_min && far < ray.t_max {
            return Some(LocalHit::at(far));
        }
        None
    }

    #[inline(always)]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let mut normal = (ray.at(hit.t) - self.center).normalize_or(Vec3::Z);
        // Project onto the sphere: the error is then relative to the sphere, not to the ray origin.
        let point = self.center + normal * self.radius;
        let outward = normal;
        if self.inside_only {
            normal = -normal;
        }
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv: Self::uv(outward),
        }
    }

    /// Longitude and colatitude in [0, 1] of the outward unit normal.
    #[inline(always)]
    fn uv(normal: Vec3) -> Vec2 {
        Vec2::new(
            0.5 + normal.y.atan2(normal.x) / (2.0 * PI),
            normal.z.clamp(-1.0, 1.0).acos() / PI,
        )
    }

    /// The solid ball's span along the ray's line (CSG): between the two roots. An inside-only
    /// sphere is the same ball.
    #[inline]
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) {
        out.begin(ray);
        if let Some((enter, exit)) = self.span(ray, leaf) {
            out.push(enter, exit);
        }
    }

    /// The one span of [`Sphere::spans`], if the line meets the ball.
    #[inline(always)]
    pub(super) fn span(&self, ray: &Ray, leaf: u32) -> Option<(Boundary, Boundary)> {
        let (along, half) = self.chord(ray)?;
        Some((
            Boundary::at(along - half, leaf),
            Boundary::at(along + half, leaf),
        ))
    }

    /// Strictly inside the ball.
    pub fn contains(&self, point: Vec3) -> bool {
        (point - self.center).length_squared() < self.radius * self.radius
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(
            self.center - Vec3::splat(self.radius),
            self.center + Vec3::splat(self.radius),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;

    fn unit() -> Sphere {
        Sphere::new(Vec3::ZERO, 1.0)
    }

    #[test]
    fn hit_miss_tangent_inside_behind() {
        let s = unit();
        let hit = s
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z))
            .unwrap();
        assert!((hit.t - 4.0).abs() < 1e-6);
        assert!(s
            .intersect(&Ray::new(Vec3::new(0.0, 2.0, -5.0), Vec3::Z))
            .is_none());
        // Tangent: the line touches at one point.
        let tangent = s
            .intersect(&Ray::new(Vec3::new(0.0, 1.0, -5.0), Vec3::Z))
            .unwrap();
        assert!((tangent.t - 5.0).abs() < 1e-5);
        // Starting inside: the far root.
        let inside = s.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).unwrap();
        assert!((inside.t - 1.0).abs() < 1e-6);
        // Sphere behind the origin.
        assert!(s
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::Z))
            .is_none());
        // t_max cuts it off.
        assert!(s
            .intersect(&Ray::with_range(
                Vec3::new(0.0, 0.0, -5.0),
                Vec3::Z,
                0.0,
                3.9
            ))
            .is_none());
    }

    #[test]
    fn inside_only_sphere_is_seen_through_from_outside() {
        let s = Sphere::new(Vec3::ZERO, -1.0);
        let ray = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        let hit = s.intersect(&ray).unwrap();
        assert!((hit.t - 6.0).abs() < 1e-5, "far wall, {}", hit.t);
        let surface = s.surface(&ray, &hit);
        assert!(
            surface.geometric_normal.dot(ray.direction) < 0.0,
            "normal faces inward, toward the viewer"
        );
    }

    #[test]
    fn small_sphere_far_away_keeps_precision() {
        let s = Sphere::new(Vec3::new(0.0, 0.0, 1e5), 1e-2);
        let hit = s.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).unwrap();
        assert!((hit.t - (1e5 - 1e-2)).abs() < 0.02);
        assert!(s
            .intersect(&Ray::new(Vec3::new(0.011, 0.0, 0.0), Vec3::Z))
            .is_none());
    }

    #[test]
    fn random_rays_hit_on_surface_with_outward_unit_normals() {
        let mut rng = Rng::new(7, 0);
        let s = Sphere::new(Vec3::new(1.0, -2.0, 0.5), 1.5);
        let mut hits = 0;
        for _ in 0..2000 {
            let origin = random_in_box(&mut rng, Vec3::splat(-6.0), Vec3::splat(6.0));
            let target = random_in_box(
                &mut rng,
                s.center - Vec3::splat(1.5),
                s.center + Vec3::splat(1.5),
            );
            let ray = Ray::new(origin, (target - origin).normalize());
            if let Some(hit) = s.intersect(&ray) {
                hits += 1;
                let surface = s.surface(&ray, &hit);
                let p = ray.at(hit.t);
                assert!(((p - s.center).length() - s.radius).abs() < 1e-4);
                assert!((surface.geometric_normal.length() - 1.0).abs() < 1e-5);
                assert!(surface.geometric_normal.dot(p - s.center) > 0.0);
                // Leaving a convex shape from its surface, outward, never hits it again.
                let out = random_unit(&mut rng);
                let out = if out.dot(surface.geometric_normal) < 0.0 {
                    -out
                } else {
                    out
                };
                let leave = Ray::with_range(surface.point, out, 1e-4, f32::INFINITY);
                assert!(s.intersect(&leave).is_none());
            }
        }
        assert!(hits > 500, "{hits}");
    }
}
