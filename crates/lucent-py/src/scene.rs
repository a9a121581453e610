//! The Python `Scene` class: a scene loaded from a file, a dict or YAML text, geometry added
//! from numpy arrays, rendered to numpy arrays through the library's front door, and rebuilt
//! elsewhere from where it came from and the `add_*` calls since (pickling, the farm).

use crate::arrays::Floats;
use crate::errors::{render_error, scene_error_in_dict};
use crate::geometry::Geometry;
use crate::images::write_array;
use crate::render::{film_arrays, render_film};
use crate::settings::parse_aovs;
use crate::source::{load_source, Source};
use crate::{dict, materials, shapes};
use lucent::film::Film;
use lucent::format::Loaded;
use lucent::render::{Overrides, Part, Region, Settings};
use lucent::shape::Shape;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyList, PyString, PyTuple};
use std::collections::HashMap;
use std::path::PathBuf;

/// A scene: camera, image settings, lights, materials and objects, ready to render. Build one
/// with `lucent.load(path)`, `Scene.from_dict(d)` or `Scene.from_yaml(text)`, then add geometry
/// from arrays with `add_spheres`, `add_cylinders` and `add_mesh`.
#[pyclass(module = "lucent")]
pub struct Scene {
    /// The scene, editable or prepared (its BVH kept from the last render while no geometry is
    /// added).
    geometry: Geometry,
    material_names: HashMap<String, u32>,
    warnings: Vec<String>,
    /// The next object id (the `id` AOV): one past the largest in the scene.
    next_id: u32,
    /// Statistics of the last render.
    report: Option<lucent::stats::RenderReport>,
    /// Where the scene came from and the calls that added to it since, so that it can be built
    /// again elsewhere (pickling; the farm's workers).
    source: Source,
    /// `(method name, keyword arguments)` of each `add_*` call, arguments deep-copied: the
    /// caller may change its arrays afterwards.
    calls: Vec<Py<PyAny>>,
    /// The frame the scene was resolved at (None: a still, which is frame 0's scene).
    frame: Option<u64>,
    /// Frames per second of the scene's animation (24 when it has none).
    fps: f32,
}

impl Scene {
    /// Loads `source` at `frame` with the GIL released; errors raise `SceneError`.
    pub fn from_source(py: Python<'_>, source: Source, frame: Option<u64>) -> PyResult<Scene> {
        Scene::from_source_in_dict(py, source, frame, &[])
    }

    /// As [`Scene::from_source`] for the YAML of a dict, whose `keys` name the dict's places.
    fn from_source_in_dict(
        py: Python<'_>,
        source: Source,
        frame: Option<u64>,
        keys: &[(usize, String)],
    ) -> PyResult<Scene> {
        let (loaded, names, fps) = py
            .detach(|| load_source(&source, frame))
            .map_err(|e| scene_error_in_dict(py, e, keys))?;
        let mut scene = Scene::from_loaded(loaded, names, source.portable());
        scene.frame = frame;
        scene.fps = fps;
        Ok(scene)
    }

    fn from_loaded(loaded: Loaded, material_names: HashMap<String, u32>, source: Source) -> Scene {
        let next_id = loaded
            .scene
            .shape_id
            .iter()
            .max()
            .map_or(0, |&id| id.saturating_add(1));
        Scene {
            geometry: Geometry::Editable(loaded.scene),
            material_names,
            warnings: loaded.warnings.iter().map(|w| w.to_string()).collect(),
            next_id,
            report: None,
            source,
            calls: Vec::new(),
            frame: None,
            fps: 24.0,
        }
    }

    fn scene(&self) -> &lucent::scene::Scene {
        self.geometry.scene()
    }

