//! Blocks of tiles: a path-traced tile samples a margin around itself as wide as the filter
//! reaches (`pixels::filtered_sums`), so sixteen-pixel tiles under Mitsuba's Gaussian (radius 1.5,
//! a one-pixel margin) trace 27% more camera paths than they keep. A job of the render takes a
//! block of up to `side` × `side` neighbouring tiles and samples the block once, with one margin
//! (two-by-two blocks: 13% more; four-by-four: 6%), then cuts the result into its tiles. A pixel's
//! value does not depend on the rectangle it was rendered in (its neighbours' samples are pure
//! functions of pixel, index and seed, gathered in a fixed order), so the image is the same bits
//! for any blocking; only the ray counts drop. Tiles stay the unit of progress, the film, the
//! hooks and checkpoints.

use super::job::TileData;
use super::settings::Tile;
use std::collections::BTreeMap;

/// The side of the blocks, in tiles: the largest of 4, 2 and 1 that leaves at least eight jobs
/// per thread (the schedule stays balanced) and a block's traced samples within 16 MiB (24
/// bytes each and 8 per pixel of the filter's reach for their weights, `taken` per pixel); 1
/// without a margin (nothing to share).
pub(super) fn side(tiles: &[Tile], threads: usize, margin: u32, taken: usize) -> usize {
    if margin == 0 || tiles.is_empty() {
        return 1;
    }
    let columns = tiles.iter().take_while(|t| t.y0 == tiles[0].y0).count();
    let rows = tiles.len().div_ceil(columns.max(1));
    for side in [4usize, 2] {
        let blocks = columns.div_ceil(side) * rows.div_ceil(side);
        let width = side * super::settings::TILE as usize + 2 * margin as usize;
        let bytes = width * width * taken.max(1) * (24 + 8 * (2 * margin as usize + 1));
        if blocks >= 8 * threads.max(1) && bytes <= 16 << 20 {
            return side;
        }
    }
    1
}

/// One job: the tiles it renders (indices into the part's tiles) and the rectangle it samples
/// (their union).
pub(super) struct Job {
    pub tiles: Vec<usize>,
    pub rectangle: Tile,
}

/// The jobs over the unfinished tiles `todo` (indices into `tiles`, the part's row-major grid):
/// each whole `side` × `side` block of unfinished tiles is one job, and a tile whose block is
/// partly finished (a checkpoint's) is a job of its own.
pub(super) fn jobs(tiles: &[Tile], todo: &[usize], side: usize) -> Vec<Job> {
    let single = |i: usize| Job {
        tiles: vec![i],
        rectangle: tiles[i],
    };
    if side <= 1 || tiles.is_empty() {
        return todo.iter().map(|&i| single(i)).collect();
    }
    let columns = tiles.iter().take_while(|t| t.y0 == tiles[0].y0).count();
    let rows = tiles.len().div_ceil(columns);
    let mut blocks: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    for &i in todo {
        let (column, row) = (i % columns, i / columns);
        blocks
            .entry((row / side, column / side))
            .or_default()
            .push(i);
    }
    let mut out = Vec::new();
    for ((block_row, block_column), members) in blocks {
        let wide = side.min(columns - block_column * side);
        let high = side.min(rows - block_row * side);
        if members.len() != wide * high {
            out.extend(members.into_iter().map(single));
            continue;
        }
        let union = members.iter().fold(tiles[members[0]], |u, &i| Tile {
            x0: u.x0.min(tiles[i].x0),
            y0: u.y0.min(tiles[i].y0),
            x1: u.x1.max(tiles[i].x1),
            y1: u.y1.max(tiles[i].y1),
        });
        out.push(Job {
            tiles: members,
            rectangle: union,
        });
    }
    out
}

