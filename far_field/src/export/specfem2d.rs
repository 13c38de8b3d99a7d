//! SPECFEM2D (8.1.0) SOURCE file with external time functions.
//!
//! Layout (docs/specfem.md, "SPECFEM2D"; read by position): 16 `key = value`
//! lines per source in the order `source_surf`, `xs`, `zs`, `source_type` (1 force,
//! 2 moment tensor), `time_function_type` (8: external file), `name_of_source_file`,
//! `burst_band_width`, `f0`, `tshift`, `anglesource` (degrees; the force is
//! STF * (sin a, -cos a)), `Mxx`, `Mzz`, `Mxz` (N m), `factor`, `vx`, `vz`. The
//! external file has two columns `t value`, one line per time step, no header; the
//! time column is ignored and sample i acts at (i - 1) DT - t0, t0 = 1.2 / f0.
//!
//! Choice: the run is axisymmetric (`AXISYM = .true.`, the axis x = 0 the
//! vertical through the impact point), and the SOURCE carries the vertical
//! force F_z alone, on the axis. A vertical point force on the axis of an
//! axisymmetric model is physically the 3-D point force, so its traces are
//! the 3-D ones at every range. SPECFEM2D's axisymmetric solver takes a
//! force per radian: its mass and stiffness are integrated over `r dr dz`
//! without the factor 2 pi of the revolution (the GLJ weights of the axis
//! elements carry `r`), and the source is added to that system as given. A
//! 3-D point force F is therefore written as `factor` = F / (2 pi)
//! ([`AXISYM_FORCE_PER_RADIAN`]). Measured with SPECFEM2D 8.1.0 on the quick
//! example's force: with `factor` = F the traces came out 6.1-6.4 times the
//! 3-D ones; with F / (2 pi) the vertical displacement matches Lamb's
//! problem for the same force (specfem/reference/README.md). What is not
//! exported, and why:
//! - The plane-strain (P-SV) alternative is a line source, per unit length
//!   along y. A 3-D point source has no line-source equivalent: the 2-D
//!   field spreads as `1 / sqrt(r)` with a `sqrt(omega)`-dependent phase,
//!   the 3-D one as `1 / r`, so any fixed conversion of N m to N m / m holds
//!   at one range and one frequency only. Writing the 3-D values into a
//!   P-SV SOURCE (as an earlier version did) gives traces wrong in amplitude,
//!   spectrum and decay. Such an export is refused; use SPECFEM3D
//!   (`--to specfem3d`) for the moment tensor.
//! - SPECFEM2D 8.1.0 accepts only force sources in an AXISYM run, so the
//!   moment tensor (and a horizontal force, which is not axisymmetric) is
//!   left out; `PAR_FILE_KEYS.txt` lists what was dropped with its peak,
//!   and apart from it the components zero to rounding (peak at most
//!   [`super::ZERO_RELATIVE`] of the largest of their kind), which are no source.
//!
//! The external file holds F_z / peak (`factor` = peak / (2 pi), anglesource 180: up).
//! f0 = 1.2 / (10 DT) makes t0 = 10 DT.

use super::{
    component, component_peaks, create_dir, export_t0, rounding_zeros_note, write_file,
    zero_to_rounding, ExportOptions,
};
use crate::accumulator::SourceTimeFunction;
use crate::error::{FarFieldError, Result};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// `factor` per newton of 3-D point force: SPECFEM2D's AXISYM solver takes a
/// force per radian of the revolution (module docs), so F / (2 pi).
pub const AXISYM_FORCE_PER_RADIAN: f64 = 1.0 / (2.0 * std::f64::consts::PI);

