//! How a render is driven and what it gives back: progress reports, an early stop, tiles already
//! done (from a checkpoint), a hook after each finished tile, when the scene is freed; the film,
//! the filter sums of a partial render, the statistics and the finished tiles.

use crate::film::{Film, FirstHit, PixelSums, VarianceSums};
use crate::stats::RenderReport;
use glam::Vec3;
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

/// Progress reports: (tiles done, tiles in all). Called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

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
    /// When [`render_scene`] frees the scene and its BVH.
    pub release: Release,
    /// Take the samples in passes and stop after the last whole pass that fits this time
    /// ([`super::progressive`]); None: every sample, however long.
    pub time_limit: Option<std::time::Duration>,
    /// The film keeps no coverage ([`Film::without_coverage`]): for a caller that writes no
    /// alpha channel (the tiles still compute it; only the film's copy is skipped).
    pub without_coverage: bool,
}

/// When [`render_scene`] frees the scene and its BVH (a large scene is thousands of frees).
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
    /// The variance AOV's sums where the part takes only some samples (with that AOV).
    pub variance_sums: Option<Vec<VarianceSums>>,
    pub report: RenderReport,
    /// Every tile finished (false when stopped early).
    pub complete: bool,
    /// The finished tiles (`Some`), by index in [`Part::tiles`]: their data with a
    /// [`Job::after_tile`] hook, empty markers without one.
    pub tiles: Vec<Option<TileData>>,
}

/// What one finished tile holds, row-major in the tile: pixels, their alpha, their filter sums
/// (only for a part of the samples) and the AOV hits (only with AOVs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TileData {
    pub pixels: Vec<Vec3>,
    pub alpha: Vec<f32>,
    pub sums: Vec<PixelSums>,
    pub first_hits: Vec<FirstHit>,
    /// Variance of each pixel's estimate, with the variance AOV.
    pub variance: Vec<f32>,
    /// Its sums, for a part of the samples (a pass of a time-limited render) with that AOV.
    pub variance_sums: Vec<VarianceSums>,
}
