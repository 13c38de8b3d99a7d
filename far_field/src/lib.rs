//! far_field: the linear elastic stage of the co-simulation.
//!
//! From tractions and displacements sampled on a coupling surface in the linear
//! region it computes the equivalent point force and moment tensor at the impact
//! point (representation theorem, docs/physics.md section 5), processes them (rates,
//! spectra, decomposition, corner frequency, radiated energy), computes full-space
//! traces from them (Aki and Richards' Green's functions), scales them to Mars-scale
//! impacts, and exports them for SPECFEM and other tools. Pure physics: it knows
//! neither the near-field solver nor the transport.

pub mod accumulator;
pub mod analytic;
pub mod band;
pub mod brune;
pub mod decomposition;
pub mod energy;
pub mod error;
pub mod export;
pub mod greens;
pub mod invariance;
pub mod linearity;
pub mod medium;
pub mod plot;
pub mod processing;
pub mod representation;
pub mod resample;
pub mod scaling;
pub mod series;
pub mod spectrum;
pub mod surface;
pub mod validity;

pub use accumulator::{SourceAccumulator, SourceTimeFunction};
pub use band::ValidBand;
pub use error::{FarFieldError, Result};
pub use linearity::{
    ElasticRegion, FacePeaks, LinearityCheck, LinearityReport, OnFailure, Prestress, StrengthLine,
};
pub use medium::Medium;
pub use processing::{summarize, Impactor, SourceSummary};
pub use representation::{source_sample, SourceSample, SurfaceSource};
pub use surface::{Closure, ClosureReport, SurfaceGeometry, Symmetry, ValidationOptions};
pub use validity::{SourceCheck, SourceValidity};
