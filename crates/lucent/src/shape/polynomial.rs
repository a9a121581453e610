//! Real roots of polynomials of degree at most 4 inside an interval, in f64, without allocation.
//!
//! Method: recursion on derivatives. The real roots of p' split [lo, hi] into pieces on which p is
//! monotone, so each piece whose ends have strictly opposite signs holds exactly one simple root,
//! found by safeguarded Halley iteration (bisection whenever a step leaves the bracket or stalls).
//! Sign changes alone would miss a double root (a ray tangent to a surface: a local extremum that
//! touches zero), so a split point whose value lies within the rounding-error bound of its own
//! evaluation counts as a root too. A run of consecutive such points is one (multiple) root,
//! reported once, at its first point. Nothing divides by the leading coefficient, so a tiny
//! leading coefficient (a polynomial that is nearly of lower degree) is harmless.
//!
//! The split points of quadratics and cubics come in closed form (their derivatives are linear
//! and quadratic); those of a quartic are the roots of its cubic derivative, found by the same
//! method. The walk is lazy, so a caller that wants only the first acceptable root (a ray's hit)
//! never pays for the pieces beyond it. Simple roots come out to the accuracy their conditioning
//! allows in f64 (about eps sum |c_i| |x|^i / |p'(x)|).

/// The highest degree handled.
pub const MAX_DEGREE: usize = 4;

/// Rounding-error bound of a Horner evaluation per degree, in units of f64::EPSILON times
/// sum |c_i| |x|^i. Higham's bound is 2 n eps; twice that leaves room for the rounding of the
/// coefficients themselves.
const ZERO_TOLERANCE_PER_DEGREE: f64 = 4.0 * f64::EPSILON;

/// Safeguarded Halley iteration converges in a few steps; this cap only bounds pathological cases.
const MAX_ITERATIONS: usize = 64;

/// c[0] + c[1] x + ... + c[degree] x^degree with c[degree] != 0 (or the zero polynomial).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polynomial {
    coefficients: [f64; MAX_DEGREE + 1],
    degree: usize,
}

/// Real roots in ascending order; at most [`MAX_DEGREE`].
// The all-roots half of the API serves the tests so far (the torus only needs its first root).
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Roots {
    values: [f64; MAX_DEGREE],
    len: usize,
}

#[cfg_attr(not(test), allow(dead_code))]
impl Roots {
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }

    /// False once full: a polynomial of degree n never yields more than n roots (each root owns one
    /// of the n monotone pieces), so this only guards against the impossible.
    fn push(&mut self, root: f64) -> bool {
        if self.len < MAX_DEGREE {
            self.values[self.len] = root;
            self.len += 1;
        }
        self.len < MAX_DEGREE
    }
}

impl std::ops::Deref for Roots {
    type Target = [f64];

    fn deref(&self) -> &[f64] {
        self.as_slice()
    }
}

/// Value, first and second derivative, and the rounding-error bound of the value at one point.
#[derive(Clone, Copy, Debug)]
struct Evaluation {
    value: f64,
    slope: f64,
    curvature: f64,
    error_bound: f64,
}

impl Evaluation {
    /// -1, 0 or 1; 0 when the value cannot be told apart from zero.
    #[inline(always)]
    fn sign(&self) -> i32 {
        if self.value.abs() <= self.error_bound {
            0
        } else if self.value > 0.0 {
            1
        } else {
            -1
        }
    }
}

impl Polynomial {
    /// From coefficients in ascending order (constant term first). None for more than
    /// `MAX_DEGREE + 1` coefficients, none at all, or a non-finite one. Leading zeros are dropped.
    pub fn new(coefficients: &[f64]) -> Option<Self> {
        if coefficients.is_empty()
            || coefficients.len() > MAX_DEGREE + 1
            || !coefficients.iter().all(|c| c.is_finite())
        {
            return None;
        }
        let mut stored = [0.0; MAX_DEGREE + 1];
        stored[..coefficients.len()].copy_from_slice(coefficients);
        let degree = coefficients.iter().rposition(|&c| c != 0.0).unwrap_or(0);
        Some(Polynomial {
            coefficients: stored,
            degree,
        })
    }

    #[cfg_attr(not(test), allow(dead_code))]
    pub fn degree(&self) -> usize {
        self.degree
    }

