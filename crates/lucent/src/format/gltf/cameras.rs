//! glTF cameras as lucent cameras. A glTF camera looks down its node's -z with +y up and +x to
//! the right. Perspective: `yfov` is the vertical field of view, `aspectRatio` (width over
//! height) sets the image's shape; orthographic: `xmag` and `ymag` are half the view's width and
//! height. The image is [`IMAGE_WIDTH`] pixels wide, its height from the aspect ratio (4:3
//! where a perspective camera gives none). znear and zfar are not used: lucent clips nothing.

use super::document::Document;
use super::nodes::Placed;
use crate::camera::{Camera, Projection};
use crate::format::LoadError;
use glam::Vec3;

/// The width of the image a glTF scene renders at (the command line may change it).
pub const IMAGE_WIDTH: u32 = 640;
/// Width over height where the file gives no aspect ratio.
pub const DEFAULT_ASPECT: f32 = 4.0 / 3.0;

/// The height of an image [`IMAGE_WIDTH`] wide with this aspect ratio (at least one pixel).
pub fn height_for(aspect: f32) -> u32 {
    ((IMAGE_WIDTH as f32 / aspect).round() as u32).clamp(1, 16 * IMAGE_WIDTH)
}

/// The camera placed at `placed`, and the image width and height it implies.
pub fn read(document: &Document, placed: &Placed) -> Result<(Camera, u32, u32), LoadError> {
    let at = format!("cameras[{}]", placed.index);
    let Some(camera) = document.gltf.cameras().nth(placed.index) else {
        return Err(document.error(&at, "no such camera"));
    };
    let m = placed.world_from_local;
    let position = Vec3::from(m.translation);
    let forward = m.transform_vector3(-Vec3::Z).normalize_or_zero();
    let up_hint = m.transform_vector3(Vec3::Y);
    let right = forward.cross(up_hint).normalize_or_zero();
    let up = right.cross(forward);
    if forward == Vec3::ZERO || right == Vec3::ZERO || !up.is_finite() {
        return Err(document.error(
            &format!("nodes[{}]", placed.node),
            format!("{at} is placed by a degenerate transform"),
        ));
    }
    let (half_width, aspect, projection) = match camera.projection() {
        gltf::camera::Projection::Perspective(p) => {
            let yfov = p.yfov();
            if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                return Err(document.error(
                    &format!("{at}.perspective.yfov"),
                    format!("{yfov}: expected an angle between 0 and π radians"),
                ));
            }
            let aspect = match p.aspect_ratio() {
                Some(a) if a > 0.0 && a.is_finite() => a,
                Some(a) => {
                    return Err(document.error(
                        &format!("{at}.perspective.aspectRatio"),
                        format!("{a}: expected a positive number"),
                    ))
                }
                None => DEFAULT_ASPECT,
            };
            ((yfov * 0.5).tan() * aspect, aspect, Projection::Perspective)
        }
        gltf::camera::Projection::Orthographic(o) => {
            let (xmag, ymag) = (o.xmag().abs(), o.ymag().abs());
            if !(xmag > 0.0 && ymag > 0.0 && xmag.is_finite() && ymag.is_finite()) {
                return Err(document.error(
                    &format!("{at}.orthographic"),
                    "xmag and ymag must be non-zero",
                ));
            }
            // The ray grid's half-width in tangent units is unused by orthographic cameras.
            (
                1.0,
                xmag / ymag,
                Projection::Orthographic { half_width: xmag },
            )
        }
    };
    Ok((
        Camera {
            position,
            forward,
            right,
            up,
            half_width,
            between_pixel_centres: false,
            projection,
        },
        IMAGE_WIDTH,
        height_for(aspect),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::gltf::document::parse;
    use glam::Affine3A;
    use std::path::Path;

    #[test]
    fn a_perspective_camera_keeps_its_vertical_field_of_view() {
        let json = br#"{"asset":{"version":"2.0"},"cameras":[{"type":"perspective","perspective":{"yfov":0.8,"aspectRatio":2.0,"znear":0.1}}]}"#;
        let document = parse(json, Path::new("m.gltf")).unwrap();
        let placed = Placed {
            index: 0,
            node: 0,
            world_from_local: Affine3A::from_translation(Vec3::new(0.0, 1.0, 4.0)),
        };
        let (camera, width, height) = read(&document, &placed).unwrap();
        assert_eq!((width, height), (640, 320));
        assert_eq!(camera.forward, -Vec3::Z);
        assert_eq!(camera.up, Vec3::Y);
        assert_eq!(camera.right, Vec3::X);
        // tan(vertical half-angle) = half_width / aspect.
        assert!((camera.half_width / 2.0 - 0.4f32.tan()).abs() < 1e-6);
    }

    #[test]
    fn orthographic_magnifications_set_the_extent_and_shape() {
        let json = br#"{"asset":{"version":"2.0"},"cameras":[{"type":"orthographic","orthographic":{"xmag":3,"ymag":1.5,"znear":0,"zfar":10}}]}"#;
        let document = parse(json, Path::new("m.gltf")).unwrap();
        let placed = Placed {
            index: 0,
            node: 0,
            world_from_local: Affine3A::IDENTITY,
        };
        let (camera, width, height) = read(&document, &placed).unwrap();
        assert_eq!((width, height), (640, 320));
        assert_eq!(
            camera.projection,
            Projection::Orthographic { half_width: 3.0 }
        );
    }
}
