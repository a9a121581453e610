//! Cutting NFF text into pieces at entity lines and parsing them side by side (the text
//! readers' [`crate::format::text::pieces`]), then appending each piece's scene in file order with
//! its materials, primitive numbers and warnings resolved as if the text had been parsed whole.
//! The reader's chunks ([`super::stream`]) are cut at entity lines the same way.

use super::entities::{parse_chunk, State, INHERITED, SECOND_VIEW};
use super::input::{check_no_nul, text_of, utf8_of};
use super::lexer::Tail;
use super::{LoadError, Warning};
use crate::format::text::pieces::{cut, piece_starts, side_by_side, Piece};
use crate::format::text::starts_with_word;
use std::path::Path;

/// Is the line starting here an entity line that a chunk may begin with?
pub(super) fn starts_entity(line: &[u8]) -> bool {
    starts_with_word(line, |word| {
        matches!(word, b"p" | b"pp" | b"s" | b"c" | b"f" | b"l" | b"b")
    })
}

/// Parses one chunk into `state`, cut into at most `pieces` pieces at entity lines that are
/// parsed side by side (the reader asks for one per core, each at least
/// [`crate::format::text::pieces::PIECE_BYTES`]) and appended in order. What is reported is what
/// parsing the chunk whole reports: the first text error in it, else the first parse error, else
/// the same scene and warnings.
pub(super) fn parse_chunk_in_pieces(
    data: &[u8],
    offset: usize,
    first_line: usize,
    tail: Option<&Tail>,
    path: &Path,
    pieces: usize,
    state: &mut State,
) -> Result<(), LoadError> {
    let starts = piece_starts(data, pieces, starts_entity);
    if starts.len() == 1 {
        let text = text_of(data, path, offset)?;
        return parse_chunk(text, first_line, tail, path, state);
    }
    let pieces = cut(data, first_line, tail, &starts);
    // A NUL anywhere is reported before all else; pieces start after line ends, so the first
    // invalid UTF-8 of the first piece with one is the chunk's first.
    check_no_nul(data, path, offset)?;
    // Outer error: the piece is not text; inner: the text does not parse.
    let parse_piece =
        |piece: &Piece, into: &mut State| -> Result<Result<(), LoadError>, LoadError> {
            let text = utf8_of(piece.data, path, offset + piece.start)?;
            Ok(parse_chunk(
                text,
                piece.first_line,
                piece.tail.as_ref(),
                path,
                into,
            ))
        };
    let parse_own = |piece: &Piece| {
        let mut own = State::piece();
        parse_piece(piece, &mut own).map(|parsed| parsed.map(|()| own))
    };
    let (first, rest) = side_by_side(|| parse_piece(&pieces[0], state), &pieces[1..], parse_own);
    // A UTF-8 error anywhere comes next, as the whole chunk's text is checked before parsing.
    let first = first?;
    let mut parsed = Vec::with_capacity(rest.len());
    for piece in rest {
        parsed.push(piece?);
    }
    first?;
    for piece in parsed {
        state.append(piece?, path);
    }
    Ok(())
}

/// A piece parsed on its own, and appended to the state of the text before it.
impl State {
    /// The state a piece of a chunk is parsed into on its own: no materials of its own yet.
    fn piece() -> State {
        State {
            materials: Vec::new(),
            current_material: INHERITED,
            ..State::new()
        }
    }

