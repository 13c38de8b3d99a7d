//! One plot panel: a framed plot area with major and minor ticks, tick
//! labels and light grid lines at the major ticks, axis labels, a title and
//! a legend under the axes (so that it never hides data); curves drawn as
//! lines, dashed lines or markers; linear or logarithmic axes; optionally a
//! shaded band of x (the valid frequency band of a source spectrum).
//!
//! Sizes scale with the canvas's width (`layout::Style::for_width`): on a
//! figure 1600 pixels wide, tick labels are set at 24 and axis labels and
//! titles at 26 pixels, about 6 and 6.7 pt when the figure is printed 17 cm
//! wide.

use super::axis::{coord, span, Axis};
use super::canvas::{Align, Canvas, Rgb};
use super::decor::{draw_label, every, label_width, unit_label, Legend, Swatch};
use super::layout::{clip, dashes, fit, fit_lines, Style, AXIS, BAND, BAND_EDGE, GRID, INK, ZERO};

pub use super::axis::{tick_label, ticks};

/// Line colours, in order of use: red, green, blue, orange, purple, teal,
/// grey, pink (the hues callers name in their titles; Tableau 10 shades).
pub const COLOURS: [Rgb; 8] = [
    [214, 39, 40],
    [44, 160, 44],
    [31, 119, 180],
    [255, 127, 14],
    [148, 103, 189],
    [23, 190, 207],
    [127, 127, 127],
    [227, 119, 194],
];

/// Legend text of a shaded band.
pub const BAND_LABEL: &str = "valid band";

/// How a curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// Joined by straight lines.
    Line,
    /// A filled disk at each point.
    Points,
    /// A dashed line.
    Dashed,
}

/// One curve of a panel.
#[derive(Clone, Debug)]
pub struct Curve<'a> {
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates.
    pub y: Vec<f64>,
    /// Colour.
    pub colour: Rgb,
    /// Legend label (none when empty).
    pub label: &'a str,
    /// Line, markers or dashes.
    pub mark: Mark,
}

impl<'a> Curve<'a> {
    /// A solid line.
    pub fn line(x: &'a [f64], y: Vec<f64>, colour: Rgb, label: &'a str) -> Self {
        Curve {
            x,
            y,
            colour,
            label,
            mark: Mark::Line,
        }
    }
    /// Markers only.
    pub fn points(x: &'a [f64], y: Vec<f64>, colour: Rgb, label: &'a str) -> Self {
        Curve {
            x,
            y,
            colour,
            label,
            mark: Mark::Points,
        }
    }
    /// A dashed line.
    pub fn dashed(x: &'a [f64], y: Vec<f64>, colour: Rgb, label: &'a str) -> Self {
        Curve {
            x,
            y,
            colour,
            label,
            mark: Mark::Dashed,
        }
    }
}

/// What a panel shows besides its curves.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Axes<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Label under the x axis (with its unit).
    pub x_label: &'a str,
    /// Label beside the y axis (with its unit).
    pub y_label: &'a str,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// A range of x shaded behind the curves and named [`BAND_LABEL`] in
    /// the legend (an end that is not finite, or not positive on a log
    /// axis, is the axis's end).
    pub band: Option<(f64, f64)>,
    /// The curves' legend is drawn once for a whole figure, not under this
    /// panel.
    pub shared_legend: bool,
}

impl<'a> Axes<'a> {
    /// The axes of a title written `Y (UNIT) VS X (UNIT)`, the form the
    /// study figures use: the part before ` VS ` labels the y axis, the
    /// part after it the x axis. Other titles give no axis labels.
    pub fn from_title(title: &'a str, log_x: bool, log_y: bool) -> Self {
        let split = [" VS ", " vs "]
            .iter()
            .find_map(|s| title.split_once(s))
            .map(|(y, x)| (y.trim(), x.trim()));
        let (y_label, x_label) = split.unwrap_or(("", ""));
        Axes {
            title,
            x_label,
            y_label,
            log_x,
            log_y,
            band: None,
            shared_legend: false,
        }
    }
}

/// Draw a panel of `w` x `h` pixels at (`x0`, `y0`) with the given curves;
/// axis labels from a `Y VS X` title ([`Axes::from_title`]).
pub fn panel(
    cv: &mut Canvas,
    x0: i64,
    y0: i64,
    w: i64,
    h: i64,
    title: &str,
    curves: &[Curve],
    logx: bool,
    logy: bool,
) {
    panel_axes(
        cv,
        x0,
        y0,
        w,
        h,
        &Axes::from_title(title, logx, logy),
        curves,
    );
}

