//! Resource limits: input that nests or multiplies without bound is refused with a message naming
//! the limit, renders too large for memory are refused before their buffers are allocated, and
//! more shared vertex tables than the process can name still read right.

use crate::common::build_and_render;
use lucent::format::native::load_text;
use lucent::limits;
use lucent::render::Settings;
use std::path::{Path, PathBuf};

const CAMERA: &str =
    "camera: { position: [0, -5, 1], look_at: [0, 0, 0], up: [0, 0, 1], fov: 40 }\n";

fn temporary_directory(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-limits-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn load_error(text: &str, path: &Path) -> String {
    match load_text(text, path) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn an_include_chain_deeper_than_the_limit_is_refused() {
    let dir = temporary_directory("includes");
    let depth = limits::MAX_INCLUDE_DEPTH + 5;
    // file k includes file k + 1; the last one holds a sphere.
    for k in 0..depth {
        let text = if k + 1 < depth {
            format!("include: [f{}.yaml]\n", k + 1)
        } else {
            "objects:\n  - sphere: { center: [0, 0, 0], radius: 1 }\n".to_string()
        };
        std::fs::write(dir.join(format!("f{k}.yaml")), text).unwrap();
    }
    let root = format!("{CAMERA}include: [f0.yaml]\n");
    let message = load_error(&root, &dir.join("root.yaml"));
    assert!(
        message.contains("MAX_INCLUDE_DEPTH") && message.contains("64"),
        "{message}"
    );
    // A chain within the limit loads.
    let shallow = dir.join(format!("f{}.yaml", depth - 10));
    let text = format!("{CAMERA}include: [{}]\n", shallow.display());
    assert!(load_text(&text, &dir.join("root2.yaml")).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}

fn definition_chain(levels: usize, copies: usize) -> String {
    let mut text = String::from(CAMERA);
    text += "definitions:\n  d0:\n    - sphere: { center: [0, 0, 0], radius: 0.1 }\n";
    for k in 1..levels {
        text += &format!("  d{k}:\n");
        for c in 0..copies {
            text += &format!(
                "    - {{ instance: d{}, transform: [ {{ translate: [{c}, 0, 0] }} ] }}\n",
                k - 1
            );
        }
    }
    text += &format!("objects:\n  - instance: d{}\n", levels - 1);
    text
}

#[test]
fn a_definition_chain_deeper_than_the_limit_is_refused() {
    let text = definition_chain(limits::MAX_DEFINITION_DEPTH + 10, 1);
    let message = load_error(&text, Path::new("chain.yaml"));
    assert!(
        message.contains("MAX_DEFINITION_DEPTH") && message.contains("chain.yaml:"),
        "{message}"
    );
    let text = definition_chain(limits::MAX_DEFINITION_DEPTH - 2, 1);
    let loaded = load_text(&text, Path::new("chain.yaml")).unwrap();
    assert_eq!(loaded.scene.shapes.len(), 1);
}

#[test]
fn definitions_multiplying_into_billions_of_instances_are_refused() {
    // Two copies per level over 34 levels: 2^33 instances of the sphere.
    let text = definition_chain(34, 2);
    let message = load_error(&text, Path::new("bomb.yaml"));
    assert!(message.contains("MAX_PLACED_INSTANCES"), "{message}");
    // 2^10 instances are fine.
    let loaded = load_text(&definition_chain(11, 2), Path::new("ok.yaml")).unwrap();
    assert_eq!(loaded.scene.shapes.len(), 1024);
}

#[test]
fn yaml_nested_a_hundred_thousand_deep_is_an_error_not_a_stack_overflow() {
    let n = 100_000;
    let text = format!("{CAMERA}objects: {}1{}\n", "[".repeat(n), "]".repeat(n));
    let message = load_error(&text, Path::new("deep.yaml"));
    let first_line = message.lines().next().unwrap_or_default();
    assert!(
        first_line.contains("deep.yaml:") && first_line.contains("MAX_YAML_DEPTH = 200"),
        "{first_line}"
    );
    // Nested maps: refused (here already by the schema), never a crash.
    let text = format!(
        "{CAMERA}objects: [{}1{}]\n",
        "{a: ".repeat(n),
        "}".repeat(n)
    );
    let message = load_error(&text, Path::new("maps.yaml"));
    assert!(
        message.starts_with("maps.yaml:"),
        "{}",
        &message[..200.min(message.len())]
    );
    // Deeply nested groups and CSG trees are bounded by the same nesting limit.
    let n = limits::MAX_YAML_DEPTH;
    let groups = format!(
        "{CAMERA}objects:\n  - {}sphere: {{ center: [0, 0, 0], radius: 1 }}{}\n",
        "group: [ ".repeat(n),
        " ]".repeat(n)
    );
    let message = load_error(&groups, Path::new("groups.yaml"));
    assert!(message.contains("MAX_YAML_DEPTH"), "{message}");
    let csg = format!(
        "{CAMERA}objects:\n  - {}sphere: {{ center: [0, 0, 0], radius: 1 }}{}\n",
        "union: [ ".repeat(n),
        " ]".repeat(n)
    );
    let message = load_error(&csg, Path::new("csg.yaml"));
    assert!(message.contains("MAX_YAML_DEPTH"), "{message}");
}

#[test]
fn an_absurd_ray_depth_in_a_scene_is_refused_with_its_limit() {
    let text =
        format!("{CAMERA}image: {{ width: 8, height: 8, max_depth: 1000000000 }}\nobjects: []\n");
    let message = load_error(&text, Path::new("depth.yaml"));
    assert!(
        message.contains("1000") && message.contains("depth.yaml:2:"),
        "{message}"
    );
}

#[test]
fn a_huge_image_in_a_scene_is_refused_with_its_limit() {
    let text = format!("{CAMERA}image: {{ width: 65536, height: 65536 }}\nobjects: []\n");
    let message = load_error(&text, Path::new("huge.yaml"));
    assert!(message.contains("too many pixels"), "{message}");
}

fn settings(width: u32, height: u32, max_depth: u32) -> Settings {
    Settings {
        width,
        height,
        spp: 1,
        max_depth,
        threads: 1,
        seed: 0,
        aovs: Default::default(),
        integrator: Default::default(),
        path: Default::default(),
    }
}

#[test]
fn renders_over_the_limits_are_refused_before_allocating() {
    let text = format!("{CAMERA}objects:\n  - sphere: {{ center: [0, 0, 0], radius: 1 }}\n");
    let scene = load_text(&text, Path::new("s.yaml")).unwrap().scene;
    // 100000 x 100000 would need over a terabyte: refused at once, naming the pixel limit.
    let error = build_and_render(&scene, &settings(100_000, 100_000, 5), None).unwrap_err();
    assert!(error.to_string().contains("MAX_PIXELS"), "{error}");
    // Under the pixel limit, over the memory limit: 30000^2 pixels need well over 16 GiB.
    let estimate = lucent::render::estimate_memory(&scene, &settings(30_000, 30_000, 5));
    assert!(estimate.image > 16 << 30, "{estimate:?}");
    let error = lucent::render::check_estimate(&estimate, 1 << 30).unwrap_err();
    assert!(error.to_string().contains("memory limit"), "{error}");
    // An absurd ray depth is refused with its limit.
    let error = build_and_render(&scene, &settings(4, 4, 1_000_000_000), None).unwrap_err();
    assert!(error.to_string().contains("MAX_RAY_DEPTH"), "{error}");
    // At the limits themselves the render runs.
    let (film, report) =
        build_and_render(&scene, &settings(4, 4, limits::MAX_RAY_DEPTH), None).unwrap();
    assert_eq!(film.pixels.len(), 16);
    assert_eq!(report.rays.nonfinite_pixels, 0);
}

#[test]
fn a_memory_limit_refuses_a_render_one_byte_over_it() {
    // The limit is given to the check, not set process-wide: `limits::set_max_memory` would
    // refuse the renders of every other test running beside this one in the binary (it did).
    // The command line's `--max-memory` end to end is tested in the CLI's tests.
    let text = format!("{CAMERA}objects:\n  - sphere: {{ center: [0, 0, 0], radius: 1 }}\n");
    let scene = load_text(&text, Path::new("s.yaml")).unwrap().scene;
    let estimate = lucent::render::estimate_memory(&scene, &settings(64, 64, 5));
    let needed = estimate.total();
    let refused = lucent::render::check_estimate(&estimate, needed - 1);
    let message = refused.unwrap_err().to_string();
    assert!(message.contains("--max-memory"), "{message}");
    assert!(lucent::render::check_estimate(&estimate, needed).is_ok());
    // And the render itself runs under the default limit.
    assert!(build_and_render(&scene, &settings(64, 64, 5), None).is_ok());
}

/// Width and height from a PNG's IHDR chunk (bytes 16..24, big-endian), read independently of
/// the decoder.
fn png_size(path: &Path) -> (u64, u64) {
    let bytes = std::fs::read(path).unwrap();
    let word = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as u64;
    (word(16), word(20))
}

#[test]
fn the_memory_estimate_counts_every_image_a_material_reads_once() {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/models");
    let (qw, qh) = png_size(&models.join("quadrants.png"));
    let (tw, th) = png_size(&models.join("terrain.png"));
    // quadrants.png behind a number texture and a colour map, terrain.png as a height map, and
    // quadrants.png again as a colour (the loader shares one decoded image per file and encoding).
    let text = format!(
        "{CAMERA}materials:\n  \
         a: {{ specular: {{ image: {{ file: quadrants.png }}, range: [0, 1] }}, \
         color: {{ image: {{ file: quadrants.png }}, color_map: [[0, [0, 0, 0]], [1, [1, 1, 1]]] }} }}\n  \
         b: {{ bump: {{ image: {{ file: terrain.png, encoding: linear }}, amount: 0.1 }} }}\n  \
         c: {{ color: {{ image: {{ file: quadrants.png }} }} }}\n\
         objects:\n  \
         - sphere: {{ center: [0, 0, 0], radius: 1 }}\n    material: a\n  \
         - sphere: {{ center: [2, 0, 0], radius: 1 }}\n    material: b\n  \
         - sphere: {{ center: [4, 0, 0], radius: 1 }}\n    material: c\n"
    );
    let scene = load_text(&text, &models.join("s.yaml")).unwrap().scene;
    let estimate = lucent::render::estimate_memory(&scene, &settings(8, 8, 5));
    let texel = 12; // an RGB f32 texel
                    // Each distinct decoded image once: quadrants.png (sRGB, shared by a's two textures and c's
                    // colour) and terrain.png (linear).
    assert_eq!(
        estimate.textures,
        (qw * qh + tw * th) * texel,
        "{estimate:?}"
    );
}

/// More smooth triangles' tables alive at once than the process-wide register of named tables
/// holds (2,048): the tables past it keep entries, and every triangle still reads its own
/// normals, as the same triangle with normals of its own does.
#[test]
fn more_vertex_tables_than_numbers_still_read_their_normals() {
    use glam::Vec3;
    use lucent::shape::{Shape, SharedVertices, Triangle};
    let triangle = || Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y).expect("a triangle");
    let kept: Vec<(Vec<Shape>, Triangle)> = (0..2_300)
        .map(|k| {
            let a = k as f32;
            let normals = [
                Vec3::new(a, 1.0, 0.5),
                Vec3::new(0.5, a, 1.0),
                Vec3::new(1.0, 0.5, a + 1.0),
            ];
            // One table a call of `share`, held by its one triangle.
            let mut shapes = vec![Shape::Triangle(triangle())];
            let mut sharing = SharedVertices::default();
            sharing.add(0, normals);
            sharing.share(&mut shapes);
            (shapes, triangle().with_normals(normals))
        })
        .collect();
    for (k, (shapes, expected)) in kept.iter().enumerate() {
        let Some(Shape::Triangle(t)) = shapes.first() else {
            panic!("triangle {k} is not a triangle");
        };
        assert!(t.normals().is_some(), "triangle {k} has normals");
        assert_eq!(t.normals(), expected.normals(), "triangle {k}");
    }
    // A named table's triangle holds no entry; one past the register holds an 8-byte entry.
    let bytes: Vec<usize> = kept
        .iter()
        .filter_map(|(shapes, _)| match shapes.first() {
            Some(Shape::Triangle(t)) => Some(t.attribute_bytes()),
            _ => None,
        })
        .collect();
    let least = bytes.iter().copied().min().unwrap_or(0);
    let with_entries = bytes.iter().filter(|&&b| b == least + 8).count();
    assert_eq!(
        bytes.iter().filter(|&&b| b == least).count() + with_entries,
        kept.len()
    );
    assert!(with_entries >= 2_300 - 2_048, "{with_entries} with entries");
    assert!(with_entries < kept.len(), "some tables named");
}