    /// Appends a piece parsed on its own (the one that followed everything in `self`), as if it
    /// had been parsed into `self`: materials and primitive numbers shifted past this state's,
    /// the piece's inherited material resolved, and the warning a second view gets.
    fn append(&mut self, mut piece: State, path: &Path) {
        if let (Some(line), Some(_)) = (piece.first_view_line, &self.view) {
            let at = piece.warnings.partition_point(|w| w.line < line);
            piece.warnings.insert(
                at,
                Warning {
                    path: path.to_path_buf(),
                    line,
                    message: SECOND_VIEW.into(),
                },
            );
        }
        if piece.view.is_some() {
            self.view = piece.view;
        }
        self.first_view_line = self.first_view_line.or(piece.first_view_line);
        if piece.background_set {
            self.background = piece.background;
            self.background_set = true;
        }
        self.lights.append(&mut piece.lights);
        let base = self.materials.len() as u32;
        let inherited = self.current_material;
        for material in &mut piece.shapes.materials {
            *material = if *material == INHERITED {
                inherited
            } else {
                base + *material
            };
        }
        if piece.current_material != INHERITED {
            self.current_material = base + piece.current_material;
        }
        self.materials.append(&mut piece.materials);
        for id in &mut piece.shapes.ids {
            *id += self.primitive_number;
        }
        self.primitive_number += piece.primitive_number;
        self.shapes.shapes.append(&mut piece.shapes.shapes);
        self.shapes.materials.append(&mut piece.shapes.materials);
        self.shapes.ids.append(&mut piece.shapes.ids);
        self.warnings.append(&mut piece.warnings);
        self.any_token |= piece.any_token;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::nff::tests::{parse_str, summary, VIEW};
    use crate::format::nff::{parse, parse_pieces};
    use crate::format::Loaded;

    /// The text parsed whole, and cut into `pieces` pieces parsed on their own and appended.
    fn parse_in_pieces(text: &[u8], pieces: usize) -> Result<Loaded, LoadError> {
        parse_pieces(text, Path::new("test.nff"), pieces)
    }

    #[test]
    fn pieces_parsed_side_by_side_equal_the_text_parsed_whole() {
        // Materials before and after the cuts, shapes inheriting one, a second view and
        // background, warnings (extra fields, a degenerate triangle, a zero sphere) everywhere.
        let text = format!(
            "s 9 9 9 1\nb 0.1 0.2 0.3\n{VIEW}l 1 2 3\nf 1 0 0 1 0 1 0 1\ns 0 0 0 1 extra\n\
             c 0 0 0 1\n0 1 0 1\np 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\ns 1 1 1 0\n\
             p 3\n0 0 0\n1 1 1\n2 2 2\nf 0 1 0 1 0 1 0 1\npp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n\
             0 1 0 0 0 1\nl 4 5 6 1 1 1\ns 5 5 5 1\n{VIEW}s 6 6 6 1 2\nb 0.5 0.5 0.5\n\
             f 0 0 1 1 0 1 0 1 9\ns 7 7 7 1\ns 8 8 8 1\n"
        );
        let whole = parse_str(&text).unwrap();
        let look = |l: &Loaded| {
            let s = &l.scene;
            (
                summary(l),
                s.background,
                format!("{:?}", s.camera),
                format!("{:?}", s.materials),
                format!("{:?}", s.lights),
            )
        };
        assert_eq!(whole.warnings.len(), 6, "{:?}", whole.warnings);
        for pieces in 1..=12 {
            let parsed = parse_in_pieces(text.as_bytes(), pieces).unwrap();
            assert_eq!(look(&parsed), look(&whole), "{pieces} pieces");
            assert!(piece_starts(text.as_bytes(), pieces, starts_entity).len() > 1 || pieces == 1);
        }
        // Errors: a later piece's bad number, a NUL after invalid UTF-8, invalid UTF-8 after
        // a bad number: each the error of the text parsed whole.
        let bad_number = format!("{text}s 1 2 x 1\n");
        let spheres = "s 1 1 1 1\n".repeat(20);
        let nul_last = format!("{VIEW}s 0 0 0 {}\n{spheres}s 0 0 0 1\n\0\n", '\u{80}');
        let mut utf8_last = format!("{VIEW}s 0 0 0 x\n{spheres}").into_bytes();
        utf8_last.extend_from_slice(b"s 0 0 0 \xff\n");
        for bad in [bad_number.into_bytes(), nul_last.into_bytes(), utf8_last] {
            let whole = parse(&bad, Path::new("test.nff"))
                .err()
                .unwrap()
                .to_string();
            for pieces in 1..=12 {
                let e = parse_in_pieces(&bad, pieces).err().unwrap().to_string();
                assert_eq!(e, whole, "{pieces} pieces");
            }
        }
    }
}
