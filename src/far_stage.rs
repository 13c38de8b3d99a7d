//! The far-field stage as run by `cosim run --stage far --replay RUN.h5 --out DIR`:
//! reads the coupling surfaces a near-field run recorded (`/coupling/<surface>`,
//! docs/run_file.md), computes each surface's equivalent source, checks linearity and
//! coupling-radius invariance, and writes `/source` to `DIR/run.h5` with a PNG of
//! the source (`DIR/source.png`).
//!
//! Choices:
//! - Symmetry: a surface is a sector of the group attribute `sector_angle` or,
//!   without it, of the root attribute `sector_angle_deg` (degrees, written by the
//!   near field), rebuilt by rotation; without either, a surface whose faces all lie
//!   within azimuth 0..30 degrees is a 30 degree sector, else the faces are the
//!   whole surface. Closure: a surface with every face at z <= 0
//!   is closed by the free surface z = 0; else it must be closed by itself (the
//!   group attribute `closure` = "free_surface" | "closed" overrides).
//! - Trailing frames whose samples are all NaN (rows never written by a run that
//!   stopped) are dropped and the source is flagged `incomplete = 1`; a NaN inside
//!   a written frame is an error.
//! - The impactor's mass and speed (for the efficiency and momentum ratio) come
//!   from the root attributes `impactor_mass` (kg) and `impactor_velocity` (m/s) of
//!   the replayed file when present; otherwise those attributes of `/source` are
//!   NaN and a warning says so. The linearity limits come from the run's config
//!   (root attribute `config`: its P_el, its strength line and, with gravity on,
//!   the lithostatic prestress; [`linearity_for`]), or P_el = 1 kPa (the paper's
//!   final model) with no shear check without one; the root attributes `p_el` and
//!   `yield_strength` (Pa, a constant strength) override them. A non-linear
//!   surface is a warning, or an error when the root attribute `linearity_check`
//!   is "error".
//!
//! The live far field (`far_live.rs`) builds its geometry with the same rules
//! ([`surface_symmetry`], [`surface_closure`]) and ends in the same
//! [`write_far_outputs`], so live and replay give bitwise identical sources.

use crate::source_file::{attr_f64, dataset, triples, write_source_file, SourceStatus};
use anyhow::{bail, Context, Result};
use far_field::invariance::compare;
use far_field::{
    summarize, Closure, ElasticRegion, Impactor, LinearityCheck, Medium, OnFailure, Prestress,
    SourceAccumulator, SourceCheck, SourceTimeFunction, SourceValidity, StrengthLine,
    SurfaceGeometry, Symmetry, ValidBand,
};
use hdf5::types::VarLenUnicode;
use std::path::Path;

/// Run the far field from a recorded run file.
pub fn run_replay(replay: &Path, out: &Path) -> Result<()> {
    let impactor = read_impactor(replay)?;
    let check = read_linearity(replay)?;
    run_replay_with(replay, out, impactor, check)
}

/// As [`run_replay`] with the impactor and linearity check given.
pub fn run_replay_with(
    replay: &Path,
    out: &Path,
    impactor: Option<Impactor>,
    check: LinearityCheck,
) -> Result<()> {
    // Read everything first and close the recorded file, so that `/source` can
    // then be written into it when `out` is the recording's own folder.
    let (sources, incomplete) = read_recorded_sources(replay)?;
    let mut notes = Vec::new();
    if impactor.is_none() {
        notes.push(format!(
            "{}: no impactor_mass / impactor_velocity root attributes: seismic efficiency and momentum ratio are not computed (NaN)",
            replay.display()
        ));
    }
    let incomplete = incomplete.then(|| {
        "the coupling data end early (trailing frames never written): the source is incomplete"
            .to_string()
    });
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    write_far_outputs(&FarOutputs {
        sources,
        incomplete,
        impactor,
        check: &check,
        notes,
        file: &out.join("run.h5"),
        origin: replay,
        png: &out.join("source.png"),
    })?;
    Ok(())
}

