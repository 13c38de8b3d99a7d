//! Forward runs of the diagnosis: the model config with a set of effect
//! strengths, sensors placed at the observed stations, run by the near-field
//! stage and seen through each observed channel (its direction, quantity
//! and instrument band, on its sample times).
//!
//! Runs are cached by the SHA-256 of the config they ran (the solver is
//! deterministic whatever the thread count, so a cached run is the run):
//! `CACHE/<hash>/run.h5` with `config.toml` and `series.json`, or
//! `failed.txt` for a run that stopped (it would stop again). The cache is
//! written whole (a folder appears under its name only once complete).
//!
//! Runs that do not depend on each other (a screening's probes, the two
//! jitter runs) are computed side by side first ([`Forward::prefetch`]):
//! the CI-size model keeps about 1.5 of two cores busy alone.

use super::effects::CATALOG;
use super::observed::{Observed, ObservedChannel};
use super::observed_features::{ObservedFeatures, Series};
use super::stations::Quantity;
use crate::config_file::{self, LoadedConfig};
use anyhow::Context;
use near_field::config::{NearFieldConfig, SensorConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Effect strengths in catalog order.
pub type Values = [f64; CATALOG.len()];

/// The effect values of the model config as given.
pub fn base_values(base: &NearFieldConfig) -> Values {
    std::array::from_fn(|k| CATALOG[k].value_in(base))
}

/// A sensor's recorded series, as cached.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CachedSensor {
    /// Station name.
    pub name: String,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Acceleration, m/s^2.
    pub acc: Vec<[f64; 3]>,
    /// Velocity, m/s.
    pub vel: Vec<[f64; 3]>,
    /// Displacement, m.
    pub disp: Vec<[f64; 3]>,
}

/// One forward run seen through the observed channels.
#[derive(Clone, Debug)]
pub struct Modelled {
    /// Per observed channel (same order), samples on its times; NaN where
    /// the model has no sample (after its end).
    pub channels: Vec<Vec<f64>>,
    /// The sensors' own records (for the observed features).
    pub sensors: Vec<CachedSensor>,
    /// The run's folder.
    pub dir: PathBuf,
}

/// Counts of the forward runs made.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunLog {
    /// Runs computed.
    pub computed: usize,
    /// Runs taken from the cache.
    pub cached: usize,
    /// Wall time of the computed runs, s, summed over the runs (runs made
    /// side by side count each their own, so it can exceed the elapsed
    /// time).
    pub wall_s: f64,
}

/// The forward model.
pub struct Forward<'a> {
    /// The model config as given.
    pub base: &'a LoadedConfig,
    /// The observed data (stations and sample times).
    pub observed: &'a Observed,
    /// Cache folder.
    pub cache: PathBuf,
    /// Counts.
    pub log: RefCell<RunLog>,
    /// Keys computed by [`Forward::prefetch`] and not yet asked for.
    fresh: RefCell<Vec<String>>,
    /// Keep each run's records in memory (for [`Forward::rebind`]).
    remember: bool,
    /// Runs already made or read, with their records: a run asked for
    /// again is taken from here, not counted twice.
    memo: RefCell<Vec<(String, Vec<CachedSensor>)>>,
}

impl<'a> Forward<'a> {
    /// A forward model caching under `cache`.
    pub fn new(base: &'a LoadedConfig, observed: &'a Observed, cache: &Path) -> Self {
        Forward {
            base,
            observed,
            cache: cache.to_path_buf(),
            log: RefCell::new(RunLog::default()),
            fresh: RefCell::new(Vec::new()),
            remember: false,
            memo: RefCell::new(Vec::new()),
        }
    }

    /// As [`Forward::new`], keeping the records of its runs in memory, so
    /// that [`Forward::rebind`] hands them on (for the few runs made before
    /// the observed channels are settled: the channel checks).
    pub fn remembering(base: &'a LoadedConfig, observed: &'a Observed, cache: &Path) -> Self {
        Forward {
            remember: true,
            ..Forward::new(base, observed, cache)
        }
    }

