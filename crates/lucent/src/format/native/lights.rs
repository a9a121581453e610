//! The `lights` list of the native format, turned into [`Light`]s: point, directional, spot,
//! rectangle, disc and sphere lights and ambient occlusion (see [`crate::light`] for their
//! meaning and docs/scene-format.md for the keys). Checks that serde cannot make alone (one of
//! `direction` / `point_at`, a rectangle's two forms, angle ranges) are reported at the light.
//! Keyframed keys (see [`super::animation`]) are read at the loader's time.

use super::animation::{Animated, AnimationError, Keyable};
use super::spec::lights::{
    Emission, Emits, LightSpec, RectangleLightSpec, ShadowsSpec, SpotLightSpec,
};
use super::values::{Direction, Located, Vector};
use crate::geometry::orthonormal_basis;
use crate::light::{Light, LightKind, Shadows, Spot};
use glam::Vec3;

/// What a light entry adds to the scene.
pub enum Lighting {
    Light(Light),
    /// Ambient light, added to the scene's.
    Ambient(Vec3),
}

fn shadows(spec: ShadowsSpec) -> Shadows {
    match spec {
        ShadowsSpec::Filtered => Shadows::Filtered,
        ShadowsSpec::Opaque => Shadows::Opaque,
        ShadowsSpec::None => Shadows::None,
    }
}

/// Why a light entry is invalid.
pub enum LightError {
    /// A message to report at the entry.
    At(String),
    /// An interpolated value failed its checks, reported at its track.
    Animation(AnimationError),
}

impl From<String> for LightError {
    fn from(message: String) -> Self {
        LightError::At(message)
    }
}

impl From<&str> for LightError {
    fn from(message: &str) -> Self {
        LightError::At(message.into())
    }
}

impl From<AnimationError> for LightError {
    fn from(e: AnimationError) -> Self {
        LightError::Animation(e)
    }
}

fn at<T: Keyable>(value: &Animated<T>, time: f32) -> Result<T, LightError> {
    Ok(value.at(time)?)
}

/// The light an entry describes at `time`.
pub fn lighting(entry: &Located<LightSpec>, time: f32) -> Result<Lighting, LightError> {
    let light = |kind, emission: Emission| -> Result<Lighting, LightError> {
        Ok(Lighting::Light(Light {
            kind,
            color: at(emission.color, time)?.vec3() * at(emission.intensity, time)?.0,
            shadows: shadows(emission.shadows),
        }))
    };
    let vector = |v: &Animated<Vector>| at(v, time).map(|v| v.vec3());
    let direction = |v: &Animated<Direction>| at(v, time).map(|v| v.vec3());
    match &entry.value {
        LightSpec::Ambient { color } => Ok(Lighting::Ambient(at(color, time)?.vec3())),
        LightSpec::Point(p) => light(
            LightKind::Point {
                position: vector(&p.position)?,
                inverse_square: p.inverse_square,
            },
            p.emission(),
        ),
        LightSpec::Directional(d) => light(
            LightKind::Directional {
                to_light: -direction(&d.direction)?.normalize(),
            },
            d.emission(),
        ),
        LightSpec::Spot(s) => light(LightKind::Spot(spot(s, time)?), s.emission()),
        LightSpec::Rectangle(r) => {
            let (corner, edge_u, edge_v) = rectangle(r, time)?;
            light(
                LightKind::Rectangle {
                    corner,
                    edge_u,
                    edge_v,
                    strata: r.samples.0,
                    inverse_square: r.inverse_square,
                },
                r.emission(),
            )
        }
        LightSpec::Disc(d) => {
            let (u, v) = orthonormal_basis(direction(&d.normal)?.normalize());
            let radius = at(&d.radius, time)?.0;
            light(
                LightKind::Disc {
                    center: vector(&d.center)?,
                    axis_u: u * radius,
                    axis_v: v * radius,
                    strata: d.samples.0,
                    inverse_square: d.inverse_square,
                },
                d.emission(),
            )
        }
        LightSpec::Sphere(s) => light(
            LightKind::Sphere {
                center: vector(&s.center)?,
                radius: at(&s.radius, time)?.0,
                strata: s.samples.0,
                inverse_square: s.inverse_square,
            },
            s.emission(),
        ),
        LightSpec::AmbientOcclusion(a) => light(
            LightKind::AmbientOcclusion {
                strata: a.samples.0,
                max_distance: a.max_distance.map_or(f32::INFINITY, |d| d.0),
            },
            a.emission(),
        ),
    }
}

