//! Unbounded cylinder and cone, with natural uv coordinates. Finite pieces come from clipping
//! (CSG), done elsewhere.
//!
//! [`InfiniteCylinder`]: the points q whose distance from the axis line through `point` along the
//! unit `axis` w equals the radius r: |x - w (x . w)| = r with x = q - point.
//! Scene syntax: `infinite_cylinder: { point: [0,0,0], axis: [0,0,1], radius: 1 }`.
//!
//! [`InfiniteCone`]: one nappe of a circular cone with half-angle alpha: with x = q - apex and
//! z = x . w, the points with |x - w z| = z tan(alpha) and z >= 0, i.e. only the nappe on the axis
//! side of the apex (the other nappe of the double cone is not part of it: rays pass through it).
//! Scene syntax: `infinite_cone: { apex: [0,0,0], axis: [0,0,1], half_angle: 30 }` (degrees,
//! strictly between 0 and 90).
//!
//! Both are solids: the cylinder's inside is the points nearer the axis than r, the cone's the
//! points with |x - w z| < z tan(alpha); normals point outward. uv: u = angle / 2 pi in [0, 1)
//! around the axis, measured from the first vector of [`orthonormal_basis`] of the axis toward
//! the second; v = the signed distance along the axis from `point` (cylinder) or from the apex
//! (cone, so v >= 0): unbounded, in scene units.
//!
//! Precision: the intersection is solved in f64 from the ray point nearest the axis, so that a
//! far ray's quadratic has no terms of size distance^2 that cancel (as in cone.rs).

use super::{LocalHit, Surface};
use crate::geometry::{orthonormal_basis, Aabb, Ray};
use glam::{Vec2, Vec3};
use std::f32::consts::TAU;

/// Squared sine of the angle below which a ray counts as parallel to the axis: within 1e-6 rad its
/// wall hit would be more than a million radii away, below the f32 resolution of the direction.
const PARALLEL: f64 = 1e-12;

/// Relative size below which a coefficient of the cone's ray equation counts as zero: far above
/// the f64 rounding of its evaluation, far below any real value.
const NEGLIGIBLE: f64 = 1e-12;

#[derive(Clone, Debug)]
pub struct InfiniteCylinder {
    pub point: Vec3,
    /// Unit length.
    pub axis: Vec3,
    pub radius: f32,
}

impl InfiniteCylinder {
    /// None for a zero or non-finite axis, a non-finite point or a radius that is not positive
    /// and finite.
    pub fn new(point: Vec3, axis: Vec3, radius: f32) -> Option<Self> {
        let axis = axis.try_normalize()?;
        if !(point.is_finite() && radius > 0.0 && radius.is_finite()) {
            return None;
        }
        Some(InfiniteCylinder {
            point,
            axis,
            radius,
        })
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let w = self.axis.as_dvec3();
        let v = ray.direction.as_dvec3();
        let o = ray.origin.as_dvec3() - self.point.as_dvec3();
        // Dividing by w.w keeps the projection exact although w is unit only to f32 precision.
        let ww = w.length_squared();
        let v_across = v - w * (v.dot(w) / ww);
        let a = v_across.length_squared();
        if a <= PARALLEL * v.length_squared() {
            // Parallel to the axis: the distance from the axis never changes, so the ray stays
            // inside (never-ending) or outside (miss), or runs along the wall, which is no hit.
            return None;
        }
        let o_across = o - w * (o.dot(w) / ww);
        // From the ray point nearest the axis the quadratic has no linear term: the roots are
        // +-half, with the squared distance of that point from the axis computed directly.
        let shift = -o_across.dot(v_across) / a;
        let nearest = o_across + v_across * shift;
        let radius = f64::from(self.radius);
        let half_squared = (radius * radius - nearest.length_squared()) / a;
        if half_squared < 0.0 {
            return None;
        }
        let half = half_squared.sqrt();
        for local in [-half, half] {
            let t = (shift + local) as f32;
            if t > ray.t_min && t < ray.t_max {
                return Some(LocalHit::at(t));
            }
        }
        None
    }

