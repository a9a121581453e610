//! Height field: a grid of heights over the unit square, z = h(x, y) for x, y in [0, 1].
//!
//! The samples h[i, j] (column i, row j) sit at x = i / (columns - 1), y = j / (rows - 1); lucent
//! is z-up, so the heights are z, and the loader places the field like any other object. Each
//! cell [i, i + 1] x [j, j + 1] (in sample units) is split along the diagonal from (i + 1, j) to
//! (i, j + 1) into two triangles, as POV-Ray does: the lower one (i, j), (i + 1, j), (i, j + 1)
//! where the cell's local coordinates have s + t <= 1, and the upper one (i + 1, j + 1),
//! (i, j + 1), (i + 1, j). Between the samples the surface is the plane of its triangle, so h is
//! continuous and piecewise linear. The field is a surface, not a closed solid (no `contains`).
//!
//! Scene syntax:
//!
//! ```yaml
//! height_field: { image: "terrain.png", smooth: true, water_level: 0.0 }
//! height_field: { function: "0.3 * sin(10 * x) * cos(10 * y)", resolution: [512, 512], smooth: false }
//! ```
//!
//! * `image`: 8- or 16-bit grayscale or RGB PNG or TGA. The image's top row lies at the far edge
//!   y = 1 and its bottom row at y = 0 (POV-Ray's convention: its image rows run from z = 1 down to
//!   z = 0, and its z is lucent's y), the left column at x = 0. Heights in [0, 1]: a gray value
//!   over its maximum; a 16-bit RGB pixel's luminance 0.299 r + 0.587 g + 0.114 b; an 8-bit RGB
//!   pixel, as in POV-Ray, (256 red + green) / 65535, red the high byte and green the low byte of a
//!   16-bit height (the encoding of POV-Ray's own height field files, e.g. the SPD's `hf000.tga`;
//!   for a gray pixel, red = green = blue = v, it is v / 255, the luminance). Alpha is ignored.
//! * `function`: the expression sampled at `resolution` = [columns, rows] points.
//! * `smooth`: shading normals interpolated across each triangle from vertex normals, which are
//!   the grid's central-difference gradients (one-sided at the border).
//! * `water_level`: POV-Ray's: the points of the surface below it are removed (the surface is
//!   clipped by the plane z = water level), so cells entirely below it are not drawn. Without it
//!   nothing is removed.
//!
//! Intersection walks the cells along the ray's x-y path, front to back, under a min/max pyramid
//! that skips empty space: level 0 holds the [min, max] of the heights (above the water) of each
//! block of 4 x 4 cells, each further level the range of 4 x 4 blocks of the one below (blocks of
//! 4^k x 4^k cells), up to one block over the whole grid. From that block the traversal descends
//! only into the children whose height range overlaps the ray's z-range over the child's x-y
//! footprint: a box test, four children at a time in SIMD lanes, children in the order the ray
//! meets them (row by row, each row along x, both flipped to the ray's direction: for the cells
//! a ray crosses, that is their order along it). A 4 x 4 fan-out takes a ray down a 4096 x 4096
//! grid in 6 levels where a quadtree needs 12. At the cells, the two triangles get the watertight
//! test of Woop, Benthin and Wald (as [`super::Triangle`]), in sample units, where the corners have
//! integer x and y: a vertex shared by neighbouring cells has bitwise equal sheared coordinates in
//! both, a shared edge's edge function is computed from the same two vertices (negated exactly),
//! and one that rounds to 0 gets its exact sign in f64, so no ray slips between cells. The
//! footprints and height ranges are widened by a few ulps so that rounding never culls a cell
//! that test would hit.
//!
//! Memory: the grid (4 bytes a sample) and the pyramid, 8 bytes (min and max) a block: one block
//! per 16 cells at level 0 and 1/15 more above, about 0.53 bytes a sample. A 4096 x 4096 field
//! takes 67.1 + 9.0 MB.

use super::{LocalHit, RayShear, Surface};
use crate::geometry::{Aabb, Ray};
use glam::{Vec2, Vec3, Vec4, Vec4Swizzles};
use std::fmt;
use std::path::{Path, PathBuf};

/// Most samples along a side: sample coordinates, and the hit's packed cell index 2 i + 1, stay
/// exact integers in f32.
const MAX_SAMPLES_PER_SIDE: usize = 1 << 22;

/// Most pyramid levels: level L has blocks of 4^(L + 1) x 4^(L + 1) cells, and 4^11 >= 2^22.
const MAX_LEVELS: usize = 11;

/// Why [`HeightField::from_image`] failed.
#[derive(Debug, thiserror::Error)]
pub enum HeightFieldError {
    #[error("cannot open height field image {}: {source}", path.display())]
    Open {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot decode height field image {}: {source}", path.display())]
    Decode {
        path: PathBuf,
        #[source]
        source: ::image::ImageError,
    },
    #[error(
        "height field image {} is {width} x {height} pixels; it needs at least 2 x 2 and at most \
         {MAX_SAMPLES_PER_SIDE} a side",
        path.display()
    )]
    Size {
        path: PathBuf,
        width: u32,
        height: u32,
    },
}

/// The heights in a block of the pyramid (or a cell).
#[derive(Clone, Copy, Debug, PartialEq)]
struct HeightRange {
    min: f32,
    max: f32,
}

impl HeightRange {
    const EMPTY: HeightRange = HeightRange {
        min: f32::INFINITY,
        max: f32::NEG_INFINITY,
    };

    fn union(self, other: HeightRange) -> HeightRange {
        HeightRange {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
}

/// The height ranges of a block's 4 x 4 children (blocks of the level below): row j of `min`
/// and `max`, lane i, for child (i, j). A child beyond the grid has the empty range.
#[derive(Clone, Copy, Debug, PartialEq)]
struct RangeBlock {
    min: [Vec4; 4],
    max: [Vec4; 4],
}

/// One level of the pyramid: `width * height` blocks of 4^(level + 1) x 4^(level + 1) cells.
/// Above level 0, the children of block (x, y) are `RangeBlock` number `children + y * width + x`.
#[derive(Clone, Copy, Debug)]
struct PyramidLevel {
    width: u32,
    height: u32,
    children: usize,
}

/// A grid of heights over the unit square; see the module documentation.
#[derive(Clone)]
pub struct HeightField {
    columns: usize,
    rows: usize,
    /// Row-major, row 0 at y = 0.
    heights: Vec<f32>,
    /// Level 0 covers 4 x 4 cells a block; the last level is a single block, the root.
    levels: Vec<PyramidLevel>,
    /// The ranges of every block but the root, grouped by parent.
    blocks: Vec<RangeBlock>,
    range: HeightRange,
    smooth: bool,
    water_level: f32,
}

impl fmt::Debug for HeightField {
    // The samples would be millions of numbers.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("HeightField")
            .field("columns", &self.columns)
            .field("rows", &self.rows)
            .field("min", &self.range.min)
            .field("max", &self.range.max)
            .field("smooth", &self.smooth)
            .field("water_level", &self.water_level)
            .finish()
    }
}

/// The ray in sample units (x scaled by columns - 1, y by rows - 1; the same t), clipped to the
/// field's box, with what the traversal needs of it precomputed.
struct GridRay {
    origin: Vec3,
    /// 1 / direction, infinite where the ray does not move.
    inverse: Vec3,
    /// The watertight test's shear of the direction in sample units.
    shear: RayShear,
    /// The children of a block are visited in the ray's order: row by row, each row by x, child
    /// (i, j) at position (4 j + i) ^ flip, flip having 3 when x decreases and 12 when y does.
    /// `lane_order` maps a row's 4 bits into that order, `row_flip` is flip >> 2.
    flip: u32,
    lane_order: &'static [u8; 16],
    row_flip: usize,
    /// The box clip of the ray's range: no hit lies outside [t_enter, t_exit].
    t_enter: f32,
    t_exit: f32,
    /// Widening of the footprints (in sample units) and of the height ranges, so that rounding
    /// never culls a block a triangle test would hit.
    xy_pad: f32,
    z_pad: f32,
    /// The origin's z moved up and down by `z_pad`, and whether the ray does not move along z.
    z_for_low: Vec4,
    z_for_high: Vec4,
    z_frozen: bool,
}

impl GridRay {
    /// The t-intervals [near, far] in which the ray is over the four (widened) slabs
    /// [start + k size, start + (k + 1) size], k = 0..3, along x (`axis` 0) or y (1). A ray on a
    /// plane between two slabs is over both; one not moving along the axis is over a slab for all
    /// t or for none.
    #[inline(always)]
    fn slabs(&self, axis: usize, start: u32, size: u32) -> (Vec4, Vec4) {
        // Integers are exact in f32.
        let low = Vec4::new(0.0, 1.0, 2.0, 3.0) * size as f32 + start as f32;
        let high = low + size as f32;
        let (origin, inverse) = (self.origin[axis], self.inverse[axis]);
        if inverse.is_infinite() {
            let inside = low.cmple(Vec4::splat(origin)) & Vec4::splat(origin).cmple(high);
            let always = Vec4::select(inside, Vec4::NEG_INFINITY, Vec4::INFINITY);
            return (always, -always);
        }
        // The widening moves the low planes down and the high ones up, whatever the direction.
        let a = (low - (origin + self.xy_pad)) * inverse;
        let b = (high - (origin - self.xy_pad)) * inverse;
        (a.min(b), a.max(b))
    }

