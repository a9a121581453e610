//! Partial renders against the whole render they are parts of: regions equal the crop of the
//! full image and sample ranges merge to its bits (box, wide Gaussian and Mitchell filters,
//! thin lens, adaptive sampling); the merge refuses overlaps, gaps and other renders; a render
//! stopped part-way and resumed from its checkpoint equals the uninterrupted one.

use lucent::checkpoint;
use lucent::film::{Film, PixelSums};
use lucent::format;
use lucent::partial::{self, LoadedPart, PartError, PartInfo};
use lucent::render::{self, Job, Part, Region, Settings};
use lucent::scene::Scene;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

const OBJECTS: &str = "
lights:
  - ambient: { color: [0.2, 0.2, 0.2] }
  - point: { position: [3, -4, 6] }
  - sphere: { center: [-3, -2, 5], radius: 0.7, color: [0.5, 0.5, 0.5], samples: 2 }
objects:
  - plane: { normal: [0, 0, 1] }
    material: { color: [0.8, 0.7, 0.6] }
  - sphere: { center: [0, 0, 1], radius: 1 }
    material: { color: [0.9, 0.2, 0.1], reflection: 0.3, specular: 0.5 }
  - box: { min: [1.2, 1, 0], max: [2, 3, 1.5] }
";

/// The variants: (name, camera and image lines).
const VARIANTS: [(&str, &str); 4] = [
    (
        "box",
        "camera: { position: [0, -6, 2], look_at: [0, 0, 1], fov: 40 }
image: { width: 45, height: 37, spp: 6, filter: { kind: box } }",
    ),
    (
        "wide gaussian, thin lens",
        "camera: { position: [0, -6, 2], look_at: [0, 0, 1], fov: 40, aperture: 0.15 }
image: { width: 45, height: 37, spp: 6, filter: { kind: gaussian, radius: 2.6 }, alpha: true }",
    ),
    (
        "mitchell",
        "camera: { position: [0, -6, 2], look_at: [0, 0, 1], fov: 40 }
image: { width: 45, height: 37, spp: 6, filter: { kind: mitchell } }",
    ),
    (
        "adaptive",
        "camera: { position: [0, -6, 2], look_at: [0, 0, 1], fov: 40 }
image: { width: 45, height: 37, adaptive: { threshold: 0.05, depth: 2 } }",
    ),
];

