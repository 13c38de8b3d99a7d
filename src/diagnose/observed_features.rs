//! Published measurements as observed data: `cosim diagnose
//! --observed-features F`, alone or beside waveforms.
//!
//! Papers publish features, not waveforms: a move-out speed per line of
//! sensors, arrival times, peak amplitudes or their ratios, the mean
//! velocity over a late window. Each is a number with its standard
//! deviation, measured on the model's records at the listed positions the
//! same way, and its residual in standard deviations joins the chi-square
//! (one independent sample each).
//!
//! ```toml
//! [source]
//! reference = "Author et al. (2024), Table 2"  # where the numbers come from (required)
//!
//! [record]                   # optional
//! dt = 1.0e-5                # s, the model's sampling of the records (default 1e-5)
//! end = 5.0e-3               # s after first contact, the record's length
//!
//! [[station]]
//! name = "V21"
//! position = [0.0, 0.0, -0.21]   # m, model frame: z up, impact point at the origin
//!
//! [[feature]]
//! kind = "arrival"           # arrival | peak | peak_ratio | moveout | late_velocity
//! station = "V21"
//! component = "z"            # z | x | y | radial | norm (default norm)
//! value = 1.45e-3            # s
//! sigma = 5.0e-5             # s, one standard deviation (> 0)
//!
//! [[feature]]
//! kind = "moveout"
//! stations = ["V10", "V15", "V21"]   # at least three
//! value = 150.0              # m/s
//! sigma = 10.0
//! ```
//!
//! What each kind measures on the model's record of the station
//! (`quantity` = acceleration, velocity or displacement, default
//! acceleration; `component` as above, `radial` being the horizontal
//! component away from the impact axis):
//! - `arrival`: the time the acceleration's component first reaches
//!   `pick` (default 0.1) of its own peak, as the studies pick the elastic
//!   wave ([`crate::study::picks::threshold_pick`]);
//! - `peak`: the largest absolute value of the quantity's component;
//! - `peak_ratio`: `peak` at `station` over `peak` at `other`;
//! - `moveout`: the inverse slope of arrival time against range over
//!   `stations` ([`crate::study::picks::fit_moveout`]);
//! - `late_velocity`: the mean velocity component over `[from, to]` (s).
//!
//! Every key is checked: an unknown key, a kind without the keys it needs,
//! a station not listed or a sigma that is not positive is an error naming
//! the file and the feature.

use crate::study::picks::{fit_moveout, threshold_pick};
use anyhow::{anyhow, bail, Context};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Default sampling of the model's records, s.
pub const DEFAULT_DT: f64 = 1.0e-5;
/// Default arrival pick, a fraction of the trace's own peak.
pub const DEFAULT_PICK: f64 = 0.1;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileToml {
    source: SourceToml,
    #[serde(default)]
    record: Option<RecordToml>,
    #[serde(default)]
    station: Vec<FeatureStation>,
    #[serde(default)]
    feature: Vec<FeatureToml>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SourceToml {
    reference: String,
    #[serde(default)]
    notes: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RecordToml {
    #[serde(default)]
    dt: Option<f64>,
    #[serde(default)]
    end: Option<f64>,
}

/// A station of a features file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureStation {
    /// Name.
    pub name: String,
    /// Position, m, model frame.
    pub position: [f64; 3],
}

/// One published measurement, as written in the file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureToml {
    /// `arrival`, `peak`, `peak_ratio`, `moveout` or `late_velocity`.
    pub kind: String,
    /// The station (all kinds but `moveout`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub station: Option<String>,
    /// The reference station of a `peak_ratio`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub other: Option<String>,
    /// The stations of a `moveout`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stations: Option<Vec<String>>,
    /// `z`, `x`, `y`, `radial` or `norm` (default `norm`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub component: Option<String>,
    /// `acceleration`, `velocity` or `displacement` (`peak`, `peak_ratio`;
    /// default acceleration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// Arrival pick, a fraction of the trace's peak (default 0.1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pick: Option<f64>,
    /// Start of a `late_velocity` window, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<f64>,
    /// End of a `late_velocity` window, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<f64>,
    /// The measured value (s, the quantity's unit, a ratio, or m/s).
    pub value: f64,
    /// Its standard deviation, same unit (> 0).
    pub sigma: f64,
}

