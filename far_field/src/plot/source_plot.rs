//! The source plot: moment and force time functions (top) and the
//! moment-rate and force-rate amplitude spectra (bottom, log-log), with the
//! source's valid frequency band shaded on the spectra.

use super::canvas::Canvas;
use super::decor::{heading, heading_height};
use super::panel::{panel_axes, Axes, Curve, Mark, COLOURS};
use crate::accumulator::SourceTimeFunction;
use crate::band::ValidBand;
use crate::processing::spectra;

/// Output size, pixels.
const SIZE: (u32, u32) = (1600, 1200);

/// The source plot of `stf` as PNG bytes, 1600 x 1200 pixels, with the
/// valid band of the source ([`ValidBand::of`]: where the point source
/// holds and the record resolves it) shaded on the spectra; no band is
/// shaded where it is empty.
pub fn source_png(stf: &SourceTimeFunction, title: &str) -> Vec<u8> {
    let band = ValidBand::of(stf);
    let band = (!band.is_empty()).then_some((band.low_hz, band.high_hz));
    source_png_with_band(stf, title, band)
}

/// The source plot with a given frequency band (Hz; `None`: none) shaded
/// on the spectra and named "valid band" in their legends.
pub fn source_png_with_band(
    stf: &SourceTimeFunction,
    title: &str,
    band: Option<(f64, f64)>,
) -> Vec<u8> {
    let (w, h) = SIZE;
    let mut cv = Canvas::new(w, h);
    heading(&mut cv, title);
    let top = heading_height(w) as i64;
    let (cw, ch) = (w as i64 / 2, (h as i64 - top) / 2);
    let t_ms: Vec<f64> = stf.time.iter().map(|t| t * 1e3).collect();
    let names = ["Mxx", "Myy", "Mzz", "Mxy", "Mxz", "Myz"];
    let mcurves: Vec<Curve> = (0..6)
        .map(|k| Curve {
            x: &t_ms,
            y: (0..stf.len()).map(|i| stf.moment6(i)[k]).collect(),
            colour: COLOURS[k],
            label: names[k],
            mark: Mark::Line,
        })
        .collect();
    let time_axes = |title, y_label| Axes {
        title,
        x_label: "Time (ms)",
        y_label,
        ..Axes::default()
    };
    let moment = time_axes("Moment tensor", "Moment (N m)");
    panel_axes(&mut cv, 0, top, cw, ch, &moment, &mcurves);
    let fnames = ["Fx", "Fy", "Fz"];
    let fcurves: Vec<Curve> = (0..3)
        .map(|k| Curve {
            x: &t_ms,
            y: stf.force.iter().map(|f| f[k]).collect(),
            colour: COLOURS[k],
            label: fnames[k],
            mark: Mark::Line,
        })
        .collect();
    let force = time_axes("Force", "Force (N)");
    panel_axes(&mut cv, cw, top, cw, ch, &force, &fcurves);
    let sp = spectra(stf);
    let spectrum_axes = |title, y_label| Axes {
        title,
        x_label: "Frequency (Hz)",
        y_label,
        log_x: true,
        log_y: true,
        band,
        shared_legend: false,
    };
    let sc = [Curve {
        x: &sp.frequency,
        y: sp.moment_rate_spectrum.clone(),
        colour: COLOURS[2],
        label: "scalar moment rate",
        mark: Mark::Line,
    }];
    let mrs = spectrum_axes("Moment-rate spectrum", "Amplitude (N m)");
    panel_axes(&mut cv, 0, top + ch, cw, ch, &mrs, &sc);
    let fc: Vec<Curve> = (0..3)
        .map(|k| Curve {
            x: &sp.frequency,
            y: sp.force_rate_spectrum.iter().map(|a| a[k]).collect(),
            colour: COLOURS[k],
            label: fnames[k],
            mark: Mark::Line,
        })
        .collect();
    let frs = spectrum_axes("Force-rate spectrum", "Amplitude (N)");
    panel_axes(&mut cv, cw, top + ch, cw, ch, &frs, &fc);
    cv.png()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linearity::LinearityReport;
    use crate::medium::Medium;

    #[test]
    fn the_source_plot_is_a_1600_by_1200_png() {
        let time: Vec<f64> = (0..=400).map(|i| i as f64 * 1e-4).collect();
        let f = |t: f64| (t / 2e-3).min(1.0);
        let stf = SourceTimeFunction {
            force: time.iter().map(|&t| [0.0, 0.0, -f(t)]).collect(),
            moment: time
                .iter()
                .map(|&t| [[f(t), 0.0, 0.0], [0.0, f(t), 0.0], [0.0, 0.0, 0.5 * f(t)]])
                .collect(),
            time,
            max_antisymmetry_ratio: 0.0,
            coupling_radius: 0.2,
            linearity: LinearityReport::default(),
            medium: Medium::from_bulk_shear(10e6, 10e6, 880.0).unwrap(),
            free_surface: true,
            surface_work: Vec::new(),
        };
        assert!(!ValidBand::of(&stf).is_empty());
        let png = source_png(&stf, "COSIM SOURCE, SURFACE 1, R = 0.200 M");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let be = |i: usize| u32::from_be_bytes(png[i..i + 4].try_into().unwrap());
        assert_eq!((be(16), be(20)), SIZE);
        // The shaded band makes a difference.
        assert_ne!(
            png,
            source_png_with_band(&stf, "COSIM SOURCE, SURFACE 1, R = 0.200 M", None)
        );
    }
}
