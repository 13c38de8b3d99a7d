//! Verification of the configs' bead contact (`contact.normal_law =
//! "incremental"` with `contact.dynamic_overlap`, `contact.bead_surface =
//! "sphere"`, `target.erosion_stretch`, `target.eroded_nodes = "contact"`
//! with `target.debris_restitution = 0.1`) on a bead impact: Table 1 run 1's
//! material (K_trans 7.9 MPa, m 5, no gravity) in a small sector (12 cm,
//! 3 mm at the impact), 0.25 ms after contact.
//!
//! 1. The bead is stopped where a penetration law puts it. Reference:
//!    Poncelet's law for a sphere of mass `m` and section `A` entering a
//!    medium of density `rho` with drag coefficient `C_d` and resistance
//!    `R`, `depth = m / (2 C_d rho A) ln(1 + C_d rho v^2 / R)`, evaluated in
//!    the test from the case's bead (radius, density, speed) and target
//!    density; with `C_d` 0.5-1.5 (sphere in sand at these speeds) and `R`
//!    1-20 MPa (the crushed pumice's strength, P_Smax = 1 MPa to full
//!    compaction) it gives 1.48-6.44 cm at 980 m/s (the depth falls with
//!    both `C_d` and `R`, so the range's ends are the corners). The bead
//!    must be within that range and slower than 100 m/s at the end.
//! 2. The same criteria reject a contact that does not stop the bead: with
//!    the default total law against the bead's tetrahedra
//!    (`contact.bead_surface = "mesh"`) on this mesh the bead rebounds and
//!    plunges again (measured 8.6 cm deep and 507 m/s at 0.25 ms), so at
//!    least one of them fails there; asserted, so the test is seen to
//!    discriminate.
//! 3. The normal springs do not create energy: the work the contact forces
//!    absorbed is at least what friction and the debris contacts'
//!    unloading dissipated (a spring that gives
//!    back more than it took shows as contact work below the friction; with
//!    the total law and the dynamic penalty this case measured -7 J against
//!    +18 J of friction on a 10.9 J impact). The energy balance closes to
//!    1.5e-2 of the impact energy (the full-size runs: 1.2e-2).

mod common;

use common::*;
use near_field::config::{ErodedNodes, NearFieldConfig};
use near_field::contact::normal_law::NormalLaw;
use near_field::run::build_meshes;

fn bead_case(incremental: bool) -> NearFieldConfig {
    let mut cfg = base_config();
    cfg.gravity.enabled = false;
    cfg.mesh.radius = 0.12;
    cfg.mesh.depth = 0.12;
    cfg.mesh.h_min = 0.003;
    cfg.mesh.growth = 0.25;
    cfg.mesh.h_max = 0.03;
    cfg.target.k_trans = 7.9e6;
    cfg.target.m = 5.0;
    cfg.time.end = 2.5e-4;
    cfg.time.max_level = 14;
    cfg.output.snapshots.clear();
    cfg.coupling.radii = vec![0.08];
    cfg.sensors
        .retain(|s| s.position[2] > -0.11 && s.position[0].hypot(s.position[1]) < 0.11);
    if !incremental {
        // The contact of before: the total law against the bead's
        // tetrahedra. With the bead's sphere the total law stops the bead
        // too (it lets no point through), and without erosion the elements
        // it crushes reach full compaction: the step fell to 1e-11 s (the
        // run would take hours), so the discriminating case keeps the mesh.
        cfg.contact.bead_surface = Some(near_field::config::BeadSurface::Mesh);
    }
    if incremental {
        // The configs' bead contact (`examples/source/cosim.toml`).
        cfg.contact.dynamic_overlap = 0.1;
        cfg.contact.normal_law = NormalLaw::Incremental;
        cfg.contact.bead_surface = Some(near_field::config::BeadSurface::Sphere);
        cfg.target.erosion_stretch = 2.0;
        cfg.target.eroded_nodes = ErodedNodes::Contact;
        cfg.target.debris_restitution = 0.1;
    }
    cfg.validate().expect("valid bead case");
    cfg
}

