//! Verification of the two optional target effects, intrinsic attenuation
//! (`target.inverse_q`, `material/attenuation.rs`) and depth-dependent
//! stiffness (`target.depth_stiffness_exponent`, `model.rs`).
//!
//! 1. Attenuation against the analytic decay of a plane wave. A laterally
//!    confined linear elastic continuum column (`common::column`: rollers on
//!    every node, 1-D strain), 1 m of 5 mm cubes, its top driven by a smooth
//!    compressive velocity pulse `-V0 sin^2(pi t / T)`, T = 1 ms (acceleration
//!    spectrum peaking near 1 kHz, inside the default band), recorded at
//!    10 cm and 50 cm depth. The same run is made with `inverse_q = 0` and
//!    `0.05`. The ratio of the amplitude spectra (attenuated / elastic) at
//!    the far station over that at the near one removes the source, the
//!    mesh's dispersion and the station response, and must be
//!    `exp(-pi f dt_travel / Q)` with `dt_travel` the difference of the
//!    arrival (peak) times (reference: the plane-wave solution of a
//!    constant-Q medium, e.g. Aki and Richards, Quantitative Seismology,
//!    2002, section 5.5). Measured: the ratio at the spectral peak and the
//!    1/Q of a spectral-ratio fit over 0.3-1.5 kHz (printed, and written to
//!    `target/verify/verify_attenuation.json`), each against the fitted
//!    model's own 1/Q at that frequency. Tolerance 15 % on the exponent
//!    (1/Q): the arrival-time pick on a pulse that the attenuation
//!    broadens and slows (it arrives 8 % later than the elastic one) moves
//!    `dt_travel` by a few percent, and the finite windows and the lattice
//!    dispersion (20-100 elements per wavelength over 0.3-1.5 kHz) add a
//!    few more. A wrong formulation fails it: the low-loss weights would
//!    give up to 1.7 times the 1/Q, a missing 2 pi in tau or a wrong sign
//!    far more. Measured (1/Q = 0.05): at the dominant 800 Hz the ratio is
//!    0.723 against 0.726 (-0.4 %), the spectral-ratio fit gives 1/Q =
//!    0.0479 (-4.2 % of the requested, within the model's 5 % ripple), and
//!    the worst single frequency is 5.8 % off the model's 1/Q.
//! 2. With `inverse_q = 0` and the depth exponent 0 nothing is allocated and
//!    nothing changes: the keys written out at their defaults give bitwise
//!    the sensor traces and energies of a config without them (under local
//!    stepping), and the preload cache key is the one without the keys.
//! 3. Energy: a free elastic column set moving by an initial velocity pulse
//!    conserves the ledger with `inverse_q = 0.05` (measured drift 1.6e-5
//!    of the initial energy; 7.3e-5 without attenuation; 1.9e-1 when the
//!    stress power leaves out the memory at the step's start) while its
//!    kinetic energy after 6 ms is 43 % below the elastic run's; and a small
//!    discrete impact (paper material, local time stepping) with attenuation
//!    completes within the healthy 1e-2 (measured 7.9e-3; 5.0e-3 without).
//! 4. The gravity preload and attenuation: the preload relaxes without
//!    attenuation (bitwise the same relaxed state), the memory is armed on
//!    the relaxed stress, and the column stays at rest after it (largest
//!    kinetic energy over 2000 steps 1.8e-8 J with 1/Q = 0.1, 1.2e-8 J
//!    without); armed on a zero reference instead, the memory relaxes the
//!    lithostatic stress and the column sags (7.0e-5 J: the check can fail).
//! 5. Depth stiffness: every element's factor is `(1 + d / z_ref)^n` of its
//!    centroid depth, the P modulus and the dashpot impedances follow, and
//!    a pulse in the column reaches the deep station earlier, with the
//!    travel time between two stations `int dz / (c0 sqrt(f(z)))` within 3 %
//!    (n = 0.5, z_ref = 0.1 m, 20 -> 70 cm: measured 2.055 ms against
//!    2.029 ms, +1.3 %, the uniform column's +1.9 % being the lattice's
//!    dispersion; the ratio of the two against the formula's, -0.6 %).

