//! Axis scales: the range of an axis, its major and minor ticks and the
//! major ticks' labels.
//!
//! Positions are in the axis's own coordinate: the value on a linear axis,
//! `log10` of the value on a logarithmic one. A linear axis whose labels
//! would be very small or very large numbers is labelled in units of a
//! power of ten, written once at the axis's end (`x10^-3`); a log axis is
//! labelled with plain numbers where its ticks are all between 1e-3 and 1e4
//! and it spans less than three decades, with powers of ten otherwise.

/// The label of a major tick: `mantissa` then, with an exponent, `10`
/// with the exponent raised (`2×10^5`; the mantissa is empty for `10^5`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TickLabel {
    /// Plain text (a number, or the `2×` in front of a power of ten).
    pub mantissa: String,
    /// Power of ten drawn after the mantissa, if any.
    pub exponent: Option<i32>,
}

/// One axis: range, ticks and labels.
#[derive(Clone, Debug)]
pub struct Axis {
    /// Lower end, axis coordinate.
    pub lo: f64,
    /// Upper end, axis coordinate.
    pub hi: f64,
    /// Logarithmic.
    pub log: bool,
    /// Major ticks (labelled), axis coordinate.
    pub major: Vec<f64>,
    /// Minor ticks (unlabelled), axis coordinate.
    pub minor: Vec<f64>,
    /// One label per major tick.
    pub labels: Vec<TickLabel>,
    /// Linear axis labelled in units of 10^this.
    pub multiplier: Option<i32>,
}

/// Tick positions (in the axis's own coordinate: `log10` of the value on a
/// log axis) inside `[lo, hi]`: every decade on a log axis, with 2 and 5
/// between where the axis spans less than two decades; on a linear axis the
/// multiples of the smallest step 1, 2 or 5 x 10^k that gives at most
/// eight ticks.
pub fn ticks(lo: f64, hi: f64, log: bool) -> Vec<f64> {
    let mut out = Vec::new();
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return out;
    }
    let eps = 1e-9 * (hi - lo);
    if log {
        let between: &[f64] = if hi - lo < 2.0 {
            &[1.0, 2.0, 5.0]
        } else {
            &[1.0]
        };
        let mut k = lo.floor() as i64;
        while (k as f64) <= hi + eps {
            for &m in between {
                let t = k as f64 + m.log10();
                if t >= lo - eps && t <= hi + eps {
                    out.push(t);
                }
            }
            k += 1;
        }
        return out;
    }
    let step = linear_step(lo, hi);
    let mut k = (lo / step).ceil();
    while k * step <= hi + eps {
        // Snap to zero so that round-off does not print "-1.0E-17".
        let t = k * step;
        out.push(if t.abs() < 1e-9 * step { 0.0 } else { t });
        k += 1.0;
    }
    out
}

/// The step of [`ticks`] on a linear axis.
fn linear_step(lo: f64, hi: f64) -> f64 {
    let raw = (hi - lo) / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| (hi - lo) / s <= 7.0)
        .unwrap_or(10.0 * p)
}

/// A tick's label: the value with at most three significant digits, in
/// exponent form outside 1e-3..1e4.
pub fn tick_label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e4).contains(&a) {
        let s = format!("{v:.1e}");
        return s.replace(".0e", "e");
    }
    let digits = (2 - a.log10().floor() as i64).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Typographic minus for a label.
fn minus(s: String) -> String {
    s.replace('-', "\u{2212}")
}

fn plain(s: String) -> TickLabel {
    TickLabel {
        mantissa: minus(s),
        exponent: None,
    }
}

/// The axis coordinate of a data value: itself, or `log10` of it on a log
/// axis; `None` where not finite, or not positive on a log axis.
pub fn coord(v: f64, log: bool) -> Option<f64> {
    match (v.is_finite(), log) {
        (false, _) => None,
        (true, false) => Some(v),
        (true, true) => (v > 0.0).then(|| v.log10()),
    }
}

/// `[lo, hi]` widened by `pad` of its length at each end; a degenerate or
/// empty range (no finite data) made into a usable one.
pub fn span(lo: f64, hi: f64, log: bool, pad: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi <= lo {
        let d = if log {
            0.5
        } else if lo != 0.0 {
            0.1 * lo.abs()
        } else {
            1.0
        };
        return (lo - d, lo + d);
    }
    let d = pad * (hi - lo);
    (lo - d, hi + d)
}

impl Axis {
    /// Ticks and labels for the range `[lo, hi]` (axis coordinates).
    pub fn new(lo: f64, hi: f64, log: bool) -> Axis {
        let mut axis = Axis {
            lo,
            hi,
            log,
            major: Vec::new(),
            minor: Vec::new(),
            labels: Vec::new(),
            multiplier: None,
        };
        if log {
            axis.log_ticks();
        } else {
            axis.linear_ticks();
        }
        axis
    }

