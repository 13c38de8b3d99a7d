//! The station file: where each sensor is, what each channel measures, in
//! which direction, with which response, and when the impact happened.
//!
//! A TOML file (written by `cosim synth`, or by hand for measured data):
//!
//! ```toml
//! [event]
//! origin_time = "2026-01-01T00:00:00.000000Z"  # UTC of the impactor's first contact (model t = 0)
//!
//! [[station]]
//! network = "XX"
//! name = "V21"
//! location = ""                  # optional
//! position = [0.0, 0.0, -0.21]   # m, model frame: z up, impact point at the origin
//!
//! [[station.channel]]
//! code = "HNZ"
//! direction = [0.0, 0.0, 1.0]    # unit vector of positive motion
//! quantity = "acceleration"      # "acceleration" (m/s^2), "velocity" (m/s) or "displacement" (m)
//! sensitivity = 100.0            # counts per unit of the quantity
//! highpass_hz = 5.0              # optional Butterworth corner, with highpass_order (default 1)
//! lowpass_hz = 20000.0           # optional Butterworth corner, with lowpass_order (default 2)
//! clip_counts = 8388607          # optional: the digitiser's full scale
//! ```
//!
//! Every key is checked; a missing position, an unknown quantity or a
//! direction that is not a unit vector is an error naming the file, the
//! station and the channel.

use super::response::Response;
use anyhow::{anyhow, bail, Context};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a channel measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Quantity {
    /// m/s^2.
    Acceleration,
    /// m/s.
    Velocity,
    /// m.
    Displacement,
}

impl Quantity {
    /// SI unit.
    pub fn unit(&self) -> &'static str {
        match self {
            Quantity::Acceleration => "m/s^2",
            Quantity::Velocity => "m/s",
            Quantity::Displacement => "m",
        }
    }
}

/// The event.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// UTC of first contact, ISO 8601.
    pub origin_time: String,
}

/// One channel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// SEED channel code (3 characters).
    pub code: String,
    /// Unit vector of positive motion, model frame.
    pub direction: [f64; 3],
    /// What it measures.
    pub quantity: Quantity,
    /// Counts per unit of the quantity.
    pub sensitivity: f64,
    /// High-pass corner, Hz (none when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub highpass_hz: Option<f64>,
    /// High-pass order, 1..8 (default 1).
    #[serde(default = "one")]
    pub highpass_order: u32,
    /// Low-pass corner, Hz (none when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lowpass_hz: Option<f64>,
    /// Low-pass order, 1..8 (default 2).
    #[serde(default = "two")]
    pub lowpass_order: u32,
    /// Digitiser full scale, counts (absent: not known, not checked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clip_counts: Option<f64>,
}

fn one() -> u32 {
    1
}
fn two() -> u32 {
    2
}

impl Channel {
    /// Its response.
    pub fn response(&self) -> Response {
        Response {
            sensitivity: self.sensitivity,
            highpass_hz: self.highpass_hz,
            highpass_order: self.highpass_order,
            lowpass_hz: self.lowpass_hz,
            lowpass_order: self.lowpass_order,
        }
    }
}

/// One station.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Station {
    /// Network code (2 characters at most).
    pub network: String,
    /// Station code (5 characters at most).
    pub name: String,
    /// Location code.
    #[serde(default)]
    pub location: String,
    /// Position, m, model frame.
    pub position: [f64; 3],
    /// Its channels.
    #[serde(rename = "channel")]
    pub channels: Vec<Channel>,
}

/// A station file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationFile {
    /// The event.
    pub event: Event,
    /// The stations.
    #[serde(rename = "station")]
    pub stations: Vec<Station>,
}