/// The per-surface sources of a recorded run file (sorted by surface name), and
/// whether trailing frames that were never written had to be dropped. The file
/// is closed on return.
fn read_recorded_sources(replay: &Path) -> Result<(Vec<(String, SourceTimeFunction)>, bool)> {
    let file = hdf5::File::open(replay)
        .with_context(|| format!("cannot open the run file {}", replay.display()))?;
    let cg = file.group("coupling").with_context(|| {
        format!(
            "{}: no /coupling group (the coupling data of a near-field run)",
            replay.display()
        )
    })?;
    let mut names = cg.member_names()?;
    names.sort();
    if names.is_empty() {
        bail!("{}: /coupling has no surfaces", replay.display());
    }
    let root_angle = if file.attr_names()?.iter().any(|n| n == "sector_angle_deg") {
        Some(
            file.attr("sector_angle_deg")?
                .read_scalar::<f64>()
                .with_context(|| {
                    format!(
                        "{}: root attribute sector_angle_deg must be a number",
                        replay.display()
                    )
                })?,
        )
    } else {
        None
    };
    let mut sources = Vec::new();
    let mut incomplete = false;
    for name in &names {
        let (stf, inc) = surface_source(&cg.group(name)?, name, root_angle)
            .with_context(|| format!("{}: /coupling/{name}", replay.display()))?;
        incomplete |= inc;
        sources.push((name.clone(), stf));
    }
    Ok((sources, incomplete))
}

/// Everything [`write_far_outputs`] needs: the per-surface sources of one run
/// (from a recording or from the live stream) and where the results go.
pub(crate) struct FarOutputs<'a> {
    /// Per-surface sources; sorted by name here, so callers may pass any order.
    pub sources: Vec<(String, SourceTimeFunction)>,
    /// `Some(why)` when the coupling data stop early: the source is written
    /// with `incomplete = 1` and `why` among its warnings.
    pub incomplete: Option<String>,
    /// The impactor, for the seismic efficiency and momentum ratio.
    pub impactor: Option<Impactor>,
    /// The linearity limits.
    pub check: &'a LinearityCheck,
    /// Warnings of the caller (written with the others).
    pub notes: Vec<String>,
    /// The HDF5 file that receives `/source` (created or updated).
    pub file: &'a Path,
    /// Where the coupling data came from (the `replayed_from` attribute).
    pub origin: &'a Path,
    /// The PNG of the chosen source.
    pub png: &'a Path,
}

