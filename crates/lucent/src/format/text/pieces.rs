//! Cutting a chunk of text into pieces at the lines that start a top-level item, and running a
//! parse of each side by side: on the current thread pool's workers, or on threads of their own
//! off one. Each reader appends the pieces' results in file order itself.

use super::{count_newlines, tail_of, Tail};

/// The least text worth a thread of its own: about half a millisecond of parsing.
pub(crate) const PIECE_BYTES: usize = 64 << 10;

/// How many pieces a text of `bytes` bytes is parsed in: one per core, each at least
/// [`PIECE_BYTES`].
pub(crate) fn pieces_for(bytes: usize) -> usize {
    crate::threads::available_threads()
        .min(bytes / PIECE_BYTES)
        .max(1)
}

/// Where each of at most `pieces` pieces of `data` starts: the first at 0, the others at the
/// first line from an equal share on that `starts_item` accepts (so each piece parses as a chunk
/// of the stream would).
pub(crate) fn piece_starts(
    data: &[u8],
    pieces: usize,
    starts_item: impl Fn(&[u8]) -> bool,
) -> Vec<usize> {
    let mut starts = vec![0];
    for k in 1..pieces {
        let mut from = (data.len() / pieces * k).max(starts[starts.len() - 1] + 1);
        let found = loop {
            let Some(newline) = data
                .get(from..)
                .and_then(|d| d.iter().position(|&b| b == b'\n'))
            else {
                break None;
            };
            let start = from + newline + 1;
            if starts_item(&data[start..]) {
                break Some(start);
            }
            from = start;
        };
        match found {
            Some(start) => starts.push(start),
            None => break,
        }
    }
    starts
}

/// One piece of a chunk: its bytes, where they start in the chunk (byte) and in the file (line),
/// and the first word after them.
pub(crate) struct Piece<'a> {
    pub(crate) data: &'a [u8],
    pub(crate) start: usize,
    pub(crate) first_line: usize,
    pub(crate) tail: Option<Tail>,
}

/// The pieces of a chunk (whose first line is `first_line`, followed by `tail`) cut at `starts`.
pub(crate) fn cut<'a>(
    data: &'a [u8],
    first_line: usize,
    tail: Option<&Tail>,
    starts: &[usize],
) -> Vec<Piece<'a>> {
    let mut pieces = Vec::with_capacity(starts.len());
    let mut line = first_line;
    for (k, &start) in starts.iter().enumerate() {
        let end = starts.get(k + 1).copied().unwrap_or(data.len());
        let lines = count_newlines(&data[start..end]);
        pieces.push(Piece {
            data: &data[start..end],
            start,
            first_line: line,
            tail: (end < data.len()).then(|| tail_of(&data[end..], line + lines)),
        });
        line += lines;
    }
    if let Some(last) = pieces.last_mut() {
        last.tail = tail.cloned();
    }
    pieces
}

/// Runs `first` and `own` on each of `rest` side by side, and gives their results (`rest`'s in
/// order). On a thread pool (the command line's) its workers take them; elsewhere (a library
/// caller's thread) each of `rest` gets a thread of its own and `first` runs on this one.
pub(crate) fn side_by_side<'p, 'd, A, B>(
    first: impl FnOnce() -> A + Send,
    rest: &'p [Piece<'d>],
    own: impl Fn(&'p Piece<'d>) -> B + Sync,
) -> (A, Vec<B>)
where
    A: Send,
    B: Send,
{
    if rayon::current_thread_index().is_some() {
        use rayon::prelude::*;
        rayon::join(first, || rest.par_iter().map(&own).collect::<Vec<_>>())
    } else {
        std::thread::scope(|scope| {
            let own = &own;
            let others: Vec<_> = rest
                .iter()
                .map(|piece| scope.spawn(move || own(piece)))
                .collect();
            let first = first();
            let rest: Vec<_> = others
                .into_iter()
                .map(|other| {
                    other
                        .join()
                        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
                })
                .collect();
            (first, rest)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn starts_s(line: &[u8]) -> bool {
        super::super::starts_with_word(line, |w| w == b"s")
    }

    #[test]
    fn pieces_start_at_item_lines_and_cover_the_chunk() {
        let text = b"s 1\nx\ns 2\ny\ny\ns 3\ns 4\nz\n";
        for pieces in 1..=10 {
            let starts = piece_starts(text, pieces, starts_s);
            assert!(starts.len() <= pieces && starts[0] == 0);
            assert!(starts.windows(2).all(|w| w[0] < w[1]));
            assert!(starts[1..].iter().all(|&s| text[s..].starts_with(b"s ")));
            let cut = cut(text, 5, None, &starts);
            let whole: Vec<u8> = cut.iter().flat_map(|p| p.data.iter().copied()).collect();
            assert_eq!(whole, text);
            for w in cut.windows(2) {
                let tail = w[0].tail.as_ref().unwrap();
                assert_eq!(tail.line, w[1].first_line);
                assert_eq!(tail.token, "s");
                assert_eq!(w[1].first_line, 5 + count_newlines(&text[..w[1].start]));
            }
            assert!(cut.last().unwrap().tail.is_none());
        }
        // Shares of 6 bytes: pieces from the line after each share's start, if it is an item's.
        assert_eq!(piece_starts(text, 4, starts_s), [0, 14, 18]);
    }

    #[test]
    fn side_by_side_keeps_the_order_on_and_off_a_pool() {
        let text = b"s 1\ns 2\ns 3\ns 4\ns 5\n";
        let pieces = cut(text, 1, None, &piece_starts(text, 4, starts_s));
        let run = || side_by_side(|| pieces[0].start, &pieces[1..], |p| p.first_line);
        assert_eq!(run(), (0, vec![3, 4, 5]));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        assert_eq!(pool.install(run), (0, vec![3, 4, 5]));
    }
}