mod common;

use common::*;
use near_field::config::{NearFieldConfig, Stepping, TargetMode, WallKind};
use near_field::preload_store::NoStore;
use near_field::run::{build_meshes, run, RunObserver};
use near_field::solver::Solver;
use std::f64::consts::PI;

struct Quiet;
impl RunObserver for Quiet {}

/// A recorded station: times (the half-step velocities' times) and mean v_z.
#[derive(Clone, Debug, Default)]
struct Trace {
    t: Vec<f64>,
    v: Vec<f64>,
}

impl Trace {
    /// |sum v e^{-2 pi i f t} dt| (the samples' own intervals).
    fn amplitude(&self, f: f64) -> f64 {
        let (mut re, mut im) = (0.0, 0.0);
        for k in 1..self.t.len() {
            let dt = self.t[k] - self.t[k - 1];
            let ph = 2.0 * PI * f * self.t[k];
            re += self.v[k] * ph.cos() * dt;
            im -= self.v[k] * ph.sin() * dt;
        }
        (re * re + im * im).sqrt()
    }

    /// Time of the largest downward velocity (the incident pulse; a rigid
    /// bottom's reflection moves up), parabolic interpolation around the
    /// sample.
    fn peak_time(&self) -> f64 {
        let (k, _) =
            self.v
                .iter()
                .enumerate()
                .fold((0, 0.0f64), |a, (i, &x)| if -x > a.1 { (i, -x) } else { a });
        if k == 0 || k + 1 >= self.v.len() {
            return self.t[k];
        }
        let (y0, y1, y2) = (-self.v[k - 1], -self.v[k], -self.v[k + 1]);
        let d = y0 - 2.0 * y1 + y2;
        let s = if d != 0.0 { 0.5 * (y0 - y2) / d } else { 0.0 };
        let h = if s >= 0.0 {
            self.t[k + 1] - self.t[k]
        } else {
            self.t[k] - self.t[k - 1]
        };
        self.t[k] + s * h
    }

    fn peak(&self) -> f64 {
        self.v.iter().fold(0.0f64, |a, &x| a.max(x.abs()))
    }
}

/// Drive the column's top with `-v0 sin^2(pi t / pulse)` and record the mean
/// v_z at the depths `stations` until `t_end`.
fn driven_column(
    cfg: &NearFieldConfig,
    a: f64,
    n_layers: usize,
    v0: f64,
    pulse: f64,
    stations: &[f64],
    t_end: f64,
) -> (Solver, Vec<Trace>) {
    let mesh = column(a, n_layers, TargetMode::Continuum);
    let mut s = solver(cfg, &mesh, &no_impactor(), [0.0; 3]);
    let at = |s: &Solver, z: f64| -> Vec<usize> {
        (0..s.model.n_target_nodes)
            .filter(|&k| (s.model.nodes.x0[k][2] - z).abs() < 1e-9)
            .collect()
    };
    let top = at(&s, 0.0);
    let st: Vec<Vec<usize>> = stations.iter().map(|&z| at(&s, z)).collect();
    assert!(st.iter().all(|n| !n.is_empty()), "stations on node layers");
    let mut traces = vec![Trace::default(); stations.len()];
    while s.time < t_end {
        // The top's velocity over the coming step, at its middle.
        let tm = s.time + 0.5 * s.dt;
        let vt = if tm < pulse {
            -v0 * (PI * tm / pulse).sin().powi(2)
        } else {
            0.0
        };
        for &k in &top {
            s.model.nodes.v[k] = [0.0, 0.0, vt];
        }
        s.step().expect("stable run");
        let t = s.time - 0.5 * s.dt_prev;
        for (tr, nodes) in traces.iter_mut().zip(&st) {
            let v = nodes.iter().map(|&k| s.model.nodes.v[k][2]).sum::<f64>() / nodes.len() as f64;
            tr.t.push(t);
            tr.v.push(v);
        }
    }
    (s, traces)
}

