//! Verification, issue item 7: the gravity preload of a column.
//!
//! The column of `common::column` (lateral rollers, rigid bottom), 0.5 m of
//! ten cubes, with the paper's material (quick config: pore crush from
//! 1 kPa, pressure-dependent strength, bulk viscosity), relaxed by
//! `gravity_preload::preload` in continuum and in discrete mode.
//!
//! Reference: static equilibrium of a laterally confined column,
//! d sigma_zz / dz = rho g, free top: sigma_zz(z) = rho g z (tension
//! positive, z < 0), whatever the constitutive law. The element stress is
//! constant per tet, so the comparison is between the volume-weighted mean
//! of sigma_zz = -(P + q) + s_zz over the tets of one cube layer and
//! rho0 g z_mid at the layer's reference mid-depth (with lumped masses this
//! is exact at equilibrium: the layer's mean stress carries the weight of
//! everything above its middle; in discrete mode the contact forces inside
//! the layer cancel in pairs). Reference coordinates and the reference
//! density are used, which is exact by mass conservation. Tolerance 2 %
//! (issue): the remaining error is the residual motion when the relaxation
//! stops (kinetic energy below 1e-4 of its peak).

mod common;

use common::*;
use near_field::config::TargetMode;
use near_field::gravity_preload::preload;
use near_field::preload_store::MemoryStore;

/// A column config with gravity on and `relax_max_steps` set, with an empty
/// store of relaxed states of its own: the set-up of every test here.
fn gravity_column(
    mode: TargetMode,
    a: f64,
    n: usize,
    max_steps: usize,
) -> (near_field::config::NearFieldConfig, MemoryStore) {
    let mut cfg = column_config(mode, a, n, false);
    cfg.gravity.enabled = true;
    cfg.gravity.relax_max_steps = max_steps;
    (cfg, MemoryStore::default())
}

fn relaxed_column(mode: TargetMode, name: &str) -> bool {
    let a = 0.05;
    let n = 10;
    // The quick config's cap. Mass-proportional damping makes every mode
    // decay at alpha / 2 = omega_1, so 5000 steps (about 0.2 s, ~100
    // e-foldings) are ample; `info.converged` is not asserted here because
    // the preload's kinetic-energy criterion cannot be met on rigid walls
    // (see `preload_converges_with_reactions_on_walls` and the report).
    let (cfg, mut store) = gravity_column(mode, a, n, 5000);
    let g = cfg.gravity.g;
    let mesh = column(a, n, mode);
    let mut s = solver(&cfg, &mesh, &no_impactor(), [0.0, 0.0, -g]);
    let info = preload(&mut s, &cfg, &mut store, |line| println!("{line}")).expect("preload");
    let rho = cfg.target.density;
    let mut rows = Vec::new();
    let mut worst_mid = 0.0f64;
    for layer in 0..n {
        let (mut sv, mut v) = (0.0, 0.0);
        for e in 0..s.model.n_target_elems {
            let c = ref_centroid(&s, e);
            if (-c[2] / a).floor() as usize == layer {
                let vol = s.model.elems.volume0[e];
                sv += vol * sigma_zz(&s, e);
                v += vol;
            }
        }
        let mean = sv / v;
        let z_mid = -(layer as f64 + 0.5) * a;
        let exact = rho * g * z_mid;
        let err = (mean - exact) / exact;
        println!(
            "{mode:?} layer {layer}: z = {z_mid:.3} m  sigma_zz = {mean:.2} Pa  rho g z = {exact:.2} Pa  error {:+.3} %",
            100.0 * err
        );
        rows.push(
            serde_json::json!({"z": z_mid, "sigma_zz": mean, "exact": exact, "rel_error": err}),
        );
        // Mid-depth: the layers around z = -H/2 (the criterion);
        // the others are printed for information.
        if (3..7).contains(&layer) {
            worst_mid = worst_mid.max(err.abs());
        }
    }
    println!(
        "{mode:?}: preload {} steps, pseudo-time {:.3} s, KE/peak {:.1e}; worst mid-depth error {:.3} %",
        info.steps,
        info.pseudo_time,
        info.ke_ratio,
        100.0 * worst_mid
    );
    report_json(
        &format!("verify_gravity_{name}"),
        &serde_json::json!({"steps": info.steps, "layers": rows, "worst_mid_rel_error": worst_mid}),
    );
    let converged = info.converged;
    assert!(
        worst_mid < 0.02,
        "{mode:?}: mid-depth sigma_zz off by {worst_mid}"
    );
    converged
}

#[test]
fn relaxed_continuum_column_has_lithostatic_stress() {
    relaxed_column(TargetMode::Continuum, "continuum");
}

