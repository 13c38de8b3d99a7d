//! Verification, issue item 5: energy conservation of a frictionless,
//! inviscid, elastic collision in discrete mode.
//!
//! Two cubes of 3 x 3 x 3 Kuhn-split hexes (162 discrete tets each, no
//! rollers, no gravity) with a small gap; the upper one moves down at 1 m/s,
//! slightly off axis, hits the lower one, and the heap of tets rebounds and
//! splays. Friction 0 and viscosity 0 and an elastic material: the exact
//! dynamics conserves kinetic + elastic + penalty energy
//! (`EnergyLedger::total`, see `energy.rs`). Reference: exact conservation
//! for a conservative system; the explicit central-difference scheme
//! conserves a shadow energy whose difference from the true one is O(dt^2)
//! and bounded (symplectic integrator, e.g. Hairer, Lubich & Wanner,
//! Geometric Numerical Integration, ch. IX), so the drift of `total()` over
//! the collision, relative to the initial kinetic energy, must stay small:
//! the tolerance is 1 %. Remaining sources of error are the
//! penalty's dependence on the current geometry (tributary area, altitude),
//! which is not derived from a potential, and the nearest-face switch.

mod common;

use common::*;
use near_field::config::TargetMode;
use near_field::contact::normal_law::NormalLaw;
use near_field::mesh::TetMesh;

/// The contact section of the embedded default (`examples/avgr_pumice/cosim.toml`).
fn default_contact() -> near_field::config::ContactConfig {
    example_config("avgr_pumice").contact
}

/// Run the collision with `law` (the default's otherwise); returns (final
/// ledger, KE0, worst relative drift of `total()`).
fn collide(law: Option<NormalLaw>) -> (near_field::energy::EnergyLedger, f64, f64) {
    let mut cfg = base_config();
    make_elastic(&mut cfg);
    cfg.contact = default_contact();
    if let Some(law) = law {
        cfg.contact.normal_law = law;
    }
    cfg.target.mode = TargetMode::Discrete;
    cfg.contact.friction = 0.0;
    cfg.gravity.enabled = false;
    let a = 0.01;
    let n = 3;
    let side = n as f64 * a;
    let gap = 0.02 * a;
    let lower = box_mesh([0.0, 0.0, -side], a, [n, n, n]);
    let upper = box_mesh([0.3 * a, 0.2 * a, gap], a, [n, n, n]);
    let n_lower_nodes = lower.nodes.len();
    let mut both = TetMesh {
        nodes: lower.nodes.clone(),
        tets: lower.tets.clone(),
        node_tags: lower.node_tags.clone(),
    };
    both.nodes.extend_from_slice(&upper.nodes);
    both.node_tags.extend_from_slice(&upper.node_tags);
    both.tets.extend(
        upper
            .tets
            .iter()
            .map(|t| t.map(|k| k + n_lower_nodes as u32)),
    );
    let speed = 1.0;
    let mut s = solver_with(&cfg, &both, &no_impactor(), [0.0; 3], |m| {
        for nd in 0..m.n_target_nodes {
            if m.nodes.x0[nd][2] > 0.5 * gap {
                m.nodes.v[nd] = [0.0, 0.0, -speed];
            }
        }
    });
    let ke0 = s.energy.kinetic;
    let e0 = s.energy.total();
    let expected_ke0 = 0.5 * cfg.target.density * side.powi(3) * speed * speed;
    assert!((ke0 - expected_ke0).abs() < 1e-9 * expected_ke0);
    // Contact lasts about two transits of a cube at the heap's speed
    // (2 * 0.03 m / ~135 m/s = 0.45 ms); run four times that.
    let t_end = 4.0 * 2.0 * side / (0.8 * p_wave_speed(&cfg));
    let mut worst = 0.0f64;
    let mut max_stored = 0.0f64;
    let mut touched = false;
    while s.time < t_end {
        s.step().expect("stable run");
        let drift = (s.energy.total() - e0) / ke0;
        worst = worst.max(drift.abs());
        max_stored = max_stored.max(s.energy.contact_stored);
        touched |= s.contact_points > 0;
    }
    let ke_end = s.energy.kinetic;
    println!("energy ledger at the end: {:?}", s.energy);
    println!(
        "energy: KE0 = {ke0:.4e} J, worst drift of total() = {:.3e} of KE0 over {} steps (t = {:.3e} s), peak penalty energy {:.3e} J, KE at end {:.4e} J ({:.1} % of KE0), friction dissipated {:.2e} J",
        worst,
        s.step,
        s.time,
        max_stored,
        ke_end,
        100.0 * ke_end / ke0,
        s.energy.friction_dissipated
    );
    report_json(
        "verify_energy",
        &serde_json::json!({"ke0": ke0, "worst_rel_drift": worst, "steps": s.step,
            "peak_contact_stored": max_stored, "ke_end": ke_end}),
    );
    assert!(touched && max_stored > 1e-3 * ke0, "the blocks never met");
    (s.energy, ke0, worst)
}

