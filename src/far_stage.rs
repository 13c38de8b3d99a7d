//! The far-field stage as run by `cosim run --stage far --replay RUN.h5 --out DIR`:
//! reads the coupling surfaces a near-field run recorded (`/coupling/<surface>`,
//! DESIGN.md), computes each surface's equivalent source, checks linearity and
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

use anyhow::{bail, Context, Result};
use far_field::invariance::{compare, Invariance};
use far_field::{
    summarize, Closure, ElasticRegion, Impactor, LinearityCheck, Medium, OnFailure, Prestress,
    SourceAccumulator, SourceCheck, SourceSummary, SourceTimeFunction, SourceValidity,
    StrengthLine, SurfaceGeometry, Symmetry, ValidBand,
};
use hdf5::types::VarLenUnicode;
use std::path::{Path, PathBuf};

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
        let worst = normal.max(shear);
        validity.premises.push(SourceCheck {
            name: "small strain".into(),
            passed: worst <= limit,
            detail: format!(
                "the surface lies in the elastic far region, linear by the model; its strain increments reach {normal:.2e} (normal) and {shear:.2e} (shear), {} the linear threshold {limit:.0e} of sand (Vucetic 1994), {}",
                if worst <= limit { "below" } else { "above" },
                if worst <= limit {
                    "so real sand would respond elastically there too".to_string()
                } else {
                    format!(
                        "so real sand would have begun to soften there ({:.1}x the threshold): the elastic far region is an idealization at these strains",
                        worst / limit
                    )
                }
            ),
        });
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
            "COSIM SOURCE, SURFACE {chosen}, R = {:.3} M, {}{}",
            stf.coupling_radius,
            band_label(&status.band),
            if o.incomplete.is_some() {
                " (INCOMPLETE)"
            } else if !status.validity.valid() {
                " (NOT VALID)"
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
        horizontal_over_vertical(stf),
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

/// `M_h / M_v`: the peak over the record of the full tensor's horizontal
/// moment `(M_xx + M_yy) / 2` over the peak of its vertical `M_zz` (the
/// ratio the iSALE studies of small Mars impacts report, about 1; NaN
/// without a vertical moment).
pub(crate) fn horizontal_over_vertical(stf: &SourceTimeFunction) -> f64 {
    let (mut h, mut v) = (0.0f64, 0.0f64);
    for m in &stf.moment {
        h = h.max((0.5 * (m[0][0] + m[1][1])).abs());
        v = v.max(m[2][2].abs());
    }
    if v > 0.0 {
        h / v
    } else {
        f64::NAN
    }
}

/// The band for a plot title, in the plot's capitals.
fn band_label(b: &ValidBand) -> String {
    if b.is_empty() {
        "NO VALID BAND".into()
    } else {
        format!("VALID {:.0}-{:.0} HZ", b.low_hz, b.high_hz)
    }
}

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
        Some(_) => g
            .attr("validity")
            .ok()
            .and_then(|a| a.read_scalar::<VarLenUnicode>().ok())
            .map(|v| {
                v.as_str()
                    .lines()
                    .filter(|l| l.contains(": FAILED: "))
                    .map(|l| l.replacen(": FAILED: ", ": ", 1))
                    .collect::<Vec<_>>()
                    .join("; ")
            })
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

fn attr_f64(g: &hdf5::Group, name: &str) -> Result<f64> {
    g.attr(name)
        .with_context(|| format!("missing attribute {name}"))?
        .read_scalar::<f64>()
        .with_context(|| format!("attribute {name} must be a number"))
}

fn dataset(g: &hdf5::Group, name: &str, shape: &[Option<usize>]) -> Result<(Vec<f64>, Vec<usize>)> {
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
    let same = run.exists()
        && replay.exists()
        && std::fs::canonicalize(run)? == std::fs::canonicalize(replay)?;
    let (target, tmp): (PathBuf, bool) = if run.exists() {
        (run.to_path_buf(), false)
    } else {
        (run.with_extension("h5.partial"), true)
    };
    let _ = same;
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
        horizontal_over_vertical(stf),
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
