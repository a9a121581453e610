//! Wavefront OBJ meshes (geometry only), read with the `tobj` crate into one [`TriangleMesh`].
//!
//! Read: `v x y z [w]` positions, `vn` normals, `vt u v` texture coordinates and `f` faces, whose
//! vertex references `p`, `p/t`, `p//n` or `p/t/n` count from 1 (negative: back from the latest
//! vertex). Polygons with more than three vertices are split into triangle fans. Every object and
//! group of the file goes into the one mesh; materials (`mtllib`, `usemtl`), points (`p`) and
//! polylines (`l`) are ignored. A vertex is a distinct (position, uv, normal) triple, so positions
//! are repeated where faces give them different normals or uvs (bitwise equal, which keeps the
//! mesh watertight). Normals (uvs) are kept only when every face vertex has one; otherwise the
//! mesh has none and smooth shading computes them. Gzip-compressed files are read transparently.
//!
//! Scene syntax: `mesh: { file: "teapot.obj", smooth: true }` (see [`crate::shape::TriangleMesh`]).

use crate::format::LoadError;
use crate::shape::{MeshError, TriangleMesh};
use glam::{Vec2, Vec3};
use std::borrow::Cow;
use std::io::{BufRead, Read};
use std::path::{Path, PathBuf};

/// Why an OBJ file could not be loaded. Lines count from 1.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObjError {
    #[error("{}: {message}", .path.display())]
    Read { path: PathBuf, message: String },
    #[error("{}:{line}: {message}", .path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    /// A face refers to a vertex, uv or normal that does not exist; `line` is the face's line
    /// when it could be found.
    #[error("{}{}: {message}", .path.display(), .line.map(|l| format!(":{l}")).unwrap_or_default())]
    IndexOutOfRange {
        path: PathBuf,
        line: Option<usize>,
        message: String,
    },
    /// The data is not a valid mesh (a value that is not finite).
    #[error("{}{}: {error}", .path.display(), .line.map(|l| format!(":{l}")).unwrap_or_default())]
    Mesh {
        path: PathBuf,
        line: Option<usize>,
        error: MeshError,
    },
    #[error("{}: no faces (`f` lines): not a mesh", .path.display())]
    NoFaces { path: PathBuf },
}

/// Loads an OBJ file (optionally gzip-compressed) as one mesh.
pub fn load_obj(path: &Path) -> Result<TriangleMesh, ObjError> {
    let bytes = crate::format::read_file(path).map_err(|e| ObjError::Read {
        path: path.to_path_buf(),
        message: match e {
            LoadError::File { message, .. } => message,
            other => other.to_string(),
        },
    })?;
    parse_obj(&bytes, path)
}

/// Parses OBJ text; `path` only names the source in errors.
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<TriangleMesh, ObjError> {
    let text = without_polylines(bytes);
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = LineCounter {
        inner: &text[..],
        newlines: 0,
        mid_line: false,
    };
    // Materials are not used: the loader never opens the `mtllib` files.
    let no_materials = |_: &Path| Err(tobj::LoadError::OpenFileFailed);
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, no_materials)
        .map_err(|e| tobj_error(e, path, &text, reader.line()))?;
    let mesh = merge(&models).ok_or_else(|| ObjError::Read {
        path: path.to_path_buf(),
        message: "more than 2^32 vertices: too many for 32-bit indices".into(),
    })?;
    if mesh.indices.is_empty() {
        return Err(ObjError::NoFaces {
            path: path.to_path_buf(),
        });
    }
    TriangleMesh::new(mesh.positions, mesh.normals, mesh.uvs, mesh.indices).map_err(|error| {
        ObjError::Mesh {
            path: path.to_path_buf(),
            line: first_non_finite_line(&text),
            error,
        }
    })
}

