//! The report of `cosim study table1`: the comparison table, the
//! acceptance checks measured point by point, `report.md` and the PNG
//! figures (move-outs, the summary against the paper, waveforms). The
//! measurements themselves are in [`super::table1`].

use super::figures::Figure;
use super::layout::Ray;
use super::line_measures::{magnitudes, Window};
use super::picks::Moveout;
use super::report::{sig, Check};
use super::table1::{velocity_ratio, Table1Args, Table1Row};
use super::variant::VariantResult;
use far_field::plot::{Curve, COLOURS};
use std::fmt::Write as _;

fn opt(v: Option<f64>, d: usize) -> String {
    v.map(|x| sig(x, d)).unwrap_or_else(|| "-".into())
}

fn mo(m: Option<Moveout>) -> String {
    m.map(|m| format!("{} +- {}", sig(m.velocity, 3), sig(m.sigma, 2)))
        .unwrap_or_else(|| "none".into())
}

/// The comparison table, paper value / ours / ratio in each cell.
pub fn table_md(rows: &[Table1Row]) -> String {
    let mut s = String::from("| run | m | K_trans MPa | sqrt(K_trans/rho) m/s | plastic v m/s: paper / ours / ratio | elastic v m/s: paper / ours / ratio | peak P at 20 cm kPa: paper / ours / ratio |\n|---|---|---|---|---|---|---|\n");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} / {} / {} | {} / {} / {} | {} / {} / {} |",
            r.paper.run,
            r.paper.m,
            r.paper.k_trans / 1e6,
            sig(r.sqrt_ktrans_rho, 2),
            r.paper.plastic.0,
            mo(r.plastic),
            opt(r.plastic_ratio(), 3),
            r.paper.elastic.0,
            mo(r.elastic),
            opt(r.elastic_ratio(), 3),
            r.paper.p20 / 1e3,
            opt(r.p20.map(|p| p / 1e3), 3),
            opt(r.p20_ratio(), 3),
        );
    }
    s
}

