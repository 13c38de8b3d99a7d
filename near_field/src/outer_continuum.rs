//! The fast outer continuum (`target.continuum_beyond`): a continuum outside a
//! radius, the discrete heap inside it.
//!
//! The heap's cost is its contact: every element carries up to twelve
//! quadrature points against each neighbour, and its stable step is
//! `1 / sqrt(1 + 2 p_f)` of its Courant step for the penalty springs. Away
//! from the crater the heap only carries a weak elastic wave: its contacts
//! stay closed and stuck, nothing slides, opens or crushes, and it behaves
//! as a softer elastic solid. There its elements may as well share nodes.
//! Shared nodes serve for verification (the continuum target) and as a fast
//! outer-continuum option (docs/physics.md section 2.4); this is the option.
//!
//! # What the outer continuum is
//! * **Which elements.** Target elements whose initial centroid lies farther
//!   than `R = target.continuum_beyond` from the impact point (the origin).
//!   A sphere, because the waves spread from the impact point: the
//!   pressure that decides whether the heap still crushes or slides falls
//!   with the distance from it.
//! * **Nodes.** Far elements share one node per mesh vertex (the mesh's
//!   connectivity); near elements own their four, as in the heap. Near
//!   elements come first in the element arrays, far ones after them, each
//!   set in the mesh's order (space-filling: neighbours stay near in
//!   memory).
//! * **The interface.** Far elements never form contact pairs with one
//!   another. A far element's faces that it does not share with another far
//!   element are exterior (the free surface, the planes, the walls, and the
//!   faces towards the heap), and those meet the heap's elements through the
//!   ordinary penalty contact with friction. Nothing else is special: the
//!   interface is one more layer of the heap's springs, with the far
//!   element's modulus in the penalty `k_n = p_f min(M_A / h_A, M_B / h_B)`.
//! * **Stiffness.** The heap is softer than the continuum of its own
//!   elements: its penalty springs, `k_n = p_f M / h` with `M` the element's
//!   current tangent P modulus, sit in series with the elements. The
//!   measured P- and S-wave speeds of the discrete column are 0.855 and
//!   0.890 of the continuum's on the same mesh at the default `p_f = 5.5`
//!   ([`heap_moduli_ratio`]): moduli ratios `g_M = 0.730` (P-wave modulus)
//!   and `g_G = 0.792` (shear), so with K = G a bulk factor `g_K = (g_M (K +
//!   4/3 G) - 4/3 g_G G) / K = 0.647`. Springs in series that scale with the
//!   element's tangent add a strain in proportion to the element's own: at
//!   a given stress the heap's volumetric strain is the element's over
//!   `g_K`, whatever the point of the crush curve. So the outer continuum's
//!   elements evaluate the EOS at `g_K` times their volumetric strain (the
//!   pressure at a strain is the heap's, the tangent `g_K K_t` at the same
//!   pressure) and have the shear modulus `g_G G`
//!   ([`crate::model::Elements::strain_scale`],
//!   [`crate::model::Elements::shear_scale`]). Waves then cross the
//!   interface with the heap's speeds and impedances (the density is the
//!   same), and the elastic limit, the crush curve in pressure and the
//!   strength line are the heap's: under gravity the deep outer continuum sits
//!   on its crush curve at the same lithostatic pressure as the heap would.
//!   The alternative, the whole pressure-strain curve times a factor (as
//!   the depth factor does), would put the elastic limit at that factor
//!   times `P_el` and make the crushed outer continuum stiffer than the heap at
//!   a given pressure. The S ratio is the stick springs' (no slip): with
//!   Coulomb slip the heap's shear speed depends on its confinement, which
//!   a continuum cannot follow.
//! * **What it cannot do.** Open, slide or separate: the outer continuum is a
//!   continuum. Its material carries no tension all the same (the porous
//!   EOS has `P >= 0`, and the strength line from zero cohesion caps the
//!   shear), which is what the heap does with closed contacts. The run
//!   reports the largest peak pressure the outer continuum saw
//!   ([`outer_peak_pressure`]).
//!
//! # Time stepping
//! Far elements keep the contact factor on their stable step (their
//! exterior faces touch the heap), so their step is the one they had in the
//! heap. Under local time stepping all of them share one level, the finest
//! any of them needs, as the impactor's elements do: an element slower
//! than the nodes it shares would need its force spread over several of
//! their kicks ([`crate::multi_rate`]). With the structured outer mesh of
//! the full-resolution case the far elements sit on one level anyway.
//!
//! What it saves: the outer continuum's contact pairs (the bulk of the pair
//! evaluations on a large mesh) and three quarters of its nodes. Measured:
//! `examples/full_resolution/README.md`.

