//! Wavefront OBJ meshes (geometry only), read line by line into one [`TriangleMesh`].
//!
//! Read: `v x y z [w]` positions (divided by w; `v x y z r g b` colours are accepted and
//! ignored), `vn` normals, `vt u v` texture coordinates and `f` faces, whose vertex references
//! `p`, `p/t`, `p//n` or `p/t/n` count from 1 (negative: back from the latest vertex).
//! Polygons with more than three vertices are split into triangle fans. Every object and group
//! of the file goes into the one mesh; materials (`mtllib`, `usemtl`), points (`p`) and
//! polylines (`l`) are ignored. Within an object (from one `o` or `g` line with faces before
//! it to the next) a vertex is a distinct (position, uv, normal) reference triple, numbered in
//! the order the faces first name it, so positions are repeated where faces give them
//! different normals or uvs (bitwise equal, which keeps the mesh watertight); a face may name
//! a vertex defined later in its object. Normals (uvs) are kept only when every face vertex
//! has one; otherwise the mesh has none and smooth shading computes them. These are the
//! readings of the `tobj` crate, which lucent used before.
//!
//! The file is streamed (gzip-compressed ones decompressed on the fly): what is held is the
//! file's vertex data, the current object's triangles (36 bytes each) and the mesh being built,
//! never the text, nor a structure per face.
//!
//! Scene syntax: `mesh: { file: "teapot.obj", smooth: true }` (see [`crate::shape::TriangleMesh`]).

use crate::format::number::parse_f32;
use crate::shape::{MeshError, TriangleMesh};
use crate::word_hash::BuildWordHasher;
use glam::{Vec2, Vec3};
use std::collections::hash_map::{Entry, HashMap};
use std::io::{BufRead, BufReader};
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
    let file = crate::format::open(path).map_err(|e| ObjError::Read {
        path: path.to_path_buf(),
        message: match e {
            crate::format::LoadError::File { message, .. } => message,
            other => other.to_string(),
        },
    })?;
    read_obj(BufReader::with_capacity(1 << 16, file), path)
}

/// Parses OBJ text; `path` only names the source in errors.
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<TriangleMesh, ObjError> {
    read_obj(bytes, path)
}

/// The line-by-line reading of [`load_obj`] and [`parse_obj`].
fn read_obj(mut reader: impl BufRead, path: &Path) -> Result<TriangleMesh, ObjError> {
    let mut obj = Reader::new(path);
    let mut buffer = Vec::new();
    loop {
        buffer.clear();
        let read = reader
            .read_until(b'\n', &mut buffer)
            .map_err(|e| ObjError::Read {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        if read == 0 {
            break;
        }
        obj.line += 1;
        let mut text = &buffer[..];
        if let Some(rest) = text.strip_suffix(b"\n") {
            text = rest.strip_suffix(b"\r").unwrap_or(rest);
        }
        let text = std::str::from_utf8(text)
            .map_err(|_| obj.parse_error("cannot read the line: not UTF-8 text"))?;
        obj.read_line(text)?;
    }
    obj.end_object()?;
    obj.finish()
}

/// What a face corner names: its position, uv and normal, counted from 0 ([`NONE`]: none given).
type Corner = [u32; 3];
const NONE: u32 = u32::MAX;
const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];

const BAD_VERTEX: &str = "bad vertex: expected `v x y z` with numbers";
const BAD_COLOUR: &str = "bad vertex: expected `v x y z`, `v x y z w` or `v x y z r g b`";
const BAD_NORMAL: &str = "bad normal: expected `vn x y z` with numbers";
const BAD_UV: &str = "bad texture coordinate: expected `vt u v` with numbers";
const BAD_FACE: &str =
    "bad face: expected `f` and vertex references such as `1`, `1/2`, `1//3` or `1/2/3`";

/// The state of one reading.
struct Reader<'a> {
    path: &'a Path,
    /// The line being read, from 1.
    line: usize,
    /// The file's `v`, `vt` and `vn` values so far.
    positions: Vec<Vec3>,
    uvs: Vec<Vec2>,
    normals: Vec<Vec3>,
    /// The current object's triangles (fans of its faces) and each one's line.
    triangles: Vec<[Corner; 3]>,
    triangle_lines: Vec<u32>,
    /// A face's corners, kept to reuse the allocation.
    face: Vec<Corner>,
    /// The current object's vertices by what their corners name, and their numbers.
    numbers: HashMap<Corner, u32, BuildWordHasher>,
    mesh: TriangleMesh,
    /// Every vertex so far has a normal (a uv); once one has not, none are kept.
    every_normal: bool,
    every_uv: bool,
    /// The first `v`, `vn` or `vt` line with a value that is not finite, to name in the mesh's
    /// error.
    first_non_finite: Option<usize>,
}

