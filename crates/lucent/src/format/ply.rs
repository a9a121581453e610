//! PLY triangle meshes (ascii, binary little and big endian), read with the `ply-rs-bw` crate
//! (maintained, all three encodings, any scalar type) into a [`TriangleMesh`].
//!
//! Read: the `vertex` element's `x y z`, optional `nx ny nz` normals and texture coordinates
//! (`u v`, `s t` or `texture_u texture_v`), each of any numeric type; the `face` element's
//! `vertex_indices` (or `vertex_index`) lists, polygons split into triangle fans; vertex colours
//! (`red green blue`, `r g b` or `diffuse_red ...`: integers sRGB-decoded, floats linear); a vertex
//! `alpha` (integers divided by their maximum, floats as they are), which an alpha-coverage
//! texture reads (what `lucent convert` writes for glTF's COLOR_0 alpha); vertex tangents
//! `tx ty tz tw` for normal maps ([`read_ply_with_tangents`]). Other elements and
//! properties (edges) are ignored. Gzip-compressed files are read transparently.
//! Used by Mitsuba's `<shape type="ply">`.

use crate::format::native::write::{number, vector};
use crate::format::{framing, LoadError, Loaded, Warning};
use crate::material::Material;
use crate::scene::Scene;
use crate::shape::{Shape, TriangleMesh};
use crate::texture::image::srgb_to_linear;
use crate::texture::{ColorSource, ColorTexture, MaterialTextures};
use glam::{Affine3A, Vec2, Vec3, Vec4};
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};
use std::path::Path;
use std::sync::Arc;

/// What [`read_ply`] gives: an indexed triangle mesh.
pub type MeshData = TriangleMesh;

/// Reads a PLY file as one mesh; errors name the file and the element.
pub fn read_ply(path: &Path) -> Result<MeshData, LoadError> {
    let bytes = crate::format::read_file(path)?;
    parse_ply(&bytes, path)
}

/// [`read_ply`] with the vertex tangents `tx ty tz tw` (glTF's TANGENT convention, what
/// `lucent convert` writes for a normal-mapped mesh), empty where the file has none.
pub fn read_ply_with_tangents(path: &Path) -> Result<(MeshData, Vec<Vec4>), LoadError> {
    let bytes = crate::format::read_file(path)?;
    parse_ply_with_tangents(&bytes, path)
}

/// Parses PLY data; `path` only names the source in errors.
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<MeshData, LoadError> {
    parse_ply_with_tangents(bytes, path).map(|(mesh, _)| mesh)
}

