//! Scene file readers. [`load`] picks the reader from the file name: the native format
//! (`.yaml`, `.yml`, `.json`), NFF (`.nff`, `.nff.gz`),
//! Mitsuba 3 XML (`.xml`, [`mitsuba`]); OBJ and PLY meshes are read for the scene formats.

pub mod mitsuba;
pub mod native;
pub mod nff;
pub mod number;
pub mod obj;
pub mod ply;

use crate::io::io_message;
use crate::scene::Scene;
use std::fmt;
use std::path::{Path, PathBuf};

/// A problem in a scene file: where it is, what was expected, and the offending line.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    pub path: PathBuf,
    pub line: usize,
    pub column: usize,
    pub text: String,
}

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: {message}")]
    File { path: PathBuf, message: String },
    #[error("{}", format_at(.location, .message))]
    At { location: Location, message: String },
}

fn format_at(location: &Location, message: &str) -> String {
    let mut s = format!(
        "{}:{}:{}: {}",
        location.path.display(),
        location.line,
        location.column,
        message
    );
    if !location.text.is_empty() {
        let gutter = location.line.to_string();
        s.push_str(&format!(
            "\n {gutter} | {}\n {} | {}^",
            location.text,
            " ".repeat(gutter.len()),
            " ".repeat(location.column.saturating_sub(1))
        ));
    }
    s
}

/// A warning about input that was read but not used as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    pub path: PathBuf,
    pub line: usize,
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}: warning: {}",
            self.path.display(),
            self.line,
            self.message
        )
    }
}

pub struct Loaded {
    pub scene: Scene,
    pub warnings: Vec<Warning>,
}

/// Opens a file for reading, decompressing gzip (recognised by its magic bytes) on the fly.
pub fn open(path: &Path) -> Result<Box<dyn std::io::Read + Send>, LoadError> {
    use std::io::{BufRead, BufReader};
    let file = std::fs::File::open(path).map_err(|e| LoadError::File {
        path: path.to_path_buf(),
        message: io_message(&e),
    })?;
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        return Err(LoadError::File {
            path: path.to_path_buf(),
            message: "is a directory, expected a scene file".into(),
        });
    }
    let mut reader = BufReader::with_capacity(1 << 20, file);
    let magic = reader.fill_buf().map_err(|e| LoadError::File {
        path: path.to_path_buf(),
        message: io_message(&e),
    })?;
    if magic.starts_with(&[0x1f, 0x8b]) {
        return Ok(Box::new(Gzip(flate2::bufread::MultiGzDecoder::new(reader))));
    }
    Ok(Box::new(reader))
}

/// A gzip stream whose read errors say that the gzip data is bad.
struct Gzip<R>(R);

impl<R: std::io::Read> std::io::Read for Gzip<R> {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        self.0
            .read(buffer)
            .map_err(|e| std::io::Error::new(e.kind(), format!("corrupt gzip data: {e}")))
    }
}

/// Reads a whole file, decompressing gzip transparently.
pub fn read_file(path: &Path) -> Result<Vec<u8>, LoadError> {
    let raw = std::fs::read(path).map_err(|e| LoadError::File {
        path: path.to_path_buf(),
        message: io_message(&e),
    })?;
    if raw.starts_with(&[0x1f, 0x8b]) {
        use std::io::Read;
        // The gzip trailer holds the uncompressed size (mod 2^32): allocate once.
        let hint = raw.len().checked_sub(4).map_or(0, |i| {
            u32::from_le_bytes([raw[i], raw[i + 1], raw[i + 2], raw[i + 3]]) as usize
        });
        let mut out = Vec::with_capacity(hint.max(raw.len()).min(1 << 32) + 1);
        flate2::read::MultiGzDecoder::new(&raw[..])
            .read_to_end(&mut out)
            .map_err(|e| LoadError::File {
                path: path.to_path_buf(),
                message: format!("corrupt gzip data: {e}"),
            })?;
        return Ok(out);
    }
    Ok(raw)
}

/// A plain (not gzipped) file of at most one stream chunk, read whole: streaming it would
/// only add a reader thread (about 0.1 ms to start) and a copy, with no reading to overlap.
/// `None` for anything else, errors included (the stream reports them).
fn read_small_plain(path: &Path) -> Option<Vec<u8>> {
    let meta = std::fs::metadata(path).ok()?;
    if !meta.is_file() || meta.len() > nff::CHUNK_BYTES as u64 {
        return None;
    }
    let data = std::fs::read(path).ok()?;
    (!data.starts_with(&[0x1f, 0x8b])).then_some(data)
}

/// Loads a scene file of any supported format.
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if name.ends_with(".nff") || name.ends_with(".nff.gz") {
        if let Some(data) = read_small_plain(path) {
            return nff::parse_in_memory(&data, path);
        }
        return nff::parse_stream(open(path)?, path);
    }
    if name.ends_with(".yaml") || name.ends_with(".yml") || name.ends_with(".json") {
        return native::load(path);
    }
    if name.ends_with(".xml") {
        return mitsuba::load(path);
    }
    Err(LoadError::File {
        path: path.to_path_buf(),
        message: "unknown scene format: expected a .yaml, .yml or .json (native) a .nff or .nff.gz file, or a Mitsuba 3 .xml scene".into(),
    })
}

/// The built-in demo scene, embedded in the binary so `lucent render` works with no file.
pub const DEMO: &str = include_str!("../../../../scenes/demo.yaml");

pub fn demo() -> Result<Loaded, LoadError> {
    native::load_text(DEMO, Path::new("<demo>"))
}
