//! Parsing a chunk of a Tachyon file in pieces side by side (cut at object lines by the text
//! readers' [`crate::format::text::pieces`]) and appending them in file order, so that the scene,
//! its warnings and its errors are those of the chunk parsed whole, for any number of pieces.
//!
//! A piece after the first is parsed on its own, into a state of its own, knowing only the names
//! the TEXDEFs and TEXALIASes before the chunk defined: it reads objects and lights (whose
//! materials, shapes and warnings can be appended afterwards) and stops before anything that
//! needs the scene read before it or changes what follows: a definition, a setting (CAMERA,
//! SHADER_MODE, BACKGROUND, FOG), an INCLUDE, the scene's start or end. The first piece is parsed
//! the same way into the scene itself. The pieces are appended in order up to the first that
//! stopped; from its stop on, the rest of the chunk is parsed in order into the scene, as a
//! chunk without pieces is. A VMD export defines and sets everything in its first lines, so its
//! millions of objects are read side by side, and a file that interleaves definitions is read
//! as it would be on one thread.

use super::build::State;
use super::fields::{Parser, Tail};
use super::parser::{parse_chunk, Context, Flow};
use super::stream::starts_object;
use super::LoadError;
use crate::format::text::pieces::{cut, piece_starts, side_by_side, Piece};
use crate::format::text::{check_no_nul, text_of, utf8_of};
use std::path::Path;

/// What the messages about a file that is not text say was expected.
const SCENE: &str = "a Tachyon scene";

/// Parses one chunk (at byte `offset` and line `first_line` of the file, followed by `tail`)
/// into `state`, in at most `pieces` pieces side by side. What is reported is what parsing the
/// chunk whole reports: the first text error in it, else the first parse error, else the same
/// scene and warnings.
pub(super) fn parse_chunk_in_pieces(
    data: &[u8],
    offset: usize,
    first_line: usize,
    tail: Option<&Tail>,
    pieces: usize,
    state: &mut State,
    context: &Context,
) -> Result<(), LoadError> {
    let path = context.path;
    let starts = piece_starts(data, pieces, starts_object);
    if starts.len() == 1 {
        let text = text_of(data, path, offset, SCENE)?;
        parse_chunk(
            &mut Parser::new(text, first_line, tail, path),
            state,
            context,
        )?;
        return Ok(());
    }
    let pieces = cut(data, first_line, tail, &starts);
    // A NUL anywhere is reported before all else; pieces start after line ends, so the first
    // invalid UTF-8 of the first piece with one is the chunk's first.
    check_no_nul(data, path, offset, SCENE)?;
    let names = std::mem::take(&mut state.named);
    let (begun, ended) = (state.begun, state.ended);
    let alone = Context {
        piece: Some(&names),
        ..*context
    };
    let (first, rest) = side_by_side(
        || parse_piece(&pieces[0], path, offset, state, &alone),
        &pieces[1..],
        |piece| {
            let mut own = State::piece(begun, ended);
            parse_piece(piece, path, offset, &mut own, &alone).map(|(p, flow)| (p, flow, own))
        },
    );
    state.named = names;
    // A UTF-8 error anywhere comes next, as the whole chunk's text is checked before parsing.
    let (first, flow) = first?;
    let mut parsed = Vec::with_capacity(rest.len());
    for piece in rest {
        parsed.push(piece?);
    }
    let mut parsed = parsed.into_iter();
    let mut stopped = (flow? == Flow::Stopped).then_some(first);
    if stopped.is_none() {
        for (parser, flow, own) in parsed.by_ref() {
            let flow = flow?;
            state.append(own);
            if flow == Flow::Stopped {
                stopped = Some(parser);
                break;
            }
        }
    }
    if let Some(mut parser) = stopped {
        // The rest of the chunk in order, knowing all that came before.
        parse_chunk(&mut parser, state, context)?;
        for (parser, _, _) in parsed {
            let l = &parser.lexer;
            let mut again = Parser::new(l.text, l.first_line, l.tail, path);
            parse_chunk(&mut again, state, context)?;
        }
    }
    Ok(())
}

/// Parses one piece on its own (a `context` with the names known before the chunk): its parser,
/// where it is, and how the parse went; an error where the piece is not UTF-8 text.
#[allow(clippy::type_complexity)]
fn parse_piece<'p>(
    piece: &'p Piece,
    path: &'p Path,
    offset: usize,
    into: &mut State,
    context: &Context,
) -> Result<(Parser<'p>, Result<Flow, LoadError>), LoadError> {
    let text = utf8_of(piece.data, path, offset + piece.start, SCENE)?;
    let mut parser = Parser::new(text, piece.first_line, piece.tail.as_ref(), path);
    let flow = parse_chunk(&mut parser, into, context);
    Ok((parser, flow))
}

