//! Python values (dicts, lists, numbers, strings, numpy arrays and scalars) written out as YAML
//! text in the native scene format, so that `Scene.from_dict` goes through the scene loader and
//! gets its validation and messages. The text has one key per line (lists of numbers on one
//! line), so a message quoting a line shows the offending key.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::fmt::Write as _;

/// YAML text of a dict.
pub fn to_yaml(value: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(to_yaml_with_keys(value)?.0)
}

/// YAML text of a dict, and the key path (`objects[2].sphere.radius`) of each line that starts
/// a key or list item, by line number from 1: a message about a line of the text can name the
/// place in the dict.
pub fn to_yaml_with_keys(value: &Bound<'_, PyAny>) -> PyResult<(String, Vec<(usize, String)>)> {
    let mut out = String::new();
    let mut marks = Vec::new();
    write_value(value, 0, &mut out, "", &mut marks)?;
    out.push('\n');
    // Byte offsets to line numbers, in one pass (marks are in text order).
    let mut keys = Vec::with_capacity(marks.len());
    let (mut line, mut scanned) = (1, 0);
    for (offset, path) in marks {
        line += out.as_bytes()[scanned..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        scanned = offset;
        keys.push((line, path));
    }
    Ok((out, keys))
}

/// The key path of `line` of [`to_yaml_with_keys`]'s text: that of the last key or item that
/// starts on or before it.
pub fn key_at(keys: &[(usize, String)], line: usize) -> Option<&str> {
    keys.iter()
        .take_while(|(l, _)| *l <= line)
        .last()
        .map(|(_, path)| path.as_str())
        .filter(|path| !path.is_empty())
}

/// Marks written into `inner` moved to where `inner` lands at the end of `out`.
fn append(
    out: &mut String,
    marks: &mut Vec<(usize, String)>,
    inner: String,
    inner_marks: Vec<(usize, String)>,
) {
    let base = out.len();
    marks.extend(inner_marks.into_iter().map(|(o, p)| (o + base, p)));
    out.push_str(&inner);
}

/// A numpy array or scalar as plain Python values (`tolist()`), else None.
fn plain<'py>(value: &Bound<'py, PyAny>) -> PyResult<Option<Bound<'py, PyAny>>> {
    let numpy_type = value
        .get_type()
        .module()
        .map(|m| m.to_string().starts_with("numpy"))
        .unwrap_or(false);
    if numpy_type && value.hasattr("tolist")? {
        return Ok(Some(value.call_method0("tolist")?));
    }
    Ok(None)
}

/// A scalar's YAML text, or None for containers.
fn scalar(value: &Bound<'_, PyAny>, at: &str) -> PyResult<Option<String>> {
    if value.is_none() {
        return Ok(Some("null".into()));
    }
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(Some(if b.is_true() { "true" } else { "false" }.into()));
    }
    if value.cast::<PyInt>().is_ok() {
        return Ok(Some(value.str()?.to_string()));
    }
    if let Ok(f) = value.cast::<PyFloat>() {
        let v = f.value();
        return Ok(Some(if v.is_nan() {
            ".nan".into()
        } else if v.is_infinite() {
            if v > 0.0 { ".inf" } else { "-.inf" }.into()
        } else {
            // Debug prints the shortest text that reads back as the same f64.
            format!("{v:?}")
        }));
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(Some(quote(s.to_str()?)));
    }
    if value.cast::<PyDict>().is_ok()
        || value.cast::<PyList>().is_ok()
        || value.cast::<PyTuple>().is_ok()
    {
        return Ok(None);
    }
    Err(PyValueError::new_err(format!(
        "{}: cannot use a {} in a scene (expected dicts, lists, numbers, strings, booleans or numpy arrays)",
        if at.is_empty() { "the scene" } else { at },
        value.get_type().name()?
    )))
}

/// A double-quoted YAML string (JSON escapes are valid YAML escapes).
fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn items<'py>(value: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyAny>>> {
    value.try_iter()?.collect()
}

