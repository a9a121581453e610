//! Rendering: the image is cut into tiles that rayon's threads take in any order; each pixel's
//! samples are seeded from (pixel, sample, seed), so the image is bit-identical for any thread
//! count. Counters are per tile and summed at the end. How a pixel is sampled (centre ray,
//! stratified samples under a reconstruction filter, or adaptive subdivision) is described in
//! [`crate::sampling`]; a filter wider than a pixel makes each tile also trace the samples of a
//! margin around it, counted in the ray statistics.

use crate::accel::Accel;
use crate::film::{AovSet, Film};
use crate::integrator::Integrator;
use crate::rng::Rng;
use crate::sampling;
use crate::scene::Scene;
use crate::stats::{RayStats, RenderReport};
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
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
    #[error("could not start {threads} render threads: {message}")]
    Threads { threads: usize, message: String },
    #[error("invalid render settings: {0}")]
    Settings(String),
    #[error("the render was cancelled")]
    Cancelled,
    #[error(transparent)]
    Limit(#[from] crate::limits::LimitError),
}

/// Progress reports: (tiles done, tiles in all). Called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

struct Tile {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
}

/// Renders `scene` with a prebuilt `accel`; fills in the ray statistics, sizes and render time.
pub fn render(
    scene: &Scene,
    accel: &Accel,
    settings: &Settings,
    progress: Option<Progress>,
) -> Result<(Film, RenderReport), RenderError> {
    check(settings)?;
    let pool = thread_pool(settings.threads)?;
    render_in(&pool, scene, accel, settings, progress, None)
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
    let pool = thread_pool(settings.threads)?;
    render_in(&pool, scene, accel, settings, progress, Some(cancel))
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

fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, RenderError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RenderError::Threads {
            threads,
            message: e.to_string(),
        })
}

fn render_in(
    pool: &rayon::ThreadPool,
    scene: &Scene,
    accel: &Accel,
    settings: &Settings,
    progress: Option<Progress>,
    cancel: Option<&AtomicBool>,
) -> Result<(Film, RenderReport), RenderError> {
    let (width, height) = (settings.width, settings.height);
    let threads = pool.current_num_threads();
    let integrator = Integrator::new(scene, accel, settings.max_depth);
    let tiles: Vec<Tile> = (0..height.div_ceil(TILE))
        .flat_map(|ty| {
            (0..width.div_ceil(TILE)).map(move |tx| Tile {
                x0: tx * TILE,
                y0: ty * TILE,
                x1: ((tx + 1) * TILE).min(width),
                y1: ((ty + 1) * TILE).min(height),
            })
        })
        .collect();
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    let results: Option<Vec<TileResult>> = pool.install(|| {
        tiles
            .par_iter()
            // One tile per job: tiles differ widely in cost (glass, deep reflections), and
            // rayon's default splitting left a thread idle for a third of mount's render.
            .with_max_len(1)
            .map(|tile| {
                // A None stops the collection: tiles not yet started are never rendered.
                if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                    return None;
                }
                let result = render_tile(&integrator, scene, settings, tile);
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(p) = progress {
                    p(n, tiles.len());
                }
                Some(result)
            })
            .collect()
    });
    let results = results.ok_or(RenderError::Cancelled)?;
    let mut film = Film::new(width, height, settings.aovs);
    let mut rays = RayStats::default();
    for (tile, result) in tiles.iter().zip(results) {
        rays += result.stats;
        let tile_width = (tile.x1 - tile.x0) as usize;
        for (k, color) in result.pixels.into_iter().enumerate() {
            let x = tile.x0 as usize + k % tile_width;
            let y = tile.y0 as usize + k / tile_width;
            let index = y * width as usize + x;
            film.pixels[index] = color;
            film.alpha[index] = result.alpha[k];
            if settings.aovs.any() {
                film.set_first_hit(index, &result.first_hits[k]);
            }
        }
    }
    let report = RenderReport {
        rays,
        primitives: accel.len() as u64,
        bvh_nodes: accel.bvh.nodes.len() as u64,
        threads: threads as u64,
        width,
        height,
        spp: settings.spp,
        max_depth: settings.max_depth,
        render_seconds: start.elapsed().as_secs_f64(),
        ..Default::default()
    };
    Ok((film, report))
}

