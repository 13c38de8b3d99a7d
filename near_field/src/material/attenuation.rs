//! Intrinsic attenuation of the target: a constant quality factor `Q` over a
//! frequency band, with standard linear solids in memory-variable form (the
//! generalized Maxwell / Zener body used by seismic wave codes).
//!
//! # Formulation
//!
//! The element's material stress `sigma_mat` (porous EOS, objective
//! deviatoric rate with radial return, as without attenuation; the bulk
//! viscosity `q` is not part of it) is the *unrelaxed* response. The stress
//! applied to the nodes is
//!
//! ```text
//! sigma_out = sigma_mat - sum_k r_k          (k = 1..n mechanisms)
//! dr_k/dt   = (y_k (sigma_mat - sigma_ref) - r_k) / tau_k
//! ```
//!
//! with `r_k` a symmetric tensor (6 components, the element's "memory
//! variables"), `tau_k` the relaxation times and `y_k >= 0` the weights.
//! `sigma_ref` is the element's material stress when the impact run starts
//! ([`crate::model::Model::arm_attenuation`], called at the end of the
//! gravity preload and by [`crate::solver::Solver::launch_impactor`]): a
//! prestressed (lithostatic) state stays in equilibrium and only the
//! change from it, the waves, relaxes.
//!
//! For a harmonic strain the memory variables give the complex modulus
//!
//! ```text
//! M(omega) / M_U = 1 - sum_k y_k / (1 + i omega tau_k)
//! Q^-1(omega) = Im M / Re M
//!             = sum_k y_k omega tau_k / (1 + omega^2 tau_k^2)
//!               / (1 - sum_k y_k / (1 + omega^2 tau_k^2))
//! ```
//!
//! `M_U` the unrelaxed (material) modulus, `M_R = M_U (1 - sum y_k)` the
//! relaxed one. For small `Q^-1` the denominator is ~1 and `Q^-1 ~ sum_k y_k
//! omega tau_k / (1 + omega^2 tau_k^2)`, the usual low-loss form.
//!
//! # Choices (and why)
//!
//! * **Relaxation times** log-spaced over the band, `tau_k = 1 / (2 pi f_k)`
//!   with `f_k` from `f_min` to `f_max` inclusive (one mechanism: the
//!   band's geometric centre). Three mechanisms over two decades keep the
//!   ripple of `Q^-1` to a few percent (measured in the tests below); one
//!   mechanism is a single Debye peak (about a decade wide), not a constant
//!   Q over two decades.
//! * **Weights** by a non-negative least-squares fit of the *exact* `Q^-1`
//!   above to the target at 40 log-spaced frequencies of the band. Writing
//!   `Im M - Q^-1 Re M = 0` makes the fit linear in `y` (Emmerich and Korn
//!   1987): `sum_k y_k (omega tau_k + Q^-1) / (1 + omega^2 tau_k^2) = Q^-1`.
//!   Fitting the low-loss form instead would overshoot the exact `Q^-1` by
//!   the factor `1 / Re M`: by up to 68 % at `Q^-1 = 0.1` over the default
//!   band (at its low end, where `Re M` nears `1 - sum y_k`). With at
//!   most five unknowns the NNLS is solved exactly by trying every support
//!   (31 small normal-equation solves, once at model set-up).
//! * **One Q for bulk and shear** (`Q_kappa = Q_mu`, hence `Q_P = Q_S = Q`):
//!   the memory acts on the whole stress tensor. Lab data on granular
//!   media do not separate the two well; a separate `Q_kappa` would need a
//!   second set of weights on the mean stress.
//! * **The calibrated moduli are the unrelaxed ones** (the high-frequency
//!   limit): with attenuation the waves in the band are slower, the phase
//!   velocity at `f` below the `f_max` limit by about
//!   `(1 / (pi Q)) ln(f_max / f)` (constant-Q dispersion; at `Q^-1 = 0.05`
//!   and 1 kHz, ~5 %). The alternative, raising `M_U` so that the
//!   calibrated modulus holds at a reference frequency, would keep the
//!   heap's calibrated wave speed (137.6 m/s, `contact.penalty_factor`) but
//!   makes the stable step depend on `Q`; it is not done, say so when
//!   comparing wave speeds with and without attenuation. The stable step
//!   is that of the unrelaxed modulus (the instantaneous response), i.e.
//!   unchanged.
//! * **Time update**: exact for the forcing held at its mid-step value,
//!   `r_k <- d_k r_k + (1 - d_k) y_k (sigma_mid - sigma_ref)`, `d_k =
//!   exp(-dt / tau_k)`, `sigma_mid` the mean of the material stress at the
//!   start and the end of the step: unconditionally stable and second-order
//!   accurate, no restriction on the step (elements on coarse local-stepping
//!   levels may have `dt > tau_k`; the mechanism then follows its relaxed
//!   limit, which is right for frequencies the element cannot carry anyway).
//!   With `dt = 0` (force re-evaluations at rest) the memory is unchanged.
//! * **Energy**: the nodes see `sigma_out`; the element stage's trapezoidal
//!   stress power uses `sigma_out` at both ends of the step (the previous
//!   step's memory sum at its start), so the dissipated energy is counted in
//!   `internal` and the balance closes as before (`energy.rs`).
//! * **Caveats**: the memory acts on every change of the material stress,
//!   crushing and plastic flow included (a crushed element's stress relaxes
//!   by up to `sum y_k` too); and `sigma_out` may be slightly tensile after
//!   a compressive pulse has passed (the memory lags the pulse: at most
//!   `sum y_k` of the pulse's stress, decaying with `tau_k`), which the
//!   no-tension EOS alone never gives. Both scale with `Q^-1`.
//!
//! Units: `tau_k` in s, `y_k` dimensionless, stresses in Pa (tension
//! positive, as in the element stage).

