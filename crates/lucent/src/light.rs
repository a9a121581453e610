//! Lights. A point light at a position with a colour (its intensity per channel); no falloff, as
//! in the classic ray tracers and the SPD protocol.

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    Point { position: Vec3, color: Vec3 },
}

impl Light {
    /// Unit direction toward the light, the distance to it, and its intensity at `point`.
    #[inline]
    pub fn illuminate(&self, point: Vec3) -> Option<(Vec3, f32, Vec3)> {
        match self {
            Light::Point { position, color } => {
                let to = *position - point;
                let distance = to.length();
                if !(distance > 0.0) {
                    return None;
                }
                Some((to / distance, distance, *color))
            }
        }
    }
}

/// The SPD protocol's suggestion for n uncoloured lights: each light, and the ambient term, get
/// intensity sqrt(n) / (2 n). With no lights the ambient term alone lights the scene at 0.5.
pub fn spd_intensity(lights: usize) -> f32 {
    if lights == 0 {
        0.5
    } else {
        (lights as f32).sqrt() / (2.0 * lights as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spd_intensity_values() {
        assert_eq!(spd_intensity(1), 0.5);
        assert!((spd_intensity(4) - 0.25).abs() < 1e-7);
        assert!((spd_intensity(3) - 3f32.sqrt() / 6.0).abs() < 1e-7);
    }

    #[test]
    fn point_light_direction_and_distance() {
        let l = Light::Point {
            position: Vec3::new(0.0, 0.0, 2.0),
            color: Vec3::ONE,
        };
        let (d, dist, c) = l.illuminate(Vec3::ZERO).unwrap();
        assert_eq!((d, dist, c), (Vec3::Z, 2.0, Vec3::ONE));
        assert!(l.illuminate(Vec3::new(0.0, 0.0, 2.0)).is_none());
    }
}
