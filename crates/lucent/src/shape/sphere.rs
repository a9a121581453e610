//! Sphere: |q - c|^2 = r^2. NFF: `s x y z r`; a negative radius makes only the inside visible.
//! As a CSG solid it is the ball |q - c| < r (inside-only or not).

use super::{Boundary, LocalHit, Spans, Surface};
use crate::geometry::{max_abs, Aabb, Ray};
use glam::{Vec2, Vec3, Vec3A, Vec4};

/// The square roots of four lanes, each correctly rounded (as `f32::sqrt`).
#[inline(always)]
fn sqrt4(v: Vec4) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE is part of the x86_64 baseline.
        unsafe { Vec4::from(std::arch::x86_64::_mm_sqrt_ps(v.into())) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Vec4::new(v.x.sqrt(), v.y.sqrt(), v.z.sqrt(), v.w.sqrt())
    }
}

/// Four spheres' tests against one ray, lane k for sphere k ([`Sphere::intersect4`]).
#[derive(Clone, Copy, Debug)]
pub struct SphereHits4 {
    /// The distance of each lane in `hits`: its near crossing if that is in the ray's range,
    /// else its far one. Against a shorter range a hit stands if its distance is still in it.
    pub t: [f32; 4],
    /// Lanes hit within the ray's range.
    pub hits: u32,
    /// Lanes whose answer is [`Sphere::intersect`]'s (inside-only spheres, and hits it would
    /// compute again in f64).
    pub undecided: u32,
}
use std::f32::consts::PI;