/// The ledger closes: `total()` (kinetic + internal + contact work + ...)
/// stays within 1 % of KE0 whatever the contact law, because `contact` is
/// the work the contact forces actually did. This checks the bookkeeping
/// and the time integration, not that the contact conserves energy (that is
/// the next test).
#[test]
fn energy_ledger_closes_in_a_frictionless_elastic_collision() {
    for law in [NormalLaw::Total, NormalLaw::Incremental] {
        let (_, _, worst) = collide(Some(law));
        assert!(
            worst < 0.01,
            "{law:?}: ledger drift {worst} of KE0 exceeds 1 %"
        );
    }
}

/// The default's contact conserves energy: once the blocks are apart, the
/// work the frictionless contact absorbed, `contact`, must equal the energy
/// still stored in its springs, `contact_stored`, to 0.5 % of KE0 (a
/// positive remainder is energy it dissipated, a negative one energy it
/// created), and the physical energy at the end, kinetic + elastic (the
/// internal work of the elastic blocks) + stored, must be KE0 to 1 %.
/// Reference: a frictionless penalty contact derived from a potential is
/// conservative; the explicit step adds a bounded O(dt^2) error (see the
/// file's doc). The total law with the area taken as it is at each
/// evaluation created 7.6 % of KE0 here (final KE 106 % of KE0).
#[test]
fn frictionless_elastic_collision_conserves_energy() {
    let (e, ke0, _) = collide(None);
    let irreversible = e.contact - e.contact_stored;
    let physical = e.kinetic + e.internal + e.contact_stored;
    println!(
        "contact work {:.4e} J, stored {:.4e} J: irreversible {:+.3} % of KE0; final KE {:.1} % of KE0, physical energy {:.2} % of KE0",
        e.contact,
        e.contact_stored,
        100.0 * irreversible / ke0,
        100.0 * e.kinetic / ke0,
        100.0 * physical / ke0
    );
    assert_conserved(irreversible, physical, ke0);
}

