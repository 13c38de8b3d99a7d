//! Verification of the fast outer continuum (`target.continuum_beyond`,
//! `near_field::outer_continuum`): a continuum that stands for the heap beyond
//! a radius.
//!
//! The column of `verify_waves.rs` (cubes of six Kuhn tets, lateral
//! rollers, the top driven down at `v0`: a one-dimensional step wave) with
//! its lower half made the outer continuum. References:
//!
//! * **Speed.** In the outer continuum the front must run at the heap's speed,
//!   measured on the all-discrete column between the same stations. The
//!   factor behind it (`MEASURED_SPEED_RATIO`) was measured on this column
//!   at 40 layers, so this checks that the outer continuum applies it as meant
//!   (the EOS's strain and G scaled to the heap's P-wave modulus): within 1.5 %, the scatter of the
//!   front pick between two stations 0.3 m apart at this resolution (the
//!   heap's front is noisier than the continuum's).
//! * **Reflection.** At an interface between media of impedances `Z1` (heap)
//!   and `Z2`, a step of particle velocity `v0` leaves behind it `v0 * 2 Z1 /
//!   (Z1 + Z2)` (e.g. Achenbach 1973, section 2.7 on plane waves at an
//!   interface). With the outer continuum's moduli left unscaled (`Z2 / Z1 =
//!   c / c_heap`, 1.17), the plateau above the interface falls by 8 %; with the
//!   heap's factor it must stay within 1.5 % of the all-discrete column's
//!   plateau (which itself is not exactly `v0`: the heap's front rings). The
//!   unscaled case is run too, to show that the measurement sees a
//!   mismatch.
//! * **Consistency.** An outer continuum from radius 0 with stiffness factor 1 is
//!   the continuum target: same arrival times to round-off.

mod common;

use common::*;
use near_field::config::{NearFieldConfig, TargetMode};

/// Driving speed, m/s (strain ~6e-5: linear).
const V0: f64 = 0.01;
/// Cube size, m: 40 layers over the metre (the heap's speed was measured so).
const A: f64 = 0.025;
/// Layers.
const N: usize = 40;

/// Mean v_z, m/s, at the listed depths (m, positive down) against time.
struct Trace {
    t: Vec<f64>,
    v: Vec<Vec<f64>>,
}

fn run_column(cfg: &NearFieldConfig, mode: TargetMode, depths: &[f64], t_end: f64) -> Trace {
    let mesh = column(A, N, mode);
    let mut s = solver_with(cfg, &mesh, &no_impactor(), [0.0; 3], |m| {
        for n in 0..m.n_target_nodes {
            if m.nodes.x0[n][2].abs() < 1e-9 {
                m.nodes.inertia[n] = 1e30 * m.nodes.mass[n];
                m.nodes.v[n] = [0.0, 0.0, -V0];
            }
        }
    });
    let stations: Vec<Vec<usize>> = depths
        .iter()
        .map(|&d| {
            let st: Vec<usize> = (0..s.model.n_target_nodes)
                .filter(|&n| (s.model.nodes.x0[n][2] + d).abs() < 1e-9)
                .collect();
            assert!(!st.is_empty(), "no nodes at depth {d}");
            st
        })
        .collect();
    let mut tr = Trace {
        t: Vec::new(),
        v: vec![Vec::new(); depths.len()],
    };
    while s.time < t_end {
        s.step().expect("stable run");
        tr.t.push(s.time - 0.5 * s.dt_prev);
        for (k, st) in stations.iter().enumerate() {
            tr.v[k].push(station_velocity(&s, st, 2));
        }
    }
    tr
}

/// First time the downward velocity of station `k` reaches `v0 / 2`.
fn arrival(tr: &Trace, k: usize) -> f64 {
    let v = &tr.v[k];
    for i in 1..v.len() {
        if v[i] <= -0.5 * V0 {
            let f = (-0.5 * V0 - v[i - 1]) / (v[i] - v[i - 1]);
            return tr.t[i - 1] + f * (tr.t[i] - tr.t[i - 1]);
        }
    }
    panic!("the front did not reach station {k}");
}

/// Mean downward velocity of station `k` over `[t0, t1]`, over `v0`.
fn plateau(tr: &Trace, k: usize, t0: f64, t1: f64) -> f64 {
    let (mut s, mut n) = (0.0, 0);
    for (t, v) in tr.t.iter().zip(&tr.v[k]) {
        if *t >= t0 && *t <= t1 {
            s += -v;
            n += 1;
        }
    }
    assert!(n > 10, "too few samples in the window");
    s / n as f64 / V0
}

fn hybrid(stiffness: Option<[f64; 2]>) -> NearFieldConfig {
    let mut cfg = column_config(TargetMode::Discrete, A, N, true);
    cfg.target.continuum_beyond = Some(0.5);
    cfg.target.continuum_stiffness = stiffness;
    cfg.validate().expect("valid outer-continuum config");
    cfg
}

