//! The equivalent point source of one time sample, by the representation theorem
//! (docs/physics.md section 5):
//!
//! ```text
//! F_i  = - integral_S sigma_ij nu_j dS
//! M_pq =   integral_S [ lambda delta_pq u_k nu_k + mu (u_p nu_q + u_q nu_p)
//!                       - (x_q - x0_q) sigma_pj nu_j ] dS
//! ```
//!
//! Conventions: stress tension-positive, so the traction T = sigma . nu is the force
//! per area that the outside exerts across S; nu points away from the source.
//!
//! Physics notes:
//! - In statics the integrands are divergence free outside the source
//!   (d_l(c_pqkl u_k) = sigma_pq = d_j(x_q sigma_pj)), so F and M do not depend on S;
//!   in dynamics the enclosed inertia adds terms of relative size (omega R / c)^2,
//!   so S must be small against the wavelengths of interest. For a spherical source
//!   on a sphere of radius R this evaluates to M(t) - R^2/(6 alpha^2) M''(t) + ...,
//!   i.e. the formula already undoes the travel time to S to first order: the result
//!   is the source at x0 at time t.
//! - The antisymmetric part of the integral is kept as a diagnostic: it vanishes when
//!   the enclosed body is in rotational equilibrium, so a large value flags bad data.
//! - The effective surface source (for a source at the free surface, where
//!   eps_xz = eps_yz = 0 and eps_zz = -k (eps_xx + eps_yy), k = lambda / (lambda + 2 mu))
//!   is F with M_xx - k M_zz, M_yy - k M_zz, M_xy. The free-surface disk that closes
//!   a half-space surface would add lambda u_z to M_xx and M_yy and (lambda + 2 mu) u_z
//!   to M_zz (integrated), which cancels exactly in M_xx - k M_zz: the effective
//!   surface source does not depend on the closure, which is why the half-space
//!   surface may be left open.

use crate::error::{FarFieldError, Result};
use crate::medium::Medium;
use crate::surface::SurfaceGeometry;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The equivalent source of one time sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SourceSample {
    /// Equivalent point force F, N.
    pub force: [f64; 3],
    /// Symmetric part of the moment tensor M, N m (row p, column q).
    pub moment: [[f64; 3]; 3],
    /// Antisymmetric part (M - M^T) / 2 of the integral, N m (a diagnostic).
    pub antisymmetric: [[f64; 3]; 3],
}

/// The effective source of a point source at the free surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurfaceSource {
    /// Force, N (unchanged).
    pub force: [f64; 3],
    /// M_xx - k M_zz, N m.
    pub mxx: f64,
    /// M_yy - k M_zz, N m.
    pub myy: f64,
    /// M_xy, N m.
    pub mxy: f64,
}

/// 3x3 array from a nalgebra matrix.
pub fn to_array(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    let mut a = [[0.0; 3]; 3];
    for p in 0..3 {
        for q in 0..3 {
            a[p][q] = m[(p, q)];
        }
    }
    a
}

/// nalgebra matrix from a 3x3 array.
pub fn from_array(a: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|p, q| a[p][q])
}

impl SourceSample {
    /// The moment tensor as a matrix, N m.
    pub fn moment_matrix(&self) -> Matrix3<f64> {
        from_array(&self.moment)
    }

    /// |antisymmetric| / |symmetric| (Frobenius norms); 0 when M is zero.
    pub fn antisymmetry_ratio(&self) -> f64 {
        let s = self.moment_matrix().norm();
        let a = from_array(&self.antisymmetric).norm();
        if s > 0.0 {
            a / s
        } else {
            0.0
        }
    }

    /// The effective surface source for a medium with k = lambda / (lambda + 2 mu).
    pub fn surface_source(&self, medium: &Medium) -> SurfaceSource {
        surface_source(&self.force, &self.moment, medium)
    }
}

/// The effective surface source F, M_xx - k M_zz, M_yy - k M_zz, M_xy.
pub fn surface_source(force: &[f64; 3], m: &[[f64; 3]; 3], medium: &Medium) -> SurfaceSource {
    let k = medium.surface_k();
    SurfaceSource {
        force: *force,
        mxx: m[0][0] - k * m[2][2],
        myy: m[1][1] - k * m[2][2],
        mxy: m[0][1],
    }
}

/// Check that a per-face field has one finite vector per face.
pub(crate) fn check_field(what: &'static str, v: &[[f64; 3]], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(FarFieldError::Shape(format!(
            "{what} has {} faces, the surface has {n}",
            v.len()
        )));
    }
    if let Some(f) = v.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
        return Err(FarFieldError::NotFinite {
            what,
            face: f,
            value: v[f].to_vec(),
        });
    }
    Ok(())
}

/// The equivalent force and moment tensor at x0 of one time sample.
///
/// `traction` (Pa, sigma . nu) and `displacement` (m) are sampled at the face
/// centroids of `geom` (the sector's faces for a sector surface). Errors on a
/// length mismatch or a non-finite sample (naming the face).
pub fn source_sample(
    geom: &SurfaceGeometry,
    medium: &Medium,
    traction: &[[f64; 3]],
    displacement: &[[f64; 3]],
) -> Result<SourceSample> {
    let n = geom.len();
    check_field("traction", traction, n)?;
    check_field("displacement", displacement, n)?;
    let x0 = Vector3::from(geom.x0());
    let (lambda, mu) = (medium.lambda, medium.mu);
    let mut f = Vector3::zeros();
    let mut m = Matrix3::zeros();
    for i in 0..n {
        let a = geom.areas()[i];
        let nu = Vector3::from(geom.normals()[i]);
        let t = Vector3::from(traction[i]);
        let u = Vector3::from(displacement[i]);
        let r = Vector3::from(geom.centroids()[i]) - x0;
        f -= t * a;
        let un = u.dot(&nu);
        let sym = u * nu.transpose() + nu * u.transpose();
        m += (Matrix3::identity() * (lambda * un) + sym * mu - t * r.transpose()) * a;
    }
    let f = geom.rotate_vector(&f);
    let m = geom.rotate_tensor(&m);
    let sym = (m + m.transpose()) * 0.5;
    let anti = (m - m.transpose()) * 0.5;
    Ok(SourceSample {
        force: [f.x, f.y, f.z],
        moment: to_array(&sym),
        antisymmetric: to_array(&anti),
    })
}
