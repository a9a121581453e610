//! lucent's Python module (`import lucent`): scenes loaded from files or built from dicts in the
//! native format's structure, geometry added in bulk from numpy arrays, and renders returned as
//! numpy arrays. Everything that draws is the `lucent` crate; this crate only converts.
//!
//! ```python
//! scene = lucent.Scene.from_dict({"camera": {"position": [0, -5, 1], "look_at": [0, 0, 0]}})
//! scene.add_spheres(positions, radii=0.1, colors=colors)
//! image = scene.render(width=640, height=480, spp=4)   # float32, H x W x 3, linear
//! ```

mod dict;

use lucent::accel::Accel;
use lucent::film::{AovSet, Film};
use lucent::format::{self, LoadError, Loaded};
use lucent::image::{Encoding, ExrPrecision, Output, ToneMap};
use lucent::material::Material;
use lucent::render::{self, RenderError, Settings};
use lucent::shape::{Cone, Shape, Sphere, TriangleMesh};
use lucent::Vec3;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

create_exception!(
    lucent,
    SceneError,
    pyo3::exceptions::PyValueError,
    "A problem in a scene (file or dict): the message names file:line:column and quotes the line. \
     Attributes: `file`, `line`, `column` (None where the problem has no place, such as a \
     missing file), `message` (the text without the place) and, for `Scene.from_dict`, `key`: \
     the place in the dict (`objects[2].sphere.radius`), also named in the text."
);

/// A scene loading error as a `SceneError` carrying its place.
fn scene_error(py: Python<'_>, error: LoadError) -> PyErr {
    scene_error_in_dict(py, error, &[])
}

/// As [`scene_error`]; for an error in the YAML written for a dict (`keys` from
/// `dict::to_yaml_with_keys`), the message and the `key` attribute also name the place in the
/// dict (`objects[2].sphere.radius`).
fn scene_error_in_dict(py: Python<'_>, error: LoadError, keys: &[(usize, String)]) -> PyErr {
    let key = match &error {
        LoadError::At { location, .. } if location.path.ends_with("<dict>") => {
            dict::key_at(keys, location.line).map(str::to_string)
        }
        _ => None,
    };
    let (file, line, column, message) = match &error {
        LoadError::File { path, message } => (path.clone(), None, None, message.clone()),
        LoadError::At { location, message } => (
            location.path.clone(),
            Some(location.line),
            Some(location.column),
            message.clone(),
        ),
    };
    let text = match &key {
        // "<dict>:12:7 (objects[2].sphere.radius): expected ..."
        Some(key) => match error.to_string().split_once(": ") {
            Some((place, rest)) => format!("{place} ({key}): {rest}"),
            None => error.to_string(),
        },
        None => error.to_string(),
    };
    let err = SceneError::new_err(text);
    let value = err.value(py);
    let _ = value.setattr("key", key);
    let file = file.display().to_string();
    // Setting attributes on a fresh exception object cannot fail in practice.
    let _ = value.setattr("file", file);
    let _ = value.setattr("line", line);
    let _ = value.setattr("column", column);
    let _ = value.setattr("message", message);
    err
}

/// A scene: camera, image settings, lights, materials and objects, ready to render. Build one
/// with `lucent.load(path)`, `Scene.from_dict(d)` or `Scene.from_yaml(text)`, then add geometry
/// from arrays with `add_spheres`, `add_cylinders` and `add_mesh`.
#[pyclass(module = "lucent")]
struct Scene {
    scene: lucent::scene::Scene,
    /// The BVH of the last render, kept while no geometry is added. While it exists it holds the
    /// shapes (`scene.shapes` is empty).
    accel: Option<Accel>,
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

/// What a scene was loaded from.
#[derive(Clone)]
enum Source {
    /// A scene file, by absolute path.
    File(PathBuf),
    /// YAML text (from `from_yaml`, or the YAML written for `from_dict`), its relative paths
    /// taken from `base_dir`, and its name in messages.
    Text {
        text: String,
        base_dir: Option<PathBuf>,
        name: String,
    },
}

impl Source {
    /// The same source with its paths absolute, for another process to load.
    fn portable(&self) -> Source {
        match self {
            Source::File(path) => Source::File(absolute(path)),
            Source::Text {
                text,
                base_dir,
                name,
            } => Source::Text {
                text: text.clone(),
                base_dir: Some(absolute(base_dir.as_deref().unwrap_or(Path::new(".")))),
                name: name.clone(),
            },
        }
    }

