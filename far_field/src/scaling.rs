//! Scaling a lab equivalent source to an InSight-scale impact (docs/physics.md section 6).
//!
//! Stated assumptions (each is written next to the numbers by [`ScaledSource`]):
//! 1. Crater size by point-source (pi-group) scaling in the gravity regime
//!    (Holsapple 1993, Annu. Rev. Earth Planet. Sci. 21, 333-373; Housen and Holsapple
//!    2011, Icarus 211, 856-875): pi_V = K1 [pi_2 (rho/delta)^((6 nu - 2 - mu)/(3 mu))]^(-3 mu/(2 + mu)),
//!    pi_2 = g a / U^2, crater volume V = pi_V m / rho, rim radius R = Kr V^(1/3). The
//!    strength term is left out (cohesionless sand and regolith: Y = 0). Default
//!    constants for dry sand: K1 = 0.24, Kr = 1.1, mu = 0.41, nu = 0.4 (Holsapple's
//!    crater-scaling tables).
//! 2. Seismic moment proportional to impactor momentum, M0 ∝ (m U)^gamma with
//!    gamma = 1 (iSALE simulations of small Mars impacts: Wojcicka et al. 2020, JGR
//!    Planets 125, e2020JE006540, found the moment close to proportional to the
//!    impactor's momentum), times (c_target / c_lab)^w for the target's wave speed
//!    (dimensional analysis: M0 / p is a speed; w = 1 by default, 0 switches it off).
//! 3. Duration scales with crater size over wave speed: the corner frequency falls as
//!    fc ∝ c / D, so time is stretched by s = (D_t / D_lab) (c_lab / c_t).
//! 4. The force carries the momentum: its impulse scales as the impactor momentum
//!    (the same momentum multiplication factor as in the lab), F_t(t) =
//!    (p_t / p_lab) / s F_lab(t / s).
//!
//! The moment history keeps its shape: M_t(t) = (M0_t / M0_lab) M_lab(t / s).
//! For a source at the free surface it is the lab's effective surface source
//! that scales (the moment written with M_zz = M_xz = M_yz = 0: the radiating
//! tensor of [`SourceTimeFunction::radiating_moment`], with the lab's k), so
//! the target's medium changes nothing but the speeds in the factors above.
//! Scaling the lab run to its own impactor and target is the identity (on the
//! radiating source; the full tensor of a free-surface source loses its
//! non-radiating M_zz).

use crate::accumulator::SourceTimeFunction;
use crate::error::{FarFieldError, Result};
use crate::medium::Medium;
use crate::processing::Impactor;
use serde::{Deserialize, Serialize};

/// Crater scaling constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CraterLaw {
    /// K1 (dimensionless).
    pub k1: f64,
    /// Kr, rim radius over V^(1/3) (dimensionless).
    pub kr: f64,
    /// Scaling exponent mu.
    pub mu: f64,
    /// Density exponent nu.
    pub nu: f64,
}

impl Default for CraterLaw {
    /// Dry sand (Holsapple's tables): K1 0.24, Kr 1.1, mu 0.41, nu 0.4.
    fn default() -> Self {
        Self {
            k1: 0.24,
            kr: 1.1,
            mu: 0.41,
            nu: 0.4,
        }
    }
}

/// A target body and its near-surface material; a user can replace it with a TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScalingTarget {
    /// Name.
    pub name: String,
    /// Surface gravity, m/s^2.
    pub gravity: f64,
    /// Elastic medium of the source region (lambda, mu in Pa; rho kg/m^3).
    pub medium: Medium,
    /// Impactor density, kg/m^3.
    pub impactor_density: f64,
    /// Crater law.
    pub crater: CraterLaw,
    /// Momentum exponent gamma of M0 ∝ p^gamma.
    pub momentum_exponent: f64,
    /// Wave-speed exponent w of the (c_t / c_lab)^w factors.
    pub wave_speed_exponent: f64,
    /// Where the numbers come from.
    pub references: Vec<String>,
}

impl ScalingTarget {
    /// The lab: the run's medium, Earth gravity, a Pyrex impactor (2230 kg/m^3).
    pub fn lab(medium: Medium) -> Self {
        Self {
            name: "lab".into(),
            gravity: 9.81,
            medium,
            impactor_density: 2230.0,
            crater: CraterLaw::default(),
            momentum_exponent: 1.0,
            wave_speed_exponent: 1.0,
            references: vec![
                "docs/physics.md section 1 (NASA Ames Vertical Gun Range set-up)".into(),
            ],
        }
    }