    /// The t-intervals in which the ray's z is in [low - z_pad, high + z_pad], lane by lane.
    #[inline(always)]
    fn height_intervals(&self, low: Vec4, high: Vec4) -> (Vec4, Vec4) {
        if self.z_frozen {
            let z = Vec4::splat(self.origin.z);
            let inside = (low - self.z_pad).cmple(z) & z.cmple(high + self.z_pad);
            let always = Vec4::select(inside, Vec4::NEG_INFINITY, Vec4::INFINITY);
            return (always, -always);
        }
        // The widening moves the low bounds down and the high ones up, whatever the direction.
        let a = (low - self.z_for_low) * self.inverse.z;
        let b = (high - self.z_for_high) * self.inverse.z;
        (a.min(b), a.max(b))
    }
}

/// A block on the traversal's current path above the current one: its children still to visit
/// (bit p of `children` for the child at position p of the ray's visiting order) and where the
/// ray enters them (`enter[4 j + i]` for child (i, j)).
#[derive(Clone, Copy, Debug, Default)]
struct Frame {
    x: u32,
    y: u32,
    children: u32,
    enter: [f32; 16],
}

/// A triangle hit inside the traversal: distance, cell and which of its triangles.
#[derive(Clone, Copy, Debug)]
struct CellHit {
    t: f32,
    column: u32,
    row: u32,
    upper: bool,
}

impl HeightField {
    /// A field of `columns` x `rows` samples, row-major with row 0 at y = 0 and column 0 at x = 0:
    /// sample (i, j) is `heights[j * columns + i]`, at x = i / (columns - 1), y = j / (rows - 1).
    /// None unless there are at least 2 x 2 (and at most 2^22 a side) finite samples, exactly
    /// columns * rows of them.
    pub fn from_samples(columns: usize, rows: usize, heights: Vec<f32>) -> Option<Self> {
        let valid_side = |n: usize| (2..=MAX_SAMPLES_PER_SIDE).contains(&n);
        if !valid_side(columns)
            || !valid_side(rows)
            || columns.checked_mul(rows) != Some(heights.len())
            || !heights.iter().all(|h| h.is_finite())
        {
            return None;
        }
        let range = heights
            .iter()
            .fold(HeightRange::EMPTY, |r, &h| HeightRange {
                min: r.min.min(h),
                max: r.max.max(h),
            });
        let (levels, blocks) = build_pyramid(columns, rows, &heights, f32::NEG_INFINITY);
        Some(HeightField {
            columns,
            rows,
            heights,
            levels,
            blocks,
            range,
            smooth: false,
            water_level: f32::NEG_INFINITY,
        })
    }

    /// Reads the heights from a PNG or TGA image (see the module documentation for the mapping of
    /// pixels to heights and of image rows to y). The decoded pixels go straight into the one f32
    /// grid, and the image is dropped before the pyramid is built.
    pub fn from_image(path: &Path) -> Result<Self, HeightFieldError> {
        crate::dependencies::note(path);
        let image = ::image::ImageReader::open(path)
            .and_then(|reader| reader.with_guessed_format())
            .map_err(|source| HeightFieldError::Open {
                path: path.to_owned(),
                source,
            })?
            .decode()
            .map_err(|source| HeightFieldError::Decode {
                path: path.to_owned(),
                source,
            })?;
        let (width, height) = (image.width(), image.height());
        let size_error = || HeightFieldError::Size {
            path: path.to_owned(),
            width,
            height,
        };
        let valid_side = |n: u32| (2..=MAX_SAMPLES_PER_SIDE).contains(&(n as usize));
        if !valid_side(width) || !valid_side(height) {
            return Err(size_error());
        }
        let heights = image_heights(image);
        HeightField::from_samples(width as usize, height as usize, heights).ok_or_else(size_error)
    }

    /// Smooth shading: normals interpolated from the vertex normals of the grid.
    pub fn with_smooth(mut self, smooth: bool) -> Self {
        self.smooth = smooth;
        self
    }

    /// Removes the points of the surface below `level` (POV-Ray's `water_level`); a level that is
    /// not a number is ignored.
    pub fn with_water_level(mut self, level: f32) -> Self {
        if !level.is_nan() && level != self.water_level {
            self.water_level = level;
            // The pyramid holds the ranges above the water.
            (self.levels, self.blocks) =
                build_pyramid(self.columns, self.rows, &self.heights, level);
        }
        self
    }

    pub fn columns(&self) -> usize {
        self.columns
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The samples, row-major, row 0 at y = 0.
    pub fn heights(&self) -> &[f32] {
        &self.heights
    }

    pub fn is_smooth(&self) -> bool {
        self.smooth
    }

    pub fn water_level(&self) -> f32 {
        self.water_level
    }

    /// Bytes held by the grid and the pyramid.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of_val(self.heights.as_slice())
            + std::mem::size_of_val(self.blocks.as_slice())
            + std::mem::size_of_val(self.levels.as_slice())
    }

    /// The lowest point drawn: the water level when it is above the lowest sample (clamped to the
    /// highest, so that a field entirely under water has a flat, finite box).
    fn lowest_drawn(&self) -> f32 {
        self.water_level.max(self.range.min).min(self.range.max)
    }

    #[inline(always)]
    fn height(&self, column: u32, row: u32) -> f32 {
        self.heights[row as usize * self.columns + column as usize]
    }

    /// The corners (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1) of cell (i, j).
    #[inline(always)]
    fn cell_heights(&self, column: u32, row: u32) -> Vec4 {
        let below = row as usize * self.columns + column as usize;
        let above = below + self.columns;
        Vec4::new(
            self.heights[below],
            self.heights[below + 1],
            self.heights[above],
            self.heights[above + 1],
        )
    }

    /// The nearest hit in the ray's range, from above or below. u = 2 i + (1 for the upper
    /// triangle) and v = j name the hit cell (i, j), exact integers in f32.
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        self.traverse::<false>(ray).map(|hit| {
            let packed = 2 * hit.column + u32::from(hit.upper);
            LocalHit::new(hit.t, packed as f32, hit.row as f32)
        })
    }

