//! `lucent render`: loads the scene, hands the options to the library (which checks them and
//! makes the settings), checks every output before the render starts, renders through the
//! library's front door with a progress bar and Ctrl-C, and writes what it rendered.

use crate::args::RenderArgs;
use crate::stop::{install_stop_handler, STOP};
use crate::{input, show_warnings, write_file, Failure};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lucent::checkpoint::{self, Saver};
use lucent::format::{self, LoadError};
use lucent::image::{self, Format};
use lucent::partial;
use lucent::render::{self, Job, Part, PartRender, Region, Release, Settings, TileStore};
use lucent::stats::RenderReport;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The whole job (parse, build, render, write) runs on one thread pool: each library step that
/// works side by side finds it and starts no threads of its own.
pub fn render_command(args: RenderArgs) -> Result<(), Failure> {
    let threads = args.threads.unwrap_or(0) as usize;
    lucent::threads::with_thread_pool(threads, || match (args.frames, args.frame) {
        (Some(range), _) => render_frames(args, range.frames()),
        (None, Some(frame)) => render_frames(args, vec![frame]),
        (None, None) => render_loaded(args, None, Release::AtExit),
    })
    .map_err(|e| Failure::Other(e.into()))?
}

/// Renders the frames asked for with `--frames` or `--frame`: the scene is parsed once and
/// resolved per frame.
fn render_frames(args: RenderArgs, frames: Vec<u64>) -> Result<(), Failure> {
    if frames.len() > 1 && (args.checkpoint.is_some() || args.resume.is_some()) {
        return Err(input(anyhow::anyhow!(
            "--checkpoint and --resume take one frame (--frame N): a checkpoint holds one image"
        )));
    }
    let outputs = render::frame_outputs(&args.output, &frames)
        .map_err(|e| input(anyhow::anyhow!("--frames: {e}")))?;
    for output in &outputs {
        check_outputs(&RenderArgs {
            output: output.clone(),
            ..args.clone()
        })?;
    }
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

/// Every file the render will write can be written (a known image format, an existing and
/// writable directory), checked before the scene is even read: a long render is never lost to
/// a typo in a path.
fn check_outputs(args: &RenderArgs) -> Result<(), Failure> {
    let aovs = args.aov.unwrap_or_default();
    for path in image::film_paths(&args.output, aovs) {
        image::check_output(&path).map_err(input)?;
    }
    let others = [
        (args.stats_json.as_ref(), "--stats-json"),
        (
            args.checkpoint.as_ref().or(args.resume.as_ref()),
            "the checkpoint",
        ),
    ];
    for (path, what) in others {
        if let Some(path) = path {
            lucent::io::check_writable(path).map_err(|e| {
                input(anyhow::anyhow!(
                    "{what} {}: cannot be written: {e}",
                    path.display()
                ))
            })?;
        }
    }
    Ok(())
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
    check_outputs(&args)?;
    let parse_start = Instant::now();
    let (loaded, parse_seconds) = match frame {
        Some(frame) => frame,
        None => (
            match &args.scene {
                Some(path) => format::load_with(
                    path,
                    &format::LoadOptions {
                        camera: args.camera,
                    },
                ),
                None => format::demo(),
            }
            .map_err(|e: LoadError| input(e))?,
            parse_start.elapsed().as_secs_f64(),
        ),
    };
    show_warnings(&loaded.warnings);
    let mut scene = loaded.scene;
    let settings = args.overrides().apply(&mut scene).map_err(input)?;
    let output = scene.output;
    let part = Part {
        region: args
            .region
            .unwrap_or(Region::full(settings.width, settings.height)),
        samples: args.spp_range.clone().unwrap_or(0..settings.spp),
    };
    part.validate(&scene, &settings).map_err(input)?;
    if args.is_piece() {
        check_piece(&args, &settings)?;
    }
    if !(args.checkpoint_interval >= 0.0 && args.checkpoint_interval.is_finite()) {
        return Err(input(anyhow::anyhow!(
            "--checkpoint-interval must be a number of seconds >= 0"
        )));
    }
    let scene_hash = scene_hash(&args, &scene, &settings)?;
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
    let time_limit = match args.time_limit {
        None => None,
        Some(_) if saver.is_some() => {
            return Err(input(anyhow::anyhow!(
                "--time-limit cannot be combined with --checkpoint or --resume"
            )))
        }
        Some(seconds) if seconds > 0.0 && seconds.is_finite() => {
            Some(Duration::from_secs_f64(seconds))
        }
        Some(_) => {
            return Err(input(anyhow::anyhow!(
                "--time-limit must be a number of seconds above 0"
            )))
        }
    };
    install_stop_handler().map_err(|e| Failure::Other(anyhow::anyhow!(e)))?;

    let bar = progress_bar(&args)?;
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
        without_coverage: !output.alpha && !args.is_piece(),
        time_limit,
    };
    let rendered = render::render_scene(scene, &settings, &part, job).map_err(|e| match e {
        // Work over a named limit is the input's fault: status 2, like a bad scene.
        render::RenderError::Limit(_) | render::RenderError::Settings(_) => input(e),
        e => Failure::Other(e.into()),
    })?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    if let Some(saver) = &saver {
        saver
            .save(&rendered.tiles)
            .context("saving the checkpoint")?;
        if let Some(error) = saver.error.lock().ok().and_then(|e| e.clone()) {
            eprintln!("warning: a periodic checkpoint save failed: {error}");
        }
    }
    if !rendered.complete {
        return Err(interrupted(&args, &rendered, saver.as_ref(), &output));
    }
    let mut report = rendered.report.clone();
    report.parse_seconds = parse_seconds;
    let write_start = Instant::now();
    let written = if args.is_piece() {
        write_piece(&args, &settings, &part, scene_hash, output, &rendered)?
    } else {
        image::write_film(&args.output, &rendered.film, &output).context("writing the image")?
    };
    report.write_seconds = write_start.elapsed().as_secs_f64();
    finish(&args, &report, &written)
}

