//! `cosim export RUN_DIR --to specfem3d|specfem2d|csv|json --out DIR`: the
//! equivalent source of a run (`RUN_DIR/run.h5`, `/source`) for other tools.

use anyhow::{bail, Context, Result};
use far_field::export::{self, ExportOptions, MomentChoice, Station};
use std::path::{Path, PathBuf};

/// Arguments of `cosim export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// Run folder holding run.h5 with a /source group.
    pub run_dir: PathBuf,
    /// Format.
    #[arg(long = "to", value_parser = ["specfem3d", "specfem2d", "csv", "json"])]
    pub to: String,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Propagator time step DT for the SPECFEM time-function files, s
    /// (default: the source's own sample interval, or the one --fmax sets).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Number of time steps NSTEP of the SPECFEM run (each time-function file gets
    /// exactly this many samples; default: a record long enough for the S wave to
    /// pass the farthest receiver of --stations, the source duration plus 1.5 x
    /// its distance from the source / the S speed sqrt(mu / rho) of /source; the
    /// source duration without --stations). Exclusive with --duration.
    #[arg(long)]
    pub nstep: Option<usize>,
    /// Record length of the SPECFEM run, s (NSTEP = duration / DT rounded up,
    /// plus 1). Exclusive with --nstep.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Highest frequency the propagator must carry, Hz. Without --dt, DT is then
    /// 1 / (10 fmax) rounded down to 2 significant digits (10 steps a period; the
    /// resampler's anti-alias cutoff 0.4 / DT is then 4 fmax), but never finer
    /// than the source's own sample interval (give --dt for that).
    #[arg(long)]
    pub fmax: Option<f64>,
    /// Which moment tensor: the full tensor or the effective surface source
    /// (Mxx - k Mzz, Myy - k Mzz, Mxy; docs/physics.md section 5); `auto`: the effective
    /// one for a half-space (free-surface) source, the full one otherwise.
    #[arg(long, value_parser = ["auto", "full", "surface"], default_value = "auto")]
    pub moment: String,
    /// Source position "x,y,z" in m (x east, y north, z up).
    #[arg(long, default_value = "0,0,0")]
    pub position: String,
    /// Receivers for a STATIONS file: lines `NAME NET x y z` (m; `#` comments).
    #[arg(long)]
    pub stations: Option<PathBuf>,
    /// Export a source that failed its own checks (linearity, radius
    /// invariance, valid band) anyway; recorded in every file written.
    #[arg(long)]
    pub allow_invalid_source: bool,
}

fn parse_position(s: &str) -> Result<[f64; 3]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .with_context(|| format!("--position {s:?}: expected x,y,z in m"))?;
    if v.len() != 3 {
        bail!("--position {s:?}: expected three numbers x,y,z in m");
    }
    Ok([v[0], v[1], v[2]])
}

fn read_stations(path: &Path) -> Result<Vec<Station>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let w: Vec<&str> = l.split_whitespace().collect();
        let nums: Option<Vec<f64>> = w
            .get(2..5)
            .map(|x| x.iter().filter_map(|v| v.parse().ok()).collect());
        match nums {
            Some(p) if w.len() == 5 && p.len() == 3 => out.push(Station {
                name: w[0].into(),
                network: w[1].into(),
                position: [p[0], p[1], p[2]],
            }),
            _ => bail!(
                "{}:{}: expected `NAME NET x y z` (m), got {line:?}",
                path.display(),
                i + 1
            ),
        }
    }
    Ok(out)
}

/// The S speed sqrt(mu / rho) of the medium, from the `/source` attributes
/// (lambda is not needed for it).
fn s_speed(g: &hdf5::Group, run: &Path) -> Result<f64> {
    let get = |name: &str, what: &str| {
        crate::source_file::opt_attr(g, name).with_context(|| {
            format!(
                "{}: /source has no numeric attribute `{name}` ({what}): the default record length with --stations needs the S speed sqrt(mu / rho); give --duration or --nstep",
                run.display()
            )
        })
    };
    let mu = get("mu", "shear modulus, Pa")?;
    let rho = get("rho", "density, kg/m^3")?;
    if !(mu > 0.0 && rho > 0.0) {
        bail!(
            "{}: /source mu = {mu} Pa, rho = {rho} kg/m^3: the S speed sqrt(mu / rho) needs both positive; give --duration or --nstep",
            run.display()
        );
    }
    Ok((mu / rho).sqrt())
}