    #[inline(always)]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let point = ray.at(hit.t);
        let local = point - self.point;
        let along = local.dot(self.axis);
        let radial = local - self.axis * along;
        let (first, second) = orthonormal_basis(self.axis);
        let normal = radial.try_normalize().unwrap_or(first);
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv: Vec2::new(turns(radial, first, second), along),
        }
    }

    /// Strictly nearer the axis than the radius.
    pub fn contains(&self, point: Vec3) -> bool {
        let local = point - self.point;
        let radial = local - self.axis * local.dot(self.axis);
        radial.length_squared() < self.radius * self.radius
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(Vec3::splat(f32::NEG_INFINITY), Vec3::splat(f32::INFINITY))
    }
}

#[derive(Clone, Debug)]
pub struct InfiniteCone {
    pub apex: Vec3,
    /// Unit length, from the apex into the nappe.
    pub axis: Vec3,
    /// Half-angle in radians.
    pub half_angle: f32,
    cos: f32,
    sin: f32,
}

impl InfiniteCone {
    /// None for a zero or non-finite axis, a non-finite apex or a half-angle not strictly between 0
    /// and 90 degrees.
    pub fn new(apex: Vec3, axis: Vec3, half_angle_degrees: f32) -> Option<Self> {
        let axis = axis.try_normalize()?;
        if !(apex.is_finite() && half_angle_degrees > 0.0 && half_angle_degrees < 90.0) {
            return None;
        }
        let half_angle = f64::from(half_angle_degrees).to_radians();
        Some(InfiniteCone {
            apex,
            axis,
            half_angle: half_angle as f32,
            cos: half_angle.cos() as f32,
            sin: half_angle.sin() as f32,
        })
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let w = self.axis.as_dvec3();
        let v = ray.direction.as_dvec3();
        let origin = ray.origin.as_dvec3() - self.apex.as_dvec3();
        let ww = w.length_squared();
        let dz = v.dot(w) / ww;
        let v_across = v - w * dz;
        let across_squared = v_across.length_squared();
        // Solve from the ray point nearest the axis; for rays (nearly) along the axis that point
        // runs off to infinity, so use the one nearest the apex instead.
        let shift = if across_squared > 1e-6 * v.length_squared() {
            let o_across = origin - w * (origin.dot(w) / ww);
            -o_across.dot(v_across) / across_squared
        } else {
            -origin.dot(v) / v.length_squared()
        };
        let o = origin + v * shift;
        let oz = o.dot(w) / ww;
        let o_across = o - w * oz;
        // cos^2 |x_across|^2 - sin^2 z^2 = 0 (the double cone), multiplied out of the tan form so
        // that angles near 90 degrees stay finite.
        let cos2 = f64::from(self.cos) * f64::from(self.cos);
        let sin2 = f64::from(self.sin) * f64::from(self.sin);
        let a = cos2 * across_squared - sin2 * dz * dz;
        let b = 2.0 * (cos2 * o_across.dot(v_across) - sin2 * oz * dz);
        let c = cos2 * o_across.length_squared() - sin2 * oz * oz;
        let roots = if a.abs() <= NEGLIGIBLE * (cos2 * across_squared + sin2 * dz * dz) {
            // Parallel to a generator: linear, one root; none when the ray lies in the surface.
            let bound =
                2.0 * (cos2 * o_across.length() * across_squared.sqrt() + sin2 * (oz * dz).abs());
            if b.abs() <= NEGLIGIBLE * bound {
                return None;
            }
            let root = -c / b;
            (root, root)
        } else {
            let discriminant = b * b - 4.0 * a * c;
            if !(discriminant >= 0.0) {
                return None;
            }
            let q = -0.5 * (b + discriminant.sqrt().copysign(b));
            let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
            (r0.min(r1), r0.max(r1))
        };
        for local in [roots.0, roots.1] {
            if oz + dz * local < 0.0 {
                continue; // on the other nappe
            }
            let t = (shift + local) as f32;
            if t > ray.t_min && t < ray.t_max {
                return Some(LocalHit::at(t));
            }
        }
        None
    }

