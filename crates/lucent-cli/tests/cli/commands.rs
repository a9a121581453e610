//! The `lucent` command line, run as a process: outputs, exit statuses, error messages, statistics,
//! AOVs, gzip input, sizes, thread independence and tolerant parsing.

use std::collections::BTreeMap;
use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

use crate::temp_dir::TempDir;

const LUCENT: &str = env!("CARGO_BIN_EXE_lucent");

fn lucent<I, S>(cwd: &Path, args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    Command::new(LUCENT)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("running lucent")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_success(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: lucent failed with {:?}\nstderr:\n{}",
        o.status,
        stderr(o)
    );
}

/// Names of the entries of a directory, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Width and height from a PNG's signature and IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let data = std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    assert!(data.len() > 33, "{} is too short for a PNG", path.display());
    assert_eq!(
        &data[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} has no PNG signature",
        path.display()
    );
    assert_eq!(
        &data[12..16],
        b"IHDR",
        "{}: first chunk is not IHDR",
        path.display()
    );
    let be = |i: usize| u32::from_be_bytes(data[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// A valid view, 7 lines: objects start on line 8.
const VIEW: &str = "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 32 24\n";

/// One sphere of radius 1 at the origin, 5 in front of the camera; 33 x 33 so the centre pixel's
/// ray is the viewing axis.
const SPHERE: &str = "b 0.1 0.2 0.3\nv\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 30\nhither 1\nresolution 33 33\nl 4 4 10\nf 0.2 0.4 0.6 0.7 0 1 0 1\ns 0 0 0 1\n";

// ---- (a) no scene: the demo ----

#[test]
fn render_without_a_scene_writes_the_demo_to_lucent_png() {
    let dir = TempDir::new("demo");
    let out = lucent(dir.path(), ["render"]);
    assert_success(&out, "lucent render");
    let png = dir.path().join("lucent.png");
    assert_eq!(png_size(&png), (640, 400), "the demo's resolution");
    assert_eq!(
        listing(dir.path()),
        ["lucent.png"],
        "nothing else, no temporary left behind"
    );
    assert!(!stderr(&out).contains("error"), "{}", stderr(&out));
}

// ---- (b) bad input: status 2, one error naming the file (and line), no output ----

/// Runs `lucent render <scene> <extra args>` with every output pointed into an empty directory and
/// checks the failure: status 2, exactly one error, naming `file` (and `file:line:` when `line` is
/// given), no panic, nothing written.
fn check_rejected(
    case: &str,
    dir: &TempDir,
    scene: &Path,
    extra: &[&str],
    file: &str,
    line: Option<usize>,
    message: &str,
) {
    let out_dir = dir.sub(&format!("out-{case}"));
    let image = out_dir.join("image.png");
    let stats = out_dir.join("stats.json");
    let mut args: Vec<&OsStr> = vec![OsStr::new("render"), scene.as_os_str()];
    let has_output = extra.contains(&"-o");
    if !has_output {
        args.extend([OsStr::new("-o"), image.as_os_str()]);
    }
    args.extend([OsStr::new("--stats-json"), stats.as_os_str()]);
    if !extra.contains(&"--aov") {
        args.extend([OsStr::new("--aov"), OsStr::new("depth,id")]);
    }
    args.extend(extra.iter().map(OsStr::new));
    let out = lucent(&out_dir, &args);
    let err = stderr(&out);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{case}: expected exit status 2, got {:?}\nstderr:\n{err}",
        out.status
    );
    let errors = err.lines().filter(|l| l.starts_with("error")).count();
    assert_eq!(errors, 1, "{case}: expected one error line\nstderr:\n{err}");
    assert!(!err.contains("panicked"), "{case}: panic\n{err}");
    assert!(
        err.contains(file),
        "{case}: the error does not name {file}\nstderr:\n{err}"
    );
    if let Some(line) = line {
        assert!(
            err.contains(&format!("{file}:{line}:")),
            "{case}: the error does not give {file}:{line}:\nstderr:\n{err}"
        );
    }
    assert!(
        err.to_lowercase().contains(&message.to_lowercase()),
        "{case}: expected '{message}' in the error\nstderr:\n{err}"
    );
    assert_eq!(
        listing(&out_dir),
        Vec::<String>::new(),
        "{case}: the failed run left files behind"
    );
}

#[test]
fn bad_scenes_exit_2_with_one_error_naming_file_and_line() {
    let dir = TempDir::new("bad-scenes");
    let light_and_sphere = "l 1 1 1\ns 0 0 0 1\n";
    let view_with = |from: &str, up: &str, angle: &str, resolution: &str| {
        format!("v\nfrom {from}\nat 0 0 0\nup {up}\nangle {angle}\nhither 1\nresolution {resolution}\n{light_and_sphere}")
    };
    // (case, text, line, part of the message)
    let cases: Vec<(&str, Vec<u8>, Option<usize>, &str)> = vec![
        (
            "unknown-entity",
            format!("{VIEW}x 1 2 3\n").into(),
            Some(8),
            "unknown entity",
        ),
        (
            "non-numeric",
            format!("{VIEW}s 0 0 zero 1\n").into(),
            Some(8),
            "expected a number",
        ),
        (
            "nan",
            format!("{VIEW}s 0 0 nan 1\n").into(),
            Some(8),
            "finite",
        ),
        (
            "nan-capitalised",
            format!("{VIEW}l NaN 1 1\ns 0 0 0 1\n").into(),
            Some(8),
            "finite",
        ),
        (
            "overflow",
            format!("{VIEW}s 0 0 0 1e39\n").into(),
            Some(8),
            "finite",
        ),
        (
            "infinite",
            format!("{VIEW}l 1 1 1\ns 0 0 0 inf\n").into(),
            Some(9),
            "finite",
        ),
        (
            "too-few-vertices-declared",
            format!("{VIEW}p 2\n0 0 0\n1 0 0\n").into(),
            Some(8),
            "at least 3 vertices",
        ),
        (
            "fewer-vertices-than-declared",
            format!("{VIEW}p 4\n0 0 0\n1 0 0\n1 1 0\ns 0 0 0 1\n").into(),
            Some(12),
            "vertex 4 of 4",
        ),
        (
            "more-vertices-than-declared",
            format!("{VIEW}p 3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n").into(),
            Some(12),
            "unknown entity",
        ),
        (
            "vertex-count-not-a-number",
            format!("{VIEW}p three\n").into(),
            Some(8),
            "whole number",
        ),
        // No final newline: the end of the file is on line 11, after "1 1".
        (
            "truncated-vertex",
            format!("{VIEW}p 3\n0 0 0\n1 0 0\n1 1").into(),
            Some(11),
            "end of the file",
        ),
        (
            "up-parallel",
            view_with("0 0 5", "0 0 1", "45", "32 24").into(),
            Some(1),
            "parallel",
        ),
        (
            "eye-equals-at",
            view_with("0 0 0", "0 1 0", "45", "32 24").into(),
            Some(1),
            "equals the look-at point",
        ),
        (
            "zero-up",
            view_with("0 0 5", "0 0 0", "45", "32 24").into(),
            Some(1),
            "up vector",
        ),
        (
            "angle-out-of-range",
            view_with("0 0 5", "0 1 0", "200", "32 24").into(),
            Some(5),
            "angle",
        ),
        (
            "resolution-zero",
            view_with("0 0 5", "0 1 0", "45", "0 24").into(),
            Some(7),
            "width",
        ),
        (
            "resolution-absurd",
            view_with("0 0 5", "0 1 0", "45", "100000 24").into(),
            Some(7),
            "width",
        ),
        (
            "resolution-too-many-pixels",
            view_with("0 0 5", "0 1 0", "45", "60000 60000").into(),
            Some(7),
            "too large",
        ),
        (
            "resolution-negative",
            view_with("0 0 5", "0 1 0", "45", "-32 24").into(),
            Some(7),
            "whole number",
        ),
        (
            "incomplete-view",
            format!("v\nfrom 0 0 5\nat 0 0 0\nangle 45\nresolution 32 24\n{light_and_sphere}")
                .into(),
            Some(6),
            "incomplete view",
        ),
        ("missing-view", light_and_sphere.into(), None, "no view"),
        ("empty", Vec::new(), None, "empty"),
        (
            "only-comments",
            b"# nothing here\n\n   # really\n".to_vec(),
            None,
            "empty",
        ),
        (
            "binary",
            b"v\x00\x01\x02\x03\xff\xfe binary".to_vec(),
            None,
            "not a text file",
        ),
        (
            "invalid-utf8",
            b"v\nfrom 0 0 5 \xff\xfe\n".to_vec(),
            None,
            "not a text file",
        ),
    ];
    for (case, text, line, message) in cases {
        let file = format!("{case}.nff");
        let scene = dir.write(&file, &text);
        check_rejected(case, &dir, &scene, &[], &file, line, message);
    }
}

#[test]
fn missing_files_bad_names_and_bad_options_exit_2() {
    let dir = TempDir::new("bad-files");
    let good = dir.write("good.nff", format!("{VIEW}l 1 1 1\ns 0 0 0 1\n"));
    check_rejected(
        "nonexistent",
        &dir,
        &dir.path().join("missing.nff"),
        &[],
        "missing.nff",
        None,
        "no such file",
    );
    let txt = dir.write("scene.txt", format!("{VIEW}l 1 1 1\ns 0 0 0 1\n"));
    check_rejected(
        "scene-extension",
        &dir,
        &txt,
        &[],
        "scene.txt",
        None,
        "unknown scene format",
    );
    let gz = dir.write(
        "corrupt.nff.gz",
        b"\x1f\x8b\x08\x00garbage, not deflate data at all",
    );
    check_rejected(
        "corrupt-gzip",
        &dir,
        &gz,
        &[],
        "corrupt.nff.gz",
        None,
        "corrupt",
    );
    let bad_out = dir.path().join("out-output-extension").join("image.jpg");
    check_rejected(
        "output-extension",
        &dir,
        &good,
        &["-o", bad_out.to_str().unwrap()],
        "image.jpg",
        None,
        "unsupported output format",
    );
    // Outputs that cannot be written are refused before the scene is read (status 2 at once,
    // not after a render): a missing directory for the image, for the statistics, for the
    // checkpoint.
    let missing_dir = dir
        .path()
        .join("out-missing-dir")
        .join("no such dir")
        .join("x.png");
    check_rejected(
        "missing-dir",
        &dir,
        &good,
        &["-o", missing_dir.to_str().unwrap()],
        "no such dir",
        None,
        "cannot be written",
    );
    let missing_checkpoint = dir.path().join("nowhere").join("run.ckpt");
    check_rejected(
        "missing-checkpoint-dir",
        &dir,
        &good,
        &["--checkpoint", missing_checkpoint.to_str().unwrap()],
        "checkpoint",
        None,
        "cannot be written",
    );
    check_rejected(
        "width-zero",
        &dir,
        &good,
        &["--width", "0"],
        "--width",
        None,
        "invalid value",
    );
    check_rejected(
        "width-absurd",
        &dir,
        &good,
        &["--width", "100000"],
        "--width",
        None,
        "invalid value",
    );
    check_rejected(
        "too-many-pixels",
        &dir,
        &good,
        &["--width", "65536", "--height", "65536"],
        "65536",
        None,
        "too many pixels",
    );
    check_rejected(
        "bad-aov",
        &dir,
        &good,
        &["--aov", "depth,colour"],
        "colour",
        None,
        "unknown AOV",
    );
}

#[test]
fn an_unwritable_statistics_file_is_refused_before_the_render() {
    let dir = TempDir::new("stats-unwritable");
    let stats = dir.path().join("nowhere").join("stats.json");
    let image = dir.path().join("image.png");
    let out = lucent(
        dir.path(),
        [
            "render".as_ref(),
            "-o".as_ref(),
            image.as_os_str(),
            "--stats-json".as_ref(),
            stats.as_os_str(),
        ],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--stats-json") && err.contains("cannot be written"),
        "{err}"
    );
    assert!(!image.exists(), "the image was rendered before the check");
}

#[test]
fn a_failed_write_leaves_no_temporary_file() {
    // The output name is taken by a directory: refused before the render (status 2), and no
    // file is left behind. (A write that fails after the render removes its temporary file:
    // `io::write_atomically`'s own test.)
    let dir = TempDir::new("write-fails");
    let out_dir = dir.sub("out");
    std::fs::create_dir_all(out_dir.join("taken.png")).unwrap();
    let out = lucent(&out_dir, ["render", "--width", "32", "-o", "taken.png"]);
    let err = stderr(&out);
    assert_eq!(
        out.status.code(),
        Some(2),
        "writing over a directory\n{err}"
    );
    assert!(err.contains("is a directory"), "{err}");
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error")).count(),
        1,
        "{err}"
    );
    assert!(err.contains("taken.png"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        listing(&out_dir),
        ["taken.png"],
        "a temporary file was left behind"
    );
    assert_eq!(listing(&out_dir.join("taken.png")), Vec::<String>::new());
}

// ---- (c) statistics ----

/// Parses a flat JSON object of numbers: `{ "key": number, ... }`.
fn parse_flat_json(text: &str) -> BTreeMap<String, f64> {
    let t = text.trim();
    assert!(
        t.starts_with('{') && t.ends_with('}'),
        "not a JSON object: {text}"
    );
    let inner = &t[1..t.len() - 1];
    assert!(!inner.contains(['{', '}', '[', ']']), "not flat: {text}");
    let mut map = BTreeMap::new();
    for entry in inner.split(',') {
        let (key, value) = entry
            .split_once(':')
            .unwrap_or_else(|| panic!("bad entry {entry:?} in {text}"));
        let key = key.trim();
        assert!(
            key.len() >= 2 && key.starts_with('"') && key.ends_with('"'),
            "unquoted key {key:?}"
        );
        let key = &key[1..key.len() - 1];
        let value: f64 = value
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{key}: {value:?} is not a number"));
        assert!(
            map.insert(key.to_string(), value).is_none(),
            "duplicate key {key}"
        );
    }
    map
}

#[test]
fn stats_json_is_flat_with_exact_counts_for_known_geometry() {
    let dir = TempDir::new("stats");
    // A floor quad much larger than the view, straight below the camera, lit from above: every eye
    // ray hits it, and every hit casts one shadow ray, which nothing blocks.
    let scene = dir.write(
        "floor.nff",
        "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 64 64\nl 0 0 10\nf 1 1 1 1 0 1 0 1\np 4\n-10 -10 0\n10 -10 0\n10 10 0\n-10 10 0\n",
    );
    for (spp, threads) in [(1u64, 2u64), (3, 1)] {
        let json_path = dir.path().join(format!("stats-{spp}.json"));
        let out = lucent(
            dir.path(),
            [
                "render".as_ref(),
                scene.as_os_str(),
                "-o".as_ref(),
                dir.path().join(format!("floor-{spp}.png")).as_os_str(),
                "--width".as_ref(),
                "40".as_ref(),
                "--height".as_ref(),
                "30".as_ref(),
                "--spp".as_ref(),
                OsStr::new(&spp.to_string()),
                "--threads".as_ref(),
                OsStr::new(&threads.to_string()),
                "--stats-json".as_ref(),
                json_path.as_os_str(),
            ],
        );
        assert_success(&out, "stats run");
        let stats = parse_flat_json(&std::fs::read_to_string(&json_path).unwrap());
        for key in [
            "eye_rays",
            "eye_hits",
            "reflection_rays",
            "refraction_rays",
            "shadow_rays",
            "intersection_tests",
            "primitives",
            "bvh_nodes",
            "threads",
            "width",
            "height",
            "parse_seconds",
            "build_seconds",
            "render_seconds",
        ] {
            assert!(stats.contains_key(key), "{key} missing from {stats:?}");
        }
        let get = |k: &str| stats[k];
        let pixels = 40.0 * 30.0;
        assert_eq!(get("width"), 40.0);
        assert_eq!(get("height"), 30.0);
        assert_eq!(
            get("eye_rays"),
            pixels * spp as f64,
            "one eye ray per sample"
        );
        assert_eq!(get("eye_hits"), get("eye_rays"), "the floor fills the view");
        assert_eq!(
            get("shadow_rays"),
            get("eye_hits"),
            "one light, every hit faces it"
        );
        assert_eq!(get("reflection_rays"), 0.0);
        assert_eq!(get("refraction_rays"), 0.0);
        assert_eq!(get("primitives"), 1.0);
        assert!(get("bvh_nodes") >= 1.0);
        assert_eq!(get("threads"), threads as f64);
        assert!(
            get("intersection_tests") >= get("eye_rays"),
            "every eye ray tests the floor"
        );
        for k in ["parse_seconds", "build_seconds", "render_seconds"] {
            assert!(get(k) >= 0.0 && get(k) < 600.0, "{k} = {}", get(k));
        }
        for (k, v) in &stats {
            if !k.ends_with("_seconds") {
                assert!(*v >= 0.0 && v.fract() == 0.0, "{k} = {v} is not a count");
            }
        }
    }
    assert!(
        !listing(dir.path())
            .iter()
            .any(|n| n.ends_with(".tmp") || n.starts_with('.')),
        "{:?}",
        listing(dir.path())
    );
}

#[test]
fn stats_json_counts_secondary_rays_in_the_demo() {
    let dir = TempDir::new("stats-demo");
    let out = lucent(
        dir.path(),
        [
            "render",
            "--width",
            "64",
            "--stats-json",
            "s.json",
            "-o",
            "d.png",
        ],
    );
    assert_success(&out, "demo stats");
    let stats = parse_flat_json(&std::fs::read_to_string(dir.path().join("s.json")).unwrap());
    assert_eq!((stats["width"], stats["height"]), (64.0, 40.0));
    // The demo asks for 4 samples per pixel.
    assert_eq!(stats["eye_rays"], 64.0 * 40.0 * 4.0);
    assert!(
        stats["eye_hits"] > 0.0 && stats["eye_hits"] < stats["eye_rays"],
        "the demo shows floor and sky"
    );
    assert!(
        stats["reflection_rays"] > 0.0
            && stats["refraction_rays"] > 0.0
            && stats["shadow_rays"] > 0.0,
        "{stats:?}"
    );
}

/// Reads a binary PPM (P6, maxval 255): width, height and RGB bytes.
fn read_ppm(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let data = std::fs::read(path).unwrap();
    let mut fields = Vec::new();
    let mut i = 0;
    while fields.len() < 4 {
        while data[i].is_ascii_whitespace() {
            i += 1;
        }
        let start = i;
        while !data[i].is_ascii_whitespace() {
            i += 1;
        }
        fields.push(String::from_utf8(data[start..i].to_vec()).unwrap());
    }
    assert_eq!(
        (fields[0].as_str(), fields[3].as_str()),
        ("P6", "255"),
        "{}",
        path.display()
    );
    let (w, h): (u32, u32) = (fields[1].parse().unwrap(), fields[2].parse().unwrap());
    let pixels: Vec<[u8; 3]> = data[i + 1..]
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    assert_eq!(pixels.len(), (w * h) as usize, "{}", path.display());
    (w, h, pixels)
}

#[test]
fn a_scene_with_only_a_view_renders_the_background() {
    let dir = TempDir::new("empty-scene");
    let scene = dir.write(
        "view.nff",
        "b 0.5 0.25 1\nv\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 8 6\n",
    );
    let out = lucent(
        dir.path(),
        [
            "render".as_ref(),
            scene.as_os_str(),
            "-o".as_ref(),
            "bg.ppm".as_ref(),
            "--stats-json".as_ref(),
            "s.json".as_ref(),
        ],
    );
    assert_success(&out, "view only");
    let (w, h, pixels) = read_ppm(&dir.path().join("bg.ppm"));
    assert_eq!((w, h), (8, 6));
    assert!(pixels.iter().all(|&p| p == [128, 64, 255]), "{pixels:?}");
    let stats = parse_flat_json(&std::fs::read_to_string(dir.path().join("s.json")).unwrap());
    assert_eq!(
        (stats["eye_rays"], stats["eye_hits"], stats["primitives"]),
        (48.0, 0.0, 0.0)
    );
}

// ---- (d) AOVs ----

/// Reads an EXR's first layer: size and channels by name.
fn read_exr(path: &Path) -> (usize, usize, BTreeMap<String, Vec<f32>>) {
    let image = exr::prelude::read_first_flat_layer_from_file(path)
        .unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    let layer = image.layer_data;
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            (
                c.name.to_string(),
                c.sample_data.values_as_f32().collect::<Vec<f32>>(),
            )
        })
        .collect();
    (layer.size.width(), layer.size.height(), channels)
}