/// Run `cosim export`.
pub fn run(a: ExportArgs) -> Result<()> {
    let run = a.run_dir.join("run.h5");
    let (stf, g) = crate::source_file::read_source(&run)?;
    let allowed = crate::source_file::require_valid(&g, &run, "export", a.allow_invalid_source)?;
    let mut o = ExportOptions::for_source(&stf);
    let choice = match a.moment.as_str() {
        "surface" => MomentChoice::Surface,
        "full" => MomentChoice::Full,
        _ => o.moment,
    };
    o.moment = choice;
    o.position = parse_position(&a.position)?;
    if let Some(p) = &a.stations {
        o.stations = read_stations(p)?;
    }
    let req = export::RecordRequest {
        dt: a.dt,
        nstep: a.nstep,
        duration: a.duration,
        fmax: a.fmax,
    };
    // The S speed is needed only for the default record length with receivers.
    let vs = if !o.stations.is_empty() && req.nstep.is_none() && req.duration.is_none() {
        Some(s_speed(&g, &run)?)
    } else {
        None
    };
    let plan = export::plan_record(&stf, &req, o.position, &o.stations, vs)?;
    o.dt = plan.dt;
    o.nstep = plan.nstep;
    let specfem = matches!(a.to.as_str(), "specfem3d" | "specfem2d");
    if specfem {
        eprintln!("cosim export: plan: {}", plan.line());
    }
    let mut meta = serde_json::Map::new();
    for k in [
        "seismic_moment",
        "corner_frequency",
        "corner_frequency_sigma",
        "seismic_efficiency",
        "coupling_radius",
        "radiated_energy",
        "momentum_ratio",
        "impactor_mass",
        "impactor_velocity",
        "lambda",
        "mu",
        "rho",
    ] {
        if let Some(v) = crate::source_file::opt_attr(&g, k) {
            meta.insert(k.into(), v.into());
        }
    }
    let band = [
        crate::source_file::opt_attr(&g, "band_low_hz"),
        crate::source_file::opt_attr(&g, "band_high_hz"),
    ];
    let band_line = g
        .attr("band")
        .ok()
        .and_then(|x| x.read_scalar::<hdf5::types::VarLenUnicode>().ok())
        .map(|v| v.as_str().to_string())
        .unwrap_or_else(|| "no band recorded".into());
    meta.insert(
        "valid_band_hz".into(),
        serde_json::json!([band[0], band[1]]),
    );
    meta.insert("valid_band".into(), band_line.clone().into());
    meta.insert("valid".into(), allowed.is_none().into());
    if let Some(line) = &allowed {
        meta.insert("allowed_invalid".into(), line.clone().into());
    }
    meta.insert("run_file".into(), run.display().to_string().into());
    o.notes.push(band_line.clone());
    if let Some(line) = &allowed {
        o.notes.push(line.clone());
    }
    let meta = serde_json::Value::Object(meta);
    let files = match a.to.as_str() {
        "specfem3d" => export::specfem3d::write(&stf, &o, &a.out)?,
        "specfem2d" => export::specfem2d::write(&stf, &o, &a.out)?,
        "csv" => vec![export::table::write_csv(&stf, choice, &meta, &a.out)?],
        "json" => vec![export::table::write_json(&stf, choice, &meta, &a.out)?],
        other => bail!("--to {other}: use specfem3d, specfem2d, csv or json"),
    };
    // The files read by position (CMTSOLUTION, FORCESOLUTION, SOURCE) have
    // no room for comments: the folder's SOURCE_VALIDITY.txt says it for all.
    let mut v = format!(
        "source: {}\n{}\n",
        run.display(),
        if allowed.is_none() {
            "valid by its own checks"
        } else {
            "NOT VALID by its own checks"
        }
    );
    for n in &o.notes {
        v.push_str(n);
        v.push('\n');
    }
    if specfem {
        v.push_str(&format!("record plan: {}\n", plan.line()));
        v.push_str(&export::rounding_zeros_note(&export::rounding_zeros(
            &stf, choice,
        )));
        v.push('\n');
    }
    let vpath = a.out.join("SOURCE_VALIDITY.txt");
    std::fs::write(&vpath, v).with_context(|| format!("cannot write {}", vpath.display()))?;
    for f in files.iter().chain(std::iter::once(&vpath)) {
        println!("{}", f.display());
    }
    Ok(())
}
