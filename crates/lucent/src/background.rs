//! What rays that hit nothing see, and what the air between does to what they hit.
//!
//! The backdrop is seen by every ray that leaves the scene: eye rays and reflected or refracted
//! ones alike. Scene syntax (under `image:`, see docs/scene-format.md):
//! - `background: [r, g, b]`: one colour (the scene's `background`).
//! - `background: { sky: { zenith, horizon, nadir, up } }`: a vertical gradient, linear in the
//!   sine of the elevation above the plane perpendicular to `up`, from the horizon colour to the
//!   zenith colour above and to the nadir colour below.
//! - `background: { environment: { file, up, front, intensity } }`: an equirectangular (latitude-
//!   longitude) image, Radiance HDR or OpenEXR, linear. Its centre column looks along `front`,
//!   its right half towards front x up, its top row along `up`; bilinear lookup, wrapping around.
//!
//! Fog (`fog: { exponential: { color, distance } }` or `fog: { linear: { color, start, end } }`)
//! blends the radiance of every hit at distance t towards the fog colour: exponential keeps the
//! fraction exp(-t / distance) (POV-Ray's fog), linear depth cueing (VMD's) keeps
//! (end - t) / (end - start), clamped to [0, 1]. Rays that hit nothing see the backdrop unfogged.

use glam::Vec3;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The backdrop; `Uniform` is the scene's `background` colour.
#[derive(Clone, Debug, Default)]
pub enum Backdrop {
    #[default]
    Uniform,
    Sky(Sky),
    Environment(Arc<EnvironmentMap>),
}

/// A vertical gradient sky.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    pub zenith: Vec3,
    pub horizon: Vec3,
    pub nadir: Vec3,
    /// Unit vector towards the zenith.
    pub up: Vec3,
}

impl Sky {
    #[inline]
    pub fn radiance(&self, direction: Vec3) -> Vec3 {
        let elevation = direction.dot(self.up).clamp(-1.0, 1.0);
        if elevation >= 0.0 {
            self.horizon.lerp(self.zenith, elevation)
        } else {
            self.horizon.lerp(self.nadir, -elevation)
        }
    }
}

/// An equirectangular environment image with its orientation.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    pub width: u32,
    pub height: u32,
    /// Linear RGB, row 0 at the top (towards `up`).
    pub pixels: Vec<Vec3>,
    pub up: Vec3,
    pub front: Vec3,
    /// front x up: where the image's right half looks.
    pub right: Vec3,
    pub intensity: f32,
}

#[derive(Debug, thiserror::Error)]
pub enum EnvironmentError {
    #[error("{path}: {message}")]
    Read { path: PathBuf, message: String },
    #[error("{path}: unsupported environment image format: expected .hdr or .exr")]
    Format { path: PathBuf },
    #[error("the environment's `up` and `front` must not be parallel")]
    Parallel,
}

impl EnvironmentMap {
    /// `up` and `front` need not be unit or perpendicular: `front` is made perpendicular to `up`.
    pub fn new(
        width: u32,
        height: u32,
        pixels: Vec<Vec3>,
        up: Vec3,
        front: Vec3,
        intensity: f32,
    ) -> Result<EnvironmentMap, EnvironmentError> {
        let up = up.try_normalize().ok_or(EnvironmentError::Parallel)?;
        let front = (front - up * front.dot(up))
            .try_normalize()
            .ok_or(EnvironmentError::Parallel)?;
        Ok(EnvironmentMap {
            width,
            height,
            pixels,
            up,
            front,
            right: front.cross(up),
            intensity,
        })
    }

    /// Reads a Radiance .hdr or OpenEXR file.
    pub fn read(
        path: &Path,
        up: Vec3,
        front: Vec3,
        intensity: f32,
    ) -> Result<EnvironmentMap, EnvironmentError> {
        let (width, height, pixels) = read_linear_image(path)?;
        EnvironmentMap::new(width, height, pixels, up, front, intensity)
    }

