//! Compressible neo-Hookean solid for the impactor (Munjiza-style finite-strain
//! elasticity; the paper models the Pyrex bead with "Munjiza's elastic model").
//!
//! Cauchy stress from the deformation gradient `F`, `J = det F`, `B = F F^T`:
//!
//! ```text
//! sigma = mu / J (B - I) + lambda ln(J) / J I
//! ```
//!
//! # Choices (and why)
//!
//! * **Form.** This is the standard compressible neo-Hookean model (strain energy
//!   `mu/2 (tr C - 3) - mu ln J + lambda/2 (ln J)^2`): it is objective (depends on `F`
//!   only through `B`, so a rigid rotation gives zero stress), reduces to linear
//!   elasticity `lambda tr(eps) I + 2 mu eps` for small strain, and its `ln J` term
//!   resists inversion. The bead stays elastic at ~1 km/s into sand (peak contact
//!   pressures of a few hundred MPa against a 64 GPa modulus), so no plasticity or
//!   fracture is modelled.
//! * **Sign.** Tension positive (solid mechanics), like the target's `sigma = s - P I`.
//! * **Inverted elements.** For `J <= 0` (or a non-finite `F`) the stress is undefined;
//!   [`NeoHookean::cauchy`] returns `None` and the caller decides (abort or report).
//! * **Lame constants** from `E` and `nu` with the usual isotropic relations; the P-wave
//!   speed `sqrt((lambda + 2 mu) / rho)` (5.65 km/s for Pyrex) bounds the impactor's
//!   stable step.

use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// Compressible neo-Hookean solid for the impactor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NeoHookean {
    /// Young's modulus `E`, Pa.
    pub young: f64,
    /// Poisson's ratio `nu`, dimensionless (`-1 < nu < 0.5`).
    pub poisson: f64,
    /// Reference (undeformed) density, kg/m^3.
    pub density: f64,
}

impl NeoHookean {
    /// Pyrex (borosilicate glass): `E` 64 GPa, `nu` 0.2, `rho` 2230 kg/m^3 (docs/physics.md
    /// section 1; 0.29 g in a 6.3 mm sphere gives 2215 kg/m^3).
    pub fn pyrex() -> Self {
        Self {
            young: 64.0e9,
            poisson: 0.2,
            density: 2230.0,
        }
    }

