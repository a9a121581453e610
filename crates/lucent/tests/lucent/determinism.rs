//! Renders do not depend on scheduling: the same scene and settings give bit-identical linear
//! pixels and identical ray statistics for any thread count, and the sample jitter depends only on
//! (pixel, sample, seed).

use crate::common;

use crate::common::build_and_render;
use lucent::film::{AovSet, Film};
use lucent::render::{Job, Part, Prepared, RenderError, Settings};
use lucent::scene::Scene;
use lucent::stats::RenderReport;

fn settings(width: u32, height: u32, spp: u32, threads: usize, seed: u64) -> Settings {
    Settings {
        width,
        height,
        spp,
        max_depth: 5,
        threads,
        seed,
        aovs: AovSet::default(),
        integrator: Default::default(),
        path: Default::default(),
    }
}

/// Renders the whole image of a scene prepared beforehand through the front door.
fn render(prepared: &Prepared, s: &Settings) -> Result<(Film, RenderReport), RenderError> {
    let done = lucent::render::render(prepared, s, &Part::whole(s), Job::default())?;
    Ok((done.film, done.report))
}

fn run(scene: &Scene, s: &Settings) -> (Film, RenderReport) {
    build_and_render(scene, s, None).unwrap_or_else(|e| panic!("render failed: {e}"))
}

/// Renders at threads 1, 2 and 3 for spp 1 and 4 and compares each with the single-thread render.
fn same_for_every_thread_count(name: &str, scene: &Scene, width: u32, height: u32) {
    let prepared = Prepared::build(scene.clone());
    for spp in [1, 4] {
        let (reference, reference_report) =
            render(&prepared, &settings(width, height, spp, 1, 0)).unwrap();
        assert_eq!(reference_report.threads, 1);
        let rays = reference_report.rays;
        assert_eq!(
            rays.eye_rays,
            (width * height * spp) as u64,
            "{name}: one eye ray per sample"
        );
        assert!(
            rays.eye_hits > 0 && rays.shadow_rays > 0,
            "{name}: the scene must be visible and lit: {rays:?}"
        );
        assert_eq!(rays.nonfinite_pixels, 0, "{name}");
        let bits = common::pixel_bits(&reference.pixels);
        assert_eq!(bits.len(), (width * height) as usize);
        for threads in [2, 3] {
            let (film, report) =
                render(&prepared, &settings(width, height, spp, threads, 0)).unwrap();
            assert_eq!(
                report.threads, threads as u64,
                "{name}: the requested thread count is used"
            );
            assert_eq!((film.width, film.height), (width, height));
            let differing = common::pixel_bits(&film.pixels)
                .iter()
                .zip(&bits)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                differing, 0,
                "{name}, spp {spp}: {differing} pixels differ between 1 and {threads} threads"
            );
            assert_eq!(
                report.rays, rays,
                "{name}, spp {spp}: ray statistics differ between 1 and {threads} threads"
            );
            assert_eq!(
                (report.primitives, report.bvh_nodes),
                (reference_report.primitives, reference_report.bvh_nodes)
            );
        }
    }
}

#[test]
fn tetra_is_identical_for_any_thread_count() {
    let Some(dir) = common::spd_dir() else { return };
    let scene = common::load_spd(&dir, "tetra").scene;
    same_for_every_thread_count("tetra", &scene, 96, 96);
}

#[test]
fn demo_is_identical_for_any_thread_count() {
    let scene = lucent::format::demo().unwrap().scene;
    // The demo has reflection and refraction, so secondary rays are in the statistics too.
    let (_, report) = run(&scene, &settings(80, 60, 1, 1, 0));
    assert!(
        report.rays.reflection_rays > 0 && report.rays.refraction_rays > 0,
        "{:?}",
        report.rays
    );
    same_for_every_thread_count("demo", &scene, 80, 60);
}

#[test]
fn same_seed_same_image_and_a_different_seed_changes_jittered_samples() {
    let scene = lucent::format::demo().unwrap().scene;
    let (a, report_a) = run(&scene, &settings(80, 60, 4, 2, 7));
    let (b, report_b) = run(&scene, &settings(80, 60, 4, 2, 7));
    assert_eq!(
        common::pixel_bits(&a.pixels),
        common::pixel_bits(&b.pixels),
        "same seed, same image"
    );
    assert_eq!(report_a.rays, report_b.rays);

    let (c, _) = run(&scene, &settings(80, 60, 4, 2, 8));
    let changed = common::pixel_bits(&a.pixels)
        .iter()
        .zip(common::pixel_bits(&c.pixels))
        .filter(|(x, y)| **x != *y)
        .count();
    // Jitter moves samples across edges and highlights: many pixels change, not just a few.
    assert!(
        changed > 100,
        "a different seed changed only {changed} of {} pixels at 4 spp",
        a.pixels.len()
    );
    // But it is the same picture: the mean colour barely moves.
    let mean = |f: &Film| f.pixels.iter().copied().sum::<lucent::Vec3>() / f.pixels.len() as f32;
    assert!(
        (mean(&a) - mean(&c)).abs().max_element() < 0.01,
        "{} vs {}",
        mean(&a),
        mean(&c)
    );
}

#[test]
fn one_sample_per_pixel_ignores_the_seed() {
    // spp 1 is the pixel centre: no jitter, so the seed cannot matter.
    let scene = lucent::format::demo().unwrap().scene;
    let (a, _) = run(&scene, &settings(80, 60, 1, 2, 0));
    let (b, _) = run(&scene, &settings(80, 60, 1, 2, 12345));
    assert_eq!(common::pixel_bits(&a.pixels), common::pixel_bits(&b.pixels));
}

