//! glTF meshes as lucent triangle meshes: each primitive of mode TRIANGLES, TRIANGLE_STRIP or
//! TRIANGLE_FAN (indexed or not) becomes one [`TriangleMesh`] with its positions, normals and
//! first texture coordinates (TEXCOORD_0; glTF's v runs down the image, lucent's up, so v
//! becomes 1 - v). A primitive without normals is shaded flat, as the glTF specification asks.
//! Points and lines are skipped with a warning.

use super::accessors;
use super::document::Document;
use crate::format::LoadError;
use crate::shape::TriangleMesh;
use glam::{Vec2, Vec3};
use gltf::mesh::{Mode, Semantic};

/// One drawable primitive.
pub struct Part {
    pub mesh: TriangleMesh,
    /// Vertex normals were given: interpolate them.
    pub smooth: bool,
    /// `materials[i]`, or None for glTF's default material.
    pub material: Option<usize>,
}

/// A glTF mesh's drawable primitives, and warnings about the others.
pub struct MeshParts {
    pub parts: Vec<Part>,
    pub warnings: Vec<String>,
}

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

/// The triangles of a vertex sequence in the primitive's mode (degenerate ones dropped later
/// by the mesh; strips alternate their winding so every triangle faces the same way).
pub fn triangles_of(mode: Mode, sequence: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::Triangles => sequence
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
        Mode::TriangleStrip => (0..sequence.len().saturating_sub(2))
            .map(|i| {
                let (a, b, c) = (sequence[i], sequence[i + 1], sequence[i + 2]);
                if i % 2 == 0 {
                    [a, b, c]
                } else {
                    [b, a, c]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..sequence.len().saturating_sub(1))
            .map(|i| [sequence[0], sequence[i], sequence[i + 1]])
            .collect(),
        _ => Vec::new(),
    }
}

/// Reads `meshes[index]`.
pub fn read(document: &Document, mesh: &gltf::Mesh) -> Result<MeshParts, LoadError> {
    let mut parts = Vec::new();
    let mut warnings = Vec::new();
    for primitive in mesh.primitives() {
        let at = format!("meshes[{}].primitives[{}]", mesh.index(), primitive.index());
        let mode = primitive.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            warnings.push(format!(
                "{at}: mode {} skipped (only triangles are rendered)",
                mode_name(mode)
            ));
            continue;
        }
        let Some(position) = primitive.get(&Semantic::Positions) else {
            return Err(document.error(&format!("{at}.attributes"), "no POSITION attribute"));
        };
        let positions: Vec<Vec3> =
            accessors::floats::<3>(document, &position, &format!("{at}.attributes.POSITION"))?
                .into_iter()
                .map(Vec3::from)
                .collect();
        let count = positions.len();
        let attribute =
            |semantic: Semantic, name: &str| -> Result<Option<gltf::Accessor>, LoadError> {
                let Some(accessor) = primitive.get(&semantic) else {
                    return Ok(None);
                };
                if accessor.count() != count {
                    return Err(document.error(
                        &format!("{at}.attributes.{name}"),
                        format!(
                            "accessors[{}] has {} elements, POSITION has {count}",
                            accessor.index(),
                            accessor.count()
                        ),
                    ));
                }
                Ok(Some(accessor))
            };
        let normals: Vec<Vec3> = match attribute(Semantic::Normals, "NORMAL")? {
            Some(a) => accessors::floats::<3>(document, &a, &format!("{at}.attributes.NORMAL"))?
                .into_iter()
                .map(|n| Vec3::from(n).normalize_or_zero())
                .collect(),
            None => Vec::new(),
        };
        let uvs: Vec<Vec2> = match attribute(Semantic::TexCoords(0), "TEXCOORD_0")? {
            Some(a) => {
                accessors::floats::<2>(document, &a, &format!("{at}.attributes.TEXCOORD_0"))?
                    .into_iter()
                    .map(|[u, v]| Vec2::new(u, 1.0 - v))
                    .collect()
            }
            None => Vec::new(),
        };
        let sequence: Vec<u32> = match primitive.indices() {
            Some(a) => {
                let indices_at = format!("{at}.indices");
                let values = accessors::indices(document, &a, &indices_at)?;
                if let Some(&bad) = values.iter().find(|&&i| i as usize >= count) {
                    return Err(document.error(
                        &indices_at,
                        format!("index {bad} out of range: POSITION has {count} vertices"),
                    ));
                }
                values
            }
            None => (0..count as u32).collect(),
        };
        let indices = triangles_of(mode, &sequence);
        if indices.is_empty() {
            warnings.push(format!("{at}: no triangles"));
            continue;
        }
        let smooth = !normals.is_empty();
        let mesh = TriangleMesh::new(positions, normals, uvs, indices)
            .map_err(|e| document.error(&format!("{at}.attributes"), e.to_string()))?;
        parts.push(Part {
            mesh,
            smooth,
            material: primitive.material().index(),
        });
    }
    Ok(MeshParts { parts, warnings })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_make_consistently_wound_triangles() {
        let s = [0, 1, 2, 3, 4];
        assert_eq!(
            triangles_of(Mode::TriangleStrip, &s),
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]
        );
        assert_eq!(
            triangles_of(Mode::TriangleFan, &s),
            vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]
        );
        assert_eq!(triangles_of(Mode::Triangles, &s), vec![[0, 1, 2]]);
        assert!(triangles_of(Mode::Lines, &s).is_empty());
    }
}
