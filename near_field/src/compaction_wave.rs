//! The speed of a plane, steady compaction wave from the jump conditions,
//! for the target material of a config: what the plastic move-out of a
//! study should approach on a resolved mesh, with and without the shear
//! strength (`cosim study table1` reports it), and what a piston-driven
//! wave in a column must run at (`tests/verify_waves.rs`).
//!
//! Across a steady front the jump conditions in material coordinates give
//! `U^2 = [sigma_zz] / (rho0 [eps])` (uniaxial strain; `[.]` the jump; the
//! strains are the volumetric strains of the loading curve). The axial
//! stress is `P + (2/3) q`, with `q = sqrt(3 J2)` the equivalent deviatoric
//! stress: elastic uniaxial strain gives `q = 2 G eps`, the strength caps it
//! at `Y(P)`. Two bounds of the state ahead of the front:
//!
//! - **from rest** (`P = 0`): one front carries the whole jump;
//! - **behind the precursor**: the elastic precursor runs ahead (it is
//!   faster whenever `K_trans < K_el`) and leaves the material at the
//!   elastic limit, `(eps_el, P_el)`, with the shear stress of an
//!   uncrushed element (the strength line applies there in both cases);
//!   the plastic front carries the rest. Without shear behind the front
//!   the axial stress jumps by `P - sigma_el`. (Had the precursor no shear
//!   either, this would be the secant of the crush curve from `P_el`, about
//!   `sqrt(K_trans / rho)`: the paper's reference speed.)
//!
//! A decaying spherical pulse is not a steady front, so the pressure peak's
//! move-out need not sit on either bound; the two bounds close up where `P`
//! is many times `P_el`. Each bound is given without shear stress behind
//! the front and with the model's strength at full use; with `Y = 1.5 P`
//! (the default slope) and `G = K_el`, full use means `q = Y` and the
//! second is `sqrt(2)` times the first.

use crate::config::TargetConfig;
use serde::Serialize;

/// The speeds at one peak pressure.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct CompactionWave {
    /// Peak pressure behind the front, Pa.
    pub pressure: f64,
    /// Volumetric strain on the loading curve at that pressure.
    pub eps: f64,
    /// No shear stress, one front from rest, m/s.
    pub acoustic_from_rest: f64,
    /// No shear stress, behind the precursor, m/s.
    pub acoustic_behind_precursor: f64,
    /// The strength at full use, one front from rest, m/s.
    pub strength_from_rest: f64,
    /// The strength at full use, behind the precursor, m/s.
    pub strength_behind_precursor: f64,
}

/// Pressure on the loading curve at strain `eps` (docs/physics.md section 3,
/// paper eq. 1), Pa.
fn loading_pressure(t: &TargetConfig, eps: f64) -> f64 {
    t.eos().loading_pressure(eps)
}

