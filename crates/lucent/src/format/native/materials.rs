//! The loader's material part: a material reference (a name from `materials` or written in
//! place), a [`MaterialSpec`] with its textures, bump map and BSDF (whose Whitted look fills the
//! Whitted keys not written) into a [`Material`], image files
//! read once each, and per-object copies of textured materials that
//! carry the object's object_from_world (shapes are baked into world space, so the material is
//! where solid textures learn the object's own frame).

use super::loader::Loader;
use super::spec::textures::{
    AxisWrapSpec, BumpPatternSpec, BumpSpec, ColorValue, EncodingSpec, ImageSpec, NormalMapSpec,
    PatternSpec, ProjectionSpec, ScalarValue, TextureSpec, WrapSpec,
};
use super::spec::{FresnelSpec, HighlightSpec, MaterialRef, MaterialSpec, TransformStep};
use super::transforms::compose;
use super::values::Located;
use super::whitted_fallback::whitted_fallback;
use crate::format::LoadError;
use crate::material::{Fresnel, Highlight, Material};
use crate::suggest::did_you_mean;
use crate::texture::image::{AxisWrap, Encoding, TextureImage, Wrap};
use crate::texture::pattern::{seed_offset, Fractal};
use crate::texture::{
    Bump, BumpKind, ColorMap, ColorSource, ColorTexture, MaterialTextures, NormalMap, Pattern,
    PlacedPattern, Projection, ScalarSource, ScalarTexture,
};
use glam::{Affine3A, Vec3};
use std::sync::Arc;

/// A resolved colour as the material's constant (black when textured) and texture.
fn split_color(source: &ColorSource, texture: &mut Option<ColorSource>) -> Vec3 {
    match source {
        ColorSource::Constant(c) => *c,
        source => {
            *texture = Some(source.clone());
            Vec3::ZERO
        }
    }
}

fn projection(p: ProjectionSpec) -> Projection {
    match p {
        ProjectionSpec::Uv => Projection::Uv,
        ProjectionSpec::Planar => Projection::Planar,
        ProjectionSpec::Spherical => Projection::Spherical,
        ProjectionSpec::Cylindrical => Projection::Cylindrical,
    }
}

fn wrap(w: WrapSpec) -> Wrap {
    let axis = |a: AxisWrapSpec| match a {
        AxisWrapSpec::Repeat => AxisWrap::Repeat,
        AxisWrapSpec::Clamp => AxisWrap::Clamp,
        AxisWrapSpec::Mirror => AxisWrap::Mirror,
    };
    Wrap::per_axis(axis(w.u), axis(w.v))
}

impl Loader {
    /// The index of the material `reference` names or writes in place (added to the scene's).
    pub(super) fn material(
        &mut self,
        reference: &Located<MaterialRef>,
        file: usize,
    ) -> Result<u32, LoadError> {
        match &reference.value {
            MaterialRef::Inline(spec) => {
                let material = self.material_from(spec, file)?;
                self.materials.push(material);
                Ok(self.materials.len() as u32 - 1)
            }
            MaterialRef::Name(name) => match self.material_names.get(name) {
                Some((index, ..)) => Ok(*index),
                None => {
                    let names: Vec<&str> = self.material_names.keys().map(|s| s.as_str()).collect();
                    Err(self.sources[file].error_at(
                        reference,
                        format!(
                            "unknown material `{name}`{}",
                            if names.is_empty() {
                                " (the scene defines no materials)".to_string()
                            } else {
                                did_you_mean(name, &names)
                            }
                        ),
                    ))
                }
            },
        }
    }

