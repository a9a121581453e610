//! Small renders of the classic SPD scenes compared with committed reference images.
//!
//! Each scene in `SCENES` is rendered at 128 x 128 (the scene's own field of view), 1 sample per
//! pixel, ray tree depth 5, and compared with `tests/reference/<scene>-128.png`: a pixel may differ
//! from the reference by more than 2/255 in some channel on at most 0.5% of the pixels.
//!
//! To regenerate the references after an intended change of the picture, run
//!
//! ```sh
//! LUCENT_UPDATE_REFERENCES=1 cargo test --release -p lucent --test lucent spd_reference
//! ```
//!
//! which writes the PNGs instead of comparing, then look at them and commit them.
//!
//! The references are justified independently of this renderer: `committed_references_match_the_spd_images`
//! compares each (and each fresh render) with the SPD's published image
//! (`../shared/scenes/spd/reference/<scene>.png`, 512 x 512, from another renderer with other light
//! intensities), box-downscaled to 128 x 128, on structure rather than colour:
//!
//! * background masks: a pixel within 12/255 of the scene's background colour in one image must be
//!   within 40/255 of it in the other, at that pixel or one of its 8 neighbours, on >= 97% of the
//!   pixels (checks silhouettes, framing and holes; the slack absorbs edge pixels, the reference's
//!   antialiasing of sub-pixel twigs, and its glass showing the bare background where ours adds a
//!   little ambient and diffuse);
//! * orientation: the luminance of the render correlates with the reference's (Pearson >= 0.5), and
//!   better than its mirror image or its upside-down image does, by at least 0.05 (catches a
//!   mirrored handedness even where no background shows, as in balls and rings).

use crate::common;

use crate::common::build_and_render;
use lucent::render::Settings;
use lucent::Vec3;
use std::path::{Path, PathBuf};

const SCENES: [&str; 7] = [
    "balls", "gears", "mount", "rings", "teapot", "tetra", "tree",
];
const SIZE: u32 = 128;
const UPDATE_VARIABLE: &str = "LUCENT_UPDATE_REFERENCES";

type Image = Vec<[u8; 3]>;

fn reference_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference")
        .join(format!("{name}-{SIZE}.png"))
}

/// The 128 x 128 render (linear pixels) and the scene's background colour.
fn render(dir: &Path, name: &str) -> (Vec<Vec3>, Vec3) {
    let scene = common::load_spd(dir, name).scene;
    let settings = Settings {
        width: SIZE,
        height: SIZE,
        spp: 1,
        max_depth: 5,
        threads: 0,
        seed: 0,
        aovs: Default::default(),
        integrator: Default::default(),
        path: Default::default(),
    };
    let (film, report) = build_and_render(&scene, &settings, None).unwrap();
    assert_eq!(report.rays.nonfinite_pixels, 0, "{name}");
    (film.pixels, scene.background)
}

fn read_png(path: &Path) -> (u32, u32, Image) {
    let image = ::image::open(path)
        .unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
        .to_rgb8();
    let (w, h) = image.dimensions();
    (w, h, image.pixels().map(|p| p.0).collect())
}

fn updating() -> bool {
    std::env::var(UPDATE_VARIABLE).is_ok_and(|v| v == "1")
}

fn matches_committed_reference(name: &str) {
    let Some(dir) = common::spd_dir() else { return };
    let (pixels, _) = render(&dir, name);
    let path = reference_path(name);
    if updating() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        lucent::image::write_rgb(&path, SIZE, SIZE, &pixels).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    assert!(path.exists(), "{} is missing: run `{UPDATE_VARIABLE}=1 cargo test --release -p lucent --test lucent spd_reference` to create it", path.display());
    let (w, h, reference) = read_png(&path);
    assert_eq!((w, h), (SIZE, SIZE), "{}", path.display());
    let rendered = common::to_bytes(&pixels);
    let (differing, largest) = common::count_differing(&rendered, &reference, 2);
    let allowed = rendered.len() / 200;
    eprintln!("{name}: {differing} pixels differ from the reference by more than 2/255 (largest {largest}/255)");
    assert!(
        differing <= allowed,
        "{name}: {differing} of {} pixels differ from {} by more than 2/255 (largest {largest}/255, at most {allowed} allowed); if the change is intended, regenerate with {UPDATE_VARIABLE}=1",
        rendered.len(),
        path.display()
    );
}

