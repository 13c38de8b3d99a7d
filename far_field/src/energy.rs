//! Radiated seismic energy, seismic efficiency and momentum delivered.
//!
//! Energy: the whole-space far-field energy flux of a point force and moment tensor
//! (integrating rho c |v|^2 over a sphere with the far-field terms of Aki and
//! Richards eqs. 4.23 and 4.29, and the angular averages of g_p g_q g_r g_s):
//! E = integral dt { [(tr M'')^2 + 2 M'':M''] / (60 pi rho alpha^5)
//!                 + [3 M'':M'' - (tr M'')^2] / (60 pi rho beta^5)
//!                 + |F'|^2 (1 / (12 pi rho alpha^3) + 1 / (6 pi rho beta^3)) }
//! (force-moment cross terms vanish by parity). For a double couple this is the
//! classical (1/(15 pi rho alpha^5) + 1/(10 pi rho beta^5)) integral of M0''^2.
//! The moment is the radiating tensor (the effective surface source for a
//! free-surface surface). It is a whole-space value: a source at the free surface of a half-space radiates
//! differently (Miller and Pursey 1955 give the partition for a surface force), so it
//! is an order-of-magnitude estimate; the efficiency is E / (m v^2 / 2).
//! Momentum: the impulse integral of F_z dt (trapezoid) against the impactor's
//! momentum m v (docs/physics.md section 5: their ratio, with the downward sign, is the
//! momentum multiplication factor, >= 1 with ejecta).

use crate::accumulator::SourceTimeFunction;
use crate::spectrum::rate;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Energy and momentum budget of a source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Budget {
    /// Radiated seismic energy (whole-space estimate), J.
    pub radiated_energy: f64,
    /// Part of it from the moment tensor, J.
    pub radiated_energy_moment: f64,
    /// Part of it from the force, J.
    pub radiated_energy_force: f64,
    /// Impulse integral F dt, N s (3 components).
    pub impulse: [f64; 3],
    /// Work done through the coupling surface by the end of the record, J
    /// ([`SourceTimeFunction::surface_work`]); `None` when not known.
    #[serde(default)]
    pub surface_energy: Option<f64>,
}

/// Energy and impulse of a source.
pub fn budget(stf: &SourceTimeFunction) -> Budget {
    let m = &stf.medium;
    let (al, be, rho) = (m.alpha(), m.beta(), m.rho);
    let t = &stf.time;
    let n = stf.len();
    let rm = crate::processing::radiating(stf);
    let mut m2 = vec![[[0.0; 3]; 3]; n];
    for p in 0..3 {
        for q in 0..3 {
            let v: Vec<f64> = rm.iter().map(|x| x[p][q]).collect();
            let d2 = rate(t, &rate(t, &v));
            for i in 0..n {
                m2[i][p][q] = d2[i];
            }
        }
    }
    let mut f1 = vec![[0.0; 3]; n];
    for c in 0..3 {
        let v: Vec<f64> = stf.force.iter().map(|x| x[c]).collect();
        let d = rate(t, &v);
        for i in 0..n {
            f1[i][c] = d[i];
        }
    }
    let pm = |i: usize| {
        let tr = m2[i][0][0] + m2[i][1][1] + m2[i][2][2];
        let dd: f64 = m2[i].iter().flatten().map(|x| x * x).sum();
        (tr * tr + 2.0 * dd) / (60.0 * PI * rho * al.powi(5))
            + (3.0 * dd - tr * tr) / (60.0 * PI * rho * be.powi(5))
    };
    let cf = 1.0 / (12.0 * PI * rho * al.powi(3)) + 1.0 / (6.0 * PI * rho * be.powi(3));
    let pf = |i: usize| cf * (f1[i][0].powi(2) + f1[i][1].powi(2) + f1[i][2].powi(2));
    let (mut em, mut ef) = (0.0, 0.0);
    let mut imp = [0.0; 3];
    for i in 1..n {
        let h = t[i] - t[i - 1];
        em += 0.5 * h * (pm(i) + pm(i - 1));
        ef += 0.5 * h * (pf(i) + pf(i - 1));
        for c in 0..3 {
            imp[c] += 0.5 * h * (stf.force[i][c] + stf.force[i - 1][c]);
        }
    }
    Budget {
        radiated_energy: em + ef,
        radiated_energy_moment: em,
        radiated_energy_force: ef,
        impulse: imp,
        surface_energy: stf.surface_work.last().copied(),
    }
}
