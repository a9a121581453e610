//! Enclosures along a segment: an interval of a function's values together with an interval of
//! its derivative (interval-valued forward differentiation), what the isosurface's root finder
//! needs for its mean-value form and monotonicity tests. A slope of the whole line says the
//! function may jump or leave its domain inside.

use super::program::Algebra;
use super::Interval;
use crate::texture::noise::{noise3_enclosure_f64, NOISE_BOUND};

/// Enclosures of a function of t and of its derivative over an interval of t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Enclosure {
    pub value: Interval,
    /// Encloses the derivative wherever the function is differentiable; [`Interval::ENTIRE`]
    /// when it may jump or be undefined somewhere in the interval.
    pub slope: Interval,
}

impl Enclosure {
    #[inline(always)]
    fn with(value: Interval, slope: Interval) -> Enclosure {
        Enclosure { value, slope }
    }

    /// The chain rule: slope = f'(value) * slope.
    #[inline(always)]
    fn chain(self, value: Interval, derivative: Interval) -> Enclosure {
        Enclosure::with(value, derivative.mul(self.slope))
    }
}

impl Algebra for Enclosure {
    const FILL: Enclosure = Enclosure {
        value: Interval::ZERO,
        slope: Interval::ZERO,
    };

    fn constant(value: f64) -> Enclosure {
        Enclosure::with(Interval::point(value), Interval::ZERO)
    }

    fn neg(self) -> Enclosure {
        Enclosure::with(self.value.neg(), self.slope.neg())
    }

    fn add(self, b: Enclosure) -> Enclosure {
        Enclosure::with(self.value.add(b.value), self.slope.add(b.slope))
    }

    fn sub(self, b: Enclosure) -> Enclosure {
        Enclosure::with(self.value.sub(b.value), self.slope.sub(b.slope))
    }

    fn mul(self, b: Enclosure) -> Enclosure {
        Enclosure::with(
            self.value.mul(b.value),
            self.slope.mul(b.value).add(self.value.mul(b.slope)),
        )
    }

    fn div(self, b: Enclosure) -> Enclosure {
        let quotient = self.value.div(b.value);
        if b.value.contains(0.0) {
            return Enclosure::with(quotient, Interval::ENTIRE);
        }
        // (u / w)' = (u' - (u / w) w') / w.
        let slope = self.slope.sub(quotient.mul(b.slope)).div(b.value);
        Enclosure::with(quotient, slope)
    }

    fn powi(self, n: i32) -> Enclosure {
        let value = self.value.powi(n);
        if n == 0 {
            return Enclosure::with(value, Interval::ZERO);
        }
        if n < 0 && self.value.contains(0.0) {
            return Enclosure::with(value, Interval::ENTIRE);
        }
        let derivative = self.value.powi(n - 1).mul(Interval::point(n as f64));
        self.chain(value, derivative)
    }

    fn pow(self, exponent: Enclosure) -> Enclosure {
        let value = self.value.pow(exponent.value);
        let (base, power) = (self.value, exponent.value);
        let slope = if exponent.slope == Interval::ZERO && base.lo >= 0.0 && power.lo >= 1.0 {
            // Constant exponent >= 1: b a^(b-1) a', finite even where a reaches 0.
            let lowered = power.sub(Interval::point(1.0));
            power.mul(base.pow(lowered)).mul(self.slope)
        } else if base.lo > 0.0 {
            // (a^b)' = a^b (b' ln a + b a' / a).
            value.mul(
                exponent
                    .slope
                    .mul(base.ln())
                    .add(power.mul(self.slope).div(base)),
            )
        } else {
            Interval::ENTIRE
        };
        Enclosure::with(value, slope)
    }

    fn sqrt(self) -> Enclosure {
        let value = self.value.sqrt();
        if !(self.value.lo > 0.0) {
            return Enclosure::with(value, Interval::ENTIRE);
        }
        let slope = self.slope.div(value.mul(Interval::point(2.0)));
        Enclosure::with(value, slope)
    }

