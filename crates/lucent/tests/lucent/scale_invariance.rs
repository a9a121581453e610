//! A scene scaled about the origin by any factor renders the same picture: ray offsets, shadow-ray
//! ranges and intersection tolerances must all be relative to the scene's size.
//!
//! The scene is written as NFF text with every length multiplied by the scale factor (camera from
//! and at, light positions, vertices, centres, radii); colours, angles and resolution are not
//! lengths and stay. It has a diffuse floor polygon, a diffuse sphere, a cone, a glass sphere, a
//! mirror sphere and a mirror polygon, lit by two coloured point lights.

use crate::common;

use crate::common::build_and_render;
use lucent::format::Loaded;
use lucent::render::Settings;
use lucent::stats::RenderReport;
use lucent::Vec3;

const WIDTH: u32 = 160;
const HEIGHT: u32 = 120;

/// Spheres (centre, radius) in unit-scale coordinates, and the bounding spheres of the cone and the
/// mirror polygon: everything that can block a view of the floor or a light.
const BLOCKERS: [([f64; 3], f64); 5] = [
    ([-2.5, 1.5, 1.0], 1.0),    // diffuse sphere
    ([1.2, -1.0, 0.9], 0.9),    // glass sphere
    ([2.8, 2.5, 1.3], 1.3),     // mirror sphere
    ([-0.5, 3.0, 1.0], 1.281),  // cone: radius 0.8 at z 0, 0.1 at z 2
    ([-2.5, 5.0, 1.25], 1.953), // mirror polygon, x -4..-1, z 0..2.5
];
const LIGHTS: [([f64; 3], [f64; 3]); 2] = [
    ([-6.0, -8.0, 10.0], [0.6, 0.6, 0.6]),
    ([8.0, -4.0, 6.0], [0.4, 0.35, 0.3]),
];
const FLOOR_COLOR: [f64; 3] = [0.8, 0.75, 0.7];
const FLOOR_KD: f64 = 0.9;
const FLOOR_HALF_SIZE: f64 = 8.0;
const EYE: [f64; 3] = [0.0, -10.0, 4.0];

fn scene_text(scale: f64) -> String {
    let n = |v: f64| format!("{}", v * scale);
    let p = |v: [f64; 3]| format!("{} {} {}", n(v[0]), n(v[1]), n(v[2]));
    let f = FLOOR_HALF_SIZE;
    let mut s = String::new();
    s += "b 0.1 0.15 0.3\n";
    s += &format!(
        "v\nfrom {}\nat {}\nup 0 0 1\nangle 40\nhither {}\nresolution {WIDTH} {HEIGHT}\n",
        p(EYE),
        p([0.0, 0.0, 1.0]),
        n(0.01)
    );
    for (position, color) in LIGHTS {
        s += &format!("l {} {} {} {}\n", p(position), color[0], color[1], color[2]);
    }
    // The floor: diffuse only (no highlight, no reflection), so it is ambient + Lambert exactly.
    s += &format!(
        "f {} {} {} {FLOOR_KD} 0 1 0 1\n",
        FLOOR_COLOR[0], FLOOR_COLOR[1], FLOOR_COLOR[2]
    );
    s += &format!(
        "p 4\n{}\n{}\n{}\n{}\n",
        p([-f, -f, 0.0]),
        p([f, -f, 0.0]),
        p([f, f, 0.0]),
        p([-f, f, 0.0])
    );
    s += "f 0.9 0.2 0.15 0.8 0.3 40 0 1\n";
    s += &format!("s {} {}\n", p(BLOCKERS[0].0), n(BLOCKERS[0].1));
    s += "f 1 1 1 0.05 0.1 300 0.9 1.5\n";
    s += &format!("s {} {}\n", p(BLOCKERS[1].0), n(BLOCKERS[1].1));
    s += "f 0.9 0.9 0.95 0.1 0.9 200 0 1\n";
    s += &format!("s {} {}\n", p(BLOCKERS[2].0), n(BLOCKERS[2].1));
    s += "f 0.2 0.6 0.9 0.8 0.4 30 0 1\n";
    s += &format!(
        "c {} {}\n{} {}\n",
        p([-0.5, 3.0, 0.0]),
        n(0.8),
        p([-0.5, 3.0, 2.0]),
        n(0.1)
    );
    s += "f 0.8 0.85 0.9 0.1 0.8 100 0 1\n";
    s += &format!(
        "p 4\n{}\n{}\n{}\n{}\n",
        p([-4.0, 5.0, 0.0]),
        p([-1.0, 5.0, 0.0]),
        p([-1.0, 5.0, 2.5]),
        p([-4.0, 5.0, 2.5])
    );
    s
}

