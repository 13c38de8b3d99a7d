//! Features of one record, measured the same way on the data and on the
//! model seen through the same channel, each with its noise uncertainty:
//!
//! - **arrival**: first time `|x|` reaches 20 % of its peak (and at least
//!   5 noise standard deviations), interpolated; uncertainty
//!   `max(dt / 2, sigma / |dx/dt|)` at the crossing. Only when the peak is
//!   at least 10 sigma;
//! - **peak**: the largest `|x|` after first contact, uncertainty sigma;
//! - **width**: the full width at half maximum of the envelope around its
//!   peak, uncertainty `2 dt + width sigma / peak`;
//! - **late motion**: the mean velocity over the last quarter of the record
//!   (acceleration integrated from first contact; velocity as is), whose
//!   sign is the late polarity (a rebound turns it positive on a vertical
//!   channel); uncertainty that of integrated noise,
//!   `sigma dt sqrt(n corr)` for an accelerometer.
//!
//! These uncertainties are first-order noise propagation. The comparison
//! ([`super::compare`]) widens the model's by the features' spread over the
//! model's jitter realisations and by the model-error floor on the
//! amplitudes, so that a residual in sigmas says what neither the noise
//! nor the model's own reproducibility can make.

use super::observed::ObservedChannel;
use super::spectral::envelope;
use super::stations::Quantity;
use serde::Serialize;

/// A measured value with its one-sigma uncertainty.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Measured {
    /// Value.
    pub value: f64,
    /// One standard deviation.
    pub sigma: f64,
}

/// The features of one record.
#[derive(Clone, Debug, Serialize)]
pub struct Features {
    /// Arrival time, s.
    pub arrival: Option<Measured>,
    /// Peak |x|, physical units.
    pub peak: Measured,
    /// Time of the peak, s.
    pub peak_time: f64,
    /// Pulse width (FWHM of the envelope), s.
    pub width: Option<Measured>,
    /// Mean velocity over the last quarter of the record, m/s.
    pub late_velocity: Measured,
}

/// Fraction of the peak for the arrival pick.
pub const PICK_FRACTION: f64 = 0.2;

