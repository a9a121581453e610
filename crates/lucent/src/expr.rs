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

use crate::texture::noise::{
    noise3_enclosure_f64, noise3_f64, noise3_interval_f64, noise3_with_gradient, NOISE_BOUND,
};
use std::f64::consts::{E, FRAC_PI_2, PI, TAU};
use std::fmt;

/// Evaluation stack slots: the most intermediate values an expression may need at once.
pub const MAX_STACK: usize = 32;

/// Deepest nesting of parentheses, calls and unary operators the parser follows.
pub use crate::limits::MAX_EXPRESSION_NESTING as MAX_NESTING;

/// Deepest syntax tree (long sums are left-deep chains); keeps the recursive passes bounded.
const MAX_TREE_DEPTH: usize = 2000;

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

/// One instruction of the postfix program (and one node kind of the syntax tree).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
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
    fn is_commutative(self) -> bool {
        matches!(self, Op::Add | Op::Multiply | Op::Min | Op::Max)
    }
}

/// Functions callable by name: (name, argument count (0 = two or more), instruction, what the
/// arguments are, for messages).
const FUNCTIONS: [(&str, usize, Op, &str); 18] = [
    ("sin", 1, Op::Sin, "x"),
    ("cos", 1, Op::Cos, "x"),
    ("tan", 1, Op::Tan, "x"),
    ("asin", 1, Op::Asin, "x"),
    ("acos", 1, Op::Acos, "x"),
    ("atan", 1, Op::Atan, "x"),
    ("atan2", 2, Op::Atan2, "y, x"),
    ("sqrt", 1, Op::Sqrt, "x"),
    ("abs", 1, Op::Abs, "x"),
    ("min", 0, Op::Min, "a, b, ..."),
    ("max", 0, Op::Max, "a, b, ..."),
    ("pow", 2, Op::Power, "base, exponent"),
    ("exp", 1, Op::Exp, "x"),
    ("log", 1, Op::Log, "x"),
    ("floor", 1, Op::Floor, "x"),
    ("ceil", 1, Op::Ceil, "x"),
    ("mod", 2, Op::Mod, "a, b"),
    ("noise3d", 3, Op::Noise, "x, y, z"),
];

/// Names with a fixed meaning, which parameters may not take.
const BUILTIN_NAMES: [&str; 5] = ["x", "y", "z", "pi", "e"];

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
        validate_parameters(parameters)?;
        let tokens = tokenize(text)?;
        let mut parser = Parser {
            tokens,
            position: 0,
            parameters,
            nesting: 0,
        };
        let tree = parser.expression()?;
        parser.finish()?;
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

    /// The interpreter, shared by every number type: a fixed stack, no allocation.
    #[inline(always)]
    fn run<A: Algebra>(&self, variables: [A; 3]) -> A {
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
        for &op in &self.code {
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
        debug_assert!(top == 1 && self.stack_needed <= MAX_STACK);
        stack[0]
    }
}

fn validate_parameters(parameters: &[(String, f64)]) -> Result<(), ExpressionError> {
    let error = |message: String| Err(ExpressionError { column: 0, message });
    for (index, (name, value)) in parameters.iter().enumerate() {
        let mut chars = name.chars();
        let is_identifier = chars
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !is_identifier {
            return error(format!(
                "parameter `{name}` is not a name (letters, digits and `_`, not starting with a \
                 digit)"
            ));
        }
        if BUILTIN_NAMES.contains(&name.as_str()) || function(name).is_some() {
            return error(format!(
                "parameter `{name}` has the name of a built-in; choose another name"
            ));
        }
        if !value.is_finite() {
            return error(format!("parameter `{name}` must be a finite number"));
        }
        if parameters[..index].iter().any(|(other, _)| other == name) {
            return error(format!("parameter `{name}` is given twice"));
        }
    }
    Ok(())
}

fn function(name: &str) -> Option<(usize, Op, &'static str)> {
    FUNCTIONS
        .iter()
        .find(|(n, ..)| *n == name)
        .map(|&(_, arity, op, arguments)| (arity, op, arguments))
}