/// All models in one mesh; normals (uvs) only when every model has one per vertex. None when the
/// vertices do not fit 32-bit indices.
fn merge(models: &[tobj::Model]) -> Option<TriangleMesh> {
    let with_normals = models
        .iter()
        .all(|m| m.mesh.normals.len() == m.mesh.positions.len());
    let with_uvs = models
        .iter()
        .all(|m| m.mesh.texcoords.len() / 2 == m.mesh.positions.len() / 3);
    let mut mesh = TriangleMesh::default();
    for model in models {
        let m = &model.mesh;
        let offset = u32::try_from(mesh.positions.len()).ok()?;
        let vec3 = |c: &[f32]| Vec3::new(c[0], c[1], c[2]);
        mesh.positions.extend(m.positions.chunks_exact(3).map(vec3));
        if with_normals {
            mesh.normals.extend(m.normals.chunks_exact(3).map(vec3));
        }
        if with_uvs {
            mesh.uvs
                .extend(m.texcoords.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])));
        }
        for c in m.indices.chunks_exact(3) {
            let shift = |i: u32| i.checked_add(offset);
            mesh.indices
                .push([shift(c[0])?, shift(c[1])?, shift(c[2])?]);
        }
    }
    Some(mesh)
}

fn tobj_error(error: tobj::LoadError, path: &Path, text: &[u8], line: usize) -> ObjError {
    use tobj::LoadError as E;
    let path = path.to_path_buf();
    let parse = |message: &str| ObjError::Parse {
        path: path.clone(),
        line,
        message: message.to_string(),
    };
    match error {
        E::PositionParseError => parse("bad vertex: expected `v x y z` with numbers"),
        E::ScalingByZeroError => parse("vertex with weight w = 0"),
        E::ColorParseError => {
            parse("bad vertex: expected `v x y z`, `v x y z w` or `v x y z r g b`")
        }
        E::NormalParseError => parse("bad normal: expected `vn x y z` with numbers"),
        E::TexcoordParseError => parse("bad texture coordinate: expected `vt u v` with numbers"),
        E::FaceParseError => parse(
            "bad face: expected `f` and vertex references such as `1`, `1/2`, `1//3` or `1/2/3`",
        ),
        E::MaterialParseError => parse("`usemtl` without a material name"),
        E::ReadError => parse("cannot read the line: not UTF-8 text"),
        E::FaceVertexOutOfBounds | E::FaceTexCoordOutOfBounds | E::FaceNormalOutOfBounds => {
            let (line, message) = match find_bad_reference(text) {
                Some((line, message)) => (Some(line), message),
                None => (None, error.to_string()),
            };
            ObjError::IndexOutOfRange {
                path,
                line,
                message,
            }
        }
        other => parse(&other.to_string()),
    }
}

/// tobj reads `l` (polyline) records as faces: blank them, keeping the line numbers.
fn without_polylines(bytes: &[u8]) -> Cow<'_, [u8]> {
    let is_polyline = |line: &[u8]| keyword(line) == b"l";
    if !bytes.split(|&b| b == b'\n').any(is_polyline) {
        return Cow::Borrowed(bytes);
    }
    let mut out = Vec::with_capacity(bytes.len());
    for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
        if i > 0 {
            out.push(b'\n');
        }
        if !is_polyline(line) {
            out.extend_from_slice(line);
        }
    }
    Cow::Owned(out)
}

/// The first whitespace-separated word of a line.
fn keyword(line: &[u8]) -> &[u8] {
    line.split(|b| b.is_ascii_whitespace())
        .find(|w| !w.is_empty())
        .unwrap_or_default()
}

/// Counts the lines tobj has consumed, to say where an error is.
struct LineCounter<R> {
    inner: R,
    newlines: usize,
    mid_line: bool,
}

impl<R> LineCounter<R> {
    /// The line being read (the last one consumed, or the one in progress).
    fn line(&self) -> usize {
        self.newlines + usize::from(self.mid_line)
    }
}

/// Adds the bytes tobj consumed to the line count.
fn count_lines(newlines: &mut usize, mid_line: &mut bool, consumed: &[u8]) {
    if let Some(&last) = consumed.last() {
        *newlines += consumed.iter().filter(|&&b| b == b'\n').count();
        *mid_line = last != b'\n';
    }
}

impl<R: BufRead> Read for LineCounter<R> {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buffer)?;
        count_lines(&mut self.newlines, &mut self.mid_line, &buffer[..n]);
        Ok(n)
    }
}

impl<R: BufRead> BufRead for LineCounter<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        self.inner.fill_buf()
    }

    fn consume(&mut self, amount: usize) {
        // The buffer is already filled, so this only looks at it.
        if let Ok(buffer) = self.inner.fill_buf() {
            let consumed = &buffer[..amount.min(buffer.len())];
            count_lines(&mut self.newlines, &mut self.mid_line, consumed);
        }
        self.inner.consume(amount);
    }
}

