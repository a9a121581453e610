//! The numerical stress suite: scenes and rays that break naive ray tracers. Every render asserts
//! that no pixel came out NaN or infinite (`nonfinite_pixels == 0`); the cases also check what the
//! picture must be by an independent argument (a light sealed in a solid lights nothing outside,
//! a lit sphere has exactly the Lambert shading, a ray aimed at a mesh vertex hits the mesh).
//!
//! The scenes under `scenes/stress/` are rendered here at their own settings; the scale cases
//! (1e-6 to 1e6) are in `scale_invariance.rs`.

use crate::common::build_and_render;
use glam::{Affine3A, Vec3};
use lucent::accel::Accel;
use lucent::film::Film;
use lucent::format;
use lucent::geometry::Ray;
use lucent::render::Settings;
use lucent::rng::Rng;
use lucent::scene::Scene;
use lucent::shape::{Cone, Cuboid, Disc, Plane, Shape, Sphere, Torus, TriangleMesh};
use lucent::stats::RenderReport;
use std::path::{Path, PathBuf};

fn stress_scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes/stress")
        .join(name)
}

fn render_scene(scene: &Scene, width: u32, height: u32) -> (Film, RenderReport) {
    let settings = Settings {
        width,
        height,
        ..Settings::for_scene(scene)
    };
    let (film, report) = build_and_render(scene, &settings, None).unwrap();
    assert_eq!(
        report.rays.nonfinite_pixels, 0,
        "{} non-finite pixels",
        report.rays.nonfinite_pixels
    );
    assert!(film.pixels.iter().all(|p| p.is_finite()));
    (film, report)
}

fn render_file(name: &str) -> (Scene, Film, RenderReport) {
    let loaded = format::load(&stress_scene(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let scene = loaded.scene;
    let (film, report) = render_scene(&scene, scene.width, scene.height);
    (scene, film, report)
}

#[test]
fn lights_sealed_inside_closed_solids_light_nothing_outside() {
    let (scene, film, report) = render_file("lights_inside_solids.yaml");
    assert_eq!(scene.lights.len(), 5);
    // The solids are in view (the camera sees them), and every shadow ray is blocked: with no
    // ambient light and a black background, each pixel is exactly black.
    assert!(report.rays.eye_hits == report.rays.eye_rays);
    let lit: Vec<(usize, Vec3)> = film
        .pixels
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, p)| *p != Vec3::ZERO)
        .collect();
    assert!(
        lit.is_empty(),
        "{} pixels lit by light leaking out of a closed solid, first {:?}",
        lit.len(),
        &lit[..lit.len().min(5)]
    );
    // The same solids with their lights moved outside light the floor: the test can fail.
    let mut open = scene.clone();
    for light in &mut open.lights {
        if let lucent::light::LightKind::Point { position, .. } = &mut light.kind {
            position.z += 4.0;
        }
    }
    let (film, _) = render_scene(&open, 80, 60);
    assert!(
        film.pixels
            .iter()
            .filter(|p| p.max_element() > 0.05)
            .count()
            > 1000
    );
}

#[test]
fn deep_reflection_between_parallel_mirrors_stays_finite() {
    let (scene, film, report) = render_file("parallel_mirrors.yaml");
    assert_eq!(scene.max_depth, 1000);
    // Rays bounce between the mirrors far more than the usual depth of 5.
    assert!(
        report.rays.reflection_rays > 20 * report.rays.eye_rays,
        "{:?}",
        report.rays
    );
    // The red ball is seen many times over: reddish pixels in both halves of the picture.
    let reddish = |p: &Vec3| p.x > 0.2 && p.x > 2.0 * p.y;
    let width = film.width as usize;
    let (left, right): (Vec<_>, Vec<_>) = film
        .pixels
        .iter()
        .enumerate()
        .filter(|(_, p)| reddish(p))
        .partition(|(i, _)| i % width < width / 2);
    assert!(
        left.len() > 20 && right.len() > 20,
        "{} {}",
        left.len(),
        right.len()
    );
}

#[test]
fn glass_with_total_internal_reflection_at_grazing_angles_stays_finite() {
    let (_, film, report) = render_file("grazing_glass.yaml");
    assert!(report.rays.refraction_rays > report.rays.eye_rays / 4);
    // Light is only ever attenuated: no pixel is brighter than the light, background and
    // highlights together could make it.
    let brightest = film
        .pixels
        .iter()
        .map(|p| p.max_element())
        .fold(0.0, f32::max);
    assert!(brightest < 4.0, "{brightest}");
}

