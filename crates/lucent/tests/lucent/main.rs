//! The library's integration tests: one binary (a link per test binary was most of the test build), a module per topic.

mod animation;
mod architecture;
mod bvh_vs_brute_force;
mod common;
mod determinism;
mod gltf;
mod gltf_alpha;
mod gltf_convert;
mod gltf_emission;
mod gltf_textures;
mod lights;
mod materials;
mod mitsuba;
mod mutation_fuzz;
mod native_format;
mod numerical_stress;
mod partial_render;
mod path_materials;
mod path_tracing;
mod ply;
mod render_threads;
mod resource_limits;
mod sampling_and_output;
mod scale_invariance;
mod spd_reference;
mod tachyon;
