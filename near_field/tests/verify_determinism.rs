//! Verification, issue item 9: results are bitwise identical for any thread
//! count (`solver.rs`: parallel loops over fixed chunks, reductions in a
//! fixed order, sorted broad-phase pairs).
//!
//! A small discrete impact: a 30 degree sector of 0.1 m with the quick
//! config's paper material (crush, strength, bulk viscosity, friction) and
//! the rigid bead at 980 m/s, with enough elements (several thousand tets,
//! four nodes each) that the element, node and contact loops run over
//! several chunks (`element_stage::CHUNK` = 2048, `contact::CHUNK` = 1024),
//! so that two and three threads really split the work (more than
//! `2 * CHUNK` elements: at least three element chunks, one per thread of
//! three). The state after 60 steps with one, two and three threads, each
//! run in its own rayon pool (`ThreadPoolBuilder::num_threads`), must agree
//! bit for bit (reference: exact equality; no tolerance). With three
//! threads the chunks need not split evenly between the threads, a case
//! two threads on an even chunk count would not try.

mod common;

use common::*;
use near_field::solver::Solver;

fn run(threads: usize, local: bool) -> Solver {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    pool.install(|| {
        assert_eq!(rayon::current_num_threads(), threads, "pool size");
        let g = base_config().gravity.g;
        let mut s = discrete_impact(0.1, [0.0, 0.0, -g]);
        // Local stepping: 12 cycles of up to 2^8 substeps each, with level
        // changes, demotions and broad-phase rebuilds inside cycles.
        let steps = if local {
            s.enable_local_stepping(8, 2.0e-6);
            12
        } else {
            60
        };
        for _ in 0..steps {
            s.step().expect("stable");
        }
        s
    })
}

fn bits3(v: &[[f64; 3]]) -> Vec<[u64; 3]> {
    v.iter().map(|a| a.map(f64::to_bits)).collect()
}

/// The thread counts compared against one thread.
const THREADS: [usize; 2] = [2, 3];

#[test]
fn one_two_and_three_threads_give_identical_state() {
    let a = run(1, false);
    for n in THREADS {
        compare(&a, &run(n, false), n);
    }
}

#[test]
fn local_time_stepping_is_deterministic_too() {
    let a = run(1, true);
    let mr = a.local.as_ref().expect("local stepping");
    println!(
        "local stepping: {} substeps, {} element updates, levels {:?}",
        mr.stats.substeps,
        mr.stats.element_updates,
        near_field::multi_rate::level_counts(mr)
    );
    assert!(
        mr.top >= 1,
        "a single level does not test the multi-rate path"
    );
    for n in THREADS {
        compare(&a, &run(n, true), n);
    }
}

/// `a` ran on one thread, `b` on `threads`.
fn compare(a: &Solver, b: &Solver, threads: usize) {
    let m = &a.model;
    println!(
        "determinism: {} elements, {} nodes, {} contact pairs, {} active contact points, t = {:.3e} s after {} steps",
        m.n_elems(),
        m.n_nodes(),
        a.contact.pairs.len(),
        a.contact_points,
        a.time,
        a.step
    );
    assert!(
        m.n_elems() > 2 * near_field::element_stage::CHUNK,
        "too few elements to split the work: {}",
        m.n_elems()
    );
    assert!(a.contact_points > 0, "the bead never touched the target");
    assert_eq!(a.time.to_bits(), b.time.to_bits(), "time");
    assert_eq!(
        bits3(&a.model.nodes.x),
        bits3(&b.model.nodes.x),
        "positions"
    );
    assert_eq!(
        bits3(&a.model.nodes.v),
        bits3(&b.model.nodes.v),
        "velocities"
    );
    assert_eq!(bits3(&a.model.nodes.f), bits3(&b.model.nodes.f), "forces");
    let p =
        |s: &Solver| -> Vec<u64> { s.model.elems.pressure.iter().map(|x| x.to_bits()).collect() };
    assert_eq!(p(a), p(b), "pressures");
    let d = |s: &Solver| -> Vec<[u64; 6]> {
        s.model
            .elems
            .dev
            .iter()
            .map(|x| x.map(f64::to_bits))
            .collect()
    };
    assert_eq!(d(a), d(b), "deviatoric stresses");
    assert_eq!(a.contact.pairs, b.contact.pairs, "contact pairs");
    assert_eq!(a.energy, b.energy, "energy ledger");
    assert_eq!(
        a.impactor_vz.to_bits(),
        b.impactor_vz.to_bits(),
        "bead speed"
    );
    println!(
        "determinism: 1 and {threads} threads bitwise identical (x, v, f, P, s, pairs, energies)"
    );
}
