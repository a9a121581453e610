//! Truncated cone (a cylinder when both radii are equal) between two points, open (no end caps) as
//! NFF requires, or capped: a closed solid with a flat disc at each end of non-zero radius.
//! NFF: `c` then `bx by bz br` and `ax ay az ar`; both radii negative makes only the inside visible.
//! Scene: `cylinder: { base, top, radius, open: false }` (a cone with equal radii) and
//! `cone: { base, base_radius, apex, apex_radius, open: false }`; `open: false` builds the closed
//! solid with [`Cone::capped`], `open: true` the open side with [`Cone::new`].
//!
//! In the cone's frame (axis w from the base, height h) a point q at height z = (q - b) . w is on the
//! side when its distance from the axis equals r(z) = r_base + k z, with k = (r_apex - r_base) / h;
//! the caps are the discs z = 0, distance <= r_base and z = h, distance <= r_apex. The capped solid
//! is the slab 0 <= z <= h intersected with the inside of the side, distance <= r(z).
//!
//! [`LocalHit`]: u is the part hit (0 side, 1 base cap, 2 apex cap); v is z / h on the side.

use super::{solve_quadratic, Boundary, LocalHit, Spans, Surface};
use crate::geometry::{orthonormal_basis, Aabb, Ray};
use glam::{Vec2, Vec3, Vec3A};
use std::f32::consts::PI;

#[derive(Clone, Debug)]
pub struct Cone {
    pub base: Vec3,
    pub axis: Vec3,
    pub height: f32,
    pub base_radius: f32,
    pub apex_radius: f32,
    slope: f32,
    pub inside_only: bool,
    /// Closed by end caps (never together with `inside_only`).
    capped: bool,
}

/// The capped solid along a ray's line, solved from the ray point `shift` away from the origin
/// (height `oz` above the base there, climbing `dz` per unit): its two ends as (distance from that
/// point, part), entry first; the entry may be -inf and the exit +inf (parallel to the caps).
struct ClosedInterval {
    shift: f32,
    oz: f32,
    dz: f32,
    ends: [(f32, f32); 2],
}

/// A ray's line in a cone's frame, from the ray point `shift` along it nearest the cone's middle:
/// there the point is `oz` above the base and `ox` off the axis, and per unit of distance it
/// climbs `dz` and moves `dx` across; the radius there is `r0`, growing `r1` per unit. The
/// distance from the axis minus the radius, squared, is `a t^2 + b t + c` at `t` from that point.
struct LineInCone {
    shift: f32,
    oz: f32,
    dz: f32,
    ox: Vec3A,
    dx: Vec3A,
    r0: f32,
    r1: f32,
    a: f32,
    b: f32,
    c: f32,
}

/// The most pieces [`Cone::bvh_pieces`] splits a cone's BVH box into.
pub const MAX_PIECES: usize = 4;

/// The pieces' boxes must come to at most this share of the one box's area: a smaller saving
/// is not worth the references.
const PIECES_AREA: f32 = 0.75;

/// How far pieces' boxes reach past a cut, as a share of the cone's length split by the pieces.
const PIECES_OVERLAP: f32 = 1e-3;

/// Values of [`LocalHit::u`]: which part of the cone was hit.
const SIDE: f32 = 0.0;
const BASE_CAP: f32 = 1.0;
const APEX_CAP: f32 = 2.0;

impl Cone {
    /// None for a zero-length axis or two zero radii. Radii are used by magnitude; `inside_only`
    /// comes from the NFF sign convention (both negative).
    pub fn new(base: Vec3, base_radius: f32, apex: Vec3, apex_radius: f32) -> Option<Self> {
        let axis = apex - base;
        let height = axis.length();
        if !(height > 0.0) || !height.is_finite() {
            return None;
        }
        let (rb, ra) = (base_radius.abs(), apex_radius.abs());
        if !(rb > 0.0 || ra > 0.0) {
            return None;
        }
        Some(Cone {
            base,
            axis: axis / height,
            height,
            base_radius: rb,
            apex_radius: ra,
            slope: (ra - rb) / height,
            inside_only: base_radius < 0.0 && apex_radius < 0.0,
            capped: false,
        })
    }

    /// The closed solid: side plus a cap at each end whose radius is not zero (a pointed cone has
    /// one cap). None for negative or non-finite radii and where [`Cone::new`] gives None.
    pub fn capped(base: Vec3, base_radius: f32, apex: Vec3, apex_radius: f32) -> Option<Self> {
        let valid = |radius: f32| radius.is_finite() && radius >= 0.0;
        if !(valid(base_radius) && valid(apex_radius)) {
            return None;
        }
        let mut cone = Cone::new(base, base_radius, apex, apex_radius)?;
        cone.capped = true;
        Some(cone)
    }

    pub fn is_capped(&self) -> bool {
        self.capped
    }