fn single_channel(path: &Path) -> Vec<f32> {
    let (w, h, channels) = read_exr(path);
    assert_eq!((w, h), (33, 33), "{}", path.display());
    assert_eq!(
        channels.len(),
        1,
        "{}: one channel expected, found {:?}",
        path.display(),
        channels.keys().collect::<Vec<_>>()
    );
    channels.into_values().next().unwrap()
}

fn rgb_channels(path: &Path) -> Vec<[f32; 3]> {
    let (w, h, channels) = read_exr(path);
    assert_eq!((w, h), (33, 33), "{}", path.display());
    let get = |n: &str| {
        channels.get(n).unwrap_or_else(|| {
            panic!(
                "{}: no {n} channel in {:?}",
                path.display(),
                channels.keys().collect::<Vec<_>>()
            )
        })
    };
    let (r, g, b) = (get("R"), get("G"), get("B"));
    (0..r.len()).map(|i| [r[i], g[i], b[i]]).collect()
}

#[test]
fn aovs_are_written_next_to_the_output_and_hold_the_first_hit() {
    let dir = TempDir::new("aov");
    let scene = dir.write("sphere.nff", SPHERE);
    let out_dir = dir.sub("out");
    let out = lucent(
        dir.path(),
        [
            "render".as_ref(),
            scene.as_os_str(),
            "-o".as_ref(),
            out_dir.join("img.png").as_os_str(),
            "--aov".as_ref(),
            "depth,normal,albedo,id".as_ref(),
        ],
    );
    assert_success(&out, "aov run");
    assert_eq!(
        listing(&out_dir),
        [
            "img.albedo.exr",
            "img.depth.exr",
            "img.id.exr",
            "img.normal.exr",
            "img.png"
        ]
    );
    assert_eq!(png_size(&out_dir.join("img.png")), (33, 33));

    let depth = single_channel(&out_dir.join("img.depth.exr"));
    let id = single_channel(&out_dir.join("img.id.exr"));
    let normal = rgb_channels(&out_dir.join("img.normal.exr"));
    let albedo = rgb_channels(&out_dir.join("img.albedo.exr"));
    let centre = 16 * 33 + 16;
    let corner = 0;

    assert!(
        (depth[centre] - 4.0).abs() < 1e-4,
        "centre depth {} (distance along the unit ray to the sphere)",
        depth[centre]
    );
    assert!(
        depth[corner].is_infinite() && depth[corner] > 0.0,
        "background depth {}",
        depth[corner]
    );
    assert_eq!(id[centre], 0.0, "the sphere is primitive 0");
    assert_eq!(id[corner], -1.0, "background id");
    let n = normal[centre];
    let length = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    assert!((length - 1.0).abs() < 1e-4, "normal length {length}");
    assert!(
        n[0].abs() < 1e-3 && n[1].abs() < 1e-3 && (n[2] - 1.0).abs() < 1e-3,
        "centre normal {n:?}, expected (0, 0, 1) toward the camera"
    );
    let a = albedo[centre];
    assert!(
        (a[0] - 0.2).abs() < 1e-6 && (a[1] - 0.4).abs() < 1e-6 && (a[2] - 0.6).abs() < 1e-6,
        "albedo {a:?}, expected the fill colour"
    );

    // Every pixel against the analytic sphere: the camera's pixel-centre ray (NFF angle 30 between
    // the outer pixel centres of 33), hit at t = b - sqrt(b^2 - c).
    let half_width = (15f64).to_radians().tan() * 33.0 / 32.0;
    let (mut hits, mut silhouette_mismatch) = (0, 0);
    for y in 0..33 {
        for x in 0..33 {
            let i = y * 33 + x;
            let sx = (2.0 * (x as f64 + 0.5) / 33.0 - 1.0) * half_width;
            let sy = (1.0 - 2.0 * (y as f64 + 0.5) / 33.0) * half_width;
            let l = (sx * sx + sy * sy + 1.0).sqrt();
            let d = [sx / l, sy / l, -1.0 / l];
            let b = -5.0 * d[2]; // -(origin . d) with origin (0, 0, 5)
            let disc = b * b - 24.0; // c = |origin|^2 - 1 = 24
            let analytic_hit = disc > 0.0;
            let rendered_hit = id[i] == 0.0;
            assert!(id[i] == 0.0 || id[i] == -1.0, "pixel {x},{y}: id {}", id[i]);
            assert_eq!(
                depth[i].is_finite(),
                rendered_hit,
                "pixel {x},{y}: depth {} with id {}",
                depth[i],
                id[i]
            );
            if analytic_hit != rendered_hit {
                assert!(
                    disc.abs() < 0.05,
                    "pixel {x},{y}: hit {rendered_hit}, analytic {analytic_hit} (b^2 - c = {disc})"
                );
                silhouette_mismatch += 1;
                continue;
            }
            if !rendered_hit {
                continue;
            }
            hits += 1;
            let t = b - disc.sqrt();
            assert!(
                (depth[i] as f64 - t).abs() < 1e-4,
                "pixel {x},{y}: depth {} vs {t}",
                depth[i]
            );
            let p = [d[0] * t, d[1] * t, 5.0 + d[2] * t];
            let nn = normal[i];
            for c in 0..3 {
                assert!(
                    (nn[c] as f64 - p[c]).abs() < 1e-3,
                    "pixel {x},{y}: normal {nn:?} vs {p:?}"
                );
            }
            assert_eq!(albedo[i], a, "pixel {x},{y}: albedo");
        }
    }
    assert!(hits > 300, "{hits} sphere pixels");
    assert!(
        silhouette_mismatch <= 4,
        "{silhouette_mismatch} silhouette pixels disagree"
    );
}

