//! `cosim study table1`: the paper's Table 1 (PHYSICS.md section 4): eight
//! runs without gravity, K_el = G = 10 MPa, K_trans and m as listed.
//!
//! Measured the paper's way along a line of sensors every 1 cm
//! ([`super::layout`] says which line and why): the plastic wave velocity
//! from the time of peak pressure against range, the elastic wave velocity
//! from a threshold pick of the acceleration against range, each with its
//! fit's standard error ([`super::picks`]), and the peak pressure at 20 cm.
//!
//! Choices the paper leaves open, written down here:
//! - **P_el.** The paper does not state it for Table 1 (its Figure 2b uses
//!   1e4 Pa, the final model 1e3 Pa). Its peak pressures at 20 cm are
//!   0.85-5.15 kPa, and it measures a plastic wave there: with P_el = 1e4 Pa
//!   there would be none at 20 cm, so the default is the final model's
//!   1e3 Pa (`--p-el` runs the other; the report states which was used).
//! - **Range windows.** Plastic: 6-18 cm and only sensors whose peak
//!   pressure exceeds P_el (outside twice the transient crater's radius of a
//!   few cm, inside the range where a plastic wave exists). Elastic:
//!   10-40 cm. Both are options.
//! - **Threshold** of the elastic pick: 10 % of each trace's peak |a|.

use super::figures::Figure;
use super::layout::{Ray, DEFAULT_LINE_POLAR_DEG};
use super::line_measures::{line_arrivals, magnitudes, LineArrivals, Window};
use super::picks::Moveout;
use super::report::{provenance, sig, write_json, write_whole, Check};
use super::variant::{run_all, Variant, VariantResult};
use super::CommonArgs;
use far_field::plot::{Curve, COLOURS};
use near_field::compaction_wave::{compaction_wave, CompactionWave};
use serde::Serialize;
use std::fmt::Write as _;

/// The embedded base config.
pub const EMBEDDED: &str = include_str!("../../examples/paper_table1/cosim.toml");

/// Arguments of `cosim study table1`.
#[derive(clap::Args, Debug)]
pub struct Table1Args {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Elastic limit P_el of all runs, Pa (the paper does not state it for Table 1).
    #[arg(long, default_value_t = 1.0e3)]
    pub p_el: f64,
    /// Elastic pick: fraction of each trace's peak |acceleration|.
    #[arg(long, default_value_t = 0.1)]
    pub threshold: f64,
    /// Measuring line: polar angle from the downward vertical, degrees.
    #[arg(long, default_value_t = DEFAULT_LINE_POLAR_DEG)]
    pub line_polar_deg: f64,
    /// Plastic fit window, m (from,to).
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [0.06, 0.18])]
    pub plastic_window: Vec<f64>,
    /// Elastic fit window, m (from,to).
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [0.10, 0.40])]
    pub elastic_window: Vec<f64>,
    /// Only these runs (1-8, comma-separated); all when absent.
    #[arg(long, value_delimiter = ',')]
    pub runs: Vec<usize>,
}

/// A row of the paper's Table 1.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PaperRow {
    /// Run number.
    pub run: usize,
    /// Exponent m.
    pub m: f64,
    /// K_trans, Pa.
    pub k_trans: f64,
    /// Plastic wave velocity, m/s, and its uncertainty.
    pub plastic: (f64, f64),
    /// Elastic wave velocity, m/s, and its uncertainty.
    pub elastic: (f64, f64),
    /// Peak pressure at 20 cm, Pa.
    pub p20: f64,
}

