//! The BVH must find exactly what testing every primitive finds.
//!
//! For each SPD scene, seeded random rays of several kinds (from around the scene's bounds in random
//! directions, from the camera through random image positions, aimed at random primitives, with
//! zero direction components, with random finite ranges, and shadow rays from visible hit points
//! toward each light) are traced with `Accel::intersect` and `Accel::occluded`, and compared with
//! `Accel::intersect_brute_force`:
//!
//! * both find a hit or neither does;
//! * the same primitive with a bit-identical hit record (t, u, v), or, when the primitives differ, a
//!   bit-identical t (a tie between coincident surfaces);
//! * `occluded` is true exactly when brute force finds a hit within the ray's range.
//!
//! A disagreement where the brute-force hit lies outside its own primitive's bounding box would be
//! a shape bug, not a BVH bug (no hierarchy can find such a hit); such cases are counted separately
//! and must not occur (the thin-cone precision bug once produced them; see the cone test below).
//!
//! Rays lying exactly in the plane of a bounding-box face (an axis-parallel ray whose origin
//! coordinate equals a face coordinate) are tested separately: see `rays_in_box_face_planes`.

use crate::common;

use crate::common::build_and_render;
use lucent::accel::{Accel, Hit};
use lucent::geometry::{offset_origin, offset_scale, Aabb, Ray};
use lucent::light::LightKind;
use lucent::render::Settings;
use lucent::rng::Rng;
use lucent::scene::Scene;
use lucent::shape::{Cone, Polygon, Shape};
use lucent::stats::RayStats;
use lucent::Vec3;

fn random_unit(rng: &mut Rng) -> Vec3 {
    rng.unit_vector()
}

fn random_in(rng: &mut Rng, b: Aabb) -> Vec3 {
    b.min + (b.max - b.min) * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32())
}

fn index(rng: &mut Rng, n: usize) -> usize {
    ((rng.next_f32() * n as f32) as usize).min(n - 1)
}

#[derive(Default)]
struct Tally {
    rays: usize,
    hits: usize,
    ties: usize,
    shadow_rays: usize,
    shadow_occluded: usize,
    bvh_tests: u64,
    /// Disagreements where the brute-force hit lies outside its own primitive's bounds: a shape
    /// bug (see `thin_cone_far_away_is_hit_on_its_surface`), not something a BVH can find.
    outside_own_bounds: usize,
    failures: Vec<String>,
}

struct Checker<'a> {
    name: &'a str,
    accel: &'a Accel,
    tally: Tally,
}