/// The closest candidate to a misspelt name, if close enough to be a plausible typo.
fn suggestion<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = if name.chars().count() <= 3 { 1 } else { 2 };
    candidates
        .into_iter()
        .map(|candidate| (edit_distance(name, candidate), candidate))
        .filter(|&(distance, _)| distance <= limit)
        .min_by_key(|&(distance, _)| distance)
        .map(|(_, candidate)| candidate)
}

/// Levenshtein distance, counting a swap of neighbours as one edit (sni -> sin).
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut rows = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in rows.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in rows[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let substitution = rows[i - 1][j - 1] + usize::from(a[i - 1] != b[j - 1]);
            let mut best = substitution.min(rows[i - 1][j] + 1).min(rows[i][j - 1] + 1);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(rows[i - 2][j - 2] + 1);
            }
            rows[i][j] = best;
        }
    }
    rows[a.len()][b.len()]
}

// ---------------------------------------------------------------------------------------------
// Tokens and parser.

#[derive(Clone, Debug, PartialEq)]
enum TokenKind {
    Number(f64),
    Name(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LeftParen,
    RightParen,
    Comma,
    End,
}

#[derive(Clone, Debug)]
struct Token {
    kind: TokenKind,
    /// 1-based character column of the token's first character.
    column: usize,
    text: String,
}

impl Token {
    fn describe(&self) -> String {
        match self.kind {
            TokenKind::End => "the end of the expression".to_string(),
            TokenKind::Number(_) => format!("the number `{}`", self.text),
            TokenKind::Name(_) => format!("the name `{}`", self.text),
            _ => format!("`{}`", self.text),
        }
    }
}

fn tokenize(text: &str) -> Result<Vec<Token>, ExpressionError> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let column = i + 1;
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let kind = if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            while i < chars.len() && chars[i].is_ascii_digit() {
                i += 1;
            }
            if i < chars.len() && chars[i] == '.' {
                i += 1;
                while i < chars.len() && chars[i].is_ascii_digit() {
                    i += 1;
                }
            }
            // An exponent only when digits follow, so `2e` stays `2` then the name `e`.
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let literal: String = chars[start..i].iter().collect();
            let value: f64 = literal.parse().map_err(|_| ExpressionError {
                column,
                message: format!("`{literal}` is not a number"),
            })?;
            if !value.is_finite() {
                return Err(ExpressionError {
                    column,
                    message: format!("the number `{literal}` is too large"),
                });
            }
            TokenKind::Number(value)
        } else if c.is_ascii_alphabetic() || c == '_' {
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            TokenKind::Name(chars[start..i].iter().collect())
        } else {
            i += 1;
            match c {
                '+' => TokenKind::Plus,
                '-' => TokenKind::Minus,
                '*' => TokenKind::Star,
                '/' => TokenKind::Slash,
                '^' => TokenKind::Caret,
                '(' => TokenKind::LeftParen,
                ')' => TokenKind::RightParen,
                ',' => TokenKind::Comma,
                _ => {
                    return Err(ExpressionError {
                        column,
                        message: format!(
                            "unexpected character `{c}`; expected a number, a name, an operator \
                             (+ - * / ^), `(`, `)` or `,`"
                        ),
                    })
                }
            }
        };
        tokens.push(Token {
            kind,
            column,
            text: chars[start..i].iter().collect(),
        });
    }
    tokens.push(Token {
        kind: TokenKind::End,
        column: chars.len() + 1,
        text: String::new(),
    });
    Ok(tokens)
}

/// A syntax tree node with what the passes need: its depth and its stack need.
#[derive(Clone, Debug, PartialEq)]
struct Node {
    op: Op,
    children: Vec<Node>,
    depth: usize,
    stack_needed: usize,
}

impl Node {
    fn leaf(op: Op) -> Node {
        Node {
            op,
            children: Vec::new(),
            depth: 1,
            stack_needed: 1,
        }
    }