fn render_at(scale: f64) -> (Loaded, Vec<[u8; 3]>, RenderReport) {
    let loaded = common::parse_nff(&scene_text(scale), &format!("scaled-{scale}.nff"));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    assert_eq!(loaded.scene.shapes.len(), 6);
    let settings = Settings {
        width: WIDTH,
        height: HEIGHT,
        spp: 1,
        max_depth: 5,
        threads: 0,
        seed: 0,
        aovs: Default::default(),
        integrator: Default::default(),
        path: Default::default(),
    };
    let (film, report) = build_and_render(&loaded.scene, &settings, None).unwrap();
    assert_eq!(report.rays.nonfinite_pixels, 0, "scale {scale}");
    let bytes = common::to_bytes(&film.pixels);
    (loaded, bytes, report)
}

fn close(a: u64, b: u64, fraction: f64) -> bool {
    (a as f64 - b as f64).abs() <= fraction * a.max(b) as f64
}

fn same_picture_at(scale: f64) {
    let (_, base, base_report) = render_at(1.0);
    let (_, scaled, report) = render_at(scale);
    let (differing, largest) = common::count_differing(&base, &scaled, 2);
    let allowed = base.len() / 200; // 0.5 %
    eprintln!(
        "scale {scale}: {differing} pixels differ by more than 2/255 (largest {largest}/255)"
    );
    assert!(
        differing <= allowed,
        "scale {scale}: {differing} of {} pixels differ by more than 2/255 from scale 1 (largest difference {largest}/255; at most {allowed} allowed)",
        base.len()
    );
    let (a, b) = (base_report.rays, report.rays);
    assert_eq!(a.eye_rays, b.eye_rays);
    for (what, x, y) in [
        ("eye hits", a.eye_hits, b.eye_hits),
        ("reflection rays", a.reflection_rays, b.reflection_rays),
        ("refraction rays", a.refraction_rays, b.refraction_rays),
        ("shadow rays", a.shadow_rays, b.shadow_rays),
    ] {
        assert!(
            close(x, y, 0.01),
            "scale {scale}: {what} {y} vs {x} at scale 1"
        );
    }
}

#[test]
fn the_scene_exercises_every_ray_kind() {
    let (_, pixels, report) = render_at(1.0);
    let r = report.rays;
    assert!(
        r.reflection_rays > 1000 && r.refraction_rays > 500 && r.shadow_rays > 10_000,
        "{r:?}"
    );
    assert!(r.eye_hits > r.eye_rays / 2, "{r:?}");
    let mut distinct = pixels.clone();
    distinct.sort();
    distinct.dedup();
    assert!(
        distinct.len() > 1000,
        "only {} distinct colours",
        distinct.len()
    );
}

#[test]
fn scaled_down_by_1e3_renders_the_same_picture() {
    same_picture_at(1e-3);
}

#[test]
fn scaled_up_by_1e4_renders_the_same_picture() {
    same_picture_at(1e4);
}

#[test]
fn scaled_down_by_1e6_renders_the_same_picture() {
    same_picture_at(1e-6);
}

#[test]
fn scaled_up_by_1e6_renders_the_same_picture() {
    same_picture_at(1e6);
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Does the segment from `a` to `b` pass within `margin` of any blocker's bounding sphere?
fn blocked(a: [f64; 3], b: [f64; 3], margin: f64) -> bool {
    let d = sub(b, a);
    let length2 = dot(d, d);
    BLOCKERS.iter().any(|&(c, r)| {
        let t = (dot(sub(c, a), d) / length2).clamp(0.0, 1.0);
        let closest = [a[0] + d[0] * t, a[1] + d[1] * t, a[2] + d[2] * t];
        let e = sub(c, closest);
        dot(e, e).sqrt() < r + margin
    })
}

/// No shadow acne: every pixel that sees the floor directly, away from its edges, with nothing
/// between the floor point and either light (judged analytically, with a margin), has exactly the
/// ambient + Lambert colour: a lit floor is smooth, with no self-shadowed speckles, at every scale.
fn floor_without_acne_at(scale: f64) {
    let (loaded, pixels, _) = render_at(scale);
    // The unit-scale camera gives the ray directions; they are the same at every scale.
    let unit = common::parse_nff(&scene_text(1.0), "unit.nff").scene;
    let ambient = unit.ambient.as_dvec3();
    assert_eq!(loaded.scene.lights.len(), 2);
    let (mut checked, mut wrong) = (0usize, Vec::new());
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let ray = unit
                .camera
                .ray(x as f32 + 0.5, y as f32 + 0.5, WIDTH, HEIGHT);
            let d = ray.direction.as_dvec3();
            if d.z >= 0.0 {
                continue;
            }
            let t = -EYE[2] / d.z;
            let p = [EYE[0] + d.x * t, EYE[1] + d.y * t, 0.0];
            if p[0].abs() > FLOOR_HALF_SIZE - 0.3
                || p[1].abs() > FLOOR_HALF_SIZE - 0.3
                || blocked(EYE, p, 0.05)
            {
                continue;
            }
            if LIGHTS
                .iter()
                .any(|&(position, _)| blocked(p, position, 0.05))
            {
                continue;
            }
            let mut light = [ambient.x, ambient.y, ambient.z];
            for (position, color) in LIGHTS {
                let to = sub(position, p);
                let cosine = to[2] / dot(to, to).sqrt();
                for c in 0..3 {
                    light[c] += color[c] * cosine;
                }
            }
            let expected: Vec<u8> = (0..3)
                .map(|c| lucent::image::to_byte((FLOOR_COLOR[c] * FLOOR_KD * light[c]) as f32))
                .collect();
            let got = pixels[(y * WIDTH + x) as usize];
            checked += 1;
            if (0..3).any(|c| got[c].abs_diff(expected[c]) > 2) {
                wrong.push((x, y, got, expected));
            }
        }
    }
    eprintln!(
        "scale {scale}: {checked} clear floor pixels checked, {} wrong",
        wrong.len()
    );
    assert!(
        checked as u32 > WIDTH * HEIGHT / 6,
        "scale {scale}: only {checked} clear floor pixels to check"
    );
    assert!(
        wrong.len() <= checked / 1000,
        "scale {scale}: {} of {checked} lit floor pixels are not the ambient + Lambert colour (shadow acne?); first (x, y, got, expected): {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(8)]
    );
}

