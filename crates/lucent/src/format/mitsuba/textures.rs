//! Mitsuba textures as lucent colour sources: `bitmap` (an image read at the surface's uv) and
//! `checkerboard` (Mitsuba's: color0 where the fractional u and v are both below or both above
//! 1/2, color1 elsewhere: lucent's uv checker at twice the frequency). `to_uv` (translate and scale
//! in x, y) transforms the uv before the lookup, as in Mitsuba.

use super::params::{Bitmap, Plugin, Value};
use super::xml::Element;
use crate::format::LoadError;
use crate::texture::image::{Encoding, TextureImage, Wrap};
use crate::texture::{ColorSource, ColorTexture, Pattern, PlacedPattern, Projection};
use glam::{Affine3A, Vec3};
use std::sync::Arc;

/// A colour parameter: a constant (`<rgb>`, `<spectrum value="x">`, `<float>`), a nested
/// `<texture name=..>` or a `<ref name=.. id=..>` to one; `default` when absent.
pub fn color(plugin: &Plugin, name: &str, default: Vec3) -> Result<ColorSource, LoadError> {
    if let Some((Value::Object(element), _)) = plugin.get(name) {
        let element: &Element = element;
        if element.tag != "texture" {
            return Err(plugin.context.error(
                element,
                format!(
                    "{}: '{name}' must be a colour or a <texture>",
                    plugin.describe()
                ),
            ));
        }
        return texture(element, plugin);
    }
    Ok(ColorSource::Constant(
        plugin.color_opt(name)?.unwrap_or(default),
    ))
}

fn texture(element: &Element, parent: &Plugin) -> Result<ColorSource, LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    let to_uv = plugin.transform("to_uv")?;
    let source = match element.kind() {
        "bitmap" => {
            let Some((file, file_element)) = plugin.string_opt("filename")? else {
                return Err(plugin.error("<texture type=\"bitmap\"> needs a filename"));
            };
            let wrap = match plugin.string_opt("wrap_mode")?.map(|s| s.0).as_deref() {
                None | Some("repeat") => Wrap::Repeat,
                Some("clamp") => Wrap::Clamp,
                Some(other) => return Err(plugin.error(format!("wrap_mode '{other}' is not supported: expected repeat or clamp (mirror is not)"))),
            };
            match plugin.string_opt("filter_type")?.map(|s| s.0).as_deref() {
                None | Some("bilinear") => {}
                Some(other) => {
                    return Err(plugin.error(format!(
                        "filter_type '{other}' is not supported: lucent filters bitmaps bilinearly"
                    )))
                }
            }
            let raw = plugin.boolean("raw", false)?;
            let encoding = if raw {
                Encoding::Linear
            } else {
                Encoding::Srgb
            };
            let path = parent.context.source.directory().join(&file);
            let image = Arc::new(
                TextureImage::load(&path, encoding)
                    .map_err(|e| parent.context.error(file_element, e.to_string()))?,
            );
            parent.context.bitmaps.borrow_mut().push(Bitmap {
                image: image.clone(),
                written: file,
                raw,
            });
            ColorSource::Texture(Box::new(ColorTexture::Image {
                image,
                projection: Projection::Uv,
                wrap,
                pattern_from_object: to_uv,
            }))
        }
        "checkerboard" => {
            let color0 = plugin.color_opt("color0")?.unwrap_or(Vec3::splat(0.4));
            let color1 = plugin.color_opt("color1")?.unwrap_or(Vec3::splat(0.2));
            // Mitsuba's checker has 2 x 2 squares per unit of uv.
            let doubled = Affine3A::from_scale(Vec3::new(2.0, 2.0, 1.0)) * to_uv;
            ColorSource::Texture(Box::new(ColorTexture::Pair {
                pattern: PlacedPattern {
                    pattern: Pattern::UvChecker(Projection::Uv),
                    pattern_from_object: doubled,
                },
                first: ColorSource::Constant(color0),
                second: ColorSource::Constant(color1),
            }))
        }
        other => {
            return Err(plugin.error(format!(
                "unknown texture type '{other}': expected bitmap or checkerboard"
            )))
        }
    };
    plugin.finish()?;
    Ok(source)
}