    /// Continuous image coordinates (u, v) in [0, 1] for a unit direction: u = 0.5 along
    /// `front`, increasing towards `right`; v = 0 along `up`.
    #[inline]
    pub fn uv(&self, direction: Vec3) -> (f32, f32) {
        let x = direction.dot(self.right);
        let z = direction.dot(self.front);
        let y = direction.dot(self.up).clamp(-1.0, 1.0);
        let u = 0.5 + x.atan2(z) * (0.5 / std::f32::consts::PI);
        let v = y.acos() * (1.0 / std::f32::consts::PI);
        (u, v)
    }

    /// Bilinear lookup, wrapping in longitude and clamped in latitude.
    #[inline]
    pub fn radiance(&self, direction: Vec3) -> Vec3 {
        let (u, v) = self.uv(direction);
        let (w, h) = (self.width as i64, self.height as i64);
        let fx = u * w as f32 - 0.5;
        let fy = (v * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let texel = |x: i64, y: i64| {
            let x = x.rem_euclid(w) as usize;
            let y = y.clamp(0, h - 1) as usize;
            self.pixels[y * w as usize + x]
        };
        let top = texel(x0, y0).lerp(texel(x0 + 1, y0), tx);
        let bottom = texel(x0, y0 + 1).lerp(texel(x0 + 1, y0 + 1), tx);
        top.lerp(bottom, ty) * self.intensity
    }
}

/// Reads a linear RGB image (.hdr or .exr), row 0 first.
pub fn read_linear_image(path: &Path) -> Result<(u32, u32, Vec<Vec3>), EnvironmentError> {
    crate::dependencies::note(path);
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let read_error = |message: String| EnvironmentError::Read {
        path: path.to_path_buf(),
        message,
    };
    let (width, height, pixels) = match extension.as_str() {
        "hdr" => {
            let image = ::image::ImageReader::open(path)
                .map_err(|e| read_error(e.to_string()))?
                .with_guessed_format()
                .map_err(|e| read_error(e.to_string()))?
                .decode()
                .map_err(|e| read_error(e.to_string()))?
                .into_rgb32f();
            let (width, height) = image.dimensions();
            let pixels = image
                .pixels()
                .map(|p| Vec3::new(p[0], p[1], p[2]))
                .collect();
            (width, height, pixels)
        }
        "exr" => {
            use exr::prelude::*;
            let image = read_first_rgba_layer_from_file(
                path,
                |resolution, _| {
                    (
                        resolution.width(),
                        vec![Vec3::ZERO; resolution.width() * resolution.height()],
                    )
                },
                |(width, pixels), position, (r, g, b, _a): (f32, f32, f32, f32)| {
                    pixels[position.y() * *width + position.x()] = Vec3::new(r, g, b);
                },
            )
            .map_err(|e| read_error(e.to_string()))?;
            let size = image.layer_data.size;
            let (_, pixels) = image.layer_data.channel_data.pixels;
            (size.width() as u32, size.height() as u32, pixels)
        }
        _ => {
            return Err(EnvironmentError::Format {
                path: path.to_path_buf(),
            })
        }
    };
    if width == 0 || height == 0 {
        return Err(read_error("the image is empty".into()));
    }
    if pixels.iter().any(|p: &Vec3| !p.is_finite()) {
        return Err(read_error(
            "the image holds values that are not finite".into(),
        ));
    }
    Ok((width, height, pixels))
}

/// Fog between the eye and what a ray hits.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Fog {
    #[default]
    None,
    /// Keeps exp(-t / distance) of the radiance.
    Exponential { color: Vec3, distance: f32 },
    /// VMD-style linear depth cueing: full radiance before `start`, fog colour after `end`.
    Linear { color: Vec3, start: f32, end: f32 },
}

