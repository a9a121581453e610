//! Scene file readers. [`Format`] is their registry; [`load`] picks the reader from the file's
//! magic bytes or its name: the native format, NFF, Mitsuba 3 XML, glTF 2.0, Tachyon and PLY
//! (docs/formats.md). OBJ and PLY meshes are also read for the scene formats.

pub mod framing;
pub mod gltf;
pub mod mitsuba;
pub mod native;
pub mod nff;
pub mod number;
pub mod obj;
pub mod ply;
pub mod tachyon;
mod text;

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
    /// `file:line: warning: message`; line 0 means the warning has no line (a glTF warning
    /// names its JSON path in the message instead): `file: warning: message`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            return write!(f, "{}: warning: {}", self.path.display(), self.message);
        }
        write!(
            f,
            "{}:{}: warning: {}",
            self.path.display(),
            self.line,
            self.message
        )
    }
}

/// Choices a reader takes besides the file: [`load_with`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// The camera to render through, for formats with several (glTF's `cameras[N]`); None is
    /// the file's first.
    pub camera: Option<usize>,
}

pub struct Loaded {
    pub scene: Scene,
    pub warnings: Vec<Warning>,
}

/// Opens a file for reading, decompressing gzip (recognised by its magic bytes) on the fly.
pub fn open(path: &Path) -> Result<Box<dyn std::io::Read + Send>, LoadError> {
    crate::dependencies::note(path);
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
    crate::dependencies::note(path);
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

/// A plain (not gzipped) file of at most [`nff::WHOLE_FILE_BYTES`], read whole: streaming it
/// would only add a reader thread (about 0.1 ms to start) and a copy, with little reading to
/// overlap.
/// `None` for anything else, errors included (the stream reports them).
fn read_small_plain(path: &Path) -> Option<Vec<u8>> {
    let meta = std::fs::metadata(path).ok()?;
    if !meta.is_file() || meta.len() > nff::WHOLE_FILE_BYTES as u64 {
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
        } else if starts_tachyon(trimmed) {
            Some(Format::Tachyon)
        } else {
            None
        }
    }

    /// The format of a file: its content where that is certain (magic bytes), else its name.
    pub fn detect(path: &Path) -> Result<Format, LoadError> {
        use std::io::Read;
        let mut head = [0u8; 512];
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
        self.load_with(path, &LoadOptions::default())
    }

    /// Reads a file of this format as a scene with `options`; a camera is chosen only in
    /// formats that have several (glTF), elsewhere asking for one is an error.
    pub fn load_with(self, path: &Path, options: &LoadOptions) -> Result<Loaded, LoadError> {
        if options.camera.is_some() && self != Format::Gltf {
            return Err(LoadError::File {
                path: path.to_path_buf(),
                message: format!(
                    "a camera number is only chosen in glTF scenes, not in {} files",
                    self.name()
                ),
            });
        }
        crate::dependencies::note(path);
        match self {
            Format::Native => native::load(path),
            Format::Nff => match read_small_plain(path) {
                Some(data) => nff::parse_in_memory(&data, path),
                None => nff::parse_stream(open(path)?, path),
            },
            Format::Mitsuba => mitsuba::load(path),
            Format::Ply => ply::load_scene(path),
            Format::Gltf => gltf::load_with(path, options),
            Format::Tachyon => tachyon::load(path),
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
            Format::Gltf => gltf::to_native(path),
            Format::Tachyon => tachyon::to_native(path),
        }
    }
}

/// Tachyon keywords are case-blind and VMD starts its files with `#` comment lines: the first
/// word after them is `BEGIN_SCENE` (`Begin_Scene` as VMD writes it).
fn starts_tachyon(mut text: &[u8]) -> bool {
    while let Some(rest) = text.strip_prefix(b"#") {
        match rest.iter().position(|&b| b == b'\n') {
            Some(end) => text = rest[end + 1..].trim_ascii_start(),
            None => return false,
        }
    }
    text.len() >= 11 && text[..11].eq_ignore_ascii_case(b"BEGIN_SCENE")
}

/// Loads a scene file of any supported format ([`Format::detect`]).
pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    Format::detect(path)?.load(path)
}

/// Loads a scene file of any supported format with `options`.
pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Loaded, LoadError> {
    Format::detect(path)?.load_with(path, options)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn magic_bytes_name_the_formats_that_have_them() {
        assert_eq!(Format::from_content(b"glTF\x02\0\0\0"), Some(Format::Gltf));
        assert_eq!(
            Format::from_content(b"ply\nformat ascii 1.0\n"),
            Some(Format::Ply)
        );
        assert_eq!(
            Format::from_content(b"ply\r\nformat binary_little_endian 1.0"),
            Some(Format::Ply)
        );
        assert_eq!(
            Format::from_content(b"\xef\xbb\xbf<?xml version=\"1.0\"?>"),
            Some(Format::Mitsuba)
        );
        assert_eq!(
            Format::from_content(b"  \n<scene version=\"3.0.0\">"),
            Some(Format::Mitsuba)
        );
        assert_eq!(
            Format::from_content(b"\nBEGIN_SCENE\n RESOLUTION 10 10"),
            Some(Format::Tachyon)
        );
        assert_eq!(
            Format::from_content(
                b"# \n# Molecular graphics exported from VMD 1.9.3\n#\nBegin_Scene\n"
            ),
            Some(Format::Tachyon)
        );
        assert_eq!(Format::from_content(b"# a comment only"), None);
        // Text formats without a signature are told by their names.
        assert_eq!(Format::from_content(b"camera: {}"), None);
        assert_eq!(Format::from_content(b"v 0 0 0\nb 0 0 0"), None);
        // "plywood" is not a PLY header.
        assert_eq!(Format::from_content(b"plywood: 1"), None);
    }

    #[test]
    fn names_pick_the_format_case_blind() {
        let name = |n: &str| Format::from_name(Path::new(n));
        assert_eq!(name("a/b/Scene.YAML"), Some(Format::Native));
        assert_eq!(name("x.json"), Some(Format::Native));
        assert_eq!(name("balls.nff.gz"), Some(Format::Nff));
        assert_eq!(name("cbox.xml"), Some(Format::Mitsuba));
        assert_eq!(name("model.glb"), Some(Format::Gltf));
        assert_eq!(name("mol.dat.gz"), Some(Format::Tachyon));
        assert_eq!(name("bunny.ply"), Some(Format::Ply));
        assert_eq!(name("notes.txt"), None);
        assert_eq!(name("ply"), None);
    }

    #[test]
    fn content_wins_over_the_name_and_unknown_files_list_every_format() {
        let dir = std::env::temp_dir().join(format!("lucent-detect-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A PLY file saved as .dat is read as PLY.
        let misnamed = dir.join("mesh.dat");
        std::fs::write(&misnamed, b"ply\nformat ascii 1.0\n").unwrap();
        assert_eq!(Format::detect(&misnamed).unwrap(), Format::Ply);
        let unknown = dir.join("notes.txt");
        std::fs::write(&unknown, b"hello").unwrap();
        let message = Format::detect(&unknown).unwrap_err().to_string();
        for format in Format::ALL {
            for extension in format.extensions() {
                assert!(message.contains(extension), "{message}");
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
