//! Resource limits: named bounds on everything in the input that nests or grows, and an estimate of
//! the memory a render will need, checked before anything large is allocated.
//!
//! Nothing here has scene syntax of its own: the limits bound what scene files and render settings
//! may ask for, and each refusal names the limit and its value. The command line's `--max-memory`
//! (bytes, with an optional `K`, `M`, `G` or `T` suffix) replaces [`default_max_memory`], which is
//! [`MEMORY_FRACTION`] of the physical memory in `/proc/meminfo` (or [`FALLBACK_MAX_MEMORY`] where
//! that cannot be read).

use crate::background::Backdrop;
use crate::film::FirstHit;
use crate::render::Settings;
use crate::scene::Scene;
use crate::shape::SeenGroups;
use crate::texture::{ColorSource, ColorTexture};
use glam::Vec3;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// Deepest chain of native scene files including one another.
pub const MAX_INCLUDE_DEPTH: usize = 64;
/// Deepest YAML/JSON nesting the native loader parses (CSG trees, groups and lists all nest in it,
/// so this also bounds CSG and group nesting within one file).
pub const MAX_YAML_DEPTH: usize = 200;
/// Deepest chain of definitions placing instances of other definitions.
pub const MAX_DEFINITION_DEPTH: usize = 64;
/// Most instances nested definitions may expand into at the top level.
pub const MAX_PLACED_INSTANCES: u64 = 1 << 24;
/// Deepest ray tree (the eye ray is depth 1): the integrator recurses once per level.
pub const MAX_RAY_DEPTH: u32 = 1000;
/// Deepest nesting of parentheses, calls and unary operators in an isosurface expression.
pub const MAX_EXPRESSION_NESTING: usize = 200;
/// Most pixels an image may have, in every reader and front end (a 32k x 32k image is about
/// 12 GiB of float RGB).
pub const MAX_PIXELS: u64 = 1 << 30;
/// Share of physical memory a render may plan to use by default: numerator, denominator.
pub const MEMORY_FRACTION: (u64, u64) = (3, 4);
/// The default memory limit where the physical memory cannot be read.
pub const FALLBACK_MAX_MEMORY: u64 = 4 << 30;

/// A request over a limit; the message names the limit and its value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LimitError {
    #[error("max depth {value} exceeds the ray depth limit MAX_RAY_DEPTH = {MAX_RAY_DEPTH}")]
    RayDepth { value: u32 },
    #[error("{width} x {height} is too many pixels: the limit MAX_PIXELS is {MAX_PIXELS}")]
    Pixels { width: u32, height: u32 },
    #[error(
        "the render would need about {} ({}), over the memory limit of {} (--max-memory{}); lower the resolution, the AOVs or the geometry, or raise --max-memory",
        format_bytes(*needed),
        estimate_parts,
        format_bytes(*limit),
        if *from_physical { ", default: 3/4 of physical memory" } else { "" }
    )]
    Memory {
        needed: u64,
        limit: u64,
        /// Where the bytes go, e.g. "image 12 GiB, geometry 1 MiB".
        estimate_parts: String,
        from_physical: bool,
    },
}

/// Bytes a render is expected to need, by what holds them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// The film (colour and coverage), the AOV buffers, the per-tile results gathered before the
    /// film is filled, and the encoded output image.
    pub image: u64,
    /// Shapes and what they hold: meshes, polygons, height-field grids, CSG trees, groups.
    pub geometry: u64,
    /// The top-level BVH's build and nodes.
    pub bvh: u64,
    /// Decoded texture and environment images.
    pub textures: u64,
}

impl MemoryEstimate {
    pub fn total(&self) -> u64 {
        self.image
            .saturating_add(self.geometry)
            .saturating_add(self.bvh)
            .saturating_add(self.textures)
    }

    fn parts(&self) -> String {
        format!(
            "image {}, geometry {}, BVH {}, textures {}",
            format_bytes(self.image),
            format_bytes(self.geometry),
            format_bytes(self.bvh),
            format_bytes(self.textures)
        )
    }
}

/// Bytes per pixel of the film, the AOVs switched on, the tile results and the output encoding.
fn image_bytes(settings: &Settings) -> u64 {
    let aovs = settings.aovs;
    let film = (std::mem::size_of::<Vec3>() + std::mem::size_of::<f32>()) as u64
        + 4 * aovs.depth as u64
        + 12 * aovs.normal as u64
        + 12 * aovs.albedo as u64
        + 4 * aovs.id as u64;
    // Tiles are gathered whole before the film is filled: colour, coverage and first hit again.
    let tiles = (std::mem::size_of::<Vec3>() + std::mem::size_of::<f32>()) as u64
        + if aovs.any() {
            std::mem::size_of::<FirstHit>() as u64
        } else {
            0
        };
    // The encoder's buffer: at most 4 float channels (EXR) per layer, as large as the film.
    let encoded = film;
    let pixels = settings.width as u64 * settings.height as u64;
    pixels.saturating_mul(film + tiles + encoded)
}

