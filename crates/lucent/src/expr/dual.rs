//! Dual numbers for forward-mode automatic differentiation: a value with its three partial
//! derivatives, carried through every operation by the chain rule, so gradients are exact up to
//! rounding with no step size to choose.

use super::program::Algebra;
use crate::texture::noise::noise3_with_gradient;

/// A derivative times a factor, where a zero derivative (no dependence) stays 0 even if the
/// factor is infinite (sqrt at 0, a pole).
#[inline(always)]
fn times(derivative: f64, factor: f64) -> f64 {
    if derivative == 0.0 || factor == 0.0 {
        0.0
    } else {
        derivative * factor
    }
}

/// A value with its three partial derivatives (forward-mode automatic differentiation).
#[derive(Clone, Copy, Debug)]
pub(super) struct Dual {
    pub(super) value: f64,
    pub(super) gradient: [f64; 3],
}

impl Dual {
    #[inline(always)]
    fn with(value: f64, gradient: [f64; 3]) -> Dual {
        Dual { value, gradient }
    }

    /// The chain rule for a function of one argument with derivative `slope` here.
    #[inline(always)]
    fn chain(self, value: f64, slope: f64) -> Dual {
        let g = self.gradient;
        Dual::with(
            value,
            [times(g[0], slope), times(g[1], slope), times(g[2], slope)],
        )
    }

    /// value with gradient a * first' + b * second'.
    #[inline(always)]
    fn blend(value: f64, a: f64, first: Dual, b: f64, second: Dual) -> Dual {
        let (f, s) = (first.gradient, second.gradient);
        Dual::with(
            value,
            [
                times(a, f[0]) + times(b, s[0]),
                times(a, f[1]) + times(b, s[1]),
                times(a, f[2]) + times(b, s[2]),
            ],
        )
    }
}

impl Algebra for Dual {
    const FILL: Dual = Dual {
        value: 0.0,
        gradient: [0.0; 3],
    };
    fn constant(value: f64) -> Dual {
        Dual::with(value, [0.0; 3])
    }
    fn neg(self) -> Dual {
        self.chain(-self.value, -1.0)
    }
    fn add(self, b: Dual) -> Dual {
        Dual::blend(self.value + b.value, 1.0, self, 1.0, b)
    }
    fn sub(self, b: Dual) -> Dual {
        Dual::blend(self.value - b.value, 1.0, self, -1.0, b)
    }
    fn mul(self, b: Dual) -> Dual {
        Dual::blend(self.value * b.value, b.value, self, self.value, b)
    }
    fn div(self, b: Dual) -> Dual {
        let quotient = self.value / b.value;
        Dual::blend(quotient, 1.0 / b.value, self, -quotient / b.value, b)
    }
    fn powi(self, n: i32) -> Dual {
        let slope = match n {
            0 => 0.0,
            _ => n as f64 * self.value.powi(n - 1),
        };
        self.chain(self.value.powi(n), slope)
    }
    fn pow(self, exponent: Dual) -> Dual {
        let value = self.value.powf(exponent.value);
        // d(a^b) = b a^(b-1) da + a^b ln(a) db; each part only where its operand varies, so a
        // constant exponent on a base of 0 gives no 0 * inf.
        let base_slope = exponent.value * self.value.powf(exponent.value - 1.0);
        // 0^b is 0 for every b > 0: flat in b (not 0 * ln 0).
        let log_slope = if value == 0.0 {
            0.0
        } else {
            value * self.value.ln()
        };
        let mut gradient = [0.0; 3];
        for (axis, g) in gradient.iter_mut().enumerate() {
            let (da, db) = (self.gradient[axis], exponent.gradient[axis]);
            *g = times(da, base_slope) + times(db, log_slope);
        }
        Dual::with(value, gradient)
    }
    fn sqrt(self) -> Dual {
        let root = self.value.sqrt();
        self.chain(root, 0.5 / root)
    }
    fn abs(self) -> Dual {
        let sign = if self.value < 0.0 { -1.0 } else { 1.0 };
        self.chain(self.value.abs(), sign)
    }
    fn sin(self) -> Dual {
        self.chain(self.value.sin(), self.value.cos())
    }
    fn cos(self) -> Dual {
        self.chain(self.value.cos(), -self.value.sin())
    }
    fn tan(self) -> Dual {
        let tangent = self.value.tan();
        self.chain(tangent, 1.0 + tangent * tangent)
    }
    fn asin(self) -> Dual {
        let v = self.value;
        self.chain(v.asin(), 1.0 / (1.0 - v * v).sqrt())
    }
    fn acos(self) -> Dual {
        let v = self.value;
        self.chain(v.acos(), -1.0 / (1.0 - v * v).sqrt())
    }
    fn atan(self) -> Dual {
        let v = self.value;
        self.chain(v.atan(), 1.0 / (1.0 + v * v))
    }
    fn atan2(self, x: Dual) -> Dual {
        let (y, xv) = (self.value, x.value);
        let r2 = xv * xv + y * y;
        Dual::blend(y.atan2(xv), xv / r2, self, -y / r2, x)
    }
    fn exp(self) -> Dual {
        let e = self.value.exp();
        self.chain(e, e)
    }
    fn ln(self) -> Dual {
        self.chain(self.value.ln(), 1.0 / self.value)
    }
    fn floor(self) -> Dual {
        Dual::constant(self.value.floor())
    }
    fn ceil(self) -> Dual {
        Dual::constant(self.value.ceil())
    }
    fn min(self, b: Dual) -> Dual {
        if self.value <= b.value {
            self
        } else if b.value < self.value {
            b
        } else {
            Dual::constant(f64::NAN)
        }
    }
    fn max(self, b: Dual) -> Dual {
        if self.value >= b.value {
            self
        } else if b.value > self.value {
            b
        } else {
            Dual::constant(f64::NAN)
        }
    }
    fn rem(self, b: Dual) -> Dual {
        let quotient = (self.value / b.value).trunc();
        Dual::blend(self.value % b.value, 1.0, self, -quotient, b)
    }
    fn noise(x: Dual, y: Dual, z: Dual) -> Dual {
        let (value, g) = noise3_with_gradient([x.value, y.value, z.value]);
        let mut gradient = [0.0; 3];
        for (axis, out) in gradient.iter_mut().enumerate() {
            *out = g[0] * x.gradient[axis] + g[1] * y.gradient[axis] + g[2] * z.gradient[axis];
        }
        Dual::with(value, gradient)
    }
}

