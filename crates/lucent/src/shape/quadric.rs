//! General quadric surface:
//! F(q) = A x^2 + B y^2 + C z^2 + D xy + E xz + F yz + G x + H y + I z + J = 0,
//! with q = (x, y, z). Spheres, ellipsoids, cylinders, double cones, hyperboloids of one and two
//! sheets, elliptic and hyperbolic paraboloids and planes are all special cases. The inside is
//! where F < 0 and normals point toward increasing F. The surface is unbounded in general; finite
//! pieces come from clipping (CSG), done elsewhere.
//!
//! Scene syntax: `quadric: { coefficients: [A, B, C, D, E, F, G, H, I, J] }`.
//!
//! In matrix form F(q) = q^T S q + g . q + J with the symmetric S = [[A, D/2, E/2], [D/2, B, F/2],
//! [E/2, F/2, C]] and g = (G, H, I); homogeneously F = [q 1] Q [q 1]^T with the 4x4 symmetric Q.
//!
//! Precision: the coefficients are not stored as given but re-expanded (in f64) about a reference
//! point r near the surface's region (the centre of central quadrics, the vertex of paraboloids,
//! the foot of the perpendicular from the origin for planes): F(r + x) is a quadric in x with
//! small, well-scaled coefficients even when the shape sits far from the origin, where world
//! coefficients like J = |c|^2 - R^2 of a far sphere would swamp the radius. A transform moves r
//! and acts on the local coefficients through its linear part only. Rays are solved in f64 from the
//! ray point nearest r: from the ray origin, a far ray's quadratic has terms of size distance^2
//! whose small difference is the answer.

use super::{Boundary, LocalHit, Spans, Surface};
use crate::geometry::{Aabb, Ray};
use glam::{Affine3A, DMat3, DVec3, Mat3, Vec2, Vec3};
use std::f64::consts::PI;

#[derive(Clone, Debug)]
pub struct Quadric {
    /// The point the coefficients are expanded about (centre, vertex or foot point).
    reference: DVec3,
    /// [A, B, C, D, E, F, G, H, I, J] of x -> F(reference + x), scaled by a positive factor so
    /// that the largest second- or first-order magnitude is 1 (the sign of F, hence the inside,
    /// is unchanged). f64, so that baking a rotation into them adds no f32 rounding (a rotated
    /// cylinder seen exactly along its axis would otherwise show a wall a few thousand units
    /// away).
    local: [f64; 10],
}

/// Relative size below which a quadratic or linear coefficient of the ray equation counts as zero:
/// far above the f64 rounding of its evaluation (about 1e-16), far below any real value.
const NEGLIGIBLE: f64 = 1e-12;

/// Relative size below which an eigenvalue of S counts as zero when choosing the reference point:
/// about the f32 resolution of the given coefficients.
const SINGULAR: f64 = 1e-6;

impl Quadric {
    /// None when a coefficient is not finite or when all second- and first-order coefficients
    /// vanish (F would be a constant).
    pub fn new(coefficients: [f32; 10]) -> Option<Quadric> {
        if coefficients.iter().any(|k| !k.is_finite()) {
            return None;
        }
        if coefficients[..9].iter().all(|&k| k == 0.0) {
            return None;
        }
        let (s, g, j) = split(&coefficients.map(f64::from));
        let r = reference_point(s, g, j);
        let r = if r.is_finite() { r } else { DVec3::ZERO };
        // F(r + x) = x^T S x + (2 S r + g) . x + F(r).
        Self::from_local(r, s, 2.0 * (s * r) + g, r.dot(s * r) + g.dot(r) + j)
    }

    /// Scales the local coefficients and stores them; None when they are not finite or F would be
    /// constant.
    fn from_local(reference: DVec3, s: DMat3, g: DVec3, j: f64) -> Option<Quadric> {
        let local = join(s, g, j);
        let scale = local[..9].iter().fold(0.0f64, |m, k| m.max(k.abs()));
        if !(scale > 0.0 && scale.is_finite() && j.is_finite() && reference.is_finite()) {
            return None;
        }
        let local = local.map(|k| k / scale);
        if local.iter().any(|k| !k.is_finite()) {
            return None;
        }
        Some(Quadric { reference, local })
    }

    /// The same surface in world space, for a quadric given in object space: with the homogeneous
    /// matrix M of `world_from_object`, Q' = M^-T Q M^-1. None when the matrix is singular or not
    /// finite. Computed block-wise in f64 about the transformed reference point, so a large
    /// translation costs no precision.
    pub fn transformed(&self, world_from_object: &Affine3A) -> Option<Quadric> {
        let linear = Mat3::from(world_from_object.matrix3).as_dmat3();
        let translation = world_from_object.translation.as_dvec3();
        let determinant = linear.determinant();
        let hadamard = linear.x_axis.length() * linear.y_axis.length() * linear.z_axis.length();
        if !(determinant.abs() > NEGLIGIBLE * hadamard) || !translation.is_finite() {
            return None;
        }
        // The world point M r + y comes from the object point r + x with x = L^-1 y: only the
        // linear part acts on the local coefficients.
        let inverse = linear.inverse();
        let reference = linear * self.reference + translation;
        let (s, g, j) = split(&self.local);
        Self::from_local(
            reference,
            inverse.transpose() * s * inverse,
            inverse.transpose() * g,
            j,
        )
    }

    /// The coefficients [A, ..., J] of the world-space F, up to a positive factor.
    pub fn coefficients(&self) -> [f64; 10] {
        let (s, g, j) = split(&self.local);
        // F(q) = F_local(q - r).
        let r = self.reference;
        join(s, g - 2.0 * (s * r), r.dot(s * r) - g.dot(r) + j)
    }

    /// F at `point` (up to the positive factor of [`Quadric::coefficients`]).
    pub fn value(&self, point: Vec3) -> f64 {
        evaluate(&self.local, point.as_dvec3() - self.reference)
    }

    /// Strictly inside: F < 0.
    pub fn contains(&self, point: Vec3) -> bool {
        self.value(point) < 0.0
    }

