//! A render's threads are gone when it returns. The nff fuzz target found the opposite: rayon
//! pools dropped at the end of each render let their threads exit later, and LeakSanitizer,
//! checking between two inputs, reported the exiting threads' memory as leaked. A library user
//! rendering frame after frame would see the same threads pile up for a moment after each call.
//! The tachyon fuzz target found the same of the readers' reader thread (a scope waits for a
//! thread's closure, not for the thread): the text readers now join it.
//! Threads are counted per process, so each test runs in a process of its own: the test binary
//! runs itself again with only that test (the other tests of the one test binary would start
//! and end threads of their own meanwhile).

use crate::common::build_and_render;
use lucent::format::{nff, tachyon};
use lucent::render::Settings;
use std::path::Path;

/// This process's threads, less those already in the kernel's exit path (PF_EXITING, 0x4, in
/// the flags field of `/proc/self/task/TID/stat`): a joined thread wakes its joiner before the
/// kernel unlists it, so on a loaded machine it may still be listed, exiting, right after the
/// join. A thread that has not finished (its thread-local destructors still running, the race
/// the tests are for) is still counted.
#[cfg(target_os = "linux")]
fn thread_count() -> usize {
    const PF_EXITING: u64 = 0x4;
    let exiting = |task: &std::fs::DirEntry| {
        let Ok(stat) = std::fs::read_to_string(task.path().join("stat")) else {
            return true; // gone meanwhile
        };
        // After the command name in parentheses: state, ppid, pgrp, session, tty_nr, tpgid, flags.
        let after_name = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
        let flags = after_name.split_whitespace().nth(6);
        flags
            .and_then(|f| f.parse::<u64>().ok())
            .is_some_and(|f| f & PF_EXITING != 0)
    };
    std::fs::read_dir("/proc/self/task")
        .expect("/proc/self/task lists this process's threads")
        .filter_map(Result::ok)
        .filter(|task| !exiting(task))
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
    run_alone("render_threads::no_render_thread_outlives_its_render");
}

#[cfg(target_os = "linux")]
#[test]
fn no_reader_thread_outlives_its_read() {
    if std::env::var_os(CHILD).is_some() {
        return reader_threads_end_with_their_read();
    }
    run_alone("render_threads::no_reader_thread_outlives_its_read");
}

/// Runs the test `name` in a process of its own, where it does the check.
#[cfg(target_os = "linux")]
fn run_alone(name: &str) {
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

/// Tachyon and NFF text read from memory through the reader thread (and, for the larger Tachyon
/// text, in pieces on threads of their own): no thread is left when the read returns.
#[cfg(target_os = "linux")]
fn reader_threads_end_with_their_read() {
    let head = "BEGIN_SCENE RESOLUTION 8 8\nCAMERA ZOOM 1 ASPECTRATIO 1 ANTIALIASING 0 RAYDEPTH 3 \
                CENTER 0 0 -3 VIEWDIR 0 0 1 UPDIR 0 1 0 END_CAMERA\n";
    let sphere = "Sphere Center 0 0 0 Rad 0.5 Texture Ambient 1 Diffuse 0 Specular 0 Opacity 1 \
                  Color 1 0 0 TexFunc 0\n";
    // Over two pieces' worth (64 KiB each) on a machine of two cores or more.
    let large = format!("{head}{}END_SCENE\n", sphere.repeat(2000));
    let small = format!("{head}{sphere}END_SCENE\n");
    let text = b"v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 0.01\nresolution 16 16\n\
l 3 4 -5\ns 0 0 0 1\n";
    let before = thread_count();
    for round in 0..20 {
        for scene in [&large, &small] {
            let loaded = tachyon::parse(scene.as_bytes(), Path::new("threads.dat"))
                .expect("the Tachyon scene parses");
            assert!(!loaded.scene.shapes.is_empty());
            assert_eq!(
                thread_count(),
                before,
                "round {round}: a thread still alive right after a Tachyon read returned"
            );
        }
        nff::parse_stream(&text[..], Path::new("threads.nff")).expect("the NFF scene parses");
        assert_eq!(
            thread_count(),
            before,
            "round {round}: a thread still alive right after an NFF stream read returned"
        );
    }
}
