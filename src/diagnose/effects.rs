//! The catalog of physical effects that `cosim diagnose` can name: each is a
//! model extension with one strength parameter, a physical range, the value
//! that means "absent", and what it is expected to change.
//!
//! Parameters that are calibrated moduli of the model (the elastic limit,
//! the pore-crush modulus) are given as `log10` factors on the model
//! config's own value, so "absent" is 0 whatever the config says; the shear
//! modulus is given as its ratio to `K_el`, "absent" being the paper's
//! `G = K_el`. The tank walls are a switch (0 rigid, 1 absorbing): the
//! solver has the two treatments only, so the fit tries both ends.
//!
//! Physical ranges (why each):
//! - gravity: 0 .. 10 m/s^2 (none .. Earth; Mars is 3.71);
//! - depth-dependent stiffness: exponent 0 .. 0.6 of the lithostatic stress
//!   (Hertz-Mindlin contacts give 1/3, sands are measured at 0.25-0.5);
//! - attenuation: 1/Q 0 .. 0.2 (Q >= 5: loose dry sands at lab frequencies
//!   are reported at Q ~ 5-30);
//! - shear modulus: G / K_el 0.2 .. 1.5 (Poisson's ratio 0.43 .. 0.0);
//! - elastic limit: a factor 10^-1 .. 10^2 on P_el (the paper tried 1e3 to
//!   1e5 Pa);
//! - pore-crush modulus: a factor 10^-0.6 .. 10^0.6 on K_trans (Table 1
//!   spans 0.9 to 7.9 MPa);
//! - walls: rigid or absorbing.

use anyhow::bail;
use near_field::config::{NearFieldConfig, WallKind};
use serde::Serialize;

/// How a parameter is searched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Any value in the range.
    Continuous,
    /// Only the two ends of the range (an on/off treatment).
    Switch,
}

/// One catalog effect.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Effect {
    /// Name used on the command line (`--effect NAME=VALUE`).
    pub name: &'static str,
    /// What its strength parameter is.
    pub parameter: &'static str,
    /// Unit of the parameter.
    pub unit: &'static str,
    /// Physical range, inclusive.
    pub range: [f64; 2],
    /// The value meaning "absent" (the effect not in the model).
    pub absent: f64,
    /// Continuous or switch.
    pub kind: Kind,
    /// What it is and what it changes.
    pub description: &'static str,
    /// Config keys it sets.
    pub config_keys: &'static str,
}

