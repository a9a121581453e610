//! Partial renders and merging. A render is a set of pieces, each a region of the image (a
//! half-open rectangle x0..x1, y0..y1) and a range a..b of every pixel's sample indices
//! ([`crate::render::Part`]). Every sample is seeded from (pixel, sample, seed) and filter sums
//! are exact ([`crate::film::PixelSums`]), so pieces rendered apart, on any machine, merge to the
//! bits of one render.
//!
//! A piece is written as a 32-bit float, linear EXR of exactly the region's size: channels
//! R, G, B, A hold the film (before exposure: the merge applies the output settings), and a
//! piece of only some samples adds its pixels' fixed-point sums as 32-bit integer channels
//! `sums.R0`..`sums.W3` (four words, least significant first, of each 128-bit sum of R, G, B,
//! coverage A and weight W) and `sums.nonfinite`. Header attributes describe it:
//! `lucent.fullSize` (width, height), `lucent.offset` (x0, y0), `lucent.samples` (a, b),
//! `lucent.spp`, `lucent.sceneHash` (16 hex digits: FNV-1a of the scene file's bytes and the
//! settings that change pixels), `lucent.version` and `lucent.output` (how to write the final
//! image). Command line: `lucent render --region x0,y0,x1,y1 --spp-range a..b -o part.exr`, then
//! `lucent merge part*.exr -o image.png`.

use crate::film::{AovSet, Film, PixelSums};
use crate::image::{Encoding, ExrPrecision, ImageError, Output, ToneMap};
use crate::render::{Region, Settings};
use crate::scene::Scene;
use glam::Vec3;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The version written into every piece.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[derive(Debug, thiserror::Error)]
pub enum PartError {
    #[error("{path}: {message}")]
    Read { path: PathBuf, message: String },
    #[error("{path}: not a lucent partial render: {message}")]
    NotAPart { path: PathBuf, message: String },
    #[error(
        "{first} and {second} are parts of different renders (scene hash {first_hash} and \
         {second_hash}): they differ in the scene file or in settings that change pixels"
    )]
    DifferentScene {
        first: PathBuf,
        second: PathBuf,
        first_hash: String,
        second_hash: String,
    },
    #[error(
        "{first} and {second} overlap: both hold samples {samples:?} of pixel ({x}, {y}) \
         (x {x0}..{x1}, y {y0}..{y1})"
    )]
    Overlap {
        first: PathBuf,
        second: PathBuf,
        samples: Range<u32>,
        x: u32,
        y: u32,
        x0: u32,
        y0: u32,
        x1: u32,
        y1: u32,
    },
    #[error(
        "gap: no part holds samples {samples:?} of pixel ({x}, {y}) (x {x0}..{x1}, y {y0}..{y1} \
         of the {width} x {height} image)"
    )]
    Gap {
        samples: Range<u32>,
        x: u32,
        y: u32,
        x0: u32,
        y0: u32,
        x1: u32,
        y1: u32,
        width: u32,
        height: u32,
    },
    #[error("no parts to merge")]
    NoParts,
}

/// FNV-1a, 64 bits: a stable hash (unlike std's), the same on every machine and version.
#[derive(Clone, Copy, Debug)]
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// The identity of a render: the scene file's bytes (not the files it includes) and every
/// setting that changes pixels or the written image (size, samples, depth, seed, filter,
/// adaptive sampling, output settings). Threads, region and sample range are not in it.
pub fn scene_hash(scene_bytes: &[u8], scene: &Scene, settings: &Settings) -> u64 {
    let mut hash = Fnv::default();
    hash.write(scene_bytes);
    // Debug prints f32 exactly (shortest round-trip form).
    let described = format!(
        "\n{}x{} spp {} depth {} seed {} {:?} {:?}",
        settings.width,
        settings.height,
        settings.spp,
        settings.max_depth,
        settings.seed,
        scene.sampling,
        scene.output
    );
    hash.write(described.as_bytes());
    hash.0
}