/// Strain on the loading curve at pressure `p` (the curve rises
/// monotonically: bisection to round-off).
fn loading_strain(t: &TargetConfig, p: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, t.eps_fc);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if loading_pressure(t, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The compaction wave of peak pressure `p` (above `P_el`) in the target of
/// `t`; `None` for a pressure at or below the elastic limit or beyond what
/// the loading curve reaches below full compaction.
pub fn compaction_wave(t: &TargetConfig, p: f64) -> Option<CompactionWave> {
    if p.is_nan() || p <= t.p_el || loading_pressure(t, t.eps_fc) < p {
        return None;
    }
    let axial = |p: f64, eps: f64, shear: bool| axial_stress(t, p, eps, shear);
    let eps = loading_strain(t, p);
    let eps_el = t.p_el / t.k_el;
    // Ahead of the front: (axial stress, strain).
    let speed = |shear: bool, (s0, e0): (f64, f64)| {
        ((axial(p, eps, shear) - s0).max(0.0) / (t.density * (eps - e0))).sqrt()
    };
    let (rest, precursor) = ((0.0, 0.0), (axial(t.p_el, eps_el, true), eps_el));
    Some(CompactionWave {
        pressure: p,
        eps,
        acoustic_from_rest: speed(false, rest),
        acoustic_behind_precursor: speed(false, precursor),
        strength_from_rest: speed(true, rest),
        strength_behind_precursor: speed(true, precursor),
    })
}

/// Axial stress of a plane wave state at pressure `p` and strain `eps`,
/// Pa: `P + (2/3) min(Y(P), 2 G eps)` with shear, `P` without.
pub fn axial_stress(t: &TargetConfig, p: f64, eps: f64, shear: bool) -> f64 {
    if shear {
        p + 2.0 / 3.0
            * t.strength()
                .yield_stress(p)
                .min(2.0 * t.shear_modulus * eps)
    } else {
        p
    }
}

/// A piston pushed at `u_piston` (m/s) into the target at rest: the elastic
/// precursor takes the material to the elastic limit (particle velocity
/// `sqrt(sigma_el eps_el / rho)`), the compaction front behind it carries
/// the rest. Returns (precursor speed, precursor particle velocity,
/// compaction front speed, its peak pressure), m/s, m/s, m/s, Pa; `None`
/// when the piston is too slow to crush or so fast the front passes full
/// compaction. `shear`: the strength at full use behind the compaction
/// front (else none there). The precursor's state keeps its shear either
/// way (it does not crush), so without shear behind the front the axial
/// stress jumps by `P - sigma_el`, less than the pressure jump.
pub fn piston_wave(t: &TargetConfig, u_piston: f64, shear: bool) -> Option<(f64, f64, f64, f64)> {
    let rho = t.density;
    let eps_el = t.p_el / t.k_el;
    let s_el = axial_stress(t, t.p_el, eps_el, true);
    let (c_el, u_el) = ((s_el / (rho * eps_el)).sqrt(), (s_el * eps_el / rho).sqrt());
    if u_piston.is_nan() || u_piston <= u_el {
        return None;
    }
    // Particle-velocity jump across the front for a peak pressure p:
    // du = sqrt([sigma] [eps] / rho), rising with p.
    let du = |p: f64| {
        let e = loading_strain(t, p);
        ((axial_stress(t, p, e, shear) - s_el).max(0.0) * (e - eps_el) / rho).sqrt()
    };
    let p_fc = loading_pressure(t, t.eps_fc);
    if du(p_fc) < u_piston - u_el {
        return None;
    }
    let (mut lo, mut hi) = (t.p_el, p_fc);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if du(mid) < u_piston - u_el {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let p = 0.5 * (lo + hi);
    let e = loading_strain(t, p);
    let u = ((axial_stress(t, p, e, shear) - s_el) / (rho * (e - eps_el))).sqrt();
    Some((c_el, u_el, u, p))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn target() -> TargetConfig {
        let cfg: crate::config::NearFieldConfig =
            toml::from_str(include_str!("../../examples/paper_table1/cosim.toml")).unwrap();
        cfg.target
    }

    #[test]
    fn crush_wave_speeds_match_eq_1_inverted_by_hand() {
        // Run 1 of Table 1 (K_trans 7.9 MPa, m 5) at 5 kPa: eq. 1 inverted,
        // eps = eps_el + log10(1 + (P - P_el) m ln10 / K_trans) / m.
        let mut t = target();
        t.k_trans = 7.9e6;
        t.m = 5.0;
        let p = 5.0e3;
        let eps_el = t.p_el / t.k_el;
        let eps =
            eps_el + (1.0 + (p - t.p_el) * t.m * std::f64::consts::LN_10 / t.k_trans).log10() / t.m;
        let w = compaction_wave(&t, p).unwrap();
        assert!((w.eps / eps - 1.0).abs() < 1e-9, "{} against {eps}", w.eps);
        let rho = t.density;
        assert!((w.acoustic_from_rest - (p / (rho * eps)).sqrt()).abs() < 1e-9);
        // Behind the precursor, which keeps Y = 1.5 P_el of shear: the
        // axial stress ahead is 2 P_el.
        let behind = ((p - 2.0 * t.p_el) / (rho * (eps - eps_el))).sqrt();
        assert!((w.acoustic_behind_precursor - behind).abs() < 1e-9);
        // Y = 1.5 P is below 2 G eps here, so the strength is at full use on
        // both sides of either front: sqrt(2) times the shear-free speeds.
        let slope = t.s_max / t.p_smax;
        assert_eq!(slope, 1.5);
        let f = (1.0 + 2.0 / 3.0 * slope).sqrt();
        assert!((w.strength_from_rest / w.acoustic_from_rest - f).abs() < 1e-9);
        let with = ((2.0 * p - 2.0 * t.p_el) / (rho * (eps - eps_el))).sqrt();
        assert!((w.strength_behind_precursor - with).abs() < 1e-9);
        // Pressures without a plastic wave, or beyond full compaction.
        assert!(compaction_wave(&t, 0.5 * t.p_el).is_none());
        assert!(compaction_wave(&t, f64::NAN).is_none());
        assert!(compaction_wave(&t, 1e30).is_none());
    }
}
