//! Live reload: watches the directories of every file the last load read (the scene, its
//! includes, meshes and images; editors often save by writing a new file and renaming it over
//! the old, which only a directory watch sees), and asks for a render once saves have been
//! quiet for a moment.

use super::session::{lock, Shared};
use notify::{RecursiveMode, Watcher};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

/// A save is often several writes (truncate, write, rename): render once they have stopped.
const DEBOUNCE: Duration = Duration::from_millis(80);
/// How often the thread looks at the list of files and the quit flag.
const TICK: Duration = Duration::from_millis(40);

/// The same name for a file however it was reached: its directory's canonical path and its
/// file name (the file itself may be missing, between an editor's delete and rename).
fn key(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    match (absolute.parent(), absolute.file_name()) {
        (Some(dir), Some(name)) => dir
            .canonicalize()
            .unwrap_or_else(|_| dir.to_path_buf())
            .join(name),
        _ => absolute,
    }
}

/// Starts the watcher thread; it runs until the session quits.
pub fn start(shared: Arc<Shared>) -> Result<(), String> {
    let (sender, events) = mpsc::channel();
    let mut watcher = notify::recommended_watcher(move |event| {
        // The thread is gone only while the process exits.
        let _ = sender.send(event);
    })
    .map_err(|e| format!("watching the scene: {e}"))?;
    std::thread::Builder::new()
        .name("preview-watch".into())
        .spawn(move || {
            let mut version = 0;
            let mut files: BTreeSet<PathBuf> = BTreeSet::new();
            let mut dirs: BTreeSet<PathBuf> = BTreeSet::new();
            let mut pending: Option<Instant> = None;
            while !shared.quitting() {
                let now = shared.files_version.load(Ordering::SeqCst);
                if now != version {
                    version = now;
                    files = lock(&shared.files).iter().map(|p| key(p)).collect();
                    let wanted: BTreeSet<PathBuf> = files
                        .iter()
                        .filter_map(|f| f.parent().map(Path::to_path_buf))
                        .collect();
                    for dir in dirs.difference(&wanted) {
                        let _ = watcher.unwatch(dir);
                    }
                    for dir in wanted.difference(&dirs) {
                        if let Err(e) = watcher.watch(dir, RecursiveMode::NonRecursive) {
                            eprintln!("warning: cannot watch {}: {e}", dir.display());
                        }
                    }
                    dirs = wanted;
                }
                match events.recv_timeout(TICK) {
                    Ok(Ok(event)) => {
                        let event: notify::Event = event;
                        let touches = !event.kind.is_access()
                            && event.paths.iter().any(|p| files.contains(&key(p)));
                        if touches {
                            pending = Some(Instant::now());
                        }
                    }
                    Ok(Err(e)) => eprintln!("warning: watching the scene: {e}"),
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(mpsc::RecvTimeoutError::Disconnected) => return,
                }
                if pending.is_some_and(|t| t.elapsed() >= DEBOUNCE) {
                    pending = None;
                    shared.reload();
                }
            }
        })
        .map_err(|e| format!("starting the watcher: {e}"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_has_one_key_however_it_is_named() {
        let dir = std::env::temp_dir();
        let direct = key(&dir.join("scene.yaml"));
        let roundabout = key(&dir.join(".").join("scene.yaml"));
        assert_eq!(direct, roundabout);
        assert_ne!(direct, key(&dir.join("other.yaml")));
    }
}
