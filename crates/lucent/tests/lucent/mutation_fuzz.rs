//! Seeded mutation fuzzing of every reader, bounded so that it runs in CI: valid inputs (the SPD
//! scenes, the example scenes, an OBJ mesh, expressions) are mutated byte- and token-wise and fed to
//! the NFF reader, the native YAML/JSON loader, the OBJ reader, the expression parser and the image
//! loaders. Each must return a value or an error, never panic; a scene that loads is rendered at
//! a few pixels, which must all be finite. The mutations are seeded, so a failure repeats: the
//! message names the target, the seed and the case, and shows the input.
//!
//! `LUCENT_FUZZ_CASES` raises the number of cases per target for longer runs (see
//! docs/robustness.md).

use crate::common::build_and_render;
use lucent::expr::Expression;
use lucent::format::{native, nff, obj, ply};
use lucent::render::Settings;
use lucent::scene::Scene;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// A small deterministic generator (SplitMix64): the test's randomness must not depend on
/// anything but the case number.
struct Mutator {
    state: u64,
}

impl Mutator {
    fn new(seed: u64) -> Mutator {
        Mutator {
            state: seed ^ 0x9e37_79b9_7f4a_7c15,
        }
    }

    fn next(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }

    /// Applies one to four random edits: the kinds of damage real files show (truncation, a
    /// stray byte, a pasted line) and the values that break arithmetic (huge, tiny, negative,
    /// not-a-number, zero).
    fn mutate(&mut self, input: &[u8], dictionary: &[&str]) -> Vec<u8> {
        let mut data = input.to_vec();
        for _ in 0..1 + self.below(4) {
            let len = data.len();
            match self.below(9) {
                0 => {
                    // Flip a bit.
                    if len > 0 {
                        let i = self.below(len);
                        data[i] ^= 1 << self.below(8);
                    }
                }
                1 => {
                    // A random byte.
                    if len > 0 {
                        let i = self.below(len);
                        data[i] = self.next() as u8;
                    }
                }
                2 => {
                    // Delete a range.
                    if len > 0 {
                        let start = self.below(len);
                        let end = (start + 1 + self.below(32)).min(len);
                        data.drain(start..end);
                    }
                }
                3 => {
                    // Truncate.
                    data.truncate(self.below(len + 1));
                }
                4 => {
                    // Duplicate a range somewhere else.
                    if len > 0 {
                        let start = self.below(len);
                        let end = (start + 1 + self.below(64)).min(len);
                        let chunk = data[start..end].to_vec();
                        let at = self.below(data.len() + 1);
                        data.splice(at..at, chunk);
                    }
                }
                5..=7 => {
                    // Replace a token (a run of non-space bytes) by a dictionary word.
                    let word = dictionary[self.below(dictionary.len())].as_bytes();
                    if len == 0 {
                        data.extend_from_slice(word);
                        continue;
                    }
                    let mut start = self.below(len);
                    while start > 0 && !data[start - 1].is_ascii_whitespace() {
                        start -= 1;
                    }
                    let mut end = start;
                    while end < len && !data[end].is_ascii_whitespace() {
                        end += 1;
                    }
                    data.splice(start..end, word.iter().copied());
                }
                _ => {
                    // Insert a dictionary word.
                    let word = dictionary[self.below(dictionary.len())].as_bytes();
                    let at = self.below(len + 1);
                    data.splice(at..at, word.iter().copied());
                }
            }
        }
        data
    }
}

/// Values and words that stress readers: extreme and invalid numbers, structure characters.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "3.4e38",
    "1e39",
    "nan",
    "NaN",
    "inf",
    "-inf",
    ".inf",
    "4294967295",
    "4294967296",
    "-2147483649",
    "18446744073709551616",
    "1e",
    "0x10",
    "",
    " ",
    "\n",
    "\t",
    "#",
    "\r\n",
    "\0",
    "\u{feff}",
];

const NFF_WORDS: &[&str] = &[
    "v",
    "from",
    "at",
    "up",
    "angle",
    "hither",
    "resolution",
    "b",
    "l",
    "f",
    "c",
    "s",
    "p",
    "pp",
    "tpp",
    "100000000",
    "-5",
];

