//! One plot panel: axes with labelled ticks and light grid lines, curves
//! drawn as lines or markers, a legend under the axes; linear or
//! logarithmic axes.

use super::canvas::{Canvas, Rgb};

/// Line colours, in order of use.
pub const COLOURS: [Rgb; 8] = [
    [200, 30, 30],
    [30, 120, 30],
    [30, 60, 200],
    [200, 130, 0],
    [130, 0, 160],
    [0, 150, 150],
    [90, 90, 90],
    [230, 80, 160],
];

/// How a curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// Joined by straight lines.
    Line,
    /// A small square at each point.
    Points,
    /// A dashed line.
    Dashed,
}

/// One curve of a panel.
#[derive(Clone, Debug)]
pub struct Curve<'a> {
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates.
    pub y: Vec<f64>,
    /// Colour.
    pub colour: Rgb,
    /// Legend label.
    pub label: &'a str,
    /// Line, markers or dashes.
    pub mark: Mark,
}

impl<'a> Curve<'a> {
    /// A solid line.
    pub fn line(x: &'a [f64], y: Vec<f64>, colour: Rgb, label: &'a str) -> Self {
        Curve {
            x,
            y,
            colour,
            label,
            mark: Mark::Line,
        }
    }
    /// Markers only.
    pub fn points(x: &'a [f64], y: Vec<f64>, colour: Rgb, label: &'a str) -> Self {
        Curve {
            x,
            y,
            colour,
            label,
            mark: Mark::Points,
        }
    }
    /// A dashed line.
    pub fn dashed(x: &'a [f64], y: Vec<f64>, colour: Rgb, label: &'a str) -> Self {
        Curve {
            x,
            y,
            colour,
            label,
            mark: Mark::Dashed,
        }
    }
}

fn fmt(v: f64) -> String {
    format!("{v:.2e}")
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
    let raw = (hi - lo) / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| (hi - lo) / s <= 7.0)
        .unwrap_or(10.0 * p);
    let mut k = (lo / step).ceil();
    while k * step <= hi + eps {
        // Snap to zero so that round-off does not print "-1.0E-17".
        let t = k * step;
        out.push(if t.abs() < 1e-9 * step { 0.0 } else { t });
        k += 1.0;
    }
    out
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

