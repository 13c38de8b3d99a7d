//! Source processing: rate functions and their spectra, scalar moment, the
//! decomposition, the corner frequency, radiated energy, seismic efficiency and
//! momentum delivered, gathered in one [`SourceSummary`].
//!
//! Choices: everything is computed from the radiating tensor
//! ([`SourceTimeFunction::radiating_moment`]: the effective surface source for a
//! free-surface surface, the full tensor otherwise); the final (static) tensor is the mean of the last 5 % of the samples;
//! the scalar moment function is the projection m(t) = M(t) : M_f / (sqrt 2 ||M_f||)
//! on the final tensor (on the peak tensor when the final one vanishes), which is
//! signed and linear in M, so its spectrum is the moment-rate spectrum a
//! seismologist fits; M0 = m(t_end) = ||M_f|| / sqrt 2. Rates are central
//! differences; their spectra are divided by the difference's response
//! sin(w dt) / (w dt) (at most by a factor 2) to be those of the true rates. The Brune
//! fit uses the band from 1 / (record length) to a fifth of the Nyquist frequency,
//! where sampling (aliasing of the tail) distorts the spectrum by less than ~5 %.

use crate::accumulator::SourceTimeFunction;
use crate::brune::{fit, BruneFit};
use crate::decomposition::{decompose, Decomposition};
use crate::energy::{budget, Budget};
use crate::representation::{surface_source, SurfaceSource};
use crate::spectrum::{amplitude_spectrum, rate, uniform};
use serde::{Deserialize, Serialize};

/// The impactor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Impactor {
    /// Mass, kg.
    pub mass: f64,
    /// Impact speed (vertical, downward), m/s.
    pub velocity: f64,
}

impl Impactor {
    /// Kinetic energy m v^2 / 2, J.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.velocity * self.velocity
    }

    /// Momentum m v, N s.
    pub fn momentum(&self) -> f64 {
        self.mass * self.velocity
    }
}

/// Rate functions and spectra.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spectra {
    /// Uniform sample interval of the rate functions, s.
    pub dt: f64,
    /// Scalar moment-rate function dm/dt at t0 + i dt, N m / s.
    pub moment_rate: Vec<f64>,
    /// Force-rate functions dF/dt, N / s.
    pub force_rate: Vec<[f64; 3]>,
    /// Frequencies, Hz.
    pub frequency: Vec<f64>,
    /// |moment-rate spectrum|, N m.
    pub moment_rate_spectrum: Vec<f64>,
    /// |force-rate spectrum| per component, N.
    pub force_rate_spectrum: Vec<[f64; 3]>,
}

/// Everything reported about one source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SourceSummary {
    /// Final (static) moment tensor, N m.
    pub final_moment: [[f64; 3]; 3],
    /// Final force, N.
    pub final_force: [f64; 3],
    /// Decomposition of the final tensor.
    pub decomposition: Decomposition,
    /// Effective surface source of the final tensor.
    pub surface_source: SurfaceSource,
    /// Scalar seismic moment M0, N m.
    pub seismic_moment: f64,
    /// Largest |m(t)|, N m.
    pub peak_scalar_moment: f64,
    /// Brune fit of the moment-rate spectrum (None when the record is too short).
    pub brune: Option<BruneFit>,
    /// Energy and impulse.
    pub budget: Budget,
    /// Impactor (when known).
    pub impactor: Option<Impactor>,
    /// Seismic energy over the impactor's kinetic energy: the energy through
    /// the coupling surface when known ([`Budget::surface_energy`]), else the
    /// point-source estimate [`Budget::radiated_energy`].
    pub seismic_efficiency: Option<f64>,
    /// -impulse_z / (m v): momentum delivered over the impactor's momentum.
    pub momentum_ratio: Option<f64>,
    /// `M_h / M_v`: the peak over the record of the full tensor's horizontal
    /// moment `(M_xx + M_yy) / 2` over the peak of its vertical `M_zz` (the
    /// ratio the iSALE studies of small Mars impacts report, about 1; NaN
    /// without a vertical moment).
    #[serde(default)]
    pub horizontal_over_vertical: f64,
    /// Antisymmetry diagnostic of the source.
    pub max_antisymmetry_ratio: f64,
    /// Coupling radius, m.
    pub coupling_radius: f64,
}

fn final_value<const N: usize>(v: &[[f64; N]]) -> [f64; N] {
    let k = (v.len() / 20).max(1);
    let mut out = [0.0; N];
    for x in &v[v.len() - k..] {
        for i in 0..N {
            out[i] += x[i] / k as f64;
        }
    }
    out
}

/// The radiating moment tensors of all samples (see
/// [`SourceTimeFunction::radiating_moment`]), N m.
pub fn radiating(stf: &SourceTimeFunction) -> Vec<[[f64; 3]; 3]> {
    (0..stf.len()).map(|i| stf.radiating_moment(i)).collect()
}

/// Final radiating tensor (mean of the last 5 % of samples), N m.
pub fn final_moment(stf: &SourceTimeFunction) -> [[f64; 3]; 3] {
    let flat: Vec<[f64; 9]> = radiating(stf)
        .iter()
        .map(|m| {
            [
                m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
            ]
        })
        .collect();
    let f = final_value(&flat);
    [[f[0], f[1], f[2]], [f[3], f[4], f[5]], [f[6], f[7], f[8]]]
}

