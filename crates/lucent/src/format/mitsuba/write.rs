//! `lucent convert scene.xml`: a Mitsuba [`Description`] as native YAML (docs/scene-format.md),
//! values written as read (shortest round-trip decimals). Analytic shapes keep their spelling
//! under a `matrix` transform; rectangles become world-space polygons, ply meshes are written
//! inline (the native format reads OBJ files only). Mitsuba's textures become native ones: a
//! bitmap an `image` texture (the file name as written, uv projection), a checkerboard a
//! `uv_checker` with `colors` at twice the frequency, `to_uv` the inverse of their `transform`.
//! A rectangle or cube whose BSDF reads the uv (a texture, anisotropic roughness) is written as
//! its inline mesh with Mitsuba's uvs, as the XML reader builds it.

use super::bsdfs::BsdfSpec;
use super::emitters::Environment;
use super::params::Bitmap;
use super::shapes::{object_mesh, Geometry, ShapeSpec};
use super::Description;
use crate::bsdf::model::{ConductorModel, Roughness};
use crate::bsdf::BsdfModel;
use crate::light::LightKind;
use crate::texture::{ColorSource, ColorTexture, Pattern, PlacedPattern, Projection, ScalarSource};
use glam::{Affine3A, Vec2, Vec3};
use std::collections::hash_map::Entry;
use std::collections::HashMap;
use std::fmt::Write;
use std::path::Path;
use std::sync::Arc;

use crate::format::native::write::{matrix_step, number, vector};

fn pair(v: Vec2) -> String {
    format!("[{}, {}]", number(v.x), number(v.y))
}

/// A colour: a constant, or a Mitsuba texture as the native texture that reads the same.
fn color(c: &ColorSource, bitmaps: &[Bitmap]) -> Result<String, String> {
    let texture = match c {
        ColorSource::Constant(v) => return Ok(vector(*v)),
        ColorSource::Texture(texture) => &**texture,
    };
    match texture {
        ColorTexture::Image {
            image,
            projection: Projection::Uv,
            wrap,
            pattern_from_object,
        } => {
            let Some(bitmap) = bitmaps.iter().find(|b| Arc::ptr_eq(&b.image, image)) else {
                return Err("a bitmap texture whose file is not known".into());
            };
            let wrap = crate::format::native::write::wrap(*wrap);
            Ok(format!(
                "{{ image: {{ file: \"{}\", wrap: {wrap}, encoding: {} }}{} }}",
                escape(&bitmap.written),
                if bitmap.raw { "linear" } else { "srgb" },
                texture_transform(pattern_from_object)?
            ))
        }
        ColorTexture::Pair {
            pattern:
                PlacedPattern {
                    pattern: Pattern::UvChecker(Projection::Uv),
                    pattern_from_object,
                },
            first,
            second,
        } => Ok(format!(
            "{{ uv_checker: {{}}, colors: [{}, {}]{} }}",
            color(first, bitmaps)?,
            color(second, bitmaps)?,
            texture_transform(pattern_from_object)?
        )),
        _ => Err("convert writes Mitsuba's bitmap and checkerboard textures only".into()),
    }
}

/// A file name in double quotes.
fn escape(written: &str) -> String {
    written.replace('\\', "/").replace('"', "\\\"")
}

/// `, transform: [..]` of a texture whose pattern_from_object is `m` (the native writer's).
fn texture_transform(m: &Affine3A) -> Result<String, String> {
    crate::format::native::write::texture_transform(m)
        .ok_or_else(|| "a texture's to_uv is degenerate".to_string())
}

