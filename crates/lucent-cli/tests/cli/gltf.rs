//! `lucent render` on glTF 2.0 files: the example scene end to end, `--camera`, and a bad
//! accessor's exit status 2 with the JSON path in the message; `lucent convert` to a native
//! scene that renders the same image, and its refusals.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::temp_dir::TempDir;

const LUCENT: &str = env!("CARGO_BIN_EXE_lucent");

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/gltf-instancing.gltf")
}

fn fresh_dir(name: &str) -> TempDir {
    TempDir::new(&format!("gltf-{name}"))
}

/// PNG width and height from the IHDR chunk.
/// `scene` rendered 64 wide at 2 spp with `integrator` into `dir/out`: the file's bytes.
fn render_small(dir: &Path, integrator: &str, scene: &Path, out: &str) -> Vec<u8> {
    let o = Command::new(LUCENT)
        .args([
            "render",
            "--quiet",
            "--spp",
            "2",
            "--width",
            "64",
            "--integrator",
        ])
        .arg(integrator)
        .arg(scene)
        .arg("-o")
        .arg(dir.join(out))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read(dir.join(out)).unwrap()
}

/// `lucent convert model -o yaml`, which must succeed; the YAML written.
fn convert(model: &Path, yaml: &Path) -> String {
    let o = Command::new(LUCENT)
        .arg("convert")
        .arg(model)
        .arg("-o")
        .arg(yaml)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(yaml).unwrap()
}

fn png_size(bytes: &[u8]) -> (u32, u32) {
    let word = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (word(16), word(20))
}

#[test]
fn render_writes_the_example_at_its_cameras_shape() {
    let dir = fresh_dir("render");
    let out = dir.join("out.png");
    let o = Command::new(LUCENT)
        .args(["render", "--quiet", "--spp", "1", "--width", "120"])
        .arg(example())
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = std::fs::read(&out).unwrap();
    // The camera's aspect ratio is 1.5: 120 wide is 80 high.
    assert_eq!(png_size(&png), (120, 80));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
}

#[test]
fn a_camera_the_file_lacks_and_a_bad_accessor_exit_with_status_2() {
    let dir = fresh_dir("errors");
    let o = Command::new(LUCENT)
        .args(["render", "--quiet", "--camera", "3"])
        .arg(example())
        .arg("-o")
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("camera 3 asked for, the file has 1"),
        "{stderr}"
    );

    // Point the first primitive's indices at the positions (floats): not indices.
    let text = std::fs::read_to_string(example()).unwrap();
    let bad = text.replacen("\"indices\": 3", "\"indices\": 0", 1);
    assert_ne!(bad, text, "the example changed: update this test");
    let path = dir.join("bad.gltf");
    std::fs::write(&path, bad).unwrap();
    let o = Command::new(LUCENT)
        .args(["render", "--quiet"])
        .arg(&path)
        .arg("-o")
        .arg(dir.join("y.png"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("bad.gltf"), "{stderr}");
    assert!(
        stderr.contains("meshes[0].primitives[0].indices"),
        "{stderr}"
    );
}