#[test]
fn aovs_do_not_change_the_image_or_the_statistics() {
    let scene = lucent::format::demo().unwrap().scene;
    let plain = settings(80, 60, 2, 2, 3);
    let with_aovs = Settings {
        aovs: AovSet {
            depth: true,
            normal: true,
            albedo: true,
            id: true,
            variance: true,
        },
        ..plain.clone()
    };
    let (a, report_a) = run(&scene, &plain);
    let (b, report_b) = run(&scene, &with_aovs);
    assert_eq!(common::pixel_bits(&a.pixels), common::pixel_bits(&b.pixels));
    assert_eq!(report_a.rays, report_b.rays, "AOV rays are not counted");
    assert_eq!(b.depth.len(), a.pixels.len());
    assert!(b.depth.iter().any(|d| d.is_finite()) && b.depth.iter().any(|d| d.is_infinite()));
}

#[test]
fn the_one_shot_render_equals_a_render_of_the_prepared_scene() {
    let scene = lucent::format::demo().unwrap().scene;
    let s = settings(64, 48, 1, 2, 0);
    let prepared = Prepared::build(scene.clone());
    let (a, report_a) = render(&prepared, &s).unwrap();
    let (b, report_b) = build_and_render(&scene, &s, None).unwrap();
    assert_eq!(common::pixel_bits(&a.pixels), common::pixel_bits(&b.pixels));
    assert_eq!(report_a.rays, report_b.rays);
}

#[test]
fn a_film_without_coverage_has_the_same_pixels_and_statistics() {
    use lucent::render::{render_scene, Job, Part, Release};
    let scene = lucent::format::demo().unwrap().scene;
    // The demo has a miss (the sky) and hits, so its coverage is neither all 0 nor all 1.
    let s = settings(64, 48, 2, 2, 0);
    let part = Part::whole(&s);
    let with = render_scene(scene.clone(), &s, &part, Job::default()).unwrap();
    let job = Job {
        without_coverage: true,
        release: Release::InBackground,
        ..Job::default()
    };
    let without = render_scene(scene, &s, &part, job).unwrap();
    assert_eq!(
        common::pixel_bits(&with.film.pixels),
        common::pixel_bits(&without.film.pixels)
    );
    assert_eq!(with.report.rays, without.report.rays);
    assert_eq!(with.film.alpha.len(), with.film.pixels.len());
    assert!(with.film.alpha.contains(&0.0));
    assert!(with.film.alpha.iter().any(|&a| a > 0.0));
    assert!(without.film.alpha.is_empty());
}

fn example_scene(name: &str) -> Scene {
    let path =
        std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes")).join(name);
    lucent::format::load(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

#[test]
fn area_lights_and_ambient_occlusion_are_identical_for_any_thread_count() {
    // Every light kind (area lights jittered by the per-sample stream), filtered shadows through
    // glass, and a sky light.
    let scene = example_scene("lights.yaml");
    same_for_every_thread_count("lights", &scene, 64, 36);
    let scene = example_scene("ambient_occlusion.yaml");
    same_for_every_thread_count("ambient_occlusion", &scene, 40, 40);
}

#[test]
fn area_light_jitter_follows_the_seed_even_at_one_sample_per_pixel() {
    let scene = example_scene("soft_shadows.yaml");
    let (a, _) = run(&scene, &settings(60, 40, 1, 2, 0));
    let (b, _) = run(&scene, &settings(60, 40, 1, 1, 0));
    let (c, _) = run(&scene, &settings(60, 40, 1, 2, 99));
    assert_eq!(common::pixel_bits(&a.pixels), common::pixel_bits(&b.pixels));
    assert_ne!(
        common::pixel_bits(&a.pixels),
        common::pixel_bits(&c.pixels),
        "the light samples are jittered by the seeded stream"
    );
}

/// The one-shot render keeps no scene index: the scene's materials (in 1-byte indices) and ids
/// follow the shapes into the BVH's slot order. The prepared scene keeps the index, so the two
/// must give the same pixels, statistics and first-hit AOVs (id: which shape; albedo: its
/// material) on scenes of many materials, cut-outs, emitters and instances.
#[test]
fn the_one_shot_render_reorders_materials_and_ids_with_the_shapes() {
    for (name, width, height) in [
        ("materials.yaml", 64, 40),
        ("cornell-box.yaml", 32, 32),
        ("gltf-cutouts.gltf", 48, 32),
        ("instances.yaml", 48, 32),
        ("demo.nff", 48, 32),
    ] {
        let scene = example_scene(name);
        let mut s = settings(width, height, 2, 2, 0);
        s.aovs.id = true;
        s.aovs.albedo = true;
        let prepared = Prepared::build(scene.clone());
        let (a, report_a) = render(&prepared, &s).unwrap();
        let (b, report_b) = build_and_render(&scene, &s, None).unwrap();
        assert_eq!(
            common::pixel_bits(&a.pixels),
            common::pixel_bits(&b.pixels),
            "{name}"
        );
        assert_eq!(report_a.rays, report_b.rays, "{name}");
        assert!(a.id.iter().any(|&id| id > 0.0), "{name}: ids seen");
        assert_eq!(a.id, b.id, "{name}: the id AOV");
        assert_eq!(a.albedo, b.albedo, "{name}: the albedo AOV");
    }
}