/// Item 1.
#[test]
fn attenuation_matches_the_plane_wave_decay() {
    let (a, n) = (0.005, 200);
    let (z_near, z_far) = (-0.1, -0.5);
    let pulse = 1.0e-3;
    let inverse_q = 0.05;
    let mut cfg = column_config(TargetMode::Continuum, a, n, true);
    cfg.time.stepping = Stepping::Global;
    let c0 = p_wave_speed(&cfg);
    // Until the pulse and its attenuated tail have passed the far station,
    // before the bottom's reflection (at (2 L + z_far) / c) comes back.
    let t_end = (-z_far) / c0 + pulse + 2.0e-3;
    assert!(t_end < (2.0 * n as f64 * a + z_far) / c0);
    let mut runs = Vec::new();
    for q in [0.0, inverse_q] {
        cfg.target.inverse_q = q;
        cfg.validate().expect("valid");
        let (s, tr) = driven_column(&cfg, a, n, 1.0e-3, pulse, &[z_near, z_far], t_end);
        assert_eq!(s.model.elems.memory.is_empty(), q == 0.0);
        runs.push((s, tr));
    }
    let att = cfg.target.attenuation().expect("attenuation model");
    let (el, at) = (&runs[0].1, &runs[1].1);
    // (The steps differ slightly between the runs: the stable step follows
    // the current shape; the spectra use each record's own sample times.)
    let dt_travel = at[1].peak_time() - at[0].peak_time();
    let dt_elastic = el[1].peak_time() - el[0].peak_time();
    println!(
        "travel time {:.4e} s attenuated, {:.4e} s elastic ({:.4e} s at c = {c0:.2} m/s); peaks near {:.3e}/{:.3e}, far {:.3e}/{:.3e} m/s",
        dt_travel,
        dt_elastic,
        (z_near - z_far) / c0,
        at[0].peak(),
        el[0].peak(),
        at[1].peak(),
        el[1].peak()
    );
    // Spectral ratio over 0.3-1.5 kHz.
    let ratio = |f: f64| -> f64 {
        (at[1].amplitude(f) / el[1].amplitude(f)) / (at[0].amplitude(f) / el[0].amplitude(f))
    };
    let (mut sxy, mut sxx) = (0.0, 0.0);
    let mut rows = Vec::new();
    let mut worst = 0.0f64;
    for k in 0..=12 {
        let f = 300.0 + 100.0 * k as f64;
        let r = ratio(f);
        let qf = att.inverse_q_at(2.0 * PI * f);
        let expected = (-PI * f * dt_travel * qf).exp();
        let measured_q = -r.ln() / (PI * f * dt_travel);
        worst = worst.max((measured_q - qf).abs() / qf);
        println!(
            "f = {f:>6.0} Hz: ratio {r:.4}, expected exp(-pi f dt / Q) = {expected:.4}; 1/Q measured {measured_q:.4}, model {qf:.4}"
        );
        rows.push(serde_json::json!({"f": f, "ratio": r, "expected": expected, "inverse_q": measured_q, "model_inverse_q": qf}));
        let x = PI * f * dt_travel;
        sxy += x * (-r.ln());
        sxx += x * x;
    }
    let q_fit = sxy / sxx;
    // The acceleration spectrum's peak (the "dominant frequency").
    let f_dom = (1..=40)
        .map(|k| 100.0 * k as f64)
        .fold((0.0, 0.0), |b, f| {
            let amp = f * el[0].amplitude(f);
            if amp > b.1 {
                (f, amp)
            } else {
                b
            }
        })
        .0;
    let r_dom = ratio(f_dom);
    let e_dom = (-PI * f_dom * dt_travel * att.inverse_q_at(2.0 * PI * f_dom)).exp();
    println!(
        "dominant frequency {f_dom} Hz: ratio {r_dom:.4} against {e_dom:.4} ({:+.2} %); spectral-ratio fit 1/Q = {q_fit:.4} (requested {inverse_q}, {:+.2} %); worst 1/Q over the band {:.2} %",
        100.0 * (r_dom / e_dom - 1.0),
        100.0 * (q_fit / inverse_q - 1.0),
        100.0 * worst
    );
    report_json(
        "verify_attenuation",
        &serde_json::json!({"inverse_q": inverse_q, "fit_inverse_q": q_fit, "dt_travel": dt_travel,
            "f_dominant": f_dom, "ratio_dominant": r_dom, "expected_dominant": e_dom, "spectra": rows}),
    );
    assert!(
        ((-r_dom.ln()) / (-e_dom.ln()) - 1.0).abs() < 0.15,
        "decay at {f_dom} Hz: ratio {r_dom} against {e_dom}"
    );
    assert!(
        (q_fit / inverse_q - 1.0).abs() < 0.15,
        "spectral-ratio 1/Q {q_fit} against {inverse_q}"
    );
    // The attenuated wave is slower (constant-Q dispersion), not faster.
    assert!(dt_travel > dt_elastic);
}

