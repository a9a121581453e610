//! Mitsuba `<shape>` plugins and the lucent shapes they become: sphere, rectangle ([-1, 1]² in
//! the x-y plane, normal +z), cube ([-1, 1]³), disk (the unit disc in x-y, normal +z), cylinder
//! (an open tube from p0 to p1), obj and ply meshes; each with `to_world` and `flip_normals`.
//! Rectangles and cubes are triangle meshes with Mitsuba's uvs, as in Mitsuba. Analytic shapes
//! absorb rotations, translations and uniform scales; other transforms wrap them in
//! [`Transformed`].

use super::emitters::area_radiance;
use super::params::Plugin;
use super::transform::uniform_scale;
use super::xml::Element;
use crate::format::LoadError;
use crate::shape::{Cone, Disc, Shape, Sphere, Transformed, TriangleMesh};
use glam::{Affine3A, Vec2, Vec3};

/// The shape's own geometry, before `to_world`.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    Sphere {
        center: Vec3,
        radius: f32,
    },
    Rectangle,
    Cube,
    Disk,
    Cylinder {
        p0: Vec3,
        p1: Vec3,
        radius: f32,
    },
    /// An obj or ply file, read; `written` is the file name as in the XML.
    Mesh {
        mesh: TriangleMesh,
        written: String,
        ply: bool,
        face_normals: bool,
    },
}

/// One shape as read.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeSpec<'a> {
    pub geometry: Geometry,
    pub to_world: Affine3A,
    pub flip_normals: bool,
    /// Its `<bsdf>` (a `<ref>` followed); None: Mitsuba's default.
    pub bsdf: Option<&'a Element>,
    pub emission: Vec3,
}

pub fn read<'a>(element: &'a Element, parent: &Plugin<'_, 'a>) -> Result<ShapeSpec<'a>, LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    let to_world = plugin.transform("to_world")?;
    let flip_normals = plugin.boolean("flip_normals", false)?;
    let kind = element.kind();
    let geometry = match kind {
        "sphere" => Geometry::Sphere {
            center: plugin.vector_opt("center")?.unwrap_or(Vec3::ZERO),
            radius: plugin.float("radius", 1.0)?,
        },
        "rectangle" => Geometry::Rectangle,
        "cube" => Geometry::Cube,
        "disk" => Geometry::Disk,
        "cylinder" => Geometry::Cylinder {
            p0: plugin.vector_opt("p0")?.unwrap_or(Vec3::ZERO),
            p1: plugin.vector_opt("p1")?.unwrap_or(Vec3::Z),
            radius: plugin.float("radius", 1.0)?,
        },
        "obj" | "ply" => {
            let Some((written, file_element)) = plugin.string_opt("filename")? else {
                return Err(plugin.error(format!("<shape type=\"{kind}\"> needs a filename")));
            };
            let path = plugin.context.source.directory().join(&written);
            let mesh = if kind == "obj" {
                crate::format::obj::load_obj(&path)
                    .map_err(|e| plugin.context.error(file_element, e.to_string()))?
            } else {
                crate::format::ply::read_ply(&path)
                    .map_err(|e| plugin.context.error(file_element, e.to_string()))?
            };
            Geometry::Mesh {
                mesh,
                written,
                ply: kind == "ply",
                face_normals: plugin.boolean("face_normals", false)?,
            }
        }
        other => {
            return Err(plugin.error(format!(
                "unknown shape type '{other}': expected sphere, rectangle, cube, disk, cylinder, obj or ply"
            )))
        }
    };
    if flip_normals
        && matches!(
            geometry,
            Geometry::Sphere { .. } | Geometry::Cylinder { .. }
        )
    {
        return Err(plugin.error(format!(
            "flip_normals on a {kind} is not supported: lucent's {kind}s have outward normals"
        )));
    }
    let bsdf = plugin.child("bsdf")?.map(|c| c.element);
    let emission = match plugin.child("emitter")? {
        Some(emitter) => area_radiance(emitter.element, &plugin)?,
        None => Vec3::ZERO,
    };
    plugin.finish()?;
    Ok(ShapeSpec {
        geometry,
        to_world,
        flip_normals,
        bsdf,
        emission,
    })
}