/// The bead contact with the bead's exact sphere (`contact.bead_surface =
/// "sphere"`, `contact::bead_sphere`; otherwise the default's contact)
/// conserves energy in a gentle bounce: a rigid bead dropped frictionless at
/// 2 m/s on an elastic
/// 30 degree sector of 3 cm (discrete tets of 4-6 mm, rollers on the
/// symmetry planes, rigid walls), no gravity. Once the bead has left the
/// target, the contact's net work less what its springs still store must be
/// within 0.5 % of KE0 and kinetic + elastic + stored within 1 % of KE0
/// (measured: +0.27 % and 99.84 %). Reference: as the test above (a
/// frictionless penalty derived from a potential is conservative; the
/// explicit step adds a bounded O(dt^2) error).
///
/// What it does not reach: at 2 m/s the contact patch is smaller than the
/// spacing of the heap's face points, so the bead's own points carry the
/// contact and the sphere is not touched (the same numbers with
/// `bead_surface = "mesh"`); the sphere's own law is checked in
/// `contact::bead_sphere`'s unit tests. Faster, the contact is not
/// conservative: at 20 and 60 m/s it dissipated 7.7 % and 19.8 % of KE0
/// (11.3 % and 23.3 % on the bead's mesh), the bead still touching the
/// heap after 10 ms; the cause is not known (the ratchet of the stiffness
/// and area, or the springs' entry rule when a point changes pair, are
/// where to look).
#[test]
fn a_gentle_bead_bounce_conserves_energy() {
    let mut cfg = base_config();
    make_elastic(&mut cfg);
    cfg.contact = default_contact();
    cfg.contact.bead_surface = Some(near_field::config::BeadSurface::Sphere);
    assert!(cfg.contact.bead_is_sphere(&cfg.impactor));
    cfg.target.mode = TargetMode::Discrete;
    cfg.contact.friction = 0.0;
    cfg.gravity.enabled = false;
    let spec = near_field::mesh::SectorMeshSpec {
        radius: 0.03,
        depth: 0.03,
        angle_deg: 30.0,
        h_min: 0.004,
        h_max: 0.006,
        growth: 0.1,
        fine_radius: 0.0,
        h_far: 0.0,
    };
    let block = near_field::mesh::generate_sector(&spec).expect("sector mesh");
    let r = cfg.impactor.radius;
    let bead = near_field::mesh::generate_sphere_wedge(r, 30.0, cfg.impactor.h, [0.0, 0.0, r])
        .expect("bead mesh");
    let speed: f64 = std::env::var("SPEED")
        .map(|v| v.parse().unwrap())
        .unwrap_or(2.0);
    let mut s = solver_with(&cfg, &block, &bead, [0.0; 3], |_| {});
    s.launch_impactor(speed, r);
    let ke0 = s.energy.kinetic;
    let e0 = s.energy.total();
    let m_bead = s.model.impactor.mass;
    assert!((ke0 - 0.5 * m_bead * speed * speed).abs() < 1e-9 * ke0);
    let (mut touched, mut max_stored, mut worst) = (false, 0.0f64, 0.0f64);
    let mut left = false;
    let t_end = 1.0e-2;
    while s.time < t_end {
        s.step().expect("stable run");
        max_stored = max_stored.max(s.energy.contact_stored);
        worst = worst.max(((s.energy.total() - e0) / ke0).abs());
        // The heap's elements touch each other throughout: the bead has
        // left when its lowest point is above every target node.
        let imp = &s.model.impactor;
        let bead_low = s.model.nodes.x[imp.first_node..imp.first_node + imp.n_nodes]
            .iter()
            .map(|x| x[2])
            .fold(f64::INFINITY, f64::min);
        let top = s.model.nodes.x[..s.model.n_target_nodes]
            .iter()
            .map(|x| x[2])
            .fold(f64::NEG_INFINITY, f64::max);
        touched |= bead_low < top;
        if touched && bead_low > top + 1e-4 && s.impactor_vz > 0.0 {
            left = true;
            break;
        }
    }
    let e = s.energy;
    let irreversible = e.contact - e.contact_stored;
    let physical = e.kinetic + e.internal + e.contact_stored;
    println!(
        "bead {:.3e} kg at {speed} m/s: rebound {:+.3} m/s after {:.3e} s; contact work {:.4e} J, stored {:.4e} J: irreversible {:+.3} % of KE0; physical energy {:.2} % of KE0; ledger drift {:.2e}",
        m_bead,
        s.impactor_vz,
        s.time,
        e.contact,
        e.contact_stored,
        100.0 * irreversible / ke0,
        100.0 * physical / ke0,
        worst
    );
    assert!(
        touched && max_stored > 1e-3 * ke0,
        "the bead never met the target"
    );
    assert!(left, "the bead had not left the target after {t_end} s");
    assert_conserved(irreversible, physical, ke0);
}

/// What a conservative frictionless contact leaves once the bodies are
/// apart (both conservation tests): the contact's net work less what its
/// springs still store (`irreversible`, J) within 0.5 % of the initial
/// kinetic energy `ke0`, and kinetic + elastic + stored (`physical`, J)
/// within 1 % of it.
fn assert_conserved(irreversible: f64, physical: f64, ke0: f64) {
    assert!(
        irreversible.abs() < 0.005 * ke0,
        "the contact's net work is {:+.3} % of KE0",
        100.0 * irreversible / ke0
    );
    assert!(
        (physical - ke0).abs() < 0.01 * ke0,
        "the energy at the end is {:.2} % of KE0",
        100.0 * physical / ke0
    );
}
