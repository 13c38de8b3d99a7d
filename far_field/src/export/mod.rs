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

/// A component whose peak is at most this fraction of the largest peak of its
/// kind (a force component against the largest force component, a moment
/// component against the largest moment component) is zero to rounding: it is
/// not written (no block, no time-function file) and the export's notes name it.
///
/// Why 1e-9: a component that vanishes by symmetry comes out of the summed
/// surface integrals at f64 round-off, ~1e-16 relative per term, growing at most
/// with the number of faces summed: the runs' M_xy, M_yz, F_x, F_y peak at
/// ~1e-14 against ~1e2 for the others, 1e-16 of their kind. A physical
/// component 1e-9 of the largest radiates 180 dB below it, far below the
/// source's own accuracy. So 1e-9 is far above round-off and far below anything
/// physical. The same value is `ZERO_RELATIVE` in python/cosim/specfem_common.py.
pub const ZERO_RELATIVE: f64 = 1e-9;

/// Whether a component of peak `peak` is zero to rounding among components of
/// its kind whose largest peak is `largest` ([`ZERO_RELATIVE`]); an exact zero
/// always is.
pub fn zero_to_rounding(peak: f64, largest: f64) -> bool {
    peak <= ZERO_RELATIVE * largest
}

/// Peak magnitudes of the force (x, y, z; N) and of the carried moment (xx, yy,
/// zz, xy, xz, yz; N m) over the source samples.
pub fn component_peaks(stf: &SourceTimeFunction, choice: MomentChoice) -> ([f64; 3], [f64; 6]) {
    let mut f = [0.0f64; 3];
    let mut m = [0.0f64; 6];
    for i in 0..stf.len() {
        for (c, v) in stf.force[i].iter().enumerate() {
            f[c] = f[c].max(v.abs());
        }
        for (c, v) in moment_components(stf, i, choice).iter().enumerate() {
            m[c] = m[c].max(v.abs());
        }
    }
    (f, m)
}

/// The components that are zero to rounding but not exactly zero, as
/// `"label peak unit"` (labels F_x F_y F_z, M_xx M_yy M_zz M_xy M_xz M_yz); empty
/// when there are none.
pub fn rounding_zeros(stf: &SourceTimeFunction, choice: MomentChoice) -> Vec<String> {
    let (f, m) = component_peaks(stf, choice);
    let fmax = f.iter().cloned().fold(0.0, f64::max);
    let mmax = m.iter().cloned().fold(0.0, f64::max);
    let mut out = Vec::new();
    for (l, p) in ["F_x", "F_y", "F_z"].iter().zip(f) {
        if p > 0.0 && zero_to_rounding(p, fmax) {
            out.push(format!("{l} {p:.3e} N"));
        }
    }
    for (l, p) in ["M_xx", "M_yy", "M_zz", "M_xy", "M_xz", "M_yz"]
        .iter()
        .zip(m)
    {
        if p > 0.0 && zero_to_rounding(p, mmax) {
            out.push(format!("{l} {p:.3e} N m"));
        }
    }
    out
}

/// The note line on components zero to rounding (`list` as from [`rounding_zeros`]
/// or a writer's own labels).
pub fn rounding_zeros_note(list: &[String]) -> String {
    format!(
        "Components zero to rounding (peak <= {ZERO_RELATIVE:e} x the largest of their kind), not written: {}",
        if list.is_empty() {
            "none".to_string()
        } else {
            list.join(", ")
        }
    )
}

/// What the caller asks of an export's time axis (`cosim export --dt --nstep
/// --duration --fmax`); `None` takes the default of [`plan_record`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RecordRequest {
    /// DT, s.
    pub dt: Option<f64>,
    /// NSTEP (exclusive with `duration`).
    pub nstep: Option<usize>,
    /// Record length, s (exclusive with `nstep`).
    pub duration: Option<f64>,
    /// Highest frequency the propagator must carry, Hz.
    pub fmax: Option<f64>,
}

/// The time axis of an export and what set it.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordPlan {
    /// DT, s.
    pub dt: f64,
    /// NSTEP.
    pub nstep: usize,
    /// Record length (NSTEP - 1) DT, s.
    pub record_s: f64,
    /// What sets DT.
    pub dt_set_by: String,
    /// What sets the record length.
    pub set_by: String,
    /// The highest frequency carried: min(fmax, 0.4 / DT) (0.4 / DT: the
    /// resampler's anti-alias cutoff, 0.8 of the Nyquist frequency), Hz.
    pub fmax_resolved: f64,
}

impl RecordPlan {
    /// One line for the user (`cosim export` prints it on stderr).
    pub fn line(&self) -> String {
        format!(
            "DT = {:e} s ({}), NSTEP = {}, record {} s, set by {}; highest frequency carried {} Hz (min of fmax and 0.4/DT)",
            self.dt,
            self.dt_set_by,
            self.nstep,
            sig4(self.record_s),
            self.set_by,
            sig4(self.fmax_resolved)
        )
    }
}

