//! Material models: porous EOS, pressure-dependent strength, bulk viscosity, impactor
//! elasticity.
//!
//! Sign conventions (used throughout): pressure `P` and volumetric strain
//! `eps = 1 - V/V0` are positive in compression; the stress the solver assembles is the
//! solid-mechanics Cauchy stress, tension positive, `sigma = s - (P + q) I` with `s` the
//! deviator ([`Strength`], [`jaumann_update`]), `P` from [`PorousEos::pressure`] and `q`
//! from [`BulkViscosity::q`]. The impactor's [`NeoHookean::cauchy`] returns the same
//! tension-positive stress directly. All units SI.
//!
//! Per target element and step, the intended order is: EOS pressure from `eps` (updating
//! `eps_max`), deviator update with the objective rate, radial return with that `P`, and
//! `q` added to `P` for the force (not for the yield stress). Two optional effects act on
//! top of this (both off by default, and then exactly absent): the element's
//! depth-dependent stiffness factor `f` (see [`crate::model`], "Depth-dependent
//! stiffness"), which multiplies the EOS pressure and tangent and the shear modulus, and
//! the intrinsic attenuation of [`Attenuation`], which subtracts the memory variables from
//! the material stress (`sigma_out = s - P I - sum r_k`, then `- q I`).

mod attenuation;
mod bulk_viscosity;
mod neo_hookean;
mod porous_eos;
mod strength;
mod stress_rate;

pub use attenuation::{memory_sum, Attenuation, FIT_FREQUENCIES, MAX_MECHANISMS};
pub use bulk_viscosity::BulkViscosity;
pub use neo_hookean::NeoHookean;
pub use porous_eos::{PorousEos, Unloading, PUMICE_GLASS_BULK_MODULUS};
pub use strength::{equivalent_stress, j2, Strength};
pub use stress_rate::{cayley_rotation, dev_sym, hughes_winget_update, jaumann_update, StressRate};

/// The material of a target config (kept here so that `config` imports
/// nothing from the solver).
impl crate::config::TargetConfig {
    /// Its equation of state.
    pub fn eos(&self) -> PorousEos {
        PorousEos {
            k_el: self.k_el,
            p_el: self.p_el,
            k_trans: self.k_trans,
            m: self.m,
            eps_fc: self.eps_fc,
            k_fc: self.k_fc,
            k_unload: self.k_unload,
        }
    }

    /// Its strength.
    pub fn strength(&self) -> Strength {
        Strength {
            s_c: self.s_c,
            s_max: self.s_max,
            p_smax: self.p_smax,
        }
    }

    /// The attenuation model of the target, `None` when `inverse_q` is 0.
    ///
    /// # Panics
    /// On a config that [`NearFieldConfig::validate`] rejects for the
    /// attenuation keys (it reports the same errors with the key).
    pub fn attenuation(&self) -> Option<Attenuation> {
        if self.inverse_q > 0.0 {
            Some(
                Attenuation::fit(
                    self.inverse_q,
                    self.attenuation_band,
                    self.attenuation_mechanisms,
                )
                .unwrap_or_else(|e| panic!("target attenuation (validate the config first): {e}")),
            )
        } else {
            None
        }
    }
}