/// The preload stops when the kinetic energy is below `relax_tolerance`
/// (1e-4) of its peak. A column at rest on the rigid bottom must meet that.
#[test]
fn preload_converges_with_reactions_on_walls() {
    assert!(relaxed_column(TargetMode::Continuum, "converge"));
}

#[test]
fn relaxed_discrete_column_has_lithostatic_stress() {
    relaxed_column(TargetMode::Discrete, "discrete");
}

/// The relaxed state under the incremental normal law is cached with its
/// normal-law histories and read back exactly: a second preload of the same
/// config loads the file and has the same positions, pairs, stick and
/// normal histories (reference: the first solver's state, bit for bit).
#[test]
fn preload_cache_keeps_the_incremental_law_histories() {
    let (a, n) = (0.05, 6);
    let (mut cfg, mut store) = gravity_column(TargetMode::Discrete, a, n, 400);
    cfg.contact.normal_law = near_field::contact::normal_law::NormalLaw::Incremental;
    let g = cfg.gravity.g;
    let mesh = column(a, n, TargetMode::Discrete);
    let mut first = solver(&cfg, &mesh, &no_impactor(), [0.0, 0.0, -g]);
    let info1 = preload(&mut first, &cfg, &mut store, |line| println!("{line}")).expect("preload");
    assert!(!info1.from_cache);
    let mut second = solver(&cfg, &mesh, &no_impactor(), [0.0, 0.0, -g]);
    let info2 = preload(&mut second, &cfg, &mut store, |line| println!("{line}")).expect("reload");
    assert!(info2.from_cache, "the cached state was not used");
    let (c1, c2) = (&first.contact, &second.contact);
    assert_eq!(c1.pairs, c2.pairs);
    assert_eq!(c1.normal.len(), c1.pairs.len());
    assert_eq!(c1.normal, c2.normal);
    assert_eq!(c1.tangential, c2.tangential);
    let loaded = c1.normal.iter().flatten().filter(|h| h[0] > 0.0).count();
    println!(
        "{} pairs, {loaded} slots holding a normal traction",
        c1.pairs.len()
    );
    assert!(loaded > 0, "no slot carries the column's weight");
    assert_eq!(first.model.nodes.x, second.model.nodes.x);
    // And they go on alike (the loaded histories survive the first rebuild).
    for _ in 0..20 {
        first.step().expect("stable");
        second.step().expect("stable");
    }
    assert_eq!(first.contact.pairs, second.contact.pairs);
    assert_eq!(
        first.contact.tangential, second.contact.tangential,
        "stick histories differ after stepping"
    );
    assert_eq!(
        first.contact.normal, second.contact.normal,
        "normal histories differ after stepping"
    );
    assert_eq!(first.model.nodes.x, second.model.nodes.x);
}

/// A state file records how its relaxation ended: an unconverged one is
/// read back as unconverged (not as converged), and a run with a larger
/// `relax_max_steps` relaxes again instead of reusing it (the relaxation is
/// deterministic, so a file is reused only where it is what this config
/// would compute).
#[test]
fn preload_cache_records_how_the_relaxation_ended() {
    let (a, n) = (0.05, 4);
    // Far too few steps to converge (four transits of the column alone
    // take longer).
    let (mut cfg, mut store) = gravity_column(TargetMode::Continuum, a, n, 50);
    let g = [0.0, 0.0, -cfg.gravity.g];
    let mesh = column(a, n, TargetMode::Continuum);
    let mut first = solver(&cfg, &mesh, &no_impactor(), g);
    let info1 = preload(&mut first, &cfg, &mut store, |line| println!("{line}")).expect("preload");
    assert!(!info1.from_cache && !info1.converged && info1.steps == 50);
    let mut again = solver(&cfg, &mesh, &no_impactor(), g);
    let info2 = preload(&mut again, &cfg, &mut store, |line| println!("{line}")).expect("reload");
    assert!(info2.from_cache, "the same config did not reuse its file");
    assert!(
        !info2.converged,
        "an unconverged file was read back as converged"
    );
    assert_eq!((info2.steps, info2.ke_ratio), (50, info1.ke_ratio));
    assert_eq!(first.model.nodes.x, again.model.nodes.x);
    cfg.gravity.relax_max_steps = 80;
    let mut longer = solver(&cfg, &mesh, &no_impactor(), g);
    let info3 = preload(&mut longer, &cfg, &mut store, |line| println!("{line}")).expect("longer");
    assert!(
        !info3.from_cache,
        "a larger relax_max_steps reused the unconverged file"
    );
    assert_eq!(info3.steps, 80);
}