/// Estimates the memory a render of `scene` with `settings` needs, from the sizes of the buffers
/// and structures it builds; the scene itself (already loaded) is included, since it stays alive.
pub fn estimate_memory(scene: &Scene, settings: &Settings) -> MemoryEstimate {
    let mut seen = SeenGroups::new();
    let shapes = scene.shapes.len() as u64;
    let geometry = shapes * std::mem::size_of::<crate::shape::Shape>() as u64
        + scene
            .shapes
            .iter()
            .map(|s| s.heap_bytes(&mut seen) as u64)
            .sum::<u64>()
        + 8 * shapes; // material and id per shape

    // A thin cone may be bounded by several boxes, each a reference with its own slot (a copy
    // of the shape, its index and material): at most one extra per shape in all.
    let cones = scene
        .shapes
        .iter()
        .filter(|s| matches!(s, crate::shape::Shape::Cone(_)))
        .count() as u64;
    let extra = (cones * (crate::shape::MAX_CONE_PIECES as u64 - 1)).min(shapes);
    let per_reference = crate::accel::BUILD_BYTES_PER_PRIMITIVE as u64
        + std::mem::size_of::<crate::shape::Shape>() as u64
        + 8;
    let bvh = shapes * crate::accel::BUILD_BYTES_PER_PRIMITIVE as u64 + extra * per_reference;
    MemoryEstimate {
        image: image_bytes(settings),
        geometry,
        bvh,
        textures: texture_bytes(scene),
    }
}

/// Decoded images the scene holds: the environment map and every image a material reads (image
/// colours, image patterns behind scalar and colour textures, height maps), each shared image
/// once.
fn texture_bytes(scene: &Scene) -> u64 {
    use crate::texture::image::TextureImage;
    use crate::texture::{BumpKind, Pattern, PlacedPattern, ScalarSource};
    let mut seen = std::collections::HashSet::new();
    let mut total = 0u64;
    if let Backdrop::Environment(map) = &scene.backdrop {
        total += std::mem::size_of_val(map.pixels.as_slice()) as u64;
    }
    let pixel = std::mem::size_of::<Vec3>() as u64;
    let mut add_image = |image: &std::sync::Arc<TextureImage>, total: &mut u64| {
        if seen.insert(std::sync::Arc::as_ptr(image)) {
            let (w, h) = image.size();
            *total += w as u64 * h as u64 * pixel;
        }
    };
    let placed = |p: &PlacedPattern| p.pattern.clone();
    for material in &scene.materials {
        let Some(textures) = &material.textures else {
            continue;
        };
        // Patterns and images reachable from the material, walked without recursion.
        let mut patterns: Vec<Pattern> = Vec::new();
        let mut images: Vec<std::sync::Arc<TextureImage>> = Vec::new();
        let mut colors: Vec<&ColorSource> = [
            &textures.color,
            &textures.reflection_color,
            &textures.emission,
        ]
        .into_iter()
        .flatten()
        .collect();
        while let Some(source) = colors.pop() {
            let ColorSource::Texture(texture) = source else {
                continue;
            };
            match &**texture {
                ColorTexture::Image { image, .. } => images.push(image.clone()),
                ColorTexture::Pair {
                    pattern,
                    first,
                    second,
                } => {
                    patterns.push(placed(pattern));
                    colors.extend([first, second]);
                }
                ColorTexture::Layers(layers) => colors.extend(layers.iter().map(|(c, _)| c)),
                ColorTexture::Mapped { pattern, .. } => patterns.push(placed(pattern)),
            }
        }
        for source in [
            &textures.ambient,
            &textures.diffuse,
            &textures.specular,
            &textures.shininess,
            &textures.reflection,
            &textures.transmission,
        ]
        .into_iter()
        .flatten()
        {
            if let ScalarSource::Texture(texture) = source {
                patterns.push(placed(&texture.pattern));
            }
        }
        if let Some(bump) = &textures.bump {
            if let BumpKind::Image(pattern) = &bump.kind {
                patterns.push(pattern.clone());
            }
        }
        for pattern in patterns {
            if let Pattern::Image { image, .. } = pattern {
                images.push(image);
            }
        }
        for image in &images {
            add_image(image, &mut total);
        }
    }
    total
}

/// Refuses settings over the ray depth or pixel limits, or an image whose buffers alone exceed
/// the memory limit: what can be checked without the scene, before the film is allocated.
pub fn check_settings(settings: &Settings) -> Result<(), LimitError> {
    if settings.max_depth > MAX_RAY_DEPTH {
        return Err(LimitError::RayDepth {
            value: settings.max_depth,
        });
    }
    if settings.width as u64 * settings.height as u64 > MAX_PIXELS {
        return Err(LimitError::Pixels {
            width: settings.width,
            height: settings.height,
        });
    }
    let image = MemoryEstimate {
        image: image_bytes(settings),
        ..Default::default()
    };
    check_estimate(&image, max_memory())
}

