//! Infinite plane: n . q = d. Unbounded, so it is tested outside the BVH.

use super::{LocalHit, Surface};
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