/// What a piece is a part of, and which part it is.
#[derive(Clone, Debug, PartialEq)]
pub struct PartInfo {
    /// The full image's size.
    pub width: u32,
    pub height: u32,
    pub region: Region,
    pub samples: Range<u32>,
    pub spp: u32,
    pub scene_hash: u64,
    pub version: String,
    pub output: Output,
}

/// `output` as text for the header: every field exactly (floats by their bits).
pub fn output_to_text(output: &Output) -> String {
    let encoding = match output.encoding {
        Encoding::Linear => "linear".to_string(),
        Encoding::Srgb => "srgb".to_string(),
        Encoding::Gamma(g) => format!("gamma:{:08x}", g.to_bits()),
    };
    let tone_map = match output.tone_map {
        ToneMap::Clamp => "clamp",
        ToneMap::Reinhard => "reinhard",
        ToneMap::Aces => "aces",
    };
    let exr = match output.exr {
        ExrPrecision::Half => "half",
        ExrPrecision::Float => "float",
    };
    format!(
        "encoding={encoding} exposure={:08x} tonemap={tone_map} bit_depth={} exr={exr} alpha={}",
        output.exposure.to_bits(),
        output.bit_depth,
        output.alpha as u8
    )
}

/// The inverse of [`output_to_text`].
pub fn output_from_text(text: &str) -> Option<Output> {
    let mut output = Output::default();
    let float = |hex: &str| u32::from_str_radix(hex, 16).ok().map(f32::from_bits);
    for field in text.split_whitespace() {
        let (key, value) = field.split_once('=')?;
        match (key, value) {
            ("encoding", "linear") => output.encoding = Encoding::Linear,
            ("encoding", "srgb") => output.encoding = Encoding::Srgb,
            ("encoding", v) => output.encoding = Encoding::Gamma(float(v.strip_prefix("gamma:")?)?),
            ("exposure", v) => output.exposure = float(v)?,
            ("tonemap", "clamp") => output.tone_map = ToneMap::Clamp,
            ("tonemap", "reinhard") => output.tone_map = ToneMap::Reinhard,
            ("tonemap", "aces") => output.tone_map = ToneMap::Aces,
            ("bit_depth", "8") => output.bit_depth = 8,
            ("bit_depth", "16") => output.bit_depth = 16,
            ("exr", "half") => output.exr = ExrPrecision::Half,
            ("exr", "float") => output.exr = ExrPrecision::Float,
            ("alpha", "0") => output.alpha = false,
            ("alpha", "1") => output.alpha = true,
            _ => return None,
        }
    }
    Some(output)
}

const SUM_CHANNELS: [&str; 5] = ["R", "G", "B", "A", "W"];