/// Most mechanisms (`target.attenuation_mechanisms` is 1..=5).
pub const MAX_MECHANISMS: usize = 5;

/// Frequencies at which the weights are fitted (log-spaced over the band).
pub const FIT_FREQUENCIES: usize = 40;

/// Relaxation times and weights of the standard linear solids.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attenuation {
    /// Number of mechanisms in use (1..=`MAX_MECHANISMS`).
    pub n: usize,
    /// Relaxation times `tau_k`, s (the first `n` are used).
    pub tau: [f64; MAX_MECHANISMS],
    /// Weights `y_k >= 0`, dimensionless (the first `n` are used).
    pub y: [f64; MAX_MECHANISMS],
    /// The target `Q^-1` of the fit.
    pub inverse_q: f64,
    /// The band `[f_min, f_max]` of the fit, Hz.
    pub band: [f64; 2],
}

/// Solve the square system `a x = b` (n <= MAX_MECHANISMS) by Gaussian
/// elimination with partial pivoting; `None` when singular.
fn solve(
    mut a: [[f64; MAX_MECHANISMS]; MAX_MECHANISMS],
    mut b: [f64; MAX_MECHANISMS],
    n: usize,
) -> Option<[f64; MAX_MECHANISMS]> {
    let scale = (0..n).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() <= 1e-14 * scale || a[p][c].is_nan() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; MAX_MECHANISMS];
    for c in (0..n).rev() {
        let mut s = b[c];
        for k in c + 1..n {
            s -= a[c][k] * x[k];
        }
        x[c] = s / a[c][c];
    }
    Some(x)
}

impl Attenuation {
    /// Fit `n` mechanisms to a constant `inverse_q` over `band` (Hz); see the
    /// module docs. `Err` names what is invalid (the config's validation
    /// catches these first, with the key).
    pub fn fit(inverse_q: f64, band: [f64; 2], n: usize) -> Result<Attenuation, String> {
        if !(inverse_q.is_finite() && inverse_q > 0.0) {
            return Err(format!("Attenuation: 1/Q must be > 0, got {inverse_q}"));
        }
        if !(1..=MAX_MECHANISMS).contains(&n) {
            return Err(format!(
                "Attenuation: 1 to {MAX_MECHANISMS} mechanisms, got {n}"
            ));
        }
        let [f1, f2] = band;
        if !(f1.is_finite() && f2.is_finite() && f1 > 0.0 && f2 > f1) {
            return Err(format!(
                "Attenuation: the band must be 0 < f_min < f_max, got {band:?}"
            ));
        }
        let log_space = |k: usize, m: usize| -> f64 {
            if m == 1 {
                (f1 * f2).sqrt()
            } else {
                f1 * (f2 / f1).powf(k as f64 / (m - 1) as f64)
            }
        };
        let mut tau = [0.0; MAX_MECHANISMS];
        for (k, t) in tau.iter_mut().enumerate().take(n) {
            *t = 1.0 / (2.0 * std::f64::consts::PI * log_space(k, n));
        }
        // Rows of the linear (Emmerich-Korn) form, one per fit frequency.
        let rows: Vec<[f64; MAX_MECHANISMS]> = (0..FIT_FREQUENCIES)
            .map(|j| {
                let w = 2.0 * std::f64::consts::PI * log_space(j, FIT_FREQUENCIES);
                let mut r = [0.0; MAX_MECHANISMS];
                for k in 0..n {
                    let wt = w * tau[k];
                    r[k] = (wt + inverse_q) / (1.0 + wt * wt);
                }
                r
            })
            .collect();
        // Exact NNLS: the best of the unconstrained least-squares solutions
        // on every support whose weights are all non-negative.
        let mut best: Option<(f64, [f64; MAX_MECHANISMS])> = None;
        for mask in 1u32..(1 << n) {
            let idx: Vec<usize> = (0..n).filter(|k| mask & (1 << k) != 0).collect();
            let m = idx.len();
            let mut a = [[0.0; MAX_MECHANISMS]; MAX_MECHANISMS];
            let mut b = [0.0; MAX_MECHANISMS];
            for r in &rows {
                for (i, &ki) in idx.iter().enumerate() {
                    b[i] += r[ki] * inverse_q;
                    for (j, &kj) in idx.iter().enumerate() {
                        a[i][j] += r[ki] * r[kj];
                    }
                }
            }
            let Some(x) = solve(a, b, m) else { continue };
            if x[..m].iter().any(|&v| v < 0.0 || v.is_nan()) {
                continue;
            }
            let mut y = [0.0; MAX_MECHANISMS];
            for (i, &ki) in idx.iter().enumerate() {
                y[ki] = x[i];
            }
            let res: f64 = rows
                .iter()
                .map(|r| {
                    let s: f64 = (0..n).map(|k| r[k] * y[k]).sum();
                    (s - inverse_q).powi(2)
                })
                .sum();
            if best.as_ref().is_none_or(|(b, _)| res < *b) {
                best = Some((res, y));
            }
        }
        let (_, y) = best.ok_or_else(|| "Attenuation: the fit found no solution".to_string())?;
        Ok(Attenuation {
            n,
            tau,
            y,
            inverse_q,
            band,
        })
    }