impl<'a> Reader<'a> {
    fn new(path: &'a Path) -> Reader<'a> {
        Reader {
            path,
            line: 0,
            positions: Vec::new(),
            uvs: Vec::new(),
            normals: Vec::new(),
            triangles: Vec::new(),
            triangle_lines: Vec::new(),
            face: Vec::new(),
            numbers: HashMap::default(),
            mesh: TriangleMesh::default(),
            every_normal: true,
            every_uv: true,
            first_non_finite: None,
        }
    }

    fn parse_error(&self, message: &str) -> ObjError {
        ObjError::Parse {
            path: self.path.to_path_buf(),
            line: self.line,
            message: message.to_string(),
        }
    }

    fn read_line(&mut self, text: &str) -> Result<(), ObjError> {
        // Words split at Unicode whitespace (as tobj split them), by bytes on ASCII lines.
        if text.is_ascii() {
            self.read_words(text, AsciiWords { text, at: 0 })
        } else {
            self.read_words(text, text.split_whitespace())
        }
    }

    fn read_words<'w>(
        &mut self,
        text: &str,
        mut words: impl Iterator<Item = &'w str>,
    ) -> Result<(), ObjError> {
        match words.next() {
            Some("v") => {
                let xyz = self.floats::<3>(&mut words, BAD_VERTEX)?;
                let mut position = Vec3::from_array(xyz);
                let extra = [words.next(), words.next(), words.next(), words.next()];
                match extra {
                    [None, ..] => {}
                    [Some(w), None, ..] => {
                        let w = parse_f32(w).ok_or_else(|| self.parse_error(BAD_VERTEX))?;
                        if w == 0.0 {
                            return Err(self.parse_error("vertex with weight w = 0"));
                        }
                        position = Vec3::new(position.x / w, position.y / w, position.z / w);
                    }
                    // Three colour components, no more.
                    [Some(_), Some(_), Some(_), None] => {}
                    _ => return Err(self.parse_error(BAD_COLOUR)),
                }
                self.note_non_finite(&xyz, extra.into_iter().flatten());
                self.positions.push(position);
            }
            Some("vt") => {
                let uv = self.floats::<2>(&mut words, BAD_UV)?;
                self.note_non_finite(&uv, words);
                self.uvs.push(Vec2::from_array(uv));
            }
            Some("vn") => {
                let n = self.floats::<3>(&mut words, BAD_NORMAL)?;
                self.note_non_finite(&n, words);
                self.normals.push(Vec3::from_array(n));
            }
            Some("f") => self.read_face(words)?,
            Some("o" | "g") => self.end_object()?,
            Some("usemtl") => {
                // The name is what follows the first space (as tobj reads it).
                let name = text.split_once(' ').map_or("", |(_, rest)| rest.trim());
                if name.is_empty() {
                    return Err(self.parse_error("`usemtl` without a material name"));
                }
            }
            // Comments, materials, points, polylines, smoothing groups and the rest.
            _ => {}
        }
        Ok(())
    }

