//! `cosim synth`: observed-like data with effects hidden in it.
//!
//! The model config with the given effects is run; each sensor becomes a
//! three-component accelerometer station (`HNZ` up, `HN1` along x, `HN2`
//! along y), written as MiniSEED (Steim-2 counts by default) or SAC with a
//! station file, and nothing else: no config, no run file, nothing that
//! names the effect.
//!
//! What makes it realistic:
//! - a pre-event record (`--pre-event`, default 2 ms) of noise only, as a
//!   triggered recorder keeps;
//! - the instrument: a piezoelectric accelerometer of 1.02 mV/(m/s^2)
//!   (10 mV/g) on a 24-bit +-10 V digitiser, 855 counts per m/s^2, full
//!   scale 8,388,607 counts (about 9,800 m/s^2: near-source channels clip,
//!   as they do in the lab); band 0.5 Hz (1 pole) to 10 kHz (2 poles), the
//!   sensor's specified range;
//! - noise: Gaussian, through the same band, of one level for every channel
//!   (a property of the recorder, not of the signal): its RMS is the median
//!   of the peaks of the channels that record the impact (a channel whose
//!   model signal is below `SILENT` of the largest peak, such as the
//!   horizontal channels of a station on the axis, does not count) times
//!   `10^(-SNR/20)` (`--noise-snr`, dB), then rounded to counts; a level
//!   below one count is refused (the records would be constant). Seeded
//!   (`--seed`): the same arguments give the same files.
//!
//! Besides the catalog effects, perturbations that the catalog lacks (for
//! testing that the diagnosis does not misname them), none stated in the
//! station file:
//! - `sensor_gain.NAME=F`: station NAME's gain off by the factor F > 0 on
//!   its three channels;
//! - `sensor_gain.NAME.CHA=F`: one channel's (CHA: HNZ, HN1 or HN2) gain
//!   off by F, any finite factor: 0 makes a dead channel (noise only), a
//!   negative one a reversed channel;
//! - `--gain-jitter S`: every channel's gain times `1 + S z`, `z` a
//!   standard normal drawn from its own seeded stream (the noise's stream
//!   is the same with or without it);
//! - `impact_velocity=V` (m/s).

use super::effects;
use super::stations::{Channel, Event, Quantity, Station, StationFile};
use crate::config_file;
use anyhow::{bail, Context};
use seismic_io::{MseedEncoding, Trace};
use std::path::PathBuf;

/// Arguments of `cosim synth`.
#[derive(clap::Args, Debug)]
pub struct SynthArgs {
    /// The model config (TOML); the embedded tank case (`examples/avgr_pumice/cosim.toml`) when absent.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// A hidden effect, `NAME=VALUE` (repeatable; `cosim diagnose --list-effects`).
    #[arg(long = "effect")]
    pub effects: Vec<String>,
    /// Signal-to-noise ratio, dB (median channel peak over noise RMS).
    #[arg(long, default_value_t = 40.0)]
    pub noise_snr: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Noise-only record before the impact, s.
    #[arg(long, default_value_t = 2.0e-3)]
    pub pre_event: f64,
    /// File format: `mseed` (one file a station, three channels) or `sac`
    /// (one file a channel).
    #[arg(long, default_value = "mseed", value_parser = ["mseed", "sac"])]
    pub format: String,
    /// MiniSEED encoding: `steim2` (compressed counts, as recorders write),
    /// `int32`, `float32` or `float64`.
    #[arg(long, default_value = "steim2", value_parser = ["steim2", "int32", "float32", "float64"])]
    pub encoding: String,
    /// Each channel's gain off by `1 + S z`, `z` standard normal (seeded;
    /// not stated in the station file), a fraction.
    #[arg(long, default_value_t = 0.0)]
    pub gain_jitter: f64,
    /// Also write the run's features (arrival and peak per station, move-out
    /// per line) as a features file for `cosim diagnose --observed-features`.
    #[arg(long)]
    pub features_out: Option<PathBuf>,
    /// The features' standard deviation, a fraction of each value (times at
    /// least two samples); the values are drawn about the model's with it.
    #[arg(long, default_value_t = 0.03)]
    pub feature_sigma: f64,
    /// Output folder (waveform files and stations.toml).
    #[arg(long)]
    pub out: PathBuf,
}

/// The three channels of a station: code, direction, and the index of
/// the model's component.
pub const COMPONENTS: [(&str, [f64; 3], usize); 3] = [
    ("HNZ", [0.0, 0.0, 1.0], 2),
    ("HN1", [1.0, 0.0, 0.0], 0),
    ("HN2", [0.0, 1.0, 0.0], 1),
];

/// Counts per m/s^2.
pub const SENSITIVITY: f64 = 855.0;
/// A channel whose peak is below this fraction of the largest channel's
/// records nothing (round-off at most) and does not set the noise level.
pub const SILENT: f64 = 1e-12;

/// Full scale, counts.
pub const FULL_SCALE: f64 = 8_388_607.0;
/// Origin time of synthetic events.
pub const ORIGIN: &str = "2026-01-01T00:00:00.000000Z";