const NATIVE_WORDS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ":",
    ",",
    "- ",
    "&a ",
    "*a",
    "!!int",
    "<<: *a",
    "'",
    "\"",
    "null",
    "~",
    "true",
    "include: [self.yaml]",
    "sphere:",
    "radius:",
    "csg:",
    "union:",
    "difference:",
    "transform:",
    "scale: 0",
    "rotate: [1e30, 0, 0]",
    "clip:",
    "instance:",
    "definitions:",
    "materials:",
    "function: x^y",
    "resolution: [100000, 100000]",
    "resolution: [1, 1]",
    "file: /dev/zero",
    "file: missing.obj",
    "image: missing.png",
    "container:",
    "threshold:",
    "spp: 0",
    "max_depth: 4000000000",
    "width: 0",
    "fov: 180",
];

const TACHYON_WORDS: &[&str] = &[
    "BEGIN_SCENE",
    "END_SCENE",
    "RESOLUTION",
    "CAMERA",
    "END_CAMERA",
    "ZOOM",
    "PROJECTION",
    "ORTHOGRAPHIC",
    "PERSPECTIVE_DOF",
    "SPHERE",
    "FCYLINDER",
    "CYLINDER",
    "RING",
    "PLANE",
    "TRI",
    "STRI",
    "VCSTRI",
    "TEXDEF",
    "TEXALIAS",
    "TEXTURE",
    "VERTEXARRAY",
    "NUMVERTS",
    "COORDS",
    "COLORS",
    "TRIMESH",
    "END_VERTEXARRAY",
    "FOG",
    "EXP2",
    "AMBIENT_OCCLUSION",
    "SHADER_MODE",
    "BACKGROUND_GRADIENT",
    "SPOTLIGHT",
    "DIRECTIONAL_LIGHT",
    "INCLUDE",
    " RAD ",
    " CENTER ",
];

const GLTF_WORDS: &[&str] = &[
    "\"accessors\"",
    "\"bufferViews\"",
    "\"buffers\"",
    "\"meshes\"",
    "\"nodes\"",
    "\"scenes\"",
    "\"materials\"",
    "\"cameras\"",
    "\"indices\"",
    "\"POSITION\"",
    "\"NORMAL\"",
    "\"TEXCOORD_0\"",
    "\"byteOffset\"",
    "\"byteStride\"",
    "\"count\"",
    "\"componentType\"",
    "5126",
    "5123",
    "\"VEC3\"",
    "\"SCALAR\"",
    "\"matrix\"",
    "\"scale\"",
    "\"mesh\"",
    "\"children\"",
    "[0]",
    "{}",
    "-1",
    "4294967295",
];

const PLY_WORDS: &[&str] = &[
    "ply\n",
    "format ascii 1.0\n",
    "format binary_little_endian 1.0\n",
    "format binary_big_endian 1.0\n",
    "element vertex ",
    "element face ",
    "property float ",
    "property double ",
    "property uchar ",
    "property list uchar int vertex_indices\n",
    "end_header\n",
    " x",
    " red",
    " nx",
    " u",
    "\n3 0 1 2\n",
];

const OBJ_WORDS: &[&str] = &[
    "v",
    "vn",
    "vt",
    "f",
    "o",
    "g",
    "s",
    "mtllib",
    "usemtl",
    "/",
    "//",
    "1/1/1",
    "-1",
    "0",
    "2147483648",
    "-2147483648",
];

const EXPRESSION_WORDS: &[&str] = &[
    "x",
    "y",
    "z",
    "+",
    "-",
    "*",
    "/",
    "^",
    "(",
    ")",
    ",",
    "sin(",
    "cos(",
    "atan2(",
    "pow(",
    "sqrt(",
    "log(",
    "exp(",
    "mod(",
    "floor(",
    "min(",
    "max(",
    "noise3d(",
    "abs(",
    "a",
    "1e308",
    "0",
    "-",
    "^-",
    "((((((((((",
    "))))))))))",
    "x^x^x^x",
];

