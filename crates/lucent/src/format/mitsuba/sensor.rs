//! Mitsuba's `<sensor type="perspective">` with its `<film type="hdrfilm">`, `<rfilter>` and
//! `<sampler>` as a lucent camera, resolution, filter and sample count.
//!
//! The camera convention: Mitsuba's camera sits at to_world's origin looking along its +z, with
//! +y up in the image and +x towards the image's LEFT (its `lookat` builds x = up × direction
//! for that reason). lucent's image right is forward × up; for any proper (non-mirroring)
//! to_world that equals −x, so the images agree. A to_world that mirrors keeps Mitsuba's
//! meaning: the image right is set to −x explicitly.

use super::params::Plugin;
use super::xml::Element;
use crate::camera::Camera;
use crate::format::LoadError;
use crate::sampling::{Filter, FilterKind};
use glam::Vec3;

/// What a sensor says.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorSpec {
    pub camera: Camera,
    pub width: u32,
    pub height: u32,
    pub samples_per_pixel: u32,
    pub filter: Filter,
    /// The horizontal fov (between the image edges), degrees.
    pub fov_x: f32,
}

pub fn read(element: &Element, parent: &Plugin) -> Result<SensorSpec, LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    if element.kind() != "perspective" {
        return Err(plugin.error(format!(
            "unknown sensor type '{}': expected perspective",
            element.kind()
        )));
    }
    let (width, height, filter) = match plugin.child("film")? {
        Some(film) => film_settings(film.element, &plugin)?,
        None => (768, 576, gaussian(0.5)),
    };
    let samples_per_pixel = match plugin.child("sampler")? {
        Some(sampler) => sample_count(sampler.element, &plugin)?,
        None => 4,
    };
    let Some(fov) = plugin.float_opt("fov")? else {
        return Err(plugin
            .error("<sensor type=\"perspective\"> needs a fov (focal_length is not supported)"));
    };
    if !(fov > 0.0 && fov < 180.0) {
        return Err(plugin.error(format!("fov must be between 0 and 180 degrees, got {fov}")));
    }
    let axis = plugin
        .string_opt("fov_axis")?
        .map_or("x".to_string(), |s| s.0);
    let fov_x = horizontal_fov(fov, &axis, width as f32, height as f32).ok_or_else(|| {
        plugin.error(format!(
            "fov_axis '{axis}': expected x, y, diagonal, smaller or larger"
        ))
    })?;
    // Clipping planes change nothing lucent draws within them.
    plugin.float_opt("near_clip")?;
    plugin.float_opt("far_clip")?;
    let to_world = plugin.transform("to_world")?;
    plugin.finish()?;
    let position = to_world.transform_point3(Vec3::ZERO);
    let forward = to_world.transform_vector3(Vec3::Z);
    let up = to_world.transform_vector3(Vec3::Y);
    let image_right = -to_world.transform_vector3(Vec3::X);
    let mut camera = Camera::look_at(position, position + forward, up, fov_x)
        .map_err(|e| plugin.error(format!("the sensor's to_world: {e}")))?;
    if image_right.dot(camera.right) < 0.0 {
        camera.right = -camera.right;
    }
    Ok(SensorSpec {
        camera,
        width,
        height,
        samples_per_pixel,
        filter,
        fov_x,
    })
}

/// The fov between the left and right image edges for Mitsuba's `fov_axis`.
pub fn horizontal_fov(fov: f32, axis: &str, width: f32, height: f32) -> Option<f32> {
    let tan = (fov.to_radians() * 0.5).tan();
    let along_x = match axis {
        "x" => tan,
        "y" => tan * width / height,
        "diagonal" => tan * width / width.hypot(height),
        "smaller" if width <= height => tan,
        "smaller" => tan * width / height,
        "larger" if width >= height => tan,
        "larger" => tan * width / height,
        _ => return None,
    };
    Some((along_x.atan() * 2.0).to_degrees())
}