    /// Records a successful `add_*` call with deep copies of its arguments (None ones left out).
    fn record(
        &mut self,
        py: Python<'_>,
        method: &str,
        arguments: &[(&str, Option<Bound<'_, PyAny>>)],
    ) -> PyResult<()> {
        let deepcopy = py.import("copy")?.getattr("deepcopy")?;
        let kwargs = PyDict::new(py);
        for (name, value) in arguments {
            if let Some(value) = value.as_ref().filter(|v| !v.is_none()) {
                kwargs.set_item(*name, deepcopy.call1((value,))?)?;
            }
        }
        self.calls
            .push((method, kwargs).into_pyobject(py)?.into_any().unbind());
        Ok(())
    }

    /// The material of each of `count` items: `material` (None, a name, an index or a dict),
    /// recoloured by each row of `colors` where given.
    fn item_materials(
        &mut self,
        py: Python<'_>,
        material: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
        name: &str,
        count: usize,
    ) -> PyResult<Vec<u32>> {
        let colors = colors
            .filter(|c| !c.is_none())
            .map(|c| Floats::read(c, name))
            .transpose()?;
        let base = materials::resolve(py, &mut self.geometry, &self.material_names, material)?;
        materials::per_item(&mut self.geometry, base, colors.as_ref(), count)
    }

    /// Adds `shapes` with their materials, each one object of its own (the next ids).
    fn add_objects(&mut self, shapes: Vec<Shape>, materials: Vec<u32>) {
        let first_id = self.next_id;
        let count = shapes.len() as u32;
        let scene = self.geometry.editable();
        scene.shapes.extend(shapes);
        scene.shape_material.extend(materials);
        scene.shape_id.extend((0..count).map(|i| first_id + i));
        self.next_id = first_id + count;
    }

    /// The render settings of `overrides` over the scene's own.
    fn settings(&self, overrides: &Overrides) -> PyResult<Settings> {
        overrides.settings(self.scene()).map_err(render_error)
    }

    /// Renders `region` (x0, y0, x1, y1; None: the whole image), building the BVH first when
    /// geometry was added since the last render. The film is the region's size.
    fn render_film(
        &mut self,
        py: Python<'_>,
        settings: &Settings,
        progress: Option<&Bound<'_, PyAny>>,
        region: Option<(u32, u32, u32, u32)>,
    ) -> PyResult<Film> {
        let threads = settings.threads;
        let geometry = &mut self.geometry;
        let (prepared, built) = py
            .detach(move || geometry.prepared(threads))
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let mut part = Part::whole(settings);
        if let Some((x0, y0, x1, y1)) = region {
            part.region = Region { x0, y0, x1, y1 };
        }
        let (film, mut report) = render_film(py, prepared, settings, &part, progress)?;
        report.build_seconds = if built { prepared.build_seconds() } else { 0.0 };
        self.report = Some(report);
        Ok(film)
    }
}

#[pymethods]
impl Scene {
    /// A scene from a dict with the structure of the YAML format (`camera`, `image`, `lights`,
    /// `materials`, `objects`, ...), validated as a scene file is. Relative paths (meshes,
    /// textures, includes) are taken from `base_dir`, else the current directory. Errors raise
    /// `SceneError`, naming the line of the dict written out as YAML (the file `<dict>`).
    /// With `frame`, an animated scene's keyframed values are taken at that frame's time
    /// (frame / fps); without, at time 0.
    #[staticmethod]
    #[pyo3(signature = (d, base_dir=None, frame=None))]
    fn from_dict(
        py: Python<'_>,
        d: &Bound<'_, PyAny>,
        base_dir: Option<PathBuf>,
        frame: Option<u64>,
    ) -> PyResult<Scene> {
        if d.cast::<PyDict>().is_err() {
            return Err(PyValueError::new_err("from_dict takes a dict"));
        }
        let (text, keys) = dict::to_yaml_with_keys(d)?;
        let source = Source::Text {
            text,
            base_dir,
            name: "<dict>".to_string(),
        };
        Scene::from_source_in_dict(py, source, frame, &keys)
    }

    /// A scene from YAML (or JSON) text in the native format; `name` names it in messages;
    /// `frame` as for `from_dict`.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir=None, name="<string>", frame=None))]
    fn from_yaml(
        py: Python<'_>,
        text: &str,
        base_dir: Option<PathBuf>,
        name: &str,
        frame: Option<u64>,
    ) -> PyResult<Scene> {
        let source = Source::Text {
            text: text.to_string(),
            base_dir,
            name: name.to_string(),
        };
        Scene::from_source(py, source, frame)
    }

    /// Image width in pixels (the default of `render`).
    #[getter]
    fn width(&self) -> u32 {
        self.scene().width
    }

    /// Image height in pixels (the default of `render`).
    #[getter]
    fn height(&self) -> u32 {
        self.scene().height
    }

    /// Samples per pixel the scene asks for.
    #[getter]
    fn spp(&self) -> u32 {
        self.scene().samples_per_pixel
    }

    /// Maximum ray tree depth the scene asks for.
    #[getter]
    fn max_depth(&self) -> u32 {
        self.scene().max_depth
    }

    /// Number of primitives (a mesh counts its triangles).
    #[getter]
    fn primitives(&self) -> usize {
        self.geometry.shape_count()
    }

    fn __len__(&self) -> usize {
        self.geometry.shape_count()
    }

    /// Number of materials (0 is the default white diffuse one).
    #[getter]
    fn material_count(&self) -> usize {
        self.scene().materials.len()
    }

    /// Named materials and their indices.
    #[getter]
    fn materials(&self) -> HashMap<String, u32> {
        self.material_names.clone()
    }

    /// Warnings from loading (input read but not used as written), one string each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Statistics of the last render (ray counts, times), or None before the first.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(report) = &self.report else {
            return Ok(None);
        };
        let json = py.import("json")?;
        Ok(Some(json.call_method1("loads", (report.to_json(),))?))
    }