use crate::model::Model;

/// Penalty factors at which the heap's wave speeds were measured.
pub const MEASURED_PENALTY: [f64; 5] = [1.0, 3.0, 5.5, 10.0, 30.0];

/// The heap's P-wave front speed over the continuum's on the same mesh, at
/// [`MEASURED_PENALTY`]: `tests/verify_waves.rs`,
/// `discrete_wave_speed_against_penalty` (a column of Kuhn tets, 40 layers
/// of 2.5 cm; heap 0.5715, 0.7645, 0.8450, 0.9013, 0.9567 of the analytic
/// speed 162.83 m/s, the same mesh's continuum 161.02 m/s, 0.9889 of it:
/// the pick's dispersion bias, which the outer continuum's continuum shares).
pub const MEASURED_P_RATIO: [f64; 5] = [0.5779, 0.7731, 0.8545, 0.9114, 0.9674];

/// The heap's S-wave front speed over the continuum's on the same mesh, at
/// [`MEASURED_PENALTY`]: `tests/verify_waves.rs`,
/// `discrete_shear_wave_speed_against_penalty` (a precompressed slab of
/// Kuhn tets, 20 layers of 5 cm, the stick springs only: with Coulomb
/// slip the speed depends on the confining load; the ratios move by at
/// most 0.6 % at 40 layers). The heap is stiffer in shear than in
/// compression relative to its elements (0.890 against 0.855 at p_f 5.5).
pub const MEASURED_S_RATIO: [f64; 5] = [0.630, 0.822, 0.890, 0.936, 0.978];

/// The outer continuum's modulus factors `[g_M, g_G] = [(c_P,heap / c_P)^2,
/// (c_S,heap / c_S)^2]` at penalty factor `p_f`: the measured speed ratios
/// interpolated linearly in `ln p_f`, squared; `None` outside the measured
/// range (then the config must give `target.continuum_stiffness`).
pub fn heap_moduli_ratio(penalty_factor: f64) -> Option<[f64; 2]> {
    let p = penalty_factor;
    let (lo, hi) = (
        MEASURED_PENALTY[0],
        MEASURED_PENALTY[MEASURED_PENALTY.len() - 1],
    );
    if !(p >= lo && p <= hi) {
        return None;
    }
    let k = MEASURED_PENALTY
        .windows(2)
        .position(|w| p <= w[1])
        .unwrap_or(MEASURED_PENALTY.len() - 2);
    let (p0, p1) = (MEASURED_PENALTY[k], MEASURED_PENALTY[k + 1]);
    let s = (p.ln() - p0.ln()) / (p1.ln() - p0.ln());
    let at = |r: &[f64; 5]| {
        let c = r[k] + s * (r[k + 1] - r[k]);
        c * c
    };
    Some([at(&MEASURED_P_RATIO), at(&MEASURED_S_RATIO)])
}

pub use crate::model::in_outer_continuum;

/// The largest peak pressure reached in the outer continuum, Pa (0 without
/// one): the outer continuum is meant for the heap's elastic, closed-contact
/// regime, so a value well above `P_el` (beyond the lithostatic pressure)
/// says the radius is too close to the crater.
pub fn outer_peak_pressure(model: &Model) -> f64 {
    model.elems.peak_pressure[model.outer_continuum()]
        .iter()
        .copied()
        .fold(0.0, f64::max)
}

