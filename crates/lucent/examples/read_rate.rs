//! How fast a scene file is read: loads it (no BVH, no render) on a thread pool of each size
//! given and prints the wall time, the process's CPU time (every thread's, the reader thread's
//! too, from `getrusage`) and the file's megabytes per wall second and per CPU-second; the best
//! of `--runs` (default 3) runs each.
//! Usage: cargo run --release --example read_rate -- FILE [--threads 1,2] [--runs 3]
use std::path::Path;
use std::time::Instant;

/// User + system CPU seconds of the whole process so far.
fn cpu_seconds() -> f64 {
    // SAFETY: getrusage writes the struct it is given and reads nothing else.
    let usage = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        libc::getrusage(libc::RUSAGE_SELF, &mut usage);
        usage
    };
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    seconds(usage.ru_utime) + seconds(usage.ru_stime)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: read_rate FILE [--threads 1,2] [--runs 3]");
        std::process::exit(2);
    };
    let option = |name: &str, default: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
            .unwrap_or_else(|| default.to_string())
    };
    let threads: Vec<usize> = option("--threads", "1,2")
        .split(',')
        .filter_map(|t| t.parse().ok())
        .collect();
    let runs: usize = option("--runs", "3").parse().unwrap_or(3);
    let bytes = std::fs::metadata(path).map_or(0, |m| m.len()) as f64;
    println!("{path}: {:.1} MB", bytes / 1e6);
    println!("| threads | shapes | wall s | CPU s | MB/s wall | MB per CPU-second |");
    println!("| ---: | ---: | ---: | ---: | ---: | ---: |");
    for &t in &threads {
        let mut best: Option<(f64, f64, usize)> = None;
        for _ in 0..runs {
            let (wall, cpu, shapes) = lucent::threads::with_thread_pool(t, || {
                let (start, cpu_start) = (Instant::now(), cpu_seconds());
                let loaded = match lucent::format::load(Path::new(path)) {
                    Ok(l) => l,
                    Err(e) => {
                        eprintln!("{e}");
                        std::process::exit(2);
                    }
                };
                let result = (
                    start.elapsed().as_secs_f64(),
                    cpu_seconds() - cpu_start,
                    loaded.scene.shapes.len(),
                );
                drop(loaded);
                result
            })
            .unwrap_or_else(|e| {
                eprintln!("{e}");
                std::process::exit(2);
            });
            if best.is_none_or(|b| wall < b.0) {
                best = Some((wall, cpu, shapes));
            }
        }
        if let Some((wall, cpu, shapes)) = best {
            println!(
                "| {t} | {shapes} | {wall:.2} | {cpu:.2} | {:.0} | {:.0} |",
                bytes / 1e6 / wall,
                bytes / 1e6 / cpu
            );
        }
    }
}
