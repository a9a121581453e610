//! Checks on an NFF file's bytes before they are parsed: text (no NUL byte, valid UTF-8) with a
//! byte order mark dropped, and the errors about the file as a whole, which have no line.

use super::LoadError;
use std::path::Path;

/// An error about the whole file (not text, empty, no view, unreadable).
pub(super) fn file_error(path: &Path, message: String) -> LoadError {
    LoadError::File {
        path: path.to_path_buf(),
        message,
    }
}

/// Checks a chunk is text: no NUL bytes, valid UTF-8.
pub(super) fn text_of<'a>(
    data: &'a [u8],
    path: &Path,
    offset: usize,
) -> Result<&'a str, LoadError> {
    check_no_nul(data, path, offset)?;
    utf8_of(data, path, offset)
}

/// A NUL byte marks binary data.
pub(super) fn check_no_nul(data: &[u8], path: &Path, offset: usize) -> Result<(), LoadError> {
    // `contains` is the library's word-at-a-time search; the position only for the message.
    if let Some(position) = data
        .contains(&0)
        .then(|| data.iter().position(|&b| b == 0))
        .flatten()
    {
        return Err(file_error(
            path,
            format!(
                "not a text file (binary data at byte {}): expected an NFF scene",
                offset + position
            ),
        ));
    }
    Ok(())
}

pub(super) fn utf8_of<'a>(
    data: &'a [u8],
    path: &Path,
    offset: usize,
) -> Result<&'a str, LoadError> {
    std::str::from_utf8(data).map_err(|e| {
        file_error(
            path,
            format!(
                "not a text file (invalid UTF-8 at byte {}): expected an NFF scene",
                offset + e.valid_up_to()
            ),
        )
    })
}

/// UTF-8's byte order mark, which may open a file; dropped before parsing.
pub(super) const BYTE_ORDER_MARK: &[u8] = b"\xef\xbb\xbf";

#[cfg(test)]
mod tests {
    use crate::format::nff::parse;
    use crate::format::nff::tests::error;
    use std::path::Path;

    #[test]
    fn empty_and_binary_files() {
        assert!(error("").contains("empty file"));
        assert!(error("# only a comment\n\n").contains("empty file"));
        let e = parse(b"v\x00\x01\x02", Path::new("bin.nff"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("bin.nff: not a text file"), "{e}");
        let e = parse(b"v \xff\xfe", Path::new("bin.nff"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("not a text file"), "{e}");
    }
}
