//! glTF materials as lucent materials: pbrMetallicRoughness, emission, alpha modes,
//! double-sidedness and the KHR_materials_transmission, _ior and _emissive_strength extensions
//! become a [`BsdfModel::MetallicRoughness`] for the path tracer plus the Whitted keys of its
//! fallback look (docs/formats.md, "glTF 2.0"). Textures are decoded once per image and baked
//! with their factors into the channel each parameter reads: base colour and emission are sRGB
//! (decoded to linear), metallic is the blue channel and roughness the green one (stored as
//! α = roughness²), alpha coverage the base colour's alpha, transmission the red channel,
//! normal maps linear RGB. Samplers' wrapS and wrapT wrap each axis; KHR_texture_transform
//! becomes the texture's uv transform. A material reads all its textures at one TEXCOORD set
//! ([`uv_use`]): the base colour texture's, else the first textured slot's.

use super::document::Document;
use crate::bsdf::BsdfModel;
use crate::format::native::whitted_fallback::whitted_fallback;
use crate::format::LoadError;
use crate::material::Material;
use crate::texture::image::{srgb_to_linear, AxisWrap, TextureImage, Wrap};
use crate::texture::{
    ColorSource, ColorTexture, MaterialTextures, NormalMap, Pattern, PlacedPattern, Projection,
    ScalarSource, ScalarTexture,
};
use glam::{Affine3A, Vec3, Vec4};
use gltf::material::AlphaMode;
use std::collections::HashMap;
use std::sync::Arc;

/// An image's pixels decoded to RGBA in [0, 1] as stored (not yet linearised).
struct Rgba {
    width: usize,
    height: usize,
    pixels: Vec<Vec4>,
}

/// Which derived texture of an image, with the factor bits baked into it.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Channel {
    BaseColor([u32; 3]),
    Emission([u32; 3]),
    Metallic(u32),
    Alpha(u32),
    /// Alpha times the factor (MASK compares it with its cutoff after filtering,
    /// [`Pattern::Coverage`]).
    Coverage(u32),
    Transmission(u32),
    /// Linear RGB as stored (a normal map).
    Raw,
}

/// Decoded images and the textures derived from them, each built once.
#[derive(Default)]
pub struct Images {
    decoded: HashMap<usize, Arc<Rgba>>,
    derived: HashMap<(usize, Channel), Arc<TextureImage>>,
}

/// A texture reference as lucent needs it: the image, its wrap modes, its uv transform.
struct TextureRef {
    image: usize,
    wrap: Wrap,
    /// Lucent's (u, v, 0) to the image's: KHR_texture_transform, identity without it.
    uv_transform: Affine3A,
}

/// What a primitive's vertices carry that its material reads: COLOR_0's colour (the base colour
/// multiplies it) and alpha (the coverage multiplies it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct VertexData {
    pub colors: bool,
    pub alphas: bool,
}

/// Which TEXCOORD set a material's textures read, and whether it maps normals (its meshes then
/// need tangents).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UvUse {
    pub set: u32,
    pub normal_map: bool,
}

/// The TEXCOORD set a texture reads: KHR_texture_transform's texCoord, else its own.
fn tex_coord_of(tex_coord: u32, transform: Option<&gltf::json::Value>) -> u32 {
    transform
        .and_then(|t| t.get("texCoord"))
        .and_then(|v| v.as_u64())
        .map_or(tex_coord, |v| v.min(u32::MAX as u64) as u32)
}