#[test]
fn outer_continuum_carries_the_heaps_wave_without_reflection() {
    // Stations: 0.3 m (heap, above the interface at 0.5 m), 0.6 and 0.9 m
    // (outer continuum).
    let depths = [0.3, 0.6, 0.9];
    let t_end = 0.0125;
    let heap = run_column(
        &column_config(TargetMode::Discrete, A, N, true),
        TargetMode::Discrete,
        &depths,
        t_end,
    );
    let far = run_column(&hybrid(None), TargetMode::Discrete, &depths, t_end);
    let unscaled = run_column(
        &hybrid(Some([1.0, 1.0])),
        TargetMode::Discrete,
        &depths,
        t_end,
    );
    let speed = |tr: &Trace| 0.3 / (arrival(tr, 2) - arrival(tr, 1));
    let (c_heap, c_far, c_unscaled) = (speed(&heap), speed(&far), speed(&unscaled));
    // Plateau at 0.3 m after the interface's reflection is back (0.7 m of
    // travel from the top) and before the bottom's (1.7 m; 0.7 m in the heap
    // and 1.0 m in the outer continuum, 11.3 ms when the outer continuum is unscaled).
    let c = c_heap;
    let (t0, t1) = (0.75 / c, 1.5 / c);
    assert!(t1 < t_end);
    let (p_heap, p_far, p_unscaled) = (
        plateau(&heap, 0, t0, t1),
        plateau(&far, 0, t0, t1),
        plateau(&unscaled, 0, t0, t1),
    );
    println!(
        "front speed 0.6-0.9 m: heap {c_heap:.2} m/s, outer continuum {c_far:.2} m/s ({:.4}), unscaled {c_unscaled:.2} m/s ({:.4}); plateau at 0.3 m over v0: heap {p_heap:.4}, outer continuum {p_far:.4}, unscaled {p_unscaled:.4}",
        c_far / c_heap,
        c_unscaled / c_heap
    );
    report_json(
        "verify_outer_continuum_column",
        &serde_json::json!({
            "front_speed": {"heap": c_heap, "outer_continuum": c_far, "far_unscaled": c_unscaled},
            "plateau_above_interface_over_v0": {"heap": p_heap, "outer_continuum": p_far, "far_unscaled": p_unscaled},
            "expected_unscaled_plateau_ratio": 2.0 / (1.0 + c_unscaled / c_heap),
        }),
    );
    assert!(
        (c_far / c_heap - 1.0).abs() < 0.015,
        "outer continuum front {c_far:.2} m/s against the heap's {c_heap:.2} m/s"
    );
    assert!(
        (p_far / p_heap - 1.0).abs() < 0.015,
        "plateau above the interface {p_far:.4} v0 against the heap's {p_heap:.4} v0: the interface reflects"
    );
    // The measurement sees a mismatch: the unscaled outer continuum has the
    // continuum's speed, and the plateau above it is the transmission
    // relation's 2 Z1 / (Z1 + Z2) with the measured speeds (same density).
    assert!(
        c_unscaled / c_heap > 1.1,
        "unscaled outer continuum not faster"
    );
    let expected = 2.0 / (1.0 + c_unscaled / c_heap);
    assert!(
        (p_unscaled / p_heap - expected).abs() < 0.02,
        "unscaled outer continuum: plateau {:.4} of the heap's, the impedance jump gives {expected:.4}",
        p_unscaled / p_heap
    );
}

#[test]
fn outer_continuum_from_zero_radius_is_the_continuum() {
    let depths = [0.2, 0.7];
    let t_end = 0.0065;
    let mut cont_cfg = column_config(TargetMode::Continuum, A, N, true);
    cont_cfg.target.mode = TargetMode::Continuum;
    // The continuum column (one cube across, every node on rollers) and the
    // discrete column's mesh made all outer continuum (2 x 2 cubes, the centre
    // line free): the same one-dimensional problem on two meshes, so the
    // fronts agree to the dispersion of the two cross sections, not to
    // round-off.
    let cont = run_column(&cont_cfg, TargetMode::Continuum, &depths, t_end);
    let mut all_far = column_config(TargetMode::Discrete, A, N, true);
    all_far.target.continuum_beyond = Some(0.0);
    all_far.target.continuum_stiffness = Some([1.0, 1.0]);
    all_far.validate().expect("valid");
    let far = run_column(&all_far, TargetMode::Discrete, &depths, t_end);
    let c_ref = p_wave_speed(&cont_cfg);
    for k in 0..2 {
        let (a, b) = (arrival(&cont, k), arrival(&far, k));
        println!("station {k}: continuum {a:.6e} s, all outer continuum {b:.6e} s");
        assert!(
            (a - b).abs() < 0.01 * a,
            "station {k}: continuum {a} s against the all-far column {b} s"
        );
    }
    let c = 0.5 / (arrival(&far, 1) - arrival(&far, 0));
    assert!(
        (c / c_ref - 1.0).abs() < 0.02,
        "all-far column: {c} m/s against sqrt((K + 4/3 G) / rho) = {c_ref} m/s"
    );
}