    /// Mars near-surface regolith (approximate published values; replace as needed):
    /// g = 3.71 m/s^2; regolith P velocity ~ 300 m/s and S ~ 170 m/s with density
    /// 1500 kg/m^3 (Lognonne et al. 2020, Nature Geoscience 13, 213-220, give P
    /// velocities as low as ~120 m/s at 0.5 m and a few hundred m/s in the upper
    /// metres); stony impactor 2700 kg/m^3.
    pub fn mars() -> Self {
        let (rho, vp, vs): (f64, f64, f64) = (1500.0, 300.0, 170.0);
        let mu = rho * vs * vs;
        let lambda = rho * vp * vp - 2.0 * mu;
        Self {
            name: "mars".into(),
            gravity: 3.71,
            medium: Medium { lambda, mu, rho },
            impactor_density: 2700.0,
            crater: CraterLaw::default(),
            momentum_exponent: 1.0,
            wave_speed_exponent: 1.0,
            references: vec![
                "Lognonne et al. 2020, Nature Geoscience 13, 213-220 (regolith velocities)".into(),
                "Wojcicka et al. 2020, JGR Planets 125, e2020JE006540 (M0 close to proportional to momentum)".into(),
                "Holsapple 1993, Annu. Rev. Earth Planet. Sci. 21, 333-373 (crater scaling)".into(),
                "Garcia et al. 2022, Nature Geoscience 15, 774-780 (InSight impacts, M <= 2)".into(),
            ],
        }
    }
}

/// A statement of the scaling with its number and reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Assumption {
    /// What is assumed or computed.
    pub what: String,
    /// The number.
    pub value: f64,
    /// Its unit.
    pub unit: String,
    /// Where it comes from.
    pub reference: String,
}

/// The scaled source and the record of how it was made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScaledSource {
    /// The scaled source time function.
    pub source: SourceTimeFunction,
    /// Time stretch s (target time = s x lab time).
    pub time_stretch: f64,
    /// Moment factor M0_t / M0_lab.
    pub moment_factor: f64,
    /// Force factor (p_t / p_lab) / s.
    pub force_factor: f64,
    /// Crater diameters (lab, target), m.
    pub crater_diameter: [f64; 2],
    /// Every assumption, with its number and reference.
    pub assumptions: Vec<Assumption>,
}

/// Rim-to-rim crater diameter, m, by the gravity-regime pi scaling.
pub fn crater_diameter(
    imp: &Impactor,
    impactor_density: f64,
    target_density: f64,
    g: f64,
    law: &CraterLaw,
) -> f64 {
    let a = (3.0 * imp.mass / (4.0 * std::f64::consts::PI * impactor_density)).cbrt();
    let pi2 = g * a / (imp.velocity * imp.velocity);
    let dens =
        (target_density / impactor_density).powf((6.0 * law.nu - 2.0 - law.mu) / (3.0 * law.mu));
    let pi_v = law.k1 * (pi2 * dens).powf(-3.0 * law.mu / (2.0 + law.mu));
    let v = pi_v * imp.mass / target_density;
    2.0 * law.kr * v.cbrt()
}

