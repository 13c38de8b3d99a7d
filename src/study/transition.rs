//! `cosim study transition`: the elastic-plastic transition (the paper's
//! Figure 2): peak pressure against distance for three values of P_el, the
//! break in its slope against the distance where the peak falls below P_el
//! ([`super::peak_decay`]), and waveforms at a point where the peak exceeds
//! P_el (an elastic precursor, then the plastic wave) and one where it does
//! not (the elastic wave only).
//!
//! The runs: the final model's material (K_trans 6 MPa, m 5) without gravity
//! on the study mesh, P_el = 1e3, 1e4 and 1e5 Pa (the paper shows three
//! values without listing them; its Figure 2b uses 1e4 Pa and its final
//! model 1e3 Pa). The two-wave test (Figures 2b, 2c) reads the move-out of
//! the pressure peak on the measuring line above and below P_el against the
//! elastic front's ([`super::two_waves`]); the waveform figure shows the
//! farthest sensor above 2 P_el and the nearest beyond it below P_el / 2.
//!
//! Two readings of Figure 2a, both reported: the binned median over every
//! direction (the elements' peak pressures, what the paper's figure plots
//! as far as its caption says), and the sensors every 1 cm on the vertical
//! axis from 8 cm out ([`AXIS_FROM`]), the paper's vertical
//! sensor line, where the wave is the strongest and the binned median's mix
//! of directions does not blur the decay. The same two-segment fit and
//! crossing are applied to both.

use super::figures::Figure;
use super::layout::{Ray, DEFAULT_LINE_POLAR_DEG};
use super::line_measures::{line_arrivals, magnitudes, LineArrivals};
use super::peak_decay::{crossing, profile, slope_break, Hinge, PeakProfile};
use super::report::{provenance, sig, write_json, write_whole, Check};
use super::two_waves::TwoWaves;
use super::variant::{run_all, Variant, VariantResult};
use super::CommonArgs;
use far_field::plot::{Curve, COLOURS};
use serde::Serialize;
use std::fmt::Write as _;

/// Arguments of `cosim study transition`.
#[derive(clap::Args, Debug)]
pub struct TransitionArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Elastic limits P_el of the runs, Pa.
    #[arg(long, value_delimiter = ',', default_values_t = [1.0e3, 1.0e4, 1.0e5])]
    pub p_el: Vec<f64>,
    /// Measuring line: polar angle from the downward vertical, degrees.
    #[arg(long, default_value_t = DEFAULT_LINE_POLAR_DEG)]
    pub line_polar_deg: f64,
}

/// One P_el.
#[derive(Clone, Debug, Serialize)]
pub struct TransitionRow {
    /// Elastic limit, Pa.
    pub p_el: f64,
    /// Binned peak pressure against distance.
    pub profile: PeakProfile,
    /// The slope break.
    pub hinge: Option<Hinge>,
    /// Where the binned peak falls below P_el, m.
    pub r_pel: Option<f64>,
    /// Relative distance of the break from `r_pel`.
    pub break_error: Option<f64>,
    /// Peak pressure at the vertical axis's sensors from [`AXIS_FROM`] out
    /// (`median` holds each sensor's peak, `count` 1).
    pub axis: PeakProfile,
    /// The slope break of `axis`.
    pub axis_hinge: Option<Hinge>,
    /// Where the axis peak falls below P_el, m.
    pub axis_r_pel: Option<f64>,
    /// Relative distance of the axis break from `axis_r_pel`.
    pub axis_break_error: Option<f64>,
    /// Ranges of the axis sensors left out because their peak had not
    /// passed by the end of the run ([`PEAK_PASSED`]), m.
    pub axis_not_passed: Vec<f64>,
    /// Arrivals on the measuring line.
    pub line: LineArrivals,
    /// Above-P_el sensor: (range m, peak Pa, delay from the elastic pick to the pressure peak s).
    pub above: Option<(f64, f64, f64)>,
    /// Below-P_el sensor: the same.
    pub below: Option<(f64, f64, f64)>,
    /// The move-outs of the two-wave test ([`super::two_waves`]).
    pub two_waves: TwoWaves,
}

