//! `cosim`: the command-line front end of the co-simulation.
//!
//! Each subcommand lives in its own module; this file only parses the command
//! line and dispatches.

use clap::{Parser, Subcommand};

mod bench_coupler;
mod bench_near;
mod config_cmd;
mod config_file;
mod diagnose;
mod export_cmd;
mod far_live;
mod far_stage;
mod live_stream;
mod near_stage;
mod run_cmd;
mod runfile;
mod scale_cmd;
mod seismic_io;
mod source_file;
mod study;
mod vtu;

/// Co-simulation of hypervelocity impacts into granular regolith and the
/// seismic waves they radiate.
#[derive(Parser, Debug)]
#[command(name = "cosim", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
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
}

#[derive(Subcommand, Debug)]
enum BenchCmd {
    /// Coupler throughput and latency against memcpy.
    Coupler(bench_coupler::BenchCouplerArgs),
    /// Near-field solver throughput against memory bandwidth, thread and
    /// size scaling, local against global time stepping.
    Near(bench_near::BenchNearArgs),
}

fn main() {
    let cli = Cli::parse();
    // The main thread is one of the pool's threads: the stepping loop's many
    // short parallel loops (local time stepping: the few items due at the
    // finest level, a million sub-steps on the default run) then start in
    // place instead of handing each one to a sleeping worker and waiting
    // for it. Measured on the default run: time loop 198 s -> 137 s on 2
    // cores, bitwise the same results (the reductions are over fixed
    // chunks, whatever thread runs them).
    if let Err(e) = rayon::ThreadPoolBuilder::new()
        .use_current_thread()
        .build_global()
    {
        eprintln!("warning: thread pool: {e}");
    }
    let result = match cli.command {
        Command::Run(a) => run_cmd::run(a),
        Command::Config(c) => config_cmd::run(c),
        Command::Export(a) => export_cmd::run(a),
        Command::Scale(a) => scale_cmd::run(a),
        Command::Study(c) => study::run(c),
        Command::Diagnose(a) => diagnose::run(a),
        Command::Synth(a) => diagnose::run_synth(a),
        Command::Bench(BenchCmd::Coupler(a)) => bench_coupler::run(a),
        Command::Bench(BenchCmd::Near(a)) => bench_near::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