/// What a feature measures, checked.
#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    /// Arrival time at a station, s.
    Arrival { station: usize, pick: f64 },
    /// Peak of a quantity at a station.
    Peak { station: usize, quantity: usize },
    /// Ratio of two stations' peaks.
    PeakRatio {
        station: usize,
        other: usize,
        quantity: usize,
    },
    /// Move-out velocity over stations, m/s.
    Moveout { stations: Vec<usize>, pick: f64 },
    /// Mean velocity over a window, m/s.
    LateVelocity { station: usize, from: f64, to: f64 },
}

/// A checked feature.
#[derive(Clone, Debug)]
pub struct Feature {
    /// A label for reports, e.g. `arrival at V21 (z)`.
    pub label: String,
    /// What it measures.
    pub kind: Kind,
    /// The component: 0 x, 1 y, 2 z, 3 radial, 4 norm.
    pub component: usize,
    /// Observed value.
    pub value: f64,
    /// Its standard deviation.
    pub sigma: f64,
    /// Whether a relative model error applies (amplitudes, not times).
    pub amplitude: bool,
}

/// A features file, checked.
#[derive(Clone, Debug)]
pub struct ObservedFeatures {
    /// The file.
    pub path: String,
    /// Where the numbers come from.
    pub reference: String,
    /// Stations.
    pub stations: Vec<FeatureStation>,
    /// Features.
    pub features: Vec<Feature>,
    /// Sampling of the model's records, s.
    pub dt: f64,
    /// Record length, s (0: the model config's end).
    pub end: f64,
}

const COMPONENTS: [&str; 5] = ["x", "y", "z", "radial", "norm"];
const QUANTITIES: [&str; 3] = ["acceleration", "velocity", "displacement"];
/// Each kind of feature with the optional keys it takes (`component`,
/// `value` and `sigma` apply to every kind); any other key set on it is
/// refused.
const KIND_KEYS: [(&str, &[&str]); 5] = [
    ("arrival", &["station", "pick"]),
    ("peak", &["station", "quantity"]),
    ("peak_ratio", &["station", "other", "quantity"]),
    ("moveout", &["stations", "pick"]),
    ("late_velocity", &["station", "from", "to"]),
];