/// Draw a panel of `w` x `h` pixels at (`x0`, `y0`) with the given curves;
/// the axis ranges are those of the data (a log axis skips non-positive
/// values and spans at most six decades below the largest value).
pub fn panel(
    cv: &mut Canvas,
    x0: i64,
    y0: i64,
    w: i64,
    h: i64,
    title: &str,
    curves: &[Curve],
    logx: bool,
    logy: bool,
) {
    let tx = |v: f64| if logx { v.log10() } else { v };
    let ty = |v: f64| if logy { v.abs().max(1e-300).log10() } else { v };
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for c in curves {
        for (x, y) in c.x.iter().zip(&c.y) {
            if (logx && *x <= 0.0) || (logy && *y <= 0.0) || !x.is_finite() || !y.is_finite() {
                continue;
            }
            xmin = xmin.min(tx(*x));
            xmax = xmax.max(tx(*x));
            ymin = ymin.min(ty(*y));
            ymax = ymax.max(ty(*y));
        }
    }
    if logy && ymax.is_finite() {
        ymin = ymin.max(ymax - 6.0);
    }
    if xmax.partial_cmp(&xmin) != Some(std::cmp::Ordering::Greater) {
        xmax = xmin + 1.0;
    }
    if ymax.partial_cmp(&ymin) != Some(std::cmp::Ordering::Greater) {
        ymax = ymin + 1.0;
        ymin -= 1.0;
    }
    let grey = [120, 120, 120];
    let (l, r, t, b) = (
        (x0 + 70) as f64,
        (x0 + w - 10) as f64,
        (y0 + 30) as f64,
        (y0 + h - 30) as f64,
    );
    for (a, bb, c, d) in [(l, t, r, t), (r, t, r, b), (r, b, l, b), (l, b, l, t)] {
        cv.line(a, bb, c, d, grey);
    }
    if !logy && ymin < 0.0 && ymax > 0.0 {
        let yz = b - (0.0 - ymin) / (ymax - ymin) * (b - t);
        cv.line(l, yz, r, yz, [210, 210, 210]);
    }
    cv.text(x0 + 70, y0 + 8, title, 2, [0, 0, 0]);
    let value = |v: f64, log: bool| if log { 10f64.powf(v) } else { v };
    let lab = |v: f64, log: bool| fmt(value(v, log));
    // Axis coordinate (log10 of the value on a log axis) to pixel column, and
    // to the fraction of the height above the bottom.
    let col = |u: f64| l + (u - xmin) / (xmax - xmin) * (r - l);
    let height_frac = |u: f64| (u - ymin) / (ymax - ymin);
    let light = [225, 225, 225];
    let (xt, yt) = (ticks(xmin, xmax, logx), ticks(ymin, ymax, logy));
    // Grid lines and labelled ticks where there are at least two ticks; the
    // range's ends otherwise.
    if yt.len() >= 2 {
        for &v in &yt {
            let y = b - height_frac(v) * (b - t);
            cv.line(l + 1.0, y, r - 1.0, y, light);
            cv.line(l - 4.0, y, l, y, grey);
            let s = tick_label(value(v, logy));
            cv.text(l as i64 - 6 - 4 * s.len() as i64, y as i64 - 2, &s, 1, grey);
        }
    } else {
        cv.text(x0 + 2, t as i64, &lab(ymax, logy), 1, grey);
        cv.text(x0 + 2, b as i64 - 5, &lab(ymin, logy), 1, grey);
    }
    if xt.len() >= 2 {
        for &v in &xt {
            let x = col(v);
            cv.line(x, t + 1.0, x, b - 1.0, light);
            cv.line(x, b, x, b + 4.0, grey);
            let s = tick_label(value(v, logx));
            cv.text(x as i64 - 2 * s.len() as i64, b as i64 + 6, &s, 1, grey);
        }
    } else {
        cv.text(l as i64, b as i64 + 6, &lab(xmin, logx), 1, grey);
        cv.text(r as i64 - 40, b as i64 + 6, &lab(xmax, logx), 1, grey);
    }
    let (mut lx, mut ly) = (x0 + 80, b as i64 + 16);
    for c in curves {
        let px = |x: f64| col(tx(x));
        let py = |y: f64| b - height_frac(ty(y)).clamp(-0.05, 1.05) * (b - t);
        let mut prev: Option<(f64, f64)> = None;
        let mut run = 0.0f64;
        for (x, y) in c.x.iter().zip(&c.y) {
            if (logx && *x <= 0.0) || (logy && *y <= 0.0) || !x.is_finite() || !y.is_finite() {
                prev = None;
                continue;
            }
            let p = (px(*x), py(*y));
            match c.mark {
                Mark::Points => {
                    for dy in -2..=2 {
                        for dx in -2..=2 {
                            cv.set(p.0 as i64 + dx, p.1 as i64 + dy, c.colour);
                        }
                    }
                }
                Mark::Line => {
                    if let Some(q) = prev {
                        cv.line(q.0, q.1, p.0, p.1, c.colour);
                    }
                }
                Mark::Dashed => {
                    if let Some(q) = prev {
                        // 8 pixels on, 6 off, along the path.
                        let len = ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
                        let n = (len / 2.0).ceil().max(1.0) as usize;
                        for k in 0..n {
                            let (a, bb) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
                            if (run + a * len) % 14.0 < 8.0 {
                                cv.line(
                                    q.0 + a * (p.0 - q.0),
                                    q.1 + a * (p.1 - q.1),
                                    q.0 + bb * (p.0 - q.0),
                                    q.1 + bb * (p.1 - q.1),
                                    c.colour,
                                );
                            }
                        }
                        run += len;
                    }
                }
            }
            prev = Some(p);
        }
        let width = 4 * (c.label.len() as i64 + 2);
        if lx + width > x0 + w && lx > x0 + 80 {
            lx = x0 + 80;
            ly += 9;
        }
        cv.text(lx, ly, c.label, 1, c.colour);
        lx += width;
    }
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
}
