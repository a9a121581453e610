//! Image textures: a PNG, JPEG or OpenEXR picture read once per file (shared by `Arc` between
//! every texture that names it) and sampled at (u, v) with bilinear filtering, repeating or
//! clamped at the edges. u runs left to right and v bottom to top, so (0, 0) is the image's
//! lower-left corner and the picture appears upright on a planar projection seen from +z.
//!
//! PNG and JPEG values are sRGB-encoded and decoded to linear by default (`encoding: linear`
//! keeps them as written, for height maps and other data); EXR is linear already.
//!
//! Scene syntax: `{image: {file: wood.png, projection: planar, wrap: repeat}}` as a colour (see
//! docs/scene-format.md, "Image textures").

use glam::{Vec2, Vec3};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum TextureImageError {
    #[error("cannot open texture image {}: {message}", path.display())]
    Open { path: PathBuf, message: String },
    #[error("cannot decode texture image {}: {message}", path.display())]
    Decode { path: PathBuf, message: String },
    #[error("texture image {} is empty (0 pixels)", path.display())]
    Empty { path: PathBuf },
}

/// What happens outside [0, 1]: the image tiles, its edge pixels extend, or it tiles mirrored
/// (every other copy flipped, glTF's MIRRORED_REPEAT); the same on both axes, or one mode per
/// axis (glTF's wrapS and wrapT).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    #[default]
    Repeat,
    Clamp,
    Mirror,
    /// u's mode, v's mode.
    Axes(AxisWrap, AxisWrap),
}

/// The wrap mode of one axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AxisWrap {
    #[default]
    Repeat,
    Clamp,
    Mirror,
}

impl AxisWrap {
    /// A texel index wrapped into 0..size.
    #[inline]
    fn index(self, i: i64, size: i64) -> i64 {
        match self {
            AxisWrap::Repeat => i.rem_euclid(size),
            AxisWrap::Clamp => i.clamp(0, size - 1),
            AxisWrap::Mirror => {
                let m = i.rem_euclid(2 * size);
                if m >= size {
                    2 * size - 1 - m
                } else {
                    m
                }
            }
        }
    }

    /// A coordinate brought near [0, 1] without changing what it samples.
    #[inline]
    fn reduce(self, x: f32) -> f32 {
        match self {
            AxisWrap::Repeat => x - x.floor(),
            AxisWrap::Clamp => x.clamp(-1.0, 2.0),
            AxisWrap::Mirror => x - 2.0 * (0.5 * x).floor(),
        }
    }
}

impl Wrap {
    /// The wrap of modes `u` and `v`, named by one variant when they agree.
    pub fn per_axis(u: AxisWrap, v: AxisWrap) -> Wrap {
        match (u, v) {
            (AxisWrap::Repeat, AxisWrap::Repeat) => Wrap::Repeat,
            (AxisWrap::Clamp, AxisWrap::Clamp) => Wrap::Clamp,
            (AxisWrap::Mirror, AxisWrap::Mirror) => Wrap::Mirror,
            (u, v) => Wrap::Axes(u, v),
        }
    }

    /// The modes of u and v.
    pub fn axes(self) -> (AxisWrap, AxisWrap) {
        match self {
            Wrap::Repeat => (AxisWrap::Repeat, AxisWrap::Repeat),
            Wrap::Clamp => (AxisWrap::Clamp, AxisWrap::Clamp),
            Wrap::Mirror => (AxisWrap::Mirror, AxisWrap::Mirror),
            Wrap::Axes(u, v) => (u, v),
        }
    }
}

/// How stored 8- and 16-bit values map to linear values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Encoding {
    #[default]
    Srgb,
    Linear,
}

/// A decoded picture in linear RGB, rows from the top.
#[derive(Debug, PartialEq)]
pub struct TextureImage {
    pub path: PathBuf,
    width: usize,
    height: usize,
    pixels: Vec<Vec3>,
}

/// The sRGB transfer function inverted: encoded value in [0, 1] to linear.
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

