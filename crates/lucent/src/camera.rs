//! Cameras: how an image position (and, for a thin lens, a point on the lens) becomes an eye ray.
//!
//! Every camera has a frame: `forward` (towards `look_at`), `right` (view x up, normalised) and
//! `up` (re-derived from both, so the scene's `up` need not be perpendicular to the view or of unit
//! length). Row 0 is the top of the image. The projections (scene syntax
//! `camera: { projection: perspective | orthographic | panorama, aperture, focus_distance,
//! view_width }`, see docs/scene-format.md):
//! - perspective (pinhole): the image plane sits at distance 1 along `forward`; its half-width is
//!   tan(fov/2) (fov between the image edges) and its half-height is half-width / aspect.
//! - thin lens (perspective with `aperture` > 0): the pinhole ray fixes the point it reaches on the
//!   plane of focus (`focus_distance` along `forward`); the ray starts instead at a point on the
//!   lens disc (radius `aperture`) and passes through that point, so only the focus plane is sharp.
//! - orthographic: parallel rays along `forward`, starting on the plane through the eye; the image
//!   spans `view_width` world units horizontally.
//! - panorama: 360 x 180 degree equirectangular; column x is the longitude about `up` (the image
//!   centre looks along `forward`, the right half turns towards `right`), row y the latitude
//!   (top row straight up).

use crate::geometry::Ray;
use glam::{Vec2, Vec3, Vec4};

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
    pub projection: Projection,
}

