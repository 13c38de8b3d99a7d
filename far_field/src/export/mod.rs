//! Exporters of the equivalent source for other tools: SPECFEM3D_Cartesian,
//! SPECFEM2D, CSV and JSON. The layouts follow how the solvers read their files
//! (docs/specfem.md, checked against the solvers' source code), not only
//! their manuals.
//!
//! Frame: x east, y north, z up (the run's frame), source at the origin unless
//! [`ExportOptions::position`] says otherwise. Which moment tensor is carried is a
//! choice ([`MomentChoice`]): the full tensor (for a propagator with the source at
//! depth 0 or a small depth) or the effective surface source of docs/physics.md
//! section 5 (M_xx - k M_zz, M_yy - k M_zz, M_xy, the rest zero), which radiates the
//! same from the free surface. For a source from a half-space coupling surface the
//! default is the effective surface source: the full tensor's M_zz, M_xz, M_yz hold
//! the closing disk's share, which depends on the coupling radius and radiates only
//! because a propagator puts the source a little below the surface; the effective
//! source gives the same far field at depth 0 or a small depth.

pub mod specfem2d;
pub mod specfem3d;
pub mod table;

use crate::accumulator::SourceTimeFunction;
use crate::error::{FarFieldError, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which moment tensor an export carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MomentChoice {
    /// The full symmetric tensor.
    Full,
    /// The effective surface source (M_xx - k M_zz, M_yy - k M_zz, M_xy).
    Surface,
}

/// A receiver for a STATIONS file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Station {
    /// Station name (no spaces).
    pub name: String,
    /// Network code (no spaces).
    pub network: String,
    /// Position x (east), y (north), z (up), m.
    pub position: [f64; 3],
}

/// Options shared by the exporters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExportOptions {
    /// Propagator time step DT, s (the external STF files are written at this DT).
    pub dt: f64,
    /// Number of time steps NSTEP (lines of each STF file); at least the source duration.
    pub nstep: usize,
    /// Source position (x east, y north, z up), m.
    pub position: [f64; 3],
    /// Which moment tensor.
    pub moment: MomentChoice,
    /// Receivers (a STATIONS file is written when not empty).
    pub stations: Vec<Station>,
    /// Event name.
    pub event_name: String,
    /// Lines every file that has room for comments carries (the valid
    /// band; a note when an invalid source was taken on anyway).
    pub notes: Vec<String>,
}

impl ExportOptions {
    /// Defaults for a source: DT = the source's sample interval, NSTEP covering it,
    /// the effective surface source for a free-surface (half-space) source and the
    /// full tensor otherwise.
    pub fn for_source(stf: &SourceTimeFunction) -> Self {
        Self {
            dt: stf.dt(),
            nstep: stf.len(),
            position: [0.0; 3],
            moment: if stf.free_surface {
                MomentChoice::Surface
            } else {
                MomentChoice::Full
            },
            stations: Vec::new(),
            event_name: "cosim_impact".into(),
            notes: Vec::new(),
        }
    }

    pub(crate) fn check(&self, stf: &SourceTimeFunction) -> Result<()> {
        if self.dt.is_nan() || self.dt <= 0.0 || !self.dt.is_finite() {
            return Err(FarFieldError::Parameter(format!(
                "export DT = {} s: must be positive",
                self.dt
            )));
        }
        if self.nstep < 2 {
            return Err(FarFieldError::Parameter(format!(
                "export NSTEP = {}: must be at least 2",
                self.nstep
            )));
        }
        if stf.len() < 2 {
            return Err(FarFieldError::Time(
                "the source has fewer than 2 samples".into(),
            ));
        }
        for s in &self.stations {
            if s.name.is_empty()
                || s.name.contains(char::is_whitespace)
                || s.network.contains(char::is_whitespace)
            {
                return Err(FarFieldError::Parameter(format!(
                    "station name {:?} / network {:?}: must be non-empty without spaces",
                    s.name, s.network
                )));
            }
        }
        Ok(())
    }
}

/// The moment of sample i as carried by the export, N m, order xx, yy, zz, xy, xz, yz.
pub fn moment_components(stf: &SourceTimeFunction, i: usize, choice: MomentChoice) -> [f64; 6] {
    let m = stf.moment6(i);
    match choice {
        MomentChoice::Full => m,
        MomentChoice::Surface => {
            let s = stf.surface_source(i);
            [s.mxx, s.myy, 0.0, s.mxy, 0.0, 0.0]
        }
    }
}

/// The time axis of an export: sample i at `t0 + i dt`, with t0 the source's first time.
pub(crate) fn export_t0(stf: &SourceTimeFunction) -> f64 {
    stf.time[0]
}

/// A component history resampled to the export's DT and NSTEP, with its peak
/// magnitude (the scale written into the source file; the STF file holds values/peak).
pub(crate) fn component(
    stf: &SourceTimeFunction,
    values: Vec<f64>,
    o: &ExportOptions,
) -> (f64, Vec<f64>) {
    let r = crate::resample::resample(&stf.time, &values, export_t0(stf), o.dt, o.nstep);
    let peak = values.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let norm = if peak > 0.0 {
        r.iter().map(|v| v / peak).collect()
    } else {
        r
    };
    (peak, norm)
}

pub(crate) fn write_file(path: &Path, text: &str) -> Result<PathBuf> {
    std::fs::write(path, text).map_err(|e| FarFieldError::Io {
        path: path.display().to_string(),
        source: e,
    })?;
    Ok(path.to_path_buf())
}

pub(crate) fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| FarFieldError::Io {
        path: dir.display().to_string(),
        source: e,
    })
}

/// Fortran-style exponent format with `d` (e.g. `1.234500d+03`), as SPECFEM's examples write reals.
pub(crate) fn fortran(v: f64) -> String {
    let s = format!("{v:.6e}");
    let (m, e) = s.split_once('e').unwrap();
    let e: i32 = e.parse().unwrap();
    format!("{m}d{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}