fn film_settings(element: &Element, parent: &Plugin) -> Result<(u32, u32, Filter), LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    if element.kind() != "hdrfilm" {
        return Err(plugin.error(format!(
            "unknown film type '{}': expected hdrfilm",
            element.kind()
        )));
    }
    let size = |name: &str, default: i64| -> Result<u32, LoadError> {
        let v = plugin.integer(name, default)?;
        if (1..=65536).contains(&v) {
            Ok(v as u32)
        } else {
            Err(plugin.error(format!("{name} must be 1 to 65536, got {v}")))
        }
    };
    let (width, height) = (size("width", 768)?, size("height", 576)?);
    // lucent picks the output format from the output file's name.
    for name in ["file_format", "pixel_format", "component_format"] {
        plugin.string_opt(name)?;
    }
    let filter = match plugin.child("rfilter")? {
        Some(rfilter) => filter(rfilter.element, &plugin)?,
        None => gaussian(0.5),
    };
    plugin.finish()?;
    Ok((width, height, filter))
}

/// lucent's Gaussian has σ = radius / 3 (truncated at 3σ; Mitsuba truncates at 4σ).
fn gaussian(stddev: f32) -> Filter {
    Filter {
        kind: FilterKind::Gaussian,
        radius: (3.0 * stddev).clamp(0.5, 16.0),
    }
}

fn filter(element: &Element, parent: &Plugin) -> Result<Filter, LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    let filter = match element.kind() {
        "gaussian" => gaussian(plugin.float("stddev", 0.5)?),
        "box" => Filter {
            kind: FilterKind::Box,
            radius: 0.5,
        },
        "tent" => Filter {
            kind: FilterKind::Tent,
            radius: plugin.float("radius", 1.0)?.clamp(0.5, 16.0),
        },
        "mitchell" => Filter {
            kind: FilterKind::Mitchell,
            radius: 2.0,
        },
        other => {
            return Err(plugin.error(format!(
                "unknown rfilter type '{other}': expected gaussian, box, tent or mitchell"
            )))
        }
    };
    plugin.finish()?;
    Ok(filter)
}

fn sample_count(element: &Element, parent: &Plugin) -> Result<u32, LoadError> {
    let plugin = Plugin::new(element, parent.context)?;
    if ![
        "independent",
        "stratified",
        "multijitter",
        "orthogonal",
        "ldsampler",
    ]
    .contains(&element.kind())
    {
        return Err(plugin.error(format!("unknown sampler type '{}'", element.kind())));
    }
    let count = plugin.integer("sample_count", 4)?;
    // Mitsuba's seed picks its random sequence; lucent's comes from --seed.
    plugin.integer("seed", 0)?;
    plugin.finish()?;
    if !(1..=1 << 20).contains(&count) {
        return Err(plugin.error(format!("sample_count must be 1 to 1048576, got {count}")));
    }
    Ok(count as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fov_axes_convert_to_the_horizontal_fov() {
        let near = |a: Option<f32>, b: f32| a.is_some_and(|a| (a - b).abs() < 1e-4);
        assert!(near(horizontal_fov(40.0, "x", 4.0, 3.0), 40.0));
        // tan(x / 2) = tan(y / 2) · aspect.
        let x = horizontal_fov(30.0, "y", 200.0, 100.0).unwrap();
        assert!(((x.to_radians() / 2.0).tan() - 2.0 * (15f32).to_radians().tan()).abs() < 1e-6);
        let square = horizontal_fov(50.0, "diagonal", 100.0, 100.0).unwrap();
        assert!(
            ((square.to_radians() / 2.0).tan() * 2f32.sqrt() - (25f32).to_radians().tan()).abs()
                < 1e-6
        );
        assert!(near(horizontal_fov(30.0, "smaller", 100.0, 200.0), 30.0));
        assert!(near(horizontal_fov(30.0, "larger", 200.0, 100.0), 30.0));
        assert_eq!(horizontal_fov(30.0, "z", 1.0, 1.0), None);
    }
}
