//! numpy arrays in and out: any array-like read as float32 ([`Floats`]) and checked for the
//! shape an argument needs (points, rows, one value per item), face indices, an image array
//! read as pixels, and film buffers handed back as arrays.

use lucent::film::Film;
use lucent::Vec3;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A float32 array read from any array-like, C-contiguous.
pub struct Floats {
    pub values: Vec<f32>,
    pub shape: Vec<usize>,
}

/// `count` rows of `width` values, or one row repeated.
pub struct Rows<'a> {
    values: &'a [f32],
    width: usize,
    repeat: bool,
}

impl Rows<'_> {
    pub fn get(&self, i: usize) -> [f32; 3] {
        let start = if self.repeat { 0 } else { i * self.width };
        let mut out = [0.0; 3];
        out[..self.width].copy_from_slice(&self.values[start..start + self.width]);
        out
    }
}

impl Floats {
    pub fn read(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Floats> {
        let py = obj.py();
        let numpy = py.import("numpy")?;
        let converted = numpy
            .call_method1("ascontiguousarray", (obj, numpy.getattr("float32")?))
            .map_err(|e| {
                PyValueError::new_err(format!("{name} must be an array of numbers: {e}"))
            })?;
        let array = converted
            .cast::<PyArrayDyn<f32>>()
            .map_err(|_| PyValueError::new_err(format!("{name} must be an array of numbers")))?;
        let readonly = array.readonly();
        let values = readonly
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?
            .to_vec();
        Ok(Floats {
            values,
            shape: array.shape().to_vec(),
        })
    }

    /// Rows of `width` columns: shape (count, width), or (width,) for one row shared by all.
    pub fn rows(&self, width: usize, count: usize, name: &str) -> PyResult<Rows<'_>> {
        match self.shape.as_slice() {
            [n, w] if *n == count && *w == width => Ok(Rows {
                values: &self.values,
                width,
                repeat: false,
            }),
            [w] if *w == width => Ok(Rows {
                values: &self.values,
                width,
                repeat: true,
            }),
            shape => Err(PyValueError::new_err(format!(
                "{name} has shape {shape:?}, expected ({count}, {width}) or ({width},)"
            ))),
        }
    }

    /// The number of rows of an (N, 3) array of points.
    pub fn points(&self, name: &str) -> PyResult<usize> {
        match self.shape.as_slice() {
            [n, 3] => {
                if let Some(bad) = self.values.iter().position(|v| !v.is_finite()) {
                    return Err(PyValueError::new_err(format!(
                        "{name}[{}] is not finite",
                        bad / 3
                    )));
                }
                Ok(*n)
            }
            shape => Err(PyValueError::new_err(format!(
                "{name} has shape {shape:?}, expected (N, 3)"
            ))),
        }
    }

    /// One value per item: shape (count,) or a scalar.
    pub fn per_item(&self, count: usize, name: &str) -> PyResult<impl Fn(usize) -> f32 + '_> {
        let repeat = match self.shape.as_slice() {
            // numpy.ascontiguousarray makes a scalar a 1-element array.
            [] | [1] => true,
            [n] if *n == count => false,
            shape => {
                return Err(PyValueError::new_err(format!(
                    "{name} has shape {shape:?}, expected ({count},) or a single number"
                )))
            }
        };
        Ok(move |i: usize| self.values[if repeat { 0 } else { i }])
    }
}

/// A film buffer of colours as an (H, W, 3) float32 array.
pub fn image_array<'py>(
    py: Python<'py>,
    film: &Film,
    pixels: &[Vec3],
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f32> = pixels.iter().flat_map(|p| p.to_array()).collect();
    let shape = [film.height as usize, film.width as usize, 3];
    Ok(PyArray1::from_vec(py, flat).reshape(shape)?.into_any())
}

/// A film buffer of one value per pixel as an (H, W) float32 array.
pub fn plane_array<'py>(
    py: Python<'py>,
    film: &Film,
    values: Vec<f32>,
) -> PyResult<Bound<'py, PyAny>> {
    let shape = [film.height as usize, film.width as usize];
    Ok(PyArray1::from_vec(py, values).reshape(shape)?.into_any())
}

