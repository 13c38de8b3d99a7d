//! The frequency band in which an equivalent point source holds.
//!
//! The point source comes from the first-order expansion of the Green's
//! function over the coupling surface about the impact point
//! ([`crate::representation`]). For a spherical source on a sphere of
//! radius `R` the surface formula gives `M(t) - R^2 / (6 c^2) M''(t) + ...`:
//! in the frequency domain `M(f) (1 + (k R)^2 / 6)`, `k = 2 pi f / c`, so the
//! travel time to the surface is undone to first order and the error is the
//! second-order term `(k R)^2 / 6` (the enclosed inertia of a force source
//! is of the same order in `omega R / beta`, the Stokes check in
//! `far_field/tests/verification.rs`). The slowest wave, S, limits it. The
//! upper edge is where that term reaches the tolerance `eps` of the
//! radius-invariance check ([`crate::invariance`], 5 %):
//!
//! `f_high = beta sqrt(6 eps) / (2 pi R)`   (`k_S R = 0.548` at 5 %)
//!
//! so that in the band a source is what every surface in it should agree on
//! within the same tolerance.
//!
//! The lower edge is set by the record: a source that is still changing at
//! the end of its record has no spectrum below `1 / T`, `T` the record
//! length. A source that has settled (over the last fifth of the record,
//! its force and radiating moment change by less than 5 % of their peaks)
//! has reached its static value, which is the spectrum's zero-frequency
//! limit (the rate spectrum of a settled source is exact, the rate being 0
//! after the record): then the band starts at 0 Hz. A source that is zero
//! throughout (nothing reached the surfaces within the record) has not
//! settled: it has not begun. The band is empty when
//! `f_low >= f_high`: no frequency is both resolved by the record and long
//! against the surface.

use crate::accumulator::SourceTimeFunction;
use serde::{Deserialize, Serialize};

/// Relative error of the point source at the upper edge of the band: the
/// radius-invariance tolerance.
pub const BAND_TOLERANCE: f64 = 0.05;

/// Share of the record, at its end, over which a settled source must be
/// steady.
pub const SETTLED_TAIL: f64 = 0.2;

/// Largest change over that tail, relative to the peak, of a settled source.
pub const SETTLED_TOLERANCE: f64 = 0.05;

/// The valid band of a source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ValidBand {
    /// Lower edge, Hz (0 for a settled source, else 1 / record length).
    pub low_hz: f64,
    /// Upper edge, Hz: S speed sqrt(6 x 0.05) / (2 pi coupling radius).
    pub high_hz: f64,
    /// Whether the source settled within its record.
    pub settled: bool,
    /// Record length, s.
    pub record_s: f64,
    /// Coupling radius the upper edge is for, m.
    pub radius: f64,
    /// S speed of the medium outside the surface, m/s.
    pub shear_speed: f64,
}

impl ValidBand {
    /// The band of `stf` (module docs).
    pub fn of(stf: &SourceTimeFunction) -> Self {
        let n = stf.len();
        let record_s = if n > 1 {
            stf.time[n - 1] - stf.time[0]
        } else {
            0.0
        };
        let beta = stf.medium.beta();
        let radius = stf.coupling_radius;
        let high_hz = if radius > 0.0 {
            beta * (6.0 * BAND_TOLERANCE).sqrt() / (2.0 * std::f64::consts::PI * radius)
        } else {
            f64::INFINITY
        };
        let settled = settled(stf);
        let low_hz = if settled {
            0.0
        } else if record_s > 0.0 {
            1.0 / record_s
        } else {
            f64::INFINITY
        };
        Self {
            low_hz,
            high_hz,
            settled,
            record_s,
            radius,
            shear_speed: beta,
        }
    }

    /// No frequency in the band.
    pub fn is_empty(&self) -> bool {
        self.low_hz.partial_cmp(&self.high_hz) != Some(std::cmp::Ordering::Less)
    }

    /// One line for logs, files and plots.
    pub fn describe(&self) -> String {
        if self.is_empty() {
            format!(
                "no valid band: the point source holds within 5 % below {:.3e} Hz (k_S R = 0.55: S speed {:.1} m/s, R {:.3} m) but the record of {:.3e} s, {}, resolves only above {:.3e} Hz",
                self.high_hz,
                self.shear_speed,
                self.radius,
                self.record_s,
                if self.settled { "settled" } else { "not settled" },
                self.low_hz
            )
        } else {
            format!(
                "valid band {:.3e}..{:.3e} Hz (upper: the point source within 5 %, k_S R = 0.55 with S speed {:.1} m/s, R {:.3} m; lower: {})",
                self.low_hz,
                self.high_hz,
                self.shear_speed,
                self.radius,
                if self.settled {
                    "the source settled within its record".to_string()
                } else {
                    format!("1 / record {:.3e} s", self.record_s)
                }
            )
        }
    }
}

