//! Three-domain porous equation of state (volumetric response of the target).
//!
//! Volumetric strain is `eps = 1 - V/V0` (positive in compression, measured from the
//! porous reference volume `V0`) and pressure `P` is positive in compression. The
//! virgin (loading) curve has three domains (docs/physics.md section 3, paper equation 1):
//!
//! | domain | strain | pressure |
//! |---|---|---|
//! | elastic | `eps < eps_el = P_el / K_el` | `K_el eps` |
//! | pore crush (eq. 1) | `eps_el <= eps < eps_fc` | `P_el + K_trans / (m ln 10) (10^(m (eps - eps_el)) - 1)` |
//! | fully crushed | `eps >= eps_fc` | `P_fc + K_fc (eps - eps_fc)`, `P_fc` = eq. 1 at `eps_fc` |
//!
//! The curve is continuous (C0) at both break points by construction. Its slope jumps
//! from `K_el` to `K_trans` at `eps_el` (the paper's "break of slope") and, with the
//! default `K_fc`, stiffens at `eps_fc`.
//!
//! # Choices (and why)
//!
//! * **`K_fc`, the slope beyond full compaction.** The paper says the exponential "morphs
//!   into a straight line with bulk modulus K_fc of a non-porous rock of the same
//!   composition". [`PorousEos::pumice_paper`] therefore uses the grain matrix: pumice is
//!   a rhyolitic (silicate) glass, bulk modulus about 35-40 GPa; we take
//!   [`PUMICE_GLASS_BULK_MODULUS`] = 36 GPa (for comparison the project's Pyrex,
//!   `E / (3 (1 - 2 nu))`, gives 35.6 GPa). The solid density this implies,
//!   880 / (1 - 0.62) = 2316 kg/m^3, is that of such a glass, consistent with grains being
//!   incompressible until `eps_fc`. Because `eps` is referred to the *porous* volume `V0`
//!   while the matrix has volume `V0 (1 - eps_fc)` at full compaction, a matrix modulus
//!   `K_s` is a slope `dP/deps = K_s / (1 - eps_fc)` ([`PorousEos::compacted_slope`]):
//!   94.7 GPa. The C1 alternative (slope = tangent of eq. 1 at `eps_fc`, 7.55 GPa for the
//!   paper's parameters, see [`PorousEos::with_c1_compaction`]) was not chosen as the
//!   default because it ties the stiffness of solid glass to the crush parameters: for
//!   the paper's own run 8 (m = 3, K_trans = 1.5 MPa) it would be 0.11 GPa, far softer than
//!   any rock. A "few GPa" value was rejected for the same reason and because it is below
//!   the crush tangent at `eps_fc`, i.e. the fully crushed material would be softer than the
//!   crushing sand just before it.
//! * **Unloading / reloading.** Below the largest strain reached, `eps_max` (kept per
//!   element: the crushed state is irreversible), the response is a straight line through
//!   `(eps_max, P_load(eps_max))`, identical for unloading and reloading (no hysteresis
//!   inside it); it rejoins the virgin curve at `eps_max`. Its slope is chosen by
//!   [`Unloading`]:
//!   - [`Unloading::Constant`] (what [`PorousEos::pressure`] does, as the model of docs/physics.md section 3
//!     specifies): slope `k_unload`, default `K_el`.
//!   - [`Unloading::Stiffening`] ([`PorousEos::pressure_with`]): slope
//!     `max(k_unload, dP_load/deps at eps_max)`.
//!
//!   **Caveat of the constant rule**: the crush curve is convex and its tangent exceeds
//!   `K_el` once `eps > eps_el + log10(K_el / K_trans) / m` (0.0445, `P` = 348 kPa for the
//!   paper's model). Unloading from beyond that point with slope `K_el` runs *above* the
//!   virgin curve (states a crush-curve model normally forbids) and keeps almost all the
//!   pressure: from `eps_max = 0.2` (`P` = 4.7 MPa) the line reaches zero only at
//!   `eps = -0.27`, from full compaction (655 MPa) never. So a strongly crushed element
//!   rebounds to beyond its original volume. The stiffening rule keeps the line below the
//!   virgin curve (convexity) and unloads compacted material at the matrix stiffness
//!   (from full compaction `P = 0` at `eps = 0.613`), which is the usual behaviour of
//!   crushable-foam / P-alpha type models; it should be offered as a config switch.
//!   Only crushed material has an unloading line of its own: an element that never passed
//!   the elastic limit (`eps_max <= eps_el`) unloads along `K_el`, i.e. on its loading line,
//!   whatever `k_unload` says, so the elastic domain stays reversible (an earlier version
//!   used `k_unload` there too, and a `k_unload` above `K_el` then left every elastic
//!   excursion, the precursor's included, with a permanent compaction). With the default
//!   `k_unload = K_el` the two rules are the same line.
//! * **A stiff unloading of crushed material** (`k_unload` above `K_el`). In oedometer and
//!   crushable-foam data the unloading slope of compacted sand is several times its loading
//!   slope: the collapsed pores do not reopen. The area between the crush curve (tangent
//!   near `K_trans` at the Table 1 pressures) and the unloading line is the energy a
//!   compaction front leaves behind, so the recovered fraction of a crush cycle from
//!   `P_max` is about `K_trans / k_unload` (0.79 at `k_unload = K_el` for `K_trans` 7.9 MPa,
//!   0.16 at 50 MPa); the release behind the front also travels at the unloading modulus.
//!   The paper does not state its unloading slope; the default is `K_el` (docs/physics.md section 3).
//! * **Tension.** Granular material carries no tension: `P >= 0` always. If the unloading
//!   line reaches zero the element is *open* and `P = 0` for all smaller strains (it
//!   recloses on the same line). For `eps < 0` on the virgin curve `P = 0` as well.
//! * **Tangent modulus returned for the time step.** It is `dP/deps` of the branch in
//!   use; in the open state (true tangent 0) and for `eps < 0` it is the stiffness the
//!   element meets as soon as it closes (`k_unload`, respectively `K_el`), which is the
//!   conservative value for a stable step. `dP/deps` is referred to `V0`; the physical
//!   bulk modulus `-V dP/dV = (1 - eps) dP/deps` ([`PorousEos::physical_bulk_modulus`])
//!   is smaller, so using `dP/deps` directly in `c = sqrt((K + 4/3 G) / rho)` is
//!   conservative.
//!
//! Cost: one `exp_m1` on the crush branch, one on the fully crushed branch (for `P_fc`)
//! and one on the unloading line (for `P_load(eps_max)`); no allocation, no `powf`.

