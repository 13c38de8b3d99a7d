//! `--reuse`: measure a study again from the run files it already wrote,
//! without running them again (another pick threshold, another window).
//!
//! A run file is reused only when it is complete (`complete = 1`) and the
//! config it ran (its root attribute `config`, the resolved TOML) is the
//! very text the study would run now; otherwise the run is done again and
//! the terminal says why. What the study reads back is what it would have
//! kept in memory: the sensor series, the peak-pressure record and the
//! run's summary (`stats`).

use super::variant::{Variant, VariantResult};
use anyhow::Context;
use hdf5::types::VarLenUnicode;
use near_field::run::{PeakRecord, RunStats};
use near_field::sensors::SensorSeries;
use std::path::Path;

/// The run of `v` in `path` when it can be reused for `resolved_toml`;
/// `Ok(None)` (and a line on the terminal) when it must be run again.
pub fn load_if_same(
    path: &Path,
    v: &Variant,
    resolved_toml: &str,
) -> anyhow::Result<Option<VariantResult>> {
    if !path.exists() {
        eprintln!("  reuse: {} not there, running", path.display());
        return Ok(None);
    }
    let f = hdf5::File::open(path)
        .with_context(|| format!("cannot open the run file {}", path.display()))?;
    let complete: u8 = f
        .attr("complete")
        .and_then(|a| a.read_scalar())
        .unwrap_or(0);
    if complete != 1 {
        eprintln!("  reuse: {} is not complete, running again", path.display());
        return Ok(None);
    }
    let config: VarLenUnicode = f
        .attr("config")
        .and_then(|a| a.read_scalar())
        .with_context(|| format!("{}: no `config` attribute", path.display()))?;
    if config.as_str() != resolved_toml {
        eprintln!(
            "  reuse: {} ran another config, running again",
            path.display()
        );
        return Ok(None);
    }
    let stats: VarLenUnicode = f
        .attr("stats")
        .and_then(|a| a.read_scalar())
        .with_context(|| format!("{}: no `stats` attribute", path.display()))?;
    let stats: RunStats = serde_json::from_str(stats.as_str()).with_context(|| {
        format!(
            "{}: the `stats` attribute is not a run summary",
            path.display()
        )
    })?;
    Ok(Some(VariantResult {
        name: v.name.clone(),
        label: v.label.clone(),
        config: v.config.clone(),
        sensors: read_sensors(&f, path)?,
        peak: read_peak(&f, path)?,
        stats,
        run_file: path.to_path_buf(),
        reused: true,
    }))
}

fn triples(flat: Vec<f64>, what: &str, path: &Path) -> anyhow::Result<Vec<[f64; 3]>> {
    anyhow::ensure!(
        flat.len().is_multiple_of(3),
        "{}: {what} is not an (N, 3) array",
        path.display()
    );
    Ok(flat.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
}

fn read_sensors(f: &hdf5::File, path: &Path) -> anyhow::Result<Vec<SensorSeries>> {
    let g = f
        .group("sensors")
        .with_context(|| format!("{}: no /sensors group", path.display()))?;
    let mut out = Vec::new();
    for name in g.member_names()? {
        let sg = g.group(&name)?;
        let what = |d: &str| format!("/sensors/{name}/{d}");
        let pos: Vec<f64> = sg
            .attr("position")
            .and_then(|a| a.read_raw())
            .with_context(|| format!("{}: {} missing", path.display(), what("position")))?;
        anyhow::ensure!(
            pos.len() == 3,
            "{}: {} must have 3 values",
            path.display(),
            what("position")
        );
        let read = |d: &str| -> anyhow::Result<Vec<f64>> {
            sg.dataset(d)
                .and_then(|x| x.read_raw())
                .with_context(|| format!("{}: {} missing", path.display(), what(d)))
        };
        let time = read("time")?;
        let s = SensorSeries {
            name: name.clone(),
            position: [pos[0], pos[1], pos[2]],
            probe: None,
            acc: triples(read("acc")?, &what("acc"), path)?,
            vel: triples(read("vel")?, &what("vel"), path)?,
            disp: triples(read("disp")?, &what("disp"), path)?,
            pressure: read("pressure")?,
            time,
        };
        let n = s.time.len();
        anyhow::ensure!(
            s.acc.len() == n && s.vel.len() == n && s.disp.len() == n && s.pressure.len() == n,
            "{}: /sensors/{name}: the series do not all have {n} samples",
            path.display()
        );
        out.push(s);
    }
    Ok(out)
}

fn read_peak(f: &hdf5::File, path: &Path) -> anyhow::Result<PeakRecord> {
    let g = f
        .group("peak")
        .with_context(|| format!("{}: no /peak group", path.display()))?;
    let read = |d: &str| -> anyhow::Result<Vec<f64>> {
        g.dataset(d)
            .and_then(|x| x.read_raw())
            .with_context(|| format!("{}: /peak/{d} missing", path.display()))
    };
    let p = PeakRecord {
        centroid: triples(read("centroid")?, "/peak/centroid", path)?,
        distance: read("distance")?,
        pressure: read("pressure")?,
        crush_strain: if g.link_exists("crush_strain") {
            read("crush_strain")?
        } else {
            Vec::new()
        },
        yielded: if g.link_exists("yielded") {
            g.dataset("yielded")
                .and_then(|x| x.read_raw::<u8>())
                .with_context(|| format!("{}: /peak/yielded", path.display()))?
                .into_iter()
                .map(|b| b != 0)
                .collect()
        } else {
            Vec::new()
        },
    };
    anyhow::ensure!(
        p.centroid.len() == p.distance.len() && p.distance.len() == p.pressure.len(),
        "{}: /peak's arrays differ in length",
        path.display()
    );
    Ok(p)
}
