//! Verification, issue item 8: Hertz impact of the bead on an elastic
//! half-space (slow tier: `cargo test --release -p near_field --test
//! verify_hertz -- --ignored --nocapture`; about 60 s in release on 2
//! cores, 18,446 steps).
//!
//! The 30 degree wedge of the 6.3 mm Pyrex bead (rigid: its compliance is
//! 1/E_Pyrex against 1/E_sand, 0.04 % of the total, and it is included in
//! E* below) hits a continuum, linear elastic target (K = G = 10 MPa,
//! E = 22.5 MPa, nu = 0.125) at 1 m/s. Reference: Hertz's impact of
//! elastic spheres (Johnson, Contact Mechanics, 1985, section 11.4),
//! contact duration t = 2.87 (m^2 / (R E*^2 v))^(1/5) with m the bead's mass
//! (the half-space is much heavier), 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2:
//! 0.40 ms here, with a contact radius a = 0.65 mm (a/R = 0.21, small enough
//! for Hertz). The wedge carries 1/12 of both the force and the mass, so the
//! sector model has the same duration.
//!
//! Mesh: graded sector 12 mm deep and wide (18 a; a rigid wall at that
//! distance stiffens the contact by about 0.42 a/D = 2 %, i.e. shortens the
//! duration by under 1 %), h_min = 0.1 mm (a/6.5) growing slowly; the penalty
//! factor is raised to 10 so that the penalty's own compliance (traction
//! over k_n = p M / h) stays a few % of the Hertz approach. Tolerance 10 %
//! (issue). Measured: 3.930e-4 s against 3.988e-4 s (-1.5 %), rebound at
//! 0.990 of the impact speed.
//!
//! The target meets the bead's exact sphere (`contact.bead_surface =
//! "sphere"`, as in the example configs): Hertz's problem is a sphere's. On
//! the faces of the bead's tetrahedra (the code default) the run did not
//! end: as the bead rose, at 0.26 ms, a target element next to the contact
//! was crushed and the stable step fell from 1.6e-8 to 1.3e-11 s (the
//! test ran for over 28 minutes without finishing).

mod common;

use common::*;
use near_field::config::{BeadSurface, ImpactorModel, TargetMode, WallKind};
use near_field::mesh::{generate_sector, generate_sphere_wedge, SectorMeshSpec};

#[test]
#[ignore = "slow tier (about 60 s in release on 2 cores; 16k + 6k tets, 18k steps of 2.1e-8 s): run with --release -- --ignored"]
fn hertz_contact_duration() {
    let mut cfg = base_config();
    make_elastic(&mut cfg);
    cfg.target.mode = TargetMode::Continuum;
    cfg.impactor.model = ImpactorModel::Rigid;
    cfg.impactor.velocity = 1.0;
    cfg.impactor.h = 0.3e-3;
    cfg.contact.penalty_factor = 10.0;
    cfg.contact.friction = 0.0;
    cfg.contact.bead_surface = Some(BeadSurface::Sphere);
    cfg.gravity.enabled = false;
    cfg.boundary.walls = WallKind::Rigid;
    let spec = SectorMeshSpec {
        radius: 0.012,
        depth: 0.012,
        angle_deg: 30.0,
        h_min: 0.1e-3,
        h_max: 1.5e-3,
        growth: 0.08,
        fine_radius: 0.0,
        h_far: 0.0,
    };
    let target = generate_sector(&spec).expect("target mesh");
    let r = cfg.impactor.radius;
    let bead = generate_sphere_wedge(r, 30.0, cfg.impactor.h, [0.0, 0.0, r]).expect("bead");
    let mut s = solver(&cfg, &target, &bead, [0.0; 3]);
    let t = &cfg.target;
    let e_t = 9.0 * t.k_el * t.shear_modulus / (3.0 * t.k_el + t.shear_modulus);
    let nu_t = (3.0 * t.k_el - 2.0 * t.shear_modulus) / (2.0 * (3.0 * t.k_el + t.shear_modulus));
    let i = &cfg.impactor;
    let e_star = 1.0 / ((1.0 - nu_t * nu_t) / e_t + (1.0 - i.poisson * i.poisson) / i.young);
    let m = i.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let t_hertz = 2.87 * (m * m / (r * e_star * e_star * i.velocity)).powf(0.2);
    println!(
        "hertz: {} target tets, {} bead tets, E* = {e_star:.4e} Pa, m = {m:.4e} kg, t_Hertz = {t_hertz:.4e} s, dt = {:.3e} s",
        s.model.n_target_elems,
        s.model.impactor.n_elems,
        s.dt
    );
    let (mut t_start, mut t_end) = (f64::NAN, f64::NAN);
    let mut vz_min = 0.0f64;
    while s.time < 3.0 * t_hertz {
        s.step().expect("stable");
        let touching = s.contact_points > 0;
        if touching && t_start.is_nan() {
            t_start = s.time;
        }
        if !touching && t_start.is_finite() && s.impactor_vz > 0.0 {
            t_end = s.time;
            break;
        }
        vz_min = vz_min.min(s.impactor_vz);
    }
    let dur = t_end - t_start;
    let err = (dur - t_hertz) / t_hertz;
    println!(
        "hertz: contact from {t_start:.4e} to {t_end:.4e} s: duration {dur:.4e} s vs Hertz {t_hertz:.4e} s, error {:+.2} %, rebound speed {:.4} m/s (restitution {:.3}), {} steps",
        100.0 * err,
        s.impactor_vz,
        s.impactor_vz / i.velocity,
        s.step
    );
    report_json(
        "verify_hertz",
        &serde_json::json!({"duration": dur, "hertz": t_hertz, "rel_error": err,
            "rebound_vz": s.impactor_vz, "steps": s.step, "target_tets": s.model.n_target_elems}),
    );
    assert!(
        dur.is_finite(),
        "contact did not end within 3 Hertz durations"
    );
    assert!(err.abs() < 0.10, "duration {dur} vs Hertz {t_hertz}");
}
