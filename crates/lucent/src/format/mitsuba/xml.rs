//! The Mitsuba XML file as an element tree with line:column positions (read by `roxmltree`), with
//! `<default name=.. value=..>` parameters substituted for `$name` in every later attribute, in
//! document order as Mitsuba does. Errors here name the file, line and column.

use crate::format::{LoadError, Location};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One element: its tag, attributes (parameters substituted) and children, and where it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    pub tag: String,
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
    pub line: usize,
    pub column: usize,
}

impl Element {
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// `type="..."`, or "" for elements without one.
    pub fn kind(&self) -> &str {
        self.attribute("type").unwrap_or("")
    }
}

/// The file being read: its path and lines, for error messages.
#[derive(Clone, Debug)]
pub struct Source {
    pub path: PathBuf,
    lines: Vec<String>,
}

impl Source {
    pub fn new(path: &Path, text: &str) -> Source {
        Source {
            path: path.to_path_buf(),
            lines: text.lines().map(str::to_string).collect(),
        }
    }

    /// An error at `element`'s start tag.
    pub fn error(&self, element: &Element, message: impl Into<String>) -> LoadError {
        self.error_at(element.line, element.column, message)
    }

    pub fn error_at(&self, line: usize, column: usize, message: impl Into<String>) -> LoadError {
        LoadError::At {
            location: Location {
                path: self.path.clone(),
                line,
                column,
                text: self
                    .lines
                    .get(line.wrapping_sub(1))
                    .cloned()
                    .unwrap_or_default(),
            },
            message: message.into(),
        }
    }

    /// The directory relative file names are resolved against.
    pub fn directory(&self) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default()
    }
}

/// Parses the text into the root element. `overrides` replace the values of `<default>`
/// parameters of the same name (Mitsuba's `-D name=value`).
pub fn parse(
    text: &str,
    source: &Source,
    overrides: &[(String, String)],
) -> Result<Element, LoadError> {
    let document = roxmltree::Document::parse(text).map_err(|e| {
        let position = e.pos();
        source.error_at(
            position.row as usize,
            position.col as usize,
            format!("not well-formed XML: {e}"),
        )
    })?;
    let mut parameters: HashMap<String, String> = HashMap::new();
    let overrides: HashMap<String, String> = overrides.iter().cloned().collect();
    convert(
        &document,
        document.root_element(),
        source,
        &mut parameters,
        &overrides,
    )
}

fn convert(
    document: &roxmltree::Document,
    node: roxmltree::Node,
    source: &Source,
    parameters: &mut HashMap<String, String>,
    overrides: &HashMap<String, String>,
) -> Result<Element, LoadError> {
    let position = document.text_pos_at(node.range().start);
    let (line, column) = (position.row as usize, position.col as usize);
    let mut attributes = Vec::new();
    for attribute in node.attributes() {
        let value = substitute(attribute.value(), parameters)
            .map_err(|name| source.error_at(line, column, format!("undefined parameter ${name}: declare it with <default name=\"{name}\" value=\"..\"/>")))?;
        attributes.push((attribute.name().to_string(), value));
    }
    let mut element = Element {
        tag: node.tag_name().name().to_string(),
        attributes,
        children: Vec::new(),
        line,
        column,
    };
    if element.tag == "default" {
        let (Some(name), Some(value)) = (element.attribute("name"), element.attribute("value"))
        else {
            return Err(source.error(&element, "<default> needs name=\"..\" and value=\"..\""));
        };
        let value = overrides
            .get(name)
            .cloned()
            .unwrap_or_else(|| value.to_string());
        parameters.insert(name.to_string(), value);
    }
    for child in node.children() {
        if child.is_element() {
            element
                .children
                .push(convert(document, child, source, parameters, overrides)?);
        } else if child.is_text() && !child.text().unwrap_or("").trim().is_empty() {
            let position = document.text_pos_at(child.range().start);
            return Err(source.error_at(
                position.row as usize,
                position.col as usize,
                format!("unexpected text inside <{}>", element.tag),
            ));
        }
    }
    Ok(element)
}

/// `$name` replaced by the parameter's value; Err(name) for an undefined one.
fn substitute(value: &str, parameters: &HashMap<String, String>) -> Result<String, String> {
    if !value.contains('$') {
        return Ok(value.to_string());
    }
    let mut out = String::new();
    let mut rest = value;
    while let Some(start) = rest.find('$') {
        out.push_str(&rest[..start]);
        let after = &rest[start + 1..];
        let end = after
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(after.len());
        let name = &after[..end];
        match parameters.get(name) {
            Some(v) => out.push_str(v),
            None => return Err(name.to_string()),
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(text: &str) -> Result<Element, LoadError> {
        parse(text, &Source::new(Path::new("t.xml"), text), &[])
    }

    #[test]
    fn positions_are_one_based_lines_and_columns() {
        let root = tree("<scene>\n  <float name=\"a\" value=\"1\"/>\n</scene>").unwrap();
        assert_eq!((root.line, root.column), (1, 1));
        assert_eq!((root.children[0].line, root.children[0].column), (2, 3));
    }

    #[test]
    fn defaults_substitute_later_attributes_and_overrides_win() {
        let text = "<scene><default name=\"spp\" value=\"16\"/><integer name=\"n\" value=\"$spp\"/></scene>";
        let root = tree(text).unwrap();
        assert_eq!(root.children[1].attribute("value"), Some("16"));
        let source = Source::new(Path::new("t.xml"), text);
        let over = parse(text, &source, &[("spp".into(), "4".into())]).unwrap();
        assert_eq!(over.children[1].attribute("value"), Some("4"));
    }

    #[test]
    fn undefined_parameter_and_bad_xml_name_the_place() {
        let e = tree("<scene>\n <float name=\"a\" value=\"$x\"/></scene>").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("t.xml:2:2: undefined parameter $x"),
            "{e}"
        );
        let e = tree("<scene>\n<float></scene>").unwrap_err();
        assert!(e.to_string().starts_with("t.xml:2:"), "{e}");
    }
}
