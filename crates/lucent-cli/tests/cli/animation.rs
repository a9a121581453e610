//! `lucent render --frames` / `--frame`: the output pattern's #'s become the zero-padded frame
//! number, a pattern without #'s is refused for several frames, and each frame of a run is the
//! same file as that frame rendered alone.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const LUCENT: &str = env!("CARGO_BIN_EXE_lucent");

const SCENE: &str = "\
animation: { fps: 2 }
camera: { position: { keyframes: [[0, [0, -6, 1]], [2, [6, 0, 1]]], interpolation: smooth }, look_at: [0, 0, 0] }
image: { width: 16, height: 12 }
lights: [{ point: { position: [3, -3, 5] } }]
objects:
  - sphere: { radius: 1 }
    transform: [{ translate: { keyframes: [[0, [0, 0, 0]], [2, [0, 0, 1]]] } }]
";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "lucent-cli-animation-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("scene.yaml"), SCENE).unwrap();
    dir
}

fn lucent(dir: &PathBuf, args: &[&str]) -> Output {
    Command::new(LUCENT)
        .current_dir(dir)
        .args(["render", "scene.yaml", "-q"])
        .args(args)
        .output()
        .unwrap()
}

fn files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir.join("out"))
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn frames_fill_the_pattern_and_match_single_frames() {
    let dir = scratch("pattern");
    std::fs::create_dir_all(dir.join("out")).unwrap();
    let run = lucent(&dir, &["--frames", "1..7:3", "-o", "out/frame_###.png"]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(
        files(&dir),
        ["frame_001.png", "frame_004.png", "frame_007.png"]
    );
    let alone = lucent(&dir, &["--frame", "4", "-o", "alone.png"]);
    assert!(
        alone.status.success(),
        "{}",
        String::from_utf8_lossy(&alone.stderr)
    );
    let from_run = std::fs::read(dir.join("out/frame_004.png")).unwrap();
    assert_eq!(from_run, std::fs::read(dir.join("alone.png")).unwrap());
    assert_ne!(
        from_run,
        std::fs::read(dir.join("out/frame_001.png")).unwrap()
    );
    // Frame numbers wider than the #'s keep all their digits.
    let wide = lucent(&dir, &["--frame", "1234", "-o", "out/f#.png"]);
    assert!(wide.status.success());
    assert!(dir.join("out/f1234.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn several_frames_need_hashes_in_the_output_name() {
    let dir = scratch("nohash");
    let run = lucent(&dir, &["--frames", "0..2", "-o", "out.png"]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("#'s") && stderr.contains("3 frames"),
        "{stderr}"
    );
    assert!(!dir.join("out.png").exists());
    // One frame may be written to a plain name.
    let one = lucent(&dir, &["--frames", "2..2", "-o", "out.png"]);
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    assert!(dir.join("out.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_frame_ranges_are_usage_errors() {
    let dir = scratch("ranges");
    for range in ["5..2", "0..4:0", "3", "a..b"] {
        let run = lucent(&dir, &["--frames", range, "-o", "f_#.png"]);
        assert_eq!(run.status.code(), Some(2), "{range}");
        assert!(!String::from_utf8_lossy(&run.stderr).is_empty());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pieces_of_different_frames_do_not_merge_and_checkpoints_take_one_frame() {
    let dir = scratch("pieces");
    // The left half of frame 1 and the right half of frame 2: the scene file is the same, the
    // pictures are not, so merge must refuse them (and accept the two halves of one frame).
    for (frame, region, name) in [
        ("1", "0,0,8,12", "left1.exr"),
        ("2", "8,0,16,12", "right2.exr"),
        ("1", "8,0,16,12", "right1.exr"),
    ] {
        let run = lucent(&dir, &["--frame", frame, "--region", region, "-o", name]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    let merge = |parts: &[&str]| {
        Command::new(LUCENT)
            .current_dir(&dir)
            .arg("merge")
            .args(parts)
            .args(["-o", "merged.png"])
            .output()
            .unwrap()
    };
    let mixed = merge(&["left1.exr", "right2.exr"]);
    assert_eq!(
        mixed.status.code(),
        Some(2),
        "frames 1 and 2 must not merge"
    );
    let same = merge(&["left1.exr", "right1.exr"]);
    assert!(
        same.status.success(),
        "{}",
        String::from_utf8_lossy(&same.stderr)
    );
    let alone = lucent(&dir, &["--frame", "1", "-o", "alone.png"]);
    assert!(alone.status.success());
    assert_eq!(
        std::fs::read(dir.join("merged.png")).unwrap(),
        std::fs::read(dir.join("alone.png")).unwrap(),
        "the halves of frame 1 merge to frame 1"
    );
    // One checkpoint holds one image: several frames with --checkpoint are refused.
    let run = lucent(
        &dir,
        &[
            "--frames",
            "0..2",
            "--checkpoint",
            "c.ckpt",
            "-o",
            "f_#.png",
        ],
    );
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("one frame"));
    let _ = std::fs::remove_dir_all(&dir);
}
