//! Verification, issue items 3 and 4: the plane P wave in a column.
//!
//! A vertical column of cubes (one cube in cross section, each split into six
//! Kuhn tets) with lateral rollers on every node, so the strain is
//! one-dimensional (PHYSICS.md section 2: the symmetry planes are rollers).
//! Its top face is driven down at a constant small speed `v0` (the top nodes
//! are given a huge inertia and the initial velocity `-v0`: a velocity-step
//! boundary condition), so a compressive step wave of particle velocity `v0`
//! runs down the column. The arrival time at a station is the time at which
//! the mean vertical velocity of the nodes at that depth crosses `-v0 / 2`;
//! the wave speed is the distance between two stations over the difference
//! of their arrival times (offsets common to both stations, such as the
//! half-step of the velocities and the rise of the front at the driven end,
//! cancel).
//!
//! Reference: the P-wave speed of a linear elastic solid in one-dimensional
//! strain, c = sqrt((K + 4/3 G) / rho) (e.g. Achenbach, Wave Propagation in
//! Elastic Solids, 1973, section 4.2); K = G = 10 MPa and rho = 880 kg/m^3
//! give c = 162.8 m/s (PHYSICS.md section 2 quotes 162 m/s).
//!
//! The material is made linear elastic (elastic limit at 40 % strain,
//! practically infinite strength, no bulk viscosity); the wave's strain is
//! v0 / c ~ 6e-5, so geometric nonlinearity is negligible. The EOS carries
//! no tension, which is why the wave is compressive.

mod common;

use common::*;
use near_field::config::TargetMode;
use near_field::solver::Solver;

/// Driving speed, m/s (strain v0 / c ~ 6e-5).
const V0: f64 = 0.01;
/// Column length, m.
const LENGTH: f64 = 1.0;

/// Result of one wave run.
#[derive(Debug, Clone, Copy)]
struct WaveRun {
    /// Measured speed, m/s.
    c: f64,
    /// Arrival times at the two stations, s.
    t1: f64,
    t2: f64,
    /// Steps taken.
    steps: u64,
}

/// Mass-weighted mean v_z of the nodes whose reference z is `z`.
fn station_velocity(s: &Solver, nodes: &[usize]) -> f64 {
    let m = &s.model.nodes;
    let (mut p, mut mass) = (0.0, 0.0);
    for &n in nodes {
        p += m.mass[n] * m.v[n][2];
        mass += m.mass[n];
    }
    p / mass
}

/// Run the driven column and measure the wave speed between the stations at
/// depths 0.2 L and 0.7 L.
fn wave_speed(mode: TargetMode, n_layers: usize, penalty: f64) -> WaveRun {
    let a = LENGTH / n_layers as f64;
    let mut cfg = column_config(mode, a, n_layers, true);
    cfg.contact.penalty_factor = penalty;
    wave_speed_of(&cfg, mode, n_layers)
}

/// [`wave_speed`] for a column of `n_layers` cubes with the material of `cfg`.
fn wave_speed_of(
    cfg: &near_field::config::NearFieldConfig,
    mode: TargetMode,
    n_layers: usize,
) -> WaveRun {
    front_speed(cfg, mode, n_layers, V0, 0.5 * V0)
}