/// A piece is an EXR of exact sums for `lucent merge`, without AOVs.
fn check_piece(args: &RenderArgs, settings: &Settings) -> Result<(), Failure> {
    if Format::from_path(&args.output).ok() != Some(Format::Exr) {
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
    Ok(())
}

/// The scene's identity, which only pieces and checkpoints carry. The file is read again to
/// hash it, so this is skipped otherwise, and the bytes are dropped at once (held through the
/// render they were the whole file's size on top of the peak: 24 MiB for balls6).
fn scene_hash(
    args: &RenderArgs,
    scene: &lucent::scene::Scene,
    settings: &Settings,
) -> Result<u64, Failure> {
    if !(args.is_piece() || args.checkpoint.is_some() || args.resume.is_some()) {
        return Ok(0);
    }
    let mut scene_bytes = match &args.scene {
        Some(path) => {
            std::fs::read(path).with_context(|| format!("reading {} to hash it", path.display()))?
        }
        None => format::DEMO.as_bytes().to_vec(),
    };
    // Frames of one file differ: pieces and checkpoints of different frames must not mix.
    if let Some(frame) = args.frame {
        scene_bytes.extend_from_slice(format!("\nframe {frame}").as_bytes());
    }
    Ok(partial::scene_hash(&scene_bytes, scene, settings))
}

/// A progress bar on a terminal, unless `--quiet`.
fn progress_bar(args: &RenderArgs) -> Result<Option<ProgressBar>, Failure> {
    if args.quiet || !std::io::stderr().is_terminal() {
        return Ok(None);
    }
    let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} rendering [{bar:40}] {percent:>3}%  {elapsed} elapsed, ETA {eta}",
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .progress_chars("=> "),
    );
    Ok(Some(bar))
}

/// A render stopped by a signal: the finished tiles are in the checkpoint, or written to
/// `name.partial.ext` (the rest black).
fn interrupted(
    args: &RenderArgs,
    rendered: &PartRender,
    saver: Option<&Saver>,
    output: &image::Output,
) -> Failure {
    let finished = rendered.tiles.iter().filter(|t| t.is_some()).count();
    let tiles = rendered.tiles.len();
    match saver {
        Some(saver) => eprintln!(
            "interrupted: {finished} of {tiles} tiles are saved in {}; continue with the same \
             command and --resume {}",
            saver.path.display(),
            saver.path.display()
        ),
        None => {
            let path = image::partial_path(&args.output);
            if let Err(e) = image::write_film(&path, &rendered.film, output) {
                return Failure::Other(anyhow::Error::new(e).context("writing the partial image"));
            }
            eprintln!(
                "interrupted: wrote the {finished} of {tiles} finished tiles to {} (the rest is \
                 black)",
                path.display()
            );
        }
    }
    Failure::Interrupted
}

/// Writes a piece: the region's film and its sums with where it lies in the render.
fn write_piece(
    args: &RenderArgs,
    settings: &Settings,
    part: &Part,
    scene_hash: u64,
    output: image::Output,
    rendered: &PartRender,
) -> Result<Vec<PathBuf>, Failure> {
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
    Ok(vec![args.output.clone()])
}

/// The statistics (as JSON to a file, as text on standard error) and what was written.
fn finish(args: &RenderArgs, report: &RenderReport, written: &[PathBuf]) -> Result<(), Failure> {
    if let Some(path) = &args.stats_json {
        write_file(path, report.to_json().as_bytes())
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
