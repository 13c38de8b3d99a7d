//! Wave picks and move-out fits, the way the paper measures them (Table 1):
//!
//! - the **plastic wave** arrives at a sensor when its EOS pressure peaks
//!   ([`peak_time`], refined to a fraction of a sample by the parabola through
//!   the largest sample and its two neighbours);
//! - the **elastic wave** arrives when the acceleration first exceeds a
//!   threshold ([`threshold_pick`]). The paper does not give its threshold. We
//!   use a fraction of each trace's own peak (default 10 %, `--threshold`), so
//!   that the pick keys on the same part of the front at every range while the
//!   amplitude decays; the crossing is interpolated linearly between samples;
//! - a move-out velocity is the inverse slope of the least-squares line of
//!   arrival time against range ([`fit_moveout`]), with its standard error
//!   from the scatter about the line, propagated to the velocity
//!   (`sigma_v = sigma_s / s^2`). With sensors every 1 cm that lie in
//!   elements a few cm across, neighbouring sensors can see the same element
//!   and so the same time: the scatter then understates the uncertainty; the
//!   reports say so where it matters.

use serde::Serialize;

/// Time of the largest value of `y`, s, refined by a parabola through the
/// peak sample and its neighbours. `None` for an empty or all-zero series.
pub fn peak_time(t: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let (mut k, mut best) = (usize::MAX, 0.0f64);
    for (i, &v) in y.iter().enumerate() {
        if v.is_finite() && v > best {
            best = v;
            k = i;
        }
    }
    if k == usize::MAX {
        return None;
    }
    if k == 0 || k + 1 >= y.len() || t.len() != y.len() {
        return Some((t[k], best));
    }
    let (a, b, c) = (y[k - 1], y[k], y[k + 1]);
    let den = a - 2.0 * b + c;
    if den >= 0.0 {
        // Flat top (repeated samples): keep the first largest sample.
        return Some((t[k], best));
    }
    let off = (0.5 * (a - c) / den).clamp(-0.5, 0.5);
    let dt = 0.5 * (t[k + 1] - t[k - 1]);
    Some((t[k] + off * dt, b - 0.25 * (a - c) * off))
}

/// First time at which `|y|` reaches `fraction` of its largest value,
/// interpolated between the samples that bracket the crossing. `None` when
/// the series is empty or zero.
pub fn threshold_pick(t: &[f64], y: &[f64], fraction: f64) -> Option<f64> {
    let peak = y
        .iter()
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    if peak <= 0.0 || t.len() != y.len() {
        return None;
    }
    let level = fraction * peak;
    let k = y.iter().position(|v| v.abs() >= level)?;
    if k == 0 {
        return Some(t[0]);
    }
    let (a, b) = (y[k - 1].abs(), y[k].abs());
    let w = if b > a { (level - a) / (b - a) } else { 1.0 };
    Some(t[k - 1] + w.clamp(0.0, 1.0) * (t[k] - t[k - 1]))
}

/// A move-out fit: arrival time = `t0 + range / velocity`.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Moveout {
    /// Velocity, m/s.
    pub velocity: f64,
    /// One standard error of the velocity, m/s.
    pub sigma: f64,
    /// Intercept time at zero range, s.
    pub t0: f64,
    /// Points used.
    pub n: usize,
    /// Root-mean-square residual of the arrival times, s.
    pub rms_residual: f64,
}

/// Least-squares line of `time` against `range` (at least 3 points with
/// distinct ranges); `None` otherwise or when the slope is not positive (no
/// outward move-out).
pub fn fit_moveout(range: &[f64], time: &[f64]) -> Option<Moveout> {
    let n = range.len().min(time.len());
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let mr = range[..n].iter().sum::<f64>() / nf;
    let mt = time[..n].iter().sum::<f64>() / nf;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for i in 0..n {
        sxx += (range[i] - mr).powi(2);
        sxy += (range[i] - mr) * (time[i] - mt);
    }
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    if slope <= 0.0 {
        return None;
    }
    let t0 = mt - slope * mr;
    let ss: f64 = (0..n)
        .map(|i| (time[i] - t0 - slope * range[i]).powi(2))
        .sum();
    let sigma_slope = (ss / (nf - 2.0) / sxx).sqrt();
    Some(Moveout {
        velocity: 1.0 / slope,
        sigma: sigma_slope / (slope * slope),
        t0,
        n,
        rms_residual: (ss / nf).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_time_of_a_sampled_parabola_is_exact() {
        // y = 1 - (t - 0.37)^2 sampled every 0.1: the vertex is recovered exactly.
        let t: Vec<f64> = (0..10).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 1.0 - (t - 0.37f64).powi(2)).collect();
        let (tp, yp) = peak_time(&t, &y).unwrap();
        assert!((tp - 0.37).abs() < 1e-12, "{tp}");
        assert!((yp - 1.0).abs() < 1e-12, "{yp}");
    }

    #[test]
    fn threshold_pick_interpolates_a_ramp() {
        // A ramp starting at t = 0.25 with slope 2: 10 % of the peak (2.0 at
        // t = 1.25) is 0.2, reached at t = 0.35.
        let t: Vec<f64> = (0..14).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| -(2.0 * (t - 0.25)).clamp(0.0, 2.0))
            .collect();
        let tp = threshold_pick(&t, &y, 0.1).unwrap();
        assert!((tp - 0.35).abs() < 1e-12, "{tp}");
    }

    #[test]
    fn moveout_fit_recovers_speed_and_its_error() {
        // Exact line: velocity recovered, zero error.
        let r: Vec<f64> = (5..30).map(|k| k as f64 * 0.01).collect();
        let t: Vec<f64> = r.iter().map(|r| 1e-4 + r / 135.0).collect();
        let m = fit_moveout(&r, &t).unwrap();
        assert!((m.velocity - 135.0).abs() < 1e-9);
        assert!(m.sigma < 1e-6);
        // Alternating +-e residuals on 25 points: the slope error is
        // sqrt(sum e^2 / (n - 2) / Sxx) (textbook simple regression).
        let e = 1e-6;
        let tn: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, t)| t + if i % 2 == 0 { e } else { -e })
            .collect();
        let m = fit_moveout(&r, &tn).unwrap();
        let mr = r.iter().sum::<f64>() / r.len() as f64;
        let sxx: f64 = r.iter().map(|x| (x - mr).powi(2)).sum();
        let res: f64 = r
            .iter()
            .zip(&tn)
            .map(|(x, y)| (y - m.t0 - x / m.velocity).powi(2))
            .sum();
        let s = 1.0 / m.velocity;
        let want = (res / 23.0 / sxx).sqrt() / (s * s);
        assert!((m.sigma - want).abs() < 1e-9 * want.max(1.0));
        assert!(m.sigma > 0.0);
        // Too few points, or arrivals that do not move out.
        assert!(fit_moveout(&r[..2], &t[..2]).is_none());
        let back: Vec<f64> = r.iter().map(|r| 1.0 - r).collect();
        assert!(fit_moveout(&r, &back).is_none());
    }
}
