//! Mitsuba's `<transform>`: `translate`, `rotate`, `scale`, `matrix` and `lookat` steps, each
//! applied after those before it (M = step_n · … · step_1, Mitsuba's order, as lucent's native
//! transform lists). `lookat` builds the frame with columns (left, up, direction, origin), left =
//! up × direction: the camera's +x is the image's left (see sensor.rs).

use super::params::{check_attributes, number, numbers, vector, Context};
use super::xml::Element;
use crate::format::LoadError;
use glam::{Affine3A, Mat3, Vec3};

/// The composed transform of a `<transform>` element.
pub fn parse(element: &Element, context: &Context) -> Result<Affine3A, LoadError> {
    let mut total = Affine3A::IDENTITY;
    for step in &element.children {
        total = parse_step(step, context)? * total;
    }
    Ok(total)
}

fn parse_step(step: &Element, context: &Context) -> Result<Affine3A, LoadError> {
    let transform = match step.tag.as_str() {
        "translate" => {
            check_attributes(step, &["x", "y", "z", "value"], context)?;
            Affine3A::from_translation(vector(step, context)?)
        }
        "scale" => {
            check_attributes(step, &["x", "y", "z", "value"], context)?;
            let factors = match step.attribute("value") {
                Some(_) => vector(step, context)?,
                None => {
                    let axis = |name: &str| {
                        step.attribute(name)
                            .map_or(Ok(1.0), |t| number(t, step, context))
                    };
                    Vec3::new(axis("x")?, axis("y")?, axis("z")?)
                }
            };
            Affine3A::from_scale(factors)
        }
        "rotate" => {
            check_attributes(step, &["x", "y", "z", "value", "angle"], context)?;
            let axis = vector(step, context)?
                .try_normalize()
                .ok_or_else(|| context.error(step, "<rotate> needs a non-zero axis (x, y, z or value)"))?;
            let Some(angle) = step.attribute("angle") else {
                return Err(context.error(step, "<rotate> needs angle=\"degrees\""));
            };
            let angle = number(angle, step, context)?;
            Affine3A::from_mat3(Mat3::from_axis_angle(axis, angle.to_radians()))
        }
        "matrix" => {
            check_attributes(step, &["value"], context)?;
            let Some(text) = step.attribute("value") else {
                return Err(context.error(step, "<matrix> needs value=\"16 numbers\""));
            };
            let m = numbers(text, step, context)?;
            match m.len() {
                16 => {
                    if m[12] != 0.0 || m[13] != 0.0 || m[14] != 0.0 || m[15] != 1.0 {
                        return Err(context.error(step, "<matrix>: the last row must be 0 0 0 1 (projective transforms are not supported)"));
                    }
                    Affine3A::from_cols_array(&[
                        m[0], m[4], m[8], m[1], m[5], m[9], m[2], m[6], m[10], m[3], m[7], m[11],
                    ])
                }
                9 => Affine3A::from_mat3(Mat3::from_cols_array(&[
                    m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8],
                ])),
                n => {
                    return Err(context.error(step, format!("<matrix> needs 16 (or 9) numbers, got {n}")))
                }
            }
        }
        "lookat" => {
            check_attributes(step, &["origin", "target", "up"], context)?;
            let point = |name: &str| -> Result<Option<Vec3>, LoadError> {
                let Some(text) = step.attribute(name) else {
                    return Ok(None);
                };
                match numbers(text, step, context)?.as_slice() {
                    [x, y, z] => Ok(Some(Vec3::new(*x, *y, *z))),
                    _ => Err(context.error(step, format!("<lookat> {name} needs 3 numbers, got '{text}'"))),
                }
            };
            let (Some(origin), Some(target)) = (point("origin")?, point("target")?) else {
                return Err(context.error(step, "<lookat> needs origin and target"));
            };
            let up = point("up")?.unwrap_or(Vec3::Y);
            look_at(origin, target, up).ok_or_else(|| {
                context.error(step, "<lookat>: origin equals target, or up is parallel to the view")
            })?
        }
        other => {
            return Err(context.error(
                step,
                format!("unknown transform step <{other}>: expected translate, rotate, scale, matrix or lookat"),
            ))
        }
    };
    if !transform.is_finite() {
        return Err(context.error(step, "the transform is not finite"));
    }
    Ok(transform)
}