    /// As a tuple for pickling: `("file", path)` or `("text", text, base_dir, name)`.
    fn to_tuple<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        match self {
            Source::File(path) => ("file", path.clone()).into_pyobject(py),
            Source::Text {
                text,
                base_dir,
                name,
            } => ("text", text.as_str(), base_dir.clone(), name.as_str()).into_pyobject(py),
        }
    }

    fn from_tuple(tuple: &Bound<'_, PyTuple>) -> PyResult<Source> {
        let kind: String = tuple.get_item(0)?.extract()?;
        match (kind.as_str(), tuple.len()) {
            ("file", 2) => Ok(Source::File(tuple.get_item(1)?.extract()?)),
            ("text", 4) => Ok(Source::Text {
                text: tuple.get_item(1)?.extract()?,
                base_dir: tuple.get_item(2)?.extract()?,
                name: tuple.get_item(3)?.extract()?,
            }),
            _ => Err(PyValueError::new_err(
                "a scene source is (\"file\", path) or (\"text\", text, base_dir, name)",
            )),
        }
    }
}

/// `path` made absolute against the current directory, so that another process (a farm worker
/// started elsewhere) finds the same file.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Loads a scene source at `frame` (None: a still), with its material names and its animation's
/// frame rate. Runs without the GIL.
fn load_source(
    source: &Source,
    frame: Option<u64>,
) -> Result<(Loaded, HashMap<String, u32>, f32), LoadError> {
    let (text, path) = match source {
        Source::File(path) => {
            let native = {
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().to_ascii_lowercase())
                    .unwrap_or_default();
                name.ends_with(".yaml") || name.ends_with(".yml") || name.ends_with(".json")
            };
            // NFF (and files that cannot be read, for the loader's own message) go through
            // format::load; NFF has no animation.
            match std::fs::read_to_string(path) {
                Ok(text) if native => (text, path.clone()),
                _ if frame.is_some_and(|f| f > 0) => {
                    return Err(LoadError::File {
                        path: path.clone(),
                        message: "frames other than 0 need a native scene (.yaml, .yml or .json): NFF has no animation".into(),
                    })
                }
                _ => return format::load(path).map(|loaded| (loaded, HashMap::new(), 24.0)),
            }
        }
        Source::Text {
            text,
            base_dir,
            name,
        } => (
            text.clone(),
            base_dir
                .as_ref()
                .map_or_else(|| PathBuf::from(name), |dir| dir.join(name)),
        ),
    };
    let parsed = format::native::parse_text(&text, &path)?;
    let fps = parsed.fps();
    let (loaded, names) = parsed.frame_with_material_names(frame.unwrap_or(0))?;
    Ok((loaded, names, fps))
}