/// The column driven at `v0` (m/s, downward); the front is where the mean
/// downward velocity at a station first reaches `level` (m/s).
fn front_speed(
    cfg: &near_field::config::NearFieldConfig,
    mode: TargetMode,
    n_layers: usize,
    v0: f64,
    level: f64,
) -> WaveRun {
    let a = LENGTH / n_layers as f64;
    let mesh = column(a, n_layers, mode);
    let mut s = solver_with(cfg, &mesh, &no_impactor(), [0.0; 3], |m| {
        for n in 0..m.n_target_nodes {
            if m.nodes.x0[n][2].abs() < 1e-9 {
                m.nodes.inertia[n] = 1e30 * m.nodes.mass[n];
                m.nodes.v[n] = [0.0, 0.0, -v0];
            }
        }
    });
    let k1 = (0.2 * n_layers as f64).round() as usize;
    let k2 = (0.7 * n_layers as f64).round() as usize;
    let z1 = -(k1 as f64) * a;
    let z2 = -(k2 as f64) * a;
    let at = |z: f64| -> Vec<usize> {
        (0..s.model.n_target_nodes)
            .filter(|&n| (s.model.nodes.x0[n][2] - z).abs() < 1e-9)
            .collect()
    };
    let (st1, st2) = (at(z1), at(z2));
    assert!(!st1.is_empty() && !st2.is_empty());
    let c_ref = p_wave_speed(cfg);
    let t_max = 3.0 * z2.abs() / c_ref;
    let mut arrival = [f64::NAN; 2];
    let mut prev = [(0.0f64, 0.0f64); 2];
    while s.time < t_max && arrival[1].is_nan() {
        s.step().expect("stable run");
        // Velocities are at the half step.
        let t = s.time - 0.5 * s.dt_prev;
        for (k, st) in [&st1, &st2].into_iter().enumerate() {
            let v = station_velocity(&s, st);
            if arrival[k].is_nan() && v <= -level {
                let (tp, vp) = prev[k];
                let f = (-level - vp) / (v - vp);
                arrival[k] = tp + f * (t - tp);
            }
            prev[k] = (t, v);
        }
    }
    assert!(
        arrival.iter().all(|t| t.is_finite()),
        "the wave did not reach both stations by t = {t_max} s"
    );
    WaveRun {
        c: (z1 - z2) / (arrival[1] - arrival[0]),
        t1: arrival[0],
        t2: arrival[1],
        steps: s.step,
    }
}

/// Item 3: continuum mode. The measured speed is within 2 % of
/// sqrt((K + 4/3 G) / rho) at every resolution, and the error falls as h is
/// refined. Tolerance: the front of a step wave on a lumped-mass mesh
/// disperses (its half-amplitude point lags the exact front by a distance
/// that grows like (h^2 t)^(1/3)), which biases the speed low by O((h/L)^(2/3));
/// with 20 to 80 cubes over the metre the expected bias is below 1 %.
#[test]
fn continuum_p_wave_speed_converges() {
    let c_ref = p_wave_speed(&base_config());
    let mut errors = Vec::new();
    let mut rows = Vec::new();
    for n in [20, 40, 80] {
        let r = wave_speed(TargetMode::Continuum, n, 2.3);
        let err = (r.c - c_ref) / c_ref;
        println!(
            "continuum h = {:.4} m: c = {:.3} m/s (reference {:.3}), error {:+.3} %, arrivals {:.4e} / {:.4e} s, {} steps",
            LENGTH / n as f64,
            r.c,
            c_ref,
            100.0 * err,
            r.t1,
            r.t2,
            r.steps
        );
        rows.push(serde_json::json!({
            "h": LENGTH / n as f64, "c": r.c, "c_ref": c_ref, "rel_error": err, "steps": r.steps
        }));
        errors.push(err.abs());
    }
    report_json(
        "verify_continuum_wave_speed",
        &serde_json::json!({ "runs": rows }),
    );
    for (k, e) in errors.iter().enumerate() {
        assert!(*e < 0.02, "resolution {k}: error {e} above 2 %");
    }
    for w in errors.windows(2) {
        assert!(w[1] < w[0], "error does not fall with h: {errors:?}");
    }
}

