//! The `/source` group of a run file (layout in `docs/far_field.md`): writing
//! a source with its summary, checks and band, reading it back, and the
//! refusal of a source that failed its checks, for the far stage and the
//! commands that hand a source to other tools (`cosim export`, `cosim
//! scale`).

use anyhow::{bail, Context, Result};
use far_field::invariance::Invariance;
use far_field::{summarize, Medium, SourceSummary, SourceTimeFunction, SourceValidity, ValidBand};
use hdf5::types::VarLenUnicode;
use std::path::{Path, PathBuf};

/// What the checks said of a source, written with it (`/source` attributes
/// `valid`, `validity`, `band_low_hz`, `band_high_hz`, `band_settled`,
/// `allowed_invalid`).
pub(crate) struct SourceStatus {
    /// The checks (`far_field::validity`).
    pub validity: SourceValidity,
    /// The band in which the point source holds.
    pub band: ValidBand,
    /// `Some(why)` when an invalid source was taken on with
    /// `--allow-invalid-source` (recorded in every file written).
    pub allowed_invalid: Option<String>,
}

/// Refuse an invalid source (`/source` attribute `valid` = 0, or no validity
/// record at all) unless `allow`; with `allow`, the line to record in every
/// file written. `what` names the command for the message.
pub(crate) fn require_valid(
    g: &hdf5::Group,
    run: &Path,
    what: &str,
    allow: bool,
) -> Result<Option<String>> {
    let valid = g
        .attr("valid")
        .ok()
        .and_then(|a| a.read_scalar::<i32>().ok());
    let why = match valid {
        Some(1) => return Ok(None),
        Some(_) => read_validity(g)
            .map(|v| v.failures().join("; "))
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "the source is marked not valid".into()),
        None => "the source carries no validity record (written before the checks existed): replay the far stage, `cosim run --stage far --replay RUN/run.h5 --out RUN`".into(),
    };
    if allow {
        let line =
            format!("INVALID SOURCE taken on with --allow-invalid-source by `cosim {what}`: {why}");
        eprintln!("warning: {line}");
        Ok(Some(line))
    } else {
        bail!(
            "{}: /source is not valid by its own checks, so `cosim {what}` refuses it: {why}. Fix the run (coupling surfaces in the linear region, record long enough for the band), or give --allow-invalid-source to take it anyway (recorded in every file written)",
            run.display()
        )
    }
}

/// The checks a `/source` group records (`validity_json`), if it has them.
pub(crate) fn read_validity(g: &hdf5::Group) -> Option<SourceValidity> {
    let v: VarLenUnicode = g.attr("validity_json").ok()?.read_scalar().ok()?;
    serde_json::from_str(v.as_str()).ok()
}

pub(crate) fn attr_f64(g: &hdf5::Group, name: &str) -> Result<f64> {
    g.attr(name)
        .with_context(|| format!("missing attribute {name}"))?
        .read_scalar::<f64>()
        .with_context(|| format!("attribute {name} must be a number"))
}

pub(crate) fn dataset(
    g: &hdf5::Group,
    name: &str,
    shape: &[Option<usize>],
) -> Result<(Vec<f64>, Vec<usize>)> {
    let d = g
        .dataset(name)
        .with_context(|| format!("missing dataset {name}"))?;
    let s = d.shape();
    let ok = s.len() == shape.len() && s.iter().zip(shape).all(|(a, b)| b.is_none_or(|b| *a == b));
    if !ok {
        bail!("dataset {name} has shape {s:?}, expected {shape:?} (None = any)");
    }
    Ok((
        d.read_raw::<f64>()
            .with_context(|| format!("dataset {name} must be f64"))?,
        s,
    ))
}

pub(crate) fn triples(v: &[f64]) -> Vec<[f64; 3]> {
    v.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()
}

fn put_f64(g: &hdf5::Location, name: &str, v: f64) -> Result<()> {
    g.new_attr::<f64>()
        .shape(())
        .create(name)?
        .write_scalar(&v)?;
    Ok(())
}

fn put_vec(g: &hdf5::Location, name: &str, v: &[f64]) -> Result<()> {
    g.new_attr::<f64>()
        .shape([v.len()])
        .create(name)?
        .write_raw(v)?;
    Ok(())
}

fn put_str(g: &hdf5::Location, name: &str, v: &str) -> Result<()> {
    let s: VarLenUnicode = v
        .parse()
        .map_err(|e| anyhow::anyhow!("attribute {name}: {e:?}"))?;
    g.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)?
        .write_scalar(&s)?;
    Ok(())
}