/// Does the BSDF read the surface's uv (a texture, or anisotropic roughness along dP/du)?
fn reads_uv(model: &BsdfModel) -> bool {
    let textured = |c: &ColorSource| matches!(c, ColorSource::Texture(_));
    let anisotropic = |r: &Option<Roughness>| r.as_ref().is_some_and(|r| r.alpha_u != r.alpha_v);
    match model {
        BsdfModel::Diffuse { reflectance } => textured(reflectance),
        BsdfModel::Conductor {
            fresnel,
            tint,
            roughness,
        } => {
            textured(tint)
                || anisotropic(roughness)
                || match fresnel {
                    ConductorModel::Complex { eta, k } => textured(eta) || textured(k),
                    ConductorModel::Reflectance(r) => textured(r),
                }
        }
        BsdfModel::Dielectric {
            roughness,
            reflectance,
            transmittance,
            ..
        } => anisotropic(roughness) || textured(reflectance) || textured(transmittance),
        BsdfModel::ThinDielectric {
            reflectance,
            transmittance,
            ..
        } => textured(reflectance) || textured(transmittance),
        BsdfModel::Plastic {
            diffuse, specular, ..
        } => textured(diffuse) || textured(specular),
        BsdfModel::MetallicRoughness { .. } => true,
    }
}

fn scalar(s: &ScalarSource) -> Result<String, String> {
    match s {
        ScalarSource::Constant(v) => Ok(number(*v)),
        ScalarSource::Texture(_) => Err("convert writes colour textures only".into()),
    }
}

fn alpha(r: &Option<Roughness>) -> Result<String, String> {
    Ok(match r {
        None => "0".into(),
        Some(r) if r.alpha_u == r.alpha_v => scalar(&r.alpha_u)?,
        Some(r) => format!("[{}, {}]", scalar(&r.alpha_u)?, scalar(&r.alpha_v)?),
    })
}

/// The `bsdf:` value of a material.
fn bsdf(spec: &BsdfSpec, bitmaps: &[Bitmap]) -> Result<String, String> {
    let color = |c: &ColorSource| color(c, bitmaps);
    let (int, ext) = (number(spec.int_ior), number(spec.ext_ior));
    Ok(match &spec.model {
        BsdfModel::Diffuse { reflectance } => {
            format!("{{ diffuse: {{ reflectance: {} }} }}", color(reflectance)?)
        }
        BsdfModel::Conductor {
            fresnel,
            tint,
            roughness,
        } => {
            let fresnel = match fresnel {
                ConductorModel::Complex { eta, k } => {
                    format!("eta: {}, k: {}", color(eta)?, color(k)?)
                }
                ConductorModel::Reflectance(r) => format!("reflectance: {}", color(r)?),
            };
            format!(
                "{{ conductor: {{ {fresnel}, tint: {}, alpha: {} }} }}",
                color(tint)?,
                alpha(roughness)?
            )
        }
        BsdfModel::Dielectric {
            roughness,
            reflectance,
            transmittance,
            ..
        } => format!(
            "{{ dielectric: {{ ior: {int}, exterior_ior: {ext}, alpha: {}, reflectance: {}, transmittance: {} }} }}",
            alpha(roughness)?,
            color(reflectance)?,
            color(transmittance)?
        ),
        BsdfModel::ThinDielectric {
            reflectance,
            transmittance,
            ..
        } => format!(
            "{{ thin_dielectric: {{ ior: {int}, exterior_ior: {ext}, reflectance: {}, transmittance: {} }} }}",
            color(reflectance)?,
            color(transmittance)?
        ),
        BsdfModel::Plastic {
            diffuse,
            specular,
            roughness,
            nonlinear,
            ..
        } => format!(
            "{{ plastic: {{ diffuse: {}, specular: {}, ior: {int}, exterior_ior: {ext}, alpha: {}, nonlinear: {nonlinear} }} }}",
            color(diffuse)?,
            color(specular)?,
            roughness.as_ref().map_or(Ok("0".to_string()), scalar)?
        ),
        BsdfModel::MetallicRoughness { .. } => {
            return Err("glTF's metallic-roughness material is not read from Mitsuba files".into())
        }
    })
}

/// `transform: [ { matrix: .. } ]`, or nothing for the identity.
fn transform(m: &Affine3A) -> String {
    if *m == Affine3A::IDENTITY {
        return String::new();
    }
    format!("\n    transform: [ {} ]", matrix_step(m))
}