#[test]
fn balls_matches_reference() {
    matches_committed_reference("balls");
}

#[test]
fn gears_matches_reference() {
    matches_committed_reference("gears");
}

#[test]
fn mount_matches_reference() {
    matches_committed_reference("mount");
}

#[test]
fn rings_matches_reference() {
    matches_committed_reference("rings");
}

#[test]
fn teapot_matches_reference() {
    matches_committed_reference("teapot");
}

#[test]
fn tetra_matches_reference() {
    matches_committed_reference("tetra");
}

#[test]
fn tree_matches_reference() {
    matches_committed_reference("tree");
}

// ---- Structure against the SPD's published images ----

const STRICT: u8 = 12;
const LOOSE: u8 = 40;
const MIN_MASK_AGREEMENT: f64 = 0.97;
const MIN_CORRELATION: f64 = 0.5;
const ORIENTATION_MARGIN: f64 = 0.05;

/// Box-filters a square image down to SIZE x SIZE.
fn downscale(width: u32, height: u32, pixels: &Image) -> Image {
    assert!(
        width == height && width.is_multiple_of(SIZE),
        "{width} x {height} does not box-filter to {SIZE}"
    );
    let f = (width / SIZE) as usize;
    let n = SIZE as usize;
    let mut out = Vec::with_capacity(n * n);
    for y in 0..n {
        for x in 0..n {
            let mut sum = [0u32; 3];
            for dy in 0..f {
                for dx in 0..f {
                    let p = pixels[(y * f + dy) * width as usize + x * f + dx];
                    for c in 0..3 {
                        sum[c] += p[c] as u32;
                    }
                }
            }
            let area = (f * f) as u32;
            out.push(sum.map(|s| ((s + area / 2) / area) as u8));
        }
    }
    out
}

fn mask(image: &Image, background: [u8; 3], tolerance: u8) -> Vec<bool> {
    image
        .iter()
        .map(|p| (0..3).all(|c| p[c].abs_diff(background[c]) <= tolerance))
        .collect()
}

/// Fraction of pixels where the two background masks agree (see the module comment).
fn mask_agreement(a: &Image, b: &Image, background: [u8; 3]) -> f64 {
    let n = SIZE as i64;
    let (strict_a, loose_a) = (mask(a, background, STRICT), mask(a, background, LOOSE));
    let (strict_b, loose_b) = (mask(b, background, STRICT), mask(b, background, LOOSE));
    let near = |m: &[bool], x: i64, y: i64| {
        (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                let (u, v) = (x + dx, y + dy);
                (0..n).contains(&u) && (0..n).contains(&v) && m[(v * n + u) as usize]
            })
        })
    };
    let mut agree = 0;
    for y in 0..n {
        for x in 0..n {
            let i = (y * n + x) as usize;
            let bad =
                (strict_a[i] && !near(&loose_b, x, y)) || (strict_b[i] && !near(&loose_a, x, y));
            agree += !bad as usize;
        }
    }
    agree as f64 / (n * n) as f64
}

fn luminance(image: &Image) -> Vec<f64> {
    image
        .iter()
        .map(|p| 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64)
        .collect()
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if saa == 0.0 || sbb == 0.0 {
        return 0.0;
    }
    sab / (saa * sbb).sqrt()
}

fn mirrored(image: &Image) -> Image {
    let n = SIZE as usize;
    (0..n * n)
        .map(|i| image[(i / n) * n + (n - 1 - i % n)])
        .collect()
}