/// `lucent convert model.gltf -o scene.yaml` writes the YAML and `scene_files/` (PLY meshes,
/// EXR textures), and the converted scene renders the same image, bit for bit (the same
/// meshes, transforms, materials and texels, read back exactly), in both integrators.
#[test]
fn convert_writes_a_native_scene_that_renders_the_same_image() {
    let dir = fresh_dir("convert");
    let yaml = dir.join("scene.yaml");
    convert(&example(), &yaml);
    let files: Vec<String> = std::fs::read_dir(dir.join("scene_files"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        files.iter().filter(|f| f.ends_with(".ply")).count(),
        4,
        "{files:?}"
    );
    assert_eq!(
        files.iter().filter(|f| f.ends_with(".exr")).count(),
        1,
        "{files:?}"
    );
    let text = std::fs::read_to_string(&yaml).unwrap();
    assert!(
        text.contains("definitions:") && text.contains("instance: mesh0"),
        "{text}"
    );
    for integrator in ["path", "whitted"] {
        let render = |scene: &Path, out: &str| render_small(&dir, integrator, scene, out);
        let a = render(&example(), "gltf.exr");
        let b = render(&yaml, "native.exr");
        assert!(
            a == b,
            "{integrator}: the converted scene renders differently"
        );
    }
}

/// The alpha-coverage example converts (MASK cut-outs and COLOR_0 alpha become the native
/// `coverage` pattern, the vertex alphas a PLY `alpha` property) and the converted scene
/// renders the same 8-bit image in both integrators. (Not the same floats: a few pixels differ
/// in their last bits, as with any converted scene whose camera looks down at an angle or whose
/// meshes are rotated (main's converter shows it too, before alpha coverage was convertible); the
/// instancing example above is bit for bit.)
#[test]
fn convert_writes_alpha_coverage_as_the_native_coverage_pattern() {
    let dir = fresh_dir("convert-coverage");
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/gltf-cutouts.gltf");
    let yaml = dir.join("scene.yaml");
    let text = convert(&example, &yaml);
    assert!(
        text.contains("opacity: { coverage: { image: ") && text.contains("cutoff: 0.5"),
        "{text}"
    );
    let with_alpha = std::fs::read_dir(dir.join("scene_files"))
        .unwrap()
        .map(|e| std::fs::read(e.unwrap().path()).unwrap())
        .filter(|b| b.windows(20).any(|w| w == b"property float alpha"))
        .count();
    assert_eq!(with_alpha, 1, "the vertex-alpha quad's PLY");
    for integrator in ["path", "whitted"] {
        let render = |scene: &Path, out: &str| render_small(&dir, integrator, scene, out);
        let a = render(&example, "gltf.ppm");
        let b = render(&yaml, "native.ppm");
        assert!(
            a == b,
            "{integrator}: the converted scene renders differently"
        );
    }
}

/// The normal-map example (normal maps on given and computed tangents, a tiling texture
/// transform) and the tinted-tiles example (a turned texture transform, COLOR_0 times a base
/// colour texture and a factor) convert (`normal_map:`, `transform:`, `product:`, PLY tangents)
/// and render the same 8-bit image in both integrators (the camera looks down at an angle: see
/// the coverage test above for why not the same floats).
#[test]
fn convert_writes_normal_maps_texture_transforms_and_products() {
    let dir = fresh_dir("convert-maps");
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    for (name, written) in [
        (
            "gltf-normal-map",
            &["normal_map: { image: ", "transform: [ {"][..],
        ),
        (
            "gltf-tinted-tiles",
            &[
                "normal_map: { image: ",
                "transform: [ {",
                "product: [{ vertex_colors: {} }",
            ][..],
        ),
    ] {
        let example = scenes.join(format!("{name}.gltf"));
        let yaml = dir.join(format!("{name}.yaml"));
        let text = convert(&example, &yaml);
        for w in written {
            assert!(text.contains(w), "{name}: `{w}` not in {text}");
        }
        let tangents = std::fs::read_dir(dir.join(format!("{name}_files")))
            .unwrap()
            .map(|e| std::fs::read(e.unwrap().path()).unwrap())
            .filter(|b| b.windows(17).any(|w| w == b"property float tx"))
            .count();
        assert!(tangents >= 1, "{name}: no PLY file has tangents");
        for integrator in ["path", "whitted"] {
            let render = |scene: &Path, out: &str| render_small(&dir, integrator, scene, out);
            let a = render(&example, &format!("{name}-gltf.ppm"));
            let b = render(&yaml, &format!("{name}-native.ppm"));
            assert!(
                a == b,
                "{name}, {integrator}: the converted scene renders differently"
            );
        }
    }
}

/// What the native format cannot say (a degenerate KHR_texture_transform: a zero scale, which
/// no native transform inverts) is refused with the material's JSON path and exit status 2,
/// and nothing is written; standard output is refused too.
#[test]
fn convert_refuses_a_degenerate_texture_transform_and_writes_nothing() {
    let dir = fresh_dir("convert-refused");
    let yaml = dir.join("bumpy.yaml");
    let mapped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/gltf-normal-map.gltf");
    let text = std::fs::read_to_string(mapped).unwrap();
    let degenerate = text.replacen(
        "\"scale\": [\n       4,\n       4\n      ]",
        "\"scale\": [0, 0]",
        1,
    );
    assert_ne!(degenerate, text, "the example changed: update this test");
    let model = dir.join("flat.gltf");
    std::fs::write(&model, degenerate).unwrap();
    let o = Command::new(LUCENT)
        .arg("convert")
        .arg(&model)
        .arg("-o")
        .arg(&yaml)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("materials[0]") && stderr.contains("degenerate texture transform"),
        "{stderr}"
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n != "flat.gltf")
        .collect();
    assert!(left.is_empty(), "{left:?}");
    let o = Command::new(LUCENT)
        .arg("convert")
        .arg(example())
        .args(["-o", "-"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
