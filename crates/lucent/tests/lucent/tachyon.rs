//! Tachyon scene files against the Tachyon binary (the oracle): silhouettes of flat-textured
//! scenes pixel for pixel in perspective and orthographic views, and the shaded VMD-style
//! molecule of scenes/ within a tolerance. Tests that need `tachyon` skip when it is absent,
//! unless LUCENT_REQUIRE_TACHYON=1.

use crate::common::build_and_render;
use crate::common::TempDir;
use lucent::format::{self, Loaded};
use lucent::render::Settings;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Is the tachyon binary here? Panics when it is required and absent.
fn tachyon_available() -> bool {
    let found = Command::new("tachyon").arg("-h").output().is_ok();
    if !found {
        assert!(
            std::env::var("LUCENT_REQUIRE_TACHYON").as_deref() != Ok("1"),
            "LUCENT_REQUIRE_TACHYON=1 but the tachyon binary is not on PATH"
        );
        eprintln!("skipping: the tachyon binary is not on PATH");
    }
    found
}

/// Tachyon's image of a scene file: 8-bit RGB, row 0 at the top.
fn tachyon_image(dir: &TempDir, scene: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let out = dir.0.join("tachyon.ppm");
    let status = Command::new("tachyon")
        .arg(scene)
        .args([
            "-o",
            out.to_str().unwrap(),
            "-format",
            "PPM",
            "-numthreads",
            "1",
        ])
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stdout)
    );
    let data = std::fs::read(&out).unwrap();
    // P6, width, height, 255, then the pixels after one whitespace byte.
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
        fields.push(String::from_utf8_lossy(&data[start..i]).to_string());
    }
    let (w, h): (u32, u32) = (fields[1].parse().unwrap(), fields[2].parse().unwrap());
    let pixels = data[i + 1..]
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect::<Vec<_>>();
    assert_eq!(pixels.len(), (w * h) as usize);
    (w, h, pixels)
}

fn lucent_image(loaded: &Loaded) -> Vec<[u8; 3]> {
    let settings = Settings {
        threads: 1,
        ..Settings::for_scene(&loaded.scene)
    };
    let pixels = build_and_render(&loaded.scene, &settings, None)
        .unwrap()
        .0
        .pixels;
    crate::common::to_bytes(&pixels)
}

fn load(path: &Path) -> Loaded {
    format::load(path).unwrap_or_else(|e| panic!("{e}"))
}

const FLAT: &str = "AMBIENT 1 DIFFUSE 0 SPECULAR 0 OPACITY 1";

/// A scene of every object kind, in flat textures (each pixel is its object's colour).
fn flat_scene(projection: &str, zoom: f32) -> String {
    format!(
        "# silhouettes\nBEGIN_SCENE\nRESOLUTION 97 71\nSHADER_MODE MEDIUM END_SHADER_MODE\n\
         CAMERA {projection} ZOOM {zoom} ASPECTRATIO 1 ANTIALIASING 0 RAYDEPTH 4\n\
         CENTER 0.013 0.021 -3 VIEWDIR 0.05 -0.03 1 UPDIR 0.1 1 0 END_CAMERA\n\
         BACKGROUND 0 0 0\n\
         TEXDEF red {FLAT} COLOR 1 0 0 TEXFUNC 0\nTEXALIAS crimson red\n\
         Sphere Center -0.61 0.37 0.2 Rad 0.33 red\n\
         Sphere Center 0.52 0.48 0.7 Rad 0.41 Texture {FLAT} Phong Plastic 0.5 Phong_size 40 Color 0 1 0 TexFunc 0\n\
         FCylinder Base -0.9 -0.5 0.1 Apex 0.3 -0.23 0.9 Rad 0.11 crimson\n\
         Ring Center 0.71 -0.45 0.3 Normal 0.3 0.5 -1 Inner 0.1 Outer 0.29 Texture {FLAT} Color 0 0 1 TexFunc 0\n\
         Tri V0 -0.2 0.9 0.4 V1 0.25 0.75 0.5 V2 -0.05 0.35 0.3 Texture {FLAT} Color 1 1 0 TexFunc 0\n\
         STri V0 0.1 -0.9 0 V1 0.45 -0.8 0.2 V2 0.3 -0.5 0.1 N0 0 0 -1 N1 0 0.1 -1 N2 0.1 0 -1 red\n\
         VertexArray Numverts 4\nCoords\n-0.95 0.95 1.5\n-0.55 0.97 1.5\n-0.57 0.62 1.4\n-0.93 0.6 1.6\n\
         Normals\n0 0 -1\n0 0 -1\n0 0 -1\n0 0 -1\nTexture {FLAT} Color 1 0 1 TexFunc 0\n\
         TriMesh 2\n0 1 2\n0 2 3\nEnd_VertexArray\n\
         End_Scene\n"
    )
}

