//! `lucent convert` and `lucent render` on a Mitsuba 3 XML scene (scenes/cornell-box.xml).

use std::path::{Path, PathBuf};
use std::process::Command;

const LUCENT: &str = env!("CARGO_BIN_EXE_lucent");

fn cornell_box() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell-box.xml")
}

fn fresh_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("lucent-cli-mitsuba-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn convert_writes_the_cornell_box_materials_and_shapes_as_native_yaml() {
    let dir = fresh_dir("convert");
    let out = dir.join("out.yaml");
    let o = Command::new(LUCENT)
        .arg("convert")
        .arg(cornell_box())
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let yaml = std::fs::read_to_string(&out).unwrap();
    for expected in [
        "integrator: path",
        "max_depth: 8",
        "spp: 64",
        "width: 256",
        "white: { two_sided: true, bsdf: { diffuse: { reflectance: [0.725, 0.71, 0.68] } } }",
        "red: { two_sided: true, bsdf: { diffuse: { reflectance: [0.63, 0.065, 0.05] } } }",
        "green: { two_sided: true, bsdf: { diffuse: { reflectance: [0.14, 0.45, 0.091] } } }",
        "emission: [17, 12, 4]",
    ] {
        assert!(yaml.contains(expected), "no '{expected}' in\n{yaml}");
    }
    assert_eq!(yaml.matches("- polygon:").count(), 6, "{yaml}");
    assert_eq!(yaml.matches("- box:").count(), 2, "{yaml}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_mitsuba_scene_fails_with_its_position() {
    let dir = fresh_dir("bad");
    let scene = dir.join("bad.xml");
    std::fs::write(
        &scene,
        "<scene version=\"3.0.0\">\n  <shape type=\"teapot\"/>\n</scene>\n",
    )
    .unwrap();
    let o = Command::new(LUCENT)
        .args(["render", "-o"])
        .arg(dir.join("x.png"))
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("bad.xml:2:3: unknown shape type 'teapot'"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
