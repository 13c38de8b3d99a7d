//! Verification: the default model's bead stops where Poncelet's law puts
//! it, short of the axis sensors from 10 cm down, so that they see a wave
//! and not the bead.
//!
//! The case: the tank case (`examples/avgr_pumice/cosim.toml`, gravity
//! preloaded, the relaxed state kept nowhere), run to its 5 ms. The embedded
//! default (`examples/source/cosim.toml`) is the same impact in a larger
//! domain (1 m, absorbing walls, elastic beyond 0.4 m); there the bead's
//! largest depth is 5.79 cm and it rests at 5.26 cm at 0.1 s (a 0.1 s run,
//! not asserted here; on the bead's tetrahedra with elastic debris it went
//! 6.61 cm deep and left the crater at 1.35 m/s). Before
//! the default took the bead contact of the studies, its bead tunnelled: it
//! was still moving at 6.8 m/s after 5 ms and the 15 cm sensor recorded
//! -5.6 m/s.
//!
//! Reference: Poncelet's penetration law, `m v dv/dx = -A (C_d rho v^2 / 2 +
//! R)`, integrated from `v0` to rest:
//! `x = m / (C_d rho A) ln(1 + C_d rho v0^2 / (2 R))`, with the bead's mass
//! `m` = 0.29 g and cross-section `A = pi a^2` (a = 3.15 mm), the sand's
//! bulk density `rho` = 880 kg/m^3 and `v0` = 980 m/s (the experiment). The
//! constants are not measured for this sand, so the comparison takes a
//! range: the drag coefficient `C_d` from 1 (a sphere's Newtonian drag) to 2
//! (the momentum flux `rho v^2` of the swept sand stopped on the bead's
//! cross-section, as a porous target does), and the static resistance `R`
//! from 1 MPa (the model's own saturated strength is 1.5 MPa) to 10 MPa (a
//! cohesionless sand's bearing resistance is several times its strength).
//! That gives 2.4 cm (C_d 2, R 10 MPa) to 6.4 cm (C_d 1, R 1 MPa), computed
//! in the test.
//!
//! What is asserted: the bead has stopped (below 2 % of its launch speed),
//! never came within two bead radii of the 10 cm sensor, and its largest
//! depth lies in Poncelet's range. Measured: 5.82 cm at 5 ms, moving at
//! 0.24 m/s (6.25 cm, -3.3 m/s on the bead's tetrahedra with elastic
//! debris); the depth is not converged in the element size (with the mesh
//! growth 0.15 instead of 0.25, 7.6 cm; with 0.1, 9.8 cm; the same 3 mm at
//! the impact), which the README says.

mod common;

use common::*;
use near_field::config::NearFieldConfig;
use near_field::preload_store::NoStore;
use near_field::run::{build_meshes, run, RunObserver};

struct Quiet;
impl RunObserver for Quiet {}

/// Poncelet's depth (m) for drag coefficient `cd` and resistance `r` (Pa).
fn poncelet_depth(m: f64, a: f64, rho: f64, v0: f64, cd: f64, r: f64) -> f64 {
    let area = std::f64::consts::PI * a * a;
    m / (cd * rho * area) * (1.0 + cd * rho * v0 * v0 / (2.0 * r)).ln()
}

fn the_default() -> NearFieldConfig {
    let mut cfg = example_config("avgr_pumice");
    cfg.output.snapshots.clear();
    cfg.validate().expect("valid config");
    cfg
}

#[test]
fn the_default_bead_stops_within_poncelets_range() {
    let cfg = the_default();
    let imp = &cfg.impactor;
    let a = imp.radius;
    let m = imp.density * 4.0 / 3.0 * std::f64::consts::PI * a.powi(3);
    let (rho, v0) = (cfg.target.density, imp.velocity);
    let shallow = poncelet_depth(m, a, rho, v0, 2.0, 10.0e6);
    let deep = poncelet_depth(m, a, rho, v0, 1.0, 1.0e6);
    let meshes = build_meshes(&cfg, std::path::Path::new(".")).expect("meshes");
    let out = run(&cfg, &meshes, &mut NoStore, &mut Quiet).expect("run");
    assert!(out.complete, "run did not complete: {:?}", out.blow_up);
    let o = &out.stats.outcome;
    println!(
        "bead mass {m:.3e} kg; Poncelet {:.2}-{:.2} cm; {o}",
        100.0 * shallow,
        100.0 * deep
    );
    for s in &out.sensors {
        let peak = s.vel.iter().map(|v| v[2].abs()).fold(0.0, f64::max);
        println!("{}: peak |v_z| {peak:.3e} m/s", s.name);
    }
    assert!(
        o.bead_velocity.abs() < 0.02 * v0,
        "the bead still moves at {:.2} m/s after {} s",
        o.bead_velocity,
        cfg.time.end
    );
    assert!(
        o.bead_depth_max >= shallow && o.bead_depth_max <= deep,
        "the bead went {:.2} cm deep, outside Poncelet's {:.2}-{:.2} cm",
        100.0 * o.bead_depth_max,
        100.0 * shallow,
        100.0 * deep
    );
    // The sensors from 10 cm down: the bead never comes within two of its
    // radii of them, so what they record is the wave.
    assert!(
        o.bead_depth_max < 0.10 - 2.0 * a,
        "the bead reached {:.2} cm, within two radii of the 10 cm sensor",
        100.0 * o.bead_depth_max
    );
}
