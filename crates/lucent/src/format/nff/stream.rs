//! Reading NFF from a stream (a file, or a gzip decoder over one) in chunks: a second thread
//! reads while this one parses, each chunk cut just before an entity line, so the whole text is
//! never held at once. Each chunk is parsed in pieces side by side ([`super::chunks`]).

use super::chunks::{count_newlines, parse_chunk_in_pieces, starts_entity, tail_of, PIECE_BYTES};
use super::entities::State;
use super::input::{file_error, BYTE_ORDER_MARK};
use super::lexer::Tail;
use super::LoadError;
use std::io::Read;
use std::path::Path;

/// One piece of the input that ends just before an entity line (or at the end of the input).
struct Chunk {
    data: Vec<u8>,
    offset: usize,
    first_line: usize,
    tail: Option<Tail>,
}

/// Everything in `reader`, read in chunks of about `chunk_bytes` on a second thread and parsed
/// in order on this one; `record` keeps the entities as written (and parses on one thread).
pub(super) fn read_state(
    reader: impl std::io::Read + Send,
    path: &Path,
    chunk_bytes: usize,
    record: bool,
) -> Result<State, LoadError> {
    let (sender, receiver) = std::sync::mpsc::sync_channel::<Result<Chunk, std::io::Error>>(2);
    std::thread::scope(|scope| {
        scope.spawn(move || read_chunks(reader, sender, chunk_bytes));
        let mut state = State::new();
        if record {
            state.record = Some(Vec::new());
        }
        // Returning early drops the receiver, which stops the reader thread.
        for chunk in receiver {
            let chunk = chunk.map_err(|e| file_error(path, format!("read error: {e}")))?;
            let data = if chunk.offset == 0 {
                chunk
                    .data
                    .strip_prefix(BYTE_ORDER_MARK)
                    .unwrap_or(&chunk.data)
            } else {
                &chunk.data
            };
            // Conversion keeps the entities in order in one record.
            let threads = if record {
                1
            } else {
                crate::threads::available_threads()
            };
            parse_chunk_in_pieces(
                data,
                chunk.offset,
                chunk.first_line,
                chunk.tail.as_ref(),
                path,
                threads.min(data.len() / PIECE_BYTES).max(1),
                &mut state,
            )?;
        }
        Ok(state)
    })
}

/// The reader thread: sends `reader`'s bytes in chunks, each ending just before an entity line
/// (or at the end), until the input ends, a read fails or the parser stops listening.
fn read_chunks(
    mut reader: impl std::io::Read,
    sender: std::sync::mpsc::SyncSender<Result<Chunk, std::io::Error>>,
    chunk_bytes: usize,
) {
    let mut buffer: Vec<u8> = Vec::with_capacity(chunk_bytes * 2);
    let (mut offset, mut first_line) = (0usize, 1usize);
    let mut finished = false;
    while !finished {
        // Read one more chunk's worth (read_to_end fills spare capacity without zeroing it).
        match (&mut reader)
            .take(chunk_bytes as u64)
            .read_to_end(&mut buffer)
        {
            Ok(0) => finished = true,
            Ok(_) => {}
            Err(e) => {
                let _ = sender.send(Err(e));
                return;
            }
        }
        // Cut before the last entity line, searching back from the end; keep the rest.
        let cut = if finished {
            Some(buffer.len())
        } else {
            // Only complete lines count: the line a chunk's tail starts must be whole.
            let mut end = buffer.iter().rposition(|&b| b == b'\n').unwrap_or(0);
            let mut cut = None;
            while let Some(newline) = buffer[..end].iter().rposition(|&b| b == b'\n') {
                if starts_entity(&buffer[newline + 1..]) {
                    cut = Some(newline + 1);
                    break;
                }
                end = newline;
            }
            cut
        };
        let Some(cut) = cut else {
            continue; // no entity line yet: read more before cutting
        };
        let rest = buffer.split_off(cut);
        let lines = count_newlines(&buffer);
        let tail = (!rest.is_empty()).then(|| tail_of(&rest, first_line + lines));
        // Not shrunk: that copied every chunk, for at most two chunks' spare capacity in flight.
        let data = std::mem::replace(&mut buffer, rest);
        if !finished {
            buffer.reserve(chunk_bytes);
        }
        let size = data.len();
        if data.is_empty() && finished && offset > 0 {
            break;
        }
        if sender
            .send(Ok(Chunk {
                data,
                offset,
                first_line,
                tail,
            }))
            .is_err()
        {
            return; // the parser stopped at an error
        }
        offset += size;
        first_line += lines;
    }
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
