//! `report.md`: what the diagnosis found, in words and tables, with the
//! figures of [`super::report_figures`] linked.

use super::compare::{Comparison, WINDOWS};
use super::forward::Forward;
use super::report::{resolution_json, GainSuspect, StationMisfit};
use super::workflow::{Diagnosis, Named};
use crate::study::report::sig;
use std::fmt::Write as _;

/// The text of `report.md`: the verdict, what was named and how well, the
/// misfit before and after by station, feature and window, the channels
/// flagged or corrected, the gain and resolution checks, and the forward
/// runs.
pub(super) fn report_md(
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
pub(super) fn unit_suffix(u: &str) -> String {
    if u == "1" {
        String::new()
    } else {
        format!(" {u}")
    }
}

/// `s` with its first letter in upper case.
fn capital(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}