    /// Any hit in the ray's range: the traversal stops at the first one.
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.traverse::<true>(ray).is_some()
    }

    /// The ray in sample units clipped to the field's box, or None when it misses the box.
    #[inline(always)]
    fn grid_ray(&self, ray: &Ray) -> Option<GridRay> {
        let scale = Vec3::new((self.columns - 1) as f32, (self.rows - 1) as f32, 1.0);
        let origin = ray.origin * scale;
        let direction = ray.direction * scale;
        let inverse = direction.recip();
        let (low, high) = (self.lowest_drawn(), self.range.max);
        if self.water_level > high {
            return None;
        }
        // About 16 ulps of the coordinates involved: the slabs, the heights and the triangle
        // tests round differently.
        let xy_pad = 2e-6 * (origin.x.abs().max(origin.y.abs()) + scale.x.max(scale.y));
        let z_pad = 4e-6 * (origin.z.abs() + low.abs().max(high.abs()));
        let box_min = Vec3::new(-xy_pad, -xy_pad, low - z_pad);
        let box_max = Vec3::new(scale.x + xy_pad, scale.y + xy_pad, high + z_pad);
        let axis = |k: usize| slab(box_min[k], box_max[k], origin[k], inverse[k]);
        let ((x_near, x_far), (y_near, y_far), (z_near, z_far)) = (axis(0), axis(1), axis(2));
        let enter = x_near.max(y_near).max(z_near).max(ray.t_min);
        let exit = x_far.min(y_far).min(z_far).min(ray.t_max);
        if !(enter <= exit) {
            return None;
        }
        Some(GridRay {
            origin,
            inverse,
            shear: RayShear::new(direction),
            flip: if inverse.x < 0.0 { 3 } else { 0 } | if inverse.y < 0.0 { 12 } else { 0 },
            lane_order: if inverse.x < 0.0 {
                &REVERSED_NIBBLE
            } else {
                &SAME_NIBBLE
            },
            row_flip: if inverse.y < 0.0 { 3 } else { 0 },
            t_enter: enter,
            t_exit: exit,
            xy_pad,
            z_pad,
            z_for_low: Vec4::splat(origin.z + z_pad),
            z_for_high: Vec4::splat(origin.z - z_pad),
            z_frozen: inverse.z.is_infinite(),
        })
    }

    /// Front-to-back traversal of the pyramid down to the cells, a frame per level on the current
    /// path. With `ANY`, returns the first hit found; otherwise the nearest in the ray's range.
    #[inline(always)]
    fn traverse<const ANY: bool>(&self, ray: &Ray) -> Option<CellHit> {
        let grid = self.grid_ray(ray)?;
        let mut nearest: Option<CellHit> = None;
        let mut t_best = ray.t_max;
        // Culling stops at the box's exit too (finite, unlike t_max or the slabs of an axis the
        // ray does not move along).
        let mut t_cut = grid.t_exit;
        let top = self.levels.len() - 1;
        // The current block (level, x, y) and its children left to visit stay in registers; the
        // frames keep the blocks above it on the path.
        let mut frames = [Frame::default(); MAX_LEVELS];
        let (mut level, mut x, mut y) = (top, 0, 0);
        let mut children = self.visit(&grid, level, x, y, t_cut, &mut frames[level].enter);
        loop {
            if children == 0 {
                if level == top {
                    break;
                }
                level += 1;
                let frame = &frames[level];
                (x, y, children) = (frame.x, frame.y, frame.children);
                continue;
            }
            // The nearest child left, child 4 j + i; skipped when a hit was found before it.
            let child = (children.trailing_zeros() ^ grid.flip) as usize;
            children &= children - 1;
            if frames[level].enter[child] > t_cut {
                continue;
            }
            let (child_x, child_y) = (4 * x + (child & 3) as u32, 4 * y + (child >> 2) as u32);
            if level > 0 {
                frames[level].x = x;
                frames[level].y = y;
                frames[level].children = children;
                (level, x, y) = (level - 1, child_x, child_y);
                children = self.visit(&grid, level, x, y, t_cut, &mut frames[level].enter);
                continue;
            }
            let (x, y) = (child_x, child_y);
            if let Some((t, upper)) =
                self.intersect_cell(&grid, x, y, self.cell_heights(x, y), ray.t_min, t_best)
            {
                let hit = CellHit {
                    t,
                    column: x,
                    row: y,
                    upper,
                };
                if ANY {
                    return Some(hit);
                }
                t_best = t;
                t_cut = t_cut.min(t);
                nearest = Some(hit);
            }
        }
        nearest
    }

    /// Which of the 4 x 4 children (blocks of the level below, or cells) of block (x, y) of
    /// `level` the ray passes over within their heights above the water, before `t_cut`: the
    /// bitmask in the ray's visiting order. Writes where the ray enters child (i, j) to
    /// `enter[4 j + i]`.
    #[inline(always)]
    fn visit(
        &self,
        grid: &GridRay,
        level: usize,
        x: u32,
        y: u32,
        t_cut: f32,
        enter: &mut [f32; 16],
    ) -> u32 {
        let size = 1u32 << (2 * level);
        let (x_near, x_far) = grid.slabs(0, 4 * size * x, size);
        let (y_near, y_far) = grid.slabs(1, 4 * size * y, size);
        let (y_near, y_far) = (y_near.to_array(), y_far.to_array());
        let cells;
        let ranges = if level == 0 {
            cells = self.cell_ranges(x, y);
            &cells
        } else {
            let level = &self.levels[level];
            debug_assert!(x < level.width && y < level.height);
            &self.blocks[level.children + (y * level.width + x) as usize]
        };
        let x_near = x_near.max(Vec4::splat(grid.t_enter));
        let x_far = x_far.min(Vec4::splat(t_cut));
        let mut children = 0;
        for j in 0..4 {
            // Where the ray is over each child of row j and within its heights above the water:
            // a box test, empty for the children under water or beyond the grid.
            let (low, high) = (ranges.min[j], ranges.max[j]);
            let (z_near, z_far) = grid.height_intervals(low, high);
            let row_enter = x_near.max(Vec4::splat(y_near[j])).max(z_near);
            let row_exit = x_far.min(Vec4::splat(y_far[j])).min(z_far);
            let overlapping = row_enter.cmple(row_exit) & low.cmple(high);
            // The row's bits, lanes in the ray's order along x, at its place in the order along y.
            let lanes = grid.lane_order[overlapping.bitmask() as usize];
            children |= u32::from(lanes) << (4 * (j ^ grid.row_flip));
            enter[4 * j..4 * j + 4].copy_from_slice(&row_enter.to_array());
        }
        children
    }

    /// The height ranges above the water of the 4 x 4 cells of level-0 block (x, y), from its
    /// 5 x 5 samples; empty for the cells beyond the grid or under water.
    #[inline(always)]
    fn cell_ranges(&self, x: u32, y: u32) -> RangeBlock {
        let (cells_x, cells_y) = (self.columns - 1, self.rows - 1);
        let (i0, j0) = (4 * x as usize, 4 * y as usize);
        let mut ranges = RangeBlock {
            min: [Vec4::INFINITY; 4],
            max: [Vec4::NEG_INFINITY; 4],
        };
        if i0 + 4 <= cells_x && j0 + 4 <= cells_y {
            // Inside the grid: each row of samples as its 4 left and its 4 right corners.
            let corners = |j: usize| {
                let row = &self.heights[(j0 + j) * self.columns + i0..][..5];
                (Vec4::from_slice(&row[..4]), Vec4::from_slice(&row[1..]))
            };
            let water = Vec4::splat(self.water_level);
            let mut below = corners(0);
            for j in 0..4 {
                let above = corners(j + 1);
                let lowest = below.0.min(below.1).min(above.0.min(above.1));
                ranges.min[j] = lowest.max(water);
                ranges.max[j] = below.0.max(below.1).max(above.0.max(above.1));
                below = above;
            }
            return ranges;
        }
        // At the far borders, cell by cell.
        for j in 0..4.min(cells_y.saturating_sub(j0)) {
            for i in 0..4.min(cells_x.saturating_sub(i0)) {
                let corners = self.cell_heights((i0 + i) as u32, (j0 + j) as u32);
                ranges.min[j][i] = corners.min_element().max(self.water_level);
                ranges.max[j][i] = corners.max_element();
            }
        }
        ranges
    }

    /// The nearer hit of the two triangles of cell (i, j) in (t_min, t_max) and not under water,
    /// and whether it is the upper one. `h` holds the corners (i, j), (i + 1, j), (i, j + 1),
    /// (i + 1, j + 1): A, B, C, D.
    #[inline(always)]
    fn intersect_cell(
        &self,
        ray: &GridRay,
        column: u32,
        row: u32,
        h: Vec4,
        t_min: f32,
        t_max: f32,
    ) -> Option<(f32, bool)> {
        // One SIMD lane per corner, relative to the origin. Integer coordinates are exact, so a
        // corner shared with a neighbouring cell gets bitwise the same values there.
        let (i, j) = (column as f32, row as f32);
        let o = ray.origin;
        let xs = Vec4::new(i, i + 1.0, i, i + 1.0) - o.x;
        let ys = Vec4::new(j, j, j + 1.0, j + 1.0) - o.y;
        let zs = h - o.z;
        let columns = [xs, ys, zs];
        let shear = &ray.shear;
        let z = columns[shear.kz];
        let x = columns[shear.kx] - shear.shear_x * z;
        let y = columns[shear.ky] - shear.shear_y * z;
        // Edge functions e(p, q) = p.x q.y - p.y q.x of the outer edges AB, BD, DC, CA (lanes)
        // and of the diagonal BC; e(q, p) = -e(p, q) exactly, so neighbours agree on shared edges.
        let mut outer = x.xywz() * y.ywzx() - y.xywz() * x.ywzx();
        let mut diagonal = x.y * y.z - y.y * x.z;
        if outer.cmpeq(Vec4::ZERO).any() || diagonal == 0.0 {
            (outer, diagonal) = edge_functions_f64(x, y);
        }
        // Triangle (a, b, c): the weight of a is e(b, c), of b e(c, a), of c e(a, b).
        let lower = triangle_hit(
            [diagonal, outer.w, outer.x],
            [z.x, z.y, z.z],
            [h.x, h.y, h.z],
            shear.scale_z,
            t_min,
            t_max,
            self.water_level,
        );
        let t_max = lower.unwrap_or(t_max);
        let upper = triangle_hit(
            [-diagonal, outer.y, outer.z],
            [z.w, z.z, z.y],
            [h.w, h.z, h.y],
            shear.scale_z,
            t_min,
            t_max,
            self.water_level,
        );
        match upper {
            Some(t) => Some((t, true)),
            None => lower.map(|t| (t, false)),
        }
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let cells_x = (self.columns - 1) as u32;
        let cells_y = (self.rows - 1) as u32;
        // Clamped: a hit from elsewhere must not index out of the grid.
        let packed = hit.u.max(0.0) as u32;
        let (i, j) = (
            (packed / 2).min(cells_x - 1),
            (hit.v.max(0.0) as u32).min(cells_y - 1),
        );
        let upper = packed % 2 == 1;
        let (sx, sy) = (cells_x as f32, cells_y as f32);
        let p = ray.at(hit.t);
        // Local coordinates in the cell, moved into the hit triangle against rounding.
        let s = (p.x * sx - i as f32).clamp(0.0, 1.0);
        let t = (p.y * sy - j as f32).clamp(0.0, 1.0);
        let h = self.cell_heights(i, j);
        // Weights and grid positions of the triangle's three corners.
        let (weights, corners, geometric) = if upper {
            // From corner D: a = 1 - s along -x to C, b = 1 - t along -y to B.
            let (a, b) = inside_unit_triangle(1.0 - s, 1.0 - t);
            let normal = Vec3::new((h.z - h.w) * sx, (h.y - h.w) * sy, 1.0);
            ([1.0 - a - b, a, b], [(1, 1), (0, 1), (1, 0)], normal)
        } else {
            let (a, b) = inside_unit_triangle(s, t);
            let normal = Vec3::new(-(h.y - h.x) * sx, -(h.z - h.x) * sy, 1.0);
            ([1.0 - a - b, a, b], [(0, 0), (1, 0), (0, 1)], normal)
        };
        let geometric_normal = geometric.normalize();
        let corner_height = |(di, dj): (u32, u32)| h[(di + 2 * dj) as usize];
        let z: f32 = (0..3).map(|k| weights[k] * corner_height(corners[k])).sum();
        let (s, t) = if upper {
            (1.0 - weights[1], 1.0 - weights[2])
        } else {
            (weights[1], weights[2])
        };
        let point = Vec3::new((i as f32 + s) / sx, (j as f32 + t) / sy, z);
        let shading_normal = if self.smooth {
            let interpolated: Vec3 = (0..3)
                .map(|k| weights[k] * self.vertex_normal(i + corners[k].0, j + corners[k].1))
                .sum();
            let interpolated = interpolated.normalize_or(geometric_normal);
            // On the geometric side, so that shading and ray offsets agree.
            if interpolated.dot(geometric_normal) < 0.0 {
                -interpolated
            } else {
                interpolated
            }
        } else {
            geometric_normal
        };
        Surface {
            point,
            geometric_normal,
            shading_normal,
            uv: Vec2::new(point.x, point.y),
        }
    }

    /// The unit normal at sample (i, j) from the central-difference gradient of the grid
    /// (one-sided at the border).
    fn vertex_normal(&self, column: u32, row: u32) -> Vec3 {
        let cells_x = (self.columns - 1) as u32;
        let cells_y = (self.rows - 1) as u32;
        let slope = |lo: (u32, u32), hi: (u32, u32), cells: u32, span: u32| {
            (self.height(hi.0, hi.1) - self.height(lo.0, lo.1)) * cells as f32 / span as f32
        };
        let (left, right) = (column.saturating_sub(1), (column + 1).min(cells_x));
        let (down, up) = (row.saturating_sub(1), (row + 1).min(cells_y));
        let dx = slope((left, row), (right, row), cells_x, right - left);
        let dy = slope((column, down), (column, up), cells_y, up - down);
        Vec3::new(-dx, -dy, 1.0).normalize()
    }

    /// [0, 1] x [0, 1] x [lowest point drawn, highest sample].
    pub fn bounds(&self) -> Aabb {
        Aabb::new(
            Vec3::new(0.0, 0.0, self.lowest_drawn()),
            Vec3::new(1.0, 1.0, self.range.max),
        )
    }
}

