//! `sharp bench fit|render|convert|gpu`: benchmarks that report ratios measured in one run.

use std::process::ExitCode;

/// `sharp bench` subcommands.
#[derive(clap::Subcommand)]
pub enum BenchCommand {
    /// Fit speed: reduced versus direct solver, whole-fit time.
    Fit(super::bench_fit::BenchArgs),
    /// Render cost and colour error of every carrier on the same paths.
    Render(super::bench_render::BenchArgs),
    /// Conversion throughput of spectra to sharp coefficients.
    Convert(super::convert::BenchArgs),
    /// GPU cost and colour error of RGB, sharp and spectral on the seed's textured quad.
    Gpu(super::bench_gpu::GpuBenchArgs),
}

/// Runs a `sharp bench` subcommand.
pub fn run(cmd: BenchCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        BenchCommand::Fit(a) => super::bench_fit::run_bench(a),
        BenchCommand::Render(a) => super::bench_render::run_bench(a),
        BenchCommand::Convert(a) => super::convert::run_bench(a),
        BenchCommand::Gpu(a) => super::bench_gpu::run(a),
    }
}
