//! The lucent half of the ray-for-ray comparison with Embree (`bench/embree/`): makes the ray
//! sets of a scene, traces them through lucent's BVH on 1 and 2 threads, and writes the scene's
//! triangles and spheres, the rays and lucent's hits for `embree_rays` to trace and check.
//!
//! Ray sets (every ray made here, once, so both tracers see the same floats):
//! * `primary`: the scene camera's rays through the pixel centres (`--size`, 512 x 512);
//! * `shadow`: from each primary hit toward the scene's first point light (any hit);
//! * `bounce`: from each primary hit, a cosine-distributed direction about the geometric
//!   normal on the side the ray came from (incoherent, what a path tracer's bounces are).
//!
//! Secondary rays start at the hit point moved 1e-4 x (1 + |p|) along the normal, with
//! `t_min = 0`, the same for both tracers.
//!
//! Usage: `lucent-rays SCENE OUT_DIR [--size N] [--repeat N] [--variants]` or
//! `lucent-rays --spheres N OUT_DIR [..]` (N random spheres in a unit cube, seeded).
//!
//! `--variants` times lucent's single-ray traversals against each other instead (on one
//! thread, the variants interleaved, thread CPU time as well as wall time, for a loaded
//! machine): single rays on the four-wide tree, on the eight-wide tree testing leaves shape
//! by shape, on the eight-wide tree testing triangles and spheres four at a time, and that
//! over a tree built with triangles weighed as four-at-a-time tests (the default); every
//! variant's hits must be the default's (up to the choice between hits at equal distances).
//! `--triangle-cost C` weighs the last variant's triangles at C instead.
//! Output: `geometry.bin`, `rays_SET.bin`, `lucent_hits_SET.bin` and `lucent.json` in OUT_DIR.

use lucent::accel::Accel;
use lucent::camera::Camera;
use lucent::geometry::{orthonormal_basis, Ray};
use lucent::light::LightKind;
use lucent::rng::Rng;
use lucent::shape::{Shape, Sphere};
use lucent::stats::RayStats;
use lucent::Vec3;
use rayon::prelude::*;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

const MISS: u32 = u32::MAX;
const CHUNK: usize = 256;

struct Options {
    scene: Option<PathBuf>,
    spheres: usize,
    out: PathBuf,
    size: u32,
    repeat: usize,
    variants: bool,
    /// The weighed variant's triangle cost (`--triangle-cost`).
    triangle_cost: f32,
}

fn parse_options() -> Result<Options, String> {
    let mut args = std::env::args().skip(1);
    let mut positional = Vec::new();
    let (mut spheres, mut size, mut repeat) = (0usize, 512u32, 5usize);
    let mut variants = false;
    let mut triangle_cost = lucent::accel::TRIANGLE_BLOCK_COST;
    while let Some(arg) = args.next() {
        if arg == "--variants" {
            variants = true;
            continue;
        }
        if arg == "--triangle-cost" {
            match args.next().and_then(|v| v.parse::<f32>().ok()) {
                Some(cost) if cost > 0.0 => triangle_cost = cost,
                _ => return Err("--triangle-cost takes a positive number".into()),
            }
            continue;
        }
        let mut value = |name: &str| {
            args.next()
                .and_then(|v| v.parse::<usize>().ok())
                .ok_or(format!("{name} takes a positive integer"))
        };
        match arg.as_str() {
            "--spheres" => spheres = value("--spheres")?,
            "--size" => size = value("--size")? as u32,
            "--repeat" => repeat = value("--repeat")?.max(1),
            _ => positional.push(PathBuf::from(arg)),
        }
    }
    let usage = "usage: lucent-rays (SCENE | --spheres N) OUT_DIR [--size N] [--repeat N] \
                 [--variants [--triangle-cost C]]";
    let (scene, out) = match (spheres, positional.len()) {
        (0, 2) => (Some(positional[0].clone()), positional[1].clone()),
        (n, 1) if n > 0 => (None, positional[0].clone()),
        _ => return Err(usage.into()),
    };
    Ok(Options {
        scene,
        spheres,
        out,
        size,
        repeat,
        variants,
        triangle_cost,
    })
}

