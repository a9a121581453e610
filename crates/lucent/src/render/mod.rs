//! Rendering, the library's front door: every caller (the command line, the Python module, the
//! farm's workers) renders through [`render`] on a [`Prepared`] scene, or through the one-shot
//! [`render_scene`], with [`Settings`] made and checked once ([`Settings::sized`],
//! [`Settings::validate`]), the [`Part`] to compute (the whole image, a region, a range of
//! samples) and the [`Job`] that drives it (progress, cancel, checkpoints).
//!
//! The image is cut into 16-pixel tiles ([`tiles`]) that the thread pool's workers take in any
//! order; each pixel's samples are seeded from (pixel, sample, seed) ([`pixels`]), so the image
//! is bit-identical for any thread count, region split and sample split.

mod blocks;
mod frames;
mod job;
pub mod memory_estimate;
mod options;
mod pixels;
mod progressive;
mod settings;
mod tiles;

pub use frames::{frame_outputs, frame_path, FrameRange};
pub use job::{Job, PartRender, Progress, Release, TileData, TileStore};
pub use memory_estimate::{check_estimate, check_render, estimate_memory, MemoryEstimate};
pub use options::Overrides;
pub use pixels::resolve;
pub use settings::{parse_sample_range, Part, Region, RenderError, Settings, Tile, TILE};

use crate::accel::Accel;
use crate::scene::{Scene, ShapeColumn};
use crate::threads::with_thread_pool;
use std::time::Instant;

/// A scene made ready to render: its shapes moved into the BVH, which it owns with the rest of
/// the scene (camera, lights, materials, settings). Built once, rendered any number of times
/// (the Python module's scene, a farm worker's parts, the preview's frames).
pub struct Prepared {
    /// The scene without its shapes: they are in `accel`.
    scene: Scene,
    accel: Accel,
    build_seconds: f64,
}

impl Prepared {
    /// Moves the scene's shapes into a BVH built on the current thread pool (run it inside
    /// [`with_thread_pool`] to choose the threads).
    pub fn build(mut scene: Scene) -> Prepared {
        let start = Instant::now();
        let accel = Accel::from_shapes(std::mem::take(&mut scene.shapes));
        Prepared {
            scene,
            accel,
            build_seconds: start.elapsed().as_secs_f64(),
        }
    }

    /// The scene (its `shapes` are empty: they are in [`Prepared::accel`]).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn accel(&self) -> &Accel {
        &self.accel
    }

    /// Seconds the BVH build took.
    pub fn build_seconds(&self) -> f64 {
        self.build_seconds
    }

    /// The scene whole again, its shapes back in file order (to edit it, then build again).
    pub fn into_scene(self) -> Scene {
        let mut scene = self.scene;
        scene.shapes = self.accel.into_scene_shapes();
        scene
    }
}

/// Renders `part` of a prepared scene on a pool of `settings.threads` threads, driven by `job`.
/// The report has the ray statistics, sizes and render time (its build time is 0: the build was
/// [`Prepared::build`]'s).
pub fn render(
    prepared: &Prepared,
    settings: &Settings,
    part: &Part,
    job: Job,
) -> Result<PartRender, RenderError> {
    settings.validate()?;
    part.validate(&prepared.scene, settings)?;
    with_thread_pool(settings.threads, || match job.time_limit {
        Some(limit) => {
            progressive::render_for(&prepared.scene, &prepared.accel, settings, part, job, limit)
        }
        None => tiles::render_in(&prepared.scene, &prepared.accel, settings, part, job, None),
    })?
}

/// Builds and renders in one go, for a process that renders a scene once (the command line):
/// the memory estimate is checked first, the BVH is built on the render threads (moving the
/// scene's geometry into it), a small scene's film is made beside its build, and the scene is
/// freed as [`Job::release`] says. The scene's `shape_id` is dropped first unless the id AOV is
/// asked for.
pub fn render_scene(
    mut scene: Scene,
    settings: &Settings,
    part: &Part,
    job: Job,
) -> Result<PartRender, RenderError> {
    settings.validate()?;
    check_render(&scene, settings)?;
    part.validate(&scene, settings)?;
    // Only the id AOV reads the shapes' ids: without it they would hold 4 bytes per shape
    // through the build and the render for nothing (8 MiB of mount10's peak).
    if !settings.aovs.id {
        scene.shape_id = Vec::new();
    }
    let release = job.release;
    let (done, accel) = with_thread_pool(settings.threads, || {
        let start = Instant::now();
        let shapes = std::mem::take(&mut scene.shapes);
        // The scene is only rendered from here on: its material indices take 1 or 2 bytes
        // each instead of 4 through the build and the render, and its per-shape arrays follow
        // the shapes into slot order, so the BVH keeps no scene index (4 bytes per shape).
        scene.compact_shape_materials();
        let mut columns = scene.shape_columns_mut();
        let follow = |source: &[u32]| follow_shapes(&mut columns, source);
        // A small scene's build is short and holds little memory: the film is made beside it,
        // so its page faults overlap the build. A large build takes every thread, and its
        // peak memory would add the film's.
        let (accel, film) = if Accel::is_small_build(shapes.len()) {
            let (accel, film) = rayon::join(
                || Accel::from_shapes_in_slot_order(shapes, follow),
                || tiles::new_film(settings, part, job.without_coverage),
            );
            (accel, Some(film))
        } else {
            (Accel::from_shapes_in_slot_order(shapes, follow), None)
        };
        let build_seconds = start.elapsed().as_secs_f64();
        crate::memory::return_freed_memory();
        let mut done = match job.time_limit {
            Some(limit) => progressive::render_for(&scene, &accel, settings, part, job, limit)?,
            None => tiles::render_in(&scene, &accel, settings, part, job, film)?,
        };
        done.report.build_seconds = build_seconds;
        Ok::<_, RenderError>((done, accel))
    })??;
    match release {
        Release::Now => drop((scene, accel)),
        // Where no thread can be started the closure, and so the scene, is dropped right here.
        Release::InBackground => {
            let _ = std::thread::Builder::new().spawn(move || drop((scene, accel)));
        }
        // A large BVH is freed (a few large blocks, returned at once): the image's buffers then
        // reuse its memory instead of raising the peak (1 MiB of balls5's 17). The rest, the
        // shapes' own heap blocks included, is left to the exit.
        Release::AtExit => {
            if !Accel::is_small_build(accel.len()) {
                accel.free_leaving_shape_heaps();
            } else {
                std::mem::forget(accel);
            }
            std::mem::forget(scene);
        }
    }
    Ok(done)
}

/// Puts the scene's per-shape `columns` (empty ones aside) in the order the BVH put the shapes
/// in (`source`, [`Accel::from_shapes_in_slot_order`]); false, with nothing moved, when one has
/// another length than the shapes.
fn follow_shapes(columns: &mut [ShapeColumn<'_>], source: &[u32]) -> bool {
    use crate::accel::permute_in_place;
    if !columns
        .iter()
        .all(|c| c.is_empty() || c.len() == source.len())
    {
        return false;
    }
    for column in columns.iter_mut().filter(|c| !c.is_empty()) {
        match column {
            ShapeColumn::U8(c) => permute_in_place(c, source),
            ShapeColumn::U16(c) => permute_in_place(c, source),
            ShapeColumn::U32(c) => permute_in_place(c, source),
        }
    }
    true
}