    fn constant_value(&self) -> Option<f64> {
        match self.op {
            Op::Constant(c) => Some(c),
            _ => None,
        }
    }

    /// Builds `op(children)`, folding constants and simplifying powers.
    fn apply(op: Op, mut children: Vec<Node>) -> Node {
        if children.iter().all(|c| c.constant_value().is_some()) {
            let mut code: Vec<Op> = children.iter().map(|c| c.op).collect();
            code.push(op);
            let program = Expression {
                code,
                stack_needed: children.len().max(1),
                source: String::new(),
            };
            return Node::leaf(Op::Constant(program.eval([0.0; 3])));
        }
        match op {
            // x*x: one operand, and its square is known to be >= 0 (a tighter interval).
            Op::Multiply if children[0] == children[1] => {
                children.truncate(1);
                return Node::apply(Op::PowerInteger(2), children);
            }
            Op::Power => {
                if let Some(exponent) = children[1].constant_value() {
                    if exponent.fract() == 0.0 && exponent.abs() <= MAX_INTEGER_EXPONENT {
                        let base = children.swap_remove(0);
                        return match exponent as i32 {
                            // powf(a, 0) is 1 even for NaN a.
                            0 => Node::leaf(Op::Constant(1.0)),
                            1 => base,
                            n => Node::apply(Op::PowerInteger(n), vec![base]),
                        };
                    }
                }
            }
            _ => {}
        }
        let depth = 1 + children.iter().map(|c| c.depth).max().unwrap_or(0);
        let needs: Vec<usize> = children.iter().map(|c| c.stack_needed).collect();
        let stack_needed = match needs.as_slice() {
            [] => 1,
            [a] => *a,
            [a, b] if op.is_commutative() => {
                if a == b {
                    a + 1
                } else {
                    *a.max(b)
                }
            }
            // Operands in order: the k-th waits on k values below it.
            _ => needs
                .iter()
                .enumerate()
                .map(|(k, n)| n + k)
                .max()
                .unwrap_or(1),
        };
        Node {
            op,
            children,
            depth,
            stack_needed,
        }
    }

    fn emit(&self, code: &mut Vec<Op>) {
        match self.children.as_slice() {
            [a, b] if self.op.is_commutative() && b.stack_needed > a.stack_needed => {
                b.emit(code);
                a.emit(code);
            }
            children => children.iter().for_each(|c| c.emit(code)),
        }
        code.push(self.op);
    }
}

struct Parser<'a> {
    tokens: Vec<Token>,
    position: usize,
    parameters: &'a [(String, f64)],
    nesting: usize,
}

type Parsed = Result<Node, ExpressionError>;

