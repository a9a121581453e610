//! Keyframed scenes: values resolve at the frame's time as the interpolation formulas say, bad
//! tracks are reported at file:line:column, and frame n of a run renders the same bits as frame
//! n loaded alone.

use crate::common;

use crate::common::build_and_render;
use lucent::format::{native, LoadError, Loaded};
use lucent::light::LightKind;
use lucent::render::Settings;
use lucent::Vec3;
use std::path::Path;

const PATH: &str = "anim.yaml";

fn at(text: &str, time: f32) -> Loaded {
    native::load_text_at(text, Path::new(PATH), time).unwrap_or_else(|e| panic!("{e}"))
}

/// The error's line, column and message; panics if the text loads.
fn error_at(text: &str, time: f32) -> (usize, usize, String) {
    match native::load_text_at(text, Path::new(PATH), time) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(LoadError::At { location, message }) => (location.line, location.column, message),
        Err(e) => panic!("expected a located error, got {e}"),
    }
}

/// 1-based line and column of the first `needle` in `text`, found after `after` on its line.
fn place(text: &str, line_containing: &str, needle: &str) -> (usize, usize) {
    let (index, line) = text
        .lines()
        .enumerate()
        .find(|(_, l)| l.contains(line_containing))
        .unwrap();
    let start = line.find(line_containing).unwrap();
    (index + 1, start + line[start..].find(needle).unwrap() + 1)
}

fn point_light_position(loaded: &Loaded) -> Vec3 {
    match loaded.scene.lights[0].kind {
        LightKind::Point { position, .. } => position,
        _ => panic!("expected a point light"),
    }
}

const CAMERA: &str = "camera: { position: [0, -5, 0], look_at: [0, 0, 0] }\n";

fn light_track(track: &str) -> String {
    format!("{CAMERA}lights:\n  - point: {{ position: {track} }}\n")
}

#[test]
fn a_linear_track_is_its_keys_at_the_keys_and_their_mean_halfway() {
    let text = light_track("{ keyframes: [[0, [0, 0, 0]], [2, [4, -2, 8]], [3, [4, 0, 0]]] }");
    assert_eq!(point_light_position(&at(&text, 0.0)), Vec3::ZERO);
    assert_eq!(
        point_light_position(&at(&text, 1.0)),
        Vec3::new(2.0, -1.0, 4.0)
    );
    assert_eq!(
        point_light_position(&at(&text, 2.0)),
        Vec3::new(4.0, -2.0, 8.0)
    );
    assert_eq!(
        point_light_position(&at(&text, 2.5)),
        Vec3::new(4.0, -1.0, 4.0)
    );
    // Held before the first key and after the last.
    assert_eq!(point_light_position(&at(&text, -1.0)), Vec3::ZERO);
    assert_eq!(
        point_light_position(&at(&text, 10.0)),
        Vec3::new(4.0, 0.0, 0.0)
    );
}

#[test]
fn a_smooth_track_passes_its_keys_and_follows_a_line_written_as_keys() {
    // Keys on the line p(t) = (t, 2t, -t): Catmull-Rom reproduces it between keys.
    let text = light_track(
        "{ keyframes: [[0, [0, 0, 0]], [1, [1, 2, -1]], [3, [3, 6, -3]], [4, [4, 8, -4]]], interpolation: smooth }",
    );
    for t in [0.0f32, 1.0, 3.0, 4.0] {
        assert_eq!(
            point_light_position(&at(&text, t)),
            Vec3::new(t, 2.0 * t, -t)
        );
    }
    for t in [0.5f32, 1.7, 2.2, 3.9] {
        let p = point_light_position(&at(&text, t));
        assert!(
            (p - Vec3::new(t, 2.0 * t, -t)).length() < 1e-5,
            "t={t}: {p}"
        );
    }
}