/// The legend entries of `curves`: those with a label, in order.
pub fn legend_entries<'a>(curves: &[Curve<'a>]) -> Vec<(Swatch, &'a str)> {
    curves
        .iter()
        .filter(|c| !c.label.is_empty())
        .map(|c| {
            let swatch = match c.mark {
                Mark::Line => Swatch::Line(c.colour),
                Mark::Dashed => Swatch::Dashed(c.colour),
                Mark::Points => Swatch::Points(c.colour),
            };
            (swatch, c.label)
        })
        .collect()
}

/// The first of every `k` labels to keep: one whose value is a multiple of
/// `k` steps where there is one (0, 2, 4 rather than 1, 3, 5).
fn phase(major: &[f64], k: usize) -> usize {
    if k < 2 || major.len() < 2 {
        return 0;
    }
    let step = (major[1] - major[0]) * k as f64;
    (0..k.min(major.len()))
        .find(|&o| {
            let q = major[o] / step;
            (q - q.round()).abs() < 1e-6
        })
        .unwrap_or(0)
}

/// The data of a curve in axis coordinates, a point where both are defined.
fn coords(c: &Curve, log_x: bool, log_y: bool) -> Vec<Option<(f64, f64)>> {
    c.x.iter()
        .zip(&c.y)
        .map(|(a, b)| Some((coord(*a, log_x)?, coord(*b, log_y)?)))
        .collect()
}

/// Axis ranges of the data: the data's extent, 5 % wider in y (and 4 % in
/// x where there are markers); a log y axis spans at most six decades
/// below the largest value.
fn ranges(curves: &[Curve], ax: &Axes) -> (Axis, Axis) {
    let inf = f64::INFINITY;
    let (mut x0, mut x1, mut y0, mut y1) = (inf, -inf, inf, -inf);
    for c in curves {
        for (u, v) in coords(c, ax.log_x, ax.log_y).into_iter().flatten() {
            (x0, x1, y0, y1) = (x0.min(u), x1.max(u), y0.min(v), y1.max(v));
        }
    }
    if ax.log_y && y1.is_finite() {
        y0 = y0.max(y1 - 6.0);
    }
    let markers = curves.iter().any(|c| c.mark == Mark::Points);
    let (x0, x1) = span(x0, x1, ax.log_x, if markers { 0.04 } else { 0.0 });
    let (y0, y1) = span(y0, y1, ax.log_y, 0.05);
    (Axis::new(x0, x1, ax.log_x), Axis::new(y0, y1, ax.log_y))
}

/// The plot area of a panel, pixels, and its axes.
struct Plot {
    l: f64,
    t: f64,
    r: f64,
    b: f64,
    xa: Axis,
    ya: Axis,
}

impl Plot {
    fn x(&self, u: f64) -> f64 {
        self.l + self.xa.frac(u) * (self.r - self.l)
    }
    fn y(&self, v: f64) -> f64 {
        self.b - self.ya.frac(v) * (self.b - self.t)
    }
}

/// The band in x-axis coordinates, cut to the axis; `None` if nothing of
/// it is on the axis.
fn band_on(xa: &Axis, band: Option<(f64, f64)>) -> Option<(f64, f64)> {
    let (a, b) = band?;
    let lo = xa.coord(a).unwrap_or(f64::NEG_INFINITY).max(xa.lo);
    let hi = match b.is_finite() {
        true => xa.coord(b).unwrap_or(f64::NEG_INFINITY),
        false => f64::INFINITY,
    };
    let hi = hi.min(xa.hi);
    (hi > lo).then_some((lo, hi))
}

/// Band, grid lines and the zero line, behind the curves.
fn background(cv: &mut Canvas, p: &Plot, band: Option<(f64, f64)>, st: &Style) {
    let (l, t, r, b) = (p.l, p.t, p.r, p.b);
    if let Some((lo, hi)) = band {
        cv.rect(p.x(lo), t, p.x(hi), b, BAND);
        for u in [lo, hi] {
            if u > p.xa.lo + 1e-9 && u < p.xa.hi - 1e-9 {
                cv.vline(p.x(u), t, b, st.grid * 1.5, BAND_EDGE);
            }
        }
    }
    for &u in &p.xa.major {
        cv.vline(p.x(u), t, b, st.grid, GRID);
    }
    for &v in &p.ya.major {
        cv.hline(l, r, p.y(v), st.grid, GRID);
    }
    if !p.ya.log && p.ya.lo < 0.0 && p.ya.hi > 0.0 {
        cv.hline(l, r, p.y(0.0), st.grid, ZERO);
    }
}