#[test]
fn outer_continuum_refuses_bad_keys() {
    let mut cfg = column_config(TargetMode::Continuum, A, N, true);
    cfg.target.continuum_beyond = Some(0.3);
    let e = cfg.validate().unwrap_err().to_string();
    assert!(
        e.contains("target.continuum_beyond") && e.contains("discrete"),
        "{e}"
    );
    let mut cfg = column_config(TargetMode::Discrete, A, N, true);
    cfg.target.continuum_beyond = Some(-1.0);
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("target.continuum_beyond"), "{e}");
    // The heap's measured moduli may be replaced without an outer continuum (they
    // also give the coupling medium), but not in continuum mode.
    let mut cfg = column_config(TargetMode::Discrete, A, N, true);
    cfg.target.continuum_stiffness = Some([0.7, 0.8]);
    cfg.validate().unwrap();
    let mut cfg = column_config(TargetMode::Continuum, A, N, true);
    cfg.target.continuum_stiffness = Some([0.7, 0.8]);
    let e = cfg.validate().unwrap_err().to_string();
    assert!(
        e.contains("target.continuum_stiffness") && e.contains("continuum"),
        "{e}"
    );
    let mut cfg = column_config(TargetMode::Discrete, A, N, true);
    cfg.target.continuum_beyond = Some(0.3);
    cfg.target.continuum_stiffness = Some([1.5, 0.8]);
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("(0, 1]"), "{e}");
    let mut cfg = column_config(TargetMode::Discrete, A, N, true);
    cfg.target.continuum_beyond = Some(0.3);
    cfg.contact.penalty_factor = 50.0;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(
        e.contains("target.continuum_stiffness") && e.contains("50"),
        "{e}"
    );
}

/// The model's layout: heap elements own their four nodes, far elements
/// (centroid beyond the radius) share one node per mesh vertex and follow
/// the heap's; the mass is the same as the all-discrete model's, and no
/// contact pair joins two far elements.
#[test]
fn outer_continuum_shares_nodes_and_keeps_the_mass() {
    use near_field::contact::ContactState;
    use near_field::model::Model;
    let mesh = box_mesh([0.0, 0.0, -0.2], 0.05, [4, 4, 4]);
    let mut cfg = column_config(TargetMode::Discrete, 0.05, 4, true);
    cfg.coupling.radii.clear();
    let heap = Model::build(&cfg, &mesh, &no_impactor());
    let r = 0.15;
    cfg.target.continuum_beyond = Some(r);
    cfg.validate().expect("valid");
    let m = Model::build(&cfg, &mesh, &no_impactor());
    let far_tets: Vec<&[u32; 4]> = (0..mesh.tets.len())
        .filter(|&e| {
            let c = mesh.centroid(e);
            (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() > r
        })
        .map(|e| &mesh.tets[e])
        .collect();
    let n_far = far_tets.len();
    assert!(n_far > 0 && n_far < mesh.tets.len(), "{n_far} far tets");
    assert_eq!(m.bonded, mesh.tets.len() - n_far..mesh.tets.len());
    let mut verts: Vec<u32> = far_tets.iter().flat_map(|t| t.iter().copied()).collect();
    verts.sort_unstable();
    verts.dedup();
    assert_eq!(
        m.n_target_nodes,
        4 * (mesh.tets.len() - n_far) + verts.len(),
        "four nodes per heap tet and one per far vertex"
    );
    for e in 0..m.bonded.start {
        let en = m.elems.nodes[e];
        assert_eq!(
            en,
            [0, 1, 2, 3].map(|k| 4 * e as u32 + k),
            "heap element {e}"
        );
    }
    let total = |m: &Model| m.nodes.mass.iter().sum::<f64>();
    assert!((total(&m) - total(&heap)).abs() < 1e-12 * total(&heap));
    // Factors: the outer continuum's, exactly 1 in the heap.
    let [gk, gg] = cfg.target.outer_moduli(cfg.contact.penalty_factor).unwrap();
    for e in 0..m.n_target_elems {
        let far = m.bonded.contains(&e);
        assert_eq!(m.elems.strain_scale[e], if far { gk } else { 1.0 });
        assert_eq!(m.elems.shear_scale[e], if far { gg } else { 1.0 });
    }
    let mut c = ContactState::new(&m, &cfg.contact);
    c.rebuild(&m, 1e-6);
    assert!(!c.pairs.is_empty());
    assert!(c
        .pairs
        .iter()
        .all(|&(a, b)| !(m.bonded.contains(&(a as usize)) && m.bonded.contains(&(b as usize)))));
    assert!(
        c.pairs
            .iter()
            .any(|&(a, b)| m.bonded.contains(&(a as usize)) != m.bonded.contains(&(b as usize))),
        "no pair across the interface"
    );
}
