//! Expressions of x, y, z written in scene files, e.g. the function of an isosurface:
//! `"sqrt(x^2 + y^2) - a + 0.2 * noise3d(4*x, 4*y, 4*z)"`.
//!
//! Syntax, loosest binding first:
//! - `a + b`, `a - b` (left-associative); `a * b`, `a / b` (left-associative);
//! - unary `-a`, `+a`; then `a ^ b`, power, right-associative and tighter than unary minus:
//!   `2^3^2` is 2^9 = 512, `-x^2` is -(x^2), `x^-2` is x^(-2);
//! - numbers (`3`, `0.5`, `.5`, `1e-3`), parentheses, the coordinates `x`, `y`, `z`, the constants
//!   `pi` and `e`, and the named parameters the scene gives (resolved when the text is parsed);
//! - functions: `sin cos tan asin acos atan sqrt abs exp log floor ceil` (one argument; `log` is
//!   the natural logarithm, angles are in radians), `atan2(y, x)`, `pow(a, b)` (= `a^b`),
//!   `mod(a, b)` (the remainder of truncated division, sign of a, like C's fmod and POV-Ray's
//!   mod), `min(a, b, ...)` and `max(a, b, ...)` (two or more; NaN if any argument is), and
//!   `noise3d(x, y, z)`, Perlin's improved noise ([`crate::texture::noise`], within ±1.0364).
//!
//! Values follow IEEE arithmetic: outside a function's domain (sqrt of a negative, log of a
//! negative, 0/0) the result is NaN, which callers treat as "no value here". `a^b` is `powf` (NaN
//! for a negative base with a non-integer exponent); integer exponents written as constants
//! (`x^2`, `x^-3`) use repeated multiplication and accept negative bases.
//!
//! The text is parsed once into a flat postfix program with constants folded (parameters are
//! constants), `x*x` turned into `x^2` and integer powers specialised, and operands ordered so
//! that the evaluation stack stays shallow (Sethi–Ullman). The program runs on a fixed array of
//! [`MAX_STACK`] slots, so evaluation never allocates; the parser rejects expressions that need
//! more. One generic interpreter runs four number types:
//! - [`Expression::eval`]: f64 values;
//! - [`Expression::value_and_gradient`]: forward-mode automatic differentiation with dual numbers
//!   carrying the three partial derivatives (exact up to rounding, no step size to choose);
//! - [`Expression::eval_interval`]: interval arithmetic over a box, rounded outward. Every
//!   operation is enclosed soundly: monotone functions map endpoints, sin/cos/tan find the extrema
//!   and poles inside the interval, division by an interval containing 0 gives the whole line,
//!   pow handles every sign case, floor/ceil/mod enclose their jumps, noise uses its bounds on
//!   first and second derivatives. An empty result (both ends NaN) means no point of the box
//!   has a value;
//! - [`Expression::enclose_on_segment`]: the enclosure of f(o + d t) over an interval of t
//!   together with an enclosure of its derivative in t (interval-valued forward differentiation),
//!   the tool of the isosurface's root finder (mean-value form and monotonicity tests).
//!
//! The files: `parse` reads the text into a syntax tree (lexer, grammar, function table,
//! messages); `tree` folds and orders that tree and emits the program; `program` is the
//! instruction set, the interpreter and the f64 operations; `dual`, `interval` and `enclosure`
//! are the other number types the interpreter runs on.

mod dual;
mod enclosure;
mod interval;
mod parse;
mod program;
mod tree;

pub use enclosure::Enclosure;
pub use interval::Interval;

use dual::Dual;
use interval::outward;
use program::{Algebra, Op};
use std::fmt;

/// Evaluation stack slots: the most intermediate values an expression may need at once.
pub const MAX_STACK: usize = 32;

/// Deepest nesting of parentheses, calls and unary operators the parser follows.
pub use crate::limits::MAX_EXPRESSION_NESTING as MAX_NESTING;

/// Largest constant integer exponent specialised to repeated multiplication.
const MAX_INTEGER_EXPONENT: f64 = 1_048_576.0;

/// What is wrong with an expression and where: `column` counts characters of the expression text
/// from 1; 0 means the problem is not at a place in the text (a bad parameter).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExpressionError {
    pub column: usize,
    pub message: String,
}

impl fmt::Display for ExpressionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.column == 0 {
            f.write_str(&self.message)
        } else {
            write!(f, "column {}: {}", self.column, self.message)
        }
    }
}

impl std::error::Error for ExpressionError {}

/// A parsed expression: a postfix program over a fixed-size stack.
#[derive(Clone, Debug, PartialEq)]
pub struct Expression {
    code: Vec<Op>,
    stack_needed: usize,
    source: String,
}