#[test]
fn flat_silhouettes_match_tachyon_pixel_for_pixel() {
    if !tachyon_available() {
        return;
    }
    let dir = TempDir::new("flat");
    for (projection, zoom) in [
        ("", 0.9),
        ("PROJECTION PERSPECTIVE", 1.3),
        ("PROJECTION ORTHOGRAPHIC", 0.35),
    ] {
        let path = dir.write("flat.dat", flat_scene(projection, zoom));
        let (w, h, expected) = tachyon_image(&dir, &path);
        let loaded = load(&path);
        assert_eq!((loaded.scene.width, loaded.scene.height), (w, h));
        let got = lucent_image(&loaded);
        let mut differing = Vec::new();
        let mut covered = 0;
        for (i, (a, b)) in got.iter().zip(&expected).enumerate() {
            covered += (*b != [0, 0, 0]) as usize;
            // Flat colours are 0 or 1 per channel: equal bytes, or the same silhouette.
            if a != b {
                differing.push((i as u32 % w, i as u32 / w, *a, *b));
            }
        }
        assert!(
            covered > 400,
            "{projection}: the objects cover {covered} pixels"
        );
        assert!(
            differing.is_empty(),
            "{projection} zoom {zoom}: {} pixels differ: {:?}",
            differing.len(),
            &differing[..differing.len().min(12)]
        );
    }
}

/// Per-vertex colours (VCSTRI and a vertex array's COLORS) in flat textures: both renderers
/// interpolate the colours barycentrically, so the bytes agree up to rounding (1 of 255, a
/// truncation against a rounding) away from the silhouettes, which must match exactly.
#[test]
fn vertex_colours_match_tachyon() {
    if !tachyon_available() {
        return;
    }
    let dir = TempDir::new("vertex-colours");
    let scene = format!(
        "BEGIN_SCENE\nRESOLUTION 64 48\nCAMERA ZOOM 1 ASPECTRATIO 1 ANTIALIASING 0 RAYDEPTH 4\n\
         CENTER 0 0 -3 VIEWDIR 0 0 1 UPDIR 0 1 0 END_CAMERA\nBACKGROUND 0 0 0\n\
         VCSTri V0 -0.9 -0.6 0 V1 0.1 -0.6 0 V2 -0.4 0.6 0 N0 0 0 -1 N1 0 0 -1 N2 0 0 -1 \
         C0 1 0 0 C1 0 1 0 C2 0 0 1 {FLAT} VCST\n\
         VertexArray Numverts 4\nCoords\n0.2 -0.6 0\n0.9 -0.6 0\n0.9 0.6 0\n0.2 0.6 0\n\
         Normals\n0 0 -1\n0 0 -1\n0 0 -1\n0 0 -1\nColors\n1 1 0\n0 1 1\n1 0 1\n0.2 0.2 0.2\n\
         Texture {FLAT} Color 1 1 1 TexFunc 0\nTriMesh 2\n0 1 2\n0 2 3\nEnd_VertexArray\nEnd_Scene\n"
    );
    let path = dir.write("colours.dat", scene);
    let (_, _, expected) = tachyon_image(&dir, &path);
    let loaded = load(&path);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let got = lucent_image(&loaded);
    let covered = expected.iter().filter(|p| **p != [0, 0, 0]).count();
    assert!(covered > 300, "{covered}");
    let silhouettes = got
        .iter()
        .zip(&expected)
        .filter(|(a, b)| (**a == [0, 0, 0]) != (**b == [0, 0, 0]))
        .count();
    assert_eq!(silhouettes, 0);
    let (differing, largest) = crate::common::count_differing(&got, &expected, 1);
    assert_eq!(differing, 0, "largest difference {largest}");
}

#[test]
fn the_molecule_example_matches_tachyon_within_the_tolerance() {
    if !tachyon_available() {
        return;
    }
    let dir = TempDir::new("molecule");
    let path = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/molecule.dat"
    ));
    let (w, h, expected) = tachyon_image(&dir, &path);
    let loaded = load(&path);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    assert_eq!((loaded.scene.width, loaded.scene.height), (w, h));
    let got = lucent_image(&loaded);
    // The same model (ambient, Lambert diffuse and a Blinn highlight from two directional
    // lights, no shadows in MEDIUM mode) evaluated in single precision by both: values differ by
    // rounding, at most 2 of 255 (a truncation against a rounding, plus float noise). Pixels
    // whose sample grazes a silhouette (within rounding of the edge) may differ entirely: a few.
    let (differing, largest) = crate::common::count_differing(&got, &expected, 2);
    let covered = expected.iter().filter(|p| **p != [0, 0, 0]).count();
    assert!(covered > 2000, "{covered}");
    assert!(
        differing <= 3,
        "{differing} of {covered} pixels differ by more than 2 (largest {largest})"
    );
}

#[test]
fn the_molecule_example_loads_with_its_objects() {
    let path = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/molecule.dat"
    ));
    let loaded = load(&path);
    // 12 atoms, 12 bonds; two textures (carbon, hydrogen) shared by every object.
    assert_eq!(loaded.scene.shapes.len(), 24);
    assert_eq!(loaded.scene.materials.len(), 2);
    assert_eq!(loaded.scene.lights.len(), 2);
}

