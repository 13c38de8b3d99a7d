//! Collects per-sample equivalent sources over time (the streaming interface: the
//! coupler pushes one frame at a time) into a [`SourceTimeFunction`].

use crate::error::{FarFieldError, Result};
use crate::linearity::LinearityReport;
use crate::medium::Medium;
use crate::representation::{source_sample, surface_source, SourceSample, SurfaceSource};
use crate::surface::SurfaceGeometry;
use serde::{Deserialize, Serialize};

/// The equivalent source as functions of time, sampled at the coupling frames.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SourceTimeFunction {
    /// Sample times, s (strictly increasing).
    pub time: Vec<f64>,
    /// Force F(t), N.
    pub force: Vec<[f64; 3]>,
    /// Symmetric moment tensor M(t), N m.
    pub moment: Vec<[[f64; 3]; 3]>,
    /// Largest |antisymmetric| / |symmetric| over samples whose moment exceeds 1 %
    /// of the peak (a diagnostic; it should be small).
    pub max_antisymmetry_ratio: f64,
    /// Mean distance of the surface from the source point, m.
    pub coupling_radius: f64,
    /// Peak tractions on the surface.
    pub linearity: LinearityReport,
    /// The medium outside the surface.
    pub medium: Medium,
    /// Whether the surface was closed by the free surface (a half-space source).
    /// Then only the effective surface source radiates and is independent of the
    /// coupling radius (the full tensor's M_zz, M_xz, M_yz carry the closing disk's
    /// share, which grows with R); see [`Self::radiating_moment`].
    #[serde(default)]
    pub free_surface: bool,
    /// Work done through the surface on the medium outside it since the
    /// first sample, J, over the whole (rebuilt) surface, per sample: `-sum
    /// A T . du` with the traction at mid-interval. In the linear medium
    /// outside, what the source region sent out (waves and the static field)
    /// without the point source's truncation. Empty when not known (a source
    /// read back from a file).
    #[serde(default)]
    pub surface_work: Vec<f64>,
}

impl SourceTimeFunction {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Moment of sample i in Voigt-like order Mxx, Myy, Mzz, Mxy, Mxz, Myz, N m.
    pub fn moment6(&self, i: usize) -> [f64; 6] {
        let m = &self.moment[i];
        [m[0][0], m[1][1], m[2][2], m[0][1], m[0][2], m[1][2]]
    }

    /// The effective surface source of sample i.
    pub fn surface_source(&self, i: usize) -> SurfaceSource {
        surface_source(&self.force[i], &self.moment[i], &self.medium)
    }

    /// The moment tensor that radiates, N m: the full tensor for a closed surface;
    /// for a free-surface source the effective surface source as a tensor,
    /// [[M_xx - k M_zz, M_xy, 0], [M_xy, M_yy - k M_zz, 0], [0, 0, 0]].
    pub fn radiating_moment(&self, i: usize) -> [[f64; 3]; 3] {
        if !self.free_surface {
            return self.moment[i];
        }
        let s = self.surface_source(i);
        [[s.mxx, s.mxy, 0.0], [s.mxy, s.myy, 0.0], [0.0, 0.0, 0.0]]
    }

    /// Mean sample interval, s.
    pub fn dt(&self) -> f64 {
        if self.len() < 2 {
            return 0.0;
        }
        (self.time[self.len() - 1] - self.time[0]) / (self.len() - 1) as f64
    }
}

/// Accumulates samples of one coupling surface.
#[derive(Debug, Clone)]
pub struct SourceAccumulator {
    geom: SurfaceGeometry,
    medium: Medium,
    time: Vec<f64>,
    samples: Vec<SourceSample>,
    linearity: LinearityReport,
    last: Option<(Vec<[f64; 3]>, Vec<[f64; 3]>)>,
    work: Vec<f64>,
}

impl SourceAccumulator {
    /// A new, empty accumulator for a validated surface in a medium.
    pub fn new(geom: SurfaceGeometry, medium: Medium) -> Self {
        Self {
            geom,
            medium,
            time: Vec::new(),
            samples: Vec::new(),
            linearity: LinearityReport::default(),
            last: None,
            work: Vec::new(),
        }
    }

    /// The surface.
    pub fn geometry(&self) -> &SurfaceGeometry {
        &self.geom
    }

    /// Number of samples so far.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True before the first sample.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Add the sample at `time` (s; finite and later than the previous one) from
    /// tractions (Pa) and displacements (m) at the face centroids; returns it.
    pub fn push(
        &mut self,
        time: f64,
        traction: &[[f64; 3]],
        displacement: &[[f64; 3]],
    ) -> Result<SourceSample> {
        if !time.is_finite() {
            return Err(FarFieldError::Time(format!(
                "sample {} has time {time}",
                self.len()
            )));
        }
        if let Some(&last) = self.time.last() {
            if time <= last {
                return Err(FarFieldError::Time(format!(
                    "sample {} at t = {time} s is not after the previous one at t = {last} s",
                    self.len()
                )));
            }
        }
        let s = source_sample(&self.geom, &self.medium, traction, displacement)?;
        self.linearity
            .update(time, traction, self.geom.normals(), self.geom.centroids());
        let w = match &self.last {
            Some((t0, u0)) => {
                let copies = self.geom.rotations().len().max(1) as f64;
                let mut dw = 0.0;
                for (f, a) in self.geom.areas().iter().enumerate() {
                    for d in 0..3 {
                        dw -=
                            a * 0.5 * (traction[f][d] + t0[f][d]) * (displacement[f][d] - u0[f][d]);
                    }
                }
                self.work.last().copied().unwrap_or(0.0) + copies * dw
            }
            None => 0.0,
        };
        self.work.push(w);
        self.last = Some((traction.to_vec(), displacement.to_vec()));
        self.time.push(time);
        self.samples.push(s);
        Ok(s)
    }

    /// The source time function (needs at least two samples).
    pub fn finish(self) -> Result<SourceTimeFunction> {
        if self.len() < 2 {
            return Err(FarFieldError::Time(format!(
                "{} sample(s): a source time function needs at least 2",
                self.len()
            )));
        }
        let peak = self
            .samples
            .iter()
            .map(|s| s.moment_matrix().norm())
            .fold(0.0, f64::max);
        let max_anti = self
            .samples
            .iter()
            .filter(|s| s.moment_matrix().norm() > 0.01 * peak)
            .map(|s| s.antisymmetry_ratio())
            .fold(0.0, f64::max);
        Ok(SourceTimeFunction {
            time: self.time,
            force: self.samples.iter().map(|s| s.force).collect(),
            moment: self.samples.iter().map(|s| s.moment).collect(),
            max_antisymmetry_ratio: max_anti,
            coupling_radius: self.geom.report().mean_radius,
            linearity: self.linearity,
            medium: self.medium,
            free_surface: matches!(
                self.geom.closure(),
                crate::surface::Closure::FreeSurface { .. }
            ),
            surface_work: self.work,
        })
    }
}