fn spot(s: &SpotLightSpec, time: f32) -> Result<Spot, LightError> {
    let position = at(&s.position, time)?.vec3();
    let axis = match (&s.direction, &s.point_at) {
        (Some(direction), None) => at(direction, time)?.vec3(),
        (None, Some(target)) => at(target, time)?.vec3() - position,
        _ => return Err("a spot light needs exactly one of `direction` and `point_at`".into()),
    };
    if !(axis.length() > 0.0) {
        return Err("a spot light's `point_at` must differ from its `position`".into());
    }
    let (cone, penumbra) = (at(&s.cone_angle, time)?.0, at(&s.penumbra_angle, time)?.0);
    if cone >= 180.0 {
        return Err(LightError::At(format!(
            "a spot light's `cone_angle` is a half-angle below 180 degrees, found {cone}"
        )));
    }
    if penumbra > cone {
        return Err(LightError::At(format!(
            "a spot light's `penumbra_angle` ({penumbra}) cannot exceed its `cone_angle` ({cone})"
        )));
    }
    Ok(Spot {
        position,
        axis: axis.normalize(),
        cos_inner: (cone - penumbra).to_radians().cos(),
        cos_outer: cone.to_radians().cos(),
        inverse_square: s.inverse_square,
    })
}

/// Corner and edges from either form.
fn rectangle(r: &RectangleLightSpec, time: f32) -> Result<(Vec3, Vec3, Vec3), LightError> {
    let vector = |v: &Option<Animated<Vector>>| v.as_ref().map(|v| at(v, time)).transpose();
    let direction = |v: &Option<Animated<Direction>>| v.as_ref().map(|v| at(v, time)).transpose();
    let (corner, edge_u, edge_v) = (vector(&r.corner)?, vector(&r.edge_u)?, vector(&r.edge_v)?);
    let (center, normal) = (vector(&r.center)?, direction(&r.normal)?);
    let corner_form = r.corner.is_some() || r.edge_u.is_some() || r.edge_v.is_some();
    let center_form =
        r.center.is_some() || r.size.is_some() || r.normal.is_some() || r.width_axis.is_some();
    let (corner, edge_u, edge_v) = match (corner_form, center_form) {
        (true, false) => match (corner, edge_u, edge_v) {
            (Some(c), Some(u), Some(v)) => (c.vec3(), u.vec3(), v.vec3()),
            _ => return Err("a rectangle light given by `corner` needs `edge_u` and `edge_v`".into()),
        },
        (false, true) => {
            let (Some(center), Some([width, height])) = (center, r.size) else {
                return Err("a rectangle light given by `center` needs `size: [width, height]`".into());
            };
            let normal = normal.map_or(Vec3::Z, |n| n.vec3().normalize());
            let wanted = r.width_axis.map_or_else(
                || if normal.x.abs() > 0.9 { Vec3::Y } else { Vec3::X },
                |w| w.vec3(),
            );
            let along = wanted - normal * wanted.dot(normal);
            if !(along.length() > 1e-6 * wanted.length()) {
                return Err("a rectangle light's `width_axis` must not be along its `normal`".into());
            }
            let u = along.normalize() * width.0;
            let v = normal.cross(u).normalize() * height.0;
            (center.vec3() - 0.5 * (u + v), u, v)
        }
        _ => {
            return Err("a rectangle light takes either `corner`, `edge_u`, `edge_v` or `center`, `size` (with `normal`, `width_axis`), not both".into())
        }
    };
    let area = edge_u.cross(edge_v).length();
    if !(area > 0.0) || !area.is_finite() {
        return Err("a rectangle light's edges must be non-zero and not parallel".into());
    }
    Ok((corner, edge_u, edge_v))
}
