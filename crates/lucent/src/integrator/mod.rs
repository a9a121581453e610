//! Integrators: how the radiance of a camera ray is computed. [`whitted`] (the default) is
//! recursive ray tracing with the classic material; [`path`] is unidirectional path tracing with
//! next-event estimation and multiple importance sampling over the [`crate::bsdf`] BSDFs. Both
//! share the scene, its BVH, the textures and the pixel samplers; `Scene::integrator` chooses.

mod cutout;
mod frame;
pub mod path;
pub mod whitted;

pub use crate::film::FirstHit;
pub use path::PathTracer;
pub use whitted::{Context, Integrator};