/// Writes a piece: the region's film (`pixels`, `alpha`), its sums when it holds only some
/// samples, and the header attributes of `info`.
pub fn write_part(
    path: &Path,
    info: &PartInfo,
    pixels: &[Vec3],
    alpha: &[f32],
    sums: Option<&[PixelSums]>,
) -> Result<(), crate::image::ImageError> {
    use exr::prelude::*;
    let floats = |name: &str, value: &dyn Fn(usize) -> f32| {
        AnyChannel::new(
            name,
            FlatSamples::F32((0..pixels.len()).map(value).collect()),
        )
    };
    let mut channels: Vec<AnyChannel<FlatSamples>> = vec![
        floats("R", &|i| pixels[i].x),
        floats("G", &|i| pixels[i].y),
        floats("B", &|i| pixels[i].z),
        floats("A", &|i| alpha[i]),
    ];
    if let Some(sums) = sums {
        for (k, name) in SUM_CHANNELS.iter().enumerate() {
            let value = |s: &PixelSums| match k {
                0..=2 => s.color[k],
                3 => s.coverage,
                _ => s.weight,
            };
            for word in 0..4 {
                let words = sums
                    .iter()
                    .map(|s| (value(s) as u128 >> (32 * word)) as u32)
                    .collect();
                channels.push(AnyChannel::new(
                    format!("sums.{name}{word}").as_str(),
                    FlatSamples::U32(words),
                ));
            }
        }
        let flags = sums.iter().map(|s| s.nonfinite as u32).collect();
        channels.push(AnyChannel::new("sums.nonfinite", FlatSamples::U32(flags)));
    }
    let text = |s: &str| AttributeValue::Text(Text::from_slice_unchecked(s.as_bytes()));
    let pair = |a: u32, b: u32| AttributeValue::IntVec2(Vec2(a as i32, b as i32));
    let attributes = vec![
        ("lucent.fullSize", pair(info.width, info.height)),
        ("lucent.offset", pair(info.region.x0, info.region.y0)),
        ("lucent.samples", pair(info.samples.start, info.samples.end)),
        ("lucent.spp", AttributeValue::I32(info.spp as i32)),
        (
            "lucent.sceneHash",
            text(&format!("{:016x}", info.scene_hash)),
        ),
        ("lucent.version", text(&info.version)),
        ("lucent.output", text(&output_to_text(&info.output))),
    ];
    let bytes = crate::image::encode_exr_with_attributes(
        info.region.width(),
        info.region.height(),
        channels,
        attributes,
    )
    .map_err(|message| ImageError::Write {
        path: path.to_path_buf(),
        message,
    })?;
    crate::io::write_atomically(path, &bytes).map_err(|e| ImageError::Write {
        path: path.to_path_buf(),
        message: crate::io::io_message(&e),
    })
}

/// A piece read back.
#[derive(Clone, Debug)]
pub struct LoadedPart {
    pub path: PathBuf,
    pub info: PartInfo,
    pub pixels: Vec<Vec3>,
    pub alpha: Vec<f32>,
    pub sums: Option<Vec<PixelSums>>,
}

