//! The linear elastic medium just outside the coupling surface.

use crate::error::{FarFieldError, Result};
use serde::{Deserialize, Serialize};

/// Isotropic linear elastic medium.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Medium {
    /// Lame's first parameter lambda, Pa.
    pub lambda: f64,
    /// Shear modulus mu, Pa.
    pub mu: f64,
    /// Density rho, kg/m^3.
    pub rho: f64,
}

impl Medium {
    /// A medium, checked: mu > 0, rho > 0, lambda + 2 mu / 3 > 0 (positive bulk modulus).
    pub fn new(lambda: f64, mu: f64, rho: f64) -> Result<Self> {
        let ok = lambda.is_finite() && mu.is_finite() && rho.is_finite();
        if !ok || mu <= 0.0 || rho <= 0.0 || lambda + 2.0 * mu / 3.0 <= 0.0 {
            return Err(FarFieldError::Parameter(format!(
                "medium lambda = {lambda} Pa, mu = {mu} Pa, rho = {rho} kg/m^3: need mu > 0, rho > 0 and a positive bulk modulus"
            )));
        }
        Ok(Self { lambda, mu, rho })
    }

    /// From bulk modulus K (Pa), shear modulus G (Pa) and density (kg/m^3).
    pub fn from_bulk_shear(k: f64, g: f64, rho: f64) -> Result<Self> {
        Self::new(k - 2.0 * g / 3.0, g, rho)
    }

    /// P-wave speed alpha = sqrt((lambda + 2 mu) / rho), m/s.
    pub fn alpha(&self) -> f64 {
        ((self.lambda + 2.0 * self.mu) / self.rho).sqrt()
    }

    /// S-wave speed beta = sqrt(mu / rho), m/s.
    pub fn beta(&self) -> f64 {
        (self.mu / self.rho).sqrt()
    }

    /// Poisson's ratio nu = lambda / (2 (lambda + mu)).
    pub fn poisson(&self) -> f64 {
        self.lambda / (2.0 * (self.lambda + self.mu))
    }

    /// The free-surface factor k = lambda / (lambda + 2 mu) of docs/physics.md section 5:
    /// at z = 0, eps_zz = -k (eps_xx + eps_yy).
    pub fn surface_k(&self) -> f64 {
        self.lambda / (self.lambda + 2.0 * self.mu)
    }
}