/// Refuses a render of `scene` with `settings` whose estimate exceeds the memory limit.
pub fn check_render(scene: &Scene, settings: &Settings) -> Result<MemoryEstimate, LimitError> {
    check_settings(settings)?;
    let estimate = estimate_memory(scene, settings);
    check_estimate(&estimate, max_memory())?;
    Ok(estimate)
}

/// Refuses an estimate over `limit` bytes.
pub fn check_estimate(estimate: &MemoryEstimate, limit: u64) -> Result<(), LimitError> {
    let needed = estimate.total();
    if needed > limit {
        return Err(LimitError::Memory {
            needed,
            limit,
            estimate_parts: estimate.parts(),
            from_physical: MAX_MEMORY.load(Ordering::Relaxed) == 0,
        });
    }
    Ok(())
}

/// 0: not set, use the default.
static MAX_MEMORY: AtomicU64 = AtomicU64::new(0);

/// Sets the memory limit renders are checked against (the command line's `--max-memory`); `None`
/// goes back to [`default_max_memory`].
pub fn set_max_memory(bytes: Option<u64>) {
    MAX_MEMORY.store(bytes.map_or(0, |b| b.max(1)), Ordering::Relaxed);
}

/// The memory limit renders are checked against.
pub fn max_memory() -> u64 {
    match MAX_MEMORY.load(Ordering::Relaxed) {
        0 => default_max_memory(),
        set => set,
    }
}

/// [`MEMORY_FRACTION`] of the physical memory, or [`FALLBACK_MAX_MEMORY`] where it is unknown.
pub fn default_max_memory() -> u64 {
    static DEFAULT: OnceLock<u64> = OnceLock::new();
    *DEFAULT.get_or_init(|| {
        let total = std::fs::read_to_string("/proc/meminfo")
            .ok()
            .and_then(|text| physical_memory_from_meminfo(&text));
        fraction_of(total)
    })
}

fn fraction_of(total: Option<u64>) -> u64 {
    let (numerator, denominator) = MEMORY_FRACTION;
    total.map_or(FALLBACK_MAX_MEMORY, |t| t / denominator * numerator)
}

/// Physical memory in bytes from the text of `/proc/meminfo` (its `MemTotal:` line, in kB).
pub fn physical_memory_from_meminfo(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let mut words = line["MemTotal:".len()..].split_whitespace();
    let value: u64 = words.next()?.parse().ok()?;
    let unit = match words.next() {
        Some("kB") | Some("KB") | Some("kb") => 1024,
        None => 1,
        Some(_) => return None,
    };
    value.checked_mul(unit).filter(|&b| b > 0)
}

/// Parses a byte count such as `8G`, `512M`, `1.5G` or `1000000` (binary multiples).
pub fn parse_bytes(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let (number, multiplier) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let shift = match c.to_ascii_uppercase() {
                'K' => 10,
                'M' => 20,
                'G' => 30,
                'T' => 40,
                'B' => 0,
                _ => return Err(format!("unknown unit `{c}` in `{text}`: use K, M, G or T")),
            };
            (&t[..i], (1u64 << shift) as f64)
        }
        _ => (t, 1.0),
    };
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a byte count such as 8G or 512M"))?;
    let bytes = value * multiplier;
    if !(bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(format!("`{text}` is not a positive byte count"));
    }
    Ok(bytes as u64)
}

