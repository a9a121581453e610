//! Checkpoints: the finished tiles of a render, saved so that a render stopped by Ctrl-C, a
//! kill or a crash continues where it was. Tiles are deterministic (every sample is seeded from
//! (pixel, sample, seed)), so a resumed render is bit-identical to an uninterrupted one.
//!
//! A checkpoint is written durably ([`crate::image::write_durably`]: temporary file, fsync,
//! rename), so the file on disk is always a whole, earlier or later, checkpoint. Layout, little
//! endian: the magic `LUCENT-CHECKPOINT\n`, a format version (u32), the render's identity (u64:
//! scene hash, region, sample range and AOVs), the tile count (u32), then per finished tile its
//! index (u32), pixel count (u32), flags (u8: 1 sums, 2 AOVs) and per pixel RGB and alpha (f32),
//! with sums 5 i128 and a non-finite byte, with AOVs depth, normal, albedo and id (8 f32); last an
//! FNV-1a checksum (u64) of all before it. Command line: `lucent render --checkpoint FILE`, then
//! `lucent render --resume FILE` with the same scene and settings.

use crate::film::FirstHit;
use crate::film::{AovSet, PixelSums};
use crate::partial::Fnv;
use crate::render::{Part, TileData, TileStore};
use glam::Vec3;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

const MAGIC: &[u8] = b"LUCENT-CHECKPOINT\n";
const VERSION: u32 = 1;

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    #[error("{path}: not a lucent checkpoint, or damaged ({message})")]
    Damaged { path: PathBuf, message: String },
    #[error(
        "{path}: this checkpoint belongs to another render (another scene file, or other \
         settings, region or sample range): resume it with the command that made it"
    )]
    OtherRender { path: PathBuf },
}

/// The identity a checkpoint must match: the render's scene hash and which part of it, and
/// whether it records AOVs.
pub fn identity(scene_hash: u64, part: &Part, aovs: AovSet) -> u64 {
    let mut hash = Fnv::default();
    let r = part.region;
    let aov_bits = aovs.depth as u32
        | (aovs.normal as u32) << 1
        | (aovs.albedo as u32) << 2
        | (aovs.id as u32) << 3
        | (aovs.variance as u32) << 4;
    for word in [
        scene_hash,
        ((r.x0 as u64) << 32) | r.y0 as u64,
        ((r.x1 as u64) << 32) | r.y1 as u64,
        ((part.samples.start as u64) << 32) | part.samples.end as u64,
        aov_bits as u64,
    ] {
        hash.write(&word.to_le_bytes());
    }
    hash.0
}

/// The checkpoint's bytes for the finished tiles in `tiles`.
pub fn encode(identity: u64, tiles: &[Option<TileData>]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&identity.to_le_bytes());
    out.extend_from_slice(&(tiles.len() as u32).to_le_bytes());
    let floats = |out: &mut Vec<u8>, values: &[f32]| {
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
    };
    for (index, tile) in tiles.iter().enumerate() {
        let Some(tile) = tile else { continue };
        out.extend_from_slice(&(index as u32).to_le_bytes());
        out.extend_from_slice(&(tile.pixels.len() as u32).to_le_bytes());
        let has_sums = !tile.sums.is_empty();
        let has_aovs = !tile.first_hits.is_empty();
        let has_variance = !tile.variance.is_empty();
        out.push(has_sums as u8 | (has_aovs as u8) << 1 | (has_variance as u8) << 2);
        for (p, a) in tile.pixels.iter().zip(&tile.alpha) {
            floats(&mut out, &[p.x, p.y, p.z, *a]);
        }
        for s in &tile.sums {
            for v in [s.color[0], s.color[1], s.color[2], s.coverage, s.weight] {
                out.extend_from_slice(&v.to_le_bytes());
            }
            out.push(s.nonfinite as u8);
        }
        for h in &tile.first_hits {
            let (n, c) = (h.normal, h.albedo);
            floats(&mut out, &[h.depth, n.x, n.y, n.z, c.x, c.y, c.z, h.id]);
        }
        floats(&mut out, &tile.variance);
    }
    let mut checksum = Fnv::default();
    checksum.write(&out);
    out.extend_from_slice(&checksum.0.to_le_bytes());
    out
}

