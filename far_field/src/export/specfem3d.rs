//! SPECFEM3D_Cartesian (4.1.1) source files with external source time functions.
//!
//! Layout (docs/specfem.md, "SPECFEM3D_Cartesian", and the manual's
//! CMTSOLUTION / FORCESOLUTION sections): CMTSOLUTION blocks are a `PDE` header line,
//! `event name:`, `time shift:` (s), `half duration:` (s), `latorUTM:` (y, m),
//! `longorUTM:` (x, m), `depth:` (km; the z coordinate in m with
//! USE_SOURCES_RECEIVERS_Z, which these files assume), then
//! `Mrr Mtt Mpp Mrt Mrp Mtp` in dyne cm, and with USE_EXTERNAL_SOURCE_FILE the STF
//! file name as one extra last line. FORCESOLUTION blocks: `FORCE 00n`, `time shift:`,
//! `hdurorf0:`, `latorUTM:`, `longorUTM:`, `depth:`, `source time function:`,
//! `factor force source:` (N), `component dir vect source E:`, `N:`, `Z_UP:`, then the
//! STF file name. STF files: one value per line (`#` comments allowed), sample i at
//! time step i, no time column. STATIONS: `STA NET y x elevation burial` (burial is z in m with
//! USE_SOURCES_RECEIVERS_Z).
//!
//! Choices: SPECFEM gives each block a single time function, and the components of
//! an impact source do not share one, so each non-zero component is its own block
//! with its own STF file (values / peak; the peak goes into the block). A
//! component zero to rounding (peak at most [`super::ZERO_RELATIVE`] of the
//! largest of its kind: forces against forces, moments against moments) gets no
//! block; PAR_FILE_KEYS.txt names it. The CMT
//! values are the moment function itself (step-like), as SPECFEM expects with an
//! external file. A run takes either CMTSOLUTION or FORCESOLUTION
//! (USE_FORCE_POINT_SOURCE); the two runs' seismograms add (the medium is linear).
//! Spherical components in the (x east, y north, z up) frame: r = up, theta = south,
//! phi = east, so Mrr = Mzz, Mtt = Myy, Mpp = Mxx, Mrt = -Myz, Mrp = Mxz, Mtp = -Mxy.

use super::{
    component, component_peaks, create_dir, export_t0, fortran, moment_components,
    rounding_zeros_note, write_file, zero_to_rounding, ExportOptions, MomentChoice,
};
use crate::accumulator::SourceTimeFunction;
use crate::error::Result;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// N m to dyne cm.
pub const NM_TO_DYNE_CM: f64 = 1e7;

fn stf_text(what: &str, unit: &str, peak: f64, o: &ExportOptions, t0: f64, v: &[f64]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# cosim external source time function: {what} / {peak:.6e} {unit}, DT = {:e} s, {} steps",
        o.dt, o.nstep
    );
    let _ = writeln!(
        s,
        "# sample i is time step i; SPECFEM time 0 is cosim time {t0:e} s"
    );
    for n in &o.notes {
        let _ = writeln!(s, "# {n}");
    }
    for x in v {
        let _ = writeln!(s, "{x:.9e}");
    }
    s
}

