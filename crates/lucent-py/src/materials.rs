//! Materials from Python: a spec dict built by the scene loader (so it is validated as a scene
//! file's is), the material an `add_*` call names (None, a name, an index or a dict), and one
//! material per item recoloured from a `colors` array.

use crate::arrays::Floats;
use crate::dict;
use crate::errors::scene_error;
use crate::geometry::Geometry;
use lucent::format;
use lucent::material::Material;
use lucent::Vec3;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::collections::HashMap;
use std::path::Path;

/// A material from a native-format material spec (a dict), validated by the scene loader.
pub fn from_spec(py: Python<'_>, spec: &Bound<'_, PyAny>) -> PyResult<Material> {
    let wrapper = PyDict::new(py);
    let camera = PyDict::new(py);
    camera.set_item("position", vec![0.0, 0.0, 1.0])?;
    camera.set_item("look_at", vec![0.0, 0.0, 0.0])?;
    camera.set_item("up", vec![0.0, 1.0, 0.0])?;
    wrapper.set_item("camera", camera)?;
    let materials = PyDict::new(py);
    materials.set_item("material", spec)?;
    wrapper.set_item("materials", materials)?;
    let text = dict::to_yaml(wrapper.as_any())?;
    let (loaded, names) =
        format::native::load_text_with_material_names(&text, Path::new("<material>"))
            .map_err(|e| scene_error(py, e))?;
    let index = names.get("material").copied().unwrap_or(0) as usize;
    loaded
        .scene
        .materials
        .get(index)
        .cloned()
        .ok_or_else(|| PyRuntimeError::new_err("the material was not built"))
}

/// The material index that `material` (None, a name in `names`, an index or a spec dict)
/// stands for; a dict's material is added to the scene.
pub fn resolve(
    py: Python<'_>,
    geometry: &mut Geometry,
    names: &HashMap<String, u32>,
    material: Option<&Bound<'_, PyAny>>,
) -> PyResult<u32> {
    let Some(material) = material.filter(|m| !m.is_none()) else {
        return Ok(0);
    };
    if let Ok(name) = material.cast::<PyString>() {
        let name = name.to_str()?;
        return names.get(name).copied().ok_or_else(|| {
            let mut names: Vec<&str> = names.keys().map(|s| s.as_str()).collect();
            names.sort_unstable();
            PyValueError::new_err(format!(
                "unknown material `{name}`{}",
                if names.is_empty() {
                    " (the scene defines no materials)".to_string()
                } else {
                    format!(" (the scene has {})", names.join(", "))
                }
            ))
        });
    }
    if material.cast::<PyDict>().is_ok() {
        let built = from_spec(py, material)?;
        return Ok(geometry.editable().add_material(built));
    }
    if let Ok(index) = material.extract::<u32>() {
        let count = geometry.scene().materials.len();
        if (index as usize) < count {
            return Ok(index);
        }
        return Err(PyValueError::new_err(format!(
            "material index {index} is out of range: the scene has {count} materials"
        )));
    }
    Err(PyValueError::new_err(
        "material must be None, a material name, a material index or a dict of material keys",
    ))
}

/// Material per item: `base` alone, or `base` recoloured by each row of `colors`; equal
/// colours share one material.
pub fn per_item(
    geometry: &mut Geometry,
    base: u32,
    colors: Option<&Floats>,
    count: usize,
) -> PyResult<Vec<u32>> {
    let Some(colors) = colors else {
        return Ok(vec![base; count]);
    };
    let rows = colors.rows(3, count, "colors")?;
    let mut by_bits: HashMap<[u32; 3], u32> = HashMap::new();
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let c = rows.get(i);
        if !c.iter().all(|v| v.is_finite() && *v >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "colors[{i}] is {c:?}, expected three numbers >= 0"
            )));
        }
        let key = c.map(f32::to_bits);
        let index = match by_bits.get(&key) {
            Some(&index) => index,
            None => {
                let scene = geometry.editable();
                let mut material = scene.materials[base as usize].clone();
                material.color = Vec3::from_array(c);
                let index = scene.add_material(material);
                by_bits.insert(key, index);
                index
            }
        };
        out.push(index);
    }
    Ok(out)
}