/// [`parse_ply`] with the vertex tangents (empty where the file has none).
pub fn parse_ply_with_tangents(
    bytes: &[u8],
    path: &Path,
) -> Result<(MeshData, Vec<Vec4>), LoadError> {
    let fail = |message: String| LoadError::File {
        path: path.to_path_buf(),
        message,
    };
    let parser = Parser::<DefaultElement>::new();
    let ply = parser
        .read_ply(&mut &bytes[..])
        .map_err(|e| fail(format!("not a readable PLY file: {e}")))?;
    let vertices = ply
        .payload
        .get("vertex")
        .ok_or_else(|| fail("no 'vertex' element".into()))?;
    let faces = ply
        .payload
        .get("face")
        .ok_or_else(|| fail("no 'face' element: not a mesh".into()))?;

    let mut positions = Vec::with_capacity(vertices.len());
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    let mut colors = Vec::new();
    let mut alphas = Vec::new();
    let mut tangents = Vec::new();
    let color_names = [
        ("red", "green", "blue"),
        ("r", "g", "b"),
        ("diffuse_red", "diffuse_green", "diffuse_blue"),
    ];
    let uv_names = [("u", "v"), ("s", "t"), ("texture_u", "texture_v")];
    for (index, vertex) in vertices.iter().enumerate() {
        let scalar = |name: &str| vertex.get(name).and_then(scalar_value);
        let (Some(x), Some(y), Some(z)) = (scalar("x"), scalar("y"), scalar("z")) else {
            return Err(fail(format!(
                "element 'vertex' {index}: needs numeric properties x, y and z"
            )));
        };
        positions.push(Vec3::new(x, y, z));
        if let (Some(nx), Some(ny), Some(nz)) = (scalar("nx"), scalar("ny"), scalar("nz")) {
            normals.push(Vec3::new(nx, ny, nz));
        }
        if let Some((u, v)) = uv_names
            .iter()
            .find_map(|(u, v)| Some((scalar(u)?, scalar(v)?)))
        {
            uvs.push(Vec2::new(u, v));
        }
        if let Some([Some(r), Some(g), Some(b)]) = color_names.iter().find_map(|(r, g, b)| {
            Some([vertex.get(*r)?, vertex.get(*g)?, vertex.get(*b)?].map(color_value))
        }) {
            colors.push(Vec3::new(r, g, b));
        }
        if let Some(a) = vertex.get("alpha").and_then(alpha_value) {
            alphas.push(a);
        }
        if let (Some(x), Some(y), Some(z), Some(w)) =
            (scalar("tx"), scalar("ty"), scalar("tz"), scalar("tw"))
        {
            let tangent = Vec4::new(x, y, z, w);
            if !tangent.is_finite() {
                return Err(fail(format!(
                    "element 'vertex' {index}: the tangent tx ty tz tw is not finite"
                )));
            }
            tangents.push(tangent);
        }
    }
    // A file either has them on every vertex (the header declares them for all) or not at all.
    if normals.len() != positions.len() {
        normals.clear();
    }
    if uvs.len() != positions.len() {
        uvs.clear();
    }
    if colors.len() != positions.len() {
        colors.clear();
    }
    if alphas.len() != positions.len() {
        alphas.clear();
    }
    if tangents.len() != positions.len() {
        tangents.clear();
    }

    let mut indices = Vec::with_capacity(faces.len());
    for (index, face) in faces.iter().enumerate() {
        let list = face
            .get("vertex_indices")
            .or_else(|| face.get("vertex_index"))
            .and_then(list_value)
            .ok_or_else(|| {
                fail(format!(
                    "element 'face' {index}: needs an integer list property vertex_indices"
                ))
            })?;
        if let Some(&bad) = list
            .iter()
            .find(|&&i| i < 0 || i as usize >= positions.len())
        {
            return Err(fail(format!(
                "element 'face' {index}: vertex index {bad} out of range ({} vertices)",
                positions.len()
            )));
        }
        // Fan triangulation from the first vertex; faces with under three vertices are dropped.
        for k in 1..list.len().saturating_sub(1) {
            indices.push([list[0] as u32, list[k] as u32, list[k + 1] as u32]);
        }
    }
    if indices.is_empty() {
        return Err(fail("element 'face': no triangles".into()));
    }
    let mesh = TriangleMesh::new(positions, normals, uvs, indices)
        .and_then(|mesh| mesh.with_colors(colors))
        .and_then(|mesh| mesh.with_alphas(alphas))
        .map_err(|e| fail(format!("element 'vertex': {e}")))?;
    Ok((mesh, tangents))
}

/// A PLY file rendered on its own: the mesh (smooth, Mitsuba's default), a grey diffuse
/// material, the framing camera and headlight of [`crate::format::framing`], 512 x 512.
pub fn load_scene(path: &Path) -> Result<Loaded, LoadError> {
    let mesh = read_ply(path)?;
    let (width, height) = (512, 512);
    let camera = framing::framing_camera(mesh.bounds(), width, height);
    let mut scene = Scene::new(camera, width, height);
    scene.lights.push(framing::headlight(&scene.camera));
    scene.ambient = Vec3::splat(0.1);
    let material = scene.add_material(mesh_material(&mesh));
    let (triangles, _skipped) = mesh.triangles(&Affine3A::IDENTITY, true);
    for triangle in triangles {
        scene.add_shape(Shape::Triangle(triangle), material, 0);
    }
    Ok(Loaded {
        scene,
        warnings: Vec::new(),
    })
}

/// Grey, or the vertex colours where the file has them.
fn mesh_material(mesh: &TriangleMesh) -> Material {
    let textures = (!mesh.colors.is_empty()).then(|| {
        Arc::new(MaterialTextures {
            color: Some(ColorSource::Texture(Box::new(ColorTexture::VertexColors))),
            ..MaterialTextures::default()
        })
    });
    Material {
        color: Vec3::splat(0.8),
        textures,
        ..Material::default()
    }
}

