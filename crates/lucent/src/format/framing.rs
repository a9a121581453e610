//! Defaults for scene files that carry no camera or no lights (a bare PLY mesh, a glTF model
//! exported without them): a camera that frames the scene's bounds, and a headlight at the
//! camera so that nothing renders black. The readers that use them say so in docs/formats.md.

use crate::camera::{Camera, Projection};
use crate::geometry::Aabb;
use crate::light::{Light, LightKind, Shadows};
use glam::Vec3;

/// The horizontal field of view of a framing camera, degrees.
pub const FRAMING_FOV_DEGREES: f32 = 40.0;

/// A perspective camera that looks at the centre of `bounds` from the front (+z), a little
/// above and to the right, far enough that the bounding sphere fits the narrower image side.
/// `up` is +y (glTF's and most modellers' convention). Empty or non-finite bounds give a camera
/// at (0, 0, 5) looking at the origin.
pub fn framing_camera(bounds: Aabb, width: u32, height: u32) -> Camera {
    let (centre, radius) = if bounds.is_empty() || !bounds.is_finite() {
        (Vec3::ZERO, 1.0)
    } else {
        (bounds.center(), (bounds.extent().length() * 0.5).max(1e-6))
    };
    let aspect = width.max(1) as f32 / height.max(1) as f32;
    let half_horizontal = (FRAMING_FOV_DEGREES.to_radians() * 0.5).tan();
    // The narrower side's half-angle decides how far away the sphere fits.
    let half_narrow = if aspect >= 1.0 {
        half_horizontal / aspect
    } else {
        half_horizontal
    };
    let distance = radius / half_narrow.atan().sin() * 1.05;
    let direction = Vec3::new(0.35, 0.3, 1.0).normalize();
    // Built directly: the view direction is fixed and never parallel to +y.
    let forward = -direction;
    let right = forward.cross(Vec3::Y).normalize();
    Camera {
        position: centre + direction * distance,
        forward,
        right,
        up: right.cross(forward),
        half_width: half_horizontal,
        between_pixel_centres: false,
        projection: Projection::Perspective,
    }
}

/// A white point light at the camera with shadows, its intensity 1 at the framed object (no
/// inverse-square fall-off), so a model's own colours show as authored.
pub fn headlight(camera: &Camera) -> Light {
    Light {
        kind: LightKind::Point {
            position: camera.position,
            inverse_square: false,
        },
        color: Vec3::ONE,
        shadows: Shadows::Filtered,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every corner of the bounds projects inside the image: the sphere around them fits.
    #[test]
    fn the_framed_bounds_lie_inside_the_view() {
        for (width, height) in [(640, 480), (480, 640), (100, 100)] {
            let bounds = Aabb::new(Vec3::new(-3.0, 1.0, -2.0), Vec3::new(5.0, 2.0, 7.0));
            let camera = framing_camera(bounds, width, height);
            let aspect = width as f32 / height as f32;
            for i in 0..8 {
                let corner = Vec3::new(
                    if i & 1 == 0 { -3.0 } else { 5.0 },
                    if i & 2 == 0 { 1.0 } else { 2.0 },
                    if i & 4 == 0 { -2.0 } else { 7.0 },
                );
                let to = corner - camera.position;
                let depth = to.dot(camera.forward);
                assert!(depth > 0.0);
                let x = to.dot(camera.right) / depth / camera.half_width;
                let y = to.dot(camera.up) / depth / (camera.half_width / aspect);
                assert!(
                    x.abs() < 1.0 && y.abs() < 1.0,
                    "{width}x{height} corner {i}: {x} {y}"
                );
            }
            assert!(
                (camera
                    .forward
                    .dot(bounds.center() - camera.position)
                    .signum())
                    > 0.0
            );
        }
    }

    #[test]
    fn empty_bounds_still_give_a_camera() {
        let camera = framing_camera(Aabb::EMPTY, 10, 10);
        assert!(camera.position.is_finite());
        assert!(camera.forward.is_normalized());
    }
}
