//! Triangle meshes (inline or from an OBJ or PLY file, with tangents for normal maps) and height fields (from an image or a function
//! sampled over the unit square).

use super::loader::Loader;
use super::source::parse_expression;
use super::spec::{self, ObjectSpec};
use super::values::Located;
use crate::format::LoadError;
use crate::shape::{HeightField, Shape, TriangleMesh};
use glam::{Affine3A, Vec2, Vec4};

impl Loader {
    pub(super) fn height_field(
        &self,
        spec: &spec::HeightFieldSpec,
        file: usize,
    ) -> Result<HeightField, LoadError> {
        let source = &self.sources[file];
        let field = match (&spec.image, &spec.function) {
            (Some(path), None) => {
                let full = source.directory().join(&path.value);
                HeightField::from_image(&full).map_err(|e| {
                    source.error_at(path, format!("cannot load the height field: {e}"))
                })?
            }
            (None, Some(function)) => {
                let expression = parse_expression(source, function, &spec.parameters)?;
                let [columns, rows] =
                    [spec.resolution[0].0 as usize, spec.resolution[1].0 as usize];
                if columns < 2 || rows < 2 || columns * rows > 1 << 26 {
                    return Err(source.error_at(
                        function,
                        format!(
                            "a height field needs 2 to 8192 samples a side, got {columns} x {rows}"
                        ),
                    ));
                }
                let mut heights = Vec::with_capacity(columns * rows);
                for j in 0..rows {
                    for i in 0..columns {
                        let x = i as f64 / (columns - 1) as f64;
                        let y = j as f64 / (rows - 1) as f64;
                        heights.push(expression.eval([x, y, 0.0]) as f32);
                    }
                }
                if let Some(bad) = heights.iter().position(|h| !h.is_finite()) {
                    return Err(source.error_at(
                        function,
                        format!(
                            "the function is not finite at x = {}, y = {}",
                            (bad % columns) as f64 / (columns - 1) as f64,
                            (bad / columns) as f64 / (rows - 1) as f64
                        ),
                    ));
                }
                HeightField::from_samples(columns, rows, heights).ok_or_else(|| {
                    source.error_at(function, "invalid height field samples".into())
                })?
            }
            _ => {
                return Err(LoadError::File {
                    path: source.path.clone(),
                    message: "a height field needs either `image` or `function`".into(),
                })
            }
        };
        let field = field.with_smooth(spec.smooth);
        Ok(match spec.water_level {
            Some(level) => field.with_water_level(level.0),
            None => field,
        })
    }

    pub(super) fn mesh(
        &mut self,
        spec: &spec::MeshSpec,
        m: Affine3A,
        file: usize,
        object: &Located<ObjectSpec>,
    ) -> Result<Vec<Shape>, LoadError> {
        let source = &self.sources[file];
        let (mesh, given_tangents) = match (&spec.file, &spec.vertices, &spec.triangles) {
            (Some(path), None, None) => {
                if spec.normals.is_some()
                    || spec.uvs.is_some()
                    || spec.colors.is_some()
                    || spec.tangents.is_some()
                {
                    return Err(source.error_at(
                        object,
                        "a mesh read from a file takes its normals, uvs, colours and tangents from the file"
                            .into(),
                    ));
                }
                let full = source.directory().join(&path.value);
                read_mesh_file(&full)
                    .map_err(|e| source.error_at(path, format!("cannot load the mesh: {e}")))?
            }
            (None, Some(vertices), Some(triangles)) => (
                TriangleMesh::new(
                    vertices.iter().map(|v| v.vec3()).collect(),
                    spec.normals
                        .as_deref()
                        .unwrap_or(&[])
                        .iter()
                        .map(|n| n.vec3())
                        .collect(),
                    spec.uvs
                        .as_deref()
                        .unwrap_or(&[])
                        .iter()
                        .map(|[u, v]| Vec2::new(u.0, v.0))
                        .collect(),
                    triangles.clone(),
                )
                .and_then(|mesh| {
                    mesh.with_colors(
                        spec.colors
                            .as_deref()
                            .unwrap_or(&[])
                            .iter()
                            .map(|c| c.vec3())
                            .collect(),
                    )
                })
                .map_err(|e| source.error_at(object, format!("invalid mesh: {e}")))?,
                inline_tangents(spec, vertices.len())
                    .map_err(|e| source.error_at(object, format!("invalid mesh: {e}")))?,
            ),
            _ => {
                return Err(source.error_at(
                    object,
                    "a mesh needs either `file` or both `vertices` and `triangles`".into(),
                ))
            }
        };
        // Tangents for normal maps: the data's, else computed from the uvs where the object's
        // material has a normal map (as the glTF reader does without TANGENT).
        let tangents = if !spec.smooth {
            Vec::new()
        } else if !given_tangents.is_empty() {
            given_tangents
        } else if self.normal_mapped {
            mesh.computed_tangents().unwrap_or_default()
        } else {
            Vec::new()
        };
        let (triangles, skipped) = mesh.triangles_with_tangents(&m, spec.smooth, &tangents);
        if skipped > 0 {
            self.warn(
                file,
                object.line,
                format!("{skipped} degenerate mesh triangles (no area) skipped"),
            );
        }
        Ok(triangles.into_iter().map(Shape::Triangle).collect())
    }
}

/// An inline mesh's `tangents`: one per vertex, or none.
fn inline_tangents(spec: &spec::MeshSpec, vertices: usize) -> Result<Vec<Vec4>, String> {
    let Some(tangents) = &spec.tangents else {
        return Ok(Vec::new());
    };
    if tangents.len() != vertices {
        return Err(format!(
            "{} tangents for {vertices} vertices: give one tangent per vertex",
            tangents.len()
        ));
    }
    Ok(tangents
        .iter()
        .map(|[x, y, z, w]| Vec4::new(x.0, y.0, z.0, w.0))
        .collect())
}

/// An OBJ or PLY mesh file, told apart by its first bytes (`ply`) or its name, and the PLY
/// file's vertex tangents (none for OBJ).
fn read_mesh_file(path: &std::path::Path) -> Result<(TriangleMesh, Vec<Vec4>), String> {
    let is_ply = crate::format::Format::detect(path).is_ok_and(|f| f == crate::format::Format::Ply);
    if is_ply {
        // The PLY reader's message already names the file.
        crate::format::ply::read_ply_with_tangents(path).map_err(|e| match e {
            LoadError::File { message, .. } => message,
            other => other.to_string(),
        })
    } else {
        crate::format::obj::load_obj(path)
            .map(|mesh| (mesh, Vec::new()))
            .map_err(|e| e.to_string())
    }
}