use serde::{Deserialize, Serialize};
use std::f64::consts::LN_10;

/// Bulk modulus of the pumice grain matrix (rhyolitic glass), Pa. See the module docs.
pub const PUMICE_GLASS_BULK_MODULUS: f64 = 36.0e9;

pub use crate::config::Unloading;

/// Parameters of the three-domain porous EOS (SI; pressure positive in compression).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PorousEos {
    /// Elastic bulk modulus `K_el` of the porous aggregate, Pa (slope of the elastic domain).
    pub k_el: f64,
    /// Elastic limit `P_el`, Pa: pressure at the onset of pore crush (`eps_el = P_el / K_el`).
    pub p_el: f64,
    /// Initial slope `K_trans` of the pore-crush curve (paper eq. 1), Pa.
    pub k_trans: f64,
    /// Exponent `m` of the pore-crush curve (paper eq. 1), dimensionless.
    pub m: f64,
    /// Full-compaction volumetric strain `eps_fc`, dimensionless; equals the porosity `alpha0`.
    pub eps_fc: f64,
    /// Slope `dP/deps` beyond full compaction, Pa (see the module docs for the default).
    pub k_fc: f64,
    /// Unloading / reloading slope `dP/deps` below `eps_max`, Pa; default `K_el` (docs/physics.md section 3).
    pub k_unload: f64,
}

/// Check that `v` is finite and `> 0`.
fn positive(name: &str, v: f64, unit: &str) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "PorousEos.{name} must be finite and > 0{unit} (got {v})"
        ))
    }
}

impl PorousEos {
    /// The paper's final model: `K_el` 10 MPa, `P_el` 1 kPa, `K_trans` 6 MPa, `m` 5,
    /// `eps_fc` 0.62, `k_unload = K_el`, and `k_fc` from the pumice glass matrix
    /// (36 GPa / (1 - 0.62) = 94.7 GPa, see the module docs).
    pub fn pumice_paper() -> Self {
        let k_el = 10.0e6;
        let eps_fc = 0.62;
        Self {
            k_el,
            p_el: 1.0e3,
            k_trans: 6.0e6,
            m: 5.0,
            eps_fc,
            k_fc: Self::compacted_slope(PUMICE_GLASS_BULK_MODULUS, eps_fc),
            k_unload: k_el,
        }
    }

