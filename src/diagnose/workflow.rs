//! The diagnosis loop: compare, screen every catalog effect, refine the most
//! promising, name it if it pays for itself, add it, and go on.
//!
//! A round, from the current model (the config plus the effects named so
//! far):
//! 1. **Screen**: each effect not yet named is run on a grid over its
//!    range ([`Effect::probes`]); around the best grid point the
//!    interpolating surrogate ([`super::fit::surrogate_min`]) predicts its
//!    best strength and chi-square.
//! 2. **Refine** every effect predicted to explain at least
//!    [`MIN_PROMISING`] of the excess (at most [`MAX_REFINED`], best first)
//!    with forward runs ([`super::fit::refine`]): the surrogate interpolates
//!    waveforms, which is poor where an effect shifts arrivals, so it is
//!    trusted only to sort out the hopeless effects, and the ranking is by
//!    the refined fits.
//! 3. **Name** the best refined effect when it pays for itself: it explains
//!    at least [`MIN_EXPLAINED`] of the misfit beyond the noise
//!    (`(chi2_0 - chi2_fit) / (chi2_0 - n)`), and its chi-square gain beats
//!    the complexity penalty of one more parameter (Bayesian information
//!    criterion, `ln n`) by [`MIN_DELTA_BIC`] (strong evidence on Kass and
//!    Raftery's scale). Otherwise the loop stops: "no catalog effect
//!    explains the rest".
//!
//! The loop also stops when the model already fits within the noise
//! (reduced chi-square below [`FITS_WITHIN_NOISE`]), or after
//! `max_rounds`.
//!
//! Why these thresholds: an effect that explains less than half of the
//! excess leaves most of the disagreement unexplained, so naming it would
//! be a guess; a one-parameter fit to pure noise lowers chi-square by about
//! 1 on average, far below `ln n + 10`.

use super::compare::{compare, Comparison};
use super::effects::{Effect, Kind, CATALOG};
use super::fit::{refine, surrogate_min, FitResult, Point};
use super::forward::{base_values, features_of, Forward, Modelled, Values};
use super::joint::{self, JointFit, AMBIGUITY_GAP};
use super::weights::{Weights, JITTER_STEP};
use serde::Serialize;

/// Least fraction of the excess misfit an effect must explain to be named.
pub const MIN_EXPLAINED: f64 = 0.5;
/// Least gain over the one-parameter penalty `ln n`.
pub const MIN_DELTA_BIC: f64 = 10.0;
/// Effects whose screening explains at least this share of the excess are
/// refined (the screening's surrogate is poor for responses that shift
/// arrivals, so it only sorts out the hopeless ones).
pub const MIN_PROMISING: f64 = 0.1;
/// At most this many are refined per round, best-predicted first.
pub const MAX_REFINED: usize = 3;
/// Reduced chi-square below which the model fits within the noise.
pub const FITS_WITHIN_NOISE: f64 = 1.2;
/// Forward runs a refinement may add.
pub const REFINE_BUDGET: usize = 7;

/// One effect's screening.
#[derive(Clone, Debug, Serialize)]
pub struct Screened {
    /// Effect name.
    pub effect: String,
    /// Probe runs (value, chi-square).
    pub probes: Vec<Point>,
    /// The surrogate's best value.
    pub predicted_value: f64,
    /// The surrogate's chi-square there.
    pub predicted_chi2: f64,
    /// Predicted fraction of the excess explained.
    pub predicted_explained: f64,
    /// The refinement, when it was refined.
    pub refined: Option<FitResult>,
    /// Fraction of the excess the refined fit explains.
    pub explained: Option<f64>,
    /// `chi2_0 - chi2_fit - ln n`.
    pub delta_bic: Option<f64>,
}