/// A small discrete impact run through `run::run` (local stepping): a 30
/// degree sector of 0.15 m graded 12 -> 30 mm, the quick config's paper
/// material and rigid bead, no gravity, sensors at 6 and 10 cm.
fn small_impact(cfg: &mut NearFieldConfig) {
    cfg.mesh.radius = 0.15;
    cfg.mesh.depth = 0.15;
    cfg.mesh.h_min = 0.012;
    cfg.mesh.h_max = 0.03;
    cfg.time.end = 6.0e-4;
    cfg.time.stepping = Stepping::Local;
    cfg.gravity.enabled = false;
    cfg.output.snapshots.clear();
    cfg.coupling.radii = vec![0.08];
    cfg.sensors
        .retain(|s| s.name == "V05" || s.name == "V10" || s.name == "H10");
}

fn bits(v: &[[f64; 3]]) -> Vec<[u64; 3]> {
    v.iter().map(|a| a.map(f64::to_bits)).collect()
}

/// Item 2.
#[test]
fn defaults_change_nothing() {
    let text = std::fs::read_to_string(QUICK_TOML).expect("quick.toml");
    assert!(!text.contains("inverse_q") && !text.contains("depth_stiffness"));
    let explicit = text.replacen(
        "[target]\n",
        "[target]\ninverse_q = 0.0\nattenuation_band = [300.0, 30000.0]\nattenuation_mechanisms = 3\ndepth_stiffness_exponent = 0.0\ndepth_stiffness_reference = 0.1\n",
        1,
    );
    let mut plain: NearFieldConfig = toml::from_str(&text).expect("parse");
    let mut with_keys: NearFieldConfig = toml::from_str(&explicit).expect("parse with keys");
    assert_eq!(plain, with_keys, "the keys at their defaults");
    small_impact(&mut plain);
    small_impact(&mut with_keys);
    // The preload's cache key is the one without the keys, and attenuation
    // never enters it; the depth stiffness does.
    use near_field::gravity_preload::preload_hash;
    let h0 = preload_hash(&plain);
    let mut c = plain.clone();
    c.target.inverse_q = 0.1;
    c.target.attenuation_mechanisms = 5;
    assert_eq!(preload_hash(&c), h0, "attenuation acts after the preload");
    c.target.depth_stiffness_reference = 0.3;
    assert_eq!(preload_hash(&c), h0, "z_ref does nothing at n = 0");
    c.target.depth_stiffness_exponent = 1.0 / 3.0;
    assert_ne!(preload_hash(&c), h0, "depth stiffness changes the preload");
    let meshes = build_meshes(&plain, std::path::Path::new(".")).expect("meshes");
    let a = run(&plain, &meshes, &mut NoStore, &mut Quiet).expect("run");
    let b = run(&with_keys, &meshes, &mut NoStore, &mut Quiet).expect("run");
    assert!(a.complete && b.complete);
    let e = &b.solver.model.elems;
    assert!(
        e.memory.is_empty() && e.stress_ref.is_empty(),
        "nothing allocated"
    );
    assert!(e.stiffness_scale.iter().all(|&f| f == 1.0));
    assert!(b.solver.model.mat.attenuation.is_none());
    for (x, y) in a.sensors.iter().zip(&b.sensors) {
        assert_eq!(bits(&x.vel), bits(&y.vel), "{} velocity", x.name);
        assert_eq!(bits(&x.acc), bits(&y.acc), "{} acceleration", x.name);
        assert_eq!(bits(&x.disp), bits(&y.disp), "{} displacement", x.name);
    }
    assert_eq!(a.energy.values, b.energy.values, "energies");
    println!(
        "defaults: {} sensors over {} samples bitwise equal, {} steps, {} elements",
        a.sensors.len(),
        a.sensors[0].vel.len(),
        a.stats.steps,
        a.stats.n_elements
    );
}