    /// The material a spec describes. Constant reflection and transmission summing above 1 are
    /// scaled to 1, as for NFF (a little slack keeps already-normalised values, e.g. from
    /// `lucent convert`, exactly as written); textured ones are scaled where evaluated. With
    /// `bsdf`, the Whitted keys not written take the BSDF's Whitted look.
    pub(super) fn material_from(
        &mut self,
        spec: &MaterialSpec,
        file: usize,
    ) -> Result<Material, LoadError> {
        let bsdf = match &spec.bsdf {
            Some(b) => Some(self.bsdf_model(b, file)?),
            None => None,
        };
        let look = bsdf.as_ref().map(whitted_fallback).unwrap_or_default();
        let mut textures = MaterialTextures::default();
        let color = match &spec.color {
            Some(c) => self.color_value(c, file, &mut textures.color)?,
            None => split_color(&look.color, &mut textures.color),
        };
        let diffuse = match &spec.diffuse {
            Some(d) => self.scalar_value(d, file, &mut textures.diffuse)?,
            None => look.diffuse,
        };
        let ambient = match &spec.ambient {
            Some(a) => self.scalar_value(a, file, &mut textures.ambient)?,
            None => {
                textures.ambient = textures.diffuse.clone();
                diffuse
            }
        };
        let specular = match &spec.specular {
            Some(s) => self.scalar_value(s, file, &mut textures.specular)?,
            None => look.specular,
        };
        let shininess = match &spec.shininess {
            Some(s) => {
                let shininess = self.scalar_value(s, file, &mut textures.shininess)?;
                if textures.shininess.is_none() && !(shininess > 0.0) {
                    return Err(self.sources[file].error_at(
                        s,
                        "the shininess (highlight exponent) must be above 0".into(),
                    ));
                }
                shininess
            }
            None => look.shininess,
        };
        let mut reflection = match &spec.reflection {
            Some(r) => self.scalar_value(r, file, &mut textures.reflection)?,
            None => look.reflection,
        };
        let reflection_color = match &spec.reflection_color {
            Some(c) => self.color_value(c, file, &mut textures.reflection_color)?,
            None => split_color(&look.reflection_color, &mut textures.reflection_color),
        };
        let mut transmission = match &spec.transmission {
            Some(t) => self.scalar_value(t, file, &mut textures.transmission)?,
            None => look.transmission,
        };
        let emission = self.color_value(&spec.emission, file, &mut textures.emission)?;
        if let Some(bump) = &spec.bump {
            textures.bump = Some(self.bump(bump, file)?);
        }
        if let Some(map) = &spec.normal_map {
            textures.normal_map = Some(self.normal_map(map, file)?);
        }
        if textures.reflection.is_none() && textures.transmission.is_none() {
            let total = reflection + transmission;
            let scale = if total > 1.0 + 1e-6 { 1.0 / total } else { 1.0 };
            reflection *= scale;
            transmission *= scale;
        }
        let textured = textures != MaterialTextures::default();
        Ok(Material {
            color,
            ambient,
            diffuse,
            specular,
            shininess,
            highlight: match spec.highlight {
                None => look.highlight,
                Some(HighlightSpec::Phong) => Highlight::Phong,
                Some(HighlightSpec::Blinn) => Highlight::Blinn,
            },
            reflection,
            reflection_color,
            transmission,
            ior: spec.ior.map_or(look.ior, |ior| ior.0),
            fresnel: match spec.fresnel {
                None => look.fresnel,
                Some(FresnelSpec::None) => Fresnel::None,
                Some(FresnelSpec::Exact) => Fresnel::Exact,
                Some(FresnelSpec::Schlick) => Fresnel::Schlick,
            },
            absorption: spec.absorption.map_or(Vec3::ZERO, |c| c.vec3()),
            emission,
            one_sided_emission: spec.one_sided_emission,
            two_sided: spec.two_sided,
            bsdf: bsdf.map(Arc::new),
            textures: textured.then(|| Arc::new(textures)),
            object_from_world: Affine3A::IDENTITY,
        })
    }

    /// The material to use for an object placed by `world_from_object`: the material itself
    /// when it has no textures, in its Whitted keys or its BSDF (or the object is not moved), else a copy that knows the
    /// object's frame (one per material and placement).
    pub(super) fn placed_material(&mut self, index: u32, world_from_object: Affine3A) -> u32 {
        let Some(material) = self.materials.get(index as usize) else {
            return index;
        };
        // A model reading a texture needs a copy per placed object (solid textures are read in
        // object space).
        let bsdf_textured = material.bsdf.as_deref().is_some_and(|m| !m.is_constant());
        if (material.textures.is_none() && !bsdf_textured)
            || world_from_object == Affine3A::IDENTITY
        {
            return index;
        }
        let key = (
            index,
            world_from_object.to_cols_array().map(|v| v.to_bits()),
        );
        if let Some(&copy) = self.placed_materials.get(&key) {
            return copy;
        }
        let copy = Material {
            object_from_world: world_from_object.inverse(),
            ..material.clone()
        };
        self.materials.push(copy);
        let copy = self.materials.len() as u32 - 1;
        self.placed_materials.insert(key, copy);
        copy
    }

