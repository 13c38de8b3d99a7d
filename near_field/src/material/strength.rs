//! Pressure-dependent strength (deviatoric response of the target) with radial return.
//!
//! Yield criterion (docs/physics.md section 3, paper Figure 1 right): the von Mises equivalent
//! stress `sqrt(3 J2)`, `J2 = s:s / 2`, must not exceed
//!
//! ```text
//! Y(P) = S_c + (S_max - S_c) P / P_Smax   for P <  P_Smax
//! Y(P) = S_max                            for P >= P_Smax
//! ```
//!
//! # Choices (and why)
//!
//! * **`S_max` default.** The paper gives `P_Smax` (1 MPa in the final model) but not
//!   `S_max`. [`Strength::pumice_paper`] sets the slope `S_max / P_Smax = 1.5`, the
//!   Mohr-Coulomb slope in `sqrt(3 J2)`-`P` space for a friction angle of about 37 degrees
//!   (`tan 37 deg = 0.75`, the paper's Coulomb coefficient; the Drucker-Prager cone through
//!   the Mohr-Coulomb compression meridian has slope `6 sin phi / (3 - sin phi)` = 1.51):
//!   `S_max = 1.5 MPa`.
//! * **`S_c = 0`** for cohesionless sand, as in the paper, so a pressure-free element has
//!   no shear strength.
//! * **Tension.** The EOS never returns `P < 0`, but a caller may pass a negative mean
//!   stress. The line is then continued into tension and clipped at zero: `Y >= 0`
//!   always, i.e. tension cut-off at `P = -S_c P_Smax / (S_max - S_c)`.
//! * **Return mapping.** Radial return (the deviator is scaled onto the yield surface,
//!   direction kept) is exact for a von Mises surface at fixed `P`; it treats the
//!   pressure as given (non-associated: no plastic volume change, the EOS owns the
//!   volume), which is the usual choice for hydrocodes of this type.

use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// Pressure-dependent strength: `Y(P) = S_c + (S_max - S_c) P / P_Smax` for
/// `P < P_Smax`, `S_max` above.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Strength {
    /// Cohesion `S_c`: yield stress at zero pressure, Pa.
    pub s_c: f64,
    /// Saturation yield stress `S_max` (reached at `P_Smax`), Pa.
    pub s_max: f64,
    /// Pressure `P_Smax` at which the yield stress saturates, Pa.
    pub p_smax: f64,
}

/// Second invariant `J2 = s:s / 2` of a deviatoric (symmetric, traceless) stress, Pa^2.
#[inline]
pub fn j2(s: &Matrix3<f64>) -> f64 {
    0.5 * s.norm_squared()
}

/// Von Mises equivalent stress `sqrt(3 J2)`, Pa.
#[inline]
pub fn equivalent_stress(s: &Matrix3<f64>) -> f64 {
    (1.5 * s.norm_squared()).sqrt()
}

impl Strength {
    /// The paper's final model: `S_c = 0`, `P_Smax = 1 MPa`, `S_max = 1.5 P_Smax`
    /// (slope 1.5, Mohr-Coulomb for 37 degrees; the paper does not give `S_max`).
    pub fn pumice_paper() -> Self {
        let p_smax = 1.0e6;
        Self {
            s_c: 0.0,
            s_max: 1.5 * p_smax,
            p_smax,
        }
    }

