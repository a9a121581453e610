//! The command line's arguments: clap definitions, each value parsed by the library's own
//! `FromStr` (or parser), and the render options handed to the library as [`Overrides`].

use clap::{Parser, Subcommand};
use lucent::film::AovSet;
use lucent::image::{Encoding, ExrPrecision, ToneMap};
use lucent::render::{FrameRange, Overrides, Region};
use lucent::sampling::FilterKind;
use lucent::transport::IntegratorKind;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "lucent",
    version,
    about = "lucent: a fast, correct ray tracer: classic (Whitted) and path tracing"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

// Parsed once: the size of the render variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
pub enum Command {
    /// Render a scene (native .yaml/.json, or NFF, optionally gzipped) to an image; with no
    /// scene, the built-in demo.
    Render(RenderArgs),
    /// Convert an NFF or Mitsuba 3 XML scene to the native YAML format (renders the same image).
    Convert(ConvertArgs),
    /// Print the JSON Schema of the native scene format (for editor validation and completion).
    Schema(SchemaArgs),
    /// Merge partial renders (EXR pieces from `render --region` / `--spp-range`) into one image:
    /// regions are stitched, sample ranges added; the pieces must cover every pixel's samples
    /// exactly once and come from the same render.
    Merge(MergeArgs),
    /// Serve a live preview of a scene in the browser: progressive rendering, reload on save,
    /// camera controls (docs/preview.md).
    Preview(PreviewArgs),
}

#[derive(clap::Args)]
pub struct PreviewArgs {
    /// The scene file; it and every file it reads are watched.
    pub scene: PathBuf,
    /// The port to listen on; 0 picks a free one.
    #[arg(long, default_value_t = 0)]
    pub port: u16,
    /// The address to listen on: loopback only unless another is asked for.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Open the system browser on the page.
    #[arg(long)]
    pub open: bool,
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// The pieces (.exr files written by `lucent render --region/--spp-range`).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged image: .png, .ppm or .exr, written with the pieces' output settings.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Print nothing but warnings and errors.
    #[arg(short, long)]
    pub quiet: bool,
}

