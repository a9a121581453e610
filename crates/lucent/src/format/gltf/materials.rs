//! glTF materials as lucent materials: pbrMetallicRoughness, emission, alpha modes,
//! double-sidedness and the KHR_materials_transmission, _ior and _emissive_strength extensions
//! become a [`BsdfModel::MetallicRoughness`] for the path tracer plus the Whitted keys of its
//! fallback look (docs/formats.md, "glTF 2.0"). Textures are decoded once per image and baked
//! with their factors into the channel each parameter reads: base colour and emission are sRGB
//! (decoded to linear), metallic is the blue channel and roughness the green one (stored as
//! α = roughness²), alpha coverage the base colour's alpha, transmission the red channel.

use super::document::Document;
use crate::bsdf::BsdfModel;
use crate::format::native::whitted_fallback::whitted_fallback;
use crate::format::LoadError;
use crate::material::Material;
use crate::texture::image::{srgb_to_linear, TextureImage, Wrap};
use crate::texture::{
    ColorSource, ColorTexture, MaterialTextures, Pattern, PlacedPattern, Projection, ScalarSource,
    ScalarTexture,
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
    Coverage { factor: u32, cutoff: Option<u32> },
    Transmission(u32),
}

/// Decoded images and the textures derived from them, each built once.
#[derive(Default)]
pub struct Images {
    decoded: HashMap<usize, Arc<Rgba>>,
    derived: HashMap<(usize, Channel), Arc<TextureImage>>,
}

/// A texture reference as lucent needs it: the image, its wrap mode.
struct TextureRef {
    image: usize,
    wrap: Wrap,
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
        let bytes = match image.source() {
            gltf::image::Source::View { view, .. } => document.view_bytes(&view)?.to_vec(),
            gltf::image::Source::Uri { uri, .. } => {
                document.uri_bytes(uri, &format!("{at}.uri"))?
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
                Channel::Coverage { factor, cutoff } => {
                    let a = p.w * f32::from_bits(factor);
                    Vec3::splat(match cutoff {
                        Some(c) => f32::from(a >= f32::from_bits(c)),
                        None => a,
                    })
                }
                Channel::Transmission(f) => Vec3::splat(p.x * f32::from_bits(f)),
            })
            .collect();
        let image = TextureImage::from_pixels(rgba.width, rgba.height, pixels)
            .ok_or_else(|| document.error(&format!("images[{index}]"), "the image is empty"))?;
        let image = Arc::new(image);
        self.derived.insert((index, channel), image.clone());
        Ok(image)
    }
}

/// What a material needs of a texture slot; warnings for what is not supported.
fn texture_ref(info: &gltf::texture::Info, at: &str, warnings: &mut Vec<String>) -> TextureRef {
    if info.tex_coord() != 0 {
        warnings.push(format!(
            "{at}.texCoord: {} not supported, TEXCOORD_0 used",
            info.tex_coord()
        ));
    }
    let sampler = info.texture().sampler();
    let wrap = match sampler.wrap_s() {
        gltf::texture::WrappingMode::ClampToEdge => Wrap::Clamp,
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::MirroredRepeat => {
            warnings.push(format!("{at}: MIRRORED_REPEAT wraps as REPEAT"));
            Wrap::Repeat
        }
    };
    TextureRef {
        image: info.texture().source().index(),
        wrap,
    }
}

fn color_texture(image: Arc<TextureImage>, wrap: Wrap) -> ColorSource {
    ColorSource::Texture(Box::new(ColorTexture::Image {
        image,
        projection: Projection::Uv,
        wrap,
        pattern_from_object: Affine3A::IDENTITY,
    }))
}

fn scalar_texture(image: Arc<TextureImage>, wrap: Wrap) -> ScalarSource {
    // The derived image is grey: its luminance is the value.
    ScalarSource::Texture(Box::new(ScalarTexture {
        pattern: PlacedPattern {
            pattern: Pattern::Image {
                image,
                projection: Projection::Uv,
                wrap,
            },
            pattern_from_object: Affine3A::IDENTITY,
        },
        low: 0.0,
        high: 1.0,
    }))
}

fn bits3(v: Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}