    /// The axis coordinate of a data value (`None` off a log axis's domain).
    pub fn coord(&self, v: f64) -> Option<f64> {
        coord(v, self.log)
    }

    /// Where `u` (axis coordinate) lies along the axis, 0 at `lo`, 1 at `hi`.
    pub fn frac(&self, u: f64) -> f64 {
        (u - self.lo) / (self.hi - self.lo)
    }

    fn linear_ticks(&mut self) {
        self.major = ticks(self.lo, self.hi, false);
        if self.major.len() < 2 {
            return;
        }
        let step = linear_step(self.lo, self.hi);
        let amax = self.major.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if amax > 0.0 && !(1e-2..1e5).contains(&amax) {
            self.multiplier = Some(amax.log10().floor() as i32);
        }
        let unit = 10f64.powi(self.multiplier.unwrap_or(0));
        let decimals = (-(step / unit).log10().floor()).max(0.0) as usize;
        self.labels = self
            .major
            .iter()
            .map(|v| {
                let s = format!("{:.decimals$}", v / unit);
                // "-0.0" where round-off left a tiny negative.
                let zero = s
                    .trim_start_matches('-')
                    .chars()
                    .all(|c| c == '0' || c == '.');
                plain(if zero { "0".into() } else { s })
            })
            .collect();
        // Minor ticks: 5 a major step (4 for a step of 2 x 10^k).
        let mant = (step / 10f64.powf(step.log10().floor())).round();
        let minor = step / if mant == 2.0 { 4.0 } else { 5.0 };
        self.minor = multiples(self.lo, self.hi, minor)
            .filter(|t| !self.major.iter().any(|m| (m - t).abs() < 1e-6 * minor))
            .collect();
    }

    fn log_ticks(&mut self) {
        let (lo, hi) = (self.lo, self.hi);
        self.major = ticks(lo, hi, true);
        if self.major.len() < 2 {
            // Less than a decade without two of 1, 2, 5: linear steps in
            // the value, placed on the log axis.
            let (a, b) = (10f64.powf(lo), 10f64.powf(hi));
            self.major = ticks(a, b, false)
                .into_iter()
                .filter(|v| *v > 0.0)
                .map(f64::log10)
                .collect();
            let step = linear_step(a, b);
            let mant = (step / 10f64.powf(step.log10().floor())).round();
            let minor = step / if mant == 2.0 { 4.0 } else { 5.0 };
            self.minor = multiples(a, b, minor)
                .filter(|v| *v > 0.0)
                .map(f64::log10)
                .filter(|t| !self.major.iter().any(|m| (m - t).abs() < 1e-9))
                .collect();
        } else if hi - lo <= 12.0 {
            let labelled: &[f64] = if hi - lo < 2.0 {
                &[1.0, 2.0, 5.0]
            } else {
                &[1.0]
            };
            let eps = 1e-9 * (hi - lo);
            for k in lo.floor() as i64..=hi.ceil() as i64 {
                for m in 2..=9 {
                    let t = k as f64 + (m as f64).log10();
                    if !labelled.contains(&(m as f64)) && t >= lo - eps && t <= hi + eps {
                        self.minor.push(t);
                    }
                }
            }
        }
        let values: Vec<f64> = self.major.iter().map(|u| 10f64.powf(*u)).collect();
        let plain_numbers = hi - lo < 3.0 && values.iter().all(|v| (1e-3..1e4).contains(v));
        self.labels = values
            .iter()
            .zip(&self.major)
            .map(|(&v, &u)| {
                if plain_numbers {
                    return plain(tick_label(v));
                }
                let k = (u + 1e-9).floor() as i32;
                let m = v / 10f64.powi(k);
                let mantissa = if (m - 1.0).abs() < 1e-6 {
                    String::new()
                } else {
                    format!("{}\u{00d7}", tick_label(m))
                };
                TickLabel {
                    mantissa,
                    exponent: Some(k),
                }
            })
            .collect();
    }
}

