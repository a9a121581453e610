//! A glTF file's document and its binary data: the JSON (`.gltf`) or GLB container parsed and
//! validated by the `gltf` crate, then every buffer resolved here (the GLB's BIN chunk, a
//! base64 `data:` URI, or a file relative to the glTF file, percent-escapes decoded) and
//! checked against its declared byteLength. Errors name the file and the JSON path
//! (`buffers[1].uri`) of what is wrong.

use crate::format::LoadError;
use crate::io::io_message;
use std::path::{Path, PathBuf};

/// The extensions lucent reads; a file that requires any other cannot be rendered as meant.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_materials_emissive_strength",
    "KHR_texture_transform",
    // Integer and normalised vertex attributes: every accessor is read as its component type
    // says (accessors.rs).
    "KHR_mesh_quantization",
];

/// A parsed, validated glTF file with its buffers' bytes.
pub struct Document {
    pub path: PathBuf,
    pub gltf: gltf::Document,
    /// `buffers[i]`'s bytes, at least its byteLength long.
    pub buffers: Vec<Vec<u8>>,
}

impl Document {
    /// An error at a JSON path of this file.
    pub fn error(&self, json_path: &str, message: impl AsRef<str>) -> LoadError {
        error_at(&self.path, json_path, message)
    }

    /// The folder relative URIs are read from.
    pub fn directory(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }

    /// The bytes of `bufferViews[index]`, checked to lie inside their buffer.
    pub fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&[u8], LoadError> {
        let at = format!("bufferViews[{}]", view.index());
        let buffer = self
            .buffers
            .get(view.buffer().index())
            .ok_or_else(|| self.error(&format!("{at}.buffer"), "no such buffer"))?;
        let end = view.offset().checked_add(view.length());
        match end {
            Some(end) if end <= buffer.len() => Ok(&buffer[view.offset()..end]),
            _ => Err(self.error(
                &at,
                format!(
                    "bytes {}..{} lie outside buffers[{}] ({} bytes)",
                    view.offset(),
                    view.offset().saturating_add(view.length()),
                    view.buffer().index(),
                    buffer.len()
                ),
            )),
        }
    }

    /// The bytes a URI names: a base64 `data:` URI, or a file relative to the glTF file.
    pub fn uri_bytes(&self, uri: &str, json_path: &str) -> Result<Vec<u8>, LoadError> {
        uri_bytes(&self.path, self.directory(), uri, json_path)
    }
}

/// An error at a JSON path of `path`.
pub fn error_at(path: &Path, json_path: &str, message: impl AsRef<str>) -> LoadError {
    LoadError::File {
        path: path.to_path_buf(),
        message: format!("{json_path}: {}", message.as_ref()),
    }
}

/// Reads, parses and validates a glTF or GLB file and loads its buffers.
pub fn read(path: &Path) -> Result<Document, LoadError> {
    let bytes = std::fs::read(path).map_err(|e| LoadError::File {
        path: path.to_path_buf(),
        message: io_message(&e),
    })?;
    parse(&bytes, path)
}

/// Parses glTF or GLB bytes; `path` names the file in errors and anchors relative URIs.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Document, LoadError> {
    let fail = |message: String| LoadError::File {
        path: path.to_path_buf(),
        message,
    };
    // What the crate reports of bytes it cannot read (its validation errors aside).
    let unreadable = |e: gltf::Error| match e {
        gltf::Error::Deserialize(e) => fail(format!(
            "not a glTF 2.0 document: line {}, column {}: {e}",
            e.line(),
            e.column()
        )),
        gltf::Error::Binary(e) => fail(format!("not a readable GLB file: {e}")),
        other => fail(format!("not a readable glTF file: {other}")),
    };
    let unvalidated = gltf::Gltf::from_slice_without_validation(bytes).map_err(unreadable)?;
    // The crate's validation indexes the POSITION accessor unchecked: check attributes first.
    let json = unvalidated.document.as_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive
                .attributes
                .values()
                .find(|i| i.value() >= json.accessors.len())
            {
                return Err(error_at(
                    path,
                    &format!("meshes[{m}].primitives[{p}].attributes"),
                    format!(
                        "accessor {} out of range ({} accessors)",
                        index.value(),
                        json.accessors.len()
                    ),
                ));
            }
        }
    }
    let blob = unvalidated.blob;
    let mut json = unvalidated.document.into_json();
    // Required extensions are checked against what lucent reads (some of which the crate's
    // features do not name: its validation would refuse a file that requires them).
    for (index, name) in json.extensions_required.iter().enumerate() {
        if !SUPPORTED_EXTENSIONS.contains(&name.as_str()) {
            return Err(error_at(
                path,
                &format!("extensionsRequired[{index}]"),
                format!(
                    "extension {name} is required but not supported (lucent reads {})",
                    SUPPORTED_EXTENSIONS.join(", ")
                ),
            ));
        }
    }
    json.extensions_required.clear();
    let gltf = gltf::Document::from_json(json).map_err(|e| match e {
        gltf::Error::Validation(errors) => {
            let each: Vec<String> = errors
                .iter()
                .take(5)
                .map(|(json_path, error)| format!("{json_path}: {error}"))
                .collect();
            let more = errors.len().saturating_sub(5);
            let tail = if more > 0 {
                format!(" (and {more} more)")
            } else {
                String::new()
            };
            fail(format!("{}{tail}", each.join("; ")))
        }
        other => unreadable(other),
    })?;
    let version = &gltf.as_json().asset.version;
    if !version.starts_with("2.") {
        return Err(error_at(
            path,
            "asset.version",
            format!("glTF {version}: expected 2.x"),
        ));
    }
    let directory = path.parent().unwrap_or(Path::new("."));
    let mut blob = blob;
    let mut buffers = Vec::new();
    for buffer in gltf.buffers() {
        let at = format!("buffers[{}]", buffer.index());
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                error_at(
                    path,
                    &format!("{at}.uri"),
                    "missing: only a GLB file's first buffer may leave out its uri",
                )
            })?,
            gltf::buffer::Source::Uri(uri) => {
                uri_bytes(path, directory, uri, &format!("{at}.uri"))?
            }
        };
        if data.len() < buffer.length() {
            return Err(error_at(
                path,
                &format!("{at}.byteLength"),
                format!(
                    "{} bytes declared but the data has only {}",
                    buffer.length(),
                    data.len()
                ),
            ));
        }
        buffers.push(data);
    }
    Ok(Document {
        path: path.to_path_buf(),
        gltf,
        buffers,
    })
}