    /// This forward model seen through `observed` (the same stations and
    /// sample times, channels flagged or corrected): the runs made so far,
    /// their records and their counts carry over, and a run asked for again
    /// is neither read again nor counted twice. Runs made from here on are
    /// not kept in memory.
    pub fn rebind<'b>(self, observed: &'b Observed) -> Forward<'b>
    where
        'a: 'b,
    {
        Forward {
            base: self.base,
            observed,
            cache: self.cache,
            log: self.log,
            fresh: self.fresh,
            remember: false,
            memo: self.memo,
        }
    }

    /// The config with effect strengths `values`, sensors at the observed
    /// stations, ending at the observed data's end (or the config's end).
    pub fn config_for(&self, values: &Values) -> NearFieldConfig {
        let b = &self.base.config;
        let mut c = b.clone();
        for (k, e) in CATALOG.iter().enumerate() {
            e.apply(b, &mut c, values[k]);
        }
        c.sensors = self
            .observed
            .model_stations()
            .into_iter()
            .map(|(name, position)| SensorConfig { name, position })
            .collect();
        c.output.sensor_interval = self.observed.min_dt();
        c.output.snapshots.clear();
        c.coupling.radii.clear();
        let end = self.observed.end_time();
        if end > 0.0 {
            c.time.end = c.time.end.min(end);
        }
        c.gravity.state_dir = self.cache.join("preload").display().to_string();
        c
    }

    /// The config with effect strengths `values` on a target mesh whose
    /// edge lengths are all `factor` times the model's (`h_min`, `h_max`,
    /// `h_far` and `growth` scaled alike), or `None` when the model's mesh
    /// is read from a file (it cannot be remeshed here).
    pub fn config_at_resolution(&self, values: &Values, factor: f64) -> Option<NearFieldConfig> {
        let mut c = self.config_for(values);
        if c.mesh.source != near_field::config::MeshSource::Generated {
            return None;
        }
        c.mesh.h_min *= factor;
        c.mesh.h_max *= factor;
        c.mesh.h_far *= factor;
        c.mesh.growth *= factor;
        Some(c)
    }

    /// A config parsed as a run would read it, and its cache key.
    fn keyed_config(&self, cfg: &NearFieldConfig) -> anyhow::Result<(String, LoadedConfig)> {
        let text = toml::to_string(cfg).context("serialising a forward config")?;
        let loaded = config_file::parse(
            &text,
            &format!("{} (diagnosis run)", self.base.origin),
            &self.base.dir,
        )?;
        let mut h = Sha256::new();
        h.update(env!("CARGO_PKG_VERSION").as_bytes());
        h.update(loaded.resolved_toml.as_bytes());
        let key: String = h
            .finalize()
            .iter()
            .take(10)
            .map(|b| format!("{b:02x}"))
            .collect();
        Ok((key, loaded))
    }

    /// Compute, side by side, the runs of `list` that are not in the cache
    /// yet (each once), so that the [`Forward::run`] calls that follow find
    /// them there. The runs are independent and the solver is deterministic
    /// whatever the thread count, so this changes no result, only the wall
    /// time: a small model does not keep two cores busy alone.
    ///
    /// Post-condition: every run of `list` is in the cache, as its series or
    /// as its failure; an error that is not the solver's (a folder that
    /// cannot be written) is left for [`Forward::run`] to meet and report.
    pub fn prefetch(&self, list: &[Values]) {
        let configs: Vec<NearFieldConfig> = list.iter().map(|v| self.config_for(v)).collect();
        self.prefetch_configs(&configs);
    }

    /// [`Forward::prefetch`] for configs made by the caller (from
    /// [`Forward::config_for`] or [`Forward::config_at_resolution`]).
    pub fn prefetch_configs(&self, list: &[NearFieldConfig]) {
        let mut todo: Vec<(String, LoadedConfig)> = Vec::new();
        for cfg in list {
            let Ok((key, loaded)) = self.keyed_config(cfg) else {
                continue;
            };
            let dir = self.cache.join(&key);
            let known = dir.join("series.json").is_file() || dir.join("failed.txt").is_file();
            if !known && !todo.iter().any(|(k, _)| *k == key) {
                todo.push((key, loaded));
            }
        }
        if todo.len() < 2 {
            return;
        }
        let cache = self.cache.as_path();
        let done: Vec<Option<(String, f64)>> = todo
            .par_iter()
            .map(|(key, loaded)| {
                let t0 = Instant::now();
                compute(cache, key, loaded)
                    .ok()
                    .map(|_| (key.clone(), t0.elapsed().as_secs_f64()))
            })
            .collect();
        let mut l = self.log.borrow_mut();
        let mut fresh = self.fresh.borrow_mut();
        for (key, wall) in done.into_iter().flatten() {
            l.computed += 1;
            l.wall_s += wall;
            fresh.push(key);
        }
    }

    /// Run (or fetch from the cache) the model with `values`.
    pub fn run(&self, values: &Values) -> anyhow::Result<Modelled> {
        self.run_config(&self.config_for(values))
    }

    /// Run (or fetch from the cache) a config made by the caller (see
    /// [`Forward::prefetch_configs`]).
    pub fn run_config(&self, cfg: &NearFieldConfig) -> anyhow::Result<Modelled> {
        let (key, loaded) = self.keyed_config(cfg)?;
        let dir = self.cache.join(&key);
        let series_path = dir.join("series.json");
        let failed_path = dir.join("failed.txt");
        // A run that [`Forward::prefetch`] computed is counted there.
        let hit = |log: &mut RunLog| {
            let mut fresh = self.fresh.borrow_mut();
            match fresh.iter().position(|k| *k == key) {
                Some(i) => {
                    fresh.swap_remove(i);
                }
                None => log.cached += 1,
            }
        };
        if failed_path.is_file() {
            hit(&mut self.log.borrow_mut());
            let why = std::fs::read_to_string(&failed_path).unwrap_or_default();
            anyhow::bail!(
                "a forward run of the diagnosis failed: {why} (cached: {})",
                dir.display()
            );
        }
        let memo = {
            let mut m = self.memo.borrow_mut();
            m.iter()
                .position(|(k, _)| *k == key)
                .map(|i| m.swap_remove(i).1)
        };
        let sensors: Vec<CachedSensor> = if let Some(s) = memo {
            s
        } else if series_path.is_file() {
            hit(&mut self.log.borrow_mut());
            let text = std::fs::read_to_string(&series_path)
                .with_context(|| format!("reading {}", series_path.display()))?;
            serde_json::from_str(&text).with_context(|| {
                format!("{}: damaged cache entry (delete it)", series_path.display())
            })?
        } else {
            let t0 = Instant::now();
            let s = compute(&self.cache, &key, &loaded)?;
            let mut l = self.log.borrow_mut();
            l.computed += 1;
            l.wall_s += t0.elapsed().as_secs_f64();
            s
        };
        if self.remember {
            self.memo.borrow_mut().push((key.clone(), sensors.clone()));
        }
        let channels = self
            .observed
            .channels
            .iter()
            .map(|c| match sensors.iter().find(|s| s.name == c.station) {
                Some(s) if c.usable() => see(s, c),
                _ => vec![f64::NAN; c.data.len()],
            })
            .collect();
        Ok(Modelled {
            channels,
            sensors,
            dir,
        })
    }
}

