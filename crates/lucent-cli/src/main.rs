//! The `lucent` command line: argument handling only; everything else is the library.

use anyhow::Context;
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lucent::checkpoint::{self, Saver};
use lucent::film::AovSet;
use lucent::format::{self, LoadError};
use lucent::partial;
use lucent::render::{self, Job, Part, Region, Release, Settings, TileStore};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use std::time::Instant;

/// Blocks of 2 MiB and more in huge pages: a 512 x 512 film faults in 2 pages, not 1,000.
#[global_allocator]
static ALLOCATOR: lucent::memory::LargePages = lucent::memory::LargePages;

#[derive(Parser)]
#[command(
    name = "lucent",
    version,
    about = "lucent: a fast, correct classic ray tracer"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Parsed once: the size of the render variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Render a scene (native .yaml/.json, or NFF, optionally gzipped) to an image; with no
    /// scene, the built-in demo.
    Render(RenderArgs),
    /// Convert an NFF scene to the native YAML format (renders the same image).
    Convert(ConvertArgs),
    /// Print the JSON Schema of the native scene format (for editor validation and completion).
    Schema(SchemaArgs),
    /// Merge partial renders (EXR pieces from `render --region` / `--spp-range`) into one image:
    /// regions are stitched, sample ranges added; the pieces must cover every pixel's samples
    /// exactly once and come from the same render.
    Merge(MergeArgs),
}