    /// `M(omega) / M_U` as (real, imaginary) parts, `omega` in rad/s.
    pub fn modulus_ratio(&self, omega: f64) -> (f64, f64) {
        let (mut re, mut im) = (1.0, 0.0);
        for k in 0..self.n {
            let wt = omega * self.tau[k];
            let d = 1.0 + wt * wt;
            re -= self.y[k] / d;
            im += self.y[k] * wt / d;
        }
        (re, im)
    }

    /// The model's exact `Q^-1(omega) = Im M / Re M`, `omega` in rad/s.
    pub fn inverse_q_at(&self, omega: f64) -> f64 {
        let (re, im) = self.modulus_ratio(omega);
        im / re
    }

    /// Relaxed over unrelaxed modulus, `1 - sum y_k`.
    pub fn relaxed_ratio(&self) -> f64 {
        1.0 - self.y[..self.n].iter().sum::<f64>()
    }

    /// Advance the memory variables `mem` (the first `n` entries) over `dt`
    /// with the forcing `sigma_mid - sigma_ref` (symmetric tensor, 6
    /// components) held constant; returns their new sum.
    #[inline]
    pub fn update(&self, mem: &mut [[f64; 6]], forcing: &[f64; 6], dt: f64) -> [f64; 6] {
        let mut sum = [0.0; 6];
        for (k, r) in mem.iter_mut().enumerate().take(self.n) {
            let d = (-dt / self.tau[k]).exp();
            let g = (1.0 - d) * self.y[k];
            for c in 0..6 {
                r[c] = d * r[c] + g * forcing[c];
                sum[c] += r[c];
            }
        }
        sum
    }
}

