//! The preview's render jobs: one worker thread renders the newest request (controls, camera,
//! a reload) through the library's front door, first at 1/8 resolution, then at full
//! resolution with the samples accumulating, and publishes each image as it comes; a new
//! request stops the running one at its next tile.

use super::camera::View;
use lucent::dependencies;
use lucent::film::{AovSet, PixelSums};
use lucent::format;
use lucent::geometry::Aabb;
use lucent::image::{self, Format, Output, ToneMap};
use lucent::render::{self, Job, Overrides, Part, Prepared, Region, Settings};
use lucent::stats::{RayStats, RenderReport};
use lucent::transport::IntegratorKind;
use lucent::Vec3;
use serde::Deserialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};
use tokio::sync::broadcast;

/// The page's settings over the scene's; `None` keeps the scene's own.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Controls {
    /// Resolution scale, 1/16 to 4 (1: the scene's size).
    pub scale: Option<f32>,
    pub spp: Option<u32>,
    pub integrator: Option<String>,
    /// Show an AOV instead of the image: depth, normal, albedo or id.
    pub aov: Option<String>,
    pub exposure: Option<f32>,
    pub tonemap: Option<String>,
}

/// An image kept for saving: the last finished full render, as `lucent render` writes it.
pub struct Finished {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Vec3>,
    pub alpha: Vec<f32>,
    pub output: Output,
}

impl Finished {
    /// The file `lucent render` writes with these settings, in memory (the library's encoders).
    pub fn encode(&self, format: Format) -> Result<Vec<u8>, String> {
        let alpha = (!self.alpha.is_empty()).then_some(&self.alpha[..]);
        image::encode(
            format,
            self.width,
            self.height,
            &self.pixels,
            alpha,
            &self.output,
        )
    }
}

/// What the worker renders next.
struct Request {
    generation: u64,
    controls: Controls,
    /// The page's camera; `None`: the file's.
    view: Option<View>,
    /// Only the low-resolution pass (while the mouse drags).
    draft: bool,
    /// Set when a newer request replaces this one.
    stop: Arc<AtomicBool>,
}

/// Everything the server, the watcher and the worker share.
pub struct Shared {
    pub scene_path: PathBuf,
    /// Events for the pages (JSON text); a slow page skips what it missed.
    pub events: broadcast::Sender<Arc<str>>,
    request: Mutex<Request>,
    wake: Condvar,
    quit: AtomicBool,
    /// The file's view, known after the first load (the camera controls start from it).
    file_view: Mutex<Option<View>>,
    /// The newest image (PNG) and the event that announced it, for pages that come later.
    pub latest_png: Mutex<Option<Arc<Vec<u8>>>>,
    pub latest_frame: Mutex<Option<Arc<str>>>,
    /// The scene error shown now (cleared by the next image).
    pub latest_error: Mutex<Option<Arc<str>>>,
    pub finished: Mutex<Option<Arc<Finished>>>,
    /// The files the last load read, and a count of the changes to that list.
    pub files: Mutex<Vec<PathBuf>>,
    pub files_version: AtomicU64,
    frame_ids: AtomicU64,
}

/// Locks a mutex whose holder may have panicked: its data is still whole here.
pub fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(|e| e.into_inner())
}

/// How a page changes the camera.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(tag = "op", rename_all = "lowercase", deny_unknown_fields)]
pub enum CameraOp {
    Orbit {
        yaw: f32,
        pitch: f32,
        draft: bool,
    },
    Pan {
        dx: f32,
        dy: f32,
        draft: bool,
    },
    Zoom {
        factor: f32,
        draft: bool,
    },
    /// The mouse let go: render the current view in full.
    Refine,
    /// Back to the file's camera.
    Reset,
}

impl Shared {
    pub fn new(scene_path: PathBuf) -> Arc<Shared> {
        Arc::new(Shared {
            scene_path: scene_path.clone(),
            events: broadcast::channel(32).0,
            request: Mutex::new(Request {
                generation: 1,
                controls: Controls::default(),
                view: None,
                draft: false,
                stop: Arc::new(AtomicBool::new(false)),
            }),
            wake: Condvar::new(),
            quit: AtomicBool::new(false),
            file_view: Mutex::new(None),
            latest_png: Mutex::new(None),
            latest_frame: Mutex::new(None),
            latest_error: Mutex::new(None),
            finished: Mutex::new(None),
            files: Mutex::new(vec![scene_path]),
            files_version: AtomicU64::new(1),
            frame_ids: AtomicU64::new(0),
        })
    }

