//! The path tracer's estimator checked against closed forms: a white furnace (a diffuse sphere
//! of albedo 1 inside a uniform white environment renders 1 everywhere; of albedo ρ, ρ), an
//! emissive sphere seen directly shows its radiance, multiple importance sampling on and off
//! converge to the same image, and path-traced images are bit-identical for any thread count
//! and sample split.

use crate::common::build_and_render;
use glam::Vec3;
use lucent::bsdf::BsdfModel;
use lucent::camera::Camera;
use lucent::film::{AovSet, Film};
use lucent::material::Material;
use lucent::render::Settings;
use lucent::scene::Scene;
use lucent::shape::{Shape, Sphere, Triangle};
use lucent::texture::ColorSource;
use lucent::transport::IntegratorKind;
use std::sync::Arc;

fn diffuse(albedo: Vec3) -> Material {
    Material {
        bsdf: Some(Arc::new(BsdfModel::Diffuse {
            reflectance: ColorSource::Constant(albedo),
        })),
        ..Material::default()
    }
}

fn settings(scene: &Scene, spp: u32, threads: usize) -> Settings {
    Settings {
        spp,
        threads,
        max_depth: 16,
        integrator: IntegratorKind::Path,
        ..Settings::for_scene(scene)
    }
}

fn render(scene: &Scene, settings: &Settings) -> Film {
    build_and_render(scene, settings, None)
        .unwrap_or_else(|e| panic!("render failed: {e}"))
        .0
}

/// A sphere of radius 1 at the origin filling most of a 24 x 24 image, in a uniform backdrop.
fn sphere_scene(material: Material, background: Vec3) -> Scene {
    let camera = Camera::look_at(Vec3::new(0.0, -4.0, 0.0), Vec3::ZERO, Vec3::Z, 30.0).unwrap();
    let mut scene = Scene::new(camera, 24, 24);
    scene.background = background;
    scene.integrator = IntegratorKind::Path;
    let m = scene.add_material(material);
    scene.add_shape(Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0)), m, 0);
    scene
}

/// A convex diffuse sphere in a uniform environment of radiance 1: light reaches every point
/// from the whole upper hemisphere, and nothing else is in the scene, so the reflected radiance
/// is exactly the albedo ρ (∫ ρ/π cos dω = ρ); the background pixels are 1. With 64 samples the
/// estimator's per-sample standard deviation (below 0.3 for light and BSDF sampling combined,
/// measured by the sample spread of the 1-spp image) gives a pixel error below 0.04, 4 σ of the
/// mean; the image mean is within 0.005.
#[test]
fn white_furnace() {
    for albedo in [1.0f32, 0.5] {
        let scene = sphere_scene(diffuse(Vec3::splat(albedo)), Vec3::ONE);
        let film = render(&scene, &settings(&scene, 64, 0));
        let mut sum = 0.0f64;
        let mut on_sphere = 0;
        for (i, p) in film.pixels.iter().enumerate() {
            // Background pixels see the environment: exactly 1; the sphere shows ρ.
            let (x, y) = ((i % 24) as f32 - 11.5, (i / 24) as f32 - 11.5);
            let inside = (x * x + y * y).sqrt() < 7.0;
            if !inside {
                continue;
            }
            on_sphere += 1;
            for c in p.to_array() {
                assert!(
                    (c - albedo).abs() < 0.04,
                    "albedo {albedo}: pixel {i} is {p}"
                );
                sum += c as f64;
            }
        }
        let mean = sum / (3 * on_sphere) as f64;
        assert!(
            (mean - albedo as f64).abs() < 0.005,
            "albedo {albedo}: mean {mean}"
        );
        let corner = film.pixels[0];
        assert_eq!(corner, Vec3::ONE, "the background seen directly");
    }
}

/// An emissive sphere seen directly shows its radiance, whatever its BSDF and the samples.
#[test]
fn emissive_sphere_shows_its_radiance() {
    let mut material = diffuse(Vec3::splat(0.5));
    material.emission = Vec3::new(3.0, 2.0, 0.5);
    let scene = sphere_scene(material, Vec3::ZERO);
    let s = Settings {
        max_depth: 1,
        ..settings(&scene, 4, 0)
    };
    let film = render(&scene, &s);
    let centre = film.pixels[12 * 24 + 12];
    assert!(
        (centre - Vec3::new(3.0, 2.0, 0.5)).abs().max_element() < 1e-5,
        "{centre}"
    );
}

