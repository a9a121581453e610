//! Rendering: the image is cut into tiles that rayon's threads take in any order; each pixel's
//! samples are seeded from (pixel, sample, seed), so the image is bit-identical for any thread
//! count. Counters are per tile and summed at the end. How a pixel is sampled (centre ray,
//! stratified samples under a reconstruction filter, or adaptive subdivision) is described in
//! [`crate::sampling`]; a filter wider than a pixel makes each tile also trace the samples of a
//! margin around it, counted in the ray statistics.

use crate::accel::Accel;
use crate::film::{AovSet, Film, PixelSums};
use crate::integrator::Integrator;
use crate::rng::Rng;
use crate::sampling;
use crate::scene::Scene;
use crate::stats::{RayStats, RenderReport};
pub use crate::threads::{available_threads, with_thread_pool};
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

pub const TILE: u32 = 16;

#[derive(Clone, Debug)]
pub struct Settings {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel: 1 is the pixel centre; more are stratified over the pixel.
    pub spp: u32,
    pub max_depth: u32,
    /// Worker threads; 0 means all cores.
    pub threads: usize,
    pub seed: u64,
    pub aovs: AovSet,
}

impl Settings {
    pub fn for_scene(scene: &Scene) -> Settings {
        Settings {
            width: scene.width,
            height: scene.height,
            spp: scene.samples_per_pixel,
            max_depth: scene.max_depth,
            threads: 0,
            seed: 0,
            aovs: AovSet::default(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Threads(#[from] crate::threads::ThreadError),
    #[error("invalid render settings: {0}")]
    Settings(String),
    #[error("the render was cancelled")]
    Cancelled,
    #[error(transparent)]
    Limit(#[from] crate::limits::LimitError),
}

/// Progress reports: (tiles done, tiles in all). Called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// A rectangle of the image in pixels, half-open: columns x0..x1 and rows y0..y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Region {
    pub fn full(width: u32, height: u32) -> Region {
        Region {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        }
    }

    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    pub fn pixels(&self) -> usize {
        self.width() as usize * self.height() as usize
    }
}

/// What part of a render to compute: a region of the image and a range of each pixel's sample
/// indices (of `Settings::spp`). The whole render is the full region and samples 0..spp.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Part {
    pub region: Region,
    pub samples: std::ops::Range<u32>,
}

impl Part {
    pub fn whole(settings: &Settings) -> Part {
        Part {
            region: Region::full(settings.width, settings.height),
            samples: 0..settings.spp,
        }
    }

    /// Whether only some of the samples are taken, so pixels need their [`PixelSums`] to be
    /// combined later.
    pub fn partial_samples(&self, settings: &Settings) -> bool {
        self.samples != (0..settings.spp)
    }

    /// The tiles of the part: the image's 16-pixel grid clipped to the region, row by row. A
    /// checkpoint names tiles by their index here.
    pub fn tiles(&self) -> Vec<Tile> {
        let r = self.region;
        let (tx0, ty0) = (r.x0 / TILE, r.y0 / TILE);
        let (tx1, ty1) = (r.x1.div_ceil(TILE), r.y1.div_ceil(TILE));
        (ty0..ty1)
            .flat_map(|ty| {
                (tx0..tx1).map(move |tx| Tile {
                    x0: (tx * TILE).max(r.x0),
                    y0: (ty * TILE).max(r.y0),
                    x1: ((tx + 1) * TILE).min(r.x1),
                    y1: ((ty + 1) * TILE).min(r.y1),
                })
            })
            .collect()
    }
}

/// How a render is driven: progress, an early stop, tiles already done (from a checkpoint) and
/// a hook after each finished tile (to save checkpoints).
#[derive(Default)]
pub struct Job<'a> {
    pub progress: Option<Progress<'a>>,
    /// Checked before each tile: once set, no new tile starts.
    pub stop: Option<&'a AtomicBool>,
    /// Tiles finished earlier, by index in [`Part::tiles`]; empty or one entry per tile.
    pub done: Vec<Option<TileData>>,
    /// Called from a worker after it stored a finished tile. With a hook, the store (and
    /// [`PartRender::tiles`]) hold every finished tile's data, for checkpoints; without one,
    /// finished tiles are empty markers and their pixels are only in the film.
    pub after_tile: Option<&'a (dyn Fn(&TileStore) + Sync)>,
    /// When [`render_scene_part`] frees the scene and its BVH.
    pub release: Release,
    /// The film keeps no coverage ([`Film::without_coverage`]): for a caller that writes no
    /// alpha channel (the tiles still compute it; only the film's copy is skipped).
    pub without_coverage: bool,
}

/// When [`render_scene_part`] frees the scene and its BVH (thousands of frees: 2 ms on teapot).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Release {
    /// Before it returns.
    #[default]
    Now,
    /// On a thread of their own (not joined): a process that writes the image and goes on
    /// (the next frame of an animation) need not wait for the frees first.
    InBackground,
    /// At the exit: for a process that writes the image and exits, whose exit returns the
    /// memory without a free or a thread (a thread start costs about 0.1 ms on the benchmark
    /// VM). Only a large BVH is freed first, to make room for the image's buffers.
    AtExit,
}

/// The finished tiles of a running render, by index in [`Part::tiles`].
pub type TileStore = Mutex<Vec<Option<TileData>>>;

/// A render of a part: the film holds the region (unfinished tiles black), `sums` the pixels'
/// filter sums where the part takes only some samples.
pub struct PartRender {
    pub film: Film,
    pub sums: Option<Vec<PixelSums>>,
    pub report: RenderReport,
    /// Every tile finished (false when stopped early).
    pub complete: bool,
    /// The finished tiles (`Some`), by index in [`Part::tiles`]: their data with a
    /// [`Job::after_tile`] hook, empty markers without one.
    pub tiles: Vec<Option<TileData>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Tile {
    pub fn pixels(&self) -> usize {
        ((self.x1 - self.x0) * (self.y1 - self.y0)) as usize
    }
}

/// Renders `scene` with a prebuilt `accel`; fills in the ray statistics, sizes and render time.
pub fn render(
    scene: &Scene,
    accel: &Accel,
    settings: &Settings,
    progress: Option<Progress>,
) -> Result<(Film, RenderReport), RenderError> {
    check(settings)?;
    let job = Job {
        progress,
        ..Job::default()
    };
    let done = with_thread_pool(settings.threads, || {
        render_in(scene, accel, settings, &Part::whole(settings), job, None)
    })??;
    Ok((done.film, done.report))
}

/// Renders one part of the image with a prebuilt `accel`, driven by `job`.
pub fn render_part(
    scene: &Scene,
    accel: &Accel,
    settings: &Settings,
    part: &Part,
    job: Job,
) -> Result<PartRender, RenderError> {
    check(settings)?;
    check_part(scene, settings, part)?;
    with_thread_pool(settings.threads, || {
        render_in(scene, accel, settings, part, job, None)
    })?
}

/// As [`render`], stopping early with [`RenderError::Cancelled`] once `cancel` is set: tiles not
/// yet started are skipped (the Python module sets it on Ctrl-C).
pub fn render_cancellable(
    scene: &Scene,
    accel: &Accel,
    settings: &Settings,
    progress: Option<Progress>,
    cancel: &AtomicBool,
) -> Result<(Film, RenderReport), RenderError> {
    check(settings)?;
    let job = Job {
        progress,
        stop: Some(cancel),
        ..Job::default()
    };
    let done = with_thread_pool(settings.threads, || {
        render_in(scene, accel, settings, &Part::whole(settings), job, None)
    })??;
    if !done.complete {
        return Err(RenderError::Cancelled);
    }
    Ok((done.film, done.report))
}

fn check(settings: &Settings) -> Result<(), RenderError> {
    let (width, height) = (settings.width, settings.height);
    if width == 0 || height == 0 || settings.spp == 0 || settings.max_depth == 0 {
        return Err(RenderError::Settings(format!(
            "width {width}, height {height}, spp {} and max depth {} must all be at least 1",
            settings.spp, settings.max_depth
        )));
    }
    // Before any per-pixel buffer exists: an absurd size or depth is refused, not aborted on.
    crate::limits::check_settings(settings)?;
    Ok(())
}

/// A part must lie in the image and take a non-empty range of its samples; adaptive and
/// single-sample pixels have no sample indices to split.
pub fn check_part(scene: &Scene, settings: &Settings, part: &Part) -> Result<(), RenderError> {
    let r = part.region;
    if !(r.x0 < r.x1 && r.y0 < r.y1 && r.x1 <= settings.width && r.y1 <= settings.height) {
        return Err(RenderError::Settings(format!(
            "region {},{},{},{} is not a non-empty rectangle inside the {} x {} image \
             (x0,y0,x1,y1 with x0 < x1 <= width and y0 < y1 <= height)",
            r.x0, r.y0, r.x1, r.y1, settings.width, settings.height
        )));
    }
    let s = &part.samples;
    if !(s.start < s.end && s.end <= settings.spp) {
        return Err(RenderError::Settings(format!(
            "sample range {}..{} is not a non-empty range of 0..{} (the samples per pixel)",
            s.start, s.end, settings.spp
        )));
    }
    if part.partial_samples(settings) && scene.sampling.adaptive.is_some() {
        return Err(RenderError::Settings(
            "a sample range needs stratified sampling: adaptive sampling has no sample indices"
                .into(),
        ));
    }
    Ok(())
}

/// The film a render of `part` fills, its fresh pages faulted in on the current thread pool.
fn new_film(settings: &Settings, part: &Part, without_coverage: bool) -> Film {
    let region = part.region;
    let mut film = if without_coverage {
        Film::without_coverage(region.width(), region.height(), settings.aovs)
    } else {
        Film::new(region.width(), region.height(), settings.aovs)
    };
    film.fault_in();
    film
}

/// Renders on the current thread pool (callers run it inside [`with_thread_pool`]), into
/// `film` if one was made beforehand ([`new_film`]).
fn render_in(
    scene: &Scene,
    accel: &Accel,
    settings: &Settings,
    part: &Part,
    job: Job,
    film: Option<Film>,
) -> Result<PartRender, RenderError> {
    let threads = rayon::current_num_threads();
    let integrator = Integrator::new(scene, accel, settings.max_depth);
    let tiles = part.tiles();
    let keep_sums = part.partial_samples(settings);
    let mut done_before = job.done;
    if done_before.len() != tiles.len() {
        done_before = (0..tiles.len()).map(|_| None).collect();
    }
    let already = done_before.iter().filter(|t| t.is_some()).count();
    // Finished tiles go straight into the film; their own copies are kept only for a hook
    // (checkpoints read them), so a plain render does not hold its pixels twice.
    let keep_tiles = job.after_tile.is_some();
    let region = part.region;
    // The render's time includes making its film, where it was not made beforehand.
    let start = Instant::now();
    let mut film = film.unwrap_or_else(|| new_film(settings, part, job.without_coverage));
    let mut sums = keep_sums.then(|| vec![PixelSums::default(); region.pixels()]);
    for (tile, data) in tiles.iter().zip(done_before.iter_mut()) {
        if let Some(data) = data {
            place_tile(&mut film, &mut sums, region, tile, data);
            if !keep_tiles {
                *data = TileData::default();
            }
        }
    }
    let assembled = Mutex::new((film, sums));
    let store = Mutex::new(done_before);
    let done = AtomicUsize::new(already);
    let stopped = || job.stop.is_some_and(|s| s.load(Ordering::Relaxed));
    let todo: Vec<usize> = {
        let finished = store.lock().unwrap_or_else(|e| e.into_inner());
        (0..tiles.len())
            .filter(|&i| finished[i].is_none())
            .collect()
    };
    let stats: Vec<RayStats> = todo
        .par_iter()
        // One tile per job: tiles differ widely in cost (glass, deep reflections), and
        // rayon's default splitting left a thread idle for a third of mount's render.
        .with_max_len(1)
        .map(|&index| {
            if stopped() {
                return RayStats::default();
            }
            let mut result = render_tile(&integrator, scene, settings, part, &tiles[index]);
            if !keep_sums {
                result.data.sums = Vec::new();
            }
            {
                let mut assembled = assembled.lock().unwrap_or_else(|e| e.into_inner());
                let (film, sums) = &mut *assembled;
                place_tile(film, sums, region, &tiles[index], &result.data);
            }
            let data = if keep_tiles {
                result.data
            } else {
                TileData::default()
            };
            store.lock().unwrap_or_else(|e| e.into_inner())[index] = Some(data);
            if let Some(after) = job.after_tile {
                after(&store);
            }
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = job.progress {
                p(n, tiles.len());
            }
            result.stats
        })
        .collect();
    let render_seconds = start.elapsed().as_secs_f64();
    let finished = store.into_inner().unwrap_or_else(|e| e.into_inner());
    let (film, sums) = assembled.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut rays = RayStats::default();
    for s in stats {
        rays += s;
    }
    let complete = finished.iter().all(Option::is_some);
    let report = RenderReport {
        rays,
        primitives: accel.len() as u64,
        bvh_nodes: accel.node_count() as u64,
        threads: threads as u64,
        width: region.width(),
        height: region.height(),
        spp: settings.spp,
        max_depth: settings.max_depth,
        render_seconds,
        ..Default::default()
    };
    Ok(PartRender {
        film,
        sums,
        report,
        complete,
        tiles: finished,
    })
}

/// Copies a finished tile's pixels (and its filter sums, when the part keeps them) into the
/// film of `region`.
fn place_tile(
    film: &mut Film,
    sums: &mut Option<Vec<PixelSums>>,
    region: Region,
    tile: &Tile,
    data: &TileData,
) {
    let tile_width = (tile.x1 - tile.x0) as usize;
    let region_width = region.width() as usize;
    // The film index of the first pixel of each of the tile's rows.
    let row_start = |row: usize| {
        ((tile.y0 - region.y0) as usize + row) * region_width + (tile.x0 - region.x0) as usize
    };
    // Row by row (callers hold the film's lock, so this is the render's serial part).
    for (row, (pixels, alpha)) in data
        .pixels
        .chunks(tile_width)
        .zip(data.alpha.chunks(tile_width))
        .enumerate()
    {
        let start = row_start(row);
        film.pixels[start..start + pixels.len()].copy_from_slice(pixels);
        if let Some(into) = film.alpha.get_mut(start..start + alpha.len()) {
            into.copy_from_slice(alpha);
        }
    }
    let aovs = film.aovs.any();
    if !aovs && (sums.is_none() || data.sums.is_empty()) {
        return;
    }
    for k in 0..data.pixels.len() {
        let index = row_start(k / tile_width) + k % tile_width;
        if aovs {
            film.set_first_hit(index, &data.first_hits[k]);
        }
        if let (Some(sums), Some(s)) = (sums.as_mut(), data.sums.get(k)) {
            sums[index] = *s;
        }
    }
}

/// What one finished tile holds, row-major in the tile: pixels, their alpha, their filter sums
/// (only for a part of the samples) and the AOV hits (only with AOVs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TileData {
    pub pixels: Vec<Vec3>,
    pub alpha: Vec<f32>,
    pub sums: Vec<PixelSums>,
    pub first_hits: Vec<crate::film::FirstHit>,
}

/// What one tile computed, and its ray counts.
struct TileResult {
    data: TileData,
    stats: RayStats,
}

/// Traces eye rays for one tile.
struct Tracer<'a, 'b> {
    integrator: &'a Integrator<'b>,
    scene: &'a Scene,
    settings: &'a Settings,
    context: crate::integrator::Context,
}

impl Tracer<'_, '_> {
    /// Radiance and coverage (1 on a hit) of one eye ray; with an alpha channel, a miss is
    /// transparent black so the film is premultiplied.
    #[inline]
    fn sample(&mut self, ray: &crate::geometry::Ray) -> (Vec3, f32) {
        let hits = self.context.stats.eye_hits;
        let radiance = self.integrator.eye(ray, &mut self.context);
        self.coverage(radiance, self.context.stats.eye_hits > hits)
    }

