//! lucent: a fast, correct ray tracer, classic (Whitted) and physically based (path tracing).
//!
//! The renderer iterates over pixels: for each pixel it shoots a ray from the [`camera`] through the
//! pixel, finds the closest hit among the scene's [`shape`]s through a bounding volume hierarchy
//! ([`accel`]), and shades it ([`integrator`]: Whitted's recursion, or a path traced over the
//! [`bsdf`]s with light from [`emitters`]). Scenes are read by the readers in [`format`] into the
//! scene model ([`scene`]); [`render`] drives tiles over threads and [`image`] writes the result.

// `!(a > b)` is deliberate throughout: it is true for NaN, where `a <= b` is not.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accel;
pub mod background;
pub mod bsdf;
pub mod camera;
pub mod checkpoint;
pub mod dependencies;
pub mod distribution;
pub mod emitters;
pub mod expr;
pub mod film;
pub mod format;
pub mod geometry;
pub mod image;
pub mod integrator;
pub mod io;
pub mod light;
pub mod limits;
pub mod material;
pub mod memory;
pub mod partial;
pub mod render;
pub mod rng;
pub mod sampling;
pub mod scene;
pub mod sequence;
pub mod shape;
pub mod stats;
pub mod suggest;
pub mod texture;
pub mod threads;
pub mod transport;
pub mod word_hash;

pub use glam::Vec3;