    /// Replaces the request: the running render stops at its next tile, the worker takes this.
    fn replace(&self, change: impl FnOnce(&mut Request)) {
        let mut request = lock(&self.request);
        request.stop.store(true, Ordering::SeqCst);
        request.stop = Arc::new(AtomicBool::new(false));
        request.generation += 1;
        request.draft = false;
        change(&mut request);
        self.wake.notify_all();
    }

    /// The scene or something it reads changed: render it again.
    pub fn reload(&self) {
        self.replace(|_| {});
    }

    pub fn set_controls(&self, controls: Controls) {
        self.replace(|r| r.controls = controls);
    }

    pub fn camera(&self, op: CameraOp) {
        let file_view = *lock(&self.file_view);
        self.replace(|r| {
            let Some(base) = r.view.or(file_view) else {
                return;
            };
            let (view, draft) = match op {
                CameraOp::Orbit { yaw, pitch, draft } => (Some(base.orbit(yaw, pitch)), draft),
                CameraOp::Pan { dx, dy, draft } => (Some(base.pan(dx, dy)), draft),
                CameraOp::Zoom { factor, draft } => (Some(base.zoom(factor)), draft),
                CameraOp::Refine => (r.view, false),
                CameraOp::Reset => (None, false),
            };
            r.view = view;
            r.draft = draft;
        });
    }

    /// Stops the worker (Ctrl-C).
    pub fn quit(&self) {
        self.quit.store(true, Ordering::SeqCst);
        lock(&self.request).stop.store(true, Ordering::SeqCst);
        self.wake.notify_all();
    }

    pub fn quitting(&self) -> bool {
        self.quit.load(Ordering::SeqCst)
    }

    fn send(&self, event: String) -> Arc<str> {
        let event: Arc<str> = event.into();
        // No page listening is no error.
        let _ = self.events.send(event.clone());
        event
    }
}

/// The worker: renders each new request until [`Shared::quit`].
pub fn run_worker(shared: Arc<Shared>) {
    let mut seen = 0;
    loop {
        let request = {
            let mut request = lock(&shared.request);
            while request.generation == seen && !shared.quitting() {
                request = shared.wake.wait(request).unwrap_or_else(|e| e.into_inner());
            }
            if shared.quitting() {
                return;
            }
            seen = request.generation;
            Request {
                generation: request.generation,
                controls: request.controls.clone(),
                view: request.view,
                draft: request.draft,
                stop: request.stop.clone(),
            }
        };
        if let Err(message) = render_request(&shared, &request) {
            let event = serde_json::json!({ "kind": "error", "message": message }).to_string();
            let event = shared.send(event);
            *lock(&shared.latest_error) = Some(event);
        }
    }
}

/// The sizes and settings of one request, made by the library from the scene and the controls.
fn overrides(
    controls: &Controls,
    scene_width: u32,
    scene_height: u32,
) -> Result<Overrides, String> {
    // Empty or "scene": the scene's own.
    let named = |text: &Option<String>| match text.as_deref() {
        None | Some("") | Some("scene") => None,
        Some(t) => Some(t.to_string()),
    };
    let integrator = match named(&controls.integrator) {
        None => None,
        Some(t) => Some(t.parse::<IntegratorKind>().map_err(|e| e.to_string())?),
    };
    let tone_map = match named(&controls.tonemap) {
        None => None,
        Some(t) => Some(t.parse::<ToneMap>().map_err(|e| e.to_string())?),
    };
    let (width, height) = match controls.scale {
        None | Some(1.0) => (None, None),
        Some(s) if (1.0 / 16.0..=4.0).contains(&s) => {
            let side = |n: u32| ((n as f32 * s).round() as u32).max(1);
            (Some(side(scene_width)), Some(side(scene_height)))
        }
        Some(_) => return Err("the resolution scale must be 1/16 to 4".into()),
    };
    Ok(Overrides {
        width,
        height,
        spp: controls.spp,
        integrator,
        exposure: controls.exposure,
        tone_map,
        ..Overrides::default()
    })
}

/// The AOV to show, if any.
fn aov_view(controls: &Controls) -> Result<Option<AovSet>, String> {
    match controls.aov.as_deref() {
        None | Some("") | Some("image") => Ok(None),
        Some(name @ ("depth" | "normal" | "albedo" | "id")) => {
            AovSet::parse(name).map(Some).map_err(|e| e.to_string())
        }
        Some(other) => Err(format!(
            "unknown AOV {other:?}: expected depth, normal, albedo or id"
        )),
    }
}