/// `n` spheres of radius 0.5 / cbrt(n) .. 1.5 / cbrt(n) at seeded random places in the unit
/// cube, seen from a camera in front, lit from above.
fn random_spheres(n: usize) -> (Vec<Shape>, Camera, Vec3) {
    let mut rng = Rng::new(2026, 12);
    let scale = 1.0 / (n as f32).cbrt();
    let shapes = (0..n)
        .map(|_| {
            let center = rng.in_box(Vec3::ZERO, Vec3::ONE);
            Shape::Sphere(Sphere::new(center, scale * (0.5 + rng.next_f32())))
        })
        .collect();
    let camera = Camera::look_at(Vec3::new(0.5, -1.6, 0.5), Vec3::splat(0.5), Vec3::Z, 45.0);
    let Ok(camera) = camera else {
        unreachable!("a fixed camera that looks along +y with up +z")
    };
    (shapes, camera, Vec3::new(0.3, 0.2, 2.5))
}

/// The shapes Embree is given too (triangles, polygons, spheres seen from outside), and how
/// many others were left out: lucent alone would trace those (a ring's cylinders, a plane),
/// and the two would not trace the same scene.
fn comparable(shapes: Vec<Shape>) -> (Vec<Shape>, usize) {
    let all = shapes.len();
    let kept: Vec<Shape> = shapes
        .into_iter()
        .filter(|shape| match shape {
            Shape::Triangle(_) | Shape::Polygon(_) => true,
            Shape::Sphere(s) => !s.inside_only,
            _ => false,
        })
        .collect();
    let left_out = all - kept.len();
    (kept, left_out)
}

/// The scene's triangles (polygons as fans) and spheres with their scene indices, for Embree.
struct Geometry {
    triangles: Vec<[Vec3; 3]>,
    triangle_shape: Vec<u32>,
    spheres: Vec<[f32; 4]>,
    sphere_shape: Vec<u32>,
    skipped: usize,
}

fn geometry(shapes: &[Shape]) -> Geometry {
    let mut g = Geometry {
        triangles: Vec::new(),
        triangle_shape: Vec::new(),
        spheres: Vec::new(),
        sphere_shape: Vec::new(),
        skipped: 0,
    };
    for (index, shape) in shapes.iter().enumerate() {
        match shape {
            Shape::Triangle(t) => {
                g.triangles.push(t.vertices());
                g.triangle_shape.push(index as u32);
            }
            Shape::Polygon(p) => {
                let v = p.vertices();
                for i in 1..v.len() - 1 {
                    g.triangles.push([v[0], v[i], v[i + 1]]);
                    g.triangle_shape.push(index as u32);
                }
            }
            Shape::Sphere(s) if !s.inside_only => {
                g.spheres
                    .push([s.center.x, s.center.y, s.center.z, s.radius]);
                g.sphere_shape.push(index as u32);
            }
            _ => g.skipped += 1,
        }
    }
    g
}

fn with_pool<R: Send>(threads: usize, work: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map(|pool| pool.install(work))
        .unwrap_or_else(|e| {
            eprintln!("lucent-rays: no thread pool of {threads}: {e}");
            std::process::exit(1)
        })
}

