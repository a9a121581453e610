//! `lucent convert`: NFF to the native format. Values are written exactly as the NFF reader
//! understood them (shortest round-trip decimals), so the converted scene renders the same image
//! with the same ray statistics: the same constructors build the same shapes in the same order.
//! Consecutive objects with one fill become a group carrying that material.

use crate::format::nff::{Entity, Recording};
use crate::format::LoadError;
use crate::material::Material;
use glam::{Affine3A, Vec3};
use std::fmt::Write;
use std::path::Path;

/// A number that reads back as the same f32 (Debug prints the shortest such decimal).
pub(crate) fn number(x: f32) -> String {
    let text = format!("{x:?}");
    text.strip_suffix(".0").map(str::to_string).unwrap_or(text)
}

pub(crate) fn vector(v: Vec3) -> String {
    format!("[{}, {}, {}]", number(v.x), number(v.y), number(v.z))
}

/// An image texture's `wrap:` value: one mode, or `[u's, v's]` where the axes differ.
pub(crate) fn wrap(w: crate::texture::image::Wrap) -> String {
    use crate::texture::image::AxisWrap;
    let name = |a: AxisWrap| match a {
        AxisWrap::Repeat => "repeat",
        AxisWrap::Clamp => "clamp",
        AxisWrap::Mirror => "mirror",
    };
    match w.axes() {
        (u, v) if u == v => name(u).to_string(),
        (u, v) => format!("[{}, {}]", name(u), name(v)),
    }
}

/// `{ matrix: [three rows] }`: the native transform step of an affine map.
pub(crate) fn matrix_step(m: &Affine3A) -> String {
    let (c, t) = (m.matrix3, m.translation);
    let row = |i: usize| {
        format!(
            "[{}, {}, {}, {}]",
            number(c.x_axis[i]),
            number(c.y_axis[i]),
            number(c.z_axis[i]),
            number(t[i])
        )
    };
    format!("{{ matrix: [{}, {}, {}] }}", row(0), row(1), row(2))
}

/// `, transform: [..]` of a texture whose pattern_from_object is `m` (for `projection: uv` the
/// map of the surface's (u, v, 0) to the image's). The native `transform` places the pattern in
/// the object's space, so it is the inverse of `m`: a scale where `m` is one (exact for powers
/// of two), else a matrix (read back as the inverse of the inverse: equal to `m` up to
/// rounding); nothing for the identity, None where `m` is degenerate (not invertible).
pub(crate) fn texture_transform(m: &Affine3A) -> Option<String> {
    if *m == Affine3A::IDENTITY {
        return Some(String::new());
    }
    let diagonal = Vec3::new(m.matrix3.x_axis.x, m.matrix3.y_axis.y, m.matrix3.z_axis.z);
    if *m == Affine3A::from_scale(diagonal) && diagonal.cmpne(Vec3::ZERO).all() {
        return Some(format!(
            ", transform: [ {{ scale: {} }} ]",
            vector(diagonal.recip())
        ));
    }
    if !(m.matrix3.determinant().abs() > 1e-30) || !m.is_finite() {
        return None;
    }
    let inverse = m.inverse();
    inverse
        .is_finite()
        .then(|| format!(", transform: [ {} ]", matrix_step(&inverse)))
}

fn material(m: &Material) -> String {
    format!(
        "{{ color: {}, diffuse: {}, specular: {}, shininess: {}, reflection: {}, transmission: {}, ior: {} }}",
        vector(m.color),
        number(m.diffuse),
        number(m.specular),
        number(m.shininess),
        number(m.reflection),
        number(m.transmission),
        number(m.ior)
    )
}

/// Converts an NFF file (optionally gzipped) to native YAML text. Entities the NFF reader skips
/// (zero radius, no area) are left out with the same warnings.
pub fn nff_to_native(path: &Path) -> Result<(String, Vec<crate::format::Warning>), LoadError> {
    let recording = crate::format::nff::record(crate::format::open(path)?, path)?;
    Ok((
        write_recording(&recording, path),
        recording.warnings.clone(),
    ))
}

