//! Lights end to end, from scene text: soft shadows of a rectangle light against the analytic
//! visible fraction, filtered shadows through panes of known transmission, ambient occlusion of
//! an open plane and of corners against closed forms, and the loader's light errors.

use lucent::accel::Accel;
use lucent::format::{native, LoadError};
use lucent::integrator::Integrator;
use lucent::light::{LightKind, Shadows};
use lucent::scene::Scene;
use lucent::Vec3;
use std::path::Path;

const CAMERA: &str = "camera: { position: [0, -5, 3], look_at: [0, 0, 0] }\n";

fn scene(text: &str) -> Scene {
    native::load_text(&format!("{CAMERA}{text}"), Path::new("test.yaml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

/// What light `light` lets reach `point` (normal +z), as the integrator's shadow rays see it.
fn visibility(scene: &Scene, point: Vec3, light: usize) -> Vec3 {
    let accel = Accel::build(&scene.shapes);
    let integrator = Integrator::new(scene, &accel, 5);
    let mut context = integrator.context();
    context.begin_sample(12345, 0, 0);
    integrator.light_visibility(point, Vec3::Z, light, &mut context)
}

fn close(a: Vec3, b: Vec3, tolerance: f32) -> bool {
    (a - b).abs().max_element() <= tolerance
}

#[test]
fn rectangle_light_penumbra_matches_the_visible_fraction_of_the_light() {
    // Light: the square x, y in [-1, 1] at z = 4. Occluder: the half-plane x < 0 at z = 2. From
    // (x0, 0, 0), the light point (xs, ys, 4) is hidden when the segment crosses z = 2 at
    // x = (x0 + xs) / 2 < 0, so the visible fraction is clamp((1 + x0) / 2, 0, 1).
    let s = scene(
        "lights:\n  - rectangle: { corner: [-1, -1, 4], edge_u: [2, 0, 0], edge_v: [0, 2, 0], samples: 16 }\n\
         objects:\n  - polygon: { vertices: [[-100, -100, 2], [0, -100, 2], [0, 100, 2], [-100, 100, 2]] }\n",
    );
    for x0 in [
        -1.3f32, -1.0, -0.8, -0.5, -0.2, 0.0, 0.1, 0.4, 0.75, 1.0, 1.4,
    ] {
        let expected = ((1.0 + x0) / 2.0).clamp(0.0, 1.0);
        let got = visibility(&s, Vec3::new(x0, 0.3, 0.0), 0);
        // 16 x 16 strata: only one column of strata straddles the shadow edge.
        assert!(
            close(got, Vec3::splat(expected), 0.03),
            "x0 = {x0}: visible {got:?}, analytic {expected}"
        );
        if expected == 0.0 || expected == 1.0 {
            assert_eq!(
                got,
                Vec3::splat(expected),
                "x0 = {x0}: umbra / fully lit is exact"
            );
        }
    }
}

#[test]
fn rectangle_given_by_center_and_size_is_the_same_light() {
    let by_corner = scene(
        "lights:\n  - rectangle: { corner: [-1, -0.5, 4], edge_u: [2, 0, 0], edge_v: [0, 1, 0] }\n",
    );
    let by_center = scene(
        "lights:\n  - rectangle: { center: [0, 0, 4], size: [2, 1], normal: [0, 0, -1], width_axis: [1, 0, 0] }\n",
    );
    let corners = |s: &Scene| match &s.lights[0].kind {
        LightKind::Rectangle {
            corner,
            edge_u,
            edge_v,
            ..
        } => {
            let mut c = [
                *corner,
                *corner + *edge_u,
                *corner + *edge_v,
                *corner + *edge_u + *edge_v,
            ]
            .map(|p| (p * 1e4).round().to_array().map(|x| x as i64));
            c.sort();
            c
        }
        other => panic!("not a rectangle: {other:?}"),
    };
    assert_eq!(corners(&by_corner), corners(&by_center));
}

const GLASS_PANE: &str =
    "polygon: { vertices: [[-10, -10, 2], [10, -10, 2], [10, 10, 2], [-10, 10, 2]] }";

#[test]
fn filtered_shadow_through_panes_is_the_product_of_colour_times_transmission() {
    let lights = "lights:\n  - point: { position: [0, 0, 5] }\n";
    let materials =
        "materials:\n  amber: { color: [1, 0.5, 0.25], transmission: 0.8, diffuse: 0 }\n  \
                     blue: { color: [0.2, 0.4, 1], transmission: 0.5 }\n";
    let one = Vec3::new(1.0, 0.5, 0.25) * 0.8;
    let two = Vec3::new(0.2, 0.4, 1.0) * 0.5;

    let single = scene(&format!(
        "{lights}{materials}objects:\n  - {GLASS_PANE}\n    material: amber\n"
    ));
    assert!(close(visibility(&single, Vec3::ZERO, 0), one, 1e-6));

    // Two panes: the light crosses both.
    let double = scene(&format!(
        "{lights}{materials}objects:\n  - {GLASS_PANE}\n    material: amber\n  \
         - polygon: {{ vertices: [[-10, -10, 3], [10, -10, 3], [10, 10, 3], [-10, 10, 3]] }}\n    material: blue\n"
    ));
    assert!(close(visibility(&double, Vec3::ZERO, 0), one * two, 1e-6));

    // A slab has two surfaces, each filtering.
    let slab = scene(&format!(
        "{lights}{materials}objects:\n  - box: {{ min: [-10, -10, 2], max: [10, 10, 2.1] }}\n    material: amber\n"
    ));
    assert!(close(visibility(&slab, Vec3::ZERO, 0), one * one, 1e-6));

    // An opaque object behind the pane blocks the light however it is found.
    let blocked = scene(&format!(
        "{lights}{materials}objects:\n  - {GLASS_PANE}\n    material: amber\n  \
         - sphere: {{ center: [0, 0, 3.5], radius: 0.5 }}\n"
    ));
    assert_eq!(visibility(&blocked, Vec3::ZERO, 0), Vec3::ZERO);

    // Opaque mode: the pane blocks; none: nothing does.
    for (mode, expected) in [("opaque", Vec3::ZERO), ("none", Vec3::ONE)] {
        let s = scene(&format!(
            "lights:\n  - point: {{ position: [0, 0, 5], shadows: {mode} }}\n{materials}objects:\n  - {GLASS_PANE}\n    material: amber\n"
        ));
        assert_eq!(visibility(&s, Vec3::ZERO, 0), expected, "{mode}");
    }
}

#[test]
fn filtered_shadow_colours_the_rendered_floor() {
    // A white floor lit straight down through an amber pane: the floor's colour is the light
    // times the filter (diffuse 1, cosine 1, no ambient).
    let s = scene(&format!(
        "image: {{ width: 8, height: 8 }}\n\
         lights:\n  - directional: {{ direction: [0, 0, -1] }}\n\
         materials:\n  amber: {{ color: [1, 0.5, 0.25], transmission: 0.8, diffuse: 0 }}\n\
         objects:\n  - plane: {{ normal: [0, 0, 1], distance: 0 }}\n  - {GLASS_PANE}\n    material: amber\n"
    ));
    let mut s = s;
    s.camera = lucent::camera::Camera::look_at(
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::Y,
        10.0,
    )
    .unwrap();
    let settings = lucent::render::Settings::for_scene(&s);
    let (film, _) = crate::common::build_and_render(&s, &settings, None).unwrap();
    let expected = Vec3::new(1.0, 0.5, 0.25) * 0.8;
    for p in &film.pixels {
        assert!(close(*p, expected, 1e-6), "{p:?}");
    }
}

#[test]
fn ambient_occlusion_of_an_open_plane_is_one() {
    let s = scene(
        "lights:\n  - ambient_occlusion: { samples: 8 }\nobjects:\n  - plane: { normal: [0, 0, 1] }\n",
    );
    for point in [Vec3::ZERO, Vec3::new(3.0, -7.0, 0.0)] {
        assert_eq!(visibility(&s, point, 0), Vec3::ONE);
    }
}

#[test]
fn ambient_occlusion_in_corners_matches_the_closed_forms() {
    // Floor and two walls meeting at the origin. Cosine-weighted directions have a uniform
    // azimuth, and every direction toward an infinite wall hits it: next to one wall half the
    // sky is open, in the corner of two a quarter.
    let walls = "objects:\n  - plane: { normal: [0, 0, 1] }\n  - plane: { normal: [1, 0, 0] }\n  \
                 - plane: { normal: [0, 1, 0] }\n";
    let s = scene(&format!(
        "lights:\n  - ambient_occlusion: {{ samples: 32 }}\n{walls}"
    ));
    let corner = visibility(&s, Vec3::new(1e-3, 1e-3, 0.0), 0);
    assert!(close(corner, Vec3::splat(0.25), 0.01), "{corner:?}");
    let one_wall = scene(
        "lights:\n  - ambient_occlusion: { samples: 32 }\n\
         objects:\n  - plane: { normal: [0, 0, 1] }\n  - plane: { normal: [1, 0, 0] }\n",
    );
    let by_one_wall = visibility(&one_wall, Vec3::new(1e-3, 0.0, 0.0), 0);
    assert!(
        close(by_one_wall, Vec3::splat(0.5), 0.01),
        "{by_one_wall:?}"
    );

    // With max_distance D at distance d from one wall, a direction is blocked when its
    // horizontal component toward the wall exceeds c = d / D. Cosine-weighted directions project
    // to uniform points of the unit disc, so the blocked fraction is the disc's segment beyond c:
    // (acos c - c sqrt(1 - c^2)) / pi.
    let s = scene(
        "lights:\n  - ambient_occlusion: { samples: 32, max_distance: 1 }\n\
         objects:\n  - plane: { normal: [0, 0, 1] }\n  - plane: { normal: [1, 0, 0] }\n",
    );
    for d in [0.1f32, 0.3, 0.5, 0.8] {
        let c = d;
        let blocked = (c.acos() - c * (1.0 - c * c).sqrt()) / std::f32::consts::PI;
        let got = visibility(&s, Vec3::new(d, 0.0, 0.0), 0);
        assert!(
            close(got, Vec3::splat(1.0 - blocked), 0.01),
            "d = {d}: {got:?} vs {}",
            1.0 - blocked
        );
    }
    // Beyond max_distance the wall does not count.
    assert_eq!(visibility(&s, Vec3::new(1.5, 0.0, 0.0), 0), Vec3::ONE);
}

#[test]
fn every_light_kind_loads_with_its_colour_times_intensity() {
    let s = scene(
        "lights:\n\
         \x20 - point: { position: [0, 0, 5], color: [1, 0.5, 0.5], intensity: 2, inverse_square: true }\n\
         \x20 - directional: { direction: [0, 0, -2] }\n\
         \x20 - spot: { position: [0, 0, 5], point_at: [0, 0, 0], cone_angle: 30, penumbra_angle: 5 }\n\
         \x20 - rectangle: { center: [0, 0, 4], size: [1, 2] }\n\
         \x20 - disc: { center: [0, 0, 4], radius: 0.5, samples: 3 }\n\
         \x20 - sphere: { center: [0, 0, 4], radius: 0.5, shadows: opaque }\n\
         \x20 - ambient_occlusion: { color: [0.2, 0.2, 0.3], max_distance: 3 }\n\
         \x20 - ambient: { color: [0.1, 0.1, 0.1] }\n",
    );
    assert_eq!(s.lights.len(), 7);
    assert_eq!(s.lights[0].color, Vec3::new(2.0, 1.0, 1.0));
    assert!(matches!(
        s.lights[0].kind,
        LightKind::Point {
            inverse_square: true,
            ..
        }
    ));
    assert_eq!(
        s.lights[1].kind,
        LightKind::Directional { to_light: Vec3::Z }
    );
    match &s.lights[2].kind {
        LightKind::Spot(spot) => {
            assert!((spot.axis - -Vec3::Z).length() < 1e-6);
            assert!((spot.cos_outer - 30f32.to_radians().cos()).abs() < 1e-6);
            assert!((spot.cos_inner - 25f32.to_radians().cos()).abs() < 1e-6);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.lights[3].sample_count(), 16, "default 4 x 4 strata");
    assert_eq!(s.lights[4].sample_count(), 9);
    assert_eq!(s.lights[5].shadows, Shadows::Opaque);
    assert_eq!(s.lights[0].shadows, Shadows::Filtered, "the default");
    assert_eq!(s.ambient, Vec3::splat(0.1));
}

fn error(text: &str) -> (usize, String) {
    match native::load_text(&format!("{CAMERA}{text}"), Path::new("test.yaml")) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(LoadError::At { location, message }) => (location.line, message),
        Err(e) => panic!("expected a located error, got {e}"),
    }
}

#[test]
fn bad_lights_are_reported_at_their_line() {
    let cases = [
        (
            "spot: { position: [0, 0, 5], cone_angle: 30 }",
            "exactly one of `direction` and `point_at`",
        ),
        (
            "spot: { position: [0, 0, 5], direction: [0, 0, -1], point_at: [0, 0, 0], cone_angle: 30 }",
            "exactly one of",
        ),
        (
            "spot: { position: [0, 0, 5], point_at: [0, 0, 5], cone_angle: 30 }",
            "must differ",
        ),
        (
            "spot: { position: [0, 0, 5], direction: [0, 0, -1], cone_angle: 30, penumbra_angle: 40 }",
            "cannot exceed",
        ),
        (
            "spot: { position: [0, 0, 5], direction: [0, 0, -1], cone_angle: 190 }",
            "below 180",
        ),
        (
            "rectangle: { corner: [0, 0, 4], edge_u: [1, 0, 0] }",
            "needs `edge_u` and `edge_v`",
        ),
        (
            "rectangle: { corner: [0, 0, 4], edge_u: [1, 0, 0], edge_v: [2, 0, 0] }",
            "not parallel",
        ),
        (
            "rectangle: { corner: [0, 0, 4], edge_u: [1, 0, 0], edge_v: [0, 1, 0], size: [1, 1] }",
            "not both",
        ),
        (
            "rectangle: { center: [0, 0, 4], size: [1, 1], width_axis: [0, 0, 1] }",
            "must not be along",
        ),
        ("disc: { center: [0, 0, 4], radius: 1, samples: 0 }", "from 1 to 64"),
        ("sphere: { center: [0, 0, 4], radius: -1 }", "positive"),
        (
            "point: { position: [0, 0, 4], shadows: soft }",
            "filtered",
        ),
    ];
    for (light, wanted) in cases {
        let (line, message) = error(&format!(
            "lights:\n  - ambient: {{ color: [0, 0, 0] }}\n  - {light}\n"
        ));
        assert_eq!(line, 4, "{light}: {message}");
        assert!(message.contains(wanted), "{light}: {message}");
    }
}

#[test]
fn filtered_shadow_reads_textured_transmission_and_colour_at_the_crossing() {
    // A pane at z = 2 whose transmission is a checker of unit cubes: 0 where floor(x) + floor(y)
    // + floor(z) is even, 0.75 where odd (z = 2 is even, so odd x + y cells let light through);
    // its colour is a 3-D gradient in x. A point light straight above each floor point sends its
    // shadow ray vertically, so the pane is crossed at the same (x, y).
    let s = scene(
        "lights:\n  - point: { position: [0.0, 0.0, 50] }\n\
         materials:\n  checkered: { color: { gradient: { direction: [1, 0, 0] }, colors: [[1, 0, 0], [0, 0, 1]] }, \
         transmission: { checker: {}, range: [0, 0.75] } }\n\
         objects:\n  - polygon: { vertices: [[-10, -10, 2], [10, -10, 2], [10, 10, 2], [-10, 10, 2]] }\n    material: checkered\n",
    );
    for (x, y) in [
        (0.5f32, 0.5f32),
        (1.5, 0.5),
        (0.5, 1.5),
        (1.5, 1.5),
        (0.25, -0.5),
    ] {
        // The shadow ray to (0, 0, 50) from (x, y, 0) crosses z = 2 at 48/50 of (x, y).
        let (cx, cy) = (x * 0.96, y * 0.96);
        let odd = (cx.floor() + cy.floor() + 2.0) as i32 % 2 != 0;
        let gradient = cx.clamp(0.0, 1.0);
        let color = Vec3::new(1.0 - gradient, 0.0, gradient);
        let expected = if odd { color * 0.75 } else { Vec3::ZERO };
        let got = visibility(&s, Vec3::new(x, y, 0.0), 0);
        assert!(
            close(got, expected, 1e-3),
            "({x}, {y}): {got:?}, expected {expected:?}"
        );
    }
}
