//! Near-field finite-discrete element (FDEM) solver for hypervelocity impacts
//! into porous granular targets.
//!
//! Modules: [`mesh`] (generation, import, quality), [`material`] (porous EOS,
//! strength, artificial viscosity, impactor elasticity), [`model`] (the state
//! in plain arrays), [`element_stage`], [`contact`], [`solver`] (the stepping
//! pipeline), [`probes`], [`coupling_surface`], [`energy`], [`outer_continuum`] (the fast far
//! region), [`config`].

pub mod compaction_wave;
pub mod config;
mod config_validation;
pub mod contact;
pub mod coupling_surface;
pub mod disjoint;
pub mod element_stage;
pub mod energy;
pub mod gravity_preload;
pub mod impact_outcome;
pub mod material;
pub mod mesh;
pub mod model;
pub mod outer_continuum;
pub mod partition;
pub mod preload_balance;
pub mod preload_store;
pub mod probes;
pub mod run;
pub mod sensors;
pub mod solver;
/// The local time stepping, part of the solver (`solver::multi_rate`).
pub use solver::multi_rate;
pub mod tet_geometry;
pub mod walls;