/// Nearest axis sensor range used for the axis profile, m: the near-source
/// cut of the two-wave test too. Nearer, the axis runs through the crushed
/// crater lining around the bead (stopped 3-4 cm down on the studies' base):
/// 2.2 MPa at 5 cm, 0.43 MPa at 6-7 cm, 86 kPa at 8 cm in the reference run
/// for P_el 1e4 Pa, a fall as r^-6 that any two-segment fit would take for
/// the break.
pub const AXIS_FROM: f64 = 0.08;

/// A sensor's peak counts only when the trace has fallen to this fraction
/// of it by the end of the run: a trace still near its largest value at the
/// end is a wave still arriving (the slow compaction wave of P_el = 1e3 Pa
/// reaches 36 cm at the end of the 4.5 ms run), whose peak is not yet known.
pub const PEAK_PASSED: f64 = 0.5;

/// The axis sensors' peak pressures from [`AXIS_FROM`] to `r_max` m as a
/// profile (one sensor a point), from each sensor's range, peak pressure
/// and pressure at the end of the run (Pa). Sensors whose peak has not
/// passed by the end ([`PEAK_PASSED`]) are left out and their ranges
/// returned, to be reported.
fn axis_profile(range: &[f64], peak: &[f64], last: &[f64], r_max: f64) -> (PeakProfile, Vec<f64>) {
    let mut p = PeakProfile::default();
    let mut not_passed = Vec::new();
    for ((r, pk), end) in range.iter().zip(peak).zip(last) {
        if *r < AXIS_FROM - 1e-9 || *r > r_max || *pk <= 0.0 {
            continue;
        }
        if *end > PEAK_PASSED * pk {
            not_passed.push(*r);
            continue;
        }
        p.distance.push(*r);
        p.median.push(*pk);
        p.count.push(1);
    }
    (p, not_passed)
}

/// [`axis_profile`] of the sensors of `axis` in run `r`.
fn axis_profile_of(
    r: &VariantResult,
    axis: &Ray,
    r_max: f64,
) -> anyhow::Result<(PeakProfile, Vec<f64>)> {
    let (mut range, mut peak, mut last) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..axis.ranges.len() {
        let s = r.sensor(&axis.name(k))?;
        range.push(axis.ranges[k]);
        peak.push(s.pressure.iter().cloned().fold(0.0, f64::max));
        last.push(s.pressure.last().copied().unwrap_or(0.0));
    }
    Ok(axis_profile(&range, &peak, &last, r_max))
}

/// The relative distance of a break from a crossing.
fn break_error(h: Option<Hinge>, r_pel: Option<f64>) -> Option<f64> {
    match (h, r_pel) {
        (Some(h), Some(rp)) => Some(h.distance / rp - 1.0),
        _ => None,
    }
}

/// The waveform figure's two sensors of the line (Figures 2b, 2c): the
/// farthest from [`AXIS_FROM`] out whose peak passes `2 P_el` (above: the
/// precursor and the plastic wave have had the most range to part there),
/// and the nearest one beyond it whose peak stays under `P_el / 2` (below).
fn two_points(la: &LineArrivals, p_el: f64) -> (Option<usize>, Option<usize>) {
    let above = (0..la.range.len())
        .rfind(|&i| la.range[i] >= AXIS_FROM && la.peak_pressure[i] > 2.0 * p_el);
    let below = (0..la.range.len()).find(|&i| {
        la.range[i] >= AXIS_FROM && la.peak_pressure[i] < 0.5 * p_el && above.is_none_or(|a| i > a)
    });
    (above, below)
}

