//! The chi-square's weights: what a sample's disagreement is measured
//! against.
//!
//! `w_i = 1 / ((sigma^2 + j_i^2 + (eps e_i)^2) corr)` per sample, with
//! - `sigma` the data's noise (measured before the impact), `corr` its
//!   correlation length in samples;
//! - `j_i` the model's own **jitter**: the root-mean-square difference
//!   between the current model and the same model with `K_trans` moved by
//!   +-0.1 % ([`JITTER_STEP`] decades), a change that does nothing
//!   physically visible (the peak pressure scales as sqrt(K_trans): 0.06 %).
//!   A discrete-element heap does not respond smoothly to its parameters:
//!   contacts open or close a step earlier, the local time stepping moves an
//!   element to another level, and the records differ by much more than
//!   the physics would (measured on the CI model: a 1 % change of K_trans
//!   raised the chi-square 20-fold at 40 dB SNR, where the physical change
//!   is 0.5 sigma). Without this term the fit would chase that jitter and
//!   state uncertainties far too small. It is smoothed by a running maximum
//!   over +-5 samples (it is known only from two realisations);
//! - `r_i` the model's **resolution error**: the difference between the
//!   model and the same model on a mesh whose edges are all `F` times
//!   longer (`--resolution-check F`, default [`DEFAULT_RESOLUTION_FACTOR`]),
//!   scaled to the model's own error by Richardson's rule for a method of
//!   order `p` (`--resolution-order`, default 1): `e(h) ~ (m(F h) - m(h)) /
//!   (F^p - 1)`, smoothed like the jitter. A coarser run, not a finer one,
//!   because it costs about a fifth of the model's run (fewer elements and
//!   longer steps) and because data from a finer mesh would otherwise be
//!   compared against the very difference they contain; order 1 because a
//!   discrete-element heap's records converge no faster than that in the
//!   mesh size (its contact network changes with it), and a lower order
//!   states a larger error. On the CI model the records of meshes 1.5 times
//!   apart differ by 30-130 % relative L2 in the instrument's band (12 mm
//!   at the impact): the model is not resolved there, and this term says
//!   so instead of letting the diagnosis blame the mesh on an effect;
//! - `eps e_i` a floor for model error not seen in the jitter or the
//!   resolution: `eps` (`--model-error`, default 1 %: local against global
//!   time stepping differ by 0.2-0.8 % relative L2) times the data's
//!   envelope `e`.
//!
//! The weights depend on the data and on the current model's jitter, not
//! on the model being compared (the per-channel gains that the comparison
//! fits, [`super::gains`], are profiled out with their prior), so each round's chi-square is a
//! least-squares objective; they are recomputed when an effect is added.

use super::observed::Observed;
use super::spectral::envelope;

/// Default edge-length factor of the resolution check's coarser mesh.
pub const DEFAULT_RESOLUTION_FACTOR: f64 = 1.5;

/// The K_trans step of the jitter runs, decades (0.1 %).
pub const JITTER_STEP: f64 = 0.0005;

/// Per channel, per sample weights (empty for unusable channels).
#[derive(Clone, Debug)]
pub struct Weights {
    /// The weights.
    pub w: Vec<Vec<f64>>,
    /// Per channel: RMS jitter over RMS data (0 when not measured).
    pub jitter_ratio: Vec<f64>,
    /// Per channel: RMS resolution error over RMS data (0 when not
    /// measured).
    pub resolution_ratio: Vec<f64>,
    /// How the resolution error was estimated, for the report (empty: it
    /// was not).
    pub resolution_note: String,
    /// The jitter realisations (per run, per channel: jittered minus
    /// current model), for the features' model uncertainty.
    pub jitter: Vec<Vec<Vec<f64>>>,
    /// The model-error floor, a fraction.
    pub eps: f64,
    /// The prior standard deviation of each channel's gain
    /// ([`super::gains`]); 0 fixes the gains at 1.
    pub gain_sigma: f64,
    /// Per observed feature ([`super::observed_features`]): the model's
    /// own spread of it, in its unit (the jitter runs' RMS change and the
    /// resolution error, in quadrature); empty when there are none.
    pub feature_spread: Vec<f64>,
}

fn running_max(x: &[f64], half: usize) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half + 1).min(n);
            x[lo..hi].iter().fold(0.0f64, |m, v| m.max(*v))
        })
        .collect()
}

impl Weights {
    /// Weights from the noise, the model-error floor `eps` and, when given,
    /// the jitter realisations (per run, per channel: the modelled samples
    /// minus the current model's), the resolution error (per channel: its
    /// estimate on each sample, already scaled to the model's own error;
    /// `None` when not estimated) and the gains' prior `gain_sigma`.
    pub fn new(
        obs: &Observed,
        eps: f64,
        jitter: &[Vec<Vec<f64>>],
        resolution: Option<(&[Vec<f64>], String)>,
        gain_sigma: f64,
    ) -> Weights {
        let mut res_ratio = Vec::with_capacity(obs.channels.len());
        let mut w = Vec::with_capacity(obs.channels.len());
        let mut ratio = Vec::with_capacity(obs.channels.len());
        for (k, c) in obs.channels.iter().enumerate() {
            if !c.usable() {
                w.push(Vec::new());
                ratio.push(0.0);
                res_ratio.push(0.0);
                continue;
            }
            let n = c.data.len();
            let env = running_max(&envelope(&c.data), 2);
            let mut j2 = vec![0.0; n];
            for run in jitter {
                for i in 0..n {
                    let d = run[k][i];
                    if d.is_finite() {
                        j2[i] += d * d / jitter.len() as f64;
                    }
                }
            }
            let j: Vec<f64> = running_max(&j2.iter().map(|v| v.sqrt()).collect::<Vec<_>>(), 5);
            let r: Vec<f64> = match &resolution {
                Some((diff, _)) => running_max(
                    &diff[k]
                        .iter()
                        .map(|v| if v.is_finite() { v.abs() } else { 0.0 })
                        .collect::<Vec<_>>(),
                    5,
                ),
                None => vec![0.0; n],
            };
            let (mut sj, mut sr, mut sd) = (0.0, 0.0, 0.0);
            for i in 0..n {
                if c.time(i) >= 0.0 {
                    sj += j[i] * j[i];
                    sr += r[i] * r[i];
                    sd += c.data[i] * c.data[i];
                }
            }
            ratio.push((sj / sd.max(1e-300)).sqrt());
            res_ratio.push((sr / sd.max(1e-300)).sqrt());
            w.push(
                (0..n)
                    .map(|i| {
                        let s2 =
                            c.noise * c.noise + j[i] * j[i] + r[i] * r[i] + (eps * env[i]).powi(2);
                        1.0 / (s2 * c.corr)
                    })
                    .collect(),
            );
        }
        Weights {
            w,
            jitter_ratio: ratio,
            resolution_ratio: res_ratio,
            resolution_note: resolution.map(|r| r.1).unwrap_or_default(),
            jitter: jitter.to_vec(),
            eps,
            gain_sigma,
            feature_spread: Vec::new(),
        }
    }
}
