//! Reading a Tachyon file from a stream (a file, or a gzip decoder over one) in chunks: a second
//! thread reads (and decompresses) while this one parses, each chunk cut just before a line that
//! starts an object, so the whole text is never held at once.

use super::build::State;
use super::fields::Parser;
use super::lexer::Tail;
use super::parser::{parse_chunk, Context, CUT_KEYWORDS};
use super::LoadError;
use std::io::Read;
use std::path::Path;

/// One piece of the input that ends just before an object line (or at the end of the input).
struct Chunk {
    data: Vec<u8>,
    offset: usize,
    first_line: usize,
    tail: Option<Tail>,
}

/// Does the line starting here begin with an object keyword at which a chunk may be cut?
pub(super) fn starts_object(line: &[u8]) -> bool {
    let end = line
        .iter()
        .position(|b| b.is_ascii_whitespace())
        .unwrap_or(line.len());
    end < line.len()
        && CUT_KEYWORDS
            .iter()
            .any(|k| line[..end].eq_ignore_ascii_case(k.as_bytes()))
}

/// Line ends in `data`, counted in 64-byte blocks (which the compiler vectorises).
pub(super) fn count_newlines(data: &[u8]) -> usize {
    let mut blocks = data.chunks_exact(64);
    let mut count = 0;
    for block in &mut blocks {
        count += block.iter().fold(0u8, |n, &b| n + (b == b'\n') as u8) as usize;
    }
    count + blocks.remainder().iter().filter(|&&b| b == b'\n').count()
}

fn tail_of(rest: &[u8], line: usize) -> Tail {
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

/// A chunk's bytes as text: no NUL byte, valid UTF-8.
pub(super) fn text_of<'a>(
    data: &'a [u8],
    path: &Path,
    offset: usize,
) -> Result<&'a str, LoadError> {
    let not_text = |at: usize, what: &str| LoadError::File {
        path: path.to_path_buf(),
        message: format!(
            "not a text file ({what} at byte {}): expected a Tachyon scene",
            offset + at
        ),
    };
    if data.contains(&0) {
        let at = data.iter().position(|&b| b == 0).unwrap_or(0);
        return Err(not_text(at, "binary data"));
    }
    std::str::from_utf8(data).map_err(|e| not_text(e.valid_up_to(), "invalid UTF-8"))
}

/// Everything in `reader`, read in chunks of about `chunk_bytes` on a second thread and parsed in
/// order on this one into `state`.
pub(super) fn read_into(
    reader: impl Read + Send,
    state: &mut State,
    context: &Context,
    chunk_bytes: usize,
) -> Result<(), LoadError> {
    let path = context.path;
    let (sender, receiver) = std::sync::mpsc::sync_channel::<Result<Chunk, std::io::Error>>(2);
    std::thread::scope(|scope| {
        scope.spawn(move || read_chunks(reader, sender, chunk_bytes));
        // Returning early drops the receiver, which stops the reader thread.
        for chunk in receiver {
            let chunk = chunk.map_err(|e| LoadError::File {
                path: path.to_path_buf(),
                message: format!("read error: {e}"),
            })?;
            let data = if chunk.offset == 0 {
                chunk
                    .data
                    .strip_prefix(b"\xef\xbb\xbf")
                    .unwrap_or(&chunk.data)
            } else {
                &chunk.data
            };
            let text = text_of(data, path, chunk.offset)?;
            let mut parser = Parser::new(text, chunk.first_line, chunk.tail.as_ref(), path);
            parse_chunk(&mut parser, state, context)?;
        }
        Ok(())
    })
}

/// The reader thread: sends `reader`'s bytes in chunks, each ending just before an object line
/// (or at the end), until the input ends, a read fails or the parser stops listening.
fn read_chunks(
    mut reader: impl Read,
    sender: std::sync::mpsc::SyncSender<Result<Chunk, std::io::Error>>,
    chunk_bytes: usize,
) {
    let mut buffer: Vec<u8> = Vec::with_capacity(chunk_bytes * 2);
    let (mut offset, mut first_line) = (0usize, 1usize);
    let mut finished = false;
    let mut searched_to = 0usize;
    while !finished {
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
        let cut = if finished {
            Some(buffer.len())
        } else {
            // Cut before the last object line among the complete lines, searching back only
            // over what was not searched before (a long vertex array has no such line).
            let mut end = buffer.iter().rposition(|&b| b == b'\n').unwrap_or(0);
            let mut cut = None;
            while let Some(newline) = buffer[..end].iter().rposition(|&b| b == b'\n') {
                if newline + 1 < searched_to {
                    break;
                }
                if starts_object(&buffer[newline + 1..]) {
                    cut = Some(newline + 1);
                    break;
                }
                end = newline;
            }
            searched_to = buffer.len();
            cut
        };
        let Some(cut) = cut else {
            continue;
        };
        searched_to = 0;
        let rest = buffer.split_off(cut);
        let lines = count_newlines(&buffer);
        let tail = (!rest.is_empty()).then(|| tail_of(&rest, first_line + lines));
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
            return;
        }
        offset += size;
        first_line += lines;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn object_lines_and_newlines() {
        assert!(starts_object(b"Sphere \n"));
        assert!(starts_object(b"fcylinder\n"));
        assert!(!starts_object(b"Texture\n"));
        assert!(!starts_object(b"  Center 1 2 3\n"));
        assert!(!starts_object(b"Sphere"), "an incomplete line");
        for n in [0usize, 1, 63, 64, 65, 200] {
            let data: Vec<u8> = (0..n)
                .map(|i| if i % 3 == 0 { b'\n' } else { b'x' })
                .collect();
            assert_eq!(
                count_newlines(&data),
                data.iter().filter(|&&b| b == b'\n').count()
            );
        }
    }
}