impl Checker<'_> {
    fn fail(&mut self, kind: &str, ray: &Ray, message: String) {
        if self.tally.failures.len() < 10 {
            self.tally.failures.push(format!(
                "{} [{kind}] origin {:?} direction {:?} range ({:e}, {:e}): {message}",
                self.name, ray.origin, ray.direction, ray.t_min, ray.t_max
            ));
        } else if self.tally.failures.len() == 10 {
            self.tally
                .failures
                .push("... (further failures not listed)".into());
        }
    }

    fn describe(&self, hit: &Option<Hit>) -> String {
        match hit {
            None => "no hit".into(),
            Some(h) => format!(
                "{} slot {} (scene index {}) t {:e} u {:e} v {:e}",
                self.accel.shapes()[h.primitive as usize].kind(),
                h.primitive,
                self.accel.scene_indices()[h.primitive as usize],
                h.t,
                h.u,
                h.v
            ),
        }
    }

    /// Is the brute-force hit point outside its primitive's bounds (beyond rounding)?
    fn outside_own_bounds(&self, ray: &Ray, hit: &Option<Hit>) -> bool {
        let Some(h) = hit else { return false };
        let b = self.accel.shapes()[h.primitive as usize].bounds();
        let p = ray.at(h.t);
        let slack = Vec3::splat(1e-5 * (b.extent().max_element() + p.abs().max_element()));
        !Aabb::new(b.min - slack, b.max + slack).contains(p)
    }

    /// Compares BVH and brute force on one ray; returns the brute-force hit.
    fn check(&mut self, kind: &str, ray: &Ray) -> Option<Hit> {
        let mut stats = RayStats::default();
        let fast = self.accel.intersect(ray, &mut stats);
        let brute = self.accel.intersect_brute_force(ray);
        self.tally.rays += 1;
        self.tally.bvh_tests += stats.intersection_tests;
        let agree = match (fast, brute) {
            (None, None) => true,
            (Some(f), Some(b)) => f.primitive == b.primitive || f.t.to_bits() == b.t.to_bits(),
            _ => false,
        };
        if !agree && self.outside_own_bounds(ray, &brute) {
            self.tally.outside_own_bounds += 1;
            return brute;
        }
        match (fast, brute) {
            (None, None) => {}
            (Some(f), Some(b)) => {
                self.tally.hits += 1;
                if f.primitive == b.primitive {
                    if (f.t.to_bits(), f.u.to_bits(), f.v.to_bits())
                        != (b.t.to_bits(), b.u.to_bits(), b.v.to_bits())
                    {
                        let message = format!(
                            "same primitive, different hit: bvh {} vs brute {}",
                            self.describe(&fast),
                            self.describe(&brute)
                        );
                        self.fail(kind, ray, message);
                    }
                } else if f.t.to_bits() == b.t.to_bits() {
                    self.tally.ties += 1;
                } else {
                    let message = format!(
                        "different closest hit: bvh {} vs brute {}",
                        self.describe(&fast),
                        self.describe(&brute)
                    );
                    self.fail(kind, ray, message);
                }
            }
            _ => {
                let message = format!(
                    "bvh {} vs brute {}",
                    self.describe(&fast),
                    self.describe(&brute)
                );
                self.fail(kind, ray, message);
            }
        }
        let occluded = self.accel.occluded(ray, &mut stats);
        if occluded != brute.is_some() && !self.outside_own_bounds(ray, &brute) {
            let message = format!(
                "occluded() = {occluded} but brute force finds {}",
                self.describe(&brute)
            );
            self.fail(kind, ray, message);
        }
        brute
    }

    /// Shadow rays from the hit of `ray` toward every light, offset like the integrator's.
    fn shadow_rays(&mut self, scene: &Scene, ray: &Ray, hit: &Hit) {
        let surface = self.accel.shapes()[hit.primitive as usize].surface(ray, &hit.local());
        let scale = offset_scale(surface.point, ray, hit.t);
        for light in &scene.lights {
            let LightKind::Point { position, .. } = light.kind else {
                continue;
            };
            let to = position - surface.point;
            let distance = to.length();
            if distance <= 0.0 || distance.is_nan() {
                continue;
            }
            let direction = to / distance;
            let origin = offset_origin(surface.point, surface.geometric_normal, direction, scale);
            let shadow = Ray::with_range(origin, direction, 0.0, distance * (1.0 - 1e-5));
            self.tally.shadow_rays += 1;
            let brute = self.check("shadow", &shadow);
            if brute.is_some() {
                self.tally.shadow_occluded += 1;
            }
            // The renderer's any-hit query (the eight-wide tree where there is one) too.
            let occluded = self.accel.occluded(&shadow, &mut RayStats::default());
            if occluded != brute.is_some() && !self.outside_own_bounds(&shadow, &brute) {
                let message = format!("any hit {occluded}, brute force {}", self.describe(&brute));
                self.fail("shadow any-hit", &shadow, message);
            }
        }
    }
}

struct Setup {
    scene: Scene,
    accel: Accel,
    /// Bounds of the bounded primitives.
    bounded: Vec<Aabb>,
    /// The scene bounds, padded by a quarter of their size on each side.
    around: Aabb,
}

fn setup(name: &str) -> Option<Setup> {
    let dir = common::spd_dir()?;
    let scene = common::load_spd(&dir, name).scene;
    let accel = Accel::build(&scene.shapes);
    assert_eq!(accel.len(), scene.shapes.len());
    let bounded: Vec<Aabb> = scene
        .shapes
        .iter()
        .filter(|s| s.is_bounded())
        .map(|s| s.bounds())
        .filter(|b| b.is_finite())
        .collect();
    assert!(!bounded.is_empty(), "{name}: no bounded primitives");
    let bounds = bounded.iter().fold(Aabb::EMPTY, |a, b| a.union(*b));
    let pad = bounds.extent() * 0.25 + Vec3::splat(bounds.extent().max_element() * 0.01);
    let around = Aabb::new(bounds.min - pad, bounds.max + pad);
    Some(Setup {
        scene,
        accel,
        bounded,
        around,
    })
}

fn rng_for(name: &str, salt: u64) -> Rng {
    Rng::new(0x5eed_0000 + salt, name.bytes().map(u64::from).sum())
}