/// Item 3, first part: the energy ledger of a free linear column, set
/// moving by an initial velocity pulse (no driven boundary, rigid bottom,
/// rollers: no work from outside), is conserved with attenuation as without
/// it, while the attenuation takes energy out of the waves. Reference:
/// exact conservation of `EnergyLedger::total` (the dissipated energy is
/// part of `internal`); tolerance 1e-3 of the initial energy, the elastic
/// run's own level (the scheme's O(dt^2) shadow-energy oscillation). If
/// the stress power did not use the stress the nodes see at both ends of
/// the step, the ledger would miss part of the dissipation.
#[test]
fn attenuated_column_conserves_the_energy_ledger() {
    let (a, n) = (0.005, 200);
    let mut cfg = column_config(TargetMode::Continuum, a, n, true);
    cfg.time.stepping = Stepping::Global;
    let mesh = column(a, n, TargetMode::Continuum);
    let (z0, w, v0) = (-0.6, 0.16, 1.0e-3);
    let t_end = 6.0e-3;
    let mut rows = Vec::new();
    let mut ke_end = Vec::new();
    for q in [0.0, 0.05] {
        cfg.target.inverse_q = q;
        let mut s = solver_with(&cfg, &mesh, &no_impactor(), [0.0; 3], |m| {
            for k in 0..m.n_target_nodes {
                let z = m.nodes.x0[k][2];
                if z > z0 && z < z0 + w {
                    m.nodes.v[k] = [0.0, 0.0, -v0 * (PI * (z - z0) / w).sin().powi(2)];
                }
            }
        });
        let e0 = s.energy.total();
        let mut worst = 0.0f64;
        while s.time < t_end {
            s.step().expect("stable run");
            worst = worst.max((s.energy.total() - e0).abs() / e0);
        }
        println!(
            "free column, 1/Q = {q}: E0 = {e0:.4e} J, worst |total - E0| / E0 = {worst:.2e}, KE at {t_end:e} s = {:.4e} J, internal work {:.4e} J, {} steps",
            s.energy.kinetic, s.energy.internal, s.step
        );
        rows.push(
            serde_json::json!({"inverse_q": q, "e0": e0, "worst_rel_drift": worst,
            "ke_end": s.energy.kinetic, "internal": s.energy.internal}),
        );
        assert!(worst < 1e-3, "1/Q = {q}: energy drift {worst:.3e} of E0");
        ke_end.push(s.energy.kinetic);
    }
    report_json(
        "verify_attenuation_energy",
        &serde_json::json!({ "runs": rows }),
    );
    assert!(
        ke_end[1] < 0.9 * ke_end[0],
        "the attenuation took no energy out of the waves: KE {ke_end:?}"
    );
}

/// Item 3, second part: the paper material's impact under local time
/// stepping (each element with its own step in the memory update) with
/// attenuation completes with the energy error of a healthy run (< 1e-2).
/// The impact is too nonlinear on this coarse mesh (the bead drills down
/// the axis through the 5 and 10 cm sensors) for a quantitative check of
/// the decay; that is item 1's job.
#[test]
fn attenuated_impact_keeps_the_energy_balance() {
    let mut cfg = base_config();
    small_impact(&mut cfg);
    cfg.time.end = 1.0e-3;
    let meshes = build_meshes(&cfg, std::path::Path::new(".")).expect("meshes");
    let mut outs = Vec::new();
    for q in [0.0, 0.05] {
        cfg.target.inverse_q = q;
        cfg.validate().expect("valid");
        let out = run(&cfg, &meshes, &mut NoStore, &mut Quiet).expect("run");
        let last = out.energy.values.last().copied().unwrap_or_default();
        println!(
            "1/Q = {q}: complete {}, {} cycles, max energy error {:.2e}, internal work {:.4e} J, kinetic {:.4e} J",
            out.complete, out.stats.steps, out.stats.max_energy_error, last.internal, last.kinetic
        );
        assert!(out.complete, "{:?}", out.blow_up);
        assert!(
            out.stats.max_energy_error < 1e-2,
            "1/Q = {q}: energy error {}",
            out.stats.max_energy_error
        );
        outs.push(out);
    }
    let peak = |s: &near_field::sensors::SensorSeries| {
        s.vel.iter().map(|v| v[2].abs()).fold(0.0, f64::max)
    };
    for (a, b) in outs[0].sensors.iter().zip(&outs[1].sensors) {
        println!(
            "sensor {}: peak |v_z| {:.4e} m/s elastic, {:.4e} m/s attenuated",
            a.name,
            peak(a),
            peak(b)
        );
    }
}