/// Write SOURCE, its time-function files, STATIONS (when receivers are given) and
/// PAR_FILE_KEYS.txt into `dir`; returns the files written.
pub fn write(stf: &SourceTimeFunction, o: &ExportOptions, dir: &Path) -> Result<Vec<PathBuf>> {
    o.check(stf)?;
    let [xs, ys, zs] = o.position;
    if xs != 0.0 || ys != 0.0 {
        return Err(FarFieldError::Parameter(format!(
            "SPECFEM2D export: the source at ({xs}, {ys}, {zs}) m is off the axis; the axisymmetric run needs it at x = y = 0 (a plane-strain line source is not an equivalent of a 3-D point source: use --to specfem3d)"
        )));
    }
    create_dir(dir)?;
    let t0 = export_t0(stf);
    let f0 = 1.2 / (10.0 * o.dt);
    let mut files = Vec::new();
    let fz: Vec<f64> = stf.force.iter().map(|f| f[2]).collect();
    let (peak, norm) = component(stf, fz, o);
    // What an AXISYM run leaves out, and (apart) what is zero to rounding and
    // so no source at all (super::ZERO_RELATIVE; exact zeros are not listed).
    let (fpeaks, mpeaks) = component_peaks(stf, o.moment);
    let flargest = fpeaks.iter().cloned().fold(0.0, f64::max);
    let mlargest = mpeaks.iter().cloned().fold(0.0, f64::max);
    let mut dropped = Vec::new();
    let mut rounding = Vec::new();
    for (label, idx) in [
        ("Mxx", 0usize),
        ("Myy", 1),
        ("Mzz", 2),
        ("Mxy", 3),
        ("Mxz", 4),
        ("Myz", 5),
    ] {
        let p = mpeaks[idx];
        if !zero_to_rounding(p, mlargest) {
            dropped.push(format!("{label} {p:.3e} N m"));
        } else if p > 0.0 {
            rounding.push(format!("{label} {p:.3e} N m"));
        }
    }
    for (label, c) in [("Fx", 0usize), ("Fy", 1), ("Fz", 2)] {
        let p = fpeaks[c];
        if !zero_to_rounding(p, flargest) {
            if c != 2 {
                dropped.push(format!("{label} {p:.3e} N"));
            }
        } else if p > 0.0 {
            rounding.push(format!("{label} {p:.3e} N"));
        }
    }
    if zero_to_rounding(peak, flargest) {
        return Err(FarFieldError::Parameter(
            "SPECFEM2D export: the source has no vertical force (zero, or zero to rounding), the only source an axisymmetric SPECFEM2D run takes; use --to specfem3d for its moment tensor".into(),
        ));
    }
    let file = "stf_Fz.txt";
    let mut t = String::new();
    for (i, v) in norm.iter().enumerate() {
        let _ = writeln!(t, "{:.9e} {v:.9e}", t0 + i as f64 * o.dt);
    }
    files.push(write_file(&dir.join(file), &t)?);
    let mut src = String::new();
    let _ = writeln!(src, "source_surf                     = .false.");
    let _ = writeln!(src, "xs                              = {:.6}", 0.0);
    let _ = writeln!(src, "zs                              = {zs:.6}");
    let _ = writeln!(src, "source_type                     = 1");
    let _ = writeln!(src, "time_function_type              = 8");
    // Relative to the run folder; the export folder is meant to be DATA/.
    let _ = writeln!(src, "name_of_source_file             = ./DATA/{file}");
    let _ = writeln!(src, "burst_band_width                = 0.0");
    let _ = writeln!(src, "f0                              = {f0:.6e}");
    let _ = writeln!(src, "tshift                          = 0.0");
    let _ = writeln!(src, "anglesource                     = 180.0");
    let _ = writeln!(src, "Mxx                             = 0.000000e0");
    let _ = writeln!(src, "Mzz                             = 0.000000e0");
    let _ = writeln!(src, "Mxz                             = 0.000000e0");
    let _ = writeln!(
        src,
        "factor                          = {:.6e}",
        peak * AXISYM_FORCE_PER_RADIAN
    );
    let _ = writeln!(src, "vx                              = 0.0");
    let _ = writeln!(src, "vz                              = 0.0");
    files.push(write_file(&dir.join("SOURCE"), &src)?);
    if !o.stations.is_empty() {
        let mut st = String::new();
        for s in &o.stations {
            // name net r z elevation burial, r the distance from the axis; no
            // comment lines (they crash the solver).
            let _ = writeln!(
                st,
                "{} {} {:.6} {:.6} 0.0 0.0",
                s.name,
                s.network,
                s.position[0].hypot(s.position[1]),
                s.position[2]
            );
        }
        files.push(write_file(&dir.join("STATIONS"), &st)?);
    }
    let mut note = format!(
        "Par_file keys for this SOURCE (SPECFEM2D 8.1.0):\n\
         NSOURCES                        = 1\n\
         DT                              = {dt:e}   # the file is at this DT; it is never checked\n\
         NSTEP                           = {nstep}   # the file has this many lines (fewer stops the run)\n\
         USE_TRICK_FOR_BETTER_PRESSURE   = .false.\n\
         P_SV                            = .true.\n\
         AXISYM                          = .true.   # x = 0 is the axis through the impact point\n\
         xmin                            = 0.0      # the mesh starts on the axis\n\
         absorbleft                      = .false.  # the axis is no boundary\n\
         USER_T0                         = 0.0d0    # a positive USER_T0 below t0 stops the run\n\
         NOISE_TOMOGRAPHY                = 0\n\
         ADD_PERIODIC_CONDITIONS         = .false.\n\
         Absorbing boundaries at the far radius and the bottom: PML (PML_BOUNDARY_CONDITIONS\n\
         = .true.) with STACEY_ABSORBING_CONDITIONS = .false., as specfem/specfem2d/Par_file.template.\n\
         Sample i acts at (i-1)*DT - t0 with t0 = 1.2/f0 = {t0s:e} s (plus the source's tshift,\n\
         0 here); sample 1 is cosim time {t0:e} s. The file holds F_z / its peak (N); `factor` is the\n\
         peak / (2 pi): the AXISYM solver takes a force per radian (its system is integrated\n\
         over r dr dz without 2 pi), so this stands for the 3-D point force F_z. Left out (an AXISYM\n\
         run takes force sources only; a plane-strain line source is no equivalent of a 3-D\n\
         point source): {dropped}. Use SPECFEM3D for them.\n\
         SPECFEM may exit 0 after input errors: check OUTPUT_FILES/error_message000000.txt and\n\
         the output for 'Error'.\n",
        dt = o.dt,
        nstep = o.nstep,
        t0s = 1.2 / f0,
        dropped = if dropped.is_empty() {
            "nothing".to_string()
        } else {
            dropped.join(", ")
        },
    );
    note.push_str(&rounding_zeros_note(&rounding));
    note.push('\n');
    for n in &o.notes {
        note.push_str(n);
        note.push('\n');
    }
    files.push(write_file(&dir.join("PAR_FILE_KEYS.txt"), &note)?);
    Ok(files)
}
