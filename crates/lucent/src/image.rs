//! Image output: PNG (8-bit), binary PPM and OpenEXR (32-bit float, linear), chosen by the file
//! extension. Writing is atomic: the data goes to a temporary file beside the target, which is
//! renamed over it only once complete, so a failed render never leaves a partial file.

use crate::film::Film;
use glam::Vec3;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("{path}: unsupported output format '{extension}': expected .png, .ppm or .exr")]
    Format { path: PathBuf, extension: String },
    #[error("{path}: {message}")]
    Write { path: PathBuf, message: String },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    Ppm,
    Exr,
}

impl Format {
    pub fn from_path(path: &Path) -> Result<Format, ImageError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match extension.as_str() {
            "png" => Ok(Format::Png),
            "ppm" => Ok(Format::Ppm),
            "exr" => Ok(Format::Exr),
            _ => Err(ImageError::Format {
                path: path.to_path_buf(),
                extension,
            }),
        }
    }
}

/// 8-bit value of a linear channel written as computed (gamma 1, the SPD look), clamped.
#[inline]
pub fn to_byte(value: f32) -> u8 {
    (value.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes with `write` to a temporary file, then renames it to `path` (atomic: a reader or a
/// crash never sees a partial file; no fsync, since durability across power loss is not the goal).
fn atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), ImageError> {
    let temporary = temporary_path(path);
    let result = write(&temporary)
        .and_then(|()| std::fs::rename(&temporary, path).map_err(|e| e.to_string()));
    if let Err(message) = result {
        let _ = std::fs::remove_file(&temporary);
        return Err(ImageError::Write {
            path: path.to_path_buf(),
            message,
        });
    }
    Ok(())
}

fn bytes(pixels: &[Vec3]) -> Vec<u8> {
    pixels
        .iter()
        .flat_map(|p| [to_byte(p.x), to_byte(p.y), to_byte(p.z)])
        .collect()
}

/// 8-bit RGB PNG with fast compression: for renders, writing time matters more than a few
/// percent of file size.
fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), String> {
    use ::image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use ::image::ImageEncoder;
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut writer = std::io::BufWriter::new(file);
    PngEncoder::new_with_quality(&mut writer, CompressionType::Fast, FilterType::Adaptive)
        .write_image(rgb, width, height, ::image::ExtendedColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    writer.into_inner().map(drop).map_err(|e| e.to_string())
}

/// Writes RGB pixels in the format the extension names.
pub fn write_rgb(path: &Path, width: u32, height: u32, pixels: &[Vec3]) -> Result<(), ImageError> {
    let format = Format::from_path(path)?;
    atomically(path, |temporary| match format {
        Format::Png => write_png(temporary, width, height, &bytes(pixels)),
        Format::Ppm => {
            let mut file = std::io::BufWriter::new(
                std::fs::File::create(temporary).map_err(|e| e.to_string())?,
            );
            write!(file, "P6\n{width} {height}\n255\n").map_err(|e| e.to_string())?;
            file.write_all(&bytes(pixels)).map_err(|e| e.to_string())?;
            file.into_inner().map(drop).map_err(|e| e.to_string())
        }
        Format::Exr => {
            let (w, h) = (width as usize, height as usize);
            exr::prelude::write_rgb_file(temporary, w, h, |x, y| {
                let p = pixels[y * w + x];
                (p.x, p.y, p.z)
            })
            .map_err(|e| e.to_string())
        }
    })
}

/// Writes one 32-bit float channel (named `channel`) to an EXR file.
pub fn write_exr_channel(
    path: &Path,
    width: u32,
    height: u32,
    channel: &str,
    values: &[f32],
) -> Result<(), ImageError> {
    use exr::prelude::*;
    atomically(path, |temporary| {
        let channels = AnyChannels::sort(smallvec::smallvec![AnyChannel::new(
            channel,
            FlatSamples::F32(values.to_vec())
        )]);
        let image = Image::from_channels((width as usize, height as usize), channels);
        image.write().to_file(temporary).map_err(|e| e.to_string())
    })
}

/// `OUT` = `dir/stem.ext` gives `dir/stem.<aov>.exr`.
pub fn aov_path(out: &Path, aov: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "lucent".into());
    out.with_file_name(format!("{stem}.{aov}.exr"))
}

/// Writes the film's image and each AOV it recorded.
pub fn write_film(out: &Path, film: &Film) -> Result<Vec<PathBuf>, ImageError> {
    let (w, h) = (film.width, film.height);
    let mut written = Vec::new();
    // Check every name first so nothing is written when one is bad.
    Format::from_path(out)?;
    write_rgb(out, w, h, &film.pixels)?;
    written.push(out.to_path_buf());
    if film.aovs.depth {
        let p = aov_path(out, "depth");
        write_exr_channel(&p, w, h, "Z", &film.depth)?;
        written.push(p);
    }
    if film.aovs.normal {
        let p = aov_path(out, "normal");
        write_rgb(&p, w, h, &film.normal)?;
        written.push(p);
    }
    if film.aovs.albedo {
        let p = aov_path(out, "albedo");
        write_rgb(&p, w, h, &film.albedo)?;
        written.push(p);
    }
    if film.aovs.id {
        let p = aov_path(out, "id");
        write_exr_channel(&p, w, h, "Y", &film.id)?;
        written.push(p);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_conversion_rounds_and_clamps() {
        assert_eq!(to_byte(0.0), 0);
        assert_eq!(to_byte(1.0), 255);
        assert_eq!(to_byte(2.0), 255);
        assert_eq!(to_byte(-1.0), 0);
        assert_eq!(to_byte(0.5), 128);
        assert_eq!(to_byte(f32::NAN), 0);
    }

    #[test]
    fn formats_by_extension_and_aov_names() {
        assert_eq!(Format::from_path(Path::new("a.PNG")).unwrap(), Format::Png);
        assert_eq!(Format::from_path(Path::new("a.exr")).unwrap(), Format::Exr);
        assert!(Format::from_path(Path::new("a.jpg")).is_err());
        assert_eq!(
            aov_path(Path::new("out/x.png"), "depth"),
            PathBuf::from("out/x.depth.exr")
        );
    }

    #[test]
    fn ppm_round_trip_and_no_temporary_left() {
        let dir = std::env::temp_dir().join(format!("lucent-image-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.ppm");
        write_rgb(&path, 2, 1, &[Vec3::new(1.0, 0.0, 0.5), Vec3::ONE]).unwrap();
        let data = std::fs::read(&path).unwrap();
        assert_eq!(&data[..11], b"P6\n2 1\n255\n");
        assert_eq!(&data[11..], &[255, 0, 128, 255, 255, 255]);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        // A bad target directory fails without leaving anything behind.
        assert!(write_rgb(&dir.join("missing/t.png"), 1, 1, &[Vec3::ONE]).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