/// The two checks of a break, for one reading of Figure 2a (`what` names
/// it, "" for the binned median): a break that fits at least twice better
/// than one line, and its distance within 20 % of where the peak falls
/// below P_el.
fn break_checks(
    checks: &mut Vec<Check>,
    p_el: f64,
    what: &str,
    h: Option<Hinge>,
    r_pel: Option<f64>,
    error: Option<f64>,
) {
    checks.push(Check::new(
        &format!("P_el {p_el:.0e}: {what}a break in the slope"),
        "two log-log slopes; the hinge fits at least twice better than one line",
        h.map(|h| {
            format!(
                "slopes {} / {} at {} cm, SSE {} against {}",
                sig(h.slope_inner, 2),
                sig(h.slope_outer, 2),
                sig(100.0 * h.distance, 2),
                sig(h.sse, 2),
                sig(h.sse_line, 2)
            )
        })
        .unwrap_or_else(|| "too few points".into()),
        h.is_some_and(|h| h.sse <= 0.5 * h.sse_line),
        "",
    ));
    checks.push(Check::new(
        &format!("P_el {p_el:.0e}: {what}break where the peak falls below P_el"),
        "within 20 %",
        match (h, r_pel, error) {
            (Some(h), Some(rp), Some(e)) => format!(
                "break {} cm, peak = P_el at {} cm ({:+} %)",
                sig(100.0 * h.distance, 2),
                sig(100.0 * rp, 2),
                sig(100.0 * e, 2)
            ),
            (_, None, _) => "the peak never falls below P_el in the range".into(),
            _ => "no break".into(),
        },
        error.is_some_and(|e| e.abs() <= 0.2),
        "",
    ));
}