    pub fn apex(&self) -> Vec3 {
        self.base + self.axis * self.height
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        if self.capped {
            return self.intersect_closed(ray);
        }
        self.intersect_open(ray)
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    /// The ray's line in the cone's frame (see [`LineInCone`]). Three-vectors in SIMD lanes:
    /// each lane does the scalar form's operations in its order, dot products included
    /// ((x + y) + z), so the values are those of `Vec3` arithmetic in fewer instructions.
    #[inline(always)]
    fn line(&self, ray: &Ray) -> LineInCone {
        let (w, base) = (Vec3A::from(self.axis), Vec3A::from(self.base));
        let (origin, direction) = (Vec3A::from(ray.origin), Vec3A::from(ray.direction));
        // Solve from the point of the ray nearest the cone's middle, not from the ray's origin:
        // for a thin cone seen from afar the quadratic's terms would otherwise cancel in f32.
        let middle = base + w * (0.5 * self.height);
        let shift = (middle - origin).dot(direction);
        let oc = origin + direction * shift - base;
        let oz = oc.dot(w);
        let dz = direction.dot(w);
        let ox = oc - w * oz;
        let dx = direction - w * dz;
        let r0 = self.base_radius + self.slope * oz;
        let r1 = self.slope * dz;
        LineInCone {
            shift,
            oz,
            dz,
            ox,
            dx,
            r0,
            r1,
            a: dx.dot(dx) - r1 * r1,
            b: 2.0 * (ox.dot(dx) - r0 * r1),
            c: ox.dot(ox) - r0 * r0,
        }
    }

    /// The NFF cone: side only.
    #[inline(always)]
    fn intersect_open(&self, ray: &Ray) -> Option<LocalHit> {
        let line = self.line(ray);
        let (t0, t1) = solve_quadratic(line.a, line.b, line.c)?;
        for local in [t0, t1] {
            let t = local + line.shift;
            if !(t > ray.t_min && t < ray.t_max) {
                continue;
            }
            let z = line.oz + local * line.dz;
            let radius = line.r0 + line.r1 * local;
            if !(0.0..=self.height).contains(&z) || radius < 0.0 {
                continue;
            }
            if self.inside_only {
                // Seen from inside when the direction leaves along the outward normal.
                let radial = line.ox + line.dx * local;
                if Vec3A::from(ray.direction).dot(radial) - self.slope * line.dz * radius <= 0.0 {
                    continue;
                }
            }
            return Some(LocalHit::new(t, 0.0, z / self.height));
        }
        None
    }

    /// The closed solid along the ray's line: its part inside the slab between the end planes,
    /// clipped to where it is inside the side; the ends of that one interval are the hits.
    /// Entering through a cap or the side is decided by which bound is later, so a ray across the
    /// rim between them cannot fall between two separate tests.
    #[inline(always)]
    fn closed_interval(&self, ray: &Ray) -> Option<ClosedInterval> {
        // Solved from the point of the ray nearest the middle, as in the open case.
        let LineInCone {
            shift,
            oz,
            dz,
            a,
            b,
            c,
            ..
        } = self.line(ray);
        let (mut enter, mut enter_part, mut exit, mut exit_part);
        if dz == 0.0 {
            // Parallel to the caps: inside the slab everywhere or nowhere.
            if !(0.0..=self.height).contains(&oz) {
                return None;
            }
            (enter, enter_part, exit, exit_part) = (f32::NEG_INFINITY, SIDE, f32::INFINITY, SIDE);
        } else {
            let to_base = -oz / dz;
            let to_apex = (self.height - oz) / dz;
            (enter, enter_part, exit, exit_part) = if dz > 0.0 {
                (to_base, BASE_CAP, to_apex, APEX_CAP)
            } else {
                (to_apex, APEX_CAP, to_base, BASE_CAP)
            };
        }
        // Inside the (double) cone where Q(t) = |radial|^2 - r(z)^2 = a t^2 + b t + c <= 0.
        // Same threshold as solve_quadratic: below it the far root lies far outside the slab.
        let linear = a == 0.0 || a.abs() < 1e-12 * (b.abs() + c.abs()).max(f32::MIN_POSITIVE);
        if linear {
            if b == 0.0 {
                if c > 0.0 {
                    return None; // parallel to the wall, outside it
                }
            } else {
                let root = -c / b;
                if b > 0.0 && root < exit {
                    (exit, exit_part) = (root, SIDE);
                } else if b < 0.0 && root > enter {
                    (enter, enter_part) = (root, SIDE);
                }
            }
        } else if a > 0.0 {
            // Inside between the roots.
            let (t0, t1) = solve_quadratic(a, b, c)?;
            if t0 > enter {
                (enter, enter_part) = (t0, SIDE);
            }
            if t1 < exit {
                (exit, exit_part) = (t1, SIDE);
            }
        } else if let Some((t0, t1)) = solve_quadratic(a, b, c) {
            // Steeper than the wall: inside before t0 and after t1, one piece in each nappe. Only
            // one nappe meets the slab (the other touches it at most at a pointed end), so keep
            // the longer piece. Without real roots the line is inside everywhere.
            let first = t0.min(exit) - enter;
            let second = exit - t1.max(enter);
            if first >= second {
                if t0 < exit {
                    (exit, exit_part) = (t0, SIDE);
                }
            } else if t1 > enter {
                (enter, enter_part) = (t1, SIDE);
            }
        }
        if !(enter <= exit) {
            return None;
        }
        Some(ClosedInterval {
            shift,
            oz,
            dz,
            ends: [(enter, enter_part), (exit, exit_part)],
        })
    }

    /// The [`LocalHit`] of one end of the interval: (distance from the shifted origin, part).
    #[inline(always)]
    fn end_hit(&self, interval: &ClosedInterval, (local, part): (f32, f32)) -> LocalHit {
        let v = if part == SIDE {
            ((interval.oz + local * interval.dz) / self.height).clamp(0.0, 1.0)
        } else {
            0.0
        };
        LocalHit::new(local + interval.shift, part, v)
    }

    fn intersect_closed(&self, ray: &Ray) -> Option<LocalHit> {
        let interval = self.closed_interval(ray)?;
        interval
            .ends
            .into_iter()
            .map(|end| self.end_hit(&interval, end))
            .find(|hit| hit.t > ray.t_min && hit.t < ray.t_max)
    }

    /// The capped solid's span along the ray's line (CSG), each end with the [`LocalHit`] data of
    /// [`Cone::intersect`]; false (no solid) for an open cone.
    #[inline]
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) -> bool {
        out.begin(ray);
        if !self.capped {
            return false;
        }
        if let Some(interval) = self.closed_interval(ray) {
            let [enter, exit] = interval.ends.map(|end| {
                let hit = self.end_hit(&interval, end);
                Boundary::new(hit.t, leaf, hit.u, hit.v)
            });
            out.push(enter, exit);
        }
        true
    }