/// The curves, clipped to the plot area; a gap where a point is undefined.
fn draw_curves(cv: &mut Canvas, p: &Plot, curves: &[Curve], st: &Style) {
    let rect = (p.l, p.t, p.r, p.b);
    for c in curves {
        let pts = coords(c, p.xa.log, p.ya.log);
        for run in pts.split(Option::is_none) {
            let run: Vec<(f64, f64)> = run
                .iter()
                .flatten()
                .map(|&(u, v)| (p.x(u), p.y(v)))
                .collect();
            match c.mark {
                Mark::Points => {
                    let inside = |x: f64, y: f64| {
                        x >= p.l - 0.5 && x <= p.r + 0.5 && y >= p.t - 0.5 && y <= p.b + 0.5
                    };
                    for &(x, y) in run.iter().filter(|q| inside(q.0, q.1)) {
                        cv.disk(x, y, st.marker, c.colour);
                    }
                }
                Mark::Line => {
                    for piece in clip(&run, rect) {
                        cv.polyline(&piece, st.line, c.colour);
                    }
                }
                Mark::Dashed => {
                    for dash in dashes(&run, st.dash_on, st.dash_off) {
                        for piece in clip(&dash, rect) {
                            cv.polyline(&piece, st.line, c.colour);
                        }
                    }
                }
            }
        }
    }
}

/// The frame, and major and minor ticks outward on the left and bottom
/// edges (minor ones only where they are at least 4 pixels apart).
fn frame(cv: &mut Canvas, p: &Plot, st: &Style) {
    let (l, t, r, b, f) = (p.l, p.t, p.r, p.b, st.frame);
    cv.hline(l - f / 2.0, r + f / 2.0, t, f, AXIS);
    cv.hline(l - f / 2.0, r + f / 2.0, b, f, AXIS);
    cv.vline(l, t, b, f, AXIS);
    cv.vline(r, t, b, f, AXIS);
    let sparse = |m: &[f64], scale: f64| m.windows(2).all(|w| (w[1] - w[0]) * scale >= 4.0);
    let minor_x = sparse(&p.xa.minor, (r - l) / (p.xa.hi - p.xa.lo));
    let minor_y = sparse(&p.ya.minor, (b - t) / (p.ya.hi - p.ya.lo));
    let xs = p.xa.major.iter().map(|u| (u, st.major));
    let xs = xs.chain(p.xa.minor.iter().filter(|_| minor_x).map(|u| (u, st.minor)));
    for (&u, len) in xs {
        cv.vline(p.x(u), b, b + len, f, AXIS);
    }
    let ys = p.ya.major.iter().map(|v| (v, st.major));
    let ys = ys.chain(p.ya.minor.iter().filter(|_| minor_y).map(|v| (v, st.minor)));
    for (&v, len) in ys {
        cv.hline(l - len, l, p.y(v), f, AXIS);
    }
}

/// Baseline of the x tick labels.
fn x_labels_baseline(p: &Plot, st: &Style) -> f64 {
    p.b + st.major + 0.35 * st.tick + 0.63 * st.tick
}

/// Tick labels, thinned where neighbours would touch, and the axes' units
/// (`×10^e`) where an axis has one.
fn tick_labels(cv: &mut Canvas, p: &Plot, st: &Style) {
    let cap = 0.63 * st.tick;
    let (xa, ya) = (&p.xa, &p.ya);
    let widths: Vec<f64> = xa
        .labels
        .iter()
        .map(|t| label_width(cv, t, st.tick))
        .collect();
    let kx = every(xa.major.len(), |i, j| {
        p.x(xa.major[j]) - p.x(xa.major[i]) >= (widths[i] + widths[j]) / 2.0 + 0.8 * st.tick
    });
    let base = x_labels_baseline(p, st);
    let skip = if xa.log { 0 } else { phase(&xa.major, kx) };
    for (u, lab) in xa.major.iter().zip(&xa.labels).skip(skip).step_by(kx) {
        draw_label(cv, p.x(*u), base, lab, st.tick, Align::Centre);
    }
    let ky = every(ya.major.len(), |i, j| {
        p.y(ya.major[i]) - p.y(ya.major[j]) >= 1.8 * cap
    });
    let x = p.l - st.major - 0.3 * st.tick;
    let skip = if ya.log { 0 } else { phase(&ya.major, ky) };
    for (v, lab) in ya.major.iter().zip(&ya.labels).skip(skip).step_by(ky) {
        draw_label(cv, x, p.y(*v) + cap / 2.0, lab, st.tick, Align::Right);
    }
    if let Some(e) = ya.multiplier {
        draw_label(
            cv,
            p.l,
            p.t - 0.45 * st.tick,
            &unit_label(e),
            st.tick,
            Align::Left,
        );
    }
    if let Some(e) = xa.multiplier {
        let y = base + 0.35 * st.tick + 1.05 * st.label;
        draw_label(cv, p.r, y, &unit_label(e), st.tick, Align::Right);
    }
}