    /// The next N words as numbers, else the error `message`.
    fn floats<'w, const N: usize>(
        &self,
        words: &mut impl Iterator<Item = &'w str>,
        message: &str,
    ) -> Result<[f32; N], ObjError> {
        let mut values = [0.0; N];
        for value in &mut values {
            *value = words
                .next()
                .and_then(parse_f32)
                .ok_or_else(|| self.parse_error(message))?;
        }
        Ok(values)
    }

    /// Remembers this line if one of `values`, or a number among the other words, is not
    /// finite (the first such line only).
    fn note_non_finite<'w>(&mut self, values: &[f32], rest: impl Iterator<Item = &'w str>) {
        if self.first_non_finite.is_some() {
            return;
        }
        let mut rest = rest;
        if values.iter().any(|v| !v.is_finite())
            || rest.any(|w| parse_f32(w).is_some_and(|v| !v.is_finite()))
        {
            self.first_non_finite = Some(self.line);
        }
    }

    /// A face's corners, its triangles added to the object's as a fan from its first corner;
    /// a face of one or two corners is a point or a line, ignored.
    fn read_face<'w>(&mut self, words: impl Iterator<Item = &'w str>) -> Result<(), ObjError> {
        let mut face = std::mem::take(&mut self.face);
        face.clear();
        for word in words {
            face.push(self.corner(word)?);
        }
        if face.is_empty() {
            return Err(self.parse_error(BAD_FACE));
        }
        let line = u32::try_from(self.line).unwrap_or(u32::MAX);
        for pair in face.windows(2).skip(1) {
            self.triangles.push([face[0], pair[0], pair[1]]);
            self.triangle_lines.push(line);
        }
        self.face = face;
        Ok(())
    }

    /// One vertex reference (`p`, `p/t`, `p//n`, `p/t/n`). A negative number counts back from
    /// the values defined so far; a positive one is checked when its object ends, against the
    /// values defined by then. A uv or normal reference 0, or a negative one while the file
    /// has no uvs (normals), names none.
    fn corner(&self, word: &str) -> Result<Corner, ObjError> {
        let mut corner = [NONE; 3];
        let mut parts = word.as_bytes();
        for (kind, slot) in corner.iter_mut().enumerate() {
            // The part up to the next '/', or the rest of the word.
            let end = parts.iter().position(|&b| b == b'/').unwrap_or(parts.len());
            let (part, rest) = parts.split_at(end);
            if !part.is_empty() {
                let index = parse_integer(part).ok_or_else(|| self.parse_error(BAD_FACE))?;
                *slot = self.resolve(kind, index)?;
            }
            match rest.split_first() {
                None => return Ok(corner),
                Some((_, after)) => parts = after,
            }
        }
        // A fourth part.
        Err(self.parse_error(BAD_FACE))
    }

    /// Reference `index` to a value of `kind` (position, uv, normal) as a number from 0.
    #[inline]
    fn resolve(&self, kind: usize, index: i64) -> Result<u32, ObjError> {
        let count = [self.positions.len(), self.uvs.len(), self.normals.len()][kind];
        match index {
            // Beyond any count: no file holds 2^32 values.
            1..0xFFFF_FFFF => Ok((index - 1) as u32),
            0 if kind != 0 => Ok(NONE),
            i if i < 0 => match count.checked_sub(i.unsigned_abs() as usize) {
                Some(k) => Ok(k as u32),
                None if kind != 0 && count == 0 => Ok(NONE),
                None => Err(self.bad_reference(self.line, kind, index, " before it")),
            },
            _ => Err(self.bad_reference(self.line, kind, index, "")),
        }
    }

    #[cold]
    /// The error of reference `index` to a value of `kind` on line `line`.
    fn bad_reference(&self, line: usize, kind: usize, index: i64, before: &str) -> ObjError {
        let what = KINDS[kind];
        let message = if index == 0 {
            format!("face refers to {what} 0, but OBJ counts from 1")
        } else {
            let count = [self.positions.len(), self.uvs.len(), self.normals.len()][kind];
            format!("face refers to {what} {index}, but only {count} are defined{before}")
        };
        ObjError::IndexOutOfRange {
            path: self.path.to_path_buf(),
            line: Some(line),
            message,
        }
    }

    /// The object's triangles into the mesh: their references checked against the values
    /// defined by now, each distinct corner a vertex.
    fn end_object(&mut self) -> Result<(), ObjError> {
        if self.triangles.is_empty() {
            return Ok(());
        }
        let counts = [self.positions.len(), self.uvs.len(), self.normals.len()];
        for (triangle, &line) in self.triangles.iter().zip(&self.triangle_lines) {
            for corner in triangle {
                for (kind, &index) in corner.iter().enumerate() {
                    let count = counts[kind];
                    if index != NONE && (kind == 0 || count > 0) && index as usize >= count {
                        let index = i64::from(index) + 1;
                        return Err(self.bad_reference(line as usize, kind, index, ""));
                    }
                }
            }
        }
        let too_many = || ObjError::Read {
            path: self.path.to_path_buf(),
            message: "more than 2^32 vertices: too many for 32-bit indices".into(),
        };
        self.numbers.clear();
        for triangle in &self.triangles {
            let mut numbers = [0u32; 3];
            for (number, corner) in numbers.iter_mut().zip(triangle) {
                *number = match self.numbers.entry(*corner) {
                    Entry::Occupied(seen) => *seen.get(),
                    Entry::Vacant(new) => {
                        let next = u32::try_from(self.mesh.positions.len())
                            .ok()
                            .filter(|&n| n != NONE)
                            .ok_or_else(too_many)?;
                        let [p, t, n] = corner.map(|i| i as usize);
                        // Checked above: every position reference is in range.
                        self.mesh
                            .positions
                            .push(self.positions.get(p).copied().unwrap_or_default());
                        match self.uvs.get(t) {
                            Some(&uv) if self.every_uv => self.mesh.uvs.push(uv),
                            _ => self.every_uv = false,
                        }
                        match self.normals.get(n) {
                            Some(&normal) if self.every_normal => self.mesh.normals.push(normal),
                            _ => self.every_normal = false,
                        }
                        *new.insert(next)
                    }
                };
            }
            self.mesh.indices.push(numbers);
        }
        if !self.every_uv {
            self.mesh.uvs = Vec::new();
        }
        if !self.every_normal {
            self.mesh.normals = Vec::new();
        }
        self.triangles.clear();
        self.triangle_lines.clear();
        Ok(())
    }

    fn finish(self) -> Result<TriangleMesh, ObjError> {
        let mesh = self.mesh;
        if mesh.indices.is_empty() {
            return Err(ObjError::NoFaces {
                path: self.path.to_path_buf(),
            });
        }
        TriangleMesh::new(mesh.positions, mesh.normals, mesh.uvs, mesh.indices).map_err(|error| {
            ObjError::Mesh {
                path: self.path.to_path_buf(),
                line: self.first_non_finite,
                error,
            }
        })
    }
}