#[test]
fn tiny_and_huge_spheres_render_together() {
    let (scene, film, _) = render_file("tiny_and_huge.yaml");
    // The ground sphere of radius 1e5 is flat here: under the camera it is lit like a plane,
    // Lambert from the light, smooth (no acne) wherever nothing shadows it.
    let light = Vec3::new(-4.0, -5.0, 8.0);
    let ground = Vec3::new(0.7, 0.7, 0.65) * 0.9;
    let (width, height) = (film.width, film.height);
    let (mut checked, mut wrong) = (0, Vec::new());
    for y in 0..height {
        for x in 0..width {
            let ray = scene
                .camera
                .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
            let d = ray.direction.as_dvec3();
            let o = ray.origin.as_dvec3();
            if d.z > -0.05 {
                continue;
            }
            let p = o + d * (-o.z / d.z);
            // Away from the ball (and its shadow, toward -light) and the specks.
            if (p.truncate() - glam::DVec2::new(0.3, 0.5)).length() < 1.6
                || (p.truncate() - glam::DVec2::new(-0.2, -2.9)).length() < 0.05
                || (p.truncate() - glam::DVec2::new(-0.5, 0.0)).length() < 0.05
            {
                continue;
            }
            let ball = glam::DVec3::new(0.3, 0.5, 0.5);
            let near_ball = |a: glam::DVec3, b: glam::DVec3| {
                let d = b - a;
                let s = ((ball - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
                (a + d * s - ball).length() < 0.6
            };
            if near_ball(o, p) || near_ball(p, light.as_dvec3()) {
                continue;
            }
            let to = light.as_dvec3() - p;
            let cosine = (to.z / to.length()) as f32;
            let expected = ground * (0.1 + 0.9 * cosine);
            let got = film.pixels[(y * width + x) as usize];
            checked += 1;
            if (got - expected).abs().max_element() > 2e-3 {
                wrong.push((x, y, got, expected));
            }
        }
    }
    assert!(checked > 3000, "{checked}");
    assert!(
        wrong.is_empty(),
        "{} of {checked} ground pixels off the Lambert shading (acne?): {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(5)]
    );
}

#[test]
fn coincident_surfaces_render_finite_and_the_upper_floor_wins() {
    let (_, film, _) = render_file("coincident.yaml");
    // Bottom rows see the floor only: the green floor 1e-4 above the red one covers it.
    let width = film.width as usize;
    let bottom = &film.pixels[film.pixels.len() - 10 * width..];
    for p in bottom {
        assert!(p.y > p.x, "the lower floor shows through: {p}");
    }
}

#[test]
fn degenerate_triangles_in_a_mesh_are_harmless() {
    let (scene, film, _) = render_file("degenerate_mesh.yaml");
    // Six real triangles (a pyramid on its base) plus the floor; the degenerate ones are dropped
    // or never hit, and the pyramid shows.
    assert!(scene.shapes.len() >= 7, "{}", scene.shapes.len());
    let blue = film.pixels.iter().filter(|p| p.z > p.x + 0.1).count();
    assert!(blue > 500, "{blue}");
}

/// A closed mesh: an icosahedron subdivided twice and pushed onto the unit sphere, 320 triangles
/// sharing their vertices.
fn icosphere() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|&p| Vec3::from(p).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..2 {
        let mut midpoints = std::collections::HashMap::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a as usize] + positions[b as usize]) * 0.5).normalize());
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::new();
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    (positions, faces)
}

fn closed_mesh_accel(world_from_object: Affine3A) -> (Accel, Vec<Vec3>, Vec<[u32; 3]>) {
    let (positions, faces) = icosphere();
    let mesh = TriangleMesh::new(positions, Vec::new(), Vec::new(), faces.clone()).unwrap();
    let (triangles, dropped) = mesh.triangles(&world_from_object, false);
    assert_eq!(dropped, 0);
    let world: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|&p| world_from_object.transform_point3(p))
        .collect();
    let shapes = triangles.into_iter().map(Shape::Triangle).collect();
    (Accel::from_shapes(shapes), world, faces)
}

