//! Reading a Tachyon file from a stream (a file, or a gzip decoder over one) in chunks, through
//! the text readers' reader thread ([`crate::format::text::stream`]): a second thread reads (and
//! decompresses) while this one parses, each chunk cut just before a line that starts an object,
//! so the whole text is never held at once. Each chunk is parsed in pieces side by side
//! ([`super::pieces`]).

use super::build::State;
use super::parser::{Context, CUT_KEYWORDS};
use super::pieces::parse_chunk_in_pieces;
use super::LoadError;
use crate::format::text::pieces::pieces_for;
use crate::format::text::starts_with_word;
use crate::format::text::stream::for_each_chunk;
use std::io::Read;

/// Does the line starting here begin with an object keyword at which a chunk may be cut?
pub(super) fn starts_object(line: &[u8]) -> bool {
    starts_with_word(line, |word| {
        CUT_KEYWORDS
            .iter()
            .any(|k| word.eq_ignore_ascii_case(k.as_bytes()))
    })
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
        assert!(starts_object(b"Sphere \n"));
        assert!(starts_object(b"fcylinder\n"));
        assert!(starts_object(b"TexDef red\n"));
        assert!(!starts_object(b"Texture\n"));
        assert!(!starts_object(b"  Center 1 2 3\n"));
        assert!(!starts_object(b"Sphere"), "an incomplete line");
    }
}
