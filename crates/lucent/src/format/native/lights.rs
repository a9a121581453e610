//! The `lights` list of the native format, turned into [`Light`]s: point, directional, spot,
//! rectangle, disc and sphere lights and ambient occlusion (see [`crate::light`] for their
//! meaning and docs/scene-format.md for the keys). Checks that serde cannot make alone (one of
//! `direction` / `point_at`, a rectangle's two forms, angle ranges) are reported at the light.

use super::spec::{LightSpec, RectangleLightSpec, ShadowsSpec, SpotLightSpec};
use super::values::Located;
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

/// The light an entry describes; Err holds the message to report at the entry.
pub fn lighting(entry: &Located<LightSpec>) -> Result<Lighting, String> {
    let light = |kind, color: [f32; 3], intensity: f32, mode| {
        Lighting::Light(Light {
            kind,
            color: Vec3::from_array(color) * intensity,
            shadows: shadows(mode),
        })
    };
    Ok(match &entry.value {
        LightSpec::Ambient { color } => Lighting::Ambient(color.vec3()),
        LightSpec::Point(p) => light(
            LightKind::Point {
                position: p.position.vec3(),
                inverse_square: p.inverse_square,
            },
            p.color.0,
            p.intensity.0,
            p.shadows,
        ),
        LightSpec::Directional(d) => light(
            LightKind::Directional {
                to_light: -d.direction.vec3().normalize(),
            },
            d.color.0,
            d.intensity.0,
            d.shadows,
        ),
        LightSpec::Spot(s) => light(
            LightKind::Spot(spot(s)?),
            s.color.0,
            s.intensity.0,
            s.shadows,
        ),
        LightSpec::Rectangle(r) => {
            let (corner, edge_u, edge_v) = rectangle(r)?;
            light(
                LightKind::Rectangle {
                    corner,
                    edge_u,
                    edge_v,
                    strata: r.samples.0,
                    inverse_square: r.inverse_square,
                },
                r.color.0,
                r.intensity.0,
                r.shadows,
            )
        }
        LightSpec::Disc(d) => {
            let (u, v) = orthonormal_basis(d.normal.vec3().normalize());
            light(
                LightKind::Disc {
                    center: d.center.vec3(),
                    axis_u: u * d.radius.0,
                    axis_v: v * d.radius.0,
                    strata: d.samples.0,
                    inverse_square: d.inverse_square,
                },
                d.color.0,
                d.intensity.0,
                d.shadows,
            )
        }
        LightSpec::Sphere(s) => light(
            LightKind::Sphere {
                center: s.center.vec3(),
                radius: s.radius.0,
                strata: s.samples.0,
                inverse_square: s.inverse_square,
            },
            s.color.0,
            s.intensity.0,
            s.shadows,
        ),
        LightSpec::AmbientOcclusion(a) => light(
            LightKind::AmbientOcclusion {
                strata: a.samples.0,
                max_distance: a.max_distance.map_or(f32::INFINITY, |d| d.0),
            },
            a.color.0,
            a.intensity.0,
            a.shadows,
        ),
    })
}

fn spot(s: &SpotLightSpec) -> Result<Spot, String> {
    let position = s.position.vec3();
    let axis = match (s.direction, s.point_at) {
        (Some(direction), None) => direction.vec3(),
        (None, Some(target)) => target.vec3() - position,
        _ => return Err("a spot light needs exactly one of `direction` and `point_at`".into()),
    };
    if !(axis.length() > 0.0) {
        return Err("a spot light's `point_at` must differ from its `position`".into());
    }
    let (cone, penumbra) = (s.cone_angle.0, s.penumbra_angle.0);
    if cone >= 180.0 {
        return Err(format!(
            "a spot light's `cone_angle` is a half-angle below 180 degrees, found {cone}"
        ));
    }
    if penumbra > cone {
        return Err(format!(
            "a spot light's `penumbra_angle` ({penumbra}) cannot exceed its `cone_angle` ({cone})"
        ));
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
fn rectangle(r: &RectangleLightSpec) -> Result<(Vec3, Vec3, Vec3), String> {
    let corner_form = r.corner.is_some() || r.edge_u.is_some() || r.edge_v.is_some();
    let center_form =
        r.center.is_some() || r.size.is_some() || r.normal.is_some() || r.width_axis.is_some();
    let (corner, edge_u, edge_v) = match (corner_form, center_form) {
        (true, false) => match (r.corner, r.edge_u, r.edge_v) {
            (Some(c), Some(u), Some(v)) => (c.vec3(), u.vec3(), v.vec3()),
            _ => return Err("a rectangle light given by `corner` needs `edge_u` and `edge_v`".into()),
        },
        (false, true) => {
            let (Some(center), Some([width, height])) = (r.center, r.size) else {
                return Err("a rectangle light given by `center` needs `size: [width, height]`".into());
            };
            let normal = r.normal.map_or(Vec3::Z, |n| n.vec3().normalize());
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
