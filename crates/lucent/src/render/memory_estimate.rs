//! The memory a render will need, estimated from the sizes of the buffers and structures it
//! builds (film, AOVs, tiles, encoder; shapes, BVH; decoded textures), and checked against the
//! memory limit ([`crate::limits::max_memory`]) before anything large is allocated.

use super::settings::Settings;
use crate::background::Backdrop;
use crate::film::FirstHit;
use crate::limits::{
    format_bytes, max_memory, max_memory_is_default, LimitError, MAX_PIXELS, MAX_RAY_DEPTH,
};
use crate::scene::Scene;
use crate::shape::SeenGroups;
use crate::texture::{ColorSource, ColorTexture};
use glam::Vec3;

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
        + 4 * aovs.id as u64
        + 4 * aovs.variance as u64;
    // Tiles are gathered whole before the film is filled: colour, coverage and first hit again.
    let tiles = (std::mem::size_of::<Vec3>() + std::mem::size_of::<f32>()) as u64
        + 4 * aovs.variance as u64
        + if aovs.first_hit() {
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
                ColorTexture::VertexColors => {}
                ColorTexture::Product(a, b) => colors.extend([a, b]),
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
        if let Some(map) = &textures.normal_map {
            images.push(map.image.clone());
        }
        for pattern in patterns {
            match pattern {
                Pattern::Image { image, .. }
                | Pattern::Coverage {
                    image: Some((image, _)),
                    ..
                } => images.push(image),
                _ => {}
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
            from_physical: max_memory_is_default(),
        });
    }
    Ok(())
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
            integrator: Default::default(),
            path: Default::default(),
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
