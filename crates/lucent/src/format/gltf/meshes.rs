//! glTF meshes as lucent triangle meshes: each primitive of mode TRIANGLES, TRIANGLE_STRIP or
//! TRIANGLE_FAN (indexed or not) becomes one [`TriangleMesh`] with its positions, normals,
//! texture coordinates (the TEXCOORD set its material's textures read, [`UvUse`]; glTF's v runs
//! down the image, lucent's up, so v becomes 1 - v) and COLOR_0 (linear RGB, and a VEC4's
//! alpha where some vertex's is below 1: it multiplies the material's alpha coverage). A normal-mapped primitive gets tangents: its TANGENT attribute, else tangents
//! computed from the uvs ([`TriangleMesh::computed_tangents`], not MikkTSpace). A primitive
//! without normals is shaded flat, as the glTF specification asks (its TANGENT is then
//! ignored, as the specification says; the normal map's frame is each triangle's dP/du).
//! Points and lines are skipped with a warning.

use super::accessors;
use super::document::Document;
use super::materials::UvUse;
use crate::format::LoadError;
use crate::shape::TriangleMesh;
use glam::{Vec2, Vec3, Vec4};
use gltf::mesh::{Mode, Semantic};

/// One drawable primitive.
pub struct Part {
    pub mesh: TriangleMesh,
    /// Vertex normals were given: interpolate them.
    pub smooth: bool,
    /// `materials[i]`, or None for glTF's default material.
    pub material: Option<usize>,
    /// One per position for a normal-mapped smooth primitive (glTF's TANGENT convention),
    /// else empty.
    pub tangents: Vec<Vec4>,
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

/// Reads `meshes[index]`; `uv_use` says which TEXCOORD set a material reads and whether it
/// maps normals.
pub fn read(
    document: &Document,
    mesh: &gltf::Mesh,
    uv_use: impl Fn(Option<usize>) -> UvUse,
) -> Result<MeshParts, LoadError> {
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
        let material = primitive.material().index();
        let uses = uv_use(material);
        let uv_name = format!("TEXCOORD_{}", uses.set);
        let uvs: Vec<Vec2> = match attribute(Semantic::TexCoords(uses.set), &uv_name)? {
            Some(a) => accessors::floats::<2>(document, &a, &format!("{at}.attributes.{uv_name}"))?
                .into_iter()
                .map(|[u, v]| Vec2::new(u, 1.0 - v))
                .collect(),
            None => {
                if uses.set != 0 {
                    warnings.push(format!(
                        "{at}.attributes: no {uv_name}, which the material's textures read"
                    ));
                }
                Vec::new()
            }
        };
        let mut alphas: Vec<f32> = Vec::new();
        let colors: Vec<Vec3> = match attribute(Semantic::Colors(0), "COLOR_0")? {
            Some(a) => {
                let used_at = format!("{at}.attributes.COLOR_0");
                if a.dimensions().multiplicity() == 4 {
                    let rgba = accessors::floats::<4>(document, &a, &used_at)?;
                    // Opaque vertex colours (every alpha 1) keep the material as it was.
                    if rgba.iter().any(|c| c[3] != 1.0) {
                        alphas = rgba.iter().map(|c| c[3]).collect();
                    }
                    rgba.into_iter().map(|c| Vec4::from(c).truncate()).collect()
                } else {
                    accessors::floats::<3>(document, &a, &used_at)?
                        .into_iter()
                        .map(Vec3::from)
                        .collect()
                }
            }
            None => Vec::new(),
        };
        let given_tangents: Vec<Vec4> = match attribute(Semantic::Tangents, "TANGENT")? {
            Some(a) if uses.normal_map && !normals.is_empty() => {
                accessors::floats::<4>(document, &a, &format!("{at}.attributes.TANGENT"))?
                    .into_iter()
                    .map(Vec4::from)
                    .collect()
            }
            _ => Vec::new(),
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
            .and_then(|m| m.with_colors(colors))
            .and_then(|m| m.with_alphas(alphas))
            .map_err(|e| document.error(&format!("{at}.attributes"), e.to_string()))?;
        let tangents = if !uses.normal_map || !smooth {
            Vec::new()
        } else if !given_tangents.is_empty() {
            if let Some(bad) = given_tangents.iter().position(|t| !t.is_finite()) {
                return Err(document.error(
                    &format!("{at}.attributes.TANGENT"),
                    format!("tangent {bad} is not finite"),
                ));
            }
            given_tangents
        } else {
            mesh.computed_tangents().unwrap_or_default()
        };
        parts.push(Part {
            mesh,
            smooth,
            material,
            tangents,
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
