//! Isosurface root finding: rays per second on one thread for a few typical functions.
//!
//! Each benchmark traces a batch of 20,000 seeded random rays (origins in a cube three times the
//! container's size, aimed at random points of the container) with `Isosurface::intersect`.
//! Throughput is the batch size, so `elem/s` is rays per second.
//!
//! Run: `cargo bench -p lucent-bench --bench isosurface`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use lucent::expr::Expression;
use lucent::geometry::{Aabb, Ray};
use lucent::rng::Rng;
use lucent::shape::{Container, Isosurface};
use lucent::Vec3;
use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

const BATCH: usize = 20_000;

fn bench_isosurface(c: &mut Criterion) {
    let cube = |half: f32| Container::Box(Aabb::new(Vec3::splat(-half), Vec3::splat(half)));
    let cases = [
        ("sphere", "x^2 + y^2 + z^2 - 1", cube(1.2)),
        (
            "gyroid_in_sphere",
            "sin(x)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)",
            Container::Sphere {
                center: Vec3::ZERO,
                radius: 3.0,
            },
        ),
        (
            "noise_blob",
            "x^2 + y^2 + z^2 - 1 + 0.4 * noise3d(3*x, 3*y, 3*z)",
            cube(1.6),
        ),
    ];
    let mut group = c.benchmark_group("isosurface");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .throughput(Throughput::Elements(BATCH as u64));
    for (name, text, container) in cases {
        let expression = Expression::parse(text, &[]).expect("a valid expression");
        let iso = Isosurface::new(Arc::new(expression), 0.0, container).expect("a valid container");
        let half = iso.bounds().extent().max_element() * 0.5;
        let mut rng = Rng::new(1, 0);
        let rays: Vec<Ray> = (0..BATCH)
            .map(|_| {
                let origin = rng.in_box(Vec3::splat(-3.0 * half), Vec3::splat(3.0 * half));
                let target = rng.in_box(Vec3::splat(-half), Vec3::splat(half));
                Ray::new(origin, (target - origin).normalize())
            })
            .collect();
        let hits = rays.iter().filter(|r| iso.intersect(r).is_some()).count();
        eprintln!("  {name}: {hits} of {BATCH} rays hit");
        group.bench_with_input(BenchmarkId::new("intersect", name), &rays, |b, rays| {
            b.iter(|| {
                rays.iter()
                    .filter(|r| iso.intersect(black_box(r)).is_some())
                    .count()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_isosurface);
criterion_main!(benches);
