//! PLY triangle meshes (ascii, binary little and big endian), read with the `ply-rs-bw` crate
//! (maintained, all three encodings, any scalar type) into a [`TriangleMesh`].
//!
//! Read: the `vertex` element's `x y z`, optional `nx ny nz` normals and texture coordinates
//! (`u v`, `s t` or `texture_u texture_v`), each of any numeric type; the `face` element's
//! `vertex_indices` (or `vertex_index`) lists, polygons split into triangle fans. Other elements
//! and properties (colours, edges) are ignored. Gzip-compressed files are read transparently.
//! Used by Mitsuba's `<shape type="ply">`.

use crate::format::{framing, LoadError, Loaded, Warning};
use crate::material::Material;
use crate::scene::Scene;
use crate::shape::{Shape, TriangleMesh};
use glam::{Affine3A, Vec2, Vec3};
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};
use std::path::Path;

/// What [`read_ply`] gives: an indexed triangle mesh.
pub type MeshData = TriangleMesh;

/// Reads a PLY file as one mesh; errors name the file and the element.
pub fn read_ply(path: &Path) -> Result<MeshData, LoadError> {
    let bytes = crate::format::read_file(path)?;
    parse_ply(&bytes, path)
}

/// Parses PLY data; `path` only names the source in errors.
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<MeshData, LoadError> {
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
    }
    // A file either has them on every vertex (the header declares them for all) or not at all.
    if normals.len() != positions.len() {
        normals.clear();
    }
    if uvs.len() != positions.len() {
        uvs.clear();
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
    TriangleMesh::new(positions, normals, uvs, indices)
        .map_err(|e| fail(format!("element 'vertex': {e}")))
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
    let material = scene.add_material(Material {
        color: Vec3::splat(0.8),
        ..Material::default()
    });
    let (triangles, _skipped) = mesh.triangles(&Affine3A::IDENTITY, true);
    for triangle in triangles {
        scene.add_shape(Shape::Triangle(triangle), material, 0);
    }
    Ok(Loaded {
        scene,
        warnings: Vec::new(),
    })
}

/// `lucent convert mesh.ply`: a native scene that reads the PLY file by its path (relative to
/// the converted scene's folder as given on the command line) with the camera, light and
/// material [`load_scene`] uses.
pub fn scene_to_native(path: &Path) -> Result<(String, Vec<Warning>), LoadError> {
    let mesh = read_ply(path)?;
    let camera = framing::framing_camera(mesh.bounds(), 512, 512);
    let target = camera.position + camera.forward;
    let number = |x: f32| {
        let text = format!("{x:?}");
        text.strip_suffix(".0").map(str::to_string).unwrap_or(text)
    };
    let vector = |v: Vec3| format!("[{}, {}, {}]", number(v.x), number(v.y), number(v.z));
    let file = path
        .to_string_lossy()
        .replace('\\', "/")
        .replace('"', "\\\"");
    let text = format!(
        "# A PLY mesh framed and lit by lucent convert.\n\
         image: {{ width: 512, height: 512 }}\n\
         camera: {{ position: {}, look_at: {}, up: [0, 1, 0], fov: {} }}\n\
         ambient: 0.1\n\
         lights:\n  - {{ point: {}, color: 1, inverse_square: false }}\n\
         objects:\n  - {{ mesh: {{ file: \"{file}\" }}, material: {{ color: 0.8 }} }}\n",
        vector(camera.position),
        vector(target),
        number(framing::FRAMING_FOV_DEGREES),
        vector(camera.position),
    );
    Ok((text, Vec::new()))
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

    #[test]
    fn out_of_range_index_names_file_and_element() {
        let text = ASCII.replace("4 0 1 2 3", "3 0 1 9");
        let e = parse_ply(text.as_bytes(), Path::new("q.ply")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "q.ply: element 'face' 0: vertex index 9 out of range (4 vertices)"
        );
    }
}