    /// Check the parameters; the message names the field and what is valid.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.young.is_finite() && self.young > 0.0) {
            return Err(format!(
                "NeoHookean.young must be finite and > 0 Pa (got {})",
                self.young
            ));
        }
        if !(self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(format!(
                "NeoHookean.poisson must lie in (-1, 0.5) (got {})",
                self.poisson
            ));
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(format!(
                "NeoHookean.density must be finite and > 0 kg/m^3 (got {})",
                self.density
            ));
        }
        Ok(())
    }

    /// Lame constants `(lambda, mu)`, Pa.
    #[inline]
    pub fn lame(&self) -> (f64, f64) {
        let (e, nu) = (self.young, self.poisson);
        let mu = e / (2.0 * (1.0 + nu));
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        (lambda, mu)
    }

    /// Small-strain bulk modulus `lambda + 2 mu / 3`, Pa.
    #[inline]
    pub fn bulk_modulus(&self) -> f64 {
        let (lambda, mu) = self.lame();
        lambda + 2.0 * mu / 3.0
    }

    /// Small-strain P-wave speed `sqrt((lambda + 2 mu) / rho)`, m/s.
    #[inline]
    pub fn p_wave_speed(&self) -> f64 {
        let (lambda, mu) = self.lame();
        ((lambda + 2.0 * mu) / self.density).sqrt()
    }

    /// Small-strain S-wave speed `sqrt(mu / rho)`, m/s.
    #[inline]
    pub fn s_wave_speed(&self) -> f64 {
        (self.lame().1 / self.density).sqrt()
    }

    /// Cauchy stress from the deformation gradient `F`:
    /// `sigma = mu/J (B - I) + lambda ln(J)/J I`, tension positive, Pa.
    /// Returns `None` for `J <= 0` or a non-finite `J` (inverted or blown-up element).
    #[inline]
    pub fn cauchy(&self, f: &Matrix3<f64>) -> Option<Matrix3<f64>> {
        let j = f.determinant();
        if !(j > 0.0 && j.is_finite()) {
            return None;
        }
        let (lambda, mu) = self.lame();
        let inv_j = 1.0 / j;
        let mut sigma = (mu * inv_j) * (f * f.transpose());
        let diag = (lambda * j.ln() - mu) * inv_j;
        sigma[(0, 0)] += diag;
        sigma[(1, 1)] += diag;
        sigma[(2, 2)] += diag;
        Some(sigma)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit, Vector3};

    #[test]
    fn pyrex_constants() {
        // Reference: isotropic relations by hand, E 64 GPa, nu 0.2.
        let m = NeoHookean::pyrex();
        m.validate().unwrap();
        let (lambda, mu) = m.lame();
        assert!((mu - 64.0e9 / 2.4).abs() < 1.0);
        assert!((lambda - 64.0e9 * 0.2 / (1.2 * 0.6)).abs() < 1.0);
        assert!((m.bulk_modulus() - 64.0e9 / 1.8).abs() < 1.0);
        let cp = m.p_wave_speed();
        eprintln!(
            "Pyrex: lambda {lambda:.4e}, mu {mu:.4e}, c_p {cp:.1} m/s, c_s {:.1} m/s",
            m.s_wave_speed()
        );
        assert!((cp - (64.0e9f64 * 0.8 / (1.2 * 0.6 * 2230.0)).sqrt()).abs() < 1e-6);
    }

    #[test]
    fn identity_gives_zero_stress() {
        let s = NeoHookean::pyrex().cauchy(&Matrix3::identity()).unwrap();
        assert_eq!(s, Matrix3::zeros());
    }

    #[test]
    fn small_strain_is_linear_elasticity() {
        // Reference: Hooke's law sigma = lambda tr(eps) I + 2 mu eps; the neo-Hookean
        // stress must agree to first order, so the relative error scales like |H|.
        let m = NeoHookean::pyrex();
        let (lambda, mu) = m.lame();
        let h0 = Matrix3::new(0.3, -0.7, 0.2, 0.5, -0.4, 0.9, -0.1, 0.6, 0.8);
        let mut prev = f64::NAN;
        for &a in &[1e-4f64, 1e-5, 1e-6] {
            let h = h0 * a;
            let eps = 0.5 * (h + h.transpose());
            let lin = Matrix3::identity() * (lambda * eps.trace()) + 2.0 * mu * eps;
            let s = m.cauchy(&(Matrix3::identity() + h)).unwrap();
            let r = (s - lin).norm() / lin.norm();
            eprintln!("neo-Hookean vs Hooke, |H| ~ {a:e}: relative {r:e}");
            assert!(r < 5.0 * a);
            if prev.is_finite() {
                assert!((prev / r - 10.0).abs() < 1.0, "error is second order");
            }
            prev = r;
        }
    }

    #[test]
    fn objectivity() {
        let m = NeoHookean::pyrex();
        let axis = Unit::new_normalize(Vector3::new(1.0, 2.0, -0.5));
        let r = *Rotation3::from_axis_angle(&axis, 1.1).matrix();
        // Pure rotation: zero stress.
        let s = m.cauchy(&r).unwrap();
        eprintln!("pure rotation stress norm {:e} Pa", s.norm());
        assert!(s.norm() < 1e-15 * m.young * 10.0);
        // F = R U: sigma(R U) = R sigma(U) R^T.
        let u = Matrix3::new(1.02, 0.01, 0.0, 0.01, 0.97, 0.005, 0.0, 0.005, 1.01);
        let su = m.cauchy(&u).unwrap();
        let sru = m.cauchy(&(r * u)).unwrap();
        assert!((sru - r * su * r.transpose()).norm() < 1e-12 * su.norm());
    }

    #[test]
    fn inverted_element_is_none() {
        let m = NeoHookean::pyrex();
        let mut f = Matrix3::identity();
        f[(2, 2)] = -0.5;
        assert!(m.cauchy(&f).is_none());
        f[(2, 2)] = 0.0;
        assert!(m.cauchy(&f).is_none());
        f[(2, 2)] = f64::NAN;
        assert!(m.cauchy(&f).is_none());
        // Strong compression stays finite and compressive.
        let s = m.cauchy(&(Matrix3::identity() * 0.5)).unwrap();
        assert!(s.trace() < 0.0 && s.norm().is_finite());
    }

    #[test]
    fn validate_rejects_bad_parameters() {
        let ok = NeoHookean::pyrex();
        for (m, field) in [
            (NeoHookean { young: -1.0, ..ok }, "young"),
            (NeoHookean { poisson: 0.5, ..ok }, "poisson"),
            (
                NeoHookean {
                    poisson: -1.0,
                    ..ok
                },
                "poisson",
            ),
            (NeoHookean { density: 0.0, ..ok }, "density"),
        ] {
            let e = m.validate().unwrap_err();
            assert!(e.contains(&format!("NeoHookean.{field} ")), "{e}");
        }
    }
}