/// What one tile computed: pixels (row-major in the tile), their alpha, the AOV hits and counts.
struct TileResult {
    pixels: Vec<Vec3>,
    alpha: Vec<f32>,
    first_hits: Vec<crate::integrator::FirstHit>,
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
        let hit = self.context.stats.eye_hits > hits;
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
    tile: &Tile,
) -> TileResult {
    let (width, height) = (settings.width, settings.height);
    let count = ((tile.x1 - tile.x0) * (tile.y1 - tile.y0)) as usize;
    let mut tracer = Tracer {
        integrator,
        scene,
        settings,
        context: integrator.context(),
    };
    let (mut pixels, mut alpha) = match scene.sampling.adaptive {
        Some(adaptive) => adaptive_pixels(&mut tracer, tile, adaptive),
        None if settings.spp == 1 => centre_pixels(&mut tracer, tile),
        None => filtered_pixels(&mut tracer, tile),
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
        pixels,
        alpha,
        first_hits,
        stats: tracer.context.stats,
    }
}

/// One ray through each pixel centre (spp 1: the SPD protocol).
fn centre_pixels(tracer: &mut Tracer, tile: &Tile) -> (Vec<Vec3>, Vec<f32>) {
    let (width, height) = (tracer.settings.width, tracer.settings.height);
    let count = ((tile.x1 - tile.x0) * (tile.y1 - tile.y0)) as usize;
    let mut pixels = Vec::with_capacity(count);
    let mut alpha = Vec::with_capacity(count);
    for y in tile.y0..tile.y1 {
        for x in tile.x0..tile.x1 {
            let ray = tracer
                .scene
                .camera
                .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
            let pixel = y as u64 * width as u64 + x as u64;
            tracer.context.begin_sample(pixel, 0, tracer.settings.seed);
            let (color, a) = tracer.sample(&ray);
            pixels.push(color);
            alpha.push(a);
        }
    }
    (pixels, alpha)
}

/// Stratified samples of the tile and of a margin around it as wide as the filter reaches, then
/// each pixel gathers the samples within the filter radius of its centre. The margin's samples
/// are recomputed from their own seeds, so a pixel's value is the same whichever tile (and thread)
/// computed its neighbours.
fn filtered_pixels(tracer: &mut Tracer, tile: &Tile) -> (Vec<Vec3>, Vec<f32>) {
    let settings = tracer.settings;
    let filter = tracer.scene.sampling.filter;
    let margin = filter.margin();
    let spp = settings.spp as usize;
    let (rx0, ry0) = (
        tile.x0.saturating_sub(margin),
        tile.y0.saturating_sub(margin),
    );
    let (rx1, ry1) = (
        (tile.x1 + margin).min(settings.width),
        (tile.y1 + margin).min(settings.height),
    );
    let region_width = (rx1 - rx0) as usize;
    let mut samples = Vec::with_capacity(region_width * (ry1 - ry0) as usize * spp);
    for y in ry0..ry1 {
        for x in rx0..rx1 {
            for index in 0..settings.spp {
                samples.push(tracer.stratified_sample(x, y, index));
            }
        }
    }
    let count = ((tile.x1 - tile.x0) * (tile.y1 - tile.y0)) as usize;
    let mut pixels = Vec::with_capacity(count);
    let mut alpha = Vec::with_capacity(count);
    for y in tile.y0..tile.y1 {
        for x in tile.x0..tile.x1 {
            let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let (mut color, mut coverage, mut total) = (Vec3::ZERO, 0.0f32, 0.0f32);
            for ny in y.saturating_sub(margin).max(ry0)..(y + margin + 1).min(ry1) {
                for nx in x.saturating_sub(margin).max(rx0)..(x + margin + 1).min(rx1) {
                    let first = ((ny - ry0) as usize * region_width + (nx - rx0) as usize) * spp;
                    for &(position, radiance, hit) in &samples[first..first + spp] {
                        let offset = position - centre;
                        let weight = filter.weight(offset.x) * filter.weight(offset.y);
                        color += radiance * weight;
                        coverage += hit * weight;
                        total += weight;
                    }
                }
            }
            if total.abs() > 1e-12 {
                pixels.push(color / total);
                alpha.push(coverage / total);
            } else {
                pixels.push(Vec3::ZERO);
                alpha.push(0.0);
            }
        }
    }
    (pixels, alpha)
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
    mut scene: Scene,
    settings: &Settings,
    progress: Option<Progress>,
) -> Result<(Film, RenderReport), RenderError> {
    check(settings)?;
    crate::limits::check_render(&scene, settings)?;
    let pool = thread_pool(settings.threads)?;
    let start = Instant::now();
    let accel = pool.install(|| Accel::from_shapes(std::mem::take(&mut scene.shapes)));
    let build_seconds = start.elapsed().as_secs_f64();
    let (film, mut report) = render_in(&pool, &scene, &accel, settings, progress, None)?;
    report.build_seconds = build_seconds;
    Ok((film, report))
}
