//! Model against data, sensor by sensor and feature by feature.
//!
//! The misfit that the diagnosis minimises is the waveform chi-square over
//! the samples from first contact to the model's end, counted in
//! independent samples: `chi2_c = sum w_i (d_i - m_i)^2` per channel, with
//! the weights of [`super::weights`] (noise, the model's own jitter and a
//! model-error floor), and `n_c = n / corr` independent samples. A model
//! right to within noise and model error has `chi2 ~ n` (reduced
//! chi-square ~ 1), so the *excess* `chi2 - n` is what a missing effect
//! must explain. Each channel's model is first scaled by its fitted gain
//! ([`super::gains`]: a nuisance parameter with a prior), whose prior term
//! is part of the channel's chi-square; everything below (windows,
//! features, time-frequency misfits) is measured on the scaled model.
//!
//! Observed features (published measurements,
//! [`super::observed_features`]) add one independent sample each: their
//! residual over the quadrature sum of their stated sigma, the model's own
//! spread of them (jitter and resolution runs) and, for amplitudes, the
//! model-error floor.
//!
//! Besides the total: per channel the relative L2 misfit, the chi-square in
//! three time windows (before the observed arrival, the main pulse up to
//! two widths after its peak, the late record), the time-frequency envelope
//! and phase misfits; per station the features of [`super::features`] as
//! residuals in noise units; per line of sensors (vertical, shallow,
//! oblique, by their direction from the impact point) the move-out
//! velocity and the log-log slope of peak amplitude against range.

use super::features::{measure, z, Features, Measured};
use super::forward::{features_of, Modelled};
use super::gains::{self, Sums};
use super::observed::Observed;
use super::spectral::{log_freqs, tf_misfits};
use super::weights::Weights;
use crate::study::picks::{fit_moveout, Moveout};
use serde::Serialize;

/// Names of the time windows.
pub const WINDOWS: [&str; 3] = ["before arrival", "main pulse", "late"];

/// Frequencies of the time-frequency misfits, Hz (the lab band).
pub fn tf_band(dt: f64) -> Vec<f64> {
    log_freqs(300.0, (0.2 / dt).min(30000.0), 16)
}

/// One channel's misfit.
#[derive(Clone, Debug, Serialize)]
pub struct ChannelMisfit {
    /// `NET.STA.LOC.CHA`.
    pub id: String,
    /// Station.
    pub station: String,
    /// Chi-square in independent samples.
    pub chi2: f64,
    /// Independent samples.
    pub n: f64,
    /// The fitted gain (data over model, with its prior).
    pub gain: f64,
    /// Its standard deviation.
    pub gain_sigma: f64,
    /// The gain prior's term in `chi2`.
    pub gain_penalty: f64,
    /// `||d - g m|| / ||d||`.
    pub rel_l2: f64,
    /// Chi-square per window ([`WINDOWS`]), without the gain's prior term.
    pub windows: [f64; 3],
    /// Independent samples per window.
    pub windows_n: [f64; 3],
    /// Time-frequency envelope misfit (single-valued).
    pub envelope_misfit: f64,
    /// Time-frequency phase misfit (single-valued).
    pub phase_misfit: f64,
    /// Signed envelope misfit per frequency of [`tf_band`] (positive: the
    /// model too strong there).
    pub envelope_by_frequency: Vec<f64>,
}

/// A feature residual.
#[derive(Clone, Debug, Serialize)]
pub struct FeatureResidual {
    /// Station, or the line for move-out and decay.
    pub at: String,
    /// Feature name.
    pub feature: String,
    /// In the data.
    pub observed: f64,
    /// In the model.
    pub modelled: f64,
    /// Model minus data in noise units.
    pub z: f64,
}

/// A line of sensors.
#[derive(Clone, Debug, Serialize)]
pub struct LineFit {
    /// `vertical`, `shallow` or `oblique`.
    pub line: String,
    /// Stations in it.
    pub stations: Vec<String>,
    /// Move-out in the data.
    pub moveout_observed: Option<Moveout>,
    /// Move-out in the model.
    pub moveout_modelled: Option<Moveout>,
}

