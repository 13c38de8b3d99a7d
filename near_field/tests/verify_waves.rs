//! Verification, issue items 3 and 4: the plane P wave in a column.
//!
//! A vertical column of cubes (one cube in cross section, each split into six
//! Kuhn tets) with lateral rollers on every node, so the strain is
//! one-dimensional (docs/physics.md section 2: the symmetry planes are rollers).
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
//! give c = 162.8 m/s (docs/physics.md section 2 quotes 162 m/s).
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
            let v = station_velocity(&s, st, 2);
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

/// The studies' material (docs/physics.md section 3: P_el 1 kPa, strength line
/// Y = 1.5 P from zero cohesion) carries the same weak wave (P ~ 700 Pa,
/// below P_el) with its shear stress capped: in one-dimensional strain the
/// elastic deviator would be q = 2 G eps = 2 P (K = G), above Y, so the
/// axial stress is P + (2/3) Y and the wave's modulus K + (2/3) min(1.5 K,
/// 2 G) = 2 K, not K + 4/3 G (the jump conditions of a steady front;
/// `near_field/src/compaction_wave.rs` computes such fronts). Reference:
/// c = sqrt(2 K / rho) = 150.8 m/s. The continuum column must give it within
/// 2 % (item 3's tolerance), and the heap (p = 5.5) must be slowed by the
/// same factor sqrt(2 K / (K + 4/3 G)) = 0.926 within 1 % of its elastic
/// speed: the cap acts inside each element, whatever the contact. This is
/// why the studies' elastic move-out on a resolved mesh tends to ~128 m/s,
/// not the 137.6 m/s of the calibration (which uses an elastic material).
/// Bulk viscosity off, as in the elastic runs (it rounds the front only).
/// The embedded default's contact (its normal law and penalty factor,
/// `examples/avgr_pumice/cosim.toml`) gives the discrete heap the paper's
/// P speed. Reference: the elastic velocities of the paper's Table 1,
/// 133-138 m/s (Froment et al.; the calibration target of the penalty
/// factor). The incremental law ratchets the slots' stiffness and area; in the plane
/// column the penalty and the faces' areas stay what they were at first
/// touch, so it gives the total law's speed (measured: 137.60 m/s with
/// both at the factor 5.5).
#[test]
fn default_contact_gives_the_papers_heap_speed() {
    let n = 40;
    let a = LENGTH / n as f64;
    let mut cfg = column_config(TargetMode::Discrete, a, n, true);
    let default = example_config("avgr_pumice").contact;
    cfg.contact.penalty_factor = default.penalty_factor;
    cfg.contact.normal_law = default.normal_law;
    let r = wave_speed_of(&cfg, TargetMode::Discrete, n);
    println!(
        "default contact ({:?}, factor {}): c = {:.2} m/s",
        default.normal_law, default.penalty_factor, r.c
    );
    assert!(
        (133.0..=138.0).contains(&r.c),
        "the default contact's heap P speed {:.2} m/s is outside the paper's 133-138 m/s",
        r.c
    );
}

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

// ---------------------------------------------------------------------------
// The plane S wave.
//
// The P column cannot carry it: its rollers hold v_x = 0 on x = const and
// v_y = 0 on y = const, so no horizontal motion is possible on its sides.
// One-dimensional shear polarised along x needs v_y = 0 on y = const (a
// symmetry plane of the wave) and, on x = const, an antisymmetry plane
// (v_y = v_z = 0, v_x free) or periodicity; the solver has neither
// periodicity nor a prescribed non-zero velocity on a roller. An
// antisymmetry plane can be built by hand (`model.constraints`), but it does
// not work for the heap: contact without normal load carries no stick (a
// face point must be strictly inside its neighbour, and the stick is capped
// at mu f_n), so the heap must be precompressed, and a heap precompressed
// between rollers and then freed in x spreads (cohesionless, unconfined)
// and opens its contacts. Instead the column is a slab wide in x with the
// P column's rollers on all four sides, and the stations sit on its centre
// line, where the wave is one-dimensional until the disturbance from the
// x = const rollers (which hold the shear drive there) arrives: that comes
// from the top corners at most at the P speed, after
// sqrt((Lx/2 - a)^2 + z^2) / c_p, later than the S front plus its rise at
// the deeper station for Lx = 2.4 L (checked: Lx = 3.2 L gives the same
// speeds to 1e-4; Lx = 1.6 L does not).

/// Shear driving speed, m/s (strain v0 / c_s ~ 1e-4).
const V0_S: f64 = 0.01;

