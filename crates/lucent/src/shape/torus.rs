//! Torus: the surface swept by a circle of radius r (the minor radius, the tube) whose centre runs
//! around a circle of radius R (the major radius) about an axis. In the torus frame (centre at the
//! origin, axis = local z) it is the quartic
//!
//! (x^2 + y^2 + z^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2) = 0,
//!
//! which factors as f1 f2 with f1 = (rho - R)^2 + z^2 - r^2 and f2 = (rho + R)^2 + z^2 - r^2,
//! rho = sqrt(x^2 + y^2). The solid is f1 < 0: the points closer than r to the major circle.
//!
//! Scene syntax: `torus: { center: [0,0,0], axis: [0,0,1], major_radius: R, minor_radius: r }`
//! (center and axis optional, with those defaults).
//!
//! A ray enters the quartic only through two invariants of the frame, the height z = q . axis and
//! |q|^2, so the ray is not rotated: projecting on the axis gives the same local z and rho as a
//! rotation would, with the unit direction (hence t) unchanged, and the frame around the axis is only
//! needed for u. The quartic is solved in f64 from the ray's point nearest the centre, so its
//! coefficients stay of the torus's own size however far away the ray starts (see
//! [`super::polynomial`] for the root finder and its treatment of tangent rays).
//!
//! Spindle and horn tori (r >= R) are allowed: the swept circle crosses the axis, the surface is
//! apple-shaped with a cusp (a dimple) on the axis at z = +-sqrt(r^2 - R^2). There the quartic also
//! vanishes on f2 = 0, the inner "lemon" that the crossing part of the circle sweeps inside the
//! solid; those roots are skipped, so the surface is exactly the boundary of the solid that
//! [`Torus::contains`] describes.

use super::polynomial::Polynomial;
use super::{Boundary, LocalHit, Spans, Surface};
use crate::geometry::{max_abs, orthonormal_basis, Aabb, Ray};
use glam::{DVec3, Vec2, Vec3};
use std::f32::consts::TAU;

#[derive(Clone, Debug, PartialEq)]
pub struct Torus {
    center: Vec3,
    /// Unit axis of symmetry (local z).
    axis: Vec3,
    major_radius: f32,
    minor_radius: f32,
}

impl Torus {
    /// None unless both radii are positive and finite, the centre is finite and the axis is finite
    /// and non-zero (it is normalised).
    pub fn new(center: Vec3, axis: Vec3, major_radius: f32, minor_radius: f32) -> Option<Torus> {
        let valid_radius = |r: f32| r > 0.0 && r.is_finite();
        if !valid_radius(major_radius)
            || !valid_radius(minor_radius)
            || !(major_radius + minor_radius).is_finite()
            || !center.is_finite()
        {
            return None;
        }
        let axis = axis.try_normalize()?;
        Some(Torus {
            center,
            axis,
            major_radius,
            minor_radius,
        })
    }

    pub fn center(&self) -> Vec3 {
        self.center
    }

    pub fn axis(&self) -> Vec3 {
        self.axis
    }

    pub fn major_radius(&self) -> f32 {
        self.major_radius
    }

    pub fn minor_radius(&self) -> f32 {
        self.minor_radius
    }

