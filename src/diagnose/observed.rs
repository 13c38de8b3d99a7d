//! Observed data: MiniSEED or SAC files with a station file, or a run file
//! (`run.h5`, the `/sensors` layout), turned into channels in physical
//! units on the model's clock (t = 0 at first contact), each with its noise
//! level measured before the impact.
//!
//! Nothing is guessed silently:
//! - a trace without a station entry, or a station file without an origin
//!   time or positions, is an error naming the file and the trace;
//! - a channel with a gap or an overlap (more than one segment), or with
//!   samples at the digitiser's full scale (or, when the full scale is not
//!   given, a flat top of three or more samples at the trace's extreme), is
//!   *flagged* and left out of the comparison, with the reason in the
//!   report;
//! - a channel listed in the station file without data is flagged missing;
//! - the noise level comes from the samples before t = 0 (at least
//!   [`MIN_PRE_EVENT`]); a run file has none, so `--noise-level` must be
//!   given for it, else it is an error.
//!
//! The noise's correlation (samples per independent sample) is measured
//! from the pre-event autocorrelation, summed to its first zero crossing:
//! band-limited noise has fewer independent samples than samples, and the
//! misfit's statistics use the independent count.

use super::observed_features::ObservedFeatures;
use super::response::Response;
use super::stations::{Quantity, StationFile};
use anyhow::{bail, Context};
use seismic_io::Trace;
use std::path::{Path, PathBuf};

/// Fewest samples before the impact for a noise estimate.
pub const MIN_PRE_EVENT: usize = 20;

/// One observed channel.
#[derive(Clone, Debug)]
pub struct ObservedChannel {
    /// Station name.
    pub station: String,
    /// `NET.STA.LOC.CHA`.
    pub id: String,
    /// Position, m, model frame.
    pub position: [f64; 3],
    /// Unit vector of positive motion.
    pub direction: [f64; 3],
    /// What it measures.
    pub quantity: Quantity,
    /// The instrument's band (none for a run file's sensors).
    pub response: Option<Response>,
    /// Time of the first sample after first contact, s (negative: before).
    pub t0: f64,
    /// Sample interval, s.
    pub dt: f64,
    /// Samples, physical units, pre-event mean removed.
    pub data: Vec<f64>,
    /// Noise standard deviation, physical units.
    pub noise: f64,
    /// Samples per independent noise sample (>= 1).
    pub corr: f64,
    /// Why the channel is not used (empty: used).
    pub flags: Vec<String>,
    /// Corrections applied to a used channel (see
    /// [`super::channel_checks`]), for the report.
    pub notes: Vec<String>,
}

impl ObservedChannel {
    /// Time of sample `i`, s after first contact.
    pub fn time(&self, i: usize) -> f64 {
        self.t0 + i as f64 * self.dt
    }
    /// Used in the comparison.
    pub fn usable(&self) -> bool {
        self.flags.is_empty()
    }
}

/// A set of observed channels.
#[derive(Clone, Debug)]
pub struct Observed {
    /// Where it came from.
    pub source: String,
    /// The channels (usable and flagged).
    pub channels: Vec<ObservedChannel>,
    /// Published measurements (features), if given
    /// ([`super::observed_features`]).
    pub features: Option<ObservedFeatures>,
}