/// Renders one request: load, 1/8-resolution pass, then full-resolution passes of 1, 1, 2, 4,
/// ... samples. Returns quietly when a newer request stops it.
fn render_request(shared: &Shared, request: &Request) -> Result<(), String> {
    let (loaded, mut files) = dependencies::record(|| format::load(&shared.scene_path));
    if !files.contains(&shared.scene_path) {
        files.push(shared.scene_path.clone());
    }
    let changed = *lock(&shared.files) != files;
    if changed {
        *lock(&shared.files) = files;
        shared.files_version.fetch_add(1, Ordering::SeqCst);
    }
    // Exactly as the command line prints it.
    let loaded = loaded.map_err(|e| format!("error: {e}"))?;
    let mut scene = loaded.scene;
    let bounds = scene
        .shapes
        .iter()
        .map(|s| s.bounds())
        .filter(|b| b.is_finite())
        .fold(Aabb::EMPTY, Aabb::union);
    let file_view = View::of_camera(&scene.camera, bounds);
    *lock(&shared.file_view) = Some(file_view);
    if let Some(view) = request.view {
        scene.camera = view.camera()?;
    }
    let view = request.view.unwrap_or(file_view);
    let mut overrides = overrides(&request.controls, scene.width, scene.height)?;
    let aov = aov_view(&request.controls)?;
    if let Some(aovs) = aov {
        overrides.aovs = aovs;
    }
    let settings = overrides
        .apply(&mut scene)
        .map_err(|e| format!("error: {e}"))?;
    let output = scene.output;
    let prepared = lucent::threads::with_thread_pool(0, || Prepared::build(scene))
        .map_err(|e| e.to_string())?;
    let frame = Frame {
        shared,
        request,
        camera_line: view.yaml_line(),
        output,
    };

    let draft = Settings {
        width: (settings.width / 8).max(1),
        height: (settings.height / 8).max(1),
        spp: 1,
        aovs: AovSet::default(),
        ..settings.clone()
    };
    let Some(done) = frame.pass(&prepared, &draft, 0..1)? else {
        return Ok(());
    };
    frame.publish(&draft, done.film.pixels, &done.report.rays, 1, false)?;
    if request.draft {
        return Ok(());
    }

    if let Some(aovs) = aov {
        let Some(done) = frame.pass(&prepared, &settings, 0..settings.spp)? else {
            return Ok(());
        };
        let pixels = aov_pixels(&done.film, aovs);
        let shown = Output::default();
        let frame = Frame {
            output: shown,
            ..frame
        };
        return frame.publish(&settings, pixels, &done.report.rays, settings.spp, true);
    }

    let mut sums: Vec<PixelSums> = Vec::new();
    let mut rays = RayStats::default();
    let (mut start, mut batch) = (0u32, 1u32);
    while start < settings.spp {
        let end = start.saturating_add(batch).min(settings.spp);
        let Some(done) = frame.pass(&prepared, &settings, start..end)? else {
            return Ok(());
        };
        rays += done.report.rays;
        let (pixels, alpha) = match done.sums {
            // The whole range in one pass: the film is the finished image.
            None => (done.film.pixels, done.film.alpha),
            Some(more) => {
                if sums.is_empty() {
                    sums = more;
                } else {
                    for (sum, more) in sums.iter_mut().zip(&more) {
                        sum.merge(more);
                    }
                }
                render::resolve(&sums)
            }
        };
        let last = end == settings.spp;
        if last {
            *lock(&shared.finished) = Some(Arc::new(Finished {
                width: settings.width,
                height: settings.height,
                pixels: pixels.clone(),
                alpha: if output.alpha { alpha } else { Vec::new() },
                output,
            }));
        }
        frame.publish(&settings, pixels, &rays, end, last)?;
        start = end;
        batch = batch.saturating_mul(2);
    }
    Ok(())
}

/// One request's passes and the images they publish.
struct Frame<'a> {
    shared: &'a Shared,
    request: &'a Request,
    camera_line: String,
    output: Output,
}

/// How often a page hears of a pass's progress.
const PROGRESS_EVERY: Duration = Duration::from_millis(100);

