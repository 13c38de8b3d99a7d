//! Verification of the multi-rate local time stepping (`multi_rate.rs`).
//!
//! 1. Momentum: two elastic blocks of the discrete heap with a 4:1 ratio of
//!    element sizes (so their elements sit on different levels) pressed
//!    together by an initial velocity, no gravity, no walls: the total
//!    momentum (node momenta plus the impulses gathered and not yet applied)
//!    is conserved to round-off (reference: exact conservation, which the
//!    scheme guarantees by construction; tolerance 1e-12 of the initial).
//! 2. Against the global step: the quick example (discrete heap, rigid bead
//!    at 980 m/s, no gravity) cut to 1.6 ms, run with both schemes. The
//!    vertical velocity at every sensor beyond the crushed zone (15 cm and
//!    out) that has received its pulse (peak above 1 % of the largest
//!    sensor peak) agrees within 1 % relative L2 (the accuracy
//!    target; the global step itself changes these traces by 0.3-2.7 %
//!    over 2.5 ms when its step is halved). Inside 15 cm the crushed zone
//!    is as sensitive to the step as to the scheme: measured on this case
//!    over 1.6 ms, vertical velocity, the global step against itself at
//!    half the step / local against global: V05 8.7 / 10.9 %, V10 5.8 /
//!    2.4 %, H10 0.6 / 4.0 %, V15 2.7 / 0.6 %, V21 1.2 / 0.3 %, V30 0.6 /
//!    0.1 %. Both energy balances stay within the
//!    healthy-run bound of 1e-2, and the local run is complete (no
//!    blow-up, so the impactor region, the stiffest and smallest elements,
//!    ran stably).
//! 3. Both again with a fast outer continuum (`target.continuum_beyond`), whose
//!    elements share nodes and so one level.

mod common;

use common::*;
use near_field::config::{Stepping, TargetMode};
use near_field::mesh::TetMesh;
use near_field::preload_store::NoStore;
use near_field::run::{build_meshes, run, RunObserver};

struct Quiet;
impl RunObserver for Quiet {}

fn two_blocks() -> TetMesh {
    let fine = box_mesh([0.0, 0.0, 0.0], 0.005, [8, 8, 8]);
    let coarse = box_mesh([0.04, 0.0, 0.0], 0.02, [4, 2, 2]);
    let off = fine.nodes.len() as u32;
    let mut m = fine;
    m.nodes.extend(coarse.nodes);
    m.node_tags.extend(coarse.node_tags);
    m.tets
        .extend(coarse.tets.iter().map(|t| t.map(|n| n + off)));
    m
}

#[test]
fn momentum_is_conserved_across_levels() {
    momentum_check(None);
}

/// The same with the coarse block's far half an outer continuum
/// (`target.continuum_beyond`): its elements share nodes and one level,
/// and meet the heap through contact.
#[test]
fn momentum_is_conserved_with_a_outer_continuum() {
    let s = momentum_check(Some(0.08));
    let m = &s.model;
    assert!(!m.bonded.is_empty() && m.bonded.len() < m.n_target_elems);
    let mr = s.local.as_ref().expect("local");
    let l0 = mr.elem_level[m.bonded.start];
    assert!(
        m.bonded.clone().all(|e| mr.elem_level[e] == l0),
        "outer-continuum elements on different levels"
    );
}

fn momentum_check(far: Option<f64>) -> near_field::solver::Solver {
    let mut cfg = base_config();
    make_elastic(&mut cfg);
    cfg.target.mode = TargetMode::Discrete;
    cfg.gravity.enabled = false;
    cfg.target.continuum_beyond = far;
    cfg.validate().expect("valid config");
    let target = two_blocks();
    let mut s = solver_with(&cfg, &target, &no_impactor(), [0.0; 3], |m| {
        for n in 0..m.n_nodes() {
            if m.nodes.x0[n][0] < 0.04 - 1e-9 {
                m.nodes.v[n] = [2.0, 0.3, -0.1];
            }
        }
    });
    s.enable_local_stepping(8, 5.0e-5);
    let momentum = |s: &near_field::solver::Solver| -> [f64; 3] {
        let mr = s.local.as_ref().expect("local");
        let mut p = [0.0; 3];
        for n in 0..s.model.n_nodes() {
            let j = mr.momentum_offset(n);
            for d in 0..3 {
                p[d] += s.model.nodes.mass[n] * s.model.nodes.v[n][d] + j[d];
            }
        }
        p
    };
    let p0 = momentum(&s);
    let scale = p0.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        s.step().expect("stable");
        let p = momentum(&s);
        for d in 0..3 {
            worst = worst.max((p[d] - p0[d]).abs() / scale);
        }
    }
    let mr = s.local.as_ref().expect("local");
    println!(
        "momentum: {} substeps, levels {:?}, {} pairs, worst relative change {worst:.3e}",
        mr.stats.substeps,
        near_field::multi_rate::level_counts(mr),
        s.contact.pairs.len()
    );
    assert!(mr.top >= 2, "the blocks should sit on different levels");
    assert!(s.contact_points > 0, "the blocks never touched");
    assert!(worst < 1e-12, "momentum changed by {worst:.3e} of its size");
    s
}

#[test]
fn local_stepping_matches_the_global_step() {
    local_against_global(None);
}

/// The same with an outer continuum beyond 30 cm (`target.continuum_beyond`: its
/// elements share one level under local stepping).
#[test]
fn local_stepping_matches_the_global_step_with_a_outer_continuum() {
    local_against_global(Some(0.3));
}