/// Rays from random points outside, aimed exactly at each vertex, at each edge's midpoint and at
/// points along the edges: a watertight closed mesh is hit by every one of them (none slips
/// through a crack between triangles), at every scale.
#[test]
fn rays_through_mesh_vertices_and_edges_never_miss() {
    for (scale, offset) in [
        (1.0, Vec3::ZERO),
        (1e-4, Vec3::new(3e-4, -1e-4, 2e-4)),
        (1e4, Vec3::new(-2e4, 5e3, 1e4)),
        (1.0, Vec3::new(1000.0, 1000.0, -1000.0)),
    ] {
        let world_from_object = Affine3A::from_scale_rotation_translation(
            Vec3::splat(scale),
            glam::Quat::from_rotation_y(0.3),
            offset,
        );
        let (accel, positions, faces) = closed_mesh_accel(world_from_object);
        let mut targets: Vec<Vec3> = positions.clone();
        for [a, b, c] in &faces {
            for (p, q) in [(a, b), (b, c), (c, a)] {
                let (p, q) = (positions[*p as usize], positions[*q as usize]);
                for k in 1..8 {
                    targets.push(p.lerp(q, k as f32 / 8.0));
                }
            }
        }
        let mut rng = Rng::new(7, scale.to_bits() as u64);
        let mut stats = Default::default();
        let (mut misses, mut shadow_misses, mut rays) = (0, 0, 0);
        for &target in &targets {
            // From the outside of the surface at the target, within about 40 degrees of its
            // normal, so the ray crosses the surface there (a ray merely touching a convex
            // vertex or edge may rightly miss).
            let outward = (target - offset).normalize();
            for _ in 0..4 {
                let lateral = rng.unit_vector();
                let lateral = (lateral - outward * lateral.dot(outward)) * 0.8;
                let origin = target + (outward + lateral) * (3.0 * scale);
                let to = target - origin;
                let ray = Ray::new(origin, to.normalize());
                rays += 1;
                if accel.intersect(&ray, &mut stats).is_none() {
                    misses += 1;
                }
                // A shadow ray stopping just past the target must be blocked too.
                let shadow = Ray::with_range(origin, to.normalize(), 0.0, to.length() * 1.01);
                if !accel.occluded(&shadow, &mut stats) {
                    shadow_misses += 1;
                }
            }
        }
        assert!(rays > 10_000);
        assert_eq!(
            (misses, shadow_misses),
            (0, 0),
            "scale {scale}: rays at vertices and edges slipped through the closed mesh ({rays} rays)"
        );
    }
}

/// A shape, a point inside-test for it, and a box of points around it to aim at.
struct Case {
    name: &'static str,
    shape: Shape,
    inside: Box<dyn Fn(Vec3) -> bool>,
    size: f32,
}

fn closed_primitives() -> Vec<Case> {
    let sphere = Sphere::new(Vec3::new(0.2, -0.1, 0.3), 1.0);
    let cuboid = Cuboid::new(Vec3::new(-1.0, -0.7, -0.5), Vec3::new(0.8, 0.9, 1.1)).unwrap();
    let cone = Cone::capped(
        Vec3::new(0.0, 0.0, -1.0),
        1.0,
        Vec3::new(0.1, 0.0, 1.0),
        0.4,
    )
    .unwrap();
    let cylinder = Cone::capped(
        Vec3::new(0.0, 0.0, -1.0),
        0.8,
        Vec3::new(0.0, 0.3, 1.0),
        0.8,
    )
    .unwrap();
    let torus = Torus::new(Vec3::ZERO, Vec3::new(0.3, 0.2, 1.0).normalize(), 0.9, 0.3).unwrap();
    let plane = Plane::new(
        Vec3::new(0.0, 0.0, 0.1),
        Vec3::new(0.1, 0.2, 1.0).normalize(),
    )
    .unwrap();
    vec![
        Case {
            name: "sphere",
            inside: Box::new({
                let s = sphere.clone();
                move |p| s.contains(p)
            }),
            shape: Shape::Sphere(sphere),
            size: 1.0,
        },
        Case {
            name: "box",
            inside: Box::new({
                let s = cuboid.clone();
                move |p| s.contains(p)
            }),
            shape: Shape::Cuboid(cuboid),
            size: 1.0,
        },
        Case {
            name: "cone",
            inside: Box::new({
                let s = cone.clone();
                move |p| s.contains(p)
            }),
            shape: Shape::Cone(cone),
            size: 1.0,
        },
        Case {
            name: "cylinder",
            inside: Box::new({
                let s = cylinder.clone();
                move |p| s.contains(p)
            }),
            shape: Shape::Cone(cylinder),
            size: 1.0,
        },
        Case {
            name: "torus",
            inside: Box::new({
                let s = torus.clone();
                move |p| s.contains(p)
            }),
            shape: Shape::Torus(Box::new(torus)),
            size: 1.2,
        },
        Case {
            name: "plane",
            inside: Box::new({
                let s = plane.clone();
                move |p| s.contains(p)
            }),
            shape: Shape::Plane(plane),
            size: 1.0,
        },
    ]
}