/// Sum of the memory variables of one element, Pa.
#[inline]
pub fn memory_sum(mem: &[[f64; 6]]) -> [f64; 6] {
    let mut s = [0.0; 6];
    for r in mem {
        for c in 0..6 {
            s[c] += r[c];
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Worst relative deviation of the model's exact Q^-1 from the target
    /// over the band (2000 log-spaced frequencies, far denser than the fit).
    fn ripple(a: &Attenuation) -> (f64, f64, f64) {
        let [f1, f2] = a.band;
        let (mut lo, mut hi, mut worst) = (f64::INFINITY, 0.0f64, 0.0f64);
        for j in 0..2000 {
            let f = f1 * (f2 / f1).powf(j as f64 / 1999.0);
            let q = a.inverse_q_at(2.0 * PI * f);
            lo = lo.min(q);
            hi = hi.max(q);
            worst = worst.max((q - a.inverse_q).abs() / a.inverse_q);
        }
        (lo, hi, worst)
    }

    /// Reference: the requested constant Q^-1. Tolerance 10 %: three
    /// mechanisms over two decades (one per decade) leave a ripple of a few
    /// percent between the Debye peaks and at the band edges (measured
    /// below, printed), so 10 % passes a correct fit with margin and fails
    /// a wrong one (one or two mechanisms: 74 % and 47 %; the low-loss form
    /// fitted at 1/Q = 0.1, which overshoots by up to 68 %).
    #[test]
    fn fitted_q_is_constant_over_the_band() {
        for q in [0.02, 0.1] {
            let a = Attenuation::fit(q, [300.0, 30000.0], 3).unwrap();
            let (lo, hi, worst) = ripple(&a);
            eprintln!(
                "1/Q = {q}: 3 mechanisms, tau {:?} s, y {:?}, fitted 1/Q in [{lo:.5}, {hi:.5}], worst {:.2} %, relaxed modulus {:.4} M_U",
                &a.tau[..3],
                &a.y[..3],
                100.0 * worst,
                a.relaxed_ratio()
            );
            assert!(worst < 0.10, "1/Q = {q}: ripple {worst}");
            assert!(a.y[..3].iter().all(|&y| y >= 0.0));
        }
    }

    #[test]
    fn more_mechanisms_flatten_and_one_does_not() {
        let mut worst = Vec::new();
        for n in 1..=5 {
            let a = Attenuation::fit(0.05, [300.0, 30000.0], n).unwrap();
            let (_, _, w) = ripple(&a);
            eprintln!("{n} mechanisms: worst deviation {:.2} %", 100.0 * w);
            worst.push(w);
        }
        // One Debye peak cannot be flat over two decades.
        assert!(worst[0] > 0.3, "{worst:?}");
        assert!(worst[2] < 0.1 && worst[4] < worst[2], "{worst:?}");
    }

    #[test]
    fn low_loss_form_and_fit_inputs() {
        // For small 1/Q the exact Q^-1 is the low-loss sum.
        let a = Attenuation::fit(1e-3, [300.0, 30000.0], 3).unwrap();
        let w = 2.0 * PI * 2000.0;
        let low: f64 = (0..3)
            .map(|k| a.y[k] * w * a.tau[k] / (1.0 + (w * a.tau[k]).powi(2)))
            .sum();
        let rel = (a.inverse_q_at(w) - low).abs() / low;
        eprintln!("1/Q = 1e-3: exact vs low-loss form at 2 kHz differ by {rel:.2e}");
        assert!(rel < 1e-2, "{rel}");
        // tau at the band edges and the centre.
        assert!((a.tau[0] - 1.0 / (2.0 * PI * 300.0)).abs() < 1e-15);
        assert!((a.tau[1] - 1.0 / (2.0 * PI * 3000.0)).abs() < 1e-15);
        assert!((a.tau[2] - 1.0 / (2.0 * PI * 30000.0)).abs() < 1e-15);
        assert!(Attenuation::fit(0.0, [300.0, 30000.0], 3).is_err());
        assert!(Attenuation::fit(0.05, [300.0, 300.0], 3).is_err());
        assert!(Attenuation::fit(0.05, [300.0, 30000.0], 6).is_err());
    }

    /// Reference: the exact solution of dr/dt = (y F - r) / tau for a
    /// constant forcing, r(t) = y F (1 - e^{-t/tau}) from rest, reached in
    /// one step of any size and in many small ones alike; and stability for
    /// dt >> tau.
    #[test]
    fn memory_update_is_exact_for_constant_forcing() {
        let a = Attenuation::fit(0.05, [300.0, 30000.0], 3).unwrap();
        let f = [1.0e3, -2.0e3, 5.0e2, 1.0e2, 0.0, -3.0e2];
        let t = 2.0e-4;
        let mut one = [[0.0; 6]; MAX_MECHANISMS];
        let s1 = a.update(&mut one, &f, t);
        let mut many = [[0.0; 6]; MAX_MECHANISMS];
        let mut sm = [0.0; 6];
        for _ in 0..1000 {
            sm = a.update(&mut many, &f, t / 1000.0);
        }
        for c in 0..6 {
            let exact: f64 = (0..3)
                .map(|k| a.y[k] * f[c] * (1.0 - (-t / a.tau[k]).exp()))
                .sum();
            assert!((s1[c] - exact).abs() <= 1e-12 * f[c].abs().max(1.0));
            assert!((sm[c] - exact).abs() <= 1e-10 * f[c].abs().max(1.0));
        }
        assert_eq!(memory_sum(&one[..3]), s1);
        // A huge step relaxes fully, no overshoot.
        let mut m = [[0.0; 6]; MAX_MECHANISMS];
        let s = a.update(&mut m, &f, 1.0);
        for c in 0..6 {
            assert!((s[c] - (1.0 - a.relaxed_ratio()) * f[c]).abs() <= 1e-12 * f[c].abs());
        }
        // dt = 0 leaves the memory unchanged.
        let before = m;
        a.update(&mut m, &[7.0; 6], 0.0);
        assert_eq!(before, m);
    }
}
