//! `lucent convert model.gltf -o scene.yaml`: the scene the glTF reader builds, written as a
//! native scene and a folder beside it named after it (`scene_files/`) holding each glTF mesh
//! primitive once as a binary PLY file (positions, normals, the material's uvs, COLOR_0) and
//! each texture the materials read as an OpenEXR file (float, linear: the factor-baked channel
//! images the reader derived, so they read back exactly). A mesh placed by several nodes
//! becomes a definition and its instances; materials are written with every Whitted key and
//! the `metallic_roughness` BSDF, so both integrators render what they render from the glTF
//! file. The folder is written under a temporary name and renamed into place before the YAML
//! file is written atomically: an error leaves nothing half-written. Normal maps are written as
//! the native `normal_map:` with the primitive's tangents (given or computed) as PLY
//! `tx ty tz tw`; KHR_texture_transform as the texture's `transform:` (its inverse:
//! `native::write::texture_transform`, shared with the Mitsuba writer); COLOR_0 times a base
//! colour texture or factor as `product:`; wraps (MIRRORED_REPEAT, different wrapS and wrapT) as
//! the native `wrap:`. Only a degenerate texture transform (a zero scale) is refused, naming the
//! glTF material.

use super::document::{self, Document};
use super::{build_planned, Plan};
use crate::format::native::write::{matrix_step, number, texture_transform, vector};
use crate::format::{LoadError, LoadOptions, Warning};
use crate::light::{LightKind, Shadows};
use crate::material::{Fresnel, Highlight, Material};
use crate::scene::Scene;
use crate::shape::TriangleMesh;
use crate::texture::image::{TextureImage, Wrap};
use crate::texture::{ColorSource, ColorTexture, Pattern, PlacedPattern, Projection, ScalarSource};
use glam::{Affine3A, Vec3, Vec4};
use std::collections::HashMap;
use std::fmt::Write;
use std::path::Path;
use std::sync::Arc;

/// Converts `path` and writes `output` and its files folder; the warnings are the reader's.
pub fn convert(path: &Path, output: &Path) -> Result<Vec<Warning>, LoadError> {
    let document = document::read(path)?;
    let mut plan = Plan::default();
    let loaded = build_planned(&document, &LoadOptions::default(), &mut plan)?;
    let stem = output
        .file_stem()
        .map_or_else(|| "scene".to_string(), |s| s.to_string_lossy().into_owned());
    let folder_name = format!("{stem}_files");
    let mut writer = Writer {
        document: &document,
        folder: folder_name.clone(),
        files: Vec::new(),
        images: HashMap::new(),
    };
    let text = writer.scene(&loaded.scene, &plan)?;
    let directory = output
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    write_all(directory, &folder_name, &writer.files, output, &text).map_err(|message| {
        LoadError::File {
            path: output.to_path_buf(),
            message,
        }
    })?;
    Ok(loaded.warnings)
}

/// The files folder under a temporary name, renamed over an older one, then the YAML file.
fn write_all(
    directory: &Path,
    folder: &str,
    files: &[(String, Vec<u8>)],
    output: &Path,
    text: &str,
) -> Result<(), String> {
    let pid = std::process::id();
    let partial = directory.join(format!(".{folder}.partial-{pid}"));
    let old = directory.join(format!(".{folder}.old-{pid}"));
    let target = directory.join(folder);
    let io = |what: &Path, e: std::io::Error| {
        format!("{}: {}", what.display(), crate::io::io_message(&e))
    };
    let _ = std::fs::remove_dir_all(&partial);
    let written = (|| {
        std::fs::create_dir(&partial).map_err(|e| io(&partial, e))?;
        for (name, bytes) in files {
            let file = partial.join(name);
            std::fs::write(&file, bytes).map_err(|e| io(&file, e))?;
        }
        let had_old = target.exists();
        if had_old {
            std::fs::rename(&target, &old).map_err(|e| io(&target, e))?;
        }
        if let Err(e) = std::fs::rename(&partial, &target) {
            if had_old {
                let _ = std::fs::rename(&old, &target);
            }
            return Err(io(&target, e));
        }
        if let Err(e) = crate::io::write_atomically(output, text.as_bytes()) {
            let _ = std::fs::remove_dir_all(&target);
            if had_old {
                let _ = std::fs::rename(&old, &target);
            }
            return Err(io(output, e));
        }
        let _ = std::fs::remove_dir_all(&old);
        Ok(())
    })();
    if written.is_err() {
        let _ = std::fs::remove_dir_all(&partial);
    }
    written
}

