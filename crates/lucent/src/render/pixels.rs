//! Pixel samplers: how one tile's pixels are traced. One ray through each pixel centre (spp 1,
//! the SPD protocol), stratified jittered samples under a reconstruction filter (a filter wider
//! than a pixel makes the tile also trace the samples of a margin around it, counted in the ray
//! statistics), or POV-Ray's adaptive subdivision; see [`crate::sampling`]. Each pixel's samples
//! are seeded from (pixel, sample, seed), so the image is bit-identical for any thread count.

use super::job::TileData;
use super::settings::{Part, Settings, Tile};
use crate::film::{PixelSums, VarianceSums};
use crate::integrator::{Integrator, PathTracer};
use crate::rng::Rng;
use crate::sampling;
use crate::scene::Scene;
use crate::sequence::SampleStream;
use crate::stats::RayStats;
use glam::{Vec2, Vec3};

/// What one tile computed, and its ray counts.
pub(super) struct TileResult {
    pub data: TileData,
    pub stats: RayStats,
}

/// Traces eye rays for one tile.
struct Tracer<'a, 'b> {
    integrator: &'a Integrator<'b>,
    /// Set in path mode: samples are path-traced, their dimensions from a [`SampleStream`].
    path: Option<&'a PathTracer<'a, 'b>>,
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

    /// Sample `index` of pixel (x, y) path-traced: the image position and lens point are the
    /// stream's first two pairs (stratified over the pixel's samples by the sequence itself).
    #[inline]
    fn path_sample(&mut self, path: &PathTracer, x: u32, y: u32, index: u32) -> (Vec2, Vec3, f32) {
        let settings = self.settings;
        let pixel = y as u64 * settings.width as u64 + x as u64;
        let mut stream = SampleStream::new(pixel, index, settings.seed);
        let position = Vec2::new(x as f32, y as f32) + stream.next_2d();
        let lens = if self.scene.camera.has_lens() {
            stream.next_2d()
        } else {
            stream.skip_pair();
            Vec2::splat(0.5)
        };
        let ray = self.ray(position.x, position.y, lens);
        let hits = self.context.stats.eye_hits;
        let radiance = path.radiance(&ray, &mut stream, &mut self.context);
        let (radiance, coverage) = self.coverage(radiance, self.context.stats.eye_hits > hits);
        (position, radiance, coverage)
    }

