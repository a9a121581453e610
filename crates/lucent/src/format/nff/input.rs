//! Checks on an NFF file's bytes before they are parsed (the text readers' checks,
//! [`crate::format::text`], with NFF named in their messages): text (no NUL byte, valid UTF-8)
//! with a byte order mark dropped, and the errors about the file as a whole, which have no line.

use super::LoadError;
use crate::format::text;
use std::path::Path;

pub(super) use text::{file_error, BYTE_ORDER_MARK};

/// What the messages say was expected.
const SCENE: &str = "an NFF scene";

/// Checks a chunk is text: no NUL bytes, valid UTF-8.
pub(super) fn text_of<'a>(
    data: &'a [u8],
    path: &Path,
    offset: usize,
) -> Result<&'a str, LoadError> {
    text::text_of(data, path, offset, SCENE)
}

/// A NUL byte marks binary data.
pub(super) fn check_no_nul(data: &[u8], path: &Path, offset: usize) -> Result<(), LoadError> {
    text::check_no_nul(data, path, offset, SCENE)
}

pub(super) fn utf8_of<'a>(
    data: &'a [u8],
    path: &Path,
    offset: usize,
) -> Result<&'a str, LoadError> {
    text::utf8_of(data, path, offset, SCENE)
}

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