#[derive(clap::Args)]
struct MergeArgs {
    /// The pieces (.exr files written by `lucent render --region/--spp-range`).
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The merged image: .png, .ppm or .exr, written with the pieces' output settings.
    #[arg(short, long)]
    output: PathBuf,
    /// Print nothing but warnings and errors.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(clap::Args)]
struct ConvertArgs {
    /// The NFF scene (.nff or .nff.gz).
    scene: PathBuf,
    /// The native scene to write (.yaml); `-` writes to standard output.
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(clap::Args)]
struct SchemaArgs {
    /// Write the schema to this file instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

#[derive(Clone, clap::Args)]
struct RenderArgs {
    /// Scene file (.yaml, .yml, .json, .nff or .nff.gz). Omit it to render the built-in demo.
    scene: Option<PathBuf>,
    /// Output image: .png (8 or 16 bits), .ppm or .exr (half or float, linear).
    #[arg(short, long, default_value = "lucent.png")]
    output: PathBuf,
    /// Image width in pixels (overrides the scene's; the field of view is kept).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    width: Option<u32>,
    /// Image height in pixels (overrides the scene's; the field of view is kept).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    height: Option<u32>,
    /// Samples per pixel: 1 is the pixel centre, more are jittered over the pixel (overrides the
    /// scene's; default 1).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    spp: Option<u32>,
    /// Maximum ray tree depth, the eye ray being depth 1 (overrides the scene's; default 5).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1000))]
    max_depth: Option<u32>,
    /// Render threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    threads: Option<u32>,
    /// Seed for the sample jitter.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the statistics as one flat JSON object to this file.
    #[arg(long)]
    stats_json: Option<PathBuf>,
    /// Also write AOVs next to the output: any of depth,normal,albedo,id.
    #[arg(long, value_parser = parse_aovs)]
    aov: Option<AovSet>,
    /// Exposure in stops: pixels are multiplied by 2^EXPOSURE before writing (overrides the
    /// scene's).
    #[arg(long, allow_hyphen_values = true)]
    exposure: Option<f32>,
    /// Tone mapping for PNG and PPM (overrides the scene's).
    #[arg(long, value_enum)]
    tonemap: Option<ToneMapArg>,
    /// Transfer curve for PNG and PPM: linear (gamma 1) or srgb (overrides the scene's).
    #[arg(long, value_enum, conflicts_with = "gamma")]
    encoding: Option<EncodingArg>,
    /// Encode PNG and PPM with value^(1/GAMMA) (overrides the scene's).
    #[arg(long)]
    gamma: Option<f32>,
    /// Bits per channel of PNG and PPM: 8 or 16 (overrides the scene's).
    #[arg(long, value_parser = parse_bit_depth)]
    bit_depth: Option<u8>,
    /// EXR sample type (overrides the scene's).
    #[arg(long, value_enum)]
    exr: Option<ExrArg>,
    /// Write an alpha channel (PNG, EXR): what no object covers is transparent.
    #[arg(long)]
    alpha: bool,
    /// Reconstruction filter for spp > 1 (overrides the scene's).
    #[arg(long, value_enum)]
    filter: Option<FilterArg>,
    /// Filter radius in pixels, 0.5 to 16 (default: the filter's own).
    #[arg(long)]
    filter_radius: Option<f32>,
    /// Adaptive supersampling: subdivide where corner colours differ by more than this.
    #[arg(long)]
    adaptive: Option<f32>,
    /// Adaptive supersampling levels, 0 to 6 (default 3; implies --adaptive 0.1 if not given).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=6))]
    adaptive_depth: Option<u32>,
    /// Render only this rectangle of the image, X0,Y0,X1,Y1 in pixels from the top left,
    /// half-open (columns X0..X1, rows Y0..Y1), into an EXR piece for `lucent merge`.
    #[arg(long, value_parser = parse_region, value_name = "X0,Y0,X1,Y1")]
    region: Option<Region>,
    /// Take only samples A..B (half-open) of every pixel's --spp, into an EXR piece for
    /// `lucent merge`.
    #[arg(long, value_parser = parse_sample_range, value_name = "A..B")]
    spp_range: Option<std::ops::Range<u32>>,
    /// Save finished tiles to FILE periodically, at the end and on Ctrl-C / SIGTERM.
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Seconds between checkpoint saves (default 30).
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    checkpoint_interval: f64,
    /// Refuse renders whose memory estimate exceeds BYTES (suffix K, M, G or T; default 3/4 of
    /// physical memory).
    #[arg(long, value_name = "BYTES", value_parser = lucent::limits::parse_bytes)]
    max_memory: Option<u64>,
    /// Continue the render saved in FILE (same scene and settings); it goes on saving there
    /// unless --checkpoint names another file.
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// No progress bar or statistics (warnings and errors still show).
    #[arg(short, long)]
    quiet: bool,
    /// Render frames FIRST..LAST (inclusive) of an animation, every STEP-th with FIRST..LAST:STEP;
    /// the run of #'s in the output's file name becomes the zero-padded frame number
    /// (`-o frames/frame_####.png`). Frame n is at time n / fps.
    #[arg(long, value_parser = parse_frames, conflicts_with = "frame")]
    frames: Option<FrameRange>,
    /// Render one frame of an animation (at time N / fps); #'s in the output name become N.
    #[arg(long)]
    frame: Option<u64>,
}

/// `--frames FIRST..LAST[:STEP]`.
#[derive(Clone, Copy)]
struct FrameRange {
    first: u64,
    last: u64,
    step: u64,
}

fn parse_frames(s: &str) -> Result<FrameRange, String> {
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

/// `pattern` with the (last) run of #'s in its file name replaced by `frame`, zero-padded to the
/// run's length; None when the name has no #.
fn frame_path(pattern: &std::path::Path, frame: u64) -> Option<PathBuf> {
    let name = pattern.file_name()?.to_str()?;
    let end = name.rfind('#')? + 1;
    let start = name[..end].trim_end_matches('#').len();
    let width = end - start;
    let named = format!("{}{frame:0width$}{}", &name[..start], &name[end..]);
    Some(pattern.with_file_name(named))
}

/// Renders the frames asked for with `--frames` or `--frame`: the scene is parsed once and
/// resolved per frame.
fn render_frames(args: RenderArgs, frames: Vec<u64>) -> Result<(), Failure> {
    if frames.len() > 1 && (args.checkpoint.is_some() || args.resume.is_some()) {
        return Err(input(anyhow::anyhow!(
            "--checkpoint and --resume take one frame (--frame N): a checkpoint holds one image"
        )));
    }
    let outputs: Vec<PathBuf> = match frames.as_slice() {
        [one] => vec![frame_path(&args.output, *one).unwrap_or_else(|| args.output.clone())],
        _ => frames
            .iter()
            .map(|n| frame_path(&args.output, *n))
            .collect::<Option<_>>()
            .ok_or_else(|| {
                input(anyhow::anyhow!(
                    "--frames renders {} frames: the output name needs #'s for the frame number (e.g. -o frame_####.png), {} has none",
                    frames.len(),
                    args.output.display()
                ))
            })?,
    };
    lucent::image::Format::from_path(&args.output).map_err(input)?;
    let Some(path) = args.scene.clone().filter(|p| {
        let name = p.to_string_lossy().to_ascii_lowercase();
        [".yaml", ".yml", ".json"].iter().any(|e| name.ends_with(e))
    }) else {
        return Err(input(anyhow::anyhow!(
            "--frames and --frame need a native scene (.yaml, .yml or .json)"
        )));
    };
    let parse_start = Instant::now();
    let parsed = format::native::parse(&path).map_err(input)?;
    let parse_seconds = parse_start.elapsed().as_secs_f64();
    let count = frames.len();
    for (k, (frame, output)) in frames.into_iter().zip(outputs).enumerate() {
        let loaded = parsed.frame(frame).map_err(input)?;
        let args = RenderArgs {
            output,
            frame: Some(frame),
            ..args.clone()
        };
        let release = if k + 1 == count {
            Release::AtExit
        } else {
            Release::InBackground
        };
        render_loaded(args, Some((loaded, parse_seconds)), release)?;
    }
    Ok(())
}

fn parse_region(s: &str) -> Result<Region, String> {
    let numbers: Vec<u32> = s
        .split(',')
        .map(|n| n.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("expected X0,Y0,X1,Y1 (four whole numbers), found {s}"))?;
    match numbers[..] {
        [x0, y0, x1, y1] if x0 < x1 && y0 < y1 => Ok(Region { x0, y0, x1, y1 }),
        [_, _, _, _] => Err(format!("{s}: X0 < X1 and Y0 < Y1 are needed (half-open)")),
        _ => Err(format!(
            "expected X0,Y0,X1,Y1 (four whole numbers), found {s}"
        )),
    }
}

fn parse_sample_range(s: &str) -> Result<std::ops::Range<u32>, String> {
    let bad = || format!("expected A..B (whole numbers, A < B), found {s}");
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    let (a, b) = (
        a.trim().parse::<u32>().map_err(|_| bad())?,
        b.trim().parse::<u32>().map_err(|_| bad())?,
    );
    if a < b {
        Ok(a..b)
    } else {
        Err(bad())
    }
}

fn parse_aovs(s: &str) -> Result<AovSet, String> {
    AovSet::parse(s)
}

fn parse_bit_depth(s: &str) -> Result<u8, String> {
    match s {
        "8" => Ok(8),
        "16" => Ok(16),
        _ => Err(format!("expected 8 or 16, found {s}")),
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ToneMapArg {
    Clamp,
    Reinhard,
    Aces,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum EncodingArg {
    Linear,
    Srgb,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ExrArg {
    Half,
    Float,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum FilterArg {
    Box,
    Tent,
    Gaussian,
    Mitchell,
}

/// Applies the output and sampling flags over the scene's settings.
fn override_scene(args: &RenderArgs, scene: &mut lucent::scene::Scene) -> Result<(), Failure> {
    use lucent::image::{Encoding, ExrPrecision, ToneMap};
    use lucent::sampling::{Adaptive, Filter, FilterKind};
    let output = &mut scene.output;
    if let Some(exposure) = args.exposure {
        if !exposure.is_finite() {
            return Err(input(anyhow::anyhow!("--exposure must be a finite number")));
        }
        output.exposure = exposure;
    }
    if let Some(tonemap) = args.tonemap {
        output.tone_map = match tonemap {
            ToneMapArg::Clamp => ToneMap::Clamp,
            ToneMapArg::Reinhard => ToneMap::Reinhard,
            ToneMapArg::Aces => ToneMap::Aces,
        };
    }
    match (args.encoding, args.gamma) {
        (_, Some(gamma)) if !(gamma > 0.0 && gamma.is_finite()) => {
            return Err(input(anyhow::anyhow!("--gamma must be a positive number")))
        }
        (_, Some(gamma)) => output.encoding = Encoding::Gamma(gamma),
        (Some(EncodingArg::Linear), None) => output.encoding = Encoding::Linear,
        (Some(EncodingArg::Srgb), None) => output.encoding = Encoding::Srgb,
        (None, None) => {}
    }
    if let Some(bits) = args.bit_depth {
        output.bit_depth = bits;
    }
    if let Some(exr) = args.exr {
        output.exr = match exr {
            ExrArg::Half => ExrPrecision::Half,
            ExrArg::Float => ExrPrecision::Float,
        };
    }
    output.alpha |= args.alpha;
    let sampling = &mut scene.sampling;
    if let Some(filter) = args.filter {
        let kind = match filter {
            FilterArg::Box => FilterKind::Box,
            FilterArg::Tent => FilterKind::Tent,
            FilterArg::Gaussian => FilterKind::Gaussian,
            FilterArg::Mitchell => FilterKind::Mitchell,
        };
        sampling.filter = Filter {
            kind,
            radius: kind.default_radius(),
        };
    }
    if let Some(radius) = args.filter_radius {
        if !(0.5..=16.0).contains(&radius) {
            return Err(input(anyhow::anyhow!(
                "--filter-radius must be from 0.5 to 16 pixels"
            )));
        }
        sampling.filter.radius = radius;
    }
    if args.adaptive.is_some() || args.adaptive_depth.is_some() {
        let threshold = args.adaptive.unwrap_or(0.1);
        if !(threshold >= 0.0 && threshold.is_finite()) {
            return Err(input(anyhow::anyhow!("--adaptive must be a number >= 0")));
        }
        let depth = args
            .adaptive_depth
            .or(sampling.adaptive.map(|a| a.depth))
            .unwrap_or(3);
        sampling.adaptive = Some(Adaptive { threshold, depth });
    }
    Ok(())
}

/// Errors in the user's input exit with status 2, everything else with 1.
struct InputError(anyhow::Error);

fn main() -> ExitCode {
    lucent::memory::release_large_allocations_promptly();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render_command(args),
        Command::Convert(args) => convert_command(args),
        Command::Schema(args) => schema_command(args),
        Command::Merge(args) => merge_command(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("error: {}", e.0);
            ExitCode::from(2)
        }
        Err(Failure::Other(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
        // The shell's status for a process stopped by SIGINT.
        Err(Failure::Interrupted) => ExitCode::from(130),
    }
}

enum Failure {
    Input(InputError),
    Other(anyhow::Error),
    Interrupted,
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Other(e)
    }
}

fn input(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Input(InputError(e.into()))
}

const MAX_WARNINGS_SHOWN: usize = 20;

fn show_warnings(warnings: &[format::Warning]) {
    for warning in warnings.iter().take(MAX_WARNINGS_SHOWN) {
        eprintln!("{warning}");
    }
    if warnings.len() > MAX_WARNINGS_SHOWN {
        eprintln!(
            "... and {} more warnings",
            warnings.len() - MAX_WARNINGS_SHOWN
        );
    }
}

fn convert_command(args: ConvertArgs) -> Result<(), Failure> {
    let (text, warnings) = format::native::nff_to_native(&args.scene).map_err(input)?;
    show_warnings(&warnings);
    if args.output.as_os_str() == "-" {
        print!("{text}");
        return Ok(());
    }
    write_atomically(&args.output, text.as_bytes())
        .with_context(|| format!("writing {}", args.output.display()))?;
    Ok(())
}

fn schema_command(args: SchemaArgs) -> Result<(), Failure> {
    let schema = format::native::schema();
    match &args.output {
        None => println!("{schema}"),
        Some(path) => write_atomically(path, format!("{schema}\n").as_bytes())
            .with_context(|| format!("writing {}", path.display()))?,
    }
    Ok(())
}

/// The whole job (parse, build, render, write) runs on one thread pool: each library step that
/// works side by side finds it and starts no threads of its own.
fn render_command(args: RenderArgs) -> Result<(), Failure> {
    let threads = args.threads.unwrap_or(0) as usize;
    render::with_thread_pool(threads, || match (args.frames, args.frame) {
        (Some(r), _) => render_frames(args, (r.first..=r.last).step_by(r.step as usize).collect()),
        (None, Some(frame)) => render_frames(args, vec![frame]),
        (None, None) => render_loaded(args, None, Release::AtExit),
    })
    .map_err(|e| Failure::Other(e.into()))?
}

/// Renders a still, or one frame already loaded (with the seconds its parse took).
/// `release`: when the scene and its BVH are freed (the last render of the process leaves
/// them to the exit).
fn render_loaded(
    args: RenderArgs,
    frame: Option<(format::Loaded, f64)>,
    release: Release,
) -> Result<(), Failure> {
    lucent::limits::set_max_memory(args.max_memory);
    // Reject a bad output name before any work.
    lucent::image::Format::from_path(&args.output).map_err(input)?;
    let parse_start = Instant::now();
    let (loaded, parse_seconds) = match frame {
        Some(frame) => frame,
        None => (
            match &args.scene {
                Some(path) => format::load(path),
                None => format::demo(),
            }
            .map_err(|e: LoadError| input(e))?,
            parse_start.elapsed().as_secs_f64(),
        ),
    };
    show_warnings(&loaded.warnings);
    let mut scene = loaded.scene;
    override_scene(&args, &mut scene)?;
    let output = scene.output;

    let mut settings = Settings::for_scene(&scene);
    match (args.width, args.height) {
        (Some(w), Some(h)) => (settings.width, settings.height) = (w, h),
        // One side given: the other follows the scene's aspect ratio.
        (Some(w), None) => {
            (settings.width, settings.height) = (
                w,
                ((w as u64 * scene.height as u64 + scene.width as u64 / 2) / scene.width as u64)
                    .max(1) as u32,
            )
        }
        (None, Some(h)) => {
            (settings.width, settings.height) = (
                ((h as u64 * scene.width as u64 + scene.height as u64 / 2) / scene.height as u64)
                    .max(1) as u32,
                h,
            )
        }
        (None, None) => {}
    }
    if settings.width as u64 * settings.height as u64 > lucent::limits::MAX_PIXELS {
        return Err(input(anyhow::anyhow!(
            "{} x {} is too many pixels",
            settings.width,
            settings.height
        )));
    }
    settings.spp = args.spp.unwrap_or(settings.spp);
    settings.max_depth = args.max_depth.unwrap_or(settings.max_depth);
    settings.threads = args.threads.unwrap_or(0) as usize;
    settings.seed = args.seed;
    settings.aovs = args.aov.unwrap_or_default();

    let part = Part {
        region: args
            .region
            .unwrap_or(Region::full(settings.width, settings.height)),
        samples: args.spp_range.clone().unwrap_or(0..settings.spp),
    };
    render::check_part(&scene, &settings, &part).map_err(input)?;
    let piece = args.region.is_some() || args.spp_range.is_some();
    if piece {
        if lucent::image::Format::from_path(&args.output).ok() != Some(lucent::image::Format::Exr) {
            return Err(input(anyhow::anyhow!(
                "{}: a --region or --spp-range render writes an EXR piece for `lucent merge`: \
                 name the output .exr",
                args.output.display()
            )));
        }
        if settings.aovs.any() {
            return Err(input(anyhow::anyhow!(
                "--aov is not supported with --region or --spp-range"
            )));
        }
    }
    if !(args.checkpoint_interval >= 0.0 && args.checkpoint_interval.is_finite()) {
        return Err(input(anyhow::anyhow!(
            "--checkpoint-interval must be a number of seconds >= 0"
        )));
    }
    // Only pieces and checkpoints carry the scene's identity. The file is read again to hash it,
    // so skip that otherwise, and drop the bytes at once (held through the render they were the
    // whole file's size on top of the peak: 24 MiB for balls6).
    let scene_hash = if piece || args.checkpoint.is_some() || args.resume.is_some() {
        let mut scene_bytes = match &args.scene {
            Some(path) => std::fs::read(path)
                .with_context(|| format!("reading {} to hash it", path.display()))?,
            None => format::DEMO.as_bytes().to_vec(),
        };
        // Frames of one file differ: pieces and checkpoints of different frames must not mix.
        if let Some(frame) = args.frame {
            scene_bytes.extend_from_slice(format!("\nframe {frame}").as_bytes());
        }
        partial::scene_hash(&scene_bytes, &scene, &settings)
    } else {
        0
    };
    let identity = checkpoint::identity(scene_hash, &part, settings.aovs);
    let done = match &args.resume {
        Some(path) => checkpoint::load(path, identity, &part).map_err(input)?,
        None => Vec::new(),
    };
    let saver = args.checkpoint.clone().or(args.resume.clone()).map(|path| {
        Saver::new(
            path,
            identity,
            Duration::from_secs_f64(args.checkpoint_interval),
        )
    });
    install_stop_handler()?;

    let show_progress = !args.quiet && std::io::stderr().is_terminal();
    let bar = if show_progress {
        let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} rendering [{bar:40}] {percent:>3}%  {elapsed} elapsed, ETA {eta}",
            )
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .progress_chars("=> "),
        );
        Some(bar)
    } else {
        None
    };
    let progress = |done: usize, total: usize| {
        if let Some(bar) = &bar {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    };
    let after_tile = |store: &TileStore| {
        if let Some(saver) = &saver {
            saver.after_tile(store);
        }
    };
    let job = Job {
        progress: Some(&progress),
        stop: Some(&STOP),
        done,
        // Only checkpoints need the tiles kept beside the film.
        after_tile: saver
            .is_some()
            .then_some(&after_tile as &(dyn Fn(&TileStore) + Sync)),
        // The image is written next: the frees need not come first.
        release,
        // Only an alpha channel or a piece (which always has one) reads the film's coverage.
        without_coverage: !output.alpha && !piece,
    };
    let rendered =
        render::render_scene_part(scene, &settings, &part, job).map_err(|e| match e {
            // Work over a named limit is the input's fault: status 2, like a bad scene.
            render::RenderError::Limit(_) | render::RenderError::Settings(_) => input(e),
            e => Failure::Other(e.into()),
        })?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let mut report = rendered.report;
    report.parse_seconds = parse_seconds;
    let finished = rendered.tiles.iter().filter(|t| t.is_some()).count();
    if let Some(saver) = &saver {
        saver
            .save(&rendered.tiles)
            .context("saving the checkpoint")?;
        if let Some(error) = saver.error.lock().ok().and_then(|e| e.clone()) {
            eprintln!("warning: a periodic checkpoint save failed: {error}");
        }
    }
    if !rendered.complete {
        let tiles = rendered.tiles.len();
        match &saver {
            Some(saver) => eprintln!(
                "interrupted: {finished} of {tiles} tiles are saved in {}; continue with the \
                 same command and --resume {}",
                saver.path.display(),
                saver.path.display()
            ),
            None => {
                let path = partial_path(&args.output);
                lucent::image::write_film(&path, &rendered.film, &output)
                    .context("writing the partial image")?;
                eprintln!(
                    "interrupted: wrote the {finished} of {tiles} finished tiles to {} (the \
                     rest is black)",
                    path.display()
                );
            }
        }
        return Err(Failure::Interrupted);
    }

    let write_start = Instant::now();
    let written = if piece {
        let info = partial::PartInfo {
            width: settings.width,
            height: settings.height,
            region: part.region,
            samples: part.samples.clone(),
            spp: settings.spp,
            scene_hash,
            version: partial::VERSION.to_string(),
            output,
        };
        let film = &rendered.film;
        partial::write_part(
            &args.output,
            &info,
            &film.pixels,
            &film.alpha,
            rendered.sums.as_deref(),
        )
        .context("writing the piece")?;
        vec![args.output.clone()]
    } else {
        lucent::image::write_film(&args.output, &rendered.film, &output)
            .context("writing the image")?
    };
    report.write_seconds = write_start.elapsed().as_secs_f64();
    if let Some(path) = &args.stats_json {
        write_atomically(path, report.to_json().as_bytes())
            .with_context(|| format!("writing statistics to {}", path.display()))?;
    }
    if !args.quiet {
        eprint!("{}", report.to_text());
        for path in written {
            eprintln!("wrote        {}", path.display());
        }
    }
    if report.rays.nonfinite_pixels > 0 {
        eprintln!(
            "warning: {} pixels were not finite and were written black",
            report.rays.nonfinite_pixels
        );
    }
    Ok(())
}

/// Set by Ctrl-C, SIGTERM or SIGHUP: no new tile starts, and what is done is saved.
static STOP: AtomicBool = AtomicBool::new(false);

/// The first signal asks the render to stop after its running tiles; a second one exits now.
/// Installed once per process (an animation renders several frames, each asking for it).
fn install_stop_handler() -> Result<(), Failure> {
    static INSTALLED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    INSTALLED
        .get_or_init(set_stop_handler)
        .clone()
        .map_err(|e| Failure::Other(anyhow::anyhow!("installing the Ctrl-C handler: {e}")))
}

/// Ctrl-C, SIGTERM and SIGHUP set [`STOP`] in the signal handler itself (an atomic swap and
/// `_exit` are async-signal-safe), with no thread to wait for them: a thread start costs about
/// 0.1 ms on the benchmark VM, the ctrlc crate's way.
#[cfg(unix)]
fn set_stop_handler() -> Result<(), String> {
    extern "C" fn on_signal(_: libc::c_int) {
        if STOP.swap(true, Ordering::SeqCst) {
            // SAFETY: _exit is async-signal-safe.
            unsafe { libc::_exit(130) };
        }
    }
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        // SAFETY: a zeroed sigaction is valid; the handler only touches an atomic.
        let status = unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut())
        };
        if status != 0 {
            return Err(std::io::Error::last_os_error().to_string());
        }
    }
    Ok(())
}

#[cfg(not(unix))]
fn set_stop_handler() -> Result<(), String> {
    ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    })
    .map_err(|e| e.to_string())
}

/// `dir/name.ext` gives `dir/name.partial.ext`.
fn partial_path(out: &std::path::Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "lucent".into());
    let extension = out
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}.partial.{extension}"))
}

fn merge_command(args: MergeArgs) -> Result<(), Failure> {
    lucent::image::Format::from_path(&args.output).map_err(input)?;
    let parts = args
        .parts
        .iter()
        .map(|path| partial::read_part(path))
        .collect::<Result<Vec<_>, _>>()
        .map_err(input)?;
    let merged = partial::merge(&parts).map_err(input)?;
    lucent::image::write_film(&args.output, &merged.film, &merged.output)
        .context("writing the merged image")?;
    if merged.nonfinite_pixels > 0 {
        eprintln!(
            "warning: {} pixels were not finite and were written black",
            merged.nonfinite_pixels
        );
    }
    if !args.quiet {
        eprintln!(
            "merged {} parts into {} ({} x {})",
            parts.len(),
            args.output.display(),
            merged.film.width,
            merged.film.height
        );
    }
    Ok(())
}

fn write_atomically(path: &std::path::Path, data: &[u8]) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temporary = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&temporary, data)?;
    std::fs::rename(&temporary, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&temporary);
    })
}
