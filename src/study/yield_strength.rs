//! `cosim study yield`: the strength's saturation pressure P_Smax from 1e6
//! down to 1e3 Pa (paper section 3.1: above 1e5 Pa the waves away from the
//! source do not change; only 1e4-1e3 Pa changes them).
//!
//! The paper varies "P_Smax" and speaks of lowering "the yield strength"; we
//! keep the strength law's slope `S_max / P_Smax` at 1.5 (the Mohr-Coulomb
//! slope of the default, docs/physics.md section 3), so lowering P_Smax lowers
//! the saturated strength S_max with it. The change of the waves is measured
//! against the P_Smax = 1e6 Pa run at sensors of the measuring line from
//! 15 cm out: relative L2 difference of the velocity vector over the whole
//! record, ratio of peak |v|, and shift of the elastic pick. "No visible
//! change" is taken as a relative L2 difference under 5 % at every sensor
//! (the local-stepping accuracy at these sensors is ~1 %, see
//! `near_field/src/solver/multi_rate/mod.rs`).

use super::figures::Figure;
use super::layout::DEFAULT_LINE_POLAR_DEG;
use super::line_measures::magnitudes;
use super::picks::threshold_pick;
use super::report::{provenance, sig, write_json, write_whole, Check};
use super::variant::{run_all, Variant, VariantResult};
use super::CommonArgs;
use far_field::plot::{Curve, COLOURS};
use serde::Serialize;
use std::fmt::Write as _;

/// Arguments of `cosim study yield`.
#[derive(clap::Args, Debug)]
pub struct YieldArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Saturation pressures P_Smax, Pa, the first being the reference.
    #[arg(long, value_delimiter = ',', default_values_t = [1.0e6, 1.0e5, 1.0e4, 1.0e3])]
    pub p_smax: Vec<f64>,
    /// Measuring line: polar angle from the downward vertical, degrees.
    #[arg(long, default_value_t = DEFAULT_LINE_POLAR_DEG)]
    pub line_polar_deg: f64,
}

/// Ranges of the compared sensors, m.
const RANGES: [f64; 4] = [0.15, 0.20, 0.30, 0.40];

/// Largest relative L2 difference that counts as "no visible change".
pub const VISIBLE: f64 = 0.05;

/// Change of one sensor against the reference.
#[derive(Clone, Debug, Serialize)]
pub struct SensorChange {
    /// Sensor.
    pub sensor: String,
    /// Relative L2 difference of the velocity vector.
    pub rel_l2: f64,
    /// Peak |v| over the reference's.
    pub peak_ratio: f64,
    /// Shift of the elastic pick, s.
    pub pick_shift: f64,
}

/// Relative L2 difference of two vector series, `|a - b| / |b|`.
pub fn rel_l2(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        for d in 0..3 {
            num += (x[d] - y[d]).powi(2);
            den += y[d] * y[d];
        }
    }
    (num / den.max(1e-300)).sqrt()
}

fn change(
    r: &VariantResult,
    reference: &VariantResult,
    name: &str,
) -> anyhow::Result<SensorChange> {
    let (s, z) = (r.sensor(name)?, reference.sensor(name)?);
    let n = s.vel.len().min(z.vel.len());
    let peak = |v: &[[f64; 3]]| magnitudes(v).into_iter().fold(0.0, f64::max);
    let pick =
        |s: &near_field::sensors::SensorSeries| threshold_pick(&s.time, &magnitudes(&s.acc), 0.1);
    Ok(SensorChange {
        sensor: name.into(),
        rel_l2: rel_l2(&s.vel[..n], &z.vel[..n]),
        peak_ratio: peak(&s.vel) / peak(&z.vel).max(1e-300),
        pick_shift: match (pick(s), pick(z)) {
            (Some(a), Some(b)) => a - b,
            _ => f64::NAN,
        },
    })
}