/// Item 4.
#[test]
fn preloaded_column_stays_at_rest_with_attenuation() {
    let (a, n) = (0.05, 10);
    let run_case = |q: f64, wrong_reference: bool| -> (Vec<[f64; 3]>, f64) {
        let mut cfg = column_config(TargetMode::Continuum, a, n, false);
        cfg.gravity.enabled = true;
        cfg.gravity.relax_max_steps = 5000;
        cfg.target.inverse_q = q;
        let g = cfg.gravity.g;
        let mesh = column(a, n, TargetMode::Continuum);
        let mut s = solver(&cfg, &mesh, &no_impactor(), [0.0, 0.0, -g]);
        let mut states = near_field::preload_store::NoStore;
        near_field::gravity_preload::preload(&mut s, &cfg, &mut states, |_| {}).expect("preload");
        let relaxed = s.model.nodes.x.clone();
        s.launch_impactor(0.0, cfg.impactor.radius);
        let e = &s.model.elems;
        if q > 0.0 {
            assert_eq!(e.memory.len(), 3 * s.model.n_target_elems);
            for k in 0..s.model.n_target_elems {
                let p = e.pressure[k];
                assert_eq!(
                    e.stress_ref[k][2],
                    e.dev[k][2] - p,
                    "reference = relaxed stress"
                );
            }
        }
        if wrong_reference {
            for r in &mut s.model.elems.stress_ref {
                *r = [0.0; 6];
            }
        }
        let mut ke_max = 0.0f64;
        for _ in 0..2000 {
            s.step().expect("stable");
            ke_max = ke_max.max(s.energy.kinetic);
        }
        (relaxed, ke_max)
    };
    let (x0, ke0) = run_case(0.0, false);
    let (x1, ke1) = run_case(0.1, false);
    let (_, ke_wrong) = run_case(0.1, true);
    // The weight of the column over its height, for scale: the elastic
    // energy of the lithostatic state is ~ (rho g)^2 H^3 A / (6 M).
    println!(
        "preloaded column: max KE over 2000 steps after arming: {ke0:.3e} J without attenuation, {ke1:.3e} J with 1/Q = 0.1, {ke_wrong:.3e} J with a zero reference"
    );
    assert_eq!(
        bits(&x0),
        bits(&x1),
        "the preload does not see the attenuation"
    );
    // With attenuation the residual imbalance meets the softer relaxed
    // modulus (0.62 M_U at 1/Q = 0.1), hence somewhat more motion (measured
    // 1.5x); a wrong reference gives thousands of times more.
    assert!(
        ke1 <= 3.0 * ke0 + 1e-18,
        "the preloaded state moves: {ke1} vs {ke0}"
    );
    assert!(
        ke_wrong > 100.0 * ke1.max(1e-300),
        "the check is blind: {ke_wrong} vs {ke1}"
    );
}

