//! One run of a study: the base config with the study's changes, run by the
//! near-field stage into `DIR/runs/NAME/` (a complete run file, `run.h5`,
//! readable by every other command, and the config it ran as
//! `config.toml`).

use crate::config_file::{self, LoadedConfig};
use anyhow::Context;
use near_field::config::NearFieldConfig;
use near_field::run::{PeakRecord, RunStats};
use near_field::sensors::SensorSeries;
use std::path::{Path, PathBuf};

/// A run of a study.
#[derive(Clone, Debug)]
pub struct Variant {
    /// Short name (folder name under `runs/`).
    pub name: String,
    /// What differs from the base, for humans.
    pub label: String,
    /// Its config.
    pub config: NearFieldConfig,
}

/// What a run recorded.
#[derive(Debug)]
pub struct VariantResult {
    /// Its name.
    pub name: String,
    /// Its label.
    pub label: String,
    /// Its config.
    pub config: NearFieldConfig,
    /// Sensor series.
    pub sensors: Vec<SensorSeries>,
    /// Peak pressure per element.
    pub peak: PeakRecord,
    /// Summary figures.
    pub stats: RunStats,
    /// Its run file.
    pub run_file: PathBuf,
    /// Read back from an earlier run file (`--reuse`), not run now.
    pub reused: bool,
}

impl VariantResult {
    /// The series of the sensor `name`.
    pub fn sensor(&self, name: &str) -> anyhow::Result<&SensorSeries> {
        self.sensors
            .iter()
            .find(|s| s.name == name)
            .with_context(|| format!("run {}: no sensor {name:?}", self.name))
    }
}

/// Run the variants in order into `common.out`, saying which is running
/// (`k/n`) on the terminal; a run that stops early fails the study with its
/// name. With `common.reuse`, a complete run file of the same config is
/// read back instead of run again ([`super::reuse`]).
pub fn run_all(
    base: &LoadedConfig,
    variants: &[Variant],
    common: &super::CommonArgs,
    study: &str,
) -> anyhow::Result<Vec<VariantResult>> {
    let mut res = Vec::with_capacity(variants.len());
    for (k, v) in variants.iter().enumerate() {
        eprintln!(
            "study {study}: run {}/{} {} ({})",
            k + 1,
            variants.len(),
            v.name,
            v.label
        );
        res.push(run_variant(base, v, &common.out, common.reuse)?);
    }
    Ok(res)
}

/// Run one variant into `out/runs/NAME` (or, with `reuse`, read back the
/// complete run of the same config that is there).
pub fn run_variant(
    base: &LoadedConfig,
    v: &Variant,
    out: &Path,
    reuse: bool,
) -> anyhow::Result<VariantResult> {
    let text = toml::to_string(&v.config).context("serialising a study config")?;
    let origin = format!("{} (study run {})", base.origin, v.name);
    let loaded = config_file::parse(&text, &origin, &base.dir)?;
    let dir = out.join("runs").join(&v.name);
    if reuse {
        if let Some(r) = super::reuse::load_if_same(&dir.join("run.h5"), v, &loaded.resolved_toml)?
        {
            eprintln!("  reuse: read back {}", r.run_file.display());
            return Ok(r);
        }
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    std::fs::write(dir.join("config.toml"), &loaded.resolved_toml)
        .with_context(|| format!("cannot write {}", dir.join("config.toml").display()))?;
    let o = crate::near_stage::run_near(&loaded, &dir, None)
        .with_context(|| format!("study run {} ({})", v.name, v.label))?;
    Ok(VariantResult {
        name: v.name.clone(),
        label: v.label.clone(),
        config: v.config.clone(),
        sensors: o.sensors,
        peak: o.peak,
        stats: o.stats,
        run_file: o.path,
        reused: false,
    })
}
