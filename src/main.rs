//! `cosim`: the command-line front end of the co-simulation.
//!
//! The subcommands and their dispatch are in the library (`src/cli.rs`),
//! each subcommand in its own module; this file only parses the command
//! line, sets up the thread pool and reports an error.

use clap::Parser;
use cosim::cli::{dispatch, Cli};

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
    if let Err(e) = dispatch(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