/// The acceptance points of the issue, measured.
pub fn checks(rows: &[Table1Row]) -> Vec<Check> {
    let mut c = Vec::new();
    for r in rows {
        let n = r.paper.run;
        let ev = r.elastic.map(|m| m.velocity);
        c.push(Check::new(
            &format!("run {n}: elastic velocity in the physical range"),
            "107-162 m/s (acoustic to solid P speed)",
            opt(ev, 3),
            ev.is_some_and(|v| (107.0..=162.0).contains(&v)),
            "",
        ));
        c.push(Check::new(
            &format!("run {n}: elastic velocity against the paper"),
            &format!("{} m/s within 5 %", r.paper.elastic.0),
            opt(r.elastic_ratio(), 3),
            r.elastic_ratio().is_some_and(|x| (x - 1.0).abs() <= 0.05),
            "ratio ours / paper",
        ));
        c.push(Check::new(
            &format!("run {n}: plastic velocity against the paper"),
            &format!("{} m/s within 10 %", r.paper.plastic.0),
            opt(r.plastic_ratio(), 3),
            r.plastic_ratio().is_some_and(|x| (x - 1.0).abs() <= 0.10),
            "ratio ours / paper",
        ));
        let pv = r.plastic.map(|m| m.velocity);
        c.push(Check::new(
            &format!("run {n}: plastic velocity above sqrt(K_trans/rho)"),
            &format!("> {} m/s", sig(r.sqrt_ktrans_rho, 2)),
            opt(pv, 3),
            pv.is_some_and(|v| v > r.sqrt_ktrans_rho),
            "",
        ));
        c.push(Check::new(
            &format!("run {n}: peak pressure at 20 cm"),
            &format!("{} kPa within a factor 1.5", r.paper.p20 / 1e3),
            opt(r.p20_ratio(), 3),
            r.p20_ratio()
                .is_some_and(|x| (1.0 / 1.5..=1.5).contains(&x)),
            "ratio ours / paper",
        ));
        c.push(Check::new(
            &format!("run {n}: elastic faster than plastic"),
            "v_elastic > v_plastic",
            format!("{} > {}", opt(ev, 3), opt(pv, 3)),
            matches!((ev, pv), (Some(e), Some(p)) if e > p),
            "",
        ));
    }
    let by_run = |k: usize| rows.iter().find(|r| r.paper.run == k);
    let k_runs: Vec<&Table1Row> = (1..=4).filter_map(by_run).collect();
    if k_runs.len() >= 2 {
        let pv: Vec<Option<f64>> = k_runs
            .iter()
            .map(|r| r.plastic.map(|m| m.velocity))
            .collect();
        let ordered = pv.iter().all(|v| v.is_some())
            && pv
                .windows(2)
                .all(|w| w[0].unwrap_or(0.0) > w[1].unwrap_or(0.0));
        c.push(Check::new(
            "plastic velocity falls with K_trans (runs 1-4)",
            "94 > 78 > 61 > 42 m/s",
            pv.iter()
                .map(|v| opt(*v, 3))
                .collect::<Vec<_>>()
                .join(" > "),
            ordered,
            "",
        ));
        let q: Vec<f64> = k_runs
            .iter()
            .filter_map(|r| r.p20.map(|p| p / r.paper.k_trans.sqrt()))
            .collect();
        let mean = q.iter().sum::<f64>() / q.len().max(1) as f64;
        let spread = q.iter().map(|x| (x / mean - 1.0).abs()).fold(0.0, f64::max);
        c.push(Check::new(
            "peak P at 20 cm / sqrt(K_trans) constant (runs 1-4)",
            "each within 20 % of the mean (paper: 1.83, 1.15, 0.94, 0.90 Pa^0.5: itself within 42 %)",
            format!("largest deviation {} %", sig(100.0 * spread, 2)),
            q.len() == k_runs.len() && spread <= 0.2,
            "",
        ));
    }
    let m_runs: Vec<&Table1Row> = (5..=8).filter_map(by_run).collect();
    if m_runs.len() >= 2 && k_runs.len() >= 2 {
        let spread = |rs: &[&Table1Row]| {
            let v: Vec<f64> = rs
                .iter()
                .filter_map(|r| r.plastic.map(|m| m.velocity))
                .collect();
            v.iter().cloned().fold(0.0, f64::max) / v.iter().cloned().fold(f64::INFINITY, f64::min)
        };
        let (sm, sk) = (spread(&m_runs), spread(&k_runs));
        c.push(Check::new(
            "m moderates the plastic velocity less than K_trans does",
            "spread over m = 3..6 (paper 1.31x) below spread over K_trans 0.9..7.9 MPa (paper 2.24x)",
            format!("{}x against {}x", sig(sm, 3), sig(sk, 3)),
            sm.is_finite() && sk.is_finite() && sm < sk,
            "",
        ));
    }
    for r in rows {
        c.push(Check::new(
            &format!("run {}: zone above 1 MPa", r.paper.run),
            "only a few elements within 5 cm of the impact",
            format!("out to {} cm", sig(100.0 * r.megapascal_extent, 2)),
            r.megapascal_extent <= 0.05,
            "largest distance of an element whose peak pressure passed 1 MPa",
        ));
    }
    c
}

/// The plastic move-out against the plane compaction wave's speeds.
fn compaction_md(rows: &[Table1Row], relaxed: bool) -> String {
    let ours = if relaxed {
        "These runs relax the shear of crushing elements (`target.crush_shear = \"relaxed\"`): on a resolved mesh their plastic move-out should approach the shear-free column."
    } else {
        "These runs keep the strength while crushing (`target.crush_shear = \"strength\"`, the default): on a resolved mesh their plastic move-out should approach the with-strength column."
    };
    let mut s = format!("\n## The plastic wave against the jump conditions\n\nThe speed of a plane steady compaction wave follows from the jump conditions at the peak pressure it carries (`near_field/src/compaction_wave.rs`), here the median peak pressure of the sensors in the plastic fit. Each cell gives two bounds: one front from rest, and a front behind the elastic precursor (from the state at P_el, whose uncrushed elements keep their shear). Without shear: no shear stress behind the front. With strength: this model's strength line at full use (slope S_max / P_Smax; the paper gives P_Smax but not S_max). A decaying spherical pulse need not sit on either bound; the bounds close up where the pressure is many times P_el. Where the paper's value lies in the shear-free column, the paper's compaction wave carries little shear stress. {}\n\n| run | median peak P kPa | without shear m/s | with strength m/s | ours m/s | paper m/s |\n|---|---|---|---|---|---|\n", ours);
    let pair = |a: f64, b: f64| format!("{}-{}", sig(a.min(b), 3), sig(a.max(b), 3));
    for r in rows {
        let w = r.compaction_wave;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            r.paper.run,
            opt(w.map(|w| w.pressure / 1e3), 3),
            w.map(|w| pair(w.acoustic_behind_precursor, w.acoustic_from_rest))
                .unwrap_or_else(|| "-".into()),
            w.map(|w| pair(w.strength_behind_precursor, w.strength_from_rest))
                .unwrap_or_else(|| "-".into()),
            opt(r.plastic.map(|m| m.velocity), 3),
            r.paper.plastic.0,
        );
    }
    s
}

