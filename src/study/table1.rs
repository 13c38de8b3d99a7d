//! `cosim study table1`: the paper's Table 1 (docs/physics.md section 4): eight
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

use super::layout::{Ray, DEFAULT_LINE_POLAR_DEG};
use super::line_measures::{line_arrivals, LineArrivals, Window};
use super::picks::Moveout;
use super::report::{provenance, write_json, write_whole, Check};
use super::table1_report::{
    checks, plot_moveout, plot_summary, plot_waveforms, report_md, table_md,
};
use super::variant::{run_all, Variant, VariantResult};
use super::CommonArgs;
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

/// The paper's Table 1 (reference: the paper, Table 1;
/// docs/physics.md section 4).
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
    /// The elastic move-out at the study's threshold over the range segments
    /// [`ELASTIC_SEGMENTS`] (from, to in m): a velocity that changes with
    /// range belongs to a pulse that changes shape, or speed, on its way out.
    pub elastic_by_segment: Vec<(f64, f64, Option<Moveout>)>,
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
    pub(super) fn plastic_ratio(&self) -> Option<f64> {
        velocity_ratio(self.plastic, self.paper.plastic.0)
    }
    pub(super) fn elastic_ratio(&self) -> Option<f64> {
        velocity_ratio(self.elastic, self.paper.elastic.0)
    }
    pub(super) fn p20_ratio(&self) -> Option<f64> {
        self.p20.map(|p| p / self.paper.p20)
    }
}

/// A move-out's velocity over the paper's value.
pub(super) fn velocity_ratio(m: Option<Moveout>, paper: f64) -> Option<f64> {
    m.map(|m| m.velocity / paper)
}

/// Thresholds of the elastic pick's sensitivity table (fractions of each
/// trace's peak |a|).
pub const SENSITIVITY_THRESHOLDS: [f64; 5] = [0.03, 0.1, 0.3, 0.5, 0.9];

/// Range segments of the elastic pick's table against range, m: the default
/// fit window (10-40 cm) in three parts of 11 sensors each.
pub const ELASTIC_SEGMENTS: [(f64, f64); 3] = [(0.1, 0.2), (0.2, 0.3), (0.3, 0.4)];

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
        let elastic_by_segment = ELASTIC_SEGMENTS
            .iter()
            .map(|&(from, to)| (from, to, la.elastic(Window { from, to })))
            .collect();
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
            elastic_by_segment,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fine_base_differs_from_the_base_only_in_its_mesh() {
        // `examples/paper_table1/fine.toml` says so in its header; the
        // Table 1 comparison between the two references rests on it.
        let base = super::super::parse_text(EMBEDDED);
        let mut fine =
            super::super::parse_text(include_str!("../../examples/paper_table1/fine.toml"));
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
