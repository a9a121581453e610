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

use super::{LoadError, Loaded, Location, Warning};
use crate::camera::Camera;
use crate::light::{spd_intensity, Light, LightKind};
use crate::material::Material;
use crate::scene::Scene;
use crate::shape::{polygon_shapes_into, Cone, Shape, Sphere};
use glam::Vec3;
use std::io::Read;
use std::path::Path;

/// Larger images than this many pixels on a side are refused as absurd.
pub const MAX_RESOLUTION: u32 = 65_536;
use crate::limits::MAX_PIXELS;
const MAX_POLYGON_VERTICES: usize = 1 << 20;

const WORD: u8 = 0;
const BLANK: u8 = 1;
const NEWLINE: u8 = 2;
const COMMENT: u8 = 3;

/// Byte classes for the tokenizer.
static CLASS: [u8; 256] = {
    let mut class = [WORD; 256];
    class[b' ' as usize] = BLANK;
    class[b'\t' as usize] = BLANK;
    class[b'\r' as usize] = BLANK;
    class[0x0b] = BLANK;
    class[0x0c] = BLANK;
    class[b'\n' as usize] = NEWLINE;
    class[b'#' as usize] = COMMENT;
    class
};

#[derive(Clone, Copy, Debug)]
struct Token<'a> {
    text: &'a str,
    line: usize,
    column: usize,
}

/// The first token of the chunk after this one (chunks end just before an entity line), so that
/// an entity cut short by the chunk's end reports what really follows it.
#[derive(Clone, Debug)]
struct Tail {
    token: String,
    line: usize,
    line_text: String,
}

/// A tokenizer over one chunk: whitespace-separated words with their line and column, no
/// allocation.
struct Lexer<'a> {
    text: &'a str,
    /// The line number of the chunk's first line.
    first_line: usize,
    tail: Option<&'a Tail>,
    position: usize,
    line: usize,
    line_start: usize,
    peeked: Option<Option<Token<'a>>>,
    /// The line of the last token consumed.
    last_line: usize,
}

impl<'a> Lexer<'a> {
    fn new(text: &'a str, first_line: usize, tail: Option<&'a Tail>) -> Self {
        Lexer {
            text,
            first_line,
            tail,
            position: 0,
            line: first_line,
            line_start: 0,
            peeked: None,
            last_line: 0,
        }
    }

    /// The position of the first byte from `i` on that is neither a blank nor a line end,
    /// counting the lines passed.
    #[inline(always)]
    fn skip_blanks(&mut self, mut i: usize) -> usize {
        let bytes = self.text.as_bytes();
        while let Some(&b) = bytes.get(i) {
            match CLASS[b as usize] {
                BLANK => i += 1,
                NEWLINE => {
                    i += 1;
                    self.line += 1;
                    self.line_start = i;
                }
                _ => break,
            }
        }
        i
    }

    fn scan(&mut self) -> Option<Token<'a>> {
        let bytes = self.text.as_bytes();
        let mut i = self.position;
        loop {
            i = self.skip_blanks(i);
            if i >= bytes.len() {
                self.position = i;
                return None;
            }
            if bytes[i] == b'#' {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            let start = i;
            while let Some(&b) = bytes.get(i) {
                if CLASS[b as usize] != WORD {
                    break;
                }
                i += 1;
            }
            self.position = i;
            // Token boundaries are ASCII bytes, so the slice is valid UTF-8.
            return Some(Token {
                text: &self.text[start..i],
                line: self.line,
                column: start - self.line_start + 1,
            });
        }
    }

    /// The next token as a number, parsed in place by the fast path (see
    /// [`super::number::fast_prefix`]); None, consuming nothing, where that does not apply (a
    /// peeked token, a comment, the end, a token that is not such a number), and the caller
    /// then takes the token as usual. Skipped blanks and line ends stay skipped: scanning from
    /// there finds the same token at the same line and column.
    #[inline(always)]
    fn fast_number(&mut self) -> Option<f32> {
        if self.peeked.is_some() {
            return None;
        }
        let bytes = self.text.as_bytes();
        let i = self.skip_blanks(self.position);
        self.position = i;
        let (value, end) = super::number::fast_prefix(bytes, i)?;
        if bytes.get(end).is_some_and(|&b| CLASS[b as usize] == WORD) {
            return None;
        }
        self.position = end;
        self.last_line = self.line;
        Some(value)
    }