    /// The nearest hit in range. `LocalHit::u` carries the hit's distance from the ray's point
    /// nearest the centre, which is small, so `surface` can rebuild the point in f64 without the
    /// rounding of a large t.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        if !self.may_hit(ray) {
            return None;
        }
        let local = LocalRay::new(self, ray);
        let (r_major, r_minor) = (self.major_radius as f64, self.minor_radius as f64);
        // Pad the bounding sphere a little so rounding cannot cut off a root at its rim (the outer
        // equator touches the sphere). The f32 direction is unit only to about 1e-7, hence the
        // division by |d|^2.
        let bound = (r_major + r_minor) * (1.0 + 1e-7);
        let half_squared = bound * bound - local.origin.length_squared();
        if !(half_squared >= 0.0) {
            return None;
        }
        let half = (half_squared / local.direction.length_squared()).sqrt();
        let lo = (-half).max(ray.t_min as f64 - local.along);
        let hi = half.min(ray.t_max as f64 - local.along);
        let quartic = local.quartic(r_major, r_minor)?;
        let spindle = r_minor >= r_major;
        let s = quartic.first_root_in(lo, hi, |s| {
            let t = (local.along + s) as f32;
            t > ray.t_min
                && t < ray.t_max
                && (!spindle || self.on_outer_surface(local.origin + local.direction * s))
        })?;
        Some(LocalHit::new((local.along + s) as f32, s as f32, 0.0))
    }

    /// The solid tube's spans along the ray's line (CSG), at most two, each end with the
    /// [`LocalHit::u`] of [`Torus::intersect`]. All roots of the quartic inside the bounding sphere
    /// are found and each gap between neighbours is classified by the inside test at its middle,
    /// so a tangent (double) root, reported once, and a spindle torus's inner lemon cannot upset
    /// the pairing of entries and exits. Spans outside the ray's range are not needed, so the
    /// reject of [`Torus::intersect`] applies.
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) {
        out.begin(ray);
        if !self.may_hit(ray) {
            return;
        }
        let local = LocalRay::new(self, ray);
        let (r_major, r_minor) = (self.major_radius as f64, self.minor_radius as f64);
        let bound = (r_major + r_minor) * (1.0 + 1e-7);
        let half_squared = bound * bound - local.origin.length_squared();
        if !(half_squared >= 0.0) {
            return;
        }
        let half = (half_squared / local.direction.length_squared()).sqrt();
        let Some(quartic) = local.quartic(r_major, r_minor) else {
            return;
        };
        let roots = quartic.roots_in(-half, half);
        let inside = |s: f64| {
            let q = local.origin + local.direction * s;
            let z = q.dot(local.axis);
            let rho = (q.length_squared() - z * z).max(0.0).sqrt();
            (rho - r_major).powi(2) + z * z < r_minor * r_minor
        };
        let boundary = |s: f64| Boundary::new((local.along + s) as f32, leaf, s as f32, 0.0);
        // The ends of the chord lie on the padded bounding sphere, outside the tube.
        let mut was_inside = false;
        let mut enter = 0.0;
        for (k, &root) in roots.iter().enumerate() {
            let is_inside = match roots.get(k + 1) {
                Some(&next) => inside(0.5 * (root + next)),
                None => false,
            };
            if is_inside && !was_inside {
                enter = root;
            } else if was_inside && !is_inside {
                out.push(boundary(enter), boundary(root));
            }
            was_inside = is_inside;
        }
    }

    /// The cheap reject, in f32: the ray's range must meet the bounding sphere (radius R + r)
    /// inside the slab |z| <= r, and not only inside the hole. Padded for f32 rounding, which grows
    /// with the distance.
    #[inline(always)]
    fn may_hit(&self, ray: &Ray) -> bool {
        let to_center = self.center - ray.origin;
        let along = to_center.dot(ray.direction);
        let perpendicular = to_center - ray.direction * along;
        let margin = 1e-4 * (self.major_radius + self.minor_radius)
            + 8.0 * f32::EPSILON * max_abs(to_center);
        let radius = self.major_radius + self.minor_radius + margin;
        let half_squared = radius * radius - perpendicular.length_squared();
        if !(half_squared >= 0.0) {
            return false;
        }
        let half = half_squared.sqrt();
        let enter = (along - half).max(ray.t_min);
        let exit = (along + half).min(ray.t_max);
        if !(enter <= exit) {
            return false;
        }
        // z is linear along the ray: the chord misses the slab when both ends are past one face.
        let height = -to_center.dot(self.axis);
        let climb = ray.direction.dot(self.axis);
        let (z_enter, z_exit) = (height + climb * enter, height + climb * exit);
        let limit = self.minor_radius + margin;
        if (z_enter > limit && z_exit > limit) || (z_enter < -limit && z_exit < -limit) {
            return false;
        }
        // The hole: rho^2 is convex along the ray, so a chord (clipped to the slab) whose two ends
        // are closer to the axis than R - r lies in the hole. Most rays at a thin ring go there.
        let inner = self.major_radius - self.minor_radius - margin;
        if !(inner > 0.0) {
            return true;
        }
        let (mut lo, mut hi) = (enter, exit);
        if climb != 0.0 {
            let (below, above) = ((-limit - height) / climb, (limit - height) / climb);
            lo = lo.max(below.min(above));
            hi = hi.min(below.max(above));
        }
        let rho_squared = |t: f32| {
            let z = height + climb * t;
            (ray.direction * t - to_center).length_squared() - z * z
        };
        let inner_squared = inner * inner;
        !(rho_squared(lo) < inner_squared && rho_squared(hi) < inner_squared)
    }

    /// On f1 = 0 rather than on the inner lemon f2 = 0 of a spindle torus (q in the torus frame,
    /// relative to the centre).
    fn on_outer_surface(&self, q: DVec3) -> bool {
        let (r_major, r_minor) = (self.major_radius as f64, self.minor_radius as f64);
        let z = q.dot(self.axis.as_dvec3());
        let rho = (q.length_squared() - z * z).max(0.0).sqrt();
        let rest = z * z - r_minor * r_minor;
        let f1 = (rho - r_major).powi(2) + rest;
        let f2 = (rho + r_major).powi(2) + rest;
        f1.abs() <= f2.abs()
    }

    #[inline(always)]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    /// Normal: the gradient of the quartic, which on the surface is f2 grad f1, i.e. the direction
    /// from the nearest point of the major circle. u: angle around the axis, v: angle around the
    /// tube from the outer equator toward +axis, both in turns in [0, 1).
    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let local_ray = LocalRay::new(self, ray);
        // Rebuild the point from the small offset in `u` when it belongs to this t (it does unless
        // someone built the LocalHit by hand); f64 keeps the precision of a far-away ray.
        let offset_from_t = hit.t as f64 - local_ray.along;
        let tolerance =
            1e-3 * (self.major_radius + self.minor_radius) as f64 + 1e-6 * (hit.t as f64).abs();
        let s = if (hit.u as f64 - offset_from_t).abs() <= tolerance {
            hit.u as f64
        } else {
            offset_from_t
        };
        let q = local_ray.origin + local_ray.direction * s;
        let axis = self.axis.as_dvec3();
        let height = q.dot(axis);
        let radial = q - axis * height;
        let (tangent, bitangent) = orthonormal_basis(self.axis);
        // Only a spindle torus's cusps lie on the axis; any radial direction serves there.
        let outward = radial.try_normalize().unwrap_or(tangent.as_dvec3());
        let tube_center = outward * self.major_radius as f64;
        let normal = (q - tube_center).try_normalize().unwrap_or(outward);
        // Project onto the surface, like the sphere does.
        let point = self.center + (tube_center + normal * self.minor_radius as f64).as_vec3();
        let around_axis = radial
            .dot(bitangent.as_dvec3())
            .atan2(radial.dot(tangent.as_dvec3()));
        let around_tube = normal.dot(axis).atan2(normal.dot(outward));
        let normal = normal.as_vec3();
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv: Vec2::new(turns(around_axis as f32), turns(around_tube as f32)),
        }
    }

    /// Tight: the torus is the major circle swept by a ball of radius r, and a circle of radius R
    /// about unit axis w extends R sqrt(1 - w_i^2) along world axis i.
    pub fn bounds(&self) -> Aabb {
        let w = self.axis;
        let spread = (Vec3::ONE - w * w).max(Vec3::ZERO);
        let spread = Vec3::new(spread.x.sqrt(), spread.y.sqrt(), spread.z.sqrt());
        let half = spread * self.major_radius + Vec3::splat(self.minor_radius);
        Aabb::new(self.center - half, self.center + half)
    }

    /// Strictly inside the tube: closer than r to the major circle.
    pub fn contains(&self, point: Vec3) -> bool {
        let q = point - self.center;
        let z = q.dot(self.axis);
        let rho = (q.length_squared() - z * z).max(0.0).sqrt();
        (rho - self.major_radius).powi(2) + z * z < self.minor_radius * self.minor_radius
    }
}

/// The ray relative to the torus centre, in f64, restarted at its point nearest the centre: the
/// world ray is q(t) = centre + origin + direction (t - along).
struct LocalRay {
    origin: DVec3,
    direction: DVec3,
    along: f64,
    axis: DVec3,
}

impl LocalRay {
    #[inline(always)]
    fn new(torus: &Torus, ray: &Ray) -> Self {
        let origin = ray.origin.as_dvec3() - torus.center.as_dvec3();
        let direction = ray.direction.as_dvec3();
        let along = -origin.dot(direction) / direction.length_squared();
        LocalRay {
            origin: origin + direction * along,
            direction,
            along,
            axis: torus.axis.as_dvec3(),
        }
    }

    /// The quartic in s for q = origin + direction s: with G(s) = |q|^2 + R^2 - r^2 and
    /// H(s) = 4 R^2 (|q|^2 - (q . axis)^2), F(s) = G^2 - H.
    #[inline(always)]
    fn quartic(&self, r_major: f64, r_minor: f64) -> Option<Polynomial> {
        let (p, d, axis) = (self.origin, self.direction, self.axis);
        let dd = d.length_squared();
        let pd = p.dot(d);
        let pp = p.length_squared();
        let (pz, dz) = (p.dot(axis), d.dot(axis));
        let four_r2 = 4.0 * r_major * r_major;
        let k = pp + r_major * r_major - r_minor * r_minor;
        // G = dd s^2 + 2 pd s + k; H / 4R^2 = (dd - dz^2) s^2 + 2 (pd - pz dz) s + (pp - pz^2).
        Polynomial::new(&[
            k * k - four_r2 * (pp - pz * pz),
            4.0 * pd * k - 2.0 * four_r2 * (pd - pz * dz),
            4.0 * pd * pd + 2.0 * dd * k - four_r2 * (dd - dz * dz),
            4.0 * dd * pd,
            dd * dd,
        ])
    }
}