impl Expression {
    /// Parses `text`; `parameters` are the scene's named constants (names must be identifiers
    /// other than x, y, z, pi, e and the function names; values finite; no duplicates).
    pub fn parse(text: &str, parameters: &[(String, f64)]) -> Result<Expression, ExpressionError> {
        let tree = parse::syntax_tree(text, parameters)?;
        if tree.stack_needed > MAX_STACK {
            return Err(ExpressionError {
                column: 1,
                message: format!(
                    "the expression needs {} evaluation slots, more than the {MAX_STACK} \
                     available; nest powers or differences less deeply",
                    tree.stack_needed
                ),
            });
        }
        let mut code = Vec::new();
        tree.emit(&mut code);
        Ok(Expression {
            code,
            stack_needed: tree.stack_needed,
            source: text.to_string(),
        })
    }

    /// The text the expression was parsed from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Number of instructions after folding (a measure of evaluation cost).
    pub fn instruction_count(&self) -> usize {
        self.code.len()
    }

    /// The value if the expression does not depend on x, y, z (it folded to one constant).
    pub fn as_constant(&self) -> Option<f64> {
        match self.code.as_slice() {
            [Op::Constant(c)] => Some(*c),
            _ => None,
        }
    }

    /// f(p); NaN where undefined.
    pub fn eval(&self, p: [f64; 3]) -> f64 {
        self.run(p)
    }

    /// f(p) and its gradient by forward-mode automatic differentiation (dual numbers). At kinks
    /// (abs, min, max) one side's derivative is taken; floor, ceil and the jumps of mod count as
    /// flat.
    pub fn value_and_gradient(&self, p: [f64; 3]) -> (f64, [f64; 3]) {
        let variable = |axis: usize| {
            let mut gradient = [0.0; 3];
            gradient[axis] = 1.0;
            Dual {
                value: p[axis],
                gradient,
            }
        };
        let result = self.run([variable(0), variable(1), variable(2)]);
        (result.value, result.gradient)
    }

    /// The gradient of f at p (see [`Expression::value_and_gradient`]).
    pub fn gradient(&self, p: [f64; 3]) -> [f64; 3] {
        self.value_and_gradient(p).1
    }

    /// An enclosure (low, high) of f over the box [lo, hi] (corners in any order): every defined
    /// value of f in the box lies inside. (NaN, NaN) when f is undefined on the whole box.
    pub fn eval_interval(&self, lo: [f64; 3], hi: [f64; 3]) -> (f64, f64) {
        let axis = |i: usize| Interval::new(lo[i], hi[i]);
        let result = self.run([axis(0), axis(1), axis(2)]);
        (result.lo, result.hi)
    }

    /// Enclosures of g(t) = f(origin + direction t) and of g'(t) over t in `t`. The slope is
    /// [`Interval::ENTIRE`] where g may jump or leave its domain inside the interval (floor, mod,
    /// poles, sqrt or log reaching 0), so a finite slope also says g is continuous there.
    pub fn enclose_on_segment(
        &self,
        origin: [f64; 3],
        direction: [f64; 3],
        t: Interval,
    ) -> Enclosure {
        let axis = |i: usize| {
            let a = origin[i] + direction[i] * t.lo;
            let b = origin[i] + direction[i] * t.hi;
            // Rounded outward: o + d t is computed with rounding at each end.
            Enclosure {
                value: outward(a.min(b), a.max(b)),
                slope: Interval::point(direction[i]),
            }
        };
        self.run([axis(0), axis(1), axis(2)])
    }

