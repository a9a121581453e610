//! Which frames of an animated scene a job renders, and where each frame's image goes: the run
//! of #'s in the output's file name becomes the zero-padded frame number.

use std::path::{Path, PathBuf};

/// Frames `first` to `last` (inclusive), every `step`-th: `FIRST..LAST[:STEP]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    pub first: u64,
    pub last: u64,
    pub step: u64,
}

impl FrameRange {
    /// The frame numbers, in order.
    pub fn frames(&self) -> Vec<u64> {
        (self.first..=self.last)
            .step_by(self.step as usize)
            .collect()
    }
}

impl std::str::FromStr for FrameRange {
    type Err = String;

    fn from_str(s: &str) -> Result<FrameRange, String> {
        let usage = "expected FIRST..LAST or FIRST..LAST:STEP (frame numbers, LAST included)";
        let (range, step) = s.split_once(':').unwrap_or((s, "1"));
        let (first, last) = range.split_once("..").ok_or(usage)?;
        let number = |t: &str| {
            t.trim()
                .parse::<u64>()
                .map_err(|_| format!("{usage}, found {s}"))
        };
        let (first, last, step) = (number(first)?, number(last)?, number(step)?);
        if step == 0 {
            return Err("the frame step must be at least 1".into());
        }
        if first > last {
            return Err(format!(
                "the first frame ({first}) is after the last ({last})"
            ));
        }
        Ok(FrameRange { first, last, step })
    }
}

/// `pattern` with the (last) run of #'s in its file name replaced by `frame`, zero-padded to the
/// run's length; None when the name has no #.
pub fn frame_path(pattern: &Path, frame: u64) -> Option<PathBuf> {
    let name = pattern.file_name()?.to_str()?;
    let end = name.rfind('#')? + 1;
    let start = name[..end].trim_end_matches('#').len();
    let width = end - start;
    let named = format!("{}{frame:0width$}{}", &name[..start], &name[end..]);
    Some(pattern.with_file_name(named))
}

/// Each frame's output: one frame may use a name without #'s as it is; several need them.
pub fn frame_outputs(pattern: &Path, frames: &[u64]) -> Result<Vec<PathBuf>, String> {
    match frames {
        [one] => Ok(vec![
            frame_path(pattern, *one).unwrap_or_else(|| pattern.to_path_buf())
        ]),
        _ => frames
            .iter()
            .map(|n| frame_path(pattern, *n))
            .collect::<Option<_>>()
            .ok_or_else(|| {
                format!(
                    "{} frames need #'s in the output name for the frame number (e.g. \
                     frame_####.png), {} has none",
                    frames.len(),
                    pattern.display()
                )
            }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_with_an_optional_step() {
        let r: FrameRange = "2..10:4".parse().unwrap();
        assert_eq!(r.frames(), [2, 6, 10]);
        assert_eq!("3..3".parse::<FrameRange>().unwrap().frames(), [3]);
        assert!("5..1".parse::<FrameRange>().unwrap_err().contains("after"));
        assert!("1..4:0".parse::<FrameRange>().unwrap_err().contains("step"));
        assert!("1-4".parse::<FrameRange>().is_err());
    }

    #[test]
    fn hashes_become_the_zero_padded_frame_number() {
        let p = Path::new("out/frame_####.png");
        assert_eq!(frame_path(p, 7), Some(PathBuf::from("out/frame_0007.png")));
        assert_eq!(
            frame_path(p, 123456),
            Some(PathBuf::from("out/frame_123456.png"))
        );
        assert_eq!(frame_path(Path::new("still.png"), 1), None);
        assert_eq!(
            frame_outputs(Path::new("still.png"), &[4]).unwrap(),
            [PathBuf::from("still.png")]
        );
        let many = frame_outputs(Path::new("still.png"), &[1, 2]).unwrap_err();
        assert!(many.contains("2 frames") && many.contains("#'s"), "{many}");
    }
}
