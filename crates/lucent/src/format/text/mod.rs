//! What the line-oriented text readers (NFF and Tachyon) share: the checks that a file's bytes
//! are text, the tokenizer ([`lexer`]), the reader thread that streams a file in chunks cut
//! before the lines that start a top-level item ([`stream`]), and the cutting of a chunk into
//! pieces parsed side by side ([`pieces`]). A chunk or a piece cut short names what follows it
//! through its [`Tail`].
//!
//! Each reader says which lines a chunk may be cut before (NFF's entity lines, Tachyon's object
//! lines) and how a piece parsed on its own is appended to the scene read before it.

pub(crate) mod lexer;
pub(crate) mod pieces;
pub(crate) mod stream;

use super::LoadError;
use std::path::Path;

/// UTF-8's byte order mark, which may open a file; dropped before parsing.
pub(crate) const BYTE_ORDER_MARK: &[u8] = b"\xef\xbb\xbf";

/// The first word of the text after a chunk or a piece (which always starts a line, at a cut),
/// so that an item cut short by the end of its text reports what really follows it.
#[derive(Clone, Debug)]
pub(crate) struct Tail {
    pub(crate) token: String,
    pub(crate) line: usize,
    pub(crate) column: usize,
    pub(crate) line_text: String,
}

/// The tail of a text followed by `rest`, whose first line is line `line` of the file.
pub(crate) fn tail_of(rest: &[u8], line: usize) -> Tail {
    let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
    let line_text = String::from_utf8_lossy(&rest[..end])
        .trim_end_matches('\r')
        .to_string();
    let token = line_text
        .split_ascii_whitespace()
        .next()
        .unwrap_or("")
        .to_string();
    let column = line_text
        .find(|c: char| !c.is_ascii_whitespace())
        .unwrap_or(0)
        + 1;
    Tail {
        token,
        line,
        column,
        line_text,
    }
}

/// Line ends in `data`, counted 64 bytes at a time in a byte counter (which the compiler
/// vectorises; a filtered count went byte by byte).
pub(crate) fn count_newlines(data: &[u8]) -> usize {
    let mut blocks = data.chunks_exact(64);
    let mut count = 0;
    for block in &mut blocks {
        count += block.iter().fold(0u8, |n, &b| n + (b == b'\n') as u8) as usize;
    }
    count + blocks.remainder().iter().filter(|&&b| b == b'\n').count()
}

/// Does `line` start with one of the words `starts` accepts, followed by a blank or a line end
/// (within the text: the last line of a text still being read is not yet complete)?
#[inline]
pub(crate) fn starts_with_word(line: &[u8], starts: impl Fn(&[u8]) -> bool) -> bool {
    let end = line
        .iter()
        .position(|b| b.is_ascii_whitespace())
        .unwrap_or(line.len());
    end < line.len() && starts(&line[..end])
}

/// An error about the whole file (not text, empty, unreadable), which has no line.
pub(crate) fn file_error(path: &Path, message: String) -> LoadError {
    LoadError::File {
        path: path.to_path_buf(),
        message,
    }
}

/// Checks the bytes of a chunk that starts at byte `offset` of the file are text: no NUL byte,
/// valid UTF-8. `scene` names the format expected in messages ("an NFF scene").
pub(crate) fn text_of<'a>(
    data: &'a [u8],
    path: &Path,
    offset: usize,
    scene: &str,
) -> Result<&'a str, LoadError> {
    check_no_nul(data, path, offset, scene)?;
    utf8_of(data, path, offset, scene)
}

/// A NUL byte marks binary data.
pub(crate) fn check_no_nul(
    data: &[u8],
    path: &Path,
    offset: usize,
    scene: &str,
) -> Result<(), LoadError> {
    // `contains` is the library's word-at-a-time search; the position only for the message.
    if let Some(position) = data
        .contains(&0)
        .then(|| data.iter().position(|&b| b == 0))
        .flatten()
    {
        return Err(file_error(
            path,
            format!(
                "not a text file (binary data at byte {}): expected {scene}",
                offset + position
            ),
        ));
    }
    Ok(())
}

/// The bytes as UTF-8 text.
pub(crate) fn utf8_of<'a>(
    data: &'a [u8],
    path: &Path,
    offset: usize,
    scene: &str,
) -> Result<&'a str, LoadError> {
    std::str::from_utf8(data).map_err(|e| {
        file_error(
            path,
            format!(
                "not a text file (invalid UTF-8 at byte {}): expected {scene}",
                offset + e.valid_up_to()
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newlines_are_counted_in_blocks_and_the_rest() {
        for n in [0usize, 1, 63, 64, 65, 200, 1000] {
            let data: Vec<u8> = (0..n)
                .map(|i| if i % 3 == 0 { b'\n' } else { b'x' })
                .collect();
            let expected = data.iter().filter(|&&b| b == b'\n').count();
            assert_eq!(count_newlines(&data), expected, "{n}");
        }
        assert_eq!(count_newlines(&[b'\n'; 64]), 64);
    }

    #[test]
    fn tails_and_line_starts() {
        let t = tail_of(b"  Sphere Center 1\r\nnext\n", 7);
        assert_eq!(
            (t.token.as_str(), t.line, t.column, t.line_text.as_str()),
            ("Sphere", 7, 3, "  Sphere Center 1")
        );
        let sphere = |w: &[u8]| w.eq_ignore_ascii_case(b"SPHERE");
        assert!(starts_with_word(b"Sphere \n", sphere));
        assert!(starts_with_word(b"sphere\n", sphere));
        assert!(!starts_with_word(b"Sphere", sphere), "an incomplete line");
        assert!(!starts_with_word(b" Sphere\n", sphere));
        assert!(!starts_with_word(b"Spheres\n", sphere));
    }

    #[test]
    fn text_checks_name_the_byte_and_the_format() {
        let path = Path::new("f.dat");
        let e = text_of(b"ab\xffc\0", path, 10, "a Tachyon scene")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "f.dat: not a text file (binary data at byte 14): expected a Tachyon scene"
        );
        let e = text_of(b"ab\xffc", path, 10, "an NFF scene")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "f.dat: not a text file (invalid UTF-8 at byte 12): expected an NFF scene"
        );
        assert_eq!(text_of(b"abc", path, 0, "x").unwrap(), "abc");
    }
}
