//! Verification: local time stepping keeps a prestressed heap at rest, and
//! puts no signal on a sensor before a wave can reach it.
//!
//! The case: the gravity study's base (`examples/paper_gravity/cosim.toml`,
//! the default example's model with its bead contact) cut to a 20 cm sector
//! (6 mm at the impact), gravity preloaded by the same relaxation for both
//! schemes, five sensors from 5 to 15 cm; the bead at rest for 5 ms, or
//! launched at 980 m/s for 0.6 ms. Each run is made with the global
//! step and with local stepping (the example's levels and 14 levels), side
//! by side on the same preload (the relaxation uses the global step; its
//! state is the same for every run of a case).
//!
//! Reference: a body at rest under a static prestress is a fixed point of
//! the exact dynamics and of the global central-difference step (every
//! force is integrated with the same weight, so a balanced node keeps zero
//! velocity). A local stepping scheme that integrates each force on a node
//! over the node's own intervals keeps it too, whatever the levels. Before
//! `range / 1000 m/s` no wave from the impact has reached a sensor (the
//! fastest front measured under the bead is about 1150 m/s at 15 cm,
//! `examples/paper_gravity/README.md`; the heap's P speed is 135 m/s), so
//! what a sensor records there is the scheme's own noise. The bound: local
//! stepping's |a - a(0)| there may not exceed the global step's by more than
//! 0.02 m/s^2 (a floor below which both are round-off and relaxation
//! residue: the preload's residual kinetic energy leaves a rattle of that
//! order, measured 1e-3-1e-2 m/s^2) and must be below 1 % of the sensor's
//! own peak wherever the global step's is.

mod common;

use common::*;
use near_field::config::{NearFieldConfig, SensorConfig, Stepping};
use near_field::preload_store::MemoryStore;
use near_field::run::{build_meshes, run, RunObserver};

struct Quiet;
impl RunObserver for Quiet {}

/// The gravity study's base on a 20 cm sector with five sensors.
fn small_case(max_level: usize, stepping: Stepping, speed: f64) -> NearFieldConfig {
    let mut cfg = example_config("paper_gravity");
    cfg.mesh.radius = 0.2;
    cfg.mesh.depth = 0.2;
    cfg.mesh.h_min = 0.006;
    cfg.mesh.h_max = 0.03;
    cfg.gravity.relax_max_steps = 20000;
    // At rest, 5 ms (nothing should ever move); launched, 0.6 ms (the
    // pre-arrival windows end by 0.2 ms).
    cfg.time.end = if speed == 0.0 { 5.0e-3 } else { 0.6e-3 };
    cfg.time.max_level = max_level;
    cfg.time.stepping = stepping;
    cfg.impactor.velocity = speed;
    if speed == 0.0 {
        // Nothing moves: the energy check relative to an initial energy of
        // zero would stop the run on round-off.
        cfg.time.energy_error_limit = 1e9;
    }
    cfg.output.snapshots.clear();
    cfg.coupling.radii.clear();
    cfg.sensors = [
        ("V05", [0.0, 0.0, -0.05]),
        ("V10", [0.0, 0.0, -0.10]),
        ("V15", [0.0, 0.0, -0.15]),
        ("H10", [0.0966, 0.0259, -0.03]),
        ("H15", [0.1449, 0.0388, -0.03]),
    ]
    .iter()
    .map(|(n, p)| SensorConfig {
        name: n.to_string(),
        position: *p,
    })
    .collect();
    cfg.validate().expect("valid config");
    cfg
}

/// Per sensor: (name, largest |a - a(0)| before range / 1000 m/s, peak |a|).
/// The bead at rest is not quite a source-free case: it was held still
/// through the relaxation and its weight then settles it (about 3 m/s^2 at
/// 5 cm over 5 ms, with either scheme), so it too is judged before its
/// signal can arrive.
fn pre_arrival(cfg: &NearFieldConfig, states: &mut MemoryStore) -> Vec<(String, f64, f64)> {
    let meshes = build_meshes(cfg, std::path::Path::new(".")).expect("meshes");
    let out = run(cfg, &meshes, states, &mut Quiet).expect("run");
    assert!(out.complete, "run did not complete: {:?}", out.blow_up);
    out.sensors
        .iter()
        .map(|s| {
            let r = (s.position[0].powi(2) + s.position[1].powi(2) + s.position[2].powi(2)).sqrt();
            let t_arr = r / 1000.0;
            let a0 = s.acc[0];
            let mut pre = 0.0f64;
            let mut peak = 0.0f64;
            for (t, a) in s.time.iter().zip(&s.acc) {
                let d = ((a[0] - a0[0]).powi(2) + (a[1] - a0[1]).powi(2) + (a[2] - a0[2]).powi(2))
                    .sqrt();
                if *t < t_arr {
                    pre = pre.max(d);
                }
                peak = peak.max(d);
            }
            (s.name.clone(), pre, peak)
        })
        .collect()
}

fn check(speed: f64, label: &str) {
    // One relaxation for the three runs: the same preload side by side.
    let mut states = MemoryStore::default();
    let global = pre_arrival(&small_case(8, Stepping::Global, speed), &mut states);
    for levels in [8usize, 14] {
        let local = pre_arrival(&small_case(levels, Stepping::Local, speed), &mut states);
        for (g, l) in global.iter().zip(&local) {
            println!(
                "{label}, {levels} levels, {}: before range/1000 m/s local {:.3e} global {:.3e} m/s^2; peak local {:.3e} global {:.3e}",
                g.0, l.1, g.1, l.2, g.2
            );
        }
        for (g, l) in global.iter().zip(&local) {
            assert!(
                l.1 <= g.1 + 0.02,
                "{label}, {levels} levels, {}: local stepping records {:.3e} m/s^2 before any wave, the global step {:.3e}",
                g.0,
                l.1,
                g.1
            );
            if g.1 < 0.01 * g.2 {
                assert!(
                    l.1 < 0.01 * l.2,
                    "{label}, {levels} levels, {}: pre-arrival {:.3e} m/s^2 is over 1 % of the peak {:.3e}",
                    g.0,
                    l.1,
                    l.2
                );
            }
        }
    }
}

#[test]
fn a_prestressed_heap_at_rest_stays_at_rest() {
    check(0.0, "bead at rest");
}

#[test]
fn no_signal_before_the_wave_under_prestress() {
    check(980.0, "bead launched");
}