    /// [`Tracer::sample`] for a ray whose closest hit is known.
    #[inline]
    fn sample_with_hit(
        &mut self,
        ray: &crate::geometry::Ray,
        found: Option<crate::accel::Hit>,
    ) -> (Vec3, f32) {
        let radiance = self.integrator.eye_with_hit(ray, found, &mut self.context);
        self.coverage(radiance, found.is_some())
    }

    #[inline]
    fn coverage(&self, radiance: Vec3, hit: bool) -> (Vec3, f32) {
        match (hit, self.scene.output.alpha) {
            (false, true) => (Vec3::ZERO, 0.0),
            _ => (radiance, hit as u32 as f32),
        }
    }

    /// The ray through image position (x, y) with a lens point from the unit square.
    #[inline]
    fn ray(&self, x: f32, y: f32, lens: Vec2) -> crate::geometry::Ray {
        let (width, height) = (self.settings.width, self.settings.height);
        self.scene
            .camera
            .ray_through_lens(x, y, width, height, lens)
    }

    /// Sample `index` of pixel (x, y): its image position, radiance and coverage.
    #[inline]
    fn stratified_sample(&mut self, x: u32, y: u32, index: u32) -> (Vec2, Vec3, f32) {
        let settings = self.settings;
        let pixel = y as u64 * settings.width as u64 + x as u64;
        let grid = sampling::strata(settings.spp);
        let mut rng = Rng::for_sample(pixel, index, settings.seed);
        let jitter = Vec2::new(rng.next_f32(), rng.next_f32());
        let position = Vec2::new(x as f32, y as f32) + sampling::stratified(index, grid, jitter);
        let lens = if self.scene.camera.has_lens() {
            let cell = sampling::permute(index, settings.spp, crate::rng::hash(pixel as u32));
            let jitter = Vec2::new(rng.next_f32(), rng.next_f32());
            sampling::stratified(cell, grid, jitter)
        } else {
            Vec2::splat(0.5)
        };
        let ray = self.ray(position.x, position.y, lens);
        self.context.begin_sample(pixel, index, settings.seed);
        let (radiance, coverage) = self.sample(&ray);
        (position, radiance, coverage)
    }