impl Observed {
    /// The usable channels.
    pub fn usable(&self) -> impl Iterator<Item = &ObservedChannel> {
        self.channels.iter().filter(|c| c.usable())
    }
    /// Station names and positions, in first-seen order (usable channels).
    pub fn stations(&self) -> Vec<(String, [f64; 3])> {
        let mut out: Vec<(String, [f64; 3])> = Vec::new();
        for c in self.usable() {
            if !out.iter().any(|(n, _)| n == &c.station) {
                out.push((c.station.clone(), c.position));
            }
        }
        out
    }
    /// The stations the model must record: those of the usable channels,
    /// then those of the features not among them.
    pub fn model_stations(&self) -> Vec<(String, [f64; 3])> {
        let mut out = self.stations();
        if let Some(f) = &self.features {
            for s in &f.stations {
                if !out.iter().any(|(n, _)| *n == s.name) {
                    out.push((s.name.clone(), s.position));
                }
            }
        }
        out
    }
    /// Latest sample time of any usable channel or the features' record
    /// end, s (0 when neither says: the config's end).
    pub fn end_time(&self) -> f64 {
        let e = self
            .usable()
            .map(|c| c.time(c.data.len().saturating_sub(1)))
            .fold(0.0, f64::max);
        e.max(self.features.as_ref().map_or(0.0, |f| f.end))
    }
    /// Smallest sample interval of the usable channels and the features'
    /// record, s.
    pub fn min_dt(&self) -> f64 {
        let d = self.usable().map(|c| c.dt).fold(f64::INFINITY, f64::min);
        d.min(self.features.as_ref().map_or(f64::INFINITY, |f| f.dt))
    }
    /// Add the features `f`: a station of theirs named as a waveform
    /// station must lie where that station does.
    pub fn with_features(mut self, f: ObservedFeatures) -> anyhow::Result<Observed> {
        for s in &f.stations {
            if let Some(c) = self.channels.iter().find(|c| c.station == s.name) {
                let d: f64 = (0..3)
                    .map(|k| (c.position[k] - s.position[k]).powi(2))
                    .sum();
                if d.sqrt() > 1e-6 {
                    bail!(
                        "features file {}: station {} at {:?} but the waveform data put it at {:?}",
                        f.path,
                        s.name,
                        s.position,
                        c.position
                    );
                }
            }
        }
        self.source = format!("{}; features {} ({})", self.source, f.path, f.reference);
        self.features = Some(f);
        Ok(self)
    }
    /// Features only, no waveforms.
    pub fn features_only(f: ObservedFeatures) -> Observed {
        Observed {
            source: format!("features {} ({})", f.path, f.reference),
            channels: Vec::new(),
            features: Some(f),
        }
    }
}

/// Files of waveform data under `path` (a file, or a folder's `*.mseed`,
/// `*.miniseed`, `*.ms` and `*.sac` files, sorted by name).
fn data_files(path: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if path.is_file() {
        return Ok(vec![path.to_path_buf()]);
    }
    if !path.is_dir() {
        bail!("observed data {}: no such file or folder", path.display());
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(path)
        .with_context(|| format!("cannot list {}", path.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()),
                Some(ref e) if ["mseed", "miniseed", "ms", "sac"].contains(&e.as_str())
            )
        })
        .collect();
    v.sort();
    if v.is_empty() {
        bail!(
            "observed data {}: no *.mseed, *.miniseed, *.ms or *.sac files in this folder",
            path.display()
        );
    }
    Ok(v)
}

fn is_run_file(path: &Path) -> bool {
    path.is_file()
        && matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("h5") | Some("hdf5")
        )
}