/// Write CMTSOLUTION, FORCESOLUTION, their STF files, STATIONS (when receivers are
/// given) and PAR_FILE_KEYS.txt into `dir`; returns the files written.
pub fn write(stf: &SourceTimeFunction, o: &ExportOptions, dir: &Path) -> Result<Vec<PathBuf>> {
    o.check(stf)?;
    create_dir(dir)?;
    let t0 = export_t0(stf);
    let mut files = Vec::new();
    let [x, y, z] = o.position;
    // Moment tensor blocks.
    let names = ["Mrr", "Mtt", "Mpp", "Mrt", "Mrp", "Mtp"];
    // (index into xx, yy, zz, xy, xz, yz; sign)
    let map = [
        (2usize, 1.0),
        (1, 1.0),
        (0, 1.0),
        (5, -1.0),
        (4, 1.0),
        (3, -1.0),
    ];
    let (fpeaks, mpeaks) = component_peaks(stf, o.moment);
    let mlargest = mpeaks.iter().cloned().fold(0.0, f64::max);
    let flargest = fpeaks.iter().cloned().fold(0.0, f64::max);
    // Components zero to rounding, not written (exact zeros are not listed).
    let mut skipped = Vec::new();
    let mut cmt = String::new();
    for (k, &(idx, sign)) in map.iter().enumerate() {
        if zero_to_rounding(mpeaks[idx], mlargest) {
            if mpeaks[idx] > 0.0 {
                skipped.push(format!("{} {:.3e} N m", names[k], mpeaks[idx]));
            }
            continue;
        }
        let vals: Vec<f64> = (0..stf.len())
            .map(|i| sign * moment_components(stf, i, o.moment)[idx])
            .collect();
        let (peak, norm) = component(stf, vals, o);
        let file = format!("stf_cmt_{}.txt", names[k]);
        files.push(write_file(
            &dir.join(&file),
            &stf_text(names[k], "N m", peak, o, t0, &norm),
        )?);
        let _ = writeln!(
            cmt,
            "PDE  2000 01 01 00 00 00.00  {y:.4} {x:.4} {z:.4} 0.0 0.0 {}",
            o.event_name
        );
        let _ = writeln!(cmt, "event name:       {}_{}", o.event_name, names[k]);
        let _ = writeln!(cmt, "time shift:       0.0000");
        let _ = writeln!(cmt, "half duration:    0.0000");
        let _ = writeln!(cmt, "latorUTM:         {y:.6}");
        let _ = writeln!(cmt, "longorUTM:        {x:.6}");
        let _ = writeln!(cmt, "depth:            {z:.6}");
        for (j, n) in names.iter().enumerate() {
            let v = if j == k { peak * NM_TO_DYNE_CM } else { 0.0 };
            let _ = writeln!(cmt, "{:<4}{:>22}", format!("{n}:"), format!("{v:.6e}"));
        }
        // The solver opens the file relative to the folder it runs in, and the
        // export folder is meant to become its DATA/ folder.
        let _ = writeln!(cmt, "DATA/{file}");
    }
    if !cmt.is_empty() {
        files.push(write_file(&dir.join("CMTSOLUTION"), &cmt)?);
    }
    // Force blocks.
    let comps = [
        ("E", [1.0, 0.0, 0.0]),
        ("N", [0.0, 1.0, 0.0]),
        ("Z_UP", [0.0, 0.0, 1.0]),
    ];
    let mut fs = String::new();
    let mut nforce = 0;
    for (c, (label, dirv)) in comps.iter().enumerate() {
        if zero_to_rounding(fpeaks[c], flargest) {
            if fpeaks[c] > 0.0 {
                skipped.push(format!("F_{label} {:.3e} N", fpeaks[c]));
            }
            continue;
        }
        let vals: Vec<f64> = stf.force.iter().map(|f| f[c]).collect();
        let (peak, norm) = component(stf, vals, o);
        nforce += 1;
        let file = format!("stf_force_{label}.txt");
        files.push(write_file(
            &dir.join(&file),
            &stf_text(&format!("F_{label}"), "N", peak, o, t0, &norm),
        )?);
        let _ = writeln!(fs, "FORCE  {nforce:03}");
        let _ = writeln!(fs, "time shift:     0.0");
        let _ = writeln!(fs, "hdurorf0:       0.0");
        let _ = writeln!(fs, "latorUTM:       {y:.6}");
        let _ = writeln!(fs, "longorUTM:      {x:.6}");
        let _ = writeln!(fs, "depth:          {z:.6}");
        let _ = writeln!(fs, "source time function:            0");
        let _ = writeln!(fs, "factor force source:             {}", fortran(peak));
        let _ = writeln!(fs, "component dir vect source E:     {}", fortran(dirv[0]));
        let _ = writeln!(fs, "component dir vect source N:     {}", fortran(dirv[1]));
        let _ = writeln!(fs, "component dir vect source Z_UP:  {}", fortran(dirv[2]));
        let _ = writeln!(fs, "DATA/{file}");
    }
    if !fs.is_empty() {
        files.push(write_file(&dir.join("FORCESOLUTION"), &fs)?);
    }
    if !o.stations.is_empty() {
        let mut st = String::new();
        for s in &o.stations {
            let [sx, sy, sz] = s.position;
            // With USE_SOURCES_RECEIVERS_Z the last column is the z coordinate, m.
            let _ = writeln!(
                st,
                "{} {} {:.6} {:.6} 0.0 {:.6}",
                s.name, s.network, sy, sx, sz
            );
        }
        files.push(write_file(&dir.join("STATIONS"), &st)?);
    }
    let ncmt = cmt.matches("PDE ").count();
    let choice = match o.moment {
        MomentChoice::Full => "the full moment tensor",
        MomentChoice::Surface => {
            "the effective surface source (M_xx - k M_zz, M_yy - k M_zz, M_xy)"
        }
    };
    let mut note = format!(
        "Par_file keys for these sources (SPECFEM3D_Cartesian 4.1.1):\n\
         USE_EXTERNAL_SOURCE_FILE        = .true.\n\
         USE_SOURCES_RECEIVERS_Z         = .true.   # depth: lines are z in m\n\
         SUPPRESS_UTM_PROJECTION         = .true.   # latorUTM/longorUTM are y/x in m\n\
         DT                              = {dt:e}\n\
         NSTEP                           = {nstep}   # each STF file has exactly this many samples\n\
         USE_FORCE_POINT_SOURCE          = .false.  # CMTSOLUTION run ({ncmt} block(s), {choice})\n\
         USE_FORCE_POINT_SOURCE          = .true.   # FORCESOLUTION run ({nforce} block(s))\n\
         Run once with each and add the seismograms: the medium is linear.\n\
         The STF files hold the moment (not the moment rate) and the force, normalised by the\n\
         value in each block; time shift and half duration are ignored with external files.\n\
         SPECFEM time 0 is cosim time {t0:e} s. SPECFEM exits 0 even after an input error:\n\
         scan its output for 'Error'.\n",
        dt = o.dt,
        nstep = o.nstep,
    );
    note.push_str(&rounding_zeros_note(&skipped));
    note.push('\n');
    files.push(write_file(&dir.join("PAR_FILE_KEYS.txt"), &note)?);
    Ok(files)
}