    /// F along the ray's line, solved from the ray point nearest the reference point: a far ray's
    /// quadratic would otherwise have terms of size distance^2 whose difference is the answer.
    /// Returns that point's distance along the ray and F(s) in terms of the offset s from it.
    #[inline(always)]
    fn along_line(&self, ray: &Ray) -> (f64, AlongLine) {
        let k = &self.local;
        let v = ray.direction.as_dvec3();
        let origin = ray.origin.as_dvec3() - self.reference;
        let shift = -origin.dot(v) / v.length_squared();
        let o = origin + v * shift;
        let sv = times_s(k, v);
        let a = v.dot(sv);
        let b = 2.0 * o.dot(sv) + (k[6] * v.x + k[7] * v.y + k[8] * v.z);
        let c = evaluate(k, o);
        let along = if a.abs() <= NEGLIGIBLE * abs_form(k, v.abs(), v.abs()) {
            // Linear along the ray (a paraboloid along its axis, a plane, a ray parallel to a
            // cone's generator); constant when F does not change along the ray (a cylinder along
            // its axis, a line lying in the surface).
            let b_bound = 2.0 * abs_form(k, o.abs(), v.abs())
                + (k[6].abs() * v.x.abs() + k[7].abs() * v.y.abs() + k[8].abs() * v.z.abs());
            if b.abs() <= NEGLIGIBLE * b_bound {
                AlongLine::Constant { c }
            } else {
                AlongLine::Linear { b, c }
            }
        } else {
            AlongLine::Quadratic { a, b, c }
        };
        (shift, along)
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let (shift, along) = self.along_line(ray);
        let roots = match along {
            AlongLine::Constant { .. } => return None,
            AlongLine::Linear { b, c } => (-c / b, -c / b),
            AlongLine::Quadratic { a, b, c } => solve_quadratic_f64(a, b, c)?,
        };
        for local in [roots.0, roots.1] {
            let t = (shift + local) as f32;
            if t > ray.t_min && t < ray.t_max {
                return Some(LocalHit::at(t));
            }
        }
        None
    }

    /// The solid F < 0 along the ray's line (CSG): one span between the roots, the two half-lines
    /// outside them (a hyperboloid, a cone's two nappes), a half-line (a paraboloid along its
    /// axis, a plane), the whole line or nothing. Unbounded ends are infinite.
    #[inline]
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) {
        out.begin(ray);
        let (shift, along) = self.along_line(ray);
        let at = |s: f64| Boundary::at((shift + s) as f32, leaf);
        let (minus, plus) = (
            Boundary::at(f32::NEG_INFINITY, leaf),
            Boundary::at(f32::INFINITY, leaf),
        );
        match along {
            AlongLine::Constant { c } => {
                if c < 0.0 {
                    out.push(minus, plus);
                }
            }
            AlongLine::Linear { b, c } => {
                let root = -c / b;
                if b > 0.0 {
                    out.push(minus, at(root));
                } else {
                    out.push(at(root), plus);
                }
            }
            AlongLine::Quadratic { a, b, c } => match solve_quadratic_f64(a, b, c) {
                Some((s0, s1)) if a > 0.0 => out.push(at(s0), at(s1)),
                Some((s0, s1)) => {
                    out.push(minus, at(s0));
                    out.push(at(s1), plus);
                }
                // No real roots: F keeps the sign of a everywhere.
                None if a < 0.0 => out.push(minus, plus),
                None => {}
            },
        }
    }

    #[inline(always)]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    /// Normal: the normalised gradient (toward increasing F); at a singular point (a cone's apex)
    /// it faces the incoming ray. uv: longitude and colatitude in [0, 1] of the direction from the
    /// reference point, as for [`crate::shape::Sphere`] (the same uv for sphere coefficients,
    /// meaningful for ellipsoids, only a continuous labelling for other quadrics).
    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let point = ray.at(hit.t);
        let k = &self.local;
        let x =
            ray.origin.as_dvec3() - self.reference + ray.direction.as_dvec3() * f64::from(hit.t);
        let gradient = 2.0 * times_s(k, x) + DVec3::new(k[6], k[7], k[8]);
        let normal = gradient
            .try_normalize()
            .map(|n| n.as_vec3())
            .unwrap_or(-ray.direction);
        let direction = x.normalize_or(DVec3::Z);
        let uv = Vec2::new(
            (0.5 + direction.y.atan2(direction.x) / (2.0 * PI)) as f32,
            (direction.z.clamp(-1.0, 1.0).acos() / PI) as f32,
        );
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv,
        }
    }

    /// Unbounded in general.
    pub fn bounds(&self) -> Aabb {
        Aabb::new(Vec3::splat(f32::NEG_INFINITY), Vec3::splat(f32::INFINITY))
    }
}

/// F along a ray's line as a function of the offset s from a point on it.
enum AlongLine {
    Quadratic {
        a: f64,
        b: f64,
        c: f64,
    },
    /// b s + c with b not negligible.
    Linear {
        b: f64,
        c: f64,
    },
    Constant {
        c: f64,
    },
}

/// (S, g, J) from [A, ..., J].
fn split(k: &[f64; 10]) -> (DMat3, DVec3, f64) {
    let s = DMat3::from_cols(
        DVec3::new(k[0], 0.5 * k[3], 0.5 * k[4]),
        DVec3::new(0.5 * k[3], k[1], 0.5 * k[5]),
        DVec3::new(0.5 * k[4], 0.5 * k[5], k[2]),
    );
    (s, DVec3::new(k[6], k[7], k[8]), k[9])
}

/// [A, ..., J] from (S, g, J); S is symmetrised.
fn join(s: DMat3, g: DVec3, j: f64) -> [f64; 10] {
    [
        s.x_axis.x,
        s.y_axis.y,
        s.z_axis.z,
        s.y_axis.x + s.x_axis.y,
        s.z_axis.x + s.x_axis.z,
        s.z_axis.y + s.y_axis.z,
        g.x,
        g.y,
        g.z,
        j,
    ]
}

