//! `cosim study gravity`: the calibrated model with and without gravity (the
//! paper's Figures 3 and 4; docs/physics.md section 4) at the 21 cm vertical
//! sensor (`V21`) and the 30 cm shallow sensor (`H30`):
//!
//! - after the main pulse, `V21`'s vertical velocity turns positive with
//!   gravity (rebound) and stays negative without it (to the end, 5 ms);
//! - without gravity `H30` is in free flight after 4 ms: its velocity is
//!   constant (we require the change of v over 4 ms..end to be under 10 % of
//!   |v| at 4 ms); with gravity it falls and rebounds (its v_z changes sign
//!   after the pulse);
//! - the vertical and horizontal move-out velocities (threshold picks of
//!   |a - a(0)| at 10 % of each trace's peak, or above twice the pre-arrival
//!   noise of the gravity preload, against depth on the vertical line
//!   15-60 cm and against horizontal range on the shallow line 10-70 cm),
//!   compared with the measured 150 and ~80 m/s (docs/physics.md section 1),
//!   and with each other: the paper's model gives the shallow line the
//!   vertical line's move-out, ahead of the measured one (its section 3.2),
//!   so the ratio is checked within 20 % of 1;
//! - the ratio of `V21`'s peak acceleration without gravity to that with
//!   gravity (the paper: 33 % above and 40 % below the measurement, a
//!   ratio of 1.33 / 0.6 = 2.2).
//!
//! Base: `examples/paper_gravity/cosim.toml` (embedded): the default
//! example's calibrated model and sensors with the parametric studies' bead
//! contact (3 mm at the impact, the incremental law with the dynamic
//! bead-target penalty, erosion with nodes kept in contact), which stops the
//! bead at 3-4 cm; with the default example's contact the bead drills down
//! the axis past `V21` (`examples/avgr_pumice/README.md`), and a pulse and
//! rebound recorded beside a moving bead are not the heap's. `--config
//! examples/avgr_pumice/cosim.toml` runs the default example itself. The run
//! with gravity is preloaded by damped relaxation (cached in the config's
//! `gravity.state_dir`).

use super::figures::Figure;
use super::line_measures::magnitudes;
use super::picks::{fit_moveout, threshold_pick, Moveout};
use super::report::{provenance, sig, write_json, write_whole, Check};
use super::variant::{run_all, Variant, VariantResult};
use super::CommonArgs;
use far_field::plot::{Curve, COLOURS};
use serde::Serialize;
use std::fmt::Write as _;

/// The embedded base config.
pub const EMBEDDED: &str = include_str!("../../examples/paper_gravity/cosim.toml");

/// Arguments of `cosim study gravity`.
#[derive(clap::Args, Debug)]
pub struct GravityArgs {
    #[command(flatten)]
    pub common: CommonArgs,
}

/// What one run shows.
#[derive(Clone, Debug, Serialize)]
pub struct GravityRow {
    /// Gravity on.
    pub gravity: bool,
    /// V21: time of the main (most negative) v_z, s.
    pub v21_pulse_time: f64,
    /// V21: largest v_z after the pulse (+1 pulse width), m/s.
    pub v21_max_after: f64,
    /// V21: v_z at the end, m/s.
    pub v21_end: f64,
    /// V21: peak |a|, m/s^2.
    pub v21_peak_acc: f64,
    /// H30: v_z at 4 ms and at the end, m/s.
    pub h30_vz: (f64, f64),
    /// H30: largest and smallest v_z after its pulse, m/s.
    pub h30_after: (f64, f64),
    /// Vertical move-out.
    pub vertical: Option<Moveout>,
    /// Horizontal move-out.
    pub horizontal: Option<Moveout>,
}

