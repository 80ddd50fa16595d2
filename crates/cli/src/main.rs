//! `sharp`: the command line of the sharp workspace.
//!
//! This crate only parses arguments, calls the library crates and reports; the work lives in
//! `sharp-spectra`, `sharp-colour`, `sharp-basis`, `sharp-bundle`, `sharp-codegen` and
//! `sharp-trace`, which a build pipeline can call directly.

#[macro_use]
mod output;
mod commands;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Spectral sharpening: spectral rendering at about the cost of RGB.
#[derive(Parser)]
#[command(name = "sharp", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Import, check and measure spectral data files.
    #[command(subcommand)]
    Spectra(commands::spectra::SpectraCommand),
    /// Fit a sharp basis for a scene's lights and materials and write a .sharp bundle.
    Fit(commands::fit::Args),
    /// Print a bundle's header and report (with --json: every matrix and table).
    Inspect(commands::inspect::Args),
    /// Evaluate an existing bundle on any lights and materials (held-out evaluation).
    Eval(commands::eval::Args),
    /// Emit WGSL, GLSL, HLSL or MSL constants and functions for a bundle.
    Codegen(commands::codegen::Args),
    /// Convert scene materials, lights and textures to sharp coefficients.
    Convert(commands::convert::Args),
    /// Render a scene with one colour carrier.
    Render(commands::render::Args),
    /// Build (or check) an RGB-to-spectrum coefficient table in the rgb2spec format.
    Rgb2spec(commands::rgb2spec::Args),
    /// Benchmarks: fit, render, convert.
    #[command(subcommand)]
    Bench(commands::bench::BenchCommand),
    /// Run the whole pipeline on the bundled Cornell box and write a report.
    Demo(commands::demo::Args),
    /// Export a scene for another renderer (Mitsuba 3: RGB passes and a spectral reference).
    #[command(subcommand)]
    Export(commands::export::ExportCommand),
    /// Combine rendered RGB passes of a bundle's coefficients into one colour image.
    Combine(commands::combine::Args),
}

/// Lets a closed standard output end the process as it ends `cat` or `ls` (`sharp ... | head`
/// stops quietly), instead of Rust's default of ignoring SIGPIPE, which turns the next
/// `println!` into a panic.
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: called first thing in main, before any other thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    #[cfg(unix)]
    default_sigpipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Spectra(c) => commands::spectra::run(c),
        Command::Fit(a) => commands::fit::run(a),
        Command::Inspect(a) => commands::inspect::run(a),
        Command::Eval(a) => commands::eval::run(a),
        Command::Codegen(a) => commands::codegen::run(a),
        Command::Convert(a) => commands::convert::run(a),
        Command::Render(a) => commands::render::run(a),
        Command::Rgb2spec(a) => commands::rgb2spec::run(a),
        Command::Bench(c) => commands::bench::run(c),
        Command::Demo(a) => commands::demo::run(a),
        Command::Export(c) => commands::export::run(c),
        Command::Combine(a) => commands::combine::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", output::error_text(&e));
            ExitCode::FAILURE
        }
    }
}
