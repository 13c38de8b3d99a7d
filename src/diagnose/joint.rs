//! Two confounded effects fitted together.
//!
//! When the runner-up of a round explains the data almost as well as the
//! best (its refined chi-square within [`AMBIGUITY_GAP`] of the best's:
//! less than the strong-evidence margin that names an effect), one
//! parameter at a time cannot say which of the two is at work, or whether
//! both are: the data constrain a combination. The two are then fitted
//! jointly:
//!
//! 1. a 3 x 3 grid of forward runs spanning both one-parameter solutions
//!    (centred between the model's values and the fitted ones, half-widths
//!    at least two standard deviations and 2 % of each range), clamped to
//!    the ranges;
//! 2. the least-squares quadratic surface `c + b.x + x'Ax` through the
//!    grid (six coefficients, nine points), whose minimum, when `A` is
//!    positive definite, is run and kept if it is the best point;
//! 3. the covariance `A^-1` (the `delta chi2 = 1` ellipse), inflated by
//!    `chi2_min / n` when the fit leaves misfit beyond the noise, as the
//!    one-parameter fits are; its correlation says how confounded the two
//!    are.
//!
//! The pair is named together when it pays for its two parameters: it
//! explains at least half of the excess, beats the model by the BIC
//! penalty `2 ln n` plus the margin, and beats the best single effect by
//! at least `ln n` (the second parameter's price).

use serde::Serialize;

/// Runner-ups whose refined chi-square is within this of the best's are
/// fitted jointly with it (the margin that names an effect: less than
/// that, the data do not prefer one).
pub const AMBIGUITY_GAP: f64 = super::workflow::MIN_DELTA_BIC;

/// A joint fit of two effects.
#[derive(Clone, Debug, Serialize)]
pub struct JointFit {
    /// The two effects.
    pub effects: [String; 2],
    /// Their fitted strengths.
    pub values: [f64; 2],
    /// Their standard deviations (the covariance's marginals).
    pub sigmas: [f64; 2],
    /// Their correlation (-1 .. 1).
    pub correlation: f64,
    /// Chi-square at the fit.
    pub chi2: f64,
    /// Whether the pair was named (it paid for its two parameters).
    pub named: bool,
    /// Every run: the two strengths and the chi-square.
    pub points: Vec<([f64; 2], f64)>,
}

/// A quadratic surface `c + b.x + x'Ax` in `x = p - centre`.
#[derive(Clone, Copy, Debug)]
pub struct Quadratic {
    /// Where `x = 0`.
    pub centre: [f64; 2],
    /// Constant.
    pub c: f64,
    /// Gradient at the centre.
    pub b: [f64; 2],
    /// Symmetric matrix (half the Hessian).
    pub a: [[f64; 2]; 2],
}

impl Quadratic {
    /// The least-squares surface through `pts` (at least six, not all on a
    /// conic's degenerate set), about `centre`.
    pub fn fit(pts: &[([f64; 2], f64)], centre: [f64; 2]) -> Option<Quadratic> {
        if pts.len() < 6 {
            return None;
        }
        let mut ata = [[0.0f64; 6]; 6];
        let mut aty = [0.0f64; 6];
        for (p, y) in pts {
            let (x, z) = (p[0] - centre[0], p[1] - centre[1]);
            let row = [1.0, x, z, x * x, x * z, z * z];
            for i in 0..6 {
                for j in 0..6 {
                    ata[i][j] += row[i] * row[j];
                }
                aty[i] += row[i] * y;
            }
        }
        let k = solve(ata, aty)?;
        Some(Quadratic {
            centre,
            c: k[0],
            b: [k[1], k[2]],
            a: [[k[3], 0.5 * k[4]], [0.5 * k[4], k[5]]],
        })
    }

    /// The inverse of `A` when it is positive definite.
    pub fn inverse(&self) -> Option<[[f64; 2]; 2]> {
        let [[p, q], [_, r]] = self.a;
        let det = p * r - q * q;
        (p > 0.0 && det > 0.0).then(|| [[r / det, -q / det], [-q / det, p / det]])
    }

    /// The minimum, when `A` is positive definite.
    pub fn minimum(&self) -> Option<[f64; 2]> {
        let inv = self.inverse()?;
        // grad = b + 2 A x = 0.
        let x = [
            -0.5 * (inv[0][0] * self.b[0] + inv[0][1] * self.b[1]),
            -0.5 * (inv[1][0] * self.b[0] + inv[1][1] * self.b[1]),
        ];
        Some([self.centre[0] + x[0], self.centre[1] + x[1]])
    }
}

