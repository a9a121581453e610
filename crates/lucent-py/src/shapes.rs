//! Shapes from numpy arrays, checked row by row: spheres (centres and radii), cylinders (ends
//! and radii, capped or open) and triangle meshes (vertices, faces, optional normals), for
//! `Scene.add_spheres`, `add_cylinders` and `add_mesh`.

use crate::arrays::{self, Floats};
use lucent::shape::{Cone, Shape, Sphere, TriangleMesh};
use lucent::Vec3;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The message for a radius that is not a positive number.
fn bad_radius(i: usize, r: f32) -> PyErr {
    PyValueError::new_err(format!("radii[{i}] is {r}, expected a positive number"))
}

/// Spheres at `positions` (N, 3) with `radii` (N,) or one number.
pub fn spheres(positions: &Bound<'_, PyAny>, radii: &Bound<'_, PyAny>) -> PyResult<Vec<Shape>> {
    let positions = Floats::read(positions, "positions")?;
    let count = positions.points("positions")?;
    let radii = Floats::read(radii, "radii")?;
    let radius = radii.per_item(count, "radii")?;
    if let Some(bad) = (0..count).find(|&i| !(radius(i) > 0.0 && radius(i).is_finite())) {
        return Err(bad_radius(bad, radius(bad)));
    }
    Ok(positions
        .values
        .chunks_exact(3)
        .enumerate()
        .map(|(i, p)| Shape::Sphere(Sphere::new(Vec3::new(p[0], p[1], p[2]), radius(i))))
        .collect())
}

/// Cylinders from `start` (N, 3) to `end` (N, 3) with `radii` (N,) or one number; `capped`
/// closes their ends.
pub fn cylinders(
    start: &Bound<'_, PyAny>,
    end: &Bound<'_, PyAny>,
    radii: &Bound<'_, PyAny>,
    capped: bool,
) -> PyResult<Vec<Shape>> {
    let start = Floats::read(start, "start")?;
    let count = start.points("start")?;
    let end = Floats::read(end, "end")?;
    if end.points("end")? != count {
        return Err(PyValueError::new_err(format!(
            "end has {} rows but start has {count}",
            end.shape[0]
        )));
    }
    let radii = Floats::read(radii, "radii")?;
    let radius = radii.per_item(count, "radii")?;
    let mut cylinders = Vec::with_capacity(count);
    for i in 0..count {
        let a = Vec3::from_slice(&start.values[3 * i..3 * i + 3]);
        let b = Vec3::from_slice(&end.values[3 * i..3 * i + 3]);
        let r = radius(i);
        if !(r > 0.0 && r.is_finite()) {
            return Err(bad_radius(i, r));
        }
        let cone = if capped {
            Cone::capped(a, r, b, r)
        } else {
            Cone::new(a, r, b, r)
        };
        let cone = cone.ok_or_else(|| {
            PyValueError::new_err(format!(
                "cylinder {i} has the same start and end {a}: it has no axis"
            ))
        })?;
        cylinders.push(Shape::Cone(cone));
    }
    Ok(cylinders)
}

/// The triangles of a mesh: `vertices` (V, 3), `faces` (F, 3) vertex indices from 0, optional
/// per-vertex `normals` (V, 3); `smooth` interpolates normals (computed from the faces when not
/// given), else each triangle is flat. Triangles with no area are skipped.
pub fn mesh(
    vertices: &Bound<'_, PyAny>,
    faces: &Bound<'_, PyAny>,
    normals: Option<&Bound<'_, PyAny>>,
    smooth: bool,
) -> PyResult<Vec<Shape>> {
    let vertices = Floats::read(vertices, "vertices")?;
    vertices.points("vertices")?;
    let positions: Vec<Vec3> = vertices
        .values
        .chunks_exact(3)
        .map(Vec3::from_slice)
        .collect();
    let normals: Vec<Vec3> = match normals.filter(|n| !n.is_none()) {
        Some(n) => {
            let n = Floats::read(n, "normals")?;
            n.points("normals")?;
            n.values.chunks_exact(3).map(Vec3::from_slice).collect()
        }
        None => Vec::new(),
    };
    let triangles = arrays::faces(faces, positions.len())?;
    let mesh = TriangleMesh::new(positions, normals, Vec::new(), triangles)
        .map_err(|e| PyValueError::new_err(format!("invalid mesh: {e}")))?;
    let (built, _skipped) = mesh.triangles(&glam::Affine3A::IDENTITY, smooth);
    Ok(built.into_iter().map(Shape::Triangle).collect())
}
