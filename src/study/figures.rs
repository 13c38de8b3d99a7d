//! Study figures: a grid of panels in one PNG, titled, written whole.
//!
//! Drawn by `far_field::plot` (plotters with an embedded font, see there):
//! 1600 pixels wide whatever the cells, which are scaled to that width
//! keeping their shape; a legend that every panel shares is drawn once.
//! Titles name the axes as `Y (UNIT) VS X (UNIT)`: a panel's title labels
//! its axes, and a panel whose title does not takes the figure's.

use far_field::plot::{Axes, Curve};
use std::path::Path;

/// A grid of panels.
pub struct Figure {
    inner: far_field::plot::Figure,
    /// The axis labels of the figure's title (y, x), if it names them.
    axes: Option<(String, String)>,
}

impl Figure {
    /// A figure of `cols` x `rows` panels shaped `cell_w` x `cell_h`.
    pub fn new(title: &str, cols: usize, rows: usize, cell_w: i64, cell_h: i64) -> Figure {
        let a = Axes::from_title(title, false, false);
        Figure {
            inner: far_field::plot::Figure::new(title, cols, rows, cell_w as f64, cell_h as f64),
            axes: (!a.x_label.is_empty()).then(|| (a.y_label.to_string(), a.x_label.to_string())),
        }
    }

    /// Add a panel in cell (`col`, `row`).
    pub fn panel(
        &mut self,
        col: usize,
        row: usize,
        title: &str,
        curves: &[Curve],
        logx: bool,
        logy: bool,
    ) {
        let mut ax = Axes::from_title(title, logx, logy);
        if let (true, Some((y, x))) = (ax.x_label.is_empty(), &self.axes) {
            (ax.y_label, ax.x_label) = (y, x);
        }
        self.inner.panel(col, row, &ax, curves);
    }

    /// Draw the figure and write the PNG whole.
    pub fn save(&self, path: &Path) -> anyhow::Result<()> {
        super::report::write_whole(path, &self.inner.png())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use far_field::plot::{source_png, COLOURS};

    /// Sample figures for a visual check, written to `$COSIM_PLOT_OUT`:
    /// a study-style grid (linear waveforms, a log-log decay with dashed
    /// levels, markers on a log axis), a grid like the diagnosis's, one
    /// like Table 1's moveout, and, where `runs/default/run.h5` holds a
    /// source, its source plot.
    /// `COSIM_PLOT_OUT=/tmp/plots cargo test -p cosim --lib sample_figures -- --ignored`
    #[test]
    #[ignore = "writes sample PNGs for a visual check"]
    fn sample_figures() {
        let out = std::path::PathBuf::from(std::env::var("COSIM_PLOT_OUT").unwrap());
        std::fs::create_dir_all(&out).unwrap();
        let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.05).collect();
        let wave = |f: f64, d: f64| -> Vec<f64> {
            t.iter()
                .map(|&t| (-(t - d).powi(2) / 4.0).exp() * (f * t).sin() * 3.2e-3)
                .collect()
        };
        let r: Vec<f64> = (1..40).map(|i| 0.02 * i as f64).collect();
        let decay = |a: f64, n: f64| -> Vec<f64> { r.iter().map(|x| a * x.powf(-n)).collect() };
        let x: Vec<f64> = (1..=8).map(|i| i as f64).collect();
        let chi = |s: f64| -> Vec<f64> { x.iter().map(|i| s * (1.0 + i * i)).collect() };
        let mut fig = Figure::new("WITH (RED) AND WITHOUT (BLUE) GRAVITY", 2, 2, 600, 340);
        fig.panel(
            0,
            0,
            "V21 VERTICAL VELOCITY (M/S) VS MS",
            &[
                Curve::line(&t, wave(2.0, 6.0), COLOURS[0], "GRAVITY"),
                Curve::line(&t, wave(2.2, 7.0), COLOURS[2], "NO GRAVITY"),
            ],
            false,
            false,
        );
        fig.panel(
            1,
            0,
            "BIN MEDIANS; DASHED: P_EL",
            &[
                Curve::line(&r, decay(2e3, 1.6), COLOURS[0], "P_EL 1E5"),
                Curve::dashed(&r, vec![1e5; r.len()], COLOURS[0], ""),
                Curve::line(&r, decay(5e2, 2.1), COLOURS[1], "P_EL 1E4"),
                Curve::dashed(&r, vec![1e4; r.len()], COLOURS[1], ""),
            ],
            true,
            true,
        );
        fig.panel(
            0,
            1,
            "chi2/n by station: S1 S2 S3 S4 S5 S6 S7 S8",
            &[
                Curve::points(&x, chi(0.5), COLOURS[1], "before"),
                Curve::points(&x, chi(0.05), COLOURS[2], "after"),
                Curve::dashed(&x, vec![1.0; x.len()], COLOURS[6], "noise"),
            ],
            false,
            true,
        );
        fig.panel(
            1,
            1,
            "PRESSURE (KPA) VS TIME (MS)",
            &[
                Curve::line(&t, wave(1.0, 5.0), COLOURS[0], "RUN 1"),
                Curve::line(&t, wave(1.3, 6.0), COLOURS[1], "RUN 2"),
                Curve::dashed(&t, wave(1.6, 7.0), COLOURS[2], "RUN 3"),
            ],
            false,
            false,
        );
        fig.save(&out.join("study_figure.png")).unwrap();
        moveout_like()
            .save(&out.join("moveout_figure.png"))
            .unwrap();
        diagnosis_like(&t, &wave)
            .save(&out.join("diagnosis_figure.png"))
            .unwrap();
        let run = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("runs/default/run.h5");
        if let Ok((stf, _)) = crate::source_file::read_source(&run) {
            let png = source_png(&stf, "COSIM SOURCE, SURFACE 2, R = 0.300 M, VALID 0-46 HZ");
            std::fs::write(out.join("source.png"), png).unwrap();
        }
    }