// ---- (e) gzip ----

#[test]
fn gzipped_scenes_render_like_plain_ones() {
    use std::io::Write;
    let dir = TempDir::new("gzip");
    let text = format!("{VIEW}b 0.2 0.3 0.4\nl 2 3 8\nf 0.9 0.5 0.2 0.8 0.2 20 0 1\ns 0 0 0 1\np 3\n-2 -2 -1\n2 -2 -1\n0 2 -1\n");
    let plain = dir.write("scene.nff", &text);
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    encoder.write_all(text.as_bytes()).unwrap();
    let gz = dir.write("scene.nff.gz", encoder.finish().unwrap());
    let upper = dir.write("SCENE.NFF.GZ", std::fs::read(&gz).unwrap());
    let a = lucent(
        dir.path(),
        [
            "render".as_ref(),
            plain.as_os_str(),
            "-o".as_ref(),
            "plain.png".as_ref(),
        ],
    );
    assert_success(&a, "plain");
    let b = lucent(
        dir.path(),
        [
            "render".as_ref(),
            gz.as_os_str(),
            "-o".as_ref(),
            "gz.png".as_ref(),
        ],
    );
    assert_success(&b, ".nff.gz");
    let c = lucent(
        dir.path(),
        [
            "render".as_ref(),
            upper.as_os_str(),
            "-o".as_ref(),
            "upper.png".as_ref(),
        ],
    );
    assert_success(&c, ".NFF.GZ");
    let plain_png = std::fs::read(dir.path().join("plain.png")).unwrap();
    assert_eq!(png_size(&dir.path().join("plain.png")), (32, 24));
    assert!(
        plain_png == std::fs::read(dir.path().join("gz.png")).unwrap(),
        "gzip input renders differently"
    );
    assert!(
        plain_png == std::fs::read(dir.path().join("upper.png")).unwrap(),
        "upper-case name renders differently"
    );
}