/// The paper's Table 1 (reference: the paper in `shared/paper`, Table 1;
/// PHYSICS.md section 4).
pub const PAPER: [PaperRow; 8] = [
    PaperRow {
        run: 1,
        m: 5.0,
        k_trans: 7.9e6,
        plastic: (94.0, 1.0),
        elastic: (135.0, 1.0),
        p20: 5.15e3,
    },
    PaperRow {
        run: 2,
        m: 5.0,
        k_trans: 4.9e6,
        plastic: (78.0, 1.0),
        elastic: (133.0, 1.0),
        p20: 2.54e3,
    },
    PaperRow {
        run: 3,
        m: 5.0,
        k_trans: 2.8e6,
        plastic: (61.0, 1.0),
        elastic: (134.0, 2.0),
        p20: 1.57e3,
    },
    PaperRow {
        run: 4,
        m: 5.0,
        k_trans: 0.9e6,
        plastic: (42.0, 1.0),
        elastic: (138.0, 2.0),
        p20: 0.85e3,
    },
    PaperRow {
        run: 5,
        m: 6.0,
        k_trans: 1.5e6,
        plastic: (51.0, 1.0),
        elastic: (133.0, 2.0),
        p20: 1.01e3,
    },
    PaperRow {
        run: 6,
        m: 5.0,
        k_trans: 1.5e6,
        plastic: (47.0, 1.0),
        elastic: (134.0, 2.0),
        p20: 1.01e3,
    },
    PaperRow {
        run: 7,
        m: 4.0,
        k_trans: 1.5e6,
        plastic: (45.0, 1.0),
        elastic: (135.0, 1.0),
        p20: 0.97e3,
    },
    PaperRow {
        run: 8,
        m: 3.0,
        k_trans: 1.5e6,
        plastic: (39.0, 1.0),
        elastic: (136.0, 1.0),
        p20: 0.87e3,
    },
];

/// Our measurement of one run.
#[derive(Clone, Debug, Serialize)]
pub struct Table1Row {
    /// The paper's row.
    pub paper: PaperRow,
    /// sqrt(K_trans / rho), m/s.
    pub sqrt_ktrans_rho: f64,
    /// Plastic move-out on the measuring line.
    pub plastic: Option<Moveout>,
    /// Elastic move-out on the measuring line.
    pub elastic: Option<Moveout>,
    /// Peak pressure at 20 cm on the measuring line, Pa.
    pub p20: Option<f64>,
    /// The same three on the axis (apex edge), for comparison.
    pub axis_plastic: Option<Moveout>,
    /// Elastic move-out on the axis.
    pub axis_elastic: Option<Moveout>,
    /// Peak pressure at 20 cm on the axis, Pa.
    pub axis_p20: Option<f64>,
    /// Largest distance from the impact point of an element whose peak
    /// pressure exceeded 1 MPa, m (the paper: only a few elements within 5 cm).
    pub megapascal_extent: f64,
    /// The elastic move-out on the measuring line picked at other fractions
    /// of each trace's peak |a| ([`SENSITIVITY_THRESHOLDS`]): a velocity that
    /// changes with the threshold belongs to a front that changes shape as
    /// it travels.
    pub elastic_by_threshold: Vec<(f64, Option<Moveout>)>,
    /// The plane compaction wave at the median peak pressure of the
    /// plastic fit's sensors ([`near_field::compaction_wave`]): the speeds the plastic
    /// move-out should approach without and with the shear strength.
    pub compaction_wave: Option<CompactionWave>,
    /// Arrivals on the measuring line.
    pub line: LineArrivals,
    /// Wall time of the run, s.
    pub wall_s: f64,
}

impl Table1Row {
    fn plastic_ratio(&self) -> Option<f64> {
        velocity_ratio(self.plastic, self.paper.plastic.0)
    }
    fn elastic_ratio(&self) -> Option<f64> {
        velocity_ratio(self.elastic, self.paper.elastic.0)
    }
    fn p20_ratio(&self) -> Option<f64> {
        self.p20.map(|p| p / self.paper.p20)
    }
}

/// A move-out's velocity over the paper's value.
fn velocity_ratio(m: Option<Moveout>, paper: f64) -> Option<f64> {
    m.map(|m| m.velocity / paper)
}

/// Thresholds of the elastic pick's sensitivity table (fractions of each
/// trace's peak |a|).
pub const SENSITIVITY_THRESHOLDS: [f64; 5] = [0.03, 0.1, 0.3, 0.5, 0.9];

