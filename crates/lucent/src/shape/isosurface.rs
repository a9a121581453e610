//! Isosurface: the surface f(q) = threshold of a function f of x, y, z written in the scene
//! ([`crate::expr`]), inside a container (a box or a sphere). The solid is f < threshold inside
//! the container. Drawn alone, the container's walls are not part of the surface (it is open
//! where it leaves the container); in CSG they close the solid (below). Outward normals point
//! toward increasing f.
//!
//! Scene syntax:
//! ```yaml
//! isosurface:
//!   function: "sqrt(x^2 + y^2) - a + 0.1 * noise3d(4*x, 4*y, 4*z)"
//!   threshold: 0                                  # optional, default 0
//!   container: { box: { min: [-2, -2, -1], max: [2, 2, 1] } }
//!   # or container: { sphere: { center: [0, 0, 0], radius: 2 } }
//!   parameters: { a: 1.5 }                        # optional named constants
//! ```
//!
//! Finding the first root needs no user-tuned bound (no POV-Ray `max_gradient`, whose too-small
//! guesses leave holes). The ray is clipped to the container, and the remaining t-interval is
//! searched depth first, nearest piece first, with a fixed-size stack (no allocation). For a
//! piece [t0, t1] the expression is evaluated with interval arithmetic on g(t) = f(o + d t) with
//! t itself as the interval variable ([`Expression::enclose_on_segment`]), giving enclosures of
//! g and of g' over the piece:
//! - if the enclosure of g excludes the threshold, or the mean-value form
//!   g(tm) ± max|g'| (t1 - t0) / 2 does, the piece provably holds no surface and is dropped. This
//!   is what makes thin features safe: interval arithmetic is sound, so a shell of any thickness
//!   is never proved empty;
//! - if g' provably keeps one sign and g is continuous on the piece (a bounded slope
//!   enclosure), there is at most one crossing: it exists iff inside-ness (g < threshold)
//!   differs at the ends, and it is refined by the Illinois variant of regula falsi to
//!   2^-40 of the container's diameter;
//! - otherwise the piece is halved, down to a leaf width of 2^-32 of the container's diameter.
//!   A leaf with a sign change among its ends and midpoint is refined like the above; a leaf
//!   with no sign change that still cannot be excluded is a tangent (double) root and is
//!   reported at its midpoint. The tolerance of that report is the enclosure itself: at a leaf
//!   of width w its mean-value width is max|g'| w, and next to a tangent point max|g'| is itself
//!   O(w), so a ray is reported as a graze only if it misses the surface by O(w^2) in g: for a
//!   unit sphere in a container of its size that is about 1e-19, below the f64 rounding of g
//!   itself (1e-16), which is then the real limit. Rays that miss by more are proved to miss.
//!
//! Where f is undefined (NaN: sqrt or log of a negative, ...) there is no surface, and such
//! points are outside the solid; the edge of f's domain is not drawn, like the container's walls.
//!
//! In CSG ([`Isosurface::spans`]) the solid is closed by the container's walls where f <
//! threshold on them, so that differences and intersections stay solid; drawn alone, the walls
//! are not drawn.
//!
//! A search that resolves nothing after [`MAX_PIECES`] pieces (only pathological functions get
//! there) reports a hit at the nearest unresolved piece: a speck rather than a hole.

use super::spans::{Boundary, Spans};
use super::{LocalHit, Surface};
use crate::expr::{Expression, Interval};
use crate::geometry::{Aabb, Ray};
use glam::{DVec3, Vec2, Vec3};
use std::sync::Arc;

/// The region the surface is confined to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Container {
    Box(Aabb),
    Sphere { center: Vec3, radius: f32 },
}

impl Container {
    fn is_valid(&self) -> bool {
        match *self {
            Container::Box(b) => b.is_finite() && b.min.cmplt(b.max).all(),
            Container::Sphere { center, radius } => {
                center.is_finite() && radius > 0.0 && radius.is_finite()
            }
        }
    }

    pub fn bounds(&self) -> Aabb {
        match *self {
            Container::Box(b) => b,
            Container::Sphere { center, radius } => {
                Aabb::new(center - Vec3::splat(radius), center + Vec3::splat(radius))
            }
        }
    }

    fn diameter(&self) -> f64 {
        match *self {
            Container::Box(b) => (b.max - b.min).as_dvec3().length(),
            Container::Sphere { radius, .. } => 2.0 * radius as f64,
        }
    }

    /// Strictly inside.
    pub fn contains(&self, p: Vec3) -> bool {
        match *self {
            Container::Box(b) => p.cmpgt(b.min).all() && p.cmplt(b.max).all(),
            Container::Sphere { center, radius } => {
                (p.as_dvec3() - center.as_dvec3()).length_squared()
                    < (radius as f64) * (radius as f64)
            }
        }
    }

    /// The unit outward normal of the wall nearest to p.
    fn outward_normal(&self, p: Vec3) -> Vec3 {
        match *self {
            Container::Box(b) => {
                // The face p is closest to, relative to the box's size.
                let size = b.extent();
                let to_min = (p - b.min) / size;
                let to_max = (b.max - p) / size;
                let mut best = (f32::INFINITY, Vec3::X);
                for axis in 0..3 {
                    let mut n = Vec3::ZERO;
                    n[axis] = -1.0;
                    if to_min[axis] < best.0 {
                        best = (to_min[axis], n);
                    }
                    n[axis] = 1.0;
                    if to_max[axis] < best.0 {
                        best = (to_max[axis], n);
                    }
                }
                best.1
            }
            Container::Sphere { center, .. } => (p - center).normalize_or(Vec3::Z),
        }
    }

