//! Empty on purpose: a build script is what lets `[build-dependencies]` in Cargo.toml pin the
//! features of the proc-macro side (see the comment there), so that the test build reuses the
//! normal build's crates.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
}
