//! Reading NFF from a stream (a file, or a gzip decoder over one) in chunks, through the text
//! readers' reader thread ([`crate::format::text::stream`]): a second thread reads while this one
//! parses, each chunk cut just before an entity line, so the whole text is never held at once.
//! Each chunk is parsed in pieces side by side ([`super::chunks`]).

use super::chunks::{parse_chunk_in_pieces, starts_entity};
use super::entities::State;
use super::LoadError;
use crate::format::text::pieces::pieces_for;
use crate::format::text::stream::for_each_chunk;
use std::path::Path;

/// Everything in `reader`, read in chunks of about `chunk_bytes` on a second thread and parsed
/// in order on this one; `record` keeps the entities as written (and parses on one thread).
pub(super) fn read_state(
    reader: impl std::io::Read + Send,
    path: &Path,
    chunk_bytes: usize,
    record: bool,
) -> Result<State, LoadError> {
    let mut state = State::new();
    if record {
        state.record = Some(Vec::new());
    }
    for_each_chunk(reader, path, chunk_bytes, starts_entity, |chunk| {
        // Conversion keeps the entities in order in one record.
        let pieces = if record {
            1
        } else {
            pieces_for(chunk.data.len())
        };
        parse_chunk_in_pieces(
            chunk.data,
            chunk.offset,
            chunk.first_line,
            chunk.tail,
            path,
            pieces,
            &mut state,
        )
    })?;
    Ok(state)
}

#[cfg(test)]
mod tests {
    use crate::format::nff::parse_stream_in_chunks;
    use crate::format::nff::tests::{parse_str, summary, VIEW};
    use std::path::Path;

    #[test]
    fn chunked_stream_equals_whole_text_for_every_chunk_size() {
        let text = format!(
            "b 0 0 0\n{VIEW}l 1 2 3\nf 1 0 0 1 0 1 0 1\ns 0 0 0 1 extra\nc 0 0 0 1\n0 1 0 1\np 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n\
             f 0 1 0 1 0 1 0 1\npp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\ns 5 5 5 1\n"
        );
        let whole = parse_str(&text).unwrap();
        for chunk_bytes in [1usize, 2, 7, 16, 33, 100, 10_000] {
            let streamed =
                parse_stream_in_chunks(text.as_bytes(), Path::new("test.nff"), chunk_bytes)
                    .unwrap();
            assert_eq!(
                summary(&streamed),
                summary(&whole),
                "chunks of {chunk_bytes}"
            );
        }
    }

    #[test]
    fn errors_across_a_chunk_boundary_name_what_follows() {
        // The polygon lacks a vertex; the chunk ends before the sphere line.
        let text = format!("{VIEW}p 4\n0 0 0\n1 0 0\n1 1 0\ns 0 0 0 1\n");
        let whole = match parse_str(&text) {
            Err(e) => e.to_string(),
            Ok(_) => panic!(),
        };
        for chunk_bytes in [1usize, 5, 64] {
            let e =
                match parse_stream_in_chunks(text.as_bytes(), Path::new("test.nff"), chunk_bytes) {
                    Err(e) => e.to_string(),
                    Ok(_) => panic!(),
                };
            assert_eq!(e, whole, "chunks of {chunk_bytes}");
        }
        assert!(
            whole.contains("test.nff:12:1: expected a number (vertex 4 of 4 x), found 's'"),
            "{whole}"
        );
    }
}