/// A table with one row per run: `headings` after the run column, and the
/// cells `cells` gives each run.
fn per_run_md(
    rows: &[Table1Row],
    headings: &[String],
    cells: impl Fn(&Table1Row) -> Vec<String>,
) -> String {
    let mut s = String::from("| run |");
    for h in headings {
        let _ = write!(s, " {h} |");
    }
    s += "\n|---|";
    for _ in headings {
        s += "---|";
    }
    s += "\n";
    for r in rows {
        let _ = write!(s, "| {} |", r.paper.run);
        for c in cells(r) {
            let _ = write!(s, " {c} |");
        }
        s += "\n";
    }
    s
}

/// The elastic velocity picked at several thresholds, per run.
fn sensitivity_md(rows: &[Table1Row]) -> String {
    let headings: Vec<String> = rows
        .first()
        .map(|r| {
            r.elastic_by_threshold
                .iter()
                .map(|t| format!("{} % m/s", sig(100.0 * t.0, 2)))
                .collect()
        })
        .unwrap_or_default();
    String::from("\n## The elastic pick against its threshold\n\nThe paper does not give its threshold. A pulse that kept its shape would give the same move-out at every threshold; here it does not. A low threshold keys on the foot of the front, which the mesh spreads ahead of the wave as it travels (the dispersion of elements no smaller than the pulse), so it moves out faster than any wave of the medium; a high one keys on the crest, which lags as the pulse broadens. Where the compaction wave's accelerations exceed the precursor's many times (a soft crush curve, near the source), a threshold above the precursor's share of the trace's peak keys on the compaction wave there and on the precursor further out, and a fit over both mixes the two waves: its move-out can then be faster than either. The spread between the columns measures how far the front is from resolved, or from separated.\n\n")
        + &per_run_md(rows, &headings, |r| {
            r.elastic_by_threshold.iter().map(|t| mo(t.1)).collect()
        })
}

/// The elastic velocity over range segments of the fit window, per run.
fn segments_md(rows: &[Table1Row], threshold: f64) -> String {
    let mut headings: Vec<String> = rows
        .first()
        .map(|r| {
            r.elastic_by_segment
                .iter()
                .map(|t| format!("{}-{} cm m/s", sig(100.0 * t.0, 2), sig(100.0 * t.1, 2)))
                .collect()
        })
        .unwrap_or_default();
    headings.push("paper m/s".into());
    format!("\n## The elastic pick against range\n\nThe move-out at the {} % pick fitted over parts of the window. A front that travelled at one speed with one shape would give the same velocity in each. Where the apparent velocity falls with range, the front changes as it leaves the source; the same fall in a heap that neither crushes nor yields (the control run of `examples/paper_table1/README.md`) says that it is the elastic pulse's own, not the plastic wave's doing. The criteria use the whole window.\n\n", sig(100.0 * threshold, 2))
        + &per_run_md(rows, &headings, |r| {
            let mut c: Vec<String> = r.elastic_by_segment.iter().map(|t| mo(t.2)).collect();
            c.push(r.paper.elastic.0.to_string());
            c
        })
}