/// The measuring line and the axis of a config.
pub fn lines(angle_deg: f64, polar_deg: f64) -> (Ray, Ray) {
    (
        Ray::from_impact("L", polar_deg, angle_deg, 0.02, 0.40, 0.01),
        Ray::from_impact("Z", 0.0, angle_deg, 0.02, 0.40, 0.01),
    )
}

/// Largest centroid distance of an element whose peak pressure exceeded `p`.
pub fn extent_above(r: &VariantResult, p: f64) -> f64 {
    r.peak
        .pressure
        .iter()
        .zip(&r.peak.distance)
        .filter(|(q, _)| **q > p)
        .fold(0.0, |m, (_, d)| m.max(*d))
}

fn opt(v: Option<f64>, d: usize) -> String {
    v.map(|x| sig(x, d)).unwrap_or_else(|| "-".into())
}

fn mo(m: Option<Moveout>) -> String {
    m.map(|m| format!("{} +- {}", sig(m.velocity, 3), sig(m.sigma, 2)))
        .unwrap_or_else(|| "none".into())
}

/// Run the study.
pub fn run(a: Table1Args) -> anyhow::Result<()> {
    super::create_out(&a.common)?;
    let (base, mut cfg0) = super::parametric_base(&a.common)?;
    cfg0.target.p_el = a.p_el;
    let (line, axis) = lines(cfg0.mesh.angle_deg, a.line_polar_deg);
    cfg0.sensors = line.sensors();
    cfg0.sensors.extend(axis.sensors());
    let chosen: Vec<PaperRow> = PAPER
        .iter()
        .filter(|p| a.runs.is_empty() || a.runs.contains(&p.run))
        .copied()
        .collect();
    anyhow::ensure!(
        !chosen.is_empty(),
        "--runs {:?}: Table 1 has runs 1 to 8",
        a.runs
    );
    let variants: Vec<Variant> = chosen
        .iter()
        .map(|p| {
            let mut c = cfg0.clone();
            c.target.k_trans = p.k_trans;
            c.target.m = p.m;
            Variant {
                name: format!("run{}", p.run),
                label: format!("K_trans {} MPa, m {}", p.k_trans / 1e6, p.m),
                config: c,
            }
        })
        .collect();
    let results = run_all(&base, &variants, &a.common, "table1")?;
    let pw = Window {
        from: a.plastic_window[0],
        to: a.plastic_window[1],
    };
    let ew = Window {
        from: a.elastic_window[0],
        to: a.elastic_window[1],
    };
    let mut rows = Vec::new();
    for (p, r) in chosen.iter().zip(&results) {
        let la = line_arrivals(r, &line, a.threshold)?;
        let za = line_arrivals(r, &axis, a.threshold)?;
        let mut elastic_by_threshold = Vec::new();
        for th in SENSITIVITY_THRESHOLDS {
            elastic_by_threshold.push((th, line_arrivals(r, &line, th)?.elastic(ew)));
        }
        let mut fit_peaks: Vec<f64> = la
            .plastic_sensors(pw, a.p_el)
            .map(|i| la.peak_pressure[i])
            .collect();
        fit_peaks.sort_by(f64::total_cmp);
        let wave = fit_peaks
            .get(fit_peaks.len() / 2)
            .and_then(|&p| compaction_wave(&r.config.target, p));
        rows.push(Table1Row {
            paper: *p,
            sqrt_ktrans_rho: (p.k_trans / cfg0.target.density).sqrt(),
            plastic: la.plastic(pw, a.p_el),
            elastic: la.elastic(ew),
            p20: la.peak_pressure_at(0.20),
            axis_plastic: za.plastic(pw, a.p_el),
            axis_elastic: za.elastic(ew),
            axis_p20: za.peak_pressure_at(0.20),
            megapascal_extent: extent_above(r, 1.0e6),
            elastic_by_threshold,
            compaction_wave: wave,
            line: la,
            wall_s: r.stats.wall_s,
        });
    }
    let out = &a.common.out;
    let checks = checks(&rows);
    // CSV
    let mut csv = String::from("run,m,k_trans_mpa,sqrt_ktrans_rho,paper_plastic,plastic,plastic_sigma,plastic_ratio,paper_elastic,elastic,elastic_sigma,elastic_ratio,paper_p20_kpa,p20_kpa,p20_ratio,axis_plastic,axis_elastic,axis_p20_kpa\n");
    for r in &rows {
        let f = |v: Option<f64>| v.map(|x| format!("{x:.6}")).unwrap_or_default();
        let _ = writeln!(
            csv,
            "{},{},{},{:.3},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.paper.run,
            r.paper.m,
            r.paper.k_trans / 1e6,
            r.sqrt_ktrans_rho,
            r.paper.plastic.0,
            f(r.plastic.map(|m| m.velocity)),
            f(r.plastic.map(|m| m.sigma)),
            f(r.plastic_ratio()),
            r.paper.elastic.0,
            f(r.elastic.map(|m| m.velocity)),
            f(r.elastic.map(|m| m.sigma)),
            f(r.elastic_ratio()),
            r.paper.p20 / 1e3,
            f(r.p20.map(|p| p / 1e3)),
            f(r.p20_ratio()),
            f(r.axis_plastic.map(|m| m.velocity)),
            f(r.axis_elastic.map(|m| m.velocity)),
            f(r.axis_p20.map(|p| p / 1e3)),
        );
    }
    write_whole(&out.join("table1.csv"), csv.as_bytes())?;
    // Markdown table
    let table = table_md(&rows);
    write_whole(&out.join("table1.md"), table.as_bytes())?;
    // JSON
    #[derive(Serialize)]
    struct Settings {
        p_el: f64,
        threshold: f64,
        line: Ray,
        axis: Ray,
        plastic_window: Window,
        elastic_window: Window,
        n_elements: usize,
        end_s: f64,
    }
    #[derive(Serialize)]
    struct Doc<'a> {
        provenance: super::report::Provenance,
        settings: Settings,
        rows: &'a [Table1Row],
        checks: &'a [Check],
    }
    let doc = Doc {
        provenance: provenance("table1", &base, a.common.quick),
        settings: Settings {
            p_el: a.p_el,
            threshold: a.threshold,
            line: line.clone(),
            axis: axis.clone(),
            plastic_window: pw,
            elastic_window: ew,
            n_elements: results.first().map(|r| r.stats.n_elements).unwrap_or(0),
            end_s: cfg0.time.end,
        },
        rows: &rows,
        checks: &checks,
    };
    write_json(&out.join("table1.json"), &doc)?;
    plot_moveout(&rows, pw, ew, &out.join("table1_moveout.png"))?;
    plot_summary(&rows, &out.join("table1_summary.png"))?;
    plot_waveforms(&results, &line, &out.join("table1_waveforms.png"))?;
    let report = report_md(&a, &rows, &checks, &results, cfg0.time.end);
    write_whole(&out.join("report.md"), report.as_bytes())?;
    eprintln!("{table}");
    eprintln!("wrote {}", out.join("report.md").display());
    Ok(())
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

