//! A render's threads are gone when it returns. The nff fuzz target found the opposite: rayon
//! pools dropped at the end of each render let their threads exit later, and LeakSanitizer,
//! checking between two inputs, reported the exiting threads' memory as leaked. A library user
//! rendering frame after frame would see the same threads pile up for a moment after each call.
//! Threads are counted per process, so the test runs in a process of its own: the test binary
//! runs itself again with only this test (the other tests of the one test binary would start
//! and end threads of their own meanwhile).

use crate::common::build_and_render;
use lucent::format::nff;
use lucent::render::Settings;
use std::path::Path;

#[cfg(target_os = "linux")]
fn thread_count() -> usize {
    std::fs::read_dir("/proc/self/task")
        .expect("/proc/self/task lists this process's threads")
        .count()
}

/// Set in the process that runs the check.
#[cfg(target_os = "linux")]
const CHILD: &str = "LUCENT_THREAD_COUNT_CHILD";

#[cfg(target_os = "linux")]
#[test]
fn no_render_thread_outlives_its_render() {
    if std::env::var_os(CHILD).is_some() {
        return threads_end_with_their_render();
    }
    let name = "render_threads::no_render_thread_outlives_its_render";
    let run = std::process::Command::new(std::env::current_exe().expect("the test binary"))
        .args(["--exact", name, "--test-threads=1", "--nocapture"])
        .env(CHILD, "1")
        .output()
        .expect("the test binary runs again");
    let output =
        String::from_utf8_lossy(&run.stdout).into_owned() + &String::from_utf8_lossy(&run.stderr);
    assert!(
        run.status.success(),
        "the check failed in its own process:\n{output}"
    );
    assert!(
        output.contains("1 passed"),
        "the check did not run:\n{output}"
    );
}

#[cfg(target_os = "linux")]
fn threads_end_with_their_render() {
    let text = b"v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 0.01\nresolution 16 16\n\
b 0.1 0.1 0.1\nl 3 4 -5\nf 0.8 0.6 0.4 0.7 0.3 10 0 0\ns 0 0 0 1\ns 1.5 0 1 0.5\n";
    let loaded = nff::parse(text, Path::new("threads.nff")).expect("the scene parses");
    let before = thread_count();
    for threads in [1, 2, 3, 5] {
        let mut settings = Settings::for_scene(&loaded.scene);
        settings.threads = threads;
        let (film, report) = build_and_render(&loaded.scene, &settings, None).expect("renders");
        // The render ran on the pool it was given, and its image is real.
        assert_eq!(report.threads, threads as u64);
        assert!(film.pixels.iter().any(|p| p.max_element() > 0.0));
        assert_eq!(
            thread_count(),
            before,
            "threads still alive right after a {threads}-thread render returned"
        );
    }
    // Inside a pool of the size asked (the command line's), the render runs on it: no second
    // pool's threads start.
    let mut settings = Settings::for_scene(&loaded.scene);
    settings.threads = 3;
    let inside = lucent::threads::with_thread_pool(3, || {
        let (_, report) = build_and_render(&loaded.scene, &settings, None).expect("renders");
        (report.threads, thread_count())
    })
    .expect("a pool starts");
    assert_eq!(
        inside,
        (3, before + 3),
        "one pool of 3, and the render on it"
    );
    assert_eq!(thread_count(), before, "the pool's threads are joined");
}