/// A direction toward a random point of `b` with the `axis` component zeroed; 30% of the time
/// parallel to a single other axis.
fn axis_direction(rng: &mut Rng, origin: Vec3, b: Aabb, axis: usize) -> Option<Vec3> {
    let mut direction = (random_in(rng, b) - origin)
        .try_normalize()
        .unwrap_or(Vec3::X);
    direction[axis] = 0.0;
    if rng.next_f32() < 0.3 {
        let keep = (axis + 1 + index(rng, 2)) % 3;
        let sign = if direction[keep] < 0.0 { -1.0 } else { 1.0 };
        direction = Vec3::ZERO;
        direction[keep] = sign;
    }
    direction.try_normalize()
}

/// Rays in general position (and axis-parallel ones from random origins) on one SPD scene; `n`
/// rays of each kind.
fn compare(name: &str, n: usize) {
    let Some(Setup {
        scene,
        accel,
        bounded,
        around,
    }) = setup(name)
    else {
        return;
    };
    let mut rng = rng_for(name, 1);
    let mut checker = Checker {
        name,
        accel: &accel,
        tally: Tally::default(),
    };

    // 1. From around the bounds, in random directions.
    for _ in 0..n {
        let ray = Ray::new(random_in(&mut rng, around), random_unit(&mut rng));
        checker.check("random", &ray);
    }
    // 2. Camera rays through random image positions, with shadow rays from what they hit.
    for i in 0..n {
        let x = rng.next_f32() * scene.width as f32;
        let y = rng.next_f32() * scene.height as f32;
        let ray = scene.camera.ray(x, y, scene.width, scene.height);
        if let Some(hit) = checker.check("camera", &ray) {
            if i % 2 == 0 {
                checker.shadow_rays(&scene, &ray, &hit);
            }
        }
    }
    // 3. Aimed at a random point in a random primitive's bounds, with shadow rays.
    for i in 0..n {
        let b = bounded[index(&mut rng, bounded.len())];
        let target = random_in(&mut rng, b);
        let origin = random_in(&mut rng, around);
        let Some(direction) = (target - origin).try_normalize() else {
            continue;
        };
        let ray = Ray::new(origin, direction);
        if let Some(hit) = checker.check("aimed", &ray) {
            if i % 2 == 0 {
                checker.shadow_rays(&scene, &ray, &hit);
            }
        }
    }
    // 4. Zero direction components (infinite inverse directions in the slab test), from random
    //    origins.
    for _ in 0..n / 2 {
        let b = bounded[index(&mut rng, bounded.len())];
        let origin = random_in(&mut rng, around);
        let axis = index(&mut rng, 3);
        let Some(direction) = axis_direction(&mut rng, origin, b, axis) else {
            continue;
        };
        checker.check("axis-parallel", &Ray::new(origin, direction));
    }
    // 5. Random finite ranges.
    for _ in 0..n {
        let b = bounded[index(&mut rng, bounded.len())];
        let target = random_in(&mut rng, b);
        let origin = random_in(&mut rng, around);
        let Some(direction) = (target - origin).try_normalize() else {
            continue;
        };
        let distance = (target - origin).length();
        let t_min = rng.next_f32() * distance;
        let t_max = t_min + rng.next_f32() * distance * 1.5;
        checker.check("range", &Ray::with_range(origin, direction, t_min, t_max));
    }

    let t = &checker.tally;
    eprintln!(
        "{name}: {} primitives, {} rays, {} hits, {} ties, {} shadow rays ({} occluded), {:.1} tests per ray, {} brute-force hits outside their primitive's bounds",
        accel.len(),
        t.rays,
        t.hits,
        t.ties,
        t.shadow_rays,
        t.shadow_occluded,
        t.bvh_tests as f64 / t.rays as f64,
        t.outside_own_bounds
    );
    assert!(
        t.failures.is_empty(),
        "{} BVH/brute-force disagreements:\n{}",
        t.failures.len(),
        t.failures.join("\n")
    );
    // The rays must exercise the structure: many hit, and shadow rays were cast.
    assert!(
        t.hits * 4 >= t.rays,
        "{name}: only {} of {} rays hit anything",
        t.hits,
        t.rays
    );
    assert!(
        t.shadow_rays >= n / 4,
        "{name}: only {} shadow rays",
        t.shadow_rays
    );
    // No shape may report a hit outside its own bounds.
    assert_eq!(
        t.outside_own_bounds, 0,
        "{name}: {} of {} rays hit outside their primitive's bounds",
        t.outside_own_bounds, t.rays
    );
    if accel.len() >= 1000 {
        // And the hierarchy actually culls.
        let per_ray = t.bvh_tests as f64 / t.rays as f64;
        assert!(
            per_ray < accel.len() as f64 / 10.0,
            "{name}: {per_ray} intersection tests per ray for {} primitives",
            accel.len()
        );
    }
}