    /// The diagnosis's waveform grid and ranking plot, as
    /// `diagnose::report` draws them (3 x 2 cells of 420 x 260, lower-case
    /// titles, and one wide panel with a long title) in one figure.
    fn diagnosis_like(t: &[f64], wave: &dyn Fn(f64, f64) -> Vec<f64>) -> Figure {
        let mut fig = Figure::new(
            "data (red), model as given (green), after the diagnosis (blue)",
            3,
            2,
            420,
            260,
        );
        for i in 0..5 {
            let d = 5.0 + i as f64;
            let curves = [
                Curve::line(t, wave(2.0, d), COLOURS[0], "data"),
                Curve::line(t, wave(1.8, d + 0.4), COLOURS[1], "before"),
                Curve::dashed(t, wave(2.0, d + 0.1), COLOURS[2], "after"),
            ];
            let title = format!("XB.S0{i}.00.HH{} (m/s), ms", ["Z", "N", "E"][i % 3]);
            fig.panel(i % 3, i / 3, &title, &curves, false, false);
        }
        let x: Vec<f64> = (1..=9).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|i| 40.0 / (1.0 + i)).collect();
        let curves = [
            Curve::points(&x, y.clone(), COLOURS[0], "round 1"),
            Curve::dashed(&x, vec![30.0; 9], COLOURS[0], "round 1 start"),
            Curve::points(
                &x,
                y.iter().map(|v| v / 3.0).collect(),
                COLOURS[1],
                "round 2",
            ),
            Curve::dashed(&x, vec![8.0; 9], COLOURS[1], "round 2 start"),
            Curve::dashed(&x, vec![1.0; 9], COLOURS[6], "noise"),
        ];
        let names = "source_scale | attenuation_q | site_amplification | station_delay \
            | velocity_scale | density | layer_depth | radiation | noise_floor";
        fig.panel(2, 1, names, &curves, false, true);
        fig
    }

    /// Table 1's moveout grid: 4 x 2 cells of 400 x 300, markers and
    /// dashed fits.
    fn moveout_like() -> Figure {
        let mut fig = Figure::new("ARRIVAL TIME (MS) VS RANGE (M)", 4, 2, 400, 300);
        let range: Vec<f64> = (1..=12).map(|i| 0.05 * i as f64).collect();
        for k in 0..8 {
            let v = 60.0 + 10.0 * k as f64;
            let tp: Vec<f64> = range.iter().map(|r| 0.3 + r / v * 1e3).collect();
            let ta: Vec<f64> = range.iter().map(|r| 0.1 + r / (1.5 * v) * 1e3).collect();
            let (px, py) = (
                vec![0.05, 0.3],
                vec![0.3 + 0.05 / v * 1e3, 0.3 + 0.3 / v * 1e3],
            );
            let (ex, ey) = (
                vec![0.3, 0.6],
                vec![0.1 + 0.3 / v * 666.7, 0.1 + 0.6 / v * 666.7],
            );
            let curves = [
                Curve::points(&range, tp, COLOURS[0], "PEAK P"),
                Curve::points(&range, ta, COLOURS[2], "ACC PICK"),
                Curve::dashed(&px, py, COLOURS[0], "PLASTIC FIT"),
                Curve::dashed(&ex, ey, COLOURS[2], "ELASTIC FIT"),
            ];
            let title = format!("RUN {} KT {} M {}", k + 1, 2.0 + k as f64, 0.5);
            fig.panel(k % 4, k / 4, &title, &curves, false, false);
        }
        fig
    }
}