fn write_series(g: &hdf5::Group, stf: &SourceTimeFunction) -> Result<()> {
    let n = stf.len();
    g.new_dataset::<f64>()
        .shape([n])
        .create("time")?
        .write_raw(&stf.time)?;
    let f: Vec<f64> = stf.force.iter().flatten().copied().collect();
    g.new_dataset::<f64>()
        .shape([n, 3])
        .create("force")?
        .write_raw(&f)?;
    let m: Vec<f64> = stf.moment.iter().flatten().flatten().copied().collect();
    g.new_dataset::<f64>()
        .shape([n, 3, 3])
        .create("moment")?
        .write_raw(&m)?;
    let s: Vec<f64> = (0..n)
        .flat_map(|i| {
            let s = stf.surface_source(i);
            [s.mxx, s.myy, s.mxy]
        })
        .collect();
    g.new_dataset::<f64>()
        .shape([n, 3])
        .create("surface_moment")?
        .write_raw(&s)?;
    put_str(g, "units", "time s, force N, moment N m; frame x east, y north, z up; surface_moment = (Mxx - k Mzz, Myy - k Mzz, Mxy), k = lambda/(lambda + 2 mu); with free_surface = 1 the surface moment is the one that radiates and is independent of the coupling radius, and seismic_moment etc. are computed from it")?;
    put_f64(g, "coupling_radius", stf.coupling_radius)?;
    put_f64(g, "lambda", stf.medium.lambda)?;
    put_f64(g, "mu", stf.medium.mu)?;
    put_f64(g, "rho", stf.medium.rho)?;
    put_f64(g, "max_antisymmetry_ratio", stf.max_antisymmetry_ratio)?;
    g.new_attr::<i32>()
        .shape(())
        .create("free_surface")?
        .write_scalar(&(stf.free_surface as i32))?;
    put_f64(g, "peak_pressure", stf.linearity.peak_pressure)?;
    put_f64(g, "peak_shear", stf.linearity.peak_shear)?;
    Ok(())
}

/// Write `/source` (and, with `surfaces`, per-surface results) into `run`, creating it
/// through a temporary file when new, replacing `/source` when it exists.
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_source_file(
    run: &Path,
    replay: &Path,
    stf: &SourceTimeFunction,
    summary: &SourceSummary,
    surfaces: Option<(&[(String, SourceTimeFunction)], &Invariance)>,
    chosen: &str,
    incomplete: bool,
    warnings: &[String],
    status: &SourceStatus,
) -> Result<()> {
    let (target, tmp): (PathBuf, bool) = if run.exists() {
        (run.to_path_buf(), false)
    } else {
        (run.with_extension("h5.partial"), true)
    };
    let f = if tmp {
        hdf5::File::create(&target)
    } else {
        hdf5::File::open_rw(&target)
    }
    .with_context(|| format!("cannot write {}", target.display()))?;
    if f.member_names()?.iter().any(|n| n == "source") {
        f.unlink("source")?;
    }
    let g = f.create_group("source")?;
    write_series(&g, stf)?;
    put_f64(&g, "seismic_moment", summary.seismic_moment)?;
    put_f64(&g, "peak_scalar_moment", summary.peak_scalar_moment)?;
    put_f64(
        &g,
        "corner_frequency",
        summary.brune.map_or(f64::NAN, |b| b.corner_frequency),
    )?;
    put_f64(
        &g,
        "corner_frequency_sigma",
        summary.brune.map_or(f64::NAN, |b| b.corner_frequency_sigma),
    )?;
    put_f64(
        &g,
        "seismic_efficiency",
        summary.seismic_efficiency.unwrap_or(f64::NAN),
    )?;
    put_f64(&g, "radiated_energy", summary.budget.radiated_energy)?;
    put_f64(
        &g,
        "surface_energy",
        summary.budget.surface_energy.unwrap_or(f64::NAN),
    )?;
    put_f64(
        &g,
        "momentum_ratio",
        summary.momentum_ratio.unwrap_or(f64::NAN),
    )?;
    put_vec(&g, "impulse", &summary.budget.impulse)?;
    put_f64(
        &g,
        "impactor_mass",
        summary.impactor.map_or(f64::NAN, |i| i.mass),
    )?;
    put_f64(
        &g,
        "impactor_velocity",
        summary.impactor.map_or(f64::NAN, |i| i.velocity),
    )?;
    put_f64(&g, "iso_fraction", summary.decomposition.iso_fraction)?;
    put_f64(&g, "clvd_fraction", summary.decomposition.clvd_fraction)?;
    put_f64(&g, "dc_fraction", summary.decomposition.dc_fraction)?;
    put_str(&g, "coupling_surface", chosen)?;
    put_str(&g, "replayed_from", &replay.display().to_string())?;
    put_str(&g, "warnings", &warnings.join("\n"))?;
    put_str(&g, "summary_json", &serde_json::to_string(summary)?)?;
    g.new_attr::<i32>()
        .shape(())
        .create("valid")?
        .write_scalar(&(status.validity.valid() as i32))?;
    put_str(&g, "validity", &status.validity.describe())?;
    put_str(
        &g,
        "validity_json",
        &serde_json::to_string(&status.validity)?,
    )?;
    put_f64(
        &g,
        "horizontal_over_vertical",
        summary.horizontal_over_vertical,
    )?;
    put_f64(&g, "band_low_hz", status.band.low_hz)?;
    put_f64(&g, "band_high_hz", status.band.high_hz)?;
    g.new_attr::<i32>()
        .shape(())
        .create("band_settled")?
        .write_scalar(&(status.band.settled as i32))?;
    put_str(&g, "band", &status.band.describe())?;
    if let Some(a) = &status.allowed_invalid {
        put_str(&g, "allowed_invalid", a)?;
    }
    if let Some((all, inv)) = surfaces {
        put_vec(&g, "radii", &inv.radii)?;
        put_vec(&g, "radius_spread", &inv.spread)?;
        put_str(&g, "surface_names", &inv.names.join(","))?;
        put_f64(&g, "radius_invariance_tolerance", inv.tolerance)?;
        g.new_attr::<i32>()
            .shape(())
            .create("radius_converged")?
            .write_scalar(&(inv.converged as i32))?;
        let sg = g.create_group("surfaces")?;
        for (name, s) in all {
            let h = sg.create_group(name)?;
            write_series(&h, s)?;
            put_f64(&h, "seismic_moment", summarize(s, None).seismic_moment)?;
        }
    }
    // Written last: a reader can tell a whole /source from one cut short.
    g.new_attr::<i32>()
        .shape(())
        .create("incomplete")?
        .write_scalar(&(incomplete as i32))?;
    drop(g);
    drop(f);
    if tmp {
        std::fs::rename(&target, run)
            .with_context(|| format!("cannot move {} to {}", target.display(), run.display()))?;
    }
    Ok(())
}

