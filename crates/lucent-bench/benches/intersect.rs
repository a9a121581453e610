//! Ray-primitive intersection micro-benchmarks.
//!
//! Each benchmark runs one primitive's `intersect` over a pre-generated batch of seeded random rays,
//! exactly half of which hit (classified by the primitive itself when the batch is made) in a
//! shuffled order, so branch prediction cannot learn the pattern. Throughput is the batch size:
//! criterion reports intersection tests per second.
//!
//! Run: `cargo bench -p lucent-bench --bench intersect`.

mod common;

use common::{random_in_box, random_unit, shuffle};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use lucent::geometry::{orthonormal_basis, Aabb, Ray};
use lucent::rng::Rng;
use lucent::shape::{Cone, Polygon, Sphere, Triangle};
use lucent::Vec3;
use std::f32::consts::PI;
use std::hint::black_box;
use std::time::Duration;

const BATCH: usize = 1024;

/// `BATCH` rays, half of them hitting according to `hits`, shuffled. Origins lie on a sphere well
/// outside `bounds`; each ray aims at a random point in `bounds` grown by its largest extent on
/// every side, so hits and misses both come in a variety of angles and near misses.
fn batch(seed: u64, bounds: Aabb, hits: impl Fn(&Ray) -> bool) -> Vec<Ray> {
    let mut rng = Rng::new(seed, 7);
    let size = bounds.extent().max_element().max(1e-3);
    let centre = bounds.center();
    let (target_min, target_max) = (
        bounds.min - Vec3::splat(size),
        bounds.max + Vec3::splat(size),
    );
    let (mut hit, mut miss) = (Vec::with_capacity(BATCH / 2), Vec::with_capacity(BATCH / 2));
    let mut tries = 0usize;
    while hit.len() < BATCH / 2 || miss.len() < BATCH / 2 {
        tries += 1;
        assert!(
            tries < 10_000 * BATCH,
            "could not make a half-hitting batch (hits {}, misses {})",
            hit.len(),
            miss.len()
        );
        let origin = centre + random_unit(&mut rng) * (4.0 * size);
        let target = random_in_box(&mut rng, target_min, target_max);
        let Some(direction) = (target - origin).try_normalize() else {
            continue;
        };
        let ray = Ray::new(origin, direction);
        let list = if hits(&ray) { &mut hit } else { &mut miss };
        if list.len() < BATCH / 2 {
            list.push(ray);
        }
    }
    let mut rays = hit;
    rays.append(&mut miss);
    shuffle(&mut rng, &mut rays);
    rays
}

/// Runs `intersect` over every ray of the batch; returns the hit count so nothing is optimised away.
#[inline(always)]
fn count_hits<H>(rays: &[Ray], mut intersect: impl FnMut(&Ray) -> Option<H>) -> usize {
    let mut n = 0;
    for ray in rays {
        if intersect(black_box(ray)).is_some() {
            n += 1;
        }
    }
    n
}

/// A flat gear: `teeth` teeth of 4 vertices each (a concave polygon like the SPD gears' faces),
/// centred at `centre`, in the plane with normal `normal`.
fn gear(centre: Vec3, normal: Vec3, teeth: usize, inner: f32, outer: f32) -> Vec<Vec3> {
    let (a, b) = orthonormal_basis(normal.normalize());
    let step = 2.0 * PI / teeth as f32;
    let mut v = Vec::with_capacity(teeth * 4);
    for k in 0..teeth {
        let base = k as f32 * step;
        for (fraction, radius) in [(0.0, inner), (0.2, outer), (0.5, outer), (0.7, inner)] {
            let angle = base + fraction * step;
            v.push(centre + (a * angle.cos() + b * angle.sin()) * radius);
        }
    }
    v
}