    fn peek(&mut self) -> Option<Token<'a>> {
        if self.peeked.is_none() {
            let t = self.scan();
            self.peeked = Some(t);
        }
        self.peeked.unwrap()
    }

    fn next(&mut self) -> Option<Token<'a>> {
        let t = match self.peeked.take() {
            Some(t) => t,
            None => self.scan(),
        };
        if let Some(t) = t {
            self.last_line = t.line;
        }
        t
    }

    /// Is the next token on the line of the last one consumed?
    fn more_on_line(&mut self) -> bool {
        if self.peeked.is_none() && self.line == self.last_line {
            // Look without taking a token: a peeked number would miss the in-place fast path.
            // After blanks, a word starts the next token on this line; a line end or a comment
            // puts it on a later one.
            let bytes = self.text.as_bytes();
            let mut i = self.position;
            while bytes.get(i).is_some_and(|&b| CLASS[b as usize] == BLANK) {
                i += 1;
            }
            return bytes.get(i).is_some_and(|&b| CLASS[b as usize] == WORD);
        }
        let line = self.last_line;
        self.peek().is_some_and(|t| t.line == line)
    }

    fn line_text(&self, line: usize) -> &'a str {
        if let Some(tail) = self.tail {
            if line == tail.line {
                return &tail.line_text;
            }
        }
        self.text
            .lines()
            .nth(line.saturating_sub(self.first_line))
            .unwrap_or("")
            .trim_end_matches('\r')
    }
}

struct Parser<'a> {
    lexer: Lexer<'a>,
    path: &'a Path,
    warnings: Vec<Warning>,
}

impl<'a> Parser<'a> {
    fn error_at(&self, line: usize, column: usize, message: String) -> LoadError {
        LoadError::At {
            location: Location {
                path: self.path.to_path_buf(),
                line,
                column,
                text: self.lexer.line_text(line).to_string(),
            },
            message,
        }
    }

    fn error(&self, token: Option<Token>, message: String) -> LoadError {
        match token {
            Some(t) => self.error_at(t.line, t.column, message),
            None => match self.lexer.tail {
                Some(tail) => self.error_at(tail.line, 1, message),
                None => {
                    // The end of the input, found only when reporting it.
                    // The end of the last line (not the empty line after a final newline).
                    let text = self.lexer.text.trim_end_matches(['\n', '\r']);
                    let line = self.lexer.first_line + text.bytes().filter(|&b| b == b'\n').count();
                    let column = text.rsplit('\n').next().map_or(1, |l| l.len() + 1);
                    self.error_at(line, column, message)
                }
            },
        }
    }

    /// What was found where a token was expected and none was left in the chunk.
    fn found_at_end(&self) -> String {
        match self.lexer.tail {
            Some(tail) => format!("'{}'", tail.token),
            None => "the end of the file".into(),
        }
    }

    fn warn(&mut self, line: usize, message: String) {
        self.warnings.push(Warning {
            path: self.path.to_path_buf(),
            line,
            message,
        });
    }

    fn found(&self, token: Option<Token>) -> String {
        match token {
            Some(t) => format!("'{}'", t.text),
            None => self.found_at_end(),
        }
    }

    fn number(&mut self, what: &str) -> Result<f32, LoadError> {
        self.number_with(|| what.to_string())
    }

    /// `what` describes the number for messages; it is only called on an error.
    #[inline]
    fn number_with(&mut self, what: impl Fn() -> String) -> Result<f32, LoadError> {
        // The fast path's values are finite (under 2^24 * 10^10).
        if let Some(v) = self.lexer.fast_number() {
            return Ok(v);
        }
        let token = self.lexer.next();
        if let Some(t) = token {
            if let Some(v) = super::number::parse_f32(t.text) {
                if v.is_finite() {
                    return Ok(v);
                }
            }
        }
        let what = what();
        let Some(t) = token else {
            return Err(self.error(
                None,
                format!("expected a number ({what}), found {}", self.found_at_end()),
            ));
        };
        match t.text.parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(self.error(
                token,
                format!("expected a finite number ({what}), found '{}'", t.text),
            )),
            Err(_) => Err(self.error(
                token,
                format!("expected a number ({what}), found '{}'", t.text),
            )),
        }
    }

    fn vector(&mut self, what: &str) -> Result<Vec3, LoadError> {
        self.vector_with(|| what.to_string())
    }

    #[inline]
    fn vector_with(&mut self, what: impl Fn() -> String) -> Result<Vec3, LoadError> {
        Ok(Vec3::new(
            self.number_with(|| format!("{} x", what()))?,
            self.number_with(|| format!("{} y", what()))?,
            self.number_with(|| format!("{} z", what()))?,
        ))
    }

    fn integer(&mut self, what: &str, min: u64, max: u64) -> Result<u64, LoadError> {
        let token = self.lexer.next();
        let Some(t) = token else {
            return Err(self.error(
                None,
                format!(
                    "expected a whole number ({what}), found {}",
                    self.found_at_end()
                ),
            ));
        };
        let value = t.text.parse::<u64>().ok().or_else(|| {
            // Accept "512.0" as 512 but not "512.5".
            t.text
                .parse::<f64>()
                .ok()
                .filter(|v| v.fract() == 0.0 && *v >= 0.0 && *v < 1e18)
                .map(|v| v as u64)
        });
        match value {
            Some(v) if (min..=max).contains(&v) => Ok(v),
            Some(v) => Err(self.error(
                token,
                format!("{what} must be between {min} and {max}, found {v}"),
            )),
            None => Err(self.error(
                token,
                format!("expected a whole number ({what}), found '{}'", t.text),
            )),
        }
    }

    /// Extra fields after an entity: ignored, with a warning.
    fn finish_line(&mut self, entity: &str) {
        if self.lexer.more_on_line() {
            let line = self.lexer.last_line;
            let mut extra = 0;
            while self.lexer.more_on_line() {
                self.lexer.next();
                extra += 1;
            }
            self.warn(
                line,
                format!("{extra} extra field(s) after the {entity} ignored"),
            );
        }
    }
}

