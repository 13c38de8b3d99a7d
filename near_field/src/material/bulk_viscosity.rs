//! Von Neumann-Richtmyer bulk (artificial) viscosity for shock capture.
//!
//! `q = rho h (-div v) (c_lin c + c_quad h (-div v))` for `div v < 0`, else `q = 0`.
//!
//! # Choices (and why)
//!
//! * **Compression only** (docs/physics.md section 2): an expanding element gets no viscous
//!   pressure, so rarefactions are not smeared and no artificial tension appears.
//! * **Linear + quadratic terms.** The quadratic (von Neumann-Richtmyer) term spreads a
//!   shock over a few elements; the linear (Landshoff) term damps the post-shock ringing.
//!   Defaults 0.06 and 1.5 ([`BulkViscosity::standard`]) are the common hydrocode values.
//! * **Units and sign.** `q` is a pressure in Pa, positive in compression, to be *added*
//!   to the EOS pressure: the solver's stress is `sigma = s - (P + q) I`. `c` is the
//!   element's current sound speed and `h` its characteristic length (for a tetrahedron
//!   the same length as in the stable time step is the natural choice).

use serde::{Deserialize, Serialize};

/// Linear and quadratic bulk-viscosity coefficients (both dimensionless).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BulkViscosity {
    /// Linear coefficient `c_lin` (multiplies the sound speed), dimensionless.
    pub c_lin: f64,
    /// Quadratic coefficient `c_quad` (multiplies `h |div v|`), dimensionless.
    pub c_quad: f64,
}

impl Default for BulkViscosity {
    fn default() -> Self {
        Self::standard()
    }
}

impl BulkViscosity {
    /// Common defaults: `c_lin = 0.06`, `c_quad = 1.5`.
    pub fn standard() -> Self {
        Self {
            c_lin: 0.06,
            c_quad: 1.5,
        }
    }

    /// No artificial viscosity.
    pub fn none() -> Self {
        Self {
            c_lin: 0.0,
            c_quad: 0.0,
        }
    }

    /// Check the coefficients (finite, `>= 0`); the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [("c_lin", self.c_lin), ("c_quad", self.c_quad)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "BulkViscosity.{name} must be finite and >= 0 (dimensionless; got {v})"
                ));
            }
        }
        Ok(())
    }

    /// Viscous pressure `q`, Pa (positive = compressive, added to `P`), from the density
    /// `rho` (kg/m^3), sound speed `c` (m/s), element length `h` (m) and velocity
    /// divergence `div_v` (1/s). Zero when `div_v >= 0`.
    #[inline]
    pub fn q(&self, rho: f64, c: f64, h: f64, div_v: f64) -> f64 {
        if div_v >= 0.0 {
            return 0.0;
        }
        let r = -h * div_v; // compression velocity across the element, m/s
        rho * r * (self.c_lin * c + self.c_quad * r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_in_expansion() {
        let bv = BulkViscosity::standard();
        assert_eq!(bv.q(880.0, 160.0, 1e-3, 0.0), 0.0);
        assert_eq!(bv.q(880.0, 160.0, 1e-3, 5.0e3), 0.0);
    }

    #[test]
    fn formula_in_compression() {
        // Reference: q = rho h |div v| (c_lin c + c_quad h |div v|), written out by hand.
        let bv = BulkViscosity::standard();
        assert_eq!((bv.c_lin, bv.c_quad), (0.06, 1.5));
        let (rho, c, h, div) = (880.0, 160.0, 1e-3, -2.0e5);
        // h |div v| = 200 m/s: q = 880 * 200 * (0.06 * 160 + 1.5 * 200) = 54,489,600 Pa
        let q = bv.q(rho, c, h, div);
        assert!((q - 54_489_600.0).abs() < 1e-6, "{q}");
        assert!(q > 0.0);
        // Linear and quadratic parts separately.
        let lin = BulkViscosity { c_quad: 0.0, ..bv };
        assert!((lin.q(rho, c, h, div) - 880.0 * 200.0 * 0.06 * 160.0).abs() < 1e-6);
        let quad = BulkViscosity { c_lin: 0.0, ..bv };
        assert!((quad.q(rho, c, h, div) - 880.0 * 1.5 * 200.0 * 200.0).abs() < 1e-6);
        assert_eq!(BulkViscosity::none().q(rho, c, h, div), 0.0);
    }

    #[test]
    fn validate_rejects_negative() {
        BulkViscosity::standard().validate().unwrap();
        let e = BulkViscosity {
            c_lin: -0.1,
            c_quad: 1.5,
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("BulkViscosity.c_lin "), "{e}");
        let e = BulkViscosity {
            c_lin: 0.1,
            c_quad: f64::NAN,
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("BulkViscosity.c_quad "), "{e}");
    }
}
