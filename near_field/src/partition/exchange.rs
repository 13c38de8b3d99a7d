//! The halo exchanges of the plan ([`super::halo`]) over a [`Ranks`]
//! transport: ghost nodes' positions and velocities from their owners, and
//! owned pairs' forces to the ranks whose nodes they load.
//!
//! Each buffer holds the plan's items in the plan's (sorted) order, so both
//! ends agree on the layout without sending indices: 6 values per node
//! (position, velocity), 12 per pair side (its forces on the four vertices
//! of one of its elements, [`crate::contact::ContactState::forces`]).
//!
//! [`forget_unowned`] overwrites with NaN whatever a rank would not hold in
//! a distributed run, so that a check run on one machine's replicated state
//! proves that what is used came from the rank itself or from the exchange.

use super::halo::RankPlan;
use ranks::{RankError, Ranks};

/// Values per node in the node halo.
pub const NODE_VALUES: usize = 6;
/// Values per pair side in the pair halo.
pub const PAIR_VALUES: usize = 12;

/// Send this rank's nodes that others ghost; receive its ghost nodes.
pub fn exchange_nodes(
    ranks: &mut dyn Ranks,
    plan: &RankPlan,
    x: &mut [[f64; 3]],
    v: &mut [[f64; 3]],
) -> Result<(), RankError> {
    let bufs: Vec<(usize, Vec<f64>)> = plan
        .send_nodes
        .iter()
        .map(|(peer, nodes)| {
            let mut b = Vec::with_capacity(NODE_VALUES * nodes.len());
            for &n in nodes {
                b.extend_from_slice(&x[n as usize]);
                b.extend_from_slice(&v[n as usize]);
            }
            (*peer as usize, b)
        })
        .collect();
    let send: Vec<(usize, &[f64])> = bufs.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    let recv: Vec<(usize, usize)> = plan
        .recv_nodes
        .iter()
        .map(|(p, nodes)| (*p as usize, NODE_VALUES * nodes.len()))
        .collect();
    let got = ranks.exchange(&send, &recv)?;
    for ((_, nodes), b) in plan.recv_nodes.iter().zip(&got) {
        for (k, &n) in nodes.iter().enumerate() {
            let o = NODE_VALUES * k;
            x[n as usize].copy_from_slice(&b[o..o + 3]);
            v[n as usize].copy_from_slice(&b[o + 3..o + 6]);
        }
    }
    Ok(())
}

/// Send the forces of this rank's pairs that load other ranks' nodes;
/// receive those of the pairs that load this rank's.
pub fn exchange_pair_forces(
    ranks: &mut dyn Ranks,
    plan: &RankPlan,
    forces: &mut [[[f64; 3]; 8]],
) -> Result<(), RankError> {
    let bufs: Vec<(usize, Vec<f64>)> = plan
        .send_pairs
        .iter()
        .map(|(peer, pairs)| {
            let mut b = Vec::with_capacity(PAIR_VALUES * pairs.len());
            for &ps in pairs {
                let (p, side) = ((ps / 2) as usize, 4 * (ps % 2) as usize);
                for f in &forces[p][side..side + 4] {
                    b.extend_from_slice(f);
                }
            }
            (*peer as usize, b)
        })
        .collect();
    let send: Vec<(usize, &[f64])> = bufs.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    let recv: Vec<(usize, usize)> = plan
        .recv_pairs
        .iter()
        .map(|(p, pairs)| (*p as usize, PAIR_VALUES * pairs.len()))
        .collect();
    let got = ranks.exchange(&send, &recv)?;
    for ((_, pairs), b) in plan.recv_pairs.iter().zip(&got) {
        for (k, &ps) in pairs.iter().enumerate() {
            let (p, side) = ((ps / 2) as usize, 4 * (ps % 2) as usize);
            for (j, f) in forces[p][side..side + 4].iter_mut().enumerate() {
                let o = PAIR_VALUES * k + 3 * j;
                f.copy_from_slice(&b[o..o + 3]);
            }
        }
    }
    Ok(())
}

/// Overwrite with NaN what `plan`'s rank would not hold in a distributed
/// run: positions and velocities of nodes it neither owns nor ghosts,
/// element forces of elements it does not evaluate, and the forces of pairs
/// it does not own (those it receives included: the exchange fills them).
pub fn forget_unowned(
    plan: &RankPlan,
    node_owner: &[u16],
    x: &mut [[f64; 3]],
    v: &mut [[f64; 3]],
    elem_force: &mut [[[f64; 3]; 4]],
    pair_forces: &mut [[[f64; 3]; 8]],
) {
    let nan3 = [f64::NAN; 3];
    for n in 0..x.len() {
        if node_owner[n] as usize != plan.rank
            && plan.ghost_nodes.binary_search(&(n as u32)).is_err()
        {
            x[n] = nan3;
            v[n] = nan3;
        }
    }
    for (e, f) in elem_force.iter_mut().enumerate() {
        if plan.evaluated.binary_search(&(e as u32)).is_err() {
            *f = [nan3; 4];
        }
    }
    for (p, f) in pair_forces.iter_mut().enumerate() {
        if plan.owned_pairs.binary_search(&(p as u32)).is_err() {
            *f = [nan3; 8];
        }
    }
}

