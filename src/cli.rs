//! The command line: the subcommands and their dispatch to the modules that
//! run them. `src/main.rs` parses [`Cli`] and calls [`dispatch`]; tests can
//! do the same in-process.

use crate::{
    bench_coupler, bench_mpi, bench_near, config_cmd, diagnose, export_cmd, mpi_check, run_cmd,
    scale_cmd, study,
};
use clap::{Parser, Subcommand};

/// Co-simulation of hypervelocity impacts into granular regolith and the
/// seismic waves they radiate.
#[derive(Parser, Debug)]
#[command(name = "cosim", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run the co-simulation (both stages by default).
    Run(run_cmd::RunArgs),
    /// Print or check configurations.
    #[command(subcommand)]
    Config(config_cmd::ConfigCmd),
    /// Export the equivalent source of a run for other tools.
    Export(export_cmd::ExportArgs),
    /// Scale a lab source to a Mars-scale impact.
    Scale(scale_cmd::ScaleArgs),
    /// The paper's studies: Table 1, the elastic-plastic transition, yield, gravity.
    #[command(subcommand)]
    Study(study::StudyCmd),
    /// Find where model and data disagree, name the missing effect, fit it.
    Diagnose(diagnose::DiagnoseArgs),
    /// Observed-like data (MiniSEED and a station file) with effects hidden in it.
    Synth(diagnose::SynthArgs),
    /// Benchmarks that print ratios measured in one run.
    #[command(subcommand)]
    Bench(BenchCmd),
    /// Under `mpirun`: the domain decomposition's halo exchanges on a real
    /// model, checked bit for bit against the single process.
    #[command(hide = true)]
    MpiCheck(mpi_check::MpiCheckArgs),
}

#[derive(Subcommand, Debug)]
pub enum BenchCmd {
    /// Coupler throughput and latency against memcpy.
    Coupler(bench_coupler::BenchCouplerArgs),
    /// Near-field solver throughput against memory bandwidth, thread and
    /// size scaling, local against global time stepping.
    Near(bench_near::BenchNearArgs),
    /// The near field's domain decomposition for 2-64 ranks: load balance,
    /// ghosts and halo traffic against element data, planned on a real mesh.
    Mpi(bench_mpi::BenchMpiArgs),
}

/// Run the parsed command line's subcommand.
pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run(a) => run_cmd::run(a),
        Command::Config(c) => config_cmd::run(c),
        Command::Export(a) => export_cmd::run(a),
        Command::Scale(a) => scale_cmd::run(a),
        Command::Study(c) => study::run(c),
        Command::Diagnose(a) => diagnose::run(a),
        Command::Synth(a) => diagnose::run_synth(a),
        Command::Bench(BenchCmd::Coupler(a)) => bench_coupler::run(a),
        Command::Bench(BenchCmd::Near(a)) => bench_near::run(a),
        Command::Bench(BenchCmd::Mpi(a)) => bench_mpi::run(a),
        Command::MpiCheck(a) => mpi_check::run(a),
    }
}
