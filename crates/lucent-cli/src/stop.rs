//! Ctrl-C, SIGTERM and SIGHUP: the first asks the render to stop after its running tiles (what
//! is done is saved), a second one exits at once.

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C, SIGTERM or SIGHUP: no new tile starts, and what is done is saved.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the handler once per process (an animation renders several frames, each asking).
pub fn install_stop_handler() -> Result<(), String> {
    static INSTALLED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    INSTALLED
        .get_or_init(set_stop_handler)
        .clone()
        .map_err(|e| format!("installing the Ctrl-C handler: {e}"))
}

/// The signals set [`STOP`] in the signal handler itself (an atomic swap and `_exit` are
/// async-signal-safe), with no thread to wait for them: a thread start costs about 0.1 ms on
/// the benchmark VM, the ctrlc crate's way.
#[cfg(unix)]
fn set_stop_handler() -> Result<(), String> {
    extern "C" fn on_signal(_: libc::c_int) {
        if STOP.swap(true, Ordering::SeqCst) {
            // SAFETY: _exit is async-signal-safe.
            unsafe { libc::_exit(130) };
        }
    }
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        // SAFETY: a zeroed sigaction is valid; the handler only touches an atomic.
        let status = unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut())
        };
        if status != 0 {
            return Err(std::io::Error::last_os_error().to_string());
        }
    }
    Ok(())
}

#[cfg(not(unix))]
fn set_stop_handler() -> Result<(), String> {
    ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    })
    .map_err(|e| e.to_string())
}
