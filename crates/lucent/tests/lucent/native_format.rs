//! The native scene format end to end: errors name file:line:column, includes and instancing
//! resolve, transforms place shapes where the algebra says, and NFF converts to the native format
//! without changing a pixel or a ray count.

use crate::common;

use crate::common::build_and_render;
use lucent::format::{self, native, LoadError};
use lucent::render::Settings;
use lucent::shape::Shape;
use lucent::Vec3;
use std::path::{Path, PathBuf};

const CAMERA: &str = "camera: { position: [0, -5, 0], look_at: [0, 0, 0] }\n";

fn load(text: &str) -> Result<format::Loaded, LoadError> {
    native::load_text(text, Path::new("test.yaml"))
}

/// The error's line, column and message; panics if the text loads.
fn error(text: &str) -> (usize, usize, String) {
    match load(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(LoadError::At { location, message }) => (location.line, location.column, message),
        Err(e) => panic!("expected a located error, got {e}"),
    }
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-native-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_minimal_scene_loads_with_defaults() {
    let loaded = load(&format!("{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n")).unwrap();
    let scene = loaded.scene;
    assert_eq!((scene.width, scene.height), (512, 512));
    assert_eq!(scene.samples_per_pixel, 1);
    assert_eq!(scene.max_depth, 5);
    assert_eq!(scene.shapes.len(), 1);
    assert!(loaded.warnings.is_empty());
}

#[test]
fn json_with_the_same_structure_loads() {
    let text = r#"{"camera": {"position": [0, -5, 0], "look_at": [0, 0, 0]},
                  "objects": [{"sphere": {"center": [0, 0, 0], "radius": 2}}]}"#;
    let scene = native::load_text(text, Path::new("scene.json"))
        .unwrap()
        .scene;
    assert_eq!(scene.shapes.len(), 1);
}

#[test]
fn syntax_and_type_errors_point_at_the_place() {
    // Unclosed flow mapping: the brace that opens it.
    let (line, column, _) = error(&format!("{CAMERA}objects:\n  - sphere: {{ radius: 1\n"));
    assert_eq!((line, column), (3, 13));
    // A string where a number belongs.
    let (line, column, message) = error(&format!(
        "{CAMERA}objects:\n  - sphere: {{ radius: big }}\n"
    ));
    assert_eq!((line, column), (3, 23), "{message}");
    // A missing required field.
    let (line, _, message) = error(&format!(
        "{CAMERA}objects:\n  - sphere: {{ center: [0, 0, 0] }}\n"
    ));
    assert_eq!(line, 3);
    assert!(message.contains("missing field `radius`"), "{message}");
    // A vector of the wrong length.
    let (line, _, message) = error(&format!(
        "{CAMERA}objects:\n  - sphere: {{ center: [0, 0], radius: 1 }}\n"
    ));
    assert_eq!(line, 3);
    assert!(message.contains("length 2"), "{message}");
}

#[test]
fn unknown_keys_are_rejected_with_a_suggestion() {
    let (line, column, message) = error(&format!(
        "{CAMERA}objects:\n  - sphere: {{ center: [0, 0, 0], radus: 1 }}\n"
    ));
    assert_eq!((line, column), (3, 34));
    assert!(message.contains("unknown field `radus`"), "{message}");
    assert!(message.contains("did you mean `radius`?"), "{message}");

    let (line, _, message) = error(&format!("{CAMERA}objects:\n  - sphre: {{ radius: 1 }}\n"));
    assert_eq!(line, 3);
    assert!(message.contains("did you mean `sphere`?"), "{message}");

    let (line, _, message) = error(&format!("{CAMERA}objets: []\n"));
    assert_eq!(line, 2);
    assert!(message.contains("did you mean `objects`?"), "{message}");

    let (_, _, message) = error(&format!(
        "{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n    transfrom: []\n"
    ));
    assert!(message.contains("did you mean `transform`?"), "{message}");
}