/// Run the study.
pub fn run(a: TransitionArgs) -> anyhow::Result<()> {
    super::create_out(&a.common)?;
    let (base, mut cfg0) = super::parametric_base(&a.common)?;
    let (line, axis) = super::table1::lines(cfg0.mesh.angle_deg, a.line_polar_deg);
    cfg0.sensors = line.sensors();
    cfg0.sensors.extend(axis.sensors());
    let variants: Vec<Variant> = a
        .p_el
        .iter()
        .map(|&p| {
            let mut c = cfg0.clone();
            c.target.p_el = p;
            Variant {
                name: format!("pel_{p:.0e}").replace('+', ""),
                label: format!("P_el {p:.0e} Pa"),
                config: c,
            }
        })
        .collect();
    let results = run_all(&base, &variants, &a.common, "transition")?;
    // Out to where the elastic wave has passed by the end (at the heap's
    // ~0.85 of the continuum P speed), and inside the walls.
    let t = &cfg0.target;
    let c_heap = 0.85 * ((t.k_el + 4.0 / 3.0 * t.shear_modulus) / t.density).sqrt();
    let r_max = (0.92 * cfg0.mesh.radius.min(cfg0.mesh.depth)).min(0.8 * c_heap * cfg0.time.end);
    let mut rows = Vec::new();
    for (p_el, r) in a.p_el.iter().zip(&results) {
        let prof = profile(&r.peak, 0.03, r_max, 24);
        let hinge = slope_break(&prof);
        let r_pel = crossing(&prof, *p_el);
        let la = line_arrivals(r, &line, 0.1)?;
        let (ax, axis_not_passed) = axis_profile_of(r, &axis, r_max)?;
        let axis_hinge = slope_break(&ax);
        let axis_r_pel = crossing(&ax, *p_el);
        let (ia, ib) = two_points(&la, *p_el);
        let two_waves = TwoWaves::measure(&la, *p_el, r_max);
        let pt = |i: Option<usize>| {
            i.map(|i| {
                (
                    la.range[i],
                    la.peak_pressure[i],
                    la.t_peak_pressure[i] - la.t_acceleration[i],
                )
            })
        };
        rows.push(TransitionRow {
            p_el: *p_el,
            break_error: break_error(hinge, r_pel),
            hinge,
            axis_break_error: break_error(axis_hinge, axis_r_pel),
            axis_hinge,
            axis_r_pel,
            axis_not_passed,
            axis: ax,
            r_pel,
            above: pt(ia),
            below: pt(ib),
            two_waves,
            line: la,
            profile: prof,
        });
    }
    let mut checks = Vec::new();
    for r in &rows {
        break_checks(&mut checks, r.p_el, "", r.hinge, r.r_pel, r.break_error);
        break_checks(
            &mut checks,
            r.p_el,
            "vertical axis: ",
            r.axis_hinge,
            r.axis_r_pel,
            r.axis_break_error,
        );
        checks.push(Check::new(
            &format!(
                "P_el {:.0e}: precursor then plastic wave above P_el, elastic only below",
                r.p_el
            ),
            "on the line from 8 cm: the peak above P_el slower than the elastic front (> 2 standard errors); below P_el its slowness nearer the front's than the plastic peak's",
            r.two_waves.describe(),
            r.two_waves.matches(),
            "",
        ));
    }
    let out = &a.common.out;
    #[derive(Serialize)]
    struct Doc<'a> {
        provenance: super::report::Provenance,
        rows: &'a [TransitionRow],
        checks: &'a [Check],
    }
    write_json(
        &out.join("transition.json"),
        &Doc {
            provenance: provenance("transition", &base, a.common.quick),
            rows: &rows,
            checks: &checks,
        },
    )?;
    // Figure 2a.
    let mut fig = Figure::new("peak pressure (Pa) vs distance (m)", 2, 1, 700, 560);
    let labels: Vec<String> = rows
        .iter()
        .map(|r| format!("P_el {:.0e} Pa", r.p_el))
        .collect();
    let readings: [(&str, fn(&TransitionRow) -> &PeakProfile); 2] = [
        ("bin medians; dashed: P_el", |r| &r.profile),
        ("vertical axis sensors; dashed: P_el", |r| &r.axis),
    ];
    for (col, (title, of)) in readings.into_iter().enumerate() {
        let levels: Vec<Vec<f64>> = rows
            .iter()
            .map(|r| vec![r.p_el; of(r).distance.len()])
            .collect();
        let mut curves = Vec::new();
        for (k, r) in rows.iter().enumerate() {
            let prof = of(r);
            curves.push(Curve::line(
                &prof.distance,
                prof.median.clone(),
                COLOURS[k],
                &labels[k],
            ));
            curves.push(Curve::dashed(
                &prof.distance,
                levels[k].clone(),
                COLOURS[k],
                "",
            ));
        }
        fig.panel(col, 0, title, &curves, true, true);
    }
    fig.save(&out.join("transition_peak.png"))?;
    // Figures 2b and 2c: waveforms above and below P_el.
    let mut fig = Figure::new("waveforms above and below P_el", 2, rows.len(), 600, 300);
    for (k, (row, res)) in rows.iter().zip(&results).enumerate() {
        for (col, pt) in [row.above, row.below].iter().enumerate() {
            let Some((range, _, _)) = pt else { continue };
            let name = line.name(
                line.ranges
                    .iter()
                    .position(|r| (r - range).abs() < 1e-9)
                    .unwrap_or(0),
            );
            let s = res.sensor(&name)?;
            let t: Vec<f64> = s.time.iter().map(|t| t * 1e3).collect();
            let pmax = s.pressure.iter().cloned().fold(1e-300, f64::max);
            let a = magnitudes(&s.acc);
            let amax = a.iter().cloned().fold(1e-300, f64::max);
            let title = format!(
                "P_el {:.0e}, {} {} cm: normalised vs time (ms)",
                row.p_el,
                if col == 0 { "above" } else { "below" },
                sig(100.0 * range, 2)
            );
            let curves = [
                Curve::line(
                    &t,
                    s.pressure.iter().map(|p| p / pmax).collect(),
                    COLOURS[0],
                    "pressure",
                ),
                Curve::line(
                    &t,
                    a.iter().map(|x| x / amax).collect(),
                    COLOURS[2],
                    "|acc|",
                ),
            ];
            fig.panel(col, k, &title, &curves, false, false);
        }
    }
    fig.save(&out.join("transition_waveforms.png"))?;
    let mut s = String::new();
    s += &super::report::title(
        "The elastic-plastic transition (Figure 2 of the paper)",
        a.common.quick,
    );
    let _ = writeln!(
        s,
        "Final-model material (K_trans {} MPa, m {}) without gravity, {} ms, {} elements; P_el = {}. Peak pressure: median of the elements' peak pressures in 24 log-spaced distance bins, and the peak at each vertical-axis sensor from {} cm out; the break: best two-segment fit in log-log (`src/study/peak_decay.rs`) of each.\n",
        cfg0.target.k_trans / 1e6,
        cfg0.target.m,
        cfg0.time.end * 1e3,
        results.first().map(|r| r.stats.n_elements).unwrap_or(0),
        a.p_el.iter().map(|p| format!("{p:.0e} Pa")).collect::<Vec<_>>().join(", "),
        sig(100.0 * AXIS_FROM, 2)
    );
    s += "| P_el Pa | reading | break cm | slope inside / outside | hinge SSE / one line | peak = P_el at cm | break error |\n|---|---|---|---|---|---|---|\n";
    for r in &rows {
        for (what, h, rp, e) in [
            ("binned median", r.hinge, r.r_pel, r.break_error),
            (
                "vertical axis sensors",
                r.axis_hinge,
                r.axis_r_pel,
                r.axis_break_error,
            ),
        ] {
            let _ = writeln!(
                s,
                "| {:.0e} | {what} | {} | {} / {} | {} | {} | {} |",
                r.p_el,
                h.map(|h| sig(100.0 * h.distance, 3)).unwrap_or("-".into()),
                h.map(|h| sig(h.slope_inner, 2)).unwrap_or("-".into()),
                h.map(|h| sig(h.slope_outer, 2)).unwrap_or("-".into()),
                h.map(|h| format!("{:.2}", h.sse / h.sse_line))
                    .unwrap_or("-".into()),
                rp.map(|x| sig(100.0 * x, 3))
                    .unwrap_or("beyond the range".into()),
                e.map(|e| format!("{:+.0} %", 100.0 * e))
                    .unwrap_or("-".into()),
            );
        }
    }
    for r in &rows {
        if let (Some(a), Some(b)) = (r.axis_not_passed.first(), r.axis_not_passed.last()) {
            let _ = writeln!(
                s,
                "\nP_el {:.0e}: {} vertical-axis sensors from {} to {} cm left out, their trace still above {} % of its peak at the end of the run (a wave still arriving).",
                r.p_el,
                r.axis_not_passed.len(),
                sig(100.0 * a, 2),
                sig(100.0 * b, 2),
                sig(100.0 * PEAK_PASSED, 2)
            );
        }
    }
    s += &super::report::report_tail(&results, &checks, "- `transition_peak.png`: peak pressure against distance (Figure 2a), binned (left) and at the vertical axis's sensors (right), dashed the P_el levels.\n- `transition_waveforms.png`: normalised pressure and |a| at a sensor above P_el (left) and below (right), per P_el (Figures 2b, 2c).\n");
    write_whole(&out.join("report.md"), s.as_bytes())?;
    eprintln!("wrote {}", out.join("report.md").display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The axis profile keeps the sensors from `AXIS_FROM` to `r_max` with a
    /// signal whose peak has passed, each as one point; the crater lining's
    /// sensors nearer in are left out, and those whose trace is still above
    /// half its peak at the end are left out and listed.
    #[test]
    fn axis_profile_keeps_the_passed_peaks_between_the_crater_and_r_max() {
        let range: Vec<f64> = (2..=40).map(|k| k as f64 * 0.01).collect();
        let peak: Vec<f64> = range
            .iter()
            .map(|r| if *r < 0.3 { 1e3 / r } else { 0.0 })
            .collect();
        // The wave is still arriving at 20 and 21 cm.
        let last: Vec<f64> = range
            .iter()
            .zip(&peak)
            .map(|(r, p)| {
                if (0.195..0.215).contains(r) {
                    0.9 * p
                } else {
                    0.1 * p
                }
            })
            .collect();
        let (p, not_passed) = axis_profile(&range, &peak, &last, 0.25);
        let expect: Vec<f64> = (8..=25)
            .filter(|k| *k != 20 && *k != 21)
            .map(|k| k as f64 * 0.01)
            .collect();
        assert_eq!(p.distance.len(), expect.len(), "{:?}", p.distance);
        for (d, e) in p.distance.iter().zip(&expect) {
            assert!((d - e).abs() < 1e-12);
        }
        assert_eq!(not_passed.len(), 2, "{not_passed:?}");
        assert!(p.count.iter().all(|&c| c == 1));
        assert!((p.median[0] - 1e3 / 0.08).abs() < 1e-9);
    }
}