/// Downward driving speed that precompresses the heap, m/s (20 V0_S: the
/// measured speed changes by less than 0.3 % from 10 V0_S to 50 V0_S).
const VP_S: f64 = 0.2;

/// Slab width over the column depth (see above).
const SLAB_WIDTH: f64 = 2.4;

/// A slab of `nx` x 2 x `n_layers` cubes of side `a` (x, y, z), from z = 0
/// (top) down to z = -n_layers a, split into Kuhn tets, tagged like the
/// discrete column of [`column`]: v_y = 0 on y = 0 and y = 2a (`SYM_Y0`),
/// v_x = 0 on x = 0 and x = nx a (`SYM_WEDGE`, with `mesh.angle_deg = 90`),
/// v_z = 0 at the bottom (`BOTTOM`). The same in both modes.
fn slab(a: f64, nx: usize, n_layers: usize) -> near_field::mesh::TetMesh {
    use near_field::mesh::tags;
    let depth = n_layers as f64 * a;
    let (lx, w) = (nx as f64 * a, 2.0 * a);
    let mut m = box_mesh([0.0, 0.0, -depth], a, [nx, 2, n_layers]);
    let on = |v: f64, at: f64| (v - at).abs() < 1e-9 * depth;
    for (p, t) in m.nodes.iter().zip(m.node_tags.iter_mut()) {
        *t = 0;
        if on(p[1], 0.0) || on(p[1], w) {
            *t |= tags::SYM_Y0;
        }
        if on(p[0], 0.0) || on(p[0], lx) {
            *t |= tags::SYM_WEDGE;
        }
        if on(p[2], -depth) {
            *t |= tags::BOTTOM;
        }
        if on(p[2], 0.0) {
            *t |= tags::TOP;
        }
    }
    m
}

/// The slab (`SLAB_WIDTH` L wide) with its top driven at (`vx`, 0, -`vz`)
/// (huge inertia, as in [`front_speed`]), its two stations (the nodes at
/// depths 0.2 L and 0.7 L within one cube of the centre line) and their
/// depths.
fn slab_solver(
    cfg: &near_field::config::NearFieldConfig,
    n_layers: usize,
    vx: f64,
    vz: f64,
) -> (Solver, [Vec<usize>; 2], [f64; 2]) {
    let a = LENGTH / n_layers as f64;
    let nx = (SLAB_WIDTH * n_layers as f64).round() as usize;
    let mesh = slab(a, nx, n_layers);
    let s = solver_with(cfg, &mesh, &no_impactor(), [0.0; 3], |m| {
        for n in 0..m.n_target_nodes {
            if m.nodes.x0[n][2].abs() < 1e-9 {
                m.nodes.inertia[n] = 1e30 * m.nodes.mass[n];
                m.nodes.v[n] = [vx, 0.0, -vz];
            }
        }
    });
    let k1 = (0.2 * n_layers as f64).round() as usize;
    let k2 = (0.7 * n_layers as f64).round() as usize;
    let z = [-(k1 as f64) * a, -(k2 as f64) * a];
    let xc = 0.5 * nx as f64 * a;
    let at = |z: f64| -> Vec<usize> {
        (0..s.model.n_target_nodes)
            .filter(|&n| {
                let x = s.model.nodes.x0[n];
                (x[2] - z).abs() < 1e-9 && (x[0] - xc).abs() < a + 1e-9
            })
            .collect()
    };
    let st = [at(z[0]), at(z[1])];
    assert!(!st[0].is_empty() && !st[1].is_empty());
    (s, st, z)
}

/// Result of one shear run.
#[derive(Debug, Clone, Copy)]
struct ShearRun {
    wave: WaveRun,
    /// Shear signal at the deeper station at 1.1 times its arrival time, m/s.
    behind: f64,
    /// Largest |v_x| of the stations in the run without the shear drive,
    /// up to the deeper arrival, m/s.
    p_only_vx: f64,
}

