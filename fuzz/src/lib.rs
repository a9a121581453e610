//! The checks behind each fuzz target: run one reader on arbitrary bytes and panic (which
//! libFuzzer reports as a crash, with the input saved) when it breaks a promise: a panic inside
//! the reader, an error message that does not name the file, a mesh with non-finite vertices,
//! an expression interval that misses its own point value, or a scene that loads but renders a
//! non-finite pixel, or (glTF and Tachyon) a scene that loads with a non-finite number in its
//! shapes' bounds or lights. The same promises as `crates/lucent/tests/mutation_fuzz.rs`, which runs a
//! bounded, seeded version of them in CI.

use lucent::expr::Expression;
use lucent::format::{gltf, native, nff, obj, ply, tachyon, LoadError, LoadOptions};
use lucent::render::{render_scene, Job, Part, Settings};
use lucent::scene::Scene;
use std::path::{Path, PathBuf};

/// Renders a few pixels of a scene that loaded; every pixel must be a number.
fn render_few_pixels(scene: &Scene) {
    let mut settings = Settings::for_scene(scene);
    settings.width = 4;
    settings.height = 3;
    settings.spp = 1;
    settings.max_depth = settings.max_depth.min(3);
    settings.threads = 1;
    let part = Part::whole(&settings);
    if let Ok(done) = render_scene(scene.clone(), &settings, &part, Job::default()) {
        let film = done.film;
        if let Some(i) = film.pixels.iter().position(|p| !p.is_finite()) {
            panic!("pixel {i} is {:?}", film.pixels[i]);
        }
    }
}

/// An error must name the file it is about.
fn check_error(error: &LoadError, name: &str) {
    let text = error.to_string();
    assert!(text.contains(name), "error without the file name: {text}");
}

/// What a loaded scene holds must be numbers: the shapes' bounds (infinite for unbounded shapes,
/// never NaN) and the lights' colours.
fn check_scene(scene: &Scene) {
    for (i, shape) in scene.shapes.iter().enumerate() {
        let bounds = shape.bounds();
        assert!(
            !(bounds.min.is_nan() || bounds.max.is_nan()),
            "shape {i} has bounds {bounds:?}"
        );
    }
    for (i, light) in scene.lights.iter().enumerate() {
        assert!(
            light.color.is_finite(),
            "light {i} has colour {}",
            light.color
        );
    }
}

/// glTF, JSON or binary (GLB) by its magic number, read from memory; external buffers and images
/// resolve in the scenes directory.
pub fn gltf(data: &[u8]) {
    let name = if data.starts_with(b"glTF") {
        "fuzz.glb"
    } else {
        "fuzz.gltf"
    };
    let path = scenes_dir().join(name);
    let loaded = gltf::document::parse(data, &path)
        .and_then(|document| gltf::build(&document, &LoadOptions::default()));
    match loaded {
        Ok(loaded) => {
            check_scene(&loaded.scene);
            render_few_pixels(&loaded.scene);
        }
        Err(error) => check_error(&error, name),
    }
}

/// Tachyon text, read from memory (INCLUDEs resolve in the scenes directory), in pieces side by
/// side as a large file is.
pub fn tachyon(data: &[u8]) {
    let path = scenes_dir().join("fuzz.dat");
    match tachyon::parse(data, &path) {
        Ok(loaded) => {
            check_scene(&loaded.scene);
            render_few_pixels(&loaded.scene);
        }
        Err(error) => check_error(&error, "fuzz.dat"),
    }
}

pub fn nff(data: &[u8]) {
    match nff::parse(data, Path::new("fuzz.nff")) {
        Ok(loaded) => render_few_pixels(&loaded.scene),
        Err(error) => {
            let text = error.to_string();
            assert!(
                text.contains("fuzz.nff"),
                "error without the file name: {text}"
            );
        }
    }
}

/// The scenes directory, so relative includes, meshes and images of mutated scenes resolve.
fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

pub fn native(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = scenes_dir().join("fuzz-mutated.yaml");
    if let Ok(loaded) = native::load_text(text, &path) {
        render_few_pixels(&loaded.scene);
    }
}

pub fn obj(data: &[u8]) {
    if let Ok(mesh) = obj::parse_obj(data, Path::new("fuzz.obj")) {
        assert!(
            mesh.positions.iter().all(|p| p.is_finite()),
            "a mesh with a non-finite vertex was accepted"
        );
    }
}

pub fn ply(data: &[u8]) {
    match ply::parse_ply(data, Path::new("fuzz.ply")) {
        Ok(mesh) => assert!(
            mesh.positions.iter().all(|p| p.is_finite())
                && mesh.colors.iter().all(|c| c.is_finite()),
            "a mesh with a non-finite vertex or colour was accepted"
        ),
        Err(error) => {
            let text = error.to_string();
            assert!(
                text.contains("fuzz.ply"),
                "error without the file name: {text}"
            );
        }
    }
}

pub fn expression(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let parameters = vec![("a".to_string(), 3.0)];
    let Ok(expression) = Expression::parse(&text, &parameters) else {
        return;
    };
    for p in [[0.0, 0.0, 0.0], [0.3, -0.7, 1.1], [1e300, -1e300, 0.0]] {
        let value = expression.eval(p);
        expression.gradient(p);
        let (lo, hi) = expression.eval_interval(p, p);
        assert!(
            !value.is_finite() || (lo <= value && value <= hi),
            "{value} outside its interval [{lo}, {hi}] at {p:?}"
        );
    }
    expression.eval_interval([-1.0, -2.0, -3.0], [1.0, 0.5, 1e-9]);
}

/// Image decoding goes through a file, as in a scene: the magic number picks PNG, JPEG, Radiance
/// HDR or OpenEXR, anything else is TGA, written to memory-backed /dev/shm where it exists.
pub fn image(data: &[u8]) {
    let extension = if data.starts_with(b"\x89PNG") {
        "png"
    } else if data.starts_with(b"\xff\xd8") {
        "jpg"
    } else if data.starts_with(b"#?") {
        "hdr"
    } else if data.starts_with(b"\x76\x2f\x31\x01") {
        "exr"
    } else {
        "tga"
    };
    let dir = if Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    let path = dir.join(format!("lucent-fuzz-{}.{extension}", std::process::id()));
    if std::fs::write(&path, data).is_err() {
        return;
    }
    let _ = lucent::shape::HeightField::from_image(&path);
    let _ =
        lucent::texture::image::TextureImage::load(&path, lucent::texture::image::Encoding::Srgb);
}
