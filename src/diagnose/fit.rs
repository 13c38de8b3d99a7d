//! Fitting one effect's strength.
//!
//! Screening ([`surrogate_min`]): from the runs at the current value and at
//! the probes, each modelled sample is interpolated in the parameter
//! (quadratically through three runs, linearly through two), and the
//! chi-square of the interpolated waveforms is minimised over the range on a
//! fine grid. That costs no run and sees the response's curvature, so it
//! ranks the effects; it is only a prediction.
//!
//! Refinement ([`refine`]): a bounded one-dimensional search with real
//! forward runs (parabolic steps through the three best points, golden
//! sections where a parabola is not trustworthy), starting from the
//! screening's prediction, stopping when the bracket is below the tolerance
//! or the run budget is spent.
//!
//! Uncertainty: the chi-square's curvature at the minimum, from the parabola
//! through the best point and its two neighbours, gives `sigma = 1 /
//! sqrt(a)` for `chi2 = a (p - p0)^2 + c` (the `delta chi2 = 1` rule in
//! independent samples); it is inflated by `sqrt(chi2_min / n)` when the
//! fit leaves misfit beyond the noise (the usual scaling when the residual
//! is not noise alone), and combined with the search's own resolution
//! (half the spacing of the points that bracket the minimum, over 4: the
//! parabola's vertex error at that spacing) and with the chi-square's own
//! jitter about a smooth parabola, against the curvature of the points
//! nearest the minimum ([`roughness`]) or of the valley at the screening's
//! scale ([`valley`]), whichever is larger. A minimum on a range end is
//! reported with the curvature of the inner side.

use super::effects::{Effect, Kind};
use super::gains::{profiled_chi2, Sums};

/// A point of a one-dimensional fit.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Point {
    /// Parameter value.
    pub p: f64,
    /// Chi-square.
    pub chi2: f64,
}