    /// A colour: the constant (for the material's constant field, black when textured) and, for
    /// a texture, its tree in `texture`.
    fn color_value(
        &mut self,
        value: &Located<ColorValue>,
        file: usize,
        texture: &mut Option<ColorSource>,
    ) -> Result<Vec3, LoadError> {
        match self.color_source(value, file, false)? {
            ColorSource::Constant(c) => Ok(c),
            source => {
                *texture = Some(source);
                Ok(Vec3::ZERO)
            }
        }
    }

    fn scalar_value(
        &mut self,
        value: &Located<ScalarValue>,
        file: usize,
        texture: &mut Option<ScalarSource>,
    ) -> Result<f32, LoadError> {
        match self.scalar_source(value, file)? {
            ScalarSource::Constant(v) => Ok(v),
            source => {
                *texture = Some(source);
                Ok(0.0)
            }
        }
    }

    fn texture_error<T>(&self, file: usize, at: &Located<T>, message: &str) -> LoadError {
        self.sources[file].error_at(at, message.to_string())
    }

    /// pattern_from_object of a texture's `transform`.
    fn pattern_transform<T>(
        &self,
        spec: &TextureSpec,
        file: usize,
        at: &Located<T>,
    ) -> Result<Affine3A, LoadError> {
        inverse_transform(&spec.transform, self.time)
            .ok_or_else(|| self.texture_error(file, at, "the texture's transform is degenerate"))
    }

    pub(super) fn color_source(
        &mut self,
        value: &Located<ColorValue>,
        file: usize,
        in_layers: bool,
    ) -> Result<ColorSource, LoadError> {
        let spec = match &value.value {
            ColorValue::Constant(c) => return Ok(ColorSource::Constant(c.vec3())),
            ColorValue::Texture(spec) => spec,
        };
        if spec.range.is_some() {
            return Err(self.texture_error(
                file,
                value,
                "`range` is for number textures; a colour texture takes `color_map` or `colors`",
            ));
        }
        if spec.opacity.is_some() && !in_layers {
            return Err(self.texture_error(
                file,
                value,
                "`opacity` is for textures inside `layers`",
            ));
        }
        if let PatternSpec::Layers(layers) = &spec.pattern {
            if spec.color_map.is_some() || spec.colors.is_some() || !spec.transform.is_empty() {
                return Err(self.texture_error(
                    file,
                    value,
                    "`layers` takes no color_map, colors or transform (give them to each layer)",
                ));
            }
            if layers.is_empty() {
                return Err(self.texture_error(file, value, "`layers` needs at least one layer"));
            }
            let mut built = Vec::with_capacity(layers.len());
            for layer in layers {
                let color = self.color_source(layer, file, true)?;
                let opacity = match &layer.value {
                    ColorValue::Texture(t) => match &t.opacity {
                        Some(o) => self.scalar_source(o, file)?,
                        None => ScalarSource::Constant(1.0),
                    },
                    ColorValue::Constant(_) => ScalarSource::Constant(1.0),
                };
                built.push((color, opacity));
            }
            return Ok(ColorSource::Texture(Box::new(ColorTexture::Layers(built))));
        }
        if let PatternSpec::Product(factors) = &spec.pattern {
            if spec.color_map.is_some() || spec.colors.is_some() || !spec.transform.is_empty() {
                return Err(self.texture_error(
                    file,
                    value,
                    "`product` takes no color_map, colors or transform (give them to its factors)",
                ));
            }
            let [a, b] = factors.as_slice() else {
                return Err(self.texture_error(
                    file,
                    value,
                    &format!(
                        "`product` takes two colours or textures, got {}",
                        factors.len()
                    ),
                ));
            };
            let (a, b) = (
                self.color_source(a, file, false)?,
                self.color_source(b, file, false)?,
            );
            return Ok(ColorSource::Texture(Box::new(ColorTexture::Product(a, b))));
        }
        if let PatternSpec::VertexColors = &spec.pattern {
            if spec.color_map.is_some() || spec.colors.is_some() || !spec.transform.is_empty() {
                return Err(self.texture_error(
                    file,
                    value,
                    "`vertex_colors` takes no color_map, colors or transform",
                ));
            }
            return Ok(ColorSource::Texture(Box::new(ColorTexture::VertexColors)));
        }
        let pattern_from_object = self.pattern_transform(spec, file, value)?;
        let texture = match (&spec.pattern, &spec.color_map, &spec.colors) {
            (_, Some(_), Some(_)) => {
                return Err(self.texture_error(
                    file,
                    value,
                    "a texture takes `color_map` or `colors`, not both",
                ))
            }
            (PatternSpec::Image(image), None, None) => ColorTexture::Image {
                image: self.image(image, file)?,
                projection: projection(image.projection),
                wrap: wrap(image.wrap),
                pattern_from_object,
            },
            (_, None, None) => {
                return Err(self.texture_error(
                    file,
                    value,
                    "a colour texture needs `color_map: [[position, [r, g, b]], ...]` or `colors: [first, second]`",
                ))
            }
            (pattern, Some(stops), None) => {
                let map = ColorMap::new(stops.iter().map(|(at, c)| (at.0, c.vec3())).collect())
                    .ok_or_else(|| {
                        self.texture_error(file, value, "a colour map needs at least one stop")
                    })?;
                ColorTexture::Mapped {
                    pattern: PlacedPattern {
                        pattern: self.pattern(pattern, file)?,
                        pattern_from_object,
                    },
                    map,
                }
            }
            (pattern, None, Some(colors)) => {
                let [first, second] = colors.as_slice() else {
                    return Err(self.texture_error(
                        file,
                        value,
                        &format!("`colors` takes two colours or textures, got {}", colors.len()),
                    ));
                };
                ColorTexture::Pair {
                    pattern: PlacedPattern {
                        pattern: self.pattern(pattern, file)?,
                        pattern_from_object,
                    },
                    first: self.color_source(first, file, false)?,
                    second: self.color_source(second, file, false)?,
                }
            }
        };
        Ok(ColorSource::Texture(Box::new(texture)))
    }