/// The words of an ASCII line between ASCII whitespace, as `split_ascii_whitespace` gives
/// them, in one pass over the bytes.
struct AsciiWords<'a> {
    text: &'a str,
    at: usize,
}

impl<'a> Iterator for AsciiWords<'a> {
    type Item = &'a str;

    #[inline]
    fn next(&mut self) -> Option<&'a str> {
        let bytes = self.text.as_bytes();
        let mut i = self.at;
        while bytes.get(i).is_some_and(u8::is_ascii_whitespace) {
            i += 1;
        }
        let start = i;
        while bytes.get(i).is_some_and(|b| !b.is_ascii_whitespace()) {
            i += 1;
        }
        self.at = i;
        // Cut at ASCII bytes, so at character boundaries.
        (i > start).then(|| self.text.get(start..i)).flatten()
    }
}

/// A decimal integer with an optional sign, as `i64::from_str` reads it; None where that fails.
fn parse_integer(bytes: &[u8]) -> Option<i64> {
    let (negative, digits) = match bytes.split_first()? {
        (b'-', rest) => (true, rest),
        (b'+', rest) => (false, rest),
        _ => (false, bytes),
    };
    if digits.is_empty() {
        return None;
    }
    let mut value: i64 = 0;
    for &b in digits {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        // Accumulated negatively, so that i64::MIN is read too.
        value = value.checked_mul(10)?.checked_sub(i64::from(d))?;
    }
    if negative {
        Some(value)
    } else {
        value.checked_neg()
    }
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

    /// The mesh tobj (the reader lucent used before its own) makes of `text`, merged as
    /// lucent merged it then; None where tobj gives an error.
    fn tobj_mesh(text: &str) -> Option<TriangleMesh> {
        let options = tobj::LoadOptions {
            single_index: true,
            triangulate: true,
            ignore_points: true,
            ignore_lines: true,
        };
        let no_materials = |_: &Path| Err(tobj::LoadError::OpenFileFailed);
        let (models, _) = tobj::load_obj_buf(&mut text.as_bytes(), &options, no_materials).ok()?;
        let with_normals = models
            .iter()
            .all(|m| m.mesh.normals.len() == m.mesh.positions.len());
        let with_uvs = models
            .iter()
            .all(|m| m.mesh.texcoords.len() / 2 == m.mesh.positions.len() / 3);
        let mut mesh = TriangleMesh::default();
        for m in models.iter().map(|m| &m.mesh) {
            let offset = mesh.positions.len() as u32;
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
                mesh.indices
                    .push([c[0] + offset, c[1] + offset, c[2] + offset]);
            }
        }
        (!mesh.indices.is_empty()).then_some(mesh)
    }

    /// A random OBJ file of one to three objects: positions (some with a weight, or all with
    /// colours), uvs and normals between faces of three to five corners, every reference form,
    /// negative references, uv and normal references where there are none, references past
    /// the end (some to values defined later in the object), faces without normals among
    /// faces with them.
    fn random_obj(rng: &mut crate::rng::Rng) -> String {
        let mut pick = |n: u32| rng.next_u32() % n;
        let coloured = pick(4) == 0;
        let mut text = String::new();
        let (mut v, mut vt, mut vn) = (0i64, 0i64, 0i64);
        for object in 0..1 + pick(3) {
            if object > 0 || pick(2) == 0 {
                text.push_str(if pick(2) == 0 {
                    "o part\n"
                } else {
                    "g group\n"
                });
            }
            for _ in 0..3 + pick(12) {
                match pick(10) {
                    0..=3 => {
                        let c = [pick(7), pick(7), pick(7)].map(|k| k as f32 * 0.5 - 1.5);
                        text.push_str(&format!("v {} {} {}", c[0], c[1], c[2]));
                        if coloured {
                            text.push_str(" 0.5 0.25 1");
                        } else if pick(8) == 0 {
                            text.push_str(" 2");
                        }
                        text.push('\n');
                        v += 1;
                    }
                    4 => {
                        text.push_str(&format!("vt {} {}\n", pick(4), pick(4)));
                        vt += 1;
                    }
                    5 => {
                        text.push_str(&format!("vn 0 {} 1\n", pick(3)));
                        vn += 1;
                    }
                    _ => {
                        let form = pick(4);
                        let reference = |count: i64, pick: &mut dyn FnMut(u32) -> u32| {
                            // Now and then one past the values so far: defined later in
                            // the object, or never.
                            let k = if count > 0 && pick(30) != 0 {
                                pick(count as u32) as i64
                            } else {
                                count + pick(2) as i64
                            };
                            if count > 0 && pick(3) == 0 {
                                (-(k.min(count - 1) + 1)).to_string()
                            } else {
                                (k + 1).to_string()
                            }
                        };
                        text.push('f');
                        for _ in 0..3 + pick(3) {
                            let p = reference(v, &mut pick);
                            let corner = match form {
                                0 => p,
                                1 => format!("{p}/{}", reference(vt, &mut pick)),
                                2 => format!("{p}//{}", reference(vn, &mut pick)),
                                _ => format!(
                                    "{p}/{}/{}",
                                    reference(vt, &mut pick),
                                    reference(vn, &mut pick)
                                ),
                            };
                            text.push(' ');
                            text.push_str(&corner);
                        }
                        text.push('\n');
                    }
                }
            }
        }
        text
    }

    #[test]
    fn the_reader_reads_what_tobj_read() {
        let mut rng = crate::rng::Rng::new(31, 7);
        let (mut meshes, mut errors) = (0, 0);
        for case in 0..3000 {
            let text = random_obj(&mut rng);
            let ours = parse(&text).ok();
            let theirs = tobj_mesh(&text);
            match (&ours, &theirs) {
                (Some(a), Some(b)) => {
                    assert_eq!(
                        (&a.positions, &a.normals, &a.uvs, &a.indices),
                        (&b.positions, &b.normals, &b.uvs, &b.indices),
                        "case {case}:\n{text}"
                    );
                    meshes += 1;
                }
                (None, None) => errors += 1,
                _ => panic!(
                    "case {case}: ours {:?}, tobj's {:?}\n{text}",
                    ours.is_some(),
                    theirs.is_some()
                ),
            }
        }
        // Both kinds of outcome are exercised.
        assert!(
            meshes > 500 && errors > 300,
            "{meshes} meshes, {errors} errors"
        );
    }

    #[test]
    fn integers_read_as_the_standard_library_reads_them() {
        let cases = [
            "0",
            "7",
            "-3",
            "+12",
            "-0",
            "",
            "-",
            "+",
            "1a",
            " 1",
            "1 ",
            "--1",
            "9223372036854775807",
            "9223372036854775808",
            "-9223372036854775808",
            "-9223372036854775809",
            "00012",
        ];
        for case in cases {
            assert_eq!(
                parse_integer(case.as_bytes()),
                case.parse::<i64>().ok(),
                "{case:?}"
            );
        }
    }

    #[test]
    fn unicode_whitespace_separates_words_as_ascii_does() {
        // An ideographic space and a no-break space, as tobj's split read them.
        let text = "v 0\u{3000}0 0\nv 1 0\u{a0}0\nv 0 1 0\nf 1 2 3\n";
        let mesh = parse(text).expect("a mesh");
        assert_eq!(mesh.positions, [Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_eq!(Some(mesh), tobj_mesh(text));
    }

    #[test]
    fn ascii_words_are_those_of_split_ascii_whitespace() {
        for text in [
            "",
            "  ",
            "v",
            " v  1\t2\r",
            "f 1/2/3 4//5\x0c 6 ",
            "\t\ta b  c",
        ] {
            let ours: Vec<&str> = AsciiWords { text, at: 0 }.collect();
            assert_eq!(
                ours,
                text.split_ascii_whitespace().collect::<Vec<_>>(),
                "{text:?}"
            );
        }
    }
}