/// The lucent material of `materials[index]`, or of glTF's default material (white, metallic
/// 1, roughness 1, as the specification defines it) for None.
pub fn read(
    document: &Document,
    material: Option<gltf::Material>,
    images: &mut Images,
    warnings: &mut Vec<String>,
) -> Result<Material, LoadError> {
    let Some(material) = material else {
        return Ok(build(
            BsdfModel::MetallicRoughness {
                base_color: ColorSource::Constant(Vec3::ONE),
                metallic: ScalarSource::Constant(1.0),
                alpha: ScalarSource::Constant(1.0),
                transmission: ScalarSource::Constant(0.0),
                ior: 1.5,
                opacity: None,
            },
            Vec3::ZERO,
            None,
            false,
        ));
    };
    let at = format!("materials[{}]", material.index().unwrap_or(0));
    let pbr = material.pbr_metallic_roughness();
    let factor = Vec4::from(pbr.base_color_factor());
    let base_ref = pbr.base_color_texture().map(|t| {
        texture_ref(
            &t,
            &format!("{at}.pbrMetallicRoughness.baseColorTexture"),
            warnings,
        )
    });
    let base_color = match &base_ref {
        Some(t) => {
            let image = images.derived(
                document,
                t.image,
                Channel::BaseColor(bits3(factor.truncate())),
            )?;
            color_texture(image, t.wrap)
        }
        None => ColorSource::Constant(factor.truncate()),
    };
    let mr_ref = pbr.metallic_roughness_texture().map(|t| {
        texture_ref(
            &t,
            &format!("{at}.pbrMetallicRoughness.metallicRoughnessTexture"),
            warnings,
        )
    });
    let (metallic, alpha) = match &mr_ref {
        Some(t) => (
            scalar_texture(
                images.derived(
                    document,
                    t.image,
                    Channel::Metallic(pbr.metallic_factor().to_bits()),
                )?,
                t.wrap,
            ),
            scalar_texture(
                images.derived(
                    document,
                    t.image,
                    Channel::Alpha(pbr.roughness_factor().to_bits()),
                )?,
                t.wrap,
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
        mode => {
            let cutoff = (mode == AlphaMode::Mask).then_some(cutoff);
            Some(match &base_ref {
                Some(t) => scalar_texture(
                    images.derived(
                        document,
                        t.image,
                        Channel::Coverage {
                            factor: factor.w.to_bits(),
                            cutoff: cutoff.map(f32::to_bits),
                        },
                    )?,
                    t.wrap,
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
                let r = texture_ref(
                    &info,
                    &format!("{at}.extensions.KHR_materials_transmission.transmissionTexture"),
                    warnings,
                );
                scalar_texture(
                    images.derived(
                        document,
                        r.image,
                        Channel::Transmission(t.transmission_factor().to_bits()),
                    )?,
                    r.wrap,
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
    if material.normal_texture().is_some() {
        warnings.push(format!(
            "{at}.normalTexture: normal maps are not supported, ignored"
        ));
    }
    let strength = material.emissive_strength().unwrap_or(1.0);
    let emissive = Vec3::from(material.emissive_factor()) * strength;
    let emission_texture = match material.emissive_texture() {
        Some(info) if emissive != Vec3::ZERO => {
            let r = texture_ref(&info, &format!("{at}.emissiveTexture"), warnings);
            Some(color_texture(
                images.derived(document, r.image, Channel::Emission(bits3(emissive)))?,
                r.wrap,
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
        material.double_sided(),
    ))
}

/// The material: the BSDF for the path tracer, its Whitted look for the classic renderer.
fn build(
    model: BsdfModel,
    emission: Vec3,
    emission_texture: Option<ColorSource>,
    two_sided: bool,
) -> Material {
    let look = whitted_fallback(&model);
    let mut textures = MaterialTextures::default();
    let constant = |source: &ColorSource, slot: &mut Option<ColorSource>| match source {
        ColorSource::Constant(c) => *c,
        texture => {
            *slot = Some(texture.clone());
            Vec3::ONE
        }
    };
    let color = constant(&look.color, &mut textures.color);
    let reflection_color = constant(&look.reflection_color, &mut textures.reflection_color);
    textures.emission = emission_texture;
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
