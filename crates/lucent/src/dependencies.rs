//! The files a scene load reads (the scene, its includes, meshes, textures, height-field and
//! environment images), recorded while [`record`] runs: what `lucent preview` watches to
//! re-render on save.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// How many [`record`] calls run; a read notes its file only when one does (one atomic load).
static RECORDING: AtomicUsize = AtomicUsize::new(0);
/// The files noted so far. A load may read on worker threads, so this is global, not per thread.
static FILES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// One recording at a time: each sees only its own load's files.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Runs `load` and returns what it returned with every file it read (or tried to read: a file
/// missing now is watched for when it appears), in the order first read, each once.
pub fn record<T>(load: impl FnOnce() -> T) -> (T, Vec<PathBuf>) {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    take();
    RECORDING.fetch_add(1, Ordering::SeqCst);
    let result = load();
    RECORDING.fetch_sub(1, Ordering::SeqCst);
    (result, take())
}

fn take() -> Vec<PathBuf> {
    std::mem::take(&mut *FILES.lock().unwrap_or_else(|e| e.into_inner()))
}

/// Notes that a load reads `path` (called by every reader of scene data).
pub(crate) fn note(path: &Path) {
    if RECORDING.load(Ordering::Relaxed) == 0 {
        return;
    }
    let mut files = FILES.lock().unwrap_or_else(|e| e.into_inner());
    if !files.iter().any(|f| f == path) {
        files.push(path.to_path_buf());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_only_inside_record_and_each_file_once() {
        note(Path::new("/outside"));
        let ((), files) = record(|| {
            note(Path::new("/a"));
            note(Path::new("/b"));
            note(Path::new("/a"));
        });
        assert_eq!(files, vec![PathBuf::from("/a"), PathBuf::from("/b")]);
        let ((), files) = record(|| {});
        assert!(files.is_empty());
    }

    /// The example scenes' own files, named in their text: includes, an OBJ mesh, a texture,
    /// a height-field image and an environment map.
    #[test]
    fn a_load_records_the_scene_and_everything_it_reads() {
        let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        for (scene, expected) in [
            ("mesh.yaml", &["common/studio.yaml", "models/cube.obj"][..]),
            ("image_texture.yaml", &["models/quadrants.png"]),
            ("height_field.yaml", &["models/terrain.png"]),
            ("environment.yaml", &["models/sky.hdr"]),
        ] {
            let path = scenes.join(scene);
            let (loaded, files) = record(|| crate::format::load(&path));
            assert!(loaded.is_ok(), "{scene}");
            assert_eq!(files.first(), Some(&path), "{scene}: the scene comes first");
            for file in expected {
                assert!(
                    files.iter().any(|f| f.ends_with(file)),
                    "{scene}: {file} not in {files:?}"
                );
            }
        }
        let missing = scenes.join("no-such-scene.yaml");
        let (loaded, files) = record(|| crate::format::load(&missing));
        assert!(loaded.is_err());
        assert_eq!(files, vec![missing], "a missing file is watched for");
    }
}
