//! Rays, bounding boxes and the robust offsetting of secondary rays.

use glam::Vec3;

/// A ray q(t) = origin + direction t, valid for t in (t_min, t_max). Directions are unit length in
/// world space, so t is a distance.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: Vec3,
    pub direction: Vec3,
    pub t_min: f32,
    pub t_max: f32,
}

impl Ray {
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        Ray {
            origin,
            direction,
            t_min: 0.0,
            t_max: f32::INFINITY,
        }
    }

    pub fn with_range(origin: Vec3, direction: Vec3, t_min: f32, t_max: f32) -> Self {
        Ray {
            origin,
            direction,
            t_min,
            t_max,
        }
    }

    #[inline(always)]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.direction * t
    }
}

/// Axis-aligned bounding box. An empty box has min > max.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    pub fn new(min: Vec3, max: Vec3) -> Self {
        Aabb { min, max }
    }

    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Self {
        points.into_iter().fold(Aabb::EMPTY, |b, p| b.grow(p))
    }

    #[inline]
    pub fn grow(self, p: Vec3) -> Self {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    #[inline]
    pub fn union(self, other: Aabb) -> Self {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    pub fn extent(&self) -> Vec3 {
        (self.max - self.min).max(Vec3::ZERO)
    }

    /// Half the surface area (the SAH only needs ratios).
    pub fn half_area(&self) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        let e = self.extent();
        e.x * e.y + e.y * e.z + e.z * e.x
    }

    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// The overlap of two boxes (empty when they are disjoint).
    pub fn intersection(self, other: Aabb) -> Self {
        Aabb {
            min: self.min.max(other.min),
            max: self.max.min(other.max),
        }
    }

    /// The box around this box's eight corners after an affine map; an infinite box stays
    /// infinite (its corners would give NaN).
    pub fn transformed(&self, destination_from_source: &glam::Affine3A) -> Self {
        if self.is_empty() {
            return *self;
        }
        if !self.is_finite() {
            return Aabb::new(Vec3::splat(f32::NEG_INFINITY), Vec3::splat(f32::INFINITY));
        }
        Aabb::from_points((0..8).map(|corner| {
            let pick = |bit: u32, lo: f32, hi: f32| if corner & bit == 0 { lo } else { hi };
            destination_from_source.transform_point3(Vec3::new(
                pick(1, self.min.x, self.max.x),
                pick(2, self.min.y, self.max.y),
                pick(4, self.min.z, self.max.z),
            ))
        }))
    }

    /// Slab test; returns the entry distance when the ray overlaps the box within (t_min, t_max).
    /// `inverse_direction` may hold infinities; the min/max order keeps NaN (0 * inf) from passing.
    #[inline(always)]
    pub fn hit(
        &self,
        origin: Vec3,
        inverse_direction: Vec3,
        t_min: f32,
        t_max: f32,
    ) -> Option<f32> {
        let t0 = (self.min - origin) * inverse_direction;
        let t1 = (self.max - origin) * inverse_direction;
        let near = t0.min(t1);
        let far = t0.max(t1);
        let enter = near.max_element().max(t_min);
        let exit = far.min_element().min(t_max);
        if enter <= exit {
            Some(enter)
        } else {
            None
        }
    }
}

/// 1 / direction for slab tests, with zero components mapped to a huge finite value of the same
/// sign instead of infinity, so that (bound - origin) * inverse is never 0 * inf = NaN. A ray lying
/// exactly in the plane of a box's min face is then inside that slab; the BVH pads its boxes so
/// that no ray lies exactly in a face plane that geometry touches.
#[inline(always)]
pub fn safe_inverse(direction: Vec3) -> Vec3 {
    const HUGE: f32 = 1e32;
    // All three lanes at once (one division, no branches): this runs once per ray.
    let d = glam::Vec3A::from(direction);
    let huge = glam::Vec3A::splat(HUGE).copysign(d);
    Vec3::from(glam::Vec3A::select(
        d.cmpeq(glam::Vec3A::ZERO),
        huge,
        glam::Vec3A::ONE / d,
    ))
}

/// Largest absolute coordinate: the scale of floating-point error at a point.
#[inline]
pub fn max_abs(p: Vec3) -> f32 {
    p.abs().max_element()
}