/// Minimise the chi-square of the quadratic (or linear) interpolation of
/// the modelled waveforms through `runs` (parameter, waveforms per channel)
/// over `[lo, hi]` against `data` with weights `w[c][i]` per sample;
/// `mask[c][i]` marks the samples compared, each channel's gain profiled
/// under the prior `gain_sigma`. Returns the best parameter and its
/// predicted chi-square.
pub fn surrogate_min(
    runs: &[(f64, &Vec<Vec<f64>>)],
    data: &[&[f64]],
    w: &[Vec<f64>],
    mask: &[Vec<bool>],
    lo: f64,
    hi: f64,
    gain_sigma: f64,
) -> Point {
    // Each channel's chi-square at its profiled gain, as the comparison
    // counts it ([`super::gains`]).
    let eval = |p: f64| -> f64 {
        let mut chi2 = 0.0;
        for c in 0..data.len() {
            let mut s = Sums::default();
            for i in 0..data[c].len() {
                if mask[c][i] {
                    s.add(w[c][i], data[c][i], interpolate(runs, c, i, p));
                }
            }
            chi2 += profiled_chi2(&s, gain_sigma);
        }
        chi2
    };
    let n = 60;
    let mut best = Point {
        p: lo,
        chi2: f64::INFINITY,
    };
    for k in 0..=n {
        let p = lo + (hi - lo) * k as f64 / n as f64;
        let c = eval(p);
        if c < best.chi2 {
            best = Point { p, chi2: c };
        }
    }
    // Golden refinement in the neighbouring cells.
    let h = (hi - lo) / n as f64;
    let (mut a, mut b) = ((best.p - h).max(lo), (best.p + h).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..30 {
        let x1 = b - g * (b - a);
        let x2 = a + g * (b - a);
        if eval(x1) < eval(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    let p = 0.5 * (a + b);
    let c = eval(p);
    if c < best.chi2 {
        best = Point { p, chi2: c };
    }
    best
}

/// Lagrange interpolation of sample `i` of channel `c` at `p` through the
/// (up to three) runs.
fn interpolate(runs: &[(f64, &Vec<Vec<f64>>)], c: usize, i: usize, p: f64) -> f64 {
    let mut y = 0.0;
    for (j, (pj, wj)) in runs.iter().enumerate() {
        let mut l = 1.0;
        for (k, (pk, _)) in runs.iter().enumerate() {
            if k != j {
                l *= (p - pk) / (pj - pk);
            }
        }
        y += l * wj[c][i];
    }
    y
}

/// Result of a refinement.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FitResult {
    /// Best parameter.
    pub value: f64,
    /// Its one-sigma uncertainty.
    pub sigma: f64,
    /// Chi-square at the best evaluated point.
    pub chi2: f64,
    /// Every point evaluated (incl. the screening's), by parameter.
    pub points: Vec<Point>,
}

/// Refine `effect`'s strength. `known` are points already run; `start` the
/// screening's prediction; `eval` runs the model at a value and returns its
/// chi-square; `n` the independent samples (for the inflation); at most
/// `budget` new runs.
pub fn refine(
    effect: &Effect,
    known: &[Point],
    start: f64,
    n: f64,
    budget: usize,
    eval: &mut dyn FnMut(f64) -> anyhow::Result<f64>,
) -> anyhow::Result<FitResult> {
    let [lo, hi] = effect.range;
    let tol = 0.004 * (hi - lo);
    let mut pts: Vec<Point> = known.to_vec();
    let mut add = |p: f64, pts: &mut Vec<Point>| -> anyhow::Result<()> {
        if pts.iter().any(|q| (q.p - p).abs() < 0.25 * tol) {
            return Ok(());
        }
        let chi2 = eval(p)?;
        pts.push(Point { p, chi2 });
        Ok(())
    };
    if effect.kind == Kind::Switch {
        for p in [lo, hi] {
            add(p, &mut pts)?;
        }
    } else {
        let mut used = 0;
        if !pts.iter().any(|q| (q.p - start).abs() < 0.25 * tol) {
            add(start.clamp(lo, hi), &mut pts)?;
            used += 1;
        }
        // Brent's guard: a parabolic step must be shorter than half the
        // step before last, else the search takes a golden section of the
        // larger interval (parabolas converge slowly, from one side, on the
        // steep, not quite quadratic valleys that arrival shifts make).
        let mut steps: Vec<f64> = Vec::new();
        while used < budget {
            pts.sort_by(|a, b| a.p.total_cmp(&b.p));
            let kb = best(&pts);
            let pb = pts[kb].p;
            let left = if kb > 0 { Some(pts[kb - 1]) } else { None };
            let right = pts.get(kb + 1).copied();
            let next = match (left, right) {
                (Some(l), Some(r)) => {
                    if r.p - l.p < 2.0 * tol {
                        break;
                    }
                    let v = vertex(l, pts[kb], r);
                    let v = v.filter(|v| *v > l.p && *v < r.p);
                    let guard = if steps.len() >= 2 {
                        0.5 * steps[steps.len() - 2]
                    } else {
                        f64::INFINITY
                    };
                    match v {
                        Some(v) if (v - pb).abs() >= 0.5 * tol && (v - pb).abs() < guard => v,
                        Some(v) if (v - pb).abs() >= 0.5 * tol => golden(l.p, pb, r.p),
                        Some(_) => {
                            // The vertex is at the best point: check its
                            // neighbourhood at the tolerance.
                            let side = if r.p - pb > pb - l.p {
                                pb + tol
                            } else {
                                pb - tol
                            };
                            if pts.iter().any(|q| (q.p - side).abs() < 0.25 * tol) {
                                break;
                            }
                            side
                        }
                        None => golden(l.p, pb, r.p),
                    }
                }
                (None, Some(r)) => {
                    if pb <= lo + 0.25 * tol {
                        // Minimum at the lower end: resolve the inner side.
                        if r.p - pb < 2.0 * tol {
                            break;
                        }
                        pb + 0.3 * (r.p - pb)
                    } else {
                        // Extend towards the lower end.
                        (pb - (r.p - pb)).max(lo)
                    }
                }
                (Some(l), None) => {
                    if pb >= hi - 0.25 * tol {
                        if pb - l.p < 2.0 * tol {
                            break;
                        }
                        pb - 0.3 * (pb - l.p)
                    } else {
                        (pb + (pb - l.p)).min(hi)
                    }
                }
                // One point: try the farther end of the range.
                (None, None) => {
                    if pb - lo > hi - pb {
                        lo
                    } else {
                        hi
                    }
                }
            };
            steps.push((next - pb).abs());
            let before = pts.len();
            add(next, &mut pts)?;
            if pts.len() == before {
                break;
            }
            used += 1;
        }
    }
    // Failed runs (infinite misfit) bound the search but not the estimate.
    pts.retain(|q| q.chi2.is_finite());
    if pts.is_empty() {
        anyhow::bail!("every forward run of {} failed", effect.name);
    }
    pts.sort_by(|a, b| a.p.total_cmp(&b.p));
    let kb = best(&pts);
    let b = pts[kb];
    let (mut value, mut spacing) = (b.p, hi - lo);
    let mut curv = None;
    if kb > 0 && kb + 1 < pts.len() {
        let (l, r) = (pts[kb - 1], pts[kb + 1]);
        if let Some(v) = vertex(l, b, r) {
            if v > l.p && v < r.p {
                value = v;
            }
        }
        curv = curvature(l, b, r);
        spacing = 0.5 * (r.p - l.p);
    } else if pts.len() >= 3 {
        // Best at an end: curvature from it and its two inner neighbours.
        let (a, c, d) = if kb == 0 {
            (pts[0], pts[1], pts[2])
        } else {
            let m = pts.len();
            (pts[m - 3], pts[m - 2], pts[m - 1])
        };
        curv = curvature(a, c, d);
        spacing = if kb == 0 { c.p - a.p } else { d.p - c.p };
    }
    let inflate = (b.chi2 / n.max(1.0)).max(1.0).sqrt();
    let stat = match curv {
        Some(a) if a > 0.0 => inflate / a.sqrt(),
        _ => hi - lo,
    };
    let search = if effect.kind == Kind::Switch {
        0.0
    } else {
        spacing / 4.0
    };
    let rough = if effect.kind == Kind::Switch {
        0.0
    } else {
        roughness(&pts, kb).max(valley(&pts, kb, (hi - lo) / 10.0))
    };
    Ok(FitResult {
        value,
        sigma: (stat * stat + search * search + rough * rough).sqrt(),
        chi2: b.chi2,
        points: pts,
    })
}

/// Scatter of the chi-square about a smooth parabola near the minimum,
/// turned into a parameter uncertainty: the least-squares parabola through
/// the (up to) five points nearest the best has residual RMS `delta` and
/// curvature `a`; a minimum is located to about `sqrt(delta / a)` when the
/// chi-square itself jitters by `delta` (a discretised solver's response
/// is not smooth at small parameter changes). 0 with fewer than 4 points.
fn roughness(pts: &[Point], kb: usize) -> f64 {
    let Some((c, delta, span)) = local_fit(pts, kb) else {
        return 0.0;
    };
    if c[2] > 0.0 {
        (delta / c[2]).sqrt().min(span)
    } else {
        // No smooth minimum to be seen at this scale: the minimum is only
        // known to within the points' spread.
        span / 2.0
    }
}

/// The least-squares parabola through the (up to) five points nearest the
/// best, its residual RMS and the points' span from the best.
fn local_fit(pts: &[Point], kb: usize) -> Option<([f64; 3], f64, f64)> {
    let pb = pts[kb].p;
    let mut near: Vec<Point> = pts.to_vec();
    near.sort_by(|a, b| (a.p - pb).abs().total_cmp(&(b.p - pb).abs()));
    near.truncate(5);
    let (c, delta) = lsq_parabola(&near, pb)?;
    let span = near.iter().map(|q| (q.p - pb).abs()).fold(0.0, f64::max);
    Some((c, delta, span))
}

/// The same measure as [`roughness`] with the curvature taken at the
/// scale of the screening: the chi-square's local scatter (as there)
/// against the curvature of the parabola through the best point and the
/// nearest points at least `scale` from it on each side. A search that has
/// converged into the chi-square's jitter clusters its points within a
/// fraction of the valley, where the local parabola's curvature is the
/// jitter's, not the valley's, and [`roughness`] then bounds the
/// uncertainty by the cluster's span (measured: features-only data with
/// 1/Q = 0.08 hidden, refined points at 0.089-0.092 whose chi-square
/// jumped between 24 and 50, the grid's 0.05 and 0.1 at 170 and 36: the
/// local measure gave 0.0006, 17 of them from the truth; this gives 0.01).
/// Where the chi-square is smooth its local scatter is small and so is
/// this. 0 when there are no such points on both sides.
fn valley(pts: &[Point], kb: usize, scale: f64) -> f64 {
    let b = pts[kb];
    let left = pts[..kb].iter().rev().find(|q| b.p - q.p >= scale);
    let right = pts[kb + 1..].iter().find(|q| q.p - b.p >= scale);
    let (Some(l), Some(r)) = (left, right) else {
        return 0.0;
    };
    let (Some((_, delta, _)), Some(a)) = (local_fit(pts, kb), curvature(*l, b, *r)) else {
        return 0.0;
    };
    if a > 0.0 {
        (delta / a).sqrt().min(r.p - l.p)
    } else {
        (r.p - l.p) / 2.0
    }
}

/// The least-squares parabola `c0 + c1 x + c2 x^2` in `x = p - pb`
/// through `pts`, and the RMS of its residuals over `m - 3` degrees of
/// freedom (at least 4 points).
fn lsq_parabola(pts: &[Point], pb: f64) -> Option<([f64; 3], f64)> {
    let m = pts.len();
    if m < 4 {
        return None;
    }
    let mut ata = [[0.0f64; 3]; 3];
    let mut aty = [0.0f64; 3];
    for q in pts {
        let x = q.p - pb;
        let row = [1.0, x, x * x];
        for i in 0..3 {
            for j in 0..3 {
                ata[i][j] += row[i] * row[j];
            }
            aty[i] += row[i] * q.chi2;
        }
    }
    let c = solve3(ata, aty)?;
    let ss: f64 = pts
        .iter()
        .map(|q| {
            let x = q.p - pb;
            (q.chi2 - c[0] - c[1] * x - c[2] * x * x).powi(2)
        })
        .sum();
    Some((c, (ss / (m - 3) as f64).sqrt()))
}

/// Solve a 3x3 system by Cramer's rule.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if d.abs() < 1e-300 {
        return None;
    }
    let mut out = [0.0; 3];
    for k in 0..3 {
        let mut m = a;
        for i in 0..3 {
            m[i][k] = b[i];
        }
        out[k] = det(m) / d;
    }
    Some(out)
}

