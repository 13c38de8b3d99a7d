//! Arrivals along a sensor line and the move-out fits of a run (the paper's
//! Table 1 measures): per sensor the time of peak pressure and its value and
//! the threshold pick of the acceleration magnitude; per line the plastic and
//! elastic move-out velocities over range windows.

use super::layout::Ray;
use super::picks::{fit_moveout, peak_time, threshold_pick, Moveout};
use super::variant::VariantResult;
use serde::Serialize;

/// Magnitudes of a series of vectors (|a| of an acceleration trace, |v| of
/// a velocity trace).
pub fn magnitudes(v: &[[f64; 3]]) -> Vec<f64> {
    v.iter()
        .map(|x| near_field::tet_geometry::norm(*x))
        .collect()
}

/// Arrivals along a line.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LineArrivals {
    /// Range, m.
    pub range: Vec<f64>,
    /// Time of peak EOS pressure, s.
    pub t_peak_pressure: Vec<f64>,
    /// Peak EOS pressure, Pa.
    pub peak_pressure: Vec<f64>,
    /// Threshold pick of |acceleration|, s.
    pub t_acceleration: Vec<f64>,
    /// Peak |acceleration|, m/s^2.
    pub peak_acceleration: Vec<f64>,
}

/// Arrivals at the sensors of `ray` in run `r`; `threshold` is the fraction
/// of each trace's peak |a| that the elastic pick keys on. Sensors without a
/// signal (no pressure or no acceleration) are left out.
pub fn line_arrivals(r: &VariantResult, ray: &Ray, threshold: f64) -> anyhow::Result<LineArrivals> {
    let mut la = LineArrivals::default();
    for k in 0..ray.ranges.len() {
        let s = r.sensor(&ray.name(k))?;
        let amag = magnitudes(&s.acc);
        let (Some((tp, pp)), Some(ta)) = (
            peak_time(&s.time, &s.pressure),
            threshold_pick(&s.time, &amag, threshold),
        ) else {
            continue;
        };
        la.range.push(ray.ranges[k]);
        la.t_peak_pressure.push(tp);
        la.peak_pressure.push(pp);
        la.t_acceleration.push(ta);
        la.peak_acceleration
            .push(amag.iter().cloned().fold(0.0, f64::max));
    }
    Ok(la)
}

/// A range window, m.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Window {
    /// From, m.
    pub from: f64,
    /// To, m.
    pub to: f64,
}

impl LineArrivals {
    /// Plastic move-out: peak-pressure times of the sensors inside `w` whose
    /// peak pressure exceeds `p_el` (where the pressure exceeds the elastic
    /// limit there is a plastic wave; below it the pressure peak is the
    /// elastic wave's own).
    pub fn plastic(&self, w: Window, p_el: f64) -> Option<Moveout> {
        let (r, t): (Vec<f64>, Vec<f64>) = self
            .plastic_sensors(w, p_el)
            .map(|i| (self.range[i], self.t_peak_pressure[i]))
            .unzip();
        fit_moveout(&r, &t)
    }

    /// The sensors inside `w`.
    pub fn sensors_in(&self, w: Window) -> impl Iterator<Item = usize> + '_ {
        (0..self.range.len())
            .filter(move |&i| self.range[i] >= w.from - 1e-9 && self.range[i] <= w.to + 1e-9)
    }

    /// The sensors the plastic move-out uses: inside `w`, peak pressure
    /// above `p_el`.
    pub fn plastic_sensors(&self, w: Window, p_el: f64) -> impl Iterator<Item = usize> + '_ {
        self.sensors_in(w)
            .filter(move |&i| self.peak_pressure[i] > p_el)
    }

    /// Elastic move-out: acceleration picks of the sensors inside `w`.
    pub fn elastic(&self, w: Window) -> Option<Moveout> {
        let (r, t): (Vec<f64>, Vec<f64>) = self
            .sensors_in(w)
            .map(|i| (self.range[i], self.t_acceleration[i]))
            .unzip();
        fit_moveout(&r, &t)
    }

    /// Peak pressure at the sensor nearest `range`, Pa.
    pub fn peak_pressure_at(&self, range: f64) -> Option<f64> {
        (0..self.range.len())
            .min_by(|&a, &b| {
                (self.range[a] - range)
                    .abs()
                    .total_cmp(&(self.range[b] - range).abs())
            })
            .filter(|&i| (self.range[i] - range).abs() < 0.006)
            .map(|i| self.peak_pressure[i])
    }
}