/// An (H, W) int32 array of the film's object ids (-1 on the background).
pub fn id_array<'py>(py: Python<'py>, film: &Film) -> PyResult<Bound<'py, PyAny>> {
    let ids: Vec<i32> = film.id.iter().map(|&id| id as i32).collect();
    let shape = [film.height as usize, film.width as usize];
    Ok(PyArray1::from_vec(py, ids).reshape(shape)?.into_any())
}

/// Triangles from an (F, 3) array of vertex indices (from 0; `vertices` is the vertex count,
/// for the message about an index out of range).
pub fn faces(faces: &Bound<'_, PyAny>, vertices: usize) -> PyResult<Vec<[u32; 3]>> {
    let numpy = faces.py().import("numpy")?;
    let indices = numpy
        .call_method1("ascontiguousarray", (faces, numpy.getattr("int64")?))
        .map_err(|e| PyValueError::new_err(format!("faces must be an array of integers: {e}")))?;
    let indices = indices
        .cast::<PyArrayDyn<i64>>()
        .map_err(|_| PyValueError::new_err("faces must be an array of integers"))?;
    let shape = indices.shape().to_vec();
    if !matches!(shape.as_slice(), [_, 3]) {
        return Err(PyValueError::new_err(format!(
            "faces has shape {shape:?}, expected (F, 3)"
        )));
    }
    let readonly = indices.readonly();
    let flat = readonly
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("faces: {e}")))?;
    let mut triangles = Vec::with_capacity(flat.len() / 3);
    for (f, face) in flat.chunks_exact(3).enumerate() {
        let mut corners = [0u32; 3];
        for (corner, &index) in corners.iter_mut().zip(face) {
            *corner = u32::try_from(index).map_err(|_| {
                PyValueError::new_err(format!(
                    "faces[{f}] uses vertex {index}, but indices go from 0 to {}",
                    vertices.saturating_sub(1)
                ))
            })?;
        }
        triangles.push(corners);
    }
    Ok(triangles)
}

/// An image array read for writing: (H, W, 3) linear RGB, (H, W, 4) premultiplied RGBA or
/// (H, W) one channel, with an optional (H, W) alpha array over the RGBA's own.
pub struct ImageArray {
    pub width: u32,
    pub height: u32,
    /// 1, 3 or 4 values per pixel in `values`.
    pub channels: usize,
    pub values: Vec<f32>,
    /// The alpha channel: the RGBA's fourth values, or the `alpha` array.
    pub alpha: Option<Vec<f32>>,
}

impl ImageArray {
    pub fn read(
        image: &Bound<'_, PyAny>,
        alpha: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<ImageArray> {
        let image = Floats::read(image, "image")?;
        let (height, width, channels) = match image.shape.as_slice() {
            [h, w] => (*h, *w, 1),
            [h, w, c] if (1..=4).contains(c) && *c != 2 => (*h, *w, *c),
            shape => {
                return Err(PyValueError::new_err(format!(
                    "image has shape {shape:?}, expected (H, W, 3), (H, W, 4) or (H, W)"
                )))
            }
        };
        if width == 0 || height == 0 || width > u32::MAX as usize || height > u32::MAX as usize {
            return Err(PyValueError::new_err("image must have at least one pixel"));
        }
        let mut alpha_values: Option<Vec<f32>> =
            (channels == 4).then(|| image.values.chunks_exact(4).map(|c| c[3]).collect());
        if let Some(alpha) = alpha.filter(|a| !a.is_none()) {
            let alpha = Floats::read(alpha, "alpha")?;
            if alpha.shape != [height, width] {
                return Err(PyValueError::new_err(format!(
                    "alpha has shape {:?}, expected ({height}, {width})",
                    alpha.shape
                )));
            }
            alpha_values = Some(alpha.values);
        }
        Ok(ImageArray {
            width: width as u32,
            height: height as u32,
            channels,
            values: image.values,
            alpha: alpha_values,
        })
    }

    /// The colour of each pixel (a single channel as grey).
    pub fn pixels(&self) -> Vec<Vec3> {
        self.values
            .chunks_exact(self.channels)
            .map(|c| match self.channels {
                1 => Vec3::splat(c[0]),
                _ => Vec3::new(c[0], c[1], c[2]),
            })
            .collect()
    }
}