/// Grazing rays: for points on each closed primitive's surface, rays along the tangent plane
/// (tilted by at most 1e-3 radians), passing at most 1e-4 below the surface. Every result must be
/// finite, and every hit must lie on the surface: within 2e-3 of it there are points inside and
/// outside the solid, and (but at rims and edges) the normal points from inside to outside.
#[test]
fn grazing_rays_on_every_primitive_hit_the_surface_or_miss() {
    for case in closed_primitives() {
        let mut rng = Rng::new(11, case.name.len() as u64);
        let (mut hits, mut off_surface, mut tested, mut wrong_normal) = (0, Vec::new(), 0, 0);
        while tested < 4000 {
            // A surface point: where a random ray from outside towards the middle first hits.
            let from = rng.unit_vector() * (4.0 * case.size);
            let aim = rng.in_box(Vec3::splat(-0.5), Vec3::splat(0.5));
            let Some(first) = case
                .shape
                .intersect(&Ray::new(from, (aim - from).normalize()))
            else {
                continue;
            };
            let probe = Ray::new(from, (aim - from).normalize());
            let surface = case.shape.surface(&probe, &first);
            let n = surface.geometric_normal;
            // A tangent direction, tilted into the surface by up to 1e-3 radians.
            let tangent = n.cross(rng.unit_vector()).normalize_or_zero();
            if tangent == Vec3::ZERO {
                continue;
            }
            let tilt = (rng.next_f32() - 0.5) * 2e-3;
            let direction = (tangent - n * tilt).normalize();
            // Through a point up to 1e-4 below the surface (or 1e-5 above): mostly hits.
            let depth = (rng.next_f32() * 1.1 - 0.1) * 1e-4 * case.size;
            let origin = surface.point - n * depth - direction * (3.0 * case.size);
            let ray = Ray::new(origin, direction);
            tested += 1;
            let Some(hit) = case.shape.intersect(&ray) else {
                continue;
            };
            assert!(
                hit.t.is_finite() && hit.u.is_finite() && hit.v.is_finite(),
                "{}: {hit:?}",
                case.name
            );
            let s = case.shape.surface(&ray, &hit);
            assert!(
                s.point.is_finite() && (s.geometric_normal.length() - 1.0).abs() < 1e-3,
                "{}: {s:?}",
                case.name
            );
            hits += 1;
            // On the surface: within `step` of it, some nearby points are inside and some
            // outside. (At a rim or an edge the normal alone is no guide, so probe all axes.)
            let step = 2e-3 * case.size;
            let probes = [s.geometric_normal, Vec3::X, Vec3::Y, Vec3::Z]
                .into_iter()
                .flat_map(|axis| [s.point + axis * step, s.point - axis * step]);
            let inside = probes.map(|q| (case.inside)(q) as u32).sum::<u32>();
            // Closer in for the normal, so that a hit beside a rim is not judged by the cap.
            let near = 1e-5 * case.size;
            let on_normal_sides = !(case.inside)(s.point + s.geometric_normal * near)
                && (case.inside)(s.point - s.geometric_normal * near);
            if inside == 0 || inside == 8 {
                off_surface.push((origin, direction, hit.t));
            } else if !on_normal_sides {
                wrong_normal += 1;
            }
        }
        eprintln!(
            "{}: {hits} grazing hits, {} off the surface, {wrong_normal} with the normal not across it",
            case.name,
            off_surface.len()
        );
        // Only hits at a rim or an edge may have the inside off the normal's back side.
        assert!(
            wrong_normal * 20 <= hits,
            "{}: {wrong_normal} of {hits}",
            case.name
        );
        assert!(hits > 500, "{}: only {hits} grazing hits", case.name);
        assert!(
            off_surface.len() * 1000 <= hits,
            "{}: {} of {hits} grazing hits are not on the surface, first {:?}",
            case.name,
            off_surface.len(),
            &off_surface[..off_surface.len().min(3)]
        );
    }
}