const RAYS: usize = 1000;

#[test]
fn balls() {
    compare("balls", RAYS);
}

#[test]
fn gears() {
    compare("gears", RAYS);
}

#[test]
fn jacks() {
    compare("jacks", RAYS);
}

#[test]
fn lattice() {
    compare("lattice", RAYS);
}

#[test]
fn mount() {
    compare("mount", RAYS);
}

#[test]
fn rings() {
    compare("rings", RAYS);
}

#[test]
fn shells() {
    compare("shells", RAYS);
}

#[test]
fn sombrero() {
    compare("sombrero", RAYS);
}

#[test]
fn teapot() {
    compare("teapot", RAYS);
}

#[test]
fn tetra() {
    compare("tetra", RAYS);
}

#[test]
fn tree() {
    compare("tree", RAYS);
}

const FACE_PLANE_BUG: &str = "bug: geometry::Aabb::hit misses a box when the ray lies in the plane of one of its faces (direction component 0, origin coordinate equal to the face: (face - origin) * inf = NaN, and f32::min/max then make the slab empty), so the BVH loses hits on primitive edges that lie in that plane";

/// Axis-parallel rays whose origin lies exactly in the plane of a face of some primitive's bounding
/// box (so of some BVH node's box): the ray is in the closed slab, and the box must count as hit.
#[test]
fn rays_in_box_face_planes() {
    let mut failures = Vec::new();
    let mut hits = 0;
    for name in [
        "balls", "gears", "jacks", "lattice", "mount", "rings", "shells", "sombrero", "teapot",
        "tetra", "tree",
    ] {
        let Some(Setup {
            accel,
            bounded,
            around,
            ..
        }) = setup(name)
        else {
            return;
        };
        let mut rng = rng_for(name, 2);
        let mut checker = Checker {
            name,
            accel: &accel,
            tally: Tally::default(),
        };
        for _ in 0..RAYS / 2 {
            let b = bounded[index(&mut rng, bounded.len())];
            let mut origin = random_in(&mut rng, around);
            let axis = index(&mut rng, 3);
            origin[axis] = if rng.next_f32() < 0.5 {
                b.min[axis]
            } else {
                b.max[axis]
            };
            let Some(direction) = axis_direction(&mut rng, origin, b, axis) else {
                continue;
            };
            checker.check("face-plane", &Ray::new(origin, direction));
        }
        eprintln!(
            "{name}: {} face-plane rays, {} hits, {} disagreements",
            checker.tally.rays,
            checker.tally.hits,
            checker.tally.failures.len()
        );
        hits += checker.tally.hits;
        failures.extend(checker.tally.failures.into_iter().take(2));
    }
    assert!(hits > 1000, "too few hits ({hits}) to mean anything");
    assert!(
        failures.is_empty(),
        "{FACE_PLANE_BUG}\n{}",
        failures.join("\n")
    );
}

fn square(x0: f32, y0: f32) -> Shape {
    let v = vec![
        Vec3::new(x0, y0, 0.0),
        Vec3::new(x0 + 1.0, y0, 0.0),
        Vec3::new(x0 + 1.0, y0 + 1.0, 0.0),
        Vec3::new(x0, y0 + 1.0, 0.0),
    ];
    Shape::Polygon(Box::new(Polygon::new(v).unwrap()))
}