fn local_against_global(far: Option<f64>) {
    let mut cfg = base_config();
    cfg.target.continuum_beyond = far;
    cfg.time.end = 1.6e-3;
    cfg.output.snapshots.clear();
    // The static contact penalty: this compares the two time-stepping
    // schemes on the penalty whose energy behaviour is verified
    // (`verify_energy.rs`), whatever a config sets. The dynamic bead penalty
    // the default uses (`contact.dynamic_overlap` 0.1, with the incremental
    // law) does not hold the bead on this coarse mesh: it bounces out at
    // 274 m/s with the global step, whose energy error is then 4.6e-2
    // (`multi_rate` module docs), so the 1e-2 bound below would test it,
    // not the stepping.
    cfg.contact.dynamic_overlap = 0.0;
    let meshes = build_meshes(&cfg, std::path::Path::new(".")).expect("meshes");
    let mut outs = Vec::new();
    for st in [Stepping::Global, Stepping::Local] {
        cfg.time.stepping = st;
        let out = run(&cfg, &meshes, &mut NoStore, &mut Quiet).expect("run");
        assert!(
            out.complete,
            "{st:?} run did not complete: {:?}",
            out.blow_up
        );
        println!(
            "{st:?}: {} steps, {} element updates, wall {:.1} s, max energy error {:.2e}",
            out.stats.steps,
            out.stats.element_updates,
            out.stats.wall_s,
            out.stats.max_energy_error
        );
        assert!(out.stats.max_energy_error < 1e-2);
        outs.push(out);
    }
    let (g, l) = (&outs[0], &outs[1]);
    assert!(l.stats.element_updates * 4 < g.stats.element_updates);
    let peak = |s: &near_field::sensors::SensorSeries| {
        s.vel.iter().map(|v| v[2].abs()).fold(0.0, f64::max)
    };
    let largest = g.sensors.iter().map(peak).fold(0.0, f64::max);
    let mut checked = 0;
    for (a, b) in g.sensors.iter().zip(&l.sensors) {
        let p = a.position;
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        let n = a.vel.len().min(b.vel.len());
        let (mut d, mut s) = (0.0, 0.0);
        for i in 0..n {
            d += (a.vel[i][2] - b.vel[i][2]).powi(2);
            s += a.vel[i][2].powi(2);
        }
        let l2 = (d / s.max(1e-300)).sqrt();
        let counted = r >= 0.15 - 1e-9 && peak(a) >= 0.01 * largest;
        println!(
            "sensor {} at {r:.2} m: peak {:.3e} m/s, relative L2 {l2:.4}{}",
            a.name,
            peak(a),
            if counted { "" } else { " (not checked)" }
        );
        if counted {
            assert!(l2 <= 0.01, "sensor {}: relative L2 {l2:.4} > 1 %", a.name);
            checked += 1;
        }
    }
    assert!(checked >= 3, "only {checked} sensors checked");
}

/// `time.levels_never_climb`: on the quick example (no gravity) over 0.5 ms
/// of the impact, elements climb levels at cycle ends by default (their
/// stable step grows back as the wave passes); with the switch no element's
/// level ever rises from one cycle to the next, while some still drop. The
/// reference is the switch's definition; the default run shows the check
/// can fail.
#[test]
fn levels_never_climb_keeps_every_level_from_rising() {
    let mut cfg = base_config();
    cfg.output.snapshots.clear();
    cfg.validate().expect("valid config");
    let meshes = build_meshes(&cfg, std::path::Path::new(".")).expect("meshes");
    let climbs_and_drops = |never: bool| -> (usize, usize) {
        let mut s = near_field::run::build_solver(&cfg, &meshes);
        s.launch_impactor(cfg.impactor.velocity, cfg.impactor.radius);
        s.enable_local_stepping(cfg.time.max_level, cfg.output.sensor_interval);
        s.local.as_mut().expect("local").levels_never_climb = never;
        // A climb is a level above the one the element had, counted in the
        // base step now (the base step may halve or double at a cycle's end:
        // a level's number then moves by one, its step does not; an element
        // at level 0 when the base step doubles steps with the new base
        // step, which is not a climb).
        let state = |s: &near_field::solver::Solver| -> (Vec<u8>, f64) {
            let mr = s.local.as_ref().expect("local");
            (mr.elem_level.clone(), mr.dt0)
        };
        let (mut before, mut dt0) = state(&s);
        let (mut up, mut down) = (0, 0);
        while s.time < 5.0e-4 {
            s.step().expect("stable");
            let (now, dt0_now) = state(&s);
            let shift = (dt0 / dt0_now).log2().round() as i64;
            for (a, b) in before.iter().zip(&now) {
                let kept = (*a as i64 + shift).max(0);
                up += usize::from((*b as i64) > kept);
                down += usize::from((*b as i64) < kept);
            }
            (before, dt0) = (now, dt0_now);
        }
        (up, down)
    };
    let (up, down) = climbs_and_drops(false);
    println!("default: {up} climbs, {down} drops");
    assert!(
        up > 0,
        "no element climbed by default: the check below could not fail"
    );
    let (up, down) = climbs_and_drops(true);
    println!("levels_never_climb: {up} climbs, {down} drops");
    assert_eq!(
        up, 0,
        "{up} element levels rose with time.levels_never_climb"
    );
    assert!(
        down > 0,
        "no element dropped: the case did not exercise the levels"
    );
}