/// Run the study.
pub fn run(a: YieldArgs) -> anyhow::Result<()> {
    super::create_out(&a.common)?;
    anyhow::ensure!(
        a.p_smax.len() >= 2,
        "--p-smax: give the reference and at least one more value"
    );
    let (base, mut cfg0) = super::parametric_base(&a.common)?;
    let (line, _) = super::table1::lines(cfg0.mesh.angle_deg, a.line_polar_deg);
    cfg0.sensors = line.sensors();
    let slope = cfg0.target.s_max / cfg0.target.p_smax;
    let variants: Vec<Variant> = a
        .p_smax
        .iter()
        .map(|&p| {
            let mut c = cfg0.clone();
            c.target.p_smax = p;
            c.target.s_max = c.target.s_c + slope * p;
            Variant {
                name: format!("psmax_{p:.0e}").replace('+', ""),
                label: format!("P_Smax {p:.0e} Pa, S_max {:.1e} Pa", c.target.s_max),
                config: c,
            }
        })
        .collect();
    let results = run_all(&base, &variants, &a.common, "yield")?;
    let names: Vec<String> = RANGES
        .iter()
        .filter_map(|r| {
            line.ranges
                .iter()
                .position(|x| (x - r).abs() < 1e-9)
                .map(|k| line.name(k))
        })
        .collect();
    #[derive(Serialize)]
    struct Row {
        p_smax: f64,
        s_max: f64,
        changes: Vec<SensorChange>,
        largest_rel_l2: f64,
    }
    let mut rows = Vec::new();
    for (p, r) in a.p_smax.iter().zip(&results).skip(1) {
        let changes = names
            .iter()
            .map(|n| change(r, &results[0], n))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let largest = changes.iter().map(|c| c.rel_l2).fold(0.0, f64::max);
        rows.push(Row {
            p_smax: *p,
            s_max: r.config.target.s_max,
            changes,
            largest_rel_l2: largest,
        });
    }
    let mut checks = Vec::new();
    for row in &rows {
        let high = row.p_smax >= 1e5;
        checks.push(Check::new(
            &format!("P_Smax {:.0e} Pa", row.p_smax),
            if high {
                "no visible change away from the source (rel. L2 < 5 % from 15 cm out)"
            } else {
                "a visible change (rel. L2 >= 5 % somewhere from 15 cm out)"
            },
            format!("largest rel. L2 {} %", sig(100.0 * row.largest_rel_l2, 2)),
            if high {
                row.largest_rel_l2 < VISIBLE
            } else {
                row.largest_rel_l2 >= VISIBLE
            },
            "",
        ));
    }
    let mono = rows
        .windows(2)
        .all(|w| w[1].largest_rel_l2 >= w[0].largest_rel_l2);
    checks.push(Check::new(
        "the change grows as P_Smax falls",
        "monotone",
        rows.iter()
            .map(|r| sig(100.0 * r.largest_rel_l2, 2))
            .collect::<Vec<_>>()
            .join(" <= ")
            + " %",
        mono,
        "",
    ));
    let out = &a.common.out;
    #[derive(Serialize)]
    struct Doc<'a> {
        provenance: super::report::Provenance,
        reference_p_smax: f64,
        rows: &'a [Row],
        checks: &'a [Check],
    }
    write_json(
        &out.join("yield.json"),
        &Doc {
            provenance: provenance("yield", &base, a.common.quick),
            reference_p_smax: a.p_smax[0],
            rows: &rows,
            checks: &checks,
        },
    )?;
    let mut fig = Figure::new(
        "vertical velocity (m/s) vs time (ms), one curve per P_Smax",
        2,
        names.len().div_ceil(2),
        600,
        320,
    );
    let labels: Vec<String> = a.p_smax.iter().map(|p| format!("{p:.0E}")).collect();
    for (k, n) in names.iter().enumerate() {
        let series: Vec<(Vec<f64>, Vec<f64>)> = results
            .iter()
            .map(|r| {
                let s = r.sensor(n).expect("sensor present in every run");
                (
                    s.time.iter().map(|t| t * 1e3).collect(),
                    s.vel.iter().map(|v| v[2]).collect(),
                )
            })
            .collect();
        let curves: Vec<Curve> = series
            .iter()
            .enumerate()
            .map(|(i, (t, v))| Curve::line(t, v.clone(), COLOURS[i % 8], &labels[i]))
            .collect();
        fig.panel(k % 2, k / 2, n, &curves, false, false);
    }
    fig.save(&out.join("yield_waveforms.png"))?;
    let mut s = String::new();
    s += &super::report::title("Strength: P_Smax from 1e6 to 1e3 Pa", a.common.quick);
    let _ = writeln!(
        s,
        "Final-model material without gravity, S_max = {} x P_Smax (slope kept), {} ms. Change against the P_Smax = {:.0e} Pa run at the measuring line's sensors {}.\n",
        sig(slope, 3),
        cfg0.time.end * 1e3,
        a.p_smax[0],
        names.join(", ")
    );
    s += "| P_Smax Pa | S_max Pa | sensor | rel. L2 of v | peak |v| ratio | pick shift ms |\n|---|---|---|---|---|---|\n";
    for r in &rows {
        for c in &r.changes {
            let _ = writeln!(
                s,
                "| {:.0e} | {:.1e} | {} | {} % | {} | {} |",
                r.p_smax,
                r.s_max,
                c.sensor,
                sig(100.0 * c.rel_l2, 2),
                sig(c.peak_ratio, 3),
                sig(c.pick_shift * 1e3, 2)
            );
        }
    }
    s += &super::report::report_tail(&results, &checks, "- `yield_waveforms.png`: vertical velocity at each compared sensor, one curve per P_Smax.\n");
    write_whole(&out.join("report.md"), s.as_bytes())?;
    eprintln!("wrote {}", out.join("report.md").display());
    Ok(())
}