    fn abs(self) -> Enclosure {
        let slope = if self.value.lo >= 0.0 {
            self.slope
        } else if self.value.hi <= 0.0 {
            self.slope.neg()
        } else {
            self.slope.hull(self.slope.neg())
        };
        Enclosure::with(self.value.abs(), slope)
    }

    fn sin(self) -> Enclosure {
        self.chain(self.value.sin(), self.value.cos())
    }

    fn cos(self) -> Enclosure {
        self.chain(self.value.cos(), self.value.sin().neg())
    }

    fn tan(self) -> Enclosure {
        let value = self.value.tan();
        if value == Interval::ENTIRE {
            return Enclosure::with(value, Interval::ENTIRE);
        }
        let derivative = value.powi(2).add(Interval::point(1.0));
        self.chain(value, derivative)
    }

    fn asin(self) -> Enclosure {
        let value = self.value.asin();
        if !(self.value.lo > -1.0 && self.value.hi < 1.0) {
            return Enclosure::with(value, Interval::ENTIRE);
        }
        let derivative =
            Interval::point(1.0).div(Interval::point(1.0).sub(self.value.powi(2)).sqrt());
        self.chain(value, derivative)
    }

    fn acos(self) -> Enclosure {
        let value = self.value.acos();
        let as_asin = self.asin();
        Enclosure::with(value, as_asin.slope.neg())
    }

    fn atan(self) -> Enclosure {
        let derivative = Interval::point(1.0).div(self.value.powi(2).add(Interval::point(1.0)));
        self.chain(self.value.atan(), derivative)
    }

    fn atan2(self, x: Enclosure) -> Enclosure {
        let value = self.value.atan2(x.value);
        if self.value.touches_atan2_cut(x.value) {
            return Enclosure::with(value, Interval::ENTIRE);
        }
        // d atan2(y, x) = (x y' - y x') / (x^2 + y^2).
        let numerator = x.value.mul(self.slope).sub(self.value.mul(x.slope));
        let radius2 = x.value.powi(2).add(self.value.powi(2));
        Enclosure::with(value, numerator.div(radius2))
    }

    fn exp(self) -> Enclosure {
        let value = self.value.exp();
        self.chain(value, value)
    }

    fn ln(self) -> Enclosure {
        let value = self.value.ln();
        if !(self.value.lo > 0.0) {
            return Enclosure::with(value, Interval::ENTIRE);
        }
        Enclosure::with(value, self.slope.div(self.value))
    }

    fn floor(self) -> Enclosure {
        let value = self.value.floor();
        let slope = if value.lo == value.hi {
            Interval::ZERO
        } else {
            Interval::ENTIRE
        };
        Enclosure::with(value, slope)
    }

    fn ceil(self) -> Enclosure {
        let value = self.value.ceil();
        let slope = if value.lo == value.hi {
            Interval::ZERO
        } else {
            Interval::ENTIRE
        };
        Enclosure::with(value, slope)
    }

    fn min(self, b: Enclosure) -> Enclosure {
        let (p, q) = (self.value, b.value);
        // min is continuous; where either operand may be the smaller, its slope is one of the
        // two.
        let slope = if q.hi <= p.lo {
            b.slope
        } else if p.hi <= q.lo {
            self.slope
        } else {
            self.slope.hull(b.slope)
        };
        Enclosure::with(p.min(q), slope)
    }

    fn max(self, b: Enclosure) -> Enclosure {
        let (p, q) = (self.value, b.value);
        let slope = if q.lo >= p.hi {
            b.slope
        } else if p.lo >= q.hi {
            self.slope
        } else {
            self.slope.hull(b.slope)
        };
        Enclosure::with(p.max(q), slope)
    }

    fn rem(self, b: Enclosure) -> Enclosure {
        let value = self.value.rem(b.value);
        let slope = match self.value.constant_truncated_quotient(b.value) {
            // a - k b with k fixed: no jump inside.
            Some(k) => self.slope.sub(b.slope.mul(Interval::point(k))),
            None => Interval::ENTIRE,
        };
        Enclosure::with(value, slope)
    }