/// The S front: the slab's top driven at `V0_S` along +x and at `VP_S`
/// downward (the P front runs ahead and leaves the heap compressed, so its
/// contacts are closed when the S front comes). The shear signal is the
/// stations' mean v_x less that of the same slab driven only downward,
/// stepped alongside with the same steps (the Kuhn heap is anisotropic: its
/// P front alone moves the stations along x, by up to 4 V0_S at p = 1).
/// Arrival and speed as in [`front_speed`]: the signal's first crossing of
/// `V0_S / 2`, the distance between the stations over the difference of
/// the arrivals.
fn shear_front_speed(
    cfg: &near_field::config::NearFieldConfig,
    mode: TargetMode,
    n_layers: usize,
) -> ShearRun {
    let t = &cfg.target;
    let c_s = (t.shear_modulus / t.density).sqrt();
    let t_max = 3.0 * 0.7 * LENGTH / c_s;
    let (mut s, st, z) = slab_solver(cfg, n_layers, V0_S, VP_S);
    let (mut sp, _, _) = slab_solver(cfg, n_layers, 0.0, VP_S);
    let level = 0.5 * V0_S;
    let mut arrival = [f64::NAN; 2];
    let mut prev = [(0.0f64, 0.0f64); 2];
    let mut p_only_vx = 0.0f64;
    let mut behind = f64::NAN;
    while s.time < t_max {
        let dt = s.dt.min(sp.dt);
        s.dt = dt;
        sp.dt = dt;
        s.step().expect("stable run");
        sp.step().expect("stable run");
        assert!((sp.time - s.time).abs() <= 1e-9 * s.time);
        // Velocities are at the half step.
        let t = s.time - 0.5 * s.dt_prev;
        let q = [0, 1].map(|k| station_velocity(&sp, &st[k], 0));
        let v = [0, 1].map(|k| station_velocity(&s, &st[k], 0) - q[k]);
        if arrival[1].is_nan() {
            p_only_vx = p_only_vx.max(q[0].abs()).max(q[1].abs());
        }
        for k in 0..2 {
            if arrival[k].is_nan() && v[k] >= level {
                let (tp, vp) = prev[k];
                let f = (level - vp) / (v[k] - vp);
                arrival[k] = tp + f * (t - tp);
            }
            prev[k] = (t, v[k]);
        }
        if arrival[1].is_finite() && t >= 1.1 * arrival[1] {
            behind = v[1];
            break;
        }
    }
    assert!(
        arrival.iter().all(|t| t.is_finite()),
        "{mode:?}: the shear wave did not reach both stations by t = {t_max} s"
    );
    ShearRun {
        wave: WaveRun {
            c: (z[0] - z[1]) / (arrival[1] - arrival[0]),
            t1: arrival[0],
            t2: arrival[1],
            steps: s.step,
        },
        behind,
        p_only_vx,
    }
}