    /// Sample `index` of pixel (x, y): its image position, radiance and coverage.
    #[inline]
    fn stratified_sample(&mut self, x: u32, y: u32, index: u32) -> (Vec2, Vec3, f32) {
        if let Some(path) = self.path {
            return self.path_sample(path, x, y, index);
        }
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

pub(super) fn render_tile(
    integrator: &Integrator,
    path: Option<&PathTracer>,
    scene: &Scene,
    settings: &Settings,
    part: &Part,
    tile: &Tile,
) -> TileResult {
    let (width, height) = (settings.width, settings.height);
    let count = tile.pixels();
    let mut tracer = Tracer {
        integrator,
        path,
        scene,
        settings,
        context: integrator.context(),
    };
    let mut sums = Vec::new();
    // Only filtered samples give a spread; a centre ray or adaptive corners give 0.
    let mut variance_sums =
        vec![VarianceSums::default(); if settings.aovs.variance { count } else { 0 }];
    let wants_variance = settings.aovs.variance.then_some(&mut variance_sums);
    let (mut pixels, mut alpha) = match scene.sampling.adaptive {
        // Path tracing samples every pixel through its filter, whatever spp (adaptive
        // subdivision is a Whitted device: noise would subdivide everywhere).
        _ if path.is_some() => {
            sums = filtered_sums(&mut tracer, tile, part.samples.clone(), wants_variance);
            resolve(&sums)
        }
        Some(adaptive) => adaptive_pixels(&mut tracer, tile, adaptive),
        None if settings.spp == 1 => centre_pixels(&mut tracer, tile),
        None => {
            sums = filtered_sums(&mut tracer, tile, part.samples.clone(), wants_variance);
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
    let mut first_hits = Vec::with_capacity(if settings.aovs.first_hit() { count } else { 0 });
    if settings.aovs.first_hit() {
        for y in tile.y0..tile.y1 {
            for x in tile.x0..tile.x1 {
                let ray = scene
                    .camera
                    .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
                first_hits.push(integrator.first_hit(&ray));
            }
        }
    }
    let variance = variance_sums.iter().map(VarianceSums::variance).collect();
    TileResult {
        data: TileData {
            pixels,
            alpha,
            sums,
            first_hits,
            variance,
            variance_sums,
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
            if x + 4 <= tile.x1 && y + 2 <= tile.y1 {
                active = 0xff;
            } else {
                for lane in 0..8 {
                    if x + lane % 4 < tile.x1 && y + lane / 4 < tile.y1 {
                        active |= 1 << lane;
                    }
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
    mut variance: Option<&mut Vec<VarianceSums>>,
) -> Vec<PixelSums> {
    let settings = tracer.settings;
    let filter = sampling::PreparedFilter::new(tracer.scene.sampling.filter);
    let margin = tracer.scene.sampling.filter.margin();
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
    // Each sample's filter weights toward the 2 m + 1 pixel columns and rows around its own
    // (m the margin), worked out once rather than for every pixel that gathers it: the weight
    // toward pixel x is the filter at the sample's offset from x's centre, the value the gather
    // would compute.
    let reach = 2 * margin as usize + 1;
    let mut weights = Vec::with_capacity(traced.len() * 2 * reach);
    for (k, &(position, _, _)) in traced.iter().enumerate() {
        let pixel = k / taken.max(1);
        let (nx, ny) = (
            rx0 + (pixel % region_width) as u32,
            ry0 + (pixel / region_width) as u32,
        );
        for d in 0..reach as u32 {
            let x = (nx + d) as f32 - margin as f32;
            weights.push(filter.weight(position.x - (x + 0.5)));
        }
        for d in 0..reach as u32 {
            let y = (ny + d) as f32 - margin as f32;
            weights.push(filter.weight(position.y - (y + 0.5)));
        }
    }
    let mut sums = Vec::with_capacity(tile.pixels());
    let mut per_index = vec![(Vec3::ZERO, 0.0f32, 0.0f32); taken];
    for y in tile.y0..tile.y1 {
        for x in tile.x0..tile.x1 {
            // Per sample index, its sum over the neighbourhood (a fixed order, the same in
            // every part), then one exact fixed-point addition per index.
            per_index.fill((Vec3::ZERO, 0.0, 0.0));
            for ny in y.saturating_sub(margin).max(ry0)..(y + margin + 1).min(ry1) {
                let row = (y + margin - ny) as usize;
                for nx in x.saturating_sub(margin).max(rx0)..(x + margin + 1).min(rx1) {
                    let column = (x + margin - nx) as usize;
                    let first = ((ny - ry0) as usize * region_width + (nx - rx0) as usize) * taken;
                    let neighbour = &traced[first..first + taken];
                    let neighbour_weights =
                        &weights[first * 2 * reach..(first + taken) * 2 * reach];
                    for ((sum, &(_, radiance, hit)), w) in per_index
                        .iter_mut()
                        .zip(neighbour)
                        .zip(neighbour_weights.chunks_exact(2 * reach))
                    {
                        let weight = w[column] * w[reach + row];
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
            if let Some(variance) = variance.as_deref_mut() {
                variance[sums.len()] = estimate_variance(&per_index);
            }
            sums.push(pixel);
        }
    }
    sums
}

/// The sums for the variance of a pixel's luminance estimate from its per-sample-index filtered
/// values (each index's weighted mean over the neighbourhood; indices without weight skipped).
fn estimate_variance(per_index: &[(Vec3, f32, f32)]) -> VarianceSums {
    let luminance = |c: Vec3| 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
    let mut sums = VarianceSums::default();
    for &(color, _, weight) in per_index {
        if weight > 0.0 {
            sums.add(luminance(color) as f64 / weight as f64);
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