impl ObservedFeatures {
    /// Read and check a features file.
    pub fn load(path: &Path) -> anyhow::Result<ObservedFeatures> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read the features file {}", path.display()))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parse and check the text of a features file named `name`.
    pub fn parse(text: &str, name: &str) -> anyhow::Result<ObservedFeatures> {
        let f: FileToml = toml::from_str(text).map_err(|e| anyhow!("features file {name}: {e}"))?;
        if f.source.reference.trim().is_empty() {
            bail!("features file {name}: [source] reference is empty: say where the numbers come from");
        }
        let _ = f.source.notes;
        let dt = f.record.as_ref().and_then(|r| r.dt).unwrap_or(DEFAULT_DT);
        let end = f.record.as_ref().and_then(|r| r.end).unwrap_or(0.0);
        if !(dt > 0.0 && dt < 1e-2) {
            bail!("features file {name}: [record] dt = {dt} must be in (0, 0.01) s");
        }
        if !(end >= 0.0 && end.is_finite()) {
            bail!("features file {name}: [record] end = {end} must be >= 0 s");
        }
        for (i, s) in f.station.iter().enumerate() {
            if s.name.is_empty() || f.station[..i].iter().any(|t| t.name == s.name) {
                bail!(
                    "features file {name}: station {} {:?}: names must be non-empty and unique",
                    i + 1,
                    s.name
                );
            }
            if s.position.iter().any(|v| !v.is_finite()) {
                bail!(
                    "features file {name}: station {:?}: position must be finite",
                    s.name
                );
            }
        }
        if f.feature.is_empty() {
            bail!("features file {name}: no [[feature]]");
        }
        let find = |k: usize, st: &Option<String>, key: &str| -> anyhow::Result<usize> {
            let s = st
                .as_ref()
                .ok_or_else(|| anyhow!("features file {name}: feature {k}: `{key}` is missing"))?;
            f.station.iter().position(|t| &t.name == s).ok_or_else(|| {
                anyhow!(
                    "features file {name}: feature {k}: {key} {s:?} is not a [[station]] of the file (listed: {})",
                    f.station.iter().map(|t| t.name.as_str()).collect::<Vec<_>>().join(", ")
                )
            })
        };
        let mut features = Vec::new();
        for (i, t) in f.feature.iter().enumerate() {
            let k = i + 1;
            if !(t.sigma > 0.0 && t.sigma.is_finite() && t.value.is_finite()) {
                bail!(
                    "features file {name}: feature {k} ({}): value must be finite and sigma positive (sigma = {})",
                    t.kind,
                    t.sigma
                );
            }
            let component = match &t.component {
                None => 4,
                Some(c) => COMPONENTS.iter().position(|x| x == c).ok_or_else(|| {
                    anyhow!(
                        "features file {name}: feature {k}: component {c:?} is not one of {}",
                        COMPONENTS.join(", ")
                    )
                })?,
            };
            let quantity = match &t.quantity {
                None => 0,
                Some(q) => QUANTITIES.iter().position(|x| x == q).ok_or_else(|| {
                    anyhow!(
                        "features file {name}: feature {k}: quantity {q:?} is not one of {}",
                        QUANTITIES.join(", ")
                    )
                })?,
            };
            let pick = t.pick.unwrap_or(DEFAULT_PICK);
            if !(pick > 0.0 && pick < 1.0) {
                bail!(
                    "features file {name}: feature {k}: pick = {pick} must be a fraction in (0, 1)"
                );
            }
            let Some((_, allowed)) = KIND_KEYS.iter().find(|(kind, _)| *kind == t.kind) else {
                bail!(
                    "features file {name}: feature {k}: kind {:?} is not one of {}",
                    t.kind,
                    KIND_KEYS.map(|(kind, _)| kind).join(", ")
                );
            };
            let set = [
                ("station", t.station.is_some()),
                ("other", t.other.is_some()),
                ("stations", t.stations.is_some()),
                ("quantity", t.quantity.is_some()),
                ("pick", t.pick.is_some()),
                ("from", t.from.is_some()),
                ("to", t.to.is_some()),
            ];
            if let Some((key, _)) = set.iter().find(|(key, on)| *on && !allowed.contains(key)) {
                bail!(
                    "features file {name}: feature {k}: `{key}` does not apply to kind {:?} (it takes {})",
                    t.kind,
                    allowed.join(", ")
                );
            }
            let st = t.station.as_deref().unwrap_or("");
            let comp = COMPONENTS[component];
            let (kind, label, amplitude) = match t.kind.as_str() {
                "arrival" => (
                    Kind::Arrival {
                        station: find(k, &t.station, "station")?,
                        pick,
                    },
                    format!("arrival at {st} ({comp}, s)"),
                    false,
                ),
                "peak" => (
                    Kind::Peak {
                        station: find(k, &t.station, "station")?,
                        quantity,
                    },
                    format!("peak {} at {st} ({comp})", QUANTITIES[quantity]),
                    true,
                ),
                "peak_ratio" => {
                    let other = find(k, &t.other, "other")?;
                    (
                        Kind::PeakRatio {
                            station: find(k, &t.station, "station")?,
                            other,
                            quantity,
                        },
                        format!(
                            "peak {} ratio {st} / {} ({comp})",
                            QUANTITIES[quantity],
                            t.other.as_deref().unwrap_or("")
                        ),
                        false,
                    )
                }
                "moveout" => {
                    let list = t.stations.as_ref().ok_or_else(|| {
                        anyhow!("features file {name}: feature {k}: a moveout needs `stations` (at least three)")
                    })?;
                    if list.len() < 3 {
                        bail!("features file {name}: feature {k}: a moveout needs at least three stations, got {}", list.len());
                    }
                    let idx = list
                        .iter()
                        .map(|s| find(k, &Some(s.clone()), "stations"))
                        .collect::<anyhow::Result<Vec<_>>>()?;
                    (
                        Kind::Moveout {
                            stations: idx,
                            pick,
                        },
                        format!("move-out over {} ({comp}, m/s)", list.join(" ")),
                        false,
                    )
                }
                "late_velocity" => {
                    let (Some(from), Some(to)) = (t.from, t.to) else {
                        bail!("features file {name}: feature {k}: a late_velocity needs `from` and `to` (s)");
                    };
                    if !(from >= 0.0 && to > from) {
                        bail!("features file {name}: feature {k}: the window [{from}, {to}] s must have 0 <= from < to");
                    }
                    (
                        Kind::LateVelocity {
                            station: find(k, &t.station, "station")?,
                            from,
                            to,
                        },
                        format!("mean velocity at {st} over {from}-{to} s ({comp}, m/s)"),
                        true,
                    )
                }
                other => unreachable!("kind {other:?} is in KIND_KEYS"),
            };
            features.push(Feature {
                label,
                kind,
                component,
                value: t.value,
                sigma: t.sigma,
                amplitude,
            });
        }
        Ok(ObservedFeatures {
            path: name.to_string(),
            reference: f.source.reference,
            stations: f.station,
            features,
            dt,
            end,
        })
    }