/// The elastic velocity picked at several thresholds, per run.
fn sensitivity_md(rows: &[Table1Row]) -> String {
    let mut s = String::from("\n## The elastic pick against its threshold\n\nThe paper does not give its threshold. A pulse that kept its shape would give the same move-out at every threshold; here it does not. A low threshold keys on the foot of the front, which the mesh spreads ahead of the wave as it travels (the dispersion of elements no smaller than the pulse), so it moves out faster than any wave of the medium; a high one keys on the crest, which lags as the pulse broadens. Where the compaction wave's accelerations exceed the precursor's many times (a soft crush curve, near the source), a threshold above the precursor's share of the trace's peak keys on the compaction wave there and on the precursor further out, and a fit over both mixes the two waves: its move-out can then be faster than either. The spread between the columns measures how far the front is from resolved, or from separated.\n\n| run |");
    let ths: Vec<f64> = rows
        .first()
        .map(|r| r.elastic_by_threshold.iter().map(|t| t.0).collect())
        .unwrap_or_default();
    for t in &ths {
        let _ = write!(s, " {} % m/s |", sig(100.0 * t, 2));
    }
    s += "\n|---|";
    for _ in &ths {
        s += "---|";
    }
    s += "\n";
    for r in rows {
        let _ = write!(s, "| {} |", r.paper.run);
        for (_, m) in &r.elastic_by_threshold {
            let _ = write!(s, " {} |", mo(*m));
        }
        s += "\n";
    }
    s
}

