//! Cameras, sampling, backdrops and output end to end: scenes are read from native text, rendered
//! and (for the output formats) written and read back.

use crate::common;

use crate::common::build_and_render;
use lucent::film::Film;
use lucent::format::{self, Loaded};
use lucent::image::{write_image, ExrPrecision, Output};
use lucent::render::Settings;
use lucent::scene::Scene;
use lucent::stats::RenderReport;
use lucent::Vec3;
use std::path::{Path, PathBuf};

fn load(text: &str) -> Loaded {
    load_at(text, Path::new("test.yaml"))
}

fn load_at(text: &str, path: &Path) -> Loaded {
    format::native::load_text(text, path).unwrap_or_else(|e| panic!("{e}"))
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn render(scene: &Scene, spp: u32, threads: usize) -> (Film, RenderReport) {
    let settings = Settings {
        spp,
        threads,
        ..Settings::for_scene(scene)
    };
    build_and_render(scene, &settings, None).unwrap_or_else(|e| panic!("{e}"))
}

const OBJECTS: &str = "
lights:
  - ambient: { color: [0.2, 0.2, 0.2] }
  - point: { position: [3, -4, 6] }
objects:
  - plane: { normal: [0, 0, 1] }
    material: { color: [0.8, 0.7, 0.6] }
  - sphere: { center: [0, 0, 1], radius: 1 }
    material: { color: [0.9, 0.2, 0.1], reflection: 0.3, specular: 0.5 }
  - box: { min: [1.2, 1, 0], max: [2, 3, 1.5] }
";

#[test]
fn dof_filters_adaptive_and_alpha_are_the_same_for_every_thread_count() {
    let variants = [
        // A thin lens under a Mitchell filter that reaches two pixels across tile borders.
        "camera: { position: [0, -6, 2], look_at: [0, 0, 1], fov: 40, aperture: 0.2 }
image: { width: 37, height: 35, spp: 9, filter: { kind: mitchell }, alpha: true }",
        "camera: { position: [0, -6, 2], look_at: [0, 0, 1], fov: 40 }
image: { width: 37, height: 35, spp: 4, filter: { kind: gaussian, radius: 1.5 } }",
        "camera: { position: [0, -6, 2], look_at: [0, 0, 1], fov: 40, aperture: 0.1 }
image: { width: 37, height: 35, adaptive: { threshold: 0.05, depth: 2 } }",
        "camera: { position: [0, -6, 8], look_at: [0, 0, 1], projection: orthographic }
image: { width: 37, height: 35, spp: 4, filter: { kind: tent } }",
        "camera: { position: [0, -4, 1], look_at: [0, 0, 1], projection: panorama }
image: { width: 40, height: 20, spp: 4, background: { sky: {} }, fog: { linear: { color: [1, 1, 1], start: 1, end: 9 } } }",
    ];
    for variant in variants {
        let scene = load(&format!("{variant}\n{OBJECTS}")).scene;
        let (reference, report) = render(&scene, scene.samples_per_pixel, 1);
        assert!(report.rays.eye_hits > 0 && report.rays.nonfinite_pixels == 0);
        for threads in [2, 3] {
            let (film, other) = render(&scene, scene.samples_per_pixel, threads);
            assert_eq!(
                common::pixel_bits(&film.pixels),
                common::pixel_bits(&reference.pixels),
                "{variant}: pixels differ at {threads} threads"
            );
            let bits = |a: &[f32]| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&film.alpha), bits(&reference.alpha), "{variant}");
            assert_eq!(other.rays, report.rays, "{variant}");
        }
    }
}

