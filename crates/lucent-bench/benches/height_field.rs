//! Height field traversal against sphere scenes: rays per second on one thread.
//!
//! A 4096 x 4096 fractal terrain (12 octaves of seeded value noise, heights up to 0.3 over the
//! unit square) is built once; three 512 x 512 camera views of it (oblique, top-down, low and
//! grazing) are traced with `HeightField::intersect` and `HeightField::occluded`. For comparison,
//! the same number of camera rays is traced through BVHs of 1,000 and 3,000 random spheres and
//! of the SPD `balls` scene (7,381 spheres), which the issue's "about the time of a few thousand
//! spheres" refers to. Throughput is the ray count, so `elem/s` is rays per second.
//!
//! Run: `cargo bench -p lucent-bench --bench height_field` (`HF_N=1024` for a smaller grid). Building
//! the 4096^2 grid takes a few seconds before the first benchmark.

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use lucent::accel::Accel;
use lucent::geometry::Ray;
use lucent::rng::{hash, Rng};
use lucent::shape::{HeightField, Shape, Sphere};
use lucent::stats::RayStats;
use lucent::Vec3;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Smooth value noise on the integer lattice: corners hashed from (cell, seed), blended with
/// smoothstep weights.
fn value_noise(x: f32, y: f32, seed: u32) -> f32 {
    let (ix, iy) = (x.floor(), y.floor());
    let (fx, fy) = (x - ix, y - iy);
    let corner = |dx: i32, dy: i32| {
        let h = hash(
            ((ix as i32 + dx) as u32).wrapping_mul(73_856_093)
                ^ ((iy as i32 + dy) as u32).wrapping_mul(19_349_663)
                ^ seed.wrapping_mul(83_492_791),
        );
        (h >> 8) as f32 / (1 << 24) as f32
    };
    let s = |t: f32| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (s(fx), s(fy));
    let a = corner(0, 0) + (corner(1, 0) - corner(0, 0)) * sx;
    let b = corner(0, 1) + (corner(1, 1) - corner(0, 1)) * sx;
    a + (b - a) * sy
}

/// An n x n fractal terrain: 12 octaves, each half the amplitude and twice the frequency.
fn fractal(n: usize) -> HeightField {
    let mut heights = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f32 / (n - 1) as f32, j as f32 / (n - 1) as f32);
            let (mut sum, mut amplitude, mut frequency) = (0.0, 0.5, 4.0);
            for octave in 0..12 {
                sum += amplitude * value_noise(x * frequency, y * frequency, octave);
                amplitude *= 0.5;
                frequency *= 2.0;
            }
            heights.push(0.3 * sum);
        }
    }
    HeightField::from_samples(n, n, heights).expect("a valid grid")
}

/// The rays of a size x size pinhole camera (z up) through the pixel centres, in scanline order.
fn camera_rays(eye: Vec3, target: Vec3, size: u32, fov_degrees: f32) -> Vec<Ray> {
    let forward = (target - eye).normalize();
    let right = forward.cross(Vec3::Z).normalize();
    let up = right.cross(forward);
    let half = (fov_degrees.to_radians() * 0.5).tan();
    let mut rays = Vec::with_capacity((size * size) as usize);
    for y in 0..size {
        for x in 0..size {
            let u = ((x as f32 + 0.5) / size as f32 * 2.0 - 1.0) * half;
            let v = (1.0 - (y as f32 + 0.5) / size as f32 * 2.0) * half;
            rays.push(Ray::new(eye, (forward + right * u + up * v).normalize()));
        }
    }
    rays
}

/// `count` random spheres filling [-1, 1]^3, sized so that they cover the view about equally.
fn random_spheres(count: usize) -> Accel {
    let mut rng = Rng::new(3, 3);
    let radius = 0.5 / (count as f32).cbrt();
    let shapes: Vec<Shape> = (0..count)
        .map(|_| {
            let c = rng.in_box(Vec3::splat(-1.0), Vec3::splat(1.0));
            Shape::Sphere(Sphere::new(c, radius))
        })
        .collect();
    Accel::build(&shapes)
}

fn hit_fraction(rays: &[Ray], mut trace: impl FnMut(&Ray) -> bool) -> f64 {
    rays.iter().filter(|r| trace(r)).count() as f64 / rays.len() as f64
}

fn bench_height_field(c: &mut Criterion) {
    let n: usize = std::env::var("HF_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(4096);
    let start = Instant::now();
    let field = fractal(n).with_smooth(true);
    eprintln!(
        "height field {n} x {n}: built in {:.2?}, {:.1} MB",
        start.elapsed(),
        field.memory_bytes() as f64 / 1e6
    );
    let views = [
        (
            "oblique",
            Vec3::new(0.5, -0.4, 0.8),
            Vec3::new(0.5, 0.5, 0.05),
            50.0,
        ),
        (
            "top_down",
            Vec3::new(0.5, 0.5, 1.5),
            Vec3::new(0.5, 0.51, 0.0),
            35.0,
        ),
        (
            "low",
            Vec3::new(0.5, 0.02, 0.2),
            Vec3::new(0.5, 1.0, 0.1),
            60.0,
        ),
    ];
    let mut group = c.benchmark_group(format!("height_field_{n}"));
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for (name, eye, target, fov) in views {
        let rays = camera_rays(eye, target, 512, fov);
        eprintln!(
            "  {name}: {:.1}% of the rays hit",
            100.0 * hit_fraction(&rays, |r| field.intersect(r).is_some())
        );
        group.throughput(Throughput::Elements(rays.len() as u64));
        group.bench_with_input(BenchmarkId::new("intersect", name), &rays, |b, rays| {
            b.iter(|| {
                rays.iter()
                    .filter(|r| field.intersect(black_box(r)).is_some())
                    .count()
            })
        });
        group.bench_with_input(BenchmarkId::new("occluded", name), &rays, |b, rays| {
            b.iter(|| rays.iter().filter(|r| field.occluded(black_box(r))).count())
        });
    }
    group.finish();

    // The comparison: the same number of camera rays through sphere BVHs.
    let mut group = c.benchmark_group("spheres");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let mut scenes = Vec::new();
    for count in [1000, 3000] {
        let rays = camera_rays(Vec3::new(0.0, -4.0, 0.5), Vec3::ZERO, 512, 35.0);
        scenes.push((format!("random_{count}"), random_spheres(count), rays));
    }
    if let Some(scene) = common::load_spd("balls.nff") {
        let rays: Vec<Ray> = (0..512u32)
            .flat_map(|y| (0..512u32).map(move |x| (x, y)))
            .map(|(x, y)| scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, 512, 512))
            .collect();
        scenes.push(("balls_7381".to_string(), Accel::build(&scene.shapes), rays));
    }
    for (name, accel, rays) in &scenes {
        let mut stats = RayStats::default();
        eprintln!(
            "  {name}: {:.1}% of the rays hit",
            100.0 * hit_fraction(rays, |r| accel.intersect(r, &mut stats).is_some())
        );
        group.throughput(Throughput::Elements(rays.len() as u64));
        group.bench_with_input(BenchmarkId::new("intersect", name), rays, |b, rays| {
            let mut stats = RayStats::default();
            b.iter(|| {
                rays.iter()
                    .filter(|r| accel.intersect(black_box(r), &mut stats).is_some())
                    .count()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_height_field);
criterion_main!(benches);
