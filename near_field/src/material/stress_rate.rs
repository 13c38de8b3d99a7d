//! Objective update of the deviatoric stress (hypoelastic, constant-strain element).
//!
//! Over a step `dt` with velocity gradient `L` (`D = sym L`, `W = skew L`):
//!
//! * [`StressRate::Jaumann`] (default, [`jaumann_update`]): forward Euler on the Jaumann
//!   rate, `s += dt (2 G dev(D) + W s - s W)`. Cheapest (two 3x3 products); under a pure
//!   rigid rotation it preserves `J2` only to second order in `W dt`.
//! * [`StressRate::HughesWinget`] ([`hughes_winget_update`]): the incrementally objective
//!   update of Hughes and Winget (1980), `s <- Q s Q^T + 2 G dt dev(D)` with the exact
//!   rotation `Q = (I - W dt/2)^-1 (I + W dt/2)` (Cayley transform, orthogonal for any
//!   `dt`), so a rigid rotation leaves `J2` unchanged to rounding whatever the spin. It
//!   costs four 3x3 products; worth it where elements spin fast (ejecta).
//!
//! A Green-Naghdi rate is not offered: it needs the polar decomposition of the
//! deformation gradient, which the per-element update (given only `L`) does not have.
//!
//! Sign convention: `s` is the deviator of the solid-mechanics (tension-positive) Cauchy
//! stress `sigma = s - P I`; `G` is the shear modulus in Pa, `L` in 1/s, `dt` in s.
//! Both updates keep `s` symmetric and traceless when it was (up to rounding).

use nalgebra::Matrix3;

pub use crate::config::StressRate;

impl StressRate {
    /// Update `s` over `dt` with the chosen rate.
    #[inline]
    pub fn update(self, s: &mut Matrix3<f64>, l: &Matrix3<f64>, g: f64, dt: f64) {
        match self {
            StressRate::Jaumann => jaumann_update(s, l, g, dt),
            StressRate::HughesWinget => hughes_winget_update(s, l, g, dt),
        }
    }
}

/// Deviatoric part of the symmetric part of `l`, `dev(sym L)`.
#[inline]
pub fn dev_sym(l: &Matrix3<f64>) -> Matrix3<f64> {
    let mut d = 0.5 * (l + l.transpose());
    let m = d.trace() / 3.0;
    d[(0, 0)] -= m;
    d[(1, 1)] -= m;
    d[(2, 2)] -= m;
    d
}

/// Objective (Jaumann) update of the deviatoric stress over `dt`:
/// `s += dt (2 G dev(D) + W s - s W)`, `D = sym(L)`, `W = skew(L)`.
#[inline]
pub fn jaumann_update(s: &mut Matrix3<f64>, l: &Matrix3<f64>, g: f64, dt: f64) {
    let w = 0.5 * (l - l.transpose());
    let ws = w * *s;
    // For symmetric s and skew W, s W = -(W s)^T, so W s - s W = W s + (W s)^T.
    *s += dt * (2.0 * g * dev_sym(l) + ws + ws.transpose());
}

/// Hughes-Winget update: `s <- Q s Q^T + 2 G dt dev(D)` with the Cayley rotation
/// `Q = (I - W dt/2)^-1 (I + W dt/2)`.
#[inline]
pub fn hughes_winget_update(s: &mut Matrix3<f64>, l: &Matrix3<f64>, g: f64, dt: f64) {
    let q = cayley_rotation(l, dt);
    *s = q * *s * q.transpose() + (2.0 * g * dt) * dev_sym(l);
}