#[test]
fn frame_time_is_frame_over_fps() {
    let text = format!(
        "animation: {{ fps: 10 }}\n{}",
        light_track("{ keyframes: [[0, [0, 0, 0]], [1, [10, 0, 0]]] }")
    );
    let parsed = native::parse_text(&text, Path::new(PATH)).unwrap();
    assert_eq!(parsed.fps(), 10.0);
    // Frame 5 at 10 fps is t = 0.5: halfway.
    assert_eq!(
        point_light_position(&parsed.frame(5).unwrap()),
        Vec3::new(5.0, 0.0, 0.0)
    );
    // The default is 24 fps: frame 12 is t = 0.5 as well.
    let default =
        native::parse_text(&text[text.find('\n').unwrap() + 1..], Path::new(PATH)).unwrap();
    assert_eq!(default.fps(), 24.0);
    assert_eq!(
        point_light_position(&default.frame(12).unwrap()),
        Vec3::new(5.0, 0.0, 0.0)
    );
}

#[test]
fn camera_and_transform_keys_animate() {
    let text = "\
camera:
  position: { keyframes: [[0, [0, -10, 0]], [1, [0, -6, 0]]] }
  look_at: [0, 0, 0]
  fov: { keyframes: [[0, 40], [1, 60]] }
objects:
  - sphere: { radius: 1 }
    transform:
      - scale: { keyframes: [[0, 1], [1, 3]] }
      - rotate: { keyframes: [[0, [0, 0, 0]], [1, [0, 0, 90]]] }
      - translate: { keyframes: [[0, [0, 0, 0]], [1, [4, 0, 0]]] }
";
    let half = at(text, 0.5).scene;
    assert_eq!(half.camera.position, Vec3::new(0.0, -8.0, 0.0));
    // fov 50 degrees: tan(25 degrees) as the camera keeps it.
    assert!((half.camera.half_width - 25f32.to_radians().tan()).abs() < 1e-6);
    // Scale 2 about the origin, a rotation (a sphere is unchanged), then a move to x = 2.
    let bounds = half.shapes[0].bounds();
    let center = (bounds.min + bounds.max) * 0.5;
    assert!(
        (center - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-4,
        "{center}"
    );
    assert!(
        ((bounds.max - bounds.min).x - 4.0).abs() < 1e-3,
        "{bounds:?}"
    );
}

#[test]
fn light_colour_intensity_and_direction_animate() {
    let text = format!(
        "{CAMERA}lights:\n  - directional:\n      direction: {{ keyframes: [[0, [0, 0, -1]], [1, [1, 0, 0]]] }}\n      color: {{ keyframes: [[0, [1, 0, 0]], [1, [0, 0, 1]]] }}\n      intensity: {{ keyframes: [[0, 2], [1, 4]] }}\n"
    );
    let light = &at(&text, 0.5).scene.lights[0];
    // Colour [0.5, 0, 0.5] times intensity 3.
    assert_eq!(light.color, Vec3::new(1.5, 0.0, 1.5));
    match light.kind {
        LightKind::Directional { to_light } => {
            let expected = -Vec3::new(0.5, 0.0, -0.5).normalize();
            assert!((to_light - expected).length() < 1e-6, "{to_light}");
        }
        _ => panic!("expected a directional light"),
    }
}

#[test]
fn unsorted_key_times_are_reported_at_the_late_key() {
    let text = format!(
        "{CAMERA}lights:\n  - point:\n      position:\n        keyframes:\n          - [0, [0, 0, 0]]\n          - [2, [1, 0, 0]]\n          - [1.5, [2, 0, 0]]\n"
    );
    let (line, column, message) = error_at(&text, 0.0);
    // At the key's opening bracket.
    assert_eq!((line, column), place(&text, "[1.5", "["), "{message}");
    assert!(message.contains("increase"), "{message}");
    // Equal times are not increasing either.
    let text = light_track("{ keyframes: [[1, [0, 0, 0]], [1, [1, 0, 0]]] }");
    let (line, column, message) = error_at(&text, 0.0);
    assert_eq!((line, column), place(&text, "[1, [1", "["), "{message}");
}

#[test]
fn a_key_of_the_wrong_type_is_reported_at_the_value() {
    // A number where the position needs [x, y, z].
    let text = light_track("{ keyframes: [[0, [0, 0, 0]], [1, 7]] }");
    let (line, column, message) = error_at(&text, 0.0);
    assert_eq!((line, column), place(&text, "[1, 7", "7"), "{message}");
    // A vector where the intensity needs a number.
    let text = format!(
        "{CAMERA}lights:\n  - point: {{ position: [0, 0, 0], intensity: {{ keyframes: [[0, 1], [1, [1, 2, 3]]] }} }}\n"
    );
    let (line, _, message) = error_at(&text, 0.0);
    assert_eq!(line, 3, "{message}");
    // A negative colour component is refused in a key as in a constant.
    let text = format!(
        "{CAMERA}lights:\n  - point: {{ position: [0, 0, 0], color: {{ keyframes: [[0, [1, 1, 1]], [1, [1, -1, 1]]] }} }}\n"
    );
    let (line, column, message) = error_at(&text, 0.0);
    assert_eq!((line, column), place(&text, "-1, 1]", "-1"), "{message}");
}

#[test]
fn a_bad_interpolation_name_is_reported_with_a_suggestion() {
    let text = light_track("{ keyframes: [[0, [0, 0, 0]]], interpolation: smoth }");
    let (line, column, message) = error_at(&text, 0.0);
    assert_eq!((line, column), place(&text, "smoth", "smoth"), "{message}");
    assert!(message.contains("`smooth`"), "{message}");
    let text = light_track("{ keyframes: [[0, [0, 0, 0]]], end_tangents: zero }");
    let (line, _, message) = error_at(&text, 0.0);
    assert_eq!(line, 3, "{message}");
    assert!(message.contains("clamped"), "{message}");
}

#[test]
fn malformed_tracks_are_reported() {
    for (track, expect) in [
        ("{ keyframes: [] }", "at least one"),
        ("{ keyframes: [[0]] }", "[time, value]"),
        ("{ keyframes: [[0, [0, 0, 0], 5]] }", "[time, value]"),
        ("{ keyframes: [[0, [0, 0, 0]]], speed: 2 }", "unknown field"),
    ] {
        let (line, _, message) = error_at(&light_track(track), 0.0);
        assert_eq!(line, 3, "{track}: {message}");
        assert!(message.contains(expect), "{track}: {message}");
    }
    // A rotation is keyframed Euler angles or {axis, angle}, not both.
    let text = format!(
        "{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n    transform: [{{ rotate: {{ axis: [0, 0, 1], angle: 5, keyframes: [[0, [0, 0, 0]]] }} }}]\n"
    );
    let (line, _, message) = error_at(&text, 0.0);
    assert_eq!(line, 4, "{message}");
    assert!(message.contains("either"), "{message}");
}

#[test]
fn an_interpolated_value_that_fails_its_checks_is_reported_at_its_track() {
    // Opposite directions pass through zero halfway.
    let text = format!(
        "{CAMERA}lights:\n  - directional: {{ direction: {{ keyframes: [[0, [1, 0, 0]], [1, [-1, 0, 0]]] }} }}\n"
    );
    assert!(native::load_text_at(&text, Path::new(PATH), 0.25).is_ok());
    let (line, column, message) = error_at(&text, 0.5);
    assert_eq!(
        (line, column),
        place(&text, "{ keyframes", "{"),
        "{message}"
    );
    assert!(message.contains("time 0.5"), "{message}");
    // A scale through zero in a transform.
    let text = format!(
        "{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n    transform: [{{ scale: {{ keyframes: [[0, 1], [1, -1]] }} }}]\n"
    );
    let (line, _, message) = error_at(&text, 0.5);
    assert_eq!(line, 4, "{message}");
}

const ANIMATED: &str = "\
animation: { fps: 4 }
camera:
  position: { keyframes: [[0, [0, -6, 2]], [0.5, [3, -5, 2]], [1.25, [5, -2, 3]]], interpolation: smooth }
  look_at: [0, 0, 0.5]
  fov: 50
image: { width: 40, height: 30, spp: 2 }
lights:
  - point: { position: { keyframes: [[0, [-4, -4, 6]], [1, [4, -4, 6]]] }, intensity: 0.8 }
  - ambient: { color: [0.1, 0.1, 0.1] }
materials:
  red: { color: [0.9, 0.2, 0.1], reflection: 0.2 }
objects:
  - plane: { normal: [0, 0, 1] }
  - sphere: { radius: 0.5 }
    material: red
    transform:
      - translate: { keyframes: [[0, [0, 0, 2]], [0.5, [0, 0, 0.5]], [1, [0, 0, 2]]] }
";

fn render(loaded: Loaded) -> Vec<[u32; 3]> {
    let settings = Settings::for_scene(&loaded.scene);
    let (film, _) = build_and_render(&loaded.scene, &settings, None).unwrap();
    common::pixel_bits(&film.pixels)
}

#[test]
fn frame_three_of_a_run_is_bit_identical_to_frame_three_alone() {
    let parsed = native::parse_text(ANIMATED, Path::new(PATH)).unwrap();
    let run: Vec<_> = (0..=5).map(|n| render(parsed.frame(n).unwrap())).collect();
    let alone = native::parse_text(ANIMATED, Path::new(PATH))
        .unwrap()
        .frame(3)
        .unwrap();
    assert_eq!(run[3], render(alone));
    // And through the time alone: frame 3 at 4 fps is 0.75 s.
    assert_eq!(run[3], render(at(ANIMATED, 0.75)));
    // The frames do move.
    assert_ne!(run[2], run[3]);
    assert_ne!(run[3], run[4]);
}

#[test]
fn a_scene_without_keys_is_the_same_at_every_time() {
    let text = "camera: { position: [0, -5, 1], look_at: [0, 0, 0] }\nimage: { width: 24, height: 16 }\nlights: [{ point: { position: [2, -3, 4] } }]\nobjects: [{ sphere: { radius: 1 } }]\n";
    let still = render(native::load_text(text, Path::new(PATH)).unwrap());
    assert_eq!(still, render(at(text, 7.0)));
}

#[test]
fn the_frames_of_one_parse_share_each_texture_image() {
    use lucent::texture::{ColorSource, ColorTexture};
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/models");
    let text = "camera: { position: [0, -5, 1], look_at: [0, 0, 0] }\n\
        materials:\n  \
        tex: { color: { image: { file: quadrants.png } } }\n\
        objects:\n  \
        - sphere: { center: [0, 0, 0], radius: 1 }\n    \
        material: tex\n    \
        transform: [{ translate: { keyframes: [[0, [0, 0, 0]], [1, [1, 0, 0]]] } }]\n";
    let parsed = native::parse_text(text, &models.join("s.yaml")).unwrap();
    let image_of = |loaded: &Loaded| {
        let textures = loaded
            .scene
            .materials
            .iter()
            .find_map(|m| m.textures.as_ref());
        match textures.and_then(|t| t.color.as_ref()) {
            Some(ColorSource::Texture(texture)) => match &**texture {
                ColorTexture::Image { image, .. } => image.clone(),
                other => panic!("not an image texture: {other:?}"),
            },
            other => panic!("no colour texture: {other:?}"),
        }
    };
    let first = image_of(&parsed.frame(0).unwrap());
    let later = image_of(&parsed.frame(12).unwrap());
    // One decoded image for the whole run, not one read per frame.
    assert!(std::sync::Arc::ptr_eq(&first, &later));
    // A separate parse reads the file again.
    let other = native::parse_text(text, &models.join("s.yaml")).unwrap();
    assert!(!std::sync::Arc::ptr_eq(
        &first,
        &image_of(&other.frame(0).unwrap())
    ));
}
