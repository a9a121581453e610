//! The NFF tokenizer: a chunk of text cut into whitespace-separated words, each with its line and
//! column, `#` comments skipped, and numbers read in place where the fast path applies. It
//! allocates nothing; a chunk cut short sees the first word after it through its [`Tail`].

const WORD: u8 = 0;
const BLANK: u8 = 1;
const NEWLINE: u8 = 2;
const COMMENT: u8 = 3;

/// Byte classes for the tokenizer.
static CLASS: [u8; 256] = {
    let mut class = [WORD; 256];
    class[b' ' as usize] = BLANK;
    class[b'\t' as usize] = BLANK;
    class[b'\r' as usize] = BLANK;
    class[0x0b] = BLANK;
    class[0x0c] = BLANK;
    class[b'\n' as usize] = NEWLINE;
    class[b'#' as usize] = COMMENT;
    class
};

#[derive(Clone, Copy, Debug)]
pub(super) struct Token<'a> {
    pub(super) text: &'a str,
    pub(super) line: usize,
    pub(super) column: usize,
}

/// The first token of the chunk after this one (chunks end just before an entity line), so that
/// an entity cut short by the chunk's end reports what really follows it.
#[derive(Clone, Debug)]
pub(super) struct Tail {
    pub(super) token: String,
    pub(super) line: usize,
    pub(super) line_text: String,
}

/// A tokenizer over one chunk: whitespace-separated words with their line and column, no
/// allocation.
pub(super) struct Lexer<'a> {
    pub(super) text: &'a str,
    /// The line number of the chunk's first line.
    pub(super) first_line: usize,
    pub(super) tail: Option<&'a Tail>,
    position: usize,
    line: usize,
    line_start: usize,
    peeked: Option<Option<Token<'a>>>,
    /// The line of the last token consumed.
    pub(super) last_line: usize,
}

impl<'a> Lexer<'a> {
    pub(super) fn new(text: &'a str, first_line: usize, tail: Option<&'a Tail>) -> Self {
        Lexer {
            text,
            first_line,
            tail,
            position: 0,
            line: first_line,
            line_start: 0,
            peeked: None,
            last_line: 0,
        }
    }

    /// The position of the first byte from `i` on that is neither a blank nor a line end,
    /// counting the lines passed.
    #[inline(always)]
    fn skip_blanks(&mut self, mut i: usize) -> usize {
        let bytes = self.text.as_bytes();
        while let Some(&b) = bytes.get(i) {
            match CLASS[b as usize] {
                BLANK => i += 1,
                NEWLINE => {
                    i += 1;
                    self.line += 1;
                    self.line_start = i;
                }
                _ => break,
            }
        }
        i
    }

    fn scan(&mut self) -> Option<Token<'a>> {
        let bytes = self.text.as_bytes();
        let mut i = self.position;
        loop {
            i = self.skip_blanks(i);
            if i >= bytes.len() {
                self.position = i;
                return None;
            }
            if bytes[i] == b'#' {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            let start = i;
            while let Some(&b) = bytes.get(i) {
                if CLASS[b as usize] != WORD {
                    break;
                }
                i += 1;
            }
            self.position = i;
            // Token boundaries are ASCII bytes, so the slice is valid UTF-8.
            return Some(Token {
                text: &self.text[start..i],
                line: self.line,
                column: start - self.line_start + 1,
            });
        }
    }

    /// The next token as a number, parsed in place by the fast path (see
    /// [`crate::format::number::fast_prefix`]); None, consuming nothing, where that does not apply (a
    /// peeked token, a comment, the end, a token that is not such a number), and the caller
    /// then takes the token as usual. Skipped blanks and line ends stay skipped: scanning from
    /// there finds the same token at the same line and column.
    #[inline(always)]
    pub(super) fn fast_number(&mut self) -> Option<f32> {
        if self.peeked.is_some() {
            return None;
        }
        let bytes = self.text.as_bytes();
        let i = self.skip_blanks(self.position);
        self.position = i;
        let (value, end) = crate::format::number::fast_prefix(bytes, i)?;
        if bytes.get(end).is_some_and(|&b| CLASS[b as usize] == WORD) {
            return None;
        }
        self.position = end;
        self.last_line = self.line;
        Some(value)
    }

