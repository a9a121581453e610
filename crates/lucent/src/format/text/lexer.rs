//! The tokenizer of the text readers: a chunk of text cut into whitespace-separated words, each
//! with its line and column, `#` comments skipped to the end of the line, and numbers read in
//! place where the fast path of [`crate::format::number`] applies. It allocates nothing; a chunk
//! cut short sees the first word after it through its [`Tail`].
//!
//! The two dialects differ in one byte: in NFF a `#` ends a word and starts a comment wherever it
//! is (`Lexer<'_, false>`); in Tachyon, which reads words with `scanf`, a `#` starts a comment
//! only where a word would start and is part of a word otherwise (`Lexer<'_, true>`).

use super::Tail;
use crate::format::{LoadError, Location};
use std::path::Path;

const WORD: u8 = 0;
const BLANK: u8 = 1;
const NEWLINE: u8 = 2;
const COMMENT: u8 = 3;

/// Byte classes: blanks (space, tab, carriage return, vertical tab, form feed), the line end,
/// and `#` as a comment (NFF) or a word byte (Tachyon).
const fn classes(hash_in_words: bool) -> [u8; 256] {
    let mut class = [WORD; 256];
    class[b' ' as usize] = BLANK;
    class[b'\t' as usize] = BLANK;
    class[b'\r' as usize] = BLANK;
    class[0x0b] = BLANK;
    class[0x0c] = BLANK;
    class[b'\n' as usize] = NEWLINE;
    if !hash_in_words {
        class[b'#' as usize] = COMMENT;
    }
    class
}

static NFF_CLASS: [u8; 256] = classes(false);
static TACHYON_CLASS: [u8; 256] = classes(true);

#[derive(Clone, Copy, Debug)]
pub(crate) struct Token<'a> {
    pub(crate) text: &'a str,
    pub(crate) line: usize,
    pub(crate) column: usize,
}

impl Token<'_> {
    /// Is this word the keyword `upper` (given in upper case), in any case?
    #[inline(always)]
    pub(crate) fn is(&self, upper: &str) -> bool {
        self.text.eq_ignore_ascii_case(upper)
    }
}

/// A tokenizer over one chunk: whitespace-separated words with their line and column, no
/// allocation. `HASH_IN_WORDS`: a `#` inside a word belongs to it (Tachyon).
pub(crate) struct Lexer<'a, const HASH_IN_WORDS: bool> {
    pub(crate) text: &'a str,
    /// The line number of the chunk's first line.
    pub(crate) first_line: usize,
    pub(crate) tail: Option<&'a Tail>,
    position: usize,
    line: usize,
    line_start: usize,
    peeked: Option<Option<Token<'a>>>,
    /// The line of the last token consumed.
    pub(crate) last_line: usize,
}