/// Reads a piece written by [`write_part`].
pub fn read_part(path: &Path) -> Result<LoadedPart, PartError> {
    use exr::prelude::*;
    let image = read_all_flat_layers_from_file(path).map_err(|e| PartError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let not_a_part = |message: &str| PartError::NotAPart {
        path: path.to_path_buf(),
        message: message.to_string(),
    };
    let layer = image
        .layer_data
        .first()
        .ok_or_else(|| not_a_part("no layer"))?;
    let attribute = |name: &str| {
        let key = Text::from_slice_unchecked(name.as_bytes());
        layer
            .attributes
            .other
            .get(&key)
            .or_else(|| image.attributes.other.get(&key))
    };
    let pair = |name: &str| match attribute(name) {
        Some(AttributeValue::IntVec2(v)) if v.0 >= 0 && v.1 >= 0 => Ok((v.0 as u32, v.1 as u32)),
        _ => Err(not_a_part(&format!("no {name} attribute"))),
    };
    let text = |name: &str| match attribute(name) {
        Some(AttributeValue::Text(t)) => Ok(t.to_string()),
        _ => Err(not_a_part(&format!("no {name} attribute"))),
    };
    let (width, height) = pair("lucent.fullSize")?;
    let (x0, y0) = pair("lucent.offset")?;
    let (a, b) = pair("lucent.samples")?;
    let spp = match attribute("lucent.spp") {
        Some(AttributeValue::I32(n)) if *n > 0 => *n as u32,
        _ => return Err(not_a_part("no lucent.spp attribute")),
    };
    let hash_text = text("lucent.sceneHash")?;
    let scene_hash = u64::from_str_radix(&hash_text, 16)
        .map_err(|_| not_a_part("lucent.sceneHash is not 16 hex digits"))?;
    let output = output_from_text(&text("lucent.output")?)
        .ok_or_else(|| not_a_part("lucent.output is not understood"))?;
    let size = layer.size;
    let region = Region {
        x0,
        y0,
        x1: x0.saturating_add(size.0 as u32),
        y1: y0.saturating_add(size.1 as u32),
    };
    if !(region.x1 <= width && region.y1 <= height && a < b && b <= spp) {
        return Err(not_a_part(
            "its offset, size or sample range does not fit the image",
        ));
    }
    let n = size.0 * size.1;
    let channel = |name: &str| {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name == Text::from_slice_unchecked(name.as_bytes()))
            .map(|c| &c.sample_data)
    };
    let floats = |name: &str| match channel(name) {
        Some(FlatSamples::F32(v)) if v.len() == n => Ok(v.clone()),
        _ => Err(not_a_part(&format!("no 32-bit float channel {name}"))),
    };
    let words = |name: &str| match channel(name) {
        Some(FlatSamples::U32(v)) if v.len() == n => Ok(v),
        _ => Err(not_a_part(&format!(
            "a part of samples {a}..{b} of {spp} needs the 32-bit integer channel {name}"
        ))),
    };
    let (r, g, bl, alpha) = (floats("R")?, floats("G")?, floats("B")?, floats("A")?);
    let pixels = (0..n).map(|i| Vec3::new(r[i], g[i], bl[i])).collect();
    let sums = if (a, b) != (0, spp) {
        let mut sums = vec![PixelSums::default(); n];
        for (k, name) in SUM_CHANNELS.iter().enumerate() {
            for word in 0..4 {
                let values = words(&format!("sums.{name}{word}"))?;
                for (s, &v) in sums.iter_mut().zip(values) {
                    let field = match k {
                        0..=2 => &mut s.color[k],
                        3 => &mut s.coverage,
                        _ => &mut s.weight,
                    };
                    *field = (*field as u128 | (v as u128) << (32 * word)) as i128;
                }
            }
        }
        for (s, &flag) in sums.iter_mut().zip(words("sums.nonfinite")?) {
            s.nonfinite = flag != 0;
        }
        Some(sums)
    } else {
        None
    };
    Ok(LoadedPart {
        path: path.to_path_buf(),
        info: PartInfo {
            width,
            height,
            region,
            samples: a..b,
            spp,
            scene_hash,
            version: text("lucent.version").unwrap_or_default(),
            output,
        },
        pixels,
        alpha,
        sums,
    })
}

/// The merged image and how to write it.
pub struct Merged {
    pub film: Film,
    pub output: Output,
    /// Pixels with a non-finite sample, written black.
    pub nonfinite_pixels: u64,
}

