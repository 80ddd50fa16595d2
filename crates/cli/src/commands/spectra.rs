//! `sharp spectra import|check|xyz`.
//!
//! `import` and `check` only parse arguments, call `sharp_spectra::load` and report; the
//! formats, checks and resampling are documented in `docs/INGEST.md`.

use crate::output::write_atomic;
use anyhow::Context;
use sharp_spectra::ingest::{Format, IngestOptions, Scale};
use sharp_spectra::load::{self, Spacing};
use sharp_spectra::{Diagnostic, Grid, SpectrumKind, export};
use std::path::PathBuf;
use std::process::ExitCode;

/// `sharp spectra` subcommands.
#[derive(clap::Subcommand)]
pub enum SpectraCommand {
    /// Validate spectral files, resample them onto a grid and write one wide CSV.
    Import(ImportArgs),
    /// List every problem in spectral files (exit 0 only if none is an error).
    Check(CheckArgs),
    /// XYZ, xy and Lab of every spectrum in a file.
    Xyz(super::spectra_xyz::Args),
}

/// What the input spectra are.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum KindArg {
    /// Reflectance factors (0..1).
    Reflectance,
    /// Light sources (relative spectral power).
    Illuminant,
}

/// How values are scaled.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ScaleArg {
    /// Fractions: used as they are.
    Fraction,
    /// Percent: divided by 100.
    Percent,
    /// Used as they are, with a warning when a reflectance exceeds 1.5.
    Auto,
}

/// Options shared by `import` and `check`.
#[derive(clap::Args)]
pub struct InputArgs {
    /// Input files: CSV (wide or long), JSON or CGATS.17.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Target grid START:END:STEP in nm.
    #[arg(long, default_value = "400:700:5")]
    pub grid: Grid,
    /// Treat every warning as an error (no constant extension, no clamping).
    #[arg(long)]
    pub strict: bool,
    /// What the spectra are.
    #[arg(long, value_enum, default_value = "reflectance")]
    pub kind: KindArg,
    /// Values are percent (divide by 100).
    #[arg(long, conflicts_with_all = ["fraction", "scale"])]
    pub percent: bool,
    /// Values are fractions (no division).
    #[arg(long, conflicts_with = "scale")]
    pub fraction: bool,
    /// Value scale (same as --percent / --fraction; `auto` is the default).
    #[arg(long, value_enum)]
    pub scale: Option<ScaleArg>,
}

impl InputArgs {
    fn ingest_options(&self) -> IngestOptions {
        let scale = match (self.percent, self.fraction, self.scale) {
            (true, _, _) | (_, _, Some(ScaleArg::Percent)) => Scale::Percent,
            (_, true, _) | (_, _, Some(ScaleArg::Fraction)) => Scale::Fraction,
            _ => Scale::Auto,
        };
        let kind = match self.kind {
            KindArg::Reflectance => SpectrumKind::Reflectance,
            KindArg::Illuminant => SpectrumKind::Illuminant,
        };
        IngestOptions {
            kind,
            scale,
            strict: self.strict,
            format: None,
        }
    }
}

/// Arguments of `sharp spectra import`.
#[derive(clap::Args)]
pub struct ImportArgs {
    #[command(flatten)]
    pub input: InputArgs,
    /// Output wide CSV (`wavelength_nm,<name>,...`); never written if any input has an error.
    #[arg(long)]
    pub out: PathBuf,
}

/// Arguments of `sharp spectra check`.
#[derive(clap::Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub input: InputArgs,
}

/// Runs a `sharp spectra` subcommand.
pub fn run(cmd: SpectraCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        SpectraCommand::Import(a) => import(a),
        SpectraCommand::Check(a) => check(a),
        SpectraCommand::Xyz(a) => super::spectra_xyz::run(a),
    }
}

fn report(diags: &[Diagnostic]) {
    for d in diags {
        eprintln!("{}", crate::output::escape_lines(&d.to_string()));
    }
}

fn import(args: ImportArgs) -> anyhow::Result<ExitCode> {
    // Before any work: `--out a.csv` on input a.csv (or a link to it) would destroy it.
    crate::output::check_outputs(&[&args.out], &args.input.inputs)?;
    crate::output::check_writable(&args.out)?;
    let opts = args.input.ingest_options();
    let grid = args.input.grid;
    match load::load_set(&args.input.inputs, &grid, &opts) {
        Err(e) => {
            report(&e.diagnostics);
            let n = e.diagnostics.iter().filter(|d| d.is_error()).count();
            eprintln!("error: {n} error(s); {} not written", args.out.display());
            Ok(ExitCode::FAILURE)
        }
        Ok((set, warnings)) => {
            report(&warnings);
            let csv = export::to_wide_csv(&set);
            write_atomic(&args.out, csv.as_bytes())
                .with_context(|| format!("writing {}", args.out.display()))?;
            outln!(
                "wrote {}: {} spectra on {grid} ({} samples)",
                args.out.display(),
                set.len(),
                grid.len()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn check(args: CheckArgs) -> anyhow::Result<ExitCode> {
    let opts = args.input.ingest_options();
    let grid = args.input.grid;
    let reports: Vec<load::FileReport> = args
        .input
        .inputs
        .iter()
        .map(|p| load::load_file(p, &grid, &opts))
        .collect();
    let mut errors = 0;
    let mut warnings = 0;
    for r in &reports {
        report(&r.diagnostics);
        errors += r.diagnostics.iter().filter(|d| d.is_error()).count();
        warnings += r.diagnostics.iter().filter(|d| !d.is_error()).count();
        let status = if r.has_errors() { "FAILED" } else { "ok" };
        match &r.summary {
            Some(s) => {
                let format = match s.format {
                    Format::Csv => "CSV",
                    Format::Json => "JSON",
                    Format::Cgats => "CGATS",
                };
                let step = match s.spacing {
                    Spacing::Uniform(h) => format!("step {} nm", export::format_value(h)),
                    Spacing::Irregular { min, max } => format!(
                        "irregular steps {}-{} nm",
                        export::format_wavelength(min),
                        export::format_wavelength(max)
                    ),
                };
                outln!(
                    "{}: {status}: {format}, {} spectra, {}-{} nm, {step}",
                    r.path.display(),
                    s.spectra,
                    export::format_wavelength(s.min_nm),
                    export::format_wavelength(s.max_nm)
                );
            }
            None => outln!("{}: {status}", r.path.display()),
        }
    }
    let cross = load::duplicate_names(&reports);
    report(&cross);
    errors += cross.len();
    outln!(
        "{} file(s), {errors} error(s), {warnings} warning(s) on grid {grid}",
        reports.len()
    );
    Ok(if errors == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