/// Features of `x`, samples of channel `c` (its times, noise and
/// quantity), over the samples from first contact to the last finite one.
pub fn measure(c: &ObservedChannel, x: &[f64]) -> Features {
    let i0 = (0..x.len()).find(|&i| c.time(i) >= 0.0).unwrap_or(x.len());
    let i1 = x
        .iter()
        .rposition(|v| v.is_finite())
        .map_or(i0, |k| k + 1)
        .max(i0);
    let w = &x[i0..i1];
    let sigma = c.noise;
    let dt = c.dt;
    let t = |k: usize| c.time(i0 + k);
    let (mut kp, mut peak) = (0usize, 0.0f64);
    for (k, v) in w.iter().enumerate() {
        if v.abs() > peak {
            peak = v.abs();
            kp = k;
        }
    }
    let arrival = if peak >= 10.0 * sigma && !w.is_empty() {
        let level = (PICK_FRACTION * peak).max(5.0 * sigma);
        w.iter().position(|v| v.abs() >= level).map(|k| {
            if k == 0 {
                return Measured {
                    value: t(0),
                    sigma: dt / 2.0,
                };
            }
            let (a, b) = (w[k - 1].abs(), w[k].abs());
            let frac = if b > a {
                ((level - a) / (b - a)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let slope = (b - a).abs() / dt;
            Measured {
                value: t(k - 1) + frac * dt,
                sigma: (dt / 2.0).max(if slope > 0.0 { sigma / slope } else { dt }),
            }
        })
    } else {
        None
    };
    let width = if peak >= 10.0 * sigma && w.len() > 4 {
        let env = envelope(w);
        let (ke, pe) = env
            .iter()
            .enumerate()
            .fold((0, 0.0f64), |a, (k, &v)| if v > a.1 { (k, v) } else { a });
        let half = 0.5 * pe;
        let left = (0..ke).rev().find(|&k| env[k] < half);
        let right = (ke..env.len()).find(|&k| env[k] < half);
        match (left, right) {
            (Some(l), Some(r)) => {
                let wd = (r - l) as f64 * dt;
                Some(Measured {
                    value: wd,
                    sigma: 2.0 * dt + wd * sigma / pe.max(1e-300),
                })
            }
            _ => None,
        }
    } else {
        None
    };
    let n = w.len();
    let q0 = n - n / 4;
    let late_velocity = match c.quantity {
        Quantity::Acceleration => {
            let mut v = 0.0;
            let mut sum = 0.0;
            for k in 1..n {
                v += 0.5 * (w[k] + w[k - 1]) * dt;
                if k >= q0 {
                    sum += v;
                }
            }
            Measured {
                value: if n / 4 > 0 {
                    sum / (n - q0.max(1)) as f64
                } else {
                    0.0
                },
                sigma: sigma * dt * (n as f64 * c.corr).sqrt(),
            }
        }
        Quantity::Velocity => {
            let m = n - q0;
            Measured {
                value: if m > 0 {
                    w[q0..].iter().sum::<f64>() / m as f64
                } else {
                    0.0
                },
                sigma: sigma / ((m.max(1)) as f64 / c.corr).max(1.0).sqrt(),
            }
        }
        Quantity::Displacement => {
            // Mean slope of the displacement over the last quarter.
            let m = n - q0;
            let value = if m > 1 {
                (w[n - 1] - w[q0]) / ((m - 1) as f64 * dt)
            } else {
                0.0
            };
            Measured {
                value,
                sigma: 2.0_f64.sqrt() * sigma / (m.max(2) as f64 * dt),
            }
        }
    };
    Features {
        arrival,
        peak: Measured { value: peak, sigma },
        peak_time: t(kp),
        width,
        late_velocity,
    }
}

/// Residual of a feature, model against data, in noise units.
pub fn z(obs: Measured, model: Measured) -> f64 {
    let s = (obs.sigma * obs.sigma + model.sigma * model.sigma).sqrt();
    if s > 0.0 {
        (model.value - obs.value) / s
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel(n: usize, dt: f64, noise: f64) -> ObservedChannel {
        ObservedChannel {
            station: "S".into(),
            id: "XX.S..HNZ".into(),
            position: [0.0, 0.0, -0.2],
            direction: [0.0, 0.0, 1.0],
            quantity: Quantity::Acceleration,
            response: None,
            t0: 0.0,
            dt,
            data: vec![0.0; n],
            noise,
            corr: 1.0,
            flags: vec![],
            notes: vec![],
        }
    }

    #[test]
    fn features_of_a_wave_packet() {
        // A Gaussian-modulated 10 kHz sine: its envelope is the Gaussian of
        // standard deviation s, whose FWHM is 2 sqrt(2 ln 2) s; |x| first
        // reaches 20 % of the peak about sqrt(2 ln 5) s before the peak
        // (within a carrier period, 1e-4 s, as the carrier's crests sample
        // the envelope).
        let (dt, s, tp, f) = (1e-6, 1e-4, 1e-3, 1.0e4);
        let x: Vec<f64> = (0..2000)
            .map(|i| {
                let t = i as f64 * dt;
                50.0 * (-0.5 * ((t - tp) / s).powi(2)).exp()
                    * (2.0 * std::f64::consts::PI * f * (t - tp)).cos()
            })
            .collect();
        let c = channel(2000, dt, 0.01);
        let fe = measure(&c, &x);
        assert!((fe.peak.value - 50.0).abs() < 1e-6);
        let a = fe.arrival.unwrap().value;
        let expect = tp - (2.0 * 5f64.ln()).sqrt() * s;
        assert!((a - expect).abs() < 1.0 / f, "{a} vs {expect}");
        let wd = fe.width.unwrap().value;
        let fwhm = 2.0 * (2.0 * 2f64.ln()).sqrt() * s;
        assert!((wd - fwhm).abs() < 0.02 * fwhm, "{wd} vs {fwhm}");
    }

    #[test]
    fn late_velocity_is_the_integral_of_a_pulse() {
        // The integral of a Gaussian of height 50 is 50 s sqrt(2 pi).
        let (dt, s, tp) = (1e-5, 1e-4, 1e-3);
        let x: Vec<f64> = (0..300)
            .map(|i| 50.0 * (-0.5 * ((i as f64 * dt - tp) / s).powi(2)).exp())
            .collect();
        let fe = measure(&channel(300, dt, 0.01), &x);
        let v = fe.late_velocity.value;
        let expect = 50.0 * s * (2.0 * std::f64::consts::PI).sqrt();
        assert!((v / expect - 1.0).abs() < 1e-3, "{v} vs {expect}");
    }

    #[test]
    fn no_arrival_below_ten_sigma() {
        let x: Vec<f64> = (0..100).map(|i| if i == 50 { 0.5 } else { 0.0 }).collect();
        let f = measure(&channel(100, 1e-5, 0.1), &x);
        assert!(f.arrival.is_none() && f.width.is_none());
    }
}
