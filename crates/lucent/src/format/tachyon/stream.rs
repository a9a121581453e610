//! Reading a Tachyon file from a stream (a file, or a gzip decoder over one) in chunks, through
//! the text readers' reader thread ([`crate::format::text::stream`]): a second thread reads (and
//! decompresses) while this one parses, each chunk cut just before a line that starts an object,
//! so the whole text is never held at once. Each chunk is parsed in pieces side by side
//! ([`super::pieces`]).

use super::build::State;
use super::parser::{Context, CUT_STATEMENTS};
use super::pieces::parse_chunk_in_pieces;
use super::LoadError;
use crate::format::text::pieces::pieces_for;
use crate::format::text::stream::for_each_chunk;
use std::io::Read;

/// Does the line starting here begin a statement at which a chunk may be cut: an object
/// keyword followed by the words its statement starts with ([`CUT_STATEMENTS`]), across lines
/// and comments, all within `line` (the text read so far; a word that reaches its end may be
/// incomplete, so it is no cut)?
pub(super) fn starts_object(line: &[u8]) -> bool {
    let mut words = Words { text: line, at: 0 };
    let Some(first) = words.next() else {
        return false;
    };
    if line
        .first()
        .is_none_or(|b| b.is_ascii_whitespace() || *b == b'#')
    {
        return false; // the keyword must start the line
    }
    let Some((_, follow)) = CUT_STATEMENTS
        .iter()
        .find(|(k, _)| first.eq_ignore_ascii_case(k.as_bytes()))
    else {
        return false;
    };
    follow.iter().all(|expected| {
        words
            .next()
            .is_some_and(|w| expected.is_empty() || w.eq_ignore_ascii_case(expected.as_bytes()))
    })
}

/// The complete words of a text as Tachyon's lexer reads them: blanks between, `#` where a word
/// would start comments out the rest of the line; a word that runs to the text's end is not
/// complete.
struct Words<'a> {
    text: &'a [u8],
    at: usize,
}

impl<'a> Iterator for Words<'a> {
    type Item = &'a [u8];

    fn next(&mut self) -> Option<&'a [u8]> {
        let text = self.text;
        loop {
            while self.at < text.len() && text[self.at].is_ascii_whitespace() {
                self.at += 1;
            }
            if text.get(self.at) != Some(&b'#') {
                break;
            }
            let rest = text[self.at..].iter().position(|&b| b == b'\n')?;
            self.at += rest;
        }
        let start = self.at;
        let length = text[start..].iter().position(|b| b.is_ascii_whitespace())?;
        self.at = start + length;
        (length > 0).then(|| &text[start..start + length])
    }
}

/// Everything in `reader`, read in chunks of about `chunk_bytes` on a second thread and parsed in
/// order on this one into `state`, each chunk in `pieces` pieces side by side (None: one per
/// core, each at least [`crate::format::text::pieces::PIECE_BYTES`]).
pub(super) fn read_into(
    reader: impl Read + Send,
    state: &mut State,
    context: &Context,
    chunk_bytes: usize,
    pieces: Option<usize>,
) -> Result<(), LoadError> {
    for_each_chunk(reader, context.path, chunk_bytes, starts_object, |chunk| {
        let pieces = pieces.unwrap_or_else(|| pieces_for(chunk.data.len()));
        parse_chunk_in_pieces(
            chunk.data,
            chunk.offset,
            chunk.first_line,
            chunk.tail,
            pieces,
            state,
            context,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn object_lines() {
        assert!(starts_object(
            b"Sphere \n Center 1 2 3 # the centre\n Rad 1\n"
        ));
        assert!(starts_object(b"fcylinder\nBASE 0 0 0 APEX 1 1 1 RAD 1\n"));
        assert!(starts_object(b"TRI V0 0 0 0 V1 1 0 0 V2 0 1 0 red\n"));
        assert!(
            !starts_object(b"TexDef red\n"),
            "any name may follow TEXDEF"
        );
        assert!(!starts_object(b"Texture\n"));
        assert!(!starts_object(b"  Center 1 2 3\n"));
        assert!(!starts_object(b"Sphere"), "an incomplete line");
        assert!(
            !starts_object(b"Sphere\n Center 1 2 3\n Ra"),
            "an incomplete word"
        );
        // Names that are object keywords: a texture named TRI (a statement follows it), an
        // image named Sphere (its CENTER, ROTATE and SCALE follow).
        assert!(!starts_object(b"TRI\nSphere Center 0 0 0 Rad 1 TRI\n"));
        assert!(!starts_object(
            b"Sphere\n Center 0 0 0 Rotate 0 0 0 Scale 1 1 1\n"
        ));
    }
}