pub(super) fn report_md(
    a: &Table1Args,
    rows: &[Table1Row],
    checks: &[Check],
    results: &[VariantResult],
    end: f64,
) -> String {
    let n_elements = results.first().map(|r| r.stats.n_elements).unwrap_or(0);
    let mut s = String::new();
    s += &super::report::title("Table 1 of the paper, reproduced", a.common.quick);
    let _ = writeln!(
        s,
        "Eight runs without gravity, K_el = G = 10 MPa, P_el = {} Pa (the paper does not state P_el for Table 1: see `src/study/table1.rs`), {} target+impactor elements, {} ms each. Measured along a line of sensors every 1 cm at {} degrees from the vertical (the axis, the sector's apex edge, is given beside it: `src/study/layout.rs` says why it is not the measuring line). Plastic velocity: peak-pressure times against range, {}-{} cm, sensors above P_el; elastic velocity: threshold pick at {} % of each trace's peak |a|, {}-{} cm. Uncertainties are one standard error of the fit.\n",
        a.p_el,
        n_elements,
        end * 1e3,
        a.line_polar_deg,
        a.plastic_window[0] * 100.0,
        a.plastic_window[1] * 100.0,
        a.threshold * 100.0,
        a.elastic_window[0] * 100.0,
        a.elastic_window[1] * 100.0
    );
    s += "## The table\n\n";
    s += &table_md(rows);
    s += "\nOn the axis (apex edge), for comparison. The paper measured along the vertical axis; this study measures on the line above because on a coarse mesh the apex slivers are not representative of the shell at their range (`src/study/layout.rs`). Where the axis's peak pressure at 20 cm agrees with the line's (in brackets), the axis is representative too, and it is where the paper measured. The checks below stay on the line.\n\n| run | plastic v m/s: paper / axis / ratio | elastic v m/s: paper / axis / ratio | peak P at 20 cm kPa: paper / axis / ratio (line) |\n|---|---|---|---|\n";
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} / {} / {} | {} / {} / {} | {} / {} / {} ({}) |",
            r.paper.run,
            r.paper.plastic.0,
            mo(r.axis_plastic),
            opt(velocity_ratio(r.axis_plastic, r.paper.plastic.0), 3),
            r.paper.elastic.0,
            mo(r.axis_elastic),
            opt(velocity_ratio(r.axis_elastic, r.paper.elastic.0), 3),
            r.paper.p20 / 1e3,
            opt(r.axis_p20.map(|p| p / 1e3), 3),
            opt(r.axis_p20.map(|p| p / r.paper.p20), 3),
            opt(r.p20.map(|p| p / 1e3), 3)
        );
    }
    s += &sensitivity_md(rows);
    s += &segments_md(rows, a.threshold);
    s += &compaction_md(
        rows,
        results.first().is_some_and(|r| {
            r.config.target.crush_shear == near_field::config::CrushShear::Relaxed
        }),
    );
    s += &super::report::report_tail(results, checks, "- `table1_moveout.png`: arrival times against range for each run (red: peak pressure, blue: acceleration pick; dashed: the fits).\n- `table1_summary.png`: velocities and peak pressures, ours against the paper's.\n- `table1_waveforms.png`: pressure and |a| at 20 cm on the measuring line.\n");
    s
}

pub(super) fn plot_moveout(
    rows: &[Table1Row],
    pw: Window,
    ew: Window,
    path: &std::path::Path,
) -> anyhow::Result<()> {
    let cols = rows.len().clamp(1, 4);
    let nrows = rows.len().div_ceil(cols);
    let mut fig = Figure::new("arrival time (ms) vs range (m)", cols, nrows, 400, 300);
    for (k, r) in rows.iter().enumerate() {
        let la = &r.line;
        let tp: Vec<f64> = la.t_peak_pressure.iter().map(|t| t * 1e3).collect();
        let ta: Vec<f64> = la.t_acceleration.iter().map(|t| t * 1e3).collect();
        let fit = |m: Option<Moveout>, w: Window| -> (Vec<f64>, Vec<f64>) {
            match m {
                Some(m) => (
                    vec![w.from, w.to],
                    vec![
                        (m.t0 + w.from / m.velocity) * 1e3,
                        (m.t0 + w.to / m.velocity) * 1e3,
                    ],
                ),
                None => (vec![], vec![]),
            }
        };
        let (px, py) = fit(r.plastic, pw);
        let (ex, ey) = fit(r.elastic, ew);
        let curves = [
            Curve::points(&la.range, tp, COLOURS[0], "peak P"),
            Curve::points(&la.range, ta, COLOURS[2], "acc. pick"),
            Curve::dashed(&px, py, COLOURS[0], "plastic fit"),
            Curve::dashed(&ex, ey, COLOURS[2], "elastic fit"),
        ];
        let title = format!(
            "run {}: K_trans {} MPa, m {}",
            r.paper.run,
            r.paper.k_trans / 1e6,
            r.paper.m
        );
        fig.panel(k % cols, k / cols, &title, &curves, false, false);
    }
    fig.save(path)
}