/// `Q = (I - A)^-1 (I + A)` with `A = skew(L) dt / 2`, in closed form
/// `Q = I + 2 (A + A^2) / (1 + |a|^2)`, `a` the axial vector of `A`.
#[inline]
pub fn cayley_rotation(l: &Matrix3<f64>, dt: f64) -> Matrix3<f64> {
    let a = (0.25 * dt) * (l - l.transpose());
    let a2 = a * a;
    // |a|^2 = -tr(A^2) / 2 for a skew matrix.
    let axial2 = -0.5 * a2.trace();
    Matrix3::identity() + (2.0 / (1.0 + axial2)) * (a + a2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_deviator() -> Matrix3<f64> {
        let m = Matrix3::new(3.0, 1.0, -0.5, 1.0, -2.0, 0.7, -0.5, 0.7, -1.0);
        m - Matrix3::identity() * (m.trace() / 3.0)
    }

    fn spin(wx: f64, wy: f64, wz: f64) -> Matrix3<f64> {
        Matrix3::new(0.0, -wz, wy, wz, 0.0, -wx, -wy, wx, 0.0)
    }

    /// Exact rotation exp(W t) by Rodrigues' formula (reference for the tests).
    fn rodrigues(w: &Matrix3<f64>, t: f64) -> Matrix3<f64> {
        let theta = (0.5 * w.norm_squared()).sqrt() * t;
        let k = w * (t / theta);
        Matrix3::identity() + theta.sin() * k + (1.0 - theta.cos()) * k * k
    }

    #[test]
    fn jaumann_rigid_rotation_second_order() {
        // Reference: J2 is invariant under rotation; forward Euler on the Jaumann rate
        // errs by O(dt^2) (s:(Ws - sW) = 0 exactly).
        let w = spin(300.0, -200.0, 500.0);
        let s0 = sample_deviator();
        let j0 = 0.5 * s0.norm_squared();
        let mut errs = Vec::new();
        for &dt in &[1e-5, 5e-6, 2.5e-6] {
            let mut s = s0;
            jaumann_update(&mut s, &w, 1.0e7, dt);
            let dj = (0.5 * s.norm_squared() - j0).abs() / j0;
            // Rotated like the exact rotation to first order: error O(dt^2).
            let r = rodrigues(&w, dt);
            let exact = r * s0 * r.transpose();
            let drot = (s - exact).norm() / s0.norm();
            let moved = (s - s0).norm() / s0.norm();
            eprintln!("Jaumann rotation dt {dt:e}: |dJ2|/J2 {dj:e}, |s - R s R^T| {drot:e}, |ds| {moved:e}");
            assert!(moved > 10.0 * drot, "the stress is rotated");
            errs.push((dj, drot));
        }
        for k in 0..2 {
            let ratio_j = errs[k].0 / errs[k + 1].0;
            let ratio_r = errs[k].1 / errs[k + 1].1;
            assert!(
                (ratio_j - 4.0).abs() < 0.05,
                "J2 error ~ dt^2: ratio {ratio_j}"
            );
            assert!(
                (ratio_r - 4.0).abs() < 0.1,
                "rotation error ~ dt^2: ratio {ratio_r}"
            );
        }
    }

    #[test]
    fn hughes_winget_rotation_exact_invariant() {
        let w = spin(300.0, -200.0, 500.0);
        let s0 = sample_deviator();
        let dt = 1e-3; // large spin increment, ~0.6 rad
        let q = cayley_rotation(&w, dt);
        assert!((q * q.transpose() - Matrix3::identity()).norm() < 1e-15);
        assert!((q.determinant() - 1.0).abs() < 1e-15);
        let mut s = s0;
        hughes_winget_update(&mut s, &w, 1.0e7, dt);
        let dj = (s.norm_squared() - s0.norm_squared()).abs() / s0.norm_squared();
        eprintln!("Hughes-Winget rotation of 0.62 rad: |dJ2|/J2 {dj:e}");
        assert!(dj < 1e-14);
        // Agrees with Jaumann to first order for a small step: the difference relative
        // to the increment is of the order of the rotation angle (6e-4 here).
        let dt = 1e-6;
        let (mut a, mut b) = (s0, s0);
        hughes_winget_update(&mut a, &w, 1.0e7, dt);
        StressRate::Jaumann.update(&mut b, &w, 1.0e7, dt);
        assert!((a - b).norm() < 2e-3 * (a - s0).norm());
    }

    #[test]
    fn pure_shear_rate() {
        // Reference: Hooke's law, ds_xy = 2 G D_xy dt.
        let (g, d, dt) = (1.0e7, 50.0, 1e-7);
        for rate in [StressRate::Jaumann, StressRate::HughesWinget] {
            let l = Matrix3::new(0.0, d, 0.0, d, 0.0, 0.0, 0.0, 0.0, 0.0);
            let mut s = Matrix3::zeros();
            rate.update(&mut s, &l, g, dt);
            assert!((s[(0, 1)] - 2.0 * g * d * dt).abs() < 1e-12 * g * d * dt);
            assert_eq!(s[(0, 1)], s[(1, 0)]);
            assert!(s[(0, 0)].abs() + s[(2, 2)].abs() + s[(0, 2)].abs() < 1e-20);
            // Simple shear L_xy = gamma_dot (engineering): from rest, s_xy = G gamma_dot dt.
            let gd = 2.0 * d;
            let l = Matrix3::new(0.0, gd, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
            let mut s = Matrix3::zeros();
            rate.update(&mut s, &l, g, dt);
            assert!((s[(0, 1)] - g * gd * dt).abs() < 1e-12 * g * gd * dt);
        }
    }

    #[test]
    fn volumetric_rate_gives_no_deviator() {
        let l = Matrix3::identity() * -300.0;
        let mut s = Matrix3::zeros();
        jaumann_update(&mut s, &l, 1.0e7, 1e-6);
        assert_eq!(s, Matrix3::zeros());
        // A general L keeps s symmetric and traceless.
        let l = Matrix3::new(1.0, 2.0, 3.0, -4.0, 5.0, 6.0, 7.0, -8.0, 9.0) * 100.0;
        let mut s = sample_deviator();
        jaumann_update(&mut s, &l, 1.0e7, 1e-6);
        assert!((s - s.transpose()).norm() < 1e-12 * s.norm());
        assert!(s.trace().abs() < 1e-12 * s.norm());
    }
}
