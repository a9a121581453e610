//! Acceleration structure build time: `Accel::from_shapes` (binned SAH BVH, collapse to a 4-wide
//! BVH, reorder of the shapes in place).
//!
//! * `random_triangles_1M`: 1,000,000 seeded random triangles (centres uniform in a 100^3 cube,
//!   edges up to 1 unit long). The time per iteration is the build time per million primitives.
//! * `teapot40`: the triangles and quads of `shared/scenes/spd/scale/teapot40.nff` (skipped if
//!   the file is missing).
//!
//! Each runs on rayon's current (global) pool, and inside dedicated 1-thread and 2-thread pools
//! (`ThreadPoolBuilder::install`), since the build parallelises its subtrees with `rayon::join`.
//! Each iteration builds from a fresh copy of the shapes; the copy (and dropping the result) is
//! outside the timing (`iter_batched`). Throughput is the primitive count: criterion reports
//! primitives per second.
//!
//! Run: `cargo bench -p lucent-bench --bench build`.

mod common;

use common::{load_spd, random_in_box, random_unit};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion, SamplingMode, Throughput};
use lucent::accel::Accel;
use lucent::rng::Rng;
use lucent::shape::{Shape, Triangle};
use lucent::Vec3;
use std::time::Duration;

fn random_triangles(count: usize) -> Vec<Shape> {
    let mut rng = Rng::new(21, 9);
    let mut shapes = Vec::with_capacity(count);
    while shapes.len() < count {
        let v0 = random_in_box(&mut rng, Vec3::ZERO, Vec3::splat(100.0));
        let v1 = v0 + random_unit(&mut rng) * rng.next_f32();
        let v2 = v0 + random_unit(&mut rng) * rng.next_f32();
        if let Some(t) = Triangle::new(v0, v1, v2) {
            shapes.push(Shape::Triangle(t));
        }
    }
    shapes
}

/// `measurement` is sized so that 10 builds fit (criterion runs at least `sample_size` iterations).
fn bench_shapes(c: &mut Criterion, name: &str, shapes: &[Shape], measurement: Duration) {
    let pools: Vec<(String, Option<rayon::ThreadPool>)> = std::iter::once((
        format!("current_pool_{}", rayon::current_num_threads()),
        None,
    ))
    .chain([1, 2].into_iter().map(|n| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("rayon pool");
        (format!("threads_{n}"), Some(pool))
    }))
    .collect();

    let mut group = c.benchmark_group(format!("build/{name}"));
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(measurement)
        .throughput(Throughput::Elements(shapes.len() as u64));
    for (label, pool) in &pools {
        group.bench_function(label.as_str(), |b| {
            b.iter_batched(
                || shapes.to_vec(),
                |shapes| match pool {
                    Some(pool) => pool.install(|| Accel::from_shapes(shapes)),
                    None => Accel::from_shapes(shapes),
                },
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

fn build(c: &mut Criterion) {
    let triangles = random_triangles(1_000_000);
    bench_shapes(
        c,
        "random_triangles_1M",
        &triangles,
        Duration::from_secs(15),
    );
    drop(triangles);

    if let Some(scene) = load_spd("scale/teapot40.nff") {
        bench_shapes(c, "teapot40", &scene.shapes, Duration::from_secs(3));
    }
}

criterion_group!(benches, build);
criterion_main!(benches);