    /// Check the parameters; the message names the field and what is valid.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.s_c.is_finite() && self.s_c >= 0.0) {
            return Err(format!(
                "Strength.s_c must be finite and >= 0 Pa (got {})",
                self.s_c
            ));
        }
        if !(self.s_max.is_finite() && self.s_max >= self.s_c) {
            return Err(format!(
                "Strength.s_max must be finite and >= s_c ({} Pa) (got {})",
                self.s_c, self.s_max
            ));
        }
        if !(self.p_smax.is_finite() && self.p_smax > 0.0) {
            return Err(format!(
                "Strength.p_smax must be finite and > 0 Pa (got {})",
                self.p_smax
            ));
        }
        Ok(())
    }

    /// Yield stress `Y(P)`, Pa (never negative; see the module docs for `P < 0`).
    #[inline]
    pub fn yield_stress(&self, p: f64) -> f64 {
        if p >= self.p_smax {
            self.s_max
        } else {
            (self.s_c + (self.s_max - self.s_c) * (p / self.p_smax)).max(0.0)
        }
    }

    /// Radial return: scales the deviatoric stress `s` (symmetric, traceless) so that
    /// `sqrt(3 J2) <= Y(p)`. Returns true when it yielded (`s` changed). A state on the
    /// surface is elastic; with `Y = 0` the deviator is set to zero.
    #[inline]
    pub fn radial_return(&self, s: &mut Matrix3<f64>, p: f64) -> bool {
        let y = self.yield_stress(p);
        let seq2 = 1.5 * s.norm_squared();
        if seq2 <= y * y {
            return false;
        }
        if y > 0.0 {
            *s *= y / seq2.sqrt();
        } else {
            s.fill(0.0);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deviator(m: Matrix3<f64>) -> Matrix3<f64> {
        let s = 0.5 * (m + m.transpose());
        s - Matrix3::identity() * (s.trace() / 3.0)
    }

    #[test]
    fn paper_values_and_shape() {
        // Reference: docs/physics.md section 3 (P_Smax 1 MPa, S_c 0, slope 1.5 default).
        let st = Strength::pumice_paper();
        st.validate().unwrap();
        assert_eq!(st.s_c, 0.0);
        assert_eq!(st.p_smax, 1.0e6);
        assert_eq!(st.s_max, 1.5e6);
        assert_eq!(st.yield_stress(0.0), 0.0, "no strength without pressure");
        assert_eq!(st.yield_stress(-10.0), 0.0);
        assert_eq!(st.yield_stress(2.0e5), 1.5 * 2.0e5);
        for &p in &[1.0e6, 1.0000001e6, 3.0e6, 1.0e9] {
            assert_eq!(st.yield_stress(p), 1.5e6, "saturated at {p}");
        }
        // Continuous at P_Smax.
        assert!((st.yield_stress(1.0e6 * (1.0 - 1e-12)) - 1.5e6).abs() < 1e-5);
        // With cohesion: tension cut-off.
        let c = Strength { s_c: 1.0e3, ..st };
        assert_eq!(c.yield_stress(0.0), 1.0e3);
        assert!(c.yield_stress(-5.0e2) > 0.0);
        assert_eq!(c.yield_stress(-1.0e4), 0.0);
    }

    #[test]
    fn radial_return_lands_on_surface_keeping_direction() {
        let st = Strength::pumice_paper();
        let mut worst: f64 = 0.0;
        for (k, &p) in [1.0e3, 2.5e5, 1.0e6, 5.0e6].iter().enumerate() {
            let base = deviator(Matrix3::new(
                3.0,
                -1.0,
                0.5,
                2.0,
                -2.0,
                0.25,
                0.7,
                1.1,
                4.0 + k as f64,
            ));
            let y = st.yield_stress(p);
            let mut s = base * (10.0 * y / equivalent_stress(&base));
            let before = s;
            assert!(st.radial_return(&mut s, p));
            let r = (equivalent_stress(&s) - y).abs() / y;
            worst = worst.max(r);
            // Same direction: s = lambda * before with 0 < lambda < 1.
            let lambda = s.dot(&before) / before.norm_squared();
            assert!(lambda > 0.0 && lambda < 1.0);
            assert!((s - before * lambda).norm() <= 1e-14 * s.norm());
            assert!(s.trace().abs() <= 1e-12 * s.norm());
        }
        eprintln!("radial return: worst |sqrt(3 J2) - Y| / Y = {worst:e}");
        assert!(worst <= 1e-12);
    }

    #[test]
    fn elastic_state_untouched() {
        let st = Strength::pumice_paper();
        let p = 2.0e5;
        let base = deviator(Matrix3::new(1.0, 2.0, 0.0, 2.0, -1.0, 0.3, 0.0, 0.3, 0.5));
        let mut s = base * (0.5 * st.yield_stress(p) / equivalent_stress(&base));
        let before = s;
        assert!(!st.radial_return(&mut s, p));
        assert_eq!(s, before);
    }

    #[test]
    fn zero_pressure_removes_deviator() {
        let st = Strength::pumice_paper();
        let mut s = deviator(Matrix3::new(1.0, 2.0, 0.0, 2.0, -1.0, 0.3, 0.0, 0.3, 0.5));
        assert!(st.radial_return(&mut s, 0.0));
        assert_eq!(s, Matrix3::zeros());
        let mut z = Matrix3::zeros();
        assert!(!st.radial_return(&mut z, 0.0), "zero deviator is elastic");
    }

    #[test]
    fn j2_of_pure_shear() {
        // Pure shear tau: J2 = tau^2, sqrt(3 J2) = sqrt(3) tau (textbook von Mises).
        let tau = 7.0;
        let s = Matrix3::new(0.0, tau, 0.0, tau, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!((j2(&s) - tau * tau).abs() < 1e-12);
        assert!((equivalent_stress(&s) - 3f64.sqrt() * tau).abs() < 1e-12);
    }

    #[test]
    fn validate_rejects_bad_parameters() {
        let ok = Strength::pumice_paper();
        for (st, field) in [
            (Strength { s_c: -1.0, ..ok }, "s_c"),
            (Strength { s_max: -1.0, ..ok }, "s_max"),
            (
                Strength {
                    s_c: 2.0e6,
                    s_max: 1.0e6,
                    ..ok
                },
                "s_max",
            ),
            (Strength { p_smax: 0.0, ..ok }, "p_smax"),
            (
                Strength {
                    p_smax: f64::INFINITY,
                    ..ok
                },
                "p_smax",
            ),
        ] {
            let msg = st.validate().expect_err(field);
            assert!(msg.contains(&format!("Strength.{field} ")), "{msg}");
        }
    }
}
