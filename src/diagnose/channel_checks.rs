//! Checks of each observed channel against the model as given, before any
//! fit: a channel that records nothing where the model has a strong signal
//! (a dead sensor, a broken cable, a channel wired to nothing), and one
//! whose polarity is reversed (a sensor mounted upside down, a wrong sign in
//! the station file).
//!
//! Only channels where the model's peak is at least [`CHECKABLE_SNR`] noise
//! deviations are judged: a weak channel can be neither, as far as the data
//! can tell.
//! - **Dead**: the data's largest sample after first contact is below
//!   [`DEAD_PEAK_SNR`] noise deviations (pure Gaussian noise reaches 5
//!   sigma once in about 3.5 million independent samples, and these records
//!   have thousands), while the model's is at least [`CHECKABLE_SNR`]. No
//!   effect of the catalog changes a record's amplitude four-fold at one
//!   channel alone, so the channel is flagged and left out.
//! - **Reversed**: both the data and the model are strong, their zero-lag
//!   correlation is below [`REVERSED_CC`] and their first motions (the sign
//!   of the first excursion beyond [`FIRST_MOTION`] of the peak) are
//!   opposite. Two independent signs must agree because an effect that
//!   shifts arrivals by half a period can turn the correlation negative
//!   alone, but it does not turn the first motion over. The channel is used
//!   with its samples negated, and the correction is reported.
//!
//! Why these are checked here and not fitted: a per-channel gain of -1 or 0
//! is far outside the gain prior ([`super::gains`]), whose penalty would
//! then dominate the misfit of everything the diagnosis compares; a sensor
//! that is mounted wrongly is a fact about the data, to be said once.

use super::forward::Modelled;
use super::observed::Observed;
use serde::Serialize;

/// Model peaks below this many noise deviations are not judged.
pub const CHECKABLE_SNR: f64 = 20.0;
/// Data peaks below this many noise deviations record nothing.
pub const DEAD_PEAK_SNR: f64 = 5.0;
/// Zero-lag correlation below which a channel may be reversed.
pub const REVERSED_CC: f64 = -0.5;
/// The first motion is the sign of the first sample beyond this fraction
/// of the record's peak.
pub const FIRST_MOTION: f64 = 0.3;

/// One channel's check.
#[derive(Clone, Debug, Serialize)]
pub struct ChannelCheck {
    /// `NET.STA.LOC.CHA`.
    pub id: String,
    /// The model's peak after first contact, in noise deviations.
    pub model_peak_snr: f64,
    /// The data's peak after first contact, in noise deviations.
    pub data_peak_snr: f64,
    /// Zero-lag correlation of data and model after first contact.
    pub zero_lag_cc: f64,
    /// First-motion signs (data, model): +1, -1, or 0 when none.
    pub first_motion: (i8, i8),
    /// `ok`, `weak` (not judged), `dead` or `reversed`.
    pub verdict: &'static str,
}

fn first_motion(x: &[f64]) -> i8 {
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if peak == 0.0 {
        return 0;
    }
    x.iter()
        .find(|v| v.abs() > FIRST_MOTION * peak)
        .map_or(0, |v| if *v > 0.0 { 1 } else { -1 })
}

/// Check every usable channel of `obs` against the model as given, `m`
/// (seen through the same channels).
pub fn check(obs: &Observed, m: &Modelled) -> Vec<ChannelCheck> {
    let mut out = Vec::new();
    for (k, c) in obs.channels.iter().enumerate() {
        if !c.usable() {
            continue;
        }
        let idx: Vec<usize> = (0..c.data.len())
            .filter(|&i| c.time(i) >= 0.0 && m.channels[k][i].is_finite())
            .collect();
        let d: Vec<f64> = idx.iter().map(|&i| c.data[i]).collect();
        let y: Vec<f64> = idx.iter().map(|&i| m.channels[k][i]).collect();
        let peak = |x: &[f64]| x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let noise = c.noise.max(1e-300);
        let (pd, pm) = (peak(&d) / noise, peak(&y) / noise);
        let dm: f64 = d.iter().zip(&y).map(|(a, b)| a * b).sum();
        let dd: f64 = d.iter().map(|a| a * a).sum();
        let mm: f64 = y.iter().map(|a| a * a).sum();
        let cc = if dd > 0.0 && mm > 0.0 {
            dm / (dd * mm).sqrt()
        } else {
            0.0
        };
        let fm = (first_motion(&d), first_motion(&y));
        let verdict = if pm < CHECKABLE_SNR {
            "weak"
        } else if pd < DEAD_PEAK_SNR {
            "dead"
        } else if pd >= CHECKABLE_SNR && cc < REVERSED_CC && fm.0 * fm.1 == -1 {
            "reversed"
        } else {
            "ok"
        };
        out.push(ChannelCheck {
            id: c.id.clone(),
            model_peak_snr: pm,
            data_peak_snr: pd,
            zero_lag_cc: cc,
            first_motion: fm,
            verdict,
        });
    }
    out
}