/// `lucent convert mesh.ply`: a native scene that reads the PLY file by its absolute path, with
/// the camera, light and material [`load_scene`] uses.
pub fn scene_to_native(path: &Path) -> Result<(String, Vec<Warning>), LoadError> {
    let mesh = read_ply(path)?;
    let camera = framing::framing_camera(mesh.bounds(), 512, 512);
    let target = camera.position + camera.forward;
    let color = if mesh.colors.is_empty() {
        "0.8"
    } else {
        "{ vertex_colors: {} }"
    };
    // Absolute, so the converted scene finds the mesh wherever it is written.
    let file = std::fs::canonicalize(path)
        .unwrap_or_else(|_| path.to_path_buf())
        .to_string_lossy()
        .replace('\\', "/")
        .replace('"', "\\\"");
    let text = format!(
        "# A PLY mesh framed and lit by lucent convert.\n\
         image: {{ width: 512, height: 512 }}\n\
         camera: {{ position: {}, look_at: {}, up: [0, 1, 0], fov: {} }}\n\
         lights:\n\
         \x20 - ambient: {{ color: [0.1, 0.1, 0.1] }}\n\
         \x20 - point: {{ position: {}, color: [1, 1, 1] }}\n\
         objects:\n  - {{ mesh: {{ file: \"{file}\" }}, material: {{ color: {color} }} }}\n",
        vector(camera.position),
        vector(target),
        number(framing::FRAMING_FOV_DEGREES),
        vector(camera.position),
    );
    Ok((text, Vec::new()))
}

/// A colour channel as linear RGB: integers are 8- or 16-bit sRGB-encoded values (as scanners
/// and modellers write them), floats linear values already.
fn color_value(property: &Property) -> Option<f32> {
    let encoded = match property {
        Property::UChar(v) => *v as f32 / 255.0,
        Property::Char(v) => (*v).max(0) as f32 / 127.0,
        Property::UShort(v) => *v as f32 / 65535.0,
        Property::Float(v) => return v.is_finite().then_some(v.max(0.0)),
        Property::Double(v) => return v.is_finite().then_some(v.max(0.0) as f32),
        _ => return None,
    };
    Some(srgb_to_linear(encoded))
}

/// A vertex alpha: linear, integers divided by their type's maximum.
fn alpha_value(property: &Property) -> Option<f32> {
    match property {
        Property::UChar(v) => Some(*v as f32 / 255.0),
        Property::UShort(v) => Some(*v as f32 / 65535.0),
        Property::Float(v) => v.is_finite().then_some(*v),
        Property::Double(v) => v.is_finite().then_some(*v as f32),
        _ => None,
    }
}

fn scalar_value(property: &Property) -> Option<f32> {
    Some(match property {
        Property::Char(v) => *v as f32,
        Property::UChar(v) => *v as f32,
        Property::Short(v) => *v as f32,
        Property::UShort(v) => *v as f32,
        Property::Int(v) => *v as f32,
        Property::UInt(v) => *v as f32,
        Property::Float(v) => *v,
        Property::Double(v) => *v as f32,
        _ => return None,
    })
}