/// A seeded Gaussian source (splitmix64 and Box-Muller).
pub struct Gauss {
    state: u64,
    spare: Option<f64>,
}

impl Gauss {
    /// Seeded.
    pub fn new(seed: u64) -> Gauss {
        Gauss {
            state: seed ^ 0x9e37_79b9_7f4a_7c15,
            spare: None,
        }
    }
    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// A standard normal sample.
    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u, v) = (self.uniform(), self.uniform());
        let r = (-2.0 * u.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * v).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// Run `cosim synth`.
pub fn run(a: SynthArgs) -> anyhow::Result<()> {
    let base = config_file::load_tank(a.config.as_deref())?;
    let mut cfg = base.config.clone();
    let mut gains: Vec<(String, f64)> = Vec::new();
    for s in &a.effects {
        let (name, value) = effects::parse_assignment(s)?;
        if let Some(target) = name.strip_prefix("sensor_gain.") {
            let (st, cha) = match target.split_once('.') {
                Some((st, cha)) => (st, Some(cha)),
                None => (target, None),
            };
            if !cfg.sensors.iter().any(|x| x.name == st) {
                bail!("--effect {s}: no sensor {st:?} in the config");
            }
            match cha {
                None if !(value.is_finite() && value > 0.0) => {
                    bail!("--effect {s}: a station's gain factor must be positive (give sensor_gain.{st}.CHA=F for one channel, where 0 or a negative factor is allowed)")
                }
                Some(c) if !COMPONENTS.iter().any(|(code, _, _)| *code == c) => {
                    bail!("--effect {s}: no channel {c:?} (HNZ, HN1 or HN2)")
                }
                Some(_) if !value.is_finite() => {
                    bail!("--effect {s}: the gain factor must be a finite number")
                }
                _ => {}
            }
            gains.push((target.to_string(), value));
        } else if name == "impact_velocity" {
            cfg.impactor.velocity = value;
        } else {
            let e = effects::find(&name)?;
            e.check(value)?;
            e.apply(&base.config, &mut cfg, value);
        }
    }
    if !(a.noise_snr.is_finite() && a.noise_snr > 0.0) {
        bail!(
            "--noise-snr {} must be a positive number of dB",
            a.noise_snr
        );
    }
    if !(a.gain_jitter >= 0.0 && a.gain_jitter < 0.5) {
        bail!(
            "--gain-jitter {} must be a fraction in [0, 0.5)",
            a.gain_jitter
        );
    }
    if !(a.feature_sigma > 0.0 && a.feature_sigma < 1.0) {
        bail!(
            "--feature-sigma {} must be a fraction in (0, 1)",
            a.feature_sigma
        );
    }
    if a.pre_event.is_nan() || a.pre_event < 0.0 {
        bail!("--pre-event {} must be >= 0 s", a.pre_event);
    }
    for s in &cfg.sensors {
        if s.name.len() > 5 {
            bail!(
                "sensor {:?}: a station code has at most 5 characters",
                s.name
            );
        }
    }
    cfg.output.snapshots.clear();
    cfg.coupling.radii.clear();
    let text = toml::to_string(&cfg).context("serialising the synthetic config")?;
    let loaded = config_file::parse(&text, &format!("{} (synth)", base.origin), &base.dir)?;
    // The run goes to a private folder that is removed: its run file names
    // the config and so the effect.
    let work = std::env::temp_dir().join(format!("cosim-synth-{}-{}", std::process::id(), a.seed));
    let _ = std::fs::remove_dir_all(&work);
    let result = crate::near_stage::run_near(&loaded, &work, None);
    let _ = std::fs::remove_dir_all(&work);
    let o = result.context("the synthetic run")?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let dt = cfg.output.sensor_interval;
    if let Some(path) = &a.features_out {
        let text = super::synth_features::features_file(
            &o.sensors,
            dt,
            cfg.time.end,
            a.feature_sigma,
            a.seed,
        )?;
        crate::atomic_file::write_atomic(path, text.as_bytes())?;
    }
    // The sample rate as the integer it is meant to be (1 / 1e-5 is not
    // exactly 1e5 in floating point).
    let fs = if ((1.0 / dt) - (1.0 / dt).round()).abs() < 1e-6 {
        (1.0 / dt).round()
    } else {
        1.0 / dt
    };
    let n_pre = (a.pre_event / dt).round() as usize;
    let channel = |code: &str, dir: [f64; 3]| Channel {
        code: code.to_string(),
        direction: dir,
        quantity: Quantity::Acceleration,
        sensitivity: SENSITIVITY,
        highpass_hz: Some(0.5),
        highpass_order: 1,
        lowpass_hz: Some(1.0e4_f64.min(0.4 * fs)),
        lowpass_order: 2,
        clip_counts: Some(FULL_SCALE),
    };
    let comps = COMPONENTS;
    // Clean signals through the instrument, physical units.
    let mut clean: Vec<(String, Vec<Vec<f64>>)> = Vec::new();
    for s in &o.sensors {
        let resp = channel("HNZ", [0.0, 0.0, 1.0]).response();
        let chans: Vec<Vec<f64>> = comps
            .iter()
            .map(|(_, _, k)| {
                let mut x = vec![0.0; n_pre];
                x.extend(s.acc.iter().map(|v| v[*k]));
                resp.shape(&x, fs)
            })
            .collect();
        clean.push((s.name.clone(), chans));
    }
    // The median over the channels that record the impact: the axis
    // stations lie on the sector's apex edge, whose rollers leave them
    // vertical motion only, so their horizontal channels are exactly zero,
    // and a median that counted them fell on them when they were many
    // (measured on the quick example, 14 of 45 channels with the shallow
    // line's far end nearly silent: 6.2e-3 m/s^2, the noise below one count
    // and every record constant before the impact).
    let all: Vec<f64> = clean
        .iter()
        .flat_map(|(_, c)| {
            c.iter()
                .map(|x| x.iter().fold(0.0f64, |m, v| m.max(v.abs())))
        })
        .collect();
    let largest = all.iter().copied().fold(0.0f64, f64::max);
    let mut peaks: Vec<f64> = all.into_iter().filter(|&p| p > SILENT * largest).collect();
    if peaks.is_empty() {
        bail!("--config: the model records no motion at any sensor: no noise level can be set from it");
    }
    peaks.sort_by(f64::total_cmp);
    let median = peaks[peaks.len() / 2];
    let rms = median * 10f64.powf(-a.noise_snr / 20.0);
    if rms * SENSITIVITY < 1.0 {
        bail!(
            "--noise-snr {}: the noise would be {:.2e} m/s^2 RMS, below one count ({:.2e} m/s^2) of the digitiser: every record would be constant before the impact; give a lower SNR (the median channel peak is {median:.3e} m/s^2)",
            a.noise_snr,
            rms,
            1.0 / SENSITIVITY
        );
    }
    let mut g = Gauss::new(a.seed);
    // The gains' own stream: the noise is the same with or without them.
    let mut gj = Gauss::new(a.seed ^ 0x5eed_6a19_0000_0001);
    let origin = seismic_io::parse_utc(ORIGIN)?;
    let start_ns = origin - (n_pre as f64 * dt * 1e9).round() as i64;
    let mut stations = Vec::new();
    for (k, (name, chans)) in clean.iter().enumerate() {
        let station_gain = gains.iter().find(|(n, _)| n == name).map_or(1.0, |g| g.1);
        let mut traces = Vec::new();
        for (c, (code, _, _)) in comps.iter().enumerate() {
            let channel_gain = gains
                .iter()
                .find(|(n, _)| *n == format!("{name}.{code}"))
                .map_or(1.0, |g| g.1);
            let gain = station_gain * channel_gain * (1.0 + a.gain_jitter * gj.normal());
            let resp = channel(code, [0.0; 3]).response();
            let white: Vec<f64> = (0..chans[c].len()).map(|_| g.normal()).collect();
            let shaped = resp.shape(&white, fs);
            let srms = (shaped.iter().map(|v| v * v).sum::<f64>() / shaped.len() as f64).sqrt();
            let data: Vec<f64> = chans[c]
                .iter()
                .zip(&shaped)
                .map(|(x, nz)| {
                    let counts = (gain * x + rms * nz / srms.max(1e-300)) * SENSITIVITY;
                    counts.round().clamp(-FULL_SCALE, FULL_SCALE)
                })
                .collect();
            traces.push(Trace {
                network: "XX".into(),
                station: name.clone(),
                location: String::new(),
                channel: code.to_string(),
                start_ns,
                sample_rate: fs,
                data,
            });
        }
        if a.format == "sac" {
            for t in &traces {
                seismic_io::write_sac(&a.out.join(format!("{}.sac", t.id())), t)?;
            }
        } else {
            let enc = match a.encoding.as_str() {
                "int32" => MseedEncoding::Int32,
                "float32" => MseedEncoding::Float32,
                "float64" => MseedEncoding::Float64,
                _ => MseedEncoding::Steim2,
            };
            seismic_io::write_mseed(&a.out.join(format!("XX.{name}.mseed")), &traces, enc)?;
        }
        stations.push(Station {
            network: "XX".into(),
            name: name.clone(),
            location: String::new(),
            position: o.sensors[k].position,
            channels: comps.iter().map(|(code, d, _)| channel(code, *d)).collect(),
        });
    }
    let sf = StationFile {
        event: Event {
            origin_time: ORIGIN.into(),
        },
        stations,
    };
    sf.save(&a.out.join("stations.toml"))?;
    eprintln!(
        "synth: {} stations x 3 channels, {} samples each at {} Hz ({} before the impact), noise RMS {:.3e} m/s^2 ({} dB below the median peak {:.3e} m/s^2); wrote {}",
        clean.len(),
        clean.first().map_or(0, |c| c.1[0].len()),
        fs,
        n_pre,
        rms,
        a.noise_snr,
        median,
        a.out.display()
    );
    Ok(())
}