    /// Runs the program on one number type (the interpreter is `program::run`).
    #[inline(always)]
    fn run<A: Algebra>(&self, variables: [A; 3]) -> A {
        debug_assert!(self.stack_needed <= MAX_STACK);
        program::run(&self.code, variables)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::texture::noise::noise3_f64;
    use std::f64::consts::{E, FRAC_PI_2, PI};

    pub(super) fn parse(text: &str) -> Expression {
        match Expression::parse(text, &[]) {
            Ok(e) => e,
            Err(error) => panic!("{text}: {error}"),
        }
    }

    fn value(text: &str, p: [f64; 3]) -> f64 {
        parse(text).eval(p)
    }

    pub(super) fn error(text: &str, parameters: &[(String, f64)]) -> ExpressionError {
        match Expression::parse(text, parameters) {
            Ok(_) => panic!("`{text}` parsed"),
            Err(error) => error,
        }
    }

    pub(super) fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn evaluates_hand_computed_values() {
        let p = [1.0, 2.0, 3.0];
        let cases: &[(&str, f64)] = &[
            ("1 + 2 * 3", 7.0),
            ("(1 + 2) * 3", 9.0),
            // Left-associative: (10 - 4) - 3 and (64 / 4) / 2.
            ("10 - 4 - 3", 3.0),
            ("64 / 4 / 2", 8.0),
            // Right-associative power: 2^(3^2) = 2^9.
            ("2^3^2", 512.0),
            // Power binds tighter than unary minus, and takes a signed exponent.
            ("-2^2", -4.0),
            ("2^-1", 0.5),
            ("(-2)^3", -8.0),
            ("(-2)^2", 4.0),
            ("- -3", 3.0),
            ("+3 - -x", 4.0),
            ("2 * -x", -2.0),
            (".5 + 1. + 1e-3 * 1e3", 2.5),
            ("x^2 + y^2 + z^2 - 1", 13.0),
            ("x*y*z", 6.0),
            ("z / y ^ 2", 0.75),
            ("sqrt(16) + abs(-3)", 7.0),
            ("floor(-1.5) + ceil(-1.5)", -3.0),
            // Truncated remainder, sign of the dividend.
            ("mod(-7, 3)", -1.0),
            ("mod(7, -3)", 1.0),
            ("mod(7.5, 2)", 1.5),
            ("min(3, x, 2)", 1.0),
            ("max(y, z, 0)", 3.0),
            ("pow(2, 10)", 1024.0),
            ("pow(y, 0.5)", std::f64::consts::SQRT_2),
            ("exp(log(5))", 5.0),
            ("log(e)", 1.0),
            ("2*e", 2.0 * E),
            ("sin(pi / 2) + cos(0)", 2.0),
            ("tan(pi / 4)", 1.0),
            ("asin(1) + acos(1)", FRAC_PI_2),
            ("atan(1) * 4", PI),
            // atan2(y, x) of the point (-1, 1): 3π/4.
            ("atan2(1, -1)", 0.75 * PI),
            ("atan2(-1, 0)", -FRAC_PI_2),
        ];
        for &(text, expected) in cases {
            let got = value(text, p);
            assert!(close(got, expected), "{text} = {got}, expected {expected}");
        }
        assert!(value("sqrt(-1)", p).is_nan());
        assert!(value("log(-x)", p).is_nan());
        assert!(value("pow(-8, 1/3)", p).is_nan());
        assert_eq!(value("1 / (x - 1)", p), f64::INFINITY);
        assert_eq!(
            value("noise3d(x + 0.14, y * 21, z + 4)", p),
            noise3_f64([1.0 + 0.14, 42.0, 7.0])
        );
    }

    /// A random expression over the whole language, fully parenthesised.
    pub(super) fn random_expression(rng: &mut Rng, depth: u32, smooth: bool) -> String {
        let pick = |rng: &mut Rng, n: usize| ((rng.next_f32() * n as f32) as usize).min(n - 1);
        if depth == 0 || rng.next_f32() < 0.2 {
            return match pick(rng, 5) {
                0 => "x".to_string(),
                1 => "y".to_string(),
                2 => "z".to_string(),
                _ => format!("{:.3}", rng.next_f32() * 6.0 - 3.0),
            };
        }
        let sub = |rng: &mut Rng| random_expression(rng, depth - 1, smooth);
        let unary = [
            "sin", "cos", "tan", "asin", "acos", "atan", "sqrt", "abs", "exp", "log", "floor",
            "ceil",
        ];
        let binary = ["atan2", "min", "max", "pow", "mod"];
        match pick(rng, 10) {
            0 => format!("({} + {})", sub(rng), sub(rng)),
            1 => format!("({} - {})", sub(rng), sub(rng)),
            2 => format!("({} * {})", sub(rng), sub(rng)),
            3 => format!("({} / {})", sub(rng), sub(rng)),
            4 => {
                if rng.next_f32() < 0.6 {
                    format!("({})^{}", sub(rng), pick(rng, 7) as i32 - 3)
                } else {
                    format!("({})^({})", sub(rng), sub(rng))
                }
            }
            5 | 6 => {
                let limit = if smooth { unary.len() - 2 } else { unary.len() };
                format!("{}({})", unary[pick(rng, limit)], sub(rng))
            }
            7 | 8 => {
                let limit = if smooth {
                    binary.len() - 1
                } else {
                    binary.len()
                };
                format!("{}({}, {})", binary[pick(rng, limit)], sub(rng), sub(rng))
            }
            _ => format!("noise3d({}, {}, {})", sub(rng), sub(rng), sub(rng)),
        }
    }

    pub(super) fn random_box(rng: &mut Rng) -> ([f64; 3], [f64; 3]) {
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        let scale = 10f64.powf(rng.next_f32() as f64 * 4.0 - 3.0);
        for axis in 0..3 {
            let center = (rng.next_f32() as f64 * 2.0 - 1.0) * 4.0;
            let half = scale * rng.next_f32() as f64;
            lo[axis] = center - half;
            hi[axis] = center + half;
        }
        (lo, hi)
    }

    pub(super) fn sample(rng: &mut Rng, lo: [f64; 3], hi: [f64; 3], index: usize) -> [f64; 3] {
        let mut p = [0.0; 3];
        for axis in 0..3 {
            // The first eight samples are the corners, where interval ends are computed.
            let s = if index < 8 {
                ((index >> axis) & 1) as f64
            } else {
                rng.next_f32() as f64
            };
            // Clamped: lo + (hi - lo) s may round past hi.
            p[axis] = (lo[axis] + (hi[axis] - lo[axis]) * s).clamp(lo[axis], hi[axis]);
        }
        p
    }
}
