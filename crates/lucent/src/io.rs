//! File input and output shared by every layer: short messages for I/O errors (the file's name
//! is said by the caller).

/// A short message for an I/O error: "no such file", "permission denied", else the system's.
pub fn io_message(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => e.to_string(),
    }
}