/// Every texture slot of a material that lucent reads: its JSON path, its TEXCOORD set.
fn texture_slots(material: &gltf::Material) -> Vec<(String, u32)> {
    let at = format!("materials[{}]", material.index().unwrap_or(0));
    let transform = "KHR_texture_transform";
    let info = |i: &gltf::texture::Info| tex_coord_of(i.tex_coord(), i.extension_value(transform));
    let pbr = material.pbr_metallic_roughness();
    let mut slots = Vec::new();
    if let Some(t) = pbr.base_color_texture() {
        slots.push((
            format!("{at}.pbrMetallicRoughness.baseColorTexture"),
            info(&t),
        ));
    }
    if let Some(t) = pbr.metallic_roughness_texture() {
        slots.push((
            format!("{at}.pbrMetallicRoughness.metallicRoughnessTexture"),
            info(&t),
        ));
    }
    if let Some(t) = material.normal_texture() {
        let set = tex_coord_of(t.tex_coord(), t.extension_value(transform));
        slots.push((format!("{at}.normalTexture"), set));
    }
    if let Some(t) = material.emissive_texture() {
        slots.push((format!("{at}.emissiveTexture"), info(&t)));
    }
    if let Some(t) = material
        .transmission()
        .and_then(|t| t.transmission_texture())
    {
        slots.push((
            format!("{at}.extensions.KHR_materials_transmission.transmissionTexture"),
            info(&t),
        ));
    }
    slots
}

/// The TEXCOORD set and the normal map of a material (None: glTF's default material).
pub fn uv_use(material: Option<&gltf::Material>) -> UvUse {
    let Some(material) = material else {
        return UvUse::default();
    };
    UvUse {
        set: texture_slots(material).first().map_or(0, |s| s.1),
        normal_map: material.normal_texture().is_some(),
    }
}

/// The uv transform of KHR_texture_transform in lucent's uv (v = 1 − glTF's v): glTF's
/// uv' = offset + R(rotation) (scale ∘ uv), R turning u toward −v in glTF's v-down space
/// (u' = cos u + sin v, v' = −sin u + cos v, as glTF issue 1563 and the sample renderers
/// have it), conjugated by the flip of v.
fn uv_transform_of(transform: Option<&gltf::json::Value>) -> Affine3A {
    let Some(t) = transform else {
        return Affine3A::IDENTITY;
    };
    let pair = |key: &str, default: f32| -> [f32; 2] {
        let v = t.get(key).and_then(|v| v.as_array());
        let at = |i: usize| {
            v.and_then(|a| a.get(i))
                .and_then(|x| x.as_f64())
                .map_or(default, |x| x as f32)
        };
        [at(0), at(1)]
    };
    let [ox, oy] = pair("offset", 0.0);
    let [sx, sy] = pair("scale", 1.0);
    let rotation = t.get("rotation").and_then(|v| v.as_f64()).unwrap_or(0.0) as f32;
    let (s, c) = rotation.sin_cos();
    let gltf_uv = Affine3A::from_cols(
        Vec3::new(c * sx, -s * sx, 0.0).into(),
        Vec3::new(s * sy, c * sy, 0.0).into(),
        Vec3::Z.into(),
        Vec3::new(ox, oy, 0.0).into(),
    );
    let flip = Affine3A::from_cols(
        Vec3::X.into(),
        Vec3::NEG_Y.into(),
        Vec3::Z.into(),
        Vec3::Y.into(),
    );
    let combined = flip * gltf_uv * flip;
    if combined.is_finite() {
        combined
    } else {
        Affine3A::IDENTITY
    }
}

fn axis_wrap(mode: gltf::texture::WrappingMode) -> AxisWrap {
    match mode {
        gltf::texture::WrappingMode::ClampToEdge => AxisWrap::Clamp,
        gltf::texture::WrappingMode::Repeat => AxisWrap::Repeat,
        gltf::texture::WrappingMode::MirroredRepeat => AxisWrap::Mirror,
    }
}