/// `v` with 4 significant digits, trailing zeros dropped (`0.00727`, `2000`).
fn sig4(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The default record lasts the source duration plus this many times the S
/// travel time to the farthest receiver, so that the S wave has passed it.
pub const S_PASS_FACTOR: f64 = 1.5;

/// DT for a highest frequency `fmax`: 1 / (10 fmax) rounded down to 2
/// significant digits (10 steps a period of fmax; the resampler's anti-alias
/// cutoff, 0.4 / DT, is then 4 fmax).
pub fn dt_for_fmax(fmax: f64) -> f64 {
    let raw = 1.0 / (10.0 * fmax);
    let scale = 10f64.powi(raw.log10().floor() as i32 - 1);
    let m = (raw / scale * (1.0 + 1e-12)).floor();
    format!("{:.1e}", m * scale).parse().unwrap_or(raw)
}

/// DT and NSTEP of an export (`cosim export`'s defaults):
///
/// * DT: `req.dt`; else with `req.fmax` [`dt_for_fmax`], but never finer than
///   the source's own step (finer samples would carry nothing the source has);
///   else the source's own step.
/// * Record length: `req.nstep` steps or `req.duration`; else, with stations,
///   the source duration plus [`S_PASS_FACTOR`] x (the farthest receiver's
///   distance from `position`) / `s_speed` (needed then: an error without it);
///   else the source duration.
/// * NSTEP = the record length / DT rounded up, plus 1 (at least 2).
pub fn plan_record(
    stf: &SourceTimeFunction,
    req: &RecordRequest,
    position: [f64; 3],
    stations: &[Station],
    s_speed: Option<f64>,
) -> Result<RecordPlan> {
    if stf.len() < 2 {
        return Err(FarFieldError::Time(
            "the source has fewer than 2 samples".into(),
        ));
    }
    if req.nstep.is_some() && req.duration.is_some() {
        return Err(FarFieldError::Parameter(
            "--duration and --nstep both given: give one of them (NSTEP = duration / DT + 1)"
                .into(),
        ));
    }
    let positive = |what: &str, v: Option<f64>| -> Result<()> {
        match v {
            Some(x) if !(x.is_finite() && x > 0.0) => Err(FarFieldError::Parameter(format!(
                "{what} = {x}: must be positive"
            ))),
            _ => Ok(()),
        }
    };
    positive("--dt", req.dt)?;
    positive("--duration", req.duration)?;
    positive("--fmax", req.fmax)?;
    let src_dt = stf.dt();
    let src_duration = stf.time[stf.len() - 1] - stf.time[0];
    let (dt, dt_set_by) = match (req.dt, req.fmax) {
        (Some(dt), _) => (dt, "--dt".to_string()),
        (None, Some(f)) => {
            let d = dt_for_fmax(f);
            if d > src_dt {
                (d, format!("1/(10 fmax) for --fmax {f} Hz, 2 digits"))
            } else {
                (
                    src_dt,
                    format!(
                        "the source's own step: 1/(10 fmax) = {d:e} s for --fmax {f} Hz is finer (give --dt for a finer step)"
                    ),
                )
            }
        }
        (None, None) => (src_dt, "the source's own step".to_string()),
    };
    let steps = |len: f64| ((len / dt - 1e-9).ceil().max(0.0) as usize + 1).max(2);
    let cut = |len: f64| {
        if len < src_duration * (1.0 - 1e-9) {
            format!(
                " (shorter than the source's {} s: the source is cut)",
                sig4(src_duration)
            )
        } else {
            String::new()
        }
    };
    let (nstep, set_by) = if let Some(n) = req.nstep {
        let n = n.max(2);
        (n, format!("--nstep{}", cut((n - 1) as f64 * dt)))
    } else if let Some(d) = req.duration {
        (steps(d), format!("--duration {d} s{}", cut(d)))
    } else if let Some((far, dist)) = stations
        .iter()
        .map(|s| {
            let d: f64 = (0..3)
                .map(|k| (s.position[k] - position[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            (s, d)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
    {
        let vs = match s_speed {
            Some(v) if v.is_finite() && v > 0.0 => v,
            _ => {
                return Err(FarFieldError::Parameter(
                    "the default record length with stations needs the S speed of the medium: give --duration or --nstep".into(),
                ))
            }
        };
        let len = src_duration + S_PASS_FACTOR * dist / vs;
        (
            steps(len),
            format!(
                "the S wave past the farthest receiver {} at {} m (source duration {} s + {S_PASS_FACTOR} x {} m / {} m/s)",
                far.name,
                sig4(dist),
                sig4(src_duration),
                sig4(dist),
                sig4(vs)
            ),
        )
    } else {
        (
            steps(src_duration),
            "the source duration (no receivers given)".to_string(),
        )
    };
    let fmax_resolved = req.fmax.unwrap_or(f64::INFINITY).min(0.4 / dt);
    Ok(RecordPlan {
        dt,
        nstep,
        record_s: (nstep - 1) as f64 * dt,
        dt_set_by,
        set_by,
        fmax_resolved,
    })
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