/// The impactor mass, kg, that makes a crater of rim-to-rim diameter `d`
/// (m) at `velocity` (m/s) on `target` ([`crater_diameter`] inverted: the
/// diameter grows monotonically with the mass, so by bisection in log mass
/// between 1e-12 kg and 1e15 kg to a relative 1e-12).
pub fn impactor_mass_for_crater(d: f64, velocity: f64, target: &ScalingTarget) -> Result<f64> {
    if !(d > 0.0 && d.is_finite() && velocity > 0.0 && velocity.is_finite()) {
        return Err(FarFieldError::Parameter(format!(
            "crater diameter {d} m and velocity {velocity} m/s must be positive"
        )));
    }
    let diam = |lm: f64| {
        crater_diameter(
            &Impactor {
                mass: lm.exp(),
                velocity,
            },
            target.impactor_density,
            target.medium.rho,
            target.gravity,
            &target.crater,
        )
    };
    let (mut lo, mut hi) = (1e-12f64.ln(), 1e15f64.ln());
    if !(diam(lo) <= d && d <= diam(hi)) {
        return Err(FarFieldError::Parameter(format!(
            "crater diameter {d} m is outside what 1e-12..1e15 kg make at {velocity} m/s on {}",
            target.name
        )));
    }
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if diam(mid) < d {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((0.5 * (lo + hi)).exp())
}

fn check_impactor(i: &Impactor, what: &str) -> Result<()> {
    if !(i.mass > 0.0 && i.mass.is_finite() && i.velocity > 0.0 && i.velocity.is_finite()) {
        return Err(FarFieldError::Parameter(format!(
            "{what} impactor: mass {} kg and velocity {} m/s must be positive",
            i.mass, i.velocity
        )));
    }
    Ok(())
}

/// Scale `lab_source` (made by `lab_impactor` in `lab`) to `impactor` on `target`.
pub fn scale(
    lab_source: &SourceTimeFunction,
    lab_impactor: &Impactor,
    lab: &ScalingTarget,
    impactor: &Impactor,
    target: &ScalingTarget,
) -> Result<ScaledSource> {
    check_impactor(lab_impactor, "lab")?;
    check_impactor(impactor, "target")?;
    let d_lab = crater_diameter(
        lab_impactor,
        lab.impactor_density,
        lab.medium.rho,
        lab.gravity,
        &lab.crater,
    );
    let d_t = crater_diameter(
        impactor,
        target.impactor_density,
        target.medium.rho,
        target.gravity,
        &target.crater,
    );
    let c_ratio = target.medium.beta() / lab.medium.beta();
    let w = target.wave_speed_exponent;
    let p_ratio = impactor.momentum() / lab_impactor.momentum();
    let s = (d_t / d_lab) / c_ratio.powf(w);
    let mf = p_ratio.powf(target.momentum_exponent) * c_ratio.powf(w);
    let ff = p_ratio / s;
    let mut src = lab_source.clone();
    if src.free_surface {
        // A source at the free surface radiates through its effective surface
        // source (F, M_xx - k M_zz, M_yy - k M_zz, M_xy): M_zz, M_xz, M_yz
        // depend on how the coupling surface was closed and radiate nothing.
        // What scales is the lab's effective surface source, taken with the
        // lab's k; written as a tensor with M_zz = 0 the target's own k then
        // cannot mix the closure-dependent M_zz back in.
        for (i, m) in src.moment.iter_mut().enumerate() {
            *m = lab_source.radiating_moment(i);
        }
    }
    for t in src.time.iter_mut() {
        *t *= s;
    }
    for m in src.moment.iter_mut() {
        for row in m.iter_mut() {
            for v in row.iter_mut() {
                *v *= mf;
            }
        }
    }
    for f in src.force.iter_mut() {
        for v in f.iter_mut() {
            *v *= ff;
        }
    }
    src.medium = target.medium;
    src.coupling_radius *= s * c_ratio.powf(w);
    // The lab's energy through its coupling surface is the lab's: no stated
    // law carries it to the target.
    src.surface_work.clear();
    let refs = target.references.join("; ");
    let a = |what: &str, value: f64, unit: &str, reference: &str| Assumption {
        what: what.into(),
        value,
        unit: unit.into(),
        reference: reference.into(),
    };
    let assumptions = vec![
        a("lab impactor mass", lab_impactor.mass, "kg", "run file or command line"),
        a("lab impact velocity", lab_impactor.velocity, "m/s", "run file or command line"),
        a("target impactor mass", impactor.mass, "kg", "command line"),
        a("target impact velocity", impactor.velocity, "m/s", "command line"),
        a("lab crater diameter (gravity-regime pi scaling, dry sand)", d_lab, "m", "Holsapple 1993; Housen and Holsapple 2011"),
        a("target crater diameter (same law)", d_t, "m", "Holsapple 1993; Housen and Holsapple 2011"),
        a("crater law K1", target.crater.k1, "-", "Holsapple's crater-scaling tables (dry sand)"),
        a("crater law mu", target.crater.mu, "-", "Holsapple's crater-scaling tables (dry sand)"),
        a("target gravity", target.gravity, "m/s^2", &refs),
        a("target S velocity", target.medium.beta(), "m/s", &refs),
        a("target P velocity", target.medium.alpha(), "m/s", &refs),
        a("target density", target.medium.rho, "kg/m^3", &refs),
        a("momentum ratio p_t / p_lab", p_ratio, "-", "impactor momenta"),
        a("momentum exponent gamma in M0 ∝ p^gamma", target.momentum_exponent, "-", "Wojcicka et al. 2020, JGR Planets 125, e2020JE006540"),
        a("wave-speed exponent w of (c_t / c_lab)^w", w, "-", "dimensional analysis (M0 / p is a speed)"),
        a("moment factor M0_t / M0_lab", mf, "-", "assumption 2"),
        a("time stretch s = (D_t / D_lab)(c_lab / c_t)^w (corner frequency falls with crater size)", s, "-", "assumption 3"),
        a("force factor (p_t / p_lab) / s (impulse carries the momentum)", ff, "-", "assumption 4"),
    ];
    Ok(ScaledSource {
        source: src,
        time_stretch: s,
        moment_factor: mf,
        force_factor: ff,
        crater_diameter: [d_lab, d_t],
        assumptions,
    })
}