impl Scene {
    /// Loads `source` at `frame` with the GIL released; errors raise `SceneError`.
    fn from_source(py: Python<'_>, source: Source, frame: Option<u64>) -> PyResult<Scene> {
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
            scene: loaded.scene,
            accel: None,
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

    /// The shapes back in scene order, out of the BVH (adding geometry invalidates it).
    fn shapes_mut(&mut self) -> &mut Vec<Shape> {
        if let Some(accel) = self.accel.take() {
            self.scene.shapes = accel.into_scene_shapes();
        }
        &mut self.scene.shapes
    }

    fn shape_count(&self) -> usize {
        self.accel
            .as_ref()
            .map_or(self.scene.shapes.len(), |a| a.len())
    }

    fn push_shape(&mut self, shape: Shape, material: u32, id: u32) {
        self.shapes_mut().push(shape);
        self.scene.shape_material.push(material);
        self.scene.shape_id.push(id);
    }

    /// A material from a native-format material spec (a dict), validated by the scene loader.
    fn material_from_spec(py: Python<'_>, spec: &Bound<'_, PyAny>) -> PyResult<Material> {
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

    /// The material index that `material` (None, a name, an index or a spec dict) stands for.
    fn resolve_material(
        &mut self,
        py: Python<'_>,
        material: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<u32> {
        let Some(material) = material.filter(|m| !m.is_none()) else {
            return Ok(0);
        };
        if let Ok(name) = material.cast::<PyString>() {
            let name = name.to_str()?;
            return self.material_names.get(name).copied().ok_or_else(|| {
                let mut names: Vec<&str> = self.material_names.keys().map(|s| s.as_str()).collect();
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
            let built = Scene::material_from_spec(py, material)?;
            return Ok(self.scene.add_material(built));
        }
        if let Ok(index) = material.extract::<u32>() {
            if (index as usize) < self.scene.materials.len() {
                return Ok(index);
            }
            return Err(PyValueError::new_err(format!(
                "material index {index} is out of range: the scene has {} materials",
                self.scene.materials.len()
            )));
        }
        Err(PyValueError::new_err(
            "material must be None, a material name, a material index or a dict of material keys",
        ))
    }

    /// Material per item: `base` alone, or `base` recoloured by each row of `colors`; equal
    /// colours share one material.
    fn per_item_materials(
        &mut self,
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
                    let mut material = self.scene.materials[base as usize].clone();
                    material.color = Vec3::from_array(c);
                    let index = self.scene.add_material(material);
                    by_bits.insert(key, index);
                    index
                }
            };
            out.push(index);
        }
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    fn settings(
        &self,
        width: Option<u32>,
        height: Option<u32>,
        spp: Option<u32>,
        max_depth: Option<u32>,
        threads: usize,
        seed: u64,
        aovs: AovSet,
    ) -> PyResult<Settings> {
        let scene = &self.scene;
        let mut settings = Settings::for_scene(scene);
        let follow = |given: u32, this: u32, other: u32| {
            ((given as u64 * other as u64 + this as u64 / 2) / this as u64).max(1) as u32
        };
        (settings.width, settings.height) = match (width, height) {
            (Some(w), Some(h)) => (w, h),
            // One side given: the other follows the scene's aspect ratio, as on the command line.
            (Some(w), None) => (w, follow(w, scene.width, scene.height)),
            (None, Some(h)) => (follow(h, scene.height, scene.width), h),
            (None, None) => (scene.width, scene.height),
        };
        if settings.width as u64 * settings.height as u64 > lucent::limits::MAX_PIXELS {
            return Err(PyValueError::new_err(format!(
                "{} x {} is too many pixels",
                settings.width, settings.height
            )));
        }
        settings.spp = spp.unwrap_or(settings.spp);
        settings.max_depth = max_depth.unwrap_or(settings.max_depth);
        settings.threads = threads;
        settings.seed = seed;
        settings.aovs = aovs;
        Ok(settings)
    }

    /// Renders `region` (x0, y0, x1, y1; None: the whole image) with the GIL released, polling
    /// for Ctrl-C and calling `progress` on this thread. The film is the region's size.
    fn render_film(
        &mut self,
        py: Python<'_>,
        settings: &Settings,
        progress: Option<&Bound<'_, PyAny>>,
        region: Option<(u32, u32, u32, u32)>,
    ) -> PyResult<Film> {
        if settings.width == 0
            || settings.height == 0
            || settings.spp == 0
            || settings.max_depth == 0
        {
            return Err(PyValueError::new_err(format!(
                "width {}, height {}, spp {} and max_depth {} must all be at least 1",
                settings.width, settings.height, settings.spp, settings.max_depth
            )));
        }
        let build_seconds = if self.accel.is_none() {
            let shapes = std::mem::take(&mut self.scene.shapes);
            let threads = settings.threads;
            let start = std::time::Instant::now();
            let accel = py.detach(move || -> Result<Accel, String> {
                render::with_thread_pool(threads, || Accel::from_shapes(shapes))
                    .map_err(|e| e.to_string())
            });
            self.accel = Some(accel.map_err(PyRuntimeError::new_err)?);
            start.elapsed().as_secs_f64()
        } else {
            0.0
        };
        let (scene, accel) = match &self.accel {
            Some(accel) => (&self.scene, accel),
            None => return Err(PyRuntimeError::new_err("the BVH was not built")),
        };
        let mut part = render::Part::whole(settings);
        if let Some((x0, y0, x1, y1)) = region {
            part.region = render::Region { x0, y0, x1, y1 };
        }
        render::check_part(scene, settings, &part)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let cancel = AtomicBool::new(false);
        let done = AtomicUsize::new(0);
        let total = AtomicUsize::new(0);
        let finished = (Mutex::new(false), Condvar::new());
        let report_progress = |n: usize, all: usize| {
            done.fetch_max(n, Ordering::Relaxed);
            total.store(all, Ordering::Relaxed);
        };
        let mut failure: Option<PyErr> = None;
        let outcome = std::thread::scope(|s| {
            let worker = s.spawn(|| {
                let job = render::Job {
                    progress: Some(&report_progress),
                    stop: Some(&cancel),
                    ..render::Job::default()
                };
                let result =
                    render::render_part(scene, accel, settings, &part, job).and_then(|done| {
                        match done.complete {
                            true => Ok((done.film, done.report)),
                            false => Err(RenderError::Cancelled),
                        }
                    });
                let (flag, signal) = &finished;
                *flag.lock().unwrap_or_else(|e| e.into_inner()) = true;
                signal.notify_all();
                result
            });
            let mut reported = 0;
            loop {
                let over = py.detach(|| {
                    let (flag, signal) = &finished;
                    let guard = flag.lock().unwrap_or_else(|e| e.into_inner());
                    let (guard, _) = signal
                        .wait_timeout_while(guard, Duration::from_millis(50), |over| !*over)
                        .unwrap_or_else(|e| e.into_inner());
                    *guard
                });
                if failure.is_none() {
                    // Signals are only delivered to the main thread, which is this one.
                    if let Err(e) = py.check_signals() {
                        cancel.store(true, Ordering::Relaxed);
                        failure = Some(e);
                    } else if let Some(callback) = progress {
                        let n = done.load(Ordering::Relaxed);
                        if n != reported {
                            reported = n;
                            if let Err(e) = callback.call1((n, total.load(Ordering::Relaxed))) {
                                cancel.store(true, Ordering::Relaxed);
                                failure = Some(e);
                            }
                        }
                    }
                }
                if over {
                    break;
                }
            }
            worker.join()
        });
        if let Some(e) = failure {
            return Err(e);
        }
        let (film, mut report) = match outcome {
            Ok(Ok(result)) => result,
            Ok(Err(RenderError::Cancelled)) => {
                return Err(PyKeyboardInterrupt::new_err("the render was cancelled"))
            }
            Ok(Err(e)) => return Err(PyRuntimeError::new_err(e.to_string())),
            Err(_) => return Err(PyRuntimeError::new_err("the render thread panicked")),
        };
        report.build_seconds = build_seconds;
        self.report = Some(report);
        Ok(film)
    }

    /// PNG bytes of a film written with this scene's output settings.
    fn png_bytes(&self, film: &Film) -> PyResult<Vec<u8>> {
        let path = temporary_png();
        let result = lucent::image::write_image(
            &path,
            film.width,
            film.height,
            &film.pixels,
            Some(&film.alpha),
            &self.scene.output,
        )
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
        .and_then(|()| std::fs::read(&path).map_err(|e| PyRuntimeError::new_err(e.to_string())));
        let _ = std::fs::remove_file(&path);
        result
    }
}

/// A unique file name in the temporary directory for an in-memory PNG.
fn temporary_png() -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!("lucent-preview-{}-{n}.png", std::process::id()))
}

/// A float32 array read from any array-like, C-contiguous.
struct Floats {
    values: Vec<f32>,
    shape: Vec<usize>,
}

/// `count` rows of `width` values, or one row repeated.
struct Rows<'a> {
    values: &'a [f32],
    width: usize,
    repeat: bool,
}