fn scene(header: &str) -> Scene {
    let text = format!("{header}\n{OBJECTS}");
    format::native::load_text(&text, std::path::Path::new("test.yaml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

fn settings(scene: &Scene, threads: usize) -> Settings {
    Settings {
        threads,
        ..Settings::for_scene(scene)
    }
}

fn render_part(scene: &Scene, settings: &Settings, part: &Part) -> render::PartRender {
    render::render_scene(scene.clone(), settings, part, Job::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn bits(film: &Film) -> Vec<u32> {
    film.pixels
        .iter()
        .flat_map(|p| p.to_array())
        .chain(film.alpha.iter().copied())
        .map(f32::to_bits)
        .collect()
}

/// The crop of `film` to `region`, as a film of the region's size.
fn crop(film: &Film, region: Region) -> Film {
    let mut out = Film::new(region.width(), region.height(), Default::default());
    for y in region.y0..region.y1 {
        for x in region.x0..region.x1 {
            let from = (y * film.width + x) as usize;
            let to = ((y - region.y0) * region.width() + x - region.x0) as usize;
            out.pixels[to] = film.pixels[from];
            out.alpha[to] = film.alpha[from];
        }
    }
    out
}

const REGIONS: [Region; 5] = [
    Region {
        x0: 0,
        y0: 0,
        x1: 45,
        y1: 37,
    },
    // Not on the 16-pixel tile grid, crossing tile borders.
    Region {
        x0: 5,
        y0: 3,
        x1: 29,
        y1: 20,
    },
    // The bottom-right corner, a single column and a single pixel.
    Region {
        x0: 30,
        y0: 33,
        x1: 45,
        y1: 37,
    },
    Region {
        x0: 16,
        y0: 0,
        x1: 17,
        y1: 37,
    },
    Region {
        x0: 44,
        y0: 36,
        x1: 45,
        y1: 37,
    },
];

#[test]
fn regions_equal_the_crop_of_the_full_render() {
    for (name, header) in VARIANTS {
        let scene = scene(header);
        let s = settings(&scene, 2);
        let full = crate::common::build_and_render(&scene, &settings(&scene, 1), None)
            .unwrap()
            .0;
        for region in REGIONS {
            let part = Part {
                region,
                samples: 0..s.spp,
            };
            let done = render_part(&scene, &s, &part);
            assert!(done.complete && done.sums.is_none());
            assert_eq!(
                bits(&done.film),
                bits(&crop(&full, region)),
                "{name}: region {region:?} differs from the crop of the full render"
            );
        }
    }
}

/// Sample ranges 0..1, 1..4 and 4..6 of each region of a 2 x 2 split, merged, give the full
/// render's bits; through the EXR files as `lucent merge` reads them, too.
#[test]
#[allow(clippy::single_range_in_vec_init)]
fn sample_ranges_merge_to_the_full_render() {
    let dir = std::env::temp_dir().join(format!("lucent-partial-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, header) in &VARIANTS[..3] {
        let scene = scene(header);
        let s = settings(&scene, 2);
        let full = crate::common::build_and_render(&scene, &s, None).unwrap().0;
        // In memory: the whole image in three sample ranges.
        let mut sums = vec![PixelSums::default(); full.pixels.len()];
        for samples in [0..1, 1..4, 4..6] {
            let part = Part {
                region: Region::full(s.width, s.height),
                samples,
            };
            for (total, s) in sums
                .iter_mut()
                .zip(render_part(&scene, &s, &part).sums.unwrap())
            {
                total.merge(&s);
            }
        }
        let (pixels, alpha) = render::resolve(&sums);
        let merged_bits: Vec<u32> = pixels
            .iter()
            .flat_map(|p| p.to_array())
            .chain(alpha)
            .map(f32::to_bits)
            .collect();
        assert_eq!(
            merged_bits,
            bits(&full),
            "{name}: merged sample ranges differ"
        );
        // Through files: a 2 x 2 split with different sample splits per quarter, in any order.
        let (w, h) = (s.width, s.height);
        let quarters = [
            (
                Region {
                    x0: 0,
                    y0: 0,
                    x1: 20,
                    y1: 17,
                },
                vec![0..6],
            ),
            (
                Region {
                    x0: 20,
                    y0: 0,
                    x1: w,
                    y1: 17,
                },
                vec![0..2, 2..6],
            ),
            (
                Region {
                    x0: 0,
                    y0: 17,
                    x1: 20,
                    y1: h,
                },
                vec![3..6, 0..1, 1..3],
            ),
            (
                Region {
                    x0: 20,
                    y0: 17,
                    x1: w,
                    y1: h,
                },
                vec![5..6, 0..5],
            ),
        ];
        let mut parts = Vec::new();
        for (region, ranges) in quarters {
            for samples in ranges {
                let part = Part { region, samples };
                parts.push(write_and_read(&dir, &scene, &s, &part, 7));
            }
        }
        parts.reverse();
        let merged = partial::merge(&parts).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            bits(&merged.film),
            bits(&full),
            "{name}: merged files differ"
        );
        assert_eq!(merged.output, scene.output);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn write_and_read(
    dir: &std::path::Path,
    scene: &Scene,
    s: &Settings,
    part: &Part,
    hash: u64,
) -> LoadedPart {
    let done = render_part(scene, s, part);
    let r = part.region;
    let path: PathBuf = dir.join(format!(
        "part-{}-{}-{}-{}-{}-{}-{hash}.exr",
        r.x0, r.y0, r.x1, r.y1, part.samples.start, part.samples.end
    ));
    let info = PartInfo {
        width: s.width,
        height: s.height,
        region: r,
        samples: part.samples.clone(),
        spp: s.spp,
        scene_hash: hash,
        version: partial::VERSION.into(),
        output: scene.output,
    };
    partial::write_part(
        &path,
        &info,
        &done.film.pixels,
        &done.film.alpha,
        done.sums.as_deref(),
    )
    .unwrap();
    let loaded = partial::read_part(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.info, info);
    assert_eq!(loaded.sums, done.sums);
    loaded
}

#[test]
fn merge_refuses_overlaps_gaps_and_other_renders() {
    let dir = std::env::temp_dir().join(format!("lucent-partial-refuse-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = scene(VARIANTS[0].1);
    let s = settings(&scene, 2);
    let part = |x0, x1, samples| Part {
        region: Region {
            x0,
            y0: 0,
            x1,
            y1: s.height,
        },
        samples,
    };
    let left = write_and_read(&dir, &scene, &s, &part(0, 20, 0..6), 7);
    let right = write_and_read(&dir, &scene, &s, &part(20, 45, 0..6), 7);
    let wide_right = write_and_read(&dir, &scene, &s, &part(19, 45, 0..6), 7);
    let narrow_right = write_and_read(&dir, &scene, &s, &part(21, 45, 0..6), 7);
    let other = write_and_read(&dir, &scene, &s, &part(20, 45, 0..6), 8);
    let first_samples = write_and_read(&dir, &scene, &s, &part(20, 45, 0..4), 7);
    let late_samples = write_and_read(&dir, &scene, &s, &part(20, 45, 3..6), 7);
    assert!(partial::merge(&[left.clone(), right.clone()]).is_ok());
    match partial::merge(&[left.clone(), wide_right]) {
        Err(PartError::Overlap { x: 19, samples, .. }) => assert_eq!(samples, 0..6),
        other => panic!("expected an overlap at x 19, got {:?}", other.err()),
    }
    match partial::merge(&[left.clone(), narrow_right]) {
        Err(PartError::Gap {
            x: 20,
            x1: 21,
            samples,
            ..
        }) => assert_eq!(samples, 0..6),
        other => panic!("expected a gap at x 20, got {:?}", other.err()),
    }
    assert!(matches!(
        partial::merge(&[left.clone(), other]),
        Err(PartError::DifferentScene { .. })
    ));
    match partial::merge(&[left.clone(), first_samples.clone(), late_samples]) {
        Err(PartError::Overlap { samples, .. }) => assert_eq!(samples, 3..4),
        other => panic!("expected overlapping samples 3..4, got {:?}", other.err()),
    }
    match partial::merge(&[left, first_samples]) {
        Err(PartError::Gap { samples, x: 20, .. }) => assert_eq!(samples, 4..6),
        other => panic!("expected missing samples 4..6, got {:?}", other.err()),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Stops a render after a varying number of tiles (the stop flag is raised from the tile hook),
/// saves its checkpoint, resumes from it, and compares with the uninterrupted render; for a whole
/// image and for a region with a sample range.
#[test]
fn stopped_and_resumed_renders_equal_uninterrupted_ones() {
    let scene = scene(VARIANTS[1].1);
    let s = Settings {
        aovs: lucent::film::AovSet::parse("depth,id").unwrap(),
        // One thread, so that no tile starts after the stop flag is raised.
        ..settings(&scene, 1)
    };
    for part in [
        Part::whole(&s),
        Part {
            region: Region {
                x0: 3,
                y0: 5,
                x1: 40,
                y1: 30,
            },
            samples: 2..5,
        },
    ] {
        let reference = render_part(&scene, &s, &part);
        let identity = checkpoint::identity(1234, &part, s.aovs);
        let tiles = part.tiles().len();
        for stop_after in [0, 1, tiles / 2, tiles - 1] {
            let stop = AtomicBool::new(false);
            let finished = AtomicUsize::new(0);
            let hook = |_: &render::TileStore| {
                if finished.fetch_add(1, Ordering::SeqCst) + 1 >= stop_after {
                    stop.store(true, Ordering::SeqCst);
                }
            };
            if stop_after == 0 {
                stop.store(true, Ordering::SeqCst);
            }
            let job = Job {
                stop: Some(&stop),
                after_tile: Some(&hook),
                ..Job::default()
            };
            let stopped = render::render_scene(scene.clone(), &s, &part, job).unwrap();
            assert!(!stopped.complete, "stopping after {stop_after} of {tiles}");
            // With a hook the finished tiles keep their data (a checkpoint needs it).
            assert!(stopped.tiles.iter().flatten().all(|t| !t.pixels.is_empty()));
            let bytes = checkpoint::encode(identity, &stopped.tiles);
            let done = checkpoint::decode("c".as_ref(), &bytes, identity, &part).unwrap();
            assert_eq!(done.iter().filter(|t| t.is_some()).count(), stop_after);
            let job = Job {
                done,
                ..Job::default()
            };
            let resumed = render::render_scene(scene.clone(), &s, &part, job).unwrap();
            assert!(resumed.complete);
            // Without one, every tile is a finished marker whose pixels are only in the film.
            assert!(resumed
                .tiles
                .iter()
                .all(|t| t.as_ref().is_some_and(|t| t.pixels.is_empty())));
            assert_eq!(bits(&resumed.film), bits(&reference.film));
            assert_eq!(resumed.film.depth, reference.film.depth);
            assert_eq!(resumed.film.id, reference.film.id);
            assert_eq!(resumed.sums, reference.sums);
        }
    }
}

#[test]
fn parts_outside_the_image_or_its_samples_are_refused() {
    let scene = scene(VARIANTS[0].1);
    let s = settings(&scene, 1);
    let bad = [
        Part {
            region: Region {
                x0: 0,
                y0: 0,
                x1: 46,
                y1: 37,
            },
            samples: 0..6,
        },
        Part {
            region: Region {
                x0: 5,
                y0: 0,
                x1: 5,
                y1: 37,
            },
            samples: 0..6,
        },
        Part {
            region: Region::full(45, 37),
            samples: 0..7,
        },
        Part {
            region: Region::full(45, 37),
            samples: 3..3,
        },
    ];
    for part in bad {
        assert!(part.validate(&scene, &s).is_err(), "{part:?}");
    }
    // Adaptive sampling has no sample indices to split.
    let adaptive = self::scene(VARIANTS[3].1);
    let s = Settings {
        spp: 4,
        ..settings(&adaptive, 1)
    };
    let part = Part {
        region: Region::full(45, 37),
        samples: 0..2,
    };
    assert!(part.validate(&adaptive, &s).is_err());
}
