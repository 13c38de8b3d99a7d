//! One plot panel: axes, range labels, curves drawn as lines or markers, a
//! legend under the axes; linear or logarithmic axes.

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
    let lab = |v: f64, log: bool| fmt(if log { 10f64.powf(v) } else { v });
    cv.text(x0 + 2, t as i64, &lab(ymax, logy), 1, grey);
    cv.text(x0 + 2, b as i64 - 5, &lab(ymin, logy), 1, grey);
    cv.text(l as i64, b as i64 + 6, &lab(xmin, logx), 1, grey);
    cv.text(r as i64 - 40, b as i64 + 6, &lab(xmax, logx), 1, grey);
    let (mut lx, mut ly) = (x0 + 80, b as i64 + 16);
    for c in curves {
        let px = |x: f64| l + (tx(x) - xmin) / (xmax - xmin) * (r - l);
        let py = |y: f64| b - ((ty(y) - ymin) / (ymax - ymin)).clamp(-0.05, 1.05) * (b - t);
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