/// 4-bit masks unchanged, and with their bits reversed (bit i to bit 3 - i).
const SAME_NIBBLE: [u8; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];
const REVERSED_NIBBLE: [u8; 16] = [0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15];

/// The t-interval [near, far] in which the ray is inside the slab [low, high] along one axis. A
/// ray that does not move along the axis is inside for all t or for none.
#[inline(always)]
fn slab(low: f32, high: f32, origin: f32, inverse: f32) -> (f32, f32) {
    if inverse.is_infinite() {
        return if low <= origin && origin <= high {
            (f32::NEG_INFINITY, f32::INFINITY)
        } else {
            (f32::INFINITY, f32::NEG_INFINITY)
        };
    }
    let (a, b) = ((low - origin) * inverse, (high - origin) * inverse);
    (a.min(b), a.max(b))
}

/// (a, b) moved onto the triangle a, b >= 0, a + b <= 1 (inputs are already >= 0).
fn inside_unit_triangle(a: f32, b: f32) -> (f32, f32) {
    let sum = a + b;
    if sum > 1.0 {
        (a / sum, b / sum)
    } else {
        (a, b)
    }
}

/// The watertight test's last step for one triangle with edge-function weights `w` (of its
/// vertices), their depths along the ray's major axis and their heights: the t of the hit, if the
/// ray passes inside (no two weights of opposite sign), the t is in (t_min, t_max) and the hit is
/// not below the water.
#[inline(always)]
fn triangle_hit(
    w: [f32; 3],
    depths: [f32; 3],
    heights: [f32; 3],
    scale_z: f32,
    t_min: f32,
    t_max: f32,
    water_level: f32,
) -> Option<f32> {
    let negative = w[0] < 0.0 || w[1] < 0.0 || w[2] < 0.0;
    let positive = w[0] > 0.0 || w[1] > 0.0 || w[2] > 0.0;
    if negative && positive {
        return None;
    }
    let determinant = w[0] + w[1] + w[2];
    if determinant == 0.0 {
        // The ray lies in the triangle's plane.
        return None;
    }
    let inverse = 1.0 / determinant;
    let t = scale_z * (w[0] * depths[0] + w[1] * depths[1] + w[2] * depths[2]) * inverse;
    if !(t > t_min && t < t_max) {
        return None;
    }
    let height = (w[0] * heights[0] + w[1] * heights[1] + w[2] * heights[2]) * inverse;
    (height >= water_level).then_some(t)
}

/// The five edge functions of a cell recomputed in f64 from the corners' sheared (x, y): products
/// of f32 values are exact there, so every sign is exact. Only reached when an f32 edge function
/// rounds to exactly 0 (a ray through an edge or a corner, or grazing one).
#[cold]
#[inline(never)]
fn edge_functions_f64(x: Vec4, y: Vec4) -> (Vec4, f32) {
    let edge = |p: usize, q: usize| {
        (f64::from(x[p]) * f64::from(y[q]) - f64::from(y[p]) * f64::from(x[q])) as f32
    };
    (
        Vec4::new(edge(0, 1), edge(1, 3), edge(3, 2), edge(2, 0)),
        edge(1, 2),
    )
}

/// The part of `range` above `water_level`: empty (min > max) when it is all under water.
fn above_water(range: HeightRange, water_level: f32) -> HeightRange {
    HeightRange {
        min: range.min.max(water_level),
        max: range.max,
    }
}

/// The min/max pyramid: level 0 holds the height range above the water of each block of 4 x 4
/// cells (5 x 5 samples, fewer at the far borders), each further level the union of 4 x 4 blocks
/// of the one below, up to a single block. Each level's ranges are stored as the `RangeBlock`s
/// of their parents. A block entirely under water has an empty range.
fn build_pyramid(
    columns: usize,
    rows: usize,
    heights: &[f32],
    water_level: f32,
) -> (Vec<PyramidLevel>, Vec<RangeBlock>) {
    let (cells_x, cells_y) = (columns - 1, rows - 1);
    let (mut width, mut height) = (cells_x.div_ceil(4), cells_y.div_ceil(4));
    // The current level's ranges, row-major, until they are grouped under their parents.
    let mut current = Vec::with_capacity(width * height);
    for by in 0..height {
        let rows_in_block = 4 * by..=(4 * by + 4).min(cells_y);
        for bx in 0..width {
            let columns_in_block = 4 * bx..=(4 * bx + 4).min(cells_x);
            let range = rows_in_block
                .clone()
                .flat_map(|j| heights[j * columns..][columns_in_block.clone()].iter())
                .fold(HeightRange::EMPTY, |r, &h| HeightRange {
                    min: r.min.min(h),
                    max: r.max.max(h),
                });
            current.push(above_water(range, water_level));
        }
    }
    let mut levels = vec![PyramidLevel {
        width: width as u32,
        height: height as u32,
        children: 0,
    }];
    let mut blocks = Vec::with_capacity(width * height / 15 + 8);
    while width > 1 || height > 1 {
        let (parent_width, parent_height) = (width.div_ceil(4), height.div_ceil(4));
        let children = blocks.len();
        let mut parents = Vec::with_capacity(parent_width * parent_height);
        for py in 0..parent_height {
            for px in 0..parent_width {
                let mut block = RangeBlock {
                    min: [Vec4::INFINITY; 4],
                    max: [Vec4::NEG_INFINITY; 4],
                };
                let mut union = HeightRange::EMPTY;
                for j in 0..4 {
                    for i in 0..4 {
                        let (x, y) = (4 * px + i, 4 * py + j);
                        if x < width && y < height {
                            let range = current[y * width + x];
                            block.min[j][i] = range.min;
                            block.max[j][i] = range.max;
                            union = union.union(range);
                        }
                    }
                }
                blocks.push(block);
                parents.push(union);
            }
        }
        levels.push(PyramidLevel {
            width: parent_width as u32,
            height: parent_height as u32,
            children,
        });
        current = parents;
        (width, height) = (parent_width, parent_height);
    }
    (levels, blocks)
}

/// Luminance of linear RGB weights (Rec. 601), as POV-Ray's gray scale.
fn luminance(r: f32, g: f32, b: f32) -> f32 {
    0.299 * r + 0.587 * g + 0.114 * b
}

/// The heights of a decoded image, row-major with the image's bottom row first (row 0 at y = 0),
/// written straight into one f32 grid. Consumes the image, so it is freed before the caller
/// builds the pyramid.
fn image_heights(image: ::image::DynamicImage) -> Vec<f32> {
    use ::image::DynamicImage;
    let width = image.width() as usize;
    let mut heights = Vec::with_capacity(width * image.height() as usize);
    // Image rows run top to bottom; the grid's run from y = 0, the image's bottom.
    fn push_rows<T: Copy>(
        heights: &mut Vec<f32>,
        samples: &[T],
        width: usize,
        channels: usize,
        height_of: impl Fn(&[T]) -> f32,
    ) {
        for row in samples.chunks_exact(width * channels).rev() {
            heights.extend(row.chunks_exact(channels).map(&height_of));
        }
    }
    const MAX8: f32 = 255.0;
    const MAX16: f32 = 65535.0;
    // POV-Ray's 16-bit heights in 8-bit RGB: red the high byte, green the low byte.
    let red_green = |p: &[u8]| (256.0 * f32::from(p[0]) + f32::from(p[1])) / MAX16;
    let rgb16 = |p: &[u16]| luminance(f32::from(p[0]), f32::from(p[1]), f32::from(p[2])) / MAX16;
    match &image {
        DynamicImage::ImageLuma8(b) => {
            push_rows(&mut heights, b, width, 1, |p| f32::from(p[0]) / MAX8)
        }
        DynamicImage::ImageLumaA8(b) => {
            push_rows(&mut heights, b, width, 2, |p| f32::from(p[0]) / MAX8)
        }
        DynamicImage::ImageRgb8(b) => push_rows(&mut heights, b, width, 3, red_green),
        DynamicImage::ImageRgba8(b) => push_rows(&mut heights, b, width, 4, red_green),
        DynamicImage::ImageLuma16(b) => {
            push_rows(&mut heights, b, width, 1, |p| f32::from(p[0]) / MAX16)
        }
        DynamicImage::ImageLumaA16(b) => {
            push_rows(&mut heights, b, width, 2, |p| f32::from(p[0]) / MAX16)
        }
        DynamicImage::ImageRgb16(b) => push_rows(&mut heights, b, width, 3, rgb16),
        DynamicImage::ImageRgba16(b) => push_rows(&mut heights, b, width, 4, rgb16),
        DynamicImage::ImageRgb32F(b) => {
            push_rows(&mut heights, b, width, 3, |p| luminance(p[0], p[1], p[2]))
        }
        DynamicImage::ImageRgba32F(b) => {
            push_rows(&mut heights, b, width, 4, |p| luminance(p[0], p[1], p[2]))
        }
        // Layouts added to the image crate later: through 16-bit gray.
        other => push_rows(&mut heights, &other.to_luma16(), width, 1, |p| {
            f32::from(p[0]) / MAX16
        }),
    }
    heights
}

