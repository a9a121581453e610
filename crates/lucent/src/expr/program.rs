//! The compiled form of an expression: the instruction set, the interpreter that runs a postfix
//! program on a fixed stack for any number type, and the contract those number types implement
//! (`Algebra`), with its plain f64 implementation. The other number types are `Dual`
//! (gradients), `Interval` (ranges over a box) and `Enclosure` (ranges and slopes along a ray).

use super::MAX_STACK;
use crate::texture::noise::noise3_f64;

/// One instruction of the postfix program (and one node kind of the syntax tree).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Op {
    Constant(f64),
    X,
    Y,
    Z,
    Negate,
    Add,
    Subtract,
    Multiply,
    Divide,
    /// a^n for a constant integer n, by repeated multiplication.
    PowerInteger(i32),
    Power,
    Sqrt,
    Abs,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Atan2,
    Exp,
    Log,
    Floor,
    Ceil,
    Min,
    Max,
    Mod,
    Noise,
}

impl Op {
    /// Operands may be evaluated in either order with bit-identical results.
    pub(super) fn is_commutative(self) -> bool {
        matches!(self, Op::Add | Op::Multiply | Op::Min | Op::Max)
    }
}

/// The interpreter, shared by every number type: a fixed stack, no allocation.
#[inline(always)]
pub(super) fn run<A: Algebra>(code: &[Op], variables: [A; 3]) -> A {
    let mut stack = [A::FILL; MAX_STACK];
    let mut top = 0usize;
    macro_rules! push {
        ($value:expr) => {{
            stack[top] = $value;
            top += 1;
        }};
    }
    macro_rules! unary {
        ($method:ident $(, $argument:expr)?) => {{
            let slot = &mut stack[top - 1];
            *slot = slot.$method($($argument)?);
        }};
    }
    macro_rules! binary {
        ($method:ident) => {{
            top -= 1;
            let b = stack[top];
            let slot = &mut stack[top - 1];
            *slot = slot.$method(b);
        }};
    }
    for &op in code {
        match op {
            Op::Constant(c) => push!(A::constant(c)),
            Op::X => push!(variables[0]),
            Op::Y => push!(variables[1]),
            Op::Z => push!(variables[2]),
            Op::Negate => unary!(neg),
            Op::Add => binary!(add),
            Op::Subtract => binary!(sub),
            Op::Multiply => binary!(mul),
            Op::Divide => binary!(div),
            Op::PowerInteger(n) => unary!(powi, n),
            Op::Power => binary!(pow),
            Op::Sqrt => unary!(sqrt),
            Op::Abs => unary!(abs),
            Op::Sin => unary!(sin),
            Op::Cos => unary!(cos),
            Op::Tan => unary!(tan),
            Op::Asin => unary!(asin),
            Op::Acos => unary!(acos),
            Op::Atan => unary!(atan),
            Op::Atan2 => binary!(atan2),
            Op::Exp => unary!(exp),
            Op::Log => unary!(ln),
            Op::Floor => unary!(floor),
            Op::Ceil => unary!(ceil),
            Op::Min => binary!(min),
            Op::Max => binary!(max),
            Op::Mod => binary!(rem),
            Op::Noise => {
                top -= 2;
                stack[top - 1] = A::noise(stack[top - 1], stack[top], stack[top + 1]);
            }
        }
    }
    debug_assert!(top == 1);
    stack[0]
}

/// The operations of the language on one number type.
pub(super) trait Algebra: Copy {
    /// Filler for unused stack slots.
    const FILL: Self;
    fn constant(value: f64) -> Self;
    fn neg(self) -> Self;
    fn add(self, b: Self) -> Self;
    fn sub(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    fn div(self, b: Self) -> Self;
    fn powi(self, n: i32) -> Self;
    fn pow(self, exponent: Self) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn tan(self) -> Self;
    fn asin(self) -> Self;
    fn acos(self) -> Self;
    fn atan(self) -> Self;
    /// atan2(self, x): self is y.
    fn atan2(self, x: Self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn floor(self) -> Self;
    fn ceil(self) -> Self;
    fn min(self, b: Self) -> Self;
    fn max(self, b: Self) -> Self;
    /// Remainder of truncated division (fmod).
    fn rem(self, b: Self) -> Self;
    fn noise(x: Self, y: Self, z: Self) -> Self;
}

impl Algebra for f64 {
    const FILL: f64 = 0.0;
    #[inline(always)]
    fn constant(value: f64) -> f64 {
        value
    }
    #[inline(always)]
    fn neg(self) -> f64 {
        -self
    }
    #[inline(always)]
    fn add(self, b: f64) -> f64 {
        self + b
    }
    #[inline(always)]
    fn sub(self, b: f64) -> f64 {
        self - b
    }
    #[inline(always)]
    fn mul(self, b: f64) -> f64 {
        self * b
    }
    #[inline(always)]
    fn div(self, b: f64) -> f64 {
        self / b
    }
    #[inline(always)]
    fn powi(self, n: i32) -> f64 {
        // The common small powers inline; the same products powi forms (a * a, a * (a * a)).
        match n {
            2 => self * self,
            3 => self * (self * self),
            _ => f64::powi(self, n),
        }
    }
    #[inline(always)]
    fn pow(self, exponent: f64) -> f64 {
        f64::powf(self, exponent)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> f64 {
        f64::cos(self)
    }
    #[inline(always)]
    fn tan(self) -> f64 {
        f64::tan(self)
    }
    #[inline(always)]
    fn asin(self) -> f64 {
        f64::asin(self)
    }
    #[inline(always)]
    fn acos(self) -> f64 {
        f64::acos(self)
    }
    #[inline(always)]
    fn atan(self) -> f64 {
        f64::atan(self)
    }
    #[inline(always)]
    fn atan2(self, x: f64) -> f64 {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn exp(self) -> f64 {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> f64 {
        f64::ln(self)
    }
    #[inline(always)]
    fn floor(self) -> f64 {
        f64::floor(self)
    }
    #[inline(always)]
    fn ceil(self) -> f64 {
        f64::ceil(self)
    }
    #[inline(always)]
    fn min(self, b: f64) -> f64 {
        // NaN in, NaN out (f64::min would drop the NaN and break interval enclosures).
        if self <= b {
            self
        } else if b < self {
            b
        } else {
            f64::NAN
        }
    }
    #[inline(always)]
    fn max(self, b: f64) -> f64 {
        if self >= b {
            self
        } else if b > self {
            b
        } else {
            f64::NAN
        }
    }
    #[inline(always)]
    fn rem(self, b: f64) -> f64 {
        self % b
    }
    #[inline(always)]
    fn noise(x: f64, y: f64, z: f64) -> f64 {
        noise3_f64([x, y, z])
    }
}
