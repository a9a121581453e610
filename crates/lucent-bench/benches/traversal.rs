//! BVH traversal throughput, in rays per second on one thread.
//!
//! For each scene (teapot40: ~100k triangles and 1,600 quads; balls: 7,381 spheres and a quad) the
//! acceleration structure is built once, then three ray sets are traced, each pre-generated so only
//! traversal and intersection are timed:
//!
//! * `primary`: the scene camera's rays through the pixel centres of a 512x512 image, in scanline
//!   order (coherent), `Accel::intersect`.
//! * `primary_2x2`: the same rays in 2 x 2 blocks of pixels, four at a time with
//!   `Accel::intersect4`.
//! * `primary_4x2`: the same rays in 4 x 2 blocks of pixels, eight at a time with
//!   `Accel::intersect8` (what the renderer does for one sample a pixel).
//! * `random`: origins uniform in the scene's bounds, uniformly random directions (incoherent),
//!   `Accel::intersect`.
//! * `shadow`: segments between two random points in the scene's bounds, `Accel::occluded`.
//!
//! Throughput is the number of rays per iteration, so criterion reports rays per second. The
//! benchmark runs on the calling thread (no rayon). A scene file that is missing is reported and
//! skipped.
//!
//! Run: `cargo bench -p lucent-bench --bench traversal`.

mod common;

use common::{finite_bounds, load_spd, random_in_box, random_unit};
use criterion::measurement::WallTime;
use criterion::{
    criterion_group, criterion_main, BenchmarkGroup, Criterion, SamplingMode, Throughput,
};
use lucent::accel::Accel;
use lucent::geometry::Ray;
use lucent::rng::Rng;
use lucent::stats::RayStats;
use std::hint::black_box;
use std::time::Duration;

const SIZE: u32 = 512;
const RANDOM_RAYS: usize = 1 << 18;

struct RaySet {
    name: &'static str,
    rays: Vec<Ray>,
    shadow: bool,
    /// The rays in blocks of four, traced together (empty: one at a time).
    quads: Vec<[Ray; 4]>,
    /// The rays in blocks of eight, traced together.
    blocks: Vec<[Ray; 8]>,
}

fn ray_sets(scene: &lucent::scene::Scene) -> Vec<RaySet> {
    let camera = &scene.camera;
    let primary: Vec<Ray> = (0..SIZE)
        .flat_map(|y| {
            (0..SIZE).map(move |x| camera.ray(x as f32 + 0.5, y as f32 + 0.5, SIZE, SIZE))
        })
        .collect();

    let bounds = finite_bounds(&scene.shapes);
    let mut rng = Rng::new(11, 3);
    let random: Vec<Ray> = (0..RANDOM_RAYS)
        .map(|_| {
            Ray::new(
                random_in_box(&mut rng, bounds.min, bounds.max),
                random_unit(&mut rng),
            )
        })
        .collect();

    let mut rng = Rng::new(12, 5);
    let shadow: Vec<Ray> = (0..RANDOM_RAYS)
        .filter_map(|_| {
            let from = random_in_box(&mut rng, bounds.min, bounds.max);
            let to = random_in_box(&mut rng, bounds.min, bounds.max);
            let d = to - from;
            let length = d.length();
            (length > 0.0).then(|| Ray::with_range(from, d / length, 0.0, length))
        })
        .collect();

    let at = |x: u32, y: u32| primary[(y * SIZE + x) as usize];
    let quads: Vec<[Ray; 4]> = (0..SIZE / 2)
        .flat_map(|y| {
            (0..SIZE / 2).map(move |x| {
                let (x, y) = (2 * x, 2 * y);
                [at(x, y), at(x + 1, y), at(x, y + 1), at(x + 1, y + 1)]
            })
        })
        .collect();
    let blocks: Vec<[Ray; 8]> = (0..SIZE / 2)
        .flat_map(|y| {
            (0..SIZE / 4).map(move |x| {
                let (x, y) = (4 * x, 2 * y);
                std::array::from_fn(|lane| at(x + lane as u32 % 4, y + lane as u32 / 4))
            })
        })
        .collect();
    let set = |name, rays, shadow, quads, blocks| RaySet {
        name,
        rays,
        shadow,
        quads,
        blocks,
    };
    vec![
        set("primary", primary.clone(), false, Vec::new(), Vec::new()),
        set("primary_2x2", primary.clone(), false, quads, Vec::new()),
        set("primary_4x2", primary, false, Vec::new(), blocks),
        set("random", random, false, Vec::new(), Vec::new()),
        set("shadow", shadow, true, Vec::new(), Vec::new()),
    ]
}

/// Traces every ray; returns the number that hit and the statistics.
#[inline(always)]
fn trace(accel: &Accel, set: &RaySet) -> (usize, RayStats) {
    let mut stats = RayStats::default();
    let mut hits = 0usize;
    if !set.blocks.is_empty() {
        for block in &set.blocks {
            let found = accel.intersect8(black_box(block), 0xff, &mut stats);
            hits += found.iter().filter(|h| h.is_some()).count();
        }
    } else if !set.quads.is_empty() {
        for quad in &set.quads {
            let found = accel.intersect4(black_box(quad), 0b1111, &mut stats);
            hits += found.iter().filter(|h| h.is_some()).count();
        }
    } else if set.shadow {
        for ray in &set.rays {
            hits += accel.occluded(black_box(ray), &mut stats) as usize;
        }
    } else {
        for ray in &set.rays {
            hits += accel.intersect(black_box(ray), &mut stats).is_some() as usize;
        }
    }
    (hits, stats)
}

fn bench_scene(c: &mut Criterion, label: &str, relative: &str) {
    let Some(scene) = load_spd(relative) else {
        return;
    };
    let accel = Accel::build(&scene.shapes);
    let sets = ray_sets(&scene);

    // Context for the numbers: how much work each ray set is.
    for set in &sets {
        let (hits, stats) = trace(&accel, set);
        let n = set.rays.len() as f64;
        eprintln!(
            "{label}/{}: {} primitives, {} rays, {:.1}% hit, {:.1} BVH nodes and {:.1} intersection tests per ray",
            set.name,
            accel.len(),
            set.rays.len(),
            100.0 * hits as f64 / n,
            stats.bvh_nodes_visited as f64 / n,
            stats.intersection_tests as f64 / n,
        );
    }

    let mut group: BenchmarkGroup<WallTime> = c.benchmark_group(format!("traversal/{label}"));
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for set in &sets {
        group.throughput(Throughput::Elements(set.rays.len() as u64));
        group.bench_function(set.name, |b| b.iter(|| trace(&accel, set).0));
    }
    group.finish();
}

fn traversal(c: &mut Criterion) {
    bench_scene(c, "teapot40", "scale/teapot40.nff");
    bench_scene(c, "balls", "balls.nff");
}

criterion_group!(benches, traversal);
criterion_main!(benches);