    /// A point of the adaptive grid: no jitter, so neighbouring pixels sharing a corner agree;
    /// a thin lens takes its lens point from a hash of the position.
    #[inline]
    fn point(&mut self, x: f32, y: f32) -> (Vec3, f32) {
        // Light samples, like the lens point, are keyed by the position: shared corners agree.
        let key = ((x.to_bits() as u64) << 32) | y.to_bits() as u64;
        self.context.begin_sample(key, 0, self.settings.seed);
        let lens = if self.scene.camera.has_lens() {
            let mut rng = Rng::for_sample(key, 0, self.settings.seed);
            Vec2::new(rng.next_f32(), rng.next_f32())
        } else {
            Vec2::splat(0.5)
        };
        let ray = self.ray(x, y, lens);
        self.sample(&ray)
    }

    /// Mean over the square at (x, y) of side `size` with corners `c` (top-left, top-right,
    /// bottom-left, bottom-right), subdividing where the corners differ.
    fn refine(
        &mut self,
        x: f32,
        y: f32,
        size: f32,
        c: [(Vec3, f32); 4],
        levels_left: u32,
        threshold: f32,
    ) -> (Vec3, f32) {
        let differs = (0..4).any(|i| {
            (i + 1..4).any(|j| {
                let d = c[i].0 - c[j].0;
                d.x.abs() + d.y.abs() + d.z.abs() > threshold || c[i].1 != c[j].1
            })
        });
        if levels_left == 0 || !differs {
            let color = (c[0].0 + c[1].0 + c[2].0 + c[3].0) * 0.25;
            let alpha = (c[0].1 + c[1].1 + c[2].1 + c[3].1) * 0.25;
            return (color, alpha);
        }
        let h = size * 0.5;
        let top = self.point(x + h, y);
        let left = self.point(x, y + h);
        let centre = self.point(x + h, y + h);
        let right = self.point(x + size, y + h);
        let bottom = self.point(x + h, y + size);
        let quads = [
            self.refine(
                x,
                y,
                h,
                [c[0], top, left, centre],
                levels_left - 1,
                threshold,
            ),
            self.refine(
                x + h,
                y,
                h,
                [top, c[1], centre, right],
                levels_left - 1,
                threshold,
            ),
            self.refine(
                x,
                y + h,
                h,
                [left, centre, c[2], bottom],
                levels_left - 1,
                threshold,
            ),
            self.refine(
                x + h,
                y + h,
                h,
                [centre, right, bottom, c[3]],
                levels_left - 1,
                threshold,
            ),
        ];
        let color = (quads[0].0 + quads[1].0 + quads[2].0 + quads[3].0) * 0.25;
        let alpha = (quads[0].1 + quads[1].1 + quads[2].1 + quads[3].1) * 0.25;
        (color, alpha)
    }
}

fn render_tile(
    integrator: &Integrator,
    scene: &Scene,
    settings: &Settings,
    part: &Part,
    tile: &Tile,
) -> TileResult {
    let (width, height) = (settings.width, settings.height);
    let count = tile.pixels();
    let mut tracer = Tracer {
        integrator,
        scene,
        settings,
        context: integrator.context(),
    };
    let mut sums = Vec::new();
    let (mut pixels, mut alpha) = match scene.sampling.adaptive {
        Some(adaptive) => adaptive_pixels(&mut tracer, tile, adaptive),
        None if settings.spp == 1 => centre_pixels(&mut tracer, tile),
        None => {
            sums = filtered_sums(&mut tracer, tile, part.samples.clone());
            resolve(&sums)
        }
    };
    for (color, a) in pixels.iter_mut().zip(&mut alpha) {
        if !color.is_finite() {
            tracer.context.stats.nonfinite_pixels += 1;
            *color = Vec3::ZERO;
        }
        if !a.is_finite() {
            *a = 0.0;
        }
    }
    let mut first_hits = Vec::with_capacity(if settings.aovs.any() { count } else { 0 });
    if settings.aovs.any() {
        for y in tile.y0..tile.y1 {
            for x in tile.x0..tile.x1 {
                let ray = scene
                    .camera
                    .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
                first_hits.push(integrator.first_hit(&ray));
            }
        }
    }
    TileResult {
        data: TileData {
            pixels,
            alpha,
            sums,
            first_hits,
        },
        stats: tracer.context.stats,
    }
}

/// Filtered pixels from their sums; a pixel with a non-finite sample becomes NaN here, to be
/// counted and blackened with the others.
pub fn resolve(sums: &[PixelSums]) -> (Vec<Vec3>, Vec<f32>) {
    sums.iter()
        .map(|s| s.resolve().unwrap_or((Vec3::NAN, 0.0)))
        .unzip()
}

/// One ray through each pixel centre (spp 1: the SPD protocol).
fn centre_pixels(tracer: &mut Tracer, tile: &Tile) -> (Vec<Vec3>, Vec<f32>) {
    let (width, height) = (tracer.settings.width, tracer.settings.height);
    let count = ((tile.x1 - tile.x0) * (tile.y1 - tile.y0)) as usize;
    let tile_width = (tile.x1 - tile.x0) as usize;
    let scene: &Scene = tracer.scene;
    let camera = &scene.camera;
    let ray_at = |x: u32, y: u32| camera.ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
    // 4 x 2 pixels at a time: the eye rays walk the tree together, then each pixel is shaded
    // (its sample begun first; only the shadow cache's statistics depend on the order).
    let mut pixels = vec![Vec3::ZERO; count];
    let mut alpha = vec![0.0f32; count];
    for y in (tile.y0..tile.y1).step_by(2) {
        for x in (tile.x0..tile.x1).step_by(4) {
            let block = camera
                .centre_rays_4x2(x, y, width, height)
                .unwrap_or_else(|| {
                    std::array::from_fn(|lane| ray_at(x + lane as u32 % 4, y + lane as u32 / 4))
                });
            // Lanes past the tile's edge hold rays too, but are not traced.
            let mut active = 0;
            for lane in 0..8 {
                if x + lane % 4 < tile.x1 && y + lane / 4 < tile.y1 {
                    active |= 1 << lane;
                }
            }
            let hits = tracer
                .integrator
                .eye_hits(&block, active, &mut tracer.context);
            for (lane, ray) in block.iter().enumerate() {
                if active & (1 << lane) == 0 {
                    continue;
                }
                let (px, py) = (x + lane as u32 % 4, y + lane as u32 / 4);
                let pixel = py as u64 * width as u64 + px as u64;
                tracer.context.begin_sample(pixel, 0, tracer.settings.seed);
                let k = (py - tile.y0) as usize * tile_width + (px - tile.x0) as usize;
                (pixels[k], alpha[k]) = tracer.sample_with_hit(ray, hits[lane]);
            }
        }
    }
    (pixels, alpha)
}

/// Stratified samples `samples` of the tile and of a margin around it as wide as the filter
/// reaches, then each pixel gathers the samples within the filter radius of its centre: per
/// sample index in f32, then over the indices in exact fixed point ([`PixelSums`]), so sums over
/// sample ranges merge to the bits of one render. The margin's samples are recomputed from their own seeds, so a pixel's value is the
/// same whichever tile (and thread) computed its neighbours.
fn filtered_sums(
    tracer: &mut Tracer,
    tile: &Tile,
    samples: std::ops::Range<u32>,
) -> Vec<PixelSums> {
    let settings = tracer.settings;
    let filter = tracer.scene.sampling.filter;
    let margin = filter.margin();
    let taken = samples.len();
    let (rx0, ry0) = (
        tile.x0.saturating_sub(margin),
        tile.y0.saturating_sub(margin),
    );
    let (rx1, ry1) = (
        (tile.x1 + margin).min(settings.width),
        (tile.y1 + margin).min(settings.height),
    );
    let region_width = (rx1 - rx0) as usize;
    let mut traced = Vec::with_capacity(region_width * (ry1 - ry0) as usize * taken);
    for y in ry0..ry1 {
        for x in rx0..rx1 {
            for index in samples.clone() {
                traced.push(tracer.stratified_sample(x, y, index));
            }
        }
    }
    let mut sums = Vec::with_capacity(tile.pixels());
    let mut per_index = vec![(Vec3::ZERO, 0.0f32, 0.0f32); taken];
    for y in tile.y0..tile.y1 {
        for x in tile.x0..tile.x1 {
            let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            // Per sample index, its sum over the neighbourhood (a fixed order, the same in
            // every part), then one exact fixed-point addition per index.
            per_index.fill((Vec3::ZERO, 0.0, 0.0));
            for ny in y.saturating_sub(margin).max(ry0)..(y + margin + 1).min(ry1) {
                for nx in x.saturating_sub(margin).max(rx0)..(x + margin + 1).min(rx1) {
                    let first = ((ny - ry0) as usize * region_width + (nx - rx0) as usize) * taken;
                    let neighbour = &traced[first..first + taken];
                    for (sum, &(position, radiance, hit)) in per_index.iter_mut().zip(neighbour) {
                        let offset = position - centre;
                        let weight = filter.weight(offset.x) * filter.weight(offset.y);
                        sum.0 += radiance * weight;
                        sum.1 += hit * weight;
                        sum.2 += weight;
                    }
                }
            }
            let mut pixel = PixelSums::default();
            for &(color, coverage, total) in &per_index {
                pixel.add(color, coverage, total);
            }
            sums.push(pixel);
        }
    }
    sums
}

/// POV-Ray's adaptive supersampling: a grid of the tile's pixel corners, then each pixel refines
/// where its corners differ.
fn adaptive_pixels(
    tracer: &mut Tracer,
    tile: &Tile,
    adaptive: sampling::Adaptive,
) -> (Vec<Vec3>, Vec<f32>) {
    let (columns, rows) = (
        (tile.x1 - tile.x0 + 1) as usize,
        (tile.y1 - tile.y0 + 1) as usize,
    );
    let mut corners = Vec::with_capacity(columns * rows);
    for y in tile.y0..=tile.y1 {
        for x in tile.x0..=tile.x1 {
            corners.push(tracer.point(x as f32, y as f32));
        }
    }
    let count = ((tile.x1 - tile.x0) * (tile.y1 - tile.y0)) as usize;
    let mut pixels = Vec::with_capacity(count);
    let mut alpha = Vec::with_capacity(count);
    for y in tile.y0..tile.y1 {
        for x in tile.x0..tile.x1 {
            let (i, j) = ((x - tile.x0) as usize, (y - tile.y0) as usize);
            let c = [
                corners[j * columns + i],
                corners[j * columns + i + 1],
                corners[(j + 1) * columns + i],
                corners[(j + 1) * columns + i + 1],
            ];
            let (color, a) = tracer.refine(
                x as f32,
                y as f32,
                1.0,
                c,
                adaptive.depth,
                adaptive.threshold,
            );
            pixels.push(color);
            alpha.push(a);
        }
    }
    (pixels, alpha)
}

/// Builds the acceleration structure and renders; fills in the build and render timings.
pub fn build_and_render(
    scene: &Scene,
    settings: &Settings,
    progress: Option<Progress>,
) -> Result<(Film, RenderReport), RenderError> {
    render_scene(scene.clone(), settings, progress)
}

/// As [`build_and_render`], moving the scene's geometry into the BVH instead of copying it.
/// The BVH is built on the render threads.
pub fn render_scene(
    scene: Scene,
    settings: &Settings,
    progress: Option<Progress>,
) -> Result<(Film, RenderReport), RenderError> {
    let job = Job {
        progress,
        ..Job::default()
    };
    let part = Part::whole(settings);
    let done = render_scene_part(scene, settings, &part, job)?;
    Ok((done.film, done.report))
}

/// As [`render_part`], building the BVH first (on the render threads, moving the scene's
/// geometry into it).
pub fn render_scene_part(
    mut scene: Scene,
    settings: &Settings,
    part: &Part,
    job: Job,
) -> Result<PartRender, RenderError> {
    check(settings)?;
    crate::limits::check_render(&scene, settings)?;
    check_part(&scene, settings, part)?;
    let release = job.release;
    let (done, accel) = with_thread_pool(settings.threads, || {
        let start = Instant::now();
        let shapes = std::mem::take(&mut scene.shapes);
        // A small scene's build runs on one thread and holds little memory: the film is made
        // beside it (its page faults were 1 to 2 ms of tetra's 20). A large build takes every
        // thread, and its peak memory would add the film's.
        let (accel, film) = if Accel::builds_on_one_thread(shapes.len()) {
            let (accel, film) = rayon::join(
                || Accel::from_shapes(shapes),
                || new_film(settings, part, job.without_coverage),
            );
            (accel, Some(film))
        } else {
            (Accel::from_shapes(shapes), None)
        };
        let build_seconds = start.elapsed().as_secs_f64();
        crate::memory::return_freed_memory();
        let mut done = render_in(&scene, &accel, settings, part, job, film)?;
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
        // reuse its memory instead of raising the peak (1 MiB of balls5's 17). The rest is
        // left to the exit.
        Release::AtExit => {
            if !Accel::builds_on_one_thread(accel.len()) {
                drop(accel);
            } else {
                std::mem::forget(accel);
            }
            std::mem::forget(scene);
        }
    }
    Ok(done)
}
