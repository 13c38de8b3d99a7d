//! Verification of the domain decomposition's plan (`near_field::partition`)
//! on a real impact model, against the single process's own data:
//!
//! - every live candidate pair is owned by exactly one rank, and every node
//!   by one (`HaloPlan::check`, against the broad phase's pair list);
//! - a rank can form each of its nodes' force sums from what it evaluates
//!   and receives, in the solver's own gather order: the element forces of
//!   the node's CSR entries (`Model::node_elem_entries`) and the contact
//!   forces of each element's pairs in their fixed order
//!   (`ContactState::elem_pairs`). The sums formed from the rank's share
//!   only are compared bit for bit with the single process's (reference:
//!   exact equality; the same additions in the same order);
//! - the same after the impact has begun (bead in contact, incremental
//!   broad-phase updates), with the outer continuum's shared nodes, under
//!   the global step and under local stepping, for 1 to 4 ranks.

mod common;

use common::*;
use near_field::partition::{survey, Method, StepCosts, Survey};
use near_field::solver::Solver;

/// The force on node `n` summed from elements `has_elem` and pairs
/// `has_pair` only, in the solver's gather order; `None` when a
/// contribution is missing.
fn node_force(
    s: &Solver,
    n: usize,
    has_elem: &dyn Fn(u32) -> bool,
    has_pair: &dyn Fn(u32) -> bool,
) -> Option<[f64; 3]> {
    let m = &s.model;
    let mut acc = [0.0; 3];
    for &entry in
        &m.node_elem_entries[m.node_elem_start[n] as usize..m.node_elem_start[n + 1] as usize]
    {
        let (e, a) = ((entry / 4) as usize, (entry % 4) as usize);
        if !has_elem(e as u32) {
            return None;
        }
        let fe = m.elems.force[e][a];
        let mut fc = [0.0; 3];
        for &pe in &s.contact.elem_pairs[e] {
            let (p, off) = ((pe / 8) as usize, (pe % 8) as usize);
            if !has_pair(p as u32) {
                return None;
            }
            let g = s.contact.forces[p][off + a];
            for d in 0..3 {
                fc[d] += g[d];
            }
        }
        for d in 0..3 {
            acc[d] += fe[d] + fc[d];
        }
    }
    Some(acc)
}