fn cases() -> u64 {
    std::env::var("LUCENT_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

fn shared_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared")
}

fn repository_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn dictionary(words: &[&'static str]) -> Vec<&'static str> {
    words.iter().chain(NUMBERS).copied().collect()
}

/// Renders a few pixels of a scene that loaded: whatever the file said, the pixels are numbers.
fn render_few_pixels(scene: &Scene) -> Result<Outcome, String> {
    let mut settings = Settings::for_scene(scene);
    settings.width = 6;
    settings.height = 4;
    settings.spp = 1;
    settings.max_depth = settings.max_depth.min(4);
    settings.threads = 1;
    // The scene may ask for a huge resolution; the few pixels keep its camera.
    let (film, _) = build_and_render(scene, &settings, None).map_err(|e| e.to_string())?;
    match film.pixels.iter().position(|p| !p.is_finite()) {
        Some(i) => Err(format!("pixel {i} is {:?}", film.pixels[i])),
        None => Ok(Outcome::Accepted),
    }
}

/// What a reader made of a mutated input.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Accepted,
    Rejected,
}

/// Runs `target` on mutations of each seed input; collects every panic and non-finite render.
/// Both outcomes must occur: mutants that are all rejected (or all accepted) would exercise
/// one path of the reader only.
fn fuzz(
    name: &str,
    seeds: &[(String, Vec<u8>)],
    words: &[&'static str],
    target: impl Fn(&[u8]) -> Result<Outcome, String>,
) {
    assert!(!seeds.is_empty(), "{name}: no seed inputs");
    let words = dictionary(words);
    let mut failures = Vec::new();
    let total = cases();
    let (mut accepted, mut rejected) = (0u64, 0u64);
    for case in 0..total {
        let (seed_name, seed) = &seeds[case as usize % seeds.len()];
        let mut mutator = Mutator::new(case.wrapping_mul(0x1000_0000_01b3) ^ name.len() as u64);
        let input = mutator.mutate(seed, &words);
        let outcome = catch_unwind(AssertUnwindSafe(|| target(&input)));
        let problem = match outcome {
            Ok(Ok(Outcome::Accepted)) => {
                accepted += 1;
                continue;
            }
            Ok(Ok(Outcome::Rejected)) => {
                rejected += 1;
                continue;
            }
            Ok(Err(message)) => message,
            Err(payload) => {
                let message = payload
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                format!("panicked: {message}")
            }
        };
        let shown = String::from_utf8_lossy(&input);
        let shown: String = shown.chars().take(600).collect();
        failures.push(format!(
            "{name} case {case} (from {seed_name}): {problem}\n--- input ---\n{shown}\n---"
        ));
        if failures.len() >= 5 {
            break;
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    eprintln!("{name}: {total} cases, {accepted} accepted, {rejected} rejected");
    assert!(
        accepted > 0 && rejected > 0,
        "{name}: {accepted} accepted and {rejected} rejected mutants: the mutations miss a path"
    );
}

/// Files under `dir` with one of `extensions`, sorted, at most `limit` bytes each.
fn files(dir: &Path, extensions: &[&str], limit: u64) -> Vec<(String, Vec<u8>)> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.to_string_lossy().to_string();
            let small = entry.metadata().map(|m| m.len() <= limit).unwrap_or(false);
            if small && extensions.iter().any(|e| name.ends_with(e)) {
                if let Ok(bytes) = std::fs::read(&path) {
                    found.push((name, bytes));
                }
            }
        }
    }
    found.sort();
    found
}

#[test]
fn nff_reader_never_panics() {
    let mut seeds = files(&repository_dir().join("scenes"), &[".nff"], 200_000);
    let spd = shared_dir().join("scenes/spd");
    if spd.is_dir() {
        // Only the small SPD scenes: a mutation of a huge file mostly costs time.
        seeds.extend(files(&spd, &[".nff"], 60_000));
    } else {
        eprintln!("skipping the SPD seeds: {} is absent", spd.display());
    }
    fuzz("nff", &seeds, NFF_WORDS, |input| {
        match nff::parse(input, Path::new("fuzz.nff")) {
            Ok(loaded) => render_few_pixels(&loaded.scene),
            Err(error) => {
                // The message must name the file: an error without a place is a bug too.
                let text = error.to_string();
                if text.contains("fuzz.nff") {
                    Ok(Outcome::Rejected)
                } else {
                    Err(format!("error without the file name: {text}"))
                }
            }
        }
    });
}

#[test]
fn native_loader_never_panics() {
    let scenes = repository_dir().join("scenes");
    let seeds = files(&scenes, &[".yaml", ".json"], 100_000);
    // Mutated files are loaded from inside scenes/, so relative includes and meshes resolve.
    let path = scenes.join("fuzz-mutated.yaml");
    fuzz("native", &seeds, NATIVE_WORDS, |input| {
        let Ok(text) = std::str::from_utf8(input) else {
            return Ok(Outcome::Rejected); // a file that is not UTF-8 is refused before parsing (tested elsewhere)
        };
        match native::load_text(text, &path) {
            Ok(loaded) => render_few_pixels(&loaded.scene),
            Err(_) => Ok(Outcome::Rejected),
        }
    });
}

#[test]
fn obj_reader_never_panics() {
    let mut seeds = files(&repository_dir().join("scenes"), &[".obj"], 200_000);
    seeds.push((
        "quad".into(),
        b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n\
          f 1/1/1 2/2/1 3/3/1\nf -4 -2 -1\n"
            .to_vec(),
    ));
    fuzz("obj", &seeds, OBJ_WORDS, |input| {
        match obj::parse_obj(input, Path::new("fuzz.obj")) {
            Ok(mesh) => {
                // A mesh that reads has only finite vertices.
                if mesh.positions.iter().all(|p| p.is_finite()) {
                    Ok(Outcome::Accepted)
                } else {
                    Err("a mesh with a non-finite vertex was accepted".into())
                }
            }
            Err(_) => Ok(Outcome::Rejected),
        }
    });
}

#[test]
fn ply_reader_never_panics() {
    let mut seeds = files(&repository_dir().join("scenes"), &[".ply"], 200_000);
    seeds.push((
        "ascii quad".into(),
        b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
          property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
          element face 1\nproperty list uchar int vertex_indices\nend_header\n\
          0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n4 0 1 2 3\n"
            .to_vec(),
    ));
    fuzz("ply", &seeds, PLY_WORDS, |input| {
        match ply::parse_ply(input, Path::new("fuzz.ply")) {
            Ok(mesh) => {
                let finite = mesh.positions.iter().all(|p| p.is_finite())
                    && mesh.colors.iter().all(|c| c.is_finite());
                if finite {
                    Ok(Outcome::Accepted)
                } else {
                    Err("a mesh with a non-finite vertex or colour was accepted".into())
                }
            }
            Err(error) if error.to_string().contains("fuzz.ply") => Ok(Outcome::Rejected),
            Err(error) => Err(format!("error without the file name: {error}")),
        }
    });
}

#[test]
fn tachyon_reader_never_panics() {
    let mut seeds = files(&repository_dir().join("scenes"), &[".dat"], 200_000);
    seeds.push((
        "small".into(),
        b"BEGIN_SCENE\nRESOLUTION 8 6\nCAMERA ZOOM 1.0 ASPECTRATIO 1.0 ANTIALIASING 0 RAYDEPTH 4\n\
          CENTER 0 0 -5 VIEWDIR 0 0 1 UPDIR 0 1 0\nEND_CAMERA\n\
          LIGHT CENTER 4 4 -4 RAD 0.1 COLOR 1 1 1\n\
          TEXDEF red AMBIENT 0.1 DIFFUSE 0.8 SPECULAR 0 OPACITY 1 COLOR 1 0 0 TEXFUNC 0\n\
          SPHERE CENTER 0 0 0 RAD 1 red\n\
          FCYLINDER BASE 0 0 0 APEX 1 1 0 RAD 0.2 red\n\
          VCSTRI V0 0 0 0 V1 1 0 0 V2 0 1 0 N0 0 0 -1 N1 0 0 -1 N2 0 0 -1 C0 1 0 0 C1 0 1 0 C2 0 0 1 red\n\
          END_SCENE\n"
            .to_vec(),
    ));
    fuzz(
        "tachyon",
        &seeds,
        TACHYON_WORDS,
        |input| match lucent::format::tachyon::parse(input, Path::new("fuzz.dat")) {
            Ok(loaded) => render_few_pixels(&loaded.scene),
            Err(error) if error.to_string().contains("fuzz.dat") => Ok(Outcome::Rejected),
            Err(error) => Err(format!("error without the file name: {error}")),
        },
    );
}

#[test]
fn gltf_reader_never_panics() {
    let seeds = files(&repository_dir().join("scenes"), &[".gltf"], 200_000);
    let path = std::env::temp_dir().join(format!("lucent-fuzz-{}.gltf", std::process::id()));
    fuzz("gltf", &seeds, GLTF_WORDS, |input| {
        std::fs::write(&path, input).map_err(|e| e.to_string())?;
        match lucent::format::load(&path) {
            Ok(loaded) => render_few_pixels(&loaded.scene),
            Err(error) if error.to_string().contains("lucent-fuzz-") => Ok(Outcome::Rejected),
            Err(error) => Err(format!("error without the file name: {error}")),
        }
    });
    let _ = std::fs::remove_file(&path);
}

#[test]
fn expression_parser_never_panics() {
    let seeds: Vec<(String, Vec<u8>)> = [
        "x^2 + y^2 + z^2 - 1",
        "(sqrt(x*x + y*y) - 0.7)^2 + z*z - 0.09",
        "sin(x*a)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)",
        "min(max(abs(x), abs(y)), abs(z)) - 0.5 + 0.2*noise3d(2*x, 2*y, 2*z)",
        "atan2(y, x) + pow(abs(z), 1.5) - mod(floor(x) + ceil(y), 2) + exp(-x) * log(1 + y*y)",
        "-(-(-x)) / (1 + tan(asin(0.5) + acos(0.5) + atan(z)))",
    ]
    .iter()
    .map(|s| (s.to_string(), s.as_bytes().to_vec()))
    .collect();
    let parameters = vec![("a".to_string(), 3.0)];
    fuzz("expression", &seeds, EXPRESSION_WORDS, |input| {
        let text = String::from_utf8_lossy(input);
        let Ok(expression) = Expression::parse(&text, &parameters) else {
            return Ok(Outcome::Rejected);
        };
        // Evaluation, intervals and gradients at ordinary and extreme points must not panic;
        // an interval must contain the point values it encloses.
        for p in [[0.0, 0.0, 0.0], [0.3, -0.7, 1.1], [1e300, -1e300, 0.0]] {
            let value = expression.eval(p);
            expression.gradient(p);
            let (lo, hi) = expression.eval_interval(p, p);
            if value.is_finite() && !(lo <= value && value <= hi) {
                return Err(format!(
                    "{value} outside its interval [{lo}, {hi}] at {p:?}"
                ));
            }
        }
        expression.eval_interval([-1.0, -2.0, -3.0], [1.0, 0.5, 1e-9]);
        Ok(Outcome::Accepted)
    });
}

#[test]
fn image_loaders_never_panic() {
    let mut seeds = files(&repository_dir().join("scenes"), &[".png", ".tga"], 300_000);
    let spd_image = shared_dir().join("scenes/spd/pov/hf000.tga");
    if let Ok(bytes) = std::fs::read(&spd_image) {
        seeds.push((spd_image.display().to_string(), bytes));
    }
    let dir = std::env::temp_dir().join(format!("lucent-fuzz-images-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Images are slower to decode than text: fewer cases, and headers are where the bugs live.
    fuzz("image", &seeds, NUMBERS, |input| {
        // The file's extension picks the decoder, as in a scene.
        let extension = if input.starts_with(b"\x89PNG") {
            "png"
        } else {
            "tga"
        };
        let path = dir.join(format!("mutated.{extension}"));
        std::fs::write(&path, input).map_err(|e| e.to_string())?;
        Ok(match lucent::shape::HeightField::from_image(&path) {
            Ok(_) => Outcome::Accepted,
            Err(_) => Outcome::Rejected,
        })
    });
    std::fs::remove_dir_all(&dir).ok();
}