#[test]
fn values_out_of_range_are_errors_at_the_value() {
    let cases = [
        ("  - sphere: { radius: -1 }\n", 3, 23, "positive"),
        ("  - sphere: { radius: .nan }\n", 3, 23, "positive"),
        ("  - sphere: { center: [0, .inf, 0], radius: 1 }\n", 3, 27, "finite"),
        ("  - disc: { normal: [0, 0, 0], radius: 1 }\n", 3, 21, "zero-length"),
        (
            "  - sphere: { radius: 1 }\n    transform: [ { scale: [1, 0, 1] } ]\n",
            4,
            27,
            "degenerate",
        ),
        (
            "  - sphere: { radius: 1 }\n    transform: [ { matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 0]] } ]\n",
            3,
            5,
            "degenerate",
        ),
        ("  - box: { min: [0, 0, 0], max: [1, 0, 1] }\n", 3, 5, "min < max"),
        ("  - torus: { major_radius: 1, minor_radius: 0 }\n", 3, 45, "positive"),
        ("  - infinite_cone: { half_angle: 95 }\n", 3, 5, "below 90"),
    ];
    for (object, line, column, expected) in cases {
        let (l, c, message) = error(&format!("{CAMERA}objects:\n{object}"));
        assert_eq!((l, c), (line, column), "{object}: {message}");
        assert!(message.contains(expected), "{object}: {message}");
    }
}

#[test]
fn unknown_names_are_errors_with_suggestions() {
    let text = format!(
        "{CAMERA}materials:\n  glass: {{ transmission: 0.9, ior: 1.5 }}\nobjects:\n  - sphere: {{ radius: 1 }}\n    material: glas\n"
    );
    let (line, column, message) = error(&text);
    assert_eq!((line, column), (6, 15));
    assert!(message.contains("unknown material `glas`"), "{message}");
    assert!(message.contains("did you mean `glass`?"), "{message}");

    let text = format!(
        "{CAMERA}definitions:\n  post: [ {{ sphere: {{ radius: 1 }} }} ]\nobjects:\n  - instance: pots\n"
    );
    let (line, column, message) = error(&text);
    assert_eq!((line, column), (5, 15));
    assert!(message.contains("unknown definition `pots`"), "{message}");
    assert!(message.contains("did you mean `post`?"), "{message}");
}

#[test]
fn instancing_cycles_are_errors() {
    let text = format!(
        "{CAMERA}definitions:\n  a: [ {{ instance: b }} ]\n  b: [ {{ instance: a }} ]\nobjects:\n  - instance: a\n"
    );
    let (_, _, message) = error(&text);
    assert!(message.contains("instancing cycle"), "{message}");
}