// ---- (f) one side given keeps the aspect ratio ----

#[test]
fn one_dimension_keeps_the_aspect_ratio() {
    let dir = TempDir::new("aspect");
    let square = dir.write("square.nff", SPHERE);
    let cases: [(&[&str], (u32, u32)); 5] = [
        // The demo is 640 x 400: the other side is rounded to the nearest pixel.
        (&["--width", "100"], (100, 63)),
        (&["--height", "60"], (96, 60)),
        (&["--width", "101"], (101, 63)),
        (&["--width", "100", "--height", "50"], (100, 50)),
        (&["--width", "1"], (1, 1)),
    ];
    for (i, (args, size)) in cases.iter().enumerate() {
        let name = format!("demo-{i}.png");
        let mut all = vec!["render", "-o", &name];
        all.extend_from_slice(args);
        let out = lucent(dir.path(), &all);
        assert_success(&out, &format!("{args:?}"));
        assert_eq!(
            png_size(&dir.path().join(&name)),
            *size,
            "demo (640 x 400) with {args:?}"
        );
    }
    let out = lucent(
        dir.path(),
        [
            "render".as_ref(),
            square.as_os_str(),
            "--width".as_ref(),
            "100".as_ref(),
            "-o".as_ref(),
            "sq.png".as_ref(),
        ],
    );
    assert_success(&out, "square --width 100");
    assert_eq!(
        png_size(&dir.path().join("sq.png")),
        (100, 100),
        "a square scene stays square"
    );
}

