//! Interval arithmetic: closed intervals of reals with every operation of the language enclosed
//! soundly and rounded outward, so an expression run on the intervals of a box encloses every
//! value it takes there. Monotone functions map endpoints, sin/cos/tan find the extrema and
//! poles inside, division by an interval holding 0 gives the whole line, pow handles every sign
//! case, floor/ceil/mod enclose their jumps, noise uses its derivative bounds.

use super::program::Algebra;
use super::MAX_INTEGER_EXPONENT;
use crate::texture::noise::noise3_interval_f64;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// A closed interval [lo, hi] of reals, possibly unbounded. Empty is both ends NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

/// Relative outward rounding: 2 ulps, more than the error of one correctly rounded operation
/// (half an ulp) or of the platform's sin, exp, ... (under one ulp).
const RELATIVE_SLACK: f64 = 4.0 * f64::EPSILON;

#[inline(always)]
fn round_down(x: f64) -> f64 {
    if x.is_finite() {
        x - (x.abs() * RELATIVE_SLACK + f64::MIN_POSITIVE)
    } else {
        x
    }
}

#[inline(always)]
fn round_up(x: f64) -> f64 {
    if x.is_finite() {
        x + (x.abs() * RELATIVE_SLACK + f64::MIN_POSITIVE)
    } else {
        x
    }
}

/// [lo, hi] rounded outward; a NaN end (from inf - inf, 0 * inf) becomes unbounded.
#[inline(always)]
pub(super) fn outward(lo: f64, hi: f64) -> Interval {
    Interval {
        lo: if lo.is_nan() {
            f64::NEG_INFINITY
        } else {
            round_down(lo)
        },
        hi: if hi.is_nan() {
            f64::INFINITY
        } else {
            round_up(hi)
        },
    }
}

/// Product of interval ends with 0 * inf = 0 (the set {0} * anything is {0}).
#[inline(always)]
fn end_product(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        a * b
    }
}

impl Interval {
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };
    pub const EMPTY: Interval = Interval {
        lo: f64::NAN,
        hi: f64::NAN,
    };
    pub(super) const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };

    /// The interval between a and b, in either order.
    pub fn new(a: f64, b: f64) -> Interval {
        if a <= b {
            Interval { lo: a, hi: b }
        } else if b < a {
            Interval { lo: b, hi: a }
        } else {
            Interval::EMPTY
        }
    }

    pub fn point(x: f64) -> Interval {
        Interval { lo: x, hi: x }
    }

    pub fn is_empty(self) -> bool {
        !(self.lo <= self.hi)
    }

    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Both ends finite (an empty interval is not).
    pub fn is_bounded(self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }

    pub fn width(self) -> f64 {
        self.hi - self.lo
    }

    pub fn midpoint(self) -> f64 {
        0.5 * self.lo + 0.5 * self.hi
    }

    /// The largest |x| in the interval.
    pub fn magnitude(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// The smallest interval holding both.
    pub fn hull(self, other: Interval) -> Interval {
        if self.is_empty() {
            return other;
        }
        if other.is_empty() {
            return self;
        }
        Interval {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
        }
    }

    /// The common part (empty when disjoint).
    pub fn intersection(self, other: Interval) -> Interval {
        let result = Interval {
            lo: self.lo.max(other.lo),
            hi: self.hi.min(other.hi),
        };
        if result.is_empty() || self.is_empty() || other.is_empty() {
            Interval::EMPTY
        } else {
            result
        }
    }

    /// Is there a point phase + k period (integer k) in the interval? Conservatively true when
    /// one lies within rounding distance of an end.
    fn meets_phase(self, phase: f64, period: f64) -> bool {
        let slack = 1e-14 * self.magnitude() + 1e-300;
        let k = ((self.lo - phase) / period).ceil();
        let first = phase + k * period;
        first <= self.hi + slack || first - period >= self.lo - slack
    }

    /// sin or cos over the interval: the ends' values and any maximum (at `peak` + 2kπ) or
    /// minimum (`peak` + π + 2kπ) inside.
    fn periodic(self, f: fn(f64) -> f64, peak: f64) -> Interval {
        if self.is_empty() {
            return self;
        }
        // Beyond 1e9 (or over a full period) there is no precision to locate extrema.
        if !(self.width() < TAU) || self.magnitude() > 1e9 {
            return Interval { lo: -1.0, hi: 1.0 };
        }
        let (a, b) = (f(self.lo), f(self.hi));
        let hi = if self.meets_phase(peak, TAU) {
            1.0
        } else {
            round_up(a.max(b)).min(1.0)
        };
        let lo = if self.meets_phase(peak + PI, TAU) {
            -1.0
        } else {
            round_down(a.min(b)).max(-1.0)
        };
        Interval { lo, hi }
    }

    /// Is the box of (y, x) = (self, x) touching atan2's cut, the half-line y = 0, x <= 0 (or the
    /// origin)? There atan2 jumps between -π and π.
    pub(super) fn touches_atan2_cut(self, x: Interval) -> bool {
        self.lo <= 0.0 && self.hi >= 0.0 && x.lo <= 0.0
    }

    /// If the truncated quotient a / b is one integer k over the whole box, k.
    pub(super) fn constant_truncated_quotient(self, b: Interval) -> Option<f64> {
        if !(b.lo > 0.0 || b.hi < 0.0) {
            return None;
        }
        let quotient = Algebra::div(self, b);
        let (k_lo, k_hi) = (quotient.lo.trunc(), quotient.hi.trunc());
        (k_lo == k_hi && k_lo.is_finite()).then_some(k_lo)
    }

    /// |a| to the powers in `exponents`, for a >= 0 given as the interval `base`: x^y is monotone
    /// in each argument, so the extremes are at the corners.
    fn corner_powers(base: Interval, exponents: Interval) -> Interval {
        let corners = [
            base.lo.powf(exponents.lo),
            base.lo.powf(exponents.hi),
            base.hi.powf(exponents.lo),
            base.hi.powf(exponents.hi),
        ];
        let lo = corners.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        outward(lo, hi)
    }
}