/// The shared end of the far field, for replay and the live stream alike:
/// checks linearity and coupling-radius invariance, chooses the surface,
/// summarizes, writes `/source` into `o.file` and the PNG. Returns the summary
/// line it printed.
pub(crate) fn write_far_outputs(o: &FarOutputs<'_>) -> Result<String> {
    let mut sources = o.sources.clone();
    sources.sort_by(|a, b| a.0.cmp(&b.0));
    if sources.is_empty() {
        bail!("no coupling surface: nothing to compute a source from");
    }
    let mut linearity = std::collections::BTreeMap::new();
    for (name, stf) in &sources {
        linearity.insert(
            name.clone(),
            o.check
                .evaluate_at(name, &stf.linearity, stf.coupling_radius)?,
        );
    }
    let mut warnings: Vec<String> = o.notes.clone();
    if let Some(why) = &o.incomplete {
        warnings.push(why.clone());
    }
    let inv = compare(&sources, 0.05);
    let chosen = &inv.names[inv.chosen];
    let stf = &sources
        .iter()
        .find(|(n, _)| n == chosen)
        .expect("chosen surface")
        .1;
    let band = ValidBand::of(stf);
    let mut validity = SourceValidity::assess(
        &inv,
        |n| linearity.get(n).cloned().unwrap_or_default(),
        &band,
    );
    if let Some(([normal, shear], limit)) =
        o.check.strain_premise(&stf.linearity, stf.coupling_radius)
    {
        validity
            .premises
            .push(SourceCheck::small_strain(normal, shear, limit));
    }
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    // The non-linear surfaces inside the chosen one are not used; say so in
    // the file, not on the terminal.
    let mut record = warnings.clone();
    for (name, msgs) in &linearity {
        if !inv.names[inv.chosen..].contains(name) {
            record.extend(
                msgs.iter()
                    .map(|m| format!("{m} (not used: inside the chosen surface)")),
            );
        }
    }
    let status = SourceStatus {
        validity,
        band,
        allowed_invalid: None,
    };
    let summary = summarize(stf, o.impactor);
    write_source_file(
        o.file,
        o.origin,
        stf,
        &summary,
        Some((&sources, &inv)),
        chosen,
        o.incomplete.is_some(),
        &record,
        &status,
    )?;
    let png = far_field::plot::source_png(
        stf,
        &format!(
            "cosim source, surface {chosen}, R = {:.3} m, {}{}",
            stf.coupling_radius,
            band_label(&status.band),
            if o.incomplete.is_some() {
                " (incomplete)"
            } else if !status.validity.valid() {
                " (not valid)"
            } else {
                ""
            }
        ),
    );
    std::fs::write(o.png, png).with_context(|| format!("cannot write {}", o.png.display()))?;
    let line = format!(
        "far field: surface {chosen} (R = {:.4} m), M0 = {:.4e} N m, fc = {} Hz, seismic efficiency {} (energy through the surface over the impactor's), momentum ratio {}, M_h/M_v {:.3}, {}, {}; wrote {} and {}",
        stf.coupling_radius,
        summary.seismic_moment,
        summary
            .brune
            .map(|b| format!(
                "{:.3e}{}",
                b.corner_frequency,
                if b.corner_frequency > status.band.high_hz {
                    " (above the valid band: the point source does not carry it)"
                } else {
                    ""
                }
            ))
            .unwrap_or("n/a".into()),
        summary
            .seismic_efficiency
            .map_or("n/a".into(), |e| format!("{e:.3e}")),
        summary
            .momentum_ratio
            .map_or("n/a".into(), |e| format!("{e:.3}")),
        summary.horizontal_over_vertical,
        status.band.describe(),
        if status.validity.valid() {
            format!(
                "valid by its checks (linearity, radius invariance, band){}",
                status
                    .validity
                    .premises
                    .iter()
                    .map(|p| format!("; premise {}: {}", p.name, p.detail))
                    .collect::<String>()
            )
        } else {
            format!(
                "NOT VALID by its own checks, so `cosim export` and `cosim scale` refuse it (unless --allow-invalid-source):\n  {}",
                status.validity.failures().join("\n  ")
            )
        },
        o.file.display(),
        o.png.display()
    );
    eprintln!("{line}");
    Ok(line)
}

/// The band for a plot title.
fn band_label(b: &ValidBand) -> String {
    if b.is_empty() {
        "no valid band".into()
    } else {
        format!("valid {:.0}-{:.0} Hz", b.low_hz, b.high_hz)
    }
}

fn root_f64(path: &Path, name: &str) -> Result<Option<f64>> {
    let f = hdf5::File::open(path)
        .with_context(|| format!("cannot open the run file {}", path.display()))?;
    if f.attr_names()?.iter().any(|n| n == name) {
        let v: f64 = f.attr(name)?.read_scalar().with_context(|| {
            format!("{}: root attribute {name} must be a number", path.display())
        })?;
        return Ok(Some(v));
    }
    Ok(None)
}

