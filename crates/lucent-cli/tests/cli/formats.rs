//! Format detection and the scene files of other tools at the command line: a PLY file renders
//! and converts; a file of no known format, or a broken one, fails with status 2 and a message.

use std::path::{Path, PathBuf};
use std::process::Command;

const LUCENT: &str = env!("CARGO_BIN_EXE_lucent");

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

fn fresh_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("lucent-cli-formats-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_ply_file_renders_and_converts_to_a_scene_that_renders() {
    let dir = fresh_dir("ply");
    let ply = scenes().join("models/color-torus.ply");
    let png = dir.join("torus.png");
    let o = Command::new(LUCENT)
        .args(["render", "--width", "32", "--height", "32", "-o"])
        .arg(&png)
        .arg(&ply)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));

    let yaml = dir.join("torus.yaml");
    let o = Command::new(LUCENT)
        .arg("convert")
        .arg(&ply)
        .arg("-o")
        .arg(&yaml)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&yaml).unwrap();
    assert!(text.contains("color-torus.ply"), "{text}");
    assert!(text.contains("vertex_colors"), "{text}");
    let o = Command::new(LUCENT)
        .args(["render", "--width", "16", "--height", "16", "-o"])
        .arg(dir.join("converted.png"))
        .arg(&yaml)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_and_broken_files_fail_with_status_2_and_write_nothing() {
    let dir = fresh_dir("bad");
    let unknown = dir.join("scene.txt");
    std::fs::write(&unknown, "hello\n").unwrap();
    let broken = dir.join("broken.ply");
    std::fs::write(
        &broken,
        "ply\nformat ascii 1.0\nelement vertex 1\nend_header\n",
    )
    .unwrap();
    for (file, expected) in [
        (
            &unknown,
            "unknown scene format: expected a scene file ending in one of",
        ),
        (&broken, "broken.ply: "),
    ] {
        let png = dir.join("x.png");
        let o = Command::new(LUCENT)
            .args(["render", "-o"])
            .arg(&png)
            .arg(file)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", file.display());
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.contains(expected), "{stderr}");
        assert!(!png.exists());
    }
    // The list names every format's endings.
    let o = Command::new(LUCENT)
        .arg("convert")
        .arg(&unknown)
        .args(["-o", "-"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    for ending in [".yaml", ".nff", ".xml", ".gltf", ".glb", ".dat", ".ply"] {
        assert!(stderr.contains(ending), "{ending} missing in {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