fn intersect(c: &mut Criterion) {
    let mut group = c.benchmark_group("intersect");
    group
        .throughput(Throughput::Elements(BATCH as u64))
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));

    // Sphere.
    let sphere = Sphere::new(Vec3::new(0.5, -0.25, 1.0), 1.5);
    let rays = batch(1, sphere.bounds(), |r| sphere.intersect(r).is_some());
    group.bench_function("sphere", |b| {
        b.iter(|| count_hits(&rays, |r| sphere.intersect(r)))
    });

    // Triangle (watertight, Woop et al.).
    let triangle = Triangle::new(
        Vec3::new(-1.0, -0.5, 0.2),
        Vec3::new(1.2, -0.3, -0.4),
        Vec3::new(0.1, 1.1, 0.3),
    )
    .unwrap();
    let rays = batch(2, triangle.bounds(), |r| triangle.intersect(r).is_some());
    group.bench_function("triangle", |b| {
        b.iter(|| count_hits(&rays, |r| triangle.intersect(r)))
    });

    // Axis-aligned box (the BVH's slab test), with the inverse direction precomputed per ray as in
    // traversal.
    let aabb = Aabb::new(Vec3::new(-1.0, -0.5, -2.0), Vec3::new(1.5, 0.75, 0.5));
    let rays = batch(3, aabb, |r| {
        aabb.hit(r.origin, r.direction.recip(), r.t_min, r.t_max)
            .is_some()
    });
    let box_rays: Vec<(Vec3, Vec3, f32, f32)> = rays
        .iter()
        .map(|r| (r.origin, r.direction.recip(), r.t_min, r.t_max))
        .collect();
    group.bench_function("box", |b| {
        b.iter(|| {
            let mut n = 0usize;
            for ray in &box_rays {
                let &(origin, inverse, t_min, t_max) = black_box(ray);
                if aabb.hit(origin, inverse, t_min, t_max).is_some() {
                    n += 1;
                }
            }
            n
        })
    });

    // Cylinder: a cone with equal radii, along a tilted axis.
    let cylinder = Cone::new(
        Vec3::new(0.0, -1.0, 0.0),
        0.6,
        Vec3::new(0.3, 1.2, 0.4),
        0.6,
    )
    .unwrap();
    let rays = batch(4, cylinder.bounds(), |r| cylinder.intersect(r).is_some());
    group.bench_function("cylinder", |b| {
        b.iter(|| count_hits(&rays, |r| cylinder.intersect(r)))
    });

    // Truncated cone.
    let cone = Cone::new(
        Vec3::new(0.0, -1.0, 0.0),
        0.9,
        Vec3::new(0.3, 1.2, 0.4),
        0.2,
    )
    .unwrap();
    let rays = batch(5, cone.bounds(), |r| cone.intersect(r).is_some());
    group.bench_function("cone", |b| {
        b.iter(|| count_hits(&rays, |r| cone.intersect(r)))
    });

    // Polygons: a tilted quad (every edge tested) and a 144-vertex concave gear face (banded).
    let normal = Vec3::new(0.2, 0.3, 1.0).normalize();
    let (a, bb) = orthonormal_basis(normal);
    let quad = Polygon::new(vec![-a - bb, a * 1.2 - bb, a + bb * 0.9, -a * 0.8 + bb]).unwrap();
    let gear_polygon = Polygon::new(gear(Vec3::new(0.1, 0.2, -0.3), normal, 36, 0.8, 1.0)).unwrap();
    assert_eq!(gear_polygon.vertices().len(), 144);
    for (name, polygon, seed) in [("4", &quad, 6), ("144_concave", &gear_polygon, 7)] {
        let rays = batch(seed, polygon.bounds(), |r| polygon.intersect(r).is_some());
        group.bench_with_input(BenchmarkId::new("polygon", name), &rays, |b, rays| {
            b.iter(|| count_hits(rays, |r| polygon.intersect(r)))
        });
    }

    group.finish();
}

criterion_group!(benches, intersect);
criterion_main!(benches);