/// Reads the bytes of a checkpoint for `part` with identity `expected`: its finished tiles,
/// one entry per tile of [`Part::tiles`].
pub fn decode(
    path: &Path,
    bytes: &[u8],
    expected: u64,
    part: &Part,
) -> Result<Vec<Option<TileData>>, CheckpointError> {
    let damaged = |message: &str| CheckpointError::Damaged {
        path: path.to_path_buf(),
        message: message.to_string(),
    };
    if !bytes.starts_with(MAGIC) {
        return Err(damaged("it does not start with LUCENT-CHECKPOINT"));
    }
    let (body, tail) = bytes.split_at(bytes.len().saturating_sub(8).max(MAGIC.len()));
    let mut checksum = Fnv::default();
    checksum.write(body);
    if tail.len() != 8 || tail != checksum.0.to_le_bytes() {
        return Err(damaged("checksum mismatch"));
    }
    let mut reader = Reader {
        bytes: &body[MAGIC.len()..],
    };
    let truncated = || damaged("truncated");
    if reader.u32().ok_or_else(truncated)? != VERSION {
        return Err(damaged("another checkpoint format version"));
    }
    if reader.u64().ok_or_else(truncated)? != expected {
        return Err(CheckpointError::OtherRender {
            path: path.to_path_buf(),
        });
    }
    let layout = part.tiles();
    if reader.u32().ok_or_else(truncated)? as usize != layout.len() {
        return Err(CheckpointError::OtherRender {
            path: path.to_path_buf(),
        });
    }
    let mut tiles: Vec<Option<TileData>> = (0..layout.len()).map(|_| None).collect();
    while !reader.bytes.is_empty() {
        let index = reader.u32().ok_or_else(truncated)? as usize;
        let count = reader.u32().ok_or_else(truncated)? as usize;
        let flags = reader.u8().ok_or_else(truncated)?;
        if index >= layout.len() || count != layout[index].pixels() || tiles[index].is_some() {
            return Err(damaged("a tile record does not fit the render"));
        }
        let mut tile = TileData::default();
        for _ in 0..count {
            let v = reader.f32s::<4>().ok_or_else(truncated)?;
            tile.pixels.push(Vec3::new(v[0], v[1], v[2]));
            tile.alpha.push(v[3]);
        }
        if flags & 1 != 0 {
            for _ in 0..count {
                let mut v = [0i128; 5];
                for x in &mut v {
                    *x = reader.i128().ok_or_else(truncated)?;
                }
                let mut s = PixelSums {
                    color: [v[0], v[1], v[2]],
                    coverage: v[3],
                    weight: v[4],
                    nonfinite: false,
                };
                s.nonfinite = reader.u8().ok_or_else(truncated)? != 0;
                tile.sums.push(s);
            }
        }
        if flags & 2 != 0 {
            for _ in 0..count {
                let v = reader.f32s::<8>().ok_or_else(truncated)?;
                tile.first_hits.push(FirstHit {
                    depth: v[0],
                    normal: Vec3::new(v[1], v[2], v[3]),
                    albedo: Vec3::new(v[4], v[5], v[6]),
                    id: v[7],
                });
            }
        }
        if flags & 4 != 0 {
            for _ in 0..count {
                let [v] = reader.f32s::<1>().ok_or_else(truncated)?;
                tile.variance.push(v);
            }
        }
        tiles[index] = Some(tile);
    }
    Ok(tiles)
}

struct Reader<'a> {
    bytes: &'a [u8],
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.bytes.split_first_chunk::<N>()?;
        self.bytes = rest;
        Some(*head)
    }
    fn u8(&mut self) -> Option<u8> {
        self.take::<1>().map(|b| b[0])
    }
    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }
    fn i128(&mut self) -> Option<i128> {
        self.take().map(i128::from_le_bytes)
    }
    fn f32s<const N: usize>(&mut self) -> Option<[f32; N]> {
        let mut v = [0.0; N];
        for x in &mut v {
            *x = f32::from_le_bytes(self.take()?);
        }
        Some(v)
    }
}

