//! `cosim synth --features-out F`: the synthetic run's features written as
//! a features file ([`super::observed_features`]), as a paper would publish
//! them: per station the arrival time and the peak acceleration (of the
//! vector's norm), and per line of at least three stations (vertical,
//! shallow, oblique, as the comparison groups them) the move-out speed.
//!
//! Each value is drawn about the model's own with its stated sigma
//! (`--feature-sigma`, a fraction of the value; times at least two sample
//! intervals), from a seeded stream of its own: the features are as
//! uncertain as they say, and the file names neither the model nor the
//! hidden effects.

use super::compare::line_of;
use super::observed_features::{ObservedFeatures, Series};
use super::synth::Gauss;
use near_field::sensors::SensorSeries;
use std::fmt::Write as _;

/// The features file of the run `sensors`, sampled every `dt` up to
/// `end`, with relative sigma `rel`, values drawn with `seed`.
pub fn features_file(
    sensors: &[SensorSeries],
    dt: f64,
    end: f64,
    rel: f64,
    seed: u64,
) -> anyhow::Result<String> {
    let mut head = String::new();
    let _ = writeln!(
        head,
        "# Features of a synthetic run (cosim synth, seed {seed}): each value drawn about the model's\n# own with its sigma ({rel} of the value; times at least two samples)."
    );
    let _ = writeln!(
        head,
        "[source]\nreference = \"cosim synth, seed {seed}\"\n\n[record]\ndt = {dt:e}\nend = {end:e}\n"
    );
    for s in sensors {
        let p = s.position;
        let _ = writeln!(
            head,
            "[[station]]\nname = \"{}\"\nposition = [{:?}, {:?}, {:?}]\n",
            s.name, p[0], p[1], p[2]
        );
    }
    // The features to measure, as file entries with placeholder values.
    let mut entries: Vec<(String, bool)> = Vec::new();
    for s in sensors {
        entries.push((
            format!("kind = \"arrival\"\nstation = \"{}\"", s.name),
            true,
        ));
        entries.push((format!("kind = \"peak\"\nstation = \"{}\"", s.name), false));
    }
    for line in ["vertical", "shallow", "oblique"] {
        let members: Vec<&str> = sensors
            .iter()
            .filter(|s| line_of(s.position) == line)
            .map(|s| s.name.as_str())
            .collect();
        if members.len() >= 3 {
            let list: Vec<String> = members.iter().map(|m| format!("\"{m}\"")).collect();
            entries.push((
                format!("kind = \"moveout\"\nstations = [{}]", list.join(", ")),
                false,
            ));
        }
    }
    let template = format!("{head}{}", body(&entries, &vec![(1.0, 1.0); entries.len()]));
    let f = ObservedFeatures::parse(&template, "synthetic features")?;
    let measured = f.measure(&|name: &str| {
        sensors.iter().find(|s| s.name == name).map(|s| Series {
            time: &s.time,
            acc: &s.acc,
            vel: &s.vel,
            disp: &s.disp,
        })
    });
    let mut g = Gauss::new(seed ^ 0xfea7_0e5f_0000_0002);
    let mut values = Vec::new();
    let mut kept = Vec::new();
    for ((e, is_time), m) in entries.iter().zip(measured) {
        let Some(v) = m else { continue };
        let mut sigma = rel * v.abs();
        if *is_time {
            sigma = sigma.max(2.0 * dt);
        }
        values.push((v + sigma * g.normal(), sigma));
        kept.push((e.clone(), *is_time));
    }
    if kept.is_empty() {
        anyhow::bail!("--features-out: no feature could be measured on the synthetic run");
    }
    Ok(format!("{head}{}", body(&kept, &values)))
}

/// The `[[feature]]` entries with their values and sigmas.
fn body(entries: &[(String, bool)], values: &[(f64, f64)]) -> String {
    let mut b = String::new();
    for ((e, _), (v, s)) in entries.iter().zip(values) {
        let _ = writeln!(b, "[[feature]]\n{e}\nvalue = {v:e}\nsigma = {s:e}\n");
    }
    b
}