/// The exchanges checked on a replicated state: this rank keeps only its
/// share of `s` ([`forget_unowned`]), receives its halo over `ranks`, and
/// counts the owned nodes whose load ([`crate::solver::node_load`]) and the
/// ghost nodes whose position or velocity are not `s`'s bit for bit:
/// `(loads, ghosts)`, both 0 when the plan and the exchanges are right.
/// `skip_pairs` leaves out the pair halo (to see the check fail).
pub fn halo_check(
    ranks: &mut dyn Ranks,
    plan: &super::halo::HaloPlan,
    s: &crate::solver::Solver,
    skip_pairs: bool,
) -> Result<(usize, usize), RankError> {
    use crate::solver::node_load;
    let rp = &plan.ranks[ranks.rank()];
    let (mut m, mut c) = (s.model.clone(), s.contact.clone());
    {
        let nodes = &mut m.nodes;
        forget_unowned(
            rp,
            &plan.node_owner,
            &mut nodes.x,
            &mut nodes.v,
            &mut m.elems.force,
            &mut c.forces,
        );
    }
    exchange_nodes(ranks, rp, &mut m.nodes.x, &mut m.nodes.v)?;
    if !skip_pairs {
        exchange_pair_forces(ranks, rp, &mut c.forces)?;
    }
    let same = |a: &[f64; 3], b: &[f64; 3]| a.map(f64::to_bits) == b.map(f64::to_bits);
    let loads = rp
        .owned_nodes
        .iter()
        .filter(|&&n| {
            let n = n as usize;
            !same(
                &node_load(&m, &c, n).0,
                &node_load(&s.model, &s.contact, n).0,
            )
        })
        .count();
    let ghosts = rp
        .ghost_nodes
        .iter()
        .filter(|&&n| {
            let n = n as usize;
            !same(&m.nodes.x[n], &s.model.nodes.x[n]) || !same(&m.nodes.v[n], &s.model.nodes.v[n])
        })
        .count();
    Ok((loads, ghosts))
}

#[cfg(test)]
mod tests {
    use super::super::halo::HaloPlan;
    use super::super::sfc_cuts::contiguous_cuts;
    use super::*;
    use ranks::threads::run_threads;

    #[test]
    fn each_rank_gets_its_ghosts_and_pair_forces_from_their_owners() {
        // Eight discrete tets in a row, each touching the next; three ranks.
        let elems: Vec<[u32; 4]> = (0..8u32)
            .map(|e| [4 * e, 4 * e + 1, 4 * e + 2, 4 * e + 3])
            .collect();
        let pairs: Vec<(u32, u32)> = (0..7u32).map(|e| (e, e + 1)).collect();
        let live = vec![true; 7];
        let part = contiguous_cuts(&[1.0; 8], 3, 1, &[]).unwrap();
        let plan = HaloPlan::build(&part, &elems, 32, &pairs, &live);
        let x0: Vec<[f64; 3]> = (0..32).map(|n| [n as f64, 0.5, -1.0]).collect();
        let v0: Vec<[f64; 3]> = (0..32).map(|n| [0.0, n as f64 * 1e-3, 2.0]).collect();
        let f0: Vec<[[f64; 3]; 8]> = (0..7).map(|p| [[p as f64 + 0.25; 3]; 8]).collect();
        let results = run_threads(3, |r| {
            let rp = &plan.ranks[r.rank()];
            let (mut x, mut v, mut f) = (x0.clone(), v0.clone(), f0.clone());
            let mut ef = vec![[[0.0; 3]; 4]; 8];
            forget_unowned(rp, &plan.node_owner, &mut x, &mut v, &mut ef, &mut f);
            exchange_nodes(r, rp, &mut x, &mut v).unwrap();
            exchange_pair_forces(r, rp, &mut f).unwrap();
            (x, v, f)
        });
        for (r, (x, v, f)) in results.iter().enumerate() {
            let rp = &plan.ranks[r];
            for &n in rp.owned_nodes.iter().chain(&rp.ghost_nodes) {
                assert_eq!(x[n as usize], x0[n as usize], "rank {r} node {n}");
                assert_eq!(v[n as usize], v0[n as usize], "rank {r} node {n}");
            }
            for &p in &rp.owned_pairs {
                assert_eq!(f[p as usize], f0[p as usize], "rank {r} pair {p}");
            }
            for &ps in rp.recv_pairs.iter().flat_map(|(_, l)| l) {
                let (p, s) = ((ps / 2) as usize, 4 * (ps % 2) as usize);
                assert_eq!(f[p][s..s + 4], f0[p][s..s + 4], "rank {r} pair {p}");
            }
            assert!(
                !rp.ghost_nodes.is_empty() || !rp.pairs_in.is_empty(),
                "rank {r} exchanges nothing"
            );
        }
    }
}
