//! `lucent render` and `lucent convert` on Tachyon scene files (scenes/molecule.dat, VMD style).

use std::path::{Path, PathBuf};
use std::process::Command;

const LUCENT: &str = env!("CARGO_BIN_EXE_lucent");

fn molecule() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/molecule.dat")
}

fn fresh_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("lucent-cli-tachyon-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn render_writes_the_molecule_at_its_resolution() {
    let dir = fresh_dir("render");
    let out = dir.join("molecule.ppm");
    let o = Command::new(LUCENT)
        .arg("render")
        .arg(molecule())
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let data = std::fs::read(&out).unwrap();
    assert!(data.starts_with(b"P6\n256 192\n255\n"), "{:?}", &data[..16]);
    // Something is drawn: the atoms are lit by the two directional lights.
    assert!(data[15..].iter().any(|&b| b > 100));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn convert_writes_every_atom_and_bond_as_native_yaml() {
    let dir = fresh_dir("convert");
    let out = dir.join("molecule.yaml");
    let o = Command::new(LUCENT)
        .arg("convert")
        .arg(molecule())
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let yaml = std::fs::read_to_string(&out).unwrap();
    assert_eq!(yaml.matches("sphere:").count(), 12, "{yaml}");
    assert_eq!(yaml.matches("cylinder:").count(), 12, "{yaml}");
    assert!(yaml.contains("width: 256, height: 192"), "{yaml}");
    assert!(yaml.contains("- directional:"), "{yaml}");
    // The converted scene renders.
    let png = dir.join("converted.png");
    let o = Command::new(LUCENT)
        .arg("render")
        .arg(&out)
        .arg("-o")
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_file_is_refused_with_its_line_and_column_and_exit_code_2() {
    let dir = fresh_dir("bad");
    let scene = dir.join("bad.dat");
    std::fs::write(
        &scene,
        "BEGIN_SCENE\nRESOLUTION 8 8\nSphere Center 0 0 zero Rad 1 red\nEND_SCENE\n",
    )
    .unwrap();
    let o = Command::new(LUCENT)
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(dir.join("out.png"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("bad.dat:3:19: expected a number (CENTER), found 'zero'"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