struct Writer<'a> {
    document: &'a Document,
    folder: String,
    files: Vec<(String, Vec<u8>)>,
    /// Texture images written so far, by address.
    images: HashMap<*const TextureImage, String>,
}

/// A quoted YAML string.
fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

/// An object's `transform:` list holding the one matrix step of `m`.
fn matrix(m: &Affine3A) -> String {
    format!("[{}]", matrix_step(m))
}

impl Writer<'_> {
    fn refuse(&self, material: Option<usize>, what: &str) -> LoadError {
        let at = material.map_or_else(|| "materials".to_string(), |m| format!("materials[{m}]"));
        self.document.error(
            &at,
            format!("{what} cannot be written to a native scene yet (render the glTF file itself)"),
        )
    }

    fn scene(&mut self, scene: &Scene, plan: &Plan) -> Result<String, LoadError> {
        let mut out = String::new();
        let source = self
            .document
            .path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let _ = writeln!(
            out,
            "# {} converted by lucent convert; meshes and textures in {}/.",
            source.replace('\n', " "),
            self.folder
        );
        let _ = writeln!(
            out,
            "image: {{ width: {}, height: {}, spp: {}, max_depth: {}, integrator: path, encoding: srgb }}",
            scene.width, scene.height, scene.samples_per_pixel, scene.max_depth
        );
        let c = &scene.camera;
        let fov = (2.0 * c.half_width.atan()).to_degrees();
        let projection = match c.projection {
            crate::camera::Projection::Orthographic { half_width } => format!(
                ", projection: orthographic, view_width: {}",
                number(2.0 * half_width)
            ),
            _ => String::new(),
        };
        let _ = writeln!(
            out,
            "camera: {{ position: {}, look_at: {}, up: {}, fov: {}{projection} }}",
            vector(c.position),
            vector(c.position + c.forward),
            vector(c.up),
            number(fov)
        );
        out.push_str("lights:\n");
        if scene.ambient != Vec3::ZERO {
            let _ = writeln!(out, "  - ambient: {{ color: {} }}", vector(scene.ambient));
        }
        for light in &scene.lights {
            let shadows = match light.shadows {
                Shadows::Filtered => "",
                Shadows::Opaque => ", shadows: opaque",
                Shadows::None => ", shadows: none",
            };
            let color = vector(light.color);
            let line = match &light.kind {
                LightKind::Point {
                    position,
                    inverse_square,
                } => format!(
                    "point: {{ position: {}, inverse_square: {inverse_square}, color: {color}{shadows} }}",
                    vector(*position)
                ),
                LightKind::Directional { to_light } => format!(
                    "directional: {{ direction: {}, color: {color}{shadows} }}",
                    vector(-*to_light)
                ),
                LightKind::Spot(s) => {
                    let outer = s.cos_outer.clamp(-1.0, 1.0).acos().to_degrees();
                    let inner = s.cos_inner.clamp(-1.0, 1.0).acos().to_degrees();
                    format!(
                        "spot: {{ position: {}, direction: {}, cone_angle: {}, penumbra_angle: {}, inverse_square: {}, color: {color}{shadows} }}",
                        vector(s.position),
                        vector(s.axis),
                        number(outer),
                        number((outer - inner).max(0.0)),
                        s.inverse_square
                    )
                }
                _ => continue, // glTF lights are points, spots and suns only
            };
            let _ = writeln!(out, "  - {line}");
        }
        out.push_str("materials:\n");
        let mut used: Vec<u32> = plan
            .parts
            .values()
            .flat_map(|parts| parts.iter().map(|(_, m)| *m))
            .collect();
        used.sort_unstable();
        used.dedup();
        for &m in &used {
            let source = plan.material_source.get(&m).copied().flatten();
            let Some(material) = scene.materials.get(m as usize) else {
                continue;
            };
            let text = self.material(material, source)?;
            let _ = writeln!(out, "  m{m}: {text}");
        }
        // Meshes: every part once as a PLY file.
        let mut mesh_indices: Vec<usize> = plan.parts.keys().copied().collect();
        mesh_indices.sort_unstable();
        let mut files_of: HashMap<usize, Vec<(String, bool, u32)>> = HashMap::new();
        for &index in &mesh_indices {
            let mut files = Vec::new();
            for (k, (part, material)) in plan.parts[&index].iter().enumerate() {
                let name = format!("mesh{index}_{k}.ply");
                self.files
                    .push((name.clone(), ply(&part.mesh, &part.tangents)));
                files.push((format!("{}/{name}", self.folder), part.smooth, *material));
            }
            files_of.insert(index, files);
        }
        let object = |file: &str, smooth: bool, material: u32| {
            format!(
                "{{ mesh: {{ file: {}, smooth: {smooth} }}, material: m{material} }}",
                quoted(file)
            )
        };
        let instanced: Vec<usize> = mesh_indices
            .iter()
            .copied()
            .filter(|i| {
                plan.placements
                    .iter()
                    .any(|(p, inst)| *inst && p.index == *i)
            })
            .collect();
        if !instanced.is_empty() {
            out.push_str("definitions:\n");
            for index in &instanced {
                let _ = writeln!(out, "  mesh{index}:");
                for (file, smooth, material) in &files_of[index] {
                    let _ = writeln!(out, "    - {}", object(file, *smooth, *material));
                }
            }
        }
        out.push_str("objects:\n");
        for (placed, instance) in &plan.placements {
            let transform = matrix(&placed.world_from_local);
            if *instance {
                let _ = writeln!(
                    out,
                    "  - {{ instance: mesh{}, transform: {transform} }}",
                    placed.index
                );
                continue;
            }
            for (file, smooth, material) in files_of.get(&placed.index).into_iter().flatten() {
                let body = object(file, *smooth, *material);
                let body = body.strip_suffix(" }").unwrap_or(&body);
                let _ = writeln!(out, "  - {body}, transform: {transform} }}");
            }
        }
        Ok(out)
    }

    /// A material with every Whitted key and its BSDF.
    fn material(&mut self, m: &Material, source: Option<usize>) -> Result<String, LoadError> {
        let t = m.textures.as_deref();
        if t.is_some_and(|t| t.bump.is_some()) {
            return Err(self.refuse(source, "a bump map"));
        }
        let color = |slot: Option<&ColorSource>, constant: Vec3| {
            slot.cloned().unwrap_or(ColorSource::Constant(constant))
        };
        let scalar = |slot: Option<&ScalarSource>, constant: f32| {
            slot.cloned().unwrap_or(ScalarSource::Constant(constant))
        };
        let mut keys = vec![
            (
                "color",
                self.color(&color(t.and_then(|t| t.color.as_ref()), m.color), source)?,
            ),
            (
                "ambient",
                self.scalar(
                    &scalar(t.and_then(|t| t.ambient.as_ref()), m.ambient),
                    source,
                )?,
            ),
            (
                "diffuse",
                self.scalar(
                    &scalar(t.and_then(|t| t.diffuse.as_ref()), m.diffuse),
                    source,
                )?,
            ),
            (
                "specular",
                self.scalar(
                    &scalar(t.and_then(|t| t.specular.as_ref()), m.specular),
                    source,
                )?,
            ),
            (
                "shininess",
                self.scalar(
                    &scalar(t.and_then(|t| t.shininess.as_ref()), m.shininess),
                    source,
                )?,
            ),
            (
                "reflection",
                self.scalar(
                    &scalar(t.and_then(|t| t.reflection.as_ref()), m.reflection),
                    source,
                )?,
            ),
            (
                "reflection_color",
                self.color(
                    &color(
                        t.and_then(|t| t.reflection_color.as_ref()),
                        m.reflection_color,
                    ),
                    source,
                )?,
            ),
            (
                "transmission",
                self.scalar(
                    &scalar(t.and_then(|t| t.transmission.as_ref()), m.transmission),
                    source,
                )?,
            ),
            (
                "emission",
                self.color(
                    &color(t.and_then(|t| t.emission.as_ref()), m.emission),
                    source,
                )?,
            ),
        ];
        keys.push(("ior", number(m.ior)));
        keys.push((
            "highlight",
            match m.highlight {
                Highlight::Phong => "phong",
                Highlight::Blinn => "blinn",
            }
            .into(),
        ));
        keys.push((
            "fresnel",
            match m.fresnel {
                Fresnel::None => "none",
                Fresnel::Exact => "exact",
                Fresnel::Schlick => "schlick",
            }
            .into(),
        ));
        keys.push(("two_sided", m.two_sided.to_string()));
        if let Some(bsdf) = &m.bsdf {
            if let crate::bsdf::BsdfModel::MetallicRoughness {
                base_color,
                metallic,
                alpha,
                transmission,
                ior,
                opacity,
            } = &**bsdf
            {
                let mut bsdf_keys = vec![
                    format!("base_color: {}", self.color(base_color, source)?),
                    format!("metallic: {}", self.scalar(metallic, source)?),
                    format!("alpha: {}", self.scalar(alpha, source)?),
                    format!("transmission: {}", self.scalar(transmission, source)?),
                    format!("ior: {}", number(*ior)),
                ];
                if let Some(o) = opacity {
                    bsdf_keys.push(format!("opacity: {}", self.scalar(o, source)?));
                }
                keys.push((
                    "bsdf",
                    format!("{{ metallic_roughness: {{ {} }} }}", bsdf_keys.join(", ")),
                ));
            }
        }
        if let Some(map) = t.and_then(|t| t.normal_map.as_ref()) {
            let image = self.image(&map.image, map.wrap)?;
            let transform = self.transform(&map.uv_transform, source)?;
            keys.push((
                "normal_map",
                format!("{{ {image}, scale: {}{transform} }}", number(map.scale)),
            ));
        }
        let body: Vec<String> = keys.iter().map(|(k, v)| format!("{k}: {v}")).collect();
        Ok(format!("{{ {} }}", body.join(", ")))
    }

    /// `, transform: [..]` of a texture's uv transform (KHR_texture_transform), nothing for
    /// none; a degenerate one (a zero scale) is refused.
    fn transform(&self, m: &Affine3A, source: Option<usize>) -> Result<String, LoadError> {
        texture_transform(m).ok_or_else(|| {
            self.refuse(
                source,
                "a degenerate texture transform (KHR_texture_transform with a zero scale)",
            )
        })
    }

    /// The native `image:` of a texture image (written once as EXR).
    fn image(&mut self, image: &Arc<TextureImage>, wrap: Wrap) -> Result<String, LoadError> {
        let wrap = crate::format::native::write::wrap(wrap);
        let key = Arc::as_ptr(image);
        let name = match self.images.get(&key) {
            Some(name) => name.clone(),
            None => {
                let name = format!("texture{}.exr", self.images.len());
                let (width, height) = image.size();
                let channel =
                    |i: usize| -> Vec<f32> { image.pixels().iter().map(|p| p[i]).collect() };
                use exr::prelude::{AnyChannel, FlatSamples};
                let channels = ["R", "G", "B"]
                    .iter()
                    .enumerate()
                    .map(|(i, n)| AnyChannel::new(*n, FlatSamples::F32(channel(i))))
                    .collect();
                let bytes = crate::image::encode_exr_with_attributes(
                    width as u32,
                    height as u32,
                    channels,
                    Vec::new(),
                )
                .map_err(|e| {
                    self.document
                        .error("images", format!("cannot encode a texture: {e}"))
                })?;
                self.files.push((name.clone(), bytes));
                self.images.insert(key, name.clone());
                name
            }
        };
        Ok(format!(
            "image: {{ file: {}, wrap: {wrap} }}",
            quoted(&format!("{}/{name}", self.folder))
        ))
    }

    fn color(&mut self, c: &ColorSource, source: Option<usize>) -> Result<String, LoadError> {
        let texture = match c {
            ColorSource::Constant(v) => return Ok(vector(*v)),
            ColorSource::Texture(texture) => texture,
        };
        Ok(match &**texture {
            ColorTexture::Image {
                image,
                projection: Projection::Uv,
                wrap,
                pattern_from_object,
            } => format!(
                "{{ {}{} }}",
                self.image(image, *wrap)?,
                self.transform(pattern_from_object, source)?
            ),
            ColorTexture::VertexColors => "{ vertex_colors: {} }".into(),
            ColorTexture::Pair {
                pattern,
                first,
                second,
            } => {
                let key = self.pattern(pattern, source)?;
                format!(
                    "{{ {key}, colors: [{}, {}]{} }}",
                    self.color(first, source)?,
                    self.color(second, source)?,
                    self.transform(&pattern.pattern_from_object, source)?
                )
            }
            ColorTexture::Product(a, b) => format!(
                "{{ product: [{}, {}] }}",
                self.color(a, source)?,
                self.color(b, source)?
            ),
            _ => return Err(self.refuse(source, "a procedural texture")),
        })
    }

    fn scalar(&mut self, s: &ScalarSource, source: Option<usize>) -> Result<String, LoadError> {
        match s {
            ScalarSource::Constant(v) => Ok(number(*v)),
            ScalarSource::Texture(t) => Ok(format!(
                "{{ {}, range: [{}, {}]{} }}",
                self.pattern(&t.pattern, source)?,
                number(t.low),
                number(t.high),
                self.transform(&t.pattern.pattern_from_object, source)?
            )),
        }
    }

    /// The pattern key of an image or a coverage pattern (the only ones glTF makes); the
    /// caller writes its transform.
    fn pattern(
        &mut self,
        placed: &PlacedPattern,
        source: Option<usize>,
    ) -> Result<String, LoadError> {
        match &placed.pattern {
            Pattern::Image {
                image,
                projection: Projection::Uv,
                wrap,
            } => self.image(image, *wrap),
            Pattern::Coverage {
                image,
                factor,
                cutoff,
            } => {
                let mut keys = Vec::new();
                if let Some((image, wrap)) = image {
                    keys.push(self.image(image, *wrap)?);
                }
                keys.push(format!("factor: {}", number(*factor)));
                if let Some(c) = cutoff {
                    keys.push(format!("cutoff: {}", number(*c)));
                }
                Ok(format!("coverage: {{ {} }}", keys.join(", ")))
            }
            _ => Err(self.refuse(source, "a procedural texture")),
        }
    }
}