impl Algebra for Interval {
    const FILL: Interval = Interval::ZERO;

    fn constant(value: f64) -> Interval {
        Interval::point(value)
    }

    fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }

    fn add(self, b: Interval) -> Interval {
        if self.is_empty() || b.is_empty() {
            return Interval::EMPTY;
        }
        outward(self.lo + b.lo, self.hi + b.hi)
    }

    fn sub(self, b: Interval) -> Interval {
        if self.is_empty() || b.is_empty() {
            return Interval::EMPTY;
        }
        outward(self.lo - b.hi, self.hi - b.lo)
    }

    fn mul(self, b: Interval) -> Interval {
        if self.is_empty() || b.is_empty() {
            return Interval::EMPTY;
        }
        let p = [
            end_product(self.lo, b.lo),
            end_product(self.lo, b.hi),
            end_product(self.hi, b.lo),
            end_product(self.hi, b.hi),
        ];
        outward(
            p[0].min(p[1]).min(p[2]).min(p[3]),
            p[0].max(p[1]).max(p[2]).max(p[3]),
        )
    }

    fn div(self, b: Interval) -> Interval {
        if self.is_empty() || b.is_empty() {
            return Interval::EMPTY;
        }
        if b.lo <= 0.0 && b.hi >= 0.0 {
            return Interval::ENTIRE;
        }
        // inf / inf is NaN and dropped by min/max; all four NaN leaves NaN, which `outward`
        // widens to the whole line.
        let q = [
            self.lo / b.lo,
            self.lo / b.hi,
            self.hi / b.lo,
            self.hi / b.hi,
        ];
        outward(
            q[0].min(q[1]).min(q[2]).min(q[3]),
            q[0].max(q[1]).max(q[2]).max(q[3]),
        )
    }

    fn powi(self, n: i32) -> Interval {
        if n == 0 {
            return Interval::point(1.0);
        }
        if self.is_empty() {
            return self;
        }
        let m = n.unsigned_abs() as i32;
        let (a, b) = (self.lo.powi(m), self.hi.powi(m));
        let (lo, hi) = if m % 2 == 1 || self.lo >= 0.0 {
            (a, b)
        } else if self.hi <= 0.0 {
            (b, a)
        } else {
            (0.0, a.max(b))
        };
        // Repeated squaring doubles the relative error of each squared factor, so the result
        // is within about m ulps (relative m * eps).
        let roundings = m as f64 + 2.0;
        let slack = |x: f64| x.abs() * roundings * f64::EPSILON + f64::MIN_POSITIVE;
        let lo = if lo.is_finite() { lo - slack(lo) } else { lo };
        let hi = if hi.is_finite() { hi + slack(hi) } else { hi };
        // Even powers stay >= 0.
        let power = Interval {
            lo: if m % 2 == 0 { lo.max(0.0) } else { lo },
            hi,
        };
        if n > 0 {
            return power;
        }
        // Negative n: 1 / a^m (the platform's powi divides the same way).
        if power.lo > 0.0 || power.hi < 0.0 {
            outward(1.0 / power.hi, 1.0 / power.lo)
        } else if m % 2 == 0 {
            Interval {
                lo: round_down(1.0 / power.hi).max(0.0),
                hi: f64::INFINITY,
            }
        } else {
            Interval::ENTIRE
        }
    }

    fn pow(self, exponent: Interval) -> Interval {
        // powf(a, 0) = 1 and powf(1, b) = 1 even for NaN a or b.
        if self.is_empty() || exponent.is_empty() {
            let one = (self.is_empty() && exponent.contains(0.0))
                || (exponent.is_empty() && self.contains(1.0));
            return if one {
                Interval::point(1.0)
            } else {
                Interval::EMPTY
            };
        }
        if exponent.lo == exponent.hi
            && exponent.lo.fract() == 0.0
            && exponent.lo.abs() <= MAX_INTEGER_EXPONENT
        {
            // powf follows the sign rules of integer powers: enclose as one (one more outward
            // step for the difference between powf's and powi's rounding).
            let integer = self.powi(exponent.lo as i32);
            return if integer.is_empty() {
                integer
            } else {
                outward(integer.lo, integer.hi)
            };
        }
        let mut result = Interval::EMPTY;
        // Non-negative bases: every exponent is defined.
        let nonnegative = self.intersection(Interval {
            lo: 0.0,
            hi: f64::INFINITY,
        });
        if !nonnegative.is_empty() {
            result = Interval::corner_powers(nonnegative, exponent);
        }
        // Negative bases: defined for integer exponents only, with either sign; -0 counts (its
        // odd negative powers are -inf).
        if self.lo <= 0.0 && exponent.hi.floor() >= exponent.lo {
            let magnitudes = Interval {
                lo: (-self.hi).max(0.0),
                hi: -self.lo,
            };
            let size = Interval::corner_powers(magnitudes, exponent).hi;
            result = result.hull(Interval {
                lo: -size,
                hi: size,
            });
        }
        // IEEE defines (-inf)^b for every b: 0 for b < 0, 1 for b = 0, inf for b > 0.
        if self.lo == f64::NEG_INFINITY {
            let hi = if exponent.hi > 0.0 {
                f64::INFINITY
            } else if exponent.hi == 0.0 {
                1.0
            } else {
                0.0
            };
            result = result.hull(Interval { lo: 0.0, hi });
        }
        result
    }

    fn sqrt(self) -> Interval {
        if !(self.hi >= 0.0) {
            return Interval::EMPTY;
        }
        outward(self.lo.max(0.0).sqrt(), self.hi.sqrt()).intersection(Interval {
            lo: 0.0,
            hi: f64::INFINITY,
        })
    }

    fn abs(self) -> Interval {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            self.neg()
        } else if self.is_empty() {
            self
        } else {
            Interval {
                lo: 0.0,
                hi: self.magnitude(),
            }
        }
    }

    fn sin(self) -> Interval {
        self.periodic(f64::sin, FRAC_PI_2)
    }

    fn cos(self) -> Interval {
        self.periodic(f64::cos, 0.0)
    }

    fn tan(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        if !(self.width() < PI) || self.magnitude() > 1e9 || self.meets_phase(FRAC_PI_2, PI) {
            return Interval::ENTIRE;
        }
        outward(self.lo.tan(), self.hi.tan())
    }

    fn asin(self) -> Interval {
        let domain = self.intersection(Interval { lo: -1.0, hi: 1.0 });
        if domain.is_empty() {
            return domain;
        }
        outward(domain.lo.asin(), domain.hi.asin())
    }

    fn acos(self) -> Interval {
        let domain = self.intersection(Interval { lo: -1.0, hi: 1.0 });
        if domain.is_empty() {
            return domain;
        }
        outward(domain.hi.acos(), domain.lo.acos())
    }

    fn atan(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        outward(self.lo.atan(), self.hi.atan())
    }

    fn atan2(self, x: Interval) -> Interval {
        if self.is_empty() || x.is_empty() {
            return Interval::EMPTY;
        }
        if self.touches_atan2_cut(x) {
            return outward(-PI, PI);
        }
        // Continuous on the box, and the angles of a convex set away from the origin are
        // extreme at its corners.
        let corners = [
            self.lo.atan2(x.lo),
            self.lo.atan2(x.hi),
            self.hi.atan2(x.lo),
            self.hi.atan2(x.hi),
        ];
        let lo = corners.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        outward(lo, hi)
    }

    fn exp(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        let result = outward(self.lo.exp(), self.hi.exp());
        Interval {
            lo: result.lo.max(0.0),
            hi: result.hi,
        }
    }

    fn ln(self) -> Interval {
        if !(self.hi >= 0.0) {
            return Interval::EMPTY;
        }
        outward(self.lo.max(0.0).ln(), self.hi.ln())
    }

    fn floor(self) -> Interval {
        Interval {
            lo: self.lo.floor(),
            hi: self.hi.floor(),
        }
    }

    fn ceil(self) -> Interval {
        Interval {
            lo: self.lo.ceil(),
            hi: self.hi.ceil(),
        }
    }

    fn min(self, b: Interval) -> Interval {
        if self.is_empty() || b.is_empty() {
            return Interval::EMPTY;
        }
        Interval {
            lo: self.lo.min(b.lo),
            hi: self.hi.min(b.hi),
        }
    }

    fn max(self, b: Interval) -> Interval {
        if self.is_empty() || b.is_empty() {
            return Interval::EMPTY;
        }
        Interval {
            lo: self.lo.max(b.lo),
            hi: self.hi.max(b.hi),
        }
    }

    fn rem(self, b: Interval) -> Interval {
        if self.is_empty() || b.is_empty() {
            return Interval::EMPTY;
        }
        // |a mod b| < |b| and <= |a|, with the sign of a.
        let size = self.magnitude().min(b.magnitude());
        let bound = Interval {
            lo: if self.lo < 0.0 { -size } else { 0.0 },
            hi: if self.hi > 0.0 { size } else { 0.0 },
        };
        match self.constant_truncated_quotient(b) {
            Some(k) => {
                let exact = self.sub(b.mul(Interval::point(k)));
                let tight = exact.intersection(bound);
                if tight.is_empty() {
                    bound
                } else {
                    tight
                }
            }
            None => bound,
        }
    }

    fn noise(x: Interval, y: Interval, z: Interval) -> Interval {
        if x.is_empty() || y.is_empty() || z.is_empty() {
            return Interval::EMPTY;
        }
        let (lo, hi) = noise3_interval_f64([x.lo, y.lo, z.lo], [x.hi, y.hi, z.hi]);
        Interval { lo, hi }
    }
}