impl State {
    /// The state a piece after the first is parsed into on its own: the scene's start and end
    /// as they were before the chunk, nothing else.
    fn piece(begun: bool, ended: bool) -> State {
        let mut state = State::new();
        (state.begun, state.ended) = (begun, ended);
        state
    }

    /// Appends a piece parsed on its own (the one that followed everything in `self`), as if it
    /// had been parsed into `self`: its materials found among this state's (or added, in the
    /// order the piece met them), its shapes, lights and warnings after this state's, a warning
    /// given once per file dropped where this state gave it already.
    fn append(&mut self, mut piece: State) {
        let mut materials = Vec::with_capacity(piece.materials.len());
        for (key, material) in piece.keys.iter().zip(piece.materials) {
            materials.push(self.material_of(*key, || material));
        }
        self.shapes.append(&mut piece.shapes);
        self.shape_material
            .extend(piece.shape_material.iter().map(|&m| materials[m as usize]));
        self.primitives += piece.primitives;
        self.lights.append(&mut piece.lights);
        let mut once = piece.warned.iter().zip(&piece.warned_at).peekable();
        for (k, warning) in piece.warnings.into_iter().enumerate() {
            if let Some((&what, _)) = once.next_if(|&(_, &at)| at == k) {
                if self.warned.contains(&what) {
                    continue;
                }
                self.warned.push(what);
                self.warned_at.push(self.warnings.len());
            }
            self.warnings.push(warning);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::format::tachyon::{parse, parse_in_pieces};
    use crate::format::Loaded;
    use std::path::Path;

    const HEAD: &str = "BEGIN_SCENE\nRESOLUTION 16 12\nCAMERA\n  ZOOM 1 ASPECTRATIO 1 ANTIALIASING 0 RAYDEPTH 3\n  CENTER 0 0 -4 VIEWDIR 0 0 1 UPDIR 0 1 0\nEND_CAMERA\n";
    const FLAT: &str = "AMBIENT 1 DIFFUSE 0 SPECULAR 0 OPACITY 1";

    /// Everything a load gives, to compare two ways of reading the same text.
    fn look(l: &Loaded) -> String {
        let s = &l.scene;
        format!(
            "{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?} {:?} {:?} {:?}\n{:?}",
            s.shapes,
            s.shape_material,
            s.shape_id,
            s.materials,
            s.lights,
            s.camera,
            s.background,
            s.backdrop,
            s.fog,
            (s.width, s.height, s.max_depth, s.samples_per_pixel),
            l.warnings
        )
    }

    fn result(text: &str, chunk_bytes: usize, pieces: usize) -> Result<String, String> {
        parse_in_pieces(text.as_bytes(), Path::new("t.dat"), chunk_bytes, pieces)
            .map(|l| look(&l))
            .map_err(|e| e.to_string())
    }

    /// `text` parsed in chunks of each of `chunk_sizes` bytes, cut in 1 to 12 pieces, reads as
    /// `whole` (the text parsed in one piece).
    fn assert_same_in_pieces(text: &str, whole: &str, chunk_sizes: [usize; 4]) {
        for chunk_bytes in chunk_sizes {
            for pieces in 1..=12 {
                assert_eq!(
                    result(text, chunk_bytes, pieces).as_deref(),
                    Ok(whole),
                    "chunks of {chunk_bytes}, {pieces} pieces"
                );
            }
        }
    }

    #[test]
    fn pieces_parsed_side_by_side_equal_the_text_parsed_whole() {
        // Objects in textures met first in different pieces, warnings given once per file in
        // several pieces, lights, a degenerate object, then a redefinition, a setting and an alias
        // in the middle (the rest of that chunk read in order), objects using the names before
        // and after, and text after END_SCENE.
        let tex = |r: u32| format!("Texture {FLAT} Color {r} 0.5 0 TexFunc 0");
        let mut body = format!("TexDef red {FLAT} Color 1 0 0 TexFunc 0\n");
        for k in 0..40u32 {
            body.push_str(&format!(
                "Sphere Center {k} 0 0 Rad 1 {}\n",
                if k % 3 == 0 { "red".into() } else { tex(k % 4) }
            ));
            if k % 7 == 0 {
                body.push_str(&format!(
                    "FCylinder Base 0 0 0 Apex 0 {k} 0 Rad 0.1 Texture {FLAT} TransMode R3D Color 0 0 1 TexFunc 0\n"
                ));
                body.push_str("Light Center 1 2 3 Rad 0 Color 1 1 1\n");
            }
            if k % 11 == 0 {
                body.push_str("Sphere Center 0 0 0 Rad 0 red\nStart_ClipGroup NumPlanes 0\n");
            }
            if k == 20 {
                body.push_str(&format!(
                    "TexDef red {FLAT} Color 0 1 0 TexFunc 0\nBackground 0.1 0.2 0.3\nTexAlias rouge red\n"
                ));
            }
            if k > 20 && k % 5 == 0 {
                body.push_str("Tri V0 0 0 0 V1 1 0 0 V2 0 1 0 rouge\n");
            }
        }
        let text = format!("{HEAD}{body}END_SCENE\nSphere\n");
        let whole = look(&parse(text.as_bytes(), Path::new("t.dat")).unwrap());
        assert!(whole.contains("text after END_SCENE"), "{whole}");
        assert_same_in_pieces(&text, &whole, [64, 300, 1000, 1 << 20]);
    }

    #[test]
    fn names_that_are_object_keywords_are_not_cut_before() {
        // A texture named TRI on the line after each sphere's fields, and an inline texture
        // whose image is named Sphere on a line of its own before its Center: lines that start
        // with an object keyword but no statement. Cut there, a piece ran out of words in the
        // middle of an object (an error) where the whole text reads.
        let mut body = format!("TexDef TRI {FLAT} Color 1 0 0 TexFunc 0\n");
        for k in 0..60u32 {
            if k % 2 == 0 {
                body.push_str(&format!("Sphere Center {k} 0 0 Rad 1\nTRI\n"));
            } else {
                body.push_str(&format!(
                    "Sphere\n Center {k} 1 0\n Rad 1\nTexture {FLAT} Color 0 1 0 TexFunc 7\n\
                     Sphere\n Center 0 0 0 Rotate 0 0 0 Scale 1 1 1\n"
                ));
            }
        }
        let text = format!("{HEAD}{body}END_SCENE\n");
        let whole = look(&parse(text.as_bytes(), Path::new("t.dat")).unwrap());
        assert!(whole.matches("Sphere(").count() == 60, "{whole}");
        assert_same_in_pieces(&text, &whole, [64, 200, 1000, 1 << 20]);
    }

    #[test]
    fn errors_in_pieces_are_the_errors_of_the_text_parsed_whole() {
        let spheres =
            format!("Sphere Center 1 1 1 Rad 1 Texture {FLAT} Color 1 0 0 TexFunc 0\n").repeat(30);
        let cases = [
            // A bad number in a late piece, an undefined name, a name defined in an earlier
            // piece (no error), a NUL after invalid UTF-8, invalid UTF-8 after a bad number.
            format!("{HEAD}{spheres}Sphere Center 1 x 1 Rad 1 red\n{spheres}END_SCENE\n"),
            format!("{HEAD}{spheres}Sphere Center 1 1 1 Rad 1 blue\n{spheres}END_SCENE\n"),
            format!("{HEAD}{spheres}TexDef blue {FLAT} Color 0 0 1 TexFunc 0\n{spheres}Sphere Center 1 1 1 Rad 1 blue\nEND_SCENE\n"),
            format!("{HEAD}Sphere Center 0 0 \u{80} Rad 1 red\n{spheres}Sphere\n\0\n"),
            format!("{HEAD}Sphere Center 0 0 x Rad 1 red\n{spheres}Sphere\n\u{80}\n"),
            format!("{spheres}{HEAD}{spheres}"),
        ];
        for (k, text) in cases.iter().enumerate() {
            let mut bytes = text.clone().into_bytes();
            if k == 4 {
                // Invalid UTF-8 (a lone continuation byte) in place of the encoded character.
                let at = bytes.len() - 3;
                bytes.splice(at..at + 2, [0x80]);
            }
            let whole = parse(&bytes, Path::new("t.dat"))
                .map(|l| look(&l))
                .map_err(|e| e.to_string());
            assert_eq!(whole.is_ok(), k == 2, "case {k}: {whole:?}");
            for pieces in 1..=12 {
                let got = parse_in_pieces(&bytes, Path::new("t.dat"), 1 << 20, pieces)
                    .map(|l| look(&l))
                    .map_err(|e| e.to_string());
                assert_eq!(got, whole, "case {k}, {pieces} pieces");
            }
        }
    }
}
