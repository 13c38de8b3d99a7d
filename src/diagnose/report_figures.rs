//! The diagnosis's figures: waveforms before and after, the misfit per
//! station, the published features' residuals and the effects' ranking.

use super::compare::Comparison;
use super::effects::CATALOG;
use super::observed::Observed;
use super::report::StationMisfit;
use super::workflow::{Diagnosis, Round};
use crate::study::figures::Figure;
use far_field::plot::{Curve, COLOURS};
use std::path::Path;

/// Per station, its largest-peak channel: data, model before, model after.
pub(super) fn waveforms_png(out: &Path, obs: &Observed, d: &Diagnosis) -> anyhow::Result<()> {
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

pub(super) fn misfit_png(out: &Path, st: &[StationMisfit]) -> anyhow::Result<()> {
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
pub(super) fn features_png(out: &Path, d: &Diagnosis) -> anyhow::Result<()> {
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

pub(super) fn ranking_png(out: &Path, rounds: &[Round]) -> anyhow::Result<()> {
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