#[test]
fn a_scene_needs_a_camera() {
    match load("objects: []\n") {
        Err(LoadError::File { message, .. }) => assert!(message.contains("no camera"), "{message}"),
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn includes_resolve_relative_paths_and_report_problems() {
    let dir = scratch_dir("include");
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    std::fs::write(
        dir.join("parts/materials.yaml"),
        "materials:\n  red: { color: [1, 0, 0] }\nobjects:\n  - sphere: { center: [3, 0, 0], radius: 1 }\n    material: red\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("main.yaml"),
        format!("include: [parts/materials.yaml]\n{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n    material: red\n"),
    )
    .unwrap();
    let scene = format::load(&dir.join("main.yaml")).unwrap().scene;
    assert_eq!(scene.shapes.len(), 2, "the included object is added");
    for &m in &scene.shape_material {
        assert_eq!(scene.materials[m as usize].color, Vec3::new(1.0, 0.0, 0.0));
    }

    // A missing include names the including file and the line of the path.
    std::fs::write(
        dir.join("missing.yaml"),
        format!("{CAMERA}include: [nothere.yaml]\n"),
    )
    .unwrap();
    match format::load(&dir.join("missing.yaml")) {
        Err(LoadError::At { location, message }) => {
            assert!(location.path.ends_with("missing.yaml"));
            assert_eq!((location.line, location.column), (2, 11));
            assert!(message.contains("nothere.yaml"), "{message}");
        }
        other => panic!("{:?}", other.map(|_| ())),
    }

    // A cycle through two files.
    std::fs::write(dir.join("a.yaml"), format!("{CAMERA}include: [b.yaml]\n")).unwrap();
    std::fs::write(dir.join("b.yaml"), "include: [a.yaml]\n").unwrap();
    match format::load(&dir.join("a.yaml")) {
        Err(LoadError::At { location, message }) => {
            assert!(
                location.path.ends_with("b.yaml"),
                "{}",
                location.path.display()
            );
            assert!(message.contains("include cycle"), "{message}");
        }
        other => panic!("{:?}", other.map(|_| ())),
    }

    // The same material name in two files.
    std::fs::write(
        dir.join("twice.yaml"),
        format!("include: [parts/materials.yaml]\n{CAMERA}materials:\n  red: {{ color: [0.5, 0, 0] }}\n"),
    )
    .unwrap();
    match format::load(&dir.join("twice.yaml")) {
        Err(LoadError::At { message, .. }) => {
            assert!(message.contains("defined twice"), "{message}")
        }
        other => panic!("{:?}", other.map(|_| ())),
    }

    // A missing mesh file.
    std::fs::write(
        dir.join("mesh.yaml"),
        format!("{CAMERA}objects:\n  - mesh: {{ file: nothere.obj }}\n"),
    )
    .unwrap();
    match format::load(&dir.join("mesh.yaml")) {
        Err(LoadError::At { location, message }) => {
            assert_eq!((location.line, location.column), (3, 19));
            assert!(message.contains("nothere.obj"), "{message}");
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The distance to the first hit along a ray through the scene's BVH.
fn first_hit(scene: &lucent::scene::Scene, origin: Vec3, direction: Vec3) -> Option<f32> {
    let accel = lucent::accel::Accel::build(&scene.shapes);
    let ray = lucent::geometry::Ray::new(origin, direction.normalize());
    accel
        .intersect(&ray, &mut lucent::stats::RayStats::default())
        .map(|h| h.t)
}

#[test]
fn transforms_apply_in_the_order_written() {
    // Scale x by 2 first, then rotate x onto y, then lift: the unit sphere becomes an ellipsoid
    // with semi-axes 1 (x), 2 (y), 1 (z) centred at (0, 0, 3).
    let scene = load(&format!(
        "{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n    transform: [ {{ scale: [2, 1, 1] }}, {{ rotate: [0, 0, 90] }}, {{ translate: [0, 0, 3] }} ]\n"
    ))
    .unwrap()
    .scene;
    let along_y = first_hit(&scene, Vec3::new(0.0, -10.0, 3.0), Vec3::Y).unwrap();
    assert!((along_y - 8.0).abs() < 1e-4, "{along_y}");
    let along_x = first_hit(&scene, Vec3::new(-10.0, 0.0, 3.0), Vec3::X).unwrap();
    assert!((along_x - 9.0).abs() < 1e-4, "{along_x}");
    assert!(first_hit(&scene, Vec3::new(-10.0, 0.0, 0.0), Vec3::X).is_none());

    // The same steps in the other order: rotate first (a no-op on the sphere), then scale x.
    let scene = load(&format!(
        "{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n    transform: [ {{ rotate: [0, 0, 90] }}, {{ scale: [2, 1, 1] }} ]\n"
    ))
    .unwrap()
    .scene;
    let along_x = first_hit(&scene, Vec3::new(-10.0, 0.0, 0.0), Vec3::X).unwrap();
    assert!((along_x - 8.0).abs() < 1e-4, "{along_x}");
}

#[test]
fn axis_angle_rotation_and_raw_matrix_agree_with_euler() {
    let place = |transform: &str| {
        let scene = load(&format!(
            "{CAMERA}objects:\n  - box: {{ min: [1, -0.1, -0.1], max: [2, 0.1, 0.1] }}\n    transform: {transform}\n"
        ))
        .unwrap()
        .scene;
        // The box lies along +x; a quarter turn about z puts it along +y at distance 1.
        first_hit(&scene, Vec3::new(0.0, 10.0, 0.0), -Vec3::Y)
    };
    let euler = place("[ { rotate: [0, 0, 90] } ]").unwrap();
    let axis = place("[ { rotate: { axis: [0, 0, 1], angle: 90 } } ]").unwrap();
    let matrix = place("[ { matrix: [[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0]] } ]").unwrap();
    for t in [euler, axis, matrix] {
        assert!((t - 8.0).abs() < 1e-4, "{euler} {axis} {matrix}");
    }
}

#[test]
fn instances_share_one_copy_of_the_geometry() {
    let mut text = format!(
        "{CAMERA}definitions:\n  tetra:\n    - mesh:\n        vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n        triangles: [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]\n      material: {{ color: [0, 1, 0] }}\nobjects:\n"
    );
    for i in 0..100 {
        text.push_str(&format!(
            "  - instance: tetra\n    transform: [ {{ translate: [{}, 0, 0] }} ]\n",
            i * 2
        ));
    }
    let scene = load(&text).unwrap().scene;
    assert_eq!(scene.shapes.len(), 100, "one top-level shape per instance");
    let mut groups = Vec::new();
    for shape in &scene.shapes {
        let group = match shape {
            Shape::Transformed(t) => &t.shape,
            // The first instance's translation is zero: no wrapper is needed.
            other => other,
        };
        match group {
            Shape::Group(g) => groups.push(std::sync::Arc::as_ptr(g)),
            other => panic!("expected a (transformed) group, got {other:?}"),
        }
    }
    assert!(
        groups.windows(2).all(|w| w[0] == w[1]),
        "all instances share one group"
    );
    // The 100th tetrahedron is hit where its translation puts it.
    let t = first_hit(&scene, Vec3::new(198.2, 0.2, -5.0), Vec3::Z).unwrap();
    assert!((t - 5.0).abs() < 1e-4, "{t}");
}

#[test]
fn nested_instances_and_group_materials_resolve() {
    let text = format!(
        "{CAMERA}materials:\n  red: {{ color: [1, 0, 0] }}\n  blue: {{ color: [0, 0, 1] }}\ndefinitions:\n  ball: [ {{ sphere: {{ radius: 0.5 }} }} ]\n  pair:\n    - instance: ball\n    - instance: ball\n      transform: [ {{ translate: [2, 0, 0] }} ]\n      material: blue\nobjects:\n  - instance: pair\n    material: red\n    transform: [ {{ translate: [0, 0, 5] }} ]\n"
    );
    let scene = load(&text).unwrap().scene;
    assert_eq!(
        scene.shapes.len(),
        2,
        "the nested instances are placed at the top level"
    );
    let colors: Vec<Vec3> = scene
        .shape_material
        .iter()
        .map(|&m| scene.materials[m as usize].color)
        .collect();
    assert!(
        colors.contains(&Vec3::new(1.0, 0.0, 0.0)),
        "inherits the outer instance's"
    );
    assert!(colors.contains(&Vec3::new(0.0, 0.0, 1.0)), "keeps its own");
    let t = first_hit(&scene, Vec3::new(2.0, 0.0, 0.0), Vec3::Z).unwrap();
    assert!((t - 4.5).abs() < 1e-4, "composed translations: {t}");
}

#[test]
fn clipped_infinite_objects_are_bounded_by_the_clip() {
    let scene = load(&format!(
        "{CAMERA}objects:\n  - infinite_cylinder: {{ radius: 1 }}\n    clip: {{ box: {{ min: [-2, -2, -1], max: [2, 2, 1] }} }}\n"
    ))
    .unwrap()
    .scene;
    assert!(scene.shapes[0].bounds().is_finite());
    // Through the tube's wall inside the clip: hit; above it: miss.
    assert!(first_hit(&scene, Vec3::new(-5.0, 0.0, 0.5), Vec3::X).is_some());
    assert!(first_hit(&scene, Vec3::new(-5.0, 0.0, 1.5), Vec3::X).is_none());
    // Looking down the axis from above, the first crossing of the (clipped) tube is never met:
    // the ray runs inside the cylinder's surface, parallel to it.
    assert!(first_hit(&scene, Vec3::new(0.0, 0.0, 5.0), -Vec3::Z).is_none());
}

#[test]
fn every_example_scene_loads_and_validates_against_the_schema() {
    let schema: serde_json::Value = serde_json::from_str(&native::schema()).unwrap();
    let validator = jsonschema::validator_for(&schema).expect("the schema is valid");
    let scenes = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes"));
    let mut checked = 0;
    // scenes/ and its subfolders (included parts such as common/studio.yaml).
    let mut paths = Vec::new();
    let mut folders = vec![scenes.clone()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                folders.push(path);
            } else {
                paths.push(path);
            }
        }
    }
    paths.sort();
    for path in paths {
        let Some(ext) = path.extension().and_then(|e| e.to_str()) else {
            continue;
        };
        if !matches!(ext, "yaml" | "yml" | "json") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let value: serde_json::Value =
            serde_saphyr::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let problems: Vec<String> = validator
            .iter_errors(&value)
            .map(|e| e.to_string())
            .collect();
        assert!(problems.is_empty(), "{}: {problems:?}", path.display());
        format::load(&path).unwrap_or_else(|e| panic!("{e}"));
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} native example scenes");
    // And the schema rejects what the reader rejects.
    let bad: serde_json::Value = serde_saphyr::from_str(
        "camera: { position: [0, 0, 0], look_at: [1, 0, 0] }\nobjects: [ { sphere: { radus: 1 } } ]\n",
    )
    .unwrap();
    assert!(!validator.is_valid(&bad));
}

#[test]
fn the_demo_is_a_native_scene_with_every_kind_of_object() {
    let loaded = format::demo().unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let mut kinds: Vec<&str> = loaded.scene.shapes.iter().map(|s| s.kind()).collect();
    kinds.sort();
    kinds.dedup();
    for kind in [
        "sphere", "plane", "torus", "box", "cone", "disc", "quadric", "triangle", "instance",
    ] {
        assert!(kinds.contains(&kind), "the demo has no {kind}: {kinds:?}");
    }
}

/// Every SPD scene.
const ROUND_TRIP: [&str; 11] = [
    "balls", "gears", "jacks", "lattice", "mount", "rings", "shells", "sombrero", "teapot",
    "tetra", "tree",
];

#[test]
fn converted_nff_renders_the_same_image_with_the_same_ray_counts() {
    let Some(dir) = common::spd_dir() else { return };
    let out = scratch_dir("convert");
    for name in ROUND_TRIP {
        let nff_path = dir.join(format!("{name}.nff"));
        let (yaml, _) = native::nff_to_native(&nff_path).unwrap();
        let yaml_path = out.join(format!("{name}.yaml"));
        std::fs::write(&yaml_path, &yaml).unwrap();
        let from_nff = common::load_spd(&dir, name).scene;
        let from_yaml = format::load(&yaml_path)
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .scene;
        assert_eq!(from_nff.shapes.len(), from_yaml.shapes.len(), "{name}");
        let mut settings = Settings::for_scene(&from_nff);
        (settings.width, settings.height) = (64, 64);
        let (film_nff, report_nff) = build_and_render(&from_nff, &settings, None).unwrap();
        let mut settings_yaml = Settings::for_scene(&from_yaml);
        (settings_yaml.width, settings_yaml.height) = (64, 64);
        assert_eq!(settings.spp, settings_yaml.spp);
        assert_eq!(settings.max_depth, settings_yaml.max_depth);
        let (film_yaml, report_yaml) = build_and_render(&from_yaml, &settings_yaml, None).unwrap();
        assert_eq!(
            common::pixel_bits(&film_nff.pixels),
            common::pixel_bits(&film_yaml.pixels),
            "{name}: the images differ"
        );
        assert_eq!(
            report_nff.rays, report_yaml.rays,
            "{name}: the ray counts differ"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_thousand_instances_of_a_100k_triangle_mesh_hold_one_copy() {
    // A 224 x 224 grid of quads (100,352 triangles) written as an OBJ file.
    let dir = scratch_dir("instances");
    let n = 224;
    let mut obj = String::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
            obj.push_str(&format!(
                "v {x} {y} {}\n",
                0.05 * (x * 20.0).sin() * (y * 20.0).cos()
            ));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let corner = |di: usize, dj: usize| (j + dj) * (n + 1) + i + di + 1;
            obj.push_str(&format!(
                "f {} {} {} {}\n",
                corner(0, 0),
                corner(1, 0),
                corner(1, 1),
                corner(0, 1)
            ));
        }
    }
    std::fs::write(dir.join("grid.obj"), obj).unwrap();
    let mut yaml = String::from(
        "camera: { position: [16, -30, 20], look_at: [16, 16, 0] }\nimage: { width: 32, height: 32 }\nlights: [ { point: { position: [0, 0, 50] } } ]\ndefinitions:\n  tile: [ { mesh: { file: grid.obj } } ]\nobjects:\n",
    );
    for k in 0..1000 {
        yaml.push_str(&format!(
            "  - {{ instance: tile, transform: [ {{ rotate: [0, 0, {}] }}, {{ translate: [{}, {}, 0] }} ] }}\n",
            k % 7,
            (k % 32) as f32 * 1.1,
            (k / 32) as f32 * 1.1
        ));
    }
    std::fs::write(dir.join("many.yaml"), yaml).unwrap();
    let scene = format::load(&dir.join("many.yaml")).unwrap().scene;
    assert_eq!(scene.shapes.len(), 1000);
    let mut group = None;
    for shape in &scene.shapes {
        // The first instance is not moved: it needs no transform wrapper.
        let inner = match shape {
            Shape::Transformed(t) => &t.shape,
            other => other,
        };
        let Shape::Group(g) = inner else {
            panic!("{inner:?}")
        };
        assert_eq!(g.accel.len(), 2 * n * n, "the definition's triangles");
        group = Some(g.clone());
    }
    // 1,000 instances plus the handle taken here: one group, shared.
    assert_eq!(std::sync::Arc::strong_count(&group.unwrap()), 1001);
    // It renders: the grid covers the middle of the view.
    let settings = Settings::for_scene(&scene);
    let (film, report) = build_and_render(&scene, &settings, None).unwrap();
    assert!(report.rays.eye_hits > 0, "{:?}", report.rays);
    assert!(film.pixels.iter().any(|p| p.max_element() > 0.0));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn csg_objects_place_their_leaves_and_reject_open_surfaces() {
    // A lens: two spheres of radius 2 whose centres are 3.2 apart meet in a lens 0.8 thick and
    // 2 * sqrt(4 - 1.6^2) = 2.4 wide; lifted by 5 along z.
    let scene = load(&format!(
        "{CAMERA}objects:\n  - intersection:\n      - sphere: {{ center: [0, 0, -1.6], radius: 2 }}\n      - sphere: {{ center: [0, 0, 1.6], radius: 2 }}\n    transform: [ {{ translate: [0, 0, 5] }} ]\n"
    ))
    .unwrap()
    .scene;
    let down = first_hit(&scene, Vec3::new(0.0, 0.0, 10.0), -Vec3::Z).unwrap();
    assert!((down - 4.6).abs() < 1e-4, "top face at z = 5.4: {down}");
    let side = first_hit(&scene, Vec3::new(0.0, -10.0, 5.0), Vec3::Y).unwrap();
    assert!((side - 8.8).abs() < 1e-3, "rim at y = -1.2: {side}");
    assert!(first_hit(&scene, Vec3::new(1.5, -10.0, 5.0), Vec3::Y).is_none());

    // A hollow ball: the ray through the centre meets the outer wall, then (after the hollow)
    // the inner wall is the next surface.
    let scene = load(&format!(
        "{CAMERA}objects:\n  - difference:\n      - sphere: {{ radius: 1 }}\n      - sphere: {{ radius: 0.5 }}\n"
    ))
    .unwrap()
    .scene;
    let outer = first_hit(&scene, Vec3::new(0.0, 0.0, 5.0), -Vec3::Z).unwrap();
    assert!((outer - 4.0).abs() < 1e-4, "{outer}");
    let inner = first_hit(&scene, Vec3::new(0.0, 0.0, 0.75), -Vec3::Z).unwrap();
    assert!((inner - 0.25).abs() < 1e-4, "from inside the wall: {inner}");

    // A disc inside a difference is not a solid: the error names the disc's line.
    let (line, column, message) = error(&format!(
        "{CAMERA}objects:\n  - difference:\n      - sphere: {{ radius: 1 }}\n      - disc: {{ radius: 2 }}\n"
    ));
    assert_eq!((line, column), (5, 9), "{message}");
    assert!(message.contains("disc is not a closed solid"), "{message}");
}

#[test]
fn csg_rejects_every_kind_of_open_surface_where_it_needs_a_solid() {
    // Each case: the open object's line inside the CSG text, and the words naming it. The
    // expected place is found in the text itself: the line of the open object, the column of its
    // key.
    let cases = [
        (
            "  - intersection:\n      - sphere: { radius: 1 }\n      - height_field: { function: \"x * y\", resolution: [4, 4] }\n",
            "height_field",
            "height field is not a closed solid",
        ),
        (
            "  - union:\n      - sphere: { radius: 3 }\n      - difference:\n          - box: { min: [-1, -1, -1], max: [1, 1, 1] }\n          - cylinder: { base: [0, 0, -2], top: [0, 0, 2], radius: 0.5, open: true }\n",
            "cylinder",
            "open cylinder is not a closed solid",
        ),
        (
            "  - difference:\n      - sphere: { radius: 1 }\n      - union:\n          - sphere: { radius: 0.5 }\n          - triangle: { vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0]] }\n",
            "triangle",
            "triangle is not a closed solid",
        ),
        (
            "  - intersection:\n      - polygon: { vertices: [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]] }\n      - sphere: { radius: 1 }\n",
            "polygon",
            "polygon is not a closed solid",
        ),
        (
            "  - intersection:\n      - sphere: { radius: 1 }\n      - cone: { base: [0, 0, 0], base_radius: 1, apex: [0, 0, 1], open: true }\n",
            "cone",
            "open cone is not a closed solid",
        ),
        (
            "  - difference:\n      - sphere: { radius: 1 }\n      - infinite_cone: { apex: [0, 0, 0], axis: [0, 0, 1], half_angle: 30 }\n",
            "infinite_cone",
            "infinite cone is not a closed solid",
        ),
    ];
    for (objects, key, expected) in cases {
        let text = format!("{CAMERA}objects:\n{objects}");
        let (line, column, message) = error(&text);
        let (want_line, want_column) = text
            .lines()
            .enumerate()
            .find_map(|(i, l)| l.find(&format!("- {key}:")).map(|c| (i + 1, c + 3)))
            .unwrap();
        assert_eq!((line, column), (want_line, want_column), "{key}: {message}");
        assert!(message.contains(expected), "{key}: {message}");
    }
    // The same surfaces directly in a top-level union are allowed; in a union nested inside
    // it they are not (only the top-level union treats them as plain surfaces).
    let text = format!(
        "{CAMERA}objects:\n  - union:\n      - sphere: {{ radius: 1 }}\n      - disc: {{ radius: 2 }}\n      - height_field: {{ function: \"x * y\", resolution: [4, 4] }}\n"
    );
    assert!(load(&text).is_ok());
    let (line, column, message) = error(&format!(
        "{CAMERA}objects:\n  - union:\n      - sphere: {{ radius: 1 }}\n      - union:\n          - disc: {{ radius: 2 }}\n"
    ));
    assert_eq!((line, column), (6, 13), "{message}");
    assert!(
        message.contains("union nested in another CSG object"),
        "{message}"
    );
}

#[test]
fn expression_errors_point_at_the_column_in_the_file() {
    // Each case: a scene line holding a function, and the text at which the error must point
    // (found in the line itself, so the expected column does not come from the loader's
    // arithmetic).
    let iso = |function: &str| {
        format!(
            "{CAMERA}objects:\n  - isosurface: {{ function: {function}, container: {{ sphere: {{ radius: 1 }} }} }}\n"
        )
    };
    let hf = |function: &str| {
        format!("{CAMERA}objects:\n  - height_field: {{ function: {function} }}\n")
    };
    let cases = [
        (iso("\"x^2 + * 2\""), "* 2", "found `*`"),
        (iso("'sin(x) + sni(y)'"), "sni", "unknown function `sni`"),
        (iso("\"atan2(y)\""), "atan2", "takes 2 arguments"),
        (iso("\"x + a\""), "a\"", "unknown name `a`"),
        (iso("\"(x + y\""), "\",", "expected `)`"),
        (
            hf("\"0.2 * sin(10 * x) # cos(y)\""),
            "# cos",
            "unexpected character `#`",
        ),
        (hf("\"2x + y\""), "x + y", "write `*` to multiply"),
    ];
    for (text, at, expected) in cases {
        let (line, column, message) = error(&text);
        let scene_line = text.lines().nth(line - 1).unwrap();
        let want = scene_line.find(at).map(|c| c + 1);
        assert_eq!(Some(column), want, "{text}\n{message}");
        assert!(message.contains(expected), "{message}");
        assert!(message.contains("in the function"), "{message}");
    }
}