impl TextureImage {
    /// An image from linear pixels, rows from the top; None when empty or the size is wrong.
    pub fn from_pixels(width: usize, height: usize, pixels: Vec<Vec3>) -> Option<TextureImage> {
        (width > 0 && height > 0 && pixels.len() == width * height).then(|| TextureImage {
            path: PathBuf::new(),
            width,
            height,
            pixels,
        })
    }

    /// Reads a PNG, JPEG (by content) or OpenEXR (by the .exr extension) file.
    pub fn load(path: &Path, encoding: Encoding) -> Result<TextureImage, TextureImageError> {
        crate::dependencies::note(path);
        let is_exr = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
        let (width, height, pixels) = if is_exr {
            read_exr(path)?
        } else {
            read_8_or_16_bit(path, encoding)?
        };
        if width == 0 || height == 0 {
            return Err(TextureImageError::Empty {
                path: path.to_owned(),
            });
        }
        Ok(TextureImage {
            path: path.to_owned(),
            width,
            height,
            pixels,
        })
    }

    /// The linear pixels, rows from the top.
    pub fn pixels(&self) -> &[Vec3] {
        &self.pixels
    }

    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    #[inline]
    fn texel(&self, x: i64, y: i64, wrap: Wrap) -> Vec3 {
        let (w, h) = (self.width as i64, self.height as i64);
        let (x, y) = match wrap {
            Wrap::Repeat => (x.rem_euclid(w), y.rem_euclid(h)),
            Wrap::Clamp => (x.clamp(0, w - 1), y.clamp(0, h - 1)),
            other => {
                let (u, v) = other.axes();
                (u.index(x, w), v.index(y, h))
            }
        };
        self.pixels[(y * w + x) as usize]
    }

    /// Bilinear sample at (u, v): texel centres sit at ((i + 1/2) / width, 1 - (j + 1/2) /
    /// height), and values between them are interpolated from the four nearest.
    #[inline]
    pub fn sample(&self, uv: Vec2, wrap: Wrap) -> Vec3 {
        if !uv.is_finite() {
            return Vec3::ZERO;
        }
        // Far-away uvs would lose precision; repeating makes them equivalent to small ones.
        let uv = match wrap {
            Wrap::Repeat => uv - uv.floor(),
            Wrap::Clamp => uv.clamp(Vec2::splat(-1.0), Vec2::splat(2.0)),
            other => {
                let (u, v) = other.axes();
                Vec2::new(u.reduce(uv.x), v.reduce(uv.y))
            }
        };
        let x = uv.x * self.width as f32 - 0.5;
        let y = (1.0 - uv.y) * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (i, j) = (x0 as i64, y0 as i64);
        let top = self.texel(i, j, wrap).lerp(self.texel(i + 1, j, wrap), fx);
        let bottom = self
            .texel(i, j + 1, wrap)
            .lerp(self.texel(i + 1, j + 1, wrap), fx);
        top.lerp(bottom, fy)
    }

    /// Rec. 709 luminance of the bilinear sample.
    #[inline]
    pub fn luminance(&self, uv: Vec2, wrap: Wrap) -> f32 {
        self.sample(uv, wrap).dot(Vec3::new(0.2126, 0.7152, 0.0722))
    }
}