/// Load observed data. `stations` is needed for MiniSEED and SAC;
/// `noise_level` (physical units) for a run file.
pub fn load(
    path: &Path,
    stations: Option<&Path>,
    noise_level: Option<f64>,
) -> anyhow::Result<Observed> {
    if is_run_file(path) {
        return load_run_file(path, noise_level);
    }
    let Some(sp) = stations else {
        bail!(
            "observed data {}: MiniSEED and SAC data need a station file (--stations FILE): positions, directions, responses and the origin time",
            path.display()
        );
    };
    let sf = StationFile::load(sp)?;
    let origin = sf.origin_ns()?;
    let mut traces: Vec<(PathBuf, Trace)> = Vec::new();
    for f in data_files(path)? {
        let is_sac = f
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("sac"));
        if is_sac {
            traces.push((f.clone(), seismic_io::read_sac(&f)?));
        } else {
            for t in seismic_io::read_mseed(&f)? {
                traces.push((f.clone(), t));
            }
        }
    }
    let mut channels = Vec::new();
    for st in &sf.stations {
        for ch in &st.channels {
            let id = format!("{}.{}.{}.{}", st.network, st.name, st.location, ch.code);
            let segs: Vec<&(PathBuf, Trace)> =
                traces.iter().filter(|(_, t)| t.id() == id).collect();
            let response = ch.response();
            let mut c = ObservedChannel {
                station: st.name.clone(),
                id: id.clone(),
                position: st.position,
                direction: ch.direction,
                quantity: ch.quantity,
                response: Some(response.clone()),
                t0: 0.0,
                dt: 0.0,
                data: Vec::new(),
                noise: 0.0,
                corr: 1.0,
                flags: Vec::new(),
                notes: Vec::new(),
            };
            if segs.is_empty() {
                c.flags.push("no data for this channel".into());
                channels.push(c);
                continue;
            }
            let first = &segs[0].1;
            c.dt = 1.0 / first.sample_rate;
            c.t0 = (first.start_ns - origin) as f64 * 1e-9;
            response.check(first.sample_rate, &format!("{} {id}", sp.display()))?;
            if segs.len() > 1 {
                let gaps: Vec<String> = segs
                    .windows(2)
                    .map(|w| {
                        let a = w[0].1.end_ns() as f64 * 1e-9 - origin as f64 * 1e-9;
                        let b = w[1].1.start_ns as f64 * 1e-9 - origin as f64 * 1e-9;
                        format!("{:.6} s to {:.6} s", a, b)
                    })
                    .collect();
                c.flags.push(format!(
                    "{} segments (gap or overlap: {}); not merged or interpolated",
                    segs.len(),
                    gaps.join(", ")
                ));
            }
            let counts = &first.data;
            if let Some(cl) = ch.clip_counts {
                let n = counts.iter().filter(|v| v.abs() >= 0.999 * cl).count();
                if n > 0 {
                    c.flags.push(format!(
                        "clipped: {n} samples at the digitiser's full scale {cl} counts"
                    ));
                }
            } else if let Some(n) = flat_top(counts) {
                c.flags.push(format!(
                    "suspected clipping: {n} consecutive samples at the trace's extreme (give clip_counts in the station file to check against the full scale)"
                ));
            }
            c.data = counts.iter().map(|v| v / ch.sensitivity).collect();
            finish_noise(&mut c, noise_level, &segs[0].0)?;
            channels.push(c);
        }
    }
    // Every trace must belong to a station channel.
    for (f, t) in &traces {
        if !channels.iter().any(|c| c.id == t.id()) {
            bail!(
                "trace {} in {} has no entry in the station file {} (add the station and channel, or remove the file)",
                t.id(),
                f.display(),
                sp.display()
            );
        }
    }
    Ok(Observed {
        source: format!("{} with stations {}", path.display(), sp.display()),
        channels,
        features: None,
    })
}

/// Length of the longest run (>= 3) of samples equal to the trace's
/// largest absolute value, if any.
fn flat_top(x: &[f64]) -> Option<usize> {
    let m = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if m == 0.0 {
        return None;
    }
    let (mut best, mut run) = (0usize, 0usize);
    for v in x {
        if v.abs() == m {
            run += 1;
            best = best.max(run);
        } else {
            run = 0;
        }
    }
    (best >= 3).then_some(best)
}

/// Remove the pre-event mean and measure the noise and its correlation.
fn finish_noise(
    c: &mut ObservedChannel,
    noise_level: Option<f64>,
    file: &Path,
) -> anyhow::Result<()> {
    let n_pre = (0..c.data.len()).take_while(|&i| c.time(i) < -c.dt).count();
    if n_pre >= MIN_PRE_EVENT {
        let pre = &c.data[..n_pre];
        let mean = pre.iter().sum::<f64>() / n_pre as f64;
        for v in c.data.iter_mut() {
            *v -= mean;
        }
        let pre = &c.data[..n_pre];
        let var = pre.iter().map(|v| v * v).sum::<f64>() / (n_pre - 1) as f64;
        c.noise = var.sqrt();
        c.corr = correlation_length(pre);
    }
    if let Some(l) = noise_level {
        c.noise = l;
    }
    if !(c.noise > 0.0 && c.noise.is_finite()) {
        if n_pre < MIN_PRE_EVENT {
            bail!(
                "{} ({}): {n_pre} samples before the impact, at least {MIN_PRE_EVENT} are needed to measure the noise; give --noise-level in {}",
                c.id,
                file.display(),
                c.quantity.unit()
            );
        }
        c.flags
            .push("no noise before the impact (a constant record)".into());
    }
    Ok(())
}

