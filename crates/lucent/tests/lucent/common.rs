//! Helpers shared by the integration tests (each test module uses it as `crate::common`).
#![allow(dead_code)]

use lucent::format::{self, Loaded};
use lucent::Vec3;
use std::path::{Path, PathBuf};

/// `../shared/scenes/spd` beside the checkout, or None (with the skip message printed) when
/// `../shared` is absent.
pub fn spd_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/scenes/spd"
    ));
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "skipping: ../shared not found (looked for {})",
            dir.display()
        );
        None
    }
}

/// Loads `<spd>/<name>.nff`; panics with the loader's message on failure.
pub fn load_spd(dir: &Path, name: &str) -> Loaded {
    let path = dir.join(format!("{name}.nff"));
    format::load(&path).unwrap_or_else(|e| panic!("loading {}: {e}", path.display()))
}

/// Parses NFF text given in the test.
pub fn parse_nff(text: &str, name: &str) -> Loaded {
    format::nff::parse(text.as_bytes(), Path::new(name))
        .unwrap_or_else(|e| panic!("parsing {name}: {e}"))
}

/// The 8-bit RGB bytes the PNG writer would store for these pixels.
pub fn to_bytes(pixels: &[Vec3]) -> Vec<[u8; 3]> {
    use lucent::image::to_byte;
    pixels
        .iter()
        .map(|p| [to_byte(p.x), to_byte(p.y), to_byte(p.z)])
        .collect()
}

/// Largest per-channel difference of two 8-bit pixels.
pub fn channel_difference(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap()
}

/// How many pixels differ by more than `tolerance` in some channel, and the largest difference.
pub fn count_differing(a: &[[u8; 3]], b: &[[u8; 3]], tolerance: u8) -> (usize, u8) {
    assert_eq!(a.len(), b.len(), "images of different sizes");
    let mut count = 0;
    let mut largest = 0;
    for (&x, &y) in a.iter().zip(b) {
        let d = channel_difference(x, y);
        largest = largest.max(d);
        if d > tolerance {
            count += 1;
        }
    }
    (count, largest)
}

/// Bit patterns of linear pixels, for exact comparisons (NaN-safe, -0 distinct from +0).
pub fn pixel_bits(pixels: &[Vec3]) -> Vec<[u32; 3]> {
    pixels
        .iter()
        .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect()
}

/// Renders the whole of a copy of `scene` through the library's one-shot front door
/// (`render::render_scene`), as most tests want: the film and the report.
pub fn build_and_render(
    scene: &lucent::scene::Scene,
    settings: &lucent::render::Settings,
    progress: Option<lucent::render::Progress>,
) -> Result<(lucent::film::Film, lucent::stats::RenderReport), lucent::render::RenderError> {
    use lucent::render::{render_scene, Job, Part};
    let job = Job {
        progress,
        ..Job::default()
    };
    let done = render_scene(scene.clone(), settings, &Part::whole(settings), job)?;
    Ok((done.film, done.report))
}

/// A scratch directory of its own (process id and a counter in the name), removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> TempDir {
        static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("lucent-test-{}-{n}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap();
        TempDir(path)
    }

    /// Writes `data` to `name` in the directory; its path.
    pub fn write(&self, name: &str, data: impl AsRef<[u8]>) -> PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, data).unwrap();
        path
    }

    /// Writes `text` to `name` and loads it.
    pub fn load(&self, name: &str, text: &str) -> Loaded {
        format::load(&self.write(name, text)).unwrap()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Standard base64 with padding (data URIs in hand-made glTF files).
pub fn base64(bytes: &[u8]) -> String {
    const TABLE: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(TABLE[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}