fn moveout(r: &VariantResult, names: &[(&str, f64)]) -> Option<Moveout> {
    let (mut x, mut t) = (Vec::new(), Vec::new());
    for (n, d) in names {
        let Ok(s) = r.sensor(n) else { continue };
        // Under gravity the relaxed heap keeps a residual rattle of the
        // accelerations (with the default's tolerance, KE below 1e-6 of its
        // peak, about 1 m/s^2 on the shallow line against pulses of 3-85
        // m/s^2 beyond 20 cm; at 1e-4 it was 8-36 m/s^2 and hid the pulses
        // beyond 40 cm): the pick is made on |a - a(0)| with the threshold
        // raised to twice the largest value before the earliest possible
        // arrival, and a sensor whose pulse is not 5x that noise is left
        // out. The earliest arrival is range / 1500 m/s: on the axis the
        // front under the bead reaches V15 in 0.13 ms (about 1150 m/s, far
        // above any wave of the heap; a window of range / 300 m/s held the
        // pulse itself there and dropped V15-V30 as noisy).
        let a0 = s.acc.first().copied().unwrap_or([0.0; 3]);
        let a: Vec<f64> = s
            .acc
            .iter()
            .map(|a| {
                ((a[0] - a0[0]).powi(2) + (a[1] - a0[1]).powi(2) + (a[2] - a0[2]).powi(2)).sqrt()
            })
            .collect();
        let t_quiet = d / 1500.0;
        let noise = s
            .time
            .iter()
            .zip(&a)
            .filter(|(t, _)| **t < t_quiet)
            .fold(0.0f64, |m, (_, v)| m.max(*v));
        let peak = a.iter().cloned().fold(0.0f64, f64::max);
        if peak <= 5.0 * noise || peak <= 0.0 {
            continue;
        }
        let fraction = (2.0 * noise / peak).max(0.1);
        if let Some(p) = threshold_pick(&s.time, &a, fraction) {
            x.push(*d);
            t.push(p);
        }
    }
    fit_moveout(&x, &t)
}

fn value_at(t: &[f64], v: &[f64], time: f64) -> f64 {
    let k = t
        .iter()
        .position(|&x| x >= time - 1e-12)
        .unwrap_or(t.len().saturating_sub(1));
    v.get(k).copied().unwrap_or(f64::NAN)
}

fn row(r: &VariantResult, gravity: bool, end: f64) -> anyhow::Result<GravityRow> {
    let s = r.sensor("V21")?;
    let vz: Vec<f64> = s.vel.iter().map(|v| v[2]).collect();
    let k = (0..vz.len())
        .min_by(|&a, &b| vz[a].total_cmp(&vz[b]))
        .unwrap_or(0);
    // "After the pulse": from the time v_z has come back above half its
    // minimum following the peak.
    let back = (k..vz.len())
        .find(|&i| vz[i] > 0.5 * vz[k])
        .unwrap_or(vz.len() - 1);
    let v21_max_after = vz[back..].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let a21 = magnitudes(&s.acc).into_iter().fold(0.0, f64::max);
    let h = r.sensor("H30")?;
    let hz: Vec<f64> = h.vel.iter().map(|v| v[2]).collect();
    let kh = (0..hz.len())
        .min_by(|&a, &b| hz[a].total_cmp(&hz[b]))
        .unwrap_or(0);
    let after = &hz[kh..];
    let vertical = moveout(
        r,
        &[
            ("V15", 0.15),
            ("V21", 0.21),
            ("V30", 0.30),
            ("V42", 0.42),
            ("V60", 0.60),
        ],
    );
    let horizontal = moveout(
        r,
        &[
            ("H10", 0.10),
            ("H20", 0.20),
            ("H30", 0.30),
            ("H40", 0.40),
            ("H50", 0.50),
            ("H60", 0.60),
            ("H70", 0.70),
        ],
    );
    Ok(GravityRow {
        gravity,
        v21_pulse_time: s.time[k],
        v21_max_after,
        v21_end: *vz.last().unwrap_or(&f64::NAN),
        v21_peak_acc: a21,
        h30_vz: (
            value_at(&h.time, &hz, 0.8 * end),
            *hz.last().unwrap_or(&f64::NAN),
        ),
        h30_after: (
            after.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            after.iter().cloned().fold(f64::INFINITY, f64::min),
        ),
        vertical,
        horizontal,
    })
}