/// Bytes in binary units with one decimal, e.g. `1.5 GiB`.
pub fn format_bytes(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use crate::film::AovSet;
    use crate::shape::{Shape, Sphere, Triangle};

    fn settings(width: u32, height: u32) -> Settings {
        Settings {
            width,
            height,
            spp: 1,
            max_depth: 5,
            threads: 1,
            seed: 0,
            aovs: AovSet::default(),
        }
    }

    fn scene() -> Scene {
        Scene::new(
            Camera::look_at(Vec3::new(0.0, -5.0, 0.0), Vec3::ZERO, Vec3::Z, 40.0).unwrap(),
            8,
            8,
        )
    }

    #[test]
    fn meminfo_total_is_read_in_kibibytes() {
        let text = "MemTotal:       16318412 kB\nMemFree:         1234 kB\n";
        assert_eq!(physical_memory_from_meminfo(text), Some(16318412 * 1024));
        assert_eq!(physical_memory_from_meminfo("MemFree: 1 kB\n"), None);
        assert_eq!(physical_memory_from_meminfo("MemTotal: lots kB\n"), None);
        assert_eq!(physical_memory_from_meminfo("MemTotal: 0 kB\n"), None);
        // 3/4 of 16 GiB, and the fallback when unknown.
        assert_eq!(fraction_of(Some(16 << 30)), 12 << 30);
        assert_eq!(fraction_of(None), FALLBACK_MAX_MEMORY);
    }

    #[test]
    fn the_default_limit_is_below_physical_memory() {
        let limit = default_max_memory();
        assert!(limit > 0);
        if let Some(total) = std::fs::read_to_string("/proc/meminfo")
            .ok()
            .and_then(|t| physical_memory_from_meminfo(&t))
        {
            assert!(limit < total && limit >= total / 2, "{limit} of {total}");
        }
    }

    #[test]
    fn byte_counts_parse_with_binary_suffixes() {
        assert_eq!(parse_bytes("1000"), Ok(1000));
        assert_eq!(parse_bytes("8G"), Ok(8 << 30));
        assert_eq!(parse_bytes("512m"), Ok(512 << 20));
        assert_eq!(parse_bytes("1.5K"), Ok(1536));
        assert_eq!(parse_bytes("2T"), Ok(2 << 40));
        for bad in ["", "G", "-1G", "0", "8X", "nanG", "1e30T"] {
            assert!(parse_bytes(bad).is_err(), "{bad}");
        }
        assert_eq!(format_bytes(512), "512 bytes");
        assert_eq!(format_bytes(3 << 29), "1.5 GiB");
    }

    #[test]
    fn image_estimate_grows_with_pixels_and_aovs() {
        let plain = image_bytes(&settings(100, 50));
        // At least the film itself: 12 bytes of colour and 4 of coverage per pixel, twice (tiles).
        assert!(plain >= 5000 * 32, "{plain}");
        assert!(plain <= 5000 * 80, "{plain}");
        assert_eq!(image_bytes(&settings(200, 50)), 2 * plain);
        let mut with_aovs = settings(100, 50);
        with_aovs.aovs = AovSet::parse("depth,normal,albedo,id").unwrap();
        // The four AOVs add 32 bytes per pixel to the film, plus the first hits of the tiles.
        assert!(image_bytes(&with_aovs) >= plain + 5000 * 64);
    }

    #[test]
    fn a_huge_image_is_refused_before_allocation_naming_the_limit() {
        let huge = settings(100_000, 100_000);
        let error = check_settings(&huge).unwrap_err();
        assert!(error.to_string().contains("MAX_PIXELS"), "{error}");
        // Under the pixel limit but over a small memory limit: the memory message, with both sizes.
        let estimate = MemoryEstimate {
            image: image_bytes(&settings(30_000, 30_000)),
            ..Default::default()
        };
        let error = check_estimate(&estimate, 1 << 30).unwrap_err();
        let message = error.to_string();
        assert!(
            message.contains("1.0 GiB") && message.contains("--max-memory"),
            "{message}"
        );
        assert!(message.contains("image "), "{message}");
        assert!(check_estimate(&estimate, u64::MAX).is_ok());
    }

    #[test]
    fn an_absurd_ray_depth_is_refused_naming_the_limit() {
        let mut s = settings(4, 4);
        s.max_depth = 1_000_000_000;
        let message = check_settings(&s).unwrap_err().to_string();
        assert!(
            message.contains("MAX_RAY_DEPTH") && message.contains("1000000000"),
            "{message}"
        );
        s.max_depth = MAX_RAY_DEPTH;
        assert!(check_settings(&s).is_ok());
    }

    #[test]
    fn geometry_and_bvh_estimates_count_every_shape() {
        let mut scene = scene();
        let empty = estimate_memory(&scene, &settings(8, 8));
        for i in 0..1000 {
            let x = i as f32;
            scene.add_shape(
                Shape::Sphere(Sphere::new(Vec3::new(x, 0.0, 0.0), 0.5)),
                0,
                i,
            );
        }
        let spheres = estimate_memory(&scene, &settings(8, 8));
        let shape = std::mem::size_of::<Shape>() as u64;
        assert!(spheres.geometry - empty.geometry >= 1000 * shape);
        // A BVH has about 2n binary nodes of 32 bytes while it is built.
        assert!(spheres.bvh - empty.bvh >= 1000 * 64, "{}", spheres.bvh);
        // Triangles with normals hold their attributes on the heap.
        let mut meshed = scene.clone();
        for i in 0..1000 {
            let o = Vec3::new(i as f32, 0.0, 0.0);
            let t = Triangle::new(o, o + Vec3::X, o + Vec3::Y)
                .unwrap()
                .with_normals([Vec3::Z; 3]);
            meshed.add_shape(Shape::Triangle(t), 0, 0);
        }
        let meshed = estimate_memory(&meshed, &settings(8, 8));
        assert!(meshed.geometry - spheres.geometry >= 1000 * (shape + 36));
    }
}