impl Images {
    fn decode(&mut self, document: &Document, index: usize) -> Result<Arc<Rgba>, LoadError> {
        if let Some(found) = self.decoded.get(&index) {
            return Ok(found.clone());
        }
        let at = format!("images[{index}]");
        let Some(image) = document.gltf.images().nth(index) else {
            return Err(document.error(&at, "no such image"));
        };
        // From the JSON, not `image.source()`, which unwraps what validation can let through
        // (an image with neither uri nor bufferView, a bufferView without mimeType: fuzzed).
        let json = &document.gltf.as_json().images[image.index()];
        let bytes = match (&json.buffer_view, &json.uri) {
            (Some(view), _) => {
                let Some(view) = document.gltf.views().nth(view.value()) else {
                    return Err(document.error(&format!("{at}.bufferView"), "no such buffer view"));
                };
                document.view_bytes(&view)?.to_vec()
            }
            (None, Some(uri)) => document.uri_bytes(uri, &format!("{at}.uri"))?,
            (None, None) => {
                return Err(document.error(&at, "neither uri nor bufferView: no image data"));
            }
        };
        let decoded = image::load_from_memory(&bytes)
            .map_err(|e| document.error(&at, format!("cannot decode the image: {e}")))?
            .into_rgba32f();
        let (width, height) = (decoded.width() as usize, decoded.height() as usize);
        if width == 0 || height == 0 {
            return Err(document.error(&at, "the image is empty"));
        }
        let pixels = decoded.pixels().map(|p| Vec4::from(p.0)).collect();
        let rgba = Arc::new(Rgba {
            width,
            height,
            pixels,
        });
        self.decoded.insert(index, rgba.clone());
        Ok(rgba)
    }

    /// The lucent image of one channel of an image, factors baked in.
    fn derived(
        &mut self,
        document: &Document,
        index: usize,
        channel: Channel,
    ) -> Result<Arc<TextureImage>, LoadError> {
        if let Some(found) = self.derived.get(&(index, channel)) {
            return Ok(found.clone());
        }
        let rgba = self.decode(document, index)?;
        let linear = |p: Vec4| {
            Vec3::new(
                srgb_to_linear(p.x),
                srgb_to_linear(p.y),
                srgb_to_linear(p.z),
            )
        };
        let bits = |b: [u32; 3]| {
            Vec3::new(
                f32::from_bits(b[0]),
                f32::from_bits(b[1]),
                f32::from_bits(b[2]),
            )
        };
        let pixels: Vec<Vec3> = rgba
            .pixels
            .iter()
            .map(|&p| match channel {
                Channel::BaseColor(f) | Channel::Emission(f) => linear(p) * bits(f),
                Channel::Metallic(f) => Vec3::splat(p.z * f32::from_bits(f)),
                Channel::Alpha(f) => Vec3::splat((p.y * f32::from_bits(f)).powi(2)),
                Channel::Coverage(f) => Vec3::splat(p.w * f32::from_bits(f)),
                Channel::Transmission(f) => Vec3::splat(p.x * f32::from_bits(f)),
                Channel::Raw => p.truncate(),
            })
            .collect();
        let image = TextureImage::from_pixels(rgba.width, rgba.height, pixels)
            .ok_or_else(|| document.error(&format!("images[{index}]"), "the image is empty"))?;
        let image = Arc::new(image);
        self.derived.insert((index, channel), image.clone());
        Ok(image)
    }
}

/// What a material needs of a texture slot.
fn texture_ref(texture: &gltf::Texture, transform: Option<&gltf::json::Value>) -> TextureRef {
    let sampler = texture.sampler();
    TextureRef {
        image: texture.source().index(),
        wrap: Wrap::per_axis(axis_wrap(sampler.wrap_s()), axis_wrap(sampler.wrap_t())),
        uv_transform: uv_transform_of(transform),
    }
}

fn info_ref(info: &gltf::texture::Info) -> TextureRef {
    texture_ref(
        &info.texture(),
        info.extension_value("KHR_texture_transform"),
    )
}

fn color_texture(image: Arc<TextureImage>, r: &TextureRef) -> ColorSource {
    ColorSource::Texture(Box::new(ColorTexture::Image {
        image,
        projection: Projection::Uv,
        wrap: r.wrap,
        pattern_from_object: r.uv_transform,
    }))
}

fn scalar_texture(image: Arc<TextureImage>, r: &TextureRef) -> ScalarSource {
    // The derived image is grey: its luminance is the value.
    ScalarSource::Texture(Box::new(ScalarTexture {
        pattern: PlacedPattern {
            pattern: Pattern::Image {
                image,
                projection: Projection::Uv,
                wrap: r.wrap,
            },
            pattern_from_object: r.uv_transform,
        },
        low: 0.0,
        high: 1.0,
    }))
}

