//! The syntax tree the parser builds and its compilation to the postfix program: constants are
//! folded as each node is made, `x*x` becomes `x^2`, constant integer powers are specialised,
//! and each node knows its depth and its stack need, so that commutative operands can be emitted
//! deeper-first and the evaluation stack stays shallow (Sethi–Ullman).

use super::program::{self, Op};
use super::MAX_INTEGER_EXPONENT;

/// A syntax tree node with what the passes need: its depth and its stack need.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Node {
    op: Op,
    children: Vec<Node>,
    pub(super) depth: usize,
    pub(super) stack_needed: usize,
}

impl Node {
    pub(super) fn leaf(op: Op) -> Node {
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
    pub(super) fn apply(op: Op, mut children: Vec<Node>) -> Node {
        if children.iter().all(|c| c.constant_value().is_some()) {
            let mut code: Vec<Op> = children.iter().map(|c| c.op).collect();
            code.push(op);
            return Node::leaf(Op::Constant(program::run(&code, [0.0; 3])));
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

    pub(super) fn emit(&self, code: &mut Vec<Op>) {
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

#[cfg(test)]
mod tests {
    use crate::expr::tests::parse;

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
}
