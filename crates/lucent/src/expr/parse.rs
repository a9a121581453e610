//! Reading expression text: the lexer, the recursive-descent grammar (see the precedence list in
//! the parent module's docs), names (coordinates, constants, the scene's parameters), the
//! function table and every message an expression can be refused with. The result is a syntax
//! tree, already folded as it is built (`tree`).

use super::program::Op;
use super::tree::Node;
use super::{ExpressionError, MAX_NESTING};
use crate::suggest::suggestion;
use std::f64::consts::{E, PI};

/// Deepest syntax tree (long sums are left-deep chains); keeps the recursive passes bounded.
const MAX_TREE_DEPTH: usize = 2000;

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

/// Checks the parameters, then reads `text` into its syntax tree.
pub(super) fn syntax_tree(
    text: &str,
    parameters: &[(String, f64)],
) -> Result<Node, ExpressionError> {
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
    Ok(tree)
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

#[cfg(test)]
mod tests {
    use super::MAX_TREE_DEPTH;
    use crate::expr::tests::{error, parse};
    use crate::expr::{Expression, MAX_NESTING};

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
}
