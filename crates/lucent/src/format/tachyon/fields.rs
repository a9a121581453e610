//! Reading a Tachyon object's fields from the [`Lexer`]'s words: keywords, numbers, vectors and
//! whole numbers, with errors that name file, line and column (and the line's text) and say what
//! was expected and what was found.

use super::LoadError;
use glam::Vec3;
use std::path::Path;

pub(super) use crate::format::text::lexer::Token;
pub(super) use crate::format::text::Tail;

/// Tachyon's dialect of the text readers' tokenizer: a `#` starts a comment only where a word
/// would start (Tachyon reads words with `scanf`).
pub(super) type Lexer<'a> = crate::format::text::lexer::Lexer<'a, true>;

/// One chunk's reader.
pub(super) struct Parser<'a> {
    pub(super) lexer: Lexer<'a>,
    pub(super) path: &'a Path,
}

impl<'a> Parser<'a> {
    pub(super) fn new(
        text: &'a str,
        first_line: usize,
        tail: Option<&'a Tail>,
        path: &'a Path,
    ) -> Self {
        Parser {
            lexer: Lexer::new(text, first_line, tail),
            path,
        }
    }

    pub(super) fn error_at(&self, line: usize, column: usize, message: String) -> LoadError {
        self.lexer.error_at(self.path, line, column, message)
    }

    /// An error at `token`, or where the chunk ends when there is none.
    pub(super) fn error(&self, token: Option<Token>, message: String) -> LoadError {
        match (token, self.lexer.tail) {
            (Some(t), _) => self.error_at(t.line, t.column, message),
            (None, Some(tail)) => self.error_at(tail.line, tail.column, message),
            (None, None) => {
                let (line, column) = self.lexer.end(&['\n', '\r', ' ', '\t']);
                self.error_at(line, column, message)
            }
        }
    }

    pub(super) fn found(&self, token: Option<Token>) -> String {
        match (token, self.lexer.tail) {
            (Some(t), _) => format!("'{}'", t.text),
            (None, Some(tail)) => format!("'{}'", tail.token),
            (None, None) => "the end of the file".into(),
        }
    }

    /// The keyword `upper` (in any case).
    #[inline]
    pub(super) fn keyword(&mut self, upper: &str) -> Result<Token<'a>, LoadError> {
        let token = self.lexer.next();
        match token {
            Some(t) if t.is(upper) => Ok(t),
            _ => Err(self.error(
                token,
                format!("expected {upper}, found {}", self.found(token)),
            )),
        }
    }

    /// Any word (a name, a mode).
    pub(super) fn word(&mut self, what: &str) -> Result<Token<'a>, LoadError> {
        let token = self.lexer.next();
        token
            .ok_or_else(|| self.error(None, format!("expected {what}, found {}", self.found(None))))
    }

    #[inline]
    pub(super) fn number(&mut self, what: &str) -> Result<f32, LoadError> {
        if let Some(v) = self.lexer.fast_number() {
            return Ok(v);
        }
        let token = self.lexer.next();
        if let Some(v) = token.and_then(|t| crate::format::number::parse_f32(t.text)) {
            if v.is_finite() {
                return Ok(v);
            }
            return Err(self.error(
                token,
                format!(
                    "expected a finite number ({what}), found {}",
                    self.found(token)
                ),
            ));
        }
        Err(self.error(
            token,
            format!("expected a number ({what}), found {}", self.found(token)),
        ))
    }

    #[inline]
    pub(super) fn vector(&mut self, what: &str) -> Result<Vec3, LoadError> {
        Ok(Vec3::new(
            self.number(what)?,
            self.number(what)?,
            self.number(what)?,
        ))
    }

    /// `KEYWORD x y z`.
    #[inline]
    pub(super) fn keyed_vector(&mut self, upper: &str) -> Result<Vec3, LoadError> {
        self.keyword(upper)?;
        self.vector(upper)
    }

    #[inline]
    pub(super) fn keyed_number(&mut self, upper: &str) -> Result<f32, LoadError> {
        self.keyword(upper)?;
        self.number(upper)
    }

    /// A whole number between `min` and `max`.
    #[inline]
    pub(super) fn integer(&mut self, what: &str, min: i64, max: i64) -> Result<i64, LoadError> {
        let (value, token) = match self.lexer.fast_integer() {
            Some(v) => (Some(v), None),
            None => {
                let token = self.lexer.next();
                (token.and_then(|t| t.text.parse::<i64>().ok()), token)
            }
        };
        match value {
            Some(v) if (min..=max).contains(&v) => Ok(v),
            Some(v) => {
                let (line, column) = self.lexer.here();
                Err(self.error_at(
                    line,
                    column.saturating_sub(v.to_string().len()),
                    format!("{what} must be between {min} and {max}, found {v}"),
                ))
            }
            None => Err(self.error(
                token,
                format!(
                    "expected a whole number ({what}), found {}",
                    self.found(token)
                ),
            )),
        }
    }

    pub(super) fn color(&mut self) -> Result<Vec3, LoadError> {
        self.keyed_vector("COLOR")
    }
}