    pub(super) fn peek(&mut self) -> Option<Token<'a>> {
        if self.peeked.is_none() {
            let t = self.scan();
            self.peeked = Some(t);
        }
        self.peeked.unwrap()
    }

    pub(super) fn next(&mut self) -> Option<Token<'a>> {
        let t = match self.peeked.take() {
            Some(t) => t,
            None => self.scan(),
        };
        if let Some(t) = t {
            self.last_line = t.line;
        }
        t
    }

    /// Is the next token on the line of the last one consumed?
    pub(super) fn more_on_line(&mut self) -> bool {
        if self.peeked.is_none() && self.line == self.last_line {
            // Look without taking a token: a peeked number would miss the in-place fast path.
            // After blanks, a word starts the next token on this line; a line end or a comment
            // puts it on a later one.
            let bytes = self.text.as_bytes();
            let mut i = self.position;
            while bytes.get(i).is_some_and(|&b| CLASS[b as usize] == BLANK) {
                i += 1;
            }
            return bytes.get(i).is_some_and(|&b| CLASS[b as usize] == WORD);
        }
        let line = self.last_line;
        self.peek().is_some_and(|t| t.line == line)
    }

    pub(super) fn line_text(&self, line: usize) -> &'a str {
        if let Some(tail) = self.tail {
            if line == tail.line {
                return &tail.line_text;
            }
        }
        self.text
            .lines()
            .nth(line.saturating_sub(self.first_line))
            .unwrap_or("")
            .trim_end_matches('\r')
    }
}

#[cfg(test)]
mod tests {
    use crate::format::nff::tests::{error, parse_str, VIEW};
    use crate::shape::Shape;
    use glam::Vec3;

    #[test]
    fn numbers_parsed_in_place_equal_the_token_parse() {
        // Every path: the in-place fast path, forms it leaves to the token parser (more digits,
        // big exponents), a comment or a carriage return right after a number, and a number
        // glued to a word, which is an error at the token's column as before.
        let fields = [
            "1",
            "-2.5",
            "+.5",
            "5.",
            "0.998559",
            "-2.55836e-17",
            "1e10",
            "1E+3",
            "16777217",
            "3.14159265358979",
            "1e-30",
            "123456789012345678901",
        ];
        let centres = |text: &str| -> Vec<Vec3> {
            let loaded = parse_str(text).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            loaded
                .scene
                .shapes
                .iter()
                .map(|s| match s {
                    Shape::Sphere(s) => s.center,
                    other => panic!("{other:?}"),
                })
                .collect()
        };
        for field in fields {
            let expected: f32 = field.parse().unwrap();
            for end in [" ", "\r", "#c"] {
                let text =
                    format!("{VIEW}s {field} 0 0 1\ns 0 {field}\n 0 2\ns 0 0 {field}{end}\n1\n");
                let got = centres(&text);
                assert_eq!(got.len(), 3, "{field:?}");
                assert_eq!(got[0].x.to_bits(), expected.to_bits(), "{field:?}");
                assert_eq!(got[1].y.to_bits(), expected.to_bits(), "{field:?}");
                assert_eq!(got[2].z.to_bits(), expected.to_bits(), "{field:?}{end:?}");
            }
        }
        let e = error(&format!("{VIEW}s 0 1.5x 0 1\n"));
        assert!(
            e.starts_with("test.nff:8:5: expected a number (sphere centre y), found '1.5x'"),
            "{e}"
        );
        let e = error(&format!("{VIEW}s 0 0 -\n"));
        assert!(
            e.contains("test.nff:8:7: expected a number (sphere centre z), found '-'"),
            "{e}"
        );
    }
}