impl Rows<'_> {
    fn get(&self, i: usize) -> [f32; 3] {
        let start = if self.repeat { 0 } else { i * self.width };
        let mut out = [0.0; 3];
        out[..self.width].copy_from_slice(&self.values[start..start + self.width]);
        out
    }
}

impl Floats {
    fn read(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Floats> {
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
    fn rows(&self, width: usize, count: usize, name: &str) -> PyResult<Rows<'_>> {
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
    fn points(&self, name: &str) -> PyResult<usize> {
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
    fn per_item(&self, count: usize, name: &str) -> PyResult<impl Fn(usize) -> f32 + '_> {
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

fn parse_aovs(aovs: Option<&Bound<'_, PyAny>>) -> PyResult<(AovSet, bool)> {
    let Some(aovs) = aovs.filter(|a| !a.is_none()) else {
        return Ok((AovSet::default(), false));
    };
    let names: Vec<String> = match aovs.cast::<PyString>() {
        Ok(list) => list
            .to_str()?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect(),
        Err(_) => aovs.extract()?,
    };
    let mut alpha = false;
    let mut rest = Vec::new();
    for name in names.into_iter().filter(|n| !n.is_empty()) {
        if name == "alpha" {
            alpha = true;
        } else {
            rest.push(name);
        }
    }
    let set = AovSet::parse(&rest.join(","))
        .map_err(|e| PyValueError::new_err(e.replace("or id", "id or alpha")))?;
    Ok((set, alpha))
}

/// Film buffers as numpy arrays.
fn image_array<'py>(py: Python<'py>, film: &Film, pixels: &[Vec3]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f32> = pixels.iter().flat_map(|p| p.to_array()).collect();
    let shape = [film.height as usize, film.width as usize, 3];
    Ok(PyArray1::from_vec(py, flat).reshape(shape)?.into_any())
}

fn plane_array<'py>(py: Python<'py>, film: &Film, values: Vec<f32>) -> PyResult<Bound<'py, PyAny>> {
    let shape = [film.height as usize, film.width as usize];
    Ok(PyArray1::from_vec(py, values).reshape(shape)?.into_any())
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
        self.scene.width
    }