/// Gaussian elimination with partial pivoting on a 6 x 6 system.
fn solve(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    for col in 0..6 {
        let piv = (col..6).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..6 {
            let f = a[row][col] / a[col][col];
            for k in col..6 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 6];
    for row in (0..6).rev() {
        let s: f64 = (row + 1..6).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The grid of a joint fit: 3 x 3 points centred between `from` (the
/// model's values) and `to` (the one-parameter fits), half-widths at least
/// `2 sigma` and 2 % of each range, clamped into `range`.
pub fn grid(from: [f64; 2], to: [f64; 2], sigma: [f64; 2], range: [[f64; 2]; 2]) -> Vec<[f64; 2]> {
    let axis = |k: usize| -> [f64; 3] {
        let [lo, hi] = range[k];
        let h = (0.5 * (to[k] - from[k]).abs())
            .max(2.0 * sigma[k])
            .max(0.02 * (hi - lo))
            .min(0.5 * (hi - lo));
        let c = (0.5 * (from[k] + to[k])).clamp(lo + h, hi - h);
        [c - h, c, c + h]
    };
    let (x, y) = (axis(0), axis(1));
    x.iter()
        .flat_map(|a| y.iter().map(move |b| [*a, *b]))
        .collect()
}

/// Fit the pair: `eval` runs the model at two strengths and returns its
/// chi-square (infinite for a failed run); `n` independent samples.
/// `known` are runs already made (the one-parameter fits' points).
pub fn fit(
    effects: [&str; 2],
    grid_points: &[[f64; 2]],
    known: &[([f64; 2], f64)],
    range: [[f64; 2]; 2],
    n: f64,
    eval: &mut dyn FnMut([f64; 2]) -> anyhow::Result<f64>,
) -> anyhow::Result<JointFit> {
    let mut pts: Vec<([f64; 2], f64)> = known.to_vec();
    for g in grid_points {
        if !pts.iter().any(|(p, _)| p == g) {
            let c = eval(*g)?;
            pts.push((*g, c));
        }
    }
    let finite: Vec<([f64; 2], f64)> = pts.iter().copied().filter(|p| p.1.is_finite()).collect();
    let centre = grid_points[grid_points.len() / 2];
    let surface = Quadratic::fit(&finite, centre);
    if let Some(m) = surface.and_then(|q| q.minimum()) {
        let m = [
            m[0].clamp(range[0][0], range[0][1]),
            m[1].clamp(range[1][0], range[1][1]),
        ];
        if !pts.iter().any(|(p, _)| *p == m) {
            let c = eval(m)?;
            pts.push((m, c));
        }
    }
    let best = pts
        .iter()
        .copied()
        .filter(|p| p.1.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| anyhow::anyhow!("every run of the joint fit failed"))?;
    let inflate = (best.1 / n.max(1.0)).max(1.0);
    let (sigmas, correlation) = match surface.and_then(|q| q.inverse()) {
        Some(c) => {
            let (s0, s1) = ((c[0][0] * inflate).sqrt(), (c[1][1] * inflate).sqrt());
            ([s0, s1], (c[0][1] * inflate / (s0 * s1)).clamp(-1.0, 1.0))
        }
        // No minimum in the surface: each is known only to its range.
        None => (
            [range[0][1] - range[0][0], range[1][1] - range[1][0]],
            f64::NAN,
        ),
    };
    Ok(JointFit {
        effects: [effects[0].to_string(), effects[1].to_string()],
        values: best.0,
        sigmas,
        correlation,
        chi2: best.1,
        named: false,
        points: pts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_correlated_valley_is_found_with_its_covariance() {
        // chi2 = 100 + x'Ax, x = p - (0.3, 0.6), A = [[4e4, 3e4], [3e4, 4e4]]
        // (correlation of the covariance A^-1: -0.75).
        let a = [[4e4, 3e4], [3e4, 4e4]];
        let f = |p: [f64; 2]| {
            let x = [p[0] - 0.3, p[1] - 0.6];
            100.0 + a[0][0] * x[0] * x[0] + 2.0 * a[0][1] * x[0] * x[1] + a[1][1] * x[1] * x[1]
        };
        let range = [[0.0, 1.0], [0.0, 1.0]];
        let g = grid([0.0, 0.5], [0.35, 0.7], [0.01, 0.01], range);
        assert_eq!(g.len(), 9);
        let mut runs = 0;
        let mut eval = |p: [f64; 2]| {
            runs += 1;
            Ok(f(p))
        };
        let r = fit(["a", "b"], &g, &[], range, 1000.0, &mut eval).unwrap();
        assert_eq!(runs, 10);
        assert!((r.values[0] - 0.3).abs() < 1e-9 && (r.values[1] - 0.6).abs() < 1e-9);
        let det = a[0][0] * a[1][1] - a[0][1] * a[0][1];
        assert!((r.sigmas[0] - (a[1][1] / det).sqrt()).abs() < 1e-9);
        assert!((r.correlation + 0.75).abs() < 1e-9, "{}", r.correlation);
    }

    #[test]
    fn the_grid_stays_in_range() {
        let g = grid(
            [0.0, 0.0],
            [0.01, 0.2],
            [0.001, 0.01],
            [[0.0, 0.2], [0.0, 10.0]],
        );
        for p in &g {
            assert!(
                (0.0..=0.2).contains(&p[0]) && (0.0..=10.0).contains(&p[1]),
                "{p:?}"
            );
        }
        // Half-width at least 2 % of the range: 0.004 on the first axis.
        assert!((g[3][0] - g[0][0] - 0.005).abs() < 1e-12, "{g:?}");
    }
}