fn read_8_or_16_bit(
    path: &Path,
    encoding: Encoding,
) -> Result<(usize, usize, Vec<Vec3>), TextureImageError> {
    let image = ::image::ImageReader::open(path)
        .and_then(|reader| reader.with_guessed_format())
        .map_err(|e| TextureImageError::Open {
            path: path.to_owned(),
            message: crate::io::io_message(&e),
        })?
        .decode()
        .map_err(|e| TextureImageError::Decode {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
    let rgb = image.to_rgb32f();
    let (width, height) = (rgb.width() as usize, rgb.height() as usize);
    let decode = |v: f32| match encoding {
        Encoding::Srgb => srgb_to_linear(v),
        Encoding::Linear => v,
    };
    let pixels = rgb
        .pixels()
        .map(|p| Vec3::new(decode(p[0]), decode(p[1]), decode(p[2])))
        .collect();
    Ok((width, height, pixels))
}

fn read_exr(path: &Path) -> Result<(usize, usize, Vec<Vec3>), TextureImageError> {
    use exr::prelude::*;
    let image = read_first_rgba_layer_from_file(
        path,
        |resolution, _| {
            (
                resolution.width(),
                vec![Vec3::ZERO; resolution.width() * resolution.height()],
            )
        },
        |(width, pixels): &mut (usize, Vec<Vec3>), position, (r, g, b, _): (f32, f32, f32, f32)| {
            pixels[position.y() * *width + position.x()] = Vec3::new(r, g, b);
        },
    )
    .map_err(|e| match e {
        exr::error::Error::Io(io) => TextureImageError::Open {
            path: path.to_owned(),
            message: crate::io::io_message(&io),
        },
        other => TextureImageError::Decode {
            path: path.to_owned(),
            message: other.to_string(),
        },
    })?;
    let (width, pixels) = image.layer_data.channel_data.pixels;
    let height = pixels.len().checked_div(width).unwrap_or(0);
    // Non-finite texels (a NaN in the file) would poison every sample near them.
    let pixels = pixels
        .into_iter()
        .map(|p| if p.is_finite() { p } else { Vec3::ZERO })
        .collect();
    Ok((width, height, pixels))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_by_two() -> TextureImage {
        // Rows from the top: red green / blue white.
        TextureImage::from_pixels(2, 2, vec![Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE]).unwrap()
    }

    #[test]
    fn texel_centres_return_the_texel() {
        let image = two_by_two();
        let at = |u, v| image.sample(Vec2::new(u, v), Wrap::Clamp);
        assert_eq!(at(0.25, 0.75), Vec3::X); // top left
        assert_eq!(at(0.75, 0.75), Vec3::Y);
        assert_eq!(at(0.25, 0.25), Vec3::Z); // bottom left: v = 0 is the bottom
        assert_eq!(at(0.75, 0.25), Vec3::ONE);
    }

    #[test]
    fn bilinear_midpoint_is_the_average_of_four() {
        let image = two_by_two();
        let mid = image.sample(Vec2::new(0.5, 0.5), Wrap::Clamp);
        assert!((mid - (Vec3::X + Vec3::Y + Vec3::Z + Vec3::ONE) / 4.0).length() < 1e-6);
        // Halfway between the top two texel centres.
        let top = image.sample(Vec2::new(0.5, 0.75), Wrap::Clamp);
        assert!((top - (Vec3::X + Vec3::Y) / 2.0).length() < 1e-6);
    }

    #[test]
    fn repeat_tiles_and_clamp_extends() {
        let image = two_by_two();
        let uv = Vec2::new(0.25, 0.75);
        assert_eq!(
            image.sample(uv + Vec2::new(3.0, -2.0), Wrap::Repeat),
            Vec3::X
        );
        // Far left of the image, clamped: the left column's values.
        assert_eq!(image.sample(Vec2::new(-5.0, 0.75), Wrap::Clamp), Vec3::X);
        // Repeating, u = 0 sits between the last and the first column.
        let seam = image.sample(Vec2::new(0.0, 0.75), Wrap::Repeat);
        assert!((seam - (Vec3::X + Vec3::Y) / 2.0).length() < 1e-6);
    }

    #[test]
    fn mirror_flips_every_other_copy_and_axes_wrap_separately() {
        let image = two_by_two();
        // u in [1, 2) is the image flipped left to right: u = 1.25 reads u = 0.75.
        let m = |u, v| image.sample(Vec2::new(u, v), Wrap::Mirror);
        assert_eq!(m(1.25, 0.75), Vec3::Y);
        assert_eq!(m(1.75, 0.75), Vec3::X);
        assert_eq!(m(2.25, 0.75), Vec3::X, "period 2");
        assert_eq!(m(-0.25, 0.75), Vec3::X, "mirrored about 0");
        assert_eq!(m(0.25, 1.25), Vec3::X, "v mirrors too: v = 1.25 reads 0.75");
        // At the mirror line the two texels either side are the same one: no blend.
        assert_eq!(m(1.0, 0.75), Vec3::Y);
        // Clamp on u, repeat on v.
        let wrap = Wrap::per_axis(AxisWrap::Clamp, AxisWrap::Repeat);
        assert_eq!(wrap, Wrap::Axes(AxisWrap::Clamp, AxisWrap::Repeat));
        assert_eq!(image.sample(Vec2::new(-3.0, 2.75), wrap), Vec3::X);
        assert_eq!(image.sample(Vec2::new(7.0, -0.75), wrap), Vec3::ONE);
        assert_eq!(
            Wrap::per_axis(AxisWrap::Mirror, AxisWrap::Mirror),
            Wrap::Mirror
        );
    }

    #[test]
    fn sampling_is_continuous() {
        let image = two_by_two();
        let step = 1e-4;
        for i in 0..100 {
            let uv = Vec2::new(i as f32 / 37.0, i as f32 / 53.0);
            let a = image.sample(uv, Wrap::Repeat);
            let b = image.sample(uv + Vec2::splat(step), Wrap::Repeat);
            // Each unit of uv crosses 2 texels: slope at most 2 per texel difference of 1.
            assert!((a - b).abs().max_element() <= 4.0 * step + 1e-5);
        }
    }

    #[test]
    fn srgb_decoding_known_values() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        // sRGB 0.5 is linear 0.214 (the standard's table value 0.2140).
        assert!((srgb_to_linear(0.5) - 0.2140).abs() < 1e-4);
    }

    #[test]
    fn missing_and_bad_files_name_the_file() {
        let missing = Path::new("/nonexistent/wood.png");
        let e = TextureImage::load(missing, Encoding::Srgb).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/wood.png"), "{e}");
        let dir = std::env::temp_dir().join(format!("lucent-tex-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.png");
        std::fs::write(&bad, b"not a png").unwrap();
        let e = TextureImage::load(&bad, Encoding::Srgb).unwrap_err();
        assert!(e.to_string().contains("bad.png"), "{e}");
        let bad_exr = dir.join("bad.exr");
        std::fs::write(&bad_exr, b"not an exr").unwrap();
        let e = TextureImage::load(&bad_exr, Encoding::Linear).unwrap_err();
        assert!(e.to_string().contains("bad.exr"), "{e}");
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn png_and_exr_round_trip() {
        let dir = std::env::temp_dir().join(format!("lucent-tex-rt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("two.png");
        let mut buffer = ::image::RgbImage::new(2, 1);
        buffer.put_pixel(0, 0, ::image::Rgb([255, 0, 0]));
        buffer.put_pixel(1, 0, ::image::Rgb([0, 0, 255]));
        buffer.save(&png).unwrap();
        let image = TextureImage::load(&png, Encoding::Srgb).unwrap();
        assert_eq!(image.size(), (2, 1));
        assert_eq!(image.sample(Vec2::new(0.25, 0.5), Wrap::Clamp), Vec3::X);
        let exr = dir.join("two.exr");
        exr::prelude::write_rgb_file(&exr, 2, 1, |x, _| {
            if x == 0 {
                (0.5f32, 2.0f32, 0.0f32)
            } else {
                (0.0, 0.0, 1.0)
            }
        })
        .unwrap();
        // JPEG is lossy: a flat colour survives within a few levels.
        let jpeg = dir.join("flat.jpg");
        ::image::RgbImage::from_pixel(16, 16, ::image::Rgb([128, 64, 200]))
            .save(&jpeg)
            .unwrap();
        let image = TextureImage::load(&jpeg, Encoding::Linear).unwrap();
        let c = image.sample(Vec2::splat(0.5), Wrap::Clamp) * 255.0;
        assert!(
            (c - Vec3::new(128.0, 64.0, 200.0)).abs().max_element() < 4.0,
            "{c}"
        );
        let image = TextureImage::load(&exr, Encoding::Srgb).unwrap();
        assert_eq!(
            image.sample(Vec2::new(0.25, 0.5), Wrap::Clamp),
            Vec3::new(0.5, 2.0, 0.0),
            "EXR is linear: values above 1 survive"
        );
        std::fs::remove_dir_all(dir).ok();
    }
}