/// The catalog, in a fixed order (ties in the ranking keep this order).
pub const CATALOG: [Effect; 7] = [
    Effect {
        name: "gravity",
        parameter: "g",
        unit: "m/s^2",
        range: [0.0, 10.0],
        absent: 0.0,
        kind: Kind::Continuous,
        description: "Gravity preload: the heap relaxed under its own weight before the impact (lithostatic prestress, contacts closed by the load). Changes late-time motion: the rebound after the main pulse and the fall of shallow sensors.",
        config_keys: "gravity.enabled, gravity.g",
    },
    Effect {
        name: "depth_stiffness",
        parameter: "exponent n of (1 + depth / z_ref)",
        unit: "1",
        range: [0.0, 0.6],
        absent: 0.0,
        kind: Kind::Continuous,
        description: "Depth-dependent stiffness from confinement: moduli scale as a power of the lithostatic stress, (sigma_v + sigma_ref) / sigma_ref = 1 + depth / z_ref. Deep sensors arrive earlier than shallow ones at the same range; move-out differs by direction.",
        config_keys: "target.depth_stiffness_exponent",
    },
    Effect {
        name: "attenuation",
        parameter: "1/Q",
        unit: "1",
        range: [0.0, 0.2],
        absent: 0.0,
        kind: Kind::Continuous,
        description: "Intrinsic attenuation, constant Q over the lab band (standard linear solids): amplitudes decay faster than geometric spreading, pulses broaden with range, small dispersion.",
        config_keys: "target.inverse_q",
    },
    Effect {
        name: "shear_modulus",
        parameter: "G / K_el",
        unit: "1",
        range: [0.2, 1.5],
        absent: 1.0,
        kind: Kind::Continuous,
        description: "A shear modulus different from K_el (the paper sets G = K_el): changes the P speed sqrt((K + 4G/3) / rho), the S speed, and the ratio of horizontal to vertical motion.",
        config_keys: "target.shear_modulus",
    },
    Effect {
        name: "elastic_limit",
        parameter: "log10(P_el / P_el of the model config)",
        unit: "log10 factor",
        range: [-1.0, 2.0],
        absent: 0.0,
        kind: Kind::Continuous,
        description: "The elastic limit P_el, above which pores crush: moves the elastic-plastic transition, the slope of peak amplitude against range and the plastic wave behind the precursor.",
        config_keys: "target.p_el",
    },
    Effect {
        name: "k_trans",
        parameter: "log10(K_trans / K_trans of the model config)",
        unit: "log10 factor",
        range: [-0.6, 0.6],
        absent: 0.0,
        kind: Kind::Continuous,
        description: "The pore-crush stiffness K_trans (paper eq. 1): peak pressure scales as sqrt(K_trans); the plastic wave's speed and the near-source amplitudes change most.",
        config_keys: "target.k_trans",
    },
    Effect {
        name: "absorbing_walls",
        parameter: "walls (0 rigid, 1 absorbing)",
        unit: "switch",
        range: [0.0, 1.0],
        absent: 0.0,
        kind: Kind::Switch,
        description: "Absorbing instead of reflecting tank walls (Lysmer dashpots on the bottom and outer wall): removes the wall reflections from the late part of the records.",
        config_keys: "boundary.walls",
    },
];

/// Look an effect up by name; the error lists the catalog.
pub fn find(name: &str) -> anyhow::Result<&'static Effect> {
    match CATALOG.iter().find(|e| e.name == name) {
        Some(e) => Ok(e),
        None => {
            let names: Vec<&str> = CATALOG.iter().map(|e| e.name).collect();
            bail!(
                "unknown effect {name:?}; the catalog has: {} (`cosim diagnose --list-effects` describes them)",
                names.join(", ")
            )
        }
    }
}

impl Effect {
    /// Check a value against the range (and the switch's two values).
    pub fn check(&self, value: f64) -> anyhow::Result<()> {
        let [lo, hi] = self.range;
        if !value.is_finite() || value < lo || value > hi {
            bail!(
                "effect {}: {} = {value} is outside its physical range {lo} .. {hi} {}",
                self.name,
                self.parameter,
                self.unit
            );
        }
        if self.kind == Kind::Switch && value != lo && value != hi {
            bail!(
                "effect {}: a switch takes {lo} or {hi}, not {value}",
                self.name
            );
        }
        Ok(())
    }

    /// The value this effect has in `base` (the model config as given).
    pub fn value_in(&self, base: &NearFieldConfig) -> f64 {
        let t = &base.target;
        match self.name {
            "gravity" => {
                if base.gravity.enabled {
                    base.gravity.g
                } else {
                    0.0
                }
            }
            "depth_stiffness" => t.depth_stiffness_exponent,
            "attenuation" => t.inverse_q,
            "shear_modulus" => t.shear_modulus / t.k_el,
            "elastic_limit" | "k_trans" => 0.0,
            "absorbing_walls" => (base.boundary.walls == WallKind::Absorbing) as u8 as f64,
            _ => unreachable!("catalog effect"),
        }
    }

    /// Set the effect to `value` in `cfg`, a copy of `base` (relative
    /// parameters are taken against `base`).
    pub fn apply(&self, base: &NearFieldConfig, cfg: &mut NearFieldConfig, value: f64) {
        let t = &mut cfg.target;
        match self.name {
            "gravity" => {
                cfg.gravity.enabled = value > 0.0;
                if value > 0.0 {
                    cfg.gravity.g = value;
                }
            }
            "depth_stiffness" => t.depth_stiffness_exponent = value,
            "attenuation" => t.inverse_q = value,
            "shear_modulus" => t.shear_modulus = value * t.k_el,
            "elastic_limit" => t.p_el = base.target.p_el * 10f64.powf(value),
            "k_trans" => t.k_trans = base.target.k_trans * 10f64.powf(value),
            "absorbing_walls" => {
                cfg.boundary.walls = if value >= 0.5 {
                    WallKind::Absorbing
                } else {
                    WallKind::Rigid
                }
            }
            _ => unreachable!("catalog effect"),
        }
    }