    /// Image height in pixels (the default of `render`).
    #[getter]
    fn height(&self) -> u32 {
        self.scene.height
    }

    /// Samples per pixel the scene asks for.
    #[getter]
    fn spp(&self) -> u32 {
        self.scene.samples_per_pixel
    }

    /// Maximum ray tree depth the scene asks for.
    #[getter]
    fn max_depth(&self) -> u32 {
        self.scene.max_depth
    }

    /// Number of primitives (a mesh counts its triangles).
    #[getter]
    fn primitives(&self) -> usize {
        self.shape_count()
    }

    fn __len__(&self) -> usize {
        self.shape_count()
    }

    /// Number of materials (0 is the default white diffuse one).
    #[getter]
    fn material_count(&self) -> usize {
        self.scene.materials.len()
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
        let material = Scene::material_from_spec(py, spec)?;
        let index = self.scene.add_material(material);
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
        let positions = Floats::read(positions, "positions")?;
        let count = positions.points("positions")?;
        let radii = Floats::read(radii, "radii")?;
        let radius = radii.per_item(count, "radii")?;
        if let Some(bad) = (0..count).find(|&i| !(radius(i) > 0.0 && radius(i).is_finite())) {
            return Err(PyValueError::new_err(format!(
                "radii[{bad}] is {}, expected a positive number",
                radius(bad)
            )));
        }
        let colors = colors
            .filter(|c| !c.is_none())
            .map(|c| Floats::read(c, "colors"))
            .transpose()?;
        let base = self.resolve_material(py, material)?;
        let materials = self.per_item_materials(base, colors.as_ref(), count)?;
        self.record(py, "add_spheres", &arguments)?;
        let first_id = self.next_id;
        let shapes = self.shapes_mut();
        shapes.reserve(count);
        for (i, p) in positions.values.chunks_exact(3).enumerate() {
            shapes.push(Shape::Sphere(Sphere::new(
                Vec3::new(p[0], p[1], p[2]),
                radius(i),
            )));
        }
        self.scene.shape_material.extend(materials);
        self.scene
            .shape_id
            .extend((0..count as u32).map(|i| first_id + i));
        self.next_id = first_id + count as u32;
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
                Some(pyo3::types::PyBool::new(py, capped).to_owned().into_any()),
            ),
        ];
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
                return Err(PyValueError::new_err(format!(
                    "radii[{i}] is {r}, expected a positive number"
                )));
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
        let colors = colors
            .filter(|c| !c.is_none())
            .map(|c| Floats::read(c, "colors"))
            .transpose()?;
        let base = self.resolve_material(py, material)?;
        let materials = self.per_item_materials(base, colors.as_ref(), count)?;
        self.record(py, "add_cylinders", &arguments)?;
        let first_id = self.next_id;
        self.shapes_mut().extend(cylinders);
        self.scene.shape_material.extend(materials);
        self.scene
            .shape_id
            .extend((0..count as u32).map(|i| first_id + i));
        self.next_id = first_id + count as u32;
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
                Some(pyo3::types::PyBool::new(py, smooth).to_owned().into_any()),
            ),
        ];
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
        let numpy = py.import("numpy")?;
        let indices = numpy
            .call_method1("ascontiguousarray", (faces, numpy.getattr("int64")?))
            .map_err(|e| {
                PyValueError::new_err(format!("faces must be an array of integers: {e}"))
            })?;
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
                        positions.len().saturating_sub(1)
                    ))
                })?;
            }
            triangles.push(corners);
        }
        let mesh = TriangleMesh::new(positions, normals, Vec::new(), triangles)
            .map_err(|e| PyValueError::new_err(format!("invalid mesh: {e}")))?;
        let (built, _skipped) = mesh.triangles(&glam::Affine3A::IDENTITY, smooth);
        let colors = color
            .filter(|c| !c.is_none())
            .map(|c| Floats::read(c, "color"))
            .transpose()?;
        let base = self.resolve_material(py, material)?;
        let material = self.per_item_materials(base, colors.as_ref(), 1)?[0];
        self.record(py, "add_mesh", &arguments)?;
        let id = self.next_id;
        self.next_id += 1;
        let count = built.len();
        for triangle in built {
            self.push_shape(Shape::Triangle(triangle), material, id);
        }
        Ok(count)
    }

    /// Renders the scene and returns the linear image as a float32 array (height, width, 3).
    /// `width`/`height` override the scene's (one alone keeps its aspect ratio), as do `spp` and
    /// `max_depth`. With `aovs` (any of "depth", "normal", "albedo", "id", "alpha"), returns
    /// (image, dict of arrays): depth and alpha (height, width) float32, normal and albedo
    /// (height, width, 3) float32, id (height, width) int32 (-1 on background). `threads=0`
    /// uses all cores; the image is the same for any thread count. `progress(done, total)` is
    /// called with tiles finished on the calling thread; an exception it raises, or Ctrl-C,
    /// stops the render and propagates. The GIL is released while rendering.
    ///
    /// `region=(x0, y0, x1, y1)` renders only columns x0..x1 and rows y0..y1 (half-open, from the
    /// top left) of the width x height image; the arrays are that size and equal that crop of
    /// the whole render bit for bit (what `lucent.farm` assembles).
    #[pyo3(signature = (width=None, height=None, spp=None, max_depth=None, aovs=None, threads=0, seed=0, progress=None, region=None))]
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
    ) -> PyResult<Bound<'py, PyAny>> {
        let (aov_set, alpha) = parse_aovs(aovs)?;
        let settings = self.settings(width, height, spp, max_depth, threads, seed, aov_set)?;
        let progress = progress.filter(|p| !p.is_none());
        let film = self.render_film(py, &settings, progress, region)?;
        let image = image_array(py, &film, &film.pixels)?;
        if !aov_set.any() && !alpha {
            return Ok(image);
        }
        let dict = PyDict::new(py);
        if aov_set.depth {
            dict.set_item("depth", plane_array(py, &film, film.depth.clone())?)?;
        }
        if aov_set.normal {
            dict.set_item("normal", image_array(py, &film, &film.normal)?)?;
        }
        if aov_set.albedo {
            dict.set_item("albedo", image_array(py, &film, &film.albedo)?)?;
        }
        if aov_set.id {
            let ids: Vec<i32> = film.id.iter().map(|&id| id as i32).collect();
            let shape = [film.height as usize, film.width as usize];
            dict.set_item("id", PyArray1::from_vec(py, ids).reshape(shape)?)?;
        }
        if alpha {
            dict.set_item("alpha", plane_array(py, &film, film.alpha.clone())?)?;
        }
        Ok((image, dict).into_pyobject(py)?.into_any())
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
        write_array(&path, image, alpha, &self.scene.output)
    }

    /// PNG of a small preview render (at most 320 pixels wide, at most 4 samples per pixel), so
    /// that a scene shows itself in Jupyter.
    fn _repr_png_<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
        let width = self.scene.width.min(320);
        let mut settings = self.settings(Some(width), None, None, None, 0, 0, AovSet::default())?;
        settings.spp = settings.spp.min(4);
        let film = self.render_film(py, &settings, None, None)?;
        let bytes = self.png_bytes(&film)?;
        Ok(pyo3::types::PyBytes::new(py, &bytes))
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
        self.scene.output.alpha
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
        let settings = self.settings(width, height, None, None, 0, 0, AovSet::default())?;
        Ok((settings.width, settings.height))
    }

    /// The output settings (encoding, exposure, tone map, bit depth, EXR type, alpha) as text,
    /// for `_write_image_output`: a farm's client writes what its workers rendered.
    fn _output_state(&self) -> String {
        lucent::partial::output_to_text(&self.scene.output)
    }

    fn __repr__(&self) -> String {
        format!(
            "<lucent.Scene {} x {}, {} primitives, {} lights, {} materials>",
            self.scene.width,
            self.scene.height,
            self.shape_count(),
            self.scene.lights.len(),
            self.scene.materials.len()
        )
    }
}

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