    /// The t-interval of the line o + d t inside the container, if any.
    fn clip(&self, origin: DVec3, direction: DVec3) -> Option<(f64, f64)> {
        match *self {
            Container::Box(b) => {
                let (min, max) = (b.min.as_dvec3(), b.max.as_dvec3());
                let (mut enter, mut exit) = (f64::NEG_INFINITY, f64::INFINITY);
                for axis in 0..3 {
                    let (o, d) = (origin[axis], direction[axis]);
                    if d == 0.0 {
                        // Parallel to this slab: inside it or never.
                        if o < min[axis] || o > max[axis] {
                            return None;
                        }
                        continue;
                    }
                    let (a, b) = ((min[axis] - o) / d, (max[axis] - o) / d);
                    enter = enter.max(a.min(b));
                    exit = exit.min(a.max(b));
                }
                (enter <= exit).then_some((enter, exit))
            }
            Container::Sphere { center, radius } => {
                // Half-chord from the line's closest point to the centre (stable for far rays).
                let to_center = center.as_dvec3() - origin;
                let length2 = direction.length_squared();
                let along = to_center.dot(direction) / length2;
                let closest = to_center - direction * along;
                let r = radius as f64;
                let h2 = r * r - closest.length_squared();
                if !(h2 >= 0.0) {
                    return None;
                }
                let half = (h2 / length2).sqrt();
                Some((along - half, along + half))
            }
        }
    }
}

/// The most pieces one ray's search examines before it gives up (see the module documentation).
pub const MAX_PIECES: usize = 1 << 16;

/// Depth-first stack slots: the search halves at most log2(diameter / leaf) = 32 times, and
/// the stack holds one pending sibling per level.
const STACK_SIZE: usize = 48;

/// Leaf width and root tolerance as fractions of the container's diameter.
const LEAF_FRACTION: f64 = 1.0 / (1u64 << 32) as f64;
const ROOT_FRACTION: f64 = 1.0 / (1u64 << 40) as f64;

/// Iterations of the root refinement (bisection alone takes 40 from a whole container chord to
/// the root tolerance; Illinois usually 5 or 6).
const MAX_REFINE_STEPS: usize = 100;

#[derive(Clone, Debug)]
pub struct Isosurface {
    expression: Arc<Expression>,
    threshold: f64,
    container: Container,
    leaf_width: f64,
    root_tolerance: f64,
}

/// A piece [t0, t1] of the ray still to examine, with g - threshold at its ends.
#[derive(Clone, Copy, Debug)]
struct Piece {
    t0: f64,
    t1: f64,
    s0: f64,
    s1: f64,
}

/// What the search finds along the ray, in ascending t.
#[derive(Clone, Copy, Debug)]
enum Event {
    /// g crosses the threshold; `entering`: into the solid (g < threshold after t).
    Crossing { t: f64, entering: bool },
    /// A piece narrower than the leaf width that touches the threshold without crossing it.
    Touch { t: f64 },
    /// The search gave up here after [`MAX_PIECES`] pieces.
    Unresolved { t: f64 },
}

/// [`LocalHit::part`] of a boundary on the container's wall (CSG spans only).
const WALL_PART: u32 = 1;

/// Solid side: g < threshold. NaN (undefined) counts as outside.
#[inline(always)]
fn inside(s: f64) -> bool {
    s < 0.0
}

impl Isosurface {
    /// None for a non-finite threshold or a degenerate container (an empty or flat box, a
    /// sphere without a positive finite radius).
    pub fn new(expression: Arc<Expression>, threshold: f32, container: Container) -> Option<Self> {
        if !threshold.is_finite() || !container.is_valid() {
            return None;
        }
        let diameter = container.diameter();
        Some(Isosurface {
            expression,
            threshold: threshold as f64,
            container,
            leaf_width: diameter * LEAF_FRACTION,
            root_tolerance: diameter * ROOT_FRACTION,
        })
    }

    pub fn expression(&self) -> &Arc<Expression> {
        &self.expression
    }

    pub fn threshold(&self) -> f32 {
        self.threshold as f32
    }

    pub fn container(&self) -> Container {
        self.container
    }

