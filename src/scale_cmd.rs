//! `cosim scale RUN_DIR --impactor-mass KG --velocity M/S [--target NAME|FILE]
//! --out DIR`: a Mars-scale (or any target's) source from a lab run, by the stated
//! crater and momentum scaling of `far_field::scaling`, with every assumption and
//! its reference written next to the numbers (`DIR/scaling.json`, `DIR/scaling.txt`)
//! and the scaled source in `DIR/run.h5` (`/source`) with a PNG.
//!
//! The lab impactor comes from `/source` (attributes `impactor_mass`,
//! `impactor_velocity`) or the root attributes of the run file, else from
//! `--lab-mass` / `--lab-velocity`.

use anyhow::{bail, Context, Result};
use far_field::scaling::{scale, ScalingTarget};
use far_field::{summarize, Impactor};
use std::fmt::Write;
use std::path::PathBuf;

/// Arguments of `cosim scale`.
#[derive(clap::Args, Debug)]
pub struct ScaleArgs {
    /// Lab run folder holding run.h5 with a /source group.
    pub run_dir: PathBuf,
    /// Impactor mass of the target event, kg (or give --crater-diameter).
    #[arg(long, required_unless_present = "crater_diameter")]
    pub impactor_mass: Option<f64>,
    /// Rim-to-rim crater diameter of the target event, m: the impactor mass
    /// that makes it at --velocity by the target's crater law (instead of
    /// --impactor-mass).
    #[arg(long, conflicts_with = "impactor_mass")]
    pub crater_diameter: Option<f64>,
    /// Impact speed of the target event, m/s.
    #[arg(long)]
    pub velocity: f64,
    /// Target: `mars`, `lab` (the run's own medium), or a TOML file with the fields of
    /// `far_field::scaling::ScalingTarget`.
    #[arg(long, default_value = "mars")]
    pub target: String,
    /// Lab impactor mass, kg, when the run file does not record it.
    #[arg(long)]
    pub lab_mass: Option<f64>,
    /// Lab impact speed, m/s, when the run file does not record it.
    #[arg(long)]
    pub lab_velocity: Option<f64>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Scale a source that failed its own checks (linearity, radius
    /// invariance, valid band) anyway; recorded in every file written.
    #[arg(long)]
    pub allow_invalid_source: bool,
}

/// Run `cosim scale`.
pub fn run(a: ScaleArgs) -> Result<()> {
    let run = a.run_dir.join("run.h5");
    let (stf, g) = crate::source_file::read_source(&run)?;
    let allowed = crate::source_file::require_valid(&g, &run, "scale", a.allow_invalid_source)?;
    let lab_validity =
        crate::source_file::read_validity(&g).unwrap_or_else(|| far_field::SourceValidity {
            checks: vec![far_field::SourceCheck {
                name: "validity record".into(),
                passed: false,
                detail: "the lab source carries none".into(),
            }],
            premises: Vec::new(),
        });
    let from_file = match (
        crate::source_file::opt_attr(&g, "impactor_mass"),
        crate::source_file::opt_attr(&g, "impactor_velocity"),
    ) {
        (Some(m), Some(v)) => Some(Impactor {
            mass: m,
            velocity: v,
        }),
        _ => crate::far_stage::read_impactor(&run)?,
    };
    let (lab_imp, lab_src) = match (a.lab_mass, a.lab_velocity, from_file) {
        (Some(m), Some(v), _) => (
            Impactor {
                mass: m,
                velocity: v,
            },
            "command line (--lab-mass, --lab-velocity)",
        ),
        (None, None, Some(i)) => (i, "run file"),
        _ => bail!(
            "{}: the lab impactor is not recorded; give both --lab-mass KG and --lab-velocity M/S",
            run.display()
        ),
    };
    let lab = ScalingTarget::lab(stf.medium);
    let target = match a.target.as_str() {
        "mars" => ScalingTarget::mars(),
        "lab" => lab.clone(),
        path => {
            let text = std::fs::read_to_string(path).with_context(|| {
                format!("--target {path}: not `mars`, `lab` or a readable TOML file")
            })?;
            toml::from_str(&text).with_context(|| format!("{path}: not a scaling target (fields: name, gravity, medium {{lambda, mu, rho}}, impactor_density, crater {{k1, kr, mu, nu}}, momentum_exponent, wave_speed_exponent, references)"))?
        }
    };
    let mass = match (a.impactor_mass, a.crater_diameter) {
        (Some(m), _) => m,
        (None, Some(d)) => far_field::scaling::impactor_mass_for_crater(d, a.velocity, &target)
            .with_context(|| {
                format!(
                    "--crater-diameter {d}: no impactor mass at --velocity {} m/s",
                    a.velocity
                )
            })?,
        (None, None) => bail!("give --impactor-mass KG or --crater-diameter M"),
    };
    let imp = Impactor {
        mass,
        velocity: a.velocity,
    };
    let scaled = scale(&stf, &lab_imp, &lab, &imp, &target)?;
    let summary = summarize(&scaled.source, Some(imp));
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let mut txt = String::new();
    let _ = writeln!(
        txt,
        "cosim scale: {} -> target {:?} (lab impactor from {lab_src})",
        run.display(),
        target.name
    );
    let band = far_field::ValidBand::of(&scaled.source);
    let _ = writeln!(txt, "scaled source: {}", band.describe());
    if let Some(line) = &allowed {
        let _ = writeln!(txt, "{line}");
    }
    let _ = writeln!(
        txt,
        "{:<90} {:>14} {:<7} reference",
        "quantity", "value", "unit"
    );
    for s in &scaled.assumptions {
        let _ = writeln!(
            txt,
            "{:<90} {:>14.6e} {:<7} {}",
            s.what, s.value, s.unit, s.reference
        );
    }
    let _ = writeln!(
        txt,
        "{:<90} {:>14.6e} {:<7} this scaling",
        "scaled seismic moment M0", summary.seismic_moment, "N m"
    );
    if let Some(b) = summary.brune {
        let _ = writeln!(
            txt,
            "{:<90} {:>14.6e} {:<7} this scaling",
            "scaled corner frequency (Brune fit)", b.corner_frequency, "Hz"
        );
    }
    std::fs::write(a.out.join("scaling.txt"), &txt)?;
    let json = serde_json::json!({
        "run_file": run.display().to_string(),
        "target": target,
        "lab_impactor": lab_imp,
        "lab_impactor_from": lab_src,
        "impactor": imp,
        "time_stretch": scaled.time_stretch,
        "moment_factor": scaled.moment_factor,
        "force_factor": scaled.force_factor,
        "crater_diameter_m": scaled.crater_diameter,
        "assumptions": scaled.assumptions,
        "summary": summary,
        "valid_band_hz": [band.low_hz, band.high_hz],
        "lab_source_validity": lab_validity,
        "allowed_invalid": allowed,
    });
    std::fs::write(
        a.out.join("scaling.json"),
        serde_json::to_string_pretty(&json)?,
    )?;
    let out_run = a.out.join("run.h5");
    let mut warnings = vec![format!(
        "scaled source: see scaling.txt; lab impactor from {lab_src}"
    )];
    warnings.extend(allowed.clone());
    let status = crate::source_file::SourceStatus {
        validity: lab_validity,
        band,
        allowed_invalid: allowed.clone(),
    };
    crate::source_file::write_source_file(
        &out_run,
        &run,
        &scaled.source,
        &summary,
        None,
        "scaled",
        false,
        &warnings,
        &status,
    )?;
    std::fs::write(
        a.out.join("source.png"),
        far_field::plot::source_png(
            &scaled.source,
            &format!(
                "cosim scaled source, target {}{}",
                target.name,
                if allowed.is_some() {
                    " (not valid)"
                } else {
                    ""
                }
            ),
        ),
    )?;
    print!("{txt}");
    Ok(())
}
