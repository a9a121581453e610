//! A Tachyon scene as lucent's native YAML (`lucent convert`). Tachyon's frame is left-handed and
//! the native camera's right-handed, so the whole scene is written mirrored in z (points,
//! directions and the camera alike), which shows the same image; the native camera has no
//! off-axis window, so it looks along the shifted centre ray instead (docs/formats.md).

use crate::background::{Backdrop, Fog};
use crate::camera::Projection;
use crate::light::LightKind;
use crate::material::Material;
use crate::scene::Scene;
use crate::shape::Shape;
use glam::Vec3;
use std::fmt::Write;
use std::path::Path;

use crate::format::native::write::{number, vector};

/// The mirror image in z of a point or direction.
fn m(v: Vec3) -> String {
    vector(Vec3::new(v.x, v.y, -v.z))
}

fn material(x: &Material) -> String {
    // The only texture this reader makes is the vertex colours'.
    let color = if x.textures.is_some() {
        "{ vertex_colors: {} }".to_string()
    } else {
        vector(x.color)
    };
    format!(
        "{{ color: {}, ambient: {}, diffuse: {}, specular: {}, shininess: {}, highlight: blinn, reflection: {}, transmission: {} }}",
        color,
        number(x.ambient),
        number(x.diffuse),
        number(x.specular),
        number(x.shininess),
        number(x.reflection),
        number(x.transmission)
    )
}

/// The native YAML text of a scene read from a Tachyon file.
pub(super) fn native(scene: &Scene, path: &Path) -> String {
    let mut out = String::new();
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    // Writing to a String cannot fail.
    let _ = writeln!(out, "# Converted from {name} (Tachyon) by lucent convert.");
    let c = &scene.camera;
    let forward = c.forward.normalize();
    let fov = 2.0 * c.half_width.atan().to_degrees();
    let projection = match c.projection {
        Projection::Orthographic { half_width } => {
            format!(
                ", projection: orthographic, view_width: {}",
                number(2.0 * half_width)
            )
        }
        Projection::ThinLens {
            aperture_radius,
            focus_distance,
        } => format!(
            ", aperture: {}, focus_distance: {}",
            number(aperture_radius),
            number(focus_distance)
        ),
        _ => String::new(),
    };
    let _ = writeln!(
        out,
        "camera: {{ position: {}, look_at: {}, up: {}, fov: {}{projection} }}",
        m(c.position),
        m(c.position + forward),
        m(c.up),
        number(fov)
    );
    let background = match &scene.backdrop {
        Backdrop::Sky(s) => format!(
            "{{ sky: {{ zenith: {}, horizon: {}, nadir: {}, up: {} }} }}",
            vector(s.zenith),
            vector(s.horizon),
            vector(s.nadir),
            m(s.up)
        ),
        _ => vector(scene.background),
    };
    let fog = match scene.fog {
        Fog::None => String::new(),
        Fog::Linear { color, start, end } => format!(
            ", fog: {{ linear: {{ color: {}, start: {}, end: {} }} }}",
            vector(color),
            number(start),
            number(end)
        ),
        Fog::Exponential { color, distance } => format!(
            ", fog: {{ exponential: {{ color: {}, distance: {} }} }}",
            vector(color),
            number(distance)
        ),
    };
    let _ = writeln!(
        out,
        "image: {{ width: {}, height: {}, spp: {}, max_depth: {}, background: {background}{fog} }}",
        scene.width, scene.height, scene.samples_per_pixel, scene.max_depth
    );
    let _ = writeln!(out, "lights:");
    let _ = writeln!(out, "  - ambient: {{ color: {} }}", vector(scene.ambient));
    for light in &scene.lights {
        let shadows = match light.shadows {
            crate::light::Shadows::Filtered => "filtered",
            crate::light::Shadows::Opaque => "opaque",
            crate::light::Shadows::None => "none",
        };
        let common = format!("color: {}, shadows: {shadows}", vector(light.color));
        let _ = match &light.kind {
            LightKind::Point {
                position,
                inverse_square,
            } => writeln!(
                out,
                "  - point: {{ position: {}, inverse_square: {inverse_square}, {common} }}",
                m(*position)
            ),
            LightKind::Directional { to_light } => writeln!(
                out,
                "  - directional: {{ direction: {}, {common} }}",
                m(-*to_light)
            ),
            LightKind::Spot(s) => writeln!(
                out,
                "  - spot: {{ position: {}, direction: {}, cone_angle: {}, penumbra_angle: {}, {common} }}",
                m(s.position),
                m(s.axis),
                number(s.cos_outer.acos().to_degrees()),
                number((s.cos_outer.acos() - s.cos_inner.acos()).to_degrees())
            ),
            LightKind::AmbientOcclusion { strata, .. } => writeln!(
                out,
                "  - ambient_occlusion: {{ samples: {}, {common} }}",
                strata.min(&64)
            ),
            _ => Ok(()),
        };
    }
    let _ = writeln!(out, "materials:");
    for (i, x) in scene.materials.iter().enumerate() {
        let _ = writeln!(out, "  m{i}: {}", material(x));
    }
    let _ = writeln!(out, "objects:");
    for (shape, material) in scene.shapes.iter().zip(&scene.shape_material) {
        let body = match shape {
            Shape::Sphere(s) => format!(
                "sphere: {{ center: {}, radius: {} }}",
                m(s.center),
                number(s.radius)
            ),
            Shape::Cone(c) => format!(
                "cylinder: {{ base: {}, top: {}, radius: {}, open: true }}",
                m(c.base),
                m(c.apex()),
                number(c.base_radius)
            ),
            Shape::Disc(d) => format!(
                "disc: {{ center: {}, normal: {}, radius: {}, inner_radius: {} }}",
                m(d.center),
                m(d.normal),
                number(d.radius),
                number(d.inner_radius)
            ),
            Shape::Plane(p) => format!(
                "plane: {{ normal: {}, distance: {} }}",
                m(p.normal),
                number(p.distance)
            ),
            Shape::InfiniteCylinder(c) => format!(
                "infinite_cylinder: {{ point: {}, axis: {}, radius: {} }}",
                m(c.point),
                m(c.axis),
                number(c.radius)
            ),
            Shape::Triangle(t) if t.colors().is_some() => {
                let [a, b, c] = t.vertices();
                let normals = t.normals().map_or_else(String::new, |[na, nb, nc]| {
                    format!(", normals: [{}, {}, {}]", m(na), m(nb), m(nc))
                });
                let [ca, cb, cc] = t.colors().unwrap_or([Vec3::ONE; 3]);
                format!(
                    "mesh: {{ vertices: [{}, {}, {}], triangles: [[0, 1, 2]]{normals}, colors: [{}, {}, {}], smooth: {} }}",
                    m(a),
                    m(b),
                    m(c),
                    vector(ca),
                    vector(cb),
                    vector(cc),
                    t.normals().is_some()
                )
            }
            Shape::Triangle(t) => {
                let [a, b, c] = t.vertices();
                match t.normals() {
                    Some([na, nb, nc]) => format!(
                        "polygon: {{ vertices: [{}, {}, {}], normals: [{}, {}, {}] }}",
                        m(a),
                        m(b),
                        m(c),
                        m(na),
                        m(nb),
                        m(nc)
                    ),
                    None => format!("triangle: {{ vertices: [{}, {}, {}] }}", m(a), m(b), m(c)),
                }
            }
            _ => continue,
        };
        let _ = writeln!(out, "  - {{ {body}, material: m{material} }}");
    }
    out
}
