//! A scene file's text and how errors point into it: every message names file:line:column and
//! quotes the line. Also what serde-saphyr's messages become (a "did you mean" for unknown
//! names) and expressions written in a scene, whose errors point at their column in the file.

use super::values::{Located, Number};
use crate::expr::Expression;
use crate::format::{LoadError, Location};
use crate::suggest::did_you_mean;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The text of the file at `path`; an error at `from` (source, line, column) when it is included.
pub(super) fn read_text(
    path: &Path,
    from: Option<(&Source, usize, usize)>,
) -> Result<String, LoadError> {
    crate::dependencies::note(path);
    let message = match std::fs::read(path) {
        Ok(bytes) => match String::from_utf8(bytes) {
            Ok(text) => return Ok(text),
            Err(_) => "is not UTF-8 text, expected a YAML or JSON scene".to_string(),
        },
        Err(e) => crate::io::io_message(&e),
    };
    Err(match from {
        Some((source, line, column)) => source.error(
            line,
            column,
            format!("cannot read included file {}: {message}", path.display()),
        ),
        None => LoadError::File {
            path: path.to_path_buf(),
            message,
        },
    })
}

/// A parsed file's text, kept to quote lines in messages.
#[derive(Clone)]
pub(super) struct Source {
    pub(super) path: PathBuf,
    pub(super) text: String,
}

impl Source {
    pub(super) fn error(&self, line: usize, column: usize, message: String) -> LoadError {
        LoadError::At {
            location: Location {
                path: self.path.clone(),
                line,
                column,
                text: self
                    .text
                    .lines()
                    .nth(line.saturating_sub(1))
                    .unwrap_or("")
                    .to_string(),
            },
            message,
        }
    }

    pub(super) fn error_at<T>(&self, at: &Located<T>, message: String) -> LoadError {
        self.error(at.line, at.column, message)
    }

    pub(super) fn directory(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }
}

/// serde-saphyr's message without its location suffix, with a "did you mean" for unknown names.
pub(super) fn yaml_message(error: &serde_saphyr::Error) -> String {
    let mut message = error.without_snippet().to_string();
    if let Some(at) = message.rfind(" at line ") {
        message.truncate(at);
    }
    if let Some(rest) = message.strip_prefix("error: ") {
        message = rest.to_string();
    }
    if let Some(end) = message.find(": ").filter(|_| message.starts_with("line ")) {
        message = message[end + 2..].to_string();
    }
    if message.contains("recursion limit exceeded") || message.contains("budget breached: Depth") {
        message = format!(
            "the file nests deeper than MAX_YAML_DEPTH = {} levels (lists, maps, groups and CSG trees nest)",
            crate::limits::MAX_YAML_DEPTH
        );
    }
    // "unknown field `radus`, expected `center` or `radius`": suggest the nearest.
    for kind in ["unknown field `", "unknown variant `"] {
        if let Some(start) = message.find(kind) {
            let word_start = start + kind.len();
            if let Some(len) = message[word_start..].find('`') {
                let word = message[word_start..word_start + len].to_string();
                let expected: Vec<&str> = message[word_start + len + 1..]
                    .split('`')
                    .skip(1)
                    .step_by(2)
                    .collect();
                let hint = did_you_mean(&word, &expected);
                if !hint.is_empty() {
                    let cut = message[word_start + len + 1..]
                        .find(", expected")
                        .map_or(message.len(), |i| i + word_start + len + 1);
                    message.insert_str(cut, &hint);
                }
            }
        }
    }
    if let Some(key) = message
        .strip_prefix("duplicate mapping key: ")
        .and_then(|k| k.split(',').next())
    {
        message = format!("duplicate key `{key}`");
    }
    message
}

/// Parses an expression written in a scene, reporting errors at their column in the file.
pub(super) fn parse_expression(
    source: &Source,
    text: &Located<String>,
    parameters: &BTreeMap<String, Number>,
) -> Result<Expression, LoadError> {
    let parameters: Vec<(String, f64)> = parameters
        .iter()
        .map(|(name, value)| (name.clone(), value.0 as f64))
        .collect();
    Expression::parse(&text.value, &parameters).map_err(|e| {
        // The scalar starts at text.column; a quote before the expression shifts it by one.
        let line = source
            .text
            .lines()
            .nth(text.line.saturating_sub(1))
            .unwrap_or("");
        let quoted = line
            .chars()
            .nth(text.column.saturating_sub(1))
            .is_some_and(|c| c == '"' || c == '\'');
        let column = if e.column == 0 {
            text.column
        } else {
            text.column + quoted as usize + e.column - 1
        };
        source.error(text.line, column, format!("in the function: {}", e.message))
    })
}