#[cfg(test)]
mod tests {
    use crate::expr::tests::{close, parse, random_expression};
    use crate::rng::Rng;

    #[test]
    fn gradients_match_central_differences() {
        let mut rng = Rng::new(13, 0);
        let mut compared = 0;
        for _ in 0..2000 {
            let text = random_expression(&mut rng, 4, true);
            let e = parse(&text);
            for _ in 0..5 {
                let p = {
                    let q = rng.in_box(glam::Vec3::splat(-2.0), glam::Vec3::splat(2.0));
                    [q.x as f64, q.y as f64, q.z as f64]
                };
                let (v, gradient) = e.value_and_gradient(p);
                if !v.is_finite() || v.abs() > 1e6 {
                    continue;
                }
                assert_eq!(v, e.eval(p), "{text}");
                for axis in 0..3 {
                    let difference = |h: f64| {
                        let (mut a, mut b) = (p, p);
                        a[axis] -= h;
                        b[axis] += h;
                        (e.eval(b) - e.eval(a)) / (2.0 * h)
                    };
                    let (coarse, fine) = (difference(1e-4), difference(1e-5));
                    // Compare only where the function is smooth at this scale (the two
                    // differences agree), away from kinks and poles.
                    if !(coarse.is_finite() && fine.is_finite())
                        || (coarse - fine).abs() > 1e-6 * (1.0 + fine.abs())
                    {
                        continue;
                    }
                    compared += 1;
                    assert!(
                        (gradient[axis] - fine).abs() <= 1e-5 * (1.0 + fine.abs()),
                        "{text} at {p:?} axis {axis}: {} vs {fine}",
                        gradient[axis]
                    );
                }
            }
        }
        assert!(compared > 5000, "{compared}");
        // Hand-derived: f = x^2 y + sin(z) has gradient (2xy, x^2, cos z).
        let g = parse("x^2 * y + sin(z)").gradient([3.0, 2.0, 0.5]);
        assert_eq!(g, [12.0, 9.0, 0.5f64.cos()]);
        let g = parse("pow(x, y)").gradient([2.0, 3.0, 0.0]);
        assert!(close(g[0], 12.0) && close(g[1], 8.0 * 2f64.ln()), "{g:?}");
        let g = parse("atan2(y, x)").gradient([1.0, 1.0, 0.0]);
        assert!(close(g[0], -0.5) && close(g[1], 0.5), "{g:?}");
    }
}
