//! A model of the communication each rank does per cycle, against the
//! element data it works through in the same cycle.
//!
//! Per cycle of `2^top` base steps, counted from the plan and the levels:
//! - node halo: each ghost node is received after each of its owner's
//!   kicks, `2^(top - L)` times for a node of level `L`, [`NODE_BYTES`]
//!   each (its position and velocity, as [`super::exchange`] sends them);
//! - pair halo: each received pair side after each of the pair's
//!   evaluations, [`PAIR_BYTES`] each (the forces on one element's four
//!   vertices, as [`super::exchange`] sends them);
//! - element data: every owned element evaluation reads and writes the
//!   element's state, `element_step_bytes` each (the caller passes the
//!   solver's figure, as `cosim bench near` counts it from the types).
//!
//! Message envelopes and latency are left out: they are a cost per peer
//! and per exchange, reported as the number of peers. The redundant work
//! (ghost elements evaluated beside their owner) is counted in evaluations,
//! next to the owned ones.

use super::cost::evaluations_per_cycle;
use super::exchange::{NODE_VALUES, PAIR_VALUES};
use super::halo::HaloPlan;

/// Bytes sent per ghost node update: position and velocity, no index (both
/// ends know the plan's order).
pub const NODE_BYTES: usize = NODE_VALUES * 8;

/// Bytes sent per returned pair side and evaluation: the forces on one
/// element's four vertices, no index.
pub const PAIR_BYTES: usize = PAIR_VALUES * 8;

/// One rank's traffic and work per cycle.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct RankTraffic {
    /// The rank.
    pub rank: usize,
    /// Elements it owns.
    pub owned_elements: usize,
    /// Ghost elements it evaluates besides.
    pub ghost_elements: usize,
    /// Ghost nodes it receives.
    pub ghost_nodes: usize,
    /// Pairs whose forces it receives.
    pub pairs_in: usize,
    /// Ranks it exchanges with.
    pub peers: usize,
    /// Owned element evaluations per cycle.
    pub owned_evaluations: f64,
    /// Ghost element evaluations per cycle (redundant work).
    pub ghost_evaluations: f64,
    /// Bytes received per cycle (node and pair halo).
    pub halo_bytes: f64,
    /// Of which the node halo.
    pub node_halo_bytes: f64,
    /// Element bytes worked through per cycle (owned evaluations).
    pub element_bytes: f64,
}

impl RankTraffic {
    /// Halo bytes over element bytes.
    pub fn ratio(&self) -> f64 {
        if self.element_bytes > 0.0 {
            self.halo_bytes / self.element_bytes
        } else {
            0.0
        }
    }
}

/// Each rank's traffic per cycle under `plan`, with the levels of the
/// elements, nodes and pairs and the cycle's `top` level.
pub fn traffic(
    plan: &HaloPlan,
    elem_level: &[u8],
    node_level: &[u8],
    pair_level: &[u8],
    top: usize,
    element_step_bytes: usize,
) -> Vec<RankTraffic> {
    plan.ranks
        .iter()
        .map(|rp| {
            let owned_ev: f64 = rp
                .owned_elems
                .iter()
                .map(|&e| evaluations_per_cycle(elem_level[e as usize], top))
                .sum();
            let mut owned = rp.owned_elems.iter().peekable();
            let mut ghost_elements = 0;
            let mut ghost_ev = 0.0;
            for &e in &rp.evaluated {
                while owned.peek().is_some_and(|&&o| o < e) {
                    owned.next();
                }
                if owned.peek() != Some(&&e) {
                    ghost_elements += 1;
                    ghost_ev += evaluations_per_cycle(elem_level[e as usize], top);
                }
            }
            let node_bytes: f64 = rp
                .ghost_nodes
                .iter()
                .map(|&n| evaluations_per_cycle(node_level[n as usize], top) * NODE_BYTES as f64)
                .sum();
            let pair_bytes: f64 = rp
                .recv_pairs
                .iter()
                .flat_map(|(_, sides)| sides)
                .map(|&ps| {
                    evaluations_per_cycle(pair_level[(ps / 2) as usize], top) * PAIR_BYTES as f64
                })
                .sum();
            let mut peers: Vec<u16> = rp
                .recv_nodes
                .iter()
                .chain(&rp.send_nodes)
                .chain(&rp.recv_pairs)
                .chain(&rp.send_pairs)
                .map(|(p, _)| *p)
                .collect();
            peers.sort_unstable();
            peers.dedup();
            RankTraffic {
                rank: rp.rank,
                owned_elements: rp.owned_elems.len(),
                ghost_elements,
                ghost_nodes: rp.ghost_nodes.len(),
                pairs_in: rp.pairs_in.len(),
                peers: peers.len(),
                owned_evaluations: owned_ev,
                ghost_evaluations: ghost_ev,
                halo_bytes: node_bytes + pair_bytes,
                node_halo_bytes: node_bytes,
                element_bytes: owned_ev * element_step_bytes as f64,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::halo::HaloPlan;
    use super::super::sfc_cuts::contiguous_cuts;
    use super::*;

    #[test]
    fn one_cut_pair_in_a_row_costs_four_nodes_and_one_pair() {
        // Eight discrete tets in a row, each touching the next.
        let elems: Vec<[u32; 4]> = (0..8u32)
            .map(|e| [4 * e, 4 * e + 1, 4 * e + 2, 4 * e + 3])
            .collect();
        let pairs: Vec<(u32, u32)> = (0..7u32).map(|e| (e, e + 1)).collect();
        let live = vec![true; 7];
        let part = contiguous_cuts(&[1.0; 8], 2, 1, &[]).unwrap();
        let plan = HaloPlan::build(&part, &elems, 32, &pairs, &live);
        // Level 1 everywhere but the cut pair, at level 0, in a cycle of 2.
        let t = traffic(&plan, &[1; 8], &[1; 32], &[1, 1, 1, 0, 1, 1, 1], 1, 1000);
        // Rank 0 receives element 4's four nodes once a cycle.
        assert_eq!(t[0].halo_bytes, (4 * NODE_BYTES) as f64);
        assert_eq!(t[0].ghost_elements, 1);
        // Rank 1 receives the cut pair's forces twice a cycle.
        assert_eq!(t[1].halo_bytes, (2 * PAIR_BYTES) as f64);
        assert_eq!(t[1].element_bytes, 4000.0);
        assert_eq!((t[0].peers, t[1].peers), (1, 1));
    }
}
