//! The checks behind each fuzz target: run one reader on arbitrary bytes and panic (which
//! libFuzzer reports as a crash, with the input saved) when it breaks a promise: a panic inside
//! the reader, an error message that does not name the file, a mesh with non-finite vertices,
//! an expression interval that misses its own point value, or a scene that loads but renders a
//! non-finite pixel. The same promises as `crates/lucent/tests/mutation_fuzz.rs`, which runs a
//! bounded, seeded version of them in CI.

use lucent::expr::Expression;
use lucent::format::{native, nff, obj, ply};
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
            mesh.positions.iter().all(|p| p.is_finite()) && mesh.colors.iter().all(|c| c.is_finite()),
            "a mesh with a non-finite vertex or colour was accepted"
        ),
        Err(error) => {
            let text = error.to_string();
            assert!(text.contains("fuzz.ply"), "error without the file name: {text}");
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