#[cfg(test)]
mod tests {
    use super::PI;
    use crate::expr::tests::{parse, random_box, random_expression, sample};
    use crate::rng::Rng;

    #[test]
    fn intervals_contain_every_sampled_value() {
        let checked = check_interval_soundness(21, 1500);
        assert!(checked > 100_000, "{checked}");
    }

    /// Random expressions over random boxes: every defined sampled value is enclosed. Returns
    /// the number of values checked.
    fn check_interval_soundness(seed: u64, rounds: usize) -> usize {
        let mut rng = Rng::new(seed, 0);
        let mut checked = 0;
        for round in 0..rounds {
            let text = random_expression(&mut rng, 4, false);
            let e = parse(&text);
            for _ in 0..8 {
                let (lo, hi) = random_box(&mut rng);
                let (low, high) = e.eval_interval(lo, hi);
                for index in 0..40 {
                    let p = sample(&mut rng, lo, hi, index);
                    let v = e.eval(p);
                    if v.is_nan() {
                        continue;
                    }
                    checked += 1;
                    assert!(
                        low <= v && v <= high,
                        "round {round}: {text} at {p:?} = {v}, not in [{low}, {high}] over \
                         {lo:?}..{hi:?}"
                    );
                }
            }
        }
        checked
    }

    #[test]
    fn intervals_of_single_functions_are_sound_and_tight() {
        let mut rng = Rng::new(4, 0);
        let functions = [
            "sin(x)",
            "cos(x)",
            "tan(x)",
            "asin(x)",
            "acos(x)",
            "atan(x)",
            "sqrt(x)",
            "abs(x)",
            "exp(x)",
            "log(x)",
            "floor(x)",
            "ceil(x)",
            "x^2",
            "x^3",
            "x^-1",
            "x^-2",
            "pow(x, y)",
            "pow(x, 2.5)",
            "pow(2, x)",
            "x / y",
            "mod(x, y)",
            "mod(x, 1.5)",
            "atan2(y, x)",
            "min(x, y)",
            "max(x, y)",
            "noise3d(x, y, z)",
        ];
        for text in functions {
            let e = parse(text);
            for _ in 0..3000 {
                let (lo, hi) = random_box(&mut rng);
                let (low, high) = e.eval_interval(lo, hi);
                let (mut seen_low, mut seen_high) = (f64::INFINITY, f64::NEG_INFINITY);
                for index in 0..30 {
                    let v = e.eval(sample(&mut rng, lo, hi, index));
                    if v.is_nan() {
                        continue;
                    }
                    assert!(low <= v && v <= high, "{text}: {v} not in [{low}, {high}]");
                    seen_low = seen_low.min(v);
                    seen_high = seen_high.max(v);
                }
                // Tight: for single monotone functions the enclosure is the range up to
                // rounding (sampled corners reach both ends).
                let monotone = ["atan(x)", "exp(x)", "x^3", "floor(x)", "sqrt(x)"];
                if monotone.contains(&text) && seen_low.is_finite() && lo[0] >= 0.0 {
                    let tolerance = 1e-13 * (1.0 + seen_high.abs().max(seen_low.abs()));
                    assert!(low >= seen_low - tolerance && high <= seen_high + tolerance);
                }
            }
        }
        // Specific cases: extrema inside, poles, domains, division by zero.
        let check = |text: &str, lo: [f64; 3], hi: [f64; 3], expected: (f64, f64)| {
            let (low, high) = parse(text).eval_interval(lo, hi);
            let tolerance = 1e-12;
            assert!(
                (low - expected.0).abs() <= tolerance * (1.0 + expected.0.abs())
                    || low == expected.0,
                "{text}: low {low} vs {}",
                expected.0
            );
            assert!(
                (high - expected.1).abs() <= tolerance * (1.0 + expected.1.abs())
                    || high == expected.1,
                "{text}: high {high} vs {}",
                expected.1
            );
        };
        let inf = f64::INFINITY;
        // sin over [1, 2] contains the maximum at π/2; over [4, 5] the minimum at 3π/2.
        check("sin(x)", [1.0; 3], [2.0; 3], (1f64.sin(), 1.0));
        check("sin(x)", [4.0; 3], [5.0; 3], (-1.0, 4f64.sin()));
        check("cos(x)", [-0.5; 3], [0.25; 3], (0.5f64.cos(), 1.0));
        check("sin(x)", [0.0; 3], [100.0; 3], (-1.0, 1.0));
        // tan across the pole at π/2.
        check("tan(x)", [1.0; 3], [2.0; 3], (-inf, inf));
        check("tan(x)", [-1.0; 3], [1.0; 3], ((-1f64).tan(), 1f64.tan()));
        // Division by an interval containing 0 is the whole line.
        check("1 / x", [-1.0; 3], [1.0; 3], (-inf, inf));
        check("1 / x", [1.0; 3], [4.0; 3], (0.25, 1.0));
        check("x^-2", [-1.0; 3], [2.0; 3], (0.25, inf));
        // An even power of an interval straddling 0 starts at 0.
        check("x^2", [-3.0; 3], [2.0; 3], (0.0, 9.0));
        check("x^3", [-3.0; 3], [2.0; 3], (-27.0, 8.0));
        // sqrt and log only see their domain; wholly outside it is empty.
        check("sqrt(x)", [-4.0; 3], [9.0; 3], (0.0, 3.0));
        let (low, high) = parse("sqrt(x)").eval_interval([-4.0; 3], [-1.0; 3]);
        assert!(low.is_nan() && high.is_nan());
        check("log(x)", [0.0; 3], [1.0; 3], (-inf, 0.0));
        // Negative bases with a non-integer exponent range are defined at integer exponents
        // only: (-2)^[1, 2] has the values -2 and 4.
        let (low, high) = parse("pow(x, y)").eval_interval([-2.0, 1.0, 0.0], [-2.0, 2.0, 0.0]);
        assert!(low <= -2.0 && high >= 4.0, "{low} {high}");
        // mod with a fixed truncated quotient is exact: mod([7.1, 7.4], 2) = [1.1, 1.4].
        check("mod(x, 2)", [7.1; 3], [7.4; 3], (1.1, 1.4));
        // atan2 across its cut (negative x axis) spans everything.
        check(
            "atan2(y, x)",
            [-2.0, -1.0, 0.0],
            [-1.0, 1.0, 0.0],
            (-PI, PI),
        );
        check(
            "atan2(y, x)",
            [1.0, 1.0, 0.0],
            [2.0, 2.0, 0.0],
            (0.5f64.atan(), 2f64.atan()),
        );
        check("floor(x)", [-1.5; 3], [2.5; 3], (-2.0, 2.0));
        check("min(x, y)", [0.0, 1.0, 0.0], [2.0, 3.0, 0.0], (0.0, 2.0));
        check("abs(x)", [-3.0; 3], [2.0; 3], (0.0, 3.0));
    }

    #[test]
    #[ignore = "long: many seeds of the random soundness checks"]
    fn soundness_over_many_seeds() {
        for seed in 100..140 {
            check_interval_soundness(seed, 1500);
        }
    }
}
