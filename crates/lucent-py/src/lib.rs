//! lucent's Python module (`import lucent`): scenes loaded from files or built from dicts in the
//! native format's structure, geometry added in bulk from numpy arrays, and renders returned as
//! numpy arrays. Everything that draws is the `lucent` crate, through its front door
//! (`lucent::render`: `Overrides`, `Prepared`, `render`); this crate only converts.
//!
//! ```python
//! scene = lucent.Scene.from_dict({"camera": {"position": [0, -5, 1], "look_at": [0, 0, 0]}})
//! scene.add_spheres(positions, radii=0.1, colors=colors)
//! image = scene.render(width=640, height=480, spp=4)   # float32, H x W x 3, linear
//! ```
//!
//! Here: the module and its scene functions. The `Scene` class is in [`scene`] (its geometry's
//! states in [`geometry`], shapes and materials from arrays in [`shapes`] and [`materials`], the
//! render loop in [`render`]), image files in [`images`], numpy conversion in [`arrays`], option
//! keywords in [`settings`], dicts as YAML in [`dict`], exceptions in [`errors`].

mod arrays;
mod dict;
mod errors;
mod geometry;
mod images;
mod materials;
mod render;
mod scene;
mod settings;
mod shapes;
mod source;

use errors::SceneError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use scene::Scene;
use source::Source;
use std::path::PathBuf;

/// Loads a scene file: native `.yaml`, `.yml`, `.json`, or NFF `.nff` / `.nff.gz`. Errors raise
/// `SceneError` with the file, line and column.
/// `frame` takes an animated scene's keyframed values at that frame's time (frame / fps).
#[pyfunction]
#[pyo3(signature = (path, frame=None))]
fn load(py: Python<'_>, path: PathBuf, frame: Option<u64>) -> PyResult<Scene> {
    Scene::from_source(py, Source::File(path), frame)
}

/// Builds a scene again from what `Scene._recipe()` gave: its source, then its `add_*` calls in
/// order (the unpickling side of `Scene.__reduce__`). `frame` overrides the recorded frame.
#[pyfunction]
#[pyo3(signature = (source, calls, frame=None))]
fn _rebuild(
    py: Python<'_>,
    source: &Bound<'_, PyTuple>,
    calls: &Bound<'_, PyList>,
    frame: Option<u64>,
) -> PyResult<Py<Scene>> {
    let (source, recorded_frame): (Source, Option<u64>) = (
        Source::from_tuple(&source.get_slice(0, source.len().saturating_sub(1)))?,
        source.get_item(source.len().saturating_sub(1))?.extract()?,
    );
    let scene = Py::new(
        py,
        Scene::from_source(py, source, frame.or(recorded_frame))?,
    )?;
    for call in calls.iter() {
        let (method, kwargs): (String, Bound<'_, PyDict>) = call.extract()?;
        scene
            .bind(py)
            .call_method(method.as_str(), (), Some(&kwargs))?;
    }
    Ok(scene)
}

/// The version of the lucent crate.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _lucent(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SceneError", m.py().get_type::<SceneError>())?;
    m.add_class::<Scene>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(images::write_image, m)?)?;
    m.add_function(wrap_pyfunction!(images::encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(images::read_image, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(_rebuild, m)?)?;
    m.add_function(wrap_pyfunction!(images::_write_image_output, m)?)?;
    Ok(())
}