/// Have the force and the radiating moment settled (module docs)?
fn settled(stf: &SourceTimeFunction) -> bool {
    let n = stf.len();
    if n < 5 {
        return false;
    }
    let tail = ((n as f64 * SETTLED_TAIL).ceil() as usize).clamp(2, n);
    let series: Vec<Vec<f64>> = (0..9)
        .map(|c| {
            (0..n)
                .map(|i| stf.radiating_moment(i)[c / 3][c % 3])
                .collect()
        })
        .chain((0..3).map(|c| stf.force.iter().map(|f| f[c]).collect()))
        .collect();
    let steady = |parts: &[Vec<f64>]| {
        let norm = |i: usize| parts.iter().map(|p| p[i] * p[i]).sum::<f64>().sqrt();
        let peak = (0..n).map(norm).fold(0.0, f64::max);
        if peak == 0.0 {
            return true;
        }
        let last = n - 1;
        (n - tail..n).all(|i| {
            parts
                .iter()
                .map(|p| (p[i] - p[last]).powi(2))
                .sum::<f64>()
                .sqrt()
                <= SETTLED_TOLERANCE * peak
        })
    };
    // A source that never rose above zero (nothing reached the surfaces
    // within the record) has not settled: it has not begun.
    let begun = series.iter().any(|p| p.iter().any(|&x| x != 0.0));
    begun && steady(&series[..9]) && steady(&series[9..])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linearity::LinearityReport;
    use crate::medium::Medium;

    fn stf(f: impl Fn(f64) -> f64, t_end: f64, radius: f64) -> SourceTimeFunction {
        let time: Vec<f64> = (0..=200).map(|i| i as f64 * t_end / 200.0).collect();
        SourceTimeFunction {
            force: time.iter().map(|&t| [0.0, 0.0, -f(t)]).collect(),
            moment: time
                .iter()
                .map(|&t| [[f(t), 0.0, 0.0], [0.0, f(t), 0.0], [0.0, 0.0, 0.0]])
                .collect(),
            time,
            max_antisymmetry_ratio: 0.0,
            coupling_radius: radius,
            linearity: LinearityReport::default(),
            medium: Medium::from_bulk_shear(10e6, 10e6, 880.0).unwrap(),
            free_surface: true,
            surface_work: Vec::new(),
        }
    }

    #[test]
    fn the_upper_edge_is_the_s_wave_at_five_percent() {
        // beta = sqrt(10 MPa / 880) = 106.60 m/s; R = 0.2 m: k_S R = 0.5477
        // at 84.83 x 0.5477 = 46.46 Hz, where (k R)^2 / 6 = 0.05.
        let b = ValidBand::of(&stf(|t| (t / 1e-3).min(1.0), 20e-3, 0.2));
        let beta = (10e6f64 / 880.0).sqrt();
        let kr = 2.0 * std::f64::consts::PI * b.high_hz * 0.2 / beta;
        assert!((kr * kr / 6.0 - 0.05).abs() < 1e-12, "{kr}");
        assert!((b.high_hz - 46.46).abs() < 0.01, "{}", b.high_hz);
        // A ramp that ends at 1 ms of a 20 ms record has settled: from 0 Hz.
        assert!(b.settled && b.low_hz == 0.0 && !b.is_empty(), "{b:?}");
    }

    #[test]
    fn a_source_still_moving_has_no_band_below_one_over_the_record() {
        // Still rising at the end of 5 ms: the band starts at 200 Hz, above
        // the 46.5 Hz of R = 0.2 m: empty.
        let b = ValidBand::of(&stf(|t| t, 5e-3, 0.2));
        assert!(!b.settled && (b.low_hz - 200.0).abs() < 1e-9, "{b:?}");
        assert!(b.is_empty());
        assert!(
            b.describe().starts_with("no valid band"),
            "{}",
            b.describe()
        );
        // A pulse that has not died out within 5 % either.
        let b = ValidBand::of(&stf(|t| (-(t - 4e-3).powi(2) / 1e-6).exp(), 5e-3, 0.02));
        assert!(!b.settled);
        // Nothing at all within the record (the wave has not reached the
        // surface): not settled, the band from 1 / T as for a moving source.
        let b = ValidBand::of(&stf(|_| 0.0, 5e-3, 0.2));
        assert!(!b.settled && b.is_empty(), "{b:?}");
        // The same surface 10 times smaller: 464.6 Hz upper edge, band
        // 200..465.
        let b = ValidBand::of(&stf(|t| t, 5e-3, 0.02));
        assert!(!b.is_empty() && (b.high_hz - 464.6).abs() < 0.1, "{b:?}");
    }
}
