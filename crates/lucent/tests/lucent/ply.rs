//! PLY meshes as scenes of their own and as native meshes, and per-vertex colours (which PLY,
//! Tachyon's VCSTRI and glTF's COLOR_0 carry) through the vertex-colour texture.

use crate::common::build_and_render;
use lucent::format::{self, native::load_text, Format};
use lucent::render::Settings;
use std::path::{Path, PathBuf};

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

/// Seen by an orthographic camera over [-1, 1]², the triangle (-1,-1) red, (3,-1) green,
/// (-1,3) blue has barycentrics u = (x+1)/4, v = (y+1)/4 at image point (x, y): lit by an
/// ambient light of 1 with ambient 1 and diffuse 0, each pixel shows (1-u-v, u, v) exactly.
#[test]
fn vertex_colours_interpolate_barycentrically() {
    let text = r#"
camera: { position: [0, 0, 5], look_at: [0, 0, 0], up: [0, 1, 0], projection: orthographic, view_width: 2 }
image: { width: 16, height: 16 }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - mesh:
      vertices: [[-1, -1, 0], [3, -1, 0], [-1, 3, 0]]
      triangles: [[0, 1, 2]]
      colors: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    material: { color: { vertex_colors: {} }, ambient: 1, diffuse: 0 }
"#;
    let scene = load_text(text, Path::new("colours.yaml")).unwrap().scene;
    let settings = Settings::for_scene(&scene);
    let (film, _) = build_and_render(&scene, &settings, None).unwrap();
    for row in 0..16 {
        for column in 0..16 {
            let x = -1.0 + (column as f32 + 0.5) / 8.0;
            let y = 1.0 - (row as f32 + 0.5) / 8.0;
            let (u, v) = ((x + 1.0) / 4.0, (y + 1.0) / 4.0);
            let expected = glam::Vec3::new(1.0 - u - v, u, v);
            let got = film.pixels[row * 16 + column];
            assert!(
                (got - expected).abs().max_element() < 1e-4,
                "pixel ({column}, {row}): {got} != {expected}"
            );
        }
    }
}

#[test]
fn vertex_colours_are_refused_where_a_number_is_wanted() {
    let text = r#"camera: { position: [0, -5, 0], look_at: [0, 0, 0] }
objects:
  - sphere: { center: [0, 0, 0], radius: 1 }
    material: { reflection: { vertex_colors: {} } }
"#;
    let message = load_text(text, Path::new("bad.yaml"))
        .err()
        .expect("a number texture of vertex colours must be an error")
        .to_string();
    assert!(message.contains("bad.yaml:4:"), "{message}");
    assert!(
        message.contains("`vertex_colors` makes colours"),
        "{message}"
    );
}

/// A PLY file on its own is framed (nothing touches the image border), lit (the mesh shows its
/// colours, the background stays black) and coloured from its vertices.
#[test]
fn a_ply_file_renders_on_its_own_framed_and_lit() {
    let path = scenes().join("models/color-torus.ply");
    assert_eq!(Format::detect(&path).unwrap(), Format::Ply);
    let scene = format::load(&path).unwrap().scene;
    let mut settings = Settings::for_scene(&scene);
    settings.width = 64;
    settings.height = 64;
    let (film, _) = build_and_render(&scene, &settings, None).unwrap();
    let lit = |p: glam::Vec3| p.max_element() > 0.02;
    for i in 0..64 {
        for (x, y) in [(i, 0), (i, 63), (0, i), (63, i)] {
            assert!(
                !lit(film.pixels[y * 64 + x]),
                "the border pixel ({x}, {y}) is covered"
            );
        }
    }
    let covered = film.pixels.iter().filter(|p| lit(**p)).count();
    assert!(covered > 64 * 64 / 5, "only {covered} pixels show the mesh");
    // The hues of the example run around the ring: some pixel is clearly red, some clearly blue.
    let dominant = |c: usize| {
        film.pixels
            .iter()
            .any(|p| p[c] > 0.3 && p[c] > 3.0 * p[(c + 1) % 3] && p[c] > 3.0 * p[(c + 2) % 3])
    };
    assert!(dominant(0) && dominant(1) && dominant(2));
}

/// `lucent convert` of a PLY file gives a native scene that renders the same view: equal but
/// for the camera's look-at point, which is written rounded (about 1e-7 of the view), so shading
/// moves by far less than a level and no pixel changes what it covers (that would be ~0.1).
#[test]
fn a_converted_ply_scene_renders_the_same_image() {
    let path = scenes().join("models/color-torus.ply");
    let direct = format::load(&path).unwrap().scene;
    let (text, warnings) = format::to_native(&path).unwrap();
    assert!(warnings.is_empty());
    let converted = load_text(&text, Path::new("converted.yaml")).unwrap().scene;
    let render = |scene: &lucent::scene::Scene| {
        let mut settings = Settings::for_scene(scene);
        settings.width = 48;
        settings.height = 48;
        build_and_render(scene, &settings, None).unwrap().0.pixels
    };
    let (a, b) = (render(&direct), render(&converted));
    let worst = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (*p - *q).abs().max_element())
        .fold(0.0, f32::max);
    assert!(worst < 1e-3, "a pixel differs by {worst}");
}

/// The example scene reads the same PLY file as a native mesh, with and without its colours.
#[test]
fn the_ply_example_scene_renders() {
    let path = scenes().join("ply.yaml");
    let scene = format::load(&path).unwrap().scene;
    let mut settings = Settings::for_scene(&scene);
    settings.width = 40;
    settings.height = 30;
    let (film, report) = build_and_render(&scene, &settings, None).unwrap();
    assert!(film.pixels.iter().all(|p| p.is_finite()));
    assert_eq!(report.primitives, 1 + 2 * 48 * 24 * 2);
}
