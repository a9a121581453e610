//! NFF, Eric Haines' Neutral File Format (the SPD's format): line-oriented ASCII, one entity per
//! keyword, `#` comments, LF or CRLF line ends.
//!
//! | entity | syntax |
//! | --- | --- |
//! | view | `v`, then `from x y z`, `at x y z`, `up x y z`, `angle deg`, `hither d`, `resolution w h` |
//! | background | `b r g b` |
//! | light | `l x y z [r g b]` |
//! | fill (material) | `f r g b Kd Ks Shine T ior` |
//! | cone / cylinder | `c bx by bz br ax ay az ar` (on one line or two) |
//! | sphere | `s x y z r` |
//! | polygon | `p n` then n vertices `x y z` |
//! | polygonal patch | `pp n` then n vertices `x y z nx ny nz` |
//!
//! Numbers of an entity may continue over following lines; extra numbers left on an entity's last
//! line are ignored with a warning. Uncoloured lights and the ambient term get the SPD protocol's
//! intensity sqrt(n) / (2 n) for n lights. Lights are SPD point lights: no falloff, and opaque
//! shadows (a transmitting surface blocks them, as the protocol renders). Degenerate polygons and
//! cones are skipped with a warning.
//!
//! The reader's parts, one file each: `lexer` cuts text into words with their line and column,
//! `parser` reads an entity's numbers from them with the errors and warnings that name file, line
//! and column, `entities` is the grammar that builds the scene, `chunks` cuts text at entity lines
//! into pieces parsed side by side, `stream` reads a file (plain, or gzip through the caller's
//! decoder) in chunks on a second thread, and `input` checks the bytes are text. The tokenizer,
//! the reader thread, the cutting into pieces and the text checks are the text readers' own,
//! shared with Tachyon's reader ([`crate::format::text`]).

mod chunks;
mod entities;
mod input;
mod lexer;
mod parser;
mod stream;

pub use entities::{Entity, MAX_RESOLUTION};

use super::{LoadError, Loaded, Location, Warning};
use crate::format::text::pieces::pieces_for;
use crate::light::LightKind;
use chunks::parse_chunk_in_pieces;
use entities::{finish, parse_chunk, State};
use glam::Vec3;
use input::{text_of, BYTE_ORDER_MARK};
use std::path::Path;
use stream::read_state;

/// A whole NFF file as written: the view and the entities in order, with lights and the ambient
/// term resolved to the intensities the renderer uses.
#[derive(Clone, Debug)]
pub struct Recording {
    pub from: Vec3,
    pub at: Vec3,
    pub up: Vec3,
    pub angle: f32,
    pub width: u32,
    pub height: u32,
    pub background: Vec3,
    pub ambient: Vec3,
    pub lights: Vec<(Vec3, Vec3)>,
    pub entities: Vec<Entity>,
    pub warnings: Vec<Warning>,
}

/// Parses NFF text held in memory. `path` names the file in messages.
pub fn parse(data: &[u8], path: &Path) -> Result<Loaded, LoadError> {
    let data = data.strip_prefix(BYTE_ORDER_MARK).unwrap_or(data);
    let text = text_of(data, path, 0)?;
    let mut state = State::new();
    parse_chunk(text, 1, None, path, &mut state)?;
    finish(state, path)
}

/// Parses NFF held whole in memory, in pieces side by side (one per core, as a chunk of the
/// stream is): for a file small enough to read at once, which then needs no reader thread.
pub fn parse_in_memory(data: &[u8], path: &Path) -> Result<Loaded, LoadError> {
    parse_pieces(data, path, pieces_for(data.len()))
}

fn parse_pieces(data: &[u8], path: &Path, pieces: usize) -> Result<Loaded, LoadError> {
    let data = data.strip_prefix(BYTE_ORDER_MARK).unwrap_or(data);
    let mut state = State::new();
    parse_chunk_in_pieces(data, 0, 1, None, path, pieces, &mut state)?;
    finish(state, path)
}

/// Bytes read from the input at a time; each chunk is cut before the last entity line in it.
/// Up to four chunks are held at once (one parsed, two queued, one being read), so the chunks
/// are small: at 4 MiB they were 10 of teapot40's 27 MB at its peak (the parse's).
pub const CHUNK_BYTES: usize = 1 << 20;