/// Read `/source` of a run file back into a source time function.
pub(crate) fn read_source(run: &Path) -> Result<(SourceTimeFunction, hdf5::Group)> {
    let f = hdf5::File::open(run)
        .with_context(|| format!("cannot open the run file {}", run.display()))?;
    let g = f.group("source").with_context(|| {
        format!(
            "{}: no /source group: run `cosim run --stage far` first",
            run.display()
        )
    })?;
    let (t, s) =
        dataset(&g, "time", &[None]).with_context(|| format!("{}: /source", run.display()))?;
    let n = s[0];
    let (fo, _) = dataset(&g, "force", &[Some(n), Some(3)])
        .with_context(|| format!("{}: /source", run.display()))?;
    let (mo, _) = dataset(&g, "moment", &[Some(n), Some(3), Some(3)])
        .with_context(|| format!("{}: /source", run.display()))?;
    let medium = Medium::new(
        attr_f64(&g, "lambda")?,
        attr_f64(&g, "mu")?,
        attr_f64(&g, "rho")?,
    )?;
    let stf = SourceTimeFunction {
        time: t,
        force: triples(&fo),
        moment: mo
            .chunks(9)
            .map(|c| [[c[0], c[1], c[2]], [c[3], c[4], c[5]], [c[6], c[7], c[8]]])
            .collect(),
        max_antisymmetry_ratio: attr_f64(&g, "max_antisymmetry_ratio").unwrap_or(0.0),
        coupling_radius: attr_f64(&g, "coupling_radius")?,
        linearity: Default::default(),
        medium,
        free_surface: g
            .attr("free_surface")
            .ok()
            .and_then(|a| a.read_scalar::<i32>().ok())
            .unwrap_or(0)
            != 0,
        surface_work: Vec::new(),
    };
    Ok((stf, g))
}

/// Read a numeric attribute of a group, if present.
pub(crate) fn opt_attr(g: &hdf5::Group, name: &str) -> Option<f64> {
    g.attr(name)
        .ok()?
        .read_scalar::<f64>()
        .ok()
        .filter(|v| v.is_finite())
}