#[test]
fn gzip_and_include_read_the_same_objects() {
    let dir = TempDir::new("gzip");
    let inner = "Sphere Center 0 0 0 Rad 0.5 Texture AMBIENT 1 DIFFUSE 0 SPECULAR 0 OPACITY 1 COLOR 1 0 0 TEXFUNC 0\n";
    dir.write("part.dat", inner);
    let head = "BEGIN_SCENE RESOLUTION 8 8\nCAMERA ZOOM 1 ASPECTRATIO 1 ANTIALIASING 0 RAYDEPTH 3 CENTER 0 0 -3 VIEWDIR 0 0 1 UPDIR 0 1 0 END_CAMERA\n";
    let whole = dir.write("whole.dat", format!("{head}{inner}END_SCENE\n"));
    let included = dir.write(
        "included.dat",
        format!("{head}INCLUDE part.dat\nEND_SCENE\n"),
    );
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    std::io::Write::write_all(&mut encoder, format!("{head}{inner}END_SCENE\n").as_bytes())
        .unwrap();
    let gz = dir.write("whole.dat.gz", encoder.finish().unwrap());
    let shapes = |p: &Path| format!("{:?}", load(p).scene.shapes);
    assert_eq!(shapes(&whole), shapes(&included));
    assert_eq!(shapes(&whole), shapes(&gz));
    assert_eq!(load(&whole).scene.shapes.len(), 1);
}

/// A VMD-style file of `objects` spheres and cylinders in four inline textures and two named
/// ones, with a light, a redefinition and a background half-way.
fn large_scene(objects: usize) -> String {
    let mut text = String::from(
        "BEGIN_SCENE RESOLUTION 8 8\nCAMERA ZOOM 1 ASPECTRATIO 1 ANTIALIASING 0 RAYDEPTH 3 CENTER 0 0 -3 VIEWDIR 0 0 1 UPDIR 0 1 0 END_CAMERA\n\
         TexDef a AMBIENT 1 DIFFUSE 0 SPECULAR 0 OPACITY 1 COLOR 1 1 0 TEXFUNC 0\n",
    );
    for k in 0..objects {
        let x = k as f32 * 0.001;
        if k == objects / 2 {
            text.push_str("TexDef a AMBIENT 1 DIFFUSE 0 SPECULAR 0 OPACITY 1 COLOR 0 1 1 TEXFUNC 0\nBackground 0.1 0.1 0.1\n");
        }
        if k % 1000 == 0 {
            text.push_str(&format!("Light Center {x} 2 -3 Rad 0 Color 1 1 1\n"));
        }
        let texture = if k % 5 == 0 {
            "a".to_string()
        } else {
            format!(
                "Texture\n  Ambient 0 Diffuse 0.65 Specular 0 Opacity 1\n  Phong Plastic 0.5 Phong_size 40 Color {} 0.5 0.5 TexFunc 0\n",
                k % 4
            )
        };
        if k % 2 == 0 {
            text.push_str(&format!(
                "Sphere \n  Center {x:.4} 0.1 0.2 \n   Rad 0.3 \n{texture}\n"
            ));
        } else {
            text.push_str(&format!(
                "FCylinder\n  Base {x:.4} 0 0\n  Apex {x:.4} 1 0\n  Rad 0.1\n{texture}\n"
            ));
        }
    }
    text.push_str("END_SCENE\n");
    text
}

#[test]
fn a_large_file_is_the_same_scene_on_any_number_of_threads() {
    // About 4.8 MB: pieces on every core, and two chunks of the stream.
    let dir = TempDir::new("threads");
    let text = large_scene(40_000);
    assert!(text.len() > 4 << 20, "{}", text.len());
    let plain = dir.write("large.dat", &text);
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut encoder, text.as_bytes()).unwrap();
    let gz = dir.write("large.dat.gz", encoder.finish().unwrap());
    let look = |l: &Loaded| {
        format!(
            "{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}",
            l.scene.shapes,
            l.scene.shape_material,
            l.scene.materials,
            l.scene.lights,
            l.scene.background,
            l.warnings
        )
    };
    let alone = look(&load(&plain));
    let loaded = load(&plain);
    assert_eq!(loaded.scene.shapes.len(), 40_000);
    // The first half's named texture is yellow, the second half's cyan: 4 inline + 2 named.
    assert_eq!(loaded.scene.materials.len(), 6);
    assert_eq!(loaded.scene.lights.len(), 40);
    assert_eq!(loaded.scene.background, glam::Vec3::splat(0.1));
    let yellow = loaded.scene.shape_material[0] as usize;
    let cyan = loaded.scene.shape_material[39_995] as usize;
    assert_eq!(
        loaded.scene.materials[yellow].color,
        glam::Vec3::new(1.0, 1.0, 0.0)
    );
    assert_eq!(
        loaded.scene.materials[cyan].color,
        glam::Vec3::new(0.0, 1.0, 1.0)
    );
    for threads in [1, 2, 3, 5] {
        for path in [&plain, &gz] {
            let on_pool = lucent::threads::with_thread_pool(threads, || load(path)).unwrap();
            assert_eq!(
                look(&on_pool),
                alone,
                "{threads} threads, {}",
                path.display()
            );
        }
    }
    assert_eq!(look(&load(&gz)), alone);
}