fn parse_output(
    encoding: &str,
    gamma: Option<f32>,
    exposure: f32,
    tonemap: &str,
    bit_depth: u8,
    exr: &str,
) -> PyResult<Output> {
    let encoding = match (encoding, gamma) {
        (_, Some(g)) if !(g > 0.0 && g.is_finite()) => {
            return Err(PyValueError::new_err("gamma must be a positive number"))
        }
        (_, Some(g)) => Encoding::Gamma(g),
        ("linear", None) => Encoding::Linear,
        ("srgb", None) => Encoding::Srgb,
        (other, None) => {
            return Err(PyValueError::new_err(format!(
                "unknown encoding '{other}': expected linear or srgb"
            )))
        }
    };
    let tone_map = match tonemap {
        "clamp" => ToneMap::Clamp,
        "reinhard" => ToneMap::Reinhard,
        "aces" => ToneMap::Aces,
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown tonemap '{other}': expected clamp, reinhard or aces"
            )))
        }
    };
    let exr = match exr {
        "float" => ExrPrecision::Float,
        "half" => ExrPrecision::Half,
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown exr type '{other}': expected float or half"
            )))
        }
    };
    if bit_depth != 8 && bit_depth != 16 {
        return Err(PyValueError::new_err(format!(
            "bit_depth must be 8 or 16, got {bit_depth}"
        )));
    }
    if !exposure.is_finite() {
        return Err(PyValueError::new_err("exposure must be a finite number"));
    }
    Ok(Output {
        encoding,
        exposure,
        tone_map,
        bit_depth,
        exr,
        alpha: false,
    })
}

