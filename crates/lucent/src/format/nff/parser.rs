//! Reading an NFF entity's fields from the [`Lexer`]'s words: numbers, vectors and whole numbers,
//! with the errors (file, line, column and the line's text) and warnings that name where they
//! are, and the warning for extra fields left on an entity's last line.

use super::lexer::{Lexer, Token};
use super::{LoadError, Warning};
use glam::Vec3;
use std::path::Path;

/// One chunk's reader: its words, the file named in messages, and the warnings found so far.
pub(super) struct Parser<'a> {
    pub(super) lexer: Lexer<'a>,
    pub(super) path: &'a Path,
    pub(super) warnings: Vec<Warning>,
}

impl<'a> Parser<'a> {
    fn error_at(&self, line: usize, column: usize, message: String) -> LoadError {
        self.lexer.error_at(self.path, line, column, message)
    }

    pub(super) fn error(&self, token: Option<Token>, message: String) -> LoadError {
        match token {
            Some(t) => self.error_at(t.line, t.column, message),
            None => match self.lexer.tail {
                Some(tail) => self.error_at(tail.line, tail.column, message),
                None => {
                    // The end of the input, found only when reporting it: the end of the last
                    // line (not the empty line after a final newline).
                    let (line, column) = self.lexer.end(&['\n', '\r']);
                    self.error_at(line, column, message)
                }
            },
        }
    }

    /// What was found where a token was expected and none was left in the chunk.
    fn found_at_end(&self) -> String {
        match self.lexer.tail {
            Some(tail) => format!("'{}'", tail.token),
            None => "the end of the file".into(),
        }
    }

    pub(super) fn warn(&mut self, line: usize, message: String) {
        self.warnings.push(Warning {
            path: self.path.to_path_buf(),
            line,
            message,
        });
    }

    pub(super) fn found(&self, token: Option<Token>) -> String {
        match token {
            Some(t) => format!("'{}'", t.text),
            None => self.found_at_end(),
        }
    }

    pub(super) fn number(&mut self, what: &str) -> Result<f32, LoadError> {
        self.number_with(|| what.to_string())
    }

    /// `what` describes the number for messages; it is only called on an error.
    #[inline]
    pub(super) fn number_with(&mut self, what: impl Fn() -> String) -> Result<f32, LoadError> {
        // The fast path's values are finite (under 2^24 * 10^10).
        if let Some(v) = self.lexer.fast_number() {
            return Ok(v);
        }
        let token = self.lexer.next();
        if let Some(t) = token {
            if let Some(v) = crate::format::number::parse_f32(t.text) {
                if v.is_finite() {
                    return Ok(v);
                }
            }
        }
        let what = what();
        let Some(t) = token else {
            return Err(self.error(
                None,
                format!("expected a number ({what}), found {}", self.found_at_end()),
            ));
        };
        match t.text.parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(self.error(
                token,
                format!("expected a finite number ({what}), found '{}'", t.text),
            )),
            Err(_) => Err(self.error(
                token,
                format!("expected a number ({what}), found '{}'", t.text),
            )),
        }
    }

    pub(super) fn vector(&mut self, what: &str) -> Result<Vec3, LoadError> {
        self.vector_with(|| what.to_string())
    }

    #[inline]
    pub(super) fn vector_with(&mut self, what: impl Fn() -> String) -> Result<Vec3, LoadError> {
        Ok(Vec3::new(
            self.number_with(|| format!("{} x", what()))?,
            self.number_with(|| format!("{} y", what()))?,
            self.number_with(|| format!("{} z", what()))?,
        ))
    }

    pub(super) fn integer(&mut self, what: &str, min: u64, max: u64) -> Result<u64, LoadError> {
        let token = self.lexer.next();
        let Some(t) = token else {
            return Err(self.error(
                None,
                format!(
                    "expected a whole number ({what}), found {}",
                    self.found_at_end()
                ),
            ));
        };
        let value = t.text.parse::<u64>().ok().or_else(|| {
            // Accept "512.0" as 512 but not "512.5".
            t.text
                .parse::<f64>()
                .ok()
                .filter(|v| v.fract() == 0.0 && *v >= 0.0 && *v < 1e18)
                .map(|v| v as u64)
        });
        match value {
            Some(v) if (min..=max).contains(&v) => Ok(v),
            Some(v) => Err(self.error(
                token,
                format!("{what} must be between {min} and {max}, found {v}"),
            )),
            None => Err(self.error(
                token,
                format!("expected a whole number ({what}), found '{}'", t.text),
            )),
        }
    }

    /// Extra fields after an entity: ignored, with a warning.
    pub(super) fn finish_line(&mut self, entity: &str) {
        if self.lexer.more_on_line() {
            let line = self.lexer.last_line;
            let mut extra = 0;
            while self.lexer.more_on_line() {
                self.lexer.next();
                extra += 1;
            }
            self.warn(
                line,
                format!("{extra} extra field(s) after the {entity} ignored"),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::format::nff::tests::{error, VIEW};

    #[test]
    fn errors_name_line_column_and_expectation() {
        let e = error(&format!("{VIEW}s 0 0 zero 1\n"));
        assert!(
            e.starts_with("test.nff:8:7: expected a number (sphere centre z), found 'zero'"),
            "{e}"
        );
        assert!(e.contains("s 0 0 zero 1") && e.contains("^"), "{e}");
        let e = error(&format!("{VIEW}x 1 2 3\n"));
        assert!(e.contains("test.nff:8:1: unknown entity 'x'"), "{e}");
        let e = error(&format!("{VIEW}p 4\n0 0 0\n1 0 0\n1 1 0\ns 0 0 0 1\n"));
        assert!(
            e.contains("test.nff:12:1: expected a number (vertex 4 of 4 x), found 's'"),
            "{e}"
        );
        let e = error(&format!("{VIEW}s 0 0 0\n"));
        assert!(
            e.contains("expected a number (sphere radius), found the end of the file"),
            "{e}"
        );
        let e = error(&format!("{VIEW}s 0 0 nan 1\n"));
        assert!(e.contains("expected a finite number"), "{e}");
        let e = error(&format!("{VIEW}s 0 0 inf 1\n"));
        assert!(e.contains("expected a finite number"), "{e}");
        let e = error(&format!("{VIEW}p 2\n0 0 0\n1 0 0\n"));
        assert!(e.contains("at least 3 vertices"), "{e}");
    }
}