impl Parser<'_> {
    fn peek(&self) -> &Token {
        &self.tokens[self.position.min(self.tokens.len() - 1)]
    }

    fn advance(&mut self) -> Token {
        let token = self.peek().clone();
        if self.position < self.tokens.len() - 1 {
            self.position += 1;
        }
        token
    }

    fn error<T>(column: usize, message: String) -> Result<T, ExpressionError> {
        Err(ExpressionError { column, message })
    }

    fn combine(&self, op: Op, children: Vec<Node>, column: usize) -> Parsed {
        let node = Node::apply(op, children);
        if node.depth > MAX_TREE_DEPTH {
            return Self::error(
                column,
                format!("the expression is too long or nested (more than {MAX_TREE_DEPTH} levels)"),
            );
        }
        Ok(node)
    }

    /// sum := product (('+' | '-') product)*
    fn expression(&mut self) -> Parsed {
        let mut left = self.product()?;
        loop {
            let op = match self.peek().kind {
                TokenKind::Plus => Op::Add,
                TokenKind::Minus => Op::Subtract,
                _ => return Ok(left),
            };
            let column = self.advance().column;
            let right = self.product()?;
            left = self.combine(op, vec![left, right], column)?;
        }
    }

    /// product := unary (('*' | '/') unary)*
    fn product(&mut self) -> Parsed {
        let mut left = self.unary()?;
        loop {
            let op = match self.peek().kind {
                TokenKind::Star => Op::Multiply,
                TokenKind::Slash => Op::Divide,
                _ => return Ok(left),
            };
            let column = self.advance().column;
            if op == Op::Multiply && self.peek().kind == TokenKind::Star {
                return Self::error(
                    column,
                    "unexpected `**`; write powers as `a ^ b`".to_string(),
                );
            }
            let right = self.unary()?;
            left = self.combine(op, vec![left, right], column)?;
        }
    }

    /// unary := ('-' | '+') unary | power. Every recursion of the grammar passes here, so the
    /// nesting limit is kept here.
    fn unary(&mut self) -> Parsed {
        let column = self.peek().column;
        if self.nesting >= MAX_NESTING {
            return Self::error(
                column,
                format!("the expression nests too deeply (more than {MAX_NESTING} levels)"),
            );
        }
        self.nesting += 1;
        let result = match self.peek().kind {
            TokenKind::Minus => {
                self.advance();
                self.unary()
                    .and_then(|operand| self.combine(Op::Negate, vec![operand], column))
            }
            TokenKind::Plus => {
                self.advance();
                self.unary()
            }
            _ => self.power(),
        };
        self.nesting -= 1;
        result
    }

    /// power := primary ('^' unary)?, right-associative through `unary`.
    fn power(&mut self) -> Parsed {
        let base = self.primary()?;
        if self.peek().kind != TokenKind::Caret {
            return Ok(base);
        }
        let column = self.advance().column;
        let exponent = self.unary()?;
        self.combine(Op::Power, vec![base, exponent], column)
    }

    fn primary(&mut self) -> Parsed {
        let token = self.advance();
        match token.kind {
            TokenKind::Number(value) => Ok(Node::leaf(Op::Constant(value))),
            TokenKind::LeftParen => {
                let inner = self.expression()?;
                let close = self.peek().clone();
                if close.kind != TokenKind::RightParen {
                    return Self::error(
                        close.column,
                        format!(
                            "expected `)` to close the `(` at column {}, found {}",
                            token.column,
                            close.describe()
                        ),
                    );
                }
                self.advance();
                Ok(inner)
            }
            TokenKind::Name(ref name) => {
                if self.peek().kind == TokenKind::LeftParen {
                    self.call(&token, name)
                } else {
                    self.name(&token, name)
                }
            }
            _ => Self::error(
                token.column,
                format!(
                    "expected a number, a name or `(`, found {}",
                    token.describe()
                ),
            ),
        }
    }

    fn name(&self, token: &Token, name: &str) -> Parsed {
        let constant = match name {
            "x" => return Ok(Node::leaf(Op::X)),
            "y" => return Ok(Node::leaf(Op::Y)),
            "z" => return Ok(Node::leaf(Op::Z)),
            "pi" => Some(PI),
            "e" => Some(E),
            _ => self
                .parameters
                .iter()
                .find(|(parameter, _)| parameter == name)
                .map(|&(_, value)| value),
        };
        if let Some(value) = constant {
            return Ok(Node::leaf(Op::Constant(value)));
        }
        if function(name).is_some() {
            return Self::error(
                token.column,
                format!("`{name}` is a function; expected `(` after it, as in `{name}(x)`"),
            );
        }
        let candidates = BUILTIN_NAMES
            .iter()
            .copied()
            .chain(self.parameters.iter().map(|(n, _)| n.as_str()));
        let hint = match suggestion(name, candidates) {
            Some(close) => format!(" (did you mean `{close}`?)"),
            None if self.parameters.is_empty() => {
                "; expected x, y, z, pi, e or a parameter (this object has none)".to_string()
            }
            None => {
                let names: Vec<String> = self
                    .parameters
                    .iter()
                    .map(|(n, _)| format!("`{n}`"))
                    .collect();
                format!(
                    "; expected x, y, z, pi, e or a parameter ({})",
                    names.join(", ")
                )
            }
        };
        Self::error(token.column, format!("unknown name `{name}`{hint}"))
    }

    fn call(&mut self, token: &Token, name: &str) -> Parsed {
        let Some((arity, op, arguments)) = function(name) else {
            let is_value = BUILTIN_NAMES.contains(&name)
                || self
                    .parameters
                    .iter()
                    .any(|(parameter, _)| parameter == name);
            let message = if is_value {
                format!("`{name}` is not a function; write `{name} * (...)` to multiply")
            } else {
                match suggestion(name, FUNCTIONS.iter().map(|f| f.0)) {
                    Some(close) => format!("unknown function `{name}` (did you mean `{close}`?)"),
                    None => format!("unknown function `{name}`"),
                }
            };
            return Self::error(token.column, message);
        };
        let open = self.advance();
        let mut children = Vec::new();
        if self.peek().kind != TokenKind::RightParen {
            loop {
                children.push(self.expression()?);
                let next = self.peek().clone();
                match next.kind {
                    TokenKind::Comma => {
                        self.advance();
                    }
                    TokenKind::RightParen => break,
                    _ => {
                        return Self::error(
                            next.column,
                            format!(
                                "expected `,` or `)` to close the `(` of `{name}` at column {}, \
                                 found {}",
                                open.column,
                                next.describe()
                            ),
                        )
                    }
                }
            }
        }
        self.advance();
        let count = children.len();
        if arity == 0 {
            if count < 2 {
                return Self::error(
                    token.column,
                    format!("`{name}` takes two or more arguments ({arguments}), found {count}"),
                );
            }
            let mut folded = children.into_iter();
            let mut result = folded
                .next()
                .unwrap_or_else(|| Node::leaf(Op::Constant(0.0)));
            for next in folded {
                result = self.combine(op, vec![result, next], token.column)?;
            }
            return Ok(result);
        }
        if count != arity {
            let plural = if arity == 1 { "argument" } else { "arguments" };
            return Self::error(
                token.column,
                format!("`{name}` takes {arity} {plural} ({arguments}), found {count}"),
            );
        }
        self.combine(op, children, token.column)
    }

    fn finish(&mut self) -> Result<(), ExpressionError> {
        let token = self.peek().clone();
        if token.kind == TokenKind::End {
            return Ok(());
        }
        let previous = &self.tokens[self.position.saturating_sub(1)];
        let juxtaposed = matches!(
            previous.kind,
            TokenKind::Number(_) | TokenKind::RightParen | TokenKind::Name(_)
        ) && matches!(
            token.kind,
            TokenKind::Number(_) | TokenKind::Name(_) | TokenKind::LeftParen
        ) && self.position > 0;
        let message = if token.kind == TokenKind::RightParen {
            "unexpected `)` without a matching `(`".to_string()
        } else if juxtaposed {
            format!(
                "expected an operator, found {} (write `*` to multiply)",
                token.describe()
            )
        } else {
            format!(
                "expected an operator or the end of the expression, found {}",
                token.describe()
            )
        };
        Self::error(token.column, message)
    }
}