/// The smallest case: a row of sixteen unit squares on the floor, x from -8 to 8 (enough for the
/// BVH to split them, so node boxes have faces at whole x); a ray in the plane x = 0 hits the edge
/// shared by the squares [-1, 0] and [0, 1] at (0, 0.5, 0). Brute force finds it (one of the two
/// squares owns the edge); the BVH, whose boxes on both sides have a face at x = 0, finds nothing.
#[test]
fn ray_in_the_plane_of_a_shared_box_face() {
    let shapes: Vec<Shape> = (-8..8).map(|x| square(x as f32, 0.0)).collect();
    let accel = Accel::build(&shapes);
    let ray = Ray::new(
        Vec3::new(0.0, -0.5, 1.0),
        Vec3::new(0.0, 1.0, -1.0).normalize(),
    );
    assert_eq!(ray.direction.x, 0.0);
    let brute = accel
        .intersect_brute_force(&ray)
        .expect("brute force hits the shared edge");
    assert!((brute.t - 2f32.sqrt()).abs() < 1e-5);
    let mut stats = RayStats::default();
    let fast = accel.intersect(&ray, &mut stats);
    assert_eq!(fast.map(|h| h.t), Some(brute.t), "{FACE_PLANE_BUG}");
    assert!(accel.occluded(&ray, &mut stats), "{FACE_PLANE_BUG}");
    // The same ray a hair off the plane is found.
    let nudged = Ray::new(Vec3::new(1e-6, -0.5, 1.0), ray.direction);
    assert!(accel.intersect(&nudged, &mut stats).is_some());
}

/// The same bug seen in a picture: the demo scene's camera sits in the plane x = 0, which holds the
/// edges of floor squares. At an odd image width the centre column's rays have direction x = 0
/// exactly, and they see the background through the floor.
#[test]
fn demo_at_an_odd_width_has_no_hole_in_the_floor() {
    let scene = lucent::format::demo().unwrap().scene;
    let accel = Accel::build(&scene.shapes);
    let (width, height) = (101, 75);
    let mut missed = Vec::new();
    for y in 0..height {
        let ray = scene.camera.ray(50.5, y as f32 + 0.5, width, height);
        let brute = accel.intersect_brute_force(&ray);
        let fast = accel.intersect(&ray, &mut RayStats::default());
        if brute.is_some() != fast.is_some() {
            missed.push(y);
        }
    }
    let settings = Settings {
        width,
        height,
        spp: 1,
        max_depth: 5,
        threads: 1,
        seed: 0,
        aovs: Default::default(),
        integrator: Default::default(),
        path: Default::default(),
    };
    let (film, _) = build_and_render(&scene, &settings, None).unwrap();
    let background = common::to_bytes(&[scene.background])[0];
    let pixels = common::to_bytes(&film.pixels);
    let at = |x: u32, y: u32| pixels[(y * width + x) as usize];
    // Centre-column pixels showing the background while both neighbours show the floor.
    let holes: Vec<u32> = (0..height)
        .filter(|&y| at(50, y) == background && at(49, y) != background && at(51, y) != background)
        .collect();
    assert!(missed.is_empty() && holes.is_empty(), "{FACE_PLANE_BUG}\neye rays of column 50 the BVH misses (rows): {missed:?}\nbackground pixels in column 50 between floor pixels (rows): {holes:?}");
}

/// The control for the cone test below: a sphere of the twig's radius at the twig's place, hit by
/// the same kind of rays, is hit on its surface to 2% of its radius (f32 is precise enough).
#[test]
fn thin_sphere_far_away_is_hit_on_its_surface() {
    let center = Vec3::new(0.870643, 0.331082, 2.33355);
    let radius = 0.00183195f32;
    let shape = Shape::Sphere(lucent::shape::Sphere::new(center, radius));
    let eye = Vec3::new(4.5, 0.4, 2.0);
    let mut rng = Rng::new(78, 1);
    let (mut hits, mut off_surface, mut missed_centre) = (0, 0, 0);
    for i in 0..4000 {
        let through_centre = i % 2 == 0;
        let target = if through_centre {
            center
        } else {
            random_in(&mut rng, shape.bounds())
        };
        let origin = eye + random_unit(&mut rng) * 0.5;
        let ray = Ray::new(origin, (target - origin).normalize());
        let Some(hit) = shape.intersect(&ray) else {
            missed_centre += through_centre as usize;
            continue;
        };
        hits += 1;
        let error = ((ray.at(hit.t).as_dvec3() - center.as_dvec3()).length() - radius as f64).abs()
            / radius as f64;
        if error > 0.02 {
            off_surface += 1;
        }
    }
    assert!(hits > 2000, "{hits}");
    assert_eq!((off_surface, missed_centre), (0, 0), "of {hits} hits, {off_surface} off the surface; {missed_centre} rays through the centre missed");
}