/// `repr(C)`: the centre and radius are four consecutive floats, which
/// [`Sphere::intersect4`] loads as one.
#[derive(Clone, Debug)]
#[repr(C)]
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
        // In SIMD lanes, each with the scalar operations in their order (dot products as
        // (x + y) + z): the same values in fewer instructions.
        let direction = Vec3A::from(ray.direction);
        let to_center = Vec3A::from(self.center) - Vec3A::from(ray.origin);
        let along = to_center.dot(direction);
        let perpendicular = to_center - direction * along;
        let r2 = self.radius * self.radius;
        let h2 = r2 - perpendicular.length_squared();
        if h2 < 0.0 {
            return None;
        }
        Some((along, h2.sqrt()))
    }

    #[inline(always)]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let (along, half) = self.chord(ray)?;
        let near = along - half;
        let far = along + half;
        let t = if !self.inside_only && near > ray.t_min && near < ray.t_max {
            near
        } else if far > ray.t_min && far < ray.t_max {
            far
        } else {
            return None;
        };
        if self.is_huge_for(ray.origin, t) {
            return self.intersect_precisely(ray);
        }
        Some(LocalHit::at(t))
    }

    /// Is the sphere so large, relative to the coordinates near this hit, that f32 rounding of
    /// the centre-to-origin vector (about 2^-24 of its length) exceeds what a secondary ray's
    /// offset (64 x 2^-24 of the hit's coordinates) absorbs? A ground sphere of radius 1e5 seen
    /// from a metre away is; then the hit would be off by centimetres and shadow rays would
    /// start inside it (acne). Rare, so the f32 path above stays the fast one.
    #[inline(always)]
    fn is_huge_for(&self, origin: Vec3, t: f32) -> bool {
        // Finite coordinates: the lanes' maximum is max_abs's.
        let (center, origin) = (Vec3A::from(self.center), Vec3A::from(origin));
        (center - origin).abs().max_element() + self.radius
            > 4.0 * (origin.abs().max_element() + t.abs())
    }

    /// [`Sphere::intersect`] in f64: the centre-to-origin vector and the roots exact enough for a
    /// sphere any size relative to the ray's coordinates. The f32 direction is not exactly unit
    /// length, which matters at this precision, so this solves a t^2 + 2 b t + c = 0 in full.
    #[cold]
    fn intersect_precisely(&self, ray: &Ray) -> Option<LocalHit> {
        let direction = ray.direction.as_dvec3();
        let from_center = ray.origin.as_dvec3() - self.center.as_dvec3();
        let radius = self.radius as f64;
        let a = direction.length_squared();
        let b = from_center.dot(direction);
        let distance = from_center.length();
        let c = (distance - radius) * (distance + radius);
        let discriminant = b * b - a * c;
        if !(discriminant >= 0.0) || a == 0.0 {
            return None;
        }
        // Both roots without cancellation: q / a and c / q.
        let q = -(b + discriminant.sqrt().copysign(b));
        let (r0, r1) = (q / a, if q == 0.0 { 0.0 } else { c / q });
        let (near, far) = (r0.min(r1) as f32, r0.max(r1) as f32);
        if !self.inside_only && near > ray.t_min && near < ray.t_max {
            return Some(LocalHit::at(near));
        }
        (far > ray.t_min && far < ray.t_max).then(|| LocalHit::at(far))
    }

    /// [`Sphere::intersect`] for four spheres at once, a sphere per SIMD lane, with the single
    /// test's operations in its order (so a decided lane's distance is its, bit for bit).
    /// Inside-only spheres and hits where [`Sphere::is_huge_for`] asks for f64 are left
    /// `undecided` for the single test.
    #[inline(always)]
    pub fn intersect4(spheres: [&Sphere; 4], ray: &Ray) -> SphereHits4 {
        let m = glam::Mat4::from_cols(
            spheres[0].center.extend(spheres[0].radius),
            spheres[1].center.extend(spheres[1].radius),
            spheres[2].center.extend(spheres[2].radius),
            spheres[3].center.extend(spheres[3].radius),
        )
        .transpose();
        let (o, d) = (ray.origin, ray.direction);
        let tx = m.x_axis - Vec4::splat(o.x);
        let ty = m.y_axis - Vec4::splat(o.y);
        let tz = m.z_axis - Vec4::splat(o.z);
        let (dx, dy, dz) = (Vec4::splat(d.x), Vec4::splat(d.y), Vec4::splat(d.z));
        let along = tx * dx + ty * dy + tz * dz;
        let (px, py, pz) = (tx - dx * along, ty - dy * along, tz - dz * along);
        let r = m.w_axis;
        let h2 = r * r - (px * px + py * py + pz * pz);
        let half = sqrt4(h2);
        let (near, far) = (along - half, along + half);
        let (t_min, t_max) = (Vec4::splat(ray.t_min), Vec4::splat(ray.t_max));
        let near_in = near.cmpgt(t_min) & near.cmplt(t_max);
        let far_in = far.cmpgt(t_min) & far.cmplt(t_max);
        let t = Vec4::select(near_in, near, far);
        let hit = !h2.cmplt(Vec4::ZERO) & (near_in | far_in);
        let reach = tx.abs().max(ty.abs().max(tz.abs())) + r;
        let huge = reach.cmpgt(Vec4::splat(4.0) * (Vec4::splat(max_abs(o)) + t.abs()));
        let inside_only = glam::BVec4A::new(
            spheres[0].inside_only,
            spheres[1].inside_only,
            spheres[2].inside_only,
            spheres[3].inside_only,
        );
        let undecided = (inside_only | (hit & huge)).bitmask();
        SphereHits4 {
            t: t.to_array(),
            hits: hit.bitmask() & !undecided,
            undecided,
        }
    }

    #[inline(always)]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        self.surface_with(ray, hit, true)
    }

    /// [`Self::surface`], with uv (an atan2 and an acos) only when `uv` is set; else zero.
    #[inline]
    pub fn surface_with(&self, ray: &Ray, hit: &LocalHit, uv: bool) -> Surface {
        let (point, mut normal) = if self.is_huge_for(ray.origin, hit.t) {
            // In f32, centre + radius x normal would carry the rounding of the huge centre.
            let at = ray.origin.as_dvec3() + ray.direction.as_dvec3() * hit.t as f64;
            let center = self.center.as_dvec3();
            let normal = (at - center).normalize_or(glam::DVec3::Z);
            (
                (center + normal * self.radius as f64).as_vec3(),
                normal.as_vec3(),
            )
        } else {
            // In SIMD lanes, the scalar operations in their order: the same values.
            let at = Vec3A::from(ray.origin) + Vec3A::from(ray.direction) * hit.t;
            let center = Vec3A::from(self.center);
            let normal = (at - center).normalize_or(Vec3A::Z);
            // Project onto the sphere: the error is then relative to the sphere, not to the ray
            // origin.
            ((center + normal * self.radius).into(), normal.into())
        };
        let outward = normal;
        if self.inside_only {
            normal = -normal;
        }
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv: if uv { Self::uv(outward) } else { Vec2::ZERO },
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

    /// The chord, the size check and the surface in SIMD lanes give the values of the same
    /// arithmetic in `Vec3`, bit for bit (the images depend on it).
    #[test]
    fn lanes_are_the_scalar_arithmetic_bit_for_bit() {
        let mut rng = Rng::new(53, 0);
        for i in 0..5000 {
            let center = random_in_box(&mut rng, Vec3::splat(-20.0), Vec3::splat(20.0));
            let radius = if i % 7 == 0 {
                1e5
            } else {
                0.01 + 3.0 * rng.next_f32()
            };
            let s = Sphere::new(center, radius);
            let origin = random_in_box(&mut rng, Vec3::splat(-50.0), Vec3::splat(50.0));
            let ray = Ray::new(origin, random_unit(&mut rng));
            let to_center = s.center - ray.origin;
            let along = to_center.dot(ray.direction);
            let perpendicular = to_center - ray.direction * along;
            let h2 = s.radius * s.radius - perpendicular.length_squared();
            let scalar = (h2 >= 0.0).then(|| (along.to_bits(), h2.sqrt().to_bits()));
            let lanes = s.chord(&ray).map(|(a, h)| (a.to_bits(), h.to_bits()));
            assert_eq!(scalar, lanes, "ray {i}");
            let t = 100.0 * rng.next_f32();
            let huge = max_abs(s.center - origin) + s.radius > 4.0 * (max_abs(origin) + t.abs());
            assert_eq!(s.is_huge_for(origin, t), huge, "ray {i}");
            if !huge {
                let normal = (ray.at(t) - s.center).normalize_or(Vec3::Z);
                let point = s.center + normal * s.radius;
                let surface = s.surface_with(&ray, &LocalHit::at(t), false);
                let bits = |v: Vec3| v.to_array().map(f32::to_bits);
                assert_eq!(bits(surface.point), bits(point), "ray {i}");
                assert_eq!(bits(surface.geometric_normal), bits(normal), "ray {i}");
            }
        }
    }

    /// Regression (stress suite, tiny_and_huge.yaml): a ground sphere of radius 1e5 seen from a
    /// few units away was hit centimetres off in f32, so shadow rays started inside it and the
    /// ground was speckled. The hit must be as accurate as the hit point's own coordinates allow,
    /// and a ray leaving the surface upward, offset as the integrator offsets, must not hit again.
    #[test]
    fn a_huge_sphere_is_hit_accurately_from_close_by() {
        let radius = 1e5f32;
        let s = Sphere::new(Vec3::new(0.0, 0.0, -radius), radius);
        let mut rng = Rng::new(3, 0);
        for _ in 0..2000 {
            let origin = rng.in_box(Vec3::new(-3.0, -3.0, 0.5), Vec3::new(3.0, 3.0, 2.0));
            let direction =
                (rng.in_box(Vec3::new(-2.0, -2.0, -1.0), Vec3::new(2.0, 2.0, -0.2))).normalize();
            let ray = Ray::new(origin, direction);
            // f64 reference: the sphere's top is the plane z = 0 to within x^2 / 2r.
            let (o, d) = (origin.as_dvec3(), direction.as_dvec3());
            let c = glam::DVec3::new(0.0, 0.0, -radius as f64);
            let b = (o - c).dot(d);
            let q = (o - c).length_squared() - (radius as f64).powi(2);
            let expected = -b - (b * b - q).sqrt();
            let hit = s.intersect(&ray).expect("the ground is below");
            assert!(
                (hit.t as f64 - expected).abs() < 1e-5 * (1.0 + expected),
                "t {} expected {expected}",
                hit.t
            );
            let surface = s.surface(&ray, &hit);
            let height = (surface.point.as_dvec3() - c).length() - radius as f64;
            assert!(height.abs() < 1e-5, "{height}");
            let up = (rng.unit_vector() + surface.geometric_normal * 1.01).normalize();
            let scale = crate::geometry::offset_scale(surface.point, &ray, hit.t);
            let from =
                crate::geometry::offset_origin(surface.point, surface.geometric_normal, up, scale);
            assert!(
                s.intersect(&Ray::new(from, up)).is_none(),
                "self-hit from {from}"
            );
        }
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
