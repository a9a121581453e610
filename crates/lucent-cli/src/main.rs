//! The `lucent` command line: argument handling only; everything else is the library.

use anyhow::Context;
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lucent::film::AovSet;
use lucent::format::{self, LoadError};
use lucent::render::{self, Settings};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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

#[derive(Subcommand)]
enum Command {
    /// Render a scene (native .yaml/.json, or NFF, optionally gzipped) to an image; with no
    /// scene, the built-in demo.
    Render(RenderArgs),
    /// Convert an NFF scene to the native YAML format (renders the same image).
    Convert(ConvertArgs),
    /// Print the JSON Schema of the native scene format (for editor validation and completion).
    Schema(SchemaArgs),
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

#[derive(clap::Args)]
struct RenderArgs {
    /// Scene file (.yaml, .yml, .json, .nff or .nff.gz). Omit it to render the built-in demo.
    scene: Option<PathBuf>,
    /// Output image: .png (8-bit), .ppm or .exr (32-bit float, linear).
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
    /// No progress bar or statistics (warnings and errors still show).
    #[arg(short, long)]
    quiet: bool,
}

fn parse_aovs(s: &str) -> Result<AovSet, String> {
    AovSet::parse(s)
}

/// Errors in the user's input exit with status 2, everything else with 1.
struct InputError(anyhow::Error);

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render_command(args),
        Command::Convert(args) => convert_command(args),
        Command::Schema(args) => schema_command(args),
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
    }
}

enum Failure {
    Input(InputError),
    Other(anyhow::Error),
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

fn render_command(args: RenderArgs) -> Result<(), Failure> {
    // Reject a bad output name before any work.
    lucent::image::Format::from_path(&args.output).map_err(input)?;
    let parse_start = Instant::now();
    let loaded = match &args.scene {
        Some(path) => format::load(path),
        None => format::demo(),
    }
    .map_err(|e: LoadError| input(e))?;
    let parse_seconds = parse_start.elapsed().as_secs_f64();
    show_warnings(&loaded.warnings);
    let scene = loaded.scene;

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
    if settings.width as u64 * settings.height as u64 > lucent::format::nff::MAX_PIXELS {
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
    let (film, mut report) = render::render_scene(scene, &settings, Some(&progress))
        .map_err(|e| Failure::Other(e.into()))?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    report.parse_seconds = parse_seconds;

    let write_start = Instant::now();
    let written = lucent::image::write_film(&args.output, &film).context("writing the image")?;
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