/// Mitsuba's `Transform::look_at`: columns left = up × dir, up' = dir × left, dir, origin.
pub fn look_at(origin: Vec3, target: Vec3, up: Vec3) -> Option<Affine3A> {
    let direction = (target - origin).try_normalize()?;
    let left = up.cross(direction).try_normalize()?;
    let new_up = direction.cross(left);
    Some(Affine3A::from_cols(
        left.into(),
        new_up.into(),
        direction.into(),
        origin.into(),
    ))
}

/// Splits a transform into rotation·uniform scale + translation when it is one: Some(scale).
pub fn uniform_scale(m: &Affine3A) -> Option<f32> {
    let (x, y, z) = (m.matrix3.x_axis, m.matrix3.y_axis, m.matrix3.z_axis);
    let s = x.length();
    let close = |a: f32, b: f32| (a - b).abs() <= 1e-5 * s.max(1e-30);
    let orthogonal = close(x.dot(y), 0.0) && close(y.dot(z), 0.0) && close(x.dot(z), 0.0);
    (s > 0.0
        && close(y.length(), s)
        && close(z.length(), s)
        && orthogonal
        && m.matrix3.determinant() > 0.0)
        .then_some(s)
}

#[cfg(test)]
mod tests {
    use super::super::xml::{self, Source};
    use super::*;
    use std::path::Path;

    fn transform(text: &str) -> Result<Affine3A, LoadError> {
        let source = Source::new(Path::new("t.xml"), text);
        let root = xml::parse(text, &source, &[])?;
        let context = Context::new(&source, &root)?;
        parse(&root, &context)
    }

    #[test]
    fn steps_compose_first_written_first() {
        // Scale 2 then rotate 90° about z then translate x by 10: (1, 0, 0) -> (2, 0, 0) ->
        // (0, 2, 0) -> (10, 2, 0).
        let m = transform(r#"<transform name="to_world"><scale value="2"/><rotate z="1" angle="90"/><translate x="10"/></transform>"#).unwrap();
        let p = m.transform_point3(Vec3::X);
        assert!((p - Vec3::new(10.0, 2.0, 0.0)).length() < 1e-5, "{p}");
    }

    #[test]
    fn matrix_is_row_major_and_lookat_has_left_as_x() {
        let m = transform(
            r#"<transform><matrix value="1 0 0 5  0 1 0 6  0 0 1 7  0 0 0 1"/></transform>"#,
        )
        .unwrap();
        assert_eq!(m.transform_point3(Vec3::ZERO), Vec3::new(5.0, 6.0, 7.0));
        // Looking down -z from +z with y up: left is -x (the viewer's left is world -x).
        let m = transform(
            r#"<transform><lookat origin="0,0,5" target="0 0 0" up="0, 1, 0"/></transform>"#,
        )
        .unwrap();
        assert!((m.transform_vector3(Vec3::X) - Vec3::NEG_X).length() < 1e-6);
        assert!((m.transform_vector3(Vec3::Z) - Vec3::NEG_Z).length() < 1e-6);
        assert_eq!(m.transform_point3(Vec3::ZERO), Vec3::new(0.0, 0.0, 5.0));
    }

    #[test]
    fn scale_by_axes_and_unknown_steps() {
        let m = transform(r#"<transform><scale y="3"/></transform>"#).unwrap();
        assert_eq!(m.transform_vector3(Vec3::ONE), Vec3::new(1.0, 3.0, 1.0));
        let e = transform("<transform>\n  <shear x=\"1\"/></transform>").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("t.xml:2:3: unknown transform step <shear>"),
            "{e}"
        );
        assert_eq!(uniform_scale(&m), None);
        assert_eq!(
            uniform_scale(&Affine3A::from_scale(Vec3::splat(2.0))),
            Some(2.0)
        );
    }
}