/// The part of a block's result that is `tile` (inside `block`).
pub(super) fn cut(data: &TileData, block: &Tile, tile: &Tile) -> TileData {
    if block == tile {
        return data.clone();
    }
    fn rows<T: Clone>(values: &[T], block: &Tile, tile: &Tile) -> Vec<T> {
        if values.is_empty() {
            return Vec::new();
        }
        let width = (block.x1 - block.x0) as usize;
        let mut out = Vec::with_capacity(tile.pixels());
        for y in tile.y0..tile.y1 {
            let start = (y - block.y0) as usize * width + (tile.x0 - block.x0) as usize;
            out.extend_from_slice(&values[start..start + (tile.x1 - tile.x0) as usize]);
        }
        out
    }
    TileData {
        pixels: rows(&data.pixels, block, tile),
        alpha: rows(&data.alpha, block, tile),
        sums: rows(&data.sums, block, tile),
        first_hits: rows(&data.first_hits, block, tile),
        variance: rows(&data.variance, block, tile),
        variance_sums: rows(&data.variance_sums, block, tile),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{Part, Region};
    use glam::Vec3;

    fn grid(width: u32, height: u32) -> Vec<Tile> {
        Part {
            region: Region::full(width, height),
            samples: 0..1,
        }
        .tiles()
    }

    #[test]
    fn whole_blocks_are_one_job_and_cover_every_tile_once() {
        // 5 x 3 tiles (80 x 40 pixels, the last row 8 high) in blocks of 2 x 2: 3 x 2 blocks.
        let tiles = grid(80, 40);
        assert_eq!(tiles.len(), 15);
        let todo: Vec<usize> = (0..15).collect();
        let jobs = jobs(&tiles, &todo, 2);
        assert_eq!(jobs.len(), 6);
        let mut seen: Vec<usize> = jobs.iter().flat_map(|j| j.tiles.clone()).collect();
        seen.sort();
        assert_eq!(seen, todo);
        // The first block is tiles 0, 1, 5, 6: pixels 0..32 x 0..32; the last is tile 14 alone.
        let first = &jobs[0];
        assert_eq!(first.tiles, vec![0, 1, 5, 6]);
        assert_eq!(
            (
                first.rectangle.x0,
                first.rectangle.y0,
                first.rectangle.x1,
                first.rectangle.y1
            ),
            (0, 0, 32, 32)
        );
        let last = jobs.last().unwrap();
        assert_eq!(last.tiles, vec![14]);
        assert_eq!((last.rectangle.x1, last.rectangle.y1), (80, 40));
        // A block with a finished tile (5) becomes single-tile jobs.
        let todo: Vec<usize> = (0..15).filter(|&i| i != 5).collect();
        let jobs = super::jobs(&tiles, &todo, 2);
        assert!(jobs.iter().any(|j| j.tiles == vec![0]) && jobs.iter().any(|j| j.tiles == vec![6]));
    }

    #[test]
    fn a_block_is_cut_into_its_tiles_row_by_row() {
        let block = Tile {
            x0: 16,
            y0: 0,
            x1: 20,
            y1: 3,
        };
        let tile = Tile {
            x0: 18,
            y0: 1,
            x1: 20,
            y1: 3,
        };
        let data = TileData {
            pixels: (0..12).map(|i| Vec3::splat(i as f32)).collect(),
            alpha: vec![1.0; 12],
            ..TileData::default()
        };
        let part = cut(&data, &block, &tile);
        let values: Vec<f32> = part.pixels.iter().map(|p| p.x).collect();
        assert_eq!(values, vec![6.0, 7.0, 10.0, 11.0]);
        assert_eq!(part.alpha.len(), 4);
        assert!(part.sums.is_empty() && part.first_hits.is_empty());
    }

    #[test]
    fn blocks_need_a_margin_and_enough_jobs() {
        let tiles = grid(128, 128); // 8 x 8 tiles
        assert_eq!(side(&tiles, 2, 1, 64), 2); // 16 blocks of 2 x 2; 4 of 4 x 4 are too few
        assert_eq!(side(&tiles, 2, 0, 64), 1);
        assert_eq!(side(&tiles, 1, 1, 64), 2);
        assert_eq!(side(&grid(256, 256), 2, 1, 64), 4);
        assert_eq!(side(&grid(256, 256), 2, 1, 4096), 1); // too many samples to hold
        assert_eq!(side(&grid(256, 256), 2, 1, 128), 2);
        assert_eq!(side(&grid(32, 32), 2, 1, 64), 1);
    }
}