    #[inline(always)]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    /// The outward normal e cos(alpha) - w sin(alpha) with e the unit direction away from the axis;
    /// at the apex, where it is undefined, -w.
    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let point = ray.at(hit.t);
        let local = point - self.apex;
        let along = local.dot(self.axis);
        let radial = local - self.axis * along;
        let (first, second) = orthonormal_basis(self.axis);
        let normal = match radial.try_normalize() {
            Some(away) => (away * self.cos - self.axis * self.sin).normalize(),
            None => -self.axis,
        };
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv: Vec2::new(turns(radial, first, second), along.max(0.0)),
        }
    }

    /// Strictly inside the nappe: z > 0 and |x_across| < z tan(alpha).
    pub fn contains(&self, point: Vec3) -> bool {
        let local = point - self.apex;
        let along = local.dot(self.axis);
        let radial = local - self.axis * along;
        along > 0.0 && radial.length() * self.cos < along * self.sin
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(Vec3::splat(f32::NEG_INFINITY), Vec3::splat(f32::INFINITY))
    }
}

/// The angle of `radial` around the axis from `first` toward `second`, in turns in [0, 1).
#[inline]
fn turns(radial: Vec3, first: Vec3, second: Vec3) -> f32 {
    let u = radial.dot(second).atan2(radial.dot(first)).rem_euclid(TAU) / TAU;
    // rem_euclid of a tiny negative angle rounds to TAU itself.
    if u < 1.0 {
        u
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;
    use glam::DVec3;

    fn hit_t_cylinder(c: &InfiniteCylinder, origin: Vec3, direction: Vec3) -> Option<f32> {
        c.intersect(&Ray::new(origin, direction.normalize()))
            .map(|h| h.t)
    }

    fn hit_t_cone(c: &InfiniteCone, origin: Vec3, direction: Vec3) -> Option<f32> {
        c.intersect(&Ray::new(origin, direction.normalize()))
            .map(|h| h.t)
    }

    fn assert_close(actual: Option<f32>, expected: f32, tolerance: f32) {
        let actual = actual.unwrap_or(f32::NAN);
        assert!(
            (actual - expected).abs() < tolerance,
            "{actual} vs {expected}"
        );
    }

    /// Brute-force oracle: the first sign change of f on a uniform grid over (t0, t1], refined
    /// by bisection.
    fn first_crossing(f: impl Fn(f64) -> f64, t0: f64, t1: f64, steps: usize) -> Option<f64> {
        let h = (t1 - t0) / steps as f64;
        let mut previous = f(t0);
        for i in 1..=steps {
            let t = t0 + h * i as f64;
            let value = f(t);
            if (value < 0.0) != (previous < 0.0) {
                let (mut low, mut high) = (t - h, t);
                let low_negative = previous < 0.0;
                for _ in 0..60 {
                    let middle = 0.5 * (low + high);
                    if (f(middle) < 0.0) == low_negative {
                        low = middle;
                    } else {
                        high = middle;
                    }
                }
                return Some(0.5 * (low + high));
            }
            previous = value;
        }
        None
    }

    /// (distance from the axis, signed distance along it) of p, in f64.
    fn cylindrical(origin: Vec3, axis: Vec3, p: DVec3) -> (f64, f64) {
        let w = axis.as_dvec3().normalize();
        let x = p - origin.as_dvec3();
        let z = x.dot(w);
        ((x - w * z).length(), z)
    }

    #[test]
    fn constructors_reject_degenerate_input() {
        assert!(InfiniteCylinder::new(Vec3::ZERO, Vec3::ZERO, 1.0).is_none());
        assert!(InfiniteCylinder::new(Vec3::ZERO, Vec3::Z, 0.0).is_none());
        assert!(InfiniteCylinder::new(Vec3::ZERO, Vec3::Z, -1.0).is_none());
        assert!(InfiniteCylinder::new(Vec3::ZERO, Vec3::Z, f32::INFINITY).is_none());
        assert!(InfiniteCylinder::new(Vec3::splat(f32::NAN), Vec3::Z, 1.0).is_none());
        assert!(InfiniteCylinder::new(Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 1.0), 1.0).is_none());
        let c = InfiniteCylinder::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 3.0), 1.0).unwrap();
        assert!((c.axis - Vec3::Z).length() < 1e-7, "axis normalised");
        for angle in [0.0, 90.0, -10.0, 120.0, f32::NAN] {
            assert!(
                InfiniteCone::new(Vec3::ZERO, Vec3::Z, angle).is_none(),
                "{angle}"
            );
        }
        assert!(InfiniteCone::new(Vec3::ZERO, Vec3::ZERO, 30.0).is_none());
        assert!(InfiniteCone::new(Vec3::splat(f32::INFINITY), Vec3::Z, 30.0).is_none());
        assert!(InfiniteCone::new(Vec3::ZERO, Vec3::Z, 89.9).is_some());
    }

    #[test]
    fn cylinder_hit_miss_inside_on_surface_and_range() {
        // Axis along z through (1, 2, 0), radius 2: the wall spans x in [-1, 3] at y = 2.
        let c = InfiniteCylinder::new(Vec3::new(1.0, 2.0, 0.0), Vec3::Z, 2.0).unwrap();
        assert_close(
            hit_t_cylinder(&c, Vec3::new(-5.0, 2.0, 10.0), Vec3::X),
            4.0,
            1e-5,
        );
        assert!(hit_t_cylinder(&c, Vec3::new(-5.0, 4.5, 10.0), Vec3::X).is_none());
        assert!(
            hit_t_cylinder(&c, Vec3::new(5.0, 2.0, 10.0), Vec3::X).is_none(),
            "behind"
        );
        // From the axis the wall is one radius away.
        assert_close(
            hit_t_cylinder(&c, Vec3::new(1.0, 2.0, -7.0), Vec3::Y),
            2.0,
            1e-6,
        );
        // On the wall going in: the far side 4 away; going out: nothing.
        assert_close(
            hit_t_cylinder(&c, Vec3::new(-1.0, 2.0, 0.0), Vec3::X),
            4.0,
            1e-5,
        );
        let leave = Ray::with_range(Vec3::new(-1.0, 2.0, 0.0), -Vec3::X, 1e-4, f32::INFINITY);
        assert!(c.intersect(&leave).is_none());
        // t range: the near wall is cut off by t_min, the far one by t_max.
        let ray = Ray::with_range(Vec3::new(-5.0, 2.0, 0.0), Vec3::X, 4.5, f32::INFINITY);
        assert_close(c.intersect(&ray).map(|h| h.t), 8.0, 1e-5);
        let ray = Ray::with_range(Vec3::new(-5.0, 2.0, 0.0), Vec3::X, 0.0, 3.9);
        assert!(c.intersect(&ray).is_none());
        assert!(c.occluded(&Ray::new(Vec3::new(-5.0, 2.0, 0.0), Vec3::X)));
        // The z axis crosses a cylinder about the diagonal x = y through the origin at z = -1.
        let tilted = InfiniteCylinder::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), 1.0).unwrap();
        assert_close(
            hit_t_cylinder(&tilted, Vec3::new(0.0, 0.0, -5.0), Vec3::Z),
            4.0,
            1e-5,
        );
        assert!(c.contains(Vec3::new(2.0, 2.0, 100.0)) && !c.contains(Vec3::new(3.5, 2.0, 0.0)));
        assert!(!c.bounds().is_finite());
    }

    #[test]
    fn cylinder_normals_and_uv() {
        let c = InfiniteCylinder::new(Vec3::ZERO, Vec3::Z, 1.0).unwrap();
        // orthonormal_basis(z) is (x, y): (-1, 0, 3) is half a turn round, 3 up the axis.
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 3.0), Vec3::X);
        let s = c.surface(&ray, &c.intersect(&ray).unwrap());
        assert!((s.geometric_normal - -Vec3::X).length() < 1e-6);
        assert!((s.uv - Vec2::new(0.5, 3.0)).length() < 1e-5, "{}", s.uv);
        // (0, 1, -2): a quarter turn, 2 below the point.
        let ray = Ray::new(Vec3::new(0.0, 5.0, -2.0), -Vec3::Y);
        let s = c.surface(&ray, &c.intersect(&ray).unwrap());
        assert!((s.geometric_normal - Vec3::Y).length() < 1e-6);
        assert!((s.uv - Vec2::new(0.25, -2.0)).length() < 1e-5, "{}", s.uv);
        // (1, -1e-7, 0): just below a full turn, u stays in [0, 1).
        let ray = Ray::new(Vec3::new(5.0, -1e-7, 0.0), -Vec3::X);
        let s = c.surface(&ray, &c.intersect(&ray).unwrap());
        assert!((0.0..1.0).contains(&s.uv.x), "{}", s.uv);
    }

    #[test]
    fn cylinder_rays_parallel_to_the_axis_never_meet_the_wall() {
        let axis = Vec3::new(1.0, 2.0, 3.0).normalize();
        let c = InfiniteCylinder::new(Vec3::new(0.5, -1.0, 2.0), axis, 1.0).unwrap();
        let (across, _) = orthonormal_basis(c.axis);
        for offset in [0.0, 0.5, 1.0, 3.0] {
            for direction in [c.axis, -c.axis] {
                let origin = c.point + across * offset;
                assert!(hit_t_cylinder(&c, origin, direction).is_none(), "{offset}");
            }
        }
        // 1e-3 rad off the axis from the axis: the wall is r / sin(1e-3) = 1000.00017 away.
        let direction = c.axis * 1e-3f32.cos() + across * 1e-3f32.sin();
        let expected = 1.0 / 1e-3f64.sin();
        let hit = hit_t_cylinder(&c, c.point, direction).unwrap();
        assert!((f64::from(hit) - expected).abs() < 1e-3 * expected, "{hit}");
    }

    #[test]
    fn cylinder_seen_from_far_away_is_solved_without_cancellation() {
        // From 1e8 away along x the unshifted quadratic has b^2 = 4e16, whose f64 spacing (8)
        // exceeds the discriminant 4 (1 - y^2).
        let c = InfiniteCylinder::new(Vec3::ZERO, Vec3::Z, 1.0).unwrap();
        for i in 0..40 {
            let y = -1.2 + 2.4 * (i as f32 + 0.5) / 40.0;
            let hit = hit_t_cylinder(&c, Vec3::new(-1e8, y, 0.0), Vec3::X);
            if y.abs() < 0.99 {
                assert!(hit.is_some(), "{y}");
            } else if y.abs() > 1.01 {
                assert!(hit.is_none(), "{y}");
            }
        }
        // A twig of radius 5e-3 five units away: every hit lies on its wall.
        let twig = InfiniteCylinder::new(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 1.0), 5e-3)
            .unwrap();
        let eye = Vec3::new(4.5, 0.4, 2.0);
        let mut rng = Rng::new(41, 0);
        let mut hits = 0;
        for _ in 0..2000 {
            let target = twig.point
                + twig.axis * (rng.next_f32() - 0.5)
                + random_unit(&mut rng) * 8e-3 * rng.next_f32();
            let ray = Ray::new(eye, (target - eye).normalize());
            if let Some(hit) = twig.intersect(&ray) {
                hits += 1;
                let (radial, _) = cylindrical(twig.point, twig.axis, ray.at(hit.t).as_dvec3());
                assert!((radial - 5e-3).abs() < 1e-6, "{radial}");
            }
        }
        assert!(hits > 500, "{hits}");
    }

    #[test]
    fn cylinder_random_rays_agree_with_a_marching_oracle() {
        let c = InfiniteCylinder::new(Vec3::new(0.3, -0.2, 0.5), Vec3::new(0.4, -1.0, 0.7), 1.3)
            .unwrap();
        let mut rng = Rng::new(43, 0);
        let far = 15.0;
        let (mut hits, mut grazes) = (0, 0);
        for _ in 0..3000 {
            let origin = random_in_box(&mut rng, Vec3::splat(-4.0), Vec3::splat(4.0));
            let target = random_in_box(&mut rng, Vec3::splat(-2.0), Vec3::splat(2.0));
            let ray = Ray::with_range(origin, (target - origin).normalize(), 0.0, far);
            let along = |t: f64| {
                let p = ray.origin.as_dvec3() + ray.direction.as_dvec3() * t;
                cylindrical(c.point, c.axis, p).0 - f64::from(c.radius)
            };
            let oracle = first_crossing(along, 0.0, f64::from(far), 3000);
            match (c.intersect(&ray), oracle) {
                (Some(hit), oracle) => {
                    hits += 1;
                    let p = ray.at(hit.t);
                    let (radial, _) = cylindrical(c.point, c.axis, p.as_dvec3());
                    assert!((radial - 1.3).abs() < 1e-5, "{radial}");
                    let s = c.surface(&ray, &hit);
                    assert!((s.geometric_normal.length() - 1.0).abs() < 1e-5);
                    // The gradient of the distance from the axis: away from it, across it.
                    let away = (p - c.point) - c.axis * (p - c.point).dot(c.axis);
                    assert!(s.geometric_normal.dot(away.normalize()) > 1.0 - 1e-5);
                    match oracle {
                        Some(expected) if (f64::from(hit.t) - expected).abs() < 1e-4 => {}
                        // A root pair (graze) between two grid points is the only excuse.
                        _ => grazes += 1,
                    }
                }
                (None, Some(expected)) => panic!("missed the crossing at {expected}: {ray:?}"),
                (None, None) => {}
            }
        }
        assert!(hits > 1000, "{hits}");
        assert!(grazes <= 3, "{grazes}");
    }

    fn cone_45() -> InfiniteCone {
        InfiniteCone::new(Vec3::ZERO, Vec3::Z, 45.0).unwrap()
    }

    #[test]
    fn cone_hits_normals_uv_and_contains() {
        let c = cone_45();
        // At z = 2 the 45 degree nappe has radius 2.
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 2.0), Vec3::X);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 3.0).abs() < 1e-5);
        let s = c.surface(&ray, &hit);
        // Outward: away from the axis, tilted toward the apex, (-1, 0, -1) / sqrt 2.
        let expected = Vec3::new(-1.0, 0.0, -1.0).normalize();
        assert!((s.geometric_normal - expected).length() < 1e-5);
        // (-2, 0, 2): half a turn round from +x, 2 from the apex along the axis.
        assert!((s.uv - Vec2::new(0.5, 2.0)).length() < 1e-5, "{}", s.uv);
        // 30 degrees: at z = sqrt 3 the radius is sqrt 3 tan 30 = 1.
        let narrow = InfiniteCone::new(Vec3::new(1.0, 1.0, 1.0), Vec3::Z, 30.0).unwrap();
        let origin = Vec3::new(-4.0, 1.0, 1.0 + 3f32.sqrt());
        assert_close(hit_t_cone(&narrow, origin, Vec3::X), 4.0, 1e-5);
        // From inside the nappe the wall is hit leaving it.
        assert_close(hit_t_cone(&c, Vec3::new(0.0, 0.0, 3.0), Vec3::Y), 3.0, 1e-5);
        // Starting on the wall going in: the far wall; going out: nothing.
        assert_close(
            hit_t_cone(&c, Vec3::new(-2.0, 0.0, 2.0), Vec3::X),
            4.0,
            1e-5,
        );
        let leave = Ray::with_range(Vec3::new(-2.0, 0.0, 2.0), -Vec3::X, 1e-4, f32::INFINITY);
        assert!(c.intersect(&leave).is_none());
        // t range.
        let ray = Ray::with_range(Vec3::new(-5.0, 0.0, 2.0), Vec3::X, 3.5, f32::INFINITY);
        assert_close(c.intersect(&ray).map(|h| h.t), 7.0, 1e-5);
        let ray = Ray::with_range(Vec3::new(-5.0, 0.0, 2.0), Vec3::X, 0.0, 2.9);
        assert!(c.intersect(&ray).is_none());
        assert!(c.contains(Vec3::new(0.5, 0.0, 1.0)));
        assert!(!c.contains(Vec3::new(1.5, 0.0, 1.0)));
        assert!(
            !c.contains(Vec3::new(0.0, 0.0, -1.0)),
            "the other nappe is not inside"
        );
        assert!(!c.bounds().is_finite());
    }

    #[test]
    fn cone_other_nappe_is_passed_through() {
        let c = cone_45();
        // Across the lower nappe only.
        assert!(hit_t_cone(&c, Vec3::new(-5.0, 0.0, -2.0), Vec3::X).is_none());
        // From inside the lower nappe, 30 degrees off the axis: it leaves the lower nappe at
        // t = 2 / (sin 30 + cos 30) (skipped) and enters the upper at t = 2 / (cos 30 - sin 30),
        // where t sin 30 = -2 + t cos 30.
        let (sin, cos) = 30f32.to_radians().sin_cos();
        let direction = Vec3::new(sin, 0.0, cos);
        assert_close(
            hit_t_cone(&c, Vec3::new(0.0, 0.0, -2.0), direction),
            2.0 / (cos - sin),
            1e-4,
        );
        // The same line from the far side crosses the upper nappe first and then the lower one.
        let start = Vec3::new(0.0, 0.0, -2.0) + direction * 10.0;
        assert_close(
            hit_t_cone(&c, start, -direction),
            10.0 - 2.0 / (cos - sin),
            1e-4,
        );
        let ray = Ray::with_range(start, -direction, 10.0 - 2.0 / (cos - sin) + 0.1, 100.0);
        assert!(c.intersect(&ray).is_none());
    }

    #[test]
    fn cone_rays_parallel_to_the_axis() {
        let c = cone_45();
        // Outside at x = 1 going up: enters the nappe where z = 1.
        assert_close(
            hit_t_cone(&c, Vec3::new(1.0, 0.0, -5.0), Vec3::Z),
            6.0,
            1e-5,
        );
        // Inside going up: never-ending. Inside going down: leaves at z = 1.
        assert!(hit_t_cone(&c, Vec3::new(0.5, 0.0, 2.0), Vec3::Z).is_none());
        assert_close(
            hit_t_cone(&c, Vec3::new(1.0, 0.0, 5.0), -Vec3::Z),
            4.0,
            1e-5,
        );
        // Outside going down: only the excluded nappe is below.
        assert!(hit_t_cone(&c, Vec3::new(3.0, 0.0, 1.0), -Vec3::Z).is_none());
        // Along the axis inside going up: never-ending.
        assert!(hit_t_cone(&c, Vec3::new(0.0, 0.0, 1.0), Vec3::Z).is_none());
        // Tilted cone, along its (f32) axis from inside: never meets the wall.
        let tilted =
            InfiniteCone::new(Vec3::new(1.0, -2.0, 0.5), Vec3::new(1.0, 2.0, 3.0), 20.0).unwrap();
        let origin = tilted.apex + tilted.axis * 3.0;
        assert!(hit_t_cone(&tilted, origin, tilted.axis).is_none());
    }

    #[test]
    fn cone_rays_through_the_apex() {
        let c = cone_45();
        // Up the axis from below: through the excluded nappe's inside to the apex, a double root
        // at t = 5, then inside forever.
        let ray = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 5.0).abs() < 1e-5, "{}", hit.t);
        let s = c.surface(&ray, &hit);
        assert_eq!(
            s.geometric_normal,
            -Vec3::Z,
            "the apex has no normal: -axis"
        );
        assert_eq!(s.uv.y, 0.0);
        let onward = Ray::with_range(Vec3::new(0.0, 0.0, -5.0), Vec3::Z, 5.01, f32::INFINITY);
        assert!(c.intersect(&onward).is_none());
        // From the apex: up stays inside, down has no surface.
        let up = Ray::with_range(Vec3::ZERO, Vec3::Z, 1e-4, f32::INFINITY);
        assert!(c.intersect(&up).is_none());
        let down = Ray::with_range(Vec3::ZERO, -Vec3::Z, 1e-4, f32::INFINITY);
        assert!(c.intersect(&down).is_none());
        // Oblique lines through the apex touch the surface only there: at most the apex, and
        // nothing beyond it.
        for degrees in [10.0f32, 30.0, 60.0, 80.0, 100.0, 135.0] {
            let (sin, cos) = degrees.to_radians().sin_cos();
            let direction = Vec3::new(sin, 0.0, cos);
            let origin = -direction * 5.0;
            if let Some(t) = hit_t_cone(&c, origin, direction) {
                assert!((t - 5.0).abs() < 1e-4, "{degrees}: {t}");
            }
            let beyond = Ray::with_range(origin, direction, 5.01, f32::INFINITY);
            assert!(c.intersect(&beyond).is_none(), "{degrees}");
        }
    }

    #[test]
    fn cone_ray_parallel_to_a_generator_is_linear() {
        // The line (-1 + s, 0, s) is parallel to the generator x = z: it meets the other side,
        // x = -z, once at s = 1/2, i.e. at (-1/2, 0, 1/2), t = sqrt(2) / 2.
        let c = cone_45();
        let direction = Vec3::new(1.0, 0.0, 1.0);
        assert_close(
            hit_t_cone(&c, Vec3::new(-1.0, 0.0, 0.0), direction),
            0.5 * 2f32.sqrt(),
            1e-5,
        );
        // Along a generator itself the ray lies in the surface: no hit.
        assert!(hit_t_cone(&c, Vec3::new(-1.0, 0.0, 1.0), Vec3::new(1.0, 0.0, -1.0)).is_none());
        // In the tangent plane x = z along the generator x = z, one unit off it in y: there
        // x^2 + y^2 - z^2 = 1 all along the ray, so a = b = 0 and nothing is hit (a rounding
        // residue of b must not turn into a root at 1e16).
        for i in 0..50 {
            let u = -3.0 + 0.123 * i as f32;
            let origin = Vec3::new(u, 1.0, u);
            for direction in [direction, -direction] {
                assert!(hit_t_cone(&c, origin, direction).is_none(), "{u}");
            }
        }
    }

    #[test]
    fn cone_seen_from_far_away_is_solved_without_cancellation() {
        // From 1e8 away along x, at height z the nappe is met at x = -z.
        let c = cone_45();
        for i in 0..20 {
            let z = -2.0 + 4.0 * (i as f32 + 0.5) / 20.0;
            let hit = hit_t_cone(&c, Vec3::new(-1e8, 0.0, z), Vec3::X);
            if z > 0.05 {
                let hit = hit.unwrap();
                assert!(
                    (f64::from(hit) - (1e8 - f64::from(z))).abs() < 16.0,
                    "{z}: {hit}"
                );
            } else if z < -0.05 {
                assert!(hit.is_none(), "{z}");
            }
        }
    }

    #[test]
    fn cone_random_rays_agree_with_a_marching_oracle() {
        let c =
            InfiniteCone::new(Vec3::new(0.2, -0.3, -0.5), Vec3::new(0.3, 0.2, 1.0), 35.0).unwrap();
        let (cos, sin) = (c.cos as f64, c.sin as f64);
        // rho cos - z sin vanishes exactly on the nappe (rho >= 0 forces z >= 0) and is the
        // distance from it near the surface: negative inside, positive outside.
        let distance = |p: DVec3| {
            let (rho, z) = cylindrical(c.apex, c.axis, p);
            rho * cos - z * sin
        };
        let mut rng = Rng::new(47, 0);
        let far = 15.0;
        let (mut hits, mut grazes) = (0, 0);
        for _ in 0..3000 {
            let origin = random_in_box(&mut rng, Vec3::splat(-4.0), Vec3::splat(4.0));
            let target = random_in_box(&mut rng, Vec3::new(-2.0, -2.0, -1.0), Vec3::splat(2.0));
            let ray = Ray::with_range(origin, (target - origin).normalize(), 0.0, far);
            let along = |t: f64| distance(ray.origin.as_dvec3() + ray.direction.as_dvec3() * t);
            let oracle = first_crossing(along, 0.0, f64::from(far), 3000);
            match (c.intersect(&ray), oracle) {
                (Some(hit), oracle) => {
                    hits += 1;
                    let p = ray.at(hit.t);
                    let d = distance(p.as_dvec3());
                    assert!(d.abs() < 1e-5, "off the nappe by {d}: {ray:?}");
                    let s = c.surface(&ray, &hit);
                    assert!((s.geometric_normal.length() - 1.0).abs() < 1e-5);
                    // Against the central-difference gradient of the distance.
                    let h = 1e-4;
                    let q = p.as_dvec3();
                    let gradient = DVec3::new(
                        distance(q + DVec3::X * h) - distance(q - DVec3::X * h),
                        distance(q + DVec3::Y * h) - distance(q - DVec3::Y * h),
                        distance(q + DVec3::Z * h) - distance(q - DVec3::Z * h),
                    );
                    if let Some(gradient) = gradient.try_normalize() {
                        let along = s.geometric_normal.as_dvec3().dot(gradient);
                        assert!(along > 1.0 - 1e-4, "{along}");
                    }
                    match oracle {
                        Some(expected) if (f64::from(hit.t) - expected).abs() < 1e-4 => {}
                        _ => grazes += 1,
                    }
                }
                (None, Some(expected)) => panic!("missed the crossing at {expected}: {ray:?}"),
                (None, None) => {}
            }
        }
        assert!(hits > 1000, "{hits}");
        assert!(grazes <= 3, "{grazes}");
    }
}