/// The comparison of one model with the data.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Per usable channel.
    pub channels: Vec<ChannelMisfit>,
    /// Feature residuals.
    pub features: Vec<FeatureResidual>,
    /// Residuals of the observed features ([`super::observed_features`]),
    /// each one independent sample of `chi2` and `n`.
    pub observed_features: Vec<FeatureResidual>,
    /// Lines of sensors.
    pub lines: Vec<LineFit>,
    /// Total chi-square.
    pub chi2: f64,
    /// Total independent samples.
    pub n: f64,
}

impl Comparison {
    /// Reduced chi-square.
    pub fn reduced(&self) -> f64 {
        self.chi2 / self.n.max(1.0)
    }
    /// Chi-square beyond the noise's expectation (not below 0).
    pub fn excess(&self) -> f64 {
        (self.chi2 - self.n).max(0.0)
    }
}

/// The line a station belongs to, by its direction from the impact point.
pub fn line_of(p: [f64; 3]) -> &'static str {
    let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt().max(1e-12);
    let depth = -p[2];
    if depth >= r * 15f64.to_radians().cos() {
        "vertical"
    } else if depth <= 0.25 * r {
        "shallow"
    } else {
        "oblique"
    }
}

fn distance(p: [f64; 3]) -> f64 {
    (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
}

/// Compare `m` with the usable channels of `obs`, with the weights `wt`.
pub fn compare(obs: &Observed, wt: &Weights, m: &Modelled) -> Comparison {
    let mut channels = Vec::new();
    // Per station: the channel with the largest observed peak.
    let mut main: Vec<(String, [f64; 3], Features, Features, f64)> = Vec::new();
    for (k, c) in obs.channels.iter().enumerate() {
        if !c.usable() {
            continue;
        }
        if wt.w[k].is_empty() {
            continue;
        }
        let raw = &m.channels[k];
        let idx: Vec<usize> = (0..c.data.len())
            .filter(|&i| c.time(i) >= 0.0 && raw[i].is_finite())
            .collect();
        if idx.is_empty() {
            continue;
        }
        let mut sums = Sums::default();
        for &i in &idx {
            sums.add(wt.w[k][i], c.data[i], raw[i]);
        }
        let gain = gains::fit(&sums, wt.gain_sigma);
        let scaled: Vec<f64> = raw.iter().map(|v| gain.value * v).collect();
        let mx = &scaled;
        let mut fo = measure(c, &c.data);
        let mut fm = measure(c, mx);
        // The peak's uncertainty includes the model's jitter and error floor
        // at the observed peak (the weights' variance there).
        let kp = (((fo.peak_time - c.t0) / c.dt).round().max(0.0) as usize).min(c.data.len() - 1);
        let s_peak = (1.0 / (wt.w[k][kp] * c.corr)).sqrt();
        fo.peak.sigma = fo.peak.sigma.max(s_peak / 2f64.sqrt());
        fm.peak.sigma = fm.peak.sigma.max(s_peak / 2f64.sqrt());
        model_spread(&mut fm, c, mx, k, wt);
        let t_arr = fo.arrival.map_or(0.0, |a| a.value);
        let t_end = fo.peak_time + 2.0 * fo.width.map_or(1e-3, |w| w.value);
        let (mut chi2, mut num, mut den) = (0.0, 0.0, 0.0);
        let mut win = [0.0; 3];
        let mut win_n = [0.0; 3];
        for &i in &idx {
            let r = c.data[i] - mx[i];
            let t = c.time(i);
            let w = if t < t_arr {
                0
            } else if t < t_end {
                1
            } else {
                2
            };
            let wi = wt.w[k][i];
            chi2 += r * r * wi;
            win[w] += r * r * wi;
            win_n[w] += 1.0 / c.corr;
            num += r * r;
            den += c.data[i] * c.data[i];
        }
        let d: Vec<f64> = idx.iter().map(|&i| c.data[i]).collect();
        let mv: Vec<f64> = idx.iter().map(|&i| mx[i]).collect();
        let (em, pm, by_f) = tf_misfits(&d, &mv, c.dt, &tf_band(c.dt), 3.0 * c.noise);
        channels.push(ChannelMisfit {
            id: c.id.clone(),
            station: c.station.clone(),
            chi2: chi2 + gain.penalty,
            n: idx.len() as f64 / c.corr,
            gain: gain.value,
            gain_sigma: gain.sigma,
            gain_penalty: gain.penalty,
            rel_l2: (num / den.max(1e-300)).sqrt(),
            windows: win,
            windows_n: win_n,
            envelope_misfit: em,
            phase_misfit: pm,
            envelope_by_frequency: by_f,
        });
        let p = fo.peak.value;
        match main.iter_mut().find(|s| s.0 == c.station) {
            Some(s) if s.4 >= p => {}
            Some(s) => *s = (c.station.clone(), c.position, fo, fm, p),
            None => main.push((c.station.clone(), c.position, fo, fm, p)),
        }
    }
    let mut features = Vec::new();
    let mut push = |at: &str, name: &str, o: Option<Measured>, mm: Option<Measured>| {
        if let (Some(o), Some(mm)) = (o, mm) {
            features.push(FeatureResidual {
                at: at.to_string(),
                feature: name.to_string(),
                observed: o.value,
                modelled: mm.value,
                z: z(o, mm),
            });
        }
    };
    for (st, _, fo, fm, _) in &main {
        push(st, "arrival time (s)", fo.arrival, fm.arrival);
        push(st, "peak amplitude", Some(fo.peak), Some(fm.peak));
        push(st, "pulse width (s)", fo.width, fm.width);
        push(
            st,
            "late velocity (m/s)",
            Some(fo.late_velocity),
            Some(fm.late_velocity),
        );
    }
    let mut lines = Vec::new();
    for line in ["vertical", "shallow", "oblique"] {
        let members: Vec<&(String, [f64; 3], Features, Features, f64)> =
            main.iter().filter(|s| line_of(s.1) == line).collect();
        if members.is_empty() {
            continue;
        }
        let fit = |pick: &dyn Fn(&Features) -> Option<Measured>| {
            let (r, t): (Vec<f64>, Vec<f64>) =
                members.iter().filter_map(|s| pick_pair(s, pick)).unzip();
            fit_moveout(&r, &t)
        };
        let mo = fit(&|f: &Features| f.arrival);
        let mm = fit_modelled(&members);
        if let (Some(a), Some(b)) = (mo, mm) {
            push(
                line,
                "move-out velocity (m/s)",
                Some(Measured {
                    value: a.velocity,
                    sigma: a.sigma.max(1e-9),
                }),
                Some(Measured {
                    value: b.velocity,
                    sigma: b.sigma.max(1e-9),
                }),
            );
        }
        // Peak decay: log-log slope against range.
        let (so, sm) = (decay(&members, true), decay(&members, false));
        if let (Some(a), Some(b)) = (so, sm) {
            push(line, "peak decay slope", Some(a), Some(b));
        }
        lines.push(LineFit {
            line: line.to_string(),
            stations: members.iter().map(|s| s.0.clone()).collect(),
            moveout_observed: mo,
            moveout_modelled: mm,
        });
    }
    let mut chi2: f64 = channels.iter().map(|c| c.chi2).sum();
    let mut n: f64 = channels.iter().map(|c| c.n).sum();
    let mut observed_features = Vec::new();
    if let Some(f) = &obs.features {
        for (k, (feat, model)) in f.features.iter().zip(features_of(m, f)).enumerate() {
            let spread = wt.feature_spread.get(k).copied().unwrap_or(0.0);
            let (modelled, z) = match model {
                Some(v) => {
                    let floor = if feat.amplitude { wt.eps * v } else { 0.0 };
                    let s = (feat.sigma.powi(2) + spread.powi(2) + floor.powi(2)).sqrt();
                    (v, (v - feat.value) / s)
                }
                None => (f64::NAN, UNMEASURED_Z),
            };
            chi2 += z * z;
            n += 1.0;
            observed_features.push(FeatureResidual {
                at: f.path.clone(),
                feature: feat.label.clone(),
                observed: feat.value,
                modelled,
                z,
            });
        }
    }
    Comparison {
        channels,
        features,
        observed_features,
        lines,
        chi2,
        n,
    }
}

/// The residual, in standard deviations, of an observed feature that the
/// model's record does not show (no pick, a window past its end): five, so
/// that a model that loses a feature pays for it as for a clear miss
/// without one such feature outweighing the rest.
pub const UNMEASURED_Z: f64 = 5.0;

fn pick_pair(
    s: &(String, [f64; 3], Features, Features, f64),
    pick: &dyn Fn(&Features) -> Option<Measured>,
) -> Option<(f64, f64)> {
    pick(&s.2).map(|a| (distance(s.1), a.value))
}

fn fit_modelled(members: &[&(String, [f64; 3], Features, Features, f64)]) -> Option<Moveout> {
    let (r, t): (Vec<f64>, Vec<f64>) = members
        .iter()
        .filter_map(|s| s.3.arrival.map(|a| (distance(s.1), a.value)))
        .unzip();
    fit_moveout(&r, &t)
}

/// Widen the model's feature uncertainties by the features' spread over
/// the jitter realisations (the same features measured on the model plus
/// each jitter difference) and by the model-error floor on the amplitudes.
fn model_spread(
    fm: &mut Features,
    c: &super::observed::ObservedChannel,
    mx: &[f64],
    k: usize,
    wt: &Weights,
) {
    let mut s_arr = 0.0;
    let mut s_peak = 0.0;
    let mut s_width = 0.0;
    let mut s_late = 0.0;
    let nj = wt.jitter.len().max(1) as f64;
    for run in &wt.jitter {
        let Some(d) = run.get(k) else { continue };
        if d.len() != mx.len() {
            continue;
        }
        let y: Vec<f64> = mx.iter().zip(d).map(|(a, b)| a + b).collect();
        let fj = measure(c, &y);
        if let (Some(a), Some(b)) = (fm.arrival, fj.arrival) {
            s_arr += (a.value - b.value).powi(2) / nj;
        }
        s_peak += (fm.peak.value - fj.peak.value).powi(2) / nj;
        if let (Some(a), Some(b)) = (fm.width, fj.width) {
            s_width += (a.value - b.value).powi(2) / nj;
        }
        s_late += (fm.late_velocity.value - fj.late_velocity.value).powi(2) / nj;
    }
    let eps = wt.eps;
    let widen = |m: &mut Measured, extra2: f64| {
        m.sigma = (m.sigma * m.sigma + extra2).sqrt();
    };
    if let Some(a) = fm.arrival.as_mut() {
        widen(a, s_arr);
    }
    let p = fm.peak.value;
    widen(&mut fm.peak, s_peak + (eps * p).powi(2));
    if let Some(w) = fm.width.as_mut() {
        widen(w, s_width);
    }
    let v = fm.late_velocity.value;
    widen(&mut fm.late_velocity, s_late + (eps * v).powi(2));
}

/// Least-squares slope of log peak against log range, with its standard
/// error (at least 3 stations at distinct ranges).
fn decay(
    members: &[&(String, [f64; 3], Features, Features, f64)],
    observed: bool,
) -> Option<Measured> {
    let pts: Vec<(f64, f64)> = members
        .iter()
        .map(|s| {
            let f = if observed { &s.2 } else { &s.3 };
            (distance(s.1).ln(), f.peak.value.max(1e-300).ln())
        })
        .collect();
    let n = pts.len();
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx;
    let ss: f64 = pts
        .iter()
        .map(|p| (p.1 - my - slope * (p.0 - mx)).powi(2))
        .sum();
    let sigma = if n > 2 {
        (ss / (nf - 2.0) / sxx).sqrt()
    } else {
        0.0
    };
    Some(Measured {
        value: slope,
        sigma: sigma.max(0.02),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_by_direction() {
        assert_eq!(line_of([0.0, 0.0, -0.21]), "vertical");
        assert_eq!(line_of([0.2, 0.05, -0.03]), "shallow");
        assert_eq!(line_of([0.21, 0.05, -0.21]), "oblique");
    }
}