/// The lucent shapes of one Mitsuba shape (one for analytic shapes, a triangle each for meshes);
/// Err says why the shape cannot be built.
pub fn build(spec: &ShapeSpec) -> Result<Vec<Shape>, String> {
    let m = spec.to_world;
    let degenerate = || "the shape is degenerate (zero size or a singular to_world)".to_string();
    let analytic = |shape: Shape| -> Result<Vec<Shape>, String> {
        Ok(vec![Shape::Transformed(Box::new(
            Transformed::new(shape, m).ok_or_else(degenerate)?,
        ))])
    };
    match &spec.geometry {
        Geometry::Sphere { center, radius } => {
            let world = m * Affine3A::from_translation(*center);
            match uniform_scale(&world) {
                Some(s) if *radius > 0.0 => Ok(vec![Shape::Sphere(Sphere::new(
                    world.transform_point3(Vec3::ZERO),
                    radius * s,
                ))]),
                _ if *radius > 0.0 => {
                    let world = world * Affine3A::from_scale(Vec3::splat(*radius));
                    Ok(vec![Shape::Transformed(Box::new(
                        Transformed::new(Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0)), world)
                            .ok_or_else(degenerate)?,
                    ))])
                }
                _ => Err(degenerate()),
            }
        }
        Geometry::Disk => {
            let normal = if spec.flip_normals { -Vec3::Z } else { Vec3::Z };
            match uniform_scale(&m) {
                Some(s) => Ok(vec![Shape::Disc(
                    Disc::new(
                        m.transform_point3(Vec3::ZERO),
                        m.transform_vector3(normal),
                        s,
                        0.0,
                    )
                    .ok_or_else(degenerate)?,
                )]),
                None => analytic(Shape::Disc(
                    Disc::new(Vec3::ZERO, normal, 1.0, 0.0).ok_or_else(degenerate)?,
                )),
            }
        }
        Geometry::Cylinder { p0, p1, radius } => match uniform_scale(&m) {
            Some(s) => Ok(vec![Shape::Cone(
                Cone::new(
                    m.transform_point3(*p0),
                    radius * s,
                    m.transform_point3(*p1),
                    radius * s,
                )
                .ok_or_else(degenerate)?,
            )]),
            None => analytic(Shape::Cone(
                Cone::new(*p0, *radius, *p1, *radius).ok_or_else(degenerate)?,
            )),
        },
        Geometry::Rectangle | Geometry::Cube | Geometry::Mesh { .. } => {
            let (mesh, smooth) = object_mesh(spec);
            let (triangles, _skipped) = mesh.triangles(&m, smooth);
            Ok(triangles.into_iter().map(Shape::Triangle).collect())
        }
    }
}

/// A triangle-mesh shape in its own space (flip_normals applied) and whether it is smooth.
pub fn object_mesh(spec: &ShapeSpec) -> (TriangleMesh, bool) {
    let (mut mesh, smooth) = match &spec.geometry {
        Geometry::Rectangle => (rectangle(), false),
        Geometry::Cube => (cube(), false),
        Geometry::Mesh {
            mesh, face_normals, ..
        } => (mesh.clone(), !face_normals),
        _ => (TriangleMesh::default(), false),
    };
    if spec.flip_normals {
        for triangle in &mut mesh.indices {
            triangle.swap(1, 2);
        }
        for normal in &mut mesh.normals {
            *normal = -*normal;
        }
    }
    (mesh, smooth)
}

/// Mitsuba's rectangle: [-1, 1]² at z = 0, counter-clockwise seen from +z, uv (x + 1) / 2.
pub fn rectangle() -> TriangleMesh {
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    TriangleMesh {
        positions: corners.iter().map(|&(x, y)| Vec3::new(x, y, 0.0)).collect(),
        normals: Vec::new(),
        uvs: corners
            .iter()
            .map(|&(x, y)| Vec2::new((x + 1.0) / 2.0, (y + 1.0) / 2.0))
            .collect(),
        colors: Vec::new(),
        alphas: Vec::new(),
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// [-1, 1]³ as 12 triangles, four vertices per face, counter-clockwise seen from outside.
pub fn cube() -> TriangleMesh {
    let mut mesh = TriangleMesh::default();
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let normal = axes[axis] * sign;
            // b × c = normal, so (-1,-1), (1,-1), (1,1), (-1,1) in (b, c) runs counter-clockwise.
            let (b, c) = if sign > 0.0 {
                (axes[(axis + 1) % 3], axes[(axis + 2) % 3])
            } else {
                (axes[(axis + 2) % 3], axes[(axis + 1) % 3])
            };
            let base = mesh.positions.len() as u32;
            for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                mesh.positions.push(normal + b * s + c * t);
                mesh.uvs.push(Vec2::new((s + 1.0) / 2.0, (t + 1.0) / 2.0));
            }
            mesh.indices.push([base, base + 1, base + 2]);
            mesh.indices.push([base, base + 2, base + 3]);
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_faces_wind_outward() {
        let mesh = cube();
        assert_eq!(mesh.indices.len(), 12);
        for [a, b, c] in mesh.indices {
            let (a, b, c) = (
                mesh.positions[a as usize],
                mesh.positions[b as usize],
                mesh.positions[c as usize],
            );
            let normal = (b - a).cross(c - a);
            let centre = (a + b + c) / 3.0;
            assert!(normal.dot(centre) > 0.0, "a face winds inward at {centre}");
        }
    }
}
