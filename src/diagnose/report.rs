//! The diagnosis's outputs: `report.md` with its PNG plots,
//! `diagnosis.json` and `updated.toml`, each written whole.

use super::channel_checks::ChannelCheck;
use super::compare::Comparison;
use super::effects::CATALOG;
use super::forward::{Forward, Modelled, RunLog};
use super::observed::Observed;
use super::report_figures::{features_png, misfit_png, ranking_png, waveforms_png};
use super::report_markdown::{report_md, unit_suffix};
use super::workflow::{Diagnosis, Named, Round};
use crate::study::report::{sig, write_json, write_whole};
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::path::Path;

/// Where the misfit sits, per station.
#[derive(Clone, Debug, Serialize)]
pub struct StationMisfit {
    /// Station.
    pub station: String,
    /// Its line (vertical, shallow, oblique).
    pub line: String,
    /// Distance from the impact point, m.
    pub range: f64,
    /// Depth, m.
    pub depth: f64,
    /// Chi-square before.
    pub chi2_before: f64,
    /// Chi-square after.
    pub chi2_after: f64,
    /// Independent samples.
    pub n: f64,
    /// Share of the total excess before.
    pub share_before: f64,
    /// Least-squares data/model amplitude ratio before.
    pub gain_ratio: f64,
    /// Fraction of its excess a scalar gain alone would remove.
    pub gain_explains: f64,
}

/// `diagnosis.json`.
#[derive(Debug, Serialize)]
struct DiagnosisJson<'a> {
    generated_by: String,
    cosim_version: &'static str,
    created: String,
    observed: &'a str,
    model_config: &'a str,
    model_config_sha256: String,
    named: Vec<&'a Named>,
    stop: &'a str,
    effect_values_start: std::collections::BTreeMap<&'static str, f64>,
    effect_values_end: std::collections::BTreeMap<&'static str, f64>,
    run_before: String,
    run_after: String,
    chi2_before: f64,
    chi2_after: f64,
    independent_samples: f64,
    reduced_chi2_before: f64,
    reduced_chi2_after: f64,
    per_sensor: &'a [StationMisfit],
    per_channel_before: &'a Comparison,
    per_channel_after: &'a Comparison,
    rounds: &'a [Round],
    flagged: Vec<(String, Vec<String>)>,
    corrected: Vec<(String, Vec<String>)>,
    channel_checks: &'a [ChannelCheck],
    gain_prior_sigma: f64,
    gain_suspects: Vec<GainSuspect>,
    resolution_error: ResolutionJson,
    forward_runs: RunLog,
}

/// The resolution error's summary in `diagnosis.json`.
#[derive(Debug, Serialize)]
pub(super) struct ResolutionJson {
    /// How it was estimated (empty: it was not).
    how: String,
    /// Median over the usable channels of its RMS over the data's RMS.
    pub(super) median_ratio: f64,
    /// Per usable channel: (id, RMS resolution error over RMS data).
    per_channel: Vec<(String, f64)>,
}

pub(super) fn resolution_json(obs: &Observed, w: &super::weights::Weights) -> ResolutionJson {
    let per_channel: Vec<(String, f64)> = obs
        .channels
        .iter()
        .zip(&w.resolution_ratio)
        .filter(|(c, _)| c.usable())
        .map(|(c, r)| (c.id.clone(), *r))
        .collect();
    let mut r: Vec<f64> = per_channel.iter().map(|p| p.1).collect();
    r.sort_by(f64::total_cmp);
    ResolutionJson {
        how: w.resolution_note.clone(),
        median_ratio: r.get(r.len() / 2).copied().unwrap_or(0.0),
        per_channel,
    }
}

/// A channel whose fitted gain is off ([`super::gains::suspect`]).
#[derive(Clone, Debug, Serialize)]
pub struct GainSuspect {
    /// `NET.STA.LOC.CHA`.
    pub id: String,
    /// Fitted gain against the model at the end, data over model.
    pub gain: f64,
    /// Its standard deviation.
    pub sigma: f64,
    /// Against the model as given.
    pub gain_before: f64,
}

/// Channels whose fitted gain against the model at the end is a
/// calibration suspect.
pub fn gain_suspects(d: &Diagnosis) -> Vec<GainSuspect> {
    let sg = d.weights_before.gain_sigma;
    d.after
        .channels
        .iter()
        .filter(|c| {
            super::gains::suspect(
                &super::gains::Gain {
                    value: c.gain,
                    sigma: c.gain_sigma,
                    penalty: c.gain_penalty,
                },
                sg,
            )
        })
        .map(|c| GainSuspect {
            id: c.id.clone(),
            gain: c.gain,
            sigma: c.gain_sigma,
            gain_before: d
                .before
                .channels
                .iter()
                .find(|b| b.id == c.id)
                .map_or(f64::NAN, |b| b.gain),
        })
        .collect()
}

/// Per-station misfit, before and after.
pub fn station_misfits(obs: &Observed, d: &Diagnosis) -> Vec<StationMisfit> {
    let total_excess = d.before.excess().max(1e-300);
    obs.stations()
        .into_iter()
        .map(|(st, p)| {
            let sum = |c: &Comparison| -> (f64, f64) {
                c.channels
                    .iter()
                    .filter(|m| m.station == st)
                    .fold((0.0, 0.0), |a, m| (a.0 + m.chi2, a.1 + m.n))
            };
            let (cb, n) = sum(&d.before);
            let (ca, _) = sum(&d.after);
            let (ratio, explains) = gain_check(obs, &d.weights_before, &d.model_before, &st, cb, n);
            let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            StationMisfit {
                station: st.clone(),
                line: super::compare::line_of(p).into(),
                range: r,
                depth: -p[2],
                chi2_before: cb,
                chi2_after: ca,
                n,
                share_before: (cb - n).max(0.0) / total_excess,
                gain_ratio: ratio,
                gain_explains: explains,
            }
        })
        .collect()
}