/// The object's shape key and transform; `uv`: its BSDF reads the uv (rectangles and cubes are
/// then their inline meshes, with Mitsuba's uvs).
fn shape(spec: &ShapeSpec, uv: bool) -> String {
    let m = &spec.to_world;
    match &spec.geometry {
        Geometry::Sphere { center, radius } => format!(
            "sphere: {{ center: {}, radius: {} }}{}",
            vector(*center),
            number(*radius),
            transform(m)
        ),
        Geometry::Disk => format!(
            "disc: {{ center: [0, 0, 0], normal: [0, 0, {}], radius: 1 }}{}",
            if spec.flip_normals { -1 } else { 1 },
            transform(m)
        ),
        Geometry::Cylinder { p0, p1, radius } => format!(
            "cylinder: {{ base: {}, top: {}, radius: {}, open: true }}{}",
            vector(*p0),
            vector(*p1),
            number(*radius),
            transform(m)
        ),
        Geometry::Rectangle if !uv => {
            let (mesh, _) = object_mesh(spec);
            let mut corners: Vec<Vec3> = [0, 1, 2, 3]
                .iter()
                .map(|&i| m.transform_point3(mesh.positions[i]))
                .collect();
            // flip_normals is in the mesh; a mirroring to_world keeps Mitsuba's transformed normal.
            let flipped = spec.flip_normals != (m.matrix3.determinant() < 0.0);
            if flipped {
                corners.reverse();
            }
            let list: Vec<String> = corners.into_iter().map(vector).collect();
            format!("polygon: {{ vertices: [{}] }}", list.join(", "))
        }
        Geometry::Cube if !spec.flip_normals && !uv => format!(
            "box: {{ min: [-1, -1, -1], max: [1, 1, 1] }}{}",
            transform(m)
        ),
        Geometry::Mesh {
            written,
            ply: false,
            face_normals,
            ..
        } if !spec.flip_normals => format!(
            "mesh: {{ file: \"{}\", smooth: {} }}{}",
            escape(written),
            !face_normals,
            transform(m)
        ),
        Geometry::Rectangle | Geometry::Cube | Geometry::Mesh { .. } => {
            let (mesh, smooth) = object_mesh(spec);
            let mut text = format!(
                "mesh:\n      vertices: [{}]\n      triangles: [{}]",
                mesh.positions
                    .iter()
                    .map(|p| vector(*p))
                    .collect::<Vec<_>>()
                    .join(", "),
                mesh.indices
                    .iter()
                    .map(|t| format!("[{}, {}, {}]", t[0], t[1], t[2]))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            if !mesh.normals.is_empty() && smooth {
                let normals: Vec<String> = mesh.normals.iter().map(|n| vector(*n)).collect();
                let _ = write!(text, "\n      normals: [{}]", normals.join(", "));
            }
            if !mesh.uvs.is_empty() {
                let uvs: Vec<String> = mesh.uvs.iter().map(|uv| pair(*uv)).collect();
                let _ = write!(text, "\n      uvs: [{}]", uvs.join(", "));
            }
            let _ = write!(text, "\n      smooth: {smooth}{}", transform(m));
            text
        }
    }
}

/// A material name from the BSDF's id (letters, digits, _ and -), else its number.
fn material_name(
    spec: &BsdfSpec,
    index: usize,
    lit: bool,
    used: &mut HashMap<String, u32>,
) -> String {
    let base = spec
        .id
        .as_deref()
        .map(|id| {
            id.chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect::<String>()
        })
        .filter(|id| !id.is_empty())
        .unwrap_or_else(|| format!("bsdf{index}"));
    let base = if lit { format!("{base}_emitter") } else { base };
    let count = used.entry(base.clone()).or_insert(0);
    *count += 1;
    if *count == 1 {
        base
    } else {
        format!("{base}_{count}")
    }
}

/// The whole YAML document; Err for what the native format cannot say.
pub fn native(d: &Description, bitmaps: &[Bitmap], path: &Path) -> Result<String, String> {
    let mut out = String::new();
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let _ = writeln!(
        out,
        "# Converted from {name} (Mitsuba 3 XML) by lucent convert."
    );
    let camera = &d.sensor.camera;
    if camera.forward.cross(camera.up).dot(camera.right) < 0.0 {
        return Err(
            "the sensor's to_world mirrors the image, which the native camera cannot say".into(),
        );
    }
    let _ = writeln!(
        out,
        "camera: {{ position: {}, look_at: {}, up: {}, fov: {} }}",
        vector(camera.position),
        vector(camera.position + camera.forward),
        vector(camera.up),
        number(d.sensor.fov_x)
    );
    let filter = d.sensor.filter;
    let background = match &d.environment {
        None => String::new(),
        Some(Environment::Constant(c)) => format!(", background: {}", vector(*c)),
        Some(Environment::Map {
            written,
            up,
            front,
            scale,
            ..
        }) => format!(
            ", background: {{ environment: {{ file: \"{}\", up: {}, front: {}, intensity: {} }} }}",
            escape(written),
            vector(*up),
            vector(*front),
            number(*scale)
        ),
    };
    let _ = writeln!(
        out,
        "image: {{ width: {}, height: {}, spp: {}, max_depth: {}, integrator: path, rr_depth: {}, encoding: srgb, filter: {{ kind: {}, radius: {} }}{background} }}",
        d.sensor.width,
        d.sensor.height,
        d.sensor.samples_per_pixel,
        // Mitsuba's unlimited depth (1024 here) as the native format's largest.
        d.max_depth.min(crate::limits::MAX_RAY_DEPTH),
        d.rr_depth,
        format!("{:?}", filter.kind).to_lowercase(),
        number(filter.radius)
    );
    if !d.lights.is_empty() {
        let _ = writeln!(out, "lights:");
        for light in &d.lights {
            match &light.kind {
                LightKind::Point { position, .. } => {
                    let _ = writeln!(
                        out,
                        "  - point: {{ position: {}, inverse_square: true, color: {} }}",
                        vector(*position),
                        vector(light.color)
                    );
                }
                LightKind::Directional { to_light } => {
                    let _ = writeln!(
                        out,
                        "  - directional: {{ direction: {}, color: {} }}",
                        vector(-*to_light),
                        vector(light.color)
                    );
                }
                _ => return Err("only point and directional lights come from Mitsuba".into()),
            }
        }
    }
    let mut names: HashMap<(usize, [u32; 3]), String> = HashMap::new();
    let mut used = HashMap::new();
    let mut materials = String::new();
    let mut objects = String::new();
    for (shape_spec, &index) in d.shapes.iter().zip(&d.shape_bsdf) {
        let spec = &d.bsdfs[index];
        let key = (index, shape_spec.emission.to_array().map(f32::to_bits));
        let lit = shape_spec.emission != Vec3::ZERO;
        let name = match names.entry(key) {
            Entry::Occupied(known) => known.get().clone(),
            Entry::Vacant(slot) => {
                let name = material_name(spec, index, lit, &mut used);
                let emission = if lit {
                    format!(
                        ", emission: {}, one_sided_emission: true",
                        vector(shape_spec.emission)
                    )
                } else {
                    String::new()
                };
                let _ = writeln!(
                    materials,
                    "  {name}: {{ two_sided: {}{emission}, bsdf: {} }}",
                    spec.two_sided,
                    bsdf(spec, bitmaps)?
                );
                slot.insert(name).clone()
            }
        };
        let uv = reads_uv(&spec.model);
        let _ = writeln!(
            objects,
            "  - {}\n    material: {name}",
            shape(shape_spec, uv)
        );
    }
    let _ = writeln!(out, "materials:\n{materials}objects:\n{objects}");
    Ok(out)
}