fn list_value(property: &Property) -> Option<Vec<i64>> {
    Some(match property {
        Property::ListChar(v) => v.iter().map(|&i| i as i64).collect(),
        Property::ListUChar(v) => v.iter().map(|&i| i as i64).collect(),
        Property::ListShort(v) => v.iter().map(|&i| i as i64).collect(),
        Property::ListUShort(v) => v.iter().map(|&i| i as i64).collect(),
        Property::ListInt(v) => v.iter().map(|&i| i as i64).collect(),
        Property::ListUInt(v) => v.iter().map(|&i| i as i64).collect(),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float u\nproperty float v\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n4 0 1 2 3\n";

    #[test]
    fn a_quad_is_fanned_into_two_triangles_with_uvs() {
        let mesh = parse_ply(ASCII.as_bytes(), Path::new("q.ply")).unwrap();
        assert_eq!(mesh.indices, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(mesh.uvs[2], Vec2::new(1.0, 1.0));
        assert!(mesh.normals.is_empty());
    }

    /// A vertex `alpha` is read linear: a uchar divided by 255, a float as it is; a file
    /// without it has none.
    #[test]
    fn vertex_alphas_are_read_linear() {
        let bytes = ASCII.replace(
            "property float v\n",
            "property float v\nproperty uchar alpha\n",
        );
        let bytes = bytes
            .replace("0 0 0 0 0\n", "0 0 0 0 0 0\n")
            .replace("1 0 0 1 0\n", "1 0 0 1 0 51\n")
            .replace("1 1 0 1 1\n", "1 1 0 1 1 255\n")
            .replace("0 1 0 0 1\n", "0 1 0 0 1 102\n");
        let mesh = parse_ply(bytes.as_bytes(), Path::new("a.ply")).unwrap();
        assert_eq!(mesh.alphas, vec![0.0, 0.2, 1.0, 0.4]);
        let floats = bytes
            .replace("uchar alpha", "float alpha")
            .replace(" 51\n", " 0.2\n");
        let mesh = parse_ply(floats.as_bytes(), Path::new("a.ply")).unwrap();
        assert_eq!(mesh.alphas[1], 0.2);
        assert!(parse_ply(ASCII.as_bytes(), Path::new("q.ply"))
            .unwrap()
            .alphas
            .is_empty());
    }

    /// Vertex tangents `tx ty tz tw` are read where every vertex has them; a non-finite one is
    /// an error naming the vertex.
    #[test]
    fn vertex_tangents_are_read_and_checked() {
        let with = |last: &str| {
            format!(
                "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
                 property float tx\nproperty float ty\nproperty float tz\nproperty float tw\n\
                 element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                 0 0 0 1 0 0 1\n1 0 0 1 0 0 -1\n1 1 0 0 1 0 1\n0 1 0 {last}\n4 0 1 2 3\n"
            )
        };
        let bytes = with("0.5 0.5 0 1");
        let (mesh, tangents) =
            parse_ply_with_tangents(bytes.as_bytes(), Path::new("t.ply")).unwrap();
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(
            tangents,
            vec![
                Vec4::new(1.0, 0.0, 0.0, 1.0),
                Vec4::new(1.0, 0.0, 0.0, -1.0),
                Vec4::new(0.0, 1.0, 0.0, 1.0),
                Vec4::new(0.5, 0.5, 0.0, 1.0)
            ]
        );
        let (_, none) = parse_ply_with_tangents(ASCII.as_bytes(), Path::new("q.ply")).unwrap();
        assert!(none.is_empty());
        let bad = with("1e39 0.5 0 1");
        let e = parse_ply_with_tangents(bad.as_bytes(), Path::new("t.ply")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.ply: element 'vertex' 3: the tangent tx ty tz tw is not finite"
        );
    }

    #[test]
    fn out_of_range_index_names_file_and_element() {
        let text = ASCII.replace("4 0 1 2 3", "3 0 1 9");
        let e = parse_ply(text.as_bytes(), Path::new("q.ply")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "q.ply: element 'face' 0: vertex index 9 out of range (4 vertices)"
        );
    }

    /// A coloured triangle in the given PLY encoding: the same values written three ways.
    fn triangle_ply(format: &str) -> Vec<u8> {
        let mut out = format!(
            "ply\nformat {format} 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
             property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
             element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        )
        .into_bytes();
        let vertices = [
            ([0.0f32, 0.0, 0.0], [255u8, 0, 0]),
            ([1.0, 0.0, 0.0], [0, 188, 0]),
            ([0.0, 1.0, 0.5], [0, 0, 0]),
        ];
        let big = format.contains("big");
        for (position, color) in vertices {
            if format == "ascii" {
                out.extend(
                    format!(
                        "{} {} {} {} {} {}\n",
                        position[0], position[1], position[2], color[0], color[1], color[2]
                    )
                    .bytes(),
                );
            } else {
                for p in position {
                    out.extend(if big {
                        p.to_be_bytes()
                    } else {
                        p.to_le_bytes()
                    });
                }
                out.extend(color);
            }
        }
        if format == "ascii" {
            out.extend(b"3 0 1 2\n");
        } else {
            out.push(3);
            for i in [0i32, 1, 2] {
                out.extend(if big {
                    i.to_be_bytes()
                } else {
                    i.to_le_bytes()
                });
            }
        }
        out
    }

    #[test]
    fn all_three_encodings_read_the_same_mesh_and_colours() {
        for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
            let mesh = parse_ply(&triangle_ply(format), Path::new("t.ply")).unwrap();
            assert_eq!(mesh.indices, vec![[0, 1, 2]], "{format}");
            assert_eq!(mesh.positions[2], Vec3::new(0.0, 1.0, 0.5), "{format}");
            // 8-bit sRGB decoded: 255 -> 1, 0 -> 0, 188 -> ((188/255 + 0.055) / 1.055)^2.4.
            let expected = ((188.0f32 / 255.0 + 0.055) / 1.055).powf(2.4);
            assert_eq!(mesh.colors[0], Vec3::X, "{format}");
            assert!((mesh.colors[1].y - expected).abs() < 1e-5, "{format}");
            assert!((expected - 0.5029).abs() < 1e-3);
            assert_eq!(mesh.colors[2], Vec3::ZERO, "{format}");
        }
    }

    #[test]
    fn a_truncated_binary_file_is_an_error_naming_the_file() {
        let mut data = triangle_ply("binary_little_endian");
        data.truncate(data.len() - 5);
        let e = parse_ply(&data, Path::new("cut.ply"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("cut.ply: "), "{e}");
    }
}