    pub(super) fn scalar_source(
        &mut self,
        value: &Located<ScalarValue>,
        file: usize,
    ) -> Result<ScalarSource, LoadError> {
        let spec = match &value.value {
            ScalarValue::Constant(v) => return Ok(ScalarSource::Constant(*v)),
            ScalarValue::Texture(spec) => spec,
        };
        if spec.color_map.is_some() || spec.colors.is_some() || spec.opacity.is_some() {
            return Err(self.texture_error(
                file,
                value,
                "a number texture takes `range: [low, high]`, not color_map, colors or opacity",
            ));
        }
        if matches!(spec.pattern, PatternSpec::Layers(_)) {
            return Err(self.texture_error(file, value, "`layers` makes colours, not numbers"));
        }
        if matches!(spec.pattern, PatternSpec::VertexColors) {
            return Err(self.texture_error(
                file,
                value,
                "`vertex_colors` makes colours, not numbers",
            ));
        }
        if matches!(spec.pattern, PatternSpec::Product(_)) {
            return Err(self.texture_error(file, value, "`product` makes colours, not numbers"));
        }
        let pattern_from_object = self.pattern_transform(spec, file, value)?;
        let [low, high] = spec.range.map_or([0.0, 1.0], |[a, b]| [a.0, b.0]);
        Ok(ScalarSource::Texture(Box::new(ScalarTexture {
            pattern: PlacedPattern {
                pattern: self.pattern(&spec.pattern, file)?,
                pattern_from_object,
            },
            low,
            high,
        })))
    }

    fn pattern(&mut self, spec: &PatternSpec, file: usize) -> Result<Pattern, LoadError> {
        let fractal = |octaves: u32, lacunarity: f32, gain: f32| Fractal {
            octaves,
            lacunarity,
            gain,
        };
        Ok(match spec {
            PatternSpec::Checker => Pattern::Checker,
            PatternSpec::UvChecker(s) => Pattern::UvChecker(projection(s.projection)),
            PatternSpec::Stripes => Pattern::Stripes,
            PatternSpec::Rings => Pattern::Rings,
            PatternSpec::Gradient(g) => Pattern::Gradient(g.direction.vec3().normalize()),
            PatternSpec::Noise(s) => Pattern::Noise {
                offset: seed_offset(s.seed),
            },
            PatternSpec::Fbm(f) => Pattern::Fbm {
                offset: seed_offset(f.seed),
                fractal: fractal(f.octaves.0, f.lacunarity.0, f.gain.0),
            },
            PatternSpec::Turbulence(f) => Pattern::Turbulence {
                offset: seed_offset(f.seed),
                fractal: fractal(f.octaves.0, f.lacunarity.0, f.gain.0),
            },
            PatternSpec::Marble(m) => Pattern::Marble {
                offset: seed_offset(m.seed),
                strength: m.turbulence.0,
                fractal: fractal(m.octaves.0, m.lacunarity.0, m.gain.0),
            },
            PatternSpec::Wood(w) => Pattern::Wood {
                offset: seed_offset(w.seed),
                strength: w.turbulence.0,
            },
            PatternSpec::Granite(s) => Pattern::Granite {
                offset: seed_offset(s.seed),
            },
            PatternSpec::Cells(s) => Pattern::Cells { seed: s.seed },
            PatternSpec::Image(image) => Pattern::Image {
                image: self.image(image, file)?,
                projection: projection(image.projection),
                wrap: wrap(image.wrap),
            },
            PatternSpec::Coverage(c) => {
                let image = match &c.image {
                    Some(image) if image.projection != ProjectionSpec::Uv => {
                        return Err(self.sources[file].error_at(
                            &image.file,
                            "a coverage image is read at the surface's uv: `projection: uv`".into(),
                        ));
                    }
                    Some(image) => Some((self.image(image, file)?, wrap(image.wrap))),
                    None => None,
                };
                Pattern::Coverage {
                    image,
                    factor: c.factor.0,
                    cutoff: c.cutoff.map(|c| c.0),
                }
            }
            // Rejected by the callers before they get here.
            PatternSpec::Layers(_) | PatternSpec::VertexColors | PatternSpec::Product(_) => {
                Pattern::Checker
            }
        })
    }