// ---------------------------------------------------------------------------------------------
// Number types the interpreter runs on.

/// The operations of the language on one number type.
trait Algebra: Copy {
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
struct Dual {
    value: f64,
    gradient: [f64; 3],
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
fn outward(lo: f64, hi: f64) -> Interval {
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
    const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };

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
    fn touches_atan2_cut(self, x: Interval) -> bool {
        self.lo <= 0.0 && self.hi >= 0.0 && x.lo <= 0.0
    }

    /// If the truncated quotient a / b is one integer k over the whole box, k.
    fn constant_truncated_quotient(self, b: Interval) -> Option<f64> {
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
    use super::*;
    use crate::rng::Rng;

    fn parse(text: &str) -> Expression {
        match Expression::parse(text, &[]) {
            Ok(e) => e,
            Err(error) => panic!("{text}: {error}"),
        }
    }

    fn value(text: &str, p: [f64; 3]) -> f64 {
        parse(text).eval(p)
    }

    fn error(text: &str, parameters: &[(String, f64)]) -> ExpressionError {
        match Expression::parse(text, parameters) {
            Ok(_) => panic!("`{text}` parsed"),
            Err(error) => error,
        }
    }

    fn close(a: f64, b: f64) -> bool {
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

    #[test]
    fn parameters_are_constants() {
        let parameters = vec![("a".to_string(), 1.5), ("radius_2".to_string(), -2.0)];
        let e = Expression::parse("a * x + radius_2", &parameters).unwrap();
        assert_eq!(e.eval([2.0, 0.0, 0.0]), 1.0);
        // Parameters fold: a * 2 is one constant.
        let e = Expression::parse("a * 2 + x", &parameters).unwrap();
        assert_eq!(e.instruction_count(), 3);
        assert_eq!(e.eval([1.0, 0.0, 0.0]), 4.0);
    }

    #[test]
    fn folds_constants_and_squares() {
        assert_eq!(parse("2 * 3 + x").instruction_count(), 3);
        assert_eq!(parse("sin(pi / 2) * x").instruction_count(), 3);
        assert_eq!(parse("2 + 3 * 4").as_constant(), Some(14.0));
        assert_eq!(parse("x").as_constant(), None);
        // x*x becomes x^2: two instructions, and a square's interval never goes below 0.
        let square = parse("x*x");
        assert_eq!(square.instruction_count(), 2);
        assert_eq!(square.eval_interval([-1.0; 3], [2.0; 3]).0, 0.0);
        // x^1 is x, x^0 is 1.
        assert_eq!(parse("x^1").instruction_count(), 1);
        assert_eq!(parse("sqrt(x)^0").as_constant(), Some(1.0));
        assert_eq!(parse("(x + y)^2").instruction_count(), 4);
    }

    #[test]
    fn errors_say_what_was_expected_and_where() {
        let e = error("sni(x)", &[]);
        assert_eq!(e.column, 1);
        assert_eq!(e.message, "unknown function `sni` (did you mean `sin`?)");
        let e = error("1 + (x * 2", &[]);
        assert_eq!(e.column, 11);
        assert!(
            e.message
                .starts_with("expected `)` to close the `(` at column 5"),
            "{e}"
        );
        let e = error("sin(x", &[]);
        assert_eq!(e.column, 6);
        assert!(e.message.contains("expected `,` or `)`"), "{e}");
        let e = error("x + atan2(y)", &[]);
        assert_eq!(e.column, 5);
        assert_eq!(e.message, "`atan2` takes 2 arguments (y, x), found 1");
        let e = error("sqrt(x, y)", &[]);
        assert_eq!(e.message, "`sqrt` takes 1 argument (x), found 2");
        let e = error("min(x)", &[]);
        assert!(e.message.contains("two or more"), "{e}");
        let e = error("x + * 2", &[]);
        assert_eq!(e.column, 5);
        assert!(e.message.contains("found `*`"), "{e}");
        let e = error("2x", &[]);
        assert_eq!(e.column, 2);
        assert!(e.message.contains("write `*` to multiply"), "{e}");
        let e = error("x # 2", &[]);
        assert_eq!(e.column, 3);
        assert!(e.message.starts_with("unexpected character `#`"), "{e}");
        let e = error("", &[]);
        assert_eq!(e.column, 1);
        assert!(e.message.contains("found the end of the expression"), "{e}");
        let e = error("x)", &[]);
        assert_eq!(e.column, 2);
        let e = error("x ** 2", &[]);
        assert_eq!(e.column, 3);
        assert!(e.message.contains("a ^ b"), "{e}");
        let e = error("sin + 1", &[]);
        assert!(e.message.contains("is a function"), "{e}");
        let e = error("x(2)", &[]);
        assert!(e.message.contains("not a function"), "{e}");
        let e = error("1e999 * x", &[]);
        assert!(e.message.contains("too large"), "{e}");
        // Columns count characters, not bytes.
        let e = error("\u{3b1} + x", &[]);
        assert_eq!(e.column, 1);
        let e = error("\"\u{3b1}\" + wat", &[]);
        assert_eq!(e.column, 1);

        let parameters = vec![("alpha".to_string(), 1.0), ("b".to_string(), 2.0)];
        let e = error("x + alpah", &parameters);
        assert_eq!(e.column, 5);
        assert_eq!(e.message, "unknown name `alpah` (did you mean `alpha`?)");
        let e = error("qqq", &parameters);
        assert!(e.message.contains("(`alpha`, `b`)"), "{e}");
        let e = error("qqq", &[]);
        assert!(e.message.contains("has none"), "{e}");
        assert_eq!(e.to_string(), format!("column 1: {}", e.message));
    }

    #[test]
    fn bad_parameters_are_rejected() {
        for (name, value) in [
            ("x", 1.0),
            ("sin", 1.0),
            ("2a", 1.0),
            ("a b", 1.0),
            ("a", f64::NAN),
        ] {
            let e = error("1", &[(name.to_string(), value)]);
            assert_eq!(e.column, 0, "{name}");
            assert!(e.message.contains(name), "{e}");
        }
        let twice = vec![("a".to_string(), 1.0), ("a".to_string(), 2.0)];
        assert!(error("a", &twice).message.contains("twice"));
    }

    #[test]
    fn a_hundred_thousand_levels_of_nesting_are_an_error_not_a_stack_overflow() {
        // Run on the test thread's ordinary stack: the parser must stop at its limit long before.
        let n = 100_000;
        for (open, close) in [("(", ")"), ("sin(", ")"), ("-", ""), ("x^", ""), ("+", "")] {
            let deep = format!("{}x{}", open.repeat(n), close.repeat(n));
            let e = error(&deep, &[]);
            assert!(
                e.message.contains(&MAX_NESTING.to_string()) && e.message.contains("nests"),
                "{open}: {e}"
            );
        }
        // A 100k-term sum is flat, not nested, but its tree would be as deep: also refused.
        let long = vec!["x"; n].join(" + ");
        let e = error(&long, &[]);
        assert!(e.message.contains(&MAX_TREE_DEPTH.to_string()), "{e}");
    }

    #[test]
    fn limits_nesting_and_stack_depth() {
        // Deep parentheses stop with a message instead of overflowing the thread's stack.
        let deep = format!("{}x{}", "(".repeat(300), ")".repeat(300));
        assert!(error(&deep, &[]).message.contains("nests too deeply"));
        let fine = format!("{}x{}", "(".repeat(100), ")".repeat(100));
        assert_eq!(parse(&fine).eval([2.0, 0.0, 0.0]), 2.0);
        // A right-nested chain of powers needs one slot per level.
        let tower = format!("{}x{}", "x^(".repeat(40), ")".repeat(40));
        let e = error(&tower, &[]);
        assert!(e.message.contains("evaluation slots"), "{e}");
        let tower = format!("{}x{}", "x^(".repeat(20), ")".repeat(20));
        assert_eq!(parse(&tower).eval([1.0, 0.0, 0.0]), 1.0);
        // Long sums are left-deep and need only two slots; commutative operands are reordered
        // so a deep right operand goes first.
        let sum = vec!["x"; 1500].join(" + ");
        assert_eq!(parse(&sum).eval([1.0, 0.0, 0.0]), 1500.0);
        let right_sum = format!("{}x{}", "x + (".repeat(100), ")".repeat(100));
        assert_eq!(parse(&right_sum).eval([1.0, 0.0, 0.0]), 101.0);
        let too_long = vec!["x"; 3000].join(" + ");
        assert!(error(&too_long, &[]).message.contains("too long"));
    }

    /// A random expression over the whole language, fully parenthesised.
    fn random_expression(rng: &mut Rng, depth: u32, smooth: bool) -> String {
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

    fn random_box(rng: &mut Rng) -> ([f64; 3], [f64; 3]) {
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

    fn sample(rng: &mut Rng, lo: [f64; 3], hi: [f64; 3], index: usize) -> [f64; 3] {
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
            check_interval_soundness(seed, 1500);
            check_segment_soundness(seed, 1500);
        }
    }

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
