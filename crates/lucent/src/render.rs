//! Rendering: the image is cut into tiles that rayon's threads take in any order; each pixel's
//! samples are seeded from (pixel, sample, seed), so the image is bit-identical for any thread
//! count. Counters are per tile and summed at the end.

use crate::accel::Accel;
use crate::film::{AovSet, Film};
use crate::integrator::Integrator;
use crate::rng::Rng;
use crate::scene::Scene;
use crate::stats::{RayStats, RenderReport};
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

pub const TILE: u32 = 16;

#[derive(Clone, Debug)]
pub struct Settings {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel: 1 is the pixel centre; more are jittered over the pixel.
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
    render_in(&pool, scene, accel, settings, progress)
}

fn check(settings: &Settings) -> Result<(), RenderError> {
    let (width, height) = (settings.width, settings.height);
    if width == 0 || height == 0 || settings.spp == 0 || settings.max_depth == 0 {
        return Err(RenderError::Settings(format!(
            "width {width}, height {height}, spp {} and max depth {} must all be at least 1",
            settings.spp, settings.max_depth
        )));
    }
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
    let results: Vec<(Vec<Vec3>, Vec<crate::integrator::FirstHit>, RayStats)> =
        pool.install(|| {
            tiles
                .par_iter()
                // One tile per job: tiles differ widely in cost (glass, deep reflections), and
                // rayon's default splitting left a thread idle for a third of mount's render.
                .with_max_len(1)
                .map(|tile| {
                    let result = render_tile(&integrator, scene, settings, tile);
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if let Some(p) = progress {
                        p(n, tiles.len());
                    }
                    result
                })
                .collect()
        });
    let mut film = Film::new(width, height, settings.aovs);
    let mut rays = RayStats::default();
    for (tile, (pixels, first_hits, stats)) in tiles.iter().zip(results) {
        rays += stats;
        let tile_width = (tile.x1 - tile.x0) as usize;
        for (k, color) in pixels.into_iter().enumerate() {
            let x = tile.x0 as usize + k % tile_width;
            let y = tile.y0 as usize + k / tile_width;
            let index = y * width as usize + x;
            film.pixels[index] = color;
            if settings.aovs.any() {
                film.set_first_hit(index, &first_hits[k]);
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

fn render_tile(
    integrator: &Integrator,
    scene: &Scene,
    settings: &Settings,
    tile: &Tile,
) -> (Vec<Vec3>, Vec<crate::integrator::FirstHit>, RayStats) {
    let (width, height) = (settings.width, settings.height);
    let count = ((tile.x1 - tile.x0) * (tile.y1 - tile.y0)) as usize;
    let mut pixels = Vec::with_capacity(count);
    let mut first_hits = Vec::with_capacity(if settings.aovs.any() { count } else { 0 });
    let mut context = integrator.context();
    let inverse_spp = 1.0 / settings.spp as f32;
    for y in tile.y0..tile.y1 {
        for x in tile.x0..tile.x1 {
            let mut sum = Vec3::ZERO;
            let pixel = y as u64 * width as u64 + x as u64;
            if settings.spp == 1 {
                let ray = scene
                    .camera
                    .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
                context.begin_sample(pixel, 0, settings.seed);
                sum = integrator.eye(&ray, &mut context);
            } else {
                for sample in 0..settings.spp {
                    context.begin_sample(pixel, sample, settings.seed);
                    let mut rng = Rng::for_sample(pixel, sample, settings.seed);
                    let (jx, jy) = (rng.next_f32(), rng.next_f32());
                    let ray = scene
                        .camera
                        .ray(x as f32 + jx, y as f32 + jy, width, height);
                    sum += integrator.eye(&ray, &mut context);
                }
                sum *= inverse_spp;
            }
            if !sum.is_finite() {
                context.stats.nonfinite_pixels += 1;
                sum = Vec3::ZERO;
            }
            pixels.push(sum);
            if settings.aovs.any() {
                let ray = scene
                    .camera
                    .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
                first_hits.push(integrator.first_hit(&ray));
            }
        }
    }
    (pixels, first_hits, context.stats)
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
    let pool = thread_pool(settings.threads)?;
    let start = Instant::now();
    let accel = pool.install(|| Accel::from_shapes(std::mem::take(&mut scene.shapes)));
    let build_seconds = start.elapsed().as_secs_f64();
    let (film, mut report) = render_in(&pool, &scene, &accel, settings, progress)?;
    report.build_seconds = build_seconds;
    Ok((film, report))
}