impl<'a, const HASH_IN_WORDS: bool> Lexer<'a, HASH_IN_WORDS> {
    pub(crate) fn new(text: &'a str, first_line: usize, tail: Option<&'a Tail>) -> Self {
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

    #[inline(always)]
    fn class(b: u8) -> u8 {
        if HASH_IN_WORDS {
            TACHYON_CLASS[b as usize]
        } else {
            NFF_CLASS[b as usize]
        }
    }

    /// Does a word (not a comment) start with this byte?
    #[inline(always)]
    fn starts_word(b: u8) -> bool {
        Self::class(b) == WORD && !(HASH_IN_WORDS && b == b'#')
    }

    /// The position of the first byte from `i` on that is neither a blank nor a line end,
    /// counting the lines passed.
    #[inline(always)]
    fn skip_blanks(&mut self, mut i: usize) -> usize {
        let bytes = self.text.as_bytes();
        while let Some(&b) = bytes.get(i) {
            match Self::class(b) {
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
                if Self::class(b) != WORD {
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
    /// [`crate::format::number::fast_prefix`]); None, consuming nothing, where that does not
    /// apply (a peeked token, a comment, the end, a token that is not such a number), and the
    /// caller then takes the token as usual. Skipped blanks and line ends stay skipped: scanning
    /// from there finds the same token at the same line and column.
    #[inline(always)]
    pub(crate) fn fast_number(&mut self) -> Option<f32> {
        if self.peeked.is_some() {
            return None;
        }
        let bytes = self.text.as_bytes();
        let i = self.skip_blanks(self.position);
        self.position = i;
        let (value, end) = crate::format::number::fast_prefix(bytes, i)?;
        if bytes.get(end).is_some_and(|&b| Self::class(b) == WORD) {
            return None;
        }
        self.position = end;
        self.last_line = self.line;
        Some(value)
    }

    /// The next token as a whole number in place: an optional minus and up to 18 digits ending
    /// the word; None, consuming nothing but blanks, where that does not apply (as
    /// [`Lexer::fast_number`]).
    #[inline(always)]
    pub(crate) fn fast_integer(&mut self) -> Option<i64> {
        if self.peeked.is_some() {
            return None;
        }
        let bytes = self.text.as_bytes();
        let mut i = self.skip_blanks(self.position);
        self.position = i;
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
        if i == start || bytes.get(i).is_some_and(|&b| Self::class(b) == WORD) {
            return None;
        }
        self.position = i;
        self.last_line = self.line;
        Some(if negative { -value } else { value })
    }

    pub(crate) fn peek(&mut self) -> Option<Token<'a>> {
        if self.peeked.is_none() {
            let t = self.scan();
            self.peeked = Some(t);
        }
        self.peeked.unwrap()
    }

    pub(crate) fn next(&mut self) -> Option<Token<'a>> {
        let t = match self.peeked.take() {
            Some(t) => t,
            None => self.scan(),
        };
        if let Some(t) = t {
            self.last_line = t.line;
        }
        t
    }

    /// Puts back the token just taken by [`Lexer::next`], so that the next call returns it again
    /// (a reader that stops before an item and leaves it to another parse).
    pub(crate) fn put_back(&mut self, token: Token<'a>) {
        debug_assert!(self.peeked.is_none());
        self.peeked = Some(Some(token));
    }

    /// Is the next token on the line of the last one consumed?
    pub(crate) fn more_on_line(&mut self) -> bool {
        if self.peeked.is_none() && self.line == self.last_line {
            // Look without taking a token: a peeked number would miss the in-place fast path.
            // After blanks, a word starts the next token on this line; a line end or a comment
            // puts it on a later one.
            let bytes = self.text.as_bytes();
            let mut i = self.position;
            while bytes.get(i).is_some_and(|&b| Self::class(b) == BLANK) {
                i += 1;
            }
            return bytes.get(i).is_some_and(|&b| Self::starts_word(b));
        }
        let line = self.last_line;
        self.peek().is_some_and(|t| t.line == line)
    }

    /// The line and column where the next token starts (the end of the text where none is
    /// left), without taking it and without giving up the in-place number paths where no
    /// comment comes first.
    pub(crate) fn next_start(&mut self) -> (usize, usize) {
        if self.peeked.is_none() {
            let i = self.skip_blanks(self.position);
            self.position = i;
            if self.text.as_bytes().get(i).is_some_and(|&b| b != b'#') {
                return (self.line, i - self.line_start + 1);
            }
        }
        match self.peek() {
            Some(t) => (t.line, t.column),
            None => self.here(),
        }
    }

    /// Where the lexer is: the line and column of the byte after the last token taken (with no
    /// token peeked).
    pub(crate) fn here(&self) -> (usize, usize) {
        (self.line, self.position - self.line_start + 1)
    }

    /// The text of line `line` (of the file) for messages.
    pub(crate) fn line_text(&self, line: usize) -> &'a str {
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

    /// An error at `line` and `column` of the file `path`, showing that line.
    pub(crate) fn error_at(
        &self,
        path: &Path,
        line: usize,
        column: usize,
        message: String,
    ) -> LoadError {
        LoadError::At {
            location: Location {
                path: path.to_path_buf(),
                line,
                column,
                text: self.line_text(line).to_string(),
            },
            message,
        }
    }

    /// The line and column of the end of the text once the characters `trimmed` are taken off
    /// its end (the last line's end, not an empty line after a final newline).
    pub(crate) fn end(&self, trimmed: &[char]) -> (usize, usize) {
        let text = self.text.trim_end_matches(trimmed);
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
        let mut l = Lexer::<true>::new(text, 1, None);
        let t = l.next().unwrap();
        assert!(t.is("SPHERE") && !t.is("SPHERES"));
        assert_eq!((t.line, t.column), (2, 1));
        let t = l.next().unwrap();
        assert_eq!((t.text, t.line, t.column), ("Center", 3, 3));
        assert_eq!(l.fast_number(), Some(1.5));
        assert_eq!(l.fast_number(), Some(-2.0));
        // An exponent the fast path leaves to the full parse: nothing but blanks consumed.
        let before = l.next_start();
        if let Some(v) = l.fast_number() {
            assert_eq!(v, 300.0);
        } else {
            assert_eq!(l.next_start(), before);
            assert_eq!(before, (3, 17));
            assert_eq!(l.next().unwrap().text, "3e2");
        }
        assert_eq!(l.next().unwrap().text, "Rad");
        assert_eq!(l.fast_number(), Some(0.25));
        // A comment before the next word: its start is found past the comment.
        assert_eq!(l.next_start(), (5, 1));
        let t = l.next().unwrap();
        assert_eq!((t.text, t.line), ("TriMesh", 5));
        assert_eq!(l.fast_integer(), Some(12));
        assert_eq!(l.fast_integer(), Some(-3));
        assert_eq!(l.fast_integer(), None, "a word is not a number");
        assert_eq!(l.next().unwrap().text, "x7");
        assert!(l.next().is_none());
        assert_eq!(l.end(&['\n', '\r', ' ', '\t']), (5, 17));
        assert_eq!(l.line_text(3), "  Center 1.5 -2 3e2");
    }

    #[test]
    fn a_hash_ends_an_nff_word_and_belongs_to_a_tachyon_one() {
        let text = "a#b 1.5#c\n#x\n d";
        let mut nff = Lexer::<false>::new(text, 1, None);
        assert_eq!(nff.next().unwrap().text, "a");
        assert_eq!(nff.next().unwrap().text, "d");
        let mut tachyon = Lexer::<true>::new(text, 1, None);
        assert_eq!(tachyon.next().unwrap().text, "a#b");
        assert_eq!(tachyon.fast_number(), None, "1.5#c is one word");
        assert_eq!(tachyon.next().unwrap().text, "1.5#c");
        assert!(!tachyon.more_on_line());
        let t = tachyon.next().unwrap();
        assert_eq!((t.text, t.line, t.column), ("d", 3, 2));
        let mut nff = Lexer::<false>::new("1.5#c\n2", 1, None);
        assert_eq!(nff.fast_number(), Some(1.5));
        assert!(!nff.more_on_line());
    }

    #[test]
    fn a_token_put_back_is_taken_again() {
        let mut l = Lexer::<true>::new("Sphere TexDef x", 4, None);
        assert_eq!(l.next().unwrap().text, "Sphere");
        let t = l.next().unwrap();
        l.put_back(t);
        assert_eq!(l.fast_number(), None);
        assert_eq!(l.next_start(), (4, 8));
        let again = l.next().unwrap();
        assert_eq!((again.text, again.line, again.column), ("TexDef", 4, 8));
        assert_eq!(l.next().unwrap().text, "x");
    }
}
