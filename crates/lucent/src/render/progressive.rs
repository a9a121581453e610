//! Time-limited rendering (`--time-limit`, [`Job::time_limit`]): the samples are taken in whole
//! passes over the image, 1, 2, 4, ... samples per pixel each, as many as the time allows; the
//! pixels' exact sums ([`PixelSums`]) add up across passes, so a path-traced image that stopped
//! after n samples is the bits of a render with `spp` n. A pass starts only when the time left
//! holds it at the speed measured so far; the render stops after its last whole pass. The
//! variance AOV's sums ([`VarianceSums`]) add up the same way.

use super::job::{Job, PartRender};
use super::pixels::resolve;
use super::settings::{Part, RenderError, Settings};
use super::tiles::render_in;
use crate::accel::Accel;
use crate::film::{PixelSums, VarianceSums};
use crate::scene::Scene;
use std::time::{Duration, Instant};

/// Renders `part` in passes until `limit` is used up or its samples are all taken.
pub(super) fn render_for(
    scene: &Scene,
    accel: &Accel,
    settings: &Settings,
    part: &Part,
    job: Job,
    limit: Duration,
) -> Result<PartRender, RenderError> {
    let start = Instant::now();
    let samples = part.samples.clone();
    let mut next = samples.start;
    let mut batch = 1u32;
    let mut result: Option<PartRender> = None;
    let mut sums: Vec<PixelSums> = Vec::new();
    let mut variance: Vec<VarianceSums> = Vec::new();
    while next < samples.end {
        let pass = Part {
            region: part.region,
            samples: next..next.saturating_add(batch).min(samples.end),
        };
        let pass_start = Instant::now();
        let pass_job = Job {
            progress: job.progress,
            stop: job.stop,
            without_coverage: job.without_coverage,
            ..Job::default()
        };
        let done = render_in(scene, accel, settings, &pass, pass_job, None)?;
        let taken = pass.samples.len() as u32;
        let per_sample = pass_start.elapsed().as_secs_f64() / taken as f64;
        let whole_part = result.is_none() && pass.samples == samples;
        match &mut result {
            None => {
                if let Some(pass_sums) = &done.sums {
                    sums = pass_sums.clone();
                }
                if let Some(pass_variance) = &done.variance_sums {
                    variance = pass_variance.clone();
                }
                result = Some(done);
            }
            Some(total) => {
                if let Some(pass_sums) = &done.sums {
                    for (sum, more) in sums.iter_mut().zip(pass_sums) {
                        sum.merge(more);
                    }
                }
                if let Some(pass_variance) = &done.variance_sums {
                    for (sum, more) in variance.iter_mut().zip(pass_variance) {
                        sum.merge(more);
                    }
                }
                total.report.rays += done.report.rays;
                total.complete &= done.complete;
            }
        }
        next = pass.samples.end;
        let total = result.as_ref().is_none_or(|r| r.complete);
        if whole_part || !total {
            break;
        }
        let left = limit.saturating_sub(start.elapsed()).as_secs_f64();
        let fits = (left / per_sample.max(1e-9)).floor().min(u32::MAX as f64) as u32;
        if fits == 0 {
            break;
        }
        batch = batch.saturating_mul(2).min(fits);
    }
    let Some(mut rendered) = result else {
        return Err(RenderError::Settings(
            "a time-limited render needs samples".into(),
        ));
    };
    if !sums.is_empty() {
        let (mut pixels, alpha) = resolve(&sums);
        let mut nonfinite = 0;
        for pixel in &mut pixels {
            if !pixel.is_finite() {
                *pixel = glam::Vec3::ZERO;
                nonfinite += 1;
            }
        }
        rendered.report.rays.nonfinite_pixels = nonfinite;
        rendered.film.pixels = pixels;
        if !rendered.film.alpha.is_empty() {
            rendered.film.alpha = alpha;
        }
        if !variance.is_empty() {
            rendered.film.variance = variance.iter().map(VarianceSums::variance).collect();
        }
        if part.partial_samples(settings) || next < samples.end {
            rendered.sums = Some(sums);
            rendered.variance_sums = (!variance.is_empty()).then_some(variance);
        } else {
            rendered.sums = None;
            rendered.variance_sums = None;
        }
    }
    rendered.report.spp = next - samples.start;
    rendered.report.render_seconds = start.elapsed().as_secs_f64();
    Ok(rendered)
}