fn uri_bytes(
    path: &Path,
    directory: &Path,
    uri: &str,
    json_path: &str,
) -> Result<Vec<u8>, LoadError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((header, payload)) = rest.split_once(',') else {
            return Err(error_at(path, json_path, "a data URI without a comma"));
        };
        if !header.ends_with(";base64") {
            return Err(error_at(
                path,
                json_path,
                "only base64 data URIs are supported",
            ));
        }
        return base64_decode(payload).ok_or_else(|| {
            error_at(
                path,
                json_path,
                "the data URI's base64 payload is not valid",
            )
        });
    }
    if uri.contains("://") {
        return Err(error_at(
            path,
            json_path,
            format!("{uri}: only data URIs and relative file names are read"),
        ));
    }
    let file = directory.join(percent_decode(uri));
    std::fs::read(&file).map_err(|e| {
        error_at(
            path,
            json_path,
            format!("cannot read {}: {}", file.display(), io_message(&e)),
        )
    })
}

/// Decodes %XX escapes (URIs in glTF are URI-encoded); malformed escapes stay as written.
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Standard base64 (RFC 4648, padding optional, whitespace skipped); None on any other byte.
fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32)
    };
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let (mut bits, mut count) = (0u32, 0);
    for &c in text.as_bytes() {
        if c == b'=' || c.is_ascii_whitespace() {
            continue;
        }
        bits = (bits << 6) | value(c)?;
        count += 1;
        if count == 4 {
            out.extend_from_slice(&[(bits >> 16) as u8, (bits >> 8) as u8, bits as u8]);
            (bits, count) = (0, 0);
        }
    }
    match count {
        0 => {}
        2 => out.push((bits >> 4) as u8),
        3 => out.extend_from_slice(&[(bits >> 10) as u8, (bits >> 2) as u8]),
        _ => return None,
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 4648's test vectors.
    #[test]
    fn base64_matches_the_rfc_vectors() {
        for (plain, encoded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64_decode(encoded).unwrap(), plain.as_bytes());
        }
        assert_eq!(base64_decode("Zm9v!"), None);
        assert_eq!(base64_decode("Z"), None);
    }

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(percent_decode("my%20mesh.bin"), "my mesh.bin");
        assert_eq!(percent_decode("100%"), "100%");
        assert_eq!(percent_decode("a%zzb"), "a%zzb");
    }

    #[test]
    fn a_missing_external_buffer_names_its_json_path() {
        let json =
            br#"{"asset":{"version":"2.0"},"buffers":[{"uri":"nowhere.bin","byteLength":4}]}"#;
        let error = parse(json, Path::new("/tmp/x/model.gltf")).err().unwrap();
        let text = error.to_string();
        assert!(text.contains("buffers[0].uri"), "{text}");
        assert!(text.contains("nowhere.bin"), "{text}");
    }

    #[test]
    fn a_short_buffer_and_an_unsupported_required_extension_are_errors() {
        let json = br#"{"asset":{"version":"2.0"},"buffers":[{"uri":"data:application/octet-stream;base64,AAAA","byteLength":4}]}"#;
        let text = parse(json, Path::new("m.gltf")).err().unwrap().to_string();
        assert!(text.contains("buffers[0].byteLength"), "{text}");
        let json = br#"{"asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"]}"#;
        let text = parse(json, Path::new("m.gltf")).err().unwrap().to_string();
        assert!(text.contains("extensionsRequired[0]"), "{text}");
    }

    /// Extensions lucent reads may be required, including those the crate's features do not
    /// name (its own validation refused these files).
    #[test]
    fn extensions_lucent_reads_may_be_required() {
        for name in [
            "KHR_texture_transform",
            "KHR_mesh_quantization",
            "KHR_lights_punctual",
        ] {
            let json = format!(
                r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["{name}"],"extensionsRequired":["{name}"]}}"#
            );
            let parsed = parse(json.as_bytes(), Path::new("m.gltf"));
            assert!(
                parsed.is_ok(),
                "{name}: {:?}",
                parsed.err().map(|e| e.to_string())
            );
        }
    }

    #[test]
    fn index_out_of_range_is_a_validation_error_with_the_path() {
        let json = br#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":5}}]}]}"#;
        let text = parse(json, Path::new("m.gltf")).err().unwrap().to_string();
        assert!(
            text.contains("meshes[0].primitives[0].attributes"),
            "{text}"
        );
    }
}
