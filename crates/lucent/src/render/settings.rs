//! Render settings and what part of the image a render computes: the image size, samples,
//! depth, threads, seed and AOVs ([`Settings`], sized and validated once for every front end),
//! and the region and sample range ([`Part`]) cut into 16-pixel tiles.

use crate::film::AovSet;
use crate::limits::{LimitError, MAX_PIXELS};
use crate::scene::Scene;
use crate::transport::{IntegratorKind, PathOptions};

/// Tiles are squares of this many pixels on a side (clipped at the image's edges).
pub const TILE: u32 = 16;

/// What a render computes, made and checked once for every caller: the image size, samples per
/// pixel, ray depth, threads, seed and AOVs.
#[derive(Clone, Debug)]
pub struct Settings {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel: 1 is the pixel centre; more are stratified over the pixel.
    pub spp: u32,
    pub max_depth: u32,
    /// Worker threads; 0 means all cores.
    pub threads: usize,
    pub seed: u64,
    pub aovs: AovSet,
    /// Whitted (the scene's default) or path tracing.
    pub integrator: IntegratorKind,
    /// The path tracer's options (clamp, Russian roulette, MIS).
    pub path: PathOptions,
}

impl Settings {
    /// The scene's own settings (its resolution, samples and depth), all cores, seed 0.
    pub fn for_scene(scene: &Scene) -> Settings {
        Settings {
            width: scene.width,
            height: scene.height,
            spp: scene.samples_per_pixel,
            max_depth: scene.max_depth,
            threads: 0,
            seed: 0,
            aovs: AovSet::default(),
            integrator: scene.integrator,
            path: scene.path,
        }
    }

    /// The scene's settings at a size asked for: both sides, or one side with the other
    /// following the scene's aspect ratio (rounded, at least 1), or the scene's own size. Refuses
    /// a zero side and more than [`MAX_PIXELS`] pixels.
    pub fn sized(
        scene: &Scene,
        width: Option<u32>,
        height: Option<u32>,
    ) -> Result<Settings, RenderError> {
        let follow = |given: u32, this: u32, other: u32| {
            ((given as u64 * other as u64 + this as u64 / 2) / this.max(1) as u64).max(1) as u32
        };
        let mut settings = Settings::for_scene(scene);
        (settings.width, settings.height) = match (width, height) {
            (Some(w), Some(h)) => (w, h),
            (Some(w), None) => (w, follow(w, scene.width, scene.height)),
            (None, Some(h)) => (follow(h, scene.height, scene.width), h),
            (None, None) => (scene.width, scene.height),
        };
        if width == Some(0) || height == Some(0) {
            return Err(RenderError::Settings(format!(
                "width and height must be at least 1, not {} x {}",
                settings.width, settings.height
            )));
        }
        if settings.width as u64 * settings.height as u64 > MAX_PIXELS {
            return Err(LimitError::Pixels {
                width: settings.width,
                height: settings.height,
            }
            .into());
        }
        Ok(settings)
    }

    /// Refuses settings a render cannot take: a zero size, spp or depth, or a size, depth or
    /// image memory over the limits. Checked before any per-pixel buffer exists, so an absurd
    /// request is refused, not aborted on.
    pub fn validate(&self) -> Result<(), RenderError> {
        let (width, height) = (self.width, self.height);
        if width == 0 || height == 0 || self.spp == 0 || self.max_depth == 0 {
            return Err(RenderError::Settings(format!(
                "width {width}, height {height}, spp {} and max depth {} must all be at least 1",
                self.spp, self.max_depth
            )));
        }
        super::memory_estimate::check_settings(self)?;
        Ok(())
    }
}

/// A rectangle of the image in pixels, half-open: columns x0..x1 and rows y0..y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Region {
    pub fn full(width: u32, height: u32) -> Region {
        Region {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        }
    }

    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    pub fn pixels(&self) -> usize {
        self.width() as usize * self.height() as usize
    }
}

/// What part of a render to compute: a region of the image and a range of each pixel's sample
/// indices (of `Settings::spp`). The whole render is the full region and samples 0..spp.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Part {
    pub region: Region,
    pub samples: std::ops::Range<u32>,
}