/// S x from the coefficient array.
#[inline(always)]
fn times_s(k: &[f64; 10], x: DVec3) -> DVec3 {
    DVec3::new(
        k[0] * x.x + 0.5 * (k[3] * x.y + k[4] * x.z),
        k[1] * x.y + 0.5 * (k[3] * x.x + k[5] * x.z),
        k[2] * x.z + 0.5 * (k[4] * x.x + k[5] * x.y),
    )
}

/// |x|^T |S| |y|: a bound on the magnitude of the terms that make up x^T S y.
#[inline(always)]
fn abs_form(k: &[f64; 10], x: DVec3, y: DVec3) -> f64 {
    let s = DVec3::new(
        k[0].abs() * y.x + 0.5 * (k[3].abs() * y.y + k[4].abs() * y.z),
        k[1].abs() * y.y + 0.5 * (k[3].abs() * y.x + k[5].abs() * y.z),
        k[2].abs() * y.z + 0.5 * (k[4].abs() * y.x + k[5].abs() * y.y),
    );
    x.dot(s)
}

#[inline(always)]
fn evaluate(k: &[f64; 10], x: DVec3) -> f64 {
    x.dot(times_s(k, x)) + k[6] * x.x + k[7] * x.y + k[8] * x.z + k[9]
}

/// Both roots of a t^2 + b t + c = 0 (a != 0), ascending, without cancellation.
#[inline(always)]
fn solve_quadratic_f64(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    let discriminant = b * b - 4.0 * a * c;
    if !(discriminant >= 0.0) {
        return None;
    }
    let q = -0.5 * (b + discriminant.sqrt().copysign(b));
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// A point near the surface's region to expand about: the centre (S r = -g/2) on the range of S,
/// moved along the null space of S to where F = 0 when g has a component there (the vertex of a
/// paraboloid, the foot point of a plane).
fn reference_point(s: DMat3, g: DVec3, j: f64) -> DVec3 {
    let (values, vectors) = symmetric_eigen(s);
    let largest = values.iter().fold(0.0f64, |m, l| m.max(l.abs()));
    let mut centre = DVec3::ZERO;
    let mut g_null = DVec3::ZERO;
    for (&value, &vector) in values.iter().zip(vectors.iter()) {
        let along = vector.dot(g);
        if value.abs() > SINGULAR * largest {
            centre -= vector * (along / (2.0 * value));
        } else {
            g_null += vector * along;
        }
    }
    let slope = g_null.length();
    if slope > SINGULAR * g.length() {
        // Along the null direction n, F(centre + s n) = F(centre) + s |g_null| (+ s^2 n.S n ~ 0).
        let value = centre.dot(s * centre) + g.dot(centre) + j;
        let moved = centre - g_null * (value / (slope * slope));
        if moved.is_finite() {
            return moved;
        }
    }
    centre
}

/// Eigenvalues and unit eigenvectors of a symmetric 3x3 matrix, by cyclic Jacobi rotations.
fn symmetric_eigen(m: DMat3) -> ([f64; 3], [DVec3; 3]) {
    let mut a = m.to_cols_array_2d();
    let mut v = DMat3::IDENTITY.to_cols_array_2d();
    for _sweep in 0..50 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        let diagonal = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if !(off > 1e-32 * diagonal) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // The rotation in the (p, q) plane that zeroes a[p][q] (Numerical Recipes 11.1).
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = 1.0f64.copysign(theta) / (theta.abs() + (theta * theta + 1.0).sqrt());
            let cos = 1.0 / (t * t + 1.0).sqrt();
            let sin = t * cos;
            let mut rotation = DMat3::IDENTITY.to_cols_array_2d();
            rotation[p][p] = cos;
            rotation[q][q] = cos;
            rotation[q][p] = sin; // column q, row p
            rotation[p][q] = -sin; // column p, row q
            let r = DMat3::from_cols_array_2d(&rotation);
            let rotated = r.transpose() * DMat3::from_cols_array_2d(&a) * r;
            a = rotated.to_cols_array_2d();
            // Clean the rounding residue of the zeroed entry so the matrix stays symmetric.
            a[p][q] = 0.0;
            a[q][p] = 0.0;
            v = (DMat3::from_cols_array_2d(&v) * r).to_cols_array_2d();
        }
    }
    (
        [a[0][0], a[1][1], a[2][2]],
        [
            DVec3::from_array(v[0]),
            DVec3::from_array(v[1]),
            DVec3::from_array(v[2]),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;
    use crate::shape::Sphere;
    use glam::Quat;

    const SPHERE: [f32; 10] = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0];

    fn quadric(k: [f32; 10]) -> Quadric {
        Quadric::new(k).unwrap()
    }

    fn hit_t(q: &Quadric, origin: Vec3, direction: Vec3) -> Option<f32> {
        q.intersect(&Ray::new(origin, direction.normalize()))
            .map(|h| h.t)
    }

    fn assert_close(actual: Option<f32>, expected: f32, tolerance: f32) {
        let actual = actual.unwrap_or(f32::NAN);
        assert!(
            (actual - expected).abs() < tolerance,
            "{actual} vs {expected}"
        );
    }

    /// F from the coefficients as given, independent of the stored representation.
    fn world_value(k: &[f32; 10], p: DVec3) -> f64 {
        let k = k.map(f64::from);
        k[0] * p.x * p.x
            + k[1] * p.y * p.y
            + k[2] * p.z * p.z
            + k[3] * p.x * p.y
            + k[4] * p.x * p.z
            + k[5] * p.y * p.z
            + k[6] * p.x
            + k[7] * p.y
            + k[8] * p.z
            + k[9]
    }

    fn world_gradient(k: &[f32; 10], p: DVec3) -> DVec3 {
        let k = k.map(f64::from);
        DVec3::new(
            2.0 * k[0] * p.x + k[3] * p.y + k[4] * p.z + k[6],
            2.0 * k[1] * p.y + k[3] * p.x + k[5] * p.z + k[7],
            2.0 * k[2] * p.z + k[4] * p.x + k[5] * p.y + k[8],
        )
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

    /// Distance from the surface estimated as |F| / |grad F|, for hit checks.
    fn surface_distance(k: &[f32; 10], p: DVec3) -> f64 {
        world_value(k, p).abs() / world_gradient(k, p).length().max(1e-12)
    }

    #[test]
    fn rejects_constant_and_non_finite_coefficients() {
        assert!(Quadric::new([0.0; 10]).is_none());
        assert!(Quadric::new([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5.0]).is_none());
        let mut k = SPHERE;
        k[4] = f32::NAN;
        assert!(Quadric::new(k).is_none());
        k[4] = f32::INFINITY;
        assert!(Quadric::new(k).is_none());
        assert!(Quadric::new(SPHERE).is_some());
        // A plane has only first-order terms and is valid.
        assert!(Quadric::new([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]).is_some());
    }

    #[test]
    fn coefficients_round_trip_up_to_a_positive_factor() {
        let k = [0.5, -1.0, 2.0, 0.3, -0.2, 0.7, 1.5, -2.5, 0.25, -3.0];
        let back = quadric(k).coefficients();
        let factor = back[1] / f64::from(k[1]);
        assert!(factor > 0.0);
        for (b, &given) in back.iter().zip(k.iter()) {
            assert!(
                (b - factor * f64::from(given)).abs() < 1e-6 * factor,
                "{back:?}"
            );
        }
    }

    #[test]
    fn reference_point_is_centre_vertex_or_foot_point() {
        let reference = |k: [f32; 10]| {
            let (s, g, j) = split(&k.map(f64::from));
            reference_point(s, g, j)
        };
        // Sphere about (1, -2, 3): G = -2 cx etc.
        let r = reference([1.0, 1.0, 1.0, 0.0, 0.0, 0.0, -2.0, 4.0, -6.0, 13.0]);
        assert!((r - DVec3::new(1.0, -2.0, 3.0)).length() < 1e-9, "{r}");
        // z = (x - 3)^2 + (y + 1)^2 + 5 expands to x^2 + y^2 - 6x + 2y - z + 15: vertex (3,-1,5).
        let r = reference([1.0, 1.0, 0.0, 0.0, 0.0, 0.0, -6.0, 2.0, -1.0, 15.0]);
        assert!((r - DVec3::new(3.0, -1.0, 5.0)).length() < 1e-9, "{r}");
        // Plane x + y + z = 3: the point nearest the origin is (1, 1, 1).
        let r = reference([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, -3.0]);
        assert!((r - DVec3::ONE).length() < 1e-9, "{r}");
        // Cylinder (x - 2)^2 + y^2 = 1 along z: a point of its axis.
        let r = reference([1.0, 1.0, 0.0, 0.0, 0.0, 0.0, -4.0, 0.0, 0.0, 3.0]);
        assert!((r - DVec3::new(2.0, 0.0, 0.0)).length() < 1e-9, "{r}");
    }

    #[test]
    fn symmetric_eigen_decomposes_random_matrices() {
        let mut rng = Rng::new(3, 0);
        for _ in 0..200 {
            let k = [(); 6].map(|_| f64::from(rng.next_f32()) * 4.0 - 2.0);
            let (s, _, _) = split(&[k[0], k[1], k[2], k[3], k[4], k[5], 0.0, 0.0, 0.0, 0.0]);
            let (values, vectors) = symmetric_eigen(s);
            for i in 0..3 {
                assert!((vectors[i].length() - 1.0).abs() < 1e-12);
                assert!((s * vectors[i] - vectors[i] * values[i]).length() < 1e-10);
                for j in 0..i {
                    assert!(vectors[i].dot(vectors[j]).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn sphere_hit_miss_inside_behind_and_range() {
        let q = quadric(SPHERE);
        // From z = -5 the unit sphere is met at z = -1.
        assert_close(hit_t(&q, Vec3::new(0.0, 0.0, -5.0), Vec3::Z), 4.0, 1e-6);
        assert!(hit_t(&q, Vec3::new(0.0, 2.0, -5.0), Vec3::Z).is_none());
        // From the centre the wall is one unit away.
        assert_close(hit_t(&q, Vec3::ZERO, Vec3::Y), 1.0, 1e-6);
        // Behind the ray.
        assert!(hit_t(&q, Vec3::new(0.0, 0.0, 5.0), Vec3::Z).is_none());
        // t_max before the near wall, t_min past it: the far wall at t = 6.
        let ray = Ray::with_range(Vec3::new(0.0, 0.0, -5.0), Vec3::Z, 0.0, 3.9);
        assert!(q.intersect(&ray).is_none());
        let ray = Ray::with_range(Vec3::new(0.0, 0.0, -5.0), Vec3::Z, 4.5, 10.0);
        assert_close(q.intersect(&ray).map(|h| h.t), 6.0, 1e-5);
        // Starting on the surface going in: the far side, 2 away; going out: nothing.
        assert_close(hit_t(&q, Vec3::new(0.0, 0.0, -1.0), Vec3::Z), 2.0, 1e-6);
        let leave = Ray::with_range(Vec3::new(0.0, 0.0, -1.0), -Vec3::Z, 1e-4, f32::INFINITY);
        assert!(q.intersect(&leave).is_none());
        // Outward normal at the entry point (0, 0, -1) and the sphere's uv there.
        let ray = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        let hit = q.intersect(&ray).unwrap();
        let s = q.surface(&ray, &hit);
        assert!((s.geometric_normal - -Vec3::Z).length() < 1e-6);
        assert!(
            (s.uv.y - 1.0).abs() < 1e-6,
            "colatitude pi at the south pole"
        );
        assert!(q.contains(Vec3::new(0.5, 0.0, 0.0)) && !q.contains(Vec3::new(1.5, 0.0, 0.0)));
    }

    #[test]
    fn ellipsoid_semi_axes() {
        // x^2/4 + y^2 + z^2/9 = 1: semi-axes 2, 1, 3.
        let q = quadric([0.25, 1.0, 1.0 / 9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        assert_close(hit_t(&q, Vec3::new(-5.0, 0.0, 0.0), Vec3::X), 3.0, 1e-5);
        assert_close(hit_t(&q, Vec3::new(0.0, -5.0, 0.0), Vec3::Y), 4.0, 1e-5);
        assert_close(hit_t(&q, Vec3::new(0.0, 0.0, -5.0), Vec3::Z), 2.0, 1e-5);
        assert!(hit_t(&q, Vec3::new(-5.0, 1.01, 0.0), Vec3::X).is_none());
        // At (2, 0, 0) the gradient (x/2, 2y, 2z/9) points along +x.
        let ray = Ray::new(Vec3::new(5.0, 0.0, 0.0), -Vec3::X);
        let s = q.surface(&ray, &q.intersect(&ray).unwrap());
        assert!((s.geometric_normal - Vec3::X).length() < 1e-6);
        assert!((s.point - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5);
        // uv is the angle from the centre: (2, 0, 0) is on the equator at longitude 0.
        assert!((s.uv - Vec2::new(0.5, 0.5)).length() < 1e-6, "{}", s.uv);
    }

    #[test]
    fn cylinder_parallel_rays_never_meet_the_wall() {
        // x^2 + y^2 = 1, infinite along z.
        let q = quadric([1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        assert_close(hit_t(&q, Vec3::new(-5.0, 0.0, 7.0), Vec3::X), 4.0, 1e-5);
        // Along the axis inside (F = -1 along the ray) and outside: a = b = 0, no root.
        assert!(hit_t(&q, Vec3::new(0.0, 0.0, -5.0), Vec3::Z).is_none());
        assert!(hit_t(&q, Vec3::new(3.0, 0.0, -5.0), Vec3::Z).is_none());
        // At 45 degrees to the axis from the axis: the wall is sqrt(2) away.
        assert_close(
            hit_t(&q, Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0)),
            2f32.sqrt(),
            1e-5,
        );
        // Normal at (-1, 0, 7) is -x, horizontal.
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 7.0), Vec3::X);
        let s = q.surface(&ray, &q.intersect(&ray).unwrap());
        assert!((s.geometric_normal - -Vec3::X).length() < 1e-6);
    }

    #[test]
    fn double_cone_both_nappes_and_apex() {
        // x^2 + y^2 - z^2 = 0.
        let q = quadric([1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        // At height +-2 the radius is 2: both nappes are part of it.
        assert_close(hit_t(&q, Vec3::new(-5.0, 0.0, 2.0), Vec3::X), 3.0, 1e-5);
        assert_close(hit_t(&q, Vec3::new(-5.0, 0.0, -2.0), Vec3::X), 3.0, 1e-5);
        // Parallel to the axis at x = 1: F = 1 - z^2, crossing at z = -1 then z = 1.
        assert_close(hit_t(&q, Vec3::new(1.0, 0.0, -5.0), Vec3::Z), 4.0, 1e-5);
        let ray = Ray::with_range(Vec3::new(1.0, 0.0, -5.0), Vec3::Z, 4.5, f32::INFINITY);
        assert_close(q.intersect(&ray).map(|h| h.t), 6.0, 1e-5);
        // Down the axis: F = -z^2 touches zero only at the apex (double root at t = 5).
        let ray = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        let hit = q.intersect(&ray).unwrap();
        assert!((hit.t - 5.0).abs() < 1e-5, "{}", hit.t);
        // No gradient at the apex: the normal faces the ray.
        let s = q.surface(&ray, &hit);
        assert_eq!(s.geometric_normal, -Vec3::Z);
        // Normal at (-2, 0, 2): gradient (2x, 2y, -2z) = (-4, 0, -4).
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 2.0), Vec3::X);
        let s = q.surface(&ray, &q.intersect(&ray).unwrap());
        let expected = Vec3::new(-1.0, 0.0, -1.0).normalize();
        assert!((s.geometric_normal - expected).length() < 1e-5);
    }

    #[test]
    fn hyperboloids_of_one_and_two_sheets() {
        // One sheet: x^2 + y^2 - z^2 = 1, waist radius 1, radius sqrt(1 + z^2).
        let one = quadric([1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        assert_close(hit_t(&one, Vec3::new(-5.0, 0.0, 0.0), Vec3::X), 4.0, 1e-5);
        assert_close(
            hit_t(&one, Vec3::new(-5.0, 0.0, 2.0), Vec3::X),
            5.0 - 5f32.sqrt(),
            1e-5,
        );
        // Inside along the axis F = -1 - z^2 < 0 throughout: no hit.
        assert!(hit_t(&one, Vec3::new(0.0, 0.0, -5.0), Vec3::Z).is_none());
        // Along z at x = 2: F = 3 - z^2, first crossing z = -sqrt(3).
        assert_close(
            hit_t(&one, Vec3::new(2.0, 0.0, -5.0), Vec3::Z),
            5.0 - 3f32.sqrt(),
            1e-5,
        );
        // Two sheets: x^2 + y^2 - z^2 + 1 = 0, inside where z^2 > 1 + x^2 + y^2.
        let two = quadric([1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        // From inside the lower sheet up the axis: leave at z = -1, enter again at z = 1.
        assert_close(hit_t(&two, Vec3::new(0.0, 0.0, -5.0), Vec3::Z), 4.0, 1e-5);
        let ray = Ray::with_range(Vec3::new(0.0, 0.0, -5.0), Vec3::Z, 4.5, f32::INFINITY);
        assert_close(two.intersect(&ray).map(|h| h.t), 6.0, 1e-5);
        // Between the sheets (z = 0) F = x^2 + 1 > 0: miss. At z = 2, x^2 = 3.
        assert!(hit_t(&two, Vec3::new(-5.0, 0.0, 0.0), Vec3::X).is_none());
        assert_close(
            hit_t(&two, Vec3::new(-5.0, 0.0, 2.0), Vec3::X),
            5.0 - 3f32.sqrt(),
            1e-5,
        );
        assert!(two.contains(Vec3::new(0.0, 0.0, 3.0)) && !two.contains(Vec3::ZERO));
        // The normal at the lower sheet's vertex (0, 0, -1): gradient (0, 0, -2z) = (0, 0, 2),
        // toward F > 0, the gap between the sheets.
        let ray = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        let s = two.surface(&ray, &two.intersect(&ray).unwrap());
        assert!((s.geometric_normal - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn paraboloid_along_its_axis_is_the_linear_case() {
        // z = x^2 + y^2, F = x^2 + y^2 - z; along z the ray equation has a = 0.
        let q = quadric([1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0]);
        assert_close(hit_t(&q, Vec3::new(0.0, 0.0, -5.0), Vec3::Z), 5.0, 1e-6);
        // Off axis at x = 0.5 the surface is at z = 0.25.
        assert_close(hit_t(&q, Vec3::new(0.5, 0.0, -5.0), Vec3::Z), 5.25, 1e-6);
        // Inside, going up the open end: never meets it. Going down: the vertex.
        assert!(hit_t(&q, Vec3::new(0.0, 0.0, 1.0), Vec3::Z).is_none());
        assert_close(hit_t(&q, Vec3::new(0.0, 0.0, 1.0), -Vec3::Z), 1.0, 1e-6);
        // Across at z = 4: x = -2.
        assert_close(hit_t(&q, Vec3::new(-5.0, 0.0, 4.0), Vec3::X), 3.0, 1e-5);
        // The normal at the vertex points down, out of the bowl.
        let ray = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        let s = q.surface(&ray, &q.intersect(&ray).unwrap());
        assert!((s.geometric_normal - -Vec3::Z).length() < 1e-6);
        assert!(q.contains(Vec3::new(0.0, 0.0, 1.0)) && !q.contains(Vec3::new(0.0, 0.0, -1.0)));
    }

    #[test]
    fn hyperbolic_paraboloid_saddle() {
        // z = x^2 - y^2, F = x^2 - y^2 - z.
        let q = quadric([1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0]);
        // Vertical ray at (1, 2): the saddle is at z = 1 - 4 = -3, linear case.
        assert_close(hit_t(&q, Vec3::new(1.0, 2.0, -10.0), Vec3::Z), 7.0, 1e-5);
        // Along x at z = 1: x^2 = 1, first at x = -1.
        assert_close(hit_t(&q, Vec3::new(-5.0, 0.0, 1.0), Vec3::X), 4.0, 1e-5);
        // Along y at z = -4: y^2 = 4, first at y = -2.
        assert_close(hit_t(&q, Vec3::new(0.0, -5.0, -4.0), Vec3::Y), 3.0, 1e-5);
        // Along x at z = -1 (with y = 0): x^2 = -1, no hit.
        assert!(hit_t(&q, Vec3::new(-5.0, 0.0, -1.0), Vec3::X).is_none());
        // Along the line x = y, z = 0, which lies in the surface: F = 0 throughout, no hit.
        assert!(hit_t(&q, Vec3::new(-5.0, -5.0, 0.0), Vec3::new(1.0, 1.0, 0.0)).is_none());
    }

    #[test]
    fn plane_written_as_a_quadric() {
        // 2x - 4 = 0: the plane x = 2, normal +x (F increases with x).
        let q = quadric([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, -4.0]);
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        let hit = q.intersect(&ray).unwrap();
        assert!((hit.t - 2.0).abs() < 1e-6);
        assert!((q.surface(&ray, &hit).geometric_normal - Vec3::X).length() < 1e-6);
        assert_close(hit_t(&q, Vec3::new(5.0, 1.0, 1.0), -Vec3::X), 3.0, 1e-6);
        assert!(hit_t(&q, Vec3::ZERO, Vec3::Y).is_none(), "parallel");
        assert!(hit_t(&q, Vec3::ZERO, -Vec3::X).is_none(), "behind");
        // x + y + z = 3 along the diagonal from the origin: distance sqrt(3).
        let q = quadric([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, -3.0]);
        assert_close(hit_t(&q, Vec3::ZERO, Vec3::ONE), 3f32.sqrt(), 1e-6);
    }

    /// Checks a hit against the coefficients: on the surface, unit normal along the gradient.
    fn check_hit(k: &[f32; 10], q: &Quadric, ray: &Ray, hit: &LocalHit) {
        let p = ray.origin.as_dvec3() + ray.direction.as_dvec3() * f64::from(hit.t);
        let scale = 1.0 + p.length();
        assert!(
            surface_distance(k, p) < 1e-5 * scale,
            "{k:?}: off the surface by {}",
            surface_distance(k, p)
        );
        let s = q.surface(ray, hit);
        assert!((s.geometric_normal.length() - 1.0).abs() < 1e-5);
        let gradient = world_gradient(k, p);
        if gradient.length() > 1e-3 {
            let along = s.geometric_normal.as_dvec3().dot(gradient.normalize());
            assert!(along > 1.0 - 1e-5, "{k:?}: normal off the gradient {along}");
        }
    }

    #[test]
    fn random_rays_agree_with_a_marching_oracle() {
        let shapes: [[f32; 10]; 10] = [
            [1.0, 1.0, 1.0, 0.0, 0.0, 0.0, -0.6, 0.4, -0.2, -1.5],
            [0.25, 1.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0],
            [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0],
            [1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0],
            [1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0],
            [1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3, -0.5, 0.8, 0.2],
            // Cross terms and a shifted centre: a tilted ellipsoid-ish quadric.
            [1.0, 0.8, 0.6, 0.5, -0.3, 0.2, 0.4, -0.7, 0.3, -1.2],
        ];
        let mut rng = Rng::new(11, 0);
        let far = 12.0;
        for k in &shapes {
            let q = quadric(*k);
            let (mut hits, mut grazes) = (0, 0);
            for _ in 0..600 {
                let origin = random_in_box(&mut rng, Vec3::splat(-4.0), Vec3::splat(4.0));
                let target = random_in_box(&mut rng, Vec3::splat(-2.0), Vec3::splat(2.0));
                let ray = Ray::with_range(origin, (target - origin).normalize(), 0.0, far);
                let hit = q.intersect(&ray);
                let along =
                    |t: f64| world_value(k, ray.origin.as_dvec3() + ray.direction.as_dvec3() * t);
                let oracle = first_crossing(along, 0.0, f64::from(far), 2400);
                match (hit, oracle) {
                    (Some(hit), Some(expected)) => {
                        hits += 1;
                        check_hit(k, &q, &ray, &hit);
                        let t = f64::from(hit.t);
                        // Earlier is allowed only for a root pair inside one grid step.
                        if (t - expected).abs() > 1e-4 * (1.0 + expected) {
                            assert!(t < expected, "{k:?}: {t} vs oracle {expected}");
                            grazes += 1;
                        }
                    }
                    (Some(hit), None) => {
                        // A tangent touch or a root pair between grid points.
                        check_hit(k, &q, &ray, &hit);
                        grazes += 1;
                    }
                    (None, Some(expected)) => {
                        panic!("{k:?}: missed the crossing at {expected} of {ray:?}")
                    }
                    (None, None) => {}
                }
            }
            assert!(hits > 100, "{k:?}: {hits}");
            assert!(grazes <= 3, "{k:?}: {grazes} unexplained hits");
        }
    }

    #[test]
    fn sphere_coefficients_match_the_sphere_primitive() {
        let mut rng = Rng::new(17, 0);
        let (mut hits, mut grazes) = (0, 0);
        for _ in 0..3000 {
            let center = random_in_box(&mut rng, Vec3::splat(-3.0), Vec3::splat(3.0));
            let radius = 0.2 + 1.8 * rng.next_f32();
            let sphere = Sphere::new(center, radius);
            let c = center;
            let q = quadric([
                1.0,
                1.0,
                1.0,
                0.0,
                0.0,
                0.0,
                -2.0 * c.x,
                -2.0 * c.y,
                -2.0 * c.z,
                c.length_squared() - radius * radius,
            ]);
            let origin = random_in_box(&mut rng, Vec3::splat(-6.0), Vec3::splat(6.0));
            let target = c + random_unit(&mut rng) * radius * 1.2 * rng.next_f32();
            let ray = Ray::new(origin, (target - origin).normalize());
            match (q.intersect(&ray), sphere.intersect(&ray)) {
                (Some(a), Some(b)) => {
                    hits += 1;
                    assert!((a.t - b.t).abs() < 2e-4 * (1.0 + b.t), "{} vs {}", a.t, b.t);
                    let (sa, sb) = (q.surface(&ray, &a), sphere.surface(&ray, &b));
                    assert!((sa.geometric_normal - sb.geometric_normal).length() < 1e-3);
                    assert!((sa.uv - sb.uv).length() < 1e-3 || (sa.uv.x - sb.uv.x).abs() > 0.99);
                }
                (None, None) => {}
                _ => {
                    // Only a ray grazing the sphere (distance from the centre ~ radius) may differ.
                    let along = (c - ray.origin).dot(ray.direction);
                    let distance = (c - ray.origin - ray.direction * along).length();
                    assert!((distance - radius).abs() < 1e-4 * (1.0 + c.length()));
                    grazes += 1;
                }
            }
        }
        assert!(hits > 1000, "{hits}");
        assert!(grazes < 5, "{grazes}");
    }

    fn random_transform(rng: &mut Rng) -> Affine3A {
        let rotation = Quat::from_axis_angle(random_unit(rng), 6.0 * rng.next_f32());
        let scale = Vec3::new(
            0.3 + 1.7 * rng.next_f32(),
            0.3 + 1.7 * rng.next_f32(),
            0.3 + 1.7 * rng.next_f32(),
        );
        let shear = Affine3A::from_mat3(Mat3::from_cols(
            Vec3::X,
            Vec3::new(0.4 * rng.next_f32() - 0.2, 1.0, 0.0),
            Vec3::new(0.0, 0.4 * rng.next_f32() - 0.2, 1.0),
        ));
        let translation = random_in_box(rng, Vec3::splat(-5.0), Vec3::splat(5.0));
        Affine3A::from_scale_rotation_translation(scale, rotation, translation) * shear
    }

    #[test]
    fn transformed_quadric_is_the_original_at_inverse_transformed_points() {
        let mut rng = Rng::new(23, 0);
        let k = [1.0, 0.8, -0.6, 0.5, -0.3, 0.2, 0.4, -0.7, 0.3, -1.2];
        let q = quadric(k);
        for _ in 0..50 {
            let m = random_transform(&mut rng);
            // The oracle inverts in f64 so its own rounding stays below the tolerance.
            let inverse = glam::DAffine3::from_mat3_translation(
                Mat3::from(m.matrix3).as_dmat3(),
                m.translation.as_dvec3(),
            )
            .inverse();
            let world = q.transformed(&m).unwrap();
            let points = [(); 50].map(|_| {
                let p = random_in_box(&mut rng, Vec3::splat(-8.0), Vec3::splat(8.0));
                (p, inverse.transform_point3(p.as_dvec3()))
            });
            // F' = factor * F(M^-1 p) with one positive factor for all points, taken where F is
            // largest; compared with a tolerance on the size of F's terms (f32 coefficients).
            let (p, x) = points
                .iter()
                .max_by(|a, b| {
                    let (fa, fb) = (world_value(&k, a.1).abs(), world_value(&k, b.1).abs());
                    fa.total_cmp(&fb)
                })
                .copied()
                .unwrap();
            let factor = world.value(p) / world_value(&k, x);
            assert!(factor > 0.0);
            for (p, x) in points {
                let expected = world_value(&k, x);
                let terms = 1.0 + x.length_squared();
                assert!(
                    (world.value(p) / factor - expected).abs() < 1e-5 * terms,
                    "{} vs {expected}",
                    world.value(p) / factor
                );
            }
        }
        // Singular matrices have no world-space quadric.
        let flat = Affine3A::from_scale(Vec3::new(1.0, 0.0, 1.0));
        assert!(q.transformed(&flat).is_none());
        let nan = Affine3A::from_translation(Vec3::new(f32::NAN, 0.0, 0.0));
        assert!(q.transformed(&nan).is_none());
    }

    #[test]
    fn transformed_hits_equal_object_space_hits_of_the_inverse_ray() {
        let shapes: [[f32; 10]; 5] = [
            SPHERE,
            [1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0],
            [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0],
            [1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0],
            [1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ];
        let mut rng = Rng::new(29, 0);
        let (mut hits, mut grazes) = (0, 0);
        for k in &shapes {
            let q = quadric(*k);
            for _ in 0..400 {
                let m = random_transform(&mut rng);
                let world = q.transformed(&m).unwrap();
                let inverse = m.inverse();
                let origin = Vec3::from(m.translation)
                    + random_in_box(&mut rng, Vec3::splat(-5.0), Vec3::splat(5.0));
                let target = m.transform_point3(random_in_box(
                    &mut rng,
                    Vec3::splat(-1.5),
                    Vec3::splat(1.5),
                ));
                let direction = (target - origin).normalize();
                let world_ray = Ray::new(origin, direction);
                let object_direction = inverse.transform_vector3(direction);
                let stretch = object_direction.length();
                let object_ray =
                    Ray::new(inverse.transform_point3(origin), object_direction / stretch);
                match (world.intersect(&world_ray), q.intersect(&object_ray)) {
                    (Some(w), Some(o)) => {
                        hits += 1;
                        // Object-space distance is world distance times the stretch.
                        let expected = o.t / stretch;
                        assert!((w.t - expected).abs() < 1e-3 * (1.0 + expected), "{k:?}");
                        // Normals agree after transforming with the inverse transpose.
                        let n_object = q.surface(&object_ray, &o).geometric_normal;
                        let n_expected =
                            (Mat3::from(inverse.matrix3).transpose() * n_object).normalize();
                        let n_world = world.surface(&world_ray, &w).geometric_normal;
                        assert!(
                            (n_world - n_expected).length() < 1e-2,
                            "{n_world} {n_expected}"
                        );
                    }
                    (None, None) => {}
                    (Some(_), None) | (None, Some(_)) => grazes += 1,
                }
            }
        }
        assert!(hits > 800, "{hits}");
        assert!(grazes < 10, "{grazes}");
    }

    #[test]
    fn far_translated_sphere_keeps_its_radius() {
        // World coefficients of a unit sphere about c = (1e9, -1e9, 5e8) have J = |c|^2 - 1 =
        // 2.25e18 - 1, whose f64 spacing (256) is far above the radius^2 term: only the expansion
        // about the transformed centre keeps the sphere. Coordinates there are multiples of 64.
        let center = Vec3::new(1e9, -1e9, 5e8);
        let q = quadric(SPHERE)
            .transformed(&Affine3A::from_translation(center))
            .unwrap();
        let below = center + Vec3::new(0.0, 0.0, -128.0);
        assert_close(hit_t(&q, below, Vec3::Z), 127.0, 1e-3);
        assert!(hit_t(&q, below + Vec3::new(64.0, 0.0, 0.0), Vec3::Z).is_none());
        assert!(q.contains(center));
        assert!(!q.contains(center + Vec3::new(0.0, 0.0, 32.0)));
    }

    #[test]
    fn rotated_cylinder_seen_along_its_axis_shows_no_near_wall() {
        // The baked rotation must not leave rounding in the coefficients that curves the wall
        // into the line of sight: a ray along the axis (itself rounded to f32, about 1e-7 off)
        // meets the wall only beyond 1e6.
        let rotation = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        let m = Affine3A::from_rotation_translation(rotation, Vec3::new(3.0, -2.0, 1.0));
        let cylinder = quadric([1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        let q = cylinder.transformed(&m).unwrap();
        let axis = rotation * Vec3::Z;
        for offset in [
            Vec3::ZERO,
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        ] {
            for direction in [axis, -axis] {
                let origin = m.transform_point3(offset);
                let hit = hit_t(&q, origin, direction);
                assert!(hit.is_none_or(|t| t > 1e6), "{offset} {hit:?}");
            }
        }
        // Across the axis it is still a unit cylinder.
        let across = rotation * Vec3::X;
        let origin = m.transform_point3(Vec3::new(-5.0, 0.0, 2.0));
        assert_close(hit_t(&q, origin, across), 4.0, 1e-5);
    }

    #[test]
    fn rays_from_far_away_are_solved_without_cancellation() {
        // From 1e8 away the unshifted quadratic has b^2 = 4e16 whose f64 spacing (8) exceeds the
        // discriminant 4 (1 - x^2); from the point nearest the centre it is exact.
        let q = quadric(SPHERE);
        for i in 0..40 {
            let x = -1.2 + 2.4 * (i as f32 + 0.5) / 40.0;
            let hit = hit_t(&q, Vec3::new(x, 0.0, -1e8), Vec3::Z);
            if x.abs() < 0.99 {
                let expected = 1e8 - (1.0 - f64::from(x * x)).sqrt();
                assert!(hit.is_some(), "{x}");
                assert!((f64::from(hit.unwrap()) - expected).abs() < 16.0);
            } else if x.abs() > 1.01 {
                assert!(hit.is_none(), "{x}");
            }
        }
        // The same for a small sphere of radius 1e-2 far along the ray.
        let c = 1e5f32;
        let q = quadric([
            1.0,
            1.0,
            1.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            -2.0 * c,
            c * c - 1e-4,
        ]);
        let hit = hit_t(&q, Vec3::ZERO, Vec3::Z);
        assert_close(hit, 1e5 - 1e-2, 0.02);
    }

    #[test]
    fn occluded_and_bounds() {
        let q = quadric(SPHERE);
        assert!(q.occluded(&Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z)));
        assert!(!q.occluded(&Ray::with_range(
            Vec3::new(0.0, 0.0, -5.0),
            Vec3::Z,
            0.0,
            3.0
        )));
        assert!(!q.bounds().is_finite());
    }
}
