//! KHR_lights_punctual lights as lucent lights. A light shines down its node's -z (spot and
//! directional). Units map one to one: a point or spot light's intensity in candela (lm/sr)
//! becomes lucent's radiant intensity with inverse-square fall-off, a directional light's
//! illuminance in lux its irradiance; colour times intensity is the light's colour. `range` is
//! ignored (lucent's lights fall off physically, without a cut-off). A spot's smooth cone runs
//! from the inner to the outer cone angle.

use super::document::Document;
use super::nodes::Placed;
use crate::format::LoadError;
use crate::light::{Light, LightKind, Shadows, Spot};
use glam::Vec3;
use gltf::khr_lights_punctual::Kind;

/// The light placed at `placed`, with a warning where `range` was set.
pub fn read(document: &Document, placed: &Placed) -> Result<(Light, Option<String>), LoadError> {
    let at = format!("extensions.KHR_lights_punctual.lights[{}]", placed.index);
    let Some(light) = document
        .gltf
        .lights()
        .and_then(|mut lights| lights.nth(placed.index))
    else {
        return Err(document.error(&at, "no such light"));
    };
    let m = placed.world_from_local;
    let position = Vec3::from(m.translation);
    let axis = m.transform_vector3(-Vec3::Z).normalize_or_zero();
    let color = Vec3::from(light.color()) * light.intensity();
    if !color.is_finite() || color.min_element() < 0.0 {
        return Err(document.error(&at, "color times intensity must be finite and not negative"));
    }
    let needs_axis = !matches!(light.kind(), Kind::Point);
    if needs_axis && axis == Vec3::ZERO {
        return Err(document.error(
            &format!("nodes[{}]", placed.node),
            format!("{at} is placed by a degenerate transform"),
        ));
    }
    let kind = match light.kind() {
        Kind::Point => LightKind::Point {
            position,
            inverse_square: true,
        },
        Kind::Directional => LightKind::Directional { to_light: -axis },
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            if !(0.0 <= inner_cone_angle
                && inner_cone_angle < outer_cone_angle
                && outer_cone_angle <= std::f32::consts::FRAC_PI_2)
            {
                return Err(document.error(
                    &format!("{at}.spot"),
                    format!("cone angles {inner_cone_angle} and {outer_cone_angle}: expected 0 <= inner < outer <= π/2"),
                ));
            }
            LightKind::Spot(Spot {
                position,
                axis,
                cos_inner: inner_cone_angle.cos(),
                cos_outer: outer_cone_angle.cos(),
                inverse_square: true,
            })
        }
    };
    let warning = light
        .range()
        .map(|r| format!("{at}.range: {r} ignored (lights fall off without a cut-off)"));
    Ok((
        Light {
            kind,
            color,
            shadows: Shadows::Filtered,
        },
        warning,
    ))
}