impl Part {
    pub fn whole(settings: &Settings) -> Part {
        Part {
            region: Region::full(settings.width, settings.height),
            samples: 0..settings.spp,
        }
    }

    /// Whether only some of the samples are taken, so pixels need their [`PixelSums`] to be
    /// combined later.
    pub fn partial_samples(&self, settings: &Settings) -> bool {
        self.samples != (0..settings.spp)
    }

    /// The tiles of the part: the image's 16-pixel grid clipped to the region, row by row. A
    /// checkpoint names tiles by their index here.
    pub fn tiles(&self) -> Vec<Tile> {
        let r = self.region;
        let (tx0, ty0) = (r.x0 / TILE, r.y0 / TILE);
        let (tx1, ty1) = (r.x1.div_ceil(TILE), r.y1.div_ceil(TILE));
        (ty0..ty1)
            .flat_map(|ty| {
                (tx0..tx1).map(move |tx| Tile {
                    x0: (tx * TILE).max(r.x0),
                    y0: (ty * TILE).max(r.y0),
                    x1: ((tx + 1) * TILE).min(r.x1),
                    y1: ((ty + 1) * TILE).min(r.y1),
                })
            })
            .collect()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Tile {
    pub fn pixels(&self) -> usize {
        ((self.x1 - self.x0) * (self.y1 - self.y0)) as usize
    }
}

impl Part {
    /// A part must lie in the image and take a non-empty range of its samples; adaptive and
    /// single-sample pixels have no sample indices to split.
    pub fn validate(&self, scene: &Scene, settings: &Settings) -> Result<(), RenderError> {
        let r = self.region;
        if !(r.x0 < r.x1 && r.y0 < r.y1 && r.x1 <= settings.width && r.y1 <= settings.height) {
            return Err(RenderError::Settings(format!(
                "region {},{},{},{} is not a non-empty rectangle inside the {} x {} image \
             (x0,y0,x1,y1 with x0 < x1 <= width and y0 < y1 <= height)",
                r.x0, r.y0, r.x1, r.y1, settings.width, settings.height
            )));
        }
        let s = &self.samples;
        if !(s.start < s.end && s.end <= settings.spp) {
            return Err(RenderError::Settings(format!(
                "sample range {}..{} is not a non-empty range of 0..{} (the samples per pixel)",
                s.start, s.end, settings.spp
            )));
        }
        if self.partial_samples(settings) && scene.sampling.adaptive.is_some() {
            return Err(RenderError::Settings(
                "a sample range needs stratified sampling: adaptive sampling has no sample indices"
                    .into(),
            ));
        }
        Ok(())
    }
}

impl std::str::FromStr for Region {
    type Err = String;

    /// `X0,Y0,X1,Y1`: columns X0..X1 and rows Y0..Y1, half-open, from the top left.
    fn from_str(text: &str) -> Result<Region, String> {
        let values: Vec<u32> = text
            .split(',')
            .map(|v| v.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("expected X0,Y0,X1,Y1 (four whole numbers), found {text}"))?;
        match values[..] {
            [x0, y0, x1, y1] if x0 < x1 && y0 < y1 => Ok(Region { x0, y0, x1, y1 }),
            [_, _, _, _] => Err(format!(
                "{text}: X0 < X1 and Y0 < Y1 are needed (half-open)"
            )),
            _ => Err(format!(
                "expected X0,Y0,X1,Y1 (four whole numbers), found {text}"
            )),
        }
    }
}

/// `A..B`: samples A to B of every pixel, half-open.
pub fn parse_sample_range(text: &str) -> Result<std::ops::Range<u32>, String> {
    let expected = || format!("expected A..B (whole numbers, A < B), found {text}");
    let (a, b) = text.split_once("..").ok_or_else(expected)?;
    let a: u32 = a.trim().parse().map_err(|_| expected())?;
    let b: u32 = b.trim().parse().map_err(|_| expected())?;
    if a >= b {
        return Err(expected());
    }
    Ok(a..b)
}

/// Why a render was refused or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Threads(#[from] crate::threads::ThreadError),
    #[error("invalid render settings: {0}")]
    Settings(String),
    #[error("the render was cancelled")]
    Cancelled,
    #[error(transparent)]
    Limit(#[from] LimitError),
}
