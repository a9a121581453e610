//! Reading a text file from a stream (a file, or a gzip decoder over one) in chunks: a second
//! thread reads (and decompresses) while the caller's parses, each chunk cut just before a line
//! that starts a top-level item, so the whole text is never held at once.

use super::{count_newlines, file_error, tail_of, Tail, BYTE_ORDER_MARK};
use crate::format::LoadError;
use std::io::Read;
use std::path::Path;

/// One piece of the input that ends just before a line that starts an item (or at the end of
/// the input), as the reader thread sends it.
struct Sent {
    data: Vec<u8>,
    offset: usize,
    first_line: usize,
    tail: Option<Tail>,
}

/// A chunk to parse: its bytes (a file's byte order mark dropped), where they start in the file
/// (byte and line), and the first word after them.
pub(crate) struct Chunk<'a> {
    pub(crate) data: &'a [u8],
    pub(crate) offset: usize,
    pub(crate) first_line: usize,
    pub(crate) tail: Option<&'a Tail>,
}

/// Reads everything in `reader` in chunks of about `chunk_bytes` on a second thread, each cut
/// before the last complete line in it that `starts_item` accepts, and hands them in order to
/// `parse` on this thread. Stops at the first error (a read error names `path`).
pub(crate) fn for_each_chunk(
    reader: impl Read + Send,
    path: &Path,
    chunk_bytes: usize,
    starts_item: fn(&[u8]) -> bool,
    mut parse: impl FnMut(Chunk) -> Result<(), LoadError>,
) -> Result<(), LoadError> {
    let (sender, receiver) = std::sync::mpsc::sync_channel::<Result<Sent, std::io::Error>>(2);
    std::thread::scope(|scope| {
        let reader = scope.spawn(move || read_chunks(reader, sender, chunk_bytes, starts_item));
        let parsed = parse_all(receiver, path, &mut parse);
        // The scope waits for the reader's closure only; joining waits for its OS thread to end
        // (its thread-local destructors run), so no thread of the read outlives it (the tachyon
        // fuzz target's LeakSanitizer report, docs/robustness.md).
        if let Err(panic) = reader.join() {
            std::panic::resume_unwind(panic);
        }
        parsed
    })
}

/// Parses the chunks `receiver` brings in order, until the first error. Returning drops the
/// receiver, which stops the reader thread.
fn parse_all(
    receiver: std::sync::mpsc::Receiver<Result<Sent, std::io::Error>>,
    path: &Path,
    parse: &mut impl FnMut(Chunk) -> Result<(), LoadError>,
) -> Result<(), LoadError> {
    for sent in receiver {
        let sent = sent.map_err(|e| file_error(path, format!("read error: {e}")))?;
        let data = if sent.offset == 0 {
            sent.data
                .strip_prefix(BYTE_ORDER_MARK)
                .unwrap_or(&sent.data)
        } else {
            &sent.data
        };
        parse(Chunk {
            data,
            offset: sent.offset,
            first_line: sent.first_line,
            tail: sent.tail.as_ref(),
        })?;
    }
    Ok(())
}

/// The reader thread: sends `reader`'s bytes in chunks, each ending just before a line that
/// starts an item (or at the end), until the input ends, a read fails or the parser stops
/// listening.
fn read_chunks(
    mut reader: impl Read,
    sender: std::sync::mpsc::SyncSender<Result<Sent, std::io::Error>>,
    chunk_bytes: usize,
    starts_item: fn(&[u8]) -> bool,
) {
    let mut buffer: Vec<u8> = Vec::with_capacity(chunk_bytes * 2);
    let (mut offset, mut first_line) = (0usize, 1usize);
    let mut finished = false;
    // Lines starting before this were searched for a cut and had none.
    let mut searched_to = 0usize;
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
        let cut = if finished {
            Some(buffer.len())
        } else {
            // Cut before the last item line among the complete lines (the line a chunk's tail
            // starts must be whole), searching back only over lines not searched before (a long
            // vertex array has no such line).
            let last = buffer.iter().rposition(|&b| b == b'\n');
            let mut end = last.unwrap_or(0);
            let mut cut = None;
            while let Some(newline) = buffer[..end].iter().rposition(|&b| b == b'\n') {
                if newline + 1 < searched_to {
                    break;
                }
                if starts_item(&buffer[newline + 1..]) {
                    cut = Some(newline + 1);
                    break;
                }
                end = newline;
            }
            // The line after the last line end is not complete yet: searched next time.
            searched_to = last.map_or(0, |l| l + 1);
            cut
        };
        let Some(cut) = cut else {
            continue; // no item line yet: read more before cutting
        };
        searched_to = 0;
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
        let sent = Sent {
            data,
            offset,
            first_line,
            tail,
        };
        if sender.send(Ok(sent)).is_err() {
            return; // the parser stopped at an error
        }
        offset += size;
        first_line += lines;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn starts_s(line: &[u8]) -> bool {
        super::super::starts_with_word(line, |w| w == b"s")
    }

    /// The chunks of `text` read `chunk_bytes` at a time: (text, first line, tail word).
    fn chunks(text: &str, chunk_bytes: usize) -> Vec<(String, usize, Option<String>)> {
        let mut out = Vec::new();
        for_each_chunk(
            text.as_bytes(),
            Path::new("t"),
            chunk_bytes,
            starts_s,
            |c| {
                let tail = c.tail.map(|t| format!("{}@{}", t.token, t.line));
                out.push((String::from_utf8_lossy(c.data).into(), c.first_line, tail));
                Ok(())
            },
        )
        .unwrap();
        out
    }

    #[test]
    fn chunks_are_cut_before_item_lines_and_put_together_give_the_text() {
        let text = "\u{feff}x\ns 1\ny\ny\ns 2\ns 3 long line\nz\ns";
        for chunk_bytes in [1usize, 2, 3, 5, 8, 13, 100] {
            let got = chunks(text, chunk_bytes);
            let whole: String = got.iter().map(|c| c.0.as_str()).collect();
            assert_eq!(whole, text.trim_start_matches('\u{feff}'), "{chunk_bytes}");
            let mut line = 1;
            for (k, (data, first_line, tail)) in got.iter().enumerate() {
                assert_eq!(*first_line, line, "{chunk_bytes}");
                line += data.matches('\n').count();
                if k > 0 {
                    assert!(data.starts_with("s "), "{chunk_bytes}: {data:?}");
                }
                match got.get(k + 1) {
                    Some(_) => assert_eq!(tail.as_deref(), Some(format!("s@{line}").as_str())),
                    None => assert!(tail.is_none()),
                }
            }
            // Every complete item line ends up starting a chunk when chunks are small.
            if chunk_bytes == 1 {
                assert_eq!(got.len(), 4, "{got:?}");
            }
        }
    }

    #[test]
    fn a_read_error_names_the_file() {
        struct Failing;
        impl Read for Failing {
            fn read(&mut self, _: &mut [u8]) -> std::io::Result<usize> {
                Err(std::io::Error::other("disk on fire"))
            }
        }
        let e = for_each_chunk(Failing, Path::new("f.dat"), 8, starts_s, |_| Ok(()))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "f.dat: read error: disk on fire");
    }
}