/// The scene's primitive arrays, filled while parsing (moved into the scene, never copied).
#[derive(Default)]
struct Shapes {
    shapes: Vec<Shape>,
    materials: Vec<u32>,
    ids: Vec<u32>,
}

impl Shapes {
    fn push(&mut self, shape: Shape, material: u32, id: u32) {
        self.shapes.push(shape);
        self.materials.push(material);
        self.ids.push(id);
    }
}

struct View {
    from: Vec3,
    at: Vec3,
    up: Vec3,
    angle: f32,
    width: u32,
    height: u32,
    line: usize,
}

/// Everything read so far; chunks are parsed into it in file order.
struct State {
    view: Option<View>,
    background: Vec3,
    /// Lights whose colour was not given get the protocol intensity once their number is known.
    lights: Vec<(Vec3, Option<Vec3>)>,
    materials: Vec<Material>,
    /// An index into `materials`, or [`INHERITED`] in a piece before its first `f`.
    current_material: u32,
    shapes: Shapes,
    primitive_number: u32,
    warnings: Vec<Warning>,
    any_token: bool,
    /// The entities as written, kept only for `lucent convert`.
    record: Option<Vec<Entity>>,
    /// The line of the first view read into this state, and whether a background was: a piece
    /// parsed on its own learns only when merged whether a view or background came before.
    first_view_line: Option<usize>,
    background_set: bool,
}

/// A piece's material before its first `f`: whichever was current where the piece begins.
const INHERITED: u32 = u32::MAX;

/// An NFF entity with its values as read, for conversion to another format.
#[derive(Clone, Debug, PartialEq)]
pub enum Entity {
    Fill(Material),
    Sphere {
        center: Vec3,
        radius: f32,
    },
    Cone {
        base: Vec3,
        base_radius: f32,
        apex: Vec3,
        apex_radius: f32,
    },
    Polygon {
        vertices: Vec<Vec3>,
        normals: Vec<Vec3>,
    },
}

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

impl State {
    fn new() -> State {
        State {
            view: None,
            background: Vec3::ZERO,
            lights: Vec::new(),
            materials: vec![Material::default()],
            current_material: 0,
            shapes: Shapes::default(),
            primitive_number: 0,
            warnings: Vec::new(),
            any_token: false,
            record: None,
            first_view_line: None,
            background_set: false,
        }
    }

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

const SECOND_VIEW: &str = "a second view replaces the first";

fn file_error(path: &Path, message: String) -> LoadError {
    LoadError::File {
        path: path.to_path_buf(),
        message,
    }
}

/// Checks a chunk is text: no NUL bytes, valid UTF-8.
fn text_of<'a>(data: &'a [u8], path: &Path, offset: usize) -> Result<&'a str, LoadError> {
    check_no_nul(data, path, offset)?;
    utf8_of(data, path, offset)
}

/// A NUL byte marks binary data.
fn check_no_nul(data: &[u8], path: &Path, offset: usize) -> Result<(), LoadError> {
    // `contains` is the library's word-at-a-time search; the position only for the message.
    if let Some(position) = data
        .contains(&0)
        .then(|| data.iter().position(|&b| b == 0))
        .flatten()
    {
        return Err(file_error(
            path,
            format!(
                "not a text file (binary data at byte {}): expected an NFF scene",
                offset + position
            ),
        ));
    }
    Ok(())
}

fn utf8_of<'a>(data: &'a [u8], path: &Path, offset: usize) -> Result<&'a str, LoadError> {
    std::str::from_utf8(data).map_err(|e| {
        file_error(
            path,
            format!(
                "not a text file (invalid UTF-8 at byte {}): expected an NFF scene",
                offset + e.valid_up_to()
            ),
        )
    })
}