fn write_recording(r: &Recording, path: &Path) -> String {
    let mut out = String::new();
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    // Writing to a String cannot fail.
    let _ = writeln!(out, "# Converted from {name} by lucent convert.");
    let _ = writeln!(
        out,
        "camera: {{ position: {}, look_at: {}, up: {}, fov: {}, fov_spans: pixel_centres }}",
        vector(r.from),
        vector(r.at),
        vector(r.up),
        number(r.angle)
    );
    let _ = writeln!(
        out,
        "image: {{ width: {}, height: {}, max_depth: 5, background: {} }}",
        r.width,
        r.height,
        vector(r.background)
    );
    let _ = writeln!(out, "lights:");
    let _ = writeln!(out, "  - ambient: {{ color: {} }}", vector(r.ambient));
    for (position, color) in &r.lights {
        let _ = writeln!(
            out,
            "  - point: {{ position: {}, color: {}, shadows: opaque }}",
            vector(*position),
            vector(*color)
        );
    }
    let fills: Vec<&Material> = r
        .entities
        .iter()
        .filter_map(|e| match e {
            Entity::Fill(m) => Some(m),
            _ => None,
        })
        .collect();
    // Zero-padded names sort in file order.
    let digits = fills.len().max(1).to_string().len();
    let fill_name = |i: usize| format!("fill{i:0digits$}");
    if !fills.is_empty() {
        let _ = writeln!(out, "materials:");
        for (i, m) in fills.iter().enumerate() {
            let _ = writeln!(out, "  {}: {}", fill_name(i + 1), material(m));
        }
    }
    let _ = writeln!(out, "objects:");
    let mut fill = 0;
    let mut open_group = false;
    let mut indent = "  ";
    for entity in &r.entities {
        let line = match entity {
            Entity::Fill(_) => {
                fill += 1;
                open_group = false;
                continue;
            }
            Entity::Sphere { center, radius } => {
                if *radius == 0.0 {
                    continue;
                }
                let inside = if *radius < 0.0 {
                    ", inside_only: true"
                } else {
                    ""
                };
                format!(
                    "sphere: {{ center: {}, radius: {}{inside} }}",
                    vector(*center),
                    number(radius.abs())
                )
            }
            Entity::Cone {
                base,
                base_radius,
                apex,
                apex_radius,
            } => {
                let inside_only = *base_radius < 0.0 && *apex_radius < 0.0;
                if crate::shape::Cone::new(*base, *base_radius, *apex, *apex_radius).is_none() {
                    continue;
                }
                format!(
                    "cone: {{ base: {}, base_radius: {}, apex: {}, apex_radius: {}, open: true{} }}",
                    vector(*base),
                    number(base_radius.abs()),
                    vector(*apex),
                    number(apex_radius.abs()),
                    if inside_only { ", inside_only: true" } else { "" }
                )
            }
            Entity::Polygon { vertices, normals } => {
                if crate::shape::polygon_shapes(vertices.clone(), normals.clone()).is_empty() {
                    continue;
                }
                let list = |v: &[Vec3]| v.iter().map(|p| vector(*p)).collect::<Vec<_>>().join(", ");
                let kind = if vertices.len() == 3 {
                    "triangle"
                } else {
                    "polygon"
                };
                if normals.is_empty() {
                    format!("{kind}: {{ vertices: [{}] }}", list(vertices))
                } else {
                    format!(
                        "{kind}: {{ vertices: [{}], normals: [{}] }}",
                        list(vertices),
                        list(normals)
                    )
                }
            }
        };
        if fill > 0 && !open_group {
            let _ = writeln!(out, "  - material: {}", fill_name(fill));
            let _ = writeln!(out, "    group:");
            open_group = true;
            indent = "      ";
        } else if fill == 0 {
            indent = "  ";
        }
        let _ = writeln!(out, "{indent}- {line}");
    }
    if r.entities.iter().all(|e| matches!(e, Entity::Fill(_))) {
        out.push_str("  []\n");
        // "objects:" followed by "  []" is an empty list.
    }
    out
}