/// A named effect.
#[derive(Clone, Debug, Serialize)]
pub struct Named {
    /// Effect name.
    pub effect: String,
    /// Fitted strength.
    pub value: f64,
    /// Its one-sigma uncertainty.
    pub sigma: f64,
    /// Unit.
    pub unit: String,
    /// Chi-square before and after.
    pub chi2_before: f64,
    /// After.
    pub chi2_after: f64,
    /// Fraction of the excess it explains.
    pub explained: f64,
    /// Gain over the complexity penalty.
    pub delta_bic: f64,
    /// Features it brought within 3 sigma (or halved).
    pub features_explained: Vec<String>,
    /// Features still beyond 3 sigma after it.
    pub features_left: Vec<String>,
    /// The best other refined effect and its chi-square, if any.
    pub runner_up: Option<(String, f64)>,
}

/// One round.
#[derive(Clone, Debug, Serialize)]
pub struct Round {
    /// Chi-square at the start.
    pub chi2: f64,
    /// Independent samples.
    pub n: f64,
    /// Every effect's screening, best first.
    pub screened: Vec<Screened>,
    /// What it named, if anything.
    pub named: Option<Named>,
    /// The second effect, when two were named together ([`super::joint`]).
    pub also_named: Option<Named>,
    /// The joint fit of the best and the runner-up, when they were within
    /// the ambiguity gap (named or not).
    pub joint: Option<JointFit>,
    /// Forward runs that failed (the solver stopped), as `effect = value:
    /// why`; they count as infinite misfit.
    pub failed_runs: Vec<String>,
}

/// The whole diagnosis.
#[derive(Debug)]
pub struct Diagnosis {
    /// Effect values at the start (the config's).
    pub start: Values,
    /// Effect values at the end.
    pub end: Values,
    /// Comparison at the start.
    pub before: Comparison,
    /// Comparison at the end.
    pub after: Comparison,
    /// Modelled waveforms at the start and end.
    pub model_before: Modelled,
    /// At the end.
    pub model_after: Modelled,
    /// The weights of the model as given (both comparisons use them).
    pub weights_before: Weights,
    /// The rounds.
    pub rounds: Vec<Round>,
    /// Why it stopped.
    pub stop: String,
}

/// The two jitter runs' effect values: `values` with K_trans moved by
/// `+-`[`JITTER_STEP`] decades.
fn jittered(values: &Values) -> [Values; 2] {
    let k = CATALOG
        .iter()
        .position(|e| e.name == "k_trans")
        .expect("k_trans in the catalog");
    [JITTER_STEP, -JITTER_STEP].map(|step| {
        let mut v = *values;
        v[k] += step;
        v
    })
}

/// How the diagnosis weighs and how far it goes.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Most rounds (effects named).
    pub max_rounds: usize,
    /// Model-error floor, a fraction of the data's envelope
    /// ([`super::weights`]).
    pub eps: f64,
    /// Prior standard deviation of each channel's gain ([`super::gains`]).
    pub gain_sigma: f64,
    /// Edge-length factor of the resolution check's coarser mesh (`None`:
    /// not estimated).
    pub resolution_factor: Option<f64>,
    /// Convergence order assumed in scaling the resolution difference.
    pub resolution_order: f64,
}