/// Check every rank's owned nodes against the full sums; the survey.
fn check_ranks(s: &Solver, ranks: usize, method: Method) -> Survey {
    let costs = StepCosts {
        element: 1.0,
        pair: 0.5,
    };
    let sv = survey(s, ranks, costs, method).expect("plan");
    let all = |_: u32| true;
    let mut checked = 0;
    for rp in &sv.plan.ranks {
        let has_elem = |e: u32| rp.evaluated.binary_search(&e).is_ok();
        let has_pair = |p: u32| {
            rp.owned_pairs.binary_search(&p).is_ok() || rp.pairs_in.binary_search(&p).is_ok()
        };
        for &n in &rp.owned_nodes {
            let full = node_force(s, n as usize, &all, &all).unwrap();
            let part = node_force(s, n as usize, &has_elem, &has_pair).unwrap_or_else(|| {
                panic!("{ranks} ranks: rank {} lacks a load of node {n}", rp.rank)
            });
            assert_eq!(
                full.map(f64::to_bits),
                part.map(f64::to_bits),
                "{ranks} ranks: node {n}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, s.model.n_nodes());
    println!(
        "{} {ranks} ranks: imbalance {:.3}, {} of {} live pairs cut, halo/element bytes {:.3} (worst rank {:.3}), redundant evaluations {:.3}",
        method.name(),
        sv.partition.imbalance(),
        sv.cut_pairs,
        sv.live_pairs,
        sv.halo_ratio(),
        sv.worst_rank_ratio(),
        sv.redundant_fraction()
    );
    sv
}

fn impact(local: bool) -> Solver {
    let mut s = discrete_impact_with(0.1, [0.0; 3], Some(0.07));
    assert!(
        !s.model.bonded.is_empty(),
        "the outer continuum should be meshed"
    );
    let cfg = base_config();
    s.launch_impactor(cfg.impactor.velocity, cfg.impactor.radius);
    if local {
        s.enable_local_stepping(8, 2.0e-6);
        for _ in 0..6 {
            s.step().expect("stable");
        }
    } else {
        for _ in 0..80 {
            s.step().expect("stable");
        }
    }
    assert!(s.contact_points > 0, "the bead should be in contact");
    s
}

#[test]
fn every_node_sum_is_formed_from_its_ranks_share_under_the_global_step() {
    let s = impact(false);
    for method in [Method::CurveCuts, Method::Bisection] {
        for ranks in 1..=4 {
            let sv = check_ranks(&s, ranks, method);
            if ranks > 1 {
                assert!(
                    sv.cut_pairs > 0,
                    "{ranks} ranks cut no pair: the test would not test the halo"
                );
            }
        }
    }
}

#[test]
fn every_node_sum_is_formed_from_its_ranks_share_under_local_stepping() {
    let s = impact(true);
    let mr = s.local.as_ref().unwrap();
    assert!(mr.top >= 2, "the model should step on several levels");
    for method in [Method::CurveCuts, Method::Bisection] {
        for ranks in 1..=4 {
            check_ranks(&s, ranks, method);
        }
    }
}

/// The exchanges themselves, over ranks that are threads of this process
/// (`ranks::threads`): each rank keeps only its share (the rest NaN),
/// receives its halo and forms its nodes' loads with the solver's
/// `node_load`; they must equal the single process's bit for bit. Skipping
/// the pair exchange must be caught (the check can fail).
fn exchanged_loads_match(s: &Solver, ranks: usize, skip_pairs: bool) -> bool {
    let costs = StepCosts {
        element: 1.0,
        pair: 0.5,
    };
    let sv = survey(s, ranks, costs, Method::Bisection).expect("plan");
    let counts = ranks::threads::run_threads(ranks, |r| {
        near_field::partition::halo_check(r, &sv.plan, s, skip_pairs).expect("halo")
    });
    counts.iter().all(|&c| c == (0, 0))
}

#[test]
fn the_exchanged_halo_gives_the_single_process_loads_on_thread_ranks() {
    let s = impact(false);
    for ranks in 1..=4 {
        assert!(exchanged_loads_match(&s, ranks, false), "{ranks} ranks");
    }
    assert!(
        !exchanged_loads_match(&s, 3, true),
        "without the pair halo the loads of nodes next to a cut must differ"
    );
}

/// The global step on several ranks (`partition::Distributed`, ranks as
/// threads): after the same steps, every rank's owned nodes and elements are
/// bitwise the single process's, and after `synchronise` every rank's whole
/// model is (reference: the single process's run of the same steps; exact
/// equality), energies included (both sides sum them exactly and round
/// once).
fn distributed_matches_single(ranks: usize, method: Method, steps: usize) {
    use near_field::partition::{partition_for, Distributed};
    let mut s0 = discrete_impact_with(0.1, [0.0; 3], Some(0.07));
    let cfg = base_config();
    s0.launch_impactor(cfg.impactor.velocity, cfg.impactor.radius);
    let start = s0.clone();
    for _ in 0..steps {
        s0.step().expect("stable");
    }
    let costs = StepCosts {
        element: 1.0,
        pair: 0.5,
    };
    let part = partition_for(&start, ranks, costs, method).expect("partition");
    let results = ranks::threads::run_threads(ranks, |r| {
        let me = ranks::Ranks::rank(r);
        let mut s = start.clone();
        let mut d = Distributed::new(me, part.clone(), &s);
        for _ in 0..steps {
            d.step(r, &mut s).expect("distributed step");
        }
        let owned_ok = d.plan.ranks[me].owned_nodes.iter().all(|&n| {
            let n = n as usize;
            s.model.nodes.x[n].map(f64::to_bits) == s0.model.nodes.x[n].map(f64::to_bits)
                && s.model.nodes.v[n].map(f64::to_bits) == s0.model.nodes.v[n].map(f64::to_bits)
        });
        d.synchronise(r, &mut s).expect("synchronise");
        (owned_ok, s, d.plan.ranks[me].ghost_nodes.len())
    });
    for (me, (owned_ok, s, ghosts)) in results.iter().enumerate() {
        assert!(
            owned_ok,
            "{ranks} ranks ({}): rank {me}'s owned nodes differ",
            method.name()
        );
        let bits = |v: &[[f64; 3]]| v.iter().map(|a| a.map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(
            bits(&s.model.nodes.x),
            bits(&s0.model.nodes.x),
            "rank {me}: positions"
        );
        assert_eq!(
            bits(&s.model.nodes.v),
            bits(&s0.model.nodes.v),
            "rank {me}: velocities"
        );
        assert_eq!(
            s.model
                .elems
                .pressure
                .iter()
                .map(|p| p.to_bits())
                .collect::<Vec<_>>(),
            s0.model
                .elems
                .pressure
                .iter()
                .map(|p| p.to_bits())
                .collect::<Vec<_>>(),
            "rank {me}: pressures"
        );
        assert_eq!(s.dt.to_bits(), s0.dt.to_bits(), "rank {me}: next step");
        assert_eq!((s.eroded, s.contact_points), (s0.eroded, s0.contact_points));
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-30);
        assert!(
            rel(s.energy.kinetic, s0.energy.kinetic) < 1e-12,
            "kinetic energy"
        );
        assert!(
            rel(s.energy.internal, s0.energy.internal) < 1e-12,
            "internal energy"
        );
        if ranks > 1 {
            assert!(*ghosts > 0 || me == 0, "rank {me} has no ghosts");
        }
    }
}

#[test]
fn the_distributed_global_step_is_the_single_process_on_1_to_4_ranks() {
    for ranks in 1..=4 {
        distributed_matches_single(ranks, Method::Bisection, 60);
    }
    distributed_matches_single(3, Method::CurveCuts, 60);
}