#[test]
fn depth_of_field_blurs_away_from_the_focus_plane() {
    // Two spheres at distance 4 and 12; focused on the near one, its silhouette stays sharp and
    // the far one's spreads. Sharpness: how many pixels lie strictly between background and
    // object (neither colour), along a row through each sphere's centre.
    let text = |focus: f32| {
        format!(
            "camera: {{ position: [0, -4, 0], look_at: [0, 0, 0], up: [0, 0, 1], fov: 60, aperture: 0.15, focus_distance: {focus} }}
image: {{ width: 120, height: 60, spp: 16, background: [0, 0, 0] }}
lights: [ {{ ambient: {{ color: [1, 1, 1] }} }} ]
objects:
  - sphere: {{ center: [-1, 0, 0], radius: 0.5 }}
  - sphere: {{ center: [3, 8, 0], radius: 1.5 }}"
        )
    };
    let blurred = |film: &Film, columns: std::ops::Range<u32>| {
        let y = film.height / 2;
        columns
            .filter(|&x| {
                let v = film.pixels[(y * film.width + x) as usize].x;
                v > 0.02 && v < 0.98
            })
            .count()
    };
    let near = load(&text(4.0)).scene;
    let (film, _) = render(&near, 16, 0);
    let (near_sharp, far_soft) = (blurred(&film, 0..60), blurred(&film, 60..120));
    let far = load(&text(12.0)).scene;
    let (film, _) = render(&far, 16, 0);
    let (near_soft, far_sharp) = (blurred(&film, 0..60), blurred(&film, 60..120));
    assert!(
        near_sharp <= 2 && far_sharp <= 2,
        "{near_sharp} {far_sharp}"
    );
    assert!(far_soft >= 4 && near_soft >= 4, "{far_soft} {near_soft}");
}

/// A 16 x 16 scene (one tile) seen through adaptive sampling at depth 2.
fn adaptive_rays(objects: &str) -> u64 {
    let scene = load(&format!(
        "camera: {{ position: [0, 0, 10], look_at: [0, 0, 0], up: [0, 1, 0], projection: orthographic, view_width: 16 }}
image: {{ width: 16, height: 16, adaptive: {{ threshold: 0.1, depth: 2 }}, background: [0, 0, 0] }}
lights: [ {{ ambient: {{ color: [1, 1, 1] }} }} ]
objects: {objects}"
    ))
    .scene;
    render(&scene, 1, 1).1.rays.eye_rays
}

#[test]
fn adaptive_sampling_refines_only_where_colours_change() {
    // A flat image: only the 17 x 17 pixel corners are traced.
    assert_eq!(adaptive_rays("[]"), 17 * 17);
    // A half-plane edge at x = 0.3 (inside pixel column 8, a third of the way across): only that
    // column refines. Each of its pixels adds 5 points (level 1); only its two left quarters
    // straddle the edge (x in [8, 8.5]) and add 5 points each (level 2). Pixels trace their own
    // points, so points on edges shared by two pixels count twice.
    let edge = adaptive_rays("[ { box: { min: [0.3, -20, -1], max: [20, 20, 0] } } ]");
    assert_eq!(edge, 17 * 17 + 16 * (5 + 2 * 5));
}