/// The point with the smallest chi-square (the first of equals).
pub fn best_point(pts: &[Point]) -> Point {
    pts[best(pts)]
}

fn best(pts: &[Point]) -> usize {
    let mut k = 0;
    for (i, q) in pts.iter().enumerate() {
        if q.chi2 < pts[k].chi2 {
            k = i;
        }
    }
    k
}

/// Second-derivative coefficient `a` of the parabola through three points.
fn curvature(a: Point, b: Point, c: Point) -> Option<f64> {
    let d1 = (b.chi2 - a.chi2) / (b.p - a.p);
    let d2 = (c.chi2 - b.chi2) / (c.p - b.p);
    let a2 = (d2 - d1) / (c.p - a.p);
    a2.is_finite().then_some(a2)
}

/// Vertex of the parabola through three points (`None` if not convex).
fn vertex(a: Point, b: Point, c: Point) -> Option<f64> {
    let k = curvature(a, b, c)?;
    if k <= 0.0 {
        return None;
    }
    let d1 = (b.chi2 - a.chi2) / (b.p - a.p);
    // chi2 = k (p - v)^2 + const: slope between a and b is k (a + b - 2 v).
    Some(0.5 * (a.p + b.p - d1 / k))
}

/// Golden-section point in the larger of the two intervals around `b`.
fn golden(a: f64, b: f64, c: f64) -> f64 {
    let g = 0.381_966_011_250_105;
    if c - b > b - a {
        b + g * (c - b)
    } else {
        b - g * (b - a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::effects::find;

    #[test]
    fn refine_finds_the_minimum_of_a_parabola_with_its_curvature() {
        // chi2 = 400 (p - 0.137)^2 + 100 with n = 100: sigma = 1 / 20
        // combined with the search's resolution (a few tolerances).
        let e = find("attenuation").unwrap();
        let mut runs = 0;
        let mut f = |p: f64| {
            runs += 1;
            Ok(400.0 * (p - 0.137f64).powi(2) + 100.0)
        };
        let known = [Point {
            p: 0.0,
            chi2: 400.0 * 0.137f64.powi(2) + 100.0,
        }];
        let r = refine(e, &known, 0.1, 100.0, 8, &mut f).unwrap();
        assert!((r.value - 0.137).abs() < 1e-3, "{}", r.value);
        assert!(r.sigma >= 0.05 && r.sigma < 0.06, "{}", r.sigma);
        assert!(runs <= 8);
    }

    #[test]
    fn refine_reports_a_minimum_at_the_absent_end() {
        let e = find("depth_stiffness").unwrap();
        let mut f = |p: f64| Ok(50.0 + 300.0 * p);
        let r = refine(e, &[], 0.2, 50.0, 6, &mut f).unwrap();
        assert!(r.value < 0.02, "{}", r.value);
    }

    #[test]
    fn a_search_stuck_in_jitter_states_the_valleys_width() {
        // chi2 = 1e4 (p - 0.1)^2 + 20 plus a jitter of +-10 on a cluster of
        // points near the minimum (grid points 0.05 and 0.15 beside it):
        // the minimum is located to where the valley rises by the jitter,
        // sqrt(10 / 1e4) ~ 0.03, not to the cluster's span of 0.002.
        let f = |p: f64| 1e4 * (p - 0.1) * (p - 0.1) + 20.0;
        let mut pts: Vec<Point> = [0.0, 0.05, 0.15, 0.2]
            .iter()
            .map(|&p| Point { p, chi2: f(p) })
            .collect();
        for (k, p) in [0.099, 0.0995, 0.1, 0.1005, 0.101].iter().enumerate() {
            let j = if k % 2 == 0 { -10.0 } else { 10.0 };
            pts.push(Point {
                p: *p,
                chi2: f(*p) + j,
            });
        }
        pts.sort_by(|a, b| a.p.total_cmp(&b.p));
        let kb = best(&pts);
        let local = roughness(&pts, kb);
        let wide = valley(&pts, kb, 0.02);
        assert!(local <= 0.002, "{local}");
        assert!((0.015..0.06).contains(&wide), "{wide}");
        // Smooth: no scatter, no widening.
        let smooth: Vec<Point> = [0.0, 0.05, 0.099, 0.1, 0.101, 0.15, 0.2]
            .iter()
            .map(|&p| Point { p, chi2: f(p) })
            .collect();
        let kb = best(&smooth);
        assert!(valley(&smooth, kb, 0.02) < 1e-6);
    }

    #[test]
    fn surrogate_recovers_a_quadratic_response() {
        // Waveforms y = p^2 t: three runs at 0, 0.3, 0.6 interpolate exactly
        // (gains fixed: a gain would be degenerate with p here).
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let wave = |p: f64| vec![t.iter().map(|x| p * p * x).collect::<Vec<f64>>()];
        let (w0, w1, w2) = (wave(0.0), wave(0.3), wave(0.6));
        let data = wave(0.45);
        let mask = vec![vec![true; 50]];
        let runs = [(0.0, &w0), (0.3, &w1), (0.6, &w2)];
        let p = surrogate_min(&runs, &[&data[0]], &[vec![1.0; 50]], &mask, 0.0, 0.6, 0.0);
        assert!((p.p - 0.45).abs() < 1e-4, "{}", p.p);
    }
}