fn bits3(v: Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}

/// The lucent material of `materials[index]`, or of glTF's default material (white, metallic
/// 1, roughness 1, as the specification defines it) for None. `vertex.colors`: the base colour
/// is multiplied by the surface's COLOR_0 (white where a primitive has none); `vertex.alphas`:
/// the alpha coverage (MASK, BLEND) by its alpha.
pub fn read(
    document: &Document,
    material: Option<gltf::Material>,
    vertex: VertexData,
    images: &mut Images,
    warnings: &mut Vec<String>,
) -> Result<Material, LoadError> {
    let with_vertex_colors = |base: ColorSource| {
        if !vertex.colors {
            return base;
        }
        let colors = ColorSource::Texture(Box::new(ColorTexture::VertexColors));
        match base {
            ColorSource::Constant(c) if c == Vec3::ONE => colors,
            base => ColorSource::Texture(Box::new(ColorTexture::Product(colors, base))),
        }
    };
    let Some(material) = material else {
        return Ok(build(
            BsdfModel::MetallicRoughness {
                base_color: with_vertex_colors(ColorSource::Constant(Vec3::ONE)),
                metallic: ScalarSource::Constant(1.0),
                alpha: ScalarSource::Constant(1.0),
                transmission: ScalarSource::Constant(0.0),
                ior: 1.5,
                opacity: None,
            },
            Vec3::ZERO,
            None,
            None,
            false,
            false,
        ));
    };
    let at = format!("materials[{}]", material.index().unwrap_or(0));
    let slots = texture_slots(&material);
    if let Some((_, set)) = slots.first() {
        for (path, other) in &slots[1..] {
            if other != set {
                warnings.push(format!(
                    "{path}: reads TEXCOORD_{other}, but the material's first texture reads \
                     TEXCOORD_{set}: TEXCOORD_{set} used (one set per material)"
                ));
            }
        }
    }
    let pbr = material.pbr_metallic_roughness();
    let factor = Vec4::from(pbr.base_color_factor());
    let base_ref = pbr.base_color_texture().map(|t| info_ref(&t));
    let base_color = match &base_ref {
        Some(t) => {
            let image = images.derived(
                document,
                t.image,
                Channel::BaseColor(bits3(factor.truncate())),
            )?;
            color_texture(image, t)
        }
        None => ColorSource::Constant(factor.truncate()),
    };
    let base_color = with_vertex_colors(base_color);
    let mr_ref = pbr.metallic_roughness_texture().map(|t| info_ref(&t));
    let (metallic, alpha) = match &mr_ref {
        Some(t) => (
            scalar_texture(
                images.derived(
                    document,
                    t.image,
                    Channel::Metallic(pbr.metallic_factor().to_bits()),
                )?,
                t,
            ),
            scalar_texture(
                images.derived(
                    document,
                    t.image,
                    Channel::Alpha(pbr.roughness_factor().to_bits()),
                )?,
                t,
            ),
        ),
        None => (
            ScalarSource::Constant(pbr.metallic_factor()),
            ScalarSource::Constant(pbr.roughness_factor().powi(2)),
        ),
    };
    let cutoff = material.alpha_cutoff().unwrap_or(0.5);
    let opacity = match material.alpha_mode() {
        AlphaMode::Opaque => None,
        mode if vertex.alphas || (mode == AlphaMode::Mask && base_ref.is_some()) => {
            // The filtered texel's alpha times the factor (times the vertex's), compared with
            // the cutoff after they are read and multiplied, as the specification has it: a
            // MASK surface is there or not at every point (a cutoff baked into the texels
            // would be blended between them, a band of partial coverage around every hole).
            let cutoff = (mode == AlphaMode::Mask).then_some(cutoff);
            let image = match &base_ref {
                Some(t) => Some((
                    images.derived(document, t.image, Channel::Coverage(1f32.to_bits()))?,
                    t,
                )),
                None => None,
            };
            Some(ScalarSource::Texture(Box::new(ScalarTexture {
                pattern: PlacedPattern {
                    pattern_from_object: image
                        .as_ref()
                        .map_or(Affine3A::IDENTITY, |(_, t)| t.uv_transform),
                    pattern: Pattern::Coverage {
                        image: image.map(|(i, t)| (i, t.wrap)),
                        factor: factor.w,
                        cutoff,
                    },
                },
                low: 0.0,
                high: 1.0,
            })))
        }
        mode => {
            let cutoff = (mode == AlphaMode::Mask).then_some(cutoff);
            Some(match &base_ref {
                Some(t) => scalar_texture(
                    images.derived(document, t.image, Channel::Coverage(factor.w.to_bits()))?,
                    t,
                ),
                None => ScalarSource::Constant(match cutoff {
                    Some(c) => f32::from(factor.w >= c),
                    None => factor.w,
                }),
            })
        }
    };
    let transmission = match material.transmission() {
        None => ScalarSource::Constant(0.0),
        Some(t) => match t.transmission_texture() {
            Some(info) => {
                let r = info_ref(&info);
                scalar_texture(
                    images.derived(
                        document,
                        r.image,
                        Channel::Transmission(t.transmission_factor().to_bits()),
                    )?,
                    &r,
                )
            }
            None => ScalarSource::Constant(t.transmission_factor()),
        },
    };
    if material
        .extensions()
        .is_some_and(|e| e.contains_key("KHR_materials_volume"))
    {
        warnings.push(format!(
            "{at}.extensions.KHR_materials_volume: not supported, transmission stays thin-walled"
        ));
    }
    let normal_map = match material.normal_texture() {
        Some(t) => {
            let r = texture_ref(&t.texture(), t.extension_value("KHR_texture_transform"));
            let scale = t.scale();
            if !scale.is_finite() {
                return Err(document.error(&format!("{at}.normalTexture.scale"), "not finite"));
            }
            Some(NormalMap {
                image: images.derived(document, r.image, Channel::Raw)?,
                wrap: r.wrap,
                uv_transform: r.uv_transform,
                scale,
            })
        }
        None => None,
    };
    let strength = material.emissive_strength().unwrap_or(1.0);
    let emissive = Vec3::from(material.emissive_factor()) * strength;
    let emission_texture = match material.emissive_texture() {
        Some(info) if emissive != Vec3::ZERO => {
            let r = info_ref(&info);
            Some(color_texture(
                images.derived(document, r.image, Channel::Emission(bits3(emissive)))?,
                &r,
            ))
        }
        _ => None,
    };
    let model = BsdfModel::MetallicRoughness {
        base_color,
        metallic,
        alpha,
        transmission,
        ior: material.ior().unwrap_or(1.5),
        opacity,
    };
    Ok(build(
        model,
        emissive,
        emission_texture,
        normal_map,
        material.alpha_mode() == AlphaMode::Mask,
        material.double_sided(),
    ))
}

