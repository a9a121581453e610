//! Image files from Python: arrays written with the command line's encoders (`write_image`,
//! and `_write_image_output` for the farm's client), PNG bytes in memory (`encode_png`), and
//! PNG or EXR files read back into arrays (`read_image`). Writing goes through the library,
//! which writes atomically.

use crate::arrays::ImageArray;
use crate::settings::parse_output;
use lucent::image::{Format, ImageError, Output};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::path::{Path, PathBuf};

/// Writes an (H, W, 3), (H, W, 4) or (H, W) array with the CLI's encoders.
pub fn write_array(
    path: &Path,
    image: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    output: &Output,
) -> PyResult<()> {
    let format = Format::from_path(path).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let image = ImageArray::read(image, alpha)?;
    let write_error = |e: ImageError| PyRuntimeError::new_err(e.to_string());
    let (width, height) = (image.width, image.height);
    // One channel alone is an EXR channel of its own, not grey.
    if image.channels == 1 && format == Format::Exr && image.alpha.is_none() {
        return lucent::image::write_exr_channel(path, width, height, "Y", &image.values)
            .map_err(write_error);
    }
    let mut output = *output;
    output.alpha |= image.alpha.is_some();
    lucent::image::write_image(
        path,
        width,
        height,
        &image.pixels(),
        image.alpha.as_deref(),
        &output,
    )
    .map_err(write_error)
}

/// Writes an image array with the command line's encoders, chosen by the extension: `.png` (8
/// or 16 bits), `.ppm` or `.exr` (half or float, linear). `image` is (H, W, 3) linear RGB,
/// (H, W, 4) premultiplied RGBA, or (H, W) (one EXR channel `Y`, grey elsewhere); `alpha`
/// (H, W) adds an alpha channel (PNG, EXR). PNG and PPM values go through exposure, tone map and
/// encoding as `lucent render` does them; EXR stays linear.
#[pyfunction]
#[pyo3(signature = (path, image, alpha=None, *, encoding="linear", gamma=None, exposure=0.0, tonemap="clamp", bit_depth=8, exr="float"))]
#[allow(clippy::too_many_arguments)]
pub fn write_image(
    path: PathBuf,
    image: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    encoding: &str,
    gamma: Option<f32>,
    exposure: f32,
    tonemap: &str,
    bit_depth: u8,
    exr: &str,
) -> PyResult<()> {
    let output = parse_output(encoding, gamma, exposure, tonemap, bit_depth, exr)?;
    write_array(&path, image, alpha, &output)
}

/// PNG bytes of an image array (for `Image._repr_png_`), encoded as `write_image` does.
#[pyfunction]
#[pyo3(signature = (image, alpha=None, *, encoding="linear", gamma=None, exposure=0.0, tonemap="clamp", bit_depth=8))]
#[allow(clippy::too_many_arguments)]
pub fn encode_png<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    alpha: Option<&Bound<'py, PyAny>>,
    encoding: &str,
    gamma: Option<f32>,
    exposure: f32,
    tonemap: &str,
    bit_depth: u8,
) -> PyResult<Bound<'py, PyBytes>> {
    let mut output = parse_output(encoding, gamma, exposure, tonemap, bit_depth, "float")?;
    let image = ImageArray::read(image, alpha)?;
    output.alpha |= image.alpha.is_some();
    let bytes = lucent::image::encode(
        Format::Png,
        image.width,
        image.height,
        &image.pixels(),
        image.alpha.as_deref(),
        &output,
    )
    .map_err(PyRuntimeError::new_err)?;
    Ok(PyBytes::new(py, &bytes))
}

/// Reads a PNG (values scaled to 0..1, not decoded) or an EXR (all channels, as stored) into a
/// float32 array: (H, W, C), or (H, W) for a single channel. For checking what was written.
#[pyfunction]
pub fn read_image<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let format = Format::from_path(&path).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let fail = |e: String| PyValueError::new_err(format!("{}: {e}", path.display()));
    let (values, shape) = match format {
        Format::Exr => {
            use exr::prelude::*;
            let image = read()
                .no_deep_data()
                .largest_resolution_level()
                .all_channels()
                .first_valid_layer()
                .all_attributes()
                .from_file(&path)
                .map_err(|e| fail(e.to_string()))?;
            let layer = image.layer_data;
            let (w, h) = (layer.size.width(), layer.size.height());
            // EXR stores channels sorted by name; RGBA files read back in R, G, B, A order.
            let mut channels: Vec<(String, Vec<f32>)> = layer
                .channel_data
                .list
                .iter()
                .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
                .collect();
            let rank = |name: &str| {
                ["R", "G", "B", "A"]
                    .iter()
                    .position(|c| *c == name)
                    .unwrap_or(4)
            };
            channels.sort_by_key(|(name, _)| rank(name));
            let count = channels.len();
            let mut values = Vec::with_capacity(w * h * count);
            for i in 0..w * h {
                values.extend(channels.iter().map(|(_, v)| v[i]));
            }
            let shape = if count == 1 {
                vec![h, w]
            } else {
                vec![h, w, count]
            };
            (values, shape)
        }
        Format::Png => {
            let decoded = image::open(&path).map_err(|e| fail(e.to_string()))?;
            let (w, h) = (decoded.width() as usize, decoded.height() as usize);
            let count = decoded.color().channel_count() as usize;
            let values: Vec<f32> = match decoded.color().bytes_per_pixel() as usize / count {
                2 => decoded
                    .into_rgba16()
                    .pixels()
                    .flat_map(|p| p.0[..count.max(3)].to_vec())
                    .map(|v| v as f32 / 65535.0)
                    .collect(),
                _ => decoded
                    .into_rgba8()
                    .pixels()
                    .flat_map(|p| p.0[..count.max(3)].to_vec())
                    .map(|v| v as f32 / 255.0)
                    .collect(),
            };
            (values, vec![h, w, count.max(3)])
        }
        Format::Ppm => {
            return Err(PyValueError::new_err(
                "read_image reads .png and .exr files",
            ))
        }
    };
    Ok(PyArray1::from_vec(py, values).reshape(shape)?.into_any())
}

/// Writes an image with output settings given as `Scene._output_state()` text.
#[pyfunction]
#[pyo3(signature = (path, image, alpha, state))]
pub fn _write_image_output(
    path: PathBuf,
    image: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    state: &str,
) -> PyResult<()> {
    let output = lucent::partial::output_from_text(state)
        .ok_or_else(|| PyValueError::new_err(format!("not output settings: {state:?}")))?;
    write_array(&path, image, alpha, &output)
}
