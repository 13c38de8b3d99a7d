//! `cosim`: co-simulation of hypervelocity impacts into granular regolith and
//! the seismic waves they radiate, as a library.
//!
//! The `cosim` binary (`src/main.rs`) only parses the command line and
//! dispatches to [`cli::dispatch`]; every subcommand lives in a module here,
//! so that tests and other programs can call a study or the diagnosis
//! in-process:
//!
//! ```no_run
//! use clap::Parser;
//! let cli = cosim::cli::Cli::try_parse_from(["cosim", "diagnose", "--list-effects"])?;
//! cosim::cli::dispatch(cli)?;
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! The solver, the coupler, the far field and the seismic file formats are
//! the workspace crates `near_field`, `coupler`, `far_field` and
//! `seismic_io`.

pub mod atomic_file;
pub mod bench_coupler;
pub mod bench_mpi;
pub mod bench_near;
pub mod cli;
pub mod config_cmd;
pub mod config_file;
pub mod diagnose;
pub mod export_cmd;
pub mod far_live;
pub mod far_stage;
pub mod live_stream;
pub mod mpi_check;
pub mod near_stage;
pub mod preload_files;
pub mod run_cmd;
pub mod runfile;
pub mod scale_cmd;
pub mod source_file;
pub mod study;
pub mod vtu;
