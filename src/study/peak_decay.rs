//! Peak pressure against distance (the paper's Figure 2a) and the break in
//! its slope.
//!
//! Each target element's largest EOS pressure is binned by the distance of
//! its reference centroid from the impact point, in bins of equal width in
//! log distance; the bin value is the median (robust to the few elements on
//! the sector's apex edge, see [`super::layout`]). The break is located by
//! fitting a continuous two-segment line ("hinge") to log P against log r,
//! the hinge scanned over the bin centres with at least three bins on each
//! side, by least squares; it is compared with the distance at which the
//! binned peak falls below P_el (log-linear interpolation between bins).

use near_field::run::PeakRecord;
use serde::Serialize;

/// Binned peak pressure.
#[derive(Clone, Debug, Default, Serialize)]
pub struct PeakProfile {
    /// Bin centres (geometric), m.
    pub distance: Vec<f64>,
    /// Median peak pressure in the bin, Pa.
    pub median: Vec<f64>,
    /// Elements in the bin.
    pub count: Vec<usize>,
}

/// Bin `peak` between `from` and `to` m in `n` log-spaced bins (bins with
/// fewer than 3 elements are left out).
pub fn profile(peak: &PeakRecord, from: f64, to: f64, n: usize) -> PeakProfile {
    let (la, lb) = (from.ln(), to.ln());
    let w = (lb - la) / n as f64;
    let mut bins: Vec<Vec<f64>> = vec![Vec::new(); n];
    for (d, p) in peak.distance.iter().zip(&peak.pressure) {
        if *d < from || *d >= to || !p.is_finite() {
            continue;
        }
        let k = (((d.ln() - la) / w) as usize).min(n - 1);
        bins[k].push(*p);
    }
    let mut out = PeakProfile::default();
    for (k, mut b) in bins.into_iter().enumerate() {
        if b.len() < 3 {
            continue;
        }
        b.sort_by(f64::total_cmp);
        let m = if b.len() % 2 == 1 {
            b[b.len() / 2]
        } else {
            0.5 * (b[b.len() / 2 - 1] + b[b.len() / 2])
        };
        out.distance.push((la + (k as f64 + 0.5) * w).exp());
        out.median.push(m);
        out.count.push(b.len());
    }
    out
}

/// A two-segment fit of log P against log r.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Hinge {
    /// Break distance, m.
    pub distance: f64,
    /// Log-log slope inside the break.
    pub slope_inner: f64,
    /// Log-log slope outside the break.
    pub slope_outer: f64,
    /// Residual sum of squares (natural logs) of the hinge.
    pub sse: f64,
    /// Residual sum of squares of one straight line.
    pub sse_line: f64,
}

/// Least squares of `y = a + b1 min(x - xb, 0) + b2 max(x - xb, 0)`.
fn hinge_at(x: &[f64], y: &[f64], xb: f64) -> Option<(f64, f64, f64, f64)> {
    // Normal equations for (a, b1, b2).
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (xi, yi) in x.iter().zip(y) {
        let f = [1.0, (xi - xb).min(0.0), (xi - xb).max(0.0)];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += f[i] * f[j];
            }
            r[i] += f[i] * yi;
        }
    }
    let mm = nalgebra::Matrix3::from_fn(|i, j| m[i][j]);
    let c = mm.lu().solve(&nalgebra::Vector3::new(r[0], r[1], r[2]))?;
    let sse = x
        .iter()
        .zip(y)
        .map(|(xi, yi)| {
            let f = c[0] + c[1] * (xi - xb).min(0.0) + c[2] * (xi - xb).max(0.0);
            (yi - f).powi(2)
        })
        .sum();
    Some((c[0], c[1], c[2], sse))
}

/// The best hinge over the interior bin centres (`None` with fewer than 7
/// bins).
pub fn slope_break(p: &PeakProfile) -> Option<Hinge> {
    let x: Vec<f64> = p.distance.iter().map(|d| d.ln()).collect();
    let y: Vec<f64> = p.median.iter().map(|v| v.max(1e-300).ln()).collect();
    if x.len() < 7 {
        return None;
    }
    // One straight line, for comparison.
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    let sse_line: f64 = x
        .iter()
        .zip(&y)
        .map(|(a, c)| (c - my - b * (a - mx)).powi(2))
        .sum();
    let mut best: Option<Hinge> = None;
    for k in 3..x.len() - 3 {
        let Some((_, b1, b2, sse)) = hinge_at(&x, &y, x[k]) else {
            continue;
        };
        if best.is_none_or(|h| sse < h.sse) {
            best = Some(Hinge {
                distance: x[k].exp(),
                slope_inner: b1,
                slope_outer: b2,
                sse,
                sse_line,
            });
        }
    }
    best
}

/// First distance at which the profile falls below `level` (log-linear
/// interpolation), `None` if it never does.
pub fn crossing(p: &PeakProfile, level: f64) -> Option<f64> {
    let k = p.median.iter().position(|&v| v < level)?;
    if k == 0 {
        return Some(p.distance[0]);
    }
    let (x0, x1) = (p.distance[k - 1].ln(), p.distance[k].ln());
    let (y0, y1) = (p.median[k - 1].ln(), p.median[k].ln());
    let w = (level.ln() - y0) / (y1 - y0);
    Some((x0 + w * (x1 - x0)).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hinge_finds_a_known_break() {
        // P = r^-3 inside 0.2 m, continuous r^-1 outside: the break is found
        // at the bin centre nearest 0.2 m, the slopes exactly.
        let mut pk = PeakRecord::default();
        for k in 0..4000 {
            let d = 0.03 * (0.55f64 / 0.03).powf(k as f64 / 3999.0);
            let p = if d < 0.2 {
                1e3 * (d / 0.2).powf(-3.0)
            } else {
                1e3 * (d / 0.2).powf(-1.0)
            };
            pk.distance.push(d);
            pk.pressure.push(p);
            pk.centroid.push([0.0, 0.0, -d]);
        }
        let prof = profile(&pk, 0.03, 0.55, 20);
        let h = slope_break(&prof).unwrap();
        let w = (0.55f64 / 0.03).ln() / 20.0;
        assert!(
            (h.distance.ln() - 0.2f64.ln()).abs() <= 0.5 * w + 1e-9,
            "{h:?}"
        );
        assert!((h.slope_inner + 3.0).abs() < 0.3, "{h:?}");
        assert!((h.slope_outer + 1.0).abs() < 0.3, "{h:?}");
        assert!(h.sse < 0.1 * h.sse_line);
        let c = crossing(&prof, 1e3).unwrap();
        assert!((c / 0.2 - 1.0).abs() < 0.1, "{c}");
    }
}