impl Fog {
    /// The radiance `color` of a hit at distance `t` as seen through the fog.
    #[inline]
    pub fn apply(&self, color: Vec3, t: f32) -> Vec3 {
        match *self {
            Fog::None => color,
            Fog::Exponential {
                color: fog,
                distance,
            } => fog.lerp(color, (-t / distance).exp()),
            Fog::Linear {
                color: fog,
                start,
                end,
            } => fog.lerp(color, ((end - t) / (end - start)).clamp(0.0, 1.0)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 x 2 map whose texels are all different.
    fn map() -> EnvironmentMap {
        let pixels = (0..8).map(|i| Vec3::splat(i as f32)).collect();
        EnvironmentMap::new(4, 2, pixels, Vec3::Z, Vec3::X, 1.0).unwrap()
    }

    #[test]
    fn environment_lookup_at_known_directions() {
        let m = map();
        assert_eq!(m.right, -Vec3::Y, "front x up");
        let close =
            |a: (f32, f32), b: (f32, f32)| (a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6;
        assert!(close(m.uv(Vec3::X), (0.5, 0.5)));
        assert!(close(m.uv(-Vec3::Y), (0.75, 0.5)));
        assert!(close(m.uv(Vec3::Y), (0.25, 0.5)));
        assert!(close(m.uv(Vec3::Z), (m.uv(Vec3::Z).0, 0.0)));
        assert!(close(m.uv(-Vec3::Z), (m.uv(-Vec3::Z).0, 1.0)));
        // At a texel centre the lookup returns that texel: texel (2, 0) is at u = 5/8, v = 1/4,
        // i.e. longitude 45 degrees towards right, elevation 45 degrees.
        let d = (Vec3::X + -Vec3::Y).normalize() * (0.5f32).sqrt() + Vec3::Z * (0.5f32).sqrt();
        assert!((m.radiance(d.normalize()) - Vec3::splat(2.0)).length() < 1e-4);
        // Texel (1, 1): longitude -45 degrees, elevation -45 degrees.
        let d = (Vec3::X + Vec3::Y).normalize() * (0.5f32).sqrt() - Vec3::Z * (0.5f32).sqrt();
        assert!((m.radiance(d.normalize()) - Vec3::splat(5.0)).length() < 1e-4);
        // Halfway between texels (1, 0) and (2, 0), straight ahead at elevation 45: their mean.
        let d = (Vec3::X + Vec3::Z).normalize();
        assert!((m.radiance(d) - Vec3::splat(1.5)).length() < 1e-4);
        // Behind: between texel 3 and texel 0 across the seam.
        let d = (-Vec3::X + Vec3::Z).normalize();
        assert!((m.radiance(d) - Vec3::splat(1.5)).length() < 1e-4);
    }

    #[test]
    fn sky_gradient_is_linear_in_elevation() {
        let sky = Sky {
            zenith: Vec3::new(0.0, 0.0, 1.0),
            horizon: Vec3::ONE,
            nadir: Vec3::ZERO,
            up: Vec3::Z,
        };
        assert_eq!(sky.radiance(Vec3::Z), sky.zenith);
        assert_eq!(sky.radiance(Vec3::X), sky.horizon);
        assert_eq!(sky.radiance(-Vec3::Z), sky.nadir);
        let d = Vec3::new(0.0, 0.8, 0.6);
        assert!((sky.radiance(d) - Vec3::new(0.4, 0.4, 1.0)).length() < 1e-6);
    }

    #[test]
    fn fog_blends_towards_its_colour_with_distance() {
        let grey = Vec3::splat(0.5);
        let exponential = Fog::Exponential {
            color: grey,
            distance: 2.0,
        };
        let at_two = exponential.apply(Vec3::ONE, 2.0);
        let kept = (-1.0f32).exp();
        assert!((at_two - Vec3::splat(0.5 + 0.5 * kept)).length() < 1e-6);
        assert_eq!(exponential.apply(Vec3::ONE, 0.0), Vec3::ONE);
        let linear = Fog::Linear {
            color: Vec3::ZERO,
            start: 1.0,
            end: 3.0,
        };
        assert_eq!(linear.apply(Vec3::ONE, 0.5), Vec3::ONE);
        assert_eq!(linear.apply(Vec3::ONE, 2.5), Vec3::splat(0.25));
        assert_eq!(linear.apply(Vec3::ONE, 10.0), Vec3::ZERO);
        assert_eq!(Fog::None.apply(grey, 1e9), grey);
    }

    #[test]
    fn parallel_frames_and_bad_files_are_errors() {
        assert!(EnvironmentMap::new(1, 1, vec![Vec3::ONE], Vec3::Z, Vec3::Z * 2.0, 1.0).is_err());
        assert!(read_linear_image(Path::new("missing.hdr")).is_err());
        assert!(matches!(
            read_linear_image(Path::new("x.png")),
            Err(EnvironmentError::Format { .. })
        ));
    }
}