/// A binary little-endian PLY file of the mesh: x y z, nx ny nz, u v, red green blue and alpha
/// (floats, linear) and the tangents tx ty tz tw where it has them, and the triangles.
fn ply(mesh: &TriangleMesh, tangent_data: &[Vec4]) -> Vec<u8> {
    let n = mesh.positions.len();
    let tangents = tangent_data.len() == n;
    let normals = mesh.normals.len() == n;
    let uvs = mesh.uvs.len() == n;
    let colors = mesh.colors.len() == n;
    let alphas = mesh.alphas.len() == n;
    let mut header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment written by lucent convert\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
    );
    if normals {
        header.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    if uvs {
        header.push_str("property float u\nproperty float v\n");
    }
    if colors {
        header.push_str("property float red\nproperty float green\nproperty float blue\n");
    }
    if alphas {
        header.push_str("property float alpha\n");
    }
    if tangents {
        header.push_str(
            "property float tx\nproperty float ty\nproperty float tz\nproperty float tw\n",
        );
    }
    let _ = write!(
        header,
        "element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.indices.len()
    );
    let mut bytes = header.into_bytes();
    let mut put = |v: f32| bytes.extend_from_slice(&v.to_le_bytes());
    for i in 0..n {
        let p = mesh.positions[i];
        [p.x, p.y, p.z].into_iter().for_each(&mut put);
        if normals {
            let v = mesh.normals[i];
            [v.x, v.y, v.z].into_iter().for_each(&mut put);
        }
        if uvs {
            let v = mesh.uvs[i];
            [v.x, v.y].into_iter().for_each(&mut put);
        }
        if colors {
            let v = mesh.colors[i];
            [v.x, v.y, v.z].into_iter().for_each(&mut put);
        }
        if alphas {
            put(mesh.alphas[i]);
        }
        if let (true, Some(t)) = (tangents, tangent_data.get(i)) {
            [t.x, t.y, t.z, t.w].into_iter().for_each(&mut put);
        }
    }
    for t in &mesh.indices {
        bytes.push(3);
        for i in t {
            bytes.extend_from_slice(&i.to_le_bytes());
        }
    }
    bytes
}