/// The first face reference that does not exist, found the way tobj checks: a negative reference
/// against the count before it, a positive one against the count when its object or group ends
/// (at the next `o` or `g` line or the end of the file), uv and normal references only when the
/// file has uvs or normals by then.
fn find_bad_reference(text: &[u8]) -> Option<(usize, String)> {
    const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    // Defined so far: positions, uvs, normals.
    let mut counts = [0usize; 3];
    // Positive references of the current object: (line, kind, 1-based index).
    let mut pending: Vec<(usize, usize, usize)> = Vec::new();
    let check = |pending: &[(usize, usize, usize)], counts: &[usize; 3]| {
        pending
            .iter()
            .find(|&&(_, kind, index)| (kind == 0 || counts[kind] > 0) && index > counts[kind])
            .map(|&(line, kind, index)| {
                let what = KINDS[kind];
                let count = counts[kind];
                (
                    line,
                    format!("face refers to {what} {index}, but only {count} are defined"),
                )
            })
    };
    for (number, line) in text.split(|&b| b == b'\n').enumerate() {
        let line_number = number + 1;
        let mut words = line
            .split(|b| b.is_ascii_whitespace())
            .filter(|w| !w.is_empty());
        match words.next().unwrap_or_default() {
            b"v" => counts[0] += 1,
            b"vt" => counts[1] += 1,
            b"vn" => counts[2] += 1,
            b"o" | b"g" if !pending.is_empty() => {
                if let Some(found) = check(&pending, &counts) {
                    return Some(found);
                }
                pending.clear();
            }
            b"f" => {
                for reference in words {
                    for (kind, part) in reference.split(|&b| b == b'/').enumerate().take(3) {
                        let Some(index) = std::str::from_utf8(part)
                            .ok()
                            .and_then(|s| s.parse::<i64>().ok())
                        else {
                            continue;
                        };
                        let count = counts[kind];
                        if index == 0 {
                            let what = KINDS[kind];
                            let message = format!("face refers to {what} 0, but OBJ counts from 1");
                            return Some((line_number, message));
                        }
                        if index < 0 {
                            if index.unsigned_abs() as usize > count && (kind == 0 || count > 0) {
                                let what = KINDS[kind];
                                let message = format!(
                                    "face refers to {what} {index}, \
                                     but only {count} are defined before it"
                                );
                                return Some((line_number, message));
                            }
                        } else {
                            pending.push((line_number, kind, index as usize));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    check(&pending, &counts)
}

/// The first `v`, `vn` or `vt` line with a value that is not finite (`nan`, `inf`).
fn first_non_finite_line(text: &[u8]) -> Option<usize> {
    text.split(|&b| b == b'\n')
        .position(|line| {
            let mut words = line
                .split(|b| b.is_ascii_whitespace())
                .filter(|w| !w.is_empty());
            matches!(words.next(), Some(b"v" | b"vn" | b"vt"))
                && words.any(|w| {
                    std::str::from_utf8(w)
                        .ok()
                        .and_then(|s| s.parse::<f32>().ok())
                        .is_some_and(|x| !x.is_finite())
                })
        })
        .map(|i| i + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Affine3A;
    use std::collections::HashMap;

    /// A fresh folder for one test's files.
    fn folder(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lucent-obj-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    fn parse(text: &str) -> Result<TriangleMesh, ObjError> {
        parse_obj(text.as_bytes(), Path::new("test.obj"))
    }

    const CUBE_CORNERS: &str = "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\n\
                                v -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n";

    /// The cube [-1, 1]^3 as six outward quads over the eight corners above.
    fn cube_positions_only() -> String {
        format!(
            "# cube\n{CUBE_CORNERS}f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\n\
             f 3 4 8 7\nf 1 5 8 4\nf 2 3 7 6\n"
        )
    }

    #[test]
    fn cube_without_normals_is_closed_and_outward() {
        let dir = folder("plain");
        let mesh = load_obj(&write(&dir, "cube.obj", &cube_positions_only())).unwrap();
        assert_eq!((mesh.positions.len(), mesh.indices.len()), (8, 12));
        assert!(mesh.normals.is_empty() && mesh.uvs.is_empty());
        assert_eq!(
            mesh.bounds(),
            crate::geometry::Aabb::new(Vec3::splat(-1.0), Vec3::ONE)
        );
        // Closed: every directed edge once, its reverse once.
        let mut edges = HashMap::new();
        for &[a, b, c] in &mesh.indices {
            for edge in [(a, b), (b, c), (c, a)] {
                *edges.entry(edge).or_insert(0) += 1;
            }
        }
        assert!(edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1)));
        let (triangles, skipped) = mesh.triangles(&Affine3A::IDENTITY, false);
        assert_eq!((triangles.len(), skipped), (12, 0));
        for t in &triangles {
            assert!(
                t.face_normal().dot(t.v0() + t.v1() + t.v2()) > 0.0,
                "inward face"
            );
        }
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn cube_with_normals_and_uvs_keeps_them_per_face() {
        // Each face has its own normal and the uv square's corners, so every corner appears once
        // per face: 24 vertices.
        let text = format!(
            "{CUBE_CORNERS}vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
             vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n\
             f 1/1/1 4/2/1 3/3/1 2/4/1\nf 5/1/2 6/2/2 7/3/2 8/4/2\nf 1/1/3 2/2/3 6/3/3 5/4/3\n\
             f 3/1/4 4/2/4 8/3/4 7/4/4\nf 1/1/5 5/2/5 8/3/5 4/4/5\nf 2/1/6 3/2/6 7/3/6 6/4/6\n"
        );
        let dir = folder("attributes");
        let mesh = load_obj(&write(&dir, "cube.obj", &text)).unwrap();
        assert_eq!((mesh.positions.len(), mesh.indices.len()), (24, 12));
        assert_eq!((mesh.normals.len(), mesh.uvs.len()), (24, 24));
        let (triangles, _) = mesh.triangles(&Affine3A::IDENTITY, true);
        for t in &triangles {
            // The file's normal of each face is its outward face normal.
            for n in t.normals().unwrap() {
                assert!((n - t.face_normal()).length() < 1e-6, "{n}");
            }
        }
        // The first quad 1 4 3 2 with uvs 1 2 3 4 is split into (1 4 3) and (1 3 2).
        assert_eq!(
            triangles[0].uvs(),
            Some([
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0)
            ])
        );
        assert_eq!(
            triangles[1].uvs(),
            Some([
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(0.0, 1.0)
            ])
        );
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn polygons_become_triangle_fans() {
        let quad = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(quad.indices, [[0, 1, 2], [0, 2, 3]]);
        let pentagon = parse("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n").unwrap();
        assert_eq!(pentagon.indices, [[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
        // Relative references count back from the latest vertex.
        let relative = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n").unwrap();
        assert_eq!(relative.indices, [[0, 1, 2]]);
    }

    #[test]
    fn objects_merge_and_partial_normals_are_dropped() {
        // Two objects, the second with normals, the first without: no normals at all, and the
        // second object's indices come after the first's vertices.
        let text = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\
                    o b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nvn 0 0 1\nf 4//1 5//1 6//1\n";
        let mesh = parse(text).unwrap();
        assert_eq!(mesh.indices, [[0, 1, 2], [3, 4, 5]]);
        assert_eq!(mesh.positions[3], Vec3::new(0.0, 0.0, 1.0));
        assert!(mesh.normals.is_empty());
        // With normals everywhere they are kept.
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\no b\nf 1//1 3//1 2//1\n";
        assert_eq!(parse(text).unwrap().normals, [Vec3::Z; 6]);
    }

    #[test]
    fn points_polylines_materials_comments_and_crlf_are_ignored() {
        let text = "# made by hand\r\nmtllib missing.mtl\r\nusemtl red\r\nv 0 0 0\r\nv 1 0 0\r\n\
                    v 0 1 0\r\nv 1 1 0\r\np 1\r\nl 1 2 3 4\r\ns 1\r\nf 1 2 3\r\n";
        let mesh = parse(text).unwrap();
        assert_eq!(mesh.indices, [[0, 1, 2]]);
        assert_eq!(mesh.positions, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    }

    #[test]
    fn gzip_files_are_read() {
        use std::io::Write;
        let dir = folder("gzip");
        let path = dir.join("cube.obj.gz");
        let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        encoder.write_all(cube_positions_only().as_bytes()).unwrap();
        std::fs::write(&path, encoder.finish().unwrap()).unwrap();
        assert_eq!(load_obj(&path).unwrap().indices.len(), 12);
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn missing_file_names_the_path() {
        let dir = folder("missing");
        let path = dir.join("nothing-here.obj");
        let error = load_obj(&path).unwrap_err();
        assert_eq!(
            error,
            ObjError::Read {
                path: path.clone(),
                message: "no such file".into()
            }
        );
        assert_eq!(
            error.to_string(),
            format!("{}: no such file", path.display())
        );
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn malformed_lines_are_reported_with_their_number() {
        let cases = [
            ("v 0 0 0\nv 1 0 0\nv 1 x 0\nf 1 2 3\n", 3, "bad vertex"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 two 3\n", 4, "bad face"),
            ("v 0 0 0\n\nvn 0 0\n", 3, "bad normal"),
            ("vt 0 y\n", 1, "bad texture coordinate"),
            // The last line without its newline.
            ("v 0 0 0\nv 1 0 0\nv 0 1", 3, "bad vertex"),
        ];
        for (text, line, start) in cases {
            match parse(text) {
                Err(ObjError::Parse {
                    line: found,
                    message,
                    ..
                }) => {
                    assert_eq!(found, line, "{text:?}");
                    assert!(message.starts_with(start), "{message}");
                }
                other => panic!("{text:?}: {other:?}"),
            }
        }
        let dir = folder("malformed");
        let path = write(&dir, "bad.obj", "v 0 0 0\nv 0 0\n");
        let message = load_obj(&path).unwrap_err().to_string();
        assert!(
            message.starts_with(&format!("{}:2: bad vertex", path.display())),
            "{message}"
        );
        std::fs::remove_dir_all(dir).ok();
        let binary = parse_obj(b"v 0 0 0\n\xff\xfe\n", Path::new("x.obj")).unwrap_err();
        assert!(
            matches!(binary, ObjError::Parse { line: 2, .. }),
            "{binary:?}"
        );
    }

    #[test]
    fn references_out_of_range_are_found() {
        let three = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let cases = [
            (
                format!("{three}f 1 2 3\nf 1 2 9\n"),
                5,
                "vertex 9, but only 3",
            ),
            (format!("{three}f 0 1 2\n"), 4, "vertex 0"),
            (format!("{three}f 1 2 -4\n"), 4, "vertex -4"),
            (
                format!("{three}vn 0 0 1\nf 1//1 2//2 3//1\n"),
                5,
                "normal 2, but only 1",
            ),
            (
                format!("{three}vt 0 0\nf 1/1 2/5 3/1\n"),
                5,
                "texture coordinate 5",
            ),
            // Found at the end of its object, as tobj checks.
            (
                format!("{three}f 1 2 4\no next\nv 1 1 1\n"),
                4,
                "vertex 4, but only 3",
            ),
        ];
        for (text, line, part) in cases {
            match parse(&text) {
                Err(ObjError::IndexOutOfRange {
                    line: found,
                    message,
                    ..
                }) => {
                    assert_eq!(found, Some(line), "{text:?}: {message}");
                    assert!(message.contains(part), "{message}");
                }
                other => panic!("{text:?}: {other:?}"),
            }
        }
        // A forward reference within one object is accepted, as tobj does.
        assert!(parse("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n").is_ok());
        let message = parse(&format!("{three}f 1 2 9\n")).unwrap_err().to_string();
        assert!(
            message.starts_with("test.obj:4: face refers to vertex 9"),
            "{message}"
        );
    }

    #[test]
    fn non_finite_values_and_empty_files_are_errors() {
        let error = parse("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n").unwrap_err();
        assert!(
            matches!(
                &error,
                ObjError::Mesh {
                    line: Some(2),
                    error: MeshError::NonFinite {
                        what: "position",
                        ..
                    },
                    ..
                }
            ),
            "{error:?}"
        );
        assert!(
            error.to_string().starts_with("test.obj:2: position"),
            "{error}"
        );
        let error = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn inf 0 1\nf 1//1 2//1 3//1\n").unwrap_err();
        assert!(
            matches!(error, ObjError::Mesh { line: Some(4), .. }),
            "{error:?}"
        );
        for text in ["", "# nothing\n", "v 0 0 0\nv 1 0 0\nl 1 2\n"] {
            assert_eq!(
                parse(text),
                Err(ObjError::NoFaces {
                    path: "test.obj".into()
                })
            );
        }
    }
}