/// Draw a panel of `w` x `h` pixels at (`x0`, `y0`): `ax` says what
/// besides the curves.
pub fn panel_axes(cv: &mut Canvas, x0: i64, y0: i64, w: i64, h: i64, ax: &Axes, curves: &[Curve]) {
    let st = Style::for_width(cv.width());
    let (x0, y0, w, h) = (x0 as f64, y0 as f64, w as f64, h as f64);
    let (xa, ya) = ranges(curves, ax);
    let band = band_on(&xa, ax.band);
    // Horizontal layout: y label, y tick labels, ticks | plot | half the
    // last x tick label.
    let ylabels_w = ya
        .labels
        .iter()
        .map(|l| label_width(cv, l, st.tick))
        .fold(0.0, f64::max);
    let ylabel_w = if ax.y_label.is_empty() {
        0.0
    } else {
        1.25 * st.label
    };
    let l = x0 + st.pad + ylabel_w + ylabels_w + st.major + 0.4 * st.tick;
    let last_x = xa
        .labels
        .last()
        .map_or(0.0, |t| label_width(cv, t, st.tick));
    let r = (x0 + w - st.pad - (last_x / 2.0).max(0.6 * st.tick)).max(l + 10.0);
    let mut entries = if ax.shared_legend {
        Vec::new()
    } else {
        legend_entries(curves)
    };
    if band.is_some() {
        entries.push((Swatch::Band, BAND_LABEL));
    }
    let legend = Legend::new(cv, entries, l, x0 + w - st.pad, st);
    // Vertical layout: title, y unit | plot | tick labels, x label, legend.
    let (title, title_size) = fit_lines(cv, ax.title, st.title, w - 2.0 * st.pad);
    let mut t = y0 + st.pad;
    if !ax.title.is_empty() {
        t += (1.2 * title.len() as f64 + 0.1) * title_size;
    }
    t += if ya.multiplier.is_some() { 1.3 } else { 0.6 } * st.tick;
    let xlabel_h = if ax.x_label.is_empty() {
        0.0
    } else {
        1.3 * st.label
    };
    let ticks_h = st.major + 1.35 * st.tick;
    let b = (y0 + h - st.pad - legend.height() - xlabel_h - ticks_h).max(t + 10.0);
    let p = Plot { l, t, r, b, xa, ya };
    background(cv, &p, band, &st);
    draw_curves(cv, &p, curves, &st);
    frame(cv, &p, &st);
    tick_labels(cv, &p, &st);
    // Axis labels, title, legend.
    let xl_base = x_labels_baseline(&p, &st) + 0.35 * st.tick + 1.05 * st.label;
    let (xl, xl_size) = fit(cv, ax.x_label, st.label, r - l);
    cv.text((l + r) / 2.0, xl_base, &xl, xl_size, INK, Align::Centre);
    let (yl, yl_size) = fit(cv, ax.y_label, st.label, b - t + 0.5 * (t - y0));
    cv.text_up(
        x0 + st.pad + 0.8 * yl_size,
        (t + b) / 2.0,
        &yl,
        yl_size,
        INK,
    );
    for (k, line) in title.iter().enumerate() {
        let tw = cv.text_width(line, title_size);
        let centre = ((l + r) / 2.0).clamp(x0 + st.pad + tw / 2.0, x0 + w - st.pad - tw / 2.0);
        let y = y0 + st.pad + (0.8 + 1.2 * k as f64) * title_size;
        cv.text(centre, y, line, title_size, INK, Align::Centre);
    }
    legend.draw(cv, b + ticks_h + xlabel_h);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinned_labels_keep_the_round_values() {
        assert_eq!(phase(&[2.0, 4.0, 6.0, 8.0, 10.0], 2), 1);
        assert_eq!(phase(&[0.0, 0.5, 1.0], 2), 0);
        assert_eq!(phase(&[1.0, 2.0, 3.0], 1), 0);
        assert_eq!(phase(&[0.1, 0.2, 0.3, 0.4], 3), 2);
    }

    #[test]
    fn axis_labels_come_from_a_vs_title() {
        let a = Axes::from_title("PRESSURE (KPA) VS TIME (MS)", false, true);
        assert_eq!((a.y_label, a.x_label), ("PRESSURE (KPA)", "TIME (MS)"));
        assert_eq!(a.title, "PRESSURE (KPA) VS TIME (MS)");
        assert!(a.log_y && !a.log_x);
        let a = Axes::from_title("chi2/n by station: S1 S2", false, true);
        assert_eq!((a.y_label, a.x_label), ("", ""));
    }

    /// Width and height from the IHDR chunk, after checking the signature.
    fn ihdr(png: &[u8]) -> (u32, u32) {
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&png[12..16], b"IHDR");
        let be = |i: usize| u32::from_be_bytes(png[i..i + 4].try_into().unwrap());
        (be(16), be(20))
    }

    /// Decoded RGB pixels.
    fn decode(png: &[u8]) -> Vec<u8> {
        let mut r = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        buf.truncate(info.buffer_size());
        buf
    }

    fn ink(px: &[u8]) -> usize {
        px.chunks(3).filter(|p| p != &[255, 255, 255]).count()
    }

    /// Pixels dark enough to be text or frame (not curves or grid).
    fn dark(px: &[u8]) -> usize {
        px.chunks(3).filter(|p| p.iter().all(|c| *c < 110)).count()
    }

    const W: u32 = 1600;
    const H: u32 = 900;

    fn sample(title: &str, band: Option<(f64, f64)>) -> Vec<u8> {
        let x: Vec<f64> = (1..200).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|f| 1e3 / (1.0 + (f / 20.0).powi(2))).collect();
        let curves = [
            Curve::line(&x, y.clone(), COLOURS[2], "moment rate"),
            Curve::dashed(&x, y.iter().map(|v| v / 2.0).collect(), COLOURS[0], ""),
        ];
        let ax = Axes {
            title,
            x_label: "Frequency (Hz)",
            y_label: "Amplitude (N m)",
            log_x: true,
            log_y: true,
            band,
            shared_legend: false,
        };
        let mut cv = Canvas::new(W, H);
        panel_axes(&mut cv, 0, 0, W as i64, H as i64, &ax, &curves);
        cv.png()
    }

    #[test]
    fn a_panel_is_a_png_of_its_size_and_its_text_is_drawn() {
        let with = sample("Moment-rate spectrum", None);
        assert_eq!(ihdr(&with), (W, H));
        let px = decode(&with);
        assert_eq!(px.len(), (W * H * 3) as usize);
        // A blank title keeps the layout: the difference is the glyphs,
        // dark pixels in the title's rows and nowhere else.
        let blank = decode(&sample(" ", None));
        let top = (W * 40 * 3) as usize;
        assert_eq!(dark(&blank[..top]), 0);
        assert!(dark(&px[..top]) > 500, "{}", dark(&px[..top]));
        assert_eq!(&px[top..], &blank[top..]);
        // Without a title the plot area grows into its room.
        let none = decode(&sample("", None));
        assert!(dark(&none[..top]) > 0);
        assert!(ink(&px) > 20_000);
        // The corners stay white, and the output is deterministic.
        assert_eq!(&px[..3], &[255, 255, 255]);
        assert_eq!(with, sample("Moment-rate spectrum", None));
    }

    #[test]
    fn a_band_is_shaded_and_named() {
        let band_pixels = |png: &[u8]| decode(png).chunks(3).filter(|p| p == &BAND).count();
        let none = band_pixels(&sample("", None));
        let some = band_pixels(&sample("", Some((0.0, 30.0))));
        assert_eq!(none, 0);
        // 0 Hz on a log axis: from the axis's start to 30 Hz, about 60 %
        // of a plot some 1400 x 700 pixels.
        assert!(some > 400_000, "{some}");
        // A band outside the data is not drawn.
        assert_eq!(band_pixels(&sample("", Some((1e4, 2e4)))), 0);
    }

    #[test]
    fn a_panel_without_data_still_draws_its_axes() {
        let mut cv = Canvas::new(400, 300);
        let empty: [f64; 0] = [];
        let curves = [Curve::line(&empty, vec![], COLOURS[0], "none")];
        panel(
            &mut cv,
            0,
            0,
            400,
            300,
            "EMPTY VS NOTHING",
            &curves,
            true,
            true,
        );
        let nan = [f64::NAN, 1.0];
        let curves = [Curve::points(
            &nan,
            vec![2.0, f64::INFINITY],
            COLOURS[0],
            "",
        )];
        panel(&mut cv, 0, 0, 400, 300, "", &curves, false, false);
        assert!(ink(&cv.pixels()) > 1000);
    }
}