#[test]
fn alpha_is_zero_on_the_background_and_one_on_objects() {
    let scene = load(
        "camera: { position: [0, -5, 0], look_at: [0, 0, 0], fov: 40 }
image: { width: 32, height: 32, spp: 4, alpha: true, background: [0.3, 0.6, 0.9] }
lights: [ { ambient: { color: [1, 1, 1] } } ]
objects: [ { sphere: { center: [0, 0, 0], radius: 0.5 } } ]",
    )
    .scene;
    let (film, _) = render(&scene, 4, 0);
    let corner = 0;
    let centre = (16 * 32 + 16) as usize;
    assert_eq!(film.alpha[corner], 0.0);
    assert_eq!(
        film.pixels[corner],
        Vec3::ZERO,
        "premultiplied: nothing behind"
    );
    assert_eq!(film.alpha[centre], 1.0);
    assert_eq!(film.pixels[centre], Vec3::ONE);
    // Edge pixels are partly covered.
    assert!(film.alpha.iter().any(|&a| a > 0.0 && a < 1.0));
    // The PNG has 4 channels with those alphas.
    let dir = scratch_dir("alpha");
    let path = dir.join("a.png");
    write_image(
        &path,
        32,
        32,
        &film.pixels,
        Some(&film.alpha),
        &scene.output,
    )
    .unwrap();
    let png = ::image::open(&path).unwrap().into_rgba8();
    assert_eq!(png.get_pixel(0, 0)[3], 0);
    assert_eq!(png.get_pixel(16, 16).0, [255, 255, 255, 255]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sixteen_bit_png_round_trip() {
    let dir = scratch_dir("png16");
    let path = dir.join("t.png");
    let pixels = [Vec3::new(0.0, 0.5, 1.0), Vec3::new(0.25, 1e-4, 0.75)];
    let linear = Output {
        bit_depth: 16,
        ..Output::default()
    };
    write_image(&path, 2, 1, &pixels, None, &linear).unwrap();
    let image = ::image::open(&path).unwrap();
    assert_eq!(image.color(), ::image::ColorType::Rgb16);
    let image = image.into_rgb16();
    let expected = |v: f32| (v * 65535.0).round() as u16;
    for (x, p) in pixels.iter().enumerate() {
        let got = image.get_pixel(x as u32, 0).0;
        assert_eq!(got, [expected(p.x), expected(p.y), expected(p.z)]);
    }
    // sRGB: 0.5 linear is 0.735357 encoded.
    let srgb = Output {
        encoding: lucent::image::Encoding::Srgb,
        ..linear
    };
    write_image(&path, 2, 1, &pixels, None, &srgb).unwrap();
    let image = ::image::open(&path).unwrap().into_rgb16();
    let g = image.get_pixel(0, 0)[1] as f32 / 65535.0;
    assert!((g - 0.735_357).abs() < 2e-5, "{g}");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn read_exr(path: &Path) -> Vec<(String, Vec<f32>)> {
    let image = exr::prelude::read_all_flat_layers_from_file(path).unwrap();
    image.layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
        .collect()
}

#[test]
fn exr_half_and_float_round_trip() {
    let dir = scratch_dir("exr");
    let path = dir.join("t.exr");
    let pixels = [Vec3::new(0.1, 2.5, 1000.0), Vec3::new(0.0, 1.0 / 3.0, 7.25)];
    let alpha = [1.0, 0.25];
    for precision in [ExrPrecision::Float, ExrPrecision::Half] {
        let output = Output {
            exr: precision,
            alpha: true,
            exposure: 1.0,
            ..Output::default()
        };
        write_image(&path, 2, 1, &pixels, Some(&alpha), &output).unwrap();
        let channels = read_exr(&path);
        let names: Vec<&str> = channels.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["A", "B", "G", "R"]);
        // Half keeps 11 significant bits: relative error at most 2^-11.
        let tolerance = match precision {
            ExrPrecision::Float => 0.0,
            ExrPrecision::Half => 1.0 / 2048.0,
        };
        for (i, p) in pixels.iter().enumerate() {
            // The exposure of one stop doubles the linear values; alpha is unchanged.
            for (name, expected) in [
                ("R", p.x * 2.0),
                ("G", p.y * 2.0),
                ("B", p.z * 2.0),
                ("A", alpha[i]),
            ] {
                let got = channels.iter().find(|(n, _)| n == name).unwrap().1[i];
                assert!(
                    (got - expected).abs() <= tolerance * expected.abs(),
                    "{precision:?} {name}: {got} vs {expected}"
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn reflection_rays_see_the_sky() {
    // Looking straight down at a perfect mirror: the centre ray reflects straight up and sees
    // the zenith colour; with a uniform background it would see that instead.
    let scene = load(
        "camera: { position: [0, 0, 5], look_at: [0, 0, 0], up: [0, 1, 0], fov: 30 }
image: { width: 9, height: 9, background: { sky: { zenith: [0.1, 0.3, 0.9], horizon: [1, 1, 1] } } }
objects:
  - plane: { normal: [0, 0, 1] }
    material: { color: [0, 0, 0], diffuse: 0, reflection: 1 }",
    )
    .scene;
    let (film, _) = render(&scene, 1, 0);
    let centre = film.pixels[4 * 9 + 4];
    assert!(
        (centre - Vec3::new(0.1, 0.3, 0.9)).length() < 1e-5,
        "{centre}"
    );
    // Towards the edge the reflected ray tilts, so the colour moves towards the horizon's.
    assert!(film.pixels[4 * 9].x > centre.x);
}

#[test]
fn a_panorama_of_an_environment_reproduces_the_image() {
    // Both conventions put the image centre along the view (front), the right half towards
    // front x up and the top row straight up: a panorama from the same frame at the map's size
    // sees each texel at its centre.
    let (width, height) = (16u32, 8u32);
    let texels: Vec<Vec3> = (0..width * height)
        .map(|i| Vec3::new((i % width) as f32, (i / width) as f32, 1.0))
        .collect();
    let dir = scratch_dir("environment");
    let output = Output::default();
    write_image(&dir.join("env.exr"), width, height, &texels, None, &output).unwrap();
    let scene = load_at(
        "camera: { position: [0, 0, 0], look_at: [0, 1, 0], up: [0, 0, 1], projection: panorama }
image: { width: 16, height: 8, background: { environment: { file: env.exr, up: [0, 0, 1], front: [0, 1, 0] } } }",
        &dir.join("scene.yaml"),
    )
    .scene;
    let (film, _) = render(&scene, 1, 0);
    for (i, (got, expected)) in film.pixels.iter().zip(&texels).enumerate() {
        // The top and bottom rows are clamped in latitude; columns wrap.
        assert!(
            (*got - *expected).length() < 2e-3,
            "pixel {i}: {got} vs {expected}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn camera_and_image_keys_are_checked_where_written() {
    let error = |text: &str| match format::native::load_text(text, Path::new("t.yaml")) {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => e.to_string(),
    };
    let e = error(
        "camera: { position: [0, -5, 0], look_at: [0, 0, 0], projection: panorama, aperture: 0.1 }",
    );
    assert!(
        e.contains("t.yaml:1:") && e.contains("`aperture` needs"),
        "{e}"
    );
    let e = error("camera: { position: [0, -5, 0], look_at: [0, 0, 0], focus_distance: 2 }");
    assert!(e.contains("`focus_distance` needs"), "{e}");
    let e = error("camera: { position: [0, -5, 0], look_at: [0, 0, 0], view_width: 2 }");
    assert!(e.contains("`view_width` needs"), "{e}");
    let cam = "camera: { position: [0, -5, 0], look_at: [0, 0, 0] }\n";
    let e = error(&format!(
        "{cam}image: {{ filter: {{ kind: box, radius: 0.2 }} }}"
    ));
    assert!(e.contains("t.yaml:2:") && e.contains("radius"), "{e}");
    let e = error(&format!("{cam}image: {{ bit_depth: 12 }}"));
    assert!(e.contains("8 or 16"), "{e}");
    let e = error(&format!("{cam}image: {{ encoding: srgb, gamma: 2.2 }}"));
    assert!(e.contains("not both"), "{e}");
    let e = error(&format!(
        "{cam}image: {{ fog: {{ linear: {{ color: [1, 1, 1], start: 5, end: 2 }} }} }}"
    ));
    assert!(e.contains("end"), "{e}");
    let e = error(&format!(
        "{cam}image: {{ background: {{ environment: {{ file: missing.hdr }} }} }}"
    ));
    assert!(e.contains("t.yaml:2:") && e.contains("missing.hdr"), "{e}");
}
