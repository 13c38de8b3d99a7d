//! Absorbing walls: Lysmer-Kuhlemeyer dashpots (traction -rho c_p v_n on the
//! bottom) absorb a normally incident P wave exactly in 1-D (Lysmer and
//! Kuhlemeyer 1969: the dashpot has the impedance of the half-space below).
//! A smooth velocity pulse (sin^2, duration 0.2 L/c) sent down a laterally
//! confined elastic continuum
//! column is recorded at mid-depth on its way down and after its reflection
//! from the bottom. A rigid bottom reflects it whole (velocity reflection
//! coefficient -1); the dashpot bottom must return less than 5 % of it (the
//! rest is the discrete column's dispersion tail and the dashpot's
//! lumped-node approximation). Measured: rigid 0.876 (the peak at
//! mid-depth is lowered by the lattice's dispersion over the longer path),
//! dashpot 0.021.

mod common;

use common::*;
use near_field::config::{TargetMode, WallKind};

const LENGTH: f64 = 1.0;
const V0: f64 = 1e-3;

/// Peak |v_z| at mid-depth for the incident and the reflected pulse.
fn incident_and_reflected(walls: WallKind) -> (f64, f64) {
    let n = 40;
    let a = LENGTH / n as f64;
    let mut cfg = column_config(TargetMode::Continuum, a, n, true);
    cfg.boundary.walls = walls;
    let mesh = column(a, n, TargetMode::Continuum);
    let c = p_wave_speed(&cfg);
    let pulse = 0.2 * LENGTH / c;
    let mut s = solver_with(&cfg, &mesh, &no_impactor(), [0.0; 3], |m| {
        for k in 0..m.n_target_nodes {
            if m.nodes.x0[k][2].abs() < 1e-9 {
                m.nodes.inertia[k] = 1e30 * m.nodes.mass[k];
                m.nodes.v[k] = [0.0, 0.0, -V0];
            }
        }
    });
    let top: Vec<usize> = (0..s.model.n_target_nodes)
        .filter(|&k| s.model.nodes.x0[k][2].abs() < 1e-9)
        .collect();
    let mid: Vec<usize> = (0..s.model.n_target_nodes)
        .filter(|&k| (s.model.nodes.x0[k][2] + 0.5 * LENGTH).abs() < 1e-9)
        .collect();
    assert!(!mid.is_empty());
    if walls == WallKind::Absorbing {
        assert!(
            !s.model.dashpots.is_empty(),
            "the bottom must carry dashpots"
        );
    }
    let (mut inc, mut refl) = (0.0f64, 0.0f64);
    let t_mid = 0.5 * LENGTH / c;
    while s.time < 2.2 * LENGTH / c {
        // Prescribed top velocity: -V0 sin^2(pi t / T) for t < T, then 0.
        let vt = if s.time < pulse {
            -V0 * (std::f64::consts::PI * s.time / pulse).sin().powi(2)
        } else {
            0.0
        };
        for &k in &top {
            s.model.nodes.v[k] = [0.0, 0.0, vt];
        }
        s.step().expect("stable run");
        let v = mid.iter().map(|&k| s.model.nodes.v[k][2]).sum::<f64>() / mid.len() as f64;
        // Incident pulse passes mid-depth around 0.5 L/c, the reflection
        // around 1.5 L/c; the windows are one transit apart.
        if s.time < t_mid + 0.5 * LENGTH / c {
            inc = inc.max(v.abs());
        } else {
            refl = refl.max(v.abs());
        }
    }
    (inc, refl)
}

#[test]
fn dashpot_bottom_absorbs_a_normal_p_wave() {
    let (inc_r, refl_r) = incident_and_reflected(WallKind::Rigid);
    let (inc_a, refl_a) = incident_and_reflected(WallKind::Absorbing);
    let r_rigid = refl_r / inc_r;
    let r_abs = refl_a / inc_a;
    println!("rigid bottom: reflected/incident = {r_rigid:.4}; dashpot bottom: {r_abs:.4}");
    report_json(
        "verify_absorbing",
        &serde_json::json!({"reflection_rigid": r_rigid, "reflection_absorbing": r_abs}),
    );
    assert!(
        r_rigid > 0.8,
        "a rigid bottom reflects the pulse: {r_rigid}"
    );
    assert!(
        r_abs < 0.05,
        "the dashpot bottom must absorb the pulse: {r_abs}"
    );
}

/// Absorbing walls under gravity: a dashpot carries no static load, so the
/// walls are held rigid for the preload and released at launch with their
/// static reaction kept as a constant force. The relaxed column must then
/// stay at rest: after release its largest speed over two P transits stays
/// at the relaxed state's residual, far below the `g t` (about 0.12 m/s
/// after 12 ms) it would sink at through unheld dashpots, and the bottom's
/// dashpots act.
#[test]
fn absorbing_walls_hold_the_preloaded_heap() {
    let a = 0.05;
    let n = 20;
    let mut cfg = column_config(TargetMode::Continuum, a, n, true);
    cfg.boundary.walls = WallKind::Absorbing;
    cfg.gravity.enabled = true;
    cfg.gravity.relax_max_steps = 20000;
    let mesh = column(a, n, TargetMode::Continuum);
    let g = cfg.gravity.g;
    let mut s = solver(&cfg, &mesh, &no_impactor(), [0.0, 0.0, -g]);
    assert!(s.model.dashpots.is_empty(), "held walls: no dashpots yet");
    let info = near_field::gravity_preload::preload(
        &mut s,
        &cfg,
        &mut near_field::preload_store::NoStore,
        |_| {},
    )
    .expect("preload");
    assert!(info.converged, "{info:?}");
    let residual = (0..s.model.n_target_nodes)
        .map(|k| near_field::tet_geometry::norm(s.model.nodes.v[k]))
        .fold(0.0, f64::max);
    s.launch_impactor(0.0, 0.0);
    assert!(!s.model.dashpots.is_empty(), "released: the dashpots act");
    let c = p_wave_speed(&cfg);
    let t_end = 2.0 * n as f64 * a / c;
    let mut vmax = 0.0f64;
    while s.time < t_end {
        s.step().unwrap();
        for k in 0..s.model.n_target_nodes {
            vmax = vmax.max(near_field::tet_geometry::norm(s.model.nodes.v[k]));
        }
    }
    let sink = g * t_end;
    eprintln!("residual after preload {residual:.3e} m/s, largest speed after release {vmax:.3e} m/s, unheld sinking speed {sink:.3e} m/s");
    assert!(vmax < 1e-3 * sink, "{vmax} vs {sink}");
}
