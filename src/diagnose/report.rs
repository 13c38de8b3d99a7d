//! The diagnosis's outputs: `report.md` with its PNG plots,
//! `diagnosis.json` and `updated.toml`, each written whole.

use super::channel_checks::ChannelCheck;
use super::compare::{Comparison, WINDOWS};
use super::effects::CATALOG;
use super::forward::{Forward, Modelled, RunLog};
use super::observed::Observed;
use super::workflow::{Diagnosis, Named, Round};
use crate::study::figures::Figure;
use crate::study::report::{sig, write_json, write_whole};
use far_field::plot::{Curve, COLOURS};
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
struct ResolutionJson {
    /// How it was estimated (empty: it was not).
    how: String,
    /// Median over the usable channels of its RMS over the data's RMS.
    median_ratio: f64,
    /// Per usable channel: (id, RMS resolution error over RMS data).
    per_channel: Vec<(String, f64)>,
}

fn resolution_json(obs: &Observed, w: &super::weights::Weights) -> ResolutionJson {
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

fn report_md(
    fwd: &Forward,
    d: &Diagnosis,
    stations: &[StationMisfit],
    named: &[&Named],
    flagged: &[(String, Vec<String>)],
    corrected: &[(String, Vec<String>)],
    suspects: &[GainSuspect],
    command: &str,
    sha: &str,
) -> String {
    let obs = fwd.observed;
    let mut s = String::new();
    let _ = writeln!(s, "# Diagnosis\n");
    let _ = writeln!(
        s,
        "`{command}` (cosim {}), {}.\n\n- observed: {}\n- model: {} (SHA-256 of the resolved config {})\n",
        env!("CARGO_PKG_VERSION"),
        crate::runfile::now_iso(),
        obs.source,
        fwd.base.origin,
        &sha[..16]
    );
    let _ = writeln!(s, "## Result\n");
    if named.is_empty() {
        let _ = writeln!(s, "No effect named. {}.\n", capital(&d.stop));
    } else {
        for (i, n) in named.iter().enumerate() {
            let _ = writeln!(
                s,
                "{}. **{}** = {} +- {}{} (one standard deviation; 95 %: {} .. {}): explains {:.0} % of the misfit beyond the noise (BIC gain {:.0}).",
                i + 1,
                n.effect,
                sig(n.value, 4),
                sig(n.sigma, 2),
                unit_suffix(&n.unit),
                sig(n.value - 2.0 * n.sigma, 4),
                sig(n.value + 2.0 * n.sigma, 4),
                100.0 * n.explained,
                n.delta_bic
            );
        }
        let _ = writeln!(s, "\nStopped: {}.\n", d.stop);
    }
    let _ = writeln!(
        s,
        "Total misfit: chi-square {} before, {} after, over {} independent samples (reduced {} -> {}; 1 is the noise).\n",
        sig(d.before.chi2, 4),
        sig(d.after.chi2, 4),
        sig(d.before.n, 4),
        sig(d.before.reduced(), 3),
        sig(d.after.reduced(), 3)
    );
    if obs.usable().next().is_some() {
        let _ = writeln!(
            s,
            "![waveforms](waveforms.png)\n\n![misfit by sensor](misfit_by_sensor.png)\n"
        );
    }
    if obs.features.is_some() {
        let _ = writeln!(s, "![published features](features.png)\n");
    }
    let _ = writeln!(s, "## The data\n");
    let used = obs.usable().count();
    let _ = writeln!(
        s,
        "{used} channels used, {} flagged and left out.\n",
        flagged.len()
    );
    for (id, f) in flagged {
        let _ = writeln!(s, "- {id}: {}", f.join("; "));
    }
    if !flagged.is_empty() {
        s.push('\n');
    }
    if !corrected.is_empty() {
        let _ = writeln!(s, "Corrected and used:\n");
        for (id, f) in corrected {
            let _ = writeln!(s, "- {id}: {}", f.join("; "));
        }
        s.push('\n');
    }
    let sg = d.weights_before.gain_sigma;
    if sg > 0.0 {
        let _ = writeln!(
            s,
            "Each channel's model is scaled by a fitted gain with a prior of 1 +- {} (`--gain-sigma`).",
            sig(sg, 2)
        );
        if suspects.is_empty() {
            let _ = writeln!(
                s,
                "No channel's gain is more than {} prior deviations from 1.\n",
                super::gains::SUSPECT_SIGMAS
            );
        } else {
            let _ = writeln!(
                s,
                " Calibration suspects (fitted gain more than {} prior deviations from 1; no physical effect of the catalog changes one channel's amplitude alone):\n\n| channel | gain (model at the end) | sigma | gain (model as given) |\n|---|---|---|---|",
                super::gains::SUSPECT_SIGMAS
            );
            for g in suspects {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} |",
                    g.id,
                    sig(g.gain, 3),
                    sig(g.sigma, 2),
                    sig(g.gain_before, 3)
                );
            }
            s.push('\n');
        }
    } else {
        let _ = writeln!(
            s,
            "Every channel's gain is fixed at 1 (`--gain-sigma 0`).\n"
        );
    }
    if let Some(f) = &obs.features {
        let _ = writeln!(
            s,
            "## Published features\n\n{} features from `{}` ({}), each one independent sample of the chi-square: its residual over its stated sigma, the model's own spread of it (jitter and resolution runs) and, for amplitudes, the model-error floor, in quadrature.\n\n| # | feature | observed | sigma | model as given | z | after | z |\n|---|---|---|---|---|---|---|---|",
            f.features.len(),
            f.path,
            f.reference
        );
        for (k, feat) in f.features.iter().enumerate() {
            let b = d.before.observed_features.get(k);
            let a = d.after.observed_features.get(k);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {:+.1} | {} | {:+.1} |",
                k + 1,
                feat.label,
                sig(feat.value, 4),
                sig(feat.sigma, 2),
                b.map_or("-".into(), |r| sig(r.modelled, 4)),
                b.map_or(f64::NAN, |r| r.z),
                a.map_or("-".into(), |r| sig(r.modelled, 4)),
                a.map_or(f64::NAN, |r| r.z)
            );
        }
        s.push('\n');
    }
    let _ = writeln!(s, "## Where model and data disagree (the model as given)\n");
    let mut by_share: Vec<&StationMisfit> = stations.iter().collect();
    by_share.sort_by(|a, b| b.share_before.total_cmp(&a.share_before));
    let _ = writeln!(s, "| station | line | range m | depth m | chi2/n before | chi2/n after | share of excess | data/model gain | a gain alone explains |\n|---|---|---|---|---|---|---|---|---|");
    for m in &by_share {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {:.0} % | {} | {:.0} % |",
            m.station,
            m.line,
            sig(m.range, 3),
            sig(m.depth, 2),
            sig(m.chi2_before / m.n.max(1.0), 3),
            sig(m.chi2_after / m.n.max(1.0), 3),
            100.0 * m.share_before,
            sig(m.gain_ratio, 3),
            100.0 * m.gain_explains
        );
    }
    s.push('\n');
    // Concentration and gain-like stations.
    if let Some(top) = by_share.first() {
        if top.share_before > 0.6 {
            let _ = writeln!(
                s,
                "The misfit is concentrated: station {} carries {:.0} % of it.",
                top.station,
                100.0 * top.share_before
            );
            if top.gain_explains > 0.8 {
                let _ = writeln!(
                    s,
                    " A single amplitude factor of {} on it removes {:.0} % of its misfit: this looks like a gain (calibration) error of that sensor, which no physical effect of the catalog makes.",
                    sig(top.gain_ratio, 3),
                    100.0 * top.gain_explains
                );
            }
            s.push('\n');
        }
    }
    // By line and window.
    let mut lines: Vec<(String, f64)> = Vec::new();
    for m in stations {
        match lines.iter_mut().find(|l| l.0 == m.line) {
            Some(l) => l.1 += m.share_before,
            None => lines.push((m.line.clone(), m.share_before)),
        }
    }
    let _ = writeln!(
        s,
        "By line: {}.",
        lines
            .iter()
            .map(|(l, v)| format!("{l} {:.0} %", 100.0 * v))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let mut win = [0.0; 3];
    let mut win_n = [0.0; 3];
    for c in &d.before.channels {
        for w in 0..3 {
            win[w] += c.windows[w];
            win_n[w] += c.windows_n[w];
        }
    }
    let _ = writeln!(
        s,
        "By time window (chi-square per independent sample): {}.\n",
        (0..3)
            .map(|w| format!("{} {}", WINDOWS[w], sig(win[w] / win_n[w].max(1.0), 3)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        s,
        "Features beyond 3 sigma (model minus data, in noise units):\n"
    );
    let mut feats: Vec<&super::compare::FeatureResidual> = d
        .before
        .features
        .iter()
        .filter(|f| f.z.abs() >= 3.0)
        .collect();
    feats.sort_by(|a, b| b.z.abs().total_cmp(&a.z.abs()));
    if feats.is_empty() {
        let _ = writeln!(s, "- none");
    }
    for f in feats.iter().take(20) {
        let _ = writeln!(
            s,
            "- {} at {}: data {}, model {} ({:+.1} sigma)",
            f.feature,
            f.at,
            sig(f.observed, 3),
            sig(f.modelled, 3),
            f.z
        );
    }
    let _ = writeln!(s, "\nPer channel (the model as given): relative L2, time-frequency envelope and phase misfits (Kristekova et al. 2006), the fitted gain, the model's own jitter (its records' change when K_trans moves by 0.1 %) and its resolution error, both of which the chi-square counts as model error:\n");
    let _ = writeln!(
        s,
        "| channel | chi2/n | rel. L2 | envelope | phase | gain | model jitter / data (RMS) | resolution error / data (RMS) |\n|---|---|---|---|---|---|---|---|"
    );
    let wb = &d.weights_before;
    for c in &d.before.channels {
        let k = obs.channels.iter().position(|o| o.id == c.id);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {:.1} % | {:.0} % |",
            c.id,
            sig(c.chi2 / c.n.max(1.0), 3),
            sig(c.rel_l2, 2),
            sig(c.envelope_misfit, 2),
            sig(c.phase_misfit, 2),
            sig(c.gain, 3),
            100.0 * k.map_or(0.0, |k| wb.jitter_ratio[k]),
            100.0 * k.map_or(0.0, |k| wb.resolution_ratio[k])
        );
    }
    if wb.resolution_note.is_empty() {
        let _ = writeln!(s, "\nThe resolution error was not estimated (`--resolution-check 0`, or a mesh read from a file): mesh error may be blamed on an effect.");
    } else {
        let median = resolution_json(obs, wb).median_ratio;
        let _ = writeln!(
            s,
            "\nResolution error: {}. Its median over the channels is {:.0} % of the data's RMS{}",
            wb.resolution_note,
            100.0 * median,
            if median > 0.3 {
                ": the model is not resolved at these sensors, and only an effect that changes the records by more than that can be told from the mesh's own error."
            } else {
                "."
            }
        );
    }
    // Envelope misfit by frequency, averaged over the channels.
    if let Some(first) = d.before.channels.first() {
        let dt = obs
            .channels
            .iter()
            .find(|c| c.id == first.id)
            .map_or(1e-5, |c| c.dt);
        let freqs = super::compare::tf_band(dt);
        let row = |c: &Comparison| -> Vec<f64> {
            (0..freqs.len())
                .map(|k| {
                    let v: Vec<f64> = c
                        .channels
                        .iter()
                        .filter_map(|m| m.envelope_by_frequency.get(k).copied())
                        .filter(|v| v.is_finite())
                        .collect();
                    if v.is_empty() {
                        f64::NAN
                    } else {
                        v.iter().sum::<f64>() / v.len() as f64
                    }
                })
                .collect()
        };
        let (b, a) = (row(&d.before), row(&d.after));
        let _ = writeln!(
            s,
            "\nEnvelope misfit by frequency, mean over channels where the signal is above 3 noise sigmas (positive: the model too strong in that band; Kristekova et al.'s TFEM integrated over time):\n\n| f Hz | {} |\n|---|{}\n| before | {} |\n| after | {} |",
            freqs.iter().map(|f| sig(*f, 2)).collect::<Vec<_>>().join(" | "),
            "---|".repeat(freqs.len()),
            b.iter().map(|v| signed(*v)).collect::<Vec<_>>().join(" | "),
            a.iter().map(|v| signed(*v)).collect::<Vec<_>>().join(" | ")
        );
    }
    // Features before and after.
    let _ = writeln!(
        s,
        "\nFeatures before and after (model minus data in noise units; those beyond 3 sigma before or after):\n\n| feature | at | before | after |\n|---|---|---|---|"
    );
    for fb in &d.before.features {
        let fa = d
            .after
            .features
            .iter()
            .find(|f| f.at == fb.at && f.feature == fb.feature);
        let za = fa.map_or(f64::NAN, |f| f.z);
        if fb.z.abs() >= 3.0 || za.abs() >= 3.0 {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                fb.feature,
                fb.at,
                signed(fb.z),
                signed(za)
            );
        }
    }
    let _ = writeln!(s, "\n## The search\n");
    let _ = writeln!(s, "![ranking](ranking.png)\n");
    for (i, r) in d.rounds.iter().enumerate() {
        let _ = writeln!(
            s,
            "Round {} (chi-square {}, excess {}):\n\n| effect | predicted value | predicted share explained | refined value | sigma | explained | BIC gain |\n|---|---|---|---|---|---|---|",
            i + 1,
            sig(r.chi2, 4),
            sig((r.chi2 - r.n).max(0.0), 4)
        );
        for e in &r.screened {
            let (rv, rs) = e
                .refined
                .as_ref()
                .map_or(("-".to_string(), "-".to_string()), |f| {
                    (sig(f.value, 4), sig(f.sigma, 2))
                });
            let _ = writeln!(
                s,
                "| {} | {} | {:.0} % | {} | {} | {} | {} |",
                e.effect,
                sig(e.predicted_value, 4),
                100.0 * e.predicted_explained,
                rv,
                rs,
                e.explained
                    .map_or("-".into(), |x| format!("{:.0} %", 100.0 * x)),
                e.delta_bic.map_or("-".into(), |x| format!("{x:.0}"))
            );
        }
        for f in &r.failed_runs {
            let _ = writeln!(
                s,
                "\nA forward run failed (counted as infinite misfit): {f}"
            );
        }
        if let Some(j) = &r.joint {
            let _ = writeln!(
                s,
                "\nThe best two were within {} of each other and were fitted together (`src/diagnose/joint.rs`, {} points): {} = {} +- {}, {} = {} +- {}, correlation {}, chi-square {}: {}.",
                super::joint::AMBIGUITY_GAP,
                j.points.len(),
                j.effects[0],
                sig(j.values[0], 4),
                sig(j.sigmas[0], 2),
                j.effects[1],
                sig(j.values[1], 4),
                sig(j.sigmas[1], 2),
                sig(j.correlation, 2),
                sig(j.chi2, 4),
                if j.named {
                    "both named"
                } else {
                    "not enough better than one effect alone to pay for the second parameter"
                }
            );
        }
        match &r.named {
            Some(n) => {
                match &r.also_named {
                    Some(a) => {
                        let _ =
                            writeln!(s, "\nNamed **{}** and **{}** together.", n.effect, a.effect);
                    }
                    None => {
                        let _ = writeln!(s, "\nNamed **{}**.", n.effect);
                    }
                }
                if !n.features_explained.is_empty() {
                    let _ = writeln!(s, "It explains: {}.", n.features_explained.join("; "));
                }
                if !n.features_left.is_empty() {
                    let _ = writeln!(s, "It leaves: {}.", n.features_left.join("; "));
                }
                if let Some((ru, c)) = &n.runner_up {
                    let gap = c - n.chi2_after;
                    let _ = writeln!(
                        s,
                        "Runner-up: {ru} (chi-square {} with its own best strength, {} more){}",
                        sig(*c, 4),
                        sig(gap, 3),
                        if gap < super::workflow::MIN_DELTA_BIC {
                            ": the data do not tell the two apart (ambiguous)."
                        } else {
                            "."
                        }
                    );
                }
                s.push('\n');
            }
            None => {
                let _ = writeln!(s, "\nNothing named in this round.\n");
            }
        }
    }
    let log = fwd.log.borrow();
    let _ = writeln!(
        s,
        "## Forward runs\n\n{} computed ({:.0} s of wall time), {} from the cache (`{}`).\n",
        log.computed,
        log.wall_s,
        log.cached,
        fwd.cache.display()
    );
    let _ = writeln!(s, "## Method\n\nMisfit: waveform chi-square over independent samples, against the noise (level and correlation measured before the impact), the model's own jitter (two runs with K_trans moved by 0.1 %), its resolution error (a run on a coarser target mesh, scaled by Richardson's rule) and a model-error floor, the model passed through each channel's response (`src/diagnose/weights.rs`) and scaled by a gain fitted per channel with a Gaussian prior about 1 (`src/diagnose/gains.rs`); channels that record nothing where the model is strong are left out and reversed ones negated, both found against the model as given (`src/diagnose/channel_checks.rs`). Each catalog effect is screened on a grid of forward runs over its range, the promising ones (at most three) refined by a bounded search (parabolic steps with Brent's guard) with forward runs; the uncertainty is the chi-square's curvature at the minimum, inflated by the remaining misfit, combined with the search's resolution and the chi-square's jitter about a parabola; an effect is named when it explains at least {:.0} % of the excess misfit and its chi-square gain exceeds the one-parameter BIC penalty by {}. `updated.toml` is the model config with the named effects.", 100.0 * super::workflow::MIN_EXPLAINED, super::workflow::MIN_DELTA_BIC);
    s
}

