//! Mitsuba `<emitter>` plugins: `area` (on a shape: its material's emitted radiance), `point`
//! (intensity in W/sr, inverse-square falloff), `directional` (irradiance), `constant` (a uniform
//! environment radiance) and `envmap` (an equirectangular image).
//!
//! Envmap orientation: Mitsuba looks up direction d (in the emitter's frame) at u = atan2(d.x,
//! −d.z) / 2π, v = acos(d.y) / π: the top row is +y, the centre column +z, and u grows towards −x.
//! lucent's environment has its top row along `up`, its centre along `front` and its right half
//! towards front × up; so up = to_world · y, front = to_world · z (front × up = −x, as Mitsuba).

use super::params::Plugin;
use super::xml::Element;
use crate::format::LoadError;
use crate::light::{Light, LightKind, Shadows};
use glam::Vec3;
use std::path::PathBuf;

/// What rays leaving the scene see.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    Constant(Vec3),
    Map {
        path: PathBuf,
        /// The file name as written (for the native writer).
        written: String,
        up: Vec3,
        front: Vec3,
        scale: f32,
    },
}

/// A scene-level emitter.
#[derive(Clone, Debug, PartialEq)]
pub enum Emitter {
    Light(Light),
    Environment(Environment),
}

/// An `<emitter type="area">` inside a shape: its radiance.
pub fn area_radiance(element: &Element, parent: &Plugin) -> Result<Vec3, LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    if element.kind() != "area" {
        return Err(plugin.error(format!(
            "emitter type '{}' inside a shape: expected area",
            element.kind()
        )));
    }
    let radiance = plugin.color_opt("radiance")?.unwrap_or(Vec3::ONE);
    plugin.finish()?;
    Ok(radiance)
}

/// A top-level `<emitter>`.
pub fn read(element: &Element, parent: &Plugin) -> Result<Emitter, LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    let emitter = match element.kind() {
        "point" => {
            let to_world = plugin.transform("to_world")?;
            let position = plugin
                .vector_opt("position")?
                .unwrap_or_else(|| to_world.transform_point3(Vec3::ZERO));
            Emitter::Light(Light {
                kind: LightKind::Point {
                    position,
                    inverse_square: true,
                },
                color: plugin.color_opt("intensity")?.unwrap_or(Vec3::ONE),
                shadows: Shadows::Filtered,
            })
        }
        "directional" => {
            let to_world = plugin.transform("to_world")?;
            let direction = plugin
                .vector_opt("direction")?
                .unwrap_or_else(|| to_world.transform_vector3(Vec3::Z));
            let Some(direction) = direction.try_normalize() else {
                return Err(plugin.error("the direction must not be zero"));
            };
            Emitter::Light(Light {
                kind: LightKind::Directional {
                    to_light: -direction,
                },
                color: plugin.color_opt("irradiance")?.unwrap_or(Vec3::ONE),
                shadows: Shadows::Filtered,
            })
        }
        "constant" => Emitter::Environment(Environment::Constant(
            plugin.color_opt("radiance")?.unwrap_or(Vec3::ONE),
        )),
        "envmap" => {
            let Some((written, _)) = plugin.string_opt("filename")? else {
                return Err(plugin.error("<emitter type=\"envmap\"> needs a filename"));
            };
            let to_world = plugin.transform("to_world")?;
            Emitter::Environment(Environment::Map {
                path: parent.context.source.directory().join(&written),
                written,
                up: to_world.transform_vector3(Vec3::Y),
                front: to_world.transform_vector3(Vec3::Z),
                scale: plugin.float("scale", 1.0)?,
            })
        }
        "area" => {
            return Err(plugin
                .error("an area emitter belongs inside a <shape>, not at the scene's top level"))
        }
        other => {
            return Err(plugin.error(format!(
            "unknown emitter type '{other}': expected area, point, directional, constant or envmap"
        )))
        }
    };
    plugin.finish()?;
    Ok(emitter)
}