/// Stitches regions and adds up sample ranges: every pixel must be covered by parts whose
/// sample ranges exactly partition 0..spp, all of one render (same scene hash and size).
pub fn merge(parts: &[LoadedPart]) -> Result<Merged, PartError> {
    let first = parts.first().ok_or(PartError::NoParts)?;
    let key = |p: &LoadedPart| (p.info.scene_hash, p.info.width, p.info.height, p.info.spp);
    if let Some(other) = parts.iter().find(|p| key(p) != key(first)) {
        return Err(PartError::DifferentScene {
            first: first.path.clone(),
            second: other.path.clone(),
            first_hash: format!("{:016x}", first.info.scene_hash),
            second_hash: format!("{:016x}", other.info.scene_hash),
        });
    }
    let (width, height, spp) = (first.info.width, first.info.height, first.info.spp);
    // Cut the image along every part's edges: each cell is covered by the same parts throughout.
    let cuts = |edges: &dyn Fn(&Region) -> [u32; 2], end: u32| {
        let mut c: Vec<u32> = parts.iter().flat_map(|p| edges(&p.info.region)).collect();
        c.extend([0, end]);
        c.sort_unstable();
        c.dedup();
        c
    };
    let xs = cuts(&|r| [r.x0, r.x1], width);
    let ys = cuts(&|r| [r.y0, r.y1], height);
    let columns = xs.len() - 1;
    let mut cells: Vec<Vec<usize>> = vec![Vec::new(); columns * (ys.len() - 1)];
    for (index, part) in parts.iter().enumerate() {
        let r = part.info.region;
        let (i0, i1) = (
            xs.partition_point(|&x| x < r.x0),
            xs.partition_point(|&x| x < r.x1),
        );
        let (j0, j1) = (
            ys.partition_point(|&y| y < r.y0),
            ys.partition_point(|&y| y < r.y1),
        );
        for j in j0..j1 {
            for i in i0..i1 {
                cells[j * columns + i].push(index);
            }
        }
    }
    let mut film = Film::new(width, height, AovSet::default());
    let mut nonfinite_pixels = 0;
    for (c, covering) in cells.iter_mut().enumerate() {
        let (i, j) = (c % columns, c / columns);
        let cell = Region {
            x0: xs[i],
            y0: ys[j],
            x1: xs[i + 1],
            y1: ys[j + 1],
        };
        covering.sort_by_key(|&p| (parts[p].info.samples.start, parts[p].info.samples.end));
        let gap = |samples: Range<u32>| PartError::Gap {
            samples,
            x: cell.x0,
            y: cell.y0,
            x0: cell.x0,
            y0: cell.y0,
            x1: cell.x1,
            y1: cell.y1,
            width,
            height,
        };
        let mut next = 0;
        for (k, &p) in covering.iter().enumerate() {
            let samples = &parts[p].info.samples;
            if samples.start < next {
                return Err(PartError::Overlap {
                    first: parts[covering[k - 1]].path.clone(),
                    second: parts[p].path.clone(),
                    samples: samples.start..next.min(samples.end),
                    x: cell.x0,
                    y: cell.y0,
                    x0: cell.x0,
                    y0: cell.y0,
                    x1: cell.x1,
                    y1: cell.y1,
                });
            }
            if samples.start > next {
                return Err(gap(next..samples.start));
            }
            next = samples.end;
        }
        if next != spp {
            return Err(gap(next..spp));
        }
        for y in cell.y0..cell.y1 {
            for x in cell.x0..cell.x1 {
                let local = |p: &LoadedPart| {
                    let r = p.info.region;
                    (y - r.y0) as usize * r.width() as usize + (x - r.x0) as usize
                };
                let (color, alpha) = match covering.as_slice() {
                    [only] => {
                        let part = &parts[*only];
                        (part.pixels[local(part)], part.alpha[local(part)])
                    }
                    several => {
                        let mut sums = PixelSums::default();
                        for &p in several {
                            if let Some(s) = &parts[p].sums {
                                sums.merge(&s[local(&parts[p])]);
                            }
                        }
                        sums.resolve().unwrap_or_else(|| {
                            nonfinite_pixels += 1;
                            (Vec3::ZERO, 0.0)
                        })
                    }
                };
                let index = y as usize * width as usize + x as usize;
                film.pixels[index] = color;
                film.alpha[index] = if alpha.is_finite() { alpha } else { 0.0 };
            }
        }
    }
    Ok(Merged {
        film,
        output: first.info.output,
        nonfinite_pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_settings_round_trip_exactly() {
        let output = Output {
            encoding: Encoding::Gamma(2.2),
            exposure: -0.1,
            tone_map: ToneMap::Aces,
            bit_depth: 16,
            exr: ExrPrecision::Half,
            alpha: true,
        };
        assert_eq!(output_from_text(&output_to_text(&output)), Some(output));
        let plain = Output::default();
        assert_eq!(output_from_text(&output_to_text(&plain)), Some(plain));
        assert_eq!(output_from_text("tonemap=sepia"), None);
    }

    #[test]
    fn fnv_known_values() {
        // The published FNV-1a 64 test vectors: "" and "a".
        assert_eq!(Fnv::default().0, 0xcbf2_9ce4_8422_2325);
        let mut h = Fnv::default();
        h.write(b"a");
        assert_eq!(h.0, 0xaf63_dc4c_8601_ec8c);
    }
}