    /// Adds a material given as a dict of material keys (as under `materials:` in a scene file)
    /// and returns its index; with `name`, objects can then use it by name.
    #[pyo3(signature = (spec, name=None))]
    fn add_material(
        &mut self,
        py: Python<'_>,
        spec: &Bound<'_, PyAny>,
        name: Option<String>,
    ) -> PyResult<u32> {
        let material = materials::from_spec(py, spec)?;
        let index = self.geometry.editable().add_material(material);
        let name_object = name.as_ref().map(|n| PyString::new(py, n).into_any());
        self.record(
            py,
            "add_material",
            &[("spec", Some(spec.clone())), ("name", name_object)],
        )?;
        if let Some(name) = name {
            self.material_names.insert(name, index);
        }
        Ok(index)
    }

    /// Adds N spheres: `positions` (N, 3), `radii` (N,) or one number, optional `colors` (N, 3)
    /// or (3,) (each sphere gets `material` in that colour), `material` a name, index or dict
    /// (default: white diffuse). Each sphere is one object (its own id). Returns N.
    #[pyo3(signature = (positions, radii, colors=None, material=None))]
    fn add_spheres(
        &mut self,
        py: Python<'_>,
        positions: &Bound<'_, PyAny>,
        radii: &Bound<'_, PyAny>,
        colors: Option<&Bound<'_, PyAny>>,
        material: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        let arguments = [
            ("positions", Some(positions.clone())),
            ("radii", Some(radii.clone())),
            ("colors", colors.cloned()),
            ("material", material.cloned()),
        ];
        let spheres = shapes::spheres(positions, radii)?;
        let count = spheres.len();
        let materials = self.item_materials(py, material, colors, "colors", count)?;
        self.record(py, "add_spheres", &arguments)?;
        self.add_objects(spheres, materials);
        Ok(count)
    }

    /// Adds N cylinders from `start` (N, 3) to `end` (N, 3) with `radii` (N,) or one number;
    /// `colors` and `material` as for `add_spheres`; `capped=False` leaves the ends open.
    /// Returns N.
    #[pyo3(signature = (start, end, radii, colors=None, material=None, capped=true))]
    #[allow(clippy::too_many_arguments)]
    fn add_cylinders(
        &mut self,
        py: Python<'_>,
        start: &Bound<'_, PyAny>,
        end: &Bound<'_, PyAny>,
        radii: &Bound<'_, PyAny>,
        colors: Option<&Bound<'_, PyAny>>,
        material: Option<&Bound<'_, PyAny>>,
        capped: bool,
    ) -> PyResult<usize> {
        let arguments = [
            ("start", Some(start.clone())),
            ("end", Some(end.clone())),
            ("radii", Some(radii.clone())),
            ("colors", colors.cloned()),
            ("material", material.cloned()),
            (
                "capped",
                Some(PyBool::new(py, capped).to_owned().into_any()),
            ),
        ];
        let cylinders = shapes::cylinders(start, end, radii, capped)?;
        let count = cylinders.len();
        let materials = self.item_materials(py, material, colors, "colors", count)?;
        self.record(py, "add_cylinders", &arguments)?;
        self.add_objects(cylinders, materials);
        Ok(count)
    }