/// The S wave: continuum check, then the heap's S speed against the
/// penalty factor.
///
/// Continuum mode (reference: the transverse wave speed of linear
/// elasticity, sqrt(G / rho) = 106.6 m/s for G = 10 MPa): the measured
/// speed is within 2 % at 20 and 40 layers and the error falls with h, item
/// 3's tolerance and argument (the half-amplitude point of a step front on
/// a lumped-mass mesh lags by O((h/L)^(2/3)); measured -1.85 % and
/// -1.12 %, the P column's -1.83 % and -1.11 % at the same h).
///
/// Discrete mode, 20 layers, p_f = 1, 3, 5.5, 10, 30, with elastic stick
/// only (`contact.friction` 1e6, tangential_ratio 1): with the default
/// mu = 0.75 the speed depends on the precompression through slip (at
/// p_f = 5.5: 0.38 c_s with VP_S = 2 V0_S, 0.86 c_s with 5 V0_S). The
/// speeds are printed over sqrt(G / rho) and over the continuum's on the
/// same mesh (the latter is the same at 40 layers within 0.6 % at p_f = 1
/// and 0.1 % above; over sqrt(G / rho), 40 layers give 0.627, 0.812,
/// 0.880, 0.925, 0.966, against the P column's 0.57, 0.76, 0.845, 0.90,
/// 0.96 at that resolution), with the 1-D estimate of stick springs
/// k_t = p_f M / h in series with elements of shear modulus G,
/// c_s sqrt(p_f M / (p_f M + G)). Asserted: the speed increases with p_f
/// and stays below the continuum's.
#[test]
fn discrete_shear_wave_speed_against_penalty() {
    let t = &base_config().target;
    let c_s = (t.shear_modulus / t.density).sqrt();
    let m_over_g = (t.k_el + 4.0 / 3.0 * t.shear_modulus) / t.shear_modulus;
    let mut errors = Vec::new();
    let mut cont_rows = Vec::new();
    let mut cont = f64::NAN;
    for n in [20, 40] {
        let cfg = column_config(TargetMode::Continuum, LENGTH / n as f64, n, true);
        let r = shear_front_speed(&cfg, TargetMode::Continuum, n);
        let err = r.wave.c / c_s - 1.0;
        println!(
            "continuum S, h = {:.4} m: c = {:.3} m/s (reference {c_s:.3}), error {:+.3} %, arrivals {:.4e} / {:.4e} s, {} steps",
            LENGTH / n as f64,
            r.wave.c,
            100.0 * err,
            r.wave.t1,
            r.wave.t2,
            r.wave.steps
        );
        cont_rows.push(serde_json::json!({"h": LENGTH / n as f64, "c": r.wave.c, "c_ref": c_s, "rel_error": err}));
        errors.push(err.abs());
        if n == 20 {
            cont = r.wave.c;
        }
    }
    let n = 20;
    let mut rows = Vec::new();
    let mut speeds = Vec::new();
    for p in [1.0, 3.0, 5.5, 10.0, 30.0] {
        let mut cfg = column_config(TargetMode::Discrete, LENGTH / n as f64, n, true);
        cfg.contact.penalty_factor = p;
        cfg.contact.friction = 1.0e6;
        let r = shear_front_speed(&cfg, TargetMode::Discrete, n);
        let est = c_s * (p * m_over_g / (p * m_over_g + 1.0)).sqrt();
        println!(
            "discrete S p = {p:>4}: c = {:.2} m/s = {:.4} c_s = {:.4} of the continuum on this mesh ({cont:.2} m/s); 1-D estimate {:.4} c_s; behind the front {:.3} V0; P-only v_x up to {:.2} V0; {} steps",
            r.wave.c,
            r.wave.c / c_s,
            r.wave.c / cont,
            est / c_s,
            r.behind / V0_S,
            r.p_only_vx / V0_S,
            r.wave.steps
        );
        rows.push(serde_json::json!({
            "penalty_factor": p, "c": r.wave.c, "c_over_c_s": r.wave.c / c_s,
            "c_over_continuum_same_mesh": r.wave.c / cont, "estimate_1d": est, "steps": r.wave.steps
        }));
        speeds.push(r.wave.c);
    }
    report_json(
        "verify_discrete_shear_wave_speed",
        &serde_json::json!({
            "c_s_analytic": c_s,
            "continuum": cont_rows,
            "h": LENGTH / n as f64,
            "curve": rows
        }),
    );
    for (k, e) in errors.iter().enumerate() {
        assert!(*e < 0.02, "continuum resolution {k}: S error {e} above 2 %");
    }
    assert!(
        errors[1] < errors[0],
        "S error does not fall with h: {errors:?}"
    );
    for w in speeds.windows(2) {
        assert!(
            w[1] > w[0],
            "S speed not increasing with penalty: {speeds:?}"
        );
    }
    assert!(
        speeds.iter().all(|&c| c < cont),
        "heap faster than the continuum: {speeds:?}"
    );
}

/// The fast outer continuum (`target.continuum_beyond`) carries the S wave at the
/// heap's speed: the slab made all outer continuum (radius 0) with the default
/// moduli factors at p_f = 5.5 against the heap's slab (stick only, as
/// above). The factor `g_G` is this test's own measurement
/// (`near_field::outer_continuum::MEASURED_S_RATIO`, 0.890 of the same
/// mesh's continuum), so this checks that the outer continuum applies it to the
/// shear modulus (and only there: the P front, which precompresses the
/// slab, runs ahead at its own speed). Tolerance 2 %: the heap's front pick
/// scatters by about 1 % between neighbouring penalties.
#[test]
fn outer_continuum_has_the_heaps_shear_speed() {
    let n = 20;
    let mut heap = column_config(TargetMode::Discrete, LENGTH / n as f64, n, true);
    heap.contact.friction = 1.0e6;
    let r_heap = shear_front_speed(&heap, TargetMode::Discrete, n);
    let mut far = heap.clone();
    far.target.continuum_beyond = Some(0.0);
    far.validate().expect("valid outer-continuum config");
    let r_far = shear_front_speed(&far, TargetMode::Discrete, n);
    let ratio = r_far.wave.c / r_heap.wave.c;
    println!(
        "S front: heap {:.2} m/s, all outer continuum {:.2} m/s ({ratio:.4})",
        r_heap.wave.c, r_far.wave.c
    );
    assert!(
        (ratio - 1.0).abs() < 0.02,
        "outer continuum S speed {:.2} m/s against the heap's {:.2} m/s",
        r_far.wave.c,
        r_heap.wave.c
    );
}
