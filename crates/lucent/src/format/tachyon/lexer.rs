//! The Tachyon tokenizer: a chunk of text cut into whitespace-separated words with their line and
//! column, keywords compared without regard to case (as Tachyon does), `#` comments skipped to the
//! end of the line, and numbers parsed in place by the fast path of [`crate::format::number`]. It
//! allocates nothing; a chunk cut short names what follows it through its [`Tail`].

/// Is this byte a separator (Tachyon's: space, tab, line ends, vertical tab, form feed)?
#[inline(always)]
fn is_space(b: u8) -> bool {
    b == b' ' || (b'\t'..=b'\r').contains(&b)
}

#[derive(Clone, Copy, Debug)]
pub(super) struct Token<'a> {
    pub(super) text: &'a str,
    pub(super) line: usize,
    pub(super) column: usize,
}

impl Token<'_> {
    /// Is this word the keyword `upper` (given in upper case), in any case?
    #[inline(always)]
    pub(super) fn is(&self, upper: &str) -> bool {
        self.text.eq_ignore_ascii_case(upper)
    }
}

/// The first word of the chunk after this one and its line, so that an object cut short by the
/// chunk's end reports what really follows it.
#[derive(Clone, Debug)]
pub(super) struct Tail {
    pub(super) token: String,
    pub(super) line: usize,
    pub(super) column: usize,
    pub(super) line_text: String,
}

/// A tokenizer over one chunk of text.
pub(super) struct Lexer<'a> {
    text: &'a str,
    /// The line number of the chunk's first line.
    first_line: usize,
    pub(super) tail: Option<&'a Tail>,
    position: usize,
    line: usize,
    line_start: usize,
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
        }
    }

    /// Moves past blanks, line ends and comments to the start of the next word (or the end).
    #[inline(always)]
    fn skip(&mut self) {
        let bytes = self.text.as_bytes();
        let mut i = self.position;
        while let Some(&b) = bytes.get(i) {
            if b == b'\n' {
                i += 1;
                self.line += 1;
                self.line_start = i;
            } else if is_space(b) {
                i += 1;
            } else if b == b'#' {
                while bytes.get(i).is_some_and(|&b| b != b'\n') {
                    i += 1;
                }
            } else {
                break;
            }
        }
        self.position = i;
    }

    /// The next word, None at the end of the chunk.
    #[inline]
    pub(super) fn next(&mut self) -> Option<Token<'a>> {
        self.skip();
        let bytes = self.text.as_bytes();
        let start = self.position;
        if start >= bytes.len() {
            return None;
        }
        let mut i = start;
        while bytes.get(i).is_some_and(|&b| !is_space(b)) {
            i += 1;
        }
        self.position = i;
        // Word boundaries are ASCII bytes, so the slice is valid UTF-8.
        Some(Token {
            text: &self.text[start..i],
            line: self.line,
            column: start - self.line_start + 1,
        })
    }

    /// The next word without taking it.
    pub(super) fn peek(&mut self) -> Option<Token<'a>> {
        let saved = (self.position, self.line, self.line_start);
        let token = self.next();
        (self.position, self.line, self.line_start) = saved;
        token
    }

    /// The next word as a number by the in-place fast path; None, consuming nothing but blanks,
    /// where that does not apply (the caller then takes the word and parses it in full).
    #[inline(always)]
    pub(super) fn fast_number(&mut self) -> Option<f32> {
        self.skip();
        let bytes = self.text.as_bytes();
        let (value, end) = crate::format::number::fast_prefix(bytes, self.position)?;
        if bytes.get(end).is_some_and(|&b| !is_space(b)) {
            return None;
        }
        self.position = end;
        Some(value)
    }

    /// A whole number in place: optional sign and up to 18 digits ending the word.
    #[inline(always)]
    pub(super) fn fast_integer(&mut self) -> Option<i64> {
        self.skip();
        let bytes = self.text.as_bytes();
        let mut i = self.position;
        let negative = bytes.get(i) == Some(&b'-');
        if negative {
            i += 1;
        }
        let start = i;
        let mut value: i64 = 0;
        while let Some(&b) = bytes.get(i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 || i - start >= 18 {
                break;
            }
            value = value * 10 + d as i64;
            i += 1;
        }
        if i == start || bytes.get(i).is_some_and(|&b| !is_space(b)) {
            return None;
        }
        self.position = i;
        Some(if negative { -value } else { value })
    }

    /// Where the lexer is: the line and column of the next byte.
    pub(super) fn here(&self) -> (usize, usize) {
        (self.line, self.position - self.line_start + 1)
    }

    /// The text of line `line` (of the file) for messages.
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

    /// The line and column of the end of the text (the last line's end, not an empty line after
    /// a final newline).
    pub(super) fn end(&self) -> (usize, usize) {
        let text = self.text.trim_end_matches(['\n', '\r', ' ', '\t']);
        let line = self.first_line + text.bytes().filter(|&b| b == b'\n').count();
        let column = text.rsplit('\n').next().map_or(1, |l| l.len() + 1);
        (line, column)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_lines_columns_comments_and_numbers() {
        let text =
            "# VMD header\nSphere \n  Center 1.5 -2 3e2\n\tRad 0.25 # trailing\nTriMesh 12 -3 x7\n";
        let mut l = Lexer::new(text, 1, None);
        let t = l.next().unwrap();
        assert!(t.is("SPHERE") && !t.is("SPHERES"));
        assert_eq!((t.line, t.column), (2, 1));
        let t = l.next().unwrap();
        assert_eq!((t.text, t.line, t.column), ("Center", 3, 3));
        assert_eq!(l.fast_number(), Some(1.5));
        assert_eq!(l.fast_number(), Some(-2.0));
        // An exponent the fast path leaves to the full parse: nothing but blanks consumed.
        let before = l.here();
        if let Some(v) = l.fast_number() {
            assert_eq!(v, 300.0);
        } else {
            assert_eq!(l.here(), before);
            assert_eq!(l.next().unwrap().text, "3e2");
        }
        assert_eq!(l.next().unwrap().text, "Rad");
        assert_eq!(l.fast_number(), Some(0.25));
        let t = l.next().unwrap();
        assert_eq!((t.text, t.line), ("TriMesh", 5));
        assert_eq!(l.peek().unwrap().text, "12");
        assert_eq!(l.fast_integer(), Some(12));
        assert_eq!(l.fast_integer(), Some(-3));
        assert_eq!(l.fast_integer(), None, "a word is not a number");
        assert_eq!(l.next().unwrap().text, "x7");
        assert!(l.next().is_none());
        assert_eq!(l.end(), (5, 17));
        assert_eq!(l.line_text(3), "  Center 1.5 -2 3e2");
    }
}