    /// Slope `dP/deps` (strain referred to the porous volume) of a fully compacted
    /// aggregate whose matrix has bulk modulus `k_solid`, Pa: `k_solid / (1 - eps_fc)`.
    #[inline]
    pub fn compacted_slope(k_solid: f64, eps_fc: f64) -> f64 {
        k_solid / (1.0 - eps_fc)
    }

    /// The same model with `k_fc` set to the tangent of eq. 1 at `eps_fc` (C1 curve).
    pub fn with_c1_compaction(mut self) -> Self {
        self.k_fc = self.crush(self.eps_fc).1;
        self
    }

    /// Check the parameters; the message names the field and what is valid.
    pub fn validate(&self) -> Result<(), String> {
        positive("k_el", self.k_el, " Pa")?;
        positive("p_el", self.p_el, " Pa")?;
        positive("k_trans", self.k_trans, " Pa")?;
        positive("m", self.m, "")?;
        if !(self.eps_fc > 0.0 && self.eps_fc < 1.0) {
            return Err(format!(
                "PorousEos.eps_fc must lie in (0, 1) (it is the porosity; got {})",
                self.eps_fc
            ));
        }
        positive("k_fc", self.k_fc, " Pa")?;
        positive("k_unload", self.k_unload, " Pa")?;
        if self.eps_el() >= self.eps_fc {
            return Err(format!(
                "PorousEos.p_el / k_el (the elastic-limit strain, {}) must be < eps_fc ({})",
                self.eps_el(),
                self.eps_fc
            ));
        }
        // 10^(m (eps_fc - eps_el)) must be representable.
        if !self.crush(self.eps_fc).0.is_finite() {
            return Err(format!(
                "PorousEos.m ({}) is too large: the crush curve overflows before eps_fc",
                self.m
            ));
        }
        Ok(())
    }

    /// Elastic-limit strain `eps_el = P_el / K_el`.
    #[inline]
    pub fn eps_el(&self) -> f64 {
        self.p_el / self.k_el
    }

    /// Pressure at full compaction, `P_fc` (eq. 1 at `eps_fc`), Pa.
    #[inline]
    pub fn p_fc(&self) -> f64 {
        self.crush(self.eps_fc).0
    }

    /// Eq. 1 and its derivative at `eps` (meaningful for `eps >= eps_el`).
    #[inline]
    fn crush(&self, eps: f64) -> (f64, f64) {
        let a = self.m * LN_10;
        let g = (a * (eps - self.eps_el())).exp_m1(); // 10^(m (eps - eps_el)) - 1
        (self.p_el + self.k_trans / a * g, self.k_trans * (1.0 + g))
    }

    /// Virgin curve: pressure and tangent `dP/deps` at `eps` (one exponential).
    /// For `eps < 0` the pressure is 0 and the tangent `K_el` (closing stiffness).
    #[inline]
    pub fn loading(&self, eps: f64) -> (f64, f64) {
        let eps_el = self.eps_el();
        if eps < eps_el {
            (self.k_el * eps.max(0.0), self.k_el)
        } else if eps < self.eps_fc {
            self.crush(eps)
        } else {
            (self.p_fc() + self.k_fc * (eps - self.eps_fc), self.k_fc)
        }
    }

    /// Loading-curve pressure (virgin curve) at volumetric strain `eps`, Pa.
    #[inline]
    pub fn loading_pressure(&self, eps: f64) -> f64 {
        self.loading(eps).0
    }

    /// Tangent bulk modulus `dP/deps` of the loading curve at `eps`, Pa. At a break point
    /// the branch on the right is used (`K_trans` at `eps_el`, `K_fc` at `eps_fc`).
    #[inline]
    pub fn loading_tangent(&self, eps: f64) -> f64 {
        self.loading(eps).1
    }

    /// Pressure for the current strain with the irreversible crushed state.
    ///
    /// Updates `eps_max` (largest strain reached; initialise it to `0.0` for an
    /// undeformed element) and returns `(P, K_tangent)`. On the virgin curve
    /// (`eps >= eps_max`) this is [`Self::loading`]; below `eps_max` it is the line of
    /// slope `k_unload` through `(eps_max, P_load(eps_max))`, clipped at `P = 0` (open
    /// element, tangent reported as `k_unload`); an element never crushed (`eps_max <=
    /// eps_el`) unloads along `K_el`, its loading line. A NaN strain returns NaN and leaves
    /// `eps_max` unchanged, so a blown-up element is not hidden.
    /// Same as [`Self::pressure_with`] with [`Unloading::Constant`].
    #[inline]
    pub fn pressure(&self, eps: f64, eps_max: &mut f64) -> (f64, f64) {
        self.pressure_with(eps, eps_max, Unloading::Constant)
    }

