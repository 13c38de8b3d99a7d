//! Coupling-radius invariance (docs/physics.md section 5 in the project's terms:
//! `docs/far_field.md`): the sources of several coupling surfaces must agree
//! within a few percent when the surfaces are in the linear region, in the
//! band where a point source holds ([`crate::band`]). The moments compared
//! are the radiating ones (the effective surface source for a free-surface
//! surface: the full tensor's closing-disk share grows with R and radiates
//! nothing). For each surface, its largest relative L2 difference against
//! every surface outside it, in the band the two share (the outer one's
//! upper edge, the higher of their lower edges): the complex spectra of the
//! moment rate and force rate at 48 frequencies across it, each part scaled
//! by the whole source so that a part that vanishes (the moment of a force
//! source, the force of an explosion) does not turn round-off into a large
//! ratio: moment ||dM|| / (||M|| + R ||F||), force ||dF|| / (||F|| + ||M|| /
//! R), with R the outer surface's radius, on the outer surface's samples
//! (cubic interpolation). Out of band the surfaces must differ (the
//! point-source truncation grows as (k R)^2), so the raw time functions are
//! not compared. A pair with no common band cannot agree. The chosen surface
//! is the innermost one whose source agrees with all outer ones within the
//! tolerance (default 5 %, "a few percent"); when none does, the outermost is
//! chosen and `converged` is false.

use crate::accumulator::SourceTimeFunction;
use crate::band::ValidBand;
use crate::series::Series;
use serde::{Deserialize, Serialize};

/// The comparison of several surfaces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Invariance {
    /// Surface names, innermost first.
    pub names: Vec<String>,
    /// Their coupling radii, m.
    pub radii: Vec<f64>,
    /// For each surface, the largest relative difference against the outer ones
    /// (0 for the outermost).
    pub spread: Vec<f64>,
    /// Index of the chosen surface.
    pub chosen: usize,
    /// Whether the chosen surface agrees with all outer ones.
    pub converged: bool,
    /// The tolerance used.
    pub tolerance: f64,
}

/// Frequencies at which a pair is compared inside its band.
const BAND_SAMPLES: usize = 48;

/// The spectrum of the rate of `v` (sampled at `t`, uniform) at the
/// frequencies `f` (Hz), by direct summation: `sum_i v'(t_i) e^{-2 pi i f
/// t_i} dt` (zero outside the record: exact for a rate that has returned to
/// zero, the settled case; otherwise the band starts at 1 / T).
fn rate_spectrum(t: &[f64], v: &[f64], f: &[f64]) -> Vec<(f64, f64)> {
    let r = crate::spectrum::rate(t, v);
    let dt = if t.len() > 1 {
        (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
    } else {
        0.0
    };
    f.iter()
        .map(|&fk| {
            let w = 2.0 * std::f64::consts::PI * fk;
            let (mut re, mut im) = (0.0, 0.0);
            for (ti, ri) in t.iter().zip(&r) {
                let (sn, cs) = (w * (ti - t[0])).sin_cos();
                re += ri * cs;
                im -= ri * sn;
            }
            (re * dt, im * dt)
        })
        .collect()
}

/// The relative difference of `a` against `b` in the band `[f_lo, f_hi]`
/// (Hz): the radiating moment-rate and force-rate spectra of both on `b`'s
/// samples, compared at [`BAND_SAMPLES`] frequencies; each part scaled by the
/// whole source as the module docs say. Infinite for an empty band (nothing
/// can be shown to agree).
fn band_diff(a: &SourceTimeFunction, b: &SourceTimeFunction, f_lo: f64, f_hi: f64) -> f64 {
    if f_lo.partial_cmp(&f_hi) != Some(std::cmp::Ordering::Less) {
        return f64::INFINITY;
    }
    let t = &b.time;
    let f: Vec<f64> = (0..BAND_SAMPLES)
        .map(|k| f_lo + (f_hi - f_lo) * k as f64 / (BAND_SAMPLES - 1) as f64)
        .collect();
    let mut parts_a: Vec<Vec<f64>> = Vec::new();
    let mut parts_b: Vec<Vec<f64>> = Vec::new();
    for p in 0..3 {
        for q in 0..3 {
            let sa = Series::new(
                &a.time,
                (0..a.len()).map(|i| a.radiating_moment(i)[p][q]).collect(),
            );
            parts_a.push(t.iter().map(|&ti| sa.value(ti)).collect());
            parts_b.push((0..b.len()).map(|i| b.radiating_moment(i)[p][q]).collect());
        }
    }
    for c in 0..3 {
        let sa = Series::new(&a.time, a.force.iter().map(|x| x[c]).collect());
        parts_a.push(t.iter().map(|&ti| sa.value(ti)).collect());
        parts_b.push(b.force.iter().map(|x| x[c]).collect());
    }
    let (mut dm, mut nm, mut df, mut nf) = (0.0, 0.0, 0.0, 0.0);
    for (k, (pa, pb)) in parts_a.iter().zip(&parts_b).enumerate() {
        let (xa, xb) = (rate_spectrum(t, pa, &f), rate_spectrum(t, pb, &f));
        let (mut d, mut n) = (0.0, 0.0);
        for ((ra, ia), (rb, ib)) in xa.iter().zip(&xb) {
            d += (ra - rb).powi(2) + (ia - ib).powi(2);
            n += rb * rb + ib * ib;
        }
        if k < 9 {
            dm += d;
            nm += n;
        } else {
            df += d;
            nf += n;
        }
    }
    let (dm, nm, df, nf) = (dm.sqrt(), nm.sqrt(), df.sqrt(), nf.sqrt());
    let r = b.coupling_radius.max(1e-300);
    let mscale = nm + r * nf;
    let fscale = nf + nm / r;
    let em = if mscale > 0.0 { dm / mscale } else { 0.0 };
    let ef = if fscale > 0.0 { df / fscale } else { 0.0 };
    em.max(ef)
}

/// Compare sources of several surfaces (any order; sorted by radius inside).
pub fn compare(sources: &[(String, SourceTimeFunction)], tolerance: f64) -> Invariance {
    let mut idx: Vec<usize> = (0..sources.len()).collect();
    idx.sort_by(|&i, &j| {
        sources[i]
            .1
            .coupling_radius
            .partial_cmp(&sources[j].1.coupling_radius)
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let n = idx.len();
    let spread: Vec<f64> = (0..n)
        .map(|i| {
            ((i + 1)..n)
                .map(|j| {
                    let (a, b) = (&sources[idx[i]].1, &sources[idx[j]].1);
                    let (ba, bb) = (ValidBand::of(a), ValidBand::of(b));
                    band_diff(a, b, ba.low_hz.max(bb.low_hz), ba.high_hz.min(bb.high_hz))
                })
                .fold(0.0, f64::max)
        })
        .collect();
    let chosen = (0..n)
        .find(|&i| spread[i] <= tolerance)
        .unwrap_or(n.saturating_sub(1));
    Invariance {
        names: idx.iter().map(|&i| sources[i].0.clone()).collect(),
        radii: idx.iter().map(|&i| sources[i].1.coupling_radius).collect(),
        converged: n <= 1 || chosen + 1 < n,
        spread,
        chosen,
        tolerance,
    }
}