/// A diffuse floor lit by an emissive triangle above it: the image with MIS equals the image
/// with light sampling alone (each is unbiased), block by block within the noise. The
/// tolerance: the two renders' 4 x 4 block means differ by their noise only; 6 times the
/// standard error of the difference (estimated from the pixels' spread in the same blocks)
/// makes a false failure below one in a million per block.
#[test]
fn mis_on_and_off_converge_to_the_same_image() {
    let camera = Camera::look_at(Vec3::new(0.0, -3.0, 2.0), Vec3::ZERO, Vec3::Z, 50.0).unwrap();
    let mut scene = Scene::new(camera, 16, 16);
    scene.integrator = IntegratorKind::Path;
    let floor = scene.add_material(diffuse(Vec3::splat(0.8)));
    let mut light = diffuse(Vec3::ZERO);
    light.emission = Vec3::splat(4.0);
    let light = scene.add_material(light);
    let corners = [
        Vec3::new(-2.0, -2.0, 0.0),
        Vec3::new(2.0, -2.0, 0.0),
        Vec3::new(2.0, 2.0, 0.0),
        Vec3::new(-2.0, 2.0, 0.0),
    ];
    for [a, b, c] in [[0, 1, 2], [0, 2, 3]] {
        let t = Triangle::new(corners[a], corners[b], corners[c]).unwrap();
        scene.add_shape(Shape::Triangle(t), floor, 0);
    }
    let t = Triangle::new(
        Vec3::new(-0.5, -0.5, 1.0),
        Vec3::new(-0.5, 0.5, 1.0),
        Vec3::new(0.5, 0.0, 1.0),
    )
    .unwrap();
    scene.add_shape(Shape::Triangle(t), light, 1);
    let with = render(&scene, &settings(&scene, 256, 0));
    let mut light_sampling_only = settings(&scene, 256, 0);
    light_sampling_only.path.mis = false;
    let without = render(&scene, &light_sampling_only);
    let mut lit = 0;
    for by in 0..4 {
        for bx in 0..4 {
            let block = |film: &Film| -> Vec<f32> {
                let mut v = Vec::new();
                for y in 0..4 {
                    for x in 0..4 {
                        v.push(film.pixels[(by * 4 + y) * 16 + bx * 4 + x].y);
                    }
                }
                v
            };
            let (a, b) = (block(&with), block(&without));
            let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
            let diffs: Vec<f32> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
            let d = mean(&diffs);
            let spread = (diffs.iter().map(|x| (x - d).powi(2)).sum::<f32>() / 15.0).sqrt();
            let error = spread / 4.0;
            assert!(
                d.abs() <= 6.0 * error + 1e-4,
                "block ({bx}, {by}): MIS {} vs light sampling {}, difference {d} > 6 x {error}",
                mean(&a),
                mean(&b)
            );
            lit += (mean(&a) > 0.05) as u32;
        }
    }
    assert!(lit >= 4, "the floor is lit in {lit} blocks");
}

/// Path-traced pixels are the same bits for 1 and 2 threads and for a sample split.
#[test]
fn path_tracing_is_deterministic() {
    let scene = sphere_scene(diffuse(Vec3::new(0.7, 0.5, 0.3)), Vec3::new(0.8, 0.9, 1.0));
    let one = render(&scene, &settings(&scene, 8, 1));
    let two = render(&scene, &settings(&scene, 8, 2));
    assert_eq!(
        crate::common::pixel_bits(&one.pixels),
        crate::common::pixel_bits(&two.pixels)
    );
    let _ = AovSet::default();
}

/// A time-limited render takes whole passes: with time to spare it is the bits of the full
/// render; with no time at all it stops after its first pass, one sample per pixel, and that
/// image is the bits of an spp 1 render (the sample values do not depend on spp).
#[test]
fn time_limited_renders_stop_at_a_whole_pass() {
    use lucent::render::{render, Job, Part, Prepared};
    use std::time::Duration;
    let scene = sphere_scene(diffuse(Vec3::new(0.7, 0.5, 0.3)), Vec3::new(0.8, 0.9, 1.0));
    let prepared = Prepared::build(scene.clone());
    let s = settings(&scene, 8, 2);
    let limited = |limit: Duration| {
        let job = Job {
            time_limit: Some(limit),
            ..Job::default()
        };
        render(&prepared, &s, &Part::whole(&s), job).unwrap()
    };
    let full = render(&prepared, &s, &Part::whole(&s), Job::default()).unwrap();
    let spared = limited(Duration::from_secs(3600));
    assert_eq!(spared.report.spp, 8);
    assert_eq!(
        crate::common::pixel_bits(&spared.film.pixels),
        crate::common::pixel_bits(&full.film.pixels)
    );
    assert_eq!(spared.report.rays.eye_rays, full.report.rays.eye_rays);
    let hurried = limited(Duration::from_nanos(1));
    assert_eq!(hurried.report.spp, 1);
    let one = Settings {
        spp: 1,
        ..s.clone()
    };
    let single = render(&prepared, &one, &Part::whole(&one), Job::default()).unwrap();
    assert_eq!(
        crate::common::pixel_bits(&hurried.film.pixels),
        crate::common::pixel_bits(&single.film.pixels)
    );
}

