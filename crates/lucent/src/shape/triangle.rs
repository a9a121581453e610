//! Triangle, optionally with vertex normals interpolated for smooth shading (NFF `pp`).

use super::{LocalHit, Surface};
use crate::geometry::{Aabb, Ray};
use glam::{Vec2, Vec3};

#[derive(Clone, Debug)]
pub struct Triangle {
    pub v0: Vec3,
    pub edge1: Vec3,
    pub edge2: Vec3,
    /// Vertex normals, boxed: only the kept hit reads them, so they stay out of the hot data.
    pub normals: Option<Box<[Vec3; 3]>>,
}

impl Triangle {
    /// None when the triangle has no area.
    pub fn new(v0: Vec3, v1: Vec3, v2: Vec3) -> Option<Self> {
        let edge1 = v1 - v0;
        let edge2 = v2 - v0;
        let n = edge1.cross(edge2);
        if !(n.length_squared() > 0.0) || !n.is_finite() {
            return None;
        }
        Some(Triangle {
            v0,
            edge1,
            edge2,
            normals: None,
        })
    }

    pub fn with_normals(mut self, normals: [Vec3; 3]) -> Self {
        let geometric = self.edge1.cross(self.edge2);
        // A zero vertex normal falls back to the face normal.
        let fixed = normals.map(|n| n.try_normalize().unwrap_or(geometric.normalize()));
        self.normals = Some(Box::new(fixed));
        self
    }

    pub fn vertices(&self) -> [Vec3; 3] {
        [self.v0, self.v0 + self.edge1, self.v0 + self.edge2]
    }

    /// Möller-Trumbore; u, v are the barycentric weights of vertices 1 and 2.
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let p = ray.direction.cross(self.edge2);
        let determinant = self.edge1.dot(p);
        if determinant == 0.0 {
            return None;
        }
        let inverse = 1.0 / determinant;
        let s = ray.origin - self.v0;
        let u = s.dot(p) * inverse;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(self.edge1);
        let v = ray.direction.dot(q) * inverse;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = self.edge2.dot(q) * inverse;
        (t > ray.t_min && t < ray.t_max).then_some(LocalHit { t, u, v })
    }

    pub fn surface(&self, _ray: &Ray, hit: &LocalHit) -> Surface {
        // Interpolating the vertices keeps the point's error relative to the triangle.
        let point = self.v0 + self.edge1 * hit.u + self.edge2 * hit.v;
        let geometric_normal = self.edge1.cross(self.edge2).normalize();
        let shading_normal = match &self.normals {
            Some(n) => {
                let w = 1.0 - hit.u - hit.v;
                let interpolated =
                    (n[0] * w + n[1] * hit.u + n[2] * hit.v).normalize_or(geometric_normal);
                // Keep the shading normal on the geometric side so shading and offsets agree.
                if interpolated.dot(geometric_normal) < 0.0 {
                    -interpolated
                } else {
                    interpolated
                }
            }
            None => geometric_normal,
        };
        Surface {
            point,
            geometric_normal,
            shading_normal,
            uv: Vec2::new(hit.u, hit.v),
        }
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.vertices())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;

    fn tri() -> Triangle {
        Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap()
    }

    #[test]
    fn hit_miss_parallel_behind_edge() {
        let t = tri();
        let hit = t
            .intersect(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z))
            .unwrap();
        assert!((hit.t - 1.0).abs() < 1e-6);
        assert!((hit.u - 0.25).abs() < 1e-6 && (hit.v - 0.25).abs() < 1e-6);
        assert!(t
            .intersect(&Ray::new(Vec3::new(0.75, 0.75, 1.0), -Vec3::Z))
            .is_none());
        assert!(
            t.intersect(&Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::X))
                .is_none(),
            "parallel"
        );
        assert!(
            t.intersect(&Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::Z))
                .is_none(),
            "behind"
        );
        // From the back side: two-sided.
        assert!(t
            .intersect(&Ray::new(Vec3::new(0.2, 0.2, -1.0), Vec3::Z))
            .is_some());
        assert!(
            Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0).is_none(),
            "degenerate"
        );
    }

    #[test]
    fn smooth_normal_is_interpolated_and_on_the_geometric_side() {
        let t = tri().with_normals([Vec3::Z, Vec3::new(1.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 1.0)]);
        let ray = Ray::new(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z);
        let hit = t.intersect(&ray).unwrap();
        let s = t.surface(&ray, &hit);
        assert!((s.shading_normal - Vec3::Z).length() < 1e-5);
        let ray = Ray::new(Vec3::new(1.0 / 3.0, 1.0 / 3.0, 1.0), -Vec3::Z);
        let s = t.surface(&ray, &t.intersect(&ray).unwrap());
        assert!(s.shading_normal.x > 0.1 && s.shading_normal.y > 0.1);
        assert!((s.shading_normal.length() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn random_hits_lie_on_the_triangle() {
        let mut rng = Rng::new(11, 0);
        let t = Triangle::new(
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 1.0),
            Vec3::new(-1.0, -1.0, 3.0),
        )
        .unwrap();
        let n = t.edge1.cross(t.edge2).normalize();
        let mut hits = 0;
        for _ in 0..2000 {
            let origin = random_in_box(&mut rng, Vec3::splat(-5.0), Vec3::splat(5.0));
            let target = random_in_box(
                &mut rng,
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(1.0, 2.0, 3.0),
            );
            let ray = Ray::new(origin, (target - origin).normalize());
            if let Some(hit) = t.intersect(&ray) {
                hits += 1;
                let s = t.surface(&ray, &hit);
                assert!((s.point - ray.at(hit.t)).length() < 1e-4);
                assert!((s.point - t.v0).dot(n).abs() < 1e-4);
                assert!(hit.u >= 0.0 && hit.v >= 0.0 && hit.u + hit.v <= 1.0);
            }
        }
        assert!(hits > 200, "{hits}");
    }
}
