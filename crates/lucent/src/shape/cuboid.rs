//! Axis-aligned box (named `Cuboid` because `Box` is taken): the points q with min <= q <= max on
//! every axis. With centre c and half-size h its implicit function is max_i(|q_i - c_i| - h_i) = 0.
//! Scene: `box: { min: [x, y, z], max: [x, y, z] }` (transforms, applied elsewhere, rotate it).
//!
//! Intersection is the slab method: the ray is inside the box between the latest entry into and
//! the earliest exit from the three slabs min_i <= q_i <= max_i. The face hit is recorded in
//! [`LocalHit::u`] as an index: 0, 1, 2 for the min faces (-x, -y, -z), 3, 4, 5 for the max faces.

use super::{Boundary, LocalHit, Spans, Surface};
use crate::geometry::{Aabb, Ray};
use glam::{Vec2, Vec3};

#[derive(Clone, Debug)]
pub struct Cuboid {
    pub min: Vec3,
    pub max: Vec3,
}

/// Relative slack on the exit distance. Each slab distance is (bound - origin) * (1 / direction),
/// three roundings, so a ray through an edge or corner can compute its entry a few ulps past its
/// exit; the slack (more than 2 gamma_3) keeps such rays from slipping through (Ize 2013).
const EXIT_SLACK: f32 = 4.0 * f32::EPSILON;

impl Cuboid {
    /// None unless min < max on every axis and both are finite.
    pub fn new(min: Vec3, max: Vec3) -> Option<Self> {
        if !(min.is_finite() && max.is_finite() && min.cmplt(max).all()) {
            return None;
        }
        Some(Cuboid { min, max })
    }

    /// The slab method: (entry, entry face, exit, exit face) of the ray's line, None when it
    /// misses. The entry may exceed the exit by the slack at an edge or corner.
    #[inline(always)]
    fn slabs(&self, ray: &Ray) -> Option<(f32, usize, f32, usize)> {
        let origin = ray.origin.to_array();
        let direction = ray.direction.to_array();
        let min = self.min.to_array();
        let max = self.max.to_array();
        let mut enter = f32::NEG_INFINITY;
        let mut exit = f32::INFINITY;
        let mut enter_face = 0;
        let mut exit_face = 0;
        for axis in 0..3 {
            let (o, d) = (origin[axis], direction[axis]);
            if d == 0.0 {
                // Parallel to the slab: inside it for every t or for none. The face planes count as
                // inside, so a ray running along a face or an edge still meets the box.
                if !(o >= min[axis] && o <= max[axis]) {
                    return None;
                }
                continue;
            }
            let inverse = 1.0 / d;
            let to_min = (min[axis] - o) * inverse;
            let to_max = (max[axis] - o) * inverse;
            let (near, near_face, far, far_face) = if d > 0.0 {
                (to_min, axis, to_max, axis + 3)
            } else {
                (to_max, axis + 3, to_min, axis)
            };
            if near > enter {
                enter = near;
                enter_face = near_face;
            }
            if far < exit {
                exit = far;
                exit_face = far_face;
            }
        }
        if !(enter <= exit + exit.abs() * EXIT_SLACK) {
            return None;
        }
        Some((enter, enter_face, exit, exit_face))
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let (enter, enter_face, exit, exit_face) = self.slabs(ray)?;
        if enter > ray.t_min && enter < ray.t_max {
            return Some(LocalHit::new(enter, enter_face as f32, 0.0));
        }
        if exit > ray.t_min && exit < ray.t_max {
            return Some(LocalHit::new(exit, exit_face as f32, 0.0));
        }
        None
    }