fn final_value_full(stf: &SourceTimeFunction) -> [[f64; 3]; 3] {
    let flat: Vec<[f64; 9]> = stf
        .moment
        .iter()
        .map(|m| {
            [
                m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
            ]
        })
        .collect();
    let f = final_value(&flat);
    [[f[0], f[1], f[2]], [f[3], f[4], f[5]], [f[6], f[7], f[8]]]
}

/// The scalar moment function m(t), N m (see the module docs).
pub fn scalar_moment_function(stf: &SourceTimeFunction) -> Vec<f64> {
    let norm = |m: &[[f64; 3]; 3]| m.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    let rm = radiating(stf);
    let mut dir = final_moment(stf);
    let peak = rm.iter().map(norm).fold(0.0, f64::max);
    if norm(&dir) < 1e-3 * peak {
        dir = *rm
            .iter()
            .max_by(|a, b| {
                norm(a)
                    .partial_cmp(&norm(b))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .unwrap_or(&dir);
    }
    let nd = norm(&dir);
    if nd == 0.0 {
        return vec![0.0; stf.len()];
    }
    rm.iter()
        .map(|m| {
            (0..3)
                .flat_map(|p| (0..3).map(move |q| (p, q)))
                .map(|(p, q)| m[p][q] * dir[p][q])
                .sum::<f64>()
                / (nd * std::f64::consts::SQRT_2)
        })
        .collect()
}

/// Rate functions and their spectra.
pub fn spectra(stf: &SourceTimeFunction) -> Spectra {
    let m = scalar_moment_function(stf);
    let (dt, mu) = uniform(&stf.time, &m);
    let t_u: Vec<f64> = (0..stf.len())
        .map(|i| stf.time[0] + i as f64 * dt)
        .collect();
    let mr = rate(&t_u, &mu);
    let mut fr = vec![[0.0; 3]; stf.len()];
    let mut frs = Vec::new();
    let (freq, mut mrs) = amplitude_spectrum(&mr, dt);
    // The central difference responds as sin(w dt) / (w dt): undo it, at most by 2x
    // (near Nyquist the response goes to zero and the spectrum is not resolved anyway).
    let fd = |f: f64| {
        let x = 2.0 * std::f64::consts::PI * f * dt;
        let r = if x > 0.0 { x.sin() / x } else { 1.0 };
        r.max(0.5)
    };
    for (a, &f) in mrs.iter_mut().zip(&freq) {
        *a /= fd(f);
    }
    for c in 0..3 {
        let v: Vec<f64> = stf.force.iter().map(|f| f[c]).collect();
        let (_, vu) = uniform(&stf.time, &v);
        let d = rate(&t_u, &vu);
        for i in 0..d.len() {
            fr[i][c] = d[i];
        }
        let mut a = amplitude_spectrum(&d, dt).1;
        for (x, &f) in a.iter_mut().zip(&freq) {
            *x /= fd(f);
        }
        frs.push(a);
    }
    let force_rate_spectrum = (0..freq.len())
        .map(|k| [frs[0][k], frs[1][k], frs[2][k]])
        .collect();
    Spectra {
        dt,
        moment_rate: mr,
        force_rate: fr,
        frequency: freq,
        moment_rate_spectrum: mrs,
        force_rate_spectrum,
    }
}

/// See [`SourceSummary::horizontal_over_vertical`].
fn horizontal_over_vertical(stf: &SourceTimeFunction) -> f64 {
    let (mut h, mut v) = (0.0f64, 0.0f64);
    for m in &stf.moment {
        h = h.max((0.5 * (m[0][0] + m[1][1])).abs());
        v = v.max(m[2][2].abs());
    }
    if v > 0.0 {
        h / v
    } else {
        f64::NAN
    }
}

/// Process a source; `impactor` gives the efficiency and momentum ratio.
pub fn summarize(stf: &SourceTimeFunction, impactor: Option<Impactor>) -> SourceSummary {
    let fm = final_moment(stf);
    let ff = final_value(&stf.force);
    let dec = decompose(&fm);
    let m = scalar_moment_function(stf);
    let sp = spectra(stf);
    let duration = stf.time[stf.len() - 1] - stf.time[0];
    let brune = fit(
        &sp.frequency,
        &sp.moment_rate_spectrum,
        1.0 / duration,
        0.1 / sp.dt,
    );
    let b = budget(stf);
    SourceSummary {
        final_moment: fm,
        final_force: ff,
        decomposition: dec,
        surface_source: surface_source(&ff, &final_value_full(stf), &stf.medium),
        seismic_moment: dec.scalar_moment,
        peak_scalar_moment: m.iter().map(|x| x.abs()).fold(0.0, f64::max),
        brune,
        budget: b,
        impactor,
        seismic_efficiency: impactor
            .map(|i| b.surface_energy.unwrap_or(b.radiated_energy) / i.kinetic_energy()),
        momentum_ratio: impactor.map(|i| -b.impulse[2] / i.momentum()),
        horizontal_over_vertical: horizontal_over_vertical(stf),
        max_antisymmetry_ratio: stf.max_antisymmetry_ratio,
        coupling_radius: stf.coupling_radius,
    }
}
