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
//! - `eps e_i` a floor for model error not seen in the jitter: `eps`
//!   (`--model-error`, default 1 %: local against global time stepping
//!   differ by 0.2-0.8 % relative L2) times the data's envelope `e`.
//!
//! The weights depend on the data and on the current model's jitter, not
//! on the model being compared (the per-channel gains that the comparison
//! fits, [`super::gains`], are profiled out with their prior), so each round's chi-square is a
//! least-squares objective; they are recomputed when an effect is added.

use super::observed::Observed;
use super::spectral::envelope;

/// The K_trans step of the jitter runs, decades (0.1 %).
pub const JITTER_STEP: f64 = 0.0005;

/// Per channel, per sample weights (empty for unusable channels).
#[derive(Clone, Debug)]
pub struct Weights {
    /// The weights.
    pub w: Vec<Vec<f64>>,
    /// Per channel: RMS jitter over RMS data (0 when not measured).
    pub jitter_ratio: Vec<f64>,
    /// The jitter realisations (per run, per channel: jittered minus
    /// current model), for the features' model uncertainty.
    pub jitter: Vec<Vec<Vec<f64>>>,
    /// The model-error floor, a fraction.
    pub eps: f64,
    /// The prior standard deviation of each channel's gain
    /// ([`super::gains`]); 0 fixes the gains at 1.
    pub gain_sigma: f64,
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
    /// minus the current model's), and the gains' prior `gain_sigma`.
    pub fn new(obs: &Observed, eps: f64, jitter: &[Vec<Vec<f64>>], gain_sigma: f64) -> Weights {
        let mut w = Vec::with_capacity(obs.channels.len());
        let mut ratio = Vec::with_capacity(obs.channels.len());
        for (k, c) in obs.channels.iter().enumerate() {
            if !c.usable() {
                w.push(Vec::new());
                ratio.push(0.0);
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
            let (mut sj, mut sd) = (0.0, 0.0);
            for i in 0..n {
                if c.time(i) >= 0.0 {
                    sj += j[i] * j[i];
                    sd += c.data[i] * c.data[i];
                }
            }
            ratio.push((sj / sd.max(1e-300)).sqrt());
            w.push(
                (0..n)
                    .map(|i| {
                        let s2 = c.noise * c.noise + j[i] * j[i] + (eps * env[i]).powi(2);
                        1.0 / (s2 * c.corr)
                    })
                    .collect(),
            );
        }
        Weights {
            w,
            jitter_ratio: ratio,
            jitter: jitter.to_vec(),
            eps,
            gain_sigma,
        }
    }
}
