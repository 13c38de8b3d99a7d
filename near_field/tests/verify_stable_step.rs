//! Verification: the stable step of the contact heap, and the safety limit
//! the stick springs set (`element_stage::largest_stable_safety`).
//!
//! The case is the worst one for a per-element bound: a cube of 6 x 6 x 6
//! cubes of 1 cm, each split into six Kuhn tetrahedra, in discrete mode (every
//! element its own nodes, held to its neighbours by the contact penalty
//! only), so every element has the same stable step and the one global step
//! is at every element's bound. The material is linear elastic
//! (`make_elastic`); the nodes start with a converging velocity (-2 (x - c)
//! per second, at most 6 cm/s) that presses the faces together, plus a
//! pseudo-random part of 5 cm/s that excites the highest modes. Free faces,
//! no gravity, the global step `dt = safety * min dt_e`.
//!
//! Reference: a central-difference scheme is stable for `omega_max dt < 2`
//! (e.g. Belytschko, Liu and Moran, Nonlinear Finite Elements for Continua
//! and Structures, 2000, section 6.3). Above it the highest mode grows by a
//! factor of more than one each step, and within some tens of steps the
//! energy balance fails by more than 50 %; below it the run keeps its
//! energy to a few per cent (the unilateral springs opening and closing
//! between steps cost 1-4 % here). The element bound without stick predicts
//! the critical step at safety 1; the stick springs (`t_r = 1`) at
//! `sqrt((1 + 2 p_f) / (1 + 2 p_f (1 + t_r)))` = 0.72 (`p_f` = 5.5), and
//! the validated limit is `1 / sqrt(1 + t_r)` = 0.707. Measured when this
//! was written: without stick, stable to 0.8 (4 % energy error), 33 % at
//! 0.9, unstable at 1.0; with stick, 2 % at 0.65, 22 % at 0.7, unstable at
//! 0.8. Tolerances: "stable" is an energy error below 10 % over 1,000 steps;
//! "unstable" is a failed energy balance (above 50 %, or the solver's own
//! stop) within them. The safeties tested are 0.8 and 1.2 of the predicted
//! critical value, so the test fails if the prediction is off by 20 %.

mod common;

use common::*;
use near_field::config::TargetMode;

/// Largest relative energy error over `steps` global steps of the heap at
/// `safety` with stick ratio `t_r`; `None` if the balance failed (above 50
/// %) or the solver stopped.
fn heap_energy_error(safety: f64, t_r: f64, steps: u64) -> Option<f64> {
    let mut cfg = base_config();
    make_elastic(&mut cfg);
    cfg.target.mode = TargetMode::Discrete;
    cfg.gravity.enabled = false;
    cfg.sensors.clear();
    cfg.contact.tangential_ratio = t_r;
    let (a, n) = (0.01, 6);
    let mesh = box_mesh([0.0; 3], a, [n, n, n]);
    let centre = 0.5 * n as f64 * a;
    // xorshift64: a fixed pseudo-random sequence, the same on every machine.
    let mut seed = 12345u64;
    let mut noise = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % 1_000_000) as f64 / 1_000_000.0 - 0.5
    };
    let mut s = solver_with(&cfg, &mesh, &no_impactor(), [0.0; 3], |m| {
        for k in 0..m.n_target_nodes {
            let x = m.nodes.x0[k];
            for d in 0..3 {
                m.nodes.v[k][d] = -2.0 * (x[d] - centre) + 0.05 * noise();
            }
        }
    });
    // Set directly: the config's validation would refuse the unstable ones.
    s.safety = safety;
    let e0 = s.energy.total();
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        s.step().ok()?;
        let err = s.energy.relative_error(e0).abs();
        if !err.is_finite() || err > 0.5 {
            return None;
        }
        worst = worst.max(err);
    }
    Some(worst)
}

fn check(t_r: f64, critical: f64) {
    let stable = heap_energy_error(0.8 * critical, t_r, 1000);
    let unstable = heap_energy_error(1.2 * critical, t_r, 1000);
    report_json(
        &format!("verify_stable_step_tr{t_r}"),
        &serde_json::json!({
            "tangential_ratio": t_r, "predicted_critical_safety": critical,
            "energy_error_at_0.8": stable, "energy_error_at_1.2": unstable,
        }),
    );
    let e = stable.unwrap_or(f64::INFINITY);
    assert!(
        e < 0.1,
        "t_r = {t_r}: unstable at safety {:.3} (0.8 of the predicted critical {critical:.3}): energy error {stable:?}",
        0.8 * critical
    );
    assert!(
        unstable.is_none(),
        "t_r = {t_r}: still stable at safety {:.3} (1.2 of the predicted critical {critical:.3}): energy error {unstable:?}",
        1.2 * critical
    );
}

/// Without stick the element bound with the normal springs' factor
/// `1 / sqrt(1 + 2 p_f)` is the heap's critical step within 20 %.
#[test]
fn heap_without_stick_goes_unstable_at_the_element_bound() {
    check(0.0, 1.0);
}

/// With the default stick (`t_r = 1`) the critical safety falls to
/// `sqrt((1 + 2 p_f) / (1 + 2 p_f (1 + t_r)))`, above the validated limit
/// `1 / sqrt(1 + t_r)`.
#[test]
fn stick_springs_lower_the_critical_step_as_predicted() {
    let cfg = base_config();
    let (p_f, t_r) = (cfg.contact.penalty_factor, 1.0);
    let critical = ((1.0 + 2.0 * p_f) / (1.0 + 2.0 * p_f * (1.0 + t_r))).sqrt();
    let limit = near_field::element_stage::largest_stable_safety(t_r);
    assert!(
        limit <= critical,
        "limit {limit} above the critical {critical}"
    );
    check(t_r, critical);
}