// ---- (g) thread count does not change the image ----

#[test]
fn one_and_two_threads_give_byte_identical_pngs() {
    let dir = TempDir::new("threads");
    for spp in ["1", "3"] {
        let mut images = Vec::new();
        for threads in ["1", "2"] {
            let name = format!("t{threads}-s{spp}.png");
            let out = lucent(
                dir.path(),
                [
                    "render",
                    "--width",
                    "160",
                    "--spp",
                    spp,
                    "--threads",
                    threads,
                    "-o",
                    &name,
                ],
            );
            assert_success(&out, &name);
            images.push(std::fs::read(dir.path().join(&name)).unwrap());
        }
        assert!(
            images[0] == images[1],
            "spp {spp}: --threads 1 and --threads 2 differ"
        );
        assert_eq!(
            png_size(&dir.path().join(format!("t1-s{spp}.png"))),
            (160, 100)
        );
    }
}

// ---- (h) tolerant parsing ----

#[test]
fn crlf_comments_and_blank_lines_parse_like_plain_text() {
    let dir = TempDir::new("crlf");
    let clean = format!("{VIEW}b 0.2 0.3 0.4\nl 2 3 8\nf 0.9 0.5 0.2 0.8 0.2 20 0 1\ns 0 0 0 1\np 3\n-2 -2 -1\n2 -2 -1\n0 2 -1\n");
    let commented = format!(
        "# a scene with comments\n\n{}\nb 0.2 0.3 0.4   # background\n\t\nl 2 3 8#light\n# the material\nf 0.9 0.5 0.2 0.8 0.2 20 0 1\ns 0 0 0 1 # the sphere\np 3 # a triangle\n-2 -2 -1\n  2 -2 -1   \n0 2 -1\n# end\n",
        VIEW.trim_end()
    );
    let crlf = commented.replace('\n', "\r\n");
    let mut images = Vec::new();
    for (name, text) in [
        ("clean", &clean),
        ("commented", &commented),
        ("crlf", &crlf),
    ] {
        let scene = dir.write(&format!("{name}.nff"), text);
        let png = format!("{name}.png");
        let out = lucent(
            dir.path(),
            [
                "render".as_ref(),
                scene.as_os_str(),
                "-o".as_ref(),
                png.as_ref(),
            ],
        );
        assert_success(&out, name);
        assert!(
            !stderr(&out).contains("warning"),
            "{name}: unexpected warning\n{}",
            stderr(&out)
        );
        images.push(std::fs::read(dir.path().join(&png)).unwrap());
    }
    assert!(images[0] == images[1], "comments change the image");
    assert!(images[0] == images[2], "CRLF line ends change the image");
}

