//! Scene file readers. [`Format`] is their registry; [`load`] picks the reader from the file's
//! magic bytes or its name: the native format, NFF, Mitsuba 3 XML, glTF 2.0, Tachyon and PLY
//! (docs/formats.md). OBJ and PLY meshes are also read for the scene formats.

pub mod framing;
pub mod mitsuba;
pub mod native;
pub mod nff;
pub mod number;
pub mod obj;
pub mod ply;
pub mod tachyon;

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

/// The scene formats lucent reads: the one registry of their names, extensions and magic bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// lucent's own YAML or JSON (docs/scene-format.md).
    Native,
    /// Neutral File Format, the SPD's (docs/nff.md), optionally gzipped.
    Nff,
    /// Mitsuba 3 XML (docs/mitsuba.md).
    Mitsuba,
    /// glTF 2.0, JSON `.gltf` or binary `.glb`.
    Gltf,
    /// Tachyon's scene language, as VMD writes it (`.dat`), optionally gzipped.
    Tachyon,
    /// A PLY mesh rendered on its own, framed and lit by default.
    Ply,
}

impl Format {
    /// Every format, in the order messages list them.
    pub const ALL: [Format; 6] = [
        Format::Native,
        Format::Nff,
        Format::Mitsuba,
        Format::Gltf,
        Format::Tachyon,
        Format::Ply,
    ];

    /// The name messages use.
    pub fn name(self) -> &'static str {
        match self {
            Format::Native => "native YAML/JSON",
            Format::Nff => "NFF",
            Format::Mitsuba => "Mitsuba 3 XML",
            Format::Gltf => "glTF 2.0",
            Format::Tachyon => "Tachyon",
            Format::Ply => "PLY",
        }
    }

    /// File name endings, lower case; a trailing `.gz` is accepted where the reader streams gzip.
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Format::Native => &[".yaml", ".yml", ".json"],
            Format::Nff => &[".nff", ".nff.gz"],
            Format::Mitsuba => &[".xml"],
            Format::Gltf => &[".gltf", ".glb"],
            Format::Tachyon => &[".dat", ".dat.gz", ".tachyon"],
            Format::Ply => &[".ply", ".ply.gz"],
        }
    }

    /// The format a file name says, by its ending.
    pub fn from_name(path: &Path) -> Option<Format> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        Format::ALL
            .into_iter()
            .find(|f| f.extensions().iter().any(|e| name.ends_with(e)))
    }

    /// The format the first bytes of a file say, where a format has magic bytes: `glTF` for a
    /// binary glTF, `ply` for PLY, `<?xml` or `<scene` for Mitsuba.
    pub fn from_content(head: &[u8]) -> Option<Format> {
        let text = head.strip_prefix(b"\xef\xbb\xbf").unwrap_or(head);
        let trimmed = text.trim_ascii_start();
        if head.starts_with(b"glTF") {
            Some(Format::Gltf)
        } else if text.starts_with(b"ply\n") || text.starts_with(b"ply\r\n") {
            Some(Format::Ply)
        } else if trimmed.starts_with(b"<?xml") || trimmed.starts_with(b"<scene") {
            Some(Format::Mitsuba)
        } else if trimmed.starts_with(b"BEGIN_SCENE") {
            Some(Format::Tachyon)
        } else {
            None
        }
    }

    /// The format of a file: its content where that is certain (magic bytes), else its name.
    pub fn detect(path: &Path) -> Result<Format, LoadError> {
        use std::io::Read;
        let mut head = [0u8; 64];
        let mut length = 0;
        if let Ok(mut file) = std::fs::File::open(path) {
            while length < head.len() {
                match file.read(&mut head[length..]) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => length += n,
                }
            }
        }
        Format::from_content(&head[..length])
            .or_else(|| Format::from_name(path))
            .ok_or_else(|| LoadError::File {
                path: path.to_path_buf(),
                message: format!("unknown scene format: expected {}", Format::expected()),
            })
    }

    /// "a .yaml, .yml or .json file (native YAML/JSON), ..." for messages.
    fn expected() -> String {
        let each: Vec<String> = Format::ALL
            .iter()
            .map(|f| format!("{} ({})", f.extensions().join(", "), f.name()))
            .collect();
        format!("a scene file ending in one of {}", each.join("; "))
    }

    /// Reads a file of this format as a scene.
    pub fn load(self, path: &Path) -> Result<Loaded, LoadError> {
        match self {
            Format::Native => native::load(path),
            Format::Nff => match read_small_plain(path) {
                Some(data) => nff::parse_in_memory(&data, path),
                None => nff::parse_stream(open(path)?, path),
            },
            Format::Mitsuba => mitsuba::load(path),
            Format::Ply => ply::load_scene(path),
            Format::Tachyon => tachyon::load(path),
            Format::Gltf => Err(self.not_read(path)),
        }
    }

    /// The file as native YAML text (`lucent convert`), with the reader's warnings.
    pub fn to_native(self, path: &Path) -> Result<(String, Vec<Warning>), LoadError> {
        match self {
            Format::Native => Err(LoadError::File {
                path: path.to_path_buf(),
                message: "is already a native scene: convert reads the other formats".into(),
            }),
            Format::Nff => native::nff_to_native(path),
            Format::Mitsuba => mitsuba::to_native(path),
            Format::Ply => ply::scene_to_native(path),
            Format::Tachyon => tachyon::to_native(path),
            Format::Gltf => Err(self.not_read(path)),
        }
    }

    fn not_read(self, path: &Path) -> LoadError {
        LoadError::File {
            path: path.to_path_buf(),
            message: format!("{} scenes are not read by this build", self.name()),
        }
    }
}

/// Loads a scene file of any supported format ([`Format::detect`]).
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    Format::detect(path)?.load(path)
}

/// A scene file of any format other than the native one as native YAML text.
pub fn to_native(path: &Path) -> Result<(String, Vec<Warning>), LoadError> {
    Format::detect(path)?.to_native(path)
}

/// The built-in demo scene, embedded in the binary so `lucent render` works with no file.
pub const DEMO: &str = include_str!("../../../../scenes/demo.yaml");

pub fn demo() -> Result<Loaded, LoadError> {
    native::load_text(DEMO, Path::new("<demo>"))
}
