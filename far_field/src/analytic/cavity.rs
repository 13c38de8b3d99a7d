//! Static pressurised spherical cavity in a full space (Lame's problem; e.g.
//! Timoshenko and Goodier, Theory of Elasticity, section on thick spherical shells,
//! with the outer radius taken to infinity).
//!
//! Cavity radius a, internal pressure p: u = p a^3 / (4 mu r^2) r_hat,
//! sigma_rr = -p a^3 / r^3, sigma_tt = sigma_pp = p a^3 / (2 r^3). Its equivalent
//! source is the isotropic moment M = pi a^3 p (lambda + 2 mu) / mu (docs/physics.md section 5).

use super::ElasticField;
use crate::medium::Medium;

/// The static cavity field, centred at the origin.
#[derive(Debug, Clone, Copy)]
pub struct StaticCavity {
    /// Cavity radius a, m.
    pub radius: f64,
    /// Internal pressure p, Pa (positive pushes outward).
    pub pressure: f64,
    /// The medium.
    pub medium: Medium,
}

impl StaticCavity {
    /// The isotropic moment pi a^3 p (lambda + 2 mu) / mu, N m.
    pub fn moment(&self) -> f64 {
        let m = &self.medium;
        std::f64::consts::PI * self.radius.powi(3) * self.pressure * (m.lambda + 2.0 * m.mu) / m.mu
    }
}

impl ElasticField for StaticCavity {
    fn displacement(&self, x: [f64; 3], _t: f64) -> [f64; 3] {
        let r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
        let r = r2.sqrt();
        let c = self.pressure * self.radius.powi(3) / (4.0 * self.medium.mu * r2 * r);
        [c * x[0], c * x[1], c * x[2]]
    }

    fn stress(&self, x: [f64; 3], _t: f64) -> [[f64; 3]; 3] {
        let r = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        let q = self.pressure * self.radius.powi(3) / r.powi(3);
        let (srr, stt) = (-q, 0.5 * q);
        let mut s = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let rr = x[i] * x[j] / (r * r);
                s[i][j] = (srr - stt) * rr + if i == j { stt } else { 0.0 };
            }
        }
        s
    }
}