/// Writes an (H, W, 3), (H, W, 4) or (H, W) array with the CLI's encoders.
fn write_array(
    path: &Path,
    image: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    output: &Output,
) -> PyResult<()> {
    let format =
        lucent::image::Format::from_path(path).map_err(|e| PyValueError::new_err(e.to_string()))?;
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
    let write_error = |e: lucent::image::ImageError| PyRuntimeError::new_err(e.to_string());
    if channels == 1 && format == lucent::image::Format::Exr && alpha.is_none() {
        return lucent::image::write_exr_channel(
            path,
            width as u32,
            height as u32,
            "Y",
            &image.values,
        )
        .map_err(write_error);
    }
    let pixels: Vec<Vec3> = image
        .values
        .chunks_exact(channels)
        .map(|c| match channels {
            1 => Vec3::splat(c[0]),
            _ => Vec3::new(c[0], c[1], c[2]),
        })
        .collect();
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
    let mut output = *output;
    output.alpha |= alpha_values.is_some();
    lucent::image::write_image(
        path,
        width as u32,
        height as u32,
        &pixels,
        alpha_values.as_deref(),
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
fn write_image(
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
fn encode_png<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    alpha: Option<&Bound<'py, PyAny>>,
    encoding: &str,
    gamma: Option<f32>,
    exposure: f32,
    tonemap: &str,
    bit_depth: u8,
) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
    let output = parse_output(encoding, gamma, exposure, tonemap, bit_depth, "float")?;
    let path = temporary_png();
    let result = write_array(&path, image, alpha, &output)
        .and_then(|()| std::fs::read(&path).map_err(|e| PyRuntimeError::new_err(e.to_string())));
    let _ = std::fs::remove_file(&path);
    Ok(pyo3::types::PyBytes::new(py, &result?))
}

/// Reads a PNG (values scaled to 0..1, not decoded) or an EXR (all channels, as stored) into a
/// float32 array: (H, W, C), or (H, W) for a single channel. For checking what was written.
#[pyfunction]
fn read_image<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let format = lucent::image::Format::from_path(&path)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let fail = |e: String| PyValueError::new_err(format!("{}: {e}", path.display()));
    let (values, shape) = match format {
        lucent::image::Format::Exr => {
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
        lucent::image::Format::Png => {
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
        lucent::image::Format::Ppm => {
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
fn _write_image_output(
    path: PathBuf,
    image: &Bound<'_, PyAny>,
    alpha: Option<&Bound<'_, PyAny>>,
    state: &str,
) -> PyResult<()> {
    let output = lucent::partial::output_from_text(state)
        .ok_or_else(|| PyValueError::new_err(format!("not output settings: {state:?}")))?;
    write_array(&path, image, alpha, &output)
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
    m.add_function(wrap_pyfunction!(write_image, m)?)?;
    m.add_function(wrap_pyfunction!(encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(read_image, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(_rebuild, m)?)?;
    m.add_function(wrap_pyfunction!(_write_image_output, m)?)?;
    Ok(())
}