/// Item 4: discrete mode. The heap's effective wave speed against the
/// contact penalty factor, compared with the 1-D estimate
/// c sqrt(p / (1 + p)) documented in `contact/penalty.rs`. The test asserts
/// that the speed increases monotonically with p, stays below c, and at
/// p = 30 is within 5 % of c (the 1-D estimate gives 1.6 % below c there;
/// the rest of the margin is for the softer load path of the Kuhn tets, of
/// which only two per cube carry load across a horizontal face, and the
/// front dispersion of item 3). The curve is printed and written to
/// `target/verify/verify_discrete_wave_speed.json`.
#[test]
fn discrete_wave_speed_against_penalty() {
    let c_ref = p_wave_speed(&base_config());
    let n = 40;
    // Continuum at the same resolution: the reference for the discretisation.
    let cont = wave_speed(TargetMode::Continuum, n, 2.3);
    let mut rows = Vec::new();
    let mut speeds = Vec::new();
    for p in [1.0, 3.0, 5.5, 10.0, 30.0] {
        let r = wave_speed(TargetMode::Discrete, n, p);
        let est = c_ref * (p / (1.0 + p)).sqrt();
        // With k_n = p M / h_alt and the Kuhn tet's smallest altitude
        // h_alt = a / sqrt(2), springs in series with cubes of side a give
        // the same estimate with p replaced by sqrt(2) p.
        let est_kuhn = c_ref * (2f64.sqrt() * p / (1.0 + 2f64.sqrt() * p)).sqrt();
        println!(
            "discrete p = {p:>4}: c = {:.2} m/s = {:.4} c; 1-D estimate c sqrt(p/(1+p)) = {:.2} m/s ({:.4} c); with h = a/sqrt(2): {:.2} m/s; continuum at this h: {:.2} m/s; {} steps",
            r.c,
            r.c / c_ref,
            est,
            est / c_ref,
            est_kuhn,
            cont.c,
            r.steps
        );
        rows.push(serde_json::json!({
            "penalty_factor": p, "c": r.c, "c_over_c_continuum": r.c / c_ref,
            "estimate_1d": est, "estimate_1d_kuhn_altitude": est_kuhn, "steps": r.steps
        }));
        speeds.push(r.c);
    }
    report_json(
        "verify_discrete_wave_speed",
        &serde_json::json!({
            "c_continuum_analytic": c_ref,
            "c_continuum_same_mesh": cont.c,
            "h": LENGTH / n as f64,
            "curve": rows
        }),
    );
    for w in speeds.windows(2) {
        assert!(w[1] > w[0], "speed not increasing with penalty: {speeds:?}");
    }
    assert!(
        speeds.iter().all(|&c| c < 1.01 * c_ref),
        "heap faster than the continuum: {speeds:?}"
    );
    let last = *speeds.last().unwrap();
    assert!(
        (last - c_ref).abs() < 0.05 * c_ref,
        "p = 30: c = {last}, not within 5 % of {c_ref}"
    );
}

/// The studies' material (PHYSICS.md section 3: P_el 1 kPa, strength line
/// Y = 1.5 P from zero cohesion) carries the same weak wave (P ~ 700 Pa,
/// below P_el) with its shear stress capped: in one-dimensional strain the
/// elastic deviator would be q = 2 G eps = 2 P (K = G), above Y, so the
/// axial stress is P + (2/3) Y and the wave's modulus K + (2/3) min(1.5 K,
/// 2 G) = 2 K, not K + 4/3 G (the jump conditions of a steady front;
/// `src/study/hugoniot.rs` of the cosim crate computes the same). Reference:
/// c = sqrt(2 K / rho) = 150.8 m/s. The continuum column must give it within
/// 2 % (item 3's tolerance), and the heap (p = 5.5) must be slowed by the
/// same factor sqrt(2 K / (K + 4/3 G)) = 0.926 within 1 % of its elastic
/// speed: the cap acts inside each element, whatever the contact. This is
/// why the studies' elastic move-out on a resolved mesh tends to ~128 m/s,
/// not the 137.6 m/s of the calibration (which uses an elastic material).
/// Bulk viscosity off, as in the elastic runs (it rounds the front only).
#[test]
fn strength_capped_wave_speed_matches_the_jump_conditions() {
    let n = 40;
    let a = LENGTH / n as f64;
    let mut speeds = Vec::new();
    for (mode, p) in [(TargetMode::Continuum, 2.3), (TargetMode::Discrete, 5.5)] {
        let elastic = wave_speed(mode, n, p).c;
        let mut cfg = column_config(mode, a, n, false);
        cfg.target.viscosity_linear = 0.0;
        cfg.target.viscosity_quadratic = 0.0;
        cfg.contact.penalty_factor = p;
        let t = &cfg.target;
        assert_eq!(t.s_c, 0.0);
        let slope = t.s_max / t.p_smax;
        let modulus = t.k_el + 2.0 / 3.0 * (slope * t.k_el).min(2.0 * t.shear_modulus);
        let c_cap = (modulus / t.density).sqrt();
        let ratio = c_cap / p_wave_speed(&cfg);
        let capped = wave_speed_of(&cfg, mode, n).c;
        println!(
            "{mode:?}, p = {p}: elastic {elastic:.2} m/s, capped {capped:.2} m/s (ratio {:.4}; jump conditions sqrt({:.1} MPa / rho) = {c_cap:.2} m/s, ratio {ratio:.4})",
            capped / elastic,
            modulus / 1e6
        );
        speeds.push(serde_json::json!({"mode": format!("{mode:?}"), "penalty_factor": p, "elastic": elastic, "capped": capped, "reference": c_cap}));
        if mode == TargetMode::Continuum {
            assert!(
                (capped / c_cap - 1.0).abs() < 0.02,
                "{capped} against {c_cap}"
            );
        }
        assert!(
            (capped / elastic / ratio - 1.0).abs() < 0.01,
            "{mode:?}: capped / elastic = {} against {ratio}",
            capped / elastic
        );
    }
    report_json(
        "verify_strength_capped_wave_speed",
        &serde_json::json!({ "runs": speeds }),
    );
}