    /// The solid box's span along the ray's line (CSG), each end with its face in `u` as in
    /// [`Cuboid::intersect`]. A ray through an edge within the slack gives no span.
    #[inline]
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) {
        out.begin(ray);
        if let Some((enter, exit)) = self.span(ray, leaf) {
            out.push(enter, exit);
        }
    }

    /// The one span of [`Cuboid::spans`], if the line meets the box.
    #[inline(always)]
    pub(super) fn span(&self, ray: &Ray, leaf: u32) -> Option<(Boundary, Boundary)> {
        let (enter, enter_face, exit, exit_face) = self.slabs(ray)?;
        Some((
            Boundary::new(enter, leaf, enter_face as f32, 0.0),
            Boundary::new(exit, leaf, exit_face as f32, 0.0),
        ))
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    /// Exact outward face normal; uv are the face's two other coordinates in increasing axis order
    /// (x face: y, z; y face: x, z; z face: x, y), normalised to [0, 1] across the face.
    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        // `as` saturates (NaN gives 0), and min keeps a foreign LocalHit from indexing out of range.
        let face = (hit.u as usize).min(5);
        let axis = face % 3;
        let on_max = face >= 3;
        // Rounding may put the point a hair outside the face: snap it onto the face's rectangle.
        let mut point = ray.at(hit.t).max(self.min).min(self.max);
        point[axis] = if on_max {
            self.max[axis]
        } else {
            self.min[axis]
        };
        let mut normal = Vec3::ZERO;
        normal[axis] = if on_max { 1.0 } else { -1.0 };
        let relative = (point - self.min) / (self.max - self.min);
        let uv = match axis {
            0 => Vec2::new(relative.y, relative.z),
            1 => Vec2::new(relative.x, relative.z),
            _ => Vec2::new(relative.x, relative.y),
        };
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv,
        }
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(self.min, self.max)
    }

    /// Strictly inside (points on the faces are not).
    pub fn contains(&self, point: Vec3) -> bool {
        point.cmpgt(self.min).all() && point.cmplt(self.max).all()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;

    /// A box with sides 4, 2, 4 whose faces are not at round numbers for every axis.
    fn sample_box() -> Cuboid {
        Cuboid::new(Vec3::new(-1.0, 0.0, 2.0), Vec3::new(3.0, 2.0, 6.0)).unwrap()
    }

    fn face_normal(face: usize) -> Vec3 {
        let mut n = Vec3::ZERO;
        n[face % 3] = if face >= 3 { 1.0 } else { -1.0 };
        n
    }

    /// Implicit function independent of the slab code: max_i(|q_i - c_i| - h_i).
    fn implicit(b: &Cuboid, q: Vec3) -> f32 {
        let c = (b.min + b.max) * 0.5;
        let h = (b.max - b.min) * 0.5;
        ((q - c).abs() - h).max_element()
    }

    #[test]
    fn new_rejects_empty_flat_and_non_finite_boxes() {
        assert!(Cuboid::new(Vec3::ZERO, Vec3::ONE).is_some());
        assert!(
            Cuboid::new(Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0)).is_none(),
            "flat"
        );
        assert!(Cuboid::new(Vec3::ONE, Vec3::ZERO).is_none(), "inverted");
        assert!(Cuboid::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::ONE).is_none());
        assert!(Cuboid::new(Vec3::ZERO, Vec3::new(1.0, f32::INFINITY, 1.0)).is_none());
    }

    #[test]
    fn hits_from_outside_give_face_normal_and_uv() {
        let b = sample_box();
        // (ray origin, direction, expected t, face, uv). Each t is the distance to the face plane;
        // uv is the offset from min along the two other axes divided by the side lengths.
        let cases = [
            // x = -1 from x = -5; uv = (0.5 / 2, (3 - 2) / 4).
            (
                Vec3::new(-5.0, 0.5, 3.0),
                Vec3::X,
                4.0,
                0,
                Vec2::new(0.25, 0.25),
            ),
            // y = 2 from y = 10; uv = ((1 + 1) / 4, (5 - 2) / 4).
            (
                Vec3::new(1.0, 10.0, 5.0),
                -Vec3::Y,
                8.0,
                4,
                Vec2::new(0.5, 0.75),
            ),
            // z = 2 from z = -3; uv = ((2 + 1) / 4, 1 / 2).
            (
                Vec3::new(2.0, 1.0, -3.0),
                Vec3::Z,
                5.0,
                2,
                Vec2::new(0.75, 0.5),
            ),
            // x = 3 from x = 7; uv = (1.5 / 2, (2.5 - 2) / 4).
            (
                Vec3::new(7.0, 1.5, 2.5),
                -Vec3::X,
                4.0,
                3,
                Vec2::new(0.75, 0.125),
            ),
        ];
        for (origin, direction, t, face, uv) in cases {
            let ray = Ray::new(origin, direction);
            let hit = b.intersect(&ray).unwrap();
            assert!((hit.t - t).abs() < 1e-5, "{origin}: {}", hit.t);
            let s = b.surface(&ray, &hit);
            assert_eq!(s.geometric_normal, face_normal(face), "{origin}");
            assert_eq!(s.shading_normal, s.geometric_normal);
            assert!((s.uv - uv).length() < 1e-5, "{origin}: {}", s.uv);
            assert!(implicit(&b, s.point).abs() < 1e-6);
        }
    }

    #[test]
    fn misses_behind_and_outside_the_range() {
        let b = sample_box();
        // Passes above the box (y = 2.5 > 2).
        assert!(b
            .intersect(&Ray::new(Vec3::new(-5.0, 2.5, 3.0), Vec3::X))
            .is_none());
        // Box behind the origin.
        assert!(b
            .intersect(&Ray::new(Vec3::new(5.0, 1.0, 3.0), Vec3::X))
            .is_none());
        // t_max ends before the entry at t = 4.
        let short = Ray::with_range(Vec3::new(-5.0, 1.0, 3.0), Vec3::X, 0.0, 3.9);
        assert!(b.intersect(&short).is_none());
        // t_min after the exit at t = 8.
        let late = Ray::with_range(Vec3::new(-5.0, 1.0, 3.0), Vec3::X, 8.1, 100.0);
        assert!(b.intersect(&late).is_none());
        // t_min between entry and exit: the exit face x = 3 at t = 8.
        let ray = Ray::with_range(Vec3::new(-5.0, 1.0, 3.0), Vec3::X, 5.0, 100.0);
        let hit = b.intersect(&ray).unwrap();
        assert!((hit.t - 8.0).abs() < 1e-5);
        assert_eq!(b.surface(&ray, &hit).geometric_normal, Vec3::X);
        // A diagonal ray that passes beside a corner.
        let d = Vec3::new(1.0, 1.0, 0.0).normalize();
        assert!(b
            .intersect(&Ray::new(Vec3::new(-3.0, 1.5, 4.0), d))
            .is_none());
    }

    #[test]
    fn rays_from_inside_exit_through_the_face_they_point_at() {
        let b = sample_box();
        let center = Vec3::new(1.0, 1.0, 4.0);
        // The distance from the centre to each face is the half side: 2, 1, 2.
        for (face, half) in [(0, 2.0), (1, 1.0), (2, 2.0), (3, 2.0), (4, 1.0), (5, 2.0)] {
            let direction = face_normal(face);
            let ray = Ray::new(center, direction);
            let hit = b.intersect(&ray).unwrap();
            assert!((hit.t - half).abs() < 1e-6, "face {face}: {}", hit.t);
            assert_eq!(b.surface(&ray, &hit).geometric_normal, direction);
        }
    }

    #[test]
    fn rays_starting_on_the_surface() {
        let b = sample_box();
        let on_face = Vec3::new(-1.0, 1.0, 4.0);
        // Going in: the opposite face, 4 away.
        let hit = b.intersect(&Ray::new(on_face, Vec3::X)).unwrap();
        assert!((hit.t - 4.0).abs() < 1e-6);
        // Going out: t = 0 is not strictly inside the range.
        assert!(b.intersect(&Ray::new(on_face, -Vec3::X)).is_none());
        // Along the face: leaves at the edge y = 2, 1 away, through the +y face.
        let ray = Ray::new(on_face, Vec3::Y);
        let hit = b.intersect(&ray).unwrap();
        assert!((hit.t - 1.0).abs() < 1e-6);
        assert_eq!(b.surface(&ray, &hit).geometric_normal, Vec3::Y);
    }

    #[test]
    fn rays_parallel_to_faces_and_along_edges() {
        let b = sample_box();
        // Parallel to two slabs and outside one of them: a miss.
        assert!(b
            .intersect(&Ray::new(Vec3::new(-5.0, 3.0, 4.0), Vec3::X))
            .is_none());
        assert!(b
            .intersect(&Ray::new(Vec3::new(-5.0, 1.0, 1.99), Vec3::X))
            .is_none());
        // In the plane of the +y face: touches the box along the face, entering at x = -1.
        let hit = b
            .intersect(&Ray::new(Vec3::new(-5.0, 2.0, 4.0), Vec3::X))
            .unwrap();
        assert!((hit.t - 4.0).abs() < 1e-6);
        // Exactly along the edge y = 2, z = 6, from outside and from a point on the edge.
        let hit = b
            .intersect(&Ray::new(Vec3::new(-5.0, 2.0, 6.0), Vec3::X))
            .unwrap();
        assert!((hit.t - 4.0).abs() < 1e-6);
        let hit = b
            .intersect(&Ray::new(Vec3::new(0.0, 2.0, 6.0), Vec3::X))
            .unwrap();
        assert!((hit.t - 3.0).abs() < 1e-6);
        // Along the edge x = -1, y = 0 in -z: enters at z = 6, 4 away from z = 10.
        let ray = Ray::new(Vec3::new(-1.0, 0.0, 10.0), -Vec3::Z);
        let hit = b.intersect(&ray).unwrap();
        assert!((hit.t - 4.0).abs() < 1e-6);
        assert!(b.surface(&ray, &hit).geometric_normal.is_finite());
    }

    #[test]
    fn rays_through_edges_and_corners_of_a_cube() {
        let b = Cuboid::new(Vec3::splat(-1.0), Vec3::splat(1.0)).unwrap();
        // Grazes the edge x = y = -1: x reaches -1 when y does, at t = 4 sqrt 2.
        let d = Vec3::new(1.0, -1.0, 0.0).normalize();
        let hit = b.intersect(&Ray::new(Vec3::new(-5.0, 3.0, 0.0), d));
        assert!((hit.unwrap().t - 4.0 * 2f32.sqrt()).abs() < 1e-5, "{hit:?}");
        // Into the corner (-1, -1, -1) along the diagonal, 2 sqrt 3 away.
        let d = Vec3::ONE.normalize();
        let ray = Ray::new(Vec3::splat(-3.0), d);
        let hit = b.intersect(&ray).unwrap();
        assert!((hit.t - 2.0 * 3f32.sqrt()).abs() < 1e-5);
        assert!(b.surface(&ray, &hit).geometric_normal.dot(d) < 0.0);
        // Out through the corner (1, 1, 1) from the centre, sqrt 3 away.
        let ray = Ray::new(Vec3::ZERO, d);
        let hit = b.intersect(&ray).unwrap();
        assert!((hit.t - 3f32.sqrt()).abs() < 1e-6);
        assert!(b.surface(&ray, &hit).geometric_normal.dot(d) > 0.0);
        // Touches the box only at the corner (1, 1, 1): before it y > 1, after it x > 1, so entry
        // and exit are both t = 3 and only the exit slack keeps rounding from losing the tangent.
        let d = Vec3::new(1.0, -1.0, 1.0).normalize();
        let ray = Ray::new(Vec3::ONE - d * 3.0, d);
        let hit = b.intersect(&ray);
        assert!((hit.unwrap().t - 3.0).abs() < 1e-5, "{hit:?}");
    }

    /// A random point on an edge (two coordinates on faces) or a corner (three), and the faces
    /// that meet there.
    fn random_edge_point(rng: &mut Rng, b: &Cuboid, corner: bool) -> (Vec3, Vec<usize>) {
        let mut point = random_in_box(rng, b.min, b.max);
        let free_axis = (rng.next_f32() * 3.0) as usize;
        let mut faces = Vec::new();
        for axis in 0..3 {
            if axis == free_axis && !corner {
                continue;
            }
            let on_max = rng.next_f32() < 0.5;
            point[axis] = if on_max { b.max[axis] } else { b.min[axis] };
            faces.push(axis + 3 * on_max as usize);
        }
        (point, faces)
    }

    #[test]
    fn random_rays_at_edges_and_corners_do_not_slip_through() {
        let b = Cuboid::new(Vec3::new(-1.3, 0.7, 2.1), Vec3::new(3.3, 1.9, 6.7)).unwrap();
        let mut rng = Rng::new(17, 0);
        for i in 0..4000 {
            let corner = i % 4 == 0;
            let (target, faces) = random_edge_point(&mut rng, &b, corner);
            let from_outside = i % 2 == 0;
            let ray = if from_outside {
                // A direction entering through every face that meets there.
                let direction = loop {
                    let d = random_unit(&mut rng);
                    if faces.iter().all(|&f| d.dot(face_normal(f)) < -0.05) {
                        break d;
                    }
                };
                let distance = 0.5 + 5.0 * rng.next_f32();
                Ray::new(target - direction * distance, direction)
            } else {
                let inner = Cuboid::new(b.min + 0.05, b.max - 0.05).unwrap();
                let origin = random_in_box(&mut rng, inner.min, inner.max);
                Ray::new(origin, (target - origin).normalize())
            };
            let hit = b.intersect(&ray);
            let Some(hit) = hit else {
                panic!("ray {i} at {target} slipped through ({ray:?})");
            };
            let s = b.surface(&ray, &hit);
            assert!(
                (s.point - target).length() < 1e-5,
                "{i}: {} vs {target}",
                s.point
            );
            let face = hit.u as usize;
            assert!(faces.contains(&face), "{i}: face {face} not in {faces:?}");
            // Entering hits face the ray, exiting ones face away.
            assert_eq!(s.geometric_normal.dot(ray.direction) < 0.0, from_outside);
        }
    }

    #[test]
    fn random_rays_agree_with_marching_and_hit_on_the_surface() {
        let b = Cuboid::new(Vec3::new(-1.3, 0.7, 2.1), Vec3::new(3.3, 1.9, 6.7)).unwrap();
        let mut rng = Rng::new(3, 1);
        let (mut hits, mut slivers) = (0, 0);
        let rays = 3000;
        for i in 0..rays {
            let origin = random_in_box(&mut rng, Vec3::new(-6.0, -4.0, -2.0), Vec3::splat(8.0));
            let target = random_in_box(&mut rng, b.min - 0.5, b.max + 0.5);
            let ray = Ray::new(origin, (target - origin).normalize());
            let oracle = first_crossing(|q| implicit(&b, q) < 0.0, &ray, 40.0, 1e-2);
            let hit = b.intersect(&ray);
            match (hit, oracle) {
                (Some(hit), _) => {
                    hits += 1;
                    let s = b.surface(&ray, &hit);
                    let p = ray.at(hit.t);
                    assert!(implicit(&b, p).abs() < 1e-5 * (1.0 + hit.t), "{i}: {p}");
                    assert!((s.point - p).length() < 1e-5 * (1.0 + hit.t));
                    assert!((s.geometric_normal.length() - 1.0).abs() < 1e-6);
                    assert!((0.0..=1.0).contains(&s.uv.x) && (0.0..=1.0).contains(&s.uv.y));
                    // The gradient of the implicit function is the axis of the largest term.
                    let c = (b.min + b.max) * 0.5;
                    let terms = (p - c).abs() - (b.max - b.min) * 0.5;
                    let axis = face_index_of_largest(terms);
                    let mut sorted = terms.to_array();
                    sorted.sort_by(f32::total_cmp);
                    if sorted[2] - sorted[1] > 1e-3 {
                        assert_eq!(s.geometric_normal[axis].abs(), 1.0, "{i}");
                        assert_eq!(s.geometric_normal[axis].signum(), (p - c)[axis].signum());
                    }
                    // Entering exactly when the origin is outside.
                    let entering = s.geometric_normal.dot(ray.direction) < 0.0;
                    assert_eq!(entering, !b.contains(origin), "{i}");
                    match oracle {
                        Some(t) if (hit.t - t).abs() < 1e-3 => {}
                        // The oracle can step over a chord shorter than its step, never the
                        // reverse: an analytic hit later than the oracle's is a bug.
                        Some(t) if hit.t < t => slivers += 1,
                        None => slivers += 1,
                        Some(t) => panic!("{i}: hit at {} but the oracle crossed at {t}", hit.t),
                    }
                }
                (None, Some(t)) => panic!("{i}: missed, but the oracle crossed at {t}"),
                (None, None) => {}
            }
        }
        assert!(hits > rays / 4, "{hits}");
        assert!(slivers * 100 < hits, "{slivers} of {hits}");
    }

    fn face_index_of_largest(v: Vec3) -> usize {
        if v.x >= v.y && v.x >= v.z {
            0
        } else if v.y >= v.z {
            1
        } else {
            2
        }
    }

    #[test]
    fn contains_is_strict() {
        let b = sample_box();
        assert!(b.contains(Vec3::new(1.0, 1.0, 4.0)));
        assert!(b.contains(Vec3::new(-0.999, 0.001, 5.999)));
        assert!(!b.contains(Vec3::new(-1.0, 1.0, 4.0)), "on a face");
        assert!(!b.contains(Vec3::new(3.0, 2.0, 6.0)), "a corner");
        assert!(!b.contains(Vec3::new(1.0, 2.5, 4.0)));
        assert_eq!(b.bounds(), Aabb::new(b.min, b.max));
    }

    #[test]
    fn stays_small() {
        assert_eq!(std::mem::size_of::<Cuboid>(), 24);
    }
}