/// The material: the BSDF for the path tracer, its Whitted look for the classic renderer.
/// Textured coverage (MASK or BLEND with a base colour texture) is read per hit in the Whitted
/// look too: the diffuse, ambient, highlight and mirror weights scale with it and the
/// transmission is 1 − coverage (1 − t), so cut-out parts are holes that filtered shadow rays
/// pass (untinted for MASK, whose colour is white in the holes).
fn build(
    model: BsdfModel,
    emission: Vec3,
    emission_texture: Option<ColorSource>,
    normal_map: Option<NormalMap>,
    mask: bool,
    two_sided: bool,
) -> Material {
    let coverage = match &model {
        BsdfModel::MetallicRoughness {
            opacity: Some(ScalarSource::Texture(t)),
            ..
        } => Some(t.pattern.clone()),
        _ => None,
    };
    let look = match (&model, &coverage) {
        (BsdfModel::MetallicRoughness { .. }, Some(_)) => {
            // The look where the surface is fully there; the coverage texture scales it below.
            let mut covered = model.clone();
            if let BsdfModel::MetallicRoughness { opacity, .. } = &mut covered {
                *opacity = None;
            }
            whitted_fallback(&covered)
        }
        _ => whitted_fallback(&model),
    };
    let mut textures = MaterialTextures::default();
    let constant = |source: &ColorSource, slot: &mut Option<ColorSource>| match source {
        ColorSource::Constant(c) => *c,
        texture => {
            *slot = Some(texture.clone());
            Vec3::ONE
        }
    };
    let mut look_color = look.color.clone();
    if let (Some(pattern), true) = (&coverage, mask) {
        look_color = ColorSource::Texture(Box::new(ColorTexture::Pair {
            pattern: pattern.clone(),
            first: ColorSource::Constant(Vec3::ONE),
            second: look_color,
        }));
    }
    let color = constant(&look_color, &mut textures.color);
    let reflection_color = constant(&look.reflection_color, &mut textures.reflection_color);
    if let Some(pattern) = &coverage {
        let ramp = |low: f32, high: f32| {
            Some(ScalarSource::Texture(Box::new(ScalarTexture {
                pattern: pattern.clone(),
                low,
                high,
            })))
        };
        textures.ambient = ramp(0.0, look.diffuse);
        textures.diffuse = ramp(0.0, look.diffuse);
        textures.specular = ramp(0.0, look.specular);
        textures.reflection = ramp(0.0, look.reflection);
        textures.transmission = ramp(1.0, look.transmission);
    }
    textures.emission = emission_texture;
    textures.normal_map = normal_map;
    let textured = textures != MaterialTextures::default();
    Material {
        color,
        ambient: look.diffuse,
        diffuse: look.diffuse,
        specular: look.specular,
        shininess: look.shininess,
        highlight: look.highlight,
        reflection: look.reflection,
        reflection_color,
        transmission: look.transmission,
        ior: look.ior,
        fresnel: look.fresnel,
        emission,
        two_sided,
        bsdf: Some(Arc::new(model)),
        textures: textured.then(|| Arc::new(textures)),
        ..Material::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn transform(json: &str) -> Affine3A {
        let value: gltf::json::Value = gltf::json::deserialize::from_str(json).unwrap();
        uv_transform_of(Some(&value))
    }

    fn at(t: &Affine3A, u: f32, v: f32) -> (f32, f32) {
        let p = t.transform_point3(Vec3::new(u, v, 0.0));
        (p.x, p.y)
    }

    fn close(a: (f32, f32), b: (f32, f32)) -> bool {
        (a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6
    }

    #[test]
    fn texture_transforms_act_in_gltf_uv_and_map_to_lucent_uv() {
        // Offset and scale: glTF u' = 2 u + 0.5, v' = 3 v + 0.25; lucent's v is 1 - glTF's,
        // so v_l' = 1 - (3 (1 - v_l) + 0.25) = 3 v_l - 2.25.
        let t = transform(r#"{"offset": [0.5, 0.25], "scale": [2, 3]}"#);
        assert!(
            close(at(&t, 0.1, 0.9), (0.7, 0.45)),
            "{:?}",
            at(&t, 0.1, 0.9)
        );
        // A quarter turn: glTF u' = v, v' = -u (counter-clockwise in glTF's v-down uv, glTF
        // issue 1563); in lucent's uv, u' = 1 - v, v' = 1 + u.
        let t = transform(&format!(
            r#"{{"rotation": {}}}"#,
            std::f32::consts::FRAC_PI_2
        ));
        assert!(
            close(at(&t, 0.2, 0.7), (0.3, 1.2)),
            "{:?}",
            at(&t, 0.2, 0.7)
        );
        assert_eq!(uv_transform_of(None), Affine3A::IDENTITY);
        assert_eq!(
            tex_coord_of(
                0,
                Some(&gltf::json::deserialize::from_str(r#"{"texCoord": 1}"#).unwrap())
            ),
            1
        );
    }
}