#[test]
fn no_shadow_acne_at_scale_1() {
    floor_without_acne_at(1.0);
}

#[test]
fn no_shadow_acne_at_scale_1e_minus_3() {
    floor_without_acne_at(1e-3);
}

#[test]
fn no_shadow_acne_at_scale_1e4() {
    floor_without_acne_at(1e4);
}

#[test]
fn no_shadow_acne_at_scale_1e_minus_6() {
    floor_without_acne_at(1e-6);
}

#[test]
fn no_shadow_acne_at_scale_1e6() {
    floor_without_acne_at(1e6);
}

/// The other side of the acne check's model: floor points deep in the first light's shadow (its
/// segment passes through the inner half of a blocker) and clear of the second light have exactly
/// ambient + the second light's Lambert term. So the lit/shadowed model above is the renderer's,
/// and a self-shadowed (acne) pixel in the lit region would be off by the whole first light.
#[test]
fn shadowed_floor_is_ambient_plus_the_other_light() {
    let (_, pixels, _) = render_at(1.0);
    let unit = common::parse_nff(&scene_text(1.0), "unit.nff").scene;
    let mut shadowed = 0;
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let d = unit
                .camera
                .ray(x as f32 + 0.5, y as f32 + 0.5, WIDTH, HEIGHT)
                .direction
                .as_dvec3();
            if d.z >= 0.0 {
                continue;
            }
            let t = -EYE[2] / d.z;
            let p = [EYE[0] + d.x * t, EYE[1] + d.y * t, 0.0];
            if p[0].abs() > FLOOR_HALF_SIZE - 0.3
                || p[1].abs() > FLOOR_HALF_SIZE - 0.3
                || blocked(EYE, p, 0.05)
            {
                continue;
            }
            // Floor points whose segment to the first light passes through the middle of a
            // blocker: in shadow, so only ambient + the other light.
            let (position, _) = LIGHTS[0];
            let deep = BLOCKERS.iter().any(|&(c, r)| {
                let dd = sub(position, p);
                let s = (dot(sub(c, p), dd) / dot(dd, dd)).clamp(0.0, 1.0);
                let e = sub(c, [p[0] + dd[0] * s, p[1] + dd[1] * s, p[2] + dd[2] * s]);
                dot(e, e).sqrt() < r * 0.5
            });
            if deep && !blocked(p, LIGHTS[1].0, 0.05) {
                let lit = Vec3::from(pixels[(y * WIDTH + x) as usize].map(f32::from));
                let to = sub(position, p);
                let first_light =
                    FLOOR_COLOR[0] * FLOOR_KD * LIGHTS[0].1[0] * to[2] / dot(to, to).sqrt() * 255.0;
                let ambient_and_second = {
                    let to2 = sub(LIGHTS[1].0, p);
                    FLOOR_COLOR[0]
                        * FLOOR_KD
                        * (unit.ambient.x as f64 + LIGHTS[1].1[0] * to2[2] / dot(to2, to2).sqrt())
                        * 255.0
                };
                assert!(first_light > 20.0);
                assert!(
                    (lit.x as f64 - ambient_and_second).abs() <= 3.0,
                    "pixel {x},{y}: red {} expected {ambient_and_second} in shadow",
                    lit.x
                );
                shadowed += 1;
            }
        }
    }
    eprintln!("{shadowed} shadowed floor pixels checked");
    assert!(shadowed > 50, "only {shadowed} shadowed floor pixels");
}