impl StationFile {
    /// Read and check a station file.
    pub fn load(path: &Path) -> anyhow::Result<StationFile> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read station file {}", path.display()))?;
        let f: StationFile =
            toml::from_str(&text).map_err(|e| anyhow!("station file {}: {e}", path.display()))?;
        f.check(&path.display().to_string())?;
        Ok(f)
    }

    /// The origin time, ns since the epoch.
    pub fn origin_ns(&self) -> anyhow::Result<i64> {
        seismic_io::parse_utc(&self.event.origin_time)
            .with_context(|| format!("event.origin_time = {:?}", self.event.origin_time))
    }

    /// Check the values; `file` names the file in errors.
    pub fn check(&self, file: &str) -> anyhow::Result<()> {
        self.origin_ns()
            .with_context(|| format!("station file {file}"))?;
        if self.stations.is_empty() {
            bail!("station file {file}: no [[station]] entries");
        }
        let mut seen = std::collections::BTreeSet::new();
        for s in &self.stations {
            let at = format!("station file {file}, station {:?}", s.name);
            if s.name.is_empty() || s.name.len() > 5 || s.network.len() > 2 {
                bail!("{at}: name must be 1-5 characters and network at most 2 (SEED codes)");
            }
            if !seen.insert((s.network.clone(), s.name.clone(), s.location.clone())) {
                bail!("{at}: listed twice");
            }
            if s.position.iter().any(|v| !v.is_finite()) {
                bail!("{at}: position {:?} is not finite", s.position);
            }
            if s.channels.is_empty() {
                bail!("{at}: no [[station.channel]] entries");
            }
            for c in &s.channels {
                let at = format!("{at}, channel {:?}", c.code);
                if c.code.len() != 3 {
                    bail!("{at}: a channel code has 3 characters");
                }
                let n = c.direction.iter().map(|v| v * v).sum::<f64>().sqrt();
                if (n - 1.0).abs() >= 1e-3 || !n.is_finite() {
                    bail!(
                        "{at}: direction {:?} must be a unit vector (its length is {n:.4})",
                        c.direction
                    );
                }
                if let Some(cl) = c.clip_counts {
                    if !(cl.is_finite() && cl > 0.0) {
                        bail!("{at}: clip_counts = {cl} must be positive");
                    }
                }
                if c.sensitivity <= 0.0 || !c.sensitivity.is_finite() {
                    bail!(
                        "{at}: sensitivity = {} must be positive (counts per {})",
                        c.sensitivity,
                        c.quantity.unit()
                    );
                }
            }
        }
        Ok(())
    }

    /// Write as TOML, whole.
    pub fn save(&self, path: &Path) -> anyhow::Result<()> {
        let text = toml::to_string(self).context("serialising the station file")?;
        let head = "# cosim station file: positions in the model frame (m, z up, impact at the origin),\n# origin_time = first contact; each channel's direction, quantity and response.\n";
        crate::study::report::write_whole(path, format!("{head}{text}").as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[event]
origin_time = "2026-01-01T00:00:00.000000Z"
[[station]]
network = "XX"
name = "V21"
position = [0.0, 0.0, -0.21]
[[station.channel]]
code = "HNZ"
direction = [0.0, 0.0, 1.0]
quantity = "acceleration"
sensitivity = 100.0
lowpass_hz = 20000.0
"#;

    fn parse(text: &str) -> anyhow::Result<StationFile> {
        let f: StationFile = toml::from_str(text).map_err(|e| anyhow!("t.toml: {e}"))?;
        f.check("t.toml")?;
        Ok(f)
    }

    #[test]
    fn good_file_parses_and_round_trips() {
        let f = parse(GOOD).unwrap();
        assert_eq!(f.stations[0].channels[0].lowpass_order, 2);
        let again = parse(&toml::to_string(&f).unwrap()).unwrap();
        assert_eq!(again, f);
    }

    #[test]
    fn bad_files_name_what_is_wrong() {
        let e = parse(&GOOD.replace("position = [0.0, 0.0, -0.21]\n", ""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("position"), "{e}");
        let e = parse(&GOOD.replace("\"acceleration\"", "\"strain\""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("strain") && e.contains("acceleration"), "{e}");
        let e = parse(&GOOD.replace("[0.0, 0.0, 1.0]", "[0.0, 0.0, 2.0]"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("V21") && e.contains("unit vector"), "{e}");
        let e = parse(&GOOD.replace("sensitivity", "sensitivty"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("sensitivty"), "{e}");
    }
}