fn report_md(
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
    s += &compaction_md(
        rows,
        results.first().is_some_and(|r| {
            r.config.target.crush_shear == near_field::config::CrushShear::Relaxed
        }),
    );
    s += &super::report::report_tail(results, checks, "- `table1_moveout.png`: arrival times against range for each run (red: peak pressure, blue: acceleration pick; dashed: the fits).\n- `table1_summary.png`: velocities and peak pressures, ours against the paper's.\n- `table1_waveforms.png`: pressure and |a| at 20 cm on the measuring line.\n");
    s
}

fn plot_moveout(
    rows: &[Table1Row],
    pw: Window,
    ew: Window,
    path: &std::path::Path,
) -> anyhow::Result<()> {
    let cols = rows.len().clamp(1, 4);
    let nrows = rows.len().div_ceil(cols);
    let mut fig = Figure::new("ARRIVAL TIME (MS) VS RANGE (M)", cols, nrows, 400, 300);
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
            Curve::points(&la.range, tp, COLOURS[0], "PEAK P"),
            Curve::points(&la.range, ta, COLOURS[2], "ACC PICK"),
            Curve::dashed(&px, py, COLOURS[0], "PLASTIC FIT"),
            Curve::dashed(&ex, ey, COLOURS[2], "ELASTIC FIT"),
        ];
        let title = format!(
            "RUN {} KT {} M {}",
            r.paper.run,
            r.paper.k_trans / 1e6,
            r.paper.m
        );
        fig.panel(k % cols, k / cols, &title, &curves, false, false);
    }
    fig.save(path)
}

fn plot_summary(rows: &[Table1Row], path: &std::path::Path) -> anyhow::Result<()> {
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
        "PLASTIC V (M/S) VS RUN",
        &[
            Curve::points(&run, pp, COLOURS[6], "PAPER"),
            Curve::points(&run, po, COLOURS[0], "OURS"),
            Curve::points(&run, sq, COLOURS[3], "SQRT(KT/RHO)"),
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
        "ELASTIC V (M/S) VS RUN",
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
        "PEAK P AT 20 CM (KPA) VS RUN",
        &[
            Curve::points(&run, qp, COLOURS[6], "PAPER"),
            Curve::points(&run, qo, COLOURS[0], "OURS"),
        ],
        false,
        true,
    );
    fig.save(path)
}

fn plot_waveforms(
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
    let mut fig = Figure::new(&format!("SENSOR {name} (20 CM)"), 2, 1, 600, 400);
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
    fig.panel(0, 0, "PRESSURE (KPA) VS TIME (MS)", &pc, false, false);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fine_base_differs_from_the_base_only_in_its_mesh() {
        // `examples/paper_table1/fine.toml` says so in its header; the
        // Table 1 comparison between the two references rests on it.
        let parse = |t: &str| {
            crate::config_file::parse(t, "test", std::path::Path::new("."))
                .unwrap()
                .config
        };
        let base = parse(EMBEDDED);
        let mut fine = parse(include_str!("../../examples/paper_table1/fine.toml"));
        // Its fine zone covers the sensor lines (to 40 cm) and the elements
        // that hold the last sensors.
        let (line, _) = lines(fine.mesh.angle_deg, DEFAULT_LINE_POLAR_DEG);
        let last = line.ranges.last().copied().unwrap();
        assert!(fine.mesh.fine_radius >= last + 2.0 * fine.mesh.h_max);
        assert!(fine.mesh.h_max < base.mesh.h_max);
        fine.mesh = base.mesh.clone();
        assert_eq!(fine, base);
    }
}