    /// Measure every feature on the model's records `series(station)`:
    /// per station, sample times and the three quantities' vectors
    /// (acceleration, velocity, displacement). `None` where a feature
    /// cannot be measured (no pick, a window outside the record).
    pub fn measure<'a>(&self, series: &dyn Fn(&str) -> Option<Series<'a>>) -> Vec<Option<f64>> {
        let recs: Vec<Option<Series>> = self.stations.iter().map(|s| series(&s.name)).collect();
        let comp = |s: &Series, q: usize, c: usize, p: [f64; 3]| -> Vec<f64> {
            let v = match q {
                0 => s.acc,
                1 => s.vel,
                _ => s.disp,
            };
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            v.iter()
                .map(|x| match c {
                    0..=2 => x[c],
                    3 if r > 0.0 => (x[0] * p[0] + x[1] * p[1]) / r,
                    3 => 0.0,
                    _ => (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt(),
                })
                .collect()
        };
        let peak = |y: &[f64]| y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let arrival = |st: usize, c: usize, pick: f64| -> Option<f64> {
            let s = recs[st].as_ref()?;
            let y: Vec<f64> = comp(s, 0, c, self.stations[st].position)
                .iter()
                .map(|v| v.abs())
                .collect();
            threshold_pick(s.time, &y, pick)
        };
        self.features
            .iter()
            .map(|f| match &f.kind {
                Kind::Arrival { station, pick } => arrival(*station, f.component, *pick),
                Kind::Peak { station, quantity } => {
                    let s = recs[*station].as_ref()?;
                    Some(peak(&comp(
                        s,
                        *quantity,
                        f.component,
                        self.stations[*station].position,
                    )))
                }
                Kind::PeakRatio {
                    station,
                    other,
                    quantity,
                } => {
                    let a = recs[*station].as_ref()?;
                    let b = recs[*other].as_ref()?;
                    let pa = peak(&comp(
                        a,
                        *quantity,
                        f.component,
                        self.stations[*station].position,
                    ));
                    let pb = peak(&comp(
                        b,
                        *quantity,
                        f.component,
                        self.stations[*other].position,
                    ));
                    (pb > 0.0).then(|| pa / pb)
                }
                Kind::Moveout { stations, pick } => {
                    let (mut r, mut t) = (Vec::new(), Vec::new());
                    for &st in stations {
                        let p = self.stations[st].position;
                        r.push((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt());
                        t.push(arrival(st, f.component, *pick)?);
                    }
                    fit_moveout(&r, &t).map(|m| m.velocity)
                }
                Kind::LateVelocity { station, from, to } => {
                    let s = recs[*station].as_ref()?;
                    let y = comp(s, 1, f.component, self.stations[*station].position);
                    let picked: Vec<f64> = s
                        .time
                        .iter()
                        .zip(&y)
                        .filter(|(t, _)| **t >= *from && **t <= *to)
                        .map(|(_, v)| *v)
                        .collect();
                    (!picked.is_empty() && s.time.last().is_some_and(|t| *t >= *to))
                        .then(|| picked.iter().sum::<f64>() / picked.len() as f64)
                }
            })
            .collect()
    }
}

/// A station's model record, as [`ObservedFeatures::measure`] reads it.
pub struct Series<'a> {
    /// Sample times, s.
    pub time: &'a [f64],
    /// Acceleration, m/s^2.
    pub acc: &'a [[f64; 3]],
    /// Velocity, m/s.
    pub vel: &'a [[f64; 3]],
    /// Displacement, m.
    pub disp: &'a [[f64; 3]],
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[source]
reference = "test"
[[station]]
name = "A"
position = [0.0, 0.0, -0.1]
[[station]]
name = "B"
position = [0.0, 0.0, -0.2]
[[station]]
name = "C"
position = [0.0, 0.0, -0.3]
[[feature]]
kind = "arrival"
station = "B"
component = "z"
value = 1.0e-3
sigma = 1.0e-4
[[feature]]
kind = "moveout"
stations = ["A", "B", "C"]
component = "z"
value = 100.0
sigma = 5.0
[[feature]]
kind = "peak_ratio"
station = "A"
other = "C"
component = "z"
value = 9.0
sigma = 1.0
"#;

    #[test]
    fn features_of_a_plane_wave_at_100_m_per_s() {
        let f = ObservedFeatures::parse(GOOD, "good.toml").unwrap();
        // A pulse travelling down at 100 m/s, its amplitude falling as
        // 1 / depth^2: arrivals at depth / 100 (the 10 % pick of a
        // half-sine lies a tenth of its width in), ratio A/C = 9.
        let time: Vec<f64> = (0..600).map(|i| i as f64 * 1e-5).collect();
        let rec: Vec<Vec<[f64; 3]>> = [0.1f64, 0.2, 0.3]
            .iter()
            .map(|d| {
                time.iter()
                    .map(|t| {
                        let u = (t - d / 100.0) / 5e-4;
                        let a = if (0.0..1.0).contains(&u) {
                            (std::f64::consts::PI * u).sin() / (d * d)
                        } else {
                            0.0
                        };
                        [0.0, 0.0, a]
                    })
                    .collect()
            })
            .collect();
        let zero = vec![[0.0; 3]; time.len()];
        let names = ["A", "B", "C"];
        let m = f.measure(&|s: &str| {
            let k = names.iter().position(|n| *n == s)?;
            Some(Series {
                time: &time,
                acc: &rec[k],
                vel: &zero,
                disp: &zero,
            })
        });
        let arr = m[0].unwrap();
        let shift = 5e-4 * (0.1f64).asin() / std::f64::consts::PI;
        assert!((arr - (2e-3 + shift)).abs() < 1e-5, "{arr}");
        assert!((m[1].unwrap() - 100.0).abs() < 1.0, "{:?}", m[1]);
        assert!((m[2].unwrap() - 9.0).abs() < 0.05, "{:?}", m[2]);
    }

    #[test]
    fn malformed_files_name_what_is_wrong() {
        let bad = |from: &str, to: &str| {
            let t = GOOD.replacen(from, to, 1);
            format!("{:#}", ObservedFeatures::parse(&t, "f.toml").unwrap_err())
        };
        let e = bad(
            "component = \"z\"\nvalue = 1.0e-3",
            "componnet = \"z\"\nvalue = 1.0e-3",
        );
        assert!(e.contains("f.toml") && e.contains("componnet"), "{e}");
        let e = bad("sigma = 1.0e-4", "sigma = 0.0");
        assert!(e.contains("feature 1") && e.contains("sigma"), "{e}");
        let e = bad("kind = \"arrival\"", "kind = \"arival\"");
        assert!(e.contains("arival") && e.contains("moveout"), "{e}");
        let e = bad("station = \"B\"", "station = \"Q\"");
        assert!(e.contains("\"Q\"") && e.contains("A, B, C"), "{e}");
        let e = bad(
            "stations = [\"A\", \"B\", \"C\"]",
            "stations = [\"A\", \"B\"]",
        );
        assert!(e.contains("feature 2") && e.contains("three"), "{e}");
        let e = bad("reference = \"test\"", "reference = \"\"");
        assert!(e.contains("reference"), "{e}");
        let e = bad(
            "component = \"z\"\nvalue = 100.0",
            "component = \"up\"\nvalue = 100.0",
        );
        assert!(e.contains("\"up\"") && e.contains("radial"), "{e}");
        // A key the kind does not take: named with the kind and what it takes.
        let e = bad("station = \"B\"", "station = \"B\"\nother = \"C\"");
        assert!(
            e.contains("feature 1")
                && e.contains("`other`")
                && e.contains("\"arrival\"")
                && e.contains("station, pick"),
            "{e}"
        );
        let e = bad(
            "stations = [\"A\", \"B\", \"C\"]",
            "stations = [\"A\", \"B\", \"C\"]\nquantity = \"velocity\"",
        );
        assert!(
            e.contains("feature 2") && e.contains("`quantity`") && e.contains("moveout"),
            "{e}"
        );
    }
}