    #[cfg_attr(not(test), allow(dead_code))]
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients[..=self.degree]
    }

    #[cfg_attr(not(test), allow(dead_code))]
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.coefficients[..self.degree]
            .iter()
            .rev()
            .fold(self.coefficients[self.degree], |value, &c| value * x + c)
    }

    /// Horner's scheme for the value and two derivatives, with sum |c_i| |x|^i for the error bound.
    #[inline(always)]
    fn evaluate(&self, x: f64) -> Evaluation {
        let c = &self.coefficients;
        let n = self.degree;
        let ax = x.abs();
        let mut value = c[n];
        let mut slope = 0.0;
        let mut half_curvature = 0.0;
        let mut magnitude = c[n].abs();
        for &ci in c[..n].iter().rev() {
            half_curvature = half_curvature * x + slope;
            slope = slope * x + value;
            value = value * x + ci;
            magnitude = magnitude * ax + ci.abs();
        }
        Evaluation {
            value,
            slope,
            curvature: 2.0 * half_curvature,
            error_bound: ZERO_TOLERANCE_PER_DEGREE * n.max(1) as f64 * magnitude,
        }
    }

    pub fn derivative(&self) -> Polynomial {
        let mut coefficients = [0.0; MAX_DEGREE + 1];
        for i in 1..=self.degree {
            coefficients[i - 1] = i as f64 * self.coefficients[i];
        }
        Polynomial {
            coefficients,
            degree: self.degree.saturating_sub(1),
        }
    }

    /// All real roots in [lo, hi], ascending, multiple roots once. Infinite ends are replaced by
    /// Cauchy's bound on the roots. Constants (the zero polynomial included: it has no isolated
    /// roots) and empty or NaN intervals give none.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn roots_in(&self, lo: f64, hi: f64) -> Roots {
        let mut roots = Roots::default();
        if let Some((lo, hi)) = self.search_interval(lo, hi) {
            self.scan(lo, hi, &mut |root| roots.push(root));
        }
        roots
    }

    /// The smallest root in [lo, hi] that `accept` takes; roots are offered in ascending order and
    /// those above the accepted one are never refined (the cheap path of a ray query).
    #[inline]
    pub fn first_root_in(
        &self,
        lo: f64,
        hi: f64,
        mut accept: impl FnMut(f64) -> bool,
    ) -> Option<f64> {
        let (lo, hi) = self.search_interval(lo, hi)?;
        let mut found = None;
        self.scan(lo, hi, &mut |root| {
            if accept(root) {
                found = Some(root);
                false
            } else {
                true
            }
        });
        found
    }

    /// [lo, hi] with infinite ends clamped to Cauchy's bound 1 + max |c_i / c_n|; None when empty.
    #[inline(always)]
    fn search_interval(&self, mut lo: f64, mut hi: f64) -> Option<(f64, f64)> {
        if self.degree == 0 || !(lo <= hi) {
            return None;
        }
        if lo.is_infinite() || hi.is_infinite() {
            let lead = self.coefficients[self.degree].abs();
            let largest = self.coefficients[..self.degree]
                .iter()
                .fold(0.0f64, |m, c| m.max(c.abs() / lead));
            let bound = 1.0 + largest;
            lo = lo.max(-bound);
            hi = hi.min(bound);
        }
        (lo.is_finite() && hi.is_finite() && lo <= hi).then_some((lo, hi))
    }

    /// Offers the roots in [lo, hi] (finite, lo <= hi) to `visit` in ascending order until it
    /// returns false; returns false when it did. Lazy: the critical points are found one at a time,
    /// in order, and the walk stops with the visitor, so a ray's first hit never pays for the
    /// pieces beyond it.
    fn scan(&self, lo: f64, hi: f64, visit: &mut dyn FnMut(f64) -> bool) -> bool {
        let mut walk = Walk::new(self, lo);
        if !walk.visit_start(visit) {
            return false;
        }
        let inside = self.critical_points(lo, hi, &mut |critical| {
            !(critical < hi) || walk.advance(critical, visit)
        });
        inside && walk.advance(hi, visit)
    }

    /// Points that split [lo, hi] into pieces where p is monotone, ascending, offered to `visit`
    /// (which may be offered points outside (lo, hi) and ignores them). Degrees 2 and 3 use the
    /// closed forms of the derivative's roots: only the pieces' monotony depends on them, and near
    /// a double root of p', where the closed form loses precision, p is flat to rounding anyway.
    fn critical_points(&self, lo: f64, hi: f64, visit: &mut dyn FnMut(f64) -> bool) -> bool {
        let c = &self.coefficients;
        match self.degree {
            0 | 1 => true,
            2 => visit(-c[1] / (2.0 * c[2])),
            3 => {
                // p' = a x^2 + b x + c, solved without cancellation; with no real roots the vertex
                // still splits harmlessly.
                let (a, b, c) = (3.0 * c[3], 2.0 * c[2], c[1]);
                let discriminant = b * b - 4.0 * a * c;
                if !(discriminant > 0.0) {
                    return visit(-b / (2.0 * a));
                }
                let q = -0.5 * (b + discriminant.sqrt().copysign(b));
                let (r0, r1) = (q / a, c / q);
                let (first, second) = if r0 <= r1 { (r0, r1) } else { (r1, r0) };
                visit(first) && visit(second)
            }
            _ => self.derivative().scan(lo, hi, visit),
        }
    }

    /// The root in (a, b), where p is monotone and p(a) = value_at_a and p(b) = value_at_b have
    /// opposite signs: a regula falsi start, then Halley steps inside the bracket, bisection when
    /// a step would leave it or not halve the step before the last (Numerical Recipes' rtsafe).
    fn refine(&self, mut a: f64, mut b: f64, value_at_a: f64, value_at_b: f64) -> f64 {
        let negative_at_a = value_at_a < 0.0;
        let x_tolerance = 2.0 * f64::EPSILON * (a.abs() + b.abs());
        let secant = a - value_at_a * (b - a) / (value_at_b - value_at_a);
        let mut x = if secant > a && secant < b {
            secant
        } else {
            0.5 * (a + b)
        };
        let mut step = b - a;
        let mut step_before = step;
        for _ in 0..MAX_ITERATIONS {
            let here = self.evaluate(x);
            if here.value == 0.0 {
                return x;
            }
            if (here.value < 0.0) == negative_at_a {
                a = x;
            } else {
                b = x;
            }
            // Halley's step (Newton corrected for curvature: cubic convergence); plain Newton when
            // the correction would flip its direction.
            let denominator = 2.0 * here.slope * here.slope - here.value * here.curvature;
            let proposed_step = if denominator > 0.0 {
                2.0 * here.value * here.slope / denominator
            } else {
                here.value / here.slope
            };
            let proposed = x - proposed_step;
            let inside = proposed > a && proposed < b;
            if here.value.abs() <= here.error_bound {
                // Within the bound of the noise: one last step gains what the actual rounding
                // (usually far below the bound) allows.
                return if inside { proposed } else { x };
            }
            let converging = (2.0 * proposed_step).abs() <= step_before.abs();
            step_before = step;
            if inside && converging {
                step = proposed_step;
                x = proposed;
            } else {
                step = 0.5 * (b - a);
                x = a + step;
            }
            if step.abs() <= x_tolerance || b - a <= x_tolerance {
                return x;
            }
        }
        x
    }
}

