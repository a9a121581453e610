//! Tachyon's scene language (`.dat`, as VMD's Tachyon export writes it), optionally gzipped: a
//! keyword-driven text format, keywords in any case, `#` comments.
//!
//! | block | syntax |
//! | --- | --- |
//! | header | `BEGIN_SCENE RESOLUTION w h` ... `END_SCENE` |
//! | shading | `SHADER_MODE FULL\|MEDIUM\|LOW\|LOWEST [options] END_SHADER_MODE` |
//! | camera | `CAMERA [PROJECTION PERSPECTIVE\|ORTHOGRAPHIC\|PERSPECTIVE_DOF FOCALLENGTH f APERTURE a] ZOOM z ASPECTRATIO a ANTIALIASING n RAYDEPTH d CENTER .. VIEWDIR .. UPDIR .. END_CAMERA` |
//! | lights | `LIGHT CENTER .. RAD r [ATTENUATION ..] COLOR ..`, `DIRECTIONAL_LIGHT DIRECTION .. COLOR ..`, `SPOTLIGHT ..` |
//! | backdrop | `BACKGROUND r g b`, `BACKGROUND_GRADIENT SKY_SPHERE ..`, `FOG LINEAR\|EXP\|EXP2 ..` |
//! | textures | `TEXDEF name body`, `TEXALIAS name other`, an object's `TEXTURE body` or name |
//! | objects | `SPHERE`, `FCYLINDER`, `CYLINDER`, `RING`, `PLANE`, `TRI`, `STRI`, `VCSTRI`, `VERTEXARRAY` |
//! | files | `INCLUDE file` (relative to the including file) |
//!
//! docs/formats.md lists the subset and every difference from Tachyon's rendering. The reader's
//! parts, one file each: `fields` reads keywords and numbers from the words of the text readers'
//! tokenizer ([`crate::format::text::lexer`]), `parser` is the grammar of objects and textures,
//! `settings` that of CAMERA, SHADER_MODE and FOG, `build` maps camera, lights and textures onto
//! lucent's and builds the scene, `stream` reads a file in chunks on a second thread, `pieces`
//! parses each chunk in pieces side by side, `convert` writes native YAML.

mod build;
mod convert;
mod fields;
mod parser;
mod pieces;
mod settings;
mod stream;

pub use build::{camera, CameraSpec, ProjectionKind, Texture};
pub use parser::MAX_RESOLUTION;

use super::{LoadError, Loaded, Location, Warning};
use build::{finish, State};
use parser::Context;
use std::path::{Path, PathBuf};

/// Bytes read from the input at a time; each chunk is cut before the last object line in it.
pub const CHUNK_BYTES: usize = 4 << 20;

/// Includes nest at most this deep (a file including itself stops here).
const MAX_INCLUDE_DEPTH: usize = 16;

/// Loads a Tachyon scene file, plain or gzipped, streaming it.
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    let mut state = State::new();
    let context = Context {
        path,
        depth: 0,
        piece: None,
    };
    stream::read_into(super::open(path)?, &mut state, &context, CHUNK_BYTES, None)?;
    finish(state, path)
}

/// Parses Tachyon text held in memory. `path` names the file in messages and anchors INCLUDEs.
pub fn parse(data: &[u8], path: &Path) -> Result<Loaded, LoadError> {
    let mut state = State::new();
    let context = Context {
        path,
        depth: 0,
        piece: None,
    };
    stream::read_into(data, &mut state, &context, CHUNK_BYTES, None)?;
    finish(state, path)
}

/// [`parse`] with chunks of `chunk_bytes` parsed in `pieces` pieces each (tests).
#[cfg(test)]
fn parse_in_pieces(
    data: &[u8],
    path: &Path,
    chunk_bytes: usize,
    pieces: usize,
) -> Result<Loaded, LoadError> {
    let mut state = State::new();
    let context = Context {
        path,
        depth: 0,
        piece: None,
    };
    stream::read_into(data, &mut state, &context, chunk_bytes, Some(pieces))?;
    finish(state, path)
}

/// The file as native YAML text, with the reader's warnings (`lucent convert`).
pub fn to_native(path: &Path) -> Result<(String, Vec<Warning>), LoadError> {
    let loaded = load(path)?;
    Ok((convert::native(&loaded.scene, path), loaded.warnings))
}

/// Reads `name` (relative to the including file's directory, else as given) into `state`.
fn include(name: &str, state: &mut State, context: &Context) -> Result<(), LoadError> {
    let beside: PathBuf = context
        .path
        .parent()
        .map_or_else(|| PathBuf::from(name), |dir| dir.join(name));
    let path = if beside.exists() {
        beside
    } else {
        PathBuf::from(name)
    };
    if context.depth >= MAX_INCLUDE_DEPTH {
        return Err(LoadError::File {
            path,
            message: format!(
                "includes nest deeper than {MAX_INCLUDE_DEPTH} (a file including itself?)"
            ),
        });
    }
    let inner = Context {
        path: &path,
        depth: context.depth + 1,
        piece: None,
    };
    stream::read_into(super::open(&path)?, state, &inner, CHUNK_BYTES, None)
}