    /// Side: outward normal, u = 0.5 + angle / 2pi around the axis (angle from the first vector of
    /// `orthonormal_basis(axis)`), v = z / h. Caps: normal -axis at the base, +axis at the apex end;
    /// the same u, so textures meet at the rim, and v = distance from the axis / cap radius.
    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        self.surface_with(ray, hit, true)
    }

    /// [`Self::surface`], with uv (a basis and an atan2) only when `uv` is set; else zero.
    #[inline]
    pub fn surface_with(&self, ray: &Ray, hit: &LocalHit, uv: bool) -> Surface {
        if self.capped && hit.u > 0.5 {
            return self.cap_surface(ray, hit.t, hit.u > 1.5, uv);
        }
        let point = ray.at(hit.t);
        let local = point - self.base;
        let z = local.dot(self.axis);
        let radial = local - self.axis * z;
        let e = radial
            .try_normalize()
            .unwrap_or_else(|| orthonormal_basis(self.axis).0);
        let mut normal = (e - self.axis * self.slope).normalize();
        if self.inside_only {
            normal = -normal;
        }
        let uv = if uv {
            let (a, b) = orthonormal_basis(self.axis);
            let angle = radial.dot(b).atan2(radial.dot(a));
            Vec2::new(0.5 + angle / (2.0 * PI), hit.v)
        } else {
            Vec2::ZERO
        };
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv,
        }
    }

    fn cap_surface(&self, ray: &Ray, t: f32, at_apex: bool, uv: bool) -> Surface {
        let (center, radius, normal) = if at_apex {
            (self.apex(), self.apex_radius, self.axis)
        } else {
            (self.base, self.base_radius, -self.axis)
        };
        let offset = ray.at(t) - center;
        // Project onto the cap's disc, which rounding may have left by a hair.
        let mut radial = offset - self.axis * offset.dot(self.axis);
        let distance = radial.length();
        if distance > radius {
            radial *= radius / distance;
        }
        let uv = if uv {
            let (a, b) = orthonormal_basis(self.axis);
            let angle = radial.dot(b).atan2(radial.dot(a));
            let v = if radius > 0.0 {
                (distance / radius).min(1.0)
            } else {
                0.0
            };
            Vec2::new(0.5 + angle / (2.0 * PI), v)
        } else {
            Vec2::ZERO
        };
        Surface {
            point: center + radial,
            geometric_normal: normal,
            shading_normal: normal,
            uv,
        }
    }

    /// Strictly inside the capped solid. An open cone bounds no solid and contains nothing.
    pub fn contains(&self, point: Vec3) -> bool {
        if !self.capped {
            return false;
        }
        let local = point - self.base;
        let z = local.dot(self.axis);
        if !(z > 0.0 && z < self.height) {
            return false;
        }
        let radius = self.base_radius + self.slope * z;
        (local - self.axis * z).length_squared() < radius * radius
    }

    pub fn bounds(&self) -> Aabb {
        let spread = self.disc_spread();
        disc_bounds(spread, self.base, self.base_radius).union(disc_bounds(
            spread,
            self.apex(),
            self.apex_radius,
        ))
    }

    /// A disc across the axis, of radius 1, extends sqrt(1 - w_i^2) along world axis i.
    fn disc_spread(&self) -> Vec3 {
        let w = self.axis;
        let spread = (Vec3::ONE - w * w).max(Vec3::ZERO);
        Vec3::new(spread.x.sqrt(), spread.y.sqrt(), spread.z.sqrt())
    }

    /// How many pieces of equal length along the axis a BVH should bound the cone by, and the
    /// surface area (half, as [`Aabb::half_area`]) their boxes save against the one box: the
    /// count up to [`MAX_PIECES`] of least total area. A thin cone across the axes (a ring's
    /// bar, a molecule's bond) fills little of its box, and a ray through the box's empty
    /// corners costs a full quadratic; against tighter pieces most such rays miss at the box
    /// test. Estimated as a cylinder of the larger radius: a piece of length l then spans
    /// |w_i| l + 2 r sqrt(1 - w_i^2) along axis i.
    pub fn bvh_pieces(&self) -> (usize, f32) {
        let spread = self.disc_spread();
        let along = self.axis.abs() * self.height;
        let across = spread * (2.0 * self.base_radius.max(self.apex_radius));
        let half_area = |e: Vec3| e.x * e.y + e.y * e.z + e.z * e.x;
        let area = |pieces: usize| pieces as f32 * half_area(along / pieces as f32 + across);
        let whole = area(1);
        // Of equal areas the fewest pieces.
        let (best, least) = (1..=MAX_PIECES)
            .map(|pieces| (pieces, area(pieces)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((1, whole));
        if !(least <= PIECES_AREA * whole) {
            return (1, 0.0);
        }
        (best, whole - least)
    }

    /// The box of piece `piece` of `pieces` along the axis (see [`Cone::bvh_pieces`]). Pieces
    /// overlap a little at the cuts, so that rounding cannot leave a point of the surface
    /// between two boxes; the first and last end where [`Cone::bounds`] does.
    pub fn piece_bounds(&self, pieces: usize, piece: usize) -> Aabb {
        let spread = self.disc_spread();
        let overlap = PIECES_OVERLAP / pieces as f32;
        let end = |fraction: f32| -> (Vec3, f32) {
            if fraction <= 0.0 {
                (self.base, self.base_radius)
            } else if fraction >= 1.0 {
                (self.apex(), self.apex_radius)
            } else {
                let z = self.height * fraction;
                (self.base + self.axis * z, self.base_radius + self.slope * z)
            }
        };
        let from = piece as f32 / pieces as f32 - overlap;
        let to = (piece + 1) as f32 / pieces as f32 + overlap;
        let ((from_center, from_radius), (to_center, to_radius)) = (end(from), end(to));
        disc_bounds(spread, from_center, from_radius)
            .union(disc_bounds(spread, to_center, to_radius))
    }
}

/// The box of a disc across the axis: `spread` from [`Cone::disc_spread`] times its radius.
fn disc_bounds(spread: Vec3, center: Vec3, radius: f32) -> Aabb {
    Aabb::new(center - spread * radius, center + spread * radius)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;

    #[test]
    fn cylinder_hit_miss_open_ends_inside() {
        let c = Cone::new(Vec3::ZERO, 1.0, Vec3::new(0.0, 0.0, 2.0), 1.0).unwrap();
        let hit = c
            .intersect(&Ray::new(Vec3::new(-5.0, 0.0, 1.0), Vec3::X))
            .unwrap();
        assert!((hit.t - 4.0).abs() < 1e-5);
        assert!(
            c.intersect(&Ray::new(Vec3::new(-5.0, 0.0, 3.0), Vec3::X))
                .is_none(),
            "above"
        );
        // Down the axis through the open ends: no caps, no hit.
        assert!(c
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z))
            .is_none());
        // Starting inside: hits the wall at distance 1.
        let inside = c
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::Y))
            .unwrap();
        assert!((inside.t - 1.0).abs() < 1e-5);
        // Behind.
        assert!(c
            .intersect(&Ray::new(Vec3::new(5.0, 0.0, 1.0), Vec3::X))
            .is_none());
        // Tangent to the wall.
        let tangent = c
            .intersect(&Ray::new(Vec3::new(-5.0, 1.0, 1.0), Vec3::X))
            .unwrap();
        assert!((tangent.t - 5.0).abs() < 1e-3);
        // Parallel to the axis, outside.
        assert!(c
            .intersect(&Ray::new(Vec3::new(2.0, 0.0, -1.0), Vec3::Z))
            .is_none());
    }

    #[test]
    fn cone_radius_varies_along_axis_and_normal_tilts() {
        // Radius 1 at z=0 down to 0 at z=1: at z = 0.5 the wall is at distance 0.5.
        let c = Cone::new(Vec3::ZERO, 1.0, Vec3::Z, 0.0).unwrap();
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 0.5), Vec3::X);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 4.5).abs() < 1e-5, "{}", hit.t);
        let s = c.surface(&ray, &hit);
        let expected = Vec3::new(-1.0, 0.0, 1.0).normalize();
        assert!(
            (s.geometric_normal - expected).length() < 1e-5,
            "{}",
            s.geometric_normal
        );
        // The other nappe of the double cone (z > 1) is not part of it.
        assert!(c
            .intersect(&Ray::new(Vec3::new(-5.0, 0.0, 1.5), Vec3::X))
            .is_none());
    }

    #[test]
    fn inside_only_cylinder_shows_only_its_far_wall() {
        let c = Cone::new(Vec3::ZERO, -1.0, Vec3::new(0.0, 0.0, 2.0), -1.0).unwrap();
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 1.0), Vec3::X);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 6.0).abs() < 1e-5);
        assert!(c.surface(&ray, &hit).geometric_normal.dot(ray.direction) < 0.0);
    }

    #[test]
    fn thin_cone_far_away_is_hit_on_its_surface() {
        // A twig of radius 5e-3, seen from 5 units away: hits must lie on the surface.
        let c = Cone::new(
            Vec3::new(0.0, 0.0, 1.0),
            0.005,
            Vec3::new(0.0, 0.05, 1.05),
            0.004,
        )
        .unwrap();
        let eye = Vec3::new(4.5, 0.4, 2.0);
        let mut rng = Rng::new(21, 0);
        let mut hits = 0;
        for _ in 0..2000 {
            let target = c.base
                + (c.apex() - c.base) * rng.next_f32()
                + Vec3::new(
                    rng.next_f32() - 0.5,
                    rng.next_f32() - 0.5,
                    rng.next_f32() - 0.5,
                ) * 0.008;
            let ray = Ray::new(eye, (target - eye).normalize());
            if let Some(hit) = c.intersect(&ray) {
                hits += 1;
                let p = ray.at(hit.t);
                let z = (p - c.base).dot(c.axis);
                let radial = (p - c.base - c.axis * z).length();
                let expected = c.base_radius + (c.apex_radius - c.base_radius) * z / c.height;
                assert!(
                    (radial - expected).abs() < 0.02 * c.base_radius,
                    "{radial} vs {expected}"
                );
            }
        }
        assert!(hits > 500, "{hits}");
        // Straight through the axis: always a hit.
        for i in 0..100 {
            let target = c.base + (c.apex() - c.base) * (0.05 + 0.9 * i as f32 / 100.0);
            assert!(
                c.intersect(&Ray::new(eye, (target - eye).normalize()))
                    .is_some(),
                "{i}"
            );
        }
    }

    /// The line's frame in SIMD lanes gives the values of the same arithmetic in `Vec3`, bit for
    /// bit (the images depend on it).
    #[test]
    fn line_in_lanes_is_the_scalar_arithmetic_bit_for_bit() {
        let mut rng = Rng::new(47, 0);
        for i in 0..5000 {
            let base = random_in_box(&mut rng, Vec3::splat(-5.0), Vec3::splat(5.0));
            let apex = base + random_unit(&mut rng) * (0.01 + 4.0 * rng.next_f32());
            let radii = (0.01 + rng.next_f32(), rng.next_f32());
            let c = Cone::new(base, radii.0, apex, radii.1).unwrap();
            let origin = random_in_box(&mut rng, Vec3::splat(-50.0), Vec3::splat(50.0));
            let ray = Ray::new(origin, random_unit(&mut rng));
            let w = c.axis;
            let middle = c.base + w * (0.5 * c.height);
            let shift = (middle - ray.origin).dot(ray.direction);
            let oc = ray.origin + ray.direction * shift - c.base;
            let (oz, dz) = (oc.dot(w), ray.direction.dot(w));
            let (ox, dx) = (oc - w * oz, ray.direction - w * dz);
            let (r0, r1) = (c.base_radius + c.slope * oz, c.slope * dz);
            let scalar = [
                shift,
                oz,
                dz,
                r0,
                r1,
                dx.dot(dx) - r1 * r1,
                2.0 * (ox.dot(dx) - r0 * r1),
                ox.dot(ox) - r0 * r0,
            ];
            let l = c.line(&ray);
            let lanes = [l.shift, l.oz, l.dz, l.r0, l.r1, l.a, l.b, l.c];
            assert_eq!(scalar.map(f32::to_bits), lanes.map(f32::to_bits), "ray {i}");
            assert_eq!(
                ox.to_array().map(f32::to_bits),
                Vec3::from(l.ox).to_array().map(f32::to_bits)
            );
            assert_eq!(
                dx.to_array().map(f32::to_bits),
                Vec3::from(l.dx).to_array().map(f32::to_bits)
            );
        }
    }

    #[test]
    fn random_rays_hit_on_surface_within_bounds() {
        let mut rng = Rng::new(5, 0);
        let c = Cone::new(
            Vec3::new(0.5, -1.0, 0.0),
            1.2,
            Vec3::new(-0.5, 1.0, 2.0),
            0.4,
        )
        .unwrap();
        let bounds = c.bounds();
        let mut hits = 0;
        for _ in 0..3000 {
            let origin = random_in_box(&mut rng, Vec3::splat(-6.0), Vec3::splat(6.0));
            let target = random_in_box(&mut rng, bounds.min, bounds.max);
            let ray = Ray::new(origin, (target - origin).normalize());
            if let Some(hit) = c.intersect(&ray) {
                hits += 1;
                let s = c.surface(&ray, &hit);
                let p = ray.at(hit.t);
                let z = (p - c.base).dot(c.axis);
                let radial = (p - c.base - c.axis * z).length();
                let expected = c.base_radius + (c.apex_radius - c.base_radius) * z / c.height;
                assert!((radial - expected).abs() < 1e-3, "{radial} vs {expected}");
                assert!(z >= -1e-4 && z <= c.height + 1e-4);
                assert!((s.geometric_normal.length() - 1.0).abs() < 1e-5);
                assert!(
                    bounds.grow(p) == bounds
                        || (bounds.grow(p).extent() - bounds.extent()).length() < 1e-4
                );
                // The normal points away from the axis.
                assert!(s.geometric_normal.dot(p - c.base - c.axis * z) > 0.0);
            }
        }
        assert!(hits > 500, "{hits}");
    }

    fn capped_cylinder() -> Cone {
        Cone::capped(Vec3::ZERO, 1.0, Vec3::new(0.0, 0.0, 2.0), 1.0).unwrap()
    }

    /// A tilted truncated cone with two caps of different radii.
    fn tilted_frustum() -> Cone {
        Cone::capped(
            Vec3::new(0.5, -1.0, 0.0),
            1.2,
            Vec3::new(-0.5, 1.0, 2.0),
            0.4,
        )
        .unwrap()
    }

    /// Inside test written from the definition, independent of the intersection code.
    fn inside_solid(c: &Cone, q: Vec3) -> bool {
        let z = (q - c.base).dot(c.axis);
        let radial = (q - c.base - c.axis * z).length();
        z > 0.0
            && z < c.height
            && radial < c.base_radius + (c.apex_radius - c.base_radius) * z / c.height
    }

    #[test]
    fn capped_rejects_negative_and_non_finite_input() {
        let top = Vec3::Z;
        assert!(Cone::capped(Vec3::ZERO, 1.0, top, 1.0).is_some_and(|c| c.is_capped()));
        assert!(Cone::capped(Vec3::ZERO, 1.0, top, 0.0).is_some(), "pointed");
        assert!(
            Cone::capped(Vec3::ZERO, -1.0, top, -1.0).is_none(),
            "NFF inside-only sign"
        );
        assert!(Cone::capped(Vec3::ZERO, 1.0, top, -0.5).is_none());
        assert!(
            Cone::capped(Vec3::ZERO, 0.0, top, 0.0).is_none(),
            "no radius"
        );
        assert!(
            Cone::capped(Vec3::ZERO, 1.0, Vec3::ZERO, 1.0).is_none(),
            "no height"
        );
        assert!(Cone::capped(Vec3::ZERO, f32::NAN, top, 1.0).is_none());
        assert!(Cone::capped(Vec3::ZERO, 1.0, top, f32::INFINITY).is_none());
        assert!(Cone::capped(Vec3::splat(f32::NAN), 1.0, top, 1.0).is_none());
        // NFF cones stay open.
        assert!(!Cone::new(Vec3::ZERO, 1.0, top, 1.0).unwrap().is_capped());
    }

    #[test]
    fn capped_cylinder_caps_have_axis_normals_and_polar_uv() {
        let c = capped_cylinder();
        // orthonormal_basis(Z) is (X, Y), so the angle of (x, y) is atan2(y, x).
        // Up into the base cap z = 0 from z = -5, 0.5 off the axis at angle 0: u = 0.5, v = 0.5.
        let ray = Ray::new(Vec3::new(0.5, 0.0, -5.0), Vec3::Z);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 5.0).abs() < 1e-5, "{}", hit.t);
        let s = c.surface(&ray, &hit);
        assert_eq!(s.geometric_normal, -Vec3::Z);
        assert_eq!(s.shading_normal, -Vec3::Z);
        assert!((s.point - Vec3::new(0.5, 0.0, 0.0)).length() < 1e-6);
        assert!((s.uv - Vec2::new(0.5, 0.5)).length() < 1e-6, "{}", s.uv);
        // Down onto the apex cap z = 2 from z = 7, at angle pi/2: u = 0.75, v = 0.5.
        let ray = Ray::new(Vec3::new(0.0, 0.5, 7.0), -Vec3::Z);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 5.0).abs() < 1e-5, "{}", hit.t);
        let s = c.surface(&ray, &hit);
        assert_eq!(s.geometric_normal, Vec3::Z);
        assert!((s.uv - Vec2::new(0.75, 0.5)).length() < 1e-6, "{}", s.uv);
        // Down the axis: the open cylinder lets it through, the capped one stops it at z = 2.
        let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        assert!((c.intersect(&ray).unwrap().t - 3.0).abs() < 1e-5);
        // The side is unchanged: x = -1 from x = -5, v = z / h = 0.5.
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 1.0), Vec3::X);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 4.0).abs() < 1e-5);
        let s = c.surface(&ray, &hit);
        assert!((s.geometric_normal + Vec3::X).length() < 1e-6);
        assert!((hit.v - 0.5).abs() < 1e-6 && (s.uv.y - 0.5).abs() < 1e-6);
        // Beside it, and parallel to the axis outside the wall: misses.
        assert!(c
            .intersect(&Ray::new(Vec3::new(-5.0, 0.0, 2.5), Vec3::X))
            .is_none());
        assert!(c
            .intersect(&Ray::new(Vec3::new(1.5, 0.0, -5.0), Vec3::Z))
            .is_none());
        // t range: the base cap is at t = 5, the apex cap at t = 7.
        let o = Vec3::new(0.5, 0.0, -5.0);
        assert!(c
            .intersect(&Ray::with_range(o, Vec3::Z, 0.0, 4.9))
            .is_none());
        let late = c
            .intersect(&Ray::with_range(o, Vec3::Z, 5.1, 10.0))
            .unwrap();
        assert!((late.t - 7.0).abs() < 1e-5);
        assert!(c
            .intersect(&Ray::with_range(o, Vec3::Z, 7.1, 10.0))
            .is_none());
    }

    #[test]
    fn cap_and_side_share_u_at_the_rim() {
        let c = tilted_frustum();
        let (a, b) = orthonormal_basis(c.axis);
        for i in 0..16 {
            let angle = i as f32 * 0.39 - 3.0;
            let around = a * angle.cos() + b * angle.sin();
            // Just inside the base rim, seen along the axis, and just above it, seen from the side.
            let on_cap = c.base + around * (0.98 * c.base_radius);
            let cap_ray = Ray::new(on_cap - c.axis * 3.0, c.axis);
            let on_side = c.base + c.axis * 0.01 + around * (c.base_radius + 0.01 * c.slope);
            let side_ray = Ray::new(on_side + around * 3.0, -around);
            let cap = c.surface(&cap_ray, &c.intersect(&cap_ray).unwrap());
            let side = c.surface(&side_ray, &c.intersect(&side_ray).unwrap());
            assert_eq!(cap.geometric_normal, -c.axis);
            assert!((cap.uv.y - 0.98).abs() < 1e-4, "{}", cap.uv);
            let du = (cap.uv.x - side.uv.x).abs();
            assert!(du.min(1.0 - du) < 1e-4, "{i}: {} vs {}", cap.uv, side.uv);
        }
    }

    #[test]
    fn capped_rays_from_inside_reach_caps_and_wall() {
        let c = capped_cylinder();
        let center = Vec3::new(0.0, 0.0, 1.0);
        for (direction, normal) in [(Vec3::Z, Vec3::Z), (-Vec3::Z, -Vec3::Z), (Vec3::Y, Vec3::Y)] {
            let ray = Ray::new(center, direction);
            let hit = c.intersect(&ray).unwrap();
            assert!((hit.t - 1.0).abs() < 1e-5, "{direction}: {}", hit.t);
            let s = c.surface(&ray, &hit);
            assert!((s.geometric_normal - normal).length() < 1e-6, "{direction}");
        }
        // Starting on the base cap: going in reaches the apex cap 2 away; going out, nothing.
        let on_cap = Vec3::new(0.3, 0.2, 0.0);
        assert!((c.intersect(&Ray::new(on_cap, Vec3::Z)).unwrap().t - 2.0).abs() < 1e-5);
        assert!(c.intersect(&Ray::new(on_cap, -Vec3::Z)).is_none());
    }

    #[test]
    fn pointed_cones_have_one_cap() {
        // Radius 1 at z = 0 to a point at z = 1: the wall is at 45 degrees.
        let c = Cone::capped(Vec3::ZERO, 1.0, Vec3::Z, 0.0).unwrap();
        let down = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        assert!(
            (c.intersect(&down).unwrap().t - 4.0).abs() < 1e-4,
            "the tip"
        );
        let up = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        let hit = c.intersect(&up).unwrap();
        assert!((hit.t - 5.0).abs() < 1e-5);
        assert_eq!(c.surface(&up, &hit).geometric_normal, -Vec3::Z);
        // Steeper than the wall, 0.2 off the axis: in through the cap at t = 5, out through the
        // wall where 1 - z = 0.2, z = 0.8, t = 5.8.
        let steep = Ray::with_range(Vec3::new(0.2, 0.0, -5.0), Vec3::Z, 5.1, 100.0);
        let hit = c.intersect(&steep).unwrap();
        assert!((hit.t - 5.8).abs() < 1e-5, "{}", hit.t);
        let s = c.surface(&steep, &hit);
        let wall = Vec3::new(1.0, 0.0, 1.0).normalize();
        assert!(
            (s.geometric_normal - wall).length() < 1e-5,
            "{}",
            s.geometric_normal
        );
        // The other nappe (z > 1) is not part of the solid.
        assert!(c
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, 1.5), Vec3::Z))
            .is_none());
        assert!(c
            .intersect(&Ray::new(Vec3::new(-5.0, 0.0, 1.5), Vec3::X))
            .is_none());
        // Pointed at the base instead: only the apex end has a cap.
        let c = Cone::capped(Vec3::ZERO, 0.0, Vec3::Z, 1.0).unwrap();
        let down = Ray::new(Vec3::new(0.3, 0.0, 5.0), -Vec3::Z);
        let hit = c.intersect(&down).unwrap();
        assert!((hit.t - 4.0).abs() < 1e-5);
        assert_eq!(c.surface(&down, &hit).geometric_normal, Vec3::Z);
        let up = Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z);
        assert!((c.intersect(&up).unwrap().t - 5.0).abs() < 1e-4, "the tip");
    }

    #[test]
    fn ray_parallel_to_a_generator_crosses_the_wall_once() {
        // Radius 1 at z = 0 to a point at z = 1. Direction (-1, 0, 1) / sqrt 2 runs parallel to
        // the wall x + z = 1, so the quadratic term vanishes. The line x + z = 0.5 from (1.5, 0, -1)
        // enters the base cap at x = 0.5 (t = sqrt 2) and leaves through the opposite wall
        // x - z = -1 at z = 0.75 (t = 1.75 sqrt 2).
        let c = Cone::capped(Vec3::ZERO, 1.0, Vec3::Z, 0.0).unwrap();
        let direction = Vec3::new(-1.0, 0.0, 1.0).normalize();
        let origin = Vec3::new(1.5, 0.0, -1.0);
        let ray = Ray::new(origin, direction);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 2f32.sqrt()).abs() < 1e-5, "{}", hit.t);
        assert_eq!(c.surface(&ray, &hit).geometric_normal, -Vec3::Z);
        let ray = Ray::with_range(origin, direction, 2.0, 10.0);
        let hit = c.intersect(&ray).unwrap();
        assert!((hit.t - 1.75 * 2f32.sqrt()).abs() < 1e-5, "{}", hit.t);
        let wall = c.surface(&ray, &hit).geometric_normal;
        assert!(
            (wall - Vec3::new(-1.0, 0.0, 1.0).normalize()).length() < 1e-5,
            "{wall}"
        );
        // The parallel line x + z = 1.5 stays outside the wall.
        assert!(c
            .intersect(&Ray::new(Vec3::new(2.5, 0.0, -1.0), direction))
            .is_none());
    }

    #[test]
    fn steep_rays_through_the_tip_are_hit_there() {
        // Lines through the apex steeper than the wall lie inside the double cone everywhere; in
        // rounding the quadratic may then have no real roots, and the whole slab range counts.
        // The tip is a double root, found only to about sqrt(epsilon) of the size.
        let c = Cone::capped(
            Vec3::new(0.3, -0.2, 0.1),
            1.0,
            Vec3::new(0.5, 0.4, 1.9),
            0.0,
        )
        .unwrap();
        let tip = c.apex();
        let (a, b) = orthonormal_basis(c.axis);
        let mut rng = Rng::new(31, 0);
        for i in 0..400 {
            // Within half the cone's opening angle of the axis.
            let angle = rng.next_f32() * 2.0 * PI;
            let tilt = rng.next_f32() * 0.5 * (c.base_radius / c.height);
            let inward = (-c.axis + (a * angle.cos() + b * angle.sin()) * tilt).normalize();
            let distance = 0.5 + 3.0 * rng.next_f32();
            let ray = Ray::new(tip - inward * distance, inward);
            let hit = c.intersect(&ray);
            let t = hit.map(|h| h.t);
            assert!(
                t.is_some_and(|t| (t - distance).abs() < 1e-3),
                "{i}: {t:?} vs {distance}"
            );
            let ray = Ray::new(tip + inward * 0.5, -inward);
            let t = c.intersect(&ray).map(|h| h.t);
            assert!(
                t.is_some_and(|t| (t - 0.5).abs() < 1e-3),
                "{i} from inside: {t:?}"
            );
        }
    }

    /// A random point on one of the two rims, that cap's outward normal and the side's there.
    fn random_rim_point(rng: &mut Rng, c: &Cone) -> (Vec3, Vec3, Vec3, f32) {
        let (a, b) = orthonormal_basis(c.axis);
        let angle = rng.next_f32() * 2.0 * PI;
        let around = a * angle.cos() + b * angle.sin();
        let side_normal = (around - c.axis * c.slope).normalize();
        if rng.next_f32() < 0.5 {
            (
                c.base + around * c.base_radius,
                -c.axis,
                side_normal,
                BASE_CAP,
            )
        } else {
            (
                c.apex() + around * c.apex_radius,
                c.axis,
                side_normal,
                APEX_CAP,
            )
        }
    }

    #[test]
    fn rays_across_the_rim_do_not_slip_through() {
        for c in [tilted_frustum(), capped_cylinder()] {
            let mut rng = Rng::new(23, 0);
            for i in 0..4000 {
                let (target, cap_normal, side_normal, cap) = random_rim_point(&mut rng, &c);
                let from_outside = i % 2 == 0;
                let ray = if from_outside {
                    // Entering through both the cap's plane and the wall there.
                    let direction = loop {
                        let d = random_unit(&mut rng);
                        if d.dot(cap_normal) < -0.05 && d.dot(side_normal) < -0.05 {
                            break d;
                        }
                    };
                    Ray::new(target - direction * (0.5 + 5.0 * rng.next_f32()), direction)
                } else {
                    let bounds = c.bounds();
                    let origin = loop {
                        let p = random_in_box(&mut rng, bounds.min, bounds.max);
                        if c.contains(p) {
                            break p;
                        }
                    };
                    Ray::new(origin, (target - origin).normalize())
                };
                let Some(hit) = c.intersect(&ray) else {
                    panic!("ray {i} at the rim point {target} slipped through ({ray:?})");
                };
                let s = c.surface(&ray, &hit);
                assert!(
                    (s.point - target).length() < 1e-4,
                    "{i}: {} vs {target}",
                    s.point
                );
                assert!(hit.u == SIDE || hit.u == cap, "{i}: part {}", hit.u);
                assert_eq!(
                    s.geometric_normal.dot(ray.direction) < 0.0,
                    from_outside,
                    "{i}"
                );
            }
        }
    }

    #[test]
    fn contains_is_strict_and_open_cones_contain_nothing() {
        let c = capped_cylinder();
        assert!(c.contains(Vec3::new(0.0, 0.0, 1.0)));
        assert!(c.contains(Vec3::new(0.99, 0.0, 1.99)));
        assert!(!c.contains(Vec3::new(0.0, 0.0, 2.0)), "on the apex cap");
        assert!(!c.contains(Vec3::new(0.0, 0.0, -0.01)), "below the base");
        assert!(!c.contains(Vec3::new(0.0, 1.01, 1.0)), "beside the wall");
        assert!(!c.contains(Vec3::new(1.0, 0.0, 1.0)), "on the wall");
        let pointed = Cone::capped(Vec3::ZERO, 1.0, Vec3::Z, 0.0).unwrap();
        assert!(pointed.contains(Vec3::new(0.4, 0.0, 0.5)));
        assert!(
            !pointed.contains(Vec3::new(0.6, 0.0, 0.5)),
            "radius 0.5 at z = 0.5"
        );
        let open = Cone::new(Vec3::ZERO, 1.0, Vec3::new(0.0, 0.0, 2.0), 1.0).unwrap();
        assert!(!open.contains(Vec3::new(0.0, 0.0, 1.0)));
    }

    #[test]
    fn capped_random_rays_agree_with_marching_and_hit_on_the_surface() {
        let c = tilted_frustum();
        let bounds = c.bounds();
        let mut rng = Rng::new(9, 3);
        let (mut hits, mut cap_hits, mut slivers) = (0, 0, 0);
        let rays = 3000;
        for i in 0..rays {
            let origin = random_in_box(&mut rng, Vec3::splat(-5.0), Vec3::splat(5.0));
            let target = random_in_box(&mut rng, bounds.min - 0.3, bounds.max + 0.3);
            let ray = Ray::new(origin, (target - origin).normalize());
            let oracle = first_crossing(|q| inside_solid(&c, q), &ray, 25.0, 1e-2);
            let Some(hit) = c.intersect(&ray) else {
                assert!(
                    oracle.is_none(),
                    "{i}: missed, but the oracle crossed at {oracle:?}"
                );
                continue;
            };
            hits += 1;
            let s = c.surface(&ray, &hit);
            let p = ray.at(hit.t);
            let z = (p - c.base).dot(c.axis);
            let radial = p - c.base - c.axis * z;
            let radius = c.base_radius + (c.apex_radius - c.base_radius) * z / c.height;
            let tolerance = 1e-4 * (1.0 + hit.t);
            assert!((s.geometric_normal.length() - 1.0).abs() < 1e-5);
            if hit.u == SIDE {
                // On the wall, and the normal is along the gradient of |radial|^2 - r(z)^2.
                assert!((radial.length() - radius).abs() < tolerance, "{i}");
                assert!(z > -tolerance && z < c.height + tolerance, "{i}: z = {z}");
                let gradient = (radial - c.axis * (radius * c.slope)).normalize();
                assert!((s.geometric_normal - gradient).length() < 1e-3, "{i}");
            } else {
                cap_hits += 1;
                let (plane, normal) = if hit.u == BASE_CAP {
                    (0.0, -c.axis)
                } else {
                    (c.height, c.axis)
                };
                assert!((z - plane).abs() < tolerance, "{i}: z = {z} off the cap");
                assert!(radial.length() < radius + tolerance, "{i}: beyond the rim");
                assert_eq!(s.geometric_normal, normal);
                assert!((0.0..=1.0).contains(&s.uv.y));
            }
            assert!((s.point - p).length() < tolerance);
            assert!((0.0..=1.0).contains(&s.uv.x), "{i}: {}", s.uv);
            let entering = s.geometric_normal.dot(ray.direction) < 0.0;
            assert_eq!(entering, !inside_solid(&c, origin), "{i}");
            match oracle {
                Some(t) if (hit.t - t).abs() < 1e-3 => {}
                // The oracle can step over a chord shorter than its step, never the reverse.
                Some(t) if hit.t < t => slivers += 1,
                None => slivers += 1,
                Some(t) => panic!("{i}: hit at {} but the oracle crossed at {t}", hit.t),
            }
        }
        assert!(hits > rays / 4 && cap_hits > hits / 10, "{hits} {cap_hits}");
        assert!(slivers * 100 < hits, "{slivers} of {hits}");
    }

    #[test]
    fn stays_small() {
        // The Shape enum must stay at most 56 bytes.
        assert!(
            std::mem::size_of::<Cone>() <= 48,
            "{}",
            std::mem::size_of::<Cone>()
        );
    }

    /// A point of the side (or, capped, a cap) at height fraction `z` and angle `angle`, at
    /// `reach` of the radius from the axis (1 on the side).
    fn point_on(c: &Cone, z: f32, angle: f32, reach: f32) -> Vec3 {
        let (u, v) = orthonormal_basis(c.axis);
        let radius = c.base_radius + (c.apex_radius - c.base_radius) * z;
        c.base + c.axis * (z * c.height) + (u * angle.cos() + v * angle.sin()) * (radius * reach)
    }

    #[test]
    fn pieces_cover_the_cone_inside_its_box() {
        let mut rng = Rng::new(41, 0);
        for case in 0..200 {
            let base = random_in_box(&mut rng, Vec3::splat(-50.0), Vec3::splat(50.0));
            let apex = base + random_unit(&mut rng) * (0.1 + 20.0 * rng.next_f32());
            let (rb, ra) = (0.01 + rng.next_f32(), 0.01 + rng.next_f32());
            let c = if case % 2 == 0 {
                Cone::new(base, rb, apex, ra)
            } else {
                Cone::capped(base, rb, apex, ra)
            }
            .unwrap();
            let whole = c.bounds();
            for pieces in 2..=MAX_PIECES {
                let boxes: Vec<Aabb> = (0..pieces).map(|i| c.piece_bounds(pieces, i)).collect();
                // Rounding of the points and boxes: what the BVH pads a box by.
                let slack = |b: &Aabb| b.min.abs().max(b.max.abs()) * (4.0 * f32::EPSILON);
                let within = |b: &Aabb, p: Vec3| {
                    let pad = slack(b);
                    p.cmpge(b.min - pad).all() && p.cmple(b.max + pad).all()
                };
                for b in &boxes {
                    assert!(
                        within(&whole, b.min) && within(&whole, b.max),
                        "case {case}"
                    );
                }
                for _ in 0..200 {
                    // Cuts included: the fractions of the piece boundaries, exactly.
                    let z = if rng.next_f32() < 0.3 {
                        (rng.next_u32() % (pieces as u32 + 1)) as f32 / pieces as f32
                    } else {
                        rng.next_f32()
                    };
                    let angle = rng.next_f32() * 2.0 * PI;
                    let p = point_on(&c, z, angle, 1.0);
                    assert!(
                        boxes.iter().any(|b| within(b, p)),
                        "case {case}: side at {z}"
                    );
                    if c.is_capped() {
                        let end = (rng.next_u32() % 2) as f32;
                        let p = point_on(&c, end, angle, rng.next_f32());
                        assert!(boxes.iter().any(|b| within(b, p)), "case {case}: cap");
                    }
                }
            }
        }
    }

    #[test]
    fn only_thin_cones_across_the_axes_are_split() {
        let diagonal = Vec3::new(1.0, 1.0, 0.3).normalize();
        // A ring's bar: length 15 diameters, across two axes.
        let bar = Cone::new(Vec3::ZERO, 0.07, diagonal * 2.0, 0.07).unwrap();
        let (pieces, saved) = bar.bvh_pieces();
        assert!((2..=MAX_PIECES).contains(&pieces), "{pieces}");
        let whole = bar.bounds().half_area();
        let split: f32 = (0..pieces)
            .map(|i| bar.piece_bounds(pieces, i).half_area())
            .sum();
        // The exact pieces save about what the cylinder estimate says (here a third or more).
        assert!(split < 0.75 * whole, "{split} of {whole}");
        assert!(saved > 0.25 * whole && (saved - (whole - split)).abs() < 0.1 * whole);
        // Along an axis the box is already tight; a short, fat cone fills its box well.
        let upright = Cone::new(Vec3::ZERO, 0.07, Vec3::Z * 5.0, 0.07).unwrap();
        assert_eq!(upright.bvh_pieces(), (1, 0.0));
        let stubby = Cone::new(Vec3::ZERO, 1.0, diagonal * 1.5, 0.8).unwrap();
        assert_eq!(stubby.bvh_pieces(), (1, 0.0));
    }
}