/// A compaction wave: the column of the studies' material (Table 1 run 1:
/// K_trans 7.9 MPa, m 5, P_el 1 kPa, strength slope 1.5) driven at 0.1 m/s,
/// far above the elastic limit's particle velocity (0.015 m/s). An elastic
/// precursor runs ahead and a compaction front follows; the front's speed
/// is measured at the velocity halfway between the precursor's and the
/// piston's. Reference: the jump conditions behind the precursor
/// (`near_field::compaction_wave::piston_wave`), with the strength at full
/// use (`target.crush_shear = "strength"`, the default) and without shear
/// behind the front (`"relaxed"`). Tolerance 3 %: the continuum's 1-2 % of
/// item 3, and the bulk viscosity's spread front, whose crossing point sits
/// where the state is not yet the final one.
#[test]
fn compaction_front_speed_matches_the_jump_conditions() {
    use near_field::compaction_wave::piston_wave;
    use near_field::config::CrushShear;
    let n = 60;
    let a = LENGTH / n as f64;
    let v0 = 0.1;
    let mut rows = Vec::new();
    let mut speeds = Vec::new();
    for crush in [CrushShear::Strength, CrushShear::Relaxed] {
        let mut cfg = column_config(TargetMode::Continuum, a, n, false);
        cfg.target.k_trans = 7.9e6;
        cfg.target.m = 5.0;
        cfg.target.p_el = 1.0e3;
        cfg.target.crush_shear = crush;
        let shear = crush == CrushShear::Strength;
        let (c_el, u_el, u, p) = piston_wave(&cfg.target, v0, shear).expect("a crushing piston");
        let run = front_speed(&cfg, TargetMode::Continuum, n, v0, u_el + 0.5 * (v0 - u_el));
        println!(
            "crush_shear {crush:?}: compaction front {:.2} m/s against {u:.2} m/s from the jump conditions (peak {:.1} kPa; precursor {c_el:.1} m/s, {u_el:.4} m/s)",
            run.c,
            p / 1e3
        );
        rows.push(serde_json::json!({"crush_shear": format!("{crush:?}"), "measured": run.c, "jump_conditions": u, "peak_pressure": p, "precursor_speed": c_el}));
        assert!(
            (run.c / u - 1.0).abs() < 0.03,
            "{crush:?}: {} against {u}",
            run.c
        );
        speeds.push(run.c);
    }
    assert!(speeds[0] > 1.3 * speeds[1], "{speeds:?}");
    report_json(
        "verify_compaction_front_speed",
        &serde_json::json!({ "runs": rows }),
    );
}
