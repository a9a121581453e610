//! File input and output shared by every layer: short messages for I/O errors (the file's name
//! is said by the caller), atomic and durable writes (a temporary file beside the target renamed
//! over it, so a reader or a crash never sees a partial file), and the check that an output can
//! be written, made before a long render starts.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A short message for an I/O error: "no such file", "permission denied", else the system's.
pub fn io_message(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => e.to_string(),
    }
}

/// The temporary file beside `path` that a write goes to first: hidden, named for the process.
fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes with `write` to a temporary file, then renames it to `path`; the temporary file is
/// removed on failure.
fn through_temporary(
    path: &Path,
    write: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let temporary = temporary_path(path);
    let result = write(&temporary).and_then(|()| std::fs::rename(&temporary, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

/// Writes `data` to `path` atomically: a reader or a crash never sees a partial file (no
/// fsync: durability across power loss is not the goal; see [`write_durably`]).
pub fn write_atomically(path: &Path, data: &[u8]) -> std::io::Result<()> {
    through_temporary(path, |temporary| std::fs::write(temporary, data))
}

/// Writes `data` so that a crash or power loss leaves either the old file or the new one:
/// a temporary file beside it, flushed to disk, renamed over it, and the directory flushed.
pub fn write_durably(path: &Path, data: &[u8]) -> std::io::Result<()> {
    through_temporary(path, |temporary| {
        let mut file = std::fs::File::create(temporary)?;
        file.write_all(data)?;
        file.sync_all()
    })?;
    // The rename itself is durable once the directory is flushed (not possible everywhere).
    if let Ok(dir) = std::fs::File::open(directory_of(path)) {
        let _ = dir.sync_all();
    }
    Ok(())
}

/// The directory a file is written into (`.` for a bare name).
fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Checks that a file can be written at `path` before any long work: its directory exists, is
/// a directory and takes a new file (a temporary one is created and removed), and `path` is not
/// a directory. The message says what is wrong, without the path (the caller names it).
pub fn check_writable(path: &Path) -> Result<(), String> {
    if path.as_os_str().is_empty() {
        return Err("the file name is empty".into());
    }
    let directory = directory_of(path);
    match std::fs::metadata(directory) {
        Err(e) => {
            return Err(format!(
                "the directory {} cannot be used: {}",
                directory.display(),
                io_message(&e)
            ))
        }
        Ok(m) if !m.is_dir() => return Err(format!("{} is not a directory", directory.display())),
        Ok(_) => {}
    }
    if path.is_dir() {
        return Err("is a directory".into());
    }
    let probe = temporary_path(path).with_extension("probe");
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(file) => {
            drop(file);
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        // A stale probe of this process: the directory takes files.
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(()),
        Err(e) => Err(format!(
            "cannot write in {}: {}",
            directory.display(),
            io_message(&e)
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_writes_leave_no_temporary_and_replace_the_file() {
        let dir = std::env::temp_dir().join(format!("lucent-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.bin");
        write_atomically(&path, b"first").unwrap();
        write_durably(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        // A missing directory fails, and leaves nothing behind.
        assert!(write_atomically(&dir.join("missing/out.bin"), b"x").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn writability_is_checked_before_any_work() {
        let dir = std::env::temp_dir().join(format!("lucent-io-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(check_writable(&dir.join("image.png")), Ok(()));
        let missing = check_writable(&dir.join("missing/image.png")).unwrap_err();
        assert!(missing.contains("no such file"), "{missing}");
        assert!(check_writable(&dir).unwrap_err().contains("directory"));
        let file = dir.join("plain");
        std::fs::write(&file, b"").unwrap();
        assert!(check_writable(&file.join("image.png"))
            .unwrap_err()
            .contains("not a directory"));
        assert!(check_writable(Path::new("")).is_err());
        // Nothing was left behind by the probes.
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
