//! Infinite plane: n . q = d. Unbounded, so it is tested outside the BVH. As a solid (in CSG) it
//! is the half-space n . q < d, the side the normal points away from.

use super::{Boundary, LocalHit, Spans, Surface};
use crate::geometry::{orthonormal_basis, Ray};
use glam::{Vec2, Vec3};

#[derive(Clone, Debug)]
pub struct Plane {
    pub normal: Vec3,
    pub distance: f32,
}

impl Plane {
    /// A plane through `point` with (not necessarily unit) `normal`; None for a zero normal.
    pub fn new(point: Vec3, normal: Vec3) -> Option<Self> {
        let normal = normal.try_normalize()?;
        Some(Plane {
            normal,
            distance: normal.dot(point),
        })
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let denominator = self.normal.dot(ray.direction);
        if denominator == 0.0 {
            return None; // parallel: no single hit (a ray in the plane sees it edge-on)
        }
        let t = (self.distance - self.normal.dot(ray.origin)) / denominator;
        (t > ray.t_min && t < ray.t_max).then_some(LocalHit::at(t))
    }

    /// The half-space n . q < d (the side the normal points away from) as a solid for CSG: a
    /// half-line of the ray's line, all of it or none of it for a parallel ray.
    #[inline]
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) {
        out.begin(ray);
        if let Some((enter, exit)) = self.span(ray, leaf) {
            out.push(enter, exit);
        }
    }

    /// The one span of [`Plane::spans`], if the line meets the half-space.
    #[inline(always)]
    pub(super) fn span(&self, ray: &Ray, leaf: u32) -> Option<(Boundary, Boundary)> {
        let denominator = self.normal.dot(ray.direction);
        let height = self.normal.dot(ray.origin) - self.distance;
        let (enter, exit) = if denominator == 0.0 {
            if !(height < 0.0) {
                return None;
            }
            (f32::NEG_INFINITY, f32::INFINITY)
        } else {
            let t = -height / denominator;
            if denominator > 0.0 {
                (f32::NEG_INFINITY, t)
            } else {
                (t, f32::INFINITY)
            }
        };
        Some((Boundary::at(enter, leaf), Boundary::at(exit, leaf)))
    }

    /// Strictly inside the half-space n . q < d.
    pub fn contains(&self, point: Vec3) -> bool {
        self.normal.dot(point) < self.distance
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let point = ray.at(hit.t);
        let (a, b) = orthonormal_basis(self.normal);
        Surface {
            point,
            geometric_normal: self.normal,
            shading_normal: self.normal,
            uv: Vec2::new(point.dot(a), point.dot(b)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hit_parallel_behind() {
        let p = Plane::new(Vec3::ZERO, Vec3::Z).unwrap();
        let hit = p
            .intersect(&Ray::new(Vec3::new(1.0, 2.0, 3.0), -Vec3::Z))
            .unwrap();
        assert!((hit.t - 3.0).abs() < 1e-6);
        // From below, the plane is two-sided for hits.
        assert!(p
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, -1.0), Vec3::Z))
            .is_some());
        assert!(
            p.intersect(&Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::X))
                .is_none(),
            "parallel"
        );
        assert!(
            p.intersect(&Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::Z))
                .is_none(),
            "behind"
        );
        assert!(Plane::new(Vec3::ZERO, Vec3::ZERO).is_none());
    }

    #[test]
    fn tilted_plane_hit_lies_on_it() {
        let p = Plane::new(Vec3::new(1.0, 1.0, 1.0), Vec3::new(1.0, 2.0, 3.0)).unwrap();
        let ray = Ray::new(
            Vec3::new(-3.0, 0.5, 7.0),
            Vec3::new(0.3, -0.2, -1.0).normalize(),
        );
        let hit = p.intersect(&ray).unwrap();
        let s = p.surface(&ray, &hit);
        assert!((p.normal.dot(s.point) - p.distance).abs() < 1e-4);
        assert!((s.geometric_normal.length() - 1.0).abs() < 1e-6);
    }
}
