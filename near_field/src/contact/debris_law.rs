//! How the contacts of an eroded element's nodes lose energy
//! (`target.debris_restitution`, `target.debris_dissipation`).
//!
//! An eroded element is material crushed past full compaction or torn
//! apart; its nodes stand for loose powder (`target.eroded_nodes =
//! "contact"`). With a restitution `e < 1` a node's contact loses energy in
//! one of two ways:
//!
//! - `"dashpot"` (when the key is absent): a linear spring-dashpot, the
//!   normal force `max(0, f_s - c v_n)` with `f_s` the slot's spring
//!   (its normal law, unchanged), `v_n` the separation speed and
//!   `c = 2 zeta sqrt(k m)`, `k` the slot's stiffness (N/m) and `m` the
//!   node's lumped mass: the DEM contact of Cundall and Strack (1979). The
//!   damping ratio `zeta` is the one whose clamped (never pulling)
//!   spring-dashpot gives a rigid wall's rebound speed `e` times the
//!   impact speed ([`damping_ratio_for_restitution`], the closed form of
//!   Schwager and Poeschel, 2007, Phys. Rev. E 75, 051304, for the
//!   linear contact). The spring itself is what it would be without
//!   damping, so at rest a debris node bears its load at the same depth
//!   as an elastic one, and a vibrating one does not sink.
//! - `"hysteretic"`: a bilinear spring that unloads `1 / e^2` times as
//!   steeply as it loads ([`super::normal_law::hysteretic_force`]). Kept
//!   for comparison: its unloading line leaves a residual overlap at zero
//!   force, so each small load-unload cycle moves the spring's zero
//!   deeper, and a vibrating node ratchets into what it rests on.
//!   Measured (Table 1 run 4 with the bead's sphere, `e = 0.1`), the
//!   elastic pick came at 217 m/s, faster than the continuum's P speed
//!   (162 m/s): debris ploughing through elements ahead of the wave.
//!
//! The dashpot's mass is the node's: exact against the rigid bead, the
//! larger of two effective masses against another target element (whose
//! vertices then see somewhat more damping). Its explicit step: a damped
//! oscillator under central differences is stable for
//! `omega dt <= 2 (sqrt(1 + zeta^2) - zeta)`, so an eroded element's step
//! carries that factor ([`DebrisLaw::step_factor`]). The energy the damping
//! takes, `(f_s - f) v_n dt` per evaluation, is booked as
//! `debris_dissipated`.
//!
//! The restitution. The paper does not model debris, and no measured value
//! exists for lumps of crushed pumice; loose crushed powder is nearly
//! inelastic, and the configs take `e = 0.1` (`zeta` = 1.24). Measured on
//! the embedded default (1 m domain, gravity, 0.1 s), `e` = 0.3 / 0.1 /
//! 0.03: the bead's largest depth 5.78 / 5.79 / 5.88 cm, at 0.1 s 4.83 /
//! 5.26 / 4.91 cm moving at +0.13 / +0.03 / +0.12 m/s, M0 67.8 / 70.2 /
//! 70.8 N m, energy error 4.1 / 3.8 / 5.9e-3, time loop 85 / 138 / 227 s
//! (the step factor above: 0.62 / 0.35 / 0.18). With `e = 1` (elastic
//! debris) on the bead's sphere the bead was thrown out of its crater.
//! On Table 1's base the elastic picks move with `e` by more than their
//! error bars (run 4: 164 m/s at 0.1, 184 at 0.3), a property of the 10 %
//! pick (`examples/paper_table1/README.md`).

use crate::config::DebrisDissipation;

/// The loss law of a debris node's contacts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DebrisLaw {
    /// No loss: elastic springs as every other contact (`e = 1`).
    Elastic,
    /// The bilinear unloading: the spring unloads `unload = 1 / e^2` times
    /// as steeply as it loads, dimensionless.
    Hysteretic {
        /// Unloading over loading slope, > 1.
        unload: f64,
    },
    /// The spring-dashpot of damping ratio `damping_ratio`, dimensionless.
    Dashpot {
        /// `c / (2 sqrt(k m))`, > 0.
        damping_ratio: f64,
    },
}

impl DebrisLaw {
    /// The law for restitution `e` in (0, 1] dissipated as `how`.
    pub fn new(how: DebrisDissipation, e: f64) -> Self {
        if e >= 1.0 {
            return DebrisLaw::Elastic;
        }
        match how {
            DebrisDissipation::Hysteretic => DebrisLaw::Hysteretic {
                unload: 1.0 / (e * e),
            },
            DebrisDissipation::Dashpot => DebrisLaw::Dashpot {
                damping_ratio: damping_ratio_for_restitution(e),
            },
        }
    }

    /// Does it lose energy?
    pub fn dissipative(&self) -> bool {
        *self != DebrisLaw::Elastic
    }

    /// The unloading over loading slope of the spring: `1 / e^2` with the
    /// hysteretic law, 1 otherwise.
    pub fn unload(&self) -> f64 {
        match *self {
            DebrisLaw::Hysteretic { unload } => unload,
            _ => 1.0,
        }
    }

    /// The factor on an eroded element's stable step: `sqrt(1 + zeta^2) -
    /// zeta` with the dashpot (module docs); 1 otherwise (the hysteretic
    /// law's steeper unloading line is left as it was measured).
    pub fn step_factor(&self) -> f64 {
        match *self {
            DebrisLaw::Dashpot { damping_ratio: z } => (1.0 + z * z).sqrt() - z,
            _ => 1.0,
        }
    }
}

