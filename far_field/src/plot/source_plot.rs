//! The source plot: force and moment time functions and their rate spectra.

use super::canvas::Canvas;
use super::panel::{panel, Curve, Mark, COLOURS};
use crate::accumulator::SourceTimeFunction;
use crate::processing::spectra;

/// A 1200 x 900 PNG of the moment and force time functions (top) and the
/// moment-rate and force-rate amplitude spectra (bottom, log-log).
pub fn source_png(stf: &SourceTimeFunction, title: &str) -> Vec<u8> {
    let (w, h) = (1200i64, 900i64);
    let mut cv = Canvas::new(w as u32, h as u32);
    cv.text(10, 6, title, 2, [0, 0, 0]);
    let t_ms: Vec<f64> = stf.time.iter().map(|t| t * 1e3).collect();
    let names = ["MXX", "MYY", "MZZ", "MXY", "MXZ", "MYZ"];
    let mcurves: Vec<Curve> = (0..6)
        .map(|k| Curve {
            x: &t_ms,
            y: (0..stf.len()).map(|i| stf.moment6(i)[k]).collect(),
            colour: COLOURS[k],
            label: names[k],
            mark: Mark::Line,
        })
        .collect();
    panel(
        &mut cv,
        0,
        30,
        w / 2,
        h / 2 - 30,
        "MOMENT (N M) VS TIME (MS)",
        &mcurves,
        false,
        false,
    );
    let fnames = ["FX", "FY", "FZ"];
    let fcurves: Vec<Curve> = (0..3)
        .map(|k| Curve {
            x: &t_ms,
            y: stf.force.iter().map(|f| f[k]).collect(),
            colour: COLOURS[k],
            label: fnames[k],
            mark: Mark::Line,
        })
        .collect();
    panel(
        &mut cv,
        w / 2,
        30,
        w / 2,
        h / 2 - 30,
        "FORCE (N) VS TIME (MS)",
        &fcurves,
        false,
        false,
    );
    let sp = spectra(stf);
    let sc = [Curve {
        x: &sp.frequency,
        y: sp.moment_rate_spectrum.clone(),
        colour: COLOURS[2],
        label: "SCALAR MOMENT RATE",
        mark: Mark::Line,
    }];
    panel(
        &mut cv,
        0,
        h / 2,
        w / 2,
        h / 2,
        "MOMENT-RATE SPECTRUM (N M) VS HZ",
        &sc,
        true,
        true,
    );
    let fc: Vec<Curve> = (0..3)
        .map(|k| Curve {
            x: &sp.frequency,
            y: sp.force_rate_spectrum.iter().map(|a| a[k]).collect(),
            colour: COLOURS[k],
            label: fnames[k],
            mark: Mark::Line,
        })
        .collect();
    panel(
        &mut cv,
        w / 2,
        h / 2,
        w / 2,
        h / 2,
        "FORCE-RATE SPECTRUM (N) VS HZ",
        &fc,
        true,
        true,
    );
    cv.png()
}