/// The impactor from the root attributes `impactor_mass` (kg) and `impactor_velocity` (m/s).
pub(crate) fn read_impactor(path: &Path) -> Result<Option<Impactor>> {
    match (
        root_f64(path, "impactor_mass")?,
        root_f64(path, "impactor_velocity")?,
    ) {
        (Some(m), Some(v)) => Ok(Some(Impactor {
            mass: m,
            velocity: v.abs(),
        })),
        _ => Ok(None),
    }
}

/// The linearity check of a near-field config: its P_el, its strength line,
/// and with gravity on the lithostatic prestress of its relaxed heap (K0 from
/// the elastic moduli, capped by the strength line: [`Prestress::relaxed_k0`]).
pub(crate) fn linearity_for(c: &near_field::config::NearFieldConfig) -> LinearityCheck {
    let t = &c.target;
    let strength = StrengthLine {
        s_c: t.s_c,
        s_max: t.s_max,
        p_smax: t.p_smax,
    };
    let nu = (3.0 * t.k_el - 2.0 * t.shear_modulus) / (2.0 * (3.0 * t.k_el + t.shear_modulus));
    let elastic_region = match (t.continuum_beyond, t.continuum_material) {
        (Some(r), near_field::config::ContinuumMaterial::Elastic) => {
            let [lambda, mu] = t
                .heap_lame(c.contact.penalty_factor)
                .expect("validated: the heap's moduli are known");
            let m = &c.mesh;
            Some(ElasticRegion {
                radius: r,
                interface: (m.h_min + m.growth * r).min(m.h_max),
                p_modulus: lambda + 2.0 * mu,
                shear_modulus: mu,
                strain_limit: ElasticRegion::SAND_LINEAR_THRESHOLD,
            })
        }
        _ => None,
    };
    LinearityCheck {
        p_el: t.p_el,
        strength: Some(strength),
        prestress: c.gravity.enabled.then(|| Prestress {
            rho: t.density,
            g: c.gravity.g,
            k0: Prestress::relaxed_k0(nu, Some(&strength)),
        }),
        elastic_region,
        ..Default::default()
    }
}

fn read_linearity(path: &Path) -> Result<LinearityCheck> {
    let f = hdf5::File::open(path)
        .with_context(|| format!("cannot open the run file {}", path.display()))?;
    // The run's own config when the file carries it (a near-field run file
    // does), else the defaults.
    let mut c = if f.attr_names()?.iter().any(|n| n == "config") {
        let v: VarLenUnicode = f.attr("config")?.read_scalar().with_context(|| {
            format!("{}: root attribute config must be a string", path.display())
        })?;
        let cfg: near_field::config::NearFieldConfig = toml::from_str(v.as_str())
            .with_context(|| format!("{}: root attribute config", path.display()))?;
        linearity_for(&cfg)
    } else {
        LinearityCheck::default()
    };
    if let Some(p) = root_f64(path, "p_el")? {
        c.p_el = p;
    }
    if let Some(y) = root_f64(path, "yield_strength")? {
        c.yield_strength = Some(y);
        c.strength = None;
    }
    if f.attr_names()?.iter().any(|n| n == "linearity_check") {
        let v: VarLenUnicode = f.attr("linearity_check")?.read_scalar().with_context(|| {
            format!(
                "{}: root attribute linearity_check must be a string",
                path.display()
            )
        })?;
        c.on_failure = match v.as_str() {
            "error" => OnFailure::Error,
            "warn" => OnFailure::Warn,
            o => bail!(
                "{}: root attribute linearity_check = {o:?}: use \"warn\" or \"error\"",
                path.display()
            ),
        };
    }
    Ok(c)
}