/// An angle in radians as a fraction of a turn in [0, 1) (rounding of -tiny + 1 must not give 1).
#[inline]
fn turns(angle: f32) -> f32 {
    let turn = angle / TAU;
    let turn = if turn < 0.0 { turn + 1.0 } else { turn };
    if turn < 1.0 {
        turn
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// R = 2, r = 0.5 about z at the origin: the tube spans rho in [1.5, 2.5], |z| <= 0.5.
    fn ring() -> Torus {
        Torus::new(Vec3::ZERO, Vec3::Z, 2.0, 0.5).unwrap()
    }

    fn hit_t(torus: &Torus, origin: Vec3, direction: Vec3) -> Option<f32> {
        torus
            .intersect(&Ray::new(origin, direction.normalize()))
            .map(|h| h.t)
    }

    fn assert_near(actual: Option<f32>, expected: f32, tolerance: f32) {
        let actual = actual.unwrap_or_else(|| panic!("expected a hit at {expected}"));
        assert!(
            (actual - expected).abs() <= tolerance,
            "{actual} vs {expected}"
        );
    }

    /// Signed distance to the surface in f64: distance to the major circle minus r. It is
    /// 1-Lipschitz, which is what makes the sampling oracle below sound.
    fn signed_distance(torus: &Torus, q: DVec3) -> f64 {
        let local = q - torus.center.as_dvec3();
        let z = local.dot(torus.axis.as_dvec3());
        let rho = (local.length_squared() - z * z).max(0.0).sqrt();
        ((rho - torus.major_radius as f64).powi(2) + z * z).sqrt() - torus.minor_radius as f64
    }

    /// The quartic F of the module doc at a world point, and its gradient.
    fn implicit(torus: &Torus, q: DVec3) -> (f64, DVec3) {
        let local = q - torus.center.as_dvec3();
        let w = torus.axis.as_dvec3();
        let (r_major, r_minor) = (torus.major_radius as f64, torus.minor_radius as f64);
        let z = local.dot(w);
        let g = local.length_squared() + r_major * r_major - r_minor * r_minor;
        let rho2 = local.length_squared() - z * z;
        let value = g * g - 4.0 * r_major * r_major * rho2;
        let gradient = 4.0 * g * local - 8.0 * r_major * r_major * (local - w * z);
        (value, gradient)
    }

    #[derive(Debug, PartialEq)]
    enum Oracle {
        Hit(f64),
        Miss,
        /// A graze too close to call (a near-double root below the search's resolution).
        Unsure,
    }

    /// The first crossing of the signed distance g inside the ray's range, by dense sampling of the
    /// bounding-sphere chord, adaptive refinement and bisection. Since |g'| <= 1 along a unit ray,
    /// two samples of equal sign with |g_a| + |g_b| > b - a prove there is no root between them;
    /// pairs that prove nothing are split until they do.
    fn oracle(torus: &Torus, ray: &Ray) -> Oracle {
        // Coarse: pairs that prove nothing are refined adaptively.
        const SAMPLES: usize = 1000;
        let origin = ray.origin.as_dvec3();
        let direction = ray.direction.as_dvec3();
        let to_center = torus.center.as_dvec3() - origin;
        let along = to_center.dot(direction);
        let perpendicular2 = (to_center - direction * along).length_squared();
        let radius = (torus.major_radius + torus.minor_radius) as f64 * 1.001;
        if perpendicular2 >= radius * radius {
            return Oracle::Miss;
        }
        let half = (radius * radius - perpendicular2).sqrt();
        let lo = (along - half).max(ray.t_min as f64);
        let hi = (along + half).min(ray.t_max as f64);
        if lo >= hi {
            return Oracle::Miss;
        }
        let g = |t: f64| signed_distance(torus, origin + direction * t);
        let spacing = (hi - lo) / SAMPLES as f64;
        let mut previous = (lo, g(lo));
        for i in 1..=SAMPLES {
            let t = lo + spacing * i as f64;
            let here = (t, g(t));
            match first_root(&g, previous, here, 40) {
                Oracle::Miss => previous = here,
                verdict => return verdict,
            }
        }
        Oracle::Miss
    }

    fn first_root(g: &impl Fn(f64) -> f64, a: (f64, f64), b: (f64, f64), depth: u32) -> Oracle {
        if (a.1 < 0.0) != (b.1 < 0.0) {
            let (mut lo, mut hi) = (a.0, b.0);
            for _ in 0..80 {
                let m = 0.5 * (lo + hi);
                if (g(m) < 0.0) == (a.1 < 0.0) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            return Oracle::Hit(0.5 * (lo + hi));
        }
        if a.1.abs() + b.1.abs() > b.0 - a.0 {
            return Oracle::Miss;
        }
        if depth == 0 {
            return Oracle::Unsure;
        }
        let m = 0.5 * (a.0 + b.0);
        let middle = (m, g(m));
        match first_root(g, a, middle, depth - 1) {
            Oracle::Miss => first_root(g, middle, b, depth - 1),
            verdict => verdict,
        }
    }

    /// Checks a hit against the surface: on it, with a unit outward normal along the gradient of
    /// the quartic and uv in [0, 1).
    fn check_surface(torus: &Torus, ray: &Ray, hit: &LocalHit) {
        let scale = (torus.major_radius + torus.minor_radius) as f64;
        let at_t = ray.origin.as_dvec3() + ray.direction.as_dvec3() * hit.t as f64;
        assert!(
            signed_distance(torus, at_t).abs() < 1e-5 * (scale + hit.t as f64),
            "hit at t = {} is off the surface by {}",
            hit.t,
            signed_distance(torus, at_t)
        );
        let surface = torus.surface(ray, hit);
        let point = surface.point.as_dvec3();
        assert!(signed_distance(torus, point).abs() < 1e-5 * scale);
        assert!((point - at_t).length() < 1e-4 * (scale + hit.t as f64));
        let normal = surface.geometric_normal;
        assert!((normal.length() - 1.0).abs() < 1e-5);
        assert_eq!(normal, surface.shading_normal);
        // The quartic vanishes there relative to its slope (|F| / |grad F| is about the distance),
        // and the normal is its gradient, except at a spindle's cusps where the gradient vanishes.
        let (value, gradient) = implicit(torus, at_t);
        assert!(value.abs() <= 1e-5 * (scale + hit.t as f64) * gradient.length());
        let (_, gradient) = implicit(torus, point);
        if gradient.length() > 1e-3 * scale.powi(3) {
            let expected = gradient.normalize().as_vec3();
            assert!(
                (normal - expected).length() < 1e-3,
                "normal {normal} vs gradient {expected}"
            );
        }
        assert!((0.0..1.0).contains(&surface.uv.x) && (0.0..1.0).contains(&surface.uv.y));
    }

    #[test]
    fn construction_validates_input() {
        assert!(Torus::new(Vec3::ZERO, Vec3::Z, 2.0, 0.5).is_some());
        let tilted = Torus::new(Vec3::ONE, Vec3::new(0.0, 3.0, 4.0), 2.0, 0.5).unwrap();
        assert!((tilted.axis() - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-6);
        assert!(Torus::new(Vec3::ZERO, Vec3::ZERO, 2.0, 0.5).is_none());
        assert!(Torus::new(Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 1.0), 2.0, 0.5).is_none());
        assert!(Torus::new(Vec3::splat(f32::INFINITY), Vec3::Z, 2.0, 0.5).is_none());
        assert!(Torus::new(Vec3::ZERO, Vec3::Z, 0.0, 0.5).is_none());
        assert!(Torus::new(Vec3::ZERO, Vec3::Z, -2.0, 0.5).is_none());
        assert!(Torus::new(Vec3::ZERO, Vec3::Z, 2.0, 0.0).is_none());
        assert!(Torus::new(Vec3::ZERO, Vec3::Z, 2.0, f32::NAN).is_none());
        assert!(Torus::new(Vec3::ZERO, Vec3::Z, f32::INFINITY, 0.5).is_none());
        assert!(Torus::new(Vec3::ZERO, Vec3::Z, f32::MAX, f32::MAX).is_none());
        // Spindle (r > R) and horn (r = R) tori are allowed.
        assert!(Torus::new(Vec3::ZERO, Vec3::Z, 1.0, 1.5).is_some());
        assert!(Torus::new(Vec3::ZERO, Vec3::Z, 1.0, 1.0).is_some());
    }

    #[test]
    fn ray_along_a_diameter_crosses_the_tube_four_times() {
        // Along x through the centre, z = 0: the tube occupies |x| in [1.5, 2.5], so from x = -5
        // the crossings are at x = -2.5, -1.5, 1.5, 2.5, i.e. t = 2.5, 3.5, 6.5, 7.5.
        let torus = ring();
        let origin = Vec3::new(-5.0, 0.0, 0.0);
        assert_near(hit_t(&torus, origin, Vec3::X), 2.5, 1e-5);
        let from = |t_min: f32| {
            torus
                .intersect(&Ray::with_range(origin, Vec3::X, t_min, f32::INFINITY))
                .map(|h| h.t)
        };
        assert_near(from(3.0), 3.5, 1e-5);
        assert_near(from(4.0), 6.5, 1e-5);
        assert_near(from(7.0), 7.5, 1e-5);
        assert!(from(7.6).is_none());
        // t_max before the first crossing.
        assert!(torus
            .intersect(&Ray::with_range(origin, Vec3::X, 0.0, 2.4))
            .is_none());
        // Behind the ray.
        assert!(hit_t(&torus, Vec3::new(5.0, 0.0, 0.0), Vec3::X).is_none());
        // From the centre (in the hole) outward: the inner wall at rho = 1.5.
        assert_near(
            hit_t(&torus, Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)),
            1.5,
            1e-5,
        );
        // Down onto the top of the tube at rho = 2: z = 0.5, t = 5 - 0.5.
        assert_near(hit_t(&torus, Vec3::new(0.0, 2.0, 5.0), -Vec3::Z), 4.5, 1e-5);
    }

    #[test]
    fn surface_normal_and_uv_at_known_points() {
        let torus = ring();
        // Outer equator on +x: normal +x, u = 0, v = 0.
        let ray = Ray::new(Vec3::new(5.0, 0.0, 0.0), -Vec3::X);
        let hit = torus.intersect(&ray).unwrap();
        let s = torus.surface(&ray, &hit);
        assert!((s.point - Vec3::new(2.5, 0.0, 0.0)).length() < 1e-5);
        assert!((s.geometric_normal - Vec3::X).length() < 1e-5);
        assert!(s.uv.x < 1e-6 || s.uv.x > 1.0 - 1e-6, "{}", s.uv);
        assert!(s.uv.y < 1e-6 || s.uv.y > 1.0 - 1e-6, "{}", s.uv);
        // Top of the tube on +y: normal +z, a quarter turn around the axis and around the tube.
        let ray = Ray::new(Vec3::new(0.0, 2.0, 5.0), -Vec3::Z);
        let hit = torus.intersect(&ray).unwrap();
        let s = torus.surface(&ray, &hit);
        assert!((s.geometric_normal - Vec3::Z).length() < 1e-5);
        let (tangent, bitangent) = orthonormal_basis(Vec3::Z);
        let expected_u = turns(Vec3::Y.dot(bitangent).atan2(Vec3::Y.dot(tangent)));
        assert!((s.uv.x - expected_u).abs() < 1e-5, "{}", s.uv);
        assert!((s.uv.y - 0.25).abs() < 1e-5, "{}", s.uv);
        // Inner equator on +x, seen from the centre: normal -x (outward of the solid, into the
        // hole), half a turn around the tube.
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        let hit = torus.intersect(&ray).unwrap();
        let s = torus.surface(&ray, &hit);
        assert!((s.point - Vec3::new(1.5, 0.0, 0.0)).length() < 1e-5);
        assert!((s.geometric_normal + Vec3::X).length() < 1e-5);
        assert!((s.uv.y - 0.5).abs() < 1e-5, "{}", s.uv);
        // Bottom of the tube: three quarters around the tube.
        let ray = Ray::new(Vec3::new(2.0, 0.0, -5.0), Vec3::Z);
        let hit = torus.intersect(&ray).unwrap();
        assert!((torus.surface(&ray, &hit).uv.y - 0.75).abs() < 1e-5);
    }

    #[test]
    fn rays_through_the_hole_miss() {
        let torus = ring();
        // Down the axis, parallel to it inside the hole, and obliquely through it.
        assert!(hit_t(&torus, Vec3::new(0.0, 0.0, 5.0), -Vec3::Z).is_none());
        assert!(hit_t(&torus, Vec3::new(1.0, -0.5, 5.0), -Vec3::Z).is_none());
        assert!(hit_t(&torus, Vec3::new(1.49, 0.0, 5.0), -Vec3::Z).is_none());
        assert!(hit_t(&torus, Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.3, 0.2, -10.0)).is_none());
        // Through the hole at the steepest angle that clears the tube: from (-1.5, 0, 0.5) to
        // (1.5, 0, -0.5) passes between the inner walls (slightly shrunk to stay clear).
        let (a, b) = (Vec3::new(-1.4, 0.0, 0.5), Vec3::new(1.4, 0.0, -0.5));
        let direction = (b - a).normalize();
        assert!(hit_t(&torus, a - direction * 10.0, direction).is_none());
        // Just inside the hole's rim: a hit on the top of the tube.
        assert!(hit_t(&torus, Vec3::new(1.51, 0.0, 5.0), -Vec3::Z).is_some());
    }

    #[test]
    fn grazing_rays_are_found_and_near_misses_miss() {
        let torus = ring();
        // Along x at z = r: tangent to the top of the tube at x = -2 (t = 3) and at x = 2.
        let t = hit_t(&torus, Vec3::new(-5.0, 0.0, 0.5), Vec3::X);
        assert_near(t, 3.0, 1e-3);
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 0.5), Vec3::X);
        let s = torus.surface(&ray, &torus.intersect(&ray).unwrap());
        assert!((s.geometric_normal - Vec3::Z).length() < 1e-3);
        // With t_min past the first contact, the second one at x = 2.
        let past = Ray::with_range(Vec3::new(-5.0, 0.0, 0.5), Vec3::X, 3.5, f32::INFINITY);
        assert_near(torus.intersect(&past).map(|h| h.t), 7.0, 1e-3);
        // A hair above misses; a hair below cuts the tube: z = r - d gives the chord half-width
        // sqrt(r^2 - (r - d)^2) = sqrt(2 r d - d^2), about 0.01 for d = 1e-4.
        assert!(hit_t(&torus, Vec3::new(-5.0, 0.0, 0.5001), Vec3::X).is_none());
        let below = hit_t(&torus, Vec3::new(-5.0, 0.0, 0.4999), Vec3::X);
        assert_near(below, 3.0 - (2.0f32 * 0.5 * 1e-4 - 1e-8).sqrt(), 2e-4);
        // Straight down at rho = R + r: tangent to the outer equator at z = 0, t = 5, normal +x.
        let ray = Ray::new(Vec3::new(2.5, 0.0, 5.0), -Vec3::Z);
        let hit = torus.intersect(&ray).expect("tangent at the outer equator");
        assert!((hit.t - 5.0).abs() < 1e-3, "{}", hit.t);
        assert!((torus.surface(&ray, &hit).geometric_normal - Vec3::X).length() < 1e-3);
        assert!(hit_t(&torus, Vec3::new(2.5001, 0.0, 5.0), -Vec3::Z).is_none());
        assert!(hit_t(&torus, Vec3::new(2.4999, 0.0, 5.0), -Vec3::Z).is_some());
        // In the equatorial plane along y at x = R + r: tangent to the outer equator at y = 0.
        assert_near(hit_t(&torus, Vec3::new(2.5, -5.0, 0.0), Vec3::Y), 5.0, 1e-3);
        assert!(hit_t(&torus, Vec3::new(2.5001, -5.0, 0.0), Vec3::Y).is_none());
        // Along the outer equator's tangent in a direction that is not axis aligned (the contact
        // point is not representable): at angle phi the equator point is 2.5 (cos, sin) and the
        // tangent direction (-sin, cos). Moved in by 1e-5 relative, it cuts a chord of half-width
        // sqrt(2 * 2.5 * 2.5e-5) = 0.011; moved out, it misses.
        let phi = 0.7f32;
        let radial = Vec3::new(phi.cos(), phi.sin(), 0.0);
        let along = Vec3::new(-phi.sin(), phi.cos(), 0.0);
        let inside = radial * (2.5 * (1.0 - 1e-5));
        assert_near(
            hit_t(&torus, inside - along * 4.0, along),
            4.0 - 0.011,
            2e-3,
        );
        let outside = radial * (2.5 * (1.0 + 1e-5));
        assert!(hit_t(&torus, outside - along * 4.0, along).is_none());
    }

    #[test]
    fn rays_from_inside_the_tube_and_from_the_surface() {
        let torus = ring();
        // From the tube's centre circle: every direction in the meridian plane exits at r.
        let center = Vec3::new(2.0, 0.0, 0.0);
        assert_near(hit_t(&torus, center, Vec3::X), 0.5, 1e-5);
        assert_near(hit_t(&torus, center, -Vec3::X), 0.5, 1e-5);
        assert_near(hit_t(&torus, center, Vec3::Z), 0.5, 1e-5);
        assert_near(hit_t(&torus, center, Vec3::new(1.0, 0.0, -1.0)), 0.5, 1e-5);
        // Along the major circle's tangent: exits where sqrt(4 + y^2) = 2.5, y = 1.5.
        assert_near(hit_t(&torus, center, Vec3::Y), 1.5, 1e-5);
        // Starting on the outer equator, going in: across the tube to the inner wall at x = 1.5.
        let on_surface = Vec3::new(2.5, 0.0, 0.0);
        let inward = Ray::with_range(on_surface, -Vec3::X, 1e-4, f32::INFINITY);
        assert_near(torus.intersect(&inward).map(|h| h.t), 1.0, 1e-5);
        // Going out: nothing more.
        let outward = Ray::with_range(on_surface, Vec3::X, 1e-4, f32::INFINITY);
        assert!(torus.intersect(&outward).is_none());
        // The range is open: with t_min = 0 the root at t = 0 itself does not count.
        assert!(torus.intersect(&Ray::new(on_surface, Vec3::X)).is_none());
        assert_near(hit_t(&torus, on_surface, -Vec3::X), 1.0, 1e-5);
        // Inside the tube along y at x = 1.5 (the inner equator): the ray runs inside the tube and
        // touches the inner wall from inside at y = 0 (t = 5): a double root from inside.
        let touching = Ray::with_range(Vec3::new(1.5, -5.0, 0.0), Vec3::Y, 3.5, f32::INFINITY);
        assert_near(torus.intersect(&touching).map(|h| h.t), 5.0, 1e-3);
        let from_outside = Ray::new(Vec3::new(1.5, -5.0, 0.0), Vec3::Y);
        // It entered at rho = 2.5: y = -2, t = 3.
        assert_near(torus.intersect(&from_outside).map(|h| h.t), 3.0, 1e-5);
    }

    #[test]
    fn far_away_rays_keep_precision() {
        // About y, 1e4 away along z. Rays along +z lie in planes of constant height y. At y = 0 the
        // ray runs along a diameter: the outer wall at distance R + r = 1.25 before the centre.
        let torus = Torus::new(Vec3::new(0.0, 0.0, 1e4), Vec3::Y, 1.0, 0.25).unwrap();
        assert_near(hit_t(&torus, Vec3::ZERO, Vec3::Z), 1e4 - 1.25, 2e-3);
        // At height 0.3 > r it passes over the tube.
        assert!(hit_t(&torus, Vec3::new(0.0, 0.3, 0.0), Vec3::Z).is_none());
        // At height 0.2: (rho - 1)^2 + 0.2^2 = 0.25^2 gives rho = 1.15, so t = 1e4 - 1.15, and the
        // normal points from the tube centre (0, 0, 1e4 - 1) to the hit: (0, 0.2, -0.15) / 0.25.
        let ray = Ray::new(Vec3::new(0.0, 0.2, 0.0), Vec3::Z);
        let hit = torus.intersect(&ray).unwrap();
        assert!((hit.t - (1e4 - 1.15)).abs() < 2e-3, "{}", hit.t);
        let s = torus.surface(&ray, &hit);
        let expected = Vec3::new(0.0, 0.8, -0.6);
        assert!(
            (s.geometric_normal - expected).length() < 1e-4,
            "{}",
            s.geometric_normal
        );
        assert!((s.point - Vec3::new(0.0, 0.2, 1e4 - 1.15)).length() < 2e-3);
    }

    #[test]
    fn bounds_are_tight_for_oriented_tori() {
        let torus = ring();
        assert_eq!(
            torus.bounds(),
            Aabb::new(Vec3::new(-2.5, -2.5, -0.5), Vec3::new(2.5, 2.5, 0.5))
        );
        let mut rng = Rng::new(3, 0);
        for _ in 0..20 {
            let center = rng.in_box(Vec3::splat(-5.0), Vec3::splat(5.0));
            let axis = rng.unit_vector();
            let torus = Torus::new(
                center,
                axis,
                0.5 + rng.next_f32() * 2.0,
                0.1 + rng.next_f32(),
            )
            .unwrap();
            let bounds = torus.bounds();
            let (tangent, bitangent) = orthonormal_basis(torus.axis);
            // Sample the surface by its two angles: inside the box, and touching every face.
            let mut reached = Aabb::EMPTY;
            for i in 0..400 {
                for j in 0..100 {
                    let phi = TAU * i as f32 / 400.0;
                    let theta = TAU * j as f32 / 100.0;
                    let out = tangent * phi.cos() + bitangent * phi.sin();
                    let point = torus.center
                        + out * torus.major_radius
                        + (out * theta.cos() + torus.axis * theta.sin()) * torus.minor_radius;
                    reached = reached.grow(point);
                }
            }
            let slack = 1e-4;
            assert!(
                reached.min.cmpge(bounds.min - slack).all(),
                "{reached:?} {bounds:?}"
            );
            assert!(
                reached.max.cmple(bounds.max + slack).all(),
                "{reached:?} {bounds:?}"
            );
            let gap = (bounds.max - reached.max).max(reached.min - bounds.min);
            assert!(
                gap.max_element() < 2e-3 * (torus.major_radius + torus.minor_radius),
                "{gap}"
            );
        }
    }

    #[test]
    fn contains_is_strictly_inside_the_tube() {
        let torus = ring();
        assert!(torus.contains(Vec3::new(2.0, 0.0, 0.0)));
        assert!(torus.contains(Vec3::new(0.0, -2.3, 0.1)));
        assert!(!torus.contains(Vec3::ZERO), "the hole");
        assert!(!torus.contains(Vec3::new(2.0, 0.0, 0.6)), "above the tube");
        assert!(!torus.contains(Vec3::new(3.0, 0.0, 0.0)));
        assert!(
            !torus.contains(Vec3::new(2.5, 0.0, 0.0)),
            "on the surface is not inside"
        );
        let tilted = Torus::new(Vec3::new(1.0, 2.0, 3.0), Vec3::X, 2.0, 0.5).unwrap();
        assert!(tilted.contains(Vec3::new(1.0, 4.0, 3.0)));
        assert!(!tilted.contains(Vec3::new(1.0, 2.0, 3.0)));
        assert!(!tilted.contains(Vec3::new(1.6, 4.0, 3.0)));
    }

    #[test]
    fn spindle_torus_shows_only_its_outer_surface() {
        // R = 1, r = 1.5: the swept circle crosses the axis; the solid reaches rho = 2.5 and the
        // axis at the cusps z = +-sqrt(1.5^2 - 1) = +-1.118.
        let spindle = Torus::new(Vec3::ZERO, Vec3::Z, 1.0, 1.5).unwrap();
        assert_near(
            hit_t(&spindle, Vec3::new(-5.0, 0.0, 0.0), Vec3::X),
            2.5,
            1e-5,
        );
        // From the centre (inside the solid) the inner lemon at rho = r - R = 0.5 is skipped: the
        // first hit is the outer wall at 2.5.
        assert!(spindle.contains(Vec3::ZERO));
        assert_near(hit_t(&spindle, Vec3::ZERO, Vec3::X), 2.5, 1e-5);
        assert_near(
            hit_t(&spindle, Vec3::new(-5.0, 0.0, 0.0), Vec3::X),
            2.5,
            1e-5,
        );
        let beyond = Ray::with_range(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 3.0, f32::INFINITY);
        assert_near(spindle.intersect(&beyond).map(|h| h.t), 7.5, 1e-5);
        // Down the axis: the cusp at z = 1.118.
        let cusp = (1.5f32 * 1.5 - 1.0).sqrt();
        assert_near(
            hit_t(&spindle, Vec3::new(0.0, 0.0, 5.0), -Vec3::Z),
            5.0 - cusp,
            1e-3,
        );
        let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        let s = spindle.surface(&ray, &spindle.intersect(&ray).unwrap());
        assert!((s.geometric_normal.length() - 1.0).abs() < 1e-5);
        // A horn torus (r = R) closes its hole to a point.
        let horn = Torus::new(Vec3::ZERO, Vec3::Z, 1.0, 1.0).unwrap();
        assert_near(
            hit_t(&horn, Vec3::new(0.3, 0.0, 5.0), -Vec3::Z),
            5.0 - (1.0f32 - 0.49).sqrt(),
            1e-4,
        );
    }

    /// Random rays at a torus (origins outside, inside the tube and in the hole) against the
    /// oracle: same verdict, same t, and hits on the surface with the right normal.
    fn agrees_with_oracle(torus: &Torus, seed: u64, rays: usize) {
        let mut rng = Rng::new(seed, 0);
        let bounds = torus.bounds();
        let scale = torus.major_radius + torus.minor_radius;
        let (tangent, bitangent) = orthonormal_basis(torus.axis);
        let (mut hits, mut misses, mut unsure) = (0, 0, 0);
        for i in 0..rays {
            let origin = match i % 4 {
                // Inside the tube, near its centre circle.
                0 => {
                    let phi = TAU * rng.next_f32();
                    let out = tangent * phi.cos() + bitangent * phi.sin();
                    torus.center
                        + out * torus.major_radius
                        + rng.unit_vector() * (0.9 * torus.minor_radius * rng.next_f32())
                }
                _ => rng.in_box(
                    torus.center - Vec3::splat(3.0 * scale),
                    torus.center + Vec3::splat(3.0 * scale),
                ),
            };
            let target = rng.in_box(bounds.min, bounds.max);
            let Some(direction) = (target - origin).try_normalize() else {
                continue;
            };
            let t_max = if i % 7 == 0 {
                4.0 * scale * rng.next_f32()
            } else {
                f32::INFINITY
            };
            let ray = Ray::with_range(origin, direction, 0.0, t_max);
            let found = torus.intersect(&ray);
            match oracle(torus, &ray) {
                Oracle::Unsure => unsure += 1,
                Oracle::Miss => {
                    misses += 1;
                    assert!(
                        found.is_none(),
                        "ray {i} {ray:?}: oracle misses, got {found:?}"
                    );
                }
                Oracle::Hit(t) => {
                    hits += 1;
                    let hit = found.unwrap_or_else(|| panic!("ray {i} {ray:?}: missed t = {t}"));
                    assert!(
                        (hit.t as f64 - t).abs() < 1e-4 * (scale as f64 + t),
                        "ray {i} {ray:?}: t {} vs oracle {t}",
                        hit.t
                    );
                    check_surface(torus, &ray, &hit);
                }
            }
        }
        assert!(
            hits > rays / 5 && misses > rays / 20,
            "{hits} hits, {misses} misses"
        );
        assert!(unsure < rays / 100, "{unsure} rays undecided");
    }

    #[test]
    fn random_rays_agree_with_the_oracle() {
        agrees_with_oracle(&ring(), 1, 4000);
    }

    #[test]
    fn random_oriented_tori_agree_with_the_oracle() {
        let mut rng = Rng::new(2, 0);
        for seed in 0..6 {
            let torus = Torus::new(
                rng.in_box(Vec3::splat(-10.0), Vec3::splat(10.0)),
                rng.unit_vector(),
                0.5 + 2.0 * rng.next_f32(),
                0.05 + 0.5 * rng.next_f32(),
            )
            .unwrap();
            agrees_with_oracle(&torus, 100 + seed, 1000);
        }
    }

    #[test]
    fn tiny_and_huge_tori_agree_with_the_oracle() {
        // Every tolerance is relative: the same torus at 1e-3 and 1e3 times the size behaves alike.
        for scale in [1e-3f32, 1e3] {
            let torus = Torus::new(
                Vec3::new(1.0, -2.0, 0.5) * scale,
                Vec3::new(-0.4, 0.1, 0.9),
                1.5 * scale,
                0.4 * scale,
            )
            .unwrap();
            agrees_with_oracle(&torus, 50, 1000);
        }
    }

    #[test]
    fn spindle_tori_agree_with_the_oracle() {
        let spindle = Torus::new(
            Vec3::new(1.0, -1.0, 2.0),
            Vec3::new(1.0, 2.0, 2.0),
            1.0,
            1.4,
        );
        agrees_with_oracle(&spindle.unwrap(), 7, 2000);
        let horn = Torus::new(Vec3::ZERO, Vec3::Y, 1.0, 1.0).unwrap();
        agrees_with_oracle(&horn, 8, 2000);
    }

    #[test]
    fn silhouette_rays_hit_inside_and_agree_outside() {
        // Rays tangent to the surface at a random point, moved off it along the normal by 1e-4
        // of the size: moved inward the ray is inside the solid at the contact, so it must hit at
        // or before it (no holes at silhouettes); moved outward it must agree with the oracle.
        let mut rng = Rng::new(4, 0);
        for (i, spindle) in [false, false, true].into_iter().enumerate() {
            let r_major = 0.5 + 2.0 * rng.next_f32();
            let r_minor = if spindle {
                r_major * 1.3
            } else {
                r_major * (0.05 + 0.5 * rng.next_f32())
            };
            let torus = Torus::new(
                rng.in_box(Vec3::splat(-10.0), Vec3::splat(10.0)),
                rng.unit_vector(),
                r_major,
                r_minor,
            )
            .unwrap();
            let scale = r_major + r_minor;
            let (tangent, bitangent) = orthonormal_basis(torus.axis);
            let (mut inward_hits, mut outward_checked) = (0, 0);
            for _ in 0..1000 {
                let phi = TAU * rng.next_f32();
                let theta = TAU * rng.next_f32();
                let out = tangent * phi.cos() + bitangent * phi.sin();
                let normal = out * theta.cos() + torus.axis * theta.sin();
                let contact = torus.center + out * r_major + normal * r_minor;
                if spindle && (contact - torus.center).dot(out) < 0.0 {
                    // The part of the swept circle beyond the axis is the inner lemon, not surface.
                    continue;
                }
                let Some(along) = rng.unit_vector().cross(normal).try_normalize() else {
                    continue;
                };
                let distance = 3.0 * scale;
                let offset = normal * (1e-4 * scale);
                let inward = Ray::new(contact - offset - along * distance, along);
                let hit = torus
                    .intersect(&inward)
                    .unwrap_or_else(|| panic!("torus {i}: inward graze {inward:?} missed"));
                assert!(hit.t < distance + 1e-4 * scale, "{} vs {distance}", hit.t);
                inward_hits += 1;
                let outward = Ray::new(contact + offset - along * distance, along);
                let found = torus.intersect(&outward);
                match oracle(&torus, &outward) {
                    Oracle::Unsure => {}
                    Oracle::Miss => {
                        outward_checked += 1;
                        assert!(found.is_none(), "torus {i}: {outward:?} got {found:?}");
                    }
                    Oracle::Hit(t) => {
                        outward_checked += 1;
                        let hit =
                            found.unwrap_or_else(|| panic!("torus {i}: {outward:?} missed {t}"));
                        assert!(
                            (hit.t as f64 - t).abs() < 1e-3 * scale as f64,
                            "{} vs {t}",
                            hit.t
                        );
                    }
                }
            }
            assert!(
                inward_hits > 500 && outward_checked > 400,
                "{inward_hits} {outward_checked}"
            );
        }
    }

    #[test]
    fn far_grazing_rays_at_the_outer_equator_agree_with_the_oracle() {
        // The outer equator touches the bounding sphere, so rays grazing it from far away test the
        // f32 reject's padding: its rounding grows with the distance (here 1e4 sizes), and it
        // must never reject a ray that the exact f32 ray hits.
        let torus = Torus::new(
            Vec3::new(3.0, -2.0, 1.0),
            Vec3::new(0.2, 0.5, 1.0),
            1.0,
            0.3,
        )
        .unwrap();
        let (tangent, bitangent) = orthonormal_basis(torus.axis);
        let mut rng = Rng::new(6, 0);
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..3000 {
            let phi = TAU * rng.next_f32();
            let out = tangent * phi.cos() + bitangent * phi.sin();
            let contact = torus.center + out * 1.3;
            // Nearly along the equator, where the torus follows the sphere's curvature.
            let tilt = (rng.next_f32() - 0.5) * 0.1;
            let along = (torus.axis.cross(out) + torus.axis * tilt).normalize();
            let offset = out * ((rng.next_f32() - 0.5) * 2e-3);
            let origin = contact + offset - along * 1.3e4;
            let ray = Ray::new(origin, along);
            let found = torus.intersect(&ray);
            match oracle(&torus, &ray) {
                Oracle::Unsure => {}
                Oracle::Miss => {
                    misses += 1;
                    assert!(found.is_none(), "{ray:?}: got {found:?}");
                }
                Oracle::Hit(t) => {
                    hits += 1;
                    let hit = found.unwrap_or_else(|| panic!("{ray:?}: missed t = {t}"));
                    assert!((hit.t as f64 - t).abs() < 0.05, "{} vs {t}", hit.t);
                }
            }
        }
        assert!(hits > 500 && misses > 500, "{hits} hits, {misses} misses");
    }

    #[test]
    fn thin_torus_seen_from_afar() {
        // r = 0.01 R from 200 R away: a wire ring.
        let torus = Torus::new(
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.3, 1.0, 0.2),
            1.0,
            0.01,
        )
        .unwrap();
        let eye = Vec3::new(150.0, 60.0, -120.0);
        let (tangent, bitangent) = orthonormal_basis(torus.axis);
        let mut rng = Rng::new(9, 0);
        let (mut hits, mut checked) = (0, 0);
        for _ in 0..3000 {
            let phi = TAU * rng.next_f32();
            let on_circle = (tangent * phi.cos() + bitangent * phi.sin()) * torus.major_radius;
            let target = torus.center + on_circle + rng.unit_vector() * (0.02 * rng.next_f32());
            let ray = Ray::new(eye, (target - eye).normalize());
            let found = torus.intersect(&ray);
            match oracle(&torus, &ray) {
                Oracle::Unsure => {}
                Oracle::Miss => {
                    checked += 1;
                    assert!(found.is_none(), "{ray:?}: got {found:?}");
                }
                Oracle::Hit(t) => {
                    checked += 1;
                    hits += 1;
                    let hit = found.unwrap_or_else(|| panic!("{ray:?}: missed t = {t}"));
                    assert!((hit.t as f64 - t).abs() < 1e-3, "{} vs {t}", hit.t);
                    check_surface(&torus, &ray, &hit);
                }
            }
            // Aimed at the tube's centre circle: always a hit (the eye is not in the ring's plane).
            let ray = Ray::new(eye, (torus.center + on_circle - eye).normalize());
            assert!(torus.intersect(&ray).is_some(), "{ray:?}");
        }
        assert!(hits > 500 && checked > 2500, "{hits} hits of {checked}");
    }

    #[test]
    fn degenerate_rays_and_foreign_local_hits() {
        let torus = ring();
        let nan = Vec3::new(f32::NAN, 0.0, 0.0);
        assert!(torus.intersect(&Ray::new(nan, Vec3::X)).is_none());
        assert!(torus
            .intersect(&Ray::new(Vec3::new(-5.0, 0.0, 0.0), nan))
            .is_none());
        let inverted = Ray::with_range(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 3.0, 1.0);
        assert!(torus.intersect(&inverted).is_none());
        // A LocalHit built from t alone (its u is not this shape's offset) still gives the surface.
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 0.2), Vec3::X);
        let hit = torus.intersect(&ray).unwrap();
        let exact = torus.surface(&ray, &hit);
        let rebuilt = torus.surface(&ray, &LocalHit::at(hit.t));
        assert!((exact.point - rebuilt.point).length() < 1e-5);
        assert!((exact.geometric_normal - rebuilt.geometric_normal).length() < 1e-4);
    }

    #[test]
    fn reject_test_skips_rays_over_the_tube_and_through_the_hole() {
        let torus = ring();
        // Inside the bounding sphere (radius 2.5) but above the slab |z| <= 0.5.
        assert!(!torus.may_hit(&Ray::new(Vec3::new(-5.0, 0.0, 0.8), Vec3::X)));
        assert!(torus.may_hit(&Ray::new(Vec3::new(-5.0, 0.0, 0.45), Vec3::X)));
        // Outside the sphere, and a range that ends before it.
        assert!(!torus.may_hit(&Ray::new(Vec3::new(-5.0, 2.6, 0.0), Vec3::X)));
        assert!(!torus.may_hit(&Ray::with_range(
            Vec3::new(-5.0, 0.0, 0.0),
            Vec3::X,
            0.0,
            2.4
        )));
        // Steeply through the slab, entering the sphere above it and leaving below.
        let steep = Ray::new(Vec3::new(-2.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -1.0));
        assert!(torus.may_hit(&steep));
        // Through the hole (rho < 1.5 wherever |z| <= 0.5): down the axis, and obliquely from
        // (-1.4, 0, 0.5) to (1.4, 0, -0.5), slightly inside the steepest clearing line.
        assert!(!torus.may_hit(&Ray::new(Vec3::new(0.3, 0.2, 5.0), -Vec3::Z)));
        let (a, b) = (Vec3::new(-1.4, 0.0, 0.5), Vec3::new(1.4, 0.0, -0.5));
        let direction = (b - a).normalize();
        assert!(!torus.may_hit(&Ray::new(a - direction * 10.0, direction)));
        // In the plane of the ring, across the hole: it meets the tube on both sides.
        assert!(torus.may_hit(&Ray::new(Vec3::new(-5.0, 0.3, 0.0), Vec3::X)));
        // Grazing the inner equator from the hole (rho = 1.5 at one point): not rejected.
        assert!(torus.may_hit(&Ray::new(Vec3::new(1.5, -5.0, 0.0), Vec3::Y)));
        // A spindle torus has no hole to reject.
        let spindle = Torus::new(Vec3::ZERO, Vec3::Z, 1.0, 1.5).unwrap();
        assert!(spindle.may_hit(&Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z)));
    }

    #[test]
    fn turns_stay_below_one() {
        assert_eq!(turns(0.0), 0.0);
        assert_eq!(turns(-1e-9), 0.0);
        assert!((turns(std::f32::consts::PI) - 0.5).abs() < 1e-6);
        assert!((turns(-std::f32::consts::FRAC_PI_2) - 0.75).abs() < 1e-6);
    }
}
