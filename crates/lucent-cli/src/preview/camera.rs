//! The preview's camera: a view (position, look_at, up, fov) that the mouse orbits, pans and
//! zooms around `look_at`, made from the file's camera, turned back into a library camera, and
//! written as the YAML `camera:` line that renders the same view with `lucent render`.

use lucent::camera::{Camera, Projection};
use lucent::geometry::Aabb;
use lucent::Vec3;

/// A perspective view as the scene format writes it; `fov` in degrees between the image edges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub position: Vec3,
    pub look_at: Vec3,
    pub up: Vec3,
    pub fov: f32,
}

/// The steepest an orbit goes towards `up`: never quite over the pole, where `up` and the view
/// direction would be parallel.
const MAX_ELEVATION: f32 = 89.0 * std::f32::consts::PI / 180.0;

impl View {
    /// The view of a camera; `look_at` is where the view direction passes the centre of
    /// `bounds` (the file's own `look_at` is not kept in the scene), or one unit ahead.
    pub fn of_camera(camera: &Camera, bounds: Aabb) -> View {
        let distance = if bounds.is_empty() || !bounds.is_finite() {
            1.0
        } else {
            (bounds.center() - camera.position).dot(camera.forward)
        };
        let distance = if distance > 1e-3 { distance } else { 1.0 };
        View {
            position: camera.position,
            look_at: camera.position + camera.forward * distance,
            up: camera.up,
            fov: (2.0 * camera.half_width.atan()).to_degrees(),
        }
    }

    /// The library's pinhole camera for this view, as the scene format makes it.
    pub fn camera(&self) -> Result<Camera, String> {
        Camera::look_at(self.position, self.look_at, self.up, self.fov)
            .and_then(|c| c.with_projection(Projection::Perspective))
            .map_err(|e| format!("the preview's camera: {e}"))
    }

    /// Turns the view around `look_at`: `yaw` about `up`, `pitch` towards it (radians), the
    /// elevation kept short of the poles.
    pub fn orbit(&self, yaw: f32, pitch: f32) -> View {
        let up = self.up.normalize_or_zero();
        let offset = self.position - self.look_at;
        let distance = offset.length();
        if distance == 0.0 || up == Vec3::ZERO {
            return *self;
        }
        let direction = offset / distance;
        let elevation = direction.dot(up).clamp(-1.0, 1.0).asin();
        let target = (elevation + pitch).clamp(-MAX_ELEVATION, MAX_ELEVATION);
        let flat = (direction - up * direction.dot(up)).normalize_or_zero();
        if flat == Vec3::ZERO {
            return *self;
        }
        let side = up.cross(flat);
        let (sin_yaw, cos_yaw) = yaw.sin_cos();
        let turned = flat * cos_yaw + side * sin_yaw;
        let direction = turned * target.cos() + up * target.sin();
        View {
            position: self.look_at + direction * distance,
            ..*self
        }
    }

    /// Moves position and look_at together across the view: `dx`, `dy` in image widths
    /// (positive: the scene follows the mouse right and down).
    pub fn pan(&self, dx: f32, dy: f32) -> View {
        let Ok(camera) = self.camera() else {
            return *self;
        };
        let distance = (self.look_at - self.position).length();
        let width_at_target = 2.0 * distance * camera.half_width;
        let shift = (camera.right * -dx + camera.up * dy) * width_at_target;
        View {
            position: self.position + shift,
            look_at: self.look_at + shift,
            ..*self
        }
    }

    /// Moves towards look_at: the distance is multiplied by `factor` (below 1 comes closer).
    pub fn zoom(&self, factor: f32) -> View {
        if !(factor.is_finite() && factor > 0.0) {
            return *self;
        }
        let offset = (self.position - self.look_at) * factor;
        if offset.length() < 1e-4 {
            return *self;
        }
        View {
            position: self.look_at + offset,
            ..*self
        }
    }

    /// The YAML line to paste into the scene file. f32's Display is the shortest text that
    /// reads back as the same number, so the file's camera is this one bit for bit.
    pub fn yaml_line(&self) -> String {
        let v = |p: Vec3| format!("[{}, {}, {}]", p.x, p.y, p.z);
        format!(
            "camera: {{ position: {}, look_at: {}, up: {}, fov: {} }}",
            v(self.position),
            v(self.look_at),
            v(self.up),
            self.fov
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view() -> View {
        View {
            position: Vec3::new(0.0, -6.0, 2.0),
            look_at: Vec3::new(0.0, 0.0, 0.5),
            up: Vec3::Z,
            fov: 40.0,
        }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-4
    }

    #[test]
    fn orbit_keeps_the_distance_to_look_at_and_a_quarter_turn_moves_to_the_side() {
        let v = view();
        let distance = (v.position - v.look_at).length();
        let turned = v.orbit(std::f32::consts::FRAC_PI_2, 0.0);
        assert!(((turned.position - v.look_at).length() - distance).abs() < 1e-4);
        // Yawing a quarter turn about +z takes a camera at -y (seen from +z) to +x.
        assert!(turned.position.x > 5.0 && turned.position.y.abs() < 1e-3);
        assert!((turned.position.z - v.position.z).abs() < 1e-4);
    }

    #[test]
    fn orbit_stops_short_of_the_pole() {
        let top = view().orbit(0.0, 10.0);
        let direction = (top.position - top.look_at).normalize();
        assert!(direction.dot(Vec3::Z) < 1.0);
        assert!(top.camera().is_ok());
    }

    #[test]
    fn pan_moves_both_points_by_the_same_shift_across_the_view() {
        let v = view();
        let moved = v.pan(0.5, 0.0);
        let shift = moved.position - v.position;
        assert!(close(shift, moved.look_at - v.look_at));
        // The camera looks along +y: dragging right moves the camera towards -x, by half the
        // image's width at look_at (2 d tan(fov / 2) / 2).
        let d = (v.look_at - v.position).length();
        let expected = d * (20.0f32).to_radians().tan();
        assert!((shift.x + expected).abs() < 1e-3, "{shift}");
    }

    #[test]
    fn zoom_scales_the_distance() {
        let v = view();
        let near = v.zoom(0.5);
        let (d0, d1) = (
            (v.position - v.look_at).length(),
            (near.position - near.look_at).length(),
        );
        assert!((d1 - d0 / 2.0).abs() < 1e-4);
        assert_eq!(v.zoom(f32::NAN), v);
    }

    #[test]
    fn the_view_of_a_camera_gives_that_camera_back() {
        let v = view();
        let camera = v.camera().unwrap();
        let bounds = Aabb::new(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 1.0));
        let back = View::of_camera(&camera, bounds).camera().unwrap();
        assert!(close(back.position, camera.position));
        assert!(close(back.forward, camera.forward));
        assert!(close(back.up, camera.up));
        assert!((back.half_width - camera.half_width).abs() < 1e-5);
    }

    #[test]
    fn the_yaml_line_reads_back_as_the_same_numbers() {
        let v = view().orbit(0.3, 0.2);
        let line = v.yaml_line();
        let numbers: Vec<f32> = line
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
            .filter_map(|t| t.parse().ok())
            .collect();
        let expected = [
            v.position.x,
            v.position.y,
            v.position.z,
            v.look_at.x,
            v.look_at.y,
            v.look_at.z,
            v.up.x,
            v.up.y,
            v.up.z,
            v.fov,
        ];
        assert_eq!(numbers, expected);
    }
}