    fn noise(x: Enclosure, y: Enclosure, z: Enclosure) -> Enclosure {
        if x.value.is_empty() || y.value.is_empty() || z.value.is_empty() {
            return Enclosure::with(Interval::EMPTY, Interval::ENTIRE);
        }
        let ((lo, hi), partials) = noise3_enclosure_f64(
            [x.value.lo, y.value.lo, z.value.lo],
            [x.value.hi, y.value.hi, z.value.hi],
        );
        // The chain rule with enclosures of the partial derivatives over the box.
        let partial = |axis: usize| Interval {
            lo: partials[axis].0,
            hi: partials[axis].1,
        };
        let slope = partial(0)
            .mul(x.slope)
            .add(partial(1).mul(y.slope))
            .add(partial(2).mul(z.slope));
        debug_assert!(lo.abs().max(hi.abs()) <= NOISE_BOUND);
        Enclosure::with(Interval { lo, hi }, slope)
    }
}

#[cfg(test)]
mod tests {
    use super::Interval;
    use crate::expr::tests::{parse, random_expression};
    use crate::rng::Rng;

    #[test]
    fn segment_enclosures_bound_values_and_differences() {
        let finite_slopes = check_segment_soundness(8, 1500);
        assert!(finite_slopes > 1000, "{finite_slopes}");
    }

    /// Random expressions along random segments: values inside the value enclosure, difference
    /// quotients inside the slope enclosure. Returns the number of bounded slopes checked.
    fn check_segment_soundness(seed: u64, rounds: usize) -> usize {
        let mut rng = Rng::new(seed, 0);
        let mut finite_slopes = 0;
        for round in 0..rounds {
            let text = random_expression(&mut rng, 4, false);
            let e = parse(&text);
            for _ in 0..6 {
                let origin = {
                    let p = rng.in_box(glam::Vec3::splat(-3.0), glam::Vec3::splat(3.0));
                    [p.x as f64, p.y as f64, p.z as f64]
                };
                let direction = {
                    let d = rng.unit_vector();
                    [d.x as f64, d.y as f64, d.z as f64]
                };
                let t0 = rng.next_f32() as f64 * 2.0;
                let t = Interval::new(t0, t0 + 10f64.powf(rng.next_f32() as f64 * 4.0 - 3.5));
                let enclosure = e.enclose_on_segment(origin, direction, t);
                let at = |s: f64| {
                    e.eval([
                        origin[0] + direction[0] * s,
                        origin[1] + direction[1] * s,
                        origin[2] + direction[2] * s,
                    ])
                };
                let samples: Vec<f64> = (0..=16)
                    .map(|k| (t.lo + t.width() * k as f64 / 16.0).min(t.hi))
                    .collect();
                let values: Vec<f64> = samples.iter().map(|&s| at(s)).collect();
                for (&s, &v) in samples.iter().zip(&values) {
                    if !v.is_nan() {
                        assert!(
                            enclosure.value.contains(v),
                            "round {round}: {text} at t={s}: {v} not in {:?}",
                            enclosure.value
                        );
                    }
                }
                if !enclosure.slope.is_bounded() {
                    continue;
                }
                finite_slopes += 1;
                // Mean value theorem: every difference quotient lies in the slope enclosure.
                for i in 0..samples.len() {
                    for j in i + 1..samples.len() {
                        let (a, b) = (values[i], values[j]);
                        if !(a.is_finite() && b.is_finite()) {
                            continue;
                        }
                        let quotient = (b - a) / (samples[j] - samples[i]);
                        let rounding =
                            1e-12 * (a.abs() + b.abs() + 1.0) / (samples[j] - samples[i]);
                        assert!(
                            enclosure.slope.lo - rounding <= quotient
                                && quotient <= enclosure.slope.hi + rounding,
                            "round {round}: {text}: slope {quotient} not in {:?}",
                            enclosure.slope
                        );
                    }
                }
            }
        }
        finite_slopes
    }

    #[test]
    #[ignore = "long: many seeds of the random soundness checks"]
    fn soundness_over_many_seeds() {
        for seed in 100..140 {
            check_segment_soundness(seed, 1500);
        }
    }
}
