//! Pinhole camera. The image plane sits at distance 1 along the viewing direction; its half-width
//! is tan(fov/2) (fov between the image edges) and its half-height is half-width / aspect. The
//! horizontal axis is view x up, normalised; the vertical axis is re-derived from it, so `up` need
//! not be perpendicular to the view or of unit length. Row 0 is the top of the image.

use crate::geometry::Ray;
use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    pub forward: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    /// tan(fov / 2).
    pub half_width: f32,
    /// The fov is measured between the centres of the outermost pixel columns (NFF), not between
    /// the image edges: at any resolution the edges then lie half a pixel further out.
    pub between_pixel_centres: bool,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    #[error("the eye position equals the look-at point, so there is no viewing direction")]
    NoDirection,
    #[error("the up vector is zero or parallel to the viewing direction")]
    UpParallel,
    #[error("the field of view must be between 0 and 180 degrees (exclusive), got {0}")]
    FieldOfView(f32),
}

impl Camera {
    /// `fov_degrees` is the horizontal field of view between the image edges.
    pub fn look_at(
        position: Vec3,
        look_at: Vec3,
        up: Vec3,
        fov_degrees: f32,
    ) -> Result<Camera, CameraError> {
        let forward = (look_at - position)
            .try_normalize()
            .ok_or(CameraError::NoDirection)?;
        Self::looking(position, forward, up, fov_degrees, false)
    }

    /// NFF's `angle` is measured between the centres of the outermost pixel columns, at whatever
    /// resolution the image is rendered.
    pub fn look_at_nff(
        position: Vec3,
        look_at: Vec3,
        up: Vec3,
        angle_degrees: f32,
    ) -> Result<Camera, CameraError> {
        let forward = (look_at - position)
            .try_normalize()
            .ok_or(CameraError::NoDirection)?;
        Self::looking(position, forward, up, angle_degrees, true)
    }

    fn looking(
        position: Vec3,
        forward: Vec3,
        up: Vec3,
        fov: f32,
        between_pixel_centres: bool,
    ) -> Result<Camera, CameraError> {
        if !(fov > 0.0 && fov < 180.0) {
            return Err(CameraError::FieldOfView(fov));
        }
        let half_width = (fov.to_radians() * 0.5).tan();
        let right = forward.cross(up);
        let up_length = up.length();
        // Parallel within rounding: the cross product is tiny relative to |up|.
        if !(right.length() > 1e-6 * up_length) {
            return Err(CameraError::UpParallel);
        }
        let right = right.normalize();
        let up = right.cross(forward).normalize();
        Ok(Camera {
            position,
            forward,
            right,
            up,
            half_width,
            between_pixel_centres,
        })
    }

    /// Half-width of the image plane between the image edges at this resolution.
    #[inline]
    pub fn edge_half_width(&self, width: u32) -> f32 {
        if self.between_pixel_centres && width > 1 {
            self.half_width * width as f32 / (width - 1) as f32
        } else {
            self.half_width
        }
    }

    /// The ray through the continuous image position (x, y) in pixels, (0, 0) being the top-left
    /// corner of the image: pixel (i, j)'s centre is (i + 0.5, j + 0.5).
    #[inline]
    pub fn ray(&self, x: f32, y: f32, width: u32, height: u32) -> Ray {
        let half_width = self.edge_half_width(width);
        let half_height = half_width * height as f32 / width as f32;
        let sx = (2.0 * x / width as f32 - 1.0) * half_width;
        let sy = (1.0 - 2.0 * y / height as f32) * half_height;
        let direction = (self.forward + self.right * sx + self.up * sy).normalize();
        Ray::new(self.position, direction)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::look_at(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ZERO,
            Vec3::new(0.0, 3.0, 0.5),
            90.0,
        )
        .unwrap()
    }

    #[test]
    fn centre_ray_looks_at_the_target_and_axes_are_right_handed() {
        let c = camera();
        let r = c.ray(50.0, 50.0, 100, 100);
        assert!((r.direction - -Vec3::Z).length() < 1e-6);
        assert!(
            (c.right - Vec3::X).length() < 1e-6,
            "view x up is to the right"
        );
        assert!(
            (c.up - Vec3::Y).length() < 1e-6,
            "up re-derived perpendicular"
        );
    }

    #[test]
    fn edges_and_rows() {
        let c = camera();
        // Left edge of a 90 degree view: 45 degrees to the left.
        let left = c.ray(0.0, 50.0, 100, 100).direction;
        assert!((left - Vec3::new(-1.0, 0.0, -1.0).normalize()).length() < 1e-6);
        // Row 0 is the top.
        assert!(c.ray(50.0, 0.5, 100, 100).direction.y > 0.0);
        // Aspect: half-height = half-width / (w / h).
        let top = c.ray(200.0, 0.0, 200, 100).direction;
        assert!(
            (top.y / -top.z - 0.5).abs() < 1e-6 && (top.x / -top.z - 1.0).abs() < 1e-6,
            "{top}"
        );
    }

    #[test]
    fn nff_angle_is_between_outer_pixel_centres() {
        let c = Camera::look_at_nff(Vec3::ZERO, -Vec3::Z, Vec3::Y, 90.0).unwrap();
        // Centre of column 0 is at x = 0.5.
        let d = c.ray(0.5, 5.5, 11, 11).direction;
        assert!((d.x / -d.z + 1.0).abs() < 1e-6, "{d}");
        let d = c.ray(10.5, 10.5, 11, 11).direction;
        assert!((d.x / -d.z - 1.0).abs() < 1e-6 && (d.y / -d.z + 1.0).abs() < 1e-6);
        // At another resolution the angle still spans the outer pixel centres.
        let d = c.ray(0.5, 0.5, 513, 513).direction;
        assert!(
            (d.x / -d.z + 1.0).abs() < 1e-6 && (d.y / -d.z - 1.0).abs() < 1e-6,
            "{d}"
        );
    }

    #[test]
    fn degenerate_views_are_errors() {
        assert_eq!(
            Camera::look_at(Vec3::ONE, Vec3::ONE, Vec3::Y, 45.0),
            Err(CameraError::NoDirection)
        );
        assert_eq!(
            Camera::look_at(Vec3::ZERO, Vec3::Y, Vec3::Y * 2.0, 45.0),
            Err(CameraError::UpParallel)
        );
        assert_eq!(
            Camera::look_at(Vec3::ZERO, Vec3::Y, Vec3::ZERO, 45.0),
            Err(CameraError::UpParallel)
        );
        assert!(Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Y, 180.0).is_err());
        assert!(Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Y, 0.0).is_err());
    }
}