const BYTE_ORDER_MARK: &[u8] = b"\xef\xbb\xbf";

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
    let pieces = crate::threads::available_threads().min(data.len() / PIECE_BYTES);
    parse_pieces(data, path, pieces.max(1))
}

fn parse_pieces(data: &[u8], path: &Path, pieces: usize) -> Result<Loaded, LoadError> {
    let data = data.strip_prefix(BYTE_ORDER_MARK).unwrap_or(data);
    let mut state = State::new();
    parse_chunk_in_pieces(data, 0, 1, None, path, pieces, &mut state)?;
    finish(state, path)
}

/// Bytes read from the input at a time; each chunk is cut before the last entity line in it.
/// A plain file of at most this size is read whole instead ([`parse_in_memory`]).
pub const CHUNK_BYTES: usize = 4 << 20;

/// One piece of the input that ends just before an entity line (or at the end of the input).
struct Chunk {
    data: Vec<u8>,
    offset: usize,
    first_line: usize,
    tail: Option<Tail>,
}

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

fn read_state(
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

/// Is the line starting here an entity line that a chunk may begin with?
fn starts_entity(line: &[u8]) -> bool {
    let word_end = line
        .iter()
        .position(|b| b.is_ascii_whitespace())
        .unwrap_or(line.len());
    word_end < line.len()
        && matches!(
            &line[..word_end],
            b"p" | b"pp" | b"s" | b"c" | b"f" | b"l" | b"b"
        )
}

/// Line ends in `data`, counted 64 bytes at a time in a byte counter (which the compiler
/// vectorises; a filtered count went byte by byte).
fn count_newlines(data: &[u8]) -> usize {
    let mut blocks = data.chunks_exact(64);
    let mut count = 0;
    for block in &mut blocks {
        count += block.iter().fold(0u8, |n, &b| n + (b == b'\n') as u8) as usize;
    }
    count + blocks.remainder().iter().filter(|&&b| b == b'\n').count()
}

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

/// The tail of a chunk followed by `rest`, whose first line is line `line` of the file.
fn tail_of(rest: &[u8], line: usize) -> Tail {
    let line_end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
    let line_text = String::from_utf8_lossy(&rest[..line_end])
        .trim_end_matches('\r')
        .to_string();
    let token = line_text
        .split_ascii_whitespace()
        .next()
        .unwrap_or("")
        .to_string();
    Tail {
        token,
        line,
        line_text,
    }
}

/// The least text worth a thread of its own: about half a millisecond of parsing.
const PIECE_BYTES: usize = 64 << 10;

/// Where each of at most `pieces` pieces of `data` starts: the first at 0, the others at the
/// first entity line from an equal share on (so each piece parses as a chunk would).
fn piece_starts(data: &[u8], pieces: usize) -> Vec<usize> {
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
            if starts_entity(&data[start..]) {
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

/// Parses one chunk into `state`, cut into at most `pieces` pieces at entity lines that are
/// parsed side by side (the reader asks for one per core, each at least [`PIECE_BYTES`]) and
/// appended in order. What is reported is what parsing the chunk whole reports: the first text
/// error in it, else the first parse error, else the same scene and warnings.
#[allow(clippy::too_many_arguments)]
fn parse_chunk_in_pieces(
    data: &[u8],
    offset: usize,
    first_line: usize,
    tail: Option<&Tail>,
    path: &Path,
    pieces: usize,
    state: &mut State,
) -> Result<(), LoadError> {
    let starts = piece_starts(data, pieces);
    if starts.len() == 1 {
        let text = text_of(data, path, offset)?;
        return parse_chunk(text, first_line, tail, path, state);
    }
    struct Piece<'a> {
        data: &'a [u8],
        start: usize,
        first_line: usize,
        tail: Option<Tail>,
    }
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
    let (first, rest) = if rayon::current_thread_index().is_some() {
        // On a thread pool (the command line's): its workers, not threads of their own.
        use rayon::prelude::*;
        rayon::join(
            || parse_piece(&pieces[0], state),
            || pieces[1..].par_iter().map(parse_own).collect::<Vec<_>>(),
        )
    } else {
        std::thread::scope(|scope| {
            let others: Vec<_> = pieces[1..]
                .iter()
                .map(|piece| scope.spawn(move || parse_own(piece)))
                .collect();
            let first = parse_piece(&pieces[0], state);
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
    };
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

fn parse_chunk(
    text: &str,
    first_line: usize,
    tail: Option<&Tail>,
    path: &Path,
    state: &mut State,
) -> Result<(), LoadError> {
    let mut p = Parser {
        lexer: Lexer::new(text, first_line, tail),
        path,
        warnings: Vec::new(),
    };
    let result = parse_entities(&mut p, state);
    state.warnings.append(&mut p.warnings);
    result
}

fn parse_entities(p: &mut Parser, state: &mut State) -> Result<(), LoadError> {
    while let Some(token) = p.lexer.next() {
        state.any_token = true;
        match token.text {
            "v" => {
                if state.view.is_some() {
                    p.warn(token.line, SECOND_VIEW.into());
                } else if state.first_view_line.is_none() {
                    state.first_view_line = Some(token.line);
                }
                state.view = Some(parse_view(p, token)?);
            }
            "b" => {
                state.background = Vec3::new(
                    p.number("background red")?,
                    p.number("background green")?,
                    p.number("background blue")?,
                );
                state.background_set = true;
                p.finish_line("background");
            }
            "l" => {
                let position = p.vector("light position")?;
                let color = if p.lexer.more_on_line() {
                    Some(Vec3::new(
                        p.number("light red")?,
                        p.number("light green")?,
                        p.number("light blue")?,
                    ))
                } else {
                    None
                };
                state.lights.push((position, color));
                p.finish_line("light");
            }
            "f" => {
                let color = Vec3::new(
                    p.number("fill red")?,
                    p.number("fill green")?,
                    p.number("fill blue")?,
                );
                let kd = p.number("fill Kd, the diffuse weight")?;
                let ks = p.number("fill Ks, the specular weight")?;
                let shine = p.number("fill Shine, the Phong exponent")?;
                let t = p.number("fill T, the transmittance")?;
                let ior = p.number("fill index of refraction")?;
                if t > 0.0 && ior <= 0.0 {
                    p.warn(
                        token.line,
                        format!("index of refraction {ior} is not positive; using 1"),
                    );
                }
                let material = Material::from_nff(color, kd, ks, shine, t, ior);
                if let Some(record) = &mut state.record {
                    record.push(Entity::Fill(material.clone()));
                }
                state.materials.push(material);
                state.current_material = (state.materials.len() - 1) as u32;
                p.finish_line("fill");
            }
            "s" => {
                let center = p.vector("sphere centre")?;
                let radius = p.number("sphere radius")?;
                if let Some(record) = &mut state.record {
                    record.push(Entity::Sphere { center, radius });
                }
                if radius == 0.0 {
                    p.warn(token.line, "sphere of radius 0 skipped".into());
                } else {
                    state.shapes.push(
                        Shape::Sphere(Sphere::new(center, radius)),
                        state.current_material,
                        state.primitive_number,
                    );
                }
                state.primitive_number += 1;
                p.finish_line("sphere");
            }
            "c" => {
                let base = p.vector("cone base")?;
                let base_radius = p.number("cone base radius")?;
                let apex = p.vector("cone apex")?;
                let apex_radius = p.number("cone apex radius")?;
                if let Some(record) = &mut state.record {
                    record.push(Entity::Cone {
                        base,
                        base_radius,
                        apex,
                        apex_radius,
                    });
                }
                if (base_radius < 0.0) != (apex_radius < 0.0)
                    && base_radius != 0.0
                    && apex_radius != 0.0
                {
                    p.warn(
                        token.line,
                        "cone radii of mixed sign: both are used by magnitude, seen from outside"
                            .into(),
                    );
                }
                match Cone::new(base, base_radius, apex, apex_radius) {
                    Some(cone) => state.shapes.push(
                        Shape::Cone(cone),
                        state.current_material,
                        state.primitive_number,
                    ),
                    None => p.warn(
                        token.line,
                        "degenerate cone (zero length or both radii 0) skipped".into(),
                    ),
                }
                state.primitive_number += 1;
                p.finish_line("cone");
            }
            "p" | "pp" => {
                let patch = token.text == "pp";
                let count = p.integer("the vertex count", 0, MAX_POLYGON_VERTICES as u64)? as usize;
                if count < 3 {
                    return Err(p.error(
                        Some(token),
                        format!("a polygon needs at least 3 vertices, this one declares {count}"),
                    ));
                }
                p.finish_line("vertex count");
                // On the stack for triangles and quads (nearly every polygon of a scene).
                let mut vertices = smallvec::SmallVec::<[Vec3; 4]>::with_capacity(count);
                let mut normals = smallvec::SmallVec::<[Vec3; 4]>::new();
                for i in 0..count {
                    vertices.push(p.vector_with(|| format!("vertex {} of {count}", i + 1))?);
                    if patch {
                        normals.push(
                            p.vector_with(|| format!("normal of vertex {} of {count}", i + 1))?,
                        );
                    }
                    p.finish_line("vertex");
                }
                if let Some(record) = &mut state.record {
                    record.push(Entity::Polygon {
                        vertices: vertices.to_vec(),
                        normals: normals.to_vec(),
                    });
                }
                add_polygon(
                    p,
                    &mut state.shapes,
                    token.line,
                    &vertices,
                    &normals,
                    state.current_material,
                    state.primitive_number,
                );
                state.primitive_number += 1;
            }
            other => {
                return Err(p.error(
                    Some(token),
                    format!("unknown entity '{other}': expected one of v, b, l, f, c, s, p, pp (or a number belonging to the entity before)"),
                ));
            }
        }
    }

    Ok(())
}

/// The scene from everything read.
fn finish(state: State, path: &Path) -> Result<Loaded, LoadError> {
    if !state.any_token {
        return Err(file_error(
            path,
            "empty file: expected an NFF scene (a 'v' view, lights and objects)".into(),
        ));
    }
    let Some(view) = state.view else {
        return Err(file_error(
            path,
            "no view: an NFF scene needs a 'v' entity (from, at, up, angle, hither, resolution)"
                .into(),
        ));
    };
    let camera = Camera::look_at_nff(view.from, view.at, view.up, view.angle).map_err(|e| {
        LoadError::At {
            location: Location {
                path: path.to_path_buf(),
                line: view.line,
                column: 1,
                text: "v".into(),
            },
            message: format!("invalid view: {e}"),
        }
    })?;
    let mut scene = Scene::new(camera, view.width, view.height);
    scene.background = state.background;
    let intensity = spd_intensity(state.lights.len());
    scene.ambient = Vec3::splat(intensity);
    scene.lights = state
        .lights
        .into_iter()
        // Opaque shadows and no falloff: the SPD protocol's lights.
        .map(|(position, color)| Light::point(position, color.unwrap_or(Vec3::splat(intensity))))
        .collect();
    scene.materials = state.materials;
    scene.shapes = state.shapes.shapes;
    scene.shape_material = state.shapes.materials;
    scene.shape_id = state.shapes.ids;
    Ok(Loaded {
        scene,
        warnings: state.warnings,
    })
}

fn parse_view(p: &mut Parser, v: Token) -> Result<View, LoadError> {
    let (mut from, mut at, mut up, mut angle, mut resolution) = (None, None, None, None, None);
    while let Some(t) = p.lexer.peek() {
        match t.text {
            "from" => {
                p.lexer.next();
                from = Some(p.vector("eye position")?);
            }
            "at" => {
                p.lexer.next();
                at = Some(p.vector("look-at point")?);
            }
            "up" => {
                p.lexer.next();
                up = Some(p.vector("up vector")?);
            }
            "angle" => {
                p.lexer.next();
                let token = p.lexer.peek();
                let a = p.number("field of view in degrees")?;
                if !(a > 0.0 && a < 180.0) {
                    return Err(p.error(
                        token,
                        format!("the view angle must be between 0 and 180 degrees, found {a}"),
                    ));
                }
                angle = Some(a);
            }
            "hither" => {
                p.lexer.next();
                p.number("hither distance")?;
            }
            "yon" => {
                p.lexer.next();
                p.number("yon distance")?;
            }
            "resolution" => {
                p.lexer.next();
                let token = p.lexer.peek();
                let w = p.integer("image width", 1, MAX_RESOLUTION as u64)? as u32;
                let h = p.integer("image height", 1, MAX_RESOLUTION as u64)? as u32;
                if w as u64 * h as u64 > MAX_PIXELS {
                    return Err(p.error(
                        token,
                        format!("resolution {w} x {h} is too large (at most {MAX_PIXELS} pixels)"),
                    ));
                }
                resolution = Some((w, h));
            }
            _ => break,
        }
        p.finish_line("view parameter");
    }
    let missing: Vec<&str> = [
        ("from", from.is_some()),
        ("at", at.is_some()),
        ("up", up.is_some()),
        ("angle", angle.is_some()),
        ("resolution", resolution.is_some()),
    ]
    .iter()
    .filter(|(_, present)| !present)
    .map(|(name, _)| *name)
    .collect();
    if !missing.is_empty() {
        let next = p.lexer.peek();
        return Err(p.error(
            next.or(Some(v)),
            format!(
                "incomplete view: expected {} (found {})",
                missing.join(", "),
                p.found(next)
            ),
        ));
    }
    let (from, at, up) = (
        from.unwrap_or_default(),
        at.unwrap_or_default(),
        up.unwrap_or_default(),
    );
    let (width, height) = resolution.unwrap_or((1, 1));
    Ok(View {
        from,
        at,
        up,
        angle: angle.unwrap_or(45.0),
        width,
        height,
        line: v.line,
    })
}

fn add_polygon(
    p: &mut Parser,
    shapes: &mut Shapes,
    line: usize,
    vertices: &[Vec3],
    normals: &[Vec3],
    material: u32,
    id: u32,
) {
    let what = match (vertices.len(), normals.is_empty()) {
        (3, _) => "degenerate triangle (no area) skipped",
        (_, false) => "degenerate polygonal patch (no area) skipped",
        _ => "degenerate polygon (no area) skipped",
    };
    let mut built = 0;
    polygon_shapes_into(vertices, normals, |shape| {
        shapes.push(shape, material, id);
        built += 1;
    });
    if built == 0 {
        p.warn(line, what.into());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const VIEW: &str = "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 64 48\n";

    fn parse_str(s: &str) -> Result<Loaded, LoadError> {
        parse(s.as_bytes(), Path::new("test.nff"))
    }

    fn error(s: &str) -> String {
        match parse_str(s) {
            Ok(_) => panic!("expected an error for {s:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn every_entity() {
        let text = format!(
            "# comment\r\nb 0.1 0.2 0.3\r\n{VIEW}l 1 2 3\nl 4 5 6 0.5 0.5 0.5\nf 1 0 0 0.8 0.2 10 0 1\n\n\
             s 0 0 0 1\nc 0 0 0 1 0 1 0 0.5\nc 0 0 0 1\n  0 2 0 1\np 3\n0 0 0\n1 0 0\n0 1 0\np 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n\
             pp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n"
        );
        let loaded = parse_str(&text).unwrap();
        let s = &loaded.scene;
        assert_eq!((s.width, s.height), (64, 48));
        assert_eq!(s.background, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(s.lights.len(), 2);
        let i = 2f32.sqrt() / 4.0;
        assert_eq!(
            s.lights[0],
            Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::splat(i))
        );
        assert_eq!(
            s.lights[1],
            Light::point(Vec3::new(4.0, 5.0, 6.0), Vec3::splat(0.5))
        );
        assert_eq!(s.ambient, Vec3::splat(i));
        let kinds: Vec<_> = s.shapes.iter().map(|s| s.kind()).collect();
        assert_eq!(
            kinds,
            ["sphere", "cone", "cone", "triangle", "polygon", "triangle"]
        );
        assert_eq!(s.shape_id, [0, 1, 2, 3, 4, 5]);
        assert!(s.shape_material.iter().all(|&m| m == 1));
        assert_eq!(s.materials[1].color, Vec3::X);
        assert!(matches!(&s.shapes[5], Shape::Triangle(t) if t.normals().is_some()));
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    }

    #[test]
    fn extra_fields_warn_and_degenerates_are_skipped() {
        let text = format!("{VIEW}l 1 2 3 1 1 1 9\nf 1 1 1 1 0 1 0 1 extra\ns 0 0 0 1\np 3\n0 0 0\n1 0 0\n2 0 0\ns 1 1 1 1\n");
        let loaded = parse_str(&text).unwrap();
        assert_eq!(loaded.warnings.len(), 3, "{:?}", loaded.warnings);
        assert_eq!(loaded.warnings[0].line, 8);
        assert!(loaded.warnings[2].message.contains("degenerate"));
        // The skipped polygon keeps its number: the last sphere is primitive 2.
        assert_eq!(loaded.scene.shape_id, [0, 2]);
    }

    #[test]
    fn errors_name_line_column_and_expectation() {
        let e = error(&format!("{VIEW}s 0 0 zero 1\n"));
        assert!(
            e.starts_with("test.nff:8:7: expected a number (sphere centre z), found 'zero'"),
            "{e}"
        );
        assert!(e.contains("s 0 0 zero 1") && e.contains("^"), "{e}");
        let e = error(&format!("{VIEW}x 1 2 3\n"));
        assert!(e.contains("test.nff:8:1: unknown entity 'x'"), "{e}");
        let e = error(&format!("{VIEW}p 4\n0 0 0\n1 0 0\n1 1 0\ns 0 0 0 1\n"));
        assert!(
            e.contains("test.nff:12:1: expected a number (vertex 4 of 4 x), found 's'"),
            "{e}"
        );
        let e = error(&format!("{VIEW}s 0 0 0\n"));
        assert!(
            e.contains("expected a number (sphere radius), found the end of the file"),
            "{e}"
        );
        let e = error(&format!("{VIEW}s 0 0 nan 1\n"));
        assert!(e.contains("expected a finite number"), "{e}");
        let e = error(&format!("{VIEW}s 0 0 inf 1\n"));
        assert!(e.contains("expected a finite number"), "{e}");
        let e = error(&format!("{VIEW}p 2\n0 0 0\n1 0 0\n"));
        assert!(e.contains("at least 3 vertices"), "{e}");
    }

    #[test]
    fn numbers_parsed_in_place_equal_the_token_parse() {
        // Every path: the in-place fast path, forms it leaves to the token parser (more digits,
        // big exponents), a comment or a carriage return right after a number, and a number
        // glued to a word, which is an error at the token's column as before.
        let fields = [
            "1",
            "-2.5",
            "+.5",
            "5.",
            "0.998559",
            "-2.55836e-17",
            "1e10",
            "1E+3",
            "16777217",
            "3.14159265358979",
            "1e-30",
            "123456789012345678901",
        ];
        let centres = |text: &str| -> Vec<Vec3> {
            let loaded = parse_str(text).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            loaded
                .scene
                .shapes
                .iter()
                .map(|s| match s {
                    Shape::Sphere(s) => s.center,
                    other => panic!("{other:?}"),
                })
                .collect()
        };
        for field in fields {
            let expected: f32 = field.parse().unwrap();
            for end in [" ", "\r", "#c"] {
                let text =
                    format!("{VIEW}s {field} 0 0 1\ns 0 {field}\n 0 2\ns 0 0 {field}{end}\n1\n");
                let got = centres(&text);
                assert_eq!(got.len(), 3, "{field:?}");
                assert_eq!(got[0].x.to_bits(), expected.to_bits(), "{field:?}");
                assert_eq!(got[1].y.to_bits(), expected.to_bits(), "{field:?}");
                assert_eq!(got[2].z.to_bits(), expected.to_bits(), "{field:?}{end:?}");
            }
        }
        let e = error(&format!("{VIEW}s 0 1.5x 0 1\n"));
        assert!(
            e.starts_with("test.nff:8:5: expected a number (sphere centre y), found '1.5x'"),
            "{e}"
        );
        let e = error(&format!("{VIEW}s 0 0 -\n"));
        assert!(
            e.contains("test.nff:8:7: expected a number (sphere centre z), found '-'"),
            "{e}"
        );
    }

    #[test]
    fn newlines_are_counted_in_blocks_and_the_rest() {
        for n in [0usize, 1, 63, 64, 65, 200, 1000] {
            let data: Vec<u8> = (0..n)
                .map(|i| if i % 3 == 0 { b'\n' } else { b'x' })
                .collect();
            let expected = data.iter().filter(|&&b| b == b'\n').count();
            assert_eq!(count_newlines(&data), expected, "{n}");
        }
        assert_eq!(count_newlines(&[b'\n'; 64]), 64);
    }

    #[test]
    fn bad_views() {
        let e = error("s 0 0 0 1\n");
        assert!(e.contains("no view"), "{e}");
        let e = error("v\nfrom 1 1 1\nat 1 1 1\nup 0 0 1\nangle 45\nhither 1\nresolution 10 10\n");
        assert!(
            e.contains("test.nff:1:1: invalid view: the eye position equals the look-at point"),
            "{e}"
        );
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nup 0 0 1\nangle 45\nhither 1\nresolution 10 10\n");
        assert!(e.contains("parallel"), "{e}");
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 0 10\n");
        assert!(
            e.contains("test.nff:7:12: image width must be between 1 and 65536, found 0"),
            "{e}"
        );
        let e =
            error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 100000 10\n");
        assert!(e.contains("image width must be between"), "{e}");
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution -5 10\n");
        assert!(
            e.contains("expected a whole number (image width), found '-5'"),
            "{e}"
        );
        let e = error(
            "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 60000 60000\n",
        );
        assert!(e.contains("too large"), "{e}");
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nangle 45\nresolution 10 10\ns 0 0 0 1\n");
        assert!(
            e.contains("incomplete view: expected up (found 's')"),
            "{e}"
        );
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 200\nresolution 10 10\n");
        assert!(
            e.contains("test.nff:5:7: the view angle must be between 0 and 180"),
            "{e}"
        );
    }

    fn summary(l: &Loaded) -> (Vec<String>, Vec<u32>, Vec<u32>, usize, Vec<Warning>) {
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
            assert!(piece_starts(text.as_bytes(), pieces).len() > 1 || pieces == 1);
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
        assert!(piece_starts(text.as_bytes(), 2).len() == 2);
        assert_eq!(
            loaded.scene.shapes.len(),
            2 * (2 * PIECE_BYTES / body.len() + 1)
        );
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

    #[test]
    fn empty_and_binary_files() {
        assert!(error("").contains("empty file"));
        assert!(error("# only a comment\n\n").contains("empty file"));
        let e = parse(b"v\x00\x01\x02", Path::new("bin.nff"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("bin.nff: not a text file"), "{e}");
        let e = parse(b"v \xff\xfe", Path::new("bin.nff"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("not a text file"), "{e}");
    }
}