#[derive(clap::Args)]
pub struct ConvertArgs {
    /// The scene to convert: NFF, Mitsuba XML, glTF, Tachyon or PLY (docs/formats.md).
    pub scene: PathBuf,
    /// The native scene to write (.yaml); `-` writes to standard output.
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(clap::Args)]
pub struct SchemaArgs {
    /// Write the schema to this file instead of standard output.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

#[derive(Clone, clap::Args)]
pub struct RenderArgs {
    /// Scene file (.yaml, .yml, .json, .nff, .xml, .gltf, .glb, .ply, ...: docs/formats.md). Omit
    /// it to render the built-in demo.
    pub scene: Option<PathBuf>,
    /// Output image: .png (8 or 16 bits), .ppm or .exr (half or float, linear).
    #[arg(short, long, default_value = "lucent.png")]
    pub output: PathBuf,
    /// Image width in pixels (overrides the scene's; the field of view is kept).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub width: Option<u32>,
    /// Image height in pixels (overrides the scene's; the field of view is kept).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub height: Option<u32>,
    /// Samples per pixel: 1 is the pixel centre, more are jittered over the pixel (overrides the
    /// scene's; default 1).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub spp: Option<u32>,
    /// Maximum ray tree depth, the eye ray being depth 1 (overrides the scene's; default 5).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub max_depth: Option<u32>,
    /// The integrator: whitted (recursive ray tracing, the default) or path (path tracing with
    /// next-event estimation and MIS) (overrides the scene's).
    #[arg(long, value_name = "whitted|path")]
    pub integrator: Option<IntegratorKind>,
    /// Path tracing: scale down any sample brighter than this (fireflies; biased, off by
    /// default).
    #[arg(long, value_name = "RADIANCE")]
    pub clamp: Option<f32>,
    /// Stop after the last whole sample pass that fits in SECONDS (passes of 1, 2, 4, ...
    /// samples per pixel, up to --spp); the statistics say how many were taken.
    #[arg(long, value_name = "SECONDS")]
    pub time_limit: Option<f64>,
    /// Render threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub threads: Option<u32>,
    /// Seed for the sample jitter.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the statistics as one flat JSON object to this file.
    #[arg(long)]
    pub stats_json: Option<PathBuf>,
    /// Also write AOVs next to the output: any of depth,normal,albedo,id,variance.
    #[arg(long, value_name = "LIST")]
    pub aov: Option<AovSet>,
    /// Exposure in stops: pixels are multiplied by 2^EXPOSURE before writing (overrides the
    /// scene's).
    #[arg(long, allow_hyphen_values = true)]
    pub exposure: Option<f32>,
    /// Tone mapping for PNG and PPM: clamp, reinhard or aces (overrides the scene's).
    #[arg(long, value_name = "clamp|reinhard|aces")]
    pub tonemap: Option<ToneMap>,
    /// Transfer curve for PNG and PPM: linear (gamma 1) or srgb (overrides the scene's).
    #[arg(long, value_name = "linear|srgb", conflicts_with = "gamma")]
    pub encoding: Option<Encoding>,
    /// Encode PNG and PPM with value^(1/GAMMA) (overrides the scene's).
    #[arg(long)]
    pub gamma: Option<f32>,
    /// Bits per channel of PNG and PPM: 8 or 16 (overrides the scene's).
    #[arg(long, value_parser = lucent::image::parse_bit_depth)]
    pub bit_depth: Option<u8>,
    /// EXR sample type: half or float (overrides the scene's).
    #[arg(long, value_name = "half|float")]
    pub exr: Option<ExrPrecision>,
    /// Write an alpha channel (PNG, EXR): what no object covers is transparent.
    #[arg(long)]
    pub alpha: bool,
    /// Reconstruction filter for spp > 1: box, tent, gaussian or mitchell (overrides the
    /// scene's).
    #[arg(long, value_name = "box|tent|gaussian|mitchell")]
    pub filter: Option<FilterKind>,
    /// Filter radius in pixels, 0.5 to 16 (default: the filter's own).
    #[arg(long)]
    pub filter_radius: Option<f32>,
    /// Adaptive supersampling: subdivide where corner colours differ by more than this.
    #[arg(long)]
    pub adaptive: Option<f32>,
    /// Adaptive supersampling levels, 0 to 6 (default 3; implies --adaptive 0.1 if not given).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=6))]
    pub adaptive_depth: Option<u32>,
    /// Render only this rectangle of the image, X0,Y0,X1,Y1 in pixels from the top left,
    /// half-open (columns X0..X1, rows Y0..Y1), into an EXR piece for `lucent merge`.
    #[arg(long, value_name = "X0,Y0,X1,Y1")]
    pub region: Option<Region>,
    /// Take only samples A..B (half-open) of every pixel's --spp, into an EXR piece for
    /// `lucent merge`.
    #[arg(long, value_parser = lucent::render::parse_sample_range, value_name = "A..B")]
    pub spp_range: Option<std::ops::Range<u32>>,
    /// Save finished tiles to FILE periodically, at the end and on Ctrl-C / SIGTERM.
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
    /// Seconds between checkpoint saves (default 30).
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    pub checkpoint_interval: f64,
    /// Refuse renders whose memory estimate exceeds BYTES (suffix K, M, G or T; default 3/4 of
    /// physical memory).
    #[arg(long, value_name = "BYTES", value_parser = lucent::limits::parse_bytes)]
    pub max_memory: Option<u64>,
    /// Continue the render saved in FILE (same scene and settings); it goes on saving there
    /// unless --checkpoint names another file.
    #[arg(long, value_name = "FILE")]
    pub resume: Option<PathBuf>,
    /// No progress bar or statistics (warnings and errors still show).
    #[arg(short, long)]
    pub quiet: bool,
    /// Render frames FIRST..LAST (inclusive) of an animation, every STEP-th with FIRST..LAST:STEP;
    /// the run of #'s in the output's file name becomes the zero-padded frame number
    /// (`-o frames/frame_####.png`). Frame n is at time n / fps.
    #[arg(long, value_name = "FIRST..LAST[:STEP]", conflicts_with = "frame")]
    pub frames: Option<FrameRange>,
    /// Render one frame of an animation (at time N / fps); #'s in the output name become N.
    #[arg(long)]
    pub frame: Option<u64>,
    /// Render through camera N of a glTF file's `cameras` (numbered from 0) instead of the first.
    #[arg(long, value_name = "N")]
    pub camera: Option<usize>,
}

impl RenderArgs {
    /// The options over the scene's settings, for the library to check and apply.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            width: self.width,
            height: self.height,
            spp: self.spp,
            max_depth: self.max_depth,
            threads: self.threads.unwrap_or(0) as usize,
            seed: self.seed,
            aovs: self.aov.unwrap_or_default(),
            exposure: self.exposure,
            tone_map: self.tonemap,
            encoding: self.encoding,
            gamma: self.gamma,
            bit_depth: self.bit_depth,
            exr: self.exr,
            alpha: self.alpha,
            filter: self.filter,
            filter_radius: self.filter_radius,
            adaptive: self.adaptive,
            adaptive_depth: self.adaptive_depth,
            integrator: self.integrator,
            clamp: self.clamp,
        }
    }

    /// A `--region` or `--spp-range` render: an EXR piece for `lucent merge`.
    pub fn is_piece(&self) -> bool {
        self.region.is_some() || self.spp_range.is_some()
    }
}