    /// An image file, read once per file and encoding.
    fn image(&mut self, spec: &ImageSpec, file: usize) -> Result<Arc<TextureImage>, LoadError> {
        let source = &self.sources[file];
        let path = source.directory().join(&spec.file.value);
        let encoding = match spec.encoding {
            EncodingSpec::Srgb => Encoding::Srgb,
            EncodingSpec::Linear => Encoding::Linear,
        };
        let key = (
            path.canonicalize().unwrap_or_else(|_| path.clone()),
            encoding,
        );
        // A poisoned lock only means another frame's load panicked; the map is still whole.
        let mut images = self.images.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(image) = images.get(&key) {
            return Ok(image.clone());
        }
        let image = TextureImage::load(&path, encoding)
            .map_err(|e| source.error_at(&spec.file, e.to_string()))?;
        let image = Arc::new(image);
        images.insert(key, image.clone());
        Ok(image)
    }

    fn normal_map(
        &mut self,
        spec: &Located<NormalMapSpec>,
        file: usize,
    ) -> Result<NormalMap, LoadError> {
        let image = &spec.value.image;
        if image.value.projection != ProjectionSpec::Uv {
            return Err(self.texture_error(
                file,
                image,
                "a normal map is read at the surface's uv: `projection: uv`",
            ));
        }
        let uv_transform =
            inverse_transform(&spec.value.transform, self.time).ok_or_else(|| {
                self.texture_error(file, spec, "the normal map's transform is degenerate")
            })?;
        Ok(NormalMap {
            image: self.image(&image.value, file)?,
            wrap: wrap(image.value.wrap),
            uv_transform,
            scale: spec.value.scale.0,
        })
    }

    fn bump(&mut self, spec: &Located<BumpSpec>, file: usize) -> Result<Bump, LoadError> {
        let pattern_from_object =
            inverse_transform(&spec.value.transform, self.time).ok_or_else(|| {
                self.texture_error(file, spec, "the bump map's transform is degenerate")
            })?;
        let kind = match &spec.value.pattern {
            BumpPatternSpec::Bumps(s) => BumpKind::Bumps {
                offset: seed_offset(s.seed),
            },
            BumpPatternSpec::Dents(s) => BumpKind::Dents {
                offset: seed_offset(s.seed),
            },
            BumpPatternSpec::Wrinkles(s) => BumpKind::Wrinkles {
                offset: seed_offset(s.seed),
            },
            BumpPatternSpec::Waves => BumpKind::Waves,
            BumpPatternSpec::Ripples(s) => BumpKind::Ripples { seed: s.seed },
            BumpPatternSpec::Image(image) => BumpKind::Image(Pattern::Image {
                image: self.image(image, file)?,
                projection: projection(image.projection),
                wrap: wrap(image.wrap),
            }),
        };
        Ok(Bump {
            kind,
            pattern_from_object,
            amount: spec.value.amount,
        })
    }
}

/// The inverse of a texture's transform (pattern_from_object), None when degenerate.
/// An interpolated degenerate step counts as degenerate too.
fn inverse_transform(steps: &[TransformStep], time: f32) -> Option<Affine3A> {
    let object_from_pattern = compose(steps, time).ok()?;
    if !(object_from_pattern.matrix3.determinant().abs() > 1e-30)
        || !object_from_pattern.is_finite()
    {
        return None;
    }
    let inverse = object_from_pattern.inverse();
    inverse.is_finite().then_some(inverse)
}