/// How far a secondary ray must start off a surface so that it cannot hit that surface again
/// through rounding. Proportional to the magnitude of the coordinates involved, so a scene scaled by
/// any factor renders the same picture.
#[inline]
pub fn offset_scale(point: Vec3, incoming: &Ray, t: f32) -> f32 {
    const RELATIVE: f32 = 64.0 * f32::EPSILON;
    RELATIVE * (max_abs(point) + max_abs(incoming.origin) + t.abs()) + f32::MIN_POSITIVE
}

/// Moves `point` off the surface with geometric normal `normal` to the side `direction` leaves on.
#[inline]
pub fn offset_origin(point: Vec3, normal: Vec3, direction: Vec3, scale: f32) -> Vec3 {
    if normal.dot(direction) >= 0.0 {
        point + normal * scale
    } else {
        point - normal * scale
    }
}

/// An orthonormal basis around a unit vector (Duff et al. 2017, branchless).
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safe_inverse_is_the_reciprocal_with_signed_huge_for_zero() {
        let scalar = |d: f32| {
            if d == 0.0 {
                1e32f32.copysign(d)
            } else {
                1.0 / d
            }
        };
        for d in [
            Vec3::new(0.0, -0.0, 1.0),
            Vec3::new(-3.0, 1e-30, -0.0),
            Vec3::new(f32::MIN_POSITIVE, -7.25, 0.1),
            Vec3::new(0.57735026, -0.57735026, 0.57735026),
        ] {
            let got = safe_inverse(d);
            for axis in 0..3 {
                assert_eq!(
                    got[axis].to_bits(),
                    scalar(d[axis]).to_bits(),
                    "{d:?} axis {axis}"
                );
            }
        }
        assert_eq!(
            safe_inverse(Vec3::new(-0.0, 0.0, 2.0)),
            Vec3::new(-1e32, 1e32, 0.5)
        );
    }

    #[test]
    fn box_hit_from_outside_and_inside() {
        let b = Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0));
        let d = Vec3::X;
        let inv = safe_inverse(d);
        assert_eq!(
            b.hit(Vec3::new(-5.0, 0.0, 0.0), inv, 0.0, f32::INFINITY),
            Some(4.0)
        );
        assert_eq!(b.hit(Vec3::ZERO, inv, 0.0, f32::INFINITY), Some(0.0));
        assert_eq!(
            b.hit(Vec3::new(-5.0, 2.0, 0.0), inv, 0.0, f32::INFINITY),
            None
        );
        // Behind the origin.
        assert_eq!(
            b.hit(Vec3::new(5.0, 0.0, 0.0), inv, 0.0, f32::INFINITY),
            None
        );
        // Beyond t_max.
        assert_eq!(b.hit(Vec3::new(-5.0, 0.0, 0.0), inv, 0.0, 3.0), None);
    }

    #[test]
    fn box_hit_axis_parallel_ray_on_a_face_plane() {
        // Direction component 0 gives inf * 0 = NaN on the slab; the ray in the plane x = -1 must not
        // produce a spurious result for a ray outside the slab.
        let b = Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0));
        let d = Vec3::Y;
        let inv = safe_inverse(d);
        assert!(b.hit(Vec3::new(-2.0, -5.0, 0.0), inv, 0.0, 1e6).is_none());
        assert!(b
            .hit(Vec3::new(0.5, -5.0, 0.0), inv, 0.0, f32::INFINITY)
            .is_some());
        // Exactly in the plane of a min face: inside, and no NaN.
        assert!(b
            .hit(Vec3::new(-1.0, -5.0, 0.0), inv, 0.0, f32::INFINITY)
            .is_some());
    }

    #[test]
    fn basis_is_orthonormal() {
        for n in [
            Vec3::X,
            Vec3::Y,
            Vec3::Z,
            -Vec3::Z,
            Vec3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let (a, b) = orthonormal_basis(n);
            assert!((a.length() - 1.0).abs() < 1e-5 && (b.length() - 1.0).abs() < 1e-5);
            assert!(a.dot(b).abs() < 1e-5 && a.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5);
        }
    }
}
