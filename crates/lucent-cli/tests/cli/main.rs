//! The command line's integration tests: one binary, a module per topic; each runs the built `lucent`.

mod animation;
mod commands;
mod formats;
mod gltf;
mod mitsuba;
mod preview;
mod tachyon;
mod temp_dir;