/// Run the config `loaded` into the cache entry `key`: `CACHE/<key>/` with
/// `config.toml`, `run.h5` and `series.json`, or `failed.txt` for a run
/// that stopped (it would stop again). The entry is written under
/// `<key>.partial` and renamed when whole.
fn compute(cache: &Path, key: &str, loaded: &LoadedConfig) -> anyhow::Result<Vec<CachedSensor>> {
    let dir = cache.join(key);
    let work = cache.join(format!("{key}.partial"));
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).with_context(|| format!("cannot create {}", work.display()))?;
    std::fs::write(work.join("config.toml"), &loaded.resolved_toml)?;
    let o = match crate::near_stage::run_near(loaded, &work, None) {
        Ok(o) => o,
        Err(e) => {
            // Keep the failure (a deterministic solver fails again).
            let why = format!("{e:#}");
            let _ = std::fs::write(work.join("failed.txt"), &why);
            let _ = std::fs::remove_dir_all(&dir);
            let _ = std::fs::rename(&work, &dir);
            anyhow::bail!("a forward run of the diagnosis failed: {why}");
        }
    };
    let s: Vec<CachedSensor> = o
        .sensors
        .into_iter()
        .map(|s| CachedSensor {
            name: s.name,
            time: s.time,
            acc: s.acc,
            vel: s.vel,
            disp: s.disp,
        })
        .collect();
    std::fs::write(work.join("series.json"), serde_json::to_string(&s)?)?;
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::rename(&work, &dir)
        .with_context(|| format!("cannot move {} to {}", work.display(), dir.display()))?;
    Ok(s)
}

/// A sensor's series as channel `c` records it: projected on its direction,
/// linearly interpolated to its sample times (zero before first contact,
/// NaN after the model's end), through its instrument band.
pub fn see(s: &CachedSensor, c: &ObservedChannel) -> Vec<f64> {
    let series = match c.quantity {
        Quantity::Acceleration => &s.acc,
        Quantity::Velocity => &s.vel,
        Quantity::Displacement => &s.disp,
    };
    let d = c.direction;
    let proj: Vec<f64> = series
        .iter()
        .map(|v| v[0] * d[0] + v[1] * d[1] + v[2] * d[2])
        .collect();
    let n = s.time.len();
    let (t_first, t_last) = (s.time[0], s.time[n - 1]);
    let step = if n > 1 {
        (t_last - t_first) / (n - 1) as f64
    } else {
        1.0
    };
    let mut y: Vec<f64> = (0..c.data.len())
        .map(|i| {
            let t = c.time(i);
            if t < t_first {
                0.0
            } else if t > t_last + 1e-9 * step {
                f64::NAN
            } else {
                let u = ((t - t_first) / step).clamp(0.0, (n - 1) as f64);
                let k = (u.floor() as usize).min(n.saturating_sub(2));
                let w = u - k as f64;
                if n == 1 {
                    proj[0]
                } else {
                    proj[k] * (1.0 - w) + proj[k + 1] * w
                }
            }
        })
        .collect();
    if let Some(r) = &c.response {
        // Filter the defined part (the samples after the end stay NaN).
        let m = y.iter().take_while(|v| v.is_finite()).count();
        let shaped = r.shape(&y[..m], 1.0 / c.dt);
        y[..m].copy_from_slice(&shaped);
    }
    y
}

/// The observed features `f` measured on the run `m` (`None` where one
/// cannot be measured: a sensor missing, no pick, a window outside the
/// record).
pub fn features_of(m: &Modelled, f: &ObservedFeatures) -> Vec<Option<f64>> {
    f.measure(&|name: &str| {
        m.sensors.iter().find(|s| s.name == name).map(|s| Series {
            time: &s.time,
            acc: &s.acc,
            vel: &s.vel,
            disp: &s.disp,
        })
    })
}