/// How image positions map to rays; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    Perspective,
    ThinLens {
        /// Radius of the lens disc, world units.
        aperture_radius: f32,
        /// Distance of the sharp plane along the view direction.
        focus_distance: f32,
    },
    Orthographic {
        /// Half the horizontal extent of the view, world units.
        half_width: f32,
    },
    Panorama,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    #[error("the eye position equals the look-at point, so there is no viewing direction")]
    NoDirection,
    #[error("the up vector is zero or parallel to the viewing direction")]
    UpParallel,
    #[error("the field of view must be between 0 and 180 degrees (exclusive), got {0}")]
    FieldOfView(f32),
    #[error("{0} must be a positive finite number")]
    NotPositive(&'static str),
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
            projection: Projection::Perspective,
        })
    }

    /// This camera with another projection (the frame and fov are kept); checks its sizes.
    pub fn with_projection(mut self, projection: Projection) -> Result<Camera, CameraError> {
        let positive = |v: f32| v > 0.0 && v.is_finite();
        match projection {
            Projection::ThinLens {
                aperture_radius,
                focus_distance,
            } => {
                if !positive(aperture_radius) {
                    return Err(CameraError::NotPositive("the aperture"));
                }
                if !positive(focus_distance) {
                    return Err(CameraError::NotPositive("the focus distance"));
                }
            }
            Projection::Orthographic { half_width } => {
                if !positive(half_width) {
                    return Err(CameraError::NotPositive("the view width"));
                }
            }
            Projection::Perspective | Projection::Panorama => {}
        }
        self.projection = projection;
        Ok(self)
    }

    /// Does the ray depend on the lens sample (so pixels need several lens positions)?
    #[inline]
    pub fn has_lens(&self) -> bool {
        matches!(self.projection, Projection::ThinLens { .. })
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
    /// A thin lens uses the lens centre (the pinhole ray).
    #[inline]
    pub fn ray(&self, x: f32, y: f32, width: u32, height: u32) -> Ray {
        match self.projection {
            Projection::Perspective | Projection::ThinLens { .. } => {
                Ray::new(self.position, self.pinhole_direction(x, y, width, height))
            }
            _ => self.ray_through_lens(x, y, width, height, Vec2::splat(0.5)),
        }
    }

    /// The ray through image position (x, y) and, for a thin lens, through the lens point that
    /// `lens` (uniform in the unit square) maps to; other projections ignore `lens`.
    #[inline]
    pub fn ray_through_lens(&self, x: f32, y: f32, width: u32, height: u32, lens: Vec2) -> Ray {
        match self.projection {
            Projection::Perspective => {
                Ray::new(self.position, self.pinhole_direction(x, y, width, height))
            }
            Projection::ThinLens {
                aperture_radius,
                focus_distance,
            } => {
                let direction = self.pinhole_direction(x, y, width, height);
                let focus =
                    self.position + direction * (focus_distance / direction.dot(self.forward));
                let disc = concentric_disc(lens) * aperture_radius;
                let origin = self.position + self.right * disc.x + self.up * disc.y;
                Ray::new(origin, (focus - origin).normalize())
            }
            Projection::Orthographic { half_width } => {
                let half_height = half_width * height as f32 / width as f32;
                let sx = (2.0 * x / width as f32 - 1.0) * half_width;
                let sy = (1.0 - 2.0 * y / height as f32) * half_height;
                Ray::new(self.position + self.right * sx + self.up * sy, self.forward)
            }
            Projection::Panorama => {
                let longitude = (x / width as f32 - 0.5) * std::f32::consts::TAU;
                let latitude = (0.5 - y / height as f32) * std::f32::consts::PI;
                let (sin_lon, cos_lon) = longitude.sin_cos();
                let (sin_lat, cos_lat) = latitude.sin_cos();
                let direction =
                    (self.right * sin_lon + self.forward * cos_lon) * cos_lat + self.up * sin_lat;
                Ray::new(self.position, direction.normalize())
            }
        }
    }

    /// The rays [`Camera::ray`] gives through the centres of the 4 x 2 pixels whose top-left
    /// pixel is (x, y), row by row; None for projections other than the pinhole. Four rays at a
    /// time in SIMD lanes with the scalar path's operations in its order (no fused multiply-add),
    /// so every ray has the same bits as its own call to `ray`.
    #[inline]
    pub fn centre_rays_4x2(&self, x: u32, y: u32, width: u32, height: u32) -> Option<[Ray; 8]> {
        if !matches!(
            self.projection,
            Projection::Perspective | Projection::ThinLens { .. }
        ) {
            return None;
        }
        let half_width = self.edge_half_width(width);
        let half_height = half_width * height as f32 / width as f32;
        let columns = Vec4::new(x as f32, (x + 1) as f32, (x + 2) as f32, (x + 3) as f32);
        let sx = ((columns + 0.5) * 2.0 / width as f32 - 1.0) * half_width;
        let (f, r, u) = (self.forward, self.right, self.up);
        let mut rays = [Ray::new(self.position, Vec3::Z); 8];
        for (row, four) in rays.chunks_exact_mut(4).enumerate() {
            let py = (y + row as u32) as f32 + 0.5;
            let sy = (1.0 - 2.0 * py / height as f32) * half_height;
            let dx = Vec4::splat(f.x) + Vec4::splat(r.x) * sx + Vec4::splat(u.x * sy);
            let dy = Vec4::splat(f.y) + Vec4::splat(r.y) * sx + Vec4::splat(u.y * sy);
            let dz = Vec4::splat(f.z) + Vec4::splat(r.z) * sx + Vec4::splat(u.z * sy);
            // Vec3::normalize: times the reciprocal of the root of (x x + y y) + z z.
            let length = Vec4::from_array((dx * dx + dy * dy + dz * dz).to_array().map(f32::sqrt));
            let scale = Vec4::ONE / length;
            let (dx, dy, dz) = (dx * scale, dy * scale, dz * scale);
            for (lane, ray) in four.iter_mut().enumerate() {
                ray.direction = Vec3::new(dx[lane], dy[lane], dz[lane]);
            }
        }
        Some(rays)
    }

    #[inline]
    fn pinhole_direction(&self, x: f32, y: f32, width: u32, height: u32) -> Vec3 {
        let half_width = self.edge_half_width(width);
        let half_height = half_width * height as f32 / width as f32;
        let sx = (2.0 * x / width as f32 - 1.0) * half_width;
        let sy = (1.0 - 2.0 * y / height as f32) * half_height;
        (self.forward + self.right * sx + self.up * sy).normalize()
    }
}