/// Loads the checkpoint at `path` for `part` with identity `expected`.
pub fn load(
    path: &Path,
    expected: u64,
    part: &Part,
) -> Result<Vec<Option<TileData>>, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|e| CheckpointError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    decode(path, &bytes, expected, part)
}

/// Saves checkpoints of a running render: after a tile, when `interval` has passed since the
/// last save; one save at a time (a worker finding another saving goes on rendering).
pub struct Saver {
    pub path: PathBuf,
    pub identity: u64,
    pub interval: Duration,
    last: Mutex<Instant>,
    writing: Mutex<()>,
    /// The first failed save, reported at the end.
    pub error: Mutex<Option<String>>,
}

impl Saver {
    pub fn new(path: PathBuf, identity: u64, interval: Duration) -> Saver {
        Saver {
            path,
            identity,
            interval,
            last: Mutex::new(Instant::now()),
            writing: Mutex::new(()),
            error: Mutex::new(None),
        }
    }

    /// The hook for [`crate::render::Job::after_tile`].
    pub fn after_tile(&self, store: &TileStore) {
        let due = self
            .last
            .lock()
            .map(|last| last.elapsed() >= self.interval)
            .unwrap_or(false);
        if !due {
            return;
        }
        let Ok(_writing) = self.writing.try_lock() else {
            return;
        };
        // Copy the tiles out under the lock, write without it.
        let bytes = {
            let tiles = store.lock().unwrap_or_else(|e| e.into_inner());
            encode(self.identity, &tiles)
        };
        if let Err(e) = crate::image::write_durably(&self.path, &bytes) {
            if let Ok(mut error) = self.error.lock() {
                error.get_or_insert(e.to_string());
            }
        }
        if let Ok(mut last) = self.last.lock() {
            *last = Instant::now();
        }
    }

    /// Saves `tiles` now.
    pub fn save(&self, tiles: &[Option<TileData>]) -> Result<(), crate::image::ImageError> {
        let _writing = self.writing.lock().unwrap_or_else(|e| e.into_inner());
        crate::image::write_durably(&self.path, &encode(self.identity, tiles))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Region;

    #[test]
    fn round_trip_and_refusals() {
        let part = Part {
            region: Region {
                x0: 3,
                y0: 0,
                x1: 40,
                y1: 20,
            },
            samples: 2..5,
        };
        let layout = part.tiles();
        assert_eq!(layout.len(), 3 * 2);
        let mut tiles: Vec<Option<TileData>> = vec![None; layout.len()];
        let n = layout[4].pixels();
        let sums = PixelSums {
            color: [-(1 << 100), 7, i128::MAX],
            coverage: 3,
            weight: 1 << 64,
            nonfinite: true,
        };
        tiles[4] = Some(TileData {
            pixels: (0..n).map(|i| Vec3::splat(i as f32 * 0.1)).collect(),
            alpha: vec![0.5; n],
            sums: vec![sums; n],
            first_hits: vec![FirstHit::BACKGROUND; n],
            variance: (0..n).map(|i| i as f32 * 0.25).collect(),
            variance_sums: Vec::new(),
        });
        let id = identity(42, &part, AovSet::default());
        let bytes = encode(id, &tiles);
        let path = Path::new("x.ckpt");
        assert_eq!(decode(path, &bytes, id, &part).unwrap(), tiles);
        let other = Part {
            samples: 2..6,
            ..part.clone()
        };
        assert_ne!(identity(42, &other, AovSet::default()), id);
        assert!(matches!(
            decode(path, &bytes, id ^ 1, &part),
            Err(CheckpointError::OtherRender { .. })
        ));
        let mut flipped = bytes.clone();
        flipped[40] ^= 4;
        assert!(matches!(
            decode(path, &flipped, id, &part),
            Err(CheckpointError::Damaged { .. })
        ));
        for cut in [0, 10, bytes.len() - 1] {
            assert!(decode(path, &bytes[..cut], id, &part).is_err());
        }
    }
}