/// Rays starting on a surface: from hit points on each closed primitive, offset as the integrator
/// offsets secondary rays, a ray leaving on the outside of a convex solid (sphere, box, capped
/// cone, plane, disc) never hits it again.
#[test]
fn rays_leaving_a_convex_surface_never_hit_it_again() {
    let disc = Disc::new(
        Vec3::new(0.1, 0.2, 0.3),
        Vec3::new(0.2, -0.3, 1.0).normalize(),
        1.0,
        0.0,
    )
    .unwrap();
    let mut cases: Vec<(&str, Shape)> = closed_primitives()
        .into_iter()
        .filter(|c| c.name != "torus")
        .map(|c| (c.name, c.shape))
        .collect();
    cases.push(("disc", Shape::Disc(disc)));
    for (scale, (name, shape)) in [1.0f32, 1e-5, 1e5]
        .into_iter()
        .flat_map(|s| cases.iter().map(move |c| (s, c)))
    {
        let place = Affine3A::from_scale_rotation_translation(
            Vec3::splat(scale),
            glam::Quat::IDENTITY,
            Vec3::new(2.0, -1.0, 3.0) * scale,
        );
        let shape = Shape::Transformed(Box::new(
            lucent::shape::Transformed::new(shape.clone(), place).unwrap(),
        ));
        let mut rng = Rng::new(5, name.len() as u64);
        let mut again = 0;
        let mut tested = 0;
        while tested < 3000 {
            let centre = Vec3::new(2.0, -1.0, 3.0) * scale;
            let from = centre + rng.unit_vector() * (5.0 * scale);
            let aim = centre + rng.in_box(Vec3::splat(-0.5), Vec3::splat(0.5)) * scale;
            let ray = Ray::new(from, (aim - from).normalize());
            let Some(hit) = shape.intersect(&ray) else {
                continue;
            };
            let s = shape.surface(&ray, &hit);
            let n = s.geometric_normal;
            // Leave on the outside, at any angle (including nearly tangent).
            let mut direction = rng.unit_vector();
            if direction.dot(n) < 0.0 {
                direction -= 2.0 * direction.dot(n) * n;
            }
            let scale_of_error = lucent::geometry::offset_scale(s.point, &ray, hit.t);
            let origin = lucent::geometry::offset_origin(s.point, n, direction, scale_of_error);
            tested += 1;
            if let Some(h) = shape.intersect(&Ray::new(origin, direction)) {
                again += 1;
                assert!(h.t.is_finite());
            }
        }
        assert_eq!(again, 0, "{name} at scale {scale}: {again} of {tested} rays leaving the surface hit it again (acne)");
    }
}

/// No acne on a lit sphere: a diffuse sphere under one point light, no ambient, renders exactly
/// the Lambert term max(0, n . l) at every pixel that sees it away from the silhouette and the
/// terminator (where a pixel may straddle two answers).
#[test]
fn a_lit_sphere_has_exactly_the_lambert_shading() {
    for scale in [1.0f32, 1e-4, 1e4] {
        let text = format!(
            "camera: {{ position: [0, {}, 0], look_at: [0, 0, 0], up: [0, 0, 1], fov: 30 }}\n\
             image: {{ width: 96, height: 96, background: [0, 0, 0] }}\n\
             lights:\n  - point: {{ position: [{}, {}, {}] }}\n\
             objects:\n  - sphere: {{ center: [0, 0, 0], radius: {scale} }}\n",
            -5.0 * scale,
            3.0 * scale,
            -4.0 * scale,
            2.0 * scale
        );
        let scene = format::native::load_text(&text, Path::new("lit.yaml"))
            .unwrap()
            .scene;
        let (film, _) = render_scene(&scene, 96, 96);
        let light = Vec3::new(3.0, -4.0, 2.0).as_dvec3() * scale as f64;
        let (mut checked, mut wrong) = (0, Vec::new());
        for y in 0..96 {
            for x in 0..96 {
                let ray = scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, 96, 96);
                let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
                let r = scale as f64;
                let b = o.dot(d);
                let h2 = r * r - (o - d * b).length_squared();
                let got = film.pixels[y * 96 + x].x as f64;
                if h2 < 0.0 {
                    assert_eq!(
                        got, 0.0,
                        "scale {scale}: pixel {x},{y} off the sphere is lit"
                    );
                    continue;
                }
                if h2 < (0.05 * r) * (0.05 * r) {
                    continue; // silhouette
                }
                let p = o + d * (-b - h2.sqrt());
                let n = p / r;
                let cosine = n.dot((light - p).normalize());
                if cosine.abs() < 0.02 {
                    continue; // terminator
                }
                checked += 1;
                if (got - cosine.max(0.0)).abs() > 2e-3 {
                    wrong.push((x, y, got, cosine));
                }
            }
        }
        assert!(checked > 2000, "{checked}");
        assert!(
            wrong.is_empty(),
            "scale {scale}: {} of {checked} sphere pixels differ from Lambert (acne?): {:?}",
            wrong.len(),
            &wrong[..wrong.len().min(5)]
        );
    }
}
