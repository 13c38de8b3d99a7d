//! The partition of a built solver: its levels and candidate pairs as they
//! stand, cut for a number of ranks, with the halo plan checked and the
//! traffic per cycle modelled. What `cosim bench mpi` reports, and what the
//! tests check on real meshes.
//!
//! The levels are the local time stepping's when it is on (as they stand
//! at the time of the survey: under the impact they change every cycle), and
//! level 0 everywhere under the global step. The pairs are the broad
//! phase's candidates with at least one live slot.

use super::cost::{element_costs, StepCosts};
use super::halo::HaloPlan;
use super::rcb::bisection;
use super::sfc_cuts::{contiguous_cuts, Partition, PartitionError, CUT_ALIGN};
use super::traffic::{traffic, RankTraffic};
use crate::element_stage::bytes_per_element_step;
use crate::solver::Solver;

/// How the elements are cut.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Contiguous ranges of the space-filling-curve order ([`super::sfc_cuts`]).
    CurveCuts,
    /// Recursive coordinate bisection of the centroids ([`super::rcb`]).
    Bisection,
}

impl Method {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::CurveCuts => "curve",
            Method::Bisection => "bisection",
        }
    }
}

/// A partition of a solver's model and what it costs.
#[derive(Clone, Debug)]
pub struct Survey {
    /// Which rank owns which element.
    pub partition: Partition,
    /// Ghosts and exchange lists.
    pub plan: HaloPlan,
    /// Per rank, traffic and work per cycle.
    pub traffic: Vec<RankTraffic>,
    /// Live pairs whose two elements have different owners.
    pub cut_pairs: usize,
    /// Live pairs.
    pub live_pairs: usize,
}

impl Survey {
    /// Total halo bytes over total element bytes, per cycle.
    pub fn halo_ratio(&self) -> f64 {
        let h: f64 = self.traffic.iter().map(|t| t.halo_bytes).sum();
        let e: f64 = self.traffic.iter().map(|t| t.element_bytes).sum();
        if e > 0.0 {
            h / e
        } else {
            0.0
        }
    }

    /// The largest rank's halo bytes over its element bytes.
    pub fn worst_rank_ratio(&self) -> f64 {
        self.traffic.iter().map(|t| t.ratio()).fold(0.0, f64::max)
    }

    /// Ghost element evaluations over owned ones, all ranks (the redundant work).
    pub fn redundant_fraction(&self) -> f64 {
        let g: f64 = self.traffic.iter().map(|t| t.ghost_evaluations).sum();
        let o: f64 = self.traffic.iter().map(|t| t.owned_evaluations).sum();
        if o > 0.0 {
            g / o
        } else {
            0.0
        }
    }
}

/// Levels of elements, nodes and pairs and the cycle's top level.
pub fn levels(s: &Solver) -> (Vec<u8>, Vec<u8>, Vec<u8>, usize) {
    match &s.local {
        Some(mr) => (
            mr.elem_level.clone(),
            mr.node_level.clone(),
            mr.pair_level.clone(),
            mr.top,
        ),
        None => (
            vec![0; s.model.n_elems()],
            vec![0; s.model.n_nodes()],
            vec![0; s.contact.pairs.len()],
            0,
        ),
    }
}

/// The partition of solver `s`'s model for `ranks` ranks, with evaluation
/// prices `costs`, cut by `method`.
pub fn partition_for(
    s: &Solver,
    ranks: usize,
    costs: StepCosts,
    method: Method,
) -> Result<Partition, String> {
    let (el, _, pl, top) = levels(s);
    let live = live_pairs(s);
    let cost = element_costs(&el, top, &s.contact.pairs, &pl, &live, costs);
    cut(s, &cost, ranks, method)
}

/// Which pairs have a live slot.
fn live_pairs(s: &Solver) -> Vec<bool> {
    s.contact.live.iter().map(|&l| l != 0).collect()
}

/// Cut `s`'s model for `ranks` ranks with element costs `cost`.
fn cut(s: &Solver, cost: &[f64], ranks: usize, method: Method) -> Result<Partition, String> {
    let m = &s.model;
    let imp = &m.impactor;
    let bead = imp.first_elem..imp.first_elem + imp.n_elems;
    let groups = std::slice::from_ref(&bead);
    match method {
        Method::CurveCuts => contiguous_cuts(cost, ranks, CUT_ALIGN, groups),
        Method::Bisection => {
            let x0 = &m.nodes.x0;
            let centroid: Vec<[f64; 3]> = m
                .elems
                .nodes
                .iter()
                .map(|vs| {
                    let mut c = [0.0; 3];
                    for &n in vs {
                        for k in 0..3 {
                            c[k] += 0.25 * x0[n as usize][k];
                        }
                    }
                    c
                })
                .collect();
            bisection(&centroid, cost, ranks, groups)
        }
    }
    .map_err(|e: PartitionError| e.to_string())
}

/// Cut the solver's model for `ranks` ranks with evaluation prices `costs`,
/// build and check the halo plan, and model the traffic. A failed check is
/// a defect of the scheme, reported as an error naming the invariant.
pub fn survey(
    s: &Solver,
    ranks: usize,
    costs: StepCosts,
    method: Method,
) -> Result<Survey, String> {
    let m = &s.model;
    let (el, nl, pl, top) = levels(s);
    let pairs = &s.contact.pairs;
    let live = live_pairs(s);
    let partition = cut(
        s,
        &element_costs(&el, top, pairs, &pl, &live, costs),
        ranks,
        method,
    )?;
    let plan = HaloPlan::build(&partition, &m.elems.nodes, m.n_nodes(), pairs, &live);
    plan.check(&m.elems.nodes, pairs, &live)?;
    let traffic = traffic(&plan, &el, &nl, &pl, top, bytes_per_element_step());
    let cut_pairs = pairs
        .iter()
        .zip(&live)
        .filter(|(&(a, b), &l)| l && partition.owner[a as usize] != partition.owner[b as usize])
        .count();
    Ok(Survey {
        partition,
        plan,
        traffic,
        cut_pairs,
        live_pairs: live.iter().filter(|&&l| l).count(),
    })
}