#[test]
fn extra_trailing_fields_warn_but_render() {
    let dir = TempDir::new("extra");
    let clean = format!("{VIEW}l 2 3 8 1 1 1\nf 0.9 0.5 0.2 0.8 0.2 20 0 1\ns 0 0 0 1\n");
    let extra =
        format!("{VIEW}l 2 3 8 1 1 1 0.5\nf 0.9 0.5 0.2 0.8 0.2 20 0 1 1.5 extra\ns 0 0 0 1 7\n");
    let a = dir.write("clean.nff", &clean);
    let b = dir.write("extra.nff", &extra);
    let out_a = lucent(
        dir.path(),
        [
            "render".as_ref(),
            a.as_os_str(),
            "-o".as_ref(),
            "clean.png".as_ref(),
        ],
    );
    assert_success(&out_a, "clean");
    let out_b = lucent(
        dir.path(),
        [
            "render".as_ref(),
            b.as_os_str(),
            "-o".as_ref(),
            "extra.png".as_ref(),
        ],
    );
    assert_success(&out_b, "extra fields");
    let err = stderr(&out_b);
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning")).collect();
    assert_eq!(
        warnings.len(),
        3,
        "one warning per line with extra fields\n{err}"
    );
    for line in [8, 9, 10] {
        assert!(
            err.contains(&format!("extra.nff:{line}: warning")),
            "no warning for line {line}\n{err}"
        );
    }
    assert!(!err.lines().any(|l| l.starts_with("error")), "{err}");
    assert!(
        std::fs::read(dir.path().join("clean.png")).unwrap()
            == std::fs::read(dir.path().join("extra.png")).unwrap(),
        "ignored fields change the image"
    );
}

#[test]
fn every_example_scene_renders_without_warnings() {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let dir = TempDir::new("examples");
    let mut rendered = 0;
    for entry in std::fs::read_dir(&scenes).expect("scenes/ exists") {
        let path = entry.unwrap().path();
        if !matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("nff" | "yaml" | "json")
        ) {
            continue;
        }
        let out = dir.path().join(format!(
            "{}.png",
            path.file_stem().unwrap().to_string_lossy()
        ));
        let o = lucent(
            dir.path(),
            [
                OsStr::new("render"),
                path.as_os_str(),
                OsStr::new("-o"),
                out.as_os_str(),
                OsStr::new("--width"),
                OsStr::new("64"),
            ],
        );
        assert_success(&o, &path.display().to_string());
        assert!(
            !stderr(&o).contains("warning"),
            "{}: {}",
            path.display(),
            stderr(&o)
        );
        assert_eq!(png_size(&out).0, 64);
        rendered += 1;
    }
    assert!(rendered >= 20, "only {rendered} example scenes");
}

// ---- the native format on the command line ----

#[test]
fn convert_writes_a_native_scene_that_renders_the_same_png_and_counts() {
    let dir = TempDir::new("convert");
    let nff = dir.write(
        "s.nff",
        "v\nfrom 0 -6 1\nat 0 0 0.5\nup 0 0 1\nangle 40\nhither 1\nresolution 48 32\nb 0.2 0.3 0.4\nl 3 -4 6\nl -3 -2 5 0.5 0.4 0.3\nf 1 0 0 0.7 0.3 10 0 1\ns 0 0 0.5 0.5\nf 0.5 0.5 1 0.2 0.5 30 0.6 1.4\np 4\n-2 -2 0\n2 -2 0\n2 2 0\n-2 2 0\nc 1 0 0 0.3 1 0 1 0.1\n",
    );
    let o = lucent(dir.path(), ["convert", "s.nff", "-o", "s.yaml"]);
    assert_success(&o, "convert");
    let yaml = std::fs::read_to_string(dir.path().join("s.yaml")).unwrap();
    assert!(yaml.contains("fov_spans: pixel_centres"), "{yaml}");
    for (scene, out, stats) in [("s.nff", "a.png", "a.json"), ("s.yaml", "b.png", "b.json")] {
        let o = lucent(
            dir.path(),
            ["render", scene, "-o", out, "--stats-json", stats, "--quiet"],
        );
        assert_success(&o, scene);
    }
    assert_eq!(
        std::fs::read(dir.path().join("a.png")).unwrap(),
        std::fs::read(dir.path().join("b.png")).unwrap(),
        "the converted scene renders the same image"
    );
    let counts = |name: &str| {
        let mut stats = parse_flat_json(&std::fs::read_to_string(dir.path().join(name)).unwrap());
        stats.retain(|k, _| !k.ends_with("_seconds"));
        stats
    };
    assert_eq!(counts("a.json"), counts("b.json"));
    assert!(counts("a.json")["refraction_rays"] > 0.0);

    // `-o -` writes to standard output.
    let o = lucent(dir.path(), ["convert", nff.to_str().unwrap(), "-o", "-"]);
    assert_success(&o, "convert to stdout");
    assert_eq!(String::from_utf8_lossy(&o.stdout), yaml);
}

#[test]
fn schema_prints_a_json_schema_of_the_format() {
    let dir = TempDir::new("schema");
    let o = lucent(dir.path(), ["schema"]);
    assert_success(&o, "schema");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("\"$schema\""), "{text}");
    for key in [
        "camera",
        "objects",
        "torus",
        "quadric",
        "infinite_cylinder",
        "transform",
        "clip",
    ] {
        assert!(
            text.contains(&format!("\"{key}\"")),
            "the schema lacks {key}"
        );
    }
    let o = lucent(dir.path(), ["schema", "-o", "lucent.schema.json"]);
    assert_success(&o, "schema -o");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("lucent.schema.json"))
            .unwrap()
            .trim(),
        text.trim()
    );
}