/// The heap's measured moduli as a target config gives them (kept here,
/// beside the measured table, so that `config` imports nothing from the
/// solver).
impl crate::config::TargetConfig {
    /// The outer continuum's factors `[g_K, g_G]` on the EOS strain (so its
    /// bulk tangent) and on the shear modulus, from `continuum_stiffness` or
    /// the heap's measured ratios at `penalty_factor`: `g_G` as given, `g_K
    /// = (g_M (K + 4/3 G) - 4/3 g_G G) / K` so that the P-wave modulus is
    /// `g_M (K + 4/3 G)` ([`crate::outer_continuum`]). `None` without a far
    /// region or without a measured ratio at that penalty.
    pub fn outer_moduli(&self, penalty_factor: f64) -> Option<[f64; 2]> {
        self.continuum_beyond?;
        let [g_m, g_g] = self.heap_speed_ratio(penalty_factor)?;
        let (k, g) = (self.k_el, self.shear_modulus);
        Some([(g_m * (k + 4.0 / 3.0 * g) - 4.0 / 3.0 * g_g * g) / k, g_g])
    }

    /// The discrete heap's elastic moduli over its elements' `[g_M, g_G]`
    /// (P-wave modulus and shear modulus, the squares of the measured wave
    /// speed ratios): `continuum_stiffness` when given, else the measured
    /// ratios at `penalty_factor` ([`heap_moduli_ratio`]);
    /// `None` outside the measured range without the key. The one source of
    /// the heap's moduli: the outer continuum ([`TargetConfig::outer_moduli`]) and
    /// the linear medium of the coupling surfaces ([`TargetConfig::heap_lame`])
    /// both take them from here.
    pub fn heap_speed_ratio(&self, penalty_factor: f64) -> Option<[f64; 2]> {
        self.continuum_stiffness
            .or_else(|| heap_moduli_ratio(penalty_factor))
    }

    /// The heap's elastic Lame constants `[lambda, mu]`, Pa, as its waves see
    /// them: in `"discrete"` mode the P-wave modulus `g_M (K + 4/3 G)` and the
    /// shear modulus `g_G G` of [`TargetConfig::heap_speed_ratio`] (so the P
    /// and S speeds are the measured ones, each with its own ratio), `lambda
    /// = M - 2 mu`; in `"continuum"` mode the material's own, `K - 2/3 G` and
    /// `G`. `None` in discrete mode without a measured ratio at that penalty
    /// (validation then asks for `target.continuum_stiffness`).
    pub fn heap_lame(&self, penalty_factor: f64) -> Option<[f64; 2]> {
        let (k, g) = (self.k_el, self.shear_modulus);
        match self.mode {
            crate::config::TargetMode::Continuum => Some([k - 2.0 / 3.0 * g, g]),
            crate::config::TargetMode::Discrete => {
                let [g_m, g_g] = self.heap_speed_ratio(penalty_factor)?;
                let mu = g_g * g;
                Some([g_m * (k + 4.0 / 3.0 * g) - 2.0 * mu, mu])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moduli_ratio_hits_the_measured_points_and_refuses_outside() {
        for k in 0..MEASURED_PENALTY.len() {
            let [gm, gg] = heap_moduli_ratio(MEASURED_PENALTY[k]).unwrap();
            assert!((gm - MEASURED_P_RATIO[k].powi(2)).abs() < 1e-12);
            assert!((gg - MEASURED_S_RATIO[k].powi(2)).abs() < 1e-12);
        }
        // Between points: between its neighbours.
        let [gm, gg] = heap_moduli_ratio(7.0).unwrap();
        assert!(gm > 0.8545f64.powi(2) && gm < 0.9114f64.powi(2));
        assert!(gg > 0.890f64.powi(2) && gg < 0.936f64.powi(2));
        assert!(heap_moduli_ratio(0.5).is_none());
        assert!(heap_moduli_ratio(31.0).is_none());
        assert!(heap_moduli_ratio(f64::NAN).is_none());
    }

    #[test]
    fn outer_continuum_is_by_centroid_distance() {
        let near = [0.0025, 0.0025, -0.0025];
        let far = [0.5025, 0.0025, -0.0025];
        assert!(!in_outer_continuum(near, 0.1));
        assert!(in_outer_continuum(far, 0.1));
        // Radius 0: every element with a centroid off the origin is far.
        assert!(in_outer_continuum(near, 0.0));
    }
}
