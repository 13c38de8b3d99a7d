//! Figures 2b and 2c of the paper as a measurement: above P_el an elastic
//! precursor followed by a slower plastic wave, below P_el the elastic wave
//! alone.
//!
//! Read on the sensors of the measuring line from [`AXIS_FROM`] out, by the
//! move-out of the pressure peak:
//! - above P_el (the sensors whose peak exceeds it) the peak is the plastic
//!   wave's, so its move-out velocity is clearly below the elastic front's
//!   (the acceleration picks over the same line): the gap is more than two
//!   combined standard errors;
//! - below P_el (the sensors beyond the last one above it, whose peak stays
//!   under it) the peak rides with the elastic wave, so its move-out
//!   slowness is nearer the elastic front's than the plastic peak's.
//!
//! Why the move-out and not the delay at one sensor: the delay from the
//! elastic pick to the pressure peak at a sensor below P_el is the source's
//! own rise, carried out at the elastic speed (on the studies' base 1.8 ms
//! at 35 cm for P_el 1e3 Pa, longer than the plastic lag at 8 cm), so a
//! comparison of two delays at different ranges measures the source's
//! duration more than the number of waves. A second wave shows as a second
//! velocity; the delay test this replaces is in the transition README.

use super::line_measures::{LineArrivals, Window};
use super::picks::{fit_moveout, Moveout};
use super::report::sig;
use super::transition::AXIS_FROM;
use serde::Serialize;

/// Fewest sensors for a move-out fit of this test: a line through three
/// points has one degree of freedom for its scatter, too few to judge a
/// gap by its standard error.
pub const MIN_SENSORS: usize = 4;

/// The move-outs of one run on its measuring line.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct TwoWaves {
    /// Pressure-peak move-out of the sensors whose peak exceeds P_el.
    pub plastic: Option<Moveout>,
    /// Pressure-peak move-out of the sensors beyond them whose peak stays
    /// below P_el.
    pub below: Option<Moveout>,
    /// Elastic front: acceleration picks over the same sensors.
    pub elastic: Option<Moveout>,
}

/// A fit with at least [`MIN_SENSORS`] points.
fn enough(m: Option<Moveout>) -> Option<Moveout> {
    m.filter(|m| m.n >= MIN_SENSORS)
}

impl TwoWaves {
    /// The three move-outs of line `la` for elastic limit `p_el` Pa, from
    /// [`AXIS_FROM`] to `r_max` m.
    pub fn measure(la: &LineArrivals, p_el: f64, r_max: f64) -> Self {
        let w = Window {
            from: AXIS_FROM,
            to: r_max,
        };
        let last_above = la
            .plastic_sensors(w, p_el)
            .last()
            .map(|i| la.range[i])
            .unwrap_or(0.0);
        let (r, t): (Vec<f64>, Vec<f64>) = la
            .sensors_in(w)
            .filter(|&i| la.range[i] > last_above && la.peak_pressure[i] < p_el)
            .map(|i| (la.range[i], la.t_peak_pressure[i]))
            .unzip();
        Self {
            plastic: enough(la.plastic(w, p_el)),
            below: enough(fit_moveout(&r, &t)),
            elastic: enough(la.elastic(w)),
        }
    }

    /// A plastic wave behind its precursor: the peak above P_el moves out
    /// slower than the elastic front by more than two combined standard
    /// errors.
    pub fn plastic_slower(&self) -> Option<bool> {
        let (p, e) = (self.plastic?, self.elastic?);
        Some(e.velocity - p.velocity > 2.0 * p.sigma.hypot(e.sigma))
    }

    /// The elastic wave alone below P_el: the slowness of the peak there is
    /// nearer the elastic front's than the plastic peak's.
    pub fn below_rides_elastic(&self) -> Option<bool> {
        let (p, b, e) = (self.plastic?, self.below?, self.elastic?);
        let s = |m: Moveout| 1.0 / m.velocity;
        Some((s(b) - s(e)).abs() < (s(b) - s(p)).abs())
    }

    /// Both: Figures 2b and 2c.
    pub fn matches(&self) -> bool {
        self.plastic_slower() == Some(true) && self.below_rides_elastic() == Some(true)
    }

    /// The measured values, for the report.
    pub fn describe(&self) -> String {
        let v = |m: Option<Moveout>| {
            m.map(|m| {
                format!(
                    "{} +- {} m/s ({})",
                    sig(m.velocity, 3),
                    sig(m.sigma, 2),
                    m.n
                )
            })
            .unwrap_or_else(|| format!("fewer than {MIN_SENSORS} sensors"))
        };
        format!(
            "peak above P_el {}; elastic front {}; peak below P_el {}",
            v(self.plastic),
            v(self.elastic),
            v(self.below)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line every 1 cm from 8 to 30 cm: the elastic front at 150 m/s, the
    /// pressure peak at 75 m/s out to `r_pel` and beyond it at the front's
    /// speed behind the front by the lag it had there plus a 0.3 ms rise.
    fn line(r_pel: f64, peak_speed_below: f64) -> LineArrivals {
        let mut la = LineArrivals::default();
        for k in 8..=30 {
            let r = k as f64 / 100.0;
            let t_el = r / 150.0;
            let t_peak = if r <= r_pel {
                r / 75.0
            } else {
                r_pel / 75.0 + (r - r_pel) / peak_speed_below
            };
            la.range.push(r);
            la.t_acceleration.push(t_el);
            la.t_peak_pressure.push(t_peak + 3e-4);
            la.peak_pressure.push(2e4 * (0.08 / r).powi(2));
            la.peak_acceleration.push(1.0);
        }
        la
    }

    #[test]
    fn the_peak_moving_at_the_plastic_then_the_elastic_speed_is_two_waves() {
        // peak 2e4 (0.08/r)^2 falls below 5e3 Pa at 16 cm.
        let w = TwoWaves::measure(&line(0.16, 150.0), 5e3, 0.3);
        assert!((w.plastic.unwrap().velocity - 75.0).abs() < 1e-6, "{w:?}");
        assert!((w.below.unwrap().velocity - 150.0).abs() < 1e-6, "{w:?}");
        assert!((w.elastic.unwrap().velocity - 150.0).abs() < 1e-6, "{w:?}");
        assert!(w.matches());
        // The peak still at the plastic speed beyond P_el: not the paper's
        // Figure 2c.
        let w = TwoWaves::measure(&line(1.0, 75.0), 5e3, 0.3);
        assert_eq!(w.below_rides_elastic(), Some(false), "{w:?}");
        assert!(!w.matches());
    }

    #[test]
    fn too_few_sensors_on_a_side_is_no_verdict() {
        // Above 2e4 Pa only the 8 cm sensor: no plastic fit.
        let w = TwoWaves::measure(&line(0.16, 150.0), 1.9e4, 0.3);
        assert!(w.plastic.is_none());
        assert_eq!(w.plastic_slower(), None);
        assert!(!w.matches());
        assert!(w.describe().contains("fewer than 4 sensors"));
    }
}