/// The symmetry of a coupling surface: a sector of `sector_angle` degrees when
/// given (`copies = 360 / angle`, rounded; 180 degrees or more is the whole
/// surface only at 360), else a 30 degree sector when every face lies within
/// azimuth 0..30 degrees, else the whole surface. Replay and the live stream
/// both use this, so that they build the same geometry.
pub(crate) fn surface_symmetry(centroids: &[[f64; 3]], sector_angle: Option<f64>) -> Symmetry {
    match sector_angle {
        Some(ang) if ang >= 360.0 => Symmetry::Full,
        Some(ang) => Symmetry::Sector {
            angle_deg: ang,
            copies: (360.0 / ang).round() as usize,
        },
        None => {
            let az: Vec<f64> = centroids
                .iter()
                .filter(|p| p[0].hypot(p[1]) > 1e-12)
                .map(|p| p[1].atan2(p[0]).to_degrees())
                .collect();
            if !az.is_empty() && az.iter().all(|&x| (-1e-6..=30.03).contains(&x)) {
                Symmetry::Sector {
                    angle_deg: 30.0,
                    copies: 12,
                }
            } else {
                Symmetry::Full
            }
        }
    }
}

/// The closure of a coupling surface when nothing overrides it: a surface with
/// every face at z <= 0 is closed by the free surface z = 0, else by itself.
pub(crate) fn surface_closure(centroids: &[[f64; 3]]) -> Closure {
    if centroids.iter().all(|p| p[2] <= 1e-9) {
        Closure::FreeSurface { z_free: 0.0 }
    } else {
        Closure::Closed
    }
}

/// The source of one `/coupling/<name>` group, and whether trailing frames were
/// dropped. `root_angle` is the run file's root attribute `sector_angle_deg`;
/// the group attribute `sector_angle` overrides it.
fn surface_source(
    g: &hdf5::Group,
    name: &str,
    root_angle: Option<f64>,
) -> Result<(SourceTimeFunction, bool)> {
    let medium = Medium::new(
        attr_f64(g, "lambda")?,
        attr_f64(g, "mu")?,
        attr_f64(g, "rho")?,
    )?;
    let (c, s) = dataset(g, "centroid", &[None, Some(3)])?;
    let nf = s[0];
    let (n, _) = dataset(g, "normal", &[Some(nf), Some(3)])?;
    let (a, _) = dataset(g, "area", &[Some(nf)])?;
    let (t, s) = dataset(g, "time", &[None])?;
    let nt = s[0];
    let (tr, _) = dataset(g, "traction", &[Some(nt), Some(nf), Some(3)])?;
    let (du, _) = dataset(g, "displacement", &[Some(nt), Some(nf), Some(3)])?;
    let centroids = triples(&c);
    let attrs = g.attr_names()?;
    let angle = if attrs.iter().any(|x| x == "sector_angle") {
        Some(attr_f64(g, "sector_angle")?)
    } else {
        root_angle
    };
    let symmetry = surface_symmetry(&centroids, angle);
    let closure = if attrs.iter().any(|x| x == "closure") {
        let v: VarLenUnicode = g.attr("closure")?.read_scalar()?;
        match v.as_str() {
            "free_surface" => Closure::FreeSurface { z_free: 0.0 },
            "closed" => Closure::Closed,
            o => bail!("attribute closure = {o:?}: use \"free_surface\" or \"closed\""),
        }
    } else {
        surface_closure(&centroids)
    };
    let geom = SurfaceGeometry::new(centroids, triples(&n), a, symmetry, closure, [0.0; 3])?;
    let mut acc = SourceAccumulator::new(geom, medium);
    let frame = nf * 3;
    let mut incomplete = false;
    for k in 0..nt {
        let (trk, duk) = (
            &tr[k * frame..(k + 1) * frame],
            &du[k * frame..(k + 1) * frame],
        );
        if trk.iter().chain(duk).all(|x| x.is_nan())
            && (k + 1..nt).all(|j| tr[j * frame..(j + 1) * frame].iter().all(|x| x.is_nan()))
        {
            incomplete = true;
            break;
        }
        acc.push(t[k], &triples(trk), &triples(duk))
            .with_context(|| format!("surface {name}, frame {k} (t = {} s)", t[k]))?;
    }
    Ok((acc.finish()?, incomplete))
}