impl HeightField {
    /// Bytes this height field holds on the heap (the grid and its range pyramid), for the memory
    /// estimate.
    pub(crate) fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(self)
            + size_of_val(self.heights.as_slice())
            + size_of_val(self.levels.as_slice())
            + size_of_val(self.blocks.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::*;
    use crate::shape::Triangle;

    /// A random field with heights in [0, 0.5).
    fn random_field(columns: usize, rows: usize, seed: u64) -> HeightField {
        let mut rng = Rng::new(seed, 7);
        let heights = (0..columns * rows).map(|_| 0.5 * rng.next_f32()).collect();
        HeightField::from_samples(columns, rows, heights).unwrap()
    }

    /// The function form: f sampled at columns x rows points of the unit square.
    fn function_field(columns: usize, rows: usize, f: impl Fn(f32, f32) -> f32) -> HeightField {
        let mut heights = Vec::with_capacity(columns * rows);
        for j in 0..rows {
            for i in 0..columns {
                let (x, y) = (
                    i as f32 / (columns - 1) as f32,
                    j as f32 / (rows - 1) as f32,
                );
                heights.push(f(x, y));
            }
        }
        HeightField::from_samples(columns, rows, heights).unwrap()
    }

    fn sine_field() -> HeightField {
        function_field(33, 29, |x, y| 0.3 * (10.0 * x).sin() * (10.0 * y).cos())
    }

    fn vertex(field: &HeightField, i: usize, j: usize) -> Vec3 {
        Vec3::new(
            i as f32 / (field.columns - 1) as f32,
            j as f32 / (field.rows - 1) as f32,
            field.heights[j * field.columns + i],
        )
    }

    /// Every cell's two triangles as [`Triangle`]s in the unit square, split as documented:
    /// lower (A, B, C), upper (D, C, B), with their cell and which one.
    fn oracle_triangles(field: &HeightField) -> Vec<(Triangle, u32, u32, bool)> {
        let mut triangles = Vec::new();
        for j in 0..field.rows - 1 {
            for i in 0..field.columns - 1 {
                let a = vertex(field, i, j);
                let b = vertex(field, i + 1, j);
                let c = vertex(field, i, j + 1);
                let d = vertex(field, i + 1, j + 1);
                let (i, j) = (i as u32, j as u32);
                triangles.push((Triangle::new(a, b, c).unwrap(), i, j, false));
                triangles.push((Triangle::new(d, c, b).unwrap(), i, j, true));
            }
        }
        triangles
    }

    /// The brute-force answer: the nearest hit of all the triangles whose hit point is not below
    /// `water_level`, with that triangle.
    fn oracle(
        triangles: &[(Triangle, u32, u32, bool)],
        ray: &Ray,
        water_level: f32,
    ) -> Option<(LocalHit, usize)> {
        triangles
            .iter()
            .enumerate()
            .filter_map(|(k, (triangle, ..))| {
                let hit = triangle.intersect(ray)?;
                let [h0, h1, h2] = triangle.vertices().map(|v| v.z);
                let z = (1.0 - hit.u - hit.v) * h0 + hit.u * h1 + hit.v * h2;
                (z >= water_level).then_some((hit, k))
            })
            .min_by(|a, b| a.0.t.total_cmp(&b.0.t))
    }

    /// f64 barycentric margin of the line of `ray` through `triangle`: the smallest weight,
    /// negative outside (Moller-Trumbore in f64).
    fn margin(triangle: &Triangle, ray: &Ray) -> f64 {
        let [v0, v1, v2] = triangle.vertices().map(|v| v.as_dvec3());
        let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
        let (e1, e2) = (v1 - v0, v2 - v0);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            return 0.0;
        }
        let s = o - v0;
        let q = s.cross(e1);
        let (u, v) = (s.dot(p) / det, d.dot(q) / det);
        u.min(v).min(1.0 - u - v)
    }

    fn triangle_of(triangles: &[(Triangle, u32, u32, bool)], hit: &LocalHit) -> usize {
        let packed = hit.u as u32;
        let (i, j, upper) = (packed / 2, hit.v as u32, packed % 2 == 1);
        triangles
            .iter()
            .position(|&(_, ti, tj, tu)| (ti, tj, tu) == (i, j, upper))
            .unwrap()
    }

    /// Compares the field with the brute force on `rays`. A disagreement (hit against miss, or
    /// distances further apart than rounding allows) is tolerated only when a hit involved lies
    /// within 1e-4 (barycentric) of its triangle's border, where the grid's sample units and
    /// the unit square round differently: at most `max_marginal` of them. Returns (hits, misses).
    fn agree_with_oracle(field: &HeightField, rays: &[Ray], max_marginal: usize) -> (usize, usize) {
        let triangles = oracle_triangles(field);
        let (mut hits, mut misses, mut marginal) = (0, 0, 0);
        for ray in rays {
            let expected = oracle(&triangles, ray, field.water_level);
            let found = field.intersect(ray);
            assert_eq!(field.occluded(ray), found.is_some(), "{ray:?}");
            let agree = match (found, expected) {
                (None, None) => {
                    misses += 1;
                    true
                }
                (Some(hit), Some((reference, k))) => {
                    hits += 1;
                    // Distance is ill-conditioned for grazing rays: scale by 1 / |cos|.
                    let cosine = ray.direction.dot(triangles[k].0.face_normal()).abs();
                    let tolerance = 2e-6 * (1.0 + reference.t) / cosine.max(1e-3);
                    (hit.t - reference.t).abs() <= tolerance
                }
                _ => false,
            };
            if !agree {
                let mut near_border = false;
                if let Some(hit) = found {
                    near_border |= margin(&triangles[triangle_of(&triangles, &hit)].0, ray) < 1e-4;
                }
                if let Some((_, k)) = expected {
                    near_border |= margin(&triangles[k].0, ray) < 1e-4;
                }
                assert!(
                    near_border,
                    "found {found:?}, expected {expected:?} for {ray:?}"
                );
                marginal += 1;
            }
        }
        assert!(
            marginal <= max_marginal,
            "{marginal} marginal disagreements"
        );
        (hits, misses)
    }

    /// Seeded rays of every kind at a field whose heights lie in [low, high]: from above, from
    /// the sides, grazing, from below, and from random points in random directions.
    fn random_rays(seed: u64, count: usize, low: f32, high: f32) -> Vec<Ray> {
        let mut rng = Rng::new(seed, 1);
        let span = high - low;
        let target_box = (Vec3::new(0.0, 0.0, low), Vec3::new(1.0, 1.0, high));
        (0..count)
            .map(|n| {
                let target = random_in_box(&mut rng, target_box.0, target_box.1);
                let origin = match n % 5 {
                    // Above.
                    0 => random_in_box(
                        &mut rng,
                        Vec3::new(-0.5, -0.5, high + 0.2),
                        Vec3::new(1.5, 1.5, high + 2.0),
                    ),
                    // From a side, level with the surface.
                    1 => {
                        let side = rng.next_f32() * std::f32::consts::TAU;
                        let z = low - 0.2 * span + 1.4 * span * rng.next_f32();
                        Vec3::new(0.5 + 2.0 * side.cos(), 0.5 + 2.0 * side.sin(), z)
                    }
                    // Grazing: nearly horizontal (every other one exactly), aimed at a point on
                    // the surface's level.
                    2 => {
                        let side = rng.next_f32() * std::f32::consts::TAU;
                        let rise = 0.04 * (rng.next_f32() - 0.5);
                        let rise = if n % 10 == 2 { 0.0 } else { rise };
                        target + Vec3::new(1.5 * side.cos(), 1.5 * side.sin(), rise)
                    }
                    // Below.
                    3 => random_in_box(
                        &mut rng,
                        Vec3::new(-0.5, -0.5, low - 2.0),
                        Vec3::new(1.5, 1.5, low - 0.2),
                    ),
                    // Anywhere in and around the box, in any direction.
                    _ => {
                        let origin = random_in_box(
                            &mut rng,
                            Vec3::new(-0.2, -0.2, low - 0.1),
                            Vec3::new(1.2, 1.2, high + 0.1),
                        );
                        return Ray::new(origin, random_unit(&mut rng));
                    }
                };
                Ray::new(origin, (target - origin).normalize())
            })
            .collect()
    }