/// Sensors on the rollers report the motion, not the wall's reaction. In
/// the relaxed continuum column every node sits on both lateral rollers,
/// which carry the lateral earth pressure: the nodal forces have lateral
/// components of the order of the weight, but no node can move sideways.
/// Reference: the constrained motion, zero lateral acceleration (to
/// round-off); the raw `f / m` is shown to be large so the check can fail.
#[test]
fn sensors_on_the_rollers_report_the_motion_not_the_reaction() {
    let (a, n) = (0.05, 4);
    let (cfg, mut store) = gravity_column(TargetMode::Continuum, a, n, 400);
    let g = cfg.gravity.g;
    let mesh = column(a, n, TargetMode::Continuum);
    let mut s = solver(&cfg, &mesh, &no_impactor(), [0.0, 0.0, -g]);
    preload(&mut s, &cfg, &mut store, |line| println!("{line}")).expect("preload");
    let m = &s.model;
    let (mut raw, mut kept) = (0.0f64, 0.0f64);
    for k in 0..m.n_target_nodes {
        let (f, mass) = (m.nodes.f[k], m.nodes.inertia[k]);
        raw = raw.max(f[0].abs().max(f[1].abs()) / mass);
        let acc = m.acceleration(k);
        kept = kept.max(acc[0].abs().max(acc[1].abs()));
    }
    println!("largest lateral f/m {raw:.3e} m/s^2, reported {kept:.3e} m/s^2");
    assert!(raw > 0.1 * g, "the rollers carry no reaction ({raw} m/s^2)");
    assert!(
        kept < 1e-9 * raw,
        "lateral acceleration {kept} m/s^2 reported"
    );
    let locator = near_field::probes::Locator::new(m);
    let probe = locator
        .locate(m, [0.3 * a, 0.6 * a, -2.5 * a])
        .expect("inside the column");
    let acc = near_field::probes::probe_values(m, &probe).acc;
    assert!(
        acc[0].abs().max(acc[1].abs()) < 1e-9 * raw,
        "probe lateral acceleration {acc:?}"
    );
}