pub(super) fn plot_summary(rows: &[Table1Row], path: &std::path::Path) -> anyhow::Result<()> {
    let mut fig = Figure::new("TABLE 1: OURS AGAINST THE PAPER", 3, 1, 420, 340);
    let run: Vec<f64> = rows.iter().map(|r| r.paper.run as f64).collect();
    let nan = f64::NAN;
    let pp: Vec<f64> = rows.iter().map(|r| r.paper.plastic.0).collect();
    let po: Vec<f64> = rows
        .iter()
        .map(|r| r.plastic.map_or(nan, |m| m.velocity))
        .collect();
    let sq: Vec<f64> = rows.iter().map(|r| r.sqrt_ktrans_rho).collect();
    fig.panel(
        0,
        0,
        "plastic velocity (m/s) vs run",
        &[
            Curve::points(&run, pp, COLOURS[6], "PAPER"),
            Curve::points(&run, po, COLOURS[0], "OURS"),
            Curve::points(&run, sq, COLOURS[3], "sqrt(K_trans/rho)"),
        ],
        false,
        false,
    );
    let ep: Vec<f64> = rows.iter().map(|r| r.paper.elastic.0).collect();
    let eo: Vec<f64> = rows
        .iter()
        .map(|r| r.elastic.map_or(nan, |m| m.velocity))
        .collect();
    let lo = vec![107.0; rows.len()];
    let hi = vec![162.0; rows.len()];
    fig.panel(
        1,
        0,
        "elastic velocity (m/s) vs run",
        &[
            Curve::points(&run, ep, COLOURS[6], "PAPER"),
            Curve::points(&run, eo, COLOURS[2], "OURS"),
            Curve::dashed(&run, lo, COLOURS[3], "107"),
            Curve::dashed(&run, hi, COLOURS[3], "162"),
        ],
        false,
        false,
    );
    let qp: Vec<f64> = rows.iter().map(|r| r.paper.p20 / 1e3).collect();
    let qo: Vec<f64> = rows
        .iter()
        .map(|r| r.p20.map_or(nan, |p| p / 1e3))
        .collect();
    fig.panel(
        2,
        0,
        "peak pressure at 20 cm (kPa) vs run",
        &[
            Curve::points(&run, qp, COLOURS[6], "PAPER"),
            Curve::points(&run, qo, COLOURS[0], "OURS"),
        ],
        false,
        true,
    );
    fig.save(path)
}

pub(super) fn plot_waveforms(
    results: &[VariantResult],
    line: &Ray,
    path: &std::path::Path,
) -> anyhow::Result<()> {
    let k20 = line
        .ranges
        .iter()
        .position(|r| (r - 0.20).abs() < 1e-9)
        .unwrap_or(0);
    let name = line.name(k20);
    let mut fig = Figure::new(&format!("sensor {name} (20 cm)"), 2, 1, 600, 400);
    let mut pc = Vec::new();
    let mut ac = Vec::new();
    let series: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = results
        .iter()
        .map(|r| {
            let s = r.sensor(&name);
            match s {
                Ok(s) => (
                    s.time.iter().map(|t| t * 1e3).collect(),
                    s.pressure.iter().map(|p| p / 1e3).collect(),
                    magnitudes(&s.acc),
                ),
                Err(_) => (vec![], vec![], vec![]),
            }
        })
        .collect();
    for (k, (r, (t, p, a))) in results.iter().zip(&series).enumerate() {
        pc.push(Curve::line(t, p.clone(), COLOURS[k % 8], &r.name));
        ac.push(Curve::line(t, a.clone(), COLOURS[k % 8], &r.name));
    }
    fig.panel(0, 0, "pressure (kPa) vs time (ms)", &pc, false, false);
    fig.panel(
        1,
        0,
        "|ACCELERATION| (M/S2) VS TIME (MS)",
        &ac,
        false,
        false,
    );
    fig.save(path)
}
