//! Where a Python scene came from (a scene file, or YAML text with its base directory) and how
//! it is loaded again at a frame: what pickling and the farm's workers rebuild a scene from.

use lucent::format::{self, LoadError, Loaded};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What a scene was loaded from.
#[derive(Clone)]
pub enum Source {
    /// A scene file, by absolute path.
    File(PathBuf),
    /// YAML text (from `from_yaml`, or the YAML written for `from_dict`), its relative paths
    /// taken from `base_dir`, and its name in messages.
    Text {
        text: String,
        base_dir: Option<PathBuf>,
        name: String,
    },
}

impl Source {
    /// The same source with its paths absolute, for another process to load.
    pub fn portable(&self) -> Source {
        match self {
            Source::File(path) => Source::File(absolute(path)),
            Source::Text {
                text,
                base_dir,
                name,
            } => Source::Text {
                text: text.clone(),
                base_dir: Some(absolute(base_dir.as_deref().unwrap_or(Path::new(".")))),
                name: name.clone(),
            },
        }
    }

    /// As a tuple for pickling: `("file", path)` or `("text", text, base_dir, name)`.
    pub fn to_tuple<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        match self {
            Source::File(path) => ("file", path.clone()).into_pyobject(py),
            Source::Text {
                text,
                base_dir,
                name,
            } => ("text", text.as_str(), base_dir.clone(), name.as_str()).into_pyobject(py),
        }
    }

    pub fn from_tuple(tuple: &Bound<'_, PyTuple>) -> PyResult<Source> {
        let kind: String = tuple.get_item(0)?.extract()?;
        match (kind.as_str(), tuple.len()) {
            ("file", 2) => Ok(Source::File(tuple.get_item(1)?.extract()?)),
            ("text", 4) => Ok(Source::Text {
                text: tuple.get_item(1)?.extract()?,
                base_dir: tuple.get_item(2)?.extract()?,
                name: tuple.get_item(3)?.extract()?,
            }),
            _ => Err(PyValueError::new_err(
                "a scene source is (\"file\", path) or (\"text\", text, base_dir, name)",
            )),
        }
    }
}

/// `path` made absolute against the current directory, so that another process (a farm worker
/// started elsewhere) finds the same file.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Loads a scene source at `frame` (None: a still), with its material names and its animation's
/// frame rate. Runs without the GIL.
pub fn load_source(
    source: &Source,
    frame: Option<u64>,
) -> Result<(Loaded, HashMap<String, u32>, f32), LoadError> {
    let (text, path) = match source {
        Source::File(path) => {
            let native = format::Format::detect(path).is_ok_and(|f| f == format::Format::Native);
            // The other formats (and files that cannot be read, for the loader's own message)
            // go through format::load; they have no animation.
            match std::fs::read_to_string(path) {
                Ok(text) if native => (text, path.clone()),
                _ if frame.is_some_and(|f| f > 0) => {
                    return Err(LoadError::File {
                        path: path.clone(),
                        message: "frames other than 0 need a native scene (.yaml, .yml or .json): the other formats have no animation".into(),
                    })
                }
                _ => return format::load(path).map(|loaded| (loaded, HashMap::new(), 24.0)),
            }
        }
        Source::Text {
            text,
            base_dir,
            name,
        } => (
            text.clone(),
            base_dir
                .as_ref()
                .map_or_else(|| PathBuf::from(name), |dir| dir.join(name)),
        ),
    };
    let parsed = format::native::parse_text(&text, &path)?;
    let fps = parsed.fps();
    let (loaded, names) = parsed.frame_with_material_names(frame.unwrap_or(0))?;
    Ok((loaded, names, fps))
}
