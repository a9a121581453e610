//! Links the `lucent` binary as a position-dependent executable on Linux with glibc: its
//! ~10,650 address relocations are then resolved by the linker instead of by the loader at
//! every start, which saves about 60 page faults and 0.3 ms a process (2% of the SPD's tetra,
//! whole process; `docs/performance.md`). The code itself is compiled as before (position
//! independent, which runs as well at a fixed address); only the binary loses address-space
//! randomisation of its own image. `LUCENT_PIE=1` keeps the platform's default.
fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=LUCENT_PIE");
    let target = |key: &str| std::env::var(key).unwrap_or_default();
    let keep_pie = std::env::var_os("LUCENT_PIE").is_some_and(|v| v == "1");
    if target("CARGO_CFG_TARGET_OS") == "linux"
        && target("CARGO_CFG_TARGET_ENV") == "gnu"
        && !keep_pie
    {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}