    /// [`Self::pressure`] with a choice of unloading slope (see [`Unloading`]).
    #[inline]
    pub fn pressure_with(&self, eps: f64, eps_max: &mut f64, rule: Unloading) -> (f64, f64) {
        if eps >= *eps_max {
            *eps_max = eps;
            return self.loading(eps);
        }
        if eps.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        let (p_max, k_max) = self.loading(*eps_max);
        let k = if *eps_max <= self.eps_el() {
            // Never crushed: the elastic line, reversible (module docs).
            self.k_el
        } else {
            match rule {
                Unloading::Constant => self.k_unload,
                Unloading::Stiffening => self.k_unload.max(k_max),
            }
        };
        let p = p_max - k * (*eps_max - eps);
        (p.max(0.0), k)
    }

    /// Physical bulk modulus `-V dP/dV = (1 - eps) dP/deps`, Pa, from a tangent `k_eps`
    /// referred to the porous reference volume (as returned by [`Self::pressure`]).
    #[inline]
    pub fn physical_bulk_modulus(k_eps: f64, eps: f64) -> f64 {
        (1.0 - eps) * k_eps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Paper equation 1 written out independently (10^x with powf, eps_el from P_el/K_el).
    fn eq1(p_el: f64, k_el: f64, k_trans: f64, m: f64, eps: f64) -> f64 {
        let eps_el = p_el / k_el;
        p_el + k_trans / (m * 10f64.ln()) * (10f64.powf(m * (eps - eps_el)) - 1.0)
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn pumice_paper_values() {
        // Reference: paper section 2 / docs/physics.md section 3 table (final model).
        let e = PorousEos::pumice_paper();
        assert_eq!(e.k_el, 10.0e6);
        assert_eq!(e.p_el, 1.0e3);
        assert_eq!(e.k_trans, 6.0e6);
        assert_eq!(e.m, 5.0);
        assert_eq!(e.eps_fc, 0.62);
        assert_eq!(e.k_unload, e.k_el);
        assert!(rel(e.k_fc, 36.0e9 / 0.38) < 1e-14);
        assert!(rel(e.eps_el(), 1.0e-4) < 1e-14);
        e.validate().unwrap();
        // Default k_fc stiffens the curve (convex): above the crush tangent at eps_fc.
        let c1 = e.with_c1_compaction();
        assert!(e.k_fc > c1.k_fc);
        let expected_c1 = 6.0e6 * 10f64.powf(5.0 * (0.62 - 1.0e-4));
        assert!(rel(c1.k_fc, expected_c1) < 1e-12, "{}", c1.k_fc);
        let p_fc = eq1(1e3, 10e6, 6e6, 5.0, 0.62);
        assert!(rel(e.p_fc(), p_fc) < 1e-12);
        eprintln!(
            "pumice_paper: eps_el {:e}, P_fc {:.4e} Pa, crush tangent at eps_fc {:.4e} Pa, k_fc {:.4e} Pa",
            e.eps_el(),
            e.p_fc(),
            c1.k_fc,
            e.k_fc
        );
    }

    #[test]
    fn loading_curve_is_equation_1() {
        // Reference: paper equation 1, computed with powf in `eq1` above.
        let mut worst: f64 = 0.0;
        for &(k_trans, m) in &[
            (6.0e6, 5.0),
            (7.9e6, 5.0),
            (0.9e6, 5.0),
            (1.5e6, 3.0),
            (1.5e6, 6.0),
        ] {
            let e = PorousEos {
                k_trans,
                m,
                ..PorousEos::pumice_paper()
            };
            for &eps in &[
                1.0001e-4, 2e-4, 1e-3, 0.01, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.619,
            ] {
                let r = rel(
                    e.loading_pressure(eps),
                    eq1(e.p_el, e.k_el, k_trans, m, eps),
                );
                worst = worst.max(r);
            }
        }
        eprintln!("eq. 1 worst relative difference: {worst:e}");
        assert!(worst < 1e-12, "{worst}");
        // Elastic and fully crushed domains.
        let e = PorousEos::pumice_paper();
        assert_eq!(e.loading_pressure(5e-5), 10.0e6 * 5e-5);
        let p = e.loading_pressure(0.7);
        assert!(rel(p, eq1(1e3, 10e6, 6e6, 5.0, 0.62) + e.k_fc * (0.7 - 0.62)) < 1e-12);
    }

    #[test]
    fn continuous_at_break_points() {
        let e = PorousEos::pumice_paper();
        for &x in &[e.eps_el(), e.eps_fc] {
            let p = e.loading_pressure(x).abs();
            for &d in &[1e-9, 1e-12, 1e-14] {
                let jump = (e.loading_pressure(x + d) - e.loading_pressure(x - d)).abs();
                // The jump must vanish with d: bounded by the steeper slope times 2 d
                // plus rounding of P.
                let bound = 2.0 * d * (e.k_fc + e.k_el) + 8.0 * f64::EPSILON * p;
                eprintln!("break at {x:e}: d {d:e} jump {jump:e} Pa (bound {bound:e})");
                assert!(jump <= bound, "jump {jump} at {x} with d {d}");
            }
        }
    }

    #[test]
    fn tangent_matches_finite_difference() {
        let mut worst: f64 = 0.0;
        for e in [
            PorousEos::pumice_paper(),
            PorousEos::pumice_paper().with_c1_compaction(),
        ] {
            for &eps in &[
                2e-5f64, 9e-5, 1.1e-4, 1e-3, 0.02, 0.1, 0.3, 0.5, 0.61, 0.63, 0.8,
            ] {
                let h = 1e-7 * eps.max(1e-3);
                let fd = (e.loading_pressure(eps + h) - e.loading_pressure(eps - h)) / (2.0 * h);
                let r = rel(e.loading_tangent(eps), fd);
                worst = worst.max(r);
            }
        }
        eprintln!("tangent vs central difference worst relative: {worst:e}");
        assert!(worst < 1e-6, "{worst}");
    }

    #[test]
    fn unload_reload_keeps_crushed_state() {
        let e = PorousEos::pumice_paper();
        let mut eps_max = 0.0;
        // Load monotonically to eps1.
        let eps1 = 0.2;
        for i in 1..=200 {
            let eps = eps1 * i as f64 / 200.0;
            let (p, _) = e.pressure(eps, &mut eps_max);
            assert_eq!(p, e.loading_pressure(eps));
        }
        assert_eq!(eps_max, eps1);
        let p1 = e.loading_pressure(eps1);
        let line = |eps: f64| p1 - e.k_unload * (eps1 - eps);
        // Unload to eps2 < eps1, then reload through eps1 and beyond.
        let eps2 = 0.15;
        let mut path = Vec::new();
        for i in 0..=50 {
            path.push(eps1 - (eps1 - eps2) * i as f64 / 50.0);
        }
        for i in 1..=60 {
            path.push(eps2 + (0.21 - eps2) * i as f64 / 60.0);
        }
        let mut worst: f64 = 0.0;
        for &eps in &path {
            let (p, k) = e.pressure(eps, &mut eps_max);
            if eps < eps1 {
                worst = worst.max(rel(p, line(eps)));
                assert_eq!(k, e.k_unload);
                assert_eq!(eps_max, eps1, "crushed state must not change below eps1");
            } else {
                assert_eq!(p, e.loading_pressure(eps), "rejoins virgin curve at eps1");
                assert_eq!(eps_max, eps);
            }
        }
        eprintln!("unloading line worst relative: {worst:e}");
        assert!(worst < 1e-12);
        // Rejoining at eps1 itself is continuous.
        let mut m = eps1;
        let below = e.pressure(eps1 * (1.0 - 1e-12), &mut m).0;
        assert!(rel(below, p1) < 1e-9);
    }

    #[test]
    fn stiffening_unloading_stays_below_virgin_curve() {
        let e = PorousEos::pumice_paper();
        // Constant rule from eps_max = 0.2: the K_el line lies above the virgin curve
        // (documented caveat) and reaches P = 0 only at eps = 0.2 - P(0.2) / K_el.
        let mut m = 0.2;
        let (p, _) = e.pressure(0.19, &mut m);
        assert!(p > e.loading_pressure(0.19));
        let zero = 0.2 - e.loading_pressure(0.2) / e.k_unload;
        eprintln!(
            "constant rule: from eps_max 0.2 (P {:.4e}) open at eps {zero:.4}",
            e.loading_pressure(0.2)
        );
        assert!(zero < -0.25);
        // Stiffening rule: below the curve for every eps_max, P continuous at eps_max.
        for &em in &[5e-5, 0.01, 0.05, 0.2, 0.5, 0.62, 0.65] {
            for i in 0..200 {
                let eps = em * i as f64 / 200.0;
                let mut m = em;
                let (p, k) = e.pressure_with(eps, &mut m, Unloading::Stiffening);
                assert!(
                    p <= e.loading_pressure(eps) * (1.0 + 1e-12) + 1e-9,
                    "{em} {eps}"
                );
                assert!(k >= e.k_unload);
                assert_eq!(m, em);
            }
        }
        let mut m = 0.62;
        let (p, k) = e.pressure_with(0.615, &mut m, Unloading::Stiffening);
        assert_eq!(k, e.k_fc);
        assert!((p - (e.p_fc() - e.k_fc * 0.005)).abs() < 1e-6 * e.p_fc());
        let open = 0.62 - e.p_fc() / e.k_fc;
        eprintln!("stiffening rule: from full compaction open at eps {open:.4}");
        // Virgin branch identical for both rules.
        let mut m = 0.0;
        assert_eq!(
            e.pressure_with(0.3, &mut m, Unloading::Stiffening),
            e.loading(0.3)
        );
    }

    #[test]
    fn unloading_opens_the_element() {
        // From eps_max = 0.01 (P = 63.9 kPa) the K_el line reaches zero at eps ~ 0.0036.
        let e = PorousEos::pumice_paper();
        let mut eps_max = 0.01;
        let p1 = e.loading_pressure(0.01);
        let eps_open = 0.01 - p1 / e.k_unload;
        let (p, k) = e.pressure(eps_open + 1e-4, &mut eps_max);
        assert!(rel(p, e.k_unload * 1e-4) < 1e-9);
        assert_eq!(k, e.k_unload);
        for &eps in &[eps_open - 1e-6, 0.002, 0.0, -0.1] {
            let (p, k) = e.pressure(eps, &mut eps_max);
            assert_eq!(p, 0.0, "open element at eps {eps}");
            assert_eq!(k, e.k_unload);
        }
        assert_eq!(eps_max, 0.01);
        // Reclosing follows the same line.
        let (p, _) = e.pressure(0.008, &mut eps_max);
        assert!(rel(p, p1 - e.k_unload * 0.002) < 1e-12);
    }

    #[test]
    fn elastic_domain_is_reversible_whatever_the_unloading_slope() {
        // Reference: docs/physics.md section 3, the elastic domain P = K_el eps is a line
        // that loading and unloading share; only crushed material keeps a permanent
        // strain. With a stiff crushed-unloading slope (5 K_el) an excursion to
        // 0.9 eps_el returns on K_el to zero pressure at zero strain.
        for rule in [Unloading::Constant, Unloading::Stiffening] {
            let e = PorousEos {
                k_unload: 5.0 * PorousEos::pumice_paper().k_el,
                ..PorousEos::pumice_paper()
            };
            let peak = 0.9 * e.eps_el();
            let mut eps_max = 0.0;
            let _ = e.pressure_with(peak, &mut eps_max, rule);
            for &eps in &[0.8 * peak, 0.5 * peak, 1e-9, 0.0] {
                let (p, k) = e.pressure_with(eps, &mut eps_max, rule);
                assert!(
                    (p - e.k_el * eps).abs() <= 1e-12 * e.p_el,
                    "{rule:?} eps {eps}: {p}"
                );
                assert_eq!(k, e.k_el);
            }
            // Past the limit, the stiff line: zero pressure at eps_max - P_max / k_unload.
            let mut eps_max = 0.0;
            let crushed = 2.0e-3;
            let _ = e.pressure_with(crushed, &mut eps_max, rule);
            let p_max = e.loading_pressure(crushed);
            let zero = crushed - p_max / e.k_unload;
            let (p, k) = e.pressure_with(0.5 * (crushed + zero), &mut eps_max, rule);
            assert!(
                rel(p, 0.5 * p_max) < 1e-9,
                "{rule:?}: {p} against {}",
                0.5 * p_max
            );
            assert_eq!(k, e.k_unload);
            assert_eq!(e.pressure_with(zero - 1e-9, &mut eps_max, rule).0, 0.0);
        }
    }

    #[test]
    fn crush_cycle_keeps_the_hysteresis_area() {
        // Reference: the work of a load-unload cycle is the area between the virgin
        // curve and the unloading line, integral of P deps (trapezoid rule on 20,000
        // steps each way, error ~1e-8 of the area). For a nearly linear crush branch
        // (slope ~K_trans) the recovered fraction is ~K_trans / k_unload.
        for &k_unload in &[10.0e6, 50.0e6] {
            let e = PorousEos {
                k_trans: 7.9e6,
                k_unload,
                ..PorousEos::pumice_paper()
            };
            let eps_max_target = e.eps_el() + 2.5e-3; // ~21 kPa, run 1's level at 20 cm
            let n = 20_000;
            let mut eps_max = 0.0;
            let (mut work_in, mut work_out) = (0.0, 0.0);
            let mut prev = (0.0, 0.0);
            for i in 1..=n {
                let eps = eps_max_target * i as f64 / n as f64;
                let p = e.pressure(eps, &mut eps_max).0;
                work_in += 0.5 * (p + prev.1) * (eps - prev.0);
                prev = (eps, p);
            }
            for i in (0..n).rev() {
                let eps = eps_max_target * i as f64 / n as f64;
                let p = e.pressure(eps, &mut eps_max).0;
                work_out += 0.5 * (p + prev.1) * (prev.0 - eps);
                prev = (eps, p);
            }
            let p_max = e.loading_pressure(eps_max_target);
            let recovered = 0.5 * p_max * p_max / k_unload;
            assert!(
                rel(work_out, recovered) < 1e-6,
                "{work_out} against {recovered}"
            );
            let fraction = work_out / work_in;
            let estimate = e.k_trans / k_unload;
            eprintln!(
                "k_unload {k_unload:e}: recovered {fraction:.3} (K_trans / k_unload {estimate:.3})"
            );
            assert!(
                (fraction - estimate).abs() < 0.15 * estimate,
                "{fraction} {estimate}"
            );
        }
    }

    #[test]
    fn no_tension_for_any_strain() {
        let e = PorousEos::pumice_paper();
        for &start in &[-1.0, 0.0, 5e-5, 1e-3, 0.1, 0.62, 0.7] {
            let mut eps_max = start;
            for i in 0..=400 {
                let eps = -0.5 + 1.45 * i as f64 / 400.0;
                let (p, k) = e.pressure(eps, &mut eps_max);
                assert!(p >= 0.0 && p.is_finite(), "P {p} at eps {eps}");
                assert!(k > 0.0 && k.is_finite());
                // and back down again
                let (p, _) = e.pressure(-eps, &mut eps_max);
                assert!(p >= 0.0 && p.is_finite());
            }
        }
        assert_eq!(e.loading_pressure(-0.3), 0.0);
        let mut eps_max = 0.0;
        assert!(e.pressure(f64::NAN, &mut eps_max).0.is_nan());
        assert_eq!(eps_max, 0.0);
    }

    #[test]
    fn validate_rejects_bad_parameters() {
        let ok = PorousEos::pumice_paper();
        let cases: [(PorousEos, &str); 11] = [
            (PorousEos { k_el: -1.0, ..ok }, "k_el"),
            (PorousEos { p_el: 0.0, ..ok }, "p_el"),
            (PorousEos { p_el: -5.0, ..ok }, "p_el"),
            (
                PorousEos {
                    k_trans: -1.0,
                    ..ok
                },
                "k_trans",
            ),
            (PorousEos { m: 0.0, ..ok }, "m"),
            (PorousEos { eps_fc: 0.0, ..ok }, "eps_fc"),
            (PorousEos { eps_fc: 1.0, ..ok }, "eps_fc"),
            (PorousEos { k_fc: -1.0, ..ok }, "k_fc"),
            (
                PorousEos {
                    k_unload: f64::NAN,
                    ..ok
                },
                "k_unload",
            ),
            (PorousEos { p_el: 1e7, ..ok }, "p_el / k_el"),
            (PorousEos { m: 2000.0, ..ok }, "m"),
        ];
        for (eos, field) in cases {
            let msg = eos.validate().expect_err(field);
            assert!(
                msg.contains(&format!("PorousEos.{field} ")),
                "{msg} should name {field}"
            );
        }
    }
}
