//! Domain decomposition of the near field for several ranks: who owns
//! which elements, nodes and contact pairs, what each rank evaluates besides
//! (ghosts) and receives (halo), and a model of that traffic.
//!
//! - [`cost`]: an element's cost per cycle of the local time stepping;
//! - [`sfc_cuts`]: contiguous cuts of the space-filling-curve element order,
//!   balanced by cost;
//! - [`rcb`]: recursive coordinate bisection, balanced by cost;
//! - [`exchange`]: the node and pair halo exchanges over a transport;
//! - [`distributed`]: the global step on several ranks;
//! - [`state_sync`]: every rank's copy of the model brought up to date;
//! - [`halo`]: ownership, ghost layers and the exchange plan, with a check of
//!   the invariants against the single-process pair list;
//! - [`survey`]: all of the above on a built solver;
//! - [`traffic`]: halo bytes and redundant work per cycle against the element
//!   data per cycle.
//!
//! The distributed run itself (the ranks stepping together) is not built
//! yet: this is the plan it will follow, measured on real meshes by
//! `cosim bench mpi`.

pub mod cost;
pub mod distributed;
pub mod exchange;
pub mod halo;
pub mod rcb;
pub mod sfc_cuts;
pub mod state_sync;
pub mod survey;
pub mod traffic;

pub use cost::{element_costs, evaluations_per_cycle, StepCosts};
pub use distributed::{Distributed, DistributedTimers, StepError};
pub use exchange::{exchange_nodes, exchange_pair_forces, forget_unowned, halo_check};
pub use halo::{HaloPlan, RankPlan};
pub use rcb::bisection;
pub use sfc_cuts::{contiguous_cuts, Partition, PartitionError, CUT_ALIGN};
pub use survey::{partition_for, survey, Method, Survey};
pub use traffic::{traffic, RankTraffic, NODE_BYTES, PAIR_BYTES};