    /// The nearest crossing of the surface in (t_min, t_max).
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let origin = ray.origin.as_dvec3();
        let direction = ray.direction.as_dvec3();
        let (enter, exit) = self.container.clip(origin, direction)?;
        let mut found = None;
        self.search(
            origin,
            direction,
            enter.max(ray.t_min as f64),
            exit.min(ray.t_max as f64),
            &mut |event| {
                let t = match event {
                    Event::Crossing { t, .. } | Event::Touch { t } | Event::Unresolved { t } => t,
                };
                // A crossing counts if its f32 distance is strictly inside the ray's range.
                let t32 = t as f32;
                if t32 > ray.t_min && t32 < ray.t_max {
                    found = Some(LocalHit::at(t32));
                    return false;
                }
                true
            },
        );
        found
    }

    /// The solid's spans along the ray's line for CSG: the solid is f < threshold inside the
    /// container, closed by the container's walls where f < threshold on them (boundaries with
    /// part 1, whose `surface` is the wall's). Spans are complete: the search covers the whole
    /// chord of the container, stopping after the first exit past t_max. Tangent touches make
    /// no span; after [`MAX_PIECES`] unresolved pieces the list's horizon is set there.
    pub fn spans(&self, ray: &Ray, leaf: u32, out: &mut Spans) -> bool {
        out.begin(ray);
        let origin = ray.origin.as_dvec3();
        let direction = ray.direction.as_dvec3();
        let Some((enter, exit)) = self.container.clip(origin, direction) else {
            return true;
        };
        if !(enter < exit) || exit < ray.t_min as f64 || enter > ray.t_max as f64 {
            return true;
        }
        let wall = |t: f64| Boundary::at(t as f32, leaf).with_part(WALL_PART);
        let surface = |t: f64| Boundary::at(t as f32, leaf);
        let value = self
            .expression
            .eval((origin + direction * enter).to_array());
        let mut span_start = inside(value - self.threshold).then(|| wall(enter));
        let t_max = ray.t_max as f64;
        self.search(origin, direction, enter, exit, &mut |event| match event {
            Event::Crossing { t, entering } => {
                match (entering, span_start) {
                    (true, None) => span_start = Some(surface(t)),
                    (false, Some(start)) => {
                        out.push(start, surface(t));
                        span_start = None;
                    }
                    _ => {}
                }
                // Past the range and outside: nothing later can overlap it.
                !(t > t_max && span_start.is_none())
            }
            Event::Touch { .. } => true,
            Event::Unresolved { t } => {
                if let Some(start) = span_start.take() {
                    out.push(start, surface(t));
                }
                out.limit_horizon(t as f32);
                false
            }
        });
        if let Some(start) = span_start {
            out.push(start, wall(exit));
        }
        true
    }

    /// The depth-first search of the module documentation over [t_start, t_end], reporting
    /// crossings (and tangent touches) in ascending t to `visit` until it returns false.
    fn search(
        &self,
        origin: DVec3,
        direction: DVec3,
        t_start: f64,
        t_end: f64,
        visit: &mut impl FnMut(Event) -> bool,
    ) {
        if !(t_start < t_end) {
            return;
        }
        let excess = |t: f64| {
            let p = origin + direction * t;
            self.expression.eval(p.to_array()) - self.threshold
        };
        let mut stack = [Piece {
            t0: 0.0,
            t1: 0.0,
            s0: 0.0,
            s1: 0.0,
        }; STACK_SIZE];
        stack[0] = Piece {
            t0: t_start,
            t1: t_end,
            s0: excess(t_start),
            s1: excess(t_end),
        };
        let mut depth = 1;
        let mut examined = 0;
        while depth > 0 {
            depth -= 1;
            let piece = stack[depth];
            examined += 1;
            let Piece { t0, t1, s0, s1 } = piece;
            let tm = 0.5 * t0 + 0.5 * t1;
            if examined > MAX_PIECES {
                visit(Event::Unresolved { t: tm });
                return;
            }
            let enclosure = self.expression.enclose_on_segment(
                origin.to_array(),
                direction.to_array(),
                Interval { lo: t0, hi: t1 },
            );
            // A NaN (empty) enclosure excludes too: g is undefined on the whole piece.
            if !enclosure.value.contains(self.threshold) {
                continue;
            }
            let sm = excess(tm);
            let slope = enclosure.slope;
            let continuous = slope.is_bounded();
            if continuous && !sm.is_nan() {
                // Mean-value form around the midpoint, with a margin for its rounding.
                let reach = slope.magnitude() * (tm - t0).max(t1 - tm);
                let reach = reach * (1.0 + 1e-12) + 1e-12 * sm.abs();
                if sm - reach > 0.0 || sm + reach < 0.0 {
                    continue;
                }
                let monotone = slope.lo > 0.0 || slope.hi < 0.0;
                if monotone && !s0.is_nan() && !s1.is_nan() {
                    // One crossing at most: present iff the ends differ.
                    if inside(s0) != inside(s1) {
                        let t = self.refine(&excess, piece);
                        if !visit(Event::Crossing {
                            t,
                            entering: inside(s1),
                        }) {
                            return;
                        }
                    }
                    continue;
                }
            }
            // Far from the origin a leaf is also a few ulps of t wide, so halving always shrinks.
            let leaf_width = self.leaf_width.max(16.0 * f64::EPSILON * t1.abs());
            if t1 - t0 <= leaf_width || depth + 2 > STACK_SIZE {
                let halves = [
                    Piece {
                        t0,
                        t1: tm,
                        s0,
                        s1: sm,
                    },
                    Piece {
                        t0: tm,
                        t1,
                        s0: sm,
                        s1,
                    },
                ];
                let mut crossed = false;
                for half in halves {
                    if inside(half.s0) != inside(half.s1) {
                        crossed = true;
                        let t = self.refine(&excess, half);
                        if !visit(Event::Crossing {
                            t,
                            entering: inside(half.s1),
                        }) {
                            return;
                        }
                    }
                }
                // No sign change, yet not excludable at this width: a tangent root.
                if !crossed && !visit(Event::Touch { t: tm }) {
                    return;
                }
                continue;
            }
            // Far half below, near half on top: nearest first.
            stack[depth] = Piece {
                t0: tm,
                t1,
                s0: sm,
                s1,
            };
            stack[depth + 1] = Piece {
                t0,
                t1: tm,
                s0,
                s1: sm,
            };
            depth += 2;
        }
    }

    /// The crossing inside a piece whose ends differ in inside-ness: Illinois (regula falsi that
    /// halves the value of an end kept twice), falling back to bisection where the values do
    /// not allow interpolation (NaN ends).
    fn refine(&self, excess: &impl Fn(f64) -> f64, piece: Piece) -> f64 {
        let Piece {
            t0: mut a,
            t1: mut b,
            s0: mut sa,
            s1: mut sb,
        } = piece;
        // An end exactly on the surface is the crossing (a ray starting on the surface has its
        // crossing at t_min, which the caller then rejects).
        if sa == 0.0 {
            return a;
        }
        if sb == 0.0 {
            return b;
        }
        let a_inside = inside(sa);
        let tolerance = self.root_tolerance + 4.0 * f64::EPSILON * b.abs();
        let mut kept = 0i8;
        for _ in 0..MAX_REFINE_STEPS {
            if b - a <= tolerance {
                break;
            }
            let mut c = a + (b - a) * (sa / (sa - sb));
            if !(c > a && c < b) {
                c = 0.5 * a + 0.5 * b;
            }
            let sc = excess(c);
            if sc == 0.0 {
                return c;
            }
            if inside(sc) == a_inside {
                a = c;
                sa = sc;
                if kept == -1 {
                    sb *= 0.5;
                }
                kept = -1;
            } else {
                b = c;
                sb = sc;
                if kept == 1 {
                    sa *= 0.5;
                }
                kept = 1;
            }
        }
        0.5 * a + 0.5 * b
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.intersect(ray).is_some()
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let point = ray.at(hit.t);
        let normal = if hit.part == WALL_PART {
            self.container.outward_normal(point)
        } else {
            self.normal(point).unwrap_or(-ray.direction)
        };
        Surface {
            point,
            geometric_normal: normal,
            shading_normal: normal,
            uv: Vec2::ZERO,
        }
    }

    /// The unit gradient at p (outward: toward increasing f); central differences where the
    /// automatic derivative is unusable (a kink, a singular point), None where both fail.
    fn normal(&self, p: Vec3) -> Option<Vec3> {
        let q = p.as_dvec3();
        let gradient = DVec3::from_array(self.expression.gradient(q.to_array()));
        if let Some(n) = gradient.try_normalize() {
            return Some(n.as_vec3());
        }
        let h = self.container.diameter() * 1e-7;
        let mut difference = DVec3::ZERO;
        for axis in 0..3 {
            let mut step = DVec3::ZERO;
            step[axis] = h;
            difference[axis] = self.expression.eval((q + step).to_array())
                - self.expression.eval((q - step).to_array());
        }
        difference.try_normalize().map(|n| n.as_vec3())
    }

    pub fn bounds(&self) -> Aabb {
        self.container.bounds()
    }

    /// Strictly inside: inside the container and f < threshold.
    pub fn contains(&self, point: Vec3) -> bool {
        self.container.contains(point)
            && self.expression.eval(point.as_dvec3().to_array()) < self.threshold
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::{Sphere, Torus};

    fn isosurface(text: &str, parameters: &[(&str, f64)], container: Container) -> Isosurface {
        let parameters: Vec<(String, f64)> = parameters
            .iter()
            .map(|&(n, v)| (n.to_string(), v))
            .collect();
        let expression = match Expression::parse(text, &parameters) {
            Ok(e) => e,
            Err(error) => panic!("{text}: {error}"),
        };
        Isosurface::new(Arc::new(expression), 0.0, container).unwrap()
    }

    fn cube(center: Vec3, half: f32) -> Container {
        Container::Box(Aabb::new(
            center - Vec3::splat(half),
            center + Vec3::splat(half),
        ))
    }

    /// The nearest root in (t_min, t_max) of |o + d t - c|^2 = r^2, in f64.
    fn sphere_t(ray: &Ray, center: DVec3, radius: f64) -> Option<f64> {
        let o = ray.origin.as_dvec3() - center;
        let d = ray.direction.as_dvec3();
        let a = d.length_squared();
        let along = -o.dot(d) / a;
        let h2 = radius * radius - (o + d * along).length_squared();
        if h2 < 0.0 {
            return None;
        }
        let half = (h2 / a).sqrt();
        [along - half, along + half]
            .into_iter()
            .find(|&t| t > ray.t_min as f64 && t < ray.t_max as f64)
    }

    /// Distance from `center` to the ray's line.
    fn line_distance(ray: &Ray, center: DVec3) -> f64 {
        let o = ray.origin.as_dvec3() - center;
        let d = ray.direction.as_dvec3().normalize();
        (o - d * o.dot(d)).length()
    }

    fn value_at(iso: &Isosurface, ray: &Ray, t: f64) -> f64 {
        let p = ray.origin.as_dvec3() + ray.direction.as_dvec3() * t;
        iso.expression.eval(p.to_array()) - iso.threshold
    }

    /// Brute-force oracle: march the clipped ray in steps of `step`, bisect the first change of
    /// inside-ness. Finds every crossing pair wider than the step.
    fn marched_crossing(iso: &Isosurface, ray: &Ray, step: f64) -> Option<f64> {
        let (enter, exit) = iso
            .container
            .clip(ray.origin.as_dvec3(), ray.direction.as_dvec3())?;
        let (start, end) = (enter.max(ray.t_min as f64), exit.min(ray.t_max as f64));
        if !(start < end) {
            return None;
        }
        let mut a = start;
        let mut sa = value_at(iso, ray, a);
        while a < end {
            let b = (a + step).min(end);
            let sb = value_at(iso, ray, b);
            if inside(sa) != inside(sb) {
                let (mut lo, mut hi, s_lo) = (a, b, sa);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if inside(value_at(iso, ray, mid)) == inside(s_lo) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
            a = b;
            sa = sb;
        }
        None
    }

    /// Hits lie on the surface (relative to the gradient's size) and normals are the unit
    /// gradient.
    fn check_hit_on_surface(iso: &Isosurface, ray: &Ray, hit: &LocalHit, tolerance: f64) {
        let t = hit.t as f64;
        let p = ray.origin.as_dvec3() + ray.direction.as_dvec3() * t;
        let (value, gradient) = iso.expression.value_and_gradient(p.to_array());
        let gradient = DVec3::from_array(gradient);
        // The f32 t is off by up to an ulp: |f| <= |grad f| * ulp(t) plus the root tolerance.
        let allowed = tolerance * (1.0 + gradient.length()) * (1.0 + t);
        assert!(
            (value - iso.threshold).abs() <= allowed,
            "{ray:?} t={t}: f - threshold = {}",
            value - iso.threshold
        );
        let surface = iso.surface(ray, hit);
        assert!((surface.geometric_normal.length() - 1.0).abs() < 1e-5);
        if gradient.length() > 1e-3 {
            let expected = gradient.normalize().as_vec3();
            assert!(surface.geometric_normal.dot(expected) > 0.9999, "{ray:?}");
        }
    }

    fn random_ray_at(rng: &mut Rng, spread: f32, target_center: Vec3, target_half: f32) -> Ray {
        let origin = rng.in_box(Vec3::splat(-spread), Vec3::splat(spread));
        let target = rng.in_box(
            target_center - Vec3::splat(target_half),
            target_center + Vec3::splat(target_half),
        );
        Ray::new(origin, (target - origin).normalize())
    }

    #[test]
    fn sphere_expression_matches_the_analytic_sphere() {
        let center = Vec3::new(0.3, -0.2, 0.1);
        let radius = 1.2f32;
        let parameters = [("a", 0.3), ("b", -0.2), ("c", 0.1), ("r", 1.2)];
        let text = "(x - a)^2 + (y - b)^2 + (z - c)^2 - r^2";
        let exact_center = DVec3::new(0.3, -0.2, 0.1);
        let exact_radius = 1.2;
        let analytic = Sphere::new(center, radius);
        for container in [
            cube(center, 1.5),
            Container::Sphere {
                center,
                radius: 1.7,
            },
        ] {
            let iso = isosurface(text, &parameters, container);
            let mut rng = Rng::new(17, 0);
            let (mut hits, mut grazes, mut inside_starts) = (0, 0, 0);
            for index in 0..4000 {
                let mut ray = random_ray_at(&mut rng, 4.0, center, 1.5);
                if index % 4 == 0 {
                    // Start inside the sphere.
                    ray.origin = center + rng.unit_vector() * rng.next_f32() * 1.1;
                    inside_starts += 1;
                }
                let expected = sphere_t(&ray, exact_center, exact_radius);
                let got = iso.intersect(&ray);
                // Within 1e-5 of tangency the f32 analytic sphere itself is unreliable.
                let distance = line_distance(&ray, exact_center);
                if (distance - exact_radius).abs() < 1e-5 {
                    grazes += 1;
                    continue;
                }
                assert_eq!(got.is_some(), expected.is_some(), "{ray:?}");
                assert_eq!(got.is_some(), analytic.intersect(&ray).is_some(), "{ray:?}");
                if let (Some(hit), Some(t)) = (got, expected) {
                    hits += 1;
                    assert!(
                        (hit.t as f64 - t).abs() <= 1e-6 * (1.0 + t),
                        "{ray:?}: {} vs {t}",
                        hit.t
                    );
                    let surface = iso.surface(&ray, &hit);
                    let radial = (surface.point - center).normalize();
                    assert!(surface.geometric_normal.dot(radial) > 0.99999);
                    check_hit_on_surface(&iso, &ray, &hit, 1e-6);
                }
            }
            assert!(hits > 2500 && inside_starts == 1000, "{hits}");
            assert!(grazes < 10, "{grazes}");
        }
    }

    #[test]
    fn exact_tangent_ray_is_a_hit_and_near_misses_are_misses() {
        let iso = isosurface("x^2 + y^2 + z^2 - 1", &[], cube(Vec3::ZERO, 1.5));
        // Touches the unit sphere at (0, 1, 0) after t = 5: a double root of g(t) = (t - 5)^2.
        let tangent = Ray::new(Vec3::new(0.0, 1.0, -5.0), Vec3::Z);
        let hit = iso.intersect(&tangent).unwrap();
        assert!((hit.t - 5.0).abs() < 1e-3, "{}", hit.t);
        // Passing 1e-6 (relative) outside: g >= 2e-6 along the ray, proved positive.
        for offset in [1e-6f32, 1e-5, 1e-3] {
            let near = Ray::new(Vec3::new(0.0, 1.0 + offset, -5.0), Vec3::Z);
            assert!(iso.intersect(&near).is_none(), "{offset}");
        }
        let through = Ray::new(Vec3::new(0.0, 1.0 - 1e-5, -5.0), Vec3::Z);
        assert!(iso.intersect(&through).is_some());
    }

    #[test]
    fn ray_ranges_inside_starts_and_starts_on_the_surface() {
        let iso = isosurface("x^2 + y^2 + z^2 - 1", &[], cube(Vec3::ZERO, 2.0));
        let o = Vec3::new(0.0, 0.0, -5.0);
        // Hand values: the unit sphere along the z axis from z = -5 is crossed at t = 4 and 6.
        let hit = iso.intersect(&Ray::new(o, Vec3::Z)).unwrap();
        assert!((hit.t - 4.0).abs() < 1e-6, "{}", hit.t);
        assert!(iso
            .intersect(&Ray::with_range(o, Vec3::Z, 0.0, 3.9))
            .is_none());
        let far = iso
            .intersect(&Ray::with_range(o, Vec3::Z, 4.5, f32::INFINITY))
            .unwrap();
        assert!((far.t - 6.0).abs() < 1e-6, "{}", far.t);
        // From the centre every direction leaves at t = 1.
        let mut rng = Rng::new(2, 0);
        for _ in 0..200 {
            let d = rng.unit_vector();
            let hit = iso.intersect(&Ray::new(Vec3::ZERO, d)).unwrap();
            assert!((hit.t - 1.0).abs() < 1e-6, "{}", hit.t);
        }
        // Starting exactly on the surface: leaving outward finds nothing, going in finds the
        // far side (t = 2 through the centre).
        assert!(iso.intersect(&Ray::new(Vec3::X, Vec3::X)).is_none());
        let across = iso.intersect(&Ray::new(Vec3::X, -Vec3::X)).unwrap();
        assert!((across.t - 2.0).abs() < 1e-6, "{}", across.t);
        // From far away: t in the f32 precision of the distance.
        let distant = Ray::new(Vec3::new(0.3, 0.2, -1e5), Vec3::Z);
        let hit = iso.intersect(&distant).unwrap();
        let expected = 1e5 - (1.0f64 - 0.13).sqrt();
        assert!((hit.t as f64 - expected).abs() < 0.01, "{}", hit.t);
        assert!(iso.occluded(&Ray::new(o, Vec3::Z)));
        assert!(!iso.occluded(&Ray::new(o, -Vec3::Z)));
    }

    #[test]
    fn torus_expression_matches_the_analytic_torus() {
        let text = "(sqrt(x^2 + y^2) - R)^2 + z^2 - r^2";
        let container = Container::Box(Aabb::new(
            Vec3::new(-1.4, -1.4, -0.4),
            Vec3::new(1.4, 1.4, 0.4),
        ));
        let iso = isosurface(text, &[("R", 1.0), ("r", 0.35)], container);
        let torus = Torus::new(Vec3::ZERO, Vec3::Z, 1.0, 0.35).unwrap();
        let mut rng = Rng::new(23, 0);
        let (mut hits, mut grazes) = (0, 0);
        for _ in 0..3000 {
            let ray = random_ray_at(&mut rng, 3.0, Vec3::ZERO, 1.3);
            let (got, expected) = (iso.intersect(&ray), torus.intersect(&ray));
            match (got, expected) {
                (Some(a), Some(b)) => {
                    hits += 1;
                    assert!(
                        (a.t - b.t).abs() <= 1e-4 * (1.0 + b.t),
                        "{ray:?}: {} vs {}",
                        a.t,
                        b.t
                    );
                    check_hit_on_surface(&iso, &ray, &a, 1e-6);
                }
                (None, None) => {}
                // Disagreement is allowed only for grazing rays (the one hit is tangent).
                (Some(hit), None) | (None, Some(hit)) => {
                    grazes += 1;
                    let normal = iso.normal(ray.at(hit.t)).unwrap();
                    assert!(normal.dot(ray.direction).abs() < 1e-2, "{ray:?} {hit:?}");
                }
            }
        }
        assert!(hits > 1000, "{hits}");
        assert!(grazes <= 3, "{grazes}");
    }

    #[test]
    fn thin_shells_and_tiny_spheres_are_never_missed() {
        for half_thickness in [5e-4, 5e-7] {
            let iso = isosurface(
                "abs(sqrt(x^2 + y^2 + z^2) - 1) - h",
                &[("h", half_thickness)],
                cube(Vec3::ZERO, 1.2),
            );
            let mut rng = Rng::new(31, 0);
            let mut coarse_found = 0;
            for _ in 0..1000 {
                let origin = rng.unit_vector() * 3.0;
                let target = rng.unit_vector() * (rng.next_f32() * 0.99);
                let ray = Ray::new(origin, (target - origin).normalize());
                // Every such ray crosses the shell: entering at radius 1 + h.
                let expected = sphere_t(&ray, DVec3::ZERO, 1.0 + half_thickness).unwrap();
                let hit = iso
                    .intersect(&ray)
                    .unwrap_or_else(|| panic!("missed {ray:?}"));
                assert!(
                    (hit.t as f64 - expected).abs() <= 1e-6 * expected,
                    "{ray:?}: {} vs {expected}",
                    hit.t
                );
                if marched_crossing(&iso, &ray, 0.01).is_some() {
                    coarse_found += 1;
                }
                // From the centre the inner wall is at 1 - h.
                let out = Ray::new(Vec3::ZERO, rng.unit_vector());
                let hit = iso.intersect(&out).unwrap();
                assert!((hit.t as f64 - (1.0 - half_thickness)).abs() < 1e-6);
            }
            if half_thickness < 1e-6 {
                // A fixed-step marcher (POV-Ray's approach) misses almost all of these.
                assert!(coarse_found < 20, "{coarse_found}");
            }
        }
        // A sphere of radius 1e-3 in a container 2e4 times larger.
        let iso = isosurface("x^2 + y^2 + z^2 - 1e-6", &[], cube(Vec3::ZERO, 10.0));
        let mut rng = Rng::new(5, 0);
        for _ in 0..300 {
            let origin = rng.unit_vector() * 9.0;
            let target = rng.unit_vector() * (rng.next_f32() * 0.9e-3);
            let ray = Ray::new(origin, (target - origin).normalize());
            let expected = sphere_t(&ray, DVec3::ZERO, 1e-3).unwrap();
            let hit = iso
                .intersect(&ray)
                .unwrap_or_else(|| panic!("missed {ray:?}"));
            assert!((hit.t as f64 - expected).abs() <= 1e-6 * expected);
        }
    }

    /// Random rays through `iso`'s container against the marching oracle: every hit is on the
    /// surface, no crossing the oracle finds is missed or passed, misses are real.
    fn check_against_oracle(iso: &Isosurface, seed: u64, rays: usize, step: f64) -> usize {
        let bounds = iso.bounds();
        let (center, half) = (bounds.center(), bounds.extent().max_element() * 0.5);
        let mut rng = Rng::new(seed, 0);
        let mut hits = 0;
        for index in 0..rays {
            let mut ray = random_ray_at(&mut rng, 2.0 * half, center, half);
            if index % 5 == 0 {
                ray.origin = rng.in_box(bounds.min, bounds.max);
            }
            let got = iso.intersect(&ray);
            let oracle = marched_crossing(iso, &ray, step);
            if let Some(hit) = got {
                hits += 1;
                check_hit_on_surface(iso, &ray, &hit, 1e-6);
                assert!(
                    iso.container.contains(ray.at(hit.t)) || {
                        let b = iso.container.bounds();
                        ray.at(hit.t).distance(b.center()) <= b.extent().length() * 0.5 + 1e-4
                    }
                );
            }
            match (got, oracle) {
                (Some(hit), Some(t)) => assert!(
                    hit.t as f64 <= t + 1e-6 * (1.0 + t),
                    "{ray:?}: passed the crossing at {t}, hit at {}",
                    hit.t
                ),
                (None, Some(t)) => panic!("{ray:?}: missed the crossing at {t}"),
                _ => {}
            }
        }
        hits
    }

    #[test]
    fn gyroid_in_a_sphere() {
        let iso = isosurface(
            "sin(x)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)",
            &[],
            Container::Sphere {
                center: Vec3::ZERO,
                radius: 3.0,
            },
        );
        let hits = check_against_oracle(&iso, 41, 800, 2e-3);
        assert!(hits > 400, "{hits}");
    }

    #[test]
    fn noise_displaced_blob() {
        let iso = isosurface(
            "x^2 + y^2 + z^2 - 1 + 0.4 * noise3d(3*x, 3*y, 3*z)",
            &[],
            cube(Vec3::ZERO, 1.6),
        );
        let hits = check_against_oracle(&iso, 43, 800, 2e-3);
        assert!(hits > 300, "{hits}");
        // The displaced surface really is displaced: not the unit sphere.
        let hit = iso
            .intersect(&Ray::new(Vec3::new(0.37, 0.21, -3.0), Vec3::Z))
            .unwrap();
        let expected = sphere_t(
            &Ray::new(Vec3::new(0.37, 0.21, -3.0), Vec3::Z),
            DVec3::ZERO,
            1.0,
        )
        .unwrap();
        assert!((hit.t as f64 - expected).abs() > 1e-3);
    }

    #[test]
    fn double_root_surface_is_found_by_tangent_leaves() {
        // (r^2 - 1)^2 touches 0 on the unit sphere without changing sign.
        let iso = isosurface("(x^2 + y^2 + z^2 - 1)^2", &[], cube(Vec3::ZERO, 1.5));
        let mut rng = Rng::new(3, 0);
        for _ in 0..300 {
            let ray = random_ray_at(&mut rng, 4.0, Vec3::ZERO, 0.6);
            let expected = sphere_t(&ray, DVec3::ZERO, 1.0);
            let hit = iso.intersect(&ray);
            match (hit, expected) {
                (Some(hit), Some(t)) => {
                    assert!(
                        (hit.t as f64 - t).abs() < 1e-5 * (1.0 + t),
                        "{} vs {t}",
                        hit.t
                    )
                }
                (None, None) => {}
                _ => panic!("{ray:?}: {hit:?} vs {expected:?}"),
            }
        }
    }

    #[test]
    fn jumps_and_open_containers() {
        // floor(x) < 0.5 for x < 1: the solid ends at the jump x = 1.
        let iso = isosurface("floor(x) - 0.5", &[], cube(Vec3::ZERO, 2.0));
        let hit = iso
            .intersect(&Ray::new(Vec3::new(-0.5, 0.2, 0.3), Vec3::X))
            .unwrap();
        assert!((hit.t - 1.5).abs() < 1e-6, "{}", hit.t);
        // A plane cut by the box: hits only inside it; the box walls are not surfaces.
        let plane = isosurface("z - 0.25", &[], cube(Vec3::ZERO, 1.0));
        let down = plane
            .intersect(&Ray::new(Vec3::new(0.5, 0.5, 2.0), -Vec3::Z))
            .unwrap();
        assert!((down.t - 1.75).abs() < 1e-6);
        let n = plane.surface(&Ray::new(Vec3::new(0.5, 0.5, 2.0), -Vec3::Z), &down);
        assert!((n.geometric_normal - Vec3::Z).length() < 1e-6);
        assert!(plane
            .intersect(&Ray::new(Vec3::new(1.5, 0.5, 2.0), -Vec3::Z))
            .is_none());
        assert!(plane
            .intersect(&Ray::new(Vec3::new(-3.0, 0.0, 0.0), Vec3::X))
            .is_none());
        // Where f is undefined (NaN) there is no surface: sqrt(x) - 0.5 is undefined for x < 0
        // and crosses 0 at x = 0.25 only (the edge of its domain at x = 0 is not drawn).
        let root = isosurface("sqrt(x) - 0.5", &[], cube(Vec3::ZERO, 1.0));
        let ray = Ray::new(Vec3::new(-0.9, 0.0, 0.0), Vec3::X);
        let hit = root.intersect(&ray).unwrap();
        assert!((hit.t - 1.15).abs() < 1e-6, "{}", hit.t);
        assert!(
            !root.contains(Vec3::new(-0.5, 0.0, 0.0)) && root.contains(Vec3::new(0.1, 0.0, 0.0))
        );
    }

    #[test]
    fn validation_bounds_and_contains() {
        let e = Arc::new(Expression::parse("x^2 + y^2 + z^2 - 1", &[]).unwrap());
        let box_of =
            |min: f32, max: f32| Container::Box(Aabb::new(Vec3::splat(min), Vec3::splat(max)));
        assert!(Isosurface::new(e.clone(), f32::NAN, box_of(-1.0, 1.0)).is_none());
        assert!(Isosurface::new(e.clone(), 0.0, box_of(1.0, -1.0)).is_none());
        assert!(Isosurface::new(e.clone(), 0.0, box_of(1.0, 1.0)).is_none());
        assert!(Isosurface::new(e.clone(), 0.0, box_of(-1.0, f32::INFINITY)).is_none());
        let sphere = |radius: f32| Container::Sphere {
            center: Vec3::ZERO,
            radius,
        };
        assert!(Isosurface::new(e.clone(), 0.0, sphere(0.0)).is_none());
        assert!(Isosurface::new(e.clone(), 0.0, sphere(f32::NAN)).is_none());
        let iso = Isosurface::new(e.clone(), 0.5, sphere(2.0)).unwrap();
        assert_eq!(iso.bounds(), Aabb::new(Vec3::splat(-2.0), Vec3::splat(2.0)));
        assert_eq!(iso.threshold(), 0.5);
        // Inside is f < threshold: |p|^2 < 1.5.
        assert!(iso.contains(Vec3::new(1.2, 0.0, 0.0)));
        assert!(!iso.contains(Vec3::new(1.25, 0.0, 0.0)));
        // The threshold moves the surface: radius sqrt(1.5) from z = -5.
        let hit = iso
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z))
            .unwrap();
        assert!((hit.t as f64 - (5.0 - 1.5f64.sqrt())).abs() < 1e-6);
        // Outside the container nothing is inside.
        let boxed = Isosurface::new(e, 10.0, box_of(-1.0, 1.0)).unwrap();
        assert!(boxed.contains(Vec3::splat(0.9)));
        assert!(!boxed.contains(Vec3::new(1.5, 0.0, 0.0)));
    }

    #[test]
    fn spans_match_the_analytic_sphere() {
        let iso = isosurface("x^2 + y^2 + z^2 - 1", &[], cube(Vec3::ZERO, 1.5));
        let sphere = Sphere::new(Vec3::ZERO, 1.0);
        let mut rng = Rng::new(51, 0);
        let (mut checked, mut grazes) = (0, 0);
        for index in 0..2000 {
            let mut ray = random_ray_at(&mut rng, 4.0, Vec3::ZERO, 1.2);
            if index % 3 == 0 {
                ray.origin = rng.unit_vector() * 0.9 * rng.next_f32();
            }
            if (line_distance(&ray, DVec3::ZERO) - 1.0).abs() < 1e-5 {
                grazes += 1;
                continue;
            }
            let (mut got, mut expected) = (Spans::new(), Spans::new());
            assert!(iso.spans(&ray, 7, &mut got));
            sphere.spans(&ray, 7, &mut expected);
            assert_eq!(
                got.len(),
                expected.len(),
                "{ray:?}: {got:?} vs {expected:?}"
            );
            for (a, b) in got.as_slice().iter().zip(expected.as_slice()) {
                checked += 1;
                // Complete spans: a ray starting inside gets the entry behind it.
                assert!((a.enter.t - b.enter.t).abs() < 1e-5 * (1.0 + b.enter.t.abs()));
                assert!((a.exit.t - b.exit.t).abs() < 1e-5 * (1.0 + b.exit.t.abs()));
                assert_eq!((a.enter.leaf, a.enter.part, a.exit.part), (7, 0, 0));
            }
        }
        assert!(checked > 1000 && grazes < 10, "{checked} {grazes}");
    }

    #[test]
    fn spans_are_closed_by_the_container_walls() {
        // The cube [-0.5, 0.5]^3 lies inside the unit ball (its corners are 0.87 away), so the
        // solid is the cube itself, bounded by walls only.
        let iso = isosurface("x^2 + y^2 + z^2 - 1", &[], cube(Vec3::ZERO, 0.5));
        let ray = Ray::new(Vec3::new(0.1, 0.2, -5.0), Vec3::Z);
        let mut spans = Spans::new();
        assert!(iso.spans(&ray, 0, &mut spans));
        let [span] = spans.as_slice() else {
            panic!("{spans:?}")
        };
        assert!((span.enter.t - 4.5).abs() < 1e-6 && (span.exit.t - 5.5).abs() < 1e-6);
        assert_eq!((span.enter.part, span.exit.part), (WALL_PART, WALL_PART));
        let entry = iso.surface(&ray, &span.enter.local_hit());
        assert_eq!(entry.geometric_normal, -Vec3::Z);
        let exit = iso.surface(&ray, &span.exit.local_hit());
        assert_eq!(exit.geometric_normal, Vec3::Z);
        // Drawn alone the walls are not there: no surface crossing inside the cube.
        assert!(iso.intersect(&ray).is_none());
        // Half in, half out of a sphere container: wall at entry, surface at exit.
        let iso = isosurface(
            "x^2 + y^2 + z^2 - 1",
            &[],
            Container::Sphere {
                center: Vec3::new(0.0, 0.0, -1.0),
                radius: 1.0,
            },
        );
        let mut spans = Spans::new();
        assert!(iso.spans(&ray, 0, &mut spans));
        let [span] = spans.as_slice() else {
            panic!("{spans:?}")
        };
        // The line (distance^2 0.05 from the axis) is inside the container for z in
        // [-1 - √0.95, -1 + √0.95] and inside the unit ball for |z| <= √0.95: the span enters
        // through the ball's surface at z = -√0.95 and leaves through the wall at -1 + √0.95.
        let root = 0.95f32.sqrt();
        assert!((span.enter.t - (5.0 - root)).abs() < 1e-5, "{span:?}");
        assert_eq!(span.enter.part, 0);
        assert!((span.exit.t - (4.0 + root)).abs() < 1e-5, "{span:?}");
        assert_eq!(span.exit.part, WALL_PART);
        let wall = iso.surface(&ray, &span.exit.local_hit());
        let expected = (ray.at(span.exit.t) - Vec3::new(0.0, 0.0, -1.0)).normalize();
        assert!(wall.geometric_normal.dot(expected) > 0.99999);
    }

    #[test]
    fn gyroid_spans_agree_with_contains() {
        let iso = isosurface(
            "sin(x)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)",
            &[],
            Container::Sphere {
                center: Vec3::ZERO,
                radius: 3.0,
            },
        );
        let mut rng = Rng::new(61, 0);
        let mut samples = 0;
        for _ in 0..300 {
            let mut ray = random_ray_at(&mut rng, 6.0, Vec3::ZERO, 2.5);
            ray.t_min = rng.next_f32() * 4.0;
            ray.t_max = ray.t_min + rng.next_f32() * 6.0;
            let mut spans = Spans::new();
            assert!(iso.spans(&ray, 0, &mut spans));
            let list = spans.as_slice();
            for pair in list.windows(2) {
                assert!(pair[0].exit.t < pair[1].enter.t, "sorted and disjoint");
            }
            for k in 0..=200 {
                let t = ray.t_min + (ray.t_max - ray.t_min) * k as f32 / 200.0;
                let near_boundary = list
                    .iter()
                    .any(|s| (s.enter.t - t).abs() < 1e-4 || (s.exit.t - t).abs() < 1e-4);
                if near_boundary {
                    continue;
                }
                samples += 1;
                assert_eq!(
                    spans.contains(t),
                    iso.contains(ray.at(t)),
                    "{ray:?} t={t}: {spans:?}"
                );
            }
        }
        assert!(samples > 50_000, "{samples}");
    }
}