    #[test]
    fn from_samples_validates_its_input() {
        assert!(HeightField::from_samples(2, 2, vec![0.0; 4]).is_some());
        assert!(
            HeightField::from_samples(1, 4, vec![0.0; 4]).is_none(),
            "one column"
        );
        assert!(
            HeightField::from_samples(4, 1, vec![0.0; 4]).is_none(),
            "one row"
        );
        assert!(
            HeightField::from_samples(3, 3, vec![0.0; 8]).is_none(),
            "too few"
        );
        assert!(
            HeightField::from_samples(3, 3, vec![0.0; 10]).is_none(),
            "too many"
        );
        assert!(HeightField::from_samples(usize::MAX, 2, vec![0.0; 4]).is_none());
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert!(HeightField::from_samples(2, 2, vec![0.0, bad, 0.0, 0.0]).is_none());
        }
        let field = HeightField::from_samples(3, 2, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!((field.columns(), field.rows()), (3, 2));
        assert_eq!(field.heights()[4], 4.0);
        assert!(!field.is_smooth() && field.water_level() == f32::NEG_INFINITY);
        // Nothing removed by default: negative heights are drawn.
        let below_zero = HeightField::from_samples(2, 2, vec![-1.0; 4]).unwrap();
        assert!(below_zero
            .intersect(&Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z))
            .is_some());
        // The debug form names the size, not the samples.
        let text = format!("{field:?}");
        assert!(
            text.contains("columns: 3") && !text.contains("4.0"),
            "{text}"
        );
    }

    #[test]
    fn flat_and_tilted_fields() {
        // A flat field at 0.5: straight down from height 2 the hit is 1.5 away, facing up, with
        // uv the hit's (x, y).
        let flat = HeightField::from_samples(3, 4, vec![0.5; 12]).unwrap();
        let ray = Ray::new(Vec3::new(0.3, 0.7, 2.0), -Vec3::Z);
        let hit = flat.intersect(&ray).unwrap();
        assert!((hit.t - 1.5).abs() < 1e-6, "{hit:?}");
        let s = flat.surface(&ray, &hit);
        assert!((s.point - Vec3::new(0.3, 0.7, 0.5)).length() < 1e-6);
        assert!((s.geometric_normal - Vec3::Z).length() < 1e-6);
        assert!((s.uv - Vec2::new(0.3, 0.7)).length() < 1e-6);
        // From below the same point, 1.5 away from z = -1: the surface is two-sided.
        let up = Ray::new(Vec3::new(0.3, 0.7, -1.0), Vec3::Z);
        assert!((flat.intersect(&up).unwrap().t - 1.5).abs() < 1e-6);
        // Outside the unit square: a miss.
        assert!(flat
            .intersect(&Ray::new(Vec3::new(1.01, 0.5, 2.0), -Vec3::Z))
            .is_none());
        // The plane z = 0.2 + 0.5 x is sampled exactly by any grid: down from (0.6, 0.3, 1) the hit
        // is at z = 0.5 (t = 0.5), the normal is (-0.5, 0, 1) normalised, on every triangle.
        let tilted = function_field(5, 4, |x, _| 0.2 + 0.5 * x);
        for smooth in [false, true] {
            let tilted = tilted.clone().with_smooth(smooth);
            for (x, y) in [(0.6, 0.3), (0.1, 0.9), (0.99, 0.01), (0.5, 0.5)] {
                let ray = Ray::new(Vec3::new(x, y, 1.0), -Vec3::Z);
                let hit = tilted.intersect(&ray).unwrap();
                let expected_t = 1.0 - (0.2 + 0.5 * x);
                assert!((hit.t - expected_t).abs() < 1e-6, "{hit:?} {expected_t}");
                let s = tilted.surface(&ray, &hit);
                let normal = Vec3::new(-0.5, 0.0, 1.0).normalize();
                assert!((s.geometric_normal - normal).length() < 1e-5);
                // Central differences of a plane are its gradient: smooth changes nothing.
                assert!((s.shading_normal - normal).length() < 1e-5, "{s:?}");
                assert!((s.point - ray.at(hit.t)).length() < 1e-6);
            }
        }
    }

    #[test]
    fn cells_split_along_the_diagonal_from_b_to_c() {
        // One cell, corners A = (0, 0), B = (1, 0), C = (0, 1) at 0 and D = (1, 1) at 1. Split along
        // BC, the lower triangle ABC is flat at 0 and the upper DCB is the plane z = x + y - 1: at
        // (0.75, 0.75) z = 0.5. (Split along AD, the triangle ABD would be z = y = 0.75 there.)
        let field = HeightField::from_samples(2, 2, vec![0.0, 0.0, 0.0, 1.0]).unwrap();
        let down = |x, y| Ray::new(Vec3::new(x, y, 2.0), -Vec3::Z);
        let lower = field.intersect(&down(0.25, 0.25)).unwrap();
        assert!((lower.t - 2.0).abs() < 1e-6, "{lower:?}");
        assert_eq!((lower.u, lower.v), (0.0, 0.0), "cell (0, 0), lower");
        let upper = field.intersect(&down(0.75, 0.75)).unwrap();
        assert!((upper.t - 1.5).abs() < 1e-6, "{upper:?}");
        assert_eq!((upper.u, upper.v), (1.0, 0.0), "cell (0, 0), upper");
        let s = field.surface(&down(0.75, 0.75), &upper);
        assert!((s.geometric_normal - Vec3::new(-1.0, -1.0, 1.0).normalize()).length() < 1e-6);
        // Cell (i, j) of a larger grid packs as u = 2 i + upper, v = j.
        let field = function_field(5, 4, |x, y| x * y);
        let hit = field
            .intersect(&Ray::new(Vec3::new(0.8, 0.95, 2.0), -Vec3::Z))
            .unwrap();
        // x = 0.8 is 3.2 columns in (cell 3), y = 0.95 is 2.85 rows in (cell 2), 0.2 + 0.85 > 1:
        // the upper triangle.
        assert_eq!((hit.u, hit.v), (7.0, 2.0));
    }

    #[test]
    fn random_rays_agree_with_brute_force_on_a_random_grid() {
        let field = random_field(17, 23, 1);
        let rays = random_rays(2, 6000, 0.0, 0.5);
        let (hits, misses) = agree_with_oracle(&field, &rays, 2);
        assert!(hits > 2500 && misses > 800, "{hits} {misses}");
        // Among them, rays that do not move along z (their own branch of the traversal).
        let level = rays.iter().filter(|r| r.direction.z == 0.0);
        let level_hits = level
            .clone()
            .filter(|r| field.intersect(r).is_some())
            .count();
        assert!(level.count() > 500 && level_hits > 200, "{level_hits}");
    }

    #[test]
    fn random_rays_agree_with_brute_force_on_a_function_grid() {
        let field = sine_field();
        let rays = random_rays(3, 6000, -0.3, 0.3);
        let (hits, misses) = agree_with_oracle(&field, &rays, 2);
        assert!(hits > 2500 && misses > 800, "{hits} {misses}");
    }

    #[test]
    fn random_rays_agree_on_non_square_and_tiny_grids() {
        // The pyramid's partial blocks at the far borders, and grids of one cell row or column.
        for (columns, rows) in [(2, 2), (2, 9), (9, 2), (3, 40), (64, 5), (33, 33)] {
            let field = random_field(columns, rows, columns as u64 * 100 + rows as u64);
            let rays = random_rays(columns as u64, 1500, 0.0, 0.5);
            let (hits, _) = agree_with_oracle(&field, &rays, 2);
            assert!(hits > 500, "{columns} x {rows}: {hits}");
        }
    }

    #[test]
    fn t_range_limits_and_occlusion() {
        let field = random_field(17, 23, 4);
        let triangles = oracle_triangles(&field);
        let mut rng = Rng::new(5, 2);
        let mut limited = 0;
        for _ in 0..2000 {
            let origin = random_in_box(
                &mut rng,
                Vec3::new(-0.5, -0.5, 0.8),
                Vec3::new(1.5, 1.5, 2.0),
            );
            let target = random_in_box(&mut rng, Vec3::ZERO, Vec3::new(1.0, 1.0, 0.5));
            let direction = (target - origin).normalize();
            let Some(full) = field.intersect(&Ray::new(origin, direction)) else {
                continue;
            };
            // A range ending before the hit misses; one starting past it finds the next hit
            // of the brute force, if any.
            let before = Ray::with_range(origin, direction, 0.0, full.t * 0.999);
            assert!(field.intersect(&before).is_none() && !field.occluded(&before));
            let after = Ray::with_range(origin, direction, full.t * 1.001, f32::INFINITY);
            let expected = oracle(&triangles, &after, f32::NEG_INFINITY);
            let found = field.intersect(&after);
            assert_eq!(found.is_some(), expected.is_some(), "{after:?}");
            if let (Some(a), Some((b, _))) = (found, expected) {
                assert!((a.t - b.t).abs() < 1e-4 * (1.0 + b.t), "{a:?} {b:?}");
                limited += 1;
            }
            // The range is open: t_max = the hit's t excludes it.
            let exact = Ray::with_range(origin, direction, 0.0, full.t);
            assert!(field.intersect(&exact).is_none());
        }
        assert!(limited > 200, "{limited}");
    }

    #[test]
    fn rays_starting_on_the_surface_do_not_hit_it_again() {
        // From a point on a flat field, rays leaving upward or downward see nothing but their
        // start (the field is flat, so nothing else is in the way).
        let field = HeightField::from_samples(9, 9, vec![0.25; 81]).unwrap();
        let mut rng = Rng::new(6, 0);
        let mut steep = 0;
        for n in 0..1000 {
            let start = Vec3::new(rng.next_f32(), rng.next_f32(), 0.25);
            let direction = if n % 2 == 0 {
                random_unit(&mut rng)
            } else {
                let (a, b) = (rng.next_f32() - 0.5, rng.next_f32() - 0.5);
                Vec3::new(0.2 * a, 0.2 * b, if n % 4 == 1 { 1.0 } else { -1.0 }).normalize()
            };
            let ray = Ray::new(start, direction);
            let hit = field.intersect(&ray);
            // In sample units (x and y times 8), is z the direction's largest component?
            if direction.z.abs() >= 8.0 * direction.x.abs().max(direction.y.abs()) {
                // Measured along z, the start's depth is exactly 0: t = 0, outside the range.
                assert!(hit.is_none(), "{ray:?} {hit:?}");
                steep += 1;
            } else if let Some(hit) = hit {
                // Measured along another axis, rounding may leave the start a hair away (the
                // integrator offsets secondary rays by much more).
                assert!(hit.t < 1e-6, "{ray:?} {hit:?}");
            }
        }
        assert!(steep > 200, "{steep}");
    }

    /// The steepest slope |grad h| of any triangle, in unit-square units.
    fn steepest_slope(field: &HeightField) -> f32 {
        oracle_triangles(field)
            .iter()
            .map(|(t, ..)| {
                let n = t.face_normal();
                n.truncate().length() / n.z.abs()
            })
            .fold(0.0, f32::max)
    }

    #[test]
    fn rays_through_vertices_and_along_edges_do_not_slip_through() {
        let coarse_sine = function_field(17, 13, |x, y| 0.3 * (10.0 * x).sin() * (10.0 * y).cos());
        for field in [random_field(17, 23, 8), coarse_sine] {
            let triangles = oracle_triangles(&field);
            let (columns, rows) = (field.columns, field.rows);
            // A ray falling faster than the steepest slope cannot touch the surface without
            // crossing it (no edge is a silhouette for it), so over the square it must hit.
            let steep = 0.9 / steepest_slope(&field);
            let mut rng = Rng::new(9, 4);
            let steep_ray_at = |target: Vec3, rng: &mut Rng| {
                let angle = rng.next_f32() * std::f32::consts::TAU;
                let tilt = steep * rng.next_f32();
                let direction = Vec3::new(tilt * angle.cos(), tilt * angle.sin(), -1.0).normalize();
                let origin = target - direction * (0.5 + rng.next_f32());
                (Ray::new(origin, direction), (target - origin).length())
            };
            // (ray, distance to the point aimed at), and oblique rays at the same points.
            let mut must_hit = Vec::new();
            let mut oblique = Vec::new();
            let mut aim = |target: Vec3, interior: bool, rng: &mut Rng| {
                must_hit.push((Ray::new(target + Vec3::Z, -Vec3::Z), 1.0));
                must_hit.push((Ray::new(target - Vec3::Z, Vec3::Z), 1.0));
                if interior {
                    must_hit.push(steep_ray_at(target, rng));
                    let origin = target + Vec3::Z + 0.7 * random_unit(rng);
                    oblique.push(Ray::new(origin, (target - origin).normalize()));
                }
            };
            for j in 0..rows {
                for i in 0..columns {
                    let v = vertex(&field, i, j);
                    let interior = 0 < i && i < columns - 1 && 0 < j && j < rows - 1;
                    // Vertical rays over the closed square hit, its border included.
                    aim(v, interior, &mut rng);
                    // A point of each edge leaving the vertex: right, up and the diagonal.
                    for (di, dj) in [(1, 0), (0, 1), (-1, 1)] {
                        let (ni, nj) = (i as i64 + di, j as i64 + dj);
                        if ni < 0 || ni >= columns as i64 || nj >= rows as i64 {
                            continue;
                        }
                        let w = vertex(&field, ni as usize, nj as usize);
                        let on_border = (di == 0 && (i == 0 || i == columns - 1))
                            || (dj == 0 && (j == 0 || j == rows - 1));
                        aim(v + (w - v) * rng.next_f32(), !on_border, &mut rng);
                    }
                }
            }
            for (ray, distance) in &must_hit {
                let hit = field.intersect(ray);
                let hit = hit.unwrap_or_else(|| panic!("slipped through: {ray:?}"));
                assert!(
                    hit.t <= distance * (1.0 + 1e-5),
                    "{hit:?} beyond {distance}"
                );
                // Guards the test: the brute force agrees that these rays hit.
                assert!(
                    oracle(&triangles, ray, f32::NEG_INFINITY).is_some(),
                    "{ray:?}"
                );
            }
            // Rays in the vertical planes of the grid lines (no x or no y motion), whose
            // projection runs along cell edges.
            let mut rays = oblique;
            for _ in 0..400 {
                let i = (rng.next_u32() as usize) % columns;
                let x = i as f32 / (columns - 1) as f32;
                let (dy, dz) = (rng.next_f32() - 0.5, -0.2 - rng.next_f32());
                let origin = Vec3::new(x, rng.next_f32(), 1.0);
                rays.push(Ray::new(origin, Vec3::new(0.0, dy, dz).normalize()));
                let j = (rng.next_u32() as usize) % rows;
                let y = j as f32 / (rows - 1) as f32;
                let origin = Vec3::new(rng.next_f32(), y, 1.0);
                rays.push(Ray::new(origin, Vec3::new(dy, 0.0, dz).normalize()));
            }
            rays.extend(must_hit.iter().map(|&(ray, _)| ray));
            let count = rays.len();
            // An oblique ray aimed exactly at an edge where the surface folds away from it (a
            // ridge seen from the side) only grazes that edge, and the two representations may
            // round either way: such disagreements must lie on a triangle's border.
            let (hits, _) = agree_with_oracle(&field, &rays, count / 25);
            assert!(hits > count * 9 / 10, "{hits} of {count}");
        }
    }

    #[test]
    fn water_level_removes_the_points_below_it() {
        let field = sine_field().with_water_level(0.1);
        assert_eq!(field.bounds().min.z, 0.1);
        let rays = random_rays(10, 5000, -0.3, 0.3);
        let (hits, misses) = agree_with_oracle(&field, &rays, 2);
        assert!(hits > 1000 && misses > 1000, "{hits} {misses}");
        for ray in &rays {
            if let Some(hit) = field.intersect(ray) {
                let s = field.surface(ray, &hit);
                assert!(s.point.z >= 0.1 - 1e-5, "{s:?}");
            }
        }
        // Straight down: the cells entirely below the water show nothing; through them the ray
        // hits nothing else. Where a sample is above, the field is hit unless below the water.
        let (columns, rows) = (field.columns, field.rows);
        let mut drowned = 0;
        for j in 0..rows - 1 {
            for i in 0..columns - 1 {
                let corners = field.cell_heights(i as u32, j as u32);
                let x = (i as f32 + 0.3) / (columns - 1) as f32;
                let y = (j as f32 + 0.2) / (rows - 1) as f32;
                let ray = Ray::new(Vec3::new(x, y, 1.0), -Vec3::Z);
                let hit = field.intersect(&ray);
                if corners.max_element() < 0.1 {
                    assert!(hit.is_none(), "cell ({i}, {j}) is under water");
                    drowned += 1;
                } else if let Some(hit) = hit {
                    assert!(1.0 - hit.t >= 0.1 - 1e-6);
                }
            }
        }
        assert!(drowned > 100, "{drowned}");
        // A level above every sample leaves nothing; one below every sample removes nothing.
        // Lowering the level again restores what it had removed.
        let dry = sine_field().with_water_level(0.2).with_water_level(-1.0);
        let flooded = sine_field().with_water_level(0.5);
        let mut dry_hits = 0;
        for ray in &rays {
            assert!(flooded.intersect(ray).is_none() && !flooded.occluded(ray));
            assert_eq!(dry.intersect(ray), sine_field().intersect(ray));
            dry_hits += usize::from(dry.intersect(ray).is_some());
        }
        assert!(dry_hits > 1000);
        assert!(flooded.bounds().is_finite());
    }

    #[test]
    fn smooth_normals_interpolate_the_vertex_normals() {
        let field = sine_field().with_smooth(true);
        let flat = sine_field();
        let (sx, sy) = ((field.columns - 1) as f32, (field.rows - 1) as f32);
        let mut rng = Rng::new(11, 0);
        for _ in 0..2000 {
            let (x, y) = (rng.next_f32(), rng.next_f32());
            let ray = Ray::new(Vec3::new(x, y, 1.0), -Vec3::Z);
            let hit = field.intersect(&ray).unwrap();
            let s = field.surface(&ray, &hit);
            let f = flat.surface(&ray, &flat.intersect(&ray).unwrap());
            assert!((s.shading_normal.length() - 1.0).abs() < 1e-5);
            assert!(s.shading_normal.dot(s.geometric_normal) >= 0.0);
            assert!((s.geometric_normal - f.geometric_normal).length() < 1e-6);
            assert_eq!(f.shading_normal, f.geometric_normal, "flat shading");
            // The expected normal: the barycentric blend of the three vertex normals of the
            // triangle under (x, y), each the central-difference gradient of the grid.
            let (gx, gy) = (x * sx, y * sy);
            let (i, j) = (
                (gx as usize).min(field.columns - 2),
                (gy as usize).min(field.rows - 2),
            );
            let (s_, t_) = (gx - i as f32, gy - j as f32);
            let gradient = |i: usize, j: usize| {
                let h = |i: usize, j: usize| field.heights[j * field.columns + i];
                let (l, r) = (i.saturating_sub(1), (i + 1).min(field.columns - 1));
                let (d, u) = (j.saturating_sub(1), (j + 1).min(field.rows - 1));
                let dx = (h(r, j) - h(l, j)) * sx / (r - l) as f32;
                let dy = (h(i, u) - h(i, d)) * sy / (u - d) as f32;
                Vec3::new(-dx, -dy, 1.0).normalize()
            };
            let blend = if s_ + t_ <= 1.0 {
                gradient(i, j) * (1.0 - s_ - t_) + gradient(i + 1, j) * s_ + gradient(i, j + 1) * t_
            } else {
                gradient(i + 1, j + 1) * (s_ + t_ - 1.0)
                    + gradient(i, j + 1) * (1.0 - s_)
                    + gradient(i + 1, j) * (1.0 - t_)
            };
            assert!(
                (s.shading_normal - blend.normalize()).length() < 1e-3,
                "{s:?} {blend}"
            );
        }
        // At a vertex the shading normal is that vertex's normal, which on the crest of the sine
        // (x = pi / 20 is the sample nearest... not exactly): check symmetry instead. On the
        // field h = x^2 + y^2 the vertex normal at the centre sample is +z (zero central
        // difference) while both flat triangles there tilt.
        let bowl =
            function_field(9, 9, |x, y| (x - 0.5).powi(2) + (y - 0.5).powi(2)).with_smooth(true);
        let ray = Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z);
        let s = bowl.surface(&ray, &bowl.intersect(&ray).unwrap());
        assert!((s.shading_normal - Vec3::Z).length() < 1e-5, "{s:?}");
        assert!((s.geometric_normal - Vec3::Z).length() > 1e-2, "{s:?}");
    }

    #[test]
    fn random_hits_lie_on_the_surface_and_in_the_bounds() {
        let field = random_field(17, 23, 12).with_smooth(true);
        let bounds = field.bounds();
        assert_eq!(bounds.min.truncate(), Vec2::ZERO);
        assert_eq!(bounds.max.truncate(), Vec2::ONE);
        let (low, high) = field
            .heights
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), &z| {
                (l.min(z), h.max(z))
            });
        assert_eq!((bounds.min.z, bounds.max.z), (low, high));
        let mut hits = 0;
        for ray in random_rays(13, 3000, 0.0, 0.5) {
            let Some(hit) = field.intersect(&ray) else {
                continue;
            };
            hits += 1;
            let s = field.surface(&ray, &hit);
            assert!(
                (s.point - ray.at(hit.t)).length() < 1e-4,
                "{s:?} {:?}",
                ray.at(hit.t)
            );
            let padded = Aabb::new(bounds.min - 1e-5, bounds.max + 1e-5);
            assert!(padded.contains(s.point));
            assert!((s.geometric_normal.length() - 1.0).abs() < 1e-5 && s.geometric_normal.z > 0.0);
            assert!((s.uv - s.point.truncate()).length() < 1e-6);
            // The point is on the plane of the hit triangle.
            let packed = hit.u as u32;
            let (i, j) = ((packed / 2) as usize, hit.v as usize);
            let on = if packed % 2 == 1 {
                vertex(&field, i + 1, j + 1)
            } else {
                vertex(&field, i, j)
            };
            assert!((s.point - on).dot(s.geometric_normal).abs() < 1e-5);
        }
        assert!(hits > 1000, "{hits}");
    }

    #[test]
    fn pyramid_levels_hold_the_ranges_of_their_blocks() {
        for (columns, rows) in [(71, 37), (5, 5), (2, 300), (65, 66)] {
            let field = random_field(columns, rows, 14);
            let (cells_x, cells_y) = (columns - 1, rows - 1);
            // The range of the samples of block (bx, by) of a level of blocks `size` cells wide.
            let expected = |size: usize, bx: usize, by: usize| {
                let mut range = HeightRange::EMPTY;
                for j in by * size..=((by + 1) * size).min(cells_y) {
                    for i in bx * size..=((bx + 1) * size).min(cells_x) {
                        let h = field.heights[j * field.columns + i];
                        range = range.union(HeightRange { min: h, max: h });
                    }
                }
                range
            };
            let mut blocks = 0;
            for (index, level) in field.levels.iter().enumerate() {
                let size = 4usize.pow(index as u32 + 1);
                assert_eq!(level.width as usize, cells_x.div_ceil(size));
                assert_eq!(level.height as usize, cells_y.div_ceil(size));
                if index == 0 {
                    continue;
                }
                // The children of each block: blocks of the level below, empty beyond the grid.
                let below = field.levels[index - 1];
                for by in 0..level.height as usize {
                    for bx in 0..level.width as usize {
                        let block = field.blocks[level.children + by * level.width as usize + bx];
                        blocks += 1;
                        for (i, j) in (0..16).map(|k| (k % 4, k / 4)) {
                            let (x, y) = (4 * bx + i, 4 * by + j);
                            let stored = HeightRange {
                                min: block.min[j][i],
                                max: block.max[j][i],
                            };
                            if x < below.width as usize && y < below.height as usize {
                                let range = expected(size / 4, x, y);
                                assert_eq!(stored, range, "level {index} ({x}, {y})");
                            } else {
                                assert_eq!(stored, HeightRange::EMPTY);
                            }
                        }
                    }
                }
            }
            let top = field.levels.last().unwrap();
            assert_eq!((top.width, top.height), (1, 1));
            assert_eq!(field.blocks.len(), blocks);
            // The cells' ranges, computed on the fly from the samples at level 0.
            for by in 0..field.levels[0].height {
                for bx in 0..field.levels[0].width {
                    let ranges = field.cell_ranges(bx, by);
                    for (i, j) in (0..16).map(|k| (k % 4, k / 4)) {
                        let (x, y) = (4 * bx as usize + i, 4 * by as usize + j);
                        let stored = HeightRange {
                            min: ranges.min[j][i],
                            max: ranges.max[j][i],
                        };
                        if x < cells_x && y < cells_y {
                            assert_eq!(stored, expected(1, x, y), "cell ({x}, {y})");
                        } else {
                            assert_eq!(stored, HeightRange::EMPTY);
                        }
                    }
                }
            }
        }
        // Memory: 4 bytes a sample, then 128 bytes a block of 4 x 4 children (8 a child). For
        // 71 x 37 samples (70 x 36 cells), level 0 is 18 x 9 blocks of 4 x 4 cells, level 1
        // 5 x 3, level 2 2 x 1, level 3 1 x 1: the ranges of levels 0 to 2 fill 15 + 2 + 1 blocks.
        let field = random_field(71, 37, 14);
        assert_eq!(field.levels.len(), 4);
        assert_eq!(field.blocks.len(), 15 + 2 + 1);
        let level_records = 4 * std::mem::size_of::<PyramidLevel>();
        assert_eq!(field.memory_bytes(), 4 * 71 * 37 + 128 * 18 + level_records);
    }

    /// A scratch directory for the image tests, unique to this process and test.
    fn scratch_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lucent-hf-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn from_image_reads_8_and_16_bit_png() {
        let dir = scratch_dir("png");
        // 3 x 2 pixels; the top image row is at y = 1, so grid row 0 is the image's bottom row.
        let gray8 = ::image::GrayImage::from_raw(3, 2, vec![0, 51, 102, 153, 204, 255]).unwrap();
        let path8 = dir.join("gray8.png");
        gray8.save(&path8).unwrap();
        let field = HeightField::from_image(&path8).unwrap();
        assert_eq!((field.columns(), field.rows()), (3, 2));
        let expected = [0.6, 0.8, 1.0, 0.0, 0.2, 0.4];
        for (h, e) in field.heights().iter().zip(expected) {
            assert!((h - e).abs() < 1e-6, "{:?}", field.heights());
        }
        let gray16 = ::image::ImageBuffer::<::image::Luma<u16>, _>::from_raw(
            2,
            2,
            vec![0u16, 1, 65535, 32768],
        )
        .unwrap();
        let path16 = dir.join("gray16.png");
        gray16.save(&path16).unwrap();
        let field = HeightField::from_image(&path16).unwrap();
        let expected = [1.0, 32768.0 / 65535.0, 0.0, 1.0 / 65535.0];
        assert_eq!(field.heights(), &expected);
        // 16-bit RGB: luminance. 8-bit RGB: POV-Ray's red-high, green-low 16-bit height, which
        // for gray pixels is their value over 255.
        let rgb16 = ::image::ImageBuffer::<::image::Rgb<u16>, _>::from_raw(
            2,
            2,
            vec![
                65535u16, 0, 0, 0, 65535, 0, 0, 0, 65535, 65535, 65535, 65535,
            ],
        )
        .unwrap();
        let path = dir.join("rgb16.png");
        rgb16.save(&path).unwrap();
        let field = HeightField::from_image(&path).unwrap();
        let expected = [0.114, 1.0, 0.299, 0.587];
        for (h, e) in field.heights().iter().zip(expected) {
            assert!((h - e).abs() < 1e-5, "{:?}", field.heights());
        }
        let rgb8 =
            ::image::RgbImage::from_raw(2, 2, vec![1, 2, 3, 51, 51, 51, 255, 255, 255, 0, 0, 9])
                .unwrap();
        let path = dir.join("rgb8.png");
        rgb8.save(&path).unwrap();
        let field = HeightField::from_image(&path).unwrap();
        let expected = [1.0, 0.0, 258.0 / 65535.0, 0.2];
        for (h, e) in field.heights().iter().zip(expected) {
            assert!((h - e).abs() < 1e-6, "{:?}", field.heights());
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn from_image_reads_the_spd_height_field() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes/spd/pov/hf000.tga");
        if !path.exists() {
            eprintln!("skipping: {} not found", path.display());
            return;
        }
        // The sombrero of the SPD: 32 x 32 24-bit TGA, heights as red * 256 + green. Its peak is
        // the image's pixel (16, 16), red 255 and green 0, which is grid row 31 - 16 = 15.
        let field = HeightField::from_image(&path).unwrap();
        assert_eq!((field.columns(), field.rows()), (32, 32));
        let h = |i: usize, j: usize| field.heights()[j * 32 + i];
        let (peak, at) = (0..32 * 32)
            .map(|k| (field.heights()[k], k))
            .fold((f32::NEG_INFINITY, 0), |a, b| if b.0 > a.0 { b } else { a });
        assert_eq!((at % 32, at / 32), (16, 15));
        assert!((peak - 65280.0 / 65535.0).abs() < 1e-6, "{peak}");
        // The top-left pixel (blue 0, green 192, red 127) is grid sample (0, 31).
        assert!((h(0, 31) - (127.0 * 256.0 + 192.0) / 65535.0).abs() < 1e-6);
        // Radially symmetric about the peak: mirror images across column 16 and row 15 agree.
        for j in 0..31 {
            for k in 1..16 {
                assert_eq!(h(16 - k, j), h(16 + k, j), "({k}, {j})");
            }
        }
        for i in 0..32 {
            for k in 1..15 {
                assert_eq!(h(i, 15 - k), h(i, 15 + k), "({i}, {k})");
            }
        }
        let ray = Ray::new(Vec3::new(16.0 / 31.0, 15.0 / 31.0, 2.0), -Vec3::Z);
        let hit = field.intersect(&ray).unwrap();
        assert!((hit.t - (2.0 - peak)).abs() < 1e-5);
    }

    #[test]
    fn bad_images_give_errors() {
        let dir = scratch_dir("bad");
        let missing = HeightField::from_image(&dir.join("missing.png"));
        assert!(
            matches!(missing, Err(HeightFieldError::Open { .. })),
            "{missing:?}"
        );
        let garbage = dir.join("garbage.png");
        std::fs::write(&garbage, b"not an image at all").unwrap();
        let result = HeightField::from_image(&garbage);
        assert!(
            matches!(result, Err(HeightFieldError::Decode { .. })),
            "{result:?}"
        );
        let truncated = dir.join("truncated.tga");
        std::fs::write(
            &truncated,
            [
                0u8, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 32, 0, 32, 0, 24, 32, 1, 2,
            ],
        )
        .unwrap();
        let result = HeightField::from_image(&truncated);
        assert!(
            matches!(result, Err(HeightFieldError::Decode { .. })),
            "{result:?}"
        );
        let unknown = dir.join("terrain.xyz");
        std::fs::write(&unknown, b"P5 2 2 255\n").unwrap();
        assert!(HeightField::from_image(&unknown).is_err());
        let single = dir.join("single.png");
        ::image::GrayImage::from_raw(1, 5, vec![0; 5])
            .unwrap()
            .save(&single)
            .unwrap();
        let result = HeightField::from_image(&single);
        assert!(
            matches!(
                result,
                Err(HeightFieldError::Size {
                    width: 1,
                    height: 5,
                    ..
                })
            ),
            "{result:?}"
        );
        // The messages name the file.
        assert!(result.unwrap_err().to_string().contains("single.png"));
        assert!(HeightField::from_image(&dir).is_err(), "a directory");
        std::fs::remove_dir_all(&dir).ok();
    }
}
