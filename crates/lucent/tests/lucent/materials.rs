//! Materials and textures end to end: scenes written here, rendered, and the pixels compared
//! with values known independently (Beer-Lambert through a slab, the reflectance of a glass
//! slab, energy conservation of a Fresnel dielectric, emission, one-sided surfaces), plus solid
//! textures following their object, and loader messages for bad textures.

use crate::common::build_and_render;
use lucent::film::AovSet;
use lucent::format::native::load_text;
use lucent::render::Settings;
use lucent::scene::Scene;
use lucent::Vec3;
use std::path::Path;

fn scene(text: &str) -> Scene {
    load_text(text, Path::new("test.yaml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

fn render(scene: &Scene) -> Vec<Vec3> {
    let settings = Settings {
        aovs: AovSet::default(),
        threads: 1,
        ..Settings::for_scene(scene)
    };
    build_and_render(scene, &settings, None).unwrap().0.pixels
}

/// The centre pixel of a 3 x 3 render.
fn centre(text: &str) -> Vec3 {
    render(&scene(text))[4]
}

fn close(a: Vec3, b: Vec3, tolerance: f32) -> bool {
    (a - b).abs().max_element() <= tolerance
}

const LOOK_ALONG_Y: &str =
    "camera: { position: [0, -5, 0], look_at: [0, 0, 0], up: [0, 0, 1], fov: 10 }\n";

#[test]
fn beer_lambert_through_a_slab_is_exp_minus_a_d() {
    // A slab 2 thick (y from -1 to 1), index 1 so the ray goes straight, nothing reflected:
    // the white background seen through it is exp(-absorption * 2).
    let text = format!(
        "{LOOK_ALONG_Y}image: {{ width: 3, height: 3, background: [1, 1, 1], max_depth: 10 }}
objects:
  - box: {{ min: [-10, -1, -10], max: [10, 1, 10] }}
    material: {{ diffuse: 0, transmission: 1, ior: 1, absorption: [0.5, 0.1, 0] }}
"
    );
    let expected = Vec3::new((-1.0f32).exp(), (-0.2f32).exp(), 1.0);
    let got = centre(&text);
    // Ray origins are nudged off surfaces, shortening the path inside by about 1e-4.
    assert!(close(got, expected, 1e-4), "{got} vs {expected}");
}

#[test]
fn beer_lambert_scales_with_thickness() {
    let through = |half: f32| {
        centre(&format!(
            "{LOOK_ALONG_Y}image: {{ width: 3, height: 3, background: [1, 1, 1] }}
objects:
  - box: {{ min: [-10, {}, -10], max: [10, {half}, 10] }}
    material: {{ diffuse: 0, transmission: 1, ior: 1, absorption: [0.3, 0.3, 0.3] }}
",
            -half
        ))
        .x
    };
    for half in [0.25f32, 0.5, 1.5] {
        assert!((through(half) - (-0.3 * 2.0 * half).exp()).abs() < 1e-4);
    }
}

/// An emissive wall behind the camera; a Fresnel glass slab in front; black behind the slab.
/// What the camera sees is the slab's reflectance: the front face reflects R = ((n-1)/(n+1))^2 and
/// the light bouncing between the faces adds up to 2R / (1 + R) (incoherent slab, no absorption).
#[test]
fn fresnel_glass_slab_reflects_two_r_over_one_plus_r() {
    for (fresnel, tolerance) in [("exact", 1e-4), ("schlick", 1e-4)] {
        let text = format!(
            "{LOOK_ALONG_Y}image: {{ width: 3, height: 3, max_depth: 30 }}
objects:
  - plane: {{ normal: [0, 1, 0], distance: -8 }}
    material: {{ diffuse: 0, emission: [1, 1, 1] }}
  - box: {{ min: [-50, -0.5, -50], max: [50, 0.5, 50] }}
    material: {{ diffuse: 0, transmission: 1, ior: 1.5, fresnel: {fresnel} }}
"
        );
        let r = 0.04f32;
        let expected = 2.0 * r / (1.0 + r);
        let got = centre(&text);
        assert!(
            close(got, Vec3::splat(expected), tolerance),
            "{fresnel}: {got} vs {expected}"
        );
    }
}

/// In a uniformly white world a Fresnel dielectric disappears: whatever it does not reflect it
/// transmits (R + T = 1 at every angle), up to the light lost at the depth limit.
#[test]
fn fresnel_sphere_in_a_white_world_is_invisible() {
    let text = "camera: { position: [0, -5, 0], look_at: [0, 0, 0], up: [0, 0, 1], fov: 30 }
image: { width: 9, height: 9, background: [1, 1, 1], max_depth: 40 }
objects:
  - sphere: { radius: 1 }
    material: { diffuse: 0, transmission: 1, ior: 1.5, fresnel: exact }
";
    for (i, p) in render(&scene(text)).iter().enumerate() {
        assert!(close(*p, Vec3::ONE, 2e-3), "pixel {i}: {p}");
    }
}

#[test]
fn emission_glows_without_lights() {
    let text = format!(
        "{LOOK_ALONG_Y}image: {{ width: 3, height: 3 }}
objects:
  - sphere: {{ radius: 1 }}
    material: {{ color: [0.5, 0.5, 0.5], emission: [0.2, 0.4, 0.8] }}
"
    );
    assert_eq!(centre(&text), Vec3::new(0.2, 0.4, 0.8));
}

/// A triangle facing away from the camera (its normal points to +y, the camera is at -y) with
/// a light beside the camera: two-sided it is lit, one-sided it shows only the ambient light.
#[test]
fn one_sided_surfaces_are_lit_only_on_the_front() {
    let with = |two_sided: bool| {
        centre(&format!(
            "{LOOK_ALONG_Y}image: {{ width: 3, height: 3 }}
lights:
  - point: {{ position: [0, -5, 0] }}
  - ambient: {{ color: [0.1, 0.1, 0.1] }}
objects:
  - triangle: {{ vertices: [[-5, 0, -5], [0, 0, 5], [5, 0, -5]] }}
    material: {{ color: [1, 1, 1], two_sided: {two_sided} }}
"
        ))
    };
    // The winding [-5,0,-5] -> [0,0,5] -> [5,0,-5] has normal along +y (away from the camera).
    let (two, one) = (with(true), with(false));
    assert!(close(two, Vec3::splat(1.1), 1e-4), "two-sided: {two}");
    assert!(
        close(one, Vec3::splat(0.1), 1e-6),
        "one-sided from behind: {one}"
    );
}

#[test]
fn reflection_colour_tints_the_mirror() {
    let text = format!(
        "{LOOK_ALONG_Y}image: {{ width: 3, height: 3 }}
objects:
  - plane: {{ normal: [0, 1, 0], distance: -8 }}
    material: {{ diffuse: 0, emission: [1, 1, 1] }}
  - box: {{ min: [-50, -0.5, -50], max: [50, 0.5, 50] }}
    material: {{ diffuse: 0, reflection: 0.5, reflection_color: [1, 0.5, 0] }}
"
    );
    assert!(close(centre(&text), Vec3::new(0.5, 0.25, 0.0), 1e-6));
}

/// A checker on a sphere, and the same sphere moved by a transform with the camera moved alike:
/// the texture moves with the object, so the images match (up to rounding at cell edges).
#[test]
fn solid_textures_move_with_their_object() {
    let material = "material: { color: { checker: {}, colors: [[1, 1, 1], [0, 0, 0]], transform: [{ scale: 0.4 }] }, diffuse: 1 }";
    let lights = "lights: [ { point: { position: [LX, -10, 10] } } ]";
    let at = |x: f32, object: &str| {
        let camera = format!(
            "camera: {{ position: [{x}, -5, 0], look_at: [{x}, 0, 0], up: [0, 0, 1], fov: 30 }}\n"
        );
        format!(
            "{camera}image: {{ width: 32, height: 32 }}\n{}\n{object}",
            lights.replace("LX", &x.to_string())
        )
    };
    let reference = render(&scene(&at(
        0.0,
        &format!("objects:\n  - sphere: {{ radius: 1 }}\n    {material}\n"),
    )));
    let variants = [
        // Baked into a world-space sphere.
        format!("objects:\n  - sphere: {{ radius: 1 }}\n    transform: [{{ translate: [3, 0, 0] }}]\n    {material}\n"),
        // Through a transform wrapper: a barely uneven scale is no similarity, so the sphere is
        // not baked.
        format!("objects:\n  - sphere: {{ radius: 1 }}\n    transform: [{{ scale: [1, 1, 1.0001] }}, {{ translate: [3, 0, 0] }}]\n    {material}\n"),
        // An instance of a definition.
        format!("definitions:\n  ball:\n    - sphere: {{ radius: 1 }}\nobjects:\n  - instance: ball\n    transform: [{{ translate: [3, 0, 0] }}]\n    {material}\n"),
        // A material inside a definition, the instance moved.
        format!("definitions:\n  ball:\n    - sphere: {{ radius: 1 }}\n      {material}\nobjects:\n  - instance: ball\n    transform: [{{ translate: [3, 0, 0] }}]\n"),
    ];
    for (i, objects) in variants.iter().enumerate() {
        let moved = render(&scene(&at(3.0, objects)));
        let differing = reference
            .iter()
            .zip(&moved)
            .filter(|(a, b)| !close(**a, **b, 0.02))
            .count();
        assert!(
            differing <= reference.len() / 50,
            "variant {i}: {differing} of {} pixels differ",
            reference.len()
        );
    }
    // And the texture is not just constant: the checker shows both colours.
    let black = reference.iter().filter(|p| p.max_element() < 0.01).count();
    let lit = reference.iter().filter(|p| p.max_element() > 0.3).count();
    assert!(black > 20 && lit > 20, "{black} black, {lit} lit");
}

fn load_error(text: &str) -> String {
    match load_text(text, Path::new("bad.yaml")) {
        Ok(_) => panic!("loaded a bad scene"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_textures_are_reported_where_written() {
    let camera = "camera: { position: [0, -5, 0], look_at: [0, 0, 0] }\n";
    let missing_map = format!(
        "{camera}objects:\n  - sphere: {{ radius: 1 }}\n    material: {{ color: {{ marble: {{}} }} }}\n"
    );
    let e = load_error(&missing_map);
    assert!(e.contains("bad.yaml:4:") && e.contains("color_map"), "{e}");

    let two_patterns = format!(
        "{camera}objects:\n  - sphere: {{ radius: 1 }}\n    material: {{ color: {{ marble: {{}}, wood: {{}}, color_map: [[0, [1, 1, 1]]] }} }}\n"
    );
    let e = load_error(&two_patterns);
    assert!(
        e.contains("one pattern") && e.contains("bad.yaml:4:"),
        "{e}"
    );

    let typo = format!(
        "{camera}objects:\n  - sphere: {{ radius: 1 }}\n    material: {{ color: {{ checker: {{}}, colours: [[1, 1, 1], [0, 0, 0]] }} }}\n"
    );
    let e = load_error(&typo);
    assert!(e.contains("did you mean `colors`"), "{e}");

    let missing_image = format!(
        "{camera}objects:\n  - sphere: {{ radius: 1 }}\n    material: {{ color: {{ image: {{ file: nowhere.png }} }} }}\n"
    );
    let e = load_error(&missing_image);
    assert!(
        e.contains("nowhere.png") && e.contains("bad.yaml:4:"),
        "{e}"
    );

    let octaves = format!(
        "{camera}objects:\n  - sphere: {{ radius: 1 }}\n    material: {{ diffuse: {{ fbm: {{ octaves: 99 }} }} }}\n"
    );
    let e = load_error(&octaves);
    assert!(e.contains("octaves") && e.contains("bad.yaml:4:"), "{e}");
}