    /// Adds a triangle mesh: `vertices` (V, 3), `faces` (F, 3) vertex indices from 0, optional
    /// per-vertex `normals` (V, 3); `smooth=True` interpolates normals (computed from the faces
    /// when not given), `smooth=False` shades each triangle flat. `color` (3,) and `material` as
    /// for `add_spheres`. The mesh is one object. Returns the number of triangles added
    /// (triangles with no area are skipped).
    #[pyo3(signature = (vertices, faces, normals=None, color=None, material=None, smooth=true))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        color: Option<&Bound<'_, PyAny>>,
        material: Option<&Bound<'_, PyAny>>,
        smooth: bool,
    ) -> PyResult<usize> {
        let arguments = [
            ("vertices", Some(vertices.clone())),
            ("faces", Some(faces.clone())),
            ("normals", normals.cloned()),
            ("color", color.cloned()),
            ("material", material.cloned()),
            (
                "smooth",
                Some(PyBool::new(py, smooth).to_owned().into_any()),
            ),
        ];
        let triangles = shapes::mesh(vertices, faces, normals, smooth)?;
        let material = self.item_materials(py, material, color, "color", 1)?[0];
        self.record(py, "add_mesh", &arguments)?;
        // The mesh is one object: one id for all its triangles.
        let id = self.next_id;
        self.next_id += 1;
        let count = triangles.len();
        let scene = self.geometry.editable();
        scene.shapes.extend(triangles);
        scene
            .shape_material
            .extend(std::iter::repeat_n(material, count));
        scene.shape_id.extend(std::iter::repeat_n(id, count));
        Ok(count)
    }

    /// Renders the scene and returns the linear image as a float32 array (height, width, 3).
    /// `width`/`height` override the scene's (one alone keeps its aspect ratio), as do `spp` and
    /// `max_depth`. With `aovs` (any of "depth", "normal", "albedo", "id", "variance", "alpha"), returns
    /// (image, dict of arrays): depth and alpha (height, width) float32, normal and albedo
    /// (height, width, 3) float32, id (height, width) int32 (-1 on background). `threads=0`
    /// uses all cores; the image is the same for any thread count. `progress(done, total)` is
    /// called with tiles finished on the calling thread; an exception it raises, or Ctrl-C,
    /// stops the render and propagates. The GIL is released while rendering.
    ///
    /// `region=(x0, y0, x1, y1)` renders only columns x0..x1 and rows y0..y1 (half-open, from the
    /// top left) of the width x height image; the arrays are that size and equal that crop of
    /// the whole render bit for bit (what `lucent.farm` assembles).
    #[pyo3(signature = (width=None, height=None, spp=None, max_depth=None, aovs=None, threads=0, seed=0, progress=None, region=None, integrator=None, clamp=None))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        width: Option<u32>,
        height: Option<u32>,
        spp: Option<u32>,
        max_depth: Option<u32>,
        aovs: Option<&Bound<'py, PyAny>>,
        threads: usize,
        seed: u64,
        progress: Option<&Bound<'py, PyAny>>,
        region: Option<(u32, u32, u32, u32)>,
        integrator: Option<&str>,
        clamp: Option<f32>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (aov_set, alpha) = parse_aovs(aovs)?;
        let integrator = integrator
            .map(str::parse::<lucent::transport::IntegratorKind>)
            .transpose()
            .map_err(pyo3::exceptions::PyValueError::new_err)?;
        let settings = self.settings(&Overrides {
            width,
            height,
            spp,
            max_depth,
            threads,
            seed,
            aovs: aov_set,
            integrator,
            clamp,
            ..Overrides::default()
        })?;
        let progress = progress.filter(|p| !p.is_none());
        let film = self.render_film(py, &settings, progress, region)?;
        film_arrays(py, &film, aov_set, alpha)
    }

    /// Writes an image (as returned by `render`) with this scene's output settings (encoding,
    /// exposure, tone map, bit depth, EXR type, alpha); `alpha` (height, width) is written when
    /// the scene asks for an alpha channel.
    #[pyo3(signature = (path, image, alpha=None))]
    fn write_image(
        &self,
        path: PathBuf,
        image: &Bound<'_, PyAny>,
        alpha: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        write_array(&path, image, alpha, &self.scene().output)
    }

    /// PNG of a small preview render (at most 320 pixels wide, at most 4 samples per pixel), so
    /// that a scene shows itself in Jupyter.
    fn _repr_png_<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let scene = self.scene();
        let settings = self.settings(&Overrides {
            width: Some(scene.width.min(320)),
            spp: Some(scene.samples_per_pixel.min(4)),
            ..Overrides::default()
        })?;
        let film = self.render_film(py, &settings, None, None)?;
        let bytes = lucent::image::encode_png(&film, &self.scene().output)
            .map_err(PyRuntimeError::new_err)?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// PNG bytes of a render at these settings with the scene's output settings: the bytes
    /// `lucent render -o x.png` writes with the same options (8 or 16 bits, alpha).
    #[pyo3(signature = (width=None, height=None, spp=None, integrator=None))]
    fn render_png<'py>(
        &mut self,
        py: Python<'py>,
        width: Option<u32>,
        height: Option<u32>,
        spp: Option<u32>,
        integrator: Option<&str>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let integrator = integrator
            .map(str::parse::<lucent::transport::IntegratorKind>)
            .transpose()
            .map_err(PyValueError::new_err)?;
        let settings = self.settings(&Overrides {
            width,
            height,
            spp,
            integrator,
            ..Overrides::default()
        })?;
        let film = self.render_film(py, &settings, None, None)?;
        let bytes = lucent::image::encode_png(&film, &self.scene().output)
            .map_err(PyRuntimeError::new_err)?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Shows the scene rendering progressively in Jupyter (`lucent.preview.preview`): a first
    /// image at 1/8 resolution, then the full size at 1, 2, 4, ... samples per pixel, in one
    /// display that is updated; no server needed.
    #[pyo3(signature = (width=None, height=None, spp=None, integrator=None, display=None))]
    fn preview<'py>(
        slf: &Bound<'py, Self>,
        width: Option<u32>,
        height: Option<u32>,
        spp: Option<u32>,
        integrator: Option<&str>,
        display: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let preview = slf.py().import("lucent.preview")?.getattr("preview")?;
        preview.call1((slf, width, height, spp, integrator, display))
    }

    /// The frame the scene was loaded at (`frame=` of `load`, `from_dict`, `from_yaml`), or
    /// None for a still (time 0).
    #[getter]
    fn frame(&self) -> Option<u64> {
        self.frame
    }

    /// Frames per second of the scene's `animation` (24 when it gives none).
    #[getter]
    fn fps(&self) -> f32 {
        self.fps
    }

    /// Whether the scene's output has an alpha channel (`image: { alpha: true }`): then
    /// `write_image` wants the `alpha` AOV to write what `lucent render` writes.
    #[getter]
    fn alpha(&self) -> bool {
        self.scene().output.alpha
    }

    /// How to build the scene again: `(source, calls)`, the source a tuple ending with the frame
    /// and the calls `(method, kwargs)` of each `add_*` since, for `_rebuild`. A file source is
    /// its absolute path: another process must see the same files.
    fn _recipe<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyList>)> {
        let source = self.source.to_tuple(py)?;
        let mut items: Vec<Bound<'py, PyAny>> = source.iter().collect();
        items.push(self.frame.into_pyobject(py)?.into_any());
        let calls = PyList::new(py, self.calls.iter().map(|c| c.bind(py)))?;
        Ok((PyTuple::new(py, items)?, calls))
    }

    /// Pickling: the scene is rebuilt from its source and its recorded `add_*` calls (the BVH
    /// is built again on first render).
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let rebuild = py.import("lucent._lucent")?.getattr("_rebuild")?;
        let (source, calls) = self._recipe(py)?;
        Ok((rebuild, (source, calls).into_pyobject(py)?))
    }

    /// The image size `render(width=..., height=...)` gives (one side alone keeps the aspect
    /// ratio), as (width, height).
    #[pyo3(signature = (width=None, height=None))]
    fn render_size(&self, width: Option<u32>, height: Option<u32>) -> PyResult<(u32, u32)> {
        let settings = Settings::sized(self.scene(), width, height).map_err(render_error)?;
        Ok((settings.width, settings.height))
    }

    /// The output settings (encoding, exposure, tone map, bit depth, EXR type, alpha) as text,
    /// for `_write_image_output`: a farm's client writes what its workers rendered.
    fn _output_state(&self) -> String {
        lucent::partial::output_to_text(&self.scene().output)
    }

    fn __repr__(&self) -> String {
        let scene = self.scene();
        format!(
            "<lucent.Scene {} x {}, {} primitives, {} lights, {} materials>",
            scene.width,
            scene.height,
            self.geometry.shape_count(),
            scene.lights.len(),
            scene.materials.len()
        )
    }
}