/// A config from `examples/<example>/cosim.toml` cut to a 6 cm sector (3 mm
/// at the impact, no sensors) with gravity on and 300 relaxation steps, the
/// sector's mesh and the config's bead (its own mesh size): the bead cases
/// here.
fn small_sector_with_bead(
    example: &str,
) -> (
    near_field::config::NearFieldConfig,
    near_field::mesh::TetMesh,
    near_field::mesh::TetMesh,
) {
    use near_field::mesh::{generate_sector, generate_sphere_wedge, SectorMeshSpec};
    let spec = SectorMeshSpec {
        radius: 0.06,
        depth: 0.06,
        angle_deg: 30.0,
        h_min: 0.003,
        h_max: 0.012,
        growth: 0.25,
        fine_radius: 0.0,
        h_far: 0.0,
    };
    let target = generate_sector(&spec).expect("sector mesh");
    let path = format!(
        "{}/../examples/{example}/cosim.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("read {path}: {e}"));
    let mut cfg: near_field::config::NearFieldConfig =
        toml::from_str(&text).unwrap_or_else(|e| panic!("parse {path}: {e}"));
    cfg.sensors.clear();
    cfg.mesh.radius = spec.radius;
    cfg.mesh.depth = spec.depth;
    cfg.gravity.enabled = true;
    cfg.gravity.relax_max_steps = 300;
    let r = cfg.impactor.radius;
    let bead = generate_sphere_wedge(r, 30.0, cfg.impactor.h, [0.0, 0.0, r]).expect("bead");
    (cfg, target, bead)
}

/// The bead is held still during the relaxation, so the dynamic bead-target
/// penalty (`contact.dynamic_overlap`, scaled by the bead's speed) must not
/// set the relaxation's step. The default example's config (its 1.6 mm bead
/// mesh) with the studies' bead-contact law on a 6 cm sector, 3 mm at the
/// impact, 300 relaxation steps. Reference: the same preload with the
/// dynamic penalty off, which nothing else distinguishes while the bead is
/// at rest: both relax the same pseudo-time per step (within 10 %: the
/// dynamic case spends one step evaluating the stable steps with the bead
/// stopped, and the heap's first steps differ by it; measured 0.1 %). With
/// the launch speed (980 m/s) left in the dynamic penalty the mean step was
/// 2.2e-7 s against 4.2e-6 s.
#[test]
fn preload_step_is_not_set_by_the_frozen_beads_dynamic_penalty() {
    use near_field::contact::normal_law::NormalLaw;
    // The default example (its 1.6 mm bead mesh), cut to a small sector.
    let (base, target, bead) = small_sector_with_bead("avgr_pumice");
    let relax = |dynamic: f64| {
        let mut cfg = base.clone();
        cfg.contact.normal_law = NormalLaw::Incremental;
        cfg.contact.dynamic_overlap = dynamic;
        let mut store = MemoryStore::default();
        let r = cfg.impactor.radius;
        let mut s = solver(&cfg, &target, &bead, [0.0, 0.0, -cfg.gravity.g]);
        let speed = s.model.impactor_speed;
        let info = preload(&mut s, &cfg, &mut store, |line| println!("{line}")).expect("preload");
        s.launch_impactor(cfg.impactor.velocity, r);
        assert_eq!(
            s.model.impactor_speed, speed,
            "the launch does not record the bead's speed"
        );
        info.pseudo_time / info.steps as f64
    };
    let plain = relax(0.0);
    let dynamic = relax(0.1);
    println!("mean relaxation step: dynamic penalty off {plain:.3e} s, on {dynamic:.3e} s");
    assert!(
        (dynamic / plain - 1.0).abs() < 0.1,
        "the dynamic bead penalty sets the relaxation step: {dynamic:.3e} s against {plain:.3e} s"
    );
}

/// A run from the state file is the run from a fresh relaxation, bit for
/// bit. The case of `preload_step_is_not_set_by_the_frozen_beads_dynamic_penalty`
/// with the gravity study's base (`examples/paper_gravity/cosim.toml`: the
/// bead, the incremental normal law, the dynamic bead penalty, local time
/// stepping) on a 6 cm sector: relaxed once (writing the file), then a second
/// solver loads it; both launch the bead and take 30 local-stepping cycles.
/// Reference: the first solver's state. Before the live masks were kept in
/// the file and the state outside it reset alike in both paths, the loaded
/// solver started from another contact list (measured on the gravity study:
/// V21's late velocity +0.012 against +0.0074 m/s) and this failed at the
/// first comparison after the preload (the pairs).
#[test]
fn a_run_from_the_state_file_is_the_run_from_a_fresh_relaxation() {
    let (cfg, target, bead) = small_sector_with_bead("paper_gravity");
    let mut store = MemoryStore::default();
    let r = cfg.impactor.radius;
    let g = [0.0, 0.0, -cfg.gravity.g];
    let built = solver(&cfg, &target, &bead, g);
    let mut fresh = built.clone();
    let info = preload(&mut fresh, &cfg, &mut store, |line| println!("{line}")).expect("preload");
    assert!(!info.from_cache);
    let mut loaded = solver(&cfg, &target, &bead, g);
    let info = preload(&mut loaded, &cfg, &mut store, |line| println!("{line}")).expect("reload");
    assert!(info.from_cache, "the state file was not used");
    println!(
        "pairs as built {}, relaxed {}; live masks differ: {}",
        built.contact.pairs.len(),
        fresh.contact.pairs.len(),
        built.contact.live != fresh.contact.live
    );
    let same = |a: &near_field::solver::Solver, b: &near_field::solver::Solver, when: &str| {
        let (ma, mb) = (&a.model, &b.model);
        let checks = [
            ("contact pairs", a.contact.pairs == b.contact.pairs),
            ("live masks", a.contact.live == b.contact.live),
            (
                "stick histories",
                a.contact.tangential == b.contact.tangential,
            ),
            ("normal histories", a.contact.normal == b.contact.normal),
            ("positions", ma.nodes.x == mb.nodes.x),
            ("velocities", ma.nodes.v == mb.nodes.v),
            ("forces", ma.nodes.f == mb.nodes.f),
            ("deviatoric stress", ma.elems.dev == mb.elems.dev),
            ("pressure", ma.elems.pressure == mb.elems.pressure),
            ("crushed state", ma.elems.eps_max == mb.elems.eps_max),
            (
                "largest pressure",
                ma.elems.peak_pressure == mb.elems.peak_pressure,
            ),
            ("stable steps", ma.elems.dt_stable == mb.elems.dt_stable),
            ("bead marks", ma.against_impactor == mb.against_impactor),
            ("bead speed", ma.impactor_speed == mb.impactor_speed),
            ("bead velocity", a.impactor_vz == b.impactor_vz),
            ("step", a.dt == b.dt),
        ];
        for (what, ok) in checks {
            assert!(ok, "{what} differ {when}");
        }
    };
    same(&fresh, &loaded, "after the preload");
    for s in [&mut fresh, &mut loaded] {
        s.launch_impactor(cfg.impactor.velocity, r);
        s.enable_local_stepping(cfg.time.max_level, cfg.output.sensor_interval);
        for _ in 0..30 {
            s.step().expect("stable");
        }
    }
    same(&fresh, &loaded, "after the launch and 30 cycles");
}
