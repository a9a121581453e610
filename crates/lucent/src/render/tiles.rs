//! Tiles over threads: the part's tiles are taken by the current thread pool's workers in any
//! order, one tile per job (path tracing: a block of neighbouring tiles per job, sampled with one
//! margin, [`super::blocks`]); each finished tile is copied into the film under its lock.
//! Counters are per job and summed at the end, so the statistics do not depend on the schedule.

use super::blocks;
use super::job::{Job, PartRender, TileData};
use super::pixels::render_tile;
use super::settings::{Part, Region, Settings, Tile};
use super::RenderError;
use crate::accel::Accel;
use crate::film::{Film, PixelSums, VarianceSums};
use crate::integrator::{Integrator, PathTracer};
use crate::scene::Scene;
use crate::stats::{RayStats, RenderReport};
use crate::transport::IntegratorKind;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// The film a render of `part` fills, its fresh pages faulted in on the current thread pool.
pub(super) fn new_film(settings: &Settings, part: &Part, without_coverage: bool) -> Film {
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
pub(super) fn render_in(
    scene: &Scene,
    accel: &Accel,
    settings: &Settings,
    part: &Part,
    job: Job,
    film: Option<Film>,
) -> Result<PartRender, RenderError> {
    let threads = rayon::current_num_threads();
    let integrator = Integrator::new(scene, accel, settings.max_depth);
    let path = (settings.integrator == IntegratorKind::Path)
        .then(|| PathTracer::new(&integrator, settings.max_depth, settings.path));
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
    let mut sums = Sums {
        pixels: keep_sums.then(|| vec![PixelSums::default(); region.pixels()]),
        variance: (keep_sums && settings.aovs.variance)
            .then(|| vec![VarianceSums::default(); region.pixels()]),
    };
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
    // Path tracing samples every pixel through the filter: blocks share their margins.
    let side = if path.is_some() {
        let margin = scene.sampling.filter.margin();
        blocks::side(&tiles, threads, margin, part.samples.len())
    } else {
        1
    };
    let jobs = blocks::jobs(&tiles, &todo, side);
    let stats: Vec<RayStats> = jobs
        .par_iter()
        // One job per task: tiles differ widely in cost (glass, deep reflections), and
        // rayon's default splitting left a thread idle for a third of mount's render.
        .with_max_len(1)
        .map(|job_tiles| {
            if stopped() {
                return RayStats::default();
            }
            let block = job_tiles.rectangle;
            let mut result = render_tile(&integrator, path.as_ref(), scene, settings, part, &block);
            if !keep_sums {
                result.data.sums = Vec::new();
                result.data.variance_sums = Vec::new();
            }
            let single = job_tiles.tiles.len() == 1;
            for &index in &job_tiles.tiles {
                let tile = &tiles[index];
                let data = if single {
                    std::mem::take(&mut result.data)
                } else {
                    blocks::cut(&result.data, &block, tile)
                };
                {
                    let mut assembled = assembled.lock().unwrap_or_else(|e| e.into_inner());
                    let (film, sums) = &mut *assembled;
                    place_tile(film, sums, region, tile, &data);
                }
                let data = if keep_tiles {
                    data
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
        sums: sums.pixels,
        variance_sums: sums.variance,
        report,
        complete,
        tiles: finished,
    })
}

/// The part's exact sums, kept where it takes only some of the samples: the pixels' filter
/// sums and, with the variance AOV, its sums.
struct Sums {
    pixels: Option<Vec<PixelSums>>,
    variance: Option<Vec<VarianceSums>>,
}

/// Copies a finished tile's pixels (and its filter sums, when the part keeps them) into the
/// film of `region`.
fn place_tile(film: &mut Film, sums: &mut Sums, region: Region, tile: &Tile, data: &TileData) {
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
    if !aovs && (sums.pixels.is_none() || data.sums.is_empty()) {
        return;
    }
    for k in 0..data.pixels.len() {
        let index = row_start(k / tile_width) + k % tile_width;
        if let Some(first) = data.first_hits.get(k) {
            film.set_first_hit(index, first);
        }
        if let (Some(into), Some(&v)) = (film.variance.get_mut(index), data.variance.get(k)) {
            *into = v;
        }
        if let (Some(sums), Some(s)) = (sums.pixels.as_mut(), data.sums.get(k)) {
            sums[index] = *s;
        }
        if let (Some(sums), Some(s)) = (sums.variance.as_mut(), data.variance_sums.get(k)) {
            sums[index] = *s;
        }
    }
}