/// `obs` with the checks' verdicts applied: dead channels flagged (left
/// out), reversed ones negated with a note.
pub fn apply(obs: &Observed, checks: &[ChannelCheck]) -> Observed {
    let mut o = obs.clone();
    for ch in checks {
        let Some(c) = o.channels.iter_mut().find(|c| c.id == ch.id) else {
            continue;
        };
        match ch.verdict {
            "dead" => c.flags.push(format!(
                "dead: its largest sample after first contact is {:.1} noise deviations where the model's is {:.0}",
                ch.data_peak_snr, ch.model_peak_snr
            )),
            "reversed" => {
                for v in c.data.iter_mut() {
                    *v = -*v;
                }
                c.notes.push(format!(
                    "polarity reversed against the model (zero-lag correlation {:.2}, first motion {:+} in the data, {:+} in the model): used negated; check the sensor's mounting or the direction in the station file",
                    ch.zero_lag_cc, ch.first_motion.0, ch.first_motion.1
                ));
            }
            _ => {}
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::observed::ObservedChannel;
    use crate::diagnose::stations::Quantity;

    fn pulse(n: usize, amp: f64, shift: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = i as f64 - 40.0 - shift as f64;
                amp * (-t * t / 50.0).exp() * (t / 5.0).sin().signum().max(-0.2)
            })
            .collect()
    }

    fn observed(data: Vec<Vec<f64>>) -> Observed {
        Observed {
            source: "test".into(),
            channels: data
                .into_iter()
                .enumerate()
                .map(|(k, d)| ObservedChannel {
                    station: format!("S{k}"),
                    id: format!("XX.S{k}..HNZ"),
                    position: [0.1, 0.0, -0.1],
                    direction: [0.0, 0.0, 1.0],
                    quantity: Quantity::Acceleration,
                    response: None,
                    t0: 0.0,
                    dt: 1e-5,
                    data: d,
                    noise: 1.0,
                    corr: 1.0,
                    flags: Vec::new(),
                    notes: Vec::new(),
                })
                .collect(),
            features: None,
        }
    }

    #[test]
    fn dead_reversed_weak_and_sound_channels() {
        let model = pulse(200, 100.0, 0);
        let m = Modelled {
            channels: vec![model.clone(); 4],
            sensors: Vec::new(),
            dir: Default::default(),
        };
        let quiet: Vec<f64> = (0..200).map(|i| 2.0 * ((i as f64) * 1.7).sin()).collect();
        let obs = observed(vec![
            pulse(200, 90.0, 1),
            quiet,
            pulse(200, -100.0, 0),
            pulse(200, 100.0, 0),
        ]);
        let mut m4 = m.clone();
        // The fourth channel's model is weak: not judged.
        m4.channels[3] = pulse(200, 10.0, 0);
        let checks = check(&obs, &m4);
        let v: Vec<&str> = checks.iter().map(|c| c.verdict).collect();
        assert_eq!(v, ["ok", "dead", "reversed", "weak"]);
        let fixed = apply(&obs, &checks);
        assert!(!fixed.channels[1].usable());
        assert!(fixed.channels[2].usable());
        assert_eq!(fixed.channels[2].data[40], -obs.channels[2].data[40]);
        assert_eq!(fixed.channels[2].notes.len(), 1);
    }
}
