//! Transforms: an object's `transform` steps composed at a time, the tests that let a shape absorb
//! a transform exactly (a similarity, no rotation), wrapping a shape in its transform, and clip
//! regions.

use super::animation::AnimationError;
use super::spec::{ClipSpec, Rotation, TransformStep};
use crate::geometry::Aabb;
use crate::shape::{ClipRegion, Shape, Transformed};
use glam::{Affine3A, Mat3, Mat4, Quat, Vec3, Vec4};

/// The transform of a list of steps at `time`, the first applied first.
pub(super) fn compose(steps: &[TransformStep], time: f32) -> Result<Affine3A, AnimationError> {
    let mut m = Affine3A::IDENTITY;
    for step in steps {
        let next = match step {
            TransformStep::Translate(v) => Affine3A::from_translation(v.at(time)?.vec3()),
            TransformStep::Rotate(Rotation::Euler(angles)) => {
                let [x, y, z] = angles.at(time)?.0;
                Affine3A::from_quat(
                    Quat::from_rotation_z(z.to_radians())
                        * Quat::from_rotation_y(y.to_radians())
                        * Quat::from_rotation_x(x.to_radians()),
                )
            }
            TransformStep::Rotate(Rotation::AxisAngle { axis, angle }) => {
                Affine3A::from_axis_angle(
                    axis.at(time)?.vec3().normalize(),
                    angle.at(time)?.0.to_radians(),
                )
            }
            TransformStep::Scale(s) => Affine3A::from_scale(Vec3::from_array(s.at(time)?.0)),
            TransformStep::Matrix(rows) => {
                let row = |i: usize| {
                    rows.get(i).map_or(Vec4::new(0.0, 0.0, 0.0, 1.0), |r| {
                        Vec4::new(r[0].0, r[1].0, r[2].0, r[3].0)
                    })
                };
                let matrix = Mat4::from_cols(row(0), row(1), row(2), row(3)).transpose();
                Affine3A::from_mat4(matrix)
            }
        };
        m = next * m;
    }
    Ok(m)
}

/// The uniform scale of a transform made of rotations, mirrors, uniform scales and
/// translations; None when it distorts shapes (non-uniform scale or shear).
pub(super) fn similarity_scale(m: &Affine3A) -> Option<f32> {
    let l = Mat3::from(m.matrix3);
    let (x, y, z) = (l.x_axis, l.y_axis, l.z_axis);
    let (lx, ly, lz) = (x.length(), y.length(), z.length());
    let scale = (lx + ly + lz) / 3.0;
    let tolerance = 1e-5 * scale;
    let equal = (lx - scale).abs() <= tolerance
        && (ly - scale).abs() <= tolerance
        && (lz - scale).abs() <= tolerance;
    let orthogonal = x.dot(y).abs() <= tolerance * scale
        && y.dot(z).abs() <= tolerance * scale
        && z.dot(x).abs() <= tolerance * scale;
    (equal && orthogonal && scale > 0.0).then_some(scale)
}

/// No rotation: the linear part is diagonal, so an axis-aligned box stays axis-aligned.
pub(super) fn is_axis_aligned(m: &Affine3A) -> bool {
    let l = Mat3::from(m.matrix3);
    l.x_axis.y == 0.0
        && l.x_axis.z == 0.0
        && l.y_axis.x == 0.0
        && l.y_axis.z == 0.0
        && l.z_axis.x == 0.0
        && l.z_axis.y == 0.0
}

/// `shape` placed by `m`; the identity needs no wrapper.
pub(super) fn wrap(shape: Shape, m: Affine3A) -> Option<Shape> {
    if m == Affine3A::IDENTITY {
        return Some(shape);
    }
    Transformed::new(shape, m).map(|t| Shape::Transformed(Box::new(t)))
}

pub(super) fn clip_region(spec: &ClipSpec) -> ClipRegion {
    match spec {
        ClipSpec::Box { min, max } => {
            let (a, b) = (min.vec3(), max.vec3());
            ClipRegion::Box(Aabb::new(a.min(b), a.max(b)))
        }
        ClipSpec::Sphere { center, radius } => ClipRegion::Sphere {
            center: center.map_or(Vec3::ZERO, |c| c.vec3()),
            radius: radius.0,
        },
        ClipSpec::Plane { normal, distance } => ClipRegion::HalfSpace {
            normal: normal.vec3().normalize(),
            distance: distance.map_or(0.0, |d| d.0),
        },
    }
}