fn upside_down(image: &Image) -> Image {
    let n = SIZE as usize;
    (0..n * n)
        .map(|i| image[(n - 1 - i / n) * n + i % n])
        .collect()
}

/// Structural comparison of an image with a (downscaled) SPD image; Err describes the mismatch.
fn structure_matches(image: &Image, spd: &Image, background: [u8; 3]) -> Result<String, String> {
    let agreement = mask_agreement(image, spd, background);
    let l = luminance(spd);
    let c = correlation(&luminance(image), &l);
    let c_mirror = correlation(&luminance(&mirrored(image)), &l);
    let c_flip = correlation(&luminance(&upside_down(image)), &l);
    let summary = format!("mask agreement {agreement:.4}, correlation {c:.3} (mirrored {c_mirror:.3}, upside down {c_flip:.3})");
    if agreement >= MIN_MASK_AGREEMENT
        && c >= MIN_CORRELATION
        && c >= c_mirror.max(c_flip) + ORIENTATION_MARGIN
    {
        Ok(summary)
    } else {
        Err(summary)
    }
}

struct Spd {
    name: &'static str,
    image: Image,
    background: [u8; 3],
    render: Image,
}

fn load_all(dir: &Path) -> Vec<Spd> {
    SCENES
        .iter()
        .map(|&name| {
            let (w, h, full) = read_png(&dir.join("reference").join(format!("{name}.png")));
            let (pixels, background) = render(dir, name);
            Spd {
                name,
                image: downscale(w, h, &full),
                background: common::to_bytes(&[background])[0],
                render: common::to_bytes(&pixels),
            }
        })
        .collect()
}

#[test]
fn committed_references_match_the_spd_images() {
    let Some(dir) = common::spd_dir() else { return };
    let mut failures = Vec::new();
    for spd in load_all(&dir) {
        let path = reference_path(spd.name);
        let mut candidates = vec![("fresh render", spd.render.clone())];
        if path.exists() {
            let (w, h, committed) = read_png(&path);
            assert_eq!((w, h), (SIZE, SIZE));
            candidates.push(("committed reference", committed));
        } else if !updating() {
            failures.push(format!("{}: {} is missing", spd.name, path.display()));
        }
        for (what, image) in candidates {
            match structure_matches(&image, &spd.image, spd.background) {
                Ok(summary) => eprintln!("{} {what}: {summary}", spd.name),
                Err(summary) => failures.push(format!("{} {what}: {summary}", spd.name)),
            }
        }
    }
    assert!(
        failures.is_empty(),
        "structure differs from the SPD reference images:\n{}",
        failures.join("\n")
    );
}

/// The structural check can fail: each scene's SPD image is matched by its own render and by no
/// other scene's render.
#[test]
fn the_structure_check_tells_the_scenes_apart() {
    let Some(dir) = common::spd_dir() else { return };
    let all = load_all(&dir);
    let mut wrongly_accepted = Vec::new();
    for spd in &all {
        for other in &all {
            if other.name != spd.name {
                if let Ok(summary) = structure_matches(&other.render, &spd.image, spd.background) {
                    wrongly_accepted.push(format!(
                        "{}'s render passes as {}: {summary}",
                        other.name, spd.name
                    ));
                }
            }
        }
        // Neither a blank background image nor a mirrored render passes.
        let blank = vec![spd.background; spd.render.len()];
        assert!(
            structure_matches(&blank, &spd.image, spd.background).is_err(),
            "{}: a blank image passes",
            spd.name
        );
        assert!(
            structure_matches(&mirrored(&spd.render), &spd.image, spd.background).is_err(),
            "{}: the mirrored render passes",
            spd.name
        );
    }
    assert!(
        wrongly_accepted.is_empty(),
        "{}",
        wrongly_accepted.join("\n")
    );
}