impl Frame<'_> {
    /// Renders samples `samples` of every pixel; `None` when a newer request stopped it.
    fn pass(
        &self,
        prepared: &Prepared,
        settings: &Settings,
        samples: std::ops::Range<u32>,
    ) -> Result<Option<render::PartRender>, String> {
        let last_report = Mutex::new(Instant::now());
        let spp = settings.spp.max(1) as f64;
        let (first, count) = (samples.start as f64, samples.len() as f64);
        let progress = |done: usize, total: usize| {
            let mut last = lock(&last_report);
            if last.elapsed() < PROGRESS_EVERY && done < total {
                return;
            }
            *last = Instant::now();
            let fraction = (first + count * done as f64 / total.max(1) as f64) / spp;
            self.shared.send(
                serde_json::json!({ "kind": "progress", "fraction": fraction, "width": settings.width })
                    .to_string(),
            );
        };
        let part = Part {
            region: Region::full(settings.width, settings.height),
            samples,
        };
        let job = Job {
            progress: Some(&progress),
            stop: Some(&self.request.stop),
            without_coverage: !self.output.alpha,
            ..Job::default()
        };
        let done =
            render::render(prepared, settings, &part, job).map_err(|e| format!("error: {e}"))?;
        Ok(done.complete.then_some(done))
    }

    /// Encodes an image for the pages and tells them.
    fn publish(
        &self,
        settings: &Settings,
        pixels: Vec<Vec3>,
        rays: &RayStats,
        samples: u32,
        last: bool,
    ) -> Result<(), String> {
        if self.request.stop.load(Ordering::SeqCst) {
            return Ok(());
        }
        // The page shows 8 bits, opaque: the look of an 8-bit PNG with these settings.
        let shown = Output {
            bit_depth: 8,
            alpha: false,
            ..self.output
        };
        let png = image::encode(
            Format::Png,
            settings.width,
            settings.height,
            &pixels,
            None,
            &shown,
        )?;
        let report = RenderReport {
            rays: *rays,
            width: settings.width,
            height: settings.height,
            spp: samples,
            max_depth: settings.max_depth,
            ..RenderReport::default()
        };
        let stats: serde_json::Value =
            serde_json::from_str(&report.to_json()).unwrap_or(serde_json::Value::Null);
        let id = self.shared.frame_ids.fetch_add(1, Ordering::SeqCst) + 1;
        let event = serde_json::json!({
            "kind": "frame",
            "id": id,
            "width": settings.width,
            "height": settings.height,
            "samples": samples,
            "spp": settings.spp,
            "final": last,
            "camera": self.camera_line,
            "stats": stats,
        })
        .to_string();
        *lock(&self.shared.latest_png) = Some(Arc::new(png));
        *lock(&self.shared.latest_error) = None;
        let event = self.shared.send(event);
        *lock(&self.shared.latest_frame) = Some(event);
        Ok(())
    }
}

/// An AOV as a picture: depth scaled to its largest finite value, normals mapped from [-1, 1],
/// albedo as it is, ids as distinct colours.
fn aov_pixels(film: &lucent::film::Film, aovs: AovSet) -> Vec<Vec3> {
    if aovs.depth {
        let far = film
            .depth
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0f32, f32::max);
        let scale = if far > 0.0 { 1.0 / far } else { 1.0 };
        return film
            .depth
            .iter()
            .map(|&d| Vec3::splat(if d.is_finite() { d * scale } else { 1.0 }))
            .collect();
    }
    if aovs.normal {
        return film.normal.iter().map(|n| *n * 0.5 + 0.5).collect();
    }
    if aovs.albedo {
        return film.albedo.clone();
    }
    film.id
        .iter()
        .map(|&id| {
            if id < 0.0 || !id.is_finite() {
                return Vec3::ZERO;
            }
            // Golden-ratio hues: neighbouring ids get far-apart colours.
            let hue = (id * 0.618_034).fract();
            let channel = |offset: f32| 0.5 + 0.5 * (std::f32::consts::TAU * (hue + offset)).cos();
            Vec3::new(channel(0.0), channel(1.0 / 3.0), channel(2.0 / 3.0))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scale_sizes_both_sides_and_one_keeps_the_scene_size() {
        let controls = Controls {
            scale: Some(0.5),
            ..Controls::default()
        };
        let o = overrides(&controls, 801, 600).unwrap();
        assert_eq!((o.width, o.height), (Some(401), Some(300)));
        let o = overrides(&Controls::default(), 801, 600).unwrap();
        assert_eq!((o.width, o.height), (None, None));
        let bad = Controls {
            scale: Some(100.0),
            ..Controls::default()
        };
        assert!(overrides(&bad, 10, 10).is_err());
    }

    #[test]
    fn unknown_names_are_refused_with_what_was_expected() {
        let bad = Controls {
            integrator: Some("photon".into()),
            ..Controls::default()
        };
        assert!(overrides(&bad, 10, 10).is_err());
        let bad = Controls {
            aov: Some("../etc".into()),
            ..Controls::default()
        };
        assert!(aov_view(&bad).unwrap_err().contains("expected depth"));
    }
}
