//! The Python exceptions of the module: `SceneError` for a problem in a scene (file or dict),
//! carrying its place, and the exception each render error becomes (a refused setting is a
//! `ValueError`, a stopped render a `KeyboardInterrupt`).

use crate::dict;
use lucent::format::LoadError;
use lucent::limits::LimitError;
use lucent::render::RenderError;
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    lucent,
    SceneError,
    pyo3::exceptions::PyValueError,
    "A problem in a scene (file or dict): the message names file:line:column and quotes the line. \
     Attributes: `file`, `line`, `column` (None where the problem has no place, such as a \
     missing file), `message` (the text without the place) and, for `Scene.from_dict`, `key`: \
     the place in the dict (`objects[2].sphere.radius`), also named in the text."
);

/// A scene loading error as a `SceneError` carrying its place.
pub fn scene_error(py: Python<'_>, error: LoadError) -> PyErr {
    scene_error_in_dict(py, error, &[])
}

/// As [`scene_error`]; for an error in the YAML written for a dict (`keys` from
/// `dict::to_yaml_with_keys`), the message and the `key` attribute also name the place in the
/// dict (`objects[2].sphere.radius`).
pub fn scene_error_in_dict(py: Python<'_>, error: LoadError, keys: &[(usize, String)]) -> PyErr {
    let key = match &error {
        LoadError::At { location, .. } if location.path.ends_with("<dict>") => {
            dict::key_at(keys, location.line).map(str::to_string)
        }
        _ => None,
    };
    let (file, line, column, message) = match &error {
        LoadError::File { path, message } => (path.clone(), None, None, message.clone()),
        LoadError::At { location, message } => (
            location.path.clone(),
            Some(location.line),
            Some(location.column),
            message.clone(),
        ),
    };
    let text = match &key {
        // "<dict>:12:7 (objects[2].sphere.radius): expected ..."
        Some(key) => match error.to_string().split_once(": ") {
            Some((place, rest)) => format!("{place} ({key}): {rest}"),
            None => error.to_string(),
        },
        None => error.to_string(),
    };
    let err = SceneError::new_err(text);
    let value = err.value(py);
    let _ = value.setattr("key", key);
    let file = file.display().to_string();
    // Setting attributes on a fresh exception object cannot fail in practice.
    let _ = value.setattr("file", file);
    let _ = value.setattr("line", line);
    let _ = value.setattr("column", column);
    let _ = value.setattr("message", message);
    err
}

/// The exception a render error raises: settings the caller can fix (a zero size, a region
/// outside the image, too many pixels) are a `ValueError`, a cancelled render a
/// `KeyboardInterrupt`, and what the machine refused (threads, memory, the depth limit) a
/// `RuntimeError`.
pub fn render_error(error: RenderError) -> PyErr {
    match error {
        RenderError::Settings(_) | RenderError::Limit(LimitError::Pixels { .. }) => {
            PyValueError::new_err(error.to_string())
        }
        RenderError::Cancelled => PyKeyboardInterrupt::new_err(error.to_string()),
        RenderError::Threads(_) | RenderError::Limit(_) => {
            PyRuntimeError::new_err(error.to_string())
        }
    }
}