/// Shirley and Chiu's concentric map from the unit square to the unit disc: it keeps strata
/// compact and adjacent, so stratified square samples stay stratified on the lens.
#[inline]
pub fn concentric_disc(square: Vec2) -> Vec2 {
    let a = 2.0 * square.x - 1.0;
    let b = 2.0 * square.y - 1.0;
    if a == 0.0 && b == 0.0 {
        return Vec2::ZERO;
    }
    let quarter = std::f32::consts::FRAC_PI_4;
    let (radius, angle) = if a.abs() > b.abs() {
        (a, quarter * (b / a))
    } else {
        (b, 2.0 * quarter - quarter * (a / b))
    };
    let (sin, cos) = angle.sin_cos();
    Vec2::new(radius * cos, radius * sin)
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
    fn four_by_two_centre_rays_have_the_bits_of_single_rays() {
        let mut rng = crate::rng::Rng::new(31, 0);
        let mut unit = || rng.next_f32() * 2.0 - 1.0;
        for case in 0..200 {
            let position = Vec3::new(unit(), unit(), unit()) * 10.0;
            let target = position + Vec3::new(unit(), unit(), unit()) + Vec3::splat(1e-3);
            let up = Vec3::new(unit(), unit(), unit()) + Vec3::Y;
            let fov = 5.0 + 170.0 * (unit() * 0.5 + 0.5);
            let Ok(mut camera) = Camera::look_at(position, target, up, fov) else {
                continue;
            };
            camera.between_pixel_centres = case % 2 == 0;
            if case % 3 == 0 {
                camera.projection = Projection::ThinLens {
                    aperture_radius: 0.1,
                    focus_distance: 3.0,
                };
            }
            let (width, height) = [(512, 512), (640, 480), (37, 101), (1, 1)][case % 4];
            for (x, y) in [
                (0, 0),
                (4, 2),
                (width / 2, height / 3),
                (width - 1, height - 1),
            ] {
                let block = camera.centre_rays_4x2(x, y, width, height).unwrap();
                for (lane, ray) in block.iter().enumerate() {
                    let (px, py) = ((x + lane as u32 % 4) as f32, (y + lane as u32 / 4) as f32);
                    let single = camera.ray(px + 0.5, py + 0.5, width, height);
                    assert_eq!(ray.origin, single.origin);
                    assert_eq!(
                        ray.direction.to_array().map(f32::to_bits),
                        single.direction.to_array().map(f32::to_bits),
                        "case {case}, pixel ({px}, {py})"
                    );
                    assert_eq!((ray.t_min, ray.t_max), (single.t_min, single.t_max));
                }
            }
        }
        let mut orthographic = camera();
        orthographic.projection = Projection::Orthographic { half_width: 2.0 };
        assert!(orthographic.centre_rays_4x2(0, 0, 8, 8).is_none());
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
        let c = camera();
        assert!(c
            .clone()
            .with_projection(Projection::Orthographic { half_width: 0.0 })
            .is_err());
        assert!(c
            .with_projection(Projection::ThinLens {
                aperture_radius: 0.1,
                focus_distance: f32::NAN
            })
            .is_err());
    }

    #[test]
    fn orthographic_rays_are_parallel_and_span_the_view_width() {
        let c = camera()
            .with_projection(Projection::Orthographic { half_width: 2.0 })
            .unwrap();
        let (w, h) = (200, 100);
        for (x, y) in [(0.0, 0.0), (100.0, 50.0), (200.0, 100.0), (37.5, 81.25)] {
            let r = c.ray(x, y, w, h);
            assert!(
                (r.direction - -Vec3::Z).length() < 1e-6,
                "parallel to the view"
            );
            // The origin lies on the plane through the eye, at the image position scaled to 4 x 2.
            let expected = Vec3::new(x / 200.0 * 4.0 - 2.0, 1.0 - y / 100.0 * 2.0, 5.0);
            assert!(
                (r.origin - expected).length() < 1e-5,
                "{} vs {expected}",
                r.origin
            );
        }
    }

    #[test]
    fn panorama_directions_at_known_pixels() {
        let c = camera().with_projection(Projection::Panorama).unwrap();
        let (w, h) = (360, 180);
        let at = |x: f32, y: f32| c.ray(x, y, w, h).direction;
        let close = |a: Vec3, b: Vec3| (a - b).length() < 1e-5;
        // Centre: forward (-z); a quarter turn right: `right` (+x); left: -x; half a turn: +z.
        assert!(close(at(180.0, 90.0), -Vec3::Z));
        assert!(close(at(270.0, 90.0), Vec3::X));
        assert!(close(at(90.0, 90.0), -Vec3::X));
        assert!(close(at(0.0, 90.0), Vec3::Z) && close(at(360.0, 90.0), Vec3::Z));
        // Top row straight up, bottom row straight down, 45 degrees up halfway.
        assert!(close(at(123.0, 0.0), Vec3::Y));
        assert!(close(at(17.0, 180.0), -Vec3::Y));
        assert!(close(
            at(180.0, 45.0),
            Vec3::new(0.0, 1.0, -1.0).normalize()
        ));
    }

    #[test]
    fn thin_lens_rays_of_one_pixel_meet_on_the_focus_plane() {
        let focus_distance = 3.0;
        let c = camera()
            .with_projection(Projection::ThinLens {
                aperture_radius: 0.5,
                focus_distance,
            })
            .unwrap();
        let (x, y) = (70.25, 20.5);
        // Where the pinhole ray through the pixel meets the plane z = 5 - 3.
        let pinhole = c.ray(x, y, 100, 100);
        let t = focus_distance / -pinhole.direction.z;
        let focus = pinhole.origin + pinhole.direction * t;
        for (u, v) in [(0.0, 0.0), (0.99, 0.1), (0.3, 0.8), (0.5, 0.5)] {
            let r = c.ray_through_lens(x, y, 100, 100, Vec2::new(u, v));
            // The origin lies on the lens disc in the plane through the eye.
            assert!((r.origin.z - 5.0).abs() < 1e-6);
            assert!(r.origin.truncate().length() <= 0.5 + 1e-6);
            let s = (r.origin.z - 2.0) / -r.direction.z;
            let reached = r.origin + r.direction * s;
            assert!((reached - focus).length() < 1e-4, "{reached} vs {focus}");
        }
        // Different lens points give different origins.
        let a = c
            .ray_through_lens(x, y, 100, 100, Vec2::new(0.1, 0.1))
            .origin;
        let b = c
            .ray_through_lens(x, y, 100, 100, Vec2::new(0.9, 0.9))
            .origin;
        assert!((a - b).length() > 0.3);
    }

    #[test]
    fn concentric_map_stays_in_the_disc_and_reaches_its_rim() {
        for i in 0..=20 {
            for j in 0..=20 {
                let p = concentric_disc(Vec2::new(i as f32 / 20.0, j as f32 / 20.0));
                assert!(p.length() <= 1.0 + 1e-6);
            }
        }
        assert!((concentric_disc(Vec2::new(1.0, 0.5)) - Vec2::X).length() < 1e-6);
        assert!((concentric_disc(Vec2::new(0.5, 1.0)) - Vec2::Y).length() < 1e-6);
        assert!((concentric_disc(Vec2::new(1.0, 1.0)).length() - 1.0).abs() < 1e-6);
        assert_eq!(concentric_disc(Vec2::splat(0.5)), Vec2::ZERO);
    }
}