/// Run the case; returns (bead depth m, bead speed m/s, energy ledger at
/// the end, max energy error).
fn run_bead(cfg: &NearFieldConfig) -> (f64, f64, near_field::energy::EnergyLedger, f64) {
    let meshes = build_meshes(cfg, std::path::Path::new(".")).expect("meshes");
    let mut s = near_field::run::build_solver(cfg, &meshes);
    s.launch_impactor(cfg.impactor.velocity, cfg.impactor.radius);
    s.enable_local_stepping(cfg.time.max_level, cfg.output.sensor_interval);
    let (n0, nn) = (s.model.impactor.first_node, s.model.impactor.n_nodes);
    let z_low = |s: &near_field::solver::Solver| {
        s.model.nodes.x[n0..n0 + nn]
            .iter()
            .map(|x| x[2])
            .fold(f64::INFINITY, f64::min)
    };
    let z0 = z_low(&s);
    let e0 = s.energy.total();
    let mut worst = 0.0f64;
    while s.time < cfg.time.end {
        s.step().expect("stable");
        worst = worst.max((s.energy.total() - e0).abs() / e0);
    }
    (z0 - z_low(&s), s.impactor_vz.abs(), s.energy, worst)
}

/// Poncelet's penetration depth, m (module docs), for the case's bead and
/// target at drag coefficient `cd` and resistance `r` (Pa).
fn poncelet_depth(cfg: &NearFieldConfig, cd: f64, r: f64) -> f64 {
    let b = &cfg.impactor;
    let m = 4.0 / 3.0 * std::f64::consts::PI * b.radius.powi(3) * b.density;
    let a = std::f64::consts::PI * b.radius * b.radius;
    let rho = cfg.target.density;
    m / (2.0 * cd * rho * a) * (1.0 + cd * rho * b.velocity * b.velocity / r).ln()
}

#[test]
fn the_bead_stops_within_poncelet_range_and_the_springs_create_no_energy() {
    let cfg = bead_case(true);
    let (lo, hi) = (
        poncelet_depth(&cfg, 1.5, 20e6),
        poncelet_depth(&cfg, 0.5, 1e6),
    );
    assert!(
        (lo - 0.0148).abs() < 1e-4 && (hi - 0.0644).abs() < 1e-4,
        "Poncelet range {lo:.4}-{hi:.4} m: the case's bead or target changed"
    );
    let stopped = |depth: f64, speed: f64| (lo..=hi).contains(&depth) && speed < 100.0;
    let (depth, speed, en, worst) = run_bead(&cfg);
    println!(
        "incremental law: bead {depth:.4} m deep (Poncelet {lo:.4}-{hi:.4}), {speed:.1} m/s; contact work {:.3} J, friction {:.3} J, debris {:.3} J, max energy error {worst:.2e}",
        en.contact, en.friction_dissipated, en.debris_dissipated
    );
    assert!(
        (lo..=hi).contains(&depth),
        "bead depth {depth:.4} m outside Poncelet's {lo:.4}-{hi:.4} m"
    );
    assert!(speed < 100.0, "bead still at {speed:.0} m/s");
    assert!(
        en.contact >= en.friction_dissipated + en.debris_dissipated,
        "normal springs created {:.3} J",
        en.friction_dissipated + en.debris_dissipated - en.contact
    );
    assert!(worst < 1.5e-2, "energy error {worst:.2e}");
    let (depth_t, speed_t, _, _) = run_bead(&bead_case(false));
    println!("total law: bead {depth_t:.4} m deep, {speed_t:.0} m/s at 0.25 ms");
    assert!(
        !stopped(depth_t, speed_t),
        "the total law passed the stopping criteria ({depth_t:.4} m, {speed_t:.0} m/s): \
         they no longer tell the two laws apart"
    );
}