/// The rebound speed over the impact speed of a mass on a linear spring
/// and dashpot of damping ratio `z` (>= 0) against a rigid wall, the force
/// never pulling: the mass leaves when `k x + c v` first reaches 0, before
/// the spring is back at its length (Schwager and Poeschel 2007, with
/// `omega = 1`). Underdamped: `x = e^{-z t} sin(s t) / s`, `s =
/// sqrt(1 - z^2)`, leaving at `s t = atan2(2 z s, 2 z^2 - 1)`; critical
/// (`z = 1`): `e^{-2}`; overdamped: roots `r = -z +- q`, `q = sqrt(z^2 -
/// 1)`, leaving at `t = ln((2 z^2 - 1 + 2 z q) / (2 z^2 - 1 - 2 z q)) / (2
/// q)`.
pub fn restitution_of_damping_ratio(z: f64) -> f64 {
    if z <= 0.0 {
        return 1.0;
    }
    if (z - 1.0).abs() < 1e-9 {
        return (-2.0f64).exp();
    }
    if z < 1.0 {
        let s = (1.0 - z * z).sqrt();
        let th = (2.0 * z * s).atan2(2.0 * z * z - 1.0);
        (-z * th / s).exp() * (th.cos() - z / s * th.sin()).abs()
    } else {
        let q = (z * z - 1.0).sqrt();
        let (r1, r2) = (-z + q, -z - q);
        let b = 2.0 * z * z - 1.0;
        let t = ((b + 2.0 * z * q) / (b - 2.0 * z * q)).ln() / (2.0 * q);
        (r1 * (r1 * t).exp() - r2 * (r2 * t).exp()).abs() / (2.0 * q)
    }
}

/// The damping ratio whose clamped spring-dashpot has restitution `e` in
/// (0, 1): the inverse of [`restitution_of_damping_ratio`] (which falls
/// monotonically from 1 at `z = 0` towards 0), by bisection on `ln z` to
/// round-off.
pub fn damping_ratio_for_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (1e-12f64.ln(), 1e6f64.ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if restitution_of_damping_ratio(mid.exp()) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without the clamp the underdamped restitution is `exp(-z pi / s)`;
    /// the clamp makes the mass leave earlier and faster. At small `z` the
    /// two agree to first order; the critical value is `e^{-2}` (the limit
    /// of both branches).
    #[test]
    fn restitution_closed_form_limits() {
        let z = 1e-3;
        let free = (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
        assert!((restitution_of_damping_ratio(z) - free).abs() < 1e-5);
        let c = (-2.0f64).exp();
        for dz in [1e-6, -1e-6] {
            assert!((restitution_of_damping_ratio(1.0 + dz) - c).abs() < 1e-5);
        }
        let mut last = 1.0;
        for i in 1..200 {
            let e = restitution_of_damping_ratio(i as f64 * 0.025);
            assert!(e < last, "not monotone at z {}", i as f64 * 0.025);
            last = e;
        }
    }

    /// The closed form against a direct integration: a unit mass on a unit
    /// spring and dashpot `2 z`, hitting a wall at speed 1, integrated by
    /// fourth-order Runge-Kutta at `dt = 1e-4` until the force
    /// `x + 2 z v` falls to zero (the wall cannot pull). Agreement to 1e-6
    /// (the step's error at RK4 order plus the crossing's interpolation).
    #[test]
    fn restitution_matches_direct_integration() {
        for z in [0.05, 0.3, 0.7, 1.0, 1.3, 2.5] {
            let f = |x: f64, v: f64| -(x + 2.0 * z * v);
            let (mut x, mut v) = (0.0f64, 1.0f64);
            let dt = 1e-4;
            loop {
                let (k1x, k1v) = (v, f(x, v));
                let (k2x, k2v) = (
                    v + 0.5 * dt * k1v,
                    f(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v),
                );
                let (k3x, k3v) = (
                    v + 0.5 * dt * k2v,
                    f(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v),
                );
                let (k4x, k4v) = (v + dt * k3v, f(x + dt * k3x, v + dt * k3v));
                let xn = x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
                let vn = v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
                let (g0, g1) = (x + 2.0 * z * v, xn + 2.0 * z * vn);
                if g1 <= 0.0 && g0 > 0.0 {
                    let s = g0 / (g0 - g1);
                    let vc = v + s * (vn - v);
                    let e = restitution_of_damping_ratio(z);
                    assert!((vc.abs() - e).abs() < 1e-6, "z {z}: {} vs {e}", vc.abs());
                    break;
                }
                (x, v) = (xn, vn);
            }
        }
    }

    #[test]
    fn damping_ratio_inverts_restitution() {
        for e in [0.9, 0.5, 0.2, 0.1353, 0.1, 0.05, 0.01] {
            let z = damping_ratio_for_restitution(e);
            assert!((restitution_of_damping_ratio(z) - e).abs() < 1e-12, "e {e}");
        }
        assert_eq!(
            DebrisLaw::new(DebrisDissipation::Dashpot, 1.0),
            DebrisLaw::Elastic
        );
        let h = DebrisLaw::new(DebrisDissipation::Hysteretic, 0.5);
        assert_eq!(h.unload(), 4.0);
        assert_eq!(h.step_factor(), 1.0);
    }
}