/// The multiples of `step` in `[lo, hi]`.
fn multiples(lo: f64, hi: f64, step: f64) -> impl Iterator<Item = f64> {
    let eps = 1e-9 * (hi - lo).abs();
    let (k0, k1) = (
        (lo / step).ceil() as i64,
        ((hi + eps) / step).floor() as i64,
    );
    (k0..=k1.max(k0 - 1)).map(move |k| k as f64 * step)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_round_steps_inside_the_range() {
        let t = ticks(0.0, 1.0, false);
        assert_eq!(t.len(), 6, "{t:?}");
        assert!((t[1] - 0.2).abs() < 1e-12);
        let t = ticks(-3.7e-3, 4.1e-3, false);
        assert!(t.contains(&0.0), "{t:?}");
        assert!(t.len() >= 4 && t.len() <= 8, "{t:?}");
        assert!(t.iter().all(|v| (-3.7e-3..=4.1e-3).contains(v)));
        assert!(ticks(1.0, 1.0, false).is_empty());
    }

    #[test]
    fn log_ticks_are_decades_with_two_and_five_on_short_axes() {
        // 2.34e2 .. 2.08e5 Pa: the decades 1e3, 1e4, 1e5.
        let t = ticks(2.34e2f64.log10(), 2.08e5f64.log10(), true);
        let v: Vec<f64> = t.iter().map(|x| 10f64.powf(*x)).collect();
        assert_eq!(v.len(), 3, "{v:?}");
        assert!((v[0] - 1e3).abs() < 1e-9 && (v[2] - 1e5).abs() < 1e-6);
        // 0.03 .. 0.47 m: 0.05, 0.1, 0.2.
        let t = ticks(0.0318f64.log10(), 0.47f64.log10(), true);
        let v: Vec<f64> = t.iter().map(|x| 10f64.powf(*x)).collect();
        assert_eq!(v.len(), 3, "{v:?}");
        assert!((v[0] - 0.05).abs() < 1e-12 && (v[1] - 0.1).abs() < 1e-12);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(0.2), "0.2");
        assert_eq!(tick_label(1000.0), "1000");
        assert_eq!(tick_label(1e5), "1e5");
        assert_eq!(tick_label(-2e-4), "-2e-4");
        assert_eq!(tick_label(0.05), "0.05");
        assert_eq!(tick_label(2.5e-3), "0.0025");
    }

    fn texts(a: &Axis) -> Vec<String> {
        a.labels.iter().map(|l| l.mantissa.clone()).collect()
    }

    #[test]
    fn linear_labels_share_their_decimals_and_small_axes_a_multiplier() {
        let a = Axis::new(0.0, 1.0, false);
        assert_eq!(texts(&a), ["0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        assert_eq!(a.multiplier, None);
        // Three minor ticks between majors 0.2 apart (a step of 2 x 10^k
        // is split in four).
        assert_eq!(a.minor.len(), 15, "{:?}", a.minor);
        let a = Axis::new(-3.1e-3, 3.2e-3, false);
        assert_eq!(a.multiplier, Some(-3));
        assert_eq!(
            texts(&a),
            ["\u{2212}3", "\u{2212}2", "\u{2212}1", "0", "1", "2", "3"]
        );
        assert!(a.labels.iter().all(|l| l.exponent.is_none()));
        let a = Axis::new(0.0, 250.0, false);
        assert_eq!(texts(&a), ["0", "50", "100", "150", "200", "250"]);
        // A narrow window far from zero keeps its digits.
        let a = Axis::new(1000.0, 1000.05, false);
        assert_eq!(a.labels[1].mantissa, "1000.01");
    }

    #[test]
    fn log_labels_are_powers_of_ten_on_long_axes_and_plain_on_short_ones() {
        let a = Axis::new(0.7, 4.0, true);
        assert_eq!(a.major.len(), 4);
        assert!(a.labels.iter().all(|l| l.mantissa.is_empty()));
        let e: Vec<i32> = a.labels.iter().map(|l| l.exponent.unwrap()).collect();
        assert_eq!(e, [1, 2, 3, 4]);
        // 2..9 between the decades, and 6..9 below the first.
        assert_eq!(a.minor.len(), 4 + 8 * 3, "{:?}", a.minor);
        let a = Axis::new(0.0318f64.log10(), 0.47f64.log10(), true);
        assert_eq!(texts(&a), ["0.05", "0.1", "0.2"]);
        // 4, 6..9 x 10^-2, 3, 4 x 10^-1 between (1, 2 and 5 are major).
        assert!(a.minor.iter().all(|m| !a.major.contains(m)));
        assert!(a.minor.iter().any(|m| (10f64.powf(*m) - 0.3).abs() < 1e-12));
        // Less than a decade without two of 1, 2, 5: linear steps.
        let a = Axis::new(0.3f64.log10(), 0.45f64.log10(), true);
        assert!(a.major.len() >= 2, "{:?}", a.major);
        assert_eq!(a.labels[0].mantissa, "0.3");
    }

    #[test]
    fn degenerate_ranges_become_usable() {
        assert_eq!(
            span(f64::INFINITY, f64::NEG_INFINITY, false, 0.05),
            (0.0, 1.0)
        );
        let near = |(a, b): (f64, f64), (c, d): (f64, f64)| {
            assert!((a - c).abs() < 1e-12 && (b - d).abs() < 1e-12, "{a} {b}")
        };
        near(span(2.0, 2.0, false, 0.05), (1.8, 2.2));
        near(span(0.0, 0.0, false, 0.05), (-1.0, 1.0));
        near(span(3.0, 3.0, true, 0.05), (2.5, 3.5));
        near(span(0.0, 10.0, false, 0.05), (-0.5, 10.5));
    }
}
