//! Threads: how many the machine offers, and running work on a pool of a given size whose
//! threads are all joined when it is done. The lowest layer that starts threads: the NFF
//! reader, the BVH build, the render's tiles and the PNG's bands all run on the pool they are
//! called on.

/// A pool of render threads could not be started.
#[derive(Debug, Clone, thiserror::Error)]
#[error("could not start {threads} render threads: {message}")]
pub struct ThreadError {
    pub threads: usize,
    pub message: String,
}

/// The threads the machine offers this process (at least 1), asked once: the standard
/// library reads the cgroup's CPU quota files on every call (three file opens).
pub fn available_threads() -> usize {
    static AVAILABLE: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *AVAILABLE.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Runs `work` on a pool of `threads` threads (0: one per core), all of them joined before
/// this returns. A dropped rayon pool's threads otherwise exit on their own time, after the
/// render has returned, which a library user rendering again and again (and a leak checker)
/// sees as threads left behind. The OS threads themselves are joined, not only their closures
/// (as `build_scoped` does), so their thread-local destructors have run too.
///
/// Called on a worker of a pool of that size (0: of any size), `work` runs right there: the
/// command line runs its whole job (parse, build, render, write) on one pool, and a pool
/// costs a thread start per thread (about 0.1 ms each on the benchmark VM).
pub fn with_thread_pool<R: Send>(
    threads: usize,
    work: impl FnOnce() -> R + Send,
) -> Result<R, ThreadError> {
    if rayon::current_thread_index().is_some()
        && (threads == 0 || rayon::current_num_threads() == threads)
    {
        return Ok(work());
    }
    let handles = std::sync::Mutex::new(Vec::new());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .spawn_handler(|thread| {
            let handle = std::thread::Builder::new().spawn(move || thread.run())?;
            handles
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .push(handle);
            Ok(())
        })
        .build()
        .map_err(|e| ThreadError {
            threads,
            message: e.to_string(),
        })?;
    let result = pool.install(work);
    // Dropping the pool tells its threads to stop; joining waits until they have.
    drop(pool);
    let handles = handles
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    for handle in handles {
        // A worker that panicked already had its panic reported through `work`.
        let _ = handle.join();
    }
    Ok(result)
}