/// The walk along the split points of one polynomial: each piece whose ends have strictly
/// opposite signs yields its root; each run of consecutive numerically zero points yields its
/// first point.
struct Walk<'a> {
    polynomial: &'a Polynomial,
    x: f64,
    here: Evaluation,
    in_zero_run: bool,
}

impl<'a> Walk<'a> {
    #[inline(always)]
    fn new(polynomial: &'a Polynomial, lo: f64) -> Self {
        Walk {
            polynomial,
            x: lo,
            here: polynomial.evaluate(lo),
            in_zero_run: false,
        }
    }

    #[inline(always)]
    fn visit_start(&mut self, visit: &mut dyn FnMut(f64) -> bool) -> bool {
        if self.here.sign() == 0 {
            self.in_zero_run = true;
            return visit(self.x);
        }
        true
    }

    /// Moves to the next split point `x`; points at or before the current one are ignored.
    #[inline(always)]
    fn advance(&mut self, x: f64, visit: &mut dyn FnMut(f64) -> bool) -> bool {
        if !(x > self.x) {
            return true;
        }
        let next = self.polynomial.evaluate(x);
        let sign = next.sign();
        let before = std::mem::replace(&mut self.here, next);
        let start = std::mem::replace(&mut self.x, x);
        if before.sign() * sign < 0
            && !visit(self.polynomial.refine(start, x, before.value, next.value))
        {
            return false;
        }
        if sign == 0 {
            let first_of_run = !self.in_zero_run;
            self.in_zero_run = true;
            if first_of_run && !visit(x) {
                return false;
            }
        } else {
            self.in_zero_run = false;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Expands prod (x - r_i) times `scale`, ascending coefficients.
    fn from_roots(roots: &[f64], scale: f64) -> Polynomial {
        let mut c = [0.0; MAX_DEGREE + 1];
        c[0] = scale;
        for (n, &r) in roots.iter().enumerate() {
            // Multiply by (x - r): shift up, subtract r times the old.
            for i in (0..=n + 1).rev() {
                let shifted = if i > 0 { c[i - 1] } else { 0.0 };
                c[i] = shifted - r * c[i];
            }
        }
        Polynomial::new(&c[..=roots.len()]).unwrap()
    }

    fn assert_roots(found: &[f64], expected: &[f64], tolerance: f64) {
        assert_eq!(found.len(), expected.len(), "{found:?} vs {expected:?}");
        for (f, e) in found.iter().zip(expected) {
            assert!((f - e).abs() <= tolerance, "{found:?} vs {expected:?}");
        }
    }

    #[test]
    fn construction_trims_leading_zeros_and_rejects_bad_input() {
        let p = Polynomial::new(&[1.0, 2.0, 0.0, 0.0]).unwrap();
        assert_eq!(p.degree(), 1);
        assert_eq!(p.coefficients(), &[1.0, 2.0]);
        assert!(Polynomial::new(&[]).is_none());
        assert!(Polynomial::new(&[1.0; 6]).is_none());
        assert!(Polynomial::new(&[1.0, f64::NAN]).is_none());
        assert!(Polynomial::new(&[1.0, f64::INFINITY]).is_none());
        // 3 - 2x + x^3 at 2: 3 - 4 + 8 = 7.
        assert_eq!(
            Polynomial::new(&[3.0, -2.0, 0.0, 1.0]).unwrap().eval(2.0),
            7.0
        );
        // d/dx (3 - 2x + x^3) = -2 + 3x^2.
        let d = Polynomial::new(&[3.0, -2.0, 0.0, 1.0])
            .unwrap()
            .derivative();
        assert_eq!(d.coefficients(), &[-2.0, 0.0, 3.0]);
    }

    #[test]
    fn simple_roots_of_each_degree() {
        let linear = Polynomial::new(&[-3.0, 2.0]).unwrap();
        assert_roots(&linear.roots_in(-10.0, 10.0), &[1.5], 1e-15);
        let quadratic = from_roots(&[-1.0, 2.0], 3.0);
        assert_roots(&quadratic.roots_in(-10.0, 10.0), &[-1.0, 2.0], 1e-14);
        let cubic = from_roots(&[-2.0, 0.5, 4.0], -0.25);
        assert_roots(&cubic.roots_in(-10.0, 10.0), &[-2.0, 0.5, 4.0], 1e-13);
        let quartic = from_roots(&[1.0, 2.0, 3.0, 4.0], 1.0);
        assert_roots(&quartic.roots_in(0.0, 5.0), &[1.0, 2.0, 3.0, 4.0], 1e-13);
        // x^2 + 1 and x^4 + 1 have no real roots.
        assert!(Polynomial::new(&[1.0, 0.0, 1.0])
            .unwrap()
            .roots_in(-9.0, 9.0)
            .is_empty());
        assert!(Polynomial::new(&[1.0, 0.0, 0.0, 0.0, 1.0])
            .unwrap()
            .roots_in(-9.0, 9.0)
            .is_empty());
    }

    #[test]
    fn interval_ends_are_respected_and_roots_on_them_count() {
        let quartic = from_roots(&[1.0, 2.0, 3.0, 4.0], 1.0);
        assert_roots(&quartic.roots_in(1.5, 3.5), &[2.0, 3.0], 1e-13);
        // Roots exactly on the ends are inside the closed interval.
        assert_roots(&quartic.roots_in(2.0, 3.0), &[2.0, 3.0], 1e-13);
        assert!(quartic.roots_in(4.5, 9.0).is_empty());
        // A degenerate interval holds only its point.
        assert_roots(&quartic.roots_in(3.0, 3.0), &[3.0], 0.0);
        assert!(quartic.roots_in(3.1, 3.1).is_empty());
        // Reversed and NaN intervals are empty.
        assert!(quartic.roots_in(5.0, 0.0).is_empty());
        assert!(quartic.roots_in(f64::NAN, 5.0).is_empty());
        // Infinite ends: Cauchy's bound keeps the search finite.
        assert_roots(
            &quartic.roots_in(f64::NEG_INFINITY, f64::INFINITY),
            &[1.0, 2.0, 3.0, 4.0],
            1e-13,
        );
        assert_roots(&quartic.roots_in(2.5, f64::INFINITY), &[3.0, 4.0], 1e-13);
    }

    #[test]
    fn constants_have_no_roots() {
        assert!(Polynomial::new(&[2.0])
            .unwrap()
            .roots_in(-1.0, 1.0)
            .is_empty());
        assert!(Polynomial::new(&[0.0, 0.0])
            .unwrap()
            .roots_in(-1.0, 1.0)
            .is_empty());
    }

    #[test]
    fn double_and_higher_roots_are_found_once() {
        // (x - 1)^2 (x - 3)(x + 2): the double root at 1 is a tangency, no sign change.
        let p = from_roots(&[1.0, 1.0, 3.0, -2.0], 1.0);
        assert_roots(&p.roots_in(-5.0, 5.0), &[-2.0, 1.0, 3.0], 1e-12);
        // A double root that is not representable: (x - 0.1)^2 (x^2 + 1).
        let c = from_roots(&[0.1, 0.1], 1.0);
        let c = c.coefficients();
        // Multiply by (x^2 + 1).
        let p = Polynomial::new(&[c[0], c[1], c[2] + c[0], c[1], c[2]]).unwrap();
        let roots = p.roots_in(-5.0, 5.0);
        assert_eq!(roots.len(), 1, "{roots:?}");
        assert!((roots[0] - 0.1).abs() < 1e-7, "{roots:?}");
        // Two double roots: (x - 0.3)^2 (x + 0.7)^2, all positive or zero.
        let p = from_roots(&[0.3, 0.3, -0.7, -0.7], 2.0);
        let roots = p.roots_in(-5.0, 5.0);
        assert_roots(&roots, &[-0.7, 0.3], 1e-7);
        // A quadruple root: the flat region around it is one root.
        let p = from_roots(&[0.3; 4], 1.0);
        let roots = p.roots_in(-5.0, 5.0);
        assert_eq!(roots.len(), 1, "{roots:?}");
        assert!((roots[0] - 0.3).abs() < 1e-3, "{roots:?}");
        // A triple root: (x - 2)^3 (x + 1).
        let p = from_roots(&[2.0, 2.0, 2.0, -1.0], 1.0);
        let roots = p.roots_in(-5.0, 5.0);
        assert_roots(&roots, &[-1.0, 2.0], 1e-4);
    }

    #[test]
    fn nearly_double_roots_just_below_zero_give_two_roots() {
        // (x - 1)^2 - 1e-8 has roots 1 +- 1e-4; the local minimum is clearly below the noise.
        let p = Polynomial::new(&[1.0 - 1e-8, -2.0, 1.0]).unwrap();
        // A slope of 2e-4 at the roots: eps / 2e-4 is about 1e-12.
        assert_roots(&p.roots_in(-5.0, 5.0), &[1.0 - 1e-4, 1.0 + 1e-4], 1e-10);
        // (x - 1)^2 + 1e-8 has none.
        let p = Polynomial::new(&[1.0 + 1e-8, -2.0, 1.0]).unwrap();
        assert!(p.roots_in(-5.0, 5.0).is_empty());
    }

    #[test]
    fn clustered_roots_are_resolved() {
        // Four roots 1e-2 apart: the extrema between them are about 1e-6, far above the noise.
        // Clustered roots are ill-conditioned (rounding the coefficients alone moves them by about
        // eps sum |c_i| / |p'|), hence the looser tolerance than for separated roots.
        let roots = [1.0, 1.01, 1.02, 1.03];
        let p = from_roots(&roots, 1.0);
        assert_roots(&p.roots_in(0.0, 2.0), &roots, 1e-8);
        // 1e-3 apart: extrema about 1e-12, still resolved, the roots to about 1e-6.
        let roots = [1.0, 1.001, 1.002, 1.003];
        let p = from_roots(&roots, 1.0);
        assert_roots(&p.roots_in(0.0, 2.0), &roots, 1e-5);
        // Two roots 1e-7 apart sit at the noise level: reported once or twice, all close.
        let p = from_roots(&[0.5, 0.5 + 1e-7, -1.0, 3.0], 1.0);
        let found = p.roots_in(0.0, 2.0);
        assert!(!found.is_empty() && found.len() <= 2, "{found:?}");
        assert!(found.iter().all(|r| (r - 0.5).abs() < 1e-6), "{found:?}");
    }

    #[test]
    fn tiny_leading_coefficient_is_harmless() {
        // 1e-20 x^4 + x - 1: nearly linear; the root near 1 is found without dividing by 1e-20.
        let p = Polynomial::new(&[-1.0, 1.0, 0.0, 0.0, 1e-20]).unwrap();
        assert_roots(&p.roots_in(-10.0, 10.0), &[1.0], 1e-12);
    }

    #[test]
    fn first_root_skips_refused_roots_in_order() {
        let p = from_roots(&[1.0, 2.0, 3.0, 4.0], 1.0);
        assert!((p.first_root_in(0.0, 5.0, |_| true).unwrap() - 1.0).abs() < 1e-13);
        assert!((p.first_root_in(0.0, 5.0, |r| r > 2.5).unwrap() - 3.0).abs() < 1e-13);
        let mut offered = Vec::new();
        assert!(p
            .first_root_in(0.0, 5.0, |r| {
                offered.push(r);
                false
            })
            .is_none());
        assert_roots(&offered, &[1.0, 2.0, 3.0, 4.0], 1e-13);
    }

    #[test]
    fn random_polynomials_with_known_roots() {
        // Real roots at random plus a complex pair (a quadratic factor without real roots).
        let mut rng = Rng::new(11, 0);
        for _ in 0..2000 {
            let real_count = (rng.next_u32() % 3) as usize * 2;
            let mut roots = [0.0; 4];
            for r in roots.iter_mut().take(real_count) {
                *r = (rng.next_f32() as f64 - 0.5) * 8.0;
            }
            let roots = &mut roots[..real_count];
            roots.sort_by(f64::total_cmp);
            if roots.windows(2).any(|w| w[1] - w[0] < 1e-2) {
                continue;
            }
            let base = from_roots(roots, 1.0 + rng.next_f32() as f64);
            let p = if real_count == 4 {
                base
            } else {
                // Times ((x - m)^2 + s^2).
                let m = (rng.next_f32() as f64 - 0.5) * 8.0;
                let s = 0.05 + rng.next_f32() as f64;
                let q = [m * m + s * s, -2.0 * m, 1.0];
                let b = base.coefficients();
                let mut c = [0.0; 5];
                for (i, bi) in b.iter().enumerate() {
                    for (j, qj) in q.iter().enumerate() {
                        c[i + j] += bi * qj;
                    }
                }
                Polynomial::new(&c[..b.len() + 2]).unwrap()
            };
            assert_roots(&p.roots_in(-5.0, 5.0), roots, 1e-9);
        }
    }

    #[test]
    fn random_polynomials_agree_with_brute_force_sampling() {
        let mut rng = Rng::new(12, 0);
        let samples = 20_000;
        let (lo, hi) = (-3.0, 3.0);
        for _ in 0..300 {
            let degree = 1 + (rng.next_u32() % 4) as usize;
            let mut c = [0.0; 5];
            for ci in c.iter_mut().take(degree + 1) {
                *ci = (rng.next_f32() as f64 - 0.5) * 4.0;
            }
            let Some(p) = Polynomial::new(&c[..=degree]) else {
                continue;
            };
            let found = p.roots_in(lo, hi);
            assert!(found.windows(2).all(|w| w[0] < w[1]), "ascending {found:?}");
            for &root in found.iter() {
                let magnitude: f64 = c
                    .iter()
                    .enumerate()
                    .map(|(i, ci)| ci.abs() * root.abs().powi(i as i32))
                    .sum();
                assert!(p.eval(root).abs() <= 1e-12 * magnitude, "{root} of {c:?}");
            }
            // Every sampled sign change brackets a found root.
            let step = (hi - lo) / samples as f64;
            let mut previous = p.eval(lo);
            for i in 1..=samples {
                let x = lo + step * i as f64;
                let value = p.eval(x);
                if previous * value < 0.0 {
                    let (a, b) = (x - step, x);
                    assert!(
                        found.iter().any(|&r| r >= a - 1e-12 && r <= b + 1e-12),
                        "sign change in [{a}, {b}] of {c:?} not found: {found:?}"
                    );
                }
                previous = value;
            }
        }
    }
}
