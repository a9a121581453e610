//! The `lucent` command line: argument parsing ([`args`]) and presentation (progress, messages,
//! exit status) only; loading, checking, rendering, encoding and writing are the library's.

mod args;
mod preview;
mod render;
mod stop;

use anyhow::Context;
use args::{Cli, Command, ConvertArgs, MergeArgs, SchemaArgs};
use clap::Parser;
use lucent::format;
use lucent::partial;
use std::process::ExitCode;

/// Blocks of 2 MiB and more in huge pages: a 512 x 512 film faults in 2 pages, not 1,000.
#[global_allocator]
static ALLOCATOR: lucent::memory::LargePages = lucent::memory::LargePages;

fn main() -> ExitCode {
    lucent::memory::release_large_allocations_promptly();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render::render_command(args),
        Command::Convert(args) => convert_command(args),
        Command::Schema(args) => schema_command(args),
        Command::Merge(args) => merge_command(args),
        Command::Preview(args) => preview::preview_command(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("error: {e}");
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

/// How a command failed: errors in the user's input exit with status 2, everything else with 1.
enum Failure {
    Input(anyhow::Error),
    Other(anyhow::Error),
    Interrupted,
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Other(e)
    }
}

/// An error in the user's input (status 2).
fn input(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Input(e.into())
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

/// Writes a whole file atomically (the library's one helper).
fn write_file(path: &std::path::Path, data: &[u8]) -> std::io::Result<()> {
    lucent::io::write_atomically(path, data)
}

fn convert_command(args: ConvertArgs) -> Result<(), Failure> {
    let gltf = format::Format::detect(&args.scene).is_ok_and(|f| f == format::Format::Gltf);
    if gltf && args.output.as_os_str() != "-" {
        // A YAML file and a folder of meshes and textures beside it, all or nothing.
        let warnings = format::gltf::convert::convert(&args.scene, &args.output).map_err(input)?;
        show_warnings(&warnings);
        return Ok(());
    }
    let (text, warnings) = format::to_native(&args.scene).map_err(input)?;
    show_warnings(&warnings);
    if args.output.as_os_str() == "-" {
        print!("{text}");
        return Ok(());
    }
    write_file(&args.output, text.as_bytes())
        .with_context(|| format!("writing {}", args.output.display()))?;
    Ok(())
}

fn schema_command(args: SchemaArgs) -> Result<(), Failure> {
    let schema = format::native::schema();
    match &args.output {
        None => println!("{schema}"),
        Some(path) => write_file(path, format!("{schema}\n").as_bytes())
            .with_context(|| format!("writing {}", path.display()))?,
    }
    Ok(())
}

fn merge_command(args: MergeArgs) -> Result<(), Failure> {
    lucent::image::check_output(&args.output).map_err(input)?;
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