/// Run the study.
pub fn run(a: GravityArgs) -> anyhow::Result<()> {
    super::create_out(&a.common)?;
    let base = super::base_config(&a.common, EMBEDDED, "examples/paper_gravity/cosim.toml")?;
    let mut cfg0 = base.config.clone();
    if a.common.quick {
        super::make_quick(&mut cfg0, 2.5e-3, &a.common);
        cfg0.gravity.relax_max_steps = cfg0.gravity.relax_max_steps.min(3000);
    }
    cfg0.output.snapshots.clear();
    for n in ["V21", "H30"] {
        anyhow::ensure!(
            cfg0.sensors.iter().any(|s| s.name == n),
            "{}: the gravity study needs a sensor named {n} ([[sensor]] name = \"{n}\")",
            base.origin
        );
    }
    let variants: Vec<Variant> = [true, false]
        .iter()
        .map(|&g| {
            let mut c = cfg0.clone();
            c.gravity.enabled = g;
            Variant {
                name: if g {
                    "gravity".into()
                } else {
                    "no_gravity".into()
                },
                label: if g {
                    "gravity 9.81 m/s^2, preloaded".into()
                } else {
                    "no gravity".into()
                },
                config: c,
            }
        })
        .collect();
    let results = run_all(&base, &variants, &a.common, "gravity")?;
    let end = cfg0.time.end;
    let g = row(&results[0], true, end)?;
    let n = row(&results[1], false, end)?;
    let mut checks = vec![
        Check::new(
            "V21 with gravity: rebound after the main pulse",
            "v_z turns positive",
            format!(
                "largest v_z after the pulse {} m/s",
                sig(g.v21_max_after, 2)
            ),
            g.v21_max_after > 0.0,
            "",
        ),
        Check::new(
            "V21 without gravity: no rebound",
            &format!("v_z stays negative after the pulse, to {} ms", end * 1e3),
            format!(
                "largest v_z after the pulse {} m/s, at the end {} m/s",
                sig(n.v21_max_after, 2),
                sig(n.v21_end, 2)
            ),
            n.v21_max_after < 0.0,
            "",
        ),
        Check::new(
            "H30 without gravity: free flight",
            "constant velocity late (change over the last 20 % of the record < 10 % of |v|)",
            format!("v_z {} then {} m/s", sig(n.h30_vz.0, 3), sig(n.h30_vz.1, 3)),
            (n.h30_vz.1 - n.h30_vz.0).abs() < 0.1 * n.h30_vz.0.abs() && n.h30_vz.0 != 0.0,
            "",
        ),
        Check::new(
            "H30 with gravity: falls and rebounds",
            "v_z changes sign after its pulse",
            format!(
                "v_z after the pulse from {} to {} m/s",
                sig(g.h30_after.1, 2),
                sig(g.h30_after.0, 2)
            ),
            g.h30_after.0 > 0.0 && g.h30_after.1 < 0.0,
            "",
        ),
        Check::new(
            "peak |a| at V21, without over with gravity",
            "paper: 1.33 / 0.6 = 2.2 (33 % above, 40 % below the measurement)",
            sig(n.v21_peak_acc / g.v21_peak_acc.max(1e-300), 3),
            {
                let q = n.v21_peak_acc / g.v21_peak_acc.max(1e-300);
                (q / 2.2 - 1.0).abs() < 0.5
            },
            "within a factor 1.5 of 2.2",
        ),
    ];
    for r in [&g, &n] {
        let which = if r.gravity { "with" } else { "without" };
        checks.push(Check::new(
            &format!("vertical move-out {which} gravity"),
            "measured 150 m/s (within 20 %)",
            r.vertical
                .map(|m| format!("{} +- {} m/s", sig(m.velocity, 3), sig(m.sigma, 2)))
                .unwrap_or("none".into()),
            r.vertical
                .is_some_and(|m| (m.velocity / 150.0 - 1.0).abs() <= 0.2),
            "",
        ));
        checks.push(Check::new(
            &format!("shallow move-out {which} gravity"),
            "measured about 80 m/s (within 25 %)",
            r.horizontal
                .map(|m| format!("{} +- {} m/s", sig(m.velocity, 3), sig(m.sigma, 2)))
                .unwrap_or("none".into()),
            r.horizontal
                .is_some_and(|m| (m.velocity / 80.0 - 1.0).abs() <= 0.25),
            "the experiment's; the paper's model missed it too (section 3.2: its shallow waves keep the vertical move-out, ahead of time)",
        ));
        let ratio = r
            .horizontal
            .zip(r.vertical)
            .map(|(h, v)| h.velocity / v.velocity);
        checks.push(Check::new(
            &format!("shallow against vertical move-out {which} gravity"),
            "the paper's model: the same (within 20 %)",
            ratio.map(|q| sig(q, 3)).unwrap_or("none".into()),
            ratio.is_some_and(|q| (q - 1.0).abs() <= 0.2),
            "ratio shallow / vertical",
        ));
    }
    let out = &a.common.out;
    #[derive(Serialize)]
    struct Doc<'a> {
        provenance: super::report::Provenance,
        rows: [&'a GravityRow; 2],
        checks: &'a [Check],
    }
    write_json(
        &out.join("gravity.json"),
        &Doc {
            provenance: provenance("gravity", &base, a.common.quick),
            rows: [&g, &n],
            checks: &checks,
        },
    )?;
    let mut fig = Figure::new("with (red) and without (blue) gravity", 2, 2, 600, 340);
    for (col, name) in ["V21", "H30"].iter().enumerate() {
        let series: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = results
            .iter()
            .map(|r| {
                let s = r.sensor(name).expect("sensor checked above");
                (
                    s.time.iter().map(|t| t * 1e3).collect(),
                    s.vel.iter().map(|v| v[2]).collect(),
                    s.acc.iter().map(|a| a[2]).collect(),
                )
            })
            .collect();
        let labels = ["gravity", "no gravity"];
        let cols = [COLOURS[0], COLOURS[2]];
        let vc: Vec<Curve> = series
            .iter()
            .enumerate()
            .map(|(i, s)| Curve::line(&s.0, s.1.clone(), cols[i], labels[i]))
            .collect();
        let ac: Vec<Curve> = series
            .iter()
            .enumerate()
            .map(|(i, s)| Curve::line(&s.0, s.2.clone(), cols[i], labels[i]))
            .collect();
        fig.panel(
            col,
            0,
            &format!("{name} vertical velocity (m/s) vs time (ms)"),
            &vc,
            false,
            false,
        );
        fig.panel(
            col,
            1,
            &format!("{name} vertical acceleration (m/s^2) vs time (ms)"),
            &ac,
            false,
            false,
        );
    }
    fig.save(&out.join("gravity_waveforms.png"))?;
    let mut s = String::new();
    s += &super::report::title(
        "Gravity against no gravity (Figures 3 and 4 of the paper)",
        a.common.quick,
    );
    let _ = writeln!(
        s,
        "The calibrated model ({}), {} ms, {} elements, with gravity (preloaded by damped relaxation) and without.\n",
        base.origin,
        end * 1e3,
        results[0].stats.n_elements
    );
    s += "| | V21 pulse ms | V21 largest v_z after it m/s | V21 v_z at end m/s | V21 peak a m/s2 | H30 v_z late m/s | vertical move-out m/s | shallow move-out m/s |\n|---|---|---|---|---|---|---|---|\n";
    for r in [&g, &n] {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} -> {} | {} | {} |",
            if r.gravity { "gravity" } else { "no gravity" },
            sig(r.v21_pulse_time * 1e3, 3),
            sig(r.v21_max_after, 2),
            sig(r.v21_end, 2),
            sig(r.v21_peak_acc, 3),
            sig(r.h30_vz.0, 2),
            sig(r.h30_vz.1, 2),
            r.vertical.map(|m| sig(m.velocity, 3)).unwrap_or("-".into()),
            r.horizontal
                .map(|m| sig(m.velocity, 3))
                .unwrap_or("-".into()),
        );
    }
    s += &super::report::report_tail(&results, &checks, "- `gravity_waveforms.png`: vertical velocity (top) and acceleration (bottom) at V21 and H30, with and without gravity.\n");
    write_whole(&out.join("report.md"), s.as_bytes())?;
    eprintln!("wrote {}", out.join("report.md").display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::parse_text as parse;
    use super::EMBEDDED;

    #[test]
    fn base_is_the_default_example_with_the_studies_bead_contact() {
        // `examples/paper_gravity/cosim.toml` says so in its header: the
        // embedded default without snapshots, whose bead contact (and mesh
        // at the impact) is the Table 1 base's.
        let mut g = parse(EMBEDDED);
        let default = parse(crate::config_file::TANK_TOML);
        let studies = parse(super::super::table1::EMBEDDED);
        assert_eq!(g.mesh.h_min, studies.mesh.h_min);
        assert_eq!(g.contact, studies.contact);
        assert_eq!(g.target.erosion_stretch, studies.target.erosion_stretch);
        assert_eq!(g.target.eroded_nodes, studies.target.eroded_nodes);
        assert_eq!(g.time.stepping, studies.time.stepping);
        assert!(g.output.snapshots.is_empty());
        g.output.snapshots = default.output.snapshots.clone();
        assert_eq!(g, default);
    }
}