/// A plain file of at most this size is read whole instead ([`parse_in_memory`]): streaming it
/// would only add a reader thread and a copy.
pub const WHOLE_FILE_BYTES: usize = 4 << 20;

/// Parses NFF from a reader. A second thread reads (and decompresses) the input in chunks while
/// this one parses them, so the whole text is never held in memory at once.
pub fn parse_stream(reader: impl std::io::Read + Send, path: &Path) -> Result<Loaded, LoadError> {
    parse_stream_in_chunks(reader, path, CHUNK_BYTES)
}

fn parse_stream_in_chunks(
    reader: impl std::io::Read + Send,
    path: &Path,
    chunk_bytes: usize,
) -> Result<Loaded, LoadError> {
    let state = read_state(reader, path, chunk_bytes, false)?;
    finish(state, path)
}

/// Reads an NFF file keeping its entities as written (for `lucent convert`).
pub fn record(reader: impl std::io::Read + Send, path: &Path) -> Result<Recording, LoadError> {
    let mut state = read_state(reader, path, CHUNK_BYTES, true)?;
    let entities = state.record.take().unwrap_or_default();
    let view = state.view.as_ref().map(|v| (v.from, v.at, v.up, v.angle));
    let loaded = finish(state, path)?;
    let scene = loaded.scene;
    let (from, at, up, angle) = view.unwrap_or_default();
    Ok(Recording {
        from,
        at,
        up,
        angle,
        width: scene.width,
        height: scene.height,
        background: scene.background,
        ambient: scene.ambient,
        lights: scene
            .lights
            .iter()
            .filter_map(|l| match l.kind {
                LightKind::Point { position, .. } => Some((position, l.color)),
                _ => None,
            })
            .collect(),
        entities,
        warnings: loaded.warnings,
    })
}

#[cfg(test)]
pub(super) mod tests {
    //! What the tests of every part of the reader share: a view, and parsing a string.

    use super::*;
    use crate::format::text::pieces::{piece_starts, PIECE_BYTES};

    pub(super) const VIEW: &str =
        "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 64 48\n";

    pub(super) fn parse_str(s: &str) -> Result<Loaded, LoadError> {
        parse(s.as_bytes(), Path::new("test.nff"))
    }

    pub(super) fn error(s: &str) -> String {
        match parse_str(s) {
            Ok(_) => panic!("expected an error for {s:?}"),
            Err(e) => e.to_string(),
        }
    }

    /// What parsing found, to compare two ways of parsing the same text.
    pub(super) fn summary(l: &Loaded) -> (Vec<String>, Vec<u32>, Vec<u32>, usize, Vec<Warning>) {
        let s = &l.scene;
        (
            s.shapes.iter().map(|x| format!("{x:?}")).collect(),
            s.shape_material.clone(),
            s.shape_id.clone(),
            s.lights.len(),
            l.warnings.clone(),
        )
    }

    #[test]
    fn a_small_file_read_whole_loads_as_its_stream_does() {
        // Over two pieces' worth, so the whole-file path parses side by side.
        let body = "s 1 2 3 0.5\np 3\n0 0 0\n1 0 0\n0 1 0\nf 0.5 0.5 0.5 1 0 0 0 0\n";
        let text = format!(
            "{VIEW}l 1 2 3\n{}",
            body.repeat(2 * PIECE_BYTES / body.len() + 1)
        );
        let file = std::env::temp_dir().join(format!("lucent-small-{}.nff", std::process::id()));
        std::fs::write(&file, &text).unwrap();
        let loaded = crate::format::load(&file);
        let streamed = parse_stream(crate::format::open(&file).unwrap(), &file);
        std::fs::remove_file(&file).unwrap();
        let (loaded, streamed) = (loaded.unwrap(), streamed.unwrap());
        assert_eq!(summary(&loaded), summary(&streamed));
        assert!(piece_starts(text.as_bytes(), 2, chunks::starts_entity).len() == 2);
        assert_eq!(
            loaded.scene.shapes.len(),
            2 * (2 * PIECE_BYTES / body.len() + 1)
        );
    }
}