#[test]
fn native_scene_errors_exit_2_naming_file_line_and_column() {
    let dir = TempDir::new("native-errors");
    let cases = [
        ("unknown-key.yaml", "camera: { position: [0, -5, 0], look_at: [0, 0, 0] }\nobjects:\n  - sphere: { radius: 1, centre: [0, 0, 0] }\n", "unknown-key.yaml:3:26", "did you mean `center`?"),
        ("negative.yaml", "camera: { position: [0, -5, 0], look_at: [0, 0, 0] }\nobjects:\n  - sphere: { radius: -2 }\n", "negative.yaml:3:23", "positive"),
        ("material.yaml", "camera: { position: [0, -5, 0], look_at: [0, 0, 0] }\nobjects:\n  - sphere: { radius: 1 }\n    material: gold\n", "material.yaml:4:15", "unknown material `gold`"),
        ("syntax.yaml", "camera: { position: [0, -5, 0], look_at: [0, 0, 0]\n", "syntax.yaml:1:", "bracket"),
    ];
    for (name, text, place, expected) in cases {
        dir.write(name, text);
        let o = lucent(dir.path(), ["render", name, "-o", "out.png"]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let message = stderr(&o);
        assert!(message.contains(place), "{name}: {message}");
        assert!(message.contains(expected), "{name}: {message}");
        assert_eq!(message.matches("error").count(), 1, "{name}: {message}");
        assert!(!message.contains("panicked"), "{message}");
        assert!(
            !dir.path().join("out.png").exists(),
            "{name}: an image was written"
        );
    }
}

#[test]
fn output_flags_choose_bit_depth_alpha_and_encoding() {
    let dir = TempDir::new("output-flags");
    let scene = dir.write("sphere.nff", SPHERE);
    let png = dir.path().join("a.png");
    let out = lucent(
        dir.path(),
        [
            OsStr::new("render"),
            scene.as_os_str(),
            OsStr::new("-o"),
            png.as_os_str(),
            OsStr::new("-q"),
            OsStr::new("--bit-depth"),
            OsStr::new("16"),
            OsStr::new("--alpha"),
        ],
    );
    assert_success(&out, "16-bit with alpha");
    let data = std::fs::read(&png).unwrap();
    // IHDR: bit depth at byte 24, colour type at 25 (6 = RGBA).
    assert_eq!((data[24], data[25]), (16, 6));
    // The centre pixel hits the sphere; an sRGB encoding brightens the mid-tones.
    let centre = |args: &[&str]| {
        let mut all = vec!["render", scene.to_str().unwrap(), "-o", "c.ppm", "-q"];
        all.extend_from_slice(args);
        assert_success(&lucent(dir.path(), &all), "ppm");
        let data = std::fs::read(dir.path().join("c.ppm")).unwrap();
        let header = b"P6\n33 33\n255\n".len();
        data[header + (16 * 33 + 16) * 3]
    };
    let (linear, srgb) = (centre(&[]), centre(&["--encoding", "srgb"]));
    assert!(srgb > linear && linear > 0, "{linear} {srgb}");
    let bad = lucent(
        dir.path(),
        ["render", scene.to_str().unwrap(), "--bit-depth", "12"],
    );
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
}

// ---- partial renders, merging, checkpoints ----

/// The demo at a size and sample count that renders in about a second; a wide filter so tiles
/// re-trace their neighbours' samples.
const PIECE_ARGS: [&str; 8] = [
    "--width", "96", "--height", "60", "--spp", "6", "--filter", "gaussian",
];

fn args_with<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["render"];
    v.extend(PIECE_ARGS);
    v.extend(["-q"]);
    v.extend(extra);
    v
}

#[test]
fn regions_and_sample_ranges_merge_to_the_full_image() {
    let dir = TempDir::new("merge");
    assert_success(
        &lucent(dir.path(), args_with(&["-o", "full.png"])),
        "full png",
    );
    assert_success(
        &lucent(dir.path(), args_with(&["-o", "full.exr"])),
        "full exr",
    );
    // Left half whole; right half in two sample ranges, one cut into two regions.
    let pieces: [(&str, &str, &str); 4] = [
        ("a.exr", "0,0,41,60", "0..6"),
        ("b.exr", "41,0,96,60", "0..2"),
        ("c.exr", "41,0,96,17", "2..6"),
        ("d.exr", "41,17,96,60", "2..6"),
    ];
    for (name, region, samples) in pieces {
        let out = lucent(
            dir.path(),
            args_with(&["--region", region, "--spp-range", samples, "-o", name]),
        );
        assert_success(&out, name);
    }
    // The piece is exactly the region's size.
    let (w, h, channels) = read_exr(&dir.path().join("c.exr"));
    assert_eq!((w, h), (55, 17));
    assert!(channels.contains_key("R") && channels.contains_key("A"));
    for (output, reference) in [("merged.png", "full.png"), ("merged.exr", "full.exr")] {
        let out = lucent(
            dir.path(),
            ["merge", "d.exr", "b.exr", "a.exr", "c.exr", "-o", output],
        );
        assert_success(&out, "merge");
        if output.ends_with(".png") {
            assert_eq!(
                std::fs::read(dir.path().join(output)).unwrap(),
                std::fs::read(dir.path().join(reference)).unwrap(),
                "{output} differs from {reference}"
            );
        } else {
            // Decoded, not byte for byte: the exr crate compresses blocks in parallel and may
            // write them in another order from one run to the next; the pixels must be equal.
            let (merged, full) = (
                read_exr(&dir.path().join(output)),
                read_exr(&dir.path().join(reference)),
            );
            assert_eq!((merged.0, merged.1), (full.0, full.1));
            assert_eq!(
                merged.2.keys().collect::<Vec<_>>(),
                full.2.keys().collect::<Vec<_>>()
            );
            for (name, values) in &merged.2 {
                for (i, (a, b)) in values.iter().zip(&full.2[name]).enumerate() {
                    assert!(
                        a.to_bits() == b.to_bits(),
                        "{output} {name}[{i}] = {a}, {reference} has {b}"
                    );
                }
            }
        }
    }
    // A piece must be an EXR; a region outside the image and an empty range are refused.
    for bad in [
        vec!["--region", "0,0,10,10", "-o", "x.png"],
        vec!["--region", "0,0,97,10", "-o", "x.exr"],
        vec!["--spp-range", "3..3", "-o", "x.exr"],
        vec!["--spp-range", "0..7", "-o", "x.exr"],
    ] {
        let out = lucent(dir.path(), args_with(&bad));
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", stderr(&out));
    }
}

#[test]
fn merge_refuses_overlaps_gaps_and_other_scenes_with_status_2() {
    let dir = TempDir::new("merge-refuse");
    for (name, region, extra) in [
        ("left.exr", "0,0,50,60", "0"),
        ("right.exr", "50,0,96,60", "0"),
        ("wide.exr", "49,0,96,60", "0"),
        ("narrow.exr", "51,0,96,60", "0"),
        ("seed.exr", "50,0,96,60", "1"),
    ] {
        let out = lucent(
            dir.path(),
            args_with(&["--region", region, "--seed", extra, "-o", name]),
        );
        assert_success(&out, name);
    }
    let ok = lucent(
        dir.path(),
        ["merge", "left.exr", "right.exr", "-o", "m.png"],
    );
    assert_success(&ok, "merge");
    for (parts, expected) in [
        (["left.exr", "wide.exr"], "overlap"),
        (
            ["left.exr", "narrow.exr"],
            "gap: no part holds samples 0..6 of pixel (50, 0)",
        ),
        (["left.exr", "seed.exr"], "different renders"),
    ] {
        let out = lucent(dir.path(), ["merge", parts[0], parts[1], "-o", "bad.png"]);
        assert_eq!(out.status.code(), Some(2), "{parts:?}");
        assert!(
            stderr(&out).contains(expected),
            "{parts:?}: {}",
            stderr(&out)
        );
        assert!(!dir.path().join("bad.png").exists());
    }
}