    /// The values tried when screening the effect from `current`: for a
    /// continuous one, the range's ends and quarters (less the current
    /// value): a grid, because waveform misfits of arrival-shifting effects
    /// have narrow valleys and side minima (cycle skipping) that a local
    /// search from two probes walks into; for a switch, the other end.
    pub fn probes(&self, current: f64) -> Vec<f64> {
        let [lo, hi] = self.range;
        match self.kind {
            Kind::Switch => vec![if current >= 0.5 * (lo + hi) { lo } else { hi }],
            Kind::Continuous => (0..SCREEN_POINTS)
                .map(|i| lo + (hi - lo) * i as f64 / (SCREEN_POINTS - 1) as f64)
                .filter(|p| (p - current).abs() > 1e-9 * (hi - lo))
                .collect(),
        }
    }
}

/// Points of the screening grid of a continuous effect.
pub const SCREEN_POINTS: usize = 5;

/// The catalog as JSON (for `--list-effects`).
pub fn catalog_json() -> String {
    serde_json::to_string_pretty(&CATALOG).expect("catalog serialises")
}

/// A `NAME=VALUE` pair from the command line.
pub fn parse_assignment(s: &str) -> anyhow::Result<(String, f64)> {
    let Some((n, v)) = s.split_once('=') else {
        bail!("--effect {s:?}: expected NAME=VALUE, e.g. gravity=9.81");
    };
    let value: f64 = v
        .trim()
        .parse()
        .map_err(|_| anyhow::anyhow!("--effect {s:?}: {v:?} is not a number"))?;
    Ok((n.trim().to_string(), value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalog_names_are_unique_and_absent_is_in_range() {
        for (i, e) in CATALOG.iter().enumerate() {
            assert!(e.check(e.absent).is_ok(), "{}", e.name);
            assert!(CATALOG[..i].iter().all(|o| o.name != e.name));
        }
        assert!(find("gravity").is_ok());
        let err = find("gravty").unwrap_err().to_string();
        assert!(err.contains("depth_stiffness"), "{err}");
    }

    #[test]
    fn apply_sets_the_keys_and_value_in_reads_them_back() {
        let base = crate::config_file::load_tank(None).unwrap().config;
        for e in &CATALOG {
            let [lo, hi] = e.range;
            let v = if e.kind == Kind::Switch {
                hi
            } else {
                lo + 0.37 * (hi - lo)
            };
            let mut c = base.clone();
            e.apply(&base, &mut c, v);
            assert!(c.validate().is_ok(), "{}", e.name);
            match e.name {
                "elastic_limit" => {
                    assert!((c.target.p_el / base.target.p_el - 10f64.powf(v)).abs() < 1e-12)
                }
                "k_trans" => {
                    assert!((c.target.k_trans / base.target.k_trans - 10f64.powf(v)).abs() < 1e-12)
                }
                _ => assert!((e.value_in(&c) - v).abs() < 1e-12, "{}", e.name),
            }
        }
    }

    #[test]
    fn probes_stay_in_range_and_differ_from_current() {
        for e in &CATALOG {
            for cur in [e.range[0], e.absent, e.range[1]] {
                for p in e.probes(cur) {
                    assert!(e.check(p).is_ok(), "{} {p}", e.name);
                    assert!(p != cur, "{} probe equals current {cur}", e.name);
                }
            }
        }
    }

    #[test]
    fn switch_rejects_middle_values() {
        let w = find("absorbing_walls").unwrap();
        assert!(w.check(0.5).is_err());
        assert!(find("attenuation").unwrap().check(0.3).is_err());
    }
}