/// The weights at the model `values` (whose run is `m`): two jitter runs
/// ([`jittered`]) and, when asked, the resolution check's coarser run.
fn weights_at(
    fwd: &Forward,
    values: &Values,
    m: &Modelled,
    set: &Settings,
    say: &dyn Fn(&str),
) -> anyhow::Result<Weights> {
    let runs = jittered(values);
    let coarse = set
        .resolution_factor
        .and_then(|f| fwd.config_at_resolution(values, f).map(|c| (f, c)));
    let mut configs: Vec<_> = runs.iter().map(|v| fwd.config_for(v)).collect();
    if let Some((_, c)) = &coarse {
        configs.push(c.clone());
    }
    fwd.prefetch_configs(&configs);
    let resolution = match (&coarse, set.resolution_factor) {
        (Some((f, c)), _) => {
            say(&format!("  resolution run: target mesh {f} times coarser"));
            let mc = fwd.run_config(c)?;
            let scale = 1.0 / (f.powf(set.resolution_order) - 1.0);
            let diff: Vec<Vec<f64>> = mc
                .channels
                .iter()
                .zip(&m.channels)
                .map(|(a, b)| a.iter().zip(b).map(|(x, y)| scale * (x - y)).collect())
                .collect();
            let note = format!(
                "the model against itself on a target mesh {f} times coarser, the difference times 1 / ({f}^{} - 1) = {} (Richardson, order {}; `--resolution-check`, `--resolution-order`)",
                set.resolution_order,
                crate::study::report::sig(scale, 3),
                set.resolution_order
            );
            Some((diff, note, scale, mc))
        }
        (None, Some(_)) => {
            say("  resolution check skipped: the model's mesh is read from a file");
            None
        }
        (None, None) => None,
    };
    let mut diffs = Vec::new();
    let feats = fwd.observed.features.as_ref();
    let f_m = feats.map(|f| features_of(m, f)).unwrap_or_default();
    let mut spread2 = vec![0.0; f_m.len()];
    let mut add_spread = |other: &Modelled, scale: f64, share: f64| {
        if let Some(f) = feats {
            for (k, (a, b)) in features_of(other, f).iter().zip(&f_m).enumerate() {
                if let (Some(a), Some(b)) = (a, b) {
                    spread2[k] += share * (scale * (a - b)).powi(2);
                }
            }
        }
    };
    if let Some((_, _, scale, mc)) = &resolution {
        add_spread(mc, *scale, 1.0);
    }
    for (v, step) in runs.iter().zip([JITTER_STEP, -JITTER_STEP]) {
        say(&format!("  jitter run: k_trans {:+.4} decades", step));
        let mj = fwd.run(v)?;
        add_spread(&mj, 1.0, 1.0 / runs.len() as f64);
        diffs.push(
            mj.channels
                .iter()
                .zip(&m.channels)
                .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x - y).collect())
                .collect(),
        );
    }
    let mut w = Weights::new(
        fwd.observed,
        set.eps,
        &diffs,
        resolution
            .as_ref()
            .map(|(d, n, _, _)| (d.as_slice(), n.clone())),
        set.gain_sigma,
    );
    w.feature_spread = spread2.iter().map(|v| v.sqrt()).collect();
    Ok(w)
}

