//! Disc, or a ring when the inner radius is positive (like POV-Ray's disc with a hole): the points
//! q of the plane n . (q - c) = 0 with inner_radius <= |q - c| <= radius.
//! Scene: `disc: { center: [0, 0, 0], normal: [0, 0, 1], radius: 1, inner_radius: 0 }`.
//!
//! A surface, not a solid (no `contains`): one-sided geometry that is hit from both sides; its
//! geometric normal is the given normal and the integrator turns it toward the viewer.

use super::{LocalHit, Surface};
use crate::geometry::{orthonormal_basis, Aabb, Ray};
use glam::{Vec2, Vec3};
use std::f32::consts::TAU;

#[derive(Clone, Debug)]
pub struct Disc {
    pub center: Vec3,
    /// Unit normal.
    pub normal: Vec3,
    pub radius: f32,
    pub inner_radius: f32,
}

impl Disc {
    /// None for a zero or non-finite normal, a non-finite centre, or radii outside
    /// 0 <= inner_radius < radius (finite).
    pub fn new(center: Vec3, normal: Vec3, radius: f32, inner_radius: f32) -> Option<Self> {
        let normal = normal.try_normalize()?;
        let radii_valid = radius.is_finite() && 0.0 <= inner_radius && inner_radius < radius;
        if !(center.is_finite() && radii_valid) {
            return None;
        }
        Some(Disc {
            center,
            normal,
            radius,
            inner_radius,
        })
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let denominator = self.normal.dot(ray.direction);
        if denominator == 0.0 {
            return None; // edge-on: the ray meets the plane nowhere or everywhere, both measure zero
        }
        let offset = ray.origin - self.center;
        let t = -self.normal.dot(offset) / denominator;
        if !(t > ray.t_min && t < ray.t_max) {
            return None;
        }
        let distance_squared = (offset + ray.direction * t).length_squared();
        let inside_rim = distance_squared <= self.radius * self.radius;
        let outside_hole = distance_squared >= self.inner_radius * self.inner_radius;
        (inside_rim && outside_hole).then_some(LocalHit::at(t))
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    /// uv: u = angle / 2pi, measured from the first vector of `orthonormal_basis(normal)` toward the
    /// second, in [0, 1]; v = (distance - inner_radius) / (radius - inner_radius).
    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let offset = ray.at(hit.t) - self.center;
        // Project onto the plane: the point's error is then relative to the disc, not the ray.
        let in_plane = offset - self.normal * self.normal.dot(offset);
        let (a, b) = orthonormal_basis(self.normal);
        let angle = in_plane.dot(b).atan2(in_plane.dot(a));
        let turn = if angle < 0.0 { angle + TAU } else { angle };
        let width = self.radius - self.inner_radius;
        let v = (in_plane.length() - self.inner_radius) / width;
        Surface {
            point: self.center + in_plane,
            geometric_normal: self.normal,
            shading_normal: self.normal,
            uv: Vec2::new((turn / TAU).min(1.0), v.clamp(0.0, 1.0)),
        }
    }

