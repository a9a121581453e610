//! A render from Python through the library's front door ([`lucent::render::render`]): the
//! render runs on a thread of its own with the GIL released while this thread, Python's main
//! one, waits for it, delivering Ctrl-C and calling the `progress` callback; either stops the
//! render, and what was raised propagates. The film comes back as numpy arrays.

use crate::arrays::{id_array, image_array, plane_array};
use crate::errors::render_error;
use lucent::film::{AovSet, Film};
use lucent::render::{self, Part, Prepared, RenderError, Settings};
use lucent::stats::RenderReport;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

/// Renders `part` of a prepared scene with the GIL released, polling for Ctrl-C and calling
/// `progress(done, total)` on this thread. The film is the part's region's size.
pub fn render_film(
    py: Python<'_>,
    prepared: &Prepared,
    settings: &Settings,
    part: &Part,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Film, RenderReport)> {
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
            let result = render::render(prepared, settings, part, job).and_then(|done| match done
                .complete
            {
                true => Ok((done.film, done.report)),
                false => Err(RenderError::Cancelled),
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
    match outcome {
        Ok(result) => result.map_err(render_error),
        Err(_) => Err(PyRuntimeError::new_err("the render thread panicked")),
    }
}

/// What `Scene.render` returns: the image as an (H, W, 3) float32 array, or with AOVs asked
/// for, (image, dict of arrays): depth and alpha (H, W) float32, normal and albedo (H, W, 3)
/// float32, id (H, W) int32.
pub fn film_arrays<'py>(
    py: Python<'py>,
    film: &Film,
    aovs: AovSet,
    alpha: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let image = image_array(py, film, &film.pixels)?;
    if !aovs.any() && !alpha {
        return Ok(image);
    }
    let dict = PyDict::new(py);
    if aovs.depth {
        dict.set_item("depth", plane_array(py, film, film.depth.clone())?)?;
    }
    if aovs.normal {
        dict.set_item("normal", image_array(py, film, &film.normal)?)?;
    }
    if aovs.albedo {
        dict.set_item("albedo", image_array(py, film, &film.albedo)?)?;
    }
    if aovs.id {
        dict.set_item("id", id_array(py, film)?)?;
    }
    if aovs.variance {
        dict.set_item("variance", plane_array(py, film, film.variance.clone())?)?;
    }
    if alpha {
        dict.set_item("alpha", plane_array(py, film, film.alpha.clone())?)?;
    }
    Ok((image, dict).into_pyobject(py)?.into_any())
}