/// The data/model amplitude ratio of a station (least squares over its
/// channels) and how much of its excess that one factor removes.
fn gain_check(
    obs: &Observed,
    wt: &super::weights::Weights,
    m: &Modelled,
    st: &str,
    chi2: f64,
    n: f64,
) -> (f64, f64) {
    let mut sums = super::gains::Sums::default();
    let mut parts = Vec::new();
    for (k, c) in obs.channels.iter().enumerate() {
        if !c.usable() || c.station != st {
            continue;
        }
        for i in 0..c.data.len() {
            let y = m.channels[k][i];
            let w = wt.w[k][i];
            if c.time(i) >= 0.0 && y.is_finite() {
                sums.add(w, c.data[i], y);
                parts.push((w, c.data[i], y));
            }
        }
    }
    // No modelled signal above the noise at this station: no ratio.
    if sums.mm <= 10.0 {
        return (f64::NAN, 0.0);
    }
    let g = sums.dm / sums.mm;
    let scaled: f64 = parts.iter().map(|(w, d, y)| w * (d - g * y).powi(2)).sum();
    let excess = (chi2 - n).max(1e-300);
    (g, ((chi2 - scaled) / excess).clamp(0.0, 1.0))
}

/// Write everything into `out`.
pub fn write_all(
    out: &Path,
    fwd: &Forward,
    d: &Diagnosis,
    checks: &[ChannelCheck],
    command: &str,
) -> anyhow::Result<()> {
    let obs = fwd.observed;
    let stations = station_misfits(obs, d);
    // updated.toml: the config as given with the named effects.
    let mut cfg = fwd.base.config.clone();
    for (k, e) in CATALOG.iter().enumerate() {
        e.apply(&fwd.base.config, &mut cfg, d.end[k]);
    }
    let named: Vec<&Named> = d
        .rounds
        .iter()
        .flat_map(|r| r.named.iter().chain(r.also_named.iter()))
        .collect();
    let mut head = format!(
        "# Written by `{command}`: {} with the effects named by the diagnosis:\n",
        fwd.base.origin
    );
    if named.is_empty() {
        head.push_str("#   none (the config is unchanged)\n");
    }
    for n in &named {
        let _ = writeln!(
            head,
            "#   {} = {} +- {}{}",
            n.effect,
            sig(n.value, 4),
            sig(n.sigma, 2),
            unit_suffix(&n.unit)
        );
    }
    let text = toml::to_string(&cfg)?;
    write_whole(
        &out.join("updated.toml"),
        format!("{head}{text}").as_bytes(),
    )?;
    let mut h = Sha256::new();
    h.update(fwd.base.resolved_toml.as_bytes());
    let sha: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    let flagged: Vec<(String, Vec<String>)> = obs
        .channels
        .iter()
        .filter(|c| !c.usable())
        .map(|c| (c.id.clone(), c.flags.clone()))
        .collect();
    let corrected: Vec<(String, Vec<String>)> = obs
        .channels
        .iter()
        .filter(|c| !c.notes.is_empty())
        .map(|c| (c.id.clone(), c.notes.clone()))
        .collect();
    let suspects = gain_suspects(d);
    let json = DiagnosisJson {
        generated_by: command.to_string(),
        cosim_version: env!("CARGO_PKG_VERSION"),
        created: crate::runfile::now_iso(),
        observed: &obs.source,
        model_config: &fwd.base.origin,
        model_config_sha256: sha.clone(),
        named: named.clone(),
        stop: &d.stop,
        effect_values_start: CATALOG
            .iter()
            .zip(d.start)
            .map(|(e, v)| (e.name, v))
            .collect(),
        effect_values_end: CATALOG
            .iter()
            .zip(d.end)
            .map(|(e, v)| (e.name, v))
            .collect(),
        run_before: d.model_before.dir.display().to_string(),
        run_after: d.model_after.dir.display().to_string(),
        chi2_before: d.before.chi2,
        chi2_after: d.after.chi2,
        independent_samples: d.before.n,
        reduced_chi2_before: d.before.reduced(),
        reduced_chi2_after: d.after.reduced(),
        per_sensor: &stations,
        per_channel_before: &d.before,
        per_channel_after: &d.after,
        rounds: &d.rounds,
        flagged: flagged.clone(),
        corrected: corrected.clone(),
        channel_checks: checks,
        gain_prior_sigma: d.weights_before.gain_sigma,
        gain_suspects: suspects.clone(),
        resolution_error: resolution_json(obs, &d.weights_before),
        forward_runs: fwd.log.borrow().clone(),
    };
    write_json(&out.join("diagnosis.json"), &json)?;
    if obs.usable().next().is_some() {
        waveforms_png(out, obs, d)?;
        misfit_png(out, &stations)?;
    }
    if obs.features.is_some() {
        features_png(out, d)?;
    }
    ranking_png(out, &d.rounds)?;
    let md = report_md(
        fwd, d, &stations, &named, &flagged, &corrected, &suspects, command, &sha,
    );
    write_whole(&out.join("report.md"), md.as_bytes())
}