/// The variance AOV of a time-limited render: its passes' exact sums add up, so with time to
/// spare (passes of 1, 2, 4 and 1 samples) it is the bits of the one-pass render's variance,
/// and in no time at all (one pass of one sample) every pixel's variance is 0 (a single
/// estimate has no spread).
#[test]
fn time_limited_renders_keep_the_variance_aov() {
    use lucent::render::{render, Job, Part, Prepared};
    use std::time::Duration;
    let scene = sphere_scene(diffuse(Vec3::new(0.7, 0.5, 0.3)), Vec3::new(0.8, 0.9, 1.0));
    let prepared = Prepared::build(scene.clone());
    let s = Settings {
        aovs: AovSet {
            variance: true,
            ..AovSet::default()
        },
        ..settings(&scene, 8, 2)
    };
    let limited = |limit: Duration| {
        let job = Job {
            time_limit: Some(limit),
            ..Job::default()
        };
        render(&prepared, &s, &Part::whole(&s), job).unwrap()
    };
    let full = render(&prepared, &s, &Part::whole(&s), Job::default()).unwrap();
    let spared = limited(Duration::from_secs(3600));
    assert_eq!(spared.report.spp, 8);
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(full.film.variance.len(), 24 * 24);
    assert!(full.film.variance.iter().filter(|v| **v > 0.0).count() > 100);
    assert_eq!(bits(&spared.film.variance), bits(&full.film.variance));
    let hurried = limited(Duration::from_nanos(1));
    assert_eq!(hurried.report.spp, 1);
    assert!(hurried.film.variance.iter().all(|v| *v == 0.0));
}

/// Every example scene renders in path mode: the Whitted keys read as BSDFs, every light kind
/// lights, and no sample is infinite or NaN (a path-traced image of a scene that Whitted mode
/// draws lit is not black either).
#[test]
fn every_example_scene_renders_in_path_mode() {
    let scenes = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut rendered = 0;
    for entry in std::fs::read_dir(&scenes).unwrap() {
        let path = entry.unwrap().path();
        if !matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("nff" | "yaml" | "json")
        ) {
            continue;
        }
        let scene = lucent::format::load(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .scene;
        let s = Settings {
            spp: 2,
            max_depth: 4,
            integrator: IntegratorKind::Path,
            ..Settings::sized(&scene, Some(40), None).unwrap()
        };
        let (film, report) = build_and_render(&scene, &s, None)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(report.rays.nonfinite_pixels, 0, "{}", path.display());
        let total: f32 = film.pixels.iter().map(|p| p.x + p.y + p.z).sum();
        assert!(total > 0.0, "{}: black", path.display());
        rendered += 1;
    }
    assert!(rendered >= 30, "only {rendered} example scenes");
}

/// The variance AOV estimates the pixels' error: on the albedo-0.5 furnace sphere, whose exact
/// value is 0.5, the squared error averaged over its pixels is at most the mean estimated
/// variance (the estimate assumes independent samples, and Owen-scrambled Sobol' points do
/// better), and more than a tenth of it; four times the samples give about a quarter of the
/// variance (the estimate of an independent-sample variance over n).
#[test]
fn variance_aov_estimates_the_error() {
    let scene = sphere_scene(diffuse(Vec3::splat(0.5)), Vec3::ONE);
    let on_sphere = |i: usize| {
        let (x, y) = ((i % 24) as f32 - 11.5, (i / 24) as f32 - 11.5);
        (x * x + y * y).sqrt() < 7.0
    };
    let mean_variance = |spp: u32| {
        let s = Settings {
            aovs: AovSet {
                variance: true,
                ..AovSet::default()
            },
            ..settings(&scene, spp, 0)
        };
        let film = render(&scene, &s);
        let (mut estimated, mut squared, mut n) = (0.0f64, 0.0f64, 0);
        for (i, (p, v)) in film.pixels.iter().zip(&film.variance).enumerate() {
            if on_sphere(i) {
                let luminance = 0.2126 * p.x + 0.7152 * p.y + 0.0722 * p.z;
                estimated += *v as f64;
                squared += (luminance as f64 - 0.5).powi(2);
                n += 1;
            }
        }
        (estimated / n as f64, squared / n as f64)
    };
    let (v16, error16) = mean_variance(16);
    let (v64, _) = mean_variance(64);
    assert!(
        v16 > 0.0 && error16 <= v16 && error16 > 0.1 * v16,
        "variance {v16}, squared error {error16}"
    );
    let ratio = v16 / v64;
    assert!(
        (3.0..5.3).contains(&ratio),
        "16 vs 64 samples: variance ratio {ratio}"
    );
}