/// Item 5.
#[test]
fn depth_stiffness_factors_and_earlier_deep_arrival() {
    let (a, n_layers) = (0.01, 100);
    let (exponent, z_ref) = (0.5, 0.1);
    let (z1, z2) = (-0.2, -0.7);
    let pulse = 0.5e-3;
    let mut cfg = column_config(TargetMode::Continuum, a, n_layers, true);
    cfg.time.stepping = Stepping::Global;
    let c0 = p_wave_speed(&cfg);
    let t_end = -z2 / c0 + 2.0 * pulse;
    let mut arrivals = Vec::new();
    for nexp in [0.0, exponent] {
        cfg.target.depth_stiffness_exponent = nexp;
        cfg.target.depth_stiffness_reference = z_ref;
        cfg.validate().expect("valid");
        let (s, tr) = driven_column(&cfg, a, n_layers, 1.0e-3, pulse, &[z1, z2], t_end);
        // Every element's factor from its reference centroid.
        let t = &cfg.target;
        let m_el = t.k_el + 4.0 / 3.0 * t.shear_modulus;
        let mut worst = 0.0f64;
        for e in 0..s.model.n_target_elems {
            let d = (-ref_centroid(&s, e)[2]).max(0.0);
            let f = (1.0 + d / z_ref).powf(nexp);
            let got = s.model.elems.stiffness_scale[e];
            worst = worst.max((got - f).abs() / f);
            if nexp == 0.0 {
                assert_eq!(got, 1.0);
            }
        }
        assert!(worst < 1e-14, "factor off by {worst}");
        // The P modulus of the (elastic) elements follows.
        for e in 0..s.model.n_target_elems {
            let want = m_el * s.model.elems.stiffness_scale[e];
            assert!((s.model.elems.p_modulus[e] - want).abs() < 1e-9 * want);
        }
        arrivals.push((tr[0].peak_time(), tr[1].peak_time()));
    }
    // The dashpots' impedances use the local speed.
    let mut c = cfg.clone();
    c.boundary.walls = WallKind::Absorbing;
    let m = near_field::model::Model::build(
        &c,
        &column(a, n_layers, TargetMode::Continuum),
        &no_impactor(),
    );
    assert!(!m.dashpots.is_empty());
    let f_bottom = c.target.depth_stiffness_factor(1.0 - a / 4.0);
    for dp in &m.dashpots {
        let ratio = dp.zp / (c.target.density * c0);
        assert!(
            (ratio / f_bottom.sqrt() - 1.0).abs() < 0.01,
            "impedance ratio {ratio}, sqrt(f) {}",
            f_bottom.sqrt()
        );
    }
    // Travel time z1 -> z2 in c(z) = c0 (1 + d / z_ref)^(n/2).
    let u = |d: f64| 1.0 + d / z_ref;
    let p = 1.0 - 0.5 * exponent;
    let expected = z_ref / c0 * (u(-z2).powf(p) - u(-z1).powf(p)) / p;
    let uniform = (z1 - z2) / c0;
    let (dt0, dt1) = (arrivals[0].1 - arrivals[0].0, arrivals[1].1 - arrivals[1].0);
    println!(
        "depth stiffness n = {exponent}, z_ref = {z_ref} m: deep arrival {:.4e} s (uniform {:.4e} s); travel {:.4e} s between {} and {} m, expected {expected:.4e} s ({:+.2} %); uniform travel {dt0:.4e} s, expected {uniform:.4e} s ({:+.2} %)",
        arrivals[1].1,
        arrivals[0].1,
        dt1,
        z1,
        z2,
        100.0 * (dt1 / expected - 1.0),
        100.0 * (dt0 / uniform - 1.0)
    );
    report_json(
        "verify_depth_stiffness",
        &serde_json::json!({"exponent": exponent, "z_ref": z_ref, "travel": dt1, "expected": expected,
            "travel_uniform": dt0, "expected_uniform": uniform,
            "deep_arrival": arrivals[1].1, "deep_arrival_uniform": arrivals[0].1}),
    );
    assert!(arrivals[1].1 < arrivals[0].1, "deep arrival not earlier");
    // 3 %: the front's lattice dispersion (8 elements per wavelength of the
    // 0.5 ms pulse) slows both by ~2 %; in the ratio it cancels (measured
    // -0.6 %).
    assert!((dt1 / expected - 1.0).abs() < 0.03);
    assert!((dt0 / uniform - 1.0).abs() < 0.03);
    let ratio = (dt1 / dt0) / (expected / uniform);
    println!("travel-time ratio stiffened / uniform against the formula: {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.02);
}