    pub fn bounds(&self) -> Aabb {
        // The rim circle's extent along axis i is r * sqrt(1 - n_i^2).
        let n = self.normal;
        let spread = (Vec3::ONE - n * n).max(Vec3::ZERO);
        let spread = Vec3::new(spread.x.sqrt(), spread.y.sqrt(), spread.z.sqrt()) * self.radius;
        Aabb::new(self.center - spread, self.center + spread)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;

    fn flat_disc(inner_radius: f32) -> Disc {
        Disc::new(
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(0.0, 0.0, 5.0),
            2.0,
            inner_radius,
        )
        .unwrap()
    }

    /// The first crossing of the disc along the ray, found independently of the closed form: march
    /// the signed distance to the plane, bisect its sign change, then test the radius.
    fn oracle(d: &Disc, ray: &Ray, t_end: f32, step: f32) -> Option<f32> {
        let height = |t: f32| d.normal.dot(ray.at(t) - d.center);
        let start = height(ray.t_min) > 0.0;
        let mut t = ray.t_min;
        while t < t_end {
            let next = t + step;
            if (height(next) > 0.0) != start {
                let (mut lo, mut hi) = (t, next);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if (height(mid) > 0.0) == start {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let crossing = 0.5 * (lo + hi);
                let distance = (ray.at(crossing) - d.center).length();
                // A plane is crossed once: this crossing decides.
                return (d.inner_radius <= distance && distance <= d.radius).then_some(crossing);
            }
            t = next;
        }
        None
    }

    #[test]
    fn new_rejects_bad_normals_and_radii() {
        let c = Vec3::ZERO;
        assert!(Disc::new(c, Vec3::Z, 1.0, 0.0).is_some());
        assert!(Disc::new(c, Vec3::Z, 1.0, 0.5).is_some());
        assert!(Disc::new(c, Vec3::ZERO, 1.0, 0.0).is_none(), "zero normal");
        assert!(Disc::new(c, Vec3::new(f32::NAN, 0.0, 1.0), 1.0, 0.0).is_none());
        assert!(Disc::new(Vec3::splat(f32::INFINITY), Vec3::Z, 1.0, 0.0).is_none());
        assert!(Disc::new(c, Vec3::Z, 0.0, 0.0).is_none(), "no area");
        assert!(Disc::new(c, Vec3::Z, 1.0, 1.0).is_none(), "inner = outer");
        assert!(Disc::new(c, Vec3::Z, 1.0, -0.5).is_none(), "negative inner");
        assert!(Disc::new(c, Vec3::Z, f32::INFINITY, 0.0).is_none());
        assert!(Disc::new(c, Vec3::Z, 1.0, f32::NAN).is_none());
    }

    #[test]
    fn hits_from_both_sides_keep_the_given_normal() {
        let d = flat_disc(0.0);
        assert_eq!(d.normal, Vec3::Z, "normalised");
        // From above: the plane z = 3 is 7 below z = 10. Offset (0.5, 0) from the centre: angle 0
        // from orthonormal_basis(Z) = (X, Y), so u = 0; v = 0.5 / 2.
        let ray = Ray::new(Vec3::new(1.5, 2.0, 10.0), -Vec3::Z);
        let hit = d.intersect(&ray).unwrap();
        assert!((hit.t - 7.0).abs() < 1e-6);
        let s = d.surface(&ray, &hit);
        assert_eq!(s.geometric_normal, Vec3::Z);
        assert_eq!(s.shading_normal, Vec3::Z);
        assert!((s.point - Vec3::new(1.5, 2.0, 3.0)).length() < 1e-6);
        assert!((s.uv - Vec2::new(0.0, 0.25)).length() < 1e-6, "{}", s.uv);
        // From below, 5 away: the same normal. Offset (0, 1) is a quarter turn: u = 0.25, v = 0.5.
        let ray = Ray::new(Vec3::new(1.0, 3.0, -2.0), Vec3::Z);
        let hit = d.intersect(&ray).unwrap();
        assert!((hit.t - 5.0).abs() < 1e-6);
        let s = d.surface(&ray, &hit);
        assert_eq!(s.geometric_normal, Vec3::Z);
        assert!((s.uv - Vec2::new(0.25, 0.5)).length() < 1e-6, "{}", s.uv);
        // Offset (0, -1.5): three quarters of a turn, u = 0.75; v = 0.75.
        let ray = Ray::new(Vec3::new(1.0, 0.5, 5.0), -Vec3::Z);
        let s = d.surface(&ray, &d.intersect(&ray).unwrap());
        assert!((s.uv - Vec2::new(0.75, 0.75)).length() < 1e-6, "{}", s.uv);
    }

    #[test]
    fn ring_has_a_hole_and_v_runs_across_the_band() {
        let ring = flat_disc(1.0);
        // 0.5 from the centre: in the hole.
        assert!(ring
            .intersect(&Ray::new(Vec3::new(1.5, 2.0, 10.0), -Vec3::Z))
            .is_none());
        assert!(flat_disc(0.0)
            .intersect(&Ray::new(Vec3::new(1.5, 2.0, 10.0), -Vec3::Z))
            .is_some());
        // 1.5 from the centre: halfway across the band from 1 to 2.
        let ray = Ray::new(Vec3::new(2.5, 2.0, 10.0), -Vec3::Z);
        let s = ring.surface(&ray, &ring.intersect(&ray).unwrap());
        assert!((s.uv.y - 0.5).abs() < 1e-6, "{}", s.uv);
    }

    #[test]
    fn misses_edge_on_behind_out_of_range_and_from_the_disc() {
        let d = flat_disc(0.0);
        // 2.5 from the centre, beyond the rim.
        assert!(d
            .intersect(&Ray::new(Vec3::new(3.5, 2.0, 10.0), -Vec3::Z))
            .is_none());
        // In the plane of the disc, through its centre: edge-on.
        assert!(d
            .intersect(&Ray::new(Vec3::new(-5.0, 2.0, 3.0), Vec3::X))
            .is_none());
        // Behind the origin.
        assert!(d
            .intersect(&Ray::new(Vec3::new(1.0, 2.0, 10.0), Vec3::Z))
            .is_none());
        // t range: the hit is at t = 7.
        let o = Vec3::new(1.0, 2.0, 10.0);
        assert!(d
            .intersect(&Ray::with_range(o, -Vec3::Z, 0.0, 6.9))
            .is_none());
        assert!(d
            .intersect(&Ray::with_range(o, -Vec3::Z, 7.1, 20.0))
            .is_none());
        assert!(d
            .intersect(&Ray::with_range(o, -Vec3::Z, 6.9, 7.1))
            .is_some());
        // Starting on the disc: t = 0 is not inside the range, whichever way it leaves.
        let on = Vec3::new(1.5, 2.0, 3.0);
        assert!(d.intersect(&Ray::new(on, Vec3::Z)).is_none());
        assert!(d
            .intersect(&Ray::new(on, Vec3::new(0.0, 0.6, -0.8)))
            .is_none());
    }

    #[test]
    fn points_seen_from_far_away_are_projected_onto_the_plane() {
        // From 1e4 away ray.at(t) is off the plane by about an ulp of 1e4 (1e-3); the surface
        // point is projected, so its error is relative to the disc instead.
        let d = Disc::new(
            Vec3::new(0.3, -0.2, 0.1),
            Vec3::new(0.2, 0.3, 1.0),
            1.0,
            0.0,
        )
        .unwrap();
        let mut rng = Rng::new(4, 0);
        let mut hits = 0;
        for i in 0..200 {
            let eye = random_unit(&mut rng) * 1e4;
            let target = d.center + (random_unit(&mut rng) * 0.5).reject_from(d.normal);
            let ray = Ray::new(eye, (target - eye).normalize());
            let Some(hit) = d.intersect(&ray) else {
                continue;
            };
            hits += 1;
            let s = d.surface(&ray, &hit);
            assert!(
                d.normal.dot(s.point - d.center).abs() < 1e-6,
                "{i}: {}",
                s.point
            );
        }
        assert!(hits > 150, "{hits}");
    }

    #[test]
    fn bounds_are_tight_for_an_axis_normal() {
        let d = flat_disc(0.0);
        let b = d.bounds();
        assert!((b.min - Vec3::new(-1.0, 0.0, 3.0)).length() < 1e-6, "{b:?}");
        assert!((b.max - Vec3::new(3.0, 4.0, 3.0)).length() < 1e-6, "{b:?}");
    }

    #[test]
    fn random_rays_on_a_tilted_ring_agree_with_the_oracle() {
        let d = Disc::new(
            Vec3::new(0.3, -0.7, 1.1),
            Vec3::new(1.0, -2.0, 0.5),
            1.7,
            0.6,
        )
        .unwrap();
        let bounds = d.bounds();
        let (a, b) = orthonormal_basis(d.normal);
        let mut rng = Rng::new(11, 2);
        let mut hits = 0;
        for i in 0..4000 {
            let origin = random_in_box(&mut rng, Vec3::splat(-5.0), Vec3::splat(5.0));
            let target = random_in_box(&mut rng, bounds.min - 0.3, bounds.max + 0.3);
            let ray = Ray::new(origin, (target - origin).normalize());
            let expected = oracle(&d, &ray, 25.0, 0.05);
            let Some(hit) = d.intersect(&ray) else {
                if let Some(t) = expected {
                    // Only a crossing within rounding of the rim or the hole's edge may be lost.
                    let distance = (ray.at(t) - d.center).length();
                    let edge = (distance - d.radius)
                        .abs()
                        .min((distance - d.inner_radius).abs());
                    assert!(edge < 1e-5, "{i}: missed the crossing at {t}");
                }
                continue;
            };
            hits += 1;
            let s = d.surface(&ray, &hit);
            let p = ray.at(hit.t);
            assert!(
                d.normal.dot(p - d.center).abs() < 1e-5 * (1.0 + hit.t),
                "{i}: off the plane"
            );
            let distance = (p - d.center).length();
            assert!(distance <= d.radius + 1e-5 && distance >= d.inner_radius - 1e-5);
            match expected {
                Some(t) => assert!((t - hit.t).abs() < 1e-4, "{i}: {} vs {t}", hit.t),
                None => panic!("{i}: hit at {} but the oracle saw none", hit.t),
            }
            // The implicit function's gradient is the normal, whichever side the ray came from.
            assert_eq!(s.geometric_normal, d.normal);
            assert!((s.geometric_normal.length() - 1.0).abs() < 1e-6);
            // uv maps back to the point: angle u * 2pi in the (a, b) basis, distance from v.
            assert!((0.0..=1.0).contains(&s.uv.x) && (0.0..=1.0).contains(&s.uv.y));
            let angle = s.uv.x * TAU;
            let radius = d.inner_radius + s.uv.y * (d.radius - d.inner_radius);
            let rebuilt = d.center + (a * angle.cos() + b * angle.sin()) * radius;
            assert!(
                (rebuilt - s.point).length() < 1e-4,
                "{i}: {rebuilt} vs {}",
                s.point
            );
            assert!(bounds
                .grow(s.point)
                .extent()
                .abs_diff_eq(bounds.extent(), 1e-5));
        }
        assert!(hits > 400, "{hits}");
    }

    #[test]
    fn stays_small() {
        assert!(
            std::mem::size_of::<Disc>() <= 48,
            "{}",
            std::mem::size_of::<Disc>()
        );
    }
}