/// A small seeded generator for kill times.
struct Lcg(u64);

impl Lcg {
    fn next_unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Arguments of the long render that the kill tests interrupt.
const LONG_ARGS: [&str; 12] = [
    "render",
    "--width",
    "160",
    "--height",
    "100",
    "--spp",
    "9",
    "--filter",
    "mitchell",
    "--threads",
    "2",
    "-q",
];

fn spawn_long(dir: &Path, extra: &[&str]) -> std::process::Child {
    Command::new(LUCENT)
        .args(LONG_ARGS)
        .args(extra)
        .current_dir(dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("running lucent")
}

#[cfg(unix)]
fn send_signal(child: &std::process::Child, signal: &str) {
    let status = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("running kill");
    assert!(status.success());
}

/// Kills a checkpointing render with SIGKILL or SIGINT at seeded random moments, resumes it
/// (again and again until it finishes) and compares the image with an uninterrupted render.
#[cfg(unix)]
#[test]
fn killed_renders_resume_to_the_same_bytes() {
    let dir = TempDir::new("resume");
    let start = std::time::Instant::now();
    let out = Command::new(LUCENT)
        .args(LONG_ARGS)
        .args(["-o", "reference.png"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_success(&out, "uninterrupted render");
    let duration = start.elapsed().as_secs_f64();
    let reference = std::fs::read(dir.path().join("reference.png")).unwrap();
    let mut random = Lcg(20_240_611);
    for (round, signal) in ["-KILL", "-INT", "-KILL", "-INT", "-KILL", "-INT"]
        .iter()
        .enumerate()
    {
        let checkpoint = format!("round{round}.ckpt");
        let image = format!("round{round}.png");
        let mut interruptions = 0;
        loop {
            let resume = dir.path().join(&checkpoint).exists();
            let flag = if resume { "--resume" } else { "--checkpoint" };
            let child = spawn_long(
                dir.path(),
                &[
                    flag,
                    &checkpoint,
                    "--checkpoint-interval",
                    "0",
                    "-o",
                    &image,
                ],
            );
            let wait = duration * (0.1 + 0.8 * random.next_unit());
            std::thread::sleep(std::time::Duration::from_secs_f64(wait));
            let interrupt = interruptions < 3;
            if interrupt {
                send_signal(&child, signal);
                interruptions += 1;
            }
            let out = child.wait_with_output().unwrap();
            if out.status.success() {
                break;
            }
            let message = stderr(&out);
            match *signal {
                "-INT" => {
                    assert_eq!(out.status.code(), Some(130), "{message}");
                    assert!(message.contains("--resume"), "{message}");
                }
                _ => assert_eq!(out.status.code(), None, "killed: {message}"),
            }
        }
        assert_eq!(
            std::fs::read(dir.path().join(&image)).unwrap(),
            reference,
            "round {round} ({signal}): the resumed image differs"
        );
    }
    // A checkpoint of another render is refused.
    let out = Command::new(LUCENT)
        .args(LONG_ARGS)
        .args(["--seed", "3", "--resume", "round0.ckpt", "-o", "other.png"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("another render"), "{}", stderr(&out));
}

/// Ctrl-C without a checkpoint writes what was rendered to `<out>.partial.<ext>` and says so.
#[cfg(unix)]
#[test]
fn ctrl_c_without_a_checkpoint_writes_the_partial_image() {
    let dir = TempDir::new("partial");
    let start = std::time::Instant::now();
    let out = Command::new(LUCENT)
        .args(LONG_ARGS)
        .args(["-o", "whole.png"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_success(&out, "uninterrupted render");
    let duration = start.elapsed().as_secs_f64();
    let child = spawn_long(dir.path(), &["-o", "out.png"]);
    std::thread::sleep(std::time::Duration::from_secs_f64(duration * 0.4));
    send_signal(&child, "-INT");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(stderr(&out).contains("out.partial.png"), "{}", stderr(&out));
    assert_eq!(png_size(&dir.path().join("out.partial.png")), (160, 100));
    assert!(!dir.path().join("out.png").exists());
}

#[test]
fn work_over_max_memory_is_refused_before_rendering() {
    // The demo at 640 x 400 needs 16 bytes of film per pixel alone (4 MB): a 1 MiB limit refuses it.
    let dir = TempDir::new("max-memory");
    let out = lucent(dir.path(), ["render", "--max-memory", "1M", "-o", "x.png"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let message = stderr(&out);
    assert!(
        message.contains("--max-memory") && message.contains("1.0 MiB"),
        "the message names the limit and its value: {message}"
    );
    assert!(listing(dir.path()).is_empty(), "nothing written");
    // A generous limit renders.
    let out = lucent(
        dir.path(),
        [
            "render",
            "--max-memory",
            "8G",
            "--width",
            "64",
            "-o",
            "x.png",
        ],
    );
    assert_success(&out, "--max-memory 8G");
    // A bad size is a usage error naming the units.
    let out = lucent(dir.path(), ["render", "--max-memory", "1Q"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("K, M, G or T"), "{}", stderr(&out));
}

/// On Linux with glibc the binary is linked at a fixed address (`build.rs`: the loader then has
/// no relocations to apply at each start) unless `LUCENT_PIE=1` asked for the platform's
/// default: its ELF header says EXEC (2), not DYN (3, position independent).
#[test]
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn the_binary_is_linked_at_a_fixed_address() {
    use std::io::Read;
    let mut header = [0u8; 18];
    std::fs::File::open(LUCENT)
        .and_then(|mut f| f.read_exact(&mut header))
        .expect("the binary's ELF header");
    assert_eq!(&header[..4], b"\x7fELF");
    let kind = u16::from_le_bytes([header[16], header[17]]);
    let expected = if option_env!("LUCENT_PIE") == Some("1") {
        3
    } else {
        2
    };
    assert_eq!(kind, expected, "ELF type");
}
