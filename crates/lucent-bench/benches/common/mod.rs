//! Helpers shared by the benchmarks: seeded random points and directions, and the shared scenes.
//!
//! Included by each bench with `mod common;` (cargo does not build `benches/common/` as a bench of
//! its own). Not every bench uses every helper.
#![allow(dead_code)]

use lucent::geometry::Aabb;
use lucent::rng::Rng;
use lucent::Vec3;
use std::path::PathBuf;

/// Uniformly distributed unit vector.
pub fn random_unit(rng: &mut Rng) -> Vec3 {
    rng.unit_vector()
}

/// Uniform point in the box `[min, max]`.
pub fn random_in_box(rng: &mut Rng, min: Vec3, max: Vec3) -> Vec3 {
    rng.in_box(min, max)
}

/// Seeded Fisher-Yates shuffle.
pub fn shuffle<T>(rng: &mut Rng, items: &mut [T]) {
    for i in (1..items.len()).rev() {
        items.swap(i, rng.next_u32() as usize % (i + 1));
    }
}

/// The shared scenes directory (`shared/scenes/spd` beside the repository).
pub fn spd_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/scenes/spd"
    ))
}

/// Loads a scene below [`spd_dir`], or prints why not and returns None (the benchmark is skipped).
pub fn load_spd(relative: &str) -> Option<lucent::scene::Scene> {
    let path = spd_dir().join(relative);
    if !path.exists() {
        eprintln!(
            "skipping benchmarks on {relative}: {} not found",
            path.display()
        );
        return None;
    }
    match lucent::format::load(&path) {
        Ok(loaded) => Some(loaded.scene),
        Err(e) => {
            eprintln!("skipping benchmarks on {relative}: {e}");
            None
        }
    }
}

/// Union of the bounds of the scene's bounded (finite) shapes.
pub fn finite_bounds(shapes: &[lucent::shape::Shape]) -> Aabb {
    shapes
        .iter()
        .map(|s| s.bounds())
        .filter(|b| b.is_finite() && !b.is_empty())
        .fold(Aabb::EMPTY, |a, b| a.union(b))
}