/// Writes `value` in flow style where it is a scalar or a list of scalars, else block style
/// indented by `indent`.
fn write_value(
    value: &Bound<'_, PyAny>,
    indent: usize,
    out: &mut String,
    at: &str,
    marks: &mut Vec<(usize, String)>,
) -> PyResult<()> {
    if let Some(list) = plain(value)? {
        return write_value(&list, indent, out, at, marks);
    }
    if let Some(text) = scalar(value, at)? {
        out.push_str(&text);
        return Ok(());
    }
    let pad = " ".repeat(indent);
    if let Ok(dict) = value.cast::<PyDict>() {
        if dict.is_empty() {
            out.push_str("{}");
            return Ok(());
        }
        for (i, (key, item)) in dict.iter().enumerate() {
            let key: String = key
                .extract()
                .map_err(|_| PyValueError::new_err(format!("{at}: dict keys must be strings")))?;
            if i > 0 || !out.is_empty() {
                out.push('\n');
                out.push_str(&pad);
            }
            let path = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            marks.push((out.len(), path.clone()));
            out.push_str(&quote(&key));
            out.push(':');
            write_nested(&item, indent, out, &path, marks)?;
        }
        return Ok(());
    }
    let list = items(value)?;
    if list.is_empty() {
        out.push_str("[]");
        return Ok(());
    }
    // Vectors and colours stay on one line: `[0, 0, 1]`.
    let mut flat = Vec::with_capacity(list.len());
    for (i, item) in list.iter().enumerate() {
        let item = plain(item)?.unwrap_or_else(|| item.clone());
        match scalar(&item, &format!("{at}[{i}]"))? {
            Some(text) => flat.push(text),
            None => break,
        }
    }
    if flat.len() == list.len() {
        out.push('[');
        out.push_str(&flat.join(", "));
        out.push(']');
        return Ok(());
    }
    for (i, item) in list.iter().enumerate() {
        if i > 0 || !out.is_empty() {
            out.push('\n');
            out.push_str(&pad);
        }
        let path = format!("{at}[{i}]");
        marks.push((out.len(), path.clone()));
        out.push_str("- ");
        let item = plain(item)?.unwrap_or_else(|| item.clone());
        if scalar(&item, &path)?.is_some() || is_flat_list(&item)? {
            write_value(&item, indent + 2, out, &path, marks)?;
        } else if item.cast::<PyDict>().is_ok() {
            // The first key on the dash's line, the others under it.
            let (mut inner, mut inner_marks) = (String::new(), Vec::new());
            write_value(&item, indent + 2, &mut inner, &path, &mut inner_marks)?;
            append(out, marks, inner, inner_marks);
        } else {
            write_value(&item, indent + 2, out, &path, marks)?;
        }
    }
    Ok(())
}

fn is_flat_list(value: &Bound<'_, PyAny>) -> PyResult<bool> {
    if value.cast::<PyList>().is_err() && value.cast::<PyTuple>().is_err() {
        return Ok(false);
    }
    for item in items(value)? {
        let item = plain(&item)?.unwrap_or(item);
        if item.cast::<PyDict>().is_ok()
            || item.cast::<PyList>().is_ok()
            || item.cast::<PyTuple>().is_ok()
        {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The value of a mapping key: a scalar or flat list after `key: `, a container on the lines below.
fn write_nested(
    item: &Bound<'_, PyAny>,
    indent: usize,
    out: &mut String,
    at: &str,
    marks: &mut Vec<(usize, String)>,
) -> PyResult<()> {
    let item = plain(item)?.unwrap_or_else(|| item.clone());
    let empty = (item.cast::<PyDict>().is_ok()
        || item.cast::<PyList>().is_ok()
        || item.cast::<PyTuple>().is_ok())
        && item.len()? == 0;
    if empty || scalar(&item, at)?.is_some() || is_flat_list(&item)? {
        out.push(' ');
        return write_value(&item, indent + 2, out, at, marks);
    }
    out.push('\n');
    out.push_str(&" ".repeat(indent + 2));
    let (mut inner, mut inner_marks) = (String::new(), Vec::new());
    write_value(&item, indent + 2, &mut inner, at, &mut inner_marks)?;
    append(out, marks, inner, inner_marks);
    Ok(())
}
