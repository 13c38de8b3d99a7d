//! The discrepancy workflow: `cosim diagnose` finds where model and data
//! disagree, names the missing physical effect from a catalog, fits it, and
//! shows the gap shrink; `cosim synth` makes observed data with effects
//! hidden in it.
//!
//! - [`effects`]: the catalog (`--list-effects`);
//! - [`stations`], [`response`], [`observed`]: the observed data;
//! - [`forward`]: cached forward runs seen through the observed channels;
//! - [`channel_checks`]: dead and reversed channels, found against the
//!   model as given;
//! - [`weights`], [`gains`], [`features`], [`spectral`], [`compare`]: the
//!   misfit, by sensor, feature, line and window, with a fitted gain per
//!   channel;
//! - [`fit`], [`joint`], [`workflow`]: screening, refinement (one effect,
//!   or two confounded ones together), naming;
//! - [`report`]: `diagnosis.json`, `updated.toml`, and the calls that
//!   write [`report_markdown`] (`report.md`) and [`report_figures`] (PNGs);
//! - [`command`]: the two commands; [`synth`]: the data maker.

pub mod channel_checks;
pub mod command;
pub mod compare;
pub mod effects;
pub mod features;
pub mod fit;
pub mod forward;
pub mod gains;
pub mod joint;
pub mod observed;
pub mod observed_features;
pub mod report;
pub mod report_figures;
pub mod report_markdown;
pub mod response;
pub mod spectral;
pub mod stations;
pub mod synth;
pub mod synth_features;
pub mod weights;
pub mod workflow;

pub use command::{run, DiagnoseArgs};
pub use synth::{run as run_synth, SynthArgs};
