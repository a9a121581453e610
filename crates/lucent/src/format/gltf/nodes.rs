//! The glTF node tree: the default scene (`scene`, else the first of `scenes`, else every root
//! node) walked from its roots, each node's TRS or matrix composed with its parents', giving
//! where each mesh, camera and light is placed in the world. A mesh placed by several nodes is
//! listed once per placement; the scene builder shares its triangles between them.

use super::document::Document;
use crate::format::LoadError;
use glam::{Affine3A, Mat4, Quat, Vec3};

/// Something a node carries, placed in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    /// `meshes[i]`, `cameras[i]` or the KHR_lights_punctual light i.
    pub index: usize,
    /// `nodes[i]`, for messages.
    pub node: usize,
    pub world_from_local: Affine3A,
}

/// Everything the scene's nodes place.
#[derive(Default, Debug)]
pub struct Placements {
    pub meshes: Vec<Placed>,
    pub cameras: Vec<Placed>,
    pub lights: Vec<Placed>,
}

/// The deepest node tree walked; glTF forbids cycles, this guards a malformed file's stack.
const MAX_DEPTH: usize = 256;

/// A node's local transform: its matrix, or translation · rotation · scale.
pub fn local_transform(node: &gltf::Node) -> Affine3A {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            Affine3A::from_mat4(Mat4::from_cols_array_2d(&matrix))
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => Affine3A::from_scale_rotation_translation(
            Vec3::from(scale),
            Quat::from_array(rotation).normalize(),
            Vec3::from(translation),
        ),
    }
}

/// Walks the default scene.
pub fn walk(document: &Document) -> Result<Placements, LoadError> {
    let gltf = &document.gltf;
    let roots: Vec<gltf::Node> = match gltf.default_scene().or_else(|| gltf.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        // No scene: every node that is nobody's child is a root.
        None => {
            let mut child = vec![false; gltf.nodes().len()];
            for node in gltf.nodes() {
                for c in node.children() {
                    child[c.index()] = true;
                }
            }
            gltf.nodes().filter(|n| !child[n.index()]).collect()
        }
    };
    let mut placements = Placements::default();
    let mut path = Vec::new();
    for root in roots {
        visit(
            document,
            &root,
            Affine3A::IDENTITY,
            &mut path,
            &mut placements,
        )?;
    }
    Ok(placements)
}

fn visit(
    document: &Document,
    node: &gltf::Node,
    parent: Affine3A,
    path: &mut Vec<usize>,
    placements: &mut Placements,
) -> Result<(), LoadError> {
    let at = format!("nodes[{}]", node.index());
    if path.contains(&node.index()) {
        return Err(document.error(&at, "the node is its own ancestor (a cycle)"));
    }
    if path.len() >= MAX_DEPTH {
        return Err(document.error(&at, format!("nodes nest deeper than {MAX_DEPTH}")));
    }
    let world = parent * local_transform(node);
    if !world.is_finite() {
        return Err(document.error(&at, "the transform is not finite"));
    }
    let placed = |index| Placed {
        index,
        node: node.index(),
        world_from_local: world,
    };
    if let Some(mesh) = node.mesh() {
        placements.meshes.push(placed(mesh.index()));
    }
    if let Some(camera) = node.camera() {
        placements.cameras.push(placed(camera.index()));
    }
    if let Some(light) = node.light() {
        placements.lights.push(placed(light.index()));
    }
    path.push(node.index());
    for child in node.children() {
        visit(document, &child, world, path, placements)?;
    }
    path.pop();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::gltf::document::parse;
    use std::path::Path;

    #[test]
    fn children_compose_with_their_parents_and_shared_cameras_are_listed_per_node() {
        let json = br#"{
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": [0, 2]}],
            "nodes": [
                {"translation": [1, 0, 0], "children": [1]},
                {"scale": [2, 2, 2], "camera": 0},
                {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,5,1], "camera": 0}
            ],
            "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}]
        }"#;
        let document = parse(json, Path::new("m.gltf")).unwrap();
        let placements = walk(&document).unwrap();
        assert_eq!(placements.cameras.len(), 2);
        let p = placements.cameras[0]
            .world_from_local
            .transform_point3(Vec3::ONE);
        assert_eq!(p, Vec3::new(3.0, 2.0, 2.0));
        let q = placements.cameras[1]
            .world_from_local
            .transform_point3(Vec3::ZERO);
        assert_eq!(q, Vec3::new(0.0, 0.0, 5.0));
    }

    #[test]
    fn rotations_are_unit_quaternions_x_y_z_w() {
        // 90 degrees about +y takes +x to -z.
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let json = format!(
            r#"{{"asset": {{"version": "2.0"}}, "nodes": [{{"rotation": [0, {s}, 0, {s}]}}]}}"#
        );
        let document = parse(json.as_bytes(), Path::new("m.gltf")).unwrap();
        let node = document.gltf.nodes().next().unwrap();
        let p = local_transform(&node).transform_point3(Vec3::X);
        assert!((p - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6, "{p}");
    }
}