/// Closest hits (scene index, t) of `rays`, or whether each is occluded (t = 1 or 0).
fn trace(accel: &Accel, rays: &[Ray], shadow: bool, out: &mut [(u32, f32)]) {
    let scene_index = accel.scene_indices();
    out.par_chunks_mut(CHUNK)
        .zip(rays.par_chunks(CHUNK))
        .for_each(|(hits, rays)| {
            let mut stats = RayStats::default();
            for (hit, ray) in hits.iter_mut().zip(rays) {
                *hit = if shadow {
                    let blocked = accel.occluded(ray, &mut stats);
                    (blocked as u32, blocked as u32 as f32)
                } else {
                    match accel.intersect(ray, &mut stats) {
                        Some(h) => (scene_index[h.primitive as usize], h.t),
                        None => (MISS, f32::INFINITY),
                    }
                };
            }
        });
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn write_all(path: &Path, bytes: &[u8]) {
    let written = File::create(path).and_then(|f| {
        let mut w = BufWriter::new(f);
        w.write_all(bytes)?;
        w.flush()
    });
    if let Err(e) = written {
        eprintln!("lucent-rays: {}: {e}", path.display());
        std::process::exit(1);
    }
}

fn floats(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

fn words(values: impl IntoIterator<Item = u32>) -> Vec<u8> {
    values.into_iter().flat_map(u32::to_le_bytes).collect()
}

fn write_geometry(path: &Path, g: &Geometry) {
    let mut bytes = words([g.triangles.len() as u32, g.spheres.len() as u32]);
    bytes.extend(floats(
        g.triangles
            .iter()
            .flat_map(|t| t.iter().flat_map(|v| v.to_array())),
    ));
    bytes.extend(words(g.triangle_shape.iter().copied()));
    bytes.extend(floats(g.spheres.iter().flatten().copied()));
    bytes.extend(words(g.sphere_shape.iter().copied()));
    write_all(path, &bytes);
}

fn write_rays(path: &Path, rays: &[Ray]) {
    let mut bytes = words([rays.len() as u32]);
    bytes.extend(floats(rays.iter().flat_map(|r| {
        let (o, d) = (r.origin, r.direction);
        [o.x, o.y, o.z, r.t_min, d.x, d.y, d.z, r.t_max]
    })));
    write_all(path, &bytes);
}

fn write_hits(path: &Path, hits: &[(u32, f32)]) {
    let mut bytes = words(hits.iter().map(|h| h.0));
    bytes.extend(floats(hits.iter().map(|h| h.1)));
    write_all(path, &bytes);
}

/// Shadow and bounce rays from the primary hits (a miss makes no secondary ray).
fn secondary_rays(
    shapes: &[Shape],
    primary: &[Ray],
    hits: &[(u32, f32)],
    light: Vec3,
) -> (Vec<Ray>, Vec<Ray>) {
    let (mut shadow, mut bounce) = (Vec::new(), Vec::new());
    let mut rng = Rng::new(7, 1);
    for (ray, &(shape, t)) in primary.iter().zip(hits) {
        if shape == MISS {
            continue;
        }
        let point = ray.at(t);
        let shape = &shapes[shape as usize];
        let local = shape.intersect(ray);
        let Some(local) = local.filter(|l| (l.t - t).abs() <= 1e-4 * t.max(1.0)) else {
            continue;
        };
        let mut normal = shape.surface(ray, &local).geometric_normal;
        if normal.dot(ray.direction) > 0.0 {
            normal = -normal;
        }
        let origin = point + normal * (1e-4 * (1.0 + point.abs().max_element()));
        let to_light = light - origin;
        let distance = to_light.length();
        if distance > 0.0 {
            shadow.push(Ray::with_range(origin, to_light / distance, 0.0, distance));
        }
        // Cosine-distributed about the normal (Malley's method).
        let (u, v) = (rng.next_f32(), rng.next_f32());
        let (radius, angle) = (u.sqrt(), std::f32::consts::TAU * v);
        let (tx, ty) = orthonormal_basis(normal);
        let z = (1.0 - u).max(0.0).sqrt();
        let direction = tx * (radius * angle.cos()) + ty * (radius * angle.sin()) + normal * z;
        bounce.push(Ray::new(origin, direction.normalize()));
    }
    (shadow, bounce)
}

/// CPU seconds of the calling thread (Linux; wall-clock elsewhere), immune to the time a
/// loaded machine takes the thread off its core.
fn thread_cpu_seconds() -> f64 {
    #[cfg(target_os = "linux")]
    {
        #[repr(C)]
        struct Timespec {
            seconds: i64,
            nanoseconds: i64,
        }
        extern "C" {
            fn clock_gettime(clock: i32, time: *mut Timespec) -> i32;
        }
        const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
        let mut time = Timespec {
            seconds: 0,
            nanoseconds: 0,
        };
        // SAFETY: clock_gettime writes one timespec (two 64-bit fields on 64-bit Linux).
        if unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut time) } == 0 {
            return time.seconds as f64 + time.nanoseconds as f64 * 1e-9;
        }
    }
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// The statistics of tracing `rays` one at a time on this thread.
fn stats_of(accel: &Accel, rays: &[Ray], shadow: bool) -> RayStats {
    let mut stats = RayStats::default();
    for ray in rays {
        if shadow {
            accel.occluded(ray, &mut stats);
        } else {
            accel.intersect(ray, &mut stats);
        }
    }
    stats
}

/// `--variants`: each ray set through each traversal variant on one thread, interleaved.
fn compare_variants(
    shapes: &[Shape],
    sets: &[(&str, &Vec<Ray>, bool)],
    repeat: usize,
    triangle_cost: f32,
) -> String {
    let names = [
        "four-wide",
        "eight-wide",
        "eight-wide-simd",
        "eight-wide-simd-weighed",
    ];
    let accels: Vec<Accel> = [
        (false, false, 1.0),
        (true, false, 1.0),
        (true, true, 1.0),
        (true, true, triangle_cost),
    ]
    .into_iter()
    .map(|(eight, simd, cost)| Accel::for_benchmark(shapes.to_vec(), eight, simd, cost))
    .collect();
    let mut report = String::new();
    for (set, rays, is_shadow) in sets {
        let mut reference = vec![(MISS, 0.0); rays.len()];
        trace(&accels[3], rays, *is_shadow, &mut reference);
        let mut cpu = vec![Vec::new(); accels.len()];
        let mut wall = vec![Vec::new(); accels.len()];
        let mut tied = vec![0usize; accels.len()];
        for _ in 0..repeat {
            for (k, accel) in accels.iter().enumerate() {
                let mut hits = vec![(MISS, 0.0); rays.len()];
                let (c, w) = with_pool(1, || {
                    let (c0, w0) = (thread_cpu_seconds(), Instant::now());
                    trace(accel, rays, *is_shadow, &mut hits);
                    (thread_cpu_seconds() - c0, w0.elapsed().as_secs_f64())
                });
                // The same primitive at the same distance, or a tie: another one at exactly
                // the same distance (a shared edge, where another tree tests another first).
                let ties = hits
                    .iter()
                    .zip(&reference)
                    .filter(|(a, b)| a.0 != b.0)
                    .count();
                let differ = hits
                    .iter()
                    .zip(&reference)
                    .filter(|(a, b)| a.1.to_bits() != b.1.to_bits())
                    .count();
                if differ > 0 {
                    eprintln!(
                        "lucent-rays: {set}: {differ} of {} hits of {} differ",
                        rays.len(),
                        names[k]
                    );
                    std::process::exit(1);
                }
                tied[k] = ties;
                cpu[k].push(c);
                wall[k].push(w);
            }
        }
        for (k, accel) in accels.iter().enumerate() {
            let stats = stats_of(accel, rays, *is_shadow);
            let per_ray = |count: u64| count as f64 / rays.len().max(1) as f64;
            report += &format!(
                ", \"{set}_{}_nodes_per_ray\": {:.2}, \"{set}_{}_tests_per_ray\": {:.2}, \"{set}_{}_ties\": {}",
                names[k],
                per_ray(stats.bvh_nodes_visited),
                names[k],
                per_ray(stats.intersection_tests),
                names[k],
                tied[k]
            );
        }
        for k in 0..accels.len() {
            let n = rays.len() as f64 / 1e6;
            report += &format!(
                ", \"{set}_{}_cpu_mrays\": {:.3}, \"{set}_{}_wall_mrays\": {:.3}",
                names[k],
                n / median(cpu[k].clone()),
                names[k],
                n / median(wall[k].clone())
            );
        }
    }
    report
}

fn main() {
    let options = parse_options().unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let (shapes, camera, light, name) = match &options.scene {
        Some(path) => {
            let scene = lucent::format::load(path)
                .unwrap_or_else(|e| {
                    eprintln!("{e}");
                    std::process::exit(2)
                })
                .scene;
            let light = scene
                .lights
                .iter()
                .find_map(|l| match l.kind {
                    LightKind::Point { position, .. } => Some(position),
                    _ => None,
                })
                .unwrap_or(scene.camera.position);
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().replace(".nff", ""));
            (scene.shapes, scene.camera, light, name.unwrap_or_default())
        }
        None => {
            let (shapes, camera, light) = random_spheres(options.spheres);
            (shapes, camera, light, format!("spheres{}", options.spheres))
        }
    };
    std::fs::create_dir_all(&options.out).unwrap_or_else(|e| {
        eprintln!("lucent-rays: {}: {e}", options.out.display());
        std::process::exit(1)
    });
    let (shapes, left_out) = comparable(shapes);
    let g = geometry(&shapes);
    write_geometry(&options.out.join("geometry.bin"), &g);

    let mut report = format!(
        "{{\"scene\": \"{name}\", \"shapes\": {}, \"triangles\": {}, \"spheres\": {}, \"skipped\": {}",
        shapes.len(),
        g.triangles.len(),
        g.spheres.len(),
        left_out + g.skipped
    );
    // Build time on 1 and 2 threads (the clone of the shapes is not timed).
    let mut accel = None;
    for threads in [1, 2] {
        let times: Vec<f64> = (0..options.repeat.min(3))
            .map(|_| {
                let copy = shapes.clone();
                with_pool(threads, || {
                    let start = Instant::now();
                    let built = Accel::from_shapes(copy);
                    let seconds = start.elapsed().as_secs_f64();
                    accel = Some(built);
                    seconds
                })
            })
            .collect();
        report += &format!(", \"build_s_{threads}\": {:.4}", median(times));
    }
    let Some(accel) = accel else { return };

    let size = options.size;
    let primary: Vec<Ray> = (0..size)
        .flat_map(|y| (0..size).map(move |x| (x, y)))
        .map(|(x, y)| camera.ray(x as f32 + 0.5, y as f32 + 0.5, size, size))
        .collect();
    let mut primary_hits = vec![(MISS, 0.0); primary.len()];
    trace(&accel, &primary, false, &mut primary_hits);
    let (shadow, bounce) = secondary_rays(&shapes, &primary, &primary_hits, light);

    if options.variants {
        let sets = [
            ("primary", &primary, false),
            ("shadow", &shadow, true),
            ("bounce", &bounce, false),
        ];
        report += &compare_variants(&shapes, &sets, options.repeat, options.triangle_cost);
        println!("{report}}}");
        return;
    }
    for (set, rays, is_shadow) in [
        ("primary", &primary, false),
        ("shadow", &shadow, true),
        ("bounce", &bounce, false),
    ] {
        write_rays(&options.out.join(format!("rays_{set}.bin")), rays);
        let mut hits = vec![(MISS, 0.0); rays.len()];
        for threads in [1, 2] {
            let times: Vec<f64> = (0..options.repeat)
                .map(|_| {
                    with_pool(threads, || {
                        let start = Instant::now();
                        trace(&accel, rays, is_shadow, &mut hits);
                        start.elapsed().as_secs_f64()
                    })
                })
                .collect();
            let rate = rays.len() as f64 / median(times) / 1e6;
            report += &format!(", \"{set}_mrays_{threads}\": {rate:.3}");
        }
        let hit = |h: &&(u32, f32)| if is_shadow { h.0 == 1 } else { h.0 != MISS };
        let hit_fraction = hits.iter().filter(hit).count() as f64 / rays.len().max(1) as f64;
        report += &format!(
            ", \"{set}_rays\": {}, \"{set}_hit_fraction\": {hit_fraction:.4}",
            rays.len()
        );
        write_hits(&options.out.join(format!("lucent_hits_{set}.bin")), &hits);
    }
    report += "}\n";
    write_all(&options.out.join("lucent.json"), report.as_bytes());
    print!("{report}");
}