/// A thin cone seen from afar, like the SPD tree's twigs (radius 0.0018 at distance 4.5 from the
/// camera): every hit `Cone::intersect` reports must lie on the cone (radial distance equal to the
/// radius at that height, within 2%) and inside its bounds, and every ray through the axis must hit.
#[test]
fn thin_cone_far_away_is_hit_on_its_surface() {
    // One of the SPD tree's twigs (tree.nff, the cone at scene index 4723).
    let base = Vec3::new(0.870643, 0.331082, 2.33355);
    let axis = Vec3::new(0.6752905, -0.5285401, 0.51442015).normalize();
    let height = 0.012674528f32;
    let (base_radius, apex_radius) = (0.00183195f32, 0.00122741f32);
    let cone = Cone::new(base, base_radius, base + axis * height, apex_radius).unwrap();
    let shape = Shape::Cone(cone.clone());
    let bounds = shape.bounds();
    let eye = Vec3::new(4.5, 0.4, 2.0);
    let mut rng = Rng::new(77, 1);
    let (mut hits, mut off_surface, mut outside, mut missed_axis) = (0, 0, 0, 0);
    let mut worst = 0.0f64;
    for i in 0..4000 {
        let through_axis = i % 2 == 0;
        let target = if through_axis {
            // A point on the axis strictly inside the height: the ray enters the solid, so it must
            // cross the lateral surface.
            base + axis * (height * (0.1 + 0.8 * rng.next_f32()))
        } else {
            random_in(&mut rng, bounds)
        };
        let origin = eye + random_unit(&mut rng) * 0.5;
        let ray = Ray::new(origin, (target - origin).normalize());
        let Some(hit) = shape.intersect(&ray) else {
            if through_axis {
                missed_axis += 1;
            }
            continue;
        };
        hits += 1;
        let p = ray.at(hit.t).as_dvec3();
        let local = p - base.as_dvec3();
        let z = local.dot(axis.as_dvec3());
        let radial = (local - axis.as_dvec3() * z).length();
        let radius =
            base_radius as f64 + (apex_radius as f64 - base_radius as f64) * z / height as f64;
        let error = (radial - radius).abs() / base_radius as f64;
        worst = worst.max(error);
        if error > 0.02 || z < -1e-4 || z > height as f64 + 1e-4 {
            off_surface += 1;
        }
        let slack = Vec3::splat(1e-5);
        if !Aabb::new(bounds.min - slack, bounds.max + slack).contains(ray.at(hit.t)) {
            outside += 1;
        }
    }
    assert!(hits > 1000, "{hits}");
    assert!(
        off_surface == 0 && outside == 0 && missed_axis == 0,
        "of {hits} hits, {off_surface} are off the cone's surface (worst {worst:.2} base radii), {outside} outside its bounds; {missed_axis} of 2000 rays through the axis missed"
    );
}

/// Packets of eight rays from one point inside a scene of instanced glTF meshes on a flat floor
/// at y = 0 find what brute force finds, lane by lane. A flat box once had no padding across
/// its plane at coordinate 0, so a floor triangle's hit, a few ulps nearer than its box's slab
/// entry, was culled once another hit had shortened the range (about 1 lane in 2,000 here).
#[test]
fn packets_over_instances_and_a_flat_floor() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/gltf-instancing.gltf");
    let scene = lucent::format::load(&path)
        .expect("the example scene loads")
        .scene;
    let accel = Accel::from_shapes(scene.shapes.clone());
    let mut bounds = Aabb::EMPTY;
    for shape in scene.shapes.iter().filter(|s| s.is_bounded()) {
        bounds = bounds.union(shape.bounds());
    }
    let mut rng = Rng::new(5, 1);
    let (mut lanes, mut hits) = (0, 0);
    for k in 0..6000 {
        let origin = random_in(&mut rng, bounds);
        let aim = random_unit(&mut rng);
        let spread = [0.01f32, 0.1, 0.5][k % 3];
        let rays: [Ray; 8] = std::array::from_fn(|_| {
            let direction = (aim + random_unit(&mut rng) * spread).normalize();
            Ray::with_range(origin, direction, 1e-3, f32::INFINITY)
        });
        let found = accel.intersect8(&rays, 0xff, &mut RayStats::default());
        for (lane, ray) in rays.iter().enumerate() {
            let brute = accel.intersect_brute_force(ray).map(|h| h.t.to_bits());
            assert_eq!(
                found[lane].map(|h| h.t.to_bits()),
                brute,
                "packet {k}, lane {lane}"
            );
            lanes += 1;
            hits += brute.is_some() as usize;
        }
    }
    assert!(hits * 3 > lanes, "{hits} of {lanes} lanes hit");
}
