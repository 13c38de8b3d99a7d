//! The speed of a plane, steady compaction wave from the jump conditions,
//! for the target material of a config: what the plastic move-out of a
//! study should approach on a resolved mesh, with and without the shear
//! strength.
//!
//! Across a steady front into material at rest, mass and momentum give
//! `sigma_zz = rho0 U^2 eps` (uniaxial strain `eps`, the volumetric strain
//! of the loading curve at the peak pressure `P`). The axial stress is
//! `P + (2/3) q`, with `q = sqrt(3 J2)` the equivalent deviatoric stress:
//! elastic uniaxial strain gives `q = 2 G eps`, the strength caps it at
//! `Y(P)`. So
//!
//! - `U_acoustic = sqrt(P / (rho0 eps))`: no shear stress behind the front;
//! - `U_strength = sqrt((P + (2/3) min(Y(P), 2 G eps)) / (rho0 eps))`: the
//!   model's strength at full use. With `Y = 1.5 P` (the default slope)
//!   this is `sqrt(2) U_acoustic`.
//!
//! The paper's Table 1 plastic velocities lie close to `U_acoustic` at the
//! peak pressures our runs reach in the fit window (see the Table 1
//! report), so they say how much shear stress the paper's compaction wave
//! carries: the strength slope is the one the paper leaves open.

use near_field::config::TargetConfig;
use serde::Serialize;

/// The two speeds at one pressure.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct CompactionWave {
    /// Peak pressure behind the front, Pa.
    pub pressure: f64,
    /// Volumetric strain on the loading curve at that pressure.
    pub eps: f64,
    /// Speed without shear stress behind the front, m/s.
    pub acoustic: f64,
    /// Speed with the strength fully used, m/s.
    pub with_strength: f64,
}

/// Pressure on the loading curve at strain `eps` (PHYSICS.md section 3,
/// paper eq. 1), Pa.
fn loading_pressure(t: &TargetConfig, eps: f64) -> f64 {
    t.eos().loading_pressure(eps)
}

/// The compaction wave of peak pressure `p` (> 0) in the target of `t`;
/// `None` for a pressure the loading curve does not reach below full
/// compaction.
pub fn compaction_wave(t: &TargetConfig, p: f64) -> Option<CompactionWave> {
    if p.is_nan() || p <= 0.0 || loading_pressure(t, t.eps_fc) < p {
        return None;
    }
    // The loading curve rises monotonically: bisection to round-off.
    let (mut lo, mut hi) = (0.0, t.eps_fc);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if loading_pressure(t, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let eps = 0.5 * (lo + hi);
    let y = t.strength().yield_stress(p);
    let q = y.min(2.0 * t.shear_modulus * eps);
    Some(CompactionWave {
        pressure: p,
        eps,
        acoustic: (p / (t.density * eps)).sqrt(),
        with_strength: ((p + 2.0 / 3.0 * q) / (t.density * eps)).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn target() -> TargetConfig {
        crate::config_file::parse(
            include_str!("../../examples/paper_table1/cosim.toml"),
            "test",
            std::path::Path::new("."),
        )
        .unwrap()
        .config
        .target
    }

    #[test]
    fn elastic_wave_speeds_are_the_bulk_and_the_capped_p_wave_speed() {
        // Below P_el the loading curve is P = K_el eps: U_acoustic is
        // sqrt(K_el / rho) (107 m/s for the paper's 10 MPa, 880 kg/m^3, the
        // paper's own "acoustic" speed), and with Y = 1.5 P < 2 G eps the
        // axial stress is 2 P: sqrt(2) times that.
        let t = target();
        let w = compaction_wave(&t, 0.5 * t.p_el).unwrap();
        let ca = (t.k_el / t.density).sqrt();
        assert!((w.acoustic / ca - 1.0).abs() < 1e-9, "{w:?}");
        assert!((w.acoustic - 106.6).abs() < 0.1);
        let slope = t.s_max / t.p_smax;
        let want = ((1.0 + 2.0 / 3.0 * slope) * t.k_el / t.density).sqrt();
        assert!((w.with_strength / want - 1.0).abs() < 1e-9, "{w:?}");
    }

    #[test]
    fn crush_wave_speed_matches_the_secant_of_eq_1() {
        // Run 1 of Table 1 (K_trans 7.9 MPa, m 5) at 5 kPa: eq. 1 inverted by
        // hand, eps = eps_el + log10(1 + (P - P_el) m ln10 / K_trans) / m.
        let mut t = target();
        t.k_trans = 7.9e6;
        t.m = 5.0;
        let p = 5.0e3;
        let eps_el = t.p_el / t.k_el;
        let eps =
            eps_el + (1.0 + (p - t.p_el) * t.m * std::f64::consts::LN_10 / t.k_trans).log10() / t.m;
        let w = compaction_wave(&t, p).unwrap();
        assert!((w.eps / eps - 1.0).abs() < 1e-9, "{} against {eps}", w.eps);
        assert!((w.acoustic - (p / (t.density * eps)).sqrt()).abs() < 1e-9);
        // Unreachable pressures are refused.
        assert!(compaction_wave(&t, -1.0).is_none());
        assert!(compaction_wave(&t, 1e30).is_none());
    }
}