/// Run the diagnosis with the settings `set`.
pub fn diagnose(fwd: &Forward, set: &Settings, say: &dyn Fn(&str)) -> anyhow::Result<Diagnosis> {
    let (max_rounds, gain_sigma) = (set.max_rounds, set.gain_sigma);
    let obs = fwd.observed;
    let start = base_values(&fwd.base.config);
    let mut values = start;
    // The model as given and its two jitter runs, side by side.
    let [up, down] = jittered(&values);
    fwd.prefetch(&[values, up, down]);
    let m0 = fwd.run(&values)?;
    let w0 = weights_at(fwd, &values, &m0, set, say)?;
    let before = compare(obs, &w0, &m0);
    let mut wt = w0.clone();
    let mut current = (m0.clone(), before.clone());
    let mut named_set: Vec<usize> = Vec::new();
    let mut rounds = Vec::new();
    let stop;
    say(&format!(
        "model as given: reduced chi-square {:.3} ({:.0} independent samples)",
        before.reduced(),
        before.n
    ));
    // Weights and masks for the surrogate.
    let usable: Vec<usize> = (0..obs.channels.len())
        .filter(|&k| obs.channels[k].usable())
        .collect();
    loop {
        let (m_cur, c_cur) = (&current.0, &current.1);
        if c_cur.reduced() < FITS_WITHIN_NOISE {
            let with_resolution = if wt.resolution_note.is_empty() {
                ""
            } else {
                " and its own resolution error"
            };
            stop = format!(
                "the model fits within the noise{with_resolution} (reduced chi-square {:.3} < {FITS_WITHIN_NOISE})",
                c_cur.reduced()
            );
            break;
        }
        if rounds.len() >= max_rounds {
            stop = if max_rounds == 0 {
                "compared only (--max-rounds 0): nothing screened or fitted".to_string()
            } else {
                format!("stopped after {max_rounds} rounds (--max-rounds)")
            };
            break;
        }
        let chi2_0 = c_cur.chi2;
        let n = c_cur.n;
        let excess = (chi2_0 - n).max(1e-300);
        let data: Vec<&[f64]> = usable
            .iter()
            .map(|&k| obs.channels[k].data.as_slice())
            .collect();
        let w: Vec<Vec<f64>> = usable.iter().map(|&k| wt.w[k].clone()).collect();
        let mask: Vec<Vec<bool>> = usable
            .iter()
            .map(|&k| {
                let c = &obs.channels[k];
                (0..c.data.len())
                    .map(|i| c.time(i) >= 0.0 && m_cur.channels[k][i].is_finite())
                    .collect()
            })
            .collect();
        let pick = |m: &Modelled| -> Vec<Vec<f64>> {
            usable.iter().map(|&k| m.channels[k].clone()).collect()
        };
        let cur_w = pick(m_cur);
        let mut screened: Vec<(usize, Screened)> = Vec::new();
        let mut failed: Vec<String> = Vec::new();
        // The probe runs are independent: compute them side by side first.
        let probe_runs: Vec<Values> = CATALOG
            .iter()
            .enumerate()
            .filter(|(k, _)| !named_set.contains(k))
            .flat_map(|(k, e)| {
                e.probes(values[k]).into_iter().map(move |p| {
                    let mut v = values;
                    v[k] = p;
                    v
                })
            })
            .collect();
        fwd.prefetch(&probe_runs);
        for (k, e) in CATALOG.iter().enumerate() {
            if named_set.contains(&k) {
                continue;
            }
            let mut probes = Vec::new();
            let mut waves: Vec<(f64, f64, Vec<Vec<f64>>)> = Vec::new();
            for p in e.probes(values[k]) {
                let mut v = values;
                v[k] = p;
                say(&format!("  screening {} = {p:.4}", e.name));
                match fwd.run(&v) {
                    Ok(m) => {
                        let c = compare(obs, &wt, &m);
                        probes.push(Point { p, chi2: c.chi2 });
                        waves.push((p, c.chi2, pick(&m)));
                    }
                    Err(err) => {
                        say(&format!("    failed: {err:#}"));
                        failed.push(format!("{} = {p}: {err:#}", e.name));
                        probes.push(Point {
                            p,
                            chi2: f64::INFINITY,
                        });
                    }
                }
            }
            let mut runs: Vec<(f64, f64, &Vec<Vec<f64>>)> = vec![(values[k], chi2_0, &cur_w)];
            for (p, c, wv) in &waves {
                runs.push((*p, *c, wv));
            }
            runs.sort_by(|a, b| a.0.total_cmp(&b.0));
            let kb = (0..runs.len())
                .min_by(|&a, &b| runs[a].1.total_cmp(&runs[b].1))
                .expect("runs");
            let grid_best = Point {
                p: runs[kb].0,
                chi2: runs[kb].1,
            };
            // The surrogate interpolates waveforms only: with observed
            // features the prediction is the best grid point.
            let pred = if e.kind == Kind::Switch || runs.len() < 3 || obs.features.is_some() {
                grid_best
            } else {
                // The surrogate through the best grid point and its two
                // neighbours (or the two nearest at an end), in their span.
                let j = kb.clamp(1, runs.len() - 2);
                let three: Vec<(f64, &Vec<Vec<f64>>)> =
                    runs[j - 1..=j + 1].iter().map(|r| (r.0, r.2)).collect();
                let (lo, hi) = (
                    runs[kb.saturating_sub(1)].0,
                    runs[(kb + 1).min(runs.len() - 1)].0,
                );
                surrogate_min(&three, &data, &w, &mask, lo, hi, gain_sigma)
            };
            // A probe run may beat the prediction: take the better.
            let best_probe = probes
                .iter()
                .copied()
                .fold(pred, |a, q| if q.chi2 < a.chi2 { q } else { a });
            screened.push((
                k,
                Screened {
                    effect: e.name.to_string(),
                    probes,
                    predicted_value: best_probe.p,
                    predicted_chi2: best_probe.chi2,
                    predicted_explained: (chi2_0 - best_probe.chi2) / excess,
                    refined: None,
                    explained: None,
                    delta_bic: None,
                },
            ));
        }
        screened.sort_by(|a, b| b.1.predicted_explained.total_cmp(&a.1.predicted_explained));
        // Refine the promising ones, best first.
        let mut refined_models: Vec<(usize, Modelled, Comparison)> = Vec::new();
        let mut failed_refine: Vec<String> = Vec::new();
        for (rank, (k, s)) in screened.iter_mut().enumerate() {
            if rank >= MAX_REFINED || s.predicted_explained < MIN_PROMISING {
                continue;
            }
            let e = &CATALOG[*k];
            say(&format!(
                "  refining {} from {:.4}",
                e.name, s.predicted_value
            ));
            let mut known: Vec<Point> = s.probes.clone();
            known.push(Point {
                p: values[*k],
                chi2: chi2_0,
            });
            let mut eval = |p: f64| -> anyhow::Result<f64> {
                let mut v = values;
                v[*k] = p;
                say(&format!("    {} = {p:.5}", e.name));
                match fwd.run(&v) {
                    Ok(m) => Ok(compare(obs, &wt, &m).chi2),
                    Err(err) => {
                        say(&format!("    failed: {err:#}"));
                        failed_refine.push(format!("{} = {p}: {err:#}", e.name));
                        Ok(f64::INFINITY)
                    }
                }
            };
            let r = refine(e, &known, s.predicted_value, n, REFINE_BUDGET, &mut eval)?;
            // The vertex may fall between evaluated points (and its run may
            // fail): keep whichever of it and the best evaluated point is
            // better.
            let mut v = values;
            v[*k] = r.value;
            let at_vertex = fwd.run(&v).ok().map(|m| {
                let c = compare(obs, &wt, &m);
                (m, c)
            });
            let b = super::fit::best_point(&r.points);
            let (value, chi2, m, c) = match at_vertex {
                Some((m, c)) if c.chi2 <= b.chi2 => (r.value, c.chi2, m, c),
                _ => {
                    if !b.chi2.is_finite() {
                        continue;
                    }
                    let mut v = values;
                    v[*k] = b.p;
                    let m = fwd.run(&v)?;
                    let c = compare(obs, &wt, &m);
                    (b.p, b.chi2, m, c)
                }
            };
            s.explained = Some((chi2_0 - chi2) / excess);
            s.delta_bic = Some(chi2_0 - chi2 - n.max(2.0).ln());
            s.refined = Some(FitResult { value, chi2, ..r });
            refined_models.push((*k, m, c));
        }
        // The best refined effect.
        let mut choice: Option<(usize, usize)> = None; // (screened index, refined index)
        for (ri, (k, _, _)) in refined_models.iter().enumerate() {
            let si = screened.iter().position(|s| s.0 == *k).expect("screened");
            let better = match choice {
                None => true,
                Some((sj, _)) => screened[si].1.explained > screened[sj].1.explained,
            };
            if better {
                choice = Some((si, ri));
            }
        }
        // A runner-up within the ambiguity gap: the two fitted together.
        let mut joint: Option<JointFit> = None;
        let mut also_named = None;
        let mut joint_next: Option<([usize; 2], [f64; 2], Modelled, Comparison)> = None;
        if let Some((si, ri)) = choice {
            let k1 = refined_models[ri].0;
            let r1 = screened[si].1.refined.clone().expect("refined");
            let rival = refined_models
                .iter()
                .filter(|(k, _, _)| *k != k1)
                .filter_map(|(k, _, _)| {
                    let t = screened.iter().find(|t| t.0 == *k)?;
                    t.1.refined.clone().map(|f| (*k, f))
                })
                .min_by(|a, b| a.1.chi2.total_cmp(&b.1.chi2));
            if let Some((k2, r2)) = rival {
                let (e1, e2) = (&CATALOG[k1], &CATALOG[k2]);
                if e1.kind == Kind::Continuous
                    && e2.kind == Kind::Continuous
                    && r2.chi2 - r1.chi2 < AMBIGUITY_GAP
                {
                    say(&format!(
                        "  fitting {} and {} together (chi-squares {:.1} and {:.1}: within {AMBIGUITY_GAP})",
                        e1.name, e2.name, r1.chi2, r2.chi2
                    ));
                    let from = [values[k1], values[k2]];
                    let to = [r1.value, r2.value];
                    let range = [e1.range, e2.range];
                    let g = joint::grid(from, to, [r1.sigma, r2.sigma], range);
                    let at = |p: [f64; 2]| {
                        let mut v = values;
                        v[k1] = p[0];
                        v[k2] = p[1];
                        v
                    };
                    fwd.prefetch(&g.iter().map(|p| at(*p)).collect::<Vec<_>>());
                    let known = [
                        (from, chi2_0),
                        ([to[0], from[1]], r1.chi2),
                        ([from[0], to[1]], r2.chi2),
                    ];
                    let mut eval = |p: [f64; 2]| -> anyhow::Result<f64> {
                        say(&format!(
                            "    {} = {:.5}, {} = {:.5}",
                            e1.name, p[0], e2.name, p[1]
                        ));
                        Ok(fwd
                            .run(&at(p))
                            .map_or(f64::INFINITY, |m| compare(obs, &wt, &m).chi2))
                    };
                    let mut jf = joint::fit([e1.name, e2.name], &g, &known, range, n, &mut eval)?;
                    let ex = (chi2_0 - jf.chi2) / excess;
                    let db = chi2_0 - jf.chi2 - 2.0 * n.max(2.0).ln();
                    if ex >= MIN_EXPLAINED
                        && db >= MIN_DELTA_BIC
                        && r1.chi2 - jf.chi2 >= n.max(2.0).ln()
                    {
                        jf.named = true;
                        let m = fwd.run(&at(jf.values))?;
                        let c = compare(obs, &wt, &m);
                        joint_next = Some(([k1, k2], jf.values, m, c));
                    }
                    joint = Some(jf);
                }
            }
        }
        let mut named = None;
        let mut next = None;
        if let (Some((ks, vs, m, c)), Some(jf)) = (&joint_next, &joint) {
            let ex = (chi2_0 - c.chi2) / excess;
            let db = chi2_0 - c.chi2 - 2.0 * n.max(2.0).ln();
            let (fe, fl) = feature_change(c_cur, c);
            let entry = |i: usize| Named {
                effect: CATALOG[ks[i]].name.to_string(),
                value: vs[i],
                sigma: jf.sigmas[i],
                unit: CATALOG[ks[i]].unit.to_string(),
                chi2_before: chi2_0,
                chi2_after: c.chi2,
                explained: ex,
                delta_bic: db,
                features_explained: fe.clone(),
                features_left: fl.clone(),
                runner_up: None,
            };
            say(&format!(
                "named {} = {:.4} +- {:.4} and {} = {:.4} +- {:.4} together (correlation {:.2}): explain {:.0} % of the excess",
                jf.effects[0], vs[0], jf.sigmas[0], jf.effects[1], vs[1], jf.sigmas[1], jf.correlation, 100.0 * ex
            ));
            named = Some(entry(0));
            also_named = Some(entry(1));
            next = Some((ks[0], vs[0], m.clone(), c.clone()));
        } else if let Some((si, ri)) = choice {
            let s = &screened[si].1;
            let (k, m, c) = &refined_models[ri];
            let e: &Effect = &CATALOG[*k];
            let r = s.refined.as_ref().expect("refined");
            let ex = s.explained.unwrap_or(0.0);
            let db = s.delta_bic.unwrap_or(f64::NEG_INFINITY);
            let absent_fit = e.kind == Kind::Continuous
                && (r.value - values[*k]).abs() <= r.sigma
                && (r.value - values[*k]).abs() < 0.01 * (e.range[1] - e.range[0]);
            if ex >= MIN_EXPLAINED && db >= MIN_DELTA_BIC && !absent_fit {
                let (fe, fl) = feature_change(c_cur, c);
                say(&format!(
                    "named {} = {:.4} +- {:.4} {}: explains {:.0} % of the excess",
                    e.name,
                    r.value,
                    r.sigma,
                    e.unit,
                    100.0 * ex
                ));
                named = Some(Named {
                    effect: e.name.to_string(),
                    value: r.value,
                    sigma: r.sigma,
                    unit: e.unit.to_string(),
                    chi2_before: chi2_0,
                    chi2_after: c.chi2,
                    explained: ex,
                    delta_bic: db,
                    features_explained: fe,
                    features_left: fl,
                    runner_up: screened
                        .iter()
                        .filter(|(j, t)| j != k && t.refined.is_some())
                        .map(|(_, t)| {
                            (
                                t.effect.clone(),
                                t.refined.as_ref().map_or(f64::INFINITY, |f| f.chi2),
                            )
                        })
                        .min_by(|a, b| a.1.total_cmp(&b.1)),
                });
                next = Some((*k, r.value, m.clone(), c.clone()));
            }
        }
        let best_line = screened.first().map(|(_, s)| {
            format!(
                "{} (explains {:.0} % of the excess{})",
                s.effect,
                100.0 * s.explained.unwrap_or(s.predicted_explained),
                s.delta_bic
                    .map_or(String::new(), |d| format!(", BIC gain {d:.1}"))
            )
        });
        rounds.push(Round {
            chi2: chi2_0,
            n,
            screened: screened.into_iter().map(|s| s.1).collect(),
            named,
            also_named,
            joint,
            failed_runs: failed.into_iter().chain(failed_refine).collect(),
        });
        if let Some((ks, vs, _, _)) = &joint_next {
            values[ks[1]] = vs[1];
            named_set.push(ks[1]);
        }
        match next {
            Some((k, v, m, _)) => {
                values[k] = v;
                named_set.push(k);
                // New weights around the new model (its own jitter).
                wt = weights_at(fwd, &values, &m, set, say)?;
                let c = compare(obs, &wt, &m);
                current = (m, c);
            }
            None => {
                stop = format!(
                    "no catalog effect explains the rest: the best, {}, is below the bar (at least {:.0} % of the excess and a BIC gain of {MIN_DELTA_BIC})",
                    best_line.unwrap_or_else(|| "none".into()),
                    100.0 * MIN_EXPLAINED
                );
                break;
            }
        }
        if named_set.len() >= CATALOG.len() {
            stop = "every catalog effect is in the model".into();
            break;
        }
    }
    // Before and after on the same footing: the weights of the model as given.
    let after = compare(obs, &w0, &current.0);
    Ok(Diagnosis {
        start,
        end: values,
        before,
        after,
        model_before: m0,
        model_after: current.0,
        weights_before: w0,
        rounds,
        stop,
    })
}

/// Features whose residual fell within 3 sigma or to half, and those still
/// beyond 3 sigma, from `a` to `b`.
pub fn feature_change(a: &Comparison, b: &Comparison) -> (Vec<String>, Vec<String>) {
    let mut explained = Vec::new();
    let mut left = Vec::new();
    for fa in &a.features {
        let Some(fb) = b
            .features
            .iter()
            .find(|f| f.at == fa.at && f.feature == fa.feature)
        else {
            continue;
        };
        let tag = format!(
            "{} at {} ({:+.1} -> {:+.1} sigma)",
            fa.feature, fa.at, fa.z, fb.z
        );
        if fa.z.abs() >= 3.0 && (fb.z.abs() < 3.0 || fb.z.abs() < 0.5 * fa.z.abs()) {
            explained.push(tag);
        } else if fb.z.abs() >= 3.0 {
            left.push(tag);
        }
    }
    (explained, left)
}