/// Samples per independent sample: `1 + 2 sum rho_k` up to the first
/// non-positive autocorrelation (at most a quarter of the window), at
/// least 1.
pub fn correlation_length(x: &[f64]) -> f64 {
    let n = x.len();
    let r0: f64 = x.iter().map(|v| v * v).sum();
    if r0 == 0.0 {
        return 1.0;
    }
    let mut s = 0.0;
    for k in 1..n / 4 {
        let rk: f64 = (0..n - k).map(|i| x[i] * x[i + k]).sum::<f64>() / r0;
        if rk <= 0.0 {
            break;
        }
        s += rk;
    }
    (1.0 + 2.0 * s).max(1.0)
}

/// A run file's sensors as observed data: three channels each (x, y, z;
/// codes HN1, HN2, HNZ), acceleration, no instrument; the noise level must
/// be given.
fn load_run_file(path: &Path, noise_level: Option<f64>) -> anyhow::Result<Observed> {
    let Some(level) = noise_level else {
        bail!(
            "observed run file {}: a run file has no record before the impact to measure the noise; give --noise-level (m/s^2)",
            path.display()
        );
    };
    let f = hdf5::File::open(path)
        .with_context(|| format!("cannot open the run file {}", path.display()))?;
    let complete: u8 = f
        .attr("complete")
        .and_then(|a| a.read_scalar())
        .with_context(|| {
            format!(
                "{}: no `complete` attribute: not a cosim run file",
                path.display()
            )
        })?;
    if complete != 1 {
        bail!(
            "observed run file {}: the run stopped early (complete = 0); its records are not whole",
            path.display()
        );
    }
    let g = f
        .group("sensors")
        .with_context(|| format!("{}: no /sensors group", path.display()))?;
    let mut channels = Vec::new();
    for name in g.member_names()? {
        let sg = g.group(&name)?;
        let pos: Vec<f64> = sg
            .attr("position")
            .and_then(|a| a.read_raw())
            .with_context(|| format!("{}: /sensors/{name} has no position", path.display()))?;
        let time: Vec<f64> = sg.dataset("time")?.read_raw()?;
        let acc: Vec<f64> = sg.dataset("acc")?.read_raw()?;
        if pos.len() != 3 || acc.len() != 3 * time.len() || time.len() < 2 {
            bail!(
                "{}: /sensors/{name}: position must have 3 values and acc (T,3) match time (T)",
                path.display()
            );
        }
        let dt = time[1] - time[0];
        for (k, code) in ["HN1", "HN2", "HNZ"].iter().enumerate() {
            let mut dir = [0.0; 3];
            dir[k] = 1.0;
            channels.push(ObservedChannel {
                station: name.clone(),
                id: format!("XX.{name}..{code}"),
                position: [pos[0], pos[1], pos[2]],
                direction: dir,
                quantity: Quantity::Acceleration,
                response: None,
                t0: time[0],
                dt,
                data: (0..time.len()).map(|i| acc[3 * i + k]).collect(),
                noise: level,
                corr: 1.0,
                flags: Vec::new(),
                notes: Vec::new(),
            });
        }
    }
    Ok(Observed {
        source: format!(
            "{} (run file, noise level {level} m/s^2 given)",
            path.display()
        ),
        channels,
        features: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_tops_are_found() {
        assert_eq!(flat_top(&[0.0, 1.0, 5.0, 5.0, 5.0, 2.0]), Some(3));
        assert_eq!(flat_top(&[0.0, 1.0, 5.0, 5.0, 2.0]), None);
        assert_eq!(flat_top(&[0.0, -5.0, -5.0, 5.0, 5.0]), Some(4));
    }

    #[test]
    fn correlation_length_of_white_and_smoothed_noise() {
        // Deterministic pseudo-random noise (an LCG): white gives ~1; a
        // 4-point moving average of it has rho_k = (4 - k) / 4, so
        // 1 + 2 (3 + 2 + 1) / 4 = 4.
        let mut s: u64 = 12345;
        let white: Vec<f64> = (0..4000)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let w = correlation_length(&white);
        assert!(w < 1.3, "{w}");
        let smooth: Vec<f64> = white.windows(4).map(|w| w.iter().sum::<f64>()).collect();
        let c = correlation_length(&smooth);
        assert!((c - 4.0).abs() < 0.6, "{c}");
    }
}