/// A signed number with two decimals, "-" when not defined.
fn signed(v: f64) -> String {
    if v.is_finite() {
        format!("{v:+.2}")
    } else {
        "-".into()
    }
}

/// " unit", or nothing for a dimensionless parameter.
fn unit_suffix(u: &str) -> String {
    if u == "1" {
        String::new()
    } else {
        format!(" {u}")
    }
}

fn capital(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

/// Per station, its largest-peak channel: data, model before, model after.
fn waveforms_png(out: &Path, obs: &Observed, d: &Diagnosis) -> anyhow::Result<()> {
    let stations = obs.stations();
    let mut picks = Vec::new();
    for (st, _) in &stations {
        let best = obs
            .channels
            .iter()
            .enumerate()
            .filter(|(_, c)| c.usable() && &c.station == st)
            .max_by(|a, b| {
                let pa = a.1.data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let pb = b.1.data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                pa.total_cmp(&pb)
            });
        if let Some((k, _)) = best {
            picks.push(k);
        }
    }
    let cols = 3usize;
    let rows = picks.len().div_ceil(cols).max(1);
    let mut fig = Figure::new(
        "data (red), model as given (green), after the diagnosis (blue)",
        cols,
        rows,
        420,
        260,
    );
    for (i, &k) in picks.iter().enumerate() {
        let c = &obs.channels[k];
        let t: Vec<f64> = (0..c.data.len()).map(|j| c.time(j) * 1e3).collect();
        let curves = [
            Curve::line(&t, c.data.clone(), COLOURS[0], "data"),
            Curve::line(
                &t,
                nan_to_zero(&d.model_before.channels[k]),
                COLOURS[1],
                "before",
            ),
            Curve::dashed(
                &t,
                nan_to_zero(&d.model_after.channels[k]),
                COLOURS[2],
                "after",
            ),
        ];
        let title = format!("{} ({}) vs time (ms)", c.id, c.quantity.unit());
        fig.panel(i % cols, i / cols, &title, &curves, false, false);
    }
    fig.save(&out.join("waveforms.png"))
}

fn nan_to_zero(x: &[f64]) -> Vec<f64> {
    x.iter()
        .map(|v| if v.is_finite() { *v } else { 0.0 })
        .collect()
}

fn misfit_png(out: &Path, st: &[StationMisfit]) -> anyhow::Result<()> {
    let x: Vec<f64> = (0..st.len()).map(|i| i as f64 + 1.0).collect();
    let b: Vec<f64> = st
        .iter()
        .map(|m| (m.chi2_before / m.n.max(1.0)).max(1e-3))
        .collect();
    let a: Vec<f64> = st
        .iter()
        .map(|m| (m.chi2_after / m.n.max(1.0)).max(1e-3))
        .collect();
    let one = vec![1.0; st.len()];
    let names: Vec<&str> = st.iter().map(|m| m.station.as_str()).collect();
    let title = format!("chi2/n by station: {}", names.join(" "));
    let mut fig = Figure::new(
        "misfit by sensor, before (green) and after (blue); 1 = noise",
        1,
        1,
        900,
        380,
    );
    let curves = [
        Curve::points(&x, b, COLOURS[1], "before"),
        Curve::points(&x, a, COLOURS[2], "after"),
        Curve::dashed(&x, one, COLOURS[6], "noise"),
    ];
    fig.panel(0, 0, &title, &curves, false, true);
    fig.save(&out.join("misfit_by_sensor.png"))
}

/// The observed features' residuals before and after, in standard
/// deviations, feature by feature (numbered as in the report's table).
fn features_png(out: &Path, d: &Diagnosis) -> anyhow::Result<()> {
    let n = d.before.observed_features.len();
    let x: Vec<f64> = (1..=n).map(|i| i as f64).collect();
    let z = |c: &Comparison| -> Vec<f64> { c.observed_features.iter().map(|f| f.z).collect() };
    let curves = [
        Curve::points(&x, z(&d.before), COLOURS[1], "model as given"),
        Curve::points(&x, z(&d.after), COLOURS[0], "after the diagnosis"),
        Curve::dashed(&x, vec![1.0; n], COLOURS[6], "+1 sigma"),
        Curve::dashed(&x, vec![-1.0; n], COLOURS[6], "-1 sigma"),
    ];
    let mut fig = Figure::new(
        "published features: model minus observed, in standard deviations",
        1,
        1,
        900,
        380,
    );
    fig.panel(
        0,
        0,
        "residual (sigmas) against feature number (the report's table)",
        &curves,
        false,
        false,
    );
    fig.save(&out.join("features.png"))
}

fn ranking_png(out: &Path, rounds: &[Round]) -> anyhow::Result<()> {
    let names: Vec<&str> = CATALOG.iter().map(|e| e.name).collect();
    let x: Vec<f64> = (0..names.len()).map(|i| i as f64 + 1.0).collect();
    let mut ys = Vec::new();
    let mut starts = Vec::new();
    for r in rounds {
        let n = r.n.max(1.0);
        // Effects already named are not screened again: drawn at the
        // round's starting misfit.
        let y: Vec<f64> = CATALOG
            .iter()
            .map(|e| {
                r.screened
                    .iter()
                    .find(|s| s.effect == e.name)
                    .map_or(r.chi2 / n, |s| {
                        let c = s
                            .refined
                            .as_ref()
                            .map_or(s.predicted_chi2, |f| f.chi2.min(s.predicted_chi2));
                        (c / n).max(1e-2)
                    })
            })
            .collect();
        ys.push(y);
        starts.push(vec![r.chi2 / n; names.len()]);
    }
    let labels: Vec<String> = (0..rounds.len())
        .map(|i| format!("round {}", i + 1))
        .collect();
    let start_labels: Vec<String> = (0..rounds.len())
        .map(|i| format!("round {} start", i + 1))
        .collect();
    let mut curves: Vec<Curve> = Vec::new();
    for (i, y) in ys.iter().enumerate() {
        curves.push(Curve::points(&x, y.clone(), COLOURS[i % 8], &labels[i]));
        curves.push(Curve::dashed(
            &x,
            starts[i].clone(),
            COLOURS[i % 8],
            &start_labels[i],
        ));
    }
    curves.push(Curve::dashed(
        &x,
        vec![1.0; names.len()],
        COLOURS[6],
        "noise",
    ));
    let mut fig = Figure::new(
        "reduced chi-square with each effect fitted (dashed: the round's start; grey: the noise)",
        1,
        1,
        900,
        380,
    );
    fig.panel(0, 0, &names.join(" | "), &curves, false, true);
    fig.save(&out.join("ranking.png"))
}
